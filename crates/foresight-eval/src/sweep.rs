//! The parameter sweep that chose the goal filter's defaults (`core::filter`), on
//! *training* floors only — generated from seeds disjoint from the benchmark's — so the
//! test trajectories never influence the parameters. Deterministic given the seed.
//!
//! Objective: the mean of the accuracy with perfect observations and at a
//! false-observation probability of 0.6 (the two targets of the filter).
//!
//! The same sweep runs on a site's own maps (`eval DIR... --sweep-filter`), on walks drawn
//! with another seed than the benchmark's test walks ([`SITE_SWEEP_SEED_OFFSET`]): the best
//! parameters depend on the building (docs/evaluation/filter.md measures a hospital against the
//! generated floors), and a site can choose its `[filter]` on its own geometry.

use super::behaviour::Behaviour;
use super::floor::{Floor, GoalKind};
use super::methods::{FilterMethod, FloorPredictor, Method};
use super::report::Report;
use super::runner::{run, BenchConfig, FloorSource, Progress};
use foresight_core::filter::FilterParams;
use foresight_core::trajectory::Trajectory;
use foresight_sim::FloorKind;

/// False-observation probability of the sweep's second objective term.
pub const NOISY_P: f64 = 0.6;

/// A site's own sweep (`eval DIR --sweep-filter --seed S`) draws its walks with seed
/// S + this: other walks in the same building than the test walks of `eval DIR --seed S`,
/// so parameters chosen on them are judged on walks they were not chosen on.
pub const SITE_SWEEP_SEED_OFFSET: u64 = 1000;

/// Six training floors (3 office, 3 home), seeds disjoint from `sim::builtin_floors`.
pub fn training_floors() -> Vec<(String, FloorKind, u64)> {
    let mut floors = Vec::new();
    for i in 0..3u64 {
        floors.push((format!("train_office_{}", i + 1), FloorKind::Office, 5000 + i));
        floors.push((format!("train_home_{}", i + 1), FloorKind::Home, 6000 + i));
    }
    floors
}

/// The grid: rationality β, heading exponent κ, outlier weight w, the current distance
/// term's exponent d, speed gate.
pub fn grid() -> Vec<FilterParams> {
    let mut out = Vec::new();
    for beta in [0.75, 1.5] {
        for kappa in [1.0, 2.0, 3.0, 5.0] {
            for w in [0.01, 0.05, 0.15, 0.3] {
                for d in [0.0, 1.0] {
                    for speed in [1.5, 2.5] {
                        out.push(FilterParams {
                            rationality_per_m: beta,
                            heading_exponent: kappa,
                            outlier_weight: w,
                            current_distance_exponent: d,
                            max_speed_mps: speed,
                            ..FilterParams::default()
                        });
                    }
                }
            }
        }
    }
    out
}

/// One evaluated grid point.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPoint {
    pub params: FilterParams,
    pub accuracy_clean: f64,
    pub accuracy_noisy: f64,
}

impl SweepPoint {
    pub fn objective(&self) -> f64 {
        (self.accuracy_clean + self.accuracy_noisy) / 2.0
    }
}

/// A filter with its parameters in its name, so many can run side by side.
struct Candidate {
    name: String,
    inner: FilterMethod,
}

impl Method for Candidate {
    fn name(&self) -> &str {
        &self.name
    }
    fn goals(&self) -> GoalKind {
        GoalKind::Regions
    }
    fn prepare<'f>(&self, floor: &'f Floor, training: &[Trajectory]) -> Box<dyn FloorPredictor + 'f> {
        self.inner.prepare(floor, training)
    }
}

/// Evaluates every grid point (last interaction observed) on `floors` in one run, so all
/// points see the same trajectories and the same false observations.
pub fn sweep(
    floors: Vec<FloorSource>,
    behaviour: &Behaviour,
    points: &[FilterParams],
    seed: u64,
    trajectories_per_floor: usize,
    progress: &dyn Progress,
) -> Vec<SweepPoint> {
    let methods: Vec<Box<dyn Method>> = points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            Box::new(Candidate { name: format!("filter-{i}"), inner: FilterMethod { observed: true, params: *p } })
                as Box<dyn Method>
        })
        .collect();
    let config = BenchConfig {
        seed,
        test_per_floor: trajectories_per_floor,
        noise_levels: vec![0.0, NOISY_P],
        training_per_floor: 0,
        ..BenchConfig::full()
    };
    let floors = run(floors, behaviour, &methods, &config, progress);
    let report = Report {
        methods: methods.iter().map(|m| m.name().to_string()).collect(),
        noise_levels: config.noise_levels.clone(),
        floors,
    };
    points
        .iter()
        .enumerate()
        .map(|(m, p)| SweepPoint {
            params: *p,
            accuracy_clean: report.clean(m).accuracy,
            accuracy_noisy: report.noise(1, m).accuracy,
        })
        .collect()
}

/// The grid point with the best objective (the first on ties: the grid order is fixed).
pub fn best(points: &[SweepPoint]) -> Option<&SweepPoint> {
    points.iter().fold(None, |b: Option<&SweepPoint>, p| match b {
        Some(b) if b.objective() >= p.objective() => Some(b),
        _ => Some(p),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::behaviour::default_behaviour;
    use crate::runner::NoProgress;
    use foresight_files::{scenario::load_generated, LoadOptions};
    use foresight_sim::generate_floor;

    fn floors() -> Vec<FloorSource> {
        let (name, kind, seed) = training_floors().remove(0);
        let scenario = load_generated(&name, &generate_floor(kind, seed), &LoadOptions::default()).unwrap().scenario;
        vec![FloorSource { name, scenario, trajectories: None, training: None }]
    }

    #[test]
    fn the_sweep_is_deterministic_and_stays_off_the_test_floors() {
        let test_seeds: Vec<u64> = foresight_sim::builtin_floors().iter().map(|f| f.2).collect();
        assert!(training_floors().iter().all(|f| !test_seeds.contains(&f.2)));
        let points = &grid()[..2];
        let b = default_behaviour();
        let a = sweep(floors(), &b, points, 7, 6, &NoProgress);
        let c = sweep(floors(), &b, points, 7, 6, &NoProgress);
        assert_eq!(a, c);
        assert!(a.iter().all(|p| (0.0..=1.0).contains(&p.accuracy_clean) && (0.0..=1.0).contains(&p.accuracy_noisy)));
        assert_eq!(best(&a).map(|p| p.objective()), a.iter().map(|p| p.objective()).reduce(f64::max));
    }
}
