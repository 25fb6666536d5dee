//! The allowed values of every number in a world file, in one table.
//!
//! Each numeric field is a [`super::values::Num`] of one quantity below, which checks the
//! value while serde parses it (so a refusal names the file, line and column). The ranges are
//! generous but keep the physics engine and f64 arithmetic sane: a mass of 1e-200 kg, say, was
//! simulated as immovable, exactly like 1e300 kg. README.md's world-schema section shows this
//! table (a test keeps the two equal).

/// One quantity: what it is, its closed range, its unit and the fields that use it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// In words, with its article: "a length".
    pub what: &'static str,
    /// Lowest allowed value.
    pub lo: f64,
    /// Highest allowed value.
    pub hi: f64,
    /// The unit, or "" for a pure number.
    pub unit: &'static str,
    /// The fields of this quantity, for the README.
    pub fields: &'static str,
}

macro_rules! quantities {
    ($($id:ident = $i:literal: $what:literal, [$lo:expr, $hi:expr], $unit:literal, $fields:literal;)*) => {
        $(#[doc = $fields] pub const $id: usize = $i;)*
        /// Every quantity, indexed by the constants above.
        pub const TABLE: &[Range] = &[
            $(Range { what: $what, lo: $lo, hi: $hi, unit: $unit, fields: $fields },)*
        ];
    };
}

quantities! {
    COORDINATE = 0: "a coordinate", [-1e6, 1e6], "m",
        "positions, starts, centres, polygon vertices, `x0`";
    LENGTH = 1: "a length", [1e-6, 1e6], "m",
        "shape radii, half-extents and half-lengths; zone, target and reach radii";
    DISTANCE = 2: "a distance", [0.0, 1e6], "m", "circular path radius";
    MASS = 3: "a mass", [1e-6, 1e6], "kg", "body and debris `mass`";
    ANGLE = 4: "an angle", [-1e6, 1e6], "rad", "`angle`, `phase`";
    TURN_RATE = 5: "a turn rate", [-1e4, 1e4], "rad/s", "obstacle `spin`, `angular_speed`";
    VELOCITY = 6: "a velocity component", [-1e6, 1e6], "m/s", "`velocity`";
    SPEED = 7: "a speed", [1e-6, 1e6], "m/s",
        "`max_speed`, `zone_speed_limit`, cascade `k1`, `rho0`, `rho_inf`";
    TIME = 8: "a time", [-1e6, 1e6], "s", "waypoint `t`";
    DURATION = 9: "a duration", [1e-6, 1e6], "s", "`horizon`, gust `duration`";
    STEP = 10: "a step", [1e-6, 1.0], "s", "`dt`";
    RATE = 11: "a rate", [1e-6, 1e6], "1/s", "nominal `gain`, `alpha_avoid`, `alpha_reach`";
    DECAY = 12: "a rate at or above zero", [0.0, 1e6], "1/s",
        "`linear_damping`, `angular_damping`, `decay`, gust `rate`, sine `omega` (rad/s)";
    FRICTION = 13: "a friction coefficient", [0.0, 100.0], "", "`friction`";
    RESTITUTION = 14: "a restitution", [0.0, 1.0], "", "`restitution`";
    COEFFICIENT = 15: "a coefficient", [-1e6, 1e6], "",
        "entries of `actuator.gain` (B) and `cost` (H); `controller.gain` (k, not zero)";
    FORCE = 16: "a force component", [-1e9, 1e9], "N", "disturbance `constant`, sine `amplitude`";
    FORCE_SIZE = 17: "a force magnitude", [0.0, 1e9], "N", "ground `coulomb`, gust `strength`";
    FORCE_SCALE = 18: "a force scale", [1e-6, 1e9], "N", "`force_limit`, cascade `k2`";
    TORQUE = 19: "a torque", [1e-6, 1e9], "N m", "`torque_limit`, angular `gain`";
    VISCOUS = 20: "a viscous coefficient", [0.0, 1e9], "N s/m", "ground `viscous`";
    PENALTY = 21: "a penalty", [1e-6, 1e12], "", "`slack_penalty`";
    RATE_LIMIT = 22: "a turn-rate bound", [1e-6, 1e4], "rad/s", "angular `rate_limit`";
    SCALE = 23: "a scale factor", [1e-6, 1e6], "",
        "stress `actuator_gain`, `obstacle_speed`";
    SCALE0 = 24: "a factor at or above zero", [0.0, 1e6], "",
        "stress `disturbance_scale`, `position_noise` (m), `velocity_noise` (m/s), `control_delay` (steps)";
}

/// A number for messages: short, and exact (Rust prints the shortest text that reads back).
pub fn show(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e4).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// `v` if it is within quantity `q`'s range; else what was expected, in words.
pub fn check(q: usize, v: f64) -> Result<f64, String> {
    let r = TABLE[q];
    if v >= r.lo && v <= r.hi {
        return Ok(v);
    }
    let unit = if r.unit.is_empty() {
        String::new()
    } else {
        format!(" {}", r.unit)
    };
    let above = if r.lo > 0.0 && v <= 0.0 {
        " above zero,"
    } else {
        ""
    };
    Err(format!(
        "expected {}{above} within [{}, {}]{unit}, found {}",
        r.what,
        show(r.lo),
        show(r.hi),
        show(v)
    ))
}

/// The table as Markdown rows, as README.md shows it.
pub fn markdown() -> String {
    let mut s = String::from("| quantity | range | unit | fields |\n|---|---|---|---|\n");
    for r in TABLE {
        let unit = if r.unit.is_empty() { "-" } else { r.unit };
        s.push_str(&format!(
            "| {} | [{}, {}] | {unit} | {} |\n",
            r.what.split_once(' ').map_or(r.what, |x| x.1),
            show(r.lo),
            show(r.hi),
            r.fields
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_is_indexed_by_its_constants_and_sane() {
        assert_eq!(TABLE.len(), SCALE0 + 1);
        assert_eq!(TABLE[MASS].what, "a mass");
        for r in TABLE {
            assert!(r.lo.is_finite() && r.hi.is_finite() && r.lo < r.hi, "{r:?}");
        }
    }

    #[test]
    fn out_of_range_is_said_with_the_range() {
        assert_eq!(check(MASS, 1.5), Ok(1.5));
        let e = check(MASS, 1e-200).unwrap_err();
        assert_eq!(e, "expected a mass within [1e-6, 1e6] kg, found 1e-200");
        let e = check(LENGTH, -0.5).unwrap_err();
        assert!(e.contains("above zero") && e.contains("-0.5"), "{e}");
        assert_eq!(show(1e20), "1e20");
        assert_eq!(show(0.5), "0.5");
    }

    /// README.md's world schema shows this very table.
    #[test]
    fn the_readme_shows_this_table() {
        let readme = include_str!("../../README.md");
        assert!(
            readme.contains(&markdown()),
            "README.md lacks:\n{}",
            markdown()
        );
    }
}
