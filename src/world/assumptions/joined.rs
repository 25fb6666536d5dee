//! The `shape` model's checks on true shapes (parry, in the world layer only).
//!
//! Assumption 2.2 generalised: two distinct obstacles must at every sampled instant be either
//! at least `2 (r_c + R_a)` apart, so the zone fits between them, or joined (touching or
//! overlapping), so nothing can enter between them. Parts of one compound or wall are one
//! obstacle. A gap in between would let the zone in but not through: the QP can become
//! infeasible there, so it is refused with its place and the remedy. The pairs sampled are the
//! broad phase's candidates (as for balls); each obstacle's parry shape is built once.

use super::premises::{MAX_SAMPLES, Premises};
use super::separation::candidates;
use nalgebra::Vector2;
use parry2d_f64::math::Vector;
use parry2d_f64::query;
use parry2d_f64::shape::SharedShape;

/// A gap found between two obstacles: how wide, when, and where (midpoint of the gap).
struct Gap {
    width: f64,
    t: f64,
    at: Vector2<f64>,
}

impl Premises<'_> {
    /// Assumption 2.2 for the `shape` model.
    pub(super) fn joined(&self) -> Vec<String> {
        let mut out = Vec::new();
        let need = 2.0 * (self.rc + self.ra);
        let shapes = self.parry_shapes();
        let steps = self.world.steps().min(MAX_SAMPLES);
        for (i, j) in candidates(self, &[]) {
            let (Some(a), Some(b)) = (&shapes[i], &shapes[j]) else {
                continue;
            };
            let last = if self.still(i) && self.still(j) {
                0
            } else {
                steps
            };
            let mut worst: Option<Gap> = None;
            for k in 0..=last {
                let t = self.tf * k as f64 / steps as f64;
                let (pa, pb) = (self.pose(i, t), self.pose(j, t));
                let Ok(Some(c)) = query::contact(&pa, a.as_ref(), &pb, b.as_ref(), need) else {
                    continue;
                };
                if c.dist > 0.0 && c.dist < need && worst.as_ref().is_none_or(|w| c.dist < w.width)
                {
                    let mid = (c.point1 + c.point2) / 2.0;
                    worst = Some(Gap {
                        width: c.dist,
                        t,
                        at: Vector2::new(mid.x, mid.y),
                    });
                }
            }
            if let Some(g) = worst {
                out.push(self.gap_message(i, j, &g, need));
            }
        }
        out
    }

    fn gap_message(&self, i: usize, j: usize, g: &Gap, need: f64) -> String {
        let o = &self.world.obstacles;
        format!(
            "obstacles {} and {} leave a gap of {:.4} at t = {:.3}, near ({:.3}, {:.3}): \
                 the zone needs {need:.4} (2 (r_c + R_a)) to pass between them, and a narrower \
                 gap lets it in but not through. Widen the gap to at least {need:.4}, or join \
                 them (make them touch or overlap)",
            o[i].label(i),
            o[j].label(j),
            g.width,
            g.t,
            g.at.x,
            g.at.y,
        )
    }

    /// Distance from `point` to obstacle `j`'s true shape at `t` (0 inside).
    fn shape_distance(&self, shape: &SharedShape, j: usize, t: f64, point: Vector2<f64>) -> f64 {
        let p = Vector::new(point.x, point.y);
        shape.distance_to_point(&self.pose(j, t), p, true)
    }

    /// Assumption 2.3 on true shapes: the target disc grown by `R_a` is clear of every
    /// obstacle at `t_f`.
    pub(super) fn shapes_free_target(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (j, s) in self.parry_shapes().iter().enumerate() {
            let Some(s) = s else { continue };
            let label = self.world.obstacles[j].label(j);
            let d = self.shape_distance(s, j, self.tf, self.bo);
            if d < self.rr + self.ra {
                out.push(format!(
                    "obstacle {label} overlaps the target at t_f = {}: its true shape is {d:.4} \
                     from the target center, less than {:.4} (r_R + R_a)",
                    self.tf,
                    self.rr + self.ra
                ));
            }
        }
        out
    }

    /// The initial zone on true shapes: `C(0)` grown by `R_a` is clear of every obstacle.
    pub(super) fn shapes_initial_zone(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (j, s) in self.parry_shapes().iter().enumerate() {
            let Some(s) = s else { continue };
            let label = self.world.obstacles[j].label(j);
            let d0 = self.shape_distance(s, j, 0.0, self.x0);
            if d0 < self.rc + self.ra {
                out.push(format!(
                    "the initial zone around x(0) = ({:.3}, {:.3}) overlaps obstacle {label}: \
                     its true shape is {d0:.4} away, less than {:.4} (r_c + R_a)",
                    self.x0.x,
                    self.x0.y,
                    self.rc + self.ra
                ));
            }
        }
        out
    }
}
