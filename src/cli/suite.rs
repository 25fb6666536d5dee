//! `vcz suite run|merge|compare`: the versioned benchmark suite's score cards, printed.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use vcz::app::AppError;
use vcz::suite::{self, Card, Suite, SuiteController, SuiteError};

/// `vcz suite` subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum SuiteCommand {
    /// Run every benchmark ID's fixed campaign with one controller and write its score card
    /// (card.json, card.md, card.xml) and timing.json.
    Run {
        /// The suite folder (its name is its version).
        #[arg(long, default_value = "suite/2027.1")]
        suite: PathBuf,
        /// Output folder: one campaign folder per ID, and the card.
        #[arg(long)]
        out: PathBuf,
        /// The controller scored.
        #[arg(long, value_enum, default_value_t = super::run::ControllerArg::Vcz)]
        controller: super::run::ControllerArg,
        /// Worker threads, 1..=256 (default: all cores).
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..=256))]
        jobs: Option<u64>,
        /// Run only the episodes i with i mod N == K of every ID (join with `vcz suite merge`).
        #[arg(long, value_name = "K/N")]
        shard: Option<vcz::stress::Shard>,
        /// Only the quick subset (the IDs marked `quick`).
        #[arg(long)]
        quick: bool,
    },
    /// Join shards of one suite run into one card.
    Merge {
        /// The suite folder.
        #[arg(long, default_value = "suite/2027.1")]
        suite: PathBuf,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// The shards' folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// The shards ran the quick subset.
        #[arg(long)]
        quick: bool,
    },
    /// Two score cards side by side, with the IDs where their certified counts differ.
    Compare {
        /// A card.json.
        a: PathBuf,
        /// Another card.json.
        b: PathBuf,
    },
}

fn suite_error(e: SuiteError) -> AppError {
    AppError::Input {
        path: PathBuf::from("suite"),
        message: e.to_string(),
    }
}

fn print_card(card: &Card, out: &std::path::Path) -> ExitCode {
    print!("{}", card.markdown());
    println!(
        "  wrote {}/card.json, card.md, card.xml and timing.json",
        out.display()
    );
    ExitCode::SUCCESS
}

/// Runs a `vcz suite` subcommand. A suite run exits 0 when it scored (whatever the score):
/// the card, not the exit code, is its result.
pub fn suite(command: SuiteCommand) -> Result<ExitCode, AppError> {
    static STOP: AtomicBool = AtomicBool::new(false);
    match command {
        SuiteCommand::Run {
            suite,
            out,
            controller,
            jobs,
            shard,
            quick,
        } => {
            let s = Suite::load(&suite).map_err(suite_error)?;
            let opts = suite::RunOptions {
                out: out.clone(),
                controller: SuiteController::Builtin(controller.into()),
                jobs: jobs.map(|j| j as usize),
                shard,
                quick,
                progress: false,
            };
            let _ = ctrlc::set_handler(|| STOP.store(true, std::sync::atomic::Ordering::SeqCst));
            let card = suite::run(&s, &opts, &STOP).map_err(suite_error)?;
            Ok(print_card(&card, &out))
        }
        SuiteCommand::Merge {
            suite,
            out,
            dirs,
            quick,
        } => {
            let s = Suite::load(&suite).map_err(suite_error)?;
            let card = suite::merge(&s, &dirs, &out, quick).map_err(suite_error)?;
            Ok(print_card(&card, &out))
        }
        SuiteCommand::Compare { a, b } => {
            let a = Card::load(&a).map_err(suite_error)?;
            let b = Card::load(&b).map_err(suite_error)?;
            print!("{}", suite::card::compare(&a, &b));
            Ok(ExitCode::SUCCESS)
        }
    }
}
