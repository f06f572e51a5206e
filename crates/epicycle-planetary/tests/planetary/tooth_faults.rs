//! Damaged teeth in the meshes: a damaged tooth changes the stiffness of the mesh it is in
//! only while its pair is in contact, once per its own kinematic period, planet by planet
//! in the order the tooth meets them.

use crate::common::{build, without_mesh_errors};
use epicycle_params::{Config, FaultyGear, GearFault, Missing, StiffnessModel};
use epicycle_planetary::{CARRIER, Outputs, PlanetaryModel, Ports, SUN, THETA, planet, pos};
use std::f64::consts::TAU;

fn missing(gear: FaultyGear, planet: u32, tooth: u32) -> GearFault {
    GearFault::Missing(Missing {
        gear,
        planet,
        tooth,
    })
}

/// The paper's gearbox with the energy-method table (no Fourier ringing), no errors.
fn config(faults: Vec<GearFault>) -> Config {
    let mut c = Config::default();
    c.mesh.stiffness_model = StiffnessModel::Table;
    without_mesh_errors(&mut c);
    c.gear_faults = faults;
    c
}

/// Mesh stiffness of every planet's (sun, ring) mesh with the gear set turned rigidly,
/// the sun by `s` sun mesh cycles (z_s (theta_s - theta_c) / 2 pi) relative to the carrier.
fn stiffness_at(m: &PlanetaryModel, s: f64) -> Vec<(f64, f64)> {
    let set = m.set();
    let (zs, zp, zr) = (
        set.sun.teeth as f64,
        set.planet.teeth as f64,
        set.ring.teeth as f64,
    );
    let sun_rel = TAU * s / zs;
    // Ring fixed: carrier angle from the sun's relative angle (theta_s - theta_c = (z_r / z_s) theta_c).
    let tc = sun_rel * zs / zr;
    let mut x = m.rest();
    x[pos(CARRIER, THETA)] = tc;
    x[pos(SUN, THETA)] = tc + sun_rel;
    for n in 0..m.planets() {
        x[pos(planet(n), THETA)] = tc - sun_rel * zs / zp;
    }
    let mut dx = vec![0.0; x.len()];
    let mut out = Outputs::new(m.planets());
    m.rhs(&x, Ports::default(), &mut dx, Some(&mut out));
    (0..m.planets())
        .map(|n| (out.sun_mesh_stiffness[n], out.ring_mesh_stiffness[n]))
        .collect()
}

/// The intervals (start, end) in sun mesh cycles where planet n's sun (`ring` false) or
/// ring mesh stiffness differs between the two models, over `cycles` cycles.
fn changed(
    a: &PlanetaryModel,
    b: &PlanetaryModel,
    n: usize,
    ring: bool,
    cycles: f64,
) -> Vec<(f64, f64)> {
    let step = 1.0 / 512.0;
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut inside = false;
    let mut s = 0.0;
    while s < cycles {
        let (ka, kb) = (stiffness_at(a, s)[n], stiffness_at(b, s)[n]);
        let differs = if ring { ka.1 != kb.1 } else { ka.0 != kb.0 };
        match (differs, inside) {
            (true, false) => out.push((s, s)),
            (true, true) => out.last_mut().unwrap().1 = s,
            _ => {}
        }
        inside = differs;
        s += step;
    }
    out
}

#[test]
fn a_sun_tooth_meets_the_planets_in_turn_every_z_s_over_n_cycles() {
    let healthy = build(&config(vec![])).unwrap();
    let faulty = build(&config(vec![missing(FaultyGear::Sun, 1, 4)])).unwrap();
    let contact = healthy.set().sun_planet.contact_ratio();
    let mut starts = Vec::new();
    for n in 0..3 {
        let sun = changed(&healthy, &faulty, n, false, 36.0);
        // Two engagements of the sun tooth in 36 cycles (every 17), each lasting the
        // contact ratio; the ring mesh never changes.
        assert_eq!(sun.len(), 2, "planet {}: {sun:?}", n + 1);
        for (a, b) in &sun {
            assert!((b - a - contact).abs() < 2.0 / 512.0, "{a} {b} {contact}");
        }
        assert!((sun[1].0 - sun[0].0 - 17.0).abs() < 1.5 / 512.0, "{sun:?}");
        assert!(changed(&healthy, &faulty, n, true, 36.0).is_empty());
        starts.push(sun[0].0);
    }
    // Planet 1, then 2, then 3, z_s / N = 5.667 cycles apart (the pairs enter exactly at
    // the planets' mesh phases, so the spacing is exact to the scan's resolution).
    let mut order: Vec<f64> = starts.clone();
    order.sort_by(f64::total_cmp);
    let first = starts.iter().position(|s| *s == order[0]).unwrap();
    for k in 0..3 {
        let n = (first + k) % 3;
        let next = (n + 1) % 3;
        let gap = (starts[next] - starts[n]).rem_euclid(17.0);
        assert!(
            (gap - 17.0 / 3.0).abs() < 1.5 / 512.0,
            "planet {} to {}: {gap}",
            n + 1,
            next + 1
        );
    }
    // Tooth 4 of the sun: tooth 0 is nearest planet 1's pitch point at the start, so tooth
    // 4 reaches planet 1 some 4 cycles later.
    assert!((starts[0] - 4.0).abs() < 1.0, "{starts:?}");
}

#[test]
fn a_planet_tooth_meets_the_sun_and_the_ring_once_per_planet_revolution() {
    let healthy = build(&config(vec![])).unwrap();
    let faulty = build(&config(vec![missing(FaultyGear::Planet, 2, 5)])).unwrap();
    // Sun mesh cycles per planet mesh cycle: the same (one mesh, one tooth pair each).
    let sun = changed(&healthy, &faulty, 1, false, 70.0);
    let ring = changed(&healthy, &faulty, 1, true, 70.0);
    assert_eq!((sun.len(), ring.len()), (2, 2), "{sun:?} {ring:?}");
    assert!((sun[1].0 - sun[0].0 - 34.0).abs() < 1.5 / 512.0);
    assert!((ring[1].0 - ring[0].0 - 34.0).abs() < 1.5 / 512.0);
    // Other planets are untouched.
    for n in [0, 2] {
        assert!(changed(&healthy, &faulty, n, false, 70.0).is_empty());
        assert!(changed(&healthy, &faulty, n, true, 70.0).is_empty());
    }
    // The tooth reaches the ring mesh about half a planet revolution after the sun mesh:
    // from its sun-side flank at the sun pitch point to its ring-side flank at the ring
    // pitch point the planet turns pi minus the tooth's half angles at the two working
    // pitch radii, less the pitch points' distances from the pairs' entries.
    let set = healthy.set();
    let zp = set.planet.teeth as f64;
    let rw_sun = set.planet.base_radius / set.sun_planet.working_pressure_angle.cos();
    let rw_ring = set.planet.base_radius / set.ring_planet.working_pressure_angle.cos();
    let (beta_s, beta_r) = (
        set.planet.half_angle(rw_sun),
        set.planet.half_angle(rw_ring),
    );
    let pitch = |pair: &epicycle_gear::MeshPair, rb1: f64| {
        (rb1 * pair.working_pressure_angle.tan() - pair.roll_start) / pair.base_pitch
    };
    let p_s = pitch(&set.sun_planet, set.sun.base_radius);
    let p_r = pitch(&set.ring_planet, set.planet.base_radius);
    let expected = zp / 2.0 - zp * (beta_s + beta_r) / TAU - p_r + p_s;
    let gap = (ring[0].0 - sun[0].0).rem_euclid(34.0);
    assert!(
        (gap - expected).abs() < 2.0 / 512.0,
        "ring - sun {gap}, geometry {expected}"
    );
}

#[test]
fn modes_are_those_of_the_healthy_mean_with_a_fault_present() {
    let healthy = build(&config(vec![])).unwrap();
    let faulty = build(&config(vec![missing(FaultyGear::Ring, 1, 40)])).unwrap();
    assert!(!faulty.tooth_faults().is_empty());
    let (a, b) = (
        epicycle_planetary::modes(&healthy),
        epicycle_planetary::modes(&faulty),
    );
    let f = |m: &epicycle_planetary::ModalAnalysis| -> Vec<u64> {
        m.modes.iter().map(|m| m.frequency_hz.to_bits()).collect()
    };
    assert_eq!(f(&a), f(&b));
}

#[test]
fn a_fault_built_again_takes_its_tables_from_the_memo_unchanged() {
    let crack = GearFault::Crack(epicycle_params::Crack {
        gear: FaultyGear::Planet,
        planet: 3,
        tooth: 9,
        length_mm: 1.25,
        angle_deg: 50.0,
        angle_past_centreline_deg: None,
        front: epicycle_params::CrackFront::Parabolic,
        front_width_mm: Some(13.0),
    });
    let t0 = std::time::Instant::now();
    let first = build(&config(vec![crack.clone()])).unwrap();
    let cold = t0.elapsed();
    let t1 = std::time::Instant::now();
    let again = build(&config(vec![crack])).unwrap();
    let warm = t1.elapsed();
    eprintln!("damaged-pair tables: built in {cold:?}, from the memo in {warm:?}");
    assert_eq!(first.tooth_faults(), again.tooth_faults());
    assert_eq!(first.tooth_faults()[2].sun.len(), 1);
    assert_eq!(first.tooth_faults()[2].ring.len(), 1);
}

/// A gear set whose missing teeth leave an instant with no planet in contact on both its
/// meshes cannot carry load, and is refused with the reason; one that keeps a load path
/// runs, and its mesh stiffness (an independent reading: the model's own, along a rigid
/// rotation) shows at every position a planet whose two meshes both carry.
#[test]
fn missing_teeth_that_break_the_load_path_are_refused() {
    let every = |gear: FaultyGear, planet: u32, teeth: u32| -> Vec<GearFault> {
        (0..teeth).map(|t| missing(gear, planet, t)).collect()
    };
    let c = Config::default();
    let (zs, zp, zr) = (c.gear.sun.teeth, c.gear.planet.teeth, c.gear.ring.teeth);
    let mut all_planets = Vec::new();
    for p in 1..=c.planets.count {
        all_planets.extend(every(FaultyGear::Planet, p, zp));
    }
    for faults in [
        every(FaultyGear::Sun, 1, zs),
        every(FaultyGear::Ring, 1, zr),
        all_planets,
    ] {
        let e = build(&config(faults)).err().unwrap();
        let text = e.to_string();
        assert!(text.contains("cannot run under load"), "{text}");
    }
    // Seeded sets of a few missing teeth: those accepted keep a load path throughout.
    let mut rng = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = |n: u32| {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng % u64::from(n)) as u32
    };
    let (mut accepted, mut refused) = (0, 0);
    for _ in 0..12 {
        let mut faults: Vec<GearFault> = Vec::new();
        for _ in 0..6 {
            let f = match next(3) {
                0 => missing(FaultyGear::Sun, 1, next(zs)),
                1 => missing(FaultyGear::Ring, 1, next(zr)),
                _ => missing(FaultyGear::Planet, 1 + next(c.planets.count), next(zp)),
            };
            if !faults.contains(&f) {
                faults.push(f);
            }
        }
        let Ok(m) = build(&config(faults)) else {
            refused += 1;
            continue;
        };
        accepted += 1;
        let mean = {
            let k = stiffness_at(&build(&config(vec![])).unwrap(), 0.0);
            k.iter().map(|p| p.0.min(p.1)).sum::<f64>() / k.len() as f64
        };
        for i in 0..(zs * 8) {
            let k = stiffness_at(&m, f64::from(i) / 8.0 + 0.01);
            assert!(
                k.iter()
                    .any(|&(ks, kr)| ks > 0.05 * mean && kr > 0.05 * mean),
                "no planet carries at {} cycles: {k:?}",
                f64::from(i) / 8.0
            );
        }
    }
    assert!(accepted > 0, "accepted {accepted}, refused {refused}");
}
