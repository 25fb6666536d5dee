//! `vcz._vcz`: the Rust half of the Python package. Every command goes through `vcz::app`
//! as the CLI's do, so a run from Python writes the bytes `vcz run` writes; the pure-Python
//! half (`python/vcz/`) wraps these functions in classes (`Summary`, `RunResult`, the
//! Gymnasium environments, the PettingZoo one).
//!
//! Errors: one exception class, `vcz.VczError`, whose message is the CLI's (file and line of
//! a bad world file included). A Python controller's own exception is raised as it was,
//! chained to a `VczError` naming the sample where it happened.

mod core;
mod env;
mod owned;
mod parallel;
mod pyctl;
mod trace;
mod vecenv;
mod world;

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use std::path::PathBuf;
use vcz::app::{self, AppError};
use vcz::sim::RunOptions;
use vcz::stress::{Subject, campaign, folder::Start};
use world::World;

create_exception!(
    _vcz,
    VczError,
    PyException,
    "A vcz error: a bad world file, a run refused or failed, a controller that raised."
);

/// The error as the CLI words it.
pub(crate) fn err(e: impl std::fmt::Display) -> PyErr {
    VczError::new_err(e.to_string())
}

/// Loads any world file (one body or several), refusing it if it breaks the method's
/// premises unless `unchecked`, as `vcz run` does.
#[pyfunction]
#[pyo3(signature = (path, unchecked = false))]
fn load(path: PathBuf, unchecked: bool) -> PyResult<World> {
    World::load(path, unchecked)
}

/// Runs `world` as `vcz run` does; returns `(summary_json, (header, values, qp_status,
/// qp_path))`, the trace's numeric columns as one `rows x columns` array. With `out`, the
/// result set (`world.toml`, `trace.csv`, `summary.json`, `manifest.json`) is written there
/// as `vcz run --out` writes it, under the same run id.
#[pyfunction]
#[pyo3(signature = (world, controller = None, kind = "vcz", seed = None, out = None))]
fn run<'py>(
    py: Python<'py>,
    world: &World,
    controller: Option<Py<PyAny>>,
    kind: &str,
    seed: Option<u64>,
    out: Option<PathBuf>,
) -> PyResult<(String, trace::Columns<'py>)> {
    let python = controller.map(pyctl::factory);
    let mut options = RunOptions {
        record_trace: true,
        seed,
        controller: world::kind(kind)?,
        ..RunOptions::default()
    };
    if let Some((f, _)) = &python {
        options.factory = Some(f.clone());
    }
    let fleet = world.fleet();
    let result = py.detach(|| trace::run(fleet, &options, out.as_deref()));
    if let Some((_, raised)) = &python {
        pyctl::raise_caught(py, raised)?;
    }
    let (summary, tr) = result.map_err(err)?;
    let json = serde_json::to_string_pretty(&summary).map_err(err)?;
    Ok((json, trace::columns(py, &tr)?))
}

/// `vcz certify PATHS`: each world's row (`certify --json`'s), as one JSON text.
#[pyfunction]
#[pyo3(signature = (paths, unchecked = false))]
fn certify(py: Python<'_>, paths: Vec<PathBuf>, unchecked: bool) -> String {
    let limits = vcz::sim::Limits::default();
    let rows = py.detach(|| app::certify_all_with(&paths, limits, unchecked));
    app::certify_json(&rows)
}

/// `vcz stress WORLD`: the campaign's `campaign.json`, as JSON text; its episodes are in
/// `out` (default `out/<world name>/stress`).
#[pyfunction]
#[pyo3(signature = (world, runs = None, seed = None, jobs = None, out = None, controller = None))]
fn stress(
    py: Python<'_>,
    world: &World,
    runs: Option<u64>,
    seed: Option<u64>,
    jobs: Option<usize>,
    out: Option<PathBuf>,
    controller: Option<Py<PyAny>>,
) -> PyResult<String> {
    let subject = Subject::of(world.fleet().clone());
    subject.require_spec().map_err(err)?;
    let base = subject.first();
    let out = match out {
        Some(d) => d,
        None => app::default_out(base).map_err(err)?.join("stress"),
    };
    let python = controller.map(pyctl::factory);
    let opts = campaign::Options {
        runs: runs.or(subject.spec().and_then(|s| s.runs)).unwrap_or(100),
        seed: seed.unwrap_or(base.seed),
        jobs,
        shard: None,
        out,
        progress: false,
        keep_traces: false,
        world_file: world.path().display().to_string(),
        unchecked: world.unchecked(),
        limits: vcz::sim::Limits::default(),
        start: Start::Force,
        controller: python.as_ref().map(|(f, _)| f.clone()),
    };
    let never = std::sync::atomic::AtomicBool::new(false);
    let report = py.detach(|| campaign::run_subject(&subject, &opts, &never));
    if let Some((_, raised)) = &python {
        pyctl::raise_caught(py, raised)?;
    }
    let report = report.map_err(|e| err(AppError::from(e)))?;
    serde_json::to_string_pretty(&report).map_err(err)
}

#[pymodule]
fn _vcz(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("VczError", m.py().get_type::<VczError>())?;
    m.add_class::<World>()?;
    m.add_class::<env::Env>()?;
    m.add_class::<vecenv::VecEnv>()?;
    m.add_class::<parallel::ParallelEnv>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(certify, m)?)?;
    m.add_function(wrap_pyfunction!(stress, m)?)?;
    Ok(())
}
