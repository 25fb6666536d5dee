//! The referee's problem generators.

use super::Problem;
use nalgebra::{Matrix2, Rotation2, Vector2};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use vcz::control::barrier;
use vcz::control::qp::{CapturedQp, Constraint, QpConfig, QpSolver};

/// Problems share a configuration in groups of this many (one solver pair per group).
const GROUP: usize = 8;

fn log_uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    10f64.powf(rng.random_range(lo..hi))
}

fn direction(rng: &mut ChaCha8Rng) -> Vector2<f64> {
    let a = rng.random_range(0.0..std::f64::consts::TAU);
    Vector2::new(a.cos(), a.sin())
}

/// `H = R diag(l) R^T` (condition number up to 25), times a cost scale that is 1 four times in
/// five and else log-uniform in [1e-4, 1e4] (it scales `p` alike, so the optimum is kept).
fn config(rng: &mut ChaCha8Rng, slack_penalty: f64) -> QpConfig {
    let r = Rotation2::new(rng.random_range(0.0..std::f64::consts::PI)).into_inner();
    let l = Vector2::new(rng.random_range(0.2..5.0), rng.random_range(0.2..5.0));
    let h = r * Matrix2::from_diagonal(&l) * r.transpose();
    let eta = if rng.random_bool(0.2) {
        log_uniform(rng, -4.0, 4.0)
    } else {
        1.0
    };
    QpConfig {
        cost: (h + h.transpose()) * (eta / 2.0),
        slack_penalty: slack_penalty * eta,
        speed_limit: rng.random_bool(0.4).then(|| rng.random_range(0.5..5.0)),
        solver: QpSolver::Auto,
    }
}

/// A row through nothing in particular, with a coefficient size over three decades.
fn coef(rng: &mut ChaCha8Rng) -> Vector2<f64> {
    direction(rng) * log_uniform(rng, -1.0, 2.0)
}

/// A row held at `u0` with a margin often near zero, or (a quarter of the time) a degenerate
/// relative of an earlier row: an exact duplicate, a parallel copy, a copy turned by
/// 1e-12..1e-3 rad, or its near-opposite closing a thin wedge around `u0`.
fn planted_row(rng: &mut ChaCha8Rng, rows: &[Constraint], u0: Vector2<f64>) -> Constraint {
    let held = |c: Vector2<f64>, margin: f64| Constraint {
        coef: c,
        offset: -c.dot(&u0) + margin * c.norm(),
    };
    if rows.is_empty() || rng.random_bool(0.75) {
        let c = coef(rng);
        return held(c, rng.random_range(0.0f64..1.0).powi(3) * 2.0);
    }
    let prev = rows[rng.random_range(0..rows.len())];
    let turn = |rng: &mut ChaCha8Rng| {
        Rotation2::new(
            log_uniform(rng, -12.0, -3.0) * if rng.random_bool(0.5) { 1.0 } else { -1.0 },
        )
    };
    match rng.random_range(0..4) {
        0 => prev,
        1 => {
            let k = log_uniform(rng, -3.0, 3.0);
            let slack = (prev.coef.dot(&u0) + prev.offset) * k;
            held(
                prev.coef * k,
                slack / (prev.coef.norm() * k) + rng.random_range(0.0..0.1),
            )
        }
        2 => {
            let c = turn(rng) * prev.coef;
            held(c, rng.random_range(0.0f64..1.0).powi(3))
        }
        _ => {
            let c = turn(rng) * -prev.coef;
            held(c, log_uniform(rng, -9.0, -1.0))
        }
    }
}

/// Feasible by construction: every row holds at a planted `u0` inside the box.
fn planted(rng: &mut ChaCha8Rng, config: &QpConfig, n: usize) -> (Vec<Constraint>, Vector2<f64>) {
    let m = config.speed_limit.unwrap_or(4.0);
    let u0 = Vector2::new(rng.random_range(-0.9..0.9), rng.random_range(-0.9..0.9)) * m;
    let mut rows = Vec::with_capacity(n);
    for _ in 0..n {
        let r = planted_row(rng, &rows, u0);
        rows.push(r);
    }
    (rows, u0)
}

/// A reach row within +-3 of being met at `u0`.
fn reach(rng: &mut ChaCha8Rng, u0: Vector2<f64>) -> Constraint {
    let c = coef(rng);
    Constraint {
        coef: c,
        offset: -c.dot(&u0) + rng.random_range(-3.0..3.0),
    }
}

/// Planted rows plus a strip `0 <= a . (u - u0) <= w |a|` of width `w = +-delta`,
/// `delta` in [1e-5, 1e-2] (feasible) or [1e-3, 1e-2] (infeasible): a known margin.
fn strip(
    rng: &mut ChaCha8Rng,
    config: &QpConfig,
    n: usize,
) -> (Vec<Constraint>, Vector2<f64>, bool) {
    let (mut rows, u0) = planted(rng, config, n.saturating_sub(2));
    let a = coef(rng);
    // Infeasible by at least 1e-3: clarabel's reduced ("almost solved") tolerance is 1e-4, and
    // inside it clarabel may call an infeasible strip solved (the exact path never does).
    let w = if rng.random_bool(0.5) {
        log_uniform(rng, -5.0, -2.0)
    } else {
        -log_uniform(rng, -3.0, -2.0)
    };
    rows.push(Constraint {
        coef: a,
        offset: -a.dot(&u0),
    });
    // Turned rows meet somewhere, so only a feasible strip may be turned (by up to 1e-9 rad).
    let tilt = if w > 0.0 {
        rng.random_range(-1e-9..1e-9)
    } else {
        0.0
    };
    let b = Rotation2::new(tilt) * -a;
    rows.push(Constraint {
        coef: b,
        offset: -b.dot(&u0) + w * a.norm(),
    });
    (rows, u0, w > 0.0)
}

/// Random half-planes with no planted point (class unknown).
fn wild(rng: &mut ChaCha8Rng, n: usize) -> Vec<Constraint> {
    (0..n)
        .map(|_| {
            let c = coef(rng);
            Constraint {
                coef: c,
                offset: c.norm() * rng.random_range(-3.0..1.0),
            }
        })
        .collect()
}

/// The loop near the target: the reach gradient `-2 (c - b_R)` nearly vanishes while
/// `dh_d/dt < 0`, so the slack carries the reach row; obstacles a few metres off.
fn slack(rng: &mut ChaCha8Rng, n: usize) -> CapturedQp {
    let d = direction(rng) * log_uniform(rng, -4.0, -0.3);
    let schedule = barrier::ReachSchedule {
        start: 15.0,
        end: 0.5,
        horizon: 10.0,
    };
    let h = barrier::reach(d, rng.random_range(9.7..10.0), Vector2::zeros(), &schedule);
    let avoid = (0..n)
        .map(|_| {
            let b = d + direction(rng) * rng.random_range(2.5..6.0);
            let v = Vector2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            Constraint::cbf(&barrier::avoid(d, b, v, 1.5, 0.5), 2.0)
        })
        .collect();
    CapturedQp {
        avoid,
        reach: Constraint::cbf(&h, rng.random_range(0.5..8.0)),
        nominal: -d,
    }
}

/// Scales the input by `sigma` (offsets, `u_nom` and the box alike: the optimum scales too)
/// and each avoid row by its own factor (no feasible set changes).
fn scale(rng: &mut ChaCha8Rng, p: &mut Problem, sigma: f64, rows_too: bool) {
    for c in &mut p.qp.avoid {
        let k = if rows_too {
            log_uniform(rng, -6.0, 6.0)
        } else {
            1.0
        };
        c.coef *= k;
        c.offset *= k * sigma;
    }
    p.qp.reach.offset *= sigma;
    p.qp.nominal *= sigma;
}

/// One group of problems of one kind on one configuration; `rows` fixes the avoid rows.
fn group(rng: &mut ChaCha8Rng, out: &mut Vec<Problem>, rows: Option<usize>) {
    let kind = rng.random_range(0..10);
    let penalty = match kind {
        7 => 1e4,
        8 => 1e6,
        _ => log_uniform(rng, 0.0, 4.0),
    };
    let mut config = config(rng, penalty);
    let n = if rng.random_bool(0.75) {
        rng.random_range(1..=6)
    } else {
        rng.random_range(7..=14)
    };
    let n = rows.unwrap_or(n);
    let (sigma, rows_too) = match rng.random_range(0..10) {
        0 | 1 => (log_uniform(rng, -6.0, 6.0), rng.random_bool(0.5)),
        2 => (1.0, true),
        _ => (1.0, false),
    };
    config.speed_limit = config.speed_limit.map(|m| m * sigma);
    let unscaled = QpConfig {
        speed_limit: config.speed_limit.map(|m| m / sigma),
        ..config
    };
    for _ in 0..GROUP {
        let (qp, feasible) = match kind {
            0..=6 => {
                // Planted: feasible by construction; a strip: feasible or not, as drawn.
                let (avoid, u0, ok) = if kind <= 3 {
                    let (avoid, u0) = planted(rng, &unscaled, n);
                    (avoid, u0, true)
                } else {
                    strip(rng, &unscaled, n)
                };
                let nominal = u0 + direction(rng) * rng.random_range(0.0..4.0);
                let reach = reach(rng, u0);
                (
                    CapturedQp {
                        avoid,
                        reach,
                        nominal,
                    },
                    Some(ok),
                )
            }
            7 | 8 => (slack(rng, n), None),
            _ => {
                let nominal =
                    Vector2::new(rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0));
                let reach = reach(rng, Vector2::zeros());
                (
                    CapturedQp {
                        avoid: wild(rng, n),
                        reach,
                        nominal,
                    },
                    None,
                )
            }
        };
        let mut p = Problem {
            config,
            qp,
            feasible,
        };
        scale(rng, &mut p, sigma, rows_too);
        out.push(p);
    }
}

/// `n` problems (rounded up to whole groups) over every category.
pub fn suite(rng: &mut ChaCha8Rng, n: usize) -> Vec<Problem> {
    let mut out = Vec::with_capacity(n + GROUP);
    while out.len() < n {
        group(rng, &mut out, None);
    }
    out
}

/// The same categories with `rows` avoid rows each: past the exact path's row budget, so the
/// auto path screens them.
pub fn suite_rows(rng: &mut ChaCha8Rng, n: usize, rows: usize) -> Vec<Problem> {
    let mut out = Vec::with_capacity(n + GROUP);
    while out.len() < n {
        group(rng, &mut out, Some(rows));
    }
    out
}
