//! Bisection of a step whose swept bound fails: the same Lipschitz proof on shorter pieces,
//! with exact distances at the cut points (the body on its straight-line path, the obstacle on
//! its law). It either proves the step, finds the shapes overlapping between the samples, or
//! gives up within a budget (the step stays unproven).

use super::bound::{Hull, interpolation_error, law_error, lipschitz_lower, lower_bound};
use super::swept::{Step, interpolate, lipschitz_bound, wrapped};
use super::{TOLERANCE, Witness, signed_distance};
use crate::world::{Kinematics, Obstacle};
use parry2d_f64::shape::Shape;

/// Distance evaluations allowed per step and obstacle.
pub const BUDGET: usize = 256;

/// Where a time-of-impact hint is probed: just after it, at these fractions of the step.
const PROBES: [f64; 4] = [0.0, 1e-9, 1e-7, 1e-5];

/// Dates a touch that bisection confirmed at `tm` (an exact distance `<= 0` there): at `tm`
/// itself, never at parry's time of impact, which stops a hair short of contact (1e-13 m
/// clear was seen). The witness is the time of impact when `tm` is one of its probes.
pub fn dated(tm: f64, hint: Option<f64>, h: f64) -> (f64, Witness) {
    match hint {
        Some(c) if c <= tm && tm <= c + PROBES[3] * h => (tm, Witness::TimeOfImpact),
        _ => (tm, Witness::Between),
    }
}

/// What bisection found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Refined {
    /// Every piece is proven (its f64 bound above [`TOLERANCE`], its rounding-safe bound
    /// above 0); the smallest piece bounds, f64 and rounding-safe.
    Proven(f64, f64),
    /// An exact distance `<= 0` at this time between the samples.
    Touch(f64),
    /// The budget ran out; the smallest piece bounds so far, and whether the piece it stopped
    /// at was proven by its f64 bound alone (the step is then in the rounding band).
    Unproven(f64, f64, bool),
}

/// What bisection needs to know about a step and one obstacle.
pub struct Pair<'a> {
    /// The body's true shape.
    pub body: &'a dyn Shape,
    /// The obstacle's true shape.
    pub obstacle: &'a dyn Shape,
    /// Both shapes as the rounding-safe bound sees them (body, obstacle).
    pub hulls: (&'a Hull, &'a Hull),
    /// The obstacle's law (its path between samples).
    pub law: &'a Obstacle,
    /// Speed bound of any body point over the whole step.
    pub body_speed: f64,
    /// The body's reach about its reference point.
    pub body_reach: f64,
    /// The obstacle's reach about its reference point.
    pub reach: f64,
}

/// Whether the sampled obstacle pose is the law's (interior points come from the law, so the
/// pieces only join up if the ends do). Angles are compared modulo a turn: the engine keeps a
/// rotation as a unit complex number and gives its angle back in `(-pi, pi]`, while the law's
/// `angle + spin t` grows without end.
fn on_law(law: &Obstacle, t: f64, k: &Kinematics) -> bool {
    let l = law.kinematics(t);
    let scale = 1.0 + l.position.norm();
    (l.position - k.position).norm() <= 1e-9 * scale && wrapped(l.angle - k.angle).abs() <= 1e-9
}

/// Bisects `step` (at each end the signed distance `> 0` and a rounding-safe lower bound on
/// the law's distance there) until every piece is proven, an overlap is found, or [`BUDGET`]
/// runs out. Pieces are taken earliest first. A sample off the law is still bisected on the
/// law (an overlap there is a touch on the obstacle's own path), but its pieces cannot prove
/// the step: they do not join the sampled ends.
///
/// `hint` is a time of impact inside the step, if one was found: the exact distance is first
/// probed just after it, since a first contact that falls on a cut point (distance exactly 0
/// there) would otherwise leave its half-pieces with a bound of 0 at every depth.
pub fn refine(pair: &Pair, step: &Step, ends: (End, End), hint: Option<f64>) -> Refined {
    let (t0, t1) = step.span;
    let h = t1 - t0;
    let spin = pair.law.spin.0.abs() * pair.reach;
    let speed = |a: f64, b: f64| pair.body_speed + pair.law.motion.max_speed_over(a, b) + spin;
    let whole = lipschitz_bound(ends.0.0, ends.1.0, speed(t0, t1), h);
    let proven = lipschitz_lower(ends.0.1, ends.1.1, speed(t0, t1), h);
    let joined = on_law(pair.law, t0, step.obstacle.0) && on_law(pair.law, t1, step.obstacle.1);
    let slack = interpolation_error(step.body.0, step.body.1, pair.body_reach);
    let distance = |t: f64| {
        let b = interpolate(step.body.0, step.body.1, (t - t0) / h);
        let o = pair.law.kinematics(t);
        let d = signed_distance(pair.body, &b, pair.obstacle, &o);
        let lb = if d > 0.0 {
            lower_bound(pair.hulls.0, &b, pair.hulls.1, &o)
                - slack
                - law_error(pair.law, t, pair.reach)
        } else {
            d
        };
        (d, lb)
    };
    match bisect(step.span, ends, &speed, &distance, hint) {
        Refined::Proven(..) if !joined => Refined::Unproven(whole, proven, false),
        found => found,
    }
}

/// One end of a piece: the f64 signed distance there and a rounding-safe lower bound.
pub type End = (f64, f64);

/// The bisection itself, for any pair of paths: `speed(a, b)` bounds how fast the distance
/// can change over `[a, b]`, `distance(t)` is the exact signed distance at `t` on both paths
/// with a rounding-safe lower bound on it. A piece is proven when its f64 bound is above
/// [`TOLERANCE`] and its rounding-safe bound above 0. The body–obstacle judge and the
/// body–body judge share it.
pub(super) fn bisect(
    (t0, t1): (f64, f64),
    ends: (End, End),
    speed: &dyn Fn(f64, f64) -> f64,
    distance: &dyn Fn(f64) -> End,
    hint: Option<f64>,
) -> Refined {
    let h = t1 - t0;
    if let Some(c) = hint {
        let probes = PROBES.map(|f| c + f * h);
        if let Some(&t) = probes
            .iter()
            .find(|&&t| t > t0 && t < t1 && distance(t).0 <= 0.0)
        {
            return Refined::Touch(t);
        }
    }
    let (mut lowest, mut safest) = (f64::INFINITY, f64::INFINITY);
    let mut stack = vec![(t0, t1, ends.0, ends.1)];
    let mut spent = 0;
    while let Some((a, b, ea, eb)) = stack.pop() {
        let l = speed(a, b);
        let bound = lipschitz_bound(ea.0, eb.0, l, b - a);
        let proven = lipschitz_lower(ea.1, eb.1, l, b - a);
        if bound > TOLERANCE && proven > 0.0 {
            lowest = lowest.min(bound);
            safest = safest.min(proven);
            continue;
        }
        if spent == BUDGET {
            return Refined::Unproven(lowest.min(bound), safest.min(proven), bound > TOLERANCE);
        }
        spent += 1;
        let m = 0.5 * (a + b);
        let em = distance(m);
        if em.0 <= 0.0 {
            return Refined::Touch(m);
        }
        stack.push((m, b, em, eb));
        stack.push((a, m, ea, em));
    }
    Refined::Proven(lowest, safest)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::motion::MotionLaw;
    use crate::world::shape::ShapeSpec;
    use crate::world::values::Num;
    use nalgebra::Vector2;
    use parry2d_f64::shape::Ball;

    /// The point body's and the law's shape's hulls.
    fn hulls(law: &Obstacle) -> (Hull, Hull) {
        (
            Hull::new(None).expect("point"),
            Hull::new(Some(&law.shape)).expect("shape"),
        )
    }

    /// Both ends of a step, each distance with itself as its bound (these are exact here).
    fn ends(d0: f64, d1: f64) -> (End, End) {
        ((d0, d0 - 1e-15), (d1, d1 - 1e-15))
    }

    fn passing(y: f64) -> Obstacle {
        Obstacle {
            name: None,
            shape: ShapeSpec::Circle { radius: Num(0.1) },
            motion: MotionLaw::Linear {
                start: [Num(-1.0), Num(y)],
                velocity: [Num(20.0), Num(0.0)],
            },
            angle: Num(0.0),
            spin: Num(0.0),
        }
    }

    fn run(y: f64) -> Refined {
        let law = passing(y);
        let (ball, point) = (Ball::new(0.1), Ball::new(0.0));
        let still = Kinematics::rest();
        let (o0, o1) = (law.kinematics(0.0), law.kinematics(0.1));
        let step = Step {
            span: (0.0, 0.1),
            body: (&still, &still),
            obstacle: (&o0, &o1),
        };
        let hulls = hulls(&law);
        let pair = Pair {
            body: &point,
            obstacle: &ball,
            hulls: (&hulls.0, &hulls.1),
            law: &law,
            body_speed: 0.0,
            body_reach: 0.0,
            reach: 0.1,
        };
        let d = |k: &Kinematics| (k.position - Vector2::zeros()).norm() - 0.1;
        refine(&pair, &step, ends(d(&o0), d(&o1)), None)
    }

    /// The cut-point case on the step `[t0, t0 + 0.01]`: a box of half-width 0.1 moving at
    /// 60 m/s whose front face reaches a still point at `t0 + 0.005`; the sampled distances
    /// are 0.3 and 0.1.
    fn cut_point(t0: f64, hint: Option<f64>) -> Refined {
        use parry2d_f64::shape::Cuboid;
        let law = Obstacle {
            name: None,
            shape: ShapeSpec::Box {
                half_extents: [Num(0.1), Num(0.1)],
            },
            motion: MotionLaw::Linear {
                start: [Num(-0.4 - 60.0 * t0), Num(0.0)],
                velocity: [Num(60.0), Num(0.0)],
            },
            angle: Num(0.0),
            spin: Num(0.0),
        };
        let (cube, point) = (
            Cuboid::new(parry2d_f64::math::Vector::new(0.1, 0.1)),
            Ball::new(0.0),
        );
        let still = Kinematics::rest();
        let (o0, o1) = (law.kinematics(t0), law.kinematics(t0 + 0.01));
        let step = Step {
            span: (t0, t0 + 0.01),
            body: (&still, &still),
            obstacle: (&o0, &o1),
        };
        let hulls = hulls(&law);
        let pair = Pair {
            body: &point,
            obstacle: &cube,
            hulls: (&hulls.0, &hulls.1),
            law: &law,
            body_speed: 0.0,
            body_reach: 0.0,
            reach: 0.1 * std::f64::consts::SQRT_2,
        };
        refine(&pair, &step, ends(0.3, 0.1), hint)
    }

    /// A box whose front face reaches a still point exactly at the step's midpoint (x from
    /// -0.4 at 60 m/s, half-width 0.1: contact at t = 0.3 / 60 = 0.005 of a 0.01 s step).
    /// Bisection alone sees distance 0 at its first cut and cannot prove or refute the halves;
    /// the time-of-impact hint, probed just after, finds the overlap.
    #[test]
    fn a_contact_on_a_cut_point_is_found_from_the_hint() {
        assert!(matches!(cut_point(0.0, None), Refined::Unproven(..)));
        match cut_point(0.0, Some(0.005)) {
            Refined::Touch(t) => assert!((t - 0.005).abs() < 1e-6, "{t}"),
            other => panic!("{other:?}"),
        }
    }

    /// A disc passing 1 mm clear of a still point over a 2 m step is proven clear; one
    /// passing through it is caught between the samples.
    #[test]
    fn bisection_proves_a_near_miss_and_finds_a_pass_through() {
        match run(0.101) {
            Refined::Proven(lb, safe) => {
                assert!(lb > 0.0 && lb <= 1e-3 + 1e-12, "{lb}");
                assert!(safe > 0.0 && safe <= lb, "{safe}");
            }
            other => panic!("{other:?}"),
        }
        match run(0.05) {
            Refined::Touch(t) => assert!((t - 0.05).abs() < 0.01, "{t}"),
            other => panic!("{other:?}"),
        }
        // A graze within 1e-12 cannot be proven within the budget.
        assert!(matches!(run(0.1 + 1e-12), Refined::Unproven(..)));
    }

    /// A bar 4 m long (half-extents 2 x 0.05) spinning at 10 rad/s about its still centre
    /// sweeps its end over a still point 1.99 m out, at 0.3 rad, for about 5 ms around
    /// t = 0.03 of the step `[0, 0.2]`; the samples are 0.54 m and 1.92 m clear. The end moves
    /// at 20 m/s, and bisection must take that speed (`|spin| reach`): it finds the overlap,
    /// where a slower bound would prove the pieces around it clear.
    #[test]
    fn a_spinning_bar_sweeping_a_point_is_caught() {
        use parry2d_f64::shape::Cuboid;
        let law = Obstacle {
            name: None,
            shape: ShapeSpec::Box {
                half_extents: [Num(2.0), Num(0.05)],
            },
            motion: MotionLaw::Static {
                position: [Num(0.0), Num(0.0)],
            },
            angle: Num(0.0),
            spin: Num(10.0),
        };
        let bar = Cuboid::new(parry2d_f64::math::Vector::new(2.0, 0.05));
        let point = Ball::new(0.0);
        let body = Kinematics {
            position: 1.99 * Vector2::new(0.3f64.cos(), 0.3f64.sin()),
            ..Kinematics::rest()
        };
        let (o0, o1) = (law.kinematics(0.0), law.kinematics(0.2));
        let step = Step {
            span: (0.0, 0.2),
            body: (&body, &body),
            obstacle: (&o0, &o1),
        };
        let hulls = hulls(&law);
        let pair = Pair {
            body: &point,
            obstacle: &bar,
            hulls: (&hulls.0, &hulls.1),
            law: &law,
            body_speed: 0.0,
            body_reach: 0.0,
            reach: 2f64.hypot(0.05),
        };
        let d = |k: &Kinematics| signed_distance(&point, &body, &bar, k);
        let at = (d(&o0), d(&o1));
        assert!(at.0 > 0.5 && at.1 > 1.9, "{at:?}");
        match refine(&pair, &step, ends(at.0, at.1), None) {
            Refined::Touch(t) => {
                assert!(d(&law.kinematics(t)) <= 0.0);
                assert!((t - 0.03).abs() < 0.003, "{t}");
            }
            other => panic!("{other:?}"),
        }
    }

    /// The hint is probed just after itself, at fractions of the step's own length: the cut-
    /// point case moved to `[1, 1.01]` finds the overlap within 1e-10 s of a hint just before it.
    #[test]
    fn the_hint_is_probed_on_the_steps_own_scale() {
        // A hint a picosecond early (the box is 6e-11 m short there); the first probe after it,
        // `1e-9 h = 1e-11 s` on, is inside.
        let hint = 1.005 - 1e-12;
        match cut_point(1.0, Some(hint)) {
            Refined::Touch(t) => assert!(t > hint && t - hint < 1e-10, "{t}"),
            other => panic!("{other:?}"),
        }
    }
}
