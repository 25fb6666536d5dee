//! The controller's broad phase over still obstacles (issue #28): an avoid row that cannot bind
//! is not built, loaded or screened, so the CBF-QP's cost follows what is near.
//!
//! A still obstacle `j` (ball centre `b`, no velocity, no velocity error, seen) has the avoid row
//! (paper eqs. 6 and 9) `2 (c - b) . u + alpha (d^2 - R^2) >= 0`, `d = |c - b|`, with `R` its
//! grown radius: `r_j`, the centre's error bound, `r_c` and the sampling inflation `|u_last| h / 2`
//! (`VczController::fill_avoid`). By Cauchy-Schwarz the row holds at every `u` with
//! `|u| <= beta = alpha (d^2 - R^2) / (2 d)`, its *budget*.
//!
//! **Drift.** `beta = alpha/2 (d - R^2 / d)` rises with `d` at a rate in `[alpha/2, alpha]` and
//! falls with `R` at a rate at most `alpha` while `R <= d`. The zone centre moves `|dc|` a sample
//! and `R` grows only through the last answer's speed, by `max(0, d|u_last|) h / 2`; their sum
//! over samples is the drift `D`. A budget computed at drift `D_k` is therefore at least
//! `beta_k - alpha (D - D_k)` later, as long as that bound stays positive (where it first
//! reached zero the row's `R <= d` would already fail, and before that the rates hold).
//!
//! **The skip.** A row enters the skip with a budget of at least [`ENTER`] times the speed cap
//! `v` (`sqrt 2` times the zone speed limit, else twice the nominal's top speed), and is built
//! again once its bound falls under `v`, or its ball changes at all. The QP is solved on the
//! rows left; its answer `u*` is the whole QP's when `|u*|` is within every skipped row's
//! bound (then it meets them all: the working-set argument of `qp::screen`). If it is not,
//! every row comes back and the QP is solved again, so the answer is always the QP's on
//! every row. An infeasible reduced QP makes the whole one infeasible too.

use super::ObstacleBall;
use nalgebra::Vector2;

/// A row leaves the QP at a budget of `ENTER` speed caps, and comes back under one: the
/// margin is how far the zone may drift before the row is looked at again.
pub const ENTER: f64 = 2.0;

/// The broad phase's state for one controller.
#[derive(Clone, Debug)]
pub struct FarRows {
    /// The speed cap `v` the skipped rows are kept valid for (`None`: nothing is skipped).
    cap: Option<f64>,
    alpha: f64,
    half_period: f64,
    zone_radius: f64,
    drift: f64,
    last: Option<(Vector2<f64>, f64)>,
    /// Per obstacle, its budget on the drift scale (`beta_k + alpha D_k`; `-inf` when its row
    /// is built) and the ball it was computed for (any change brings the row back).
    keys: Vec<f64>,
    balls: Vec<(Vector2<f64>, f64)>,
    near: Vec<usize>,
    /// The least skipped budget bound at this sample.
    floor: f64,
    reruns: usize,
}

impl FarRows {
    /// For `alpha_avoid`, the controller period `h`, `r_c` and the speed cap `v` (`None`
    /// turns the skip off: every row is built).
    pub fn new(alpha: f64, period: f64, zone_radius: f64, cap: Option<f64>) -> FarRows {
        FarRows {
            cap: cap.filter(|v| v.is_finite() && *v > 0.0 && alpha > 0.0 && period > 0.0),
            alpha,
            half_period: period / 2.0,
            zone_radius,
            drift: 0.0,
            last: None,
            keys: Vec::new(),
            balls: Vec::new(),
            near: Vec::new(),
            floor: f64::INFINITY,
            reruns: 0,
        }
    }

    /// The obstacles whose rows this sample builds, ascending (world order).
    pub fn near(&self) -> &[usize] {
        &self.near
    }

    /// The least budget bound of a row left out at this sample (`inf` with none): an answer
    /// within it meets them all.
    pub fn floor(&self) -> f64 {
        self.floor
    }

    /// Samples whose answer left a skipped row's bound and were solved again on every row.
    pub fn reruns(&self) -> usize {
        self.reruns
    }

    /// Picks this sample's rows at zone centre `c`, the last answer's speed `speed` being
    /// the one `fill_avoid` inflates with.
    pub fn pick(&mut self, obstacles: &[ObstacleBall], c: Vector2<f64>, speed: f64) {
        self.near.clear();
        self.floor = f64::INFINITY;
        let n = obstacles.len();
        self.keys.resize(n, f64::NEG_INFINITY);
        self.balls.resize(n, (Vector2::zeros(), 0.0));
        let Some(cap) = self.cap else {
            self.near.extend(0..n);
            return;
        };
        if let Some((c0, s0)) = self.last {
            self.drift += (c - c0).norm() + (speed - s0).max(0.0) * self.half_period;
        }
        self.last = Some((c, speed));
        let (alpha, drift, inflate) = (
            self.alpha,
            self.drift,
            self.zone_radius + speed * self.half_period,
        );
        // A local floor: kept in `self` it was a store per obstacle on the loop's critical path.
        let mut floor = f64::INFINITY;
        for (j, ((o, key), ball)) in obstacles
            .iter()
            .zip(&mut self.keys)
            .zip(&mut self.balls)
            .enumerate()
        {
            let still = !o.hidden
                & (o.velocity.x == 0.0)
                & (o.velocity.y == 0.0)
                & (o.uncertainty.center_velocity == 0.0);
            let radius = o.radius + o.uncertainty.center;
            let bound = *key - alpha * drift;
            if still & (bound >= cap) & (o.center == ball.0) & (radius == ball.1) {
                floor = floor.min(bound);
                continue;
            }
            *key = f64::NEG_INFINITY;
            if still {
                let d = (c - o.center).norm();
                let r = radius + inflate;
                let budget = alpha * (d * d - r * r) / (2.0 * d);
                if budget >= ENTER * cap {
                    *key = budget + alpha * drift;
                    *ball = (o.center, radius);
                    floor = floor.min(budget);
                    continue;
                }
            }
            self.near.push(j);
        }
        self.floor = floor;
    }

    /// Whether the reduced QP's answer `u` meets every skipped row (always, with none).
    pub fn covers(&self, u: Vector2<f64>) -> bool {
        // A relative margin far above the rounding of the budgets' sums.
        u.norm() <= self.floor * (1.0 - 1e-9)
    }

    /// Brings every row back for this sample (the answer left a skipped row's bound); the
    /// rows are skipped again from the next sample on, where their budgets allow.
    pub fn release(&mut self, obstacles: usize) {
        self.reruns += 1;
        self.keys.fill(f64::NEG_INFINITY);
        self.near.clear();
        self.near.extend(0..obstacles);
        self.floor = f64::INFINITY;
    }
}
