//! An SVG picture of a team run in the leader's frame: every follower's
//! partition (rings and sector rays, faint) around its desired position,
//! its trajectory from its start, and the leader at the origin. Returned
//! as a string; the caller writes it.

use std::fmt::Write;

use crate::formation::team::FormationModel;
use crate::hybrid::run::Run;

const COLOURS: [&str; 6] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf",
];

/// About the width of the text `leader` at the picture's 13 px sans-serif
/// (six letters of about 6.5 px).
const LEADER_LABEL_PX: f64 = 40.0;

/// The picture (see the module header), `width` pixels wide.
pub fn team_svg(model: &FormationModel, run: &Run, width: f64) -> String {
    let fs = &model.formation.followers;
    // Bounds: every horizon and the leader.
    let (mut x0, mut x1, mut y0, mut y1) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for f in fs {
        let r = f.design.partition.r_max();
        x0 = x0.min(f.offset[0] - r);
        x1 = x1.max(f.offset[0] + r);
        y0 = y0.min(f.offset[1] - r);
        y1 = y1.max(f.offset[1] + r);
    }
    let pad = 0.05 * (x1 - x0).max(y1 - y0);
    let (x0, x1, y0, y1) = (x0 - pad, x1 + pad, y0 - pad, y1 + pad);
    let scale = width / (x1 - x0);
    let height = (y1 - y0) * scale + 40.0;
    let px = |x: f64| (x - x0) * scale;
    let py = |y: f64| (y1 - y) * scale + 30.0;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="sans-serif" font-size="13">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="10" y="20">{}: {} follower{} in the leader's frame, d_min = {} m, {}</text>"#,
        run.name,
        fs.len(),
        if fs.len() == 1 { "" } else { "s" },
        model.formation.d_min,
        run.closest_pair.map_or("no pair".to_string(), |p| format!(
            "min pairwise distance {:.2} m",
            p.distance
        ))
    );
    for (k, f) in fs.iter().enumerate() {
        let c = COLOURS[k % COLOURS.len()];
        let p = &f.design.partition;
        let (cx, cy) = (px(f.offset[0]), py(f.offset[1]));
        for &r in &p.radii()[1..] {
            let _ = writeln!(
                s,
                r#"<circle cx="{cx:.2}" cy="{cy:.2}" r="{:.2}" fill="none" stroke="{c}" stroke-opacity="0.25"/>"#,
                r * scale
            );
        }
        for &a in &p.angles()[..p.angles().len() - 1] {
            let r = p.r_max();
            let _ = writeln!(
                s,
                r#"<line x1="{cx:.2}" y1="{cy:.2}" x2="{:.2}" y2="{:.2}" stroke="{c}" stroke-opacity="0.15"/>"#,
                px(f.offset[0] + r * a.cos()),
                py(f.offset[1] + r * a.sin())
            );
        }
        let fr = &run.followers[k];
        let pts: Vec<String> = fr
            .samples
            .iter()
            .map(|x| {
                let [bx, by] = fr.to_common(x.x);
                format!("{:.2},{:.2}", px(bx), py(by))
            })
            .collect();
        let _ = writeln!(
            s,
            r#"<polyline points="{}" fill="none" stroke="{c}" stroke-width="2"/>"#,
            pts.join(" ")
        );
        if let Some(first) = fr.samples.first() {
            let [bx, by] = fr.to_common(first.x);
            let _ = writeln!(
                s,
                r#"<circle cx="{:.2}" cy="{:.2}" r="4" fill="{c}"/><text x="{:.2}" y="{:.2}" fill="{c}">{} start</text>"#,
                px(bx),
                py(by),
                px(bx) + 6.0,
                py(by) - 6.0,
                f.name
            );
        }
        let _ = writeln!(
            s,
            r#"<path d="M {:.2} {:.2} l 5 5 m -10 0 l 5 -5 l 5 -5 m -10 0 l 5 5" stroke="{c}" stroke-width="2"/><text x="{:.2}" y="{:.2}" fill="{c}">p_{}</text>"#,
            cx - 0.0,
            cy,
            cx + 7.0,
            cy + 16.0,
            f.name
        );
    }
    // The label goes left of the marker where the right edge would cut it
    // (a leader at the edge of the followers' horizons).
    let (label_x, anchor) = if px(0.0) + 8.0 + LEADER_LABEL_PX > width {
        (px(0.0) - 8.0, r#" text-anchor="end""#)
    } else {
        (px(0.0) + 8.0, "")
    };
    let _ = writeln!(
        s,
        r#"<rect x="{:.2}" y="{:.2}" width="10" height="10" fill="black"/><text x="{:.2}" y="{:.2}"{anchor}>leader</text>"#,
        px(0.0) - 5.0,
        py(0.0) - 5.0,
        label_x,
        py(0.0) + 4.0
    );
    s.push_str("</svg>\n");
    s
}
