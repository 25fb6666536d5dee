//! One episode a sample at a time, for a caller that decides between samples (a Gymnasium
//! environment, a notebook): the stages of `episode.rs`, in the same order, so a stepped run
//! gives the trace and summary of [`run_fleet`](super::run_fleet) bit for bit.
//!
//! A sample is split where the caller decides: the stepper senses and measures sample `k`
//! (its judge has then seen the truth at `t_k`, and [`Stepper::observation`] is what the
//! controller will be given), and [`Stepper::step`] acts, actuates, records, and senses
//! `k + 1`.

use super::episode::{Bodies, Episode, Flow, begin, finish};
use super::{RunOptions, SimError, assemble};
use crate::certify::SoFar;
use crate::control::{Action, Controller, Observation, PeerView};
use crate::report::summary::{GuaranteeStatus, PlantFailure, Summary};
use crate::report::trace::TraceSink;
use crate::world::assumptions::{self, Assessment};
use crate::world::bodies::Fleet;
use crate::world::time::TimeGrid;

/// What one body's judge and controller say after the last sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepFacts {
    /// The time of the last sample sensed.
    pub t: f64,
    /// The judge's facts so far (clearance proven at samples and over steps).
    pub judge: SoFar,
    /// The controller's `xi1` and `xi2` at the last sample it acted on (0 before the first).
    pub xi1: f64,
    /// See `xi1`.
    pub xi2: f64,
    /// The method's guarantee so far: `none` for a controller that makes no promise, `void`
    /// once a premise failed (saturation, slack, a QP fallback, confinement lost, an
    /// assumption), else `intact`.
    pub guarantee: GuaranteeStatus,
}

/// What the pair judge says of a fleet after the last sample: one minimum over every pair
/// (so a lower bound on each body's clearance to every other), and the first touch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairFacts {
    /// The smallest rounding-safe lower bound on the clearance between two bodies at any
    /// sample so far (`inf` before the first).
    pub proven_clearance: f64,
    /// The smallest rounding-safe swept lower bound between two bodies over any step so far.
    pub proven_swept: f64,
    /// The first pair of bodies (file order) found touching, at a sample or between samples.
    pub touched: Option<(usize, usize)>,
}

/// An episode of a loaded world, driven one sample at a time.
pub struct Stepper<'w, 'c, 's> {
    bodies: Bodies<'w>,
    options: RunOptions,
    ep: Episode<'w, 'c, 's>,
    grid: TimeGrid,
    /// The sample sensed and not yet concluded.
    k: usize,
    /// `None` while running; then `Some(plant failure, if any)`.
    ended: Option<Option<PlantFailure>>,
    assessed: Vec<Vec<Assessment>>,
}

impl<'w, 'c, 's> Stepper<'w, 'c, 's> {
    /// Starts an episode of `fleet` as [`run_fleet`](super::run_fleet) does (the same limits,
    /// plant and seed), body `i` driven by `controllers[i]`, its rows handed to `sink` when
    /// given; sample 0 is sensed and measured.
    pub fn new(
        fleet: &'w Fleet,
        controllers: Vec<(&'c mut dyn Controller, &str)>,
        options: &RunOptions,
        sink: Option<&'s mut dyn TraceSink>,
    ) -> Result<Stepper<'w, 'c, 's>, SimError> {
        for w in &fleet.bodies {
            options
                .limits
                .check(w, options.imperfections_for(w).control_delay)?;
        }
        if controllers.len() != fleet.bodies.len() {
            return Err(SimError::Controller {
                name: "stepper".into(),
                message: format!(
                    "{} controller(s) for {} bod(ies)",
                    controllers.len(),
                    fleet.bodies.len()
                ),
            });
        }
        let seed = options.seed.unwrap_or(fleet.seed());
        let plant = assemble::plant_of(&fleet.bodies, seed)?;
        let bodies = Bodies::of(fleet);
        let mut ep = begin(&bodies, plant, controllers, options, sink)?;
        let grid = fleet.bodies[0].time_grid();
        ep.sense(grid.time(0));
        ep.measure();
        Ok(Stepper {
            bodies,
            options: options.clone(),
            ep,
            grid,
            k: 0,
            ended: None,
            assessed: fleet.bodies.iter().map(assumptions::assess).collect(),
        })
    }

    /// Whether the episode is over (its last sample, confinement lost, or a plant failure).
    pub fn done(&self) -> bool {
        self.ended.is_some()
    }

    /// The sample sensed and waiting for [`Stepper::step`] (the last one once done).
    pub fn sample(&self) -> usize {
        self.k
    }

    /// The time of that sample.
    pub fn time(&self) -> f64 {
        self.grid.time(self.k)
    }

    /// The number of samples after the first (`N`: the trace has `N + 1` rows).
    pub fn steps(&self) -> usize {
        self.grid.steps
    }

    /// What body `i`'s controller is given at the sensed sample: the measured state and
    /// the obstacles as it knows them (never the engine's truth). The other bodies' zones
    /// are not included (`peers` is empty): their view is built while acting.
    pub fn observation(&self, i: usize) -> Option<Observation<'_>> {
        let lane = self.ep.lanes.get(i)?;
        Some(lane.observation(self.time(), PeerView::NONE))
    }

    /// Body `i`'s last action (the default before the first step).
    pub fn action(&self, i: usize) -> Option<&Action> {
        self.ep.lanes.get(i).map(|l| &l.action)
    }

    /// Concludes the sensed sample (act -> actuate -> record) and, unless the episode ends
    /// there, senses and measures the next. Returns whether the episode is over; stepping an
    /// ended episode does nothing.
    pub fn step(&mut self) -> Result<bool, SimError> {
        if self.ended.is_some() {
            return Ok(true);
        }
        let at = (self.k, self.grid.time(self.k), self.grid.steps);
        match self.ep.conclude(at)? {
            Flow::Go => {
                self.k += 1;
                self.ep.sense(self.grid.time(self.k));
                self.ep.measure();
            }
            Flow::Done => self.ended = Some(None),
            Flow::Failed(e) => self.ended = Some(Some(e)),
        }
        Ok(self.ended.is_some())
    }

    /// Body `i`'s facts after the last sample sensed.
    pub fn facts(&self, i: usize) -> Option<StepFacts> {
        let lane = self.ep.lanes.get(i)?;
        let carried = lane.controller.carries_guarantee();
        let assessed = self.assessed.get(i).map_or(&[][..], Vec::as_slice);
        Some(StepFacts {
            t: self.time(),
            judge: lane.judge.so_far(),
            xi1: lane.action.xi1,
            xi2: lane.action.xi2,
            guarantee: lane.tally.guarantee(carried, assessed).status,
        })
    }

    /// The pair judge's facts after the last sample sensed (`None` for a one-body world).
    pub fn pair_facts(&self) -> Option<PairFacts> {
        self.ep.pair_certificate().map(|c| PairFacts {
            proven_clearance: c.min_proven_clearance,
            proven_swept: c.min_proven_swept_bound,
            touched: c.first_violation.map(|v| v.pair),
        })
    }

    /// The run's summary, as [`run_fleet`](super::run_fleet) gives it (an episode stopped
    /// early is judged as one that stopped there: the run did not reach `t_f`).
    pub fn finish(self) -> Summary {
        let failure = self.ended.flatten();
        finish(&self.bodies, &self.options, self.ep, failure)
    }
}
