//! Pictures of what was learned: one episode of a trained agent in a maze, seen from
//! above, with the torso's path coloured by the subpolicy the gating controller chose at
//! each step (the paper's decomposition), as a still picture (PNG/SVG) or an animated GIF
//! of the bodies (the ant's legs, the point mass) walking the maze.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::maze::{draw_maze_on, maze_figure_size, MazeChart};
use super::{render, series_color, write_gif, Figure, RenderError};
use crate::env::Env;
use crate::evaluation::{run_episode, ActionChoice};
use crate::maze::Maze;
use crate::mphrl::Agent;
use crate::sim::Shape;

const BODY_COLOR: RGBColor = RGBColor(90, 60, 30);

/// One step of a recorded episode.
#[derive(Clone, Debug)]
pub struct TraceStep {
    /// Torso (or point-mass) position after the step, world frame (m).
    pub position: [f32; 3],
    /// The subpolicy that acted (0-based; always 0 for the PPO baseline).
    pub subpolicy: usize,
    /// The step's reward.
    pub reward: f32,
    /// The bodies after the step, when this step is an animation frame.
    pub shapes: Option<Vec<Shape>>,
}

/// An episode of an agent, step by step.
#[derive(Clone, Debug)]
pub struct EpisodeTrace {
    /// Position before the first step, world frame (m).
    pub start: [f32; 3],
    /// The steps, in order.
    pub steps: Vec<TraceStep>,
    /// Number of subpolicies of the agent (K).
    pub subpolicies: usize,
    /// Whether the episode reached the goal.
    pub success: bool,
}

impl EpisodeTrace {
    /// The undiscounted return.
    pub fn episode_return(&self) -> f32 {
        self.steps.iter().map(|s| s.reward).sum()
    }

    /// Fraction of the steps each subpolicy acted (length K).
    pub fn shares(&self) -> Vec<f32> {
        let mut n = vec![0.0; self.subpolicies];
        for s in &self.steps {
            n[s.subpolicy] += 1.0;
        }
        let total = self.steps.len().max(1) as f32;
        n.iter().map(|c| c / total).collect()
    }
}

/// Runs one episode of `agent` (its stochastic policy, as in training) in `env` from the
/// initial state of `seed`, recording each step; every `frame_every` steps (and at the
/// last step) the bodies' shapes are kept for an animation (`None`: never).
/// `on_frame(env, step)` is called at each frame step, after the step (for pictures that
/// need more of the environment than its shapes).
pub fn record_episode<E: Env + ?Sized>(
    agent: &Agent,
    env: &mut E,
    seed: u64,
    frame_every: Option<usize>,
    mut on_frame: impl FnMut(&E, &TraceStep),
) -> EpisodeTrace {
    let mut start = [0.0; 3];
    let mut steps = Vec::new();
    let success = run_episode(
        agent,
        env,
        seed,
        ActionChoice::Sampled,
        |env| start = env.shapes().first().map_or([0.0; 3], shape_center),
        |env, step, k, end| {
            let t = steps.len();
            let frame = frame_every.is_some_and(|n| t % n.max(1) == 0 || end);
            let record = TraceStep {
                position: step.info.position,
                subpolicy: k,
                reward: step.reward,
                shapes: frame.then(|| env.shapes()),
            };
            if frame {
                on_frame(env, &record);
            }
            steps.push(record);
        },
    );
    EpisodeTrace {
        start,
        steps,
        subpolicies: agent.policy.len(),
        success,
    }
}

fn shape_center(s: &Shape) -> [f32; 3] {
    match *s {
        Shape::Ball { center, .. } => center,
        Shape::Capsule { a, b, .. } => [
            0.5 * (a[0] + b[0]),
            0.5 * (a[1] + b[1]),
            0.5 * (a[2] + b[2]),
        ],
        Shape::Cuboid { corners } => {
            let mut c = [0.0; 3];
            for p in corners {
                for k in 0..3 {
                    c[k] += p[k] / 8.0;
                }
            }
            c
        }
        Shape::HalfSpace { point, .. } => point,
    }
}

/// Draws the path of `trace` up to step `upto` (exclusive) on `chart`, each segment in
/// the colour of the subpolicy that acted.
fn draw_path<DB: DrawingBackend>(
    chart: &mut MazeChart<'_, DB>,
    trace: &EpisodeTrace,
    upto: usize,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let mut prev = trace.start;
    let segments = trace.steps[..upto].iter().map(|s| {
        let from = prev;
        prev = s.position;
        PathElement::new(
            vec![(from[0], from[1]), (s.position[0], s.position[1])],
            series_color(s.subpolicy).stroke_width(3),
        )
    });
    chart.draw_series(segments)?;
    Ok(())
}

/// The bodies from above: capsules as thick lines, balls as discs, boxes as outlines.
pub(super) fn draw_shapes<DB: DrawingBackend>(
    chart: &mut MazeChart<'_, DB>,
    shapes: &[Shape],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    // Pixels per metre of the chart (equal on both axes).
    let (x0, _) = chart.backend_coord(&(0.0, 0.0));
    let (x1, _) = chart.backend_coord(&(1.0, 0.0));
    let ppm = (x1 - x0).abs() as f32;
    let px = |metres: f32| (metres * ppm).round().max(1.0) as u32;
    let color = BODY_COLOR.mix(0.85);
    for s in shapes {
        match *s {
            Shape::Ball { center, radius } => {
                chart.draw_series(std::iter::once(Circle::new(
                    (center[0], center[1]),
                    px(radius),
                    color.filled(),
                )))?;
            }
            Shape::Capsule { a, b, radius } => {
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(a[0], a[1]), (b[0], b[1])],
                    color.stroke_width(px(2.0 * radius)),
                )))?;
                for end in [a, b] {
                    chart.draw_series(std::iter::once(Circle::new(
                        (end[0], end[1]),
                        px(radius),
                        color.filled(),
                    )))?;
                }
            }
            Shape::Cuboid { corners } => {
                // The top face (z up) from above: corners with +z, in order around the box.
                let top = [corners[1], corners[3], corners[7], corners[5], corners[1]];
                chart.draw_series(std::iter::once(PathElement::new(
                    top.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>(),
                    color.stroke_width(2),
                )))?;
            }
            // A plane seen from above is the whole background.
            Shape::HalfSpace { .. } => {}
        }
    }
    Ok(())
}

/// Legend swatches: one per subpolicy with its share of the steps.
fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut MazeChart<'a, DB>,
    trace: &EpisodeTrace,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    for (k, share) in trace.shares().into_iter().enumerate() {
        let c = series_color(k);
        chart
            .draw_series(std::iter::empty::<Circle<(f32, f32), u32>>())?
            .label(format!("subpolicy {} ({:.0} %)", k + 1, 100.0 * share))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(3)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
}

/// One picture of an episode: the maze, the path up to step `upto`, the bodies of frame
/// `shapes` and the legend.
struct EpisodeFigure<'a> {
    maze: &'a Maze,
    trace: &'a EpisodeTrace,
    upto: usize,
    shapes: Option<&'a [Shape]>,
}

/// Height of the caption strip under the maze (pixels).
const CAPTION_HEIGHT: u32 = 28;
/// Left margin of the caption (pixels).
const MARGIN_LEFT: i32 = 12;

/// Size (width, height) of a maze picture with a caption strip under it (pixels).
pub(super) fn captioned_size(maze: &Maze) -> (u32, u32) {
    let (w, h) = maze_figure_size(maze);
    (w, h + CAPTION_HEIGHT)
}

/// Draws `maze` on `area` above a strip with `caption`; the maze's chart, to draw over.
pub(super) fn draw_captioned_maze<'a, DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    maze: &Maze,
    caption: &str,
) -> Result<MazeChart<'a, DB>, DrawingAreaErrorKind<DB::ErrorType>> {
    let (_, h) = area.dim_in_pixel();
    let (top, bottom) = area.split_vertically(h.saturating_sub(CAPTION_HEIGHT));
    let chart = draw_maze_on(&top, maze)?;
    bottom.fill(&WHITE)?;
    bottom.draw(&Text::new(
        caption.to_owned(),
        (MARGIN_LEFT, 4),
        ("sans-serif", 16).into_font(),
    ))?;
    Ok(chart)
}

impl Figure for EpisodeFigure<'_> {
    fn size(&self) -> (u32, u32) {
        captioned_size(self.maze)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let (t, n) = (self.upto, self.trace.steps.len());
        let outcome = match (t == n, self.trace.success) {
            (false, _) => "",
            (true, true) => ", goal reached",
            (true, false) => ", goal not reached",
        };
        let caption = format!(
            "step {t}/{n}, return {:.0}{outcome}",
            self.trace.steps[..t].iter().map(|s| s.reward).sum::<f32>(),
        );
        let mut chart = draw_captioned_maze(area, self.maze, &caption)?;
        draw_path(&mut chart, self.trace, self.upto)?;
        if let Some(shapes) = self.shapes {
            draw_shapes(&mut chart, shapes)?;
        }
        draw_legend(&mut chart, self.trace)
    }
}

/// The decomposition picture: the whole path of `trace` over `maze`, coloured by
/// subpolicy, with the bodies at the end. PNG or SVG by `out`'s extension.
pub fn draw_decomposition(
    maze: &Maze,
    trace: &EpisodeTrace,
    out: &Path,
) -> Result<(), RenderError> {
    let shapes = trace.steps.last().and_then(|s| s.shapes.as_deref());
    render(
        &EpisodeFigure {
            maze,
            trace,
            upto: trace.steps.len(),
            shapes,
        },
        out,
    )
}

/// An animated GIF of `trace` over `maze`: one frame per recorded frame of shapes
/// ([`record_episode`]'s `frame_every`), `delay_ms` apart, then about a second on the last.
pub fn write_episode_gif(
    maze: &Maze,
    trace: &EpisodeTrace,
    out: &Path,
    delay_ms: u32,
) -> Result<(), RenderError> {
    let mut frames: Vec<usize> = (0..trace.steps.len())
        .filter(|&t| trace.steps[t].shapes.is_some())
        .collect();
    let Some(&last) = frames.last() else {
        return Err(RenderError::Draw {
            file: out.display().to_string(),
            message: "the episode recorded no frames (frame_every was none)".into(),
        });
    };
    frames.extend(std::iter::repeat_n(
        last,
        (1000 / delay_ms.max(1)).max(1) as usize,
    ));
    write_gif(
        out,
        captioned_size(maze),
        delay_ms,
        frames.len(),
        |i, area| {
            let t = frames[i];
            EpisodeFigure {
                maze,
                trace,
                upto: t + 1,
                shapes: trace.steps[t].shapes.as_deref(),
            }
            .draw(area)
            .map_err(|e| e.to_string())
        },
    )
}
