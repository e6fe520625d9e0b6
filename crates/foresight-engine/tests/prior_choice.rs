//! The prior choice of online learning: the engine scores the configured model and the
//! learned posterior on each finished walk and predicts with the posterior only once it
//! has predicted the site's walks better, by the margin.

mod common;

use common::{demo, seen};
use foresight_core::geometry::Pose;
use foresight_core::model::TransitionCounts;
use foresight_core::regions::RegionId;
use foresight_core::scenario::Scenario;
use foresight_core::tracking::{InteractionObs, InteractionTarget, Observation, Stamp};
use foresight_engine::{Engine, EngineSettings, LearningSettings, PriorInUse, SiteLearning};
use nalgebra::Point2;
use std::sync::Arc;

const START: Stamp = 1_800_000_000.0;

/// Two regions far apart and a third, each with classes the others lack: (a, b, c).
fn three_regions(s: &Scenario) -> (usize, usize, usize) {
    let disjoint = |x: usize, y: usize| s.regions[x].classes.iter().all(|c| !s.regions[y].classes.contains(c));
    let far = |x: usize, y: usize| nalgebra::distance(&s.regions[x].center, &s.regions[y].center) > 4.0;
    let n = s.regions.len();
    for a in 0..n {
        for b in 0..n {
            for c in 0..n {
                if a != b && b != c && a != c && disjoint(a, b) && disjoint(a, c) && disjoint(b, c) && far(a, b) {
                    return (a, b, c);
                }
            }
        }
    }
    panic!("the demo has three regions of distinct classes");
}

/// Points 1 m apart along the shortest path between two regions' goal cells (a walk at
/// 1 m/s, one detection a second).
fn path(s: &Scenario, from: usize, to: usize) -> Vec<Point2<f64>> {
    let cell = |r: usize| s.grid.nearest_free(s.regions[r].center, 2.0).unwrap();
    let (_, cells) = foresight_core::astar::astar(&s.grid, cell(from), cell(to)).unwrap();
    let mut points: Vec<Point2<f64>> = Vec::new();
    for p in cells.into_iter().map(|c| s.grid.center(c)) {
        if points.last().is_none_or(|q| nalgebra::distance(q, &p) >= 1.0) {
            points.push(p);
        }
    }
    points
}

struct Site {
    engine: Engine,
    scenario: Arc<Scenario>,
    t: Stamp,
}

impl Site {
    fn used(&mut self, region: usize) {
        let object = self.scenario.objects[self.scenario.regions[region].objects[0]].id.clone();
        self.engine.observe(Observation::Interaction(InteractionObs {
            stamp: self.t,
            sensor_id: "cam".into(),
            person_id: "p1".into(),
            target: InteractionTarget::Object(object),
        }));
        self.engine.round(self.t);
    }

    /// Walks from `from` to `to` one cell a second with a round each step, then uses an
    /// object there. Returns the beliefs of the walk.
    fn walk(&mut self, from: usize, to: usize) -> Vec<(Pose, Vec<f64>)> {
        let points = path(&self.scenario, from, to);
        let mut beliefs = Vec::new();
        for w in points.windows(2) {
            self.t += 1.0;
            let yaw = (w[1].y - w[0].y).atan2(w[1].x - w[0].x);
            self.engine.observe(seen("p1", self.t, w[0], yaw));
            let round = self.engine.round(self.t);
            beliefs.extend(round.beliefs.iter().map(|b| (b.pose, b.belief.probabilities())));
        }
        self.t += 1.0;
        self.engine.observe(seen("p1", self.t, *points.last().unwrap(), 0.0));
        self.used(to);
        beliefs
    }
}

/// A site whose learned counts were loaded with 500 transitions from each of a's and b's
/// classes to `towards`'s classes, and whose person starts at a.
fn site(towards: impl Fn(usize) -> usize) -> (Site, (usize, usize, usize)) {
    let scenario = demo();
    let (a, b, c) = three_regions(&scenario);
    let mut counts = TransitionCounts::new();
    for from in [a, b] {
        for x in &scenario.regions[from].classes {
            for y in &scenario.regions[towards(from)].classes {
                counts.add(x, y, 500);
            }
        }
    }
    let mut learning = SiteLearning::new(TransitionCounts::new(), 1.0, LearningSettings::default()).unwrap();
    learning.set_observed(counts);
    let engine = Engine::with_learning(
        Arc::new(foresight_core::building::Building::single(scenario.clone())),
        EngineSettings::default(),
        learning,
    );
    let mut s = Site { engine, scenario, t: START };
    s.engine.observe(seen("p1", s.t, path(&s.scenario, a, b)[0], 0.0));
    s.used(a);
    (s, (a, b, c))
}

fn prior_in_use(s: &Site) -> Option<PriorInUse> {
    s.engine.counters().learning.prior
}

#[test]
fn a_posterior_that_predicts_the_walks_worse_is_not_used() {
    // The learned counts say "from a and b, to c"; the person walks a → b → a → ...
    let c = three_regions(&demo()).2;
    let (mut s, (a, b, _)) = site(move |_| c);
    assert_eq!(prior_in_use(&s), Some(PriorInUse::Configured), "before any walk");
    for k in 0..6 {
        let (from, to) = if k % 2 == 0 { (a, b) } else { (b, a) };
        let beliefs = s.walk(from, to);
        assert!(!beliefs.is_empty());
        // Every belief is the configured model's (Eq. 7 with the scenario's own priors).
        for (pose, p) in &beliefs {
            let want = s.scenario.belief(pose, Some(RegionId(from as u32))).probabilities();
            assert_eq!(p, &want, "walk {k}");
        }
    }
    let counters = s.engine.counters().learning;
    assert_eq!(counters.walks_scored, 6);
    assert_eq!(counters.prior, Some(PriorInUse::Configured));
    let totals = s.engine.learning().unwrap().choice().unwrap().totals().to_vec();
    assert!(totals[0] > totals[1] + 1.0, "the configured model scored better: {totals:?}");
}

#[test]
fn a_posterior_that_predicts_the_walks_better_takes_over_after_the_margin() {
    // The learned counts say "from a to b, from b to a", which is what the person does.
    let (a, b, _) = three_regions(&demo());
    let (mut s, _) = site(move |r| if r == a { b } else { a });
    let mut switched_after = None;
    for k in 0..6 {
        let (from, to) = if k % 2 == 0 { (a, b) } else { (b, a) };
        s.walk(from, to);
        let choice = s.engine.learning().unwrap().choice().unwrap();
        let lead = choice.totals()[1] - choice.totals()[0];
        let expected = if lead > LearningSettings::default().choice_margin_nats {
            PriorInUse::Learned
        } else {
            PriorInUse::Configured
        };
        assert_eq!(s.engine.learning().unwrap().prior_in_use(), expected, "walk {k}, lead {lead}");
        if expected == PriorInUse::Learned && switched_after.is_none() {
            switched_after = Some(k + 1);
        }
    }
    assert!(switched_after.is_some_and(|n| n <= 3), "the posterior took over after {switched_after:?} walks");
    // From then on the beliefs are the posterior's.
    s.engine.round(s.t + 0.5); // the priors follow the choice at a round
    let model = s.engine.learning().unwrap().model(s.scenario.objects.iter().map(|o| o.class.as_str()));
    assert_eq!(s.engine.priors(), &s.scenario.priors_for(&model));
    assert_eq!(s.engine.counters().learning.prior, Some(PriorInUse::Learned));
}
