//! Animated GIFs: frames drawn one by one through a closure on a plotters drawing area
//! (plotters' `bitmap_gif` backend, the pure-Rust `gif` crate), written atomically.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::{BitMapBackend, DrawingArea, IntoDrawingArea};

use super::{bundled_font_registered, finish, partial_path, RenderError};

/// A bitmap drawing area, as the frame closure of [`write_gif`] receives it.
pub type FrameArea<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// Writes an animated GIF of `frames` frames of `size` (width, height) pixels shown
/// `delay_ms` milliseconds each: `draw(i, area)` draws frame `i` on the whole (not cleared)
/// area and returns drawing errors as text. The file is written beside `out` and renamed,
/// so `out` is never left half-written.
pub fn write_gif(
    out: &Path,
    size: (u32, u32),
    delay_ms: u32,
    frames: usize,
    mut draw: impl FnMut(usize, &FrameArea<'_>) -> Result<(), String>,
) -> Result<(), RenderError> {
    if !bundled_font_registered() {
        return Err(RenderError::Font {
            file: out.display().to_string(),
        });
    }
    let partial = partial_path(out);
    let drawn = (|| -> Result<(), String> {
        let area = BitMapBackend::gif(&partial, size, delay_ms)
            .map_err(|e| e.to_string())?
            .into_drawing_area();
        for i in 0..frames {
            draw(i, &area)?;
            area.present().map_err(|e| e.to_string())?;
        }
        Ok(())
    })();
    finish(drawn, &partial, out)
}
