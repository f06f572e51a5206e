//! MATLAB MAT-file level 5 (the format of MATLAB 5 to 7.2; not the HDF5-based v7.3).
//!
//! Reading: numeric arrays (`double`, `single`, `int8`..`uint64`, real part; the
//! imaginary part of complex arrays is kept in [`MatVariable::imag`]) at the top level,
//! in either byte order (from the header's `MI`/`IM` indicator), stored plainly or in
//! `miCOMPRESSED` elements (zlib, decompressed with flate2). The stored element type
//! may be narrower than the class (MATLAB stores a `double` array of small integers as
//! `miUINT8`): every value is converted to f64. Char, cell, struct, sparse and object
//! arrays are skipped.
//!
//! Writing: uncompressed level 5, little-endian, `double` matrices, readable by MATLAB,
//! Octave and `scipy.io.loadmat`.

use std::io::Read;
use std::path::Path;

use crate::error::{IoError, Result, format_err, read_bytes, write_bytes};
use crate::signal::{Signal, SignalSet};

const FMT: &str = "MAT";

/// One numeric variable of a MAT file.
#[derive(Debug, Clone, PartialEq)]
pub struct MatVariable {
    /// Variable name.
    pub name: String,
    /// Dimensions (at least two, MATLAB style: `[rows, cols, ...]`).
    pub dims: Vec<usize>,
    /// Real part, column-major, converted to f64.
    pub data: Vec<f64>,
    /// Imaginary part of a complex array.
    pub imag: Option<Vec<f64>>,
}

impl MatVariable {
    /// True for a row or column vector (or scalar).
    pub fn is_vector(&self) -> bool {
        self.dims.iter().filter(|&&d| d > 1).count() <= 1
    }
}

/// Read the numeric variables of a MAT v5 file, in file order.
pub fn read_mat(path: &Path) -> Result<Vec<MatVariable>> {
    let buf = read_bytes(path)?;
    parse_mat(path, &buf)
}

/// Read a MAT file as channels: every numeric vector with at least two values becomes a
/// [`Signal`] (unit unknown), every scalar goes to [`SignalSet::scalars`]. MAT files do
/// not store a sampling rate: `fs_hz` is used when given, otherwise a scalar variable
/// named `fs_hz`, `fs`, `Fs`, `sample_rate` or `sampling_rate` \[Hz\]; without either
/// this is an [`IoError::SamplingRate`] error.
pub fn read_mat_signals(path: &Path, fs_hz: Option<f64>) -> Result<SignalSet> {
    let vars = read_mat(path)?;
    let mut scalars = Vec::new();
    let mut vectors = Vec::new();
    for v in vars {
        if v.data.len() == 1 {
            scalars.push((v.name, v.data[0]));
        } else if v.is_vector() && !v.data.is_empty() {
            vectors.push(v);
        }
    }
    let stored = ["fs_hz", "fs", "Fs", "sample_rate", "sampling_rate"]
        .iter()
        .find_map(|n| scalars.iter().find(|(s, _)| s == n).map(|(_, v)| *v));
    let fs = fs_hz.or(stored).ok_or_else(|| IoError::SamplingRate {
        path: path.to_path_buf(),
        message: "a MAT file stores no sampling rate: give it (e.g. --fs 12000)".into(),
    })?;
    if !(fs.is_finite() && fs > 0.0) {
        return Err(IoError::SamplingRate {
            path: path.to_path_buf(),
            message: format!("sampling rate {fs} Hz is not positive"),
        });
    }
    let signals = vectors
        .into_iter()
        .map(|v| Signal {
            name: v.name,
            unit: String::new(),
            fs_hz: fs,
            samples: v.data,
        })
        .collect();
    Ok(SignalSet {
        fs_hz: fs,
        signals,
        scalars,
    })
}

struct Reader<'a> {
    path: &'a Path,
    b: &'a [u8],
    big: bool,
}

impl Reader<'_> {
    fn u32_at(&self, at: usize) -> Result<u32> {
        let s = self
            .b
            .get(at..at + 4)
            .ok_or_else(|| format_err(self.path, FMT, None, format!("truncated at byte {at}")))?;
        let a = [s[0], s[1], s[2], s[3]];
        Ok(if self.big {
            u32::from_be_bytes(a)
        } else {
            u32::from_le_bytes(a)
        })
    }

    /// Tag at `at`: (type, byte count, data offset, offset of the next element).
    fn tag(&self, at: usize) -> Result<(u32, usize, usize, usize)> {
        let first = self.u32_at(at)?;
        if first >> 16 != 0 {
            // small data element: 2 bytes count, 2 bytes type, 4 bytes data
            let ty = first & 0xffff;
            let n = (first >> 16) as usize;
            if n > 4 {
                return Err(format_err(
                    self.path,
                    FMT,
                    None,
                    format!("small element of {n} bytes at byte {at}"),
                ));
            }
            if at + 8 > self.b.len() {
                return Err(format_err(
                    self.path,
                    FMT,
                    None,
                    format!("truncated at byte {at}"),
                ));
            }
            return Ok((ty, n, at + 4, at + 8));
        }
        let n = self.u32_at(at + 4)? as usize;
        let data = at + 8;
        let next = if first == 15 {
            data + n
        } else {
            data + n.div_ceil(8) * 8
        };
        if data + n > self.b.len() {
            return Err(format_err(
                self.path,
                FMT,
                None,
                format!(
                    "element at byte {at} declares {n} bytes, only {} left",
                    self.b.len().saturating_sub(data)
                ),
            ));
        }
        Ok((first, n, data, next))
    }

    fn numbers(&self, ty: u32, data: &[u8]) -> Result<Vec<f64>> {
        let big = self.big;
        macro_rules! conv {
            ($t:ty, $n:expr) => {
                decode_numbers!(data, $t, $n, big)
            };
        }
        Ok(match ty {
            1 => data.iter().map(|&v| v as i8 as f64).collect(),
            2 => data.iter().map(|&v| v as f64).collect(),
            3 => conv!(i16, 2),
            4 => conv!(u16, 2),
            5 => conv!(i32, 4),
            6 => conv!(u32, 4),
            7 => conv!(f32, 4),
            9 => conv!(f64, 8),
            12 => conv!(i64, 8),
            13 => conv!(u64, 8),
            t => {
                return Err(format_err(
                    self.path,
                    FMT,
                    None,
                    format!("numeric data of unknown type {t}"),
                ));
            }
        })
    }

    /// Parse a miMATRIX body; `None` when it is not a numeric array.
    fn matrix(&self, start: usize, end: usize) -> Result<Option<MatVariable>> {
        if end == start {
            return Ok(None); // empty placeholder
        }
        let (ty, n, d, next) = self.tag(start)?;
        if ty != 6 || n < 8 {
            return Err(format_err(
                self.path,
                FMT,
                None,
                format!("array flags expected at byte {start}"),
            ));
        }
        let flags = self.u32_at(d)?;
        let class = flags & 0xff;
        let complex = flags & 0x0800 != 0;
        let (ty, n, d, next2) = self.tag(next)?;
        if ty != 5 {
            return Err(format_err(
                self.path,
                FMT,
                None,
                format!("dimensions expected at byte {next}"),
            ));
        }
        let dims: Vec<usize> = (0..n / 4)
            .map(|i| {
                self.u32_at(d + 4 * i)
                    .map(|v| v as i32)
                    .map(|v| v.max(0) as usize)
            })
            .collect::<Result<_>>()?;
        let (ty, n, d, next3) = self.tag(next2)?;
        if ty != 1 {
            return Err(format_err(
                self.path,
                FMT,
                None,
                format!("array name expected at byte {next2}"),
            ));
        }
        let name = String::from_utf8_lossy(&self.b[d..d + n]).into_owned();
        if !(6..=15).contains(&class) {
            return Ok(None); // char, cell, struct, sparse, object...
        }
        let count = dims
            .iter()
            .try_fold(1usize, |acc, &d| acc.checked_mul(d))
            .ok_or_else(|| {
                format_err(
                    self.path,
                    FMT,
                    None,
                    format!("variable `{name}`: dimensions {dims:?} overflow"),
                )
            })?;
        let (ty, n, d, next4) = self.tag(next3)?;
        let data = self.numbers(ty, &self.b[d..d + n])?;
        if data.len() != count {
            return Err(format_err(
                self.path,
                FMT,
                None,
                format!(
                    "variable `{name}`: {count} values expected from its dimensions, {} stored",
                    data.len()
                ),
            ));
        }
        let imag = if complex {
            let (ty, n, d, _) = self.tag(next4)?;
            Some(self.numbers(ty, &self.b[d..d + n])?)
        } else {
            None
        };
        Ok(Some(MatVariable {
            name,
            dims,
            data,
            imag,
        }))
    }
}

/// Parse MAT v5 content in memory (`path` only names the file in errors).
pub fn parse_mat(path: &Path, buf: &[u8]) -> Result<Vec<MatVariable>> {
    if buf.len() < 128 {
        return Err(format_err(
            path,
            FMT,
            None,
            "shorter than the 128-byte header",
        ));
    }
    if buf.starts_with(b"MATLAB 7.3") {
        return Err(IoError::Unsupported {
            path: path.to_path_buf(),
            format: FMT,
            message: "MAT v7.3 (HDF5) files are not read; save with -v7 or -v6".into(),
        });
    }
    let big = match &buf[126..128] {
        b"IM" => false,
        b"MI" => true,
        _ => {
            return Err(format_err(
                path,
                FMT,
                None,
                "no MAT v5 endian indicator (not a level-5 MAT file?)",
            ));
        }
    };
    let mut vars = Vec::new();
    parse_elements(path, buf, 128, big, &mut vars, 0)?;
    Ok(vars)
}

fn parse_elements(
    path: &Path,
    buf: &[u8],
    mut at: usize,
    big: bool,
    vars: &mut Vec<MatVariable>,
    depth: u32,
) -> Result<()> {
    let r = Reader { path, b: buf, big };
    while at + 8 <= buf.len() {
        let (ty, n, d, next) = r.tag(at)?;
        match ty {
            14 => {
                if let Some(v) = r.matrix(d, d + n)? {
                    vars.push(v);
                }
            }
            15 => {
                if depth > 0 {
                    return Err(format_err(path, FMT, None, "nested compressed element"));
                }
                let mut out = Vec::new();
                flate2::read::ZlibDecoder::new(&buf[d..d + n])
                    .read_to_end(&mut out)
                    .map_err(|e| {
                        format_err(
                            path,
                            FMT,
                            None,
                            format!("compressed element at byte {at}: {e}"),
                        )
                    })?;
                parse_elements(path, &out, 0, big, vars, depth + 1)?;
            }
            _ => {}
        }
        at = next;
    }
    Ok(())
}

/// One variable to write: a `rows x cols` double matrix, `data` column-major.
#[derive(Debug, Clone, Copy)]
pub struct MatArray<'a> {
    /// Variable name: a MATLAB identifier (letter, then letters, digits, `_`; at most 63).
    pub name: &'a str,
    /// Rows.
    pub rows: usize,
    /// Columns.
    pub cols: usize,
    /// `rows * cols` values, column-major.
    pub data: &'a [f64],
}

impl<'a> MatArray<'a> {
    /// A column vector `n x 1`.
    pub fn column(name: &'a str, data: &'a [f64]) -> Self {
        MatArray {
            name,
            rows: data.len(),
            cols: 1,
            data,
        }
    }
}

/// Is `name` a valid MATLAB variable name?
pub fn is_matlab_identifier(name: &str) -> bool {
    let mut c = name.chars();
    matches!(c.next(), Some(f) if f.is_ascii_alphabetic())
        && name.len() <= 63
        && name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
}

/// Write `arrays` to an uncompressed little-endian MAT v5 file.
pub fn write_mat(path: &Path, arrays: &[MatArray]) -> Result<()> {
    let mut out = Vec::new();
    let mut text = format!(
        "MATLAB 5.0 MAT-file, Platform: {}, Created by: epicycle",
        std::env::consts::OS
    )
    .into_bytes();
    text.resize(116, b' ');
    out.extend(text);
    out.extend([0u8; 8]); // no subsystem data
    out.extend(0x0100u16.to_le_bytes());
    out.extend(b"IM");
    for a in arrays {
        if !is_matlab_identifier(a.name) {
            return Err(IoError::InvalidData {
                path: path.to_path_buf(),
                message: format!("`{}` is not a MATLAB variable name", a.name),
            });
        }
        if a.rows.checked_mul(a.cols) != Some(a.data.len())
            || a.rows > i32::MAX as usize
            || a.cols > i32::MAX as usize
        {
            return Err(IoError::InvalidData {
                path: path.to_path_buf(),
                message: format!(
                    "`{}`: {} values for {} x {}",
                    a.name,
                    a.data.len(),
                    a.rows,
                    a.cols
                ),
            });
        }
        let mut body = Vec::new();
        element(&mut body, 6, &[6u8, 0, 0, 0, 0, 0, 0, 0]); // flags: mxDOUBLE_CLASS
        let mut dims = Vec::new();
        dims.extend((a.rows as i32).to_le_bytes());
        dims.extend((a.cols as i32).to_le_bytes());
        element(&mut body, 5, &dims);
        element(&mut body, 1, a.name.as_bytes());
        let data: Vec<u8> = a.data.iter().flat_map(|v| v.to_le_bytes()).collect();
        element(&mut body, 9, &data);
        if body.len() > u32::MAX as usize {
            return Err(IoError::InvalidData {
                path: path.to_path_buf(),
                message: format!("`{}` is larger than 4 GiB", a.name),
            });
        }
        out.extend(14u32.to_le_bytes());
        out.extend((body.len() as u32).to_le_bytes());
        out.extend(body);
    }
    write_bytes(path, &out)
}

/// Append a tagged element, padded to 8 bytes.
fn element(out: &mut Vec<u8>, ty: u32, data: &[u8]) {
    out.extend(ty.to_le_bytes());
    out.extend((data.len() as u32).to_le_bytes());
    out.extend(data);
    out.resize(out.len().div_ceil(8) * 8, 0);
}

/// Write a [`SignalSet`] as column vectors named after the channels (invalid characters
/// replaced by `_`), plus a scalar `fs_hz`.
pub fn write_mat_signals(path: &Path, set: &SignalSet) -> Result<()> {
    let names: Vec<String> = set.signals.iter().map(|s| matlab_name(&s.name)).collect();
    let fs = [set.fs_hz];
    let mut arrays: Vec<MatArray> = set
        .signals
        .iter()
        .zip(&names)
        .map(|(s, n)| MatArray::column(n, &s.samples))
        .collect();
    arrays.push(MatArray {
        name: "fs_hz",
        rows: 1,
        cols: 1,
        data: &fs,
    });
    write_mat(path, &arrays)
}

/// Make a MATLAB identifier from any channel name.
pub fn matlab_name(name: &str) -> String {
    let mut s: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if !s.starts_with(|c: char| c.is_ascii_alphabetic()) {
        s.insert(0, 'x');
    }
    s.truncate(63);
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn big_endian_and_compressed_elements() {
        // hand-built big-endian file with one compressed int16 1x3 matrix
        let mut m = Vec::new();
        let be = |v: u32| v.to_be_bytes();
        let mut body = Vec::new();
        body.extend(be(6));
        body.extend(be(8));
        body.extend(be(10)); // mxINT16_CLASS
        body.extend(be(0));
        body.extend(be(5));
        body.extend(be(8));
        body.extend(be(1));
        body.extend(be(3));
        // small element name "ab"
        body.extend(((2u32 << 16) | 1).to_be_bytes());
        body.extend(b"ab\0\0");
        body.extend(be(3));
        body.extend(be(6));
        for v in [-1i16, 2, 300] {
            body.extend(v.to_be_bytes());
        }
        body.extend([0, 0]);
        let mut el = Vec::new();
        el.extend(be(14));
        el.extend(be(body.len() as u32));
        el.extend(body);
        let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
        std::io::Write::write_all(&mut z, &el).unwrap();
        let zd = z.finish().unwrap();
        let mut head = vec![b' '; 116];
        head.extend([0; 8]);
        head.extend(0x0100u16.to_be_bytes());
        head.extend(b"MI");
        m.extend(head);
        m.extend(be(15));
        m.extend(be(zd.len() as u32));
        m.extend(zd);
        let v = parse_mat(Path::new("x.mat"), &m).unwrap();
        assert_eq!(v.len(), 1);
        assert_eq!(v[0].name, "ab");
        assert_eq!(v[0].dims, vec![1, 3]);
        assert_eq!(v[0].data, vec![-1.0, 2.0, 300.0]);
    }

    #[test]
    fn garbage_is_a_format_error() {
        let e = parse_mat(Path::new("g.mat"), &[0u8; 200]).unwrap_err();
        assert!(matches!(e, IoError::Format { .. }), "{e}");
        assert!(e.to_string().contains("g.mat"));
        assert!(!is_matlab_identifier("1x") && is_matlab_identifier("x_1"));
    }
}
