//! The drive figure (speed, phase currents, torque), drawn with plotters.
//!
//! Text needs a TrueType font: it is read at run time from the system (DejaVu Sans or
//! Liberation Sans), not embedded. Without one the figure is skipped (the CSV remains).

use epicycle_drive::harness::Sample;
use plotters::prelude::*;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

const FONT_PATHS: [&str; 3] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
];

fn register_font() -> bool {
    static OK: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *OK.get_or_init(|| {
        for p in FONT_PATHS {
            if let Ok(bytes) = std::fs::read(p) {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok() {
                    return true;
                }
            }
        }
        false
    })
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    rec: &[Sample],
) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let panels = root.split_evenly((3, 1));
    let t0 = rec.first().map(|s| s.t).unwrap_or(0.0);
    let t1 = rec.last().map(|s| s.t).unwrap_or(1.0).max(t0 + 1e-6);
    let range = |v: &mut dyn Iterator<Item = f64>| {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for x in v {
            if x.is_finite() {
                lo = lo.min(x);
                hi = hi.max(x);
            }
        }
        if lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less) {
            lo -= 1.0;
            hi += 1.0;
        }
        let pad = 0.05 * (hi - lo);
        (lo - pad, hi + pad)
    };
    type Series<'a> = (&'a str, RGBColor, Box<dyn Fn(&Sample) -> f64>);
    let rpm = 30.0 / PI;
    let specs: [(&str, Vec<Series>); 3] = [
        (
            "speed [rpm]",
            vec![
                (
                    "reference",
                    RGBColor(150, 150, 150),
                    Box::new(move |s: &Sample| s.w_ref * rpm),
                ),
                ("speed", BLUE, Box::new(move |s: &Sample| s.w_m * rpm)),
            ],
        ),
        (
            "phase currents [A]",
            vec![
                ("i_a", RED, Box::new(|s: &Sample| s.out.i_abc[0])),
                (
                    "i_b",
                    RGBColor(0, 140, 0),
                    Box::new(|s: &Sample| s.out.i_abc[1]),
                ),
                ("i_c", BLUE, Box::new(|s: &Sample| s.out.i_abc[2])),
            ],
        ),
        (
            "torque [N m]",
            vec![
                ("T_e", BLACK, Box::new(|s: &Sample| s.out.torque)),
                ("load", RGBColor(200, 120, 0), Box::new(|s: &Sample| s.load)),
            ],
        ),
    ];
    for (panel, (ylabel, series)) in panels.iter().zip(specs.iter()) {
        let (lo, hi) = range(&mut series.iter().flat_map(|(_, _, f)| rec.iter().map(f)));
        let mut chart = ChartBuilder::on(panel)
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(60)
            .build_cartesian_2d(t0..t1, lo..hi)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("time [s]")
            .y_desc(*ylabel)
            .draw()
            .map_err(e)?;
        for (name, color, f) in series {
            let c = *color;
            chart
                .draw_series(LineSeries::new(rec.iter().map(|s| (s.t, f(s))), c))
                .map_err(e)?
                .label(*name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], c));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(e)?;
    }
    root.present().map_err(e)?;
    Ok(())
}

/// Write `drive.svg` and `drive.png` into `dir`; returns the files written (none without a
/// system font; a message says so on stderr).
pub fn drive_figure(dir: &Path, rec: &[Sample]) -> Vec<PathBuf> {
    if !register_font() {
        eprintln!(
            "note: no TrueType font found ({}): figure skipped",
            FONT_PATHS.join(", ")
        );
        return Vec::new();
    }
    let mut out = Vec::new();
    let svg = dir.join("drive.svg");
    match draw(SVGBackend::new(&svg, (1000, 900)).into_drawing_area(), rec) {
        Ok(()) => out.push(svg),
        Err(err) => eprintln!("note: cannot draw {}: {err}", svg.display()),
    }
    let png = dir.join("drive.png");
    match draw(
        BitMapBackend::new(&png, (1000, 900)).into_drawing_area(),
        rec,
    ) {
        Ok(()) => out.push(png),
        Err(err) => eprintln!("note: cannot draw {}: {err}", png.display()),
    }
    out
}
