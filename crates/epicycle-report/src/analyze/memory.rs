//! The peak memory of an analysis, estimated before anything of the record's length is
//! allocated, so that the memory limit (`epicycle_io::max_bytes`) bounds the analysis and
//! not only the file it reads.
//!
//! The estimate follows the stages of [`super::analyze`] in order: what each stage holds
//! at its peak (its input copies, the FFT's buffers, plan and scratch, its output) on top
//! of what stays resident (the record, the inputs of the shaft speed and the baseline,
//! the results of the stages before), in `f64` values. A complex value counts two. It is
//! an upper bound of the allocations measured with `/usr/bin/time -v` (docs/analysis.md,
//! "Memory and work"), not an exact count: the FFT library's buffers are counted at their
//! largest.

use super::AnalyzeOptions;

/// Bytes of one `f64`.
const F64: u64 = 8;

/// Samples of one revolution's worth of a record's length `n` when no grid is known:
/// the TSA and the order analysis resample to the power of two at or above the samples
/// per revolution, at most twice the record.
pub(crate) fn default_grid(n: usize) -> usize {
    n.saturating_mul(2)
}

/// The largest prime factor of `n` (1 for `n <= 1`).
fn largest_prime_factor(mut n: usize) -> usize {
    let mut largest = 1;
    let mut p = 2;
    while p * p <= n {
        while n % p == 0 {
            largest = p;
            n /= p;
        }
        p += 1;
    }
    largest.max(n)
}

/// Values a complex FFT of length `n` holds besides its data: the plan's twiddles and
/// the scratch of one call, both of a forward and an inverse plan. A length with a large
/// prime factor runs through Bluestein's algorithm on a power of two at or above
/// `2 n - 1`, with its own plan, multiplier and scratch.
fn cfft(n: usize) -> u64 {
    let n = n as u64;
    if largest_prime_factor(n as usize) <= 13 {
        8 * n
    } else {
        8 * n + 8 * (2 * n).next_power_of_two()
    }
}

/// Values a real FFT of length `n` holds besides its input: its half-length complex
/// FFT, its twiddles and its half-complex output.
fn rfft(n: usize) -> u64 {
    let half = n.div_ceil(2);
    cfft(half) + n as u64 + 2 * (half as u64 + 1)
}

/// An amplitude spectrum of `n` samples (`amplitude_spectrum_with`): window, windowed
/// input, FFT, amplitudes.
fn spectrum(n: usize) -> u64 {
    2 * n as u64 + rfft(n) + (n / 2 + 1) as u64
}

/// The envelope spectrum of `n` samples: the analytic signal (complex, forward and
/// inverse FFT), its magnitude, then the magnitude's spectrum.
fn envelope(n: usize) -> u64 {
    let n64 = n as u64;
    (2 * n64 + cfft(n) + n64).max(n64 + spectrum(n))
}

/// What an analysis of `n` samples with `opts` asks for.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Request<'a> {
    /// Samples of the record.
    pub n: usize,
    /// Values held besides the record for the whole analysis: a shaft speed or tacho
    /// record, a baseline record and its own.
    pub inputs: usize,
    /// The options.
    pub opts: &'a AnalyzeOptions,
    /// The zoom's points over the band (`None`: no band).
    pub zoom_points: Option<usize>,
    /// STFT frames and lines per frame (`None`: no STFT).
    pub stft: Option<(usize, usize)>,
    /// Samples of the angle grid of the TSA or the order analysis (`None`: neither).
    pub grid: Option<usize>,
}

/// The estimated peak \[bytes\] of the analysis `r`, with the stage that reaches it.
pub(crate) fn peak_bytes(r: &Request) -> (u64, &'static str) {
    let n = r.n;
    let n64 = n as u64;
    let o = r.opts;
    let half = (n / 2 + 1) as u64;
    // what stays: the record and the inputs
    let mut kept = n64 + r.inputs as u64;
    let mut peak = (kept, "reading");
    let mut stage = |kept: u64, extra: u64, what: &'static str| {
        if kept + extra > peak.0 {
            peak = (kept + extra, what);
        }
    };
    stage(kept, spectrum(n), "the spectrum");
    kept += half;
    if let Some(m) = r.zoom_points {
        let l = (n + m).next_power_of_two() as u64;
        // mean-removed copy, window, the two chirp sequences, the FFT's buffers
        stage(
            kept,
            2 * n64 + 4 * l + cfft(l as usize) + m as u64,
            "the zoom over --band",
        );
        kept += m as u64;
    }
    if o.envelope {
        stage(kept, envelope(n), "the envelope spectrum");
        kept += half;
    }
    if let Some((frames, bins)) = r.stft {
        let cells = (frames as u64).saturating_mul(bins as u64);
        stage(kept, cells + frames as u64, "the STFT");
        kept += cells + frames as u64;
    }
    let angle = o.tsa.is_some() || o.order;
    if angle || o.kurtogram {
        // the angle track (and the speed in Hz it is integrated from)
        stage(kept, 2 * n64, "the shaft angle");
        if angle {
            kept += n64;
        }
    }
    if o.kurtogram {
        let k = (n64 + 2 * half + rfft(n) + n64).max(envelope(n));
        stage(kept, k, "the kurtogram");
        kept += half;
    }
    if let Some(g) = r.grid {
        let g64 = g as u64;
        if o.tsa.is_some() {
            // the carrier angle of the planetary TSA, the resampled record
            stage(kept, n64 + g64, "the time-synchronous average");
        }
        if o.order {
            // the resampled record, its spectrum; then the map's frames
            stage(kept, g64 + spectrum(g), "the order spectrum");
            kept += g64 / 2 + 1;
            stage(kept, 2 * g64, "the order map");
            kept += g64;
        }
    }
    if o.cepstrum {
        // the mean-removed copy, the complex spectrum and its log, the inverse
        stage(kept, n64 + 2 * n64 + cfft(n) + 2 * n64, "the cepstrum");
        kept += 2 * n64;
    }
    // the figures and tables: a copy of every spectrum and map in dB, the frequency axes
    let tables = 2 * (kept - n64 - r.inputs as u64) + n64;
    stage(kept, tables, "the figures and tables");
    (peak.0.saturating_mul(F64), peak.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prime_factors() {
        assert_eq!(largest_prime_factor(1 << 20), 2);
        assert_eq!(largest_prime_factor(3 * 5 * 7 * 1024), 7);
        assert_eq!(largest_prime_factor(16_777_213), 16_777_213);
        assert_eq!(largest_prime_factor(0), 1);
    }
}
