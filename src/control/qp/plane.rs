//! Feasibility of the hard rows in the input plane (paper eq. 9), without clarabel.
//!
//! The slack enters only the reach row, and the reach row holds for a large enough slack, so
//! the CBF-QP is feasible exactly when its avoid and box rows admit an input `u` in 2-D. This
//! decides that for a screened working set (at most [`MAX_ROWS`] rows) by clipping a square
//! with each row in turn (Sutherland–Hodgman, `O(rows x vertices)`), in a band of `tol`:
//!
//! - [`Plane::Empty`]: the square clipped by every row relaxed by `tol` is empty;
//! - [`Plane::NonEmpty`]: a point meets every row with margin `tol / 2` (checked directly at
//!   the centroid of the square clipped by the rows tightened by `tol`);
//! - [`Plane::Unsure`]: neither, or the square could not be sized; clarabel decides.
//!
//! **The square.** If the rows admit an input, their minimum-norm input lies on at most two
//! linearly independent active rows (KKT of `min |u|^2`): it is `0`, the foot `-g0_i g_i` of
//! one row (`|g0_i|`), or the crossing `u_ij` of two. Crossings of pairs with
//! `|g_i x g_j| >= DET_MIN` are computed (relative error below `1e-7`); a nearly parallel pair
//! pointing the same way (`g_i . g_j > 1/2`) has its crossing, when both are active at the
//! minimum, inside their thin cone, within `|g0| / cos(angle) <= 2 |g0|`; an exactly parallel
//! pair (checked with fused products) cannot be an independent active pair. Any other pair (
//! nearly antiparallel rows, whose strip may close arbitrarily far away) makes the answer
//! [`Plane::Unsure`]. The half-width `r` is twice the largest of these bounds, so a feasible
//! set always meets the square.
//!
//! **The band.** `tol = BAND r`. Each clip evaluates row values at vertices of norm at most
//! `1.5 r` and places a new vertex on an edge: a few `u r` of rounding per clip (`u = 1.1e-16`),
//! under `16 * 10 u r = 2e-14 r` over the working set, so a computed empty clip of the relaxed
//! rows means the exact rows miss the square: `BAND = 1e-9` leaves a factor of 5e4.

use super::super::exact::MAX_ROWS;
use nalgebra::Vector2;

/// Relative width of the undecided band (see the module text).
pub const BAND: f64 = 1e-9;

/// Pairs whose cross product is below this have no crossing computed (see the module text).
const DET_MIN: f64 = 1e-8;

/// Vertex room: a convex clip adds at most one vertex per row to the square's four; rounding
/// may add a few more, and past the room the answer is [`Plane::Unsure`].
const ROOM: usize = 2 * (MAX_ROWS + 4);

/// The verdict on the hard rows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Plane {
    /// No input meets the rows (even relaxed by the band).
    Empty,
    /// An input meets every row with margin.
    NonEmpty,
    /// Inside the band, or not decidable here.
    Unsure,
}

/// Scratch for [`Clipper::decide`], sized once.
#[derive(Clone, Debug)]
pub struct Clipper {
    g: [Vector2<f64>; MAX_ROWS],
    g0: [f64; MAX_ROWS],
    m: usize,
    poly: [Vector2<f64>; ROOM],
    next: [Vector2<f64>; ROOM],
    n: usize,
}

impl Default for Clipper {
    fn default() -> Self {
        Clipper {
            g: [Vector2::zeros(); MAX_ROWS],
            g0: [0.0; MAX_ROWS],
            m: 0,
            poly: [Vector2::zeros(); ROOM],
            next: [Vector2::zeros(); ROOM],
            n: 0,
        }
    }
}

impl Clipper {
    /// Decides the rows of the `n` rows held column-major in clarabel's form `a x <= b`
    /// (`x = (u1, u2, s)`) that do not involve the slack.
    pub fn decide(&mut self, a: &[f64], b: &[f64], n: usize) -> Plane {
        if !self.load(a, b, n) {
            return Plane::Unsure;
        }
        let Some(r) = self.half_width() else {
            return Plane::Unsure;
        };
        let tol = BAND * r;
        match self.clip(r, tol) {
            Some(false) => return Plane::Empty,
            None => return Plane::Unsure,
            Some(true) => {}
        }
        if self.clip(r, -tol) != Some(true) {
            return Plane::Unsure;
        }
        let c = self.poly[..self.n].iter().sum::<Vector2<f64>>() / self.n as f64;
        let holds = (0..self.m).all(|i| self.g[i].dot(&c) + self.g0[i] >= 0.5 * tol);
        if holds {
            Plane::NonEmpty
        } else {
            Plane::Unsure
        }
    }

    /// The slack-free rows as `g . u + g0 >= 0`; `false` when one is not of unit norm (a
    /// vanishing gradient, left unscaled) or not finite.
    fn load(&mut self, a: &[f64], b: &[f64], n: usize) -> bool {
        self.m = 0;
        for k in 0..n.min(MAX_ROWS) {
            if a[2 * n + k] != 0.0 {
                continue;
            }
            let g = -Vector2::new(a[k], a[n + k]);
            let norm2 = g.norm_squared();
            if !(0.99..=1.01).contains(&norm2) || !b[k].is_finite() {
                return false;
            }
            self.g[self.m] = g;
            self.g0[self.m] = b[k];
            self.m += 1;
        }
        true
    }

    /// Twice the bound on the minimum-norm input (module text); `None` when a nearly
    /// antiparallel pair leaves it unbounded.
    fn half_width(&self) -> Option<f64> {
        let mut bound = 0.0f64;
        for i in 0..self.m {
            bound = bound.max(2.0 * self.g0[i].abs());
            for j in i + 1..self.m {
                let (p, q) = (self.g[i], self.g[j]);
                let det = p.x * q.y - p.y * q.x;
                if det.abs() >= DET_MIN {
                    // Cramer on g_i . u = -g0_i, g_j . u = -g0_j.
                    let (ci, cj) = (-self.g0[i], -self.g0[j]);
                    let u = Vector2::new(ci * q.y - cj * p.y, p.x * cj - q.x * ci) / det;
                    bound = bound.max(u.norm());
                } else if !exactly_parallel(p, q) && p.dot(&q) <= 0.5 {
                    return None;
                }
            }
        }
        let r = 2.0 * bound;
        if !r.is_finite() {
            return None;
        }
        Some(if r > 0.0 { r } else { 1.0 })
    }

    /// Clips the square `[-r, r]^2` by every row shifted by `shift`; `Some(nonempty)`, or
    /// `None` when the vertices outgrow the room.
    fn clip(&mut self, r: f64, shift: f64) -> Option<bool> {
        self.poly[..4].copy_from_slice(&[
            Vector2::new(-r, -r),
            Vector2::new(r, -r),
            Vector2::new(r, r),
            Vector2::new(-r, r),
        ]);
        self.n = 4;
        for i in 0..self.m {
            let (g, c) = (self.g[i], self.g0[i] + shift);
            let mut k = 0;
            for j in 0..self.n {
                let p = self.poly[j];
                let q = self.poly[(j + 1) % self.n];
                let (dp, dq) = (g.dot(&p) + c, g.dot(&q) + c);
                if k + 2 > ROOM {
                    return None;
                }
                if dp >= 0.0 {
                    self.next[k] = p;
                    k += 1;
                }
                if (dp >= 0.0) != (dq >= 0.0) {
                    // dp and dq have opposite signs: no cancellation in dp - dq.
                    self.next[k] = p + (q - p) * (dp / (dp - dq));
                    k += 1;
                }
            }
            if k == 0 {
                return Some(false);
            }
            std::mem::swap(&mut self.poly, &mut self.next);
            self.n = k;
        }
        Some(true)
    }
}

/// Whether `p x q` is exactly zero (each product and its rounding error, by fused
/// multiply-add, equal).
fn exactly_parallel(p: Vector2<f64>, q: Vector2<f64>) -> bool {
    let (s, t) = (p.x * q.y, p.y * q.x);
    s == t && p.x.mul_add(q.y, -s) == p.y.mul_add(q.x, -t)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rows `g . u + g0 >= 0` as clarabel's column-major `a x <= b` without slack.
    fn decide(rows: &[([f64; 2], f64)]) -> Plane {
        let n = rows.len();
        let mut a = vec![0.0; 3 * n];
        let mut b = vec![0.0; n];
        for (k, (g, g0)) in rows.iter().enumerate() {
            let norm = (g[0] * g[0] + g[1] * g[1]).sqrt();
            a[k] = -g[0] / norm;
            a[n + k] = -g[1] / norm;
            b[k] = g0 / norm;
        }
        Clipper::default().decide(&a, &b, n)
    }

    #[test]
    fn a_gap_between_opposite_rows_inside_a_box_is_empty() {
        let boxed = |lo: f64| {
            decide(&[
                ([1.0, 0.0], 1.0),
                ([-1.0, 0.0], 1.0),
                ([0.0, 1.0], 1.0),
                ([0.0, -1.0], 1.0),
                ([1.0, 0.2], -lo),
            ])
        };
        assert_eq!(boxed(2.0), Plane::Empty);
        assert_eq!(boxed(0.5), Plane::NonEmpty);
        // On the corner (1, 1) exactly: inside the band.
        assert_eq!(boxed(1.2), Plane::Unsure);
    }

    #[test]
    fn a_triangle_far_from_the_origin_is_found() {
        // u_x >= 1e3, u_y >= 1e3, u_x + u_y <= 2e3 + d.
        let tri = |d: f64| {
            decide(&[
                ([1.0, 0.0], -1e3),
                ([0.0, 1.0], -1e3),
                ([-1.0, -1.0], 2e3 + d),
            ])
        };
        assert_eq!(tri(1.0), Plane::NonEmpty);
        assert_eq!(tri(-1.0), Plane::Empty);
        assert_eq!(tri(0.0), Plane::Unsure);
    }

    /// Mutation survivors (issue #23): the square's half-width comes from Cramer's rule on the
    /// crossing of two rows, and feet alone are too short for a wide wedge.
    #[test]
    fn a_wide_wedge_is_found_at_the_crossing_of_its_rows() {
        let deg = |a: f64| [a.to_radians().cos(), a.to_radians().sin()];
        // Normals 160 degrees apart: the apex is at u_x = 1 / cos(80 deg) = 5.76, beyond the
        // feet's bound 2 |g0| = 2, so only the crossing sizes a square that meets the wedge.
        let wedge = [(deg(80.0), -1.0), (deg(-80.0), -1.0)];
        assert_eq!(decide(&wedge), Plane::NonEmpty);
        // The negative twin: the wedge cut off before its apex.
        assert_eq!(
            decide(&[wedge[0], wedge[1], ([-1.0, 0.0], 5.0)]),
            Plane::Empty
        );
        // Offsets of different sizes: u_x <= -3 beside a row at 10 degrees puts the nearest
        // input near (-3, 22.8), where only the crossing's second coordinate reaches.
        assert_eq!(
            decide(&[(deg(10.0), -1.0), ([-1.0, 0.0], -3.0)]),
            Plane::NonEmpty
        );
    }

    #[test]
    fn nearly_antiparallel_rows_are_left_to_clarabel() {
        assert_eq!(
            decide(&[([1.0, 1e-12], 1.0), ([-1.0, 1e-12], -2.0)]),
            Plane::Unsure
        );
        // Exactly antiparallel with a gap: the square is sized by the feet alone.
        assert_eq!(
            decide(&[([1.0, 0.0], -2.0), ([-1.0, 0.0], 1.0)]),
            Plane::Empty
        );
    }
}
