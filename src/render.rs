//! An SVG picture of a scenario and a belief, like the paper's Fig. 10: the map, the
//! objects, the regions shaded by probability, the person and the path to the most
//! likely region. Pure: returns the document as a string.

use base64::Engine;
use foresight_core::belief::Belief;
use foresight_core::geometry::Pose;
use foresight_core::scenario::Scenario;
use nalgebra::Point2;
use std::fmt::Write;

/// Pixels per metre of the picture.
const SCALE: f64 = 40.0;

struct Frame {
    origin: Point2<f64>,
    height_m: f64,
}

impl Frame {
    fn px(&self, p: Point2<f64>) -> (f64, f64) {
        ((p.x - self.origin.x) * SCALE, (self.height_m - (p.y - self.origin.y)) * SCALE)
    }
}

/// The inflated grid as a grey-scale PNG (white free, grey blocked), top row first.
fn map_png(s: &Scenario) -> Vec<u8> {
    let g = &s.grid;
    let (w, h) = (g.width(), g.height());
    let mut img = image::GrayImage::new(w as u32, h as u32);
    for row in 0..h {
        for col in 0..w {
            let v = if g.is_free(g.cell(col, row)) { 255 } else { 90 };
            img.put_pixel(col as u32, (h - 1 - row) as u32, image::Luma([v]));
        }
    }
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).expect("encoding a PNG in memory cannot fail");
    out.into_inner()
}

/// Draws the scenario; with a pose, also the belief and the path to the most likely region.
pub fn render_svg(s: &Scenario, observation: Option<(&Pose, &Belief)>) -> String {
    let (lo, hi) = s.grid.bounds();
    let f = Frame { origin: lo, height_m: hi.y - lo.y };
    let (w, h) = ((hi.x - lo.x) * SCALE, (hi.y - lo.y) * SCALE);
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.1} {h:.1}" font-family="sans-serif">"#
    );
    let png = base64::engine::general_purpose::STANDARD.encode(map_png(s));
    let _ = writeln!(
        svg,
        r#"<image x="0" y="0" width="{w:.1}" height="{h:.1}" style="image-rendering:pixelated" href="data:image/png;base64,{png}"/>"#
    );
    let probability = |i: usize| observation.map_or(0.0, |(_, b)| b.regions[i].probability);
    let max_p = (0..s.regions.len()).map(probability).fold(0.0, f64::max).max(1e-12);
    for r in &s.regions {
        let (x0, y1) = f.px(r.bbox.min);
        let (x1, y0) = f.px(r.bbox.max);
        let p = probability(r.id.index());
        let opacity = 0.08 + 0.6 * p / max_p;
        let _ = writeln!(
            svg,
            r##"<rect x="{x0:.1}" y="{y0:.1}" width="{:.1}" height="{:.1}" fill="#e0451f" fill-opacity="{opacity:.3}" stroke="#a02c10" stroke-width="1.5" stroke-dasharray="5,3"/>"##,
            x1 - x0,
            y1 - y0
        );
        let label = if observation.is_some() { format!("R{} {:.2}", r.id.0, p) } else { format!("R{}", r.id.0) };
        let _ =
            writeln!(svg, r##"<text x="{x0:.1}" y="{:.1}" font-size="13" fill="#6b1d0a">{label}</text>"##, y0 - 3.0);
    }
    for o in &s.objects {
        let pts: Vec<String> =
            o.footprint.corners().iter().map(|c| f.px(*c)).map(|(x, y)| format!("{x:.1},{y:.1}")).collect();
        let _ = writeln!(
            svg,
            r##"<polygon points="{}" fill="#3b6fb6" fill-opacity="0.55" stroke="#1d3d6b" stroke-width="1"><title>{} ({})</title></polygon>"##,
            pts.join(" "),
            o.id,
            o.class
        );
    }
    if let Some((pose, belief)) = observation {
        if let Some(best) = belief.most_likely() {
            let path = s.start_cell(pose.position()).and_then(|c| s.field(best)?.path(&s.grid, s.free_index(), c));
            if let Some(path) = path {
                let pts: Vec<String> =
                    path.iter().map(|&c| f.px(s.grid.center(c))).map(|(x, y)| format!("{x:.1},{y:.1}")).collect();
                let _ = writeln!(
                    svg,
                    r##"<polyline points="{}" fill="none" stroke="#1a9c3a" stroke-width="3"/>"##,
                    pts.join(" ")
                );
            }
        }
        let (x, y) = f.px(pose.position());
        let tip = f.px(Point2::new(pose.x + 0.6 * pose.theta.cos(), pose.y + 0.6 * pose.theta.sin()));
        let _ = writeln!(
            svg,
            r##"<circle cx="{x:.1}" cy="{y:.1}" r="8" fill="#111"/><line x1="{x:.1}" y1="{y:.1}" x2="{:.1}" y2="{:.1}" stroke="#111" stroke-width="4"/>"##,
            tip.0, tip.1
        );
    }
    svg.push_str("</svg>\n");
    svg
}
