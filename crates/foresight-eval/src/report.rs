//! Aggregation of the per-floor results into the figures the paper reports, and the
//! `eval --json` document (docs/interfaces.md).

use super::metrics::{Score, Summary};
use super::runner::FloorResult;
use serde_json::{json, Map, Value};

/// The paper's Table 1: (method key, accuracy, top 5 %, distance m).
pub const PAPER_TABLE1: [(&str, f64, f64, f64); 5] = [
    ("regions-observed", 0.68, 0.71, 5.06),
    ("regions-unobserved", 0.64, 0.66, 5.74),
    ("objects-observed", 0.53, 0.68, 5.09),
    ("objects-unobserved", 0.46, 0.66, 5.63),
    ("trajectory-hmm", 0.36, 0.57, 6.86),
];

/// The paper's robot lead (Sec. 5.4), seconds.
pub const PAPER_LEAD_S: f64 = 8.5;

/// Fig. 9 over all test trajectories of one method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConvergenceSummary {
    /// Mean fraction of the trajectory at which the true goal first is the most likely
    /// (over trajectories where it ever is).
    pub mean_first: f64,
    /// Mean fraction after which it stays the most likely (where it ends so).
    pub mean_stays: f64,
    /// Share of trajectories where the true goal is never the most likely.
    pub never: f64,
    /// Share of those found whose prediction never changes again once found.
    pub stable_once_found: f64,
    pub trajectories: usize,
}

/// Sec. 5.4 over all trajectories.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeadSummary {
    pub mean_lead_s: f64,
    pub median_lead_s: f64,
    pub robot_first: f64,
    /// Mean arrival times (first within 1.5 m of the goal region), seconds.
    pub mean_person_s: f64,
    pub mean_robot_s: f64,
    /// Share of runs where the person starts inside the goal's 1.5 m zone (lead ≤ 0).
    pub person_starts_inside: f64,
    pub trajectories: usize,
}

/// One point of a learning curve ([`Report::learning_curve`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePoint {
    /// Transitions learned before the bin's first walk.
    pub transitions: usize,
    pub summary: Summary,
    pub walks: usize,
}

/// Everything the benchmark found, aggregated over floors.
#[derive(Debug, Clone)]
pub struct Report {
    pub methods: Vec<String>,
    pub noise_levels: Vec<f64>,
    pub floors: Vec<FloorResult>,
}

fn merged<'a>(scores: impl Iterator<Item = &'a Score>) -> Score {
    scores.fold(Score::default(), |mut a, s| {
        a.merge(s);
        a
    })
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

impl Report {
    /// Table 1 row of method `m` (perfect observations, shortest-path trajectories).
    pub fn clean(&self, m: usize) -> Summary {
        merged(self.floors.iter().map(|f| &f.clean[m])).summary()
    }

    /// Method `m`'s clean summary over the predictions in one third (0, 1, 2) of the walks.
    pub fn third(&self, m: usize, third: usize) -> Summary {
        merged(self.floors.iter().map(|f| &f.thirds[m][third])).summary()
    }

    /// The same on the human-like trajectories.
    pub fn human(&self, m: usize) -> Summary {
        merged(self.floors.iter().map(|f| &f.human[m])).summary()
    }

    pub fn human_trajectories(&self) -> usize {
        self.floors.iter().map(|f| f.human_trajectories).sum()
    }

    /// Method `m` on the trajectories that pass another region (`passing`) or not.
    pub fn same_path(&self, m: usize, passing: bool) -> Summary {
        merged(self.floors.iter().map(|f| &f.same_path[m][usize::from(!passing)])).summary()
    }

    pub fn same_path_trajectories(&self) -> usize {
        self.floors.iter().map(|f| f.same_path_trajectories).sum()
    }

    /// Fig. 8 point: method `m` at noise level index `l`.
    pub fn noise(&self, l: usize, m: usize) -> Summary {
        merged(self.floors.iter().map(|f| &f.noise[l][m])).summary()
    }

    pub fn convergence(&self, m: usize) -> ConvergenceSummary {
        let all: Vec<_> = self.floors.iter().flat_map(|f| f.convergence[m].iter()).collect();
        let first: Vec<f64> = all.iter().filter_map(|c| c.first).collect();
        let stays: Vec<f64> = all.iter().filter_map(|c| c.stays).collect();
        let found: Vec<_> = all.iter().filter(|c| c.first.is_some()).collect();
        let stable = found.iter().filter(|c| c.changes_after_first == 0).count();
        ConvergenceSummary {
            mean_first: mean(&first),
            mean_stays: mean(&stays),
            never: (all.len() - found.len()) as f64 / all.len().max(1) as f64,
            stable_once_found: stable as f64 / found.len().max(1) as f64,
            trajectories: all.len(),
        }
    }

    /// The robot experiment with the paper's belief (`regions-observed`).
    pub fn lead(&self) -> LeadSummary {
        self.lead_of("regions-observed").unwrap_or_else(|| self.lead_at(0))
    }

    /// The robot experiment with one method's belief, if it predicts regions.
    pub fn lead_of(&self, method: &str) -> Option<LeadSummary> {
        let m = self.methods.iter().position(|n| n == method)?;
        let any = self.floors.iter().any(|f| f.arrivals.get(m).is_some_and(|a| !a.is_empty()));
        any.then(|| self.lead_at(m))
    }

    fn lead_at(&self, m: usize) -> LeadSummary {
        let arrivals: Vec<_> = self.floors.iter().flat_map(|f| f.arrivals.get(m).into_iter().flatten()).collect();
        let mut leads: Vec<f64> = arrivals.iter().map(|a| a.lead_s()).collect();
        let person: Vec<f64> = arrivals.iter().map(|a| a.person_s).collect();
        let robot: Vec<f64> = arrivals.iter().map(|a| a.robot_s).collect();
        leads.sort_by(f64::total_cmp);
        let median = if leads.is_empty() { f64::NAN } else { leads[leads.len() / 2] };
        LeadSummary {
            mean_lead_s: mean(&leads),
            median_lead_s: median,
            robot_first: leads.iter().filter(|&&l| l > 0.0).count() as f64 / leads.len().max(1) as f64,
            mean_person_s: mean(&person),
            mean_robot_s: mean(&robot),
            person_starts_inside: person.iter().filter(|&&t| t == 0.0).count() as f64 / person.len().max(1) as f64,
            trajectories: leads.len(),
        }
    }

    /// Whether the run had a learning stream (`eval --learn`).
    pub fn learning(&self) -> bool {
        self.floors.iter().any(|f| !f.stream.is_empty())
    }

    /// Method `m`'s clean accuracy over the learning stream in bins of `bin` transitions:
    /// point `k` merges the walks at stream positions `[k·bin, (k+1)·bin)`, its
    /// `transitions` is `k·bin` (what the model had learned before the bin's first walk).
    pub fn learning_curve(&self, m: usize, bin: usize) -> Vec<CurvePoint> {
        let bin = bin.max(1);
        let end = self.floors.iter().flat_map(|f| f.stream.iter()).max().map_or(0, |&g| g + 1);
        (0..end.div_ceil(bin))
            .map(|k| {
                let range = k * bin..(k + 1) * bin;
                let mut score = Score::default();
                let mut walks = 0;
                for f in &self.floors {
                    for (t, g) in f.stream.iter().enumerate() {
                        if range.contains(g) {
                            score.merge(&f.walk_clean[m][t]);
                            walks += 1;
                        }
                    }
                }
                CurvePoint { transitions: k * bin, summary: score.summary(), walks }
            })
            .collect()
    }

    pub fn test_trajectories(&self) -> usize {
        self.floors.iter().map(|f| f.test.len()).sum()
    }

    /// The `eval --json` document: `methods`, `noise`, `placement`, `scenarios` as in
    /// docs/interfaces.md, plus `human_like` and `convergence`.
    pub fn to_json(&self) -> Value {
        let summary = |s: Summary| json!({"accuracy": s.accuracy, "top5": s.top5, "distance_m": finite(s.distance_m), "predictions": s.predictions});
        let by_method = |f: &dyn Fn(usize) -> Summary| {
            let mut map = Map::new();
            for (m, name) in self.methods.iter().enumerate() {
                map.insert(name.clone(), summary(f(m)));
            }
            Value::Object(map)
        };
        let mut noise = Vec::new();
        for (l, &p) in self.noise_levels.iter().enumerate() {
            for (m, name) in self.methods.iter().enumerate() {
                let s = self.noise(l, m);
                noise.push(json!({"p": p, "method": name, "accuracy": s.accuracy, "top5": s.top5,
                    "distance_m": finite(s.distance_m), "predictions": s.predictions}));
            }
        }
        let mut conv = Map::new();
        for (m, name) in self.methods.iter().enumerate() {
            let c = self.convergence(m);
            conv.insert(
                name.clone(),
                json!({"mean_first_fraction": finite(c.mean_first), "mean_stays_fraction": finite(c.mean_stays),
                    "never_most_likely": c.never, "stable_once_found": c.stable_once_found,
                    "trajectories": c.trajectories}),
            );
        }
        let lead_json = |lead: LeadSummary| {
            json!({"mean_lead_s": finite(lead.mean_lead_s), "median_lead_s": finite(lead.median_lead_s),
                "robot_first": lead.robot_first, "mean_person_s": finite(lead.mean_person_s),
                "mean_robot_s": finite(lead.mean_robot_s), "person_starts_inside": lead.person_starts_inside,
                "trajectories": lead.trajectories})
        };
        let mut placement_by_method = Map::new();
        for name in &self.methods {
            if let Some(l) = self.lead_of(name) {
                placement_by_method.insert(name.clone(), lead_json(l));
            }
        }
        let scenarios: Vec<Value> = self
            .floors
            .iter()
            .map(|f| {
                let mut methods = Map::new();
                for (m, name) in self.methods.iter().enumerate() {
                    methods.insert(name.clone(), summary(f.clean[m].summary()));
                }
                json!({"name": f.name, "objects": f.objects, "regions": f.regions,
                    "trajectories": f.test.len(), "methods": methods})
            })
            .collect();
        let mut methods = by_method(&|m| self.clean(m));
        let mut extra = Map::new();
        if self.learning() {
            let bin = crate::learn::DEFAULT_CURVE_BIN;
            let mut curves = Map::new();
            for (m, name) in self.methods.iter().enumerate() {
                let points: Vec<Value> = self
                    .learning_curve(m, bin)
                    .iter()
                    .map(|p| {
                        json!({"transitions": p.transitions, "accuracy": p.summary.accuracy,
                        "predictions": p.summary.predictions, "walks": p.walks})
                    })
                    .collect();
                methods[name.as_str()]["learning_curve"] = Value::Array(points.clone());
                curves.insert(name.clone(), Value::Array(points));
            }
            extra.insert("learning_curve".into(), Value::Object(curves));
            extra.insert("learning_curve_bin".into(), json!(bin));
        }
        let mut out = json!({
            "methods": methods,
            "human_like": by_method(&|m| self.human(m)),
            "noise": noise,
            "convergence": conv,
            "same_path": {
                "trajectories": self.same_path_trajectories(),
                "passing": by_method(&|m| self.same_path(m, true)),
                "not_passing": by_method(&|m| self.same_path(m, false)),
            },
            "placement": lead_json(self.lead()),
            "placement_by_method": placement_by_method,
            "scenarios": scenarios,
            "by_third": {
                "first": by_method(&|m| self.third(m, 0)),
                "middle": by_method(&|m| self.third(m, 1)),
                "last": by_method(&|m| self.third(m, 2)),
            },
        });
        if let Value::Object(o) = &mut out {
            o.extend(extra);
        }
        out
    }
}

/// JSON has no NaN: absent values become null.
fn finite(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}
