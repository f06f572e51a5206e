//! `epicycle stiffness`: geometry and mesh stiffness of the gear set.

use epicycle_gear::stiffness::{PairStiffness, mesh_stiffness};
use epicycle_gear::{MeshPair, MeshPhases, PlanetarySet};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Mesh cycles shown in the figure.
const FIGURE_CYCLES: usize = 3;

/// Arguments of `epicycle stiffness`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Parameter file (TOML); any subset of `epicycle params`.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Number of Fourier harmonics (overrides `mesh.harmonics`).
    #[arg(long)]
    harmonics: Option<usize>,
    /// Directory for the CSV of stiffness against mesh angle and the figures.
    #[arg(long, default_value = "runs/stiffness")]
    out: PathBuf,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct GearRow {
    name: &'static str,
    teeth: u32,
    profile_shift: f64,
    reference_diameter_mm: f64,
    base_diameter_mm: f64,
    tip_diameter_mm: f64,
    root_diameter_mm: f64,
    face_width_mm: f64,
}

#[derive(Serialize)]
struct PairRow {
    name: &'static str,
    working_pressure_angle_deg: f64,
    center_distance_mm: f64,
    path_of_contact_mm: f64,
    contact_ratio: f64,
    stiffness_min_n_per_m: f64,
    stiffness_mean_n_per_m: f64,
    stiffness_max_n_per_m: f64,
    single_pair_max_n_per_m: Option<f64>,
    mean_per_width_n_per_mm_um: f64,
    harmonics: usize,
    r_squared: f64,
}

#[derive(Serialize)]
struct Summary {
    gears: Vec<GearRow>,
    pairs: Vec<PairRow>,
    planet_angles_deg: Vec<f64>,
    sun_mesh_phase_cycles: Vec<f64>,
    ring_mesh_phase_cycles: Vec<f64>,
    ring_sun_phase_cycles: f64,
    files: Vec<String>,
}

fn gear_row(name: &'static str, g: &epicycle_gear::GearGeometry) -> GearRow {
    GearRow {
        name,
        teeth: g.teeth,
        profile_shift: g.shift,
        reference_diameter_mm: 2e3 * g.reference_radius,
        base_diameter_mm: 2e3 * g.base_radius,
        tip_diameter_mm: 2e3 * g.tip_radius,
        root_diameter_mm: 2e3 * g.root_radius,
        face_width_mm: 1e3 * g.face_width,
    }
}

fn pair_row(name: &'static str, pair: &MeshPair, st: &PairStiffness) -> PairRow {
    let (min, max, single) = match &st.curve {
        Some(c) => (
            c.min(),
            c.max(),
            Some(c.single_pair_max()).filter(|v| v.is_finite()),
        ),
        None => (st.model.mean, st.model.mean, None),
    };
    PairRow {
        name,
        working_pressure_angle_deg: pair.working_pressure_angle.to_degrees(),
        center_distance_mm: pair.center_distance * 1e3,
        path_of_contact_mm: pair.path_length() * 1e3,
        contact_ratio: pair.contact_ratio(),
        stiffness_min_n_per_m: min,
        stiffness_mean_n_per_m: st.model.mean,
        stiffness_max_n_per_m: max,
        single_pair_max_n_per_m: single,
        mean_per_width_n_per_mm_um: st.model.mean / (pair.face_width * 1e3) / 1e6,
        harmonics: st.model.series.harmonics(),
        r_squared: st.model.r_squared,
    }
}

/// Compute and report.
pub fn run(a: Args) -> miette::Result<()> {
    let loaded = super::load(a.config.as_deref())?;
    let mut cfg = loaded.config.clone();
    if let Some(h) = a.harmonics {
        cfg.mesh.harmonics = h;
        let errors = cfg.check();
        if let Some(e) = errors.into_iter().find(|e| e.path == "mesh.harmonics") {
            return Err(miette::miette!(
                help = e.help.clone(),
                "--harmonics {h}: {}",
                e.rule
            ));
        }
    }
    let set = PlanetarySet::from_params(&cfg.gear, &cfg.planets)
        .map_err(|e| loaded.field_error(e.field()))?;
    let (sp, rp) = mesh_stiffness(&set, &cfg.mesh);
    let phases = MeshPhases::new(&set);

    super::create_dir(&a.out)?;
    let csv_path = a.out.join("stiffness.csv");
    std::fs::write(&csv_path, csv(&set, &sp, &rp, cfg.mesh.samples_per_cycle))
        .map_err(|e| miette::miette!("cannot write `{}`: {e}", csv_path.display()))?;

    let mut files = vec![csv_path.display().to_string()];
    files.extend(figure(&a.out, &set, &sp, &rp)?);
    let summary = Summary {
        gears: vec![
            gear_row("sun", &set.sun),
            gear_row("planet", &set.planet),
            gear_row("ring", &set.ring),
        ],
        pairs: vec![
            pair_row("sun-planet", &set.sun_planet, &sp),
            pair_row("ring-planet", &set.ring_planet, &rp),
        ],
        planet_angles_deg: set.planet_angles.iter().map(|a| a.to_degrees()).collect(),
        sun_mesh_phase_cycles: phases.sun.clone(),
        ring_mesh_phase_cycles: phases.ring.clone(),
        ring_sun_phase_cycles: phases.ring_sun,
        files,
    };
    super::emit(a.json, &summary, text)
}

/// `stiffness.svg` and `stiffness.png`: stiffness against planet angle over a few mesh
/// cycles, energy method (circles) and Fourier fit (line), one panel per pair (cf. Fig. 2).
fn figure(
    dir: &Path,
    set: &PlanetarySet,
    sp: &PairStiffness,
    rp: &PairStiffness,
) -> miette::Result<Vec<String>> {
    use epicycle_plot::{Figure, Panel, Series, Style};
    let deg_per_cycle = 360.0 / set.planet.teeth as f64;
    let cycles = FIGURE_CYCLES as f64;
    // (angle, stiffness [1e8 N/m]) of the energy method (at most 36 points per cycle) and the fit
    let data = |p: &PairStiffness| {
        let (mut ex, mut ey) = (Vec::new(), Vec::new());
        if let Some(c) = &p.curve {
            let n = c.samples.len();
            let stride = n.div_ceil(36).max(1);
            for k in 0..FIGURE_CYCLES {
                for i in (0..n).step_by(stride) {
                    ex.push((k as f64 + i as f64 / n as f64) * deg_per_cycle);
                    ey.push(c.samples[i] * 1e-8);
                }
            }
        }
        let m = 600 * FIGURE_CYCLES;
        let fx: Vec<f64> = (0..=m)
            .map(|i| cycles * i as f64 / m as f64 * deg_per_cycle)
            .collect();
        let fy: Vec<f64> = (0..=m)
            .map(|i| p.model.eval(cycles * i as f64 / m as f64) * 1e-8)
            .collect();
        (ex, ey, fx, fy)
    };
    let (s_ex, s_ey, s_fx, s_fy) = data(sp);
    let (r_ex, r_ey, r_fx, r_fy) = data(rp);
    let harmonics = sp.model.series.harmonics();
    let fit = format!("Fourier fit ({harmonics} harmonics)");
    fn panel<'a>(
        name: &str,
        pair: &MeshPair,
        st: &PairStiffness,
        fit: &str,
        e: (&'a [f64], &'a [f64]),
        f: (&'a [f64], &'a [f64]),
    ) -> Panel<'a> {
        // the fit under the energy-method circles
        let mut series = vec![Series::new(fit, f.0, f.1, Style::Line(1)).colour((200, 30, 30))];
        if !e.0.is_empty() {
            series.push(
                Series::new("energy method", e.0, e.1, Style::Circles(3)).colour((20, 70, 160)),
            );
        }
        let mut p = Panel::new("mesh stiffness [1e8 N/m]", series);
        p.title = format!(
            "{name}: contact ratio {:.3}, mean {:.3e} N/m, R^2 = {:.4}",
            pair.contact_ratio(),
            st.model.mean,
            st.model.r_squared
        );
        p
    }
    let panels = [
        panel(
            "sun-planet",
            &set.sun_planet,
            sp,
            &fit,
            (&s_ex, &s_ey),
            (&s_fx, &s_fy),
        ),
        panel(
            "ring-planet",
            &set.ring_planet,
            rp,
            &fit,
            (&r_ex, &r_ey),
            (&r_fx, &r_fy),
        ),
    ];
    let fig = Figure {
        height: 900,
        ..Figure::new(
            format!("Time-varying mesh stiffness over {FIGURE_CYCLES} mesh cycles"),
            format!("planet rotation angle [deg] (one mesh cycle = {deg_per_cycle:.2} deg)"),
            "",
        )
    };
    let mut files = Vec::new();
    for ext in ["svg", "png"] {
        let path = dir.join(format!("stiffness.{ext}"));
        epicycle_plot::panels(&path, &fig, &panels).map_err(|e| miette::miette!("{e}"))?;
        files.push(path.display().to_string());
    }
    Ok(files)
}

fn csv(set: &PlanetarySet, sp: &PairStiffness, rp: &PairStiffness, n: usize) -> String {
    let mut s = String::from(
        "mesh_cycle,planet_angle_deg,sun_planet_energy_n_per_m,sun_planet_model_n_per_m,sun_planet_pairs,ring_planet_energy_n_per_m,ring_planet_model_n_per_m,ring_planet_pairs\n",
    );
    let zp = set.planet.teeth as f64;
    for i in 0..n {
        let t = i as f64 / n as f64;
        let col = |p: &PairStiffness| match &p.curve {
            Some(c) => (c.samples[i], c.pairs[i]),
            None => (p.model.mean, 0),
        };
        let (ks, ps) = col(sp);
        let (kr, pr) = col(rp);
        let _ = writeln!(
            s,
            "{t:.6},{:.6},{ks:.6e},{:.6e},{ps},{kr:.6e},{:.6e},{pr}",
            t * 360.0 / zp,
            sp.model.eval(t),
            rp.model.eval(t)
        );
    }
    s
}

fn text(s: &Summary) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "Gear set (derived profile shifts)");
    let _ = writeln!(
        o,
        "  {:<7} {:>5} {:>8} {:>9} {:>9} {:>9} {:>9} {:>7}",
        "gear", "z", "x", "d [mm]", "d_b [mm]", "d_a [mm]", "d_f [mm]", "b [mm]"
    );
    for g in &s.gears {
        let _ = writeln!(
            o,
            "  {:<7} {:>5} {:>8.4} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>7.1}",
            g.name,
            g.teeth,
            g.profile_shift,
            g.reference_diameter_mm,
            g.base_diameter_mm,
            g.tip_diameter_mm,
            g.root_diameter_mm,
            g.face_width_mm
        );
    }
    let _ = writeln!(o, "\nMeshes");
    let _ = writeln!(
        o,
        "  {:<12} {:>8} {:>7} {:>9} {:>9} {:>9} {:>10} {:>9} {:>8}",
        "pair", "a_w [deg]", "eps", "min", "mean", "max", "single max", "N/mm/um", "R^2"
    );
    for p in &s.pairs {
        let single = p
            .single_pair_max_n_per_m
            .map_or("-".to_string(), |v| format!("{v:.3e}"));
        let _ = writeln!(
            o,
            "  {:<12} {:>8.3} {:>7.4} {:>9.3e} {:>9.3e} {:>9.3e} {:>10} {:>9.2} {:>8.4}",
            p.name,
            p.working_pressure_angle_deg,
            p.contact_ratio,
            p.stiffness_min_n_per_m,
            p.stiffness_mean_n_per_m,
            p.stiffness_max_n_per_m,
            single,
            p.mean_per_width_n_per_mm_um,
            p.r_squared
        );
    }
    let _ = writeln!(
        o,
        "  stiffness in N/m along the line of action; R^2 of the {}-harmonic Fourier fit (Eq. 9)",
        s.pairs[0].harmonics
    );
    let _ = writeln!(
        o,
        "  working centre distance {:.3} mm",
        s.pairs[0].center_distance_mm
    );
    let _ = writeln!(o, "\nMesh phases (cycles, Parker and Lin 2004)");
    for (i, a) in s.planet_angles_deg.iter().enumerate() {
        let _ = writeln!(
            o,
            "  planet {} at {:>7.2} deg: sun mesh {:.4}, ring mesh {:.4}",
            i + 1,
            a,
            s.sun_mesh_phase_cycles[i],
            s.ring_mesh_phase_cycles[i]
        );
    }
    let _ = writeln!(
        o,
        "  ring mesh relative to sun mesh of a planet: {:.4}",
        s.ring_sun_phase_cycles
    );
    let _ = writeln!(o, "\nWritten: {}", s.files.join(", "));
    o
}
