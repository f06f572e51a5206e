"""`epicycle.read` of TDMS files written here with nptdms (and, for interleaved data, which
nptdms does not write, built byte by byte and read by nptdms too): every channel, unit and
numeric property reads back as nptdms reads it."""

import struct

import numpy as np
import pytest

import epicycle

nptdms = pytest.importorskip("nptdms")

# seconds from 1904-01-01 (the TDMS epoch) to 1970-01-01
EPOCH_1904 = 2_082_844_800


def as_number(v):
    """A property as `epicycle.read` gives it in `scalars`, or None for a string."""
    if isinstance(v, nptdms.timestamp.TdmsTimestamp):
        return v.seconds - EPOCH_1904 + v.second_fractions / 2**64
    if isinstance(v, str):
        return None
    return float(v)


def check_against_nptdms(path, read, fs):
    """Every numeric channel of nptdms's reading at `fs` is in `read` with its samples and
    unit; every numeric property is a scalar (`name`, `group/name`,
    `group/channel/name`); string properties are not."""
    f = nptdms.TdmsFile.read(str(path), raw_timestamps=True)
    expected = {k: as_number(v) for k, v in f.properties.items()}
    names = []
    for g in f.groups():
        expected.update({f"{g.name}/{k}": as_number(v) for k, v in g.properties.items()})
        for c in g.channels():
            full = f"{g.name}/{c.name}"
            expected.update({f"{full}/{k}": as_number(v) for k, v in c.properties.items()})
            data = c[:]
            rate = 1.0 / c.properties["wf_increment"] if "wf_increment" in c.properties else None
            if data.dtype.kind in "iuf" and rate is not None and abs(rate - fs) < 1e-9 * fs:
                names.append(full)
                np.testing.assert_array_equal(read["signals"][full], data.astype(np.float64))
                assert read["units"][full] == c.properties.get("unit_string", "")
    assert list(read["signals"]) == names
    assert read["fs"] == fs
    numeric = {k: v for k, v in expected.items() if v is not None}
    assert read["scalars"] == numeric
    return names


def write_two_segments(path):
    t = np.arange(600)
    x = np.sin(2 * np.pi * 50 * t / 10_000) * 2.0
    y = (t % 17).astype(np.int16) - 8
    props = lambda unit: {"wf_increment": 1e-4, "wf_start_offset": 0.0, "unit_string": unit}
    with nptdms.TdmsWriter(str(path)) as w:
        w.write_segment(
            [
                nptdms.RootObject(
                    {
                        "operator": "pytest",
                        "run": 3,
                        "load_nm": 12.5,
                        "ok": True,
                        "when": np.datetime64("2025-01-02T03:04:05.25"),
                    }
                ),
                nptdms.GroupObject("vib", {"sensor": "triax", "gain": np.float32(0.5)}),
                nptdms.ChannelObject("vib", "x", x[:400], props("g")),
                nptdms.ChannelObject("vib", "y", y[:400], props("g")),
                nptdms.ChannelObject("elec", "i_a", np.arange(400, dtype=np.int32), props("A")),
                nptdms.ChannelObject(
                    "elec",
                    "rpm",
                    np.arange(10, dtype=np.uint16),
                    {"wf_increment": 0.1, "unit_string": "rpm"},
                ),
            ]
        )
    # appended by a second writer: a second segment
    with nptdms.TdmsWriter(str(path), mode="a") as w:
        w.write_segment(
            [
                nptdms.ChannelObject("vib", "x", x[400:], {"checked": np.uint8(1)}),
                nptdms.ChannelObject("vib", "y", y[400:]),
                nptdms.ChannelObject("elec", "i_a", np.arange(400, 600, dtype=np.int32)),
            ]
        )


@pytest.fixture
def two_segments(tmp_path):
    """`two.tdms` in the test's folder: the two segments of `write_two_segments`."""
    p = tmp_path / "two.tdms"
    write_two_segments(p)
    return p


def test_contiguous_segments_written_by_nptdms_read_back_identical(two_segments):
    p = two_segments
    d = epicycle.read(p)
    names = check_against_nptdms(p, d, 10_000.0)
    assert names == ["vib/x", "vib/y", "elec/i_a"]
    assert len(d["signals"]["vib/x"]) == 600
    assert d["scalars"]["when"] == pytest.approx(1735787045.25, abs=1e-6)
    # the channel at 10 Hz is read at its rate when asked for
    slow = epicycle.read(p, "elec/rpm")
    assert slow["fs"] == 10.0 and list(slow["signals"]) == ["elec/rpm"]
    np.testing.assert_array_equal(slow["signals"]["elec/rpm"], np.arange(10.0))
    check_against_nptdms(p, epicycle.read(p, fs=10.0), 10.0)


def interleaved_file(path):
    """Two little-endian interleaved segments of a f64 and an i16 channel at 2 kHz, the
    second with incremental metadata (the f64 channel's index "same as before")."""

    def s(text):
        b = text.encode()
        return struct.pack("<I", len(b)) + b

    def lead(toc, meta, raw):
        return b"TDSm" + struct.pack("<IIQQ", toc, 4713, len(meta) + len(raw), len(meta))

    props = (
        struct.pack("<I", 2)
        + s("wf_increment")
        + struct.pack("<Id", 10, 5e-4)
        + s("unit_string")
        + struct.pack("<I", 0x20)
        + s("mm")
    )
    meta = (
        struct.pack("<I", 3)
        + s("/")
        + struct.pack("<II", 0xFFFFFFFF, 1)
        + s("rig")
        + struct.pack("<I", 0x20)
        + s("hand-built")
    )
    for name, code in [("d", 10), ("k", 2)]:
        meta += s(f"/'g'/'{name}'") + struct.pack("<IIIQ", 20, code, 1, 4) + props
    rows = lambda lo: b"".join(struct.pack("<dh", i / 4, -i) for i in range(lo, lo + 4))
    toc = (1 << 1) | (1 << 2) | (1 << 3) | (1 << 5)
    seg1 = lead(toc, meta, rows(0)) + meta + rows(0)
    meta2 = struct.pack("<I", 1) + s("/'g'/'d'") + struct.pack("<II", 0, 0)
    seg2 = lead((1 << 1) | (1 << 3) | (1 << 5), meta2, rows(4)) + meta2 + rows(4)
    path.write_bytes(seg1 + seg2)


def test_interleaved_data_reads_as_nptdms_reads_it(tmp_path):
    p = tmp_path / "inter.tdms"
    interleaved_file(p)
    d = epicycle.read(p)
    assert check_against_nptdms(p, d, 2000.0) == ["g/d", "g/k"]
    np.testing.assert_array_equal(d["signals"]["g/k"], -np.arange(8.0))
    assert d["units"]["g/d"] == "mm"


def test_damaged_and_daqmx_files_are_read_errors(two_segments, tmp_path):
    p = two_segments
    cut = tmp_path / "cut.tdms"
    cut.write_bytes(p.read_bytes()[:-3])
    # the second segment (not at byte 0) now ends past the end of the file
    with pytest.raises(epicycle.ReadError, match=r"cut\.tdms.*at byte [1-9]\d*: next-segment"):
        epicycle.read(cut)
    with pytest.raises(KeyError, match="vib/x"):
        epicycle.read(p, "x")
    # a DAQmx raw data index (format-changing scaler): refused by name
    path = b"/'dev'/'ai0'"
    meta = (
        struct.pack("<I", 1)
        + struct.pack("<I", len(path))
        + path
        + struct.pack("<II", 0x69120000, 0)
    )
    daqmx = tmp_path / "daqmx.tdms"
    daqmx.write_bytes(b"TDSm" + struct.pack("<IIQQ", 0b1110, 4713, len(meta), len(meta)) + meta)
    with pytest.raises(epicycle.ReadError, match=r"daqmx\.tdms.*DAQmx"):
        epicycle.read(daqmx)


def test_read_tdms_gives_every_property_strings_included(two_segments, tmp_path):
    p = two_segments
    ours = epicycle.read_tdms(p)
    theirs = nptdms.TdmsFile.read(str(p))

    def same(a, b):
        """Our property dict against nptdms's: strings equal, numbers equal, timestamps as
        seconds since 1970."""
        assert list(a) == list(b)
        for k, v in b.items():
            if isinstance(v, np.datetime64):
                expected = (v - np.datetime64("1970-01-01T00:00:00")) / np.timedelta64(1, "s")
                assert a[k] == pytest.approx(expected, abs=1e-6), k
            elif isinstance(v, (bool, np.bool_)):
                assert a[k] is bool(v), k
            elif isinstance(v, str):
                assert a[k] == v, k
            else:
                assert a[k] == pytest.approx(float(v)), k

    same(ours["properties"], theirs.properties)
    assert ours["properties"]["operator"] == "pytest"
    for g in theirs.groups():
        same(ours["groups"][g.name], g.properties)
        for c in g.channels():
            mine = ours["channels"][f"{g.name}/{c.name}"]
            same(mine["properties"], c.properties)
            np.testing.assert_array_equal(mine["data"], c[:].astype(np.float64))
    assert ours["groups"]["vib"]["sensor"] == "triax"
    with pytest.raises(epicycle.ReadError):
        bad = tmp_path / "bad.tdms"
        bad.write_bytes(b"TDSm" + b"\x00" * 10)
        epicycle.read_tdms(bad)
