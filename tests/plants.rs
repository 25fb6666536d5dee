//! The plants against closed forms (issue #17): a free rapier body under constant forces,
//! Coulomb and viscous ground friction, the hidden actuator, the mass, a constant wind, and
//! the ODE plant's RK4 order.
//!
//! Rapier integrates by semi-implicit (symplectic) Euler, and it splits each of our steps of
//! `dt` into `s = IntegrationParameters::num_solver_iterations` substeps of `h = dt / s`,
//! holding the force we added for the whole step. Under a constant acceleration `a` from
//! `(x0, v0)` that gives, after `n` steps (`N = s n` substeps, `t = n dt`),
//!
//! * `v_n = v0 + a t` (exact: each substep adds `a h`), and
//! * `x_n = x0 + v0 t + a h^2 N (N + 1) / 2 = x0 + v0 t + a t^2 / 2 + a h t / 2`,
//!
//! so the position leads the continuous `x(t)` by `a h t / 2 <= a dt t / 2` (O(dt) per unit
//! time). The discrete forms are checked to rounding (1e-12), the continuous ones to that
//! O(dt) bound.

use nalgebra::{Matrix2, Vector2};
use std::path::Path;
use vcz::plant::Plant;
use vcz::plant::ode::OdePlant;
use vcz::plant::rigid::RigidPlant;
use vcz::world::{PlantSpec, World};

/// Rounding over a few hundred steps of O(1) numbers: far above 1e-16 per step, far below
/// any discretisation effect we check.
const ROUND: f64 = 1e-12;

/// Rapier's substeps per step.
fn substeps() -> f64 {
    rapier2d_f64::prelude::IntegrationParameters::default().num_solver_iterations as f64
}

/// A rigid world with no obstacles: a disc with `plant` lines added to `[plant]` and
/// `tables` (sub-tables of `[plant]`) after it.
fn rigid_world(dt: f64, plant: &str, tables: &str) -> World {
    let text = rigid_text(dt, plant, tables);
    World::parse(&text, Path::new("x.toml")).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// The text of [`rigid_world`] (horizon 10 s).
fn rigid_text(dt: f64, plant: &str, tables: &str) -> String {
    format!(
        r#"
name = "plant_test"
horizon = 10.0
dt = {dt:?}

[plant]
kind = "rigid"
shape = {{ type = "circle", radius = 0.2 }}
{plant}
{tables}

[target]
center = [50.0, 50.0]
radius = 1.1

[controller]
zone_radius = 0.5

[controller.cascade]
k1 = 2.0
k2 = 20.0
rho0 = 1.0
rho_inf = 0.3
decay = 1.0
"#
    )
}

fn rigid_plant(world: &World) -> RigidPlant {
    let PlantSpec::Rigid(spec) = &world.plant else {
        panic!("not a rigid world")
    };
    RigidPlant::new(world, spec, 7).unwrap()
}

fn ode_plant(world: &World) -> OdePlant {
    let PlantSpec::Ode(spec) = &world.plant else {
        panic!("not an ode world")
    };
    OdePlant::new(spec, &world.obstacles, world.time_grid())
}

fn close(a: Vector2<f64>, b: Vector2<f64>, tol: f64, what: &str) {
    assert!(
        (a - b).norm() <= tol,
        "{what}: got ({:.15}, {:.15}), expected ({:.15}, {:.15}), |diff| {:.3e} > {tol:.3e}",
        a.x,
        a.y,
        b.x,
        b.y,
        (a - b).norm()
    );
}

/// Constant force on a free body: the semi-implicit Euler closed form to rounding, and the
/// continuous parabola to the O(dt) offset `a dt t / 2`.
#[test]
fn free_body_under_constant_force_follows_the_parabola() {
    let (dt, m) = (0.01, 2.0);
    let (x0, v0) = (Vector2::new(0.3, -0.7), Vector2::new(0.5, 0.25));
    let force = Vector2::new(3.0, -1.2);
    let world = rigid_world(
        dt,
        &format!(
            "start = [{}, {}]\nvelocity = [{}, {}]\nmass = {m:?}\nactuator = {{ gain = [[1.0, 0.0], [0.0, 1.0]] }}",
            x0.x, x0.y, v0.x, v0.y
        ),
        "",
    );
    let mut p = rigid_plant(&world);
    let a = force / m;
    let s = substeps();
    let h = dt / s;
    for n in 1..=200usize {
        let applied = p.step(force, 0.0).unwrap();
        close(
            applied.force,
            force,
            0.0,
            "applied force (identity actuator)",
        );
        let t = n as f64 * dt;
        assert!((p.time() - t).abs() < ROUND, "time {} vs {t}", p.time());
        let b = p.body();
        close(b.velocity, v0 + a * t, ROUND, &format!("v at step {n}"));
        let big_n = s * n as f64;
        let discrete = x0 + v0 * t + a * (h * h * big_n * (big_n + 1.0) / 2.0);
        close(b.position, discrete, ROUND, &format!("x at step {n}"));
        let continuous = x0 + v0 * t + a * (t * t / 2.0);
        // Semi-implicit Euler leads the parabola by a h t / 2, at most a dt t / 2.
        close(
            b.position,
            continuous,
            a.norm() * dt * t / 2.0 + ROUND,
            &format!("x(t) at step {n}"),
        );
    }
}

/// Coulomb ground friction: `coulomb` is a force in newtons (not mu m g), so the body
/// decelerates at `a = coulomb / m` and stops after `v0 / a` seconds, `v0^2 / (2 a)` on.
#[test]
fn coulomb_friction_stops_the_body_at_the_closed_form_distance() {
    let (dt, m, c, v0) = (0.01, 2.0, 3.0, 1.2);
    let dir = Vector2::new(0.6, 0.8);
    let world = rigid_world(
        dt,
        &format!(
            "start = [0.0, 0.0]\nvelocity = [{:?}, {:?}]\nmass = {m:?}\n\
             actuator = {{ gain = [[1.0, 0.0], [0.0, 1.0]] }}\nground_friction = {{ coulomb = {c:?} }}",
            v0 * dir.x,
            v0 * dir.y
        ),
        "",
    );
    let mut p = rigid_plant(&world);
    let a = c / m;
    let (s, h) = (substeps(), dt / substeps());
    let t_stop = v0 / a;
    let mut n = 0usize;
    // While the speed is above the regularisation (1 mm/s) the force is exactly `c`.
    while p.body().velocity.norm() > 1e-9 {
        assert!(n < 1000, "never stopped");
        p.step(Vector2::zeros(), 0.0).unwrap();
        n += 1;
        let t = n as f64 * dt;
        let b = p.body();
        let speed = v0 - a * t;
        if speed > -ROUND {
            close(b.velocity, dir * speed, ROUND, &format!("v at step {n}"));
            let big_n = s * n as f64;
            let along = v0 * t - a * h * h * big_n * (big_n + 1.0) / 2.0;
            close(b.position, dir * along, ROUND, &format!("x at step {n}"));
        }
    }
    let stopped_at = n as f64 * dt;
    assert!(
        (stopped_at - t_stop).abs() <= dt,
        "stopped at {stopped_at}, expected {t_stop}"
    );
    let dist = p.body().position.norm();
    let expect = v0 * v0 / (2.0 * a);
    // The Euler lead, a dt t / 2 (here it lags: the acceleration opposes the motion).
    assert!(
        (dist - expect).abs() <= a * dt * t_stop / 2.0 + ROUND,
        "stop distance {dist:.6} vs v0^2/(2a) = {expect:.6}"
    );
    // It stopped along its initial direction.
    close(p.body().position / dist, dir, 1e-9, "stop direction");
}

/// Friction only removes kinetic energy: once stopped, a body under Coulomb friction alone
/// must not start moving. Failed before friction was capped at `m |v| / h`: the explicit,
/// regularised Coulomb term (force
/// `coulomb v / 1e-3` below 1 mm/s, held over a step) has a per-step velocity factor
/// `1 - coulomb dt / (m 1e-3)` = -14 here, so the rounding residue left at the stop grows
/// until |v| > 1 mm/s and then settles into a two-step limit cycle whose mean velocity is
/// not zero: the body crept (about 1.4 mm/s here, forever).
#[test]
fn coulomb_friction_never_accelerates_a_body() {
    let (dt, m, c, v0) = (0.01, 2.0, 3.0, 1.2);
    let world = rigid_world(
        dt,
        &format!(
            "start = [0.0, 0.0]\nvelocity = [{v0:?}, 0.0]\nmass = {m:?}\n\
             actuator = {{ gain = [[1.0, 0.0], [0.0, 1.0]] }}\nground_friction = {{ coulomb = {c:?} }}"
        ),
        "",
    );
    let mut p = rigid_plant(&world);
    let mut last = p.body().velocity.norm();
    for n in 1..=300 {
        p.step(Vector2::zeros(), 0.0).unwrap();
        let speed = p.body().velocity.norm();
        assert!(
            speed <= last + ROUND,
            "step {n}: friction alone raised the speed from {last:.3e} to {speed:.3e}"
        );
        last = speed;
    }
    let stop = v0 * v0 / (2.0 * c / m);
    let x = p.body().position.x;
    assert!(
        (x - stop).abs() <= (c / m) * dt * (v0 * m / c) / 2.0,
        "after 3 s the body is at {x:.6}, the stop point is {stop:.6}"
    );
}

/// Viscous friction: the force `-c v` held over a step gives `v_n = v0 (1 - c dt / m)^n`
/// exactly; against `v0 exp(-c t / m)` the error is `|v0| (k^2 t dt / 2) e^{-k t}` to first
/// order (`k = c / m`), checked with a factor 2 to spare.
#[test]
fn viscous_friction_decays_exponentially() {
    let (dt, m, c) = (0.01, 2.0, 0.8);
    let v0 = Vector2::new(1.0, -0.5);
    let world = rigid_world(
        dt,
        &format!(
            "start = [0.0, 0.0]\nvelocity = [{:?}, {:?}]\nmass = {m:?}\n\
             actuator = {{ gain = [[1.0, 0.0], [0.0, 1.0]] }}\nground_friction = {{ viscous = {c:?} }}",
            v0.x, v0.y
        ),
        "",
    );
    let mut p = rigid_plant(&world);
    let k = c / m;
    for n in 1..=300 {
        p.step(Vector2::zeros(), 0.0).unwrap();
        let t = n as f64 * dt;
        let v = p.body().velocity;
        close(
            v,
            v0 * (1.0 - k * dt).powi(n),
            ROUND,
            &format!("discrete decay at step {n}"),
        );
        close(
            v,
            v0 * (-k * t).exp(),
            v0.norm() * k * k * t * dt * (-k * t).exp(),
            &format!("v0 exp(-c t / m) at step {n}"),
        );
    }
}

/// The hidden actuator: a command along x accelerates the body along `B F`, not along `F`.
#[test]
fn misaligned_actuator_pushes_along_b_f() {
    let (dt, m) = (0.01, 1.5);
    let b = Matrix2::new(0.8, 0.3, -0.4, 0.6);
    let world = rigid_world(
        dt,
        &format!(
            "start = [0.0, 0.0]\nmass = {m:?}\nactuator = {{ gain = [[{:?}, {:?}], [{:?}, {:?}]] }}",
            b[(0, 0)],
            b[(0, 1)],
            b[(1, 0)],
            b[(1, 1)]
        ),
        "",
    );
    let mut p = rigid_plant(&world);
    let f = Vector2::new(2.0, 0.0);
    let applied = p.step(f, 0.0).unwrap();
    let bf = b * f;
    close(applied.force, bf, ROUND, "reported applied force");
    let v = p.body().velocity;
    // B F = (1.6, -0.8): not along x, so a plant ignoring B fails the direction check.
    close(
        v / v.norm(),
        bf / bf.norm(),
        1e-9,
        "first-step velocity direction",
    );
    close(v, bf * (dt / m), ROUND, "first-step velocity B F dt / m");
}

/// Doubling the mass halves the acceleration (same force, same steps).
#[test]
fn doubling_the_mass_halves_the_acceleration() {
    let dt = 0.01;
    let velocity_after = |m: f64| {
        let world = rigid_world(
            dt,
            &format!(
                "start = [0.0, 0.0]\nmass = {m:?}\nactuator = {{ gain = [[1.0, 0.0], [0.0, 1.0]] }}"
            ),
            "",
        );
        let mut p = rigid_plant(&world);
        for _ in 0..50 {
            p.step(Vector2::new(1.5, -2.5), 0.0).unwrap();
        }
        p.body().velocity
    };
    let (v1, v2) = (velocity_after(1.25), velocity_after(2.5));
    close(
        v1,
        Vector2::new(1.5, -2.5) * (50.0 * dt / 1.25),
        ROUND,
        "v, m",
    );
    close(v2 * 2.0, v1, ROUND, "2 v(2m) = v(m)");
}

/// A constant disturbance acts as that force: with no command, the body follows the
/// parabola of `D / m`.
#[test]
fn constant_disturbance_acts_as_a_force() {
    let (dt, m) = (0.01, 0.5);
    let d = Vector2::new(-0.75, 1.25);
    let world = rigid_world(
        dt,
        &format!(
            "start = [1.0, 2.0]\nmass = {m:?}\nactuator = {{ gain = [[1.0, 0.0], [0.0, 1.0]] }}"
        ),
        &format!("[plant.disturbance]\nconstant = [{:?}, {:?}]", d.x, d.y),
    );
    let mut p = rigid_plant(&world);
    let (s, h) = (substeps(), dt / substeps());
    let a = d / m;
    for n in 1..=100usize {
        let applied = p.step(Vector2::zeros(), 0.0).unwrap();
        close(applied.force, Vector2::zeros(), 0.0, "no actuator force");
        let t = n as f64 * dt;
        close(p.body().velocity, a * t, ROUND, &format!("v at step {n}"));
        let big_n = s * n as f64;
        close(
            p.body().position,
            Vector2::new(1.0, 2.0) + a * (h * h * big_n * (big_n + 1.0) / 2.0),
            ROUND,
            &format!("x at step {n}"),
        );
    }
}

fn ode_world(dt: f64, horizon: f64, x0: [f64; 2], f: [&str; 2], g: &str) -> World {
    let text = format!(
        r#"
name = "ode_test"
horizon = {horizon:?}
dt = {dt:?}

[plant]
kind = "ode"
x0 = [{:?}, {:?}]
f = ["{}", "{}"]
g = {g}

[target]
center = [50.0, 50.0]
radius = 1.1

[controller]
zone_radius = 0.5
gain = 1.0
"#,
        x0[0], x0[1], f[0], f[1]
    );
    World::parse(&text, Path::new("x.toml")).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// Runs the ODE plant to its horizon under a constant `u`; returns the final state.
fn ode_final(world: &World, u: Vector2<f64>) -> Vector2<f64> {
    let mut p = ode_plant(world);
    for _ in 0..world.steps() {
        p.step(u, 0.0).unwrap();
    }
    assert!((p.time() - world.horizon.0).abs() < ROUND);
    p.body().position
}

/// RK4 on `x' = -x`: one step multiplies by `R(h) = 1 - h + h^2/2 - h^3/6 + h^4/24`, so the
/// state is `R(h)^n x0` (to rounding), and the error against `exp(-t)` is O(h^4): halving `dt`
/// divides it by about 16 (within [12, 20]).
#[test]
fn ode_rk4_is_fourth_order_on_exponential_decay() {
    let x0 = [1.0, -2.0];
    let error_at = |dt: f64| {
        let world = ode_world(dt, 1.0, x0, ["-x1", "-x2"], "[[1.0, 0.0], [0.0, 1.0]]");
        let x = ode_final(&world, Vector2::zeros());
        let n = world.steps() as i32;
        let r = 1.0 - dt + dt * dt / 2.0 - dt.powi(3) / 6.0 + dt.powi(4) / 24.0;
        close(x, Vector2::from(x0) * r.powi(n), ROUND, "R(h)^n x0");
        (x - Vector2::from(x0) * (-1.0f64).exp()).norm()
    };
    let (e1, e2, e3) = (error_at(0.1), error_at(0.05), error_at(0.025));
    for (coarse, fine) in [(e1, e2), (e2, e3)] {
        let ratio = coarse / fine;
        assert!(
            (12.0..=20.0).contains(&ratio),
            "error ratio {ratio:.3} ({coarse:.3e} / {fine:.3e}) is not ~16"
        );
    }
    // The leading term: |x0| e^{-1} h^4 / 120 at t = 1, to 10%.
    let lead = Vector2::from(x0).norm() * (-1.0f64).exp() * 0.1f64.powi(4) / 120.0;
    assert!(
        (e1 / lead - 1.0).abs() < 0.1,
        "e(0.1) = {e1:.3e}, h^4 term {lead:.3e}"
    );
}

/// RK4 integrates a drift that is a polynomial of degree <= 3 in t (Simpson's rule), plus a
/// constant `g u`, exactly: `x(t) = x0 + (1.5 t + t^2 + t^3 / 4, -0.5 t) + g u t`.
#[test]
fn ode_rk4_is_exact_for_polynomial_drift() {
    let x0 = [0.25, -1.0];
    let world = ode_world(
        0.1,
        2.0,
        x0,
        ["1.5 + 2*t + 0.75*t*t", "-0.5"],
        "[[2.0, 0.5], [0.0, 3.0]]",
    );
    let u = Vector2::new(0.4, -0.2);
    let mut p = ode_plant(&world);
    let g = Matrix2::new(2.0, 0.5, 0.0, 3.0);
    for _ in 0..world.steps() {
        let applied = p.step(u, 0.0).unwrap();
        close(applied.force, g * u, ROUND, "g u");
        let t = p.time();
        let exact = Vector2::from(x0)
            + Vector2::new(1.5 * t + t * t + t.powi(3) / 4.0, -0.5 * t)
            + g * u * t;
        close(p.body().position, exact, ROUND, &format!("x({t})"));
    }
    assert_eq!(world.steps(), 20);
}

/// A horizon that is not a multiple of `dt` ends with a shortened step: both plants must
/// integrate just that long, so a constant rate lands exactly on `x0 + rate t_f`.
#[test]
fn shortened_last_step_ends_exactly_at_the_horizon() {
    // ODE: 10 steps of 0.1 and one of 0.05; the chord velocity of each step is the drift.
    let world = ode_world(
        0.1,
        1.05,
        [1.0, 2.0],
        ["0.5", "-1.25"],
        "[[1.0, 0.0], [0.0, 1.0]]",
    );
    assert_eq!(world.steps(), 11);
    let mut p = ode_plant(&world);
    for _ in 0..world.steps() {
        p.step(Vector2::zeros(), 0.0).unwrap();
        close(
            p.body().velocity,
            Vector2::new(0.5, -1.25),
            ROUND,
            "chord velocity",
        );
    }
    assert!((p.time() - 1.05).abs() < ROUND, "ends at {}", p.time());
    close(
        p.body().position,
        Vector2::new(1.0 + 0.5 * 1.05, 2.0 - 1.25 * 1.05),
        ROUND,
        "x(t_f)",
    );

    // Rigid: 0.25 s in steps of 0.1 (two full, one of 0.05); v(t_f) = F t_f / m.
    let plant = "start = [0.0, 0.0]\nmass = 2.0\nactuator = { gain = [[1.0, 0.0], [0.0, 1.0]] }";
    let text = rigid_text(0.1, plant, "").replace("horizon = 10.0", "horizon = 0.25");
    let world = World::parse(&text, Path::new("x.toml")).unwrap();
    assert_eq!(world.steps(), 3);
    let mut p = rigid_plant(&world);
    let f = Vector2::new(4.0, 1.0);
    for _ in 0..world.steps() {
        p.step(f, 0.0).unwrap();
    }
    assert!((p.time() - 0.25).abs() < ROUND, "ends at {}", p.time());
    close(
        p.body().velocity,
        f * (0.25 / 2.0),
        ROUND,
        "v(t_f) = F t_f / m",
    );
}
