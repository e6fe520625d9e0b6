//! Foresighted placement (docs/method.md §5, the intended reading of Eq. 9), for several
//! robots and several people.
//!
//! Eq. (9): C(X, S) = ∞ if dist(X, X_h) < 1.5 m, else Σ_i P(R_i | S) · dist(X, X_{R_i}).
//! With several robots, targets are chosen greedily so that the expected distance from
//! the *nearest* robot to each person's goal, E[min over robots], summed over people, is
//! smallest; two robots therefore never get the same place, and a second robot goes where
//! it covers goals the first one does not.
//!
//! Here: the API, Eq. (9), exclusion and who serves whom; `table` holds the site's
//! candidates × goals distances, `greedy` chooses the targets. `latency` is the other
//! objective: the expected assistance latency of the people's next arrivals, in time.

mod greedy;
mod latency;
mod table;

pub use latency::{
    place_for_latency, place_for_latency_on, ArrivalForecast, InvalidLatencySetting, LatencySettings, LatencyTarget,
    PersonReach, RobotStart, SiteTravel, TravelDistances, Waypoint,
};
pub(crate) use table::DistanceTable;

use greedy::greedy_targets;
use nalgebra::Point2;

/// Parameters of placement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlacementSettings {
    /// Spacing of the candidate grid, metres.
    pub grid_step_m: f64,
    /// No robot within this distance of any person, metres.
    pub exclusion_radius_m: f64,
}

impl Default for PlacementSettings {
    fn default() -> Self {
        Self { grid_step_m: 0.75, exclusion_radius_m: 1.5 }
    }
}

/// A robot serves a person when it is the nearest robot to goals holding at least this
/// much of the person's probability.
pub(crate) const SERVES_MASS: f64 = 0.2;

/// Where a person stands who is on no candidate's map (a prior with no observation, a
/// person on another building level): no candidate is too near them.
pub const NOWHERE: Point2<f64> = Point2::new(f64::INFINITY, f64::INFINITY);

/// One person's predicted goals: position, and (goal index, probability) pairs; goal
/// indices refer to the distance function's goals (the regions). A position that is not
/// finite ([`NOWHERE`]) excludes no candidate.
#[derive(Debug, Clone, PartialEq)]
pub struct PersonGoals {
    pub position: Point2<f64>,
    pub goals: Vec<(usize, f64)>,
}

/// A robot's assigned target.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotTarget {
    /// Index into the candidate list.
    pub candidate: usize,
    pub target: Point2<f64>,
    /// This target's share of the objective: Σ over the goals it is nearest to of
    /// P(R_i | S) · dist(target, X_{R_i}). With one robot, exactly Eq. (9).
    pub expected_distance_m: f64,
    /// Indices of the people at least `SERVES_MASS` of whose goal probability this
    /// robot is the nearest to.
    pub people: Vec<usize>,
}

/// Eq. (9) for one candidate and one person: `None` stands for ∞ (too close to the person).
pub fn placement_cost(
    candidate: Point2<f64>,
    person: &PersonGoals,
    exclusion_radius_m: f64,
    dist: impl Fn(Point2<f64>, usize) -> f64,
) -> Option<f64> {
    if nalgebra::distance(&candidate, &person.position) < exclusion_radius_m {
        return None;
    }
    Some(person.goals.iter().map(|&(g, p)| p * dist(candidate, g)).sum())
}

/// Chooses a target for each robot (same order as `robots`; `None` when no admissible
/// candidate is left). `dist(x, goal)` is the distance from a candidate to a goal:
/// Euclidean in the paper, geodesic as an option. Computes the `DistanceTable` of this
/// call; a caller that places repeatedly keeps one and calls `place_robots_with`.
pub fn place_robots(
    candidates: &[Point2<f64>],
    people: &[PersonGoals],
    robots: &[Point2<f64>],
    settings: &PlacementSettings,
    dist: impl Fn(Point2<f64>, usize) -> f64,
) -> Vec<Option<RobotTarget>> {
    let goals = people.iter().flat_map(|p| &p.goals).map(|&(g, _)| g + 1).max().unwrap_or(0);
    place_robots_with(candidates, &DistanceTable::new(candidates, goals, dist), people, robots, settings)
}

/// [`place_robots`] with the candidates' distances to the goals from `table` (its rows in
/// the order of `candidates`; every goal of `people` must be one of its columns).
///
/// Why it is fast: the distance from the nearest chosen target to a goal does not depend
/// on whose goal it is, so E[min over robots] summed over people is
/// Σ_g W_g · min(best_g, dist(x, g)) with W_g = Σ_people P(g): one round costs
/// O(candidates × goals), whatever the number of people; the distances themselves are
/// read from the table, not computed; and the greedy re-evaluates a candidate on the goals
/// it can still improve on only (`greedy`).
pub(crate) fn place_robots_with(
    candidates: &[Point2<f64>],
    table: &DistanceTable,
    people: &[PersonGoals],
    robots: &[Point2<f64>],
    settings: &PlacementSettings,
) -> Vec<Option<RobotTarget>> {
    let admissible = admissible_candidates(candidates, people, settings.exclusion_radius_m);
    // Each goal's total probability over people; a goal nobody gives a positive
    // probability weighs 0 and changes no sum.
    let mut weight = vec![0.0; table.goals()];
    for &(g, p) in people.iter().flat_map(|p| &p.goals).filter(|(_, p)| *p > 0.0) {
        assert!(g < table.goals(), "goal {g} is not a column of the distance table ({} goals)", table.goals());
        weight[g] += p;
    }
    let row = |a: usize| table.row(admissible[a]);
    let chosen = greedy_targets(table, &admissible, &weight, robots.len());
    // Who serves whom: every goal of every person is covered by its nearest chosen target,
    // as in the objective E[min over robots]. A target's expected distance is its share of
    // that objective, and it serves the people whose covered goals carry at least
    // `SERVES_MASS` of their probability — so the shares add up to the whole objective.
    let nearest: Vec<Option<usize>> = (0..table.goals())
        .map(|g| {
            (weight[g] > 0.0)
                .then(|| (0..chosen.len()).min_by(|&x, &y| row(chosen[x])[g].total_cmp(&row(chosen[y])[g])))
                .flatten()
        })
        .collect();
    let mut served: Vec<(Vec<usize>, f64)> = vec![(Vec::new(), 0.0); chosen.len()];
    for (pi, person) in people.iter().enumerate() {
        let mut mass = vec![0.0; chosen.len()];
        for &(g, prob) in person.goals.iter().filter(|(_, q)| *q > 0.0) {
            if let Some(t) = nearest[g] {
                mass[t] += prob;
                served[t].1 += prob * row(chosen[t])[g];
            }
        }
        for (t, m) in mass.iter().enumerate() {
            if *m >= SERVES_MASS {
                served[t].0.push(pi);
            }
        }
    }
    // Assign targets to robots: repeatedly the closest remaining robot–target pair, so a
    // robot keeps going where it already heads when the targets barely change.
    let mut result: Vec<Option<RobotTarget>> = vec![None; robots.len()];
    let mut free_targets: Vec<usize> = (0..chosen.len()).collect();
    let mut free_robots: Vec<usize> = (0..robots.len()).collect();
    while !free_targets.is_empty() && !free_robots.is_empty() {
        let mut best_pair = (f64::INFINITY, 0, 0);
        for (ri, &r) in free_robots.iter().enumerate() {
            for (ti, &t) in free_targets.iter().enumerate() {
                let d = nalgebra::distance(&robots[r], &candidates[admissible[chosen[t]]]);
                if d < best_pair.0 {
                    best_pair = (d, ri, ti);
                }
            }
        }
        let (_, ri, ti) = best_pair;
        let (r, t) = (free_robots.swap_remove(ri), free_targets.swap_remove(ti));
        let c = admissible[chosen[t]];
        result[r] = Some(RobotTarget {
            candidate: c,
            target: candidates[c],
            expected_distance_m: served[t].1,
            people: served[t].0.clone(),
        });
    }
    result
}

/// The candidates (indices) outside every person's exclusion disc of `radius` metres.
/// People are bucketed in a hash grid of `radius` cells, so a candidate is checked against
/// the people of the 3 × 3 buckets around it only (anyone within `radius` is there), not
/// against everyone: 1000 people × 13,745 candidates was a tenth of a placement round.
/// A person who is nowhere on the map (a position that is not finite) excludes nothing.
fn admissible_candidates(candidates: &[Point2<f64>], people: &[PersonGoals], radius: f64) -> Vec<usize> {
    let clear = |c: &Point2<f64>, p: &PersonGoals| nalgebra::distance(c, &p.position) >= radius;
    let bucket = |p: &Point2<f64>| ((p.x / radius).floor() as i64, (p.y / radius).floor() as i64);
    if !(radius > 0.0 && radius.is_finite()) {
        return (0..candidates.len()).filter(|&c| people.iter().all(|p| clear(&candidates[c], p))).collect();
    }
    let mut grid: std::collections::HashMap<(i64, i64), Vec<&PersonGoals>> = Default::default();
    for p in people.iter().filter(|p| p.position.x.is_finite() && p.position.y.is_finite()) {
        grid.entry(bucket(&p.position)).or_default().push(p);
    }
    (0..candidates.len())
        .filter(|&c| {
            let (bx, by) = bucket(&candidates[c]);
            (bx - 1..=bx + 1).all(|x| {
                (by - 1..=by + 1)
                    .all(|y| grid.get(&(x, y)).is_none_or(|near| near.iter().all(|p| clear(&candidates[c], p))))
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line_candidates(n: usize) -> Vec<Point2<f64>> {
        (0..n).map(|i| Point2::new(i as f64, 0.0)).collect()
    }

    #[test]
    fn eq9_by_hand_and_exclusion() {
        let goals = [Point2::new(0.0, 0.0), Point2::new(10.0, 0.0)];
        let person = PersonGoals { position: Point2::new(5.0, 0.0), goals: vec![(0, 0.25), (1, 0.75)] };
        let d = |x: Point2<f64>, g: usize| nalgebra::distance(&x, &goals[g]);
        // At x = 8: 0.25·8 + 0.75·2 = 3.5.
        assert_eq!(placement_cost(Point2::new(8.0, 0.0), &person, 1.5, d), Some(3.5));
        // 1.4 m from the person: infinite.
        assert_eq!(placement_cost(Point2::new(6.4, 0.0), &person, 1.5, d), None);
    }

    #[test]
    fn single_robot_goes_to_the_weighted_optimum() {
        // Candidates 0..=10 on a line, goals at 0 (p 0.25) and 10 (p 0.75): the cost
        // 0.25x + 0.75(10−x) falls with x, so the optimum is x = 10 — unless the person
        // stands there: then the nearest admissible point, 8 (|8−10| = 2 ≥ 1.5; 9 is 1 m away).
        let goals = [Point2::new(0.0, 0.0), Point2::new(10.0, 0.0)];
        let d = |x: Point2<f64>, g: usize| nalgebra::distance(&x, &goals[g]);
        let c = line_candidates(11);
        let s = PlacementSettings::default();
        let far = PersonGoals { position: Point2::new(3.0, 5.0), goals: vec![(0, 0.25), (1, 0.75)] };
        let t = place_robots(&c, &[far], &[Point2::new(0.0, 0.0)], &s, d);
        assert_eq!(t[0].as_ref().unwrap().target, Point2::new(10.0, 0.0));
        assert!((t[0].as_ref().unwrap().expected_distance_m - 2.5).abs() < 1e-12);
        let near = PersonGoals { position: Point2::new(10.0, 0.0), goals: vec![(0, 0.25), (1, 0.75)] };
        let t = place_robots(&c, &[near], &[Point2::new(0.0, 0.0)], &s, d);
        assert_eq!(t[0].as_ref().unwrap().target, Point2::new(8.0, 0.0));
    }

    #[test]
    fn two_robots_cover_two_goals() {
        // Equal goals at both ends: one robot alone sits anywhere (cost 5 everywhere), the
        // second one must take the other end, so that E[min] = 0.
        let goals = [Point2::new(0.0, 0.0), Point2::new(10.0, 0.0)];
        let d = |x: Point2<f64>, g: usize| nalgebra::distance(&x, &goals[g]);
        let c = line_candidates(11);
        let person = PersonGoals { position: Point2::new(5.0, 8.0), goals: vec![(0, 0.5), (1, 0.5)] };
        let robots = [Point2::new(1.0, 0.0), Point2::new(9.0, 0.0)];
        let t = place_robots(&c, &[person], &robots, &PlacementSettings::default(), d);
        let a = t[0].as_ref().unwrap().target;
        let b = t[1].as_ref().unwrap().target;
        assert_ne!(a, b);
        let mut ends = [a.x, b.x];
        ends.sort_by(f64::total_cmp);
        assert_eq!(ends, [0.0, 10.0]);
        // And each robot took the end nearer to it.
        assert_eq!(a.x, 0.0);
        // Each covers half of the person's probability: both serve, and E[min] = 0.
        for r in &t {
            let r = r.as_ref().unwrap();
            assert_eq!(r.people, vec![0]);
            assert_eq!(r.expected_distance_m, 0.0);
        }
    }

    /// The straightforward O(candidates × people × goals) greedy this module replaced:
    /// the reference the fast one must agree with.
    fn reference_targets(
        candidates: &[Point2<f64>],
        people: &[PersonGoals],
        robots: usize,
        settings: &PlacementSettings,
        dist: impl Fn(Point2<f64>, usize) -> f64,
    ) -> Vec<usize> {
        let admissible: Vec<usize> = (0..candidates.len())
            .filter(|&c| {
                people.iter().all(|p| nalgebra::distance(&candidates[c], &p.position) >= settings.exclusion_radius_m)
            })
            .collect();
        let mut best: Vec<Vec<f64>> = people.iter().map(|p| vec![f64::INFINITY; p.goals.len()]).collect();
        let mut chosen = Vec::new();
        for _ in 0..robots {
            let mut pick: Option<(f64, usize)> = None;
            for (a, &c) in admissible.iter().enumerate() {
                if chosen.contains(&a) {
                    continue;
                }
                let mut objective = 0.0;
                for (pi, person) in people.iter().enumerate() {
                    for (k, &(g, prob)) in person.goals.iter().enumerate() {
                        objective += prob * best[pi][k].min(dist(candidates[c], g));
                    }
                }
                if pick.is_none_or(|(o, _)| objective < o - 1e-12) {
                    pick = Some((objective, a));
                }
            }
            let Some((_, a)) = pick else { break };
            chosen.push(a);
            for (pi, person) in people.iter().enumerate() {
                for (k, &(g, _)) in person.goals.iter().enumerate() {
                    best[pi][k] = best[pi][k].min(dist(candidates[admissible[a]], g));
                }
            }
        }
        let mut targets: Vec<usize> = chosen.iter().map(|&a| admissible[a]).collect();
        targets.sort();
        targets
    }

    #[test]
    fn fast_greedy_picks_the_same_targets_as_the_reference() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for _ in 0..100 {
            let goals: Vec<Point2<f64>> = (0..rng.random_range(1..40))
                .map(|_| Point2::new(rng.random_range(0.0..20.0), rng.random_range(0.0..20.0)))
                .collect();
            let candidates: Vec<Point2<f64>> =
                (0..60).map(|i| Point2::new((i % 10) as f64 * 2.0 + 0.5, (i / 10) as f64 * 3.0 + 0.5)).collect();
            let people: Vec<PersonGoals> = (0..rng.random_range(1..6))
                .map(|_| {
                    let raw: Vec<f64> = goals.iter().map(|_| rng.random_range(0.0..1.0)).collect();
                    let sum: f64 = raw.iter().sum();
                    PersonGoals {
                        position: Point2::new(rng.random_range(0.0..20.0), rng.random_range(0.0..20.0)),
                        goals: raw.iter().enumerate().map(|(g, r)| (g, r / sum)).collect(),
                    }
                })
                .collect();
            let d = |x: Point2<f64>, g: usize| nalgebra::distance(&x, &goals[g]);
            let robots: Vec<Point2<f64>> = (0..rng.random_range(1..24)).map(|i| Point2::new(i as f64, 0.0)).collect();
            let s = PlacementSettings::default();
            let mut fast: Vec<usize> =
                place_robots(&candidates, &people, &robots, &s, d).iter().flatten().map(|t| t.candidate).collect();
            fast.sort();
            assert_eq!(fast, reference_targets(&candidates, &people, robots.len(), &s, d));
        }
    }

    #[test]
    fn bucketed_exclusion_equals_checking_everyone() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for _ in 0..50 {
            let radius = rng.random_range(0.3..3.0);
            // Coordinates on both sides of 0 and on bucket edges (multiples of the radius).
            let point = |rng: &mut rand_chacha::ChaCha8Rng| {
                let edge = rng.random_bool(0.3);
                let v = |rng: &mut rand_chacha::ChaCha8Rng| {
                    if edge {
                        f64::from(rng.random_range(-8..8)) * radius
                    } else {
                        rng.random_range(-10.0..10.0)
                    }
                };
                Point2::new(v(rng), v(rng))
            };
            let candidates: Vec<Point2<f64>> = (0..200).map(|_| point(&mut rng)).collect();
            let people: Vec<PersonGoals> = (0..rng.random_range(0..30))
                .map(|_| PersonGoals { position: point(&mut rng), goals: vec![] })
                .collect();
            let brute: Vec<usize> = (0..candidates.len())
                .filter(|&c| people.iter().all(|p| nalgebra::distance(&candidates[c], &p.position) >= radius))
                .collect();
            assert_eq!(admissible_candidates(&candidates, &people, radius), brute);
        }
    }

    #[test]
    fn no_admissible_candidate() {
        let c = line_candidates(3);
        let person = PersonGoals { position: Point2::new(1.0, 0.0), goals: vec![(0, 1.0)] };
        let t = place_robots(&c, &[person], &[Point2::origin()], &PlacementSettings::default(), |_, _| 1.0);
        assert_eq!(t, vec![None]);
    }
}
