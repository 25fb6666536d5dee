//! The body–body judge: true shape against true shape for every pair of controlled bodies, at
//! every sample and between samples, with the same proof as the body–obstacle judge
//! ([`super::Judge`]): exact signed distances at the samples (parry), the Lipschitz bound over
//! each step with `L = L_i + L_j` (both bodies move), parry's time of impact where that bound
//! is not comfortable, bisection on both bodies' straight-line paths, and the first-contact
//! time of a step that started clear and ended in overlap.
//!
//! A broad phase (`broad.rs`) prunes the pairs whose swept bounding balls are more than the
//! prune margin apart, which proves them clear by more than the margin over the whole step:
//! the judge's cost grows with the number of near pairs, not with `n²`. The broad phase's
//! margin is the larger of `prune_margin` and the smallest sampled distance so far, so a pair
//! it skips can lower neither: `min_clearance` is the exact smallest sampled distance over all
//! pairs, and names the worst pair, after measuring every pair once at the first sample.
//!
//! Like the body–obstacle judge it is built from geometry alone and fed true kinematics; it
//! never reads the controller.

mod broad;
mod narrow;
mod verdict;

pub use broad::{SweptBall, candidates};

use super::bound::Hull;
use super::{CertifyError, ContactKind, Verdict, Witness, f64_or_nan, nan};
use crate::world::Kinematics;
use crate::world::shape::ShapeSpec;
use parry2d_f64::shape::{Ball, SharedShape};
use serde::{Deserialize, Serialize};

/// Default prune margin (m): pairs whose swept balls are farther apart than this, and than
/// the closest sampled distance so far, are not measured exactly.
pub const DEFAULT_PRUNE_MARGIN: f64 = 0.5;

/// One controlled body as the judge knows it.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyGeometry {
    /// True shape (`None`: a point).
    pub shape: Option<ShapeSpec>,
    /// Largest distance from the reference point to any point of the shape.
    pub reach: f64,
}

/// One body–body contact: which pair, what, when, and the true gap.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairContact {
    /// The two bodies (world order, smaller index first).
    pub pair: (usize, usize),
    /// A true touch or an engine-only contact.
    pub kind: ContactKind,
    /// The first instant of contact (for a step that started clear and ended in overlap,
    /// parry's time of impact within it; otherwise the witness's time).
    #[serde(default = "nan", deserialize_with = "f64_or_nan")]
    pub time: f64,
    /// The true signed distance at the witness (minus the depth; 0 between samples; the
    /// positive gap for an engine-only contact).
    #[serde(default = "nan", deserialize_with = "f64_or_nan")]
    pub gap: f64,
    /// Penetration depth, `max(-gap, 0)`.
    #[serde(default = "nan", deserialize_with = "f64_or_nan")]
    pub depth: f64,
    /// How it was found.
    pub witness: Witness,
    /// When the witness was seen.
    #[serde(default = "nan", deserialize_with = "f64_or_nan")]
    pub witness_time: f64,
}

/// The body–body judge's answer for one run. Read leniently, like [`super::Certificate`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PairCertificate {
    /// `violated` on a true touch; `inconclusive` on an unproven step, an engine-only
    /// contact, or no sample at all; `certified` otherwise (also with fewer than two bodies).
    pub verdict: Verdict,
    /// Number of bodies.
    pub bodies: usize,
    /// Smallest sampled signed distance over all pairs (a pruned pair was farther than the
    /// minimum so far), `inf` with fewer than two bodies.
    #[serde(default = "nan", deserialize_with = "f64_or_nan")]
    pub min_clearance: f64,
    /// When.
    #[serde(default = "nan", deserialize_with = "f64_or_nan")]
    pub min_clearance_time: f64,
    /// Between which bodies (`null` if no pair was ever near).
    pub min_clearance_pair: Option<(usize, usize)>,
    /// Smallest lower bound on the distance over any step of a measured pair, as the
    /// body–obstacle certificate's: every judged step counts, a step in which the pair
    /// touched at most 0, so it is positive only if no pair ever met.
    #[serde(default = "nan", deserialize_with = "f64_or_nan")]
    pub min_swept_bound: f64,
    /// When (start of the step).
    #[serde(default = "nan", deserialize_with = "f64_or_nan")]
    pub min_swept_time: f64,
    /// For which pair.
    pub min_swept_pair: Option<(usize, usize)>,
    /// The broad phase's margin (m).
    #[serde(default = "nan", deserialize_with = "f64_or_nan")]
    pub prune_margin: f64,
    /// Pair-steps between clear samples that could not be proven clear, even bisected.
    pub unproven_steps: usize,
    /// Which bound the proof rests on, as in [`super::Certificate::bound`].
    pub bound: String,
    /// Smallest rounding-safe lower bound on a measured pair's sampled distance.
    #[serde(default = "nan", deserialize_with = "f64_or_nan")]
    pub min_proven_clearance: f64,
    /// Smallest rounding-safe lower bound over a measured pair's step.
    #[serde(default = "nan", deserialize_with = "f64_or_nan")]
    pub min_proven_swept_bound: f64,
    /// Pair-samples clear in f64 but not by the rounding-safe bound (inconclusive).
    pub rounding_band_samples: usize,
    /// Pair-steps proven by their f64 bound but not by the rounding-safe one (inconclusive).
    pub rounding_band_steps: usize,
    /// Pair-steps checked with parry's time of impact.
    pub toi_checks: usize,
    /// Pair-samples at which rapier reported the two bodies touching (true touch or not).
    pub engine_contacts: usize,
    /// Pair-samples measured exactly (the narrow phase).
    pub narrow_pairs: u64,
    /// All pair-samples, `n (n - 1) / 2` per sample: `narrow_pairs` over this is the share the
    /// broad phase did not prune.
    pub pair_samples: u64,
    /// The first true touch, if any.
    pub first_violation: Option<PairContact>,
    /// The first engine-only contact, if any.
    pub first_engine_contact: Option<PairContact>,
    /// Why the verdict is not `certified`, in words.
    pub reasons: Vec<String>,
}

impl Default for PairCertificate {
    /// Nothing proven: what an absent certificate reads as.
    fn default() -> PairCertificate {
        PairCertificate {
            verdict: Verdict::Inconclusive,
            bodies: 0,
            min_clearance: f64::NAN,
            min_clearance_time: f64::NAN,
            min_clearance_pair: None,
            min_swept_bound: f64::NAN,
            min_swept_time: f64::NAN,
            min_swept_pair: None,
            prune_margin: f64::NAN,
            unproven_steps: 0,
            bound: String::new(),
            min_proven_clearance: f64::NAN,
            min_proven_swept_bound: f64::NAN,
            rounding_band_samples: 0,
            rounding_band_steps: 0,
            toi_checks: 0,
            engine_contacts: 0,
            narrow_pairs: 0,
            pair_samples: 0,
            first_violation: None,
            first_engine_contact: None,
            reasons: Vec::new(),
        }
    }
}

/// The smallest value seen, with when and for which pair.
#[derive(Clone, Copy, Debug)]
struct PairBest {
    value: f64,
    time: f64,
    pair: Option<(usize, usize)>,
}

impl PairBest {
    fn new() -> PairBest {
        PairBest {
            value: f64::INFINITY,
            time: 0.0,
            pair: None,
        }
    }
    fn offer(&mut self, value: f64, time: f64, pair: (usize, usize)) {
        if value < self.value {
            *self = PairBest {
                value,
                time,
                pair: Some(pair),
            };
        }
    }
}

/// One body: its parry shape, its hull for the rounding-safe bound, and its reach.
struct Member {
    shape: SharedShape,
    hull: Hull,
    reach: f64,
}

/// A measured pair at one sample: the pair, its f64 signed distance, a rounding-safe lower
/// bound on it.
type Measured = ((usize, usize), f64, f64);

/// The last sample, kept to judge the step that follows it.
struct Previous {
    t: f64,
    bodies: Vec<Kinematics>,
    /// Exact distances of the pairs measured at that sample, sorted by pair.
    distances: Vec<Measured>,
}

/// One run's body–body judge.
pub struct PairJudge {
    members: Vec<Member>,
    margin: f64,
    prev: Option<Previous>,
    /// Scratch, reused every sample: swept balls, sweep order, candidate pairs, distances.
    balls: Vec<SweptBall>,
    order: Vec<usize>,
    near: Vec<(usize, usize)>,
    distances: Vec<Measured>,
    speeds: Vec<f64>,
    engine: Vec<(usize, usize)>,
    /// Whether any sample was judged (a certificate of no sample proves nothing).
    judged: bool,
    clearance: PairBest,
    swept_min: PairBest,
    /// The smallest rounding-safe bounds at a sample and over a step.
    proven_clearance: PairBest,
    proven_swept: PairBest,
    /// Pair-samples and pair-steps proven in f64 whose rounding-safe bound is not positive.
    band_samples: usize,
    band_steps: usize,
    unproven: usize,
    toi_checks: usize,
    engine_contacts: usize,
    narrow_pairs: u64,
    pair_samples: u64,
    first_violation: Option<PairContact>,
    first_engine_contact: Option<PairContact>,
}

impl PairJudge {
    /// Builds the judge from the bodies' true geometry only, with [`DEFAULT_PRUNE_MARGIN`].
    pub fn new(bodies: &[BodyGeometry]) -> Result<PairJudge, CertifyError> {
        let members = bodies
            .iter()
            .enumerate()
            .map(|(i, b)| {
                let shape = match &b.shape {
                    Some(s) => s
                        .to_parry()
                        .map_err(|e| CertifyError::Shape(format!("body #{i}: {e}")))?,
                    None => SharedShape::new(Ball::new(0.0)),
                };
                if !(b.reach.is_finite() && b.reach >= 0.0) {
                    return Err(CertifyError::Shape(format!(
                        "body #{i}: reach {} is not a finite non-negative length",
                        b.reach
                    )));
                }
                Ok(Member {
                    shape,
                    hull: Hull::new(b.shape.as_ref())?,
                    reach: b.reach,
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(PairJudge {
            members,
            margin: DEFAULT_PRUNE_MARGIN,
            prev: None,
            balls: Vec::new(),
            order: Vec::new(),
            near: Vec::new(),
            distances: Vec::new(),
            speeds: Vec::new(),
            engine: Vec::new(),
            judged: false,
            clearance: PairBest::new(),
            swept_min: PairBest::new(),
            proven_clearance: PairBest::new(),
            proven_swept: PairBest::new(),
            band_samples: 0,
            band_steps: 0,
            unproven: 0,
            toi_checks: 0,
            engine_contacts: 0,
            narrow_pairs: 0,
            pair_samples: 0,
            first_violation: None,
            first_engine_contact: None,
        })
    }

    /// The same judge with another prune margin (`f64::INFINITY`: measure every pair, the
    /// brute force the broad phase is tested against). A margin below
    /// [`super::TOLERANCE`] is raised to it.
    pub fn with_margin(mut self, margin: f64) -> PairJudge {
        self.margin = if margin > super::TOLERANCE {
            margin
        } else {
            super::TOLERANCE
        };
        self
    }

    /// Judges one sample: every body's true kinematics at `t` (world order; extra entries
    /// are ignored, missing bodies are not judged), and the body pairs rapier reports
    /// touching (either order; repeats and out-of-range pairs are ignored).
    pub fn observe(&mut self, t: f64, bodies: &[Kinematics], engine: &[(usize, usize)]) {
        let n = self.members.len().min(bodies.len());
        let bodies = &bodies[..n];
        let prev = self.prev.take().filter(|p| t > p.t && p.bodies.len() == n);
        self.sweep(t, bodies, prev.as_ref());
        self.measure(t, bodies, prev.as_ref());
        self.engine_reports(t, bodies, engine);
        self.remember(t, bodies, prev);
        self.judged = true;
        self.pair_samples += (n * n.saturating_sub(1) / 2) as u64;
    }

    /// Swept balls of the step that ends at `t` (of the lone sample at the first), and the
    /// pairs they do not prove clear.
    fn sweep(&mut self, t: f64, bodies: &[Kinematics], prev: Option<&Previous>) {
        self.balls.clear();
        self.speeds.clear();
        for (i, (m, k)) in self.members.iter().zip(bodies).enumerate() {
            let ball = match prev {
                Some(p) => {
                    let (k0, h) = (&p.bodies[i], t - p.t);
                    let travel = super::point_speed_bound(k0, k, h, 0.0) * h;
                    self.speeds
                        .push(super::point_speed_bound(k0, k, h, m.reach));
                    SweptBall::over_chord(k0.position, k.position, m.reach, travel)
                }
                None => SweptBall {
                    center: k.position,
                    radius: m.reach,
                },
            };
            self.balls.push(ball);
        }
        // A pair whose swept balls are farther apart than the closest sampled distance so far
        // can neither break the proof nor lower that minimum: pruning at the larger of the two
        // keeps `min_clearance` exact and names the worst pair, at the cost of measuring every
        // pair once at the first sample.
        let margin = self.margin.max(self.clearance.value);
        candidates(&self.balls, margin, &mut self.order, &mut self.near);
    }

    fn remember(&mut self, t: f64, bodies: &[Kinematics], prev: Option<Previous>) {
        let mut p = prev.unwrap_or(Previous {
            t,
            bodies: Vec::new(),
            distances: Vec::new(),
        });
        p.t = t;
        p.bodies.clear();
        p.bodies.extend_from_slice(bodies);
        std::mem::swap(&mut p.distances, &mut self.distances);
        self.prev = Some(p);
    }

    /// The certificate so far.
    pub fn certificate(&self) -> PairCertificate {
        verdict::certificate(self)
    }
}
