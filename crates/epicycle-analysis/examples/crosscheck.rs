//! Writes inputs and this crate's results for the scipy/numpy cross-check
//! `tests/crosscheck/crosscheck.py` (raw little-endian f64 files and a `kurtogram.txt`).
//!
//! ```text
//! cargo run --release -p epicycle-analysis --example crosscheck -- /tmp/xc
//! /tmp/venv/bin/python crates/epicycle-analysis/tests/crosscheck/crosscheck.py /tmp/xc
//! ```

use std::f64::consts::TAU;
use std::io::Write;
use std::path::Path;

use epicycle_analysis as an;

fn write(dir: &Path, name: &str, v: &[f64]) {
    let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
    std::fs::write(dir.join(format!("{name}.f64")), bytes).expect("write a cross-check file");
}

fn noise(n: usize, seed: u64) -> Vec<f64> {
    // a small LCG + Box-Muller: the cross-check needs a fixed input, not good randomness
    let mut s = seed;
    let mut u = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| (-2.0 * u().ln()).sqrt() * (TAU * u()).cos())
        .collect()
}

fn main() {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "crosscheck-out".into());
    let dir = Path::new(&dir);
    std::fs::create_dir_all(dir).expect("create the output directory");

    // 1. angle resampling of a run-up chirp at order 7.5
    let fs = 2000.0;
    let n = 40_000;
    let speed: Vec<f64> = (0..n).map(|i| 5.0 + 20.0 * i as f64 / n as f64).collect();
    let angle = an::angle_from_speed(&speed, fs).unwrap();
    let x: Vec<f64> = angle.iter().map(|a| (TAU * 7.5 * a).sin()).collect();
    let spr = 64;
    let revs = angle[n - 1].floor() as usize - 1;
    let y = an::resample_to_angle(&x, &angle, spr, 1.0, revs * spr).unwrap();
    write(dir, "order_x", &x);
    write(dir, "order_angle", &angle);
    write(dir, "order_resampled", &y);

    // 2. TSA of a periodic signal plus noise at a varying speed
    let fs = 5000.0;
    let n = 100_000;
    let speed: Vec<f64> = (0..n)
        .map(|i| 10.0 * (1.0 + 0.1 * (TAU * 0.13 * i as f64 / fs).sin()))
        .collect();
    let angle = an::angle_from_speed(&speed, fs).unwrap();
    let e = noise(n, 1);
    let x: Vec<f64> = angle
        .iter()
        .zip(&e)
        .map(|(&a, &e)| (TAU * a).sin() + 0.5 * (TAU * 7.0 * a).cos() + e)
        .collect();
    let t = an::tsa(
        &x,
        &angle,
        &an::TsaOptions {
            samples_per_rev: Some(256),
            revolutions: None,
        },
    )
    .unwrap();
    write(dir, "tsa_x", &x);
    write(dir, "tsa_angle", &angle);
    write(dir, "tsa_average", &t.average);

    // 3. real cepstrum of noise with an echo
    let s = noise(8192 + 100, 2);
    let x: Vec<f64> = (0..8192).map(|i| s[i + 100] + 0.5 * s[i]).collect();
    write(dir, "cep_x", &x);
    write(
        dir,
        "cep_real",
        &an::real_cepstrum(&x, 1000.0).unwrap().values,
    );
    write(
        dir,
        "cep_power",
        &an::power_cepstrum(&x, 1000.0).unwrap().values,
    );

    // 4. spectral kurtosis (STFT, Hann 256, hop 128) of impacts in noise
    let mut x = noise(1 << 15, 3);
    for i0 in (0..x.len()).step_by(997) {
        for (k, v) in x.iter_mut().skip(i0).take(200).enumerate() {
            *v += 3.0 * (-0.02 * k as f64).exp() * (TAU * 0.2 * k as f64).sin();
        }
    }
    let sk = an::spectral_kurtosis(
        &x,
        1.0,
        &an::StftOptions {
            window: an::Window::Hann,
            segment_len: 256,
            hop: 128,
        },
    )
    .unwrap();
    write(dir, "sk_x", &x);
    write(dir, "sk", &sk.sk);

    // 5. the fast kurtogram of the same signal: every band's kurtosis
    let k = an::fast_kurtogram(&x, 1.0, &an::KurtogramOptions { levels: Some(5) }).unwrap();
    let mut f = std::fs::File::create(dir.join("kurtogram.txt")).unwrap();
    for l in &k.levels {
        let v: Vec<String> = l.kurtosis.iter().map(|v| format!("{v:.6}")).collect();
        writeln!(f, "{} {}", l.bands, v.join(" ")).unwrap();
    }
    println!(
        "wrote the cross-check inputs and results to {}",
        dir.display()
    );
}
