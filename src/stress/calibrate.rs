//! `vcz calibrate`: the pre-flight warnings ([`crate::world::preflight`]) against what runs
//! then do. A warning that never predicts a failure is noise; a failure with no warning is a
//! gap in the check. This tabulates both, over world files and sampled campaign episodes.

use super::subject::Subject;
use crate::sim::{Limits, RunOptions};
use crate::world::World;
use crate::world::preflight::{self, DETOUR, FORCE_BUDGET, GAIN_WINDOW, RATE, SAMPLING_MARGIN};
use rayon::prelude::*;

/// One case: its warnings and whether its run was certified with the guarantee intact.
#[derive(Clone, Debug)]
pub struct Case {
    /// The world file, or `file#episode`.
    pub label: String,
    /// The rules that warned.
    pub warned: Vec<&'static str>,
    /// Certified and guarantee intact.
    pub success: bool,
}

/// The rules tabulated, in order; "any" is the union.
pub const RULES: [&str; 5] = [FORCE_BUDGET, GAIN_WINDOW, SAMPLING_MARGIN, RATE, DETOUR];

/// Counts for one rule: `[warned and failed, warned and certified, silent and failed, silent
/// and certified]`.
pub type Counts = [usize; 4];

/// The table: one row per rule, then "any warning".
pub fn tabulate(cases: &[Case]) -> Vec<(&'static str, Counts)> {
    let row = |warned: &dyn Fn(&Case) -> bool| {
        let mut c = [0; 4];
        for case in cases {
            let k = match (warned(case), case.success) {
                (true, false) => 0,
                (true, true) => 1,
                (false, false) => 2,
                (false, true) => 3,
            };
            c[k] += 1;
        }
        c
    };
    let mut rows: Vec<(&'static str, Counts)> = RULES
        .iter()
        .map(|r| (*r, row(&|c: &Case| c.warned.contains(r))))
        .collect();
    rows.push(("any warning", row(&|c: &Case| !c.warned.is_empty())));
    rows
}

/// The rules that warn for any of `worlds` (every body's pre-flight).
fn rules_of(worlds: &[World]) -> Vec<&'static str> {
    let mut r: Vec<&'static str> = worlds
        .iter()
        .flat_map(preflight::warnings)
        .map(|w| w.rule)
        .collect();
    r.sort_unstable();
    r.dedup();
    r
}

/// Whether every body's premises and every pair's hold.
fn admissible(subject: &Subject) -> bool {
    let bodies_hold = subject
        .worlds()
        .iter()
        .all(|w| crate::world::assumptions::check(w).is_empty());
    let pairs_hold = match subject {
        Subject::One(_) => true,
        Subject::Many(f) => crate::world::pair_premises::check(f).is_empty(),
    };
    bodies_hold && pairs_hold
}

/// A world file as one case; `None` when it violates an assumption (the method does not
/// apply, so nothing is predicted) or cannot run.
pub fn world_case(world: &World, limits: Limits) -> Option<Case> {
    world_case_of(&Subject::One(Box::new(world.clone())), limits)
}

/// [`world_case`] for any world file: warned when any body's pre-flight warns, a success
/// when the whole run is certified.
pub fn world_case_of(subject: &Subject, limits: Limits) -> Option<Case> {
    if !admissible(subject) {
        return None;
    }
    let options = RunOptions {
        limits,
        ..RunOptions::default()
    };
    let run = subject.run_plain(subject.first().seed, &options).ok()?;
    Some(Case {
        label: subject.source().display().to_string(),
        warned: rules_of(subject.worlds()),
        success: run.summary.certified(),
    })
}

/// Episodes `0..runs` of `world`'s campaign at `seed`, each an admissible case (inadmissible
/// episodes are left out, as in the campaign's admissible rate).
pub fn campaign_cases(world: &World, seed: u64, runs: u64, limits: Limits) -> Vec<Case> {
    campaign_cases_of(&Subject::One(Box::new(world.clone())), seed, runs, limits)
}

/// [`campaign_cases`] for any world file (a world of several bodies: every sampled body's
/// warnings, the whole run's outcome).
pub fn campaign_cases_of(subject: &Subject, seed: u64, runs: u64, limits: Limits) -> Vec<Case> {
    let base = crate::sim::RunOptions {
        limits,
        ..crate::sim::RunOptions::default()
    };
    (0..runs)
        .into_par_iter()
        .filter_map(|i| {
            let o = subject.run_episode_into(seed, i, None, &base)?;
            if !o.inadmissible.is_empty() {
                return None;
            }
            let warned = match subject {
                Subject::One(_) => rules_of(std::slice::from_ref(&o.world)),
                Subject::Many(f) => {
                    let point = super::subject::bodies::episode_point(f, seed, i)?;
                    rules_of(&super::subject::bodies::apply(f, &point).bodies)
                }
            };
            let run = o.result.ok()?;
            Some(Case {
                label: format!("{}#{i}", subject.source().display()),
                warned,
                success: run.summary.certified(),
            })
        })
        .collect()
}

/// The table as Markdown, with the number of cases.
pub fn markdown(rows: &[(&'static str, Counts)], cases: usize) -> String {
    let mut s = format!(
        "| warning ({cases} cases) | warned, failed | warned, certified | silent, failed | \
         silent, certified |\n|---|---|---|---|---|\n"
    );
    for (rule, c) in rows {
        s.push_str(&format!(
            "| {rule} | {} | {} | {} | {} |\n",
            c[0], c[1], c[2], c[3]
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tabulate_puts_each_case_in_its_cell() {
        let cases = [
            Case {
                label: "a".into(),
                warned: vec![RATE],
                success: false,
            },
            Case {
                label: "b".into(),
                warned: vec![],
                success: true,
            },
            Case {
                label: "c".into(),
                warned: vec![],
                success: false,
            },
        ];
        let rows = tabulate(&cases);
        let rate = rows.iter().find(|r| r.0 == RATE).map(|r| r.1);
        assert_eq!(rate, Some([1, 0, 1, 1]));
        assert_eq!(rows.last().map(|r| r.1), Some([1, 0, 1, 1]));
        let force = rows.iter().find(|r| r.0 == FORCE_BUDGET).map(|r| r.1);
        assert_eq!(force, Some([0, 0, 2, 1]));
    }
}
