//! The controller's own convex geometry (`control::shape`) against parry, the judge's, and the
//! shape barrier's gradient and time derivative against finite differences.
//!
//! The two codes share nothing: agreement to 1e-9 over 100,000 random shapes, poses and points
//! is evidence that the controller believes what the judge will measure.

use nalgebra::{UnitComplex, Vector2};
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::shape::{Ball, Capsule, ConvexPolygon, Cuboid, SharedShape};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vcz::control::barrier::avoid_shape;
use vcz::control::shape::{Convex, ObstaclePose};

const CASES: usize = 100_000;

fn v(x: Vector2<f64>) -> Vector {
    Vector::new(x.x, x.y)
}

/// A random convex shape in an obstacle frame, and the same shape for parry with its pose in
/// that frame.
fn random_shape(rng: &mut ChaCha8Rng, kind: usize) -> (Convex, SharedShape, Vector2<f64>, f64) {
    let centre = Vector2::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0));
    let turn = rng.random_range(-4.0..4.0);
    match kind {
        0 => {
            let radius = rng.random_range(0.01..3.0);
            let c = Convex::Circle {
                center: centre,
                radius,
            };
            (c, SharedShape::new(Ball::new(radius)), centre, 0.0)
        }
        1 => {
            let half = Vector2::new(rng.random_range(0.01..3.0), rng.random_range(0.01..3.0));
            let c = Convex::Box {
                center: centre,
                rotation: UnitComplex::new(turn),
                half,
            };
            (c, SharedShape::new(Cuboid::new(v(half))), centre, turn)
        }
        2 => {
            let a = centre;
            let b = centre + Vector2::new(rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
            let radius = rng.random_range(0.01..2.0);
            let c = Convex::Capsule { a, b, radius };
            let s = SharedShape::new(Capsule::new(v(a), v(b), radius));
            (c, s, Vector2::zeros(), 0.0)
        }
        _ => loop {
            let n = rng.random_range(3..12);
            let pts: Vec<Vector> = (0..n)
                .map(|_| {
                    v(centre
                        + Vector2::new(rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0)))
                })
                .collect();
            let Some(poly) = ConvexPolygon::from_convex_hull(&pts) else {
                continue;
            };
            let vertices = poly
                .points()
                .iter()
                .map(|p| Vector2::new(p.x, p.y))
                .collect();
            return (
                Convex::Polygon { vertices },
                SharedShape::new(poly),
                Vector2::zeros(),
                0.0,
            );
        },
    }
}

fn random_pose(rng: &mut ChaCha8Rng) -> ObstaclePose {
    ObstaclePose {
        position: Vector2::new(rng.random_range(-10.0..10.0), rng.random_range(-10.0..10.0)),
        angle: rng.random_range(-7.0..7.0),
        velocity: Vector2::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0)),
        spin: rng.random_range(-3.0..3.0),
    }
}

/// parry's pose of a part at `(offset, angle)` in an obstacle frame at `pose`.
fn parry_pose(pose: &ObstaclePose, offset: Vector2<f64>, angle: f64) -> Pose {
    let at = pose.position + UnitComplex::new(pose.angle) * offset;
    Pose::new(v(at), pose.angle + angle)
}

#[test]
fn distances_match_parry_on_random_shapes_poses_and_points() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut worst: f64 = 0.0;
    let mut inside = 0;
    for i in 0..CASES {
        let (shape, theirs, offset, angle) = random_shape(&mut rng, i % 4);
        let pose = random_pose(&mut rng);
        let m = parry_pose(&pose, offset, angle);
        let q =
            pose.position + Vector2::new(rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0));
        let ours = shape.nearest_at(&pose, q);
        let proj = theirs.project_point(&m, v(q), false);
        let gap = (Vector2::new(proj.point.x, proj.point.y) - q).norm();
        let expected = if proj.is_inside { -gap } else { gap };
        inside += usize::from(proj.is_inside);
        let err = (ours.distance - expected).abs();
        worst = worst.max(err);
        assert!(
            err <= 1e-9,
            "case {i}: {shape:?} at {pose:?}, point {q:?}: ours {} parry {expected}",
            ours.distance
        );
        // Outside, the closest point is unique and parry's; inside, ours is on the shape.
        if proj.is_inside {
            let off = theirs.distance_to_point(&m, v(ours.point), true);
            assert!(
                off <= 1e-9,
                "case {i}: closest point {off:e} outside the shape"
            );
        } else {
            let off = (Vector2::new(proj.point.x, proj.point.y) - ours.point).norm();
            assert!(off <= 1e-9, "case {i}: closest point {off:e} from parry's");
        }
        assert!(((q - ours.point).norm() - ours.distance.abs()).abs() <= 1e-9);
        if ours.distance.abs() > 1e-6 {
            let along = (q - ours.point) / ours.distance;
            assert!((along - ours.normal).norm() <= 1e-6, "case {i}: normal");
        }
    }
    // Both sides of the boundary were drawn, often.
    assert!(inside > CASES / 50 && inside < CASES / 2, "{inside} inside");
    assert!(worst <= 1e-9);
}

/// `h(c, t)` with the obstacle carried by its own motion: translating at `b'`, turning at `w`.
fn h_at(shape: &Convex, p0: &ObstaclePose, c: Vector2<f64>, t: f64, margin: f64) -> f64 {
    let pose = ObstaclePose {
        position: p0.position + p0.velocity * t,
        angle: p0.angle + p0.spin * t,
        ..*p0
    };
    avoid_shape(c, shape, &pose, margin).value
}

#[test]
fn gradient_and_time_derivative_match_finite_differences_for_every_shape() {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let e = 1e-6;
    let margin = 0.35;
    let mut checked = [0usize; 4];
    let mut attempts = 0;
    while checked.iter().any(|&n| n < 300) {
        attempts += 1;
        assert!(attempts < 100_000, "too few usable points: {checked:?}");
        let kind = attempts % 4;
        let (shape, ..) = random_shape(&mut rng, kind);
        let mut pose = random_pose(&mut rng);
        if attempts % 3 == 0 {
            pose.spin = 0.0; // moving only
        }
        let c =
            pose.position + Vector2::new(rng.random_range(-6.0..6.0), rng.random_range(-6.0..6.0));
        let b = avoid_shape(c, &shape, &pose, margin);
        // Outside, the distance to a convex set is smooth; stay off the boundary by more than
        // the finite-difference step can cross.
        if shape.nearest_at(&pose, c).distance < 0.05 {
            continue;
        }
        let dx = (h_at(&shape, &pose, c + Vector2::x() * e, 0.0, margin)
            - h_at(&shape, &pose, c - Vector2::x() * e, 0.0, margin))
            / (2.0 * e);
        let dy = (h_at(&shape, &pose, c + Vector2::y() * e, 0.0, margin)
            - h_at(&shape, &pose, c - Vector2::y() * e, 0.0, margin))
            / (2.0 * e);
        let dt =
            (h_at(&shape, &pose, c, e, margin) - h_at(&shape, &pose, c, -e, margin)) / (2.0 * e);
        assert!(
            (Vector2::new(dx, dy) - b.gradient).norm() < 1e-5,
            "{shape:?} {pose:?} {c:?}: gradient {:?} vs fd ({dx}, {dy})",
            b.gradient
        );
        assert!(
            (dt - b.time_derivative).abs() < 1e-5 * (1.0 + dt.abs()),
            "{shape:?} {pose:?} {c:?}: dh/dt {} vs fd {dt}",
            b.time_derivative
        );
        checked[kind] += 1;
    }
}

/// Inside a shape the barrier is negative and its derivatives still hold away from the
/// medial axis (the zone must be pushed out the nearest way).
#[test]
fn inside_points_have_the_right_derivatives_too() {
    let e = 1e-6;
    let pose = ObstaclePose {
        position: Vector2::new(1.0, -2.0),
        angle: 0.4,
        velocity: Vector2::new(0.3, -0.7),
        spin: 1.3,
    };
    let shapes = [
        Convex::Circle {
            center: Vector2::new(0.2, 0.1),
            radius: 1.0,
        },
        Convex::Box {
            center: Vector2::zeros(),
            rotation: UnitComplex::new(0.3),
            half: Vector2::new(2.0, 1.0),
        },
        Convex::Capsule {
            a: Vector2::new(-1.0, 0.0),
            b: Vector2::new(1.0, 0.5),
            radius: 0.8,
        },
        Convex::Polygon {
            vertices: vec![
                Vector2::new(-2.0, -1.0),
                Vector2::new(2.0, -1.0),
                Vector2::new(0.0, 2.0),
            ],
        },
    ];
    // A point just inside the first edge's middle, in the obstacle frame, for each shape.
    let local = [
        Vector2::new(0.9, 0.3),
        Vector2::new(0.5, 0.8),
        Vector2::new(0.1, 0.7),
        Vector2::new(0.3, -0.8),
    ];
    for (shape, l) in shapes.iter().zip(local) {
        let c = pose.position + UnitComplex::new(pose.angle) * l;
        let b = avoid_shape(c, shape, &pose, 0.0);
        assert!(b.value < 0.0, "{shape:?}: {}", b.value);
        let g = Vector2::new(
            (h_at(shape, &pose, c + Vector2::x() * e, 0.0, 0.0)
                - h_at(shape, &pose, c - Vector2::x() * e, 0.0, 0.0))
                / (2.0 * e),
            (h_at(shape, &pose, c + Vector2::y() * e, 0.0, 0.0)
                - h_at(shape, &pose, c - Vector2::y() * e, 0.0, 0.0))
                / (2.0 * e),
        );
        let dt = (h_at(shape, &pose, c, e, 0.0) - h_at(shape, &pose, c, -e, 0.0)) / (2.0 * e);
        assert!(
            (g - b.gradient).norm() < 1e-5,
            "{shape:?}: {g:?} vs {:?}",
            b.gradient
        );
        assert!(
            (dt - b.time_derivative).abs() < 1e-5,
            "{shape:?}: {dt} vs {}",
            b.time_derivative
        );
    }
}

/// The barrier's value is the distance less the margin (kills the mutant `distance + margin`,
/// which the derivative tests cannot see): a unit disc at (1, 0), the zone centre at (4, 0).
#[test]
fn the_value_is_the_distance_less_the_margin() {
    let disc = Convex::Circle {
        center: Vector2::zeros(),
        radius: 1.0,
    };
    let pose = ObstaclePose {
        position: Vector2::new(1.0, 0.0),
        ..ObstaclePose::default()
    };
    let b = avoid_shape(Vector2::new(4.0, 0.0), &disc, &pose, 0.5);
    assert!((b.value - 1.5).abs() < 1e-12, "{}", b.value);
    assert!((b.gradient - Vector2::x()).norm() < 1e-12);
    // Inside the margin the barrier is negative: the QP must push the zone out.
    let inside = avoid_shape(Vector2::new(2.2, 0.0), &disc, &pose, 0.5);
    assert!(inside.value < 0.0, "{}", inside.value);
}
