//! What the CLI does, as library functions a test can call (the binary only parses and prints).

pub mod replay;
pub mod results;

pub use results::{Origin, default_out, run_id, summary_json, write_results};

use crate::report::ReportError;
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

/// What `vcz check` finds in one world: the violated assumptions (the method does not apply)
/// and the pre-flight warnings (it applies, but the run is predicted to fail).
#[derive(Clone, Debug)]
pub struct CheckReport {
    /// Violated assumptions.
    pub violations: Vec<Violation>,
    /// Pre-flight warnings, with their numbers.
    pub warnings: Vec<crate::world::preflight::Warning>,
}

/// `vcz check`: every violation and warning of every world, in words.
pub fn check(paths: &[PathBuf]) -> Vec<(PathBuf, Result<CheckReport, WorldError>)> {
    paths
        .iter()
        .map(|p| {
            let report = World::load(p).map(|w| CheckReport {
                violations: assumptions::check(&w),
                warnings: crate::world::preflight::warnings(&w),
            });
            (p.clone(), report)
        })
        .collect()
}

/// One row of `vcz certify`.
#[derive(Debug, serde::Serialize)]
pub struct CertifyRow {
    /// The world file.
    pub path: PathBuf,
    /// Its summary, or the error that stopped it.
    #[serde(flatten)]
    pub outcome: CertifyOutcome,
}

/// A world's outcome in `vcz certify`.
#[derive(Debug, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CertifyOutcome {
    /// It ran.
    Summary(Box<crate::Summary>),
    /// It could not run (bad file, violated assumption, failed plant).
    Error(String),
}

impl CertifyRow {
    /// Certified by the judge, with the method's promises intact.
    pub fn certified(&self) -> bool {
        matches!(&self.outcome, CertifyOutcome::Summary(s) if crate::check_certified(s).is_ok())
    }
}

/// Runs and certifies each world (in parallel; each run is independent) within `limits`.
pub fn certify_all(paths: &[PathBuf], limits: sim::Limits) -> Vec<CertifyRow> {
    use rayon::prelude::*;
    let options = RunOptions {
        limits,
        ..RunOptions::default()
    };
    let certify = |p: &PathBuf| -> Result<crate::Summary, AppError> {
        let world = load_checked(p, false)?;
        Ok(run_world(&world, &options)?.summary)
    };
    paths
        .par_iter()
        .map(|p| CertifyRow {
            path: p.clone(),
            outcome: match certify(p) {
                Ok(s) => CertifyOutcome::Summary(Box::new(s)),
                Err(e) => CertifyOutcome::Error(e.to_string()),
            },
        })
        .collect()
}

/// The certificates as JSON.
pub fn certify_json(rows: &[CertifyRow]) -> String {
    serde_json::to_string_pretty(rows).unwrap_or_default()
}

/// The `vcz certify` table.
pub fn certify_table(rows: &[CertifyRow]) -> String {
    let mut s = format!(
        "{:<28} {:<13} {:<10} {:>8} {:>11} {:>11} {:>8}  {}\n",
        "world",
        "verdict",
        "guarantee",
        "reached",
        "clearance",
        "swept min",
        "max xi",
        "first violation / reason"
    );
    for r in rows {
        let name = r.path.display().to_string();
        match &r.outcome {
            CertifyOutcome::Summary(x) => {
                let c = &x.certificate;
                let why = c
                    .first_violation
                    .as_ref()
                    .map(|v| {
                        format!(
                            "obstacle #{} at t = {:.4}, depth {:.2e}",
                            v.obstacle, v.time, v.depth
                        )
                    })
                    .or_else(|| x.notes.first().cloned())
                    .or_else(|| (!x.guarantee.is_intact()).then(|| x.guarantee.describe()))
                    .unwrap_or_default();
                let guarantee = match x.guarantee.status {
                    crate::report::summary::GuaranteeStatus::Intact => "intact",
                    crate::report::summary::GuaranteeStatus::Void => "void",
                    crate::report::summary::GuaranteeStatus::None => "none",
                };
                let line = format!(
                    "{:<28} {:<13} {:<10} {:>8} {:>11.4} {:>11.4} {:>8.4}  {}",
                    name,
                    x.verdict,
                    guarantee,
                    x.reached,
                    x.min_clearance,
                    c.min_swept_bound,
                    x.max_zone_error.max(x.max_velocity_error),
                    why
                );
                s.push_str(line.trim_end());
                s.push('\n');
            }
            CertifyOutcome::Error(e) => {
                s.push_str(&format!(
                    "{name:<28} {:<13} {}\n",
                    "error",
                    e.replace('\n', " ")
                ));
            }
        }
    }
    let ok = rows.iter().filter(|r| r.certified()).count();
    s.push_str(&format!(
        "{ok} of {} certified (verdict certified and guarantee intact)\n",
        rows.len()
    ));
    s
}

/// One controller's row in `vcz compare` (in the spirit of the paper's Table 1).
#[derive(Debug, serde::Serialize)]
pub struct CompareRow {
    /// Controller name.
    pub controller: String,
    /// Its summary.
    pub summary: crate::Summary,
}

/// Runs the world with each controller, within `limits`.
pub fn compare(world: &World, limits: sim::Limits) -> Result<Vec<CompareRow>, AppError> {
    use crate::sim::ControllerKind;
    [
        ControllerKind::Vcz,
        ControllerKind::CbfModel,
        ControllerKind::Nominal,
    ]
    .into_iter()
    .map(|kind| {
        let options = RunOptions {
            controller: kind,
            limits,
            ..RunOptions::default()
        };
        run_world(world, &options).map(|r| CompareRow {
            controller: kind.name().to_string(),
            summary: r.summary,
        })
    })
    .collect()
}

/// The first true touch, else the first engine-only contact with its true gap, else why the
/// run is not certified (a missed target), in a few words.
fn first_contact(c: &crate::Certificate) -> String {
    if let Some(v) = &c.first_violation {
        format!("obstacle #{} at t = {:.3}", v.obstacle, v.time)
    } else if let Some(e) = &c.first_engine_contact {
        format!(
            "engine only: obstacle #{} at t = {:.3}, true gap {:.1e}",
            e.obstacle, e.time, e.gap
        )
    } else if c.completed && !c.reached {
        "none (missed the target)".into()
    } else {
        "none".into()
    }
}

/// The `vcz compare` table.
pub fn compare_table(world: &World, rows: &[CompareRow]) -> String {
    let mut s = format!(
        "world {}: {}\n{:<10} {:<13} {:<24} {:>8} {:>10} {:>11} {:>9}  {}\n",
        world.name,
        world.description.lines().next().unwrap_or(""),
        "controller",
        "verdict",
        "guarantee",
        "reached",
        "final dist",
        "clearance",
        "max |F|",
        "first contact"
    );
    for r in rows {
        let x = &r.summary;
        let contact = first_contact(&x.certificate);
        s.push_str(&format!(
            "{:<10} {:<13} {:<24} {:>8} {:>10.4} {:>11.4} {:>9.3}  {}\n",
            r.controller,
            x.verdict,
            x.guarantee.describe(),
            x.reached,
            x.final_distance,
            x.min_clearance,
            x.max_force,
            contact
        ));
    }
    s
}
