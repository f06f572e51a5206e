//! `series.json` and `index.csv` rebuilt from every manifest ([`finish`], [`SeriesState`]).

use super::*;

/// A series directory's state, from its manifests ([`finish`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SeriesState {
    /// Runs in the series.
    pub runs: usize,
    /// Runs committed.
    pub ok: usize,
    /// (name, error) of the runs whose last try failed (none ok), in the series' order.
    pub failed: Vec<(String, String)>,
    /// Names of the runs not finished yet, in the series' order.
    pub missing: Vec<String>,
    /// (name, what differs) of the runs committed whose directories no longer hold what
    /// their manifest lines record (removed, truncated or changed since), in the series'
    /// order: run again on resume.
    pub damaged: Vec<(String, String)>,
}

/// How a run of a series directory stands, by its manifest lines.
#[derive(Debug, Clone)]
pub(super) enum Outcome {
    /// Committed, and its directory holds what the line records.
    Ok(ManifestLine),
    /// Committed, but its directory no longer holds what any of its lines records (the
    /// reason, for the last of them).
    Damaged(String),
    /// Its last try failed (the line says why).
    Failed(ManifestLine),
}

/// Each run's outcome over the manifest lines `lines` of the series directory `dir`: of
/// its ok lines, the last whose directory checks out (`how`) wins; ok lines none of which
/// checks out make it damaged; else the last failure read.
pub(super) fn outcomes_of(
    dir: &Path,
    names: &BTreeSet<String>,
    lines: Vec<ManifestLine>,
    how: Verify,
) -> BTreeMap<String, Outcome> {
    // Lines of the series' own runs (`names`) only: the name of a line is a directory of
    // the series only when the series has a run of that name.
    let mut by_run: BTreeMap<String, Vec<ManifestLine>> = BTreeMap::new();
    for l in lines {
        if names.contains(l.run.as_str()) {
            by_run.entry(l.run.clone()).or_default().push(l);
        }
    }
    by_run
        .into_iter()
        .filter_map(|(name, lines)| {
            let run_dir = dir.join(&name);
            let mut why = None;
            for l in lines.iter().rev().filter(|l| l.status == Status::Ok) {
                match verify_run(&run_dir, l.files.as_deref(), how) {
                    Ok(()) => return Some((name, Outcome::Ok(l.clone()))),
                    Err(e) => {
                        why.get_or_insert(e);
                    }
                }
            }
            let outcome = match why {
                Some(why) => Outcome::Damaged(why),
                None => Outcome::Failed(lines.into_iter().next_back()?),
            };
            Some((name, outcome))
        })
        .collect()
}

/// Each run's outcome over the manifests of `series` in `dir` (lines of another
/// definition left out), the directories checked by size.
pub(super) fn outcomes(
    dir: &Path,
    series: &Series,
) -> Result<BTreeMap<String, Outcome>, RunnerError> {
    let mut lines = read_manifests(dir)?;
    lines.retain(|l| l.definition == series.definition.sha256);
    Ok(outcomes_of(dir, &run_names(series), lines, Verify::Sizes))
}

/// Rebuild `series.json` (the entries of the committed runs, in the series' order, one
/// per line) and `index.csv` (a row per run of the series: its levels, path, status,
/// error and report) in the series directory `out` from every manifest, and return the
/// series' state. Callable any time, by any process (one at a time: it waits for another
/// one rebuilding, at most a minute); the files are replaced atomically.
pub fn finish(out: &Path, series: &Series) -> Result<SeriesState, RunnerError> {
    let _lock = wait_lock(&out.join(INDEX_FILE))?;
    let by_run = outcomes(out, series)?;
    let mut state = SeriesState {
        runs: series.len(),
        ..SeriesState::default()
    };
    let mut entries: Vec<&str> = Vec::new();
    for r in &series.runs {
        match by_run.get(&r.name) {
            Some(Outcome::Ok(l)) => {
                state.ok += 1;
                if let Some(e) = &l.entry {
                    entries.push(e.get());
                }
            }
            Some(Outcome::Failed(l)) => state
                .failed
                .push((r.name.clone(), l.error.clone().unwrap_or_default())),
            Some(Outcome::Damaged(why)) => state.damaged.push((r.name.clone(), why.clone())),
            None => state.missing.push(r.name.clone()),
        }
    }
    let mut json = String::from("[");
    for (i, e) in entries.iter().enumerate() {
        json.push_str(if i == 0 { "\n  " } else { ",\n  " });
        json.push_str(e);
    }
    json.push_str("\n]\n");
    replace_file(&out.join(SERIES_FILE), json.as_bytes())?;
    let csv =
        index_csv(series, &by_run).map_err(|e| RunnerError::output(&out.join(INDEX_FILE), e))?;
    replace_file(&out.join(INDEX_FILE), &csv)?;
    Ok(state)
}

/// The lock of `dest`, waiting (20 ms at a time, a minute at most) while another
/// process holds it.
pub(super) fn wait_lock(dest: &Path) -> Result<output::OutputLock, RunnerError> {
    let t0 = Instant::now();
    loop {
        match output::lock(dest) {
            Err(RunnerError::OutputBusy { .. }) if t0.elapsed().as_secs() < 60 => {
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
            other => return other,
        }
    }
}

/// Write `bytes` to `path` through a temporary file beside it, flushed and renamed.
pub(super) fn replace_file(path: &Path, bytes: &[u8]) -> Result<(), RunnerError> {
    let tmp = output::beside(path, "partial");
    let written = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written.map_err(|e| RunnerError::output(path, e))?;
    output::sync_dir(output::parent_of(path))
}

/// The columns a run's report adds to the index: its fields flattened to dotted names
/// (`summary.motor_speed_rpm`, `current_indices.rms`), an array to `name.0`, `name.1`,
/// ..., a list of words only (or an empty list) joined by `; `, null empty; a value the
/// summary does not know is its reason (`not recorded`, `not steady`). The levels and the file list
/// are left out (the levels have columns of their own).
pub(super) fn report_cells(entry: &str) -> Vec<(String, String)> {
    use serde_json::Value;
    fn walk(prefix: String, v: &Value, out: &mut Vec<(String, String)>) {
        match v {
            Value::Object(m) => {
                for (k, v) in m {
                    let p = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    walk(p, v, out);
                }
            }
            Value::Array(a) if a.iter().all(|x| x.is_string()) => {
                let words: Vec<String> = a
                    .iter()
                    .map(|x| x.as_str().map_or_else(|| x.to_string(), str::to_string))
                    .collect();
                out.push((prefix, words.join("; ")));
            }
            Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    walk(format!("{prefix}.{i}"), x, out);
                }
            }
            Value::Null => out.push((prefix, String::new())),
            Value::String(s) => out.push((prefix, s.clone())),
            other => out.push((prefix, other.to_string())),
        }
    }
    let mut cells = Vec::new();
    if let Ok(Value::Object(mut m)) = serde_json::from_str::<Value>(entry) {
        for level in [
            "run",
            "speed_rpm",
            "load_n_m",
            "faults",
            "gear_faults",
            "bearing_faults",
            "parameters",
            "seed",
            "files",
        ] {
            m.remove(level);
        }
        walk(String::new(), &Value::Object(m), &mut cells);
    }
    cells
}

/// `index.csv`: a row per run in the series' order; the columns are `run`, `index`, a
/// column per level the series sets (`speed_rpm`, `load_n_m`, `faults` as in the run
/// names, one per parameter by its dotted path), `seed` (every run's), `path` (relative to
/// the series directory), `status` (`ok`, `failed`, `damaged`: committed, but its
/// directory no longer holds what was recorded, or `missing`), `error`, then the
/// report's fields ([`report_cells`]), empty for a run without report.
pub(super) fn index_csv(
    series: &Series,
    by_run: &BTreeMap<String, Outcome>,
) -> Result<Vec<u8>, csv::Error> {
    let runs = &series.runs;
    let speed = runs.iter().any(|r| r.point.speed_rpm.is_some());
    let load = runs.iter().any(|r| r.point.load_n_m.is_some());
    let faults = runs.iter().any(|r| r.point.faults.is_some());
    let gear_faults = runs.iter().any(|r| r.point.gear_faults.is_some());
    let bearing_faults = runs.iter().any(|r| r.point.bearing_faults.is_some());
    let keys: BTreeSet<&String> = runs
        .iter()
        .flat_map(|r| r.point.parameters.keys())
        .collect();
    let cells: Vec<Vec<(String, String)>> = runs
        .iter()
        .map(|r| match by_run.get(&r.name) {
            Some(Outcome::Ok(ManifestLine { entry: Some(e), .. })) => report_cells(e.get()),
            _ => Vec::new(),
        })
        .collect();
    let mut report_columns: Vec<&str> = Vec::new();
    let mut seen = BTreeSet::new();
    for c in cells.iter().flatten() {
        if seen.insert(c.0.as_str()) {
            report_columns.push(&c.0);
        }
    }
    let mut header: Vec<String> = vec!["run".into(), "index".into()];
    header.extend(speed.then(|| "speed_rpm".to_string()));
    header.extend(load.then(|| "load_n_m".to_string()));
    header.extend(faults.then(|| "faults".to_string()));
    header.extend(gear_faults.then(|| "gear_faults".to_string()));
    header.extend(bearing_faults.then(|| "bearing_faults".to_string()));
    header.extend(keys.iter().map(|k| k.to_string()));
    header.extend(["seed", "path", "status", "error"].map(String::from));
    header.extend(report_columns.iter().map(|c| c.to_string()));
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(&header)?;
    let num = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:?}"));
    for (r, cells) in runs.iter().zip(&cells) {
        let line = by_run.get(&r.name);
        let mut row = vec![r.name.clone(), r.index.to_string()];
        row.extend(speed.then(|| num(r.point.speed_rpm)));
        row.extend(load.then(|| num(r.point.load_n_m)));
        row.extend(faults.then(|| {
            r.point
                .faults
                .as_deref()
                .map(SeriesPoint::faults_name)
                .unwrap_or_default()
        }));
        row.extend(gear_faults.then(|| {
            r.point
                .gear_faults
                .as_deref()
                .map(epicycle_params::faults_name)
                .unwrap_or_default()
        }));
        row.extend(bearing_faults.then(|| {
            r.point
                .bearing_faults
                .as_deref()
                .map(epicycle_params::faults_name)
                .unwrap_or_default()
        }));
        row.extend(
            keys.iter()
                .map(|k| num(r.point.parameters.get(*k).copied())),
        );
        row.push(r.scenario.seed.to_string());
        row.push(r.name.clone());
        let (status, error) = match line {
            Some(Outcome::Ok(_)) => ("ok", String::new()),
            Some(Outcome::Failed(l)) => ("failed", l.error.clone().unwrap_or_default()),
            Some(Outcome::Damaged(why)) => ("damaged", why.clone()),
            None => ("missing", String::new()),
        };
        row.push(status.into());
        row.push(error);
        let by_name: BTreeMap<&str, &str> = cells
            .iter()
            .map(|(k, v)| (k.as_str(), v.as_str()))
            .collect();
        row.extend(
            report_columns
                .iter()
                .map(|c| by_name.get(c).copied().unwrap_or("").to_string()),
        );
        w.write_record(&row)?;
    }
    w.into_inner().map_err(|e| csv::Error::from(e.into_error()))
}
