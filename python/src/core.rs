//! One episode of a world, one body or a fleet, stepped by the policy's actions: what the
//! Gymnasium environments (one body) and the PettingZoo one (every body an agent) share.
//!
//! The action is the policy's input. Unfiltered, it is the plant input itself (a force for a
//! rigid body, `u` for the first-order plant) and the run carries no guarantee (`none`).
//! Filtered, it is the nominal zone velocity `u_nom` of the VCZ-CBF: the CBF-QP filters it
//! (avoid rows never relaxed, the reach row with its slack; in a fleet, one row per other
//! zone), the zone moves by the filtered `u_c`, and the confinement law keeps the body in the
//! zone; the run then carries the method's guarantee under its premises, as `vcz run` does,
//! void where they fail. A body given no action is driven by the world's own law: zero input
//! unfiltered, the nominal law filtered (then exactly as in `vcz run`).

use crate::owned::Owned;
use crate::world::World;
use nalgebra::Vector2;
use std::cell::Cell;
use std::path::PathBuf;
use std::rc::Rc;
use std::sync::Arc;
use vcz::app;
use vcz::control::broad::PeerReach;
use vcz::control::vcz::VczController;
use vcz::control::{Action, Controller, Observation};
use vcz::sim::{self, ControllerFactory, PairFacts, RunOptions, RunResult, StepFacts};
use vcz::world::bodies::Fleet;

/// Reward: the step's progress towards the target, less this on the step a touch is found,
/// plus this at the end of a certified run.
const BONUS: f64 = 10.0;

/// A body's latest action (`None`: the world's own law), shared with its controller.
type Slot = Rc<Cell<Option<Vector2<f64>>>>;

/// Applies the policy's action as the plant input.
struct Direct(Slot);

impl Controller for Direct {
    fn act(&mut self, obs: &Observation) -> Action {
        Action {
            input: self.0.get().unwrap_or_else(Vector2::zeros),
            zone_center: obs.position,
            ..Action::default()
        }
    }
}

/// Hands the policy's action to the VCZ-CBF as its nominal zone velocity.
struct Filtered(VczController, Slot);

impl Controller for Filtered {
    fn act(&mut self, obs: &Observation) -> Action {
        self.0.steer(self.1.get());
        self.0.act(obs)
    }

    fn carries_guarantee(&self) -> bool {
        self.0.carries_guarantee()
    }

    fn peer_reach(&self) -> Option<PeerReach> {
        self.0.peer_reach()
    }
}

/// The end of an episode: its verdict, run id and `summary.json`.
pub type End = (String, String, String);

/// One environment: its world, mode, the episode under way and what its last step said.
pub struct Core {
    fleet: Arc<Fleet>,
    bytes: Vec<u8>,
    filter: bool,
    high: f64,
    out: Option<PathBuf>,
    slots: Vec<Slot>,
    episode: Option<Owned>,
    seed: u64,
    options: RunOptions,
    /// Per body: the distance to its target, whether a touch was found (obstacle or pair).
    distance: Vec<f64>,
    touched: Vec<bool>,
    /// The last observations, `dim()` a body (kept after the episode is closed).
    obs: Vec<f64>,
    /// The last step's reward and facts per body, and the pair judge's.
    rewards: Vec<f64>,
    facts: Vec<StepFacts>,
    pair: Option<PairFacts>,
    started: bool,
}

// SAFETY: a `Core` is reached from one thread at a time (`&mut` in the vector environment's
// pool, which joins before the call returns). Its `Rc` slots are cloned only into its own
// episode's controllers, and the episode (`Owned`) owns everything it reaches, so moving a
// `Core` moves every holder of each reference count at once.
unsafe impl Send for Core {}

impl Core {
    pub fn new(
        world: &World,
        filter: bool,
        high: f64,
        out: Option<PathBuf>,
    ) -> Result<Core, String> {
        let fleet = world.shared();
        let bytes = app::world_bytes(&fleet.bodies[0]).map_err(|e| e.to_string())?;
        if !(high.is_finite() && high > 0.0) {
            return Err(format!("action_high must be a positive number, not {high}"));
        }
        let n = fleet.body_count();
        let name = if filter { "gym:filter" } else { "gym:direct" };
        // The factory only names the runs (their run id and `controller`); the stepper is
        // given the controllers themselves.
        let factory = ControllerFactory::new(name, |_| Err("built by the environment".into()));
        Ok(Core {
            seed: fleet.seed(),
            fleet,
            bytes,
            filter,
            high,
            out,
            slots: (0..n).map(|_| Rc::new(Cell::new(None))).collect(),
            episode: None,
            options: RunOptions {
                record_trace: true,
                factory: Some(factory),
                ..RunOptions::default()
            },
            distance: vec![0.0; n],
            touched: vec![false; n],
            obs: Vec::new(),
            rewards: vec![0.0; n],
            facts: Vec::with_capacity(n),
            pair: None,
            started: false,
        })
    }

    pub fn fleet(&self) -> &Fleet {
        &self.fleet
    }

    /// How many bodies (agents).
    pub fn bodies(&self) -> usize {
        self.slots.len()
    }

    /// A body's observation length: `t, x, y, vx, vy, spin`, five per obstacle ball, and
    /// its target's `x, y, radius`.
    pub fn dim(&self) -> usize {
        9 + 5 * self.fleet.bodies[0].obstacles.len()
    }

    fn name(&self) -> &'static str {
        if self.filter {
            "gym:filter"
        } else {
            "gym:direct"
        }
    }

    /// Body `i`'s controller, as `vcz run` builds the VCZ-CBF of a body among `peers`.
    fn controller(&self, i: usize) -> Result<Box<dyn Controller>, String> {
        let slot = Rc::clone(&self.slots[i]);
        if !self.filter {
            return Ok(Box::new(Direct(slot)));
        }
        let peers = self.bodies() - 1;
        let w = &self.fleet.bodies[i];
        let c = sim::vcz_controller_with(w, None, self.options.qp_solver)
            .and_then(|c| c.with_peers(peers))
            .map_err(|e| e.to_string())?;
        Ok(Box::new(Filtered(c, slot)))
    }

    /// Starts a new episode (`seed`: the plant's and sensors' seed; `None`: the next one).
    pub fn reset(&mut self, seed: Option<u64>) -> Result<(), String> {
        if let Some(s) = seed {
            self.seed = s;
        } else if self.started {
            self.seed = self.seed.wrapping_add(1);
        }
        self.started = true;
        self.episode = None;
        for s in &self.slots {
            s.set(None);
        }
        let controllers = (0..self.bodies())
            .map(|i| self.controller(i))
            .collect::<Result<Vec<_>, _>>()?;
        self.options.seed = Some(self.seed);
        let ep = Owned::new(
            Arc::clone(&self.fleet),
            controllers,
            self.name(),
            &self.options,
            self.out.is_some(),
        )
        .map_err(|e| format!("{}: {e}", self.fleet.source.display()))?;
        self.episode = Some(ep);
        self.touched.fill(false);
        self.rewards.fill(0.0);
        self.refresh();
        for i in 0..self.bodies() {
            self.distance[i] = self.to_target(i);
        }
        Ok(())
    }

    /// Body `i`'s distance to its target, from its last observation.
    fn to_target(&self, i: usize) -> f64 {
        let o = &self.obs[i * self.dim()..(i + 1) * self.dim()];
        let t = &self.fleet.bodies[i].target.center;
        (Vector2::new(o[1], o[2]) - Vector2::new(t[0].0, t[1].0)).norm()
    }

    /// Copies the episode's observations and facts into the kept ones.
    fn refresh(&mut self) {
        let Some(ep) = &self.episode else {
            return;
        };
        self.obs.clear();
        self.facts.clear();
        for (i, w) in self.fleet.bodies.iter().enumerate() {
            let o = ep.observation(i);
            self.obs.extend_from_slice(&[
                o.t,
                o.position.x,
                o.position.y,
                o.velocity.x,
                o.velocity.y,
                o.spin,
            ]);
            for b in o.obstacles {
                self.obs.extend_from_slice(&[
                    b.center.x,
                    b.center.y,
                    b.velocity.x,
                    b.velocity.y,
                    b.radius,
                ]);
            }
            let t = &w.target;
            self.obs
                .extend_from_slice(&[t.center[0].0, t.center[1].0, t.radius.0]);
            self.facts.push(ep.facts(i));
        }
        self.pair = ep.pair_facts();
    }

    /// Writes the last observations into `out` (`bodies() * dim()` values; zeros before the
    /// first reset).
    pub fn observe(&self, out: &mut [f64]) {
        if self.obs.len() == out.len() {
            out.copy_from_slice(&self.obs);
        } else {
            out.fill(0.0);
        }
    }

    /// The last step's rewards, one a body.
    pub fn rewards(&self) -> &[f64] {
        &self.rewards
    }

    /// Each body's facts after the last sample sensed (empty before the first reset).
    pub fn facts(&self) -> &[StepFacts] {
        &self.facts
    }

    /// The pair judge's facts (`None` for one body, or before the first reset).
    pub fn pair(&self) -> Option<PairFacts> {
        self.pair
    }

    pub fn running(&self) -> bool {
        self.episode.as_ref().is_some_and(|e| !e.done())
    }

    /// Applies each body's action (clipped to the box; `None`: the world's own law) at the
    /// sensed sample and steps to the next. Returns whether the episode ended, and its end.
    pub fn step(&mut self, actions: &[Option<[f64; 2]>]) -> Result<(bool, Option<End>), String> {
        if actions.len() != self.bodies() {
            return Err(format!(
                "{} action(s) for {} bod(ies)",
                actions.len(),
                self.bodies()
            ));
        }
        let high = self.high;
        let clip = |v: f64| {
            if v.is_nan() {
                0.0
            } else {
                v.clamp(-high, high)
            }
        };
        for (slot, a) in self.slots.iter().zip(actions) {
            slot.set(a.map(|a| Vector2::new(clip(a[0]), clip(a[1]))));
        }
        let started = self.started;
        let Some(ep) = self.episode.as_mut().filter(|e| !e.done()) else {
            return Err(if started {
                "step() after the episode ended: call reset() first".into()
            } else {
                "step() before reset(): call reset() first".into()
            });
        };
        let mut done = ep.step().map_err(|e| e.to_string())?;
        // The last sample's action acts on nothing: it is concluded with this one, so that
        // an episode is `N` steps, each of which moves the body.
        if !done && ep.at_last() {
            done = ep.step().map_err(|e| e.to_string())?;
        }
        self.refresh();
        self.reward();
        if !done {
            return Ok((false, None));
        }
        let end = self.finish()?;
        if end.0 == "certified" {
            self.rewards.iter_mut().for_each(|r| *r += BONUS);
        }
        Ok((true, Some(end)))
    }

    /// Each body's progress towards its target, less the penalty on the step its first
    /// touch (of an obstacle, or of another body) is found.
    fn reward(&mut self) {
        let pair = self.pair.and_then(|p| p.touched);
        for i in 0..self.bodies() {
            let now = self.to_target(i);
            let mut r = self.distance[i] - now;
            self.distance[i] = now;
            let hit = self.facts[i].judge.violated || pair.is_some_and(|(a, b)| a == i || b == i);
            if hit && !self.touched[i] {
                self.touched[i] = true;
                r -= BONUS;
            }
            self.rewards[i] = r;
        }
    }

    /// Closes the episode: the verdict, the run id (as `vcz run` would stamp this run) and
    /// `summary.json`; writes the result set into `out` when the environment has one. The
    /// episode's last observations stay readable until the next reset.
    fn finish(&mut self) -> Result<End, String> {
        let id = app::run_id(&self.bytes, self.seed, app::Origin::Run, &self.options);
        let Some(ep) = self.episode.take() else {
            return Err("no episode to finish".into());
        };
        let (mut summary, trace) = ep.finish();
        summary.run_id = Some(id.clone());
        let verdict = summary.verdict.as_str().to_string();
        let mut result = RunResult { summary, trace };
        if let Some(dir) = &self.out {
            let dir = dir.join(format!("seed-{}", self.seed));
            app::write_results(&dir, &self.bytes, &mut result, &id, &[])
                .map_err(|e| e.to_string())?;
        }
        let json = app::summary_json(&result);
        Ok((verdict, id, json))
    }
}
