//! The static operating point: it does not run away, converges where mesh errors open the
//! meshes, and is static.

use crate::common::{build, clean_config};
use epicycle_params::Config;
use epicycle_planetary::{CARRIER, Ports, THETA, pos};

#[test]
fn operating_point_search_does_not_run_away_when_errors_open_the_meshes() {
    // 20 um planet runouts at different phases, against a static mesh deflection of about
    // 0.1 um at this load: full Newton steps with the all-in-contact Jacobian ran away and
    // overflowed (the run then stopped at t = 0 as diverged).
    let mut c = Config::default();
    c.mesh_error.planet_runout_um = 20.0;
    c.mesh_error.planet_runout_phase_deg = vec![0.0, 120.0, 240.0];
    let m = build(&c).unwrap();
    let ws = 600.0 / 60.0 * std::f64::consts::TAU;
    let op = epicycle_planetary::operating_point(&m, ws, 2.0);
    assert!(op.state.iter().all(|v| v.is_finite()));
    // No worse than the rigid rotation it starts from.
    let start = m.rigid_rotation(ws);
    let ports = Ports {
        sun_torque: 2.0,
        carrier_torque: -2.0 * m.set().ratio(),
    };
    let force = |x: &[f64]| {
        let mut dx = vec![0.0; m.state_len()];
        m.rhs(x, ports, &mut dx, None);
        let dof = m.dof();
        (0..dof)
            .filter(|&i| i != pos(CARRIER, THETA))
            .map(|i| {
                let inertia = if i % 3 == THETA {
                    m.inertia()[i / 3]
                } else {
                    m.mass()[i / 3]
                };
                (dx[dof + i] * inertia).abs()
            })
            .fold(0.0, f64::max)
    };
    assert!(
        op.residual.is_finite() && op.residual <= force(&start),
        "{}",
        op.residual
    );
}

#[test]
fn operating_point_converges_where_mesh_errors_open_the_meshes() {
    // The default 1 um runouts at a light load (0.5 N m on the sun, 600 rpm) open meshes:
    // the all-in-contact quasi-Newton iteration stalled at 12 N; the Newton steps on the
    // residual's own Jacobian that follow it converge. So do 20 um runouts at per-planet
    // phases (from 10^2 N).
    let ws = 600.0 / 60.0 * std::f64::consts::TAU;
    let mut big = Config::default();
    big.mesh_error.planet_runout_um = 20.0;
    big.mesh_error.planet_runout_phase_deg = vec![0.0, 120.0, 240.0];
    for (c, ts) in [(Config::default(), 0.5), (big, 2.0)] {
        let m = build(&c).unwrap();
        let op = epicycle_planetary::operating_point(&m, ws, ts);
        let tolerance = 1e-9 * (1.0 + ts * 1e3);
        assert!(
            op.residual < tolerance,
            "{ts} N m: residual {} N after {} steps",
            op.residual,
            op.iterations
        );
    }
}

#[test]
fn operating_point_is_static() {
    // From the operating point, a constant-torque run stays put: no transient. (Mesh errors
    // off: at this light load a 1 um runout moves the load sharing by several per cent.)
    let mut c = clean_config();
    c.supports.gravity_m_per_s2 = 9.81;
    let m = build(&c).unwrap();
    let ws = 600.0 / 60.0 * std::f64::consts::TAU;
    let op = epicycle_planetary::operating_point(&m, ws, 2.0);
    assert!(op.residual < 1e-5, "residual {} N", op.residual);
    let mut dx = vec![0.0; m.state_len()];
    m.rhs(
        &op.state,
        Ports {
            sun_torque: 2.0,
            carrier_torque: -2.0 * m.set().ratio(),
        },
        &mut dx,
        None,
    );
    let dof = m.dof();
    let worst = dx[dof..]
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != pos(CARRIER, THETA))
        .map(|(_, a)| a.abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-3, "accelerations {worst}");
    // Each sun mesh carries its share of the torque.
    let mut out = epicycle_planetary::Outputs::new(3);
    m.rhs(&op.state, Ports::default(), &mut dx, Some(&mut out));
    let share = 2.0 / (3.0 * m.base_radii().0);
    for f in &out.sun_mesh_force {
        assert!((f / share - 1.0).abs() < 0.05, "{f} vs {share}");
    }
}
