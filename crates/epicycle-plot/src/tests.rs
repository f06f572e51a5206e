//! Tests of the figures in both formats and of the shared helpers.

use super::*;
use crate::series::{clip_y, tick};
use std::path::Path;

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
    assert!(svg.contains("sine wave") && svg.contains("ramp 3 V/s") && svg.contains("Two lines"));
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
