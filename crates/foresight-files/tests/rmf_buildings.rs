//! The two Open-RMF buildings of `../shared/maps` imported, against independent
//! expectations: every model of `models_m.csv` (the models in metres, made with the
//! upstream generator's transforms) is an object of its level at its footprint's centre
//! within one cell and of the class that file gives; every nav-graph lane of the building
//! lies on free cells of its level (RMF's lanes keep 0.35 m from every wall, so a wall or a
//! floor drawn in the wrong place shows up as a lane on a blocked cell); each lift's cabin
//! is free on every level it serves. Skipped, with a message, without `../shared`.

use foresight_files::rmf_building::{ModelClasses, RmfBuilding, RESOLUTION_M};
use foresight_sim::PIXEL_FREE;
use std::path::PathBuf;

fn shared(building: &str) -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/maps").join(building);
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("skipping: {} is absent", dir.display());
        None
    }
}

struct Row {
    level: String,
    class: String,
    center: [f64; 2],
}

fn models_m(dir: &std::path::Path) -> Vec<Row> {
    let mut reader = csv::Reader::from_path(dir.join("models_m.csv")).unwrap();
    let headers = reader.headers().unwrap().clone();
    let col = |name: &str| headers.iter().position(|h| h == name).unwrap();
    let (level, class, cx, cy) = (col("level"), col("class15"), col("footprint_cx_m"), col("footprint_cy_m"));
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            Row {
                level: r[level].into(),
                class: r[class].into(),
                center: [r[cx].parse().unwrap(), r[cy].parse().unwrap()],
            }
        })
        .collect()
}

fn check(building: &str, levels: &[(&str, f64)], lifts: usize) {
    let Some(dir) = shared(building) else { return };
    let file = foresight_files::rmf_building::building_file(&dir).expect("one .building.yaml");
    let b = RmfBuilding::load(&file).unwrap();
    let names: Vec<(&str, f64)> = b.levels.iter().map(|l| (l.name.as_str(), l.elevation)).collect();
    assert_eq!(names, levels);
    assert_eq!(b.lifts.len(), lifts);
    let classes = ModelClasses::builtin();
    let expected = models_m(&dir);
    let (mut lanes_checked, mut objects_checked) = (0, 0);
    for level in &b.levels {
        let floor = b.level_floor(&level.name, &classes).unwrap();
        let f = &floor.floor;
        let rows: Vec<&Row> = expected.iter().filter(|r| r.level == level.name && !r.class.is_empty()).collect();
        assert_eq!(f.objects.len(), rows.len(), "{}: objects", level.name);
        for (o, r) in f.objects.iter().zip(&rows) {
            assert_eq!(o.class, r.class, "{}", o.id);
            let d = (o.footprint.center.x - r.center[0]).hypot(o.footprint.center.y - r.center[1]);
            assert!(
                d <= RESOLUTION_M,
                "{}: {d:.3} m from models_m.csv's ({:.3}, {:.3})",
                o.id,
                r.center[0],
                r.center[1]
            );
            objects_checked += 1;
        }
        let free = |x: f64, y: f64| {
            let col = ((x - f.origin[0]) / f.resolution).floor() as usize;
            let row = f.height - 1 - ((y - f.origin[1]) / f.resolution).floor() as usize;
            f.pixel(col, row) == PIXEL_FREE
        };
        for lane in &level.lanes {
            let len = (lane.to[0] - lane.from[0]).hypot(lane.to[1] - lane.from[1]);
            let steps = (len / (RESOLUTION_M / 2.0)).ceil().max(1.0) as usize;
            for k in 0..=steps {
                let t = k as f64 / steps as f64;
                let (x, y) =
                    (lane.from[0] + t * (lane.to[0] - lane.from[0]), lane.from[1] + t * (lane.to[1] - lane.from[1]));
                assert!(
                    free(x, y),
                    "{}: lane of graph {} from {:?} to {:?} is blocked at ({x:.2}, {y:.2})",
                    level.name,
                    lane.graph,
                    lane.from,
                    lane.to
                );
            }
            lanes_checked += 1;
        }
        for lift in b.lifts.iter().filter(|l| l.levels.contains(&level.name)) {
            assert!(free(lift.center[0], lift.center[1]), "{}: cabin of {} blocked", level.name, lift.name);
        }
    }
    for lift in &b.lifts {
        assert!(lift.levels.len() >= 2, "{} serves {:?}", lift.name, lift.levels);
    }
    eprintln!("{building}: {objects_checked} objects, {lanes_checked} lanes checked");
    assert!(objects_checked > 0 && lanes_checked > 0);
}

#[test]
fn the_hotel_imports_as_models_m_and_its_nav_graph_says() {
    check("rmf_hotel", &[("L1", 0.0), ("L2", 8.0), ("L3", 16.0)], 2);
}

#[test]
fn the_clinic_imports_as_models_m_and_its_nav_graph_says() {
    check("rmf_clinic", &[("L1", 0.0), ("L2", 10.0)], 4);
}
