//! Equations of motion of the planetary stage (paper Sect. 3.1), derived from a Lagrangian
//! with translations in the frame that rotates with the carrier (see `docs/model.md`).
//!
//! With X_j = x0_j + x_j, Y_j = y0_j + y_j the position of body j's centre in the carrier
//! frame and Q the generalised forces (springs, dampers, meshes, gravity, external
//! torques), Lagrange's equations give, exactly,
//!
//!   m_j (x''_j - 2 w y'_j - w' Y_j - w^2 X_j) = Q_xj,
//!   m_j (y''_j + 2 w x'_j + w' X_j - w^2 Y_j) = Q_yj,
//!   J_j theta''_j = Q_theta_j                                 (sun, ring, planets),
//!   J_c w' = Q_theta_c - sum_j (X_j Q_yj - Y_j Q_xj)          (carrier),
//!
//! w = theta'_c being the carrier speed. The carrier equation is what is left of the
//! angular-momentum balance once the translational equations are substituted: the planets'
//! share N m_p r_c^2 of the carrier inertia (the paper's Eq. 20) arises from it, through the
//! planet bearings, instead of being added by hand.

use crate::PlanetaryError;
use crate::bearing::{BearingDefect, BearingForce, HertzBearing};
use crate::mesh::{
    Central, mesh_deflections, mesh_energy, mesh_forces, ring_planet_deflection,
    sun_planet_deflection,
};
use crate::state::{self, CARRIER, RING, SUN, THETA};
use epicycle_gear::F64x2;
use epicycle_gear::Harmonic;
use epicycle_gear::mesh_stiffness;
use epicycle_gear::{MeshErrors, MeshPhases, MeshStiffnessModel, PlanetarySet};
use epicycle_params::{Checked, FieldError};
use serde::Serialize;
use std::f64::consts::TAU;

/// Linear spring-damper support of a body in x, y and torsion.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct LinearSupport {
    /// Stiffness in x [N/m].
    pub kx: f64,
    /// Stiffness in y [N/m].
    pub ky: f64,
    /// Torsional stiffness [N m/rad].
    pub kt: f64,
    /// Damping in x [N s/m].
    pub cx: f64,
    /// Damping in y [N s/m].
    pub cy: f64,
    /// Torsional damping [N m s/rad].
    pub ct: f64,
}

impl LinearSupport {
    fn new(s: &epicycle_params::Support, mass: f64, inertia: f64, radius: f64) -> Self {
        let kt = s.ku_n_per_m * radius * radius;
        let c = |k: f64, m: f64| 2.0 * s.damping_ratio * (k * m).sqrt();
        Self {
            kx: s.kx_n_per_m,
            ky: s.ky_n_per_m,
            kt,
            cx: c(s.kx_n_per_m, mass),
            cy: c(s.ky_n_per_m, mass),
            ct: c(kt, inertia),
        }
    }
}

/// One kind of mesh (sun-planet or ring-planet), shared by all planets.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshKind {
    /// Stiffness against mesh position.
    pub stiffness: MeshStiffnessModel,
    /// Viscous damping c = 2 xi sqrt(k_mean m_e) [N s/m].
    pub damping: f64,
}

/// Per-planet constants.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanetGeometry {
    /// Angle psi_n in the carrier frame [rad].
    pub angle: f64,
    /// Nominal centre (x0, y0) in the carrier frame [m].
    pub center: (f64, f64),
    /// Unit vector of the sun-planet line of action (force on the planet).
    pub n_sun: (f64, f64),
    /// Unit vector of the ring-planet line of action (force on the ring).
    pub n_ring: (f64, f64),
    /// Sun-mesh position at zero planet rotation [cycles].
    pub sun_phase0: f64,
}

/// Inputs from the rest of the drive chain.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Ports {
    /// Torque on the sun (from the motor shaft), counter-clockwise positive [N m].
    pub sun_torque: f64,
    /// Torque on the carrier (from the load shaft) [N m]; a load is negative.
    pub carrier_torque: f64,
}

/// Quantities of one evaluation that the recorder and tests read.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Outputs {
    /// Sun-planet mesh force of each planet [N].
    pub sun_mesh_force: Vec<f64>,
    /// Ring-planet mesh force of each planet [N].
    pub ring_mesh_force: Vec<f64>,
    /// Sun-planet mesh stiffness of each planet [N/m].
    pub sun_mesh_stiffness: Vec<f64>,
    /// Ring-planet mesh stiffness of each planet [N/m].
    pub ring_mesh_stiffness: Vec<f64>,
    /// Sun-planet mesh deflection of each planet [m].
    pub sun_mesh_deflection: Vec<f64>,
    /// Ring-planet mesh deflection of each planet [m].
    pub ring_mesh_deflection: Vec<f64>,
    /// Ring centre acceleration in the fixed frame, X and Y [m/s^2].
    pub ring_acceleration: (f64, f64),
    /// The same acceleration in carrier-frame components, x and y [m/s^2].
    pub ring_acceleration_carrier: (f64, f64),
    /// Sun centre displacement in the fixed frame, X and Y [m].
    pub sun_displacement: (f64, f64),
    /// Sun bearing force on the sun, fixed frame, and its equivalent stiffness (Eq. 13).
    pub bearing: BearingForce,
    /// Cosine and sine of the carrier angle theta_c [-], as the model evaluates them (for
    /// what turns carrier-frame quantities into the fixed frame, the sensors).
    pub carrier_trig: (f64, f64),
}

impl Outputs {
    /// Outputs sized for N planets.
    pub fn new(planets: usize) -> Self {
        Self {
            sun_mesh_force: vec![0.0; planets],
            ring_mesh_force: vec![0.0; planets],
            sun_mesh_stiffness: vec![0.0; planets],
            ring_mesh_stiffness: vec![0.0; planets],
            sun_mesh_deflection: vec![0.0; planets],
            ring_mesh_deflection: vec![0.0; planets],
            ..Default::default()
        }
    }
}

/// The translational-torsional planetary model.
///
/// The gear set, the bodies' masses and inertias and what is derived from them (base
/// radii, planet geometry, mesh phases, inverse masses) are read through getters: they are
/// fixed when the model is built, so that they stay consistent with each other. Mesh
/// stiffness and damping, errors, backlash, supports, bearings and gravity are public
/// fields (the modal analysis linearises a copy by setting them).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanetaryModel {
    /// The gear set.
    pub(crate) set: PlanetarySet,
    /// Number of planets N.
    pub(crate) planets: usize,
    /// Mass of each body [kg], in state order.
    pub(crate) mass: Vec<f64>,
    /// Polar inertia of each body [kg m^2], in state order.
    pub(crate) inertia: Vec<f64>,
    /// 1 / mass, in state order.
    inv_mass: Vec<f64>,
    /// 1 / inertia, in state order.
    inv_inertia: Vec<f64>,
    /// Base radii of sun, planet and ring [m].
    pub(crate) rb: (f64, f64, f64),
    /// Per-planet geometry.
    pub(crate) planet: Vec<PlanetGeometry>,
    /// Sun-planet meshes.
    pub sun_mesh: MeshKind,
    /// Ring-planet meshes.
    pub ring_mesh: MeshKind,
    /// Ring mesh position minus sun mesh position [cycles].
    pub(crate) ring_sun_phase: f64,
    /// Mesh errors.
    pub errors: MeshErrors,
    /// Backlash of each mesh along the line of action [m].
    pub backlash: f64,
    /// Housing supports of carrier, ring and sun (fixed frame).
    pub support: [LinearSupport; 3],
    /// Planet bearing on the carrier pin (carrier frame).
    pub planet_bearing: LinearSupport,
    /// The sun's rolling bearing, if modelled.
    pub sun_bearing: Option<HertzBearing>,
    /// Gravity along -Y [m/s^2].
    pub gravity: f64,
    /// (sin, cos) of 2 pi times the ring-sun phase.
    pub(crate) ring_sun_rotation: (f64, f64),
    /// Table-based sine and cosine for the right-hand side.
    #[serde(skip)]
    pub(crate) trig: epicycle_gear::FastTrig,
    /// The damaged pairs of each planet's meshes ([`crate::faults`]); empty for a healthy
    /// gear set (the right-hand side then takes its healthy path).
    #[serde(skip)]
    pub(crate) tooth_faults: Vec<crate::faults::PlanetFaults>,
}

/// The rotation by the carrier angle, for (x, y) pairs in SIMD lanes.
#[derive(Clone, Copy)]
struct Rotation {
    /// (cos, cos).
    c: F64x2,
    /// (-sin, sin).
    s: F64x2,
}

impl Rotation {
    /// Carrier-frame components to fixed-frame ones, R v = (c x - s y, s x + c y).
    #[inline(always)]
    fn to_fixed(self, v: F64x2) -> F64x2 {
        self.c * v + self.s * v.swap()
    }

    /// Fixed-frame components to carrier-frame ones, R^T v = (c x + s y, -s x + c y).
    #[inline(always)]
    fn to_carrier(self, v: F64x2) -> F64x2 {
        self.c * v - self.s * v.swap()
    }
}

/// What every planet's meshes share in one evaluation; lanes: 0 sun-planet, 1 ring-planet.
#[derive(Clone, Copy)]
struct MeshShared {
    /// Sun and ring positions and twists r_b (theta - theta_c).
    position: Central,
    /// Their velocities and twist rates.
    velocity: Central,
    /// (r_bp, -r_bp): the planet's twist enters the ring mesh with the minus sign.
    rbp_signed: F64x2,
    /// Planet teeth per radian of planet rotation, in mesh cycles.
    zp_cycles: f64,
    /// Mesh-frequency error amplitudes (the ring's with the ring-sun phase folded in).
    mesh_ac: F64x2,
    mesh_as: F64x2,
    /// The same times d(2 pi tau)/d(theta_p - theta_c) = -z_p.
    mesh_rate_ac: F64x2,
    mesh_rate_as: F64x2,
    /// (sin, cos) of the sun and ring angles relative to the carrier (runouts).
    runout_s: F64x2,
    runout_c: F64x2,
    /// Sun and ring rates relative to the carrier.
    runout_rate: F64x2,
    /// Mesh damping [N s/m].
    damping: F64x2,
    /// Torque arms of the mesh forces on sun and ring (r_bs, r_br), and on the carrier
    /// (r_bs + r_bp, r_br - r_bp).
    central_arm: F64x2,
    carrier_arm: F64x2,
}

/// What the planet pass leaves for the central bodies: forces (carrier frame, (x, y)
/// lanes) and torques of the meshes and planet bearings, and the sum over the planets of
/// X Q_y - Y Q_x of the carrier-frame forces (with the central bodies' share).
struct PlanetSums {
    carrier: F64x2,
    ring: F64x2,
    sun: F64x2,
    carrier_torque: f64,
    ring_torque: f64,
    sun_torque: f64,
    moment: f64,
}

/// Housing supports, sun bearing and weight on the central bodies: forces in
/// carrier-frame (x, y) lanes and the torsional supports' restoring torques.
struct SupportForces {
    carrier: F64x2,
    ring: F64x2,
    sun: F64x2,
    carrier_torque: f64,
    ring_torque: f64,
    sun_torque: f64,
}

/// Fixed-frame displacement and velocity of a central body at `q` with velocity `v`
/// (carrier-frame (x, y) lanes), the carrier turning at w; `w_cross` is (-w, w).
#[inline(always)]
fn to_fixed(q: F64x2, v: F64x2, w_cross: F64x2, rot: Rotation) -> (F64x2, F64x2) {
    (rot.to_fixed(q), rot.to_fixed(v + w_cross * q.swap()))
}

/// A housing support on a central body with position `q` and velocity `v` (x, y, theta):
/// its force plus `extra` (fixed frame, (x, y) lanes) and the weight `weight` [N], in
/// carrier-frame components, and its restoring torque [N m].
#[inline(always)]
fn support_force(
    s: &LinearSupport,
    weight: f64,
    q: &[f64],
    v: &[f64],
    w_cross: F64x2,
    rot: Rotation,
    extra: F64x2,
) -> (F64x2, f64) {
    let (d, vf) = to_fixed(F64x2::load_from(q), F64x2::load_from(v), w_cross, rot);
    let f = F64x2::new(-s.kx, -s.ky) * d - F64x2::new(s.cx, s.cy) * vf - F64x2::new(0.0, weight)
        + extra;
    let torque = s.kt * q[2] + s.ct * v[2];
    (rot.to_carrier(f), torque)
}

impl PlanetaryModel {
    /// Build from the parameters (gear set, supports, bearing, meshes, errors, faults),
    /// whose single-field rules have passed ([`Checked`]); what remains to refuse is what
    /// needs the gear set: its geometry, the damaged pairs and the sun bearing's defects.
    pub fn from_config(cfg: &Checked) -> Result<Self, PlanetaryError> {
        let set = PlanetarySet::from_params(&cfg.gear, &cfg.planets)?;
        let (sp, rp) = mesh_stiffness(&set, &cfg.mesh);
        let mut model = Self::new(set, sp.model, rp.model, cfg);
        let phases = MeshPhases::new(&model.set);
        model.tooth_faults =
            crate::faults::planet_faults(&model.set, &phases, &cfg.gear_faults, &cfg.mesh)
                .map_err(PlanetaryError::Invalid)?;
        if let Some(x) = crate::faults::load_path_gap(&model.set, &phases, &cfg.gear_faults) {
            return Err(PlanetaryError::Invalid(epicycle_params::FieldError::new(
                "gear_faults",
                format!(
                    "the missing teeth leave no planet with a tooth pair in contact on both its \
                     sun and ring meshes at {x:.3} mesh cycles: nothing carries the torque from \
                     the sun to the carrier, and the gear set cannot run under load"
                ),
                "leave fewer teeth missing: at every instant some planet must keep a pair in \
                 contact with the sun and one with the ring",
            )));
        }
        if cfg.bearing_faults.is_empty() {
            return Ok(model);
        }
        model
            .with_sun_bearing_defects(
                crate::faults::bearing_defects(&cfg.bearing_faults),
                "bearing_faults",
            )
            .map_err(|e| {
                let f = e.field();
                PlanetaryError::Invalid(epicycle_params::FieldError::new(
                    crate::faults::bearing_parameter_path(&f.path),
                    f.rule.clone(),
                    f.help.clone(),
                ))
            })
    }

    /// Build from a gear set and given stiffness models (the rest from `cfg`).
    fn new(
        set: PlanetarySet,
        sun_k: MeshStiffnessModel,
        ring_k: MeshStiffnessModel,
        cfg: &Checked,
    ) -> Self {
        let n = set.planet_count();
        let g = &cfg.gear;
        let mut mass = vec![cfg.carrier.mass_kg, g.ring.mass_kg, g.sun.mass_kg];
        let mut inertia = vec![
            cfg.carrier.inertia_kg_m2,
            g.ring.inertia_kg_m2,
            g.sun.inertia_kg_m2,
        ];
        for _ in 0..n {
            mass.push(g.planet.mass_kg);
            inertia.push(g.planet.inertia_kg_m2);
        }
        let (rbs, rbp, rbr) = (
            set.sun.base_radius,
            set.planet.base_radius,
            set.ring.base_radius,
        );
        let a_s = set.sun_planet.working_pressure_angle;
        let a_r = set.ring_planet.working_pressure_angle;
        let rc = set.center_distance;
        let phases = MeshPhases::new(&set);
        let planet = set
            .planet_angles
            .iter()
            .enumerate()
            .map(|(i, &psi)| PlanetGeometry {
                angle: psi,
                center: (rc * psi.cos(), rc * psi.sin()),
                n_sun: (-(psi - a_s).sin(), (psi - a_s).cos()),
                n_ring: ((psi + a_r).sin(), -(psi + a_r).cos()),
                sun_phase0: phases.sun_at_zero - phases.sun[i],
            })
            .collect();
        let xi = cfg.mesh.damping_ratio;
        let me = |ji: f64, jj: f64, ri: f64, rj: f64| ji * jj / (ji * rj * rj + jj * ri * ri);
        let (js, jp, jr) = (
            g.sun.inertia_kg_m2,
            g.planet.inertia_kg_m2,
            g.ring.inertia_kg_m2,
        );
        let sun_mesh = MeshKind {
            damping: 2.0 * xi * (sun_k.mean * me(js, jp, rbs, rbp)).sqrt(),
            stiffness: sun_k,
        };
        let ring_mesh = MeshKind {
            damping: 2.0 * xi * (ring_k.mean * me(jr, jp, rbr, rbp)).sqrt(),
            stiffness: ring_k,
        };
        let sup = &cfg.supports;
        let support = [
            LinearSupport::new(&sup.carrier, mass[CARRIER], inertia[CARRIER], rc),
            LinearSupport::new(&sup.ring, mass[RING], inertia[RING], rbr),
            LinearSupport::new(&sup.sun, mass[SUN], inertia[SUN], rbs),
        ];
        let planet_bearing = LinearSupport {
            kt: 0.0,
            ct: 0.0,
            ..LinearSupport::new(&sup.planet, g.planet.mass_kg, jp, rbp)
        };
        let errors = MeshErrors::new(&cfg.mesh_error, &set.planet_angles, a_s, a_r);
        Self {
            planets: n,
            inv_mass: mass.iter().map(|m| 1.0 / m).collect(),
            inv_inertia: inertia.iter().map(|j| 1.0 / j).collect(),
            mass,
            inertia,
            rb: (rbs, rbp, rbr),
            planet,
            sun_mesh,
            ring_mesh,
            ring_sun_phase: phases.ring_sun,
            ring_sun_rotation: (TAU * phases.ring_sun).sin_cos(),
            errors,
            backlash: set.backlash,
            support,
            planet_bearing,
            sun_bearing: HertzBearing::from_params(&cfg.sun_bearing),
            gravity: sup.gravity_m_per_s2,
            trig: epicycle_gear::FastTrig::new(),
            tooth_faults: Vec::new(),
            set,
        }
    }

    /// The damaged pairs of each planet's meshes (empty for a healthy gear set).
    pub fn tooth_faults(&self) -> &[crate::faults::PlanetFaults] {
        &self.tooth_faults
    }

    /// The gear set.
    pub fn set(&self) -> &PlanetarySet {
        &self.set
    }

    /// Number of planets N.
    pub fn planets(&self) -> usize {
        self.planets
    }

    /// Mass of each body [kg], in state order.
    pub fn mass(&self) -> &[f64] {
        &self.mass
    }

    /// Polar inertia of each body [kg m^2], in state order.
    pub fn inertia(&self) -> &[f64] {
        &self.inertia
    }

    /// Base radii of sun, planet and ring [m].
    pub fn base_radii(&self) -> (f64, f64, f64) {
        self.rb
    }

    /// Per-planet geometry, planet by planet.
    pub fn planet_geometry(&self) -> &[PlanetGeometry] {
        &self.planet
    }

    /// Ring mesh position minus sun mesh position [cycles].
    pub fn ring_sun_phase(&self) -> f64 {
        self.ring_sun_phase
    }

    /// A state at rest with every body at its nominal position.
    pub fn rest(&self) -> Vec<f64> {
        vec![0.0; self.state_len()]
    }

    /// A state turning as a rigid body: sun at `sun_speed` [rad/s], ring fixed, carrier and
    /// planets at their kinematic speeds ([`PlanetarySet::carrier_speed`],
    /// [`PlanetarySet::planet_speed_relative`]), every body at its nominal position.
    pub fn rigid_rotation(&self, sun_speed: f64) -> Vec<f64> {
        let mut x = self.rest();
        let dof = self.dof();
        let wc = self.set.carrier_speed(sun_speed);
        let planet_rel = self.set.planet_speed_relative(sun_speed);
        x[dof + 3 * SUN + THETA] = sun_speed;
        x[dof + 3 * CARRIER + THETA] = wc;
        for n in 0..self.planets {
            x[dof + 3 * state::planet(n) + THETA] = wc + planet_rel;
        }
        x
    }

    /// Length of the state vector.
    pub fn state_len(&self) -> usize {
        state::state_len(self.planets)
    }

    /// Degrees of freedom 3 (N + 3).
    pub fn dof(&self) -> usize {
        state::dof(self.planets)
    }

    /// Nominal position of body b in the carrier frame.
    fn nominal(&self, b: usize) -> (f64, f64) {
        if b >= 3 {
            self.planet[b - 3].center
        } else {
            (0.0, 0.0)
        }
    }

    /// Mesh positions (sun mesh, ring mesh) of planet n for the state `x` [cycles].
    pub fn mesh_positions(&self, x: &[f64], n: usize) -> (f64, f64) {
        let rel = x[state::pos(state::planet(n), THETA)] - x[state::pos(CARRIER, THETA)];
        let zp = self.set.planet.teeth as f64;
        let tau_s = self.planet[n].sun_phase0 - zp * rel / TAU;
        (tau_s, tau_s + self.ring_sun_phase)
    }

    /// State derivative. `dx` must have the state's length; `out`, when given, receives
    /// mesh forces, stiffnesses, the ring acceleration and the bearing force. Never allocates.
    pub fn rhs(&self, x: &[f64], ports: Ports, dx: &mut [f64], out: Option<&mut Outputs>) {
        // One body, two instances: the common call without outputs carries no output work
        // (no branches on `out` in the loops, no bearing stiffness).
        match out {
            Some(o) => self.rhs_impl::<true>(x, ports, dx, Some(o)),
            None => self.rhs_impl::<false>(x, ports, dx, None),
        }
    }

    /// [`Self::rhs`]; `OUT` tells whether `out` is given.
    ///
    /// The equations are those at the top of this file, arranged for speed in three stages:
    ///
    /// 1. [`Self::planet_pass`]: one pass over the planets computes each planet's mesh,
    ///    bearing and gravity forces and keeps the central bodies' sums in registers;
    /// 2. [`Self::central_supports`]: the housing supports, the sun bearing and gravity on
    ///    carrier, ring and sun;
    /// 3. [`Self::accelerations`]: forces into accelerations once the carrier's angular
    ///    acceleration is known.
    ///
    /// Forces given in the fixed frame (housing supports, the sun bearing, gravity) enter
    /// Q_theta_c with X Q_y - Y Q_x and the carrier equation removes exactly that again:
    /// both are left out, and the moment sum runs over the carrier-frame forces (meshes,
    /// planet bearings) only.
    ///
    /// A planet's two meshes are computed side by side in the two lanes of an `F64x2`:
    /// lane 0 is the sun-planet mesh, lane 1 the ring-planet mesh (see [`crate::mesh`]).
    ///
    /// The order of the terms is load-bearing: the results must stay bit-identical to the
    /// scalar formulas (every lane gives the bits of its scalar expression) and to the
    /// signals recorded so far, and with large angles r_bs (theta_s - theta_c) and
    /// r_bp (theta_p - theta_c) cancel to a micrometre, so any other rounding there would
    /// show in the force. The agreement with the scalar reference model
    /// (`reference.rs`) is guarded by the test `rhs_matches_the_reference_to_rounding`
    /// (`tests/planetary/rhs.rs`).
    #[inline(always)]
    fn rhs_impl<const OUT: bool>(
        &self,
        x: &[f64],
        ports: Ports,
        dx: &mut [f64],
        mut out: Option<&mut Outputs>,
    ) {
        let np = self.planets;
        let nb = np + 3;
        let dof = 3 * nb;
        let e = &self.errors;
        // Checks up front let the compiler drop the per-index bounds checks below.
        assert!(x.len() == 2 * dof && dx.len() == 2 * dof && self.planet.len() == np);
        assert!(
            e.planet_sun.len() == np
                && e.planet_ring.len() == np
                && e.sun_runout.len() == np
                && e.ring_runout.len() == np
                && self.mass.len() == nb
                && self.inv_mass.len() == nb
                && self.inv_inertia.len() == nb
        );
        let (q, v) = x.split_at(dof);
        let (dq, dv) = dx.split_at_mut(dof);
        let (qc, qp) = q.split_at(9);
        let (vc, vp) = v.split_at(9);
        let (dqc, dqp) = dq.split_at_mut(9);
        let (dvc, dvp) = dv.split_at_mut(9);
        // dq = v, body by body where the velocities are read anyway (fixed lengths: no
        // call to memcpy).
        dqc.copy_from_slice(vc);
        let tc = qc[3 * CARRIER + THETA];
        let w = vc[3 * CARRIER + THETA];
        // (sin, cos) of the carrier angle and of the sun bearing's cage angle, in one pair.
        let cage_ratio = self.sun_bearing.as_ref().map_or(0.0, |b| b.cage_ratio);
        let cage_angle = cage_ratio * qc[3 * SUN + THETA];
        let (s, c) = self
            .trig
            .sin_cos_cycles2(F64x2::new(tc * (1.0 / TAU), cage_angle * (1.0 / TAU)));
        let (sc, cc) = (s.lo(), c.lo());
        let cage = (s.hi(), c.hi());

        let shared = self.mesh_shared(qc, vc);
        // A healthy gear set takes the pass without the damaged-pair lookups.
        let sums = if self.tooth_faults.is_empty() {
            self.planet_pass::<OUT, false>(
                &shared,
                (sc, cc),
                qc,
                vc,
                qp,
                vp,
                dvp,
                out.as_deref_mut(),
            )
        } else {
            self.planet_pass::<OUT, true>(
                &shared,
                (sc, cc),
                qc,
                vc,
                qp,
                vp,
                dvp,
                out.as_deref_mut(),
            )
        };

        let rot = Rotation {
            c: F64x2::splat(cc),
            s: F64x2::new(-sc, sc),
        };
        let w_cross = F64x2::new(-w, w);
        let supports = self.central_supports::<OUT>(qc, vc, rot, w_cross, cage, out.as_deref_mut());

        let ring_f = self.accelerations(&sums, &supports, ports, qc, vc, qp, vp, dvc, dvp, dqp);

        if OUT {
            if let Some(o) = out {
                let m = &self.mass;
                let (ax, ay) = (ring_f.lo() / m[RING], ring_f.hi() / m[RING]);
                o.ring_acceleration = (cc * ax - sc * ay, sc * ax + cc * ay);
                o.carrier_trig = (cc, sc);
                o.ring_acceleration_carrier = (ax, ay);
                let d = rot.to_fixed(F64x2::load_from(&qc[3 * SUN..]));
                o.sun_displacement = (d.lo(), d.hi());
            }
        }
    }

    /// What every planet's meshes share in one evaluation, from the central bodies'
    /// positions `qc` and velocities `vc` (lane 0 sun-planet, lane 1 ring-planet).
    #[inline(always)]
    fn mesh_shared(&self, qc: &[f64], vc: &[f64]) -> MeshShared {
        let e = &self.errors;
        let trig = &self.trig;
        let tc = qc[3 * CARRIER + THETA];
        let w = vc[3 * CARRIER + THETA];
        let (rbs, rbp, rbr) = self.rb;
        // Planet teeth per radian of planet rotation, in mesh cycles.
        let zp_cycles = self.set.planet.teeth as f64 * (1.0 / TAU);

        // Sun and ring angles relative to the carrier, shared by all meshes' runout terms.
        let sun_rel = qc[3 * SUN + THETA] - tc;
        let ring_rel = qc[3 * RING + THETA] - tc;
        let sun_rel_rate = vc[3 * SUN + THETA] - w;
        let ring_rel_rate = vc[3 * RING + THETA] - w;
        let (runout_s, runout_c) =
            trig.sin_cos_cycles2(F64x2::new(sun_rel * (1.0 / TAU), ring_rel * (1.0 / TAU)));
        // The ring mesh position is the sun's shifted by a constant, so its mesh-frequency
        // error is a harmonic of the sun mesh position with the phase shift folded in (once
        // per call, not a rotation of (sin, cos) per planet).
        let ring_mesh = {
            let (sg, cg) = self.ring_sun_rotation;
            let h = &e.ring_mesh;
            Harmonic {
                ac: cg * h.ac - sg * h.as_,
                as_: sg * h.ac + cg * h.as_,
            }
        };
        let pair = F64x2::new;
        let mesh_ac = pair(e.sun_mesh.ac, ring_mesh.ac);
        let mesh_as = pair(e.sun_mesh.as_, ring_mesh.as_);
        // d(2 pi tau)/dt = -z_p (theta_p - theta_c)': the mesh-frequency error's rate is
        // the planet rate times these, the factor taken into the amplitudes once.
        let tau_per_rel = F64x2::splat(TAU * -zp_cycles);
        MeshShared {
            position: Central {
                x: pair(qc[3 * SUN], qc[3 * RING]),
                y: pair(qc[3 * SUN + 1], qc[3 * RING + 1]),
                twist: pair(rbs * sun_rel, rbr * ring_rel),
            },
            velocity: Central {
                x: pair(vc[3 * SUN], vc[3 * RING]),
                y: pair(vc[3 * SUN + 1], vc[3 * RING + 1]),
                twist: pair(rbs * sun_rel_rate, rbr * ring_rel_rate),
            },
            rbp_signed: pair(rbp, -rbp),
            zp_cycles,
            mesh_ac,
            mesh_as,
            mesh_rate_ac: mesh_ac * tau_per_rel,
            mesh_rate_as: mesh_as * tau_per_rel,
            runout_s,
            runout_c,
            runout_rate: pair(sun_rel_rate, ring_rel_rate),
            damping: pair(self.sun_mesh.damping, self.ring_mesh.damping),
            central_arm: pair(rbs, rbr),
            carrier_arm: pair(rbs + rbp, rbr - rbp),
        }
    }

    /// Mesh errors of planet `n` and their rates (lane 0 sun-planet, lane 1 ring-planet:
    /// `Harmonic::at` and `Harmonic::rate` in lanes), from (sin, cos) of the planet angle
    /// (`spn`, `cpn`) and of the sun mesh phase (`sms`, `cms`), all splat.
    #[inline(always)]
    fn mesh_errors(
        &self,
        shared: &MeshShared,
        n: usize,
        (spn, cpn): (F64x2, F64x2),
        (sms, cms): (F64x2, F64x2),
        rel_rate: f64,
    ) -> (F64x2, F64x2) {
        let e = &self.errors;
        let pair = F64x2::new;
        let (ps, pr) = (e.planet_sun[n], e.planet_ring[n]);
        let (planet_ac, planet_as) = (pair(ps.ac, pr.ac), pair(ps.as_, pr.as_));
        let (rs, rr) = (e.sun_runout[n], e.ring_runout[n]);
        let (runout_ac, runout_as) = (pair(rs.ac, rr.ac), pair(rs.as_, rr.as_));
        let (runout_s, runout_c) = (shared.runout_s, shared.runout_c);
        let err = (sms * shared.mesh_ac + cms * shared.mesh_as)
            + (spn * planet_ac + cpn * planet_as)
            + (runout_s * runout_ac + runout_c * runout_as);
        let err_rate = ((cms * shared.mesh_rate_ac - sms * shared.mesh_rate_as)
            + (cpn * planet_ac - spn * planet_as))
            * F64x2::splat(rel_rate)
            + (runout_c * runout_ac - runout_s * runout_as) * shared.runout_rate;
        (err, err_rate)
    }

    /// Stage 1, the planet pass: each planet's two mesh forces (lane 0 sun-planet, lane 1
    /// ring-planet), its bearing force on the carrier pin and its weight. The forces on
    /// each planet go into its acceleration slots `dvp` (divided by mass and inertia in
    /// stage 3); the reactions on sun, ring and carrier and the moment sum are returned.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn planet_pass<const OUT: bool, const FAULTS: bool>(
        &self,
        shared: &MeshShared,
        (sc, cc): (f64, f64),
        qc: &[f64],
        vc: &[f64],
        qp: &[f64],
        vp: &[f64],
        dvp: &mut [f64],
        mut out: Option<&mut Outputs>,
    ) -> PlanetSums {
        let trig = &self.trig;
        let tc = qc[3 * CARRIER + THETA];
        let w = vc[3 * CARRIER + THETA];
        let zp_cycles = shared.zp_cycles;
        let (sun_k, ring_k) = (&self.sun_mesh.stiffness, &self.ring_mesh.stiffness);
        let pb = &self.planet_bearing;
        // Gravity on a planet, in the carrier frame.
        let to_rot = |fx: f64, fy: f64| (cc * fx + sc * fy, -sc * fx + cc * fy);
        let (gx, gy) = to_rot(0.0, -self.mass[3] * self.gravity);
        let (xc, yc) = (qc[3 * CARRIER], qc[3 * CARRIER + 1]);
        let (vxc, vyc) = (vc[3 * CARRIER], vc[3 * CARRIER + 1]);
        let pair = F64x2::new;
        let zero = F64x2::splat(0.0);

        // Forces on the central bodies from the meshes and planet bearings, summed planet
        // by planet in registers: (sun, ring) in lanes, the carrier's alone.
        let (mut central_fx, mut central_fy, mut central_t) = (zero, zero, zero);
        let (mut fcx, mut fcy, mut fct) = (0.0, 0.0, 0.0);
        // Sum over the planets of X Q_y - Y Q_x of the carrier-frame forces.
        let mut moment = 0.0;
        let planets = self
            .planet
            .iter()
            .zip(qp.chunks_exact(3))
            .zip(vp.chunks_exact(3))
            .zip(dvp.chunks_exact_mut(3))
            .enumerate();
        for (n, (((pg, qn), vn), dvn)) in planets {
            let (xp, yp, tp) = (qn[0], qn[1], qn[2]);
            let (vxp, vyp, vtp) = (vn[0], vn[1], vn[2]);
            let rel = tp - tc;
            let rel_rate = vtp - w;
            let tau_s = pg.sun_phase0 - zp_cycles * rel;
            let tau_r = tau_s + self.ring_sun_phase;
            // (sin, cos) of the planet angle (lane 0) and the sun mesh phase (lane 1).
            let (s, c) = trig.sin_cos_cycles2(pair(rel * (1.0 / TAU), tau_s));
            let planet_angle = (s.splat_lo(), c.splat_lo());
            let mesh_phase = (s.splat_hi(), c.splat_hi());
            let (err, err_rate) = self.mesh_errors(shared, n, planet_angle, mesh_phase, rel_rate);

            // Deflections and their rates, then the forces.
            let normal_x = pair(pg.n_sun.0, -pg.n_ring.0);
            let normal_y = pair(pg.n_sun.1, -pg.n_ring.1);
            let rbp_signed = shared.rbp_signed;
            let d = mesh_deflections(
                shared.position,
                normal_x,
                normal_y,
                (xp, yp),
                rbp_signed,
                rel,
                err,
            );
            let dd = mesh_deflections(
                shared.velocity,
                normal_x,
                normal_y,
                (vxp, vyp),
                rbp_signed,
                rel_rate,
                err_rate,
            );
            let k = MeshStiffnessModel::eval_pair(sun_k, ring_k, pair(tau_s, tau_r));
            let k = if FAULTS {
                self.damaged_stiffness(n, k, d, tau_s, tau_r)
            } else {
                k
            };
            let f = mesh_forces(d, dd, k, shared.damping, self.backlash);

            // Planet bearing, in the carrier frame.
            let fbx = -pb.kx * (xp - xc) - pb.cx * (vxp - vxc);
            let fby = -pb.ky * (yp - yc) - pb.cy * (vyp - vyc);

            // Lanes (f_s n_x, -f_r m_x) and (f_s n_y, -f_r m_y): minus the forces on sun and
            // ring, and the two terms of the force on the planet.
            let (fnx, fny) = (f * normal_x, f * normal_y);
            central_fx = central_fx - fnx;
            central_fy = central_fy - fny;
            central_t = central_t - f * shared.central_arm;
            let carrier = f * shared.carrier_arm;
            fct = fct + carrier.lo() + carrier.hi();
            fcx -= fbx;
            fcy -= fby;

            let qx = fnx.sum() + fbx;
            let qy = fny.sum() + fby;
            let (xx, yy) = (pg.center.0 + xp, pg.center.1 + yp);
            moment += xx * qy - yy * qx;
            dvn[0] = qx + gx;
            dvn[1] = qy + gy;
            let planet_t = f * rbp_signed;
            dvn[2] = -planet_t.lo() - planet_t.hi();

            if OUT {
                if let Some(o) = out.as_deref_mut() {
                    o.sun_mesh_force[n] = f.lo();
                    o.ring_mesh_force[n] = f.hi();
                    o.sun_mesh_stiffness[n] = k.lo();
                    o.ring_mesh_stiffness[n] = k.hi();
                    o.sun_mesh_deflection[n] = d.lo();
                    o.ring_mesh_deflection[n] = d.hi();
                }
            }
        }
        let (fsx, frx) = (central_fx.lo(), central_fx.hi());
        let (fsy, fry) = (central_fy.lo(), central_fy.hi());
        let (fst, frt) = (central_t.lo(), central_t.hi());
        let (xs, ys) = (qc[3 * SUN], qc[3 * SUN + 1]);
        let (xr, yr) = (qc[3 * RING], qc[3 * RING + 1]);
        moment += xc * fcy - yc * fcx + xr * fry - yr * frx + xs * fsy - ys * fsx;
        PlanetSums {
            carrier: F64x2::new(fcx, fcy),
            ring: F64x2::new(frx, fry),
            sun: F64x2::new(fsx, fsy),
            carrier_torque: fct,
            ring_torque: frt,
            sun_torque: fst,
            moment,
        }
    }

    /// The mesh stiffness `k` of planet n (lanes: sun, ring) with its damaged pairs, at
    /// the mesh positions `tau_s`, `tau_r` and deflections `d` ([`crate::faults`]).
    #[inline(always)]
    fn damaged_stiffness(&self, n: usize, k: F64x2, d: F64x2, tau_s: f64, tau_r: f64) -> F64x2 {
        let Some(f) = self.tooth_faults.get(n) else {
            return k;
        };
        let mut ks = k.lo();
        for p in &f.sun {
            ks += p.correction(tau_s, d.lo());
        }
        let mut kr = k.hi();
        for p in &f.ring {
            kr += p.correction(tau_r, d.hi());
        }
        F64x2::new(ks.max(0.0), kr.max(0.0))
    }

    /// Stage 2, supports and bearing: the housing supports (fixed frame), the sun bearing
    /// and gravity on carrier, ring and sun, each as the force F in the fixed frame rotated
    /// into the carrier frame, R^T F, and the torsional support's torque.
    #[inline(always)]
    fn central_supports<const OUT: bool>(
        &self,
        qc: &[f64],
        vc: &[f64],
        rot: Rotation,
        w_cross: F64x2,
        cage: (f64, f64),
        out: Option<&mut Outputs>,
    ) -> SupportForces {
        let g = self.gravity;
        let m = &self.mass;
        let support = &self.support;
        let no_force = F64x2::splat(0.0);
        let (carrier, carrier_torque) = support_force(
            &support[CARRIER],
            m[CARRIER] * g,
            &qc[0..3],
            &vc[0..3],
            w_cross,
            rot,
            no_force,
        );
        let (ring, ring_torque) = support_force(
            &support[RING],
            m[RING] * g,
            &qc[3..6],
            &vc[3..6],
            w_cross,
            rot,
            no_force,
        );
        let bearing = match &self.sun_bearing {
            Some(bearing) => {
                let sun_q = F64x2::load_from(&qc[3 * SUN..]);
                let sun_v = F64x2::load_from(&vc[3 * SUN..]);
                let (d, vf) = to_fixed(sun_q, sun_v, w_cross, rot);
                // The defects turn with the sun (inner race) and its balls: they need the
                // sun's absolute angle, the cage's sin and cos being computed above.
                let theta = qc[3 * SUN + THETA];
                let bf = bearing.force_sum::<OUT>(d.lo(), d.hi(), vf.lo(), vf.hi(), cage, theta);
                if OUT {
                    if let Some(o) = out {
                        o.bearing = bf;
                    }
                }
                F64x2::new(bf.fx, bf.fy)
            }
            None => no_force,
        };
        let (sun, sun_torque) = support_force(
            &support[SUN],
            m[SUN] * g,
            &qc[6..9],
            &vc[6..9],
            w_cross,
            rot,
            bearing,
        );
        SupportForces {
            carrier,
            ring,
            sun,
            carrier_torque,
            ring_torque,
            sun_torque,
        }
    }

    /// Stage 3, accelerations: the carrier's angular acceleration from its equation, then
    /// every body's rotating-frame accelerations from the forces of stages 1 and 2 (the
    /// planets' forces are read from, and replaced in, `dvp`). Returns the total force on
    /// the ring (carrier frame), for the outputs.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn accelerations(
        &self,
        sums: &PlanetSums,
        supports: &SupportForces,
        ports: Ports,
        qc: &[f64],
        vc: &[f64],
        qp: &[f64],
        vp: &[f64],
        dvc: &mut [f64],
        dvp: &mut [f64],
        dqp: &mut [f64],
    ) -> F64x2 {
        let w = vc[3 * CARRIER + THETA];
        let wdot = (sums.carrier_torque - supports.carrier_torque + ports.carrier_torque
            - sums.moment)
            * self.inv_inertia[CARRIER];
        // Rotating-frame accelerations of a body at P = (X, Y) with velocity V under the
        // force F, in (x, y) lanes:
        //   F / m + 2 w (v_y, -v_x) + w^2 (X, Y) + w' (Y, -X).
        let w2 = F64x2::new(2.0 * w, -(2.0 * w));
        let ww = F64x2::splat(w * w);
        let wd = F64x2::new(wdot, -wdot);
        let accel = |f: F64x2, p: F64x2, v: F64x2, inv_m: f64| {
            f * F64x2::splat(inv_m) + w2 * v.swap() + ww * p + wd * p.swap()
        };
        let im = &self.inv_mass;
        let ii = &self.inv_inertia;
        let carrier_f = sums.carrier + supports.carrier;
        let ring_f = sums.ring + supports.ring;
        let sun_f = sums.sun + supports.sun;
        let body = |b: usize| {
            (
                F64x2::load_from(&qc[3 * b..]),
                F64x2::load_from(&vc[3 * b..]),
            )
        };
        let (carrier_q, carrier_v) = body(CARRIER);
        let (ring_q, ring_v) = body(RING);
        let (sun_q, sun_v) = body(SUN);
        accel(carrier_f, carrier_q, carrier_v, im[CARRIER]).store_to(&mut dvc[0..2]);
        dvc[3 * CARRIER + THETA] = wdot;
        accel(ring_f, ring_q, ring_v, im[RING]).store_to(&mut dvc[3..5]);
        dvc[3 * RING + THETA] = (sums.ring_torque - supports.ring_torque) * ii[RING];
        accel(sun_f, sun_q, sun_v, im[SUN]).store_to(&mut dvc[6..8]);
        dvc[3 * SUN + THETA] = (sums.sun_torque - supports.sun_torque + ports.sun_torque) * ii[SUN];
        let planets = self
            .planet
            .iter()
            .zip(qp.chunks_exact(3))
            .zip(vp.chunks_exact(3))
            .zip(dvp.chunks_exact_mut(3))
            .zip(dqp.chunks_exact_mut(3))
            .zip(&im[3..])
            .zip(&ii[3..]);
        for ((((((pg, qn), vn), dvn), dqn), &inv_m), &inv_j) in planets {
            dqn.copy_from_slice(vn);
            let p = F64x2::new(pg.center.0, pg.center.1) + F64x2::load_from(qn);
            let f = F64x2::load_from(dvn);
            accel(f, p, F64x2::load_from(vn), inv_m).store_to(dvn);
            dvn[2] *= inv_j;
        }
        ring_f
    }
    /// Kinetic energy in the fixed frame [J].
    pub fn kinetic_energy(&self, x: &[f64]) -> f64 {
        let nb = self.planets + 3;
        let (q, v) = x.split_at(3 * nb);
        let w = v[3 * CARRIER + THETA];
        let mut t = 0.0;
        for b in 0..nb {
            let (x0, y0) = self.nominal(b);
            let (xx, yy) = (x0 + q[3 * b], y0 + q[3 * b + 1]);
            let (vx, vy) = (v[3 * b] - w * yy, v[3 * b + 1] + w * xx);
            t += 0.5 * self.mass[b] * (vx * vx + vy * vy)
                + 0.5 * self.inertia[b] * v[3 * b + THETA].powi(2);
        }
        t
    }

    /// Potential energy of meshes (evaluated with the current stiffness, in contact or in
    /// back contact), linear supports and bearings, and gravity [J].
    pub fn potential_energy(&self, x: &[f64]) -> f64 {
        let nb = self.planets + 3;
        let (q, _) = x.split_at(3 * nb);
        let tc = q[3 * CARRIER + THETA];
        let (sc, cc) = tc.sin_cos();
        let (rbs, rbp, rbr) = self.rb;
        let zp = self.set.planet.teeth as f64;
        let mut u = 0.0;
        let at = |b: usize| (q[3 * b], q[3 * b + 1]);
        for (n, pg) in self.planet.iter().enumerate() {
            let p = 3 + n;
            let rel = q[3 * p + THETA] - tc;
            let tau_s = pg.sun_phase0 - zp * rel / TAU;
            let sun_twist = rbs * (q[3 * SUN + THETA] - tc);
            let ring_twist = rbr * (q[3 * RING + THETA] - tc);
            let d_s = sun_planet_deflection(pg.n_sun, at(SUN), at(p), sun_twist, rbp * rel);
            let d_r = ring_planet_deflection(pg.n_ring, at(RING), at(p), ring_twist, rbp * rel);
            let tau_r = tau_s + self.ring_sun_phase;
            let k = F64x2::new(
                self.sun_mesh.stiffness.eval(tau_s),
                self.ring_mesh.stiffness.eval(tau_r),
            );
            let k = if self.tooth_faults.is_empty() {
                k
            } else {
                self.damaged_stiffness(n, k, F64x2::new(d_s, d_r), tau_s, tau_r)
            };
            u += mesh_energy(d_s, k.lo(), self.backlash);
            u += mesh_energy(d_r, k.hi(), self.backlash);
            let pb = &self.planet_bearing;
            u += 0.5 * pb.kx * (q[3 * p] - q[3 * CARRIER]).powi(2)
                + 0.5 * pb.ky * (q[3 * p + 1] - q[3 * CARRIER + 1]).powi(2);
            let yy = sc * (pg.center.0 + q[3 * p]) + cc * (pg.center.1 + q[3 * p + 1]);
            u += self.mass[p] * self.gravity * yy;
        }
        for b in [CARRIER, RING, SUN] {
            let s = &self.support[b];
            let (dxf, dyf) = (
                cc * q[3 * b] - sc * q[3 * b + 1],
                sc * q[3 * b] + cc * q[3 * b + 1],
            );
            u += 0.5 * s.kx * dxf * dxf
                + 0.5 * s.ky * dyf * dyf
                + 0.5 * s.kt * q[3 * b + THETA].powi(2);
            u += self.mass[b] * self.gravity * dyf;
            if b == SUN {
                if let Some(br) = &self.sun_bearing {
                    let (mut s_, mut c_) = (br.cage_ratio * q[3 * SUN + THETA]).sin_cos();
                    let step = TAU / br.balls as f64;
                    for i in 0..br.balls {
                        // Less the ball's drop into a defect (0 for a healthy bearing).
                        let d = dxf * c_ + dyf * s_
                            - br.clearance
                            - br.ball_drop(i, q[3 * SUN + THETA]);
                        if d > 0.0 {
                            u += 0.4 * br.contact_stiffness * d.powf(2.5);
                        }
                        let a = br.cage_ratio * q[3 * SUN + THETA] + step * (i + 1) as f64;
                        (s_, c_) = a.sin_cos();
                    }
                }
            }
        }
        u
    }

    /// The model with local defects of the sun bearing (replacing any it had), checked
    /// by [`crate::bearing::BearingDefect::validate`] with the field paths `{path}[i]`.
    /// Refused with defects when the sun has no Hertz bearing.
    pub fn with_sun_bearing_defects(
        mut self,
        defects: Vec<BearingDefect>,
        path: &str,
    ) -> Result<Self, PlanetaryError> {
        self.sun_bearing = match self.sun_bearing.take() {
            Some(b) => Some(
                b.with_defects(defects, path)
                    .map_err(PlanetaryError::Invalid)?,
            ),
            None if defects.is_empty() => None,
            None => {
                return Err(PlanetaryError::Invalid(FieldError::new(
                    path,
                    "a bearing defect needs the rolling-element bearing, and the sun has none",
                    "set `sun_bearing.model = \"hertz\"` or remove the defects",
                )));
            }
        };
        Ok(self)
    }

    /// Mesh errors: set all amplitudes to zero.
    pub fn without_errors(mut self) -> Self {
        self.errors = MeshErrors::none(self.planets);
        self
    }

    /// Per-planet (sun, ring) error harmonics, for reporting.
    pub fn error_terms(&self) -> (&Harmonic, &Harmonic) {
        (&self.errors.sun_mesh, &self.errors.ring_mesh)
    }
}
