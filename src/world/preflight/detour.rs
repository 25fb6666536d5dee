//! The detour warning: the reach ball against the zone's shortest way round the static
//! obstacles.
//!
//! The reach constraint keeps the zone inside `B(b_R, r_r(t))`, a ball that shrinks linearly
//! from `reach_radius_start` to `reach_radius_end` over `t_f`. Where walls force the zone off
//! the straight line (a door to one side, two rooms in a row), the zone's distance to the
//! target falls slower than the ball shrinks: the ball catches the zone against a wall, where
//! the reach and avoid rows conflict, and the run takes reach slack (guarantee void). No other
//! check sees this, since each of them looks at one place, not at the way. Here the zone goes
//! along its shortest free path at the pace its nominal gives it there (the part of
//! `gain (b_R - c)`, capped at `max_speed`, that points along the way: sliding along a wall,
//! the zone keeps only that part, and the reach row that must push it faster than its nominal
//! against a wall is what takes slack); when the zone falls outside the ball, the warning names
//! where and when, and the `reach_radius_start` that would hold it (or that none does, when
//! the way takes longer than `t_f`).

use super::super::{ObstacleModel, World};
use super::path::{Piece, length, shortest_path};
use super::{DETOUR, Warning};
use nalgebra::Vector2;
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::shape::{Ball, SharedShape};

/// Steps along the way at which the zone's progress is integrated.
const STEPS: usize = 4_000;

/// The zone's velocity at `c` as its nominal drives it: `gain (b_R - c)`, at most `max_speed`,
/// then cut to the `zone_speed_limit` box; `None` without a nominal (the zone then moves only
/// as the reach row pushes it, so no way is its own and only the first ball is checked).
fn cruise(world: &World, c: Vector2<f64>) -> Option<Vector2<f64>> {
    let ctl = &world.controller;
    let n = ctl.nominal.as_ref()?;
    let u = (world.target_center() - c) * n.gain.0;
    let u = if u.norm() > n.max_speed.0 {
        u * (n.max_speed.0 / u.norm())
    } else {
        u
    };
    Some(match ctl.zone_speed_limit {
        Some(v) => u.map(|x| x.clamp(-v.0, v.0)),
        None => u,
    })
}

/// The zone's place on its way at each step: `(t, place)`.
type Timeline = Vec<(f64, Vector2<f64>)>;

/// The zone going along `path` at the part of its nominal velocity that points along the way
/// (what is left of it when a wall's row takes the rest: the zone slides): `(t, place)` at
/// each step, or `Err(place)` where the nominal does not lead along the way at all.
fn timeline(world: &World, path: &[Vector2<f64>]) -> Option<Result<Timeline, Vector2<f64>>> {
    let len = length(path);
    let ds = len / STEPS as f64;
    let mut out = vec![(0.0, path[0])];
    let mut t = 0.0;
    for w in path.windows(2) {
        let seg = w[1] - w[0];
        let n = (seg.norm() / ds).ceil().max(1.0) as usize;
        let tau = seg / seg.norm().max(f64::MIN_POSITIVE);
        for k in 0..n {
            let p = w[0] + seg * ((k as f64 + 0.5) / n as f64);
            let along = cruise(world, p)?.dot(&tau);
            if along <= 1e-6 {
                return Some(Err(p));
            }
            t += seg.norm() / n as f64 / along;
            out.push((t, w[0] + seg * ((k + 1) as f64 / n as f64)));
        }
    }
    Some(Ok(out))
}

/// What the controller's rows keep the zone from: the static obstacles, as it sees them (true
/// convex parts, or bounding balls under the `ball` model). A moving obstacle passes; a wall
/// stays.
fn pieces(world: &World) -> Vec<Piece> {
    let tf = world.horizon.0;
    let mut out = Vec::new();
    for o in &world.obstacles {
        if o.motion.max_speed_over(0.0, tf) > 0.0 || o.spin.0 != 0.0 {
            continue;
        }
        let k = o.kinematics(0.0);
        let pose = Pose::new(Vector::new(k.position.x, k.position.y), k.angle);
        match world.controller.obstacles {
            ObstacleModel::Ball => {
                let (c, _, r) = o.ball(0.0);
                out.push(Piece {
                    shape: SharedShape::new(Ball::new(r)),
                    pose: Pose::translation(c.x, c.y),
                });
            }
            ObstacleModel::Shape => {
                for part in o.shape.convex_parts() {
                    let Ok(shape) = part.shape.to_parry() else {
                        continue;
                    };
                    let local = Pose::new(Vector::new(part.offset.x, part.offset.y), part.angle);
                    out.push(Piece {
                        shape,
                        pose: pose * local,
                    });
                }
            }
        }
    }
    out
}

/// The detour warning of `world`, if its reach schedule cannot hold along the way.
pub(super) fn detour(world: &World, out: &mut Vec<Warning>) {
    let pieces = pieces(world);
    if pieces.is_empty() {
        return;
    }
    let s = world.schedule();
    let need = s.zone_radius + s.body_radius;
    let (x0, b) = (world.start(), world.target_center());
    let (r0, rf, tf) = (s.reach_start, s.reach_end, world.horizon.0);
    let straight = (x0 - b).norm();
    // A start or target inside the grown obstacles, or a first ball that misses the start, is
    // an assumption's to report (the initial zone, the free target, the reach schedule).
    let clear = |p: Vector2<f64>| {
        pieces.iter().all(|q| {
            q.shape
                .distance_to_point(&q.pose, Vector::new(p.x, p.y), true)
                >= need
        })
    };
    if r0 < straight || !clear(x0) || !clear(b) {
        return;
    }
    let half = 1.25 * r0.max(straight) + 2.0 * need;
    let Some(path) = shortest_path(&pieces, need, x0, b, half) else {
        out.push(Warning {
            rule: DETOUR,
            message: format!(
                "no free way for the zone (the static obstacles grown by r_c + R_a = \
                 {need:.3}) from x(0) = ({:.3}, {:.3}) to the target within {half:.2} of it: \
                 open a way, or move the start or the target",
                x0.x, x0.y
            ),
        });
        return;
    };
    let len = length(&path);
    let way = format!(
        "the zone's shortest free way to the target (round the static obstacles grown by r_c + \
         R_a = {need:.3}) is {len:.2} m against {straight:.2} m straight"
    );
    let warn = |message: String| Warning {
        rule: DETOUR,
        message,
    };
    let line = match timeline(world, &path) {
        // Without a nominal only the first ball is checked: the whole way must lie in it.
        None => {
            let far = path.iter().map(|p| (p - b).norm()).fold(0.0, f64::max);
            if far > r0 {
                out.push(warn(format!(
                    "{way}, and it runs {far:.3} m from the target, beyond the reach ball's \
                     start radius {r0:.3}: raise reach_radius_start to at least {far:.3}"
                )));
            }
            return;
        }
        Some(Err(p)) => {
            out.push(warn(format!(
                "{way}, and at ({:.3}, {:.3}) it turns away from the target: the nominal \
                 (gain (b_R - c), at most max_speed) does not lead the zone along it, so only \
                 the reach row could, against a wall, with slack; open a more direct way or \
                 move the start",
                p.x, p.y
            )));
            return;
        }
        Some(Ok(line)) => line,
    };
    if let Some(c) = catch(&line, b, r0, rf, tf) {
        out.push(warn(caught(&way, &c, (r0, rf, tf))));
    }
}

/// The warning's words for a zone the reach ball catches on its way, with the remedy.
fn caught(way: &str, c: &Catch, (r0, rf, tf): (f64, f64, f64)) -> String {
    let remedy = if c.late {
        format!(
            "at that pace the zone comes within reach_radius_end = {rf:.3} of the target only \
             at t = {:.2} s, after t_f = {tf}: no start radius holds it; lengthen the horizon \
             past {:.2} s, speed the nominal up or shorten the way",
            c.arrive, c.arrive
        )
    } else {
        format!(
            "raise reach_radius_start to at least {:.3} (now {r0:.3}), or lengthen the horizon",
            c.needed * (1.0 + 1e-6)
        )
    };
    format!(
        "{way}; going along it at its nominal's pace (sliding where a wall takes part of it), \
         the zone is at ({:.3}, {:.3}) at t = {:.3} s, {:.3} m from the target, but the reach \
         radius is then {:.3}: the reach ball catches it on its way and the run takes reach \
         slack; {remedy}",
        c.at.x, c.at.y, c.t, c.distance, c.radius
    )
}

/// Where the reach ball first catches the zone on its way, and what would have held it.
struct Catch {
    /// When (at most `t_f`) and where, how far from the target, and the ball's radius then.
    t: f64,
    at: Vector2<f64>,
    distance: f64,
    radius: f64,
    /// The smallest start radius that keeps the zone inside at every step before `t_f`.
    needed: f64,
    /// The zone is still outside `r_rf` at `t_f`: no start radius helps.
    late: bool,
    /// When the zone first comes within `r_rf` (infinite if never).
    arrive: f64,
}

/// The ball `r_r(t) = r0 + (rf - r0) t / tf` (then `rf`) about `b` against the zone's `line`;
/// `None` when the ball holds the zone all along.
fn catch(line: &Timeline, b: Vector2<f64>, r0: f64, rf: f64, tf: f64) -> Option<Catch> {
    let radius = |t: f64| r0 + (rf - r0) * (t / tf).min(1.0);
    let mut first: Option<(f64, Vector2<f64>, f64)> = None;
    let mut needed: f64 = r0;
    let mut late = false;
    for &(t, p) in line {
        let d = (p - b).norm();
        if d > radius(t) + 1e-9 && first.is_none() {
            first = Some((t.min(tf), p, d));
        }
        if t < tf {
            let f = t / tf;
            needed = needed.max((d - rf * f) / (1.0 - f));
        } else if d > rf {
            late = true;
        }
    }
    let arrive = line
        .iter()
        .find(|(_, p)| (p - b).norm() <= rf)
        .map_or(f64::INFINITY, |(t, _)| *t);
    let (t, at, distance) = first?;
    Some(Catch {
        t,
        at,
        distance,
        radius: radius(t),
        needed,
        late,
        arrive,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A zone going at 1 m/s along `corners` (straight lines), sampled every 0.01 s.
    fn at_one_metre_a_second(corners: &[Vector2<f64>]) -> Timeline {
        let mut out = vec![(0.0, corners[0])];
        let mut t = 0.0;
        for w in corners.windows(2) {
            let n = ((w[1] - w[0]).norm() * 100.0).ceil() as usize;
            for k in 1..=n {
                t += (w[1] - w[0]).norm() / n as f64;
                out.push((t, w[0] + (w[1] - w[0]) * (k as f64 / n as f64)));
            }
        }
        out
    }

    #[test]
    fn the_ball_holds_a_straight_way_it_shrinks_slower_than() {
        let b = Vector2::zeros();
        let line = at_one_metre_a_second(&[Vector2::new(10.0, 0.0), b]);
        // 10.3 m to 0.45 m in 20 s: 0.49 m/s, slower than the zone.
        assert!(catch(&line, b, 10.3, 0.45, 20.0).is_none());
        // In 5 s the zone cannot arrive: caught, and no start radius helps.
        let c = catch(&line, b, 10.3, 0.45, 5.0).expect("caught");
        assert!(c.late && (c.arrive - 9.55).abs() < 0.02, "{}", c.arrive);
    }

    /// Sideways first (a door to one side): the ball catches the zone there, and the start
    /// radius it names holds the same way.
    #[test]
    fn a_sideways_start_is_caught_and_the_named_radius_holds_it() {
        let b = Vector2::zeros();
        let line = at_one_metre_a_second(&[Vector2::new(6.0, 0.0), Vector2::new(6.0, 4.0), b]);
        let c = catch(&line, b, 6.3, 0.45, 14.0).expect("caught");
        assert!(!c.late && c.distance > c.radius && c.t < 4.0, "at {}", c.t);
        assert!(catch(&line, b, c.needed * (1.0 + 1e-6), 0.45, 14.0).is_none());
        assert!(catch(&line, b, c.needed * 0.99, 0.45, 14.0).is_some());
    }
}
