//! Figures of several charts, each with its own axes: a grid of rows of [`Chart`]s (an
//! overview above, zooms below), with labelled line marks placed so that no two labels
//! overlap, shaded spans, reference levels, text notes and tick labels of one precision
//! per axis. [`chart_grid`] returns the [`Layout`] it drew: every text box it placed and
//! every chart's axis ranges, so tests can check a figure without looking at it.

use crate::backend::{Draw, FONT, check_size, ensure_font, render};
use crate::figure::{Figure, PlotError, Result};
use crate::series::{
    Series, Style, check_length, clip_y, decimate, draw_points, point_style, range, rgb, swatch,
};
use plotters::coord::Shift;
use plotters::coord::ranged1d::{BoldPoints, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// What a [`Mark`] says about its line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MarkKind {
    /// The line is in the data, with its peak at this y value: solid line, filled
    /// triangle at the peak.
    Found {
        /// The peak's y value (e.g. its level in dB).
        y: f64,
    },
    /// The line is expected here but not in the data: dashed line, hollow triangle at
    /// the top.
    Absent,
}

/// A vertical mark at `x` with a label (an expected or found spectral line, an event).
#[derive(Debug, Clone, PartialEq)]
pub struct Mark {
    /// Position on the x axis.
    pub x: f64,
    /// Text at the top of the chart, placed clear of the other labels.
    pub label: String,
    /// Found or absent.
    pub kind: MarkKind,
}

/// A horizontal reference level with a label (e.g. a median background level).
#[derive(Debug, Clone, PartialEq)]
pub struct Level {
    /// Position on the y axis.
    pub y: f64,
    /// Text drawn above the line at the right end.
    pub label: String,
}

/// A shaded interval of the x axis with a label (e.g. where a zoom chart looks).
#[derive(Debug, Clone, PartialEq)]
pub struct Span {
    /// Start and end on the x axis.
    pub from: f64,
    /// End on the x axis.
    pub to: f64,
    /// Text at the top of the span (empty: none).
    pub label: String,
}

/// One chart of a [`chart_grid`]: its axes, series and annotations.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart<'a> {
    /// Title above the chart, left-aligned (empty: none).
    pub title: String,
    /// Horizontal axis label, with unit.
    pub x_label: String,
    /// Vertical axis label, with unit.
    pub y_label: String,
    /// What to draw; labelled series get a legend entry right of the title.
    pub series: Vec<Series<'a>>,
    /// Horizontal range (`None`: the data's range, exactly).
    pub x_range: Option<(f64, f64)>,
    /// Vertical range (`None`: the data's range inside the x range, padded by 5 %).
    /// Points outside are clipped (lines are cut, not drawn along the edge).
    pub y_range: Option<(f64, f64)>,
    /// Vertical marks; the y range grows at the top to hold their labels.
    pub marks: Vec<Mark>,
    /// Horizontal reference levels.
    pub levels: Vec<Level>,
    /// Shaded x intervals.
    pub spans: Vec<Span>,
    /// Lines of text under the title (statistics, window and resolution).
    pub notes: Vec<String>,
}

impl<'a> Chart<'a> {
    /// A chart of `series` with axis labels and nothing else.
    pub fn new(
        x_label: impl Into<String>,
        y_label: impl Into<String>,
        series: Vec<Series<'a>>,
    ) -> Self {
        Chart {
            title: String::new(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series,
            x_range: None,
            y_range: None,
            marks: Vec::new(),
            levels: Vec::new(),
            spans: Vec::new(),
            notes: Vec::new(),
        }
    }
}

/// A text box that [`chart_grid`] drew, in figure pixels (x right, y down).
#[derive(Debug, Clone, PartialEq)]
pub struct TextBox {
    /// The text.
    pub text: String,
    /// Left, top, right, bottom \[px\].
    pub rect: (i32, i32, i32, i32),
}

impl TextBox {
    /// Whether two boxes share any pixel.
    pub fn overlaps(&self, o: &TextBox) -> bool {
        let (a, b) = (self.rect, o.rect);
        a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
    }
}

/// What one chart of a grid shows.
#[derive(Debug, Clone, PartialEq)]
pub struct ChartLayout {
    /// The x axis range drawn.
    pub x_range: (f64, f64),
    /// The y axis range drawn (with the room for mark labels).
    pub y_range: (f64, f64),
    /// The tick labels of the x axis, as drawn.
    pub x_ticks: Vec<String>,
    /// The tick labels of the y axis, as drawn.
    pub y_ticks: Vec<String>,
    /// The plotting area: left, top, right, bottom \[px\].
    pub plot_px: (i32, i32, i32, i32),
    /// Labels of marks that found no place (none when every label is drawn).
    pub unplaced: Vec<String>,
}

/// What [`chart_grid`] drew.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Layout {
    /// Every text box placed by the grid (titles, legends, notes, mark, level and span
    /// labels); tick labels and axis labels are placed by plotters and are not here.
    pub texts: Vec<TextBox>,
    /// Per chart, row by row.
    pub charts: Vec<ChartLayout>,
}

impl Layout {
    /// The first two text boxes that overlap, if any.
    pub fn overlap(&self) -> Option<(&TextBox, &TextBox)> {
        for (i, a) in self.texts.iter().enumerate() {
            for b in &self.texts[i + 1..] {
                if a.overlaps(b) {
                    return Some((a, b));
                }
            }
        }
        None
    }
}

/// Tick positions plotters labels on `lo..hi` (its mesh asks for 11 bold points).
fn key_points(lo: f64, hi: f64) -> Vec<f64> {
    let r: RangedCoordf64 = (lo..hi).into();
    r.key_points(BoldPoints(11))
}

/// Decimals enough to tell every tick of `ticks` apart and print each exactly (at most 9).
pub fn tick_decimals(ticks: &[f64]) -> usize {
    let scale = ticks.iter().fold(0.0f64, |m, t| m.max(t.abs()));
    for d in 0..=9 {
        let f = 10f64.powi(d);
        let tol = 1e-6 + 1e-12 * scale * f;
        if ticks
            .iter()
            .all(|t| ((t * f) - (t * f).round()).abs() <= tol)
        {
            return d as usize;
        }
    }
    9
}

/// The tick label format of an axis over `lo..hi`: every label with the decimals its
/// ticks need (the same for all).
pub(crate) fn axis_format(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let d = tick_decimals(&key_points(lo, hi));
    move |v: &f64| fixed(*v, d)
}

/// A tick label with `d` decimals (no `-0`).
fn fixed(v: f64, d: usize) -> String {
    let s = format!("{v:.d$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

const RED: RGBColor = RGBColor(200, 30, 30);
const GREY: RGBColor = RGBColor(110, 110, 110);

/// Ranges of a chart before the room for mark labels: x exact, y padded.
fn chart_ranges(path: &Path, c: &Chart) -> Result<((f64, f64), (f64, f64))> {
    let nd = |what: String| PlotError::NoData {
        path: path.to_path_buf(),
        what,
    };
    for s in &c.series {
        check_length(path, s)?;
    }
    let xr = match c.x_range {
        Some((lo, hi)) if lo.is_finite() && hi.is_finite() && lo < hi => (lo, hi),
        Some((lo, hi)) => return Err(nd(format!("x range {lo}..{hi}"))),
        None => range(
            c.series
                .iter()
                .flat_map(|s| s.x.iter().zip(s.y))
                .filter(|(_, y)| y.is_finite())
                .map(|(x, _)| *x),
        )
        .ok_or_else(|| nd(format!("chart `{}` has no finite point", c.title)))?,
    };
    let yr = match c.y_range {
        Some((lo, hi)) if lo.is_finite() && hi.is_finite() && lo < hi => (lo, hi),
        Some((lo, hi)) => return Err(nd(format!("y range {lo}..{hi}"))),
        None => {
            let (lo, hi) = range(
                c.series
                    .iter()
                    .flat_map(|s| s.x.iter().zip(s.y))
                    .filter(|(x, _)| **x >= xr.0 && **x <= xr.1)
                    .map(|(_, y)| *y)
                    .chain(c.levels.iter().map(|l| l.y)),
            )
            .ok_or_else(|| {
                nd(format!(
                    "chart `{}` has no finite point in its x range",
                    c.title
                ))
            })?;
            let pad = 0.05 * (hi - lo);
            (lo - pad, hi + pad)
        }
    };
    Ok((xr, yr))
}

/// Charts in rows (each row split evenly among its charts, rows of equal height), under
/// the figure's title. `fig.x_label` and `fig.y_label` are not used: each chart has its
/// own. Returns what was drawn.
pub fn chart_grid(path: &Path, fig: &Figure, rows: &[Vec<Chart>]) -> Result<Layout> {
    ensure_font()?;
    check_size(path, fig)?;
    let nd = |what: String| PlotError::NoData {
        path: path.to_path_buf(),
        what,
    };
    if rows.is_empty() || rows.iter().any(|r| r.is_empty()) {
        return Err(nd("an empty row of charts".into()));
    }
    if fig.height / (rows.len() as u32) < 160 {
        return Err(nd(format!(
            "{} rows of charts do not fit in {} px",
            rows.len(),
            fig.height
        )));
    }
    let mut ranges = Vec::new();
    for r in rows {
        let mut v = Vec::new();
        for c in r {
            v.push(chart_ranges(path, c)?);
        }
        ranges.push(v);
    }
    render(
        path,
        fig,
        &Grid {
            fig,
            rows,
            ranges: &ranges,
        },
    )
}

/// What [`grid`] draws.
struct Grid<'a> {
    fig: &'a Figure,
    rows: &'a [Vec<Chart<'a>>],
    ranges: &'a [Vec<Ranges>],
}

impl Draw for Grid<'_> {
    type Out = Layout;
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<Layout, String> {
        grid(root, self.fig, self.rows, self.ranges)
    }
}

type Ranges = ((f64, f64), (f64, f64));

fn grid<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &Figure,
    rows: &[Vec<Chart>],
    ranges: &[Vec<Ranges>],
) -> std::result::Result<Layout, String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| format!("{x:?}");
    root.fill(&WHITE).map_err(e)?;
    let mut layout = Layout::default();
    let body = if fig.title.is_empty() {
        root.clone()
    } else {
        let style = (FONT, 22).into_font().color(&BLACK);
        let (w, h) = root.estimate_text_size(&fig.title, &style).map_err(e)?;
        let x = (fig.width as i32 - w as i32) / 2;
        root.draw(&Text::new(fig.title.clone(), (x, 8), style))
            .map_err(e)?;
        layout.texts.push(TextBox {
            text: fig.title.clone(),
            rect: (x, 8, x + w as i32, 8 + h as i32),
        });
        root.margin(14 + h, 0, 0, 0)
    };
    let n = rows.len();
    let row_areas = body.split_evenly((n, 1));
    for ((area, row), rr) in row_areas.iter().zip(rows).zip(ranges) {
        let cells = area.split_evenly((1, row.len()));
        for ((cell, c), r) in cells.iter().zip(row).zip(rr) {
            let cl = one_chart(cell, c, *r, &mut layout.texts)?;
            layout.charts.push(cl);
        }
    }
    root.present().map_err(e)?;
    Ok(layout)
}

/// Greedy placement of label widths at pixel centres into levels: each label takes the
/// lowest level where it keeps `gap` px from the others. Returns each label's (level,
/// left px) or `None` past `max_levels`.
fn place(
    items: &[(i32, i32)],
    lo: i32,
    hi: i32,
    gap: i32,
    max_levels: usize,
) -> Vec<Option<(usize, i32)>> {
    let mut taken: Vec<Vec<(i32, i32)>> = vec![Vec::new(); max_levels];
    items
        .iter()
        .map(|&(centre, w)| {
            let left = (centre - w / 2).clamp(lo, (hi - w).max(lo));
            let (a, b) = (left - gap, left + w + gap);
            (0..max_levels)
                .find(|&l| taken[l].iter().all(|&(x0, x1)| b <= x0 || a >= x1))
                .map(|l| {
                    taken[l].push((left, left + w));
                    (l, left)
                })
        })
        .collect()
}

/// The header of chart `c` in `cell`: the title and the legend on one line, the notes
/// below; their text boxes pushed to `texts`. Returns its height [px].
fn header<DB: DrawingBackend>(
    cell: &DrawingArea<DB, Shift>,
    c: &Chart,
    texts: &mut Vec<TextBox>,
) -> std::result::Result<i32, String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| format!("{x:?}");
    let (base_x, base_y) = cell.get_base_pixel();
    let (cw, _) = cell.dim_in_pixel();
    let title_style = (FONT, 17).into_font().color(&BLACK);
    let note_style = (FONT, 14).into_font().color(&RGBColor(60, 60, 60));
    let legend_style = (FONT, 14).into_font().color(&BLACK);
    let mut header_h = 6;
    let line_h = 20;
    let mut legend: Vec<(String, Style, RGBColor)> = Vec::new();
    for (i, s) in c.series.iter().enumerate() {
        if !s.label.is_empty() && !legend.iter().any(|l| l.0 == s.label) {
            legend.push((s.label.clone(), s.style, rgb(s, i)));
        }
    }
    if !c.title.is_empty() || !legend.is_empty() {
        let (tx, ty) = (base_x + 90, base_y + header_h);
        if !c.title.is_empty() {
            let (w, h) = cell.estimate_text_size(&c.title, &title_style).map_err(e)?;
            cell.draw(&Text::new(
                c.title.clone(),
                (90, header_h),
                title_style.clone(),
            ))
            .map_err(e)?;
            texts.push(TextBox {
                text: c.title.clone(),
                rect: (tx, ty, tx + w as i32, ty + h as i32),
            });
        }
        // Legend entries from the right edge leftwards.
        let mut right = cw as i32 - 14;
        for (label, style, colour) in legend.iter().rev() {
            let (w, h) = cell.estimate_text_size(label, &legend_style).map_err(e)?;
            let left = right - w as i32;
            let y = header_h + 1;
            cell.draw(&Text::new(label.clone(), (left, y), legend_style.clone()))
                .map_err(e)?;
            let ym = y + h as i32 / 2;
            swatch(cell, *style, *colour, (left - 34, left - 6), ym).map_err(e)?;
            texts.push(TextBox {
                text: label.clone(),
                rect: (
                    base_x + left - 34,
                    base_y + y,
                    base_x + left + w as i32,
                    base_y + y + h as i32,
                ),
            });
            right = left - 52;
        }
        header_h += line_h;
    }
    for note in &c.notes {
        let (w, h) = cell.estimate_text_size(note, &note_style).map_err(e)?;
        cell.draw(&Text::new(note.clone(), (90, header_h), note_style.clone()))
            .map_err(e)?;
        texts.push(TextBox {
            text: note.clone(),
            rect: (
                base_x + 90,
                base_y + header_h,
                base_x + 90 + w as i32,
                base_y + header_h + h as i32,
            ),
        });
        header_h += line_h - 2;
    }
    Ok(header_h)
}

fn one_chart<DB: DrawingBackend>(
    cell: &DrawingArea<DB, Shift>,
    c: &Chart,
    ((x0, x1), (y0, y1)): Ranges,
    texts: &mut Vec<TextBox>,
) -> std::result::Result<ChartLayout, String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| format!("{x:?}");
    let (base_x, base_y) = cell.get_base_pixel();
    let header_h = header(cell, c, texts)?;
    let area = cell.margin(header_h as u32, 0, 0, 0);
    // Mark labels: placed in levels over the top of the plot; the y range grows to hold
    // them. A probe chart gives the plot's pixel width and height first.
    let build = |ya: f64, yb: f64| {
        ChartBuilder::on(&area)
            .margin_left(8)
            .margin_right(16)
            .margin_top(4)
            .margin_bottom(4)
            .x_label_area_size(46)
            .y_label_area_size(86)
            .build_cartesian_2d(x0..x1, ya..yb)
    };
    let (x0, x1) = crate::series::axis_span(x0, x1)?;
    let (y0, y1) = crate::series::axis_span(y0, y1)?;
    let probe = build(y0, y1).map_err(e)?;
    let (pw, ph) = probe.plotting_area().dim_in_pixel();
    let (px0, py0) = probe.plotting_area().get_base_pixel();
    drop(probe);
    let mark_style = (FONT, 13).into_font().color(&RED);
    let mut marks: Vec<&Mark> = c.marks.iter().filter(|m| m.x >= x0 && m.x <= x1).collect();
    marks.sort_by(|a, b| a.x.total_cmp(&b.x));
    let mut sizes = Vec::with_capacity(marks.len());
    for m in &marks {
        sizes.push(cell.estimate_text_size(&m.label, &mark_style).map_err(e)?);
    }
    let to_px = |x: f64| ((x - x0) / (x1 - x0) * pw as f64).round() as i32;
    let items: Vec<(i32, i32)> = marks
        .iter()
        .zip(&sizes)
        .map(|(m, s)| (to_px(m.x), s.0 as i32))
        .collect();
    let placed = place(&items, 0, pw as i32, 4, 4);
    let levels_used = placed.iter().flatten().map(|p| p.0 + 1).max().unwrap_or(0);
    let label_h = 16;
    let room_px = if marks.is_empty() {
        0
    } else {
        levels_used as i32 * label_h + 14
    };
    // The data keep (ph - room) px; the range grows so that they do.
    let y1 = if room_px > 0 && (ph as i32) > room_px + 40 {
        y1 + (y1 - y0) * room_px as f64 / (ph as i32 - room_px) as f64
    } else {
        y1
    };
    let xd = tick_decimals(&key_points(x0, x1));
    let yd = tick_decimals(&key_points(y0, y1));
    let xfmt = move |v: &f64| fixed(*v, xd);
    let yfmt = move |v: &f64| fixed(*v, yd);
    let mut chart = build(y0, y1).map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(&c.x_label)
        .y_desc(&c.y_label)
        .x_label_formatter(&xfmt)
        .y_label_formatter(&yfmt)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()
        .map_err(e)?;
    for s in &c.spans {
        let (a, b) = (s.from.max(x0), s.to.min(x1));
        if a < b {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(a, y0), (b, y1)],
                    RGBColor(255, 200, 80).mix(0.25).filled(),
                )))
                .map_err(e)?;
        }
    }
    for l in &c.levels {
        if l.y >= y0 && l.y <= y1 {
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(x0, l.y), (x1, l.y)],
                    6,
                    4,
                    GREY.stroke_width(1),
                ))
                .map_err(e)?;
        }
    }
    draw_chart_series(&mut chart, c, (x0, x1, y0, y1), pw).map_err(e)?;
    // Marks: lines from the bottom to under their label; triangles at the peak (found)
    // or at the top of the data (absent).
    let px_to_y = |py: i32| y1 - (py - py0) as f64 / ph as f64 * (y1 - y0);
    let mut unplaced = Vec::new();
    for ((m, size), p) in marks.iter().zip(&sizes).zip(&placed) {
        let Some((level, left)) = *p else {
            unplaced.push(m.label.clone());
            continue;
        };
        let label_top = py0 + 4 + level as i32 * label_h;
        let line_top = px_to_y(label_top + size.1 as i32 + 2);
        let (x, top_data) = (m.x, px_to_y(py0 + room_px));
        match m.kind {
            MarkKind::Found { y } => {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(x, y0), (x, line_top)],
                        RED.mix(0.5).stroke_width(1),
                    )))
                    .map_err(e)?;
                if y.is_finite() && y >= y0 && y <= y1 {
                    chart
                        .draw_series(std::iter::once(TriangleMarker::new(
                            (x, y),
                            5,
                            RED.filled(),
                        )))
                        .map_err(e)?;
                }
            }
            MarkKind::Absent => {
                chart
                    .draw_series(DashedLineSeries::new(
                        vec![(x, y0), (x, line_top)],
                        4,
                        4,
                        GREY.mix(0.8).stroke_width(1),
                    ))
                    .map_err(e)?;
                chart
                    .draw_series(std::iter::once(TriangleMarker::new(
                        (x, top_data),
                        5,
                        GREY.stroke_width(1),
                    )))
                    .map_err(e)?;
            }
        }
        let style = match m.kind {
            MarkKind::Found { .. } => mark_style.clone(),
            MarkKind::Absent => (FONT, 13).into_font().color(&GREY),
        };
        let abs_left = px0 + left;
        root_text(
            cell,
            &m.label,
            (abs_left - base_x, label_top - base_y),
            style,
        )
        .map_err(e)?;
        texts.push(TextBox {
            text: m.label.clone(),
            rect: (
                abs_left,
                label_top,
                abs_left + size.0 as i32,
                label_top + size.1 as i32,
            ),
        });
    }
    // Level and span labels, right-aligned above the line / at the span's top left.
    level_and_span_labels(cell, &chart, c, (x0, x1, y0, y1), (px0, py0, pw, ph), texts)?;
    let fmt_ticks = |lo: f64, hi: f64, d: usize| -> Vec<String> {
        key_points(lo, hi)
            .into_iter()
            .map(|v| fixed(v, d))
            .collect()
    };
    Ok(ChartLayout {
        x_range: (x0, x1),
        y_range: (y0, y1),
        x_ticks: fmt_ticks(x0, x1, xd),
        y_ticks: fmt_ticks(y0, y1, yd),
        plot_px: (px0, py0, px0 + pw as i32, py0 + ph as i32),
        unplaced,
    })
}

/// The series of chart `c` on `chart` within its ranges, each decimated to the plot's
/// width `pw` [px] inside the x range; lines clipped to the y range, points outside it
/// left out.
fn draw_chart_series<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    c: &Chart,
    (x0, x1, y0, y1): (f64, f64, f64, f64),
    pw: u32,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let extent = |s: &Series| -> Vec<(f64, f64)> {
        let pts: Vec<(f64, f64)> = s.x.iter().zip(s.y).map(|(&a, &b)| (a, b)).collect();
        // Only what is inside the x range (and its neighbours) is decimated to pixels.
        let lo = pts.partition_point(|p| p.0 < x0).saturating_sub(1);
        let hi = (pts.partition_point(|p| p.0 <= x1) + 1).min(pts.len());
        if lo >= hi || !s.x.windows(2).all(|w| w[0] <= w[1]) {
            return pts;
        }
        let (xs, ys): (Vec<f64>, Vec<f64>) = pts[lo..hi].iter().copied().unzip();
        decimate(&xs, &ys, pw.max(100) as usize)
    };
    for (i, s) in c.series.iter().enumerate() {
        let colour = rgb(s, i);
        let pts = extent(s);
        let visible = |&(x, y): &(f64, f64)| x >= x0 && x <= x1 && y >= y0 && y <= y1;
        match s.style {
            Style::Line(w) => {
                for piece in clip_y(&pts, y0, y1) {
                    let piece: Vec<(f64, f64)> = piece
                        .into_iter()
                        .map(|(x, y)| (x.clamp(x0, x1), y))
                        .collect();
                    chart.draw_series(LineSeries::new(piece, colour.stroke_width(w.max(1))))?;
                }
            }
            Style::Dots(r) | Style::Circles(r) => {
                draw_points(chart, &pts, visible, r, point_style(s.style, colour))?;
            }
        }
    }
    Ok(())
}

/// The labels of chart `c`'s levels (right-aligned above their line) and spans (from the
/// span's left edge) on `chart` in `cell`, with the plot's ranges and its pixel box;
/// their text boxes pushed to `texts`.
fn level_and_span_labels<DB: DrawingBackend>(
    cell: &DrawingArea<DB, Shift>,
    chart: &ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    c: &Chart,
    (x0, x1, y0, y1): (f64, f64, f64, f64),
    (px0, py0, pw, ph): (i32, i32, u32, u32),
    texts: &mut Vec<TextBox>,
) -> std::result::Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| format!("{x:?}");
    let (base_x, base_y) = cell.get_base_pixel();
    for l in &c.levels {
        if !(l.y >= y0 && l.y <= y1) || l.label.is_empty() {
            continue;
        }
        let style = (FONT, 13).into_font().color(&GREY);
        let (w, h) = cell.estimate_text_size(&l.label, &style).map_err(e)?;
        let (_, py) = chart.backend_coord(&(x1, l.y));
        let (left, top) = (px0 + pw as i32 - w as i32 - 6, py - h as i32 - 2);
        // On white, so that the data under it do not garble it.
        cell.draw(&Rectangle::new(
            [
                (left - 3 - base_x, top - 1 - base_y),
                (left + w as i32 + 3 - base_x, top + h as i32 + 1 - base_y),
            ],
            WHITE.mix(0.85).filled(),
        ))
        .map_err(e)?;
        root_text(cell, &l.label, (left - base_x, top - base_y), style).map_err(e)?;
        texts.push(TextBox {
            text: l.label.clone(),
            rect: (left, top, left + w as i32, top + h as i32),
        });
    }
    for s in &c.spans {
        if s.label.is_empty() || s.to < x0 || s.from > x1 {
            continue;
        }
        let style = (FONT, 13)
            .into_font()
            .color(&RGBColor(150, 90, 0))
            .pos(Pos::new(HPos::Left, VPos::Top));
        let (w, h) = cell.estimate_text_size(&s.label, &style).map_err(e)?;
        let (sx, _) = chart.backend_coord(&(s.from.max(x0), y1));
        let left = (sx + 3).min(px0 + pw as i32 - w as i32 - 2);
        let top = py0 + ph as i32 - h as i32 - 4;
        root_text(cell, &s.label, (left - base_x, top - base_y), style).map_err(e)?;
        texts.push(TextBox {
            text: s.label.clone(),
            rect: (left, top, left + w as i32, top + h as i32),
        });
    }
    Ok(())
}

/// Text at `at` (cell pixels) with its top-left corner there.
fn root_text<DB: DrawingBackend>(
    cell: &DrawingArea<DB, Shift>,
    text: &str,
    at: (i32, i32),
    style: TextStyle,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    cell.draw(&Text::new(
        text.to_string(),
        at,
        style.pos(Pos::new(HPos::Left, VPos::Top)),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_precision_per_axis() {
        assert_eq!(tick_decimals(&[1199.999, 1199.9995, 1200.0, 1200.0005]), 4);
        assert_eq!(tick_decimals(&[0.0, 0.25, 0.5]), 2);
        assert_eq!(tick_decimals(&[0.0, 100.0, 200.0]), 0);
        assert_eq!(fixed(-0.0, 2), "0.00");
        assert_eq!(fixed(1200.0, 1), "1200.0");
    }

    #[test]
    fn labels_take_the_lowest_free_level() {
        // Three labels 40 px wide, centres 10 px apart, and one far away.
        let p = place(&[(100, 40), (110, 40), (120, 40), (400, 40)], 0, 600, 4, 2);
        assert_eq!(p[0], Some((0, 80)));
        assert_eq!(p[1], Some((1, 90)));
        assert_eq!(p[2], None, "two levels are full");
        assert_eq!(p[3], Some((0, 380)));
        // Near the edges a label is moved inside.
        assert_eq!(place(&[(2, 40)], 0, 600, 4, 1)[0], Some((0, 0)));
    }
}
