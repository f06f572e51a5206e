//! The drive test harness: the motor on a rigid inertia with a load torque, no gearbox.
//!
//! State `x = [i_s_alpha, i_s_beta, psi_r_alpha, psi_r_beta, w_m, theta_m]` (A, Wb,
//! rad/s, rad). `J dw_m/dt = T_e - T_L - B w_m` with `J` = rotor + load inertia, `T_L` a
//! piecewise-constant load torque (positive opposes positive rotation). With a fixed speed
//! the shaft turns at that speed whatever the torque (torque-slip studies).

use crate::error::DriveError;
use crate::fault::Fault;
use crate::supply::{DriveChain, DriveOutputs};
use epicycle_params::{Checked, SupplyKind};
use epicycle_solver::{Hybrid, Rk4};

/// Dimension of the harness state.
pub(crate) const DIM: usize = 6;

/// Motor + supply on an inertia with a load.
pub struct Harness {
    /// The drive chain.
    pub chain: DriveChain,
    /// Total inertia: rotor + load [kg m^2].
    pub inertia: f64,
    /// Viscous friction [N m s/rad].
    pub friction: f64,
    /// Shaft held at this speed [rad/s] if set.
    pub fixed_speed: Option<f64>,
    load: f64,
    /// Load torque steps (time [s], torque [N m]), sorted.
    pub load_steps: Vec<(f64, f64)>,
    /// Speed reference steps (time [s], speed [rad/s]), sorted.
    pub speed_steps: Vec<(f64, f64)>,
}

/// One recorded sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time [s].
    pub t: f64,
    /// Shaft speed [rad/s].
    pub w_m: f64,
    /// Load torque [N m].
    pub load: f64,
    /// Speed reference [rad/s].
    pub w_ref: f64,
    /// The drive's signals.
    pub out: DriveOutputs,
}

impl Harness {
    /// Dimension of the harness state: the chain's four, the shaft speed and angle.
    pub const DIM: usize = DIM;

    /// The motor of `cfg` with the load inertia `cfg.load.inertia_kg_m2` on its shaft.
    pub fn new(cfg: &Checked, supply: SupplyKind, faults: Vec<Fault>) -> Result<Self, DriveError> {
        let j = cfg.motor.rotor_inertia_kg_m2 + cfg.load.inertia_kg_m2.max(0.0);
        let chain = DriveChain::new(&cfg.motor, &cfg.drive, supply, j, faults)?;
        let friction = chain.motor.friction;
        Ok(Self::with_chain(chain, j, friction))
    }

    /// A harness around an existing chain.
    pub fn with_chain(chain: DriveChain, inertia: f64, friction: f64) -> Self {
        Self {
            chain,
            inertia,
            friction,
            fixed_speed: None,
            load: 0.0,
            load_steps: Vec::new(),
            speed_steps: Vec::new(),
        }
    }

    /// Present load torque [N m].
    pub fn load(&self) -> f64 {
        self.load
    }

    /// Initial state at shaft speed `w0` [rad/s] (RFOC starts magnetised), with the
    /// schedules and the chain's first event applied at t = 0.
    pub fn start(&mut self, w0: f64) -> [f64; DIM] {
        let mut x = [0.0; DIM];
        let w = self.fixed_speed.unwrap_or(w0);
        x[4] = w;
        self.chain.premagnetize(&mut x[..4], w);
        self.apply_schedules(0.0);
        let (w, th) = (x[4], x[5]);
        self.chain.on_event(0.0, &mut x[..4], w, th);
        x
    }

    fn apply_schedules(&mut self, t: f64) {
        for &(ts, v) in &self.load_steps {
            if ts <= t + 1e-12 {
                self.load = v;
            }
        }
        let mut r = None;
        for &(ts, v) in &self.speed_steps {
            if ts <= t + 1e-12 {
                r = Some(v);
            }
        }
        if let Some(v) = r {
            self.chain.set_speed_ref(v);
        }
    }

    /// The recorded signals.
    pub fn sample(&self, t: f64, x: &[f64]) -> Sample {
        Sample {
            t,
            w_m: x[4],
            load: self.load,
            w_ref: self.chain.speed_ref(),
            out: self.chain.outputs(t, &x[..4], x[4]),
        }
    }

    /// Integrate from 0 to `t_end` with step `h`, recording every `dt_rec` seconds
    /// (rounded to a whole number of steps... of `dt_rec`; recording is at exact times).
    pub fn run(
        &mut self,
        w0: f64,
        t_end: f64,
        h: f64,
        dt_rec: f64,
    ) -> (Vec<Sample>, epicycle_solver::Stats) {
        self.run_until(
            w0,
            t_end,
            h,
            dt_rec,
            &std::sync::atomic::AtomicBool::new(false),
        )
    }

    /// [`Harness::run`] that ends early, after the sample under way, once `stop` is set
    /// (checked at every recorded sample); the samples so far are returned.
    pub fn run_until(
        &mut self,
        w0: f64,
        t_end: f64,
        h: f64,
        dt_rec: f64,
        stop: &std::sync::atomic::AtomicBool,
    ) -> (Vec<Sample>, epicycle_solver::Stats) {
        let mut x = self.start(w0);
        let mut rk = Rk4::new(DIM, DriveChain::N_GUARDS, h);
        let n = (t_end / dt_rec).round().max(1.0) as usize;
        let mut out = Vec::with_capacity(n + 1);
        out.push(self.sample(0.0, &x));
        let mut t = 0.0;
        for k in 1..=n {
            let te = k as f64 * dt_rec;
            t = rk.advance(self, t, &mut x, te);
            if !x.iter().all(|v| v.is_finite()) {
                break;
            }
            out.push(self.sample(t, &x));
            if stop.load(std::sync::atomic::Ordering::Relaxed) {
                break;
            }
        }
        (out, rk.stats)
    }
}

impl Hybrid for Harness {
    fn dim(&self) -> usize {
        DIM
    }

    #[inline]
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        let w = x[4];
        let te = self.chain.rhs(t, &x[..4], w, &mut dx[..4]);
        dx[4] = if self.fixed_speed.is_some() {
            0.0
        } else {
            (te - self.load - self.friction * w) / self.inertia
        };
        dx[5] = w;
    }

    fn next_event(&self, t: f64) -> f64 {
        let mut n = self.chain.next_event(t);
        for &(ts, _) in self.load_steps.iter().chain(self.speed_steps.iter()) {
            if ts > t + 1e-12 {
                n = n.min(ts);
            }
        }
        n
    }

    fn on_event(&mut self, t: f64, x: &mut [f64]) {
        self.apply_schedules(t);
        let (w, th) = (x[4], x[5]);
        self.chain.on_event(t, &mut x[..4], w, th);
    }

    fn guards(&self, _t: f64, x: &[f64], g: &mut [f64]) -> usize {
        self.chain.guards(&x[..4], x[4], g)
    }

    fn on_guard(&mut self, t: f64, x: &mut [f64], i: usize) {
        let w = x[4];
        self.chain.on_guard(t, &mut x[..4], w, i);
    }
}
