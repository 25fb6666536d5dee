//! One body of a multi-body episode: its controller, its judge against the obstacles, its
//! view of them and its counts, each today's single-body piece.

use super::super::record::Tally;
use super::super::sensing::ObstacleView;
use super::super::{SimError, vcz_controller};
use crate::certify::Judge;
use crate::control::peers::{PeerRule, PeerZone};
use crate::control::shape::ObstaclePose;
use crate::control::vcz::VczController;
use crate::control::{Action, Controller, Observation, ObstacleBall};
use crate::report::fleet::BodyRow;
use crate::world::assumptions::{self, Assessment};
use crate::world::{Kinematics, ObstacleModel, World};

/// One body's per-run state.
pub(super) struct FleetBody<'w> {
    pub world: &'w World,
    pub controller: VczController,
    pub judge: Judge,
    view: ObstacleView,
    pub tally: Tally,
    balls: Vec<ObstacleBall>,
    poses: Vec<ObstaclePose>,
    pub touching: Vec<bool>,
    /// `r_c + R_a`: what this body publishes as its zone's radius.
    pub own: f64,
    pub assessed: Vec<Assessment>,
}

impl<'w> FleetBody<'w> {
    /// Body `world`'s pieces, its controller sized for `peers` other zones.
    pub fn new(world: &'w World, peers: usize) -> Result<FleetBody<'w>, SimError> {
        let n = world.obstacles.len();
        let s = world.schedule();
        Ok(FleetBody {
            world,
            controller: vcz_controller(world)?.with_peers(peers)?,
            judge: Judge::new(world)?,
            view: ObstacleView::new(world),
            tally: Tally::default(),
            balls: vec![ObstacleBall::default(); n],
            poses: vec![ObstaclePose::default(); n],
            touching: vec![false; n],
            own: s.zone_radius + s.body_radius,
            assessed: assumptions::assess(world),
        })
    }

    /// Judges the body's truth against the obstacles' and fills its view of them.
    pub fn sense(&mut self, t: f64, body: &Kinematics, obstacles: &[Kinematics]) {
        self.judge.observe(t, body, obstacles, &self.touching);
        self.view.observe(self.world, t, &mut self.balls);
        if self.world.controller.obstacles == ObstacleModel::Shape {
            super::super::shapes::observe_poses(self.world, t, &mut self.poses);
        }
    }

    /// Writes the peer rows from what the others published, then acts on the body's state.
    pub fn act(&mut self, t: f64, body: &Kinematics, peers: &[PeerZone], rule: PeerRule) -> Action {
        self.controller.set_peers(peers, self.own, rule);
        let action = self.controller.act(&Observation {
            t,
            position: body.position,
            velocity: body.velocity,
            spin: body.spin,
            obstacles: &self.balls,
            poses: &self.poses,
        });
        self.tally.action(t, &action);
        action
    }
}

/// The body's trace columns at one sample.
pub(super) fn row(body: &Kinematics, a: &Action, force: nalgebra::Vector2<f64>) -> BodyRow {
    let input = if a.confinement_lost {
        nalgebra::Vector2::repeat(f64::NAN)
    } else {
        force
    };
    BodyRow {
        values: [
            body.position.x,
            body.position.y,
            body.angle,
            body.velocity.x,
            body.velocity.y,
            a.zone_center.x,
            a.zone_center.y,
            a.zone_velocity.x,
            a.zone_velocity.y,
            input.x,
            input.y,
            a.xi1,
            a.xi2,
            a.slack,
        ],
        qp: a.qp_status.as_str(),
    }
}
