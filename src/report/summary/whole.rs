//! What a summary says as a whole: the one definition of "certified" (every reader calls
//! [`Summary::certified`]), and the whole run's facts of a world of several bodies (joined in
//! `join.rs`, [`Summary::join`]).

use super::{GuaranteeStatus, Summary};
use crate::certify::Verdict;

/// The worst of two verdicts: violated over inconclusive over certified.
pub fn worse(a: Verdict, b: Verdict) -> Verdict {
    match (a, b) {
        (Verdict::Violated, _) | (_, Verdict::Violated) => Verdict::Violated,
        (Verdict::Inconclusive, _) | (_, Verdict::Inconclusive) => Verdict::Inconclusive,
        _ => Verdict::Certified,
    }
}

impl Summary {
    /// Certified: the judge certified every part of the run (every body against the
    /// obstacles and against every other body, and the reach), the method's guarantee held
    /// (`intact`), and the plant never failed. The certify table, JUnit, campaigns, `compare`
    /// and the library all ask this one question.
    pub fn certified(&self) -> bool {
        self.why_not_certified().is_empty()
    }

    /// Why [`Summary::certified`] is false, in words (empty when it is true).
    pub fn why_not_certified(&self) -> Vec<String> {
        let mut why = self.why_not_judged();
        if self.guarantee.status != GuaranteeStatus::Void && !self.guarantee.is_intact() {
            why.push(format!("the guarantee is {}", self.guarantee.describe()));
        }
        why
    }

    /// Clear on the geometry, with no promise broken: the judge certified the run, the plant
    /// never failed, and the guarantee is not `void` (a controller that promises nothing,
    /// `none`, has broken nothing). What a user's own controller is held to.
    pub fn judged_clear(&self) -> bool {
        self.why_not_judged().is_empty()
    }

    /// Why [`Summary::judged_clear`] is false, in words.
    pub fn why_not_judged(&self) -> Vec<String> {
        let mut why = Vec::new();
        if self.verdict != Verdict::Certified {
            why.push(format!("verdict is {}", self.verdict));
        }
        if self.guarantee.status == GuaranteeStatus::Void {
            why.push(format!("the guarantee is {}", self.guarantee.describe()));
        }
        if let Some(e) = &self.plant_error {
            why.push(format!(
                "the plant failed at step {} (t = {:.4}): {}",
                e.step, e.time, e.message
            ));
        }
        why
    }

    /// A true touch was found: a body against an obstacle, or two bodies.
    pub fn collided(&self) -> bool {
        self.certificate.first_violation.is_some()
            || self
                .pairs
                .as_ref()
                .is_some_and(|p| p.first_violation.is_some())
    }

    /// The report of a world of several bodies: the whole run's facts, the worst pair, the
    /// first body–body touch and every reason in words.
    pub(super) fn bodies_text(&self) -> String {
        use std::fmt::Write as _;
        let communication = self
            .assumptions
            .iter()
            .find(|a| a.rule == crate::world::pair_premises::COMMUNICATION)
            .map_or("on", |a| if a.holds { "on" } else { "off" });
        let mut s = String::new();
        let _ = writeln!(
            s,
            "world {}: {} bodies, communication {communication}, verdict {}, reached {}, guarantee {}",
            self.world,
            self.body_count(),
            self.verdict,
            self.reached,
            self.guarantee.describe()
        );
        let _ = writeln!(
            s,
            "  min clearance to obstacles {:.4} m",
            self.certificate.min_clearance
        );
        let label = |i: usize| self.bodies.get(i).map_or("?", |b| b.label.as_str());
        if let Some(p) = &self.pairs {
            if let Some((i, j)) = p.min_clearance_pair {
                let _ = writeln!(
                    s,
                    "  worst pair {} & {} (bodies {i} and {j}): clearance {:.4} m at t = {:.3} s",
                    label(i),
                    label(j),
                    p.min_clearance,
                    p.min_clearance_time
                );
            }
            if let Some(v) = &p.first_violation {
                let _ = writeln!(
                    s,
                    "  first body-body violation: bodies {} and {} at t = {:.4} s, depth {:.4} m",
                    v.pair.0, v.pair.1, v.time, v.depth
                );
            }
        }
        for r in &self.notes {
            let _ = writeln!(s, "  - {r}");
        }
        s
    }

    /// The smallest lower bound on the true distance over any step of the run: against the
    /// obstacles and, with several bodies, between them (positive only if nothing touched).
    pub fn min_swept_bound(&self) -> f64 {
        let pairs = self
            .pairs
            .as_ref()
            .map_or(f64::INFINITY, |p| p.min_swept_bound);
        if pairs < self.certificate.min_swept_bound {
            pairs
        } else {
            self.certificate.min_swept_bound
        }
    }

    /// Number of controlled bodies (1 for a one-body world).
    pub fn body_count(&self) -> usize {
        self.bodies.len().max(1)
    }
}
