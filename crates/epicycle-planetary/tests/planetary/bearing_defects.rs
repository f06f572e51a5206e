//! Local defects of the sun bearing in the model: the right-hand side stays free of
//! allocation, a defect that cannot touch a ball leaves it bit for bit, a defect changes
//! it only while a loaded ball is over it, and in a run the defect's impacts repeat at the
//! ball-pass frequency.

use crate::common::{build, paper_run, strongest_line};
use epicycle_params::{BearingModel, Config};
use epicycle_planetary::{
    BearingDefect, DefectProfile, Outputs, PlanetaryModel, Ports, SUN, THETA, simulate,
};
use epicycle_testkit::alloc::count_allocations;
use epicycle_testkit::rng::SplitMix64;

fn model(defects: Vec<BearingDefect>) -> PlanetaryModel {
    build(&Config::default())
        .unwrap()
        .with_sun_bearing_defects(defects, "bearing_faults")
        .unwrap()
}

/// One defect of each kind, 1 mm wide and 20 um deep, the outer-race one in the load zone
/// of the sun's weight (-Y).
fn one_of_each() -> Vec<BearingDefect> {
    vec![
        BearingDefect::outer_race(-0.5 * std::f64::consts::PI, 1e-3, 2e-5),
        BearingDefect::inner_race(0.3, 1e-3, 2e-5).with_profile(DefectProfile::Ramped {
            entry: 0.6,
            exit: 0.1,
        }),
        BearingDefect::rolling_element(4, 1.0, 1e-3, 2e-5),
    ]
}

/// A state near the rigid rotation at 600 rpm with the sun displaced by `(x, y)` [m] in
/// the fixed frame (the carrier frame at carrier angle 0) and turned to `theta` [rad].
fn state(m: &PlanetaryModel, x: f64, y: f64, theta: f64) -> Vec<f64> {
    let mut s = m.rigid_rotation(62.8);
    s[3 * SUN] = x;
    s[3 * SUN + 1] = y;
    s[3 * SUN + THETA] = theta;
    s
}

#[test]
fn rhs_with_defects_does_not_allocate() {
    for defects in [one_of_each(), one_of_each()[..1].to_vec()] {
        let m = model(defects);
        let mut dx = vec![0.0; m.state_len()];
        let mut out = Outputs::new(m.planets());
        let mut rng = SplitMix64::new(7);
        let states: Vec<Vec<f64>> = (0..50)
            .map(|i| state(&m, 2e-5 * rng.sym(), 2e-5 * rng.sym(), 0.05 * i as f64))
            .collect();
        let ((), allocations) = count_allocations(|| {
            for x in &states {
                m.rhs(x, Ports::default(), &mut dx, None);
                m.rhs(x, Ports::default(), &mut dx, Some(&mut out));
            }
        });
        assert_eq!(allocations, 0, "the right-hand side allocated");
        assert!(dx.iter().all(|v| v.is_finite()));
    }
}

/// A defect of zero depth or width is no defect; a real one changes the derivative exactly
/// when a ball that is loaded without it sits over it, and keeps the healthy bits
/// otherwise. The potential energy follows the same compression.
#[test]
fn a_defect_changes_the_rhs_only_while_a_loaded_ball_is_over_it() {
    let healthy = model(Vec::new());
    let none = model(vec![
        BearingDefect::outer_race(-1.5, 1e-3, 0.0),
        BearingDefect::inner_race(0.2, 0.0, 1e-4),
    ]);
    let faulty = model(one_of_each());
    let b = faulty.sun_bearing.as_ref().unwrap();
    let len = healthy.state_len();
    let (mut d0, mut d1, mut d2) = (vec![0.0; len], vec![0.0; len], vec![0.0; len]);
    let (mut o0, mut o1) = (Outputs::new(3), Outputs::new(3));
    let mut rng = SplitMix64::new(0xB0A1);
    let (mut changed, mut same) = (0, 0);
    for i in 0..20_000 {
        let (x, y) = (3e-5 * rng.sym(), 3e-5 * rng.sym());
        let theta = 40.0 * rng.sym();
        let s = state(&healthy, x, y, theta);
        let ports = Ports {
            sun_torque: 2.0,
            carrier_torque: -12.0,
        };
        healthy.rhs(&s, ports, &mut d0, Some(&mut o0));
        none.rhs(&s, ports, &mut d1, None);
        assert_eq!(
            d0.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            d1.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
        faulty.rhs(&s, ports, &mut d2, Some(&mut o1));
        let cage = b.cage_ratio * theta;
        let over_loaded = (0..b.balls).any(|j| {
            let phi = cage + std::f64::consts::TAU * j as f64 / b.balls as f64;
            b.ball_drop(j, theta) > 1e-15 && x * phi.cos() + y * phi.sin() > b.clearance
        });
        if over_loaded {
            assert!(o1.bearing != o0.bearing, "state {i}");
            assert!(d2 != d0, "state {i}");
            changed += 1;
        } else if (0..b.balls).all(|j| b.ball_drop(j, theta) == 0.0) {
            assert_eq!(d0, d2, "state {i}");
            assert_eq!(o0.bearing, o1.bearing, "state {i}");
            same += 1;
        }
    }
    assert!(changed > 500 && same > 5000, "{changed} {same}");
    // The potential energy: ball 0 at the cage angle 0, over an outer-race defect there
    // (drop 10 um) and compressed by 20 um less the clearance c_r, loses
    // 2/5 K_c ((20 um - c_r)^2.5 - (10 um - c_r)^2.5).
    let over = model(vec![BearingDefect::outer_race(0.0, 1e-3, 1e-5)]);
    let s = healthy.rigid_rotation(0.0);
    let mut s1 = s.clone();
    s1[3 * SUN] = 2e-5;
    let du = |m: &PlanetaryModel| m.potential_energy(&s1) - m.potential_energy(&s);
    let kc = b.contact_stiffness;
    let c = b.clearance;
    let expected = 0.4 * kc * ((20e-6 - c).powf(2.5) - (10e-6 - c).powf(2.5));
    let lost = du(&healthy) - du(&over);
    assert!(
        (lost / expected - 1.0).abs() < 1e-6,
        "{lost} J, {expected} J"
    );
}

#[test]
fn defects_need_the_rolling_bearing_and_are_checked() {
    let mut c = Config::default();
    c.sun_bearing.model = BearingModel::None;
    let m = build(&c).unwrap();
    let e = m
        .clone()
        .with_sun_bearing_defects(one_of_each(), "bearing_faults")
        .unwrap_err();
    assert_eq!(e.field().path, "bearing_faults");
    assert!(m.with_sun_bearing_defects(Vec::new(), "f").is_ok());
    let e = build(&Config::default())
        .unwrap()
        .with_sun_bearing_defects(
            vec![
                BearingDefect::outer_race(0.0, 1e-3, 1e-5),
                BearingDefect::rolling_element(9, 0.0, 1e-3, 1e-5),
            ],
            "bearing_faults",
        )
        .unwrap_err();
    assert_eq!(e.field().path, "bearing_faults.1.ball");
}

/// The paper's gearbox at 600 rpm and 12 N m, its sun bearing loaded by the sun's weight,
/// with and without an outer-race defect at the bottom: the difference of the ring's
/// vibration is a train of impacts whose envelope (the squared difference) has its
/// strongest line at BPFO.
#[test]
fn an_outer_race_defect_shows_at_bpfo_in_a_run() {
    let ws = 600.0 / 60.0 * std::f64::consts::TAU;
    let (h, every) = (1e-5, 2);
    let run = paper_run(ws, h, every);
    let healthy = model(Vec::new());
    let faulty = model(vec![BearingDefect::outer_race(
        -0.5 * std::f64::consts::PI,
        1e-3,
        2e-5,
    )]);
    let x0 = healthy.rigid_rotation(ws);
    let (r0, r1) = (simulate(&healthy, &x0, &run), simulate(&faulty, &x0, &run));
    let start = r0.time.iter().position(|t| *t >= 0.2).unwrap();
    let env: Vec<f64> = r0.ring_accel_y[start..]
        .iter()
        .zip(&r1.ring_accel_y[start..])
        .map(|(a, b)| (b - a).powi(2))
        .collect();
    assert!(env.iter().any(|v| *v > 0.0), "the defect changed nothing");
    let bpfo = faulty
        .sun_bearing
        .as_ref()
        .unwrap()
        .fault_frequencies(10.0)
        .bpfo_hz;
    let fs = 1.0 / (h * every as f64);
    let (f, _) = strongest_line(&env, fs, 20.0, 60.0, 0.05);
    println!("strongest envelope line {f} Hz, BPFO {bpfo} Hz");
    assert!((f - bpfo).abs() < 0.5, "{f} Hz, BPFO {bpfo} Hz");
}
