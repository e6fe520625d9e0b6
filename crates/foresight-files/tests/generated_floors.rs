//! Generated floors: valid, reachable and deterministic, checked independently of the core.
//!
//! Two independent checks of reachability: a test-local flood fill and region
//! identification written from docs/method.md §1 and §8 (independent of the core, so that a bug
//! in one does not hide in the other), and the core itself: the files written out are
//! loaded with `files::load_scenario`, and the core's regions and distance fields must
//! connect every region goal with every other.

use foresight_core::geometry::Aabb;
use foresight_core::objects::SemanticObject;
use foresight_files::writer::write_scenario;
use foresight_sim::check::{components, inflated_free, INFLATION_RADIUS};
use foresight_sim::*;

/// Region identification as docs/method.md §1 reads it: overlap merge (with the z test), then
/// agglomerative merge of centres < 2.0 m apart, closest pair first. Returns the regions'
/// bounding boxes and object indices.
fn regions(objects: &[SemanticObject]) -> Vec<(Aabb, Vec<usize>)> {
    let n = objects.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], i: usize) -> usize {
        let mut i = i;
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    let z_ok = |a: &SemanticObject, b: &SemanticObject| match (a.z_range, b.z_range) {
        (Some((a0, a1)), Some((b0, b1))) => {
            let gap = (b0 - a1).max(a0 - b1);
            gap <= 0.05 * (a1 - a0).max(b1 - b0)
        }
        _ => true,
    };
    for i in 0..n {
        for j in i + 1..n {
            if objects[i].footprint.overlaps(&objects[j].footprint) && z_ok(&objects[i], &objects[j]) {
                let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                parent[a] = b;
            }
        }
    }
    let mut groups: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for i in 0..n {
        let r = find(&mut parent, i);
        groups.entry(r).or_default().push(i);
    }
    let mut regs: Vec<(Aabb, Vec<usize>)> = groups
        .into_values()
        .map(|m| {
            let b = m.iter().fold(Aabb::empty(), |b, &i| b.union(&objects[i].aabb()));
            (b, m)
        })
        .collect();
    loop {
        let mut best: Option<(f64, usize, usize)> = None;
        for i in 0..regs.len() {
            for j in i + 1..regs.len() {
                let d = (regs[i].0.center() - regs[j].0.center()).norm();
                if d < 2.0 && best.is_none_or(|(bd, _, _)| d < bd) {
                    best = Some((d, i, j));
                }
            }
        }
        let Some((_, i, j)) = best else { break };
        let (bj, mj) = regs.remove(j);
        regs[i].0 = regs[i].0.union(&bj);
        regs[i].1.extend(mj);
    }
    regs
}

/// The free cell nearest `p` within `max` metres (docs/method.md §8: by distance from cell
/// centre, ties to the lower row-major index), as a row-major index.
fn nearest_free(floor: &GeneratedFloor, free: &[bool], p: [f64; 2], max: f64) -> Option<usize> {
    let mut best: Option<(f64, usize)> = None;
    for row in 0..floor.height {
        for col in 0..floor.width {
            let i = row * floor.width + col;
            if !free[i] {
                continue;
            }
            let c = floor.cell_center(col, row);
            let d = (c[0] - p[0]).hypot(c[1] - p[1]);
            if d <= max && best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, i));
            }
        }
    }
    best.map(|(_, i)| i)
}

fn all_floors() -> Vec<(String, GeneratedFloor)> {
    let mut v: Vec<(String, GeneratedFloor)> =
        builtin_floors().into_iter().map(|(name, kind, seed)| (name, generate_floor(kind, seed))).collect();
    v.push(("demo".to_string(), demo_building()));
    v
}

fn files_of(floor: &GeneratedFloor) -> Vec<(String, Vec<u8>)> {
    let dir = tempfile::tempdir().unwrap();
    write_scenario(dir.path(), floor).unwrap();
    ["map.yaml", "map.pgm", "objects.yaml"]
        .iter()
        .map(|n| (n.to_string(), std::fs::read(dir.path().join(n)).unwrap()))
        .collect()
}

#[test]
fn same_seed_gives_byte_identical_files() {
    for kind in [FloorKind::Office, FloorKind::Home] {
        let a = files_of(&generate_floor(kind, 42));
        let b = files_of(&generate_floor(kind, 42));
        assert_eq!(a, b, "{kind:?}");
    }
}

#[test]
fn different_seeds_give_different_floors() {
    for kind in [FloorKind::Office, FloorKind::Home] {
        let a = files_of(&generate_floor(kind, 1));
        let b = files_of(&generate_floor(kind, 2));
        assert_ne!(a[1], b[1], "{kind:?}: same map for seeds 1 and 2");
        assert_ne!(a[2], b[2], "{kind:?}: same objects for seeds 1 and 2");
    }
}

#[test]
fn builtin_floors_are_five_office_and_five_home_with_distinct_seeds() {
    let f = builtin_floors();
    assert_eq!(f.len(), 10);
    assert_eq!(f.iter().filter(|(_, k, _)| *k == FloorKind::Office).count(), 5);
    let seeds: std::collections::HashSet<u64> = f.iter().map(|(_, _, s)| *s).collect();
    assert_eq!(seeds.len(), 10);
}

#[test]
fn floors_are_100_to_150_square_metres() {
    for (name, floor) in all_floors() {
        let area = floor.floor_area();
        assert!((100.0..=150.0).contains(&area), "{name}: {area:.1} m² inside the walls");
        // The building outline (walls included): the image minus its margin.
        let outline = (floor.width as f64 * floor.resolution - 2.0 * MARGIN)
            * (floor.height as f64 * floor.resolution - 2.0 * MARGIN);
        assert!((100.0..=150.0).contains(&outline), "{name}: outline {outline:.1} m²");
        for r in &floor.rooms {
            assert!(r.area() >= 3.0, "{name}: room {} has {:.1} m²", r.name, r.area());
        }
        let names: std::collections::HashSet<&str> = floor.rooms.iter().map(|r| r.name.as_str()).collect();
        assert_eq!(names.len(), floor.rooms.len(), "{name}: duplicate room names");
    }
}

#[test]
fn objects_are_valid_unique_and_of_the_papers_classes() {
    const CLASSES: [&str; 15] = [
        "bottle",
        "cup",
        "microwave",
        "chair",
        "table",
        "bed",
        "toilet",
        "handbasin",
        "bathtub",
        "washbasin",
        "cupboard",
        "wardrobe",
        "refrigerator",
        "sofa",
        "laptop",
    ];
    for (name, floor) in all_floors() {
        let w = floor.width as f64 * floor.resolution;
        let h = floor.height as f64 * floor.resolution;
        let inside = |p: nalgebra::Point2<f64>| {
            p.x > floor.origin[0] && p.y > floor.origin[1] && p.x < floor.origin[0] + w && p.y < floor.origin[1] + h
        };
        foresight_core::objects::validate_objects(&floor.objects, inside).unwrap_or_else(|e| panic!("{name}: {e}"));
        for o in &floor.objects {
            assert!(CLASSES.contains(&o.class.as_str()), "{name}: {} has class {}", o.id, o.class);
        }
    }
}

#[test]
fn every_floor_validates() {
    for (name, floor) in all_floors() {
        validate_floor(&floor).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    for seed in 0..6 {
        for kind in [FloorKind::Office, FloorKind::Home] {
            validate_floor(&generate_floor(kind, seed)).unwrap_or_else(|e| panic!("{kind:?} {seed}: {e}"));
        }
    }
}

/// Every region's goal cell (docs/method.md §8) exists and all of them lie in one connected free
/// space, so every region is reachable from every other.
#[test]
fn every_region_goal_is_reachable_from_every_other() {
    for (name, floor) in all_floors() {
        let free = inflated_free(&floor, INFLATION_RADIUS);
        let (labels, _) = components(&free, floor.width, floor.height);
        let regs = regions(&floor.objects);
        let mut label = None;
        for (b, members) in &regs {
            let c = b.center();
            let goal = nearest_free(&floor, &free, [c.x, c.y], 5.0)
                .unwrap_or_else(|| panic!("{name}: region of {} has no goal cell", floor.objects[members[0]].id));
            let l = labels[goal];
            assert_eq!(*label.get_or_insert(l), l, "{name}: region of {} is cut off", floor.objects[members[0]].id);
        }
    }
}

/// Through the core: written out and loaded like any scenario, every region has a goal
/// cell, and its distance field reaches every other region's goal cell. The core's regions
/// are the test-local ones.
#[test]
fn core_reaches_every_region_goal_from_every_other() {
    for (name, floor) in all_floors() {
        let dir = tempfile::tempdir().unwrap();
        write_scenario(dir.path(), &floor).unwrap();
        let loaded = foresight_files::load_scenario(dir.path(), &foresight_files::LoadOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let sc = &loaded.scenario;
        assert_eq!(sc.regions.len(), regions(&floor.objects).len(), "{name}: core and test regions differ");
        let fields: Vec<_> = sc
            .regions
            .iter()
            .map(|r| sc.field(r.id).unwrap_or_else(|| panic!("{name}: region {} has no goal cell", r.id)))
            .collect();
        for (a, fa) in fields.iter().enumerate() {
            for (b, fb) in fields.iter().enumerate() {
                assert!(
                    fa.distance(sc.free_index(), fb.goal()).is_some(),
                    "{name}: region {b} cannot reach region {a}"
                );
            }
        }
    }
}

/// The paper's statistics: up to 110 objects per floor, about 64 objects in about 19
/// regions on average. Prints the per-floor counts (`cargo test -- --nocapture`).
#[test]
fn object_and_region_counts_match_the_paper() {
    let floors: Vec<_> = all_floors().into_iter().filter(|(n, _)| n != "demo").collect();
    let (mut objs, mut regs) = (0usize, 0usize);
    for (name, floor) in &floors {
        let r = regions(&floor.objects).len();
        let o = floor.objects.len();
        println!("{name}: {o} objects, {r} regions, {:.1} m², {} rooms", floor.floor_area(), floor.rooms.len());
        assert!((30..=MAX_OBJECTS).contains(&o), "{name}: {o} objects");
        assert!((10..=30).contains(&r), "{name}: {r} regions");
        objs += o;
        regs += r;
    }
    let (mo, mr) = (objs as f64 / floors.len() as f64, regs as f64 / floors.len() as f64);
    println!("mean: {mo:.1} objects, {mr:.1} regions");
    assert!((55.0..=75.0).contains(&mo), "mean {mo:.1} objects");
    assert!((17.0..=21.0).contains(&mr), "mean {mr:.1} regions");
}

#[test]
fn demo_building_has_40_to_80_objects_and_all_its_groups() {
    let floor = demo_building();
    let n = floor.objects.len();
    assert!((40..=80).contains(&n), "{n} objects");
    let r = regions(&floor.objects).len();
    println!("demo: {n} objects, {r} regions, {:.1} m²", floor.floor_area());
    // Every hand-placed group made it in (one main object per group).
    for id in [
        "office_1_desk_1",
        "office_1_desk_2",
        "office_2_desk_1",
        "office_2_desk_2",
        "office_2_cupboard_1",
        "kitchen_counter_1",
        "kitchen_table_1",
        "meeting_room_table_1",
        "meeting_room_cupboard_1",
        "restroom_toilet_1",
        "bathroom_toilet_1",
        "bathroom_bathtub_1",
        "study_desk_1",
        "living_room_sofa_1",
        "living_room_table_1",
        "living_room_cupboard_1",
        "bedroom_bed_1",
        "bedroom_wardrobe_1",
        "corridor_cupboard_1",
    ] {
        assert!(floor.objects.iter().any(|o| o.id == id), "demo lacks {id}");
    }
}

/// `config/demo/` is `demo_building()` written out; regenerate it with
/// `cargo run -- sim --kind demo --out config/demo` after changing the generator.
#[test]
fn committed_demo_files_match_the_generator() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/demo");
    for (name, bytes) in files_of(&demo_building()) {
        let committed = std::fs::read(dir.join(&name)).unwrap_or_else(|e| panic!("config/demo/{name}: {e}"));
        assert!(committed == bytes, "config/demo/{name} differs from demo_building(); regenerate it");
    }
}

/// Pictures for a human to look at: `FORESIGHT_SIM_PNG=DIR cargo test render_pngs --
/// --ignored` writes one PNG per floor (black walls and furniture, grey inflation, objects
/// outlined by class, region centres as red squares).
#[test]
#[ignore]
fn render_pngs() {
    let Ok(dir) = std::env::var("FORESIGHT_SIM_PNG") else { return };
    std::fs::create_dir_all(&dir).unwrap();
    let scale = 3u32;
    for (name, floor) in all_floors() {
        let free = inflated_free(&floor, INFLATION_RADIUS);
        let mut img = image::RgbImage::new(floor.width as u32 * scale, floor.height as u32 * scale);
        for row in 0..floor.height {
            for col in 0..floor.width {
                let v = floor.pixel(col, row);
                let c = match v {
                    PIXEL_OCCUPIED => [0, 0, 0],
                    PIXEL_UNKNOWN => [150, 150, 170],
                    _ if !free[row * floor.width + col] => [215, 215, 215],
                    _ => [255, 255, 255],
                };
                for dy in 0..scale {
                    for dx in 0..scale {
                        img.put_pixel(col as u32 * scale + dx, row as u32 * scale + dy, image::Rgb(c));
                    }
                }
            }
        }
        let to_px = |x: f64, y: f64| {
            let px = (x - floor.origin[0]) / floor.resolution * scale as f64;
            let py = (floor.height as f64 - (y - floor.origin[1]) / floor.resolution) * scale as f64;
            (px, py)
        };
        let plot = |img: &mut image::RgbImage, x: f64, y: f64, c: [u8; 3]| {
            let (px, py) = to_px(x, y);
            if px >= 0.0 && py >= 0.0 && (px as u32) < img.width() && (py as u32) < img.height() {
                img.put_pixel(px as u32, py as u32, image::Rgb(c));
            }
        };
        for o in &floor.objects {
            let c = match o.class.as_str() {
                "chair" => [0, 150, 0],
                "cup" | "bottle" | "laptop" | "microwave" => [230, 120, 0],
                "table" => [0, 90, 220],
                _ => [160, 0, 200],
            };
            let k = o.footprint.corners();
            for e in 0..4 {
                let (a, b) = (k[e], k[(e + 1) % 4]);
                for s in 0..=60 {
                    let t = s as f64 / 60.0;
                    plot(&mut img, a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t, c);
                }
            }
        }
        for (b, _) in regions(&floor.objects) {
            let c = b.center();
            for dx in -2..=2 {
                for dy in -2..=2 {
                    plot(&mut img, c.x + dx as f64 * 0.02, c.y + dy as f64 * 0.02, [255, 0, 0]);
                }
            }
        }
        img.save(std::path::Path::new(&dir).join(format!("{name}.png"))).unwrap();
    }
}

/// Statistics over many seeds, to check that the built-in floors are typical:
/// `cargo test --release stats_over_many_seeds -- --ignored --nocapture`.
#[test]
#[ignore]
fn stats_over_many_seeds() {
    for kind in [FloorKind::Office, FloorKind::Home] {
        let (mut o, mut r, mut omin, mut omax, mut rmin, mut rmax, mut bad) = (0, 0, usize::MAX, 0, usize::MAX, 0, 0);
        let n = 40;
        for seed in 0..n {
            let f = generate_floor(kind, seed);
            if validate_floor(&f).is_err() {
                bad += 1;
            }
            let (no, nr) = (f.objects.len(), regions(&f.objects).len());
            o += no;
            r += nr;
            (omin, omax, rmin, rmax) = (omin.min(no), omax.max(no), rmin.min(nr), rmax.max(nr));
        }
        println!(
            "{kind:?}: objects mean {:.1} [{omin}, {omax}], regions mean {:.1} [{rmin}, {rmax}], invalid {bad}",
            o as f64 / n as f64,
            r as f64 / n as f64
        );
    }
}

/// The batched observation of every region (two passes, lockstep walks) equals the
/// per-region one, on real floors and at random poses (also blocked and outside ones).
#[test]
fn observing_all_regions_at_once_equals_one_by_one() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
    for (name, floor) in all_floors().into_iter().take(2) {
        let dir = tempfile::tempdir().unwrap();
        write_scenario(dir.path(), &floor).unwrap();
        let loaded = foresight_files::load_scenario(dir.path(), &foresight_files::LoadOptions::default()).unwrap();
        let sc = &loaded.scenario;
        let (lo, hi) = sc.grid.bounds();
        for _ in 0..200 {
            let pose = foresight_core::geometry::Pose::new(
                rng.random_range(lo.x - 1.0..hi.x + 1.0),
                rng.random_range(lo.y - 1.0..hi.y + 1.0),
                rng.random_range(-3.2..3.2),
            );
            let start = sc.start_cell(pose.position());
            let one_by_one: Vec<_> = sc.regions.iter().map(|r| sc.observe_region(&pose, start, r.id)).collect();
            assert_eq!(sc.observe(&pose), one_by_one, "{name} at {pose:?}");
        }
    }
}
