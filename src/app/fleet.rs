//! The CLI's multi-body paths: load and check a `[[bodies]]` world, run it into one result
//! folder (`world.toml`, `trace.csv`, `summary.json`, `manifest.json`), certify it.

use super::{AppError, CheckReport};
use crate::report::summary::Summary;
use crate::sim::RunOptions;
use crate::sim::run_fleet;
use crate::world::assumptions::{self, Violation};
use crate::world::bodies::Fleet;
use crate::world::{WorldError, fleet_checks, preflight};
use std::path::Path;

/// Every broken premise of a fleet: each body's own (named by its label), then the pairs'.
pub fn violations(fleet: &Fleet) -> Vec<Violation> {
    // One line per distinct premise, naming every body it fails for (bodies alike in zone
    // and shape break a shared obstacle premise alike).
    let mut seen: Vec<(Violation, Vec<&str>)> = Vec::new();
    for (label, w) in fleet.labels.iter().zip(&fleet.bodies) {
        for v in assumptions::check(w) {
            match seen.iter_mut().find(|(x, _)| *x == v) {
                Some((_, labels)) => labels.push(label),
                None => seen.push((v, vec![label])),
            }
        }
    }
    let n = fleet.bodies.len();
    let mut out: Vec<Violation> = seen
        .into_iter()
        .map(|(v, labels)| {
            let who = match labels.len() {
                1 => format!("body {}", labels[0]),
                k if k == n && n > 2 => format!("every body ({n})"),
                _ => format!("bodies {}", labels.join(", ")),
            };
            Violation {
                rule: v.rule,
                message: format!("{who}: {}", v.message),
            }
        })
        .collect();
    for p in fleet_checks::check(fleet) {
        out.push(Violation {
            rule: p.rule,
            message: p.message,
        });
    }
    out
}

/// Loads a multi-body world and refuses it if a premise fails (unless `unchecked`).
pub fn load_checked(path: &Path, unchecked: bool) -> Result<Fleet, AppError> {
    let fleet = Fleet::load(path)?;
    if !unchecked {
        let violations = violations(&fleet);
        if !violations.is_empty() {
            return Err(AppError::Assumptions {
                path: path.to_path_buf(),
                violations,
            });
        }
    }
    Ok(fleet)
}

/// `vcz check` on a multi-body world: its violations and every body's warnings.
pub fn check(path: &Path, limits: crate::sim::Limits) -> Result<CheckReport, WorldError> {
    let fleet = Fleet::load(path)?;
    // The limits `vcz run` applies to a fleet (`sim::fleet`): its first body's.
    limits
        .check(&fleet.bodies[0], 0)
        .map_err(|e| WorldError::Invalid {
            path: path.to_path_buf(),
            message: format!("`vcz run` would refuse it: {e}"),
        })?;
    let mut warnings = Vec::new();
    for w in &fleet.bodies {
        warnings.extend(preflight::warnings(w));
    }
    Ok(CheckReport {
        violations: violations(&fleet),
        warnings,
    })
}

/// Runs a loaded fleet without a trace.
pub fn run(fleet: &Fleet, options: &RunOptions) -> Result<Summary, AppError> {
    run_fleet(fleet, options, None).map_err(|source| AppError::Sim {
        path: fleet.source.clone(),
        source,
    })
}

/// Runs a loaded fleet into the result folder `dir` as one set, streaming `trace.csv`
/// (the one-body worlds' [`super::run_to_set`], on the one loop).
pub fn run_to_set(
    dir: &Path,
    world_toml: &[u8],
    run_id: &str,
    fleet: &Fleet,
    options: &RunOptions,
) -> Result<Summary, AppError> {
    let run = |sink: &mut dyn crate::report::trace::TraceSink| {
        run_fleet(fleet, options, Some(sink)).map_err(|source| AppError::Sim {
            path: fleet.source.clone(),
            source,
        })
    };
    Ok(super::run_to_set(dir, world_toml, run_id, run, |_| Vec::new())?.summary)
}

/// `vcz certify` on a multi-body world: its summary (certified as any run's,
/// [`Summary::certified`]).
pub fn certify(path: &Path, options: &RunOptions, unchecked: bool) -> Result<Summary, AppError> {
    let fleet = load_checked(path, unchecked)?;
    run(&fleet, options)
}
