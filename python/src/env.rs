//! The Gymnasium environment's Rust half: one body's episode stepped by the policy's action
//! ([`Env`]); the facts of a step as the `info` dict every environment returns ([`info`]).

use crate::core::{Core, End};
use crate::err;
use crate::world::World;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use vcz::report::summary::GuaranteeStatus;
use vcz::sim::{PairFacts, StepFacts};

/// Body `i`'s facts as a step's `info`: the judge's so far, and for a fleet the pair judge's
/// (`pair_touched`: body `i` is one of the first pair found touching).
pub fn info<'py>(
    py: Python<'py>,
    f: &StepFacts,
    pair: Option<PairFacts>,
    i: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(intern!(py, "t"), f.t)?;
    d.set_item(intern!(py, "proven_clearance"), f.judge.proven_clearance)?;
    d.set_item(intern!(py, "swept_bound"), f.judge.last_swept)?;
    d.set_item(intern!(py, "xi1"), f.xi1)?;
    d.set_item(intern!(py, "xi2"), f.xi2)?;
    d.set_item(intern!(py, "guarantee"), f.guarantee.as_str())?;
    d.set_item(
        intern!(py, "guarantee_holds"),
        f.guarantee == GuaranteeStatus::Intact,
    )?;
    d.set_item(intern!(py, "touched"), f.judge.violated)?;
    if let Some(p) = pair {
        d.set_item(intern!(py, "pair_clearance"), p.proven_clearance)?;
        d.set_item(intern!(py, "pair_swept_bound"), p.proven_swept)?;
        let mine = p.touched.is_some_and(|(a, b)| a == i || b == i);
        d.set_item(intern!(py, "pair_touched"), mine)?;
    }
    Ok(d)
}

/// Adds the end of the episode to an `info`: the verdict, run id and `summary.json` text.
pub fn end_info(d: &Bound<'_, PyDict>, end: &End) -> PyResult<()> {
    let (verdict, id, summary) = end;
    let py = d.py();
    d.set_item(intern!(py, "verdict"), verdict)?;
    d.set_item(intern!(py, "run_id"), id)?;
    d.set_item(intern!(py, "summary_json"), summary)
}

/// What a step returns: `(observation, reward, terminated, info)`.
type Stepped<'py> = (Bound<'py, PyArray1<f64>>, f64, bool, Bound<'py, PyDict>);

/// One environment of one body (`vcz.gym.VczEnv` wraps it).
#[pyclass(module = "vcz._vcz", unsendable)]
pub struct Env {
    core: Core,
}

impl Env {
    fn obs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let obs = PyArray1::<f64>::zeros(py, self.core.dim(), false);
        // SAFETY: `obs` was just made by NumPy, contiguous, and nothing else holds it yet.
        if let Ok(o) = unsafe { obs.as_slice_mut() } {
            self.core.observe(o);
        }
        obs
    }
}

#[pymethods]
impl Env {
    #[new]
    #[pyo3(signature = (world, filter = false, action_high = 1.0, out = None))]
    fn new(world: &World, filter: bool, action_high: f64, out: Option<PathBuf>) -> PyResult<Env> {
        let n = world.fleet().body_count();
        if n != 1 {
            return Err(err(format!(
                "{}: VczEnv drives one body; this world has {n} (vcz.pettingzoo.VczParallelEnv \
                 drives every body of a fleet)",
                world.path().display()
            )));
        }
        Ok(Env {
            core: Core::new(world, filter, action_high, out).map_err(err)?,
        })
    }

    /// The observation's length.
    #[getter]
    fn dim(&self) -> usize {
        self.core.dim()
    }

    /// Starts an episode; returns its first observation.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.core.reset(seed).map_err(err)?;
        Ok(self.obs(py))
    }

    /// Up to `n` steps with one `action`, all in Rust (no Python between them): the Rust
    /// step's own cost, for `python/bench/`. Returns the steps taken (fewer at the end).
    fn advance(&mut self, n: usize, action: [f64; 2]) -> PyResult<usize> {
        for k in 0..n {
            if !self.core.running() {
                return Ok(k);
            }
            self.core.step(&[Some(action)]).map_err(err)?;
        }
        Ok(n)
    }

    /// One step: `(observation, reward, terminated, info)`.
    fn step<'py>(&mut self, py: Python<'py>, action: [f64; 2]) -> PyResult<Stepped<'py>> {
        let (done, end) = self.core.step(&[Some(action)]).map_err(err)?;
        let d = info(py, &self.core.facts()[0], None, 0)?;
        if let Some(e) = &end {
            end_info(&d, e)?;
        }
        Ok((self.obs(py), self.core.rewards()[0], done, d))
    }
}
