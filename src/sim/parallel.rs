//! The act stage on several threads ([`RunOptions::threads`](super::RunOptions::threads)).
//!
//! At a sample every body's controller reads only its own state and the zones all bodies
//! published at the previous sample (one shared, read-only buffer), and writes only its own
//! state and action. So the actions do not depend on the order, or the threads, they are
//! computed on: a run on N threads is the run on one, bit for bit. Sensing, physics, the
//! judges and the trace stay on the episode's thread, in body order.

use super::lane::Lane;
use crate::control::{Action, Controller, Observation, PeerView};
use rayon::prelude::*;

/// A body's controller and what it is given at this sample, handed to a worker.
pub(super) type Job<'a> = (&'a mut (dyn Controller + Send), Observation<'a>);

/// The act stage's threads, and the actions they hand back (kept between samples).
pub(super) struct ActPool {
    pool: rayon::ThreadPool,
    actions: Vec<Action>,
}

impl ActPool {
    /// A pool of `threads` for `bodies` bodies; `None` (the stage stays on the episode's
    /// thread) for one thread or one body, or where the system refuses the threads.
    pub(super) fn new(threads: usize, bodies: usize) -> Option<ActPool> {
        if threads < 2 || bodies < 2 {
            return None;
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("vcz-act-{i}"))
            .build()
            .ok()?;
        Some(ActPool {
            pool,
            actions: Vec::with_capacity(bodies),
        })
    }

    /// Every lane's action at `t`, lane `i` given `view(i, own)`, computed on the pool and
    /// stored in body order. `false`, with nothing done, when some controller may not leave
    /// the episode's thread ([`Controller::as_send`]): the caller then acts on one thread,
    /// with the same result.
    pub(super) fn act<'v>(
        &mut self,
        t: f64,
        lanes: &mut [Lane<'_, '_>],
        view: impl Fn(usize, f64) -> PeerView<'v>,
    ) -> bool {
        let jobs: Option<Vec<Job<'_>>> = lanes
            .iter_mut()
            .enumerate()
            .map(|(i, lane)| {
                let own = lane.own;
                lane.job(t, view(i, own))
            })
            .collect();
        let Some(mut jobs) = jobs else {
            return false;
        };
        let actions = &mut self.actions;
        self.pool.install(|| {
            jobs.par_iter_mut()
                .map(|(controller, obs)| controller.act(obs))
                .collect_into_vec(actions);
        });
        drop(jobs);
        for (lane, action) in lanes.iter_mut().zip(self.actions.drain(..)) {
            lane.acted(t, action);
        }
        true
    }
}
