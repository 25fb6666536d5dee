//! A campaign parameter's distribution: a number, `[lo, hi]`, `{ log_uniform = [lo, hi] }`
//! or `{ normal = [mean, sd] }`, and its quantile function (a draw is `quantile(U)`).

use crate::stats;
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
                let lo = stats::normal_cdf(-NORMAL_CUT);
                let p = lo + u * (1.0 - 2.0 * lo);
                (m + s * stats::normal_quantile(p)).clamp(m - NORMAL_CUT * s, m + NORMAL_CUT * s)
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
}
