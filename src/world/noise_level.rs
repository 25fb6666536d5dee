//! The obstacle sensor's noise level over time (issue #27, item 2: a sensor-noise level as an
//! input signal): `[imperfections] obstacle_noise_level = { signal = "piecewise_linear",
//! values = [0.2, 1.0, 0.5] }` scales `obstacle_position_noise` at each measurement by the
//! signal's value at the time the truth was taken, over `[0, horizon]` (the shapes of
//! `[stress]` signals, `world::stress::signal`). The estimator is still told its one bound
//! (`obstacle_noise_bound`, default the unscaled radius), so a level past 1 puts the noise past
//! it and voids the run, exactly as a constant noise past its bound does.
//!
//! Fixed capacity ([`MAX_LEVELS`]) keeps the sensor's description `Copy`, as every other
//! imperfection is.

use super::stress::signal::{Shape, value_at};
use serde::{Deserialize, Serialize};

/// The most control values a noise level may have.
pub const MAX_LEVELS: usize = 16;

/// A piecewise-constant or piecewise-linear level, `values` over `[0, horizon]`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(try_from = "LevelsFile", into = "LevelsFile")]
pub struct NoiseLevels {
    shape: Shape,
    values: [f64; MAX_LEVELS],
    len: u8,
}

/// The level as a world file writes it.
#[derive(Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct LevelsFile {
    signal: Shape,
    values: Vec<f64>,
}

impl NoiseLevels {
    /// The level of `shape` through `values`; refused in words when it cannot be one (empty,
    /// too many, one point for a linear signal, a value negative or not finite).
    pub fn new(shape: Shape, values: &[f64]) -> Result<NoiseLevels, String> {
        let least = match shape {
            Shape::PiecewiseConstant => 1,
            Shape::PiecewiseLinear => 2,
        };
        if !(least..=MAX_LEVELS).contains(&values.len()) {
            return Err(format!(
                "obstacle_noise_level: {} values, where this signal takes {least} to {MAX_LEVELS}",
                values.len()
            ));
        }
        if let Some(v) = values.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
            return Err(format!(
                "obstacle_noise_level: the value {v} is not a level (finite, at least 0)"
            ));
        }
        let mut out = [0.0; MAX_LEVELS];
        out[..values.len()].copy_from_slice(values);
        Ok(NoiseLevels {
            shape,
            values: out,
            len: values.len() as u8,
        })
    }

    /// The control values.
    pub fn values(&self) -> &[f64] {
        &self.values[..usize::from(self.len)]
    }

    /// The level at time `t` of a run of `horizon` seconds.
    pub fn at(&self, t: f64, horizon: f64) -> f64 {
        value_at(self.shape, self.values(), horizon, t)
    }

    /// The highest level at any time (a linear signal peaks at a control value).
    pub fn peak(&self) -> f64 {
        self.values().iter().copied().fold(0.0, f64::max)
    }
}

impl TryFrom<LevelsFile> for NoiseLevels {
    type Error = String;
    fn try_from(f: LevelsFile) -> Result<NoiseLevels, String> {
        NoiseLevels::new(f.signal, &f.values)
    }
}

impl From<NoiseLevels> for LevelsFile {
    fn from(l: NoiseLevels) -> LevelsFile {
        LevelsFile {
            signal: l.shape,
            values: l.values().to_vec(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_level_reads_its_signal_and_peaks_at_a_control_value() {
        let l = NoiseLevels::new(Shape::PiecewiseLinear, &[0.0, 2.0, 1.0]).expect("a level");
        assert_eq!(l.at(0.0, 4.0), 0.0);
        assert_eq!(l.at(1.0, 4.0), 1.0);
        assert_eq!(l.at(2.0, 4.0), 2.0);
        assert_eq!(l.at(9.0, 4.0), 1.0);
        assert_eq!(l.peak(), 2.0);
        let c = NoiseLevels::new(Shape::PiecewiseConstant, &[0.5, 3.0]).expect("a level");
        assert_eq!((c.at(1.9, 4.0), c.at(2.0, 4.0)), (0.5, 3.0));
    }

    #[test]
    fn a_level_that_cannot_be_one_is_refused_in_words() {
        for (shape, v) in [
            (Shape::PiecewiseConstant, vec![]),
            (Shape::PiecewiseLinear, vec![1.0]),
            (Shape::PiecewiseConstant, vec![1.0; MAX_LEVELS + 1]),
            (Shape::PiecewiseConstant, vec![-0.1]),
            (Shape::PiecewiseConstant, vec![f64::NAN]),
        ] {
            let e = NoiseLevels::new(shape, &v).expect_err("refused");
            assert!(e.contains("obstacle_noise_level"), "{e}");
        }
    }
}
