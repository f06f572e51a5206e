//! NI TDMS (LabVIEW "Technical Data Management Streaming", file format 2.0).
//!
//! Parsed here rather than with a crate: the one on crates.io (`tdms` 0.3) describes
//! itself as a work in progress with its interleaved readers untested, and has no way to
//! take this crate's reading limit ([`crate::limits`]) or give errors naming the byte
//! offset; the format is small.
//!
//! # What is read
//!
//! A file is a sequence of segments, each a 28-byte lead-in (`TDSm`, the table-of-contents
//! mask, the version 4712 or 4713, the offset of the next segment and of the raw data,
//! both counted from the end of the lead-in), then optional metadata, then optional raw
//! data. The mask is always little-endian; `kTocBigEndian` makes the rest of the segment
//! (lead-in numbers, metadata, raw data) big-endian.
//!
//! - **Metadata** (`kTocMetaData`): a list of objects (`/` the file, `/'group'`,
//!   `/'group'/'channel'`, quotes doubled inside names), each with its raw data index and
//!   properties. Without `kTocNewObjList` the segment's object list is the previous one,
//!   updated with and extended by the objects listed; with it the list is replaced. A raw
//!   data index `0x00000000` reuses the object's previous index, `0xFFFFFFFF` means no
//!   data in this segment. A segment without metadata reuses the previous list as is.
//!   Properties set again in a later segment replace the earlier value.
//! - **Property types**: i8..i64, u8..u64, f32, f64 (also "with unit"), string, bool,
//!   timestamp (seconds since 1904-01-01 UTC and 2^-64 fractions, [`Timestamp`]).
//! - **Raw data** (`kTocRawData`): channels of i8..i64, u8..u64, f32, f64 (also "with
//!   unit") and bool, converted to f64 (64-bit integers beyond 2^53 lose precision);
//!   contiguous (each chunk holds each channel's values in turn) or interleaved
//!   (`kTocInterleavedData`: one value of each channel in turn); the chunk the metadata
//!   describes repeats as often as the raw data holds it. String and timestamp channels
//!   are skipped over in contiguous data (their [`Channel::data`] stays empty).
//! - A segment whose next-segment offset is `0xFFFF_FFFF_FFFF_FFFF` (LabVIEW stopped
//!   while writing it) runs to the end of the file; a partial last chunk is then dropped.
//!   Everywhere else the raw data must be a whole number of chunks.
//! - The `.tdms_index` file is not needed (it repeats the metadata) and not read.
//!
//! # What is refused
//!
//! With [`IoError::Unsupported`]: DAQmx raw data (raw data index `0x69120000` or
//! `0x69130000`, data type `0xFFFFFFFF`, `kTocDAQmxRawData`: scaled hardware samples);
//! extended-precision, complex and fixed-point data or properties; arrays of more than
//! one dimension; strings in interleaved data; interleaved channels of different lengths;
//! versions other than 4712/4713. Damaged files are [`IoError::Format`] naming the file
//! and the byte offset: a wrong tag; a table of contents with a bit TDMS does not define,
//! raw data bytes without `kTocRawData`, or a first segment without `kTocMetaData`; a
//! truncated lead-in or metadata; offsets past the end of the file or the raw data
//! starting past the segment's end; raw data that is not a whole number of the chunks the
//! metadata describes (but in an unfinished last segment); counts larger than the bytes
//! present. Counts in the file are checked against the bytes
//! present before anything is allocated, and the samples (8 bytes each as f64) against
//! the reading limit.
//!
//! # As a [`SignalSet`] ([`read_tdms_signals`])
//!
//! - One [`Signal`] per numeric channel, named `group/channel` (always, even when the
//!   channel's name is unique: a name then does not change when a group is added), by
//!   group in the order groups first appear, then in file order; the unit is the `unit_string` property (NI's convention), else empty.
//! - The rate is `1 / wf_increment` (the waveform property LabVIEW writes), rounded by
//!   the rule of [`crate::rate`] with the precision of f64 (f32 if stored so). A numeric
//!   channel whose positive `wf_increment` gives a rate outside
//!   [`crate::rate::FILE_RATE_RANGE_HZ`] is an [`IoError::SamplingRate`] error. A set has
//!   one rate: the requested channel's; without one, `fs_hz` when given, else the most
//!   common rate of the file's channels (the first channel's on a tie). Channels at other
//!   rates are left out of the set. A channel without `wf_increment` takes `fs_hz`; with
//!   none given it is left out, or is an [`IoError::SamplingRate`] error when asked for.
//!   `fs_hz` that differs from the requested channel's own rate is an error.
//! - Every numeric property (bool as 0/1, timestamps as seconds since 1970-01-01 UTC)
//!   is a scalar: `name` for the file's, `group/name` for a group's, `group/channel/name`
//!   for a channel's. String properties other than the unit are only in [`TdmsFile`].

use std::collections::HashMap;
use std::path::Path;

use crate::error::{IoError, Result, format_err};
use crate::files::read_bytes;
use crate::signal::{Signal, SignalSet};

const FMT: &str = "TDMS";
const LEAD_IN: usize = 28;
const TOC_META_DATA: u32 = 1 << 1;
const TOC_NEW_OBJ_LIST: u32 = 1 << 2;
const TOC_RAW_DATA: u32 = 1 << 3;
const TOC_INTERLEAVED: u32 = 1 << 5;
const TOC_BIG_ENDIAN: u32 = 1 << 6;
const TOC_DAQMX: u32 = 1 << 7;
/// Every bit the format defines in the table of contents; another one set is damage.
const TOC_KNOWN: u32 =
    TOC_META_DATA | TOC_NEW_OBJ_LIST | TOC_RAW_DATA | TOC_INTERLEAVED | TOC_BIG_ENDIAN | TOC_DAQMX;
const NO_DATA: u32 = 0xFFFF_FFFF;
const SAME_AS_BEFORE: u32 = 0;
const DAQMX_FORMAT_CHANGING: u32 = 0x6912_0000;
const DAQMX_DIGITAL_LINE: u32 = 0x6913_0000;
/// Seconds from the TDMS epoch (1904-01-01 UTC) to the Unix epoch.
const EPOCH_1904_TO_1970_S: i64 = 2_082_844_800;

/// Data types of channels and properties that this reader knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DataType {
    /// `tdsTypeI8` (1).
    I8,
    /// `tdsTypeI16` (2).
    I16,
    /// `tdsTypeI32` (3).
    I32,
    /// `tdsTypeI64` (4).
    I64,
    /// `tdsTypeU8` (5).
    U8,
    /// `tdsTypeU16` (6).
    U16,
    /// `tdsTypeU32` (7).
    U32,
    /// `tdsTypeU64` (8).
    U64,
    /// `tdsTypeSingleFloat` (9) or `tdsTypeSingleFloatWithUnit` (0x19).
    F32,
    /// `tdsTypeDoubleFloat` (10) or `tdsTypeDoubleFloatWithUnit` (0x1A).
    F64,
    /// `tdsTypeString` (0x20).
    String,
    /// `tdsTypeBoolean` (0x21).
    Bool,
    /// `tdsTypeTimeStamp` (0x44).
    TimeStamp,
}

impl DataType {
    /// The type of a code, or the name of a known type this reader refuses.
    fn from_code(code: u32) -> std::result::Result<DataType, String> {
        Ok(match code {
            1 => DataType::I8,
            2 => DataType::I16,
            3 => DataType::I32,
            4 => DataType::I64,
            5 => DataType::U8,
            6 => DataType::U16,
            7 => DataType::U32,
            8 => DataType::U64,
            9 | 0x19 => DataType::F32,
            10 | 0x1A => DataType::F64,
            0x20 => DataType::String,
            0x21 => DataType::Bool,
            0x44 => DataType::TimeStamp,
            0 => return Err("void (type 0)".into()),
            11 | 0x1B => return Err("extended-precision float".into()),
            0x4F => return Err("fixed point".into()),
            0x08_000C | 0x10_000D => return Err("complex".into()),
            NO_DATA => return Err("DAQmx raw data (type 0xFFFFFFFF)".into()),
            c => return Err(format!("unknown data type {c:#x}")),
        })
    }

    /// Bytes per value; `None` for strings (variable length).
    fn size(self) -> Option<usize> {
        Some(match self {
            DataType::I8 | DataType::U8 | DataType::Bool => 1,
            DataType::I16 | DataType::U16 => 2,
            DataType::I32 | DataType::U32 | DataType::F32 => 4,
            DataType::I64 | DataType::U64 | DataType::F64 => 8,
            DataType::TimeStamp => 16,
            DataType::String => return None,
        })
    }

    /// Whether values of this type are read as numbers (samples).
    pub fn is_numeric(self) -> bool {
        !matches!(self, DataType::String | DataType::TimeStamp)
    }
}

/// A TDMS timestamp: whole seconds since 1904-01-01 00:00 UTC and a fraction of a
/// second in units of 2^-64 s.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Timestamp {
    /// Seconds since 1904-01-01 00:00 UTC.
    pub seconds: i64,
    /// Fraction of a second \[2^-64 s\].
    pub fraction: u64,
}

impl Timestamp {
    /// Seconds since 1970-01-01 00:00 UTC (to f64 precision, about 0.5 µs today).
    pub fn unix_seconds(&self) -> f64 {
        (self.seconds as i128 - EPOCH_1904_TO_1970_S as i128) as f64
            + self.fraction as f64 / 18_446_744_073_709_551_616.0
    }
}

/// A property value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// i8.
    I8(i8),
    /// i16.
    I16(i16),
    /// i32.
    I32(i32),
    /// i64.
    I64(i64),
    /// u8.
    U8(u8),
    /// u16.
    U16(u16),
    /// u32.
    U32(u32),
    /// u64.
    U64(u64),
    /// f32.
    F32(f32),
    /// f64.
    F64(f64),
    /// UTF-8 string.
    String(String),
    /// Boolean.
    Bool(bool),
    /// Timestamp.
    Time(Timestamp),
}

impl Value {
    /// The value as a number: integers and floats as f64, bool as 0/1, a timestamp as
    /// seconds since 1970 ([`Timestamp::unix_seconds`]); `None` for a string.
    pub fn as_f64(&self) -> Option<f64> {
        Some(match self {
            Value::I8(v) => *v as f64,
            Value::I16(v) => *v as f64,
            Value::I32(v) => *v as f64,
            Value::I64(v) => *v as f64,
            Value::U8(v) => *v as f64,
            Value::U16(v) => *v as f64,
            Value::U32(v) => *v as f64,
            Value::U64(v) => *v as f64,
            Value::F32(v) => *v as f64,
            Value::F64(v) => *v,
            Value::Bool(v) => f64::from(u8::from(*v)),
            Value::Time(t) => t.unix_seconds(),
            Value::String(_) => return None,
        })
    }

    /// The string, for a string value.
    pub fn as_str(&self) -> Option<&str> {
        match self {
            Value::String(s) => Some(s),
            _ => None,
        }
    }
}

/// Properties in the order first set (name, value).
pub type Properties = Vec<(String, Value)>;

fn property<'a>(props: &'a Properties, name: &str) -> Option<&'a Value> {
    props.iter().find(|(n, _)| n == name).map(|(_, v)| v)
}

fn set_property(props: &mut Properties, name: String, value: Value) {
    match props.iter_mut().find(|(n, _)| *n == name) {
        Some(slot) => slot.1 = value,
        None => props.push((name, value)),
    }
}

/// A group: name and properties.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Group {
    /// Name.
    pub name: String,
    /// Properties.
    pub properties: Properties,
}

/// A channel: its group, name, properties and values.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Channel {
    /// Name of its group.
    pub group: String,
    /// Name.
    pub name: String,
    /// Properties.
    pub properties: Properties,
    /// Type of its raw data (of the last segment that had any); `None` if it has none.
    pub data_type: Option<DataType>,
    /// Values, as f64 (empty for string and timestamp channels).
    pub data: Vec<f64>,
}

impl Channel {
    /// The property `name`, if set.
    pub fn property(&self, name: &str) -> Option<&Value> {
        property(&self.properties, name)
    }

    /// `group/channel`, the name of its [`Signal`].
    pub fn full_name(&self) -> String {
        format!("{}/{}", self.group, self.name)
    }
}

/// The content of a TDMS file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TdmsFile {
    /// Properties of the file object (`/`).
    pub properties: Properties,
    /// Groups, in the order they first appear.
    pub groups: Vec<Group>,
    /// Channels, by group (in the order of [`TdmsFile::groups`]), each group's in the
    /// order they first appear.
    pub channels: Vec<Channel>,
}

impl TdmsFile {
    /// The channel `name` of group `group`, if any.
    pub fn channel(&self, group: &str, name: &str) -> Option<&Channel> {
        self.channels
            .iter()
            .find(|c| c.group == group && c.name == name)
    }

    /// The group `name`, if any.
    pub fn group(&self, name: &str) -> Option<&Group> {
        self.groups.iter().find(|g| g.name == name)
    }

    /// The file property `name`, if set.
    pub fn property(&self, name: &str) -> Option<&Value> {
        property(&self.properties, name)
    }
}

/// What a raw data index says about one object in one segment.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Index {
    dtype: DataType,
    /// Values per chunk.
    count: u64,
    /// Bytes per chunk.
    bytes: u64,
}

/// Which object of the file an object path names.
#[derive(Debug, Clone, Copy)]
enum Kind {
    File,
    Group(usize),
    Channel(usize),
}

struct Object {
    kind: Kind,
    /// The last raw data index given (for `0x00000000`, "same as before").
    last: Option<Index>,
}

/// A byte cursor over `b[pos..end]` in one segment's byte order.
struct Cursor<'a> {
    path: &'a Path,
    b: &'a [u8],
    pos: usize,
    end: usize,
    big: bool,
}

fn at(path: &Path, offset: usize, message: impl std::fmt::Display) -> IoError {
    format_err(path, FMT, None, format!("at byte {offset}: {message}"))
}

fn unsupported(path: &Path, offset: usize, message: impl std::fmt::Display) -> IoError {
    IoError::Unsupported {
        path: path.to_path_buf(),
        format: FMT,
        message: format!("at byte {offset}: {message}"),
    }
}

impl<'a> Cursor<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8]> {
        if n > self.end - self.pos {
            return Err(at(
                self.path,
                self.pos,
                format!(
                    "{what}: {n} bytes needed, {} left in the segment's metadata",
                    self.end - self.pos
                ),
            ));
        }
        let s = &self.b[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N]> {
        let s = self.take(N, what)?;
        let mut a = [0u8; N];
        a.copy_from_slice(s);
        if self.big {
            a.reverse();
        }
        // little-endian from here on
        Ok(a)
    }

    fn u32(&mut self, what: &str) -> Result<u32> {
        Ok(u32::from_le_bytes(self.array(what)?))
    }

    fn u64(&mut self, what: &str) -> Result<u64> {
        Ok(u64::from_le_bytes(self.array(what)?))
    }

    fn string(&mut self, what: &str) -> Result<String> {
        let start = self.pos;
        let n = self.u32(what)? as usize;
        let s = self.take(n, what)?;
        String::from_utf8(s.to_vec())
            .map_err(|_| at(self.path, start, format!("{what}: not UTF-8")))
    }

    fn value(&mut self, code: u32, what: &str) -> Result<Value> {
        let start = self.pos;
        let t = DataType::from_code(code)
            .map_err(|m| unsupported(self.path, start, format!("{what}: {m}")))?;
        Ok(match t {
            DataType::I8 => Value::I8(i8::from_le_bytes(self.array(what)?)),
            DataType::I16 => Value::I16(i16::from_le_bytes(self.array(what)?)),
            DataType::I32 => Value::I32(i32::from_le_bytes(self.array(what)?)),
            DataType::I64 => Value::I64(i64::from_le_bytes(self.array(what)?)),
            DataType::U8 => Value::U8(self.array::<1>(what)?[0]),
            DataType::U16 => Value::U16(u16::from_le_bytes(self.array(what)?)),
            DataType::U32 => Value::U32(u32::from_le_bytes(self.array(what)?)),
            DataType::U64 => Value::U64(u64::from_le_bytes(self.array(what)?)),
            DataType::F32 => Value::F32(f32::from_le_bytes(self.array(what)?)),
            DataType::F64 => Value::F64(f64::from_le_bytes(self.array(what)?)),
            DataType::String => Value::String(self.string(what)?),
            DataType::Bool => Value::Bool(self.array::<1>(what)?[0] != 0),
            DataType::TimeStamp => {
                // little-endian: fraction then seconds; big-endian: seconds then fraction
                let (seconds, fraction) = if self.big {
                    let s = self.u64(what)?;
                    (s as i64, self.u64(what)?)
                } else {
                    let f = self.u64(what)?;
                    (self.u64(what)? as i64, f)
                };
                Value::Time(Timestamp { seconds, fraction })
            }
        })
    }
}

/// One value of type `t` (its `size` bytes in `b`) as f64.
fn decode(t: DataType, b: &[u8], big: bool) -> f64 {
    let mut a = [0u8; 8];
    let n = b.len().min(8);
    a[..n].copy_from_slice(&b[..n]);
    if big {
        a[..n].reverse();
    }
    let a4 = [a[0], a[1], a[2], a[3]];
    let a2 = [a[0], a[1]];
    match t {
        DataType::I8 => a[0] as i8 as f64,
        DataType::U8 => a[0] as f64,
        DataType::Bool => f64::from(u8::from(a[0] != 0)),
        DataType::I16 => i16::from_le_bytes(a2) as f64,
        DataType::U16 => u16::from_le_bytes(a2) as f64,
        DataType::I32 => i32::from_le_bytes(a4) as f64,
        DataType::U32 => u32::from_le_bytes(a4) as f64,
        DataType::F32 => f32::from_le_bytes(a4) as f64,
        DataType::I64 => i64::from_le_bytes(a) as f64,
        DataType::U64 => u64::from_le_bytes(a) as f64,
        DataType::F64 => f64::from_le_bytes(a),
        DataType::String | DataType::TimeStamp => f64::NAN,
    }
}

/// The names in an object path: `/` -> `[]`, `/'g'` -> `[g]`, `/'g'/'c'` -> `[g, c]`
/// (a quote inside a name is doubled).
fn object_names(p: &str) -> Option<Vec<String>> {
    if p == "/" {
        return Some(vec![]);
    }
    let mut names = Vec::new();
    let mut chars = p.chars().peekable();
    while let Some(c) = chars.next() {
        if c != '/' || chars.next() != Some('\'') {
            return None;
        }
        let mut name = String::new();
        loop {
            match chars.next()? {
                '\'' if chars.peek() == Some(&'\'') => {
                    chars.next();
                    name.push('\'');
                }
                '\'' => break,
                c => name.push(c),
            }
        }
        names.push(name);
    }
    (!names.is_empty()).then_some(names)
}

/// Parse a whole TDMS file held in `b` (`path` names it in errors).
pub fn parse_tdms(path: &Path, b: &[u8]) -> Result<TdmsFile> {
    let mut file = TdmsFile::default();
    let mut objects: Vec<Object> = Vec::new();
    let mut by_path: HashMap<String, usize> = HashMap::new();
    let mut group_ix: HashMap<String, usize> = HashMap::new();
    // the object list of the previous segment: (object, its index in that segment)
    let mut list: Vec<(usize, Option<Index>)> = Vec::new();
    // samples held so far, as f64 [bytes]
    let mut held: u64 = 0;
    let mut pos = 0usize;
    while pos < b.len() {
        let seg = pos;
        if b.len() - pos < LEAD_IN {
            return Err(at(
                path,
                seg,
                format!(
                    "truncated segment lead-in: {} bytes of {LEAD_IN}",
                    b.len() - pos
                ),
            ));
        }
        let tag = &b[pos..pos + 4];
        if tag != b"TDSm" {
            let hint = if tag == b"TDSh" {
                " (`TDSh`: a .tdms_index file; read the .tdms file)"
            } else {
                ""
            };
            return Err(at(
                path,
                seg,
                format!(
                    "segment tag {:?} is not `TDSm`{hint}",
                    String::from_utf8_lossy(tag)
                ),
            ));
        }
        let toc = u32::from_le_bytes([b[pos + 4], b[pos + 5], b[pos + 6], b[pos + 7]]);
        if toc & !TOC_KNOWN != 0 {
            return Err(at(
                path,
                seg,
                format!(
                    "table of contents {toc:#010x} sets bits {:#010x} that TDMS does not define",
                    toc & !TOC_KNOWN
                ),
            ));
        }
        if seg == 0 && toc & TOC_META_DATA == 0 {
            return Err(at(
                path,
                seg,
                "the first segment has no metadata (kTocMetaData), so nothing describes its data",
            ));
        }
        let big = toc & TOC_BIG_ENDIAN != 0;
        let mut c = Cursor {
            path,
            b,
            pos: pos + 8,
            end: pos + LEAD_IN,
            big,
        };
        let version = c.u32("version")?;
        let next = c.u64("next-segment offset")?;
        let raw_offset = c.u64("raw-data offset")?;
        if version != 4712 && version != 4713 {
            return Err(unsupported(
                path,
                seg,
                format!("TDMS version {version} (4712 and 4713 are read)"),
            ));
        }
        if toc & TOC_DAQMX != 0 {
            return Err(unsupported(
                path,
                seg,
                "DAQmx raw data (kTocDAQmxRawData) is not read",
            ));
        }
        let start = pos + LEAD_IN;
        let left = (b.len() - start) as u64;
        let incomplete = next == u64::MAX;
        let seg_len = if incomplete {
            left
        } else if next > left {
            return Err(at(
                path,
                seg,
                format!(
                    "next-segment offset {next} goes past the end of the file ({left} bytes after the lead-in)"
                ),
            ));
        } else {
            next
        };
        if raw_offset > seg_len {
            return Err(at(
                path,
                seg,
                format!("raw-data offset {raw_offset} is past the segment's end ({seg_len} bytes)"),
            ));
        }
        // both fit in the file, hence in usize
        let end = start + seg_len as usize;
        let raw_start = start + raw_offset as usize;

        if toc & TOC_META_DATA != 0 {
            let mut c = Cursor {
                path,
                b,
                pos: start,
                end: raw_start,
                big,
            };
            if toc & TOC_NEW_OBJ_LIST != 0 {
                list.clear();
            }
            let n = c.u32("number of objects")?;
            for _ in 0..n {
                let obj_at = c.pos;
                let p = c.string("object path")?;
                let id = match by_path.get(&p) {
                    Some(&id) => id,
                    None => {
                        let names = object_names(&p).ok_or_else(|| {
                            at(path, obj_at, format!("`{p}` is not a TDMS object path"))
                        })?;
                        let mut group = |name: &str, file: &mut TdmsFile| {
                            *group_ix.entry(name.to_string()).or_insert_with(|| {
                                file.groups.push(Group {
                                    name: name.to_string(),
                                    properties: vec![],
                                });
                                file.groups.len() - 1
                            })
                        };
                        let kind = match names.as_slice() {
                            [] => Kind::File,
                            [g] => Kind::Group(group(g, &mut file)),
                            [g, ch] => {
                                group(g, &mut file);
                                file.channels.push(Channel {
                                    group: g.clone(),
                                    name: ch.clone(),
                                    ..Channel::default()
                                });
                                Kind::Channel(file.channels.len() - 1)
                            }
                            _ => {
                                return Err(at(
                                    path,
                                    obj_at,
                                    format!(
                                        "`{p}`: an object path has at most a group and a channel"
                                    ),
                                ));
                            }
                        };
                        objects.push(Object { kind, last: None });
                        by_path.insert(p.clone(), objects.len() - 1);
                        objects.len() - 1
                    }
                };
                let idx_at = c.pos;
                let header = c.u32("raw data index")?;
                let index = match header {
                    NO_DATA => None,
                    SAME_AS_BEFORE => Some(objects[id].last.ok_or_else(|| {
                        at(
                            path,
                            idx_at,
                            format!("`{p}`: raw data index \"same as before\" with none before"),
                        )
                    })?),
                    DAQMX_FORMAT_CHANGING | DAQMX_DIGITAL_LINE => {
                        return Err(unsupported(
                            path,
                            idx_at,
                            format!("`{p}`: DAQmx raw data (index {header:#010x}) is not read"),
                        ));
                    }
                    len => {
                        let code = c.u32("data type")?;
                        let dtype = DataType::from_code(code).map_err(|m| {
                            unsupported(path, idx_at, format!("`{p}`: channel data of type {m}"))
                        })?;
                        let dim = c.u32("array dimension")?;
                        if dim != 1 {
                            return Err(unsupported(
                                path,
                                idx_at,
                                format!("`{p}`: arrays of dimension {dim}"),
                            ));
                        }
                        let count = c.u64("number of values")?;
                        let bytes = match dtype.size() {
                            Some(s) => count.checked_mul(s as u64),
                            None => Some(c.u64("size of the string data")?),
                        }
                        .ok_or_else(|| {
                            at(path, idx_at, format!("`{p}`: {count} values overflow"))
                        })?;
                        if len as usize != c.pos - idx_at {
                            return Err(at(
                                path,
                                idx_at,
                                format!(
                                    "`{p}`: raw data index of {len} bytes, {} expected",
                                    c.pos - idx_at
                                ),
                            ));
                        }
                        Some(Index {
                            dtype,
                            count,
                            bytes,
                        })
                    }
                };
                if index.is_some() && !matches!(objects[id].kind, Kind::Channel(_)) {
                    return Err(at(
                        path,
                        idx_at,
                        format!("`{p}` is not a channel but has raw data"),
                    ));
                }
                if index.is_some() {
                    objects[id].last = index;
                }
                match list.iter_mut().find(|(o, _)| *o == id) {
                    Some(slot) => slot.1 = index,
                    None => list.push((id, index)),
                }
                let n_props = c.u32("number of properties")?;
                for _ in 0..n_props {
                    let name = c.string("property name")?;
                    let code = c.u32("property type")?;
                    let value = c.value(code, &format!("`{p}` property `{name}`"))?;
                    let props = match objects[id].kind {
                        Kind::File => &mut file.properties,
                        Kind::Group(g) => &mut file.groups[g].properties,
                        Kind::Channel(ch) => &mut file.channels[ch].properties,
                    };
                    set_property(props, name, value);
                }
            }
        }

        if toc & TOC_RAW_DATA == 0 && raw_start < end {
            return Err(at(
                path,
                raw_start,
                format!(
                    "{} bytes of raw data in a segment whose table of contents has no kTocRawData",
                    end - raw_start
                ),
            ));
        }
        if raw_start < end {
            let raw = &b[raw_start..end];
            let with_data: Vec<(usize, Index)> = list
                .iter()
                .filter_map(|&(o, i)| i.map(|i| (o, i)))
                .collect();
            let chunk = with_data
                .iter()
                .try_fold(0u64, |acc, (_, i)| acc.checked_add(i.bytes))
                .ok_or_else(|| at(path, raw_start, "the chunk size overflows"))?;
            if chunk == 0 {
                return Err(at(
                    path,
                    raw_start,
                    format!(
                        "{} bytes of raw data but no channel has data in the segment",
                        raw.len()
                    ),
                ));
            }
            let chunks = raw.len() as u64 / chunk;
            if raw.len() as u64 % chunk != 0 && !incomplete {
                return Err(at(
                    path,
                    raw_start,
                    format!(
                        "{} bytes of raw data are not a whole number of chunks of {chunk} bytes",
                        raw.len()
                    ),
                ));
            }
            let numeric: u64 = with_data
                .iter()
                .filter(|(_, i)| i.dtype.is_numeric())
                .map(|(_, i)| i.count)
                .sum::<u64>()
                .saturating_mul(chunks);
            held = held.saturating_add(numeric.saturating_mul(8));
            crate::limits::check(path, "the channel data", held)?;
            let channel_of = |o: usize| match objects[o].kind {
                Kind::Channel(ch) => ch,
                // only channels get an index (checked above)
                _ => usize::MAX,
            };
            for &(o, i) in &with_data {
                if let Some(ch) = file.channels.get_mut(channel_of(o)) {
                    ch.data_type = Some(i.dtype);
                }
            }
            if toc & TOC_INTERLEAVED != 0 {
                let mut row = 0usize;
                for &(_, i) in &with_data {
                    row += i.dtype.size().ok_or_else(|| {
                        unsupported(path, raw_start, "strings in interleaved data")
                    })?;
                }
                let count = with_data[0].1.count;
                if with_data.iter().any(|(_, i)| i.count != count) {
                    return Err(unsupported(
                        path,
                        raw_start,
                        "interleaved channels of different lengths",
                    ));
                }
                // whole chunks only (an unfinished segment may end inside one)
                let whole = &raw[..(chunks * chunk) as usize];
                for r in whole.chunks_exact(row) {
                    let mut off = 0;
                    for &(o, i) in &with_data {
                        let s = i.dtype.size().unwrap_or(0);
                        if i.dtype.is_numeric()
                            && let Some(ch) = file.channels.get_mut(channel_of(o))
                        {
                            ch.data.push(decode(i.dtype, &r[off..off + s], big));
                        }
                        off += s;
                    }
                }
            } else {
                let mut off = 0usize;
                for _ in 0..chunks {
                    for &(o, i) in &with_data {
                        // within the raw data: chunks * chunk <= raw.len()
                        let n = i.bytes as usize;
                        let part = &raw[off..off + n];
                        off += n;
                        if let (Some(s), Some(ch)) =
                            (i.dtype.size(), file.channels.get_mut(channel_of(o)))
                            && i.dtype.is_numeric()
                        {
                            ch.data
                                .extend(part.chunks_exact(s).map(|v| decode(i.dtype, v, big)));
                        }
                    }
                }
            }
        }
        pos = end;
        if incomplete {
            break;
        }
    }
    // channels by group, as LabVIEW and nptdms list them (in file order within a group)
    file.channels
        .sort_by_key(|c| group_ix.get(&c.group).copied().unwrap_or(usize::MAX));
    Ok(file)
}

/// Read and parse a TDMS file.
pub fn read_tdms(path: &Path) -> Result<TdmsFile> {
    parse_tdms(path, &read_bytes(path)?)
}

/// The sampling rate of a channel from its `wf_increment` property, if it has a
/// positive finite one.
pub(crate) fn channel_rate(ch: &Channel) -> Option<f64> {
    let (inc, tol) = match ch.property("wf_increment")? {
        Value::F32(v) => (*v as f64, 6e-8),
        v => (v.as_f64()?, 4.0 * f64::EPSILON),
    };
    (inc.is_finite() && inc > 0.0 && (1.0 / inc).is_finite())
        .then(|| crate::rate::sensible_rate(1.0 / inc, tol))
}

fn same_rate(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// `file` as a [`SignalSet`] (see the module for the rules); `channel` (a
/// `group/channel` name) sets the rate of the set when given.
pub(crate) fn tdms_signal_set(
    path: &Path,
    file: &TdmsFile,
    fs_hz: Option<f64>,
    channel: Option<&str>,
) -> Result<SignalSet> {
    let numeric = |c: &Channel| c.data_type.is_none_or(DataType::is_numeric);
    let rate_err = |message: String| IoError::SamplingRate {
        path: path.to_path_buf(),
        message,
    };
    // a positive increment whose rate is not physical is damage, whichever channel is read
    for ch in file.channels.iter().filter(|c| numeric(c)) {
        if let Some(inc) = ch
            .property("wf_increment")
            .and_then(Value::as_f64)
            .filter(|v| v.is_finite() && *v > 0.0)
        {
            crate::rate::check_file_rate(
                path,
                channel_rate(ch).unwrap_or(1.0 / inc),
                &format!("channel `{}`: wf_increment {inc:e} s", ch.full_name()),
            )?;
        }
    }
    let target = match channel {
        Some(name) => {
            let ch = file
                .channels
                .iter()
                .find(|c| c.full_name() == name)
                .ok_or_else(|| IoError::NoSuchChannel {
                    path: path.to_path_buf(),
                    name: name.to_string(),
                    available: file.channels.iter().map(Channel::full_name).collect(),
                })?;
            if !numeric(ch) {
                return Err(IoError::Unsupported {
                    path: path.to_path_buf(),
                    format: FMT,
                    message: format!(
                        "channel `{name}` holds {} values, not numbers",
                        ch.data_type.map(|t| format!("{t:?}")).unwrap_or_default()
                    ),
                });
            }
            match (channel_rate(ch), fs_hz) {
                (Some(own), Some(f)) if !same_rate(own, f) => {
                    return Err(rate_err(format!(
                        "channel `{name}`: the file says {own} Hz (wf_increment), {f} Hz was given"
                    )));
                }
                (Some(own), _) => own,
                (None, Some(f)) => f,
                (None, None) => {
                    return Err(rate_err(format!(
                        "channel `{name}` has no wf_increment property: give the sampling rate (--fs)"
                    )));
                }
            }
        }
        None => match fs_hz {
            Some(f) => f,
            None => {
                // the most common rate, the first channel's on a tie
                let rates: Vec<f64> = file
                    .channels
                    .iter()
                    .filter(|c| numeric(c))
                    .filter_map(channel_rate)
                    .collect();
                let count = |r: f64| rates.iter().filter(|&&x| same_rate(x, r)).count();
                let mut best: Option<(f64, usize)> = None;
                for &r in &rates {
                    let n = count(r);
                    if best.is_none_or(|(_, m)| n > m) {
                        best = Some((r, n));
                    }
                }
                best.map(|(r, _)| r).ok_or_else(|| {
                    rate_err(
                        "no channel has a wf_increment property: give the sampling rate (--fs)"
                            .into(),
                    )
                })?
            }
        },
    };
    let mut set = SignalSet {
        fs_hz: target,
        signals: vec![],
        scalars: vec![],
    };
    for ch in file.channels.iter().filter(|c| numeric(c)) {
        let keep = match channel_rate(ch) {
            Some(r) => same_rate(r, target),
            None => fs_hz.is_some(),
        };
        if keep {
            set.signals.push(Signal {
                name: ch.full_name(),
                unit: ch
                    .property("unit_string")
                    .and_then(Value::as_str)
                    .unwrap_or("")
                    .to_string(),
                fs_hz: target,
                samples: ch.data.clone(),
            });
        }
    }
    if set.signals.is_empty() {
        let mut rates: Vec<String> = Vec::new();
        for r in file.channels.iter().filter_map(channel_rate) {
            let r = format!("{r} Hz");
            if !rates.contains(&r) {
                rates.push(r);
            }
        }
        return Err(rate_err(format!(
            "no numeric channel at {target} Hz (the file's channels: {})",
            if rates.is_empty() {
                "none with a rate".into()
            } else {
                rates.join(", ")
            }
        )));
    }
    let mut scalars = |prefix: String, props: &Properties| {
        for (n, v) in props {
            if let Some(x) = v.as_f64() {
                set.scalars.push((format!("{prefix}{n}"), x));
            }
        }
    };
    scalars(String::new(), &file.properties);
    for g in &file.groups {
        scalars(format!("{}/", g.name), &g.properties);
    }
    for ch in &file.channels {
        scalars(format!("{}/", ch.full_name()), &ch.properties);
    }
    Ok(set)
}

/// Read a TDMS file as a [`SignalSet`] (see the module for the naming and rate rules).
pub fn read_tdms_signals(
    path: &Path,
    fs_hz: Option<f64>,
    channel: Option<&str>,
) -> Result<SignalSet> {
    tdms_signal_set(path, &read_tdms(path)?, fs_hz, channel)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn object_paths_split_into_group_and_channel() {
        assert_eq!(object_names("/"), Some(vec![]));
        assert_eq!(object_names("/'g'"), Some(vec!["g".to_string()]));
        assert_eq!(
            object_names("/'it''s'/'a/b'"),
            Some(vec!["it's".to_string(), "a/b".to_string()])
        );
        for bad in ["", "g", "/g", "/'g", "/'g'x", "//"] {
            assert_eq!(object_names(bad), None, "{bad}");
        }
    }

    #[test]
    fn timestamps_count_from_1904() {
        let t = Timestamp {
            seconds: EPOCH_1904_TO_1970_S + 10,
            fraction: 1 << 63,
        };
        assert_eq!(t.unix_seconds(), 10.5);
    }
}
