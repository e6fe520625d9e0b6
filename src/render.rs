//! Pictures of a scenario, like the paper's Fig. 10: the map, the objects, the regions
//! shaded by probability, people with the way to their most likely region, robots and their
//! targets. [`render_svg`] and [`scene_svg`] return an SVG document; [`Rasterizer`] makes a
//! PNG of the same picture (resvg; the map is drawn cell by cell, the rest from the SVG).
//! Pure apart from the system fonts the rasterizer loads once.

use base64::Engine;
use foresight_core::belief::Belief;
use foresight_core::geometry::Pose;
use foresight_core::regions::RegionId;
use foresight_core::scenario::Scenario;
use foresight_wire::proto;
use nalgebra::Point2;
use resvg::{tiny_skia, usvg};
use std::fmt::Write;

/// Pixels per metre of the picture.
pub const SCALE: f64 = 40.0;

/// Grey levels of the map: free and blocked cells.
pub const FREE_GREY: u8 = 255;
pub const BLOCKED_GREY: u8 = 90;

/// Why a picture could not be made.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error("the picture's SVG does not parse: {0}")]
    Svg(String),
    #[error("the map is too large for a picture: {width} × {height} pixels")]
    TooLarge { width: u32, height: u32 },
    #[error("encoding the PNG: {0}")]
    Png(String),
}

/// What a picture shows beside the building.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Scene {
    /// Per region, the summed probability over the people (empty: regions unshaded).
    pub region_mass: Vec<f64>,
    /// The mass shaded darkest; `None`: the largest of `region_mass` (pictures of a
    /// building's levels side by side share the building's largest).
    pub mass_scale: Option<f64>,
    pub people: Vec<PersonMark>,
    pub robots: Vec<RobotMark>,
    /// Ways drawn in green (the path to the most likely region).
    pub paths: Vec<Vec<Point2<f64>>>,
    /// A line of text in the top-left corner.
    pub title: Option<String>,
}

/// A person: where, facing where, and the centre of their most likely region.
#[derive(Debug, Clone, PartialEq)]
pub struct PersonMark {
    pub pose: Pose,
    pub goal: Option<Point2<f64>>,
}

/// A robot: where (if known) and its target (if placed).
#[derive(Debug, Clone, PartialEq)]
pub struct RobotMark {
    pub id: String,
    pub pose: Option<Pose>,
    pub target: Option<Point2<f64>>,
}

impl Scene {
    /// One person's belief, with the shortest path to the most likely region.
    pub fn of_belief(s: &Scenario, pose: &Pose, belief: &Belief) -> Scene {
        let region_mass = belief.regions.iter().map(|r| r.probability).collect();
        Scene {
            region_mass,
            people: vec![PersonMark { pose: *pose, goal: None }],
            robots: vec![],
            paths: belief.most_likely().and_then(|b| shortest_path(s, pose, b)).into_iter().collect(),
            title: None,
            mass_scale: None,
        }
    }

    /// The node's messages: the people's latest beliefs, and each robot's pose and placement.
    pub fn of_messages<'a>(
        s: &Scenario,
        beliefs: impl IntoIterator<Item = &'a proto::GoalBelief>,
        robots: impl IntoIterator<Item = (&'a str, Option<&'a proto::Pose2D>, Option<&'a proto::Placement>)>,
    ) -> Scene {
        let mut region_mass = vec![0.0; s.regions.len()];
        let mut people = Vec::new();
        for b in beliefs {
            for r in &b.regions {
                if let Some(m) = region_mass.get_mut(r.region_id as usize) {
                    *m += r.probability;
                }
            }
            if let Some(p) = b.person_pose {
                let goal = b.regions.first().and_then(|r| s.regions.get(r.region_id as usize)).map(|r| r.center);
                people.push(PersonMark { pose: Pose::new(p.x, p.y, p.theta), goal });
            }
        }
        let robots = robots
            .into_iter()
            .map(|(id, pose, placement)| RobotMark {
                id: id.to_owned(),
                pose: pose.map(|p| Pose::new(p.x, p.y, p.theta)),
                target: placement.and_then(|p| p.target).map(|t| Point2::new(t.x, t.y)),
            })
            .collect();
        Scene { region_mass, people, robots, paths: vec![], title: None, mass_scale: None }
    }
}

/// The shortest path from `pose` to `region`'s goal, as the points of its cells (`None`
/// when the region has no goal or the person no free cell near them).
pub fn shortest_path(s: &Scenario, pose: &Pose, region: RegionId) -> Option<Vec<Point2<f64>>> {
    let start = s.start_cell(pose.position())?;
    let cells = s.field(region)?.path(&s.grid, s.free_index(), start)?;
    Some(cells.iter().map(|&c| s.grid.center(c)).collect())
}

struct Frame {
    origin: Point2<f64>,
    height_m: f64,
}

impl Frame {
    fn px(&self, p: Point2<f64>) -> (f64, f64) {
        ((p.x - self.origin.x) * SCALE, (self.height_m - (p.y - self.origin.y)) * SCALE)
    }
}

/// The picture's size in pixels.
pub fn picture_size(s: &Scenario) -> (f64, f64) {
    let (lo, hi) = s.grid.bounds();
    ((hi.x - lo.x) * SCALE, (hi.y - lo.y) * SCALE)
}

/// The inflated grid as a grey-scale PNG (white free, grey blocked), top row first.
fn map_png(s: &Scenario) -> Vec<u8> {
    let g = &s.grid;
    let (w, h) = (g.width(), g.height());
    let mut img = image::GrayImage::new(w as u32, h as u32);
    for row in 0..h {
        for col in 0..w {
            let v = if g.is_free(g.cell(col, row)) { FREE_GREY } else { BLOCKED_GREY };
            img.put_pixel(col as u32, (h - 1 - row) as u32, image::Luma([v]));
        }
    }
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).expect("encoding a PNG in memory cannot fail");
    out.into_inner()
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn points(f: &Frame, ps: impl IntoIterator<Item = Point2<f64>>) -> String {
    ps.into_iter().map(|p| f.px(p)).map(|(x, y)| format!("{x:.1},{y:.1}")).collect::<Vec<_>>().join(" ")
}

/// Draws the scenario; with a pose, also the belief and the path to the most likely region.
pub fn render_svg(s: &Scenario, observation: Option<(&Pose, &Belief)>) -> String {
    let scene = observation.map_or_else(Scene::default, |(pose, belief)| Scene::of_belief(s, pose, belief));
    scene_svg(s, &scene, true)
}

/// Pixels between two levels drawn side by side.
pub const LEVEL_GAP_PX: f64 = 20.0;

/// Where pictures of the given sizes go side by side, left to right, [`LEVEL_GAP_PX`]
/// apart, top-aligned: each one's x offset, and the whole picture's size.
struct SideBySide {
    offsets: Vec<f64>,
    width: f64,
    height: f64,
}

fn side_by_side(sizes: impl Iterator<Item = (f64, f64)>) -> SideBySide {
    let mut placed = SideBySide { offsets: Vec::new(), width: 0.0, height: 0.0 };
    for (w, h) in sizes {
        if !placed.offsets.is_empty() {
            placed.width += LEVEL_GAP_PX;
        }
        placed.offsets.push(placed.width);
        placed.width += w;
        placed.height = placed.height.max(h);
    }
    placed
}

/// Several levels side by side (a building's, each with its own scene), as one SVG: each
/// level is [`scene_svg`]'s picture of it, nested at its offset.
pub fn levels_svg(levels: &[(&Scenario, &Scene)]) -> String {
    let placed = side_by_side(levels.iter().map(|(s, _)| picture_size(s)));
    let (w, h) = (placed.width, placed.height);
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.1} {h:.1}\" font-family=\"sans-serif\">\n"
    );
    for (&(s, scene), x) in levels.iter().zip(&placed.offsets) {
        let level = scene_svg(s, scene, true);
        let nested =
            level.strip_prefix("<svg ").map_or(level.clone(), |rest| format!("<svg x=\"{x:.1}\" y=\"0\" {rest}"));
        svg.push_str(&nested);
    }
    svg.push_str("</svg>\n");
    svg
}

/// Draws the scenario and `scene`; `with_map` embeds the map as an image (the
/// [`Rasterizer`] draws it itself).
pub fn scene_svg(s: &Scenario, scene: &Scene, with_map: bool) -> String {
    let (lo, hi) = s.grid.bounds();
    let f = Frame { origin: lo, height_m: hi.y - lo.y };
    let (w, h) = picture_size(s);
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.1} {h:.1}" font-family="sans-serif">"#
    );
    if with_map {
        let png = base64::engine::general_purpose::STANDARD.encode(map_png(s));
        let _ = writeln!(
            svg,
            r#"<image x="0" y="0" width="{w:.1}" height="{h:.1}" style="image-rendering:pixelated" href="data:image/png;base64,{png}"/>"#
        );
    }
    let shaded = !scene.region_mass.is_empty();
    let mass = |i: usize| scene.region_mass.get(i).copied().unwrap_or(0.0);
    let max_m = scene.mass_scale.unwrap_or_else(|| (0..s.regions.len()).map(mass).fold(0.0, f64::max)).max(1e-12);
    for r in &s.regions {
        let (x0, y1) = f.px(r.bbox.min);
        let (x1, y0) = f.px(r.bbox.max);
        let m = mass(r.id.index());
        let opacity = 0.08 + 0.6 * m / max_m;
        let _ = writeln!(
            svg,
            r##"<rect x="{x0:.1}" y="{y0:.1}" width="{:.1}" height="{:.1}" fill="#e0451f" fill-opacity="{opacity:.3}" stroke="#a02c10" stroke-width="1.5" stroke-dasharray="5,3"/>"##,
            x1 - x0,
            y1 - y0
        );
        let label = if shaded { format!("R{} {:.2}", r.id.0, m) } else { format!("R{}", r.id.0) };
        let _ =
            writeln!(svg, r##"<text x="{x0:.1}" y="{:.1}" font-size="13" fill="#6b1d0a">{label}</text>"##, y0 - 3.0);
    }
    for o in &s.objects {
        let _ = writeln!(
            svg,
            r##"<polygon points="{}" fill="#3b6fb6" fill-opacity="0.55" stroke="#1d3d6b" stroke-width="1"><title>{} ({})</title></polygon>"##,
            points(&f, o.footprint.corners()),
            escape(&o.id),
            escape(&o.class)
        );
    }
    for path in &scene.paths {
        let _ = writeln!(
            svg,
            r##"<polyline points="{}" fill="none" stroke="#1a9c3a" stroke-width="3"/>"##,
            points(&f, path.iter().copied())
        );
    }
    draw_robots(&mut svg, &f, &scene.robots);
    for p in &scene.people {
        if let Some(goal) = p.goal {
            let _ = writeln!(
                svg,
                r##"<polyline points="{}" fill="none" stroke="#1a9c3a" stroke-width="2.5"/>"##,
                points(&f, [p.pose.position(), goal])
            );
        }
        let (x, y) = f.px(p.pose.position());
        let tip = f.px(Point2::new(p.pose.x + 0.6 * p.pose.theta.cos(), p.pose.y + 0.6 * p.pose.theta.sin()));
        let _ = writeln!(
            svg,
            r##"<circle cx="{x:.1}" cy="{y:.1}" r="8" fill="#111"/><line x1="{x:.1}" y1="{y:.1}" x2="{:.1}" y2="{:.1}" stroke="#111" stroke-width="4"/>"##,
            tip.0, tip.1
        );
    }
    if let Some(title) = &scene.title {
        let _ = writeln!(
            svg,
            r##"<text x="8" y="20" font-size="16" fill="#000" stroke="#fff" stroke-width="3" paint-order="stroke">{}</text>"##,
            escape(title)
        );
    }
    svg.push_str("</svg>\n");
    svg
}

/// Each robot: its pose, its target, and a line to the target unless it waits there.
fn draw_robots(svg: &mut String, f: &Frame, robots: &[RobotMark]) {
    for r in robots {
        // A robot waiting at its target needs no line to it.
        if let Some((p, t)) = r.pose.zip(r.target).filter(|(p, t)| (p.position() - t).norm() > 0.05) {
            let _ = writeln!(
                svg,
                r##"<polyline points="{}" fill="none" stroke="#7a33b3" stroke-width="2.5" stroke-dasharray="6,4"/>"##,
                points(f, [p.position(), t])
            );
        }
        if let Some(t) = r.target {
            let (x, y) = f.px(t);
            let _ = writeln!(
                svg,
                r##"<circle cx="{x:.1}" cy="{y:.1}" r="9" fill="none" stroke="#7a33b3" stroke-width="3"/>"##
            );
        }
        if let Some(p) = r.pose {
            let (x, y) = f.px(p.position());
            let _ = writeln!(
                svg,
                r##"<rect x="{:.1}" y="{:.1}" width="16" height="16" fill="#7a33b3"/><text x="{:.1}" y="{:.1}" font-size="12" fill="#4a1d70">{}</text>"##,
                x - 8.0,
                y - 8.0,
                x + 10.0,
                y - 10.0,
                escape(&r.id)
            );
        }
    }
}

/// Makes PNG pictures; holds the system's fonts (loaded once) for the labels. Without
/// fonts the labels are left out and everything else is drawn.
pub struct Rasterizer {
    options: usvg::Options<'static>,
}

impl Default for Rasterizer {
    fn default() -> Self {
        Self::new()
    }
}

impl Rasterizer {
    pub fn new() -> Self {
        let mut options = usvg::Options::default();
        let db = options.fontdb_mut();
        db.load_system_fonts();
        // `sans-serif` is whatever sans face the system has (fontdb's default, Arial, is
        // rarely installed on Linux).
        let families: Vec<String> = db.faces().flat_map(|f| f.families.iter().map(|(name, _)| name.clone())).collect();
        let sans = ["DejaVu Sans", "Liberation Sans", "Noto Sans", "Arial", "Helvetica"]
            .into_iter()
            .find(|want| families.iter().any(|f| f == want))
            .map(str::to_owned)
            .or_else(|| families.first().cloned());
        if let Some(sans) = sans {
            db.set_sans_serif_family(sans);
        }
        Self { options }
    }

    /// The picture of `scene` as a PNG file's bytes ([`picture_size`], rounded).
    pub fn png(&self, s: &Scenario, scene: &Scene) -> Result<Vec<u8>, RenderError> {
        self.levels_png(&[(s, scene)])
    }

    /// The pictures of several levels side by side as one PNG, as [`levels_svg`] lays
    /// them out: each level drawn as [`Self::png`] draws it, at its offset.
    pub fn levels_png(&self, levels: &[(&Scenario, &Scene)]) -> Result<Vec<u8>, RenderError> {
        let placed = side_by_side(levels.iter().map(|(s, _)| picture_size(s)));
        let (width, height) = (placed.width.round() as u32, placed.height.round() as u32);
        let too_large = || RenderError::TooLarge { width, height };
        if u64::from(width) * u64::from(height) > 400_000_000 {
            return Err(too_large());
        }
        let mut picture = tiny_skia::Pixmap::new(width.max(1), height.max(1)).ok_or_else(too_large)?;
        for (&(s, scene), &x) in levels.iter().zip(&placed.offsets) {
            let (w, h) = picture_size(s);
            let mut pixmap =
                tiny_skia::Pixmap::new((w.round() as u32).max(1), (h.round() as u32).max(1)).ok_or_else(too_large)?;
            self.draw_map(s, &mut pixmap);
            let tree = usvg::Tree::from_str(&scene_svg(s, scene, false), &self.options)
                .map_err(|e| RenderError::Svg(e.to_string()))?;
            resvg::render(&tree, tiny_skia::Transform::identity(), &mut pixmap.as_mut());
            let paint = tiny_skia::PixmapPaint::default();
            picture.draw_pixmap(x.round() as i32, 0, pixmap.as_ref(), &paint, tiny_skia::Transform::identity(), None);
        }
        picture.encode_png().map_err(|e| RenderError::Png(e.to_string()))
    }

    /// The map's cells, scaled without smoothing (as the SVG's pixelated image).
    fn draw_map(&self, s: &Scenario, pixmap: &mut tiny_skia::Pixmap) {
        let g = &s.grid;
        let (w, h) = (g.width() as u32, g.height() as u32);
        let Some(mut cells) = tiny_skia::Pixmap::new(w.max(1), h.max(1)) else { return };
        let data = cells.data_mut();
        for row in 0..g.height() {
            for col in 0..g.width() {
                let v = if g.is_free(g.cell(col, row)) { FREE_GREY } else { BLOCKED_GREY };
                let i = 4 * ((g.height() - 1 - row) * g.width() + col);
                data[i..i + 4].copy_from_slice(&[v, v, v, 255]);
            }
        }
        let k = (SCALE * g.resolution()) as f32;
        let paint = tiny_skia::PixmapPaint { quality: tiny_skia::FilterQuality::Nearest, ..Default::default() };
        pixmap.draw_pixmap(0, 0, cells.as_ref(), &paint, tiny_skia::Transform::from_scale(k, k), None);
    }
}
