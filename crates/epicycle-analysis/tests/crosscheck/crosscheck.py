"""Cross-check of epicycle-analysis against numpy/scipy on the same inputs.

Run the Rust side first (it writes the inputs and its results), then this script:

    cargo run --release -p epicycle-analysis --example crosscheck -- /tmp/xc
    python crates/epicycle-analysis/tests/crosscheck/crosscheck.py /tmp/xc

Needs numpy and scipy, no network. Prints one line per check with the agreement.
"""
import sys
from pathlib import Path

import numpy as np
from scipy import interpolate, signal

d = Path(sys.argv[1] if len(sys.argv) > 1 else "crosscheck-out")
r = lambda name: np.fromfile(d / f"{name}.f64", dtype="<f8")

# 1. angle resampling: scipy cubic spline of x(t) at the times where the angle is
#    1 + j/64 (the angle inverted by np.interp), against the exact value sin(2 pi 7.5 theta)
x, a, y = r("order_x"), r("order_angle"), r("order_resampled")
theta = 1.0 + np.arange(len(y)) / 64
t = np.interp(theta, a, np.arange(len(a)))
spline = interpolate.CubicSpline(np.arange(len(x)), x)(t)
exact = np.sin(2 * np.pi * 7.5 * theta)
inner = slice(64, -64)
print(f"angle resampling: max |epicycle - exact| {np.max(np.abs(y - exact)[inner]):.2e}, "
      f"max |scipy CubicSpline - exact| {np.max(np.abs(spline - exact)[inner]):.2e}, "
      f"max |epicycle - scipy| {np.max(np.abs(y - spline)[inner]):.2e}")

# 2. TSA: the same resampling by cubic spline, reshaped and averaged
x, a, avg = r("tsa_x"), r("tsa_angle"), r("tsa_average")
s = len(avg)
revs = int(np.floor(a[-1])) - int(np.ceil(a[0]))
theta = np.ceil(a[0]) + np.arange(revs * s) / s
t = np.interp(theta, a, np.arange(len(a)))
ref = interpolate.CubicSpline(np.arange(len(x)), x)(t).reshape(revs, s).mean(axis=0)
clean = np.sin(2 * np.pi * np.arange(s) / s) + 0.5 * np.cos(2 * np.pi * 7 * np.arange(s) / s)
print(f"TSA ({revs} revolutions): RMS |epicycle - numpy| {np.sqrt(np.mean((avg - ref) ** 2)):.2e}; "
      f"noise left: epicycle {np.sqrt(np.mean((avg - clean) ** 2)):.4f}, numpy "
      f"{np.sqrt(np.mean((ref - clean) ** 2)):.4f}, 1/sqrt(N) {1 / np.sqrt(revs):.4f}")

# 3. cepstra
x = r("cep_x")
X = np.fft.fft(x)
c = np.fft.ifft(np.log(np.abs(X))).real
p = np.abs(np.fft.ifft(np.log(np.abs(X) ** 2))) ** 2
print(f"real cepstrum: max |epicycle - numpy| {np.max(np.abs(r('cep_real') - c)):.2e}; "
      f"power cepstrum: max rel. {np.max(np.abs(r('cep_power') - p)) / np.max(p):.2e}; "
      f"echo line at {np.argmax(c[20:4096]) + 20} samples (0.5/2 = {c[100]:.4f})")

# 4. spectral kurtosis from scipy's STFT (periodic Hann 256, hop 128, no padding)
x = r("sk_x")
_, _, Z = signal.stft(x, nperseg=256, noverlap=128, window="hann", boundary=None,
                      padded=False, detrend=False)
A = np.abs(Z)
sk = np.mean(A ** 4, axis=1) / np.mean(A ** 2, axis=1) ** 2 - 2
ours = r("sk")
print(f"spectral kurtosis: max |epicycle - scipy| {np.max(np.abs(ours - sk)):.2e} "
      f"(max SK {sk.max():.2f} at {np.argmax(sk) / 256:.4f} fs)")

# 5. kurtogram: each band by a Butterworth band-pass (order 8, zero-phase) and the
#    kurtosis of its analytic signal: an independent filter, so the values differ, the
#    best band should not
rows = [list(map(float, l.split()[1:])) for l in (d / "kurtogram.txt").read_text().splitlines()]
best_ours = max(((v, i, len(row)) for row in rows for i, v in enumerate(row)))
best_ref, diffs = None, []
for row in rows:
    nb = len(row)
    for i, v in enumerate(row):
        lo, hi = i / nb / 2, (i + 1) / nb / 2
        if lo == 0 and hi >= 0.5:
            y = x - x.mean()
        elif lo == 0:
            y = signal.sosfiltfilt(signal.butter(8, hi * 2, "lowpass", output="sos"), x)
        elif hi >= 0.5:
            y = signal.sosfiltfilt(signal.butter(8, lo * 2, "highpass", output="sos"), x)
        else:
            y = signal.sosfiltfilt(signal.butter(8, [lo * 2, hi * 2], "bandpass", output="sos"), x)
        z = signal.hilbert(y)
        z = z - z.mean()
        k = np.mean(np.abs(z) ** 4) / np.mean(np.abs(z) ** 2) ** 2 - 2
        diffs.append(abs(k - v))
        if best_ref is None or k > best_ref[0]:
            best_ref = (k, i, nb)
print(f"kurtogram: best band epicycle {best_ours[1]}/{best_ours[2]} (K {best_ours[0]:.2f}), "
      f"Butterworth+Hilbert {best_ref[1]}/{best_ref[2]} (K {best_ref[0]:.2f}); "
      f"median |dK| over all bands {np.median(diffs):.2f}")
