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

use super::motion::MotionLaw;
use super::{PlantSpec, World};
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::ser::{SerializeMap, Serializer};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// How far a normal distribution reaches, in standard deviations (it is cut there).
pub const NORMAL_CUT: f64 = 3.0;

/// One parameter's distribution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Dist {
    /// Always this value (`mass = 1.2`).
    Fixed(f64),
    /// Uniform on `[lo, hi]` (`mass = [0.8, 2.0]`).
    Uniform(f64, f64),
    /// `ln x` uniform on `[ln lo, ln hi]` (`{ log_uniform = [0.1, 10] }`), with `0 < lo`.
    LogUniform(f64, f64),
    /// Normal, cut at [`NORMAL_CUT`] standard deviations (`{ normal = [mean, sd] }`).
    Normal(f64, f64),
}

impl Dist {
    /// The smallest and largest value it can give.
    pub fn support(&self) -> (f64, f64) {
        match *self {
            Dist::Fixed(v) => (v, v),
            Dist::Uniform(a, b) | Dist::LogUniform(a, b) => (a, b),
            Dist::Normal(m, s) => (m - NORMAL_CUT * s, m + NORMAL_CUT * s),
        }
    }

    /// The value at quantile `u` in `[0, 1]`: a draw is `quantile(U)` with `U` uniform, so a
    /// search over the unit cube is a search over the campaign's ranges.
    pub fn quantile(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        match *self {
            Dist::Fixed(v) => v,
            Dist::Uniform(a, b) => a + u * (b - a),
            Dist::LogUniform(a, b) => (a.ln() + u * (b / a).ln()).exp().clamp(a, b),
            Dist::Normal(m, s) => {
                let lo = normal_cdf(-NORMAL_CUT);
                let p = lo + u * (1.0 - 2.0 * lo);
                (m + s * normal_quantile(p)).clamp(m - NORMAL_CUT * s, m + NORMAL_CUT * s)
            }
        }
    }

    fn check(&self) -> Result<(), String> {
        match *self {
            Dist::Uniform(a, b) if a > b => Err(format!("the range [{a}, {b}] is empty")),
            Dist::LogUniform(a, b) if !(a > 0.0 && a <= b) => {
                Err(format!("`log_uniform = [{a}, {b}]` needs 0 < lo <= hi"))
            }
            Dist::Normal(_, s) if s < 0.0 => Err(format!("a normal needs sd >= 0, found {s}")),
            _ => Ok(()),
        }
    }
}

/// Standard normal CDF, through [`erfc`].
fn normal_cdf(z: f64) -> f64 {
    0.5 * erfc(-z / std::f64::consts::SQRT_2)
}

/// `erfc` to about 1e-12 relative (Numerical Recipes' Chebyshev fit, `erfccheb`).
#[allow(clippy::excessive_precision)] // the published coefficients, as printed
fn erfc(x: f64) -> f64 {
    const COF: [f64; 28] = [
        -1.3026537197817094,
        6.419_697_923_564_902e-1,
        1.9476473204185836e-2,
        -9.561514786808631e-3,
        -9.46595344482036e-4,
        3.66839497852761e-4,
        4.2523324806907e-5,
        -2.0278578112534e-5,
        -1.624290004647e-6,
        1.303655835580e-6,
        1.5626441722e-8,
        -8.5238095915e-8,
        6.529054439e-9,
        5.059343495e-9,
        -9.91364156e-10,
        -2.27365122e-10,
        9.6467911e-11,
        2.394038e-12,
        -6.886027e-12,
        8.94487e-13,
        3.13092e-13,
        -1.12708e-13,
        3.81e-16,
        7.106e-15,
        -1.523e-15,
        -9.4e-17,
        1.21e-16,
        -2.8e-17,
    ];
    let z = x.abs();
    let t = 2.0 / (2.0 + z);
    let ty = 4.0 * t - 2.0;
    let (mut d, mut dd) = (0.0, 0.0);
    for &c in COF[1..].iter().rev() {
        let tmp = d;
        d = ty * d - dd + c;
        dd = tmp;
    }
    let r = t * (-z * z + 0.5 * (COF[0] + ty * d) - dd).exp();
    if x >= 0.0 { r } else { 2.0 - r }
}

/// Inverse standard normal CDF: Acklam's rational start, then one Halley step on [`normal_cdf`].
#[allow(clippy::excessive_precision)] // the published coefficients, as printed
fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.383577518672690e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    let p = p.clamp(1e-300, 1.0 - 1e-16);
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    let x = if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    };
    let e = normal_cdf(x) - p;
    let u = e * (2.0 * std::f64::consts::PI).sqrt() * (x * x / 2.0).exp();
    x - u / (1.0 + x * u / 2.0)
}

impl Serialize for Dist {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match *self {
            Dist::Fixed(v) => s.serialize_f64(v),
            Dist::Uniform(a, b) => [a, b].serialize(s),
            Dist::LogUniform(a, b) => {
                let mut m = s.serialize_map(Some(1))?;
                m.serialize_entry("log_uniform", &[a, b])?;
                m.end()
            }
            Dist::Normal(a, b) => {
                let mut m = s.serialize_map(Some(1))?;
                m.serialize_entry("normal", &[a, b])?;
                m.end()
            }
        }
    }
}

struct DistVisitor;

const DIST_FORMS: &str = "a number, `[lo, hi]`, `{ uniform = [lo, hi] }`, \
                          `{ log_uniform = [lo, hi] }` or `{ normal = [mean, sd] }`";

fn finite<E: de::Error>(v: f64) -> Result<f64, E> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(E::custom(format!("expected a finite number, found {v}")))
    }
}

impl<'de> Visitor<'de> for DistVisitor {
    type Value = Dist;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(DIST_FORMS)
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Dist, E> {
        finite(v).map(Dist::Fixed)
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Dist, E> {
        Ok(Dist::Fixed(v as f64))
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Dist, E> {
        Ok(Dist::Fixed(v as f64))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Dist, A::Error> {
        let pair = |x: Option<f64>| {
            x.ok_or_else(|| {
                de::Error::custom(format!("a range is `[lo, hi]`; expected {DIST_FORMS}"))
            })
        };
        let a = finite(pair(seq.next_element::<f64>()?)?)?;
        let b = finite(pair(seq.next_element::<f64>()?)?)?;
        if seq.next_element::<f64>()?.is_some() {
            return Err(de::Error::custom("a range is `[lo, hi]`: two numbers"));
        }
        let d = Dist::Uniform(a, b);
        d.check().map_err(de::Error::custom)?;
        Ok(d)
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Dist, A::Error> {
        let Some(key) = map.next_key::<String>()? else {
            return Err(de::Error::custom(format!("expected {DIST_FORMS}")));
        };
        let [a, b] = map.next_value::<[f64; 2]>()?;
        let (a, b) = (finite(a)?, finite(b)?);
        let d = match key.as_str() {
            "uniform" => Dist::Uniform(a, b),
            "log_uniform" => Dist::LogUniform(a, b),
            "normal" => Dist::Normal(a, b),
            other => {
                return Err(de::Error::custom(format!(
                    "unknown distribution `{other}`; expected {DIST_FORMS}"
                )));
            }
        };
        if map.next_key::<String>()?.is_some() {
            return Err(de::Error::custom(
                "a distribution table has exactly one key",
            ));
        }
        d.check().map_err(de::Error::custom)?;
        Ok(d)
    }
}

impl<'de> Deserialize<'de> for Dist {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Dist, D::Error> {
        d.deserialize_any(DistVisitor)
    }
}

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
    /// Drawn parameters held at a value, by name (how a found worst case is replayed).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub pin: BTreeMap<String, f64>,
}

/// What a drawn parameter changes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Knob {
    Mass,
    Friction,
    Damping,
    GroundCoulomb,
    GroundViscous,
    Misalignment,
    /// Gain scale of input axis 0 or 1.
    Gain(usize),
    DisturbanceScale,
    SineOmega,
    GustStrength,
    /// Speed scale of obstacle `j`.
    ObstacleSpeed(usize),
    /// Phase of obstacle `j`.
    ObstaclePhase(usize),
    /// Start offset on axis 0 or 1.
    Start(usize),
    PositionNoise,
    VelocityNoise,
    ControlDelay,
    Dt,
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
const POS: Domain = (0.0, true, f64::INFINITY, false);
const NONNEG: Domain = (0.0, false, f64::INFINITY, false);

fn in_domain(v: f64, (lo, lo_strict, hi, hi_strict): Domain) -> bool {
    let above = if lo_strict { v > lo } else { v >= lo };
    let below = if hi_strict { v < hi } else { v <= hi };
    v.is_finite() && above && below
}

fn axis(i: usize) -> &'static str {
    ["x", "y"][i]
}

impl StressSpec {
    /// `(key, distribution, domain, rigid only)` for every key, in the order of the file's schema.
    fn keys(&self, world: &World) -> Vec<(&'static str, Option<Dist>, Domain, bool)> {
        let half_pi = std::f64::consts::FRAC_PI_2;
        let dt_max = (world.horizon.0, false);
        vec![
            ("mass", self.mass, POS, true),
            ("friction", self.friction, NONNEG, true),
            ("damping", self.damping, NONNEG, true),
            ("ground_coulomb", self.ground_coulomb, NONNEG, true),
            ("ground_viscous", self.ground_viscous, NONNEG, true),
            (
                "actuator_misalignment",
                self.actuator_misalignment,
                (-half_pi, true, half_pi, true),
                false,
            ),
            ("actuator_gain", self.actuator_gain, POS, false),
            ("disturbance_scale", self.disturbance_scale, NONNEG, false),
            ("sine_omega", self.sine_omega, NONNEG, true),
            ("gust_strength", self.gust_strength, NONNEG, true),
            ("obstacle_speed", self.obstacle_speed, POS, false),
            ("obstacle_phase", self.obstacle_phase, ANY, false),
            ("start_jitter", self.start_jitter, ANY, false),
            ("position_noise", self.position_noise, NONNEG, false),
            ("velocity_noise", self.velocity_noise, NONNEG, false),
            ("control_delay", self.control_delay, NONNEG, false),
            ("dt", self.dt, (0.0, true, dt_max.0, dt_max.1), false),
        ]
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
        let mut push = |name: String, knob, dist: Option<Dist>| {
            if let Some(dist) = dist {
                out.push(Parameter { name, knob, dist });
            }
        };
        push("mass".into(), Knob::Mass, self.mass);
        push("friction".into(), Knob::Friction, self.friction);
        push("damping".into(), Knob::Damping, self.damping);
        push(
            "ground_coulomb".into(),
            Knob::GroundCoulomb,
            self.ground_coulomb,
        );
        push(
            "ground_viscous".into(),
            Knob::GroundViscous,
            self.ground_viscous,
        );
        push(
            "actuator_misalignment".into(),
            Knob::Misalignment,
            self.actuator_misalignment,
        );
        for i in 0..2 {
            push(
                format!("actuator_gain.{}", axis(i)),
                Knob::Gain(i),
                self.actuator_gain,
            );
        }
        push(
            "disturbance_scale".into(),
            Knob::DisturbanceScale,
            self.disturbance_scale,
        );
        push("sine_omega".into(), Knob::SineOmega, self.sine_omega);
        push(
            "gust_strength".into(),
            Knob::GustStrength,
            self.gust_strength,
        );
        for (j, label) in &moving {
            push(
                format!("obstacle_speed.{label}"),
                Knob::ObstacleSpeed(*j),
                self.obstacle_speed,
            );
        }
        for (j, label) in &moving {
            push(
                format!("obstacle_phase.{label}"),
                Knob::ObstaclePhase(*j),
                self.obstacle_phase,
            );
        }
        for i in 0..2 {
            push(
                format!("start_jitter.{}", axis(i)),
                Knob::Start(i),
                self.start_jitter,
            );
        }
        push(
            "position_noise".into(),
            Knob::PositionNoise,
            self.position_noise,
        );
        push(
            "velocity_noise".into(),
            Knob::VelocityNoise,
            self.velocity_noise,
        );
        push(
            "control_delay".into(),
            Knob::ControlDelay,
            self.control_delay,
        );
        push("dt".into(), Knob::Dt, self.dt);
        out
    }

    /// Cross-field rules: each range inside its key's domain, keys that fit the plant, pins
    /// that name a drawn parameter. An error is `(needle, message)`: `needle` is text of the
    /// file to point at (the key's own line where it can be found).
    pub fn validate(&self, world: &World, text: &str) -> Result<(), (String, String)> {
        let rigid = match &world.plant {
            PlantSpec::Rigid(r) => Some(r),
            PlantSpec::Ode(_) => None,
        };
        if self.runs == Some(0) {
            return Err((
                needle(text, "runs"),
                "`stress.runs` must be at least 1".into(),
            ));
        }
        for (key, dist, domain, rigid_only) in self.keys(world) {
            let Some(dist) = dist else { continue };
            let err = |m: String| Err((needle(text, key), format!("stress.{key}: {m}")));
            if rigid_only && rigid.is_none() {
                return err("applies to `rigid` plants only".into());
            }
            let (lo, hi) = dist.support();
            if !in_domain(lo, domain) || !in_domain(hi, domain) {
                let (a, sa, b, sb) = domain;
                return err(format!(
                    "the range reaches [{lo}, {hi}], outside the allowed {}{a}, {b}{}",
                    if sa { "(" } else { "[" },
                    if sb { ")" } else { "]" }
                ));
            }
            if key == "control_delay" {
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
            if key.starts_with("obstacle_") && !moving {
                return err("the world has no moving obstacle".into());
            }
        }
        let params = self.parameters(world);
        for (name, &v) in &self.pin {
            let Some(p) = params.iter().find(|p| &p.name == name) else {
                let names: Vec<&str> = params.iter().map(|p| p.name.as_str()).collect();
                return Err((
                    needle(text, "pin"),
                    format!(
                        "stress.pin: `{name}` is not a drawn parameter of this campaign (drawn: {})",
                        names.join(", ")
                    ),
                ));
            };
            let key = name.split('.').next().unwrap_or(name);
            let domain = self
                .keys(world)
                .into_iter()
                .find(|k| k.0 == key)
                .map_or(ANY, |k| k.2);
            if !in_domain(v, domain) || (key == "control_delay" && v.fract() != 0.0) {
                return Err((
                    needle(text, "pin"),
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

/// The line of `key` inside the `[stress]` table when it is unique in the file, else the header.
fn needle(text: &str, key: &str) -> String {
    let header = "[stress]";
    let Some(start) = text.find(header) else {
        return "stress".into();
    };
    let mut offset = start;
    for line in text[start..].split_inclusive('\n') {
        let trimmed = line.trim();
        if offset > start && trimmed.starts_with('[') && !trimmed.starts_with("[stress") {
            break;
        }
        let at = offset + (line.len() - line.trim_start().len());
        let rest = trimmed.strip_prefix(key).map(str::trim_start);
        if rest.is_some_and(|r| r.starts_with('=')) && text.find(trimmed) == Some(at) {
            return trimmed.to_string();
        }
        offset += line.len();
    }
    header.into()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_cover_the_support() {
        for d in [
            Dist::Fixed(2.0),
            Dist::Uniform(-1.0, 3.0),
            Dist::LogUniform(0.1, 10.0),
            Dist::Normal(1.0, 0.5),
        ] {
            let (lo, hi) = d.support();
            assert!((d.quantile(0.0) - lo).abs() < 1e-9, "{d:?}");
            assert!((d.quantile(1.0) - hi).abs() < 1e-9, "{d:?}");
            assert!(d.quantile(0.3) <= d.quantile(0.7));
        }
        assert!((Dist::Normal(1.0, 0.5).quantile(0.5) - 1.0).abs() < 1e-12);
        assert!((Dist::LogUniform(0.1, 10.0).quantile(0.5) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn normal_quantile_inverts_cdf() {
        for &p in &[1e-6, 0.01, 0.2, 0.5, 0.77, 0.999] {
            assert!(
                (normal_cdf(normal_quantile(p)) - p).abs() < 1e-12 * p.max(1e-3),
                "{p}"
            );
        }
        assert!((normal_cdf(1.959963984540054) - 0.975).abs() < 1e-12);
    }
}
