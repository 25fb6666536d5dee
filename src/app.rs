//! What the CLI does, as library functions a test can call (the binary only parses and prints).

use crate::report::{ReportError, write_atomic};
use crate::sim::{self, RunOptions, RunResult, SimError};
use crate::world::assumptions::{self, Violation};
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
        path: PathBuf,
        violations: Vec<Violation>,
    },
    /// The run failed.
    #[error("{path}: {source}")]
    Sim { path: PathBuf, source: SimError },
    /// Results could not be written.
    #[error(transparent)]
    Report(#[from] ReportError),
}

fn list(v: &[Violation]) -> String {
    v.iter().map(|x| format!("  - {x}")).collect::<Vec<_>>().join("\n")
}

/// Loads a world and refuses it if it violates an assumption (unless `unchecked`).
pub fn load_checked(path: &Path, unchecked: bool) -> Result<World, AppError> {
    let world = World::load(path)?;
    if !unchecked {
        let violations = assumptions::check(&world);
        if !violations.is_empty() {
            return Err(AppError::Assumptions {
                path: path.to_path_buf(),
                violations,
            });
        }
    }
    Ok(world)
}

/// Runs a loaded world with a trace.
pub fn run_world(world: &World, options: &RunOptions) -> Result<RunResult, AppError> {
    sim::run(world, options).map_err(|source| AppError::Sim {
        path: world.source.clone(),
        source,
    })
}

/// The default output folder `out/<world name>/`.
pub fn default_out(world: &World) -> PathBuf {
    PathBuf::from("out").join(&world.name)
}

/// Writes `trace.csv` (if any), `summary.json` and a copy of the world file (`world.toml`, so
/// that `vcz plot DIR` and `vcz replay DIR` need nothing else) into `dir`, each whole or not at all.
pub fn write_results(dir: &Path, world: &World, result: &RunResult) -> Result<(), AppError> {
    if let Ok(text) = std::fs::read(&world.source) {
        write_atomic(&dir.join("world.toml"), &text)?;
    }
    if let Some(trace) = &result.trace {
        write_atomic(&dir.join("trace.csv"), trace.to_csv().as_bytes())?;
    }
    write_atomic(&dir.join("summary.json"), summary_json(result).as_bytes())?;
    Ok(())
}

/// The summary as pretty JSON.
pub fn summary_json(result: &RunResult) -> String {
    serde_json::to_string_pretty(&result.summary).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
}

/// `vcz check`: every violation of every world, in words; `Ok(true)` when all are admissible.
pub fn check(paths: &[PathBuf]) -> Vec<(PathBuf, Result<Vec<Violation>, WorldError>)> {
    paths
        .iter()
        .map(|p| (p.clone(), World::load(p).map(|w| assumptions::check(&w))))
        .collect()
}
