//! One body's lane of an episode: its world, its controller, its view of the obstacles with
//! its own sensor noise, its actuation delay line, its judge against the obstacles and its
//! counts. The episode (`episode.rs`) keeps one lane per body around the one plant.

use super::perception::Perception;
use super::record::Tally;
use super::sensing::{DelayLine, ObstacleView, Sensor};
use super::{RunOptions, SimError};
use crate::certify::Judge;
use crate::control::shape::ObstaclePose;
use crate::control::{Action, Controller, Observation, ObstacleBall, PeerView};
use crate::plant::Plant;
use crate::report::trace::BodyRow;
use crate::world::{Kinematics, ObstacleModel, World};
use nalgebra::Vector2;

/// One body's part of an episode: its world, controller, view, judge and counts.
pub(crate) struct Lane<'w, 'c> {
    pub(super) world: &'w World,
    pub(super) controller: &'c mut dyn Controller,
    pub(super) name: String,
    view: ObstacleView,
    pub(super) judge: Judge,
    sensor: Sensor,
    /// The obstacle sensor and the controller's tracks (`None`: the laws, exactly).
    perception: Option<Perception>,
    pub(super) delay: DelayLine,
    pub(super) tally: Tally,
    balls: Vec<ObstacleBall>,
    poses: Vec<ObstaclePose>,
    touching: Vec<bool>,
    /// `r_c + R_a`: what this body publishes as its zone's radius.
    pub(super) own: f64,
    pub(super) truth: Kinematics,
    /// The measured position and velocity at this sample ([`Lane::measure`]).
    measured: (Vector2<f64>, Vector2<f64>),
    pub(super) action: Action,
}

impl<'w, 'c> Lane<'w, 'c> {
    /// Body `index`'s lane: `world` is its world, driven by `controller` (named `name`).
    pub(crate) fn new(
        world: &'w World,
        index: usize,
        (controller, name): (&'c mut dyn Controller, &str),
        options: &RunOptions,
        steps: usize,
    ) -> Result<Lane<'w, 'c>, SimError> {
        let imperfections = options.imperfections_for(world);
        let seed = options.seed.unwrap_or(world.seed);
        let n = world.obstacles.len();
        let s = world.schedule();
        Ok(Lane {
            world,
            controller,
            name: name.to_string(),
            view: ObstacleView::new(world),
            judge: Judge::new(world)?,
            // Body i's noise has its own stream (body 0's is the one-body world's).
            sensor: Sensor::new(seed.wrapping_add(index as u64), &imperfections),
            perception: Perception::new(
                world,
                seed.wrapping_add(index as u64),
                imperfections.obstacles,
            ),
            delay: DelayLine::new(imperfections.control_delay, steps),
            tally: Tally {
                perception: crate::world::perception::broken(world, &imperfections.obstacles),
                ..Tally::default()
            },
            balls: vec![ObstacleBall::default(); n],
            poses: vec![ObstaclePose::default(); n],
            touching: vec![false; n],
            own: s.zone_radius + s.body_radius,
            truth: Kinematics::rest(),
            measured: (Vector2::zeros(), Vector2::zeros()),
            action: Action::default(),
        })
    }

    /// Judges the body's truth against the obstacles' and fills its view of them.
    pub(super) fn sense(
        &mut self,
        t: f64,
        plant: &dyn Plant,
        index: usize,
        obstacles: &[Kinematics],
    ) {
        self.truth = plant.body_at(index);
        plant.engine_contacts(index, &mut self.touching);
        self.judge
            .observe(t, &self.truth, obstacles, &self.touching);
        if let Some(p) = &mut self.perception {
            p.observe(
                self.world,
                (t, &self.truth),
                &mut self.balls,
                &mut self.poses,
            );
            return;
        }
        self.view.observe_kept(self.world, t, &mut self.balls);
        // Only the `shape` model reads poses; the ball model's loop costs what it did.
        if self.world.controller.obstacles == ObstacleModel::Shape {
            super::shapes::observe_poses(self.world, t, &mut self.poses);
        }
    }

    /// Measures the body (its sensor's noise drawn here, once per sample).
    pub(super) fn measure(&mut self) {
        self.measured = self.sensor.measure(&self.truth);
    }

    /// What the controller is given at `t`: the measured state, the obstacles as it knows
    /// them, and what the other bodies published.
    pub(crate) fn observation<'a>(&'a self, t: f64, peers: PeerView<'a>) -> Observation<'a> {
        observation(
            self.measured,
            self.truth.spin,
            (
                &self.balls,
                &self.poses,
                rewritten(&self.perception, &self.view),
            ),
            t,
            peers,
        )
    }

    /// Acts on the measured state and what the other bodies published.
    pub(super) fn act(&mut self, t: f64, peers: PeerView<'_>) {
        let (controller, obs) = self.split(t, peers);
        let action = controller.act(&obs);
        self.acted(t, action);
    }

    /// The controller, if it may act on another thread, with what it is given at `t`
    /// (`sim/parallel.rs`); hand its action back with [`Lane::acted`].
    pub(super) fn job<'a>(
        &'a mut self,
        t: f64,
        peers: PeerView<'a>,
    ) -> Option<super::parallel::Job<'a>> {
        let (controller, obs) = self.split(t, peers);
        Some((controller.as_send()?, obs))
    }

    /// The controller and what it is given at `t`, borrowed apart (the controller mutably,
    /// the fields its observation reads beside it).
    fn split<'a>(
        &'a mut self,
        t: f64,
        peers: PeerView<'a>,
    ) -> (&'a mut dyn Controller, Observation<'a>) {
        let obs = observation(
            self.measured,
            self.truth.spin,
            (
                &self.balls,
                &self.poses,
                rewritten(&self.perception, &self.view),
            ),
            t,
            peers,
        );
        (&mut *self.controller, obs)
    }

    /// Keeps the controller's action at `t` and counts it.
    pub(super) fn acted(&mut self, t: f64, action: Action) {
        self.action = action;
        self.tally.action(t, &self.action);
    }

    /// The body's trace columns at this sample (`force`: what acted over the coming step).
    pub(super) fn row(&self, force: Option<Vector2<f64>>) -> BodyRow {
        let (a, body) = (&self.action, &self.truth);
        let nan = Vector2::repeat(f64::NAN);
        BodyRow {
            position: body.position,
            zone_center: a.zone_center,
            input: if a.confinement_lost { nan } else { a.input },
            zone_velocity: a.zone_velocity,
            xi1: a.xi1,
            slack: a.slack,
            qp_status: a.qp_status,
            qp_path: a.qp_path,
            velocity: body.velocity,
            force: force.unwrap_or(nan),
            xi2: a.xi2,
            angle: body.angle,
            spin: body.spin,
            torque: a.torque,
            qp_rows: a.qp_rows,
        }
    }
}

/// Which balls this sample's view rewrote ([`Observation::rewritten`]): the view's moving ones
/// once it keeps the still ones; none known with an obstacle sensor.
fn rewritten<'a>(perception: &Option<Perception>, view: &'a ObstacleView) -> Option<&'a [usize]> {
    match perception {
        Some(_) => None,
        None => view.rewritten(),
    }
}

/// The controller's view at `t`: the measured state, the obstacles as it knows them (balls and
/// poses) and the peers' published zones; never the engine's truth but the spin.
fn observation<'a>(
    (position, velocity): (Vector2<f64>, Vector2<f64>),
    spin: f64,
    (obstacles, poses, rewritten): (&'a [ObstacleBall], &'a [ObstaclePose], Option<&'a [usize]>),
    t: f64,
    peers: PeerView<'a>,
) -> Observation<'a> {
    Observation {
        t,
        position,
        velocity,
        spin,
        obstacles,
        rewritten,
        poses,
        peers,
    }
}
