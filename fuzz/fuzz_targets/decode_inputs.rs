//! Decode + validate of every input message: any bytes give an observation or a typed
//! error, never a panic, and what validates is usable (finite numbers, bounded ids).
#![no_main]

use foresight_core::tracking::{Detection, InteractionObs, RangeObs, RobotObs, MAX_ID_BYTES};
use foresight_wire::{decode_validated, proto};
use libfuzzer_sys::fuzz_target;

fn id_ok(s: &str) -> bool {
    !s.is_empty() && s.len() <= MAX_ID_BYTES && !s.starts_with('@') && foresight_core::tracking::is_key_chunk(s)
}

fuzz_target!(|data: &[u8]| {
    let Some((&kind, bytes)) = data.split_first() else { return };
    match kind % 4 {
        0 => {
            if let Ok(d) = decode_validated::<proto::PersonDetection, Detection>(bytes) {
                assert!(d.stamp.is_finite() && d.bearing.is_finite() && id_ok(&d.person_id) && id_ok(&d.sensor_id));
                assert!(d.range.is_none_or(|r| r.is_finite() && r >= 0.0));
            }
        }
        1 => {
            if let Ok(r) = decode_validated::<proto::RangeReading, RangeObs>(bytes) {
                assert!(r.range.is_finite() && r.range >= 0.0 && id_ok(&r.person_id));
            }
        }
        2 => {
            if let Ok(i) = decode_validated::<proto::Interaction, InteractionObs>(bytes) {
                assert!(id_ok(&i.person_id));
            }
        }
        _ => {
            if let Ok(r) = decode_validated::<proto::RobotState, RobotObs>(bytes) {
                assert!(r.pose.x.is_finite() && r.pose.y.is_finite() && id_ok(&r.robot_id));
            }
        }
    }
});
