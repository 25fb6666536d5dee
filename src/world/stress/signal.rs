//! Signal-valued `[stress]` inputs (the way Breach parameterises input signals): a signal over
//! `[0, horizon]` with `points` control points, each drawn (or searched) in `range` as one
//! coordinate of the unit cube, so random search, CEM and CMA-ES search them like scalars.
//!
//! ```toml
//! [stress]
//! gust = { signal = "piecewise_constant", points = 6, range = [0.0, 3.0], direction = [0.0, 1.0] }
//! obstacle_pace = { signal = "piecewise_constant", points = 4, range = [0.5, 2.0] }
//! ```
//!
//! - `piecewise_constant`: `K` equal segments of the horizon, value `v_i` on `[i h, (i+1) h)`,
//!   `h = horizon / K`, the last held after.
//! - `piecewise_linear`: `K >= 2` points at `t_i = i h`, `h = horizon / (K - 1)`, linear in
//!   between, held outside `[0, horizon]`.
//!
//! `gust` is a force (rigid, N) or a velocity (ODE, m/s) along `direction` (default `[1, 0]`),
//! added to the plant's field `F(x1, x2, t)` or `w`. It is written into the sampled world as an
//! expression, so the world file a replay writes reproduces the run on its own.
//! `obstacle_pace` scales each linearly moving obstacle's speed over time (piecewise constant
//! only: a piecewise-linear pace would curve its path between waypoints); the sampled world
//! holds the obstacle as the waypoints it then passes, exactly. `obstacle_heading` turns each
//! linearly moving obstacle's velocity by `theta(t)` rad (piecewise constant only, for the
//! same reason; refused on a world with no linear obstacle, whose motions have no heading of
//! their own to turn), with its pace if it has one, as the waypoints at either's segment ends.

use super::{Dist, Knob, Parameter};
use crate::world::expr::Expr;
use crate::world::motion::{MotionLaw, Waypoint};
use crate::world::noise_level::{MAX_LEVELS, NoiseLevels};
use crate::world::values::Num;
use crate::world::{PlantSpec, World};
use serde::{Deserialize, Serialize};

/// The most control points a signal may have.
pub const MAX_POINTS: usize = 64;

/// How a signal runs between its control points.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Shape {
    /// Held on each of `K` equal segments.
    PiecewiseConstant,
    /// Linear between `K` equally spaced points.
    PiecewiseLinear,
}

/// One signal-valued input.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SignalSpec {
    /// Its shape.
    pub signal: Shape,
    /// Control points `K`, `1..=64` (`2..` for `piecewise_linear`).
    pub points: usize,
    /// Where each control point lies, `[lo, hi]`.
    pub range: [f64; 2],
    /// The force's direction (gust only; default `[1, 0]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<[f64; 2]>,
}

impl SignalSpec {
    /// Refuses a signal that cannot be drawn, in words (the `key` names it).
    pub fn check(&self, key: &str) -> Result<(), String> {
        let [lo, hi] = self.range;
        let least = match self.signal {
            Shape::PiecewiseConstant => 1,
            Shape::PiecewiseLinear => 2,
        };
        if !(least..=MAX_POINTS).contains(&self.points) {
            return Err(format!(
                "stress.{key}: `points = {}` is outside {least}..={MAX_POINTS} (a {} signal \
                 needs at least {least} control point{})",
                self.points,
                self.shape_name(),
                if least == 1 { "" } else { "s" }
            ));
        }
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(format!(
                "stress.{key}: `range = [{lo}, {hi}]` must be finite with lo <= hi"
            ));
        }
        if let Some([dx, dy]) = self.direction
            && !(dx.is_finite() && dy.is_finite())
        {
            return Err(format!("stress.{key}: `direction` must be finite"));
        }
        Ok(())
    }

    fn shape_name(&self) -> &'static str {
        match self.signal {
            Shape::PiecewiseConstant => "piecewise_constant",
            Shape::PiecewiseLinear => "piecewise_linear",
        }
    }

    /// The distribution of each control point (uniform on its range).
    pub fn dist(&self) -> Dist {
        Dist::Uniform(self.range[0], self.range[1])
    }

    /// The drawn parameters `prefix.0 .. prefix.(K-1)`.
    pub fn parameters(&self, prefix: &str, knob: impl Fn(usize) -> Knob) -> Vec<Parameter> {
        (0..self.points)
            .map(|i| Parameter {
                name: format!("{prefix}.{i}"),
                knob: knob(i),
                dist: self.dist(),
            })
            .collect()
    }
}

/// A signal with its control values, over `[0, span]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Signal {
    /// Its shape.
    pub shape: Shape,
    /// The control values `v_0 .. v_(K-1)` (never empty).
    pub values: Vec<f64>,
    /// The horizon it spans.
    pub span: f64,
}

impl Signal {
    /// The spacing `h` of its segments or points.
    fn step(&self) -> f64 {
        let k = self.values.len();
        match self.shape {
            Shape::PiecewiseConstant => self.span / k as f64,
            Shape::PiecewiseLinear => self.span / (k.max(2) - 1) as f64,
        }
    }

    /// Its value at time `t`.
    pub fn at(&self, t: f64) -> f64 {
        value_at(self.shape, &self.values, self.span, t)
    }

    /// The signal as an expression in `t` (what the plant evaluates and a world file holds):
    /// a sum of indicator (constant) or hat (linear) terms, exact at the control points.
    pub fn expr(&self) -> Result<Expr, String> {
        let (h, k) = (self.step(), self.values.len());
        let term = |i: usize, v: f64| match self.shape {
            Shape::PiecewiseConstant => format!(
                "({v:?})*max(0, 1 - abs(min(max(floor(t/({h:?})), 0), {}) - {i}))",
                k - 1
            ),
            Shape::PiecewiseLinear => format!(
                "({v:?})*max(0, 1 - abs(min(max(t, 0), {:?})/({h:?}) - {i}))",
                self.span
            ),
        };
        let text = match (self.shape, k) {
            (Shape::PiecewiseLinear, 1) => format!("{:?}", self.values[0]),
            _ => (0..k)
                .map(|i| term(i, self.values[i]))
                .collect::<Vec<_>>()
                .join(" + "),
        };
        Expr::parse(&text)
    }
}

/// The value at time `t` of a signal of `shape` with control values `v` (never empty) over
/// `[0, span]`: what [`Signal::at`] and the sensor's noise level (`world::noise_level`) read.
pub fn value_at(shape: Shape, v: &[f64], span: f64, t: f64) -> f64 {
    let k = v.len();
    match shape {
        Shape::PiecewiseConstant => {
            let h = span / k as f64;
            let i = (t / h).floor().clamp(0.0, (k - 1) as f64) as usize;
            v[i]
        }
        Shape::PiecewiseLinear if k == 1 => v[0],
        Shape::PiecewiseLinear => {
            let h = span / (k - 1) as f64;
            let s = t.clamp(0.0, span) / h;
            let i = (s.floor() as usize).min(k - 2);
            let f = s - i as f64;
            v[i] + f * (v[i + 1] - v[i])
        }
    }
}

/// The control values of the parameters whose knob `pick` maps to a point, in point order.
fn points_of(
    params: &[Parameter],
    values: &[f64],
    k: usize,
    pick: impl Fn(Knob) -> Option<usize>,
) -> Option<Vec<f64>> {
    let mut out = vec![None; k];
    for (p, &v) in params.iter().zip(values) {
        if let Some(i) = pick(p.knob)
            && i < k
        {
            out[i] = Some(v);
        }
    }
    out.into_iter().collect()
}

/// The obstacles' signal inputs: pace and heading.
#[derive(Clone, Copy, Debug, Default)]
pub struct Obstacles<'a> {
    /// `obstacle_pace`.
    pub pace: Option<&'a SignalSpec>,
    /// `obstacle_heading`.
    pub heading: Option<&'a SignalSpec>,
}

/// Refuses an `obstacle_heading` that cannot be drawn or has nothing to turn, in words.
pub fn check_heading(h: &SignalSpec, world: &World) -> Result<(), String> {
    h.check("obstacle_heading")?;
    let err = |m: &str| Err(format!("stress.obstacle_heading: {m}"));
    if h.signal != Shape::PiecewiseConstant {
        return err(
            "takes `signal = \"piecewise_constant\"` only (a turning heading would curve the \
             obstacle's path between waypoints)",
        );
    }
    if h.direction.is_some() {
        return err("has no `direction` (it turns each obstacle's own velocity)");
    }
    let linear = world
        .obstacles
        .iter()
        .any(|o| matches!(o.motion, MotionLaw::Linear { .. }));
    if !linear {
        return err(
            "a heading is a turn of a linearly moving obstacle's velocity, and the world has \
             none (a static obstacle has no heading; a circling, rotating or waypoint \
             obstacle's direction is its law's own)",
        );
    }
    Ok(())
}

/// Refuses an `obstacle_noise_level` that cannot be drawn or has no noise to scale, in words
/// (`drawn`: the campaign draws `obstacle_position_noise` itself).
pub fn check_noise_level(l: &SignalSpec, world: &World, drawn: bool) -> Result<(), String> {
    l.check("obstacle_noise_level")?;
    let err = |m: String| Err(format!("stress.obstacle_noise_level: {m}"));
    if l.points > MAX_LEVELS {
        return err(format!(
            "`points = {}` is past {MAX_LEVELS}, the most a sensor's level holds",
            l.points
        ));
    }
    if l.direction.is_some() {
        return err("has no `direction` (it scales the sensor's position noise)".into());
    }
    if l.range[0] < 0.0 {
        return err("a level is a factor of the position noise, at least 0".into());
    }
    let stated = world
        .imperfections
        .is_some_and(|i| i.obstacle_position_noise.0 > 0.0);
    if !(stated || drawn) {
        return err(
            "scales the obstacle sensor's position noise, and the world has none: state              `[imperfections] obstacle_position_noise` or draw `obstacle_position_noise`"
                .into(),
        );
    }
    Ok(())
}

/// The noise level a draw holds: the `NoiseLevel` points of `params` at `values`, or `None`
/// without them.
pub fn noise_level(params: &[Parameter], values: &[f64]) -> Option<NoiseLevels> {
    let (of, linear) = params.iter().find_map(|p| match p.knob {
        Knob::NoiseLevel { of, linear, .. } => Some((of, linear)),
        _ => None,
    })?;
    let v = points_of(params, values, of, |k| match k {
        Knob::NoiseLevel { point, .. } => Some(point),
        _ => None,
    })?;
    let shape = if linear {
        Shape::PiecewiseLinear
    } else {
        Shape::PiecewiseConstant
    };
    // A drawn value lies in the checked range, so this holds; a level refused is none.
    NoiseLevels::new(shape, &v).ok()
}

/// Applies `spec`'s signal inputs at `values` to the sampled world `w` (after its scalar
/// draws): the gust into the plant's field or `w`, each obstacle's pace and heading into
/// waypoints.
pub fn apply(
    w: &mut World,
    gust: Option<&SignalSpec>,
    obstacles: Obstacles<'_>,
    params: &[Parameter],
    values: &[f64],
) {
    let span = w.horizon.0;
    if let Some(g) = gust
        && let Some(v) = points_of(params, values, g.points, |k| match k {
            Knob::Gust(i) => Some(i),
            _ => None,
        })
    {
        let signal = Signal {
            shape: g.signal,
            values: v,
            span,
        };
        if let Ok(e) = signal.expr() {
            add_gust(&mut w.plant, &e, g.direction.unwrap_or([1.0, 0.0]));
        }
    }
    for j in 0..w.obstacles.len() {
        let of = |spec: Option<&SignalSpec>, pick: fn(Knob) -> Option<(usize, usize)>| {
            let s = spec?;
            let v = points_of(params, values, s.points, |k| match pick(k) {
                Some((o, i)) if o == j => Some(i),
                _ => None,
            })?;
            Some(Signal {
                shape: s.signal,
                values: v,
                span,
            })
        };
        let pace = of(obstacles.pace, |k| match k {
            Knob::Pace(o, i) => Some((o, i)),
            _ => None,
        });
        let heading = of(obstacles.heading, |k| match k {
            Knob::Heading(o, i) => Some((o, i)),
            _ => None,
        });
        match (pace, heading) {
            (Some(p), None) => repace(&mut w.obstacles[j].motion, &p),
            (p, Some(h)) => steer(&mut w.obstacles[j].motion, p.as_ref(), &h),
            (None, None) => {}
        }
    }
}

/// A linear law `b(t) = b0 + v t` at pace `s(t)` (1 without a pace) along `v` turned by
/// `theta(t)` (both piecewise constant): the waypoints at every segment end of either, and
/// one segment past the horizon, so that its last velocity holds to the end. Between two
/// waypoints the velocity is `s R(theta) v`, so the path is exact.
fn steer(motion: &mut MotionLaw, pace: Option<&Signal>, heading: &Signal) {
    let MotionLaw::Linear { start, velocity } = motion else {
        return;
    };
    let span = heading.span;
    let mut times: Vec<f64> = ends(heading)
        .chain(pace.into_iter().flat_map(ends))
        .collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    let last = times.last().copied().unwrap_or(span);
    times.push(last + span / heading.values.len() as f64);
    let (vx, vy) = (velocity[0].0, velocity[1].0);
    let mut at = (0.0, start[0].0, start[1].0);
    let mut points = vec![waypoint(at)];
    for &t in &times {
        // The velocity on (at.0, t): read in the segment's middle.
        let mid = 0.5 * (at.0 + t);
        let s = pace.map_or(1.0, |p| p.at(mid));
        let (sin, cos) = heading.at(mid).sin_cos();
        let d = t - at.0;
        at = (
            t,
            at.1 + s * d * (cos * vx - sin * vy),
            at.2 + s * d * (sin * vx + cos * vy),
        );
        points.push(waypoint(at));
    }
    *motion = MotionLaw::Waypoints { points };
}

/// The ends of a piecewise-constant signal's segments.
fn ends(s: &Signal) -> impl Iterator<Item = f64> + '_ {
    let k = s.values.len();
    (1..=k).map(move |i| i as f64 * s.span / k as f64)
}

fn waypoint((t, x, y): (f64, f64, f64)) -> Waypoint {
    Waypoint {
        t: Num(t),
        position: [Num(x), Num(y)],
    }
}

/// Adds `d e(t)` to the plant's field (rigid) or `w` (ODE), axis by axis.
fn add_gust(plant: &mut PlantSpec, e: &Expr, d: [f64; 2]) {
    let slot = match plant {
        PlantSpec::Rigid(r) => &mut r.disturbance.field,
        PlantSpec::Ode(o) => &mut o.w,
    };
    let old = slot.take();
    let axis = |i: usize| match &old {
        Some(f) if d[i] == 0.0 => f[i].clone(),
        Some(f) => Expr::combination(&[(1.0, &f[i]), (d[i], e)]),
        None => e.scaled(d[i]),
    };
    *slot = Some([axis(0), axis(1)]);
}

/// A linear law `b(t) = b0 + v t` run at pace `s(t)` (piecewise constant): `b0 + v tau(t)`,
/// `tau = integral of s`, exactly the waypoints at the segment ends (and one segment past
/// the horizon, so that its velocity holds to the end).
fn repace(motion: &mut MotionLaw, s: &Signal) {
    let MotionLaw::Linear { start, velocity } = motion else {
        return;
    };
    let k = s.values.len();
    let h = s.span / k as f64;
    let mut tau = 0.0;
    let mut points = Vec::with_capacity(k + 2);
    for i in 0..=k + 1 {
        let t = i as f64 * h;
        points.push(Waypoint {
            t: Num(t),
            position: [
                Num(start[0].0 + velocity[0].0 * tau),
                Num(start[1].0 + velocity[1].0 * tau),
            ],
        });
        tau += s.values[i.min(k - 1)] * h;
    }
    *motion = MotionLaw::Waypoints { points };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn piecewise_values_at_given_times() {
        let pc = Signal {
            shape: Shape::PiecewiseConstant,
            values: vec![1.0, -2.0, 3.0, 0.5],
            span: 4.0,
        };
        let pl = Signal {
            shape: Shape::PiecewiseLinear,
            ..pc.clone()
        };
        // pc: segments of 1 s; pl: points at 0, 4/3, 8/3, 4.
        for (t, want) in [
            (0.0, 1.0),
            (0.5, 1.0),
            (1.5, -2.0),
            (2.99, 3.0),
            (3.5, 0.5),
            (9.0, 0.5),
            (-1.0, 1.0),
        ] {
            assert_eq!(pc.at(t), want, "pc at {t}");
            let e = pc.expr().expect("parses").eval(t, 0.0, 0.0);
            assert_eq!(e, want, "pc expr at {t}");
        }
        let h = 4.0 / 3.0;
        for (t, want) in [
            (0.0, 1.0),
            (h / 2.0, -0.5),
            (h, -2.0),
            (2.0 * h, 3.0),
            (2.5 * h, 1.75),
            (4.0, 0.5),
            (7.0, 0.5),
        ] {
            assert!((pl.at(t) - want).abs() < 1e-12, "pl at {t}: {}", pl.at(t));
            let e = pl.expr().expect("parses").eval(t, 0.0, 0.0);
            assert!((e - want).abs() < 1e-12, "pl expr at {t}: {e}");
        }
    }

    #[test]
    fn bad_signals_are_refused_in_words() {
        let s = |signal, points, range| SignalSpec {
            signal,
            points,
            range,
            direction: None,
        };
        let e = s(Shape::PiecewiseConstant, 0, [0.0, 1.0])
            .check("gust")
            .unwrap_err();
        assert!(e.contains("points = 0") && e.contains("1..=64"), "{e}");
        let e = s(Shape::PiecewiseLinear, 1, [0.0, 1.0])
            .check("gust")
            .unwrap_err();
        assert!(e.contains("at least 2"), "{e}");
        let e = s(Shape::PiecewiseConstant, 3, [2.0, 1.0])
            .check("gust")
            .unwrap_err();
        assert!(e.contains("lo <= hi"), "{e}");
        assert!(
            s(Shape::PiecewiseLinear, 3, [0.0, 1.0])
                .check("gust")
                .is_ok()
        );
    }

    #[test]
    fn heading_and_pace_become_exact_waypoints() {
        let linear = || MotionLaw::Linear {
            start: [Num(0.0), Num(0.0)],
            velocity: [Num(1.0), Num(0.0)],
        };
        let heading = Signal {
            shape: Shape::PiecewiseConstant,
            values: vec![0.0, std::f64::consts::FRAC_PI_2],
            span: 2.0,
        };
        let pace = Signal {
            values: vec![1.0, 2.0, 1.0, 3.0],
            ..heading.clone()
        };
        let mut m = linear();
        steer(&mut m, None, &heading);
        let MotionLaw::Waypoints { points } = m else {
            panic!("waypoints")
        };
        // East for 1 s, then north (and held past the horizon).
        let want = [
            (0.0, 0.0, 0.0),
            (1.0, 1.0, 0.0),
            (2.0, 1.0, 1.0),
            (3.0, 1.0, 2.0),
        ];
        assert_eq!(points.len(), want.len());
        for (p, (t, x, y)) in points.iter().zip(want) {
            assert_eq!(p.t.0, t);
            assert!((p.position[0].0 - x).abs() < 1e-12 && (p.position[1].0 - y).abs() < 1e-12);
        }
        // With a pace on 0.5 s segments: breaks at both signals' segment ends.
        let mut m = linear();
        steer(&mut m, Some(&pace), &heading);
        let MotionLaw::Waypoints { points } = m else {
            panic!("waypoints")
        };
        let ys: Vec<f64> = points.iter().map(|p| p.position[1].0).collect();
        let xs: Vec<f64> = points.iter().map(|p| p.position[0].0).collect();
        let times: Vec<f64> = points.iter().map(|p| p.t.0).collect();
        assert_eq!(times, vec![0.0, 0.5, 1.0, 1.5, 2.0, 3.0]);
        for (got, want) in xs.iter().zip([0.0, 0.5, 1.5, 1.5, 1.5, 1.5]) {
            assert!((got - want).abs() < 1e-12, "{xs:?}");
        }
        for (got, want) in ys.iter().zip([0.0, 0.0, 0.0, 0.5, 2.0, 5.0]) {
            assert!((got - want).abs() < 1e-12, "{ys:?}");
        }
    }

    #[test]
    fn pace_becomes_exact_waypoints() {
        let mut m = MotionLaw::Linear {
            start: [Num(0.0), Num(-4.0)],
            velocity: [Num(0.0), Num(1.0)],
        };
        let s = Signal {
            shape: Shape::PiecewiseConstant,
            values: vec![1.0, 2.0],
            span: 4.0,
        };
        repace(&mut m, &s);
        let MotionLaw::Waypoints { points } = m else {
            panic!("waypoints")
        };
        let ys: Vec<f64> = points.iter().map(|p| p.position[1].0).collect();
        assert_eq!(ys, vec![-4.0, -2.0, 2.0, 6.0]);
    }
}
