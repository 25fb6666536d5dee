//! The obstacle sensor between the world and the controller (issue #31): each obstacle's true
//! pose, taken `delay` samples ago, every `rate` samples, with bounded (or Gaussian) noise, and
//! only when its bounding ball is within `range` of the body; the controller's estimator
//! ([`crate::control::perceive`]) turns what arrives into balls, poses and error bounds.
//!
//! The first snapshot is the world at `t = 0` (a sample earlier than `delay` delivers it, as a
//! map known at the start). An obstacle missing from a snapshot is hidden: its row goes, and a
//! later sight starts a new track (the range premise, `world::perception`, keeps a first sight
//! far enough away). The sensor draws from a stream of its own, three draws per obstacle per
//! update in world order, so it never shifts the plant's or the body sensor's draws.

use crate::control::ObstacleBall;
use crate::control::perceive::{self, Bounds, Measurement, Track, Uncertainty};
use crate::control::shape::ObstaclePose;
use crate::world::perception::{NoiseKind, ObstacleSensing, motion_bounds};
use crate::world::{Kinematics, World};
use nalgebra::{Rotation2, Vector2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::Distribution;
use std::collections::VecDeque;

/// Where a hidden obstacle is said to be (each coordinate, m): past any world's coordinates
/// (`range::COORDINATE` ends at 1e6), so a row a controller writes for it anyway never binds.
const FAR: f64 = 1e9;

/// One body's obstacle sensor and the controller's tracks of what it saw.
pub(crate) struct Perception {
    sensing: ObstacleSensing,
    rng: ChaCha8Rng,
    /// `(t, true body position)` of the last `delay + 1` samples, oldest first.
    past: VecDeque<(f64, Vector2<f64>)>,
    /// Samples sensed so far.
    sample: usize,
    tracks: Vec<Track>,
    /// Each obstacle's bounding ball in its frame (centre, radius).
    local: Vec<(Vector2<f64>, f64)>,
    body_radius: f64,
}

impl Perception {
    /// The sensor of `world` with `sensing`, or `None` when it is off (the laws, exactly).
    pub(crate) fn new(world: &World, seed: u64, sensing: ObstacleSensing) -> Option<Perception> {
        if !sensing.on() {
            return None;
        }
        let period = sensing.rate as f64 * world.dt();
        let tracks = motion_bounds(world)
            .into_iter()
            .map(|m| {
                let bounds = Bounds {
                    noise: sensing.stated_noise(),
                    angle_noise: sensing.stated_angle(),
                    speed: m.speed,
                    accel: m.accel,
                    spin: m.spin,
                };
                Track::new(bounds, period)
            })
            .collect();
        Some(Perception {
            sensing,
            rng: ChaCha8Rng::seed_from_u64(seed ^ 0x6f62_7374_6163_6c65),
            past: VecDeque::with_capacity(sensing.delay.saturating_add(1).min(4096)),
            sample: 0,
            tracks,
            local: world
                .obstacles
                .iter()
                .map(|o| o.shape.bounding_ball())
                .collect(),
            body_radius: world.body_radius(),
        })
    }

    /// One sample at `t`: the sensor reads (on an update sample), the tracks estimate, and
    /// `balls` and `poses` get what the controller is told.
    pub(crate) fn observe(
        &mut self,
        world: &World,
        (t, body): (f64, &Kinematics),
        balls: &mut [ObstacleBall],
        poses: &mut [ObstaclePose],
    ) {
        self.past.push_back((t, body.position));
        if self.past.len() > self.sensing.delay.saturating_add(1) {
            self.past.pop_front();
        }
        if self.sample.is_multiple_of(self.sensing.rate) {
            self.read(world);
        }
        self.sample += 1;
        for (j, (ball, pose)) in balls.iter_mut().zip(poses.iter_mut()).enumerate() {
            let Some(est) = self.tracks[j].estimate(t) else {
                // Far off and still, for a controller that does not read `hidden`.
                let far = Vector2::repeat(FAR);
                *ball = ObstacleBall {
                    center: far,
                    hidden: true,
                    ..ObstacleBall::default()
                };
                *pose = ObstaclePose {
                    position: far,
                    ..ObstaclePose::default()
                };
                continue;
            };
            let (local, r) = self.local[j];
            *ball = perceive::ball(&est, local, r + self.body_radius);
            if !self.sensing.margin {
                ball.uncertainty = Uncertainty::default();
            }
            *pose = ObstaclePose {
                position: est.position,
                angle: est.angle,
                velocity: est.velocity,
                spin: est.spin,
            };
        }
    }

    /// One snapshot: the oldest remembered sample's truth, measured, for every obstacle.
    fn read(&mut self, world: &World) {
        let Some(&(stamp, from)) = self.past.front() else {
            return;
        };
        let p = self.sensing.position_noise_at(stamp, world.horizon.0);
        for (j, o) in world.obstacles.iter().enumerate() {
            let (noise, turn) = self.draw(p);
            let k = o.kinematics(stamp);
            let (local, r) = self.local[j];
            let centre = k.position + Rotation2::new(k.angle) * local;
            if (centre - from).norm() - r > self.sensing.range {
                self.tracks[j].lose();
                continue;
            }
            self.tracks[j].push(Measurement {
                stamp,
                position: k.position + noise,
                angle: k.angle + turn,
            });
        }
    }

    /// One obstacle's position noise of radius (or sigma) `p` and its angle noise (three
    /// draws, whatever the values).
    fn draw(&mut self, p: f64) -> (Vector2<f64>, f64) {
        let a = self.sensing.angle_noise;
        match self.sensing.kind {
            NoiseKind::Disc => {
                let (u, phi, w): (f64, f64, f64) =
                    (self.rng.random(), self.rng.random(), self.rng.random());
                let rho = p * u.sqrt();
                let phi = std::f64::consts::TAU * phi;
                (
                    Vector2::new(rho * phi.cos(), rho * phi.sin()),
                    a * (2.0 * w - 1.0),
                )
            }
            NoiseKind::Gaussian => {
                let mut z = || -> f64 { rand_distr::StandardNormal.sample(&mut self.rng) };
                let (x, y, w) = (z(), z(), z());
                (Vector2::new(p * x, p * y), a * w)
            }
        }
    }
}
