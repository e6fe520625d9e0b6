//! What the view shows, as Foxglove messages: pure functions of the scenario and of the
//! node's messages (no I/O, no clock: every time is an argument).
//!
//! Frame `map` throughout (the map frame of interfaces.md, metres, z up). Entity ids:
//! `object/ID`, `region/N`, `person/ID`, `robot/ID`.

use foresight_core::scenario::Scenario;
use foresight_wire::proto;
use foxglove::messages::packed_element_field::NumericType;
use foxglove::messages::scene_entity_deletion::Type as DeletionType;
use foxglove::messages::{
    ArrowPrimitive, Color, CubePrimitive, Duration, Grid, KeyValuePair, LinePrimitive, PackedElementField, Point3,
    Pose, Quaternion, SceneEntity, SceneEntityDeletion, SceneUpdate, SpherePrimitive, TextPrimitive, Timestamp,
    Vector2, Vector3,
};

/// The frame every message is in.
pub(crate) const FRAME: &str = "map";

/// The value of a blocked cell in the map grid (free cells are 0), as in a ROS costmap.
pub const BLOCKED: u8 = 100;

/// Seconds since the Unix epoch as a Foxglove timestamp (0 for what precedes the epoch).
pub fn timestamp(t: f64) -> Timestamp {
    Timestamp::saturating_from_epoch_secs_f64(if t.is_finite() { t } else { 0.0 })
}

fn stamp_secs(s: Option<&prost_types::Timestamp>) -> f64 {
    s.map_or(0.0, |s| s.seconds as f64 + f64::from(s.nanos) * 1e-9)
}

fn pose(x: f64, y: f64, z: f64, yaw: f64) -> Pose {
    Pose {
        position: Some(Vector3 { x, y, z }),
        orientation: Some(Quaternion { x: 0.0, y: 0.0, z: (yaw / 2.0).sin(), w: (yaw / 2.0).cos() }),
    }
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Option<Color> {
    Some(Color { r, g, b, a })
}

fn text(x: f64, y: f64, z: f64, size: f64, c: Option<Color>, s: String) -> TextPrimitive {
    TextPrimitive {
        pose: Some(pose(x, y, z, 0.0)),
        billboard: true,
        font_size: size,
        scale_invariant: true,
        color: c,
        text: s,
    }
}

fn line(points: &[(f64, f64, f64)], thickness: f64, c: Option<Color>) -> LinePrimitive {
    LinePrimitive {
        r#type: foxglove::messages::line_primitive::Type::LineStrip as i32,
        pose: Some(pose(0.0, 0.0, 0.0, 0.0)),
        thickness,
        scale_invariant: false,
        points: points.iter().map(|&(x, y, z)| Point3 { x, y, z }).collect(),
        color: c,
        colors: vec![],
        indices: vec![],
    }
}

fn lifetime(seconds: f64) -> Option<Duration> {
    (seconds > 0.0).then(|| Duration::saturating_from_secs_f64(seconds))
}

fn entity(id: String, at: f64, lifetime_s: f64) -> SceneEntity {
    SceneEntity {
        timestamp: Some(timestamp(at)),
        frame_id: FRAME.into(),
        id,
        lifetime: lifetime(lifetime_s),
        frame_locked: false,
        ..Default::default()
    }
}

fn meta(key: &str, value: impl ToString) -> KeyValuePair {
    KeyValuePair { key: key.into(), value: value.to_string() }
}

/// The inflated occupancy grid: one `uint8` field `occupancy` per cell, 0 free and
/// [`BLOCKED`] otherwise, rows from the bottom (the grid's own order), the map's origin
/// at the lower-left corner.
pub(crate) fn map_grid(s: &Scenario, at: f64) -> Grid {
    let g = &s.grid;
    let (w, h) = (g.width(), g.height());
    let mut data = Vec::with_capacity(w * h);
    for row in 0..h {
        for col in 0..w {
            data.push(if g.is_free(g.cell(col, row)) { 0 } else { BLOCKED });
        }
    }
    let o = g.origin();
    Grid {
        timestamp: Some(timestamp(at)),
        frame_id: FRAME.into(),
        pose: Some(pose(o.x, o.y, 0.0, 0.0)),
        column_count: w as u32,
        cell_size: Some(Vector2 { x: g.resolution(), y: g.resolution() }),
        row_stride: w as u32,
        cell_stride: 1,
        fields: vec![PackedElementField { name: "occupancy".into(), offset: 0, r#type: NumericType::Uint8 as i32 }],
        data: data.into(),
    }
}

/// The objects, as boxes of their footprints and height (0.8 m without a `z_range`),
/// each with its id and class as metadata.
pub(crate) fn objects_scene(s: &Scenario, at: f64) -> SceneUpdate {
    let entities = s
        .objects
        .iter()
        .map(|o| {
            let (z0, z1) = o.z_range.unwrap_or((0.0, 0.8));
            let height = (z1 - z0).max(0.05);
            let f = &o.footprint;
            SceneEntity {
                cubes: vec![CubePrimitive {
                    pose: Some(pose(f.center.x, f.center.y, z0 + height / 2.0, f.yaw)),
                    size: Some(Vector3 { x: f.width, y: f.depth, z: height }),
                    color: color(0.23, 0.44, 0.71, 0.8),
                }],
                metadata: vec![meta("id", &o.id), meta("class", &o.class)],
                ..entity(format!("object/{}", o.id), at, 0.0)
            }
        })
        .collect();
    SceneUpdate { deletions: vec![], entities }
}

/// The activity regions, each a flat box over its bounding box whose colour goes from grey
/// (nobody walks there) to red as `mass[region]`, the summed probability over the people,
/// grows (1 or more: full red), with `R<id> <mass>` as a label and the mass as metadata.
pub(crate) fn regions_scene(s: &Scenario, mass: &[f64], at: f64) -> SceneUpdate {
    let entities = s
        .regions
        .iter()
        .map(|r| {
            let m = mass.get(r.id.index()).copied().unwrap_or(0.0);
            let k = m.clamp(0.0, 1.0);
            let (w, d) = (r.bbox.max.x - r.bbox.min.x, r.bbox.max.y - r.bbox.min.y);
            SceneEntity {
                cubes: vec![CubePrimitive {
                    pose: Some(pose(r.center.x, r.center.y, 0.01, 0.0)),
                    size: Some(Vector3 { x: w.max(0.1), y: d.max(0.1), z: 0.02 }),
                    color: color(0.55 + 0.45 * k, 0.55 - 0.3 * k, 0.55 - 0.43 * k, 0.25 + 0.5 * k),
                }],
                texts: vec![text(
                    r.center.x,
                    r.center.y,
                    1.2,
                    14.0,
                    color(0.42, 0.11, 0.04, 1.0),
                    format!("R{} {m:.2}", r.id.0),
                )],
                metadata: vec![meta("region_id", r.id.0), meta("mass", m)],
                ..entity(format!("region/{}", r.id.0), at, 0.0)
            }
        })
        .collect();
    SceneUpdate { deletions: vec![], entities }
}

/// One person from their latest belief: a sphere at the position, an arrow for the
/// heading, a line to the most likely region's centre and the top three regions as text;
/// it disappears `lifetime_s` after the belief unless a newer one replaces it.
pub(crate) fn person_entity(s: &Scenario, b: &proto::GoalBelief, lifetime_s: f64) -> Option<SceneEntity> {
    let p = b.person_pose?;
    let at = stamp_secs(b.stamp.as_ref());
    let top: Vec<String> =
        b.regions.iter().take(3).map(|r| format!("R{} {:.0}%", r.region_id, r.probability * 100.0)).collect();
    let best = b.regions.first().and_then(|r| s.regions.get(r.region_id as usize));
    let lines = best.map_or_else(Vec::new, |r| {
        vec![line(&[(p.x, p.y, 0.9), (r.center.x, r.center.y, 0.9)], 0.05, color(0.1, 0.61, 0.23, 0.9))]
    });
    Some(SceneEntity {
        spheres: vec![SpherePrimitive {
            pose: Some(pose(p.x, p.y, 0.9, 0.0)),
            size: Some(Vector3 { x: 0.45, y: 0.45, z: 1.8 }),
            color: color(0.07, 0.07, 0.07, 0.9),
        }],
        arrows: vec![ArrowPrimitive {
            pose: Some(pose(p.x, p.y, 1.0, p.theta)),
            shaft_length: 0.5,
            shaft_diameter: 0.06,
            head_length: 0.2,
            head_diameter: 0.15,
            color: color(0.95, 0.75, 0.1, 1.0),
        }],
        lines,
        texts: vec![text(
            p.x,
            p.y,
            2.1,
            12.0,
            color(0.0, 0.0, 0.0, 1.0),
            format!("{}: {}", b.person_id, top.join(" · ")),
        )],
        metadata: vec![
            meta("person_id", &b.person_id),
            meta("best_region", b.regions.first().map_or(-1, |r| i64::from(r.region_id))),
        ],
        ..entity(format!("person/{}", b.person_id), at, lifetime_s)
    })
}

/// One robot: a box at its pose with an arrow for its heading, and with a placement a
/// sphere at the target and a line to it; the target's coordinates are also metadata
/// (`target_x`, `target_y`, and `placement_stamp`, the placement's stamp in seconds).
pub(crate) fn robot_entity(
    robot_id: &str,
    state: Option<&proto::Pose2D>,
    placement: Option<&proto::Placement>,
    at: f64,
    lifetime_s: f64,
) -> SceneEntity {
    let mut e = entity(format!("robot/{robot_id}"), at, lifetime_s);
    e.metadata.push(meta("robot_id", robot_id));
    if let Some(p) = state {
        e.cubes.push(CubePrimitive {
            pose: Some(pose(p.x, p.y, 0.3, p.theta)),
            size: Some(Vector3 { x: 0.6, y: 0.5, z: 0.6 }),
            color: color(0.5, 0.2, 0.7, 0.9),
        });
        e.arrows.push(ArrowPrimitive {
            pose: Some(pose(p.x, p.y, 0.65, p.theta)),
            shaft_length: 0.5,
            shaft_diameter: 0.06,
            head_length: 0.2,
            head_diameter: 0.15,
            color: color(0.5, 0.2, 0.7, 1.0),
        });
        e.texts.push(text(p.x, p.y, 1.1, 12.0, color(0.3, 0.1, 0.45, 1.0), robot_id.to_owned()));
    }
    if let Some(t) = placement.and_then(|pl| pl.target) {
        e.spheres.push(SpherePrimitive {
            pose: Some(pose(t.x, t.y, 0.15, 0.0)),
            size: Some(Vector3 { x: 0.35, y: 0.35, z: 0.3 }),
            color: color(0.5, 0.2, 0.7, 0.6),
        });
        if let Some(p) = state {
            e.lines.push(line(&[(p.x, p.y, 0.3), (t.x, t.y, 0.15)], 0.04, color(0.5, 0.2, 0.7, 0.8)));
        }
        let stamp = stamp_secs(placement.and_then(|pl| pl.stamp.as_ref()));
        e.metadata.extend([meta("target_x", t.x), meta("target_y", t.y), meta("placement_stamp", stamp)]);
    }
    e
}

/// Deletes the entities with these ids.
pub(crate) fn deletions(ids: impl IntoIterator<Item = String>, at: f64) -> SceneUpdate {
    let deletions = ids
        .into_iter()
        .map(|id| SceneEntityDeletion { timestamp: Some(timestamp(at)), r#type: DeletionType::MatchingId as i32, id })
        .collect();
    SceneUpdate { deletions, entities: vec![] }
}

/// The summed probability of each region over `beliefs`.
pub fn region_mass<'a>(regions: usize, beliefs: impl IntoIterator<Item = &'a proto::GoalBelief>) -> Vec<f64> {
    let mut mass = vec![0.0; regions];
    for b in beliefs {
        for r in &b.regions {
            if let Some(m) = mass.get_mut(r.region_id as usize) {
                *m += r.probability;
            }
        }
    }
    mass
}

#[cfg(test)]
mod tests {
    use super::*;
    use foresight_core::scenario::Scenario;
    use nalgebra::Point2;

    fn demo() -> Scenario {
        let files = foresight_files::scenario::ScenarioFiles::builtin_demo();
        foresight_files::scenario::build_scenario(files, &foresight_files::LoadOptions::default()).unwrap().scenario
    }

    #[test]
    fn the_grid_places_each_cell_where_the_map_has_it() {
        let s = demo();
        let g = map_grid(&s, 10.0);
        let (o, size) = (g.pose.unwrap().position.unwrap(), g.cell_size.unwrap());
        let (lo, hi) = s.grid.bounds();
        // Points all over the map: the cell a viewer draws there (from the message's
        // origin, cell size and strides) is blocked exactly where the map's is.
        let mut checked = 0;
        for i in 0..40 {
            for j in 0..30 {
                let p = Point2::new(
                    lo.x + (hi.x - lo.x) * (f64::from(i) + 0.37) / 40.0,
                    lo.y + (hi.y - lo.y) * (f64::from(j) + 0.61) / 30.0,
                );
                let (col, row) = (((p.x - o.x) / size.x) as usize, ((p.y - o.y) / size.y) as usize);
                let value = g.data[row * g.row_stride as usize + col * g.cell_stride as usize];
                let free = s.grid.is_free(s.grid.cell_at(p).unwrap());
                assert_eq!(value == 0, free, "at {p}");
                assert!(value == 0 || value == BLOCKED);
                checked += 1;
            }
        }
        assert_eq!(checked, 1200);
        assert_eq!(g.data.len(), g.column_count as usize * s.grid.height());
        assert_eq!(g.timestamp.unwrap().sec(), 10);
    }

    fn belief(person: &str, probabilities: &[(u32, f64)]) -> proto::GoalBelief {
        proto::GoalBelief {
            stamp: Some(prost_types::Timestamp { seconds: 5, nanos: 0 }),
            person_id: person.into(),
            person_pose: Some(proto::Pose2D { x: 1.0, y: 1.0, theta: 0.5 }),
            last_region_id: None,
            regions: probabilities
                .iter()
                .map(|&(region_id, probability)| proto::RegionProbability { region_id, probability })
                .collect(),
            epoch: 1,
            level: String::new(),
        }
    }

    #[test]
    fn regions_are_coloured_by_the_summed_probability_over_the_people() {
        let s = demo();
        let a = belief("a", &[(2, 0.75), (0, 0.25)]);
        let b = belief("b", &[(2, 0.5), (1, 0.5), (999, 0.0)]);
        let mass = region_mass(s.regions.len(), [&a, &b]);
        assert_eq!((mass[0], mass[1], mass[2]), (0.25, 0.5, 1.25));
        let scene = regions_scene(&s, &mass, 5.0);
        assert_eq!(scene.entities.len(), s.regions.len());
        let red = |i: usize| scene.entities[i].cubes[0].color.unwrap().r;
        assert!(red(2) > red(1) && red(1) > red(0) && red(0) > red(3), "more mass, more red");
        assert_eq!(scene.entities[2].metadata[1].value, "1.25");
    }

    #[test]
    fn a_person_points_at_the_most_likely_region_and_expires() {
        let s = demo();
        let e = person_entity(&s, &belief("p", &[(3, 0.6), (1, 0.4)]), 3.0).unwrap();
        assert_eq!(e.id, "person/p");
        assert_eq!(e.lifetime.unwrap().sec(), 3);
        let end = e.lines[0].points[1];
        assert_eq!((end.x, end.y), (s.regions[3].center.x, s.regions[3].center.y));
        assert!(e.texts[0].text.contains("R3 60%"), "{}", e.texts[0].text);
        let q = e.arrows[0].pose.unwrap().orientation.unwrap();
        assert!((2.0 * q.z.atan2(q.w) - 0.5).abs() < 1e-12, "the heading");
        let mut no_pose = belief("q", &[]);
        no_pose.person_pose = None;
        assert!(person_entity(&s, &no_pose, 3.0).is_none());
    }

    #[test]
    fn a_robot_shows_its_target_and_the_line_to_it() {
        let placement = proto::Placement {
            stamp: Some(prost_types::Timestamp { seconds: 7, nanos: 500_000_000 }),
            robot_id: "r".into(),
            target: Some(proto::Pose2D { x: 4.0, y: -2.0, theta: 0.0 }),
            expected_distance_m: 1.0,
            person_ids: vec![],
            epoch: 1,
            expected_latency_s: None,
            level: String::new(),
        };
        let at = proto::Pose2D { x: 1.0, y: 1.0, theta: 0.0 };
        let e = robot_entity("r", Some(&at), Some(&placement), 8.0, 10.0);
        let target = e.spheres[0].pose.unwrap().position.unwrap();
        assert_eq!((target.x, target.y), (4.0, -2.0));
        let md: std::collections::BTreeMap<_, _> =
            e.metadata.iter().map(|kv| (kv.key.as_str(), kv.value.as_str())).collect();
        assert_eq!((md["target_x"], md["target_y"], md["placement_stamp"]), ("4", "-2", "7.5"));
        assert_eq!(e.lines[0].points.len(), 2);
        let alone = robot_entity("r", None, None, 8.0, 10.0);
        assert!(alone.spheres.is_empty() && alone.cubes.is_empty() && alone.lines.is_empty());
        let d = deletions(["robot/r".to_owned()], 9.0);
        assert_eq!(d.deletions[0].id, "robot/r");
    }
}
