//! The obstacle sensor a world states (`obstacle_*` keys of `[imperfections]`, issue #31), and
//! the premises the estimator's error bound rests on.
//!
//! With the sensor on, the controller never reads a motion law: it gets each obstacle's pose
//! measured (bounded noise), late (`obstacle_delay` samples), every `obstacle_rate` samples,
//! and only within `obstacle_range` of the body; its own estimator (`control::perceive`) turns
//! them into velocities with a stated error bound. The bound rests on the premises here: the
//! noise within its stated bound, the margin on, and a range long enough that an obstacle
//! first seen cannot already be inside the zone's reach before its row acts.

use super::motion::MotionLaw;
use super::noise_level::NoiseLevels;
use super::{ImperfectionSpec, World};
use serde::{Deserialize, Serialize};

/// How the sensor's position noise is drawn.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum NoiseKind {
    /// Uniform in a disc of radius `obstacle_position_noise` (angle: uniform in `±noise`):
    /// bounded, so the estimator's bound can hold.
    #[default]
    Disc,
    /// Gaussian, `obstacle_position_noise` the standard deviation per coordinate: unbounded,
    /// so the guarantee is void whatever bound the estimator is told.
    Gaussian,
}

impl NoiseKind {
    /// Whether this is the default, bounded disc.
    pub fn is_disc(&self) -> bool {
        *self == NoiseKind::Disc
    }
}

/// The obstacle sensor of one run (all off by default: the law's pose and velocity, exactly).
#[derive(Clone, Copy, PartialEq)]
pub struct ObstacleSensing {
    /// The sensor on even when every other key is at its default (a perfect sensor, but the
    /// controller still estimates velocities from poses).
    pub forced: bool,
    /// Radius of the position noise's disc (or the Gaussian's sigma), m.
    pub position_noise: f64,
    /// Its level over time, a factor of `position_noise` (none: 1 throughout).
    pub level: Option<NoiseLevels>,
    /// Half-width of the angle noise (or its sigma), rad.
    pub angle_noise: f64,
    /// The noise's distribution.
    pub kind: NoiseKind,
    /// The position-noise bound the estimator is told (default: the disc's radius).
    pub noise_bound: Option<f64>,
    /// The angle-noise bound the estimator is told (default: the angle noise).
    pub angle_bound: Option<f64>,
    /// A measurement reaches the controller this many samples after it was taken.
    pub delay: usize,
    /// The sensor updates every this many samples (1: every sample).
    pub rate: usize,
    /// Obstacles whose bounding ball is farther than this from the body are not seen, m.
    pub range: f64,
    /// Whether the controller grows its obstacle rows by the estimation bound.
    pub margin: bool,
}

/// As derived, with the level shown only when there is one: run ids hash this text, and a
/// sensor without a level keeps the id it had.
impl std::fmt::Debug for ObstacleSensing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut d = f.debug_struct("ObstacleSensing");
        d.field("forced", &self.forced)
            .field("position_noise", &self.position_noise);
        if let Some(l) = &self.level {
            d.field("level", l);
        }
        d.field("angle_noise", &self.angle_noise)
            .field("kind", &self.kind)
            .field("noise_bound", &self.noise_bound)
            .field("angle_bound", &self.angle_bound)
            .field("delay", &self.delay)
            .field("rate", &self.rate)
            .field("range", &self.range)
            .field("margin", &self.margin)
            .finish()
    }
}

impl Default for ObstacleSensing {
    fn default() -> Self {
        ObstacleSensing {
            forced: false,
            position_noise: 0.0,
            level: None,
            angle_noise: 0.0,
            kind: NoiseKind::Disc,
            noise_bound: None,
            angle_bound: None,
            delay: 0,
            rate: 1,
            range: f64::INFINITY,
            margin: true,
        }
    }
}

impl ObstacleSensing {
    /// Whether the sensor stands between the world and the controller at all.
    pub fn on(&self) -> bool {
        *self != ObstacleSensing::default()
    }

    /// The sensor a world file states.
    pub fn of(spec: &ImperfectionSpec) -> ObstacleSensing {
        let steps = |v: u64| usize::try_from(v).unwrap_or(usize::MAX);
        ObstacleSensing {
            forced: spec.obstacle_sensor,
            position_noise: spec.obstacle_position_noise.0,
            level: spec.obstacle_noise_level,
            angle_noise: spec.obstacle_angle_noise.0,
            kind: spec.obstacle_noise,
            noise_bound: spec.obstacle_noise_bound.map(|v| v.0),
            angle_bound: spec.obstacle_angle_bound.map(|v| v.0),
            delay: steps(spec.obstacle_delay),
            rate: steps(spec.obstacle_rate.unwrap_or(1)).max(1),
            range: spec.obstacle_range.map_or(f64::INFINITY, |v| v.0),
            margin: spec.obstacle_margin.unwrap_or(true),
        }
    }

    /// Writes this sensor into a file's `[imperfections]` (the inverse of [`Self::of`]).
    pub fn write(&self, spec: &mut ImperfectionSpec) {
        use super::values::Num;
        spec.obstacle_sensor = self.forced;
        spec.obstacle_position_noise = Num(self.position_noise);
        spec.obstacle_noise_level = self.level;
        spec.obstacle_angle_noise = Num(self.angle_noise);
        spec.obstacle_noise = self.kind;
        spec.obstacle_noise_bound = self.noise_bound.map(Num);
        spec.obstacle_angle_bound = self.angle_bound.map(Num);
        spec.obstacle_delay = self.delay as u64;
        spec.obstacle_rate = (self.rate != 1).then_some(self.rate as u64);
        spec.obstacle_range = self.range.is_finite().then_some(Num(self.range));
        spec.obstacle_margin = (!self.margin).then_some(false);
    }

    /// The position noise's radius (or sigma) for a truth taken at `t`, of a run of `horizon`.
    pub fn position_noise_at(&self, t: f64, horizon: f64) -> f64 {
        match &self.level {
            Some(l) => self.position_noise * l.at(t, horizon),
            None => self.position_noise,
        }
    }

    /// The largest position noise at any time: what the told bound must cover.
    pub fn peak_position_noise(&self) -> f64 {
        match &self.level {
            Some(l) => self.position_noise * l.peak(),
            None => self.position_noise,
        }
    }

    /// The position-noise bound the estimator works with.
    pub fn stated_noise(&self) -> f64 {
        self.noise_bound.unwrap_or(match self.kind {
            NoiseKind::Disc => self.position_noise,
            // Unstated for an unbounded draw: three sigmas of the radius, and the run is void.
            NoiseKind::Gaussian => 3.0 * std::f64::consts::SQRT_2 * self.position_noise,
        })
    }

    /// The angle-noise bound the estimator works with.
    pub fn stated_angle(&self) -> f64 {
        self.angle_bound.unwrap_or(match self.kind {
            NoiseKind::Disc => self.angle_noise,
            NoiseKind::Gaussian => 3.0 * self.angle_noise,
        })
    }

    /// The longest a measurement may be old when it is used: `delay + rate - 1` samples.
    pub fn worst_age_steps(&self) -> usize {
        self.delay.saturating_add(self.rate).saturating_sub(1)
    }
}

/// What the estimator may assume of one obstacle's motion (Assumption 2.1's bounded `b'`, and
/// a bound on `b''`): the world states it through the law's class, never its value at `t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionBounds {
    /// `sup |b'|` over the run, m/s.
    pub speed: f64,
    /// `sup |b''|`, m/s² (infinite for a waypoint law, whose velocity jumps).
    pub accel: f64,
    /// `|w|`, the obstacle's (constant) turn rate, rad/s.
    pub spin: f64,
}

/// Every obstacle's motion bounds over `[0, t_f]`, in world order.
pub fn motion_bounds(world: &World) -> Vec<MotionBounds> {
    let tf = world.horizon.0;
    world
        .obstacles
        .iter()
        .map(|o| MotionBounds {
            speed: o.motion.max_speed_over(0.0, tf),
            accel: match &o.motion {
                MotionLaw::Static { .. } | MotionLaw::Linear { .. } => 0.0,
                MotionLaw::Circular {
                    radius,
                    angular_speed,
                    ..
                } => radius.0 * angular_speed.0 * angular_speed.0,
                MotionLaw::Waypoints { .. } => f64::INFINITY,
            },
            spin: o.spin.0.abs(),
        })
        .collect()
}

/// Why the estimator's bound does not cover a run with sensor `s` on `world`, in words, one
/// line a broken premise (empty: it does; the range premise is [`range_shortfall`]'s).
pub fn broken(world: &World, s: &ObstacleSensing) -> Vec<String> {
    let mut out = Vec::new();
    if !s.on() {
        return out;
    }
    if !s.margin {
        out.push(
            "the obstacle rows were not grown by the estimation bound (`obstacle_margin = false`)"
                .to_string(),
        );
    }
    if s.kind == NoiseKind::Gaussian && (s.peak_position_noise() > 0.0 || s.angle_noise > 0.0) {
        out.push(
            "the obstacle sensor's noise is Gaussian, so no stated bound covers it".to_string(),
        );
    } else {
        if s.peak_position_noise() > s.stated_noise() {
            let peak = match s.level {
                Some(l) => format!(
                    "{} at its peak, {} x level {}",
                    s.peak_position_noise(),
                    s.position_noise,
                    l.peak()
                ),
                None => s.position_noise.to_string(),
            };
            out.push(format!(
                "the obstacle position noise ({peak}) is past the bound the estimator is told ({})",
                s.stated_noise()
            ));
        }
        if s.angle_noise > s.stated_angle() {
            out.push(format!(
                "the obstacle angle noise ({}) is past the bound the estimator is told ({})",
                s.angle_noise,
                s.stated_angle()
            ));
        }
    }
    if let Some(m) = range_shortfall(world, s) {
        out.push(m);
    }
    out
}

/// The range premise: an obstacle first seen at the range's edge must not reach the zone's
/// row before that row acts. From the last snapshot that missed it to the first sample its row
/// is used (`rate + delay` samples) the gap closes by at most `(c̄ + |b'|) (rate + delay) h`;
/// what is left must hold the zone (`r_c` on each side of the body's reference point), the
/// body's radius, the first-sight position error `ε + |b'| delay h` and the sampling growth.
/// `Some(words)` when a moving obstacle's range falls short.
pub fn range_shortfall(world: &World, s: &ObstacleSensing) -> Option<String> {
    if !s.range.is_finite() {
        return None;
    }
    let cbar = zone_speed(world);
    let sched = world.schedule();
    let h = world.dt();
    let late = (s.rate.saturating_add(s.delay)) as f64 * h;
    let mut worst: Option<(String, f64)> = None;
    for (j, (o, b)) in world.obstacles.iter().zip(motion_bounds(world)).enumerate() {
        let need = 2.0 * sched.zone_radius
            + sched.body_radius
            + (cbar + b.speed) * late
            + s.stated_noise()
            + b.speed * s.delay as f64 * h
            + (cbar + 2.0 * b.speed) * h / 2.0;
        if need > s.range && worst.as_ref().is_none_or(|(_, w)| need > *w) {
            worst = Some((o.label(j), need));
        }
    }
    worst.map(|(label, need)| {
        format!(
            "obstacle_range = {} is too short: obstacle {label} first seen at the range's edge \
             may close {need:.4} m before its row acts (2 r_c + R_a + (c̄ + |b'|)(rate + delay) h \
             + first-sight error + sampling growth, at c̄ = {cbar:.2} m/s); raise the range to \
             {need:.4} or more",
            s.range
        )
    })
}

/// The zone's speed bound `c̄`, as the pre-flight takes it: the world's `zone_speed_limit`, or
/// the nominal speed plus the fastest obstacle's.
pub fn zone_speed(world: &World) -> f64 {
    let fastest = motion_bounds(world)
        .iter()
        .map(|b| b.speed)
        .fold(0.0, f64::max);
    let c = &world.controller;
    c.zone_speed_limit
        .map(|v| v.0)
        .unwrap_or_else(|| c.nominal.as_ref().map_or(0.0, |n| n.max_speed.0) + fastest)
}
