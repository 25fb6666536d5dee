//! An entry of a min-heap on `f64` keys, stamped with its item's generation: the far indexes
//! of the judge (`certify/judge/index.rs`) and of the controller (`control/far.rs`) keep one
//! each, and a stale entry (its item's generation moved on) is dropped when it surfaces.

use std::cmp::Ordering;

/// One item's key in a [`std::collections::BinaryHeap`], whose top is then the least key.
#[derive(Clone, Copy, Debug)]
pub struct Stamped {
    /// The key (a budget on an odometer or drift scale).
    pub key: f64,
    /// The item (an obstacle's world index).
    pub item: usize,
    /// The item's generation when the entry was pushed.
    pub generation: u32,
}

impl PartialEq for Stamped {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Stamped {}

impl PartialOrd for Stamped {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Stamped {
    /// Reversed: the heap's top is the least key (ties by item), in `total_cmp`'s order.
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .key
            .total_cmp(&self.key)
            .then(other.item.cmp(&self.item))
    }
}
