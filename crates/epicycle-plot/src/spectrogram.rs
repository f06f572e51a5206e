//! The spectrogram figure: a [`Heatmap`] of dB values with a colour bar.

use crate::backend::{Draw, FONT, check_size, ensure_font, render};
use crate::figure::{Figure, PlotError, Result};
use crate::series::axis_span;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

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
    let (xf, yf) = (
        crate::charts::axis_format(t0, t1),
        crate::charts::axis_format(f0, f1),
    );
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
    let bf = crate::charts::axis_format(vmin, vmax);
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
    render(path, fig, &Heat { fig, h, bar_label })
}

/// What [`heat_chart`] draws.
struct Heat<'a> {
    fig: &'a Figure,
    h: &'a Heatmap<'a>,
    bar_label: &'a str,
}

impl Draw for Heat<'_> {
    type Out = ();
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        heat_chart(root, self.fig, self.h, self.bar_label)
    }
}
