//! Unit tests of the shape model: convexity, the parry polygon and the enclosing circle.

use super::*;

fn poly(v: &[[f64; 2]]) -> ShapeSpec {
    ShapeSpec::Polygon {
        vertices: Vertices(v.iter().map(|p| [Num(p[0]), Num(p[1])]).collect()),
    }
}

#[test]
fn convexity_is_checked() {
    assert!(poly(&[[0., 0.], [1., 0.], [0., 1.]]).validate().is_ok());
    assert!(poly(&[[0., 0.], [0., 1.], [1., 0.]]).validate().is_ok());
    assert_eq!(
        poly(&[[0., 0.], [2., 0.], [1., 0.5], [2., 2.], [0., 2.]]).validate(),
        Err(ShapeProblem::NotConvex)
    );
    assert_eq!(
        poly(&[[0., 0.], [1., 0.]]).validate(),
        Err(ShapeProblem::TooFewVertices(2))
    );
}

fn regular(n: usize, r: f64) -> Vec<[f64; 2]> {
    (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            [r * a.cos(), r * a.sin()]
        })
        .collect()
}

/// What validates is what parry builds, vertex for vertex, up to the limit.
#[test]
fn a_valid_polygon_is_the_parry_polygon() {
    for n in [3, 100, MAX_VERTICES] {
        let p = poly(&regular(n, 0.2));
        assert!(p.validate().is_ok(), "{n}");
        let shape = p.to_parry().expect("builds");
        let parry = shape.as_convex_polygon().expect("polygon");
        assert_eq!(parry.points().len(), n);
    }
    for n in [MAX_VERTICES + 1, 100_000] {
        assert_eq!(
            poly(&regular(n, 0.2)).validate(),
            Err(ShapeProblem::TooManyVertices(n))
        );
    }
}

/// A vertex parry would drop (nearly in line with its neighbours) once passed the check
/// and was then silently left out of the simulated shape, or failed the run.
#[test]
fn a_vertex_parry_would_drop_is_refused_and_named() {
    let bulge = [[0., 0.], [1., 0.], [1.0 + 1e-9, 0.5], [1., 1.], [0., 1.]];
    let cw: Vec<[f64; 2]> = bulge.iter().rev().copied().collect();
    // Either winding names the same vertex, in the file's own order.
    let [a, b] = [poly(&bulge).validate(), poly(&cw).validate()];
    assert_eq!(a, Err(ShapeProblem::NearlyStraight(2)));
    assert_eq!(b, Err(ShapeProblem::NearlyStraight(2)));
    let msg = a.unwrap_err().to_string();
    assert!(
        msg.contains("nearly in line") && msg.contains("1.7e-4"),
        "{msg}"
    );
}

#[test]
fn enclosing_circle_contains_vertices_and_is_tight() {
    let tri = [[0.0, 0.0], [1.0, 0.0], [0.3, 0.6]];
    let (c, r) = poly(&tri).bounding_ball();
    for p in tri {
        assert!((Vector2::new(p[0], p[1]) - c).norm() <= r);
    }
    // Obtuse-free triangle: circumcircle; it is smaller than the vertex-centroid circle.
    let centroid = Vector2::new(1.3 / 3.0, 0.2);
    let loose = tri
        .iter()
        .map(|p| (Vector2::new(p[0], p[1]) - centroid).norm())
        .fold(0.0, f64::max);
    assert!(r < loose);
}

fn wall(points: &[[f64; 2]], thickness: f64) -> ShapeSpec {
    ShapeSpec::Wall {
        points: points.iter().map(|p| [Num(p[0]), Num(p[1])]).collect(),
        thickness: Num(thickness),
    }
}

/// A closed wall's last joint is closed as its inner ones are: the outer corner point where
/// the polyline starts and ends is solid for parry (the engine and the judge), as the other
/// three corners are, and an open wall's two ends stay flush.
#[test]
fn a_closed_wall_has_no_notch_at_its_closing_corner() {
    let square = [[0., 0.], [4., 0.], [4., 4.], [0., 4.], [0., 0.]];
    let closed = wall(&square, 0.2).to_parry().expect("builds");
    let open = wall(&square[..4], 0.2).to_parry().expect("builds");
    let inside = |s: &parry2d_f64::shape::SharedShape, x: f64, y: f64| {
        s.contains_point(&Pose::IDENTITY, Vector::new(x, y))
    };
    // Every outer corner, 0.09 out along both axes: the closing one at (0, 0) too.
    for (x, y) in [(-0.09, -0.09), (4.09, -0.09), (4.09, 4.09), (-0.09, 4.09)] {
        assert!(inside(&closed, x, y), "({x}, {y}) is in the notch");
    }
    // The figures draw the same parts: an outline now has a vertex at the closed corner.
    let corner = |w: &ShapeSpec| {
        w.outlines()
            .iter()
            .flatten()
            .any(|p| (p - Vector2::new(-0.1, -0.1)).norm() < 1e-12)
    };
    assert!(corner(&wall(&square, 0.2)));
    assert!(!corner(&wall(&square[..4], 0.2)));
    // The open wall (three segments) ends flush at (0, 0) and (0, 4): no corner there.
    assert!(!inside(&open, -0.09, -0.09));
    assert!(!inside(&open, -0.09, 4.09));
    assert!(inside(&open, 4.09, -0.09));
}
