//! The LCM adapter: one UDP multicast socket, a receive task and a send task.
//!
//! In: `robot_state_t` of the configured robots (a robot appears with its first state
//! and is gone when no state came for `robot_timeout_s`: the lease it declares, which the
//! engine keeps), `detection_t`,
//! `range_reading_t` and `interaction_t` of the configured sensors. Each is turned into
//! its protobuf message and validated by the same checks as the Zenoh inputs
//! (`foresight_wire`), then queued to the node, `level` as sent (the node admits it on the
//! site's level, as a Zenoh sample). Out: each configured robot's `placement_t` and every
//! changed belief as `goal_belief_t`, each with the message's `level`. Everything that is not
//! used is counted in [`LcmStats`] (also under `adapters.lcm` in the node's stats).

use crate::config::{Channels, LcmConfig};
use crate::types::{self, LcmMessage};
use crate::udpm::{self, Reassembly, WireCounters};
use foresight_adapter::{Adapter, AdapterInput, AdapterInputs, InputMessage, PublishedRound, ReportSink};
use foresight_core::tracking::InvalidMessage;
use foresight_wire::{proto, stamp_to_proto};
use std::collections::BTreeSet;
use std::net::{SocketAddr, SocketAddrV4};
use std::sync::Arc;
use std::time::{Duration, Instant};
use tokio::sync::mpsc;
use tracing::{debug, info, warn};

/// What the adapter counted.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize)]
pub struct LcmStats {
    pub wire: WireCounters,
    /// Messages taken, per input channel kind.
    pub robot_states: u64,
    pub detections: u64,
    pub ranges: u64,
    pub interactions: u64,
    /// Payloads whose fingerprint is not the channel's type.
    pub wrong_fingerprint: u64,
    /// Payloads that do not decode as the channel's type (truncated, bad strings, trailing bytes).
    pub decode_failed: u64,
    /// Messages that decoded but fail the contract's checks (empty ids, non-finite numbers).
    pub invalid: u64,
    /// Robot states of robots not in `[lcm] robots`, observations of sensors not in `sensors`.
    pub not_configured: u64,
    /// Messages on channels that are not inputs (the adapter's own outputs come back
    /// through multicast loopback and are counted here too).
    pub other_channels: u64,
    /// Inputs dropped because the node's adapter queue was full.
    pub queue_full: u64,
    pub placements_sent: u64,
    pub beliefs_sent: u64,
    /// Outputs dropped because the send queue was full, or the socket refused them.
    pub send_dropped: u64,
}

type Shared = foresight_adapter::Counters<LcmStats>;

const SEND_QUEUE: usize = 4096;

/// The adapter's handle on the node's loop (`publish` only queues).
pub struct LcmAdapter {
    robots: BTreeSet<String>,
    channels: Channels,
    beliefs: bool,
    out: mpsc::Sender<(String, Vec<u8>)>,
    stats: Shared,
    node_stats: Option<ReportSink>,
}

/// Why the adapter could not start.
#[derive(Debug, thiserror::Error)]
#[error("LCM socket on {url}: {source}")]
pub struct LcmStartError {
    url: String,
    source: std::io::Error,
}

impl LcmAdapter {
    /// Opens the socket and spawns the receive and send tasks on the current runtime.
    pub fn start(
        config: &LcmConfig,
        site: &str,
        inputs: AdapterInputs,
        node_stats: Option<ReportSink>,
    ) -> Result<LcmAdapter, LcmStartError> {
        let url = config.url;
        let socket = udpm::socket(&url)
            .map_err(|source| LcmStartError { url: format!("{}:{}", url.group, url.port), source })?;
        let socket = Arc::new(socket);
        let stats = Shared::default();
        let channels = Channels::new(site);
        let (out, out_rx) = mpsc::channel(SEND_QUEUE);
        let group = SocketAddr::V4(SocketAddrV4::new(url.group, url.port));
        tokio::spawn(send_task(socket.clone(), group, out_rx, stats.clone()));
        // The robots have no liveliness token: each is present while its states come within
        // robot_timeout_s, which the engine decides.
        for robot_id in &config.robots {
            let lease = AdapterInput::RobotLease { robot_id: robot_id.clone(), lease_s: config.robot_timeout_s };
            if inputs.try_send(lease).is_err() {
                stats.count(|s| s.queue_full += 1);
            }
        }
        let receiver = Receiver {
            channels: channels.clone(),
            robots: config.robots.iter().cloned().collect(),
            sensors: config.sensors.iter().cloned().collect(),
            inputs,
            stats: stats.clone(),
            reassembly: Reassembly::default(),
        };
        tokio::spawn(receiver.run(socket));
        info!(group = %url.group, port = url.port, robots = ?config.robots, "LCM adapter started");
        Ok(LcmAdapter {
            robots: config.robots.iter().cloned().collect(),
            channels,
            beliefs: config.beliefs,
            out,
            stats,
            node_stats,
        })
    }

    /// The adapter's counters.
    pub fn stats(&self) -> LcmStats {
        self.stats.snapshot()
    }

    fn send(&self, channel: String, payload: Vec<u8>) -> bool {
        if self.out.try_send((channel, payload)).is_err() {
            self.stats.count(|s| s.send_dropped += 1);
            return false;
        }
        true
    }
}

/// Microseconds since the Unix epoch.
fn utime(t: Option<&prost_types::Timestamp>) -> i64 {
    t.map_or(0, |t| t.seconds * 1_000_000 + i64::from(t.nanos) / 1000)
}

fn pose(p: Option<&proto::Pose2D>) -> types::Pose2d {
    p.map_or_else(types::Pose2d::default, |p| types::Pose2d { x: p.x, y: p.y, theta: p.theta })
}

/// `placement_t` of a placement.
pub(crate) fn placement_of(p: &proto::Placement) -> types::Placement {
    types::Placement {
        utime: utime(p.stamp.as_ref()),
        robot_id: p.robot_id.clone(),
        target: pose(p.target.as_ref()),
        expected_distance_m: p.expected_distance_m,
        person_ids: p.person_ids.clone(),
        level: p.level.clone(),
    }
}

/// `goal_belief_t` of a belief.
pub(crate) fn belief_of(b: &proto::GoalBelief) -> types::GoalBelief {
    types::GoalBelief {
        utime: utime(b.stamp.as_ref()),
        person_id: b.person_id.clone(),
        person_pose: pose(b.person_pose.as_ref()),
        last_region_id: b.last_region_id.map(|r| r as i32),
        regions: b
            .regions
            .iter()
            .map(|r| types::RegionProbability { region_id: r.region_id as i32, probability: r.probability })
            .collect(),
        level: b.level.clone(),
    }
}

impl Adapter for LcmAdapter {
    fn name(&self) -> &str {
        "lcm"
    }

    fn publish(&mut self, round: &PublishedRound<'_>) {
        let (mut placements, mut beliefs) = (0, 0);
        for p in round.placements.iter().filter(|p| self.robots.contains(&p.robot_id)) {
            placements += u64::from(self.send(self.channels.placement(&p.robot_id), placement_of(p).encode()));
        }
        if self.beliefs {
            for b in round.beliefs {
                beliefs += u64::from(self.send(self.channels.beliefs(), belief_of(b).encode()));
            }
        }
        self.stats.count(|s| {
            s.placements_sent += placements;
            s.beliefs_sent += beliefs;
        });
        if let Some(node) = &self.node_stats {
            let snapshot = serde_json::to_value(self.stats()).unwrap_or_default();
            node.report("lcm", snapshot);
        }
    }
}

async fn send_task(
    socket: Arc<tokio::net::UdpSocket>,
    group: SocketAddr,
    mut rx: mpsc::Receiver<(String, Vec<u8>)>,
    stats: Shared,
) {
    let mut seqno: u32 = 0;
    while let Some((channel, payload)) = rx.recv().await {
        for datagram in udpm::datagrams(seqno, &channel, &payload) {
            if let Err(e) = socket.send_to(&datagram, group).await {
                stats.count(|s| s.send_dropped += 1);
                warn!(channel, "LCM send failed: {e}");
                break;
            }
        }
        seqno = seqno.wrapping_add(1);
    }
}

struct Receiver {
    channels: Channels,
    robots: BTreeSet<String>,
    sensors: BTreeSet<String>,
    inputs: AdapterInputs,
    stats: Shared,
    reassembly: Reassembly,
}

/// Why an input payload was not taken.
enum Refused {
    Decode(types::DecodeError),
    Invalid(InvalidMessage),
    NotConfigured,
}

impl From<types::DecodeError> for Refused {
    fn from(e: types::DecodeError) -> Self {
        Refused::Decode(e)
    }
}
impl From<InvalidMessage> for Refused {
    fn from(e: InvalidMessage) -> Self {
        Refused::Invalid(e)
    }
}

fn stamp(utime: i64) -> Option<prost_types::Timestamp> {
    Some(stamp_to_proto(utime as f64 * 1e-6))
}
fn proto_pose(p: types::Pose2d) -> Option<proto::Pose2D> {
    Some(proto::Pose2D { x: p.x, y: p.y, theta: p.theta })
}

impl Receiver {
    async fn run(mut self, socket: Arc<tokio::net::UdpSocket>) {
        let mut buf = vec![0u8; 65_536];
        loop {
            match socket.recv_from(&mut buf).await {
                Ok((n, from)) => {
                    if let Some(m) = self.reassembly.push(from, &buf[..n], Instant::now()) {
                        self.on_message(&m.channel, &m.payload);
                    }
                    let wire = self.reassembly.counters.clone();
                    self.stats.count(|s| s.wire = wire);
                }
                Err(e) => {
                    warn!("LCM receive failed: {e}");
                    tokio::time::sleep(Duration::from_millis(100)).await;
                }
            }
            if self.inputs.is_closed() {
                debug!("the node stopped: LCM receiver ends");
                return;
            }
        }
    }

    /// Validates `message` by the node's own rules (what fails is counted here) and queues it.
    fn forward(&self, message: InputMessage) -> Result<(), Refused> {
        message.clone().validate()?;
        self.send(AdapterInput::Message(message));
        Ok(())
    }

    fn send(&self, input: AdapterInput) {
        if self.inputs.try_send(input).is_err() {
            self.stats.count(|s| s.queue_full += 1);
        }
    }

    fn sensor_ok(&self, id: &str) -> Result<(), Refused> {
        if self.sensors.is_empty() || self.sensors.contains(id) {
            Ok(())
        } else {
            Err(Refused::NotConfigured)
        }
    }

    fn on_message(&mut self, channel: &str, payload: &[u8]) {
        let c = &self.channels;
        let result = if channel == c.robot_state() {
            self.robot_state(payload)
        } else if channel == c.detections() {
            self.detection(payload)
        } else if channel == c.ranges() {
            self.range(payload)
        } else if channel == c.interactions() {
            self.interaction(payload)
        } else {
            self.stats.count(|s| s.other_channels += 1);
            return;
        };
        match result {
            Ok(()) => {}
            Err(Refused::Decode(e)) => {
                debug!(channel, "LCM payload dropped: {e}");
                let fingerprint = matches!(e, types::DecodeError::Fingerprint { .. });
                self.stats.count(|s| if fingerprint { s.wrong_fingerprint += 1 } else { s.decode_failed += 1 });
            }
            Err(Refused::Invalid(e)) => {
                debug!(channel, "LCM message dropped: {e}");
                self.stats.count(|s| s.invalid += 1);
            }
            Err(Refused::NotConfigured) => self.stats.count(|s| s.not_configured += 1),
        }
    }

    fn robot_state(&mut self, payload: &[u8]) -> Result<(), Refused> {
        let m = types::RobotState::decode(payload)?;
        if !self.robots.contains(&m.robot_id) {
            return Err(Refused::NotConfigured);
        }
        let state = proto::RobotState {
            stamp: stamp(m.utime),
            robot_id: m.robot_id,
            pose: proto_pose(m.pose),
            available: m.available,
            level: m.level,
        };
        self.forward(InputMessage::RobotState(state))?;
        self.stats.count(|s| s.robot_states += 1);
        Ok(())
    }

    fn detection(&mut self, payload: &[u8]) -> Result<(), Refused> {
        let m = types::Detection::decode(payload)?;
        self.sensor_ok(&m.sensor_id)?;
        self.forward(InputMessage::Detection(proto::PersonDetection {
            stamp: stamp(m.utime),
            sensor_id: m.sensor_id,
            sensor_pose: proto_pose(m.sensor_pose),
            person_id: m.person_id,
            bearing: m.bearing,
            range: m.range,
            body_yaw: m.body_yaw,
            confidence: m.confidence,
            level: m.level,
        }))?;
        self.stats.count(|s| s.detections += 1);
        Ok(())
    }

    fn range(&mut self, payload: &[u8]) -> Result<(), Refused> {
        let m = types::RangeReading::decode(payload)?;
        self.sensor_ok(&m.sensor_id)?;
        self.forward(InputMessage::Range(proto::RangeReading {
            stamp: stamp(m.utime),
            sensor_id: m.sensor_id,
            sensor_pose: proto_pose(m.sensor_pose),
            person_id: m.person_id,
            bearing: m.bearing,
            range: m.range,
            level: m.level,
        }))?;
        self.stats.count(|s| s.ranges += 1);
        Ok(())
    }

    fn interaction(&mut self, payload: &[u8]) -> Result<(), Refused> {
        let m = types::Interaction::decode(payload)?;
        self.sensor_ok(&m.sensor_id)?;
        self.forward(InputMessage::Interaction(proto::Interaction {
            stamp: stamp(m.utime),
            sensor_id: m.sensor_id,
            person_id: m.person_id,
            object_id: m.object_id,
            object_class: m.object_class,
            position: proto_pose(m.position),
            level: m.level,
        }))?;
        self.stats.count(|s| s.interactions += 1);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_level_goes_through_both_ways() {
        let (tx, mut rx) = mpsc::channel(4);
        let mut receiver = Receiver {
            channels: Channels::new("t"),
            robots: ["r1".to_owned()].into(),
            sensors: BTreeSet::new(),
            inputs: tx,
            stats: Shared::default(),
            reassembly: Reassembly::default(),
        };
        let pose = types::Pose2d { x: 1.0, y: 2.0, theta: 0.0 };
        let detection = types::Detection {
            utime: 1_000_000,
            sensor_id: "cam".into(),
            sensor_pose: pose,
            person_id: "p".into(),
            range: Some(1.0),
            level: "L2".into(),
            ..Default::default()
        };
        receiver.on_message(&receiver.channels.detections(), &detection.encode());
        let state =
            types::RobotState { utime: 1_000_000, robot_id: "r1".into(), pose, available: true, level: "L1".into() };
        receiver.on_message(&receiver.channels.robot_state(), &state.encode());
        let levels: Vec<String> = std::iter::from_fn(|| match rx.try_recv() {
            Ok(AdapterInput::Message(m)) => Some(m.level().to_owned()),
            _ => None,
        })
        .collect();
        // As sent: the node, not the adapter, decides what another level is.
        assert_eq!(levels, ["L2", "L1"]);

        let belief = proto::GoalBelief { person_id: "p".into(), level: "L1".into(), ..Default::default() };
        assert_eq!(belief_of(&belief).level, "L1");
        let placement = proto::Placement { robot_id: "r1".into(), level: "L1".into(), ..Default::default() };
        assert_eq!(placement_of(&placement).level, "L1");
        assert_eq!(belief_of(&proto::GoalBelief::default()).level, "");
    }
}
