//! Series of runs: a scenario's `[series]` expanded into its points (every combination of
//! speeds, loads, inverter-fault sets, gear and bearing fault sets, parameter values and
//! seeds), each point's scenario and parameters built and checked before the first run,
//! and a pool of workers that runs
//! the points and commits each run's directory as soon as it has finished.
//!
//! The unit of work is one point ([`commit_point`]: simulate it and write its directory):
//! what a cluster task or a Python worker runs. [`run`] runs a shard's points on `jobs`
//! threads; what a finished run leaves on disk is up to a [`CommitRun`] (the signal files,
//! `run.json` and figures of `epicycle-report`), so this crate writes no signal file.
//!
//! On disk a series is one directory (`docs/datasets.md` gives the formats):
//!
//! - `epicycle-series.json` ([`DEFINITION_FILE`]), written first: the series'
//!   [`Definition`] (a SHA-256 of the code version, the scenario and the parameter set).
//!   It marks the directory as an epicycle series, so that [`crate::output`]'s rules
//!   replace it, and a series is resumed only under the same definition;
//! - a run directory per point, named by its levels ([`SeriesPoint::dir_name`]), each
//!   built under a temporary name beside it and renamed into place when complete, then
//!   flushed to disk;
//! - `manifest-<label>.jsonl` ([`Manifest`]), one per shard (`1-of-1` unsharded), one
//!   [`ManifestLine`] appended and fsynced per finished run, after its directory: a run is
//!   done when a manifest says so and its directory still holds the files the line
//!   records ([`RecordedFile`]: name, size and SHA-256 of each): a resume checks every
//!   recorded run against them ([`Manifest::done`]) and runs again one whose directory was
//!   removed, truncated or changed since, and `index.csv` calls such a run `damaged`.
//!   Concurrent shards never write the same file (two writers of one run take turns at
//!   its directory); a truncated last line (a crash mid-write) is ignored and its run done
//!   again; a run listed by several manifests counts once;
//! - `series.json` and `index.csv`, rebuilt from every manifest by [`finish`] at the end
//!   of each [`run`] (and whenever a caller asks).
//!
//! A scenario without a series is one run, committed at the destination itself, complete
//! or absent, without manifest.

mod index;
mod manifest;
mod plan;
mod pool;

pub use index::*;
pub use manifest::*;
pub use plan::*;
pub use pool::*;

use crate::RunnerError;
use crate::output;
use epicycle_params::{Config, ConfigSource, FieldError};
use epicycle_system::SystemError;
use epicycle_system::{Recording, recording_bytes, simulate};
use epicycle_system::{Scenario, SeriesPoint};
use serde::{Deserialize, Serialize};
use serde_json::value::RawValue;
use sha2::{Digest, Sha256};
use std::collections::{BTreeMap, BTreeSet};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

/// The index of a series directory: one row per run ([`finish`]).
pub const INDEX_FILE: &str = "index.csv";
pub use crate::output::{DEFINITION_FILE, SERIES_FILE};
