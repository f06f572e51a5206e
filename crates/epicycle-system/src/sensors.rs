//! The measurement sensors of the parameter file (`[[sensors]]`): what a transducer on the
//! test rig would record, each a channel named after it (`docs/sensors.md`).
//!
//! An accelerometer fixed on the ring at the angle theta_s of the fixed frame, measuring
//! along the unit vector e (radial or tangential at its position), records
//!
//! ```text
//! a(t) = 1/m_p sum_n w(phi_n(t) - theta_s) g_n F_rn(t) c_e  +  a_ring(t) . e
//! y(t) = S / g  (H_hp * H * a)(t)   [mV]
//! ```
//!
//! - phi_n = psi_n + theta_c is planet n's angle in the fixed frame (psi_n its angle on
//!   the carrier, theta_c the carrier's rotation);
//! - w is the transmission-path window of the angular distance ([`Window`]), g_n the
//!   planet's path gain, F_rn its ring-planet mesh force, m_p the path's effective mass;
//! - c_e is the component along the sensor's axis of the unit force on the ring at the
//!   contact: the force on the ring acts along (sin a_r) radial + (-cos a_r) tangential at
//!   the planet (a_r the ring-planet working pressure angle), and the path carries each
//!   component to the same axis at the sensor;
//! - a_ring . e is the ring body's fixed-frame acceleration along the sensor's axis;
//! - H is the mounted resonance, H(s) = w_n^2 / (s^2 + 2 zeta w_n s + w_n^2) (a
//!   base-excited seismic transducer: |H| = 1 / sqrt((1 - r^2)^2 + (2 zeta r)^2),
//!   r = f / f_n), discretised on the solver grid by the bilinear transform prewarped at
//!   f_n ([`Resonator`]), and S the sensitivity;
//! - H_hp is the low-frequency high-pass of the piezoelectric element's discharge and the
//!   AC coupling, H_hp(s) = s / (s + w_c) (|H_hp| = f / sqrt(f^2 + f_c^2), f_c =
//!   `high_pass_hz`, none for a DC-coupled sensor), discretised by the bilinear transform
//!   prewarped at f_c ([`HighPassFilter`]).
//!
//! An encoder of L lines on a shaft of angle theta(t) gives an edge each time theta crosses
//! a line, k 2 pi / L. A counter timestamps each edge with its clock of f_c Hz, t_k =
//! floor(f_c t_edge) / f_c (exact without a clock), and the instantaneous angular speed
//! (IAS) of the interval between two edges is, by the elapsed-time method,
//!
//! ```text
//! w_k = (2 pi / L) / (t_k - t_{k-1})   [rpm recorded]
//! ```
//!
//! The edge is located between two grid points by linear interpolation of the shaft angle
//! ([`Encoder`]); each output sample holds the IAS of the last completed interval and is
//! taken at the output instant, past the anti-alias filter (`docs/sensors.md`).
//!
//! A current sensor (phase a, b or c), a voltage sensor (the line voltage v_ab) and a
//! torque transducer (the motor-sun or carrier-load shaft) read one signal x(t) of the
//! snapshot through a first-order low-pass of bandwidth f_c, with a relative gain error
//! g and an offset o:
//!
//! ```text
//! y(t) = (1 + g) (L * x)(t) + o,   L(s) = w_c / (s + w_c),  w_c = 2 pi f_c   [A, V, N m]
//! ```
//!
//! L is discretised on the solver grid by the bilinear transform prewarped at f_c
//! ([`Lowpass`]); without a bandwidth the sensor is ideal (L = 1, and with g = o = 0 its
//! channel is the signal's to the bit). The phase currents and v_ab of the snapshot have
//! passed the recorder's analog anti-alias filter ([`crate::analog`]) when the sensor
//! reads them: the sensor's low-pass and that filter are both linear and time-invariant,
//! so they commute, and the channel is what a rig's transducer followed by its
//! acquisition's anti-alias filter records. The shaft torques are mechanical signals,
//! not filtered before the sensor (as every mechanical channel).
//!
//! An accelerometer is sampled on the solver grid, where the recorder takes its rows, before the
//! recorder's anti-alias decimation, which then applies as to every channel. Its filter
//! starts settled on the first sample recorded (the lead of the decimation filter before
//! the first output, about 1 ms at the defaults, covers the resonance's decay, 1 /
//! (2 pi zeta f_n) = 0.32 ms at 25 kHz and zeta = 0.02). The high-pass starts settled
//! too, on the same sample: the sensor was powered long before the record, so the DC
//! present at its start is removed from the first sample on (output 0 for a constant
//! input); a DC change after it leaves a transient that decays with tau = 1 / w_c
//! (0.32 s at 0.5 Hz).

use crate::SystemError;
use crate::system::Snapshot;
use epicycle_params::{
    Config, FieldError, LineVoltage, PathWindow, Sensor, SensorDirection, SensorKind, TorqueShaft,
};
use epicycle_planetary::PlanetaryModel;
use std::f64::consts::PI;

/// rad/s to rpm.
const RPM_PER_RAD_S: f64 = 30.0 / PI;

/// Standard gravity [m/s^2], the g of a sensitivity in mV/g.
pub const G: f64 = 9.80665;

/// A transducer's characteristic frequency `f` [Hz] on the solver grid of step `h` [s]:
/// `f` itself when it lies above 0 and below the grid's Nyquist frequency, where the
/// sensor is sampled and a discrete filter can hold it; else the error naming the field
/// `path`, with `what` it is and `help`.
fn on_grid(f: f64, h: f64, path: &str, what: &str, help: &str) -> Result<f64, FieldError> {
    let nyquist = 0.5 / h;
    if f > 0.0 && f < nyquist {
        return Ok(f);
    }
    Err(FieldError::new(
        path,
        format!(
            "{what}, {f} Hz, must lie above 0 and below the solver grid's Nyquist frequency ({nyquist} Hz at solver.step_s = {h} s), where the sensor is sampled"
        ),
        help,
    ))
}

/// The transmission-path window: the path gain against the angular distance d between a
/// planet and the sensor, 2 pi periodic and even.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Window {
    /// cos^2(pi d / (2 b)) for |d| < b, 0 beyond (b in (0, pi]; b = pi is Feng and Zuo's
    /// (1 + cos d) / 2).
    Hann {
        /// Half-width b [rad].
        half_width: f64,
    },
    /// f + (1 - f) exp(-|d| / l).
    Exponential {
        /// Decay angle l [rad].
        decay: f64,
        /// Floor f [-].
        floor: f64,
    },
}

/// `d` wrapped into [-pi, pi): (d + pi).rem_euclid(2 pi) - pi, the remainder without
/// its function call ([`crate::angle::rem_tau`]).
fn wrap(d: f64) -> f64 {
    crate::angle::rem_tau(d + PI) - PI
}

impl Window {
    /// The window of a sensor's parameters.
    pub fn of(s: &Sensor) -> Self {
        match s.window {
            PathWindow::Hann => Window::Hann {
                half_width: s.half_width_deg.to_radians(),
            },
            PathWindow::Exponential => Window::Exponential {
                decay: s.decay_deg.to_radians(),
                floor: s.floor,
            },
        }
    }

    /// The gain at the angular distance `d` [rad] (any value: the window is periodic).
    #[inline]
    pub fn weight(&self, d: f64) -> f64 {
        let d = wrap(d).abs();
        match *self {
            Window::Hann { half_width: b } => {
                if d < b {
                    let c = (0.5 * PI * d / b).cos();
                    c * c
                } else {
                    0.0
                }
            }
            Window::Exponential { decay, floor } => floor + (1.0 - floor) * (-d / decay).exp(),
        }
    }

    /// The Fourier coefficient c_k of the window over one revolution, w(d) = sum_k c_k
    /// e^(i k d) (real and even: c_-k = c_k), in closed form:
    ///
    /// - Hann: c_k = pi sin(k b) / (2 k (pi^2 - k^2 b^2)); c_0 = b / (2 pi), and
    ///   c_k = 1 / (4 k) where k b = pi;
    /// - exponential: c_k = f [k = 0] + (1 - f) a (1 - (-1)^k e^(-a pi)) / (pi (a^2 +
    ///   k^2)), a = 1 / l.
    #[cfg(any(test, feature = "internals"))]
    pub fn coefficient(&self, k: i64) -> f64 {
        let kf = k.unsigned_abs() as f64;
        match *self {
            Window::Hann { half_width: b } => {
                if k == 0 {
                    return b / (2.0 * PI);
                }
                let x = kf * b;
                if (x - PI).abs() < 1e-9 {
                    // The limit of sin(x) / (pi^2 - x^2) at x = pi: 1 / (2 pi).
                    return 1.0 / (4.0 * kf);
                }
                PI * x.sin() / (2.0 * kf * (PI * PI - x * x))
            }
            Window::Exponential { decay, floor } => {
                let a = 1.0 / decay;
                let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                let e =
                    (1.0 - floor) * a * (1.0 - sign * (-a * PI).exp()) / (PI * (a * a + kf * kf));
                if k == 0 { floor + e } else { e }
            }
        }
    }
}

/// The mounted resonance H(s) = w_n^2 / (s^2 + 2 zeta w_n s + w_n^2) on a grid of step h,
/// by the bilinear transform prewarped at f_n, s = K (1 - 1/z) / (1 + 1/z), K = w_n /
/// tan(w_n h / 2): exact at DC (gain 1) and at f_n (gain 1 / (2 zeta)), with the
/// frequencies between compressed towards the grid's Nyquist frequency, where the
/// discrete response has its double zero (within 1.6 % of |H| to 5.12 kHz for f_n = 25 kHz
/// at 102.4 kHz, `tests/system.rs`). Transposed direct form II; f_n must lie below the
/// grid's Nyquist frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resonator {
    b: [f64; 3],
    a: [f64; 2],
    s: [f64; 2],
}

impl Resonator {
    /// The filter of the resonance `f_n` [Hz] with damping ratio `zeta` on the step `h`
    /// [s], at rest.
    pub fn new(f_n: f64, zeta: f64, h: f64) -> Self {
        let wn = 2.0 * PI * f_n;
        let k = wn / (0.5 * wn * h).tan();
        let (k2, c, w2) = (k * k, 2.0 * zeta * wn * k, wn * wn);
        let a0 = k2 + c + w2;
        Self {
            b: [w2 / a0, 2.0 * w2 / a0, w2 / a0],
            a: [2.0 * (w2 - k2) / a0, (k2 - c + w2) / a0],
            s: [0.0; 2],
        }
    }

    /// The state of a constant input `u` applied for ever (output `u`).
    pub fn settle(&mut self, u: f64) {
        // Then y = b0 u + s0 = (b0 + b1 + b2 - a1 - a2) u = u, as the DC gain
        // (b0 + b1 + b2) / (1 + a1 + a2) is 1.
        let [_, b1, b2] = self.b;
        let [a1, a2] = self.a;
        self.s[1] = (b2 - a2) * u;
        self.s[0] = (b1 - a1) * u + self.s[1];
    }

    /// One sample in, one out.
    #[inline]
    pub fn step(&mut self, u: f64) -> f64 {
        let y = self.b[0] * u + self.s[0];
        self.s[0] = self.b[1] * u - self.a[0] * y + self.s[1];
        self.s[1] = self.b[2] * u - self.a[1] * y;
        y
    }

    /// The discrete filter's gain at `f` [Hz] on the step `h` [s].
    #[cfg(any(test, feature = "internals"))]
    pub fn magnitude(&self, f: f64, h: f64) -> f64 {
        let w = 2.0 * PI * f * h;
        let z = |c: [f64; 3]| {
            let re = c[0] + c[1] * w.cos() + c[2] * (2.0 * w).cos();
            let im = -c[1] * w.sin() - c[2] * (2.0 * w).sin();
            re.hypot(im)
        };
        z(self.b) / z([1.0, self.a[0], self.a[1]])
    }
}

/// The low-frequency high-pass H(s) = s / (s + w_c) of a piezoelectric sensor's discharge
/// and AC coupling, on a grid of step h, by the bilinear transform prewarped at the
/// corner f_c: with K = w_c / tan(w_c h / 2),
///
/// ```text
/// y_k = b (u_k - u_{k-1}) + p y_{k-1},   b = K / (K + w_c),   p = (K - w_c) / (K + w_c).
/// ```
///
/// The discrete gain at f is the analog gain at (K / 2 pi) tan(pi f h): exact at DC (0),
/// at f_c (1 / sqrt 2) and at the grid's Nyquist frequency (1, the analog limit), and
/// within 1e-10 of |H_hp| everywhere between for f_c = 0.5 Hz on 102.4 kHz (the warping
/// shifts a frequency by (pi f h)^2 / 3 relative, where the gain's slope, f_c^2 /
/// (f^2 + f_c^2), is negligible; `tests/system.rs`). The difference of successive inputs
/// makes a constant input from a settled state give exactly 0. f_c must lie below the
/// grid's Nyquist frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HighPassFilter {
    /// b = K / (K + w_c).
    b: f64,
    /// The pole p = (K - w_c) / (K + w_c).
    p: f64,
    /// 1 - p = 2 w_c / (K + w_c), kept apart for the gain near DC (no cancellation).
    q: f64,
    /// The previous input and output.
    last: (f64, f64),
}

impl HighPassFilter {
    /// The high-pass of corner `f_c` [Hz] on the step `h` [s], at rest.
    pub fn new(f_c: f64, h: f64) -> Self {
        let wc = 2.0 * PI * f_c;
        let k = wc / (0.5 * wc * h).tan();
        Self {
            b: k / (k + wc),
            p: (k - wc) / (k + wc),
            q: 2.0 * wc / (k + wc),
            last: (0.0, 0.0),
        }
    }

    /// The state of a constant input `u` applied for ever: the output 0 (the DC is
    /// removed), the next sample of the same `u` gives 0.
    pub fn settle(&mut self, u: f64) {
        self.last = (u, 0.0);
    }

    /// One sample in, one out.
    #[inline]
    pub fn step(&mut self, u: f64) -> f64 {
        let (u0, y0) = self.last;
        let y = self.b * (u - u0) + self.p * y0;
        self.last = (u, y);
        y
    }

    /// The discrete filter's gain at `f` [Hz] on the step `h` [s]: b |1 - e^(-i w)| /
    /// |1 - p e^(-i w)|, w = 2 pi f h, written with sin(w / 2) (no cancellation at low
    /// frequency).
    #[cfg(any(test, feature = "internals"))]
    pub fn magnitude(&self, f: f64, h: f64) -> f64 {
        let s = (PI * f * h).sin();
        2.0 * self.b * s.abs() / (self.q * self.q + 4.0 * self.p * s * s).sqrt()
    }
}

/// The analog gain of the high-pass of corner `f_c` at `f` [Hz]: f / sqrt(f^2 + f_c^2).
#[cfg(any(test, feature = "internals"))]
pub fn high_pass_magnitude(f: f64, f_c: f64) -> f64 {
    f / f.hypot(f_c)
}

/// The analog gain of the mounted resonance at `f` [Hz]: 1 / sqrt((1 - r^2)^2 +
/// (2 zeta r)^2), r = f / f_n.
#[cfg(any(test, feature = "internals"))]
pub fn resonance_magnitude(f: f64, f_n: f64, zeta: f64) -> f64 {
    let r = f / f_n;
    1.0 / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2)).sqrt()
}

/// The first-order low-pass L(s) = w_c / (s + w_c) of a transducer's bandwidth f_c on a
/// grid of step h, by the bilinear transform prewarped at f_c, s = K (1 - 1/z) / (1 + 1/z),
/// K = w_c / tan(w_c h / 2):
///
/// ```text
/// L(z) = b (1 + 1/z) / (1 + a / z),   b = t / (1 + t),  a = (t - 1) / (t + 1),  t = tan(pi f_c h)
/// ```
///
/// exact at DC (gain 1) and at f_c (gain 1 / sqrt 2, phase -45 deg), the frequencies
/// between compressed towards the grid's Nyquist frequency, where the discrete filter has
/// its zero: the discrete gain at f is the analog gain at f_c tan(pi f h) / tan(pi f_c h),
/// slightly above the analog one below f_c (`tests/system.rs` measures it). Transposed
/// direct form II; f_c must lie below the grid's Nyquist frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lowpass {
    /// b (= b_0 = b_1).
    b: f64,
    /// a (the pole is at -a).
    a: f64,
    /// The state.
    s: f64,
}

impl Lowpass {
    /// The low-pass of bandwidth `f_c` [Hz] on the step `h` [s], at rest.
    pub fn new(f_c: f64, h: f64) -> Self {
        let t = (PI * f_c * h).tan();
        Self {
            b: t / (1.0 + t),
            a: (t - 1.0) / (t + 1.0),
            s: 0.0,
        }
    }

    /// The state of a constant input `u` applied for ever (output `u`).
    pub fn settle(&mut self, u: f64) {
        // Then y = b u + s = u: s = (1 - b) u (the DC gain 2 b / (1 + a) is 1).
        self.s = (1.0 - self.b) * u;
    }

    /// One sample in, one out.
    #[inline]
    pub fn step(&mut self, u: f64) -> f64 {
        let y = self.b * u + self.s;
        self.s = self.b * u - self.a * y;
        y
    }

    /// The discrete filter's gain at `f` [Hz] on the step `h` [s]: |b (1 + e^(-i w))| /
    /// |1 + a e^(-i w)|, w = 2 pi f h.
    #[cfg(any(test, feature = "internals"))]
    pub fn magnitude(&self, f: f64, h: f64) -> f64 {
        let w = 2.0 * PI * f * h;
        let num = self.b * (2.0 + 2.0 * w.cos()).sqrt();
        let den = (1.0 + 2.0 * self.a * w.cos() + self.a * self.a).sqrt();
        num / den
    }
}

/// The analog gain of the first-order low-pass of bandwidth `f_c` at `f` [Hz]:
/// 1 / sqrt(1 + (f / f_c)^2).
#[cfg(any(test, feature = "internals"))]
pub fn lowpass_magnitude(f: f64, f_c: f64) -> f64 {
    1.0 / (1.0 + (f / f_c).powi(2)).sqrt()
}

/// The signal of the snapshot a current, voltage or torque sensor reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Measurand {
    /// Phase current i_a, i_b or i_c (index 0, 1, 2) [A].
    PhaseCurrent(usize),
    /// Line voltage v_ab at the motor terminals [V].
    LineVoltageAb,
    /// Torque in the motor-sun shaft [N m].
    ShaftMotorSun,
    /// Torque in the carrier-load shaft [N m].
    ShaftCarrierLoad,
}

impl Measurand {
    /// The signal of a current, voltage or torque sensor (`None` for another kind).
    pub fn of(s: &Sensor) -> Option<Self> {
        Some(match s.kind {
            SensorKind::Current => Measurand::PhaseCurrent(s.current_phase().index()),
            SensorKind::Voltage => match s.line_voltage() {
                LineVoltage::Ab => Measurand::LineVoltageAb,
            },
            SensorKind::Torque => match s.torque_shaft() {
                TorqueShaft::MotorSun => Measurand::ShaftMotorSun,
                TorqueShaft::CarrierLoad => Measurand::ShaftCarrierLoad,
            },
            SensorKind::Accelerometer | SensorKind::Encoder => return None,
        })
    }

    /// Its value in the snapshot: what the channels `i_a` ... `i_c`, `v_ab`,
    /// `shaft_torque_motor_sun` and `shaft_torque_carrier_load` record.
    #[inline]
    pub fn read(self, s: &Snapshot) -> f64 {
        match self {
            Measurand::PhaseCurrent(k) => s.drive.i_abc[k],
            Measurand::LineVoltageAb => s.drive.v_ab,
            Measurand::ShaftMotorSun => s.shaft_motor_sun,
            Measurand::ShaftCarrierLoad => s.shaft_carrier_load,
        }
    }
}

/// A current, voltage or torque transducer: y = (1 + g) (L * x) + o on one signal x of
/// the snapshot.
#[derive(Debug, Clone, PartialEq)]
pub struct Transducer {
    measurand: Measurand,
    /// 1 + g.
    gain: f64,
    /// o, in the channel's unit.
    offset: f64,
    lowpass: Option<Lowpass>,
}

impl Transducer {
    /// The transducer of `s` (a current, voltage or torque sensor that passed
    /// [`Config::check`]) sampled every `h` [s]; `path` locates it in the file
    /// (`sensors.0`) for the rule that needs the step: the bandwidth below the grid's
    /// Nyquist frequency.
    pub fn new(s: &Sensor, h: f64, path: &str) -> Result<Self, FieldError> {
        let Some(measurand) = Measurand::of(s) else {
            return Err(FieldError::new(
                format!("{path}.kind"),
                format!(
                    "a {} is not a current, voltage or torque sensor",
                    s.kind.name()
                ),
                "kind = \"current\", \"voltage\" or \"torque\"",
            ));
        };
        let lowpass = match s.bandwidth_hz.0 {
            Some(f) => Some(Lowpass::new(
                on_grid(
                    f,
                    h,
                    &format!("{path}.bandwidth_hz"),
                    "the transducer's bandwidth",
                    "lower it, shorten solver.step_s, or set bandwidth_hz = \"none\" (an ideal transducer)",
                )?,
                h,
            )),
            None => None,
        };
        // Config::check refuses these too; a sensor built without it is refused here.
        if !(s.gain_error.is_finite() && s.gain_error > -1.0) {
            return Err(FieldError::new(
                format!("{path}.gain_error"),
                format!(
                    "the relative gain error must be a number above -1, got {}",
                    s.gain_error
                ),
                "e.g. gain_error = 0.01 for a reading 1 % high",
            ));
        }
        if !s.offset.is_finite() {
            return Err(FieldError::new(
                format!("{path}.offset"),
                format!("the offset must be a finite number, got {}", s.offset),
                "give the offset in the channel's unit, 0 for none",
            ));
        }
        Ok(Self::with(measurand, s.gain_error, s.offset, lowpass))
    }

    /// A transducer of `measurand` with the relative gain error `gain_error` (above -1),
    /// the offset `offset` (in the channel's unit) and the low-pass `lowpass` (none:
    /// ideal).
    pub fn with(
        measurand: Measurand,
        gain_error: f64,
        offset: f64,
        lowpass: Option<Lowpass>,
    ) -> Self {
        Self {
            measurand,
            gain: 1.0 + gain_error,
            offset,
            lowpass,
        }
    }

    /// What it reads.
    #[cfg(any(test, feature = "internals"))]
    pub fn measurand(&self) -> Measurand {
        self.measurand
    }

    /// The reading of the snapshot `s`; `start`: the first sample, on which the low-pass
    /// settles.
    #[inline]
    pub fn sample(&mut self, s: &Snapshot, start: bool) -> f64 {
        let x = self.measurand.read(s);
        let x = match &mut self.lowpass {
            Some(l) => {
                if start {
                    l.settle(x);
                }
                l.step(x)
            }
            None => x,
        };
        // An exact transducer passes the value as it is (x * 1 + 0 would turn -0 into +0).
        if self.gain == 1.0 && self.offset == 0.0 {
            x
        } else {
            self.gain * x + self.offset
        }
    }
}

/// One accelerometer, built for a gear set and a solver step.
#[derive(Debug, Clone, PartialEq)]
pub struct Accelerometer {
    /// Fixed-frame angle theta_s [rad].
    angle: f64,
    window: Window,
    /// Path gain g_n over the effective mass m_p, per planet [1/kg].
    gain_per_kg: Vec<f64>,
    /// Planet angles psi_n on the carrier [rad].
    psi: Vec<f64>,
    /// For the raised cosine (Hann, b = 180 deg) only: (cos, sin) of psi_n - theta_s per
    /// planet, so that w = (1 + cos(theta_c + psi_n - theta_s)) / 2 takes one sin_cos of
    /// the carrier angle a sample for all planets (empty for the other windows).
    raised_cosine: Vec<(f64, f64)>,
    /// c_e: the unit ring-planet force on the ring along the sensor's axis.
    mesh_axis: f64,
    /// The sensor's axis e in the fixed frame.
    axis: (f64, f64),
    resonator: Option<Resonator>,
    /// The discharge and AC-coupling high-pass (none: DC-coupled).
    high_pass: Option<HighPassFilter>,
    /// S / g [mV per m/s^2].
    mv_per_m_s2: f64,
}

impl Accelerometer {
    /// The sensor `s` on a ring of mass `ring_mass` [kg] (the default path mass) with
    /// planets at `psi` [rad] on the carrier, ring-planet working pressure angle
    /// `pressure_angle` [rad], sampled every `h` [s]. `s` must have passed
    /// [`Config::check`]; `path` locates it in the file (`sensors.0`) for the one rule
    /// that needs the step: the resonance and the high-pass corner below the grid's
    /// Nyquist frequency.
    pub fn new(
        s: &Sensor,
        psi: &[f64],
        pressure_angle: f64,
        ring_mass: f64,
        h: f64,
        path: &str,
    ) -> Result<Self, FieldError> {
        let m = s.path_mass_kg.unwrap_or(ring_mass);
        let gain_per_kg = (0..psi.len())
            .map(|n| s.planet_gains.get(n).copied().unwrap_or(1.0) / m)
            .collect();
        let angle = s.angle_deg.unwrap_or(0.0).to_radians();
        let (mesh_axis, axis) = match s.direction {
            SensorDirection::Radial => (pressure_angle.sin(), (angle.cos(), angle.sin())),
            SensorDirection::Tangential => (-pressure_angle.cos(), (-angle.sin(), angle.cos())),
        };
        let resonator = match s.resonance_hz.0 {
            Some(f) => Some(Resonator::new(
                on_grid(
                    f,
                    h,
                    &format!("{path}.resonance_hz"),
                    "the mounted resonance",
                    "lower it, shorten solver.step_s, or set resonance_hz = \"none\" (a flat transducer); `sensors = []` drops the built-in sensors",
                )?,
                s.damping_ratio,
                h,
            )),
            None => None,
        };
        let high_pass = match s.high_pass_hz.0 {
            Some(f) => Some(HighPassFilter::new(
                on_grid(
                    f,
                    h,
                    &format!("{path}.high_pass_hz"),
                    "the high-pass corner",
                    "a piezoelectric sensor's corner is typically 0.3 to 1 Hz; or set high_pass_hz = \"none\" (DC-coupled)",
                )?,
                h,
            )),
            None => None,
        };
        Ok(Self {
            angle,
            window: Window::of(s),
            gain_per_kg,
            psi: psi.to_vec(),
            raised_cosine: match (s.window, s.half_width_deg) {
                (PathWindow::Hann, 180.0) => psi
                    .iter()
                    .map(|p| {
                        let (sin, cos) = (p - angle).sin_cos();
                        (cos, sin)
                    })
                    .collect(),
                _ => Vec::new(),
            },
            mesh_axis,
            axis,
            resonator,
            high_pass,
            mv_per_m_s2: s.sensitivity_mv_per_g / G,
        })
    }

    /// The transmission-path term 1/m_p sum_n w(psi_n + theta_c - theta_s) g_n F_rn c_e
    /// [m/s^2] at the carrier angle `carrier_angle` [rad] with the ring-planet mesh forces
    /// `ring_mesh_force` [N] (planet 1 first).
    #[inline]
    #[cfg(any(test, feature = "internals"))]
    pub fn path_acceleration(&self, carrier_angle: f64, ring_mesh_force: &[f64]) -> f64 {
        let (sin, cos) = carrier_angle.sin_cos();
        self.path_term(carrier_angle, (cos, sin), ring_mesh_force)
    }

    /// [`Accelerometer::path_acceleration`] with the carrier angle's cosine and sine
    /// `trig` given (the gear model's, in a run).
    #[inline]
    fn path_term(&self, carrier_angle: f64, trig: (f64, f64), ring_mesh_force: &[f64]) -> f64 {
        let mut sum = 0.0;
        if self.raised_cosine.is_empty() {
            for ((psi, g), f) in self.psi.iter().zip(&self.gain_per_kg).zip(ring_mesh_force) {
                sum += self.window.weight(psi + carrier_angle - self.angle) * g * f;
            }
        } else {
            // cos^2(d / 2) = (1 + cos d) / 2, and cos(theta_c + a_n) by the angle sum.
            let (cos, sin) = trig;
            for ((&(ca, sa), g), f) in self
                .raised_cosine
                .iter()
                .zip(&self.gain_per_kg)
                .zip(ring_mesh_force)
            {
                sum += 0.5 * (1.0 + (cos * ca - sin * sa)) * g * f;
            }
        }
        sum * self.mesh_axis
    }

    /// The acceleration at the sensor before the transducer [m/s^2]: the path term and
    /// the ring body's acceleration along the axis.
    #[inline]
    pub fn acceleration(&self, s: &Snapshot) -> f64 {
        let (ax, ay) = s.gear.ring_acceleration;
        self.path_term(
            s.carrier_angle,
            s.gear.carrier_trig,
            &s.gear.ring_mesh_force,
        ) + ax * self.axis.0
            + ay * self.axis.1
    }
}

/// An incremental encoder read by a counter: the instantaneous angular speed of its shaft
/// by the elapsed-time method, held between edges.
///
/// Fed the shaft angle at successive instants ([`Encoder::advance`]), it finds the line
/// edges crossed since the previous instant by linear interpolation of the angle between
/// the two (the angle between grid points lies within |alpha| h^2 / 8 of the chord, alpha
/// the angular acceleration and h the step, so an edge's time is off by at most
/// |alpha| h^2 / (8 |w|): 1.2 ns for alpha = 10^4 rad/s^2 at 1200 rpm and h = 1/102400 s,
/// a tenth of an 80 MHz tick), quantises each edge time to the counter's clock, and turns
/// the last interval into a speed. A rotation is assumed one way between two edges: at a
/// reversal the interval between the two crossings of the same line counts as one line.
#[derive(Debug, Clone, PartialEq)]
pub struct Encoder {
    /// Index of the shaft in [`Snapshot::angles`] and [`Snapshot::speeds`].
    shaft: usize,
    /// Line pitch 2 pi / L [rad].
    pitch: f64,
    /// Counter clock [Hz] (none: exact edge times).
    clock: Option<f64>,
    /// The line below the last angle, floor(theta / pitch).
    line: f64,
    /// The previous instant and angle.
    last: (f64, f64),
    /// The (quantised) time of the last edge.
    edge: Option<f64>,
    /// The held speed [rad/s].
    speed: f64,
    /// Edges counted since the start.
    edges: u64,
}

impl Encoder {
    /// The encoder of `s` (which must have passed [`Config::check`]).
    pub fn new(s: &Sensor) -> Self {
        Self::with(
            s.rotor() as usize,
            s.lines_per_rev,
            s.clock_hz.0.filter(|&f| f > 0.0),
        )
    }

    /// An encoder of `lines` lines on the shaft `shaft` (0 motor, 1 sun, 2 carrier, 3
    /// load) with the counter clock `clock` [Hz] (none: ideal).
    pub fn with(shaft: usize, lines: u32, clock: Option<f64>) -> Self {
        Self {
            shaft,
            pitch: 2.0 * PI / f64::from(lines),
            clock,
            line: 0.0,
            last: (0.0, 0.0),
            edge: None,
            speed: 0.0,
            edges: 0,
        }
    }

    /// The shaft's index in the snapshot's angles and speeds.
    pub fn shaft(&self) -> usize {
        self.shaft
    }

    /// Start at time `t` [s] with the shaft at `angle` [rad] turning at `speed` [rad/s]:
    /// the held reading starts at the true speed until the first interval is complete.
    pub fn start(&mut self, t: f64, angle: f64, speed: f64) {
        self.line = (angle / self.pitch).floor();
        self.last = (t, angle);
        self.edge = None;
        self.speed = speed;
        self.edges = 0;
    }

    /// The number of edges counted since the start.
    #[cfg(any(test, feature = "internals"))]
    pub fn edges(&self) -> u64 {
        self.edges
    }

    /// The counter's timestamp of an edge at `t` [s].
    #[inline]
    fn stamp(&self, t: f64) -> f64 {
        match self.clock {
            Some(f) => (t * f).floor() / f,
            None => t,
        }
    }

    /// Advance to time `t` [s] with the shaft at `angle` [rad]; the held IAS [rad/s] of
    /// the last completed line interval.
    #[inline]
    pub fn advance(&mut self, t: f64, angle: f64) -> f64 {
        let (t0, a0) = self.last;
        let target = (angle / self.pitch).floor();
        // More edges in one step than any rotation gives (or an angle that is not a
        // number): a diverging state, which the run stops on. Resynchronise on the mean
        // speed of the step instead of counting them.
        let crossed = (target - self.line).abs();
        if crossed.is_nan() || crossed > MAX_EDGES_PER_STEP {
            self.line = target;
            self.edge = None;
            self.speed = (angle - a0) / (t - t0);
            self.last = (t, angle);
            return self.speed;
        }
        while self.line != target {
            let (boundary, dir) = if target > self.line {
                self.line += 1.0;
                (self.line * self.pitch, 1.0)
            } else {
                let b = self.line * self.pitch;
                self.line -= 1.0;
                (b, -1.0)
            };
            let te = t0 + (boundary - a0) / (angle - a0) * (t - t0);
            let tk = self.stamp(te);
            if let Some(prev) = self.edge {
                let dt = tk - prev;
                // Two edges within one tick: the counter reads no time (the speed is
                // beyond what the clock resolves); the reading holds.
                if dt > 0.0 {
                    self.speed = dir * self.pitch / dt;
                }
            }
            self.edge = Some(tk);
            self.edges += 1;
        }
        self.last = (t, angle);
        self.speed
    }
}

/// The most edges an encoder counts within one step (2^16: 3.8e9 rpm at 1024 lines and
/// 102.4 kHz).
const MAX_EDGES_PER_STEP: f64 = 65_536.0;

/// One configured sensor.
#[derive(Debug, Clone)]
enum Probe {
    Accelerometer(Accelerometer),
    Encoder(Encoder),
    Transducer(Transducer),
}

/// The configured sensors of a run and their transducer states.
#[derive(Debug, Clone, Default)]
pub struct Sensors {
    list: Vec<Probe>,
    started: bool,
}

impl Sensors {
    /// The sensors of `cfg` on the gear set `gear`, sampled every `h` [s] (none: nothing
    /// is computed, no channel recorded).
    pub fn new(cfg: &Config, gear: &PlanetaryModel, h: f64) -> Result<Self, SystemError> {
        if let Some(e) = check_names(cfg).into_iter().next() {
            return Err(SystemError::Sensor(e));
        }
        let psi: Vec<f64> = gear.planet_geometry().iter().map(|p| p.angle).collect();
        let a_r = gear.set().ring_planet.working_pressure_angle;
        let ring_mass = gear.mass()[epicycle_planetary::RING];
        let list = cfg
            .sensors
            .iter()
            .enumerate()
            .map(|(i, s)| match s.kind {
                SensorKind::Accelerometer => {
                    Accelerometer::new(s, &psi, a_r, ring_mass, h, &format!("sensors.{i}"))
                        .map(Probe::Accelerometer)
                        .map_err(SystemError::Sensor)
                }
                SensorKind::Encoder => Ok(Probe::Encoder(Encoder::new(s))),
                SensorKind::Current | SensorKind::Voltage | SensorKind::Torque => {
                    Transducer::new(s, h, &format!("sensors.{i}"))
                        .map(Probe::Transducer)
                        .map_err(SystemError::Sensor)
                }
            })
            .collect::<Result<_, _>>()?;
        Ok(Self {
            list,
            started: false,
        })
    }

    /// True without sensors.
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// Sample every sensor at the snapshot `s` (one solver grid point after the other)
    /// into `s.sensors`, in mV (accelerometers), rpm (encoders), A, V or N m (current,
    /// voltage and torque sensors).
    pub fn sample(&mut self, s: &mut Snapshot) {
        if s.sensors.len() != self.list.len() {
            s.sensors.resize(self.list.len(), 0.0);
        }
        let start = !self.started;
        self.started = true;
        for (k, p) in self.list.iter_mut().enumerate() {
            let a = match p {
                Probe::Accelerometer(a) => a,
                Probe::Encoder(e) => {
                    let j = e.shaft();
                    if start {
                        e.start(s.time, s.angles[j], s.speeds[j]);
                    }
                    s.sensors[k] = e.advance(s.time, s.angles[j]) * RPM_PER_RAD_S;
                    continue;
                }
                Probe::Transducer(t) => {
                    s.sensors[k] = t.sample(s, start);
                    continue;
                }
            };
            let u = a.acceleration(s);
            let y = match &mut a.resonator {
                Some(r) => {
                    if start {
                        r.settle(u);
                    }
                    r.step(u)
                }
                None => u,
            };
            // DC-coupled: the resonator's output as it is (the same bits as without the
            // high-pass).
            let y = match &mut a.high_pass {
                Some(hp) => {
                    if start {
                        hp.settle(y);
                    }
                    hp.step(y)
                }
                None => y,
            };
            s.sensors[k] = y * a.mv_per_m_s2;
        }
    }
}

/// The rules on the sensors' names that need the channel table: a sensor may not take
/// the name of a channel of the recorder.
pub fn check_names(cfg: &Config) -> Vec<FieldError> {
    cfg.sensors
        .iter()
        .enumerate()
        .filter(|(_, s)| crate::channels::is_known_channel(&s.name))
        .map(|(i, s)| {
            FieldError::new(
                format!("sensors.{i}.name"),
                format!("`{}` is the name of one of the recorder's channels", s.name),
                "give the sensor a name of its own (`epicycle scenarios --channels` lists the taken ones)",
            )
        })
        .collect()
}
