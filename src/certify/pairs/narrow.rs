//! The narrow phase: exact distances for the pairs the broad phase kept, the step that just
//! ended for each (the same proof as the body–obstacle judge, both bodies on their
//! straight-line paths), and the engine's reports.

use super::{PairContact, PairJudge, Previous};
use crate::certify::refine::{Refined, bisect, dated};
use crate::certify::swept::{cast, interpolate, lipschitz_bound};
use crate::certify::{ContactKind, TOLERANCE, Witness, signed_distance};
use crate::world::Kinematics;
use parry2d_f64::shape::Shape;

/// Keeps the earliest contact (the first offered on ties).
fn earliest(slot: &mut Option<PairContact>, contact: PairContact) {
    if slot.as_ref().is_none_or(|c| contact.time < c.time) {
        *slot = Some(contact);
    }
}

/// A true touch found between two clear samples.
fn between(pair: (usize, usize), (time, witness): (f64, Witness)) -> PairContact {
    PairContact {
        pair,
        kind: ContactKind::Touch,
        time,
        gap: 0.0,
        depth: 0.0,
        witness,
        witness_time: time,
    }
}

/// One pair over one step `[t0, t1]`: shapes, sampled ends, and the Lipschitz constant.
struct PairStep<'a> {
    shapes: (&'a dyn Shape, &'a dyn Shape),
    a: (&'a Kinematics, &'a Kinematics),
    b: (&'a Kinematics, &'a Kinematics),
    span: (f64, f64),
    lipschitz: f64,
}

/// What one pair's step showed.
#[derive(Debug, PartialEq)]
enum Outcome {
    /// A lower bound on the distance over the step (proven, or the best found if unproven).
    Bound { lower: f64, unproven: bool },
    /// The shapes met between clear samples.
    Touch(f64, Witness),
    /// The step ended in overlap; the first instant of contact within it.
    Entry(f64),
}

impl PairStep<'_> {
    fn h(&self) -> f64 {
        self.span.1 - self.span.0
    }

    /// The exact distance at `t`, both bodies on their chords.
    fn distance(&self, t: f64) -> f64 {
        let s = (t - self.span.0) / self.h();
        let ka = interpolate(self.a.0, self.a.1, s);
        let kb = interpolate(self.b.0, self.b.1, s);
        signed_distance(self.shapes.0, &ka, self.shapes.1, &kb)
    }

    /// Parry's time of impact over the step (offset into it), both on their chords.
    fn toi(&self) -> Option<f64> {
        cast(self.shapes.0, self.a, self.shapes.1, self.b, self.h(), None)
    }

    /// The body–obstacle judge's step logic (`Judge::judge_step`) for two moving bodies; the
    /// `bool` says whether a time of impact was computed.
    fn judge(&self, (d0, d1): (f64, f64)) -> (Outcome, bool) {
        let (t0, t1) = self.span;
        let (l, h) = (self.lipschitz, self.h());
        let bound = lipschitz_bound(d0, d1, l, h);
        if d0 > 0.0 && d1 > 0.0 {
            let checked = bound <= l * h;
            let candidate = checked.then(|| self.toi().map(|s| t0 + s)).flatten();
            if !(bound <= TOLERANCE || candidate.is_some()) {
                return (
                    Outcome::Bound {
                        lower: bound,
                        unproven: false,
                    },
                    checked,
                );
            }
            let speed = |_: f64, _: f64| l;
            let distance = |t: f64| self.distance(t);
            let outcome = match bisect(self.span, (d0, d1), &speed, &distance, candidate) {
                Refined::Proven(lb) => Outcome::Bound {
                    lower: bound.max(lb),
                    unproven: false,
                },
                Refined::Unproven(lb) => Outcome::Bound {
                    lower: bound.max(lb),
                    unproven: true,
                },
                Refined::Touch(tm) => {
                    let (time, witness) = dated(tm, candidate, h);
                    Outcome::Touch(time, witness)
                }
            };
            (outcome, checked)
        } else if d0 > 0.0 {
            let entry = self.toi().map_or(t1, |s| (t0 + s).min(t1));
            (Outcome::Entry(entry), true)
        } else {
            (
                Outcome::Bound {
                    lower: bound,
                    unproven: false,
                },
                false,
            )
        }
    }
}

impl PairJudge {
    /// Exact distances at `t` for the kept pairs, their steps, and their touches at `t`.
    pub(super) fn measure(&mut self, t: f64, bodies: &[Kinematics], prev: Option<&Previous>) {
        self.distances.clear();
        for k in 0..self.near.len() {
            let (i, j) = self.near[k];
            let (si, sj) = (
                self.members[i].shape.as_ref(),
                self.members[j].shape.as_ref(),
            );
            let d1 = signed_distance(si, &bodies[i], sj, &bodies[j]);
            self.distances.push(((i, j), d1));
            self.clearance.offer(d1, t, (i, j));
            self.narrow_pairs += 1;
            let mut entry = None;
            if let Some(p) = prev {
                let d0 = match p.distances.binary_search_by(|(q, _)| q.cmp(&(i, j))) {
                    Ok(at) => p.distances[at].1,
                    Err(_) => signed_distance(si, &p.bodies[i], sj, &p.bodies[j]),
                };
                let step = PairStep {
                    shapes: (si, sj),
                    a: (&p.bodies[i], &bodies[i]),
                    b: (&p.bodies[j], &bodies[j]),
                    span: (p.t, t),
                    lipschitz: self.speeds[i] + self.speeds[j],
                };
                let (outcome, checked) = step.judge((d0, d1));
                self.toi_checks += usize::from(checked);
                match outcome {
                    Outcome::Bound { lower, unproven } => {
                        self.unproven += usize::from(unproven);
                        self.swept_min.offer(lower, p.t, (i, j));
                    }
                    Outcome::Touch(time, witness) => {
                        earliest(&mut self.first_violation, between((i, j), (time, witness)));
                    }
                    Outcome::Entry(time) => entry = Some(time),
                }
            }
            if d1 <= 0.0 {
                let contact = PairContact {
                    pair: (i, j),
                    kind: ContactKind::Touch,
                    time: entry.unwrap_or(t),
                    gap: if d1 == 0.0 { 0.0 } else { d1 },
                    depth: if d1 < 0.0 { -d1 } else { 0.0 },
                    witness: Witness::Sample,
                    witness_time: t,
                };
                earliest(&mut self.first_violation, contact);
            }
        }
    }

    /// The engine's reports at `t`: counted, and an engine-only contact where the true shapes
    /// are apart (a touch there was already taken from the exact distance).
    pub(super) fn engine_reports(
        &mut self,
        t: f64,
        bodies: &[Kinematics],
        engine: &[(usize, usize)],
    ) {
        let n = bodies.len();
        self.engine.clear();
        self.engine.extend(
            engine
                .iter()
                .filter(|&&(i, j)| i != j && i < n && j < n)
                .map(|&(i, j)| (i.min(j), i.max(j))),
        );
        self.engine.sort_unstable();
        self.engine.dedup();
        self.engine_contacts += self.engine.len();
        for k in 0..self.engine.len() {
            let (i, j) = self.engine[k];
            let d = match self.distances.binary_search_by(|(q, _)| q.cmp(&(i, j))) {
                Ok(at) => self.distances[at].1,
                Err(_) => {
                    let (si, sj) = (
                        self.members[i].shape.as_ref(),
                        self.members[j].shape.as_ref(),
                    );
                    signed_distance(si, &bodies[i], sj, &bodies[j])
                }
            };
            if d > 0.0 {
                let contact = PairContact {
                    pair: (i, j),
                    kind: ContactKind::EngineOnly,
                    time: t,
                    gap: d,
                    depth: 0.0,
                    witness: Witness::Engine,
                    witness_time: t,
                };
                earliest(&mut self.first_engine_contact, contact);
            }
        }
    }
}
