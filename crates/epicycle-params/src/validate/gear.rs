//! The gear set (`[gear]`), the planets (`[planets]`), the meshes (`[mesh]`) and their
//! errors (`[mesh_error]`).

use super::{Checker, MAX_MASS, MAX_STIFFNESS, WHY_MASS, above};
use crate::{Config, Gear};

/// The module, the tooth system, the material, the backlash and each gear.
pub(super) fn gear(k: &mut Checker, c: &Config) {
    let g = &c.gear;
    k.within(
        "gear.module_mm",
        g.module_mm,
        (0.1, 100.0),
        "mm",
        "the module",
        "from fine-pitch gears (0.1 mm) to the largest industrial ones (ISO 54 goes to 50 mm)",
    );
    k.within(
        "gear.pressure_angle_deg",
        g.pressure_angle_deg,
        (10.0, 35.0),
        "",
        "the pressure angle",
        "",
    );
    k.within(
        "gear.addendum_coef",
        g.addendum_coef,
        (0.5, 1.5),
        "",
        "the addendum coefficient",
        "",
    );
    k.within(
        "gear.dedendum_coef",
        g.dedendum_coef,
        (0.6, 2.0),
        "",
        "the dedendum coefficient",
        "",
    );
    if g.dedendum_coef <= g.addendum_coef {
        k.fail(
            "gear.dedendum_coef",
            format!(
                "the dedendum coefficient ({}) must exceed the addendum coefficient ({}) to leave a tip clearance",
                g.dedendum_coef, g.addendum_coef
            ),
            "use the ISO 53 basic rack: addendum 1.0, dedendum 1.25".into(),
        );
    }
    if let Some(a) = g.working_center_distance_mm {
        k.within(
            "gear.working_center_distance_mm",
            a,
            (1.0, 1e4),
            "mm",
            "the working centre distance",
            "from 1 mm to 10 m; whether the pairs reach it is the gear set's check",
        );
    }
    // Gear materials: polymers about 1-4 GPa, steels about 210 GPa, carbides 600 GPa.
    if !(g.youngs_modulus_pa.is_finite() && (1e8..=2e12).contains(&g.youngs_modulus_pa)) {
        k.fail(
            "gear.youngs_modulus_pa",
            format!(
                "Young's modulus of a gear material lies between 1e8 Pa (polymers) and 2e12 Pa, got {} Pa",
                g.youngs_modulus_pa
            ),
            "give it in pascals: steel is 2.06e11, a polymer about 3e9".into(),
        );
    }
    k.within(
        "gear.poisson_ratio",
        g.poisson_ratio,
        (0.0, 0.499),
        "",
        "Poisson's ratio",
        "",
    );
    // A quarter of the module (500 um for the 2 mm module): beyond the largest backlash
    // any gear standard recommends (about 0.1 m for coarse gears); more is a tooth
    // thinned away, not play.
    if g.module_mm.is_finite() && g.module_mm > 0.0 {
        let max = 250.0 * g.module_mm;
        k.within(
            "gear.backlash_um",
            g.backlash_um,
            (0.0, max),
            "um",
            "the backlash",
            &format!("at most a quarter of the module ({} mm)", g.module_mm),
        );
    } else {
        k.non_negative("gear.backlash_um", g.backlash_um, "the backlash");
    }
    for (name, gear, min_teeth) in [
        ("sun", &g.sun, 6),
        ("planet", &g.planet, 6),
        ("ring", &g.ring, 20),
    ] {
        wheel(k, c, name, gear, min_teeth);
    }
    if g.ring.teeth <= g.sun.teeth + g.planet.teeth {
        k.fail(
            "gear.ring.teeth",
            format!(
                "a planetary set needs more ring teeth than sun plus planet teeth ({} + {}), got {}",
                g.sun.teeth, g.planet.teeth, g.ring.teeth
            ),
            "for a coaxial set choose z_ring close to z_sun + 2 z_planet".into(),
        );
    }
}

/// One gear of the set, `gear.{name}`: its tooth count (at least `min_teeth`), face
/// width, mass, inertia, bore or rim and profile shift.
fn wheel(k: &mut Checker, c: &Config, name: &str, gear: &Gear, min_teeth: u32) {
    let g = &c.gear;
    let p = |f: &str| format!("gear.{name}.{f}");
    if gear.teeth < min_teeth || gear.teeth > 1000 {
        k.fail(
            &p("teeth"),
            format!(
                "the {name} must have between {min_teeth} and 1000 teeth, got {}",
                gear.teeth
            ),
            format!(
                "set `{}` to a tooth count of at least {min_teeth}",
                p("teeth")
            ),
        );
    }
    k.positive(&p("face_width_mm"), gear.face_width_mm, "the face width");
    if g.module_mm > 0.0 && gear.face_width_mm > 50.0 * g.module_mm {
        k.fail(
            &p("face_width_mm"),
            format!(
                "a face width of {} mm is above 50 modules ({} mm): the planar model assumes the load spread evenly across it",
                gear.face_width_mm,
                50.0 * g.module_mm
            ),
            format!(
                "give the face width in mm; 5 to 15 modules ({} to {} mm) is usual",
                5.0 * g.module_mm,
                15.0 * g.module_mm
            ),
        );
    }
    // Below a tenth of the module a tooth is a sliver that carries no load (face
    // widths are 5-15 modules in practice).
    if gear.face_width_mm > 0.0 && g.module_mm > 0.0 && gear.face_width_mm < 0.1 * g.module_mm {
        k.fail(
            &p("face_width_mm"),
            format!(
                "a face width of {} mm is below a tenth of the module ({} mm): the tooth cannot carry load",
                gear.face_width_mm, g.module_mm
            ),
            format!(
                "give the face width in mm; 5 to 15 modules ({} to {} mm) is usual",
                5.0 * g.module_mm,
                15.0 * g.module_mm
            ),
        );
    }
    k.within(
        &p("mass_kg"),
        gear.mass_kg,
        MAX_MASS,
        "kg",
        "the mass",
        WHY_MASS,
    );
    k.within(
        &p("inertia_kg_m2"),
        gear.inertia_kg_m2,
        MAX_MASS,
        "kg m^2",
        "the moment of inertia",
        WHY_MASS,
    );
    // The bore of an external gear lies inside its reference circle, the rim of the
    // ring outside it (and within ten reference radii) when its foundation term reads
    // it. The rim left under the teeth,
    // at least a module against the root circle of the solved shifts, is the gear
    // set's check (`epicycle-gear`).
    let reference = 0.5 * g.module_mm * gear.teeth as f64;
    if reference > 0.0 && reference.is_finite() {
        if name == "ring" && !c.mesh.internal_foundation {
            // Read only by the ring's foundation term, which is off: any size.
            k.within(
                &p("body_radius_mm"),
                gear.body_radius_mm,
                (1.0, 1e4),
                "mm",
                "the ring's outer rim radius",
                "from 1 mm to 10 m (it is read only with `mesh.internal_foundation = true`)",
            );
        } else if name == "ring" {
            k.within(
                &p("body_radius_mm"),
                gear.body_radius_mm,
                above(reference, 10.0 * reference),
                "mm",
                "the ring's outer rim radius",
                &format!(
                    "outside the ring's reference circle (radius {reference} mm, m z / 2) and within ten times it"
                ),
            );
        } else {
            k.within(
                &p("body_radius_mm"),
                gear.body_radius_mm,
                (0.1 * g.module_mm, reference),
                "mm",
                &format!("the {name}'s bore radius"),
                &format!(
                    "from a tenth of the module to the {name}'s reference circle (radius {reference} mm, m z / 2), which leaves a rim under the teeth"
                ),
            );
        }
    }
    if let Some(x) = gear.profile_shift {
        k.within(
            &p("profile_shift"),
            x,
            (-1.5, 2.5),
            "",
            "the profile shift coefficient",
            "",
        );
    }
}

/// The number of planets and their angles on the carrier.
pub(super) fn planets(k: &mut Checker, c: &Config) {
    let n = c.planets.count;
    if !(1..=16).contains(&n) {
        k.fail(
            "planets.count",
            format!("the number of planets must be between 1 and 16, got {n}"),
            "set `planets.count` to 3 for the paper's gearbox".into(),
        );
    }
    if let Some(angles) = &c.planets.angles_deg {
        if angles.len() != n as usize {
            k.fail(
                "planets.angles_deg",
                format!("{} angles are given for {n} planets", angles.len()),
                "give one angle per planet, or remove `planets.angles_deg` for equal spacing"
                    .into(),
            );
        }
        for (i, a) in angles.iter().enumerate() {
            if !(a.is_finite() && (0.0..360.0).contains(a)) {
                k.fail(
                    &format!("planets.angles_deg.{i}"),
                    format!("planet angles must lie in [0, 360) deg, got {a}"),
                    "give the angle counter-clockwise from the carrier x axis, in degrees".into(),
                );
            }
        }
        let mut sorted = angles.clone();
        sorted.sort_by(f64::total_cmp);
        if sorted.windows(2).any(|w| (w[1] - w[0]).abs() < 1e-9) {
            k.fail(
                "planets.angles_deg",
                "two planets are given the same angle".into(),
                "every planet needs its own position on the carrier".into(),
            );
        }
    }
}

/// The mesh stiffness sampling, harmonics, damping and constant stiffnesses.
pub(super) fn mesh(k: &mut Checker, c: &Config) {
    let m = &c.mesh;
    if m.samples_per_cycle < 64 || m.samples_per_cycle > 100_000 {
        k.fail(
            "mesh.samples_per_cycle",
            format!(
                "between 64 and 100000 samples per mesh cycle are needed, got {}",
                m.samples_per_cycle
            ),
            "720 resolves the single/double-pair transitions well".into(),
        );
    }
    if m.harmonics == 0 || 2 * m.harmonics >= m.samples_per_cycle {
        k.fail(
            "mesh.harmonics",
            format!(
                "the number of harmonics must be at least 1 and below half the samples per cycle ({}), got {}",
                m.samples_per_cycle, m.harmonics
            ),
            "the paper uses 100 harmonics".into(),
        );
    }
    k.within(
        "mesh.damping_ratio",
        m.damping_ratio,
        (0.0, 1.0),
        "",
        "the mesh damping ratio",
        "",
    );
    for (path, v) in [
        (
            "mesh.sun_planet_stiffness_n_per_m",
            m.sun_planet_stiffness_n_per_m,
        ),
        (
            "mesh.ring_planet_stiffness_n_per_m",
            m.ring_planet_stiffness_n_per_m,
        ),
    ] {
        if let Some(v) = v {
            k.within(
                path,
                v,
                (1e3, MAX_STIFFNESS),
                "N/m",
                "a constant mesh stiffness",
                "from 1e3 N/m (a rubber band) to a hundred times the stiffest steel mesh (1e8 to 1e10 N/m)",
            );
        }
    }
}

/// The mesh errors and runouts: amplitudes and phases.
pub(super) fn mesh_error(k: &mut Checker, c: &Config) {
    let g = &c.gear;
    let n = c.planets.count;
    let e = &c.mesh_error;
    for (path, v) in [
        ("mesh_error.sun_planet_mesh_um", e.sun_planet_mesh_um),
        ("mesh_error.ring_planet_mesh_um", e.ring_planet_mesh_um),
        ("mesh_error.planet_runout_um", e.planet_runout_um),
        ("mesh_error.sun_runout_um", e.sun_runout_um),
        ("mesh_error.ring_runout_um", e.ring_runout_um),
    ] {
        // A tenth of the module (200 um for the 2 mm module): beyond the runout and
        // profile tolerances of ISO 1328's coarsest grade for such gears.
        if g.module_mm.is_finite() && g.module_mm > 0.0 {
            k.within(
                path,
                v,
                (0.0, 100.0 * g.module_mm),
                "um",
                "an error amplitude",
                &format!(
                    "at most a tenth of the module ({} mm), beyond ISO 1328's coarsest tolerances",
                    g.module_mm
                ),
            );
        } else {
            k.non_negative(path, v, "an error amplitude");
        }
    }
    for (path, v) in [
        (
            "mesh_error.sun_planet_mesh_phase_deg",
            e.sun_planet_mesh_phase_deg,
        ),
        (
            "mesh_error.ring_planet_mesh_phase_deg",
            e.ring_planet_mesh_phase_deg,
        ),
        ("mesh_error.sun_runout_phase_deg", e.sun_runout_phase_deg),
        ("mesh_error.ring_runout_phase_deg", e.ring_runout_phase_deg),
    ] {
        k.angle(path, v, "a phase");
    }
    for (j, v) in e.planet_runout_phase_deg.iter().enumerate() {
        k.angle(
            &format!("mesh_error.planet_runout_phase_deg.{j}"),
            *v,
            "a phase",
        );
    }
    let np = e.planet_runout_phase_deg.len();
    if np != 1 && np != n as usize {
        k.fail(
            "mesh_error.planet_runout_phase_deg",
            format!("{np} phases are given for {n} planets"),
            "give one phase for all planets, or one per planet".into(),
        );
    }
}
