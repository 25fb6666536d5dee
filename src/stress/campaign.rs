//! `vcz stress`: a campaign's episodes in parallel, each line streamed to `episodes.jsonl`.
//!
//! Each rayon task draws its episode, builds its own controller (clarabel's solver is not
//! `Send`), runs it without a trace, and appends one whole line under a lock. Only a small
//! [`Row`] per episode stays in memory. A raised stop flag (Ctrl-C) lets running episodes
//! finish and starts no new one; the summary then covers the finished episodes.

use super::sample::{self, Outcome};
use super::stats::{self, Row, Stats};
use super::{Campaign, Shard, StressError};
use crate::report::write_atomic;
use crate::sim::Limits;
use crate::world::World;
use crate::world::stress::Parameter;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Instant;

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

/// One `episodes.jsonl` line (without its newline).
pub fn line(params: &[Parameter], index: u64, o: &Outcome) -> String {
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
    .to_string()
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

/// A thread pool of `jobs` workers (all cores when `None`); `jobs` must be in `1..=MAX_JOBS`.
pub fn pool(jobs: Option<usize>) -> Result<rayon::ThreadPool, StressError> {
    if let Some(n) = jobs
        && !(1..=MAX_JOBS).contains(&n)
    {
        return Err(StressError::Usage(format!(
            "--jobs {n} is outside 1..={MAX_JOBS}"
        )));
    }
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
pub fn run(world: &World, opts: &Options, stop: &AtomicBool) -> Result<Report, StressError> {
    let spec = world
        .stress
        .as_ref()
        .ok_or_else(|| StressError::NoStress(world.source.clone()))?;
    if !(1..=MAX_RUNS).contains(&opts.runs) {
        return Err(StressError::Usage(format!(
            "{} episodes (--runs or stress.runs) is outside 1..={MAX_RUNS}",
            opts.runs
        )));
    }
    preflight(world, opts.limits)?;
    let jobs = pool(opts.jobs)?;
    let params = spec.parameters(world);
    let campaign = identity(
        world,
        &opts.world_file,
        opts.seed,
        opts.runs,
        opts.unchecked,
    );
    std::fs::create_dir_all(&opts.out).map_err(io(&opts.out))?;
    let path = opts.out.join("episodes.jsonl");
    let file = std::fs::File::create(&path).map_err(io(&path))?;
    let planned = planned(opts.runs, opts.shard);
    let bar = progress_bar(planned, opts.progress);
    let rows = Mutex::new(Vec::new());
    let failed = AtomicU64::new(0);
    let error: Mutex<Option<StressError>> = Mutex::new(None);
    let started = Instant::now();
    let shard = opts.shard;
    let workers = jobs.current_num_threads();
    jobs.install(|| {
        (0..opts.runs)
            .into_par_iter()
            .filter(|&i| shard.is_none_or(|s| s.contains(i)))
            .for_each(|i| {
                if stop.load(Ordering::SeqCst) {
                    return;
                }
                let Some(o) =
                    sample::run_episode(world, opts.seed, i, opts.keep_traces, opts.limits)
                else {
                    return;
                };
                let text = line(&params, i, &o);
                let row = Row::parse(&text).expect("an episode line reads back");
                let mut written = Ok(());
                if let (true, Ok(r)) = (opts.keep_traces, &o.result)
                    && let Some(t) = &r.trace
                {
                    let p = opts.out.join("traces").join(format!("episode-{i}.csv"));
                    written = write_atomic(&p, t.to_csv().as_bytes()).map_err(StressError::from);
                }
                if written.is_ok() {
                    let _guard = WRITING.lock().unwrap_or_else(|e| e.into_inner());
                    written = (&file)
                        .write_all(format!("{text}\n").as_bytes())
                        .map_err(io(&path));
                }
                if let Err(e) = written {
                    stop.store(true, Ordering::SeqCst);
                    error
                        .lock()
                        .unwrap_or_else(|e| e.into_inner())
                        .get_or_insert(e);
                    return;
                }
                if !row.success() {
                    let n = failed.fetch_add(1, Ordering::Relaxed) + 1;
                    bar.set_message(n.to_string());
                }
                rows.lock().unwrap_or_else(|e| e.into_inner()).push(row);
                bar.inc(1);
            });
    });
    bar.finish_and_clear();
    if let Some(e) = error.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(e);
    }
    file.sync_all().map_err(io(&path))?;
    let rows = rows.into_inner().unwrap_or_else(|e| e.into_inner());
    let elapsed = started.elapsed().as_secs_f64();
    let finished = rows.len() as u64;
    let stats = stats::summarize(rows, |i| campaign.command(i));
    let report = Report {
        shard: shard.map(|s| s.to_string()),
        planned,
        finished,
        interrupted: finished < planned,
        stats,
        run: serde_json::json!({
            "jobs": workers,
            "elapsed_s": elapsed,
            "episodes_per_s": if elapsed > 0.0 { finished as f64 / elapsed } else { 0.0 },
        }),
        campaign,
    };
    let text = serde_json::to_string_pretty(&report).unwrap_or_default();
    write_atomic(&opts.out.join("campaign.json"), text.as_bytes())?;
    Ok(report)
}
