//! What the CLI does, as library functions a test can call (the binary only parses and prints).

mod certify;
mod compare;
pub mod json;
mod load;
pub mod models;
mod pick;
pub mod replay;
pub mod results;

pub use certify::{
    CertifyOutcome, CertifyRow, certify_all, certify_all_on, certify_all_with, certify_holds,
    certify_json, certify_table,
};
pub use compare::{
    CompareRow, compare, compare_fleet, compare_holds, compare_json, compare_table,
    compare_table_of,
};

pub use crate::world::assumptions::check_all as violations;
pub use load::{certify as certify_file, check_file, load, run, run_limits, run_world_to_set};
pub use pick::trace_pick;
pub use results::{
    Extra, Origin, default_out, run_id, run_to_set, run_to_set_picked, summary_json, write_results,
};

use crate::report::ReportError;
use crate::sim::{self, RunOptions, RunResult, SimError};
use crate::world::assumptions::Violation;
use crate::world::{World, WorldError};
use std::path::{Path, PathBuf};

/// Errors the CLI turns into messages.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// A world file is bad.
    #[error(transparent)]
    World(#[from] WorldError),
    /// A world violates the paper's assumptions.
    #[error("{path}: the world violates the method's assumptions:\n{}", list(.violations))]
    Assumptions {
        /// The world file.
        path: PathBuf,
        /// Each broken assumption.
        violations: Vec<Violation>,
    },
    /// The run failed.
    #[error("{path}: {source}")]
    Sim {
        /// The world file.
        path: PathBuf,
        /// What failed.
        source: SimError,
    },
    /// Results could not be written.
    #[error(transparent)]
    Report(#[from] ReportError),
    /// A campaign, merge or search failed.
    #[error(transparent)]
    Stress(#[from] crate::stress::StressError),
    /// Input that cannot be used (a world name that cannot name its folder, a world without
    /// episodes to replay).
    #[error("{path}: {message}")]
    Input {
        /// The world file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// The exit codes `run`, `compare`, `stress`, `falsify` and `certify` share (README,
/// Commands): a CI job reads the job's claim from the code alone. The library only names
/// them (the `--json` objects carry them); the binary exits with them.
pub mod exit {
    /// The job's claim holds (certified; a campaign or search without a failure).
    pub const HOLDS: u8 = 0;
    /// It does not (not certified, violated, a campaign with a failure, a counterexample).
    pub const FAILS: u8 = 1;
    /// Bad input or usage: nothing was judged.
    pub const BAD_INPUT: u8 = 2;
    /// Stopped by Ctrl-C before the job finished.
    pub const INTERRUPTED: u8 = 130;
}

/// `0` when the claim holds, else `1`.
pub fn claim(holds: bool) -> std::process::ExitCode {
    std::process::ExitCode::from(if holds { exit::HOLDS } else { exit::FAILS })
}

/// Reads the world file's bytes (they enter the run id and the result folder).
pub fn world_bytes(world: &World) -> Result<Vec<u8>, AppError> {
    std::fs::read(&world.source).map_err(|source| {
        AppError::World(WorldError::Io {
            path: world.source.clone(),
            source,
        })
    })
}

fn list(v: &[Violation]) -> String {
    v.iter()
        .map(|x| format!("  - {x}"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Loads a one-body world and refuses it if it violates an assumption (unless `unchecked`);
/// [`load`] takes any world file, and this is it for one body (a file of several is refused
/// at its `bodies`, as [`World::load`] refuses it).
pub fn load_checked(path: &Path, unchecked: bool) -> Result<World, AppError> {
    let fleet = load(path, unchecked)?;
    match <[World; 1]>::try_from(fleet.bodies) {
        Ok([world]) => Ok(world),
        Err(_) => Err(World::load(path).err().map_or_else(
            || AppError::Input {
                path: path.to_path_buf(),
                message: "a world of several bodies, where one is asked".into(),
            },
            AppError::World,
        )),
    }
}

/// Runs a loaded world with a trace.
pub fn run_world(world: &World, options: &RunOptions) -> Result<RunResult, AppError> {
    sim::run(world, options).map_err(|source| AppError::Sim {
        path: world.source.clone(),
        source,
    })
}

/// Runs a loaded world, streaming its rows into `sink`.
pub fn run_world_into(
    world: &World,
    options: &RunOptions,
    sink: &mut dyn crate::report::trace::TraceSink,
) -> Result<crate::Summary, AppError> {
    sim::run_into(world, options, sink).map_err(|source| AppError::Sim {
        path: world.source.clone(),
        source,
    })
}

/// Refuses a one-body run with a trace past its limits before anything is written (the run
/// checks again): [`run_limits`] on a fleet of one.
pub fn preflight(world: &World, options: &RunOptions) -> Result<(), AppError> {
    let fleet = crate::world::bodies::Fleet::of_one(world.clone());
    run_limits(&fleet, options).map_err(|e| AppError::Sim {
        path: world.source.clone(),
        source: e.into(),
    })
}

/// What `vcz check` finds in one world: the violated assumptions (the method does not apply)
/// and the pre-flight warnings (it applies, but the run is predicted to fail).
#[derive(Clone, Debug)]
pub struct CheckReport {
    /// Violated assumptions.
    pub violations: Vec<Violation>,
    /// Pre-flight warnings, with their numbers.
    pub warnings: Vec<crate::world::preflight::Warning>,
}

/// `vcz check`: every violation and warning of every world, in words; a world that `vcz run`
/// would refuse on `limits` is an error, as it is there.
pub fn check(
    paths: &[PathBuf],
    limits: crate::sim::Limits,
) -> Vec<(PathBuf, Result<CheckReport, WorldError>)> {
    paths
        .iter()
        .map(|p| (p.clone(), check_file(p, limits)))
        .collect()
}
