//! Learning curves over seeds: panels of the moving success rate, the mean return, (when
//! the runs evaluate) the evaluation's mean return, (when they release boxes) the release
//! success and (for a lifelong taskset) the tasks solved so far against total timesteps,
//! one line per group (the mean over seeds) with a shaded band (min to max over seeds),
//! and the mean timesteps at which each task ended.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{render, Figure, RenderError};

/// One quantity of a group on a timestep grid: `x` (steps) and, per grid point, the mean,
/// minimum and maximum over the seeds that cover it (NaN where none does).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Band {
    /// Total timesteps of the grid points (steps).
    pub x: Vec<f64>,
    /// Mean over seeds.
    pub mean: Vec<f64>,
    /// Minimum over seeds.
    pub lo: Vec<f64>,
    /// Maximum over seeds.
    pub hi: Vec<f64>,
}

impl Band {
    /// Runs of consecutive grid indices where the band has a value.
    fn segments(&self) -> Vec<std::ops::Range<usize>> {
        let mut out = Vec::new();
        let mut start = None;
        for i in 0..=self.x.len() {
            let valid = i < self.x.len() && self.mean[i].is_finite();
            match (valid, start) {
                (true, None) => start = Some(i),
                (false, Some(s)) => {
                    out.push(s..i);
                    start = None;
                }
                _ => {}
            }
        }
        out
    }

    /// Smallest and largest value of the band.
    fn range(&self) -> Option<(f64, f64)> {
        let values = self.lo.iter().chain(&self.hi).filter(|v| v.is_finite());
        values.fold(None, |acc, &v| match acc {
            None => Some((v, v)),
            Some((a, b)) => Some((v.min(a), v.max(b))),
        })
    }
}

/// How the task ends of a group are marked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TaskMarks {
    /// Vertical dashed lines across the panels.
    Lines,
    /// Dots along the top edge of the panels.
    Dots,
}

/// One group's curves.
#[derive(Clone, Debug, PartialEq)]
pub struct CurveSeries {
    /// Legend text.
    pub label: String,
    /// Moving success rate (fraction in 0..=1).
    pub success: Band,
    /// Mean episode return.
    pub mean_return: Band,
    /// Mean return of the evaluations from the task's standard start, when the runs
    /// evaluate (`crate::evaluation`).
    pub evaluation: Option<Band>,
    /// The same with the mean action (the deterministic policy), when the runs evaluate it.
    pub evaluation_mean_action: Option<Band>,
    /// Fraction of the training rollouts' releases that succeeded over a window of
    /// iterations, when the runs release boxes (pick-and-place).
    pub release_success: Option<Band>,
    /// Tasks solved so far (count), for a taskset of more than one task.
    pub tasks_solved: Option<Band>,
    /// Mean total timesteps at which each task ended (steps).
    pub task_ends: Vec<f64>,
    /// How the task ends are drawn.
    pub marks: TaskMarks,
}

/// The learning-curve figure.
#[derive(Clone, Debug, PartialEq)]
pub struct LearningCurves {
    /// Title above the panels.
    pub title: String,
    /// Lines of explanation under the panels.
    pub caption: Vec<String>,
    /// The groups, in legend order.
    pub series: Vec<CurveSeries>,
}

const WIDTH: u32 = 1000;
const PANEL_HEIGHT: u32 = 360;
const TITLE_HEIGHT: u32 = 40;
const CAPTION_LINE: u32 = 20;
/// Plotters' default number of y labels.
const Y_LABELS: usize = 11;

/// One panel of the figure.
struct Panel {
    /// The y axis's description.
    y_desc: &'static str,
    /// The band a series draws in it (none: the series has no such curve).
    band: fn(&CurveSeries) -> Option<&Band>,
    /// A fixed y range (else the bands' range, padded).
    fixed: Option<(f64, f64)>,
    /// Decimals of the y labels.
    decimals: usize,
    /// Number of y labels.
    labels: usize,
}

/// A panel with the default number of y labels.
fn panel(
    y_desc: &'static str,
    band: fn(&CurveSeries) -> Option<&Band>,
    fixed: Option<(f64, f64)>,
    decimals: usize,
) -> Panel {
    Panel {
        y_desc,
        band,
        fixed,
        decimals,
        labels: Y_LABELS,
    }
}

impl LearningCurves {
    /// The panels, top to bottom: success and return always; the evaluation's return (sampled
    /// and mean action), the release success and the tasks solved when some series has them.
    fn panels(&self) -> Vec<Panel> {
        let any =
            |band: fn(&CurveSeries) -> Option<&Band>| self.series.iter().any(|s| band(s).is_some());
        let mut panels = vec![
            panel(
                "moving success rate",
                |s| Some(&s.success),
                Some((0.0, 1.05)),
                1,
            ),
            panel("mean return", |s| Some(&s.mean_return), None, 0),
        ];
        if any(|s| s.evaluation.as_ref()) {
            panels.push(panel(
                "evaluation mean return",
                |s| s.evaluation.as_ref(),
                None,
                0,
            ));
        }
        if any(|s| s.evaluation_mean_action.as_ref()) {
            panels.push(panel(
                "evaluation return, mean action",
                |s| s.evaluation_mean_action.as_ref(),
                None,
                0,
            ));
        }
        if any(|s| s.release_success.as_ref()) {
            panels.push(panel(
                "release success",
                |s| s.release_success.as_ref(),
                Some((0.0, 1.05)),
                1,
            ));
        }
        if any(|s| s.tasks_solved.as_ref()) {
            let most = self
                .series
                .iter()
                .filter_map(|s| s.tasks_solved.as_ref()?.range())
                .fold(1.0, |m: f64, (_, hi)| m.max(hi));
            panels.push(Panel {
                y_desc: "tasks solved",
                band: |s| s.tasks_solved.as_ref(),
                fixed: Some((0.0, most + 0.5)),
                decimals: 0,
                // One label per whole task (more would repeat rounded labels).
                labels: (most as usize + 1).min(Y_LABELS),
            });
        }
        panels
    }

    fn x_max(&self) -> f64 {
        let x = self.series.iter().flat_map(|s| s.success.x.iter().copied());
        x.fold(1.0, f64::max)
    }

    fn panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        y_desc: &str,
        band: impl Fn(&CurveSeries) -> Option<&Band>,
        fixed: Option<(f64, f64)>,
        y_decimals: usize,
        y_labels: usize,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let x_max = self.x_max();
        let (y0, y1) = fixed.unwrap_or_else(|| {
            let r = self.series.iter().filter_map(|s| band(s)?.range());
            let (a, b) = r.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (lo, hi)| {
                (a.min(lo), b.max(hi))
            });
            if a.is_finite() {
                let pad = ((b - a) * 0.05).max(1.0);
                (a - pad, b + pad)
            } else {
                (0.0, 1.0)
            }
        });
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..x_max, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc("total timesteps (millions)")
            .y_desc(y_desc)
            .y_labels(y_labels)
            .x_label_formatter(&|v| format!("{:.2}", v / 1e6))
            .y_label_formatter(&|v| format!("{v:.y_decimals$}"))
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .bold_line_style(RGBColor(215, 215, 215))
            .light_line_style(RGBColor(240, 240, 240))
            .draw()?;
        for (i, s) in self.series.iter().enumerate() {
            let c = super::series_color(i);
            let Some(b) = band(s) else { continue };
            for seg in b.segments() {
                let upper = seg.clone().map(|k| (b.x[k], b.hi[k]));
                let lower = seg.clone().rev().map(|k| (b.x[k], b.lo[k]));
                chart.draw_series(std::iter::once(Polygon::new(
                    upper.chain(lower).collect::<Vec<_>>(),
                    c.mix(0.18).filled(),
                )))?;
            }
            for (n, seg) in b.segments().into_iter().enumerate() {
                let line = chart.draw_series(LineSeries::new(
                    seg.map(|k| (b.x[k], b.mean[k])),
                    c.stroke_width(2),
                ))?;
                if n == 0 {
                    line.label(s.label.clone()).legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2))
                    });
                }
            }
            match s.marks {
                TaskMarks::Lines => {
                    for &t in &s.task_ends {
                        chart.draw_series(DashedLineSeries::new(
                            [(t, y0), (t, y1)],
                            6,
                            4,
                            c.mix(0.6).stroke_width(1),
                        ))?;
                    }
                }
                TaskMarks::Dots => {
                    let top = y1 - 0.015 * (y1 - y0);
                    chart.draw_series(
                        s.task_ends
                            .iter()
                            .map(|&t| Circle::new((t, top), 4, c.filled())),
                    )?;
                }
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .label_font(("sans-serif", 14))
            .draw()
    }
}

impl Figure for LearningCurves {
    fn size(&self) -> (u32, u32) {
        let caption = CAPTION_LINE * self.caption.len() as u32 + 10;
        let panels = self.panels().len() as u32;
        (WIDTH, TITLE_HEIGHT + panels * PANEL_HEIGHT + caption)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        area.fill(&WHITE)?;
        let mut rest = area.titled(&self.title, ("sans-serif", 22))?;
        for p in self.panels() {
            let (panel, below) = rest.split_vertically(PANEL_HEIGHT);
            self.panel(&panel, p.y_desc, p.band, p.fixed, p.decimals, p.labels)?;
            rest = below;
        }
        let caption = rest;
        let font = ("sans-serif", 14).into_font();
        for (k, line) in self.caption.iter().enumerate() {
            caption.draw(&Text::new(
                line.as_str(),
                (20, 4 + CAPTION_LINE as i32 * k as i32),
                font.clone(),
            ))?;
        }
        Ok(())
    }
}

/// Draws `curves` into `out`, PNG or SVG by its extension.
pub fn draw_curves(curves: &LearningCurves, out: &Path) -> Result<(), RenderError> {
    render(curves, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_skip_the_grid_points_without_a_value() {
        let nan = f64::NAN;
        let b = Band {
            x: vec![1.0, 2.0, 3.0, 4.0, 5.0],
            mean: vec![nan, 1.0, 2.0, nan, 3.0],
            lo: vec![nan, 0.5, 1.0, nan, 3.0],
            hi: vec![nan, 1.5, 4.0, nan, 3.0],
        };
        assert_eq!(b.segments(), vec![1..3, 4..5]);
        assert_eq!(b.range(), Some((0.5, 4.0)));
    }
}
