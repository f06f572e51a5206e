//! MATLAB MAT-file level 5 (the format of MATLAB 5 to 7.2; not the HDF5-based v7.3).
//!
//! Reading: numeric arrays (`double`, `single`, `int8`..`uint64`, real part; the
//! imaginary part of complex arrays is kept in [`MatVariable::imag`]) at the top level,
//! in either byte order (from the header's `MI`/`IM` indicator), stored plainly or in
//! `miCOMPRESSED` elements (zlib, decompressed with flate2). The stored element type
//! may be narrower than the class (MATLAB stores a `double` array of small integers as
//! `miUINT8`): every value is converted to f64. Char, cell, struct, sparse, object,
//! function-handle and opaque arrays (classes 1 to 5, 16, 17) are skipped, except the
//! 1x1 struct `units` of char fields that [`read_mat_signals`] takes the channel units
//! from; an array class outside 1 to 17 is damage, an [`IoError::Format`] error naming
//! the variable.
//!
//! Writing: uncompressed level 5, little-endian, `double` matrices, readable by MATLAB,
//! Octave and `scipy.io.loadmat`, and 1x1 structs of char row vectors
//! ([`MatTextStruct`]; [`write_mat_signals`] writes the units so: `units.i_a` in
//! MATLAB).

use std::io::Read;
use std::path::Path;

use crate::error::{IoError, Result, format_err};
use crate::files::{read_bytes, write_bytes};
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
/// [`Signal`], every scalar goes to [`SignalSet::scalars`]. A channel's unit is the text
/// of its field in a 1x1 struct `units` of char fields (as [`write_mat_signals`] writes
/// it), empty when there is none; a `units` struct that is not of that form, or has a
/// field naming no variable of the file, is an [`IoError::Format`] error. MAT files do
/// not store a sampling rate: `fs_hz` is used when given, otherwise a scalar variable
/// named `fs_hz`, `fs`, `Fs`, `sample_rate` or `sampling_rate` \[Hz\], which must lie
/// in [`crate::rate::FILE_RATE_RANGE_HZ`]; without either this is an
/// [`IoError::SamplingRate`] error.
pub fn read_mat_signals(path: &Path, fs_hz: Option<f64>) -> Result<SignalSet> {
    let buf = read_bytes(path)?;
    let (vars, units) = parse_mat_with_units(path, &buf)?;
    if let Some(f) = units
        .iter()
        .flatten()
        .find(|(f, _)| vars.iter().all(|v| &v.name != f))
    {
        return Err(format_err(
            path,
            FMT,
            None,
            format!("struct `units`: field `{}` names no numeric variable", f.0),
        ));
    }
    let unit_of = |n: &str| {
        units
            .iter()
            .flatten()
            .find(|(f, _)| f == n)
            .map(|(_, u)| u.clone())
            .unwrap_or_default()
    };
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
        .find_map(|n| scalars.iter().find(|(s, _)| s == n));
    let fs = match (fs_hz, stored) {
        (Some(f), _) => f,
        (None, Some((n, f))) => {
            crate::rate::check_file_rate(path, *f, &format!("the variable `{n}`"))?
        }
        (None, None) => {
            return Err(IoError::SamplingRate {
                path: path.to_path_buf(),
                message: "a MAT file stores no sampling rate: give it (e.g. --fs 12000)".into(),
            });
        }
    };
    if !(fs.is_finite() && fs > 0.0) {
        return Err(IoError::SamplingRate {
            path: path.to_path_buf(),
            message: format!("sampling rate {fs} Hz is not positive"),
        });
    }
    let signals = vectors
        .into_iter()
        .map(|v| Signal {
            unit: unit_of(&v.name),
            name: v.name,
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
    /// A format error of this file.
    fn err(&self, message: impl Into<String>) -> IoError {
        format_err(self.path, FMT, None, message)
    }

    fn u32_at(&self, at: usize) -> Result<u32> {
        let s = self
            .b
            .get(at..at + 4)
            .ok_or_else(|| self.err(format!("truncated at byte {at}")))?;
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
                return Err(self.err(format!("small element of {n} bytes at byte {at}")));
            }
            if at + 8 > self.b.len() {
                return Err(self.err(format!("truncated at byte {at}")));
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
            return Err(self.err(format!(
                "element at byte {at} declares {n} bytes, only {} left",
                self.b.len().saturating_sub(data)
            )));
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
                return Err(self.err(format!("numeric data of unknown type {t}")));
            }
        })
    }

    /// Parse a miMATRIX body; `None` when it is not a numeric array (nor, with
    /// `want_units`, the `units` struct).
    fn matrix(&self, start: usize, end: usize, want_units: bool) -> Result<Option<Element>> {
        if end == start {
            return Ok(None); // empty placeholder
        }
        let (ty, n, d, next) = self.tag(start)?;
        if ty != 6 || n < 8 {
            return Err(self.err(format!("array flags expected at byte {start}")));
        }
        let flags = self.u32_at(d)?;
        let class = flags & 0xff;
        let complex = flags & 0x0800 != 0;
        let (ty, n, d, next2) = self.tag(next)?;
        if ty != 5 {
            return Err(self.err(format!("dimensions expected at byte {next}")));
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
            return Err(self.err(format!("array name expected at byte {next2}")));
        }
        let name = String::from_utf8_lossy(&self.b[d..d + n]).into_owned();
        if want_units && class == 2 && name == "units" {
            return self.text_struct(&name, &dims, next3, end).map(Some);
        }
        // MAT v5 array classes: 1 cell, 2 struct, 3 object, 4 char, 5 sparse, 6..=15
        // numeric, 16 function handle, 17 opaque (MATLAB's classdef objects)
        if !(1..=17).contains(&class) {
            return Err(self.err(format!(
                "variable `{name}`: invalid array class {class} (damaged file?)"
            )));
        }
        if !(6..=15).contains(&class) {
            return Ok(None); // char, cell, struct, sparse, object, function, opaque
        }
        let count = dims
            .iter()
            .try_fold(1usize, |acc, &d| acc.checked_mul(d))
            .ok_or_else(|| self.err(format!("variable `{name}`: dimensions {dims:?} overflow")))?;
        let with_name = |e: IoError| match e {
            IoError::Format { message, .. } => self.err(format!("variable `{name}`: {message}")),
            e => e,
        };
        let (ty, n, d, next4) = self.tag(next3).map_err(with_name)?;
        let data = self.numbers(ty, &self.b[d..d + n]).map_err(with_name)?;
        if data.len() != count {
            return Err(self.err(format!(
                "variable `{name}`: {count} values expected from its dimensions, {} stored",
                data.len()
            )));
        }
        let imag = if complex {
            let (ty, n, d, _) = self.tag(next4).map_err(with_name)?;
            Some(self.numbers(ty, &self.b[d..d + n]).map_err(with_name)?)
        } else {
            None
        };
        Ok(Some(Element::Numeric(MatVariable {
            name,
            dims,
            data,
            imag,
        })))
    }

    /// The fields of a 1x1 struct of char arrays whose field-name length element starts
    /// at `at` (the body ends at `end`): (field name, text).
    fn text_struct(&self, name: &str, dims: &[usize], at: usize, end: usize) -> Result<Element> {
        let err = |m: String| self.err(format!("struct `{name}`: {m}"));
        if dims.iter().any(|&d| d != 1) {
            return Err(err(format!("dimensions {dims:?}, 1x1 expected")));
        }
        let (ty, n, d, next) = self.tag(at)?;
        if ty != 5 || n != 4 {
            return Err(err(format!("field-name length expected at byte {at}")));
        }
        let len = self.u32_at(d)? as usize;
        if len == 0 || len > 4096 {
            return Err(err(format!("field-name length {len}")));
        }
        let (ty, n, d, mut at) = self.tag(next)?;
        if ty != 1 || n % len != 0 {
            return Err(err(format!("field names expected at byte {next}")));
        }
        let names: Vec<String> = self.b[d..d + n]
            .chunks_exact(len)
            .map(|c| {
                let c = c.split(|&b| b == 0).next().unwrap_or(&[]);
                String::from_utf8_lossy(c).into_owned()
            })
            .collect();
        let mut fields = Vec::with_capacity(names.len());
        for f in names {
            if at + 8 > end {
                return Err(err(format!("field `{f}` missing")));
            }
            let (ty, n, d, next) = self.tag(at)?;
            if ty != 14 || d + n > end {
                return Err(err(format!("field `{f}`: no array at byte {at}")));
            }
            let text = self
                .char_array(d, d + n)
                .map_err(|m| err(format!("field `{f}`: {m}")))?;
            fields.push((f, text));
            at = next;
        }
        Ok(Element::Units(fields))
    }

    /// The text of a char row (or column) vector in the miMATRIX body `start..end`; an
    /// empty body (MATLAB's `[]`) is empty text. The message says what is wrong.
    fn char_array(&self, start: usize, end: usize) -> std::result::Result<String, String> {
        if start == end {
            return Ok(String::new());
        }
        let e = |r: IoError| r.to_string();
        let (ty, n, d, next) = self.tag(start).map_err(e)?;
        if ty != 6 || n < 8 {
            return Err("array flags expected".into());
        }
        let class = self.u32_at(d).map_err(e)? & 0xff;
        if class != 4 {
            return Err(format!("class {class} is not text (mxCHAR_CLASS)"));
        }
        let (ty, n, d, next) = self.tag(next).map_err(e)?;
        if ty != 5 {
            return Err("dimensions expected".into());
        }
        let dims: Vec<usize> = (0..n / 4)
            .map(|i| self.u32_at(d + 4 * i).map(|v| v as usize))
            .collect::<Result<_>>()
            .map_err(e)?;
        if dims.iter().filter(|&&d| d > 1).count() > 1 {
            return Err(format!("a {dims:?} char array is not one text"));
        }
        let count = dims
            .iter()
            .try_fold(1usize, |acc, &d| acc.checked_mul(d))
            .ok_or_else(|| format!("dimensions {dims:?} overflow"))?;
        let (ty, _, _, next) = self.tag(next).map_err(e)?;
        if ty != 1 {
            return Err("array name expected".into());
        }
        if count == 0 {
            return Ok(String::new());
        }
        let (ty, n, d, _) = self.tag(next).map_err(e)?;
        let raw = &self.b[d..d + n];
        let big = self.big;
        let text = match ty {
            // miUINT16 (MATLAB's own) and miUTF16: UTF-16 code units
            4 | 17 => {
                let units: Vec<u16> = raw
                    .chunks_exact(2)
                    .map(|c| {
                        if big {
                            u16::from_be_bytes([c[0], c[1]])
                        } else {
                            u16::from_le_bytes([c[0], c[1]])
                        }
                    })
                    .collect();
                String::from_utf16(&units).map_err(|_| "invalid UTF-16 text".to_string())?
            }
            // miUTF8 (scipy's)
            16 => String::from_utf8(raw.to_vec()).map_err(|_| "invalid UTF-8 text".to_string())?,
            // miINT8 / miUINT8: one byte per character
            1 | 2 => raw.iter().map(|&b| b as char).collect(),
            t => return Err(format!("text stored as element type {t}")),
        };
        if ty != 16 && text.encode_utf16().count() != count {
            return Err(format!(
                "{count} characters expected from its dimensions, {} stored",
                text.encode_utf16().count()
            ));
        }
        Ok(text)
    }
}

/// What a top-level miMATRIX holds, among what is read.
enum Element {
    Numeric(MatVariable),
    /// The `units` struct: (field name, text).
    Units(Units),
}

/// The fields of the `units` struct: (field name, text).
type Units = Vec<(String, String)>;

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
    parse_elements(path, buf, 128, big, &mut vars, &mut None, 0)?;
    Ok(vars)
}

/// [`parse_mat`], plus the fields of the `units` struct (see [`write_mat_signals`]) when
/// the file has one: a `units` struct that is not 1x1, has a field that is not text, or
/// is damaged, is an error.
fn parse_mat_with_units(path: &Path, buf: &[u8]) -> Result<(Vec<MatVariable>, Option<Units>)> {
    parse_mat(path, &buf[..buf.len().min(128)])?; // the header checks
    let big = &buf[126..128] == b"MI";
    let mut vars = Vec::new();
    let mut units = None;
    parse_elements(path, buf, 128, big, &mut vars, &mut Some(&mut units), 0)?;
    Ok((vars, units))
}

fn parse_elements(
    path: &Path,
    buf: &[u8],
    mut at: usize,
    big: bool,
    vars: &mut Vec<MatVariable>,
    units: &mut Option<&mut Option<Units>>,
    depth: u32,
) -> Result<()> {
    let r = Reader { path, b: buf, big };
    while at + 8 <= buf.len() {
        let (ty, n, d, next) = r.tag(at)?;
        match ty {
            14 => match r.matrix(d, d + n, units.is_some())? {
                Some(Element::Numeric(v)) => vars.push(v),
                Some(Element::Units(f)) => {
                    if let Some(u) = units.as_deref_mut() {
                        *u = Some(f);
                    }
                }
                None => {}
            },
            15 => {
                if depth > 0 {
                    return Err(format_err(path, FMT, None, "nested compressed element"));
                }
                let out = inflate_element(path, &buf[d..d + n], at, big)?;
                parse_elements(path, &out, 0, big, vars, units, depth + 1)?;
            }
            _ => {}
        }
        at = next;
    }
    Ok(())
}

/// Inflate a compressed element: its first 8 bytes are the tag of the element inside,
/// whose declared size is checked against the reading limit before anything more is
/// inflated. The element is a zlib stream (RFC 1950): a two-byte header, deflate data
/// and the Adler-32 of the inflated bytes. The stream is inflated to its end, which must
/// be the inner element's (and its padding), and its Adler-32 checked, so that a damaged
/// or truncated stream is an error, never a short or altered array.
fn inflate_element(path: &Path, data: &[u8], at: usize, big: bool) -> Result<Vec<u8>> {
    let bad = |e: String| {
        format_err(
            path,
            FMT,
            None,
            format!("compressed element at byte {at}: {e}"),
        )
    };
    let damaged = |e: std::io::Error| bad(format!("the zlib stream is damaged or truncated ({e})"));
    let (cmf, flg) = match data {
        [c, f, ..] => (*c, *f),
        _ => return Err(bad(format!("{} bytes, no zlib header", data.len()))),
    };
    // compression method 8 (deflate), a window of at most 32 KiB, the header check, and
    // no preset dictionary (MATLAB uses none)
    if cmf & 0x0f != 8 || cmf >> 4 > 7 || (u16::from(cmf) << 8 | u16::from(flg)) % 31 != 0 {
        return Err(bad(format!(
            "not a zlib stream (header {cmf:#04x} {flg:#04x})"
        )));
    }
    if flg & 0x20 != 0 {
        return Err(bad("a zlib stream with a preset dictionary".into()));
    }
    let mut z = flate2::read::DeflateDecoder::new(&data[2..]);
    let mut adler = Adler32::new();
    let mut tag = [0u8; 8];
    z.read_exact(&mut tag).map_err(damaged)?;
    adler.update(&tag);
    let word = |b: [u8; 4]| {
        if big {
            u32::from_be_bytes(b)
        } else {
            u32::from_le_bytes(b)
        }
    };
    let ty = word([tag[0], tag[1], tag[2], tag[3]]);
    // A small-data element packs its size into the tag's upper half.
    let size = if ty >> 16 != 0 {
        (ty >> 16) as u64
    } else {
        word([tag[4], tag[5], tag[6], tag[7]]) as u64
    };
    let inner = if ty >> 16 != 0 { 0 } else { size };
    crate::limits::check(
        path,
        &format!("the compressed element at byte {at}"),
        8 + inner,
    )?;
    // reserve no more than the compressed bytes can give (zlib inflates 1032 times at
    // most), whatever the inner tag claims
    let most = (data.len() as u64).saturating_mul(1032).saturating_add(64);
    let mut out = Vec::with_capacity(8 + inner.min(most) as usize);
    out.extend_from_slice(&tag);
    (&mut z)
        .take(inner)
        .read_to_end(&mut out)
        .map_err(damaged)?;
    adler.update(&out[8..]);
    // The stream must end here, but for the padding of the inner element to 8 bytes
    // (a writer may leave it out of the element's size); reading to the end makes the
    // inflater check the end of the deflate data.
    let mut rest = [0u8; 8];
    let mut extra = 0;
    loop {
        let n = z.read(&mut rest).map_err(damaged)?;
        if n == 0 {
            break;
        }
        adler.update(&rest[..n]);
        extra += n;
        if extra > 7 {
            return Err(bad(format!(
                "the zlib stream holds more than the {inner} bytes its element declares"
            )));
        }
    }
    let end = 2 + z.total_in() as usize;
    let stored = data
        .get(end..end + 4)
        .ok_or_else(|| bad("the zlib stream ends without its Adler-32 checksum".into()))?;
    let expected = u32::from_be_bytes([stored[0], stored[1], stored[2], stored[3]]);
    if adler.sum() != expected {
        return Err(IoError::Checksum {
            path: path.to_path_buf(),
            member: format!("compressed element at byte {at}"),
            kind: "Adler-32",
            expected,
            found: adler.sum(),
        });
    }
    Ok(out)
}

/// The Adler-32 checksum of RFC 1950 (two sums modulo 65521).
struct Adler32 {
    a: u32,
    b: u32,
}

impl Adler32 {
    const MOD: u32 = 65521;
    /// The most bytes summed before the sums must be reduced, so that `b` cannot
    /// overflow u32 (zlib's NMAX).
    const BLOCK: usize = 5552;

    fn new() -> Self {
        Adler32 { a: 1, b: 0 }
    }

    fn update(&mut self, bytes: &[u8]) {
        for block in bytes.chunks(Self::BLOCK) {
            for &x in block {
                self.a += u32::from(x);
                self.b += self.a;
            }
            self.a %= Self::MOD;
            self.b %= Self::MOD;
        }
    }

    fn sum(&self) -> u32 {
        (self.b << 16) | self.a
    }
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
pub(crate) fn is_matlab_identifier(name: &str) -> bool {
    let mut c = name.chars();
    matches!(c.next(), Some(f) if f.is_ascii_alphabetic())
        && name.len() <= 63
        && name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
}

/// A 1x1 struct variable whose fields are char row vectors (text), written after the
/// numeric arrays by [`write_mat_with_structs`]: `name.field` in MATLAB is the text.
#[derive(Debug, Clone)]
pub struct MatTextStruct<'a> {
    /// Variable name: a MATLAB identifier.
    pub name: &'a str,
    /// (field name, text): field names are MATLAB identifiers of at most
    /// [`MAX_FIELD_NAME`] characters, all different.
    pub fields: Vec<(&'a str, &'a str)>,
}

/// The longest struct field name [`write_mat_with_structs`] writes: 63 characters, with
/// a field-name length of 64 (MATLAB's own value, 63 characters and a NUL).
pub const MAX_FIELD_NAME: usize = 63;

/// Append `st` as a miMATRIX of class mxSTRUCT_CLASS, dimensions 1x1: array flags,
/// dimensions, name, field-name length (64), the field names (64 bytes each,
/// NUL-padded), then per field a miMATRIX of class mxCHAR_CLASS, dimensions 1xN (0x0 when
/// empty), no name, UTF-16 code units as miUINT16.
fn text_struct(path: &Path, out: &mut Vec<u8>, st: &MatTextStruct) -> Result<()> {
    let bad = |m: String| IoError::InvalidData {
        path: path.to_path_buf(),
        message: m,
    };
    if !is_matlab_identifier(st.name) {
        return Err(bad(format!("`{}` is not a MATLAB variable name", st.name)));
    }
    const LEN: usize = MAX_FIELD_NAME + 1;
    let mut names = Vec::with_capacity(st.fields.len() * LEN);
    for (i, (f, _)) in st.fields.iter().enumerate() {
        if !is_matlab_identifier(f) || f.len() > MAX_FIELD_NAME {
            return Err(bad(format!(
                "`{}.{f}`: `{f}` is not a MATLAB field name (a letter, then letters, digits \
                 or `_`, at most {MAX_FIELD_NAME} characters)",
                st.name
            )));
        }
        if st.fields[..i].iter().any(|(g, _)| g == f) {
            return Err(bad(format!("`{}.{f}`: field given twice", st.name)));
        }
        let mut n = f.as_bytes().to_vec();
        n.resize(LEN, 0);
        names.extend(n);
    }
    let mut body = Vec::new();
    element(&mut body, 6, &[2u8, 0, 0, 0, 0, 0, 0, 0]); // flags: mxSTRUCT_CLASS
    element(&mut body, 5, &[1, 0, 0, 0, 1, 0, 0, 0]); // 1 x 1
    element(&mut body, 1, st.name.as_bytes());
    // field-name length: a small data element (miINT32, 4 bytes)
    body.extend(((4u32 << 16) | 5).to_le_bytes());
    body.extend((LEN as i32).to_le_bytes());
    element(&mut body, 1, &names);
    for (_, text) in &st.fields {
        let units: Vec<u16> = text.encode_utf16().collect();
        let mut field = Vec::new();
        element(&mut field, 6, &[4u8, 0, 0, 0, 0, 0, 0, 0]); // flags: mxCHAR_CLASS
        if units.len() > i32::MAX as usize {
            return Err(bad(format!(
                "`{}`: a text longer than 2^31 characters",
                st.name
            )));
        }
        let (rows, cols) = if units.is_empty() {
            (0i32, 0i32)
        } else {
            (1, units.len() as i32)
        };
        let mut dims = Vec::new();
        dims.extend(rows.to_le_bytes());
        dims.extend(cols.to_le_bytes());
        element(&mut field, 5, &dims);
        element(&mut field, 1, &[]); // fields have no name
        let data: Vec<u8> = units.iter().flat_map(|u| u.to_le_bytes()).collect();
        element(&mut field, 4, &data); // miUINT16
        body.extend(14u32.to_le_bytes());
        body.extend((field.len() as u32).to_le_bytes());
        body.extend(field);
    }
    if body.len() > u32::MAX as usize {
        return Err(bad(format!("`{}` is larger than 4 GiB", st.name)));
    }
    out.extend(14u32.to_le_bytes());
    out.extend((body.len() as u32).to_le_bytes());
    out.extend(body);
    Ok(())
}

/// Write `arrays` to an uncompressed little-endian MAT v5 file.
pub fn write_mat(path: &Path, arrays: &[MatArray]) -> Result<()> {
    write_mat_with_structs(path, arrays, &[])
}

/// Write `arrays`, then `structs`, to an uncompressed little-endian MAT v5 file.
pub fn write_mat_with_structs(
    path: &Path,
    arrays: &[MatArray],
    structs: &[MatTextStruct],
) -> Result<()> {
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
    for st in structs {
        text_struct(path, &mut out, st)?;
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
/// replaced by `_`, see [`matlab_name`]), plus a scalar `fs_hz`, then a 1x1 struct
/// `units` with one char field per channel (same name as its variable) holding its unit
/// (`''` when unknown). A channel whose MATLAB name is `units`, or two channels with the
/// same MATLAB name, are refused.
pub fn write_mat_signals(path: &Path, set: &SignalSet) -> Result<()> {
    let names: Vec<String> = set.signals.iter().map(|s| matlab_name(&s.name)).collect();
    for (i, n) in names.iter().enumerate() {
        if n == "units" {
            return Err(IoError::InvalidData {
                path: path.to_path_buf(),
                message: format!(
                    "channel `{}` would be the variable `units`, the struct of the units",
                    set.signals[i].name
                ),
            });
        }
        if let Some(j) = names[..i].iter().position(|m| m == n) {
            return Err(IoError::InvalidData {
                path: path.to_path_buf(),
                message: format!(
                    "channels `{}` and `{}` would both be the MATLAB variable `{n}`",
                    set.signals[j].name, set.signals[i].name
                ),
            });
        }
    }
    let fs = [set.fs_hz];
    let mut arrays: Vec<MatArray> = Vec::with_capacity(set.signals.len() + 1);
    let mut units = MatTextStruct {
        name: "units",
        fields: Vec::with_capacity(set.signals.len()),
    };
    for (s, n) in set.signals.iter().zip(&names) {
        arrays.push(MatArray::column(n, &s.samples));
        units.fields.push((n, &s.unit));
    }
    arrays.push(MatArray {
        name: "fs_hz",
        rows: 1,
        cols: 1,
        data: &fs,
    });
    write_mat_with_structs(path, &arrays, &[units])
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
