//! A likelihood calibrated to a site's people: the parameters of Eq. 6 (and of the goal
//! filter) fitted to the site's own walks by maximum likelihood of the goals they reached.
//!
//! The paper prints Eq. 6 with fixed exponents, P(R | S) ∝ I_R(R) · (L + 1)^−1 · (Δa + 1)^−1.
//! On real people the terms are out of balance (docs/evaluation/real_people.md: the prior's
//! ratios between regions swamp the likelihood's), so the fit frees the
//! three exponents, P ∝ I_R^τ · (L + 1)^−a · (Δa + 1)^−b, and picks the ones under which
//! the walks' true goals were most probable, summed over every prediction a walk gives.
//! In τ, a and b the log-likelihood is a multinomial logit, concave: coordinate search with
//! golden sections converges to its maximum. The filter's objective is not concave; the same
//! search finds a local maximum near its defaults. Both are deterministic, and both start
//! from, and never end worse than, the parameters they are given: with no walks the fit is
//! its start (the paper's values, or the configured filter).

use crate::methods::OBSERVATION_PERIOD_S;
use foresight_core::belief::{centre_heading_errors, LikelihoodParams, PathObservation};
use foresight_core::filter::{FilterParams, GoalFilter};
use foresight_core::geometry::Pose;
use foresight_core::regions::RegionId;
use foresight_core::scenario::{PriorTables, Scenario};
use foresight_core::trajectory::Trajectory;

/// At most this many rounds of the coordinate search (each searches every parameter once);
/// it stops earlier once a round gains less than [`TOLERANCE`] (correlated parameters make
/// coordinate search converge slowly, so a fixed small number of rounds stops short).
const MAX_ROUNDS: usize = 20;
/// The gain in mean log-likelihood per prediction below which a round ends the search.
const TOLERANCE: f64 = 1e-5;
/// Golden-section steps per parameter and round: the bracket shrinks by 0.618 each.
const GOLDEN_STEPS: usize = 30;
/// The filter's probability of the true goal is floored here in the objective (an
/// unreachable goal would make it −∞ and decide the fit alone).
const FLOOR_P: f64 = 1e-6;

/// One training walk, as the fit sees it: its last region, its goal and, per observation,
/// the pose with L and Δa to every region and the centre-heading angles (computed once, read
/// at every step of the search).
#[derive(Debug, Clone)]
pub(crate) struct FitWalk {
    pub last: Option<RegionId>,
    pub goal: usize,
    pub observations: Vec<(Pose, Vec<Option<PathObservation>>, Vec<f64>)>,
}

/// The walks of `training` on `scenario`, with their last region when `observed`.
pub(crate) fn fit_walks(scenario: &Scenario, training: &[Trajectory], observed: bool) -> Vec<FitWalk> {
    training.iter().map(|t| fit_walk(scenario, t, observed, t.observations())).collect()
}

/// [`fit_walks`] (last region observed) with each observation replaced by a random pose
/// with probability `p`, as Fig. 8's false observations ([`crate::noise`]).
pub(crate) fn fit_walks_with_false_observations<R: rand::Rng>(
    floor: &crate::floor::Floor,
    training: &[Trajectory],
    p: f64,
    rng: &mut R,
) -> Vec<FitWalk> {
    training
        .iter()
        .map(|t| {
            let poses = crate::noise::with_false_observations(floor, &t.observations(), p, rng);
            fit_walk(&floor.scenario, t, true, poses)
        })
        .collect()
}

/// One walk of `t` as the fit reads it, seen at `poses`.
fn fit_walk(scenario: &Scenario, t: &Trajectory, observed: bool, poses: Vec<Pose>) -> FitWalk {
    FitWalk {
        last: t.start_object.filter(|_| observed).map(|o| scenario.region_of_object_index(o)),
        goal: scenario.region_of_object_index(t.goal_object).index(),
        observations: poses
            .into_iter()
            .map(|p| (p, scenario.observe(&p), centre_heading_errors(&p, &scenario.regions)))
            .collect(),
    }
}

/// What a fit found and on how much.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fitted<P> {
    pub params: P,
    /// Walks and predictions fitted on.
    pub walks: usize,
    pub predictions: usize,
    /// Mean log-probability of the true goal per prediction, at the start and at the fit.
    pub start_log_likelihood: f64,
    pub log_likelihood: f64,
}

/// The coordinates of a search: a getter, a setter and the bracket each lives in.
type Coordinate<P> = (fn(&P) -> f64, fn(&mut P, f64), f64, f64);

/// The maximum of `f` on [lo, hi] by golden sections (unimodal `f`; otherwise a local one).
fn golden_max(f: &dyn Fn(f64) -> f64, lo: f64, hi: f64) -> (f64, f64) {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (lo, hi);
    let mut c = b - r * (b - a);
    let mut d = a + r * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..GOLDEN_STEPS {
        if fc >= fd {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = f(d);
        }
    }
    if fc >= fd {
        (c, fc)
    } else {
        (d, fd)
    }
}

/// Coordinate search from `start`: each coordinate in turn moves to its golden-section
/// maximum when that beats the current point, round after round until a round gains
/// less than [`TOLERANCE`] (at most [`MAX_ROUNDS`]).
fn coordinate_search<P: Copy>(start: P, coordinates: &[Coordinate<P>], objective: &dyn Fn(&P) -> f64) -> (P, f64) {
    let mut best = start;
    let mut value = objective(&best);
    for _ in 0..MAX_ROUNDS {
        let before = value;
        for &(get, set, lo, hi) in coordinates {
            let at = |x: f64| {
                let mut p = best;
                set(&mut p, x);
                objective(&p)
            };
            let (x, v) = golden_max(&at, lo, hi);
            if v > value && x != get(&best) {
                set(&mut best, x);
                value = v;
            }
        }
        if value - before < TOLERANCE {
            break;
        }
    }
    (best, value)
}

/// One prediction of the paper-style belief: per candidate goal (prior > 0, reachable),
/// ln prior, ln(L + 1), ln(Δa + 1), ln(Δc + 1); and which of them is the true goal.
struct Features {
    terms: Vec<[f64; 4]>,
    truth: usize,
}

fn features(priors: &PriorTables, walks: &[FitWalk]) -> Vec<Features> {
    let mut out = Vec::new();
    for w in walks {
        let prior = priors.prior(w.last);
        for (_, obs, centre) in &w.observations {
            let mut terms = Vec::new();
            let mut truth = None;
            for (i, o) in obs.iter().enumerate() {
                if let (Some(o), true) = (o, prior[i] > 0.0) {
                    if i == w.goal {
                        truth = Some(terms.len());
                    }
                    terms.push([
                        prior[i].ln(),
                        (o.length_m + 1.0).ln(),
                        (o.heading_error_rad + 1.0).ln(),
                        (centre[i] + 1.0).ln(),
                    ]);
                }
            }
            // A goal the belief cannot give any probability does not depend on the parameters.
            if let Some(truth) = truth {
                out.push(Features { terms, truth });
            }
        }
    }
    out
}

/// A candidate's unnormalised log-probability under `p` from its features (log prior,
/// log path term, log heading term, log centre-heading term).
fn log_score(p: &LikelihoodParams, t: &[f64; 4]) -> f64 {
    p.prior_exponent * t[0]
        - p.path_length_exponent * t[1]
        - p.heading_exponent * t[2]
        - p.centre_heading_exponent * t[3]
}

/// Mean log-probability of the true goal under `p` (log-sum-exp over the candidates).
fn belief_log_likelihood(p: &LikelihoodParams, data: &[Features]) -> f64 {
    let total: f64 = data
        .iter()
        .map(|f| {
            let s: Vec<f64> = f.terms.iter().map(|t| log_score(p, t)).collect();
            let max = s.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let lse = max + s.iter().map(|x| (x - max).exp()).sum::<f64>().ln();
            s[f.truth] - lse
        })
        .sum();
    total / data.len().max(1) as f64
}

/// The coordinates of the belief's fit and their brackets.
const BELIEF: [Coordinate<LikelihoodParams>; 4] = [
    (|p| p.prior_exponent, |p, x| p.prior_exponent = x, 0.0, 3.0),
    (|p| p.path_length_exponent, |p, x| p.path_length_exponent = x, 0.0, 6.0),
    (|p| p.heading_exponent, |p, x| p.heading_exponent = x, 0.0, 12.0),
    (|p| p.centre_heading_exponent, |p, x| p.centre_heading_exponent = x, 0.0, 12.0),
];

/// Fits τ, a, b and c of the paper-style belief on `walks` under `priors`, from `start`.
pub(crate) fn fit_likelihood(
    priors: &PriorTables,
    walks: &[FitWalk],
    start: LikelihoodParams,
) -> Fitted<LikelihoodParams> {
    let data = features(priors, walks);
    let objective = |p: &LikelihoodParams| belief_log_likelihood(p, &data);
    let start_value = objective(&start);
    let (params, value) =
        if data.is_empty() { (start, start_value) } else { coordinate_search(start, &BELIEF, &objective) };
    Fitted {
        params,
        walks: walks.len(),
        predictions: data.len(),
        start_log_likelihood: start_value,
        log_likelihood: value,
    }
}

/// Mean log-probability (floored at [`FLOOR_P`]) of the true goal under the filter with
/// `p`, run along every walk as `regions-filter` runs (one observation per second).
fn filter_log_likelihood(p: &FilterParams, priors: &PriorTables, walks: &[FitWalk]) -> (f64, usize) {
    let (mut total, mut n) = (0.0, 0);
    for w in walks {
        let mut filter = GoalFilter::with_prior(w.last, priors.prior(w.last).to_vec(), *p);
        for (i, (pose, obs, centre)) in w.observations.iter().enumerate() {
            filter.update_observed(pose, i as f64 * OBSERVATION_PERIOD_S, || (obs.clone(), centre.clone()));
            total += filter.probabilities()[w.goal].max(FLOOR_P).ln();
            n += 1;
        }
    }
    (total / n.max(1) as f64, n)
}

/// Fits the goal filter's β, κ, δ, w, d, τ, c and ρ on `walks` under `priors`, from `start`
/// (the others, the speed gate among them, stay as `start` has them).
pub(crate) fn fit_filter(priors: &PriorTables, walks: &[FitWalk], start: FilterParams) -> Fitted<FilterParams> {
    let objective = |p: &FilterParams| filter_log_likelihood(p, priors, walks).0;
    let coordinates: [Coordinate<FilterParams>; 8] = [
        (|p| p.prior_exponent, |p, x| p.prior_exponent = x, 0.0, 2.0),
        (|p| p.centre_heading_exponent, |p, x| p.centre_heading_exponent = x, 0.0, 12.0),
        (|p| p.heading_exponent, |p, x| p.heading_exponent = x, 0.0, 12.0),
        (|p| p.rationality_per_m, |p, x| p.rationality_per_m = x, 0.0, 4.0),
        (|p| p.start_distance_exponent, |p, x| p.start_distance_exponent = x, 0.0, 4.0),
        (|p| p.current_distance_exponent, |p, x| p.current_distance_exponent = x, 0.0, 4.0),
        (|p| p.outlier_weight, |p, x| p.outlier_weight = x, 0.001, 0.5),
        (|p| p.forgetting_rate_per_s, |p, x| p.forgetting_rate_per_s = x, 0.0, 3.0),
    ];
    let (start_value, predictions) = filter_log_likelihood(&start, priors, walks);
    let (params, value) =
        if predictions == 0 { (start, start_value) } else { coordinate_search(start, &coordinates, &objective) };
    Fitted { params, walks: walks.len(), predictions, start_log_likelihood: start_value, log_likelihood: value }
}

/// What `foresight model fit` writes (docs/interfaces.md, "Site fit"): the fitted
/// `[likelihood]` and `[filter]` tables, with what they were fitted on.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SiteFit {
    pub fit: FitSummary,
    pub likelihood: LikelihoodParams,
    pub filter: FilterParams,
}

/// The provenance and quality of a [`SiteFit`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitSummary {
    /// The walks' file.
    pub source: String,
    pub walks: usize,
    /// Mean log-probability of the true goal per prediction: paper-style belief at the
    /// paper's values and at the fit, filter at its start and at the fit.
    pub belief_log_likelihood_paper: f64,
    pub belief_log_likelihood: f64,
    pub filter_log_likelihood_start: f64,
    pub filter_log_likelihood: f64,
}

/// Both fits on `training` (last interaction observed) under `priors`, from the paper's
/// likelihood and the `filter` parameters.
pub fn fit_site(
    scenario: &Scenario,
    priors: &PriorTables,
    training: &[Trajectory],
    filter: FilterParams,
    source: String,
) -> SiteFit {
    let walks = fit_walks(scenario, training, true);
    let b = fit_likelihood(priors, &walks, LikelihoodParams::default());
    let f = fit_filter(priors, &walks, filter);
    SiteFit {
        fit: FitSummary {
            source,
            walks: walks.len(),
            belief_log_likelihood_paper: b.start_log_likelihood,
            belief_log_likelihood: b.log_likelihood,
            filter_log_likelihood_start: f.start_log_likelihood,
            filter_log_likelihood: f.log_likelihood,
        },
        likelihood: b.params,
        filter: f.params,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn golden_sections_find_a_parabolas_top() {
        let (x, v) = golden_max(&|x| -(x - 1.3) * (x - 1.3) + 2.0, 0.0, 5.0);
        assert!((x - 1.3).abs() < 1e-4 && (v - 2.0).abs() < 1e-8, "{x} {v}");
    }

    /// Data generated from the logit with τ = 0.5, a = 2, b = 4, in expectation: each
    /// prediction's candidates weighted by their true probability (a fractional multinomial).
    /// The maximum-likelihood fit recovers the generating parameters.
    #[test]
    fn the_fit_recovers_the_generating_exponents() {
        let truth = LikelihoodParams {
            prior_exponent: 0.5,
            path_length_exponent: 2.0,
            heading_exponent: 4.0,
            centre_heading_exponent: 1.0,
        };
        let mut data = Vec::new();
        let mut weights = Vec::new();
        for k in 0..40 {
            let terms: Vec<[f64; 4]> = (0..4)
                .map(|i| {
                    let x = (k * 7 + i * 13) as f64;
                    [
                        -(1.0 + (x * 0.37).sin().abs() * 3.0),
                        (x * 0.11).cos().abs() * 3.0,
                        (x * 0.23).sin().abs(),
                        (x * 0.53).cos().abs(),
                    ]
                })
                .collect();
            let s: Vec<f64> = terms.iter().map(|t| log_score(&truth, t)).collect();
            let z: f64 = s.iter().map(|x| x.exp()).sum();
            for (i, si) in s.iter().enumerate() {
                weights.push(si.exp() / z);
                data.push(Features { terms: terms.clone(), truth: i });
            }
        }
        // The weighted objective: Σ weight · log P(truth); the search on it, by hand.
        let objective = |p: &LikelihoodParams| {
            data.iter().zip(&weights).map(|(f, w)| w * belief_log_likelihood(p, std::slice::from_ref(f))).sum::<f64>()
        };
        let mut rounds = LikelihoodParams::default();
        for _ in 0..10 {
            rounds = coordinate_search(rounds, &BELIEF, &objective).0;
        }
        assert!((rounds.prior_exponent - 0.5).abs() < 0.02, "{rounds:?}");
        assert!((rounds.path_length_exponent - 2.0).abs() < 0.05, "{rounds:?}");
        assert!((rounds.heading_exponent - 4.0).abs() < 0.1, "{rounds:?}");
        assert!((rounds.centre_heading_exponent - 1.0).abs() < 0.1, "{rounds:?}");
    }

    #[test]
    fn no_walks_leave_the_start() {
        let priors = PriorTables::from_rows(vec![vec![0.0, 1.0], vec![1.0, 0.0]]);
        let f = fit_likelihood(&priors, &[], LikelihoodParams::default());
        assert_eq!((f.params, f.predictions), (LikelihoodParams::default(), 0));
        let g = fit_filter(&priors, &[], FilterParams::default());
        assert_eq!((g.params, g.predictions), (FilterParams::default(), 0));
    }
}
