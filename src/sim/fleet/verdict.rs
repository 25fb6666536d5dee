//! The multi-body verdict: certified only if every body's certificate (against the
//! obstacles, and its reach), every body's guarantee and the pair certificate are.

use super::PairCertificate;
use crate::certify::Verdict;
use crate::report::fleet::{BodyResult, FleetSummary, WorstPair};
use crate::report::summary::Summary;
use crate::world::bodies::Fleet;

/// The worst of two verdicts: violated over inconclusive over certified.
fn worse(a: Verdict, b: Verdict) -> Verdict {
    match (a, b) {
        (Verdict::Violated, _) | (_, Verdict::Violated) => Verdict::Violated,
        (Verdict::Inconclusive, _) | (_, Verdict::Inconclusive) => Verdict::Inconclusive,
        _ => Verdict::Certified,
    }
}

/// Joins the per-body summaries and the pair certificate.
pub(super) fn summarize(
    fleet: &Fleet,
    seed: u64,
    results: Vec<Summary>,
    pairs: PairCertificate,
) -> FleetSummary {
    let mut verdict = pairs.verdict;
    let mut reasons = Vec::new();
    if pairs.verdict != Verdict::Certified {
        let mut why = format!("body against body: {}", pairs.verdict);
        if let Some(v) = &pairs.first_violation {
            why.push_str(&format!(
                ", first violation between {} and {} at t = {:.4} s (depth {:.4} m)",
                fleet.labels[v.pair.0], fleet.labels[v.pair.1], v.time, v.depth
            ));
        }
        for r in &pairs.reasons {
            why.push_str(&format!("; {r}"));
        }
        reasons.insert(0, why);
    }
    for (label, s) in fleet.labels.iter().zip(&results) {
        verdict = worse(verdict, s.verdict);
        if let Err(why) = crate::check_certified(s) {
            let lines: Vec<&str> = why
                .lines()
                .skip(1)
                .map(|l| l.trim().trim_start_matches("- "))
                .collect();
            reasons.push(format!("body {label}: {}", lines.join("; ")));
        }
    }
    let worst_pair = pairs.min_clearance_pair.map(|(i, j)| WorstPair {
        pair: (i, j),
        labels: (fleet.labels[i].clone(), fleet.labels[j].clone()),
        clearance: pairs.min_clearance,
        time: pairs.min_clearance_time,
    });
    let steps = results.first().map_or(0, |s| s.steps);
    FleetSummary {
        world: fleet.name.clone(),
        communication: fleet.communication.name().to_string(),
        seed,
        body_count: results.len(),
        steps,
        horizon: fleet.bodies[0].horizon.0,
        verdict,
        reached: results.iter().all(|s| s.reached),
        guarantee_intact: results.iter().all(|s| s.guarantee.is_intact()),
        worst_pair,
        run_id: None,
        reasons,
        pairs,
        bodies: fleet
            .labels
            .iter()
            .cloned()
            .zip(results)
            .map(|(label, summary)| BodyResult { label, summary })
            .collect(),
    }
}
