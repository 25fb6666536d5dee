//! Time-series figures: states in their band, clearance, barriers, effort.

use super::data::RunData;
use super::panel::{Band, Line, Note, Panel};
use super::style;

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

/// The time axis drawn: the horizon, or longer if the run went past it.
fn span(run: &RunData) -> (f64, f64) {
    (0.0, run.world.horizon.0.max(*run.t.last().unwrap_or(&0.0)))
}

fn states(run: &RunData) -> Vec<Panel> {
    let rc = run.schedule.zone_radius;
    [("x1", "c1"), ("x2", "c2")]
        .iter()
        .map(|&(x, c)| {
            let xs = run.col(x);
            let cs = run.col(c);
            let lo: Vec<f64> = cs.iter().map(|v| v - rc).collect();
            let hi: Vec<f64> = cs.iter().map(|v| v + rc).collect();
            Panel {
                title: format!("{x}(t) inside the zone band {c}(t) ± r_c (r_c = {rc})"),
                y_desc: format!("{x} [m]"),
                bands: vec![Band::between(&run.t, &lo, &hi, style::ZONE, "band c ± r_c")],
                lines: vec![
                    Line::of(&run.t, &cs, style::ZONE, 1, true, "zone center c(t)"),
                    Line::of(&run.t, &xs, style::BODY, 2, false, "body x(t)"),
                ],
                notes: vec![],
                y_floor: None,
            }
        })
        .collect()
}

fn clearance(run: &RunData) -> Vec<Panel> {
    let t = &run.t;
    let span = span(run);
    let mut lines = vec![Line::level(0.0, span, style::LIMIT, "contact (distance 0)")];
    let mut notes = Vec::new();
    for (j, o) in run.obstacles.iter().enumerate() {
        let color = style::obstacle_color(j);
        if let Some(d) = run.table.col(&format!("d{j}")) {
            let label = format!("{}: clearance d{j}", o.label);
            lines.push(Line::of(t, d, color, 2, false, &label));
            let min = d
                .iter()
                .enumerate()
                .filter(|(_, v)| v.is_finite())
                .min_by(|a, b| a.1.total_cmp(b.1));
            if let Some((i, &v)) = min {
                notes.push(Note {
                    at: (t[i], v),
                    text: format!("min {v:.3} at t = {:.2}", t[i]),
                    color,
                });
            }
        }
        // The swept bound is drawn over the clearance: it hugs it when steps are short.
        if let Some(s) = run.table.col(&format!("s{j}")) {
            let label = format!("{}: swept lower bound s{j}", o.label);
            lines.push(Line::of(t, s, style::darker(color), 1, true, &label));
        }
    }
    vec![Panel::from_zero(
        "certified clearance: body to each obstacle's true shape",
        "signed distance [m]",
        lines,
        notes,
    )]
}

fn barriers(run: &RunData) -> Vec<Panel> {
    let t = &run.t;
    let span = span(run);
    let mut lines = vec![Line::level(
        1.0,
        span,
        style::LIMIT,
        "limit xi = 1 (confinement lost)",
    )];
    lines.push(Line::of(
        t,
        &run.col("xi"),
        style::BODY,
        2,
        false,
        "xi1 = |x - c| / r_c",
    ));
    if let Some(xi2) = run.table.col("xi2")
        && xi2.iter().any(|v| v.is_finite() && *v != 0.0)
    {
        lines.push(Line::of(
            t,
            xi2,
            style::SECOND,
            2,
            false,
            "xi2 = |v - v_d| / rho(t)",
        ));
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
    let t = &run.t;
    let span = span(run);
    let u = norms(&run.col("u1"), &run.col("u2"));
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
    let mut lines = vec![Line::of(t, &u, style::BODY, 2, false, u_label)];
    if run.table.col("f1").is_some() {
        let f = norms(&run.col("f1"), &run.col("f2"));
        if f.iter().any(|v| v.is_finite() && *v != 0.0) {
            lines.push(Line::of(t, &f, style::SECOND, 1, false, f_label));
        }
    }
    if let Some(m) = run.force_limit() {
        lines.push(Line::level(
            m,
            span,
            style::LIMIT,
            &format!("force limit {m} N"),
        ));
    }
    vec![Panel::from_zero(title, y_desc, lines, vec![])]
}
