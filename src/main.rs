//! The `vcz` command line: a thin layer over the library (see `vcz --help`).

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use vcz::app::{self, AppError};
use vcz::sim::RunOptions;

#[derive(Parser)]
#[command(name = "vcz", version, about = "VCZ-CBF testbed: run, check and certify worlds")]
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
    /// Parse, validate and check the paper's assumptions; non-zero exit on any violation.
    Check {
        /// World files.
        #[arg(required = true)]
        worlds: Vec<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match dispatch(cli.command) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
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
        } => {
            let w = app::load_checked(&world, unchecked)?;
            let options = RunOptions {
                record_trace: true,
                seed,
                ..RunOptions::default()
            };
            let result = app::run_world(&w, &options)?;
            let dir = out.unwrap_or_else(|| app::default_out(&w));
            app::write_results(&dir, &w, &result)?;
            if plot {
                for f in vcz::report::plot::plot_dir(&dir)? {
                    println!("  wrote {}", f.display());
                }
            }
            if json {
                println!("{}", app::summary_json(&result));
            } else {
                print!("{}", result.summary.to_text());
                println!("  wrote {}/trace.csv and summary.json", dir.display());
            }
            Ok(ExitCode::SUCCESS)
        }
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
        Command::Check { worlds } => {
            let mut bad = false;
            for (path, res) in app::check(&worlds) {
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
            Ok(if bad { ExitCode::FAILURE } else { ExitCode::SUCCESS })
        }
    }
}
