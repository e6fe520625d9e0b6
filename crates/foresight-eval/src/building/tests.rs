use super::*;
use crate::methods::{Method, ObjectsMethod, TrajectoryHmm};
use crate::testutil::corridor_scenario;
use crate::Floor;
use foresight_core::building::{BuildingLevel, Portal, PortalKind, PortalStop};
use foresight_core::model::TransitionCounts;
use foresight_core::trajectory::{TimedPose, Trajectory};
use rand::SeedableRng;
use std::sync::Arc;

const OBJECTS: [(&str, f64); 5] = [("bed", 3.0), ("sofa", 9.0), ("table", 15.0), ("bed", 21.0), ("sofa", 27.0)];

fn behaviour() -> Behaviour {
    let mut c = TransitionCounts::new();
    for (a, _) in OBJECTS {
        for (b, _) in OBJECTS {
            if a != b {
                c.add(a, b, 1);
            }
        }
    }
    Behaviour::new(&c)
}

/// A building walk as the one-level benchmark's trajectory (one level: local = global).
fn as_trajectory(w: &BuildingWalk) -> Trajectory {
    let poses = w.poses.iter().enumerate().map(|(t, (_, pose))| TimedPose { t: t as f64, pose: *pose }).collect();
    Trajectory { id: String::new(), start_object: Some(w.start_object), goal_object: w.goal_object, poses }
}

#[test]
fn on_one_level_the_baselines_across_levels_are_the_one_level_ones() {
    let b = Building::single(Arc::new(corridor_scenario(&OBJECTS)));
    let floor = Floor::new("corridor", corridor_scenario(&OBJECTS));
    let bench = BuildingBench::new(&b);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let (walks, skipped) = bench.sample_walks(&behaviour(), 12, &HashSet::new(), &mut rng);
    assert_eq!((walks.len(), skipped), (12, 0));
    let trajectories: Vec<Trajectory> = walks.iter().map(as_trajectory).collect();
    let objects = ObjectsMethod { observed: true }.prepare(&floor, &[]);
    let unobserved = ObjectsMethod { observed: false }.prepare(&floor, &[]);
    let hmm = TrajectoryHmm::default().prepare(&floor, &trajectories);
    let plane = SideBySide::new(&b);
    let chains = bench.chains(&plane, &walks);
    let predictor = Predictor::new(&bench, &walks);
    for (walk, t) in walks.iter().zip(&trajectories) {
        let observations = t.observations();
        assert_eq!(observations.len(), walk.observed().len());
        let want_objects = objects.predict(Some(walk.start_object), &observations);
        let want_unobserved = unobserved.predict(None, &observations);
        let want_hmm = hmm.predict(None, &observations);
        let placed: Vec<Point2<f64>> = walk.observed().iter().map(|(l, p)| plane.place(*l, p.position())).collect();
        for (i, ((level, pose), got_hmm)) in walk.observed().iter().zip(chains.posteriors(&placed)).enumerate() {
            let got = predictor.predict(walk, &predictor.walk_priors(walk), *level, pose, got_hmm);
            let of = |method: &str| &got[METHODS.iter().position(|m| *m == method).expect("a method")];
            for (method, want) in [
                ("objects-building", &want_objects[i]),
                ("objects-building-unobserved", &want_unobserved[i]),
                ("trajectory-hmm", &want_hmm[i]),
            ] {
                assert_eq!(of(method).len(), want.len());
                for (g, w) in of(method).iter().zip(want) {
                    assert!((g - w).abs() < 1e-12, "{method} at pose {i}: {g} vs {w}");
                }
            }
        }
    }
}

/// Two corridors, the beds on the lower, the sofas and the table on the upper, a lift at
/// x = 1 m (a ride costs 6 m of walking).
fn two_levels() -> Building {
    let level = |name: &str, elevation: f64, keep: &dyn Fn(&str) -> bool| {
        let objects: Vec<(&str, f64)> = OBJECTS.iter().copied().filter(|(c, _)| keep(c)).collect();
        let s = corridor_scenario(&objects);
        BuildingLevel { name: name.into(), elevation, scenario: Arc::new(s) }
    };
    let levels = vec![level("L0", 0.0, &|c| c == "bed"), level("L1", 4.0, &|c| c != "bed")];
    let stop = |level| PortalStop { level, position: Point2::new(1.0, 1.0) };
    let lift = Portal {
        name: "lift".into(),
        kind: PortalKind::Lift,
        stops: vec![stop(0), stop(1)],
        board_cost_m: 5.0,
        per_level_cost_m: 1.0,
    };
    let model = corridor_scenario(&OBJECTS).model;
    Building::new(levels, vec![lift], &model).unwrap()
}

#[test]
fn a_walk_across_levels_walks_the_buildings_path_to_the_nearest_object_of_its_class() {
    let b = two_levels();
    let bench = BuildingBench::new(&b);
    let objects = &bench.objects.objects;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let (walks, _) = bench.sample_walks(&behaviour(), 20, &HashSet::new(), &mut rng);
    let across: Vec<&BuildingWalk> = walks.iter().filter(|w| w.cross_level).collect();
    assert!(!across.is_empty() && across.len() < walks.len(), "{} of {}", across.len(), walks.len());
    for w in &walks {
        let (from, to) = (&objects[w.start_object], &objects[w.goal_object]);
        assert_eq!((w.start_region, w.goal_region), (from.region, to.region));
        assert_eq!(w.cross_level, from.level != to.level);
        // Every object of the goal's class in another region is at least as far.
        let start = goals::at(&b, from.level, from.cell.unwrap());
        let lengths = bench.objects.observe(&b, from.level, &start);
        let own = lengths[w.goal_object].unwrap().length_m;
        for (o, other) in objects.iter().enumerate() {
            if other.class == to.class && other.region != from.region {
                assert!(lengths[o].unwrap().length_m >= own, "object {o} is nearer than the goal");
            }
        }
        // The poses walk that length: one metre apart on each level, the ride between.
        let (first, last) = (w.poses.first().unwrap(), w.poses.last().unwrap());
        assert_eq!((first.0, last.0), (from.level, to.level));
        let walked: f64 = w
            .poses
            .windows(2)
            .filter(|p| p[0].0 == p[1].0)
            .map(|p| (p[1].1.position() - p[0].1.position()).norm())
            .sum();
        let ride = if w.cross_level { 6.0 } else { 0.0 };
        // Per level, the resampled walk stops within a metre short of the leg's end.
        let legs = if w.cross_level { 2.0 } else { 1.0 };
        assert!(walked + ride <= own + 0.01 && walked + ride >= own - legs * 1.0 - 0.2, "{walked} + {ride} vs {own}");
    }
    let report = bench.evaluate(&walks, &walks, 0);
    for method in METHODS {
        let n = report.scores[method]["building"].predictions;
        assert_eq!(n as usize, walks.iter().map(|w| w.observed().len()).sum::<usize>(), "{method}");
    }
}
