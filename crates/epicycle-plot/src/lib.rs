//! # epicycle-plot
//!
//! Figures for signal analysis and model results, as SVG or PNG (chosen by the file
//! extension), drawn with plotters and an embedded DejaVu Sans font (no system library, no
//! font lookup: `fonts/DejaVuSans.ttf`, licence in `fonts/LICENSE`).
//!
//! | function | figure |
//! |---|---|
//! | [`waveform`] | time history, min/max-decimated to the pixel width |
//! | [`spectrum`] | amplitude (or dB) against frequency, with labelled vertical [`Marker`]s |
//! | [`envelope_spectrum`] | the same, titled and coloured for an envelope spectrum |
//! | [`spectrogram`] | STFT heat map in dB with a colour bar |
//! | [`lines`] | several [`Series`] (lines, dots or circles) with a legend |
//! | [`panels`] | stacked [`Panel`]s of series sharing the x axis |
//! | [`chart_grid`] | rows of [`Chart`]s with their own axes (overview and zooms), found and absent [`Mark`]s with labels that never overlap, notes, shaded spans; returns the [`Layout`] drawn |
//!
//! The functions take plain slices (Hz, s, and the values to draw), so they can plot
//! analysis results and simulation outputs alike. Axis labels carry units: pass them
//! in the labels (`"acceleration [g]"`).

#![warn(missing_docs)]

pub mod charts;
pub use charts::{Chart, ChartLayout, Layout, Level, Mark, MarkKind, Span, TextBox, chart_grid};

use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontTransform;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// The embedded font (DejaVu Sans).
pub const FONT_BYTES: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

const FONT: &str = "sans-serif";

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The extension is neither `.svg` nor `.png`.
    #[error("{}: unknown figure format (use .svg or .png)", path.display())]
    UnknownFormat {
        /// The file asked for.
        path: std::path::PathBuf,
    },
    /// Nothing to draw.
    #[error("{}: nothing to draw ({what})", path.display())]
    NoData {
        /// The file asked for.
        path: std::path::PathBuf,
        /// What was empty or invalid.
        what: String,
    },
    /// The drawing backend failed (e.g. the file could not be written).
    #[error("{}: drawing failed: {message}", path.display())]
    Draw {
        /// The file asked for.
        path: std::path::PathBuf,
        /// The backend's message.
        message: String,
    },
    /// A series has different numbers of x and y values.
    #[error("{}: series `{label}` has {x} x values but {y} y values", path.display())]
    LengthMismatch {
        /// The file asked for.
        path: std::path::PathBuf,
        /// The series' label.
        label: String,
        /// Number of x values.
        x: usize,
        /// Number of y values.
        y: usize,
    },
    /// The embedded font could not be registered.
    #[error("the embedded font could not be loaded")]
    Font,
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, PlotError>;

/// Size and text of a figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title above the plot.
    pub title: String,
    /// Horizontal axis label, with unit.
    pub x_label: String,
    /// Vertical axis label, with unit.
    pub y_label: String,
    /// Width \[px\].
    pub width: u32,
    /// Height \[px\].
    pub height: u32,
}

impl Figure {
    /// A 1200 x 600 px figure.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Figure {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            width: 1200,
            height: 600,
        }
    }
}

/// A vertical line at a frequency, with a text label (an expected kinematic line).
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Position \[Hz\] (or whatever the x axis is).
    pub x: f64,
    /// Text drawn beside the line.
    pub label: String,
}

static FONT_OK: OnceLock<bool> = OnceLock::new();

/// Register the embedded font with plotters (once per process).
fn ensure_font() -> Result<()> {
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

fn check_size(path: &Path, fig: &Figure) -> Result<()> {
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

/// Finite (min, max) of `v`, widened when flat.
fn range(v: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in v.filter(|x| x.is_finite()) {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if lo > hi {
        return None;
    }
    if hi - lo < 1e-12 * (hi.abs() + lo.abs()).max(1e-300) {
        let d = if hi == 0.0 { 1.0 } else { 0.1 * hi.abs() };
        return Some((lo - d, hi + d));
    }
    Some((lo, hi))
}

/// `lo..hi` as an axis range: both ends finite, `hi > lo` and their difference finite.
/// plotters' tick search does not end on a range that is not (an infinite floor, a span
/// of values near `f64::MAX`), so every chart checks its ranges here first.
pub(crate) fn axis_span(lo: f64, hi: f64) -> std::result::Result<(f64, f64), String> {
    if lo.is_finite() && hi.is_finite() && hi > lo && (hi - lo).is_finite() {
        Ok((lo, hi))
    } else {
        Err(format!(
            "the axis range {lo:e}..{hi:e} is not a finite span (values too large to draw)"
        ))
    }
}

/// Reduce a polyline to at most `2 * buckets` points keeping each bucket's min and max.
fn decimate(x: &[f64], y: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let n = x.len().min(y.len());
    if n <= 4 * buckets {
        return x.iter().zip(y).map(|(&a, &b)| (a, b)).collect();
    }
    let mut out = Vec::with_capacity(2 * buckets);
    for b in 0..buckets {
        let (i0, i1) = (
            b * n / buckets,
            ((b + 1) * n / buckets).max(b * n / buckets + 1),
        );
        let seg = &y[i0..i1];
        let (mut imin, mut imax) = (i0, i0);
        for (k, v) in seg.iter().enumerate() {
            if *v < y[imin] {
                imin = i0 + k;
            }
            if *v > y[imax] {
                imax = i0 + k;
            }
        }
        let (a, c) = if imin < imax {
            (imin, imax)
        } else {
            (imax, imin)
        };
        out.push((x[a], y[a]));
        if c != a {
            out.push((x[c], y[c]));
        }
    }
    out
}

fn line_chart<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &Figure,
    pts: &[(f64, f64)],
    colour: RGBColor,
    markers: &[Marker],
    y_floor: Option<f64>,
) -> std::result::Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| format!("{x:?}");
    root.fill(&WHITE).map_err(e)?;
    let (x0, x1) = range(pts.iter().map(|p| p.0)).ok_or("no finite x")?;
    let (mut y0, y1) = range(pts.iter().map(|p| p.1)).ok_or("no finite y")?;
    if let Some(f) = y_floor.filter(|f| f.is_finite() && *f < y1) {
        y0 = y0.max(f);
    }
    let pad = 0.05 * (y1 - y0);
    let (y0, y1) = axis_span(
        y0 - pad,
        y1 + if markers.is_empty() {
            pad
        } else {
            0.35 * (y1 - y0)
        },
    )?;
    let (x0, x1) = axis_span(x0, x1)?;
    let mut chart = ChartBuilder::on(root)
        .caption(&fig.title, (FONT, 24))
        .margin(14)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(&fig.x_label)
        .y_desc(&fig.y_label)
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(e)?;
    let clipped: Vec<(f64, f64)> = pts.iter().map(|&(x, y)| (x, y.max(y0))).collect();
    chart
        .draw_series(LineSeries::new(clipped, colour.stroke_width(1)))
        .map_err(e)?;
    let mut ms: Vec<&Marker> = markers.iter().filter(|m| m.x >= x0 && m.x <= x1).collect();
    ms.sort_by(|a, b| a.x.total_cmp(&b.x));
    let px_per_x = (fig.width as f64 - 110.0) / (x1 - x0);
    let mut last_label_px = f64::NEG_INFINITY;
    let red = RGBColor(200, 30, 30);
    for m in ms {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(m.x, y0), (m.x, y1)],
                red.mix(0.45).stroke_width(1),
            )))
            .map_err(e)?;
        let px = (m.x - x0) * px_per_x;
        if px - last_label_px >= 15.0 {
            let style = (FONT, 13)
                .into_font()
                .transform(FontTransform::Rotate90)
                .color(&red);
            chart
                .draw_series(std::iter::once(Text::new(
                    format!(" {}", m.label),
                    (m.x, y1),
                    style,
                )))
                .map_err(e)?;
            last_label_px = px;
        }
    }
    root.present().map_err(e)?;
    Ok(())
}

fn render_line(
    path: &Path,
    fig: &Figure,
    pts: &[(f64, f64)],
    colour: RGBColor,
    markers: &[Marker],
    floor: Option<f64>,
) -> Result<()> {
    ensure_font()?;
    check_size(path, fig)?;
    if pts
        .iter()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .count()
        < 2
    {
        return Err(PlotError::NoData {
            path: path.to_path_buf(),
            what: "fewer than two finite points".into(),
        });
    }
    let r = match kind(path)? {
        Kind::Svg => line_chart(
            &SVGBackend::new(path, (fig.width, fig.height)).into_drawing_area(),
            fig,
            pts,
            colour,
            markers,
            floor,
        ),
        Kind::Png => png_file(path, (fig.width, fig.height), |a| {
            line_chart(a, fig, pts, colour, markers, floor)
        }),
    };
    r.map_err(|m| PlotError::Draw {
        path: path.to_path_buf(),
        message: m,
    })
}

/// Time history of `samples` at `fs_hz`, starting at 0 s. Long signals are reduced to
/// the min and max of each pixel column, so peaks stay visible.
pub fn waveform(path: &Path, fig: &Figure, fs_hz: f64, samples: &[f64]) -> Result<()> {
    if !(fs_hz.is_finite() && fs_hz > 0.0) {
        return Err(PlotError::NoData {
            path: path.to_path_buf(),
            what: format!("sampling rate {fs_hz} Hz"),
        });
    }
    let t: Vec<f64> = (0..samples.len()).map(|i| i as f64 / fs_hz).collect();
    let pts = decimate(&t, samples, fig.width as usize);
    render_line(path, fig, &pts, RGBColor(20, 70, 160), &[], None)
}

/// Spectrum `values` (amplitude or dB, as labelled) at `freq_hz`, with labelled vertical
/// markers. Values below `floor` (e.g. -140 dB) are clipped so the axis stays readable.
pub fn spectrum(
    path: &Path,
    fig: &Figure,
    freq_hz: &[f64],
    values: &[f64],
    markers: &[Marker],
    floor: Option<f64>,
) -> Result<()> {
    let pts = decimate(freq_hz, values, fig.width as usize);
    render_line(path, fig, &pts, RGBColor(20, 70, 160), markers, floor)
}

/// Envelope spectrum: as [`spectrum`], drawn in green.
pub fn envelope_spectrum(
    path: &Path,
    fig: &Figure,
    freq_hz: &[f64],
    values: &[f64],
    markers: &[Marker],
    floor: Option<f64>,
) -> Result<()> {
    let pts = decimate(freq_hz, values, fig.width as usize);
    render_line(path, fig, &pts, RGBColor(20, 120, 50), markers, floor)
}

/// A spectrogram to draw: `values_db[frame * n_bins + bin]`, frame `i` at `times_s[i]`,
/// bin `k` at `k * df_hz`.
#[derive(Debug, Clone, Copy)]
pub struct Heatmap<'a> {
    /// Frame centre times \[s\].
    pub times_s: &'a [f64],
    /// Bin spacing \[Hz\].
    pub df_hz: f64,
    /// Bins per frame.
    pub n_bins: usize,
    /// Values \[dB\], frame-major.
    pub values_db: &'a [f64],
    /// Highest frequency to show \[Hz\] (`None` = all).
    pub max_freq_hz: Option<f64>,
    /// Dynamic range shown below the maximum \[dB\] (e.g. 80).
    pub range_db: f64,
}

/// Viridis-like colour map, `v` in [0, 1].
pub fn colour_map(v: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let v = if v.is_finite() {
        v.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let s = v * (STOPS.len() - 1) as f64;
    let i = (s.floor() as usize).min(STOPS.len() - 2);
    let f = s - i as f64;
    let lerp = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

fn heat_chart<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &Figure,
    h: &Heatmap,
    bar_label: &str,
) -> std::result::Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| format!("{x:?}");
    root.fill(&WHITE).map_err(e)?;
    let n_frames = h.times_s.len();
    let fmax = h
        .max_freq_hz
        .unwrap_or(f64::INFINITY)
        .min((h.n_bins - 1) as f64 * h.df_hz);
    let nb = ((fmax / h.df_hz).floor() as usize + 1).min(h.n_bins);
    let vmax = h
        .values_db
        .iter()
        .cloned()
        .filter(|v| v.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    let vmin = vmax - h.range_db;
    // pool to at most ~ one cell per 2 pixels, taking the max
    let (cols, rows) = (
        n_frames.min(fig.width as usize / 2),
        nb.min(fig.height as usize / 2),
    );
    let dt = if n_frames > 1 {
        (h.times_s[n_frames - 1] - h.times_s[0]) / (n_frames - 1) as f64
    } else {
        1.0
    };
    let (t0, t1) = axis_span(h.times_s[0] - dt / 2.0, h.times_s[n_frames - 1] + dt / 2.0)?;
    let (f0, f1) = axis_span(0.0, nb as f64 * h.df_hz)?;
    let (vmin, vmax) = axis_span(vmin, vmax).map_err(|m| format!("colour bar: {m}"))?;
    let (main, bar) = root.split_horizontally(fig.width - 120);
    let mut chart = ChartBuilder::on(&main)
        .caption(&fig.title, (FONT, 24))
        .margin(14)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(t0..t1, f0..f1)
        .map_err(e)?;
    // One precision per axis (`500`, not `500.0`; `0.5, 1.0`, not `0.5, 1`).
    let (xf, yf) = (charts::axis_format(t0, t1), charts::axis_format(f0, f1));
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(&fig.x_label)
        .y_desc(&fig.y_label)
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .draw()
        .map_err(e)?;
    let mut cells = Vec::with_capacity(cols * rows);
    for c in 0..cols {
        let (i0, i1) = (
            c * n_frames / cols,
            ((c + 1) * n_frames / cols).max(c * n_frames / cols + 1),
        );
        for r in 0..rows {
            let (k0, k1) = (r * nb / rows, ((r + 1) * nb / rows).max(r * nb / rows + 1));
            let mut v = f64::NEG_INFINITY;
            for i in i0..i1 {
                for k in k0..k1 {
                    v = v.max(h.values_db[i * h.n_bins + k]);
                }
            }
            let colour = colour_map((v - vmin) / (vmax - vmin));
            let (xa, xb) = (
                t0 + (t1 - t0) * c as f64 / cols as f64,
                t0 + (t1 - t0) * (c + 1) as f64 / cols as f64,
            );
            let (ya, yb) = (
                f0 + (f1 - f0) * r as f64 / rows as f64,
                f0 + (f1 - f0) * (r + 1) as f64 / rows as f64,
            );
            cells.push(Rectangle::new([(xa, ya), (xb, yb)], colour.filled()));
        }
    }
    chart.draw_series(cells).map_err(e)?;
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(50)
        .margin_bottom(64)
        .margin_right(10)
        .y_label_area_size(0)
        .right_y_label_area_size(60)
        .build_cartesian_2d(0.0..1.0, vmin..vmax)
        .map_err(e)?;
    let bf = charts::axis_format(vmin, vmax);
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(bar_label)
        .y_label_formatter(&bf)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .draw()
        .map_err(e)?;
    let steps = 100;
    cb.draw_series((0..steps).map(|i| {
        let a = vmin + (vmax - vmin) * i as f64 / steps as f64;
        let b = vmin + (vmax - vmin) * (i + 1) as f64 / steps as f64;
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            colour_map(i as f64 / (steps - 1) as f64).filled(),
        )
    }))
    .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

/// Spectrogram as a heat map (time across, frequency up) with a colour bar labelled
/// `bar_label` (e.g. `"amplitude [dB re 1 g]"`).
pub fn spectrogram(path: &Path, fig: &Figure, h: &Heatmap, bar_label: &str) -> Result<()> {
    ensure_font()?;
    check_size(path, fig)?;
    let nd = |what: String| PlotError::NoData {
        path: path.to_path_buf(),
        what,
    };
    if h.times_s.is_empty() || h.n_bins < 2 || h.values_db.len() != h.times_s.len() * h.n_bins {
        return Err(nd(format!(
            "{} frames x {} bins but {} values",
            h.times_s.len(),
            h.n_bins,
            h.values_db.len()
        )));
    }
    if !(h.df_hz > 0.0 && h.range_db > 0.0 && h.values_db.iter().any(|v| v.is_finite())) {
        return Err(nd("no finite values, or a non-positive df or range".into()));
    }
    let r = match kind(path)? {
        Kind::Svg => heat_chart(
            &SVGBackend::new(path, (fig.width, fig.height)).into_drawing_area(),
            fig,
            h,
            bar_label,
        ),
        Kind::Png => png_file(path, (fig.width, fig.height), |a| {
            heat_chart(a, fig, h, bar_label)
        }),
    };
    r.map_err(|m| PlotError::Draw {
        path: path.to_path_buf(),
        message: m,
    })
}

/// How a [`Series`] is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A solid line of the given width \[px\] (long series are min/max-decimated).
    Line(u32),
    /// Filled dots of the given radius \[px\].
    Dots(u32),
    /// Open circles of the given radius \[px\].
    Circles(u32),
}

/// One set of points to draw in a [`Panel`] (or with [`lines`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Series<'a> {
    /// Text in the legend (series with equal labels share one entry; empty: no entry).
    pub label: String,
    /// Horizontal positions.
    pub x: &'a [f64],
    /// Vertical positions, as many as `x`. Non-finite values break a line.
    pub y: &'a [f64],
    /// Line, dots or circles.
    pub style: Style,
    /// Colour as RGB (`None`: the next colour of the palette).
    pub colour: Option<(u8, u8, u8)>,
    /// Write the label beside the last visible point instead of in the legend.
    pub label_at_end: bool,
}

impl<'a> Series<'a> {
    /// A series in the palette's next colour, labelled in the legend.
    pub fn new(label: impl Into<String>, x: &'a [f64], y: &'a [f64], style: Style) -> Self {
        Series {
            label: label.into(),
            x,
            y,
            style,
            colour: None,
            label_at_end: false,
        }
    }

    /// The same series in colour `rgb`.
    pub fn colour(mut self, rgb: (u8, u8, u8)) -> Self {
        self.colour = Some(rgb);
        self
    }

    /// The same series with its label written at its last visible point.
    pub fn label_at_end(mut self) -> Self {
        self.label_at_end = true;
        self
    }
}

/// One chart of a multi-panel figure: its series and vertical axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel<'a> {
    /// Title above this panel (empty: none).
    pub title: String,
    /// Vertical axis label, with unit.
    pub y_label: String,
    /// What to draw.
    pub series: Vec<Series<'a>>,
    /// Vertical range (`None`: the data's range); points outside are clipped.
    pub y_range: Option<(f64, f64)>,
}

impl<'a> Panel<'a> {
    /// A panel without title, scaled to its data.
    pub fn new(y_label: impl Into<String>, series: Vec<Series<'a>>) -> Self {
        Panel {
            title: String::new(),
            y_label: y_label.into(),
            series,
            y_range: None,
        }
    }
}

/// Colours given to series without their own (tab10).
pub const PALETTE: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (214, 39, 40),
    (44, 160, 44),
    (255, 127, 14),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
];

/// A tick label: the value with at most six decimals and no trailing zeros
/// (`2000`, `0.25`, not `2000.0` or `-0.0`); exponent notation outside 1e-4..1e7.
fn tick(v: &f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-4..1e7).contains(&a) {
        return format!("{v:e}");
    }
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// The polyline `pts` cut into pieces inside `lo..=hi` (crossings interpolated); non-finite
/// points break it.
fn clip_y(pts: &[(f64, f64)], lo: f64, hi: f64) -> Vec<Vec<(f64, f64)>> {
    let inside = |y: f64| y >= lo && y <= hi;
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let mut prev: Option<(f64, f64)> = None;
    for &(x, y) in pts {
        if !(x.is_finite() && y.is_finite()) {
            if cur.len() > 1 {
                out.push(std::mem::take(&mut cur));
            }
            cur.clear();
            prev = None;
            continue;
        }
        if let Some((px, py)) = prev {
            // entry and exit points of the segment (px,py)-(x,y) through the band
            let at = |yb: f64| {
                let f = (yb - py) / (y - py);
                (px + f * (x - px), yb)
            };
            let (pin, yin) = (inside(py), inside(y));
            if pin {
                if cur.is_empty() {
                    cur.push((px, py));
                }
                if yin {
                    cur.push((x, y));
                } else {
                    let exit = at(if y > hi { hi } else { lo });
                    if cur.last() != Some(&exit) {
                        cur.push(exit);
                    }
                    if cur.len() > 1 {
                        out.push(std::mem::take(&mut cur));
                    }
                    cur.clear();
                }
            } else if yin {
                cur.push(at(if py < lo { lo } else { hi }));
                cur.push((x, y));
            } else if (py < lo && y > hi) || (py > hi && y < lo) {
                out.push(vec![
                    at(if py < lo { lo } else { hi }),
                    at(if py < lo { hi } else { lo }),
                ]);
            }
        } else if inside(y) {
            cur.push((x, y));
        }
        prev = Some((x, y));
    }
    if cur.len() > 1 {
        out.push(cur);
    }
    out
}

fn rgb(s: &Series, i: usize) -> RGBColor {
    let (r, g, b) = s.colour.unwrap_or(PALETTE[i % PALETTE.len()]);
    RGBColor(r, g, b)
}

/// The legend entries: (label, style, colour) of the first series of each label.
fn legend_entries<'s>(panel: &'s Panel) -> Vec<(&'s str, Style, RGBColor)> {
    let mut v: Vec<(&str, Style, RGBColor)> = Vec::new();
    for (i, s) in panel.series.iter().enumerate() {
        if !s.label.is_empty() && !s.label_at_end && !v.iter().any(|e| e.0 == s.label) {
            v.push((&s.label, s.style, rgb(s, i)));
        }
    }
    v
}

fn panels_chart<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &Figure,
    panels: &[Panel],
    (x0, x1): (f64, f64),
    y_ranges: &[(f64, f64)],
) -> std::result::Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| format!("{x:?}");
    root.fill(&WHITE).map_err(e)?;
    let body = if fig.title.is_empty() {
        root.clone()
    } else {
        root.titled(&fig.title, (FONT, 24)).map_err(e)?
    };
    let longest = panels
        .iter()
        .flat_map(legend_entries)
        .map(|l| l.0.chars().count())
        .max();
    let legend_w = longest.map_or(0, |n| (64 + 9 * n as u32).min(fig.width / 3));
    let n = panels.len();
    for (k, (area, p)) in body.split_evenly((n, 1)).iter().zip(panels).enumerate() {
        let last = k + 1 == n;
        let (plot, legend) = area.split_horizontally(area.dim_in_pixel().0 - legend_w);
        let (y0, y1) = axis_span(y_ranges[k].0, y_ranges[k].1)?;
        let (x0, x1) = axis_span(x0, x1)?;
        let mut b = ChartBuilder::on(&plot);
        b.margin(10)
            .x_label_area_size(if last { 50 } else { 30 })
            .y_label_area_size(80);
        if !p.title.is_empty() {
            b.caption(&p.title, (FONT, 18));
        }
        let mut chart = b.build_cartesian_2d(x0..x1, y0..y1).map_err(e)?;
        let mut mesh = chart.configure_mesh();
        mesh.y_desc(&p.y_label)
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .light_line_style(RGBColor(235, 235, 235));
        if last {
            mesh.x_desc(&fig.x_label);
        }
        mesh.draw().map_err(e)?;
        let (px_w, _) = chart.plotting_area().dim_in_pixel();
        for (i, s) in p.series.iter().enumerate() {
            let c = rgb(s, i);
            let pts: Vec<(f64, f64)> = match s.style {
                Style::Line(_) if s.x.windows(2).all(|w| w[0] <= w[1]) => {
                    decimate(s.x, s.y, px_w.max(100) as usize)
                }
                _ => s.x.iter().zip(s.y).map(|(&a, &b)| (a, b)).collect(),
            };
            let visible = |&(x, y): &(f64, f64)| x >= x0 && x <= x1 && y >= y0 && y <= y1;
            let end = match s.style {
                Style::Line(w) => {
                    let pieces = clip_y(&pts, y0, y1);
                    for piece in &pieces {
                        chart
                            .draw_series(LineSeries::new(
                                piece.iter().copied(),
                                c.stroke_width(w.max(1)),
                            ))
                            .map_err(e)?;
                    }
                    pieces.last().and_then(|p| p.last().copied())
                }
                Style::Dots(r) => {
                    chart
                        .draw_series(
                            pts.iter()
                                .filter(|p| visible(p))
                                .map(|&p| Circle::new(p, r, c.filled())),
                        )
                        .map_err(e)?;
                    pts.iter().rev().find(|p| visible(p)).copied()
                }
                Style::Circles(r) => {
                    chart
                        .draw_series(
                            pts.iter()
                                .filter(|p| visible(p))
                                .map(|&p| Circle::new(p, r, c.stroke_width(2))),
                        )
                        .map_err(e)?;
                    pts.iter().rev().find(|p| visible(p)).copied()
                }
            };
            if let (true, Some(at)) = (s.label_at_end && !s.label.is_empty(), end) {
                let style = (FONT, 14)
                    .into_font()
                    .color(&c)
                    .pos(Pos::new(HPos::Right, VPos::Top));
                chart
                    .draw_series(std::iter::once(Text::new(
                        format!("{}  ", s.label),
                        at,
                        style,
                    )))
                    .map_err(e)?;
            }
        }
        for (j, (label, style, c)) in legend_entries(p).into_iter().enumerate() {
            let y = 30 + 24 * j as i32;
            match style {
                Style::Line(w) => legend
                    .draw(&PathElement::new(
                        vec![(8, y), (38, y)],
                        c.stroke_width(w.max(2)),
                    ))
                    .map_err(e)?,
                Style::Dots(r) => legend
                    .draw(&Circle::new((23, y), r.clamp(2, 6), c.filled()))
                    .map_err(e)?,
                Style::Circles(r) => legend
                    .draw(&Circle::new((23, y), r.clamp(2, 6), c.stroke_width(2)))
                    .map_err(e)?,
            }
            let text = (FONT, 15)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Left, VPos::Center));
            legend
                .draw(&Text::new(label.to_string(), (46, y), text))
                .map_err(e)?;
        }
    }
    root.present().map_err(e)?;
    Ok(())
}

/// Several series in one chart, with a legend beside it (outside the data) and the axes
/// labelled by `fig`.
pub fn lines(path: &Path, fig: &Figure, series: &[Series]) -> Result<()> {
    panels(
        path,
        fig,
        &[Panel::new(fig.y_label.clone(), series.to_vec())],
    )
}

/// Panels stacked top to bottom, sharing the x axis (labelled by `fig.x_label` under the
/// bottom panel; `fig.y_label` is not used, each panel has its own). Each panel has its
/// legend on its right, outside the data.
pub fn panels(path: &Path, fig: &Figure, panels: &[Panel]) -> Result<()> {
    ensure_font()?;
    check_size(path, fig)?;
    let nd = |what: String| PlotError::NoData {
        path: path.to_path_buf(),
        what,
    };
    if panels.is_empty() {
        return Err(nd("no panels".into()));
    }
    if fig.height / (panels.len() as u32) < 120 {
        return Err(nd(format!(
            "{} panels do not fit in {} px",
            panels.len(),
            fig.height
        )));
    }
    let mut y_ranges = Vec::with_capacity(panels.len());
    for (k, p) in panels.iter().enumerate() {
        if p.series.is_empty() {
            return Err(nd(format!("panel {} has no series", k + 1)));
        }
        for s in &p.series {
            if s.x.len() != s.y.len() {
                return Err(PlotError::LengthMismatch {
                    path: path.to_path_buf(),
                    label: s.label.clone(),
                    x: s.x.len(),
                    y: s.y.len(),
                });
            }
            if s.x.is_empty() {
                return Err(nd(format!("series `{}` is empty", s.label)));
            }
        }
        let yr = match p.y_range {
            Some((lo, hi)) if lo.is_finite() && hi.is_finite() && lo < hi => (lo, hi),
            Some((lo, hi)) => return Err(nd(format!("y range {lo}..{hi}"))),
            None => {
                let (lo, hi) = range(
                    p.series
                        .iter()
                        .flat_map(|s| s.x.iter().zip(s.y.iter()))
                        .filter(|(x, _)| x.is_finite())
                        .map(|(_, y)| *y),
                )
                .ok_or_else(|| nd(format!("panel {} has no finite point", k + 1)))?;
                let pad = 0.05 * (hi - lo);
                (lo - pad, hi + pad)
            }
        };
        y_ranges.push(yr);
    }
    let xr = range(
        panels
            .iter()
            .flat_map(|p| p.series.iter())
            .flat_map(|s| s.x.iter().zip(s.y.iter()))
            .filter(|(_, y)| y.is_finite())
            .map(|(x, _)| *x),
    )
    .ok_or_else(|| nd("no finite x".into()))?;
    let r = match kind(path)? {
        Kind::Svg => panels_chart(
            &SVGBackend::new(path, (fig.width, fig.height)).into_drawing_area(),
            fig,
            panels,
            xr,
            &y_ranges,
        ),
        Kind::Png => png_file(path, (fig.width, fig.height), |a| {
            panels_chart(a, fig, panels, xr, &y_ranges)
        }),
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh directory for one test (removed when the guard drops) and a function naming
    /// files in it.
    fn scratch() -> (tempfile::TempDir, impl Fn(&str) -> std::path::PathBuf) {
        let d = tempfile::Builder::new()
            .prefix("epicycle-plot-")
            .tempdir()
            .expect("create a temporary directory");
        let p = d.path().to_path_buf();
        (d, move |name| p.join(name))
    }

    #[test]
    fn all_figures_in_both_formats() {
        let (_dir, out) = scratch();
        let fs = 2000.0;
        let x: Vec<f64> = (0..20_000)
            .map(|i| (i as f64 * 0.3).sin() + 0.2 * (i as f64 * 0.05).cos())
            .collect();
        let f: Vec<f64> = (0..500).map(|k| k as f64).collect();
        let db: Vec<f64> = f
            .iter()
            .map(|v| -60.0 + 40.0 * (-(v - 142.5f64).powi(2) / 4.0).exp())
            .collect();
        let markers = vec![
            Marker {
                x: 142.48,
                label: "fm".into(),
            },
            Marker {
                x: 284.96,
                label: "2fm".into(),
            },
            Marker {
                x: 286.0,
                label: "hidden, too close".into(),
            },
        ];
        let times: Vec<f64> = (0..50).map(|i| i as f64 * 0.1).collect();
        let vals: Vec<f64> = (0..50 * 65)
            .map(|i| -((i % 65) as f64 - (i / 65) as f64).abs())
            .collect();
        for ext in ["svg", "png"] {
            let p = out(&format!("w.{ext}"));
            waveform(
                &p,
                &Figure::new("Waveform", "time [s]", "acceleration [g]"),
                fs,
                &x,
            )
            .unwrap();
            assert!(std::fs::metadata(&p).unwrap().len() > 1000);
            let p = out(&format!("s.{ext}"));
            spectrum(
                &p,
                &Figure::new("Spectrum", "frequency [Hz]", "amplitude [dB re 1 g]"),
                &f,
                &db,
                &markers,
                None,
            )
            .unwrap();
            let p = out(&format!("e.{ext}"));
            envelope_spectrum(
                &p,
                &Figure::new("Envelope", "frequency [Hz]", "amplitude [g]"),
                &f,
                &db,
                &[],
                None,
            )
            .unwrap();
            let p = out(&format!("g.{ext}"));
            let h = Heatmap {
                times_s: &times,
                df_hz: 10.0,
                n_bins: 65,
                values_db: &vals,
                max_freq_hz: None,
                range_db: 60.0,
            };
            spectrogram(
                &p,
                &Figure::new("Spectrogram", "time [s]", "frequency [Hz]"),
                &h,
                "amplitude [dB]",
            )
            .unwrap();
        }
        let svg = std::fs::read_to_string(out("s.svg")).unwrap();
        assert!(svg.contains("fm") && svg.contains("2fm") && !svg.contains("hidden"));
        assert!(svg.contains("frequency [Hz]") && svg.contains("Spectrum"));
    }

    #[test]
    fn bad_requests_are_errors() {
        let (_dir, out) = scratch();
        let e = waveform(&out("x.jpg"), &Figure::new("", "", ""), 1.0, &[1.0, 2.0]).unwrap_err();
        assert!(matches!(e, PlotError::UnknownFormat { .. }));
        let e = spectrum(
            &out("x.svg"),
            &Figure::new("", "", ""),
            &[1.0],
            &[1.0],
            &[],
            None,
        )
        .unwrap_err();
        assert!(matches!(e, PlotError::NoData { .. }));
        let h = Heatmap {
            times_s: &[0.0],
            df_hz: 1.0,
            n_bins: 4,
            values_db: &[1.0],
            max_freq_hz: None,
            range_db: 60.0,
        };
        assert!(spectrogram(&out("x.png"), &Figure::new("", "", ""), &h, "").is_err());
        let tiny = Figure {
            width: 10,
            ..Figure::new("", "", "")
        };
        let e = waveform(&out("t.png"), &tiny, 1.0, &[1.0, 2.0]).unwrap_err();
        assert!(e.to_string().contains("too small"), "{e}");
    }

    /// Width and height from a PNG file's IHDR chunk.
    fn png_size(p: &Path) -> (u32, u32) {
        let b = std::fs::read(p).unwrap();
        assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "{}: not a PNG", p.display());
        assert_eq!(&b[12..16], b"IHDR");
        let be = |k: usize| u32::from_be_bytes([b[k], b[k + 1], b[k + 2], b[k + 3]]);
        (be(16), be(20))
    }

    #[test]
    fn lines_and_panels_in_both_formats() {
        let (_dir, out) = scratch();
        let x: Vec<f64> = (0..5000).map(|i| i as f64 * 1e-3).collect();
        let a: Vec<f64> = x.iter().map(|t| (40.0 * t).sin()).collect();
        let b: Vec<f64> = x.iter().map(|t| 3.0 * t).collect();
        let dx: Vec<f64> = (0..20).map(|i| i as f64 * 0.25).collect();
        let dy: Vec<f64> = dx.iter().map(|t| 0.5 * t.cos()).collect();
        for ext in ["svg", "png"] {
            let p = out(&format!("l.{ext}"));
            let fig = Figure::new("Two lines", "time [s]", "value [V]");
            lines(
                &p,
                &fig,
                &[
                    Series::new("sine wave", &x, &a, Style::Line(1)),
                    Series::new("ramp 3 V/s", &x, &b, Style::Line(2)).label_at_end(),
                    Series::new("samples", &dx, &dy, Style::Dots(3)).colour((0, 0, 0)),
                ],
            )
            .unwrap();
            assert!(std::fs::metadata(&p).unwrap().len() > 1000);
            let p = out(&format!("p.{ext}"));
            let fig = Figure {
                height: 900,
                ..Figure::new("Three panels", "time [s]", "")
            };
            let mut top = Panel::new(
                "speed [rpm]",
                vec![Series::new("n", &x, &b, Style::Line(1))],
            );
            top.title = "Speed".into();
            top.y_range = Some((0.0, 10.0));
            panels(
                &p,
                &fig,
                &[
                    top,
                    Panel::new(
                        "current [A]",
                        vec![Series::new("i_a", &x, &a, Style::Line(1))],
                    ),
                    Panel::new(
                        "torque [N m]",
                        vec![Series::new("crossings", &dx, &dy, Style::Circles(5))],
                    ),
                ],
            )
            .unwrap();
        }
        assert_eq!(png_size(&out("l.png")), (1200, 600));
        assert_eq!(png_size(&out("p.png")), (1200, 900));
        let svg = std::fs::read_to_string(out("l.svg")).unwrap();
        assert!(
            svg.contains("sine wave") && svg.contains("ramp 3 V/s") && svg.contains("Two lines")
        );
        assert!(svg.contains("time [s]") && svg.contains("value [V]"));
        let svg = std::fs::read_to_string(out("p.svg")).unwrap();
        for t in [
            "Speed",
            "speed [rpm]",
            "current [A]",
            "torque [N m]",
            "crossings",
        ] {
            assert!(svg.contains(t), "{t}");
        }
        // the x label only under the bottom panel
        assert_eq!(svg.matches("time [s]").count(), 1);
    }

    #[test]
    fn bad_series_are_typed_errors() {
        let (_dir, out) = scratch();
        let fig = Figure::new("", "x", "y");
        let (x, y) = ([0.0, 1.0, 2.0], [1.0, 2.0]);
        for ext in ["svg", "png"] {
            let p = out(&format!("bad.{ext}"));
            let e = lines(&p, &fig, &[Series::new("short", &x, &y, Style::Line(1))]).unwrap_err();
            assert!(
                matches!(e, PlotError::LengthMismatch { x: 3, y: 2, .. }),
                "{e}"
            );
            assert!(e.to_string().contains("short"), "{e}");
            let e = lines(&p, &fig, &[]).unwrap_err();
            assert!(matches!(e, PlotError::NoData { .. }), "{e}");
            let e = lines(&p, &fig, &[Series::new("empty", &[], &[], Style::Line(1))]).unwrap_err();
            assert!(matches!(e, PlotError::NoData { .. }), "{e}");
            let nan = [f64::NAN, f64::NAN];
            let e = lines(
                &p,
                &fig,
                &[Series::new("nan", &x[..2], &nan, Style::Dots(2))],
            )
            .unwrap_err();
            assert!(matches!(e, PlotError::NoData { .. }), "{e}");
            let e = panels(&p, &fig, &[]).unwrap_err();
            assert!(matches!(e, PlotError::NoData { .. }), "{e}");
            let mut bad = Panel::new("y", vec![Series::new("a", &x, &x, Style::Line(1))]);
            bad.y_range = Some((1.0, 1.0));
            assert!(matches!(
                panels(&p, &fig, &[bad]).unwrap_err(),
                PlotError::NoData { .. }
            ));
        }
        let e = lines(
            &out("bad.pdf"),
            &fig,
            &[Series::new("a", &x, &x, Style::Line(1))],
        )
        .unwrap_err();
        assert!(matches!(e, PlotError::UnknownFormat { .. }));
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick(&2000.0), "2000");
        assert_eq!(tick(&-0.0), "0");
        assert_eq!(tick(&0.25), "0.25");
        assert_eq!(tick(&-1.5), "-1.5");
        assert_eq!(tick(&2e8), "2e8");
    }

    #[test]
    fn lines_are_clipped_to_the_band() {
        // 0 -> 4 -> 0 -> -4 through the band 0..2
        let pts = [(0.0, 0.0), (1.0, 4.0), (2.0, 0.0), (3.0, -4.0), (4.0, 4.0)];
        let pieces = clip_y(&pts, 0.0, 2.0);
        assert_eq!(pieces.len(), 3, "{pieces:?}");
        assert_eq!(pieces[0], vec![(0.0, 0.0), (0.5, 2.0)]);
        assert_eq!(pieces[1], vec![(1.5, 2.0), (2.0, 0.0)]);
        assert_eq!(pieces[2], vec![(3.5, 0.0), (3.75, 2.0)]);
        // a NaN breaks the line
        let pieces = clip_y(
            &[
                (0.0, 1.0),
                (1.0, 1.0),
                (2.0, f64::NAN),
                (3.0, 1.0),
                (4.0, 1.0),
            ],
            0.0,
            2.0,
        );
        assert_eq!(pieces.len(), 2);
    }
}
