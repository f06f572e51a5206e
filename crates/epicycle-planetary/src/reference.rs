//! The scalar reference model of the right-hand side: the algorithm as it was before
//! [`PlanetaryModel::rhs`] was restructured for speed, one mesh at a time
//! ([`sun_planet_deflection`], [`ring_planet_deflection`], [`mesh_force`]), with its own
//! copies of the table-based sine and cosine, the stiffness-table interpolation and the
//! Hertz bearing, so that every change of the fast right-hand side can be checked against
//! it to rounding (the test `rhs_matches_the_reference_to_rounding`,
//! `tests/planetary/rhs.rs`). Also the pieces of that comparison: a small deterministic
//! generator, random states near the rigid rotation, and an evaluation flattened into one
//! vector.
//!
//! Compiled for the crate's tests and with the feature `reference`; not part of the
//! simulation.

use crate::mesh::{mesh_force, ring_planet_deflection, sun_planet_deflection};
use crate::model::{Outputs, PlanetaryModel, Ports};
use crate::state::{CARRIER, RING, SUN, THETA};
use crate::{BearingForce, HertzBearing};
use epicycle_gear::Interpolation;
use epicycle_gear::{MeshStiffnessModel, PeriodicTable};
use std::f64::consts::TAU;

const N: usize = 256;

fn floor(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t > x { t - 1.0 } else { t }
}

/// The 256-node table sine and cosine of `epicycle_gear::trig`.
struct Trig {
    table: Vec<(f64, f64)>,
}

impl Trig {
    fn new() -> Self {
        Self {
            table: (0..N)
                .map(|k| (TAU * k as f64 / N as f64).sin_cos())
                .collect(),
        }
    }

    fn sin_cos_cycles(&self, cycles: f64) -> (f64, f64) {
        let x = cycles * N as f64;
        let k = floor(x + 0.5);
        let d = (x - k) * (TAU / N as f64);
        let (sa, ca) = self.table[(k as i64 as usize) & (N - 1)];
        let d2 = d * d;
        let sd = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0)));
        let cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0)));
        (sa * cd + ca * sd, ca * cd - sa * sd)
    }

    fn sin_cos(&self, angle: f64) -> (f64, f64) {
        self.sin_cos_cycles(angle * (1.0 / TAU))
    }
}

/// `PeriodicTable::eval` on a copy of the table's padded data.
struct Table {
    data: Vec<f64>,
    n: usize,
    interpolation: Interpolation,
}

impl Table {
    fn new(t: &PeriodicTable) -> Self {
        let v = t.values();
        let n = v.len();
        let mut data = vec![v[n - 1]];
        data.extend_from_slice(v);
        data.push(v[0]);
        data.push(v[1]);
        Self {
            data,
            n,
            interpolation: t.interpolation(),
        }
    }

    fn eval(&self, tau: f64) -> f64 {
        let x = (tau - floor(tau)) * self.n as f64;
        let i = (x as usize).min(self.n - 1);
        let t = x - i as f64;
        let d = &self.data[i..i + 4];
        match self.interpolation {
            Interpolation::Linear => d[1] + t * (d[2] - d[1]),
            Interpolation::Cubic => {
                let (p0, p1, p2, p3) = (d[0], d[1], d[2], d[3]);
                let a = -0.5 * p0 + 1.5 * p1 - 1.5 * p2 + 0.5 * p3;
                let b = p0 - 2.5 * p1 + 2.0 * p2 - 0.5 * p3;
                let c = 0.5 * (p2 - p0);
                ((a * t + b) * t + c) * t + p1
            }
        }
    }
}

/// `HertzBearing::force_at_angle`, with the ball offsets rebuilt from the ball count,
/// ball by ball; the drop into the defects is the bearing's own (`ball_drop`).
struct Bearing {
    bearing: HertzBearing,
    offsets: Vec<(f64, f64)>,
    contact_stiffness: f64,
    clearance: f64,
    damping: f64,
    cage_ratio: f64,
}

impl Bearing {
    fn new(b: &HertzBearing) -> Self {
        let step = TAU / b.balls as f64;
        Self {
            bearing: b.clone(),
            offsets: (0..b.balls)
                .map(|i| (step * i as f64).sin_cos())
                .map(|(s, c)| (c, s))
                .collect(),
            contact_stiffness: b.contact_stiffness,
            clearance: b.clearance,
            damping: b.damping,
            cage_ratio: b.cage_ratio,
        }
    }

    fn force_at(
        &self,
        x: f64,
        y: f64,
        vx: f64,
        vy: f64,
        cage: (f64, f64),
        theta_shaft: f64,
    ) -> BearingForce {
        let (sc, cc) = cage;
        let mut out = BearingForce::default();
        for (i, &(co, so)) in self.offsets.iter().enumerate() {
            let c = cc * co - sc * so;
            let s = sc * co + cc * so;
            let d = x * c + y * s - self.clearance - self.bearing.ball_drop(i, theta_shaft);
            if d > 0.0 {
                let r = d.sqrt();
                let f = self.contact_stiffness * d * r;
                let k = 1.5 * self.contact_stiffness * r;
                out.fx -= f * c;
                out.fy -= f * s;
                out.kx += k * c * c;
                out.ky += k * s * s;
                out.loaded += 1;
            }
        }
        out.fx -= self.damping * vx;
        out.fy -= self.damping * vy;
        out
    }
}

fn nominal(m: &PlanetaryModel, b: usize) -> (f64, f64) {
    if b >= 3 {
        m.planet[b - 3].center
    } else {
        (0.0, 0.0)
    }
}

/// What the reference needs besides the model's public fields.
pub struct Reference {
    trig: Trig,
    sun_k: Table,
    ring_k: Table,
    bearing: Option<Bearing>,
}

impl Reference {
    pub fn new(m: &PlanetaryModel) -> Self {
        let table = |k: &MeshStiffnessModel| Table::new(&k.table);
        Self {
            trig: Trig::new(),
            sun_k: table(&m.sun_mesh.stiffness),
            ring_k: table(&m.ring_mesh.stiffness),
            bearing: m.sun_bearing.as_ref().map(Bearing::new),
        }
    }

    /// `PlanetaryModel::rhs` as it was.
    pub fn rhs(
        &self,
        m: &PlanetaryModel,
        x: &[f64],
        ports: Ports,
        dx: &mut [f64],
        mut out: Option<&mut Outputs>,
    ) {
        let nb = m.planets + 3;
        let dof = 3 * nb;
        assert!(x.len() == 2 * dof && dx.len() == 2 * dof && m.planet.len() == m.planets);
        let (q, v) = x.split_at(dof);
        let (dq, dv) = dx.split_at_mut(dof);
        dq.copy_from_slice(v);
        dv.fill(0.0);
        let tc = q[3 * CARRIER + THETA];
        let w = v[3 * CARRIER + THETA];
        let trig = &self.trig;
        let (sc, cc) = trig.sin_cos(tc);
        let (rbs, rbp, rbr) = m.rb;
        let zp_cycles = m.set.planet.teeth as f64 * (1.0 / TAU);

        let sun_rel = q[3 * SUN + THETA] - tc;
        let ring_rel = q[3 * RING + THETA] - tc;
        let sun_rel_rate = v[3 * SUN + THETA] - w;
        let ring_rel_rate = v[3 * RING + THETA] - w;
        let (ss, cs) = trig.sin_cos(sun_rel);
        let (sr, cr) = trig.sin_cos(ring_rel);
        let e = &m.errors;

        let mut central = [0.0f64; 9];
        for (n, pg) in m.planet.iter().enumerate() {
            let p = 3 + n;
            let (xp, yp, tp) = (q[3 * p], q[3 * p + 1], q[3 * p + 2]);
            let (vxp, vyp, vtp) = (v[3 * p], v[3 * p + 1], v[3 * p + 2]);
            let rel = tp - tc;
            let rel_rate = vtp - w;
            let tau_s = pg.sun_phase0 - zp_cycles * rel;
            let tau_r = tau_s + m.ring_sun_phase;
            let tau_rate = -zp_cycles * rel_rate;
            let (spn, cpn) = trig.sin_cos(rel);
            let (sms, cms) = trig.sin_cos_cycles(tau_s);
            let (sg, cg) = m.ring_sun_rotation;
            let (smr, cmr) = (sms * cg + cms * sg, cms * cg - sms * sg);

            let err_s =
                e.sun_mesh.at(sms, cms) + e.planet_sun[n].at(spn, cpn) + e.sun_runout[n].at(ss, cs);
            let err_s_rate = e.sun_mesh.rate(sms, cms, TAU * tau_rate)
                + e.planet_sun[n].rate(spn, cpn, rel_rate)
                + e.sun_runout[n].rate(ss, cs, sun_rel_rate);
            let (nx, ny) = pg.n_sun;
            let d_s = sun_planet_deflection(
                (nx, ny),
                (q[3 * SUN], q[3 * SUN + 1]),
                (xp, yp),
                rbs * sun_rel,
                rbp * rel,
            ) - err_s;
            let dd_s = sun_planet_deflection(
                (nx, ny),
                (v[3 * SUN], v[3 * SUN + 1]),
                (vxp, vyp),
                rbs * sun_rel_rate,
                rbp * rel_rate,
            ) - err_s_rate;
            let k_s = self.sun_k.eval(tau_s);
            let f_s = mesh_force(d_s, dd_s, k_s, m.sun_mesh.damping, m.backlash);
            central[3 * SUN] -= f_s * nx;
            central[3 * SUN + 1] -= f_s * ny;
            central[3 * SUN + THETA] -= f_s * rbs;
            dv[3 * p] += f_s * nx;
            dv[3 * p + 1] += f_s * ny;
            dv[3 * p + THETA] -= f_s * rbp;
            central[3 * CARRIER + THETA] += f_s * (rbs + rbp);

            let err_r = e.ring_mesh.at(smr, cmr)
                + e.planet_ring[n].at(spn, cpn)
                + e.ring_runout[n].at(sr, cr);
            let err_r_rate = e.ring_mesh.rate(smr, cmr, TAU * tau_rate)
                + e.planet_ring[n].rate(spn, cpn, rel_rate)
                + e.ring_runout[n].rate(sr, cr, ring_rel_rate);
            let (mx, my) = pg.n_ring;
            let d_r = ring_planet_deflection(
                (mx, my),
                (q[3 * RING], q[3 * RING + 1]),
                (xp, yp),
                rbr * ring_rel,
                rbp * rel,
            ) - err_r;
            let dd_r = ring_planet_deflection(
                (mx, my),
                (v[3 * RING], v[3 * RING + 1]),
                (vxp, vyp),
                rbr * ring_rel_rate,
                rbp * rel_rate,
            ) - err_r_rate;
            let k_r = self.ring_k.eval(tau_r);
            let f_r = mesh_force(d_r, dd_r, k_r, m.ring_mesh.damping, m.backlash);
            dv[3 * p] -= f_r * mx;
            dv[3 * p + 1] -= f_r * my;
            dv[3 * p + THETA] += f_r * rbp;
            central[3 * RING] += f_r * mx;
            central[3 * RING + 1] += f_r * my;
            central[3 * RING + THETA] -= f_r * rbr;
            central[3 * CARRIER + THETA] += f_r * (rbr - rbp);

            let pb = &m.planet_bearing;
            let fx = -pb.kx * (xp - q[3 * CARRIER]) - pb.cx * (vxp - v[3 * CARRIER]);
            let fy = -pb.ky * (yp - q[3 * CARRIER + 1]) - pb.cy * (vyp - v[3 * CARRIER + 1]);
            dv[3 * p] += fx;
            dv[3 * p + 1] += fy;
            central[3 * CARRIER] -= fx;
            central[3 * CARRIER + 1] -= fy;

            if let Some(o) = out.as_deref_mut() {
                o.sun_mesh_force[n] = f_s;
                o.ring_mesh_force[n] = f_r;
                o.sun_mesh_stiffness[n] = k_s;
                o.ring_mesh_stiffness[n] = k_r;
                o.sun_mesh_deflection[n] = d_s;
                o.ring_mesh_deflection[n] = d_r;
            }
        }

        dv[..9].copy_from_slice(&central);

        let to_rot = |fx: f64, fy: f64| (cc * fx + sc * fy, -sc * fx + cc * fy);
        for b in [CARRIER, RING, SUN] {
            let s = &m.support[b];
            let (xb, yb) = (q[3 * b], q[3 * b + 1]);
            let (vx, vy) = (v[3 * b] - w * yb, v[3 * b + 1] + w * xb);
            let (dxf, dyf) = (cc * xb - sc * yb, sc * xb + cc * yb);
            let (vxf, vyf) = (cc * vx - sc * vy, sc * vx + cc * vy);
            let mut fx = -s.kx * dxf - s.cx * vxf;
            let mut fy = -s.ky * dyf - s.cy * vyf - m.mass[b] * m.gravity;
            if b == SUN {
                if let Some(bearing) = &self.bearing {
                    let cage = trig.sin_cos(bearing.cage_ratio * q[3 * SUN + THETA]);
                    let theta = q[3 * SUN + THETA];
                    let bf = bearing.force_at(dxf, dyf, vxf, vyf, cage, theta);
                    fx += bf.fx;
                    fy += bf.fy;
                    if let Some(o) = out.as_deref_mut() {
                        o.bearing = bf;
                    }
                }
                if let Some(o) = out.as_deref_mut() {
                    o.sun_displacement = (dxf, dyf);
                }
            }
            let (qx, qy) = to_rot(fx, fy);
            dv[3 * b] += qx;
            dv[3 * b + 1] += qy;
            dv[3 * CARRIER + THETA] += xb * qy - yb * qx;
            let th = q[3 * b + THETA];
            dv[3 * b + THETA] -= s.kt * th + s.ct * v[3 * b + THETA];
        }
        if m.gravity != 0.0 {
            let (gx, gy) = to_rot(0.0, -m.mass[3] * m.gravity);
            for (n, pg) in m.planet.iter().enumerate() {
                let p = 3 + n;
                dv[3 * p] += gx;
                dv[3 * p + 1] += gy;
                let (xx, yy) = (pg.center.0 + q[3 * p], pg.center.1 + q[3 * p + 1]);
                dv[3 * CARRIER + THETA] += xx * gy - yy * gx;
            }
        }
        dv[3 * SUN + THETA] += ports.sun_torque;
        dv[3 * CARRIER + THETA] += ports.carrier_torque;

        let mut moment = 0.0;
        for b in 0..nb {
            let (x0, y0) = nominal(m, b);
            moment += (x0 + q[3 * b]) * dv[3 * b + 1] - (y0 + q[3 * b + 1]) * dv[3 * b];
        }
        let wdot = (dv[3 * CARRIER + THETA] - moment) / m.inertia[CARRIER];
        if let Some(o) = out {
            let (ax, ay) = (dv[3 * RING] / m.mass[RING], dv[3 * RING + 1] / m.mass[RING]);
            o.ring_acceleration = (cc * ax - sc * ay, sc * ax + cc * ay);
            o.ring_acceleration_carrier = (ax, ay);
        }
        for b in 0..nb {
            let (x0, y0) = nominal(m, b);
            let (xx, yy) = (x0 + q[3 * b], y0 + q[3 * b + 1]);
            // The model keeps 1 / mass and 1 / inertia, computed as here.
            let inv_m = 1.0 / m.mass[b];
            let (vx, vy) = (v[3 * b], v[3 * b + 1]);
            dv[3 * b] = dv[3 * b] * inv_m + 2.0 * w * vy + w * w * xx + wdot * yy;
            dv[3 * b + 1] = dv[3 * b + 1] * inv_m - 2.0 * w * vx + w * w * yy - wdot * xx;
            dv[3 * b + THETA] *= 1.0 / m.inertia[b];
        }
        dv[3 * CARRIER + THETA] = wdot;
    }
}

/// Everything an evaluation gives, in one vector: dx, then the outputs.
pub fn flatten(dx: &[f64], o: Option<&Outputs>) -> Vec<f64> {
    let mut v = dx.to_vec();
    if let Some(o) = o {
        for s in [
            &o.sun_mesh_force,
            &o.ring_mesh_force,
            &o.sun_mesh_stiffness,
            &o.ring_mesh_stiffness,
            &o.sun_mesh_deflection,
            &o.ring_mesh_deflection,
        ] {
            v.extend_from_slice(s);
        }
        v.extend_from_slice(&[
            o.ring_acceleration.0,
            o.ring_acceleration.1,
            o.ring_acceleration_carrier.0,
            o.ring_acceleration_carrier.1,
            o.sun_displacement.0,
            o.sun_displacement.1,
            o.bearing.fx,
            o.bearing.fy,
            o.bearing.kx,
            o.bearing.ky,
            o.bearing.loaded as f64,
        ]);
    }
    v
}
