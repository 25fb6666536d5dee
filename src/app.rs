//! What the CLI does, as library functions a test can call (the binary only parses and prints).

pub mod fleet;
pub mod fleet_replay;
pub mod json;
pub mod models;
pub mod replay;
pub mod results;

pub use results::{Extra, Origin, default_out, run_id, run_to_set, summary_json, write_results};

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

/// Refuses a run past its limits before anything is written (the run checks again).
pub fn preflight(world: &World, options: &RunOptions) -> Result<(), AppError> {
    let delay = options.imperfections_for(world).control_delay;
    match options.limits.check(world, delay) {
        Ok(_) => Ok(()),
        Err(e) => Err(AppError::Sim {
            path: world.source.clone(),
            source: e.into(),
        }),
    }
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
            if crate::world::bodies::is_multi_body_file(p) {
                return (p.clone(), fleet::check(p));
            }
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
    certify_all_with(paths, limits, false)
}

/// [`certify_all`], with the assumption check skipped when `unchecked` (`certify
/// --unchecked`): a world that breaks an assumption then runs, and its summary's
/// `assumptions` and void guarantee say which premise failed.
pub fn certify_all_with(
    paths: &[PathBuf],
    limits: sim::Limits,
    unchecked: bool,
) -> Vec<CertifyRow> {
    use rayon::prelude::*;
    let options = RunOptions {
        limits,
        ..RunOptions::default()
    };
    let certify = |p: &PathBuf| -> Result<crate::Summary, AppError> {
        if crate::world::bodies::is_multi_body_file(p) {
            return fleet::certify(p, &options, unchecked);
        }
        let world = load_checked(p, unchecked)?;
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

/// `certify`'s claim: every world is certified.
pub fn certify_holds(rows: &[CertifyRow]) -> bool {
    rows.iter().all(|r| r.certified())
}

/// `vcz certify --json`: the claim, the counts and every world's certificate.
pub fn certify_json(rows: &[CertifyRow]) -> String {
    let code = json::claim_code(certify_holds(rows));
    let fields = serde_json::json!({
        "worlds": rows.len(),
        "certified": rows.iter().filter(|r| r.certified()).count(),
        "errors": rows.iter().filter(|r| matches!(r.outcome, CertifyOutcome::Error(_))).count(),
        "rows": rows,
    });
    json::object("certify", code, fields)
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

/// `compare`'s claim is the method's: the `vcz` row is certified.
pub fn compare_holds(rows: &[CompareRow]) -> bool {
    rows.iter()
        .find(|r| r.controller == sim::ControllerKind::Vcz.name())
        .is_some_and(|r| crate::check_certified(&r.summary).is_ok())
}

/// `vcz compare --json`: the claim, the `vcz` row's verdict and guarantee, and every row.
pub fn compare_json(rows: &[CompareRow]) -> String {
    let code = json::claim_code(compare_holds(rows));
    let vcz = rows
        .iter()
        .find(|r| r.controller == sim::ControllerKind::Vcz.name());
    let fields = serde_json::json!({
        "verdict": vcz.map(|r| r.summary.verdict),
        "guarantee": vcz.map(|r| &r.summary.guarantee),
        "rows": rows,
    });
    json::object("compare", code, fields)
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
