//! Worlds with many obstacles, for the broad phase's tests and bench: `worlds/paper.toml`'s
//! plant, target and controller with its obstacles replaced.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};
use vcz::world::World;

/// `worlds/paper.toml` up to its first obstacle, with `dt` set, then `obstacles`, then the rest.
pub fn with_obstacles(dt: f64, obstacles: &str) -> World {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("worlds/paper.toml")).expect("paper.toml");
    let (head, tail) = text.split_once("[[obstacles]]").expect("obstacles");
    let rest = &tail[tail.find("[target]").expect("a target")..];
    let head = head.replace("dt = 0.001", &format!("dt = {dt}"));
    World::parse(&format!("{head}{obstacles}{rest}"), Path::new("crowd.toml")).expect("parses")
}

/// `n` static discs of radius 0.05 on a square grid `spacing` apart, away from the start.
pub fn disc_grid(n: usize, spacing: f64) -> World {
    let side = (n as f64).sqrt().ceil() as usize;
    let mut s = String::new();
    for k in 0..n {
        let (x, y) = (
            20.0 + (k % side) as f64 * spacing,
            (k / side) as f64 * spacing,
        );
        s += &format!(
            "[[obstacles]]\nshape = {{ type = \"circle\", radius = 0.05 }}\n\
             motion = {{ type = \"static\", position = [{x}, {y}] }}\n\n"
        );
    }
    with_obstacles(0.0005, &s)
}

/// `n` obstacles of every law and several shapes, some turning, in a 30 m square.
pub fn random_crowd(seed: u64, n: usize) -> World {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut p = || [rng.random_range(-5.0..25.0), rng.random_range(-5.0..25.0)];
    let mut s = String::new();
    let mut draws = ChaCha8Rng::seed_from_u64(seed ^ 0xabc);
    for _ in 0..n {
        let shape = match draws.random_range(0..3) {
            0 => format!(
                "{{ type = \"circle\", radius = {} }}",
                draws.random_range(0.05..1.0)
            ),
            1 => "{ type = \"polygon\", vertices = [[0.5, 0.2], [1.5, 0.2], [0.5, 1.4]] }".into(),
            _ => "{ type = \"box\", half_extents = [0.6, 0.2] }".into(),
        };
        let [a, b, c] = [p(), p(), p()];
        let motion = match draws.random_range(0..4) {
            0 => format!("{{ type = \"static\", position = {a:?} }}"),
            1 => format!(
                "{{ type = \"linear\", start = {a:?}, velocity = [{}, {}] }}",
                draws.random_range(-1.5..1.5),
                draws.random_range(-1.5..1.5)
            ),
            2 => format!(
                "{{ type = \"circular\", center = {a:?}, radius = {}, angular_speed = {} }}",
                draws.random_range(0.1..4.0),
                draws.random_range(-1.0..1.0)
            ),
            _ => format!(
                "{{ type = \"waypoints\", points = [{{ t = 0.0, position = {a:?} }}, \
                 {{ t = 4.0, position = {b:?} }}, {{ t = 9.0, position = {c:?} }}] }}"
            ),
        };
        let spin = if draws.random_bool(0.5) {
            draws.random_range(-2.0..2.0)
        } else {
            0.0
        };
        s += &format!("[[obstacles]]\nshape = {shape}\nmotion = {motion}\nspin = {spin}\n\n");
    }
    with_obstacles(0.005, &s)
}
