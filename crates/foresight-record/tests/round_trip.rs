//! The writer and the reader against each other and against hand-made files.

use foresight_record::{
    names, Event, InputKind, McapSink, ReadError, Recorder, RecorderOptions, Recording, RecordingHeader, ScenarioFiles,
};
use foresight_wire::{proto, stamp_to_proto, Schema};
use prost::Message;
use std::collections::BTreeMap;
use std::path::Path;

fn header() -> RecordingHeader {
    RecordingHeader {
        site: "lab".into(),
        source: "test".into(),
        config_toml: "site = \"lab\"\n".into(),
        scenario: ScenarioFiles {
            map_yaml: "image: m.pgm\n".into(),
            image_name: "m.pgm".into(),
            image: vec![1, 2, 3, 255],
            objects_yaml: "objects: []\n".into(),
            model_csv: "from,to,count\n".into(),
            level: Some("L2".into()),
        },
        building: None,
    }
}

fn belief(person: &str) -> proto::GoalBelief {
    proto::GoalBelief {
        stamp: Some(stamp_to_proto(10.25)),
        person_id: person.into(),
        person_pose: Some(proto::Pose2D { x: 1.0, y: 2.0, theta: 0.5 }),
        last_region_id: Some(3),
        regions: vec![proto::RegionProbability { region_id: 3, probability: 0.75 }],
        epoch: 1_700_000_000_000,
        level: String::new(),
    }
}

#[test]
fn what_is_written_is_read_back_in_order_with_the_header() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("r.mcap");
    let mut sink = McapSink::create(&path, &header(), 1024).unwrap();
    sink.input("foresight/lab/detections/cam", proto::PersonDetection::NAME, b"\x12\x03cam", 10.0).unwrap();
    sink.robot_alive("r1", true, 10.1).unwrap();
    sink.robot_lease("r2", 2.5, 10.15).unwrap();
    sink.robot_lease("r2", 0.0, 10.2).unwrap();
    // A round's time that no nanosecond timestamp holds exactly.
    let now = 1_765_000_000.123_456_7_f64;
    let placement = proto::Placement { robot_id: "r1".into(), ..Default::default() };
    sink.round(now, 1_700_000_000_000, &[belief("p1")], std::slice::from_ref(&placement)).unwrap();
    sink.input("foresight/lab/robots/r1/state", proto::RobotState::NAME, b"", 10.3).unwrap();
    sink.finish(0, None).unwrap();

    let r = Recording::open(&path).unwrap();
    assert_eq!(r.header, header());
    assert!(r.has_outputs);
    assert_eq!(r.dropped, Some(0));
    assert_eq!(
        r.events,
        vec![
            Event::Input {
                key: "foresight/lab/detections/cam".into(),
                kind: InputKind::Detection,
                payload: b"\x12\x03cam".to_vec(),
                received: 10.0
            },
            Event::RobotAlive { robot_id: "r1".into(), alive: true, at: 10.1 },
            Event::RobotLease { robot_id: "r2".into(), lease_s: 2.5, at: 10.15 },
            Event::RobotLease { robot_id: "r2".into(), lease_s: 0.0, at: 10.2 },
            Event::Round { now, epoch: 1_700_000_000_000 },
            Event::Belief { key: "foresight/lab/beliefs/p1".into(), payload: belief("p1").encode_to_vec() },
            Event::Placement { key: "foresight/lab/robots/r1/placement".into(), payload: placement.encode_to_vec() },
            Event::Input {
                key: "foresight/lab/robots/r1/state".into(),
                kind: InputKind::RobotState,
                payload: vec![],
                received: 10.3
            },
        ]
    );
}

#[test]
fn the_recorder_rotates_by_size_and_every_file_is_complete() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("big.mcap");
    let options = RecorderOptions { rotate_bytes: Some(20_000), chunk_bytes: 4096, ..RecorderOptions::new(&path) };
    let recorder = Recorder::start(options, header()).unwrap();
    let handle = recorder.handle();
    // Incompressible payloads, so that the files grow.
    let mut x: u64 = 1;
    let n = 3000;
    for i in 0..n {
        let payload: Vec<u8> = (0..64)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                x as u8
            })
            .collect();
        handle.input("foresight/lab/detections/cam", proto::PersonDetection::NAME, &payload, f64::from(i));
    }
    let summary = recorder.finish().unwrap();
    assert_eq!(summary.dropped, 0);
    assert!(summary.files.len() >= 3, "{:?}", summary.files);
    assert_eq!(summary.files[0], path);
    assert_eq!(summary.files[1], dir.path().join("big-0001.mcap"));
    let mut total = 0;
    for f in &summary.files {
        let r = Recording::open(f).unwrap();
        assert_eq!(r.header, header(), "{}", f.display());
        total += r.events.len();
    }
    assert_eq!(total, n as usize);
    assert_eq!(summary.messages, n as u64);
}

#[test]
fn a_site_level_is_kept_in_the_metadata_and_a_recording_without_one_names_none() {
    let dir = tempfile::tempdir().unwrap();
    let unnamed = RecordingHeader { scenario: ScenarioFiles { level: None, ..header().scenario }, ..header() };
    for (name, h) in [("named.mcap", header()), ("unnamed.mcap", unnamed)] {
        let path = dir.path().join(name);
        McapSink::create(&path, &h, 1024).unwrap().finish(0, None).unwrap();
        let r = Recording::open(&path).unwrap();
        assert_eq!(r.header.scenario.level, h.scenario.level, "{name}");
        // The metadata as the reader finds it (by the mcap crate's own reader).
        let bytes = std::fs::read(&path).unwrap();
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        let index = summary.metadata_indexes.iter().find(|m| m.name == names::METADATA).unwrap();
        let meta = mcap::read::metadata(&bytes, index).unwrap().metadata;
        assert_eq!(meta.get("level"), h.scenario.level.as_ref(), "{name}");
    }
}

fn write_raw(path: &Path, f: impl FnOnce(&mut mcap::Writer<std::fs::File>)) {
    let mut w = mcap::WriteOptions::new().create(std::fs::File::create(path).unwrap()).unwrap();
    f(&mut w);
    w.finish().unwrap();
}

#[test]
fn a_channel_without_a_schema_or_a_file_without_the_header_is_an_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("noschema.mcap");
    write_raw(&path, |w| {
        let c = w.add_channel(0, "foresight/lab/detections/cam", "protobuf", &BTreeMap::new()).unwrap();
        let header = mcap::records::MessageHeader { channel_id: c, sequence: 0, log_time: 0, publish_time: 0 };
        w.write_to_known_channel(&header, b"").unwrap();
    });
    let e = Recording::open(&path).unwrap_err();
    assert!(matches!(e, ReadError::Invalid { .. }));
    let e = e.to_string();
    assert!(e.contains("noschema.mcap") && e.contains("`foresight/lab/detections/cam` has no schema"), "{e}");

    let path = dir.path().join("plain.mcap");
    write_raw(&path, |_| {});
    let e = Recording::open(&path).unwrap_err().to_string();
    assert!(e.contains("plain.mcap") && e.contains(names::METADATA), "{e}");
}

#[test]
fn a_whole_buildings_levels_and_layout_are_read_back_as_written() {
    use foresight_core::building::{Portal, PortalKind, PortalStop};
    use foresight_record::{BuildingLayout, BuildingRecord};
    let lift = Portal {
        name: "lift".into(),
        kind: PortalKind::Lift,
        stops: vec![
            PortalStop { level: 0, position: nalgebra::Point2::new(1.5, 2.25) },
            PortalStop { level: 1, position: nalgebra::Point2::new(1.5, 2.25) },
        ],
        // Not a round number in binary: the layout keeps it to the bit.
        board_cost_m: 20.0 * 1.2,
        per_level_cost_m: 0.1 + 0.2,
    };
    let stairs = Portal { name: "stairs".into(), kind: PortalKind::Stairs, board_cost_m: 0.0, ..lift.clone() };
    let up = ScenarioFiles {
        map_yaml: "image: up.png\n".into(),
        image_name: "up.png".into(),
        image: vec![9, 8, 7],
        objects_yaml: "objects: [{id: a}]\n".into(),
        model_csv: String::new(),
        level: Some("L3".into()),
    };
    let layout = BuildingLayout::new([("L2".to_owned(), 0.0), ("L3".to_owned(), 3.5)], &[lift.clone(), stairs.clone()]);
    let h = RecordingHeader { building: Some(BuildingRecord { levels: vec![up], layout }), ..header() };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("building.mcap");
    McapSink::create(&path, &h, 1024).unwrap().finish(0, None).unwrap();
    let r = Recording::open(&path).unwrap();
    assert_eq!(r.header, h);
    let portals = r.header.building.unwrap().layout.portals().unwrap();
    assert_eq!(portals, [lift, stairs]);
    assert_eq!(portals[0].per_level_cost_m.to_bits(), (0.1f64 + 0.2).to_bits());
    // A one-level recording has none.
    let one = dir.path().join("one.mcap");
    McapSink::create(&one, &header(), 1024).unwrap().finish(0, None).unwrap();
    assert_eq!(Recording::open(&one).unwrap().header.building, None);
}

#[test]
fn a_damaged_chunk_is_reported_as_damage_not_as_what_its_records_seem_to_say() {
    // An uncompressed chunk whose one message has its channel id changed: read naively it
    // is a message on a channel never defined; the chunk's CRC says the file is damaged.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("flipped.mcap");
    let file = std::fs::File::create(&path).unwrap();
    let mut w = mcap::WriteOptions::new().compression(None).calculate_chunk_crcs(true).create(file).unwrap();
    let schema = w.add_schema("foresight.v1.Other", "protobuf", b"\x01").unwrap();
    let channel = w.add_channel(schema, "foresight/lab/other", "protobuf", &BTreeMap::new()).unwrap();
    let header = mcap::records::MessageHeader { channel_id: channel, sequence: 0, log_time: 0, publish_time: 0 };
    w.write_to_known_channel(&header, b"xyz").unwrap();
    w.finish().unwrap();
    let mut bytes = std::fs::read(&path).unwrap();
    // The message record: opcode 0x05, length 2 + 4 + 8 + 8 + 3 = 25, then the channel id.
    let mut record = vec![0x05, 25, 0, 0, 0, 0, 0, 0, 0];
    record.extend(channel.to_le_bytes());
    let at = bytes.windows(record.len()).position(|w| w == record).expect("the message in the chunk");
    bytes[at + 9] ^= 0x40;
    let e = Recording::from_bytes(&path, &bytes).unwrap_err();
    assert!(matches!(e, ReadError::Mcap { .. }), "{e}");
    assert!(e.to_string().contains("flipped.mcap") && !e.to_string().contains("never defined"), "{e}");
}
