//! The recorder's analog front end: a continuous-time Butterworth low-pass on the
//! electrical channels before they are sampled on the solver grid, as a test rig's analog
//! anti-alias filter sits before its ADC.
//!
//! Why: the switch-level inverter's voltage and the currents it drives carry the PWM
//! carrier's harmonics m f_sw +/- n f_e far above the solver grid's Nyquist frequency
//! (51.2 kHz at the default step). Sampled on that grid they fold: the tenth carrier
//! harmonic, 100 kHz +/- f_e, landed at 102.4 - 100 kHz = 2400 Hz -/+ f_e in the phase
//! current (3.8 mA, -70 dB re the fundamental, stronger than the mesh sidebands), and moved
//! with the step. No digital filter after the sampler can tell such a fold from a line of
//! the signal; [`crate::record`]'s decimation filter removes only what lies between the
//! output and the solver Nyquist frequencies.
//!
//! The filter: order [`ORDER`] Butterworth, cut-off [`CUTOFF_PER_OUTPUT_RATE`] times the
//! output sample rate (12.8 kHz at the rig's 12.8 kHz), unit gain at DC: 1 - 3.3e-4 at
//! 0.4 f_out (the top of the decimator's pass band), -70.6 dB at 97.6 kHz (the lowest
//! frequency that folds into the output band from the 102.4 kHz grid), a group delay of
//! 32.5 us at low frequency. The torque and v_ab ([`STEEP_INPUTS`]) pass a second section
//! in series, the same Butterworth at [`STEEP_CUTOFF_RATIO`] times the cut-off (38.4 kHz):
//! -104.7 dB at 100 kHz, 1 - 3.3e-4 at 0.4 f_out, 43.3 us of group delay. Their PWM content
//! at the grid's fold frequencies is 26 dB (torque) and 43 dB (v_ab) above the currents':
//! v_ab's sidebands at 100 kHz +- f_e, -25.8 dB re its fundamental, left folds at -98.5 dB
//! with the first section alone, -131.6 dB with both. The currents, the flux and the
//! supply frequency keep the first section alone. Its state is
//! integrated with the electrical states, on the same RK4 sub-steps, which end at every
//! switching instant: the voltage steps meet the filter exactly where they meet the
//! motor. The drive's signals ([`epicycle_drive::DriveChain::analog_inputs`]: the phase
//! currents as their alpha-beta pair, i_sd, i_sq, the rotor flux, the torque, v_ab, the
//! supply frequency) are taken at every RK4 stage ([`Stages`]); the filter, being linear
//! and kept in modal form (one complex first-order state per pole of the upper half-plane,
//! its conjugate implied), takes the step of those four stage inputs in closed form
//! per accepted sub-step ([`Analog::advance`]), exactly for its linear dynamics, the input
//! taken as the quadratic through the stage values (the filter states never feed back into
//! the drive, so they need not be part of the electrical RK4 system).
//!
//! Why the filter's own dynamics are not stepped by RK4 with the drive: its poles are the
//! fastest dynamics of the electrical part (|p dt| up to 0.79 on a 9.77 us sub-step), and
//! RK4's error there (about 3e-3 of the state per step) follows the sub-step lengths, that
//! is the switching pattern against the grid: it left the folds at -108 dB re f_e instead
//! of the -135 dB of the exact step.
//!
//! The mechanical channels are not filtered: their states are integrated on the regular
//! step and the grid samples that solution (measured in `docs/scenarios.md`, "Recorder").

use epicycle_drive::DriveOutputs;
use epicycle_drive::phase_currents;
use epicycle_gear::F64x2;
use std::cell::Cell;
use std::f64::consts::PI;

/// Order of the Butterworth filter (even).
pub const ORDER: usize = 4;
/// Complex modes kept (the poles in the upper half-plane).
const MODES: usize = ORDER / 2;
/// Signals filtered: i_alpha, i_beta, i_sd, i_sq, psi_r, torque, v_ab, f_supply.
pub const INPUTS: usize = 8;
/// The cut-off frequency (-3 dB) as a multiple of the output sample rate [-].
pub const CUTOFF_PER_OUTPUT_RATE: f64 = 1.0;
/// The inputs that pass the second section as well: the torque and v_ab.
pub const STEEP_INPUTS: [usize; 2] = [5, 6];
/// The second section's cut-off as a multiple of the first's [-].
pub const STEEP_CUTOFF_RATIO: f64 = 3.0;
/// Terms of phi3's series in the second section's constants, used for |p dt| <= 2.4
/// ([`STEEP_SERIES_RADIUS`]: the default step's longest sub-step has 2.36): the first term
/// left out weighs 2.4^12 / 15! = 2.8e-8 against phi3's 1/6, as the first section's 1/11!.
const STEEP_TERMS: usize = 12;
const STEEP_SERIES_RADIUS: f64 = 2.4;

/// Terms of the series of phi3 in the step's constants, used for |p dt| <= 1: the first
/// term left out weighs 1/11! (2.5e-8) against phi3's 1/6, and an error there changes
/// neither the DC gain (e^q is formed from the same phi1 as the weights) nor anything that
/// repeats with the switching pattern above that level. Longer steps (more than 1 / (2 pi)
/// of the output period: none at the default step, eight per output period) take the
/// closed forms.
const PHI_TERMS: usize = 8;

/// A complex number, the few operations the modal form needs.
#[derive(Debug, Clone, Copy, PartialEq)]
struct C {
    re: f64,
    im: f64,
}

impl C {
    const fn new(re: f64, im: f64) -> Self {
        Self { re, im }
    }
    fn mul(self, o: C) -> C {
        C::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
    fn add(self, o: C) -> C {
        C::new(self.re + o.re, self.im + o.im)
    }
    fn sub(self, o: C) -> C {
        C::new(self.re - o.re, self.im - o.im)
    }
    fn scale(self, k: f64) -> C {
        C::new(self.re * k, self.im * k)
    }
    fn div(self, o: C) -> C {
        let d = o.re * o.re + o.im * o.im;
        C::new(
            (self.re * o.re + self.im * o.im) / d,
            (self.im * o.re - self.re * o.im) / d,
        )
    }
    #[cfg(any(test, feature = "internals"))]
    fn conj(self) -> C {
        C::new(self.re, -self.im)
    }
}

/// The Butterworth poles of order [`ORDER`] at `wc` [rad/s]: all, left half-plane.
fn poles(wc: f64) -> [C; ORDER] {
    std::array::from_fn(|k| {
        let th = PI * (2 * k + 1 + ORDER) as f64 / (2 * ORDER) as f64;
        C::new(wc * th.cos(), wc * th.sin())
    })
}

/// The analytic magnitude of the Butterworth low-pass of order [`ORDER`], cut-off `fc`,
/// at `f` [Hz]: 1 / sqrt(1 + (f / fc)^(2 N)).
#[cfg(any(test, feature = "internals"))]
pub fn butterworth_magnitude(f: f64, fc: f64) -> f64 {
    1.0 / (1.0 + (f / fc).powi(2 * ORDER as i32)).sqrt()
}

/// The inputs of the four RK4 stages of the step being taken, written by the right-hand
/// side (which has a shared reference only) in call order: the integrator evaluates the
/// stages of every step, trial steps of a guard search included, in order, and the last
/// four before a step is accepted are its own.
#[derive(Debug, Default)]
pub struct Stages {
    u: [[Cell<f64>; INPUTS]; 4],
    calls: Cell<usize>,
}

impl Stages {
    /// The inputs of the next stage.
    #[inline(always)]
    pub fn record(&self, u: [f64; INPUTS]) {
        let n = self.calls.get();
        for (c, v) in self.u[n & 3].iter().zip(u) {
            c.set(v);
        }
        self.calls.set(n.wrapping_add(1));
    }

    /// Stages recorded so far (a multiple of four between steps).
    #[cfg(any(test, feature = "internals"))]
    pub fn calls(&self) -> usize {
        self.calls.get()
    }
}

/// The filter states of every input, and the modal constants.
#[derive(Debug, Clone)]
pub struct Analog {
    /// Cut-off [Hz] (read by the benches' and tests' `cutoff_hz`).
    #[cfg_attr(not(any(test, feature = "internals")), allow(dead_code))]
    fc: f64,
    /// Upper-half-plane poles p_k [rad/s].
    p: [C; MODES],
    /// Their output weights: y = sum_k 2 Re(r_k z_k), r_k the residue of H at p_k.
    r: [C; MODES],
    /// Modal states z_k' = p_k z_k + u, per mode, per input (real and imaginary parts).
    re: [[f64; INPUTS]; MODES],
    im: [[f64; INPUTS]; MODES],
    /// The step length of the last constants, and those per mode: the step of
    /// z' = p z + u is z <- e^q z + a_0 u_start + a_1 u_mid + a_2 u_end, q = p dt.
    dt: f64,
    coef: [[C; 3]; MODES],
    rq: [C; MODES],
    /// phi3(p dt) = sum_n poly[n] dt^n, poly[n] = p^n / (n + 3)!, per mode.
    poly: [[C; PHI_TERMS]; MODES],
    /// The same, real and imaginary parts, the two modes in the two lanes.
    poly_lanes: [(F64x2, F64x2); PHI_TERMS],
    /// The second section of [`STEEP_INPUTS`]: its upper poles, its modal states per
    /// steep input, their step constants and phi3's series in lanes.
    steep: Steep,
}

/// The second section of the filter of the torque and v_ab: a Butterworth of order
/// [`ORDER`] at [`STEEP_CUTOFF_RATIO`] times the first's cut-off, in series with it. The
/// product has the poles of both; its partial fractions reuse the first section's modal
/// states (the same poles, the same input) with residues of their own, and add one state
/// per pole of the second.
#[derive(Debug, Clone)]
struct Steep {
    p: [C; MODES],
    /// Residues of the product at the first section's poles and at the second's.
    r1: [C; MODES],
    r2: [C; MODES],
    re: [[f64; 2]; MODES],
    im: [[f64; 2]; MODES],
    coef: [[C; 3]; MODES],
    rq: [C; MODES],
    poly_lanes: [(F64x2, F64x2); STEEP_TERMS],
}

/// The constants of the step are formed with the two modes in the two lanes of a vector.
const _: () = assert!(MODES == 2);

/// (a_re + i a_im)(b_re + i b_im) lane by lane, as [`C::mul`] forms it.
#[inline(always)]
fn mul_lanes(a: (F64x2, F64x2), b: (F64x2, F64x2)) -> (F64x2, F64x2) {
    (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
}

impl Analog {
    /// A filter with its cut-off at `fc` [Hz], at rest.
    pub fn new(fc: f64) -> Self {
        let all = poles(2.0 * PI * fc);
        let wn = (2.0 * PI * fc).powi(ORDER as i32);
        // Poles in the upper half-plane: the first half of the list (angles from
        // pi/2 + pi/2N to pi).
        let p: [C; MODES] = std::array::from_fn(|k| all[k]);
        let poly = std::array::from_fn(|k| series_of_phi3(p[k]));
        let r = std::array::from_fn(|k| {
            let mut d = C::new(1.0, 0.0);
            for (j, q) in all.iter().enumerate() {
                if j != k {
                    d = d.mul(p[k].sub(*q));
                }
            }
            C::new(wn, 0.0).div(d)
        });
        let poly_lanes = std::array::from_fn(|n| {
            let (a, b): (&[C; PHI_TERMS], &[C; PHI_TERMS]) = (&poly[0], &poly[1]);
            (F64x2::new(a[n].re, b[n].re), F64x2::new(a[n].im, b[n].im))
        });
        // The second section and the residues of the product of both.
        let w2 = 2.0 * PI * fc * STEEP_CUTOFF_RATIO;
        let all2 = poles(w2);
        let p2: [C; MODES] = std::array::from_fn(|k| all2[k]);
        let gain = wn * w2.powi(ORDER as i32);
        let every: Vec<C> = all.iter().chain(all2.iter()).copied().collect();
        let residue = |pk: C| {
            let mut d = C::new(1.0, 0.0);
            for q in &every {
                if *q != pk {
                    d = d.mul(pk.sub(*q));
                }
            }
            C::new(gain, 0.0).div(d)
        };
        let steep_poly: [[C; STEEP_TERMS]; MODES] = std::array::from_fn(|k| series_of_phi3(p2[k]));
        let steep = Steep {
            p: p2,
            r1: std::array::from_fn(|k| residue(p[k])),
            r2: std::array::from_fn(|k| residue(p2[k])),
            re: [[0.0; 2]; MODES],
            im: [[0.0; 2]; MODES],
            coef: [[C::new(0.0, 0.0); 3]; MODES],
            rq: [C::new(0.0, 0.0); MODES],
            poly_lanes: std::array::from_fn(|n| {
                let (a, b) = (&steep_poly[0], &steep_poly[1]);
                (F64x2::new(a[n].re, b[n].re), F64x2::new(a[n].im, b[n].im))
            }),
        };
        Self {
            fc,
            p,
            r,
            re: [[0.0; INPUTS]; MODES],
            im: [[0.0; INPUTS]; MODES],
            dt: f64::NAN,
            coef: [[C::new(0.0, 0.0); 3]; MODES],
            rq: [C::new(0.0, 0.0); MODES],
            poly,
            poly_lanes,
            steep,
        }
    }

    /// The filter for a run recorded at `sample_rate_hz`.
    pub fn for_output_rate(sample_rate_hz: f64) -> Self {
        Self::new(CUTOFF_PER_OUTPUT_RATE * sample_rate_hz)
    }

    /// Cut-off [Hz].
    #[cfg(any(test, feature = "internals"))]
    pub fn cutoff_hz(&self) -> f64 {
        self.fc
    }

    /// Settle every state on the constant inputs `u` (the output equals them).
    pub fn settle(&mut self, u: &[f64; INPUTS]) {
        for k in 0..MODES {
            // z = -u / p.
            let w = C::new(-1.0, 0.0).div(self.p[k]);
            for ((re, im), u) in self.re[k].iter_mut().zip(&mut self.im[k]).zip(u) {
                (*re, *im) = (w.re * u, w.im * u);
            }
            let w = C::new(-1.0, 0.0).div(self.steep.p[k]);
            for (j, &i) in STEEP_INPUTS.iter().enumerate() {
                (self.steep.re[k][j], self.steep.im[k][j]) = (w.re * u[i], w.im * u[i]);
            }
        }
    }

    /// The step of length `dt` with the inputs of its four RK4 stages: exact for the
    /// filter's own dynamics, the input taken as the quadratic through the stage inputs at
    /// the start, the midpoint (the mean of the two stages there) and the end.
    #[inline]
    pub fn advance(&mut self, dt: f64, stages: &Stages) {
        if dt != self.dt {
            self.coefficients(dt);
            self.steep_coefficients(dt);
        }
        step_states(self, stages);
    }

    /// The step's constants, with q = p dt: e^q = 1 + q phi1, and the weights of the
    /// start, midpoint and end inputs in the integral of e^(p (dt - s)) u(s) over the step
    /// for the quadratic u through them: dt (phi1 - 3 phi2 + 4 phi3), dt (4 phi2 - 8 phi3),
    /// dt (4 phi3 - phi2), with phi_k(q) = sum_n q^n / (n + k)! (phi3 by its series in dt,
    /// phi2 = 1/2 + q phi3, phi1 = 1 + q phi2).
    #[inline]
    fn coefficients(&mut self, dt: f64) {
        self.dt = dt;
        let q: [C; MODES] = std::array::from_fn(|k| self.p[k].scale(dt));
        if q.iter().all(|q| q.re * q.re + q.im * q.im <= 1.0) {
            self.series_coefficients(dt, q);
            return;
        }
        for (k, q) in q.into_iter().enumerate() {
            (self.rq[k], self.coef[k]) = self.mode_coefficients(k, q, dt);
        }
    }

    /// The constants of mode `k` with q = p_k dt, one mode at a time: e^q and the
    /// weights of the start, midpoint and end inputs.
    fn mode_coefficients(&self, k: usize, q: C, dt: f64) -> (C, [C; 3]) {
        let one = C::new(1.0, 0.0);
        let (phi1, phi2, phi3) = if q.re * q.re + q.im * q.im <= 1.0 {
            let c = &self.poly[k];
            let mut f = c[PHI_TERMS - 1];
            for n in (0..PHI_TERMS - 1).rev() {
                f = C::new(f.re * dt + c[n].re, f.im * dt + c[n].im);
            }
            let phi2 = q.mul(f).add(C::new(0.5, 0.0));
            (q.mul(phi2).add(one), phi2, f)
        } else {
            closed_form_phi(q)
        };
        (
            q.mul(phi1).add(one),
            [
                phi1.sub(phi2.scale(3.0)).add(phi3.scale(4.0)).scale(dt),
                phi2.scale(4.0).sub(phi3.scale(8.0)).scale(dt),
                phi3.scale(4.0).sub(phi2).scale(dt),
            ],
        )
    }

    /// [`Analog::mode_coefficients`] by the series for both modes at once, in the lanes
    /// of a vector: per lane the same operations in the same order (the same constants
    /// to the bit), with half the arithmetic instructions.
    #[inline]
    fn series_coefficients(&mut self, dt: f64, q: [C; MODES]) {
        (self.rq, self.coef) = lane_constants(&self.poly_lanes, dt, q);
    }

    /// The second section's constants: by the series in lanes for |p dt| <=
    /// [`STEEP_SERIES_RADIUS`], else by the closed forms.
    #[inline]
    fn steep_coefficients(&mut self, dt: f64) {
        let q: [C; MODES] = std::array::from_fn(|k| self.steep.p[k].scale(dt));
        let r2 = STEEP_SERIES_RADIUS * STEEP_SERIES_RADIUS;
        if q.iter().all(|q| q.re * q.re + q.im * q.im <= r2) {
            let f = estrin_phi3(&self.steep.poly_lanes, dt);
            (self.steep.rq, self.steep.coef) = constants_from_phi3(f, dt, q);
            return;
        }
        for (k, q) in q.into_iter().enumerate() {
            (self.steep.rq[k], self.steep.coef[k]) = closed_form_constants(q, dt);
        }
    }

    /// The filtered value of input `i` (of [`STEEP_INPUTS`]: through both sections).
    #[inline]
    pub fn output(&self, i: usize) -> f64 {
        let mut y = 0.0;
        if let Some(j) = STEEP_INPUTS.iter().position(|&s| s == i) {
            let st = &self.steep;
            for k in 0..MODES {
                let (r, q) = (st.r1[k], st.r2[k]);
                y += 2.0 * (r.re * self.re[k][i] - r.im * self.im[k][i]);
                y += 2.0 * (q.re * st.re[k][j] - q.im * st.im[k][j]);
            }
            return y;
        }
        for k in 0..MODES {
            let r = self.r[k];
            y += 2.0 * (r.re * self.re[k][i] - r.im * self.im[k][i]);
        }
        y
    }

    /// Replace the drive's recorded signals in `o` by their filtered values.
    pub fn apply(&self, o: &mut DriveOutputs) {
        o.i_abc = phase_currents(self.output(0), self.output(1));
        o.i_sd = self.output(2);
        o.i_sq = self.output(3);
        o.psi_r = self.output(4);
        o.torque = self.output(5);
        o.v_ab = self.output(6);
        o.f_supply = self.output(7);
    }

    /// The complex frequency response of [`STEEP_INPUTS`]' filter (both sections) at `f`
    /// [Hz] from its modal form.
    #[cfg(any(test, feature = "internals"))]
    pub fn steep_response(&self, f: f64) -> (f64, f64) {
        let s = C::new(0.0, 2.0 * PI * f);
        let st = &self.steep;
        let mut h = C::new(0.0, 0.0);
        for k in 0..MODES {
            for (r, p) in [(st.r1[k], self.p[k]), (st.r2[k], st.p[k])] {
                h = h.add(r.div(s.sub(p))).add(r.conj().div(s.sub(p.conj())));
            }
        }
        (h.re, h.im)
    }

    /// The filter's complex frequency response at `f` [Hz] from its modal form (what the
    /// tests check against the analytic magnitude).
    #[cfg(any(test, feature = "internals"))]
    pub fn response(&self, f: f64) -> (f64, f64) {
        let s = C::new(0.0, 2.0 * PI * f);
        let mut h = C::new(0.0, 0.0);
        for k in 0..MODES {
            h = h
                .add(self.r[k].div(s.sub(self.p[k])))
                .add(self.r[k].conj().div(s.sub(self.p[k].conj())));
        }
        (h.re, h.im)
    }
}

/// phi3(p dt) = sum_n c[n] dt^n with c[n] = p^n / (n + 3)!, the first `N` terms.
fn series_of_phi3<const N: usize>(p: C) -> [C; N] {
    let mut c = [C::new(0.0, 0.0); N];
    let (mut pn, mut fact) = (C::new(1.0, 0.0), 6.0);
    for (n, c) in c.iter_mut().enumerate() {
        *c = pn.scale(1.0 / fact);
        pn = pn.mul(p);
        fact *= (n + 4) as f64;
    }
    c
}

/// phi1, phi2, phi3 of q by their closed forms (for |q| past the series' radius).
fn closed_form_phi(q: C) -> (C, C, C) {
    let one = C::new(1.0, 0.0);
    let (sn, cs) = q.im.sin_cos();
    let e = C::new(cs, sn).scale(q.re.exp());
    let phi1 = e.sub(one).div(q);
    let phi2 = phi1.sub(one).div(q);
    (phi1, phi2, phi2.sub(C::new(0.5, 0.0)).div(q))
}

/// e^q and the weights of the start, midpoint and end inputs from the closed forms.
fn closed_form_constants(q: C, dt: f64) -> (C, [C; 3]) {
    let one = C::new(1.0, 0.0);
    let (phi1, phi2, phi3) = closed_form_phi(q);
    (
        q.mul(phi1).add(one),
        [
            phi1.sub(phi2.scale(3.0)).add(phi3.scale(4.0)).scale(dt),
            phi2.scale(4.0).sub(phi3.scale(8.0)).scale(dt),
            phi3.scale(4.0).sub(phi2).scale(dt),
        ],
    )
}

/// The step's constants of two modes at once, a mode per vector lane, phi3 by its series
/// `c` (in lanes) in dt, q = p dt: e^q and the weights of the start, midpoint and end
/// inputs, as [`Analog::mode_coefficients`] forms them.
#[inline(always)]
fn lane_constants(c: &[(F64x2, F64x2)], dt: f64, q: [C; MODES]) -> ([C; MODES], [[C; 3]; MODES]) {
    let dtv = F64x2::splat(dt);
    let mut f = c[c.len() - 1];
    for n in (0..c.len() - 1).rev() {
        f = (f.0 * dtv + c[n].0, f.1 * dtv + c[n].1);
    }
    constants_from_phi3(f, dt, q)
}

/// phi3 of the second section's series ([`STEEP_TERMS`] = 12 terms) in dt by Estrin's
/// scheme: the pairs c_2k + c_2k+1 dt, then pairs of those in dt^2, then in dt^4 and dt^8.
/// Four dependent multiply-adds instead of Horner's eleven (the sum is latency-bound: the
/// constants are formed at every electrical sub-step); the same terms, rounded otherwise.
#[inline(always)]
fn estrin_phi3(c: &[(F64x2, F64x2); STEEP_TERMS], dt: f64) -> (F64x2, F64x2) {
    let d1 = F64x2::splat(dt);
    let d2 = d1 * d1;
    let d4 = d2 * d2;
    let d8 = d4 * d4;
    let p: [(F64x2, F64x2); 6] = std::array::from_fn(|k| {
        (
            c[2 * k].0 + c[2 * k + 1].0 * d1,
            c[2 * k].1 + c[2 * k + 1].1 * d1,
        )
    });
    let q: [(F64x2, F64x2); 3] = std::array::from_fn(|j| {
        (
            p[2 * j].0 + p[2 * j + 1].0 * d2,
            p[2 * j].1 + p[2 * j + 1].1 * d2,
        )
    });
    let r0 = (q[0].0 + q[1].0 * d4, q[0].1 + q[1].1 * d4);
    (r0.0 + q[2].0 * d8, r0.1 + q[2].1 * d8)
}

/// e^q and the weights of the start, midpoint and end inputs of two modes, a mode per lane,
/// from phi3 `f` (lanes): phi2 = 1/2 + q phi3, phi1 = 1 + q phi2, e^q = 1 + q phi1.
#[inline(always)]
fn constants_from_phi3(f: (F64x2, F64x2), dt: f64, q: [C; MODES]) -> ([C; MODES], [[C; 3]; MODES]) {
    let q = (F64x2::new(q[0].re, q[1].re), F64x2::new(q[0].im, q[1].im));
    let dtv = F64x2::splat(dt);
    let (half, one, zero) = (F64x2::splat(0.5), F64x2::splat(1.0), F64x2::splat(0.0));
    let (three, four, eight) = (F64x2::splat(3.0), F64x2::splat(4.0), F64x2::splat(8.0));
    let m = mul_lanes(q, f);
    let phi2 = (m.0 + half, m.1 + zero);
    let m = mul_lanes(q, phi2);
    let phi1 = (m.0 + one, m.1 + zero);
    let phi3 = f;
    let m = mul_lanes(q, phi1);
    let rq = (m.0 + one, m.1 + zero);
    let part = |g: &dyn Fn(F64x2, F64x2, F64x2) -> F64x2| {
        (
            g(phi1.0, phi2.0, phi3.0) * dtv,
            g(phi1.1, phi2.1, phi3.1) * dtv,
        )
    };
    let a0 = part(&|p1, p2, p3| p1 - p2 * three + p3 * four);
    let a1 = part(&|_, p2, p3| p2 * four - p3 * eight);
    let a2 = part(&|_, p2, p3| p3 * four - p2);
    let lane = |v: (F64x2, F64x2), k: usize| {
        if k == 0 {
            C::new(v.0.lo(), v.1.lo())
        } else {
            C::new(v.0.hi(), v.1.hi())
        }
    };
    (
        std::array::from_fn(|k| lane(rq, k)),
        std::array::from_fn(|k| [lane(a0, k), lane(a1, k), lane(a2, k)]),
    )
}

/// The modal states' step with the constants of `a` and the stage inputs `u`: per input
/// independent, so the compiler forms it over the inputs in vector lanes.
///
/// Compiled for the x86-64 baseline (SSE2, two inputs a lane pair) and for AVX2 (four),
/// the version the CPU runs chosen once at run time (`multiversion`). The compiler
/// contracts no multiplication and addition into a fused multiply-add unless told, so
/// both compute each input by the same operations in the same order: the same states to
/// the bit.
#[multiversion::multiversion(targets("x86_64+avx2"))]
fn step_states(a: &mut Analog, stages: &Stages) {
    // The stage inputs read where they are (a copy of them was a call to memcpy).
    let u = |k: usize, i: usize| stages.u[k][i].get();
    let um: [f64; INPUTS] = std::array::from_fn(|i| 0.5 * (u(1, i) + u(2, i)));
    let u0: [f64; INPUTS] = std::array::from_fn(|i| u(0, i));
    let u1: [f64; INPUTS] = std::array::from_fn(|i| u(3, i));
    for k in 0..MODES {
        let (e, c) = (a.rq[k], a.coef[k]);
        let (re, im) = (&mut a.re[k], &mut a.im[k]);
        for i in 0..INPUTS {
            let (zr, zi) = (re[i], im[i]);
            re[i] = e.re * zr - e.im * zi + c[0].re * u0[i] + c[1].re * um[i] + c[2].re * u1[i];
            im[i] = e.re * zi + e.im * zr + c[0].im * u0[i] + c[1].im * um[i] + c[2].im * u1[i];
        }
    }
    // The second section's states: the two steep inputs in the lanes of a vector (per
    // lane the operations of the loop above, in its order).
    let st = &mut a.steep;
    let [i0, i1] = STEEP_INPUTS;
    let pair = |v: &[f64; INPUTS]| F64x2::new(v[i0], v[i1]);
    let (u0, um, u1) = (pair(&u0), pair(&um), pair(&u1));
    for k in 0..MODES {
        let (e, c) = (st.rq[k], st.coef[k]);
        let sp = F64x2::splat;
        let (zr, zi) = (F64x2::load(&st.re[k]), F64x2::load(&st.im[k]));
        let re =
            sp(e.re) * zr - sp(e.im) * zi + sp(c[0].re) * u0 + sp(c[1].re) * um + sp(c[2].re) * u1;
        let im =
            sp(e.re) * zi + sp(e.im) * zr + sp(c[0].im) * u0 + sp(c[1].im) * um + sp(c[2].im) * u1;
        st.re[k] = [re.lo(), re.hi()];
        st.im[k] = [im.lo(), im.hi()];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both modes' constants at once give each mode's own, to the bit, over the sub-step
    /// lengths the series takes (|p dt| <= 1).
    #[test]
    fn constants_in_lanes_equal_those_of_one_mode() {
        let mut a = Analog::new(12_800.0);
        let limit = 1.0 / (2.0 * PI * 12_800.0);
        for j in 0..=1000 {
            let dt = limit * j as f64 / 1000.0;
            a.coefficients(dt);
            for k in 0..MODES {
                let (rq, coef) = a.mode_coefficients(k, a.p[k].scale(dt), dt);
                let bits = |c: C| (c.re.to_bits(), c.im.to_bits());
                assert_eq!(bits(a.rq[k]), bits(rq), "dt {dt}, mode {k}");
                for (x, y) in a.coef[k].iter().zip(coef) {
                    assert_eq!(bits(*x), bits(y), "dt {dt}, mode {k}");
                }
            }
        }
    }

    /// The torque's and v_ab's filter is the product of the two Butterworth sections:
    /// its modal response against the analytic magnitude, unit gain at DC.
    #[test]
    fn the_steep_inputs_pass_both_sections() {
        let fc = 12_800.0;
        let a = Analog::new(fc);
        for f in [
            0.0, 40.0, 2000.0, 5120.0, 12_800.0, 38_400.0, 97_600.0, 100_000.0,
        ] {
            let (re, im) = a.steep_response(f);
            let want =
                butterworth_magnitude(f, fc) * butterworth_magnitude(f, STEEP_CUTOFF_RATIO * fc);
            let got = (re * re + im * im).sqrt();
            assert!(
                (got / want - 1.0).abs() < 1e-9,
                "{f} Hz: {got} against {want}"
            );
        }
        let db = 20.0 * butterworth_magnitude(100_000.0, fc).log10()
            + 20.0 * butterworth_magnitude(100_000.0, STEEP_CUTOFF_RATIO * fc).log10();
        assert!((db + 104.7).abs() < 0.05, "{db}");
    }

    /// Whichever version of the states' step the CPU runs (AVX2 where it has it), the
    /// states are those of the update written out input by input, to the bit.
    #[test]
    fn states_step_as_written_to_the_bit() {
        let mut a = Analog::new(12_800.0);
        a.settle(&[1.0, -2.0, 0.5, 3.0, 0.8, 12.0, 300.0, 40.0]);
        let stages = Stages::default();
        for n in 0..50 {
            let dt = 1e-7 + 2e-7 * n as f64;
            let u: [[f64; INPUTS]; 4] = std::array::from_fn(|k| {
                std::array::from_fn(|i| {
                    ((n * 31 + k * 7 + i * 3) as f64 * 0.61).sin() * (i + 1) as f64
                })
            });
            for s in u {
                stages.record(s);
            }
            let before = a.clone();
            a.advance(dt, &stages);
            for k in 0..MODES {
                let (e, c) = (a.rq[k], a.coef[k]);
                // Input i's four stage values.
                let stage = |i: usize| u.map(|s| s[i]);
                for i in 0..INPUTS {
                    let [u0, ua, ub, u1] = stage(i);
                    let um = 0.5 * (ua + ub);
                    let (zr, zi) = (before.re[k][i], before.im[k][i]);
                    let re = e.re * zr - e.im * zi + c[0].re * u0 + c[1].re * um + c[2].re * u1;
                    let im = e.re * zi + e.im * zr + c[0].im * u0 + c[1].im * um + c[2].im * u1;
                    assert_eq!(
                        a.re[k][i].to_bits(),
                        re.to_bits(),
                        "step {n}, mode {k}, input {i}"
                    );
                    assert_eq!(
                        a.im[k][i].to_bits(),
                        im.to_bits(),
                        "step {n}, mode {k}, input {i}"
                    );
                }
            }
        }
    }

    /// The step equals the exact solution for an input quadratic over each step (a fine
    /// RK4 of the modal equations as the reference), for short and long steps, and a
    /// settled filter stays where it is.
    #[test]
    fn step_is_exact_for_a_quadratic_input() {
        let fc = 12_800.0;
        let mut a = Analog::new(fc);
        let u0 = [1.0, -2.0, 0.5, 3.0, 0.8, 12.0, 300.0, 40.0];
        a.settle(&u0);
        let stages = Stages::default();
        for _ in 0..4 {
            stages.record(u0);
        }
        a.advance(3e-6, &stages);
        for (i, u) in u0.iter().enumerate() {
            assert!((a.output(i) - u).abs() < 1e-13 * u.abs().max(1.0));
        }
        let mut z: Vec<(C, C)> = (0..MODES * INPUTS)
            .map(|j| {
                (
                    C::new(a.re[j / INPUTS][j % INPUTS], a.im[j / INPUTS][j % INPUTS]),
                    C::new(0.0, 0.0),
                )
            })
            .collect();
        let mut t = 0.0;
        // Steps from a nanosecond to past |p dt| = 1 (the closed forms).
        for (n, dt) in [1e-9, 2.1e-6, 7.3e-6, 9.765625e-6, 1.5e-5, 4e-7]
            .iter()
            .enumerate()
        {
            let dt = *dt;
            // A quadratic per step, different per input.
            let u = |i: usize, s: f64| {
                let x = s / dt;
                (i as f64 + 1.0) * (1.0 + 0.3 * n as f64) + 5.0 * x - 3.0 * x * x * (i as f64 - 3.5)
            };
            let stage: [[f64; INPUTS]; 4] =
                [0.0, 0.5, 0.5, 1.0].map(|x| std::array::from_fn(|i| u(i, x * dt)));
            for s in stage {
                stages.record(s);
            }
            a.advance(dt, &stages);
            // Reference: RK4 with 2000 sub-steps of z' = p z + u.
            let m = 2000;
            let hs = dt / m as f64;
            for (j, (zj, _)) in z.iter_mut().enumerate() {
                let (k, i) = (j / INPUTS, j % INPUTS);
                let p = a.p[k];
                let f = |s: f64, z: C| p.mul(z).add(C::new(u(i, s), 0.0));
                for r in 0..m {
                    let s = r as f64 * hs;
                    let k1 = f(s, *zj);
                    let k2 = f(s + 0.5 * hs, zj.add(k1.scale(0.5 * hs)));
                    let k3 = f(s + 0.5 * hs, zj.add(k2.scale(0.5 * hs)));
                    let k4 = f(s + hs, zj.add(k3.scale(hs)));
                    *zj = zj.add(
                        k1.add(k2.scale(2.0))
                            .add(k3.scale(2.0))
                            .add(k4)
                            .scale(hs / 6.0),
                    );
                }
            }
            t += dt;
            for (j, (zj, _)) in z.iter().enumerate() {
                let (k, i) = (j / INPUTS, j % INPUTS);
                // The series of phi3 is cut at 1e-8 of it.
                let scale = 1e-8 * (zj.re.abs() + zj.im.abs()).max(1e-6);
                assert!(
                    (a.re[k][i] - zj.re).abs() < scale && (a.im[k][i] - zj.im).abs() < scale,
                    "t {t}, dt {dt}, mode {k}, input {i}: {} {} vs {} {}",
                    a.re[k][i],
                    a.im[k][i],
                    zj.re,
                    zj.im
                );
            }
        }
    }
}
