//! The recorder's filter: the channels of [`crate::channels`], sampled on the solver
//! grid, are anti-alias filtered and decimated to the output rate as a data-acquisition
//! system would (or kept at the full solver rate).
//!
//! The anti-alias filter is a linear-phase FIR low-pass designed with a Kaiser window
//! (written here: the design is a few lines and no well-kept crate offers it): pass band to
//! 0.4 f_out, stop band from 0.6 f_out with 90 dB attenuation, so nothing that folds into
//! the pass band survives (the 0.4-0.5 f_out band is not protected, as in a real DAQ's
//! "alias-free bandwidth"). It is applied centred on each output instant (zero phase), with
//! the first and last input values repeated at the ends of the run.
//!
//! A channel that cannot be negative ([`crate::channels::Decimation::NonNegative`]: a mesh
//! or bearing stiffness, zero while out of contact) takes [`non_negative_taps`] instead:
//! the FIR above has negative taps, and at the edges of a missing tooth's gap its ringing
//! recorded a sun mesh stiffness of -2.35e7 N/m.

use epicycle_gear::F64x2;

/// Modified Bessel function I0 (series), for the Kaiser window.
fn bessel_i0(x: f64) -> f64 {
    let (mut sum, mut term) = (1.0, 1.0);
    let q = x * x / 4.0;
    for k in 1..200 {
        term *= q / (k * k) as f64;
        sum += term;
        if term < 1e-17 * sum {
            break;
        }
    }
    sum
}

/// Kaiser-window low-pass for decimation by `factor`: pass band 0.4 f_out, stop band
/// 0.6 f_out, attenuation `atten_db`. Unit gain at DC; odd length, symmetric.
pub fn anti_alias_taps(factor: usize, atten_db: f64) -> Vec<f64> {
    let d = factor as f64;
    let (fp, fstop) = (0.4 / d, 0.6 / d); // cycles per input sample
    let fc = 0.5 * (fp + fstop);
    let dw = std::f64::consts::TAU * (fstop - fp);
    let beta = if atten_db > 50.0 {
        0.1102 * (atten_db - 8.7)
    } else {
        0.5842 * (atten_db - 21.0).max(0.0).powf(0.4) + 0.07886 * (atten_db - 21.0).max(0.0)
    };
    let mut n = ((atten_db - 8.0) / (2.285 * dw)).ceil() as usize + 1;
    if n % 2 == 0 {
        n += 1;
    }
    let m = (n - 1) as f64 / 2.0;
    let i0b = bessel_i0(beta);
    let mut h: Vec<f64> = (0..n)
        .map(|i| {
            let x = i as f64 - m;
            let sinc = if x == 0.0 {
                2.0 * fc
            } else {
                (std::f64::consts::TAU * fc * x).sin() / (std::f64::consts::PI * x)
            };
            let r = x / m;
            sinc * bessel_i0(beta * (1.0 - r * r).max(0.0).sqrt()) / i0b
        })
        .collect();
    let sum: f64 = h.iter().sum();
    h.iter_mut().for_each(|v| *v /= sum);
    h
}

/// The kernel of the non-negative channels for decimation by `factor`: the cubic B-spline,
/// a box of `factor` samples convolved with itself four times (4 factor - 3 taps, four
/// output periods wide), unit gain at DC. Every tap is positive, so an output is a
/// weighted mean of its window's inputs: never below the smallest, never above the
/// largest. The price is the response: (sin(pi f / f_out) / (factor sin(pi f / (factor
/// f_out))))^4, -0.03 dB at 0.02 f_out (the mesh frequency at 1200 rpm), -1.4 dB at 0.16
/// f_out, -9.5 dB at 0.4 f_out; it is zero at every multiple of f_out, so nothing folds onto
/// DC, and what folds onto f from f_out - f is attenuated by -159 dB at 0.01 f_out, -102 dB
/// at 0.05, -76 dB at 0.1, -23 dB at 0.4 f_out (the linear filter's 90 dB). Such a channel's
/// spectrum is
/// a smoothed view above a few per cent of the output rate; its values are bounded as the
/// quantity is.
pub fn non_negative_taps(factor: usize) -> Vec<f64> {
    let d = factor.max(1);
    // Integer counts: the box convolved four times, exact; the division by d^4 too when d
    // is a power of two.
    let mut h: Vec<u64> = vec![1];
    for _ in 0..4 {
        let mut next = vec![0u64; h.len() + d - 1];
        for (i, v) in h.iter().enumerate() {
            for n in &mut next[i..i + d] {
                *n += v;
            }
        }
        h = next;
    }
    let total = (d as f64).powi(4);
    h.iter().map(|v| *v as f64 / total).collect()
}

/// Samples a channel's history holds beyond the filter's window: the window's last
/// `len - 1` samples are moved to the front once per `SLACK` samples.
const SLACK: usize = 512;

/// Zero-phase FIR decimator over rows of `channels` values.
///
/// Each channel keeps its samples in a history of [`SLACK`] more than `taps.len()`,
/// written front to back; when it is full, its last `taps.len() - 1` samples move to its
/// front. So the window of every output is one contiguous slice per channel, and a sample
/// costs one store (a ring would need two, the window's wrap duplicated). The symmetric
/// taps weight the sum of the two samples they share: the window's lower half read
/// forwards and its upper half backwards, block by block (half the multiplications, and
/// vectorised).
#[derive(Debug, Clone)]
pub struct Decimator {
    taps: Vec<f64>,
    /// The whole blocks of eight of the taps' folded half, as aligned pairs.
    taps_v: Vec<[F64x2; 4]>,
    factor: usize,
    channels: usize,
    /// Channel c's history at `ring[c * stride ..][.. stride]`, the next sample at
    /// `next`.
    ring: Vec<f64>,
    /// `taps.len() + SLACK`.
    stride: usize,
    next: usize,
    /// Number of samples per channel pushed (padding of `push` and `finish` included).
    pushed: usize,
    /// Samples that were real input.
    real: usize,
    /// Next output index.
    next_out: usize,
    /// One output row.
    acc: Vec<f64>,
    /// The channels filtered, in order, and those sampled at the output instants instead.
    filtered: Vec<usize>,
    direct: Vec<usize>,
    /// The channels that take [`non_negative_taps`], and those taps (odd length, at most
    /// the main filter's).
    non_negative: Vec<usize>,
    positive_taps: Vec<f64>,
}

/// sum_k w_k (a_k + b_k) + w_h c, b_k = `up[h - 1 - k]` (the window's upper half read
/// backwards), with eight partial sums, written plainly: the order of the operations
/// [`folded_dot_aligned`] keeps (what its test checks it against). The partial sums in two
/// groups of four, of the first and the second half of each block of eight, so that with
/// AVX each group is one 256-bit register; they pass through `black_box` before the final
/// sum, which keeps the compiler from pairing the groups' lanes instead (two shuffles per
/// block).
#[inline(always)]
fn folded_dot(w: &[f64], a: &[f64], up: &[f64], w_h: f64, c: f64) -> f64 {
    let (mut lo, mut hi) = ([0.0f64; 4], [0.0f64; 4]);
    let (cw, ca, cu) = (w.chunks_exact(8), a.chunks_exact(8), up.rchunks_exact(8));
    let (rw, ra, ru) = (cw.remainder(), ca.remainder(), cu.remainder());
    for ((w, a), u) in cw.zip(ca).zip(cu) {
        for i in 0..4 {
            lo[i] += w[i] * (a[i] + u[7 - i]);
            hi[i] += w[4 + i] * (a[4 + i] + u[3 - i]);
        }
    }
    let mut tail = w_h * c;
    for ((w, a), b) in rw.iter().zip(ra).zip(ru.iter().rev()) {
        tail += w * (a + b);
    }
    let (lo, hi) = std::hint::black_box((lo, hi));
    let s: [f64; 4] = std::array::from_fn(|i| lo[i] + hi[i]);
    (s[0] + s[1]) + (s[2] + s[3]) + tail
}

/// `v` as blocks of eight and the rest.
#[inline(always)]
fn blocks(v: &[f64]) -> (impl Iterator<Item = &[f64; 8]>, &[f64]) {
    let c = v.chunks_exact(8);
    let rest = c.remainder();
    (
        c.map(|b| -> &[f64; 8] { b.try_into().expect("eight") }),
        rest,
    )
}

/// The taps' whole blocks of eight as aligned pairs, for [`folded_dot_aligned`].
fn aligned_blocks(w: &[f64]) -> Vec<[F64x2; 4]> {
    blocks(w)
        .0
        .map(|b| std::array::from_fn(|k| F64x2::new(b[2 * k], b[2 * k + 1])))
        .collect()
}

/// sum_k w_k (a_k + b_k) + w_h c, b_k = `up[h - 1 - k]`, with eight partial sums (a
/// floating-point sum is not reordered by the compiler, so the partial sums are what lets
/// it vectorise), the taps of the whole blocks of eight given as aligned pairs `wv` and
/// the rest as `rw`. Aligned,
/// the taps are multiplied straight from memory (SSE2 does that only for aligned
/// operands): four loads and registers fewer per block than with the taps as a slice.
/// Lane l of `acc[k]` holds partial sum 2 k + l.
#[inline(always)]
fn folded_dot_aligned(
    wv: &[[F64x2; 4]],
    rw: &[f64],
    a: &[f64],
    up: &[f64],
    w_h: f64,
    c: f64,
) -> f64 {
    let (ca, ra) = blocks(a);
    let cu = up.rchunks_exact(8);
    let ru = cu.remainder();
    let mut acc = [F64x2::splat(0.0); 4];
    let pair = |v: &[f64; 8], k: usize| F64x2::load(&[v[2 * k], v[2 * k + 1]]);
    // (b_2k, b_2k+1) of a block: the pair (u_6-2k, u_7-2k) of its upper-half chunk, swapped.
    let back = |u: &[f64], k: usize| F64x2::load(&[u[6 - 2 * k], u[7 - 2 * k]]).swap();
    for ((w, a), u) in wv.iter().zip(ca).zip(cu) {
        for k in 0..4 {
            acc[k] = acc[k] + w[k] * (pair(a, k) + back(u, k));
        }
    }
    let mut tail = w_h * c;
    for ((w, a), b) in rw.iter().zip(ra).zip(ru.iter().rev()) {
        tail += w * (a + b);
    }
    let (s04_15, s26_37) = (acc[0] + acc[2], acc[1] + acc[3]);
    (s04_15.lo() + s04_15.hi()) + (s26_37.lo() + s26_37.hi()) + tail
}

impl Decimator {
    /// A decimator by `factor` (1: pass-through) for rows of `channels` values.
    pub fn new(factor: usize, channels: usize) -> Self {
        let taps = if factor <= 1 {
            vec![1.0]
        } else {
            anti_alias_taps(factor, 90.0)
        };
        let len = taps.len();
        let taps_v = aligned_blocks(&taps[..(len - 1) / 2]);
        Self {
            taps,
            taps_v,
            factor: factor.max(1),
            channels,
            ring: vec![0.0; (len + SLACK) * channels],
            stride: len + SLACK,
            next: 0,
            pushed: 0,
            real: 0,
            next_out: 0,
            acc: vec![0.0; channels],
            filtered: (0..channels).collect(),
            direct: Vec::new(),
            non_negative: Vec::new(),
            positive_taps: if factor <= 1 {
                vec![1.0]
            } else {
                non_negative_taps(factor)
            },
        }
    }

    /// Decimate `channel` with [`non_negative_taps`]: a quantity that cannot be negative
    /// stays so (the main filter's ringing would take it below zero next to a step).
    pub fn set_non_negative(&mut self, channel: usize) {
        self.filtered.retain(|&c| c != channel);
        self.direct.retain(|&c| c != channel);
        if !self.non_negative.contains(&channel) {
            self.non_negative.push(channel);
        }
    }

    /// Take `channel` out of the anti-alias filter: its output is its input at the
    /// output instant (the centre of the window), as a counter's held reading is sampled.
    pub fn set_direct(&mut self, channel: usize) {
        self.filtered.retain(|&c| c != channel);
        if !self.direct.contains(&channel) {
            self.direct.push(channel);
        }
    }

    /// Half length of the filter: the delay in input samples of a causal application.
    pub fn delay(&self) -> usize {
        self.half()
    }

    /// Half length of the filter (the delay in input samples).
    fn half(&self) -> usize {
        (self.taps.len() - 1) / 2
    }

    /// The output centred on the sample `pushed - 1 - half`, from the last `len` samples.
    fn emit(&mut self, sink: &mut impl FnMut(&[f64])) {
        // The row is filled by a free function (compiled per instruction set) that takes
        // the decimator and the row apart; taking the row out allocates nothing.
        let mut acc = std::mem::take(&mut self.acc);
        emit_row(self, &mut acc);
        sink(&acc);
        self.acc = acc;
        self.next_out += 1;
    }

    fn store(&mut self, row: &[f64]) {
        let (keep, stride) = (self.taps.len() - 1, self.stride);
        if self.next == stride {
            for h in self.ring.chunks_exact_mut(stride) {
                h.copy_within(stride - keep.., 0);
            }
            self.next = keep;
        }
        let f = self.next;
        for (v, h) in row.iter().zip(self.ring.chunks_exact_mut(stride)) {
            h[f] = *v;
        }
        self.next += 1;
        self.pushed += 1;
    }

    /// Push one input row; hand every finished output row to `sink`.
    pub fn push(&mut self, row: &[f64], mut sink: impl FnMut(&[f64])) {
        debug_assert_eq!(row.len(), self.channels);
        if self.pushed == 0 {
            // Before the start the first row repeats: `half` copies of it precede it.
            for _ in 0..self.half() {
                self.store(row);
            }
        }
        self.store(row);
        self.real += 1;
        self.emit_ready(&mut sink);
    }

    /// Output j is centred on input row j factor, which is sample j factor + half counting
    /// the padding; its window ends `half` samples later. It is emitted as soon as that
    /// sample is in.
    fn emit_ready(&mut self, sink: &mut impl FnMut(&[f64])) {
        while self.next_out * self.factor + self.taps.len() <= self.pushed {
            self.emit(sink);
        }
    }

    /// Flush the outputs whose windows reach past the last input (the last row repeats).
    pub fn finish(&mut self, mut sink: impl FnMut(&[f64])) {
        if self.real == 0 {
            return;
        }
        // The last row, read back from the histories.
        let slot = self.next - 1;
        let last: Vec<f64> = self
            .ring
            .chunks_exact(self.stride)
            .map(|h| h[slot])
            .collect();
        while self.next_out * self.factor < self.real {
            self.store(&last);
            self.emit_ready(&mut sink);
        }
    }
}

/// The output row centred on the sample `pushed - 1 - half`, from the last `len` samples
/// of each channel's histories.
///
/// Compiled for the x86-64 baseline (SSE2) and for AVX2, the version the CPU runs chosen
/// once at run time (`multiversion`): with AVX2 the sums take a block of eight taps in two
/// 256-bit registers ([`folded_dot`]: 11 instructions, against 27 for
/// [`folded_dot_aligned`] with SSE2). The compiler contracts no multiplication and
/// addition into a fused multiply-add unless told, so both versions compute each partial
/// sum by the same operations in the same order: the same outputs to the bit.
#[multiversion::multiversion(targets("x86_64+avx2"))]
fn emit_row(d: &Decimator, acc: &mut [f64]) {
    let len = d.taps.len();
    // The window: the last len samples, its lower half, centre and upper half.
    let (first, stride) = (d.next - len, d.stride);
    let h = d.half();
    let (w, w_h) = (&d.taps[..h], d.taps[h]);
    let rw = &w[8 * d.taps_v.len()..];
    let fw = |c: usize| &d.ring[c * stride + first..][..len];
    for &c in &d.filtered {
        let f = fw(c);
        let (lower, up) = (&f[..h], &f[h + 1..]);
        acc[c] = if multiversion::target::target_cfg_f!(target_feature = "avx2") {
            folded_dot(w, lower, up, w_h, f[h])
        } else {
            folded_dot_aligned(&d.taps_v, rw, lower, up, w_h, f[h])
        };
    }
    for &c in &d.direct {
        acc[c] = fw(c)[h];
    }
    // The non-negative channels: their kernel centred on the same sample.
    let hp = (d.positive_taps.len() - 1) / 2;
    for &c in &d.non_negative {
        let f = &fw(c)[h - hp..=h + hp];
        // Four partial sums: a single chain of additions waits on each one.
        let mut part = [0.0f64; 4];
        let (cw, cf) = (d.positive_taps.chunks_exact(4), f.chunks_exact(4));
        let tail: f64 = cw
            .remainder()
            .iter()
            .zip(cf.remainder())
            .map(|(w, v)| w * v)
            .sum();
        for (w, v) in cw.zip(cf) {
            for l in 0..4 {
                part[l] += w[l] * v[l];
            }
        }
        acc[c] = (part[0] + part[1]) + (part[2] + part[3]) + tail;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn response(h: &[f64], f: f64) -> f64 {
        let (mut re, mut im) = (0.0, 0.0);
        for (n, v) in h.iter().enumerate() {
            let ph = std::f64::consts::TAU * f * n as f64;
            re += v * ph.cos();
            im += v * ph.sin();
        }
        (re * re + im * im).sqrt()
    }

    #[test]
    fn filter_meets_its_specification() {
        let d = 8;
        let h = anti_alias_taps(d, 90.0);
        let df = 1.0 / d as f64;
        // Pass band flat to 0.01 dB, stop band below -85 dB.
        for i in 0..=40 {
            let f = 0.4 * df * i as f64 / 40.0;
            let g = 20.0 * response(&h, f).log10();
            assert!(g.abs() < 0.01, "pass band {f}: {g} dB");
        }
        for i in 0..=400 {
            let f = 0.6 * df + (0.5 - 0.6 * df) * i as f64 / 400.0;
            let g = 20.0 * response(&h, f).log10();
            assert!(g < -85.0, "stop band {f}: {g} dB");
        }
    }

    #[test]
    fn decimated_tone_keeps_amplitude_and_alias_is_removed() {
        let (fs, d) = (102_400.0, 8);
        let n = 102_400;
        let mut dec = Decimator::new(d, 2);
        let mut out = Vec::new();
        let mut sink = |r: &[f64]| out.extend_from_slice(r);
        for i in 0..n {
            let t = i as f64 / fs;
            // 1 kHz tone (kept) and a 10 kHz "PWM" tone (would alias to 2.8 kHz).
            let a = (std::f64::consts::TAU * 1000.0 * t).sin();
            let b = (std::f64::consts::TAU * 10_000.0 * t).sin();
            dec.push(&[a, b], &mut sink);
        }
        dec.finish(&mut sink);
        assert_eq!(out.len() / 2, n / d);
        // Compare with the ideal samples away from the ends.
        let fo = fs / d as f64;
        for j in 200..(n / d - 200) {
            let t = j as f64 / fo;
            let ideal = (std::f64::consts::TAU * 1000.0 * t).sin();
            assert!((out[2 * j] - ideal).abs() < 1e-3, "sample {j}");
            assert!(
                out[2 * j + 1].abs() < 1e-4,
                "alias at {j}: {}",
                out[2 * j + 1]
            );
        }
    }

    /// The aligned form gives the plain form's result to the bit, for every length of
    /// the taps' folded half (whole blocks of eight and a remainder).
    #[test]
    fn aligned_taps_give_the_plain_result() {
        for n in [0, 1, 7, 8, 9, 114, 115] {
            let v = |k: usize| -> Vec<f64> {
                (0..n)
                    .map(|i| ((i * 13 + k * 7) as f64 * 0.41).sin() * (1.0 + k as f64))
                    .collect()
            };
            let (w, a, b) = (v(0), v(1), v(2));
            let wv = aligned_blocks(&w);
            let got = folded_dot_aligned(&wv, &w[8 * wv.len()..], &a, &b, 0.3, 1.7);
            assert_eq!(got.to_bits(), folded_dot(&w, &a, &b, 0.3, 1.7).to_bits());
        }
    }

    /// The direct definition: output j = sum_k h_k x[clamp(j factor - half + k)].
    fn reference(x: &[Vec<f64>], factor: usize) -> Vec<Vec<f64>> {
        let h = anti_alias_taps(factor, 90.0);
        let half = (h.len() - 1) / 2;
        let last = x.len() - 1;
        (0..x.len().div_ceil(factor))
            .map(|j| {
                let mut o = vec![0.0; x[0].len()];
                for (k, w) in h.iter().enumerate() {
                    let i = (j * factor + k).saturating_sub(half).min(last);
                    let i = if j * factor + k < half { 0 } else { i };
                    for (o, v) in o.iter_mut().zip(&x[i]) {
                        *o += w * v;
                    }
                }
                o
            })
            .collect()
    }

    /// `n` rows of `ch` channels of a test signal, channel c scaled by 1 + c.
    fn rows(n: usize, ch: usize) -> Vec<Vec<f64>> {
        (0..n)
            .map(|i| {
                (0..ch)
                    .map(|c| ((i * 7 + c * 13) as f64 * 0.37).sin() * (1.0 + c as f64))
                    .collect()
            })
            .collect()
    }

    /// The decimator's output rows for the input rows `x`.
    fn decimate(x: &[Vec<f64>], factor: usize) -> Vec<Vec<f64>> {
        let mut got = Vec::new();
        let mut dec = Decimator::new(factor, x.first().map_or(0, Vec::len));
        for r in x {
            dec.push(r, |o: &[f64]| got.push(o.to_vec()));
        }
        dec.finish(|o: &[f64]| got.push(o.to_vec()));
        got
    }

    #[test]
    fn decimator_matches_the_direct_convolution_to_rounding() {
        // 19 channels (two full blocks and a partial one), lengths around the filter's.
        let ch = 19;
        for (factor, n) in [(8, 1001), (8, 100), (4, 37), (16, 3000), (8, 1)] {
            let x = rows(n, ch);
            let want = reference(&x, factor);
            let got = decimate(&x, factor);
            assert_eq!(got.len(), want.len(), "factor {factor}, n {n}");
            for (j, (g, w)) in got.iter().zip(&want).enumerate() {
                for c in 0..ch {
                    let scale = 1.0 + c as f64;
                    assert!(
                        (g[c] - w[c]).abs() <= 1e-14 * scale,
                        "factor {factor}, n {n}, output {j}, channel {c}: {} vs {}",
                        g[c],
                        w[c]
                    );
                }
            }
        }
    }

    /// Whichever version of the sums the CPU runs (AVX2 where it has it), each output is
    /// the baseline form's sum over its window to the bit: the padded input's window,
    /// folded, through [`folded_dot_aligned`].
    #[test]
    fn outputs_equal_the_baseline_sums_to_the_bit() {
        let (factor, ch, n) = (8, 5, 3000);
        let x = rows(n, ch);
        let got = decimate(&x, factor);
        let taps = anti_alias_taps(factor, 90.0);
        let (len, h) = (taps.len(), (taps.len() - 1) / 2);
        let wv = aligned_blocks(&taps[..h]);
        let rw = &taps[8 * wv.len()..h];
        // Sample k of the padded input: the first row before the start, the last after
        // the end.
        let padded = |k: usize, c: usize| x[k.saturating_sub(h).min(n - 1)][c];
        assert_eq!(got.len(), n.div_ceil(factor));
        for (j, row) in got.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                let win: Vec<f64> = (0..len).map(|k| padded(j * factor + k, c)).collect();
                let want = folded_dot_aligned(&wv, rw, &win[..h], &win[h + 1..], taps[h], win[h]);
                assert_eq!(v.to_bits(), want.to_bits(), "output {j}, channel {c}");
            }
        }
    }

    /// The non-negative kernel: positive taps summing to one, centred, its response that of
    /// the fourth power of a box; a non-negative channel decimated with it is never
    /// negative next to a step to zero, where the linear filter rings below it, and the
    /// other channels are filtered as without it.
    #[test]
    fn a_non_negative_channel_stays_non_negative() {
        let h = non_negative_taps(8);
        assert_eq!(h.len(), 29);
        assert!(h.iter().all(|v| *v > 0.0));
        assert_eq!(h.iter().sum::<f64>(), 1.0);
        assert!(h.iter().zip(h.iter().rev()).all(|(a, b)| a == b));
        for f in [0.02, 0.16, 0.4] {
            let box_ = ((std::f64::consts::PI * f).sin()
                / (8.0 * (std::f64::consts::PI * f / 8.0).sin()))
            .powi(4);
            assert!((response(&h, f / 8.0) - box_).abs() < 1e-12, "{f}");
        }
        // A stiffness-like signal: a level with gaps of zero.
        let x: Vec<Vec<f64>> = (0..2000)
            .map(|i| {
                let v = if (i / 150) % 4 == 3 { 0.0 } else { 4e8 };
                vec![v, v]
            })
            .collect();
        let run = |positive: bool| {
            let mut dec = Decimator::new(8, 2);
            if positive {
                dec.set_non_negative(1);
            }
            let mut got = Vec::new();
            for r in &x {
                dec.push(r, |o: &[f64]| got.push(o.to_vec()));
            }
            dec.finish(|o: &[f64]| got.push(o.to_vec()));
            got
        };
        let (plain, positive) = (run(false), run(true));
        assert!(plain.iter().any(|r| r[1] < -1e6), "the linear filter rings");
        for (p, q) in plain.iter().zip(&positive) {
            assert_eq!(p[0].to_bits(), q[0].to_bits());
            assert!((0.0..=4e8).contains(&q[1]), "{}", q[1]);
        }
    }

    /// A direct channel is sampled at the output instants (input row j factor, the
    /// first repeated before the start and the last after the end); the others are
    /// filtered as without it.
    #[test]
    fn a_direct_channel_is_sampled_not_filtered() {
        for (factor, n) in [(8, 1001), (4, 37), (8, 1)] {
            let x: Vec<Vec<f64>> = (0..n)
                .map(|i| vec![(i as f64 * 0.37).sin(), (i / 5) as f64])
                .collect();
            let run = |direct: bool| {
                let mut dec = Decimator::new(factor, 2);
                if direct {
                    dec.set_direct(1);
                }
                let mut got = Vec::new();
                for r in &x {
                    dec.push(r, |o: &[f64]| got.push(o.to_vec()));
                }
                dec.finish(|o: &[f64]| got.push(o.to_vec()));
                got
            };
            let (plain, direct) = (run(false), run(true));
            assert_eq!(plain.len(), direct.len());
            for (j, (p, d)) in plain.iter().zip(&direct).enumerate() {
                assert_eq!(p[0].to_bits(), d[0].to_bits());
                assert_eq!(d[1], x[j * factor][1], "factor {factor}, output {j}");
            }
        }
    }
}
