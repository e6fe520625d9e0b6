//! Parts 3–5 and 7: the node over Zenoh on loopback, against Zenoh itself.
//!
//! Every session is in this process, peer mode, on `tcp/127.0.0.1`, multicast scouting
//! off. The probe session has one direct TCP link to the node's session and one to an
//! "echo" session that plays the node's part with plain Zenoh (no decoding, no
//! tracking, no belief): the two round trips cross the same kind of link with the same
//! payload sizes, so their ratio is what foresight adds on top of Zenoh.
//!
//! - `latency`: part 3, a detection's round trip through the node against plain Zenoh.
//! - `ingest`: part 4, how many inputs per second the node takes against Zenoh alone.
//! - `scale`: part 5, the building-scale load (a child process) and the node's CPU share.
//! - `view`: part 7, part 3's detection → belief latency with the Foxglove live view off,
//!   on with a viewer that reads everything, and on with one that never reads.
//! - `handover`: part 9, a person handed from one predictor of a building to another.
//!
//! This module holds what they share: the loopback sessions, the probe/echo rig, the
//! synthetic detections and the clock.

mod handover;
mod ingest;
mod latency;
mod scale;
mod view;

pub use handover::{bench_handover, HandoverReport};
pub(crate) use ingest::count_into;
pub use ingest::{bench_ingest, IngestReport, PacedPoint, INGEST_RATES};
pub use latency::{bench_latency, LatencyReport};
pub use scale::{bench_scale, ScaleReport};
pub use view::{bench_view_latency, ViewLatencyReport, ViewModeReport};

use super::{median, BenchError};
use foresight_adapter::Adapter;
use foresight_core::building::Building;
use foresight_core::scenario::Scenario;
use foresight_node::{Keys, NodeSettings, Predictor, StatsHandle};
use foresight_node::{Mode, NodeParams, ZenohSettings};
use foresight_wire::proto;
use foresight_wire::stamp_to_proto;
use std::sync::Arc;
use std::time::Duration;

const SITE: &str = "bench";

pub(super) fn ze(what: &'static str) -> impl FnOnce(zenoh::Error) -> BenchError {
    move |e| BenchError::Zenoh(format!("{what}: {e}"))
}

fn free_endpoint() -> Result<String, BenchError> {
    foresight_node::free_loopback_endpoint().map_err(|e| BenchError::Zenoh(format!("free port: {e}")))
}

fn config(listen: Vec<String>, connect: Vec<String>) -> Result<zenoh::Config, BenchError> {
    ZenohSettings::loopback(Mode::Peer, listen, connect).to_zenoh().map_err(|e| BenchError::Zenoh(e.to_string()))
}

/// A peer session on loopback, multicast scouting off.
pub(super) async fn open(listen: Vec<String>, connect: Vec<String>) -> Result<zenoh::Session, BenchError> {
    zenoh::open(config(listen, connect)?).await.map_err(ze("opening a session"))
}

/// Batches in the probe's transmit queue for data (Zenoh's maximum; its default is 2).
/// The probe stands for a camera host streaming hundreds of thousands of detections a
/// second, which would size its queue for that: with Zenoh's default, the probe dropped
/// samples (its congestion control gives up after 1 ms) whenever its own transmit thread
/// waited that long for one of the two shared cores, so the paced figures of part 4
/// measured the scheduler. The same probe serves every side, so every side gets it.
const PROBE_DATA_QUEUE: usize = 16;

/// The node of parts 3 and 7: a round per input. The walker's stamps advance 0.1 s per
/// detection, faster than the wall clock when detections follow each other within
/// microseconds, so the tracker's stamp window is widened to the whole run (one
/// comparison either way): with the deployment's 10 s, detections past the first hundred
/// would be refused until the wall clock caught up.
pub(super) fn immediate_params() -> NodeParams {
    let mut params = NodeParams { rounds: foresight_node::Rounds::Immediate, ..NodeParams::default() };
    params.tracker.stamp_window_s = 1e6;
    params
}

/// A running node, its stop switch, and the probe and echo sessions linked to it.
struct Rig {
    keys: Keys,
    /// Where the node listens: other processes connect here.
    node_endpoint: String,
    probe: zenoh::Session,
    echo: zenoh::Session,
    stats: StatsHandle,
    stop: tokio::sync::watch::Sender<bool>,
    node: tokio::task::JoinHandle<Result<foresight_node::NodeStats, foresight_node::NodeError>>,
}

impl Rig {
    async fn start(scenario: Arc<Scenario>, params: NodeParams) -> Result<Rig, BenchError> {
        Rig::start_with(scenario, params, |_| Vec::new()).await
    }

    /// As [`Rig::start`], with the adapters `adapters` makes from the node's counters.
    async fn start_with(
        scenario: Arc<Scenario>,
        params: NodeParams,
        adapters: impl FnOnce(StatsHandle) -> Vec<Box<dyn Adapter>>,
    ) -> Result<Rig, BenchError> {
        let (node_ep, echo_ep) = (free_endpoint()?, free_endpoint()?);
        let zenoh = config(vec![node_ep.clone()], vec![])?;
        let settings =
            NodeSettings { site: SITE.into(), building: Arc::new(Building::single(scenario)), zenoh, params };
        let mut predictor = Predictor::start(settings).await.map_err(|e| BenchError::Zenoh(e.to_string()))?;
        let stats = predictor.stats();
        for adapter in adapters(stats.clone()) {
            predictor.add_adapter(adapter);
        }
        let (stop, mut rx) = tokio::sync::watch::channel(false);
        let node = tokio::spawn(predictor.run(async move {
            let _ = rx.wait_for(|s| *s).await;
        }));
        let echo = open(vec![echo_ep.clone()], vec![]).await?;
        let mut probe_config = config(vec![], vec![node_ep.clone(), echo_ep])?;
        probe_config
            .insert_json5("transport/link/tx/queue/size/data", &PROBE_DATA_QUEUE.to_string())
            .map_err(|e| BenchError::Zenoh(format!("probe queue size: {e}")))?;
        let probe = zenoh::open(probe_config).await.map_err(ze("opening a session"))?;
        tokio::time::sleep(Duration::from_millis(500)).await; // links and declarations settle
        Ok(Rig { keys: Keys::new(SITE).expect("valid site"), node_endpoint: node_ep, probe, echo, stats, stop, node })
    }

    async fn stop(self) -> Result<(), BenchError> {
        let _ = self.stop.send(true);
        let _ = self.node.await;
        self.probe.close().await.map_err(ze("closing"))?;
        self.echo.close().await.map_err(ze("closing"))?;
        Ok(())
    }
}

/// A detection of `person` walking a 1 m circle around `centre` at 1 m/s, step `k`
/// being 0.1 m on from step `k − 1`, stamped `stamp`. On a circle the displacement over
/// the tracker's 2 s motion window never drops below its threshold (a back-and-forth
/// walk would stand still for the tracker at every turn), so every detection is of a
/// moving person and yields a belief.
pub(super) fn detection(person: &str, k: u64, stamp: f64, centre: (f64, f64)) -> proto::PersonDetection {
    let phi = k as f64 * 0.1;
    let (x, y) = (centre.0 + phi.cos(), centre.1 + phi.sin());
    proto::PersonDetection {
        stamp: Some(stamp_to_proto(stamp)),
        sensor_id: "bench".into(),
        sensor_pose: Some(proto::Pose2D { x, y: y - 1.0, theta: 0.0 }),
        person_id: person.into(),
        bearing: std::f64::consts::FRAC_PI_2,
        range: Some(1.0),
        body_yaw: Some(phi + std::f64::consts::FRAC_PI_2),
        confidence: 1.0,
        level: String::new(),
    }
}

/// Free space around a walk's centre, metres: the walk's 1 m circle and the heading's cell.
const CLEAR_M: f64 = 1.05;

/// The `skip`-th free cell (in steps of 97 cells, or of all cells on a map too cramped for
/// that; counted round) with every cell within [`CLEAR_M`] free and some region reachable from
/// it: the centre of a synthetic walk, whose 1 m circle then never enters a wall (a pose
/// in a wall gets no belief: `beliefs_unreachable`).
fn walkway(scenario: &Scenario, skip: usize) -> (f64, f64) {
    let g = &scenario.grid;
    let r = (CLEAR_M / g.resolution()).ceil() as i64;
    let clear = |c: usize| {
        let (col, row) = g.col_row(c);
        (-r..=r).all(|dy| {
            (-r..=r).all(|dx| {
                let (x, y) = (col as i64 + dx, row as i64 + dy);
                let outside = ((dx * dx + dy * dy) as f64).sqrt() * g.resolution() > CLEAR_M;
                outside
                    || x >= 0
                        && y >= 0
                        && (x as usize) < g.width()
                        && (y as usize) < g.height()
                        && g.is_free(g.cell(x as usize, y as usize))
            })
        })
    };
    let usable = |c: usize| {
        let p = g.center(c);
        clear(c) && scenario.belief(&foresight_core::geometry::Pose::new(p.x, p.y, 0.0), None).reachable
    };
    // Spread over the map in steps of 97 cells; on a map too cramped for that, any cell.
    let spread: Vec<usize> = g.free_cells().step_by(97).filter(|&c| usable(c)).collect();
    let candidates = if spread.is_empty() { g.free_cells().filter(|&c| usable(c)).collect() } else { spread };
    let c = *candidates
        .get(skip % candidates.len().max(1))
        .expect("a free cell with every cell within CLEAR_M free and a region reachable");
    let p = g.center(c);
    (p.x, p.y)
}

/// Stamps that advance 0.1 s per step but never fall behind the wall clock (a belief
/// is only published for a person seen within `visible_s`).
pub(super) struct Clock(pub(super) f64);

impl Clock {
    pub(super) fn next(&mut self) -> f64 {
        self.0 = (self.0 + 0.1).max(foresight_node::now());
        self.0
    }
}
