//! Approximation-free confinement laws (paper eq. 10; DESIGN §2.2-2.3).
//!
//! All laws are written in the `beta` form `-(k/rho) beta(xi) e`, with `beta(xi) = zeta(xi)/xi`,
//! so `e = 0` needs no special case (Lemma 2's continuity). A sample at `xi >= 1` is reported
//! as lost, never clamped.

use nalgebra::Vector2;

/// `zeta(xi) = ln((1 + xi)/(1 - xi))`, the log barrier on `[0, 1)`.
pub fn zeta(xi: f64) -> f64 {
    2.0 * xi.atanh()
}

/// `beta(xi) = zeta(xi)/xi`, smooth and even, `beta(0) = 2`.
pub fn beta(xi: f64) -> f64 {
    if xi.abs() < 1e-4 {
        let x2 = xi * xi;
        2.0 + x2 * (2.0 / 3.0 + x2 * 2.0 / 5.0)
    } else {
        zeta(xi) / xi
    }
}

/// The barrier reached or passed 1: the law is undefined here.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lost {
    /// The normalised error at the sample.
    pub xi: f64,
}

/// `-(k / rho) beta(|e|/rho) e`, or [`Lost`] when `|e| >= rho`.
pub fn log_barrier(gain: f64, rho: f64, e: Vector2<f64>) -> Result<(Vector2<f64>, f64), Lost> {
    let xi = e.norm() / rho;
    if xi >= 1.0 || xi.is_nan() {
        return Err(Lost { xi });
    }
    Ok((-(gain / rho) * beta(xi) * e, xi))
}

/// First-order law (eq. 10): `u = -k zeta(xi) e/|e|`, `k`'s sign that of `g + g^T`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FirstOrder {
    /// `k`.
    pub gain: f64,
    /// `r_c`.
    pub zone_radius: f64,
}

impl FirstOrder {
    /// `u` for `e = x - c`, with `xi`.
    pub fn input(&self, e: Vector2<f64>) -> Result<(Vector2<f64>, f64), Lost> {
        log_barrier(self.gain, self.zone_radius, e)
    }
}

/// Second-order cascade (DESIGN §2.3): position barrier to a velocity reference, velocity
/// barrier in a shrinking funnel to a force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cascade {
    /// `k1`.
    pub k1: f64,
    /// `k2`.
    pub k2: f64,
    /// `r_c`.
    pub zone_radius: f64,
    /// `rho0`.
    pub rho0: f64,
    /// `rho_inf`.
    pub rho_inf: f64,
    /// `l`.
    pub decay: f64,
    /// Time constant `tau_f` of the zone-velocity feed-forward, if any: `v_d = c'_f - k1 eps n1`
    /// with `c'_f` the zone velocity low-passed at `tau_f` (theory notes §2, "optional c'
    /// feed-forward": filtered so that QP switches do not kick `e2` out of its funnel).
    pub feedforward: Option<f64>,
    /// A funnel that widens while the commanded force exceeds the actuator's limit, if any.
    pub widening: Option<Widening>,
}

/// Funnel control under input saturation (Hopfe, Ilchmann and Ryan, "Funnel control with
/// saturation", IEEE TAC 2010): the velocity funnel `rho2` obeys
/// `rho2' = -l (rho2 - rho_inf) + gain rho2 max(0, |F|/force_limit - 1)`, so it widens while
/// the command is cut and narrows back at the usual rate once it is not. The controller
/// knows its own actuator's limit; the plant's model stays unknown.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Widening {
    /// The actuator's force limit the controller assumes, N.
    pub force_limit: f64,
    /// How fast the funnel widens per unit of excess, 1/s.
    pub gain: f64,
}

/// The cascade's output at one sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CascadeOutput {
    /// Commanded force `F`.
    pub force: Vector2<f64>,
    /// Velocity reference `v_d`.
    pub velocity_reference: Vector2<f64>,
    /// `xi1`.
    pub xi1: f64,
    /// `xi2`.
    pub xi2: f64,
}

impl Cascade {
    /// `rho(t) = (rho0 - rho_inf) exp(-l t) + rho_inf`.
    pub fn funnel(&self, t: f64) -> f64 {
        (self.rho0 - self.rho_inf) * (-self.decay * t).exp() + self.rho_inf
    }

    /// The widening funnel one period `h` on from `rho`, after commanding `force`.
    pub fn widen(&self, rho: f64, force: Vector2<f64>, h: f64) -> f64 {
        let Some(w) = self.widening else {
            return rho;
        };
        let excess = (force.norm() / w.force_limit - 1.0).max(0.0);
        let rate = -self.decay * (rho - self.rho_inf) + w.gain * rho * excess;
        (rho + h * rate).max(self.rho_inf)
    }

    /// The force for `e1 = x - c` and velocity `v` at time `t`, with `feedforward` (the
    /// filtered zone velocity, if the law has one) added to the velocity reference, in the
    /// funnel `rho` (the widening one) or else [`Self::funnel`]; `Err` carries both xis.
    pub fn force(
        &self,
        t: f64,
        e1: Vector2<f64>,
        v: Vector2<f64>,
        feedforward: Option<Vector2<f64>>,
        rho: Option<f64>,
    ) -> Result<CascadeOutput, (f64, f64)> {
        let (pull, xi1) =
            log_barrier(self.k1, self.zone_radius, e1).map_err(|l| (l.xi, f64::NAN))?;
        let vd = feedforward.map_or(pull, |f| f + pull);
        let rho = rho.unwrap_or_else(|| self.funnel(t));
        let (force, xi2) = log_barrier(self.k2, rho, v - vd).map_err(|l| (xi1, l.xi))?;
        Ok(CascadeOutput {
            force,
            velocity_reference: vd,
            xi1,
            xi2,
        })
    }
}

/// Angular-rate barrier `tau = -k zeta(|w|/w_max) sign(w)`: keeps `|w| < w_max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AngularBarrier {
    /// Torque scale.
    pub gain: f64,
    /// `w_max`.
    pub rate_limit: f64,
}

impl AngularBarrier {
    /// Torque and `|w|/w_max`, or [`Lost`].
    pub fn torque(&self, w: f64) -> Result<(f64, f64), Lost> {
        let xi = w.abs() / self.rate_limit;
        if xi >= 1.0 || xi.is_nan() {
            return Err(Lost { xi });
        }
        Ok((-(self.gain / self.rate_limit) * beta(xi) * w, xi))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tests' cascade: `k1 = 2`, `k2 = 20`, `r_c = 0.5`, funnel 1 -> 0.3 at rate 1.
    fn cascade(feedforward: Option<f64>, widening: Option<Widening>) -> Cascade {
        Cascade {
            k1: 2.0,
            k2: 20.0,
            zone_radius: 0.5,
            rho0: 1.0,
            rho_inf: 0.3,
            decay: 1.0,
            feedforward,
            widening,
        }
    }

    /// Lemma 2: u is continuous at e = 0 (u -> 0 as e -> 0, from every direction).
    #[test]
    fn first_order_law_is_continuous_at_zero() {
        let law = FirstOrder {
            gain: 5.0,
            zone_radius: 0.5,
        };
        assert_eq!(law.input(Vector2::zeros()).unwrap().0, Vector2::zeros());
        let mut prev = f64::INFINITY;
        for k in 1..12 {
            let s = 10f64.powi(-k);
            let xi = s / 0.5;
            for a in 0..8 {
                let th = a as f64 * 0.785;
                let e = Vector2::new(th.cos(), th.sin()) * s;
                let (u, got_xi) = law.input(e).unwrap();
                assert!((got_xi - xi).abs() < 1e-15);
                // |u| = k zeta(xi) = 2 k xi (1 + xi^2/3 + ...), pointing along -e.
                let ratio = u.norm() / (2.0 * 5.0 * xi);
                assert!(
                    ratio >= 1.0 - 1e-12 && ratio - 1.0 <= xi * xi / 2.0 + 1e-12,
                    "{ratio} at {s}"
                );
                assert!((u.normalize() + e.normalize()).norm() < 1e-9);
            }
            let here = law.input(Vector2::new(s, 0.0)).unwrap().0.norm();
            assert!(here < prev);
            prev = here;
        }
        assert!(prev < 1e-9);
    }

    /// Against forms independent of the code's: the log ratio itself (not `atanh`) away from
    /// 0, and the Taylor series to one more term than the code keeps near 0, on both sides of
    /// the switch at 1e-4.
    #[test]
    fn beta_series_matches_closed_form() {
        let by_logs = |x: f64| ((1.0 + x) / (1.0 - x)).ln() / x;
        for &x in &[1.1e-4, 0.01, 0.5, 0.99, -0.3] {
            assert!((beta(x) - by_logs(x)).abs() < 1e-9 * by_logs(x), "{x}");
            assert!((zeta(x) - x * by_logs(x)).abs() < 1e-12, "{x}");
        }
        let taylor = |x: f64| {
            let x2 = x * x;
            2.0 + x2 * (2.0 / 3.0 + x2 * (2.0 / 5.0 + x2 * 2.0 / 7.0))
        };
        for &x in &[1e-7, 1e-5, 5e-5, 9.9e-5, -9e-5, 1.01e-4, 3e-4] {
            assert!((beta(x) - taylor(x)).abs() < 1e-12, "{x}");
        }
        // Below the switch the series is the value to the last bit: within one ulp of 2
        // (`2 eps`). A wrong `x^4` coefficient as large as `10 x^4` would be two ulps off at
        // the switch; smaller slips in that term stay under half an ulp and cannot show in f64.
        for &x in &[9.0e-5, 9.5e-5, 9.9e-5, 9.99e-5, -9.9e-5] {
            assert!((beta(x) - taylor(x)).abs() <= 2.0 * f64::EPSILON, "{x}");
        }
        assert_eq!(beta(0.0), 2.0);
    }

    #[test]
    fn barrier_at_one_is_lost_not_clamped() {
        let law = FirstOrder {
            gain: 1.0,
            zone_radius: 1.0,
        };
        assert_eq!(law.input(Vector2::new(1.0, 0.0)), Err(Lost { xi: 1.0 }));
        assert!(law.input(Vector2::new(0.999, 0.0)).is_ok());
        assert!(log_barrier(1.0, 1.0, Vector2::new(f64::NAN, 0.0)).is_err());
    }

    #[test]
    fn law_direction_opposes_error() {
        let law = FirstOrder {
            gain: -2.0,
            zone_radius: 0.5,
        };
        let e = Vector2::new(0.01, -0.02);
        // Negative k (g negative definite) pushes along e, as eq. 10 says.
        assert!(law.input(e).unwrap().0.dot(&e) > 0.0);
        let c = cascade(None, None);
        let out = c.force(0.0, e, Vector2::zeros(), None, None).unwrap();
        assert!(out.velocity_reference.dot(&e) < 0.0);
        assert!((c.funnel(0.0) - 1.0).abs() < 1e-15 && (c.funnel(1e3) - 0.3).abs() < 1e-12);
    }

    /// The widening funnel's Euler step (Hopfe et al. 2010), against numbers worked by hand:
    /// `rho + h (-l (rho - rho_inf) + gain rho max(|F|/F_max - 1, 0))`, never below `rho_inf`.
    #[test]
    fn the_widening_funnel_steps_by_its_law() {
        let c = cascade(
            None,
            Some(Widening {
                force_limit: 40.0,
                gain: 2.0,
            }),
        );
        let close = |got: f64, want: f64| assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        // 60 N against 40: excess 0.5, rate -0.7 + 2 * 1 * 0.5 = 0.3.
        close(c.widen(1.0, Vector2::new(36.0, 48.0), 0.01), 1.003);
        // Under the limit only the decay acts: rate -0.7.
        close(c.widen(1.0, Vector2::new(12.0, 16.0), 0.01), 0.993);
        // At 80 N from rho = 0.5: rate -0.2 + 2 * 0.5 * 1 = 0.8.
        close(c.widen(0.5, Vector2::new(0.0, -80.0), 0.1), 0.58);
        // A long step would overshoot below rho_inf: it stops there.
        close(c.widen(0.31, Vector2::zeros(), 100.0), 0.3);
        // Without the law the funnel is the caller's.
        let fixed = Cascade {
            widening: None,
            ..c
        };
        close(fixed.widen(0.77, Vector2::new(1e3, 0.0), 0.01), 0.77);
    }

    /// The cascade's two barriers by hand: `v_d = f - (k1/r_c) beta(xi1) e1` with the
    /// feed-forward `f`, then `F = -(k2/rho) beta(xi2) (v - v_d)`.
    #[test]
    fn the_cascade_force_is_the_second_barrier_on_the_velocity_error() {
        let c = cascade(Some(0.1), None);
        let e1 = Vector2::new(0.25, 0.0); // xi1 = 0.5
        let ff = Vector2::new(0.0, 0.3);
        let v = Vector2::new(-1.0, 0.5);
        let out = c
            .force(0.0, e1, v, Some(ff), Some(2.0))
            .expect("inside both");
        let pull = -(2.0 / 0.5) * (3f64.ln() / 0.5) * e1;
        let vd = ff + pull;
        assert!((out.velocity_reference - vd).norm() < 1e-12);
        assert!((out.xi1 - 0.5).abs() < 1e-15);
        let err = v - vd;
        let xi2 = err.norm() / 2.0;
        assert!((out.xi2 - xi2).abs() < 1e-15);
        let want = -(20.0 / 2.0) * beta(xi2) * err;
        assert!(
            (out.force - want).norm() < 1e-9 * want.norm(),
            "{:?}",
            out.force
        );
    }

    /// `tau = -(k/w_max) beta(|w|/w_max) w`: at half the limit, `-(k/w_max) 2 ln 3 w`, so
    /// `-2 ln 3 sign(w)` for `k = 2`, `w_max = 4`, `|w| = 2`.
    #[test]
    fn the_angular_barrier_opposes_the_spin() {
        let b = AngularBarrier {
            gain: 2.0,
            rate_limit: 4.0,
        };
        for w in [2.0, -2.0] {
            let (tau, xi) = b.torque(w).expect("inside");
            assert!((xi - 0.5).abs() < 1e-15);
            assert!(
                (tau + w.signum() * 2.0 * 3f64.ln()).abs() < 1e-12,
                "{tau} at {w}"
            );
        }
        assert_eq!(b.torque(0.0), Ok((0.0, 0.0)));
        assert_eq!(b.torque(-4.0), Err(Lost { xi: 1.0 }));
    }
}
