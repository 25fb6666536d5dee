//! The far obstacles' index (issue #28): a still obstacle that the broad phase prunes, and
//! whose distances nobody reads, is not visited again until the body could have come near.
//!
//! At the step `k` where such an obstacle `j` is pruned, its swept-ball gap `G_k` exceeds the
//! pruning threshold `T_k = floor_k (1 + 1e-9) + 2 L_k h_k + TOL`. The obstacle does not move
//! (a static law, no spin, a sampled pose and twist bit for bit the same at every sample,
//! zero speed bound), so its ball, join error and speed bound are constants, and the body's
//! swept ball is all that changes: with `D` the body's odometer (the summed travel of its
//! swept ball's centre between steps, measured by the judge from the engine's poses, never
//! from the controller) and `r` that ball's radius, at a later step `m`
//!
//! `G_m >= G_k + r_k - r_m - (D_m - D_k)`, and `T_m <= floor_k (1 + 1e-9) + 2 L_m h_m + TOL`
//!
//! (the floor only goes down). So `j` is pruned at `m` whenever
//! `E_m = D_m + r_m + 2 L_m h_m < B_j = D_k + G_k + r_k - floor_k (1 + 1e-9) - TOL`, less a
//! slack far above f64's rounding of these sums. `B_j` is kept in a min-heap; a sample pops
//! the obstacles whose `B_j` it reaches (and those the engine reports, or whose pose moved),
//! which the broad phase then measures exactly (whether a pose moved is read by comparing
//! its bits at every sample, or, where the plant says which obstacles it may move, by
//! comparing only theirs: a rigid plant's fixed obstacle is the copy it read at build,
//! `Plant::moving_obstacles`; a plant that says nothing has every pose compared): each pruned
//! step's records are the ones the unindexed judge makes, and the only one a later step reads,
//! the previous sample's joined bound, is recomputed on popping from the body's previous swept
//! ball.

use super::{Judge, Previous};
use crate::certify::pairs::SweptBall;
use crate::stamped::Stamped;
use crate::world::Kinematics;
use crate::world::motion::MotionLaw;
use std::collections::BinaryHeap;

/// The index's state for one run's judge.
#[derive(Default)]
pub(super) struct FarIndex {
    /// Per obstacle: may it be indexed (a static law without spin, its distances not traced).
    eligible: Vec<bool>,
    /// Per obstacle: skipped at the current sample (its records are the pruned ones).
    pub(super) skip: Vec<bool>,
    /// The pose it was indexed at (its samples must keep these bits).
    pose: Vec<Kinematics>,
    generation: Vec<u32>,
    heap: BinaryHeap<Stamped>,
    /// Indexed at the last sample, skipped from this one on.
    pending: Vec<(usize, f64)>,
    skipped: usize,
    /// The obstacles not skipped, ascending (the order every loop offers minima in), and
    /// whether a skip or pop since makes it stale.
    pub(super) active: Vec<usize>,
    stale: bool,
    odometer: f64,
    /// The body's swept ball over the step before this one.
    pub(super) last_own: Option<SweptBall>,
    /// The obstacles the plant may move, when it says so ([`crate::plant::Plant::moving_obstacles`]):
    /// only their poses are compared; the others are the same bits at every sample.
    moving: Option<Vec<usize>>,
}

/// The slack on a budget or a level: far above the rounding of the sums it is made of.
fn slack(scale: f64) -> f64 {
    1e-6 + 1e-9 * scale
}

/// Field by field (an array compare became a `memcmp` call per obstacle per sample).
fn same_bits(a: &Kinematics, b: &Kinematics) -> bool {
    // One OR of XORs, so that the compiler branches once.
    let diff = |x: f64, y: f64| x.to_bits() ^ y.to_bits();
    (diff(a.position.x, b.position.x)
        | diff(a.position.y, b.position.y)
        | diff(a.angle, b.angle)
        | diff(a.velocity.x, b.velocity.x)
        | diff(a.velocity.y, b.velocity.y)
        | diff(a.spin, b.spin))
        == 0
}

fn l1(v: nalgebra::Vector2<f64>) -> f64 {
    v.x.abs() + v.y.abs()
}

impl FarIndex {
    /// An index over `n` obstacles, none eligible.
    pub(super) fn new(n: usize) -> FarIndex {
        FarIndex {
            eligible: vec![false; n],
            skip: vec![false; n],
            pose: vec![Kinematics::rest(); n],
            generation: vec![0; n],
            active: (0..n).collect(),
            ..FarIndex::default()
        }
    }

    /// The active list again after skips or pops.
    fn refresh(&mut self) {
        if self.stale {
            let skip = &self.skip;
            self.active.clear();
            self.active.extend((0..skip.len()).filter(|&j| !skip[j]));
            self.stale = false;
        }
    }

    /// Obstacles skipped at this sample.
    pub(super) fn skipped(&self) -> usize {
        self.skipped
    }

    /// The skipped obstacles to measure again because the engine reports them (no longer
    /// eligible) or their pose moved, into `popped`: with the plant's word on which may move,
    /// only those poses are compared (the engine's reports are read whatever it says).
    fn moved(&mut self, obstacles: &[Kinematics], engine: &[bool], popped: &mut Vec<usize>) {
        match &self.moving {
            Some(moving) => {
                for &j in moving {
                    let (Some(k), Some(pose)) = (obstacles.get(j), self.pose.get(j)) else {
                        continue;
                    };
                    if self.skip[j] && !same_bits(k, pose) {
                        popped.push(j);
                    }
                }
                for (j, (&reported, &skip)) in engine.iter().zip(&self.skip).enumerate() {
                    if reported & skip {
                        self.eligible[j] = false;
                        popped.push(j);
                    }
                }
            }
            None => {
                // Zipped and without short cuts: indexed, the loop reloaded its slices at every
                // obstacle and branched on each field (issue #28: 8 ns an obstacle a sample).
                let flags = self.skip.iter().zip(&self.pose);
                for (j, (k, (&skip, pose))) in obstacles.iter().zip(flags).enumerate() {
                    let reported = engine.get(j).copied().unwrap_or(false);
                    if skip & (reported | !same_bits(k, pose)) {
                        self.eligible[j] &= !reported;
                        popped.push(j);
                    }
                }
            }
        }
    }
}

impl Judge {
    /// Obstacles the far index skipped at the last sample (pruned unvisited).
    pub fn skipped_far(&self) -> usize {
        self.index.skipped
    }

    /// The plant's word on which obstacles it may move ([`crate::plant::Plant::moving_obstacles`];
    /// `None`: every skipped obstacle's pose is compared at every sample). Set before the first
    /// sample.
    pub fn set_moving(&mut self, moving: Option<&[usize]>) {
        self.index.moving = moving.map(<[usize]>::to_vec);
    }

    /// Which obstacles the index may hold: still ones whose distances are not measured far.
    pub(super) fn reindex(&mut self) {
        for (j, o) in self.obstacles.iter().enumerate() {
            let still = matches!(o.law.motion, MotionLaw::Static { .. }) && o.law.spin.0 == 0.0;
            self.index.eligible[j] = still && !self.far_distances[j];
        }
    }

    /// The start of a step's broad phase (own ball `own`, Lipschitz travel `lh` of the body):
    /// the odometer moved, the obstacles indexed at the last sample skipped from now on, and
    /// the ones whose budget this step reaches (or that the engine reports, or that moved)
    /// popped, their previous joined bound restored.
    pub(super) fn advance_index(
        &mut self,
        own: &SweptBall,
        lh: f64,
        obstacles: &[Kinematics],
        engine: &[bool],
        prev: &mut Previous,
    ) {
        if let Some(last) = self.index.last_own {
            self.index.odometer += (own.center - last.center).norm();
        }
        let pending = std::mem::take(&mut self.index.pending);
        for &(j, budget) in &pending {
            self.skip_from_now(j, budget);
        }
        self.index.pending = pending;
        self.index.pending.clear();
        let ix = &mut self.index;
        let mut popped = Vec::new();
        if ix.skipped > 0 {
            ix.moved(obstacles, engine, &mut popped);
        }
        let level = ix.odometer + own.radius + 2.0 * lh;
        let level = level + slack(level.abs() + l1(own.center));
        while let Some(top) = ix.heap.peek().copied() {
            if top.generation != ix.generation[top.item] {
                ix.heap.pop();
            } else if level < top.key {
                break;
            } else {
                ix.heap.pop();
                popped.push(top.item);
            }
        }
        for j in popped {
            self.unskip(j, prev);
        }
        self.index.refresh();
    }

    /// Obstacle `j` skipped from this sample until its budget is reached: its records those
    /// of a pruned obstacle not measured (NaN distances, the margin as its proven bound).
    fn skip_from_now(&mut self, j: usize, budget: f64) {
        let ix = &mut self.index;
        ix.skip[j] = true;
        ix.stale = true;
        ix.skipped += 1;
        let generation = ix.generation[j];
        ix.heap.push(Stamped {
            key: budget,
            item: j,
            generation,
        });
        self.distances[j] = f64::NAN;
        self.swept[j] = f64::NAN;
        self.measured[j] = false;
        self.cheap[j] = true;
        (self.proven[j], self.joined[j]) = (self.margin, self.margin);
    }

    /// Obstacle `j` measured again from this sample: out of the index, and the previous
    /// sample's joined bound the one the unindexed judge kept (the swept-ball gap there).
    fn unskip(&mut self, j: usize, prev: &mut Previous) {
        let ix = &mut self.index;
        if !ix.skip[j] {
            return;
        }
        ix.skip[j] = false;
        ix.stale = true;
        ix.skipped -= 1;
        ix.generation[j] = ix.generation[j].wrapping_add(1);
        if let Some(last) = ix.last_own {
            let k = prev.obstacles[j];
            let ball = self.obstacle_ball(j, (&k, &k), 0.0, self.join[j]);
            prev.joined[j] = last.proven_gap(&ball);
        }
    }

    /// After obstacle `j` was pruned at this step with gap `gap` above `floor`, with speed
    /// bound `lo` between two samples `k0`, `k1`: indexed from the next sample if it is still.
    pub(super) fn offer_index(
        &mut self,
        j: usize,
        (k0, k1): (&Kinematics, &Kinematics),
        (own, lo, gap, floor): (&SweptBall, f64, f64, f64),
    ) {
        let ix = &mut self.index;
        if !ix.eligible[j] || lo != 0.0 || !same_bits(k0, k1) || !gap.is_finite() {
            return;
        }
        let threshold = floor * (1.0 + 1e-9) + crate::certify::TOLERANCE;
        let scale = ix.odometer.abs() + gap.abs() + own.radius + floor + l1(own.center);
        let budget = ix.odometer + gap + own.radius - threshold - slack(scale + l1(k1.position));
        ix.pose[j] = *k1;
        ix.pending.push((j, budget));
    }

    /// The end of a step's broad phase: the body's swept ball kept for the next.
    pub(super) fn close_index(&mut self, own: SweptBall) {
        self.index.last_own = Some(own);
    }
}
