use super::*;

/// Goals on a line at x = 0, 10, 20, …; straight-line distances.
struct Line(Vec<f64>);

impl TravelDistances for Line {
    fn to_goal(&self, from: Point2<f64>, g: usize) -> f64 {
        nalgebra::distance(&from, &Point2::new(self.0[g], 0.0))
    }
    fn goal_to_goal(&self, h: usize, g: usize) -> f64 {
        (self.0[h] - self.0[g]).abs()
    }
    fn goal_point(&self, g: usize) -> Option<Point2<f64>> {
        Some(Point2::new(self.0[g], 0.0))
    }
}

fn walker(x: f64, goals: &[(usize, f64)], line: &Line, speed: f64) -> ArrivalForecast {
    let position = Point2::new(x, 0.0);
    let path_m: Vec<f64> = goals.iter().map(|&(g, _)| line.to_goal(position, g)).collect();
    ArrivalForecast {
        position,
        level: 0,
        goals: goals.iter().zip(&path_m).map(|(&(g, p), &d)| (g, p, d / speed)).collect(),
        path_m,
        followable: true,
        walking: true,
        dwell_s: 0.0,
    }
}

fn waiting(g: usize, line: &Line) -> ArrivalForecast {
    ArrivalForecast::arrived(TravelDistances::goal_point(line, g).unwrap(), g)
}

#[test]
fn the_person_who_has_arrived_is_served_before_one_still_walking() {
    // Goals at 0, 10, 20, 30. One person waits at 30 (T = 0); another walks to 0 and
    // arrives in 50 s. The lone robot at 15 goes to the one waiting: by hand, the gain
    // there is 1 · (300 − 15) = 285, at goal 0 for the walker e^(−50/30) · 300 = 56.7.
    let line = Line(vec![0.0, 10.0, 20.0, 30.0]);
    let people = [waiting(3, &line), walker(50.0, &[(0, 1.0)], &line, 1.0)];
    let t = place_for_latency(&people, &[Point2::new(15.0, 0.0)], &line, &LatencySettings::default());
    assert_eq!(t[0].waypoint, Waypoint::Goal(3));
    assert_eq!(t[0].target, Point2::new(30.0, 0.0));
    assert!((t[0].expected_latency_s - 15.0).abs() < 1e-9, "{t:?}");
    assert_eq!(t[0].people, vec![0]);
}

#[test]
fn a_lone_robot_does_not_park_between_two_people_who_wait() {
    // Two people wait at 0 and 20; the robot stands at 10, on goal 1 between them.
    // Eq. 9 (and any sum of distances) keeps it there, 10 m from both, serving nobody;
    // it must drive to one of them (each 10 s away; the lower goal on the tie).
    let line = Line(vec![0.0, 10.0, 20.0]);
    let people = [waiting(0, &line), waiting(2, &line)];
    let t = place_for_latency(&people, &[Point2::new(10.0, 0.0)], &line, &LatencySettings::default());
    assert_eq!(t[0].waypoint, Waypoint::Goal(0));
    assert_eq!(t[0].people, vec![0]);
}

#[test]
fn a_sharp_belief_is_committed_to_and_a_flat_one_hedged_by_following() {
    // Goals at 0 and 20; the person at 10 walks at 1 m/s (10 s to either); the robot at
    // 10, 3 m off the line. Sharp (0.95 to goal 1): the robot drives to goal 1 (10.4 m,
    // 0.4 s late), far better than following (3 m + 10 m: 3 s late).
    let line = Line(vec![0.0, 20.0]);
    let robot = [Point2::new(10.0, 3.0)];
    let s = LatencySettings::default();
    let sharp = walker(10.0, &[(0, 0.05), (1, 0.95)], &line, 1.0);
    let t = place_for_latency(&[sharp], &robot, &line, &s);
    assert_eq!(t[0].waypoint, Waypoint::Goal(1));
    // Flat (0.5 / 0.5): at a goal, half the time 20 s away; following, 3 s late for
    // either: it follows, sent to the walking person's position; a standing person
    // it waits for 1.5 m away.
    let mut flat = walker(10.0, &[(0, 0.5), (1, 0.5)], &line, 1.0);
    let t = place_for_latency(std::slice::from_ref(&flat), &robot, &line, &s);
    assert_eq!(t[0].waypoint, Waypoint::Follow(0));
    assert_eq!(t[0].target, Point2::new(10.0, 0.0));
    flat.walking = false;
    let t = place_for_latency(&[flat], &robot, &line, &s);
    assert_eq!(t[0].waypoint, Waypoint::Follow(0));
    assert!((nalgebra::distance(&t[0].target, &Point2::new(10.0, 0.0)) - 1.5).abs() < 1e-9);
    // Trailing a standing person from 1.5 m: 3 s to reach them, then 1.5 + 10 m behind
    // them, 4.5 s after their arrival at either goal (a goal: 0.4 s or 20.4 s).
    let weight = (-10.0f64 / 30.0).exp();
    assert!((t[0].expected_latency_s - weight * 4.5).abs() < 1e-9, "{t:?}");
}

#[test]
fn while_a_person_dwells_a_second_robot_waits_at_their_likely_goal() {
    // Goals at 0 and 20; a person stands at 10 for another 20 s, then walks 10 s to
    // goal 1 (0.7) or goal 0 (0.3). Robot 0 stands beside them, robot 1 at 5. By hand:
    // robot 0 following is 1.5 s late at either goal; robot 1 can reach goal 1 (15 m) in
    // 15 s < 30 s: on time. The first pick is robot 0 following (its gain over nobody is
    // the largest), then robot 1 goes to goal 1, turning its 1.5 s into 0 (robot 1 at
    // goal 0 would only gain 0.3 · 1.5).
    let line = Line(vec![0.0, 20.0]);
    let mut dwelling = walker(10.0, &[(0, 0.3), (1, 0.7)], &line, 1.0);
    dwelling.walking = false;
    dwelling.dwell_s = 20.0;
    for g in &mut dwelling.goals {
        g.2 += 20.0;
    }
    let robots = [Point2::new(11.5, 0.0), Point2::new(5.0, 0.0)];
    let t = place_for_latency(&[dwelling], &robots, &line, &LatencySettings::default());
    assert_eq!(t[0].waypoint, Waypoint::Follow(0));
    assert_eq!(t[1].waypoint, Waypoint::Goal(1));
    let w = (-30.0f64 / 30.0).exp();
    assert!((t[0].expected_latency_s - w * 0.3 * 1.5).abs() < 1e-9, "{t:?}");
    assert!(t[1].expected_latency_s.abs() < 1e-9, "{t:?}");
}

#[test]
fn a_robot_already_at_the_right_goal_stays() {
    let line = Line(vec![0.0, 20.0]);
    let people = [walker(12.0, &[(0, 0.2), (1, 0.8)], &line, 1.0)];
    let t = place_for_latency(&people, &[Point2::new(20.0, 0.0)], &line, &LatencySettings::default());
    assert_eq!(t[0].waypoint, Waypoint::Goal(1));
    assert_eq!(t[0].target, Point2::new(20.0, 0.0));
}

#[test]
fn two_robots_split_two_arrivals_and_a_third_is_not_sent_twice() {
    // Two people wait at 0 and 30; robots at 5, 25 and 29. Robot 2 (1 m away, gain
    // 299) takes goal 3, robot 0 (gain 295) goal 0; robot 1 would be later than both
    // at either, gains nothing and stays.
    let line = Line(vec![0.0, 10.0, 20.0, 30.0]);
    let people = [waiting(0, &line), waiting(3, &line)];
    let robots = [Point2::new(5.0, 0.0), Point2::new(25.0, 0.0), Point2::new(29.0, 0.0)];
    let t = place_for_latency(&people, &robots, &line, &LatencySettings::default());
    assert_eq!(t[0].waypoint, Waypoint::Goal(0));
    assert_eq!(t[2].waypoint, Waypoint::Goal(3));
    assert_eq!(t[1].waypoint, Waypoint::Stay);
    assert_eq!(t[1].target, robots[1]);
    assert!((t[0].expected_latency_s - 5.0).abs() < 1e-9);
    assert!((t[2].expected_latency_s - 1.0).abs() < 1e-9);
    assert_eq!((t[0].people.clone(), t[2].people.clone()), (vec![0], vec![1]));
}

#[test]
fn the_greedy_matches_exhaustive_search_on_one_robot() {
    // One robot: the greedy's single pick is the (person, waypoint) of largest
    // decrease of the objective, checked against every one evaluated directly.
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let line = Line((0..6).map(|i| f64::from(i) * 7.0).collect());
    for _ in 0..200 {
        let people: Vec<ArrivalForecast> = (0..rng.random_range(1..5))
            .map(|_| {
                let raw: Vec<f64> = (0..6).map(|_| rng.random_range(0.0..1.0)).collect();
                let sum: f64 = raw.iter().sum();
                let goals: Vec<(usize, f64)> = raw.iter().enumerate().map(|(g, r)| (g, r / sum)).collect();
                walker(rng.random_range(0.0..35.0), &goals, &line, rng.random_range(0.6..1.4))
            })
            .collect();
        let robot = Point2::new(rng.random_range(0.0..35.0), rng.random_range(-3.0..3.0));
        let s = LatencySettings::default();
        let t = place_for_latency(&people, &[robot], &line, &s);
        let at = RobotAt::new(&RobotStart::on_map(robot), &(0..6).collect::<Vec<_>>(), &people, &line);
        // The decrease of the objective when the robot serves person k from w.
        let gain = |k: usize, w: Waypoint| -> f64 {
            let f = &people[k];
            f.goals
                .iter()
                .zip(&f.path_m)
                .map(|(&(goal, p, eta_s), &path_m)| {
                    let weight = p * (-eta_s / s.horizon_s).exp();
                    let term = Term { person: k, goal, probability: p, weight, eta_s, path_m };
                    let l = latency(&at, w, &term, &people, &line, &s);
                    term.weight * (UNSERVED_S - l).max(0.0)
                })
                .sum()
        };
        let options: Vec<(usize, Waypoint)> = (0..people.len())
            .flat_map(|k| (0..6).map(Waypoint::Goal).chain([Waypoint::Follow(k)]).map(move |w| (k, w)))
            .collect();
        let most = options.iter().map(|&(k, w)| gain(k, w)).fold(0.0, f64::max);
        let picked = match t[0].waypoint {
            Waypoint::Follow(k) => gain(k, t[0].waypoint),
            Waypoint::Goal(_) => (0..people.len()).map(|k| gain(k, t[0].waypoint)).fold(0.0, f64::max),
            Waypoint::Stay => panic!("no waypoint: {:?}", t[0]),
        };
        assert!((picked - most).abs() < 1e-9 * most.max(1.0), "{:?}: {picked} vs {most}", t[0].waypoint);
    }
}

/// The plain greedy the lazy one must agree with: every (robot, person, waypoint)
/// re-evaluated at every pick. Returns each robot's waypoint.
fn plain_greedy(
    people: &[ArrivalForecast],
    robots: &[Point2<f64>],
    line: &impl TravelDistances,
    goals: usize,
) -> Vec<Option<Waypoint>> {
    let s = LatencySettings::default();
    let terms: Vec<Term> = people
        .iter()
        .enumerate()
        .flat_map(|(k, f)| {
            f.goals.iter().zip(&f.path_m).map(move |(&(goal, p, eta_s), &path_m)| Term {
                person: k,
                goal,
                probability: p,
                weight: p * (-eta_s / s.horizon_s).exp(),
                eta_s,
                path_m,
            })
        })
        .collect();
    let at: Vec<RobotAt> = robots
        .iter()
        .map(|&r| RobotAt::new(&RobotStart::on_map(r), &(0..goals).collect::<Vec<_>>(), people, line))
        .collect();
    let mut best = vec![UNSERVED_S; terms.len()];
    let mut chosen = vec![None; robots.len()];
    for _ in 0..robots.len() {
        let mut pick: Option<(f64, usize, usize, Waypoint)> = None;
        for r in (0..robots.len()).filter(|&r| chosen[r].is_none()) {
            for (k, f) in people.iter().enumerate() {
                let ways = f.goals.iter().map(|g| Waypoint::Goal(g.0)).chain([Waypoint::Follow(k)]);
                for w in ways {
                    let gain: f64 = (0..terms.len())
                        .filter(|&j| terms[j].person == k)
                        .map(|j| {
                            let l = latency(&at[r], w, &terms[j], people, line, &s);
                            terms[j].weight * (best[j] - l).max(0.0)
                        })
                        .sum();
                    if gain > 0.0 && pick.is_none_or(|(g, ..)| gain > g) {
                        pick = Some((gain, r, k, w));
                    }
                }
            }
        }
        let Some((_, r, k, w)) = pick else { break };
        chosen[r] = Some(w);
        for j in (0..terms.len()).filter(|&j| terms[j].person == k) {
            best[j] = best[j].min(latency(&at[r], w, &terms[j], people, line, &s));
        }
    }
    chosen
}

/// Random people on `line` (a third of them waiting at a goal, the rest walking to up to
/// three goals) and robots near it: the instances the greedy's tests draw.
fn random_instance(
    rng: &mut impl rand::Rng,
    line: &Line,
    people: usize,
    robots: usize,
) -> (Vec<ArrivalForecast>, Vec<Point2<f64>>) {
    let people: Vec<ArrivalForecast> = (0..rng.random_range(1..people))
        .map(|_| {
            if rng.random_bool(0.3) {
                return waiting(rng.random_range(0..8), line);
            }
            let raw: Vec<f64> = (0..3).map(|_| rng.random_range(0.01..1.0)).collect();
            let sum: f64 = raw.iter().sum();
            let mut goals: Vec<(usize, f64)> = raw.iter().map(|r| (rng.random_range(0..8), r / sum)).collect();
            goals.sort_by_key(|g| g.0);
            goals.dedup_by_key(|g| g.0);
            walker(rng.random_range(0.0..35.0), &goals, line, rng.random_range(0.6..1.4))
        })
        .collect();
    let robots: Vec<Point2<f64>> = (0..rng.random_range(1..robots))
        .map(|_| Point2::new(rng.random_range(0.0..35.0), rng.random_range(-2.0..2.0)))
        .collect();
    (people, robots)
}

/// [`Line`]'s goals with every drive between two goals free: distances that break the
/// triangle inequality (as a site's quantised fields may, by a tolerance), so that the
/// nearest way to a goal's arrival can be through another goal.
struct Shortcuts(Line);

impl TravelDistances for Shortcuts {
    fn to_goal(&self, from: Point2<f64>, g: usize) -> f64 {
        self.0.to_goal(from, g)
    }
    fn goal_to_goal(&self, _: usize, _: usize) -> f64 {
        0.0
    }
    fn goal_point(&self, g: usize) -> Option<Point2<f64>> {
        TravelDistances::goal_point(&self.0, g)
    }
}

#[test]
fn the_first_bound_of_a_pair_is_at_least_its_best_gain() {
    let line = Line((0..8).map(|i| f64::from(i) * 5.0).collect());
    bound_holds(&line, &line);
    bound_holds(&line, &Shortcuts(Line(line.0.clone())));
}

fn bound_holds(line: &Line, travel: &impl TravelDistances) {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let s = LatencySettings::default();
    let mut pairs = 0;
    for _ in 0..300 {
        let (people, robots) = random_instance(&mut rng, line, 7, 9);
        let (terms, of_person) = terms_of(&people, &s);
        let starts: Vec<RobotStart> = robots.iter().map(|&r| RobotStart::on_map(r)).collect();
        let at = RobotAt::all(&starts, &terms, &people, travel);
        for r in &at {
            for (k, person) in people.iter().enumerate() {
                let goals = of_person[k].clone().map(|j| Waypoint::Goal(terms[j].goal));
                let waypoints: Vec<Waypoint> = goals.chain(person.followable.then_some(Waypoint::Follow(k))).collect();
                let mine = &terms[of_person[k].clone()];
                // The exact gain of each waypoint, with the reference latency.
                let best = waypoints
                    .iter()
                    .map(|&w| {
                        mine.iter()
                            .map(|t| t.weight * (UNSERVED_S - latency(r, w, t, &people, travel, &s)).max(0.0))
                            .sum::<f64>()
                    })
                    .fold(0.0, f64::max);
                let drives: Vec<Vec<f64>> = waypoints
                    .iter()
                    .map(|w| match *w {
                        Waypoint::Goal(h) => {
                            mine.iter().map(|t| travel.goal_to_goal(h, t.goal) / s.robot_speed_mps).collect()
                        }
                        _ => Vec::new(),
                    })
                    .collect();
                let tables = BoundTables::of(&waypoints, mine, &drives);
                let bound = gain_bound(r, &waypoints, mine, &tables, &people, k, &s);
                assert!(bound >= best, "bound {bound} below the gain {best}");
                pairs += 1;
            }
        }
    }
    assert!(pairs > 1000, "{pairs}");
}

/// The waypoint [`place_for_latency`] gives each robot (`None`: it stays).
fn lazy_picks(
    people: &[ArrivalForecast],
    robots: &[Point2<f64>],
    travel: &impl TravelDistances,
) -> Vec<Option<Waypoint>> {
    place_for_latency(people, robots, travel, &LatencySettings::default())
        .iter()
        .map(|t| (t.waypoint != Waypoint::Stay).then_some(t.waypoint))
        .collect()
}

#[test]
fn the_lazy_greedy_picks_what_the_plain_greedy_picks() {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
    let line = Line((0..8).map(|i| f64::from(i) * 5.0).collect());
    for n in 0..300 {
        // Small instances and some with more people than robots and robots than people.
        let (people, robots) =
            if n < 200 { random_instance(&mut rng, &line, 7, 9) } else { random_instance(&mut rng, &line, 14, 16) };
        assert_eq!(lazy_picks(&people, &robots, &line), plain_greedy(&people, &robots, &line, 8));
        let shortcuts = Shortcuts(Line(line.0.clone()));
        assert_eq!(lazy_picks(&people, &robots, &shortcuts), plain_greedy(&people, &robots, &shortcuts, 8));
    }
}

#[test]
fn settings_are_validated_by_name() {
    assert!(LatencySettings::default().validate().is_ok());
    let e = LatencySettings { horizon_s: 0.0, ..Default::default() }.validate().unwrap_err();
    assert_eq!(e.name, "horizon_s");
    let e = LatencySettings { robot_speed_mps: f64::NAN, ..Default::default() }.validate().unwrap_err();
    assert_eq!(e.name, "robot_speed_mps");
    let e = LatencySettings { follow_distance_m: -1.0, ..Default::default() }.validate().unwrap_err();
    assert_eq!(e.name, "follow_distance_m");
}
