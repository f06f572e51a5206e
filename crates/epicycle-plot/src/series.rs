//! What charts draw and how: [`Series`] and their [`Style`], the [`PALETTE`], and the
//! point and axis helpers every chart shares (ranges, decimation, clipping, tick labels).

use crate::figure::{PlotError, Result as PlotResult};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::Path;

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

/// One set of points to draw in a [`Panel`](crate::Panel) (or with [`lines`](crate::lines())).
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
pub(crate) fn tick(v: &f64) -> String {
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
pub(crate) fn clip_y(pts: &[(f64, f64)], lo: f64, hi: f64) -> Vec<Vec<(f64, f64)>> {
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

pub(crate) fn rgb(s: &Series, i: usize) -> RGBColor {
    let (r, g, b) = s.colour.unwrap_or(PALETTE[i % PALETTE.len()]);
    RGBColor(r, g, b)
}

/// Finite (min, max) of `v`, widened when flat.
pub(crate) fn range(v: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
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
pub(crate) fn decimate(x: &[f64], y: &[f64], buckets: usize) -> Vec<(f64, f64)> {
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

/// How the points of a `Dots` (filled) or `Circles` (open) series in `c` are drawn.
pub(crate) fn point_style(style: Style, c: RGBColor) -> ShapeStyle {
    match style {
        Style::Dots(_) => c.filled(),
        _ => c.stroke_width(2),
    }
}

/// A legend's sample of a series drawn in `style` and `c`: a line from `x0` to `x1` at
/// `y`, or a point half-way.
pub(crate) fn swatch<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    style: Style,
    c: RGBColor,
    (x0, x1): (i32, i32),
    y: i32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    match style {
        Style::Line(w) => area.draw(&PathElement::new(
            vec![(x0, y), (x1, y)],
            c.stroke_width(w.max(2)),
        )),
        Style::Dots(r) | Style::Circles(r) => area.draw(&Circle::new(
            ((x0 + x1) / 2, y),
            r.clamp(2, 6),
            point_style(style, c),
        )),
    }
}

/// Draw the points of `pts` that are `visible` as circles of radius `r` in `style`.
pub(crate) fn draw_points<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    pts: &[(f64, f64)],
    visible: impl Fn(&(f64, f64)) -> bool,
    r: u32,
    style: ShapeStyle,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart.draw_series(
        pts.iter()
            .filter(|p| visible(p))
            .map(|&p| Circle::new(p, r, style)),
    )?;
    Ok(())
}

/// That series `s` of the figure at `path` has as many x values as y values.
pub(crate) fn check_length(path: &Path, s: &Series) -> PlotResult<()> {
    if s.x.len() != s.y.len() {
        return Err(PlotError::LengthMismatch {
            path: path.to_path_buf(),
            label: s.label.clone(),
            x: s.x.len(),
            y: s.y.len(),
        });
    }
    Ok(())
}
