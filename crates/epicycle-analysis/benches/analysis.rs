//! Benchmarks: a 2^20-sample amplitude spectrum and the STFT of 30 s at 12.8 kHz.
//! Run with `cargo bench -p epicycle-analysis`.

use epicycle_analysis::{
    EnvelopeOptions, StftOptions, Window, amplitude_spectrum, envelope_spectrum, stft,
};

fn main() {
    divan::main();
}

fn signal(n: usize, fs: f64) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let t = i as f64 / fs;
            (std::f64::consts::TAU * 142.48 * t).sin()
                + 0.1 * (std::f64::consts::TAU * 1234.5 * t).cos()
        })
        .collect()
}

#[divan::bench(sample_count = 20)]
fn spectrum_2_pow_20(bencher: divan::Bencher) {
    let x = signal(1 << 20, 65536.0);
    bencher.bench(|| amplitude_spectrum(divan::black_box(&x), 65536.0, Window::Hann).unwrap());
}

#[divan::bench(sample_count = 20)]
fn stft_30s_12k8(bencher: divan::Bencher) {
    let fs = 12_800.0;
    let x = signal(30 * 12_800, fs);
    let opt = StftOptions::with_overlap(Window::Hann, 1024, 0.75).unwrap();
    bencher.bench(|| stft(divan::black_box(&x), fs, &opt).unwrap());
}

#[divan::bench(sample_count = 10)]
fn envelope_spectrum_2_pow_20(bencher: divan::Bencher) {
    let x = signal(1 << 20, 65536.0);
    let opt = EnvelopeOptions {
        band: Some((1000.0, 2000.0)),
        window: Window::Hann,
    };
    bencher.bench(|| envelope_spectrum(divan::black_box(&x), 65536.0, &opt).unwrap());
}
