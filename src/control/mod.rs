//! The method, as math only: barriers, the CBF-QP, the virtual zone and the confinement laws.
//!
//! Nothing here reads the engine or the world's true shapes. The controller is given an
//! [`Observation`] — time, measured position and velocity, one ball per obstacle and, for the
//! `shape` model, each obstacle's pose — and returns an [`Action`]. The convex parts the
//! `shape` model measures are the controller's own types ([`shape`]), handed over once. That wall is what makes the judge's verdict mean something.

pub mod barrier;
pub mod baseline;
pub mod broad;
pub mod confine;
pub mod deadlock;
pub mod exact;
pub mod far;
pub mod peers;
pub mod perceive;
pub mod qp;
mod rows;
pub mod shape;
pub mod vcz;

use nalgebra::Vector2;

/// An obstacle as the controller knows it (Assumption 2.1): a ball containing its true shape
/// grown by the body's own radius, with the center's velocity.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ObstacleBall {
    /// `b_j(t)`.
    pub center: Vector2<f64>,
    /// `b_j'(t)`.
    pub velocity: Vector2<f64>,
    /// `r_j`, already grown by the body's bounding radius.
    pub radius: f64,
    /// How far this view (and the obstacle's pose in [`Observation::poses`]) may be from the
    /// truth: zero without an obstacle sensor ([`perceive`]).
    pub uncertainty: perceive::Uncertainty,
    /// Not seen by the sensor (beyond its range): the controller writes no row for it.
    pub hidden: bool,
}

/// Everything the controller may know at one sample.
#[derive(Clone, Copy, Debug)]
pub struct Observation<'a> {
    /// Time `t`.
    pub t: f64,
    /// Measured reference point `x`.
    pub position: Vector2<f64>,
    /// Measured velocity `v` (ignored by first-order laws).
    pub velocity: Vector2<f64>,
    /// Measured turn rate `w` (only a free-rotating body's angular barrier uses it).
    pub spin: f64,
    /// One ball per obstacle, in world order (with the obstacle sensor: as estimated, with its
    /// [`ObstacleBall::uncertainty`], and [`ObstacleBall::hidden`] beyond the range).
    pub obstacles: &'a [ObstacleBall],
    /// The obstacles whose ball may differ from the last observation the same controller was
    /// given, ascending: every ball not listed has the same bits as in every observation since
    /// the last one that said `None`. `None` (a source's first observation, sensed obstacles,
    /// any caller that does not track it, and any that changes balls it would not list): any
    /// may differ. What lets the broad phase over still obstacles ([`far`]) leave them
    /// unvisited; a wrapper that edits balls must list them or say `None`.
    pub rewritten: Option<&'a [usize]>,
    /// One pose per obstacle, in world order, from its motion law (or, with the obstacle
    /// sensor, as [`perceive`] estimates it from measured poses): what the `shape` model
    /// places its convex parts with (empty when no controller reads it).
    pub poses: &'a [shape::ObstaclePose],
    /// The other bodies' zones as published (none in a one-body world).
    pub peers: PeerView<'a>,
}

/// What a body's controller is told of the other bodies: their zones as published at the
/// previous sample ([`peers`], the communication model), never their true states. One buffer
/// of every body's zone is shared by all bodies; the broad phase ([`broad`]) says which of them
/// can bind this body's rows.
#[derive(Clone, Copy, Debug)]
pub struct PeerView<'a> {
    /// Every body's published zone, in file order (this body's included, at `index`).
    pub zones: &'a [peers::PeerZone],
    /// This body's place in `zones`.
    pub index: usize,
    /// The zones whose rows can bind at this sample (ascending indices into `zones`, never
    /// `index`), or `None`: every other zone.
    pub near: Option<&'a [u32]>,
    /// This body's own `r_c + R_a`, the radius it publishes.
    pub own: f64,
    /// How to treat the zones (the reciprocal half split, or static with communication off).
    pub rule: peers::PeerRule,
}

impl<'a> PeerView<'a> {
    /// No other body (a one-body world).
    pub const NONE: PeerView<'static> = PeerView {
        zones: &[],
        index: 0,
        near: None,
        own: 0.0,
        rule: peers::PeerRule::Reciprocal,
    };

    /// The zones this body must write rows for, in file order: the near ones, or every other.
    pub fn others(&self) -> impl Iterator<Item = &'a peers::PeerZone> + 'a {
        let (zones, index, near) = (self.zones, self.index, self.near);
        let listed = near
            .into_iter()
            .flatten()
            .filter_map(move |&j| zones.get(j as usize));
        let every = near
            .is_none()
            .then_some(zones)
            .into_iter()
            .flatten()
            .enumerate()
            .filter(move |(j, _)| *j != index)
            .map(|(_, z)| z);
        listed.chain(every)
    }

    /// How many zones [`PeerView::others`] yields.
    pub fn count(&self) -> usize {
        self.near
            .map_or(self.zones.len().saturating_sub(1), <[u32]>::len)
    }
}

/// How the CBF-QP ended, in our own terms (clarabel's statuses mapped, none hidden).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum QpStatus {
    /// Solved to tolerance.
    #[default]
    Solved,
    /// Solved to clarabel's reduced tolerance; used, but counted.
    Inaccurate,
    /// The avoid constraints (which are never relaxed) admit no input: the fallback was used.
    Infeasible,
    /// The solver stopped without an answer (iterations, numerics): the fallback was used.
    Failed,
    /// No QP in this controller (baselines without one).
    None,
}

impl QpStatus {
    /// Whether this sample's `u_c` came from a fallback rather than the QP.
    pub fn is_failure(self) -> bool {
        matches!(self, QpStatus::Infeasible | QpStatus::Failed)
    }

    /// The name written to traces.
    pub fn as_str(self) -> &'static str {
        match self {
            QpStatus::Solved => "solved",
            QpStatus::Inaccurate => "inaccurate",
            QpStatus::Infeasible => "infeasible",
            QpStatus::Failed => "failed",
            QpStatus::None => "none",
        }
    }
}

/// Which path answered a sample's CBF-QP.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum QpPath {
    /// `(u_nom, 0)`, the cost's own minimum, met every row: it is the optimum.
    Unconstrained,
    /// The exact active-set enumeration ([`exact`]), or, for a screened sample, the exact
    /// proof in the input plane that its working set admits no input (status `Infeasible`).
    Exact,
    /// clarabel's interior-point method.
    Clarabel,
    /// No solver ran (no QP in this controller, or non-finite data).
    #[default]
    None,
}

impl QpPath {
    /// The name written to traces.
    pub fn as_str(self) -> &'static str {
        match self {
            QpPath::Unconstrained => "unconstrained",
            QpPath::Exact => "exact",
            QpPath::Clarabel => "clarabel",
            QpPath::None => "none",
        }
    }
}

/// What a controller outputs at one sample, plus what it wants recorded.
#[derive(Clone, Copy, Debug, Default)]
pub struct Action {
    /// The plant input: `u` for a first-order plant, the commanded force `F` for a rigid body.
    pub input: Vector2<f64>,
    /// Commanded torque (free-rotating bodies), else 0.
    pub torque: f64,
    /// Zone center `c(t)` at this sample.
    pub zone_center: Vector2<f64>,
    /// Virtual input `u_c` (the zone's velocity over the coming step).
    pub zone_velocity: Vector2<f64>,
    /// `xi1 = |x - c| / r_c`.
    pub xi1: f64,
    /// `xi2 = |v - v_d| / rho` (0 for first-order laws).
    pub xi2: f64,
    /// Reach slack used by the QP.
    pub slack: f64,
    /// The QP's status.
    pub qp_status: QpStatus,
    /// Which path solved the QP.
    pub qp_path: QpPath,
    /// Rows the QP's answering solver saw (0 without a solve; see `QpSolution::rows`).
    pub qp_rows: usize,
    /// A barrier reached 1 at this sample: the law is undefined, the run must stop.
    pub confinement_lost: bool,
}

/// A feedback law over observations; one instance per run (it may keep state, e.g. `c`).
pub trait Controller {
    /// Computes the action at this sample and advances internal state over one step.
    fn act(&mut self, obs: &Observation) -> Action;

    /// Whether this controller carries the VCZ method's guarantee (confinement and
    /// prescribed-time reach under its assumptions). Baselines and user controllers make no
    /// such promise, so their runs report the guarantee as `none`, never `intact`.
    fn carries_guarantee(&self) -> bool {
        false
    }

    /// Where this controller's zone is and beyond which gap its peer rows cannot bind
    /// ([`broad`]); `None` (the default) gives it every other zone.
    fn peer_reach(&self) -> Option<broad::PeerReach> {
        None
    }

    /// This controller, if it may act on another thread than the episode's (the act stage's
    /// threads, `sim::RunOptions::threads`). `None` (the default) keeps every body's act on
    /// the episode's thread; the answer is the same either way.
    fn as_send(&mut self) -> Option<&mut (dyn Controller + Send)> {
        None
    }
}
