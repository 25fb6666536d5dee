//! Drawing an episode and applying it to a world.
//!
//! Episode `i` of a campaign with seed `S` is a pure function of `(world, S, i)`: its own
//! ChaCha8 stream (`seed S`, `stream i`) gives first the run seed (gusts, sensor noise), then
//! one uniform `u` in `[0, 1)` per drawn parameter, in [`StressSpec::parameters`] order. Each
//! value is the parameter's quantile at `u` unless the campaign pins it. So a replay, a shard
//! and a parallel campaign all see the same episode, and a search over the unit cube
//! ([`super::falsify`]) is a search over the campaign's ranges. Running a drawn point (its
//! world, seed and imperfections, and the assumptions it breaks) is `run.rs`'s.

use crate::sim::Imperfections;
use crate::world::expr::Expr;
use crate::world::motion::MotionLaw;
use crate::world::rigid::{GainMatrix, RigidSpec};
use crate::world::stress::{Knob, Parameter, StressSpec};
use crate::world::values::Num;
use crate::world::{OdeSpec, PlantSpec, World};
use nalgebra::{Matrix2, Rotation2};
use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod run;
pub use run::{
    Outcome, episode_point, inadmissible, inadmissible_of, preflight, prepare, run_episode,
    run_episode_into, run_point, run_point_into,
};

/// The episode's own random stream.
fn stream(seed: u64, index: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    rng
}

/// The run seed of episode `index` (gusts and sensor noise inside the run).
pub fn run_seed(seed: u64, index: u64) -> u64 {
    stream(seed, index).next_u64()
}

/// Episode `index`'s run seed and unit draws, one per parameter.
pub fn draw(params: &[Parameter], seed: u64, index: u64) -> (u64, Vec<f64>) {
    let mut rng = stream(seed, index);
    let run = rng.next_u64();
    let units = params.iter().map(|_| rng.random::<f64>()).collect();
    (run, units)
}

/// Values from unit draws: each parameter's quantile, or its pin.
pub fn values(spec: &StressSpec, params: &[Parameter], units: &[f64]) -> Vec<f64> {
    params
        .iter()
        .zip(units)
        .map(|(p, &u)| match spec.pin.get(&p.name) {
            Some(&v) => v,
            None if p.knob.whole() => delay_quantile(p, u),
            None => p.dist.quantile(u),
        })
        .collect()
}

/// Whole steps: `[lo, hi]` gives each of `lo..=hi` with equal weight.
fn delay_quantile(p: &Parameter, u: f64) -> f64 {
    let (lo, hi) = p.dist.support();
    (lo + (u * (hi - lo + 1.0)).floor()).min(hi)
}

/// The world and imperfections of one episode: `world` with `values` applied.
pub fn apply(world: &World, params: &[Parameter], values: &[f64]) -> (World, Imperfections) {
    let mut w = world.clone();
    w.stress = None;
    // The base world's own imperfections, unless a draw replaces them.
    let mut imp = Imperfections::of(world);
    let d = set_knobs(&mut w, &mut imp, params, values);
    if let Some(l) = crate::world::stress::signal::noise_level(params, values) {
        imp.obstacles.level = Some(l);
    }
    // The input matrix becomes R(theta) B diag(sx, sy).
    let rot = Rotation2::new(d.theta).into_inner();
    let scale = Matrix2::from_diagonal(&d.gain.into());
    match &mut w.plant {
        PlantSpec::Rigid(r) => reshape_rigid(r, &d, &rot, &scale),
        PlantSpec::Ode(o) => reshape_ode(o, &d, &rot),
    }
    for (o, (&s, &tau)) in w.obstacles.iter_mut().zip(d.speed.iter().zip(&d.phase)) {
        retime(&mut o.motion, s, tau);
    }
    if let Some(spec) = &world.stress {
        apply_signals(&mut w, spec, params, values);
    }
    (w, imp)
}

/// The signal inputs of `spec` at `values`, applied to the sampled world `w` after its scalar
/// draws (a fleet body's world holds no `[stress]`, so the fleet passes its own).
pub fn apply_signals(w: &mut World, spec: &StressSpec, params: &[Parameter], values: &[f64]) {
    let (gust, pace) = (spec.gust.as_ref(), spec.obstacle_pace.as_ref());
    let heading = spec.obstacle_heading.as_ref();
    if gust.is_some() || pace.is_some() || heading.is_some() {
        let obstacles = crate::world::stress::signal::Obstacles { pace, heading };
        crate::world::stress::signal::apply(w, gust, obstacles, params, values);
    }
}

/// The draws that [`apply`] folds in after the per-knob pass (they combine, so they wait).
struct Deferred {
    theta: f64,
    gain: [f64; 2],
    actuator: bool,
    jitter: [f64; 2],
    dscale: Option<f64>,
    speed: Vec<f64>,
    phase: Vec<f64>,
}

/// Sets each knob that maps to one field directly, in parameter order, and gathers the rest.
fn set_knobs(
    w: &mut World,
    imp: &mut Imperfections,
    params: &[Parameter],
    values: &[f64],
) -> Deferred {
    let (mut theta, mut gain) = (0.0, [1.0, 1.0]);
    let mut actuator = false;
    let mut jitter = [0.0, 0.0];
    let mut dscale = None;
    let obstacles = w.obstacles.len();
    let (mut speed, mut phase) = (vec![1.0; obstacles], vec![0.0; obstacles]);
    for (p, &v) in params.iter().zip(values) {
        let rigid = match &mut w.plant {
            PlantSpec::Rigid(r) => Some(r),
            PlantSpec::Ode(_) => None,
        };
        match (p.knob, rigid) {
            (Knob::Mass, Some(r)) => r.mass = Num(v),
            (Knob::Friction, Some(r)) => r.friction = Num(v),
            (Knob::Damping, Some(r)) => r.linear_damping = Num(v),
            (Knob::GroundCoulomb, Some(r)) => r.ground_friction.coulomb = Num(v),
            (Knob::GroundViscous, Some(r)) => r.ground_friction.viscous = Num(v),
            (Knob::SineOmega, Some(r)) => {
                if let Some(s) = &mut r.disturbance.sine {
                    s.omega = Num(v);
                }
            }
            (Knob::GustStrength, Some(r)) => {
                if let Some(g) = &mut r.disturbance.gusts {
                    g.strength = Num(v);
                }
            }
            (Knob::Misalignment, _) => (theta, actuator) = (v, true),
            (Knob::Gain(i), _) => (gain[i], actuator) = (v, true),
            (Knob::DisturbanceScale, _) => dscale = Some(v),
            (Knob::ObstacleSpeed(j), _) => speed[j] = v,
            (Knob::ObstaclePhase(j), _) => phase[j] = v,
            (Knob::Start(i), _) => jitter[i] = v,
            (Knob::PositionNoise, _) => imp.position_noise = v,
            (Knob::VelocityNoise, _) => imp.velocity_noise = v,
            (Knob::ControlDelay, _) => imp.control_delay = v.max(0.0) as usize,
            (Knob::Dt, _) => w.dt = Some(Num(v)),
            (Knob::ObstaclePositionNoise, _) => imp.obstacles.position_noise = v,
            (Knob::ObstacleAngleNoise, _) => imp.obstacles.angle_noise = v,
            (Knob::ObstacleDelay, _) => imp.obstacles.delay = v.max(0.0) as usize,
            (Knob::ObstacleRate, _) => imp.obstacles.rate = (v.max(1.0)) as usize,
            (Knob::ObstacleRange, _) => imp.obstacles.range = v,
            // Rigid-only knobs on an ODE world are refused by validation.
            _ => {}
        }
    }
    Deferred {
        theta,
        gain,
        actuator,
        jitter,
        dscale,
        speed,
        phase,
    }
}

/// A rigid plant's actuator, disturbance scale and start jitter.
fn reshape_rigid(r: &mut RigidSpec, d: &Deferred, rot: &Matrix2<f64>, scale: &Matrix2<f64>) {
    if d.actuator {
        let b = rot * r.actuator.gain.matrix() * scale;
        r.actuator.gain = GainMatrix([
            [Num(b[(0, 0)]), Num(b[(0, 1)])],
            [Num(b[(1, 0)]), Num(b[(1, 1)])],
        ]);
    }
    if let Some(s) = d.dscale {
        let d = &mut r.disturbance;
        d.constant = [Num(d.constant[0].0 * s), Num(d.constant[1].0 * s)];
        if let Some(sine) = &mut d.sine {
            sine.amplitude = [Num(sine.amplitude[0].0 * s), Num(sine.amplitude[1].0 * s)];
        }
        if let Some(field) = &mut d.field {
            *field = [field[0].scaled(s), field[1].scaled(s)];
        }
    }
    r.start = [
        Num(r.start[0].0 + d.jitter[0]),
        Num(r.start[1].0 + d.jitter[1]),
    ];
}

/// An ODE plant's input matrix `g`, disturbance scale and start jitter.
fn reshape_ode(o: &mut OdeSpec, d: &Deferred, rot: &Matrix2<f64>) {
    if d.actuator {
        // Entry by entry, exactly: g'_rc = (R_r0 g_0c + R_r1 g_1c) s_c.
        let g = o.g.clone();
        for (row, out) in o.g.iter_mut().enumerate() {
            for (col, e) in out.iter_mut().enumerate() {
                let (a, b) = (rot[(row, 0)] * d.gain[col], rot[(row, 1)] * d.gain[col]);
                *e = Expr::combination(&[(a, &g[0][col]), (b, &g[1][col])]);
            }
        }
    }
    if let (Some(s), Some(wd)) = (d.dscale, &mut o.w) {
        *wd = [wd[0].scaled(s), wd[1].scaled(s)];
    }
    o.x0 = [Num(o.x0[0].0 + d.jitter[0]), Num(o.x0[1].0 + d.jitter[1])];
}

/// Speeds a motion law up by `s` about `t = 0`, then advances it by `tau` seconds.
fn retime(motion: &mut MotionLaw, s: f64, tau: f64) {
    match motion {
        MotionLaw::Static { .. } => {}
        MotionLaw::Linear { start, velocity } => {
            for i in 0..2 {
                velocity[i] = Num(velocity[i].0 * s);
                start[i] = Num(start[i].0 + velocity[i].0 * tau);
            }
        }
        MotionLaw::Circular {
            angular_speed,
            phase,
            ..
        } => {
            angular_speed.0 *= s;
            phase.0 += angular_speed.0 * tau;
        }
        MotionLaw::Waypoints { points } => {
            for p in points {
                p.t = Num(p.t.0 / s - tau);
            }
        }
    }
}
