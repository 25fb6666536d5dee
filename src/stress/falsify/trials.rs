//! `vcz falsify --trials N`: the ARCH-COMP falsification protocol. Each method (random
//! search, CEM, CMA-ES) runs `N` independent trials of at most `budget` simulations, each
//! minimising a requirement's robustness ([`Objective`]) and stopping at its first
//! falsification (robustness `<= 0`); the report gives per method the falsification rate,
//! the mean and median simulations to the first falsification (over the trials that
//! falsified), the best robustness, and each counterexample's replay command.
//!
//! Trial `t` is campaign seed `S + t` (wrapping): evaluation `k` of any method runs with that
//! campaign's run seed of episode `k`, and random search's evaluation `k` *is* its episode `k`
//! (trial 0 at seed `S` is today's single search). Every method is deterministic per
//! `(S, t)`: its points come from its own ChaCha8 stream, a generation is evaluated in
//! parallel and read back in index order, so `--jobs` changes the time, never a number.

mod methods;
mod report;

use methods::{Bench, Log, Point, cem, cmaes, random};

use super::cmaes::Bounds;
use super::objective::Objective;
use super::{Options, write_pinned};
use crate::stress::campaign::pool;
use crate::stress::subject::Subject;
use crate::stress::{Campaign, StressError, eval_command, sample};
use rayon::prelude::*;
use serde::Serialize;
use std::sync::atomic::{AtomicBool, Ordering};

/// The most trials `--trials` may ask for.
pub const MAX_TRIALS: u64 = 1000;

/// A search method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Plain random search: evaluation `k` is campaign episode `k`.
    Random,
    /// The cross-entropy method (generation 0 is random search's first episodes).
    Cem,
    /// CMA-ES ([`super::cmaes`]).
    Cmaes,
}

impl Method {
    /// Its name on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Method::Random => "random",
            Method::Cem => "cem",
            Method::Cmaes => "cmaes",
        }
    }

    /// `random,cem,cmaes` as a list, or why not.
    pub fn list(text: &str) -> Result<Vec<Method>, StressError> {
        let mut out = Vec::new();
        for word in text.split(',').map(str::trim) {
            let m = match word {
                "random" => Method::Random,
                "cem" => Method::Cem,
                "cmaes" | "cma-es" => Method::Cmaes,
                other => {
                    return Err(StressError::Usage(format!(
                        "--methods: unknown method `{other}` (known: random, cem, cmaes)"
                    )));
                }
            };
            if out.contains(&m) {
                return Err(StressError::Usage(format!(
                    "--methods names `{word}` twice"
                )));
            }
            out.push(m);
        }
        Ok(out)
    }
}

/// What a trials run asks for beyond [`Options`].
#[derive(Clone, Debug)]
pub struct TrialOptions {
    /// Trials per method, `1..=MAX_TRIALS`.
    pub trials: u64,
    /// The methods, in report order.
    pub methods: Vec<Method>,
    /// What is minimised.
    pub objective: Objective,
    /// How CMA-ES runs ([`CmaesPlan::DEFAULT`] on the command line).
    pub cmaes: CmaesPlan,
}

/// CMA-ES's settings in a trial: a space-filling start, then CMA-ES from its best point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CmaesPlan {
    /// First step size in the unit cube.
    pub sigma: f64,
    /// Samples a generation (`None`: its default `4 + floor(3 ln n)`).
    pub lambda: Option<usize>,
    /// Points of the Latin hypercube evaluated first (0: start at the cube's centre).
    pub design: usize,
    /// How a sample outside the cube is brought into it.
    pub bounds: Bounds,
}

impl CmaesPlan {
    /// What `vcz falsify --trials` runs: 10 Latin-hypercube points, then CMA-ES with 4
    /// samples a generation and step 0.3 from the best, its samples clamped onto the cube.
    /// Chosen at campaign seed 1000 (trials 1000..1029), never at the report's seed 0
    /// (README, "Falsification the ARCH-COMP way").
    pub const DEFAULT: CmaesPlan = CmaesPlan {
        sigma: CMAES_SIGMA,
        lambda: CMAES_LAMBDA,
        design: CMAES_DESIGN,
        bounds: Bounds::Clamp,
    };
}

/// CMA-ES's first step size from its start.
pub const CMAES_SIGMA: f64 = 0.3;

/// CMA-ES's samples a generation on the command line: 4 (the tutorial asks only lambda >= 2).
pub const CMAES_LAMBDA: Option<usize> = Some(4);

/// Latin-hypercube points CMA-ES evaluates before its first generation.
pub const CMAES_DESIGN: usize = 10;

/// CMA-ES restarts once its step is below this.
pub const CMAES_RESTART: f64 = 0.01;

/// One trial of one method.
#[derive(Clone, Debug, Serialize)]
pub struct Trial {
    /// The method.
    pub method: Method,
    /// Trial index `t`.
    pub trial: u64,
    /// Its campaign seed `S + t`.
    pub seed: u64,
    /// Simulations run (it stops at the first falsification).
    pub simulations: u64,
    /// Simulations up to and including the first falsification, if any.
    pub first_falsification: Option<u64>,
    /// The smallest robustness seen.
    pub best_robustness: f64,
    /// The evaluation index that gave it.
    pub best_eval: u64,
    /// Its drawn values, by parameter.
    pub best_params: serde_json::Map<String, serde_json::Value>,
    /// The command that replays the counterexample (falsified trials only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub command: Option<String>,
    /// `(simulations, best robustness so far)` each time it improved.
    pub progress: Vec<(u64, f64)>,
}

/// One method over all trials.
#[derive(Clone, Debug, Serialize)]
pub struct MethodSummary {
    /// The method.
    pub method: Method,
    /// Trials run.
    pub trials: u64,
    /// Trials that falsified.
    pub falsified: u64,
    /// `falsified / trials`.
    pub rate: f64,
    /// Mean simulations to the first falsification, over the falsified trials.
    pub mean_simulations: Option<f64>,
    /// Median of the same.
    pub median_simulations: Option<f64>,
    /// Median over every trial, one that never falsified counted as more than the budget
    /// (`None` when that is the median: at least half the trials never falsified).
    pub median_simulations_all: Option<f64>,
    /// The smallest robustness any trial found.
    pub best_robustness: f64,
}

/// `trials.json`.
#[derive(Clone, Debug, Serialize)]
pub struct TrialsReport {
    /// What the campaign is (trial 0's seed).
    pub campaign: Campaign,
    /// The requirement whose robustness is minimised.
    pub requirement: String,
    /// Simulations per trial at most.
    pub budget: u64,
    /// Trials per method.
    pub trials: u64,
    /// Per method, in the order asked.
    pub methods: Vec<MethodSummary>,
    /// Every trial, method by method.
    pub runs: Vec<Trial>,
    /// Stopped by Ctrl-C before the end (the numbers cover what ran).
    pub interrupted: bool,
}

/// Runs one trial of `method` and summarises it (its counterexample's replay file written
/// under `out/counterexamples/` when the point is not a campaign episode).
fn trial(
    bench: &Bench,
    opts: &Options,
    topts: &TrialOptions,
    (method, t): (Method, u64),
    pop: usize,
) -> Result<Trial, StressError> {
    let seed = opts.seed.wrapping_add(t);
    let mut log = Log {
        points: Vec::new(),
        budget: opts.budget,
    };
    match method {
        Method::Random => random(bench, &mut log, seed),
        Method::Cem => cem(bench, &mut log, seed, pop),
        Method::Cmaes => cmaes(bench, &mut log, seed, &topts.cmaes),
    }
    // Keep everything up to the first falsification (a generation may run past it).
    if let Some(i) = log.points.iter().position(|p| p.rho <= 0.0) {
        log.points.truncate(i + 1);
    }
    let mut progress: Vec<(u64, f64)> = Vec::new();
    let mut best: Option<&Point> = None;
    for (i, p) in log.points.iter().enumerate() {
        if best.is_none_or(|b| p.rho < b.rho) {
            best = Some(p);
            progress.push((i as u64 + 1, p.rho));
        }
    }
    let first = log.points.iter().position(|p| p.rho <= 0.0);
    let (best_rho, best_eval, units) = best.map_or((f64::INFINITY, 0, Vec::new()), |p| {
        (p.rho, p.k, p.units.clone())
    });
    let values = sample::values(bench.spec, bench.params, &units);
    let names: Vec<(String, f64)> = bench
        .params
        .iter()
        .map(|p| p.name.clone())
        .zip(values.iter().copied())
        .collect();
    let command = match first {
        None => None,
        Some(_) => Some(counterexample(
            bench,
            opts,
            (method, t, seed),
            best_eval,
            &names,
        )?),
    };
    Ok(Trial {
        method,
        trial: t,
        seed,
        simulations: log.points.len() as u64,
        first_falsification: first.map(|i| i as u64 + 1),
        best_robustness: best_rho,
        best_eval,
        best_params: names.into_iter().map(|(k, v)| (k, v.into())).collect(),
        command,
        progress,
    })
}

/// The replay command of trial `t`'s counterexample (evaluation `best_eval`): a random
/// search's point is campaign episode `best_eval`; a CEM or CMA-ES point is pinned first in
/// `counterexamples/METHOD-trial-T.toml`.
fn counterexample(
    bench: &Bench,
    opts: &Options,
    (method, t, seed): (Method, u64, u64),
    best_eval: u64,
    names: &[(String, f64)],
) -> Result<String, StressError> {
    if method == Method::Random {
        return Ok(eval_command(
            &opts.world_file,
            seed,
            best_eval,
            opts.unchecked,
        ));
    }
    let file = opts
        .out
        .join("counterexamples")
        .join(format!("{}-trial-{t}.toml", method.name()));
    if let Some(dir) = file.parent() {
        std::fs::create_dir_all(dir).map_err(|source| StressError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
    }
    write_pinned(bench.subject.first(), names, &file)?;
    Ok(eval_command(
        &file.display().to_string(),
        seed,
        best_eval,
        opts.unchecked,
    ))
}

/// Runs every method's trials and writes `trials.json`, `trials.md` and the figure
/// `trials.svg`/`.png` into `opts.out`.
pub fn run(
    subject: &Subject,
    opts: &Options,
    topts: &TrialOptions,
    stop: &AtomicBool,
) -> Result<TrialsReport, StressError> {
    let spec = subject.require_spec()?;
    let (budget, pop) = super::sizes(opts)?;
    if !(1..=MAX_TRIALS).contains(&topts.trials) {
        return Err(StressError::Usage(format!(
            "--trials {} is outside 1..={MAX_TRIALS}",
            topts.trials
        )));
    }
    if topts.methods.is_empty() {
        return Err(StressError::Usage("--methods names no method".into()));
    }
    subject.preflight(opts.limits)?;
    let params = subject.parameters();
    if params.is_empty() {
        return Err(StressError::Usage(
            "the [stress] table draws no parameter: there is nothing to search".into(),
        ));
    }
    let mut campaign = subject.identity(&opts.world_file, opts.seed, budget, opts.unchecked);
    campaign.controller = opts.controller.as_ref().map(|f| f.name().to_string());
    std::fs::create_dir_all(&opts.out).map_err(|source| StressError::Io {
        path: opts.out.clone(),
        source,
    })?;
    let _lock = crate::report::lock::FolderLock::acquire(&opts.out)?;
    let base = crate::sim::RunOptions {
        limits: opts.limits,
        factory: opts.controller.clone(),
        ..crate::sim::RunOptions::default()
    };
    let bench = Bench {
        subject,
        params: &params,
        spec,
        objective: &topts.objective,
        base: &base,
        stop,
    };
    let jobs = pool(opts.jobs)?;
    let cases: Vec<(Method, u64)> = topts
        .methods
        .iter()
        .flat_map(|&m| (0..topts.trials).map(move |t| (m, t)))
        .collect();
    let runs: Vec<Trial> = jobs.install(|| {
        cases
            .into_par_iter()
            .map(|case| trial(&bench, opts, topts, case, pop))
            .collect::<Result<Vec<_>, _>>()
    })?;
    let report = TrialsReport {
        campaign,
        requirement: topts.objective.name().to_string(),
        budget,
        trials: topts.trials,
        methods: topts
            .methods
            .iter()
            .map(|&m| report::summarise(m, &runs))
            .collect(),
        runs,
        interrupted: stop.load(Ordering::SeqCst),
    };
    let json = serde_json::to_string_pretty(&report).unwrap_or_default();
    crate::report::write_atomic(&opts.out.join("trials.json"), json.as_bytes())?;
    crate::report::write_atomic(&opts.out.join("trials.md"), report.to_markdown().as_bytes())?;
    crate::report::plot::render(&opts.out, &super::figure::Trials(&report))?;
    Ok(report)
}
