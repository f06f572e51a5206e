//! The stiffness study (`epicycle stiffness`): the geometry of the gear set, the
//! time-varying mesh stiffness of both meshes (energy method and Fourier fit) and the mesh
//! phases.

use crate::study::{Column, StudyError, Table, write_study_dir, write_text};
use epicycle_gear::{MeshPair, MeshPhases, PlanetarySet};
use epicycle_gear::{PairStiffness, mesh_stiffness};
use epicycle_params::Config;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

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

/// One damaged tooth on one mesh: its pair's stiffness over its engagement.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FaultRow {
    /// The fault, as in run names (`sun-t0-crack-1.5mm`).
    pub fault: String,
    /// `sun-planet` or `ring-planet`.
    pub mesh: &'static str,
    /// Largest relative loss of the damaged pair's stiffness over its engagement [-].
    pub pair_loss_max: f64,
    /// Relative loss of its mean stiffness over the engagement [-].
    pub pair_loss_mean: f64,
    /// Lowest mesh stiffness while the damaged pair is in contact, healthy [N/m].
    pub mesh_min_healthy_n_per_m: f64,
    /// The same with the damage [N/m].
    pub mesh_min_damaged_n_per_m: f64,
    /// Largest profile deviation the pair must close before it carries load [um].
    pub deviation_max_um: f64,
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
    /// Each damaged tooth of `[[gear_faults]]` on each mesh it acts on (empty: healthy).
    pub faults: Vec<FaultRow>,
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
    /// The mesh stiffness over each damaged pair's engagement (empty: healthy).
    pub faults: Vec<DamagedCurve>,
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
        faults: Vec::new(),
        files: Vec::new(),
    };
    let mut study = StiffnessStudy {
        summary,
        faults: damaged_curves(&set, &cfg)?,
        set,
        sun_planet: sp,
        ring_planet: rp,
        samples_per_cycle: cfg.mesh.samples_per_cycle,
    };
    study.summary.faults = study.faults.iter().map(|c| c.row.clone()).collect();
    Ok(study)
}

/// Mesh cycles before and after the damaged pair's engagement in the fault table.
const FAULT_MARGIN_CYCLES: f64 = 1.0;

/// Samples per mesh cycle of the fault table.
const FAULT_SAMPLES_PER_CYCLE: usize = 120;

/// The mesh stiffness, healthy and damaged, over the engagement of one damaged pair.
#[derive(Debug, Clone)]
pub struct DamagedCurve {
    /// What the summary says of it.
    pub row: FaultRow,
    /// Mesh cycles from the damaged pair's entry (from -1 to the contact ratio + 1).
    pub cycle: Vec<f64>,
    /// Healthy mesh stiffness [N/m].
    pub healthy: Vec<f64>,
    /// With the damaged pair [N/m].
    pub damaged: Vec<f64>,
}

/// The damaged curves of every fault of `cfg` on every mesh it acts on.
fn damaged_curves(set: &PlanetarySet, cfg: &Config) -> Result<Vec<DamagedCurve>, StudyError> {
    use epicycle_gear::{MeshSide, ring_planet_method, sun_planet_method};
    use epicycle_planetary::{check_gear_fault, damage_of, damaged_meshes};
    let mut out = Vec::new();
    for (i, f) in cfg.gear_faults.iter().enumerate() {
        check_gear_fault(set, f, &format!("gear_faults.{i}")).map_err(StudyError::Config)?;
        for (side, on_gear1) in damaged_meshes(f) {
            let (method, mesh) = match side {
                MeshSide::Sun => (sun_planet_method(set), "sun-planet"),
                MeshSide::Ring => (
                    ring_planet_method(set, cfg.mesh.internal_foundation),
                    "ring-planet",
                ),
            };
            let damage = damage_of(f, method.pair().face_width);
            let (d1, d2) = match on_gear1 {
                true => (Some(&damage), None),
                false => (None, Some(&damage)),
            };
            let eps = method.pair().contact_ratio();
            let e = method.engagement(d1, d2, (eps * FAULT_SAMPLES_PER_CYCLE as f64) as usize + 1);
            let span = eps + 2.0 * FAULT_MARGIN_CYCLES;
            let n = (span * FAULT_SAMPLES_PER_CYCLE as f64).round() as usize;
            let cycle: Vec<f64> = (0..=n)
                .map(|j| -FAULT_MARGIN_CYCLES + span * j as f64 / n as f64)
                .collect();
            let healthy: Vec<f64> = cycle.iter().map(|&t| method.mesh_stiffness(t).0).collect();
            let damaged: Vec<f64> = cycle
                .iter()
                .map(|&t| method.damaged_mesh_stiffness(t, 0, d1, d2))
                .collect();
            let engaged = |v: &[f64]| {
                cycle
                    .iter()
                    .zip(v)
                    .filter(|(t, _)| (0.0..eps).contains(*t))
                    .map(|(_, k)| *k)
                    .fold(f64::INFINITY, f64::min)
            };
            out.push(DamagedCurve {
                row: FaultRow {
                    fault: f.to_string(),
                    mesh,
                    pair_loss_max: e.max_relative_loss(),
                    pair_loss_mean: e.mean_relative_loss(),
                    mesh_min_healthy_n_per_m: engaged(&healthy),
                    mesh_min_damaged_n_per_m: engaged(&damaged),
                    deviation_max_um: e.deviation.iter().fold(0.0_f64, |m, d| m.max(*d)) * 1e6,
                },
                cycle,
                healthy,
                damaged,
            });
        }
    }
    Ok(out)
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
        let mut tables = vec![Table {
            name: "stiffness".into(),
            columns: all,
        }];
        tables.extend(self.fault_table());
        tables
    }

    /// The table of `fault_stiffness.csv`: the mesh stiffness, healthy and damaged, over
    /// each damaged pair's engagement (one column pair per fault and mesh), against the
    /// mesh cycles from that pair's entry; none for a healthy gear set.
    fn fault_table(&self) -> Option<Table> {
        let first = self.faults.first()?;
        let mut columns = vec![Column::new("cycle_from_entry", "-", first.cycle.clone())];
        for c in &self.faults {
            let name = format!("{}_{}", c.row.fault, c.row.mesh).replace(['-', '.'], "_");
            columns.push(Column::new(
                format!("{name}_healthy_n_per_m"),
                "N/m",
                c.healthy.clone(),
            ));
            columns.push(Column::new(
                format!("{name}_damaged_n_per_m"),
                "N/m",
                c.damaged.clone(),
            ));
        }
        Some(Table {
            name: "fault_stiffness".into(),
            columns,
        })
    }

    /// Write the folder `dir`: `stiffness.csv`, `stiffness.svg` and `stiffness.png` (and
    /// the fault tables and figure), complete or absent; it replaces only an earlier
    /// `stiffness` folder or an empty one unless `force`. The files are recorded in the
    /// summary and returned.
    pub fn write(&mut self, dir: &Path, force: bool) -> Result<Vec<String>, StudyError> {
        let files = write_study_dir(dir, "stiffness", force, |tmp| {
            let csv_path = tmp.join("stiffness.csv");
            write_text(
                &csv_path,
                &csv(
                    &self.set,
                    &self.sun_planet,
                    &self.ring_planet,
                    self.samples_per_cycle,
                ),
            )?;
            let mut files = vec![csv_path];
            files.extend(
                figure(tmp, &self.set, &self.sun_planet, &self.ring_planet)?
                    .into_iter()
                    .map(PathBuf::from),
            );
            if let Some(table) = self.fault_table() {
                let path = tmp.join("fault_stiffness.csv");
                write_text(&path, &table_csv(&table))?;
                files.push(path);
                files.extend(
                    fault_figure(tmp, &self.faults)?
                        .into_iter()
                        .map(PathBuf::from),
                );
            }
            Ok(files)
        })?;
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

/// A table as CSV: a header of the column names, then the rows (shortest round-trip
/// decimals).
fn table_csv(t: &Table) -> String {
    let mut s = t
        .columns
        .iter()
        .map(|c| c.name.as_str())
        .collect::<Vec<_>>()
        .join(",");
    s.push('\n');
    for i in 0..t.rows() {
        let row: Vec<String> = t
            .columns
            .iter()
            .map(|c| format!("{:?}", c.values[i]))
            .collect();
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}

/// `fault_stiffness.svg` and `.png`: the mesh stiffness over each damaged pair's
/// engagement, healthy and damaged, one panel per fault and mesh.
fn fault_figure(dir: &Path, curves: &[DamagedCurve]) -> Result<Vec<String>, StudyError> {
    use epicycle_plot::{Figure, Panel, Series, Style};
    let scaled: Vec<(Vec<f64>, Vec<f64>)> = curves
        .iter()
        .map(|c| {
            (
                c.healthy.iter().map(|k| k * 1e-8).collect(),
                c.damaged.iter().map(|k| k * 1e-8).collect(),
            )
        })
        .collect();
    let panels: Vec<Panel> = curves
        .iter()
        .zip(&scaled)
        .map(|(c, (h, d))| {
            let series = vec![
                Series::new("healthy", &c.cycle, h, Style::Line(2)).colour((20, 70, 160)),
                Series::new("damaged", &c.cycle, d, Style::Line(2)).colour((200, 30, 30)),
            ];
            let mut p = Panel::new("mesh stiffness [1e8 N/m]", series);
            p.title = format!(
                "{} on the {} mesh: pair stiffness down {:.1} % at most, {:.1} % on average",
                c.row.fault,
                c.row.mesh,
                100.0 * c.row.pair_loss_max,
                100.0 * c.row.pair_loss_mean
            );
            p
        })
        .collect();
    let fig = Figure {
        height: 300 + 300 * panels.len() as u32,
        ..Figure::new(
            "Mesh stiffness over the damaged pair's engagement",
            "mesh cycles from the damaged pair's entry into contact",
            "",
        )
    };
    let mut files = Vec::new();
    for ext in ["svg", "png"] {
        let path = dir.join(format!("fault_stiffness.{ext}"));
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
        if !s.faults.is_empty() {
            let _ = writeln!(o, "\nDamaged teeth (pair stiffness over its engagement)");
            let _ = writeln!(
                o,
                "  {:<32} {:<12} {:>9} {:>9} {:>11} {:>11} {:>9}",
                "fault", "mesh", "loss max", "loss mean", "min healthy", "min damaged", "dev [um]"
            );
            for f in &s.faults {
                let _ = writeln!(
                    o,
                    "  {:<32} {:<12} {:>8.1}% {:>8.1}% {:>11.3e} {:>11.3e} {:>9.2}",
                    f.fault,
                    f.mesh,
                    100.0 * f.pair_loss_max,
                    100.0 * f.pair_loss_mean,
                    f.mesh_min_healthy_n_per_m,
                    f.mesh_min_damaged_n_per_m,
                    f.deviation_max_um
                );
            }
        }
        let _ = writeln!(o, "\nWritten: {}", s.files.join(", "));
        o
    }
}

crate::study::impl_study!(StiffnessStudy, StiffnessSummary);
