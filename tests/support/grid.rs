//! Generated grids of rigid discs (as `benches/swarm.rs`'s): `cols` discs a row 2 m apart, each
//! row's pairs swapping places (targets 0.6 m off the other's start, cruise 1.0 and 0.8 m/s).

use std::fmt::Write;

/// `n` discs, 10 a row, over `steps` steps at 240 Hz.
pub fn grid_text(n: usize, steps: usize) -> String {
    grid_text_cols(n, 10.min(n), steps)
}

/// `n` discs, `cols` a row (`cols` even), over `steps` steps at 240 Hz.
pub fn grid_text_cols(n: usize, cols: usize, steps: usize) -> String {
    let dt = 1.0 / 240.0;
    let mut s = format!(
        "name = \"grid{n}\"\nhorizon = {:?}\ndt = {dt:?}\ncommunication = \"on\"\n",
        steps as f64 * dt
    );
    for k in 0..n {
        let (row, col) = (k / cols, k % cols);
        let (x, y) = (2.0 * col as f64, 2.0 * row as f64);
        let (tx, ty, speed) = if col % 2 == 0 {
            (x + 2.0, y + 0.6, 1.0)
        } else {
            (x - 2.0, y - 0.6, 0.8)
        };
        let _ = write!(
            s,
            r#"
[[bodies]]
name = "b{k}"

[bodies.plant]
kind = "rigid"
start = [{x:?}, {y:?}]
shape = {{ type = "circle", radius = 0.2 }}
mass = 1.0
actuator = {{ gain = [[1.0, 0.0], [0.0, 1.0]] }}
ground_friction = {{ coulomb = 0.5, viscous = 0.5 }}

[bodies.target]
center = [{tx:?}, {ty:?}]
radius = 0.8

[bodies.controller]
zone_radius = 0.4
nominal = {{ gain = 1.0, max_speed = {speed:?} }}
zone_speed_limit = 1.5

[bodies.controller.cascade]
k1 = 2.0
k2 = 20.0
rho0 = 1.0
rho_inf = 0.3
decay = 1.0
"#
        );
    }
    s
}
