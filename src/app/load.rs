//! Any world file, one body or several, as the CLI takes it: loaded and refused when a
//! premise fails, checked, run (into one result folder: `world.toml`, `trace.csv`,
//! `summary.json`, `manifest.json`) and certified.

use super::{AppError, CheckReport};
use crate::report::summary::Summary;
use crate::report::trace::TraceSink;
use crate::sim::{Limits, RunOptions, run_fleet};
use crate::world::assumptions;
use crate::world::bodies::Fleet;
use crate::world::{WorldError, preflight};
use std::path::Path;

/// Loads any world file and refuses it if a premise fails (unless `unchecked`).
pub fn load(path: &Path, unchecked: bool) -> Result<Fleet, AppError> {
    let fleet = Fleet::load(path)?;
    if !unchecked {
        let violations = assumptions::check_all(&fleet);
        if !violations.is_empty() {
            return Err(AppError::Assumptions {
                path: path.to_path_buf(),
                violations,
            });
        }
    }
    Ok(fleet)
}

/// The limits `vcz run` applies to `fleet` under `options`, its trace included: every body's
/// steps, delay and work, the work of all bodies with their peer rows, and the trace of all
/// their columns (the loop checks them again, `sim::episode`).
pub fn run_limits(fleet: &Fleet, options: &RunOptions) -> Result<(), crate::sim::LimitError> {
    let mut steps = 0;
    for w in &fleet.bodies {
        let delay = options.imperfections_for(w).control_delay;
        steps = options.limits.check(w, delay)?;
    }
    if fleet.body_count() > 1 {
        options.limits.fleet_work(&fleet.bodies, steps)?;
    }
    options.limits.trace_of(&fleet.bodies, steps)
}

/// `vcz check` on one world file: its violations and every body's warnings; a world that
/// `vcz run` would refuse on `limits` is an error, as it is there.
pub fn check_file(path: &Path, limits: Limits) -> Result<CheckReport, WorldError> {
    let fleet = Fleet::load(path)?;
    let options = RunOptions {
        limits,
        ..RunOptions::default()
    };
    run_limits(&fleet, &options).map_err(|e| WorldError::Invalid {
        path: path.to_path_buf(),
        message: format!("`vcz run` would refuse it: {e}"),
    })?;
    let mut warnings = Vec::new();
    for w in &fleet.bodies {
        warnings.extend(preflight::warnings(w));
    }
    Ok(CheckReport {
        violations: assumptions::check_all(&fleet),
        warnings,
    })
}

/// Runs a loaded world, handing every row to `sink` when given.
pub fn run(
    fleet: &Fleet,
    options: &RunOptions,
    sink: Option<&mut dyn TraceSink>,
) -> Result<Summary, AppError> {
    run_fleet(fleet, options, sink).map_err(|source| AppError::Sim {
        path: fleet.source.clone(),
        source,
    })
}

/// Runs a loaded world into the result folder `dir` as one set, streaming `trace.csv`
/// ([`super::run_to_set`]); refused before anything is written when past its limits.
pub fn run_world_to_set(
    dir: &Path,
    world_toml: &[u8],
    run_id: &str,
    fleet: &Fleet,
    options: &RunOptions,
) -> Result<Summary, AppError> {
    run_limits(fleet, options).map_err(|e| AppError::Sim {
        path: fleet.source.clone(),
        source: e.into(),
    })?;
    let run = |sink: &mut dyn TraceSink| run(fleet, options, Some(sink));
    let pick = options.trace_obstacles.as_ref();
    let set = super::run_to_set_picked(dir, (world_toml, run_id), pick, run, |_| Vec::new());
    Ok(set?.summary)
}

/// `vcz certify` on one world file: its summary (certified as any run's,
/// [`Summary::certified`]).
pub fn certify(path: &Path, options: &RunOptions, unchecked: bool) -> Result<Summary, AppError> {
    run(&load(path, unchecked)?, options, None)
}
