//! The VCZ-CBF controller: the CBF-QP moves the zone center `c`, a confinement law keeps the
//! body inside the zone (paper Steps 1 and 2).

use super::barrier::{self, ReachSchedule};
use super::broad::{self, PeerReach};
use super::confine::{AngularBarrier, Cascade, FirstOrder};
use super::deadlock::RightHand;
use super::far::FarRows;
use super::peers::{PeerZone, peer_row};
use super::qp::{CbfQp, Constraint, QpConfig, QpError, QpSolution};
use super::rows::{ball_row, far_cap, shape_row};
use super::shape::Part;
use super::{Action, Controller, Observation, PeerView, QpStatus};
use nalgebra::Vector2;

/// The confinement law the zone is held with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Confinement {
    /// Paper eq. 10, for `x' = f + g u + w`.
    FirstOrder(FirstOrder),
    /// DESIGN §2.3, for force-driven bodies; with an angular-rate barrier if the body turns.
    Cascade(Cascade, Option<AngularBarrier>),
    /// A plain PD tracker of `c`, `F = kp (c - x) + kd (u_c - v)`: the baseline the cascade is
    /// measured against. It has no barrier, so it never declares confinement lost.
    Pd {
        /// Stiffness, N/m.
        kp: f64,
        /// Damping, N s/m.
        kd: f64,
    },
}

/// Everything the VCZ controller is configured with (none of it about the plant).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VczConfig {
    /// `r_c`.
    pub zone_radius: f64,
    /// `b_R`.
    pub target: Vector2<f64>,
    /// `r_r(t)`.
    pub reach: ReachSchedule,
    /// `alpha` for avoid.
    pub alpha_avoid: f64,
    /// `alpha` for reach.
    pub alpha_reach: f64,
    /// `(gain, max_speed)` of `u_nom = sat(gain (b_R - c))`, if any.
    pub nominal: Option<(f64, f64)>,
    /// The right-hand rule on the nominal near other zones ([`super::deadlock`]), if any.
    pub right_hand: Option<RightHand>,
    /// Controller period `h` (the zone is integrated exactly under hold: `c += h u_c`).
    pub period: f64,
    /// The confinement law.
    pub confinement: Confinement,
}

/// `u_nom = sat_vmax(k (b_R - c))`.
pub fn nominal_velocity(
    gain: f64,
    max_speed: f64,
    target: Vector2<f64>,
    at: Vector2<f64>,
) -> Vector2<f64> {
    let u = (target - at) * gain;
    let n = u.norm();
    if n > max_speed {
        u * (max_speed / n)
    } else {
        u
    }
}

/// The `shape` obstacle model: one avoid row per convex part (crate docs, "The shape barrier").
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeModel {
    /// Every obstacle's convex parts, in world order.
    pub parts: Vec<Part>,
    /// `R_a`, the body's bounding radius about its reference point.
    pub body_radius: f64,
}

/// The VCZ-CBF controller for one run.
pub struct VczController {
    config: VczConfig,
    qp: CbfQp,
    center: Vector2<f64>,
    last_feasible: Vector2<f64>,
    avoid: Vec<Constraint>,
    shapes: Option<ShapeModel>,
    /// The zone velocity low-passed for the cascade's feed-forward (zero until the first QP).
    filtered_zone_velocity: Vector2<f64>,
    /// The widening velocity funnel's width now (when the cascade widens under saturation).
    funnel: Option<f64>,
    /// Avoid rows of the obstacles (or their parts); the other bodies' zones follow them.
    own_rows: usize,
    /// The most other bodies' zones this controller may be given ([`super::peers`]; 0 alone).
    peers: usize,
    /// A caller's nominal zone velocity in place of the goal-seeking one ([`Self::steer`]).
    steered: Option<Vector2<f64>>,
    /// The still obstacles whose rows cannot bind, left out of the QP ([`super::far`]).
    far: FarRows,
}

impl VczController {
    /// Starts the zone at `c(0) = start` (so `xi1(0) = 0`).
    pub fn new(
        config: VczConfig,
        qp: QpConfig,
        obstacles: usize,
        start: Vector2<f64>,
    ) -> Result<Self, QpError> {
        Ok(VczController {
            config,
            qp: CbfQp::new(obstacles, qp)?,
            center: start,
            last_feasible: Vector2::zeros(),
            avoid: vec![Constraint::default(); obstacles],
            shapes: None,
            filtered_zone_velocity: Vector2::zeros(),
            funnel: match config.confinement {
                Confinement::Cascade(law, _) => law.widening.map(|_| law.rho0),
                _ => None,
            },
            own_rows: obstacles,
            peers: 0,
            steered: None,
            far: FarRows::new(
                config.alpha_avoid,
                config.period,
                config.zone_radius,
                far_cap(&config, qp.speed_limit),
            ),
        })
    }

    /// The same controller building every avoid row at every sample (no [`super::far`]
    /// skip): the reference its answers are checked against.
    pub fn without_far_skip(mut self) -> Self {
        let cfg = &self.config;
        self.far = FarRows::new(cfg.alpha_avoid, cfg.period, cfg.zone_radius, None);
        self
    }

    /// The broad phase over still obstacles (its counters).
    pub fn far_rows(&self) -> &FarRows {
        &self.far
    }

    /// The same controller with up to `peers` more avoid rows, one per other body's zone that
    /// the broad phase keeps ([`super::broad`]), written from [`Observation::peers`] at each
    /// [`Controller::act`] ([`VczController::push_peers`]). Nothing is sized for them here: the
    /// rows and the QP grow to the near peers a sample has.
    pub fn with_peers(mut self, peers: usize) -> Result<Self, QpError> {
        self.peers = peers;
        Ok(self)
    }

    /// Appends the peer rows for this sample, after the obstacles' ([`Self::fill_avoid`]),
    /// from what the others published ([`super::peers`]), one per zone of
    /// [`PeerView::others`], in file order.
    fn push_peers(&mut self, view: &PeerView<'_>) {
        let cfg = &self.config;
        let c = self.center;
        let row = |z: &PeerZone| peer_row(c, view.own, z, cfg.period, cfg.alpha_avoid, view.rule);
        // The broad phase's list, read straight (the general iterator's chain was 4 % of a
        // 256-body run); the same rows in the same order.
        match view.near {
            Some(near) => {
                self.avoid.reserve(near.len());
                for &j in near {
                    if let Some(z) = view.zones.get(j as usize) {
                        self.avoid.push(row(z));
                    }
                }
            }
            None => self.avoid.extend(view.others().map(row)),
        }
    }

    /// The controller of the `shape` model: its avoid rows are `model`'s parts, placed by
    /// [`super::Observation::poses`], instead of the obstacles' balls.
    pub fn with_shapes(
        config: VczConfig,
        qp: QpConfig,
        model: ShapeModel,
        start: Vector2<f64>,
    ) -> Result<Self, QpError> {
        let mut c = VczController::new(config, qp, model.parts.len(), start)?;
        c.shapes = Some(model);
        Ok(c)
    }

    /// Fills the avoid rows at zone centre `c` (paper eq. 6, or its shape analogue), each
    /// grown by how far the zone and the obstacle can close in over half a step: for balls,
    /// the rows of [`FarRows::near`] only, compacted in world order.
    fn fill_avoid(&mut self, obs: &Observation, c: Vector2<f64>) {
        let cfg = &self.config;
        let speed = self.last_feasible.norm();
        match &self.shapes {
            None => {
                self.avoid.clear();
                for &j in self.far.near() {
                    if let Some(o) = obs.obstacles.get(j) {
                        self.avoid.push(ball_row(o, c, speed, cfg));
                    }
                }
            }
            Some(model) => {
                self.avoid.truncate(self.own_rows);
                for (slot, part) in self.avoid.iter_mut().zip(&model.parts) {
                    if let Some(pose) = obs.poses.get(part.obstacle) {
                        let seen = obs.obstacles.get(part.obstacle);
                        *slot = shape_row(part, pose, seen, (c, speed), cfg, model.body_radius);
                    }
                }
            }
        }
    }

    /// The QP solver (for its counters).
    pub fn qp(&self) -> &CbfQp {
        &self.qp
    }

    /// The QP solver, mutably (to capture its problems).
    pub fn qp_mut(&mut self) -> &mut CbfQp {
        &mut self.qp
    }

    /// The zone center now.
    pub fn center(&self) -> Vector2<f64> {
        self.center
    }

    /// Makes `nominal` the QP's `u_nom` from the next sample on (`None`: the world's
    /// goal-seeking law again): the CBF-QP then filters a policy's zone velocity, and the
    /// confinement law tracks the zone as ever. Clamped to the nominal law's `max_speed`
    /// where the world has one, so that the zone is no faster than its premises assumed.
    pub fn steer(&mut self, nominal: Option<Vector2<f64>>) {
        self.steered = nominal.map(|u| match self.config.nominal {
            _ if !u.iter().all(|x| x.is_finite()) => Vector2::zeros(),
            Some((_, vmax)) if u.norm() > vmax => u * (vmax / u.norm()),
            _ => u,
        });
    }
}

impl VczController {
    /// The sample's CBF-QP (paper eq. 9) on the obstacle rows [`Self::fill_avoid`] builds and
    /// the peers' rows after them.
    fn solve(
        &mut self,
        obs: &Observation,
        c: Vector2<f64>,
        reach: &Constraint,
        nominal: Vector2<f64>,
    ) -> QpSolution {
        self.fill_avoid(obs, c);
        if self.peers > 0 {
            self.push_peers(&obs.peers);
        }
        self.qp
            .solve(&self.avoid, reach, nominal, self.last_feasible)
    }

    /// The QP's nominal zone velocity (eq. 9's objective): a caller's steer, else the nominal
    /// law toward the target; turned by the right-hand rule near a peer (`deadlock`), which
    /// changes the objective only, never a row.
    fn nominal(&self, c: Vector2<f64>, obs: &Observation) -> Vector2<f64> {
        let cfg = &self.config;
        let nominal = self.steered.unwrap_or_else(|| {
            cfg.nominal.map_or(Vector2::zeros(), |(k, v)| {
                nominal_velocity(k, v, cfg.target, c)
            })
        });
        match cfg.right_hand {
            Some(rule) => rule.turn(nominal, c, cfg.period, &obs.peers),
            None => nominal,
        }
    }
}

impl Controller for VczController {
    /// It owns all its state (its QP's solvers included), so it may act on any thread.
    fn as_send(&mut self) -> Option<&mut (dyn Controller + Send)> {
        Some(self)
    }

    /// The confinement laws carry it; a PD tracker in their place does not.
    fn carries_guarantee(&self) -> bool {
        !matches!(self.config.confinement, Confinement::Pd { .. })
    }

    /// With a zone speed limit, its rows hold beyond [`broad::reach`]; without one, any row
    /// may bind (`None`: every zone).
    fn peer_reach(&self) -> Option<PeerReach> {
        let limit = self.qp.config().speed_limit?;
        Some(PeerReach {
            center: self.center,
            reach: broad::reach(self.config.alpha_avoid, limit),
            period: self.config.period,
        })
    }

    fn act(&mut self, obs: &Observation) -> Action {
        let c = self.center;
        let sol = self.zone_velocity(obs, c);
        self.confine(obs, c, &sol)
    }
}

impl VczController {
    /// The sample's zone velocity `u_c` (paper eq. 9), with the still obstacles whose rows
    /// cannot bind left out ([`super::far`]): the answer is the QP's on every row only within
    /// the left-out rows' budgets, so past them every row comes back and it is solved again
    /// (an infeasible reduced QP already makes the whole one infeasible).
    fn zone_velocity(&mut self, obs: &Observation, c: Vector2<f64>) -> QpSolution {
        let balls = self.shapes.is_none();
        if balls {
            let speed = self.last_feasible.norm();
            self.far.pick(obs.obstacles, obs.rewritten, c, speed);
        }
        let nominal = self.nominal(c, obs);
        let reach = Constraint::cbf(
            &barrier::reach(c, obs.t, self.config.target, &self.config.reach),
            self.config.alpha_reach,
        );
        let mut sol = self.solve(obs, c, &reach, nominal);
        let proved = match sol.status {
            QpStatus::Solved | QpStatus::Inaccurate => self.far.covers(sol.input),
            QpStatus::Infeasible => true,
            _ => self.far.near().len() == obs.obstacles.len(),
        };
        if balls && !proved {
            self.far.release(obs.obstacles.len());
            sol = self.solve(obs, c, &reach, nominal);
        }
        if !sol.status.is_failure() {
            self.last_feasible = sol.input;
        }
        sol
    }

    /// The confinement law's input toward the zone `c` (paper eq. 10, or the cascade of
    /// DESIGN §2.3), with the QP's answer `sol`; the zone then moves under hold.
    fn confine(&mut self, obs: &Observation, c: Vector2<f64>, sol: &QpSolution) -> Action {
        // Borrowed, not copied: the configuration is a few hundred bytes, read at every sample.
        let cfg = &self.config;
        let mut action = Action {
            zone_center: c,
            zone_velocity: sol.input,
            slack: sol.slack,
            qp_status: sol.status,
            qp_path: sol.path,
            qp_rows: sol.rows,
            ..Action::default()
        };
        let e1 = obs.position - c;
        match cfg.confinement {
            Confinement::FirstOrder(law) => match law.input(e1) {
                Ok((u, xi)) => {
                    action.input = u;
                    action.xi1 = xi;
                }
                Err(l) => {
                    action.xi1 = l.xi;
                    action.confinement_lost = true;
                }
            },
            Confinement::Cascade(law, angular) => {
                let feedforward = law.feedforward.map(|tau| {
                    // First-order low-pass, exact for an input held over the period.
                    let a = 1.0 - (-cfg.period / tau).exp();
                    self.filtered_zone_velocity += (sol.input - self.filtered_zone_velocity) * a;
                    self.filtered_zone_velocity
                });
                match law.force(obs.t, e1, obs.velocity, feedforward, self.funnel) {
                    Ok(out) => {
                        self.funnel = self.funnel.map(|r| law.widen(r, out.force, cfg.period));
                        action.input = out.force;
                        action.xi1 = out.xi1;
                        action.xi2 = out.xi2;
                    }
                    Err((xi1, xi2)) => {
                        action.xi1 = xi1;
                        action.xi2 = xi2;
                        action.confinement_lost = true;
                    }
                }
                if let Some(a) = angular {
                    match a.torque(obs.spin) {
                        Ok((tau, _)) => action.torque = tau,
                        Err(_) => action.confinement_lost = true,
                    }
                }
            }
            Confinement::Pd { kp, kd } => {
                action.input = -e1 * kp + (sol.input - obs.velocity) * kd;
                action.xi1 = e1.norm() / cfg.zone_radius;
            }
        }
        self.center = c + sol.input * cfg.period;
        action
    }
}
