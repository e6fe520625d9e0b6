//! Figures of the day: latency statistics with bootstrap intervals per policy and (N, M),
//! the JSON document, a table and an SVG plot.

use crate::sim::{Outcome, Policy};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// Bootstrap resamples per interval.
pub(crate) const BOOTSTRAP: usize = 1000;

/// The nearest-rank quantile `q` of sorted values (NaN when empty).
pub(crate) fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = (q * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// 95 % percentile-bootstrap intervals of the latency's mean, median and 90th percentile.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Intervals {
    pub mean_latency_s: [f64; 2],
    pub median_latency_s: [f64; 2],
    pub p90_latency_s: [f64; 2],
}

/// Bootstrap intervals (deterministic: the resamples are drawn with `seed`).
pub(crate) fn bootstrap(latencies: &[f64], seed: u64) -> Intervals {
    let nan = [f64::NAN; 2];
    if latencies.is_empty() {
        return Intervals { mean_latency_s: nan, median_latency_s: nan, p90_latency_s: nan };
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = latencies.len();
    let (mut means, mut medians, mut p90s) = (Vec::new(), Vec::new(), Vec::new());
    let mut sample = vec![0.0; n];
    for _ in 0..BOOTSTRAP {
        for x in sample.iter_mut() {
            *x = latencies[rng.random_range(0..n)];
        }
        sample.sort_by(f64::total_cmp);
        means.push(mean(&sample));
        medians.push(quantile(&sample, 0.5));
        p90s.push(quantile(&sample, 0.9));
    }
    let interval = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        [quantile(&v, 0.025), quantile(&v, 0.975)]
    };
    Intervals { mean_latency_s: interval(means), median_latency_s: interval(medians), p90_latency_s: interval(p90s) }
}

/// One policy's figures on one (scenario, N, M).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PolicySummary {
    pub arrivals: usize,
    pub mean_latency_s: f64,
    pub median_latency_s: f64,
    pub p90_latency_s: f64,
    /// Share of arrivals with a robot already in the zone.
    pub served_at_once: f64,
    pub mean_lead_s: f64,
    pub robot_m_per_person_hour: f64,
    pub ci95: Intervals,
    /// Arrivals no robot reached before the person walked on (latency counted until then).
    pub unserved: usize,
    /// Arrivals still open when the day ended (not scored).
    pub open_at_end: usize,
}

impl PolicySummary {
    pub fn of(outcome: &Outcome, seed: u64) -> Self {
        let mut latencies: Vec<f64> = outcome.arrivals.iter().map(|a| a.latency_s).collect();
        latencies.sort_by(f64::total_cmp);
        let leads: Vec<f64> = outcome.arrivals.iter().map(|a| a.lead_s).collect();
        let n = latencies.len();
        Self {
            arrivals: n,
            mean_latency_s: mean(&latencies),
            median_latency_s: quantile(&latencies, 0.5),
            p90_latency_s: quantile(&latencies, 0.9),
            served_at_once: if n == 0 {
                f64::NAN
            } else {
                latencies.iter().filter(|&&l| l == 0.0).count() as f64 / n as f64
            },
            mean_lead_s: mean(&leads),
            robot_m_per_person_hour: if outcome.person_hours > 0.0 {
                outcome.robot_m / outcome.person_hours
            } else {
                f64::NAN
            },
            ci95: bootstrap(&latencies, seed),
            unserved: outcome.arrivals.iter().filter(|a| !a.served).count(),
            open_at_end: outcome.open_at_end,
        }
    }
}

/// Several days' outcomes of one policy as one (arrivals pooled, metres and hours summed).
pub fn pool<'a>(outcomes: impl IntoIterator<Item = &'a Outcome>) -> Outcome {
    let mut all = Outcome { arrivals: Vec::new(), open_at_end: 0, robot_m: 0.0, person_hours: 0.0 };
    for o in outcomes {
        all.arrivals.extend_from_slice(&o.arrivals);
        all.open_at_end += o.open_at_end;
        all.robot_m += o.robot_m;
        all.person_hours += o.person_hours;
    }
    all
}

/// One (scenario, N, M): every policy's figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Run {
    pub scenario: String,
    pub people: usize,
    pub robots: usize,
    /// Each person's mean walking speed that day, m/s (person order; empty for pooled runs,
    /// whose people differ per scenario).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub walking_speeds_mps: Vec<f64>,
    pub policies: BTreeMap<&'static str, PolicySummary>,
}

impl Run {
    pub fn new(scenario: &str, people: usize, robots: usize, outcomes: &BTreeMap<Policy, Outcome>, seed: u64) -> Self {
        Self {
            scenario: scenario.to_owned(),
            people,
            robots,
            walking_speeds_mps: Vec::new(),
            policies: outcomes.iter().map(|(p, o)| (p.name(), PolicySummary::of(o, seed))).collect(),
        }
    }

    pub fn mean(&self, policy: Policy) -> f64 {
        self.policies.get(policy.name()).map_or(f64::NAN, |s| s.mean_latency_s)
    }
}

/// The whole document (`foresight day --json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DayReport {
    pub hours: f64,
    pub robot_speed_mps: f64,
    /// The range people's mean walking speeds are drawn from, m/s.
    pub walking_speed_mps: (f64, f64),
    pub seed: u64,
    /// Per scenario.
    pub runs: Vec<Run>,
    /// Per (N, M), every scenario's arrivals pooled (`scenario`: "all").
    pub pooled: Vec<Run>,
}

/// The issue's targets on one pooled run, each with whether it holds.
pub fn targets(run: &Run) -> Vec<(String, bool)> {
    let mut out = Vec::new();
    let m = |p| run.mean(p);
    for coordinated in [Policy::Paper, Policy::Filter] {
        for base in [Policy::Static, Policy::Reactive] {
            let (c, b) = (m(coordinated), m(base));
            out.push((format!("{} {:.1} s <= 50% of {} {:.1} s", coordinated.name(), c, base.name(), b), c <= 0.5 * b));
        }
        if run.robots >= 3 && run.people >= 5 {
            let (c, b) = (m(coordinated), m(Policy::Independent));
            out.push((format!("{} {:.1} s <= 80% of independent {:.1} s", coordinated.name(), c, b), c <= 0.8 * b));
        }
    }
    let (f, o) = (m(Policy::Filter), m(Policy::Oracle));
    out.push((format!("filter {f:.1} s <= 1.5 x oracle {o:.1} s"), f <= 1.5 * o));
    // The latency objective's (issue targets of docs/method.md §5b): better than following
    // people by a margin that depends on whether robots are scarce, near the clairvoyant.
    let (l, r, c) = (m(Policy::Latency), m(Policy::Reactive), m(Policy::Clairvoyant));
    let share = if run.robots < run.people { 0.7 } else { 0.5 };
    out.push((format!("latency {l:.1} s <= {:.0}% of reactive {r:.1} s", share * 100.0), l <= share * r));
    out.push((format!("latency {l:.1} s <= 1.5 x clairvoyant {c:.1} s"), l <= 1.5 * c));
    out
}

/// A text table: one line per run and policy.
pub fn table(runs: &[Run]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<22} {:>3} {:>3} {:<12} {:>6} {:>8} {:>15} {:>7} {:>7} {:>6} {:>8} {:>9}",
        "scenario", "N", "M", "policy", "arriv", "mean s", "95% CI", "median", "p90", "once", "lead s", "m/pers-h"
    );
    for r in runs {
        for p in Policy::ALL {
            let Some(s) = r.policies.get(p.name()) else { continue };
            let _ = writeln!(
                out,
                "{:<22} {:>3} {:>3} {:<12} {:>6} {:>8.2} {:>15} {:>7.2} {:>7.2} {:>5.0}% {:>8.2} {:>9.0}",
                r.scenario,
                r.people,
                r.robots,
                p.name(),
                s.arrivals,
                s.mean_latency_s,
                format!("[{:.2}, {:.2}]", s.ci95.mean_latency_s[0], s.ci95.mean_latency_s[1]),
                s.median_latency_s,
                s.p90_latency_s,
                100.0 * s.served_at_once,
                s.mean_lead_s,
                s.robot_m_per_person_hour
            );
        }
    }
    out
}

const COLOURS: [&str; Policy::ALL.len()] =
    ["#7f7f7f", "#ff7f0e", "#9467bd", "#1f77b4", "#2ca02c", "#d62728", "#17becf", "#000000"];

/// Mean latency against the number of robots, one line per policy, one panel per number
/// of people (from the pooled runs).
pub fn latency_plot(pooled: &[Run]) -> String {
    let mut people: Vec<usize> = pooled.iter().map(|r| r.people).collect();
    people.sort_unstable();
    people.dedup();
    let mut robots: Vec<usize> = pooled.iter().map(|r| r.robots).collect();
    robots.sort_unstable();
    robots.dedup();
    let (pw, ph, left, top) = (320.0, 240.0, 60.0, 40.0);
    let width = left + people.len().max(1) as f64 * (pw + 30.0) + 110.0;
    let height = top + ph + 60.0;
    let ymax = pooled
        .iter()
        .flat_map(|r| r.policies.values().map(|s| s.mean_latency_s))
        .filter(|v| v.is_finite())
        .fold(1.0_f64, f64::max)
        * 1.1;
    let mut svg = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" font-family="sans-serif" font-size="11">"#
    );
    let _ = write!(svg, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let x_of = |i: usize| if robots.len() > 1 { i as f64 / (robots.len() - 1) as f64 * pw } else { pw / 2.0 };
    for (pi, &n) in people.iter().enumerate() {
        let x0 = left + pi as f64 * (pw + 30.0);
        let _ = write!(
            svg,
            r##"<g transform="translate({x0:.1},{top:.1})"><rect width="{pw}" height="{ph}" fill="none" stroke="#333"/><text x="{:.1}" y="-10" text-anchor="middle">{n} people</text>"##,
            pw / 2.0
        );
        for k in 0..=4 {
            let v = ymax * k as f64 / 4.0;
            let y = ph - v / ymax * ph;
            let _ = write!(
                svg,
                "<line x1=\"0\" x2=\"{pw}\" y1=\"{y:.1}\" y2=\"{y:.1}\" stroke=\"#ddd\"/><text x=\"-4\" y=\"{:.1}\" text-anchor=\"end\">{v:.0}</text>",
                y + 4.0
            );
        }
        for (i, m) in robots.iter().enumerate() {
            let _ = write!(svg, r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{m}</text>"#, x_of(i), ph + 15.0);
        }
        let _ = write!(svg, r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">robots</text>"#, pw / 2.0, ph + 32.0);
        if pi == 0 {
            let _ = write!(
                svg,
                r#"<text transform="translate(-40,{:.1}) rotate(-90)" text-anchor="middle">mean assistance latency, s</text>"#,
                ph / 2.0
            );
        }
        for (ci, p) in Policy::ALL.iter().enumerate() {
            let pts: Vec<String> = robots
                .iter()
                .enumerate()
                .filter_map(|(i, &m)| {
                    let r = pooled.iter().find(|r| r.people == n && r.robots == m)?;
                    let v = r.mean(*p);
                    v.is_finite().then(|| format!("{:.1},{:.1}", x_of(i), ph - v / ymax * ph))
                })
                .collect();
            let _ = write!(
                svg,
                r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="2"/>"#,
                pts.join(" "),
                COLOURS[ci]
            );
        }
        svg.push_str("</g>");
    }
    let lx = left + people.len().max(1) as f64 * (pw + 30.0);
    for (ci, p) in Policy::ALL.iter().enumerate() {
        let y = top + 10.0 + ci as f64 * 16.0;
        let _ = write!(
            svg,
            r#"<line x1="{lx:.1}" x2="{:.1}" y1="{y:.1}" y2="{y:.1}" stroke="{}" stroke-width="2"/><text x="{:.1}" y="{:.1}">{}</text>"#,
            lx + 18.0,
            COLOURS[ci],
            lx + 22.0,
            y + 4.0,
            p.name()
        );
    }
    svg.push_str("</svg>\n");
    svg
}

/// Every policy on every (N, M) day of every scenario: per-scenario runs and the pooled
/// runs. `scenarios` yields each scenario when it is needed (one in memory at a time);
/// `progress` is called once per simulated day and policy.
pub fn evaluate<E>(
    scenarios: impl IntoIterator<Item = (String, Result<foresight_core::scenario::Scenario, E>)>,
    behaviour: &foresight_eval::behaviour::Behaviour,
    configs: &[crate::DaySettings],
    policies: &[Policy],
    progress: &dyn Fn(&str),
) -> Result<DayReport, EvaluateError<E>> {
    let seed = configs.first().map_or(1, |c| c.seed);
    let mut runs = Vec::new();
    let mut all: BTreeMap<(usize, usize), BTreeMap<Policy, Vec<Outcome>>> = BTreeMap::new();
    for (name, scenario) in scenarios {
        let scenario = scenario.map_err(|e| EvaluateError::Load(name.clone(), e))?;
        let days = crate::days(scenario, behaviour, configs).map_err(|e| EvaluateError::Day(name.clone(), e))?;
        for day in &days {
            let mut outcomes = BTreeMap::new();
            for &p in policies {
                outcomes.insert(p, crate::run(day, p));
                progress(&name);
            }
            let (n, m) = (day.settings.people, day.settings.robots);
            let mut run = Run::new(&name, n, m, &outcomes, seed);
            run.walking_speeds_mps = day.people.iter().map(|p| p.walking_speed_mps).collect();
            runs.push(run);
            for (p, o) in outcomes {
                all.entry((n, m)).or_default().entry(p).or_default().push(o);
            }
        }
    }
    let pooled = all
        .iter()
        .map(|(&(n, m), per)| {
            let outcomes: BTreeMap<Policy, Outcome> = per.iter().map(|(&p, os)| (p, pool(os))).collect();
            Run::new("all", n, m, &outcomes, seed)
        })
        .collect();
    let first = configs.first();
    Ok(DayReport {
        hours: first.map_or(0.0, |c| c.duration_s / 3600.0),
        robot_speed_mps: first.map_or(0.0, |c| c.robot_speed_mps),
        walking_speed_mps: first.map_or((0.0, 0.0), |c| c.walking_speed_mps),
        seed,
        runs,
        pooled,
    })
}

/// Why [`evaluate`] stopped.
#[derive(Debug, thiserror::Error)]
pub enum EvaluateError<E> {
    #[error("loading {0}: {1}")]
    Load(String, E),
    #[error("planning the days on {0}: {1}")]
    Day(String, crate::DayError),
}
