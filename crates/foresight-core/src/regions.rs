//! Activity regions (docs/method.md §1): objects grouped into the places people walk to.
//!
//! Two stages, each to a fixed point: (1) objects whose footprints overlap merge (a cup
//! on a table); (2) regions whose centres are closer than 2.0 m merge, closest pair first,
//! recomputing the merged centre each time. A region's centre is the centre of the
//! bounding box around all its footprints.

use super::geometry::Aabb;
use super::objects::SemanticObject;
use nalgebra::Point2;

/// Dense region id: regions are numbered from 0, sorted by the smallest object id they hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct RegionId(pub u32);

impl RegionId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl std::fmt::Display for RegionId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// An activity region R = (X_R, C_R).
#[derive(Debug, Clone, PartialEq)]
pub struct ActivityRegion {
    pub id: RegionId,
    /// X_R: centre of the bounding box of all footprints.
    pub center: Point2<f64>,
    pub bbox: Aabb,
    /// Indices into the scenario's object list, sorted by object id.
    pub objects: Vec<usize>,
    /// T_R: the unique classes of the region's objects, sorted.
    pub classes: Vec<String>,
}

/// How the stage-2 merge distance is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MergeMetric {
    /// Straight-line distance between centres (the paper).
    #[default]
    Euclidean,
    /// Shortest path through free space, so that objects on two sides of a wall never
    /// merge. The caller supplies the geodesic distance function.
    Geodesic,
}

/// Parameters of region identification.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RegionSettings {
    /// Regions whose centres are closer than this merge (2.0 m, from the paper's survey).
    pub merge_distance_m: f64,
    /// Two objects with z ranges disjoint by more than this fraction of the larger height
    /// do not merge even when their footprints overlap.
    pub z_gap_fraction: f64,
    pub metric: MergeMetric,
}

impl Default for RegionSettings {
    fn default() -> Self {
        Self { merge_distance_m: 2.0, z_gap_fraction: 0.05, metric: MergeMetric::Euclidean }
    }
}

/// Stage 1 test: do two objects belong to one region because they overlap?
pub(crate) fn objects_overlap(a: &SemanticObject, b: &SemanticObject, z_gap_fraction: f64) -> bool {
    if !a.footprint.overlaps(&b.footprint) {
        return false;
    }
    match (a.z_range, b.z_range) {
        (Some((alo, ahi)), Some((blo, bhi))) => {
            let gap = alo.max(blo) - ahi.min(bhi);
            let larger = (ahi - alo).max(bhi - blo);
            gap <= z_gap_fraction * larger
        }
        _ => true,
    }
}

/// Groups objects into activity regions. `geodesic(a, b)` gives the through-free-space
/// distance between two points (`None`: not connected) and is only called with
/// [`MergeMetric::Geodesic`].
pub fn identify_regions(
    objects: &[SemanticObject],
    settings: &RegionSettings,
    geodesic: impl Fn(Point2<f64>, Point2<f64>) -> Option<f64>,
) -> Vec<ActivityRegion> {
    // Stage 1: connected components of the overlap relation (its fixed point).
    let mut groups = overlap_components(objects, settings.z_gap_fraction);
    // Stage 2: agglomerative merge by centre distance, closest pair first.
    let bbox_of = |g: &[usize]| g.iter().fold(Aabb::empty(), |b, &i| b.union(&objects[i].aabb()));
    let mut boxes: Vec<Aabb> = groups.iter().map(|g| bbox_of(g)).collect();
    let distance = |a: &Aabb, b: &Aabb| -> f64 {
        let euclid = nalgebra::distance(&a.center(), &b.center());
        match settings.metric {
            MergeMetric::Euclidean => euclid,
            // Geodesic ≥ Euclidean: only pairs already close enough need a search.
            MergeMetric::Geodesic if euclid >= settings.merge_distance_m => euclid,
            MergeMetric::Geodesic => geodesic(a.center(), b.center()).unwrap_or(f64::INFINITY),
        }
    };
    loop {
        let mut best: Option<(f64, usize, usize)> = None;
        for i in 0..groups.len() {
            for j in i + 1..groups.len() {
                let d = distance(&boxes[i], &boxes[j]);
                if d < settings.merge_distance_m && best.is_none_or(|(bd, _, _)| d < bd) {
                    best = Some((d, i, j));
                }
            }
        }
        let Some((_, i, j)) = best else { break };
        let merged = groups.swap_remove(j);
        boxes.swap_remove(j);
        groups[i].extend(merged);
        boxes[i] = bbox_of(&groups[i]);
    }
    number_regions(objects, groups)
}

/// Union-find over the overlap relation.
fn overlap_components(objects: &[SemanticObject], z_gap_fraction: f64) -> Vec<Vec<usize>> {
    let n = objects.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for i in 0..n {
        let bi = objects[i].aabb();
        for j in i + 1..n {
            let bj = objects[j].aabb();
            let boxes_touch =
                bi.min.x <= bj.max.x && bj.min.x <= bi.max.x && bi.min.y <= bj.max.y && bj.min.y <= bi.max.y;
            if boxes_touch && objects_overlap(&objects[i], &objects[j], z_gap_fraction) {
                let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut groups: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for i in 0..n {
        let root = find(&mut parent, i);
        groups.entry(root).or_default().push(i);
    }
    groups.into_values().collect()
}

/// Sorts each region's objects by id, orders regions by their smallest object id and
/// numbers them densely from 0 (docs/interfaces.md).
fn number_regions(objects: &[SemanticObject], mut groups: Vec<Vec<usize>>) -> Vec<ActivityRegion> {
    for g in &mut groups {
        g.sort_by(|&a, &b| objects[a].id.cmp(&objects[b].id));
    }
    groups.sort_by(|a, b| objects[a[0]].id.cmp(&objects[b[0]].id));
    groups
        .into_iter()
        .enumerate()
        .map(|(k, members)| {
            let bbox = members.iter().fold(Aabb::empty(), |b, &i| b.union(&objects[i].aabb()));
            let mut classes: Vec<String> = members.iter().map(|&i| objects[i].class.clone()).collect();
            classes.sort();
            classes.dedup();
            ActivityRegion { id: RegionId(k as u32), center: bbox.center(), bbox, objects: members, classes }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Footprint;

    fn obj(id: &str, class: &str, x: f64, y: f64, yaw: f64, w: f64, d: f64) -> SemanticObject {
        SemanticObject {
            id: id.into(),
            class: class.into(),
            footprint: Footprint { center: Point2::new(x, y), yaw, width: w, depth: d },
            z_range: None,
        }
    }

    /// Region membership as sorted lists of object ids.
    fn check(objects: &[SemanticObject], expected: &[&[&str]]) {
        let regions = identify_regions(objects, &RegionSettings::default(), |_, _| None);
        let got: Vec<Vec<&str>> =
            regions.iter().map(|r| r.objects.iter().map(|&i| objects[i].id.as_str()).collect()).collect();
        let want: Vec<Vec<&str>> = expected.iter().map(|g| g.to_vec()).collect();
        assert_eq!(got, want);
        for (k, r) in regions.iter().enumerate() {
            assert_eq!(r.id, RegionId(k as u32));
        }
    }

    #[test]
    fn cup_on_table_merges() {
        // Far apart from anything else: only the overlap can merge them.
        check(
            &[obj("table", "table", 0.0, 0.0, 0.0, 1.6, 0.9), obj("cup", "cup", 0.5, 0.3, 0.0, 0.08, 0.08)],
            &[&["cup", "table"]],
        );
    }

    #[test]
    fn chair_at_1_9_m_merges_and_at_2_1_m_does_not() {
        // Table and chair are small (0.1 m) so the bbox centres are the object centres.
        check(
            &[obj("a_table", "table", 0.0, 0.0, 0.0, 0.1, 0.1), obj("b_chair", "chair", 1.9, 0.0, 0.0, 0.1, 0.1)],
            &[&["a_table", "b_chair"]],
        );
        check(
            &[obj("a_table", "table", 0.0, 0.0, 0.0, 0.1, 0.1), obj("b_chair", "chair", 2.1, 0.0, 0.0, 0.1, 0.1)],
            &[&["a_table"], &["b_chair"]],
        );
    }

    #[test]
    fn chain_merges_step_by_step_closest_first() {
        // a(0) b(1.5) c(3.4), point-like. Closest pair a–b (1.5) merges first: centre 0.75.
        // Then {a,b}–c is 2.65 apart: no merge. A single-link rule would chain all three
        // (b–c = 1.9 < 2); the paper's centre-based rule must not.
        check(
            &[
                obj("a", "cup", 0.0, 0.0, 0.0, 0.0, 0.0),
                obj("b", "cup", 1.5, 0.0, 0.0, 0.0, 0.0),
                obj("c", "cup", 3.4, 0.0, 0.0, 0.0, 0.0),
            ],
            &[&["a", "b"], &["c"]],
        );
        // a(0) b(1.9) c(2.8): b–c (0.9) merges first, centre 2.35; then a–{b,c} is 2.35: stop.
        check(
            &[
                obj("a", "cup", 0.0, 0.0, 0.0, 0.0, 0.0),
                obj("b", "cup", 1.9, 0.0, 0.0, 0.0, 0.0),
                obj("c", "cup", 2.8, 0.0, 0.0, 0.0, 0.0),
            ],
            &[&["a"], &["b", "c"]],
        );
        // a(0) b(1.2) c(2.6): a–b merge (1.2) → centre 0.6, then c is 2.0 away (not < 2):
        // stop; with c at 2.5 the merged centre is 1.9 away: all three merge, step by step.
        check(
            &[
                obj("a", "cup", 0.0, 0.0, 0.0, 0.0, 0.0),
                obj("b", "cup", 1.2, 0.0, 0.0, 0.0, 0.0),
                obj("c", "cup", 2.5, 0.0, 0.0, 0.0, 0.0),
            ],
            &[&["a", "b", "c"]],
        );
    }

    #[test]
    fn rotated_footprints_overlap_vs_look_close() {
        // Both 3 m long thin boards rotated 45°: their centres are 2.5 m apart (no
        // stage-2 merge), but board one reaches into board two: stage 1 merges them.
        let a = obj("a", "table", 0.0, 0.0, std::f64::consts::FRAC_PI_4, 4.0, 0.2);
        let b = obj("b", "table", 2.5 / 2f64.sqrt(), 2.5 / 2f64.sqrt(), std::f64::consts::FRAC_PI_4, 4.0, 0.2);
        check(&[a, b], &[&["a", "b"]]);
        // Two parallel boards side by side 0.3 m apart across their width only look close
        // (their bounding boxes overlap) but do not touch; centres 2.12 m apart.
        let a = obj("a", "table", 0.0, 0.0, std::f64::consts::FRAC_PI_4, 4.0, 0.2);
        let b = obj("b", "table", 1.5, -1.5, std::f64::consts::FRAC_PI_4, 4.0, 0.2);
        assert!(a.aabb().max.x > b.aabb().min.x);
        check(&[a, b], &[&["a"], &["b"]]);
    }

    #[test]
    fn disjoint_heights_do_not_merge() {
        let mut shelf = obj("a_shelf", "cupboard", 0.0, 0.0, 0.0, 1.0, 0.4);
        let mut lamp = obj("b_lamp", "cup", 3.0, 0.0, 0.0, 0.1, 0.1);
        shelf.z_range = Some((1.5, 2.0));
        // A lamp on the floor far away (3 m): neither stage merges.
        lamp.z_range = Some((0.0, 0.5));
        check(&[shelf.clone(), lamp.clone()], &[&["a_shelf"], &["b_lamp"]]);
        // Same overlap in 2D, heights 1 m apart: stage 1 refuses, and stage 2 does the
        // merge anyway since centres coincide — so test stage 1 alone.
        let lamp_under = obj("b_lamp", "cup", 0.0, 0.0, 0.0, 0.1, 0.1);
        let mut lamp_under = lamp_under;
        lamp_under.z_range = Some((0.0, 0.5));
        assert!(!objects_overlap(&shelf, &lamp_under, 0.05));
        lamp_under.z_range = Some((0.0, 1.48)); // gap 0.02 ≤ 5 % of 1.48
        assert!(objects_overlap(&shelf, &lamp_under, 0.05));
    }

    #[test]
    fn centre_is_bbox_centre_and_ids_follow_smallest_object_id() {
        let objects = [
            obj("z_bed", "bed", 10.0, 0.0, 0.0, 2.0, 1.0),
            obj("a_table", "table", 0.0, 0.0, 0.0, 1.0, 1.0),
            obj("b_cup", "cup", 0.5, 0.5, 0.0, 0.2, 0.2),
        ];
        let regions = identify_regions(&objects, &RegionSettings::default(), |_, _| None);
        assert_eq!(regions.len(), 2);
        // Region 0 holds a_table and b_cup: bbox x [-0.5, 0.6], y [-0.5, 0.6].
        assert!((regions[0].center - Point2::new(0.05, 0.05)).norm() < 1e-12);
        assert_eq!(regions[0].classes, vec!["cup", "table"]);
        assert_eq!(regions[1].objects, vec![0]);
    }

    #[test]
    fn geodesic_metric_keeps_rooms_apart() {
        let objects = [obj("a", "cup", 0.0, 0.0, 0.0, 0.0, 0.0), obj("b", "cup", 1.0, 0.0, 0.0, 0.0, 0.0)];
        let settings = RegionSettings { metric: MergeMetric::Geodesic, ..Default::default() };
        // A wall between them: the way round is 6 m.
        let regions = identify_regions(&objects, &settings, |_, _| Some(6.0));
        assert_eq!(regions.len(), 2);
        let regions = identify_regions(&objects, &settings, |_, _| Some(1.2));
        assert_eq!(regions.len(), 1);
    }
}
