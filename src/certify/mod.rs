//! The independent judge (DESIGN §2.5): true shapes, engine poses, exact distances.
//!
//! It is built from the world's geometry alone and fed the plant's true poses and velocities
//! after every step. It never reads the controller: no barrier values, no zone radius, no
//! bounding balls. (A test fails if any file here names the controller's module.)

mod geometry;

pub use geometry::{farthest_distance, signed_distance};

use crate::world::shape::ShapeSpec;
use crate::world::{Kinematics, ReachMode, World};
use nalgebra::Vector2;
use parry2d_f64::shape::{Ball, SharedShape};
use serde::Serialize;

/// Margin below which a swept bound does not certify a step (float and GJK tolerance).
pub const TOLERANCE: f64 = 1e-9;

/// The judge's verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Every step's swept bound is clear, and the target was reached at `t_f`.
    Certified,
    /// A sample touched or penetrated an obstacle, or the run ended outside the target.
    Violated,
    /// Nothing was seen to touch, but something could not be proven: a swept bound failed
    /// between clear samples, or the run stopped before `t_f`.
    Inconclusive,
}

impl Verdict {
    /// The name used in tables and JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Certified => "certified",
            Verdict::Violated => "violated",
            Verdict::Inconclusive => "inconclusive",
        }
    }
}

/// The first sampled contact.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Contact {
    /// When.
    pub time: f64,
    /// Which obstacle (world order).
    pub obstacle: usize,
    /// Penetration depth (>= 0; 0 is exact touching).
    pub depth: f64,
}

/// The judge's answer for one run, with its witness.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Certificate {
    /// The verdict.
    pub verdict: Verdict,
    /// Smallest sampled signed distance to any obstacle.
    pub min_clearance: f64,
    /// When it happened.
    pub min_clearance_time: f64,
    /// To which obstacle (`null` with no obstacles).
    pub min_clearance_obstacle: Option<usize>,
    /// Smallest Lipschitz lower bound over any step.
    pub min_swept_bound: f64,
    /// When (start of the step).
    pub min_swept_time: f64,
    /// For which obstacle.
    pub min_swept_obstacle: Option<usize>,
    /// Steps whose swept bound was not above [`TOLERANCE`] although both samples were clear.
    pub unproven_steps: usize,
    /// The first sampled contact, if any.
    pub first_violation: Option<Contact>,
    /// Whether the run reached `t_f`.
    pub completed: bool,
    /// Whether the target held the body (reference point or whole shape) at `t_f`.
    pub reached: bool,
    /// `|x(t_f) - b_R|`.
    pub final_distance: f64,
    /// Why the verdict is not `certified`, in words.
    pub reasons: Vec<String>,
}

struct Best {
    value: f64,
    time: f64,
    obstacle: Option<usize>,
}

impl Best {
    fn new() -> Best {
        Best {
            value: f64::INFINITY,
            time: 0.0,
            obstacle: None,
        }
    }
    fn offer(&mut self, value: f64, time: f64, obstacle: usize) {
        if value < self.value {
            *self = Best {
                value,
                time,
                obstacle: Some(obstacle),
            };
        }
    }
}

/// One run's judge.
pub struct Judge {
    body: SharedShape,
    body_spec: Option<ShapeSpec>,
    body_reach: f64,
    obstacles: Vec<(SharedShape, f64)>,
    target: (Vector2<f64>, f64, ReachMode),
    horizon: f64,
    prev: Option<(f64, f64, Vec<f64>, Vec<f64>)>,
    distances: Vec<f64>,
    swept: Vec<f64>,
    speeds: Vec<f64>,
    clearance: Best,
    swept_min: Best,
    unproven: usize,
    first_violation: Option<Contact>,
    last_body: Option<(f64, Kinematics)>,
}

/// Errors of the judge: a shape it cannot measure.
#[derive(Debug, thiserror::Error)]
pub enum CertifyError {
    /// A world shape could not be turned into a parry shape.
    #[error("cannot certify: {0}")]
    Shape(String),
}

impl Judge {
    /// Builds the judge from the world's true geometry only.
    pub fn new(world: &World) -> Result<Judge, CertifyError> {
        let body = match world.body_shape() {
            Some(s) => s.to_parry().map_err(|e| CertifyError::Shape(format!("body: {e}")))?,
            None => SharedShape::new(Ball::new(0.0)),
        };
        let obstacles = world
            .obstacles
            .iter()
            .enumerate()
            .map(|(j, o)| {
                o.shape
                    .to_parry()
                    .map(|s| (s, o.shape.reach_from_origin()))
                    .map_err(|e| CertifyError::Shape(format!("obstacle {}: {e}", o.label(j))))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let n = obstacles.len();
        Ok(Judge {
            body,
            body_spec: world.body_shape(),
            body_reach: world.body_radius(),
            obstacles,
            target: (world.target_center(), world.target.radius.0, world.target.reach),
            horizon: world.horizon.0,
            prev: None,
            distances: vec![f64::INFINITY; n],
            swept: vec![f64::INFINITY; n],
            speeds: vec![0.0; n],
            clearance: Best::new(),
            swept_min: Best::new(),
            unproven: 0,
            first_violation: None,
            last_body: None,
        })
    }

    /// Judges one sample: the body's and the obstacles' true poses and twists at `t`.
    pub fn observe(&mut self, t: f64, body: &Kinematics, obstacles: &[Kinematics]) {
        let body_speed = body.velocity.norm() + body.spin.abs() * self.body_reach;
        for (j, ((shape, reach), k)) in self.obstacles.iter().zip(obstacles).enumerate() {
            let d = signed_distance(self.body.as_ref(), body, shape.as_ref(), k);
            self.distances[j] = d;
            self.speeds[j] = body_speed + k.velocity.norm() + k.spin.abs() * reach;
            self.clearance.offer(d, t, j);
            if d <= 0.0 && self.first_violation.is_none() {
                self.first_violation = Some(Contact {
                    time: t,
                    obstacle: j,
                    depth: -d,
                });
            }
        }
        if let Some((t0, _, d0, l0)) = &self.prev {
            let h = t - t0;
            for j in 0..self.obstacles.len() {
                // d is L-Lipschitz along the interpolated motion; take the larger endpoint speed
                // so the bound holds for either endpoint's velocity driving the step.
                let l = self.speeds[j].max(l0[j]);
                let bound = (d0[j] + self.distances[j] - l * h) / 2.0;
                self.swept[j] = bound;
                self.swept_min.offer(bound, *t0, j);
                if bound <= TOLERANCE && d0[j] > 0.0 && self.distances[j] > 0.0 {
                    self.unproven += 1;
                }
            }
        }
        match &mut self.prev {
            Some((t0, _, d0, l0)) => {
                *t0 = t;
                d0.copy_from_slice(&self.distances);
                l0.copy_from_slice(&self.speeds);
            }
            None => self.prev = Some((t, 0.0, self.distances.clone(), self.speeds.clone())),
        }
        self.last_body = Some((t, *body));
    }

    /// Signed distances of the last sample, one per obstacle.
    pub fn distances(&self) -> &[f64] {
        &self.distances
    }

    /// Swept lower bounds over the step that ended at the last sample.
    pub fn swept_bounds(&self) -> &[f64] {
        &self.swept
    }

    /// Closes the run and returns the certificate.
    pub fn finish(&self) -> Certificate {
        let (center, radius, mode) = self.target;
        let (t_end, body) = self.last_body.unwrap_or((
            0.0,
            Kinematics {
                position: Vector2::repeat(f64::NAN),
                ..Kinematics::rest()
            },
        ));
        let completed = t_end >= self.horizon - 1e-9;
        let final_distance = (body.position - center).norm();
        let inside = match mode {
            ReachMode::Point => final_distance <= radius,
            ReachMode::Shape => farthest_distance(self.body_spec.as_ref(), &body, center) <= radius,
        };
        let reached = completed && inside;
        let mut reasons = Vec::new();
        if let Some(c) = &self.first_violation {
            reasons.push(format!(
                "touched obstacle #{} at t = {:.4} (depth {:.3e})",
                c.obstacle, c.time, c.depth
            ));
        }
        if !completed {
            reasons.push(format!("the run stopped at t = {t_end:.4}, before t_f = {}", self.horizon));
        } else if !reached {
            reasons.push(format!(
                "missed the target: at t_f the body is {final_distance:.4} from its center (radius {radius})"
            ));
        }
        if self.unproven > 0 {
            reasons.push(format!(
                "{} step(s) between clear samples could not be proven clear (swept bound {:.3e} at t = {:.4})",
                self.unproven, self.swept_min.value, self.swept_min.time
            ));
        }
        let verdict = if self.first_violation.is_some() || (completed && !reached) {
            Verdict::Violated
        } else if !completed || self.unproven > 0 {
            Verdict::Inconclusive
        } else {
            Verdict::Certified
        };
        Certificate {
            verdict,
            min_clearance: self.clearance.value,
            min_clearance_time: self.clearance.time,
            min_clearance_obstacle: self.clearance.obstacle,
            min_swept_bound: self.swept_min.value,
            min_swept_time: self.swept_min.time,
            min_swept_obstacle: self.swept_min.obstacle,
            unproven_steps: self.unproven,
            first_violation: self.first_violation.clone(),
            completed,
            reached,
            final_distance,
            reasons,
        }
    }
}
