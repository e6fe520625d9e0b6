//! The core's beliefs, placements and regions as protobuf messages, and stamps. Each
//! names its building level ([`SiteLevels::wire_name`]).

use crate::{proto, SiteLevels};
use foresight_core::belief::Belief;
use foresight_core::building::Building;
use foresight_core::geometry::Pose;
use foresight_core::regions::RegionId;
use foresight_core::tracking::Stamp;
use nalgebra::Point2;

/// A stamp (seconds since the Unix epoch) as a protobuf timestamp.
pub fn stamp_to_proto(t: Stamp) -> prost_types::Timestamp {
    let seconds = t.floor();
    let nanos = (((t - seconds) * 1e9).round() as i32).clamp(0, 999_999_999);
    prost_types::Timestamp { seconds: seconds as i64, nanos }
}

/// A protobuf timestamp as seconds since the Unix epoch.
pub fn stamp_from_proto(t: &prost_types::Timestamp) -> Stamp {
    t.seconds as f64 + f64::from(t.nanos) * 1e-9
}

/// The RegionMap answered on `foresight/SITE/regions`: every region of every level of the
/// site's `building` (building-wide ids), each naming its level by `levels`; the map's own
/// `level` is the level's name on a one-level site, empty on several.
pub fn region_map(site: &str, building: &Building, levels: &SiteLevels) -> proto::RegionMap {
    let regions = building
        .regions()
        .iter()
        .map(|r| {
            let (level, local) = building.region_level(r.id);
            let scenario = &building.levels()[level].scenario;
            let objects = &scenario.region(local).objects;
            proto::Region {
                id: r.id.0,
                center_x: r.center.x,
                center_y: r.center.y,
                min_x: r.bbox.min.x,
                min_y: r.bbox.min.y,
                max_x: r.bbox.max.x,
                max_y: r.bbox.max.y,
                object_ids: objects.iter().map(|&o| scenario.objects[o].id.clone()).collect(),
                classes: r.classes.clone(),
                level: levels.wire_name(level).to_owned(),
            }
        })
        .collect();
    let level = if levels.count() == 1 { levels.wire_name(0) } else { "" };
    proto::RegionMap { site: site.to_owned(), regions, level: level.to_owned() }
}

/// GoalBelief for one person on the level named `level` (empty: unnamed): regions sorted
/// by probability, descending.
pub fn belief_message(
    person_id: &str,
    stamp: Stamp,
    pose: &Pose,
    last: Option<RegionId>,
    b: &Belief,
    level: &str,
) -> proto::GoalBelief {
    proto::GoalBelief {
        stamp: Some(stamp_to_proto(stamp)),
        person_id: person_id.to_owned(),
        person_pose: Some((*pose).into()),
        last_region_id: last.map(|r| r.0),
        regions: b
            .ranked()
            .into_iter()
            .map(|r| proto::RegionProbability { region_id: r.region.0, probability: r.probability })
            .collect(),
        epoch: 0,
        level: level.to_owned(),
    }
}

/// Placement for one robot on the level named `level`; the target faces the first person
/// it serves.
pub fn placement_message(
    robot_id: &str,
    stamp: Stamp,
    target: Point2<f64>,
    expected_distance_m: f64,
    people: &[(&str, Point2<f64>)],
    level: &str,
) -> proto::Placement {
    let theta = people.first().map_or(0.0, |(_, p)| (p.y - target.y).atan2(p.x - target.x));
    proto::Placement {
        stamp: Some(stamp_to_proto(stamp)),
        robot_id: robot_id.to_owned(),
        target: Some(Pose::new(target.x, target.y, theta).into()),
        expected_distance_m,
        person_ids: people.iter().map(|(id, _)| (*id).to_owned()).collect(),
        epoch: 0,
        expected_latency_s: None,
        level: level.to_owned(),
    }
}

/// The messages of one engine round, as a predictor publishes them with `epoch`, each on
/// its level of `levels` (the node live, and replay from a recording): the beliefs that
/// changed, then one placement per placed robot, in the round's order.
pub fn round_messages(
    round: &foresight_engine::Round<'_>,
    epoch: u64,
    levels: &SiteLevels,
) -> (Vec<proto::GoalBelief>, Vec<proto::Placement>) {
    let beliefs = round
        .beliefs
        .iter()
        .map(|b| proto::GoalBelief {
            epoch,
            ..belief_message(b.person_id, b.stamp, &b.pose, b.last_region, b.belief, levels.wire_name(b.level))
        })
        .collect();
    let placements = round
        .placements
        .iter()
        .map(|p| proto::Placement {
            epoch,
            expected_latency_s: p.expected_latency_s,
            ..placement_message(
                p.robot_id,
                p.stamp,
                p.target,
                p.expected_distance_m,
                &p.people,
                levels.wire_name(p.level),
            )
        })
        .collect();
    (beliefs, placements)
}

#[cfg(test)]
mod tests {
    use super::*;
    use foresight_core::belief::PathObservation;

    #[test]
    fn beliefs_go_out_sorted_with_their_stamp_and_last_region() {
        let obs = |l| Some(PathObservation { length_m: l, heading_error_rad: 0.0 });
        let b = Belief::from_parts(&[0.2, 0.3, 0.5], &[obs(1.0), obs(9.0), None]);
        let m = belief_message("p1", 12.5, &Pose::new(1.0, 2.0, 0.5), Some(RegionId(2)), &b, "");
        assert_eq!(m.person_id, "p1");
        assert_eq!(m.stamp, Some(prost_types::Timestamp { seconds: 12, nanos: 500_000_000 }));
        assert_eq!(m.person_pose, Some(proto::Pose2D { x: 1.0, y: 2.0, theta: 0.5 }));
        assert_eq!(m.last_region_id, Some(2));
        let ids: Vec<u32> = m.regions.iter().map(|r| r.region_id).collect();
        assert_eq!(ids, [0, 1, 2], "0.2/2 > 0.3/10 > unreachable");
        assert_eq!(m.regions[2].probability, 0.0);
        let total: f64 = m.regions.iter().map(|r| r.probability).sum();
        assert!((total - 1.0).abs() < 1e-12);
        let origin = Pose::new(0.0, 0.0, 0.0);
        assert_eq!(belief_message("p", 0.0, &origin, None, &b, "").last_region_id, None);
    }

    #[test]
    fn placements_face_the_first_person_served() {
        let people = [("p", Point2::new(1.0, 3.0))];
        let m = placement_message("r1", 3.0, Point2::new(1.0, 1.0), 4.5, &people, "");
        assert_eq!(m.robot_id, "r1");
        assert_eq!(m.person_ids, ["p"]);
        assert_eq!(m.expected_distance_m, 4.5);
        let t = m.target.unwrap();
        assert_eq!((t.x, t.y), (1.0, 1.0));
        assert!((t.theta - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let alone = placement_message("r1", 3.0, Point2::new(1.0, 1.0), 0.0, &[], "");
        assert_eq!(alone.target.unwrap().theta, 0.0);
    }

    #[test]
    fn every_output_names_the_sites_level_and_an_unnamed_one_leaves_the_bytes_as_without_the_field() {
        use prost::Message as _;
        let obs = |l| Some(PathObservation { length_m: l, heading_error_rad: 0.0 });
        let b = Belief::from_parts(&[0.5, 0.5], &[obs(1.0), obs(2.0)]);
        let pose = Pose::new(1.0, 2.0, 0.5);
        let l1 = "L1";
        assert_eq!(belief_message("p", 1.0, &pose, None, &b, l1).level, "L1");
        assert_eq!(placement_message("r", 1.0, Point2::new(0.0, 0.0), 1.0, &[], l1).level, "L1");
        let unnamed = belief_message("p", 1.0, &pose, None, &b, "");
        assert_eq!(unnamed.level, "");
        // An empty string is not written (proto3): the bytes are those of a message
        // without the field, field by field as prost writes them.
        let without = proto::GoalBelief { level: String::new(), ..belief_message("p", 1.0, &pose, None, &b, l1) };
        assert_eq!(unnamed.encode_to_vec(), without.encode_to_vec());
        let named = belief_message("p", 1.0, &pose, None, &b, l1).encode_to_vec();
        // Field 7, length-delimited (7 << 3 | 2 = 0x3a), 2 bytes, "L1": appended.
        assert_eq!(named, [unnamed.encode_to_vec(), vec![0x3a, 2, b'L', b'1']].concat());
    }

    #[test]
    fn stamps_round_trip() {
        for t in [0.0, 1.25, 1_765_000_000.123_456] {
            let p = stamp_to_proto(t);
            assert!((0..1_000_000_000).contains(&p.nanos));
            let back = p.seconds as f64 + f64::from(p.nanos) * 1e-9;
            assert!((back - t).abs() < 1e-6, "{t} -> {back}");
        }
    }
}
