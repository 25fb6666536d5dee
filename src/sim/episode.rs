//! One episode, as named stages: sense -> act -> actuate -> record, once per sample of the
//! world's [`TimeGrid`](crate::world::time::TimeGrid), ending at `t_f` exactly.
//!
//! A world is N bodies, and a one-body world is N = 1: the episode keeps one [`Lane`] per
//! body (its controller, sensing, delay line, judge and counts) around ONE plant that drives
//! them all. With several bodies, each lane's controller reads the zones the others published
//! at the previous sample (`control::peers`, the communication model) and the pair judge
//! measures body against body. The judges see the truth at the sense stage; the record stage
//! hands one typed row to the trace sink.

use super::lane::Lane;
use super::parallel::ActPool;
use super::record::{fail_summary, summarize};
use super::{RunOptions, SimError};
use crate::certify::{BodyGeometry, PairJudge};
use crate::control::broad::{Near, PeerReach};
use crate::control::peers::{PeerRule, PeerZone};
use crate::control::{Controller, PeerView};
use crate::plant::{Applied, Plant};
use crate::report::summary::{BodySummary, PlantFailure, Summary};
use crate::report::trace::{BodyRow, Distances, Layout, TraceRow, TraceSink};
use crate::requirement::Monitor;
use crate::world::bodies::{Communication, Fleet};
use crate::world::{Kinematics, World, assumptions, pair_premises};
use nalgebra::Vector2;

/// How a sample ended.
pub(super) enum Flow {
    /// The plant stepped: go on to the next sample.
    Go,
    /// The last sample, or confinement lost: the run is over.
    Done,
    /// The plant failed stepping from this sample (its row is recorded as evidence).
    Failed(PlantFailure),
}

/// The zones every body published, and the per-sample buffers of the shared stages.
struct Shared {
    rule: PeerRule,
    /// What each body published at the previous sample (at `k = 0`: its start, at rest).
    published: Vec<PeerZone>,
    next: Vec<PeerZone>,
    /// The step a published zone is moved by (the fleet's one `dt`).
    period: f64,
    /// Each body's `r_c + R_a`, and what its controller says of its reach at this sample.
    own: Vec<f64>,
    reaches: Vec<Option<PeerReach>>,
    /// Which zones each body's rows need at this sample (`control::broad`).
    near: Near,
    truth: Vec<Kinematics>,
    obstacles: Vec<Kinematics>,
    /// Whether `obstacles` holds a full [`Plant::obstacles`] call's poses.
    sensed: bool,
    debris: Vec<Kinematics>,
    engine: Vec<(usize, usize)>,
    inputs: Vec<(Vector2<f64>, f64)>,
    applied: Vec<Applied>,
    rows: Vec<BodyRow>,
    distances: Vec<f64>,
    swept: Vec<f64>,
    doubtful: Vec<bool>,
}

/// What one episode carries from sample to sample.
pub(super) struct Episode<'w, 'c, 's> {
    pub(super) lanes: Vec<Lane<'w, 'c>>,
    plant: Box<dyn Plant>,
    pairs: Option<PairJudge>,
    shared: Shared,
    sink: Option<&'s mut dyn TraceSink>,
    /// The requirements' monitor, which then holds the sink (`crate::requirement`).
    monitor: Option<Monitor<'s>>,
    /// The act stage's threads (`RunOptions::threads` above 1, several bodies).
    pool: Option<ActPool>,
}

impl Episode<'_, '_, '_> {
    /// Sense: the truth at `t` to every judge, and each body's view of the obstacles.
    pub(super) fn sense(&mut self, t: f64) {
        let sh = &mut self.shared;
        // The first sample writes every pose; later ones only those the plant may move.
        if sh.sensed {
            self.plant.refresh_obstacles(&mut sh.obstacles);
        } else {
            self.plant.obstacles(&mut sh.obstacles);
            sh.sensed = true;
        }
        for (i, lane) in self.lanes.iter_mut().enumerate() {
            lane.sense(t, self.plant.as_ref(), i, &sh.obstacles);
            sh.truth[i] = lane.truth;
        }
        if let Some(pairs) = &mut self.pairs {
            self.plant.engine_pairs(&mut sh.engine);
            pairs.observe(t, &sh.truth, &sh.engine);
        }
    }

    /// The pair judge's certificate so far (`None` for one body): what a stepped fleet's
    /// caller is told of the bodies' clearance to each other between samples.
    pub(super) fn pair_certificate(&self) -> Option<crate::certify::PairCertificate> {
        self.pairs.as_ref().map(PairJudge::certificate)
    }

    /// Measure: every body's sensor reading (each lane draws its own noise stream).
    pub(super) fn measure(&mut self) {
        for lane in &mut self.lanes {
            lane.measure();
        }
    }

    /// Act: every body on what the others published at the previous sample; returns whether
    /// any lost confinement (the run then stops).
    fn act(&mut self, t: f64) -> bool {
        let sh = &mut self.shared;
        if self.lanes.len() > 1 {
            for (slot, lane) in sh.reaches.iter_mut().zip(&self.lanes) {
                *slot = lane.controller.peer_reach();
            }
            let step = (sh.period, sh.rule);
            sh.near.update(&sh.published, &sh.own, &sh.reaches, step);
        }
        let view = |i: usize, own: f64| PeerView {
            zones: &sh.published,
            index: i,
            near: sh.near.of(i),
            own,
            rule: sh.rule,
        };
        let pooled = self.pool.as_mut();
        if !pooled.is_some_and(|pool| pool.act(t, &mut self.lanes, view)) {
            for (i, lane) in self.lanes.iter_mut().enumerate() {
                lane.act(t, view(i, lane.own));
            }
        }
        let mut lost = false;
        for (i, lane) in self.lanes.iter().enumerate() {
            let a = &lane.action;
            lost |= a.confinement_lost;
            if sh.rule == PeerRule::Reciprocal {
                sh.next[i] = PeerZone {
                    center: a.zone_center,
                    velocity: a.zone_velocity,
                    radius: lane.own,
                };
            }
        }
        if sh.rule == PeerRule::Reciprocal {
            std::mem::swap(&mut sh.published, &mut sh.next);
        }
        lost
    }

    /// Actuate: holds every (delayed) command over one step. A plant error ends the run at
    /// this sample, keeping the trace up to it as evidence, so it is handed back, not raised.
    fn actuate(&mut self) -> Result<(), crate::plant::PlantError> {
        let sh = &mut self.shared;
        for (lane, slot) in self.lanes.iter_mut().zip(sh.inputs.iter_mut()) {
            *slot = lane.delay.pass(lane.action.input, lane.action.torque);
        }
        self.plant.step_all(&sh.inputs, &mut sh.applied)?;
        for (lane, a) in self.lanes.iter_mut().zip(&sh.applied) {
            lane.tally.applied(a);
        }
        Ok(())
    }

    /// Record: hands the sample to the trace sink, if any, as one typed row.
    fn record(&mut self, t: f64, stepped: bool) -> Result<(), SimError> {
        let sink: &mut dyn TraceSink = match (self.monitor.as_mut(), self.sink.as_deref_mut()) {
            (Some(m), _) => m,
            (None, Some(s)) => s,
            (None, None) => return Ok(()),
        };
        let sh = &mut self.shared;
        self.plant.debris(&mut sh.debris);
        sh.rows.clear();
        sh.distances.clear();
        sh.swept.clear();
        for (lane, a) in self.lanes.iter().zip(&sh.applied) {
            sh.rows.push(lane.row(stepped.then_some(a.force)));
            sh.distances.extend_from_slice(lane.judge.distances());
        }
        for lane in &self.lanes {
            sh.swept.extend_from_slice(lane.judge.swept_bounds());
        }
        sh.doubtful.clear();
        for lane in &self.lanes {
            sh.doubtful.extend_from_slice(lane.judge.doubtful());
        }
        sink.record(&TraceRow {
            t,
            bodies: &sh.rows,
            obstacles: &sh.obstacles,
            debris: &sh.debris,
            distances: &sh.distances,
            swept: &sh.swept,
            doubtful: &sh.doubtful,
        })?;
        Ok(())
    }

    /// One sample `k` at time `t`: observe -> act -> apply -> judge -> record.
    fn sample(&mut self, at: (usize, f64, usize)) -> Result<Flow, SimError> {
        self.sense(at.1);
        self.measure();
        self.conclude(at)
    }

    /// The rest of sample `k` once sensed and measured: act -> apply -> record.
    pub(super) fn conclude(
        &mut self,
        (k, t, final_k): (usize, f64, usize),
    ) -> Result<Flow, SimError> {
        let lost = self.act(t);
        // Actuate, unless this is the last sample or the law is undefined from here on.
        let last = k == final_k || lost;
        let stepped = if last {
            Ok(false)
        } else {
            self.actuate().map(|()| true)
        };
        self.record(t, matches!(stepped, Ok(true)))?;
        match stepped {
            Err(e) => Ok(Flow::Failed(PlantFailure {
                step: k,
                time: t,
                message: e.to_string(),
            })),
            Ok(_) if last => Ok(Flow::Done),
            Ok(_) => {
                for lane in &mut self.lanes {
                    lane.tally.taken += 1;
                }
                Ok(Flow::Go)
            }
        }
    }
}

/// The bodies of one episode: their worlds (sharing time, obstacles and seed) and, for a
/// world of several, the file they came from (labels, communication, premises between them).
pub(crate) struct Bodies<'a> {
    /// Body `i`'s world.
    pub worlds: &'a [World],
    /// The multi-body file (`None` for a one-body world).
    pub fleet: Option<&'a Fleet>,
}

impl<'a> Bodies<'a> {
    /// The one body of a one-body world.
    pub(crate) fn one(world: &'a World) -> Bodies<'a> {
        Bodies {
            worlds: std::slice::from_ref(world),
            fleet: None,
        }
    }

    /// Every body of a multi-body world.
    pub(crate) fn of(fleet: &'a Fleet) -> Bodies<'a> {
        Bodies {
            worlds: &fleet.bodies,
            fleet: Some(fleet),
        }
    }

    fn communication(&self) -> Communication {
        self.fleet.map_or(Communication::On, |f| f.communication)
    }
}

/// Runs one episode of `bodies` on `plant`, body `i` driven by `controllers[i]`, handing each
/// sample's row to `sink` (when given) as it is made: nothing here grows with the horizon.
pub(crate) fn run_episode(
    bodies: &Bodies<'_>,
    plant: Box<dyn Plant>,
    controllers: Vec<(&mut dyn Controller, &str)>,
    options: &RunOptions,
    sink: Option<&mut dyn TraceSink>,
) -> Result<Summary, SimError> {
    let mut ep = begin(bodies, plant, controllers, options, sink)?;
    let grid = bodies.worlds[0].time_grid();
    let mut plant_error = None;
    for k in 0..=grid.steps {
        match ep.sample((k, grid.time(k), grid.steps))? {
            Flow::Go => {}
            Flow::Done => break,
            Flow::Failed(e) => {
                plant_error = Some(e);
                break;
            }
        }
    }
    Ok(finish(bodies, options, ep, plant_error))
}

/// An episode set up before its first sample: limits checked, one lane per body, the trace's
/// layout begun (the loop above, or `sim::stepper` one sample at a time).
pub(super) fn begin<'w, 'c, 's>(
    bodies: &Bodies<'w>,
    plant: Box<dyn Plant>,
    controllers: Vec<(&'c mut dyn Controller, &str)>,
    options: &RunOptions,
    mut sink: Option<&'s mut dyn TraceSink>,
) -> Result<Episode<'w, 'c, 's>, SimError> {
    let worlds = bodies.worlds;
    let first = &worlds[0];
    let mut steps = 0;
    for w in worlds {
        steps = options
            .limits
            .check(w, options.imperfections_for(w).control_delay)?;
    }
    if worlds.len() > 1 {
        options.limits.fleet_work(worlds, steps)?;
    }
    if sink.is_some() {
        options.limits.trace_of(worlds, steps)?;
    }
    let requirements = super::watch::requirement_set(bodies, options, steps)?;
    let grid = first.time_grid();
    debug_assert_eq!(grid.steps, steps);
    let n = worlds.len();
    let mut lanes = Vec::with_capacity(n);
    // Without a trace that shows them, a pruned obstacle's distances are not measured.
    // A requirement's clearance reads every distance.
    let far =
        (sink.is_some() && options.trace_distances == Distances::All) || requirements.is_some();
    let shown = super::watch::far_measured(first, far, requirements.is_some(), options);
    for (i, (w, c)) in worlds.iter().zip(controllers).enumerate() {
        let mut lane = Lane::new(w, i, c, options, steps)?;
        lane.judge.set_far_distances_of(&shown);
        lane.judge.set_moving(plant.moving_obstacles());
        lanes.push(lane);
    }
    let pairs = if n > 1 {
        Some(pair_judge(worlds)?)
    } else {
        None
    };
    let (n_obs, n_debris) = (first.obstacles.len(), plant.debris_count());
    // With requirements, the monitor holds the sink and sees every row on its way to it.
    let mut monitor = requirements.map(|set| Monitor::new(set, worlds, sink.take()));
    let begun: Option<&mut dyn TraceSink> = match monitor.as_mut() {
        Some(m) => Some(m),
        None => sink.as_deref_mut().map(|s| s as &mut dyn TraceSink),
    };
    if let Some(s) = begun {
        let layout = Layout {
            bodies: n,
            obstacles: n_obs,
            debris: n_debris,
        };
        s.begin(layout, steps.saturating_add(1))?;
    }
    Ok(Episode {
        shared: shared(bodies, &lanes, n_debris),
        lanes,
        plant,
        pairs,
        sink,
        monitor,
        pool: ActPool::new(options.threads, n),
    })
}

/// The pair judge over the bodies' true geometry.
fn pair_judge(worlds: &[World]) -> Result<PairJudge, SimError> {
    let geometry: Vec<BodyGeometry> = worlds
        .iter()
        .map(|w| BodyGeometry {
            shape: w.body_shape(),
            reach: w.body_radius(),
        })
        .collect();
    Ok(PairJudge::new(&geometry)?)
}

/// The shared buffers, every body's zone published at its start, at rest.
fn shared(bodies: &Bodies<'_>, lanes: &[Lane<'_, '_>], debris: usize) -> Shared {
    let n = lanes.len();
    let start: Vec<PeerZone> = bodies
        .worlds
        .iter()
        .zip(lanes)
        .map(|(w, lane)| PeerZone {
            center: w.start(),
            velocity: Vector2::zeros(),
            radius: lane.own,
        })
        .collect();
    let obstacles = bodies.worlds[0].obstacles.len();
    Shared {
        rule: match bodies.communication() {
            Communication::On => PeerRule::Reciprocal,
            Communication::Off => PeerRule::Static,
        },
        published: start.clone(),
        next: start,
        period: bodies.worlds[0].dt(),
        own: lanes.iter().map(|l| l.own).collect(),
        reaches: vec![None; n],
        near: Near::default(),
        truth: vec![Kinematics::rest(); n],
        obstacles: vec![Kinematics::rest(); obstacles],
        sensed: false,
        debris: vec![Kinematics::rest(); debris],
        engine: Vec::new(),
        inputs: vec![(Vector2::zeros(), 0.0); n],
        applied: vec![Applied::default(); n],
        rows: Vec::with_capacity(n),
        distances: Vec::with_capacity(n * obstacles),
        swept: Vec::with_capacity(n * obstacles),
        doubtful: Vec::with_capacity(n * obstacles),
    }
}

/// Every body's summary from its judge and counts; one body's is the run's, several are
/// joined with the pair certificate and the premises between them.
pub(super) fn finish(
    bodies: &Bodies<'_>,
    options: &RunOptions,
    ep: Episode<'_, '_, '_>,
    plant_error: Option<PlantFailure>,
) -> Summary {
    let monitor = ep.monitor;
    let mut summary = summarize_all(bodies, options, ep.lanes, ep.pairs, plant_error);
    if let Some(m) = &monitor {
        summary.requirements = m.results(crate::requirement::certified::robustness(&summary));
    }
    summary
}

/// Each lane's summary, joined with the pair certificate for a fleet.
fn summarize_all(
    bodies: &Bodies<'_>,
    options: &RunOptions,
    lanes: Vec<Lane<'_, '_>>,
    pairs: Option<PairJudge>,
    plant_error: Option<PlantFailure>,
) -> Summary {
    let mut results = Vec::with_capacity(lanes.len());
    for lane in lanes {
        let w = lane.world;
        let seed = options.seed.unwrap_or(w.seed);
        let carried = (lane.name.as_str(), lane.controller.carries_guarantee());
        let assessed = assumptions::assess(w);
        let mut s = summarize(w, carried, seed, &lane.judge, &lane.tally, assessed);
        if let Some(e) = &plant_error {
            fail_summary(&mut s, e.clone());
        }
        results.push(s);
    }
    let (Some(fleet), Some(pairs)) = (bodies.fleet, pairs) else {
        return results.swap_remove(0);
    };
    let seed = options.seed.unwrap_or(fleet.seed());
    let parts = fleet
        .labels
        .iter()
        .cloned()
        .zip(results)
        .map(|(label, summary)| BodySummary { label, summary })
        .collect();
    Summary::join(
        &fleet.name,
        (seed, fleet.bodies[0].horizon.0),
        parts,
        pairs.certificate(),
        pair_premises::assess(fleet),
    )
}
