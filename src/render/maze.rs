//! Top-down picture of a maze: regions coloured by direction label, walls, start, goal and
//! success radius, on equal axis scales in metres.

use std::path::Path;

use plotters::coord::types::RangedCoordf32;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{render, Figure, RenderError};
use crate::maze::{Direction, Maze};

/// A chart whose data coordinates are world (x, y) in metres, as returned by
/// [`draw_maze_on`]; draw trajectories on it with plain (x, y) series.
pub type MazeChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf32, RangedCoordf32>>;

/// Region fill colour per direction label (E, N, W, S).
const REGION_COLORS: [RGBColor; 4] = [
    RGBColor(253, 205, 172),
    RGBColor(179, 226, 205),
    RGBColor(203, 213, 232),
    RGBColor(244, 202, 228),
];
const WALL_COLOR: RGBColor = RGBColor(64, 64, 64);
const START_COLOR: RGBColor = RGBColor(31, 78, 180);
const GOAL_COLOR: RGBColor = RGBColor(0, 140, 60);

/// Layout (pixels).
const MARGIN: u32 = 12;
const X_LABEL_AREA: u32 = 45;
const Y_LABEL_AREA: u32 = 55;
const LEGEND_WIDTH: u32 = 90;
const TITLE_HEIGHT: u32 = 40;
/// Longest side of the plotting area that [`draw_maze`] picks (pixels).
const PLOT_SIDE: f32 = 700.0;
/// Shortest side of the plotting area, so that the legend fits (pixels).
const MIN_PLOT_SIDE: f32 = 220.0;
/// Free floor shown around the walls (m).
const PAD: f32 = 1.0;

/// Draws `maze` on `area` (title, maze chart, legend on the right) and returns the chart, in
/// world metres with equal x and y scales, so that callers can draw over the maze.
pub fn draw_maze_on<'a, DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    maze: &Maze,
) -> Result<MazeChart<'a, DB>, DrawingAreaErrorKind<DB::ErrorType>> {
    area.fill(&WHITE)?;
    let body = area.titled(maze.name(), ("sans-serif", 24))?;
    let (width, _) = body.dim_in_pixel();
    let (plot, legend) = body.split_horizontally(width.saturating_sub(LEGEND_WIDTH));
    draw_legend(&legend)?;

    // Ranges with equal metres per pixel on both axes, centred on the maze.
    let (plot_w, plot_h) = plot.dim_in_pixel();
    let pixels = [
        plot_w.saturating_sub(2 * MARGIN + Y_LABEL_AREA + 1).max(1) as f32,
        plot_h.saturating_sub(2 * MARGIN + X_LABEL_AREA + 1).max(1) as f32,
    ];
    let bounds = maze.bounds();
    let (center, size) = (bounds.center(), bounds.size());
    let per_pixel = ((size[0] + 2.0 * PAD) / pixels[0]).max((size[1] + 2.0 * PAD) / pixels[1]);
    let range =
        |k: usize| center[k] - 0.5 * per_pixel * pixels[k]..center[k] + 0.5 * per_pixel * pixels[k];
    let mut chart = ChartBuilder::on(&plot)
        .margin(MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(range(0), range(1))?;
    chart
        .configure_mesh()
        .x_desc("x [m]")
        .y_desc("y [m]")
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .bold_line_style(RGBColor(215, 215, 215))
        .light_line_style(RGBColor(240, 240, 240))
        .draw()?;

    let rectangle = |min: [f32; 2], max: [f32; 2], color: RGBColor| {
        Rectangle::new([(min[0], min[1]), (max[0], max[1])], color.filled())
    };
    chart.draw_series(
        maze.regions()
            .iter()
            .map(|r| rectangle(r.rect.min, r.rect.max, REGION_COLORS[r.direction.index()])),
    )?;
    chart.draw_series(maze.walls().iter().map(|w| {
        let footprint = w.footprint();
        rectangle(footprint.min, footprint.max, WALL_COLOR)
    }))?;

    let [gx, gy] = maze.goal();
    let radius = maze.success_radius();
    let circle = (0..=72).map(|k| {
        let angle = k as f32 * std::f32::consts::TAU / 72.0;
        (gx + radius * angle.cos(), gy + radius * angle.sin())
    });
    chart.draw_series(LineSeries::new(circle, GOAL_COLOR.stroke_width(2)))?;
    chart.draw_series(std::iter::once(Circle::new(
        (gx, gy),
        6,
        GOAL_COLOR.filled(),
    )))?;
    let [sx, sy] = maze.start();
    chart.draw_series(std::iter::once(TriangleMarker::new(
        (sx, sy),
        8,
        START_COLOR.filled(),
    )))?;
    Ok(chart)
}

/// The legend: one swatch per direction label, then the start and goal markers.
fn draw_legend<DB: DrawingBackend>(
    legend: &DrawingArea<DB, Shift>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let row = |k: i32| 30 + 26 * k;
    let font = ("sans-serif", 16).into_font();
    for d in Direction::ALL {
        let y = row(d.index() as i32);
        legend.draw(&Rectangle::new(
            [(8, y), (26, y + 18)],
            REGION_COLORS[d.index()].filled(),
        ))?;
        legend.draw(&Rectangle::new(
            [(8, y), (26, y + 18)],
            WALL_COLOR.stroke_width(1),
        ))?;
        legend.draw(&Text::new(d.to_string(), (34, y + 1), font.clone()))?;
    }
    let y = row(4);
    legend.draw(&TriangleMarker::new((17, y + 9), 8, START_COLOR.filled()))?;
    legend.draw(&Text::new("start", (34, y + 1), font.clone()))?;
    let y = row(5);
    legend.draw(&Circle::new((17, y + 9), 6, GOAL_COLOR.filled()))?;
    legend.draw(&Text::new("goal", (34, y + 1), font))?;
    Ok(())
}

/// Picture size (width, height) (pixels) for [`draw_maze_on`] of `maze`: sized to the
/// maze's aspect ratio.
pub(crate) fn maze_figure_size(maze: &Maze) -> (u32, u32) {
    let size = maze.bounds().size();
    let (w, h) = (size[0] + 2.0 * PAD, size[1] + 2.0 * PAD);
    let per_metre = PLOT_SIDE / w.max(h);
    let plot = |metres: f32| (metres * per_metre).max(MIN_PLOT_SIDE).round() as u32;
    (
        plot(w) + Y_LABEL_AREA + 2 * MARGIN + LEGEND_WIDTH,
        plot(h) + X_LABEL_AREA + 2 * MARGIN + TITLE_HEIGHT,
    )
}

/// A maze as a [`Figure`], sized to the maze's aspect ratio.
struct MazeFigure<'m>(&'m Maze);

impl Figure for MazeFigure<'_> {
    fn size(&self) -> (u32, u32) {
        maze_figure_size(self.0)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        draw_maze_on(area, self.0).map(|_| ())
    }
}

/// Draws a top-down picture of `maze` into `out`, PNG or SVG by its extension.
pub fn draw_maze(maze: &Maze, out: &Path) -> Result<(), RenderError> {
    render(&MazeFigure(maze), out)
}
