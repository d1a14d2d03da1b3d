//! Pictures drawn with plotters: PNG or SVG, chosen by the output file's extension (and
//! animated GIFs, [`animation`]), with a
//! bundled font (DejaVu Sans, `assets/fonts/`) so that no system font or C library is needed.

pub mod animation;
pub mod arm;
pub mod curves;
pub mod episode;
pub mod frame;
pub mod maze;
pub mod task_bars;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::{
    BitMapBackend, DrawingArea, DrawingAreaErrorKind, DrawingBackend, IntoDrawingArea, SVGBackend,
};
use plotters::style::{register_font, FontStyle};

pub use animation::{write_gif, FrameArea};
pub use arm::{
    draw_side_view, write_agent_pick_place_gif, write_pick_place_gif, ArmFrame, SideView,
};
pub use episode::{draw_decomposition, record_episode, write_episode_gif, EpisodeTrace};
pub use frame::{maze_frame, pick_place_frame, RgbImage};
pub use maze::{draw_maze, draw_maze_on, MazeChart};

/// Colours of data series (subpolicies, report groups): Tableau 10, then two more.
const PALETTE: [plotters::style::RGBColor; 12] = {
    use plotters::style::RGBColor as C;
    [
        C(31, 119, 180),
        C(214, 39, 40),
        C(44, 160, 44),
        C(255, 127, 14),
        C(148, 103, 189),
        C(140, 86, 75),
        C(227, 119, 194),
        C(127, 127, 127),
        C(188, 189, 34),
        C(23, 190, 207),
        C(0, 0, 128),
        C(128, 64, 0),
    ]
};

/// The colour of series `i` (cycling after 12).
pub fn series_color(i: usize) -> plotters::style::RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// The font plotters' "sans-serif" family resolves to.
static BUNDLED_FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Why a picture could not be drawn or written. Display starts with the output file.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The file name does not end in a known picture extension.
    #[error("{file}: unknown picture format, expected a file name ending in .png or .svg")]
    UnknownFormat { file: String },
    /// The bundled font was rejected by the font loader.
    #[error("{file}: the bundled font assets/fonts/DejaVuSans.ttf could not be loaded")]
    Font { file: String },
    /// Drawing or encoding failed.
    #[error("{file}: drawing failed: {message}")]
    Draw { file: String, message: String },
    /// The finished picture could not be moved into place.
    #[error("{file}: cannot write the picture: {error}")]
    Io { file: String, error: std::io::Error },
}

/// Picture file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    /// Raster PNG.
    Png,
    /// Vector SVG (text as SVG text elements).
    Svg,
}

impl ImageFormat {
    /// The format of `path` from its extension (`png` or `svg`, any case).
    pub fn from_path(path: &Path) -> Result<ImageFormat, RenderError> {
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match extension.as_deref() {
            Some("png") => Ok(ImageFormat::Png),
            Some("svg") => Ok(ImageFormat::Svg),
            _ => Err(RenderError::UnknownFormat {
                file: path.display().to_string(),
            }),
        }
    }
}

/// Something that draws itself on any plotters backend.
pub trait Figure {
    /// Picture size (width, height) (pixels).
    fn size(&self) -> (u32, u32);

    /// Draws the figure on `area`, which covers the whole picture.
    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>;
}

/// Registers the bundled font once per process; `false` if it was rejected.
pub(crate) fn bundled_font_registered() -> bool {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    *REGISTERED.get_or_init(|| register_font("sans-serif", FontStyle::Normal, BUNDLED_FONT).is_ok())
}

/// Draws `figure` into `out`, PNG or SVG by its extension. The picture is written to a
/// temporary file beside `out` and renamed, so `out` is never left half-written.
pub fn render(figure: &impl Figure, out: &Path) -> Result<(), RenderError> {
    let file = out.display().to_string();
    let format = ImageFormat::from_path(out)?;
    if !bundled_font_registered() {
        return Err(RenderError::Font { file });
    }
    let partial = partial_path(out);
    let drawn = match format {
        ImageFormat::Png => draw_on(
            BitMapBackend::new(&partial, figure.size()).into_drawing_area(),
            figure,
        ),
        ImageFormat::Svg => draw_on(
            SVGBackend::new(&partial, figure.size()).into_drawing_area(),
            figure,
        ),
    };
    finish(drawn, &partial, out)
}

/// Moves the picture drawn into `partial` to `out` if `drawn` succeeded; removes it if not.
fn finish(drawn: Result<(), String>, partial: &Path, out: &Path) -> Result<(), RenderError> {
    let file = out.display().to_string();
    let result = drawn
        .map_err(|message| RenderError::Draw {
            file: file.clone(),
            message,
        })
        .and_then(|()| {
            std::fs::rename(partial, out).map_err(|error| RenderError::Io { file, error })
        });
    if result.is_err() {
        // The partial file is useless; failing to remove it changes nothing for the caller.
        let _ = std::fs::remove_file(partial);
    }
    result
}

/// Draws `figure` on `area` and flushes it to its file; errors as text.
fn draw_on<DB: DrawingBackend>(
    area: DrawingArea<DB, Shift>,
    figure: &impl Figure,
) -> Result<(), String> {
    figure.draw(&area).map_err(|e| e.to_string())?;
    area.present().map_err(|e| e.to_string())
}

/// `dir/.name.partial.ext` for `dir/name.ext`: same directory (so the rename is atomic) and
/// same extension (the PNG encoder picks its format from it).
pub(crate) fn partial_path(out: &Path) -> PathBuf {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy())
        .unwrap_or_default();
    let extension = out
        .extension()
        .map(|e| e.to_string_lossy())
        .unwrap_or_default();
    out.with_file_name(format!(".{stem}.partial.{extension}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_from_extension() {
        assert_eq!(
            ImageFormat::from_path(Path::new("a/b.PNG")).unwrap(),
            ImageFormat::Png
        );
        assert_eq!(
            ImageFormat::from_path(Path::new("b.svg")).unwrap(),
            ImageFormat::Svg
        );
        for bad in ["b.jpg", "b", "png"] {
            let err = ImageFormat::from_path(Path::new(bad)).unwrap_err();
            assert!(err.to_string().starts_with(bad), "{err}");
        }
        assert_eq!(
            partial_path(Path::new("out/m.png")),
            Path::new("out/.m.partial.png")
        );
    }
}
