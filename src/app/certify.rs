//! `vcz certify`: run and certify each world, and say so as a table or JSON.

use super::json;
use crate::sim::{self, RunOptions};
use std::path::PathBuf;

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
        matches!(&self.outcome, CertifyOutcome::Summary(s) if s.certified())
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
    certify_all_on(paths, limits, unchecked, 1)
}

/// [`certify_all_with`], each run's act stage on `threads` ([`RunOptions::threads`]; the
/// certificates are the same on any number).
pub fn certify_all_on(
    paths: &[PathBuf],
    limits: sim::Limits,
    unchecked: bool,
    threads: usize,
) -> Vec<CertifyRow> {
    use rayon::prelude::*;
    let options = RunOptions {
        limits,
        threads,
        ..RunOptions::default()
    };
    let certify = |p: &PathBuf| super::certify_file(p, &options, unchecked);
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
                    x.min_swept_bound(),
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
