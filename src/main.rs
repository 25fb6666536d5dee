//! The `vcz` command line: a thin layer over the library (see `vcz --help`).

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use vcz::app::{self, AppError};
use vcz::sim::{ControllerKind, RunOptions};

mod cli;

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
    Run {
        /// The world file.
        world: PathBuf,
        /// Output folder (default out/<world name>/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print the summary JSON instead of the readable summary.
        #[arg(long)]
        json: bool,
        /// Seed override.
        #[arg(long)]
        seed: Option<u64>,
        /// Run even if the world violates the method's assumptions.
        #[arg(long)]
        unchecked: bool,
        /// Also draw the figures (PNG and SVG) next to the trace.
        #[arg(long)]
        plot: bool,
        /// Which controller drives the body.
        #[arg(long, value_enum, default_value_t = ControllerArg::Vcz)]
        controller: ControllerArg,
        /// Replay episode I of the world's stress campaign (seeded by --seed) with its trace,
        /// into out/<name>/stress-episode-I/.
        #[arg(long, value_name = "I", conflicts_with = "eval")]
        episode: Option<u64>,
        /// Replay evaluation K of `vcz falsify` (as its printed command gives it), into
        /// out/<name>/falsify-eval-K/.
        #[arg(long, value_name = "K")]
        eval: Option<u64>,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Draw the figures of a finished run (reads DIR/trace.csv, summary.json, world.toml).
    Plot {
        /// A run's output folder.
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
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Parse, validate and check the paper's assumptions; non-zero exit on any violation.
    Check {
        /// World files.
        #[arg(required = true)]
        worlds: Vec<PathBuf>,
    },
}

/// `--controller` values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum ControllerArg {
    /// VCZ-CBF (the method under test).
    Vcz,
    /// Goal seeking with no barrier.
    Nominal,
    /// CBF-QP on an assumed unit-mass double integrator, no confinement.
    CbfModel,
}

impl From<ControllerArg> for ControllerKind {
    fn from(c: ControllerArg) -> Self {
        match c {
            ControllerArg::Vcz => ControllerKind::Vcz,
            ControllerArg::Nominal => ControllerKind::Nominal,
            ControllerArg::CbfModel => ControllerKind::CbfModel,
        }
    }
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
    let cli = Cli::parse();
    match dispatch(cli.command) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(cli::exit::BAD_INPUT)
        }
    }
}

fn dispatch(command: Command) -> Result<ExitCode, AppError> {
    match command {
        Command::Run {
            world,
            out,
            json,
            seed,
            unchecked,
            plot,
            controller,
            episode,
            eval,
            limits,
        } => run(RunArgs {
            world,
            out,
            json,
            seed,
            unchecked,
            plot,
            controller,
            episode,
            eval,
            limits,
        }),
        Command::Plot { dir } => {
            for f in vcz::report::plot::plot_dir(&dir)? {
                println!("wrote {}", f.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Replay { dir } => {
            let f = vcz::report::replay::write_replay(&dir)?;
            println!("wrote {}", f.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Stress(a) => cli::stress::stress(a),
        Command::Merge(a) => cli::stress::merge(a),
        Command::Falsify(a) => cli::stress::falsify(a),
        Command::Certify {
            worlds,
            json,
            limits,
        } => {
            let rows = app::certify_all(&worlds, limits.limits());
            if json {
                println!("{}", app::certify_json(&rows));
            } else {
                print!("{}", app::certify_table(&rows));
            }
            Ok(cli::claim(rows.iter().all(|r| r.certified())))
        }
        Command::Compare {
            world,
            json,
            limits,
        } => {
            let w = app::load_checked(&world, false)?;
            let rows = app::compare(&w, limits.limits())?;
            if json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&rows).unwrap_or_default()
                );
            } else {
                print!("{}", app::compare_table(&w, &rows));
            }
            // The claim under test is the method's: the vcz row is certified.
            let vcz = rows
                .iter()
                .find(|r| r.controller == ControllerKind::Vcz.name());
            Ok(cli::claim(
                vcz.is_some_and(|r| vcz::check_certified(&r.summary).is_ok()),
            ))
        }
        Command::Check { worlds } => Ok(check(&worlds)),
    }
}

/// `vcz run`'s arguments.
struct RunArgs {
    world: PathBuf,
    out: Option<PathBuf>,
    json: bool,
    seed: Option<u64>,
    unchecked: bool,
    plot: bool,
    controller: ControllerArg,
    episode: Option<u64>,
    eval: Option<u64>,
    limits: LimitArgs,
}

/// `vcz run`: one world (or a campaign point with `--episode`/`--eval`) into its folder.
fn run(a: RunArgs) -> Result<ExitCode, AppError> {
    let RunArgs {
        world,
        out,
        json,
        seed,
        unchecked,
        plot,
        controller,
        episode,
        eval,
        limits,
    } = a;
    let limits = limits.limits();
    let origin = match (episode, eval) {
        (Some(i), _) => Some(app::Origin::StressEpisode(i)),
        (None, Some(k)) => Some(app::Origin::FalsifyEval(k)),
        (None, None) => None,
    };
    if let Some(origin) = origin {
        let show = app::replay::ReplayShow { json, plot };
        let (holds, report) =
            app::replay::replay(&world, seed, origin, out, unchecked, show, limits)?;
        print!("{report}");
        return Ok(cli::claim(holds));
    }
    let w = app::load_checked(&world, unchecked)?;
    let options = RunOptions {
        record_trace: true,
        seed,
        controller: controller.into(),
        limits,
        ..RunOptions::default()
    };
    let mut result = app::run_world(&w, &options)?;
    let dir = match out {
        Some(d) => d,
        None => app::default_out(&w)?,
    };
    let bytes = app::world_bytes(&w)?;
    let id = app::run_id(&bytes, result.summary.seed, app::Origin::Run, &options);
    app::write_results(&dir, &bytes, &mut result, &id, &[])?;
    if plot {
        for f in vcz::report::plot::plot_dir(&dir)? {
            println!("  wrote {}", f.display());
        }
    }
    if json {
        println!("{}", app::summary_json(&result));
    } else {
        print!("{}", result.summary.to_text());
        println!(
            "  wrote {}/trace.csv, summary.json, world.toml and manifest.json",
            dir.display()
        );
    }
    Ok(cli::claim(vcz::check_certified(&result.summary).is_ok()))
}

/// `vcz check`: each world's violations in words; non-zero exit on any.
fn check(worlds: &[PathBuf]) -> ExitCode {
    let mut bad = false;
    for (path, res) in app::check(worlds) {
        match res {
            Ok(v) if v.is_empty() => println!("{}: ok", path.display()),
            Ok(v) => {
                bad = true;
                println!("{}: {} violation(s)", path.display(), v.len());
                for x in v {
                    println!("  - {x}");
                }
            }
            Err(e) => {
                bad = true;
                println!("{e}");
            }
        }
    }
    if bad {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
