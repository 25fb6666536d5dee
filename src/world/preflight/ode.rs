//! The first-order law's pre-flight warnings (ode plants): its gain window and rate.

use super::super::rigid::symmetric_part_min_eig;
use super::super::{OdeSpec, World};
use super::{
    RATE, SampledLoop, Sensing, Warning, rate_bound, reach, singular_values, sup_over_region,
    window,
};
use nalgebra::{Matrix2, Vector2};

/// The first-order law's warnings (ode plants): its gain window and rate.
pub(super) fn ode(world: &World, o: &OdeSpec, cbar: f64, h: f64, out: &mut Vec<Warning>) {
    let sense = Sensing::of(world);
    let Some(k) = world.controller.gain.map(|k| k.0.abs()) else {
        return;
    };
    let rc = world.controller.zone_radius.0;
    let at = |t: f64, x1: f64, x2: f64| {
        let e = |e: &crate::world::expr::Expr| e.eval(t, x1, x2);
        Matrix2::new(e(&o.g[0][0]), e(&o.g[0][1]), e(&o.g[1][0]), e(&o.g[1][1]))
    };
    let f_bar = sup_over_region(world, |t, x1, x2| {
        let w = o.w.as_ref().map_or(Vector2::zeros(), |w| {
            Vector2::new(w[0].eval(t, x1, x2), w[1].eval(t, x1, x2))
        });
        (Vector2::new(o.f[0].eval(t, x1, x2), o.f[1].eval(t, x1, x2)) + w).norm()
    });
    let g_max = sup_over_region(world, |t, x1, x2| singular_values(&at(t, x1, x2)).1);
    // The narrowest reach over the region (its reciprocal's largest value).
    let sign = world.controller.gain.map_or(1.0, |k| k.0.signum());
    let g_reach = 1.0 / sup_over_region(world, |t, x1, x2| 1.0 / reach(&(at(t, x1, x2) * sign)));
    // The smallest |λ_min(g_s)| over the region, as the largest of its reciprocal.
    let g_min = 1.0
        / sup_over_region(world, |t, x1, x2| {
            1.0 / symmetric_part_min_eig(&at(t, x1, x2)).abs()
        });
    let d = f_bar + cbar;
    let xi = if g_min > 0.0 {
        (d / (2.0 * k * g_min)).tanh()
    } else {
        1.0
    };
    let zone = SampledLoop {
        h,
        delay: sense.delay,
        k,
        rho: rc,
        reach: g_reach,
    };
    window(
        "zone (xi, k)",
        zone,
        (xi + sense.position / rc).min(1.0),
        out,
    );
    if let Some((h_max, room)) = rate_bound(rc, g_min, g_max, d)
        && h > h_max
    {
        out.push(Warning {
            rule: RATE,
            message: format!(
                "at dt = {h:.3e} s no gain keeps the zone: the worst change in one step \
                     ({:.3} m) does not fit in 0.9 r_c g_min/g_max = {:.3} m; use dt <= \
                     {h_max:.3e} s or a wider zone",
                h * d,
                room
            ),
        });
    }
}
