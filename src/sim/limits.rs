//! Work limits, checked before a run starts: a world that passes `vcz check` can still ask for
//! more steps, a longer delay line or more gusts than a machine can hold. Each is refused here,
//! with the number asked for and how to raise the limit, never found out by running.

use crate::world::{PlantSpec, World};

/// Default `--max-steps`: ten million steps (a trace of that many rows is a few GB).
pub const DEFAULT_MAX_STEPS: u64 = 10_000_000;
/// The largest `--max-steps` the command line accepts.
pub const MAX_STEPS_CEILING: u64 = 1_000_000_000;
/// The most gusts a run may expect (`rate * horizon`); the schedule is drawn before the run.
pub const MAX_GUSTS: f64 = 1_000_000.0;

/// What a run may cost, known before it starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// The most steps one run may take (`horizon / dt`, rounded up); also the longest
    /// actuation delay, in steps.
    pub max_steps: u64,
}

impl Default for Limits {
    fn default() -> Limits {
        Limits {
            max_steps: DEFAULT_MAX_STEPS,
        }
    }
}

/// A run refused before it started.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum LimitError {
    /// `horizon / dt` is more steps than allowed (or not a number of steps at all).
    #[error(
        "horizon {} s with dt {} s is {} steps, more than the limit of {max} \
         (raise it with --max-steps N, at most {MAX_STEPS_CEILING}, or use a shorter horizon or a larger dt)",
        num(*.horizon), num(*.dt), num(.steps.ceil())
    )]
    Steps {
        /// The world's horizon `t_f`.
        horizon: f64,
        /// The step `dt`.
        dt: f64,
        /// `horizon / dt` as a float: it may be far beyond any integer type.
        steps: f64,
        /// The limit, in steps.
        max: u64,
    },
    /// The actuation delay is longer than allowed.
    #[error(
        "control_delay of {} steps is more than the limit of {max} steps \
         (raise it with --max-steps N, or use a shorter delay)",
        num(*.delay)
    )]
    Delay {
        /// The delay, in steps.
        delay: f64,
        /// The limit, in steps.
        max: u64,
    },
    /// The gust schedule would hold too many gusts.
    #[error(
        "gusts at rate {} per s over {} s expect {} gusts, more than the \
         limit of {} (lower plant.disturbance.gusts.rate or the horizon)",
        num(*.rate), num(*.horizon), num(*.expected), num(MAX_GUSTS)
    )]
    Gusts {
        /// Gusts per second.
        rate: f64,
        /// The horizon `t_f`.
        horizon: f64,
        /// Gusts expected over the horizon (`rate t_f`).
        expected: f64,
    },
}

/// A number as a reader wants it: plain when short, else in scientific form (`1e308`, not
/// three hundred digits).
fn num(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e9).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// `x <= max`, false for NaN: a count that is not a number is never within a limit.
fn within(x: f64, max: f64) -> bool {
    x <= max
}

impl Limits {
    /// The number of steps of `horizon / dt` when it is within the limit (checked in floats
    /// first: the quotient may be infinite or beyond `usize`).
    pub fn steps(&self, horizon: f64, dt: f64) -> Result<usize, LimitError> {
        let steps = horizon / dt;
        let refuse = || LimitError::Steps {
            horizon,
            dt,
            steps,
            max: self.max_steps,
        };
        // `+ 1`: a count within rounding of the limit is decided by the grid's own count.
        if !within(steps, self.max_steps as f64 + 1.0) {
            return Err(refuse());
        }
        let n = crate::world::time::TimeGrid::new(horizon, dt).steps;
        if u64::try_from(n).map_or(true, |n| n > self.max_steps) {
            return Err(refuse());
        }
        Ok(n)
    }

    /// A delay line of `delay` steps within the limit.
    pub fn delay(&self, delay: f64) -> Result<(), LimitError> {
        if !within(delay, self.max_steps as f64) {
            return Err(LimitError::Delay {
                delay,
                max: self.max_steps,
            });
        }
        Ok(())
    }

    /// Every limit of one run of `world` with an actuation delay of `delay` steps; returns
    /// the step count.
    pub fn check(&self, world: &World, delay: usize) -> Result<usize, LimitError> {
        let steps = self.steps(world.horizon.0, world.dt())?;
        self.delay(delay as f64)?;
        if let PlantSpec::Rigid(r) = &world.plant
            && let Some(g) = &r.disturbance.gusts
        {
            // Whatever the strength: a campaign may draw a stronger one for every episode.
            let (rate, horizon) = (g.rate.0, world.horizon.0);
            let expected = rate * horizon;
            if !within(expected, MAX_GUSTS) {
                return Err(LimitError::Gusts {
                    rate,
                    horizon,
                    expected,
                });
            }
        }
        Ok(steps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_counts_past_the_limit_or_past_any_integer_are_refused() {
        let l = Limits { max_steps: 1000 };
        assert_eq!(l.steps(1.0, 1e-3), Ok(1000));
        for (tf, dt) in [(1.0, 9.99e-4), (1e308, 1e-320), (1e16, 1e-3), (1.0, 5e-324)] {
            assert!(
                matches!(l.steps(tf, dt), Err(LimitError::Steps { .. })),
                "{tf} / {dt}"
            );
        }
    }

    #[test]
    fn delays_past_the_limit_are_refused() {
        let l = Limits { max_steps: 10 };
        assert_eq!(l.delay(10.0), Ok(()));
        assert!(l.delay(11.0).is_err());
        assert!(l.delay(f64::NAN).is_err());
        let msg = l.delay(1e15).unwrap_err().to_string();
        assert!(msg.contains("1e15") && msg.contains("--max-steps"), "{msg}");
    }
}
