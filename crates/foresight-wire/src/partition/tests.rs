//! The partition messages through their bytes and back, and what a peer may not send.

use super::*;
use crate::{decode_bytes, encode};

/// The tests' room twice, a lift between; L1 owned.
fn building() -> Building {
    let (levels, portals, model) =
        foresight_testkit::room_building(&[("L1", 0.0), ("L2", 4.0)], Point2::new(6.0, 4.0), (10.0, 5.0));
    Building::partition(levels, portals, &model, &[0]).unwrap()
}

fn round() -> PeerRound {
    let fix = Fix {
        stamp: 1.0 / 3.0,
        position: Point2::new(5.9, 4.1),
        heading: Some(0.1),
        moving: true,
        source: RangeSource::Depth,
    };
    let forecast = ArrivalForecast {
        position: Point2::new(5.9, 4.1),
        level: 0,
        goals: vec![(5, 0.7, 12.5), (1, 0.2, 3.0)],
        path_m: vec![14.0, 3.0],
        followable: true,
        walking: true,
        dwell_s: 0.0,
    };
    PeerRound {
        handoffs: vec![PersonHandoff {
            person_id: "p".into(),
            level: 0,
            fix,
            last_seen: 0.5,
            last_region: Some(RegionId(1)),
            last_interaction: Some(0.25),
            last_class: Some("refrigerator".into()),
            awaiting: None,
        }],
        claims: vec![Claim { person_id: "u".into(), level: 1, stamp: 7.125 }],
        people: vec![PeerPerson {
            person_id: "p".into(),
            level: 0,
            position: Point2::new(5.9, 4.1),
            shares: vec![(RegionId(5), 0.7), (RegionId(6), 0.1)],
            forecast: Some(forecast),
        }],
    }
}

#[test]
fn a_round_goes_through_its_bytes_and_back_bit_for_bit() {
    let b = building();
    let m = peer_round_message(&b, "L1", 3, 9.5, &round());
    assert_eq!((m.partition.as_str(), m.epoch, m.handoffs[0].level.as_str()), ("L1", 3, "L1"));
    let back: proto::PartitionRound = decode_bytes(&encode(&m)).unwrap();
    assert_eq!(peer_round_from_message(&b, back).unwrap(), round());
}

#[test]
fn tables_go_through_their_bytes_and_back() {
    let b = building();
    let tables = b.level_tables(0).unwrap();
    assert_eq!(tables.stops.len(), 1);
    assert_eq!(tables.stops[0].to_region.len(), 4);
    let back: proto::LevelTables = decode_bytes(&encode(&tables_message(&tables))).unwrap();
    assert_eq!(tables_from_message(back), tables);
}

#[test]
fn a_peers_message_off_the_building_is_refused_naming_the_message_and_field() {
    let b = building();
    let refused = |edit: &dyn Fn(&mut proto::PartitionRound)| {
        let mut m = peer_round_message(&b, "L1", 1, 0.0, &round());
        edit(&mut m);
        peer_round_from_message(&b, m).unwrap_err().to_string()
    };
    assert_eq!(
        refused(&|m| m.handoffs[0].level = "L7".into()),
        "PersonHandoff: level `L7` is not one of the building's"
    );
    assert_eq!(refused(&|m| m.handoffs[0].x = f64::NAN), "PersonHandoff: x is not a finite number");
    assert_eq!(
        refused(&|m| m.handoffs[0].person_id = "a/b".into()),
        "PersonHandoff: person_id is not an id (one key chunk)"
    );
    assert_eq!(refused(&|m| m.claims[0].level = String::new()), "PersonClaim: level `` is not one of the building's");
    assert_eq!(
        refused(&|m| m.people[0].person_id = "p".repeat(1025)),
        "PeerPerson: person_id is not an id (one key chunk)"
    );
    assert_eq!(
        refused(&|m| m.people[0].shares[0].region_id = 8),
        "PeerPerson: shares.region_id 8: the building has 8 regions"
    );
    assert_eq!(
        refused(&|m| m.people[0].forecast.as_mut().unwrap().goals[0].arrival_s = f64::INFINITY),
        "PeerPerson: forecast.goals.arrival_s is not a finite number"
    );
}
