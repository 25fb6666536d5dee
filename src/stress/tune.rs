//! `vcz tune`: search the confinement gains for the largest certified fraction of a campaign.
//!
//! Every candidate is scored on the same episodes (the tuning seed's `0..runs`: common random
//! numbers, so two candidates differ by their gains alone), as the fraction of admissible
//! episodes that are certified with the guarantee intact. The search is the cross-entropy
//! method in log-gain space (as in [`super::falsify`], here maximising). The winner and the
//! original are then evaluated on a different seed, so the rate printed is not fitted to its
//! own test.
//!
//! Candidates are ranked by [`Score::rank`]: the certified fraction, then at an equal fraction
//! the worst `1 - max(xi1, xi2)` and then the smallest clearance over the certified episodes.
//! Before, the first candidate to reach the top fraction won, so two worlds tuned from the same
//! seed got the same gain multipliers; [`Report::tied`] says how many shared the winner's
//! fraction.

use super::StressError;
use super::stats::Rate;
use super::subject::Subject;
use crate::sim::Limits;
use crate::world::values::Num;
use crate::world::{PlantSpec, World};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

mod edit;
mod score;

pub use edit::with_gains_text;

use score::Outcome;
pub use score::Score;

/// How to tune.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// Candidates scored, the original included (at least 1).
    pub budget: usize,
    /// Episodes per candidate on the tuning seed.
    pub runs: u64,
    /// The tuning seed.
    pub seed: u64,
    /// The evaluation seed (must differ from `seed`).
    pub eval_seed: u64,
    /// Episodes of each evaluation.
    pub eval_runs: u64,
    /// Per-episode limits.
    pub limits: Limits,
}

/// The gains the search moves: the cascade's five, or the first-order law's one.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Gains {
    /// Names, in the world file's terms.
    pub names: Vec<&'static str>,
    /// Values, in order.
    pub values: Vec<f64>,
}

/// What `vcz tune` found.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Report {
    /// The original gains.
    pub original: Gains,
    /// The best gains found.
    pub tuned: Gains,
    /// The original's score on the tuning seed.
    pub original_tuning: Score,
    /// The winner's score on the tuning seed.
    pub tuned_tuning: Score,
    /// Candidates (the original included) that certified the winner's fraction: more than
    /// one means the margins chose.
    pub tied: usize,
    /// The original's rate on the evaluation seed.
    pub before: Rate,
    /// The winner's rate on the evaluation seed.
    pub after: Rate,
    /// Candidates scored.
    pub candidates: usize,
    /// Episodes run in all (search and both evaluations).
    pub episodes: u64,
    /// Stopped by Ctrl-C before the budget was spent.
    pub interrupted: bool,
    /// The tuned world (every body's gains replaced).
    #[serde(skip)]
    pub world: Subject,
}

/// Each gain's search range (log-uniform): wide, but inside the world file's ranges.
fn range(name: &str) -> (f64, f64) {
    match name {
        "k1" => (0.3, 10.0),
        "k2" => (2.0, 200.0),
        "rho0" => (0.3, 5.0),
        "rho_inf" => (0.05, 2.0),
        "decay" => (0.1, 5.0),
        _ => (0.1, 100.0),
    }
}

/// The gains a world states.
pub fn gains_of(world: &World) -> Result<Gains, StressError> {
    let c = &world.controller;
    match (&world.plant, &c.cascade, c.gain) {
        (PlantSpec::Rigid(_), Some(cas), _) => Ok(Gains {
            names: vec!["k1", "k2", "rho0", "rho_inf", "decay"],
            values: vec![cas.k1.0, cas.k2.0, cas.rho0.0, cas.rho_inf.0, cas.decay.0],
        }),
        (PlantSpec::Ode(_), _, Some(k)) => Ok(Gains {
            names: vec!["gain"],
            values: vec![k.0],
        }),
        _ => Err(StressError::Usage(
            "the world states no confinement gains to tune".into(),
        )),
    }
}

/// `world` with `gains` in place of its own; `None` when they break a rule of the world file
/// (e.g. `rho_inf > rho0`).
pub fn with_gains(world: &World, gains: &Gains) -> Option<World> {
    let mut w = world.clone();
    let v = &gains.values;
    match (&mut w.controller.cascade, v.as_slice()) {
        (Some(cas), [k1, k2, rho0, rho_inf, decay]) => {
            if rho_inf > rho0 {
                return None;
            }
            cas.k1 = Num(*k1);
            cas.k2 = Num(*k2);
            cas.rho0 = Num(*rho0);
            cas.rho_inf = Num(*rho_inf);
            cas.decay = Num(*decay);
        }
        (None, [k]) => {
            let sign = w.controller.gain.map_or(1.0, |g| g.0.signum());
            w.controller.gain = Some(Num(sign * k.abs()));
        }
        _ => return None,
    }
    Some(w)
}

/// The certified fraction (guarantee intact) over the admissible episodes `0..runs` of
/// `world`'s campaign at `seed`, with the margins of the certified ones; a world without
/// `[stress]` is run as written, seeded per episode.
pub fn score(world: &World, seed: u64, runs: u64, limits: Limits, stop: &AtomicBool) -> Score {
    score_subject(
        &Subject::One(Box::new(world.clone())),
        seed,
        runs,
        limits,
        stop,
    )
}

/// [`score`] on any world file: a world of several bodies counts an episode certified only
/// when the whole run is ([`crate::Summary::certified`]).
pub fn score_subject(
    subject: &Subject,
    seed: u64,
    runs: u64,
    limits: Limits,
    stop: &AtomicBool,
) -> Score {
    let base = crate::sim::RunOptions {
        limits,
        ..crate::sim::RunOptions::default()
    };
    let outcome = |r: &crate::sim::RunResult| Outcome {
        ok: r.summary.certified(),
        xi: r.summary.max_zone_error.max(r.summary.max_velocity_error),
        clearance: r.summary.min_clearance,
    };
    let failed = Outcome {
        ok: false,
        xi: f64::NAN,
        clearance: f64::NAN,
    };
    let outcomes: Vec<Option<Outcome>> = (0..runs)
        .into_par_iter()
        .map(|i| {
            if stop.load(Ordering::Relaxed) {
                return None;
            }
            let run_seed = super::sample::run_seed(seed, i);
            let o = match subject.spec() {
                Some(_) => subject.run_episode_into(seed, i, None, &base)?,
                None => {
                    let r = subject.run_plain(run_seed, &base);
                    return Some(r.as_ref().map_or(failed, outcome));
                }
            };
            if !o.inadmissible.is_empty() {
                return None;
            }
            Some(o.result.as_ref().map_or(failed, outcome))
        })
        .collect();
    let admissible: Vec<Outcome> = outcomes.into_iter().flatten().collect();
    Score::of(&admissible)
}

/// The gains every body of `subject` states: one set, tuned for all of them (bodies that
/// state different gains are refused: one search cannot move several sets at once).
pub fn subject_gains(subject: &Subject) -> Result<Gains, StressError> {
    let worlds = subject.worlds();
    let first = gains_of(&worlds[0])?;
    for (i, w) in worlds.iter().enumerate().skip(1) {
        if gains_of(w)? != first {
            return Err(StressError::Usage(format!(
                "body {i} states other confinement gains than body 0: `vcz tune` tunes one \
                 set for every body (state body 0's in each body, or tune the bodies \
                 apart)"
            )));
        }
    }
    Ok(first)
}

/// `subject` with `gains` in every body ([`with_gains`]).
pub fn subject_with_gains(subject: &Subject, gains: &Gains) -> Option<Subject> {
    match subject {
        Subject::One(w) => with_gains(w, gains).map(|w| Subject::One(Box::new(w))),
        Subject::Many(f) => {
            let mut f = f.clone();
            for w in &mut f.bodies {
                *w = with_gains(w, gains)?;
            }
            Some(Subject::Many(f))
        }
    }
}

fn sample(rng: &mut ChaCha8Rng, mean: &[f64], sd: &[f64], names: &[&'static str]) -> Gains {
    let values = names
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let (lo, hi) = range(n);
            let z: f64 = rand_distr::Distribution::sample(&rand_distr::StandardNormal, rng);
            (mean[i] + sd[i] * z).clamp(lo.ln(), hi.ln()).exp()
        })
        .collect();
    Gains {
        names: names.to_vec(),
        values,
    }
}

/// The cross-entropy update: the sampling law refitted to the best quarter of a generation
/// of `n` (in log space), keeping some spread.
fn refit(generation: &mut [(Gains, Score)], n: usize, (mean, sd): (&mut [f64], &mut [f64])) {
    generation.sort_by(|a, b| b.1.rank(&a.1));
    let elite: Vec<&Gains> = generation
        .iter()
        .take((n / 4).max(1))
        .map(|e| &e.0)
        .collect();
    if elite.is_empty() {
        return;
    }
    for i in 0..mean.len() {
        let logs: Vec<f64> = elite.iter().map(|g| g.values[i].ln()).collect();
        let m = logs.iter().sum::<f64>() / logs.len() as f64;
        let var = logs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / logs.len() as f64;
        mean[i] = m;
        sd[i] = var.sqrt().max(0.1);
    }
}

/// Runs the search and both evaluations.
pub fn tune(world: &World, opts: &Options, stop: &AtomicBool) -> Result<Report, StressError> {
    tune_subject(&Subject::One(Box::new(world.clone())), opts, stop)
}

/// [`tune`] on any world file: a world of several bodies tunes the one set of gains its
/// bodies share, scored on whole runs.
pub fn tune_subject(
    world: &Subject,
    opts: &Options,
    stop: &AtomicBool,
) -> Result<Report, StressError> {
    if opts.seed == opts.eval_seed {
        return Err(StressError::Usage(
            "the evaluation seed must differ from the tuning seed, or the rate is fitted to \
             its own test"
                .into(),
        ));
    }
    // A campaign every episode of which the limits refuse would "tune" by running nothing.
    world.preflight(opts.limits)?;
    let original = subject_gains(world)?;
    let names = original.names.clone();
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed ^ 0x7475_6e65);
    let mut mean: Vec<f64> = original.values.iter().map(|v| v.abs().ln()).collect();
    let mut sd = vec![0.7; names.len()];
    let original_tuning = score_subject(world, opts.seed, opts.runs, opts.limits, stop);
    let mut best = (original.clone(), original_tuning.clone());
    let mut scores = vec![original_tuning.clone()];
    let mut scored = 1;
    let mut episodes = opts.runs;
    let population = 12.min(opts.budget.saturating_sub(1)).max(1);
    while scored < opts.budget && !stop.load(Ordering::Relaxed) {
        let n = population.min(opts.budget - scored);
        let mut generation: Vec<(Gains, Score)> = Vec::with_capacity(n);
        for _ in 0..n {
            let g = sample(&mut rng, &mean, &sd, &names);
            let Some(w) = subject_with_gains(world, &g) else {
                continue;
            };
            let r = score_subject(&w, opts.seed, opts.runs, opts.limits, stop);
            episodes += opts.runs;
            // Strictly better only: at a full tie the earlier candidate stays.
            if r.rank(&best.1).is_gt() {
                best = (g.clone(), r.clone());
            }
            scores.push(r.clone());
            generation.push((g, r));
        }
        scored += n;
        refit(&mut generation, n, (&mut mean, &mut sd));
        // Keep drawing near the best so far as well as the elite's mean.
        if rng.random_bool(0.5) {
            mean = best.0.values.iter().map(|v| v.ln()).collect();
        }
    }
    let interrupted = stop.load(Ordering::Relaxed);
    let tied = scores.iter().filter(|s| s.same_fraction(&best.1)).count();
    let tuned_world = subject_with_gains(world, &best.0).unwrap_or_else(|| world.clone());
    let before = score_subject(world, opts.eval_seed, opts.eval_runs, opts.limits, stop).rate;
    let after = score_subject(
        &tuned_world,
        opts.eval_seed,
        opts.eval_runs,
        opts.limits,
        stop,
    )
    .rate;
    episodes += 2 * opts.eval_runs;
    Ok(Report {
        original,
        tuned: best.0,
        original_tuning,
        tuned_tuning: best.1,
        tied,
        before,
        after,
        candidates: scored,
        episodes,
        interrupted,
        world: tuned_world,
    })
}
