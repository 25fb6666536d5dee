//! A multi-body world's `[stress]` table: one set of ranges, drawn for every body on its own.
//!
//! A fleet campaign varies what each body's controller does not know of its own plant (mass,
//! friction, actuator, disturbance, start), independently per body: parameter `sw.mass` is
//! body `sw`'s mass, drawn apart from `se.mass`, and so are each body's sensor noise and
//! actuation delay (`sw.position_noise`, `sw.control_delay`). What the bodies share (the
//! step, the obstacles' motion) is refused in words rather than drawn per body, but for the
//! obstacles' pace signal (`obstacle_pace`), drawn once for the fleet and applied to every
//! body's copy of the obstacles alike.

use super::bodies::Fleet;
use super::stress::{Parameter, StressSpec};

/// Keys a fleet campaign refuses, and why.
fn refused(spec: &StressSpec) -> Option<(&'static str, &'static str)> {
    let shared = "is shared by every body (one step, one set of obstacles), so a campaign \
                  cannot draw it per body";
    [
        ("dt", spec.dt.is_some(), shared),
        ("obstacle_speed", spec.obstacle_speed.is_some(), shared),
        ("obstacle_phase", spec.obstacle_phase.is_some(), shared),
    ]
    .into_iter()
    .find(|k| k.1)
    .map(|(key, _, why)| (key, why))
}

/// The owner of a parameter every body shares (`obstacle_pace`: one set of obstacles).
pub const SHARED: usize = usize::MAX;

fn shared(p: &Parameter) -> bool {
    matches!(
        p.knob,
        super::stress::Knob::Pace(..) | super::stress::Knob::Heading(..)
    )
}

/// Every body's drawn parameters, body by body in file order, each named `label.name`;
/// then the shared ones (the obstacles' pace, under their own names, owner [`SHARED`]);
/// with the index of the body each belongs to. Episode draws follow this order.
pub fn parameters(spec: &StressSpec, fleet: &Fleet) -> (Vec<Parameter>, Vec<usize>) {
    let mut params = Vec::new();
    let mut owner = Vec::new();
    for (b, (label, w)) in fleet.labels.iter().zip(&fleet.bodies).enumerate() {
        for mut p in spec.parameters(w).into_iter().filter(|p| !shared(p)) {
            p.name = format!("{label}.{}", p.name);
            params.push(p);
            owner.push(b);
        }
    }
    if let Some(w) = fleet.bodies.first() {
        for p in spec.parameters(w).into_iter().filter(shared) {
            params.push(p);
            owner.push(SHARED);
        }
    }
    (params, owner)
}

/// Fleet-level rules: no shared or unmodelled key, no two bodies of one label (parameter
/// names would clash), pins that name a drawn parameter. (Each body has checked the ranges
/// against its own plant already.) An error is `(key, message)`.
pub fn validate(spec: &StressSpec, fleet: &Fleet) -> Result<(), (String, String)> {
    if let Some((key, why)) = refused(spec) {
        return Err((key.into(), format!("stress.{key} {why}")));
    }
    for (i, a) in fleet.labels.iter().enumerate() {
        if fleet.labels[..i].contains(a) {
            return Err((
                "name".into(),
                format!("two bodies are named `{a}`: a campaign names its parameters by body"),
            ));
        }
    }
    let (params, owner) = parameters(spec, fleet);
    for (name, &v) in &spec.pin {
        let Some(k) = params.iter().position(|p| &p.name == name) else {
            return Err(super::stress::unknown_pin(name, &params));
        };
        // The body's own rule for the value, under the name the body knows it by (a shared
        // one is checked on the first body, under its own name).
        let (b, label, own) = match owner[k] {
            SHARED => (0, &fleet.labels[0], name.clone()),
            b => (
                b,
                &fleet.labels[b],
                name[fleet.labels[b].len() + 1..].to_string(),
            ),
        };
        let alone = StressSpec {
            pin: [(own, v)].into_iter().collect(),
            ..spec.clone()
        };
        alone
            .validate(&fleet.bodies[b])
            .map_err(|(key, m)| (key, format!("body {label}: {m}")))?;
    }
    Ok(())
}
