//! Decode-then-apply: a stream of input messages (each `[kind, len, bytes…]`) and belief
//! rounds fed to the engine on the built-in demo building, with the receive clock moving
//! forward. The engine must never panic, and its people and robots stay within bounds.
#![no_main]

use foresight_core::scenario::Scenario;
use foresight_core::tracking::{Detection, InteractionObs, Observation, RangeObs, RobotObs};
use foresight_engine::{Engine, EngineSettings};
use foresight_files::scenario::{build_scenario, LoadOptions, ScenarioFiles};
use foresight_wire::{decode_validated, proto};
use libfuzzer_sys::fuzz_target;
use std::sync::{Arc, OnceLock};

fn scenario() -> Arc<Scenario> {
    static SCENARIO: OnceLock<Arc<Scenario>> = OnceLock::new();
    SCENARIO
        .get_or_init(|| {
            let loaded = build_scenario(ScenarioFiles::builtin_demo(), &LoadOptions::default()).unwrap();
            Arc::new(loaded.scenario)
        })
        .clone()
}

fuzz_target!(|data: &[u8]| {
    let mut settings = EngineSettings { max_robots: 4, ..EngineSettings::default() };
    settings.tracker.max_people = 8;
    let mut engine = Engine::new(scenario(), settings);
    let mut now = 1.0e9;
    let mut rest = data;
    while let [kind, len, tail @ ..] = rest {
        let n = (*len as usize).min(tail.len());
        let (bytes, next) = tail.split_at(n);
        rest = next;
        let observation = match kind % 7 {
            0 => decode_validated::<proto::PersonDetection, Detection>(bytes).map(Observation::Detection).ok(),
            1 => decode_validated::<proto::RangeReading, RangeObs>(bytes).map(Observation::Range).ok(),
            2 => decode_validated::<proto::Interaction, InteractionObs>(bytes).map(Observation::Interaction).ok(),
            3 => decode_validated::<proto::RobotState, RobotObs>(bytes).map(Observation::Robot).ok(),
            4 => {
                let id = String::from_utf8_lossy(bytes);
                engine.robot_alive(&id, kind & 0x80 == 0);
                None
            }
            5 => {
                now += f64::from(*len) * 0.1;
                None
            }
            _ => {
                let round = engine.round(now);
                assert!(round.beliefs.len() <= 8 && round.placements.len() <= 4);
                None
            }
        };
        if let Some(o) = observation {
            engine.observe_received(o, now);
        }
        let c = engine.counters();
        assert!(c.people <= 8 && c.robots_live <= 4);
    }
    engine.round(now);
});
