//! A campaign parameter's distribution: a number, `[lo, hi]`, `{ log_uniform = [lo, hi] }`
//! or `{ normal = [mean, sd] }`, and its quantile function (a draw is `quantile(U)`).

use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::ser::{SerializeMap, Serializer};
use serde::{Deserialize, Serialize};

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
