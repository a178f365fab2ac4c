//! `design.svg`: the hybrid design drawn on the plane, computed rather than
//! sketched — the paper's Figs. 9–12 and 16–18. Per region: its name, the
//! velocity field of the controller the supervisor commands there (arrows
//! at a 3 × 3 grid of interior points, interpolated from the certified
//! vertex values exactly as the simulator does), that controller's exit
//! edge, and a fill colour for the certificate's margin (the least
//! s·(n·u) over the vertex conditions, m/s) on a scale with a legend. The
//! leader's regions are hatched and the desired position is marked.
//!
//! Each region is an SVG group `<g class="region" data-region="R[i,j]">`
//! with a `<title>` tooltip, so report.html can attach its certificate.
//! Region names are written after every region, with a white halo and no
//! pointer events, so that no arrow, exit edge or hatching covers them.

use crate::emit::diagram::esc;
use crate::hybrid::geometry::{Edge, HybridDesign, Label, Region};
use crate::hybrid::{Certificate, CertificateTable};
use std::collections::BTreeMap;
use std::fmt::Write as _;

const PLOT: f64 = 760.0;
const LEGEND_W: f64 = 300.0;

/// Viridis at five stops, from low to high.
const SCALE: [(f64, [u8; 3]); 5] = [
    (0.0, [68, 1, 84]),
    (0.25, [59, 82, 139]),
    (0.5, [33, 145, 140]),
    (0.75, [94, 201, 98]),
    (1.0, [253, 231, 37]),
];

fn colour(t: f64) -> String {
    let t = t.clamp(0.0, 1.0);
    let k = SCALE
        .iter()
        .rposition(|(s, _)| *s <= t)
        .unwrap_or(0)
        .min(SCALE.len() - 2);
    let ((s0, c0), (s1, c1)) = (SCALE[k], SCALE[k + 1]);
    let f = (t - s0) / (s1 - s0);
    let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
    format!(
        "#{:02x}{:02x}{:02x}",
        mix(c0[0], c1[0]),
        mix(c0[1], c1[1]),
        mix(c0[2], c1[2])
    )
}

/// A certificate's margin: the least s·(n·u) over its vertices (m/s).
pub fn margin(c: &Certificate) -> f64 {
    c.normal_margins
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min)
}

/// What the map shows in each region: the labels the supervisor commands
/// there (the first one's field is drawn).
pub type Commands = BTreeMap<Region, Vec<Label>>;

/// The design map. `commands` gives the label(s) commanded per region
/// (regions without are drawn empty), `leaders` the leader's regions,
/// `supervisor` names where the commands come from.
pub fn design_svg(
    design: &HybridDesign,
    certs: &CertificateTable,
    commands: &Commands,
    leaders: &[Region],
    supervisor: &str,
) -> String {
    let p = &design.partition;
    let r_max = p.r_max();
    let k = (PLOT / 2.0 - 40.0) / r_max;
    let (cx, cy) = (PLOT / 2.0, PLOT / 2.0 + 40.0);
    let at = |q: [f64; 2]| [cx + k * q[0], cy - k * q[1]];
    let polar = |r: f64, t: f64| at([r * t.cos(), r * t.sin()]);
    let commanded: Vec<(Region, Label, &Certificate)> = commands
        .iter()
        .filter_map(|(&r, ls)| {
            let l = *ls.first()?;
            certs.get(r, l).map(|c| (r, l, c))
        })
        .collect();
    let margins: Vec<f64> = commanded.iter().map(|(_, _, c)| margin(c)).collect();
    let lo = margins
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min)
        .min(0.0);
    let hi = margins
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max)
        .max(lo + 1e-9);
    let vmax = commanded
        .iter()
        .map(|(_, _, c)| c.max_speed)
        .fold(1e-9, f64::max);
    let (w, h) = (PLOT + LEGEND_W, PLOT + 60.0);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\" font-family=\"Helvetica, Arial, sans-serif\">"
    );
    out.push_str("<defs><pattern id=\"hatch\" width=\"8\" height=\"8\" patternUnits=\"userSpaceOnUse\" patternTransform=\"rotate(45)\"><line x1=\"0\" y1=\"0\" x2=\"0\" y2=\"8\" stroke=\"#c81e1e\" stroke-width=\"3\"/></pattern>");
    out.push_str("<marker id=\"vel\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" markerWidth=\"5\" markerHeight=\"5\" orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"#111\"/></marker></defs>\n");
    let _ = writeln!(
        out,
        "<rect width=\"{w:.0}\" height=\"{h:.0}\" fill=\"white\"/>"
    );
    let _ = writeln!(
        out,
        "<text x=\"20\" y=\"30\" font-size=\"20\" font-weight=\"bold\">Design: {} rings × {} sectors, commands of {}</text>",
        p.rings(),
        p.sectors(),
        esc(supervisor)
    );
    let font = (k * r_max * 0.35 / p.sectors() as f64).clamp(6.0, 11.0);
    let mut names = String::new();
    for region in p.regions() {
        let g = p.region(region.i, region.j);
        // The region's outline: outer arc, ray, inner arc, ray; an arc in
        // one straight piece per 1.5 px of its length (at most 24), so that
        // the thousands of small regions of a fine partition stay a small
        // file.
        let steps = ((g.r_hi * (g.theta_hi - g.theta_lo) * k / 1.5).ceil() as usize).clamp(1, 24);
        let mut d = String::new();
        for s in 0..=steps {
            let t = g.theta_lo + (g.theta_hi - g.theta_lo) * s as f64 / steps as f64;
            let q = polar(g.r_hi, t);
            let _ = write!(
                d,
                "{}{:.1},{:.1} ",
                if s == 0 { "M" } else { "L" },
                q[0],
                q[1]
            );
        }
        for s in (0..=steps).rev() {
            let t = g.theta_lo + (g.theta_hi - g.theta_lo) * s as f64 / steps as f64;
            let q = polar(g.r_lo, t);
            let _ = write!(d, "L{:.1},{:.1} ", q[0], q[1]);
        }
        d.push('Z');
        let entry = commanded.iter().find(|(r, _, _)| *r == region);
        let (fill, tip) = match entry {
            Some((_, l, c)) => {
                let m = margin(c);
                let mut tip = format!(
                    "{region}: {} commanded; margin {m:.3} m/s, max |u| {:.3} m/s",
                    l.event_name(),
                    c.max_speed
                );
                if let Some(t) = c.exit_time_bound {
                    let _ = write!(tip, ", exit within {t:.2} s");
                }
                let others = &commands[&region][1..];
                if !others.is_empty() {
                    let names: Vec<&str> = others.iter().map(|l| l.event_name()).collect();
                    let _ = write!(tip, " (also commanded: {})", names.join(", "));
                }
                (colour((m - lo) / (hi - lo)), tip)
            }
            None => (
                "#eeeeee".to_string(),
                format!("{region}: no command reached"),
            ),
        };
        let _ = writeln!(
            out,
            "<g class=\"region\" data-region=\"{region}\"><title>{}</title><path d=\"{d}\" fill=\"{fill}\" fill-opacity=\"0.55\" stroke=\"#555\" stroke-width=\"0.8\"/>",
            esc(&tip)
        );
        if leaders.contains(&region) {
            let _ = writeln!(
                out,
                "<path d=\"{d}\" fill=\"url(#hatch)\" fill-opacity=\"0.6\" stroke=\"#c81e1e\" stroke-width=\"2\"/>"
            );
        }
        if let Some((_, l, c)) = entry {
            // The exit edge, thick.
            if let Some(e) = l.exit_edge() {
                let pts: Vec<[f64; 2]> = match e {
                    Edge::RPlus | Edge::RMinus => {
                        let r = if e == Edge::RPlus { g.r_hi } else { g.r_lo };
                        (0..=steps)
                            .map(|s| {
                                polar(
                                    r,
                                    g.theta_lo
                                        + (g.theta_hi - g.theta_lo) * s as f64 / steps as f64,
                                )
                            })
                            .collect()
                    }
                    Edge::ThetaPlus | Edge::ThetaMinus => {
                        let t = if e == Edge::ThetaPlus {
                            g.theta_hi
                        } else {
                            g.theta_lo
                        };
                        vec![polar(g.r_lo, t), polar(g.r_hi, t)]
                    }
                };
                let pl: Vec<String> = pts
                    .iter()
                    .map(|q| format!("{:.1},{:.1}", q[0], q[1]))
                    .collect();
                let _ = writeln!(
                    out,
                    "<polyline class=\"exit\" points=\"{}\" fill=\"none\" stroke=\"#d55e00\" stroke-width=\"4\"/>",
                    pl.join(" ")
                );
            }
            // The field at interior points.
            let cell =
                ((g.r_hi - g.r_lo).min((g.r_lo + g.r_hi) / 2.0 * (g.theta_hi - g.theta_lo))) * k;
            let len = cell * 0.3;
            // An arrow shorter than its own head would be a blot: regions
            // that small show their field in report.html's panel only.
            let field = if len >= 6.0 {
                &[0.2, 0.5, 0.8][..]
            } else {
                &[]
            };
            for &lr in field {
                for lt in [0.2, 0.5, 0.8] {
                    let r = g.r_lo + (g.r_hi - g.r_lo) * lr;
                    let t = g.theta_lo + (g.theta_hi - g.theta_lo) * lt;
                    let x = [r * t.cos(), r * t.sin()];
                    let u = g.interpolate(&c.vertex_values, x);
                    let s = at(x);
                    let f = len / vmax;
                    let e = [s[0] + u[0] * f, s[1] - u[1] * f];
                    let _ = writeln!(
                        out,
                        "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#111\" stroke-width=\"1.2\" marker-end=\"url(#vel)\"/>",
                        s[0], s[1], e[0], e[1]
                    );
                }
            }
        }
        let q = polar(
            g.r_lo + (g.r_hi - g.r_lo) * 0.92,
            (g.theta_lo + g.theta_hi) / 2.0,
        );
        // Region names are written after every region (below), so that no
        // later region's arrows, exit edge or hatching is drawn over them.
        let _ = writeln!(
            names,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"{font:.1}\" text-anchor=\"middle\" dominant-baseline=\"central\" fill=\"#222\" stroke=\"white\" stroke-width=\"2.5\" stroke-linejoin=\"round\" paint-order=\"stroke\">{region}</text>",
            q[0], q[1]
        );
        out.push_str("</g>\n");
    }
    let _ = write!(
        out,
        "<g class=\"region-names\" pointer-events=\"none\">\n{names}</g>\n"
    );
    // The desired position.
    let o = at([0.0, 0.0]);
    let _ = writeln!(
        out,
        "<path d=\"M{:.1},{:.1} l12,12 M{:.1},{:.1} l-12,12\" stroke=\"black\" stroke-width=\"3\"/>",
        o[0] - 6.0,
        o[1] - 6.0,
        o[0] + 6.0,
        o[1] - 6.0
    );
    // Legend.
    let lx = PLOT + 10.0;
    let _ = writeln!(out, "<g class=\"legend\" font-size=\"15\">");
    let _ = writeln!(
        out,
        "<text x=\"{lx:.0}\" y=\"80\" font-weight=\"bold\">certificate margin (m/s)</text>"
    );
    let bar_top = 95.0;
    let bar_h = 240.0;
    for s in 0..48 {
        let t = 1.0 - s as f64 / 47.0;
        let _ = writeln!(
            out,
            "<rect x=\"{lx:.0}\" y=\"{:.1}\" width=\"28\" height=\"{:.2}\" fill=\"{}\" fill-opacity=\"0.55\"/>",
            bar_top + bar_h * s as f64 / 48.0,
            bar_h / 48.0 + 0.3,
            colour(t)
        );
    }
    for (t, v) in [(0.0, hi), (0.5, (lo + hi) / 2.0), (1.0, lo)] {
        let _ = writeln!(
            out,
            "<text x=\"{:.0}\" y=\"{:.1}\" dominant-baseline=\"central\">{v:.3}</text>",
            lx + 36.0,
            bar_top + bar_h * t
        );
    }
    let mut y = bar_top + bar_h + 40.0;
    let _ = writeln!(
        out,
        "<line x1=\"{lx:.0}\" y1=\"{y:.0}\" x2=\"{:.0}\" y2=\"{y:.0}\" stroke=\"#111\" stroke-width=\"1.5\" marker-end=\"url(#vel)\"/><text x=\"{:.0}\" y=\"{y:.0}\" dominant-baseline=\"central\">velocity u(x), |u| ≤ {vmax:.2} m/s</text>",
        lx + 28.0,
        lx + 36.0
    );
    y += 28.0;
    let _ = writeln!(
        out,
        "<line x1=\"{lx:.0}\" y1=\"{y:.0}\" x2=\"{:.0}\" y2=\"{y:.0}\" stroke=\"#d55e00\" stroke-width=\"4\"/><text x=\"{:.0}\" y=\"{y:.0}\" dominant-baseline=\"central\">exit edge of the command</text>",
        lx + 28.0,
        lx + 36.0
    );
    y += 28.0;
    if !leaders.is_empty() {
        let names: Vec<String> = leaders.iter().map(|r| r.to_string()).collect();
        let _ = writeln!(
            out,
            "<rect x=\"{lx:.0}\" y=\"{:.0}\" width=\"28\" height=\"16\" fill=\"url(#hatch)\" stroke=\"#c81e1e\"/><text x=\"{:.0}\" y=\"{y:.0}\" dominant-baseline=\"central\">leader's region {}</text>",
            y - 8.0,
            lx + 36.0,
            names.join(", ")
        );
        y += 28.0;
    }
    let _ = writeln!(
        out,
        "<path d=\"M{:.0},{:.0} l12,12 M{:.0},{:.0} l-12,12\" stroke=\"black\" stroke-width=\"3\"/><text x=\"{:.0}\" y=\"{y:.0}\" dominant-baseline=\"central\">desired position (0, 0)</text>",
        lx + 8.0,
        y - 6.0,
        lx + 20.0,
        y - 6.0,
        lx + 36.0
    );
    y += 28.0;
    let _ = writeln!(
        out,
        "<rect x=\"{lx:.0}\" y=\"{:.0}\" width=\"28\" height=\"16\" fill=\"#eeeeee\" stroke=\"#555\"/><text x=\"{:.0}\" y=\"{y:.0}\" dominant-baseline=\"central\">not reached under {}</text>",
        y - 8.0,
        lx + 36.0,
        esc(supervisor)
    );
    out.push_str("</g>\n</svg>\n");
    out
}
