//! The printed tables of `vcz stress`, `vcz merge` and `vcz falsify`.

use super::campaign::Report;
use super::falsify;
use super::stats::Stats;

fn num(x: Option<f64>) -> String {
    x.map_or("-".into(), |v| format!("{v:.4}"))
}

impl Stats {
    /// The printed table.
    pub fn to_table(&self) -> String {
        let rate = |r: &super::stats::Rate| {
            let interval = r.wilson95.map_or("-".into(), |[a, b]| {
                format!("[{:.1}%, {:.1}%]", 100.0 * a, 100.0 * b)
            });
            format!(
                "{}/{} = {} (Wilson 95% {interval})",
                r.count,
                r.of,
                r.rate.map_or("-".into(), |x| format!("{:.1}%", 100.0 * x))
            )
        };
        let (o, c) = (&self.outcomes, &self.counts);
        let mut out = format!(
            "  episodes          {}\n  success           {} of admissible episodes\n                    {} of all episodes\n",
            self.episodes,
            rate(&self.admissible_success),
            rate(&self.success),
        );
        out += &format!(
            "  outcomes          certified {}  certified-void {}  inadmissible {}  violated {}  inconclusive {}  error {}\n",
            o.certified, o.certified_void, o.inadmissible, o.violated, o.inconclusive, o.error
        );
        out += &format!(
            "  verdicts          certified {}  violated {}  inconclusive {}  (geometry alone)\n  \
             flags             guarantee void {}  collided {}  missed deadline {}  confinement lost {}\n                    \
             qp failed {}  slack used {}  saturated {}  inadmissible {}  errors {}\n",
            c.verdict_certified,
            c.violated,
            c.inconclusive,
            c.guarantee_void,
            c.collided,
            c.missed_deadline,
            c.confinement_lost,
            c.qp_failed,
            c.slack_used,
            c.saturated,
            c.inadmissible,
            c.errors
        );
        let q = &self.min_clearance;
        out += &format!(
            "  min clearance     min {}  p1 {}  p5 {}  p50 {}\n  max xi1 / xi2     {} (episode {}) / {} (episode {})\n",
            num(q.min),
            num(q.p1),
            num(q.p5),
            num(q.p50),
            num(self.max_xi1.value),
            self.max_xi1.episode.map_or("-".into(), |e| e.to_string()),
            num(self.max_xi2.value),
            self.max_xi2.episode.map_or("-".into(), |e| e.to_string()),
        );
        out += "  worst episodes\n";
        for w in &self.worst {
            out += &format!(
                "    #{:<6} {:<14} clearance {:>9}  xi1 {:.3}  xi2 {:.3}{}{}\n      {}\n",
                w.episode,
                w.outcome.as_str(),
                num(w.min_clearance),
                w.max_xi1,
                w.max_xi2,
                if w.confinement_lost {
                    "  confinement lost"
                } else {
                    ""
                },
                if w.inadmissible {
                    "  (inadmissible world)"
                } else {
                    ""
                },
                w.command
            );
        }
        out
    }
}

impl Report {
    /// The printed table.
    pub fn to_table(&self) -> String {
        let c = &self.campaign;
        let mut s = format!(
            "campaign {} on world {} (seed {}, {} runs{}{}{})\n  parameters        {}\n",
            c.name,
            c.world,
            c.seed,
            c.runs,
            c.controller
                .as_ref()
                .map_or(String::new(), |n| format!(", controller {n}")),
            self.shard
                .as_ref()
                .map_or(String::new(), |k| format!(", shard {k}")),
            if self.interrupted {
                ", INTERRUPTED"
            } else {
                ""
            },
            if c.parameters.is_empty() {
                "(none: seeds only)".to_string()
            } else {
                c.parameters.join(", ")
            },
        );
        s += &format!(
            "  finished          {} of {}\n",
            self.finished, self.planned
        );
        s + &self.stats.to_table()
    }
}

impl falsify::Report {
    /// The printed comparison.
    pub fn to_table(&self) -> String {
        let c = &self.campaign;
        let mut s = format!(
            "falsify campaign {} on world {} (seed {}, budget {} per method; CEM population {}, elite {})\n",
            c.name, c.world, c.seed, self.budget, self.population, self.elite
        );
        s += "  method  evals  failures  worst: verdict     clearance      xi1     xi2\n";
        for m in [&self.random, &self.cem] {
            let w = m.worst.as_ref();
            s += &format!(
                "  {:<6} {:>6} {:>9}  {:<16} {:>10} {:>8} {:>7}\n",
                m.method,
                m.evaluations,
                m.failures,
                w.map_or("-".into(), |w| w.verdict.clone()),
                w.and_then(|w| w.min_clearance)
                    .map_or("-".into(), |x| format!("{x:.4}")),
                w.map_or("-".into(), |w| format!("{:.3}", w.max_xi1)),
                w.map_or("-".into(), |w| format!("{:.3}", w.max_xi2)),
            );
        }
        s += &match self.worse.as_str() {
            "tie" => "  both methods found equally bad worst cases\n".to_string(),
            m => format!("  {m} found the worse case\n"),
        };
        for m in [&self.cem, &self.random] {
            if let Some(w) = &m.worst {
                s += &format!("  replay the worst ({}): {}\n", m.method, w.command);
            }
        }
        s
    }
}
