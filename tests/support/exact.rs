//! An exact signed distance between two convex pieces, each a set of f64 core points (a
//! circle's centre, a capsule's segment ends, a box's or polygon's vertices in order) grown by
//! an f64 radius (issue #24, item 3).
//!
//! The inputs are the f64 values themselves. Every f64 is `m 2^e` exactly, so each is scaled to
//! an integer at one common power of two, and all arithmetic is on `BigInt`s: nothing is
//! rounded. The distance itself is irrational (a square root, and radii added to it), so the
//! oracle never computes it: it answers exact sign tests, "is the signed distance above,
//! equal to or below this f64 value?", by comparing squares.
//!
//! - Cores strictly separated along some candidate axis (every edge's normal, a segment's own
//!   direction, the two points' difference: for convex sets in the plane one of these separates
//!   whenever anything does): the distance is `sqrt(D) - r`, with `D` the least squared
//!   distance from a vertex of one core to a vertex or an edge of the other (a fraction).
//! - Otherwise the cores meet, and the signed distance is `-depth - r`, with `depth` the least
//!   overlap along the candidate axes (the facet normals of the cores' Minkowski difference are
//!   among them), `0` when there is none.

use num_bigint::BigInt;
use num_traits::{Signed, Zero};
use std::cmp::Ordering;

/// Mantissa and exponent of a finite f64: `x = m 2^e` exactly.
fn split(x: f64) -> (i64, i32) {
    if x == 0.0 {
        return (0, 0);
    }
    let bits = x.to_bits();
    let sign = if bits >> 63 == 1 { -1 } else { 1 };
    let exp = ((bits >> 52) & 0x7ff) as i32;
    let frac = (bits & ((1u64 << 52) - 1)) as i64;
    let (m, e) = if exp == 0 {
        (frac, -1074)
    } else {
        (frac | (1i64 << 52), exp - 1075)
    };
    (sign * m, e)
}

/// A point of a core, as integers at the case's scale.
#[derive(Clone)]
struct P {
    x: BigInt,
    y: BigInt,
}

/// A fraction `num / den`, `den > 0`.
#[derive(Clone)]
struct Frac {
    num: BigInt,
    den: BigInt,
}

impl Frac {
    fn cmp(&self, other: &Frac) -> Ordering {
        (&self.num * &other.den).cmp(&(&other.num * &self.den))
    }
}

fn dot(a: &P, b: &P) -> BigInt {
    &a.x * &b.x + &a.y * &b.y
}

fn cross(a: &P, b: &P) -> BigInt {
    &a.x * &b.y - &a.y * &b.x
}

fn sub(a: &P, b: &P) -> P {
    P {
        x: &a.x - &b.x,
        y: &a.y - &b.y,
    }
}

/// One convex piece: core points (in order for a polygon) and a radius.
pub struct Piece<'a> {
    pub points: &'a [(f64, f64)],
    pub radius: f64,
}

/// The case scaled to integers: both cores, the radius sum, and the query.
struct Scaled {
    a: Vec<P>,
    b: Vec<P>,
    r: BigInt,
    x: BigInt,
}

fn scale(a: &Piece, b: &Piece, x: f64) -> Scaled {
    let coords = a
        .points
        .iter()
        .chain(b.points)
        .flat_map(|&(u, v)| [u, v])
        .chain([a.radius, b.radius, x]);
    let shift = coords.map(|c| -split(c).1).max().unwrap_or(0).max(0);
    let int = |c: f64| {
        let (m, e) = split(c);
        BigInt::from(m) << ((e + shift) as usize)
    };
    let pts = |p: &Piece| {
        p.points
            .iter()
            .map(|&(u, v)| P {
                x: int(u),
                y: int(v),
            })
            .collect()
    };
    Scaled {
        a: pts(a),
        b: pts(b),
        r: int(a.radius) + int(b.radius),
        x: int(x),
    }
}

/// The edges of a core: none for a point, one for a segment, `n` for a polygon.
fn edges(c: &[P]) -> Vec<(P, P)> {
    match c.len() {
        0 | 1 => Vec::new(),
        2 => vec![(c[0].clone(), c[1].clone())],
        n => (0..n)
            .map(|i| (c[i].clone(), c[(i + 1) % n].clone()))
            .collect(),
    }
}

/// Candidate axes: every edge's normal, a segment's direction, and for two points their
/// difference (zero axes dropped).
fn axes(a: &[P], b: &[P]) -> Vec<P> {
    let mut out = Vec::new();
    for c in [a, b] {
        for (p, q) in edges(c) {
            let e = sub(&q, &p);
            out.push(P {
                x: -e.y.clone(),
                y: e.x.clone(),
            });
            if c.len() == 2 {
                out.push(e);
            }
        }
    }
    if a.len() == 1 && b.len() == 1 {
        out.push(sub(&b[0], &a[0]));
    }
    out.retain(|v| !(v.x.is_zero() && v.y.is_zero()));
    out
}

fn extent(c: &[P], axis: &P) -> (BigInt, BigInt) {
    let vals: Vec<BigInt> = c.iter().map(|p| dot(axis, p)).collect();
    let lo = vals.iter().min().cloned().unwrap_or_default();
    let hi = vals.iter().max().cloned().unwrap_or_default();
    (lo, hi)
}

/// Squared distance from `p` to the segment `[a, b]`, as a fraction.
fn point_segment(p: &P, a: &P, b: &P) -> Frac {
    let (e, w) = (sub(b, a), sub(p, a));
    let t = dot(&w, &e);
    let ee = dot(&e, &e);
    if t <= BigInt::zero() || ee.is_zero() {
        return Frac {
            num: dot(&w, &w),
            den: BigInt::from(1),
        };
    }
    if t >= ee {
        let v = sub(p, b);
        return Frac {
            num: dot(&v, &v),
            den: BigInt::from(1),
        };
    }
    let c = cross(&e, &w);
    Frac {
        num: &c * &c,
        den: ee,
    }
}

fn least(fracs: impl Iterator<Item = Frac>) -> Option<Frac> {
    fracs.min_by(|a, b| a.cmp(b))
}

/// How the exact signed distance between the two pieces compares with `x`.
pub fn compare(a: &Piece, b: &Piece, x: f64) -> Ordering {
    let s = scale(a, b, x);
    let axes = axes(&s.a, &s.b);
    let separated = axes.iter().any(|ax| {
        let ((alo, ahi), (blo, bhi)) = (extent(&s.a, ax), extent(&s.b, ax));
        ahi < blo || bhi < alo
    });
    let y = &s.r + &s.x;
    if separated {
        let pairs = |from: &[P], to: &[P]| {
            let mut v: Vec<Frac> = Vec::new();
            for p in from {
                for (q0, q1) in edges(to) {
                    v.push(point_segment(p, &q0, &q1));
                }
                for q in to {
                    let d = sub(p, q);
                    v.push(Frac {
                        num: dot(&d, &d),
                        den: BigInt::from(1),
                    });
                }
            }
            v
        };
        let mut all = pairs(&s.a, &s.b);
        all.extend(pairs(&s.b, &s.a));
        let d = least(all.into_iter()).expect("a pair");
        // sqrt(D) - r vs x  <=>  sqrt(D) vs y = r + x.
        if y.is_negative() {
            return Ordering::Greater;
        }
        return d.num.cmp(&(&y * &y * &d.den));
    }
    // -depth - r vs x  <=>  depth vs z = -(r + x), reversed.
    let z = -y;
    let depth = least(axes.iter().flat_map(|ax| {
        let ((alo, ahi), (blo, bhi)) = (extent(&s.a, ax), extent(&s.b, ax));
        let den = dot(ax, ax);
        [&ahi - &blo, &bhi - &alo].map(|o| Frac {
            num: &o * &o,
            den: den.clone(),
        })
    }))
    .unwrap_or(Frac {
        num: BigInt::zero(),
        den: BigInt::from(1),
    });
    if z.is_negative() {
        return Ordering::Less;
    }
    // depth^2 vs z^2, and the signed distance is the reverse of depth.
    z.pow(2).mul_cmp(&depth)
}

trait MulCmp {
    fn mul_cmp(&self, f: &Frac) -> Ordering;
}

impl MulCmp for BigInt {
    /// `self` (a square) against the fraction `f`: `self * den` vs `num`.
    fn mul_cmp(&self, f: &Frac) -> Ordering {
        (self * &f.den).cmp(&f.num)
    }
}
