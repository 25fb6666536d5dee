//! The `stress`, `merge` and `falsify` subcommands: arguments, Ctrl-C, printing and exit codes.
//! The binary's own (the library neither prints nor exits).

use super::claim;
use super::exit::INTERRUPTED;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Once;
use std::sync::atomic::{AtomicBool, Ordering};
use vcz::app::{self, AppError};
use vcz::sim::{Limits, limits};
use vcz::stress::Subject;
use vcz::stress::{StressError, campaign, falsify, merge};

/// Raised by the first Ctrl-C; a second one exits at once (between lines).
static STOP: AtomicBool = AtomicBool::new(false);

fn install_ctrlc() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let _ = ctrlc::set_handler(|| {
            if STOP.swap(true, Ordering::SeqCst) {
                let _guard = campaign::WRITING.lock();
                std::process::exit(i32::from(INTERRUPTED));
            }
            eprintln!(
                "\nstopping within a second: running episodes finish or are abandoned \
                 (again to quit now; `--resume` completes the campaign)"
            );
        });
    });
}

fn show_progress(quiet: bool) -> bool {
    !quiet && std::io::stdout().is_terminal()
}

/// The exit code, or the error's message (and, under `--json`, its JSON object) and code 2.
fn finish(r: Result<ExitCode, AppError>, json: Option<&str>) -> ExitCode {
    r.unwrap_or_else(|e| {
        eprintln!("error: {e}");
        if let Some(command) = json {
            println!("{}", app::json::error(command, &e.to_string()));
        }
        ExitCode::from(super::exit::BAD_INPUT)
    })
}

/// A campaign's or search's exit code: interrupted, else its claim.
fn code_of(interrupted: bool, holds: bool) -> u8 {
    if interrupted {
        INTERRUPTED
    } else {
        app::json::claim_code(holds)
    }
}

/// Loads any world file with its `[stress]` table (refused when a premise fails, unless
/// `unchecked`).
fn load(world: &Path, unchecked: bool) -> Result<Subject, AppError> {
    let subject = Subject::of(app::load(world, unchecked)?);
    subject.require_spec()?;
    Ok(subject)
}

/// `--max-steps`, `--max-work` and `--max-trace-bytes`, shared by every command that runs
/// (or checks) a world.
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct LimitArgs {
    /// Refuse, before starting, any run of more than N steps (horizon / dt) or with a delay
    /// of more than N steps (1..=1000000000).
    #[arg(long, value_name = "N", default_value_t = limits::DEFAULT_MAX_STEPS,
          value_parser = clap::value_parser!(u64).range(1..=limits::MAX_STEPS_CEILING))]
    pub max_steps: u64,
    /// Refuse, before starting, any run of more than N units of work: steps x (1 + convex
    /// obstacle parts + debris bodies + expression instructions a step) (1..=10^15).
    #[arg(long, value_name = "N", default_value_t = limits::DEFAULT_MAX_WORK,
          value_parser = clap::value_parser!(u64).range(1..=limits::MAX_WORK_CEILING))]
    pub max_work: u64,
    /// Refuse, before starting, any run whose trace.csv is estimated at more than N bytes
    /// (rows x columns x 13) (1..=10^15).
    #[arg(long, value_name = "N", default_value_t = limits::DEFAULT_MAX_TRACE_BYTES,
          value_parser = clap::value_parser!(u64).range(1..=limits::MAX_TRACE_BYTES_CEILING))]
    pub max_trace_bytes: u64,
}

impl LimitArgs {
    /// The library's limits.
    pub fn limits(&self) -> Limits {
        Limits {
            max_steps: self.max_steps,
            max_work: self.max_work,
            max_trace_bytes: self.max_trace_bytes,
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
    pub shard: Option<vcz::stress::Shard>,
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
    /// Complete the interrupted campaign in the output folder (same world, seed, runs, shard).
    #[arg(long, conflicts_with = "force")]
    pub resume: bool,
    /// Replace whatever campaign the output folder holds (its lines, summary, traces, figures).
    #[arg(long)]
    pub force: bool,
    /// Print one JSON object (claim, exit code, counts, output folder) instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Also write a JUnit XML report: one testcase per failing episode, with its replay
    /// command (one passing testcase when none failed).
    #[arg(long, value_name = "FILE")]
    pub junit: Option<PathBuf>,
    #[command(flatten)]
    pub limits: LimitArgs,
}

/// Writes `vcz stress --junit FILE`: the failing episodes of the campaign in `out`.
fn write_junit(file: &Path, out: &Path, report: &campaign::Report) -> Result<(), AppError> {
    let path = out.join(vcz::stress::folder::EPISODES);
    let lines =
        std::fs::read_to_string(&path).map_err(|source| StressError::Io { path, source })?;
    let c = &report.campaign;
    let suite = vcz::report::junit::StressSuite {
        name: &c.name,
        seed: c.seed,
        runs: c.runs,
        certified: report.stats.admissible_success.count,
        admissible: report.stats.admissible_success.of,
        replay: &|i| c.command(i),
    };
    let xml = vcz::report::junit::stress(&suite, &lines);
    vcz::report::write_atomic(file, xml.as_bytes())?;
    Ok(())
}

/// Runs `vcz stress`.
pub fn stress(a: StressArgs) -> ExitCode {
    let json = a.json.then_some("stress");
    finish(
        (|| {
            let subject = load(&a.world, a.unchecked)?;
            let (base_world, stress) = (subject.first(), subject.spec());
            let runs = a.runs.or(stress.and_then(|s| s.runs)).unwrap_or(100);
            let out = match a.out {
                Some(d) => d,
                None => {
                    let base = app::default_out(base_world)?;
                    match a.shard {
                        Some(s) => base.join(format!("stress-{}-of-{}", s.index, s.count)),
                        None => base.join("stress"),
                    }
                }
            };
            let opts = campaign::Options {
                runs,
                seed: a.seed.unwrap_or(base_world.seed),
                jobs: a.jobs,
                shard: a.shard,
                out: out.clone(),
                progress: show_progress(a.quiet),
                keep_traces: a.keep_traces,
                world_file: a.world.display().to_string(),
                unchecked: a.unchecked,
                limits: a.limits.limits(),
                start: match (a.resume, a.force) {
                    (true, _) => vcz::stress::folder::Start::Resume,
                    (false, true) => vcz::stress::folder::Start::Force,
                    (false, false) => vcz::stress::folder::Start::Fresh,
                },
                controller: None,
            };
            install_ctrlc();
            let report = campaign::run_subject(&subject, &opts, &STOP)?;
            if let Some(file) = &a.junit {
                write_junit(file, &out, &report)?;
            }
            let figures = if a.plot {
                vcz::report::plot::plot_campaign(&out)?
            } else {
                Vec::new()
            };
            let code = code_of(report.interrupted, report.holds());
            if a.json {
                let r = &report.stats.admissible_success;
                let fields = serde_json::json!({
                    "out": out,
                    "figures": figures,
                    "planned": report.planned,
                    "finished": report.finished,
                    "interrupted": report.interrupted,
                    "admissible": r.of,
                    "admissible_certified": r.count,
                    "failures": report.failures(),
                    "campaign": report,
                });
                println!("{}", app::json::object("stress", code, fields));
            } else {
                print!("{}", report.to_table());
                println!("  wrote {}/episodes.jsonl and campaign.json", out.display());
                for f in &figures {
                    println!("  wrote {}", f.display());
                }
            }
            Ok(ExitCode::from(code))
        })(),
        json,
    )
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
    /// Merge even if the folders do not cover every episode of the campaign (the merged
    /// summary then names the shards it covers, and `interrupted` if one stopped early).
    #[arg(long)]
    pub partial: bool,
}

/// Runs `vcz merge`.
pub fn merge(a: MergeArgs) -> ExitCode {
    finish(
        (|| {
            let out = a.out.unwrap_or_else(|| {
                a.dirs[0]
                    .parent()
                    .map_or_else(|| PathBuf::from("merged"), |p| p.join("merged"))
            });
            let report = merge::merge(&a.dirs, &out, a.partial)?;
            print!("{}", report.to_table());
            println!("  wrote {}/episodes.jsonl and campaign.json", out.display());
            Ok(claim(report.holds()))
        })(),
        None,
    )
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
    /// Print one JSON object (claim, exit code, counts, output folder) instead of the table.
    #[arg(long)]
    pub json: bool,
    /// ARCH-style: N independent trials per method (seeds S..S+N-1), each stopping at its
    /// first falsification; writes trials.json, trials.md and trials.svg (1..=1000).
    #[arg(long, value_name = "N")]
    pub trials: Option<u64>,
    /// With --trials: the methods, comma-separated (default random,cem,cmaes).
    #[arg(long, value_name = "LIST")]
    pub methods: Option<String>,
    /// With --trials: the requirement whose robustness is minimised: a `[[requirement]]` of
    /// the world, or `certified` (the default, the implicit one: never touch, reach by t_f).
    #[arg(long, value_name = "NAME")]
    pub requirement: Option<String>,
    #[command(flatten)]
    pub limits: LimitArgs,
}

/// Runs `vcz falsify --trials N`: the ARCH-style report.
fn falsify_trials(
    a: &FalsifyArgs,
    subject: &Subject,
    opts: &falsify::Options,
) -> Result<ExitCode, AppError> {
    use falsify::trials::{self, Method, TrialOptions};
    let topts = TrialOptions {
        trials: a.trials.unwrap_or(10),
        methods: Method::list(a.methods.as_deref().unwrap_or("random,cem,cmaes"))?,
        objective: falsify::objective::Objective::named(
            a.requirement
                .as_deref()
                .unwrap_or(falsify::objective::CERTIFIED),
            subject.requirements(),
        )?,
        cmaes: trials::CmaesPlan::DEFAULT,
    };
    install_ctrlc();
    let report = trials::run(subject, opts, &topts, &STOP)?;
    let holds = report.methods.iter().all(|m| m.falsified == 0);
    let code = code_of(report.interrupted, holds);
    let out = &opts.out;
    if a.json {
        let fields = serde_json::json!({ "out": out, "trials": report });
        println!("{}", app::json::object("falsify", code, fields));
    } else {
        print!("{}", report.to_markdown());
        println!(
            "  wrote {}/trials.json, trials.md, trials.svg and trials.png",
            out.display()
        );
    }
    Ok(ExitCode::from(code))
}

/// Runs `vcz falsify`.
pub fn falsify(a: FalsifyArgs) -> ExitCode {
    let json = a.json.then_some("falsify");
    finish(
        (|| {
            let subject = load(&a.world, a.unchecked)?;
            let w = subject.first();
            let out = match a.out.clone() {
                Some(d) => d,
                None => app::default_out(w)?.join("falsify"),
            };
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
                controller: None,
            };
            if a.trials.is_some() || a.methods.is_some() || a.requirement.is_some() {
                return falsify_trials(&a, &subject, &opts);
            }
            install_ctrlc();
            let report = falsify::run_subject(&subject, &opts, &STOP)?;
            let holds = report.random.failures == 0 && report.cem.failures == 0;
            let code = code_of(STOP.load(Ordering::SeqCst), holds);
            if a.json {
                let fields = serde_json::json!({
                    "out": out,
                    "evaluations": report.random.evaluations + report.cem.evaluations,
                    "failures": report.random.failures + report.cem.failures,
                    "random": { "evaluations": report.random.evaluations, "failures": report.random.failures },
                    "cem": { "evaluations": report.cem.evaluations, "failures": report.cem.failures },
                    "falsify": report,
                });
                println!("{}", app::json::object("falsify", code, fields));
            } else {
                print!("{}", report.to_table());
                println!(
                    "  wrote {}/falsify.json and evaluations.jsonl",
                    out.display()
                );
            }
            Ok(ExitCode::from(code))
        })(),
        json,
    )
}
