//! The campaign summary: counts, a Wilson interval, clearance quantiles and the worst episodes.
//!
//! It is computed from `episodes.jsonl` lines alone (a run feeds each line as it writes it;
//! `vcz merge` feeds the lines of every shard), after sorting by episode index, so one run and
//! a merge of its shards give the same summary bit for bit. Each episode keeps one small
//! [`Row`] in memory, never its summary or trace.

use crate::certify::Verdict;
use crate::report::summary::Summary;
use serde::{Deserialize, Serialize};
use std::cmp::Ordering;

/// How many worst episodes the summary lists.
pub const WORST: usize = 5;

/// z for a two-sided 95% interval.
const Z95: f64 = 1.959_963_984_540_054;

/// One `episodes.jsonl` line as the reader needs it: the run's own [`Summary`] type.
#[derive(Deserialize)]
struct LineIn {
    episode: u64,
    seed: u64,
    #[serde(default)]
    inadmissible: Vec<String>,
    #[serde(default)]
    summary: Option<Summary>,
}

/// What the summary keeps of one episode.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Episode index.
    pub episode: u64,
    /// Run seed.
    pub seed: u64,
    /// The judge's verdict; `None` when the episode could not run.
    pub verdict: Option<Verdict>,
    /// Reached the target by `t_f`.
    pub reached: bool,
    /// A sample touched an obstacle.
    pub collided: bool,
    /// A barrier reached 1.
    pub confinement_lost: bool,
    /// Some QP failed.
    pub qp_failed: bool,
    /// Reach slack was used.
    pub slack: bool,
    /// The force limit cut a command.
    pub saturated: bool,
    /// The sampled world violates an assumption.
    pub inadmissible: bool,
    /// The method's guarantee held over the whole run (no saturation, slack, QP fallback,
    /// lost confinement or broken assumption).
    pub guarantee_intact: bool,
    /// Minimum clearance (`None` without obstacles or without a run).
    pub clearance: Option<f64>,
    /// Largest `xi1`.
    pub xi1: f64,
    /// Largest `xi2`.
    pub xi2: f64,
}

impl Row {
    /// Reads one `episodes.jsonl` line.
    pub fn parse(line: &str) -> Result<Row, String> {
        let l: LineIn = serde_json::from_str(line).map_err(|e| e.to_string())?;
        Ok(Row::of(
            l.episode,
            l.seed,
            !l.inadmissible.is_empty(),
            l.summary.as_ref(),
        ))
    }

    /// The row of episode `episode` from its run's summary (`None`: it could not run).
    pub fn of(episode: u64, seed: u64, inadmissible: bool, summary: Option<&Summary>) -> Row {
        match summary {
            Some(s) => Row {
                episode,
                seed,
                verdict: Some(s.verdict),
                reached: s.reached,
                collided: s.certificate.first_violation.is_some(),
                confinement_lost: s.confinement_lost,
                qp_failed: s.qp_failures > 0,
                slack: s.slack_steps > 0,
                saturated: s.saturated_steps > 0,
                inadmissible,
                guarantee_intact: s.guarantee.is_intact(),
                clearance: Some(s.min_clearance).filter(|c| !c.is_nan()),
                xi1: s.max_zone_error,
                xi2: s.max_velocity_error,
            },
            None => Row {
                episode,
                seed,
                verdict: None,
                reached: false,
                collided: false,
                confinement_lost: false,
                qp_failed: false,
                slack: false,
                saturated: false,
                inadmissible,
                guarantee_intact: false,
                clearance: None,
                xi1: f64::NAN,
                xi2: f64::NAN,
            },
        }
    }

    /// Certified: clear, proven between samples, on time, the method's promise intact, and
    /// the sampled world within the method's assumptions.
    pub fn success(&self) -> bool {
        self.outcome() == Outcome::Certified
    }

    /// The one class this episode falls in (the classes split the campaign).
    pub fn outcome(&self) -> Outcome {
        match self.verdict {
            None => Outcome::Error,
            _ if self.inadmissible => Outcome::Inadmissible,
            Some(Verdict::Violated) => Outcome::Violated,
            Some(Verdict::Inconclusive) => Outcome::Inconclusive,
            _ if !self.guarantee_intact => Outcome::CertifiedVoid,
            Some(Verdict::Certified) => Outcome::Certified,
        }
    }

    /// The verdict's name, `error` for an episode that could not run (tables and JSON).
    pub fn verdict_name(&self) -> &'static str {
        self.verdict.map_or("error", Verdict::as_str)
    }

    /// How bad the outcome is: 4 touched an obstacle, 3 lost confinement or could not run,
    /// 2 missed the deadline, 1 otherwise not certified, 0 certified.
    pub fn severity(&self) -> u8 {
        if self.collided {
            4
        } else if self.confinement_lost || self.verdict.is_none() {
            3
        } else if !self.reached {
            2
        } else if !self.success() {
            1
        } else {
            0
        }
    }
}

/// The classes that split a campaign; every episode is in exactly one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// No contact, proven between samples, on time, guarantee intact, admissible world.
    Certified,
    /// No contact and on time, but saturation, slack, a QP fallback or lost confinement
    /// voided the method's guarantee: not a success.
    CertifiedVoid,
    /// The sampled world broke one of the method's assumptions (whatever the run did).
    Inadmissible,
    /// A contact, or the target missed at `t_f`.
    Violated,
    /// Nothing seen to touch, but not proven.
    Inconclusive,
    /// The run could not be carried out.
    Error,
}

impl Outcome {
    /// The name used in tables (`certified-void`).
    pub fn as_str(self) -> &'static str {
        match self {
            Outcome::Certified => "certified",
            Outcome::CertifiedVoid => "certified-void",
            Outcome::Inadmissible => "inadmissible",
            Outcome::Violated => "violated",
            Outcome::Inconclusive => "inconclusive",
            Outcome::Error => "error",
        }
    }
}

/// Worse first: higher severity, then smaller clearance, then lower index.
pub fn worse(a: &Row, b: &Row) -> Ordering {
    let c = |r: &Row| r.clearance.filter(|x| !x.is_nan()).unwrap_or(f64::INFINITY);
    b.severity()
        .cmp(&a.severity())
        .then(c(a).total_cmp(&c(b)))
        .then(a.episode.cmp(&b.episode))
}

/// A proportion with its Wilson 95% interval.
#[derive(Clone, Debug, Serialize, PartialEq)]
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
    fn new(count: u64, of: u64) -> Rate {
        if of == 0 {
            return Rate {
                count,
                of,
                rate: None,
                wilson95: None,
            };
        }
        let (n, p) = (of as f64, count as f64 / of as f64);
        let z2 = Z95 * Z95;
        let center = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
        let half = Z95 / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
        Rate {
            count,
            of,
            rate: Some(p),
            wilson95: Some([(center - half).max(0.0), (center + half).min(1.0)]),
        }
    }
}

/// The campaign split by [`Outcome`]: the six counts add up to the episodes.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct Split {
    pub certified: u64,
    pub certified_void: u64,
    pub inadmissible: u64,
    pub violated: u64,
    pub inconclusive: u64,
    pub error: u64,
}

/// Episode counts by verdict and by flag (an episode can be in several).
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct Counts {
    /// Certified with the guarantee intact in an admissible world (the successes).
    pub certified: u64,
    /// The judge's verdict was `certified` (geometry alone, whatever the guarantee).
    pub verdict_certified: u64,
    pub violated: u64,
    pub inconclusive: u64,
    /// The method's guarantee was void (saturation, slack, QP fallback, lost confinement,
    /// broken assumption).
    pub guarantee_void: u64,
    /// Touched an obstacle (a sampled contact).
    pub collided: u64,
    /// Not in the target at `t_f`.
    pub missed_deadline: u64,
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
    pub min: Option<f64>,
    pub p1: Option<f64>,
    pub p5: Option<f64>,
    pub p50: Option<f64>,
}

/// A largest value and where.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Extreme {
    pub value: Option<f64>,
    pub episode: Option<u64>,
}

/// One of the worst episodes, with the command that replays it.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Worst {
    pub episode: u64,
    pub seed: u64,
    pub verdict: String,
    /// Its class in the campaign's split.
    pub outcome: Outcome,
    pub reached: bool,
    pub collided: bool,
    pub confinement_lost: bool,
    pub inadmissible: bool,
    pub min_clearance: Option<f64>,
    pub max_xi1: f64,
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
    pub counts: Counts,
    pub min_clearance: Quantiles,
    pub max_xi1: Extreme,
    pub max_xi2: Extreme,
    /// The [`WORST`] worst episodes, worst first ([`worse`]).
    pub worst: Vec<Worst>,
}

fn percentile(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let rank = ((p / 100.0) * sorted.len() as f64).ceil() as usize;
    Some(sorted[rank.clamp(1, sorted.len()) - 1])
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
            p1: percentile(&clear, 1.0),
            p5: percentile(&clear, 5.0),
            p50: percentile(&clear, 50.0),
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

    #[test]
    fn nearest_rank_percentiles() {
        let v: Vec<f64> = (1..=200).map(f64::from).collect();
        assert_eq!(percentile(&v, 1.0), Some(2.0));
        assert_eq!(percentile(&v, 50.0), Some(100.0));
        assert_eq!(percentile(&[3.0], 5.0), Some(3.0));
    }
}
