//! The sampling-margin warning: gaps that hold in continuous time but not once sampled.

use super::super::World;
use super::super::assumptions::{self, TightPair};
use super::{SAMPLING_MARGIN, Warning};

/// Gaps that meet Assumption 2.2 but not once each ball grows by `(c̄ + |b_j'|) h / 2`.
pub(super) fn sampling_margin(
    world: &World,
    speeds: &[f64],
    cbar: f64,
    h: f64,
    out: &mut Vec<Warning>,
) {
    let extra: Vec<f64> = speeds.iter().map(|v| (cbar + v) * h / 2.0).collect();
    for TightPair {
        pair: (i, j),
        distance,
        time,
        need,
        need_sampled,
    } in assumptions::tight_pairs(world, &extra)
    {
        let (a, b) = (&world.obstacles[i], &world.obstacles[j]);
        out.push(Warning {
            rule: SAMPLING_MARGIN,
            message: format!(
                "obstacles {} and {} come within {distance:.4} at t = {time:.3}: enough for the \
                 zone ({need:.4}), but the controller grows each ball by (|u_c| + |b'|) h / 2 \
                 ({:.4} and {:.4} at c̄ = {cbar:.2} m/s), so it needs {need_sampled:.4}; widen \
                 the gap by {:.4} or shorten the step",
                a.label(i),
                b.label(j),
                extra[i],
                extra[j],
                need_sampled - distance
            ),
        });
    }
}
