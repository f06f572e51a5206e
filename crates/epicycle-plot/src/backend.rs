//! The one place a figure meets a file: the embedded font, the size check, and the
//! choice of SVG or PNG backend by the file's extension ([`render`]).

use crate::figure::{Figure, PlotError, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

/// The embedded font (DejaVu Sans).
pub const FONT_BYTES: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

pub(crate) const FONT: &str = "sans-serif";

static FONT_OK: OnceLock<bool> = OnceLock::new();

/// Register the embedded font with plotters (once per process).
pub(crate) fn ensure_font() -> Result<()> {
    let ok = *FONT_OK.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok()
            && plotters::style::register_font(FONT, FontStyle::Bold, FONT_BYTES).is_ok()
    });
    if ok { Ok(()) } else { Err(PlotError::Font) }
}

enum Kind {
    Svg,
    Png,
}

/// Largest side of a figure \[px\]: a PNG's pixels are held in memory (3 bytes each),
/// 800 MB at this size squared.
pub const MAX_SIDE_PX: u32 = 16_384;

pub(crate) fn check_size(path: &Path, fig: &Figure) -> Result<()> {
    if fig.width < 240 || fig.height < 160 {
        return Err(PlotError::NoData {
            path: path.to_path_buf(),
            what: format!(
                "figure {} x {} px is too small (at least 240 x 160)",
                fig.width, fig.height
            ),
        });
    }
    if fig.width > MAX_SIDE_PX || fig.height > MAX_SIDE_PX {
        return Err(PlotError::NoData {
            path: path.to_path_buf(),
            what: format!(
                "figure {} x {} px is too large (at most {MAX_SIDE_PX} px a side)",
                fig.width, fig.height
            ),
        });
    }
    Ok(())
}

fn kind(path: &Path) -> Result<Kind> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .as_deref()
    {
        Some("svg") => Ok(Kind::Svg),
        Some("png") => Ok(Kind::Png),
        _ => Err(PlotError::UnknownFormat {
            path: path.to_path_buf(),
        }),
    }
}

/// A figure's drawing on any plotters backend: what [`render`] draws on the SVG or the
/// PNG backend, returning what it drew (`Out`).
pub(crate) trait Draw {
    /// What the drawing reports (nothing, or the layout drawn).
    type Out;
    /// Draw on `root`; a failure is the backend's message.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<Self::Out, String>;
}

/// Draw `d` on a `fig.width` x `fig.height` figure at `path`, as SVG or PNG by the
/// extension of `path`.
pub(crate) fn render<D: Draw>(path: &Path, fig: &Figure, d: &D) -> Result<D::Out> {
    let r = match kind(path)? {
        Kind::Svg => d.draw(&SVGBackend::new(path, (fig.width, fig.height)).into_drawing_area()),
        Kind::Png => png_file(path, (fig.width, fig.height), |a| d.draw(a)),
    };
    r.map_err(|m| PlotError::Draw {
        path: path.to_path_buf(),
        message: m,
    })
}

/// Draws with `draw` on a bitmap of `size` and writes it to `path` as an 8-bit RGB PNG,
/// deflated at zlib's default level with adaptive row filters: plotters' own writer uses
/// the fastest deflate, whose files of these line figures are about three times larger.
fn png_file<T>(
    path: &Path,
    (w, h): (u32, u32),
    draw: impl FnOnce(
        &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    ) -> std::result::Result<T, String>,
) -> std::result::Result<T, String> {
    let mut buf = vec![0u8; w as usize * h as usize * 3];
    let out = {
        let area = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        draw(&area)?
    };
    let file = std::fs::File::create(path).map_err(|e| e.to_string())?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Default);
    enc.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
    let mut writer = enc.write_header().map_err(|e| e.to_string())?;
    writer.write_image_data(&buf).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())?;
    Ok(out)
}
