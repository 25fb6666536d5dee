//! A multi-body run's `summary.json` and `trace.csv`.
//!
//! The summary holds one single-body [`Summary`] per body (its obstacles, its zone, its
//! target), the pair certificate (body against body, worst pair named) and one overall
//! verdict: certified only if every part is. The trace has one row per sample, with per-body
//! columns `b{i}_x, b{i}_y, ...` and per-obstacle columns `o{j}_x, o{j}_y, o{j}_angle`.

use super::summary::Summary;
use crate::certify::Verdict;
use crate::sim::fleet::PairCertificate;
use serde::Serialize;
use std::fmt::Write as _;

/// One body's part of the summary.
#[derive(Clone, Debug, Serialize)]
pub struct BodyResult {
    /// Its label (`name`, or `#i`).
    pub label: String,
    /// Its single-body summary: the certificate against the obstacles, reach, zone, QP.
    pub summary: Summary,
}

/// The closest two bodies came, by name.
#[derive(Clone, Debug, Serialize)]
pub struct WorstPair {
    /// Body indices, `i < j`.
    pub pair: (usize, usize),
    /// Their labels.
    pub labels: (String, String),
    /// Smallest true shape-to-shape distance sampled (negative: overlap).
    pub clearance: f64,
    /// When.
    pub time: f64,
}

/// The summary of a multi-body run.
#[derive(Clone, Debug, Serialize)]
pub struct FleetSummary {
    /// World name.
    pub world: String,
    /// `on` or `off`.
    pub communication: String,
    /// Seed used.
    pub seed: u64,
    /// Number of bodies.
    pub body_count: usize,
    /// Steps taken by the shared loop.
    pub steps: usize,
    /// `t_f`.
    pub horizon: f64,
    /// Certified only if every body's certificate and the pair certificate are.
    pub verdict: Verdict,
    /// Every body reached its target by its deadline.
    pub reached: bool,
    /// Every body's guarantee is intact.
    pub guarantee_intact: bool,
    /// The worst pair (none with one body).
    pub worst_pair: Option<WorstPair>,
    /// The run id (stamped when written to a result folder).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub run_id: Option<String>,
    /// Why it is not certified, in words.
    pub reasons: Vec<String>,
    /// Body against body.
    pub pairs: PairCertificate,
    /// Per body.
    pub bodies: Vec<BodyResult>,
}

impl FleetSummary {
    /// One line of `vcz certify` for a fleet: the summary of its worst body, carrying the fleet's
    /// name, overall verdict and reasons (so the certify table and JUnit read it unchanged). Its
    /// `first_violation` stays the body's own against the obstacles; a body–body violation is
    /// the first reason.
    /// `None` only for a summary without bodies (a loaded fleet has at least one).
    pub fn headline(&self) -> Option<Summary> {
        let s = self;
        let worst = s
            .bodies
            .iter()
            .find(|b| crate::check_certified(&b.summary).is_err())
            .or_else(|| {
                s.bodies
                    .iter()
                    .min_by(|a, b| a.summary.min_clearance.total_cmp(&b.summary.min_clearance))
            });
        let mut h = worst?.summary.clone();
        h.world = s.world.clone();
        h.verdict = s.verdict;
        h.certificate.verdict = s.verdict;
        h.reached = s.reached;
        if let Some(w) = &s.worst_pair {
            h.min_clearance = h.min_clearance.min(w.clearance);
        }
        // The swept bound, like the clearance, is the smaller of obstacles' and bodies'.
        let c = &mut h.certificate;
        c.min_swept_bound = c.min_swept_bound.min(s.pairs.min_swept_bound);
        let mut notes = s.reasons.clone();
        notes.append(&mut h.notes);
        h.notes = notes;
        Some(h)
    }

    /// Whether the run is certified with every promise kept (as [`crate::check_certified`]
    /// for each body, and the pair certificate certified).
    pub fn certified(&self) -> bool {
        self.reasons.is_empty()
    }

    /// Smallest clearance of any body to any obstacle.
    pub fn min_obstacle_clearance(&self) -> f64 {
        self.bodies
            .iter()
            .map(|b| b.summary.min_clearance)
            .fold(f64::INFINITY, f64::min)
    }

    /// A few lines for the terminal.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "world {}: {} bodies, communication {}, verdict {}, reached {}, guarantee {}",
            self.world,
            self.body_count,
            self.communication,
            self.verdict,
            self.reached,
            if self.guarantee_intact {
                "intact"
            } else {
                "broken"
            }
        );
        let _ = writeln!(
            s,
            "  min clearance to obstacles {:.4} m",
            self.min_obstacle_clearance()
        );
        if let Some(w) = &self.worst_pair {
            let _ = writeln!(
                s,
                "  worst pair {} & {} (bodies {} and {}): clearance {:.4} m at t = {:.3} s",
                w.labels.0, w.labels.1, w.pair.0, w.pair.1, w.clearance, w.time
            );
        }
        if let Some(v) = &self.pairs.first_violation {
            let _ = writeln!(
                s,
                "  first body-body violation: bodies {} and {} at t = {:.4} s, depth {:.4} m",
                v.pair.0, v.pair.1, v.time, v.depth
            );
        }
        for r in &self.reasons {
            let _ = writeln!(s, "  - {r}");
        }
        s
    }
}

/// The trace header: `t`, per-body columns, per-obstacle columns.
pub fn trace_header(bodies: usize, obstacles: usize) -> String {
    let mut s = String::from("t");
    for i in 0..bodies {
        for c in BODY_COLUMNS {
            let _ = write!(s, ",b{i}_{c}");
        }
    }
    for j in 0..obstacles {
        let _ = write!(s, ",o{j}_x,o{j}_y,o{j}_angle");
    }
    s.push('\n');
    s
}

/// Each body's columns, in order.
pub const BODY_COLUMNS: [&str; 15] = [
    "x", "y", "angle", "vx", "vy", "cx", "cy", "ucx", "ucy", "ux", "uy", "xi1", "xi2", "slack",
    "qp",
];

/// One body's values at one sample, in [`BODY_COLUMNS`] order (`qp` as its name).
#[derive(Clone, Copy, Debug)]
pub struct BodyRow {
    /// `[x, y, angle, vx, vy, cx, cy, ucx, ucy, ux, uy, xi1, xi2, slack]`.
    pub values: [f64; 14],
    /// The QP status's name.
    pub qp: &'static str,
}

/// Appends one trace row to `out`.
pub fn trace_row(out: &mut String, t: f64, bodies: &[BodyRow], obstacles: &[[f64; 3]]) {
    let _ = write!(out, "{t}");
    for b in bodies {
        for v in b.values {
            let _ = write!(out, ",{v}");
        }
        let _ = write!(out, ",{}", b.qp);
    }
    for o in obstacles {
        let _ = write!(out, ",{},{},{}", o[0], o[1], o[2]);
    }
    out.push('\n');
}
