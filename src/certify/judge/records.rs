//! What the judge keeps between samples: the smallest value seen, the last sample, and the
//! earliest contact.

use super::super::{Contact, ContactKind, Witness};
use crate::world::Kinematics;

/// The smallest value seen, with when and where.
#[derive(Clone, Copy)]
pub(in crate::certify) struct Best {
    pub value: f64,
    pub time: f64,
    pub obstacle: Option<usize>,
}

impl Best {
    pub(super) fn new() -> Best {
        Best {
            value: f64::INFINITY,
            time: 0.0,
            obstacle: None,
        }
    }
    pub(super) fn offer(&mut self, value: f64, time: f64, obstacle: usize) {
        if value < self.value {
            *self = Best {
                value,
                time,
                obstacle: Some(obstacle),
            };
        }
    }
}

/// The last sample, kept to judge the step that follows it.
pub(super) struct Previous {
    pub(super) t: f64,
    pub(super) body: Kinematics,
    pub(super) obstacles: Vec<Kinematics>,
    pub(super) distances: Vec<f64>,
    /// Rounding-safe lower bounds on the law's distance there (the sample's bound less the
    /// gap from the sampled pose to the law's).
    pub(super) joined: Vec<f64>,
    /// Whether that bound is only the cheap ball bound (or a pruned step's gap).
    pub(super) cheap: Vec<bool>,
    /// The gap from the sampled pose to the law's, per obstacle.
    pub(super) join: Vec<f64>,
    /// Whether the signed distance was measured (not pruned with far distances off).
    pub(super) measured: Vec<bool>,
}

/// Keeps the earliest contact (the first offered on ties).
pub(super) fn earliest(slot: &mut Option<Contact>, contact: Contact) {
    if slot.as_ref().is_none_or(|c| contact.time < c.time) {
        *slot = Some(contact);
    }
}

/// A true touch found between two clear samples, at `time`, by `witness`.
pub(super) fn between(obstacle: usize, (time, witness): (f64, Witness)) -> Contact {
    Contact {
        kind: ContactKind::Touch,
        time,
        obstacle,
        gap: 0.0,
        depth: 0.0,
        witness,
        witness_time: time,
    }
}
