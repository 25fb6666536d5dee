//! The paper's plant `x' = f(x,t) + g(x,t) u + w(t)`, integrated by RK4 with `u` held.

use super::{Applied, Plant, PlantError};
use crate::world::time::TimeGrid;
use crate::world::{Kinematics, Obstacle, OdeSpec, values::v2};
use nalgebra::{Matrix2, Vector2};

/// A first-order plant from expressions; its obstacles follow their motion laws exactly.
pub struct OdePlant {
    spec: OdeSpec,
    obstacles: Vec<Obstacle>,
    x: Vector2<f64>,
    t: f64,
    k: usize,
    grid: TimeGrid,
    last_rate: Vector2<f64>,
}

impl OdePlant {
    /// Starts at `x(0)` from the spec; steps along `grid` (a shortened last step included).
    pub fn new(spec: &OdeSpec, obstacles: &[Obstacle], grid: TimeGrid) -> OdePlant {
        OdePlant {
            x: v2(&spec.x0),
            spec: spec.clone(),
            obstacles: obstacles.to_vec(),
            t: 0.0,
            k: 0,
            grid,
            last_rate: Vector2::zeros(),
        }
    }

    /// `g(x, t)`.
    pub fn input_matrix(&self, t: f64, x: Vector2<f64>) -> Matrix2<f64> {
        let g = &self.spec.g;
        Matrix2::from_fn(|r, c| g[r][c].eval(t, x.x, x.y))
    }

    /// `x'` at `(t, x)` under `u`.
    fn rate(&self, t: f64, x: Vector2<f64>, u: Vector2<f64>) -> Vector2<f64> {
        let f = &self.spec.f;
        let mut r = Vector2::new(f[0].eval(t, x.x, x.y), f[1].eval(t, x.x, x.y))
            + self.input_matrix(t, x) * u;
        if let Some(w) = &self.spec.w {
            r += Vector2::new(w[0].eval(t, x.x, x.y), w[1].eval(t, x.x, x.y));
        }
        r
    }
}

impl Plant for OdePlant {
    fn time(&self) -> f64 {
        self.t
    }

    fn body(&self) -> Kinematics {
        Kinematics {
            position: self.x,
            angle: 0.0,
            velocity: self.last_rate,
            spin: 0.0,
        }
    }

    fn obstacles(&self, out: &mut [Kinematics]) {
        for (o, k) in self.obstacles.iter().zip(out) {
            *k = o.kinematics(self.t);
        }
    }

    fn step(&mut self, u: Vector2<f64>, _torque: f64) -> Result<Applied, PlantError> {
        let (t, h, x) = (self.t, self.grid.step_length(self.k), self.x);
        let k1 = self.rate(t, x, u);
        let k2 = self.rate(t + h / 2.0, x + k1 * (h / 2.0), u);
        let k3 = self.rate(t + h / 2.0, x + k2 * (h / 2.0), u);
        let k4 = self.rate(t + h, x + k3 * h, u);
        let force = self.input_matrix(t, x) * u;
        self.x = x + (k1 + 2.0 * k2 + 2.0 * k3 + k4) * (h / 6.0);
        self.k += 1;
        // Time from the grid, so 10 000 steps of 1 ms end at exactly 10.
        self.t = self.grid.time(self.k);
        // Chord velocity: the straight-line interpolation the judge bounds between samples.
        self.last_rate = (self.x - x) / h;
        if !self.x.iter().all(|v| v.is_finite()) {
            return Err(PlantError::NonFinite { t: self.t });
        }
        Ok(Applied {
            force,
            saturated: false,
        })
    }
}
