//! The `[stress]` table: validation with file positions, and what each drawn parameter does
//! to the world (library level, no campaign runs).

use std::path::{Path, PathBuf};
use vcz::stress::sample;
use vcz::world::stress::Knob;
use vcz::world::{PlantSpec, World, WorldError};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/stress")
        .join(name)
}

/// World parsing needs a large stack (expressions are stored inline).
fn big_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .stack_size(64 << 20)
        .spawn(f)
        .unwrap()
        .join()
        .unwrap()
}

fn crossing_with(stress: &str) -> String {
    let text = std::fs::read_to_string(fixture("crossing.toml")).unwrap();
    let base = &text[..text.find("[stress]").unwrap()];
    format!("{base}[stress]\n{stress}\n")
}

/// Parses `text`; on error returns the message and the 1-based line it points at.
fn parse(text: String) -> Result<World, (String, usize)> {
    big_stack(move || match World::parse(&text, Path::new("t.toml")) {
        Ok(w) => Ok(w),
        Err(WorldError::Parse { line, message, .. }) => Err((message, line)),
        Err(e) => Err((e.to_string(), 0)),
    })
}

fn line_of(text: &str, needle: &str) -> usize {
    text[..text.find(needle).unwrap()].matches('\n').count() + 1
}

#[test]
fn bad_ranges_name_the_key_and_its_line() {
    let cases = [
        ("mass = [1.0, 2.0]", "applies to `rigid` plants only"),
        ("obstacle_speed = [-1.0, 2.0]", "outside the allowed"),
        ("obstacle_speed = [2.0, 1.0]", "is empty"),
        ("control_delay = [0, 1.5]", "whole steps"),
        ("control_delay = { normal = [1.0, 0.2] }", "whole steps"),
        ("dt = [0.001, 20.0]", "outside the allowed"),
        ("gust_strength = [0.0, 1.0]", "rigid"),
        ("position_noise = { log_uniform = [0.0, 1.0] }", "0 < lo"),
        (
            "position_noise = { gamma = [1.0, 1.0] }",
            "unknown distribution",
        ),
        ("position_noise = [1.0, 2.0, 3.0]", "two numbers"),
        ("wind = [0.0, 1.0]", "unknown field"),
        (
            "obstacle_phase = [0.0, 1.0]\npin = { \"obstacle_phase.nobody\" = 0.5 }",
            "not a drawn parameter",
        ),
        (
            "obstacle_speed = [0.5, 1.0]\npin = { \"obstacle_speed.crosser\" = -1.0 }",
            "not a value",
        ),
        ("runs = 0", "at least 1"),
    ];
    for (stress, expect) in cases {
        let text = crossing_with(stress);
        let (message, line) = parse(text.clone()).expect_err(stress);
        assert!(message.contains(expect), "{stress}: {message}");
        let key = if stress.contains("pin") {
            "pin"
        } else {
            stress.split([' ', '=']).next().unwrap()
        };
        let header = text.find("[stress]").unwrap();
        let at = header + text[header..].find(&format!("\n{key}")).unwrap() + 1;
        let want = line_of(&text, "[stress]")..=text[..at].matches('\n').count() + 1;
        assert!(
            want.contains(&line),
            "{stress}: line {line}, wanted {want:?}"
        );
    }
    let ok = crossing_with(
        "obstacle_speed = { normal = [1.0, 0.1] }\ncontrol_delay = 2\npin = { \"obstacle_speed.crosser\" = 1.5 }",
    );
    assert!(parse(ok).is_ok());
}

#[test]
fn every_knob_changes_what_it_names() {
    let w = big_stack(|| World::load(fixture("every_knob.toml")).unwrap());
    let spec = w.stress.clone().unwrap();
    let params = spec.parameters(&w);
    let names: Vec<&str> = params.iter().map(|p| p.name.as_str()).collect();
    assert!(names.contains(&"obstacle_phase.orbit") && names.contains(&"obstacle_speed.path"));
    assert!(
        !names.iter().any(|n| n.ends_with(".static")),
        "static obstacles are not retimed"
    );
    // A value for each parameter, inside its range, each at its own quantile: paired knobs
    // (the two gains, the two start offsets, the two noises) then get different values, so a
    // swap between them is caught.
    let n = params.len() as f64;
    let values: Vec<f64> = params
        .iter()
        .enumerate()
        .map(|(i, p)| {
            if p.knob == Knob::ControlDelay {
                1.0
            } else {
                p.dist.quantile(0.1 + 0.8 * (i as f64 + 1.0) / (n + 1.0))
            }
        })
        .collect();
    let get = |k: Knob| values[params.iter().position(|p| p.knob == k).unwrap()];
    for (a, b) in [
        (Knob::Gain(0), Knob::Gain(1)),
        (Knob::Start(0), Knob::Start(1)),
        (Knob::PositionNoise, Knob::VelocityNoise),
        (Knob::GroundCoulomb, Knob::GroundViscous),
    ] {
        assert_ne!(
            get(a),
            get(b),
            "{a:?} and {b:?} must differ to catch a swap"
        );
    }
    let (v, imp) = big_stack({
        let (w, params, values) = (w.clone(), params.clone(), values.clone());
        move || sample::apply(&w, &params, &values)
    });
    let (PlantSpec::Rigid(a), PlantSpec::Rigid(b)) = (&w.plant, &v.plant) else {
        panic!()
    };
    assert_eq!(b.mass.0, get(Knob::Mass));
    assert_eq!(b.friction.0, get(Knob::Friction));
    assert_eq!(b.linear_damping.0, get(Knob::Damping));
    assert_eq!(b.ground_friction.coulomb.0, get(Knob::GroundCoulomb));
    assert_eq!(b.ground_friction.viscous.0, get(Knob::GroundViscous));
    let th = get(Knob::Misalignment);
    let rot = nalgebra::Matrix2::new(th.cos(), -th.sin(), th.sin(), th.cos());
    let d = nalgebra::Matrix2::from_diagonal(&nalgebra::Vector2::new(
        get(Knob::Gain(0)),
        get(Knob::Gain(1)),
    ));
    assert!((b.actuator.gain.matrix() - rot * a.actuator.gain.matrix() * d).norm() < 1e-12);
    let s = get(Knob::DisturbanceScale);
    assert_eq!(b.disturbance.constant[1].0, a.disturbance.constant[1].0 * s);
    let (sa, sb) = (
        a.disturbance.sine.as_ref().unwrap(),
        b.disturbance.sine.as_ref().unwrap(),
    );
    assert_eq!(sb.amplitude[0].0, sa.amplitude[0].0 * s);
    assert_eq!(sb.omega.0, get(Knob::SineOmega));
    assert_eq!(
        b.disturbance.gusts.as_ref().unwrap().strength.0,
        get(Knob::GustStrength)
    );
    let (fa, fb) = (
        a.disturbance.field.as_ref().unwrap(),
        b.disturbance.field.as_ref().unwrap(),
    );
    assert!((fb[0].eval(0.3, 1.0, 2.0) - s * fa[0].eval(0.3, 1.0, 2.0)).abs() < 1e-12);
    assert_eq!(b.start[0].0, a.start[0].0 + get(Knob::Start(0)));
    assert_eq!(b.start[1].0, a.start[1].0 + get(Knob::Start(1)));
    assert_eq!(v.dt(), get(Knob::Dt));
    assert_eq!(imp.position_noise, get(Knob::PositionNoise));
    assert_eq!(imp.velocity_noise, get(Knob::VelocityNoise));
    assert_eq!(imp.control_delay, 1);
    // Retiming: the new law at t is the old one at s (t + tau), for every kind of law.
    for j in 1..3 {
        let (sp, ph) = (get(Knob::ObstacleSpeed(j)), get(Knob::ObstaclePhase(j)));
        for t in [0.0, 0.7, 2.5, 3.9] {
            let (new, old) = (
                v.obstacles[j].motion.position(t),
                w.obstacles[j].motion.position(sp * (t + ph)),
            );
            assert!((new - old).norm() < 1e-12, "obstacle {j} at {t}");
        }
    }
    assert_eq!(v.obstacles[0].motion, w.obstacles[0].motion);
    assert!(v.stress.is_none());
}

#[test]
fn ode_input_matrix_and_wind_are_rewritten() {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/paper.toml"))
            .unwrap();
    let text = format!(
        "{text}\n[stress]\nactuator_misalignment = [0.3, 0.3]\nactuator_gain = [0.5, 2.0]\ndisturbance_scale = 2.5\n"
    );
    let w = parse(text).unwrap();
    let params = w.stress.as_ref().unwrap().parameters(&w);
    let values = vec![0.3, 0.5, 2.0, 2.5];
    let (v, _) = big_stack({
        let (w, params) = (w.clone(), params.clone());
        move || sample::apply(&w, &params, &values)
    });
    let (PlantSpec::Ode(a), PlantSpec::Ode(b)) = (&w.plant, &v.plant) else {
        panic!()
    };
    let g =
        |o: &vcz::world::OdeSpec| nalgebra::Matrix2::from_fn(|r, c| o.g[r][c].eval(0.1, 0.2, 0.3));
    let rot = nalgebra::Matrix2::new(0.3f64.cos(), -0.3f64.sin(), 0.3f64.sin(), 0.3f64.cos());
    let d = nalgebra::Matrix2::new(0.5, 0.0, 0.0, 2.0);
    assert!((g(b) - rot * g(a) * d).norm() < 1e-12);
    let (wa, wb) = (a.w.as_ref().unwrap(), b.w.as_ref().unwrap());
    assert!((wb[1].eval(1.2, 0.0, 0.0) - 2.5 * wa[1].eval(1.2, 0.0, 0.0)).abs() < 1e-12);
}

#[test]
fn draws_depend_on_seed_and_index_only_and_pins_hold() {
    let w = big_stack(|| World::load(fixture("crossing.toml")).unwrap());
    let spec = w.stress.clone().unwrap();
    let params = spec.parameters(&w);
    let a = sample::draw(&params, 5, 17);
    assert_eq!(a, sample::draw(&params, 5, 17));
    assert_ne!(a, sample::draw(&params, 5, 18));
    assert_ne!(a, sample::draw(&params, 6, 17));
    assert_eq!(a.0, sample::run_seed(5, 17));
    let mut pinned = spec.clone();
    pinned.pin.insert("obstacle_speed.crosser".into(), 1.25);
    let (free, held) = (
        sample::values(&spec, &params, &a.1),
        sample::values(&pinned, &params, &a.1),
    );
    assert_eq!(held[0], 1.25);
    assert_eq!(free[1..], held[1..], "a pin leaves the other draws alone");
    for (p, (&u, &x)) in params.iter().zip(a.1.iter().zip(&free)) {
        let (lo, hi) = p.dist.support();
        assert!(
            (0.0..1.0).contains(&u) && (lo..=hi).contains(&x),
            "{}",
            p.name
        );
    }
}

/// Small stress values once vanished: the sampler rebuilt `g` and `w` as text `(1e-5)*(...)`,
/// which exmex could not read, and silently kept the unscaled expression. Episodes were
/// recorded at 1e-5 but ran at 1.
#[test]
fn small_scales_reach_the_ode_exactly() {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/paper.toml"))
            .unwrap();
    let text = format!(
        "{text}\n[stress]\nactuator_gain = 0.00001\nactuator_misalignment = 1e-7\ndisturbance_scale = 1e-5\n"
    );
    let w = parse(text).unwrap();
    let params = w.stress.as_ref().unwrap().parameters(&w);
    let values = vec![1e-7, 1e-5, 1e-5, 1e-5];
    let (v, _) = big_stack({
        let (w, params) = (w.clone(), params.clone());
        move || sample::apply(&w, &params, &values)
    });
    let (PlantSpec::Ode(a), PlantSpec::Ode(b)) = (&w.plant, &v.plant) else {
        panic!()
    };
    let (c, s) = (1e-7f64.cos(), 1e-7f64.sin());
    let at = |e: &vcz::world::expr::Expr| e.eval(0.1, 0.2, 0.3);
    for row in 0..2 {
        for col in 0..2 {
            let (r0, r1) = if row == 0 { (c, -s) } else { (s, c) };
            let want = r0 * 1e-5 * at(&a.g[0][col]) + r1 * 1e-5 * at(&a.g[1][col]);
            assert_eq!(
                at(&b.g[row][col]).to_bits(),
                want.to_bits(),
                "g[{row}][{col}]"
            );
        }
    }
    let (wa, wb) = (a.w.as_ref().unwrap(), b.w.as_ref().unwrap());
    for i in 0..2 {
        assert_eq!(
            at(&wb[i]).to_bits(),
            (1e-5 * at(&wa[i])).to_bits(),
            "w[{i}]"
        );
    }
}
