//! The `vcz` command line: a thin layer over the library (see `vcz --help`).

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use vcz::app::{self, AppError};

mod cli;

use cli::run::{ObstaclesArg, RunArgs, certify, compare, compare_models, plot, replay, run};
use cli::stress::LimitArgs;

#[derive(Parser)]
#[command(
    name = "vcz",
    version,
    about = "VCZ-CBF testbed: run, check and certify worlds"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one world; write DIR/trace.csv and DIR/summary.json.
    Run(RunArgs),
    /// Draw the figures of a finished run (reads DIR/trace.csv, summary.json, world.toml), or
    /// of a finished campaign (a folder with campaign.json and episodes.jsonl).
    Plot {
        /// A run's or a campaign's output folder.
        dir: PathBuf,
    },
    /// Write DIR/replay.html, a self-contained animated replay of a finished run.
    Replay {
        /// A run's output folder.
        dir: PathBuf,
    },
    /// Run a randomized stress campaign: DIR/episodes.jsonl and DIR/campaign.json.
    Stress(cli::stress::StressArgs),
    /// Merge the outputs of a campaign's shards into the summary of one run.
    Merge(cli::stress::MergeArgs),
    /// Search a campaign's ranges for the worst case (cross-entropy method vs random search).
    Falsify(cli::stress::FalsifyArgs),
    /// Run and certify each world with the independent judge; exit 0 only if all are certified.
    Certify {
        /// World files.
        #[arg(required = true)]
        worlds: Vec<PathBuf>,
        /// Print the certificates as JSON.
        #[arg(long)]
        json: bool,
        /// Also write a JUnit XML report: one testcase per world, a failure with its first
        /// violation and notes.
        #[arg(long, value_name = "FILE")]
        junit: Option<PathBuf>,
        /// Run worlds that violate the method's assumptions (they are not certified: their
        /// guarantee is void).
        #[arg(long)]
        unchecked: bool,
        /// Threads for the bodies' controllers at each sample of a run, 1..=256 (worlds also
        /// run side by side); the certificates are the same on any number.
        #[arg(long, value_name = "N", default_value_t = 1, value_parser = cli::run::threads_arg())]
        threads: usize,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Run a world with vcz, cbf-model and nominal, and print reach, clearance and verdict.
    Compare {
        /// The world file.
        world: PathBuf,
        /// Print the rows as JSON.
        #[arg(long)]
        json: bool,
        /// Run even if the world violates the method's assumptions.
        #[arg(long)]
        unchecked: bool,
        /// Instead, run the VCZ controller with each of these obstacle models (e.g.
        /// `ball,shape`) through the same judge; the world's assumptions are checked per model.
        #[arg(long, value_enum, value_delimiter = ',')]
        obstacles: Vec<ObstaclesArg>,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Search the confinement gains for the largest certified fraction of the world's
    /// campaign; write the tuned world to a new file and print before and after.
    Tune {
        /// The world file (its `[stress]` ranges, or the world as written if it has none).
        world: PathBuf,
        /// Where to write the tuned world (default WORLD with `.tuned.toml`); never the
        /// world file itself, and never over an existing file.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Candidates scored, the original included.
        #[arg(long, default_value_t = 48, value_parser = clap::value_parser!(u64).range(1..=100_000))]
        budget: u64,
        /// Episodes per candidate, on the tuning seed.
        #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
        runs: u64,
        /// The tuning seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// The evaluation seed (must differ from --seed).
        #[arg(long, default_value_t = 2)]
        eval_seed: u64,
        /// Episodes of each evaluation (before and after), on the evaluation seed.
        #[arg(long, default_value_t = 400, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
        eval_runs: u64,
        /// Skip the assumption check of the world as written.
        #[arg(long)]
        unchecked: bool,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Tabulate the pre-flight warnings against run outcomes, over world files and sampled
    /// campaign episodes (the README's warning-versus-outcome table).
    Calibrate {
        /// World files, each run once as it is written.
        worlds: Vec<PathBuf>,
        /// Worlds with a `[stress]` table whose episodes are sampled too.
        #[arg(long)]
        campaign: Vec<PathBuf>,
        /// Episodes per campaign world.
        #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
        runs: u64,
        /// Campaign seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Also list each case that failed without a warning.
        #[arg(long)]
        gaps: bool,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// The versioned benchmark suite: score a controller (`run`), join shards (`merge`),
    /// set two cards side by side (`compare`).
    #[command(subcommand)]
    Suite(cli::suite::SuiteCommand),
    /// Parse, validate and check the paper's assumptions and `vcz run`'s limits; non-zero
    /// exit on any violation.
    Check {
        /// World files.
        #[arg(required = true)]
        worlds: Vec<PathBuf>,
        /// Treat pre-flight warnings (force budget, gain window, sampling margin, rate, detour) as
        /// errors.
        #[arg(long)]
        strict: bool,
        #[command(flatten)]
        limits: LimitArgs,
    },
}

fn main() -> ExitCode {
    // Piping into `head` must end the process quietly, as other command-line tools do, rather
    // than panic in `println!` on a closed stdout: restore the default SIGPIPE action that the
    // Rust runtime ignores.
    #[cfg(unix)]
    // SAFETY: called first thing in `main`, before any thread exists; SIG_DFL is a valid action.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage_error(e),
    };
    let json = cli.command.json();
    match dispatch(cli.command) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            if let Some(command) = json {
                println!("{}", app::json::error(command, &e.to_string()));
            }
            ExitCode::from(app::exit::BAD_INPUT)
        }
    }
}

/// A command line clap refuses: its message on stderr and, under `--json`, the same fact as
/// one JSON object on stdout (exit 2). Help and version print as usual.
fn usage_error(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion)
        || matches!(
            e.kind(),
            ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
        )
    {
        e.exit();
    }
    let args: Vec<String> = std::env::args().collect();
    let _ = e.print();
    if args.iter().any(|a| a == "--json") {
        let command = args.get(1).map_or("vcz", String::as_str);
        let rendered = e.render().to_string();
        let first = rendered.lines().next().unwrap_or_default();
        let message = first.strip_prefix("error: ").unwrap_or(first);
        println!("{}", app::json::error(command, message));
    }
    ExitCode::from(app::exit::BAD_INPUT)
}

impl Command {
    /// The command's name when it was asked for `--json` (its errors then print as JSON).
    fn json(&self) -> Option<&'static str> {
        match self {
            Command::Run(a) if a.json => Some("run"),
            Command::Compare { json: true, .. } => Some("compare"),
            Command::Certify { json: true, .. } => Some("certify"),
            _ => None,
        }
    }
}

fn dispatch(command: Command) -> Result<ExitCode, AppError> {
    match command {
        Command::Run(a) => run(a),
        Command::Plot { dir } => plot(&dir),
        Command::Replay { dir } => replay(&dir),
        Command::Stress(a) => Ok(cli::stress::stress(a)),
        Command::Merge(a) => Ok(cli::stress::merge(a)),
        Command::Falsify(a) => Ok(cli::stress::falsify(a)),
        Command::Suite(c) => cli::suite::suite(c),
        Command::Certify {
            worlds,
            json,
            junit,
            unchecked,
            threads,
            limits,
        } => certify(
            &worlds,
            json,
            junit.as_deref(),
            (unchecked, threads),
            &limits,
        ),
        Command::Compare {
            world,
            json,
            obstacles,
            limits,
            ..
        } if !obstacles.is_empty() => compare_models(&world, json, obstacles, &limits),
        Command::Compare {
            world,
            json,
            unchecked,
            obstacles: _,
            limits,
        } => compare(&world, json, unchecked, &limits),
        Command::Tune {
            world,
            out,
            budget,
            runs,
            seed,
            eval_seed,
            eval_runs,
            unchecked,
            limits,
        } => cli::world::tune(cli::world::TuneArgs {
            world,
            out,
            opts: vcz::stress::tune::Options {
                budget: usize::try_from(budget).unwrap_or(usize::MAX),
                runs,
                seed,
                eval_seed,
                eval_runs,
                limits: limits.limits(),
            },
            unchecked,
        }),
        Command::Calibrate {
            worlds,
            campaign,
            runs,
            seed,
            gaps,
            limits,
        } => cli::world::calibrate(&worlds, &campaign, runs, seed, gaps, limits),
        Command::Check {
            worlds,
            strict,
            limits,
        } => Ok(cli::world::check(&worlds, strict, &limits)),
    }
}
