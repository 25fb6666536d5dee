//! The premises between bodies of a multi-body world, checked like every other assumption:
//! `vcz check` refuses a world that breaks one, and a run lists each in its summary's
//! `assumptions`, its guarantee void when one is broken (or skipped with `--unchecked`).
//! Each body's own premises (its zone clear of the obstacles at the start, its target free
//! at its deadline, ...) are the single-body checks ([`super::assumptions::check`] on its
//! world). These join two bodies:
//!
//! - [`ZONES_APART`]: the zones fit beside each other at the start,
//!   `|x_i(0) - x_j(0)| > r_ci + r_cj + R_i + R_j` (the zones start centred on the bodies);
//! - [`TARGETS_APART`]: the zone centres must end within the final reach radii `r_rf` of
//!   their targets, so the two reach balls, grown by the zones and the bodies, must not
//!   meet: `|b_i - b_j| >= r_rf,i + r_rf,j + r_ci + r_cj + R_i + R_j`. Otherwise the reach
//!   rows and the peer row cannot all hold at `t_f`;
//! - [`PEER_SAMPLING`]: per body, `alpha_avoid dt <= 1`: the peer rows' between-sample
//!   argument (`h_ij(s) >= (1 - alpha s) h_ij`, `control::peers`) needs it;
//! - [`COMMUNICATION`]: every body honours the others' rows computed from their published
//!   zones; with `communication = "off"` none does, whatever happens to the run.

use super::assumptions::Assessment;
use super::bodies::{Communication, Fleet};

/// The rule "zones apart at the start (|x_i(0) - x_j(0)| > r_ci + r_cj + R_i + R_j)".
pub const ZONES_APART: &str =
    "zones apart at the start (|x_i(0) - x_j(0)| > r_ci + r_cj + R_i + R_j)";
/// The rule "targets apart at the deadline".
pub const TARGETS_APART: &str =
    "targets apart at the deadline (|b_i - b_j| >= r_rf,i + r_rf,j + r_ci + r_cj + R_i + R_j)";
/// The rule "peer rows hold between samples (alpha_avoid dt <= 1)".
pub const PEER_SAMPLING: &str = "peer rows hold between samples (alpha_avoid dt <= 1)";
/// The rule "communication on (each body honours the rows of the published zones)".
pub const COMMUNICATION: &str =
    "communication on (each body honours the rows of the published zones)";

/// The rules between bodies, in the order they are checked and listed.
pub const RULES: [&str; 4] = [ZONES_APART, TARGETS_APART, PEER_SAMPLING, COMMUNICATION];

/// One refused premise between bodies, in words.
#[derive(Clone, Debug, PartialEq)]
pub struct FleetProblem {
    /// Which rule of [`RULES`].
    pub rule: &'static str,
    /// The two bodies, `i < j` (`(i, i)` for a rule on one body or on all).
    pub pair: (usize, usize),
    /// What is wrong, with the numbers.
    pub message: String,
}

impl std::fmt::Display for FleetProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// Every broken premise between bodies, rule by rule in [`RULES`] order, then in pair order
/// (empty: the world may run). A world of one body has none.
pub fn check(fleet: &Fleet) -> Vec<FleetProblem> {
    let n = fleet.bodies.len();
    if n < 2 {
        return Vec::new();
    }
    let s: Vec<_> = fleet.bodies.iter().map(|w| w.schedule()).collect();
    let mut out = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            let (a, b) = (&fleet.labels[i], &fleet.labels[j]);
            let zones = s[i].zone_radius + s[j].zone_radius + s[i].body_radius + s[j].body_radius;
            let start = (fleet.start(i) - fleet.start(j)).norm();
            if start <= zones {
                out.push(FleetProblem {
                    rule: ZONES_APART,
                    pair: (i, j),
                    message: format!(
                        "bodies {a} and {b} start {start:.4} m apart, but their zones and \
                         bodies need more than r_c + r_c + R + R = {zones:.4} m: the zones \
                         overlap at t = 0"
                    ),
                });
            }
        }
    }
    for i in 0..n {
        for j in i + 1..n {
            let (a, b) = (&fleet.labels[i], &fleet.labels[j]);
            let zones = s[i].zone_radius + s[j].zone_radius + s[i].body_radius + s[j].body_radius;
            let apart = (fleet.target(i) - fleet.target(j)).norm();
            let need = zones + s[i].reach_end + s[j].reach_end;
            if apart < need {
                out.push(FleetProblem {
                    rule: TARGETS_APART,
                    pair: (i, j),
                    message: format!(
                        "the targets of bodies {a} and {b} are {apart:.4} m apart, but at the \
                         deadline their zones may sit anywhere within the final reach radii \
                         ({:.4} m and {:.4} m) of them and need {zones:.4} m between centres: \
                         the targets must be at least {need:.4} m apart",
                        s[i].reach_end, s[j].reach_end
                    ),
                });
            }
        }
    }
    let dt = fleet.dt();
    for (i, si) in s.iter().enumerate() {
        if si.alpha_avoid * dt > 1.0 {
            out.push(FleetProblem {
                rule: PEER_SAMPLING,
                pair: (i, i),
                message: format!(
                    "body {}: alpha_avoid dt = {:.4} exceeds 1, so the zones' mutual rows \
                     cannot hold between samples (lower alpha_avoid or dt)",
                    fleet.labels[i],
                    si.alpha_avoid * dt
                ),
            });
        }
    }
    if fleet.communication == Communication::Off {
        out.push(FleetProblem {
            rule: COMMUNICATION,
            pair: (0, 0),
            message: "communication is off: each body treats the other zones as static at \
                      their starts, so no body honours the rows of the others' published \
                      zones and nothing keeps two bodies apart (set communication = \"on\")"
                .to_string(),
        });
    }
    out
}

/// Every premise between bodies with its result (`summary.json`'s `assumptions` for a world
/// of several bodies; none for one).
pub fn assess(fleet: &Fleet) -> Vec<Assessment> {
    if fleet.bodies.len() < 2 {
        return Vec::new();
    }
    let problems = check(fleet);
    let broken = problems.iter().map(|p| (p.rule, p.message.as_str()));
    super::assumptions::assessments(&RULES, broken)
}
