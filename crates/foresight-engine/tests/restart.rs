//! A restart of the service: what the engine remembers of people (their last interaction,
//! when last seen) comes back into a new engine, within the person TTL, and gives the
//! same beliefs as if there had been no restart.

mod common;

use common::{demo, seen, used};
use foresight_core::scenario::Scenario;
use foresight_core::tracking::Stamp;
use foresight_engine::{Engine, EngineSettings, PersonMemory};
use nalgebra::Point2;

const START: Stamp = 1_800_000_000.0;

/// A free point near the object of the scenario's `i`-th region.
fn near_region(scenario: &Scenario, i: usize) -> Point2<f64> {
    let object = &scenario.objects[scenario.regions[i].objects[0]];
    scenario.grid.center(scenario.grid.nearest_free(object.footprint.center, 2.0).unwrap())
}

#[test]
fn a_restarted_engine_gives_the_beliefs_it_would_have_given_without_the_restart() {
    let scenario = demo();
    let settings = EngineSettings::default();
    let mut before = Engine::new(scenario.clone(), settings.clone());
    let object_a = scenario.objects[scenario.regions[0].objects[0]].id.clone();
    let object_b = scenario.objects[scenario.regions[1].objects[0]].id.clone();
    before.observe(seen("p1", START, near_region(&scenario, 0), 0.0));
    before.observe(used("p1", START + 1.0, &object_a));
    before.observe(seen("p2", START, near_region(&scenario, 1), 0.0));
    before.observe(used("p2", START + 2.0, &object_b));
    before.observe(seen("p3", START + 2.0, near_region(&scenario, 1), 0.0)); // no interaction
    before.round(START + 3.0);
    let memory = before.people_memory();
    let ids: Vec<(&str, u32)> = memory.iter().map(|m| (m.person_id.as_str(), m.last_region)).collect();
    assert_eq!(ids, [("p1", scenario.regions[0].id.0), ("p2", scenario.regions[1].id.0)], "p3 has nothing to remember");
    assert_eq!((memory[0].last_interaction, memory[0].last_seen), (START + 1.0, START + 1.0));

    // The restart: a new engine, a moment later, restores both.
    let mut after = Engine::new(scenario.clone(), settings.clone());
    assert_eq!(after.remember(&memory, START + 5.0), 2);
    assert_eq!(after.people_memory(), memory, "what was remembered is what is known");
    // The next detections give exactly the beliefs the engine that never stopped gives.
    let walk = near_region(&scenario, 2);
    for engine in [&mut before, &mut after] {
        engine.observe(seen("p1", START + 6.0, walk, 0.3));
        engine.observe(seen("p1", START + 6.5, walk + nalgebra::Vector2::new(0.3, 0.0), 0.3));
    }
    let one: Vec<_> = before.round(START + 7.0).beliefs.iter().map(|b| (b.last_region, b.belief.clone())).collect();
    let two: Vec<_> = after.round(START + 7.0).beliefs.iter().map(|b| (b.last_region, b.belief.clone())).collect();
    assert_eq!(one.len(), 1);
    assert_eq!(one, two);
}

#[test]
fn a_restart_respects_the_ttl_and_what_is_newer() {
    let scenario = demo();
    let settings = EngineSettings::default();
    let ttl = settings.tracker.person_ttl_s;
    let memory = |id: &str, region: u32, seen: Stamp| PersonMemory {
        person_id: id.into(),
        last_region: region,
        last_class: None,
        last_interaction: seen,
        last_seen: seen,
    };
    let mut engine = Engine::new(scenario.clone(), settings);
    engine.observe(seen("known", START + 9.0, near_region(&scenario, 0), 0.0));
    let restored = engine.remember(
        &[
            memory("fresh", 0, START),
            memory("expired", 0, START - ttl - 1.0),
            memory("no_such_region", scenario.regions.len() as u32, START),
            memory("known", 1, START),
        ],
        START + 10.0,
    );
    assert_eq!(restored, 1, "only `fresh`");
    assert!(engine.tracker().get("expired").is_none() && engine.tracker().get("no_such_region").is_none());
    assert_eq!(engine.tracker().get("known").unwrap().last_region, None, "what the engine saw itself is newer");
    // The restored person expires a TTL after it was last seen, not after the restart.
    assert!(engine.round(START + ttl - 0.5).expired.is_empty());
    assert_eq!(engine.round(START + ttl + 0.5).expired, ["fresh"]);
}
