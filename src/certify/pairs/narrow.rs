//! The narrow phase: exact distances for the pairs the broad phase kept, the step that just
//! ended for each (the same proof as the body–obstacle judge, both bodies on their
//! straight-line paths), and the engine's reports.

use super::{PairContact, PairJudge, Previous};
use crate::certify::bound::{Hull, interpolation_error, lipschitz_lower, lower_bound};
use crate::certify::refine::{End, Refined, bisect, dated};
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
    hulls: (&'a Hull, &'a Hull),
    a: (&'a Kinematics, &'a Kinematics),
    b: (&'a Kinematics, &'a Kinematics),
    span: (f64, f64),
    lipschitz: f64,
    /// How far the f64 interpolated poses may be from both straight lines (the bodies' reaches
    /// taken into account).
    slack: f64,
}

/// What one pair's step showed.
#[derive(Debug, PartialEq)]
enum Outcome {
    /// Lower bounds on the distance over the step, f64 and rounding-safe (proven, or the best
    /// found if unproven, or in the rounding band).
    Bound {
        lower: f64,
        proven: f64,
        unproven: bool,
        band: bool,
    },
    /// The shapes met between clear samples.
    Touch(f64, Witness),
    /// The step ended in overlap; the first instant of contact within it.
    Entry(f64),
}

impl PairStep<'_> {
    fn h(&self) -> f64 {
        self.span.1 - self.span.0
    }

    /// The exact distance at `t`, both bodies on their chords, and a rounding-safe lower
    /// bound on it (where it is positive).
    fn distance(&self, t: f64) -> End {
        let s = (t - self.span.0) / self.h();
        let ka = interpolate(self.a.0, self.a.1, s);
        let kb = interpolate(self.b.0, self.b.1, s);
        let d = signed_distance(self.shapes.0, &ka, self.shapes.1, &kb);
        if d > 0.0 {
            (
                d,
                lower_bound(self.hulls.0, &ka, self.hulls.1, &kb) - self.slack,
            )
        } else {
            (d, d)
        }
    }

    /// Parry's time of impact over the step (offset into it), both on their chords.
    fn toi(&self) -> Option<f64> {
        cast(self.shapes.0, self.a, self.shapes.1, self.b, self.h(), None)
    }

    /// The body–obstacle judge's step logic (`Judge::judge_step`) for two moving bodies; the
    /// `bool` says whether a time of impact was computed.
    fn judge(&self, ends: (End, End)) -> (Outcome, bool) {
        let ((d0, p0), (d1, p1)) = ends;
        let (t0, t1) = self.span;
        let (l, h) = (self.lipschitz, self.h());
        let bound = lipschitz_bound(d0, d1, l, h);
        let safe = lipschitz_lower(p0, p1, l, h);
        let clear = |lower: f64, proven: f64| Outcome::Bound {
            lower,
            proven,
            unproven: false,
            band: false,
        };
        if d0 > 0.0 && d1 > 0.0 {
            let checked = bound <= l * h;
            let candidate = checked.then(|| self.toi().map(|s| t0 + s)).flatten();
            if !(bound <= TOLERANCE || safe <= 0.0 || candidate.is_some()) {
                return (clear(bound, safe), checked);
            }
            let speed = |_: f64, _: f64| l;
            let distance = |t: f64| self.distance(t);
            let outcome = match bisect(self.span, ends, &speed, &distance, candidate) {
                Refined::Proven(lb, plb) => clear(bound.max(lb), safe.max(plb)),
                Refined::Unproven(lb, plb, band) => Outcome::Bound {
                    lower: bound.max(lb),
                    proven: safe.max(plb),
                    unproven: !band,
                    band,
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
            (clear(bound, f64::NEG_INFINITY), false)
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
            let hulls = (&self.members[i].hull, &self.members[j].hull);
            let e1 = self.measured((si, sj), hulls, (&bodies[i], &bodies[j]));
            let d1 = e1.0;
            self.distances.push(((i, j), e1.0, e1.1));
            self.clearance.offer(d1, t, (i, j));
            self.proven_clearance.offer(e1.1, t, (i, j));
            self.band_samples += usize::from(e1.0 > 0.0 && e1.1 <= 0.0);
            self.narrow_pairs += 1;
            let mut entry = None;
            if let Some(p) = prev {
                let e0 = match p.distances.binary_search_by(|(q, ..)| q.cmp(&(i, j))) {
                    Ok(at) => (p.distances[at].1, p.distances[at].2),
                    Err(_) => self.measured((si, sj), hulls, (&p.bodies[i], &p.bodies[j])),
                };
                let (a, b) = ((&p.bodies[i], &bodies[i]), (&p.bodies[j], &bodies[j]));
                let step = PairStep {
                    shapes: (si, sj),
                    hulls,
                    a,
                    b,
                    span: (p.t, t),
                    lipschitz: self.speeds[i] + self.speeds[j],
                    slack: interpolation_error(a.0, a.1, self.members[i].reach)
                        + interpolation_error(b.0, b.1, self.members[j].reach),
                };
                let (outcome, checked) = step.judge((e0, e1));
                self.toi_checks += usize::from(checked);
                // Every step offers its lower bound, as the body–obstacle judge's do: a step
                // with a touch in it bounds the distance by at most 0, so the run's
                // `min_swept_bound` is positive only if no pair ever met.
                let bound = crate::certify::lipschitz_bound(e0.0, e1.0, step.lipschitz, t - p.t);
                match outcome {
                    Outcome::Bound {
                        lower,
                        proven,
                        unproven,
                        band,
                    } => {
                        self.unproven += usize::from(unproven);
                        let touched = e0.0 <= 0.0 || e1.0 <= 0.0;
                        let lower = if touched { lower.min(0.0) } else { lower };
                        self.band_steps += usize::from(band);
                        self.swept_min.offer(lower, p.t, (i, j));
                        if e0.0 > 0.0 && e1.0 > 0.0 {
                            self.proven_swept.offer(proven, p.t, (i, j));
                        }
                    }
                    Outcome::Touch(time, witness) => {
                        self.swept_min.offer(bound.min(0.0), p.t, (i, j));
                        earliest(&mut self.first_violation, between((i, j), (time, witness)));
                    }
                    Outcome::Entry(time) => {
                        self.swept_min.offer(bound.min(0.0), p.t, (i, j));
                        entry = Some(time);
                    }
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

    /// The f64 signed distance of two posed bodies, and a rounding-safe lower bound on it
    /// (the f64 distance itself where that is not positive).
    fn measured(
        &self,
        (si, sj): (&dyn Shape, &dyn Shape),
        (hi, hj): (&Hull, &Hull),
        (ki, kj): (&Kinematics, &Kinematics),
    ) -> End {
        let d = signed_distance(si, ki, sj, kj);
        (
            d,
            if d > 0.0 {
                lower_bound(hi, ki, hj, kj)
            } else {
                d
            },
        )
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
            let d = match self.distances.binary_search_by(|(q, ..)| q.cmp(&(i, j))) {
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
