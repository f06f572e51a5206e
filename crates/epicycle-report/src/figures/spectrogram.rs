//! Spectrograms: their frequency and dB limits from the content, the figure of a run's
//! channel and the one `epicycle analyze` draws.

use super::*;

/// The frequency and dynamic range a spectrogram's content needs: up to 1.2 times the
/// highest frequency where some frame comes within 60 dB of the maximum (rounded up to
/// 1, 2 or 5 times a power of ten), and from the maximum down to the median of what is
/// shown less 10 dB (40 to 100 dB).
pub(crate) fn spectrogram_limits(s: &an::Stft) -> (f64, f64) {
    let db: Vec<f64> = s.amplitude.iter().map(|&v| an::to_db(v, 1.0)).collect();
    let nb = s.n_bins;
    let vmax = db
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    let mut kmax = 1;
    for frame in db.chunks(nb.max(1)) {
        if let Some(k) = frame.iter().rposition(|v| *v >= vmax - 60.0) {
            kmax = kmax.max(k);
        }
    }
    let f = 1.2 * kmax as f64 * s.df_hz;
    let p10 = 10f64.powf(f.log10().floor());
    let fmax = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * p10)
        .find(|v| *v >= f)
        .unwrap_or(f)
        .max(4.0 * s.df_hz);
    let kshow = ((fmax / s.df_hz).floor() as usize + 1).min(nb);
    let mut shown: Vec<f64> = db
        .chunks(nb.max(1))
        .flat_map(|frame| frame[..kshow.min(frame.len())].iter().copied())
        .collect();
    let floor = median(&mut shown) - 10.0;
    let range = (vmax - floor).clamp(40.0, 100.0);
    (fmax, if range.is_finite() { range } else { 80.0 })
}

pub(super) fn run_spectrogram(
    p: &Path,
    rec: &Recording,
    x: &[f64],
    title: &str,
    unit: &str,
) -> Result<(), RunnerError> {
    let fs = rec.sample_rate_hz;
    let seg = 2048.min(x.len().next_power_of_two() / 2).max(64);
    let opt = an::StftOptions::with_overlap(an::Window::Hann, seg, 0.875).map_err(draw_err(p))?;
    let mut s = an::stft(x, fs, &opt).map_err(draw_err(p))?;
    // Frame times from the start of the run, as in the other figures.
    for t in &mut s.times_s {
        *t += rec.start_s;
    }
    let (fmax, range) = spectrogram_limits(&s);
    let fig = plot::Figure::new(
        format!(
            "{title}: spectrogram (Hann, {} ms frames, resolution {} Hz, top {} dB)",
            sig(seg as f64 / fs * 1e3, 3),
            sig(s.df_hz, 3),
            range.round()
        ),
        "time [s]",
        "frequency [Hz]",
    );
    stft_figure(p, &fig, &s, unit, Some(fmax), range).map_err(draw_err(p))
}

/// The label of an amplitude axis in decibels re 1 `unit` (`amplitude [dB re 1 A]`).
pub(crate) fn db_label(unit: &str) -> String {
    if unit.is_empty() {
        "amplitude [dB re 1]".into()
    } else {
        format!("amplitude [dB re 1 {unit}]")
    }
}

/// A spectrogram figure of `s` at `path`: amplitude in dB re 1 `unit` over 80 dB, up to
/// `max_freq_hz` (all of it: `None`).
pub(crate) fn spectrogram(
    path: &Path,
    fig: &plot::Figure,
    s: &an::Stft,
    unit: &str,
    max_freq_hz: Option<f64>,
) -> Result<(), plot::PlotError> {
    stft_figure(path, fig, s, unit, max_freq_hz, 80.0)
}

/// The heat map of `s` in dB re 1 `unit` at `path`, `range_db` below its maximum, up to
/// `max_freq_hz` (all of it: `None`).
fn stft_figure(
    path: &Path,
    fig: &plot::Figure,
    s: &an::Stft,
    unit: &str,
    max_freq_hz: Option<f64>,
    range_db: f64,
) -> Result<(), plot::PlotError> {
    let vals: Vec<f64> = s.amplitude.iter().map(|&v| an::to_db(v, 1.0)).collect();
    let h = plot::Heatmap {
        times_s: &s.times_s,
        df_hz: s.df_hz,
        n_bins: s.n_bins,
        values_db: &vals,
        max_freq_hz,
        range_db,
    };
    plot::spectrogram(path, fig, &h, &db_label(unit))
}
