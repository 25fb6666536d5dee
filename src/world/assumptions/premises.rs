//! The numbers every assumption check reads, derived once per world.

use crate::world::{Schedule, World};
use nalgebra::Vector2;
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::shape::SharedShape;
use std::cell::OnceCell;

/// How many instants in `[0, t_f]` the time-sampled checks look at, at most.
pub(super) const MAX_SAMPLES: usize = 20_000;

/// The numbers every check reads, derived once per world.
#[derive(Clone)]
pub(super) struct Premises<'a> {
    pub(super) world: &'a World,
    pub(super) s: Schedule,
    /// The zone radius `r_c`.
    pub(super) rc: f64,
    /// The body radius `R_a`.
    pub(super) ra: f64,
    /// The horizon `t_f`.
    pub(super) tf: f64,
    /// The target center `b_R`.
    pub(super) bo: Vector2<f64>,
    /// The target radius `r_R`.
    pub(super) rr: f64,
    /// The start `x(0)` (`c(0) = x(0)` by construction).
    pub(super) x0: Vector2<f64>,
    /// Each obstacle's local bounding ball (computed once: a polygon's is a Welzl pass).
    pub(super) local: Vec<(Vector2<f64>, f64)>,
    /// Each bounding radius grown by the body's, `r_j + R_a`.
    pub(super) grown: Vec<f64>,
    /// Each obstacle's parry shape, built on first use (the `shape` model's checks share it).
    shapes: OnceCell<Vec<Option<SharedShape>>>,
}

/// The numbers every check reads, derived once.
pub(super) fn premises(world: &World) -> Premises<'_> {
    let s = world.schedule();
    let local: Vec<(Vector2<f64>, f64)> = world
        .obstacles
        .iter()
        .map(|o| o.shape.bounding_ball())
        .collect();
    Premises {
        world,
        s,
        rc: s.zone_radius,
        ra: s.body_radius,
        tf: world.horizon.0,
        bo: world.target_center(),
        rr: world.target.radius.0,
        x0: world.start(),
        grown: local.iter().map(|b| b.1 + s.body_radius).collect(),
        local,
        shapes: OnceCell::new(),
    }
}

impl Premises<'_> {
    /// Obstacle `j`'s bounding-ball center at `t`.
    pub(super) fn ball(&self, j: usize, t: f64) -> Vector2<f64> {
        self.world.obstacles[j].ball_from(self.local[j], t).0
    }

    /// Each obstacle's parry shape (none if it cannot be built; parsing already refused those).
    pub(super) fn parry_shapes(&self) -> &[Option<SharedShape>] {
        self.shapes.get_or_init(|| {
            (self.world.obstacles.iter())
                .map(|o| o.shape.to_parry().ok())
                .collect()
        })
    }

    /// Obstacle `j`'s pose at `t`.
    pub(super) fn pose(&self, j: usize, t: f64) -> Pose {
        let k = self.world.obstacles[j].kinematics(t);
        Pose::new(Vector::new(k.position.x, k.position.y), k.angle)
    }
}
