//! The campaign summary: counts, a Wilson interval, clearance quantiles and the worst episodes.
//!
//! It is computed from `episodes.jsonl` lines alone (a run feeds each line as it writes it;
//! `vcz merge` feeds the lines of every shard), after sorting by episode index, so one run and
//! a merge of its shards give the same summary bit for bit. Each episode keeps one small
//! [`Row`] in memory, never its summary or trace.

use crate::certify::Verdict;
pub use crate::report::episode::{Outcome, Row};
use crate::stats;
use serde::Serialize;
use std::cmp::Ordering;

/// How many worst episodes the summary lists.
pub const WORST: usize = 5;

/// Worse first: higher severity, then smaller clearance, then lower index.
pub fn worse(a: &Row, b: &Row) -> Ordering {
    let c = |r: &Row| r.clearance.filter(|x| !x.is_nan()).unwrap_or(f64::INFINITY);
    b.severity()
        .cmp(&a.severity())
        .then(c(a).total_cmp(&c(b)))
        .then(a.episode.cmp(&b.episode))
}

/// A proportion with its Wilson 95% interval.
#[derive(Clone, Debug, Serialize, serde::Deserialize, PartialEq)]
pub struct Rate {
    /// Successes.
    pub count: u64,
    /// Trials.
    pub of: u64,
    /// `count / of`.
    pub rate: Option<f64>,
    /// Wilson score interval at 95%.
    pub wilson95: Option<[f64; 2]>,
}

impl Rate {
    /// `count` of `of`, with its Wilson interval (none for `of = 0`).
    pub fn new(count: u64, of: u64) -> Rate {
        if of == 0 {
            return Rate {
                count,
                of,
                rate: None,
                wilson95: None,
            };
        }
        let w = stats::wilson(count, of);
        Rate {
            count,
            of,
            rate: w.map(|w| w.0),
            wilson95: w.map(|(_, lo, hi)| [lo, hi]),
        }
    }
}

/// The campaign split by [`Outcome`]: the six counts add up to the episodes.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct Split {
    /// Certified, guarantee intact, admissible world.
    pub certified: u64,
    /// Certified, but the guarantee was void.
    pub certified_void: u64,
    /// The sampled world broke an assumption.
    pub inadmissible: u64,
    /// Touched an obstacle or missed the target.
    pub violated: u64,
    /// Not proven either way.
    pub inconclusive: u64,
    /// Could not run.
    pub error: u64,
}

/// Episode counts by verdict and by flag (an episode can be in several).
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct Counts {
    /// Certified with the guarantee intact in an admissible world (the successes).
    pub certified: u64,
    /// The judge's verdict was `certified` (geometry alone, whatever the guarantee).
    pub verdict_certified: u64,
    /// The judge's verdict was `violated`.
    pub violated: u64,
    /// The judge's verdict was `inconclusive`.
    pub inconclusive: u64,
    /// The method's guarantee was void (saturation, slack, QP fallback, lost confinement,
    /// broken assumption).
    pub guarantee_void: u64,
    /// Touched an obstacle (a sampled contact).
    pub collided: u64,
    /// Not in the target at `t_f`.
    pub missed_deadline: u64,
    /// A barrier reached 1.
    pub confinement_lost: u64,
    /// Some QP was infeasible or failed.
    pub qp_failed: u64,
    /// The reach slack was used.
    pub slack_used: u64,
    /// The force limit cut a command.
    pub saturated: u64,
    /// The run could not be carried out.
    pub errors: u64,
    /// The sampled world violates the method's assumptions (run anyway and counted).
    pub inadmissible: u64,
}

/// Minimum-clearance distribution (nearest-rank percentiles over episodes with obstacles).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Quantiles {
    /// Smallest.
    pub min: Option<f64>,
    /// 1st percentile.
    pub p1: Option<f64>,
    /// 5th percentile.
    pub p5: Option<f64>,
    /// Median.
    pub p50: Option<f64>,
}

/// A largest value and where.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Extreme {
    /// The largest value (`None` when no episode has one).
    pub value: Option<f64>,
    /// Its episode.
    pub episode: Option<u64>,
}

/// One of the worst episodes, with the command that replays it.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Worst {
    /// Episode index.
    pub episode: u64,
    /// Run seed.
    pub seed: u64,
    /// The judge's verdict, `error` if it could not run.
    pub verdict: String,
    /// Its class in the campaign's split.
    pub outcome: Outcome,
    /// Reached the target at `t_f`.
    pub reached: bool,
    /// Touched an obstacle.
    pub collided: bool,
    /// A barrier reached 1.
    pub confinement_lost: bool,
    /// The sampled world breaks an assumption.
    pub inadmissible: bool,
    /// Minimum clearance (`None` without obstacles or a run).
    pub min_clearance: Option<f64>,
    /// Largest `xi1`.
    pub max_xi1: f64,
    /// Largest `xi2`.
    pub max_xi2: f64,
    /// `vcz run WORLD --seed S --episode i`.
    pub command: String,
}

/// The campaign summary's numbers.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Stats {
    /// Episodes summarized.
    pub episodes: u64,
    /// Successes (certified, guarantee intact, admissible) among all episodes.
    pub success: Rate,
    /// Successes among the episodes whose sampled world meets the assumptions: the
    /// campaign's headline rate.
    pub admissible_success: Rate,
    /// Every episode in exactly one class.
    pub outcomes: Split,
    /// Counts by verdict and by flag.
    pub counts: Counts,
    /// Minimum clearance over episodes.
    pub min_clearance: Quantiles,
    /// Largest `xi1` and where.
    pub max_xi1: Extreme,
    /// Largest `xi2` and where.
    pub max_xi2: Extreme,
    /// The [`WORST`] worst episodes, worst first ([`worse`]).
    pub worst: Vec<Worst>,
}

fn extreme(rows: &[Row], f: impl Fn(&Row) -> f64) -> Extreme {
    let best = rows
        .iter()
        .filter(|r| f(r).is_finite())
        .fold(None::<&Row>, |b, r| match b {
            Some(b) if f(b) >= f(r) => Some(b),
            _ => Some(r),
        });
    Extreme {
        value: best.map(&f),
        episode: best.map(|r| r.episode),
    }
}

/// The summary of `rows` (any order; duplicates must already be gone). `command(seed?, i)`
/// gives an episode's replay command.
pub fn summarize(mut rows: Vec<Row>, command: impl Fn(u64) -> String) -> Stats {
    rows.sort_by_key(|r| r.episode);
    let mut c = Counts::default();
    let mut split = Split::default();
    for r in &rows {
        match r.outcome() {
            Outcome::Certified => split.certified += 1,
            Outcome::CertifiedVoid => split.certified_void += 1,
            Outcome::Inadmissible => split.inadmissible += 1,
            Outcome::Violated => split.violated += 1,
            Outcome::Inconclusive => split.inconclusive += 1,
            Outcome::Error => split.error += 1,
        }
        c.certified += r.success() as u64;
        c.verdict_certified += (r.verdict == Some(Verdict::Certified)) as u64;
        c.guarantee_void += (!r.guarantee_intact) as u64;
        c.violated += (r.verdict == Some(Verdict::Violated)) as u64;
        c.inconclusive += (r.verdict == Some(Verdict::Inconclusive)) as u64;
        c.collided += r.collided as u64;
        c.missed_deadline += (!r.reached) as u64;
        c.confinement_lost += r.confinement_lost as u64;
        c.qp_failed += r.qp_failed as u64;
        c.slack_used += r.slack as u64;
        c.saturated += r.saturated as u64;
        c.errors += r.verdict.is_none() as u64;
        c.inadmissible += r.inadmissible as u64;
    }
    let mut clear: Vec<f64> = rows
        .iter()
        .filter_map(|r| r.clearance)
        .filter(|x| x.is_finite())
        .collect();
    clear.sort_by(f64::total_cmp);
    let n = rows.len() as u64;
    let admissible: Vec<&Row> = rows.iter().filter(|r| !r.inadmissible).collect();
    let mut order: Vec<&Row> = rows.iter().collect();
    order.sort_by(|a, b| worse(a, b));
    Stats {
        episodes: n,
        success: Rate::new(c.certified, n),
        admissible_success: Rate::new(
            admissible.iter().filter(|r| r.success()).count() as u64,
            admissible.len() as u64,
        ),
        min_clearance: Quantiles {
            min: clear.first().copied(),
            p1: stats::percentile(&clear, 1.0),
            p5: stats::percentile(&clear, 5.0),
            p50: stats::percentile(&clear, 50.0),
        },
        max_xi1: extreme(&rows, |r| r.xi1),
        max_xi2: extreme(&rows, |r| r.xi2),
        worst: worst_with_smallest_clearance(&order)
            .into_iter()
            .map(|r| Worst {
                episode: r.episode,
                seed: r.seed,
                verdict: r.verdict_name().into(),
                outcome: r.outcome(),
                reached: r.reached,
                collided: r.collided,
                confinement_lost: r.confinement_lost,
                inadmissible: r.inadmissible,
                min_clearance: r.clearance,
                max_xi1: r.xi1,
                max_xi2: r.xi2,
                command: command(r.episode),
            })
            .collect(),
        outcomes: split,
        counts: c,
    }
}

/// The [`WORST`] worst episodes (`order` is worst first), always with the episode of the
/// smallest clearance among them: it takes the last place if severity ranked it lower.
fn worst_with_smallest_clearance<'a>(order: &[&'a Row]) -> Vec<&'a Row> {
    let mut worst: Vec<&Row> = order.iter().take(WORST).copied().collect();
    let key = |r: &Row| r.clearance.filter(|x| !x.is_nan()).unwrap_or(f64::INFINITY);
    let smallest = order
        .iter()
        .copied()
        .filter(|r| key(r).is_finite())
        .min_by(|a, b| key(a).total_cmp(&key(b)).then(a.episode.cmp(&b.episode)));
    if let Some(m) = smallest
        && !worst.iter().any(|r| r.episode == m.episode)
    {
        worst.pop();
        worst.push(m);
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_a_known_value() {
        // 8 of 10: Wilson 95% is about [0.490, 0.943].
        let r = Rate::new(8, 10);
        let [a, b] = r.wilson95.unwrap();
        assert!(
            (a - 0.4902).abs() < 1e-3 && (b - 0.9433).abs() < 1e-3,
            "{a} {b}"
        );
        assert_eq!(Rate::new(0, 0).rate, None);
    }
}
