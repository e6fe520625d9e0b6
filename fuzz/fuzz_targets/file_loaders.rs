//! The file loaders on arbitrary input: map.yaml, the PGM/PNG image (header checked before
//! decoding), objects.yaml, the CSV tables. Each gives a value or a `LoadError`, within
//! the default limits, never a panic or an allocation the limits do not allow.
#![no_main]

use foresight_files::csv_tables::{parse_counts, parse_sequences};
use foresight_files::map::{decode_image_within, parse_map_yaml, FileLimits};
use foresight_files::objects::parse_objects_within;
use libfuzzer_sys::fuzz_target;
use std::collections::BTreeMap;
use std::path::Path;

const MAP_YAML: &str =
    "image: m.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

fuzz_target!(|data: &[u8]| {
    let Some((&kind, bytes)) = data.split_first() else { return };
    let text = String::from_utf8_lossy(bytes);
    let limits = FileLimits { max_cells: 1 << 20, ..FileLimits::default() };
    match kind % 5 {
        0 => {
            let _ = parse_map_yaml(Path::new("map.yaml"), &text);
        }
        1 => {
            let meta = parse_map_yaml(Path::new("map.yaml"), MAP_YAML).unwrap();
            if let Ok((w, h, cells)) = decode_image_within(&meta, bytes, &limits) {
                assert_eq!(w * h, cells.len());
                assert!(cells.len() as u64 <= limits.max_cells);
            }
        }
        2 => {
            if let Ok(objects) = parse_objects_within(Path::new("objects.yaml"), &text, &BTreeMap::new(), &limits) {
                assert!(objects.len() <= limits.max_objects);
            }
        }
        3 => {
            let _ = parse_counts(Path::new("model.csv"), &text);
        }
        _ => {
            let _ = parse_sequences(Path::new("interactions.csv"), &text);
        }
    }
});
