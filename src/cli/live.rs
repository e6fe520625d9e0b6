//! The Foxglove live view from the node (`foresight run` with `[foxglove]`, `foresight
//! demo`, `foresight replay --foxglove`): the view as the node's input tap (robot states,
//! robots appearing and going) and adapter (each round's beliefs and placements, the
//! counters once a second).

use anyhow::Context;
use foresight::adapter::{Adapter, InputTap, PublishedRound};
use foresight::core::building::Building;
use foresight::core::scenario::Scenario;
use foresight::foxglove::{Listen, LiveView, LiveViewHandle, LiveViewOptions, ViewedLevel};
use foresight::node::StatsHandle;
use foresight::wire::{proto, Schema as _};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The view seen from the node.
pub struct Tap {
    view: LiveViewHandle,
    stats: Option<StatsHandle>,
    last_counters: Option<Instant>,
}

impl InputTap for Tap {
    fn input(&mut self, _key: &str, schema: &'static str, payload: &[u8], received: f64) {
        if schema == proto::RobotState::NAME {
            self.view.robot_state(payload, received);
        }
    }
    fn robot_alive(&mut self, robot_id: &str, alive: bool, at: f64) {
        self.view.robot_alive(robot_id, alive, at);
    }
    /// The view draws a robot from its states; a lease changes nothing there.
    fn robot_lease(&mut self, _robot_id: &str, _lease_s: f64, _at: f64) {}
}

impl Adapter for Tap {
    fn name(&self) -> &str {
        "foxglove"
    }
    fn publish(&mut self, round: &PublishedRound<'_>) {
        self.view.round(round.now, round.beliefs, round.placements);
        if let Some(stats) = &self.stats {
            if self.last_counters.is_none_or(|t| t.elapsed() >= Duration::from_secs(1)) {
                self.last_counters = Some(Instant::now());
                if let Ok(json) = serde_json::to_string(&stats.snapshot()) {
                    self.view.counters(json, round.now);
                }
            }
        }
    }
}

/// The view's tap and adapter, for `Predictor::add_input_tap` and `add_adapter`; with
/// `stats`, the node's counters go to the view too.
pub fn hooks(view: &LiveView, stats: Option<StatsHandle>) -> (Box<dyn InputTap>, Box<dyn Adapter>) {
    let tap = |stats| Box::new(Tap { view: view.handle(), stats, last_counters: None });
    (tap(None), tap(stats))
}

/// Starts the view on `listen` (`HOST:PORT`) for `scenario`.
pub fn start(listen: &str, scenario: Arc<Scenario>) -> anyhow::Result<LiveView> {
    start_with(listen, scenario, None)
}

/// Starts the view of the site `site`: its one level, or of a whole building the level
/// named `level` (`[foxglove] level`; default the first), whose map, people, regions and
/// robots the scene shows, or with `level = "all"` every level side by side.
pub fn start_on(listen: &str, site: &Building, level: Option<&str>) -> anyhow::Result<LiveView> {
    if let [one] = site.levels() {
        return start(listen, one.scenario.clone());
    }
    let viewed = |index: usize| {
        let range = site.level_regions(index);
        ViewedLevel {
            name: site.levels()[index].name.clone(),
            first: index == 0,
            regions: range.start as u32..range.end as u32,
        }
    };
    if level == Some(ALL_LEVELS) {
        let levels = (0..site.levels().len()).map(|i| (viewed(i), site.levels()[i].scenario.clone())).collect();
        tracing::info!(levels = site.levels().len(), "the live view shows every level of the building side by side");
        let listen = parse_listen(listen)?;
        return announce(LiveView::start_side_by_side(LiveViewOptions::new(listen.clone()), levels)?, &listen);
    }
    let index = match level {
        None => 0,
        Some(name) => site.level_named(name).with_context(|| {
            let names: Vec<&str> = site.levels().iter().map(|l| l.name.as_str()).collect();
            format!(
                "[foxglove] level `{name}`: not a level of the building ({}, or \"{ALL_LEVELS}\")",
                names.join(", ")
            )
        })?,
    };
    let viewed = viewed(index);
    tracing::info!(level = viewed.name, "the live view shows one level of the building");
    start_with(listen, site.levels()[index].scenario.clone(), Some(viewed))
}

/// `[foxglove] level` that shows every level of a building side by side.
pub const ALL_LEVELS: &str = "all";

fn parse_listen(listen: &str) -> anyhow::Result<Listen> {
    let listen: Listen = listen.parse()?;
    if !is_loopback(&listen.host) {
        tracing::warn!(listen = %listen, "the foxglove view listens beyond loopback: anyone who reaches it sees the building, people and robots");
    }
    Ok(listen)
}

fn announce(view: LiveView, listen: &Listen) -> anyhow::Result<LiveView> {
    println!(
        "foxglove live view: ws://{}:{} (Foxglove: Open connection → Foxglove WebSocket)",
        listen.host,
        view.port()
    );
    Ok(view)
}

fn start_with(listen: &str, scenario: Arc<Scenario>, level: Option<ViewedLevel>) -> anyhow::Result<LiveView> {
    let listen = parse_listen(listen)?;
    announce(LiveView::start(LiveViewOptions { level, ..LiveViewOptions::new(listen.clone()) }, scenario)?, &listen)
}

fn is_loopback(host: &str) -> bool {
    host == "localhost" || host.parse::<std::net::IpAddr>().is_ok_and(|ip| ip.is_loopback())
}

/// Stops the view and says what it did.
pub fn finish(view: LiveView) {
    let s = view.finish();
    tracing::info!(
        frames = s.frames,
        dropped = s.dropped,
        bad_robot_states = s.bad_robot_states,
        "foxglove view stopped"
    );
    if s.dropped > 0 {
        println!("foxglove view: {} frames dropped (queue full)", s.dropped);
    }
}
