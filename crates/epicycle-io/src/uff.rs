//! Universal File Format data set 58 (function at a node: time histories), ASCII and
//! binary (58b).
//!
//! Layout of one data set: a `-1` delimiter line, the type line (`58`, or `58b` followed
//! by byte order, float format, number of ASCII header lines and number of data bytes),
//! eleven header lines (five ID lines, records 6 to 11), the data, and a closing `-1`.
//! Record 7 holds the ordinate data type (2 real f32, 4 real f64, 5/6 complex), the
//! number of values, the abscissa spacing flag (1 = even), the abscissa start and the
//! increment `dx` \[s\]; record 9 the ordinate's axis label and unit.
//!
//! Quirks handled:
//! * numbers in fixed-width fields that touch (`1.23E+00-4.56E-01`) are split where a
//!   number ends ([`crate::numscan`]);
//! * a short last data line (fewer values than the line format holds);
//! * CR/LF line ends; trailing bytes after a binary block (skipped up to the closing
//!   `-1`, or the end of the file);
//! * the increment written with six significant digits: the rate is rounded by the rule
//!   of [`crate::rate`] (`1.52588E-05` s gives exactly 65536 Hz).
//!
//! Several data sets in one file give several channels; data sets of other types are
//! skipped. Uneven abscissae and complex ordinates are reported as unsupported (time
//! histories for this tool are real and uniformly sampled).

use std::path::Path;

use crate::error::{IoError, Result, format_err};
use crate::files::read_bytes;
use crate::numscan::scan_numbers;
use crate::rate::rate_from_printed_increment;
use crate::signal::{Signal, SignalSet};

const FMT: &str = "UFF58";

/// Lines of a byte buffer with their start offsets.
struct Lines<'a> {
    buf: &'a [u8],
    pos: usize,
    line_no: usize,
}

impl<'a> Lines<'a> {
    /// Next line (without CR/LF), its 1-based number.
    fn next_line(&mut self) -> Option<(usize, &'a [u8])> {
        if self.pos >= self.buf.len() {
            return None;
        }
        let start = self.pos;
        let end = self.buf[start..]
            .iter()
            .position(|&b| b == b'\n')
            .map(|i| start + i)
            .unwrap_or(self.buf.len());
        self.pos = if end < self.buf.len() { end + 1 } else { end };
        self.line_no += 1;
        let mut line = &self.buf[start..end];
        if line.last() == Some(&b'\r') {
            line = &line[..line.len() - 1];
        }
        Some((self.line_no, line))
    }
}

fn is_delimiter(line: &[u8]) -> bool {
    String::from_utf8_lossy(line).trim() == "-1"
}

/// Header fields of one data set.
struct Header {
    name: String,
    unit: String,
    data_type: i64,
    n: usize,
    even: bool,
    fs_hz: f64,
}

fn field(chars: &[char], from: usize, to: usize) -> String {
    let to = to.min(chars.len());
    if from >= to {
        return String::new();
    }
    chars[from..to]
        .iter()
        .collect::<String>()
        .trim()
        .to_string()
}

fn parse_header(path: &Path, lines: &mut Lines, first_line: usize) -> Result<Header> {
    let mut hl: Vec<(usize, String)> = Vec::new();
    for _ in 0..11 {
        match lines.next_line() {
            Some((no, l)) => hl.push((no, String::from_utf8_lossy(l).into_owned())),
            None => {
                return Err(format_err(
                    path,
                    FMT,
                    Some(first_line),
                    "the file ends inside the header of the data set",
                ));
            }
        }
    }
    // ID line 1 names the record; NONE means no name
    let id1 = hl[0].1.trim().to_string();
    let (no7, rec7) = &hl[6];
    let nums = scan_numbers(rec7).map_err(|m| {
        format_err(
            path,
            FMT,
            Some(*no7),
            format!("data set `{id1}`: record 7: {m}"),
        )
    })?;
    if nums.len() < 5 {
        return Err(format_err(
            path,
            FMT,
            Some(*no7),
            format!(
                "record 7 needs type, count, spacing, start and increment, got `{}`",
                rec7.trim()
            ),
        ));
    }
    let data_type = nums[0].0 as i64;
    let n = nums[1].0;
    if n < 0.0 || n.fract() != 0.0 {
        return Err(format_err(
            path,
            FMT,
            Some(*no7),
            format!("invalid number of values {n}"),
        ));
    }
    let even = nums[2].0 == 1.0;
    let (dx, dx_text) = nums[4];
    if !(dx.is_finite() && dx > 0.0) {
        return Err(IoError::SamplingRate {
            path: path.to_path_buf(),
            message: format!("UFF58 line {no7}: abscissa increment {dx} s is not positive"),
        });
    }
    let fs_hz = crate::rate::check_file_rate(
        path,
        rate_from_printed_increment(dx, dx_text),
        &format!("data set `{id1}`: the abscissa increment {dx_text} s (line {no7})"),
    )?;
    // record 9 (ordinate): I10, 3I5, 1X, A20 label, 1X, A20 unit
    let rec9: Vec<char> = hl[8].1.chars().collect();
    let label = field(&rec9, 26, 46);
    let unit = field(&rec9, 47, 67);
    let name = if !id1.is_empty() && id1 != "NONE" {
        id1
    } else if !label.is_empty() && label != "NONE" {
        label
    } else {
        String::new()
    };
    let unit = if unit == "NONE" { String::new() } else { unit };
    Ok(Header {
        name,
        unit,
        data_type,
        n: n as usize,
        even,
        fs_hz,
    })
}

fn check_supported(path: &Path, h: &Header) -> Result<usize> {
    if !h.even {
        return Err(IoError::Unsupported {
            path: path.to_path_buf(),
            format: FMT,
            message: format!("data set `{}` has an uneven abscissa", h.name),
        });
    }
    match h.data_type {
        2 => Ok(4),
        4 => Ok(8),
        5 | 6 => Err(IoError::Unsupported {
            path: path.to_path_buf(),
            format: FMT,
            message: format!("data set `{}` is complex", h.name),
        }),
        t => Err(format_err(
            path,
            FMT,
            None,
            format!(
                "data set `{}`: unknown ordinate data type {t} in record 7",
                h.name
            ),
        )),
    }
}

/// Read every data set 58 / 58b of a file as channels. All channels must share one
/// sampling rate.
pub fn read_uff58(path: &Path) -> Result<SignalSet> {
    let buf = read_bytes(path)?;
    parse_uff58(path, &buf)
}

/// Parse UFF58 content already in memory (`path` is only used in messages).
pub fn parse_uff58(path: &Path, buf: &[u8]) -> Result<SignalSet> {
    let mut lines = Lines {
        buf,
        pos: 0,
        line_no: 0,
    };
    let mut signals: Vec<Signal> = Vec::new();
    while let Some((no, line)) = lines.next_line() {
        if !is_delimiter(line) {
            if String::from_utf8_lossy(line).trim().is_empty() {
                continue;
            }
            return Err(format_err(
                path,
                FMT,
                Some(no),
                "expected the `-1` that opens a data set",
            ));
        }
        let Some((tno, tline)) = lines.next_line() else {
            break;
        };
        let tline = String::from_utf8_lossy(tline).into_owned();
        let mut tok = tline.split_whitespace();
        let kind = tok.next().unwrap_or("");
        match kind {
            "58" => {
                let h = parse_header(path, &mut lines, tno)?;
                check_supported(path, &h)?;
                // a capacity hint the file can fill: a value takes two bytes at least
                let mut samples = Vec::with_capacity(h.n.min(buf.len() / 2 + 1));
                let mut closed = false;
                while let Some((dno, dline)) = lines.next_line() {
                    if is_delimiter(dline) {
                        closed = true;
                        break;
                    }
                    let text = String::from_utf8_lossy(dline);
                    let vals = scan_numbers(&text).map_err(|m| {
                        format_err(path, FMT, Some(dno), format!("data set `{}`: {m}", h.name))
                    })?;
                    samples.extend(vals.into_iter().map(|v| v.0));
                    if samples.len() > h.n {
                        return Err(format_err(
                            path,
                            FMT,
                            Some(dno),
                            format!(
                                "data set `{}`: more values than the {} declared in record 7",
                                h.name, h.n
                            ),
                        ));
                    }
                }
                if samples.len() < h.n {
                    return Err(format_err(
                        path,
                        FMT,
                        Some(lines.line_no),
                        format!(
                            "data set `{}`: {} values declared, {} found",
                            h.name,
                            h.n,
                            samples.len()
                        ),
                    ));
                }
                let _ = closed; // a missing closing -1 at the end of the file is tolerated
                signals.push(Signal {
                    name: h.name,
                    unit: h.unit,
                    fs_hz: h.fs_hz,
                    samples,
                });
            }
            "58b" => {
                let nums: Vec<i64> = tok.filter_map(|t| t.parse().ok()).collect();
                if nums.len() < 4 {
                    return Err(format_err(
                        path,
                        FMT,
                        Some(tno),
                        "the 58b line needs byte order, float format, header lines and byte count",
                    ));
                }
                let (order, float_fmt, n_ascii, n_bytes) = (nums[0], nums[1], nums[2], nums[3]);
                if float_fmt != 2 {
                    return Err(IoError::Unsupported {
                        path: path.to_path_buf(),
                        format: FMT,
                        message: format!("58b float format {float_fmt} (only 2 = IEEE 754)"),
                    });
                }
                let big = match order {
                    1 => false,
                    2 => true,
                    o => {
                        return Err(format_err(
                            path,
                            FMT,
                            Some(tno),
                            format!("unknown byte order {o}"),
                        ));
                    }
                };
                if n_ascii != 11 {
                    return Err(format_err(
                        path,
                        FMT,
                        Some(tno),
                        format!("58b declares {n_ascii} header lines, data set 58 has 11"),
                    ));
                }
                let h = parse_header(path, &mut lines, tno)?;
                let size = check_supported(path, &h)?;
                let need = h.n.checked_mul(size).ok_or_else(|| {
                    format_err(
                        path,
                        FMT,
                        Some(tno),
                        format!("data set `{}`: {} values cannot fit in memory", h.name, h.n),
                    )
                })?;
                // the 58b line declares the size of the binary block: it must be what
                // record 7 says (count x element size), or the block is misread
                if u64::try_from(n_bytes).ok() != Some(need as u64) {
                    return Err(format_err(
                        path,
                        FMT,
                        Some(tno),
                        format!(
                            "data set `{}`: the 58b line declares {n_bytes} bytes of binary \
                             data, record 7 {} values of {size} bytes ({need} bytes)",
                            h.name, h.n
                        ),
                    ));
                }
                let start = lines.pos;
                if buf.len() - start < need {
                    return Err(format_err(
                        path,
                        FMT,
                        Some(lines.line_no + 1),
                        format!(
                            "data set `{}`: binary block needs {need} bytes, only {} left",
                            h.name,
                            buf.len() - start
                        ),
                    ));
                }
                let block = &buf[start..start + need];
                let samples: Vec<f64> = block
                    .chunks_exact(size)
                    .map(|c| match (size, big) {
                        (4, false) => f32::from_le_bytes([c[0], c[1], c[2], c[3]]) as f64,
                        (4, true) => f32::from_be_bytes([c[0], c[1], c[2], c[3]]) as f64,
                        (_, false) => f64::from_le_bytes(c.try_into().unwrap_or([0; 8])),
                        (_, true) => f64::from_be_bytes(c.try_into().unwrap_or([0; 8])),
                    })
                    .collect();
                lines.pos = start + need;
                // skip whatever follows the block up to the closing -1
                while let Some((_, l)) = lines.next_line() {
                    if is_delimiter(l) {
                        break;
                    }
                }
                signals.push(Signal {
                    name: h.name,
                    unit: h.unit,
                    fs_hz: h.fs_hz,
                    samples,
                });
            }
            _ => {
                // another data set type: skip to its closing delimiter
                while let Some((_, l)) = lines.next_line() {
                    if is_delimiter(l) {
                        break;
                    }
                }
            }
        }
    }
    if signals.is_empty() {
        return Err(format_err(
            path,
            FMT,
            None,
            "no data set 58 or 58b in the file",
        ));
    }
    let fs_hz = signals[0].fs_hz;
    if let Some(s) = signals.iter().find(|s| s.fs_hz != fs_hz) {
        return Err(IoError::Unsupported {
            path: path.to_path_buf(),
            format: FMT,
            message: format!(
                "channels at different rates ({fs_hz} Hz and {} Hz for `{}`)",
                s.fs_hz, s.name
            ),
        });
    }
    for (i, s) in signals.iter_mut().enumerate() {
        if s.name.is_empty() {
            s.name = format!("uff58_{}", i + 1);
        }
    }
    Ok(SignalSet {
        fs_hz,
        signals,
        scalars: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEAD: &str = "    -1\n    58\nsig\nNONE\nNONE\nNONE\nNONE\n    1         0    0         0 NONE               0   0 NONE               0   0\n         2         5         1  0.00000E+00  1.52588E-05  0.00000E+00\n        17    0    0    0 Time                 s                   \n         1    0    0    0 Accel                m/s2                \n         0    0    0    0 NONE                 NONE                \n         0    0    0    0 NONE                 NONE                \n";

    #[test]
    fn touching_fields_and_short_line() {
        let text = format!(
            "{HEAD} 1.00000E+00-2.00000E+00 3.00000E+00\n 4.00000E+00 5.00000E+00\n    -1\n"
        );
        let s = parse_uff58(Path::new("t.uff"), text.as_bytes()).unwrap();
        assert_eq!(s.fs_hz, 65536.0);
        assert_eq!(s.signals[0].samples, vec![1.0, -2.0, 3.0, 4.0, 5.0]);
        assert_eq!(s.signals[0].unit, "m/s2");
        assert_eq!(s.signals[0].name, "sig");
    }

    #[test]
    fn truncated_data_is_an_error_with_a_line() {
        let text = format!("{HEAD} 1.00000E+00 2.00000E+00\n    -1\n");
        let e = parse_uff58(Path::new("t.uff"), text.as_bytes()).unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("t.uff") && m.contains("5 values declared, 2 found"),
            "{m}"
        );
        let text = format!("{HEAD} 1.00000E+00 x2\n    -1\n");
        let m = parse_uff58(Path::new("t.uff"), text.as_bytes())
            .unwrap_err()
            .to_string();
        assert!(m.contains("line 14"), "{m}"); // 2 + 11 header lines, then data
    }

    #[test]
    fn binary_with_trailing_bytes() {
        let head = HEAD.replacen(
            "    58\n",
            "    58b     1     2          11          20     0     0           0           0\n",
            1,
        );
        let mut b = head.into_bytes();
        for v in [1.0f32, 2.0, 3.0, 4.0, 5.0] {
            b.extend(v.to_le_bytes());
        }
        b.extend(b"\r\n garbage \n    -1\n");
        let s = parse_uff58(Path::new("t.uff"), &b).unwrap();
        assert_eq!(s.signals[0].samples, vec![1.0, 2.0, 3.0, 4.0, 5.0]);
    }
}
