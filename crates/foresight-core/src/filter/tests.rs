use super::*;
use crate::geometry::Footprint;
use crate::grid::{CellState, OccupancyGrid};
use crate::model::{InteractionModel, TransitionCounts};
use crate::objects::SemanticObject;
use crate::scenario::Settings;
use nalgebra::Point2;
use std::f64::consts::PI;

/// A straight 20 m × 2 m corridor (0.25 m cells) with a room at each end: region 0 at
/// the left end (x = 0.5), region 1 at the right end (x = 19.5). Uniform model.
fn corridor() -> Scenario {
    corridor_with(&[("a_left", 0.5), ("b_right", 19.5)])
}

/// The corridor with tables at these x.
fn corridor_with(tables: &[(&str, f64)]) -> Scenario {
    let states = vec![CellState::Free; 80 * 8];
    let grid = OccupancyGrid::new(80, 8, 0.25, Point2::origin(), &states, 0.0).unwrap();
    let obj = |id: &str, x: f64| SemanticObject {
        id: id.into(),
        class: "table".into(),
        footprint: Footprint { center: Point2::new(x, 1.0), yaw: 0.0, width: 0.5, depth: 0.5 },
        z_range: None,
    };
    let model = InteractionModel::new(&TransitionCounts::new(), 1.0, ["table"]).unwrap();
    let objects = tables.iter().map(|&(id, x)| obj(id, x)).collect();
    Scenario::build(grid, objects, model, Settings::default()).unwrap()
}

const RIGHT: RegionId = RegionId(1);
const LEFT: RegionId = RegionId(0);

/// A filter that saw the person walk right at 1 m/s from `x`, one pose a second.
fn walked_right(s: &Scenario, x: f64, steps: usize) -> GoalFilter {
    let mut f = GoalFilter::new(s, None, FilterParams::default());
    for t in 0..steps {
        f.update(s, &Pose::new(x + t as f64, 1.0, 0.0), t as f64);
    }
    f
}

#[test]
fn evidence_accumulates_and_the_belief_sharpens() {
    let s = corridor();
    let mut f = GoalFilter::new(&s, None, FilterParams::default());
    let mut last = 0.0;
    for t in 0..6 {
        let pose = Pose::new(8.0 + t as f64, 1.0, 0.0);
        assert_eq!(f.update(&s, &pose, t as f64), UpdateOutcome::Accepted);
        let p = f.probabilities()[RIGHT.index()];
        let paper = s.belief(&pose, None).regions[RIGHT.index()].probability;
        assert!(p >= last - 1e-12, "step {t}: {p} < {last}: the belief must sharpen");
        if t >= 2 {
            assert!(p > paper, "step {t}: filter {p} should beat the memoryless {paper}");
        }
        last = p;
    }
    assert!(last > 0.99, "{last}");
}

#[test]
fn a_false_observation_barely_moves_it() {
    let s = corridor();
    let mut f = walked_right(&s, 8.0, 4);
    let before = f.probabilities()[RIGHT.index()];
    // A random pose 8 m away, facing the other goal, 1 s later: physically impossible.
    assert_eq!(f.update(&s, &Pose::new(3.0, 1.5, PI), 4.0), UpdateOutcome::Rejected);
    assert_eq!(f.probabilities()[RIGHT.index()], before);
    // A false heading at the true place passes the gate; the outlier term bounds it.
    f.update(&s, &Pose::new(12.0, 1.0, PI), 5.0);
    let after = f.probabilities()[RIGHT.index()];
    assert!(before - after < 0.05, "{before} → {after}");
    // The memoryless belief flips on the same observation.
    let paper = s.belief(&Pose::new(12.0, 1.0, PI), None).regions[RIGHT.index()].probability;
    assert!(paper < 0.5, "{paper}");
    // Walking on restores it.
    f.update(&s, &Pose::new(13.0, 1.0, 0.0), 6.0);
    assert!(f.probabilities()[RIGHT.index()] > after);
}

#[test]
fn a_person_who_turns_around_is_followed() {
    let s = corridor();
    let mut f = walked_right(&s, 6.0, 6);
    assert!(f.probabilities()[RIGHT.index()] > 0.99);
    // Turns around at x = 11 and walks left: followed within 3 steps.
    let mut steps = None;
    for k in 1..=8 {
        f.update(&s, &Pose::new(11.0 - k as f64, 1.0, PI), 5.0 + k as f64);
        if f.probabilities()[LEFT.index()] > 0.5 {
            steps = Some(k);
            break;
        }
    }
    let k = steps.expect("the turn must be followed");
    assert!(k <= 3, "followed after {k} steps");
}

#[test]
fn a_false_first_sighting_is_overruled_by_two_that_agree() {
    let s = corridor();
    let mut f = GoalFilter::new(&s, None, FilterParams::default());
    // The first sighting is false: at the right end, facing right.
    assert_eq!(f.update(&s, &Pose::new(18.0, 1.0, 0.0), 0.0), UpdateOutcome::Accepted);
    // The person is really at x = 6 walking left: rejected, then confirmed by the next.
    assert_eq!(f.update(&s, &Pose::new(6.0, 1.0, PI), 1.0), UpdateOutcome::Rejected);
    assert_eq!(f.update(&s, &Pose::new(5.0, 1.0, PI), 2.0), UpdateOutcome::Reanchored);
    for t in 3..6 {
        f.update(&s, &Pose::new(8.0 - t as f64, 1.0, PI), t as f64);
    }
    assert!(f.probabilities()[LEFT.index()] > 0.95, "{:?}", f.probabilities());
}

#[test]
fn an_overruled_false_anchor_keeps_the_evidence_before_it() {
    let s = corridor();
    let mut f = walked_right(&s, 4.0, 4);
    let before = f.probabilities()[RIGHT.index()];
    // A false pose close enough to pass the gate (1.5 m back, facing left) ...
    assert_eq!(f.update(&s, &Pose::new(5.5, 1.0, PI), 4.0), UpdateOutcome::Accepted);
    assert!(f.probabilities()[RIGHT.index()] < before);
    // ... then the true walk, out of its reach: a witness, then the two agree.
    assert_eq!(f.update(&s, &Pose::new(9.0, 1.0, 0.0), 5.0), UpdateOutcome::Rejected);
    assert_eq!(f.update(&s, &Pose::new(10.0, 1.0, 0.0), 6.0), UpdateOutcome::Reanchored);
    let after = f.probabilities()[RIGHT.index()];
    // Only the false pose's own update is discarded: the four steps before it still count,
    // so the belief is sharper than a filter that saw just the last two observations.
    let mut fresh = GoalFilter::new(&s, None, FilterParams::default());
    fresh.update(&s, &Pose::new(9.0, 1.0, 0.0), 5.0);
    fresh.update(&s, &Pose::new(10.0, 1.0, 0.0), 6.0);
    let restarted = fresh.probabilities()[RIGHT.index()];
    assert!(after >= before - 1e-12, "{before} → {after}");
    assert!(after > restarted + 1e-6, "kept {after} vs restarted {restarted}");
}

/// Two rooms ahead on one corridor: every step makes the same progress toward both, so
/// only the distance term tells them apart, and it is applied once, to what is published:
/// at every step the published belief is exactly the plain filter's times (L + 1)^−1 of
/// the current pose, renormalised (the state underneath is never changed by it).
#[test]
fn the_current_distance_term_weighs_what_is_published_and_never_accumulates() {
    let s = corridor_with(&[("a_near", 10.0), ("b_far", 19.5)]);
    let with_d = FilterParams { current_distance_exponent: 1.0, ..FilterParams::default() };
    let mut plain = GoalFilter::new(&s, None, FilterParams::default());
    let mut weighted = GoalFilter::new(&s, None, with_d);
    for t in 0..6 {
        let pose = Pose::new(1.0 + t as f64, 1.0, 0.0);
        plain.update(&s, &pose, t as f64);
        weighted.update(&s, &pose, t as f64);
        let factors: Vec<f64> = s.observe(&pose).iter().map(|o| 1.0 / (o.unwrap().length_m + 1.0)).collect();
        let expected = normalized(plain.probabilities().iter().zip(&factors).map(|(p, f)| p * f).collect());
        for (got, want) in weighted.probabilities().iter().zip(&expected) {
            assert!((got - want).abs() < 1e-12, "step {t}: {:?} vs {expected:?}", weighted.probabilities());
        }
    }
    let near = s.region_of_object("a_near").unwrap().index();
    assert!(weighted.probabilities()[near] > plain.probabilities()[near] + 0.05);
    assert_eq!(weighted.belief().regions[near].probability, weighted.probabilities()[near]);
}

#[test]
fn parameters_out_of_range_are_named() {
    assert_eq!(FilterParams::default().validate(), Ok(()));
    let bad = FilterParams { current_distance_exponent: -1.0, ..FilterParams::default() };
    assert_eq!(bad.validate().unwrap_err().key, "current_distance_exponent");
    let bad = FilterParams { outlier_weight: 1.5, ..FilterParams::default() };
    assert_eq!(bad.validate().unwrap_err().key, "outlier_weight");
    let bad = FilterParams { rationality_per_m: f64::NAN, ..FilterParams::default() };
    assert!(bad.validate().unwrap_err().to_string().starts_with("rationality_per_m: must be a finite number"));
}

#[test]
fn stale_and_reanchor() {
    let s = corridor();
    let mut f = GoalFilter::new(&s, None, FilterParams::default());
    f.update(&s, &Pose::new(1.0, 1.0, 0.0), 10.0);
    assert_eq!(f.update(&s, &Pose::new(2.0, 1.0, 0.0), 9.0), UpdateOutcome::Stale);
    // The person really is elsewhere (a track switch, or the first sighting was false):
    // the first far observation is rejected, the second agrees with it: re-anchor.
    let far = Pose::new(19.0, 1.0, PI);
    assert_eq!(f.update(&s, &far, 11.0), UpdateOutcome::Rejected);
    assert_eq!(f.update(&s, &Pose::new(18.5, 1.0, PI), 12.0), UpdateOutcome::Reanchored);
    assert_eq!(f.update(&s, &Pose::new(18.0, 1.0, PI), 14.0), UpdateOutcome::Accepted);
    assert_eq!(f.update(&s, &Pose::new(17.9, 1.0, PI), 14.1), UpdateOutcome::TooSoon);
}

/// τ = 2 squares the prior (0.5, 0.25, 0.25 → 2/3, 1/6, 1/6, the region left stays at 0);
/// ρ = ln 2 per second halves the log-evidence in a second: b becomes √(b · prior).
#[test]
fn the_prior_exponent_and_forgetting_by_hand() {
    let params = FilterParams {
        switch_rate_per_s: 0.0,
        forgetting_rate_per_s: std::f64::consts::LN_2,
        prior_exponent: 2.0,
        ..FilterParams::default()
    };
    let mut f = GoalFilter::with_prior(None, vec![0.5, 0.25, 0.25, 0.0], params);
    let close = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
    assert!(close(f.probabilities(), &[2.0 / 3.0, 1.0 / 6.0, 1.0 / 6.0, 0.0]), "{:?}", f.probabilities());
    f.belief = vec![0.8, 0.1, 0.1, 0.0];
    f.predict(1.0);
    let raw = [(0.8f64 * 2.0 / 3.0).sqrt(), (0.1f64 / 6.0).sqrt(), (0.1f64 / 6.0).sqrt(), 0.0];
    let total: f64 = raw.iter().sum();
    assert!(close(&f.belief, &raw.map(|x| x / total)), "{:?}", f.belief);
    let bad = FilterParams { forgetting_rate_per_s: -1.0, ..FilterParams::default() };
    assert_eq!(bad.validate().unwrap_err().key, "forgetting_rate_per_s");
}

/// The centre-heading factor (Δc + 1)^−c: 1/4 at 1 rad with c = 2, exactly 1 with c = 0.
#[test]
fn the_centre_heading_factor_by_hand() {
    let at =
        Anchor { pose: Pose::new(0.0, 0.0, 0.0), time_s: 0.0, observations: vec![None, None], centre: vec![1.0, 0.0] };
    let with = |c: f64| {
        GoalFilter::with_prior(
            None,
            vec![0.5, 0.5],
            FilterParams { centre_heading_exponent: c, ..FilterParams::default() },
        )
    };
    assert!((with(2.0).centre_factor(&at, 0) - 0.25).abs() < 1e-15);
    assert_eq!(with(2.0).centre_factor(&at, 1), 1.0);
    assert_eq!(with(0.0).centre_factor(&at, 0), 1.0);
    // A walk along the corridor's axis towards the right end: with c > 0 every update
    // takes the factor, and the right region wins faster than without it.
    let s = corridor();
    let run = |c: f64| {
        let mut f = with(c);
        for (i, x) in [8.0, 9.0, 10.0].iter().enumerate() {
            f.update(&s, &Pose::new(*x, 1.0, 0.0), i as f64);
        }
        f.probabilities()[1]
    };
    assert!(run(3.0) > run(0.0), "{} vs {}", run(3.0), run(0.0));
}
