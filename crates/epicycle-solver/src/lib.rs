//! # epicycle-solver
//!
//! A fixed-step classical Runge-Kutta integrator ("ode4") for piecewise-smooth systems,
//! the [`Hybrid`] trait. Between discrete events the system is smooth and RK4 keeps its
//! fourth order. Two kinds of events interrupt the smooth flow:
//!
//! - **scheduled events** (PWM switching instants, controller samples, fault times): the
//!   system announces the next one with [`Hybrid::next_event`]; the stepper shortens the
//!   step so that it ends exactly there and then calls [`Hybrid::on_event`]. No event is
//!   ever sampled at the solver step.
//! - **state events** (a diode current reaching zero, a floating terminal voltage reaching
//!   a rail): the system writes guard values with [`Hybrid::guards`], all positive while
//!   its present discrete mode is valid. When a guard is positive at the start of a step
//!   and non-positive at its end (or exactly zero at the start, for a mode entered at its
//!   boundary, and negative at the end), the stepper locates the crossing by re-integrating from
//!   the step start (Illinois regula falsi on the step length, to a time tolerance), moves
//!   the state there, calls [`Hybrid::on_guard`] and continues.
//!
//! [`Rk4`] holds all buffers; [`Rk4::advance`] never allocates.
//!
//! ```
//! use epicycle_solver::{Hybrid, Rk4};
//! struct Decay;
//! impl Hybrid for Decay {
//!     fn dim(&self) -> usize { 1 }
//!     fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) { dx[0] = -x[0]; }
//!     fn next_event(&self, _t: f64) -> f64 { f64::INFINITY }
//!     fn on_event(&mut self, _t: f64, _x: &mut [f64]) {}
//! }
//! let mut sys = Decay;
//! let mut rk = Rk4::new(1, 0, 1e-3);
//! let mut x = [1.0];
//! let t = rk.advance(&mut sys, 0.0, &mut x, 1.0);
//! assert_eq!(t, 1.0);
//! assert!((x[0] - (-1.0f64).exp()).abs() < 1e-12);
//! ```

// Index loops over the three phases and the state vector read like the equations.
#![allow(clippy::needless_range_loop)]

/// A piecewise-smooth system: smooth between discrete events.
pub trait Hybrid {
    /// Number of continuous states.
    fn dim(&self) -> usize;
    /// State derivative in the current discrete mode. Must not allocate.
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]);
    /// Time of the next scheduled discrete event (PWM edge, controller sample, fault)
    /// strictly after `t`; `f64::INFINITY` if none.
    fn next_event(&self, t: f64) -> f64;
    /// Apply the discrete update due at scheduled time `t` (may modify the state).
    fn on_event(&mut self, t: f64, x: &mut [f64]);
    /// State events: write the guard values into `g` (positive while the present mode is
    /// valid) and return how many were written. A guard that goes from positive to zero or
    /// negative over a step, or from exactly zero to negative, marks a crossing. Default: none.
    fn guards(&self, _t: f64, _x: &[f64], _g: &mut [f64]) -> usize {
        0
    }
    /// Apply the mode change of guard `i` at its located crossing (`x` is the state there).
    fn on_guard(&mut self, _t: f64, _x: &mut [f64], _i: usize) {}
}

/// Statistics of an integration, for diagnostics and benchmarks.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted RK4 steps (full or shortened).
    pub steps: u64,
    /// Right-hand-side evaluations, including those spent locating guard crossings.
    pub rhs_evals: u64,
    /// Scheduled events applied.
    pub events: u64,
    /// Guard crossings located.
    pub crossings: u64,
}

/// Fixed-step RK4 with event splitting and guard location. All buffers preallocated.
#[derive(Debug, Clone)]
pub struct Rk4 {
    h: f64,
    /// Time tolerance of a located guard crossing [s].
    pub guard_tol: f64,
    n: usize,
    ng: usize,
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    tmp: Vec<f64>,
    x0: Vec<f64>,
    g0: Vec<f64>,
    g1: Vec<f64>,
    /// Counters since construction.
    pub stats: Stats,
}

impl Rk4 {
    /// A stepper for `dim` states, at most `max_guards` guards, nominal step `h` [s].
    /// A non-positive or non-finite `h` is replaced by 1e-5 s.
    pub fn new(dim: usize, max_guards: usize, h: f64) -> Self {
        let h = if h.is_finite() && h > 0.0 { h } else { 1e-5 };
        let v = || vec![0.0; dim];
        Self {
            h,
            guard_tol: 1e-10,
            n: dim,
            ng: max_guards,
            k1: v(),
            k2: v(),
            k3: v(),
            k4: v(),
            tmp: v(),
            x0: v(),
            g0: vec![0.0; max_guards],
            g1: vec![0.0; max_guards],
            stats: Stats::default(),
        }
    }

    /// The nominal step [s].
    pub fn step(&self) -> f64 {
        self.h
    }

    /// One RK4 step of length `dt` from (`t`, `x0`) into `x`.
    fn rk4<S: Hybrid + ?Sized>(&mut self, sys: &S, t: f64, dt: f64, x: &mut [f64]) {
        let x0 = &self.x0;
        sys.rhs(t, x0, &mut self.k1);
        rk4_stage(&mut self.tmp, x0, &self.k1, 0.5 * dt);
        sys.rhs(t + 0.5 * dt, &self.tmp, &mut self.k2);
        rk4_stage(&mut self.tmp, x0, &self.k2, 0.5 * dt);
        sys.rhs(t + 0.5 * dt, &self.tmp, &mut self.k3);
        rk4_stage(&mut self.tmp, x0, &self.k3, dt);
        sys.rhs(t + dt, &self.tmp, &mut self.k4);
        // `x` may hold a trial state of the guard search: restart from x0.
        x.copy_from_slice(x0);
        rk4_update(x, [&self.k1, &self.k2, &self.k3, &self.k4], dt);
        self.stats.rhs_evals += 4;
    }

    /// Integrate from `t` to `t_end`, applying every scheduled event and located guard
    /// crossing on the way. Returns the time reached: `t_end`, or, if a step produced a
    /// non-finite state, the start time of that step (then `x` holds the non-finite values).
    pub fn advance<S: Hybrid + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &mut [f64],
        t_end: f64,
    ) -> f64 {
        self.advance_observed(sys, t, x, t_end, |_, _, _| {})
    }

    /// [`Rk4::advance`], calling `observe(sys, t, x)` at the end of every step (after the
    /// event or the mode change that ended it): a caller sees the solution at every
    /// switching instant without stopping the integration there itself.
    pub fn advance_observed<S: Hybrid + ?Sized>(
        &mut self,
        sys: &mut S,
        mut t: f64,
        x: &mut [f64],
        t_end: f64,
        mut observe: impl FnMut(&S, f64, &[f64]),
    ) -> f64 {
        debug_assert_eq!(sys.dim(), self.n);
        let eps = 1e-12 * t_end.abs().max(1.0);
        while t < t_end - eps {
            let mut t_ev = sys.next_event(t);
            if t_ev <= t {
                // A system that breaks the contract (event not strictly after t): ignore
                // the event rather than loop forever.
                debug_assert!(false, "next_event({t}) returned {t_ev}, not after t");
                t_ev = f64::INFINITY;
            }
            let mut te = t + self.h;
            // Do not leave a sliver before t_end (but never step over an event: below).
            if t_end - te < eps {
                te = t_end;
            }
            let scheduled = t_ev <= te;
            if scheduled {
                te = t_ev;
            }
            self.x0.copy_from_slice(x);
            let ng = sys.guards(t, &self.x0, &mut self.g0).min(self.ng);
            let dt = te - t;
            self.rk4(&*sys, t, dt, x);
            self.stats.steps += 1;
            if !x.iter().all(|v| v.is_finite()) {
                return t;
            }
            if ng > 0 {
                sys.guards(te, x, &mut self.g1);
                if crossed(&self.g0[..ng], &self.g1[..ng]).is_some() {
                    let (tc, i) = self.locate(&*sys, t, dt, ng, x);
                    t = tc;
                    sys.on_guard(t, x, i);
                    self.stats.crossings += 1;
                    observe(&*sys, t, x);
                    continue;
                }
            }
            t = te;
            if scheduled {
                sys.on_event(t, x);
                self.stats.events += 1;
            }
            observe(&*sys, t, x);
        }
        t
    }

    /// Locate the earliest guard crossing within (t, t + dt]: returns its time and index,
    /// with `x` set to the state just past the crossing (guard non-positive there).
    fn locate<S: Hybrid + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        dt: f64,
        ng: usize,
        x: &mut [f64],
    ) -> (f64, usize) {
        // Bracket [a, b] on the step length; Illinois regula falsi on the smallest guard
        // among those that were non-negative at the step start.
        let eligible_min = |g0: &[f64], g: &[f64]| {
            let mut m = f64::INFINITY;
            for i in 0..ng {
                if g0[i] >= 0.0 {
                    m = m.min(g[i]);
                }
            }
            m
        };
        let mut a = 0.0;
        let mut b = dt;
        let mut ib = crossed(&self.g0[..ng], &self.g1[..ng]).unwrap_or(0);
        let mut fa = eligible_min(&self.g0[..ng], &self.g0[..ng]);
        let mut fb = eligible_min(&self.g0[..ng], &self.g1[..ng]);
        let mut side = 0i8;
        let mut iters = 0;
        while b - a > self.guard_tol && iters < 100 {
            iters += 1;
            let mut c = if fa.is_finite() && fb.is_finite() && fa != fb {
                b - fb * (b - a) / (fb - fa)
            } else {
                0.5 * (a + b)
            };
            // Keep the trial point well inside the bracket.
            let lo = a + 0.01 * (b - a);
            let hi = b - 0.01 * (b - a);
            if !(c > lo && c < hi) {
                c = 0.5 * (a + b);
            }
            self.rk4(sys, t, c, x);
            sys.guards(t + c, x, &mut self.g1);
            let fc = eligible_min(&self.g0[..ng], &self.g1[..ng]);
            if let Some(i) = crossed(&self.g0[..ng], &self.g1[..ng]) {
                b = c;
                fb = fc;
                ib = i;
                if side == -1 {
                    fa *= 0.5;
                }
                side = -1;
            } else {
                a = c;
                fa = fc;
                if side == 1 {
                    fb *= 0.5;
                }
                side = 1;
            }
        }
        self.rk4(sys, t, b, x);
        (t + b, ib)
    }
}

/// An RK4 stage state: `y = x0 + c k`, over the length of `y` (which the other slices must
/// have at least). Shared by [`Rk4`] and by steppers that run the classical stages
/// themselves; slices of one checked length keep the loop free of bounds checks, so it
/// vectorises.
#[inline]
pub fn rk4_stage(y: &mut [f64], x0: &[f64], k: &[f64], c: f64) {
    let n = y.len();
    let (x0, k) = (&x0[..n], &k[..n]);
    for i in 0..n {
        y[i] = x0[i] + c * k[i];
    }
}

/// The RK4 update in place: `x += dt / 6 (k1 + 2 (k2 + k3) + k4)`, over the length of `x`
/// (`x` holds the step's start state).
#[inline]
pub fn rk4_update(x: &mut [f64], [k1, k2, k3, k4]: [&[f64]; 4], dt: f64) {
    let n = x.len();
    let (k1, k2, k3, k4) = (&k1[..n], &k2[..n], &k3[..n], &k4[..n]);
    for i in 0..n {
        x[i] += dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
    }
}

/// The first guard that crossed between `g0` (step start) and `g1` (step end): positive to
/// non-positive, or zero to negative (a mode entered exactly at its boundary).
#[inline]
fn crossed(g0: &[f64], g1: &[f64]) -> Option<usize> {
    let mut best: Option<(f64, usize)> = None;
    for i in 0..g0.len() {
        if (g0[i] > 0.0 && g1[i] <= 0.0) || (g0[i] == 0.0 && g1[i] < 0.0) {
            // Prefer the guard that went furthest past zero, relative to its start.
            let depth = g1[i] / (g0[i] - g1[i]).max(f64::MIN_POSITIVE);
            if best.is_none_or(|(d, _)| depth < d) {
                best = Some((depth, i));
            }
        }
    }
    best.map(|(_, i)| i)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Harmonic oscillator x'' = -x.
    struct Osc;
    impl Hybrid for Osc {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
            dx[0] = x[1];
            dx[1] = -x[0];
        }
        fn next_event(&self, _t: f64) -> f64 {
            f64::INFINITY
        }
        fn on_event(&mut self, _t: f64, _x: &mut [f64]) {}
    }

    #[test]
    fn fourth_order_on_a_linear_ode() {
        let err = |h: f64| {
            let mut rk = Rk4::new(2, 0, h);
            let mut x = [1.0, 0.0];
            rk.advance(&mut Osc, 0.0, &mut x, 2.0);
            ((x[0] - 2f64.cos()).powi(2) + (x[1] + 2f64.sin()).powi(2)).sqrt()
        };
        let (e1, e2) = (err(0.02), err(0.01));
        let order = (e1 / e2).log2();
        assert!((order - 4.0).abs() < 0.1, "observed order {order}");
    }

    /// Integrates dx/dt = 1 and adds 1 to x at scheduled times 0.0123 k; records times.
    struct Kicks {
        period: f64,
        seen: Vec<f64>,
    }
    impl Hybrid for Kicks {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, _x: &[f64], dx: &mut [f64]) {
            dx[0] = 1.0;
        }
        fn next_event(&self, t: f64) -> f64 {
            let mut n = (t / self.period).floor() + 1.0;
            while n * self.period <= t {
                n += 1.0;
            }
            n * self.period
        }
        fn on_event(&mut self, t: f64, x: &mut [f64]) {
            self.seen.push(t);
            x[0] += 1.0;
        }
    }

    #[test]
    fn an_event_just_before_the_end_is_not_stepped_over() {
        // Events every 5e-5 s, steps of 1e-5 s, output every 5e-5 s: the event and the
        // output times differ by rounding only; every event must be seen, in time.
        let mut s = Kicks {
            period: 5e-5,
            seen: Vec::new(),
        };
        let mut rk = Rk4::new(1, 0, 1e-5);
        let mut x = [0.0];
        let mut t = 0.0;
        for k in 1..=400 {
            t = rk.advance(&mut s, t, &mut x, k as f64 * 5e-5);
        }
        assert!(s.seen.len() >= 399, "{}", s.seen.len());
        for (k, t) in s.seen.iter().enumerate() {
            assert!(
                (t - 5e-5 * (k + 1) as f64).abs() < 1e-15,
                "event {k} at {t}"
            );
        }
    }

    #[test]
    fn scheduled_events_are_hit_exactly() {
        let mut s = Kicks {
            period: 0.0123,
            seen: Vec::new(),
        };
        let mut rk = Rk4::new(1, 0, 0.005);
        let mut x = [0.0];
        rk.advance(&mut s, 0.0, &mut x, 0.1);
        assert_eq!(s.seen.len(), 8);
        for (k, t) in s.seen.iter().enumerate() {
            assert!((t - 0.0123 * (k + 1) as f64).abs() < 1e-15);
        }
        assert!((x[0] - (0.1 + 8.0)).abs() < 1e-12);
    }

    /// A ball falling under gravity bouncing with restitution 1: x'' = -1, guard x.
    struct Ball {
        hits: Vec<f64>,
    }
    impl Hybrid for Ball {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
            dx[0] = x[1];
            dx[1] = -1.0;
        }
        fn next_event(&self, _t: f64) -> f64 {
            f64::INFINITY
        }
        fn on_event(&mut self, _t: f64, _x: &mut [f64]) {}
        fn guards(&self, _t: f64, x: &[f64], g: &mut [f64]) -> usize {
            // Positive above the floor while falling; inactive (1.0) when rising.
            g[0] = if x[1] < 0.0 { x[0] } else { 1.0 };
            1
        }
        fn on_guard(&mut self, t: f64, x: &mut [f64], _i: usize) {
            self.hits.push(t);
            x[1] = -x[1];
        }
    }

    #[test]
    fn guard_crossings_are_located() {
        // From height 0.5 at rest: hits at sqrt(1) = 1, then every 2 s.
        let mut b = Ball { hits: Vec::new() };
        let mut rk = Rk4::new(2, 1, 0.0137);
        let mut x = [0.5, 0.0];
        rk.advance(&mut b, 0.0, &mut x, 5.5);
        assert_eq!(b.hits.len(), 3, "{:?}", b.hits);
        for (k, t) in b.hits.iter().enumerate() {
            assert!((t - (1.0 + 2.0 * k as f64)).abs() < 1e-9, "hit {k} at {t}");
        }
        // The motion is a polynomial of degree 2: RK4 is exact, so is the state.
        let tau: f64 = 5.5 - 5.0;
        assert!((x[0] - (tau - 0.5 * tau * tau)).abs() < 1e-8, "{x:?}");
    }
}
