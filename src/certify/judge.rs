//! The judge's per-sample work: distances, the step that just ended, and contacts.

mod facts;
mod far;
mod index;
mod records;

pub use facts::SoFar;
use index::FarIndex;
pub(super) use records::Best;
use records::{Previous, between, earliest};

use super::bound::{
    Frame, Hull, ball_bound, join_error, lipschitz_lower, lower_bound, lower_bound_in,
};

use super::pairs::DEFAULT_PRUNE_MARGIN;
use super::refine::{Pair, Refined, dated, refine};
use super::swept::{self, Step, lipschitz_bound, point_speed_bound};
use super::{CertifyError, Contact, ContactKind, TOLERANCE, Witness, signed_distance};
use crate::world::shape::ShapeSpec;
use crate::world::{Kinematics, Obstacle, ReachMode, World};
use nalgebra::Vector2;
use parry2d_f64::shape::{Ball, SharedShape};

/// One obstacle as the judge knows it: true shape, reach about its reference point, and its
/// motion law (the world's true path between samples).
pub(super) struct Known {
    shape: SharedShape,
    hull: Hull,
    reach: f64,
    /// The same, rounded up, from the hull (the broad phase's).
    reach_bound: f64,
    law: Obstacle,
}

/// One run's judge.
pub struct Judge {
    body: SharedShape,
    body_hull: Hull,
    pub(super) body_spec: Option<ShapeSpec>,
    body_reach: f64,
    body_reach_bound: f64,
    obstacles: Vec<Known>,
    /// The broad phase's margin (`inf`: no pruning) and, per obstacle, whether a pruned
    /// obstacle's signed distance is still measured (for the trace).
    margin: f64,
    far_distances: Vec<bool>,
    /// The still, pruned obstacles not visited until the body could come near (`index.rs`).
    index: FarIndex,
    /// Per obstacle over the step that ended at the last sample: pruned or not, the swept
    /// balls' rounding-safe gap, the Lipschitz constant; and at the last sample the join error
    /// and whether the distance was measured.
    far: Vec<bool>,
    gap: Vec<f64>,
    lipschitz: Vec<f64>,
    join: Vec<f64>,
    measured: Vec<bool>,
    /// Obstacle-steps pruned so far.
    pruned: u64,
    pub(super) target: (Vector2<f64>, f64, ReachMode),
    pub(super) horizon: f64,
    /// Boxed: it is taken out and put back at every sample, so that moves a pointer.
    prev: Option<Box<Previous>>,
    distances: Vec<f64>,
    /// Per obstacle, the rounding-safe lower bound at the last sample, and the same less the
    /// gap from the sampled pose to the law's (what a proof along the law starts from).
    proven: Vec<f64>,
    joined: Vec<f64>,
    /// Per obstacle, the last angle seen with its `sin` and `cos` (a still one's, reused).
    trig: Vec<(f64, f64, f64)>,
    /// Per obstacle, whether the last sample's bound is only the ball bound (a far sample:
    /// sharpened when a step needs it).
    cheap: Vec<bool>,
    swept: Vec<f64>,
    /// Per obstacle, whether this sample or the step that ended at it is clear in f64 but not
    /// proven (rounding band, unproven step, engine-only contact): what a requirement's
    /// clearance signal must not count as clear.
    doubt: Vec<bool>,
    /// Per obstacle, the first-contact time found in the step that just ended, if it started
    /// clear and ended in overlap.
    entry: Vec<Option<f64>>,
    pub(super) clearance: Best,
    pub(super) swept_min: Best,
    /// The smallest rounding-safe bounds at a sample and over a step.
    pub(super) proven_clearance: Best,
    pub(super) proven_swept: Best,
    /// Samples and steps proven in f64 whose rounding-safe bound is not positive.
    pub(super) band_samples: usize,
    pub(super) band_steps: usize,
    pub(super) unproven: usize,
    pub(super) toi_checks: usize,
    pub(super) engine_contacts: usize,
    pub(super) first_violation: Option<Contact>,
    pub(super) first_engine_contact: Option<Contact>,
    pub(super) last_body: Option<(f64, Kinematics)>,
}

impl Judge {
    /// Builds the judge from the world's true geometry and motion laws only.
    pub fn new(world: &World) -> Result<Judge, CertifyError> {
        let body = match world.body_shape() {
            Some(s) => s
                .to_parry()
                .map_err(|e| CertifyError::Shape(format!("body: {e}")))?,
            None => SharedShape::new(Ball::new(0.0)),
        };
        let obstacles = world
            .obstacles
            .iter()
            .enumerate()
            .map(|(j, o)| {
                let shape = o
                    .shape
                    .to_parry()
                    .map_err(|e| CertifyError::Shape(format!("obstacle {}: {e}", o.label(j))))?;
                let hull = Hull::new(Some(&o.shape))?;
                Ok(Known {
                    shape,
                    reach_bound: hull.reach_bound(),
                    hull,
                    reach: o.shape.reach_from_origin(),
                    law: o.clone(),
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let n = obstacles.len();
        let body_hull = Hull::new(world.body_shape().as_ref())?;
        Ok(Judge {
            body,
            body_reach_bound: body_hull.reach_bound().max(world.body_radius()),
            body_hull,
            body_spec: world.body_shape(),
            body_reach: world.body_radius(),
            obstacles,
            margin: DEFAULT_PRUNE_MARGIN,
            far_distances: vec![true; n],
            index: FarIndex::new(n),
            far: vec![false; n],
            gap: vec![f64::NEG_INFINITY; n],
            lipschitz: vec![f64::NAN; n],
            join: vec![0.0; n],
            measured: vec![true; n],
            pruned: 0,
            target: (
                world.target_center(),
                world.target.radius.0,
                world.target.reach,
            ),
            horizon: world.horizon.0,
            prev: None,
            distances: vec![f64::INFINITY; n],
            proven: vec![f64::INFINITY; n],
            joined: vec![f64::INFINITY; n],
            trig: vec![(f64::NAN, 0.0, 1.0); n],
            cheap: vec![false; n],
            swept: vec![f64::INFINITY; n],
            doubt: vec![false; n],
            entry: vec![None; n],
            clearance: Best::new(),
            swept_min: Best::new(),
            proven_clearance: Best::new(),
            proven_swept: Best::new(),
            band_samples: 0,
            band_steps: 0,
            unproven: 0,
            toi_checks: 0,
            engine_contacts: 0,
            first_violation: None,
            first_engine_contact: None,
            last_body: None,
        })
    }

    /// The same judge with another broad-phase margin (`f64::INFINITY`: every obstacle's
    /// proof at every step, the brute force the broad phase is tested against). A margin below
    /// [`TOLERANCE`] is raised to it.
    pub fn with_margin(mut self, margin: f64) -> Judge {
        self.margin = if margin > TOLERANCE {
            margin
        } else {
            TOLERANCE
        };
        self
    }

    /// The same judge, measuring a pruned obstacle's signed distance (and its f64 step bound)
    /// or not (`false`: [`Judge::distances`] and [`Judge::swept_bounds`] are NaN for it, and
    /// [`Judge::measured`] says so). The certificate is the same either way.
    pub fn with_far_distances(mut self, measure: bool) -> Judge {
        self.set_far_distances(measure);
        self
    }

    /// [`Judge::with_far_distances`] on a judge already built.
    pub fn set_far_distances(&mut self, measure: bool) {
        self.far_distances.fill(measure);
        self.reindex();
    }

    /// [`Judge::set_far_distances`] per obstacle: `measure[j]` for obstacle `j` (`true` past
    /// the slice's end). Set before the first sample.
    pub fn set_far_distances_of(&mut self, measure: &[bool]) {
        for (j, m) in self.far_distances.iter_mut().enumerate() {
            *m = measure.get(j).copied().unwrap_or(true);
        }
        self.reindex();
    }

    /// Judges one sample: the body's and the obstacles' true poses and twists at `t`, and
    /// which obstacles the engine reports a contact with (all `false` without an engine).
    pub fn observe(
        &mut self,
        t: f64,
        body: &Kinematics,
        obstacles: &[Kinematics],
        engine: &[bool],
    ) {
        let mut prev = self.prev.take();
        self.doubt.fill(false);
        self.broad_phase(t, (body, obstacles, engine), prev.as_deref_mut());
        let frame = Frame::new(&self.body_hull, body);
        // Only the obstacles the far index does not skip (a skipped one's records stand).
        let active = std::mem::take(&mut self.index.active);
        for &j in &active {
            let Some(k) = obstacles.get(j) else { continue };
            if self.far[j] {
                let reported = engine.get(j).copied().unwrap_or(false);
                self.observe_far(j, (t, body, k), reported);
                continue;
            }
            let o = &self.obstacles[j];
            self.measured[j] = true;
            let of = Frame::cached(&o.hull, k, &mut self.trig[j]);
            let d = signed_distance(self.body.as_ref(), body, o.shape.as_ref(), k);
            self.distances[j] = d;
            self.clearance.offer(d, t, j);
            // The proof needs a bound only where the f64 distance says clear; the ball bound
            // where it is already above every bound so far (it cannot be the smallest).
            let discs = self.body_hull.is_disc() && o.hull.is_disc();
            let ball = if d > 0.0 && !discs {
                ball_bound(&self.body_hull, &frame, &o.hull, &of)
            } else {
                f64::NEG_INFINITY
            };
            self.cheap[j] = ball > 0.0 && ball > self.proven_clearance.value;
            let lb = if d <= 0.0 {
                d
            } else if self.cheap[j] {
                ball
            } else {
                lower_bound_in(&self.body_hull, &frame, &o.hull, &of)
            };
            self.band_samples += usize::from(d > 0.0 && lb <= 0.0);
            self.doubt[j] |= d > 0.0 && lb <= 0.0;
            self.proven[j] = lb;
            self.joined[j] = lb - self.join[j];
            self.proven_clearance.offer(lb, t, j);
        }
        self.index.active = active;
        self.entry.fill(None);
        if let Some(p) = prev.as_mut() {
            self.judge_step(p, t, body, obstacles);
        }
        self.prev = prev;
        self.sample_contacts(t, engine);
        self.remember(t, body, obstacles);
    }

    /// The step that ends at `t`, per obstacle: the swept bound (the proof); between clear
    /// samples where it is not comfortable, the time of impact (the cross-check), and where
    /// either fails, bisection (a proof on shorter pieces, or an overlap found between the
    /// samples, which a time of impact before it dates); for a step that started clear and
    /// ended in overlap, the instant of first contact.
    fn judge_step(
        &mut self,
        prev: &mut Previous,
        t: f64,
        body: &Kinematics,
        obstacles: &[Kinematics],
    ) {
        let h = t - prev.t;
        let body_speed = point_speed_bound(&prev.body, body, h, self.body_reach);
        let active = std::mem::take(&mut self.index.active);
        for &j in &active {
            let Some(k1) = obstacles.get(j) else { continue };
            if self.far[j] {
                self.step_far(j, prev, h);
                continue;
            }
            self.catch_up(j, prev);
            let step = Step {
                span: (prev.t, t),
                body: (&prev.body, body),
                obstacle: (&prev.obstacles[j], k1),
            };
            let l = self.lipschitz[j];
            let (d0, d1) = (prev.distances[j], self.distances[j]);
            let bound = lipschitz_bound(d0, d1, l, h);
            let mut ends = ((d0, prev.joined[j]), (d1, self.joined[j]));
            let mut safe = lipschitz_lower(ends.0.1, ends.1.1, l, h);
            // A ball bound at either end is sharpened where this step could be the smallest,
            // fail, or be bisected.
            let sharpen =
                safe <= 0.0 || safe < self.proven_swept.value || bound <= (l * h).max(TOLERANCE);
            if sharpen && (prev.cheap[j] || self.cheap[j]) {
                self.sharpen_ends(j, prev, (t, body, k1), &mut ends);
                safe = lipschitz_lower(ends.0.1, ends.1.1, l, h);
            }
            let o = &self.obstacles[j];
            let toi = || swept::time_of_impact(self.body.as_ref(), o.shape.as_ref(), &o.law, &step);
            let (mut lower, mut proven) = (bound, safe);
            if d0 > 0.0 && d1 > 0.0 {
                // Cross-check only where the bound is within a step's travel of failing.
                let candidate = (bound <= l * h).then(|| {
                    self.toi_checks += 1;
                    toi().map(|s| prev.t + s)
                });
                let candidate = candidate.flatten();
                if bound <= TOLERANCE || safe <= 0.0 || candidate.is_some() {
                    let pair = Pair {
                        body: self.body.as_ref(),
                        obstacle: o.shape.as_ref(),
                        hulls: (&self.body_hull, &o.hull),
                        law: &o.law,
                        body_speed,
                        body_reach: self.body_reach,
                        reach: o.reach,
                    };
                    let refined = refine(&pair, &step, ends, candidate);
                    (lower, proven) =
                        self.record_refined(j, refined, (bound, safe), (candidate, h));
                }
                self.proven_swept.offer(proven, prev.t, j);
            } else if d0 > 0.0 {
                self.toi_checks += 1;
                self.entry[j] = Some(toi().map_or(t, |s| (prev.t + s).min(t)));
            }
            if d0 <= 0.0 || d1 <= 0.0 {
                lower = lower.min(0.0);
            }
            self.swept[j] = lower;
            self.swept_min.offer(lower, prev.t, j);
        }
        self.index.active = active;
    }

    /// The sharp bound at either end of obstacle `j`'s step that holds only the cheap ball
    /// bound (the sample at `t` is this one's), each offered as a proven clearance; `ends`
    /// gets their joined bounds.
    fn sharpen_ends(
        &mut self,
        j: usize,
        prev: &Previous,
        (t, body, k1): (f64, &Kinematics, &Kinematics),
        ends: &mut ((f64, f64), (f64, f64)),
    ) {
        if prev.cheap[j] {
            let (lb, joined) = self.sharp(j, prev.t, &prev.body, &prev.obstacles[j]);
            self.band_samples += usize::from(lb <= 0.0);
            self.doubt[j] |= lb <= 0.0;
            self.proven_clearance.offer(lb, prev.t, j);
            ends.0.1 = joined;
        }
        if self.cheap[j] {
            let (lb, joined) = self.sharp(j, t, body, k1);
            self.band_samples += usize::from(lb <= 0.0);
            self.doubt[j] |= lb <= 0.0;
            self.proven_clearance.offer(lb, t, j);
            (self.proven[j], self.joined[j], self.cheap[j]) = (lb, joined, false);
            ends.1.1 = joined;
        }
    }

    /// The step's `(lower, proven)` bounds after bisection, from the Lipschitz `(bound,
    /// safe)`; a touch found is dated (against the time-of-impact `candidate`, step `h`) and
    /// kept if earliest, an unproven step counted.
    fn record_refined(
        &mut self,
        j: usize,
        refined: Refined,
        (bound, safe): (f64, f64),
        (candidate, h): (Option<f64>, f64),
    ) -> (f64, f64) {
        match refined {
            Refined::Proven(lb, plb) => (bound.max(lb), safe.max(plb)),
            Refined::Touch(tm) => {
                // A step with a touch in it bounds the distance by at most 0.
                let found = dated(tm, candidate, h);
                earliest(&mut self.first_violation, between(j, found));
                (bound.min(0.0), safe)
            }
            Refined::Unproven(lb, plb, band) => {
                self.doubt[j] = true;
                if band {
                    self.band_steps += 1;
                } else {
                    self.unproven += 1;
                }
                (bound.max(lb), safe.max(plb))
            }
        }
    }

    /// The full rounding-safe bound at a sample of obstacle `j` where only the ball bound was
    /// kept, and the same less the gap from the sampled pose to the law's.
    fn sharp(&self, j: usize, t: f64, body: &Kinematics, k: &Kinematics) -> (f64, f64) {
        let o = &self.obstacles[j];
        let lb = lower_bound(&self.body_hull, body, &o.hull, k);
        (lb, lb - join_error(&o.law, t, k, o.reach))
    }

    /// Contacts at the sample `t`: true touches (`d <= 0`), else the engine's reports.
    fn sample_contacts(&mut self, t: f64, engine: &[bool]) {
        // A skipped obstacle has no distance and no engine report (either pops it).
        for &j in &self.index.active {
            let Some(&d) = self.distances.get(j) else {
                continue;
            };
            let touch = d <= 0.0;
            let reported = engine.get(j).copied().unwrap_or(false);
            if !touch && !reported {
                continue;
            }
            self.doubt[j] |= !touch;
            let contact = Contact {
                kind: if touch {
                    ContactKind::Touch
                } else {
                    ContactKind::EngineOnly
                },
                time: self.entry[j].unwrap_or(t),
                obstacle: j,
                gap: if d == 0.0 { 0.0 } else { d },
                depth: if d < 0.0 { -d } else { 0.0 },
                witness: if touch {
                    Witness::Sample
                } else {
                    Witness::Engine
                },
                witness_time: t,
            };
            let slot = if touch {
                &mut self.first_violation
            } else {
                &mut self.first_engine_contact
            };
            earliest(slot, contact);
        }
        self.engine_contacts += engine.iter().filter(|&&c| c).count();
    }

    fn remember(&mut self, t: f64, body: &Kinematics, obstacles: &[Kinematics]) {
        match &mut self.prev {
            Some(p) => {
                p.t = t;
                p.body = *body;
                // A skipped obstacle's records, and its pose, are those of the sample that
                // pruned it (`judge/index.rs`): only the others change.
                for &j in &self.index.active {
                    p.obstacles[j] = obstacles[j];
                    p.distances[j] = self.distances[j];
                    p.joined[j] = self.joined[j];
                    p.cheap[j] = self.cheap[j];
                    p.join[j] = self.join[j];
                    p.measured[j] = self.measured[j];
                }
            }
            None => {
                self.prev = Some(Box::new(Previous {
                    t,
                    body: *body,
                    obstacles: obstacles.to_vec(),
                    distances: self.distances.clone(),
                    joined: self.joined.clone(),
                    cheap: self.cheap.clone(),
                    join: self.join.clone(),
                    measured: self.measured.clone(),
                }))
            }
        }
        self.last_body = Some((t, *body));
    }

    /// Signed distances of the last sample, one per obstacle (NaN for one pruned with far
    /// distances off).
    pub fn distances(&self) -> &[f64] {
        &self.distances
    }

    /// Obstacle-steps the broad phase pruned so far (their proof rests on the swept-ball gap).
    pub fn pruned_steps(&self) -> u64 {
        self.pruned
    }

    /// Whether each obstacle's signed distance was measured at the last sample (all `true`
    /// unless far distances are off).
    pub fn measured(&self) -> &[bool] {
        &self.measured
    }

    /// Rounding-safe lower bounds on the signed distances of the last sample, one per obstacle
    /// (the f64 distance itself where that is not positive; a pruned one's swept-ball gap, or
    /// the broad-phase margin for one the far index skips, which its gap stays above).
    pub fn proven_distances(&self) -> &[f64] {
        &self.proven
    }

    /// Per obstacle, whether the last sample or the step that ended at it is clear in f64 but
    /// not proven clear (inside the rounding band, unproven even bisected, or an engine-only
    /// contact): the run is inconclusive there.
    pub fn doubtful(&self) -> &[bool] {
        &self.doubt
    }

    /// Swept lower bounds over the step that ended at the last sample.
    pub fn swept_bounds(&self) -> &[f64] {
        &self.swept
    }
}
