//! Assumption 2.2 (obstacle separation), with a broad phase: each obstacle's bounding-ball
//! center stays, over `[0, t_f]`, inside a box known from its motion law (a point, a
//! segment's box, a circle's box, the waypoints' hull box) grown by the local ball's offset.
//! Only pairs whose boxes, grown by `r_c + r_j + R_a` each, touch (sort and sweep on x) are
//! sampled; every other pair is farther apart than the zone needs at every instant, so the
//! violations are exactly those of sampling every pair.

use super::premises::{MAX_SAMPLES, Premises, premises};
use super::{SEPARATION, Violation};
use crate::world::World;
use crate::world::motion::MotionLaw;
use crate::world::values::v2;
use nalgebra::Vector2;

/// `[min x, min y, max x, max y]`.
type Aabb = [f64; 4];

/// A box around obstacle `j`'s bounding-ball center over `[0, t_f]`, grown by `pad`;
/// `None` when any bound is not finite (such an obstacle is paired with every other).
fn reach_box(p: &Premises, j: usize, pad: f64) -> Option<Aabb> {
    let o = &p.world.obstacles[j];
    let (lo, hi) = match &o.motion {
        MotionLaw::Static { position } => (v2(position), v2(position)),
        MotionLaw::Linear { start, velocity } => {
            let (a, b) = (v2(start), v2(start) + v2(velocity) * p.tf);
            (a.inf(&b), a.sup(&b))
        }
        MotionLaw::Circular { center, radius, .. } => {
            let r = Vector2::repeat(radius.0.abs());
            (v2(center) - r, v2(center) + r)
        }
        MotionLaw::Waypoints { points } => {
            let mut it = points.iter().map(|w| v2(&w.position));
            let first = it.next()?;
            it.fold((first, first), |(lo, hi), q| (lo.inf(&q), hi.sup(&q)))
        }
    };
    // The local ball's center turns with the obstacle, at most its own norm from the law's.
    let scale = lo.abs().max().max(hi.abs().max());
    let grow = p.local[j].0.norm() + pad + 1e-9 * (1.0 + scale + pad);
    let b = [lo.x - grow, lo.y - grow, hi.x + grow, hi.y + grow];
    b.iter().all(|x| x.is_finite()).then_some(b)
}

/// The pairs `(i, j)`, `i < j`, whose boxes, grown by `r_c + r_j + R_a + extra[j]`, touch, in
/// lexicographic order (`extra` is empty for Assumption 2.2 itself).
pub(super) fn candidates(p: &Premises, extra: &[f64]) -> Vec<(usize, usize)> {
    let n = p.world.obstacles.len();
    let (mut boxed, mut wild) = (Vec::new(), Vec::new());
    for j in 0..n {
        let more = extra.get(j).copied().unwrap_or(0.0);
        match reach_box(p, j, p.rc + p.grown[j] + more) {
            Some(b) => boxed.push((j, b)),
            None => wild.push(j),
        }
    }
    boxed.sort_by(|a, b| a.1[0].total_cmp(&b.1[0]));
    let mut pairs = Vec::new();
    for (k, (i, a)) in boxed.iter().enumerate() {
        for (j, b) in &boxed[k + 1..] {
            if b[0] > a[2] {
                break;
            }
            if b[1] <= a[3] && a[1] <= b[3] {
                pairs.push(((*i).min(*j), (*i).max(*j)));
            }
        }
    }
    for &w in &wild {
        pairs.extend((0..n).filter(|&j| j != w).map(|j| (w.min(j), w.max(j))));
    }
    pairs.sort_unstable();
    pairs.dedup();
    pairs
}

impl Premises<'_> {
    /// Assumption 2.2: the zone fits between any two obstacles, sampled over `[0, t_f]`;
    /// `pruned` samples only the broad phase's candidates.
    pub(super) fn separation(&self, pruned: bool) -> Vec<String> {
        let n = self.world.obstacles.len();
        let pairs = if pruned {
            candidates(self, &[])
        } else {
            (0..n)
                .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
                .collect()
        };
        let worst = self.closest_approaches(&pairs);
        (pairs.iter().zip(&worst))
            .filter_map(|(&(i, j), &w)| self.too_close(i, j, w))
            .collect()
    }

    /// Each pair's closest approach `(distance, when)` over the samples. Instants are the
    /// outer loop, so each obstacle's law is evaluated once per instant, not once per pair.
    fn closest_approaches(&self, pairs: &[(usize, usize)]) -> Vec<(f64, f64)> {
        let Premises { world, tf, .. } = *self;
        let n = world.obstacles.len();
        let steps = world.steps().min(MAX_SAMPLES);
        // A pair of still obstacles has the same distance at every instant: the first sample.
        let moving: Vec<bool> = pairs
            .iter()
            .map(|&(i, j)| !(self.still(i) && self.still(j)))
            .collect();
        let (mut first, mut later) = (vec![false; n], vec![false; n]);
        for (&(i, j), &m) in pairs.iter().zip(&moving) {
            first[i] = true;
            first[j] = true;
            later[i] |= m;
            later[j] |= m;
        }
        let mut centers = vec![nalgebra::Vector2::zeros(); n];
        let mut worst = vec![(f64::INFINITY, 0.0); pairs.len()];
        let last = if moving.iter().any(|&m| m) { steps } else { 0 };
        for k in 0..=last {
            let t = tf * k as f64 / steps as f64;
            let needed = if k == 0 { &first } else { &later };
            for (j, c) in centers.iter_mut().enumerate().filter(|(j, _)| needed[*j]) {
                *c = self.ball(j, t);
            }
            for ((&(i, j), w), &m) in pairs.iter().zip(&mut worst).zip(&moving) {
                if k > 0 && !m {
                    continue;
                }
                let d = (centers[i] - centers[j]).norm();
                if d < w.0 {
                    *w = (d, t);
                }
            }
        }
        worst
    }

    /// Both obstacles fixed and not turning: one distance for every instant.
    pub(super) fn still(&self, j: usize) -> bool {
        let o = &self.world.obstacles[j];
        matches!(o.motion, MotionLaw::Static { .. }) && o.spin.0 == 0.0
    }

    /// Obstacles `i` and `j`'s closest approach against the need: what is wrong if closer.
    fn too_close(&self, i: usize, j: usize, worst: (f64, f64)) -> Option<String> {
        let Premises { world, rc, .. } = *self;
        let need = 2.0 * rc + self.grown[i] + self.grown[j];
        (worst.0 < need).then(|| {
            format!(
                "obstacles {} and {} come within {:.4} of each other at t = {:.3}, \
                 but the zone needs {:.4} (2 r_c + both bounding radii) to pass between them",
                world.obstacles[i].label(i),
                world.obstacles[j].label(j),
                worst.0,
                worst.1,
                need
            )
        })
    }
}

/// A pair that passes Assumption 2.2 but not once the controller's sampling inflation is
/// counted (`vcz check`'s sampling-margin warning).
#[derive(Clone, Debug, PartialEq)]
pub struct TightPair {
    /// The two obstacles, `i < j`.
    pub pair: (usize, usize),
    /// Their bounding balls' closest center distance, and when.
    pub distance: f64,
    /// When it happens.
    pub time: f64,
    /// What Assumption 2.2 needs: `2 r_c` plus both grown radii.
    pub need: f64,
    /// What the controller needs: `need` plus both balls' sampling inflation.
    pub need_sampled: f64,
}

/// The pairs that meet Assumption 2.2 but come closer than it plus `extra[i] + extra[j]`
/// (each ball's growth by the controller between samples), with the same broad phase.
pub fn tight_pairs(world: &World, extra: &[f64]) -> Vec<TightPair> {
    let p = premises(world);
    let pairs = candidates(&p, extra);
    let worst = p.closest_approaches(&pairs);
    pairs
        .iter()
        .zip(&worst)
        .filter_map(|(&(i, j), &(d, t))| {
            let need = 2.0 * p.rc + p.grown[i] + p.grown[j];
            let sampled = need + extra.get(i).unwrap_or(&0.0) + extra.get(j).unwrap_or(&0.0);
            (d >= need && d < sampled).then_some(TightPair {
                pair: (i, j),
                distance: d,
                time: t,
                need,
                need_sampled: sampled,
            })
        })
        .collect()
}

/// Assumption 2.2's violations alone, as [`super::check`] reports them; `pruned = false`
/// samples every pair (the reference the broad phase is tested against).
pub fn separation_violations(world: &World, pruned: bool) -> Vec<Violation> {
    (premises(world).separation(pruned).into_iter())
        .map(|message| Violation {
            rule: SEPARATION,
            message,
        })
        .collect()
}
