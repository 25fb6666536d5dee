//! The multi-body loop: observe -> act (every body) -> apply -> judge -> record, once per
//! sample of the shared grid.
//!
//! Each body is today's pieces (`body.rs`): its own `VczController`, its own [`Judge`] against
//! the obstacles, its own counts. What joins them: every body reads the other zones that
//! were published at the previous sample (`control::peers`, the communication model), the
//! plant steps them together, and the pair judge measures body against body.
//!
//! [`Judge`]: crate::certify::Judge

mod body;
mod verdict;

pub use crate::certify::{BodyGeometry, PairCertificate, PairContact, PairJudge};

use super::record::{fail_summary, summarize};
use super::{RunOptions, SimError};
use crate::control::Controller;
use crate::control::peers::{PeerRule, PeerZone};
use crate::plant::fleet::{FleetPlant, fleet_plant};
use crate::plant::{Applied, PlantError};
use crate::report::fleet::{BodyRow, FleetSummary, trace_header, trace_row};
use crate::report::summary::PlantFailure;
use crate::world::Kinematics;
use crate::world::bodies::{Communication, Fleet};
use body::FleetBody;
use nalgebra::Vector2;
use std::io::Write;

/// Runs a multi-body world and returns its summary, writing `trace.csv`'s bytes to `trace`
/// row by row when given (nothing kept in proportion to the horizon). Of `options`, the seed
/// and the limits apply; the controller is every body's VCZ, without imperfections.
pub fn run_fleet(
    fleet: &Fleet,
    options: &RunOptions,
    mut trace: Option<&mut dyn Write>,
) -> Result<FleetSummary, SimError> {
    let first = &fleet.bodies[0];
    let steps = options.limits.check(first, 0)?;
    let seed = options.seed.unwrap_or(fleet.seed());
    let grid = fleet.time_grid();
    debug_assert_eq!(grid.steps, steps);
    let n = fleet.bodies.len();
    let mut bodies = Vec::with_capacity(n);
    for w in &fleet.bodies {
        bodies.push(FleetBody::new(w, n - 1)?);
    }
    let geometry: Vec<BodyGeometry> = fleet
        .bodies
        .iter()
        .map(|w| BodyGeometry {
            shape: w.body_shape(),
            reach: w.body_radius(),
        })
        .collect();
    let mut pairs = PairJudge::new(&geometry)?;
    let mut plant = fleet_plant(fleet, seed)?;
    let mut loop_ = Loop::new(fleet, &bodies);
    if let Some(w) = trace.as_deref_mut() {
        let header = trace_header(n, fleet.obstacles().len());
        w.write_all(header.as_bytes()).map_err(io)?;
    }
    let mut failure = None;
    for k in 0..=grid.steps {
        let t = grid.time(k);
        loop_.sense(t, plant.as_mut(), &mut bodies, &mut pairs);
        let lost = loop_.act(t, &mut bodies);
        let last = k == grid.steps || lost;
        let stepped = if last {
            Ok(())
        } else {
            loop_.apply(plant.as_mut(), &mut bodies)
        };
        if let Some(w) = trace.as_deref_mut() {
            loop_.record(t, w)?;
        }
        if let Err(e) = stepped {
            failure = Some(PlantFailure {
                step: k,
                time: t,
                message: e.to_string(),
            });
            break;
        }
        if last {
            break;
        }
        for b in &mut bodies {
            b.tally.taken += 1;
        }
    }
    let mut results = Vec::with_capacity(n);
    for b in bodies {
        let carried = ("vcz", b.controller.carries_guarantee());
        let mut s = summarize(b.world, carried, seed, &b.judge, &b.tally, b.assessed);
        if let Some(e) = &failure {
            fail_summary(&mut s, e.clone());
        }
        results.push(s);
    }
    Ok(verdict::summarize(
        fleet,
        seed,
        results,
        pairs.certificate(),
    ))
}

fn io(e: std::io::Error) -> SimError {
    SimError::Trace(crate::report::ReportError::Io {
        path: "trace.csv".into(),
        source: e,
    })
}

/// The per-sample buffers of the shared loop.
struct Loop {
    rule: PeerRule,
    /// What each body published at the previous sample (at `k = 0`: its start, at rest).
    published: Vec<PeerZone>,
    next: Vec<PeerZone>,
    peers: Vec<PeerZone>,
    truth: Vec<Kinematics>,
    obstacles: Vec<Kinematics>,
    engine: Vec<(usize, usize)>,
    actions: Vec<crate::control::Action>,
    inputs: Vec<(Vector2<f64>, f64)>,
    applied: Vec<Applied>,
    rows: Vec<BodyRow>,
    poses: Vec<[f64; 3]>,
    line: String,
}

impl Loop {
    fn new(fleet: &Fleet, bodies: &[FleetBody]) -> Loop {
        let n = bodies.len();
        let start: Vec<PeerZone> = bodies
            .iter()
            .enumerate()
            .map(|(i, b)| PeerZone {
                center: fleet.start(i),
                velocity: Vector2::zeros(),
                radius: b.own,
            })
            .collect();
        Loop {
            rule: match fleet.communication {
                Communication::On => PeerRule::Reciprocal,
                Communication::Off => PeerRule::Static,
            },
            published: start.clone(),
            next: start,
            peers: Vec::with_capacity(n),
            truth: vec![Kinematics::rest(); n],
            obstacles: vec![Kinematics::rest(); fleet.obstacles().len()],
            engine: Vec::new(),
            actions: vec![crate::control::Action::default(); n],
            inputs: vec![(Vector2::zeros(), 0.0); n],
            applied: vec![Applied::default(); n],
            rows: Vec::with_capacity(n),
            poses: Vec::with_capacity(fleet.obstacles().len()),
            line: String::new(),
        }
    }

    /// The truth at `t` to every judge, and each body's view of the obstacles.
    fn sense(
        &mut self,
        t: f64,
        plant: &mut dyn FleetPlant,
        bodies: &mut [FleetBody],
        pairs: &mut PairJudge,
    ) {
        plant.bodies(&mut self.truth);
        plant.obstacles(&mut self.obstacles);
        plant.engine_pairs(&mut self.engine);
        for (i, b) in bodies.iter_mut().enumerate() {
            plant.engine_contacts(i, &mut b.touching);
            b.sense(t, &self.truth[i], &self.obstacles);
        }
        pairs.observe(t, &self.truth, &self.engine);
    }

    /// Every body acts on what the others published at the previous sample; returns whether
    /// any lost confinement (the run then stops, as a single body's does).
    fn act(&mut self, t: f64, bodies: &mut [FleetBody]) -> bool {
        let mut lost = false;
        for (i, b) in bodies.iter_mut().enumerate() {
            self.peers.clear();
            let others = self.published.iter().enumerate().filter(|(j, _)| *j != i);
            self.peers.extend(others.map(|(_, z)| *z));
            let a = b.act(t, &self.truth[i], &self.peers, self.rule);
            lost |= a.confinement_lost;
            if self.rule == PeerRule::Reciprocal {
                self.next[i] = PeerZone {
                    center: a.zone_center,
                    velocity: a.zone_velocity,
                    radius: b.own,
                };
            }
            self.actions[i] = a;
            self.inputs[i] = (a.input, a.torque);
        }
        std::mem::swap(&mut self.published, &mut self.next);
        if self.rule == PeerRule::Reciprocal {
            self.next.copy_from_slice(&self.published);
        }
        lost
    }

    /// Holds every command over one step.
    fn apply(
        &mut self,
        plant: &mut dyn FleetPlant,
        bodies: &mut [FleetBody],
    ) -> Result<(), PlantError> {
        plant.step(&self.inputs, &mut self.applied)?;
        for (b, a) in bodies.iter_mut().zip(&self.applied) {
            b.tally.applied(a);
        }
        Ok(())
    }

    fn record(&mut self, t: f64, out: &mut dyn Write) -> Result<(), SimError> {
        self.rows.clear();
        for (k, a) in self.truth.iter().zip(&self.actions) {
            self.rows.push(body::row(k, a, a.input));
        }
        self.poses.clear();
        let poses = self
            .obstacles
            .iter()
            .map(|o| [o.position.x, o.position.y, o.angle]);
        self.poses.extend(poses);
        self.line.clear();
        trace_row(&mut self.line, t, &self.rows, &self.poses);
        out.write_all(self.line.as_bytes()).map_err(io)
    }
}
