//! N one-body environments stepped in one call, the GIL released, on a pool of threads
//! (`vcz.gym.VczVectorEnv` wraps it). Each episode is stepped by one thread at a time and
//! owns all it touches, so the results are those of stepping them one after another, bit for
//! bit, whatever the number of threads (pytest compares).

use crate::core::{Core, End};
use crate::err;
use crate::world::World;
use numpy::{
    Element, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods,
};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use std::borrow::Cow;
use vcz::report::summary::GuaranteeStatus;

/// A fresh array of `n` values (made by NumPy and filled here: no Rust buffer behind it).
fn column<'py, T: Element>(
    py: Python<'py>,
    n: usize,
    values: impl Iterator<Item = T>,
) -> Bound<'py, PyArray1<T>> {
    let a = PyArray1::<T>::zeros(py, n, false);
    // SAFETY: `a` was just made by NumPy, contiguous, and nothing else holds it yet.
    if let Ok(s) = unsafe { a.as_slice_mut() } {
        s.iter_mut().zip(values).for_each(|(x, v)| *x = v);
    }
    a
}

/// One environment's step, besides its observation row.
#[derive(Clone, Copy, Default)]
struct Row {
    reward: f64,
    done: bool,
    /// `proven_clearance`, `swept_bound`, `xi1`, `xi2`.
    numbers: [f64; 4],
    /// `guarantee_holds`, `touched`.
    flags: [bool; 2],
}

/// The ended environments of a step: `(index, verdict, run id, summary.json)`.
type Ended = Vec<(usize, String, String, String)>;

/// A batch step: observations, rewards, terminations, truncations, `info`, the ended.
type Batch<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyDict>,
    Ended,
);

/// N environments and the pool that steps them (`None`: on the calling thread).
#[pyclass(module = "vcz._vcz", unsendable)]
pub struct VecEnv {
    cores: Vec<Core>,
    pool: Option<rayon::ThreadPool>,
    rows: Vec<Row>,
}

/// One environment's step, written into its observation row; its end, if it ended. An
/// environment whose episode ended is reset at its next step, which ignores its action
/// (Gymnasium's next-step autoreset).
fn step_one(
    core: &mut Core,
    action: [f64; 2],
    obs: &mut [f64],
) -> Result<(Row, Option<End>), String> {
    let (reward, done, end) = if core.running() {
        let (done, end) = core.step(&[Some(action)])?;
        (core.rewards()[0], done, end)
    } else {
        core.reset(None)?;
        (0.0, false, None)
    };
    core.observe(obs);
    let f = &core.facts()[0];
    let row = Row {
        reward,
        done,
        numbers: [f.judge.proven_clearance, f.judge.last_swept, f.xi1, f.xi2],
        flags: [f.guarantee == GuaranteeStatus::Intact, f.judge.violated],
    };
    Ok((row, end))
}

/// Steps `cores` (environments `base..`) in order with their `actions`, into their rows.
fn step_run(
    base: usize,
    cores: &mut [Core],
    actions: &[f64],
    obs: &mut [f64],
    rows: &mut [Row],
) -> Result<Ended, String> {
    let dim = obs.len() / cores.len().max(1);
    let mut ended = Vec::new();
    let each = cores.iter_mut().zip(obs.chunks_exact_mut(dim)).zip(rows);
    for (i, ((core, o), row)) in each.enumerate() {
        let a = [actions[2 * i], actions[2 * i + 1]];
        let (r, end) = step_one(core, a, o)?;
        *row = r;
        if let Some((v, id, s)) = end {
            ended.push((base + i, v, id, s));
        }
    }
    Ok(ended)
}

impl VecEnv {
    /// How many environments a task of the pool steps: a few tasks a thread, so that a thread
    /// slowed by the machine's other work hands its share to the others.
    fn chunk(&self) -> usize {
        let threads = self
            .pool
            .as_ref()
            .map_or(1, rayon::ThreadPool::current_num_threads);
        self.cores.len().div_ceil(4 * threads).max(1)
    }
}

#[pymethods]
impl VecEnv {
    #[new]
    #[pyo3(signature = (worlds, filter = false, action_high = 1.0, threads = 1))]
    fn new(
        worlds: Vec<PyRef<'_, World>>,
        filter: bool,
        action_high: f64,
        threads: usize,
    ) -> PyResult<VecEnv> {
        if worlds.is_empty() {
            return Err(err("a vector environment needs at least one world"));
        }
        let mut cores: Vec<Core> = Vec::with_capacity(worlds.len());
        for w in &worlds {
            if w.fleet().body_count() != 1 {
                return Err(err(format!(
                    "{}: a vector environment steps one-body worlds; this one has {} \
                     (vcz.pettingzoo.VczParallelEnv drives a fleet)",
                    w.path().display(),
                    w.fleet().body_count()
                )));
            }
            let c = Core::new(w, filter, action_high, None).map_err(err)?;
            if cores.first().is_some_and(|f| f.dim() != c.dim()) {
                return Err(err(format!(
                    "{}: every world of a vector environment needs the same number of obstacles",
                    w.path().display()
                )));
            }
            cores.push(c);
        }
        if threads == 0 {
            return Err(err("threads must be at least 1"));
        }
        let pool = if threads > 1 {
            let p = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .thread_name(|i| format!("vcz-vec-{i}"))
                .build()
                .map_err(err)?;
            Some(p)
        } else {
            None
        };
        let rows = vec![Row::default(); cores.len()];
        Ok(VecEnv { cores, pool, rows })
    }

    /// How many environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.cores.len()
    }

    /// The observation's length.
    #[getter]
    fn dim(&self) -> usize {
        self.cores[0].dim()
    }

    /// How many threads step the batch.
    #[getter]
    fn threads(&self) -> usize {
        self.pool
            .as_ref()
            .map_or(1, rayon::ThreadPool::current_num_threads)
    }

    /// Resets every environment (environment `i` with `seed + i`, or its next seed); returns
    /// the observations (N x dim).
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (n, dim) = (self.cores.len(), self.dim());
        let mut obs = vec![0.0; n * dim];
        let cores = &mut self.cores;
        py.detach(|| {
            for (i, (core, o)) in cores.iter_mut().zip(obs.chunks_exact_mut(dim)).enumerate() {
                core.reset(seed.map(|s| s.wrapping_add(i as u64)))?;
                core.observe(o);
            }
            Ok::<(), String>(())
        })
        .map_err(err)?;
        PyArray1::from_vec(py, obs).reshape([n, dim])
    }

    /// Steps every environment with its row of `actions` (N x 2, any layout); returns the
    /// observations (N x dim), rewards, terminations, truncations (none), the `info` arrays
    /// and the ended environments.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<Batch<'py>> {
        let (n, dim, chunk) = (self.cores.len(), self.dim(), self.chunk());
        // Row-major, whatever the array's memory order (a Fortran-ordered slice is columns).
        let actions: Cow<'_, [f64]> = match actions.as_slice() {
            Ok(a) if actions.is_c_contiguous() => Cow::Borrowed(a),
            _ => Cow::Owned(actions.as_array().iter().copied().collect()),
        };
        let actions = &actions[..];
        if actions.len() != n * 2 {
            return Err(err(format!(
                "actions: {} values where {} are needed",
                actions.len(),
                n * 2
            )));
        }
        let obs = PyArray2::<f64>::zeros(py, [n, dim], false);
        // SAFETY: `obs` was just made by NumPy and nothing else holds it until it is returned.
        let o = unsafe { obs.as_slice_mut() }.map_err(err)?;
        let (cores, rows, pool) = (&mut self.cores, &mut self.rows, self.pool.as_ref());
        let ended = py
            .detach(|| match pool {
                None => step_run(0, cores, actions, o, rows),
                Some(pool) => pool.install(|| {
                    let parts: Vec<Result<Ended, String>> = cores
                        .par_chunks_mut(chunk)
                        .zip(actions.par_chunks(2 * chunk))
                        .zip(o.par_chunks_mut(dim * chunk))
                        .zip(rows.par_chunks_mut(chunk))
                        .enumerate()
                        .map(|(k, (((c, a), o), r))| step_run(k * chunk, c, a, o, r))
                        .collect();
                    let mut ended = Vec::new();
                    for p in parts {
                        ended.extend(p?);
                    }
                    Ok(ended)
                }),
            })
            .map_err(err)?;
        let rows = &self.rows;
        let info = PyDict::new(py);
        let num = |j: usize| column(py, n, rows.iter().map(|r| r.numbers[j]));
        info.set_item(intern!(py, "proven_clearance"), num(0))?;
        info.set_item(intern!(py, "swept_bound"), num(1))?;
        info.set_item(intern!(py, "xi1"), num(2))?;
        info.set_item(intern!(py, "xi2"), num(3))?;
        let flag = |j: usize| column(py, n, rows.iter().map(|r| r.flags[j]));
        info.set_item(intern!(py, "guarantee_holds"), flag(0))?;
        info.set_item(intern!(py, "touched"), flag(1))?;
        let rewards = column(py, n, rows.iter().map(|r| r.reward));
        let terminated = column(py, n, rows.iter().map(|r| r.done));
        let truncated = PyArray1::zeros(py, n, false);
        Ok((obs, rewards, terminated, truncated, info, ended))
    }
}
