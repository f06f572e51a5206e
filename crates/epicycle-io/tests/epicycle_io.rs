//! Integration tests of the readers and writers: the real measured files of
//! `shared/data/measured` and round trips (with numpy / scipy when available).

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

mod measured {
    use super::measured_dir;
    use epicycle_io::{mat, read_signals, uff};

    #[test]
    fn uff58_ascii_79292_samples_at_65536_hz() {
        let s = uff::read_uff58(&measured_dir().join("uff58_ascii_65536hz.uff")).unwrap();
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
        let a = uff::read_uff58(&dir.join("uff58_ascii_65536hz.uff")).unwrap();
        let b = uff::read_uff58(&dir.join("uff58b_binary_65536hz.uff")).unwrap();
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
        let s = uff::read_uff58(&measured_dir().join("uff58_catman_short.uff")).unwrap();
        assert_eq!(s.fs_hz, 20_000.0);
        let c = &s.signals[0];
        assert_eq!(c.samples.len(), 13);
        assert_eq!(c.samples[12], -5.84096);
        assert_eq!(c.unit, "m/s²");
    }

    #[test]
    fn cwru_130_variables() {
        let p = measured_dir().join("cwru_130_outer_race_12k.mat");
        let vars = mat::read_mat(&p).unwrap();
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
                    mat::parse_mat(&p, b).map(|v| v.len())
                } else {
                    uff::parse_uff58(&p, b).map(|s| s.signals.len())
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
    use epicycle_io::{Signal, SignalSet, csv, mat, npz, read_signals};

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

    #[test]
    fn csv_round_trip() {
        let p = tmp("rt.csv");
        csv::write_csv(&p, &set()).unwrap();
        let r = read_signals(&p, None).unwrap();
        assert_eq!(r.fs_hz, 12_800.0);
        assert_eq!(r.signals, set().signals);
    }

    #[test]
    fn mat_round_trip() {
        let p = tmp("rt.mat");
        mat::write_mat_signals(&p, &set()).unwrap();
        let r = read_signals(&p, None).unwrap();
        assert_eq!(r.fs_hz, 12_800.0);
        for (x, y) in r.signals.iter().zip(set().signals) {
            assert_eq!((x.name.as_str(), &x.samples), (y.name.as_str(), &y.samples));
        }
        let e = mat::write_mat(&p, &[mat::MatArray::column("1bad", &[1.0])]).unwrap_err();
        assert!(e.to_string().contains("1bad"));
    }

    #[test]
    fn npz_round_trip() {
        let p = tmp("rt.npz");
        npz::write_npz_signals(&p, &set()).unwrap();
        let r = read_signals(&p, None).unwrap();
        assert_eq!(r.fs_hz, 12_800.0);
        for (x, y) in r.signals.iter().zip(set().signals) {
            assert_eq!((x.name.as_str(), &x.samples), (y.name.as_str(), &y.samples));
        }
    }

    /// numpy.load and scipy.io.loadmat read the files written here.
    #[test]
    fn python_reads_npz_and_mat() {
        let ok = std::process::Command::new("python3")
            .args(["-c", "import numpy, scipy.io"])
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false);
        if !ok {
            println!(
                "note: python3 with numpy and scipy not available, skipping the Python cross-check"
            );
            return;
        }
        let (pz, pm) = (tmp("py.npz"), tmp("py.mat"));
        npz::write_npz_signals(&pz, &set()).unwrap();
        mat::write_mat_signals(&pm, &set()).unwrap();
        let script = r#"
import sys, numpy as np, scipy.io as sio
z = np.load(sys.argv[1])
m = sio.loadmat(sys.argv[2])
a = z["accel"]; b = m["current_a"]
assert a.dtype == np.float64 and a.shape == (1000,), (a.dtype, a.shape)
assert b.shape == (1000, 1), b.shape
assert float(z["fs_hz"][0]) == 12800.0 and float(m["fs_hz"][0, 0]) == 12800.0
assert np.array_equal(a, m["accel"][:, 0])
assert np.array_equal(z["current_a"], b[:, 0])
print(repr(float(a[10])), repr(float(b[999, 0])))
"#;
        let out = std::process::Command::new("python3")
            .args(["-c", script, pz.to_str().unwrap(), pm.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "python: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let s = set();
        let expect = format!(
            "{:?} {:?}",
            s.signals[0].samples[10], s.signals[1].samples[999]
        );
        assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), expect);
    }

    /// Files written by scipy (compressed MAT, several integer and float types, both byte
    /// orders via numpy dtypes) and numpy (float32, Fortran order) are read correctly.
    #[test]
    fn reads_files_written_by_python() {
        let ok = std::process::Command::new("python3")
            .args(["-c", "import numpy, scipy.io"])
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false);
        if !ok {
            println!(
                "note: python3 with numpy and scipy not available, skipping the Python cross-check"
            );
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
        let out = std::process::Command::new("python3")
            .args(["-c", script, pm.to_str().unwrap(), pz.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "python: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let vars = mat::read_mat(&pm).unwrap();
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
        let arrays = npz::read_npz(&pz).unwrap();
        let a = &arrays.iter().find(|(n, _)| n == "a").unwrap().1;
        assert_eq!(a.shape, vec![2, 2]);
        assert_eq!(a.data, vec![1.0, 2.0, 3.0, 4.0]); // C order after the Fortran transpose
        let b = &arrays.iter().find(|(n, _)| n == "b").unwrap().1;
        assert_eq!(b.data, vec![7.0, -8.0]);
    }
}
