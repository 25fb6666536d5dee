//! Requirements in signal temporal logic (`[[requirement]]`), judged on the judge's signals.
//!
//! A world file may declare `[[requirement]]` tables, each `name = "..."` and `formula =
//! "..."`: a bounded STL formula ([`formula`]) over the run's signals ([`signals`]). Each is
//! evaluated at `t = 0` on the run's samples by its quantitative robustness ([`robustness`]):
//! satisfied iff the robustness is above 0 (0 is not satisfied). Every world also has the
//! implicit requirement [`CERTIFIED`], `G[0,t_f](clearance > 0) and F[t_f,t_f](target_distance
//! <= 0)`, whose robustness is computed from the run's certificate by [`certified`] (the
//! judge's rounding-safe bounds, the pair judge's for a fleet; at most 0 unless the run is
//! certified, guarantee included): the same number `vcz falsify` minimises. A requirement
//! never claims what the judge does not back.
//!
//! The signals are read off each trace row as the episode records it ([`Monitor`], a sink
//! around the run's own), keeping only those the requirements name. No `mstlo`: it monitors
//! online with `Duration` time stamps and string-keyed samples, a proc-macro DSL, and declares
//! no license on crates.io (0.2.2); an offline evaluation on a fixed grid is a page, and its
//! errors can point into the world file.

pub mod certified;
pub mod formula;
mod lex;
mod monitor;
mod parse;
mod place;
pub mod robustness;
pub mod signals;

pub use formula::{Formula, Window};
pub use lex::{Cmp, Fault};
pub use monitor::Monitor;
pub use place::validate;
pub use signals::{Context, Kind, Signal};

use serde::{Deserialize, Serialize};
use std::cell::RefCell;

/// The name of every world's implicit requirement: no touch, and the target reached at `t_f`.
pub const CERTIFIED: &str = "certified";

/// One `[[requirement]]` table, as written.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RequirementSpec {
    /// Its name (in the summary, and `--requirement NAME`).
    pub name: String,
    /// The STL formula.
    pub formula: String,
}

/// Errors of the requirement layer.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum RequirementError {
    /// A formula does not parse, names an unknown signal or looks past `t_f`.
    #[error("requirement `{name}`: at column {column} of its formula: {message}")]
    Formula {
        /// The requirement.
        name: String,
        /// 1-based column in the formula.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// A name is empty, repeated or reserved.
    #[error("requirement `{name}`: {message}")]
    Name {
        /// The requirement.
        name: String,
        /// What is wrong.
        message: String,
    },
}

/// One requirement's result in a run's summary.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct RequirementResult {
    /// Its name.
    pub name: String,
    /// Its robustness at `t = 0` (`null` in JSON where NaN or infinite).
    #[serde(deserialize_with = "crate::certify::f64_or_nan")]
    pub robustness: f64,
    /// Whether the robustness is above 0.
    pub satisfied: bool,
}

/// A parsed requirement.
#[derive(Clone, Debug, PartialEq)]
pub struct Requirement {
    /// Its name.
    pub name: String,
    /// The formula as written.
    pub text: String,
    /// Its tree, on the set's signal indices.
    pub formula: Formula,
}

/// The requirements of one run and the signals they read, in first-use order.
#[derive(Clone, Debug, PartialEq)]
pub struct RequirementSet {
    /// The requirements: the declared ones in file order, then [`CERTIFIED`] if asked for.
    pub requirements: Vec<Requirement>,
    /// The signals the formulas' indices refer to.
    pub signals: Vec<Signal>,
}

/// [`formula::Names`] over a [`Context`], collecting the signals used.
struct Collect<'c> {
    context: &'c Context,
    used: RefCell<Vec<Signal>>,
}

impl formula::Names for Collect<'_> {
    fn horizon(&self) -> f64 {
        self.context.horizon
    }

    fn resolve(&self, name: &str) -> Result<usize, String> {
        let s = self.context.resolve(name)?;
        let mut used = self.used.borrow_mut();
        Ok(used.iter().position(|u| *u == s).unwrap_or_else(|| {
            used.push(s);
            used.len() - 1
        }))
    }
}

/// The formula of [`CERTIFIED`].
pub fn certified_formula() -> &'static str {
    "G[0,t_f](clearance > 0) and F[t_f,t_f](target_distance <= 0)"
}

impl RequirementSet {
    /// Parses `specs` in `context`, then appends [`CERTIFIED`] when `certified` is set or any
    /// is declared. An error names the requirement (its index in `specs` is the error's
    /// first field) and the column in its formula.
    pub fn compile(
        specs: &[RequirementSpec],
        context: &Context,
        certified: bool,
    ) -> Result<RequirementSet, (usize, RequirementError)> {
        let names = Collect {
            context,
            used: RefCell::new(Vec::new()),
        };
        let mut requirements = Vec::with_capacity(specs.len() + 1);
        for (i, spec) in specs.iter().enumerate() {
            check_name(spec, &specs[..i]).map_err(|e| (i, e))?;
            let formula = formula::parse(&spec.formula, &names).map_err(|f| {
                (
                    i,
                    RequirementError::Formula {
                        name: spec.name.clone(),
                        column: f.column,
                        message: f.message,
                    },
                )
            })?;
            requirements.push(Requirement {
                name: spec.name.clone(),
                text: spec.formula.clone(),
                formula,
            });
        }
        if certified || !specs.is_empty() {
            let text = certified_formula();
            let formula = formula::parse(text, &names).map_err(|f| {
                let e = RequirementError::Formula {
                    name: CERTIFIED.into(),
                    column: f.column,
                    message: f.message,
                };
                (specs.len(), e)
            })?;
            requirements.push(Requirement {
                name: CERTIFIED.into(),
                text: text.into(),
                formula,
            });
        }
        Ok(RequirementSet {
            requirements,
            signals: names.used.into_inner(),
        })
    }

    /// Whether there is nothing to evaluate.
    pub fn is_empty(&self) -> bool {
        self.requirements.is_empty()
    }

    /// The index of requirement `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.requirements.iter().position(|r| r.name == name)
    }
}

fn check_name(spec: &RequirementSpec, before: &[RequirementSpec]) -> Result<(), RequirementError> {
    let fail = |message: &str| {
        Err(RequirementError::Name {
            name: spec.name.clone(),
            message: message.into(),
        })
    };
    let ok = |c: char| c.is_ascii_alphanumeric() || "._-".contains(c);
    if spec.name.is_empty() || !spec.name.chars().all(ok) || spec.name.len() > 100 {
        return fail(
            "a requirement name is 1 to 100 letters, digits, `.`, `_` or `-` (it is named on \
             the command line)",
        );
    }
    if spec.name == CERTIFIED {
        return fail(
            "`certified` is the implicit requirement every world has (no touch, the target \
             reached at t_f); name yours differently",
        );
    }
    if before.iter().any(|b| b.name == spec.name) {
        return fail("two requirements have this name; name each differently");
    }
    Ok(())
}

/// Every requirement name a world with `specs` can be judged by: the declared ones, then
/// [`CERTIFIED`] (what `--requirement NAME` may name).
pub fn names(specs: &[RequirementSpec]) -> Vec<&str> {
    let declared = specs.iter().map(|s| s.name.as_str());
    declared.chain(std::iter::once(CERTIFIED)).collect()
}

/// `name` if a world with `specs` has that requirement, else the error in words with the
/// names it has.
pub fn known(specs: &[RequirementSpec], name: &str) -> Result<(), String> {
    let all = names(specs);
    if all.contains(&name) {
        return Ok(());
    }
    Err(format!(
        "the world has no requirement `{name}`; it has {}",
        all.join(", ")
    ))
}

/// The robustness of requirement `name` in a run's results, if it was evaluated: what a
/// search minimises (`vcz falsify --requirement NAME`).
pub fn robustness_of(results: &[RequirementResult], name: &str) -> Option<f64> {
    results
        .iter()
        .find(|r| r.name == name)
        .map(|r| r.robustness)
}
