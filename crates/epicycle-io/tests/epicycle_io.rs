//! Integration tests of the readers and writers: the real measured files of
//! `test-data/measured` and round trips (with numpy / scipy when available).

use epicycle_testkit::measured::measured_dir;
use std::path::PathBuf;

/// A file name in a fresh directory of its own, removed with the value.
struct TestFile {
    _dir: tempfile::TempDir,
    path: PathBuf,
}

impl std::ops::Deref for TestFile {
    type Target = std::path::Path;
    fn deref(&self) -> &std::path::Path {
        &self.path
    }
}

fn tmp(name: &str) -> TestFile {
    let dir = tempfile::Builder::new()
        .prefix("epicycle-io-")
        .tempdir()
        .expect("create a temporary directory");
    let path = dir.path().join(name);
    TestFile { _dir: dir, path }
}

/// A MAT v5 file: the 128-byte header (little-endian), then one `miCOMPRESSED` element
/// holding the zlib stream `z`.
fn mat_compressed(z: &[u8]) -> Vec<u8> {
    let mut f = vec![b' '; 116];
    f[..10].copy_from_slice(b"MATLAB 5.0");
    f.extend([0u8; 8]);
    f.extend(0x0100u16.to_le_bytes());
    f.extend(*b"IM");
    f.extend(15u32.to_le_bytes());
    f.extend((z.len() as u32).to_le_bytes());
    f.extend(z);
    f
}

mod measured {
    use super::measured_dir;
    use epicycle_io::{parse_mat, parse_uff58, read_mat, read_signals, read_uff58};

    #[test]
    fn uff58_ascii_79292_samples_at_65536_hz() {
        let s = read_uff58(&measured_dir().join("uff58_ascii_65536hz.uff")).unwrap();
        assert_eq!(s.signals.len(), 1);
        assert_eq!(s.fs_hz, 65536.0);
        let c = &s.signals[0];
        assert_eq!(c.samples.len(), 79_292);
        assert_eq!(c.unit, "Pa");
        assert_eq!(c.samples[0], -1.47553E-02);
        assert_eq!(c.samples[7], -1.56589E-02);
    }

    #[test]
    fn uff58b_binary_is_the_same_record() {
        let dir = measured_dir();
        let a = read_uff58(&dir.join("uff58_ascii_65536hz.uff")).unwrap();
        let b = read_uff58(&dir.join("uff58b_binary_65536hz.uff")).unwrap();
        assert_eq!(b.fs_hz, 65536.0);
        let (a, b) = (&a.signals[0], &b.signals[0]);
        assert_eq!(b.samples.len(), 79_292);
        assert_eq!(a.name, b.name);
        // Both come from the same original values x: the binary block holds f32(x), the
        // ASCII file x printed with six significant digits (E13.5). So for every sample
        // |ascii - binary| <= half a unit of the 6th digit + half an f32 ulp.
        // (Rounding the f32 value to 6 digits does not always give the ASCII value: 650
        // samples sit within an f32 ulp of a rounding tie.)
        for (i, (x, y)) in a.samples.iter().zip(&b.samples).enumerate() {
            let half_digit = if *x == 0.0 {
                5e-6 * 1e-30
            } else {
                0.5 * 10f64.powi(x.abs().log10().floor() as i32 - 5)
            };
            let half_ulp = y.abs() * f32::EPSILON as f64 / 2.0;
            assert!(
                (x - y).abs() <= half_digit + half_ulp,
                "sample {i}: ascii {x}, binary {y}"
            );
        }
    }

    #[test]
    fn catman_short_last_line() {
        let s = read_uff58(&measured_dir().join("uff58_catman_short.uff")).unwrap();
        assert_eq!(s.fs_hz, 20_000.0);
        let c = &s.signals[0];
        assert_eq!(c.samples.len(), 13);
        assert_eq!(c.samples[12], -5.84096);
        assert_eq!(c.unit, "m/s²");
    }

    #[test]
    fn cwru_130_variables() {
        let p = measured_dir().join("cwru_130_outer_race_12k.mat");
        let vars = read_mat(&p).unwrap();
        let names: Vec<&str> = vars.iter().map(|v| v.name.as_str()).collect();
        for n in ["X130_DE_time", "X130_FE_time", "X130_BA_time", "X130RPM"] {
            assert!(names.contains(&n), "{n} missing from {names:?}");
        }
        let set = read_signals(&p, Some(12_000.0)).unwrap();
        let de = set.get("X130_DE_time").unwrap();
        assert!(de.samples.len() > 100_000, "{}", de.samples.len());
        assert_eq!(de.fs_hz, 12_000.0);
        assert_eq!(
            set.get("X130_FE_time").unwrap().samples.len(),
            de.samples.len()
        );
        let rpm = set.scalar("X130RPM").unwrap();
        assert!((rpm - 1796.0).abs() < 5.0, "{rpm}");
        // acceleration in g: a few g at most, not all zero
        let max = de.samples.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(max > 0.1 && max < 50.0, "{max}");
    }

    #[test]
    fn cwru_097_variables() {
        let p = measured_dir().join("cwru_097_normal_48k.mat");
        let set = read_signals(&p, Some(48_000.0)).unwrap();
        assert!(
            set.get("X097_DE_time").is_some() && set.get("X097_FE_time").is_some(),
            "{:?}",
            set.names()
        );
        assert!(set.scalar("X097RPM").is_some());
        assert!(set.get("X097_DE_time").unwrap().samples.len() > 200_000);
        // without a rate the MAT reader says so
        let e = read_signals(&p, None).unwrap_err().to_string();
        assert!(e.contains("sampling rate"), "{e}");
    }
    /// Truncated and corrupted copies of the real files give errors, never panics.
    #[test]
    fn damaged_files_are_errors_not_panics() {
        let dir = measured_dir();
        let files = [
            "cwru_130_outer_race_12k.mat",
            "uff58_ascii_65536hz.uff",
            "uff58b_binary_65536hz.uff",
            "uff58_catman_short.uff",
        ];
        for f in files {
            let p = dir.join(f);
            let full = std::fs::read(&p).unwrap();
            let n = full.len();
            let parse = |b: &[u8]| {
                if f.ends_with(".mat") {
                    parse_mat(&p, b).map(|v| v.len())
                } else {
                    parse_uff58(&p, b).map(|s| s.signals.len())
                }
            };
            for cut in [
                0,
                1,
                7,
                100,
                127,
                128,
                136,
                200,
                700,
                1000,
                n / 3,
                n / 2,
                n - 9,
                n - 1,
            ] {
                let cut = cut.min(n);
                if let Err(e) = parse(&full[..cut]) {
                    assert!(e.to_string().contains(f), "{f} cut at {cut}: {e}");
                }
            }
            // flip bytes in the headers and early data
            let mut state: u64 = 0x9e3779b97f4a7c15;
            for _ in 0..200 {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                let mut b = full.clone();
                let at = (state as usize) % n.min(4000);
                b[at] = (state >> 32) as u8;
                let _ = parse(&b);
            }
        }
    }
}

mod round_trip {
    use super::tmp;
    use epicycle_io::{
        MatArray, MatTextStruct, NpzMember, Signal, SignalSet, read_mat, read_npz, read_signals,
        write_csv, write_mat, write_mat_signals, write_mat_with_structs, write_npz,
        write_npz_members, write_npz_signals,
    };

    fn set() -> SignalSet {
        let fs = 12_800.0;
        let a: Vec<f64> = (0..1000)
            .map(|i| (i as f64 * 0.1).sin() * 1e-3 + 1.0 / 3.0)
            .collect();
        let b: Vec<f64> = (0..1000).map(|i| (i as f64).powi(2) - 7.25).collect();
        SignalSet {
            fs_hz: fs,
            signals: vec![
                Signal {
                    name: "accel".into(),
                    unit: "m/s2".into(),
                    fs_hz: fs,
                    samples: a,
                },
                Signal {
                    name: "current_a".into(),
                    unit: "A".into(),
                    fs_hz: fs,
                    samples: b,
                },
            ],
            scalars: vec![],
        }
    }

    /// The file at `p`, read back, has the rate of `set()` and its channels' names and
    /// samples.
    fn reads_back_names_and_samples(p: &std::path::Path) {
        let r = read_signals(p, None).unwrap();
        assert_eq!(r.fs_hz, 12_800.0);
        for (x, y) in r.signals.iter().zip(set().signals) {
            assert_eq!((x.name.as_str(), &x.samples), (y.name.as_str(), &y.samples));
        }
    }

    #[test]
    fn csv_round_trip() {
        let p = tmp("rt.csv");
        write_csv(&p, &set()).unwrap();
        let r = read_signals(&p, None).unwrap();
        assert_eq!(r.fs_hz, 12_800.0);
        assert_eq!(r.signals, set().signals);
    }

    #[test]
    fn mat_round_trip() {
        let p = tmp("rt.mat");
        write_mat_signals(&p, &set()).unwrap();
        reads_back_names_and_samples(&p);
        let e = write_mat(&p, &[MatArray::column("1bad", &[1.0])]).unwrap_err();
        assert!(e.to_string().contains("1bad"));
    }

    #[test]
    fn npz_round_trip() {
        let p = tmp("rt.npz");
        write_npz_signals(&p, &set()).unwrap();
        reads_back_names_and_samples(&p);
    }

    /// numpy.load and scipy.io.loadmat read the files written here.
    #[test]
    fn python_reads_npz_and_mat() {
        if !python_ok() {
            return;
        }
        let (pz, pm) = (tmp("py.npz"), tmp("py.mat"));
        write_npz_signals(&pz, &set()).unwrap();
        write_mat_signals(&pm, &set()).unwrap();
        let script = r#"
import sys, numpy as np, scipy.io as sio
z = np.load(sys.argv[1])
m = sio.loadmat(sys.argv[2])
a = z["accel"]; b = m["current_a"]
assert a.dtype == np.float64 and a.shape == (1000,), (a.dtype, a.shape)
assert b.shape == (1000, 1), b.shape
assert z["fs_hz"].shape == () and float(z["fs_hz"]) == 12800.0 and float(m["fs_hz"][0, 0]) == 12800.0
assert np.array_equal(a, m["accel"][:, 0])
assert np.array_equal(z["current_a"], b[:, 0])
print(repr(float(a[10])), repr(float(b[999, 0])))
"#;
        let out = python(script, &[&pz, &pm]);
        let s = set();
        let expect = format!(
            "{:?} {:?}",
            s.signals[0].samples[10], s.signals[1].samples[999]
        );
        assert_eq!(out, expect);
    }

    /// Files written by scipy (compressed MAT, several integer and float types, both byte
    /// orders via numpy dtypes) and numpy (float32, Fortran order) are read correctly.
    #[test]
    fn reads_files_written_by_python() {
        if !python_ok() {
            return;
        }
        let (pm, pz) = (tmp("scipy.mat"), tmp("numpy.npz"));
        let script = r#"
import sys, numpy as np, scipy.io as sio
sio.savemat(sys.argv[1], {
    "i16": np.array([-3, 2, 30000], dtype=np.int16),
    "u8": np.array([[1, 2], [3, 4]], dtype=np.uint8),
    "f32": np.array([0.5, -1.25], dtype=np.float32),
    "small": np.array([1.0, 2.0, 3.0]),
    "label": "text is skipped",
}, do_compression=True)
np.savez(sys.argv[2], a=np.asfortranarray(np.array([[1.0, 2.0], [3.0, 4.0]], dtype=np.float32)),
         b=np.array([7, -8], dtype=">i4"))
"#;
        python(script, &[&pm, &pz]);
        let vars = read_mat(&pm).unwrap();
        let get = |n: &str| {
            vars.iter()
                .find(|v| v.name == n)
                .unwrap_or_else(|| panic!("{n}: {vars:?}"))
        };
        assert_eq!(get("i16").data, vec![-3.0, 2.0, 30000.0]);
        assert_eq!(get("u8").dims, vec![2, 2]);
        assert_eq!(get("u8").data, vec![1.0, 3.0, 2.0, 4.0]); // column-major
        assert_eq!(get("f32").data, vec![0.5, -1.25]);
        assert_eq!(get("small").data, vec![1.0, 2.0, 3.0]);
        assert!(vars.iter().all(|v| v.name != "label"));
        let arrays = read_npz(&pz).unwrap();
        let a = &arrays.iter().find(|(n, _)| n == "a").unwrap().1;
        assert_eq!(a.shape, vec![2, 2]);
        assert_eq!(a.data, vec![1.0, 2.0, 3.0, 4.0]); // C order after the Fortran transpose
        let b = &arrays.iter().find(|(n, _)| n == "b").unwrap().1;
        assert_eq!(b.data, vec![7.0, -8.0]);
    }

    /// python3 with numpy and scipy, or a printed note (the Python cross-checks then skip).
    fn python_ok() -> bool {
        let ok = std::process::Command::new("python3")
            .args(["-c", "import numpy, scipy.io"])
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false);
        if !ok {
            println!(
                "note: python3 with numpy and scipy not available, skipping the Python cross-check"
            );
        }
        ok
    }

    /// Run a Python script with arguments; its standard output (it must succeed).
    fn python(script: &str, args: &[&std::path::Path]) -> String {
        let out = std::process::Command::new("python3")
            .arg("-c")
            .arg(script)
            .args(args)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "python: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout).trim().to_string()
    }

    /// Channels as a run directory has them: `time_s` first, units of every kind
    /// (non-ASCII, empty).
    fn set_with_units() -> SignalSet {
        let mut s = set();
        let fs = s.fs_hz;
        let n = s.signals[0].samples.len();
        let ch = |name: &str, unit: &str, k: f64| Signal {
            name: name.into(),
            unit: unit.into(),
            fs_hz: fs,
            samples: (0..n).map(|i| i as f64 * k).collect(),
        };
        s.signals.insert(0, ch("time_s", "s", 1.0 / fs));
        s.signals.push(ch("ring_acc_y", "m/s²", -0.5));
        s.signals.push(ch("mesh_phase", "", 2.0));
        s
    }

    #[test]
    fn npz_units_round_trip() {
        let p = tmp("units.npz");
        let s = set_with_units();
        write_npz_signals(&p, &s).unwrap();
        let r = read_signals(&p, None).unwrap();
        assert_eq!(r.signals, s.signals);
        assert_eq!(r.scalars, vec![("fs_hz".to_string(), 12_800.0)]);
        // the raw reader gives the numeric arrays only, the channels then `fs_hz`
        let names: Vec<String> = read_npz(&p).unwrap().into_iter().map(|a| a.0).collect();
        let mut expect = s.names();
        expect.push("fs_hz".into());
        assert_eq!(names, expect);
        for reserved in ["fs_hz", "channels", "units"] {
            let mut bad = set();
            bad.signals[1].name = reserved.into();
            let e = write_npz_signals(&p, &bad).unwrap_err();
            assert!(
                matches!(e, epicycle_io::IoError::InvalidData { .. })
                    && e.to_string().contains(reserved),
                "{e}"
            );
        }
    }

    #[test]
    fn mat_units_round_trip() {
        let p = tmp("units.mat");
        let s = set_with_units();
        write_mat_signals(&p, &s).unwrap();
        let r = read_signals(&p, None).unwrap();
        assert_eq!(r.signals, s.signals);
        assert_eq!(r.scalars, vec![("fs_hz".to_string(), 12_800.0)]);
        // the numeric variables are unchanged: the channels, then `fs_hz`
        let names: Vec<String> = read_mat(&p).unwrap().into_iter().map(|v| v.name).collect();
        let mut expect = s.names();
        expect.push("fs_hz".into());
        assert_eq!(names, expect);
        // a channel whose MATLAB name is `units`, two channels with one MATLAB name
        for (a, b) in [("units", "x"), ("i-a", "i_a")] {
            let mut bad = set();
            bad.signals[0].name = a.into();
            bad.signals[1].name = b.into();
            let e = write_mat_signals(&p, &bad).unwrap_err();
            assert!(
                matches!(e, epicycle_io::IoError::InvalidData { .. }) && e.to_string().contains(a),
                "{e}"
            );
        }
        // struct field names: identifiers of at most 63 characters
        let long = "a".repeat(64);
        for f in [long.as_str(), "1x", "a b"] {
            let st = MatTextStruct {
                name: "units",
                fields: vec![(f, "A")],
            };
            let e = write_mat_with_structs(&p, &[], &[st]).unwrap_err();
            assert!(
                matches!(e, epicycle_io::IoError::InvalidData { .. }) && e.to_string().contains(f),
                "{e}"
            );
        }
        let ok = "a".repeat(63);
        let st = MatTextStruct {
            name: "units",
            fields: vec![(ok.as_str(), "V")],
        };
        let x = [1.0, 2.0];
        write_mat_with_structs(&p, &[MatArray::column(&ok, &x)], &[st]).unwrap();
        let r = read_signals(&p, Some(10.0)).unwrap();
        assert_eq!(
            (r.signals[0].name.as_str(), r.signals[0].unit.as_str()),
            (ok.as_str(), "V")
        );
    }

    /// Damaged or inconsistent unit tables are errors naming the file, never panics.
    #[test]
    fn damaged_units_are_errors() {
        use NpzMember::{F64, Text};
        let p = tmp("bad.npz");
        let x = [1.0, 2.0, 3.0];
        let fs = [10.0];
        let cases: [(&[(&str, NpzMember)], &str); 4] = [
            (
                &[
                    ("x", F64(&x)),
                    ("fs_hz", F64(&fs)),
                    ("channels", Text(&["x", "fs_hz"])),
                    ("units", Text(&["V"])),
                ],
                "2 names but `units` 1",
            ),
            (
                &[
                    ("x", F64(&x)),
                    ("fs_hz", F64(&fs)),
                    ("channels", Text(&["x"])),
                    ("units", F64(&fs)),
                ],
                "not a string array",
            ),
            (
                &[("x", F64(&x)), ("fs_hz", F64(&fs)), ("units", Text(&["V"]))],
                "without `channels`",
            ),
            (
                &[
                    ("x", F64(&x)),
                    ("fs_hz", F64(&fs)),
                    ("channels", Text(&["y"])),
                    ("units", Text(&["V"])),
                ],
                "`y`",
            ),
        ];
        for (members, msg) in cases {
            write_npz_members(&p, members).unwrap();
            let e = read_signals(&p, None).unwrap_err();
            assert!(matches!(e, epicycle_io::IoError::Format { .. }), "{e}");
            let e = e.to_string();
            assert!(e.contains("bad.npz") && e.contains(msg), "{msg}: {e}");
        }
        // numeric arrays that happen to be called so are data, as before
        write_npz(&p, &[("x", &x), ("units", &x), ("fs_hz", &fs)]).unwrap();
        let r = read_signals(&p, None).unwrap();
        assert_eq!(r.names(), vec!["x", "units"]);

        // MAT: a field naming no variable; every cut of a file with units
        let pm = tmp("bad.mat");
        let st = MatTextStruct {
            name: "units",
            fields: vec![("y", "V")],
        };
        write_mat_with_structs(&pm, &[MatArray::column("x", &x)], &[st]).unwrap();
        let e = read_signals(&pm, Some(10.0)).unwrap_err();
        assert!(matches!(e, epicycle_io::IoError::Format { .. }), "{e}");
        assert!(
            e.to_string().contains("bad.mat") && e.to_string().contains("`y`"),
            "{e}"
        );
        write_mat_signals(&pm, &set_with_units()).unwrap();
        let full = std::fs::read(&*pm).unwrap();
        let struct_at = full.len() - 700;
        for cut in (struct_at..full.len()).step_by(3) {
            std::fs::write(&*pm, &full[..cut]).unwrap();
            if let Err(e) = read_signals(&pm, None) {
                assert!(e.to_string().contains("bad.mat"), "cut at {cut}: {e}");
            }
        }
        let mut state: u64 = 0x2545f4914f6cdd1d;
        for _ in 0..300 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let mut b = full.clone();
            let at = struct_at + (state as usize) % 700;
            b[at] = (state >> 32) as u8;
            std::fs::write(&*pm, &b).unwrap();
            let _ = read_signals(&pm, None);
        }
    }

    /// numpy reads `channels` / `units` without pickle, scipy reads the `units` struct.
    #[test]
    fn python_reads_units() {
        if !python_ok() {
            return;
        }
        let (pz, pm) = (tmp("units.npz"), tmp("units.mat"));
        let s = set_with_units();
        write_npz_signals(&pz, &s).unwrap();
        write_mat_signals(&pm, &s).unwrap();
        let script = r#"
import sys, json, numpy as np, scipy.io as sio
d = np.load(sys.argv[1])  # allow_pickle stays False
assert d["channels"].dtype.kind == "U" and d["units"].dtype.kind == "U"
assert list(d.keys())[-3:] == ["fs_hz", "channels", "units"], list(d.keys())
assert list(d.keys())[:-3] == list(d["channels"]), (list(d.keys()), d["channels"])
npz_units = dict(zip(d["channels"].tolist(), d["units"].tolist()))
# the text is UTF-16 (miUINT16): scipy decodes it right with uint16_codec="utf-16-le"
# (by default it keeps the low byte of each character: ASCII units only)
u = sio.loadmat(sys.argv[2], squeeze_me=True, uint16_codec="utf-16-le")["units"]
# squeeze_me: a field is a 0-d object array holding the str; an empty unit (MATLAB '')
# comes back as an empty char array instead
mat_units = {f: (u[f].item() if isinstance(u[f].item(), str) else "") for f in u.dtype.names}
assert u["mesh_phase"].item().size == 0 and str(u["ring_acc_y"]) == "m/s²"
plain = sio.loadmat(sys.argv[2], squeeze_me=True)["units"]
assert str(plain["time_s"]) == "s" and str(plain["accel"]) == "m/s2"
assert sio.loadmat(sys.argv[2], simplify_cells=True)["units"]["time_s"] == "s"
assert mat_units["i_a" if "i_a" in mat_units else "current_a"] == "A"
raw = sio.loadmat(sys.argv[2], uint16_codec="utf-16-le")["units"]
assert raw.shape == (1, 1)
assert {f: (raw[f][0, 0][0] if raw[f][0, 0].size else "") for f in raw.dtype.names} == mat_units
print(json.dumps([npz_units, mat_units], ensure_ascii=True, sort_keys=True))
"#;
        let got = python(script, &[&pz, &pm]);
        let mut expect: Vec<(String, String)> = s
            .signals
            .iter()
            .map(|c| (c.name.clone(), c.unit.clone()))
            .collect();
        expect.sort();
        let one = expect
            .iter()
            .map(|(n, u)| format!("\"{n}\": \"{}\"", u.replace('²', "\\u00b2")))
            .collect::<Vec<_>>()
            .join(", ");
        assert_eq!(got, format!("[{{{one}}}, {{{one}}}]"));
    }

    /// `channels` / `units` written by numpy and a `units` struct written by scipy
    /// (compressed, UTF-8 text) give the units.
    #[test]
    fn reads_units_written_by_python() {
        if !python_ok() {
            return;
        }
        let (pz, pm) = (tmp("numpy-units.npz"), tmp("scipy-units.mat"));
        let script = r#"
import sys, numpy as np, scipy.io as sio
t = np.arange(4) / 100.0
a = np.array([0.5, 1.5, -2.0, 3.0])
np.savez(sys.argv[1], time_s=t, acc=a, fs_hz=np.array([100.0]),
         channels=np.array(["time_s", "acc"]), units=np.array(["s", "m/s²"]))
sio.savemat(sys.argv[2], {"time_s": t, "acc": a, "fs_hz": 100.0,
                          "units": {"time_s": "s", "acc": "m/s²"}}, do_compression=True)
"#;
        python(script, &[&pz, &pm]);
        for p in [&pz, &pm] {
            let r = read_signals(p, None).unwrap();
            assert_eq!(r.fs_hz, 100.0);
            let units: Vec<(&str, &str)> = r
                .signals
                .iter()
                .map(|s| (s.name.as_str(), s.unit.as_str()))
                .collect();
            assert_eq!(
                units,
                vec![("time_s", "s"), ("acc", "m/s²")],
                "{}",
                p.display()
            );
            assert_eq!(r.get("acc").unwrap().samples, vec![0.5, 1.5, -2.0, 3.0]);
        }
        // a `units` struct with a numeric field is an error
        python(
            r#"
import sys, scipy.io as sio
sio.savemat(sys.argv[1], {"x": [1.0, 2.0], "units": {"x": 3.0}})
"#,
            &[&pm],
        );
        let e = read_signals(&pm, Some(10.0)).unwrap_err().to_string();
        assert!(
            e.contains("scipy-units.mat") && e.contains("not text"),
            "{e}"
        );
    }
}

/// Small files that declare (or inflate to) far more than they hold are refused before
/// the reader allocates it.
mod limits {
    use super::*;
    use epicycle_io::IoError;
    use epicycle_io::with_max_bytes;
    use std::io::Write;

    const MB: u64 = 1 << 20;

    fn zeros_zlib(n: usize, head: &[u8]) -> Vec<u8> {
        let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::best());
        z.write_all(head).unwrap();
        let chunk = vec![0u8; 1 << 20];
        for _ in 0..n / chunk.len() {
            z.write_all(&chunk).unwrap();
        }
        z.finish().unwrap()
    }

    #[test]
    fn a_compressed_mat_element_larger_than_the_limit_is_refused() {
        // A miCOMPRESSED element whose inner miMATRIX declares 64 MB (and inflates to it).
        let size: u32 = 64 << 20;
        let mut inner = 14u32.to_le_bytes().to_vec();
        inner.extend(size.to_le_bytes());
        let z = zeros_zlib(size as usize, &inner);
        let f = mat_compressed(&z);
        assert!(f.len() < 200_000, "the file is small: {} bytes", f.len());
        let p = tmp("bomb.mat");
        std::fs::write(&*p, &f).unwrap();
        let e =
            with_max_bytes(16 * MB, || epicycle_io::read_signals(&p, Some(1000.0))).unwrap_err();
        assert!(
            matches!(&e, IoError::TooLarge { bytes, limit, .. } if *bytes > 64 * MB && *limit == 16 * MB),
            "{e}"
        );
        assert!(e.to_string().contains("bomb.mat"), "{e}");
    }

    #[test]
    fn npz_members_larger_than_the_limit_are_refused() {
        let p = tmp("bomb.npz");
        let file = std::fs::File::create(&*p).unwrap();
        let mut zw = zip::ZipWriter::new(file);
        let opt = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated);
        zw.start_file("x.npy", opt).unwrap();
        let chunk = vec![0u8; 1 << 20];
        for _ in 0..64 {
            zw.write_all(&chunk).unwrap();
        }
        zw.finish().unwrap();
        assert!(std::fs::metadata(&*p).unwrap().len() < 1_000_000);
        let e =
            with_max_bytes(16 * MB, || epicycle_io::read_signals(&p, Some(1000.0))).unwrap_err();
        assert!(matches!(&e, IoError::TooLarge { .. }), "{e}");
        // The same file under a limit it fits is read (and is no valid npy).
        let e =
            with_max_bytes(128 * MB, || epicycle_io::read_signals(&p, Some(1000.0))).unwrap_err();
        assert!(matches!(&e, IoError::Format { .. }), "{e}");
    }

    #[test]
    fn a_file_larger_than_the_limit_is_not_read() {
        let p = tmp("x.csv");
        std::fs::write(&*p, "t,x\n0,1\n1,2\n").unwrap();
        let e = with_max_bytes(4, || epicycle_io::read_signals(&p, None)).unwrap_err();
        assert!(
            matches!(
                &e,
                IoError::TooLarge {
                    bytes: 12,
                    limit: 4,
                    ..
                }
            ),
            "{e}"
        );
        assert!(with_max_bytes(1 << 20, || epicycle_io::read_signals(&p, None)).is_ok());
    }
}

/// Readers refuse what they cannot read honestly, and say where.
mod honest {
    use super::tmp;
    use epicycle_io::{
        CsvOptions, MatArray, Signal, SignalSet, npy_bytes, parse_csv, parse_mat, parse_uff58,
        read_signals, write_mat, write_mat_signals, write_npz_signals,
    };
    use std::io::Write;
    use std::path::Path;

    /// The header of a UFF58 data set `sig`: five f32 values at 65536 Hz.
    pub(crate) const UFF_HEAD: &str = "    -1\n    58\nsig\nNONE\nNONE\nNONE\nNONE\n    1         0    0         0 NONE               0   0 NONE               0   0\n         2         5         1  0.00000E+00  1.52588E-05  0.00000E+00\n        17    0    0    0 Time                 s                   \n         1    0    0    0 Accel                m/s2                \n         0    0    0    0 NONE                 NONE                \n         0    0    0    0 NONE                 NONE                \n";

    /// A 58b data set with `values` as f32 after the header, the 58b line declaring
    /// `n_bytes`.
    pub(crate) fn uff58b(values: &[f32], n_bytes: usize) -> Vec<u8> {
        let line = format!(
            "    58b     1     2          11 {n_bytes:>11}     0     0           0           0\n"
        );
        let mut b = UFF_HEAD.replacen("    58\n", &line, 1).into_bytes();
        for v in values {
            b.extend(v.to_le_bytes());
        }
        b.extend(b"\n    -1\n");
        b
    }

    #[test]
    fn uff58b_byte_count_must_match_record_7() {
        let p = Path::new("rec.uff");
        let ok = parse_uff58(p, &uff58b(&[1.0, 2.0, 3.0, 4.0, 5.0], 20)).unwrap();
        assert_eq!(ok.signals[0].samples, vec![1.0, 2.0, 3.0, 4.0, 5.0]);
        for (values, n_bytes) in [
            (&[1.0f32, 2.0, 3.0, 4.0, 5.0, 6.0][..], 24),
            (&[1.0, 2.0, 3.0, 4.0, 5.0][..], 21),
            (&[1.0, 2.0, 3.0, 4.0, 5.0][..], 16),
        ] {
            let e = parse_uff58(p, &uff58b(values, n_bytes)).unwrap_err();
            let m = e.to_string();
            assert!(
                matches!(e, epicycle_io::IoError::Format { .. })
                    && m.contains("rec.uff")
                    && m.contains("`sig`")
                    && m.contains(&format!("{n_bytes} bytes")),
                "{m}"
            );
        }
    }

    #[test]
    fn fortran_exponents_without_e() {
        let text = format!(
            "{}{}",
            UFF_HEAD, " 1.00000-300 1.0+005-2.5-12\n 3.00000E+00 4.5D+01\n    -1\n"
        );
        let s = parse_uff58(Path::new("f.uff"), text.as_bytes()).unwrap();
        assert_eq!(s.signals[0].samples, vec![1e-300, 1e5, -2.5e-12, 3.0, 45.0]);
        // touching ordinary fields are unchanged
        let text = format!("{UFF_HEAD} 1.0-2.0 3.0E+00-4.0E+00 5\n    -1\n");
        let s = parse_uff58(Path::new("f.uff"), text.as_bytes()).unwrap();
        assert_eq!(s.signals[0].samples, vec![1.0, -2.0, 3.0, -4.0, 5.0]);
        // an increment without `E` gives the rate by the same rule
        let head = UFF_HEAD.replace("1.52588E-05", " 1.52588-05");
        let text = format!("{head} 1.0 2.0 3.0 4.0 5.0\n    -1\n");
        let s = parse_uff58(Path::new("f.uff"), text.as_bytes()).unwrap();
        assert_eq!(s.fs_hz, 65536.0);
        // and in CSV cells
        let s = parse_csv(
            Path::new("f.csv"),
            b"x\n1.00000-300\n-2.5-12\n1.0+005\n2.5\n",
            &CsvOptions {
                fs_hz: Some(10.0),
                time_column: None,
            },
        )
        .unwrap();
        assert_eq!(s.signals[0].samples, vec![1e-300, -2.5e-12, 1e5, 2.5]);
    }

    pub(crate) fn write_npz_raw(path: &Path, members: &[(&str, Vec<u8>)]) {
        let mut zw = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
        let opt = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Stored);
        for (name, bytes) in members {
            zw.start_file(format!("{name}.npy"), opt).unwrap();
            zw.write_all(bytes).unwrap();
        }
        zw.finish().unwrap();
    }

    #[test]
    fn npz_2d_arrays_are_refused_not_flattened() {
        let p = tmp("two_d.npz");
        let data: Vec<f64> = (0..8).map(f64::from).collect();
        write_npz_raw(
            &p,
            &[
                ("x", npy_bytes(&[4, 2], &data)),
                ("fs_hz", npy_bytes(&[], &[100.0])),
            ],
        );
        let e = read_signals(&p, None).unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("two_d.npz") && m.contains("x.npy") && m.contains("(4, 2)"),
            "{m}"
        );
        // vectors of shape (n, 1) and (1, n) are channels, 0-d arrays scalars
        write_npz_raw(
            &p,
            &[
                ("col", npy_bytes(&[4, 1], &data[..4])),
                ("row", npy_bytes(&[1, 4], &data[4..])),
                ("fs_hz", npy_bytes(&[], &[100.0])),
                ("rpm", npy_bytes(&[], &[1500.0])),
            ],
        );
        let s = read_signals(&p, None).unwrap();
        assert_eq!(s.fs_hz, 100.0);
        assert_eq!(s.names(), vec!["col", "row"]);
        assert_eq!(s.signals[1].samples, data[4..].to_vec());
        assert_eq!(s.scalar("rpm"), Some(1500.0));
    }

    fn two_channels() -> SignalSet {
        let sig = |name: &str, k: f64| Signal {
            name: name.into(),
            unit: String::new(),
            fs_hz: 1000.0,
            samples: (0..16).map(|i| i as f64 * k).collect(),
        };
        SignalSet {
            fs_hz: 1000.0,
            signals: vec![sig("a", 1.0), sig("b", 2.0)],
            scalars: vec![],
        }
    }

    #[test]
    fn mat_invalid_class_codes_are_errors_naming_the_variable() {
        let p = tmp("class.mat");
        write_mat_signals(&p, &two_channels()).unwrap();
        let good = std::fs::read(&*p).unwrap();
        // header (128), miMATRIX tag (8), array-flags tag (8): the flags of variable `a`
        assert_eq!(good[144], 6, "mxDOUBLE_CLASS");
        for class in [0u8, 18, 48, 255] {
            let mut b = good.clone();
            b[144] = class;
            std::fs::write(&*p, &b).unwrap();
            let e = read_signals(&p, None).unwrap_err();
            let m = e.to_string();
            assert!(
                matches!(e, epicycle_io::IoError::Format { .. })
                    && m.contains("class.mat")
                    && m.contains("`a`")
                    && m.contains(&format!("class {class}")),
                "{m}"
            );
        }
        // without a `units` struct the damaged variable was skipped and the default
        // channel moved to `b`
        write_mat(
            &p,
            &[
                MatArray::column("a", &[1.0, 2.0, 3.0]),
                MatArray::column("b", &[4.0, 5.0, 6.0]),
            ],
        )
        .unwrap();
        let mut b = std::fs::read(&*p).unwrap();
        b[144] = 99;
        std::fs::write(&*p, &b).unwrap();
        let m = read_signals(&p, Some(10.0)).unwrap_err().to_string();
        assert!(m.contains("`a`") && m.contains("class 99"), "{m}");
        // a documented non-numeric class (char) is still skipped
        let mut b = good.clone();
        b[144] = 4;
        std::fs::write(&*p, &b).unwrap();
        assert!(parse_mat(&p, &b).is_ok());
    }

    #[test]
    fn samples_that_are_not_finite_are_errors_naming_file_channel_and_index() {
        let p = tmp("over.csv");
        std::fs::write(&*p, "time_s,x\n0,1\n0.001,2\n0.002,1e400\n0.003,4\n").unwrap();
        let s = read_signals(&p, None).unwrap();
        let e = s.channel(None, &p).unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("over.csv") && m.contains("`x`") && m.contains("sample 2"),
            "{m}"
        );
        for (bad, at) in [(f64::INFINITY, 3), (f64::NAN, 0), (f64::NEG_INFINITY, 15)] {
            let mut set = two_channels();
            set.signals[1].samples[at] = bad;
            let p = tmp("bad.npz");
            write_npz_signals(&p, &set).unwrap();
            let s = read_signals(&p, None).unwrap();
            assert!(s.channel(None, &p).is_ok(), "channel `a` is finite");
            let m = s.channel(Some("b"), &p).unwrap_err().to_string();
            assert!(
                m.contains("bad.npz") && m.contains("`b`") && m.contains(&format!("sample {at} ")),
                "{m}"
            );
        }
    }

    #[test]
    fn reader_errors_name_the_file_and_the_channel() {
        let p = Path::new("named.uff");
        let text = format!("{UFF_HEAD} 1.00000E+00 2.00000E+00\n    -1\n");
        let m = parse_uff58(p, text.as_bytes()).unwrap_err().to_string();
        assert!(m.contains("named.uff") && m.contains("`sig`"), "{m}");
        let text = format!("{UFF_HEAD} 1.0 2.0 x 4.0 5.0\n    -1\n");
        let m = parse_uff58(p, text.as_bytes()).unwrap_err().to_string();
        assert!(m.contains("named.uff") && m.contains("`sig`"), "{m}");
        let m = parse_uff58(p, &uff58b(&[1.0, 2.0], 8))
            .unwrap_err()
            .to_string();
        assert!(m.contains("named.uff") && m.contains("`sig`"), "{m}");
        // a MAT variable whose data element has an unknown type
        let q = tmp("named.mat");
        write_mat_signals(&q, &two_channels()).unwrap();
        let mut b = std::fs::read(&*q).unwrap();
        // a: flags (16) + dims (16) + name `a` (8 + 8): the data tag at 136 + 48
        assert_eq!(b[184], 9, "miDOUBLE");
        b[184] = 11;
        let m = parse_mat(&q, &b).unwrap_err().to_string();
        assert!(m.contains("named.mat") && m.contains("`a`"), "{m}");
        // ... or a data element declaring more bytes than the file holds
        let mut b = std::fs::read(&*q).unwrap();
        b[188..192].copy_from_slice(&0x7fff_fff0u32.to_le_bytes());
        let m = parse_mat(&q, &b).unwrap_err().to_string();
        assert!(m.contains("named.mat") && m.contains("`a`"), "{m}");
    }
}

/// Fuzzing: random bytes and mutations of valid files fed to every reader, with a fixed
/// budget (`CASES` inputs per target, at most `MAX_INPUT` bytes each). Properties: no
/// panic, every error names the file, never more memory held at once than the reading
/// limit (64 MiB here) while reading (counted by a global allocator), and no read
/// longer than `MAX_TIME`. The seed is fixed for reproducible runs;
/// `PROPTEST_RNG_SEED` (and `PROPTEST_CASES`) override it.
mod fuzz {
    use super::honest::{UFF_HEAD, uff58b, write_npz_raw};
    use super::{mat_compressed, measured_dir, tmp};
    use epicycle_io::{
        CsvOptions, Signal, SignalSet, npy_bytes, parse_csv, parse_mat, parse_npy_strings,
        parse_uff58, read_npz, read_signals, with_max_bytes, write_csv, write_mat_signals,
        write_npz, write_npz_signals,
    };
    use proptest::prelude::*;
    use proptest::test_runner::TestRunner;
    use std::alloc::{GlobalAlloc, Layout, System};
    use std::cell::Cell;
    use std::io::Write;
    use std::path::Path;

    /// Inputs per target.
    pub(crate) const CASES: u32 = 1024;
    /// Largest input [bytes].
    pub(crate) const MAX_INPUT: usize = 64 << 10;
    /// The longest one read may take: generous, to catch a hang and not a busy machine
    /// (reads take a few milliseconds at most).
    const MAX_TIME: std::time::Duration = std::time::Duration::from_secs(2);
    /// The reading limit while fuzzing.
    const LIMIT: u64 = 64 << 20;

    /// The system allocator, noting the largest single allocation made on a thread
    /// while it is armed.
    struct Tracking;

    thread_local! {
        static ARMED: Cell<bool> = const { Cell::new(false) };
        /// Bytes allocated and not yet freed on this thread since it was armed.
        static LIVE: Cell<isize> = const { Cell::new(0) };
        /// The most of `LIVE` since it was armed.
        static PEAK: Cell<isize> = const { Cell::new(0) };
    }

    fn note(grow: isize) {
        let _ = ARMED.try_with(|a| {
            if a.get() {
                let _ = LIVE.try_with(|l| {
                    l.set(l.get() + grow);
                    let _ = PEAK.try_with(|p| p.set(p.get().max(l.get())));
                });
            }
        });
    }

    /// A size as a signed count (an allocation cannot exceed `isize::MAX` bytes).
    fn signed(n: usize) -> isize {
        n as isize
    }

    // SAFETY: every call is forwarded to `System` with its own arguments; the counting
    // touches only const-initialised thread-locals without destructors.
    unsafe impl GlobalAlloc for Tracking {
        unsafe fn alloc(&self, l: Layout) -> *mut u8 {
            note(signed(l.size()));
            unsafe { System.alloc(l) }
        }
        unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
            note(signed(l.size()));
            unsafe { System.alloc_zeroed(l) }
        }
        unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
            note(signed(new) - signed(l.size()));
            unsafe { System.realloc(p, l, new) }
        }
        unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
            note(-signed(l.size()));
            unsafe { System.dealloc(p, l) }
        }
    }

    #[global_allocator]
    static ALLOC: Tracking = Tracking;

    /// Run `f` under the fuzzing limit; the most memory it held at once [bytes].
    pub(crate) fn measured<R>(f: impl FnOnce() -> R) -> (R, u64) {
        LIVE.with(|m| m.set(0));
        PEAK.with(|m| m.set(0));
        ARMED.with(|a| a.set(true));
        let r = with_max_bytes(LIMIT, f);
        ARMED.with(|a| a.set(false));
        (r, PEAK.with(Cell::get).max(0) as u64)
    }

    fn config() -> proptest::test_runner::Config {
        epicycle_testkit::fuzz::config(CASES, 0x0e91_c1c1e)
    }

    /// One edit of a seed file.
    #[derive(Debug, Clone)]
    enum Edit {
        /// Set the byte at (position mod len).
        Set(usize, u8),
        /// Insert bytes at (position mod len + 1).
        Insert(usize, Vec<u8>),
        /// Remove up to n bytes from (position mod len).
        Remove(usize, usize),
        /// Cut the file at (position mod len + 1).
        Truncate(usize),
        /// Copy a range of the file to another place.
        Duplicate(usize, usize, usize),
        /// Overwrite 4 bytes with a little- or big-endian u32 (sizes, counts, tags).
        Word(usize, u32, bool),
    }

    /// Bytes that matter to our formats: digits, signs, exponents, separators, line ends.
    fn token() -> impl Strategy<Value = Vec<u8>> {
        prop_oneof![
            proptest::collection::vec(any::<u8>(), 1..16),
            proptest::sample::select(vec![
                &b"-1\n"[..],
                b"\n",
                b"\r\n",
                b" ",
                b",",
                b";",
                b"\t",
                b"E",
                b"D",
                b"-",
                b"+",
                b".",
                b"1e400",
                b"nan",
                b"inf",
                b"9999999999",
                b"0",
                b"58b",
                b"    58\n",
                b"(",
                b")",
                b"'",
                b"}",
                b"\x93NUMPY",
                b"PK\x03\x04",
                b"\0\0\0\0",
            ])
            .prop_map(<[u8]>::to_vec),
        ]
    }

    fn edit() -> impl Strategy<Value = Edit> {
        prop_oneof![
            4 => (any::<usize>(), any::<u8>()).prop_map(|(p, b)| Edit::Set(p, b)),
            2 => (any::<usize>(), token()).prop_map(|(p, t)| Edit::Insert(p, t)),
            1 => (any::<usize>(), 1usize..64).prop_map(|(p, n)| Edit::Remove(p, n)),
            1 => any::<usize>().prop_map(Edit::Truncate),
            1 => (any::<usize>(), any::<usize>(), 1usize..256)
                .prop_map(|(a, b, n)| Edit::Duplicate(a, b, n)),
            2 => (any::<usize>(), any::<u32>(), any::<bool>())
                .prop_map(|(p, w, big)| Edit::Word(p, w, big)),
        ]
    }

    fn apply(seed: &[u8], edits: &[Edit]) -> Vec<u8> {
        let mut b = seed.to_vec();
        for e in edits {
            let len = b.len().max(1);
            match e {
                Edit::Set(p, v) => {
                    if !b.is_empty() {
                        b[p % len] = *v;
                    }
                }
                Edit::Insert(p, t) => {
                    let at = (p % len + 1).min(b.len());
                    b.splice(at..at, t.iter().copied());
                }
                Edit::Remove(p, n) => {
                    let at = p % len;
                    let end = (at + n).min(b.len());
                    if at < end {
                        b.drain(at..end);
                    }
                }
                Edit::Truncate(p) => b.truncate(p % len + 1),
                Edit::Duplicate(from, to, n) => {
                    let from = from % len;
                    let end = (from + n).min(b.len());
                    if from < end {
                        let piece = b[from..end].to_vec();
                        let at = (to % len).min(b.len());
                        b.splice(at..at, piece);
                    }
                }
                Edit::Word(p, w, big) => {
                    let at = p % len;
                    let bytes = if *big {
                        w.to_be_bytes()
                    } else {
                        w.to_le_bytes()
                    };
                    for (i, v) in bytes.into_iter().enumerate() {
                        if let Some(x) = b.get_mut(at + i) {
                            *x = v;
                        }
                    }
                }
            }
        }
        b.truncate(MAX_INPUT);
        b
    }

    /// Random bytes, or a seed with a few edits.
    fn input(seeds: Vec<Vec<u8>>) -> impl Strategy<Value = Vec<u8>> {
        let n = seeds.len();
        prop_oneof![
            1 => proptest::collection::vec(any::<u8>(), 0..2048),
            4 => (0..n, proptest::collection::vec(edit(), 1..4))
                .prop_map(move |(i, e)| apply(&seeds[i], &e)),
        ]
    }

    fn small_set() -> SignalSet {
        let fs = 1000.0;
        let sig = |name: &str, unit: &str, k: f64| Signal {
            name: name.into(),
            unit: unit.into(),
            fs_hz: fs,
            samples: (0..48).map(|i| (i as f64 * k).sin() * 3.5 + k).collect(),
        };
        SignalSet {
            fs_hz: fs,
            signals: vec![sig("accel", "m/s2", 0.3), sig("i_a", "A", 1.7)],
            scalars: vec![],
        }
    }

    fn written(name: &str, write: impl FnOnce(&Path)) -> Vec<u8> {
        let p = tmp(name);
        write(&p);
        std::fs::read(&*p).unwrap()
    }

    /// A MAT file whose variables are each wrapped in a miCOMPRESSED element.
    pub(crate) fn compressed_mat(plain: &[u8]) -> Vec<u8> {
        let mut out = plain[..128].to_vec();
        let mut at = 128;
        while at + 8 <= plain.len() {
            let n = u32::from_le_bytes(plain[at + 4..at + 8].try_into().unwrap()) as usize;
            let end = (at + 8 + n.div_ceil(8) * 8).min(plain.len());
            let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::fast());
            z.write_all(&plain[at..end]).unwrap();
            let z = z.finish().unwrap();
            out.extend(15u32.to_le_bytes());
            out.extend((z.len() as u32).to_le_bytes());
            out.extend(z);
            at = end;
        }
        out
    }

    fn uff_ascii() -> Vec<u8> {
        format!(
            "{UFF_HEAD} 1.00000E+00-2.00000E+00 3.00000E+00\n 4.00000-300 5.00000E+00\n    -1\n"
        )
        .into_bytes()
    }

    /// Feed every case to `read`, which reads the file `path` holding the input.
    fn run(target: &str, ext: &str, seeds: Vec<Vec<u8>>, read: fn(&Path, &[u8]) -> Option<String>) {
        let t0 = std::time::Instant::now();
        let file = tmp(&format!("fuzz.{ext}"));
        let path = file.to_path_buf();
        let mut runner = TestRunner::new(config());
        let (ran, read_ok) = (Cell::new(0usize), Cell::new(0usize));
        let slowest = Cell::new(std::time::Duration::ZERO);
        let r = runner.run(&input(seeds), |bytes| {
            ran.set(ran.get() + 1);
            std::fs::write(&path, &bytes).unwrap();
            let t = std::time::Instant::now();
            let (err, peak) = measured(|| read(&path, &bytes));
            let took = t.elapsed();
            slowest.set(slowest.get().max(took));
            prop_assert!(
                took < MAX_TIME,
                "{target}: {took:.2?} for one input of {} bytes",
                bytes.len()
            );
            prop_assert!(
                peak <= LIMIT,
                "{target}: {peak} bytes held at once, above the limit"
            );
            match err {
                Some(m) => {
                    prop_assert!(
                        m.contains("fuzz."),
                        "{target}: an error without the file: {m}"
                    )
                }
                None => read_ok.set(read_ok.get() + 1),
            }
            Ok(())
        });
        eprintln!(
            "fuzz {target}: {} inputs ({} read as signals) in {:.2?}, the slowest {:.2?}",
            ran.get(),
            read_ok.get(),
            t0.elapsed(),
            slowest.get()
        );
        if let Err(e) = r {
            panic!("fuzz {target}: {e}");
        }
    }

    /// The error message of a reader's result, after taking its default channel.
    fn outcome(r: epicycle_io::Result<SignalSet>, path: &Path) -> Option<String> {
        match r {
            Ok(set) => set.channel(None, path).err().map(|e| e.to_string()),
            Err(e) => Some(e.to_string()),
        }
    }

    #[test]
    fn csv_reader() {
        let seeds = vec![
            written("s.csv", |p| write_csv(p, &small_set()).unwrap()),
            b"a;b\n1,5;2\n3;4e400\n".to_vec(),
            b"# c\ntime,x [V]\n0,1.0-3\n0.5,2\n1.0,3\n".to_vec(),
        ];
        run("csv", "csv", seeds, |p, b| {
            let opt = CsvOptions::default();
            let with_fs = CsvOptions {
                fs_hz: Some(100.0),
                time_column: None,
            };
            let _ = parse_csv(p, b, &with_fs);
            outcome(parse_csv(p, b, &opt), p)
        });
    }

    #[test]
    fn mat_reader() {
        let plain = written("s.mat", |p| write_mat_signals(p, &small_set()).unwrap());
        let seeds = vec![compressed_mat(&plain), plain];
        run("mat", "mat", seeds, |p, b| {
            let _ = parse_mat(p, b);
            outcome(read_signals(p, Some(1000.0)), p)
        });
    }

    #[test]
    fn uff_reader() {
        let catman = std::fs::read(measured_dir().join("uff58_catman_short.uff")).unwrap();
        let seeds = vec![uff_ascii(), uff58b(&[1.0, 2.0, 3.0, 4.0, 5.0], 20), catman];
        run("uff", "uff", seeds, |p, b| {
            let _ = parse_uff58(p, b);
            outcome(read_signals(p, None), p)
        });
    }

    #[test]
    fn npz_reader() {
        let seeds = vec![
            written("s.npz", |p| write_npz_signals(p, &small_set()).unwrap()),
            written("t.npz", |p| {
                write_npz(p, &[("x", &[1.0, 2.0, 3.0][..]), ("fs", &[10.0][..])]).unwrap()
            }),
        ];
        run("npz", "npz", seeds, |p, _| {
            let _ = read_npz(p);
            outcome(read_signals(p, None), p)
        });
    }

    #[test]
    fn tdms_reader() {
        use super::tdms::{FILES, META_RAW, index, one_channel, segment};
        let mut seeds: Vec<Vec<u8>> = FILES
            .iter()
            .map(|f| std::fs::read(epicycle_testkit::measured::tdms_dir().join(f)).unwrap())
            .collect();
        let raw: Vec<u8> = (0..16u8).collect();
        seeds.push(segment(
            META_RAW | (1 << 5),
            &one_channel(&index(3, 2)),
            &raw,
        ));
        run("tdms", "tdms", seeds, |p, b| {
            let _ = epicycle_io::parse_tdms(p, b);
            outcome(read_signals(p, Some(1000.0)), p)
        });
    }

    /// Found while writing the harness: a string array of width 0 needs no data, so its
    /// shape alone made `parse_npy_strings` allocate one `String` per declared entry
    /// (2^40 of them: an abort, not an error).
    #[test]
    fn a_huge_string_array_of_width_0_is_refused() {
        let mut npy = b"\x93NUMPY\x01\x00".to_vec();
        let h = "{'descr': '<U0', 'fortran_order': False, 'shape': (1099511627776,), }\n";
        npy.extend((h.len() as u16).to_le_bytes());
        npy.extend(h.as_bytes());
        let (r, peak) = measured(|| parse_npy_strings(Path::new("w0.npz"), "channels", &npy));
        let m = r.unwrap_err().to_string();
        assert!(m.contains("w0.npz") && m.contains("channels"), "{m}");
        assert!(peak <= LIMIT, "{peak} bytes");
    }

    /// Found by the harness (seed 222, 60 000 inputs): an npz member whose header
    /// claims nearly the reading limit was reserved in full, on top of the archive,
    /// however few bytes it held: a 300-byte file reserved 64 MiB.
    #[test]
    fn an_npz_member_claiming_a_large_size_reserves_only_what_it_can_hold() {
        let p = tmp("liar.npz");
        write_npz_raw(&p, &[("x", npy_bytes(&[3], &[1.0, 2.0, 3.0]))]);
        let good = std::fs::read(&*p).unwrap();
        for claim in [LIMIT as u32 - 100, (LIMIT / 2) as u32] {
            let mut b = good.clone();
            // the uncompressed size: local header at 22, central directory entry at 24
            b[22..26].copy_from_slice(&claim.to_le_bytes());
            let cd = b.windows(4).position(|w| w == b"PK\x01\x02").unwrap();
            b[cd + 24..cd + 28].copy_from_slice(&claim.to_le_bytes());
            std::fs::write(&*p, &b).unwrap();
            let (r, peak) = measured(|| read_npz(&p));
            let m = r.unwrap_err().to_string();
            assert!(m.contains("liar.npz"), "{m}");
            assert!(
                peak < 1 << 20,
                "{claim}: {peak} bytes held for a {}-byte file",
                b.len()
            );
        }
    }

    /// Found by review after the npz case above: a MAT `miCOMPRESSED` element whose
    /// inner tag claims half the reading limit was reserved in full, however little its
    /// zlib stream held.
    #[test]
    fn a_compressed_mat_element_claiming_a_large_size_reserves_only_what_it_can_hold() {
        let mut inner = 14u32.to_le_bytes().to_vec();
        inner.extend(((LIMIT / 2) as u32).to_le_bytes());
        let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::fast());
        z.write_all(&inner).unwrap();
        let z = z.finish().unwrap();
        let f = mat_compressed(&z);
        let (r, peak) = measured(|| parse_mat(Path::new("liar.mat"), &f));
        let m = r.unwrap_err().to_string();
        assert!(m.contains("liar.mat"), "{m}");
        assert!(
            peak < 1 << 20,
            "{peak} bytes held for a {}-byte file",
            f.len()
        );
    }
}

/// The TDMS reader against what nptdms reads from the files of `test-data/tdms`
/// (`expected.json`, written by its `make.py`), and hand-built damaged files.
mod tdms {
    use super::tmp;
    use epicycle_io::{
        IoError, TdmsFile, TdmsValue as Value, read_signals, read_signals_for, with_max_bytes,
    };
    use epicycle_testkit::measured::tdms_dir;
    use serde_json::Value as Json;
    use std::path::Path;

    pub(crate) const FILES: [&str; 3] = ["contiguous.tdms", "interleaved.tdms", "big_endian.tdms"];

    fn expected() -> Json {
        let text = std::fs::read_to_string(tdms_dir().join("expected.json")).unwrap();
        serde_json::from_str(&text).unwrap()
    }

    /// A float of `expected.json`: its decimal text (Rust's parsing is correctly rounded),
    /// or an integer.
    fn float(v: &Json) -> Option<f64> {
        match v {
            Json::String(s) => s.parse().ok(),
            v => v
                .as_i64()
                .map(|i| i as f64)
                .or(v.as_u64().map(|u| u as f64)),
        }
    }

    /// `ours` is the value nptdms read (`[kind, value]` of `expected.json`), exactly:
    /// integers compared as integers (so u64 above 2^53 too), floats bit for bit.
    fn same_value(ours: &Value, theirs: &Json) -> bool {
        let (kind, v) = (theirs[0].as_str().unwrap(), &theirs[1]);
        let int = |x: i128| match kind {
            "int" => v.as_i64().map(i128::from).or(v.as_u64().map(i128::from)) == Some(x),
            _ => false,
        };
        match ours {
            Value::I8(x) => int((*x).into()),
            Value::I16(x) => int((*x).into()),
            Value::I32(x) => int((*x).into()),
            Value::I64(x) => int((*x).into()),
            Value::U8(x) => int((*x).into()),
            Value::U16(x) => int((*x).into()),
            Value::U32(x) => int((*x).into()),
            Value::U64(x) => int((*x).into()),
            Value::F32(x) => kind == "float" && float(v) == Some(f64::from(*x)),
            Value::F64(x) => kind == "float" && float(v) == Some(*x),
            Value::String(s) => kind == "str" && v.as_str() == Some(s),
            Value::Bool(b) => kind == "bool" && v.as_bool() == Some(*b),
            Value::Time(t) => {
                kind == "time"
                    && v[0].as_i64() == Some(t.seconds)
                    && v[1].as_u64() == Some(t.fraction)
            }
        }
    }

    /// `[[name, kind, value], ...]` of `expected.json`: the same names in the same order,
    /// the same values.
    fn same_properties(what: &str, ours: &[(String, Value)], theirs: &Json) {
        let theirs = theirs.as_array().unwrap();
        let names: Vec<&str> = ours.iter().map(|(n, _)| n.as_str()).collect();
        let want: Vec<&str> = theirs.iter().map(|p| p[0].as_str().unwrap()).collect();
        assert_eq!(names, want, "{what}: property names");
        for ((n, v), t) in ours.iter().zip(theirs) {
            let t = Json::Array(t.as_array().unwrap()[1..].to_vec());
            assert!(same_value(v, &t), "{what}: `{n}` = {v:?}, nptdms {t}");
        }
    }

    /// The entry called `name` of a list of `{"name": ...}` objects.
    fn named<'a>(list: &'a Json, name: &str) -> &'a Json {
        let found = list.as_array().unwrap().iter().find(|x| x["name"] == name);
        found.unwrap_or_else(|| panic!("no `{name}` in expected.json"))
    }

    fn names(list: &Json) -> Vec<String> {
        let names = list.as_array().unwrap().iter();
        names
            .map(|x| x["name"].as_str().unwrap().to_string())
            .collect()
    }

    fn same_file(name: &str, ours: &TdmsFile, theirs: &Json) {
        same_properties(name, &ours.properties, &theirs["properties"]);
        let groups = &theirs["groups"];
        let ours_g: Vec<String> = ours.groups.iter().map(|g| g.name.clone()).collect();
        assert_eq!(ours_g, names(groups), "{name}");
        for g in &ours.groups {
            let t = &named(groups, &g.name)["properties"];
            same_properties(&format!("{name} {}", g.name), &g.properties, t);
        }
        let channels = &theirs["channels"];
        let ours_c: Vec<String> = ours.channels.iter().map(|c| c.full_name()).collect();
        assert_eq!(ours_c, names(channels), "{name}");
        for c in &ours.channels {
            let what = format!("{name} {}", c.full_name());
            let t = named(channels, &c.full_name());
            same_properties(&what, &c.properties, &t["properties"]);
            let data = t["data"].as_array().unwrap();
            if t["dtype"] == "object" {
                // strings: skipped over, not read
                assert_eq!(
                    c.data_type,
                    Some(epicycle_io::TdmsDataType::String),
                    "{what}"
                );
                assert!(c.data.is_empty(), "{what}");
                continue;
            }
            let want: Vec<f64> = data.iter().map(|v| float(v).unwrap()).collect();
            assert_eq!(c.data.len(), want.len(), "{what}: length");
            for (i, (a, b)) in c.data.iter().zip(&want).enumerate() {
                assert_eq!(
                    a.to_bits(),
                    b.to_bits(),
                    "{what}: value {i}: {a} vs nptdms {b}"
                );
            }
        }
    }

    /// Every property of the file, groups and channels and every value of every channel
    /// of the three files is what nptdms reads (contiguous data over two segments written
    /// by nptdms; interleaved data with incremental metadata over three segments, and
    /// big-endian data with two chunks in a segment and a channel dropped, built by hand).
    #[test]
    fn every_channel_and_property_is_what_nptdms_reads() {
        let e = expected();
        for f in FILES {
            let ours = epicycle_io::read_tdms(&tdms_dir().join(f)).unwrap();
            same_file(f, &ours, &e[f]);
        }
        // the numbers checked, so that an empty expected.json cannot pass
        let ch = |f: &str, c: &str| named(&e[f]["channels"], c)["data"].clone();
        assert_eq!(
            ch("contiguous.tdms", "accel/x").as_array().unwrap().len(),
            500
        );
        assert_eq!(ch("interleaved.tdms", "rig/c")[19], 41000);
        assert_eq!(ch("big_endian.tdms", "be/r")[0], 4_000_000_000u64);
        let props = |f: &str| e[f]["properties"].as_array().unwrap().len();
        assert_eq!(
            (props("contiguous.tdms"), props("big_endian.tdms")),
            (10, 10)
        );
    }

    #[test]
    fn a_signal_set_names_group_and_channel_and_keeps_the_common_rate() {
        let p = tdms_dir().join("contiguous.tdms");
        let set = read_signals(&p, None).unwrap();
        // 51.2 kHz: 9 channels; motor/speed (100 Hz) and the string channel are left out
        assert_eq!(set.fs_hz, 51_200.0);
        assert_eq!(
            set.names(),
            [
                "accel/x",
                "accel/y",
                "motor/i_a",
                "types/i8",
                "types/u8",
                "types/u16",
                "types/u32",
                "types/i64",
                "types/u64"
            ]
        );
        assert_eq!(set.get("accel/x").unwrap().unit, "m/s^2");
        assert_eq!(set.get("motor/i_a").unwrap().unit, "A");
        assert_eq!(set.get("types/u8").unwrap().unit, "");
        assert_eq!(set.channel(None, &p).unwrap().name, "accel/x");
        assert_eq!(set.get("motor/i_a").unwrap().samples.len(), 500);
        // properties as scalars: file, group (changed in segment 2), channel (added there)
        assert_eq!(set.scalar("run"), Some(7.0));
        assert_eq!(set.scalar("ok"), Some(1.0));
        assert_eq!(set.scalar("motor/pole_pairs"), Some(3.0));
        assert_eq!(set.scalar("accel/x/calibrated"), Some(1.0));
        assert_eq!(set.scalar("motor/speed/wf_increment"), Some(0.01));
        // 2024-05-06T07:08:09.5 UTC
        assert_eq!(set.scalar("started"), Some(1_714_979_289.5));
        assert_eq!(set.scalar("title"), None);

        // the channel asked for sets the rate
        let s = read_signals_for(&p, None, Some("motor/speed")).unwrap();
        assert_eq!(
            (s.fs_hz, s.names()),
            (100.0, vec!["motor/speed".to_string()])
        );
        assert_eq!(s.get("motor/speed").unwrap().samples[39], 1617.0);
        // and so does a given rate
        assert_eq!(
            read_signals(&p, Some(100.0)).unwrap().names(),
            ["motor/speed"]
        );
        let big = read_signals(&tdms_dir().join("big_endian.tdms"), None).unwrap();
        assert_eq!(
            (big.fs_hz, big.get("be/p").unwrap().unit.as_str()),
            (2.0, "Pa")
        );
    }

    #[test]
    fn rate_and_channel_errors_say_what_is_wrong() {
        let p = tdms_dir().join("contiguous.tdms");
        let msg = |r: epicycle_io::Result<epicycle_io::SignalSet>| r.unwrap_err().to_string();
        let m = msg(read_signals_for(&p, Some(51_200.0), Some("motor/speed")));
        assert!(
            m.contains("motor/speed") && m.contains("100 Hz") && m.contains("51200"),
            "{m}"
        );
        let m = msg(read_signals(&p, Some(1234.0)));
        assert!(m.contains("51200 Hz") && m.contains("100 Hz"), "{m}");
        let r = read_signals_for(&p, None, Some("notes/label"));
        assert!(matches!(r, Err(IoError::Unsupported { .. })), "{r:?}");
        let m = msg(read_signals_for(&p, None, Some("x")));
        assert!(m.contains("accel/x") && m.contains("motor/speed"), "{m}");
    }

    /// A little-endian segment: the ToC, the metadata and the raw data.
    pub(crate) fn segment(toc: u32, meta: &[u8], raw: &[u8]) -> Vec<u8> {
        let mut s = b"TDSm".to_vec();
        s.extend(toc.to_le_bytes());
        s.extend(4713u32.to_le_bytes());
        s.extend(((meta.len() + raw.len()) as u64).to_le_bytes());
        s.extend((meta.len() as u64).to_le_bytes());
        s.extend(meta);
        s.extend(raw);
        s
    }

    fn string(s: &str) -> Vec<u8> {
        let mut b = (s.len() as u32).to_le_bytes().to_vec();
        b.extend(s.as_bytes());
        b
    }

    /// Metadata of one channel `/'g'/'c'` with raw data index `index` (the bytes after
    /// the object path) and no properties.
    pub(crate) fn one_channel(index: &[u8]) -> Vec<u8> {
        let mut m = 1u32.to_le_bytes().to_vec();
        m.extend(string("/'g'/'c'"));
        m.extend(index);
        m.extend(0u32.to_le_bytes());
        m
    }

    /// A raw data index of `n` values of type code `code`.
    pub(crate) fn index(code: u32, n: u64) -> Vec<u8> {
        let mut i = 20u32.to_le_bytes().to_vec();
        i.extend(code.to_le_bytes());
        i.extend(1u32.to_le_bytes());
        i.extend(n.to_le_bytes());
        i
    }

    pub(crate) const META_RAW: u32 = (1 << 1) | (1 << 2) | (1 << 3);

    fn parse(name: &str, b: &[u8]) -> epicycle_io::Result<TdmsFile> {
        epicycle_io::parse_tdms(Path::new(name), b)
    }

    /// What LabVIEW leaves when it stops while writing: the last segment's next-segment
    /// offset is all ones; the segment runs to the end and its partial chunk is dropped.
    #[test]
    fn an_unfinished_last_segment_keeps_its_whole_chunks() {
        let raw: Vec<u8> = [1.0f64, 2.0, 3.0, 4.0, 5.0]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let mut b = segment(META_RAW, &one_channel(&index(10, 2)), &raw);
        b[12..20].copy_from_slice(&u64::MAX.to_le_bytes());
        let f = parse("stopped.tdms", &b).unwrap();
        assert_eq!(f.channels[0].data, [1.0, 2.0, 3.0, 4.0]);
        // interleaved: chunks of 2 rows of (a, b); 2.5 rows present keep the first 2
        let mut m = 2u32.to_le_bytes().to_vec();
        for name in ["/'g'/'a'", "/'g'/'b'"] {
            m.extend(string(name));
            m.extend(index(3, 2));
            m.extend(0u32.to_le_bytes());
        }
        let raw: Vec<u8> = [1i32, -1, 2, -2, 3]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let mut b = segment(META_RAW | (1 << 5), &m, &raw);
        b[12..20].copy_from_slice(&u64::MAX.to_le_bytes());
        let f = parse("stopped.tdms", &b).unwrap();
        assert_eq!(
            (&f.channels[0].data[..], &f.channels[1].data[..]),
            (&[1.0, 2.0][..], &[-1.0, -2.0][..])
        );
    }

    /// Damaged files are errors naming the file and the byte offset; DAQmx data is
    /// refused by name.
    #[test]
    fn damaged_and_unsupported_files_are_typed_errors() {
        let raw: Vec<u8> = [1.0f64, 2.0].iter().flat_map(|v| v.to_le_bytes()).collect();
        let good = segment(META_RAW, &one_channel(&index(10, 2)), &raw);
        assert_eq!(
            parse("good.tdms", &good).unwrap().channels[0].data,
            [1.0, 2.0]
        );
        let format = |b: &[u8], says: &str| {
            let r = parse("bad.tdms", b);
            let m = r.as_ref().map(|_| ()).unwrap_err().to_string();
            assert!(matches!(r, Err(IoError::Format { .. })), "{m}");
            assert!(
                m.contains("bad.tdms") && m.contains("at byte") && m.contains(says),
                "{m}"
            );
        };
        let unsupported = |b: &[u8], says: &str| {
            let r = parse("bad.tdms", b);
            let m = r.as_ref().map(|_| ()).unwrap_err().to_string();
            assert!(matches!(r, Err(IoError::Unsupported { .. })), "{m}");
            assert!(m.contains("bad.tdms") && m.contains(says), "{m}");
        };
        format(&good[..20], "truncated segment lead-in");
        let mut b = good.clone();
        b[3] = b'h';
        format(&b, "TDSh");
        // the next segment past the end
        format(&good[..good.len() - 1], "past the end");
        // metadata announcing two objects and holding one
        let mut m = one_channel(&index(10, 2));
        m[0] = 2;
        let meta_end = 28 + m.len();
        format(
            &segment(META_RAW, &m, &raw),
            &format!("at byte {meta_end}: object path"),
        );
        // a raw data index "same as before" with none before
        format(
            &segment(META_RAW, &one_channel(&0u32.to_le_bytes()), &raw),
            "same as before",
        );
        // raw data that is not a whole number of chunks
        format(
            &segment(META_RAW, &one_channel(&index(10, 3)), &raw[..12]),
            "whole number",
        );
        // counts far beyond the bytes present: an error, no allocation
        let mut m = u32::MAX.to_le_bytes().to_vec();
        m.extend(string("/"));
        format(&segment(META_RAW, &m, &[]), "at byte 37: raw data index");
        format(
            &segment(META_RAW, &one_channel(&index(10, u64::MAX)), &raw),
            "overflow",
        );
        unsupported(
            &segment(META_RAW, &one_channel(&0x6912_0000u32.to_le_bytes()), &raw),
            "DAQmx",
        );
        unsupported(
            &segment(META_RAW, &one_channel(&0x6913_0000u32.to_le_bytes()), &raw),
            "DAQmx",
        );
        unsupported(
            &segment(META_RAW | (1 << 7), &one_channel(&index(10, 2)), &raw),
            "DAQmx",
        );
        unsupported(
            &segment(META_RAW, &one_channel(&index(0xFFFF_FFFF, 2)), &raw),
            "DAQmx",
        );
        unsupported(
            &segment(META_RAW, &one_channel(&index(0x10_000D, 1)), &raw),
            "complex",
        );
        let mut b = good.clone();
        b[8..12].copy_from_slice(&4711u32.to_le_bytes());
        unsupported(&b, "version 4711");
        // interleaved channels of different lengths
        let mut m = 2u32.to_le_bytes().to_vec();
        for (name, n) in [("/'g'/'a'", 1u64), ("/'g'/'b'", 3)] {
            m.extend(string(name));
            m.extend(index(10, n));
            m.extend(0u32.to_le_bytes());
        }
        let raw4: Vec<u8> = [0.0f64; 4].iter().flat_map(|v| v.to_le_bytes()).collect();
        unsupported(
            &segment(META_RAW | (1 << 5), &m, &raw4),
            "different lengths",
        );
    }

    /// The reading limit applies to the samples as f64: 1 byte per u8 value on disk is
    /// 8 bytes in memory.
    #[test]
    fn samples_beyond_the_reading_limit_are_refused() {
        let b = segment(META_RAW, &one_channel(&index(5, 4096)), &[7u8; 4096]);
        let p = tmp("u8.tdms");
        std::fs::write(&*p, &b).unwrap();
        let r = with_max_bytes(8 * 4096 - 1, || read_signals(&p, Some(1.0)));
        assert!(matches!(r, Err(IoError::TooLarge { .. })), "{r:?}");
        let r = with_max_bytes(8 * 4096 + 8192, || read_signals(&p, Some(1.0)));
        assert_eq!(r.unwrap().signals[0].samples.len(), 4096);
    }
}

/// Damage a format can detect is detected: every checksum the format defines is checked,
/// every length against the file, and a rate derived from the file against its physical
/// range; what a damaged file would have read as is never returned.
mod integrity {
    use super::tdms::{META_RAW, index, one_channel, segment};
    use super::tmp;
    use epicycle_io::{
        IoError, Signal, SignalSet, npy_bytes, parse_csv, read_signals, write_mat_signals,
        write_npz_signals,
    };
    use std::io::Write;
    use std::path::Path;

    /// One channel `x` of 64 samples of a unit sine and a rate.
    fn sine_set() -> SignalSet {
        let fs = 1024.0;
        SignalSet {
            fs_hz: fs,
            signals: vec![Signal {
                name: "x".into(),
                unit: "V".into(),
                fs_hz: fs,
                samples: (0..64)
                    .map(|i| (std::f64::consts::TAU * 50.0 * i as f64 / fs).sin())
                    .collect(),
            }],
            scalars: vec![],
        }
    }

    /// The offset and length of the data of the zip member `name` in `zip` (its local
    /// header gives both, as the writers here fill it in; the compressed size in the
    /// zip64 extra field when the header's is 0xFFFFFFFF).
    fn member_data(zip: &[u8], name: &str) -> (usize, usize) {
        let mut at = 0;
        while let Some(i) = zip[at..].windows(4).position(|w| w == b"PK\x03\x04") {
            let h = at + i;
            let u16_at = |o: usize| u16::from_le_bytes([zip[o], zip[o + 1]]) as usize;
            let mut size = u32::from_le_bytes(zip[h + 18..h + 22].try_into().unwrap()) as usize;
            let (n, m) = (u16_at(h + 26), u16_at(h + 28));
            if size == u32::MAX as usize {
                // zip64 extra field (id 1): uncompressed, then compressed size
                let x = h + 30 + n;
                assert_eq!(u16_at(x), 1, "zip64 extra field first");
                size = u64::from_le_bytes(zip[x + 12..x + 20].try_into().unwrap()) as usize;
            }
            if &zip[h + 30..h + 30 + n] == name.as_bytes() {
                return (h + 30 + n + m, size);
            }
            at = h + 4;
        }
        panic!("no member {name}");
    }

    /// Every byte of the member `x.npy` changed in turn: each file is an error, never
    /// other values. `checksum`: each error is the CRC-32 one (a stored member's data
    /// reach the check unchanged; a deflated member's may already fail to inflate, and
    /// the unused bits after the end of its last block change nothing).
    fn every_flip_is_refused(file: &[u8], checksum: bool) {
        let (data, len) = member_data(file, "x.npy");
        let p = tmp("damaged.npz");
        let mut crc_errors = 0;
        let mut unchanged = 0;
        for i in data..data + len {
            let mut b = file.to_vec();
            b[i] ^= 0x40;
            std::fs::write(&*p, &b).unwrap();
            let e = match read_signals(&p, None) {
                Ok(set) => {
                    let x = &set.signals[0].samples;
                    let rms = (x.iter().map(|v| v * v).sum::<f64>() / 64.0).sqrt();
                    assert!(
                        x == &sine_set().signals[0].samples,
                        "byte {i} changed: read as good, rms {rms}"
                    );
                    unchanged += 1;
                    continue;
                }
                Err(e) => e,
            };
            let m = e.to_string();
            assert!(m.contains("damaged.npz"), "{m}");
            if let IoError::Checksum { member, kind, .. } = &e {
                assert!(member.contains("x.npy") && *kind == "CRC-32", "{m}");
                assert!(m.contains("does not match") && m.contains("damaged"), "{m}");
                crc_errors += 1;
            } else {
                assert!(!checksum, "byte {i}: {m}");
            }
        }
        assert!(crc_errors > 0 && unchanged <= 1, "{crc_errors} {unchanged}");
    }

    #[test]
    fn npz_members_whose_crc_32_does_not_match_are_refused() {
        // stored, as numpy.savez and this crate write
        let p = tmp("good.npz");
        write_npz_signals(&p, &sine_set()).unwrap();
        let stored = std::fs::read(&*p).unwrap();
        assert_eq!(
            read_signals(&p, None).unwrap().signals[0],
            sine_set().signals[0]
        );
        every_flip_is_refused(&stored, true);
        // deflated, as numpy.savez_compressed writes
        let mut zw = zip::ZipWriter::new(std::fs::File::create(&*p).unwrap());
        let opt = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated);
        zw.start_file("x.npy", opt).unwrap();
        zw.write_all(&npy_bytes(&[64], &sine_set().signals[0].samples))
            .unwrap();
        zw.start_file("fs_hz.npy", opt).unwrap();
        zw.write_all(&npy_bytes(&[], &[1024.0])).unwrap();
        zw.finish().unwrap();
        let deflated = std::fs::read(&*p).unwrap();
        assert_eq!(
            read_signals(&p, None).unwrap().signals[0].samples,
            sine_set().signals[0].samples
        );
        every_flip_is_refused(&deflated, false);
    }

    /// A MAT file whose elements are each compressed, and the offset and length of the
    /// zlib stream of its first element (the channel `x`).
    fn compressed_mat() -> (Vec<u8>, usize, usize) {
        let p = tmp("plain.mat");
        write_mat_signals(&p, &sine_set()).unwrap();
        let b = super::fuzz::compressed_mat(&std::fs::read(&*p).unwrap());
        assert_eq!(u32::from_le_bytes(b[128..132].try_into().unwrap()), 15);
        let n = u32::from_le_bytes(b[132..136].try_into().unwrap()) as usize;
        (b, 136, n)
    }

    #[test]
    fn a_damaged_or_truncated_compressed_mat_element_is_refused() {
        let (good, z, n) = compressed_mat();
        let p = tmp("damaged.mat");
        std::fs::write(&*p, &good).unwrap();
        let set = read_signals(&p, None).unwrap();
        assert_eq!(set.signals[0].samples, sine_set().signals[0].samples);
        let refused = |b: &[u8], what: &str| {
            std::fs::write(&*p, b).unwrap();
            match read_signals(&p, None) {
                Ok(s) => panic!(
                    "{what}: read as good, {} samples",
                    s.signals[0].samples.len()
                ),
                Err(e) => {
                    assert!(e.to_string().contains("damaged.mat"), "{what}: {e}");
                    e
                }
            }
        };
        // every byte of the stream changed in turn, the Adler-32 trailer included
        let mut adler_errors = 0;
        for i in z..z + n {
            let mut b = good.clone();
            b[i] ^= 0x10;
            let e = refused(&b, &format!("byte {i} changed"));
            if let IoError::Checksum { kind, member, .. } = &e {
                assert_eq!(*kind, "Adler-32");
                assert!(member.contains("byte 128"), "{e}");
                adler_errors += 1;
            }
        }
        // the trailer's own four bytes can only be caught by the checksum
        assert!(adler_errors >= 4, "{adler_errors}");
        // the stream cut short by 1 to 8 bytes, the element's size saying so
        for cut in 1..=8 {
            let mut b = good[..z + n - cut].to_vec();
            b[132..136].copy_from_slice(&((n - cut) as u32).to_le_bytes());
            b.extend(vec![0u8; cut.div_ceil(8) * 8 - cut]);
            b.extend(&good[z + n..]);
            refused(&b, &format!("{cut} bytes cut"));
        }
    }

    /// The same channels with the same values, bit for bit (NaN included).
    fn same(a: &[(String, Vec<f64>)], b: &[(String, Vec<f64>)]) -> bool {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        a.len() == b.len()
            && a.iter()
                .zip(b)
                .all(|((n, x), (m, y))| n == m && bits(x) == bits(y))
    }

    /// The ToC of every segment of the three TDMS files with each of its 32 bits
    /// flipped in turn: the file is refused, or its channels hold the values of the file
    /// undamaged, but for the flips that make another valid file (listed), read as
    /// nptdms 1.14 reads them. A cleared kTocRawData left the segment's raw data unread
    /// (fewer values; nptdms reads them), and an undefined bit was ignored.
    #[test]
    fn tdms_table_of_contents_flags_that_disagree_with_the_file_are_refused() {
        let dir = epicycle_testkit::measured::tdms_dir();
        for f in super::tdms::FILES {
            let good = std::fs::read(dir.join(f)).unwrap();
            let values = |t: &epicycle_io::TdmsFile| -> Vec<(String, Vec<f64>)> {
                let c = t.channels.iter();
                c.map(|c| (c.full_name(), c.data.clone())).collect()
            };
            let want = epicycle_io::parse_tdms(Path::new(f), &good).unwrap();
            let mut seg = 0;
            let mut k = 0;
            while seg + 28 <= good.len() {
                let toc = u32::from_le_bytes(good[seg + 4..seg + 8].try_into().unwrap());
                let big = toc & (1 << 6) != 0;
                let mut next = [0u8; 8];
                next.copy_from_slice(&good[seg + 12..seg + 20]);
                let next = if big {
                    u64::from_be_bytes(next)
                } else {
                    u64::from_le_bytes(next)
                };
                for bit in 0..32 {
                    let mut b = good.clone();
                    b[seg + 4..seg + 8].copy_from_slice(&(toc ^ (1 << bit)).to_le_bytes());
                    let what = format!("{f} segment {k} bit {bit}");
                    let Ok(ours) = epicycle_io::parse_tdms(Path::new(f), &b) else {
                        continue;
                    };
                    let lengths: Vec<(String, usize)> = ours
                        .channels
                        .iter()
                        .map(|c| (c.full_name(), c.data.len()))
                        .collect();
                    match (f, k, bit) {
                        // kTocInterleavedData: the same bytes in the other layout, as
                        // valid a file as the first (nptdms reads the same values)
                        (_, _, 5) => {
                            let want: Vec<_> = want
                                .channels
                                .iter()
                                .map(|c| (c.full_name(), c.data.len()))
                                .collect();
                            assert_eq!(lengths, want, "{what}");
                        }
                        // kTocNewObjList in the second segment: `be/p`, no longer
                        // listed, leaves its bytes to `be/r`, 4 chunks of one u32
                        // instead of one of two; as nptdms reads it
                        ("big_endian.tdms", 1, 2) => {
                            let be_r = ours.channel("be", "r").unwrap();
                            assert_eq!(be_r.data.len(), 8, "{what}");
                        }
                        // the same values (a segment's metadata skipped may leave out
                        // a property it set)
                        _ => assert!(
                            same(&values(&ours), &values(&want)),
                            "{what}: read, and differently"
                        ),
                    }
                }
                seg += 28 + next as usize;
                k += 1;
            }
            assert!(k >= 2, "{f}: {k} segments");
        }
    }

    #[test]
    fn tdms_lead_in_flags_without_their_data_are_refused() {
        let raw: Vec<u8> = [1.0f64, 2.0].iter().flat_map(|v| v.to_le_bytes()).collect();
        let format = |b: &[u8], says: &str| {
            let r = epicycle_io::parse_tdms(Path::new("bad.tdms"), b);
            let m = r.as_ref().map(|_| ()).unwrap_err().to_string();
            assert!(matches!(r, Err(IoError::Format { .. })), "{m}");
            assert!(m.contains("bad.tdms") && m.contains(says), "{m}");
        };
        let meta = one_channel(&index(10, 2));
        // raw data bytes without kTocRawData
        format(&segment(META_RAW & !(1 << 3), &meta, &raw), "kTocRawData");
        // a ToC bit TDMS does not define
        format(
            &segment(META_RAW | (1 << 4), &meta, &raw),
            "does not define",
        );
        format(
            &segment(META_RAW | (1 << 20), &meta, &raw),
            "does not define",
        );
        // a first segment without metadata: nothing describes its bytes
        format(&segment(1 << 3, &[], &raw), "kTocMetaData");
        format(&segment(0, &[], &[]), "kTocMetaData");
    }

    #[test]
    fn a_csv_time_column_must_be_finite_and_increase() {
        let r = |t: &str| parse_csv(Path::new("t.csv"), t.as_bytes(), &Default::default());
        let refused = |t: &str, line: usize, says: &str| {
            let m = r(t).unwrap_err().to_string();
            assert!(
                m.contains("t.csv") && m.contains(&format!("line {line}")) && m.contains(says),
                "{m}"
            );
        };
        refused("time,x\n0,1\n0.001,2\nnan,3\n0.003,4\n", 4, "not a finite");
        refused("time,x\nNaN,1\n0.001,2\n0.002,3\n", 2, "not a finite");
        refused("time,x\n0,1\n0.001,2\n0.002,3\ninf,4\n", 5, "not a finite");
        refused(
            "time,x\n0,1\n0.001,2\n0.001,3\n0.003,4\n",
            4,
            "does not come after",
        );
        refused(
            "time,x\n0.003,1\n0.002,2\n0.001,3\n",
            3,
            "does not come after",
        );
        assert_eq!(r("time,x\n0,1\n0.001,2\n0.002,3\n").unwrap().fs_hz, 1000.0);
    }

    /// A last row cut short, with or without its newline, is an error naming its line.
    #[test]
    fn a_csv_cut_inside_its_last_row_is_refused() {
        let head = "time,x,y\n0.000,0,1\n0.001,0.5,2\n0.002,1,3\n";
        for (last, says) in [
            ("0.0123,0.5", "2 fields, the header has 3"),
            ("0.0123,0.5\n", "2 fields, the header has 3"),
            ("0.003,1.5,1.23e", "`1.23e`"),
            ("0.003,1.23e", "2 fields"),
            ("0.003,1.5,-", "`-`"),
            ("0.003,1.5,", "`` in column `y`"),
        ] {
            let t = format!("{head}{last}");
            let m = parse_csv(Path::new("cut.csv"), t.as_bytes(), &Default::default())
                .unwrap_err()
                .to_string();
            assert!(
                m.contains("cut.csv") && m.contains("line 5") && m.contains(says),
                "{last}: {m}"
            );
        }
    }

    /// Rates a file implies outside 1 mHz .. 1 GHz are refused by every reader that takes
    /// a rate from the file, naming the file and the rate.
    #[test]
    fn a_rate_outside_the_physical_range_is_refused() {
        let refused = |r: epicycle_io::Result<SignalSet>, file: &str, rate: &str| {
            let e = r.unwrap_err();
            let m = e.to_string();
            assert!(matches!(e, IoError::SamplingRate { .. }), "{m}");
            assert!(
                m.contains(file) && m.contains(rate) && m.contains("physical range"),
                "{m}"
            );
        };
        let r = |t: &str| parse_csv(Path::new("r.csv"), t.as_bytes(), &Default::default());
        let rows = |step: &str| {
            let mut t = "time,x\n".to_string();
            for i in 0..5 {
                t.push_str(&format!("{i}{step},{i}\n"));
            }
            t
        };
        refused(r(&rows("e-300")), "r.csv", "1e300 Hz");
        refused(r(&rows("e300")), "r.csv", "1e-300 Hz");
        assert_eq!(r(&rows("e-3")).unwrap().fs_hz, 1000.0);

        let uff = |dx: &str| {
            let head = super::honest::UFF_HEAD.replace("1.52588E-05", dx);
            format!("{head} 1.00000E+00 2.00000E+00 3.00000E+00 4.00000E+00 5.00000E+00\n    -1\n")
        };
        let p = tmp("r.uff");
        for (dx, rate) in [("1.00000-300", "1e300 Hz"), ("1.00000+300", "1e-300 Hz")] {
            std::fs::write(&*p, uff(dx)).unwrap();
            refused(read_signals(&p, None), "r.uff", rate);
        }
        std::fs::write(&*p, uff("1.52588E-05")).unwrap();
        assert_eq!(read_signals(&p, None).unwrap().fs_hz, 65536.0);

        let mut set = sine_set();
        let p = tmp("r.npz");
        let m = tmp("r.mat");
        for fs in [1e300, 1e-300] {
            set.fs_hz = fs;
            write_npz_signals(&p, &set).unwrap();
            refused(read_signals(&p, None), "r.npz", &format!("{fs:e} Hz"));
            write_mat_signals(&m, &set).unwrap();
            refused(read_signals(&m, None), "r.mat", &format!("{fs:e} Hz"));
            // a rate given in place of the file's is used
            assert_eq!(read_signals(&p, Some(10.0)).unwrap().fs_hz, 10.0);
            assert_eq!(read_signals(&m, Some(10.0)).unwrap().fs_hz, 10.0);
        }

        // a TDMS channel's wf_increment
        let tdms_with = |inc: f64| {
            let mut meta = 1u32.to_le_bytes().to_vec();
            let name = "/'g'/'c'";
            meta.extend((name.len() as u32).to_le_bytes());
            meta.extend(name.as_bytes());
            meta.extend(index(10, 2));
            meta.extend(1u32.to_le_bytes());
            let prop = "wf_increment";
            meta.extend((prop.len() as u32).to_le_bytes());
            meta.extend(prop.as_bytes());
            meta.extend(10u32.to_le_bytes());
            meta.extend(inc.to_le_bytes());
            let raw: Vec<u8> = [1.0f64, 2.0].iter().flat_map(|v| v.to_le_bytes()).collect();
            segment(META_RAW, &meta, &raw)
        };
        let p = tmp("r.tdms");
        for (inc, rate) in [(1e-300, "1e300 Hz"), (1e300, "1e-300 Hz")] {
            std::fs::write(&*p, tdms_with(inc)).unwrap();
            refused(read_signals(&p, None), "r.tdms", rate);
        }
        std::fs::write(&*p, tdms_with(1e-3)).unwrap();
        assert_eq!(read_signals(&p, None).unwrap().fs_hz, 1000.0);
    }
}
