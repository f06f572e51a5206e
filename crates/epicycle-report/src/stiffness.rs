//! The stiffness study (`epicycle stiffness`): the geometry of the gear set, the
//! time-varying mesh stiffness of both meshes (energy method and Fourier fit) and the mesh
//! phases.

use crate::study::{Column, StudyError, Table, create_dir, write_text};
use epicycle_gear::stiffness::{PairStiffness, mesh_stiffness};
use epicycle_gear::{MeshPair, MeshPhases, PlanetarySet};
use epicycle_params::Config;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// Mesh cycles shown in the figure.
const FIGURE_CYCLES: usize = 3;

/// Options of the stiffness study.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StiffnessOptions {
    /// Number of Fourier harmonics of the fit [-] (`None`: `mesh.harmonics` of the
    /// parameters).
    pub harmonics: Option<usize>,
}

/// One gear of the set, in the summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GearRow {
    /// `sun`, `planet` or `ring`.
    pub name: &'static str,
    /// Number of teeth.
    pub teeth: u32,
    /// Profile shift coefficient x [-].
    pub profile_shift: f64,
    /// Reference diameter [mm].
    pub reference_diameter_mm: f64,
    /// Base diameter [mm].
    pub base_diameter_mm: f64,
    /// Tip diameter [mm].
    pub tip_diameter_mm: f64,
    /// Root diameter [mm].
    pub root_diameter_mm: f64,
    /// Face width [mm].
    pub face_width_mm: f64,
}

/// One mesh of the set, in the summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairRow {
    /// `sun-planet` or `ring-planet`.
    pub name: &'static str,
    /// Working pressure angle [deg].
    pub working_pressure_angle_deg: f64,
    /// Working centre distance [mm].
    pub center_distance_mm: f64,
    /// Length of the path of contact [mm].
    pub path_of_contact_mm: f64,
    /// Transverse contact ratio [-].
    pub contact_ratio: f64,
    /// Lowest stiffness over a mesh cycle [N/m] (along the line of action).
    pub stiffness_min_n_per_m: f64,
    /// Mean stiffness [N/m].
    pub stiffness_mean_n_per_m: f64,
    /// Highest stiffness [N/m].
    pub stiffness_max_n_per_m: f64,
    /// Highest stiffness with one tooth pair in contact [N/m] (`None`: never one pair).
    pub single_pair_max_n_per_m: Option<f64>,
    /// Mean stiffness per face width [N/(mm um)].
    pub mean_per_width_n_per_mm_um: f64,
    /// Harmonics of the Fourier fit.
    pub harmonics: usize,
    /// R^2 of the fit [-].
    pub r_squared: f64,
}

/// What `epicycle stiffness --json` prints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StiffnessSummary {
    /// Sun, planet and ring.
    pub gears: Vec<GearRow>,
    /// Sun-planet and ring-planet meshes.
    pub pairs: Vec<PairRow>,
    /// Angular positions of the planets [deg].
    pub planet_angles_deg: Vec<f64>,
    /// Sun-planet mesh phase of each planet [mesh cycles].
    pub sun_mesh_phase_cycles: Vec<f64>,
    /// Ring-planet mesh phase of each planet [mesh cycles].
    pub ring_mesh_phase_cycles: Vec<f64>,
    /// Ring mesh relative to the sun mesh of a planet [mesh cycles].
    pub ring_sun_phase_cycles: f64,
    /// The files written by [`StiffnessStudy::write`] (empty before).
    pub files: Vec<String>,
}

/// The result of [`stiffness`].
#[derive(Debug, Clone)]
pub struct StiffnessStudy {
    /// The summary.
    pub summary: StiffnessSummary,
    /// The gear set.
    pub set: PlanetarySet,
    /// Sun-planet stiffness (energy method and fit).
    pub sun_planet: PairStiffness,
    /// Ring-planet stiffness.
    pub ring_planet: PairStiffness,
    /// Samples per mesh cycle of the tables [-].
    pub samples_per_cycle: usize,
}

/// The gear set, the mesh stiffness of both meshes and the mesh phases of `cfg`.
pub fn stiffness(cfg: &Config, opts: &StiffnessOptions) -> Result<StiffnessStudy, StudyError> {
    let mut cfg = cfg.clone();
    if let Some(h) = opts.harmonics {
        cfg.mesh.harmonics = h;
        if let Some(e) = cfg.check().into_iter().find(|e| e.path == "mesh.harmonics") {
            return Err(StudyError::argument("harmonics", h, e.rule, e.help));
        }
    }
    crate::study::check_config(&cfg)?;
    let set = PlanetarySet::from_params(&cfg.gear, &cfg.planets)
        .map_err(|e| StudyError::Config(e.field().clone()))?;
    let (sp, rp) = mesh_stiffness(&set, &cfg.mesh);
    let phases = MeshPhases::new(&set);
    let summary = StiffnessSummary {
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
        files: Vec::new(),
    };
    Ok(StiffnessStudy {
        summary,
        set,
        sun_planet: sp,
        ring_planet: rp,
        samples_per_cycle: cfg.mesh.samples_per_cycle,
    })
}

impl StiffnessStudy {
    /// The table of `stiffness.csv`: stiffness against mesh cycle, one row per sample.
    pub fn tables(&self) -> Vec<Table> {
        let n = self.samples_per_cycle;
        let zp = self.set.planet.teeth as f64;
        let t: Vec<f64> = (0..n).map(|i| i as f64 / n as f64).collect();
        let energy = |p: &PairStiffness| -> (Vec<f64>, Vec<f64>) {
            (0..n)
                .map(|i| match &p.curve {
                    Some(c) => (c.samples[i], c.pairs[i] as f64),
                    None => (p.model.mean, 0.0),
                })
                .unzip()
        };
        let (ks, ps) = energy(&self.sun_planet);
        let (kr, pr) = energy(&self.ring_planet);
        let model = |p: &PairStiffness| t.iter().map(|&t| p.model.eval(t)).collect::<Vec<f64>>();
        let columns = vec![
            Column::new(
                "planet_angle_deg",
                "deg",
                t.iter().map(|t| t * 360.0 / zp).collect(),
            ),
            Column::new("sun_planet_energy_n_per_m", "N/m", ks),
            Column::new("sun_planet_model_n_per_m", "N/m", model(&self.sun_planet)),
            Column::new("sun_planet_pairs", "-", ps),
            Column::new("ring_planet_energy_n_per_m", "N/m", kr),
            Column::new("ring_planet_model_n_per_m", "N/m", model(&self.ring_planet)),
            Column::new("ring_planet_pairs", "-", pr),
        ];
        let mut all = vec![Column::new("mesh_cycle", "-", t)];
        all.extend(columns);
        vec![Table {
            name: "stiffness".into(),
            columns: all,
        }]
    }

    /// Write `stiffness.csv`, `stiffness.svg` and `stiffness.png` into `dir` (created if
    /// needed); the files are recorded in the summary and returned.
    pub fn write(&mut self, dir: &Path) -> Result<Vec<String>, StudyError> {
        create_dir(dir)?;
        let csv_path = dir.join("stiffness.csv");
        write_text(
            &csv_path,
            &csv(
                &self.set,
                &self.sun_planet,
                &self.ring_planet,
                self.samples_per_cycle,
            ),
        )?;
        let mut files = vec![csv_path.display().to_string()];
        files.extend(figure(dir, &self.set, &self.sun_planet, &self.ring_planet)?);
        self.summary.files = files.clone();
        Ok(files)
    }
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

/// `stiffness.svg` and `stiffness.png`: stiffness against planet angle over a few mesh
/// cycles, energy method (circles) and Fourier fit (line), one panel per pair (cf. Fig. 2).
fn figure(
    dir: &Path,
    set: &PlanetarySet,
    sp: &PairStiffness,
    rp: &PairStiffness,
) -> Result<Vec<String>, StudyError> {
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
    // short legend entries (the legend takes its width from the longest); the number of
    // harmonics is in the title
    let fit = "Fourier fit".to_string();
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
            format!(
                "Time-varying mesh stiffness over {FIGURE_CYCLES} mesh cycles (Fourier fit of {harmonics} harmonics)"
            ),
            format!("planet rotation angle [deg] (one mesh cycle = {deg_per_cycle:.2} deg)"),
            "",
        )
    };
    let mut files = Vec::new();
    for ext in ["svg", "png"] {
        let path = dir.join(format!("stiffness.{ext}"));
        epicycle_plot::panels(&path, &fig, &panels).map_err(|e| StudyError::output(&path, e))?;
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

impl StiffnessSummary {
    /// The summary as the text `epicycle stiffness` prints.
    pub fn text(&self) -> String {
        let s = self;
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
}

crate::study::impl_study!(StiffnessStudy, StiffnessSummary);
