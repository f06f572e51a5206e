//! # epicycle-report
//!
//! What a run leaves for people and scripts, kept out of the physics crates:
//!
//! - [`write_run_dir`]: a run directory (the signal files and `run.json` of
//!   `epicycle_runner::rundir`, with the figures), complete or absent;
//! - [`summarise`]: the steady-state [`Summary`] of a run, and its [`warnings`];
//! - [`run_figures`]: the figures of a run directory (module `figures`, which also holds
//!   the figure helpers `epicycle analyze` shares with it);
//! - the studies behind `epicycle stiffness`, `modes`, `drive` and `analyze`, each a
//!   function of the parameters and typed options returning a summary, tables of named
//!   columns with units and a `write` of its files: [`stiffness()`], [`modes()`],
//!   [`drive_until`], [`analyze_file`] (and [`analyze_signal`]); what they share is the
//!   [`Study`] trait, [`Table`]s and [`StudyError`];
//! - [`fault_frequencies`]: the gearbox's fault frequencies at a speed;
//! - [`RunDirWriter`]: the [`CommitRun`] that `epicycle simulate` (and any other caller of
//!   [`epicycle_runner::series::run`]) uses to write each finished run.

#![warn(missing_docs)]

mod analyze;
mod drive;
mod faults;
mod figures;
mod modes;
mod stiffness;
mod study;
mod summary;

pub use analyze::{
    Analysis, AnalyzeOptions, AnalyzeReport, BaselineSource, BearingOptions, CmData, Kinematics,
    KinematicsOptions, MAX_PEAKS, Map, PlanetaryChoice, ShaftSpeed, SignalKind, TOLERANCE_BINS,
    TsaChoice, analyze, analyze_file, analyze_signal, kurtogram_map, order_map_grid,
};
pub use drive::{
    DEFAULT_LOAD_N_M, DEFAULT_SPEED_RPM, DriveChannel, DriveOptions, DriveStudy, DriveSummary,
    DriveWrite, drive, drive_channels, drive_until,
};
pub use epicycle_runner::{Format, signal_set};
pub use faults::{FaultFrequency, fault_frequencies};
pub use figures::{RunFiles, run_figures};
pub use modes::{MAX_HARMONICS, ModesOptions, ModesStudy, ModesSummary, modes};
pub use stiffness::{StiffnessOptions, StiffnessStudy, StiffnessSummary, stiffness};
pub use study::{Column, ErrorKind, FigureFormat, Study, StudyError, Table};
pub use summary::{Fact, Missing, Summary, summarise, warnings};

use epicycle_analysis as an;
use epicycle_gear::PlanetarySet;
use epicycle_runner::{CommitRun, PlannedRun, RunnerError};
use epicycle_system::{Recording, Scenario};
use serde::Serialize;
use std::path::Path;
use std::path::PathBuf;

/// Write a complete run directory at `dir`: the signal files and `run.json` of
/// [`epicycle_runner::rundir::write_run_dir`] and, unless `files.figures` is false, the
/// figures; returns the files. Replaces only what `epicycle_runner::output` allows unless
/// `files.force`, and is complete or absent.
pub fn write_run_dir(
    dir: &Path,
    rec: &Recording,
    files: &RunFiles,
) -> Result<Vec<PathBuf>, RunnerError> {
    epicycle_runner::rundir::write_run_dir(
        dir,
        rec,
        files.metadata,
        files.formats,
        files.force,
        |tmp, written| {
            if files.figures {
                figures::run_figures(tmp, rec, files, written)?;
            }
            Ok(())
        },
    )
}

/// The report of one written run (also its entry in `series.json`).
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    /// Scenario name.
    pub scenario: String,
    /// Simulated time [s].
    pub simulated_s: f64,
    /// Wall time of the simulation [s].
    pub wall_time_s: f64,
    /// Simulated time over wall time.
    pub real_time_factor: f64,
    /// Samples per channel.
    pub samples: usize,
    /// Output sample rate [Hz].
    pub sample_rate_hz: f64,
    /// Solver step [s].
    pub step_s: f64,
    /// Steady-state summary.
    pub summary: Summary,
    /// Indices of the phase a current (when recorded).
    pub current_indices: Option<an::TimeIndices>,
    /// What makes the results doubtful ([`warnings`]); empty for a plausible run.
    pub warnings: Vec<String>,
    /// The files written, relative to the run directory.
    pub files: Vec<String>,
}

/// Writes each finished run as a run directory.
#[derive(Debug, Clone)]
pub struct RunDirWriter {
    /// Signal file formats.
    pub formats: Vec<Format>,
    /// Whether to draw the figures.
    pub figures: bool,
    /// Name of the parameter file the runs use (for `run.json`).
    pub parameter_source: String,
    /// Replace whatever is at a run's destination, not only an earlier epicycle result.
    pub force: bool,
}

/// Whether a scenario runs at one operating point throughout (constant speed reference
/// and load, no faults): its figures are spectra with the expected lines.
pub fn is_steady(sc: &Scenario) -> bool {
    sc.faults.is_empty()
        && sc.speed.points.windows(2).all(|w| w[0][1] == w[1][1])
        && sc.load.torque.points.windows(2).all(|w| w[0][1] == w[1][1])
}

/// What a run's signals say, before any file is written: the summary, the carrier
/// frequency of its spectrum markers, the current indices and the warnings.
#[derive(Debug, Clone, Serialize)]
pub struct Assessment {
    /// Steady-state summary.
    pub summary: Summary,
    /// Carrier rotation frequency at the summary's sun speed [Hz].
    pub carrier_hz: f64,
    /// Sun speed over carrier speed (the gearbox ratio, ring fixed).
    pub gear_ratio: f64,
    /// Indices of the phase a current (when recorded).
    pub current_indices: Option<an::TimeIndices>,
    /// What makes the results doubtful ([`warnings`]); empty for a plausible run.
    pub warnings: Vec<String>,
    /// The gearbox's fault frequencies at the summary's sun speed.
    pub fault_frequencies: Vec<faults::FaultFrequency>,
}

/// Assess a finished run of a series (what [`RunDirWriter`] reports, and what the Python
/// package's `Run.summary` shows without writing anything).
pub fn assess(run: &PlannedRun, rec: &Recording) -> Result<Assessment, RunnerError> {
    let cfg = &run.config;
    // The run has built this gear set from the same parameters, so it cannot fail here.
    let set = PlanetarySet::from_params(&cfg.gear, &cfg.planets).map_err(|e| {
        RunnerError::output(
            std::path::Path::new(&run.name),
            format!("the gear set of the run: {e}"),
        )
    })?;
    let summary = summarise(
        rec,
        cfg.motor.pole_pairs as f64,
        &set,
        Some(&run.scenario.speed),
    );
    let carrier_hz = set.carrier_speed(summary.sun_speed_rpm.or_nan() / 60.0);
    let warnings = warnings(rec, &summary, &set, cfg.drive.current_limit_a);
    let current_indices = rec.channel("i_a").and_then(|x| an::time_indices(x).ok());
    let bearing = epicycle_planetary::HertzBearing::from_params(&cfg.sun_bearing);
    let fault_frequencies = faults::fault_frequencies(
        &set,
        bearing.as_ref(),
        summary.sun_speed_rpm.or_nan() / 60.0,
    );
    Ok(Assessment {
        summary,
        carrier_hz,
        gear_ratio: 1.0 / set.carrier_speed(1.0),
        current_indices,
        warnings,
        fault_frequencies,
    })
}

/// The solver's counts of a run, as `run.json` records them under `solver`: scheme, steps,
/// gearbox evaluations, events, state events, start residual, set-up and integration wall
/// times.
pub fn solver_record(rec: &Recording) -> serde_json::Value {
    serde_json::json!({
        "scheme": rec.scheme,
        "mechanical_steps": rec.steps,
        "gearbox_evaluations": rec.rhs_evals,
        "electrical_steps": rec.electrical_steps,
        "events": rec.events,
        "state_events": rec.crossings,
        "start_residual": rec.start_residual,
        "setup_wall_s": rec.setup_wall_s,
        "integration_wall_s": rec.integration_wall_s,
    })
}

/// The lines of the faults in `cfg` (label, [Hz]) among its `frequencies`: each damaged
/// gear's tooth-fault frequency and each bearing defect's, with two more harmonics.
pub fn fault_lines(
    cfg: &epicycle_params::Config,
    frequencies: &[faults::FaultFrequency],
) -> Vec<(String, f64)> {
    use epicycle_params::{BearingDefectKind, FaultyGear};
    let at = |name: &str| frequencies.iter().find(|f| f.name == name).map(|f| f.hz);
    let mut kinds: Vec<(&str, &str)> = Vec::new();
    for f in &cfg.gear_faults {
        kinds.push(match f.location().gear {
            FaultyGear::Sun => ("f_sun,fault", "sun tooth"),
            FaultyGear::Planet => ("f_planet,fault", "planet tooth, one flank"),
            FaultyGear::Ring => ("f_ring,fault", "ring tooth"),
        });
    }
    for b in &cfg.bearing_faults {
        kinds.push(match b.kind {
            BearingDefectKind::OuterRace => ("BPFO", "outer race (BPFO)"),
            BearingDefectKind::InnerRace => ("BPFI", "inner race (BPFI)"),
            BearingDefectKind::RollingElement => ("BSF", "ball spin (BSF)"),
        });
    }
    kinds.sort();
    kinds.dedup();
    let mut lines = Vec::new();
    for (label, name) in kinds {
        let Some(f) = at(name).filter(|f| f.is_finite() && *f > 0.0) else {
            continue;
        };
        // A ball defect strikes both races: twice BSF first.
        let orders: &[u32] = if label == "BSF" {
            &[1, 2, 4]
        } else {
            &[1, 2, 3]
        };
        for &k in orders {
            let l = if k == 1 {
                label.to_string()
            } else {
                format!("{k} {label}")
            };
            lines.push((l, k as f64 * f));
        }
    }
    lines
}

/// The times of a scenario's events [s], in order: its inverter faults and the steps
/// (a repeated time) of its speed reference and load.
pub fn events_s(sc: &Scenario) -> Vec<f64> {
    let steps = |p: &[[f64; 2]]| -> Vec<f64> {
        p.windows(2)
            .filter(|w| w[0][0] == w[1][0] && w[0][1] != w[1][1])
            .map(|w| w[0][0])
            .collect()
    };
    let mut e: Vec<f64> = sc.faults.iter().map(|f| f.time).collect();
    e.extend(steps(&sc.speed.points));
    e.extend(steps(&sc.load.torque.points));
    e.sort_by(f64::total_cmp);
    e.dedup();
    e
}

impl CommitRun for RunDirWriter {
    type Report = RunReport;

    /// Write the run directory `dir` of `run` and report it.
    fn commit(
        &self,
        run: &PlannedRun,
        rec: &Recording,
        wall_s: f64,
        dir: &Path,
    ) -> Result<RunReport, RunnerError> {
        let (cfg, sc) = (&run.config, &run.scenario);
        let Assessment {
            summary,
            carrier_hz: fc,
            gear_ratio,
            current_indices,
            warnings,
            fault_frequencies,
        } = assess(run, rec)?;
        let rtf = sc.duration_s / wall_s.max(1e-9);
        let meta = serde_json::json!({
            "epicycle_version": env!("CARGO_PKG_VERSION"),
            "scenario": sc,
            "parameters": cfg,
            "parameter_source": self.parameter_source,
            "seed": sc.seed,
            "gear_faults": cfg.gear_faults.iter().map(|f| f.to_string()).collect::<Vec<_>>(),
            "bearing_faults": cfg.bearing_faults.iter().map(|f| f.to_string()).collect::<Vec<_>>(),
            "fault_frequencies": fault_frequencies,
            "supply": sc.drive.unwrap_or(cfg.drive.supply),
            "step_s": rec.step_s,
            "sample_rate_hz": rec.sample_rate_hz,
            "start_s": rec.start_s,
            "planet_angles_at_start_deg": rec.planet_angles_at_start_deg,
            "samples": rec.len(),
            "simulated_s": sc.duration_s,
            "wall_time_s": wall_s,
            "real_time_factor": rtf,
            "solver": solver_record(rec),
            "channels": rec.channels,
            "groups": rec.groups.iter().map(|g| serde_json::json!({
                "name": g.name,
                "sample_rate_hz": g.sample_rate_hz,
                "start_s": g.start_s,
                "samples": g.len(),
                "channels": g.channels,
                "files": self.formats.iter().map(|f| epicycle_runner::rundir::group_file(&g.name, *f)).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
            "acquisition": rec.acquisition,
            "summary": summary,
            "current_indices": current_indices,
            "warnings": warnings,
        });
        let events = events_s(sc);
        let fault_lines = fault_lines(cfg, &fault_frequencies);
        let files = RunFiles {
            metadata: &meta,
            formats: &self.formats,
            steady: is_steady(sc),
            lines: (summary.mesh_hz.or_nan(), fc, summary.supply_hz.or_nan()),
            events_s: &events,
            fault_lines: &fault_lines,
            planets: cfg.planets.count as usize,
            gear_ratio,
            figures: self.figures,
            force: self.force,
        };
        let written = write_run_dir(dir, rec, &files)?;
        Ok(RunReport {
            scenario: sc.name.clone(),
            simulated_s: sc.duration_s,
            wall_time_s: wall_s,
            real_time_factor: rtf,
            samples: rec.len(),
            sample_rate_hz: rec.sample_rate_hz,
            step_s: rec.step_s,
            summary,
            current_indices,
            warnings,
            files: written
                .iter()
                .filter_map(|p| p.file_name())
                .map(|n| n.to_string_lossy().into_owned())
                .collect(),
        })
    }
}
