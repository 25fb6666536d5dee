//! [`Testbed`]: your own controller on a world, with the judge, outputs and seeding of the CLI.
//!
//! Implement [`Controller`](crate::control::Controller), wrap a constructor in a
//! [`ControllerFactory`], and the testbed runs, certifies, compares, stresses and falsifies it
//! exactly as `vcz run`, `certify`, `compare`, `stress` and `falsify` do the built-in
//! controllers: the same plant, the same [`Observation`](crate::control::Observation) (time,
//! measured position, velocity and turn rate, one grown bounding ball per obstacle; never the
//! plant, its parameters, the true shapes or the disturbance), the same judge, the same
//! `summary.json`, `episodes.jsonl` and `campaign.json`, and the same seeds, so episode `i` of
//! your campaign meets the very world and gusts episode `i` of VCZ-CBF's does.
//!
//! A user's controller carries no guarantee of the method (its summaries say `guarantee:
//! none`), so it is judged on the geometry alone: [`check_judged`].
//!
//! ```no_run
//! use vcz::control::{Action, Controller, Observation};
//! use vcz::testbed::{Testbed, check_judged};
//! use vcz::ControllerFactory;
//!
//! struct StandStill;
//! impl Controller for StandStill {
//!     fn act(&mut self, obs: &Observation) -> Action {
//!         Action { zone_center: obs.position, ..Action::default() }
//!     }
//! }
//! let still = ControllerFactory::new("stand-still", |_| Ok(Box::new(StandStill)));
//! let bed = Testbed::load("worlds/paper.toml", still).unwrap();
//! let summary = bed.certify().unwrap();
//! assert!(check_judged(&summary).is_err(), "standing still never reaches the target");
//! ```

use crate::Verdict;
use crate::app::{self, AppError, CompareRow};
use crate::report::summary::Summary;
use crate::report::trace::Trace;
use crate::sim::{self, ControllerFactory, Limits, RunOptions, RunResult, SimError};
use crate::stress::sample::Outcome;
use crate::stress::{StressError, Subject, campaign, falsify, folder::Start};
use crate::world::World;
use crate::world::bodies::Fleet;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// One world (one body or several) and one user's controller: the stable entry point for
/// library users. In a world of several bodies the factory builds one controller per body
/// (it gets that body's world); each sees the others' published zones in
/// [`Observation::peers`](crate::control::Observation::peers), and what it publishes is its
/// [`Action`](crate::control::Action)'s `zone_center` and `zone_velocity`.
#[derive(Clone, Debug)]
pub struct Testbed {
    subject: Subject,
    factory: ControllerFactory,
    limits: Limits,
    world_file: String,
}

/// Never raised: a library campaign runs to its end (the CLI wires Ctrl-C instead).
static NEVER: AtomicBool = AtomicBool::new(false);

impl Testbed {
    /// A testbed on a one-body world already in memory (built in code or loaded), driven by
    /// `factory`.
    pub fn new(world: World, factory: ControllerFactory) -> Testbed {
        Testbed::of(Fleet::of_one(world), factory)
    }

    /// A testbed on any loaded world (one body or several), driven by `factory`.
    pub fn of(fleet: Fleet, factory: ControllerFactory) -> Testbed {
        let world_file = fleet.source.display().to_string();
        Testbed {
            subject: Subject::of(fleet),
            factory,
            limits: Limits::default(),
            world_file,
        }
    }

    /// Loads the world file at `path` (one body or several), refusing it if it breaks the
    /// method's premises (as `vcz run` does); `factory` builds each body's controller for
    /// each run.
    pub fn load(path: impl AsRef<Path>, factory: ControllerFactory) -> Result<Testbed, AppError> {
        Ok(Testbed::of(app::load(path.as_ref(), false)?, factory))
    }

    /// The same testbed under other limits (the CLI's `--max-steps`).
    pub fn with_limits(mut self, limits: Limits) -> Testbed {
        self.limits = limits;
        self
    }

    /// The (first) body's world: its name, seed, time and obstacles are the run's.
    pub fn world(&self) -> &World {
        self.subject.first()
    }

    /// Every body's world.
    pub fn worlds(&self) -> &[World] {
        self.subject.worlds()
    }

    /// The world as the stress tools see it.
    pub fn subject(&self) -> &Subject {
        &self.subject
    }

    /// The controller's factory.
    pub fn factory(&self) -> &ControllerFactory {
        &self.factory
    }

    /// The options every run of this testbed uses: its limits and its controller.
    pub fn options(&self, record_trace: bool, seed: Option<u64>) -> RunOptions {
        RunOptions {
            record_trace,
            seed,
            limits: self.limits,
            factory: Some(self.factory.clone()),
            ..RunOptions::default()
        }
    }

    /// The world as one loaded file.
    fn fleet(&self) -> Fleet {
        match &self.subject {
            Subject::One(w) => Fleet::of_one(w.as_ref().clone()),
            Subject::Many(f) => f.as_ref().clone(),
        }
    }

    /// One run with its trace (`vcz run`); `seed` overrides the world's.
    pub fn run(&self, seed: Option<u64>) -> Result<RunResult, SimError> {
        let options = self.options(true, seed);
        let mut trace = Trace::new(0, 0, 0);
        let summary = sim::run_fleet(&self.fleet(), &options, Some(&mut trace))?;
        Ok(RunResult {
            summary,
            trace: Some(trace),
        })
    }

    /// Writes `result` into `dir` as `vcz run` does (`trace.csv`, `summary.json`,
    /// `world.toml`, `manifest.json`), so `vcz plot DIR` and `vcz replay DIR` read it.
    pub fn write(&self, dir: &Path, result: &mut RunResult) -> Result<(), AppError> {
        let bytes = match app::world_bytes(self.world()) {
            Ok(b) => b,
            // A world built in code has no file: its TOML form stands for it.
            Err(e) => match &self.subject {
                Subject::One(w) => toml::to_string(w.as_ref()).map_err(|_| e)?.into_bytes(),
                Subject::Many(f) => f.to_toml().map_err(|_| e)?.into_bytes(),
            },
        };
        let options = self.options(result.trace.is_some(), Some(result.summary.seed));
        let id = app::run_id(&bytes, result.summary.seed, app::Origin::Run, &options);
        app::write_results(dir, &bytes, result, &id, &[])
    }

    /// Runs without a trace and returns the judge's summary (one row of `vcz certify`); pass
    /// it to [`check_judged`].
    pub fn certify(&self) -> Result<Summary, SimError> {
        sim::run_fleet(&self.fleet(), &self.options(false, None), None)
    }

    /// `vcz compare` with this controller added: its row first, then `vcz`, `cbf-model` and
    /// `nominal`, all on the same world and seed; [`app::compare_table`] prints them.
    pub fn compare(&self) -> Result<Vec<CompareRow>, AppError> {
        let mine = self.certify().map_err(|source| AppError::Sim {
            path: self.world().source.clone(),
            source,
        })?;
        let mut rows = vec![CompareRow {
            controller: self.factory.name().to_string(),
            summary: mine,
        }];
        rows.extend(app::compare_fleet(&self.fleet(), self.limits)?);
        Ok(rows)
    }

    /// Campaign options for `runs` episodes of seed `seed` into `out` (replacing what is
    /// there), on all cores; change any field before [`Testbed::stress`].
    pub fn campaign(&self, runs: u64, seed: u64, out: impl Into<PathBuf>) -> campaign::Options {
        campaign::Options {
            runs,
            seed,
            jobs: None,
            shard: None,
            out: out.into(),
            progress: false,
            keep_traces: false,
            world_file: self.world_file.clone(),
            unchecked: false,
            limits: self.limits,
            start: Start::Force,
            controller: Some(self.factory.clone()),
        }
    }

    /// `vcz stress` with this controller: the world's `[stress]` ranges, the same episodes,
    /// `episodes.jsonl` and `campaign.json` (which names the controller).
    pub fn stress(&self, opts: &campaign::Options) -> Result<campaign::Report, StressError> {
        let mut opts = opts.clone();
        opts.controller = Some(self.factory.clone());
        campaign::run_subject(&self.subject, &opts, &NEVER)
    }

    /// Search options for `budget` evaluations per method of seed `seed` into `out`.
    pub fn search(&self, budget: u64, seed: u64, out: impl Into<PathBuf>) -> falsify::Options {
        falsify::Options {
            budget,
            seed,
            jobs: None,
            out: out.into(),
            progress: false,
            world_file: self.world_file.clone(),
            unchecked: false,
            population: None,
            admissible_only: false,
            limits: self.limits,
            controller: Some(self.factory.clone()),
        }
    }

    /// `vcz falsify` with this controller: CEM against random search over the ranges.
    pub fn falsify(&self, opts: &falsify::Options) -> Result<falsify::Report, StressError> {
        let mut opts = opts.clone();
        opts.controller = Some(self.factory.clone());
        falsify::run_subject(&self.subject, &opts, &NEVER)
    }

    /// This testbed's controller scored on a benchmark suite (`vcz suite run` for a user's
    /// controller): every selected ID's campaign into `out/<id>/` and the score card there.
    /// The testbed's own world plays no part; its factory and the suite's worlds do.
    pub fn suite(
        &self,
        suite: &crate::suite::Suite,
        out: impl Into<PathBuf>,
        quick: bool,
    ) -> Result<crate::suite::Card, crate::suite::SuiteError> {
        let opts = crate::suite::RunOptions {
            out: out.into(),
            controller: crate::suite::SuiteController::Factory(self.factory.clone()),
            jobs: None,
            shard: None,
            quick,
            progress: false,
        };
        crate::suite::run(suite, &opts, &NEVER)
    }

    /// Episode `i` of the campaign of seed `seed`, with its trace: what `vcz run --episode`
    /// replays for a built-in controller. `None` if the world has no `[stress]` table.
    pub fn episode(&self, seed: u64, i: u64) -> Option<Outcome> {
        let mut trace = Trace::new(0, 0, 0);
        let options = self.options(true, None);
        let mut o = self
            .subject
            .run_episode_into(seed, i, Some(&mut trace), &options)?;
        if let Ok(r) = o.result.as_mut() {
            r.trace = Some(trace);
        }
        Some(o)
    }
}

/// `Ok` when the judge certified the run on the geometry alone (no contact, proven between
/// samples, target reached on time), the plant did not fail, and no promise the controller
/// made was broken (`guarantee` not `void`). Otherwise every reason, in words, with the notes.
///
/// This is [`crate::check_certified`] without the method's own guarantee, which a user's
/// controller does not carry.
pub fn check_judged(summary: &Summary) -> Result<(), String> {
    let mut why = summary.why_not_judged();
    if summary.verdict != Verdict::Certified
        && let Some(v) = &summary.certificate.first_violation
    {
        why.insert(
            1,
            format!(
                "first violation: obstacle #{} at t = {:.4}, depth {:.3e}",
                v.obstacle, v.time, v.depth
            ),
        );
    }
    let run = format!("world {} ({})", summary.world, summary.controller);
    crate::not_certified(&run, why, summary)
}

/// Every `*.toml` in `dir`, sorted: the worlds of a folder, for [`Testbed`]s over each.
pub fn worlds_in(dir: impl AsRef<Path>) -> Result<Vec<PathBuf>, StressError> {
    let dir = dir.as_ref();
    let io = |source| StressError::Io {
        path: dir.to_path_buf(),
        source,
    };
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let p = entry.map_err(io)?.path();
        if p.extension().is_some_and(|e| e == "toml") {
            out.push(p);
        }
    }
    out.sort();
    Ok(out)
}
