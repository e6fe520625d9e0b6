//! Placements as RMF tasks, sans IO: when to task a robot, when to cancel, what to send, and
//! what RMF's answers mean, driven by explicit time so that every rule is a unit test.
//!
//! A placement becomes a `robot_task_request` (rmf_api_msgs `robot_task_request.json`) with
//! a `compose` task of one `go_to_place` phase to the nearest named waypoint of the map's
//! level (RMF's `go_to_place` takes waypoints, not poses; `place.json`), facing the
//! placement's heading. foresight places every robot every round, so without a rule every
//! round would re-task every robot; RMF queues a robot's direct tasks, so a re-task must
//! also cancel the task it replaces. The rules:
//! - a robot is tasked only when the placement's nearest waypoint differs from the one its
//!   current foresight task goes to (or it has none) **and** the placement lies more than
//!   `redispatch_distance_m` from that waypoint, and at most once per
//!   `min_redispatch_interval_s`;
//! - a robot that stands within `redispatch_distance_m` of the waypoint is not sent to it;
//! - while a request waits for its answer (`response_timeout_s`, extended by each RMF
//!   acknowledgement), no other is sent for that robot;
//! - the task replaced is cancelled (`cancel_task_request.json`) first when the robot is
//!   still performing it (its fleet state's `task_id`);
//! - a robot performing a task that is not foresight's is not tasked (and is not available
//!   to placement, `robot_available`).

use super::msgs::{RobotMode, RobotState};
use super::Waypoints;
use serde_json::{json, Value};
use std::collections::BTreeMap;

/// The rules' parameters: settings of `[rmf]`, defined with the rest of it.
pub use foresight_adapter::settings::rmf::TaskPolicy;

/// Whether RMF's robot may be given a foresight placement: not performing another
/// requester's task, not in a mode of its own (emergency, error, docking, going home,
/// cleaning, an action), charged above `min_battery_percent`; moving, waiting or paused
/// only while on foresight's own task. `ours`: the booking id of foresight's task for it.
pub(crate) fn robot_available(state: &RobotState, ours: Option<&str>, min_battery_percent: f64) -> bool {
    let on_ours = !state.task_id.is_empty() && ours == Some(state.task_id.as_str());
    if !state.task_id.is_empty() && !on_ours {
        return false;
    }
    if f64::from(state.battery_percent) < min_battery_percent {
        return false;
    }
    match state.mode.mode {
        RobotMode::IDLE | RobotMode::CHARGING | RobotMode::ACTION_COMPLETED => true,
        RobotMode::MOVING | RobotMode::WAITING | RobotMode::PAUSED => on_ours,
        _ => false,
    }
}

/// A request for RMF's task API: its `request_id` and JSON text.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Request {
    Task { robot_id: String, request_id: String, waypoint: String, json: String },
    Cancel { robot_id: String, request_id: String, task_id: String, json: String },
}

impl Request {
    pub fn request_id(&self) -> &str {
        match self {
            Request::Task { request_id, .. } | Request::Cancel { request_id, .. } => request_id,
        }
    }
    pub fn json(&self) -> &str {
        match self {
            Request::Task { json, .. } | Request::Cancel { json, .. } => json,
        }
    }
}

/// What an answer on `task_api_responses` meant.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Answer {
    /// RMF booked the task under this id.
    TaskAccepted {
        robot_id: String,
        task_id: String,
    },
    /// RMF refused the task; its errors as RMF wrote them.
    TaskRefused {
        robot_id: String,
        errors: String,
    },
    Cancelled {
        robot_id: String,
        task_id: String,
    },
    CancelRefused {
        robot_id: String,
        task_id: String,
        errors: String,
    },
    /// An acknowledgement: the request's answer will take longer.
    Acknowledged,
    /// The answer to another requester's request.
    NotOurs,
    /// Ours, but not the JSON the schema says.
    Malformed {
        request_id: String,
        reason: String,
    },
}

#[derive(Debug, Clone)]
struct Tasking {
    fleet: String,
    name: String,
    /// The waypoint (name, x, y) of the newest task RMF accepted, or where the robot stood
    /// when it needed none.
    waypoint: Option<(String, f64, f64)>,
    /// RMF's booking id of that task.
    task_id: Option<String>,
    /// The fleet state's `task_id` is `task_id`.
    running: bool,
    position: Option<(f64, f64)>,
    /// The request awaiting its answer: id, waypoint, deadline.
    pending: Option<(String, (String, f64, f64), f64)>,
    last_sent: f64,
}

/// Per robot, its tasks; the answers awaited.
#[derive(Debug)]
pub(crate) struct Dispatcher {
    policy: TaskPolicy,
    waypoints: Waypoints,
    prefix: String,
    next: u64,
    robots: BTreeMap<String, Tasking>,
    /// Cancel request id → (robot id, task id).
    cancels: BTreeMap<String, (String, String)>,
}

fn millis(now_s: f64) -> i64 {
    (now_s * 1000.0).round() as i64
}

impl Dispatcher {
    /// `prefix` makes request ids unique across processes (the Zenoh session id).
    pub fn new(policy: TaskPolicy, waypoints: Waypoints, prefix: &str) -> Dispatcher {
        Dispatcher {
            policy,
            waypoints,
            prefix: prefix.to_owned(),
            next: 0,
            robots: BTreeMap::new(),
            cancels: BTreeMap::new(),
        }
    }

    /// The booking id of foresight's current task for the robot.
    pub(crate) fn task_of(&self, robot_id: &str) -> Option<&str> {
        self.robots.get(robot_id).and_then(|t| t.task_id.as_deref())
    }

    /// A fleet state's robot, under foresight's id for it.
    pub fn robot_state(&mut self, robot_id: &str, fleet: &str, state: &RobotState) {
        let t = self.robots.entry(robot_id.to_owned()).or_insert_with(|| Tasking {
            fleet: fleet.to_owned(),
            name: state.name.clone(),
            waypoint: None,
            task_id: None,
            running: false,
            position: None,
            pending: None,
            last_sent: f64::NEG_INFINITY,
        });
        t.running = t.task_id.as_deref().is_some_and(|id| id == state.task_id);
        t.position = Some((f64::from(state.location.x), f64::from(state.location.y)));
    }

    fn request_id(&mut self, kind: &str) -> String {
        self.next += 1;
        format!("{}-{kind}-{}", self.prefix, self.next)
    }

    /// The requests a placement of `robot_id` at (x, y, θ) calls for at `now` (seconds):
    /// none, a task, or a cancel and a task. The waypoint is one of `[rmf] level`'s.
    pub fn placement(&mut self, now: f64, robot_id: &str, x: f64, y: f64, theta: f64) -> Vec<Request> {
        let level = self.policy.level.clone();
        self.placement_on(now, robot_id, level.as_deref(), (x, y, theta))
    }

    /// [`Self::placement`] of a target on the RMF level `level` (`None`: a waypoint of any
    /// level): what a site of several levels asks, the placement's level being the robot's.
    pub fn placement_on(
        &mut self,
        now: f64,
        robot_id: &str,
        level: Option<&str>,
        (x, y, theta): (f64, f64, f64),
    ) -> Vec<Request> {
        let policy = &self.policy;
        let Some(t) = self.robots.get_mut(robot_id) else { return vec![] };
        if let Some((_, _, deadline)) = &t.pending {
            if now < *deadline {
                return vec![];
            }
            t.pending = None;
        }
        let Some(w) = self.waypoints.nearest(level, x, y) else { return vec![] };
        let (name, wx, wy) = (w.name.clone(), w.x, w.y);
        let far = |(px, py): (f64, f64)| (px - x).hypot(py - y) > policy.redispatch_distance_m;
        if let Some((current, cx, cy)) = &t.waypoint {
            if *current == name || !far((*cx, *cy)) {
                return vec![];
            }
        }
        let idle = !t.running;
        if idle && t.position.is_some_and(|p| (p.0 - wx).hypot(p.1 - wy) <= policy.redispatch_distance_m) {
            // Already there: nothing to send.
            t.waypoint = Some((name, wx, wy));
            t.task_id = None;
            return vec![];
        }
        if now - t.last_sent < policy.min_redispatch_interval_s {
            return vec![];
        }
        let (fleet, robot) = (t.fleet.clone(), t.name.clone());
        let replaced = t.task_id.clone().filter(|_| t.running);
        let mut out = Vec::new();
        if let Some(task_id) = replaced {
            let request_id = self.request_id("cancel");
            let json = json!({
                "type": "cancel_task_request",
                "task_id": task_id,
                "labels": [format!("requester={}", self.policy.requester)],
            })
            .to_string();
            self.cancels.insert(request_id.clone(), (robot_id.to_owned(), task_id.clone()));
            out.push(Request::Cancel { robot_id: robot_id.to_owned(), request_id, task_id, json });
        }
        let request_id = self.request_id("task");
        let ms = millis(now);
        let json = json!({
            "type": "robot_task_request",
            "robot": robot,
            "fleet": fleet,
            "request": {
                "category": "compose",
                "description": {
                    "category": "go_to_place",
                    "detail": "foresight placement",
                    "phases": [{"activity": {
                        "category": "go_to_place",
                        "description": {"waypoint": name, "orientation": theta},
                    }}],
                },
                "unix_millis_earliest_start_time": ms,
                "unix_millis_request_time": ms,
                "requester": self.policy.requester,
                "fleet_name": fleet,
                "labels": [format!("requester={}", self.policy.requester)],
            },
        })
        .to_string();
        let t = self.robots.get_mut(robot_id).expect("looked up above");
        t.pending = Some((request_id.clone(), (name.clone(), wx, wy), now + self.policy.response_timeout_s));
        t.last_sent = now;
        out.push(Request::Task { robot_id: robot_id.to_owned(), request_id, waypoint: name, json });
        out
    }

    /// An answer on `task_api_responses` (`kind`: the ApiResponse's type) at `now`.
    pub fn answer(&mut self, now: f64, request_id: &str, kind: u8, json: &str) -> Answer {
        let task = self.robots.iter().find_map(|(id, t)| match &t.pending {
            Some((pending, _, _)) if pending == request_id => Some(id.clone()),
            _ => None,
        });
        let cancel = self.cancels.get(request_id).cloned();
        if task.is_none() && cancel.is_none() {
            return Answer::NotOurs;
        }
        if kind == super::msgs::ApiResponse::ACKNOWLEDGE {
            if let Some(t) = task.as_ref().and_then(|id| self.robots.get_mut(id)) {
                if let Some((_, _, deadline)) = &mut t.pending {
                    *deadline = now + self.policy.response_timeout_s;
                }
            }
            return Answer::Acknowledged;
        }
        let malformed = |reason: &str| Answer::Malformed { request_id: request_id.to_owned(), reason: reason.into() };
        let value: Value = match serde_json::from_str(json) {
            Ok(v) => v,
            Err(e) => return malformed(&format!("not JSON: {e}")),
        };
        let Some(success) = value.get("success").and_then(Value::as_bool) else {
            return malformed("no boolean `success`");
        };
        let errors = || value.get("errors").map_or_else(|| "[]".to_owned(), Value::to_string);
        if let Some((robot_id, task_id)) = cancel {
            self.cancels.remove(request_id);
            return if success {
                if let Some(t) = self.robots.get_mut(&robot_id) {
                    if t.task_id.as_deref() == Some(&task_id) {
                        t.running = false;
                    }
                }
                Answer::Cancelled { robot_id, task_id }
            } else {
                Answer::CancelRefused { robot_id, task_id, errors: errors() }
            };
        }
        let robot_id = task.expect("a task or a cancel");
        let t = self.robots.get_mut(&robot_id).expect("found above");
        let (_, waypoint, _) = t.pending.take().expect("pending");
        if !success {
            return Answer::TaskRefused { robot_id, errors: errors() };
        }
        let Some(task_id) = value.pointer("/state/booking/id").and_then(Value::as_str) else {
            return malformed("success without `state.booking.id`");
        };
        t.waypoint = Some(waypoint);
        t.task_id = Some(task_id.to_owned());
        t.running = true;
        Answer::TaskAccepted { robot_id, task_id: task_id.to_owned() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rmf::msgs::Location;
    use crate::rmf::Waypoint;

    fn waypoints() -> Waypoints {
        let w = |name: &str, x: f64, y: f64| Waypoint { name: name.into(), x, y, level: Some("L1".into()) };
        Waypoints::new(vec![w("lobby", 0.0, 0.0), w("ward", 10.0, 0.0), w("lift", 10.0, 10.0)])
    }

    fn dispatcher() -> Dispatcher {
        let policy = TaskPolicy { level: Some("L1".into()), ..TaskPolicy::default() };
        Dispatcher::new(policy, waypoints(), "fs")
    }

    fn state(task_id: &str, mode: u32, x: f32) -> RobotState {
        RobotState {
            name: "r1".into(),
            task_id: task_id.into(),
            mode: RobotMode { mode, ..Default::default() },
            battery_percent: 80.0,
            location: Location { x, y: 0.0, level_name: "L1".into(), ..Default::default() },
            ..Default::default()
        }
    }

    fn accepted(d: &mut Dispatcher, now: f64, r: &Request, id: &str) -> Answer {
        d.answer(now, r.request_id(), 2, &json!({"success": true, "state": {"booking": {"id": id}}}).to_string())
    }

    #[test]
    fn a_placement_is_one_task_until_it_moves_past_the_threshold_then_a_cancel_and_a_task() {
        let mut d = dispatcher();
        d.robot_state("f.r1", "f", &state("", RobotMode::IDLE, 5.0));
        // Near the ward (9.5, 0.3): one task to `ward`, facing the placement's heading.
        let out = d.placement(0.0, "f.r1", 9.5, 0.3, 1.25);
        assert_eq!(out.len(), 1);
        let Request::Task { waypoint, json, request_id, .. } = &out[0] else { panic!("{out:?}") };
        assert_eq!(waypoint, "ward");
        assert_eq!(request_id, "fs-task-1");
        let v: Value = serde_json::from_str(json).unwrap();
        assert_eq!(v["type"], "robot_task_request");
        assert_eq!((v["robot"].as_str(), v["fleet"].as_str()), (Some("r1"), Some("f")));
        assert_eq!(v["request"]["category"], "compose");
        let place = &v["request"]["description"]["phases"][0]["activity"]["description"];
        assert_eq!(place["waypoint"], "ward");
        assert_eq!(place["orientation"], 1.25);
        assert_eq!(v["request"]["unix_millis_request_time"], 0);
        // No second request while the first awaits its answer, nor after it for the same waypoint.
        assert!(d.placement(0.5, "f.r1", 9.0, 0.0, 0.0).is_empty());
        assert_eq!(
            accepted(&mut d, 0.6, &out[0], "task-7"),
            Answer::TaskAccepted { robot_id: "f.r1".into(), task_id: "task-7".into() }
        );
        d.robot_state("f.r1", "f", &state("task-7", RobotMode::MOVING, 6.0));
        for k in 1..100 {
            assert!(d.placement(0.6 + f64::from(k), "f.r1", 9.0 + f64::from(k % 3) * 0.1, 0.0, 0.0).is_empty());
        }
        // The placement moves towards the lift but within 1 m of the ward: still nothing.
        assert!(d.placement(200.0, "f.r1", 10.0, 0.9, 0.0).is_empty());
        // Past the threshold and nearest to the lift: the running task is cancelled, then a new one.
        let out = d.placement(201.0, "f.r1", 10.0, 8.0, 0.0);
        assert_eq!(out.len(), 2, "{out:?}");
        let Request::Cancel { task_id, json, .. } = &out[0] else { panic!("{out:?}") };
        assert_eq!(task_id, "task-7");
        let v: Value = serde_json::from_str(json).unwrap();
        assert_eq!((v["type"].as_str(), v["task_id"].as_str()), (Some("cancel_task_request"), Some("task-7")));
        assert!(matches!(&out[1], Request::Task { waypoint, .. } if waypoint == "lift"));
        let cancelled = d.answer(201.1, out[0].request_id(), 2, r#"{"success": true}"#);
        assert_eq!(cancelled, Answer::Cancelled { robot_id: "f.r1".into(), task_id: "task-7".into() });
        accepted(&mut d, 201.2, &out[1], "task-8");
        assert_eq!(d.task_of("f.r1"), Some("task-8"));
    }

    #[test]
    fn a_placement_on_a_level_is_tasked_to_that_levels_waypoint() {
        // The ward on L2 stands above L1's ward; a placement on L2 goes to L2's, however
        // near L1's is, and one on a level without waypoints gets no task.
        let w = |name: &str, x: f64, level: &str| Waypoint { name: name.into(), x, y: 0.0, level: Some(level.into()) };
        let waypoints = Waypoints::new(vec![w("ward_1", 10.0, "L1"), w("ward_2", 12.0, "L2")]);
        let mut d = Dispatcher::new(TaskPolicy::default(), waypoints, "fs");
        d.robot_state("f.r1", "f", &state("", RobotMode::IDLE, 0.0));
        let out = d.placement_on(0.0, "f.r1", Some("L2"), (10.0, 0.0, 0.0));
        assert!(matches!(&out[..], [Request::Task { waypoint, .. }] if waypoint == "ward_2"), "{out:?}");
        let mut d = Dispatcher::new(TaskPolicy::default(), Waypoints::new(vec![w("ward_1", 10.0, "L1")]), "fs");
        d.robot_state("f.r1", "f", &state("", RobotMode::IDLE, 0.0));
        assert!(d.placement_on(0.0, "f.r1", Some("L3"), (10.0, 0.0, 0.0)).is_empty());
        // Without a level, the nearest of any level's ([rmf] level unset).
        let out = d.placement_on(0.0, "f.r1", None, (10.0, 0.0, 0.0));
        assert!(matches!(&out[..], [Request::Task { waypoint, .. }] if waypoint == "ward_1"), "{out:?}");
    }

    #[test]
    fn re_tasks_wait_for_the_interval_and_a_finished_task_is_not_cancelled() {
        let mut d = dispatcher();
        d.robot_state("f.r1", "f", &state("", RobotMode::IDLE, 5.0));
        let out = d.placement(0.0, "f.r1", 10.0, 0.0, 0.0);
        accepted(&mut d, 0.1, &out[0], "t1");
        // The robot finished: idle, no task.
        d.robot_state("f.r1", "f", &state("", RobotMode::IDLE, 10.0));
        // 5 s later the target is the lift: too soon (interval 10 s).
        assert!(d.placement(5.0, "f.r1", 10.0, 10.0, 0.0).is_empty());
        let out = d.placement(10.0, "f.r1", 10.0, 10.0, 0.0);
        assert_eq!(out.len(), 1, "finished, so nothing to cancel: {out:?}");
        assert!(matches!(&out[0], Request::Task { waypoint, .. } if waypoint == "lift"));
    }

    #[test]
    fn a_robot_at_the_waypoint_is_not_sent_and_unknown_robots_get_nothing() {
        let mut d = dispatcher();
        d.robot_state("f.r1", "f", &state("", RobotMode::IDLE, 9.6));
        assert!(d.placement(0.0, "f.r1", 9.0, 0.5, 0.0).is_empty());
        assert!(d.placement(0.0, "rosbot", 9.0, 0.5, 0.0).is_empty());
    }

    #[test]
    fn refusals_timeouts_and_acknowledgements() {
        let mut d = dispatcher();
        d.robot_state("f.r1", "f", &state("", RobotMode::IDLE, 5.0));
        let out = d.placement(0.0, "f.r1", 0.0, 0.0, 0.0);
        let refused = d.answer(0.5, out[0].request_id(), 2, r#"{"success": false, "errors": [{"code": 3}]}"#);
        assert_eq!(refused, Answer::TaskRefused { robot_id: "f.r1".into(), errors: r#"[{"code":3}]"#.into() });
        // A retry only after the interval.
        assert!(d.placement(5.0, "f.r1", 0.0, 0.0, 0.0).is_empty());
        let out = d.placement(10.0, "f.r1", 0.0, 0.0, 0.0);
        assert_eq!(out.len(), 1);
        // Acknowledged at 14 s: the deadline moves to 19 s, so nothing at 16 s, a retry at 20 s
        // (the interval has passed too).
        assert_eq!(d.answer(14.0, out[0].request_id(), 1, ""), Answer::Acknowledged);
        assert!(d.placement(16.0, "f.r1", 0.0, 0.0, 0.0).is_empty());
        let out = d.placement(20.0, "f.r1", 0.0, 0.0, 0.0);
        assert_eq!(out.len(), 1);
        assert_eq!(d.answer(20.5, "someone-else-1", 2, "{}"), Answer::NotOurs);
        assert!(matches!(d.answer(20.5, out[0].request_id(), 2, "{"), Answer::Malformed { .. }));
    }

    #[test]
    fn availability_follows_mode_task_and_battery() {
        let ok = |s: &RobotState, ours: Option<&str>| robot_available(s, ours, 20.0);
        assert!(ok(&state("", RobotMode::IDLE, 0.0), None));
        assert!(ok(&state("", RobotMode::CHARGING, 0.0), None));
        assert!(!ok(&state("clean-3", RobotMode::IDLE, 0.0), None), "another requester's task");
        assert!(!ok(&state("", RobotMode::MOVING, 0.0), None), "moving on its own");
        assert!(ok(&state("t1", RobotMode::MOVING, 0.0), Some("t1")), "moving on foresight's task");
        assert!(!ok(&state("t1", RobotMode::MOVING, 0.0), Some("t0")));
        for mode in [
            RobotMode::EMERGENCY,
            RobotMode::ADAPTER_ERROR,
            RobotMode::GOING_HOME,
            RobotMode::DOCKING,
            RobotMode::CLEANING,
        ] {
            assert!(!ok(&state("", mode, 0.0), None), "mode {mode}");
        }
        let mut low = state("", RobotMode::IDLE, 0.0);
        low.battery_percent = 19.5;
        assert!(!ok(&low, None));
    }
}
