//! A user's controller, written against the public `Controller` trait alone: a sampling
//! safety filter. Each sample it tries velocities around a goal-seeking one and keeps the
//! closest that satisfies a control barrier condition on every obstacle ball, then tracks it
//! with an integral velocity loop (no model of the plant: the loop learns the input it needs).

use vcz::control::{Action, Controller, Observation, QpPath, QpStatus};
use vcz::na::Vector2;
use vcz::world::World;

/// The sampler's tuning.
#[derive(Clone, Copy, Debug)]
pub struct Tuning {
    /// Cruise speed toward the target.
    pub max_speed: f64,
    /// Barrier rate `alpha` in `h' >= -alpha h`.
    pub alpha: f64,
    /// Extra clearance kept around each ball.
    pub margin: f64,
    /// Proportional gain of a force-driven body's velocity loop (force per unit error).
    pub kp: f64,
    /// Its integral gain (force per unit error per second).
    pub ki: f64,
    /// A first-order plant's loop: the input moves by this times the velocity error each
    /// sample (stable for input gains up to `2 / step`).
    pub step: f64,
}

/// The sampling CBF controller.
pub struct Sampler {
    target: Vector2<f64>,
    tuning: Tuning,
    period: f64,
    integral: Vector2<f64>,
    /// The world asks for a first-order law (`controller.gain`): the input is a velocity.
    first_order: bool,
}

impl Sampler {
    /// Reads only what any controller may: the target and the sample period.
    pub fn new(world: &World, tuning: Tuning) -> Sampler {
        Sampler {
            target: world.target_center(),
            tuning,
            period: world.dt(),
            integral: Vector2::zeros(),
            first_order: world.controller.gain.is_some(),
        }
    }

    /// How far `v` is from breaking `h' >= -alpha h` on the worst ball (positive: safe):
    /// every obstacle ball, and in a world of several bodies every other body's published
    /// zone (its centre stepped over the period by its velocity, its radius grown by this
    /// body's own), each body taking half of each pair's constraint.
    fn slack(&self, obs: &Observation, v: Vector2<f64>) -> f64 {
        let t = &self.tuning;
        let barrier = |center: Vector2<f64>, velocity: Vector2<f64>, r: f64, share: f64| {
            let d = obs.position - center;
            let h = d.norm_squared() - r * r;
            2.0 * d.dot(&(v - velocity)) + share * t.alpha * h
        };
        let balls = obs
            .obstacles
            .iter()
            .map(|b| barrier(b.center, b.velocity, b.radius + t.margin, 1.0));
        let own = obs.peers.own;
        let peers = obs.peers.others().map(|z| {
            let center = z.center + z.velocity * self.period;
            barrier(center, Vector2::zeros(), z.radius + own, 0.5)
        });
        balls.chain(peers).fold(f64::INFINITY, f64::min)
    }

    /// The safe velocity nearest the goal-seeking one, among rotated and slowed copies.
    fn choose(&self, obs: &Observation) -> Vector2<f64> {
        let to_goal = self.target - obs.position;
        let nominal = if to_goal.norm() > self.tuning.max_speed {
            to_goal.normalize() * self.tuning.max_speed
        } else {
            to_goal
        };
        let mut best = (f64::INFINITY, f64::NEG_INFINITY, Vector2::zeros());
        for k in 0..24 {
            let angle = std::f64::consts::PI * f64::from(k) / 12.0;
            let rot = vcz::na::Rotation2::new(angle);
            for scale in [1.0, 0.75, 0.5, 0.25] {
                let v = rot * nominal * scale;
                let slack = self.slack(obs, v);
                let cost = (v - nominal).norm();
                let safe = slack >= 0.0;
                let better = if safe {
                    cost < best.0
                } else {
                    best.0.is_infinite() && slack > best.1
                };
                if better {
                    best = (if safe { cost } else { f64::INFINITY }, slack, v);
                }
            }
        }
        best.2
    }
}

impl Controller for Sampler {
    fn act(&mut self, obs: &Observation) -> Action {
        let v_des = self.choose(obs);
        let error = v_des - obs.velocity;
        let input = if self.first_order {
            // u_k = u_{k-1} + step (v_des - v): learns g^-1 (v_des - f - w) without a model.
            self.integral += error * self.tuning.step;
            self.integral
        } else {
            self.integral += error * self.tuning.ki * self.period;
            v_des + error * self.tuning.kp + self.integral
        };
        Action {
            input,
            zone_center: obs.position,
            zone_velocity: v_des,
            qp_status: QpStatus::None,
            qp_path: QpPath::None,
            ..Action::default()
        }
    }
}

/// The factory the examples hand to `vcz::Testbed`.
pub fn factory(tuning: Tuning) -> vcz::ControllerFactory {
    vcz::ControllerFactory::new("sampler", move |world| {
        Ok(Box::new(Sampler::new(world, tuning)))
    })
}

/// A tuning that suits the repository's worlds.
pub const TUNING: Tuning = Tuning {
    max_speed: 2.0,
    alpha: 2.0,
    margin: 0.35,
    kp: 4.0,
    ki: 20.0,
    step: 1.0,
};
