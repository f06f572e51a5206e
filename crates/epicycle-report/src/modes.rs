//! The modes study (`epicycle modes`): natural frequencies, mode types and shapes of the
//! linearised gearbox, the frequencies at a speed (gyroscopic terms) and the Campbell
//! diagram with its crossings.

use crate::study::{Column, StudyError, Table, write_study_dir, write_text};
use epicycle_params::Config;
use epicycle_planetary::{
    Campbell, ModalAnalysis, ModeKind, PlanetaryModel, campbell, modes as modal_modes,
    modes_at_speed,
};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Sun speeds of the Campbell diagram: this many intervals from 0 to the highest speed.
const CAMPBELL_INTERVALS: usize = 40;

/// Highest speed a modes study accepts [rpm]: far above any gearbox; beyond some 1e100 rpm
/// the gyroscopic eigenproblem overflows.
pub(crate) const MAX_SPEED_RPM: f64 = 1e6;

/// Most mesh harmonics a Campbell diagram draws.
pub const MAX_HARMONICS: usize = 100;

/// Options of the modes study.
#[derive(Debug, Clone, PartialEq)]
pub struct ModesOptions {
    /// Sun (motor side) speed [rpm] at which to add the frequencies with the gyroscopic
    /// terms (`None`: none).
    pub speed_rpm: Option<f64>,
    /// Highest sun speed of the Campbell diagram [rpm] (default 2000).
    pub max_speed_rpm: f64,
    /// Mesh-frequency harmonics of the Campbell diagram, `0..=`[`MAX_HARMONICS`] (default 5).
    pub harmonics: usize,
    /// Top of the Campbell figure's frequency axis [Hz] (`None`: the highest mesh harmonic
    /// at the highest speed).
    pub max_freq_hz: Option<f64>,
}

impl Default for ModesOptions {
    fn default() -> Self {
        ModesOptions {
            speed_rpm: None,
            max_speed_rpm: 2000.0,
            harmonics: 5,
            max_freq_hz: None,
        }
    }
}

/// One mode in the summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeRow {
    /// Mode number (1-based, by increasing frequency).
    pub mode: usize,
    /// Natural frequency at rest [Hz].
    pub frequency_hz: f64,
    /// Rigid-body, rotational, translational or planet mode.
    pub kind: ModeKind,
    /// How many modes share the frequency.
    pub multiplicity: usize,
    /// The bodies that move most.
    pub dominant: Vec<String>,
    /// Natural frequency at `speed_rpm` [Hz], when a speed was given.
    pub frequency_at_speed_hz: Option<f64>,
}

/// A speed where a mesh harmonic meets a natural frequency (Campbell diagram).
#[derive(Serialize, Clone, Copy, PartialEq, Debug)]
pub struct Crossing {
    /// Mesh harmonic n of n x f_m.
    pub harmonic: usize,
    /// Sun speed [rpm].
    pub speed_rpm: f64,
    /// Frequency [Hz].
    pub frequency_hz: f64,
}

/// What `epicycle modes --json` prints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModesSummary {
    /// Number of planets.
    pub planets: usize,
    /// The speed of `frequency_at_speed_hz` [rpm].
    pub speed_rpm: Option<f64>,
    /// The modes.
    pub modes: Vec<ModeRow>,
    /// Campbell diagram crossings, by harmonic and speed.
    pub crossings: Vec<Crossing>,
    /// The files written by [`ModesStudy::write`] (empty before).
    pub files: Vec<String>,
}

/// The result of [`modes`].
#[derive(Debug, Clone)]
pub struct ModesStudy {
    /// The summary.
    pub summary: ModesSummary,
    /// Modes and shapes.
    pub analysis: ModalAnalysis,
    /// Campbell diagram data.
    pub campbell: Campbell,
    /// Top of the Campbell figure's frequency axis [Hz] (`None`: automatic).
    pub max_freq_hz: Option<f64>,
}

/// The modes of the gearbox of `cfg` and its Campbell diagram.
pub fn modes(cfg: &Config, opts: &ModesOptions) -> Result<ModesStudy, StudyError> {
    if let Some(s) = opts.speed_rpm
        && !(s.is_finite() && (0.0..=MAX_SPEED_RPM).contains(&s))
    {
        return Err(StudyError::argument(
            "speed_rpm",
            s,
            format!("not a valid speed: must be a number of rpm from 0 to {MAX_SPEED_RPM:e}"),
            "give the sun speed in rpm, e.g. 1200",
        ));
    }
    crate::study::positive("max_speed_rpm", opts.max_speed_rpm, "rpm")?;
    if opts.max_speed_rpm > MAX_SPEED_RPM {
        return Err(StudyError::argument(
            "max_speed_rpm",
            opts.max_speed_rpm,
            format!("at most {MAX_SPEED_RPM:e} rpm"),
            "give the highest sun speed of the diagram in rpm, e.g. 2000",
        ));
    }
    if let Some(f) = opts.max_freq_hz {
        crate::study::positive("max_freq_hz", f, "Hz")?;
    }
    if opts.harmonics > MAX_HARMONICS {
        return Err(StudyError::argument(
            "harmonics",
            opts.harmonics,
            format!("at most {MAX_HARMONICS} mesh harmonics"),
            "draw fewer mesh harmonics, e.g. 5",
        ));
    }
    let cfg = crate::study::check_config(cfg)?;
    let model =
        PlanetaryModel::from_config(&cfg).map_err(|e| StudyError::Config(e.field().clone()))?;
    let analysis = modal_modes(&model);
    let at_speed = opts.speed_rpm.map(|rpm| {
        let carrier = model
            .set()
            .carrier_speed(rpm / 60.0 * std::f64::consts::TAU);
        modes_at_speed(&model, carrier).frequency_hz
    });
    let speeds: Vec<f64> = (0..=CAMPBELL_INTERVALS)
        .map(|i| opts.max_speed_rpm * i as f64 / CAMPBELL_INTERVALS as f64)
        .collect();
    let cd = campbell(&model, &speeds, opts.harmonics);
    let curves = natural_curves(&cd, &rigid(&analysis));
    let crossings = crossings(&cd, &curves);
    let rows = analysis
        .modes
        .iter()
        .enumerate()
        .map(|(i, m)| ModeRow {
            mode: i + 1,
            frequency_hz: m.frequency_hz,
            kind: m.kind,
            multiplicity: m.multiplicity,
            dominant: m.dominant.clone(),
            frequency_at_speed_hz: at_speed.as_ref().and_then(|f| f.get(i).copied()),
        })
        .collect();
    Ok(ModesStudy {
        summary: ModesSummary {
            planets: model.planets(),
            speed_rpm: opts.speed_rpm,
            modes: rows,
            crossings,
            files: Vec::new(),
        },
        analysis,
        campbell: cd,
        max_freq_hz: opts.max_freq_hz,
    })
}

fn rigid(analysis: &ModalAnalysis) -> Vec<bool> {
    analysis
        .modes
        .iter()
        .map(|m| m.kind == ModeKind::RigidBody)
        .collect()
}

impl ModesStudy {
    /// The tables: `modes` (mode number, frequency, multiplicity and one column per
    /// coordinate of the shape; the mode kind is in the summary) and `campbell` (the sun
    /// speed, one column per mode and the mesh harmonics), named as in `modes.csv` and
    /// `campbell.csv`.
    pub fn tables(&self) -> Vec<Table> {
        let m = &self.analysis.modes;
        let mut modes = vec![
            Column::new("mode", "-", (1..=m.len()).map(|i| i as f64).collect()),
            Column::new(
                "frequency_hz",
                "Hz",
                m.iter().map(|m| m.frequency_hz).collect(),
            ),
            Column::new(
                "multiplicity",
                "-",
                m.iter().map(|m| m.multiplicity as f64).collect(),
            ),
        ];
        for (k, c) in self.analysis.coordinates.iter().enumerate() {
            modes.push(Column::new(
                c.to_string(),
                "",
                m.iter()
                    .map(|m| m.shape.get(k).copied().unwrap_or(f64::NAN))
                    .collect(),
            ));
        }
        let c = &self.campbell;
        let nn = c.natural_hz.iter().map(Vec::len).max().unwrap_or(0);
        let nh = c.mesh_harmonics_hz.first().map_or(0, Vec::len);
        let mut camp = vec![Column::new("sun_speed_rpm", "rpm", c.speed_rpm.clone())];
        for k in 0..nn {
            camp.push(Column::new(
                format!("mode_{}_hz", k + 1),
                "Hz",
                c.natural_hz
                    .iter()
                    .map(|v| v.get(k).copied().unwrap_or(f64::NAN))
                    .collect(),
            ));
        }
        for h in 0..nh {
            camp.push(Column::new(
                format!("mesh_x{}_hz", h + 1),
                "Hz",
                c.mesh_harmonics_hz.iter().map(|v| v[h]).collect(),
            ));
        }
        vec![
            Table {
                name: "modes".into(),
                columns: modes,
            },
            Table {
                name: "campbell".into(),
                columns: camp,
            },
        ]
    }

    /// Write the folder `dir`: `modes.csv`, `campbell.csv`, `campbell.svg` and
    /// `campbell.png`, complete or absent; it replaces only an earlier `modes` folder or an
    /// empty one unless `force`. The files are recorded in the summary and returned.
    pub fn write(&mut self, dir: &Path, force: bool) -> Result<Vec<String>, StudyError> {
        let files = write_study_dir(dir, "modes", force, |tmp| {
            let mut files = Vec::new();
            let mut csv = String::from("mode,frequency_hz,kind,multiplicity");
            for c in &self.analysis.coordinates {
                let _ = write!(csv, ",{c}");
            }
            csv.push('\n');
            for (i, m) in self.analysis.modes.iter().enumerate() {
                let _ = write!(
                    csv,
                    "{},{:.6},{:?},{}",
                    i + 1,
                    m.frequency_hz,
                    m.kind,
                    m.multiplicity
                );
                for v in &m.shape {
                    let _ = write!(csv, ",{v:.6e}");
                }
                csv.push('\n');
            }
            let path = tmp.join("modes.csv");
            write_text(&path, &csv)?;
            files.push(path);
            let path = tmp.join("campbell.csv");
            write_text(&path, &campbell_csv(&self.campbell))?;
            files.push(path);
            let curves = natural_curves(&self.campbell, &rigid(&self.analysis));
            files.extend(
                campbell_figure(
                    tmp,
                    &self.campbell,
                    &curves,
                    &self.summary.crossings,
                    self.max_freq_hz,
                    self.summary.planets,
                )?
                .into_iter()
                .map(PathBuf::from),
            );
            Ok(files)
        })?;
        self.summary.files = files.clone();
        Ok(files)
    }
}

/// One curve over speed per elastic mode (the columns of the Campbell data follow the
/// modes); the rigid-body modes (`rigid`) are left out.
fn natural_curves(c: &Campbell, rigid: &[bool]) -> Vec<Vec<f64>> {
    (0..rigid.len())
        .filter(|&k| !rigid[k])
        .map(|k| {
            c.natural_hz
                .iter()
                .map(|v| v.get(k).copied().unwrap_or(f64::NAN))
                .collect()
        })
        .collect()
}

/// Speeds where a mesh harmonic meets a natural frequency curve (linear interpolation
/// between the computed speeds), ordered by harmonic and speed.
fn crossings(c: &Campbell, curves: &[Vec<f64>]) -> Vec<Crossing> {
    let nh = c.mesh_harmonics_hz.first().map_or(0, Vec::len);
    let mut out = Vec::new();
    for h in 0..nh {
        for curve in curves {
            for i in 1..c.speed_rpm.len() {
                let d0 = c.mesh_harmonics_hz[i - 1][h] - curve[i - 1];
                let d1 = c.mesh_harmonics_hz[i][h] - curve[i];
                if d0.is_finite() && d1.is_finite() && d0 < 0.0 && d1 >= 0.0 {
                    let f = d0 / (d0 - d1);
                    let lerp = |a: f64, b: f64| a + f * (b - a);
                    out.push(Crossing {
                        harmonic: h + 1,
                        speed_rpm: lerp(c.speed_rpm[i - 1], c.speed_rpm[i]),
                        frequency_hz: lerp(curve[i - 1], curve[i]),
                    });
                }
            }
        }
    }
    out.sort_by(|a, b| {
        (a.harmonic, a.speed_rpm)
            .partial_cmp(&(b.harmonic, b.speed_rpm))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    out
}

/// `campbell.svg` and `campbell.png`: natural frequencies and mesh harmonics against sun
/// speed, crossings circled.
fn campbell_figure(
    dir: &std::path::Path,
    c: &Campbell,
    curves: &[Vec<f64>],
    crossings: &[Crossing],
    max_freq: Option<f64>,
    planets: usize,
) -> Result<Vec<String>, StudyError> {
    use epicycle_plot::{Figure, PALETTE, Panel, Series, Style};
    let nh = c.mesh_harmonics_hz.first().map_or(0, Vec::len);
    let harmonics: Vec<Vec<f64>> = (0..nh)
        .map(|h| c.mesh_harmonics_hz.iter().map(|v| v[h]).collect())
        .collect();
    let top = max_freq.unwrap_or_else(|| {
        let m = harmonics
            .iter()
            .flat_map(|v| v.iter().copied())
            .fold(0.0, f64::max);
        if m > 0.0 {
            1.05 * m
        } else {
            curves
                .iter()
                .flat_map(|v| v.iter().copied())
                .fold(100.0, f64::max)
        }
    });
    // Each natural frequency labelled with its value at rest, at 15 % of the speed range
    // (the mesh harmonics have their labels at the right end, and are low there); curves
    // closer there than a label's height share the label of the upper one ("634, 642 Hz"),
    // and neighbours alternate in shade so that a close pair stays two lines. The label is
    // written at a line's last point, so each curve is drawn to the end and back along
    // itself to the label's speed.
    let at = (c.speed_rpm.len() * 3 / 20).min(c.speed_rpm.len().saturating_sub(1));
    let value = |v: &[f64]| v.get(at).copied().filter(|x| x.is_finite() && *x <= top);
    let mut order: Vec<usize> = (0..curves.len())
        .filter(|&k| value(&curves[k]).is_some())
        .collect();
    order.sort_by(|&a, &b| {
        value(&curves[a])
            .partial_cmp(&value(&curves[b]))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let mut labels_of: Vec<String> = vec![String::new(); curves.len()];
    let gap = 0.025 * top;
    let mut group: Vec<usize> = Vec::new();
    let flush = |group: &mut Vec<usize>, labels_of: &mut Vec<String>| {
        if let Some(&last) = group.last() {
            let f: Vec<String> = group
                .iter()
                .map(|&k| format!("{:.0}", curves[k].first().copied().unwrap_or(f64::NAN)))
                .collect();
            labels_of[last] = format!("{} Hz", f.join(", "));
        }
        group.clear();
    };
    for &k in &order {
        if let Some(&prev) = group.last()
            && value(&curves[k]).unwrap_or(0.0) - value(&curves[prev]).unwrap_or(0.0) > gap
        {
            flush(&mut group, &mut labels_of);
        }
        group.push(k);
    }
    flush(&mut group, &mut labels_of);
    let there_and_back = |v: &[f64]| -> Vec<f64> {
        v.iter()
            .copied()
            .chain(v.iter().skip(at).rev().skip(1).copied())
            .collect()
    };
    let speeds_drawn = there_and_back(&c.speed_rpm);
    let drawn: Vec<Vec<f64>> = curves.iter().map(|v| there_and_back(v)).collect();
    let mut series = Vec::new();
    for (i, curve) in drawn.iter().enumerate() {
        let shade = if i % 2 == 0 {
            (70, 70, 70)
        } else {
            (150, 150, 150)
        };
        series.push(
            Series::new(labels_of[i].clone(), &speeds_drawn, curve, Style::Line(1))
                .colour(shade)
                .label_at_end(),
        );
    }
    let labels: Vec<String> = (1..=nh).map(|h| format!("{h}x f_m")).collect();
    for (h, v) in harmonics.iter().enumerate() {
        series.push(
            Series::new(labels[h].clone(), &c.speed_rpm, v, Style::Line(1))
                .colour(PALETTE[h % PALETTE.len()])
                .label_at_end(),
        );
    }
    let cx: Vec<f64> = crossings.iter().map(|x| x.speed_rpm).collect();
    let cy: Vec<f64> = crossings.iter().map(|x| x.frequency_hz).collect();
    if !cx.is_empty() {
        series.push(
            Series::new("crossing (resonance)", &cx, &cy, Style::Circles(7)).colour((200, 0, 0)),
        );
    }
    let mut panel = Panel::new("frequency [Hz]", series);
    panel.y_range = Some((0.0, top));
    let fig = Figure {
        height: 800,
        ..Figure::new(
            format!(
                "Campbell diagram ({planets} planets): n x f_m and natural frequencies (grey, value at rest)"
            ),
            "sun (motor) speed [rpm]",
            "frequency [Hz]",
        )
    };
    let mut files = Vec::new();
    for ext in ["svg", "png"] {
        let path = dir.join(format!("campbell.{ext}"));
        epicycle_plot::panels(&path, &fig, std::slice::from_ref(&panel))
            .map_err(|e| StudyError::output(&path, e))?;
        files.push(path.display().to_string());
    }
    Ok(files)
}

/// `campbell.csv`: the sun speed, one column per mode (`mode_K_hz`, K the mode number of
/// `modes.csv`; the modes tracked over speed) and the mesh harmonics (`mesh_xH_hz`).
fn campbell_csv(c: &Campbell) -> String {
    let nn = c.natural_hz.iter().map(Vec::len).max().unwrap_or(0);
    let nh = c.mesh_harmonics_hz.first().map_or(0, Vec::len);
    let mut s = String::from("sun_speed_rpm");
    for i in 1..=nn {
        let _ = write!(s, ",mode_{i}_hz");
    }
    for h in 1..=nh {
        let _ = write!(s, ",mesh_x{h}_hz");
    }
    s.push('\n');
    for (i, rpm) in c.speed_rpm.iter().enumerate() {
        let _ = write!(s, "{rpm:.3}");
        for k in 0..nn {
            let _ = write!(
                s,
                ",{}",
                c.natural_hz[i]
                    .get(k)
                    .map_or(String::new(), |v| format!("{v:.4}"))
            );
        }
        for v in &c.mesh_harmonics_hz[i] {
            let _ = write!(s, ",{v:.4}");
        }
        s.push('\n');
    }
    s
}

impl ModesSummary {
    /// The summary as the text `epicycle modes` prints.
    pub fn text(&self) -> String {
        let s = self;
        let mut o = String::new();
        let _ = writeln!(
            o,
            "Natural modes of the planetary stage ({} planets, linearised, undamped)",
            s.planets
        );
        let speed_col = s.speed_rpm.map(|r| format!("at {r} rpm"));
        let _ = writeln!(
            o,
            "  {:>4} {:>11} {:<14} {:>4} {:>12}  dominant bodies",
            "mode",
            "f [Hz]",
            "type",
            "mult",
            speed_col.clone().unwrap_or_default()
        );
        for r in &s.modes {
            let at = r
                .frequency_at_speed_hz
                .map_or(String::new(), |f| format!("{f:.2}"));
            let kind = serde_json::to_string(&r.kind)
                .unwrap_or_default()
                .trim_matches('"')
                .to_string();
            let _ = writeln!(
                o,
                "  {:>4} {:>11.2} {:<14} {:>4} {:>12}  {}",
                r.mode,
                r.frequency_hz,
                kind,
                r.multiplicity,
                at,
                r.dominant.join(", ")
            );
        }
        if !s.crossings.is_empty() {
            let _ = writeln!(
                o,
                "\nCampbell diagram crossings (mesh harmonic = natural frequency)"
            );
            for c in &s.crossings {
                let _ = writeln!(
                    o,
                    "  {}x f_m at {:>8.1} rpm: {:>9.2} Hz",
                    c.harmonic, c.speed_rpm, c.frequency_hz
                );
            }
        }
        let _ = writeln!(o, "\nWritten: {}", s.files.join(", "));
        o
    }
}

crate::study::impl_study!(ModesStudy, ModesSummary);
