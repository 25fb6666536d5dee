//! `vcz calibrate`: the pre-flight warnings ([`crate::world::preflight`]) against what runs
//! then do. A warning that never predicts a failure is noise; a failure with no warning is a
//! gap in the check. This tabulates both, over world files and sampled campaign episodes.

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

fn rules_of(world: &World) -> Vec<&'static str> {
    let mut r: Vec<&'static str> = preflight::warnings(world).iter().map(|w| w.rule).collect();
    r.dedup();
    r
}

/// A world file as one case; `None` when it violates an assumption (the method does not
/// apply, so nothing is predicted) or cannot run.
pub fn world_case(world: &World, limits: Limits) -> Option<Case> {
    if !crate::world::assumptions::check(world).is_empty() {
        return None;
    }
    let options = RunOptions {
        limits,
        ..RunOptions::default()
    };
    let run = crate::sim::run(world, &options).ok()?;
    Some(Case {
        label: world.source.display().to_string(),
        warned: rules_of(world),
        success: run.summary.certified(),
    })
}

/// Episodes `0..runs` of `world`'s campaign at `seed`, each an admissible case (inadmissible
/// episodes are left out, as in the campaign's admissible rate).
pub fn campaign_cases(world: &World, seed: u64, runs: u64, limits: Limits) -> Vec<Case> {
    let base = crate::sim::RunOptions {
        limits,
        ..crate::sim::RunOptions::default()
    };
    (0..runs)
        .into_par_iter()
        .filter_map(|i| {
            let o = super::sample::run_episode(world, seed, i, false, &base)?;
            if !o.inadmissible.is_empty() {
                return None;
            }
            let run = o.result.ok()?;
            Some(Case {
                label: format!("{}#{i}", world.source.display()),
                warned: rules_of(&o.world),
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
