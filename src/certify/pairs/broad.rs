//! The broad phase: sort-and-sweep over swept bounding balls, so that far-apart bodies cost
//! nothing but a sort.
//!
//! Over a step `[t0, t1]` of length `h`, a body whose reference point moves at most `v` (the
//! larger endpoint speed and the chord speed) stays within `v h / 2` of the chord's midpoint
//! `m` (by the triangle inequality from both ends), so its true shape stays inside the ball
//! about `m` of radius `R + v h / 2`, `R` its reach. Two such balls more than the margin
//! apart prove the pair clear by more than the margin at both samples and between them.

use nalgebra::Vector2;

/// A ball that holds a body's true shape over a whole step (or at a lone sample).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweptBall {
    /// The chord's midpoint.
    pub center: Vector2<f64>,
    /// Reach plus half the step's travel bound.
    pub radius: f64,
}

impl SweptBall {
    /// The ball about the chord from `p0` to `p1` that holds a shape of reach `reach` whose
    /// reference point travels at most `travel` over the step.
    pub fn over_chord(p0: Vector2<f64>, p1: Vector2<f64>, reach: f64, travel: f64) -> SweptBall {
        SweptBall {
            center: 0.5 * (p0 + p1),
            radius: reach + 0.5 * travel,
        }
    }

    /// A rounding-safe lower bound on [`SweptBall::gap`] (for a centre made by
    /// [`SweptBall::over_chord`] and a radius already rounded up): what may prune an obstacle
    /// from the proof.
    pub fn proven_gap(&self, other: &SweptBall) -> f64 {
        crate::certify::bound::ball_gap(self.center, self.radius, other.center, other.radius)
    }

    /// Gap between the two balls: a lower bound on the true distance over the step.
    pub fn gap(&self, other: &SweptBall) -> f64 {
        (self.center - other.center).norm() - self.radius - other.radius
    }

    /// Whether the balls are proven more than `margin` apart (never for a NaN gap).
    pub fn clear_by(&self, other: &SweptBall, margin: f64) -> bool {
        self.gap(other) > margin
    }
}

/// Pairs `(i, j)`, `i < j`, whose swept balls are not proven more than `margin` apart,
/// in lexicographic order (deterministic whatever the sort met). Every other pair has
/// `gap > margin`. `order` and `out` are scratch buffers, reused between steps: `order` keeps
/// the last step's sweep order, which bodies moving by a step barely change, so it is sorted
/// again by insertion ([`resort`]).
pub fn candidates(
    balls: &[SweptBall],
    margin: f64,
    order: &mut Vec<usize>,
    out: &mut Vec<(usize, usize)>,
) {
    out.clear();
    let finite =
        |i: &usize| balls[*i].center.iter().all(|c| c.is_finite()) && balls[*i].radius.is_finite();
    let all_finite = (0..balls.len()).all(|i| finite(&i));
    // The last order is a permutation of these balls only when they are as many and finite.
    if !(all_finite && order.len() == balls.len()) {
        order.clear();
        order.extend((0..balls.len()).filter(finite));
    }
    // A ball that is not finite (a NaN pose) proves nothing: it is paired with every body.
    for i in (0..balls.len()).filter(|i| !finite(i)) {
        out.extend(
            (0..balls.len())
                .filter(|&j| j != i && (finite(&j) || j > i))
                .map(|j| (i.min(j), i.max(j))),
        );
    }
    let grown = |i: usize| balls[i].radius + 0.5 * margin;
    let low = |i: usize| balls[i].center.x - grown(i);
    let before = |a: usize, b: usize| low(a).total_cmp(&low(b)).then(a.cmp(&b)).is_lt();
    if !resort(order, before) {
        order.sort_by(|&a, &b| low(a).total_cmp(&low(b)).then(a.cmp(&b)));
    }
    let mut active: Vec<usize> = Vec::new();
    for &i in order.iter() {
        let (lo, ball) = (low(i), &balls[i]);
        // One pass: the balls that end before this one starts leave, the others are tested.
        let mut kept = 0;
        for r in 0..active.len() {
            let j = active[r];
            let other = &balls[j];
            let alive = other.center.x + grown(j) >= lo;
            if !alive {
                continue;
            }
            active[kept] = j;
            kept += 1;
            let reach = grown(i) + grown(j);
            let near_y = (ball.center.y - other.center.y).abs() <= reach;
            if near_y && !ball.clear_by(other, margin) {
                out.push((i.min(j), i.max(j)));
            }
        }
        active.truncate(kept);
        active.push(i);
    }
    out.sort_unstable();
}

/// Insertion sort of `order` by the strict total order `before`, for an order that is nearly
/// sorted; gives up (`false`, `order` a permutation still) past `4 n` moves, for a full sort.
/// The order is total (ties broken by index), so either way the result is the one sorted order.
fn resort(order: &mut [usize], before: impl Fn(usize, usize) -> bool) -> bool {
    let mut budget = 4 * order.len();
    for k in 1..order.len() {
        let item = order[k];
        let mut j = k;
        while j > 0 && before(item, order[j - 1]) {
            if budget == 0 {
                order[j] = item;
                return false;
            }
            budget -= 1;
            order[j] = order[j - 1];
            j -= 1;
        }
        order[j] = item;
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (xorshift), so the test needs no crate and no seed
    /// file: the same cases every run.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn brute(balls: &[SweptBall], margin: f64) -> Vec<(usize, usize)> {
        let mut v = Vec::new();
        for i in 0..balls.len() {
            for j in i + 1..balls.len() {
                if !balls[i].clear_by(&balls[j], margin) {
                    v.push((i, j));
                }
            }
        }
        v
    }

    /// The insertion re-sort gives the full sort's order, from a sorted, a nearly sorted and a
    /// reversed start (which exhausts its budget and is handed to the full sort).
    #[test]
    fn the_insertion_resort_is_the_full_sort() {
        let mut rng = Rng(0x2545_f491_4f6c_dd1d);
        let keys: Vec<f64> = (0..300).map(|_| (rng.next() * 50.0).floor()).collect();
        let before = |a: usize, b: usize| keys[a].total_cmp(&keys[b]).then(a.cmp(&b)).is_lt();
        let mut sorted: Vec<usize> = (0..keys.len()).collect();
        sorted.sort_by(|&a, &b| keys[a].total_cmp(&keys[b]).then(a.cmp(&b)));
        let mut near = sorted.clone();
        near.swap(10, 11);
        near.swap(200, 203);
        assert!(resort(&mut near, before));
        assert_eq!(near, sorted);
        let mut reversed: Vec<usize> = sorted.iter().rev().copied().collect();
        assert!(
            !resort(&mut reversed, before),
            "a reversed order is past the budget"
        );
        reversed.sort_by(|&a, &b| keys[a].total_cmp(&keys[b]).then(a.cmp(&b)));
        assert_eq!(reversed, sorted);
        // Over many steps of moving balls the kept order gives the brute force's pairs.
        let mut balls: Vec<SweptBall> = (0..60)
            .map(|_| SweptBall {
                center: Vector2::new(20.0 * rng.next(), 20.0 * rng.next()),
                radius: 0.5 * rng.next(),
            })
            .collect();
        let (mut order, mut out) = (Vec::new(), Vec::new());
        for step in 0..200 {
            for b in &mut balls {
                b.center += Vector2::new(rng.next() - 0.5, rng.next() - 0.5);
            }
            if step == 100 {
                balls[7].center.x = f64::NAN;
            }
            if step == 101 {
                balls[7].center.x = 3.0;
            }
            candidates(&balls, 0.2, &mut order, &mut out);
            assert_eq!(out, brute(&balls, 0.2), "step {step}");
        }
    }

    /// A NaN ball is paired with every other body.
    #[test]
    fn a_nan_ball_is_never_pruned() {
        let mut balls: Vec<SweptBall> = (0..4)
            .map(|k| SweptBall {
                center: Vector2::new(10.0 * k as f64, 0.0),
                radius: 0.1,
            })
            .collect();
        balls[2].center.x = f64::NAN;
        let (mut order, mut out) = (Vec::new(), Vec::new());
        candidates(&balls, 0.5, &mut order, &mut out);
        assert_eq!(out, vec![(0, 2), (1, 2), (2, 3)]);
        assert_eq!(out, brute(&balls, 0.5));
    }

    /// Sort-and-sweep keeps exactly the pairs a brute force over all pairs keeps, on 500
    /// random configurations of 0 to 40 balls, dense and sparse.
    #[test]
    fn sweep_matches_brute_force() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let (mut order, mut out) = (Vec::new(), Vec::new());
        let mut kept = 0;
        for case in 0..500 {
            let n = case % 41;
            let side = 1.0 + 20.0 * rng.next();
            let balls: Vec<SweptBall> = (0..n)
                .map(|_| SweptBall {
                    center: Vector2::new(side * rng.next(), side * rng.next()),
                    radius: 0.5 * rng.next(),
                })
                .collect();
            let margin = 0.3 * rng.next();
            candidates(&balls, margin, &mut order, &mut out);
            assert_eq!(out, brute(&balls, margin), "case {case}");
            kept += out.len();
        }
        assert!(kept > 100, "the cases must include near pairs: {kept}");
    }

    /// 256 unit-spaced small balls on a grid: only neighbours survive (at most 4 per ball).
    #[test]
    fn far_apart_pairs_are_skipped() {
        let balls: Vec<SweptBall> = (0..256)
            .map(|k| SweptBall {
                center: Vector2::new((k % 16) as f64, (k / 16) as f64),
                radius: 0.3,
            })
            .collect();
        let (mut order, mut out) = (Vec::new(), Vec::new());
        candidates(&balls, 0.5, &mut order, &mut out);
        // Grid neighbours are 0.4 apart (kept), diagonals 0.814 (pruned).
        assert_eq!(out.len(), 2 * 16 * 15);
        assert!(out.len() * 50 < 256 * 255 / 2);
        assert_eq!(out, brute(&balls, 0.5));
    }
}
