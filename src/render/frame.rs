//! Frames in memory: an environment's current state as an RGB image, for Gymnasium's
//! `render_mode = "rgb_array"` and for programs that embed the worlds. The same pictures as
//! the GIFs: the mazes from above (walls, regions, goal, the bodies), the stacker from the
//! side (arm, boxes, the current drop's target).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::arm::{ArmFrame, ARM_SIDE};
use super::episode::{captioned_size, draw_captioned_maze, draw_shapes};
use super::{bundled_font_registered, Figure, FrameArea, RenderError};
use crate::env::{Env, PickPlace};
use crate::maze::Maze;
use crate::sim::Shape;

/// An RGB image: `height` rows of `width` pixels of 3 bytes (red, green, blue), row-major
/// from the top left (numpy's `(height, width, 3)` `uint8` layout).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RgbImage {
    /// Width (pixels).
    pub width: u32,
    /// Height (pixels).
    pub height: u32,
    /// `height × width × 3` bytes.
    pub pixels: Vec<u8>,
}

/// Draws into a fresh white image of `size` (width, height) pixels; `draw` gets the whole area.
fn draw_rgb(
    size: (u32, u32),
    draw: impl FnOnce(&FrameArea<'_>) -> Result<(), String>,
) -> Result<RgbImage, RenderError> {
    let error = |message: String| RenderError::Draw {
        file: "an in-memory frame".into(),
        message,
    };
    if !bundled_font_registered() {
        return Err(RenderError::Font {
            file: "an in-memory frame".into(),
        });
    }
    let mut pixels = vec![255u8; size.0 as usize * size.1 as usize * 3];
    {
        let area = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
        draw(&area).map_err(error)?;
        area.present().map_err(|e| error(e.to_string()))?;
    }
    Ok(RgbImage {
        width: size.0,
        height: size.1,
        pixels,
    })
}

/// The maze from above with `shapes` (the bodies, world frame, m) and `caption` under it.
struct MazeFrame<'a> {
    maze: &'a Maze,
    shapes: &'a [Shape],
    caption: &'a str,
}

impl Figure for MazeFrame<'_> {
    fn size(&self) -> (u32, u32) {
        captioned_size(self.maze)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let mut chart = draw_captioned_maze(area, self.maze, self.caption)?;
        draw_shapes(&mut chart, self.shapes)
    }
}

/// A maze environment (`env` in `maze`) as it is now, seen from above, with `caption`.
pub fn maze_frame(maze: &Maze, env: &dyn Env, caption: &str) -> Result<RgbImage, RenderError> {
    let shapes = env.shapes();
    let figure = MazeFrame {
        maze,
        shapes: &shapes,
        caption,
    };
    draw_rgb(figure.size(), |area| {
        figure.draw(area).map_err(|e| e.to_string())
    })
}

/// The pick-and-place environment as it is now, from the side (360 × 360 pixels): the arm,
/// the boxes, the current drop's target, and `caption` at the top left.
pub fn pick_place_frame(env: &PickPlace, caption: &str) -> Result<RgbImage, RenderError> {
    let frame = ArmFrame::of(env, caption.to_owned());
    draw_rgb((ARM_SIDE, ARM_SIDE), |area| frame.draw(area))
}
