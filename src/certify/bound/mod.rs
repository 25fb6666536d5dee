//! Rounding-safe lower bounds on the judge's distances (issue #24).
//!
//! Parry's distance is an f64 answer of GJK/EPA: close, but with no sign guarantee near zero.
//! The proof does not use it. For two convex pieces, each a set of *core points* (a circle's
//! centre, a capsule's segment ends, a box's or polygon's vertices) grown by a radius, and any
//! direction `n`, the signed distance is at least
//!
//! ```text
//! (min over B's points of n.q  -  max over A's points of n.p) / |n|  -  r_A - r_B
//! ```
//!
//! (a separating-axis bound: it holds for every `n`, apart or overlapping, and is the distance
//! itself for the best `n`). Parry only proposes `n` (its contact normal); a poor `n` loosens
//! the bound, never breaks it. Each f64 operation's error is bounded explicitly (unit roundoff
//! `u = 2^-53`, cos/sin within one ulp), and the sum is subtracted: the result is a lower bound
//! on the exact distance of the exact shapes at the f64 poses, and on the exact distance of the
//! f64 world-frame points [`world_points`] computes (the oracle's inputs). No directed
//! rounding and no CPU features are needed.

mod direction;
mod path;

use direction::{direction, polish};

pub use path::{interpolation_error, join_error, law_error, lipschitz_lower};

/// `x` rounded up by the share of error a handful of f64 operations on it may carry
/// (`64 u`, as [`lipschitz_lower`] takes for a travel `L h`).
pub fn travel_up(x: f64) -> f64 {
    x * (1.0 + 64.0 * U)
}

use super::CertifyError;
use crate::world::Kinematics;
use crate::world::shape::ShapeSpec;
use nalgebra::{Rotation2, Vector2};
use parry2d_f64::math::{Pose, Rot2, Vector};
use parry2d_f64::shape::{Ball, SharedShape};

/// Unit roundoff of f64.
pub const U: f64 = f64::EPSILON / 2.0;

/// An absolute floor for every error term (underflow of products of tiny numbers).
const FLOOR: f64 = 1e-300;

/// One convex piece of a shape, as the bound sees it.
pub struct Piece {
    /// Core points in the shape's frame (f64, as composed once here).
    points: Vec<Vector2<f64>>,
    /// Radius grown around the core.
    radius: f64,
    /// How far each stored point may be from its exact composition `offset + R(angle) p`.
    slack: f64,
    /// Largest `|q|_1` of the stored points.
    extent: f64,
    /// A ball in the shape's frame that holds the whole piece: centre and radius.
    ball: (Vector2<f64>, f64),
    /// The piece's pose in the shape's frame and its parry shape (for the direction only).
    pose: Pose,
    moved: bool,
    shape: SharedShape,
}

/// A shape as the bound sees it: its convex pieces (one unless a wall or a compound).
pub struct Hull {
    pieces: Vec<Piece>,
    /// Whether any core point is off the reference point (else the rotation is not needed:
    /// a disc or a point is the same at every angle, exactly).
    turns: bool,
    /// A ball in the shape's frame that holds every piece: centre and radius.
    ball: (Vector2<f64>, f64),
}

/// Core points and radius of a convex shape in its own frame.
fn core(spec: &ShapeSpec) -> Option<(Vec<Vector2<f64>>, f64)> {
    Some(match spec {
        ShapeSpec::Circle { radius } => (vec![Vector2::zeros()], radius.0),
        ShapeSpec::Box { half_extents } => {
            let (x, y) = (half_extents[0].0, half_extents[1].0);
            let pts = [(x, y), (-x, y), (-x, -y), (x, -y)];
            (pts.iter().map(|&(a, b)| Vector2::new(a, b)).collect(), 0.0)
        }
        ShapeSpec::Capsule {
            half_length,
            radius,
        } => {
            let l = half_length.0;
            (vec![Vector2::new(-l, 0.0), Vector2::new(l, 0.0)], radius.0)
        }
        ShapeSpec::Polygon { vertices } => (vertices.points(), 0.0),
        ShapeSpec::Wall { .. } | ShapeSpec::Compound { .. } => return None,
    })
}

fn l1(v: Vector2<f64>) -> f64 {
    v.x.abs() + v.y.abs()
}

impl Piece {
    /// The piece `spec` placed at `offset`, turned by `angle`, in its shape's frame.
    fn new(spec: &ShapeSpec, offset: Vector2<f64>, angle: f64) -> Result<Piece, CertifyError> {
        let (local, radius) =
            core(spec).ok_or_else(|| CertifyError::Shape("a part is not convex".into()))?;
        let rot = Rotation2::new(angle);
        let points: Vec<Vector2<f64>> = local.iter().map(|p| offset + rot * p).collect();
        // Exact when the piece is not moved; else a sum and a rotation per coordinate.
        let slack = if angle == 0.0 && offset == Vector2::zeros() {
            0.0
        } else {
            let worst = local.iter().map(|p| l1(*p)).fold(0.0, f64::max);
            16.0 * U * (l1(offset) + 2.0 * worst) + FLOOR
        };
        let extent = points.iter().map(|q| l1(*q)).fold(0.0, f64::max);
        let centre = points.iter().sum::<Vector2<f64>>() / points.len() as f64;
        let spread = points
            .iter()
            .map(|q| (q - centre).norm())
            .fold(0.0, f64::max);
        let ball_radius =
            (spread + radius) * (1.0 + 16.0 * U) + 16.0 * U * (l1(centre) + extent) + slack;
        Ok(Piece {
            points,
            radius,
            slack,
            extent,
            ball: (centre, ball_radius),
            pose: Pose::new(Vector::new(offset.x, offset.y), angle),
            moved: angle != 0.0 || offset != Vector2::zeros(),
            shape: spec
                .to_parry()
                .map_err(|e| CertifyError::Shape(e.to_string()))?,
        })
    }
}

impl Hull {
    /// Whether the hull is one disc (or a point): its bound is already the closed form.
    pub fn is_disc(&self) -> bool {
        !self.turns && self.pieces.len() == 1
    }

    /// The hull of a world shape (`None`: a point).
    pub fn new(spec: Option<&ShapeSpec>) -> Result<Hull, CertifyError> {
        let pieces = match spec {
            None => vec![Piece {
                points: vec![Vector2::zeros()],
                radius: 0.0,
                slack: 0.0,
                extent: 0.0,
                ball: (Vector2::zeros(), 0.0),
                pose: Pose::IDENTITY,
                moved: false,
                shape: SharedShape::new(Ball::new(0.0)),
            }],
            Some(s) => s
                .convex_parts()
                .iter()
                .map(|p| Piece::new(&p.shape, p.offset, p.angle))
                .collect::<Result<_, _>>()?,
        };
        if pieces.is_empty() {
            return Err(CertifyError::Shape("a shape with no parts".into()));
        }
        let turns = pieces
            .iter()
            .any(|p| p.points.iter().any(|q| *q != Vector2::zeros()));
        let centre = pieces.iter().map(|p| p.ball.0).sum::<Vector2<f64>>() / pieces.len() as f64;
        let radius = pieces
            .iter()
            .map(|p| (p.ball.0 - centre).norm() + p.ball.1)
            .fold(0.0, f64::max);
        let radius = radius * (1.0 + 16.0 * U) + 16.0 * U * l1(centre) + FLOOR;
        Ok(Hull {
            pieces,
            turns,
            ball: (centre, radius),
        })
    }

    /// A radius about the reference point that holds the whole shape at every angle, rounded
    /// up: the broad phase's reach (the hull's ball, itself rounding-safe, seen from the origin).
    pub fn reach_bound(&self) -> f64 {
        (self.ball.0.norm() + self.ball.1) * (1.0 + 8.0 * U) + FLOOR
    }

    /// Each piece's core points in the world frame at `k`, computed in f64 as
    /// `x + (cos a qx - sin a qy)`, `y + (sin a qx + cos a qy)`, with its radius: the inputs on
    /// which the exact oracle measures, and on which [`lower_bound`] is also a lower bound.
    pub fn world_points(&self, k: &Kinematics) -> Vec<(Vec<Vector2<f64>>, f64)> {
        let (s, c) = k.angle.sin_cos();
        self.pieces
            .iter()
            .map(|p| {
                let pts = p
                    .points
                    .iter()
                    .map(|q| {
                        Vector2::new(
                            k.position.x + (c * q.x - s * q.y),
                            k.position.y + (s * q.x + c * q.y),
                        )
                    })
                    .collect();
                (pts, p.radius)
            })
            .collect()
    }
}

/// A pose computed once for all of a shape's pieces: translation, `sin`/`cos` of the angle
/// (the same `sin_cos` parry's own rotation uses), and parry's pose from them.
pub struct Frame {
    x: Vector2<f64>,
    cos: f64,
    sin: f64,
    pose: Pose,
}

impl Frame {
    /// The frame of `hull` posed at `k` (the angle's `sin_cos` only where the hull turns).
    pub fn new(hull: &Hull, k: &Kinematics) -> Frame {
        Frame::cached(hull, k, &mut (f64::NAN, 0.0, 1.0))
    }

    /// [`Frame::new`] reusing `(angle, sin, cos)` from the last call when the angle is the
    /// same (a still obstacle's, at every sample), and keeping this call's.
    pub fn cached(hull: &Hull, k: &Kinematics, last: &mut (f64, f64, f64)) -> Frame {
        let (sin, cos) = if !hull.turns {
            (0.0, 1.0)
        } else if last.0 == k.angle {
            (last.1, last.2)
        } else {
            let (sin, cos) = k.angle.sin_cos();
            *last = (k.angle, sin, cos);
            (sin, cos)
        };
        Frame {
            x: k.position,
            cos,
            sin,
            pose: Pose::from_parts(
                Vector::new(k.position.x, k.position.y),
                Rot2::from_cos_sin_unchecked(cos, sin),
            ),
        }
    }
}

/// A piece at its world pose: the rotation, translation, and the error terms that go with it.
struct Posed<'a> {
    piece: &'a Piece,
    x: Vector2<f64>,
    cos: f64,
    sin: f64,
    frame: &'a Frame,
    /// Error of one computed support value, before its own size's share.
    err: f64,
}

impl<'a> Posed<'a> {
    fn new(piece: &'a Piece, frame: &'a Frame) -> Posed<'a> {
        // n.x (two products, a sum), R^T n (cos/sin within an ulp, two products and a sum per
        // coordinate), (R^T n).q (the same), and the distance to the f64 world points of
        // `world_points` (their own rounding): each under 16 u times the sizes, summed.
        let err = 24.0 * U * (l1(frame.x) + 2.0 * piece.extent) + piece.slack + FLOOR;
        Posed {
            piece,
            x: frame.x,
            cos: frame.cos,
            sin: frame.sin,
            frame,
            err,
        }
    }

    /// `max over the piece's points of n . (x + R q)` (`sign = 1`) or `min` (`sign = -1`, as
    /// `-max of -n`), with its error bound.
    fn support(&self, n: Vector2<f64>, sign: f64) -> (f64, f64) {
        let n = n * sign;
        let m = Vector2::new(
            self.cos * n.x + self.sin * n.y,
            -self.sin * n.x + self.cos * n.y,
        );
        let best = self
            .piece
            .points
            .iter()
            .map(|q| m.x * q.x + m.y * q.y)
            .fold(f64::NEG_INFINITY, f64::max);
        let value = n.x * self.x.x + n.y * self.x.y + best;
        (sign * value, self.err + 4.0 * U * value.abs())
    }

    /// A core point in the world frame (f64; for choosing directions only).
    fn world(&self, q: Vector2<f64>) -> Vector2<f64> {
        self.x
            + Vector2::new(
                self.cos * q.x - self.sin * q.y,
                self.sin * q.x + self.cos * q.y,
            )
    }

    /// Parry's pose of the piece.
    fn pose(&self) -> Pose {
        if self.piece.moved {
            self.frame.pose * self.piece.pose
        } else {
            self.frame.pose
        }
    }

    /// The piece's ball centre in the world frame, with its radius.
    fn ball(&self) -> (Vector2<f64>, f64) {
        let (c, r) = self.piece.ball;
        let centre = self.x
            + Vector2::new(
                self.cos * c.x - self.sin * c.y,
                self.sin * c.x + self.cos * c.y,
            );
        (centre, r + self.err)
    }
}

/// `x` minus its rounding share and the floor: what an f64 result proves at least.
fn down(x: f64, scale: f64) -> f64 {
    x - 4.0 * U * (x.abs() + scale) - FLOOR
}

/// The separating-axis bound of two posed pieces along `n` (unit in f64).
fn along(a: &Posed, b: &Posed, n: Vector2<f64>) -> f64 {
    let (top_a, err_a) = a.support(n, 1.0);
    let (low_b, err_b) = b.support(n, -1.0);
    let gap = down(low_b - top_a, err_a + err_b + top_a.abs() + low_b.abs()) - err_a - err_b;
    // `|n|` is within 4 u of 1 after the f64 normalisation.
    let core = if gap >= 0.0 {
        gap * (1.0 - 8.0 * U)
    } else {
        gap * (1.0 + 8.0 * U)
    };
    let radii = a.piece.radius + b.piece.radius;
    down(core - radii, radii + core.abs())
}

/// A cheap rounding-safe lower bound: the distance between balls that hold the two shapes.
/// Loose (a bar's ball is mostly empty), but enough to prove a far sample or step clear.
pub fn ball_bound(a: &Hull, fa: &Frame, b: &Hull, fb: &Frame) -> f64 {
    let world = |h: &Hull, f: &Frame| {
        let c = h.ball.0;
        let at = f.x + Vector2::new(f.cos * c.x - f.sin * c.y, f.sin * c.x + f.cos * c.y);
        (at, h.ball.1 + 24.0 * U * (l1(f.x) + l1(c)) + FLOOR)
    };
    let ((ca, ra), (cb, rb)) = (world(a, fa), world(b, fb));
    discs(ca, ra, cb, rb)
}

/// A rounding-safe lower bound on the gap between two balls whose centres are each the f64
/// midpoint of two points (within `u` of exact per coordinate) and whose radii are rounded up.
pub fn ball_gap(ca: Vector2<f64>, ra: f64, cb: Vector2<f64>, rb: f64) -> f64 {
    discs(
        ca,
        ra + 4.0 * U * l1(ca) + FLOOR,
        cb,
        rb + 4.0 * U * l1(cb) + FLOOR,
    )
}

/// Two discs (or points) at their centres, in closed form: `|xb - xa| - ra - rb`. The
/// difference and the norm are each within a few `u` of exact; the centres are the inputs.
fn discs(xa: Vector2<f64>, ra: f64, xb: Vector2<f64>, rb: f64) -> f64 {
    let d = (xb - xa).norm() * (1.0 - 8.0 * U);
    let x = down(d - ra - rb, d + ra + rb);
    if x.is_nan() { f64::NEG_INFINITY } else { x }
}

/// The ball bound of two posed pieces: centre distance minus both radii.
fn balls(a: &Posed, b: &Posed) -> f64 {
    let ((ca, ra), (cb, rb)) = (a.ball(), b.ball());
    let d = (cb - ca).norm();
    down(d - ra - rb, d + ra + rb + l1(ca) + l1(cb))
}

/// A rounding-safe lower bound on the signed distance between `a` at `ka` and `b` at `kb`:
/// the smallest over piece pairs of each pair's separating-axis bound. With several pieces the
/// pair whose balls are nearest is bounded first, and a pair whose ball bound is already above
/// the best so far keeps that ball bound (it cannot be the smallest).
pub fn lower_bound(a: &Hull, ka: &Kinematics, b: &Hull, kb: &Kinematics) -> f64 {
    lower_bound_in(a, &Frame::new(a, ka), b, &Frame::new(b, kb))
}

/// [`lower_bound`] with both frames computed beforehand (a body's, once for all obstacles).
pub fn lower_bound_in(a: &Hull, fa: &Frame, b: &Hull, fb: &Frame) -> f64 {
    let exact = |pa: &Posed, pb: &Posed| match direction(pa, pb) {
        None => f64::NEG_INFINITY,
        Some((n, dist)) => {
            let first = along(pa, pb, n);
            // `dist` is NaN where parry was not asked, whose direction is already the best.
            if first <= 0.0 || first < dist - 1e-10 * (1.0 + dist.abs()) {
                polish(pa, pb, n, first)
            } else {
                first
            }
        }
    };
    let best = if let ([pa], [pb]) = (a.pieces.as_slice(), b.pieces.as_slice()) {
        if !a.turns && !b.turns {
            discs(fa.x, pa.radius, fb.x, pb.radius)
        } else {
            exact(&Posed::new(pa, fa), &Posed::new(pb, fb))
        }
    } else {
        let pairs = || {
            a.pieces.iter().flat_map(move |pa| {
                b.pieces
                    .iter()
                    .map(move |pb| (Posed::new(pa, fa), Posed::new(pb, fb)))
            })
        };
        let (first, _) = pairs().map(|(pa, pb)| balls(&pa, &pb)).enumerate().fold(
            (0, f64::INFINITY),
            |m, (i, c)| if c < m.1 { (i, c) } else { m },
        );
        let mut best = pairs()
            .nth(first)
            .map_or(f64::NEG_INFINITY, |(pa, pb)| exact(&pa, &pb));
        for (i, (pa, pb)) in pairs().enumerate() {
            let cheap = balls(&pa, &pb);
            if i != first && cheap < best {
                best = best.min(exact(&pa, &pb).max(cheap));
            }
        }
        best
    };
    if best.is_nan() {
        f64::NEG_INFINITY
    } else {
        best
    }
}
