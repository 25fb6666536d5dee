//! The graze suite (issue #24, item 3): the judge's rounding-safe lower bound and parry's f64
//! distance against an exact oracle (`tests/exact/mod.rs`, integer arithmetic on the f64
//! inputs), on adversarial configurations whose true distance is within 1e-9 m of zero, both
//! signs: pieces placed support point to support point at a gap of 0, +-1e-15 .. +-1e-9 m,
//! kissing boxes, a capsule's end on a box's face, polygons with nearly parallel edges (1e-12
//! to 1e-6 rad), coordinates near 1e3 m, millimetre shapes against 10 m ones, and compounds.
//!
//! "The inputs" are the f64 world-frame core points and radii of both shapes as the judge
//! computes them from the f64 poses (`Hull::world_points`): the oracle is exact on those. The
//! judge's bound must never be above the exact distance (0 cases, asserted). Parry is measured
//! twice: as the judge calls it (shapes at their f64 poses; parry transforms them itself, so its
//! inputs differ from the oracle's by an ulp) and on the very same world-frame points (world
//! shapes at the identity): how often its f64 answer has the wrong sign. The default run has
//! 10^4 cases; `-- --ignored` runs 10^6. Both print their counts.

use nalgebra::Vector2;
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::query;
use parry2d_f64::shape::{Ball, Capsule, ConvexPolygon, Shape, SharedShape};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::cmp::Ordering;
use std::f64::consts::PI;
use vcz::certify::bound::{Hull, lower_bound};
use vcz::certify::signed_distance;
use vcz::world::Kinematics;
use vcz::world::shape::{CompoundPart, ShapeSpec};
use vcz::world::values::Num;

use crate::support::exact;
use crate::support::oracle;

/// The families of configurations, drawn in turn.
const FAMILIES: [&str; 5] = [
    "support",
    "kissing boxes",
    "capsule on box",
    "parallel",
    "scales",
];

/// One configuration: two shapes at their poses.
struct Case {
    a: ShapeSpec,
    ka: Kinematics,
    b: ShapeSpec,
    kb: Kinematics,
}

fn at(x: Vector2<f64>, angle: f64) -> Kinematics {
    Kinematics {
        position: x,
        angle,
        ..Kinematics::rest()
    }
}

fn boxed(hx: f64, hy: f64) -> ShapeSpec {
    ShapeSpec::Box {
        half_extents: [Num(hx), Num(hy)],
    }
}

/// A gap within 1e-9 of zero: exactly 0, or +-10^-k for k in 9..=15, or uniform in +-1e-9.
fn gap(rng: &mut ChaCha8Rng) -> f64 {
    let sign = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
    match rng.random_range(0..4) {
        0 => 0.0,
        1 | 2 => sign * 10f64.powi(-rng.random_range(9..=15)),
        _ => rng.random_range(-1e-9..1e-9),
    }
}

/// A compound of two or three random convex parts about its origin.
fn compound(rng: &mut ChaCha8Rng, scale: f64) -> ShapeSpec {
    let parts = (0..rng.random_range(2..=3))
        .map(|_| CompoundPart {
            shape: oracle::shape(rng, scale),
            offset: oracle::v(
                scale * rng.random_range(-1.0..1.0),
                scale * rng.random_range(-1.0..1.0),
            ),
            angle: Num(rng.random_range(-PI..PI)),
        })
        .collect();
    ShapeSpec::Compound { parts }
}

/// The support point of a hull at `k` in direction `u`: its extreme core point plus its radius
/// along `u`, over every piece.
fn support(h: &Hull, k: &Kinematics, u: Vector2<f64>) -> Vector2<f64> {
    h.world_points(k)
        .into_iter()
        .flat_map(|(pts, r)| pts.into_iter().map(move |p| p + u * r))
        .max_by(|p, q| u.dot(p).total_cmp(&u.dot(q)))
        .expect("a point")
}

/// Places `b` (turned to `angle_b`) so that its support point toward `-u` sits at `a`'s support
/// point toward `u`, moved by `g` along `u` and `slide` across it.
fn place(
    case: (&ShapeSpec, Kinematics, &ShapeSpec, f64),
    u: Vector2<f64>,
    g: f64,
    slide: f64,
) -> Case {
    let (a, ka, b, angle_b) = case;
    let (ha, hb) = (Hull::new(Some(a)).unwrap(), Hull::new(Some(b)).unwrap());
    let pa = support(&ha, &ka, u);
    let qb = support(&hb, &at(Vector2::zeros(), angle_b), -u);
    let across = Vector2::new(-u.y, u.x);
    let kb = at(pa + u * g + across * slide - qb, angle_b);
    Case {
        a: a.clone(),
        ka,
        b: b.clone(),
        kb,
    }
}

fn unit(angle: f64) -> Vector2<f64> {
    Vector2::new(angle.cos(), angle.sin())
}

/// A base position: near the origin, or near 1e3 m with a fraction.
fn base(rng: &mut ChaCha8Rng) -> Vector2<f64> {
    if rng.random_bool(0.5) {
        oracle::point(rng, 2.0)
    } else {
        Vector2::new(1e3, -1e3) + oracle::point(rng, 1.0)
    }
}

fn draw(rng: &mut ChaCha8Rng, family: usize) -> Case {
    let g = gap(rng);
    match family {
        // Random shapes (B a compound one time in three), support to support.
        0 => {
            let a = oracle::shape(rng, 1.0);
            let b = if rng.random_bool(0.33) {
                compound(rng, 1.0)
            } else {
                oracle::shape(rng, 1.0)
            };
            let ka = at(base(rng), rng.random_range(-PI..PI));
            let u = unit(rng.random_range(-PI..PI));
            place((&a, ka, &b, rng.random_range(-PI..PI)), u, g, 0.0)
        }
        // Two boxes face to face (angle 0 or a quarter turn), slid along the face.
        1 => {
            let (a, b) = (boxed(rng.random_range(0.1..1.0), 0.5), boxed(0.25, 0.75));
            let turn = if rng.random_bool(0.5) { 0.0 } else { PI / 2.0 };
            let ka = at(base(rng), turn);
            let u = unit(turn);
            place((&a, ka, &b, turn), u, g, rng.random_range(-0.4..0.4))
        }
        // A capsule's end cap on a box's long face, away from its corners.
        2 => {
            let a = ShapeSpec::Capsule {
                half_length: Num(rng.random_range(0.05..1.0)),
                radius: Num(rng.random_range(0.01..0.3)),
            };
            let hy = rng.random_range(0.05..0.5);
            let b = boxed(1.0, hy);
            let angle_b = rng.random_range(-PI..PI);
            // The face with outward normal -u (the box's local +y face) meets the capsule at
            // its middle, slid along it by up to 0.8 of its half-length.
            let face = nalgebra::Rotation2::new(angle_b) * Vector2::new(0.0, hy);
            let u = -face / hy;
            let ka = at(base(rng), rng.random_range(-PI..PI));
            let ha = Hull::new(Some(&a)).unwrap();
            let pa = support(&ha, &ka, u);
            let across = Vector2::new(-u.y, u.x);
            let kb = at(
                pa + u * g + across * rng.random_range(-0.8..0.8) - face,
                angle_b,
            );
            Case { a, ka, b, kb }
        }
        // Polygons (or boxes) edge to edge with edges 1e-12 to 1e-6 rad from parallel.
        3 => {
            let a = boxed(rng.random_range(0.1..1.0), rng.random_range(0.1..1.0));
            let b = oracle::shape(rng, 1.0);
            let angle_a = rng.random_range(-PI..PI);
            let u = unit(angle_a);
            let tilt = 10f64.powi(-rng.random_range(6..=12))
                * if rng.random_bool(0.5) { 1.0 } else { -1.0 };
            // Turn B so that one of its edges faces -u, off by `tilt`.
            let angle_b = match &b {
                ShapeSpec::Polygon { vertices } => {
                    let p = vertices.points();
                    let e = p[1] - p[0];
                    let normal = Vector2::new(e.y, -e.x);
                    let normal = if normal.dot(&(p[0] - p[2])) < 0.0 {
                        -normal
                    } else {
                        normal
                    };
                    (-u.y).atan2(-u.x) - normal.y.atan2(normal.x) + tilt
                }
                _ => angle_a + PI + tilt,
            };
            place(
                (&a, at(base(rng), angle_a), &b, angle_b),
                u,
                g,
                rng.random_range(-0.05..0.05),
            )
        }
        // A millimetre shape at 1e3 m against a 10 m one.
        _ => {
            let a = oracle::shape(rng, 1e-3);
            let b = oracle::shape(rng, 10.0);
            let ka = at(
                Vector2::new(1e3, 1e3) + oracle::point(rng, 1.0),
                rng.random_range(-PI..PI),
            );
            let u = unit(rng.random_range(-PI..PI));
            place((&a, ka, &b, rng.random_range(-PI..PI)), u, g, 0.0)
        }
    }
}

/// A piece's world-frame points, counter-clockwise for a polygon.
fn ccw(mut pts: Vec<Vector2<f64>>) -> Vec<Vector2<f64>> {
    let n = pts.len();
    if n >= 3 {
        let area: f64 = (0..n).map(|i| pts[i].perp(&pts[(i + 1) % n])).sum();
        if area < 0.0 {
            pts.reverse();
        }
    }
    pts
}

/// Parry's shape for a piece given in world coordinates (at the identity, or a ball at its
/// centre): the same f64 inputs as the oracle's. `None` if parry would drop a vertex.
fn world_shape(pts: &[Vector2<f64>], r: f64) -> Option<(Pose, SharedShape)> {
    let v = |p: &Vector2<f64>| Vector::new(p.x, p.y);
    Some(match pts.len() {
        1 => (
            Pose::translation(pts[0].x, pts[0].y),
            SharedShape::new(Ball::new(r)),
        ),
        2 => (
            Pose::IDENTITY,
            SharedShape::new(Capsule::new(v(&pts[0]), v(&pts[1]), r)),
        ),
        n => {
            let poly = ConvexPolygon::from_convex_polyline(pts.iter().map(v).collect())?;
            if poly.points().len() != n || r != 0.0 {
                return None;
            }
            (Pose::IDENTITY, SharedShape::new(poly))
        }
    })
}

fn parry_signed(pa: &Pose, a: &dyn Shape, pb: &Pose, b: &dyn Shape) -> f64 {
    match query::distance(pa, a, pb, b) {
        Ok(d) if d.distance > 0.0 => d.distance,
        Ok(_) => match query::contact(pa, a, pb, b, 0.0) {
            Ok(Some(c)) => c.dist.min(0.0),
            _ => 0.0,
        },
        Err(_) => f64::NAN,
    }
}

/// What the suite counts.
#[derive(Default, Debug)]
struct Tally {
    cases: usize,
    touching: usize,
    /// The judge's bound above the exact distance (must stay 0).
    bound_above: usize,
    /// Clear cases the bound cannot prove (bound <= 0): the rounding band's price; and of
    /// them, those clear by more than 1e-10 m.
    band: usize,
    band_wide: usize,
    /// Parry as the judge calls it: clear when the exact distance is <= 0, and the reverse.
    pose_missed: usize,
    pose_false: usize,
    /// Parry on the oracle's very inputs.
    world_checked: usize,
    world_missed: usize,
    world_false: usize,
}

fn check(case: &Case, t: &mut Tally) {
    let (ha, hb) = (
        Hull::new(Some(&case.a)).unwrap(),
        Hull::new(Some(&case.b)).unwrap(),
    );
    let (wa, wb) = (ha.world_points(&case.ka), hb.world_points(&case.kb));
    let flat = |w: &[(Vec<Vector2<f64>>, f64)]| -> Vec<(Vec<(f64, f64)>, f64)> {
        w.iter()
            .map(|(p, r)| (ccw(p.clone()).iter().map(|q| (q.x, q.y)).collect(), *r))
            .collect()
    };
    let (fa, fb) = (flat(&wa), flat(&wb));
    let exact_vs = |x: f64| {
        fa.iter()
            .flat_map(|(pa, ra)| {
                fb.iter().map(move |(pb, rb)| {
                    let a = exact::Piece {
                        points: pa,
                        radius: *ra,
                    };
                    let b = exact::Piece {
                        points: pb,
                        radius: *rb,
                    };
                    exact::compare(&a, &b, x)
                })
            })
            .min()
            .unwrap_or(Ordering::Greater)
    };
    t.cases += 1;
    let clear = exact_vs(0.0) == Ordering::Greater;
    t.touching += usize::from(!clear);
    let lb = lower_bound(&ha, &case.ka, &hb, &case.kb);
    if exact_vs(lb) == Ordering::Less {
        t.bound_above += 1;
    }
    t.band += usize::from(clear && lb <= 0.0);
    t.band_wide += usize::from(lb <= 0.0 && exact_vs(1e-10) == Ordering::Greater);
    let (sa, sb) = (case.a.to_parry().unwrap(), case.b.to_parry().unwrap());
    let d = signed_distance(sa.as_ref(), &case.ka, sb.as_ref(), &case.kb);
    t.pose_missed += usize::from(!clear && d > 0.0);
    t.pose_false += usize::from(clear && d <= 0.0);
    let shapes: Option<Vec<_>> = wa
        .iter()
        .chain(&wb)
        .map(|(p, r)| world_shape(&ccw(p.clone()), *r))
        .collect();
    if let Some(shapes) = shapes {
        let (sa, sb) = shapes.split_at(wa.len());
        let d = sa
            .iter()
            .flat_map(|(pa, a)| {
                sb.iter()
                    .map(move |(pb, b)| parry_signed(pa, a.as_ref(), pb, b.as_ref()))
            })
            .fold(f64::INFINITY, f64::min);
        t.world_checked += 1;
        t.world_missed += usize::from(!clear && d > 0.0);
        t.world_false += usize::from(clear && d <= 0.0);
    }
}

fn suite(n: usize, seed: u64) -> Tally {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut each: Vec<Tally> = FAMILIES.iter().map(|_| Tally::default()).collect();
    for i in 0..n {
        let f = i % FAMILIES.len();
        check(&draw(&mut rng, f), &mut each[f]);
    }
    let mut t = Tally::default();
    eprintln!("graze suite, {n} cases (seed {seed}):");
    eprintln!(
        "family | cases | touching | bound above exact | band (of it clear by > 1e-10) | parry at pose: missed / false | parry on the same inputs: checked, missed / false"
    );
    for (name, f) in FAMILIES.iter().zip(&each) {
        eprintln!(
            "{name} | {} | {} | {} | {} ({}) | {} / {} | {}, {} / {}",
            f.cases,
            f.touching,
            f.bound_above,
            f.band,
            f.band_wide,
            f.pose_missed,
            f.pose_false,
            f.world_checked,
            f.world_missed,
            f.world_false
        );
        t.cases += f.cases;
        t.touching += f.touching;
        t.bound_above += f.bound_above;
        t.band += f.band;
        t.band_wide += f.band_wide;
        t.pose_missed += f.pose_missed;
        t.pose_false += f.pose_false;
        t.world_checked += f.world_checked;
        t.world_missed += f.world_missed;
        t.world_false += f.world_false;
    }
    eprintln!("all: {t:?}");
    t
}

fn assert_sound(t: &Tally) {
    assert_eq!(
        t.bound_above, 0,
        "the judge's bound exceeded the exact distance: {t:?}"
    );
    // The suite is adversarial: both signs occur, and parry does get signs wrong on it.
    assert!(
        t.touching > t.cases / 5 && t.touching < t.cases * 4 / 5,
        "{t:?}"
    );
}

/// 10^4 grazes: the judge's bound is never above the exact distance.
#[test]
fn the_bound_is_never_above_the_exact_distance() {
    assert_sound(&suite(10_000, 24));
}

/// 10^6 grazes, the same claims (release: `cargo test --release --test judge_exact -- --ignored
/// --nocapture`).
#[test]
#[ignore]
fn a_million_grazes() {
    assert_sound(&suite(1_000_000, 2024));
}

/// The negative twin: a bound made a hair too generous (the f64 distance itself, or the bound
/// plus 1e-12) is caught above the exact distance, so the check can fail.
#[test]
fn a_bound_that_trusts_f64_is_caught() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut caught = 0;
    for i in 0..2_000 {
        let case = draw(&mut rng, i % FAMILIES.len());
        let (ha, hb) = (
            Hull::new(Some(&case.a)).unwrap(),
            Hull::new(Some(&case.b)).unwrap(),
        );
        let lb = lower_bound(&ha, &case.ka, &hb, &case.kb) + 1e-12;
        let (wa, wb) = (ha.world_points(&case.ka), hb.world_points(&case.kb));
        let below = wa.iter().any(|(pa, ra)| {
            wb.iter().any(|(pb, rb)| {
                let (pa, pb): (Vec<_>, Vec<_>) = (
                    ccw(pa.clone()).iter().map(|q| (q.x, q.y)).collect(),
                    ccw(pb.clone()).iter().map(|q| (q.x, q.y)).collect(),
                );
                let a = exact::Piece {
                    points: &pa,
                    radius: *ra,
                };
                let b = exact::Piece {
                    points: &pb,
                    radius: *rb,
                };
                exact::compare(&a, &b, lb) == Ordering::Less
            })
        });
        caught += usize::from(below);
    }
    assert!(
        caught > 100,
        "only {caught} of 2000 inflated bounds were caught"
    );
}

/// The oracle against parry away from zero: on 2,000 configurations placed 1 mm to 0.3 m
/// apart or overlapping, the exact distance lies within 1e-7 m of parry's (EPA's depth is the
/// least accurate), on both sides.
#[test]
fn the_oracle_agrees_with_parry_away_from_zero() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for i in 0..2_000 {
        let case = draw(&mut rng, i % FAMILIES.len());
        // Move B along the line between the references by 1 mm to 0.3 m, out or in.
        let mut case = case;
        let away = case.kb.position - case.ka.position;
        let step = rng.random_range(1e-3..0.3) * if rng.random_bool(0.5) { 1.0 } else { -1.0 };
        case.kb.position += away / away.norm() * step;
        let (sa, sb) = (case.a.to_parry().unwrap(), case.b.to_parry().unwrap());
        let d = signed_distance(sa.as_ref(), &case.ka, sb.as_ref(), &case.kb);
        let (ha, hb) = (
            Hull::new(Some(&case.a)).unwrap(),
            Hull::new(Some(&case.b)).unwrap(),
        );
        let (wa, wb) = (ha.world_points(&case.ka), hb.world_points(&case.kb));
        let vs = |x: f64| {
            wa.iter()
                .flat_map(|(pa, ra)| {
                    wb.iter().map(move |(pb, rb)| {
                        let pa: Vec<_> = ccw(pa.clone()).iter().map(|q| (q.x, q.y)).collect();
                        let pb: Vec<_> = ccw(pb.clone()).iter().map(|q| (q.x, q.y)).collect();
                        exact::compare(
                            &exact::Piece {
                                points: &pa,
                                radius: *ra,
                            },
                            &exact::Piece {
                                points: &pb,
                                radius: *rb,
                            },
                            x,
                        )
                    })
                })
                .min()
                .unwrap()
        };
        let tol = 1e-7 * (1.0 + d.abs());
        assert_eq!(vs(d - tol), Ordering::Greater, "case {i}: parry {d}");
        assert_eq!(vs(d + tol), Ordering::Less, "case {i}: parry {d}");
    }
}

/// The oracle on cases worked by hand: a unit gap between boxes, a touching pair, a disc
/// 2^-50 inside a box's face, a capsule 3-4-5 from a point, two squares half overlapping.
#[test]
fn the_oracle_agrees_with_hand_worked_cases() {
    let sq = |x: f64, y: f64, h: f64| {
        vec![
            (x + h, y + h),
            (x - h, y + h),
            (x - h, y - h),
            (x + h, y - h),
        ]
    };
    let (a, b) = (sq(0.0, 0.0, 1.0), sq(3.0, 0.0, 1.0));
    fn piece(p: &[(f64, f64)], r: f64) -> exact::Piece<'_> {
        exact::Piece {
            points: p,
            radius: r,
        }
    }
    use Ordering::*;
    assert_eq!(exact::compare(&piece(&a, 0.0), &piece(&b, 0.0), 1.0), Equal);
    assert_eq!(
        exact::compare(&piece(&a, 0.0), &piece(&b, 0.0), 1.0 - 1e-15),
        Greater
    );
    let touching = sq(2.0, 0.5, 1.0);
    assert_eq!(
        exact::compare(&piece(&a, 0.0), &piece(&touching, 0.0), 0.0),
        Equal
    );
    // A disc of radius 0.5 centred 1.5 - 2^-50 from the box's centre along x (exact in f64):
    // 2^-50 = 8.9e-16 deep.
    let tiny = 2f64.powi(-50);
    let c = vec![(1.5 - tiny, 0.0)];
    assert_eq!(exact::compare(&piece(&a, 0.0), &piece(&c, 0.5), 0.0), Less);
    assert_eq!(
        exact::compare(&piece(&a, 0.0), &piece(&c, 0.5), -tiny),
        Equal
    );
    assert_eq!(
        exact::compare(&piece(&a, 0.0), &piece(&c, 0.5), -tiny / 2.0),
        Less
    );
    // A point 4 above a capsule's segment end (3, 0) shifted by 3: distance 5 - r.
    let seg = vec![(-3.0, 0.0), (0.0, 0.0)];
    let p = vec![(3.0, 4.0)];
    assert_eq!(
        exact::compare(&piece(&seg, 0.25), &piece(&p, 0.0), 4.75),
        Equal
    );
    assert_eq!(
        exact::compare(&piece(&seg, 0.25), &piece(&p, 0.0), 4.7),
        Greater
    );
    // Overlapping squares by 0.5 along x: signed distance -0.5.
    let deep = sq(1.5, 0.0, 1.0);
    assert_eq!(
        exact::compare(&piece(&a, 0.0), &piece(&deep, 0.0), -0.5),
        Equal
    );
    assert_eq!(
        exact::compare(&piece(&a, 0.0), &piece(&deep, 0.0), -0.4),
        Less
    );
}
