//! The coupled drive chain (paper Sect. 3.4, Eqs. 29-30, Fig. 10): supply, control and
//! motor (`epicycle-drive`), the motor-sun shaft, the planetary gearbox
//! (`epicycle-planetary`), the carrier-load shaft and the load.
//!
//! State layout (one place): `[0..4]` motor electrical states (i_s alpha, i_s beta,
//! psi_r alpha, psi_r beta; see the drive crate), `[4]` motor rotor angle theta_M, `[5]`
//! its speed, `[6 .. 6 + 2 dof]` the gearbox state (see the layout constants of `epicycle_planetary`), then
//! the load angle theta_L and speed.
//!
//! Shafts (Eq. 29): T_ms = k_ms (theta_M - theta_s) + c_ms (w_M - w_s) acts on the sun and
//! against the rotor; T_cl = k_cl (theta_c - theta_L) + c_cl (w_c - w_L) acts on the load and
//! against the carrier. The motor's speed (not the sun's) feeds the controller.

use crate::profile::{LoadModel, LoadSpec, Profile};
use epicycle_drive::{DriveChain, DriveOutputs};
use epicycle_planetary::{CARRIER, Outputs, PlanetaryModel, Ports, SUN, THETA, pos};
use epicycle_solver::Hybrid;
use std::f64::consts::PI;

/// rpm to rad/s.
pub const RPM: f64 = PI / 30.0;

/// Index of the motor angle.
pub const MOTOR_ANGLE: usize = 4;
/// Index of the motor speed.
pub const MOTOR_SPEED: usize = 5;
/// Start of the gearbox state.
pub const GEAR: usize = 6;

/// The load on the load rotor.
#[derive(Debug, Clone, PartialEq)]
pub struct Load {
    /// Brake or active.
    pub model: LoadModel,
    /// Torque magnitude against time [N m].
    pub torque: Profile,
    /// Brake smoothing speed [rad/s].
    pub brake_speed: f64,
}

impl Load {
    /// From the scenario's specification.
    pub fn from_spec(s: &LoadSpec) -> Self {
        Self {
            model: s.model,
            torque: s.torque.clone(),
            brake_speed: s.brake_speed_rpm * RPM,
        }
    }

    /// Torque on the load rotor at time t and load speed w [N m] (negative brakes a
    /// forward rotation).
    #[inline]
    pub fn torque_at(&self, t: f64, w: f64) -> f64 {
        let m = self.torque.at(t);
        match self.model {
            LoadModel::Brake => -m * (w / self.brake_speed).tanh(),
            LoadModel::Active => -m,
        }
    }
}

/// The whole drive chain as one piecewise-smooth system.
pub struct DriveTrain {
    /// Supply, control and motor.
    pub drive: DriveChain,
    /// The gearbox.
    pub gear: PlanetaryModel,
    /// Motor rotor inertia J_M [kg m^2].
    pub motor_inertia: f64,
    /// Motor bearing friction [N m s/rad].
    pub motor_friction: f64,
    /// Motor-sun shaft stiffness [N m/rad] and damping [N m s/rad].
    pub motor_shaft: (f64, f64),
    /// Carrier-load shaft stiffness [N m/rad] and damping [N m s/rad].
    pub load_shaft: (f64, f64),
    /// Load rotor inertia J_L [kg m^2].
    pub load_inertia: f64,
    /// The load.
    pub load: Load,
    /// Motor speed reference [rpm] against time.
    pub speed_ref: Profile,
}

/// Everything one sample of the recorder reads.
#[derive(Debug, Clone, Default)]
pub struct Snapshot {
    /// Drive signals.
    pub drive: DriveOutputs,
    /// Gearbox signals.
    pub gear: Outputs,
    /// Torque in the motor-sun shaft [N m].
    pub shaft_motor_sun: f64,
    /// Torque in the carrier-load shaft [N m].
    pub shaft_carrier_load: f64,
    /// Load torque [N m].
    pub load_torque: f64,
    /// Speeds of motor, sun, carrier and load [rad/s].
    pub speeds: [f64; 4],
    /// Motor speed reference [rpm].
    pub speed_ref_rpm: f64,
    /// Carrier rotation theta_c [rad] (where the planets are, for the sensors).
    pub carrier_angle: f64,
    /// The time of the snapshot [s] (for the encoders' counters).
    pub time: f64,
    /// Angles of motor, sun, carrier and load [rad] (for the encoders).
    pub angles: [f64; 4],
    /// The configured sensors' outputs, in the order of the parameter file
    /// ([`crate::sensors`]; empty without sensors).
    pub sensors: Vec<f64>,
}

impl DriveTrain {
    /// Length of the state.
    pub fn len(&self) -> usize {
        GEAR + self.gear.state_len() + 2
    }

    /// Always false.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Index of the load angle.
    pub fn load_angle(&self) -> usize {
        GEAR + self.gear.state_len()
    }

    fn sun_angle(&self) -> usize {
        GEAR + pos(SUN, THETA)
    }

    fn carrier_angle(&self) -> usize {
        GEAR + pos(CARRIER, THETA)
    }

    /// Shaft torques (motor-sun, carrier-load) for state x.
    #[inline]
    pub fn shaft_torques(&self, x: &[f64]) -> (f64, f64) {
        let dof = self.gear.dof();
        let (ks, cs) = self.motor_shaft;
        let (kl, cl) = self.load_shaft;
        let s = self.sun_angle();
        let c = self.carrier_angle();
        let l = self.load_angle();
        let t_ms = ks * (x[MOTOR_ANGLE] - x[s]) + cs * (x[MOTOR_SPEED] - x[s + dof]);
        let t_cl = kl * (x[c] - x[l]) + cl * (x[c + dof] - x[l + 1]);
        (t_ms, t_cl)
    }

    /// The gearbox's derivative with the shaft torques (motor-sun, carrier-load) at its
    /// ports: the motor shaft drives the sun, the load shaft holds the carrier back.
    #[inline]
    fn gear_rhs(
        &self,
        x: &[f64],
        (t_ms, t_cl): (f64, f64),
        dx: &mut [f64],
        out: Option<&mut Outputs>,
    ) {
        let n = self.gear.state_len();
        let ports = Ports {
            sun_torque: t_ms,
            carrier_torque: -t_cl,
        };
        self.gear.rhs(&x[GEAR..GEAR + n], ports, dx, out);
    }

    /// Derivative of the mechanical states (`x[4..]`: motor rotor, gearbox, load) for the
    /// electromagnetic torque `te` [N m], written to `dx[4..]`; `dx[..4]` is not touched.
    /// `out`, when given, receives the gearbox outputs. Never allocates.
    #[inline]
    pub fn mech_rhs(&self, t: f64, x: &[f64], te: f64, dx: &mut [f64], out: Option<&mut Outputs>) {
        let w = x[MOTOR_SPEED];
        let (t_ms, t_cl) = self.shaft_torques(x);
        dx[MOTOR_ANGLE] = w;
        dx[MOTOR_SPEED] = self.rotor_acceleration(w, te, t_ms);
        let n = self.gear.state_len();
        self.gear_rhs(x, (t_ms, t_cl), &mut dx[GEAR..GEAR + n], out);
        let l = self.load_angle();
        let wl = x[l + 1];
        dx[l] = wl;
        dx[l + 1] = (t_cl + self.load.torque_at(t, wl)) / self.load_inertia;
    }

    /// The motor rotor's acceleration [rad/s^2] at the state `x` under the electrical torque
    /// `te` [N m] (what [`DriveTrain::mech_rhs`] puts into the motor speed's derivative).
    pub fn motor_acceleration(&self, x: &[f64], te: f64) -> f64 {
        self.rotor_acceleration(x[MOTOR_SPEED], te, self.shaft_torques(x).0)
    }

    #[inline(always)]
    fn rotor_acceleration(&self, w: f64, te: f64, t_ms: f64) -> f64 {
        (te - t_ms - self.motor_friction * w) / self.motor_inertia
    }

    /// The recorded quantities at (t, x) except the gearbox's, which the caller has
    /// already written into `snap.gear` (from an evaluation at the same state).
    pub fn snapshot_without_gear(&self, t: f64, x: &[f64], snap: &mut Snapshot) {
        snap.drive = self.drive.outputs(t, &x[..4], x[MOTOR_SPEED]);
        let (t_ms, t_cl) = self.shaft_torques(x);
        snap.shaft_motor_sun = t_ms;
        snap.shaft_carrier_load = t_cl;
        snap.load_torque = self.load.torque_at(t, x[self.load_angle() + 1]);
        snap.speeds = self.speeds(x);
        snap.speed_ref_rpm = self.speed_ref.at(t);
        snap.carrier_angle = x[self.carrier_angle()];
        snap.time = t;
        snap.angles = [
            x[MOTOR_ANGLE],
            x[self.sun_angle()],
            x[self.carrier_angle()],
            x[self.load_angle()],
        ];
    }

    /// The snapshot's gearbox outputs, sized for this train's planets (allocates only the
    /// first time, or when the snapshot was sized for another train).
    pub fn gear_outputs<'s>(&self, snap: &'s mut Snapshot) -> &'s mut Outputs {
        if snap.gear.sun_mesh_force.len() != self.gear.planets() {
            snap.gear = Outputs::new(self.gear.planets());
        }
        &mut snap.gear
    }

    /// All recorded quantities at (t, x); `scratch` holds at least the gearbox state length.
    pub fn snapshot(&self, t: f64, x: &[f64], snap: &mut Snapshot, scratch: &mut [f64]) {
        let n = self.gear.state_len();
        let shafts = self.shaft_torques(x);
        self.gear_rhs(x, shafts, &mut scratch[..n], Some(self.gear_outputs(snap)));
        self.snapshot_without_gear(t, x, snap);
    }

    /// Speeds (rad/s) of motor, sun, carrier, load.
    pub fn speeds(&self, x: &[f64]) -> [f64; 4] {
        let dof = self.gear.dof();
        [
            x[MOTOR_SPEED],
            x[self.sun_angle() + dof],
            x[self.carrier_angle() + dof],
            x[self.load_angle() + 1],
        ]
    }

    /// Kinetic energy of all rotors and gear bodies [J] (divergence watch).
    pub fn kinetic_energy(&self, x: &[f64]) -> f64 {
        let l = self.load_angle();
        0.5 * self.motor_inertia * x[MOTOR_SPEED].powi(2)
            + self
                .gear
                .kinetic_energy(&x[GEAR..GEAR + self.gear.state_len()])
            + 0.5 * self.load_inertia * x[l + 1].powi(2)
    }
}

impl Hybrid for DriveTrain {
    fn dim(&self) -> usize {
        self.len()
    }

    #[inline]
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        let te = self.drive.rhs(t, &x[..4], x[MOTOR_SPEED], &mut dx[..4]);
        self.mech_rhs(t, x, te, dx, None);
    }

    fn next_event(&self, t: f64) -> f64 {
        self.drive.next_event(t)
    }

    fn on_event(&mut self, t: f64, x: &mut [f64]) {
        self.drive.set_speed_ref(self.speed_ref.at(t) * RPM);
        let (w, th) = (x[MOTOR_SPEED], x[MOTOR_ANGLE]);
        self.drive.on_event(t, &mut x[..4], w, th);
    }

    fn guards(&self, _t: f64, x: &[f64], g: &mut [f64]) -> usize {
        self.drive.guards(&x[..4], x[MOTOR_SPEED], g)
    }

    fn on_guard(&mut self, t: f64, x: &mut [f64], i: usize) {
        let w = x[MOTOR_SPEED];
        self.drive.on_guard(t, &mut x[..4], w, i);
    }
}
