//! The paper's per-task view of a lifelong run: timesteps to the success threshold for
//! each task, one bar per group (mean over the seeds that reached it, whisker ± std),
//! MPHRL and PPO side by side; a task no seed solved has no bar and an "N/A" mark.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{render, series_color, Figure, RenderError};

/// One group's bars.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskBarSeries {
    /// Legend text.
    pub label: String,
    /// Per task: (mean, std) of the timesteps (steps), none where no seed solved it.
    pub tasks: Vec<Option<(f64, f64)>>,
}

/// The per-task figure.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskBars {
    /// Title above the chart.
    pub title: String,
    /// Task labels (x axis).
    pub tasks: Vec<String>,
    /// The groups, in legend order.
    pub series: Vec<TaskBarSeries>,
    /// Divisor of the y axis and its unit text (e.g. 1e6, "millions").
    pub scale: (f64, &'static str),
}

impl Figure for TaskBars {
    fn size(&self) -> (u32, u32) {
        (1000, 480)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        area.fill(&WHITE)?;
        let (div, unit) = self.scale;
        let top = self
            .series
            .iter()
            .flat_map(|s| s.tasks.iter().flatten())
            .map(|&(m, s)| (m + s) / div)
            .fold(0.0f64, f64::max)
            .max(1e-9)
            * 1.15;
        let n = self.tasks.len().max(1);
        let mut chart = ChartBuilder::on(area)
            .caption(&self.title, ("sans-serif", 22))
            .margin(14)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..n as f64, 0.0..top)?;
        let decimals = usize::from(top < 10.0);
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_label_formatter(&|v| format!("{v:.decimals$}"))
            .x_desc("task")
            .y_desc(format!("timesteps to the threshold ({unit})"))
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .draw()?;
        // Task numbers centred under their bars.
        for (k, label) in self.tasks.iter().enumerate() {
            let (x, y) = chart.backend_coord(&(k as f64 + 0.5, 0.0));
            area.draw(&Text::new(
                label.clone(),
                (x - 4 * label.len() as i32, y + 6),
                ("sans-serif", 14).into_font(),
            ))?;
        }
        let groups = self.series.len().max(1) as f64;
        let width = 0.8 / groups;
        for (g, s) in self.series.iter().enumerate() {
            let color = series_color(g);
            let left = |k: usize| k as f64 + 0.1 + g as f64 * width;
            chart
                .draw_series(s.tasks.iter().enumerate().filter_map(|(k, t)| {
                    t.map(|(m, _)| {
                        Rectangle::new([(left(k), 0.0), (left(k) + width, m / div)], color.filled())
                    })
                }))?
                .label(s.label.clone())
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 14, y + 5)], color.filled())
                });
            chart.draw_series(s.tasks.iter().enumerate().filter_map(|(k, t)| {
                t.map(|(m, sd)| {
                    let x = left(k) + 0.5 * width;
                    PathElement::new(
                        vec![(x, (m - sd).max(0.0) / div), (x, (m + sd) / div)],
                        BLACK.stroke_width(1),
                    )
                })
            }))?;
            chart.draw_series(s.tasks.iter().enumerate().filter(|(_, t)| t.is_none()).map(
                |(k, _)| {
                    Text::new(
                        "N/A",
                        (left(k), 0.03 * top),
                        ("sans-serif", 12).into_font().color(&color),
                    )
                },
            ))?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
    }
}

/// Draws `bars` into `out`, PNG or SVG by its extension.
pub fn draw_task_bars(bars: &TaskBars, out: &Path) -> Result<(), RenderError> {
    render(bars, out)
}
