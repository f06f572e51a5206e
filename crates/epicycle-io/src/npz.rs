//! NumPy `.npy` (format version 1.0) and `.npz` (a zip of `.npy` members).
//!
//! Writing: each array is a little-endian f64 (`'<f8'`) C-order array, its header
//! padded with spaces so that the data starts on a 64-byte boundary; members are stored
//! uncompressed, as `numpy.savez` does. `numpy.load(path)["name"]` gives the array.
//!
//! Reading (for round trips and for data saved by numpy): dtypes `f8 f4 i8 i4 i2 i1 u8
//! u4 u2 u1` in either byte order, C or Fortran order, converted to f64 (flattened).

use std::io::{Read, Write};
use std::path::Path;

use crate::error::{IoError, Result, format_err, read_bytes, write_bytes};
use crate::signal::{Signal, SignalSet};

const FMT: &str = "NPZ";

/// Encode one 1-D or N-D f64 array as `.npy` bytes. `shape` must multiply to `data.len()`.
pub fn npy_bytes(shape: &[usize], data: &[f64]) -> Vec<u8> {
    let shape_txt = match shape.len() {
        1 => format!("({},)", shape[0]),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let mut header = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': {shape_txt}, }}");
    // magic (6) + version (2) + header length (2) + header, newline-terminated, to a multiple of 64
    let total = (10 + header.len() + 1).div_ceil(64) * 64;
    while 10 + header.len() + 1 < total {
        header.push(' ');
    }
    header.push('\n');
    let mut out = Vec::with_capacity(total + data.len() * 8);
    out.extend(b"\x93NUMPY\x01\x00");
    out.extend((header.len() as u16).to_le_bytes());
    out.extend(header.as_bytes());
    for v in data {
        out.extend(v.to_le_bytes());
    }
    out
}

/// An array read from a `.npy` member.
#[derive(Debug, Clone, PartialEq)]
pub struct NpyArray {
    /// Shape.
    pub shape: Vec<usize>,
    /// Values in C order, converted to f64.
    pub data: Vec<f64>,
}

/// Decode `.npy` bytes (`what` names the member in errors).
pub fn parse_npy(path: &Path, what: &str, b: &[u8]) -> Result<NpyArray> {
    let err = |m: String| format_err(path, FMT, None, format!("{what}: {m}"));
    if b.len() < 10 || &b[..6] != b"\x93NUMPY" {
        return Err(err("not a .npy array (bad magic)".into()));
    }
    let (hlen, hstart) = match b[6] {
        1 => (u16::from_le_bytes([b[8], b[9]]) as usize, 10),
        2 | 3 if b.len() >= 12 => (u32::from_le_bytes([b[8], b[9], b[10], b[11]]) as usize, 12),
        v => return Err(err(format!("npy format version {v} unknown"))),
    };
    let header = b
        .get(hstart..hstart + hlen)
        .ok_or_else(|| err("truncated header".into()))?;
    let header = String::from_utf8_lossy(header);
    let value_of = |key: &str| -> Option<String> {
        let i = header.find(&format!("'{key}'"))?;
        let rest = &header[i + key.len() + 2..];
        let rest = rest.trim_start().strip_prefix(':')?.trim_start();
        if let Some(r) = rest.strip_prefix('\'') {
            r.split('\'').next().map(str::to_string)
        } else if rest.starts_with('(') {
            rest.split(')').next().map(|s| s[1..].to_string())
        } else {
            rest.split([',', '}']).next().map(|s| s.trim().to_string())
        }
    };
    let descr = value_of("descr").ok_or_else(|| err("no descr in header".into()))?;
    let fortran = value_of("fortran_order")
        .map(|v| v == "True")
        .unwrap_or(false);
    let shape: Vec<usize> = value_of("shape")
        .ok_or_else(|| err("no shape in header".into()))?
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().map_err(|_| err(format!("bad shape entry `{s}`"))))
        .collect::<Result<_>>()?;
    let count = shape
        .iter()
        .try_fold(1usize, |acc, &d| acc.checked_mul(d))
        .ok_or_else(|| err(format!("shape {shape:?} overflows")))?;
    let (big, code) = match descr.as_bytes().first() {
        Some(b'>') => (true, &descr[1..]),
        Some(b'<') | Some(b'|') | Some(b'=') => (false, &descr[1..]),
        _ => (false, descr.as_str()),
    };
    let body = &b[hstart + hlen..];
    macro_rules! conv {
        ($t:ty, $n:expr) => {{
            if count.checked_mul($n).is_none_or(|b| body.len() < b) {
                return Err(err(format!(
                    "{count} values of {} bytes expected, {} bytes present",
                    $n,
                    body.len()
                )));
            }
            decode_numbers!(body[..count * $n], $t, $n, big)
        }};
    }
    let mut data = match code {
        "f8" => conv!(f64, 8),
        "f4" => conv!(f32, 4),
        "i8" => conv!(i64, 8),
        "i4" => conv!(i32, 4),
        "i2" => conv!(i16, 2),
        "i1" => conv!(i8, 1),
        "u8" => conv!(u64, 8),
        "u4" => conv!(u32, 4),
        "u2" => conv!(u16, 2),
        "u1" => conv!(u8, 1),
        other => {
            return Err(IoError::Unsupported {
                path: path.to_path_buf(),
                format: FMT,
                message: format!("{what}: dtype `{other}`"),
            });
        }
    };
    if fortran && shape.len() == 2 {
        let (r, c) = (shape[0], shape[1]);
        let mut t = vec![0.0; data.len()];
        for i in 0..r {
            for j in 0..c {
                t[i * c + j] = data[j * r + i];
            }
        }
        data = t;
    }
    Ok(NpyArray { shape, data })
}

/// Write named 1-D f64 arrays to an `.npz` file.
pub fn write_npz(path: &Path, arrays: &[(&str, &[f64])]) -> Result<()> {
    let bad = |m: String| IoError::InvalidData {
        path: path.to_path_buf(),
        message: m,
    };
    let mut zw = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opt = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Stored)
        .large_file(true);
    for (name, data) in arrays {
        if name.is_empty() || name.contains(['/', '\\']) {
            return Err(bad(format!("array name `{name}` is not a plain file name")));
        }
        zw.start_file(format!("{name}.npy"), opt)
            .map_err(|e| bad(e.to_string()))?;
        zw.write_all(&npy_bytes(&[data.len()], data))
            .map_err(|e| bad(e.to_string()))?;
    }
    let cur = zw.finish().map_err(|e| bad(e.to_string()))?;
    write_bytes(path, &cur.into_inner())
}

/// Read every member of an `.npz` file: (name without `.npy`, array), in archive order.
pub fn read_npz(path: &Path) -> Result<Vec<(String, NpyArray)>> {
    let buf = read_bytes(path)?;
    let mut za = zip::ZipArchive::new(std::io::Cursor::new(buf))
        .map_err(|e| format_err(path, FMT, None, format!("not a zip archive: {e}")))?;
    let mut out = Vec::new();
    for i in 0..za.len() {
        let mut f = za
            .by_index(i)
            .map_err(|e| format_err(path, FMT, None, e.to_string()))?;
        let name = f
            .name()
            .map_err(|e| format_err(path, FMT, None, e.to_string()))?
            .to_string();
        let mut bytes = Vec::new();
        f.read_to_end(&mut bytes)
            .map_err(|e| format_err(path, FMT, None, format!("member {name}: {e}")))?;
        let arr = parse_npy(path, &name, &bytes)?;
        out.push((name.trim_end_matches(".npy").to_string(), arr));
    }
    Ok(out)
}

/// Write a [`SignalSet`]: one array per channel, plus `fs_hz` (shape `(1,)`).
pub fn write_npz_signals(path: &Path, set: &SignalSet) -> Result<()> {
    let fs = [set.fs_hz];
    let mut arrays: Vec<(&str, &[f64])> = set
        .signals
        .iter()
        .map(|s| (s.name.as_str(), &s.samples[..]))
        .collect();
    if set.get("fs_hz").is_some() {
        return Err(IoError::InvalidData {
            path: path.to_path_buf(),
            message: "a channel is called `fs_hz`, the name of the rate array".into(),
        });
    }
    arrays.push(("fs_hz", &fs));
    write_npz(path, &arrays)
}

/// Read an `.npz` as channels: arrays with more than one value are channels, one-value
/// arrays scalars; the rate is `fs_hz` if given, else the `fs_hz` (or `fs`) array.
pub fn read_npz_signals(path: &Path, fs_hz: Option<f64>) -> Result<SignalSet> {
    let arrays = read_npz(path)?;
    let mut set = SignalSet::default();
    for (name, a) in arrays {
        if a.data.len() == 1 {
            set.scalars.push((name, a.data[0]));
        } else {
            set.signals.push(Signal {
                name,
                unit: String::new(),
                fs_hz: 0.0,
                samples: a.data,
            });
        }
    }
    let fs = fs_hz
        .or(set.scalar("fs_hz"))
        .or(set.scalar("fs"))
        .filter(|f| f.is_finite() && *f > 0.0)
        .ok_or_else(|| IoError::SamplingRate {
            path: path.to_path_buf(),
            message: "no positive `fs_hz` array in the npz and none given".into(),
        })?;
    set.fs_hz = fs;
    for s in &mut set.signals {
        s.fs_hz = fs;
    }
    Ok(set)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npy_header_is_aligned_and_parses_back() {
        let b = npy_bytes(&[3], &[1.0, -2.5, 3.25]);
        let hlen = u16::from_le_bytes([b[8], b[9]]) as usize;
        assert_eq!((10 + hlen) % 64, 0);
        assert_eq!(b[10 + hlen - 1], b'\n');
        let a = parse_npy(Path::new("x"), "a", &b).unwrap();
        assert_eq!(a.shape, vec![3]);
        assert_eq!(a.data, vec![1.0, -2.5, 3.25]);
    }
}
