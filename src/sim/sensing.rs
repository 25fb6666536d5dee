//! Sensing and actuation between the plant and the controller: the controller's view of the
//! obstacles (bounding balls grown by `R_a`, Assumption 2.1), measurement noise and the
//! actuation delay. The judge never passes through here: it sees the truth.

use super::Imperfections;
use crate::control::ObstacleBall;
use crate::world::{Kinematics, World};
use nalgebra::Vector2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::Distribution;
use std::collections::VecDeque;

/// Measurement noise between the true state and the controller (the judge sees the truth).
pub(crate) struct Sensor {
    rng: ChaCha8Rng,
    position_noise: f64,
    velocity_noise: f64,
}

impl Sensor {
    pub(crate) fn new(seed: u64, imp: &Imperfections) -> Sensor {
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
    pub(crate) fn measure(&mut self, body: &Kinematics) -> (Vector2<f64>, Vector2<f64>) {
        let (p, v) = (self.position_noise, self.velocity_noise);
        let pn = Vector2::new(self.draw(p), self.draw(p));
        let vn = Vector2::new(self.draw(v), self.draw(v));
        (body.position + pn, body.velocity + vn)
    }
}

/// The actuation delay line: the plant receives the command of `delay` samples earlier.
pub(crate) struct DelayLine(VecDeque<(Vector2<f64>, f64)>);

impl DelayLine {
    /// A line for a run of `steps` steps: a delay of `steps` or more passes only zeros, so
    /// the line never needs more than `steps` slots (the same commands, bounded memory).
    pub(crate) fn new(delay: usize, steps: usize) -> DelayLine {
        DelayLine(std::iter::repeat_n((Vector2::zeros(), 0.0), delay.min(steps)).collect())
    }

    /// Takes this sample's command and gives the one the plant receives.
    pub(crate) fn pass(&mut self, input: Vector2<f64>, torque: f64) -> (Vector2<f64>, f64) {
        self.0.push_back((input, torque));
        self.0.pop_front().unwrap_or((input, torque))
    }
}

/// The controller's view of the obstacles at `t`: bounding balls grown by `R_a` (Assumption 2.1).
pub fn observe_obstacles(world: &World, t: f64, out: &mut [ObstacleBall]) {
    ObstacleView::new(world).observe(world, t, out)
}

/// The fixed part of the controller's view: each obstacle's local bounding ball and the body's
/// radius, computed once per run (a polygon's minimal circle is not per-step work).
pub struct ObstacleView {
    local_balls: Vec<(Vector2<f64>, f64)>,
    body_radius: f64,
    /// A still obstacle's ball (a static law without spin), the same bits at every `t >= 0`:
    /// computed once (issue #28: many far static discs cost the view a copy each).
    still: Vec<Option<Ball>>,
    /// The obstacles that are not still, in world order.
    moving: Vec<usize>,
    /// Whether [`Self::observe_kept`]'s buffer holds every still obstacle's ball already.
    kept: bool,
    /// Whether the last [`Self::observe_kept`] wrote only the moving obstacles' balls.
    only_moving: bool,
}

/// A ball as [`crate::world::Obstacle::ball_from`] gives it: centre, its velocity, radius.
type Ball = (Vector2<f64>, Vector2<f64>, f64);

impl ObstacleView {
    /// Precomputes the view of `world`.
    pub fn new(world: &World) -> ObstacleView {
        let local_balls: Vec<_> = world
            .obstacles
            .iter()
            .map(|o| o.shape.bounding_ball())
            .collect();
        let still: Vec<Option<Ball>> = world
            .obstacles
            .iter()
            .zip(&local_balls)
            .map(|(o, local)| {
                let still = matches!(o.motion, crate::world::motion::MotionLaw::Static { .. })
                    && o.spin.0 == 0.0;
                still.then(|| o.ball_from(*local, 0.0))
            })
            .collect();
        let moving = (0..world.obstacles.len())
            .filter(|&j| still[j].is_none())
            .collect();
        ObstacleView {
            local_balls,
            body_radius: world.body_radius(),
            still,
            moving,
            kept: false,
            only_moving: false,
        }
    }

    /// The balls at `t`, grown by `R_a`.
    pub fn observe(&self, world: &World, t: f64, out: &mut [ObstacleBall]) {
        for (j, slot) in out.iter_mut().enumerate().take(world.obstacles.len()) {
            *slot = self.ball(world, j, t);
        }
    }

    /// [`Self::observe`] into the same buffer at every call (a lane's): a still obstacle's
    /// slot, the same bits at every `t >= 0`, is written once, so that many far static discs
    /// cost a sample nothing here (issue #28).
    pub fn observe_kept(&mut self, world: &World, t: f64, out: &mut [ObstacleBall]) {
        let settled = t.is_finite() && t >= 0.0;
        self.only_moving = self.kept && settled;
        if !self.only_moving {
            self.observe(world, t, out);
            self.kept = settled;
            return;
        }
        for &j in &self.moving {
            if let Some(slot) = out.get_mut(j) {
                *slot = self.ball(world, j, t);
            }
        }
    }

    /// The obstacles whose balls the last [`Self::observe_kept`] wrote, ascending, when it
    /// left every other slot as the call before left it (`None` after it wrote them all):
    /// [`crate::control::Observation::rewritten`].
    pub fn rewritten(&self) -> Option<&[usize]> {
        self.only_moving.then_some(&self.moving[..])
    }

    /// Obstacle `j`'s ball at `t`, grown by `R_a`.
    fn ball(&self, world: &World, j: usize, t: f64) -> ObstacleBall {
        let (center, velocity, r) = match self.still[j] {
            Some(ball) if t.is_finite() && t >= 0.0 => ball,
            _ => world.obstacles[j].ball_from(self.local_balls[j], t),
        };
        ObstacleBall {
            center,
            velocity,
            radius: r + self.body_radius,
            ..ObstacleBall::default()
        }
    }
}
