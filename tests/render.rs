//! `foresight render --out FILE.png` and `foresight render --from FILE.mcap --every`: the
//! pictures decode (the `image` crate's PNG decoder) to the building's size, with the
//! regions, people and robot targets where the scenario and the recording put them.

use crate::util::{foresight, path_str, stderr, stdout};
use foresight::demo::demo::demo_scenario;
use foresight::proto;
use foresight::record::{Event, Recording};
use image::{Rgba, RgbaImage};
use prost::Message as _;
use std::path::Path;

const SCALE: f64 = 40.0;

fn decode(path: &Path) -> RgbaImage {
    image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgba8()
}

#[test]
fn a_png_picture_has_the_building_s_size_and_the_most_likely_region_shaded() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo.png");
    let o = foresight(&["render", "demo", "--pose", "6,5,0.5", "--out", &path_str(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = decode(&out);
    let s = demo_scenario().unwrap();
    let (lo, hi) = s.grid.bounds();
    assert_eq!(
        (img.width(), img.height()),
        (((hi.x - lo.x) * SCALE).round() as u32, ((hi.y - lo.y) * SCALE).round() as u32)
    );
    let px = |x: f64, y: f64| ((x - lo.x) * SCALE, (hi.y - y) * SCALE);
    let pose = foresight::core::geometry::Pose::new(6.0, 5.0, 0.5);
    let belief = s.belief(&pose, None);
    let best = belief.most_likely().unwrap();
    let r = &s.regions[best.index()];
    let ((x0, y1), (x1, y0)) = (px(r.bbox.min.x, r.bbox.min.y), px(r.bbox.max.x, r.bbox.max.y));
    let (mut inside, mut red) = (0, 0);
    for y in (y0 as u32 + 3)..(y1 as u32).saturating_sub(3) {
        for x in (x0 as u32 + 3)..(x1 as u32).saturating_sub(3) {
            let Rgba([r, g, _, _]) = *img.get_pixel(x, y);
            inside += 1;
            red += u32::from(i32::from(r) > i32::from(g) + 40);
        }
    }
    assert!(inside > 100 && red * 5 > inside, "{red} of {inside} pixels of region {best} are shaded red");
    // Free cells outside every region (and away from the person and the path) are the
    // map's white; blocked cells its grey.
    let (mut free, mut white, mut blocked, mut grey) = (0, 0, 0, 0);
    let near_region = |x: f64, y: f64| {
        s.regions.iter().any(|r| {
            x > r.bbox.min.x - 0.5 && x < r.bbox.max.x + 0.5 && y > r.bbox.min.y - 0.5 && y < r.bbox.max.y + 0.5
        })
    };
    for c in (0..s.grid.len()).step_by(7) {
        let cell: foresight::core::grid::Cell = c;
        let p = s.grid.center(cell);
        if near_region(p.x, p.y) || (p - pose.position()).norm() < 1.0 {
            continue;
        }
        let (x, y) = px(p.x, p.y);
        let Rgba([r, g, b, _]) = *img.get_pixel(x as u32, y as u32);
        if s.grid.is_free(cell) {
            free += 1;
            white += u32::from((r, g, b) == (255, 255, 255));
        } else {
            blocked += 1;
            grey += u32::from((r, g, b) == (90, 90, 90));
        }
    }
    assert!(free > 100 && white * 100 >= free * 90, "{white} of {free} free pixels white");
    assert!(blocked > 100 && grey * 100 >= blocked * 90, "{grey} of {blocked} blocked pixels grey");
}

#[test]
fn a_recording_gives_one_png_per_interval_with_the_robots_targets() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("demo.mcap");
    let o = foresight(&["demo", "--seconds", "4", "--no-foxglove", "--record", &path_str(&file)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let frames = dir.path().join("frames");
    let o = foresight(&["render", "--from", &path_str(&file), "--every", "1s", "--out", &path_str(&frames)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("pictures"), "{}", stdout(&o));
    let recording = Recording::open(&file).unwrap();
    let times: Vec<f64> = recording.events.iter().filter_map(Event::time).collect();
    let span = times.iter().copied().fold(f64::MIN, f64::max) - times[0];
    let mut names: Vec<String> =
        std::fs::read_dir(&frames).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    assert_eq!(names.len(), span.floor() as usize + 1, "{span} s recorded: {names:?}");
    let s = demo_scenario().unwrap();
    let (lo, hi) = s.grid.bounds();
    // What each picture shows, as the recording says it: picture k (but the last) is the
    // state at start + (k + 1) s, after every event before the first timed one past that
    // time; the last is the end. A robot whose presence ended (`RobotAlive` false, which the
    // demo's stop may or may not get into the recording, depending on the machine's speed)
    // is not drawn, so the check takes the last picture in which both robots are drawn.
    let start = times[0];
    let mut frames_targets: Vec<std::collections::BTreeMap<String, proto::Pose2D>> = Vec::new();
    let mut targets = std::collections::BTreeMap::new();
    let mut next = start + 1.0;
    for e in &recording.events {
        let t = e.time();
        while t.is_some_and(|t| t > next) {
            frames_targets.push(targets.clone());
            next += 1.0;
        }
        match e {
            Event::Placement { payload, .. } => {
                let p = proto::Placement::decode(&payload[..]).unwrap();
                targets.insert(p.robot_id.clone(), p.target.unwrap());
            }
            Event::RobotAlive { robot_id, alive: false, .. } => {
                targets.remove(robot_id);
            }
            _ => {}
        }
    }
    frames_targets.push(targets);
    assert_eq!(frames_targets.len(), names.len());
    let (k, targets) =
        frames_targets.iter().enumerate().rev().find(|(_, t)| t.len() == 2).expect("a picture with both robots");
    let picture = decode(&frames.join(&names[k]));
    assert_eq!(
        (picture.width(), picture.height()),
        (((hi.x - lo.x) * SCALE).round() as u32, ((hi.y - lo.y) * SCALE).round() as u32)
    );
    // Each robot's latest placement is drawn as a ring of radius 9 px around its target.
    for (robot, t) in targets {
        let (x, y) = ((t.x - lo.x) * SCALE, (hi.y - t.y) * SCALE);
        let ring = [(9.0, 0.0), (-9.0, 0.0), (0.0, 9.0), (0.0, -9.0)];
        let purple = ring
            .iter()
            .filter(|(dx, dy)| {
                let Rgba([r, g, b, _]) = *picture.get_pixel((x + dx) as u32, (y + dy) as u32);
                i32::from(b) > i32::from(g) + 50 && i32::from(r) > i32::from(g) + 20
            })
            .count();
        assert!(purple >= 3, "{robot}'s target ({}, {}) is ringed in picture {k} ({purple} of 4)", t.x, t.y);
    }
    let o = foresight(&["render", "--from", &path_str(&file), "--every", "0s", "--out", &path_str(&frames)]);
    assert!(!o.status.success() && stderr(&o).contains("--every"), "{}", stderr(&o));
    let o = foresight(&["render", "--from", &path_str(&dir.path().join("none.mcap")), "--out", &path_str(&frames)]);
    assert!(!o.status.success() && stderr(&o).contains("none.mcap"), "{}", stderr(&o));
}
