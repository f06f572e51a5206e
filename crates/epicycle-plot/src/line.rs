//! Single-chart figures of one line: [`waveform`], [`spectrum`] and [`envelope_spectrum`],
//! with labelled vertical [`Marker`]s.

use crate::backend::{Draw, FONT, check_size, ensure_font, render};
use crate::figure::{Figure, PlotError, Result};
use crate::series::{axis_span, decimate, range};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontTransform;
use std::path::Path;

/// A vertical line at a frequency, with a text label (an expected kinematic line).
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Position \[Hz\] (or whatever the x axis is).
    pub x: f64,
    /// Text drawn beside the line.
    pub label: String,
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
    render(
        path,
        fig,
        &Line {
            fig,
            pts,
            colour,
            markers,
            floor,
        },
    )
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
    spectrum_in(
        RGBColor(20, 70, 160),
        path,
        fig,
        freq_hz,
        values,
        markers,
        floor,
    )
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
    spectrum_in(
        RGBColor(20, 120, 50),
        path,
        fig,
        freq_hz,
        values,
        markers,
        floor,
    )
}

/// A spectrum drawn in `colour`, decimated to the figure's width.
fn spectrum_in(
    colour: RGBColor,
    path: &Path,
    fig: &Figure,
    freq_hz: &[f64],
    values: &[f64],
    markers: &[Marker],
    floor: Option<f64>,
) -> Result<()> {
    let pts = decimate(freq_hz, values, fig.width as usize);
    render_line(path, fig, &pts, colour, markers, floor)
}

/// What [`line_chart`] draws.
struct Line<'a> {
    fig: &'a Figure,
    pts: &'a [(f64, f64)],
    colour: RGBColor,
    markers: &'a [Marker],
    floor: Option<f64>,
}

impl Draw for Line<'_> {
    type Out = ();
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        line_chart(
            root,
            self.fig,
            self.pts,
            self.colour,
            self.markers,
            self.floor,
        )
    }
}
