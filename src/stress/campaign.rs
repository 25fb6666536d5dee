//! `vcz stress`: a campaign's episodes in parallel, each line streamed to `episodes.jsonl`.
//!
//! Worker threads claim the shard's episodes by position (an atomic counter, so no work grows
//! with `--runs`), each builds its own controller (clarabel's solver is not `Send`), runs it
//! without a trace and sends its line to the calling thread, the only writer, which appends
//! whole lines. Only a small [`Row`] per episode stays in memory. A raised stop flag (Ctrl-C,
//! SIGTERM) starts no new episode; lines that arrive within [`GRACE`] are kept, later ones
//! are abandoned (their threads finish on their own and write nothing), and the summary covers
//! the lines written. `campaign.json` is written before the first line (marked `interrupted`)
//! and again at the end; [`super::folder`] resumes a folder or refuses to mix two campaigns.

pub use super::fleet::run_campaign as run_fleet;
use super::folder::{self, Start};
use super::sample::{self, Outcome};
use super::stats::{self, Row, Stats};
use super::{Campaign, Shard, StressError};
use crate::report::summary::Summary;
use crate::report::trace::{CsvTrace, TraceSink};
use crate::report::{AtomicFile, write_atomic};
use crate::sim::Limits;
use crate::world::World;
use crate::world::bodies::Fleet;
use crate::world::stress::Parameter;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, mpsc};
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
    /// Admissible episodes that were not certified: a campaign's claim holds when none is.
    pub fn failures(&self) -> u64 {
        let r = &self.stats.admissible_success;
        r.of.saturating_sub(r.count)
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

fn number(v: f64) -> serde_json::Value {
    serde_json::Number::from_f64(v).map_or(serde_json::Value::Null, serde_json::Value::Number)
}

/// The summary an episode's line carries: none when it could not run, nor when its plant
/// failed (a plant error stays an error in the campaign; `run --episode` keeps its evidence).
fn kept_summary(o: &Outcome) -> Option<&Summary> {
    o.result
        .as_ref()
        .ok()
        .map(|r| &r.summary)
        .filter(|s| s.plant_error.is_none())
}

/// The summary row of episode `index`: what [`Row::parse`] reads back from its [`line()`].
pub fn row(index: u64, o: &Outcome) -> Row {
    Row::of(index, o.seed, !o.inadmissible.is_empty(), kept_summary(o))
}

/// One `episodes.jsonl` line (without its newline), as a JSON value: keys sorted.
pub fn line_value(params: &[Parameter], index: u64, o: &Outcome) -> serde_json::Value {
    let values: serde_json::Map<String, serde_json::Value> = params
        .iter()
        .zip(&o.values)
        .map(|(p, &v)| (p.name.clone(), number(v)))
        .collect();
    let (summary, error) = match &o.result {
        // A plant error stays an error in the campaign; `run --episode` keeps its evidence.
        Ok(r) if r.summary.plant_error.is_some() => (
            serde_json::Value::Null,
            serde_json::Value::String(r.summary.notes.last().cloned().unwrap_or_default()),
        ),
        Ok(r) => (
            serde_json::to_value(&r.summary).unwrap_or_default(),
            serde_json::Value::Null,
        ),
        Err(e) => (
            serde_json::Value::Null,
            serde_json::Value::String(e.to_string()),
        ),
    };
    serde_json::json!({
        "episode": index,
        "seed": o.seed,
        "params": values,
        "inadmissible": o.inadmissible,
        "error": error,
        "summary": summary,
    })
}

/// One `episodes.jsonl` line (without its newline).
pub fn line(params: &[Parameter], index: u64, o: &Outcome) -> String {
    line_value(params, index, o).to_string()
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
    // A world holds its expressions inline (exmex's `FlatEx`, ~20 KB each), so copying and
    // parsing one needs more than rayon's default 2 MiB stack.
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
    let spec = world
        .stress
        .as_ref()
        .ok_or_else(|| StressError::NoStress(world.source.clone()))?;
    check_runs(opts.runs)?;
    preflight(world, opts.limits)?;
    let mut campaign = identity(
        world,
        &opts.world_file,
        opts.seed,
        opts.runs,
        opts.unchecked,
    );
    campaign.controller = opts.controller.as_ref().map(|f| f.name().to_string());
    let params = spec.parameters(world);
    run_subject(
        Subject::One(Box::new(world.clone())),
        campaign,
        params,
        opts,
        stop,
    )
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
pub(super) fn run_subject(
    subject: Subject,
    campaign: Campaign,
    params: Vec<Parameter>,
    opts: &Options,
    stop: &AtomicBool,
) -> Result<Report, StressError> {
    check_jobs(opts.jobs)?;
    let planned = planned(opts.runs, opts.shard);
    let prior = folder::prepare(&opts.out, &campaign, opts.shard, planned, opts.start)?;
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

/// What a campaign's episodes run: one body's world, or a fleet.
pub(super) enum Subject {
    /// One body's world.
    One(Box<World>),
    /// A multi-body world.
    Many(Box<Fleet>),
}

/// What the worker threads share.
pub(super) struct Work {
    pub(super) subject: Subject,
    /// Limits and controller, shared by every episode.
    pub(super) base: crate::sim::RunOptions,
    pub(super) params: Vec<Parameter>,
    pub(super) opts: Options,
    pub(super) planned: u64,
    pub(super) done: Vec<bool>,
    pub(super) next: AtomicU64,
    pub(super) quit: AtomicBool,
}

/// A finished episode: its line, and the row the summary keeps of it.
pub(super) type Done = Result<(String, Row), StressError>;

/// Claims episodes until none is left or `quit`, sending each line (its trace written first).
fn worker(w: &Work, tx: &mpsc::Sender<Done>) {
    let o = &w.opts;
    while !w.quit.load(Ordering::SeqCst) {
        let k = w.next.fetch_add(1, Ordering::SeqCst);
        if k >= w.planned {
            return;
        }
        if w.done[k as usize] {
            continue;
        }
        let i = folder::episode_at(k, o.shard);
        let sent = match &w.subject {
            Subject::One(world) => one_episode(w, world, i),
            Subject::Many(fleet) => super::fleet::episode(w, fleet, i),
        };
        let Some(sent) = sent else { return };
        if tx.send(sent).is_err() {
            return;
        }
    }
}

/// Runs one body's episode `i` (its trace streamed into a hidden file, renamed in when whole);
/// `None` when the worker should stop.
fn one_episode(w: &Work, world: &World, i: u64) -> Option<Done> {
    let o = &w.opts;
    let path = o.out.join("traces").join(format!("episode-{i}.csv"));
    let mut csv = match o.keep_traces.then(|| AtomicFile::create(&path)).transpose() {
        Ok(f) => f.map(|f| CsvTrace::new(f, path.clone())),
        Err(e) => return Some(Err(e.into())),
    };
    let sink = csv.as_mut().map(|c| -> &mut dyn TraceSink { c });
    let out = sample::run_episode_into(world, o.seed, i, sink, &w.base)?;
    let mut sent = Ok((line(&w.params, i, &out), row(i, &out)));
    if let Some(c) = csv
        && out.result.is_ok()
        && !w.quit.load(Ordering::SeqCst)
        && let Err(e) = c.finish().and_then(AtomicFile::commit)
    {
        sent = Err(e.into());
    }
    Some(sent)
}

/// Starts the workers and writes the lines they send; returns every row and the worker count.
fn drive(
    work: &Arc<Work>,
    mut rows: Vec<Row>,
    file: &std::fs::File,
    path: &Path,
    stop: &AtomicBool,
) -> Result<(Vec<Row>, usize), StressError> {
    let left = work.planned - rows.len() as u64;
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let workers = work.opts.jobs.unwrap_or(all).min(left.max(1) as usize);
    let (tx, rx) = mpsc::channel::<Done>();
    for _ in 0..workers {
        let (w, tx) = (Arc::clone(work), tx.clone());
        // A world holds its expressions inline (exmex's `FlatEx`, ~20 KB each): a big stack.
        std::thread::Builder::new()
            .stack_size(32 << 20)
            .spawn(move || worker(&w, &tx))
            .map_err(|e| StressError::Usage(format!("cannot start a worker thread: {e}")))?;
    }
    drop(tx);
    let bar = progress_bar(work.planned, work.opts.progress);
    bar.set_position(rows.len() as u64);
    let mut failed = rows.iter().filter(|r| !r.success()).count() as u64;
    bar.set_message(failed.to_string());
    let mut stopped: Option<Instant> = None;
    let result = loop {
        if stopped.is_none() && stop.load(Ordering::SeqCst) {
            stopped = Some(Instant::now());
            work.quit.store(true, Ordering::SeqCst);
        }
        if stopped.is_some_and(|t| t.elapsed() >= GRACE) {
            break Ok(());
        }
        let (text, row) = match rx.recv_timeout(Duration::from_millis(20)) {
            Ok(Ok(done)) => done,
            Ok(Err(e)) => break Err(e),
            Err(mpsc::RecvTimeoutError::Timeout) => continue,
            Err(mpsc::RecvTimeoutError::Disconnected) => break Ok(()),
        };
        let written = {
            let _guard = WRITING.lock().unwrap_or_else(|e| e.into_inner());
            (&*file).write_all(format!("{text}\n").as_bytes())
        };
        if let Err(e) = written {
            break Err(io(path)(e));
        }
        if !row.success() {
            failed += 1;
            bar.set_message(failed.to_string());
        }
        rows.push(row);
        bar.inc(1);
    };
    work.quit.store(true, Ordering::SeqCst);
    bar.finish_and_clear();
    result.map(|()| (rows, workers))
}
