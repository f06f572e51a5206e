"""Write the TDMS test files of this directory and what nptdms reads from them.

    python make.py          # needs numpy and nptdms

- `contiguous.tdms`: written by nptdms's own writer (two segments appended).
- `interleaved.tdms`, `big_endian.tdms`: nptdms cannot write interleaved data, big-endian
  segments or incremental metadata, so they are built here byte by byte (`segment`);
  nptdms's reader then reads them like the first, which checks the bytes are valid TDMS.
- `expected.json`: every property and every channel's values of the three files as
  nptdms reads them, floats as their shortest decimal text (`repr`, which reads back to
  the same double; serde_json's own float parsing may be one unit of the last place
  off). The Rust tests compare the reader with this file.
"""

import json
import struct
from pathlib import Path

import numpy as np
import nptdms
from nptdms import ChannelObject, GroupObject, RootObject, TdmsFile, TdmsWriter

HERE = Path(__file__).resolve().parent

META, NEW_OBJ_LIST, RAW, INTERLEAVED, BIG = 1 << 1, 1 << 2, 1 << 3, 1 << 5, 1 << 6
NO_DATA, SAME = 0xFFFFFFFF, 0
CODES = {"i8": 1, "i16": 2, "i32": 3, "i64": 4, "u8": 5, "u16": 6, "u32": 7, "u64": 8,
         "f32": 9, "f64": 10, "str": 0x20, "bool": 0x21, "time": 0x44}
PACK = {"i8": "b", "i16": "h", "i32": "i", "i64": "q", "u8": "B", "u16": "H", "u32": "I",
        "u64": "Q", "f32": "f", "f64": "d", "bool": "B"}


def string(e, s):
    b = s.encode()
    return struct.pack(e + "I", len(b)) + b


def prop_value(e, kind, v):
    if kind == "str":
        return string(e, v)
    if kind == "time":
        seconds, fraction = v
        return struct.pack(">qQ", seconds, fraction) if e == ">" else struct.pack("<Qq", fraction, seconds)
    return struct.pack(e + PACK[kind], v)


def segment(objects, toc, raw=b"", big=False):
    """One segment. objects: (path, index, [(name, kind, value)]); index is NO_DATA,
    SAME or (kind, count)."""
    e = ">" if big else "<"
    toc |= BIG if big else 0
    meta = b""
    if toc & META:
        meta = struct.pack(e + "I", len(objects))
        for path, index, props in objects:
            meta += string(e, path)
            if isinstance(index, tuple):
                kind, count = index
                meta += struct.pack(e + "IIIQ", 20, CODES[kind], 1, count)
            else:
                meta += struct.pack(e + "I", index)
            meta += struct.pack(e + "I", len(props))
            for name, kind, v in props:
                meta += string(e, name) + struct.pack(e + "I", CODES[kind]) + prop_value(e, kind, v)
    lead = b"TDSm" + struct.pack("<I", toc) + struct.pack(e + "IQQ", 4713, len(meta) + len(raw), len(meta))
    return lead + meta + raw


def values(e, kind, xs):
    return b"".join(struct.pack(e + PACK[kind], x) for x in xs)


def interleaved(e, columns):
    """Rows of one value per (kind, values) column."""
    n = len(columns[0][1])
    return b"".join(struct.pack(e + PACK[k], xs[i]) for i in range(n) for k, xs in columns)


def write_contiguous(path):
    n1, n2 = 300, 200
    t = np.arange(n1 + n2)
    x = np.sin(2 * np.pi * 1234.5 * t / 51200) * 3.25 + 0.125
    y = (np.cos(t / 7.0) * 2.5).astype(np.float32)
    i_a = (np.round(np.sin(t / 11.0) * 3000)).astype(np.int16)
    speed = (1500 + np.arange(40) * 3).astype(np.int32)
    types = {
        "i8": np.arange(-20, 20, dtype=np.int8),
        "u8": np.arange(200, 240, dtype=np.uint8),
        "u16": np.arange(40, dtype=np.uint16) * 1000,
        "u32": np.arange(40, dtype=np.uint32) * 100_000_000,
        "i64": np.arange(-20, 20, dtype=np.int64) * 10**15,
        "u64": np.arange(40, dtype=np.uint64) * 2**40,
    }
    wf = lambda fs, unit=None: {
        "wf_increment": 1.0 / fs, "wf_start_offset": 0.0,
        "wf_start_time": np.datetime64("2024-05-06T07:08:09.123456"),
        **({"unit_string": unit} if unit else {}),
    }
    root = RootObject({
        "title": "epicycle TDMS test", "author": "test-data/tdms/make.py", "run": 7,
        "gain": 1.25, "ok": True, "big": 2**40, "count": np.uint16(65000),
        "ratio": np.float32(0.1), "offset": np.int8(-5),
        "started": np.datetime64("2024-05-06T07:08:09.5"),
    })
    accel = GroupObject("accel", {"sensor": "PCB 352C33", "sensitivity": 10.2})
    motor = GroupObject("motor", {"pole_pairs": 2})
    with TdmsWriter(str(path)) as w:
        w.write_segment([
            root, accel, motor,
            ChannelObject("accel", "x", x[:n1], wf(51200, "m/s^2")),
            ChannelObject("accel", "y", y[:n1], wf(51200, "m/s^2")),
            ChannelObject("motor", "i_a", i_a[:n1], wf(51200, "A")),
            ChannelObject("motor", "speed", speed, wf(100, "rpm")),
            *[ChannelObject("types", k, v, wf(51200)) for k, v in types.items()],
            ChannelObject("notes", "label", ["start", "mid point", "end"], {"kind": "text"}),
        ])
        # a second segment: more samples of three channels, a changed and a new property
        w.write_segment([
            ChannelObject("accel", "x", x[n1:], {"calibrated": True}),
            ChannelObject("accel", "y", y[n1:]),
            ChannelObject("motor", "i_a", i_a[n1:], {"unit_string": "A"}),
            GroupObject("motor", {"pole_pairs": 3}),
        ])


def write_interleaved(path):
    """Little-endian interleaved data over three segments: the first with a new object
    list and two chunks; the second with incremental metadata (a channel listed again
    with its index "same as before", a property changed); the third without metadata."""
    e = "<"
    a = [i * 7 - 100 for i in range(20)]
    b = [0.5 + i / 8 for i in range(20)]
    c = [60000 - i * 1000 for i in range(20)]
    cols = lambda lo, hi: [("i32", a[lo:hi]), ("f64", b[lo:hi]), ("u16", c[lo:hi])]
    ch = lambda name, kind, props: (f"/'rig'/'{name}'", (kind, 5), props)
    rate = [("wf_increment", "f64", 1e-3), ("unit_string", "str", "V")]
    seg1 = segment([
        ("/", NO_DATA, [("name", "str", "interleaved"), ("n", "u32", 3)]),
        ("/'rig'", NO_DATA, [("gain", "f64", 2.0)]),
        ch("a", "i32", rate), ch("b", "f64", rate), ch("c", "u16", rate),
    ], META | NEW_OBJ_LIST | RAW | INTERLEAVED, interleaved(e, cols(0, 10)))
    seg2 = segment([
        ("/'rig'/'b'", SAME, [("gain", "f64", 4.0)]),
    ], META | RAW | INTERLEAVED, interleaved(e, cols(10, 15)))
    seg3 = segment([], RAW | INTERLEAVED, interleaved(e, cols(15, 20)))
    path.write_bytes(seg1 + seg2 + seg3)


def write_big_endian(path):
    """Big-endian contiguous data: two chunks in the first segment; in the second,
    incremental metadata drops `q` (no data), adds `r` and keeps `p`'s index."""
    e = ">"
    p = [1.5, -2.25, 3.0, 4.5, 5.75, -6.0, 7.125, 8.0, 9.5]
    q = [-300, 200, -100, 32767, -32768, 0]
    r = [4_000_000_000, 1]
    stamp = (3_800_000_000, 1 << 62)  # 2024-05-31 ... and a quarter of a second
    seg1 = segment([
        ("/", NO_DATA, [("title", "str", "big-endian"), ("when", "time", stamp),
                        ("tiny", "i8", -7), ("huge", "u64", 2**63 + 5), ("short", "i16", -2),
                        ("word", "u16", 65535), ("f", "f32", 0.25), ("flag", "bool", 1),
                        ("long", "i64", -(2**62)), ("byte", "u8", 200)]),
        ("/'be'", NO_DATA, []),
        ("/'be'/'p'", ("f64", 3), [("wf_increment", "f64", 0.5), ("unit_string", "str", "Pa")]),
        ("/'be'/'q'", ("i16", 3), [("wf_increment", "f64", 0.5)]),
    ], META | NEW_OBJ_LIST | RAW, values(e, "f64", p[0:3]) + values(e, "i16", q[0:3])
        + values(e, "f64", p[3:6]) + values(e, "i16", q[3:6]), big=True)
    seg2 = segment([
        ("/'be'/'q'", NO_DATA, []),
        ("/'be'/'r'", ("u32", 2), [("wf_increment", "f64", 0.5)]),
    ], META | RAW, values(e, "f64", p[6:9]) + values(e, "u32", r), big=True)
    path.write_bytes(seg1 + seg2)


def plain(v):
    """A property value as [kind, value] for JSON."""
    if isinstance(v, nptdms.timestamp.TdmsTimestamp):
        return ["time", [int(v.seconds), int(v.second_fractions)]]
    if isinstance(v, (bool, np.bool_)):
        return ["bool", bool(v)]
    if isinstance(v, (int, np.integer)):
        return ["int", int(v)]
    if isinstance(v, (float, np.floating)):
        return ["float", repr(float(v))]
    if isinstance(v, str):
        return ["str", v]
    raise TypeError(repr(v))


def props(p):
    """Properties in file order as [[name, kind, value], ...]."""
    return [[k, *plain(v)] for k, v in p.items()]


def describe(path):
    """Lists, in file order (JSON objects would lose it)."""
    f = TdmsFile.read(str(path), raw_timestamps=True)
    out = {"properties": props(f.properties), "groups": [], "channels": []}
    for g in f.groups():
        out["groups"].append({"name": g.name, "properties": props(g.properties)})
        for c in g.channels():
            data = c[:]
            out["channels"].append({
                "name": f"{g.name}/{c.name}",
                "properties": props(c.properties),
                "dtype": str(data.dtype),
                "data": [x if isinstance(x, str) else (repr(float(x)) if data.dtype.kind == "f" else int(x))
                         for x in data.tolist()],
            })
    return out


def main():
    files = {"contiguous.tdms": write_contiguous, "interleaved.tdms": write_interleaved,
             "big_endian.tdms": write_big_endian}
    expected = {"nptdms": nptdms.__version__}
    for name, write in files.items():
        write(HERE / name)
        expected[name] = describe(HERE / name)
    (HERE / "expected.json").write_text(json.dumps(expected, indent=1) + "\n")


if __name__ == "__main__":
    main()
