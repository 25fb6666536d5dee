//! The `[stress]` keys as one table: each key's name, distribution, domain, plant and the
//! parameters it draws. Validation and the drawn parameters both read it, so a new key is one
//! row.

use super::{Dist, Domain, Knob, Parameter, StressSpec, axis, of};
use crate::world::World;
use crate::world::motion::MotionLaw;
use crate::world::range;
use crate::world::stress::signal::Shape;

/// How one `[stress]` key becomes drawn parameters.
#[derive(Clone, Copy)]
enum Expand {
    /// One parameter, named as the key.
    One(Knob),
    /// One per axis: `key.x`, `key.y`.
    Axes(fn(usize) -> Knob),
    /// One per moving obstacle: `key.<obstacle label>`.
    Moving(fn(usize) -> Knob),
}

/// One `[stress]` key: its name, where its distribution sits, the values it may take,
/// whether it applies to rigid plants only, and the parameters it draws.
struct Key {
    name: &'static str,
    get: fn(&StressSpec) -> Option<Dist>,
    domain: fn(&World) -> Domain,
    rigid_only: bool,
    expand: Expand,
}

/// Every `[stress]` key, in the order of the file's schema; episode draws follow it. The one
/// table both the validation ([`StressSpec::validate`]) and the parameters read. Long only as a
/// table is: one row a key (rustfmt spreads each row over lines).
fn table() -> [Key; 22] {
    use Expand::{Axes, Moving, One};
    let key = |name, get, domain, rigid_only, expand| Key {
        name,
        get,
        domain,
        rigid_only,
        expand,
    };
    [
        key(
            "mass",
            |s| s.mass,
            |_| of(range::MASS),
            true,
            One(Knob::Mass),
        ),
        key(
            "friction",
            |s| s.friction,
            |_| of(range::FRICTION),
            true,
            One(Knob::Friction),
        ),
        key(
            "damping",
            |s| s.damping,
            |_| of(range::DECAY),
            true,
            One(Knob::Damping),
        ),
        key(
            "ground_coulomb",
            |s| s.ground_coulomb,
            |_| of(range::FORCE_SIZE),
            true,
            One(Knob::GroundCoulomb),
        ),
        key(
            "ground_viscous",
            |s| s.ground_viscous,
            |_| of(range::VISCOUS),
            true,
            One(Knob::GroundViscous),
        ),
        key(
            "actuator_misalignment",
            |s| s.actuator_misalignment,
            |_| {
                let half_pi = std::f64::consts::FRAC_PI_2;
                (-half_pi, true, half_pi, true)
            },
            false,
            One(Knob::Misalignment),
        ),
        key(
            "actuator_gain",
            |s| s.actuator_gain,
            |_| of(range::SCALE),
            false,
            Axes(Knob::Gain),
        ),
        key(
            "disturbance_scale",
            |s| s.disturbance_scale,
            |_| of(range::SCALE0),
            false,
            One(Knob::DisturbanceScale),
        ),
        key(
            "sine_omega",
            |s| s.sine_omega,
            |_| of(range::DECAY),
            true,
            One(Knob::SineOmega),
        ),
        key(
            "gust_strength",
            |s| s.gust_strength,
            |_| of(range::FORCE_SIZE),
            true,
            One(Knob::GustStrength),
        ),
        key(
            "obstacle_speed",
            |s| s.obstacle_speed,
            |_| of(range::SCALE),
            false,
            Moving(Knob::ObstacleSpeed),
        ),
        key(
            "obstacle_phase",
            |s| s.obstacle_phase,
            |_| of(range::TIME),
            false,
            Moving(Knob::ObstaclePhase),
        ),
        key(
            "start_jitter",
            |s| s.start_jitter,
            |_| of(range::COORDINATE),
            false,
            Axes(Knob::Start),
        ),
        key(
            "position_noise",
            |s| s.position_noise,
            |_| of(range::SCALE0),
            false,
            One(Knob::PositionNoise),
        ),
        key(
            "velocity_noise",
            |s| s.velocity_noise,
            |_| of(range::SCALE0),
            false,
            One(Knob::VelocityNoise),
        ),
        key(
            "control_delay",
            |s| s.control_delay,
            |_| of(range::SCALE0),
            false,
            One(Knob::ControlDelay),
        ),
        key(
            "dt",
            |s| s.dt,
            |w| {
                let step = range::TABLE[range::STEP];
                (step.lo, false, step.hi.min(w.horizon.0), false)
            },
            false,
            One(Knob::Dt),
        ),
        key(
            "obstacle_position_noise",
            |s| s.obstacle_position_noise,
            |_| of(range::SCALE0),
            false,
            One(Knob::ObstaclePositionNoise),
        ),
        key(
            "obstacle_angle_noise",
            |s| s.obstacle_angle_noise,
            |_| of(range::SCALE0),
            false,
            One(Knob::ObstacleAngleNoise),
        ),
        key(
            "obstacle_delay",
            |s| s.obstacle_delay,
            |_| of(range::SCALE0),
            false,
            One(Knob::ObstacleDelay),
        ),
        key(
            "obstacle_rate",
            |s| s.obstacle_rate,
            |_| (1.0, false, 1e6, false),
            false,
            One(Knob::ObstacleRate),
        ),
        key(
            "obstacle_range",
            |s| s.obstacle_range,
            |_| of(range::LENGTH),
            false,
            One(Knob::ObstacleRange),
        ),
    ]
}

impl StressSpec {
    /// `(key, distribution, domain, rigid only)` for every key, in the order of [`table`].
    pub(super) fn keys(&self, world: &World) -> Vec<(&'static str, Option<Dist>, Domain, bool)> {
        table()
            .iter()
            .map(|k| (k.name, (k.get)(self), (k.domain)(world), k.rigid_only))
            .collect()
    }

    /// The drawn parameters, in a fixed order (episode draws follow it).
    pub fn parameters(&self, world: &World) -> Vec<Parameter> {
        let moving: Vec<(usize, String)> = world
            .obstacles
            .iter()
            .enumerate()
            .filter(|(_, o)| !matches!(o.motion, MotionLaw::Static { .. }))
            .map(|(j, o)| (j, o.label(j)))
            .collect();
        let mut out = Vec::new();
        for k in table() {
            let Some(dist) = (k.get)(self) else { continue };
            let mut push = |name: String, knob| out.push(Parameter { name, knob, dist });
            match k.expand {
                Expand::One(knob) => push(k.name.into(), knob),
                Expand::Axes(knob) => {
                    for i in 0..2 {
                        push(format!("{}.{}", k.name, axis(i)), knob(i));
                    }
                }
                Expand::Moving(knob) => {
                    for (j, label) in &moving {
                        push(format!("{}.{label}", k.name), knob(*j));
                    }
                }
            }
        }
        // The signal inputs after every scalar key: a world without them draws as before.
        if let Some(g) = &self.gust {
            out.extend(g.parameters("gust", Knob::Gust));
        }
        if let Some(p) = &self.obstacle_pace {
            for (j, o) in world.obstacles.iter().enumerate() {
                if matches!(o.motion, MotionLaw::Linear { .. }) {
                    let prefix = format!("obstacle_pace.{}", o.label(j));
                    out.extend(p.parameters(&prefix, |i| Knob::Pace(j, i)));
                }
            }
        }
        if let Some(h) = &self.obstacle_heading {
            for (j, o) in world.obstacles.iter().enumerate() {
                if matches!(o.motion, MotionLaw::Linear { .. }) {
                    let prefix = format!("obstacle_heading.{}", o.label(j));
                    out.extend(h.parameters(&prefix, |i| Knob::Heading(j, i)));
                }
            }
        }
        if let Some(l) = &self.obstacle_noise_level {
            let (of, linear) = (l.points, l.signal == Shape::PiecewiseLinear);
            out.extend(
                l.parameters("obstacle_noise_level", |point| Knob::NoiseLevel {
                    point,
                    of,
                    linear,
                }),
            );
        }
        out
    }
}
