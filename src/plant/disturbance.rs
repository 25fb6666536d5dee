//! External forces on a rigid body: constant, sinusoid, seeded gusts and a force field.
//! All of it is hidden from the controller.

use crate::world::rigid::Disturbance;
use crate::world::values::v2;
use nalgebra::Vector2;
use rand::{Rng, SeedableRng};

/// One gust: a constant force over `[start, start + duration)`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Gust {
    start: f64,
    end: f64,
    force: Vector2<f64>,
}

/// The disturbance as a function of time and position, with its gusts drawn once from the seed.
#[derive(Clone, Debug)]
pub struct Wind {
    spec: Disturbance,
    gusts: Vec<Gust>,
}

impl Wind {
    /// Draws the gust schedule over `[0, horizon]` from `seed` (Poisson arrivals, uniform
    /// direction, magnitude uniform in `[0, strength]`). The schedule is drawn whole, so its
    /// size (`rate * horizon` gusts expected) is bounded by the caller:
    /// [`crate::sim::Limits::check`] refuses more than [`crate::sim::limits::MAX_GUSTS`].
    pub fn new(spec: &Disturbance, horizon: f64, seed: u64) -> Wind {
        let mut gusts = Vec::new();
        if let Some(g) = &spec.gusts
            && g.rate.0 > 0.0
            && g.strength.0 > 0.0
        {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x6775_7374);
            let mut t = 0.0;
            loop {
                let u: f64 = rng.random();
                t += -(1.0 - u).ln() / g.rate.0;
                if t > horizon {
                    break;
                }
                let th: f64 = rng.random::<f64>() * std::f64::consts::TAU;
                let mag: f64 = rng.random::<f64>() * g.strength.0;
                gusts.push(Gust {
                    start: t,
                    end: t + g.duration.0,
                    force: Vector2::new(th.cos(), th.sin()) * mag,
                });
            }
        }
        Wind {
            spec: spec.clone(),
            gusts,
        }
    }

    /// The total external force at `(t, x)`.
    pub fn force(&self, t: f64, x: Vector2<f64>) -> Vector2<f64> {
        let mut f = v2(&self.spec.constant);
        if let Some(s) = &self.spec.sine {
            let (a, p) = (v2(&s.amplitude), v2(&s.phase));
            f += Vector2::new(
                a.x * (s.omega.0 * t + p.x).sin(),
                a.y * (s.omega.0 * t + p.y).sin(),
            );
        }
        // Gusts are drawn in order of start, all of one duration, so both `start` and `end`
        // are sorted: the blowing ones are one slice, found by two binary searches (the same
        // gusts added in the same order as a scan of all of them, at a cost per step that does
        // not grow with the horizon).
        let first = self.gusts.partition_point(|g| g.end <= t);
        let last = self.gusts.partition_point(|g| g.start <= t);
        for g in self.gusts.get(first..last).unwrap_or_default() {
            if t >= g.start && t < g.end {
                f += g.force;
            }
        }
        if let Some([e1, e2]) = &self.spec.field {
            f += Vector2::new(e1.eval(t, x.x, x.y), e2.eval(t, x.x, x.y));
        }
        f
    }

    /// Largest gust force drawn (for reports).
    pub fn max_gust(&self) -> f64 {
        self.gusts
            .iter()
            .map(|g| g.force.norm())
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::rigid::Gusts;
    use crate::world::values::Num;

    #[test]
    fn the_blowing_slice_adds_the_same_gusts_as_a_scan_of_all() {
        let spec = Disturbance {
            gusts: Some(Gusts {
                strength: Num(5.0),
                rate: Num(40.0),
                duration: Num(0.3),
            }),
            ..Disturbance::default()
        };
        let wind = Wind::new(&spec, 10.0, 7);
        assert!(wind.gusts.len() > 300, "{}", wind.gusts.len());
        for k in 0..=2400 {
            // Also every gust's own start and end, where the window's edges are decided.
            let t = k as f64 / 240.0;
            let edges = wind.gusts.iter().take(50).flat_map(|g| [g.start, g.end]);
            for t in std::iter::once(t).chain(edges) {
                let mut scan = Vector2::zeros();
                for g in &wind.gusts {
                    if t >= g.start && t < g.end {
                        scan += g.force;
                    }
                }
                assert_eq!(wind.force(t, Vector2::zeros()), scan, "t = {t}");
            }
        }
    }
}
