//! `vcz stress`: a campaign's episodes in parallel, each line streamed to `episodes.jsonl`.
//!
//! Worker threads claim the shard's episodes by position (an atomic counter, so no work grows
//! with `--runs`), each builds its own controller (clarabel's solver is not `Send`), runs it
//! without a trace and sends its line to the calling thread, the only writer, which appends
//! whole lines. Only a small [`Row`](super::stats::Row) per episode stays in memory. A raised
//! stop flag (Ctrl-C, SIGTERM) starts no new episode; lines that arrive within [`GRACE`] are
//! kept, later ones are abandoned (their threads finish on their own and write nothing), and
//! the summary covers the lines written. `campaign.json` is written before the first line
//! (marked `interrupted`) and again at the end; [`super::folder`] resumes a folder or refuses
//! to mix two campaigns. The threads are `workers.rs`'s, the line format `line.rs`'s.

mod line;
mod workers;

pub use super::subject::Subject;
pub use line::{line, line_value, row};
use workers::{Work, drive};

use super::folder::{self, Start};
use super::sample;
use super::stats::{self, Stats};
use super::{Campaign, Shard, StressError};
use crate::report::write_atomic;
use crate::sim::Limits;
use crate::world::World;
use crate::world::stress::Parameter;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// How long a stopped campaign waits for its running episodes before it abandons them.
pub const GRACE: Duration = Duration::from_millis(500);

/// Held while a line is written, so that a forced exit (second Ctrl-C) never cuts one.
pub static WRITING: Mutex<()> = Mutex::new(());

/// How to run a campaign.
#[derive(Clone, Debug)]
pub struct Options {
    /// Episodes `0..runs` (before sharding).
    pub runs: u64,
    /// Campaign seed `S`.
    pub seed: u64,
    /// Worker threads (default: all cores).
    pub jobs: Option<usize>,
    /// Run only this shard.
    pub shard: Option<Shard>,
    /// Output folder.
    pub out: PathBuf,
    /// Show the progress bar (the caller decides: a terminal and not `--quiet`).
    pub progress: bool,
    /// Also write each episode's trace to `out/traces/episode-<i>.csv`.
    pub keep_traces: bool,
    /// The world file as the user named it (for replay commands).
    pub world_file: String,
    /// The base world skipped its assumption check.
    pub unchecked: bool,
    /// What each episode may cost; the campaign's worst case is checked before it starts.
    pub limits: Limits,
    /// What to do with a folder that already holds results.
    pub start: Start,
    /// A user's controller instead of VCZ-CBF (see [`crate::testbed::Testbed`]).
    pub controller: Option<crate::sim::ControllerFactory>,
}

/// `campaign.json`.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// What the campaign is.
    pub campaign: Campaign,
    /// The shard(s) covered: `None` for the whole campaign, else `K/N` (or several joined by `+`).
    pub shard: Option<String>,
    /// Episodes this run (or merge) was meant to cover.
    pub planned: u64,
    /// Episodes finished.
    pub finished: u64,
    /// Stopped early (Ctrl-C): the summary covers the finished episodes only.
    pub interrupted: bool,
    /// The numbers.
    pub stats: Stats,
    /// How it ran (not part of the result: jobs, time, rate; or the merged folders).
    pub run: serde_json::Value,
}

impl Report {
    /// Admissible episodes that were not certified.
    pub fn failures(&self) -> u64 {
        let r = &self.stats.admissible_success;
        r.of.saturating_sub(r.count)
    }

    /// The campaign's claim: some episode was within the method's premises, and every such
    /// episode was certified. A campaign whose every episode broke a premise (`--unchecked`)
    /// proved nothing, so its claim does not hold.
    pub fn holds(&self) -> bool {
        self.failures() == 0 && self.stats.admissible_success.of > 0
    }
}

/// The campaign identity of `world` under `opts`.
pub fn identity(
    world: &World,
    world_file: &str,
    seed: u64,
    runs: u64,
    unchecked: bool,
) -> Campaign {
    let spec = world.stress.clone().unwrap_or_default();
    Campaign {
        name: spec.name.clone().unwrap_or_else(|| world.name.clone()),
        world: world.name.clone(),
        world_file: world_file.to_string(),
        seed,
        runs,
        unchecked,
        parameters: spec.parameters(world).into_iter().map(|p| p.name).collect(),
        ranges: serde_json::to_value(&spec).unwrap_or(serde_json::Value::Null),
        world_hash: crate::report::set::hash_hex(&std::fs::read(&world.source).unwrap_or_default()),
        controller: None,
    }
}

/// Episodes of `0..runs` in `shard`.
pub fn planned(runs: u64, shard: Option<Shard>) -> u64 {
    match shard {
        None => runs,
        Some(s) => runs / s.count + u64::from(runs % s.count > s.index),
    }
}

/// A progress bar on stdout, or a hidden one.
pub fn progress_bar(len: u64, show: bool) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stdout());
    if let Ok(style) = ProgressStyle::with_template(
        "{elapsed_precise} [{bar:30}] {pos}/{len} done, {msg} failed, {per_sec}, ETA {eta}",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message("0");
    bar
}

/// The most episodes one campaign may plan (a small row of each stays in memory).
pub const MAX_RUNS: u64 = 10_000_000;

/// The most worker threads `--jobs` may ask for (each has a 32 MiB stack).
pub const MAX_JOBS: usize = 256;

fn check_jobs(jobs: Option<usize>) -> Result<(), StressError> {
    match jobs {
        Some(n) if !(1..=MAX_JOBS).contains(&n) => Err(StressError::Usage(format!(
            "--jobs {n} is outside 1..={MAX_JOBS}"
        ))),
        _ => Ok(()),
    }
}

/// A thread pool of `jobs` workers (all cores when `None`); `jobs` must be in `1..=MAX_JOBS`.
pub fn pool(jobs: Option<usize>) -> Result<rayon::ThreadPool, StressError> {
    check_jobs(jobs)?;
    // Generous: a world is a large value, copied and parsed through deep serde frames (it
    // once held exmex's ~20 KB `FlatEx` inline), more than rayon's default 2 MiB stack.
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .stack_size(32 << 20)
        .build()
        .map_err(|e| {
            let n = jobs.map_or("all-core".to_string(), |n| n.to_string());
            StressError::Usage(format!("cannot start {n} worker threads: {e}"))
        })
}

/// Refuses a campaign of `world` whose worst episode would pass `limits`.
pub fn preflight(world: &World, limits: Limits) -> Result<(), StressError> {
    sample::preflight(world, limits).map_err(|source| StressError::Limit {
        path: world.source.clone(),
        source,
    })
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> StressError + '_ {
    move |source| StressError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Runs the campaign of `world` (which must have a `[stress]` table); `stop` ends it early.
/// After a stop, threads still running an abandoned episode finish it and write nothing.
pub fn run(world: &World, opts: &Options, stop: &AtomicBool) -> Result<Report, StressError> {
    run_subject(&Subject::One(Box::new(world.clone())), opts, stop)
}

/// [`run`] on a world of several bodies (its `[stress]` drawn per body): the same folder,
/// lines and summary as one body's.
pub fn run_fleet(
    fleet: &crate::world::bodies::Fleet,
    opts: &Options,
    stop: &AtomicBool,
) -> Result<Report, StressError> {
    run_subject(&Subject::Many(Box::new(fleet.clone())), opts, stop)
}

/// [`run`] on any world file.
pub fn run_subject(
    subject: &Subject,
    opts: &Options,
    stop: &AtomicBool,
) -> Result<Report, StressError> {
    subject.require_spec()?;
    check_runs(opts.runs)?;
    subject.preflight(opts.limits)?;
    let mut campaign = subject.identity(&opts.world_file, opts.seed, opts.runs, opts.unchecked);
    campaign.controller = opts.controller.as_ref().map(|f| f.name().to_string());
    let params = subject.parameters();
    run_loop(subject.clone(), campaign, params, opts, stop)
}

pub(super) fn check_runs(runs: u64) -> Result<(), StressError> {
    if !(1..=MAX_RUNS).contains(&runs) {
        return Err(StressError::Usage(format!(
            "{runs} episodes (--runs or stress.runs) is outside 1..={MAX_RUNS}"
        )));
    }
    Ok(())
}

/// The campaign loop, whatever runs an episode.
fn run_loop(
    subject: Subject,
    campaign: Campaign,
    params: Vec<Parameter>,
    opts: &Options,
    stop: &AtomicBool,
) -> Result<Report, StressError> {
    check_jobs(opts.jobs)?;
    let planned = planned(opts.runs, opts.shard);
    if let (0, Some(s)) = (planned, opts.shard) {
        // A shard past the last episode would "pass" having run nothing.
        return Err(StressError::Usage(format!(
            "--shard {s} selects no episode of 0..{} (an index K below {} selects some; \
             use fewer shards or more --runs)",
            opts.runs,
            opts.runs.min(s.count)
        )));
    }
    let mut prior = folder::prepare(&opts.out, &campaign, opts.shard, planned, opts.start)?;
    // Held to the last write of `campaign.json`: one writer per folder.
    let _lock = prior.lock.take();
    let resumed = prior.rows.len() as u64;
    let mut report = Report {
        shard: opts.shard.map(|s| s.to_string()),
        planned,
        finished: resumed,
        interrupted: true,
        stats: stats::summarize(prior.rows.clone(), |i| campaign.command(i)),
        run: serde_json::json!({ "resumed": resumed }),
        campaign,
    };
    // The folder names its campaign before any line is written.
    write_report(&opts.out, &report)?;
    let path = opts.out.join(folder::EPISODES);
    let file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .map_err(io(&path))?;
    let started = Instant::now();
    let work = Arc::new(Work {
        subject,
        base: crate::sim::RunOptions {
            limits: opts.limits,
            factory: opts.controller.clone(),
            ..crate::sim::RunOptions::default()
        },
        params,
        opts: opts.clone(),
        planned,
        done: prior.done,
        next: AtomicU64::new(0),
        quit: AtomicBool::new(false),
    });
    let (rows, workers) = drive(&work, prior.rows, &file, &path, stop)?;
    file.sync_all().map_err(io(&path))?;
    let elapsed = started.elapsed().as_secs_f64();
    let finished = rows.len() as u64;
    let fresh = finished - resumed;
    report.finished = finished;
    report.interrupted = finished < planned;
    report.stats = stats::summarize(rows, |i| report.campaign.command(i));
    report.run = serde_json::json!({
        "jobs": workers,
        "resumed": resumed,
        "elapsed_s": elapsed,
        "episodes_per_s": if elapsed > 0.0 { fresh as f64 / elapsed } else { 0.0 },
    });
    write_report(&opts.out, &report)?;
    Ok(report)
}

fn write_report(out: &Path, report: &Report) -> Result<(), StressError> {
    let text = serde_json::to_string_pretty(report).unwrap_or_default();
    write_atomic(&out.join(folder::SUMMARY), text.as_bytes())?;
    Ok(())
}
