//! The histogram and success-rate figures of a campaign, and what every campaign figure
//! shares: verdict colors, the legend column, count labels.

use super::super::geom::{finite_range, nice_step, padded};
use super::super::style::{self, Entry, Key};
use super::super::{Backend, DrawResult};
use super::{CampaignData, Row};
use crate::certify::Verdict;
use crate::stats::wilson;
use plotters::coord::Shift;
use plotters::coord::ranged1d::SegmentValue;
use plotters::prelude::*;

pub(super) const LEGEND_W: u32 = 340;
pub(super) const SIZE: (u32, u32) = (1100, 560);
/// The verdicts with a clearance, with their colors (shared by every campaign figure).
const VERDICTS: [(Verdict, RGBColor); 3] = [
    (Verdict::Certified, style::TARGET),
    (Verdict::Inconclusive, RGBColor(235, 150, 20)),
    (Verdict::Violated, style::LIMIT),
];

/// An outcome counted in the success-rate figure: label, color, test.
type Kind = (&'static str, RGBColor, fn(&Row) -> bool);

pub(super) fn verdict_color(v: Option<Verdict>) -> RGBColor {
    VERDICTS
        .iter()
        .find(|c| Some(c.0) == v)
        .map_or(style::DEBRIS, |c| c.1)
}

/// A count axis label: whole numbers only.
fn whole(v: f64) -> String {
    if (v - v.round()).abs() < 1e-9 {
        format!("{v:.0}")
    } else {
        String::new()
    }
}

/// Splits off the legend column, fills white, and returns the plotting side.
pub(super) fn with_legend<DB: Backend>(
    root: &DrawingArea<DB, Shift>,
    entries: &[Entry],
) -> Result<DrawingArea<DB, Shift>, DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let (left, right) = root.split_horizontally(root.dim_in_pixel().0 - LEGEND_W);
    style::legend(&right, entries)?;
    Ok(left)
}

pub(super) fn verdict_entries(d: &CampaignData) -> Vec<Entry> {
    let count = |v: Verdict| {
        d.episodes
            .iter()
            .filter(|e| e.row.verdict == Some(v))
            .count()
    };
    VERDICTS
        .iter()
        .map(|&(v, c)| Entry::new(Key::Fill(c), format!("{v}: {}", count(v))))
        .collect()
}

/// A rate shown in the success-rate figure: name, successes, episodes.
type Rate = (&'static str, u64, usize);

/// The success-rate legend: the certified fraction and its Wilson interval for each rate.
fn rate_entries(d: &CampaignData, rates: &[Rate]) -> Vec<Entry> {
    let mut entries = vec![Entry::new(Key::Fill(style::TARGET), "certified fraction")];
    let bar = Key::Line {
        color: BLACK,
        width: 2,
        dashed: false,
    };
    entries.push(Entry::new(bar, "Wilson 95% interval"));
    for &(name, k, n) in rates {
        if let Some((p, a, b)) = wilson(k, n as u64) {
            let pc = |x: f64| format!("{:.1}%", 100.0 * x);
            let row = format!("{name}: {k}/{n} = {}", pc(p));
            entries.push(Entry::new(Key::Note, row));
            let ci = format!("    Wilson 95% [{}, {}]", pc(a), pc(b));
            entries.push(Entry::new(Key::Note, ci));
        }
    }
    entries.extend(d.notes.iter().map(|n| Entry::new(Key::Note, n)));
    entries
}

/// The left panel: one bar per rate with its Wilson 95% interval.
fn rate_panel<DB: Backend>(left: &DrawingArea<DB, Shift>, rates: &[Rate]) -> DrawResult {
    let names = ["all", "admissible"];
    let mut chart = style::chart(left, "success rate", 64)
        .build_cartesian_2d((0u32..1).into_segmented(), 0.0..1.05)?;
    style::grid(
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_desc("episodes")
            .y_desc("certified fraction [-]")
            .x_label_formatter(&|v| match v {
                SegmentValue::CenterOf(i) => names.get(*i as usize).unwrap_or(&"").to_string(),
                _ => String::new(),
            }),
        0.6,
    )
    .draw()?;
    for (i, &(_, k, n)) in rates.iter().enumerate() {
        let Some((p, a, b)) = wilson(k, n as u64) else {
            continue;
        };
        let i = i as u32;
        let r = [
            (SegmentValue::Exact(i), 0.0),
            (SegmentValue::Exact(i + 1), p),
        ];
        let mut rect = Rectangle::new(r, style::TARGET.mix(0.6).filled());
        rect.set_margin(0, 0, 18, 18);
        chart.draw_series([rect])?;
        let s = BLACK.stroke_width(2);
        let x = SegmentValue::CenterOf(i);
        chart.draw_series([PathElement::new(vec![(x.clone(), a), (x.clone(), b)], s)])?;
        for y in [a, b] {
            let cap = PathElement::new(vec![(-10, 0), (10, 0)], s);
            chart.draw_series([EmptyElement::at((x.clone(), y)) + cap])?;
        }
    }
    Ok(())
}

/// The right panel: how many episodes count in each outcome (an episode can count in several).
fn outcome_panel<DB: Backend>(right: &DrawingArea<DB, Shift>, rows: &[&Row]) -> DrawResult {
    let kinds: [Kind; 11] = [
        ("certified, guarantee void", style::SECOND, |r| {
            r.outcome() == crate::report::episode::Outcome::CertifiedVoid
        }),
        ("violated", VERDICTS[2].1, |r| {
            r.verdict == Some(Verdict::Violated)
        }),
        ("inconclusive", VERDICTS[1].1, |r| {
            r.verdict == Some(Verdict::Inconclusive)
        }),
        ("could not run", style::DEBRIS, |r| r.verdict.is_none()),
        ("collided", style::LIMIT, |r| r.collided),
        ("missed deadline", style::ZONE, |r| !r.reached),
        ("confinement lost", style::ZONE, |r| r.confinement_lost),
        ("QP failed", style::SECOND, |r| r.qp_failed),
        ("reach slack used", style::SECOND, |r| r.slack),
        ("force saturated", style::SECOND, |r| r.saturated),
        ("inadmissible world", style::DEBRIS, |r| r.inadmissible),
    ];
    let counts: Vec<usize> = kinds
        .iter()
        .map(|k| rows.iter().filter(|r| k.2(r)).count())
        .collect();
    let top = counts.iter().copied().max().unwrap_or(0).max(1) as f64 * 1.15;
    let n = kinds.len() as u32;
    let caption = "outcomes (an episode can count in several)";
    let mut chart = style::chart(right, caption, 150)
        .build_cartesian_2d(0.0..top, (0..n - 1).into_segmented())?;
    style::grid(
        chart
            .configure_mesh()
            .disable_y_mesh()
            .x_desc("episodes")
            .x_label_formatter(&|v| whole(*v))
            .y_label_formatter(&|v| match v {
                SegmentValue::CenterOf(i) => (n - 1)
                    .checked_sub(*i)
                    .map_or(String::new(), |k| kinds[k as usize].0.to_string()),
                _ => String::new(),
            }),
        0.6,
    )
    .draw()?;
    for (k, (&c, kind)) in counts.iter().zip(&kinds).enumerate() {
        let j = n - 1 - k as u32;
        let r = [
            (0.0, SegmentValue::Exact(j)),
            (c as f64, SegmentValue::Exact(j + 1)),
        ];
        let mut rect = Rectangle::new(r, kind.1.mix(0.6).filled());
        rect.set_margin(5, 5, 0, 0);
        chart.draw_series([rect])?;
        let label = Text::new(c.to_string(), (6, -7), style::font(13.0));
        chart.draw_series([EmptyElement::at((c as f64, SegmentValue::CenterOf(j))) + label])?;
    }
    Ok(())
}

figure!(
    /// Minimum clearance over episodes, stacked by verdict.
    Histogram(CampaignData), "clearance_histogram", SIZE, draw histogram
);
figure!(
    /// The certified fraction with its Wilson interval, and the outcome counts.
    SuccessRate(CampaignData), "success_rate", SIZE, draw success_rate
);

/// Clearance bins of width `w` from `start`: episodes per bin and verdict, and the tallest bin.
struct Bins {
    w: f64,
    start: f64,
    counts: Vec<[usize; 3]>,
    top: usize,
}

impl Bins {
    fn of(shown: &[(f64, Option<Verdict>)]) -> Bins {
        let (lo, hi) = finite_range(shown.iter().map(|s| &s.0)).unwrap_or((0.0, 1.0));
        let bins = ((shown.len() as f64).sqrt().ceil()).clamp(5.0, 40.0);
        let w = nice_step((hi - lo).max(1e-3), bins);
        let start = (lo / w).floor() * w;
        let nb = ((hi - start) / w).floor() as usize + 1;
        let mut counts = vec![[0usize; 3]; nb];
        for &(c, v) in shown {
            let b = (((c - start) / w).floor() as usize).min(nb - 1);
            if let Some(k) = VERDICTS.iter().position(|x| Some(x.0) == v) {
                counts[b][k] += 1;
            }
        }
        let top = counts
            .iter()
            .map(|c| c.iter().sum::<usize>())
            .max()
            .unwrap_or(0);
        Bins {
            w,
            start,
            counts,
            top,
        }
    }
}

fn histogram<DB: Backend>(root: &DrawingArea<DB, Shift>, d: &CampaignData) -> DrawResult {
    let shown: Vec<(f64, Option<Verdict>)> = (d.episodes.iter())
        .filter_map(|e| Some((e.clearance()?, e.row.verdict)))
        .collect();
    let Bins {
        w,
        start,
        counts,
        top,
    } = Bins::of(&shown);
    let nb = counts.len();
    let mut entries = verdict_entries(d);
    let contact = Key::Line {
        color: style::LIMIT,
        width: 2,
        dashed: true,
    };
    entries.push(Entry::new(contact, "contact (clearance 0)"));
    entries.push(Entry::new(Key::Note, format!("bin width {w} m")));
    entries.extend(d.entries(shown.len()));
    let area = with_legend(root, &entries)?;
    let x_range = padded((start.min(0.0), start + nb as f64 * w), 0.03);
    let caption = "minimum clearance per episode, by verdict";
    let mut chart = style::chart(&area, caption, 64)
        .build_cartesian_2d(x_range.0..x_range.1, 0.0..(top.max(1) as f64 * 1.1))?;
    style::grid(
        chart
            .configure_mesh()
            .x_desc("minimum clearance over the episode [m]")
            .y_desc("episodes")
            .y_label_formatter(&|v| whole(*v)),
        0.6,
    )
    .draw()?;
    for (b, c) in counts.iter().enumerate() {
        let (x0, mut y) = (start + b as f64 * w, 0.0);
        for (k, &n) in c.iter().enumerate().filter(|(_, n)| **n > 0) {
            let r = [(x0, y), (x0 + w, y + n as f64)];
            chart.draw_series([Rectangle::new(r, VERDICTS[k].1.mix(0.6).filled())])?;
            chart.draw_series([Rectangle::new(r, VERDICTS[k].1.stroke_width(1))])?;
            y += n as f64;
        }
    }
    let line = [(0.0, 0.0), (0.0, top.max(1) as f64 * 1.1)];
    chart.draw_series(DashedLineSeries::new(
        line,
        7,
        5,
        style::LIMIT.stroke_width(2),
    ))?;
    Ok(())
}

fn success_rate<DB: Backend>(root: &DrawingArea<DB, Shift>, d: &CampaignData) -> DrawResult {
    let rows: Vec<&Row> = d.episodes.iter().map(|e| &e.row).collect();
    let adm: Vec<&Row> = rows.iter().copied().filter(|r| !r.inadmissible).collect();
    let ok = |v: &[&Row]| v.iter().filter(|r| r.success()).count() as u64;
    let rates = [
        ("all", ok(&rows), rows.len()),
        ("admissible", ok(&adm), adm.len()),
    ];
    let entries = rate_entries(d, &rates);
    let area = with_legend(root, &entries)?;
    let (left, right) = area.split_horizontally(260);
    rate_panel(&left, &rates)?;
    outcome_panel(&right, &rows)
}
