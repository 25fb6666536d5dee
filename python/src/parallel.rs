//! The PettingZoo parallel environment's Rust half: every body of a fleet an agent, all of
//! them stepped together by one call (`vcz.pettingzoo.VczParallelEnv` wraps it).

use crate::core::{Core, End};
use crate::env::{end_info, info};
use crate::err;
use crate::world::World;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// A fleet's episode, one agent a body (a one-body world is one agent).
#[pyclass(module = "vcz._vcz", unsendable)]
pub struct ParallelEnv {
    core: Core,
}

/// What a step returns: observations (agents x dim), rewards, whether the episode ended,
/// each agent's `info`.
type Stepped<'py> = (
    Bound<'py, PyArray2<f64>>,
    Vec<f64>,
    bool,
    Vec<Bound<'py, PyDict>>,
);

/// What a reset returns: observations (agents x dim) and each agent's `info`.
type Started<'py> = (Bound<'py, PyArray2<f64>>, Vec<Bound<'py, PyDict>>);

impl ParallelEnv {
    fn obs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (n, dim) = (self.core.bodies(), self.core.dim());
        let mut obs = vec![0.0; n * dim];
        self.core.observe(&mut obs);
        PyArray1::from_vec(py, obs).reshape([n, dim])
    }

    fn infos<'py>(&self, py: Python<'py>, end: Option<&End>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let pair = self.core.pair();
        let mut out = Vec::with_capacity(self.core.bodies());
        for (i, f) in self.core.facts().iter().enumerate() {
            let d = info(py, f, pair, i)?;
            if let Some(e) = end {
                end_info(&d, e)?;
            }
            out.push(d);
        }
        Ok(out)
    }
}

#[pymethods]
impl ParallelEnv {
    #[new]
    #[pyo3(signature = (world, filter = false, action_high = 1.0, out = None))]
    fn new(
        world: &World,
        filter: bool,
        action_high: f64,
        out: Option<PathBuf>,
    ) -> PyResult<ParallelEnv> {
        Ok(ParallelEnv {
            core: Core::new(world, filter, action_high, out).map_err(err)?,
        })
    }

    /// The agents: the bodies' labels, in file order.
    #[getter]
    fn agents(&self) -> Vec<String> {
        self.core.fleet().labels.clone()
    }

    /// An agent's observation length.
    #[getter]
    fn dim(&self) -> usize {
        self.core.dim()
    }

    /// Starts an episode; returns every agent's first observation and `info`.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> PyResult<Started<'py>> {
        self.core.reset(seed).map_err(err)?;
        Ok((self.obs(py)?, self.infos(py, None)?))
    }

    /// One step of every agent, agent `i` with `actions[i]` (`None`: the world's own law,
    /// zero input unfiltered, the nominal law filtered).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: Vec<Option<[f64; 2]>>,
    ) -> PyResult<Stepped<'py>> {
        let (done, end) = self.core.step(&actions).map_err(err)?;
        let infos = self.infos(py, end.as_ref())?;
        Ok((self.obs(py)?, self.core.rewards().to_vec(), done, infos))
    }
}
