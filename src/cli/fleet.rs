//! `vcz run` on a multi-body world: one result folder (and its figures with `--plot`), the
//! summary in words or JSON.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use vcz::app::{self, AppError};
use vcz::sim::RunOptions;

/// Runs the fleet at `path` into `out` (default `out/<name>/`) and prints its summary.
pub fn run(
    path: &Path,
    out: Option<PathBuf>,
    (json, plot): (bool, bool),
    unchecked: bool,
    options: &RunOptions,
) -> Result<ExitCode, AppError> {
    let fleet = app::fleet::load_checked(path, unchecked)?;
    let dir = match out {
        Some(d) => d,
        None => app::default_out(&fleet.bodies[0])?,
    };
    let bytes = std::fs::read(path).map_err(|source| {
        AppError::World(vcz::world::WorldError::Io {
            path: path.to_path_buf(),
            source,
        })
    })?;
    let seed = options.seed.unwrap_or(fleet.seed());
    let id = app::run_id(&bytes, seed, app::Origin::Run, options);
    let summary = app::fleet::run_to_set(&dir, &bytes, &id, &fleet, options)?;
    let holds = summary.certified();
    let figures = if plot {
        vcz::report::plot::plot_dir(&dir)?
    } else {
        Vec::new()
    };
    if json {
        let (code, text) = app::json::run(&summary, &dir, &figures);
        println!("{text}");
        return Ok(ExitCode::from(code));
    } else {
        for f in &figures {
            println!("  wrote {}", f.display());
        }
        print!("{}", summary.to_text());
        println!(
            "  wrote {}/trace.csv, summary.json, world.toml and manifest.json",
            dir.display()
        );
    }
    Ok(app::claim(holds))
}
