//! The figures of an analysis: waveform, spectrum with the expected lines, envelope
//! spectrum, spectrogram, and those of the condition-monitoring results (kurtogram and its
//! band's envelope spectrum, TSA, planetary TSA, order spectrum and map, cepstrum).

use super::{Analysis, SignalKind, kurtogram_map, order_map_grid};
use crate::figures::{self, db_label};
use crate::study::StudyError;
use epicycle_analysis as an;
use epicycle_plot as plot;
use std::path::Path;

/// The label of a dB axis: re 1 of the signal's unit, or saying the unit is unknown.
fn db_axis(unit: &str) -> String {
    if unit.is_empty() {
        "amplitude [dB re 1 signal unit; the file names none]".into()
    } else {
        db_label(unit)
    }
}

/// Where the figures go: the folder, the format's extension, and the files written.
pub(super) struct Figures<'a> {
    dir: &'a Path,
    ext: &'a str,
    written: &'a mut Vec<String>,
}

impl Figures<'_> {
    /// Draw the figure `stem` with `draw` (given its path) and record its file.
    fn put<T>(
        &mut self,
        stem: &str,
        draw: impl FnOnce(&Path) -> Result<T, plot::PlotError>,
    ) -> Result<(), StudyError> {
        let p = self.dir.join(format!("{stem}.{}", self.ext));
        draw(&p).map_err(|e| StudyError::output(&p, e))?;
        self.written.push(p.display().to_string());
        Ok(())
    }
}

impl Analysis {
    /// The unit of the signal as written after a name (` [g]`), or nothing.
    fn unit_suffix(&self) -> String {
        if self.signal.unit.is_empty() {
            String::new()
        } else {
            format!(" [{}]", self.signal.unit)
        }
    }

    /// Draw every figure of the results into `dir` as `ext`, in order, recording each file.
    pub(super) fn draw(
        &self,
        dir: &Path,
        ext: &str,
        figures: &mut Vec<String>,
    ) -> Result<(), StudyError> {
        let mut figs = Figures {
            dir,
            ext,
            written: figures,
        };
        self.draw_waveform(&mut figs)?;
        self.draw_spectrum(&mut figs)?;
        self.draw_envelope(&mut figs)?;
        self.draw_spectrogram(&mut figs)?;
        self.draw_cm(&mut figs)
    }

    /// The figures of the condition-monitoring results: kurtogram map and its band's
    /// envelope spectrum (bearing lines marked), TSA with residual and difference, order
    /// spectrum and order map, cepstrum.
    fn draw_cm(&self, figs: &mut Figures) -> Result<(), StudyError> {
        self.draw_kurtogram(figs)?;
        self.draw_tsa(figs)?;
        self.draw_planetary_tsa(figs)?;
        self.draw_order(figs)?;
        self.draw_cepstrum(figs)
    }

    /// The waveform of the signal.
    fn draw_waveform(&self, figs: &mut Figures) -> Result<(), StudyError> {
        let sig = &self.signal;
        let name = &sig.name;
        let unit = self.unit_suffix();
        figs.put("waveform", |p| {
            plot::waveform(
                p,
                &plot::Figure::new(
                    format!("Waveform: {name}"),
                    "time [s]",
                    format!("{name}{unit}"),
                ),
                sig.fs_hz,
                &sig.samples,
            )
        })?;
        Ok(())
    }

    /// The spectrum in dB, the expected lines of the signal's kind marked.
    fn draw_spectrum(&self, figs: &mut Figures) -> Result<(), StudyError> {
        let sig = &self.signal;
        let spec = &self.spectrum;
        let kin = self.summary.kinematics.as_ref();
        let name = &sig.name;
        let markers: Vec<plot::Marker> = kin
            .map(|k| {
                k.matches
                    .iter()
                    .filter(|m| match k.signal_kind {
                        // the supply harmonics and its mesh sidebands
                        SignalKind::Current => {
                            m.kind == an::LineKind::Supply
                                || (m.name.contains("f_m") && !m.name.contains(",fault"))
                        }
                        // all but the carrier sidebands
                        SignalKind::Vibration => m.kind != an::LineKind::VibrationSideband,
                    })
                    .map(|m| plot::Marker {
                        x: m.expected_hz,
                        label: m.name.clone(),
                    })
                    .collect()
            })
            .unwrap_or_default();
        // with a speed and no band, show the range of the expected lines so they can be read
        let n_show = match kin {
            Some(k) if spec.f0_hz == 0.0 && !k.matches.is_empty() => {
                let f_hi = k.matches.iter().map(|m| m.expected_hz).fold(0.0, f64::max) * 1.15;
                spec.index_of(f_hi).map(|i| i + 1).unwrap_or(spec.len())
            }
            _ => spec.len(),
        };
        let db: Vec<f64> = spec.amplitude_db(1.0)[..n_show].to_vec();
        let freqs: Vec<f64> = spec.frequencies_hz()[..n_show].to_vec();
        // the floor under the finite top (an overflowed line is drawn at the top)
        let top = db
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .fold(f64::NEG_INFINITY, f64::max);
        let title = match kin {
            Some(k) => format!(
                "Spectrum: {name} ({} window), expected lines at {:.0} rpm",
                spec.window.name(),
                k.rpm
            ),
            None => format!("Spectrum: {name} ({} window)", spec.window.name()),
        };
        figs.put("spectrum", |p| {
            plot::spectrum(
                p,
                &plot::Figure::new(title, "frequency [Hz]", db_axis(&sig.unit)),
                &freqs,
                &db,
                &markers,
                Some(top - 120.0),
            )
        })?;
        Ok(())
    }

    /// The envelope spectrum (when computed), the fault and bearing lines marked.
    fn draw_envelope(&self, figs: &mut Figures) -> Result<(), StudyError> {
        let sig = &self.signal;
        let kin = self.summary.kinematics.as_ref();
        let name = &sig.name;
        if let Some(e) = &self.envelope {
            let mut env_markers: Vec<(String, f64)> = Vec::new();
            if let Some(k) = kin {
                let t = &k.table;
                env_markers.extend([
                    ("f_sun".to_string(), t.sun_hz),
                    ("f_sun,fault".into(), t.sun_fault_hz),
                    ("f_planet,fault".into(), t.planet_fault_hz),
                    ("2 f_planet,fault".into(), t.planet_fault_both_hz),
                    ("f_planet_pass".into(), t.planet_pass_hz),
                ]);
                if let Some(b) = &k.bearing {
                    env_markers.extend([
                        ("bearing cage".to_string(), b.cage_hz),
                        ("bearing outer race".into(), b.outer_race_hz),
                        ("bearing inner race".into(), b.inner_race_hz),
                    ]);
                }
            }
            let fmax = kin
                .map(|k| {
                    let b = k.bearing.map_or(0.0, |b| 1.2 * b.inner_race_hz);
                    (3.0 * k
                        .table
                        .sun_fault_hz
                        .max(k.table.planet_fault_both_hz)
                        .max(k.table.sun_hz))
                    .max(b)
                })
                .unwrap_or(500.0)
                .max(50.0)
                .min(sig.fs_hz / 2.0);
            let env_markers: Vec<plot::Marker> = env_markers
                .into_iter()
                .filter(|m| m.1 > 0.0 && m.1 <= fmax)
                .map(|(label, x)| plot::Marker { x, label })
                .collect();
            self.envelope_figure(
                figs,
                "envelope",
                format!("Envelope spectrum: {name}"),
                e,
                fmax,
                &env_markers,
            )?;
        }
        Ok(())
    }

    /// The envelope spectrum `env` up to `fmax` [Hz] as the figure `stem`, titled `title`,
    /// with its `markers`.
    fn envelope_figure(
        &self,
        figs: &mut Figures,
        stem: &str,
        title: String,
        env: &an::Spectrum,
        fmax: f64,
        markers: &[plot::Marker],
    ) -> Result<(), StudyError> {
        let unit = self.unit_suffix();
        let n = (env.index_of(fmax).unwrap_or(env.len().saturating_sub(1)) + 1).min(env.len());
        let freqs: Vec<f64> = (0..n).map(|k| env.freq_hz(k)).collect();
        figs.put(stem, |p| {
            plot::envelope_spectrum(
                p,
                &plot::Figure::new(title, "frequency [Hz]", format!("envelope amplitude{unit}")),
                &freqs,
                &env.amplitude[..n],
                markers,
                None,
            )
        })
    }

    /// The spectrogram (when the STFT was computed).
    fn draw_spectrogram(&self, figs: &mut Figures) -> Result<(), StudyError> {
        let sig = &self.signal;
        let name = &sig.name;
        if let Some(s) = &self.stft {
            figs.put("spectrogram", |p| {
                figures::spectrogram(
                    p,
                    &plot::Figure::new(
                        format!("Spectrogram: {name}"),
                        "time [s]",
                        "frequency [Hz]",
                    ),
                    s,
                    &sig.unit,
                    None,
                )
            })?;
        }
        Ok(())
    }

    /// The kurtogram map and the envelope spectrum of its best band, the bearing lines marked.
    fn draw_kurtogram(&self, figs: &mut Figures) -> Result<(), StudyError> {
        let sig = &self.signal;
        let name = &sig.name;
        if let (Some(k), Some(env), Some(ko)) = (
            &self.cm.kurtogram,
            &self.cm.kurtogram_envelope,
            &self.summary.kurtogram,
        ) {
            let m = kurtogram_map(k);
            // the heat map draws its "frames" across and its "bins" up: frequency cells
            // across, level rows up, finest level at the top
            let rows = m.rows.len();
            let mut vals = Vec::with_capacity(m.values.len());
            for c in 0..m.columns.len() {
                for r in 0..rows {
                    vals.push(m.values[r * m.columns.len() + c]);
                }
            }
            let finite = || vals.iter().copied().filter(|v| v.is_finite());
            let vmax = finite().fold(f64::NEG_INFINITY, f64::max);
            let vmin = finite().fold(f64::INFINITY, f64::min);
            let h = plot::Heatmap {
                times_s: &m.columns,
                df_hz: 1.0,
                n_bins: rows,
                values_db: &vals,
                max_freq_hz: None,
                range_db: (vmax - vmin).max(1e-9),
            };
            let b = &ko.best;
            figs.put("kurtogram", |p| {
            let levels: Vec<String> = m.rows.iter().map(|l| format!("{l:.1}")).collect();
            plot::spectrogram(
                p,
                &plot::Figure::new(
                    format!(
                        "Fast kurtogram: {name}; best band {:.0} Hz wide at {:.0} Hz (level {:.1}), kurtosis {:.2}",
                        b.bandwidth_hz, b.centre_hz, b.level, b.kurtosis
                    ),
                    "frequency [Hz]",
                    format!("level row ({} ...)", levels[..levels.len().min(5)].join(", ")),
                ),
                &h,
                "kurtosis of the complex envelope [-]",
            )
            })?;

            let fmax = ko
                .bearing
                .as_ref()
                .map(|br| 3.3 * br.frequencies.bpfi_hz.max(2.0 * br.frequencies.bsf_hz))
                .unwrap_or(500.0)
                .min(sig.fs_hz / 2.0);
            let markers: Vec<plot::Marker> = ko
                .bearing
                .iter()
                .flat_map(|br| {
                    br.lines.iter().flat_map(|l| {
                        (1..=3).map(move |h| plot::Marker {
                            x: h as f64 * l.expected_hz,
                            label: if h == 1 {
                                l.name.clone()
                            } else {
                                format!("{h}x {}", l.name)
                            },
                        })
                    })
                })
                .filter(|m| m.x <= fmax)
                .collect();
            self.envelope_figure(
                figs,
                "kurtogram_envelope",
                format!(
                    "Envelope spectrum of {name} in {:.0}..{:.0} Hz (kurtogram band){}",
                    b.lo_hz,
                    b.hi_hz,
                    ko.bearing
                        .as_ref()
                        .map(|br| format!(", {} lines at {:.0} rpm", br.name, br.rpm))
                        .unwrap_or_default()
                ),
                env,
                fmax,
                &markers,
            )?;
        }
        Ok(())
    }

    /// The time-synchronous average with its residual and difference.
    fn draw_tsa(&self, figs: &mut Figures) -> Result<(), StudyError> {
        let sig = &self.signal;
        let name = &sig.name;
        let unit = self.unit_suffix();
        if let (Some((a, r, d)), Some(t)) = (&self.cm.tsa, &self.summary.tsa) {
            let s = a.samples_per_rev as f64;
            let ang: Vec<f64> = (0..a.average.len()).map(|j| j as f64 / s).collect();
            fn panel<'a>(
                title: &str,
                y_label: &str,
                x: &'a [f64],
                y: &'a [f64],
                c: (u8, u8, u8),
            ) -> plot::Panel<'a> {
                plot::Panel {
                    title: title.to_string(),
                    ..plot::Panel::new(
                        y_label,
                        vec![plot::Series::new("", x, y, plot::Style::Line(1)).colour(c)],
                    )
                }
            }
            let yl = format!("{name}{unit}");
            figs.put("tsa", |p| {
            plot::panels(
                p,
                &plot::Figure {
                    height: 900,
                    ..plot::Figure::new(
                        format!(
                            "Time-synchronous average of {name}: {} revolutions at {:.1} rpm, Z = {}",
                            t.revolutions, t.mean_rpm, t.teeth
                        ),
                        "shaft angle [rev]",
                        "",
                    )
                },
                &[
                    panel("average", &yl, &ang, &a.average, (20, 70, 160)),
                    panel(
                        "residual (shaft and mesh orders removed)",
                        &yl,
                        &ang,
                        r,
                        (214, 39, 40),
                    ),
                    panel(
                        "difference (their first sidebands removed as well)",
                        &yl,
                        &ang,
                        d,
                        (44, 160, 44),
                    ),
                ],
            )
            })?;
        }
        Ok(())
    }

    /// The windowed averages of the sun and each planet, one chart per gear.
    fn draw_planetary_tsa(&self, figs: &mut Figures) -> Result<(), StudyError> {
        let sig = &self.signal;
        let name = &sig.name;
        let unit = self.unit_suffix();
        if let (Some(w), Some(po)) = (&self.cm.planetary_tsa, &self.summary.planetary_tsa) {
            let q = w.samples_per_tooth as f64;
            let pos = |n: usize| (0..n).map(|j| j as f64 / q).collect::<Vec<f64>>();
            let yl = format!("{name}{unit}");
            let mut xs = vec![pos(w.sun.len())];
            xs.extend(w.planets.iter().map(|p| pos(p.len())));
            let ys: Vec<&[f64]> = std::iter::once(w.sun.as_slice())
                .chain(w.planets.iter().map(Vec::as_slice))
                .collect();
            let colours = [(214, 39, 40), (20, 70, 160), (44, 160, 44), (148, 103, 189)];
            // one chart per gear, each on its own axis: one revolution of that gear
            let rows: Vec<Vec<plot::Chart>> = po
                .averages
                .iter()
                .zip(xs.iter().zip(&ys))
                .enumerate()
                .map(|(i, (a, (x, y)))| {
                    vec![plot::Chart {
                        title: format!("{} (Z = {}), one revolution", a.name, a.teeth),
                        ..plot::Chart::new(
                            "tooth position (in the order the teeth mesh)",
                            yl.as_str(),
                            vec![
                                plot::Series::new("", x, y, plot::Style::Line(1))
                                    .colour(colours[i % colours.len()]),
                            ],
                        )
                    }]
                })
                .collect();
            figs.put("planetary_tsa", |p| {
            plot::chart_grid(
                p,
                &plot::Figure {
                    height: 260 * rows.len() as u32 + 120,
                    ..plot::Figure::new(
                        format!(
                            "Planetary windowed TSA of {name}: {} carrier revolutions at {:.1} rpm, Hann window {:.1} mesh periods",
                            po.carrier_revolutions, po.mean_carrier_rpm, po.window_teeth
                        ),
                        "",
                        "",
                    )
                },
                &rows,
            )
            })?;
        }
        Ok(())
    }

    /// The order spectrum and the order map.
    fn draw_order(&self, figs: &mut Figures) -> Result<(), StudyError> {
        let sig = &self.signal;
        let name = &sig.name;
        if let (Some(o), Some(map), Some(oo)) =
            (&self.cm.order, &self.cm.order_map, &self.summary.order)
        {
            // orders up to 1.5 times the strongest peak's (at least 10), below Nyquist
            let omax = (1.5 * oo.peaks.iter().map(|p| p.order).fold(10.0, f64::max))
                .min(o.samples_per_rev as f64 / 2.0);
            let n = ((omax / o.d_order).floor() as usize + 1).min(o.amplitude.len());
            let orders: Vec<f64> = (0..n).map(|k| o.order(k)).collect();
            let db: Vec<f64> = o.amplitude[..n]
                .iter()
                .map(|&v| an::to_db(v, 1.0))
                .collect();
            // the floor under the finite top (an overflowed line is drawn at the top)
            let top = db
                .iter()
                .copied()
                .filter(|v| v.is_finite())
                .fold(f64::NEG_INFINITY, f64::max);
            figs.put("order", |p| {
                plot::spectrum(
                    p,
                    &plot::Figure::new(
                        format!(
                            "Order spectrum: {name} ({} revolutions, {} samples per revolution)",
                            o.revolutions, o.samples_per_rev
                        ),
                        "order [cycles per revolution]",
                        db_axis(&sig.unit),
                    ),
                    &orders,
                    &db,
                    &[],
                    Some(top - 120.0),
                )
            })?;
            let grid = order_map_grid(map);
            // across: the frames' speeds when they rise (a run-up), else the frame number
            let rising = grid.rows.windows(2).all(|w| w[1] > w[0]) && grid.rows.len() > 1;
            let across: Vec<f64> = if rising {
                grid.rows.clone()
            } else {
                (0..grid.rows.len()).map(|i| i as f64).collect()
            };
            let vals: Vec<f64> = grid.values.iter().map(|&v| an::to_db(v, 1.0)).collect();
            let h = plot::Heatmap {
                times_s: &across,
                df_hz: map.d_order,
                n_bins: map.n_orders,
                values_db: &vals,
                max_freq_hz: Some(omax),
                range_db: 80.0,
            };
            figs.put("order_map", |p| {
                plot::spectrogram(
                    p,
                    &plot::Figure::new(
                        format!(
                            "Order map: {name} ({} frames of {} revolutions)",
                            oo.map_frames, oo.map_revs_per_frame
                        ),
                        if rising {
                            "shaft speed [rpm]".to_string()
                        } else {
                            format!(
                                "frame (steady speed, mean {:.1} rpm)",
                                grid.rows.iter().sum::<f64>() / grid.rows.len().max(1) as f64
                            )
                        },
                        "order [cycles per revolution]",
                    ),
                    &h,
                    &db_axis(&sig.unit),
                )
            })?;
        }
        Ok(())
    }

    /// The real cepstrum, its strongest rahmonics marked.
    fn draw_cepstrum(&self, figs: &mut Figures) -> Result<(), StudyError> {
        let sig = &self.signal;
        let name = &sig.name;
        if let (Some((real, _)), Some(co)) = (&self.cm.cepstrum, &self.summary.cepstrum) {
            let lo = (co.min_quefrency_s / real.dq_s).round() as usize;
            let hi = real.values.len() / 2;
            if hi > lo + 1 {
                let q: Vec<f64> = (lo..hi).map(|k| real.quefrency_s(k)).collect();
                let markers: Vec<plot::Marker> = co
                    .peaks
                    .iter()
                    .take(3)
                    .map(|p| plot::Marker {
                        x: p.quefrency_s,
                        label: format!("{:.4} s ({:.2} Hz)", p.quefrency_s, p.frequency_hz),
                    })
                    .collect();
                figs.put("cepstrum", |p| {
                    plot::spectrum(
                        p,
                        &plot::Figure::new(
                            format!("Real cepstrum: {name}"),
                            "quefrency [s]",
                            "real cepstrum [-]",
                        ),
                        &q,
                        &real.values[lo..hi],
                        &markers,
                        None,
                    )
                })?;
            }
        }
        Ok(())
    }
}
