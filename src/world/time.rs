//! The run's sample instants: `t_k = k dt` for `k < N`, and `t_N = t_f` exactly.
//!
//! A horizon that is not a whole number of steps ends with one shortened step, so that every
//! run is judged at `t_f` itself (the paper's prescribed time), never a step before or after.

/// Two step counts closer than this (relative) are the same count: `10 / 0.001` is 10 000
/// steps, although `10 / 0.001` in f64 is not exactly 10 000.
const SAME_COUNT: f64 = 1e-9;

/// The sample instants of one run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeGrid {
    /// The nominal step `dt`.
    pub dt: f64,
    /// `t_f`, the last sample instant.
    pub horizon: f64,
    /// `N`: the number of steps; the trace has `N + 1` samples.
    pub steps: usize,
    /// The length of the last step: `dt` when `t_f` is a whole number of steps, else the
    /// remainder `t_f - (N - 1) dt`.
    pub last_step: f64,
}

impl TimeGrid {
    /// The grid of `[0, horizon]` with step `dt` (both finite and positive, as the world file
    /// guarantees). The step count saturates at `usize::MAX`; limits are the caller's: a run
    /// checks [`crate::sim::Limits`] first, so that it never sees a saturated count.
    pub fn new(horizon: f64, dt: f64) -> TimeGrid {
        let n = horizon / dt;
        let whole = n.round();
        let exact = (n - whole).abs() <= SAME_COUNT * whole.max(1.0);
        let steps = if exact { whole } else { n.ceil() }.max(1.0) as usize;
        let last_step = if exact && steps as f64 == whole {
            dt
        } else {
            horizon - (steps - 1) as f64 * dt
        };
        TimeGrid {
            dt,
            horizon,
            steps,
            last_step,
        }
    }

    /// `t_k`: `k dt` before the last sample, and exactly `t_f` at `k = N` (and after).
    pub fn time(&self, k: usize) -> f64 {
        if k >= self.steps {
            self.horizon
        } else {
            (k as f64 * self.dt).min(self.horizon)
        }
    }

    /// The length of step `k`, from `t_k` to `t_{k+1}`: exactly `dt` (so that whole-step
    /// runs integrate as they always did), except a shortened last step.
    pub fn step_length(&self, k: usize) -> f64 {
        if k + 1 >= self.steps {
            self.last_step
        } else {
            self.dt
        }
    }

    /// Whether the last step is shorter than `dt` (the horizon is not a multiple of `dt`).
    pub fn has_partial_step(&self) -> bool {
        self.last_step != self.dt
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_multiples_keep_their_count_and_end_at_the_horizon() {
        for (tf, dt, n) in [
            (10.0, 1e-3, 10_000),
            (10.0, 1.0 / 240.0, 2400),
            (0.3, 0.1, 3),
        ] {
            let g = TimeGrid::new(tf, dt);
            assert_eq!(g.steps, n, "{tf} / {dt}");
            assert_eq!(g.time(n), tf);
            assert!(!g.has_partial_step(), "{tf} / {dt}");
            assert_eq!(g.step_length(n - 1), dt);
            assert_eq!(g.step_length(0), dt);
        }
    }

    #[test]
    fn a_remainder_is_one_shortened_last_step() {
        // 16 / 0.007 = 2285.71...: 2285 full steps and one of 0.005 s.
        let g = TimeGrid::new(16.0, 0.007);
        assert_eq!(g.steps, 2286);
        assert_eq!(g.time(2286), 16.0);
        assert!(g.time(2285) < 16.0);
        assert!((g.step_length(2285) - 0.005).abs() < 1e-9);
        assert!(g.has_partial_step());
        // 10.0004 / 0.001: the run ends at 10.0004, not at 10.
        let g = TimeGrid::new(10.0004, 1e-3);
        assert_eq!(g.steps, 10_001);
        assert_eq!(g.time(g.steps), 10.0004);
        assert!((g.step_length(10_000) - 4e-4).abs() < 1e-9);
    }

    #[test]
    fn a_horizon_shorter_than_a_step_is_one_step() {
        let g = TimeGrid::new(0.5, 1.0);
        assert_eq!(g.steps, 1);
        assert_eq!(g.step_length(0), 0.5);
    }
}
