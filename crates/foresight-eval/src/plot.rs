//! SVG plots of the benchmark (pure: they return strings): the false-observation sweep
//! (Fig. 8: accuracy and distance over p) and the belief along one trajectory (Fig. 9).

use super::report::Report;
use std::fmt::Write as _;

/// For the competing regions of Fig. 9: no red, which marks the true goal.
const OTHERS: [&str; 6] = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#17becf"];
const COLORS: [&str; 8] = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf"];

/// One panel: data ranges mapped onto a pixel rectangle.
struct Panel {
    left: f64,
    top: f64,
    width: f64,
    height: f64,
    x: (f64, f64),
    y: (f64, f64),
}

impl Panel {
    fn px(&self, x: f64) -> f64 {
        self.left + (x - self.x.0) / (self.x.1 - self.x.0) * self.width
    }
    fn py(&self, y: f64) -> f64 {
        self.top + self.height - (y - self.y.0) / (self.y.1 - self.y.0) * self.height
    }

    /// Frame, grid, ticks and axis labels.
    fn axes(&self, out: &mut String, title: &str, xlabel: &str, ylabel: &str, xticks: &[f64], yticks: &[f64]) {
        let (l, t, w, h) = (self.left, self.top, self.width, self.height);
        let _ = writeln!(out, r##"<rect x="{l}" y="{t}" width="{w}" height="{h}" fill="none" stroke="#333"/>"##);
        for &x in xticks {
            let px = self.px(x);
            let _ = writeln!(
                out,
                r##"<line x1="{px:.1}" y1="{t}" x2="{px:.1}" y2="{}" stroke="#ddd"/><text x="{px:.1}" y="{}" font-size="11" text-anchor="middle">{x}</text>"##,
                t + h,
                t + h + 15.0
            );
        }
        for &y in yticks {
            let py = self.py(y);
            let _ = writeln!(
                out,
                r##"<line x1="{l}" y1="{py:.1}" x2="{}" y2="{py:.1}" stroke="#ddd"/><text x="{}" y="{:.1}" font-size="11" text-anchor="end">{y}</text>"##,
                l + w,
                l - 5.0,
                py + 4.0
            );
        }
        let _ = writeln!(
            out,
            r##"<text x="{}" y="{}" font-size="13" text-anchor="middle" font-weight="bold">{title}</text>"##,
            l + w / 2.0,
            t - 8.0
        );
        let _ = writeln!(
            out,
            r##"<text x="{}" y="{}" font-size="12" text-anchor="middle">{xlabel}</text>"##,
            l + w / 2.0,
            t + h + 32.0
        );
        let (yx, yy) = (l - 40.0, t + h / 2.0);
        let _ = writeln!(
            out,
            r##"<text x="{yx}" y="{yy}" font-size="12" text-anchor="middle" transform="rotate(-90 {yx} {yy})">{ylabel}</text>"##
        );
    }

    fn line(&self, out: &mut String, pts: &[(f64, f64)], color: &str, width: f64, dash: bool) {
        let d: Vec<String> = pts
            .iter()
            .filter(|p| p.1.is_finite())
            .map(|&(x, y)| format!("{:.1},{:.1}", self.px(x), self.py(y)))
            .collect();
        let dash = if dash { r#" stroke-dasharray="5,3""# } else { "" };
        let _ = writeln!(
            out,
            r#"<polyline points="{}" fill="none" stroke="{color}" stroke-width="{width}"{dash}/>"#,
            d.join(" ")
        );
        for p in pts.iter().filter(|p| p.1.is_finite()) {
            let _ =
                writeln!(out, r#"<circle cx="{:.1}" cy="{:.1}" r="2.5" fill="{color}"/>"#, self.px(p.0), self.py(p.1));
        }
    }
}

fn legend(out: &mut String, x: f64, y: f64, entries: &[(String, &str)]) {
    for (i, (name, color)) in entries.iter().enumerate() {
        let yy = y + i as f64 * 16.0;
        let _ = writeln!(
            out,
            r#"<line x1="{x}" y1="{yy}" x2="{}" y2="{yy}" stroke="{color}" stroke-width="3"/><text x="{}" y="{}" font-size="11">{}</text>"#,
            x + 18.0,
            x + 24.0,
            yy + 4.0,
            escape(name)
        );
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

fn svg(width: f64, height: f64, body: &str) -> String {
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" viewBox=\"0 0 {width} {height}\" font-family=\"sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n{body}</svg>\n"
    )
}

/// Fig. 8: (a) accuracy and (b) distance to the true goal over the false-observation
/// probability, one line per method.
pub fn noise_plot(r: &Report) -> String {
    let mut body = String::new();
    let ps = &r.noise_levels;
    let max_d = (0..ps.len())
        .flat_map(|l| (0..r.methods.len()).map(move |m| (l, m)))
        .map(|(l, m)| r.noise(l, m).distance_m)
        .filter(|d| d.is_finite())
        .fold(1.0f64, f64::max);
    let top_d = (max_d / 2.0).ceil() * 2.0;
    let xticks: Vec<f64> = (0..=5).map(|i| i as f64 / 5.0).collect();
    let a = Panel { left: 60.0, top: 30.0, width: 320.0, height: 240.0, x: (0.0, 1.0), y: (0.0, 1.0) };
    let b = Panel { left: 460.0, top: 30.0, width: 320.0, height: 240.0, x: (0.0, 1.0), y: (0.0, top_d) };
    let yt_a: Vec<f64> = (0..=5).map(|i| i as f64 / 5.0).collect();
    let yt_b: Vec<f64> = (0..=4).map(|i| top_d * i as f64 / 4.0).collect();
    a.axes(&mut body, "(a) accuracy", "false observation probability p", "accuracy", &xticks, &yt_a);
    b.axes(&mut body, "(b) distance to true goal", "false observation probability p", "distance [m]", &xticks, &yt_b);
    let mut entries = Vec::new();
    for (m, name) in r.methods.iter().enumerate() {
        let color = COLORS[m % COLORS.len()];
        let acc: Vec<(f64, f64)> = ps.iter().enumerate().map(|(l, &p)| (p, r.noise(l, m).accuracy)).collect();
        let dist: Vec<(f64, f64)> = ps.iter().enumerate().map(|(l, &p)| (p, r.noise(l, m).distance_m)).collect();
        a.line(&mut body, &acc, color, 2.0, false);
        b.line(&mut body, &dist, color, 2.0, false);
        entries.push((name.clone(), color));
    }
    legend(&mut body, 820.0, 50.0, &entries);
    svg(1000.0, 320.0, &body)
}

/// Fig. 9: the probability of each region that is ever likely along the example
/// trajectory, the true goal drawn thick; `None` when the run kept no example.
pub fn belief_plot(r: &Report) -> Option<String> {
    let ex = r.floors.iter().find_map(|f| f.example.as_ref())?;
    let mut body = String::new();
    let p = Panel { left: 60.0, top: 40.0, width: 520.0, height: 280.0, x: (0.0, 1.0), y: (0.0, 1.0) };
    let ticks: Vec<f64> = (0..=5).map(|i| i as f64 / 5.0).collect();
    p.axes(
        &mut body,
        &format!("belief along trajectory {} (regions, last interaction observed)", escape(&ex.trajectory)),
        "fraction of the trajectory observed",
        "P(goal)",
        &ticks,
        &ticks,
    );
    let regions = ex.labels.len();
    // The true goal and the (at most six) regions that ever reach 0.1, by peak probability.
    let peak = |g: usize| ex.probabilities.iter().map(|pr| pr[g]).fold(0.0, f64::max);
    let mut others: Vec<usize> = (0..regions).filter(|&g| g != ex.truth && peak(g) >= 0.1).collect();
    others.sort_by(|&a, &b| peak(b).total_cmp(&peak(a)).then(a.cmp(&b)));
    others.truncate(6);
    let shown: Vec<usize> = std::iter::once(ex.truth).chain(others).collect();
    let mut entries = Vec::new();
    for (i, &g) in shown.iter().enumerate() {
        // Red is the true goal's alone.
        let color = if g == ex.truth { "#d62728" } else { OTHERS[(i - 1) % OTHERS.len()] };
        let pts: Vec<(f64, f64)> = ex.at.iter().zip(&ex.probabilities).map(|(&x, pr)| (x, pr[g])).collect();
        p.line(&mut body, &pts, color, if g == ex.truth { 3.0 } else { 1.5 }, g != ex.truth);
        let tag = if g == ex.truth { " (true goal)" } else { "" };
        entries.push((format!("R{g}: {}{tag}", ex.labels[g]), color));
    }
    legend(&mut body, 600.0, 60.0, &entries);
    let _ = writeln!(
        body,
        r#"<text x="60" y="370" font-size="11">floor {}; regions not shown stay below 0.1 (or are not among the six highest)</text>"#,
        escape(&ex.floor)
    );
    Some(svg(900.0, 390.0, &body))
}

/// The learning curves (`eval --learn`): clean accuracy over the transitions learned, in
/// bins of `bin`, for the paper's method and the goal filter with their learned variants
/// (solid) and fixed models (dashed), and the ceilings. `None` without a learning stream.
pub fn learning_plot(r: &Report, bin: usize) -> Option<String> {
    if !r.learning() {
        return None;
    }
    let shown: Vec<usize> = (0..r.methods.len())
        .filter(|&m| {
            let n = r.methods[m].as_str();
            n.starts_with("regions-observed")
                || n.starts_with("regions-filter") && !n.contains("unobserved")
                || n.contains("ceiling")
        })
        .collect();
    let curves: Vec<Vec<(f64, f64)>> = shown
        .iter()
        .map(|&m| r.learning_curve(m, bin).iter().map(|p| (p.transitions as f64, p.summary.accuracy)).collect())
        .collect();
    let max_x = curves.iter().flatten().map(|p| p.0).fold(bin as f64, f64::max);
    let step = ((max_x / 5.0 / bin as f64).ceil() * bin as f64).max(1.0);
    let xticks: Vec<f64> = (0..=((max_x / step).ceil() as usize)).map(|i| i as f64 * step).collect();
    let p = Panel {
        left: 60.0,
        top: 40.0,
        width: 520.0,
        height: 280.0,
        x: (0.0, *xticks.last().unwrap_or(&max_x)),
        y: (0.0, 1.0),
    };
    let yticks: Vec<f64> = (0..=5).map(|i| i as f64 / 5.0).collect();
    let mut body = String::new();
    p.axes(
        &mut body,
        &format!("prequential accuracy (bins of {bin} transitions)"),
        "transitions learned",
        "accuracy",
        &xticks,
        &yticks,
    );
    let mut entries = Vec::new();
    for (i, (&m, pts)) in shown.iter().zip(&curves).enumerate() {
        let color = COLORS[i % COLORS.len()];
        let learned = r.methods[m].ends_with("-learned");
        p.line(&mut body, pts, color, 2.0, !learned);
        entries.push((r.methods[m].clone(), color));
    }
    legend(&mut body, 600.0, 60.0, &entries);
    Some(svg(900.0, 380.0, &body))
}
