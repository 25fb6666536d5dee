//! An episode that owns what its [`Stepper`] borrows (the world, the controllers, the trace),
//! so that a Python object can hold it between calls.
//!
//! `Stepper<'w, 'c, 's>` borrows; a `#[pyclass]` must be `'static`. The borrowed values live
//! on the heap (an `Arc`, two leaked boxes), never move while the stepper lives, are reached
//! only through it, and are freed after it is dropped. The fields are private and the stepper
//! is never handed out by value or by `&mut`, so no borrow can outlive its owner.

use std::ptr::NonNull;
use std::sync::Arc;
use vcz::Summary;
use vcz::control::{Controller, Observation};
use vcz::report::trace::{Trace, TraceSink};
use vcz::sim::{PairFacts, RunOptions, SimError, StepFacts, Stepper};
use vcz::world::bodies::Fleet;

/// One episode (of one body or of a fleet), owned whole.
pub struct Owned {
    /// Declared first: dropped (in `Drop`) before what it borrows.
    stepper: Option<Stepper<'static, 'static, 'static>>,
    controllers: Vec<NonNull<dyn Controller>>,
    trace: Option<NonNull<Trace>>,
    fleet: Arc<Fleet>,
}

// SAFETY: an `Owned` is reached from one thread at a time: the Python objects holding it are
// `unsendable`, `Python::detach` runs its closure on the calling thread, and the vector
// environment's pool hands each episode to one worker by `&mut` and joins before returning.
// Everything inside (the clarabel solvers' boxes, the controllers' `Rc`s) is owned by this
// value alone (no thread-local state), so a move to another thread moves all of it at once.
unsafe impl Send for Owned {}

impl Owned {
    /// Starts `fleet`'s episode under `options`, body `i` driven by `controllers[i]`; keeps
    /// its trace when `record`.
    pub fn new(
        fleet: Arc<Fleet>,
        controllers: Vec<Box<dyn Controller>>,
        name: &str,
        options: &RunOptions,
        record: bool,
    ) -> Result<Owned, SimError> {
        let mut owned = Owned {
            stepper: None,
            controllers: controllers
                .into_iter()
                .map(|c| NonNull::from(Box::leak(c)))
                .collect(),
            trace: record.then(|| NonNull::from(Box::leak(Box::new(Trace::new(0, 0, 0))))),
            fleet,
        };
        // SAFETY: they live on the heap until `Drop`, after the stepper; each `&mut` is made
        // once here (one per distinct controller) and only the stepper uses it.
        let (fleet, controllers, sink) = unsafe {
            let fleet: &'static Fleet = &*Arc::as_ptr(&owned.fleet);
            let controllers: Vec<(&'static mut dyn Controller, &str)> = owned
                .controllers
                .iter()
                .map(|c| (&mut *c.as_ptr(), name))
                .collect();
            let sink = owned
                .trace
                .map(|t| &mut *t.as_ptr() as &'static mut dyn TraceSink);
            (fleet, controllers, sink)
        };
        owned.stepper = Some(Stepper::new(fleet, controllers, options, sink)?);
        Ok(owned)
    }

    fn stepper(&self) -> &Stepper<'static, 'static, 'static> {
        self.stepper
            .as_ref()
            .expect("an Owned always holds its stepper until finished")
    }

    pub fn done(&self) -> bool {
        self.stepper().done()
    }

    pub fn step(&mut self) -> Result<bool, SimError> {
        match self.stepper.as_mut() {
            Some(s) => s.step(),
            None => Ok(true),
        }
    }

    /// Whether the sensed sample is the last (at `t_f`): nothing it decides is applied.
    pub fn at_last(&self) -> bool {
        let s = self.stepper();
        s.sample() == s.steps()
    }

    /// Body `i`'s observation (`i` below the fleet's body count).
    pub fn observation(&self, i: usize) -> Observation<'_> {
        self.stepper()
            .observation(i)
            .expect("the caller asks for bodies of the fleet")
    }

    /// Body `i`'s facts (`i` below the fleet's body count).
    pub fn facts(&self, i: usize) -> StepFacts {
        self.stepper()
            .facts(i)
            .expect("the caller asks for bodies of the fleet")
    }

    /// The pair judge's facts (`None` for one body).
    pub fn pair_facts(&self) -> Option<PairFacts> {
        self.stepper().pair_facts()
    }

    /// The summary, and the trace if it was kept.
    pub fn finish(mut self) -> (Summary, Option<Trace>) {
        let summary = self.stepper.take().map(Stepper::finish);
        // SAFETY: the stepper, the trace's only borrower, is gone.
        let trace = self
            .trace
            .take()
            .map(|t| *unsafe { Box::from_raw(t.as_ptr()) });
        (
            summary.expect("an Owned always holds its stepper until finished"),
            trace,
        )
    }
}

impl Drop for Owned {
    fn drop(&mut self) {
        self.stepper = None;
        // SAFETY: made by `Box::leak` in `new`; their only borrower was just dropped.
        unsafe {
            for c in self.controllers.drain(..) {
                drop(Box::from_raw(c.as_ptr()));
            }
            if let Some(t) = self.trace.take() {
                drop(Box::from_raw(t.as_ptr()));
            }
        }
    }
}
