use foresight::engine::PlacementObjective;
use foresight::files::scenario::{load_generated, LoadOptions};
use foresight::sim::{builtin_floors, generate_floor};
use foresight_day::sim::{latency_objective, EngineService};
use foresight_day::{run, run_service, Day, DaySettings, Policy};
fn main() {
    let people: usize = std::env::args().nth(1).map_or(1, |s| s.parse().unwrap());
    let robots: usize = std::env::args().nth(2).map_or(1, |s| s.parse().unwrap());
    let fd: f64 = std::env::args().nth(3).map_or(1.5, |s| s.parse().unwrap());
    let hz: f64 = std::env::args().nth(4).map_or(30.0, |s| s.parse().unwrap());
    let behaviour = foresight::eval::behaviour::default_behaviour();
    let mut tot = [0.0; 4];
    let mut n = 0.0;
    for (name, kind, seed) in builtin_floors() {
        let s = load_generated(&name, &generate_floor(kind, seed), &LoadOptions::default()).unwrap().scenario;
        let day = Day::new(s, &behaviour, DaySettings { people, robots, duration_s: 900.0, ..DaySettings::default() })
            .unwrap();
        let mean = |o: &foresight_day::Outcome| {
            o.arrivals.iter().map(|a| a.latency_s).sum::<f64>() / o.arrivals.len().max(1) as f64
        };
        let r = mean(&run(&day, Policy::Reactive));
        let l = mean(&run(&day, Policy::Latency));
        let mut obj = latency_objective(&day);
        obj.placement.follow_distance_m = fd;
        obj.placement.horizon_s = hz;
        let mut svc = EngineService::with_objective(
            &day,
            foresight::core::filter::BeliefMethod::Filter(day.settings.filter),
            PlacementObjective::Latency(obj),
        );
        let v = mean(&run_service(&day, &mut svc));
        let c = mean(&run(&day, Policy::Clairvoyant));
        println!("{name}: reactive {r:.2} latency {l:.2} variant {v:.2} clair {c:.2}");
        for (t, x) in tot.iter_mut().zip([r, l, v, c]) {
            *t += x;
        }
        n += 1.0;
    }
    println!("mean: {:?}", tot.map(|t| (t / n * 100.0).round() / 100.0));
}
