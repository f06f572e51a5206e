//! The text of an analysis: what `epicycle analyze` prints.

use super::*;

/// One row per peak of the text summary: frequency, amplitude and level.
fn write_peaks(o: &mut String, peaks: &[PeakOut]) {
    use std::fmt::Write as _;
    for p in peaks {
        let _ = writeln!(
            o,
            "  {:>12.4} Hz  {:>12.5e}  {:>8.2} dB",
            p.freq_hz, p.amplitude, p.amplitude_db
        );
    }
}

impl AnalyzeReport {
    /// The report as the text `epicycle analyze` prints.
    pub fn text(&self) -> String {
        use std::fmt::Write as _;
        let r = self;
        let mut o = String::new();
        let _ = writeln!(
            o,
            "{}: channel `{}`{} of {}",
            r.file,
            r.channel,
            if r.unit.is_empty() {
                String::new()
            } else {
                format!(" [{}]", r.unit)
            },
            r.channels.join(", ")
        );
        let _ = writeln!(
            o,
            "  {} samples at {} Hz ({:.3} s), resolution {:.4} Hz, {} window",
            r.samples,
            r.fs_hz,
            r.duration_s,
            r.resolution_hz,
            r.window.name()
        );
        let i = &r.indices;
        let _ = writeln!(o, "indices:");
        let _ = writeln!(
            o,
            "  mean {:.6e}  RMS {:.6e}  peak {:.6e}  peak-to-peak {:.6e}",
            i.mean, i.rms, i.peak, i.peak_to_peak
        );
        let _ = writeln!(
            o,
            "  crest {:.4}  impulse {:.4}  margin {:.4}  shape {:.4}  skewness {:.4}  kurtosis {:.4}",
            i.crest_factor,
            i.impulse_factor,
            i.margin_factor,
            i.shape_factor,
            i.skewness,
            i.kurtosis
        );
        let _ = match r.band_hz {
            Some((lo, hi)) => writeln!(o, "strongest peaks in {lo}..{hi} Hz:"),
            None => writeln!(o, "strongest peaks:"),
        };
        write_peaks(&mut o, &r.peaks);
        if let Some(k) = &r.kinematics {
            kinematics_text(k, &mut o);
        }
        if let Some(e) = &r.envelope_peaks {
            let _ = writeln!(o, "envelope spectrum peaks:");
            write_peaks(&mut o, e);
        }
        if let Some(s) = &r.stft {
            let _ = writeln!(
                o,
                "STFT: {} frames of {} samples, hop {}, {:.4} Hz lines",
                s.frames, s.segment_len, s.hop, s.df_hz
            );
        }
        r.cm_text(&mut o);
        for f in &r.figures {
            let _ = writeln!(o, "wrote {f}");
        }
        o
    }
}

impl AnalyzeReport {
    /// The text of the kurtogram, TSA, indicators, order and cepstrum sections.
    fn cm_text(&self, o: &mut String) {
        use std::fmt::Write as _;
        if let Some(k) = &self.kurtogram {
            kurtogram_text(k, o);
        }
        if let Some(t) = &self.tsa {
            let _ = writeln!(
                o,
                "TSA ({}{}): {} revolutions at {:.2} rpm, {} samples per revolution, Z = {}",
                t.source,
                t.pulses
                    .map(|p| format!(", {p} pulses"))
                    .unwrap_or_default(),
                t.revolutions,
                t.mean_rpm,
                t.samples_per_rev,
                t.teeth
            );
            let _ = writeln!(
                o,
                "  RMS: average {:.6e}  residual {:.6e}  difference {:.6e}",
                t.rms_average, t.rms_residual, t.rms_difference
            );
        }
        if let Some(i) = &self.indicators {
            let v = &i.values;
            let _ = writeln!(o, "gear indicators ({}):", i.baseline);
            for (n, x) in [
                ("FM0", v.fm0),
                ("FM4", v.fm4),
                ("NA4", v.na4),
                ("NB4", v.nb4),
                ("M6A", v.m6a),
                ("M8A", v.m8a),
                ("energy ratio", v.energy_ratio),
                ("sideband level factor", v.sideband_level_factor),
                ("residual kurtosis", v.residual_kurtosis),
            ] {
                let _ = writeln!(o, "  {n:<22} {x:>12.4}");
            }
        }
        if let Some(p) = &self.planetary_tsa {
            let _ = writeln!(
                o,
                "planetary windowed TSA ({}): {} carrier revolutions at {:.2} rpm, {} samples per mesh period, Hann window of {:.2} mesh periods, sensor at carrier angle {:.4} rev; indicators' baseline: {}",
                p.source,
                p.carrier_revolutions,
                p.mean_carrier_rpm,
                p.samples_per_tooth,
                p.window_teeth,
                p.sensor_rev,
                p.baseline
            );
            for a in &p.averages {
                let _ = write!(
                    o,
                    "  {:<10} Z = {:<4} RMS {:.6e}",
                    a.name, a.teeth, a.rms_average
                );
                if let Some(v) = &a.indicators {
                    let _ = write!(
                        o,
                        "  FM0 {:.3}  FM4 {:.3}  NA4 {:.3}  NB4 {:.3}  M6A {:.3}",
                        v.fm0, v.fm4, v.na4, v.nb4, v.m6a
                    );
                }
                let _ = writeln!(o);
            }
        }
        if let Some(r) = &self.order {
            let _ = writeln!(
                o,
                "order spectrum: {} revolutions, {} samples per revolution, order step {:.4}; map {} frames of {} revolutions",
                r.revolutions, r.samples_per_rev, r.d_order, r.map_frames, r.map_revs_per_frame
            );
            for p in &r.peaks {
                let _ = writeln!(o, "  order {:>10.4}  {:>12.5e}", p.order, p.amplitude);
            }
        }
        if let Some(c) = &self.cepstrum {
            let _ = writeln!(
                o,
                "real cepstrum peaks (quefrency >= {:.4} s):",
                c.min_quefrency_s
            );
            for p in &c.peaks {
                let _ = writeln!(
                    o,
                    "  {:>10.6} s  ({:>10.4} Hz)  {:>10.5}",
                    p.quefrency_s, p.frequency_hz, p.value
                );
            }
        }
    }
}

/// The kinematics section: the gear set's frequencies and the expected lines matched.
fn kinematics_text(k: &Kinematics, o: &mut String) {
    use std::fmt::Write as _;
    let t = &k.table;
    let _ = writeln!(
        o,
        "kinematics at {} rpm (Zs {}, Zp {}, Zr {}, N {}):",
        k.rpm, t.teeth.sun, t.teeth.planet, t.teeth.ring, t.teeth.planets
    );
    let _ = writeln!(
        o,
        "  f_sun {:.4} Hz  f_carrier {:.4} Hz  f_planet rel {:.4} / abs {:.4} Hz  fm {:.4} Hz  planet pass {:.4} Hz",
        t.sun_hz,
        t.carrier_hz,
        t.planet_relative_hz,
        t.planet_absolute_hz,
        t.mesh_hz,
        t.planet_pass_hz
    );
    let _ = writeln!(
        o,
        "  faults: sun {:.4} Hz  planet {:.4} Hz (both flanks {:.4})  ring {:.4} Hz{}",
        t.sun_fault_hz,
        t.planet_fault_hz,
        t.planet_fault_both_hz,
        t.ring_fault_hz,
        t.supply_hz
            .map(|f| format!("  supply {f:.4} Hz"))
            .unwrap_or_default()
    );
    if let Some(b) = &k.bearing {
        let _ = writeln!(
            o,
            "  sun bearing: cage {:.4} Hz  outer race {:.4} Hz  inner race {:.4} Hz",
            b.cage_hz, b.outer_race_hz, b.inner_race_hz
        );
    }
    let kind = match k.signal_kind {
        SignalKind::Current => "current",
        SignalKind::Vibration => "vibration",
    };
    let _ = writeln!(
        o,
        "  {kind} lines: {} of {} expected found within ±{:.4} Hz:",
        k.found, k.expected, k.tolerance_hz
    );
    if !k.note.is_empty() {
        let _ = writeln!(o, "  ({})", k.note);
    }
    let w = k
        .matches
        .iter()
        .map(|m| m.name.chars().count())
        .max()
        .unwrap_or(4)
        .max(22);
    let _ = writeln!(
        o,
        "  {:<w$} {:>12} {:>12} {:>9}  found",
        "line", "expected Hz", "found Hz", "dB"
    );
    for m in &k.matches {
        let _ = writeln!(
            o,
            "  {:<w$} {:>12.4} {:>12} {:>9}  {}",
            m.name,
            m.expected_hz,
            dash(m.found_hz.map(|f| format!("{f:.4}"))),
            dash(m.amplitude_db.map(|d| format!("{d:.2}"))),
            if m.found { "yes" } else { "no" }
        );
    }
}

/// The kurtogram section: its best band, the envelope peaks there and the bearing lines.
fn kurtogram_text(k: &KurtogramOut, o: &mut String) {
    use std::fmt::Write as _;
    let b = &k.best;
    let _ = writeln!(
        o,
        "kurtogram ({} levels): best band {:.2}..{:.2} Hz (centre {:.2} Hz, width {:.2} Hz, level {:.1}), kurtosis {:.4}",
        k.levels, b.lo_hz, b.hi_hz, b.centre_hz, b.bandwidth_hz, b.level, b.kurtosis
    );
    let _ = writeln!(o, "  envelope spectrum peaks in that band:");
    write_peaks(o, &k.envelope_peaks);
    if let Some(br) = &k.bearing {
        let _ = writeln!(
            o,
            "  {} bearing lines at {:.2} rpm ({}), within ±{:.0} %:",
            br.name,
            br.rpm,
            br.rpm_source,
            100.0 * br.tolerance
        );
        for l in &br.lines {
            let _ = writeln!(
                o,
                "    {:<6} expected {:>10.4} Hz  found {:>10}  amplitude {}",
                l.name,
                l.expected_hz,
                dash(l.found_hz.map(|f| format!("{f:.4} Hz"))),
                dash(l.amplitude.map(|a| format!("{a:.5e}")))
            );
        }
        let _ = writeln!(
            o,
            "  strongest bearing line: {}",
            br.strongest.as_deref().unwrap_or("none found")
        );
    }
}

/// `v` as written, or `-` when absent.
fn dash(v: Option<String>) -> String {
    v.unwrap_or_else(|| "-".into())
}
