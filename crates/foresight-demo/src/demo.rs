//! `foresight demo` in one process: the predictor, a camera host with synthetic people
//! and two simulated robots, each on its own Zenoh session over loopback (peer mode,
//! multicast off), and a watcher that builds a [`DemoView`] from what goes over the wire.

use super::robot_sim::{run_robot, SimRobot};
use super::synthetic::{publish_frame, SyntheticPeople, SyntheticSettings};
use foresight_adapter::{Adapter, InputTap};
use foresight_core::building::Building;
use foresight_core::geometry::Pose;
use foresight_core::scenario::Scenario;
use foresight_files::scenario::{build_scenario, ScenarioFiles};
use foresight_files::{LoadError, LoadOptions};
use foresight_node::codec;
use foresight_node::Keys;
use foresight_node::NodeStats;
use foresight_node::{Mode, NodeParams, ZenohSettings};
use foresight_node::{NodeError, NodeSettings, Predictor};
use foresight_wire::{proto, SiteLevels};
use std::collections::BTreeMap;
use std::fmt;
use std::future::Future;
use std::sync::Arc;
use std::time::{Duration, Instant};
use tokio::sync::watch;

/// What the demo runs.
#[derive(Debug, Clone)]
pub struct DemoOptions {
    pub people: SyntheticSettings,
    pub params: NodeParams,
    /// Sensing period of the camera host.
    pub camera_period: Duration,
    /// How often the view is rendered.
    pub view_period: Duration,
    /// The Zenoh endpoint the demo's node listens on, which other processes may connect
    /// to; loopback only (`tcp/127.0.0.1:PORT`). `None`: a free loopback port.
    pub listen: Option<String>,
    /// The building level the scenario is (a building level's name, `DIR@LEVEL`), which the
    /// node admits inputs on and names in its outputs.
    pub level: SiteLevels,
}

impl Default for DemoOptions {
    fn default() -> Self {
        Self {
            people: SyntheticSettings::default(),
            params: NodeParams::default(),
            camera_period: Duration::from_millis(100),
            view_period: Duration::from_secs(1),
            listen: None,
            level: SiteLevels::unnamed(),
        }
    }
}

/// One person as the watcher sees it: the latest belief, and the truth from the simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct PersonView {
    pub id: String,
    pub pose: Option<proto::Pose2D>,
    pub last_region: Option<u32>,
    /// The most likely regions: (id, probability).
    pub top: Vec<(u32, f64)>,
    pub true_goal: Option<u32>,
}

/// One robot as the watcher sees it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RobotView {
    pub id: String,
    pub pose: Option<proto::Pose2D>,
    pub placement: Option<proto::Placement>,
}

/// What the demo prints every `view_period`.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoView {
    pub elapsed_s: f64,
    pub people: Vec<PersonView>,
    pub robots: Vec<RobotView>,
    /// Short labels of the regions (first object id).
    pub labels: BTreeMap<u32, String>,
    pub stats: NodeStats,
}

impl fmt::Display for DemoView {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = &self.stats;
        writeln!(
            f,
            "── t = {:>4.0} s ── people {} · robots {} live / {} available · beliefs {} · placements {} · dropped {}",
            self.elapsed_s,
            s.people,
            s.robots_live,
            s.robots_available,
            s.beliefs_published,
            s.placements_published,
            s.detections.rejected() + s.ranges.rejected() + s.interactions.rejected() + s.robot_states.rejected(),
        )?;
        let label = |r: u32| self.labels.get(&r).map_or("?".to_string(), |l| l.clone());
        for p in &self.people {
            let at = p.pose.map_or("(   ?  ,    ?  )".into(), |q| format!("({:>6.2}, {:>6.2})", q.x, q.y));
            let top: Vec<String> =
                p.top.iter().map(|(r, pr)| format!("R{r} {:>3.0}% {}", pr * 100.0, label(*r))).collect();
            let truth = match (p.true_goal, p.top.first()) {
                (Some(g), Some((r, _))) if g == *r => format!("goal R{g} ✓"),
                (Some(g), _) => format!("goal R{g} {}", label(g)),
                (None, _) => String::new(),
            };
            writeln!(
                f,
                "  {:<10} at {at}  →  {}   [{truth}]",
                p.id,
                if top.is_empty() { "no belief yet".into() } else { top.join(" · ") }
            )?;
        }
        for r in &self.robots {
            let at = r.pose.map_or("(   ?  ,    ?  )".into(), |q| format!("({:>6.2}, {:>6.2})", q.x, q.y));
            match r.placement.as_ref().and_then(|p| Some((p, p.target?))) {
                Some((p, t)) => {
                    let to_go = r.pose.map_or(f64::NAN, |q| (t.x - q.x).hypot(t.y - q.y));
                    let expected = match p.expected_latency_s {
                        Some(s) => format!("expected latency {s:.1} s"),
                        None => format!("expected distance {:.1} m", p.expected_distance_m),
                    };
                    writeln!(
                        f,
                        "  {:<10} at {at}  →  target ({:>6.2}, {:>6.2}), {:>4.1} m to go, {expected}, serves {}",
                        r.id,
                        t.x,
                        t.y,
                        to_go,
                        if p.person_ids.is_empty() { "nobody".into() } else { p.person_ids.join(", ") },
                    )?;
                }
                None => writeln!(f, "  {:<10} at {at}  →  no placement yet", r.id)?,
            }
        }
        Ok(())
    }
}

/// A region's label: its first object's id, and how many more it holds.
fn labels(scenario: &Scenario) -> BTreeMap<u32, String> {
    scenario
        .regions
        .iter()
        .map(|r| {
            let first = r.objects.first().map_or("?", |&o| scenario.objects[o].id.as_str());
            let more = r.objects.len().saturating_sub(1);
            (r.id.0, if more > 0 { format!("{first} +{more}") } else { first.to_string() })
        })
        .collect()
}

/// The demo building, embedded in the binary (the committed `config/demo/` scenario, with
/// the default interaction model), so `foresight demo` works from any directory.
pub fn demo_scenario() -> Result<Scenario, LoadError> {
    Ok(build_scenario(ScenarioFiles::builtin_demo(), &LoadOptions::default())?.scenario)
}

fn free_loopback_endpoint() -> Result<String, NodeError> {
    foresight_node::free_loopback_endpoint()
        .map_err(|e| NodeError::Zenoh { what: "finding a free loopback port".into(), reason: e.to_string() })
}

async fn open(mode: Mode, listen: Vec<String>, connect: Vec<String>) -> Result<zenoh::Session, NodeError> {
    let config = ZenohSettings::loopback(mode, listen, connect)
        .to_zenoh()
        .map_err(|e| NodeError::Zenoh { what: "configuration".into(), reason: e.to_string() })?;
    zenoh::open(config).await.map_err(|e| NodeError::Zenoh { what: "opening a session".into(), reason: e.to_string() })
}

fn ze(what: &str) -> impl FnOnce(zenoh::Error) -> NodeError + '_ {
    move |e| NodeError::Zenoh { what: what.into(), reason: e.to_string() }
}

/// Runs the demo until `shutdown` resolves, calling `render` with the view every
/// `view_period`. Returns the predictor's final counters.
pub async fn run_demo(
    scenario: Arc<Scenario>,
    options: DemoOptions,
    shutdown: impl Future,
    render: impl FnMut(&DemoView),
) -> Result<NodeStats, NodeError> {
    run_demo_with(scenario, options, DemoHooks::default(), shutdown, render).await
}

/// What the demo's predictor gets beside its Zenoh keys: adapters and input taps (a
/// recorder, a live view).
#[derive(Default)]
pub struct DemoHooks {
    pub adapters: Vec<Box<dyn Adapter>>,
    pub input_taps: Vec<Box<dyn InputTap>>,
}

/// The demo's site.
const SITE: &str = "demo";

/// The demo's listen endpoint: the one asked for, on loopback only, or a free one.
fn demo_endpoint(options: &DemoOptions) -> Result<String, NodeError> {
    match &options.listen {
        Some(ep) if foresight_node::security::is_loopback(ep) => Ok(ep.clone()),
        Some(ep) => Err(NodeError::Zenoh {
            what: format!("the demo's listen endpoint `{ep}`"),
            reason: "the demo listens on loopback only (tcp/127.0.0.1:PORT)".into(),
        }),
        None => free_loopback_endpoint(),
    }
}

/// The demo's predictor, listening on `ep`, with the hooks' adapters and taps.
async fn start_predictor(
    scenario: Arc<Scenario>,
    options: &DemoOptions,
    hooks: DemoHooks,
    ep: &str,
) -> Result<Predictor, NodeError> {
    let settings = NodeSettings {
        site: SITE.into(),
        building: Arc::new(Building::single_named(scenario, options.level.name().unwrap_or(""))),
        zenoh: ZenohSettings::loopback(Mode::Peer, vec![ep.to_owned()], vec![])
            .to_zenoh()
            .map_err(|e| NodeError::Zenoh { what: "configuration".into(), reason: e.to_string() })?,
        params: options.params.clone(),
    };
    let mut predictor = Predictor::start(settings).await?;
    for adapter in hooks.adapters {
        predictor.add_adapter(adapter);
    }
    for tap in hooks.input_taps {
        predictor.add_input_tap(tap);
    }
    Ok(predictor)
}

/// Resolves once `rx` says stop.
async fn stopped(mut rx: watch::Receiver<bool>) {
    let _ = rx.wait_for(|s| *s).await;
}

/// Two simulated robots at the free cells nearest two opposite corners of the map, each
/// on its own session, until `stop` says so.
async fn spawn_robots(
    scenario: &Scenario,
    keys: &Keys,
    ep: &str,
    stop: &watch::Receiver<bool>,
) -> Result<Vec<tokio::task::JoinHandle<zenoh::Result<SimRobot>>>, NodeError> {
    let (lo, hi) = scenario.grid.bounds();
    let corner = |x: f64, y: f64| {
        let c = scenario.grid.nearest_free(nalgebra::Point2::new(x, y), 5.0);
        c.map_or(nalgebra::Point2::new(x, y), |c| scenario.grid.center(c))
    };
    let starts = [corner(lo.x + 1.0, lo.y + 1.0), corner(hi.x - 1.0, hi.y - 1.0)];
    let mut robots = Vec::new();
    for (i, at) in starts.iter().enumerate() {
        let session = open(Mode::Peer, vec![], vec![ep.to_owned()]).await?;
        let (keys, rx) = (keys.clone(), stop.clone());
        let robot = SimRobot::new(format!("robot_{}", ["a", "b"][i]), Pose::new(at.x, at.y, 0.0));
        robots.push(tokio::spawn(async move {
            let r = run_robot(&session, &keys, robot, Duration::from_millis(100), stopped(rx), |_, _| {}).await;
            let _ = session.close().await;
            r
        }));
    }
    Ok(robots)
}

/// What the demo's watcher has seen of people and robots, by id.
#[derive(Default)]
struct Seen {
    people: BTreeMap<String, PersonView>,
    robots: BTreeMap<String, RobotView>,
}

impl Seen {
    fn belief(&mut self, s: &zenoh::sample::Sample) {
        let Ok(b) = codec::decode_bytes::<proto::GoalBelief>(&s.payload().to_bytes()) else { return };
        let v = self.people.entry(b.person_id.clone()).or_insert_with(|| PersonView {
            id: b.person_id.clone(),
            pose: None,
            last_region: None,
            top: vec![],
            true_goal: None,
        });
        v.pose = b.person_pose;
        v.last_region = b.last_region_id;
        v.top = b.regions.iter().take(3).map(|r| (r.region_id, r.probability)).collect();
    }

    fn robot(&mut self, id: &str) -> &mut RobotView {
        self.robots.entry(id.to_owned()).or_insert_with(|| RobotView { id: id.to_owned(), ..Default::default() })
    }

    fn placement(&mut self, s: &zenoh::sample::Sample) {
        if let Ok(p) = codec::decode_bytes::<proto::Placement>(&s.payload().to_bytes()) {
            let id = p.robot_id.clone();
            self.robot(&id).placement = Some(p);
        }
    }

    fn robot_state(&mut self, s: &zenoh::sample::Sample) {
        if let Ok(r) = codec::decode_bytes::<proto::RobotState>(&s.payload().to_bytes()) {
            self.robot(&r.robot_id).pose = r.pose;
        }
    }
}

/// [`run_demo`] with `hooks` added to the predictor before it starts taking inputs.
pub async fn run_demo_with(
    scenario: Arc<Scenario>,
    options: DemoOptions,
    hooks: DemoHooks,
    shutdown: impl Future,
    mut render: impl FnMut(&DemoView),
) -> Result<NodeStats, NodeError> {
    let keys = Keys::new(SITE)?;
    let ep = demo_endpoint(&options)?;
    let predictor = start_predictor(scenario.clone(), &options, hooks, &ep).await?;
    let stats = predictor.stats();
    let (stop_tx, stop_rx) = watch::channel(false);
    let node = tokio::spawn(predictor.run(stopped(stop_rx.clone())));
    let robots = spawn_robots(&scenario, &keys, &ep, &stop_rx).await?;

    let camera = open(Mode::Peer, vec![], vec![ep.clone()]).await?;
    let watcher = open(Mode::Peer, vec![], vec![ep]).await?;
    let beliefs = watcher.declare_subscriber(keys.belief("*")).await.map_err(ze("subscribing to beliefs"))?;
    let placements = watcher.declare_subscriber(keys.placement("*")).await.map_err(ze("subscribing to placements"))?;
    let states = watcher.declare_subscriber(keys.robot_state("*")).await.map_err(ze("subscribing to robot states"))?;

    let mut people = SyntheticPeople::new(scenario.clone(), options.people.clone());
    let mut seen = Seen::default();
    let started = Instant::now();
    let mut camera_timer = tokio::time::interval(options.camera_period);
    let mut view_timer =
        tokio::time::interval_at(tokio::time::Instant::now() + options.view_period, options.view_period);
    tokio::pin!(shutdown);
    loop {
        tokio::select! {
            _ = &mut shutdown => break,
            _ = camera_timer.tick() => {
                let frame = people.step(foresight_node::now(), options.camera_period.as_secs_f64());
                publish_frame(&camera, &keys, &frame).await;
            }
            Ok(s) = beliefs.recv_async() => seen.belief(&s),
            Ok(s) = placements.recv_async() => seen.placement(&s),
            Ok(s) = states.recv_async() => seen.robot_state(&s),
            _ = view_timer.tick() => {
                for (id, goal) in people.goals() {
                    if let Some(v) = seen.people.get_mut(&id) {
                        v.true_goal = Some(goal.0);
                    }
                }
                render(&DemoView {
                    elapsed_s: started.elapsed().as_secs_f64(),
                    people: seen.people.values().cloned().collect(),
                    robots: seen.robots.values().cloned().collect(),
                    labels: labels(&scenario),
                    stats: stats.snapshot(),
                });
            }
        }
    }
    let _ = stop_tx.send(true);
    for r in robots {
        let _ = r.await;
    }
    drop((beliefs, placements, states));
    let _ = camera.close().await;
    let _ = watcher.close().await;
    node.await.map_err(|e| NodeError::Zenoh { what: "predictor task".into(), reason: e.to_string() })?
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_demo_building_loads() {
        let s = demo_scenario().unwrap();
        assert!(s.regions.len() >= 10 && s.objects.len() >= 30, "{} regions", s.regions.len());
        let l = labels(&s);
        assert_eq!(l.len(), s.regions.len());
    }
}
