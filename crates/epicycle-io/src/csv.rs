//! Delimited text (CSV, semicolon- or tab-separated).
//!
//! * The delimiter is the most frequent of `,` `;` tab in the first non-comment line
//!   (ties: tab, then `;`, then `,`). Lines starting with `#` are comments.
//! * The first row is a header when any of its fields is not a number; names may carry a
//!   unit as `name [unit]` or `name (unit)`. Without a header the columns are `col1`...
//! * With `;` or tab as delimiter a decimal comma (`1,25`) is accepted. Fortran's
//!   exponents (`1.0D-3`, and `1.00000-300` without a marker) are read as in UFF files
//!   ([`crate::numscan::parse_number`]).
//! * The rate comes from [`CsvOptions::fs_hz`] or from a time column \[s\] (named by
//!   [`CsvOptions::time_column`], or detected: `t`, `time`, `time_s`, `zeit`, or a name
//!   starting with `time`). The time column must be uniform (every step within 5 % of
//!   the mean step); the rate `(n - 1) / (t_last - t_first)` is rounded to the shortest
//!   decimal within the precision of the printed times (rule of [`crate::rate`]). Every
//!   time must be finite and later than the one before (an error names the line of the
//!   first that is not), and the rate within [`crate::rate::FILE_RATE_RANGE_HZ`].
//! * Every data row has as many fields as the first row, each a number: a last row cut
//!   short (fewer fields, or a number cut like `1.23e`) is an error naming its line.
//! * Every error names the file and the line.
//!
//! Writing: a header `name [unit],...` and one row per sample. The first column is the
//! time axis: the set's own when its first channel is one (`time_s`, ...), else
//! `time_s [s]` counted from zero. Times are printed with a fixed number of decimals,
//! enough for the sample period to six significant digits (at least nine), so that the
//! rate read back is the rate written; other numbers in the shortest form that reads
//! back to the same f64.

use std::path::Path;

use crate::error::{IoError, Result, format_err};
use crate::files::{read_bytes, write_bytes};
use crate::rate::{sensible_rate, significant_digits};
use crate::signal::{Signal, SignalSet, is_time_name};

const FMT: &str = "CSV";

/// Options of [`read_csv`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CsvOptions {
    /// Sampling rate \[Hz\]; when given, a time column is not needed (and is dropped if present).
    pub fs_hz: Option<f64>,
    /// Name of the time column \[s\]; `None` = detect it.
    pub time_column: Option<String>,
}

/// Detect the delimiter from one line.
pub(crate) fn detect_delimiter(line: &str) -> u8 {
    let count = |c: char| line.matches(c).count();
    let (tab, semi, comma) = (count('\t'), count(';'), count(','));
    if tab > 0 && tab >= semi && tab >= comma {
        b'\t'
    } else if semi > 0 && semi >= comma {
        b';'
    } else {
        b','
    }
}

/// Split `name [unit]` / `name (unit)` into name and unit.
pub(crate) fn split_unit(header: &str) -> (String, String) {
    let h = header.trim();
    for (open, close) in [('[', ']'), ('(', ')')] {
        if h.ends_with(close)
            && let Some(i) = h.rfind(open)
        {
            return (
                h[..i].trim().to_string(),
                h[i + 1..h.len() - 1].trim().to_string(),
            );
        }
    }
    (h.to_string(), String::new())
}

fn parse_num(s: &str, decimal_comma: bool) -> Option<f64> {
    let t = s.trim();
    t.parse().ok().or_else(|| {
        if decimal_comma && t.contains(',') {
            let d = t.replace(',', ".");
            d.parse().ok().or_else(|| crate::numscan::parse_number(&d))
        } else {
            crate::numscan::parse_number(t)
        }
    })
}

/// Half a unit of the last printed digit of a number written as `text`.
fn half_unit(text: &str, v: f64) -> f64 {
    let d = significant_digits(text) as i32;
    let e = if v == 0.0 {
        0
    } else {
        v.abs().log10().floor() as i32
    };
    // a zero (`0`, `0.000`) is taken as exact: writers print the start time 0 as is
    if v == 0.0 {
        return 0.0;
    }
    0.5 * 10f64.powi(e - d + 1)
}

/// Read a delimited text file.
pub fn read_csv(path: &Path, opt: &CsvOptions) -> Result<SignalSet> {
    let buf = read_bytes(path)?;
    parse_csv(path, &buf, opt)
}

/// Parse delimited text in memory (`path` names the file in errors).
pub fn parse_csv(path: &Path, buf: &[u8], opt: &CsvOptions) -> Result<SignalSet> {
    let text = String::from_utf8_lossy(buf);
    let text = text.trim_start_matches('\u{feff}');
    let first = text
        .lines()
        .find(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .ok_or_else(|| format_err(path, FMT, None, "no data (empty file)"))?;
    let delim = detect_delimiter(first);
    let decimal_comma = delim != b',';
    let mut rdr = ::csv::ReaderBuilder::new()
        .delimiter(delim)
        .has_headers(false)
        .flexible(true)
        .comment(Some(b'#'))
        .trim(::csv::Trim::All)
        .from_reader(text.as_bytes());
    let mut rows: Vec<(usize, Vec<String>)> = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| {
            let line = e.position().map(|p| p.line() as usize);
            format_err(path, FMT, line, e.to_string())
        })?;
        let line = rec.position().map(|p| p.line() as usize).unwrap_or(0);
        if rec.iter().all(|f| f.is_empty()) {
            continue;
        }
        rows.push((line, rec.iter().map(str::to_string).collect()));
    }
    if rows.is_empty() {
        return Err(format_err(path, FMT, None, "no data rows"));
    }
    let has_header = rows[0]
        .1
        .iter()
        .any(|f| parse_num(f, decimal_comma).is_none());
    let ncol = rows[0].1.len();
    let (names, units): (Vec<String>, Vec<String>) = if has_header {
        rows[0].1.iter().map(|h| split_unit(h)).unzip()
    } else {
        (
            (1..=ncol).map(|i| format!("col{i}")).collect(),
            vec![String::new(); ncol],
        )
    };
    let data_rows = if has_header { &rows[1..] } else { &rows[..] };
    if data_rows.is_empty() {
        return Err(format_err(
            path,
            FMT,
            Some(rows[0].0),
            "a header but no data rows",
        ));
    }
    let mut cols: Vec<Vec<f64>> = vec![Vec::with_capacity(data_rows.len()); ncol];
    let mut time_text: Vec<(String, String)> = Vec::new(); // (first, last) text per column
    for (line, r) in data_rows {
        if r.len() != ncol {
            return Err(format_err(
                path,
                FMT,
                Some(*line),
                format!("{} fields, the header has {ncol}", r.len()),
            ));
        }
        for (j, f) in r.iter().enumerate() {
            let v = parse_num(f, decimal_comma).ok_or_else(|| {
                format_err(
                    path,
                    FMT,
                    Some(*line),
                    format!("`{f}` in column `{}` is not a number", names[j]),
                )
            })?;
            cols[j].push(v);
        }
    }
    for j in 0..ncol {
        time_text.push((
            data_rows[0].1[j].clone(),
            data_rows[data_rows.len() - 1].1[j].clone(),
        ));
    }
    let time_idx = match &opt.time_column {
        Some(t) => {
            Some(
                names
                    .iter()
                    .position(|n| n == t)
                    .ok_or_else(|| IoError::NoSuchChannel {
                        path: path.to_path_buf(),
                        name: t.clone(),
                        available: names.clone(),
                    })?,
            )
        }
        None => names.iter().position(|n| is_time_name(n)),
    };
    let fs_hz = match (opt.fs_hz, time_idx) {
        (Some(fs), _) => {
            if !(fs.is_finite() && fs > 0.0) {
                return Err(IoError::SamplingRate {
                    path: path.to_path_buf(),
                    message: format!("sampling rate {fs} Hz is not positive"),
                });
            }
            fs
        }
        (None, Some(ti)) => rate_from_time(path, &cols[ti], &time_text[ti], data_rows)?,
        (None, None) => {
            return Err(IoError::SamplingRate {
                path: path.to_path_buf(),
                message: format!(
                    "no time column (columns: {}) and no sampling rate given (e.g. --fs)",
                    names.join(", ")
                ),
            });
        }
    };
    let signals = (0..ncol)
        .filter(|&j| Some(j) != time_idx)
        .map(|j| Signal {
            name: names[j].clone(),
            unit: units[j].clone(),
            fs_hz,
            samples: std::mem::take(&mut cols[j]),
        })
        .collect::<Vec<_>>();
    if signals.is_empty() {
        return Err(format_err(path, FMT, None, "only a time column, no signal"));
    }
    Ok(SignalSet {
        fs_hz,
        signals,
        scalars: Vec::new(),
    })
}

fn rate_from_time(
    path: &Path,
    t: &[f64],
    text: &(String, String),
    rows: &[(usize, Vec<String>)],
) -> Result<f64> {
    let n = t.len();
    if n < 2 {
        return Err(IoError::SamplingRate {
            path: path.to_path_buf(),
            message: "one row only: the time column gives no rate".into(),
        });
    }
    // every time finite and later than the one before, before any step is measured
    for i in 0..n {
        let bad = if !t[i].is_finite() {
            Some(format!("time {} s is not a finite number", t[i]))
        } else if i > 0 && t[i] <= t[i - 1] {
            Some(format!(
                "time {} s does not come after the time before it ({} s)",
                t[i],
                t[i - 1]
            ))
        } else {
            None
        };
        if let Some(m) = bad {
            return Err(format_err(
                path,
                FMT,
                Some(rows[i].0),
                format!("{m}: the time column must increase strictly"),
            ));
        }
    }
    let span = t[n - 1] - t[0];
    let dt = span / (n - 1) as f64;
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(IoError::SamplingRate {
            path: path.to_path_buf(),
            message: format!("the time column spans {span} s, which gives no rate"),
        });
    }
    for i in 1..n {
        let d = t[i] - t[i - 1];
        if (d - dt).abs() > 0.05 * dt {
            return Err(format_err(
                path,
                FMT,
                Some(rows[i].0),
                format!("non-uniform time column: step {d} s, mean step {dt} s"),
            ));
        }
    }
    let tol = (half_unit(&text.0, t[0]) + half_unit(&text.1, t[n - 1])) / span;
    crate::rate::check_file_rate(
        path,
        sensible_rate(1.0 / dt, tol.max(1e-15)),
        &format!("the time column (mean step {dt:e} s)"),
    )
}

/// Decimals of a written time [s] at the rate `fs_hz`: the sample period to six
/// significant digits, at least nine (a nanosecond).
fn time_decimals(fs_hz: f64) -> usize {
    if fs_hz.is_finite() && fs_hz > 0.0 {
        (fs_hz.log10().ceil() as i64 + 6).clamp(9, 17) as usize
    } else {
        9
    }
}

/// Write `set` as CSV with a header; all channels must have the same length.
pub fn write_csv(path: &Path, set: &SignalSet) -> Result<()> {
    let n = set.signals.first().map(|s| s.samples.len()).unwrap_or(0);
    if let Some(s) = set.signals.iter().find(|s| s.samples.len() != n) {
        return Err(IoError::InvalidData {
            path: path.to_path_buf(),
            message: format!(
                "channel `{}` has {} samples, the first {n}",
                s.name,
                s.samples.len()
            ),
        });
    }
    let bad = |m: String| IoError::InvalidData {
        path: path.to_path_buf(),
        message: m,
    };
    let mut w = ::csv::Writer::from_writer(Vec::new());
    let own_time = set.signals.first().is_some_and(|s| is_time_name(&s.name));
    let mut head = if own_time {
        Vec::new()
    } else {
        vec!["time_s [s]".to_string()]
    };
    head.extend(set.signals.iter().map(|s| {
        if s.unit.is_empty() {
            s.name.clone()
        } else {
            format!("{} [{}]", s.name, s.unit)
        }
    }));
    w.write_record(&head).map_err(|e| bad(e.to_string()))?;
    let decimals = time_decimals(set.fs_hz);
    let time: Vec<bool> = set.signals.iter().map(|s| is_time_name(&s.name)).collect();
    let mut row = Vec::with_capacity(set.signals.len() + 1);
    for i in 0..n {
        row.clear();
        if !own_time {
            row.push(format!("{:.decimals$}", i as f64 / set.fs_hz));
        }
        row.extend(set.signals.iter().zip(&time).map(|(s, &t)| {
            if t {
                format!("{:.decimals$}", s.samples[i])
            } else {
                format!("{}", s.samples[i])
            }
        }));
        w.write_record(&row).map_err(|e| bad(e.to_string()))?;
    }
    let bytes = w.into_inner().map_err(|e| bad(e.to_string()))?;
    write_bytes(path, &bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> &'static Path {
        Path::new("m.csv")
    }

    #[test]
    fn semicolon_decimal_comma_and_units() {
        let t = "Zeit [s];Strom (A);U\n0,000;1,5;2\n0,001;2,5;3\n0,002;3,5;4\n";
        let s = parse_csv(p(), t.as_bytes(), &CsvOptions::default()).unwrap();
        assert_eq!(s.fs_hz, 1000.0);
        assert_eq!(s.names(), vec!["Strom", "U"]);
        assert_eq!(s.signals[0].unit, "A");
        assert_eq!(s.signals[0].samples, vec![1.5, 2.5, 3.5]);
    }

    #[test]
    fn tab_and_given_rate_and_headerless() {
        let t = "1\t2\n3\t4\n";
        let s = parse_csv(
            p(),
            t.as_bytes(),
            &CsvOptions {
                fs_hz: Some(10.0),
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(s.names(), vec!["col1", "col2"]);
        assert_eq!(s.signals[1].samples, vec![2.0, 4.0]);
    }

    #[test]
    fn six_digit_times_give_a_round_rate() {
        // 12.8 kHz printed with 6 decimals: steps alternate 0.000078 / 0.000079
        let mut t = String::from("time,x\n");
        for i in 0..1000 {
            t.push_str(&format!("{:.6},{}\n", i as f64 / 12800.0, i));
        }
        let s = parse_csv(p(), t.as_bytes(), &CsvOptions::default()).unwrap();
        assert_eq!(s.fs_hz, 12800.0);
    }

    #[test]
    fn errors_name_the_line() {
        let t = "time,x\n0,1\n0.1,zz\n";
        let m = parse_csv(p(), t.as_bytes(), &CsvOptions::default())
            .unwrap_err()
            .to_string();
        assert!(
            m.contains("m.csv") && m.contains("line 3") && m.contains("`zz`"),
            "{m}"
        );
        let t = "time,x\n0,1\n0.1\n";
        let m = parse_csv(p(), t.as_bytes(), &CsvOptions::default())
            .unwrap_err()
            .to_string();
        assert!(m.contains("line 3"), "{m}");
        let t = "a,b\n0,1\n";
        let e = parse_csv(p(), t.as_bytes(), &CsvOptions::default()).unwrap_err();
        assert!(matches!(e, IoError::SamplingRate { .. }));
        let t = "time,x\n0,1\n0.1,2\n0.5,3\n";
        let m = parse_csv(p(), t.as_bytes(), &CsvOptions::default())
            .unwrap_err()
            .to_string();
        assert!(m.contains("non-uniform") && m.contains("line 3"), "{m}"); // first step 0.1 vs mean 0.25
    }
}
