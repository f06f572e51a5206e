//! Recovering a sampling rate from a printed increment.
//!
//! Files often store the sampling *interval* with few digits: UFF58 writes it as
//! `E13.5`, six significant digits, so 65536 Hz becomes `1.52588E-05` s and `1 / dx`
//! gives 65535.88 Hz. The rule used by every reader of this crate:
//!
//! > The sampling rate is the decimal number with the **fewest significant digits**
//! > whose relative distance to `1 / dx` is within the relative precision of the printed
//! > `dx` (half a unit of its last digit divided by its mantissa, ties included).
//!
//! `1.52588E-05` has six digits, precision `0.5e-5 / 1.52588 = 3.3e-6`; 65536 is
//! `1.8e-6` away from 65535.88 and no shorter number is that close, so the rate is
//! exactly 65536 Hz. `5.00000E-05` gives 20000 Hz. A `dx` printed with 15 or more
//! digits is used as is. When `dx` comes as binary f32 (not text), the precision is
//! that of f32 (`6e-8`).
//!
//! A rate read from a file must also lie in [`FILE_RATE_RANGE_HZ`].

use std::path::Path;

use crate::error::{IoError, Result};

/// The sampling rates a file may imply \[Hz\]: from 1 mHz (a sample every 1000 s, slow
/// condition monitoring) to 1 GHz (a fast digitiser). A rate outside it that a reader
/// derives from a file (a CSV time column, a UFF increment, a TDMS `wf_increment`, an
/// `fs_hz` stored in a MAT or npz file) is damage, not a measurement.
pub const FILE_RATE_RANGE_HZ: std::ops::RangeInclusive<f64> = 1e-3..=1e9;

/// `fs_hz`, derived from `path` as `what` says (`"the time column"`, ...), if it lies in
/// [`FILE_RATE_RANGE_HZ`]; an [`IoError::SamplingRate`] naming the file and the rate if
/// not (or if it is not a number).
pub(crate) fn check_file_rate(path: &Path, fs_hz: f64, what: &str) -> Result<f64> {
    if FILE_RATE_RANGE_HZ.contains(&fs_hz) {
        return Ok(fs_hz);
    }
    Err(IoError::SamplingRate {
        path: path.to_path_buf(),
        message: format!(
            "{what} implies a sampling rate of {fs_hz:e} Hz, outside the physical range of \
             {:e} Hz to {:e} Hz: the file is damaged",
            FILE_RATE_RANGE_HZ.start(),
            FILE_RATE_RANGE_HZ.end()
        ),
    })
}

/// Significant digits of a number written in decimal (`"1.52588E-05"` -> 6,
/// `"0.000125"` -> 3, `"20000"` -> 5).
pub(crate) fn significant_digits(text: &str) -> usize {
    let t = text.trim().trim_start_matches(['+', '-']);
    // the exponent starts at a marker, or at a sign (Fortran's `1.52588-05`)
    let mantissa = t.split(['e', 'E', 'd', 'D', '+', '-']).next().unwrap_or("");
    let digits: String = mantissa.chars().filter(|c| c.is_ascii_digit()).collect();
    let d = digits.trim_start_matches('0').len();
    d.max(1)
}

/// Round `x` to `sig` significant digits.
pub(crate) fn round_significant(x: f64, sig: usize) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let s = format!("{:.*e}", sig.saturating_sub(1), x);
    s.parse().unwrap_or(x)
}

/// The shortest decimal within relative tolerance `rel_tol` of `fs_raw` (see module).
pub(crate) fn sensible_rate(fs_raw: f64, rel_tol: f64) -> f64 {
    if !fs_raw.is_finite() || fs_raw <= 0.0 {
        return fs_raw;
    }
    for sig in 1..=15 {
        let c = round_significant(fs_raw, sig);
        if ((c - fs_raw) / fs_raw).abs() <= rel_tol {
            return c;
        }
    }
    fs_raw
}

/// Sampling rate \[Hz\] from an increment `dx` \[s\] printed as `dx_text`
/// (the rule of the module docs).
pub(crate) fn rate_from_printed_increment(dx: f64, dx_text: &str) -> f64 {
    let d = significant_digits(dx_text);
    let fs_raw = 1.0 / dx;
    if d >= 15 {
        return fs_raw;
    }
    let mantissa = dx.abs() / 10f64.powi(dx.abs().log10().floor() as i32);
    // the true increment lies within half a unit of the last digit of the printed one
    let half = 0.5 * 10f64.powi(-(d as i32 - 1));
    let rel = half / (mantissa - half) * (1.0 + 1e-9);
    sensible_rate(fs_raw, rel)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn six_digit_increments() {
        for (dx, text, fs_hz) in [
            (1.52588E-05, "1.52588E-05", 65536.0),
            (5.0E-05, "5.00000E-005", 20000.0),
            (8.33333E-05, "8.33333E-05", 12000.0),
            (2.08333E-05, "2.08333E-05", 48000.0),
            (1.95313E-05, "1.95313E-05", 51200.0),
            (3.33333E-05, "3.33333E-05", 30000.0),
            // Fortran's exponent without its marker.
            (1.52588E-05, "1.52588-05", 65536.0),
        ] {
            assert_eq!(rate_from_printed_increment(dx, text), fs_hz, "{text}");
        }
        // a genuinely odd rate printed with full precision stays as it is
        let dx = 1.0 / 12345.678;
        let t = format!("{dx:.16e}");
        assert!((rate_from_printed_increment(dx, &t) - 12345.678).abs() < 1e-6);
        assert_eq!(significant_digits("0.000125"), 3);
        assert_eq!(significant_digits("1.52588-05"), 6);
    }
}
