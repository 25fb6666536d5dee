//! One episode, as named stages: sense -> act -> actuate -> judge -> record, once per sample
//! of the world's [`TimeGrid`](crate::world::time::TimeGrid), ending at `t_f` exactly.

use super::tally::Tally;
use super::{Imperfections, ObstacleView, RunOptions, RunResult, SimError};
use crate::certify::Judge;
use crate::certify::Verdict;
use crate::control::shape::ObstaclePose;
use crate::control::{Action, Controller, Observation, ObstacleBall};
use crate::plant::{Applied, Plant};
use crate::report::summary::{PlantFailure, Summary};
use crate::report::trace::Trace;
use crate::world::{Kinematics, World, assumptions};
use nalgebra::Vector2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::Distribution;
use std::collections::VecDeque;

/// Measurement noise between the true state and the controller (the judge sees the truth).
struct Sensor {
    rng: ChaCha8Rng,
    position_noise: f64,
    velocity_noise: f64,
}

impl Sensor {
    fn new(seed: u64, imp: &Imperfections) -> Sensor {
        Sensor {
            // Its own stream, so that adding noise does not shift the plant's draws.
            rng: ChaCha8Rng::seed_from_u64(seed ^ 0x6e6f_6973_6500_0000),
            position_noise: imp.position_noise,
            velocity_noise: imp.velocity_noise,
        }
    }

    fn draw(&mut self, sigma: f64) -> f64 {
        if sigma > 0.0 {
            let z: f64 = rand_distr::StandardNormal.sample(&mut self.rng);
            sigma * z
        } else {
            0.0
        }
    }

    /// Measured position and velocity (four draws per sample, in a fixed order).
    fn measure(&mut self, body: &Kinematics) -> (Vector2<f64>, Vector2<f64>) {
        let (p, v) = (self.position_noise, self.velocity_noise);
        let pn = Vector2::new(self.draw(p), self.draw(p));
        let vn = Vector2::new(self.draw(v), self.draw(v));
        (body.position + pn, body.velocity + vn)
    }
}

/// The actuation delay line: the plant receives the command of `delay` samples earlier.
struct DelayLine(VecDeque<(Vector2<f64>, f64)>);

impl DelayLine {
    /// A line for a run of `steps` steps: a delay of `steps` or more passes only zeros, so
    /// the line never needs more than `steps` slots (the same commands, bounded memory).
    fn new(delay: usize, steps: usize) -> DelayLine {
        DelayLine(std::iter::repeat_n((Vector2::zeros(), 0.0), delay.min(steps)).collect())
    }

    fn pass(&mut self, input: Vector2<f64>, torque: f64) -> (Vector2<f64>, f64) {
        self.0.push_back((input, torque));
        self.0.pop_front().unwrap_or((input, torque))
    }
}

/// The per-sample buffers: the engine's truth, the controller's view, and a trace row.
struct Buffers {
    balls: Vec<ObstacleBall>,
    poses: Vec<ObstaclePose>,
    truth: Vec<Kinematics>,
    touching: Vec<bool>,
    debris: Vec<Kinematics>,
    row: Vec<f64>,
}

impl Buffers {
    fn new(obstacles: usize, debris: usize, row: usize) -> Buffers {
        Buffers {
            balls: vec![ObstacleBall::default(); obstacles],
            poses: vec![ObstaclePose::default(); obstacles],
            truth: vec![Kinematics::rest(); obstacles],
            touching: vec![false; obstacles],
            debris: vec![Kinematics::rest(); debris],
            row: vec![0.0; row],
        }
    }

    /// Reads the plant's truth at `t`, hands it to the judge, and fills the controller's
    /// obstacle balls; returns the body's true state.
    fn sense(
        &mut self,
        plant: &dyn Plant,
        judge: &mut Judge,
        (world, view): (&World, &ObstacleView),
        t: f64,
    ) -> Kinematics {
        let body = plant.body();
        plant.obstacles(&mut self.truth);
        plant.engine_contacts(&mut self.touching);
        judge.observe(t, &body, &self.truth, &self.touching);
        view.observe(world, t, &mut self.balls);
        // Only the `shape` model reads poses; the ball model's loop costs what it did.
        if world.controller.obstacles == crate::world::ObstacleModel::Shape {
            super::shapes::observe_poses(world, t, &mut self.poses);
        }
        body
    }
}

/// Runs a world on a given plant (for fault injection: a test can wrap the real plant).
pub fn run_with_plant(
    world: &World,
    mut plant: Box<dyn Plant>,
    controller: &mut dyn Controller,
    controller_name: &str,
    options: &RunOptions,
) -> Result<RunResult, SimError> {
    let imperfections = options.imperfections_for(world);
    let delay_steps = imperfections.control_delay;
    let steps = options.limits.check(world, delay_steps)?;
    let seed = options.seed.unwrap_or(world.seed);
    let grid = world.time_grid();
    debug_assert_eq!(grid.steps, steps);
    let assessed = assumptions::assess(world);
    let mut judge = Judge::new(world)?;
    let view = ObstacleView::new(world);
    let n_obs = world.obstacles.len();
    let n_debris = plant.debris_count();
    let mut trace = options
        .record_trace
        .then(|| Trace::new(n_obs, n_debris, steps.saturating_add(1)));
    let mut buf = Buffers::new(n_obs, n_debris, trace.as_ref().map_or(0, |t| t.width()));
    let mut sensor = Sensor::new(seed, &imperfections);
    let mut delay = DelayLine::new(delay_steps, steps);
    let mut tally = Tally::default();
    let mut plant_error = None;

    for k in 0..=grid.steps {
        let t = grid.time(k);
        // Sense: the truth for the judge, a measurement and the obstacle balls for the controller.
        let body = buf.sense(plant.as_ref(), &mut judge, (world, &view), t);
        let (position, velocity) = sensor.measure(&body);
        // Act.
        let action = controller.act(&Observation {
            t,
            position,
            velocity,
            spin: body.spin,
            obstacles: &buf.balls,
            poses: &buf.poses,
        });
        tally.action(t, &action);
        // Actuate, unless this is the last sample or the law is undefined from here on.
        let last = k == grid.steps || action.confinement_lost;
        let (applied, failed) = if last {
            (None, None)
        } else {
            actuate(plant.as_mut(), &mut delay, &mut tally, &action)
        };
        // Record.
        if let Some(tr) = trace.as_mut() {
            plant.debris(&mut buf.debris);
            fill_row(&mut buf, t, &body, &action, applied.as_ref(), &judge);
            tr.push(&buf.row, action.qp_status, action.qp_path);
        }
        if let Some(e) = failed {
            plant_error = Some(PlantFailure {
                step: k,
                time: t,
                message: e.to_string(),
            });
            break;
        }
        if last {
            break;
        }
        tally.taken += 1;
    }
    let mut summary = summarize(
        world,
        (controller_name, controller.carries_guarantee()),
        seed,
        &judge,
        &tally,
        assessed,
    );
    if let Some(e) = plant_error {
        fail_summary(&mut summary, e);
    }
    Ok(RunResult { summary, trace })
}

/// Holds the (delayed) command over one step. A plant error ends the run at this sample,
/// keeping the trace up to it as evidence, so it is handed back rather than raised.
fn actuate(
    plant: &mut dyn Plant,
    delay: &mut DelayLine,
    tally: &mut Tally,
    action: &Action,
) -> (Option<Applied>, Option<crate::plant::PlantError>) {
    let (input, torque) = delay.pass(action.input, action.torque);
    match plant.step(input, torque) {
        Ok(a) => {
            tally.applied(&a);
            (Some(a), None)
        }
        Err(e) => (None, Some(e)),
    }
}

/// Writes one trace row in the column order of [`crate::report::trace`].
fn fill_row(
    buf: &mut Buffers,
    t: f64,
    body: &Kinematics,
    action: &Action,
    applied: Option<&Applied>,
    judge: &Judge,
) {
    let f = applied.map_or(Vector2::repeat(f64::NAN), |a| a.force);
    let u = if action.confinement_lost {
        Vector2::repeat(f64::NAN)
    } else {
        action.input
    };
    let head = [
        t,
        body.position.x,
        body.position.y,
        action.zone_center.x,
        action.zone_center.y,
        u.x,
        u.y,
        action.zone_velocity.x,
        action.zone_velocity.y,
        action.xi1,
        action.slack,
        body.velocity.x,
        body.velocity.y,
        f.x,
        f.y,
        action.xi2,
        body.angle,
        body.spin,
        action.torque,
        action.qp_rows as f64,
    ];
    let poses = buf.truth.iter().chain(&buf.debris);
    let values = head
        .into_iter()
        .chain(poses.flat_map(|p| [p.position.x, p.position.y, p.angle]))
        .chain(judge.distances().iter().copied())
        .chain(judge.swept_bounds().iter().copied());
    for (slot, v) in buf.row.iter_mut().zip(values) {
        *slot = v;
    }
}

/// Marks a run the plant stopped: never certified, and it says what failed and when.
fn fail_summary(summary: &mut Summary, e: PlantFailure) {
    if summary.verdict == Verdict::Certified {
        summary.verdict = Verdict::Inconclusive;
        summary.certificate.verdict = Verdict::Inconclusive;
    }
    summary.notes.push(format!(
        "the plant failed at step {} (t = {:.4}): {}; the run stopped there",
        e.step, e.time, e.message
    ));
    summary.plant_error = Some(e);
}

/// The run's summary: the judge's certificate, the counts, the guarantee and the premises.
fn summarize(
    world: &World,
    (controller_name, carried): (&str, bool),
    seed: u64,
    judge: &Judge,
    tally: &Tally,
    assessed: Vec<assumptions::Assessment>,
) -> Summary {
    let cert = judge.finish();
    let mut notes = cert.reasons.clone();
    notes.extend(tally.notes(&assessed));
    Summary {
        world: world.name.clone(),
        controller: controller_name.to_string(),
        seed,
        episode: None,
        steps: tally.taken,
        horizon: world.horizon.0,
        reached: cert.reached,
        final_distance: cert.final_distance,
        target_radius: world.target.radius.0,
        min_clearance: cert.min_clearance,
        min_clearance_time: cert.min_clearance_time,
        max_zone_error: tally.max_xi1,
        max_velocity_error: tally.max_xi2,
        confinement_lost: tally.lost_at.is_some(),
        qp_failures: tally.qp_failures,
        slack_steps: tally.slack_steps,
        qp_paths: tally.qp_paths,
        qp_rows: tally.rows_kept(),
        saturated_steps: tally.saturated,
        max_control: tally.max_u,
        max_force: tally.max_f,
        verdict: cert.verdict,
        guarantee: tally.guarantee(carried, &assessed),
        assumptions: assessed,
        certificate: cert,
        notes,
        plant_error: None,
        run_id: None,
    }
}
