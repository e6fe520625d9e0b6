//! Part 7: part 3's detection → belief latency through the node with the Foxglove live view
//! (a) off, (b) on with a viewer that subscribes to every channel and reads everything,
//! (c) on with a viewer that subscribes to every channel and never reads its socket.
//!
//! The view is wired to the node as the binary wires it (`src/cli/live.rs`): an adapter
//! that hands each round to the view's queue and the counters once a second. The viewers
//! are Foxglove WebSocket clients in this process (subprotocol `foxglove.sdk.v1`, a JSON
//! `subscribe` of every channel the server advertised); the slow one connects with a 4 KiB
//! receive buffer, so that the server's socket and then its per-client queue fill within
//! the warm-up.

use super::super::BenchError;
use super::latency::{belief_round_trip, us};
use super::*;
use foresight_adapter::{Adapter, PublishedRound};
use foresight_core::scenario::Scenario;
use foresight_foxglove::{Listen, LiveView, LiveViewHandle, LiveViewOptions};
use foresight_node::StatsHandle;
use futures_util::{SinkExt as _, StreamExt as _};
use hdrhistogram::Histogram;
use serde::Serialize;
use std::sync::Arc;
use std::time::{Duration, Instant};
use tokio::net::TcpStream;
use tokio_tungstenite::tungstenite::client::IntoClientRequest as _;
use tokio_tungstenite::tungstenite::http::HeaderValue;
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::WebSocketStream;

/// The Foxglove WebSocket subprotocol the view's server speaks.
const SUBPROTOCOL: &str = "foxglove.sdk.v1";

/// The slow viewer's socket receive buffer, bytes (the kernel may round it up).
const SLOW_RECV_BUFFER: u32 = 4096;

/// One of part 7's three modes, over every repetition.
#[derive(Debug, Clone, Serialize)]
pub struct ViewModeReport {
    /// PersonDetection published → its GoalBelief received, µs.
    pub p50_us: f64,
    pub p99_us: f64,
    pub max_us: f64,
    /// Detections that produced no belief within 250 ms.
    pub lost: usize,
    /// Frames the view's own queue dropped (the node never waits for the view).
    pub view_dropped: u64,
    /// Channels the viewer subscribed to (0 with the view off).
    pub channels_subscribed: usize,
    /// Message-data frames the viewer received per detection sent while it was connected
    /// (the slow viewer: what it found in its socket when it finally read, after the
    /// measurement; the rest was dropped by the server's per-client queue).
    pub viewer_messages_per_detection: f64,
}

/// Part 7.
#[derive(Debug, Clone, Serialize)]
pub struct ViewLatencyReport {
    pub map: String,
    /// Measured detections per mode and repetition, after `warmup` unmeasured ones.
    pub rounds: usize,
    pub warmup: usize,
    /// The modes ran in the order off, reading, slow, this many times, each on a node of
    /// its own; the histograms pool the repetitions.
    pub repetitions: usize,
    pub off: ViewModeReport,
    pub reading: ViewModeReport,
    pub slow: ViewModeReport,
    /// `reading` and `slow` over `off`.
    pub reading_ratio_p50: f64,
    pub reading_ratio_p99: f64,
    pub slow_ratio_p50: f64,
    pub slow_ratio_p99: f64,
}

/// The view as the node's adapter, as the binary plugs it in.
struct ViewAdapter {
    view: LiveViewHandle,
    stats: StatsHandle,
    last_counters: Option<Instant>,
}

impl Adapter for ViewAdapter {
    fn name(&self) -> &str {
        "foxglove"
    }
    fn publish(&mut self, round: &PublishedRound<'_>) {
        self.view.round(round.now, round.beliefs, round.placements);
        if self.last_counters.is_none_or(|t| t.elapsed() >= Duration::from_secs(1)) {
            self.last_counters = Some(Instant::now());
            if let Ok(json) = serde_json::to_string(&self.stats.snapshot()) {
                self.view.counters(json, round.now);
            }
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Off,
    Reading,
    Slow,
}

fn viewer_error(what: &'static str) -> impl FnOnce(String) -> BenchError {
    move |e| BenchError::Viewer(format!("{what}: {e}"))
}

/// Connects a Foxglove client to the view on `port` (with `recv_buffer` as its socket's
/// receive buffer), waits for the server's advertisement and subscribes to every channel
/// advertised. Returns the socket and the number of channels.
async fn viewer(port: u16, recv_buffer: Option<u32>) -> Result<(WebSocketStream<TcpStream>, usize), BenchError> {
    let socket = tokio::net::TcpSocket::new_v4().map_err(|e| viewer_error("socket")(e.to_string()))?;
    if let Some(size) = recv_buffer {
        socket.set_recv_buffer_size(size).map_err(|e| viewer_error("receive buffer")(e.to_string()))?;
    }
    let stream = socket
        .connect(std::net::SocketAddr::from(([127, 0, 0, 1], port)))
        .await
        .map_err(|e| viewer_error("connecting")(e.to_string()))?;
    let mut request =
        format!("ws://127.0.0.1:{port}").into_client_request().map_err(|e| viewer_error("request")(e.to_string()))?;
    request.headers_mut().insert("Sec-WebSocket-Protocol", HeaderValue::from_static(SUBPROTOCOL));
    let (mut ws, response) =
        tokio_tungstenite::client_async(request, stream).await.map_err(|e| viewer_error("handshake")(e.to_string()))?;
    let agreed = response.headers().get("Sec-WebSocket-Protocol").and_then(|v| v.to_str().ok());
    if agreed != Some(SUBPROTOCOL) {
        return Err(BenchError::Viewer(format!("the server agreed to subprotocol {agreed:?}, not {SUBPROTOCOL}")));
    }
    let deadline = Instant::now() + Duration::from_secs(5);
    let channels: Vec<u64> = loop {
        let left = deadline.saturating_duration_since(Instant::now());
        let message = match tokio::time::timeout(left, ws.next()).await {
            Ok(Some(Ok(m))) => m,
            Ok(Some(Err(e))) => return Err(viewer_error("reading")(e.to_string())),
            Ok(None) => return Err(BenchError::Viewer("the server closed before advertising".into())),
            Err(_) => return Err(BenchError::Viewer("no advertisement within 5 s".into())),
        };
        let Message::Text(text) = message else { continue };
        let v: serde_json::Value =
            serde_json::from_str(text.as_str()).map_err(|e| viewer_error("server message")(e.to_string()))?;
        if v["op"] == "advertise" {
            break v["channels"].as_array().into_iter().flatten().filter_map(|c| c["id"].as_u64()).collect();
        }
    };
    let subscriptions: Vec<serde_json::Value> =
        channels.iter().enumerate().map(|(i, id)| serde_json::json!({ "id": i + 1, "channelId": id })).collect();
    let subscribe = serde_json::json!({ "op": "subscribe", "subscriptions": subscriptions }).to_string();
    ws.send(Message::Text(subscribe.into())).await.map_err(|e| viewer_error("subscribing")(e.to_string()))?;
    Ok((ws, channels.len()))
}

/// Whether `m` is a message-data frame (binary, opcode 1).
fn is_data(m: &Message) -> bool {
    matches!(m, Message::Binary(b) if b.first() == Some(&1))
}

/// Reads `ws` until `stop` (or the server closes), counting message-data frames.
async fn read_all(mut ws: WebSocketStream<TcpStream>, mut stop: tokio::sync::watch::Receiver<bool>) -> u64 {
    let mut data = 0u64;
    loop {
        tokio::select! {
            _ = stop.wait_for(|s| *s) => break,
            m = ws.next() => match m {
                Some(Ok(m)) => data += u64::from(is_data(&m)),
                _ => break,
            },
        }
    }
    data
}

/// Reads what `ws` holds until it is quiet for 300 ms (10 s at most), counting
/// message-data frames.
async fn drain(mut ws: WebSocketStream<TcpStream>) -> u64 {
    let (mut data, end) = (0u64, Instant::now() + Duration::from_secs(10));
    while Instant::now() < end {
        match tokio::time::timeout(Duration::from_millis(300), ws.next()).await {
            Ok(Some(Ok(m))) => data += u64::from(is_data(&m)),
            _ => break,
        }
    }
    data
}

/// What one mode's run gave: latencies recorded into the histogram, and the rest.
#[derive(Default)]
struct ModeRun {
    lost: usize,
    view_dropped: u64,
    channels: usize,
    viewer_messages: u64,
    sent: u64,
}

/// One run of `mode` on a node of its own: `warmup` then `rounds` detections, one at a
/// time, each waiting for its belief.
async fn run_mode(
    mode: Mode,
    scenario: &Arc<Scenario>,
    rounds: usize,
    warmup: usize,
    into: &mut Histogram<u64>,
) -> Result<ModeRun, BenchError> {
    let params = immediate_params();
    let walk = walkway(scenario, 0);
    let view = if mode == Mode::Off {
        None
    } else {
        let options = LiveViewOptions::new(Listen { host: "127.0.0.1".into(), port: 0 });
        let s = scenario.clone();
        Some(tokio::task::block_in_place(|| LiveView::start(options, s))?)
    };
    let handle = view.as_ref().map(LiveView::handle);
    let rig = Rig::start_with(scenario.clone(), params, |stats| match handle.clone() {
        Some(view) => vec![Box::new(ViewAdapter { view, stats, last_counters: None }) as Box<dyn Adapter>],
        None => Vec::new(),
    })
    .await?;
    let beliefs = rig.probe.declare_subscriber(rig.keys.belief("*")).await.map_err(ze("subscribing"))?;
    let (stop, stop_rx) = tokio::sync::watch::channel(false);
    let mut out = ModeRun::default();
    let (mut reader, mut slow) = (None, None);
    if let Some(view) = &view {
        let buffer = (mode == Mode::Slow).then_some(SLOW_RECV_BUFFER);
        let (ws, channels) = viewer(view.port(), buffer).await?;
        out.channels = channels;
        match mode {
            Mode::Reading => reader = Some(tokio::spawn(read_all(ws, stop_rx))),
            _ => slow = Some(ws),
        }
        tokio::time::sleep(Duration::from_millis(200)).await; // the subscriptions settle
    }
    let key = rig.keys.detections("bench");
    let mut clock = Clock(foresight_node::now());
    for k in 0..(warmup + rounds) {
        let trip =
            belief_round_trip(&rig.probe, &key, &beliefs, &detection("walker", k as u64, clock.next(), walk)).await?;
        out.sent += 1;
        match trip.belief {
            Some((dt, _)) if k >= warmup => into.record(dt.max(1)).expect("in range"),
            None if k >= warmup => out.lost += 1,
            _ => {}
        }
    }
    let _ = stop.send(true);
    if let Some(reader) = reader {
        out.viewer_messages = reader.await.map_err(|e| viewer_error("reader")(e.to_string()))?;
    }
    if let Some(ws) = slow {
        out.viewer_messages = drain(ws).await;
    }
    drop(beliefs);
    rig.stop().await?;
    if let Some(view) = view {
        out.view_dropped = handle.map_or(0, |h| h.dropped());
        tokio::task::block_in_place(|| view.finish());
    }
    Ok(out)
}

/// Part 7: the three modes, `repetitions` times in the order off, reading, slow, each
/// `warmup` + `rounds` detections on a node of its own. Runs on a multi-thread runtime
/// (it starts and stops the view with `block_in_place`).
pub async fn bench_view_latency(
    map: &str,
    scenario: Arc<Scenario>,
    rounds: usize,
    warmup: usize,
    repetitions: usize,
) -> Result<ViewLatencyReport, BenchError> {
    let modes = [Mode::Off, Mode::Reading, Mode::Slow];
    let mut hist: Vec<Histogram<u64>> = modes.iter().map(|_| Histogram::new(3).expect("3 digits")).collect();
    let mut runs: Vec<ModeRun> = modes.iter().map(|_| ModeRun::default()).collect();
    for _ in 0..repetitions.max(1) {
        for (i, &mode) in modes.iter().enumerate() {
            let r = run_mode(mode, &scenario, rounds, warmup, &mut hist[i]).await?;
            let acc = &mut runs[i];
            acc.lost += r.lost;
            acc.view_dropped += r.view_dropped;
            acc.channels = r.channels;
            acc.viewer_messages += r.viewer_messages;
            acc.sent += r.sent;
        }
    }
    let report = |h: &Histogram<u64>, r: &ModeRun| ViewModeReport {
        p50_us: us(h, 0.5),
        p99_us: us(h, 0.99),
        max_us: h.max() as f64 / 1e3,
        lost: r.lost,
        view_dropped: r.view_dropped,
        channels_subscribed: r.channels,
        viewer_messages_per_detection: r.viewer_messages as f64 / r.sent.max(1) as f64,
    };
    let (off, reading, slow) = (report(&hist[0], &runs[0]), report(&hist[1], &runs[1]), report(&hist[2], &runs[2]));
    Ok(ViewLatencyReport {
        map: map.into(),
        rounds,
        warmup,
        repetitions: repetitions.max(1),
        reading_ratio_p50: reading.p50_us / off.p50_us,
        reading_ratio_p99: reading.p99_us / off.p99_us,
        slow_ratio_p50: slow.p50_us / off.p50_us,
        slow_ratio_p99: slow.p99_us / off.p99_us,
        off,
        reading,
        slow,
    })
}
