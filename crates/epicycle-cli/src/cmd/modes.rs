//! `epicycle modes`: natural frequencies, mode types and shapes, Campbell diagram data.

use epicycle_planetary::PlanetaryModel;
use epicycle_planetary::modal::{Campbell, ModeKind, campbell, modes, modes_at_speed};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `epicycle modes`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Parameter file (TOML); any subset of `epicycle params`.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Sun (motor side) speed [rpm] at which to add the gyroscopic frequencies.
    #[arg(long)]
    speed: Option<f64>,
    /// Highest sun speed of the Campbell diagram [rpm].
    #[arg(long, default_value_t = 2000.0)]
    max_speed: f64,
    /// Mesh-frequency harmonics drawn in the Campbell diagram.
    #[arg(long, default_value_t = 5)]
    harmonics: usize,
    /// Top of the Campbell diagram's frequency axis [Hz] (default: the highest mesh harmonic
    /// at the highest speed).
    #[arg(long)]
    max_freq: Option<f64>,
    /// Directory for the CSV files and figures.
    #[arg(long, default_value = "runs/modes")]
    out: PathBuf,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct Row {
    mode: usize,
    frequency_hz: f64,
    kind: ModeKind,
    multiplicity: usize,
    dominant: Vec<String>,
    frequency_at_speed_hz: Option<f64>,
}

#[derive(Serialize)]
struct Summary {
    planets: usize,
    speed_rpm: Option<f64>,
    modes: Vec<Row>,
    crossings: Vec<Crossing>,
    files: Vec<String>,
}

/// A speed where a mesh harmonic meets a natural frequency (Campbell diagram).
#[derive(Serialize, Clone, Copy, PartialEq, Debug)]
struct Crossing {
    harmonic: usize,
    speed_rpm: f64,
    frequency_hz: f64,
}

/// Compute and report.
pub fn run(a: Args) -> miette::Result<()> {
    if let Some(s) = a.speed {
        if !(s.is_finite() && s >= 0.0) {
            return Err(miette::miette!(
                help = "give the sun speed in rpm, e.g. --speed 1200",
                "--speed {s}: not a valid speed"
            ));
        }
    }
    if !(a.max_speed.is_finite() && a.max_speed > 0.0) {
        return Err(miette::miette!(
            "--max-speed {}: must be a positive speed in rpm",
            a.max_speed
        ));
    }
    if let Some(f) = a.max_freq {
        if !(f.is_finite() && f > 0.0) {
            return Err(miette::miette!(
                "--max-freq {f}: must be a positive frequency in Hz"
            ));
        }
    }
    let loaded = super::load(a.config.as_deref())?;
    let model =
        PlanetaryModel::from_config(&loaded.config).map_err(|e| loaded.field_error(e.field()))?;
    let analysis = modes(&model);
    let at_speed = a.speed.map(|rpm| {
        let carrier = model
            .set()
            .carrier_speed(rpm / 60.0 * std::f64::consts::TAU);
        modes_at_speed(&model, carrier).frequency_hz
    });

    super::create_dir(&a.out)?;
    let mut files = Vec::new();
    let mut csv = String::from("mode,frequency_hz,kind,multiplicity");
    for c in &analysis.coordinates {
        let _ = write!(csv, ",{c}");
    }
    csv.push('\n');
    for (i, m) in analysis.modes.iter().enumerate() {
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
    let path = a.out.join("modes.csv");
    std::fs::write(&path, csv)
        .map_err(|e| miette::miette!("cannot write `{}`: {e}", path.display()))?;
    files.push(path.display().to_string());

    let speeds: Vec<f64> = (0..=40).map(|i| a.max_speed * i as f64 / 40.0).collect();
    let cd = campbell(&model, &speeds, a.harmonics);
    let path = a.out.join("campbell.csv");
    std::fs::write(&path, campbell_csv(&cd))
        .map_err(|e| miette::miette!("cannot write `{}`: {e}", path.display()))?;
    files.push(path.display().to_string());
    let rigid: Vec<bool> = analysis
        .modes
        .iter()
        .map(|m| m.kind == ModeKind::RigidBody)
        .collect();
    let curves = natural_curves(&cd, &rigid);
    let crossings = crossings(&cd, &curves);
    files.extend(campbell_figure(
        &a.out,
        &cd,
        &curves,
        &crossings,
        a.max_freq,
        model.planets(),
    )?);

    let rows = analysis
        .modes
        .iter()
        .enumerate()
        .map(|(i, m)| Row {
            mode: i + 1,
            frequency_hz: m.frequency_hz,
            kind: m.kind,
            multiplicity: m.multiplicity,
            dominant: m.dominant.clone(),
            frequency_at_speed_hz: at_speed.as_ref().and_then(|f| f.get(i).copied()),
        })
        .collect();
    let summary = Summary {
        planets: model.planets(),
        speed_rpm: a.speed,
        modes: rows,
        crossings,
        files,
    };
    super::emit(a.json, &summary, text)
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
) -> miette::Result<Vec<String>> {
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
    let mut series = Vec::new();
    for curve in curves {
        series.push(
            Series::new("natural frequencies", &c.speed_rpm, curve, Style::Line(2))
                .colour((90, 90, 90)),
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
                "Campbell diagram ({planets} planets): mesh harmonics n x f_m and natural frequencies"
            ),
            "sun (motor) speed [rpm]",
            "frequency [Hz]",
        )
    };
    let mut files = Vec::new();
    for ext in ["svg", "png"] {
        let path = dir.join(format!("campbell.{ext}"));
        epicycle_plot::panels(&path, &fig, std::slice::from_ref(&panel))
            .map_err(|e| miette::miette!("{e}"))?;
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

fn text(s: &Summary) -> String {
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
