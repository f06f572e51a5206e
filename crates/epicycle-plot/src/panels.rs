//! Stacked [`Panel`]s of series sharing the x axis ([`panels`]), and one panel of several
//! series ([`lines`]), each with its legend outside the data.

use crate::backend::{Draw, FONT, check_size, ensure_font, render};
use crate::figure::{Figure, PlotError, Result};
use crate::series::{
    Series, Style, axis_span, check_length, clip_y, decimate, draw_points, point_style, range, rgb,
    swatch, tick,
};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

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
                Style::Dots(r) | Style::Circles(r) => {
                    draw_points(&mut chart, &pts, visible, r, point_style(s.style, c))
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
            swatch(&legend, style, c, (8, 38), y).map_err(e)?;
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
            check_length(path, s)?;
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
    render(
        path,
        fig,
        &Stack {
            fig,
            panels,
            xr,
            y_ranges: &y_ranges,
        },
    )
}

/// What [`panels_chart`] draws.
struct Stack<'a> {
    fig: &'a Figure,
    panels: &'a [Panel<'a>],
    xr: (f64, f64),
    y_ranges: &'a [(f64, f64)],
}

impl Draw for Stack<'_> {
    type Out = ();
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        panels_chart(root, self.fig, self.panels, self.xr, self.y_ranges)
    }
}
