//! The scatter of minimum clearance against the most influential sampled parameter.

use super::super::geom::{finite_range, padded};
use super::super::style::{self, Entry, Key};
use super::super::{Backend, DrawResult};
use super::figures::{SIZE, verdict_color, verdict_entries, with_legend};
use super::{CampaignData, Episode};
use crate::stats::spearman;
use plotters::coord::Shift;
use plotters::prelude::*;

figure!(
    /// Minimum clearance against the most influential sampled parameter.
    Scatter(CampaignData), "clearance_scatter", SIZE, draw draw
);

impl Scatter<'_> {
    /// Each parameter's Spearman correlation with min clearance, and the largest in size.
    fn influence(&self) -> (Vec<Option<f64>>, Option<usize>) {
        let d = self.0;
        let rho: Vec<Option<f64>> = (d.parameters.iter())
            .map(|p| {
                let (x, y): (Vec<f64>, Vec<f64>) = (d.episodes.iter())
                    .filter_map(|e| Some((*e.params.get(p)?, e.clearance()?)))
                    .filter(|(x, _)| x.is_finite())
                    .unzip();
                spearman(&x, &y)
            })
            .collect();
        let mut best: Option<usize> = None;
        for (i, r) in rho.iter().enumerate() {
            if let Some(r) = r
                && best.is_none_or(|b| r.abs() > rho[b].unwrap_or(0.0).abs())
            {
                best = Some(i);
            }
        }
        (rho, best)
    }

    /// The title, the x-axis description and the parameter on x (`None`: episode index).
    fn labels(
        &self,
        rho: &[Option<f64>],
        best: Option<usize>,
    ) -> (String, String, Option<&String>) {
        let d = self.0;
        match best {
            Some(b) => {
                let p = &d.parameters[b];
                let r = rho[b].unwrap_or(0.0);
                let t = format!("min clearance vs {p}: largest |Spearman ρ| = {r:.2}");
                (t, format!("{p} (sampled value, world units)"), Some(p))
            }
            None => (
                "min clearance per episode (no parameter correlates: too few episodes or none varies)"
                    .to_string(),
                "episode index".to_string(),
                None,
            ),
        }
    }

    /// One point per episode with a finite x and a clearance, in episode order.
    fn points(&self, name: Option<&String>) -> Vec<(f64, f64, &Episode)> {
        (self.0.episodes.iter())
            .filter_map(|e| {
                let x = name.map_or(Some(e.row.episode as f64), |p| e.params.get(p).copied())?;
                Some((x, e.clearance()?, e)).filter(|p| p.0.is_finite())
            })
            .collect()
    }

    /// The legend: verdict markers, the contact line, each parameter's ρ, then the counts.
    fn legend(&self, rho: &[Option<f64>], shown: usize) -> Vec<Entry> {
        let d = self.0;
        let mut entries: Vec<Entry> = (verdict_entries(d).into_iter())
            .map(|e| match e.key {
                Key::Fill(c) => Entry::new(Key::Marker(c), e.label),
                _ => e,
            })
            .collect();
        if d.episodes.iter().any(|e| e.row.inadmissible) {
            entries.push(Entry::new(Key::Note, "hollow: sampled world inadmissible"));
        }
        let contact = Key::Line {
            color: style::LIMIT,
            width: 2,
            dashed: true,
        };
        entries.push(Entry::new(contact, "contact (clearance 0)"));
        entries.push(Entry::new(Key::Note, "Spearman ρ with min clearance:"));
        for (p, r) in d.parameters.iter().zip(rho) {
            let r = r.map_or("n/a".to_string(), |r| format!("{r:+.3}"));
            entries.push(Entry::new(Key::Note, format!("  {p}: {r}")));
        }
        entries.extend(d.entries(shown));
        entries
    }
}

/// Draws the points over the contact line, beside the legend.
fn draw<DB: Backend>(root: &DrawingArea<DB, Shift>, d: &CampaignData) -> DrawResult {
    let fig = Scatter(d);
    let (rho, best) = fig.influence();
    let (title, x_desc, name) = fig.labels(&rho, best);
    let pts = fig.points(name);
    let entries = fig.legend(&rho, pts.len());
    let area = with_legend(root, &entries)?;
    let x = padded(
        finite_range(pts.iter().map(|p| &p.0)).unwrap_or((0.0, 1.0)),
        0.05,
    );
    let (ylo, yhi) = finite_range(pts.iter().map(|p| &p.1)).unwrap_or((0.0, 1.0));
    let y = padded((ylo.min(0.0), yhi), 0.05);
    let mut chart = style::chart(&area, &title, 64).build_cartesian_2d(x.0..x.1, y.0..y.1)?;
    style::grid(
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc("minimum clearance [m]"),
        0.6,
    )
    .draw()?;
    let zero = [(x.0, 0.0), (x.1, 0.0)];
    chart.draw_series(DashedLineSeries::new(
        zero,
        7,
        5,
        style::LIMIT.stroke_width(2),
    ))?;
    for &(px, py, e) in &pts {
        let c = verdict_color(e.row.verdict);
        let s = if e.row.inadmissible {
            c.stroke_width(2)
        } else {
            c.filled()
        };
        chart.draw_series([Circle::new((px, py), 4, s)])?;
    }
    Ok(())
}
