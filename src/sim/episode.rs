//! One episode, as named stages: sense -> act -> actuate -> record, once per sample of the
//! world's [`TimeGrid`](crate::world::time::TimeGrid), ending at `t_f` exactly. The judge sees
//! the truth at the sense stage; the record stage hands a typed row to the trace sink.

use super::record::{Tally, fail_summary, summarize};
use super::sensing::{DelayLine, ObstacleView, Sensor};
use super::{RunOptions, RunResult, SimError};
use crate::certify::Judge;
use crate::control::shape::ObstaclePose;
use crate::control::{Action, Controller, Observation, ObstacleBall};
use crate::plant::{Applied, Plant, PlantError};
use crate::report::summary::{PlantFailure, Summary};
use crate::report::trace::{Layout, Trace, TraceRow, TraceSink};
use crate::world::{Kinematics, World, assumptions};
use nalgebra::Vector2;

/// The per-sample buffers: the engine's truth and the controller's view.
struct Buffers {
    balls: Vec<ObstacleBall>,
    poses: Vec<ObstaclePose>,
    truth: Vec<Kinematics>,
    touching: Vec<bool>,
    debris: Vec<Kinematics>,
}

impl Buffers {
    fn new(obstacles: usize, debris: usize) -> Buffers {
        Buffers {
            balls: vec![ObstacleBall::default(); obstacles],
            poses: vec![ObstaclePose::default(); obstacles],
            truth: vec![Kinematics::rest(); obstacles],
            touching: vec![false; obstacles],
            debris: vec![Kinematics::rest(); debris],
        }
    }
}

/// How a sample ended.
enum Flow {
    /// The plant stepped: go on to the next sample.
    Go,
    /// The last sample, or confinement lost: the run is over.
    Done,
    /// The plant failed stepping from this sample (its row is recorded as evidence).
    Failed(PlantFailure),
}

/// What one episode carries from sample to sample.
struct Episode<'w, 's> {
    world: &'w World,
    view: ObstacleView,
    judge: Judge,
    plant: Box<dyn Plant>,
    sensor: Sensor,
    delay: DelayLine,
    tally: Tally,
    buf: Buffers,
    sink: Option<&'s mut dyn TraceSink>,
}

impl Episode<'_, '_> {
    /// Sense: reads the plant's truth at `t`, hands it to the judge, and fills the
    /// controller's obstacle balls; returns the body's true state.
    fn sense(&mut self, t: f64) -> Kinematics {
        let body = self.plant.body();
        self.plant.obstacles(&mut self.buf.truth);
        self.plant.engine_contacts(&mut self.buf.touching);
        self.judge
            .observe(t, &body, &self.buf.truth, &self.buf.touching);
        self.view.observe(self.world, t, &mut self.buf.balls);
        // Only the `shape` model reads poses; the ball model's loop costs what it did.
        if self.world.controller.obstacles == crate::world::ObstacleModel::Shape {
            super::shapes::observe_poses(self.world, t, &mut self.buf.poses);
        }
        body
    }

    /// Actuate: holds the (delayed) command over one step. A plant error ends the run at this
    /// sample, keeping the trace up to it as evidence, so it is handed back, not raised.
    fn actuate(&mut self, action: &Action) -> (Option<Applied>, Option<PlantError>) {
        let (input, torque) = self.delay.pass(action.input, action.torque);
        match self.plant.step(input, torque) {
            Ok(a) => {
                self.tally.applied(&a);
                (Some(a), None)
            }
            Err(e) => (None, Some(e)),
        }
    }

    /// Record: hands the sample to the trace sink, if any, as a typed row.
    fn record(
        &mut self,
        t: f64,
        body: &Kinematics,
        action: &Action,
        applied: Option<&Applied>,
    ) -> Result<(), SimError> {
        let Some(sink) = self.sink.as_deref_mut() else {
            return Ok(());
        };
        self.plant.debris(&mut self.buf.debris);
        let nan = Vector2::repeat(f64::NAN);
        let row = TraceRow {
            t,
            position: body.position,
            zone_center: action.zone_center,
            input: if action.confinement_lost {
                nan
            } else {
                action.input
            },
            zone_velocity: action.zone_velocity,
            xi1: action.xi1,
            slack: action.slack,
            qp_status: action.qp_status,
            qp_path: action.qp_path,
            velocity: body.velocity,
            force: applied.map_or(nan, |a| a.force),
            xi2: action.xi2,
            angle: body.angle,
            spin: body.spin,
            torque: action.torque,
            qp_rows: action.qp_rows,
            obstacles: &self.buf.truth,
            debris: &self.buf.debris,
            distances: self.judge.distances(),
            swept: self.judge.swept_bounds(),
        };
        sink.record(&row)?;
        Ok(())
    }

    /// One sample `k` at time `t`: observe -> act -> apply -> judge -> record.
    fn sample(
        &mut self,
        controller: &mut dyn Controller,
        (k, t, final_k): (usize, f64, usize),
    ) -> Result<Flow, SimError> {
        let body = self.sense(t);
        let (position, velocity) = self.sensor.measure(&body);
        let action = controller.act(&Observation {
            t,
            position,
            velocity,
            spin: body.spin,
            obstacles: &self.buf.balls,
            poses: &self.buf.poses,
        });
        self.tally.action(t, &action);
        // Actuate, unless this is the last sample or the law is undefined from here on.
        let last = k == final_k || action.confinement_lost;
        let (applied, failed) = if last {
            (None, None)
        } else {
            self.actuate(&action)
        };
        self.record(t, &body, &action, applied.as_ref())?;
        if let Some(e) = failed {
            return Ok(Flow::Failed(PlantFailure {
                step: k,
                time: t,
                message: e.to_string(),
            }));
        }
        if last {
            return Ok(Flow::Done);
        }
        self.tally.taken += 1;
        Ok(Flow::Go)
    }
}

/// Runs a world on a given plant (for fault injection: a test can wrap the real plant).
pub fn run_with_plant(
    world: &World,
    plant: Box<dyn Plant>,
    controller: &mut dyn Controller,
    controller_name: &str,
    options: &RunOptions,
) -> Result<RunResult, SimError> {
    if options.record_trace {
        let mut trace = Trace::new(0, 0, 0);
        let summary = run_episode(
            world,
            plant,
            controller,
            controller_name,
            options,
            Some(&mut trace),
        )?;
        Ok(RunResult {
            summary,
            trace: Some(trace),
        })
    } else {
        let summary = run_episode(world, plant, controller, controller_name, options, None)?;
        Ok(RunResult {
            summary,
            trace: None,
        })
    }
}

/// Runs one episode on `plant`, handing each sample's row to `sink` (when given) as it is
/// made: nothing here grows with the horizon.
pub(crate) fn run_episode(
    world: &World,
    plant: Box<dyn Plant>,
    controller: &mut dyn Controller,
    controller_name: &str,
    options: &RunOptions,
    mut sink: Option<&mut dyn TraceSink>,
) -> Result<Summary, SimError> {
    let imperfections = options.imperfections_for(world);
    let delay_steps = imperfections.control_delay;
    let steps = options.limits.check(world, delay_steps)?;
    if sink.is_some() {
        options.limits.trace(world, steps)?;
    }
    let seed = options.seed.unwrap_or(world.seed);
    let grid = world.time_grid();
    debug_assert_eq!(grid.steps, steps);
    let assessed = assumptions::assess(world);
    let judge = Judge::new(world)?;
    let (n_obs, n_debris) = (world.obstacles.len(), plant.debris_count());
    if let Some(s) = sink.as_deref_mut() {
        let layout = Layout {
            obstacles: n_obs,
            debris: n_debris,
        };
        s.begin(layout, steps.saturating_add(1))?;
    }
    let mut ep = Episode {
        world,
        view: ObstacleView::new(world),
        judge,
        plant,
        sensor: Sensor::new(seed, &imperfections),
        delay: DelayLine::new(delay_steps, steps),
        tally: Tally::default(),
        buf: Buffers::new(n_obs, n_debris),
        sink,
    };
    let mut plant_error = None;
    for k in 0..=grid.steps {
        match ep.sample(controller, (k, grid.time(k), grid.steps))? {
            Flow::Go => {}
            Flow::Done => break,
            Flow::Failed(e) => {
                plant_error = Some(e);
                break;
            }
        }
    }
    let carried = (controller_name, controller.carries_guarantee());
    let mut summary = summarize(world, carried, seed, &ep.judge, &ep.tally, assessed);
    if let Some(e) = plant_error {
        fail_summary(&mut summary, e);
    }
    Ok(summary)
}
