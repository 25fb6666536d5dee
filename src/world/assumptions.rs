//! Pre-flight checks of the paper's assumptions, in words (`vcz check`).
//!
//! [`TABLE`] is the one list of checks: each entry names its rule, where the paper states it,
//! which worlds it applies to and the function that checks it (`checks.rs`). Summaries,
//! `vcz check` and campaigns all read the rules in the table's order.
//!
//! The checks use the controller's view because the assumptions are about what the QP will
//! see: bounding balls grown by the body radius for the `ball` model, the true shapes for the
//! `shape` model (`joined.rs`); the body-overlap check uses the true shapes.

use super::World;
use super::bodies::Fleet;
use checks::{any, ode, rigid};
use premises::{Premises, premises};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

mod checks;
mod joined;
mod premises;
mod separation;
pub use separation::{TightPair, separation_violations, tight_pairs};

/// One violated assumption, said in words.
#[derive(Clone, Debug, PartialEq)]
pub struct Violation {
    /// Which assumption or rule, e.g. "Assumption 2.2".
    pub rule: &'static str,
    /// What is wrong, with the numbers.
    pub message: String,
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.rule, self.message)
    }
}

/// The rule "Assumption 2.2 (obstacle separation)".
pub const SEPARATION: &str = "Assumption 2.2 (obstacle separation)";
/// The rule "Assumption 2.3 (free target)".
pub const FREE_TARGET: &str = "Assumption 2.3 (free target)";
/// The rule "r_c < r_R".
pub const ZONE_IN_TARGET: &str = "r_c < r_R";
/// The rule "reach schedule (r_rf <= r_R - r_c)".
pub const REACH_END: &str = "reach schedule (r_rf <= r_R - r_c)";
/// The rule "initial zone clear (h_j(0) >= 0)".
pub const INITIAL_ZONE: &str = "initial zone clear (h_j(0) >= 0)";
/// The rule "reach schedule (r_r0 >= |c(0) - b_R|)".
pub const REACH_START: &str = "reach schedule (r_r0 >= |c(0) - b_R|)";
/// The rule "reach feasibility (alpha_reach >= 2 |r_r'| / r_rf)".
pub const REACH_FEASIBLE: &str = "reach feasibility (alpha_reach >= 2 |r_r'| / r_rf)";
/// The rule "Assumption 1 (sign-definite g)".
pub const SIGN_G: &str = "Assumption 1 (sign-definite g)";
/// The rule "initial velocity in the funnel (xi2(0) < 1)".
pub const INITIAL_VELOCITY: &str = "initial velocity in the funnel (xi2(0) < 1)";
/// The rule "body starts clear".
pub const BODY_CLEAR: &str = "body starts clear";
/// The rule "Assumption 1 (sign-definite B)": the rigid actuator `B + B^T` is positive definite.
pub const SIGN_B: &str = "Assumption 1 (sign-definite B)";

/// One assumption check: a row of [`TABLE`].
pub struct Check {
    /// Its name, as summaries and `vcz check` say it.
    pub rule: &'static str,
    /// Where the paper states it (or that the testbed adds it).
    pub paper: &'static str,
    /// Whether it applies to a world.
    pub applies: fn(&World) -> bool,
    /// What is wrong, one message per violation (none: it holds).
    test: fn(&Premises) -> Vec<String>,
}

impl Check {
    const fn new(
        rule: &'static str,
        paper: &'static str,
        applies: fn(&World) -> bool,
        test: fn(&Premises) -> Vec<String>,
    ) -> Check {
        Check {
            rule,
            paper,
            applies,
            test,
        }
    }
}

/// Every assumption check, in the order summaries list them (pinned by `tests/golden.rs`).
/// A new check is one row here plus its function in `checks.rs`; a family of checks in its
/// own file (e.g. per body) gives its rows as a slice of its own, listed in `TABLES`.
#[rustfmt::skip]
pub const TABLE: &[Check] = &[
    Check::new(SEPARATION, "Assumption 2, item 2", any, checks::separation),
    Check::new(FREE_TARGET, "Assumption 2, item 3", any, checks::free_target),
    Check::new(ZONE_IN_TARGET, "Section 3, VCZ construction", any, checks::zone_in_target),
    Check::new(REACH_END, "below eq. (8): r_rf <= r_R - r_c", any, checks::reach_end),
    Check::new(INITIAL_ZONE, "eq. (7) at t = 0; Assumption 3's c(0)", any, checks::initial_zone),
    Check::new(BODY_CLEAR, "testbed (the paper's body is a point)", any, checks::body_clear),
    Check::new(REACH_START, "below eq. (8): r_r0 >= |c(0) - b_R|", any, checks::reach_start),
    Check::new(REACH_FEASIBLE, "Assumption 3 for eq. (8) (testbed's bound)", any, checks::reach_feasible),
    Check::new(SIGN_G, "Assumption 1", ode, checks::sign_g),
    Check::new(INITIAL_VELOCITY, "testbed: the rigid cascade's funnel on xi2", rigid, checks::initial_velocity),
    Check::new(SIGN_B, "Assumption 1 (rigid actuator)", rigid, checks::sign_b),
];

/// Every table of checks, in the order summaries list them: a family of checks in its own
/// file (`mod bodies;` with its `const TABLE: &[Check]`) is one more entry here.
const TABLES: &[&[Check]] = &[TABLE];

/// Every row of every table, in order.
pub fn table() -> impl Iterator<Item = &'static Check> {
    TABLES.iter().flat_map(|t| t.iter())
}

/// The rules that apply to `world`, in the order [`check`] reports them.
pub fn rules(world: &World) -> Vec<&'static str> {
    table()
        .filter(|c| (c.applies)(world))
        .map(|c| c.rule)
        .collect()
}

/// Checks every assumption that applies, in table order; an empty list means the world is
/// admissible.
pub fn check(world: &World) -> Vec<Violation> {
    let p = premises(world);
    table()
        .filter(|c| (c.applies)(world))
        .flat_map(|c| {
            (c.test)(&p).into_iter().map(|message| Violation {
                rule: c.rule,
                message,
            })
        })
        .collect()
}

/// One assumption's result on one world, in words (`summary.json`'s `assumptions`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Assessment {
    /// Which assumption or rule (a name of the table; owned when read back from a file).
    pub rule: Cow<'static, str>,
    /// Whether it holds.
    pub holds: bool,
    /// `holds`, or what is wrong, with the numbers.
    pub result: String,
}

/// Every applicable assumption with its result: the premise a run's guarantee rests on.
pub fn assess(world: &World) -> Vec<Assessment> {
    let violations = check(world);
    let broken = violations.iter().map(|v| (v.rule, v.message.as_str()));
    assessments(&rules(world), broken)
}

/// One [`Assessment`] per rule of `rules`, in order, from the `(rule, message)` of every
/// violation: `holds` where none names the rule, else its messages joined.
pub fn assessments<'a>(
    rules: &[&'static str],
    violations: impl Iterator<Item = (&'static str, &'a str)> + Clone,
) -> Vec<Assessment> {
    rules
        .iter()
        .map(|&rule| {
            let broken: Vec<&str> = violations
                .clone()
                .filter(|(r, _)| *r == rule)
                .map(|(_, m)| m)
                .collect();
            Assessment {
                rule: Cow::Borrowed(rule),
                holds: broken.is_empty(),
                result: if broken.is_empty() {
                    "holds".into()
                } else {
                    broken.join("; ")
                },
            }
        })
        .collect()
}

/// Every broken premise of a world: each body's own (named by its label when there are
/// several), then the pairs'.
pub fn check_all(fleet: &Fleet) -> Vec<Violation> {
    if let Some(w) = fleet.single() {
        return check(w);
    }
    // One line per distinct premise, naming every body it fails for (bodies alike in zone
    // and shape break a shared obstacle premise alike).
    let mut seen: Vec<(Violation, Vec<&str>)> = Vec::new();
    for (label, w) in fleet.labels.iter().zip(&fleet.bodies) {
        for v in check(w) {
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
    for p in super::pair_premises::check(fleet) {
        out.push(Violation {
            rule: p.rule,
            message: p.message,
        });
    }
    out
}
