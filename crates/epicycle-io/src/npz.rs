//! NumPy `.npy` (format version 1.0) and `.npz` (a zip of `.npy` members).
//!
//! Writing: each array is a little-endian f64 (`'<f8'`) C-order array, its header
//! padded with spaces so that the data starts on a 64-byte boundary; members are stored
//! uncompressed, as `numpy.savez` does. `numpy.load(path)["name"]` gives the array.
//! String arrays are `'<U{n}'` (UCS-4), loaded without pickle; [`write_npz_signals`]
//! writes the channel names and units so (`channels`, `units`).
//!
//! Reading (for round trips and for data saved by numpy): dtypes `f8 f4 i8 i4 i2 i1 u8
//! u4 u2 u1` in either byte order, C or Fortran order, converted to f64 (flattened);
//! 1-D string arrays (`U`, `S`) with [`parse_npy_strings`].

use std::io::{Read, Write};
use std::path::Path;

use crate::error::{IoError, Result, format_err};
use crate::files::{read_bytes, write_bytes};
use crate::signal::{Signal, SignalSet};

const FMT: &str = "NPZ";

/// The `.npy` format 1.0 preamble for `descr` and `shape`: magic, version, header length
/// and the header dict, padded with spaces and ended by a newline so that the data starts
/// on a 64-byte boundary.
fn npy_preamble(descr: &str, shape: &[usize]) -> Vec<u8> {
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
    let mut header =
        format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape_txt}, }}");
    // magic (6) + version (2) + header length (2) + header, newline-terminated, to a multiple of 64
    let total = (10 + header.len() + 1).div_ceil(64) * 64;
    while 10 + header.len() + 1 < total {
        header.push(' ');
    }
    header.push('\n');
    let mut out = Vec::with_capacity(total);
    out.extend(b"\x93NUMPY\x01\x00");
    out.extend((header.len() as u16).to_le_bytes());
    out.extend(header.as_bytes());
    out
}

/// Encode one 1-D or N-D f64 array as `.npy` bytes. `shape` must multiply to `data.len()`.
pub fn npy_bytes(shape: &[usize], data: &[f64]) -> Vec<u8> {
    let mut out = npy_preamble("<f8", shape);
    out.reserve(data.len() * 8);
    for v in data {
        out.extend(v.to_le_bytes());
    }
    out
}

/// Encode a 1-D array of strings as `.npy` bytes of dtype `<U{n}` (little-endian UCS-4,
/// `n` the longest string in characters, at least 1, shorter ones padded with NULs), as
/// `numpy.save(f, numpy.array(values))` does; `numpy.load` reads it without pickle.
pub(crate) fn npy_unicode_bytes(values: &[&str]) -> Vec<u8> {
    let width = values
        .iter()
        .map(|v| v.chars().count())
        .max()
        .unwrap_or(0)
        .max(1);
    let mut out = npy_preamble(&format!("<U{width}"), &[values.len()]);
    out.reserve(values.len() * width * 4);
    for v in values {
        let n = v.chars().count();
        for c in v.chars() {
            out.extend((c as u32).to_le_bytes());
        }
        out.extend(std::iter::repeat_n(0u8, (width - n) * 4));
    }
    out
}

/// The parsed header of a `.npy` member.
struct NpyHeader {
    descr: String,
    fortran: bool,
    shape: Vec<usize>,
    count: usize,
    /// Offset of the data.
    body: usize,
}

fn npy_header(path: &Path, what: &str, b: &[u8]) -> Result<NpyHeader> {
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
    Ok(NpyHeader {
        descr,
        fortran,
        shape,
        count,
        body: hstart + hlen,
    })
}

/// Split a dtype string into (big-endian, type code without the byte-order mark).
fn byte_order(descr: &str) -> (bool, &str) {
    match descr.as_bytes().first() {
        Some(b'>') => (true, &descr[1..]),
        Some(b'<') | Some(b'|') | Some(b'=') => (false, &descr[1..]),
        _ => (false, descr),
    }
}

/// Decode a 1-D `.npy` array of strings: dtype `U{n}` (UCS-4, either byte order) or
/// `S{n}` (bytes, read as UTF-8). Trailing NULs are removed, as numpy does. Any other
/// dtype, a shape that is not 1-D, truncated data or an invalid character is an error
/// naming `path` and `what`.
pub fn parse_npy_strings(path: &Path, what: &str, b: &[u8]) -> Result<Vec<String>> {
    let err = |m: String| format_err(path, FMT, None, format!("{what}: {m}"));
    let h = npy_header(path, what, b)?;
    let (big, code) = byte_order(&h.descr);
    let (unicode, width) = match (code.chars().next(), code.get(1..).map(str::parse::<usize>)) {
        (Some('U'), Some(Ok(n))) => (true, n),
        (Some('S'), Some(Ok(n))) => (false, n),
        _ => {
            return Err(err(format!("dtype `{}` is not a string array", h.descr)));
        }
    };
    if h.shape.len() != 1 {
        return Err(err(format!("shape {:?} is not 1-D", h.shape)));
    }
    let item = if unicode {
        width.checked_mul(4)
    } else {
        Some(width)
    };
    let need = item.and_then(|i| i.checked_mul(h.count));
    let body = &b[h.body..];
    let (item, need) = match (item, need) {
        (Some(i), Some(n)) if body.len() >= n => (i, n),
        _ => {
            return Err(err(format!(
                "{} strings of dtype `{}` expected, {} bytes present",
                h.count,
                h.descr,
                body.len()
            )));
        }
    };
    // one String per entry, whatever the data holds (none at width 0)
    crate::limits::check(
        path,
        &format!("{what}: {} strings", h.count),
        (h.count as u64).saturating_mul(std::mem::size_of::<String>() as u64),
    )?;
    if item == 0 {
        return Ok(vec![String::new(); h.count]);
    }
    body[..need]
        .chunks_exact(item)
        .enumerate()
        .map(|(i, c)| {
            let s = if unicode {
                c.chunks_exact(4)
                    .map(|u| {
                        let a = [u[0], u[1], u[2], u[3]];
                        let v = if big {
                            u32::from_be_bytes(a)
                        } else {
                            u32::from_le_bytes(a)
                        };
                        char::from_u32(v)
                            .ok_or_else(|| err(format!("entry {i}: invalid character {v:#x}")))
                    })
                    .collect::<Result<String>>()?
            } else {
                String::from_utf8(c.to_vec())
                    .map_err(|_| err(format!("entry {i}: not UTF-8 text")))?
            };
            Ok(s.trim_end_matches('\0').to_string())
        })
        .collect()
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
pub(crate) fn parse_npy(path: &Path, what: &str, b: &[u8]) -> Result<NpyArray> {
    let err = |m: String| format_err(path, FMT, None, format!("{what}: {m}"));
    let NpyHeader {
        descr,
        fortran,
        shape,
        count,
        body,
    } = npy_header(path, what, b)?;
    let (big, code) = byte_order(&descr);
    let body = &b[body..];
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

/// One member of an `.npz` file to write.
#[derive(Debug, Clone, Copy)]
pub enum NpzMember<'a> {
    /// A 1-D `<f8` array.
    F64(&'a [f64]),
    /// A 1-D `<U{n}` array of strings.
    Text(&'a [&'a str]),
    /// A 0-d `<f8` array: a scalar (`float(d["fs_hz"])` in numpy).
    Scalar(f64),
}

/// Write named 1-D f64 arrays to an `.npz` file.
pub fn write_npz(path: &Path, arrays: &[(&str, &[f64])]) -> Result<()> {
    let members: Vec<(&str, NpzMember)> = arrays
        .iter()
        .map(|(n, d)| (*n, NpzMember::F64(d)))
        .collect();
    write_npz_members(path, &members)
}

/// Write named 1-D members (f64 or string arrays) to an `.npz` file, in the given order.
pub fn write_npz_members(path: &Path, members: &[(&str, NpzMember)]) -> Result<()> {
    let bad = |m: String| IoError::InvalidData {
        path: path.to_path_buf(),
        message: m,
    };
    let mut zw = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opt = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Stored)
        .large_file(true);
    for (name, member) in members {
        if name.is_empty() || name.contains(['/', '\\']) {
            return Err(bad(format!("array name `{name}` is not a plain file name")));
        }
        zw.start_file(format!("{name}.npy"), opt)
            .map_err(|e| bad(e.to_string()))?;
        let bytes = match member {
            NpzMember::F64(data) => npy_bytes(&[data.len()], data),
            NpzMember::Text(values) => npy_unicode_bytes(values),
            NpzMember::Scalar(v) => npy_bytes(&[], &[*v]),
        };
        zw.write_all(&bytes).map_err(|e| bad(e.to_string()))?;
    }
    let cur = zw.finish().map_err(|e| bad(e.to_string()))?;
    write_bytes(path, &cur.into_inner())
}

/// The members of an `.npz` file as raw `.npy` bytes: (name without `.npy`, bytes), in
/// archive order.
fn npz_members(path: &Path) -> Result<Vec<(String, Vec<u8>)>> {
    let buf = read_bytes(path)?;
    let archive = buf.len() as u64;
    let mut za = zip::ZipArchive::new(std::io::Cursor::new(buf))
        .map_err(|e| format_err(path, FMT, None, format!("not a zip archive: {e}")))?;
    let mut out = Vec::new();
    // The archive, held while it is read, and its members' declared sizes, added up,
    // must fit the reading limit; a member yields no more than it declares, and no more
    // is reserved for it than its compressed bytes can give (deflate inflates 1032
    // times at most; a stored member not at all), whatever its header claims.
    let mut total = archive;
    for i in 0..za.len() {
        let mut f = za
            .by_index(i)
            .map_err(|e| format_err(path, FMT, None, e.to_string()))?;
        let name = f
            .name()
            .map_err(|e| format_err(path, FMT, None, e.to_string()))?
            .to_string();
        let size = f.size();
        total = total.saturating_add(size);
        crate::limits::check(path, &format!("member {name} and those before it"), total)?;
        let most = match f.compression() {
            zip::CompressionMethod::Stored => f.compressed_size(),
            _ => f.compressed_size().saturating_mul(1032).saturating_add(64),
        };
        let mut bytes = Vec::with_capacity(size.min(most) as usize);
        let read_err =
            |e: std::io::Error| format_err(path, FMT, None, format!("member {name}: {e}"));
        (&mut f)
            .take(size)
            .read_to_end(&mut bytes)
            .map_err(read_err)?;
        if (bytes.len() as u64) < size {
            return Err(format_err(
                path,
                FMT,
                None,
                format!(
                    "member {name} holds {} bytes, not the {size} it declares",
                    bytes.len()
                ),
            ));
        }
        // The zip format's CRC-32 of the member's data: the zip reader checks it only
        // when a member is read past its end, which the size limit above stops short of.
        let expected = f.crc32();
        let mut crc = flate2::Crc::new();
        crc.update(&bytes);
        if crc.sum() != expected {
            return Err(IoError::Checksum {
                path: path.to_path_buf(),
                member: format!("member {name}"),
                kind: "CRC-32",
                expected,
                found: crc.sum(),
            });
        }
        // and the member ends where it says (a deflated member could hold more)
        if f.read(&mut [0u8; 1]).map_err(read_err)? != 0 {
            return Err(format_err(
                path,
                FMT,
                None,
                format!("member {name} holds more than the {size} bytes it declares"),
            ));
        }
        out.push((name, bytes));
    }
    Ok(out)
}

/// Read every numeric member of an `.npz` file: (name without `.npy`, array), in archive
/// order. The `channels` and `units` string arrays of [`write_npz_signals`] are left out
/// (see [`read_npz_signals`] for them); any other non-numeric member is an error.
pub fn read_npz(path: &Path) -> Result<Vec<(String, NpyArray)>> {
    let mut out = Vec::new();
    for (member, bytes) in npz_members(path)? {
        let name = member.trim_end_matches(".npy");
        if (name == "channels" || name == "units") && is_string_member(path, &member, &bytes)? {
            continue;
        }
        let arr = parse_npy(path, &member, &bytes)?;
        out.push((name.to_string(), arr));
    }
    Ok(out)
}

/// Names of the members [`write_npz_signals`] adds after the channels: the rate, the
/// channel names and their units.
pub const RESERVED_NAMES: [&str; 3] = ["fs_hz", "channels", "units"];

/// Write a [`SignalSet`]: one `<f8` array per channel, then `fs_hz` (a 0-d array: `float(d["fs_hz"])`), then
/// `channels` and `units`, two `<U{n}` string arrays with the name and the unit (`""`
/// when unknown) of every channel in column order. A channel named like one of these
/// ([`RESERVED_NAMES`]) is refused.
pub fn write_npz_signals(path: &Path, set: &SignalSet) -> Result<()> {
    if let Some(n) = RESERVED_NAMES.iter().find(|n| set.get(n).is_some()) {
        return Err(IoError::InvalidData {
            path: path.to_path_buf(),
            message: format!("a channel is called `{n}`, the name of an array the file adds"),
        });
    }
    let mut members: Vec<(&str, NpzMember)> = Vec::with_capacity(set.signals.len() + 3);
    let mut names: Vec<&str> = Vec::with_capacity(set.signals.len());
    let mut units: Vec<&str> = Vec::with_capacity(set.signals.len());
    for s in &set.signals {
        members.push((&s.name, NpzMember::F64(&s.samples)));
        names.push(&s.name);
        units.push(&s.unit);
    }
    members.push(("fs_hz", NpzMember::Scalar(set.fs_hz)));
    members.push(("channels", NpzMember::Text(&names)));
    members.push(("units", NpzMember::Text(&units)));
    write_npz_members(path, &members)
}

/// Is this `.npy` member an array of strings (dtype `U` or `S`)?
fn is_string_member(path: &Path, what: &str, b: &[u8]) -> Result<bool> {
    let h = npy_header(path, what, b)?;
    Ok(matches!(
        byte_order(&h.descr).1.chars().next(),
        Some('U' | 'S')
    ))
}

/// Read an `.npz` as channels: arrays with more than one value are channels, one-value
/// arrays (0-d, or of shape `(1,)`) scalars; the rate is `fs_hz` if given, else the
/// `fs_hz` (or `fs`) array. A channel is a vector: at most one axis longer than 1
/// (`(n,)`, `(n, 1)`, `(1, n)`); a 2-D (or N-D) array such as `(n, k)` is refused as
/// [`IoError::Unsupported`] naming the member and its shape, not flattened into one
/// channel (which axis holds the channels is the writer's convention, not the file's).
///
/// Units come from the `channels` / `units` pair when the file has it (two 1-D string
/// arrays of the same length; the unit of `channels[i]` is `units[i]`); these two are not
/// read as data. A pair that is incomplete (one string array without the other),
/// not made of strings, of different lengths, or naming an array the file does not
/// have is an [`IoError::Format`] error. Without the pair the units stay empty.
pub fn read_npz_signals(path: &Path, fs_hz: Option<f64>) -> Result<SignalSet> {
    let members = npz_members(path)?;
    let bad = |m: String| format_err(path, FMT, None, m);
    let find = |n: &str| {
        members
            .iter()
            .find(|(name, _)| name.trim_end_matches(".npy") == n)
    };
    let (chan_m, unit_m) = (find("channels"), find("units"));
    let labels: Option<(Vec<String>, Vec<String>)> = match (chan_m, unit_m) {
        (None, None) => None,
        (Some((cn, cb)), Some((un, ub))) => {
            let c = parse_npy_strings(path, cn, cb)?;
            let u = parse_npy_strings(path, un, ub)?;
            if c.len() != u.len() {
                return Err(bad(format!(
                    "`channels` has {} names but `units` {} units",
                    c.len(),
                    u.len()
                )));
            }
            Some((c, u))
        }
        (Some((n, b)), None) | (None, Some((n, b))) => {
            if is_string_member(path, n, b)? {
                let (have, missing) = if chan_m.is_some() {
                    ("channels", "units")
                } else {
                    ("units", "channels")
                };
                return Err(bad(format!("a `{have}` string array without `{missing}`")));
            }
            None // a numeric array that happens to be called so: data, as any other
        }
    };
    let mut set = SignalSet::default();
    for (member, bytes) in &members {
        let name = member.trim_end_matches(".npy");
        if labels.is_some() && (name == "channels" || name == "units") {
            continue;
        }
        let a = parse_npy(path, member, bytes)?;
        if a.shape.iter().filter(|&&d| d > 1).count() > 1 {
            return Err(IoError::Unsupported {
                path: path.to_path_buf(),
                format: FMT,
                message: format!(
                    "member {member}: an array of shape ({}) is not one channel; save each \
                     channel as its own 1-D array (np.savez(f, a=x[:, 0], b=x[:, 1]))",
                    a.shape
                        .iter()
                        .map(|d| d.to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            });
        }
        if a.data.len() == 1 {
            set.scalars.push((name.to_string(), a.data[0]));
        } else {
            set.signals.push(Signal {
                name: name.to_string(),
                unit: String::new(),
                fs_hz: 0.0,
                samples: a.data,
            });
        }
    }
    if let Some((names, units)) = labels {
        for (n, u) in names.into_iter().zip(units) {
            if let Some(s) = set.signals.iter_mut().find(|s| s.name == n) {
                s.unit = u;
            } else if set.scalar(&n).is_none() {
                return Err(bad(format!(
                    "`channels` names `{n}`, which is no array of the file"
                )));
            }
        }
    }
    let stored = ["fs_hz", "fs"]
        .iter()
        .find_map(|n| set.scalar(n).map(|f| (*n, f)));
    let fs = match (fs_hz, stored) {
        (Some(f), _) => Some(f),
        // a stored rate that is not positive is reported as missing, below
        (None, Some((_, f))) if !(f.is_finite() && f > 0.0) => None,
        (None, Some((n, f))) => Some(crate::rate::check_file_rate(
            path,
            f,
            &format!("the array `{n}`"),
        )?),
        (None, None) => None,
    }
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

    #[test]
    fn unicode_header_is_aligned_and_parses_back() {
        let b = npy_unicode_bytes(&["time_s", "", "m/s²"]);
        let hlen = u16::from_le_bytes([b[8], b[9]]) as usize;
        assert_eq!((10 + hlen) % 64, 0);
        assert_eq!(b[10 + hlen - 1], b'\n');
        assert!(String::from_utf8_lossy(&b[10..10 + hlen]).contains("'descr': '<U6'"));
        assert_eq!(b.len(), 10 + hlen + 3 * 6 * 4);
        let s = parse_npy_strings(Path::new("x"), "a", &b).unwrap();
        assert_eq!(s, vec!["time_s", "", "m/s²"]);
        assert!(parse_npy_strings(Path::new("x"), "a", &npy_bytes(&[1], &[1.0])).is_err());
        assert!(parse_npy_strings(Path::new("x"), "a", &b[..b.len() - 1]).is_err());
    }
}
