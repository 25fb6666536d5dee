//! The `[stress]` table: the ranges a randomized campaign draws from (issue "Stress campaigns").
//!
//! Every key names one thing the controller does not know, with a [`Dist`]: a plain number
//! (fixed), `[lo, hi]` (uniform), `{ log_uniform = [lo, hi] }` or `{ normal = [mean, sd] }`
//! (cut at three standard deviations). A key that acts per axis or per moving obstacle is
//! drawn independently for each; [`StressSpec::parameters`] lists the drawn parameters by
//! name (`actuator_gain.x`, `obstacle_phase.moving`, ...), in a fixed order.
//!
//! ```toml
//! [stress]
//! name = "gusts against the force limit"
//! runs = 200
//! mass = [0.8, 2.0]                 # kg (rigid)
//! gust_strength = [0.0, 12.0]       # N (rigid, needs [plant.disturbance.gusts])
//! actuator_misalignment = [-0.3, 0.3]
//! obstacle_phase = [-1.0, 1.0]      # s
//! control_delay = [0, 2]            # whole steps
//! pin = { "mass" = 1.7 }            # overrides a drawn value (a replayed worst case)
//! ```

mod dist;
mod keys;
pub mod signal;

pub use dist::{Dist, NORMAL_CUT};
pub use signal::{Shape, Signal, SignalSpec};

use super::motion::MotionLaw;
use super::range::{self, show};
use super::{PlantSpec, World};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
/// A campaign's ranges. Every key is optional; what is absent keeps the world's value.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StressSpec {
    /// The campaign's name (default: the world's), so a result says what it covered.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// What it stresses, in words.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// Default `--runs`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub runs: Option<u64>,
    /// Body mass, kg (rigid).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<Dist>,
    /// Material friction against obstacles and debris (rigid).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<Dist>,
    /// Linear damping, 1/s (rigid).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<Dist>,
    /// Coulomb ground friction, N (rigid).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ground_coulomb: Option<Dist>,
    /// Viscous ground friction, N s/m (rigid).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ground_viscous: Option<Dist>,
    /// Actuator misalignment `theta`, rad: the input matrix becomes `R(theta) B` (`|theta| < pi/2`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuator_misalignment: Option<Dist>,
    /// Actuator gain scale per input axis (`.x`, `.y`): `B diag(sx, sy)`. Also `g` of an ODE.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuator_gain: Option<Dist>,
    /// Scales the disturbance: constant, sine amplitude and field (rigid), or `w` (ODE).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub disturbance_scale: Option<Dist>,
    /// The sine disturbance's angular frequency, rad/s (rigid, needs a `sine`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sine_omega: Option<Dist>,
    /// The largest gust, N (rigid, needs `gusts`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gust_strength: Option<Dist>,
    /// Speed scale of each moving obstacle (`.name`): velocities, turn rates, waypoint pace.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_speed: Option<Dist>,
    /// Phase of each moving obstacle, seconds: it starts where it would be at `t = phase`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_phase: Option<Dist>,
    /// Offset of the start point per axis (`.x`, `.y`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_jitter: Option<Dist>,
    /// Standard deviation of the measured position's noise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position_noise: Option<Dist>,
    /// Standard deviation of the measured velocity's noise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_noise: Option<Dist>,
    /// Control delay in whole steps: a whole number or `[lo, hi]` of whole numbers.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub control_delay: Option<Dist>,
    /// The physics (or integration) step, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt: Option<Dist>,
    /// The obstacle sensor's position-noise bound (disc radius), m (issue #31).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_position_noise: Option<Dist>,
    /// The obstacle sensor's angle-noise bound, rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_angle_noise: Option<Dist>,
    /// The obstacle sensor's delay in whole samples.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_delay: Option<Dist>,
    /// The obstacle sensor's update period in whole samples (at least 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_rate: Option<Dist>,
    /// The obstacle sensor's detection range, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_range: Option<Dist>,
    /// A gust over time: a force (rigid) or velocity (ODE) along `direction`, one drawn
    /// value per control point (`gust.0`, `gust.1`, ...; see [`signal`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gust: Option<SignalSpec>,
    /// Each linearly moving obstacle's speed scale over time, piecewise constant
    /// (`obstacle_pace.<label>.0`, ...).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_pace: Option<SignalSpec>,
    /// Each linearly moving obstacle's heading over time: a turn of its velocity, rad
    /// (counter-clockwise), piecewise constant (`obstacle_heading.<label>.0`, ...).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_heading: Option<SignalSpec>,
    /// The obstacle sensor's noise level over time, a factor of its position noise
    /// (`obstacle_noise_level.0`, ...; `world::noise_level`), drawn per body in a fleet.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_noise_level: Option<SignalSpec>,
    /// Drawn parameters held at a value, by name (how a found worst case is replayed).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub pin: BTreeMap<String, f64>,
}

/// What a drawn parameter changes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Knob {
    /// Body mass.
    Mass,
    /// Body friction coefficient.
    Friction,
    /// Linear damping.
    Damping,
    /// Ground Coulomb friction.
    GroundCoulomb,
    /// Ground viscous friction.
    GroundViscous,
    /// Actuator misalignment angle.
    Misalignment,
    /// Gain scale of input axis 0 or 1.
    Gain(usize),
    /// Disturbance scale.
    DisturbanceScale,
    /// Sine disturbance frequency.
    SineOmega,
    /// Gust strength.
    GustStrength,
    /// Speed scale of obstacle `j`.
    ObstacleSpeed(usize),
    /// Phase of obstacle `j`.
    ObstaclePhase(usize),
    /// Start offset on axis 0 or 1.
    Start(usize),
    /// Position sensing noise.
    PositionNoise,
    /// Velocity sensing noise.
    VelocityNoise,
    /// Actuation delay, in steps.
    ControlDelay,
    /// Step `dt`.
    Dt,
    /// The obstacle sensor's position noise.
    ObstaclePositionNoise,
    /// The obstacle sensor's angle noise.
    ObstacleAngleNoise,
    /// The obstacle sensor's delay, in samples.
    ObstacleDelay,
    /// The obstacle sensor's update period, in samples.
    ObstacleRate,
    /// The obstacle sensor's range.
    ObstacleRange,
    /// Control point `i` of the gust signal.
    Gust(usize),
    /// Control point `i` of obstacle `j`'s pace signal: `Pace(j, i)`.
    Pace(usize, usize),
    /// Control point `i` of obstacle `j`'s heading signal: `Heading(j, i)`.
    Heading(usize, usize),
    /// Control point `point` of the `of` points of the sensor's noise level, `linear` when
    /// piecewise linear (the shape travels with the draw: a fleet body's world holds no
    /// `[stress]` to read it from).
    NoiseLevel {
        /// Which control point.
        point: usize,
        /// How many there are.
        of: usize,
        /// Piecewise linear (else constant).
        linear: bool,
    },
}

impl Knob {
    /// Whether the knob takes whole steps (`[lo, hi]` gives each of `lo..=hi` alike).
    pub fn whole(self) -> bool {
        matches!(
            self,
            Knob::ControlDelay | Knob::ObstacleDelay | Knob::ObstacleRate
        )
    }
}

/// The `[stress]` keys that take whole steps.
fn whole_key(key: &str) -> bool {
    matches!(key, "control_delay" | "obstacle_delay" | "obstacle_rate")
}

/// The `obstacle_*` keys of the obstacle sensor: they need no moving obstacle.
fn sensor_key(key: &str) -> bool {
    matches!(
        key,
        "obstacle_position_noise"
            | "obstacle_angle_noise"
            | "obstacle_delay"
            | "obstacle_rate"
            | "obstacle_range"
    )
}

/// One drawn parameter: its name in results, what it changes, and its distribution.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// `mass`, `actuator_gain.x`, `obstacle_phase.moving`, ...
    pub name: String,
    /// What it changes.
    pub knob: Knob,
    /// Where it is drawn from.
    pub dist: Dist,
}

/// Which values a key may take at all: `(lowest, strict, highest, strict)`.
type Domain = (f64, bool, f64, bool);
const ANY: Domain = (f64::NEG_INFINITY, false, f64::INFINITY, false);

/// The domain of a quantity of [`range::TABLE`]: a drawn value is a value the file could hold.
fn of(q: usize) -> Domain {
    let r = range::TABLE[q];
    (r.lo, false, r.hi, false)
}

fn in_domain(v: f64, (lo, lo_strict, hi, hi_strict): Domain) -> bool {
    let above = if lo_strict { v > lo } else { v >= lo };
    let below = if hi_strict { v < hi } else { v <= hi };
    v.is_finite() && above && below
}

fn axis(i: usize) -> &'static str {
    ["x", "y"][i]
}

impl StressSpec {
    /// Cross-field rules: each range inside its key's domain, keys that fit the plant, pins
    /// that name a drawn parameter. An error is `(key, message)`: the `[stress]` key to point at.
    pub fn validate(&self, world: &World) -> Result<(), (String, String)> {
        let rigid = match &world.plant {
            PlantSpec::Rigid(r) => Some(r),
            PlantSpec::Ode(_) => None,
        };
        if self.runs == Some(0) {
            return Err(("runs".into(), "`stress.runs` must be at least 1".into()));
        }
        for (key, dist, domain, rigid_only) in self.keys(world) {
            let Some(dist) = dist else { continue };
            let err = |m: String| Err((key.to_string(), format!("stress.{key}: {m}")));
            if rigid_only && rigid.is_none() {
                return err("applies to `rigid` plants only".into());
            }
            let (lo, hi) = dist.support();
            if !in_domain(lo, domain) || !in_domain(hi, domain) {
                let (a, sa, b, sb) = domain;
                let (lo, hi, a, b) = (show(lo), show(hi), show(a), show(b));
                return err(format!(
                    "the range reaches [{lo}, {hi}], outside the allowed {}{a}, {b}{}",
                    if sa { "(" } else { "[" },
                    if sb { ")" } else { "]" }
                ));
            }
            if whole_key(key) {
                let whole = |v: f64| v.fract() == 0.0;
                match dist {
                    Dist::Fixed(v) | Dist::Uniform(v, _) if !whole(v) => {
                        return err("takes whole steps".into());
                    }
                    Dist::Uniform(_, v) if !whole(v) => return err("takes whole steps".into()),
                    Dist::LogUniform(..) | Dist::Normal(..) => {
                        return err("takes whole steps: a number or `[lo, hi]`".into());
                    }
                    _ => {}
                }
            }
            let sine = rigid.is_some_and(|r| r.disturbance.sine.is_some());
            let gusts = rigid.is_some_and(|r| r.disturbance.gusts.is_some());
            if key == "sine_omega" && !sine {
                return err("the world has no `[plant.disturbance.sine]` to vary".into());
            }
            if key == "gust_strength" && !gusts {
                return err(
                    "the world has no `[plant.disturbance.gusts]` (rate and duration) to vary"
                        .into(),
                );
            }
            let moving = world
                .obstacles
                .iter()
                .any(|o| !matches!(o.motion, MotionLaw::Static { .. }));
            if key.starts_with("obstacle_") && !sensor_key(key) && !moving {
                return err("the world has no moving obstacle".into());
            }
        }
        self.validate_signals(world)?;
        self.validate_pins(world)
    }

    /// The signal inputs: well formed, and something in the world to act on.
    fn validate_signals(&self, world: &World) -> Result<(), (String, String)> {
        if let Some(g) = &self.gust {
            g.check("gust").map_err(|m| ("gust".to_string(), m))?;
        }
        if let Some(h) = &self.obstacle_heading {
            signal::check_heading(h, world).map_err(|m| ("obstacle_heading".to_string(), m))?;
        }
        if let Some(l) = &self.obstacle_noise_level {
            let drawn = self.obstacle_position_noise.is_some();
            signal::check_noise_level(l, world, drawn)
                .map_err(|m| ("obstacle_noise_level".to_string(), m))?;
        }
        if let Some(p) = &self.obstacle_pace {
            let err = |m: &str| {
                Err((
                    "obstacle_pace".to_string(),
                    format!("stress.obstacle_pace: {m}"),
                ))
            };
            p.check("obstacle_pace")
                .map_err(|m| ("obstacle_pace".to_string(), m))?;
            if p.signal != Shape::PiecewiseConstant {
                return err(
                    "takes `signal = \"piecewise_constant\"` only (a piecewise-linear pace would curve the obstacle's path between waypoints)",
                );
            }
            if p.direction.is_some() {
                return err("has no `direction` (it scales each obstacle's own velocity)");
            }
            if p.range[0] < 0.0 {
                return err("a pace is a speed scale, at least 0");
            }
            let linear = world
                .obstacles
                .iter()
                .any(|o| matches!(o.motion, MotionLaw::Linear { .. }));
            if !linear {
                return err("the world has no linearly moving obstacle to pace");
            }
        }
        Ok(())
    }

    /// Every `stress.pin` names a drawn parameter and holds a value its key can take.
    fn validate_pins(&self, world: &World) -> Result<(), (String, String)> {
        let params = self.parameters(world);
        for (name, &v) in &self.pin {
            let Some(p) = params.iter().find(|p| &p.name == name) else {
                return Err(unknown_pin(name, &params));
            };
            let key = name.split('.').next().unwrap_or(name);
            let domain = self
                .keys(world)
                .into_iter()
                .find(|k| k.0 == key)
                .map_or(ANY, |k| k.2);
            if !in_domain(v, domain) || (whole_key(key) && v.fract() != 0.0) {
                return Err((
                    "pin".into(),
                    format!(
                        "stress.pin: `{}` = {v} is not a value that key can take",
                        p.name
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// The refusal of a `stress.pin` that names no drawn parameter, with the ones drawn.
pub(crate) fn unknown_pin(name: &str, params: &[Parameter]) -> (String, String) {
    let names: Vec<&str> = params.iter().map(|p| p.name.as_str()).collect();
    (
        "pin".into(),
        format!(
            "stress.pin: `{name}` is not a drawn parameter of this campaign (drawn: {})",
            names.join(", ")
        ),
    )
}
