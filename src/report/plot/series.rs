//! Time-series figures: states in their band, clearance, barriers, effort.

use super::data::RunData;
use super::panel::{Band, Line, Note, Panel, stacked};
use super::style;
use super::{DrawResult, Figure};
use plotters::coord::Shift;
use plotters::prelude::*;

/// The paper's Fig. 2b: each coordinate inside `c ± r_c`.
pub struct States<'a>(pub &'a RunData);
/// Clearance per obstacle with its swept bound.
pub struct Clearance<'a>(pub &'a RunData);
/// `xi1`, `xi2` and the limit 1.
pub struct Barriers<'a>(pub &'a RunData);
/// Input and force norms with the force limit.
pub struct Effort<'a>(pub &'a RunData);

impl Figure for States<'_> {
    fn name(&self) -> &str {
        "states"
    }
    fn size(&self) -> (u32, u32) {
        (1100, 760)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let run = self.0;
        let rc = run.schedule.zone_radius;
        let panels: Vec<Panel> = [("x1", "c1"), ("x2", "c2")]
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
            .collect();
        stacked(root, run, &panels)
    }
}

impl Figure for Clearance<'_> {
    fn name(&self) -> &str {
        "clearance"
    }
    fn size(&self) -> (u32, u32) {
        (1100, 560)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let run = self.0;
        let t = &run.t;
        let span = (0.0, run.world.horizon.0.max(*t.last().unwrap_or(&0.0)));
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
        let panel = Panel {
            title: "certified clearance: body to each obstacle's true shape".into(),
            y_desc: "signed distance [m]".into(),
            bands: vec![],
            lines,
            notes,
            y_floor: Some(0.0),
        };
        stacked(root, run, &[panel])
    }
}

impl Figure for Barriers<'_> {
    fn name(&self) -> &str {
        "barriers"
    }
    fn size(&self) -> (u32, u32) {
        (1100, 560)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let run = self.0;
        let t = &run.t;
        let span = (0.0, run.world.horizon.0.max(*t.last().unwrap_or(&0.0)));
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
        let panel = Panel {
            title: "normalized confinement errors (barriers must stay below 1)".into(),
            y_desc: "xi [-]".into(),
            bands: vec![],
            lines,
            notes: vec![],
            y_floor: Some(0.0),
        };
        stacked(root, run, &[panel])
    }
}

fn norms(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x.hypot(*y)).collect()
}

impl Figure for Effort<'_> {
    fn name(&self) -> &str {
        "effort"
    }
    fn size(&self) -> (u32, u32) {
        (1100, 560)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let run = self.0;
        let t = &run.t;
        let span = (0.0, run.world.horizon.0.max(*t.last().unwrap_or(&0.0)));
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
        let panel = Panel {
            title: title.into(),
            y_desc: y_desc.into(),
            bands: vec![],
            lines,
            notes: vec![],
            y_floor: Some(0.0),
        };
        stacked(root, run, &[panel])
    }
}
