//! Time-series figures of every body: states in their band, clearance, barriers, effort.
//!
//! Each figure draws one set of curves per body in the body's [`style::look`]; with one
//! body that is the paper's Fig. 2b and its companions. With several, the legend names the
//! first [`LEGEND_BODIES`] bodies (their curves' kinds told once), and each series is thinned
//! to its share of the points ([`panel::buckets`]).

use super::panel::{self, Band, Line, Note, Panel};
use super::run::RunData;
use super::style;
use plotters::style::RGBColor;

figure!(
    /// The paper's Fig. 2b: each coordinate inside `c ± r_c`.
    States(RunData), "states", (1100, 760), panels states
);
figure!(
    /// Clearance per obstacle with its swept bound.
    Clearance(RunData), "clearance", (1100, 560), panels clearance
);
figure!(
    /// `xi1`, `xi2` and the limit 1.
    Barriers(RunData), "barriers", (1100, 560), panels barriers
);
figure!(
    /// Input and force norms with the force limit.
    Effort(RunData), "effort", (1100, 560), panels effort
);

/// Bodies of a many-body run named in a time-series legend.
const LEGEND_BODIES: usize = 12;

/// The time axis drawn: the horizon, or longer if the run went past it.
fn span(run: &RunData) -> (f64, f64) {
    (0.0, run.horizon.max(*run.t.last().unwrap_or(&0.0)))
}

/// How a run's curves are drawn: thinning, stroke width and legend labels by body.
struct Pens<'a> {
    run: &'a RunData,
    n: usize,
    buckets: usize,
    width: u32,
}

impl<'a> Pens<'a> {
    fn of(run: &'a RunData) -> Pens<'a> {
        let n = run.bodies.len();
        Pens {
            run,
            n,
            buckets: panel::buckets(n),
            width: if n == 1 { 2 } else { 1 },
        }
    }

    /// The label of body `i`'s curve that names it: alone, `what`; among several, `body L`
    /// for the first bodies, none for the rest (the legend stays short).
    fn name(&self, i: usize, what: &str) -> String {
        match self.n {
            1 => what.to_string(),
            _ if i < LEGEND_BODIES => format!("body {}", self.run.bodies[i].label),
            n if i == LEGEND_BODIES => format!("... and {} more bodies", n - i),
            _ => String::new(),
        }
    }

    /// The label of a kind of curve, told once: alone, `what`; among several, `many` on the
    /// first body's curve.
    fn kind(&self, i: usize, what: &str, many: &str) -> String {
        match (self.n, i) {
            (1, _) => what.to_string(),
            (_, 0) => many.to_string(),
            _ => String::new(),
        }
    }

    /// Body `i`'s second colour (`xi2`, the applied force).
    fn second(&self, i: usize) -> RGBColor {
        match self.n {
            1 => style::SECOND,
            _ => style::darker(style::look(self.n, i).body),
        }
    }

    fn line(&self, y: &[f64], color: RGBColor, dashed: bool, label: &str) -> Line {
        let w = if dashed { 1 } else { self.width };
        Line::of(self.buckets, &self.run.t, y, color, w, dashed, label)
    }
}

fn states(run: &RunData) -> Vec<Panel> {
    let p = Pens::of(run);
    [("x1", "c1"), ("x2", "c2")]
        .iter()
        .map(|&(x, c)| {
            let (mut bands, mut lines) = (Vec::new(), Vec::new());
            for (i, b) in run.bodies.iter().enumerate() {
                let look = style::look(p.n, i);
                let rc = b.schedule.zone_radius;
                let (xs, cs) = (run.col(i, x), run.col(i, c));
                let lo: Vec<f64> = cs.iter().map(|v| v - rc).collect();
                let hi: Vec<f64> = cs.iter().map(|v| v + rc).collect();
                let band = p.kind(i, "band c ± r_c", "each body's band c ± r_c");
                bands.push(Band::between(
                    p.buckets,
                    (&run.t, &lo, &hi),
                    look.zone,
                    &band,
                ));
                let centre = p.kind(i, "zone center c(t)", "zone centers c(t), dashed");
                lines.push(p.line(&cs, look.zone, true, &centre));
                lines.push(p.line(&xs, look.body, false, &p.name(i, "body x(t)")));
            }
            let title = match p.n {
                1 => format!(
                    "{x}(t) inside the zone band {c}(t) ± r_c (r_c = {})",
                    run.bodies[0].schedule.zone_radius
                ),
                n => format!("{x}(t) of each of {n} bodies inside its zone band {c}(t) ± r_c"),
            };
            Panel {
                title,
                y_desc: format!("{x} [m]"),
                bands,
                lines,
                notes: vec![],
                y_floor: None,
            }
        })
        .collect()
}

/// The lowest finite sample of `d`, as a note in `color`.
fn minimum(t: &[f64], d: &[f64], color: RGBColor) -> Option<(f64, Note)> {
    let (i, &v) = d
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_finite())
        .min_by(|a, b| a.1.total_cmp(b.1))?;
    let text = format!("min {v:.3} at t = {:.2}", t[i]);
    Some((
        v,
        Note {
            at: (t[i], v),
            text,
            color,
        },
    ))
}

fn clearance(run: &RunData) -> Vec<Panel> {
    let p = Pens::of(run);
    let t = &run.t;
    let mut lines = vec![Line::level(
        0.0,
        span(run),
        style::LIMIT,
        "contact (distance 0)",
    )];
    let mut notes = Vec::new();
    for (i, b) in run.bodies.iter().enumerate() {
        for (j, o) in run.obstacles.iter().enumerate() {
            let color = match p.n {
                1 => style::obstacle_color(j),
                n => style::look(n, i).body,
            };
            if let Some(d) = b.col(&run.table, &format!("d{j}")) {
                let what = format!("{}: clearance d{j}", o.label);
                let label = match j {
                    0 => p.name(i, &what),
                    _ if p.n == 1 => what,
                    _ => String::new(),
                };
                lines.push(p.line(d, color, false, &label));
                notes.extend(minimum(t, d, color));
            }
            // The swept bound is drawn over the clearance: it hugs it when steps are short.
            if let Some(s) = b.col(&run.table, &format!("s{j}")) {
                let what = format!("{}: swept lower bound s{j}", o.label);
                let label = p.kind(i + j, &what, "swept lower bounds s, dashed");
                lines.push(p.line(s, style::darker(color), true, &label));
            }
        }
    }
    // Several bodies: only the closest approach is marked.
    if p.n > 1
        && let Some(worst) = notes.iter().min_by(|a, b| a.0.total_cmp(&b.0))
    {
        notes = vec![worst.clone()];
    }
    let title = match p.n {
        1 => "certified clearance: body to each obstacle's true shape",
        _ => "certified clearance: each body to each obstacle's true shape",
    };
    let notes = notes.into_iter().map(|(_, n)| n).collect();
    vec![Panel::from_zero(title, "signed distance [m]", lines, notes)]
}

fn barriers(run: &RunData) -> Vec<Panel> {
    let p = Pens::of(run);
    let limit = Line::level(
        1.0,
        span(run),
        style::LIMIT,
        "limit xi = 1 (confinement lost)",
    );
    let mut lines = vec![limit];
    for i in 0..p.n {
        let look = style::look(p.n, i);
        let xi1 = p.name(i, "xi1 = |x - c| / r_c");
        lines.push(p.line(&run.col(i, "xi"), look.body, false, &xi1));
        if let Some(xi2) = run.bodies[i].col(&run.table, "xi2")
            && xi2.iter().any(|v| v.is_finite() && *v != 0.0)
        {
            let label = p.kind(
                i,
                "xi2 = |v - v_d| / rho(t)",
                "xi2 = |v - v_d| / rho(t), darker",
            );
            lines.push(Line::of(
                p.buckets,
                &run.t,
                xi2,
                p.second(i),
                p.width,
                false,
                &label,
            ));
        }
    }
    vec![Panel::from_zero(
        "normalized confinement errors (barriers must stay below 1)",
        "xi [-]",
        lines,
        vec![],
    )]
}

fn norms(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x.hypot(*y)).collect()
}

fn effort(run: &RunData) -> Vec<Panel> {
    let p = Pens::of(run);
    let (title, y_desc, u_label, f_label) = if run.is_rigid() {
        (
            "control effort: commanded and applied force",
            "force norm [N]",
            "|F| commanded",
            "|B F| applied (after the limit)",
        )
    } else {
        (
            "control effort: input and its effect",
            "norm [input units]",
            "|u| input",
            "|g u| applied",
        )
    };
    let mut lines = Vec::new();
    let mut limits: Vec<f64> = Vec::new();
    for (i, b) in run.bodies.iter().enumerate() {
        let u = norms(&run.col(i, "u1"), &run.col(i, "u2"));
        let look = style::look(p.n, i);
        lines.push(p.line(&u, look.body, false, &p.name(i, u_label)));
        if b.col(&run.table, "f1").is_some() {
            let f = norms(&run.col(i, "f1"), &run.col(i, "f2"));
            if f.iter().any(|v| v.is_finite() && *v != 0.0) {
                let label = p.kind(i, f_label, &format!("{f_label}, darker"));
                lines.push(Line::of(
                    p.buckets,
                    &run.t,
                    &f,
                    p.second(i),
                    1,
                    false,
                    &label,
                ));
            }
        }
        limits.extend(b.force_limit().filter(|m| !limits.contains(m)));
    }
    for m in limits {
        let label = format!("force limit {m} N");
        lines.push(Line::level(m, span(run), style::LIMIT, &label));
    }
    vec![Panel::from_zero(title, y_desc, lines, vec![])]
}
