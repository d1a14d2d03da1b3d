//! A side view (the x-z plane, seen from −y) of a planar scene such as the stacker: every
//! part (`crate::sim::scene`) drawn at its pose, half-spaces as their boundary lines, plus
//! target marks and a caption.

use plotters::prelude::*;

use super::animation::FrameArea;
use crate::env::stacker::BOX_HALF;
use crate::env::PickPlace;
use crate::sim::{Part, Shape};

/// What part of the world the picture shows: x and z ranges (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SideView {
    /// World x at the left and right edges (m).
    pub x: [f32; 2],
    /// World z at the bottom and top edges (m).
    pub z: [f32; 2],
}

impl SideView {
    /// The stacker: the arm's reach (0.915 m upright) over the arena.
    pub const STACKER: SideView = SideView {
        x: [-0.5, 0.5],
        z: [-0.03, 0.97],
    };

    fn pixel(&self, size: (u32, u32), p: [f32; 2]) -> (i32, i32) {
        let u = (p[0] - self.x[0]) / (self.x[1] - self.x[0]);
        let v = (p[1] - self.z[0]) / (self.z[1] - self.z[0]);
        (
            (u * size.0 as f32) as i32,
            ((1.0 - v) * size.1 as f32) as i32,
        )
    }

    /// The part inside the view of the line through `o` along `d` (Liang-Barsky).
    fn clip(&self, o: [f32; 2], d: [f32; 2]) -> Option<[[f32; 2]; 2]> {
        let (mut t0, mut t1) = (f32::NEG_INFINITY, f32::INFINITY);
        for (k, range) in [self.x, self.z].iter().enumerate() {
            if d[k].abs() < 1e-9 {
                if o[k] < range[0] || o[k] > range[1] {
                    return None;
                }
                continue;
            }
            let (a, b) = ((range[0] - o[k]) / d[k], (range[1] - o[k]) / d[k]);
            t0 = t0.max(a.min(b));
            t1 = t1.min(a.max(b));
        }
        let at = |t: f32| [o[0] + t * d[0], o[1] + t * d[1]];
        (t0 < t1).then(|| [at(t0), at(t1)])
    }

    fn scale(&self, size: (u32, u32), length: f32) -> f32 {
        length / (self.x[1] - self.x[0]) * size.0 as f32
    }
}

/// Draws `parts` on `area` (cleared to white): moving parts in blue (boxes orange), fixed
/// ones in grey, half-spaces as black lines, each `targets` centre as an outlined square
/// of half-size `target_half` (m), and `caption` at the top left.
pub fn draw_side_view(
    area: &FrameArea<'_>,
    parts: &[Part],
    view: &SideView,
    targets: &[[f32; 2]],
    target_half: f32,
    caption: &str,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    area.fill(&WHITE).map_err(e)?;
    let size = area.dim_in_pixel();
    let px = |p: [f32; 3]| view.pixel(size, [p[0], p[2]]);
    let scenery = RGBColor(120, 120, 120);
    for part in parts {
        let color = if part.fixed {
            scenery
        } else {
            RGBColor(40, 90, 170)
        };
        match part.shape {
            Shape::Capsule { a, b, radius } => {
                let w = (2.0 * view.scale(size, radius)).max(1.0) as u32;
                area.draw(&PathElement::new(vec![px(a), px(b)], color.stroke_width(w)))
                    .map_err(e)?;
                for p in [a, b] {
                    let r = (w / 2) as i32;
                    area.draw(&Circle::new(px(p), r, color.filled()))
                        .map_err(e)?;
                }
            }
            Shape::Ball { center, radius } => {
                let r = view.scale(size, radius).max(1.0) as i32;
                area.draw(&Circle::new(px(center), r, color.filled()))
                    .map_err(e)?;
            }
            Shape::Cuboid { corners } => {
                // The −y face (corners 0, 4, 5, 1 go round it): a planar box's outline.
                let face = [0, 4, 5, 1].map(|i| px(corners[i]));
                let fill = if part.fixed {
                    scenery
                } else {
                    RGBColor(200, 120, 40)
                };
                area.draw(&Polygon::new(face.to_vec(), fill.filled()))
                    .map_err(e)?;
            }
            Shape::HalfSpace { point, normal } => {
                // The boundary line through the plane's point, clipped to the view (plotters
                // clamps points outside the area, which would bend the line).
                let (o, d) = ([point[0], point[2]], [normal[2], -normal[0]]);
                if let Some([a, b]) = view.clip(o, d) {
                    let (a, b) = (view.pixel(size, a), view.pixel(size, b));
                    area.draw(&PathElement::new(vec![a, b], BLACK.stroke_width(2)))
                        .map_err(e)?;
                }
            }
        }
    }
    let green = RGBColor(40, 160, 60);
    for t in targets {
        let (a, b) = (
            view.pixel(size, [t[0] - target_half, t[1] + target_half]),
            view.pixel(size, [t[0] + target_half, t[1] - target_half]),
        );
        area.draw(&Rectangle::new([a, b], green.stroke_width(2)))
            .map_err(e)?;
    }
    area.draw(&Text::new(
        caption.to_owned(),
        (6, 6),
        ("sans-serif", 14).into_font().color(&BLACK),
    ))
    .map_err(e)?;
    Ok(())
}

/// One frame of a pick-and-place animation: the scene, the current target's centre (x, z)
/// (m), if a drop is left, and the caption.
#[derive(Clone, Debug)]
pub struct ArmFrame {
    /// The arm, the boxes and the arena.
    pub parts: Vec<Part>,
    /// The current drop's target centre (x, z) (m).
    pub target: Option<[f32; 2]>,
    /// Text at the top left.
    pub caption: String,
}

impl ArmFrame {
    /// The frame of `env` as it is now.
    pub fn of(env: &PickPlace, caption: String) -> Self {
        Self {
            parts: crate::sim::scene(env.stacker().world()),
            target: env.current_drop().map(|d| env.target(d)),
            caption,
        }
    }

    /// Draws the frame on `area` (the stacker's side view).
    pub fn draw(&self, area: &FrameArea<'_>) -> Result<(), String> {
        let targets: Vec<[f32; 2]> = self.target.iter().copied().collect();
        draw_side_view(
            area,
            &self.parts,
            &SideView::STACKER,
            &targets,
            BOX_HALF,
            &self.caption,
        )
    }
}

/// Side of the stacker's square side view (pixels).
pub const ARM_SIDE: u32 = 360;

/// An animated side-view GIF (360 × 360 pixels) of pick-and-place `frames`, `delay_ms`
/// apart.
pub fn write_pick_place_gif(
    frames: &[ArmFrame],
    delay_ms: u32,
    out: &std::path::Path,
) -> Result<(), super::RenderError> {
    super::write_gif(
        out,
        (ARM_SIDE, ARM_SIDE),
        delay_ms,
        frames.len(),
        |i, area| frames[i].draw(area),
    )
}

/// Runs one episode of `agent` in `env` from the initial state of `seed` (as
/// [`super::record_episode`]) and writes it to `out` as a side-view GIF, a frame every
/// `frame_every` steps, each captioned with the drop, the stage and the subpolicy acting.
pub fn write_agent_pick_place_gif(
    agent: &crate::mphrl::Agent,
    env: &mut PickPlace,
    seed: u64,
    frame_every: usize,
    out: &std::path::Path,
) -> Result<super::EpisodeTrace, super::RenderError> {
    let task = env.task();
    let mut frames = Vec::new();
    let trace = super::record_episode(agent, env, seed, Some(frame_every), |env, step| {
        let stage = env.stage().map_or("done", |s| s.name());
        let caption = format!(
            "{}  drop {}/{}  {stage}  subpolicy {}",
            task.name(),
            env.drops_done(),
            task.drops().len(),
            step.subpolicy + 1
        );
        frames.push(ArmFrame::of(env, caption));
    });
    let delay = (env.config().sim.env_dt() * frame_every.max(1) as f32 * 1000.0) as u32;
    write_pick_place_gif(&frames, delay, out)?;
    Ok(trace)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_are_clipped_to_the_view() {
        let v = SideView::STACKER;
        // dm_control's left slope x + z = -0.4: from (-0.5, 0.1) to (-0.37, -0.03).
        let [a, b] = v.clip([-0.4, 0.0], [0.7, -0.7]).unwrap();
        let (lo, hi) = if a[0] < b[0] { (a, b) } else { (b, a) };
        assert!((lo[0] + 0.5).abs() < 1e-5 && (lo[1] - 0.1).abs() < 1e-5);
        assert!((hi[0] + 0.37).abs() < 1e-5 && (hi[1] + 0.03).abs() < 1e-5);
        assert!(
            v.clip([0.0, 2.0], [1.0, 0.0]).is_none(),
            "a line above the view"
        );
    }
}
