//! `trajectories.csv` (docs/interfaces.md): `trajectory_id,t,x,y,theta,start_object,goal_object`,
//! one row per pose; object ids are resolved against the scenario's objects.

use super::error::LoadError;
use foresight_core::geometry::Pose;
use foresight_core::scenario::Scenario;
use foresight_core::trajectory::{TimedPose, Trajectory};
use std::collections::HashMap;
use std::path::Path;

pub const HEADER: [&str; 7] = ["trajectory_id", "t", "x", "y", "theta", "start_object", "goal_object"];

struct Partial {
    line: u64,
    start: Option<usize>,
    goal: usize,
    poses: Vec<TimedPose>,
}

/// Parses and validates the file: numbers finite, object ids known, both objects the same
/// on every row of a trajectory, times distinct, positions on the map. Trajectories come
/// back in order of first appearance, poses sorted by time.
pub fn parse_trajectories(path: &Path, text: &str, scenario: &Scenario) -> Result<Vec<Trajectory>, LoadError> {
    let mut rdr = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(text.as_bytes());
    let header = rdr.headers().map_err(|e| LoadError::line(path, 1, e.to_string()))?;
    if header.iter().collect::<Vec<_>>() != HEADER {
        return Err(LoadError::line(path, 1, format!("header must be `{}`", HEADER.join(","))));
    }
    let object = |line: u64, id: &str, field: &str| -> Result<usize, LoadError> {
        scenario
            .object(id)
            .map(|(i, _)| i)
            .ok_or_else(|| LoadError::line(path, line, format!("{field} `{id}` is not an object of the scenario")))
    };
    let mut order: Vec<String> = Vec::new();
    let mut by_id: HashMap<String, Partial> = HashMap::new();
    for rec in rdr.records() {
        let r = rec.map_err(|e| LoadError::line(path, e.position().map_or(0, |p| p.line()), e.to_string()))?;
        let line = r.position().map_or(0, |p| p.line());
        let num = |i: usize| -> Result<f64, LoadError> {
            r[i].parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| LoadError::line(path, line, format!("{} `{}` is not a finite number", HEADER[i], &r[i])))
        };
        let (t, x, y, theta) = (num(1)?, num(2)?, num(3)?, num(4)?);
        if r[0].is_empty() {
            return Err(LoadError::line(path, line, "empty trajectory_id"));
        }
        if !scenario.grid.contains(nalgebra::Point2::new(x, y)) {
            return Err(LoadError::line(path, line, format!("pose ({x}, {y}) is outside the map")));
        }
        let start = if r[5].is_empty() { None } else { Some(object(line, &r[5], "start_object")?) };
        let goal = object(line, &r[6], "goal_object")?;
        let pose = TimedPose { t, pose: Pose::new(x, y, theta) };
        match by_id.get_mut(&r[0]) {
            Some(p) => {
                if p.start != start || p.goal != goal {
                    return Err(LoadError::line(
                        path,
                        line,
                        format!(
                            "trajectory `{}` changes its start_object or goal_object (first row: line {})",
                            &r[0], p.line
                        ),
                    ));
                }
                if p.poses.iter().any(|q| q.t == t) {
                    return Err(LoadError::line(path, line, format!("trajectory `{}` repeats t = {t}", &r[0])));
                }
                p.poses.push(pose);
            }
            None => {
                order.push(r[0].to_string());
                by_id.insert(r[0].to_string(), Partial { line, start, goal, poses: vec![pose] });
            }
        }
    }
    Ok(order
        .into_iter()
        .map(|id| {
            let mut p = by_id.remove(&id).expect("recorded");
            p.poses.sort_by(|a, b| a.t.total_cmp(&b.t));
            Trajectory { id, start_object: p.start, goal_object: p.goal, poses: p.poses }
        })
        .collect())
}

/// Writes trajectories in the same format.
pub fn format_trajectories(scenario: &Scenario, trajectories: &[Trajectory]) -> String {
    let mut out = HEADER.join(",") + "\n";
    for t in trajectories {
        let start = t.start_object.map_or("", |o| scenario.objects[o].id.as_str());
        let goal = &scenario.objects[t.goal_object].id;
        for p in &t.poses {
            out.push_str(&format!(
                "{},{:.3},{:.3},{:.3},{:.4},{start},{goal}\n",
                t.id, p.t, p.pose.x, p.pose.y, p.pose.theta
            ));
        }
    }
    out
}
