//! The obstacle judge's broad phase (issue #28): an obstacle whose swept ball is far from the
//! body's over a step is proven clear over it by a rounding-safe gap, and its proof is skipped.
//!
//! Over a step of length `h` the body stays inside the ball about its chord of radius
//! `R + L_A h / 2`, and obstacle `j` (its sampled poses, and its law's path between them, which
//! may stray from the samples by the join error `e`) inside the ball about its chord of radius
//! `R_j + L_j h / 2 + max(e0, e1)` (the pair judge's [`SweptBall`]). Their rounding-safe gap
//! `G` is below every distance the proof would measure for that obstacle over the step: at
//! both samples, on the law, and between. The obstacle is pruned where `G` exceeds the margin
//! and every smallest value the certificate reports so far by `2 L h` more (a Lipschitz bound
//! from ends at least `G` is at least `G - L h / 2`): then nothing its proof would have
//! computed could be reported, counted or bisected, so the certificate is the one without
//! pruning, and `G` stands as its rounding-safe bound at the sample. What the trace shows is
//! still measured (the signed distance and the f64 step bound) unless far distances are off.

use super::{Judge, Previous};
use crate::certify::bound::{join_error, travel_up};
use crate::certify::pairs::SweptBall;
use crate::certify::swept::{lipschitz_bound, obstacle_speed_bound, point_speed_bound};
use crate::certify::{TOLERANCE, signed_distance};
use crate::world::Kinematics;

impl Judge {
    /// The smallest value the certificate could report from an obstacle that is pruned: above
    /// the margin and every minimum so far (infinite before the first step: all measured).
    fn floor(&self) -> f64 {
        self.margin
            .max(self.clearance.value)
            .max(self.swept_min.value)
            .max(self.proven_clearance.value)
            .max(self.proven_swept.value)
    }

    /// For the step that ends at `t` (none at the first sample): each obstacle's join error at
    /// `t`, the step's Lipschitz constant, and whether it is pruned (with its gap `G`). An
    /// obstacle the index skips keeps its constant join error and is pruned unvisited.
    pub(super) fn broad_phase(
        &mut self,
        t: f64,
        (body, obstacles, engine): (&Kinematics, &[Kinematics], &[bool]),
        prev: Option<&mut Previous>,
    ) {
        for &j in &self.index.active {
            if let (Some(o), Some(k)) = (self.obstacles.get(j), obstacles.get(j)) {
                self.join[j] = join_error(&o.law, t, k, o.reach);
            }
        }
        let Some(prev) = prev else {
            self.far.fill(false);
            return;
        };
        let h = t - prev.t;
        let body_speed = point_speed_bound(&prev.body, body, h, self.body_reach);
        let (p0, p1) = (prev.body.position, body.position);
        let own = SweptBall::over_chord(p0, p1, self.body_reach_bound, travel_up(body_speed * h));
        self.advance_index(&own, body_speed * h, obstacles, engine, prev);
        let floor = self.floor();
        self.pruned += self.index.skipped() as u64;
        let active = std::mem::take(&mut self.index.active);
        for &j in &active {
            let Some(k) = obstacles.get(j) else { continue };
            self.far[j] = false;
            let o = &self.obstacles[j];
            let o0 = &prev.obstacles[j];
            let lo = obstacle_speed_bound(&o.law, o0, k, (prev.t, t), o.reach);
            let l = body_speed + lo;
            self.lipschitz[j] = l;
            if !floor.is_finite() {
                continue;
            }
            let ball = self.obstacle_ball(j, (o0, k), lo * h, prev.join[j].max(self.join[j]));
            let gap = own.proven_gap(&ball);
            // The slack covers parry's own f64 error on the distances it would have measured.
            self.far[j] = gap > floor + 2.0 * l * h + TOLERANCE + 1e-9 * floor;
            self.gap[j] = gap;
            self.pruned += u64::from(self.far[j]);
            if self.far[j] && !engine.get(j).copied().unwrap_or(false) {
                self.offer_index(j, (o0, k), (&own, lo, gap, floor));
            }
        }
        self.index.active = active;
        self.close_index(own);
    }

    /// Obstacle `j`'s swept ball over a step between its samples `k0`, `k1`: its chord's,
    /// grown by half its travel bound `travel` and the larger join error `stray`.
    pub(super) fn obstacle_ball(
        &self,
        j: usize,
        (k0, k1): (&Kinematics, &Kinematics),
        travel: f64,
        stray: f64,
    ) -> SweptBall {
        let reach = self.obstacles[j].reach_bound;
        let mut ball = SweptBall::over_chord(k0.position, k1.position, reach, 0.0);
        ball.radius = (ball.radius + 0.5 * travel_up(travel) + stray) * (1.0 + 1e-15);
        ball
    }

    /// A pruned obstacle's sample: the signed distance if the trace shows it (or the engine
    /// reports a contact), and `G` as the rounding-safe bound there and on the law.
    pub(super) fn observe_far(
        &mut self,
        j: usize,
        (t, body, k): (f64, &Kinematics, &Kinematics),
        engine: bool,
    ) {
        let measure = self.far_distances[j] || engine;
        let d = if measure {
            signed_distance(
                self.body.as_ref(),
                body,
                self.obstacles[j].shape.as_ref(),
                k,
            )
        } else {
            f64::NAN
        };
        if measure {
            self.clearance.offer(d, t, j);
        }
        self.distances[j] = d;
        self.measured[j] = measure;
        (self.proven[j], self.joined[j], self.cheap[j]) = (self.gap[j], self.gap[j], true);
    }

    /// A pruned obstacle's step: only the f64 step bound the trace shows (NaN where an end
    /// was not measured).
    pub(super) fn step_far(&mut self, j: usize, prev: &Previous, h: f64) {
        let lower = if prev.measured[j] && self.measured[j] {
            lipschitz_bound(prev.distances[j], self.distances[j], self.lipschitz[j], h)
        } else {
            f64::NAN
        };
        self.swept[j] = lower;
        if !lower.is_nan() {
            self.swept_min.offer(lower, prev.t, j);
        }
    }

    /// Measures obstacle `j` at the previous sample where it was pruned and not measured, for
    /// a step that is not pruned.
    pub(super) fn catch_up(&self, j: usize, prev: &mut Previous) {
        if !prev.measured[j] {
            let o = &self.obstacles[j];
            let (b, k) = (&prev.body, &prev.obstacles[j]);
            prev.distances[j] = signed_distance(self.body.as_ref(), b, o.shape.as_ref(), k);
            prev.measured[j] = true;
        }
    }
}
