//! The paper's plant `x' = f(x,t) + g(x,t) u + w(t)`, integrated by RK4 with `u` held; one
//! copy per body (points never collide, so only the judge can see two of them meet).

use super::{Applied, Plant, PlantError};
use crate::world::motion::MotionLaw;
use crate::world::time::TimeGrid;
use crate::world::{Kinematics, Obstacle, OdeSpec, values::v2};
use nalgebra::{Matrix2, Vector2};

/// One first-order body: its expressions and state.
struct Point {
    spec: OdeSpec,
    x: Vector2<f64>,
    last_rate: Vector2<f64>,
}

impl Point {
    /// `g(x, t)`.
    fn input_matrix(&self, t: f64, x: Vector2<f64>) -> Matrix2<f64> {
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

    /// One RK4 step of length `h` from `t` under the held `u`; `t1` is the step's end.
    fn step(
        &mut self,
        (t, h, t1): (f64, f64, f64),
        u: Vector2<f64>,
    ) -> Result<Applied, PlantError> {
        let x = self.x;
        let k1 = self.rate(t, x, u);
        let k2 = self.rate(t + h / 2.0, x + k1 * (h / 2.0), u);
        let k3 = self.rate(t + h / 2.0, x + k2 * (h / 2.0), u);
        let k4 = self.rate(t + h, x + k3 * h, u);
        let force = self.input_matrix(t, x) * u;
        self.x = x + (k1 + 2.0 * k2 + 2.0 * k3 + k4) * (h / 6.0);
        // Chord velocity: the straight-line interpolation the judge bounds between samples.
        self.last_rate = (self.x - x) / h;
        if !self.x.iter().all(|v| v.is_finite()) {
            return Err(PlantError::NonFinite { t: t1 });
        }
        Ok(Applied {
            force,
            saturated: false,
        })
    }
}

/// First-order plants from expressions; their obstacles follow their motion laws exactly.
pub struct OdePlant {
    points: Vec<Point>,
    obstacles: Vec<Obstacle>,
    /// A still obstacle's kinematics (a static law without spin), the same bits at every
    /// `t >= 0`: computed once (issue #28).
    still: Vec<Option<Kinematics>>,
    /// The others, ascending: the ones whose pose changes.
    moving: Vec<usize>,
    t: f64,
    k: usize,
    grid: TimeGrid,
}

impl OdePlant {
    /// One body at `x(0)` from the spec; steps along `grid` (a shortened last step included).
    pub fn new(spec: &OdeSpec, obstacles: &[Obstacle], grid: TimeGrid) -> OdePlant {
        OdePlant::many(std::slice::from_ref(spec), obstacles, grid)
    }

    /// One body per spec, in order, on the shared obstacles and grid.
    pub fn many(specs: &[OdeSpec], obstacles: &[Obstacle], grid: TimeGrid) -> OdePlant {
        let still: Vec<Option<Kinematics>> = obstacles
            .iter()
            .map(|o| {
                let still = matches!(o.motion, MotionLaw::Static { .. }) && o.spin.0 == 0.0;
                still.then(|| o.kinematics(0.0))
            })
            .collect();
        OdePlant {
            moving: (0..still.len()).filter(|&j| still[j].is_none()).collect(),
            still,
            points: specs
                .iter()
                .map(|spec| Point {
                    x: v2(&spec.x0),
                    spec: spec.clone(),
                    last_rate: Vector2::zeros(),
                })
                .collect(),
            obstacles: obstacles.to_vec(),
            t: 0.0,
            k: 0,
            grid,
        }
    }

    /// `g(x, t)` of body 0.
    pub fn input_matrix(&self, t: f64, x: Vector2<f64>) -> Matrix2<f64> {
        self.points[0].input_matrix(t, x)
    }
}

impl Plant for OdePlant {
    fn time(&self) -> f64 {
        self.t
    }

    fn body_count(&self) -> usize {
        self.points.len()
    }

    fn body_at(&self, i: usize) -> Kinematics {
        let p = &self.points[i];
        Kinematics {
            position: p.x,
            angle: 0.0,
            velocity: p.last_rate,
            spin: 0.0,
        }
    }

    fn obstacles(&self, out: &mut [Kinematics]) {
        for ((o, still), k) in self.obstacles.iter().zip(&self.still).zip(out) {
            *k = still.unwrap_or_else(|| o.kinematics(self.t));
        }
    }

    /// A still obstacle's kinematics are computed once: the same bits at every call.
    fn moving_obstacles(&self) -> Option<&[usize]> {
        Some(&self.moving)
    }

    fn refresh_obstacles(&self, out: &mut [Kinematics]) {
        for &j in &self.moving {
            if let (Some(o), Some(k)) = (self.obstacles.get(j), out.get_mut(j)) {
                *k = o.kinematics(self.t);
            }
        }
    }

    fn step_all(
        &mut self,
        inputs: &[(Vector2<f64>, f64)],
        applied: &mut [Applied],
    ) -> Result<(), PlantError> {
        let (t, h) = (self.t, self.grid.step_length(self.k));
        // Time from the grid, so 10 000 steps of 1 ms end at exactly 10.
        let t1 = self.grid.time(self.k + 1);
        let mut failed = None;
        for ((p, (u, _)), a) in self.points.iter_mut().zip(inputs).zip(applied) {
            match p.step((t, h, t1), *u) {
                Ok(x) => *a = x,
                Err(e) => {
                    failed.get_or_insert(e);
                }
            }
        }
        self.k += 1;
        self.t = t1;
        failed.map_or(Ok(()), Err)
    }
}
