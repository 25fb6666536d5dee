//! The `stress`, `merge` and `falsify` subcommands and `run --episode`, for the binary.

use super::{StressError, campaign, falsify, merge, sample};
use crate::app::{self, AppError};
use crate::report::write_atomic;
use crate::sim::{Limits, limits};
use crate::world::World;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Once;
use std::sync::atomic::{AtomicBool, Ordering};

/// Raised by the first Ctrl-C; a second one exits at once (between lines).
static STOP: AtomicBool = AtomicBool::new(false);

fn install_ctrlc() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let _ = ctrlc::set_handler(|| {
            if STOP.swap(true, Ordering::SeqCst) {
                let _guard = campaign::WRITING.lock();
                std::process::exit(130);
            }
            eprintln!("\nstopping: letting the running episodes finish (Ctrl-C again to quit now)");
        });
    });
}

fn show_progress(quiet: bool) -> bool {
    !quiet && std::io::stdout().is_terminal()
}

fn finish(r: Result<ExitCode, StressError>) -> ExitCode {
    r.unwrap_or_else(|e| {
        eprintln!("error: {e}");
        ExitCode::from(2)
    })
}

fn load(world: &Path, unchecked: bool) -> Result<World, StressError> {
    let w = app::load_checked(world, unchecked)?;
    if w.stress.is_none() {
        return Err(StressError::NoStress(world.to_path_buf()));
    }
    Ok(w)
}

/// `--max-steps`, shared by every command that runs a world.
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct LimitArgs {
    /// Refuse, before starting, any run of more than N steps (horizon / dt) or with a delay
    /// of more than N steps (1..=1000000000).
    #[arg(long, value_name = "N", default_value_t = limits::DEFAULT_MAX_STEPS,
          value_parser = clap::value_parser!(u64).range(1..=limits::MAX_STEPS_CEILING))]
    pub max_steps: u64,
}

impl LimitArgs {
    /// The library's limits.
    pub fn limits(&self) -> Limits {
        Limits {
            max_steps: self.max_steps,
        }
    }
}

/// `--jobs`: 1..=256 worker threads.
fn jobs_arg() -> clap::builder::RangedU64ValueParser<usize> {
    clap::builder::RangedU64ValueParser::new().range(1..=campaign::MAX_JOBS as u64)
}

/// `vcz stress`.
#[derive(Debug, clap::Args)]
pub struct StressArgs {
    /// The world file (with a [stress] table).
    pub world: PathBuf,
    /// Episodes 0..N, N in 1..=10000000 (default: stress.runs, else 100).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=campaign::MAX_RUNS))]
    pub runs: Option<u64>,
    /// Campaign seed S (default: the world's seed).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads, 1..=256 (default: all cores).
    #[arg(long, value_parser = jobs_arg())]
    pub jobs: Option<usize>,
    /// Output folder (default out/WORLD/stress, or out/WORLD/stress-K-of-N for a shard).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run only the episodes i with i mod N == K.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<super::Shard>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Also write every episode's trace (DIR/traces/episode-I.csv).
    #[arg(long)]
    pub keep_traces: bool,
    /// Run even if the base world violates the method's assumptions.
    #[arg(long)]
    pub unchecked: bool,
    /// Also draw the campaign figures (clearance histogram, success rate, clearance scatter).
    #[arg(long)]
    pub plot: bool,
    #[command(flatten)]
    pub limits: LimitArgs,
}

/// Runs `vcz stress`.
pub fn stress(a: StressArgs) -> ExitCode {
    finish((|| {
        let w = load(&a.world, a.unchecked)?;
        let runs = a
            .runs
            .or(w.stress.as_ref().and_then(|s| s.runs))
            .unwrap_or(100);
        let out = a.out.unwrap_or_else(|| {
            let base = app::default_out(&w);
            match a.shard {
                Some(s) => base.join(format!("stress-{}-of-{}", s.index, s.count)),
                None => base.join("stress"),
            }
        });
        let opts = campaign::Options {
            runs,
            seed: a.seed.unwrap_or(w.seed),
            jobs: a.jobs,
            shard: a.shard,
            out: out.clone(),
            progress: show_progress(a.quiet),
            keep_traces: a.keep_traces,
            world_file: a.world.display().to_string(),
            unchecked: a.unchecked,
            limits: a.limits.limits(),
        };
        install_ctrlc();
        let report = campaign::run(&w, &opts, &STOP)?;
        print!("{}", report.to_table());
        println!("  wrote {}/episodes.jsonl and campaign.json", out.display());
        if a.plot {
            for f in crate::report::plot::plot_campaign(&out)? {
                println!("  wrote {}", f.display());
            }
        }
        Ok(if report.interrupted {
            ExitCode::from(130)
        } else {
            ExitCode::SUCCESS
        })
    })())
}

/// `vcz merge`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// Shard output folders of one campaign.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Where to write the merged episodes.jsonl and campaign.json (default: merged/ beside
    /// the first folder).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs `vcz merge`.
pub fn merge(a: MergeArgs) -> ExitCode {
    finish((|| {
        let out = a.out.unwrap_or_else(|| {
            a.dirs[0]
                .parent()
                .map_or_else(|| PathBuf::from("merged"), |p| p.join("merged"))
        });
        let report = merge::merge(&a.dirs, &out)?;
        print!("{}", report.to_table());
        println!("  wrote {}/episodes.jsonl and campaign.json", out.display());
        Ok(ExitCode::SUCCESS)
    })())
}

/// `vcz falsify`.
#[derive(Debug, clap::Args)]
pub struct FalsifyArgs {
    /// The world file (with a [stress] table).
    pub world: PathBuf,
    /// Evaluations per method (CEM and random search each), 1..=1000000.
    #[arg(long, default_value_t = 200,
          value_parser = clap::value_parser!(u64).range(1..=falsify::MAX_BUDGET))]
    pub budget: u64,
    /// Campaign seed S (default: the world's seed).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads, 1..=256 (default: all cores).
    #[arg(long, value_parser = jobs_arg())]
    pub jobs: Option<usize>,
    /// Output folder (default out/WORLD/falsify).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// CEM population per generation, 1..=budget (default budget/5 within 4..=64, at most
    /// the budget).
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new()
          .range(1..=falsify::MAX_BUDGET))]
    pub population: Option<usize>,
    /// Count only sampled worlds that meet the method's assumptions as counterexamples.
    #[arg(long)]
    pub admissible_only: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Run even if the base world violates the method's assumptions.
    #[arg(long)]
    pub unchecked: bool,
    #[command(flatten)]
    pub limits: LimitArgs,
}

/// Runs `vcz falsify`.
pub fn falsify(a: FalsifyArgs) -> ExitCode {
    finish((|| {
        let w = load(&a.world, a.unchecked)?;
        let out = a
            .out
            .unwrap_or_else(|| app::default_out(&w).join("falsify"));
        let opts = falsify::Options {
            budget: a.budget,
            seed: a.seed.unwrap_or(w.seed),
            jobs: a.jobs,
            out: out.clone(),
            progress: show_progress(a.quiet),
            world_file: a.world.display().to_string(),
            unchecked: a.unchecked,
            population: a.population,
            admissible_only: a.admissible_only,
            limits: a.limits.limits(),
        };
        install_ctrlc();
        let report = falsify::run(&w, &opts, &STOP)?;
        print!("{}", report.to_table());
        println!(
            "  wrote {}/falsify.json and evaluations.jsonl",
            out.display()
        );
        Ok(if STOP.load(Ordering::SeqCst) {
            ExitCode::from(130)
        } else {
            ExitCode::SUCCESS
        })
    })())
}

/// How `vcz run --episode` shows a replayed episode.
#[derive(Clone, Copy, Debug, Default)]
pub struct ReplayShow {
    /// Print the summary JSON.
    pub json: bool,
    /// Also draw the figures.
    pub plot: bool,
}

/// `vcz run WORLD --seed S --episode i`: replays campaign episode `i` with its trace, into
/// `out` (default out/WORLD/episode-I). `world.toml` there is the sampled world, and
/// `episode.json` holds the drawn values and the imperfections.
pub fn replay(
    world: &Path,
    seed: Option<u64>,
    episode: u64,
    out: Option<PathBuf>,
    unchecked: bool,
    show: ReplayShow,
    limits: Limits,
) -> Result<ExitCode, AppError> {
    let ReplayShow { json, plot } = show;
    let w = app::load_checked(world, unchecked)?;
    let seed = seed.unwrap_or(w.seed);
    let Some(o) = sample::run_episode(&w, seed, episode, true, limits) else {
        eprintln!(
            "error: {}: the world has no [stress] table, so it has no episodes",
            world.display()
        );
        return Ok(ExitCode::from(2));
    };
    let result = o.result.map_err(|source| AppError::Sim {
        path: world.to_path_buf(),
        source,
    })?;
    let dir = out.unwrap_or_else(|| app::default_out(&w).join(format!("episode-{episode}")));
    app::write_results(&dir, &o.world, &result)?;
    if let Ok(text) = toml::to_string(&o.world) {
        write_atomic(&dir.join("world.toml"), text.as_bytes())?;
    }
    let params = w
        .stress
        .as_ref()
        .map(|s| s.parameters(&w))
        .unwrap_or_default();
    let drawn: serde_json::Map<String, serde_json::Value> = params
        .iter()
        .zip(&o.values)
        .map(|(p, &v)| (p.name.clone(), v.into()))
        .collect();
    let info = serde_json::json!({
        "campaign_seed": seed,
        "episode": episode,
        "run_seed": o.seed,
        "params": drawn,
        "inadmissible": o.inadmissible,
    });
    write_atomic(&dir.join("episode.json"), format!("{info:#}\n").as_bytes())?;
    if plot {
        for f in crate::report::plot::plot_dir(&dir)? {
            println!("  wrote {}", f.display());
        }
    }
    if json {
        println!("{}", app::summary_json(&result));
    } else {
        println!(
            "episode {episode} of campaign seed {seed} (run seed {})",
            o.seed
        );
        for (p, v) in params.iter().zip(&o.values) {
            println!("  {:<28} {v}", p.name);
        }
        for v in &o.inadmissible {
            println!("  inadmissible: {v}");
        }
        print!("{}", result.summary.to_text());
        println!(
            "  wrote {}/trace.csv, summary.json, world.toml and episode.json",
            dir.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}
