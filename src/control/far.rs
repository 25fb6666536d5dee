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
//! moves with `R` at a rate at most `alpha` in size while `|R| <= d`. The zone centre moves
//! `|dc|` a sample and `R` only through the last answer's speed, by `|d|u_last|| h / 2`; their
//! sum over samples is the drift `D`. A budget computed at drift `D_k` is therefore at least
//! `beta_k - alpha (D - D_k)` later, as long as that bound stays positive (where it first
//! reached zero `|R| <= d` would already fail, and before that the rates hold); a slack of
//! `1e-9` of the key and the drift term covers their rounding.
//!
//! **The skip.** A row enters the skip with a budget of at least [`ENTER`] times the speed cap
//! `v` (1.5 times the zone speed limit, past the box's `sqrt 2`, else twice the nominal's top
//! speed), and is built again once its bound falls under `v`, or its ball changes at all. The QP is solved on the
//! rows left; its answer `u*` is the whole QP's when `|u*|` is within every skipped row's
//! bound (then it meets them all: the working-set argument of `qp::screen`). If it is not,
//! every row comes back and the QP is solved again, so the answer is always the QP's on
//! every row. An infeasible reduced QP makes the whole one infeasible too.

//!
//! **Unvisited.** When the observation says which balls may have changed
//! ([`super::Observation::rewritten`]), a left-out row is not visited at all: the others are
//! the same bits as at the last sample, so only the listed ones are checked, and the rows
//! whose bound falls under the cap surface from a min-heap on their keys. The rows built and
//! the floor are the ones a visit of every obstacle gives (`tests/control_far.rs` runs both).

use super::ObstacleBall;
use crate::stamped::Stamped;
use nalgebra::Vector2;
use std::collections::BinaryHeap;

/// A row leaves the QP at a budget of `ENTER` speed caps, and comes back under one: the
/// margin is how far the zone may drift before the row is looked at again.
pub const ENTER: f64 = 2.0;

/// A left-out row's budget bound from its key and the drift term `alpha D`, less a slack far
/// above the rounding of the sums they are made of (increasing in `key`, so the heap's least
/// key has the least bound).
fn bound(key: f64, drift: f64) -> f64 {
    key - drift - 1e-9 * (key.abs() + drift.abs())
}

/// Whether a ball's row may be left out at all: seen, without velocity or velocity error.
fn still(o: &ObstacleBall) -> bool {
    !o.hidden
        & (o.velocity.x == 0.0)
        & (o.velocity.y == 0.0)
        & (o.uncertainty.center_velocity == 0.0)
}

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
    generation: Vec<u32>,
    /// The left-out rows by key and the built ones ascending, for the unvisited path; kept
    /// only while `synced` (a visit of every obstacle leaves them stale).
    heap: BinaryHeap<Stamped>,
    built: Vec<usize>,
    synced: bool,
    /// `built` needs listing again (a row left or came back).
    stale: bool,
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
            generation: Vec::new(),
            heap: BinaryHeap::new(),
            built: Vec::new(),
            synced: false,
            stale: false,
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
    /// the one `fill_avoid` inflates with; `rewritten` as [`super::Observation::rewritten`]
    /// (`None`: every obstacle is visited).
    pub fn pick(
        &mut self,
        obstacles: &[ObstacleBall],
        rewritten: Option<&[usize]>,
        c: Vector2<f64>,
        speed: f64,
    ) {
        self.near.clear();
        self.floor = f64::INFINITY;
        let n = obstacles.len();
        if n != self.keys.len() {
            self.keys.resize(n, f64::NEG_INFINITY);
            self.balls.resize(n, (Vector2::zeros(), 0.0));
            self.generation.resize(n, 0);
            self.synced = false;
        }
        let Some(cap) = self.cap else {
            self.near.extend(0..n);
            return;
        };
        if let Some((c0, s0)) = self.last {
            self.drift += (c - c0).norm() + (speed - s0).abs() * self.half_period;
        }
        self.last = Some((c, speed));
        match rewritten {
            Some(list) if self.synced => self.pick_unvisited(obstacles, list, c, (speed, cap)),
            _ => {
                self.pick_visiting(obstacles, c, (speed, cap));
                if rewritten.is_some() {
                    self.sync();
                } else {
                    self.synced = false;
                }
            }
        }
    }

    /// Obstacle `j`'s row examined afresh (it is built this sample, or its key is reset): left
    /// out with its key when still with a budget of [`ENTER`] caps, else pushed to `near`.
    fn examine(&mut self, j: usize, o: &ObstacleBall, c: Vector2<f64>, (speed, cap): (f64, f64)) {
        self.keys[j] = f64::NEG_INFINITY;
        if still(o) {
            let radius = o.radius + o.uncertainty.center;
            let d = (c - o.center).norm();
            let r = radius + self.zone_radius + speed * self.half_period;
            let budget = self.alpha * (d * d - r * r) / (2.0 * d);
            // A budget that overflowed stays in: the whole QP refuses its row (not finite).
            if budget.is_finite() && budget >= ENTER * cap {
                let key = budget + self.alpha * self.drift;
                self.keys[j] = key;
                self.balls[j] = (o.center, radius);
                self.floor = self.floor.min(bound(key, self.alpha * self.drift));
                if self.synced {
                    self.leave(j, key);
                }
                return;
            }
        }
        self.near.push(j);
    }

    /// Every obstacle visited: a left-out row stays out while still, with the same ball and
    /// its bound at least the cap.
    fn pick_visiting(&mut self, obstacles: &[ObstacleBall], c: Vector2<f64>, sc: (f64, f64)) {
        let ad = self.alpha * self.drift;
        // A local floor: kept in `self` it was a store per obstacle on the loop's critical path.
        let mut floor = f64::INFINITY;
        for (j, o) in obstacles.iter().enumerate() {
            let bound = bound(self.keys[j], ad);
            let ball = self.balls[j];
            let radius = o.radius + o.uncertainty.center;
            if still(o) & (bound >= sc.1) & (o.center == ball.0) & (radius == ball.1) {
                floor = floor.min(bound);
                continue;
            }
            self.examine(j, o, c, sc);
        }
        self.floor = self.floor.min(floor);
    }

    /// Only the listed balls, the rows whose bound surfaces under the cap and the built rows
    /// visited: the others are the last sample's, bit for bit.
    fn pick_unvisited(
        &mut self,
        obstacles: &[ObstacleBall],
        list: &[usize],
        c: Vector2<f64>,
        sc: (f64, f64),
    ) {
        for &j in list {
            let (Some(o), Some(&key)) = (obstacles.get(j), self.keys.get(j)) else {
                continue;
            };
            let ball = self.balls[j];
            let radius = o.radius + o.uncertainty.center;
            if key > f64::NEG_INFINITY && !(still(o) & (o.center == ball.0) & (radius == ball.1)) {
                self.come_back(j);
            }
        }
        let ad = self.alpha * self.drift;
        while let Some(top) = self.heap.peek().copied() {
            if top.generation != self.generation[top.item] {
                self.heap.pop();
            } else if bound(top.key, ad) >= sc.1 {
                break;
            } else {
                self.heap.pop();
                self.come_back(top.item);
            }
        }
        if self.stale {
            let keys = &self.keys;
            self.built.clear();
            self.built
                .extend((0..keys.len()).filter(|&j| keys[j] == f64::NEG_INFINITY));
            self.stale = false;
        }
        let built = std::mem::take(&mut self.built);
        for &j in &built {
            self.examine(j, &obstacles[j], c, sc);
        }
        self.built = built;
        while let Some(top) = self.heap.peek().copied() {
            if top.generation == self.generation[top.item] {
                self.floor = self.floor.min(bound(top.key, ad));
                break;
            }
            self.heap.pop();
        }
    }

    /// Obstacle `j`'s row out of the QP from this sample, under `key`. Stale entries surface
    /// only at the top, so past twice the obstacles the heap is laid again from the keys: its
    /// size stays bounded by the obstacles, not the horizon.
    fn leave(&mut self, j: usize, key: f64) {
        self.heap.push(Stamped {
            key,
            item: j,
            generation: self.generation[j],
        });
        self.stale = true;
        if self.heap.len() > 2 * self.keys.len() + 16 {
            let (keys, generation) = (&self.keys, &self.generation);
            let live = (0..keys.len())
                .filter(|&j| keys[j] > f64::NEG_INFINITY)
                .map(|j| Stamped {
                    key: keys[j],
                    item: j,
                    generation: generation[j],
                });
            self.heap = live.collect();
        }
    }

    /// Obstacle `j`'s row built again (its heap entry now stale).
    fn come_back(&mut self, j: usize) {
        self.keys[j] = f64::NEG_INFINITY;
        self.generation[j] = self.generation[j].wrapping_add(1);
        self.stale = true;
    }

    /// The heap and the built list from the keys, after a visit of every obstacle.
    fn sync(&mut self) {
        self.heap.clear();
        self.built.clear();
        for j in 0..self.keys.len() {
            self.generation[j] = self.generation[j].wrapping_add(1);
            let key = self.keys[j];
            if key == f64::NEG_INFINITY {
                self.built.push(j);
            } else {
                self.heap.push(Stamped {
                    key,
                    item: j,
                    generation: self.generation[j],
                });
            }
        }
        self.synced = true;
        self.stale = false;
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
        self.synced = false;
        self.near.clear();
        self.near.extend(0..obstacles);
        self.floor = f64::INFINITY;
    }
}
