//! The requirements a run evaluates (`crate::requirement`): the world file's, and the
//! implicit `certified` when [`RunOptions::evaluate_certified`] asks for it; checked against
//! the run's limits before it starts, like the trace.

use super::episode::Bodies;
use super::{RunOptions, SimError};
use crate::requirement::{Context, RequirementSet};

/// The set to watch, `None` when there is nothing to evaluate.
pub(super) fn requirement_set(
    bodies: &Bodies<'_>,
    options: &RunOptions,
    steps: usize,
) -> Result<Option<RequirementSet>, SimError> {
    let worlds = bodies.worlds;
    let (specs, labels) = match bodies.fleet {
        Some(f) => (&f.requirements, f.labels.clone()),
        None => (&worlds[0].requirement, vec![worlds[0].name.clone()]),
    };
    if specs.is_empty() && !options.evaluate_certified {
        return Ok(None);
    }
    let context = Context::new(worlds, &labels);
    let set = RequirementSet::compile(specs, &context, options.evaluate_certified)
        .map_err(|(_, e)| SimError::Requirement(e))?;
    options.limits.requirements(&set, worlds[0].dt(), steps)?;
    Ok(Some(set))
}

/// Per obstacle of `world`, whether the judge measures its distance where the broad phase
/// prunes it: always for a requirement (its clearance reads every one), else where the trace
/// shows it (`far`: the trace gives far distances; with a pick, only the picked ones).
pub(super) fn far_measured(
    world: &crate::world::World,
    far: bool,
    requirements: bool,
    options: &RunOptions,
) -> Vec<bool> {
    let n = world.obstacles.len();
    match &options.trace_obstacles {
        Some(p) if !requirements => {
            let mut shown = vec![false; n];
            for &j in p.obstacles().iter().filter(|&&j| j < n) {
                shown[j] = far;
            }
            shown
        }
        _ => vec![far; n],
    }
}
