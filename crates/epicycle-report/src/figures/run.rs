//! The time figures of a run: the speed with its reference, and the current, torque and
//! vibration waveforms with their zooms.

use super::*;

/// The motor speed with its reference (the deviation from a constant reference when the
/// speed stays within 1 % of it).
pub(super) fn speed(p: &Path, rec: &Recording) -> Result<Option<plot::Layout>, RunnerError> {
    let Some(w) = rec.channel("motor_speed_rpm") else {
        return Ok(None);
    };
    let t = times(rec);
    let reference = rec.channel("speed_ref_rpm");
    let constant_ref = reference.and_then(|r| {
        let (lo, hi) = r
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(*v), b.max(*v))
            });
        (hi == lo).then_some(lo)
    });
    let (wlo, whi) = w
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    let offset = constant_ref.filter(|r| r.abs() > 0.0 && (whi - wlo) < 0.01 * r.abs());
    let shifted: Vec<f64>;
    let ref_shifted: Vec<f64>;
    let (y, y_label, rs) = match offset {
        Some(o) => {
            // The offset as labelled (the profile's 1199.9999999999995 is 1200).
            let o = (o * 1e6).round() / 1e6;
            shifted = w.iter().map(|v| v - o).collect();
            ref_shifted = rs_of(reference, o);
            (
                &shifted[..],
                format!("speed - {o} rpm [rpm]"),
                Some(&ref_shifted[..]),
            )
        }
        None => (w, "speed [rpm]".to_string(), reference),
    };
    // The reference first, so that the speed is drawn over it.
    let mut series = Vec::new();
    if let Some(r) = rs {
        series.push(Series::new("speed_ref_rpm", &t, r, Style::Line(2)).colour(REFERENCE));
    }
    series.push(Series::new("motor_speed_rpm", &t, y, Style::Line(1)).colour(TRACE));
    let mut c = Chart::new("time [s]", y_label, series);
    c.x_range = Some(record_range(&t));
    let idx = an::time_indices(w).ok();
    if let Some(i) = idx {
        let ripple = whi - wlo;
        c.notes.push(format!(
            "mean {} rpm, ripple {} rpm peak to peak over the record",
            sig(i.mean, 8),
            sig(ripple, 3)
        ));
    }
    let fig = plot::Figure::new("Motor speed", "", "");
    plot::chart_grid(p, &fig, &[vec![c]])
        .map(Some)
        .map_err(draw_err(p))
}

/// The reference less the offset `o` (zeros without a reference channel).
pub(super) fn rs_of(reference: Option<&[f64]>, o: f64) -> Vec<f64> {
    reference.map_or_else(Vec::new, |r| r.iter().map(|v| v - o).collect())
}

/// A waveform figure: channel, title, unit, how long its zoom is.
pub(super) struct Wave {
    pub(super) file: &'static str,
    pub(super) channel: &'static str,
    pub(super) title: &'static str,
    pub(super) y_label: &'static str,
    pub(super) unit: &'static str,
    /// The zoom shows this many periods of the supply (false) or mesh (true) frequency.
    pub(super) periods: f64,
    pub(super) mesh: bool,
}

pub(super) const WAVES: [Wave; 3] = [
    Wave {
        file: "current",
        channel: "i_a",
        title: "Stator current, phase a",
        y_label: "current [A]",
        unit: "A",
        periods: 4.0,
        mesh: false,
    },
    Wave {
        file: "torque",
        channel: "torque_e",
        title: "Electromagnetic torque",
        y_label: "torque [N m]",
        unit: "N m",
        periods: 4.0,
        mesh: false,
    },
    Wave {
        file: "vibration",
        channel: "ring_acc_y",
        title: "Ring acceleration, fixed-frame Y",
        y_label: "acceleration [m/s^2]",
        unit: "m/s^2",
        periods: 10.0,
        mesh: true,
    },
];

/// The zoom window of a record `t0..t1` [s]: `len` long, centred on the first event
/// inside the record (with room on both sides), else at the end of a steady record, else
/// in its middle.
pub(crate) fn zoom_window(
    t0: f64,
    t1: f64,
    len: f64,
    events_s: &[f64],
    steady: bool,
) -> (f64, f64) {
    let len = len.min(0.5 * (t1 - t0));
    if let Some(e) = events_s
        .iter()
        .copied()
        .find(|e| *e - 0.5 * len >= t0 && *e + 0.5 * len <= t1)
    {
        return (e - 0.5 * len, e + 0.5 * len);
    }
    if steady {
        (t1 - len, t1)
    } else {
        let m = 0.5 * (t0 + t1);
        (m - 0.5 * len, m + 0.5 * len)
    }
}

pub(super) fn wave(
    p: &Path,
    rec: &Recording,
    files: &RunFiles,
    w: &Wave,
) -> Result<Option<plot::Layout>, RunnerError> {
    let Some(x) = rec.channel(w.channel) else {
        return Ok(None);
    };
    let t = times(rec);
    let (t0, t1) = record_range(&t);
    let (fm, _, fe) = files.lines;
    let f = if w.mesh { fm } else { fe };
    let len = if f.is_finite() && f > 1.0 {
        w.periods / f
    } else if w.mesh {
        0.05
    } else {
        0.1
    };
    let (z0, z1) = zoom_window(t0, t1, len, files.events_s, files.steady);
    // The load torque on the load rotor, referred to the motor shaft through the gear
    // ratio, with the sign of the motor torque that holds it.
    let load: Option<Vec<f64>> = (w.channel == "torque_e")
        .then(|| rec.channel("load_torque"))
        .flatten()
        .filter(|_| files.gear_ratio.is_finite() && files.gear_ratio != 0.0)
        .map(|l| l.iter().map(|v| -v / files.gear_ratio).collect());
    // A constant load drawn beside the torque ripple would flatten it: a note says it.
    let load_constant = load.as_ref().is_some_and(|l| l.iter().all(|v| *v == l[0]));
    let load_note = load.as_ref().filter(|_| load_constant).map(|l| {
        format!(
            "load torque on the motor shaft (load / gear ratio {}): {} N m constant; the difference from the mean torque is what friction and damping take",
            sig(files.gear_ratio, 4),
            sig(l[0], 4)
        )
    });
    let load = load.filter(|_| !load_constant);
    let make = |zoom: bool| {
        let mut s = vec![Series::new(w.channel, &t, x, Style::Line(1)).colour(TRACE)];
        if let Some(l) = &load {
            s.push(
                Series::new(
                    format!(
                        "load torque / {} (on the motor shaft)",
                        sig(files.gear_ratio, 4)
                    ),
                    &t,
                    l,
                    Style::Line(2),
                )
                .colour(LOAD),
            );
        }
        let mut c = Chart::new("time [s]", w.y_label, s);
        c.x_range = Some(if zoom { (z0, z1) } else { (t0, t1) });
        c
    };
    let mut overview = make(false);
    overview.title = "whole record".into();
    overview.spans.push(Span {
        from: z0,
        to: z1,
        label: "zoom below".into(),
    });
    if let Ok(i) = an::time_indices(x) {
        overview.notes.push(format!(
            "over the record: mean {u0} {unit}, RMS {} {unit}, peak {} {unit}, crest factor {}, kurtosis {}",
            sig(i.rms, 4),
            sig(i.peak, 4),
            sig(i.crest_factor, 3),
            sig(i.kurtosis, 3),
            u0 = sig(i.mean, 4),
            unit = w.unit,
        ));
    }
    overview.notes.extend(load_note);
    let mut zoom = make(true);
    zoom.title = format!(
        "zoom: {:.4} s to {:.4} s{}",
        z0,
        z1,
        if f.is_finite() && f > 1.0 {
            format!(
                " ({} periods of {} = {} Hz)",
                w.periods,
                if w.mesh { "f_m" } else { "f_e" },
                sig(f, 4)
            )
        } else {
            String::new()
        }
    );
    let fig = plot::Figure {
        height: 800,
        ..plot::Figure::new(w.title, "", "")
    };
    plot::chart_grid(p, &fig, &[vec![overview], vec![zoom]])
        .map(Some)
        .map_err(draw_err(p))
}
