//! A run's result folder: one run id over its inputs, written as one set, read back only whole.

use super::AppError;
use crate::report::set::{self, Fnv, SetWriter};
use crate::report::summary::Summary;
use crate::report::trace::{CsvTrace, Pick, TraceSink};
use crate::sim::{RunOptions, RunResult};
use crate::world::{World, name_problem};
use std::path::{Path, PathBuf};

/// What produced a result folder, for its run id.
#[derive(Clone, Copy, Debug)]
pub enum Origin {
    /// `vcz run WORLD`.
    Run,
    /// `vcz run WORLD --episode I`: stress episode I.
    StressEpisode(u64),
    /// `vcz run WORLD --eval K`: falsify evaluation K.
    FalsifyEval(u64),
}

/// The run id: FNV-1a 64 over the world file's bytes, the seed, the episode and the options,
/// so that files from two different runs never carry the same stamp.
pub fn run_id(world_bytes: &[u8], seed: u64, origin: Origin, options: &RunOptions) -> String {
    let mut h = Fnv::default();
    h.part(b"vcz-run-1")
        .part(world_bytes)
        .part(&seed.to_le_bytes())
        .part(format!("{origin:?}").as_bytes())
        .part(options.controller.name().as_bytes())
        .part(format!("{:?}", options.controller).as_bytes())
        .part(format!("{:?}", options.imperfections).as_bytes())
        .part(&options.limits.max_steps.to_le_bytes())
        .part(&[u8::from(options.record_trace)]);
    // Only a non-default trace choice adds a part, so other run ids are as they were.
    if options.trace_distances != crate::report::trace::Distances::All {
        h.part(format!("trace-distances {:?}", options.trace_distances).as_bytes());
    }
    if let Some(p) = &options.trace_obstacles {
        h.part(format!("trace-obstacles {:?}", p.obstacles()).as_bytes());
    }
    // Only a user's controller adds a part, so built-in run ids are as they were.
    if let Some(f) = &options.factory {
        h.part(b"factory").part(f.name().as_bytes());
    }
    h.hex()
}

/// The default output folder `out/<world name>/`; the name was checked when the world was
/// read, and is checked again here for worlds built in code.
pub fn default_out(world: &World) -> Result<PathBuf, AppError> {
    match name_problem(&world.name) {
        Some(message) => Err(AppError::Input {
            path: world.source.clone(),
            message,
        }),
        None => Ok(PathBuf::from("out").join(&world.name)),
    }
}

/// The summary as pretty JSON.
pub fn summary_json(result: &RunResult) -> String {
    serde_json::to_string_pretty(&result.summary)
        .unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
}

/// Stamps `result` with `run_id` and writes `trace.csv` (if any), `summary.json`, the world
/// (`world_toml`, so `vcz plot DIR` and `vcz replay DIR` need nothing else) and `extra` into
/// `dir` as one set with its `manifest.json`, replacing an older result folder there.
pub fn write_results(
    dir: &Path,
    world_toml: &[u8],
    result: &mut RunResult,
    run_id: &str,
    extra: &[(&str, &[u8])],
) -> Result<(), AppError> {
    result.summary.run_id = Some(run_id.to_string());
    let trace = result.trace.as_ref().map(|t| t.to_csv());
    let summary = summary_json(result);
    let mut files: Vec<(&str, &[u8])> = vec![("world.toml", world_toml)];
    if let Some(t) = &trace {
        files.push(("trace.csv", t.as_bytes()));
    }
    files.push(("summary.json", summary.as_bytes()));
    files.extend_from_slice(extra);
    set::write_set(dir, run_id, &files)?;
    Ok(())
}

/// Extra files of a set, made from the run's summary (an episode's `episode.json`).
pub type Extra = Vec<(&'static str, Vec<u8>)>;

/// Runs into the result folder `dir` as one set, streaming `trace.csv` row by row into the
/// set's temporary folder (hashed and counted as it is written, so memory stays flat in the
/// horizon), then `summary.json` (stamped `run_id`) and `extra(summary)`, and renames the set
/// into place. Files are listed as [`write_results`] lists them: `world.toml`, `trace.csv`,
/// `summary.json`, extras. A failed run leaves no set and no temporary folder; a plant error
/// is a finished run whose trace ends at the failing step.
pub fn run_to_set(
    dir: &Path,
    world_toml: &[u8],
    run_id: &str,
    run: impl FnOnce(&mut dyn TraceSink) -> Result<Summary, AppError>,
    extra: impl FnOnce(&Summary) -> Extra,
) -> Result<RunResult, AppError> {
    run_to_set_picked(dir, (world_toml, run_id), None, run, extra)
}

/// [`run_to_set`] with only `pick`'s obstacles' columns in `trace.csv` (`None`: all).
pub fn run_to_set_picked(
    dir: &Path,
    (world_toml, run_id): (&[u8], &str),
    pick: Option<&Pick>,
    run: impl FnOnce(&mut dyn TraceSink) -> Result<Summary, AppError>,
    extra: impl FnOnce(&Summary) -> Extra,
) -> Result<RunResult, AppError> {
    let mut set = SetWriter::begin(dir, run_id)?;
    set.file("world.toml", world_toml)?;
    let csv = CsvTrace::new(set.stream("trace.csv")?, dir.join("trace.csv"));
    let mut csv = csv.with_pick(pick.cloned());
    let mut summary = run(&mut csv)?;
    set.add(csv.finish()?)?;
    summary.run_id = Some(run_id.to_string());
    let mut result = RunResult {
        summary,
        trace: None,
    };
    set.file("summary.json", summary_json(&result).as_bytes())?;
    for (name, bytes) in extra(&result.summary) {
        set.file(name, &bytes)?;
    }
    set.finish()?;
    result.summary.run_id = Some(run_id.to_string());
    Ok(result)
}
