//! TEMPORARY stand-in for `certify::pairs` (the pairs branch), same API, sampled bounding
//! balls only. Replaced on merge.
#![allow(missing_docs, dead_code)]

use crate::certify::{CertifyError, ContactKind, Verdict};
use crate::world::Kinematics;
use crate::world::shape::ShapeSpec;
use serde::Serialize;

#[derive(Clone, Debug, PartialEq)]
pub struct BodyGeometry {
    pub shape: Option<ShapeSpec>,
    pub reach: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PairContact {
    pub pair: (usize, usize),
    pub kind: ContactKind,
    pub time: f64,
    pub gap: f64,
    pub depth: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PairCertificate {
    pub verdict: Verdict,
    pub bodies: usize,
    pub min_clearance: f64,
    pub min_clearance_time: f64,
    pub min_clearance_pair: Option<(usize, usize)>,
    pub engine_contacts: usize,
    pub first_violation: Option<PairContact>,
    pub reasons: Vec<String>,
}

pub struct PairJudge {
    reach: Vec<f64>,
    best: (f64, f64, Option<(usize, usize)>),
    engine: usize,
    first: Option<PairContact>,
}

impl PairJudge {
    pub fn new(bodies: &[BodyGeometry]) -> Result<PairJudge, CertifyError> {
        Ok(PairJudge {
            reach: bodies.iter().map(|b| b.reach).collect(),
            best: (f64::INFINITY, 0.0, None),
            engine: 0,
            first: None,
        })
    }

    pub fn observe(&mut self, t: f64, bodies: &[Kinematics], engine: &[(usize, usize)]) {
        if !engine.is_empty() {
            self.engine += 1;
        }
        for i in 0..bodies.len() {
            for j in i + 1..bodies.len() {
                let d = (bodies[i].position - bodies[j].position).norm()
                    - self.reach[i]
                    - self.reach[j];
                if d < self.best.0 {
                    self.best = (d, t, Some((i, j)));
                }
                if d <= 0.0 && self.first.is_none() {
                    self.first = Some(PairContact {
                        pair: (i, j),
                        kind: ContactKind::Touch,
                        time: t,
                        gap: d,
                        depth: -d,
                    });
                }
            }
        }
    }

    pub fn certificate(&self) -> PairCertificate {
        PairCertificate {
            verdict: if self.first.is_some() {
                Verdict::Violated
            } else {
                Verdict::Certified
            },
            bodies: self.reach.len(),
            min_clearance: self.best.0,
            min_clearance_time: self.best.1,
            min_clearance_pair: self.best.2,
            engine_contacts: self.engine,
            first_violation: self.first.clone(),
            reasons: Vec::new(),
        }
    }
}
