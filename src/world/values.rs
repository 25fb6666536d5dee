//! Validated scalars for world files.
//!
//! Each newtype checks its value while serde parses it, so a bad number is reported by
//! `toml` with the file position of that very value (line and column), not later in words.

use serde::{Deserialize, Deserializer, Serialize, de::Error as _};

/// A finite number: NaN and infinities are rejected where they are written.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Default)]
#[serde(transparent)]
pub struct Finite(pub f64);

/// A finite number strictly above zero (radii, masses, steps).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(transparent)]
pub struct Positive(pub f64);

/// A finite number at or above zero (damping, friction, amplitudes).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Default)]
#[serde(transparent)]
pub struct NonNegative(pub f64);

/// `v` as an `f64` if it is exactly one: an integer past 2^53 would be silently rounded.
pub fn exact_integer(v: i64) -> Result<f64, String> {
    let f = v as f64;
    if f as i128 == v as i128 {
        Ok(f)
    } else {
        Err(format!(
            "the integer {v} has no exact f64 (the nearest is {f:e}); write it as a float"
        ))
    }
}

/// Reads a TOML float as is and a TOML integer only when it converts exactly.
struct ExactF64;

impl serde::de::Visitor<'_> for ExactF64 {
    type Value = f64;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a number")
    }
    fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<f64, E> {
        Ok(v)
    }
    fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<f64, E> {
        exact_integer(v).map_err(E::custom)
    }
    fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<f64, E> {
        let v = i64::try_from(v).map_err(|_| E::custom(format!("the integer {v} is too large")))?;
        self.visit_i64(v)
    }
}

fn finite<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let v = d.deserialize_f64(ExactF64)?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(D::Error::custom(format!(
            "expected a finite number, found {v}"
        )))
    }
}

impl<'de> Deserialize<'de> for Finite {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        finite(d).map(Finite)
    }
}

impl<'de> Deserialize<'de> for Positive {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = finite(d)?;
        if v > 0.0 {
            Ok(Positive(v))
        } else {
            Err(D::Error::custom(format!(
                "expected a number above zero, found {v}"
            )))
        }
    }
}

impl<'de> Deserialize<'de> for NonNegative {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = finite(d)?;
        if v >= 0.0 {
            Ok(NonNegative(v))
        } else {
            Err(D::Error::custom(format!(
                "expected a number at or above zero, found {v}"
            )))
        }
    }
}

/// A point or vector in the plane, each coordinate finite.
pub type Vec2 = [Finite; 2];

/// Converts a parsed pair into nalgebra.
pub fn v2(p: &Vec2) -> nalgebra::Vector2<f64> {
    nalgebra::Vector2::new(p[0].0, p[1].0)
}
