//! The picture of a team run, drawn as a figure for a paper: every
//! follower's trajectory in the leader's frame (the run's common frame,
//! `hybrid::run`) at one scale on both axes, on axes in metres with ticks
//! at round numbers; each follower's partition (rings and sector rays,
//! light, in its colour) around its place — its own frame is the leader's
//! translated there — with its goal, ring 1, tinted; its start (a disc),
//! its end (a square) and its place (a cross); the leader at the origin
//! inside the d_min disc the supervisor keeps every follower out of; a
//! legend in a column of its own; and in-plot labels (each follower's name
//! by its start, p_X by its place, `leader`) placed where they touch no
//! trajectory, no marker and no other label.
//!
//! Text is placed by measurement, not by a guess per character: a width is
//! the advance of the bundled Liberation Sans ([`png::sans_width`]), the
//! face the PNG is drawn with and one with Arial's and Helvetica's metrics;
//! each box is widened by [`SLACK`] for a viewer that substitutes a wider
//! sans-serif face.
//!
//! [`team_figure`] lays the picture out and returns it with its geometry
//! (scales, ticks, label and marker boxes, trajectories in pixels), so
//! that tests check the claims on the very boxes the SVG is written from;
//! [`team_svg`] is its SVG. Coordinates have two decimals (sub-pixel, not
//! whole pixels), and the same run gives the same bytes.

use std::fmt::Write;

use crate::emit::diagram::esc;
use crate::emit::palette::follower_colour;
use crate::emit::png::sans_width;
use crate::formation::team::FormationModel;
use crate::hybrid::run::Run;

/// Names the bundled face first, then the faces with its metrics.
const FONT: &str = "Liberation Sans, Arial, Helvetica, sans-serif";
const TITLE_PX: f64 = 17.0;
const SUBTITLE_PX: f64 = 13.0;
const AXIS_PX: f64 = 14.0;
const TICK_PX: f64 = 12.0;
const LEGEND_PX: f64 = 13.0;
const LABEL_PX: f64 = 13.0;
/// A subscript's size, as a fraction of its label's, and how far it drops.
const SUB_SIZE: f64 = 0.75;
const SUB_DROP: f64 = 0.28;
/// Text boxes are this much wider than the measured advance: DejaVu Sans,
/// a Linux browser's usual sans-serif without Liberation or Arial, is
/// about 8 % wider.
const SLACK: f64 = 1.1;
/// The top and bottom of a text's ink, as fractions of its size, above and
/// below its baseline (Liberation Sans: ascenders 0.73 em, descenders
/// 0.21 em).
const ASCENT: f64 = 0.76;
const DESCENT: f64 = 0.23;
/// Outward tick marks (px).
const TICK_LEN: f64 = 5.0;
/// Round ticks are at least this far apart (px).
const MIN_TICK_GAP: f64 = 60.0;
/// Space kept clear between a label and a trajectory's centre line (px):
/// half the 2 px stroke and the label's white halo.
const PATH_CLEAR: f64 = 2.5;
/// Space kept clear between a label and another label or a marker (px).
const BOX_CLEAR: f64 = 2.0;
const LEADER: &str = "#000000";
const GREY: &str = "#555555";

/// An axis-aligned box in the picture's pixels (y grows downwards).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
}

impl Rect {
    /// The box grown by `d` on every side.
    pub fn grow(self, d: f64) -> Rect {
        Rect {
            x0: self.x0 - d,
            y0: self.y0 - d,
            x1: self.x1 + d,
            y1: self.y1 + d,
        }
    }

    /// True when the two boxes share interior points.
    pub fn overlaps(&self, o: &Rect) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }

    /// True when this box lies within `o`.
    pub fn within(&self, o: &Rect) -> bool {
        self.x0 >= o.x0 && self.x1 <= o.x1 && self.y0 >= o.y0 && self.y1 <= o.y1
    }

    /// True when the segment from `a` to `b` meets the box (Liang–Barsky
    /// clipping: the segment's parameter interval inside all four
    /// half-planes is not empty).
    pub fn meets_segment(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for (p, q) in [
            (-dx, a[0] - self.x0),
            (dx, self.x1 - a[0]),
            (-dy, a[1] - self.y0),
            (dy, self.y1 - a[1]),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return false;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
                if t0 > t1 {
                    return false;
                }
            }
        }
        true
    }
}

/// A text placed in the plot.
#[derive(Clone, Debug, PartialEq)]
pub struct PlacedLabel {
    /// Its text, a subscript written `_X` (`p_A`).
    pub text: String,
    /// The point it names (px).
    pub anchor: [f64; 2],
    /// The box its ink stays in (px), widened by [`SLACK`].
    pub rect: Rect,
}

/// A laid-out team picture: its SVG and the geometry it was written from.
#[derive(Clone, Debug, PartialEq)]
pub struct TeamFigure {
    pub svg: String,
    pub width: f64,
    pub height: f64,
    /// The plot area (px).
    pub plot: Rect,
    /// The leader's-frame window shown (m): `x0..x1` left to right,
    /// `y0..y1` bottom to top.
    pub view: Rect,
    /// Pixels per metre along x and along y.
    pub scale_x: f64,
    pub scale_y: f64,
    /// The tick step (m), the same on both axes, and the ticks (m).
    pub step: f64,
    pub x_ticks: Vec<f64>,
    pub y_ticks: Vec<f64>,
    /// Each follower's trajectory in the leader's frame (px).
    pub paths: Vec<Vec<[f64; 2]>>,
    /// The markers' boxes (px): starts, ends, places, the leader.
    pub markers: Vec<Rect>,
    pub labels: Vec<PlacedLabel>,
    /// Labels for which no free place was found (left out; the legend
    /// still names every follower by its colour).
    pub unplaced: Vec<String>,
}

/// The picture's SVG (see the module header), `width` pixels wide.
pub fn team_svg(model: &FormationModel, run: &Run, width: f64) -> String {
    team_figure(model, run, width).svg
}

/// A number for a label: shortest form, a true minus sign.
fn num(v: f64) -> String {
    let v = if v == 0.0 { 0.0 } else { v };
    format!("{v}").replace('-', "\u{2212}")
}

/// The smallest round step (1, 2 or 5 times a power of ten) of at least
/// `raw`.
pub fn round_step(raw: f64) -> f64 {
    let raw = raw.max(1e-12);
    let mag = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw * (1.0 - 1e-12))
        .unwrap_or(10.0 * mag)
}

/// The multiples of `step` in `lo..=hi`, each computed as `k · step` (no
/// accumulated rounding).
pub fn ticks(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let (k0, k1) = ((lo / step).ceil() as i64, (hi / step).floor() as i64);
    (k0..=k1).map(|k| k as f64 * step).collect()
}

/// A tick's label with the decimals its step needs.
fn tick_label(v: f64, step: f64) -> String {
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let s = format!("{v:.decimals$}");
    let s = if s
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    };
    s.replace('-', "\u{2212}")
}

/// How a legend row's key is drawn.
enum Key {
    /// A follower: its start disc, a line, its place cross.
    Follower(&'static str),
    Dot,
    Square,
    Cross,
    Leader,
    /// The d_min disc around the leader.
    Keepout,
    Partition,
    Goal,
}

/// A text with subscripts: `_{...}` marks one (`p_{A}`, `d_{min}`).
/// Follower names are identifiers, so they never contain the mark.
fn rich(text: &str) -> Vec<(&str, bool)> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(k) = rest.find("_{") {
        let Some(end) = rest[k..].find('}') else {
            break;
        };
        if k > 0 {
            out.push((&rest[..k], false));
        }
        out.push((&rest[k + 2..k + end], true));
        rest = &rest[k + end + 1..];
    }
    if !rest.is_empty() {
        out.push((rest, false));
    }
    out
}

/// The plain reading of a rich text: `p_{A}` → `p_A`.
fn plain(text: &str) -> String {
    rich(text)
        .into_iter()
        .map(|(t, sub)| if sub { format!("_{t}") } else { t.to_string() })
        .collect()
}

/// A rich text's width (px, with [`SLACK`]).
fn width_of(text: &str, size: f64, bold: bool) -> f64 {
    SLACK
        * rich(text)
            .into_iter()
            .map(|(t, sub)| sans_width(t, if sub { size * SUB_SIZE } else { size }, bold))
            .sum::<f64>()
}

/// How far a rich text's ink reaches below its baseline (px).
fn depth_of(text: &str, size: f64) -> f64 {
    if rich(text).iter().any(|(_, sub)| *sub) {
        (SUB_DROP + SUB_SIZE * DESCENT) * size
    } else {
        DESCENT * size
    }
}

/// Writes a rich `text` with its baseline's start at (`x`, `y`); `extra`
/// is added to the element's attributes.
fn write_text(s: &mut String, x: f64, y: f64, text: &str, size: f64, colour: &str, extra: &str) {
    let _ = write!(
        s,
        r#"<text x="{x:.2}" y="{y:.2}" font-size="{size}" fill="{colour}"{extra}>"#
    );
    let mut low = false;
    for (t, sub) in rich(text) {
        match (sub, low) {
            (false, false) => s.push_str(&esc(t)),
            (true, _) => {
                let _ = write!(
                    s,
                    r#"<tspan font-size="{:.2}" dy="{:.2}">{}</tspan>"#,
                    size * SUB_SIZE,
                    if low { 0.0 } else { size * SUB_DROP },
                    esc(t)
                );
            }
            (false, true) => {
                // A space after a subscript's tspan is dropped by some
                // renderers (librsvg) as collapsible: it is a no-break
                // space, of the same width.
                let t = match t.strip_prefix(' ') {
                    Some(rest) => format!("\u{a0}{rest}"),
                    None => t.to_string(),
                };
                let _ = write!(
                    s,
                    r#"<tspan dy="{:.2}">{}</tspan>"#,
                    -size * SUB_DROP,
                    esc(&t)
                );
            }
        }
        low = sub;
    }
    s.push_str("</text>\n");
}

/// The summary under the title, from the run's own measurements.
fn subtitle_parts(model: &FormationModel, run: &Run) -> Vec<String> {
    let n = run.followers.len();
    let mut parts = vec![
        format!("supervisor {}", run.supervisor),
        format!("{n} follower{}", if n == 1 { "" } else { "s" }),
        format!("d_{{min}} = {} m", num(model.formation.d_min)),
    ];
    parts.push(match run.closest_pair {
        Some(p) => format!(
            "closest pair {}\u{2013}{} {:.2} m at t = {:.1} s",
            run.followers[p.followers[0]].name, run.followers[p.followers[1]].name, p.distance, p.t
        ),
        None => "no pair".to_string(),
    });
    if let Some(t) = run.reached_formation_at() {
        parts.push(format!("formation reached at t = {t:.1} s"));
    }
    parts.push(match run.problems.len() {
        0 => "no problem".to_string(),
        1 => "1 problem".to_string(),
        k => format!("{k} problems"),
    });
    parts
}

/// `parts` joined by ", " into lines of at most `max` px.
fn wrap(parts: &[String], size: f64, max: f64) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for p in parts {
        match lines.last_mut() {
            Some(l) if width_of(&format!("{l}, {p}"), size, false) <= max => {
                l.push_str(", ");
                l.push_str(p);
            }
            _ => lines.push(p.clone()),
        }
    }
    lines
}

/// Lays out the picture of `run` (see the module header), `width` pixels
/// wide; its height follows from the equal scale.
pub fn team_figure(model: &FormationModel, run: &Run, width: f64) -> TeamFigure {
    let fs = &model.formation.followers;
    let d_min = model.formation.d_min;
    // What the picture must show (m): every horizon, the leader with its
    // d_min disc, every sample (a run may stop just outside a horizon).
    let mut view = Rect {
        x0: -d_min,
        y0: -d_min,
        x1: d_min,
        y1: d_min,
    };
    let mut include = |x: f64, y: f64| {
        view.x0 = view.x0.min(x);
        view.x1 = view.x1.max(x);
        view.y0 = view.y0.min(y);
        view.y1 = view.y1.max(y);
    };
    for f in fs {
        let r = f.design.partition.r_max();
        include(f.offset[0] - r, f.offset[1] - r);
        include(f.offset[0] + r, f.offset[1] + r);
    }
    for f in &run.followers {
        for s in &f.samples {
            let [x, y] = f.to_common(s.x);
            include(x, y);
        }
    }
    let pad = 0.03 * (view.x1 - view.x0).max(view.y1 - view.y0).max(1e-9);
    let mut view = view.grow(pad);

    // The legend, measured first: its column's width is the plot's loss.
    let mut legend: Vec<(Key, String)> = Vec::new();
    for (k, f) in fs.iter().enumerate() {
        legend.push((
            Key::Follower(follower_colour(k)),
            format!(
                "{}: place p_{{{}}} = ({}, {})",
                f.name,
                f.name,
                num(f.offset[0]),
                num(f.offset[1])
            ),
        ));
    }
    legend.push((Key::Dot, "start".into()));
    legend.push((Key::Square, "end".into()));
    legend.push((Key::Cross, "place (desired position)".into()));
    legend.push((Key::Leader, "leader, at (0, 0)".into()));
    if d_min > 0.0 {
        legend.push((
            Key::Keepout,
            format!("d_{{min}} = {} m around the leader", num(d_min)),
        ));
    }
    legend.push((Key::Partition, "partition, in its follower's colour".into()));
    legend.push((Key::Goal, "ring 1, the goal".into()));
    let legend_text_w = legend
        .iter()
        .map(|(_, t)| width_of(t, LEGEND_PX, false))
        .fold(0.0, f64::max);
    const KEY_W: f64 = 44.0;
    let legend_w = 24.0 + KEY_W + 10.0 + legend_text_w + 12.0;
    let row_h = (LEGEND_PX * 1.75).round();

    let title = format!("Team run {} in the leader's frame", run.name);
    let sub_lines = wrap(&subtitle_parts(model, run), SUBTITLE_PX, width - 24.0);
    let top = 12.0 + TITLE_PX + 8.0 + sub_lines.len() as f64 * SUBTITLE_PX * 1.35 + 10.0;
    let bottom = TICK_LEN + 4.0 + TICK_PX + 10.0 + AXIS_PX + 12.0;

    // The y tick labels' width sets the left margin, the margin the plot's
    // width, the width the scale and so the ticks: two rounds settle it.
    let mut left = 60.0;
    let mut step = 1.0;
    let (mut pw, mut scale) = (1.0, 1.0);
    for _ in 0..2 {
        pw = (width - left - legend_w).max(160.0);
        scale = pw / (view.x1 - view.x0);
        step = round_step(MIN_TICK_GAP / scale);
        let yt = ticks(view.y0, view.y1, step);
        let tw = yt
            .iter()
            .map(|&v| width_of(&tick_label(v, step), TICK_PX, false))
            .fold(0.0, f64::max);
        left = 10.0 + AXIS_PX + 10.0 + tw + 4.0 + TICK_LEN;
    }
    // A flat formation still gets a plot a reader can see into: the window
    // grows in y (both ways alike) to at least 0.4 of the width.
    let min_h = 0.4 * pw / scale;
    if view.y1 - view.y0 < min_h {
        let grow = (min_h - (view.y1 - view.y0)) / 2.0;
        view.y0 -= grow;
        view.y1 += grow;
    }
    let ph = (view.y1 - view.y0) * scale;
    let plot = Rect {
        x0: left,
        y0: top,
        x1: left + pw,
        y1: top + ph,
    };
    let legend_h = legend.len() as f64 * row_h + 8.0;
    let width_out = plot.x1 + legend_w;
    let height = top + ph.max(legend_h) + bottom;
    let scale_x = (plot.x1 - plot.x0) / (view.x1 - view.x0);
    let scale_y = (plot.y1 - plot.y0) / (view.y1 - view.y0);
    let px = |x: f64| plot.x0 + (x - view.x0) * scale_x;
    let py = |y: f64| plot.y1 - (y - view.y0) * scale_y;
    let x_ticks = ticks(view.x0, view.x1, step);
    let y_ticks = ticks(view.y0, view.y1, step);

    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width_out:.0}" height="{height:.0}" viewBox="0 0 {width_out:.0} {height:.0}" font-family="{FONT}">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<clipPath id="plot-area"><rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}"/></clipPath>"#,
        plot.x0,
        plot.y0,
        plot.x1 - plot.x0,
        plot.y1 - plot.y0
    );
    write_text(
        &mut s,
        12.0,
        12.0 + TITLE_PX,
        &title,
        TITLE_PX,
        "#000000",
        r#" font-weight="bold""#,
    );
    for (k, line) in sub_lines.iter().enumerate() {
        write_text(
            &mut s,
            12.0,
            12.0 + TITLE_PX + 8.0 + (k as f64 + 0.8) * SUBTITLE_PX * 1.35,
            line,
            SUBTITLE_PX,
            "#333333",
            "",
        );
    }

    // Partitions, lightest first, then the trajectories over them.
    let _ = writeln!(s, r#"<g clip-path="url(#plot-area)">"#);
    for (k, f) in fs.iter().enumerate() {
        let c = follower_colour(k);
        let p = &f.design.partition;
        let (cx, cy) = (px(f.offset[0]), py(f.offset[1]));
        let radii = p.radii();
        // Ring 1 as an annulus (a disc when the partition starts at 0).
        let ring = |r: f64| {
            let r = r * scale_x;
            format!(
                "M {:.2} {cy:.2} A {r:.2} {r:.2} 0 1 0 {:.2} {cy:.2} A {r:.2} {r:.2} 0 1 0 {:.2} {cy:.2} Z",
                cx + r,
                cx - r,
                cx + r
            )
        };
        let mut goal = ring(radii[1]);
        if radii[0] > 0.0 {
            goal.push(' ');
            goal.push_str(&ring(radii[0]));
        }
        let _ = writeln!(
            s,
            r#"<path d="{goal}" fill="{c}" fill-opacity="0.10" fill-rule="evenodd" stroke="none"/>"#
        );
        for &r in radii.iter().filter(|&&r| r > 0.0) {
            let _ = writeln!(
                s,
                r#"<circle class="ring" cx="{cx:.2}" cy="{cy:.2}" r="{:.2}" fill="none" stroke="{c}" stroke-opacity="0.45" stroke-width="0.8"/>"#,
                r * scale_x
            );
        }
        for &a in &p.angles()[..p.angles().len() - 1] {
            let (r0, r1) = (radii[0], p.r_max());
            let _ = writeln!(
                s,
                r#"<line class="ray" x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="{c}" stroke-opacity="0.3" stroke-width="0.8"/>"#,
                px(f.offset[0] + r0 * a.cos()),
                py(f.offset[1] + r0 * a.sin()),
                px(f.offset[0] + r1 * a.cos()),
                py(f.offset[1] + r1 * a.sin())
            );
        }
    }
    let paths: Vec<Vec<[f64; 2]>> = run
        .followers
        .iter()
        .map(|f| {
            f.samples
                .iter()
                .map(|x| {
                    let [bx, by] = f.to_common(x.x);
                    [px(bx), py(by)]
                })
                .collect()
        })
        .collect();
    for (k, path) in paths.iter().enumerate() {
        let pts: Vec<String> = path
            .iter()
            .map(|p| format!("{:.2},{:.2}", p[0], p[1]))
            .collect();
        let _ = writeln!(
            s,
            r#"<polyline class="data" points="{}" fill="none" stroke="{}" stroke-width="2" stroke-linejoin="round" stroke-linecap="round"/>"#,
            pts.join(" "),
            follower_colour(k)
        );
    }
    let _ = writeln!(s, "</g>");

    // Markers: the leader's d_min disc and square, each follower's place,
    // start and end. Their boxes are obstacles for the labels.
    let mut markers: Vec<Rect> = Vec::new();
    let (lx, ly) = (px(0.0), py(0.0));
    let keepout = d_min * scale_x;
    if d_min > 0.0 {
        let _ = writeln!(
            s,
            r#"<circle cx="{lx:.2}" cy="{ly:.2}" r="{keepout:.2}" fill="{LEADER}" fill-opacity="0.06" stroke="{LEADER}" stroke-width="1" stroke-dasharray="3,2"/>"#
        );
    }
    let leader_half = 5.0;
    let _ = writeln!(
        s,
        r#"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="{LEADER}"/>"#,
        lx - leader_half,
        ly - leader_half,
        2.0 * leader_half,
        2.0 * leader_half
    );
    let leader_r = leader_half.max(keepout) + 0.5;
    markers.push(Rect {
        x0: lx - leader_r,
        y0: ly - leader_r,
        x1: lx + leader_r,
        y1: ly + leader_r,
    });
    let around = |x: f64, y: f64, h: f64| Rect {
        x0: x - h,
        y0: y - h,
        x1: x + h,
        y1: y + h,
    };
    for (k, f) in fs.iter().enumerate() {
        let c = follower_colour(k);
        let fr = &run.followers[k];
        let (cx, cy) = (px(f.offset[0]), py(f.offset[1]));
        if let Some(last) = fr.samples.last() {
            let [ex, ey] = fr.to_common(last.x);
            let (ex, ey) = (px(ex), py(ey));
            let _ = writeln!(
                s,
                r#"<rect x="{:.2}" y="{:.2}" width="8" height="8" fill="{c}" stroke="white" stroke-width="1"/>"#,
                ex - 4.0,
                ey - 4.0
            );
            markers.push(around(ex, ey, 5.0));
        }
        if let Some(first) = fr.samples.first() {
            let [bx, by] = fr.to_common(first.x);
            let (bx, by) = (px(bx), py(by));
            let _ = writeln!(
                s,
                r#"<circle cx="{bx:.2}" cy="{by:.2}" r="4.5" fill="{c}" stroke="white" stroke-width="1"/>"#
            );
            markers.push(around(bx, by, 5.5));
        }
        let _ = writeln!(
            s,
            r#"<path d="M {:.2} {:.2} l 10 10 m 0 -10 l -10 10" stroke="{c}" stroke-width="2.2" stroke-linecap="round"/>"#,
            cx - 5.0,
            cy - 5.0
        );
        markers.push(around(cx, cy, 6.5));
    }

    // Labels, each at the first free place around its anchor.
    let segments: Vec<([f64; 2], [f64; 2])> = paths
        .iter()
        .flat_map(|p| p.windows(2).map(|w| (w[0], w[1])))
        .chain(paths.iter().filter(|p| p.len() == 1).map(|p| (p[0], p[0])))
        .collect();
    let inner = plot.grow(-3.0);
    let mut labels: Vec<PlacedLabel> = Vec::new();
    let mut unplaced = Vec::new();
    // (text, anchor, the marker's half-size, colour, bold)
    let mut wanted: Vec<(String, [f64; 2], f64, &str, bool)> = Vec::new();
    for (k, f) in fs.iter().enumerate() {
        let (cx, cy) = (px(f.offset[0]), py(f.offset[1]));
        wanted.push((
            format!("p_{{{}}}", f.name),
            [cx, cy],
            6.5,
            follower_colour(k),
            false,
        ));
    }
    for (k, f) in run.followers.iter().enumerate() {
        if let Some(first) = f.samples.first() {
            let [bx, by] = f.to_common(first.x);
            wanted.push((
                f.name.clone(),
                [px(bx), py(by)],
                5.5,
                follower_colour(k),
                true,
            ));
        }
    }
    wanted.push(("leader".into(), [lx, ly], leader_r, LEADER, false));
    for (text, anchor, m, colour, bold) in wanted {
        let w = width_of(&text, LABEL_PX, bold);
        let up = ASCENT * LABEL_PX;
        let h = up + depth_of(&text, LABEL_PX);
        let free = |r: &Rect| {
            r.within(&inner)
                && !segments
                    .iter()
                    .any(|(a, b)| r.grow(PATH_CLEAR).meets_segment(*a, *b))
                && !markers.iter().any(|o| r.grow(BOX_CLEAR).overlaps(o))
                && !labels.iter().any(|l| r.grow(BOX_CLEAR).overlaps(&l.rect))
        };
        match candidates(anchor, m, w, h).into_iter().find(|r| free(r)) {
            Some(rect) => {
                // The ink's baseline starts where the box says; the slack
                // is split on both sides.
                let x = rect.x0 + (SLACK - 1.0) / SLACK * w / 2.0;
                let weight = if bold { r#" font-weight="bold""# } else { "" };
                write_text(
                    &mut s,
                    x,
                    rect.y0 + up,
                    &text,
                    LABEL_PX,
                    colour,
                    &format!(
                        r#"{weight} stroke="white" stroke-width="3" stroke-linejoin="round" paint-order="stroke""#
                    ),
                );
                labels.push(PlacedLabel {
                    text: plain(&text),
                    anchor,
                    rect,
                });
            }
            None => unplaced.push(plain(&text)),
        }
    }

    // The frame, the ticks and their labels, the axis titles.
    let _ = writeln!(
        s,
        r##"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="none" stroke="#000000" stroke-width="1"/>"##,
        plot.x0,
        plot.y0,
        plot.x1 - plot.x0,
        plot.y1 - plot.y0
    );
    for &t in &x_ticks {
        let x = px(t);
        let _ = writeln!(
            s,
            r##"<line x1="{x:.2}" y1="{:.2}" x2="{x:.2}" y2="{:.2}" stroke="#000000"/>"##,
            plot.y1,
            plot.y1 + TICK_LEN
        );
        let _ = writeln!(
            s,
            r##"<text x="{x:.2}" y="{:.2}" font-size="{TICK_PX}" text-anchor="middle" fill="#000000">{}</text>"##,
            plot.y1 + TICK_LEN + 3.0 + TICK_PX * ASCENT + 1.0,
            tick_label(t, step)
        );
    }
    for &t in &y_ticks {
        let y = py(t);
        let _ = writeln!(
            s,
            r##"<line x1="{:.2}" y1="{y:.2}" x2="{:.2}" y2="{y:.2}" stroke="#000000"/>"##,
            plot.x0 - TICK_LEN,
            plot.x0
        );
        let _ = writeln!(
            s,
            r##"<text x="{:.2}" y="{:.2}" font-size="{TICK_PX}" text-anchor="end" fill="#000000">{}</text>"##,
            plot.x0 - TICK_LEN - 4.0,
            y + TICK_PX * 0.35,
            tick_label(t, step)
        );
    }
    let _ = writeln!(
        s,
        r##"<text x="{:.2}" y="{:.2}" font-size="{AXIS_PX}" text-anchor="middle" fill="#000000">X (m)</text>"##,
        (plot.x0 + plot.x1) / 2.0,
        plot.y1 + TICK_LEN + 4.0 + TICK_PX + 10.0 + AXIS_PX * ASCENT
    );
    let (ax, ay) = (10.0 + AXIS_PX * ASCENT, (plot.y0 + plot.y1) / 2.0);
    let _ = writeln!(
        s,
        r##"<text x="{ax:.2}" y="{ay:.2}" font-size="{AXIS_PX}" text-anchor="middle" fill="#000000" transform="rotate(-90 {ax:.2} {ay:.2})">Y (m)</text>"##
    );

    draw_legend(&mut s, &legend, plot.x1 + 24.0, plot.y0, row_h, KEY_W);
    s.push_str("</svg>\n");
    TeamFigure {
        svg: s,
        width: width_out,
        height,
        plot,
        view,
        scale_x,
        scale_y,
        step,
        x_ticks,
        y_ticks,
        paths,
        markers,
        labels,
        unplaced,
    }
}

/// The places tried for a `w` × `h` label naming a marker of half-size `m`
/// at `a`, nearest first: right, upper right, lower right, above, below,
/// left, upper left, lower left, at growing gaps.
fn candidates(a: [f64; 2], m: f64, w: f64, h: f64) -> Vec<Rect> {
    let mut out = Vec::new();
    for gap in [3.0, 7.0, 12.0, 18.0, 26.0, 36.0, 48.0, 64.0] {
        for (dx, dy) in [
            (1, 0),
            (1, -1),
            (1, 1),
            (0, -1),
            (0, 1),
            (-1, 0),
            (-1, -1),
            (-1, 1),
        ] {
            // Diagonal places sit at the same distance from the marker.
            let g = if dx != 0 && dy != 0 { gap * 0.7 } else { gap };
            let x0 = match dx {
                1 => a[0] + m + g,
                -1 => a[0] - m - g - w,
                _ => a[0] - w / 2.0,
            };
            let y0 = match dy {
                -1 => a[1] - m - g - h,
                1 => a[1] + m + g,
                _ => a[1] - h / 2.0,
            };
            out.push(Rect {
                x0,
                y0,
                x1: x0 + w,
                y1: y0 + h,
            });
        }
    }
    out
}

/// The legend: one row per entry, its key in a `key_w` column at `x`.
fn draw_legend(s: &mut String, rows: &[(Key, String)], x: f64, y: f64, row_h: f64, key_w: f64) {
    for (k, (key, text)) in rows.iter().enumerate() {
        let cy = y + 4.0 + row_h * (k as f64 + 0.5);
        let mid = x + key_w / 2.0;
        match *key {
            Key::Follower(c) => {
                let _ = writeln!(
                    s,
                    r#"<line x1="{:.2}" y1="{cy:.2}" x2="{:.2}" y2="{cy:.2}" stroke="{c}" stroke-width="2"/><circle cx="{:.2}" cy="{cy:.2}" r="4.5" fill="{c}"/><path d="M {:.2} {:.2} l 8 8 m 0 -8 l -8 8" stroke="{c}" stroke-width="2.2" stroke-linecap="round"/>"#,
                    x + 4.0,
                    x + key_w - 4.0,
                    x + 4.0,
                    x + key_w - 8.0,
                    cy - 4.0
                );
            }
            Key::Dot => {
                let _ = writeln!(
                    s,
                    r#"<circle cx="{mid:.2}" cy="{cy:.2}" r="4.5" fill="{GREY}"/>"#
                );
            }
            Key::Square => {
                let _ = writeln!(
                    s,
                    r#"<rect x="{:.2}" y="{:.2}" width="8" height="8" fill="{GREY}"/>"#,
                    mid - 4.0,
                    cy - 4.0
                );
            }
            Key::Cross => {
                let _ = writeln!(
                    s,
                    r#"<path d="M {:.2} {:.2} l 10 10 m 0 -10 l -10 10" stroke="{GREY}" stroke-width="2.2" stroke-linecap="round"/>"#,
                    mid - 5.0,
                    cy - 5.0
                );
            }
            Key::Leader => {
                let _ = writeln!(
                    s,
                    r#"<rect x="{:.2}" y="{:.2}" width="10" height="10" fill="{LEADER}"/>"#,
                    mid - 5.0,
                    cy - 5.0
                );
            }
            Key::Keepout => {
                let _ = writeln!(
                    s,
                    r#"<circle cx="{mid:.2}" cy="{cy:.2}" r="7" fill="{LEADER}" fill-opacity="0.06" stroke="{LEADER}" stroke-width="1" stroke-dasharray="3,2"/>"#
                );
            }
            Key::Partition => {
                let _ = writeln!(
                    s,
                    r#"<path d="M {:.2} {:.2} A 16 16 0 0 1 {:.2} {:.2} M {:.2} {:.2} L {:.2} {:.2}" fill="none" stroke="{GREY}" stroke-opacity="0.6" stroke-width="0.8"/>"#,
                    x + 4.0,
                    cy + 6.0,
                    x + key_w - 4.0,
                    cy + 6.0,
                    mid,
                    cy + 8.0,
                    mid,
                    cy - 8.0
                );
            }
            Key::Goal => {
                let _ = writeln!(
                    s,
                    r#"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="14" fill="{GREY}" fill-opacity="0.18"/>"#,
                    x + 4.0,
                    cy - 7.0,
                    key_w - 8.0
                );
            }
        }
        write_text(
            s,
            x + key_w + 10.0,
            cy + LEGEND_PX * 0.35,
            text,
            LEGEND_PX,
            "#000000",
            "",
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_steps_are_one_two_or_five_times_a_power_of_ten() {
        for (raw, step) in [
            (0.3, 0.5),
            (1.0, 1.0),
            (1.01, 2.0),
            (2.7, 5.0),
            (5.3, 10.0),
            (12.0, 20.0),
            (0.042, 0.05),
            (380.0, 500.0),
        ] {
            assert_eq!(round_step(raw), step, "{raw}");
        }
        for k in 1..2000 {
            let raw = k as f64 * 0.0137;
            let s = round_step(raw);
            assert!(
                s >= raw * (1.0 - 1e-9) && s < raw * 5.0 + 1e-12,
                "{raw} → {s}"
            );
            let mantissa = s / 10f64.powf(s.log10().floor());
            assert!(
                [1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-9),
                "{raw} → {s}"
            );
        }
    }

    #[test]
    fn ticks_are_the_steps_multiples_in_the_window() {
        assert_eq!(
            ticks(-53.2, 8.1, 10.0),
            [-50.0, -40.0, -30.0, -20.0, -10.0, 0.0]
        );
        assert_eq!(
            ticks(-0.25, 0.61, 0.2),
            [-0.2, 0.0, 0.2, 0.4, 0.6000000000000001]
        );
        assert_eq!(tick_label(0.6000000000000001, 0.2), "0.6");
        assert_eq!(tick_label(-0.0, 1.0), "0");
        assert_eq!(tick_label(-20.0, 10.0), "\u{2212}20");
        assert_eq!(tick_label(-0.04, 0.05), "\u{2212}0.04");
    }

    #[test]
    fn subscripts_are_marked_measured_and_written_as_tspans() {
        assert_eq!(rich("p_{A}"), [("p", false), ("A", true)]);
        assert_eq!(
            rich("d_{min} = 1 m"),
            [("d", false), ("min", true), (" = 1 m", false)]
        );
        assert_eq!(rich("leader"), [("leader", false)]);
        assert_eq!(plain("A: place p_{A} = (1, 2)"), "A: place p_A = (1, 2)");
        // A subscript is measured at its own size.
        let w = width_of("p_{A}", 13.0, false);
        let whole =
            SLACK * (sans_width("p", 13.0, false) + sans_width("A", 13.0 * SUB_SIZE, false));
        assert!((w - whole).abs() < 1e-9);
        let mut s = String::new();
        write_text(&mut s, 1.0, 2.0, "d_{min} = 1 m", 10.0, "#000000", "");
        assert_eq!(
            s,
            "<text x=\"1.00\" y=\"2.00\" font-size=\"10\" fill=\"#000000\">d<tspan font-size=\"7.50\" dy=\"2.80\">min</tspan><tspan dy=\"-2.80\">\u{a0}= 1 m</tspan></text>\n"
        );
    }

    #[test]
    fn a_segment_meets_a_box_exactly_when_it_passes_through_it() {
        let r = Rect {
            x0: 0.0,
            y0: 0.0,
            x1: 10.0,
            y1: 5.0,
        };
        assert!(r.meets_segment([-5.0, 2.0], [15.0, 2.0]), "across");
        assert!(r.meets_segment([2.0, 2.0], [3.0, 3.0]), "inside");
        assert!(r.meets_segment([-1.0, 6.0], [1.0, 4.0]), "a corner");
        assert!(!r.meets_segment([-1.0, 6.5], [1.0, 5.5]), "past the corner");
        assert!(!r.meets_segment([11.0, -1.0], [11.0, 9.0]), "beside");
        assert!(!r.meets_segment([-3.0, 1.0], [-1.0, 1.0]), "short of it");
        // Against dense sampling, on many segments.
        for k in 0..400 {
            let f = |i: u32| ((k * 7919 + i * 104_729) % 1000) as f64 / 1000.0 * 30.0 - 10.0;
            let (a, b) = ([f(1), f(2)], [f(3), f(4)]);
            let sampled = (0..=2000).any(|i| {
                let t = i as f64 / 2000.0;
                let (x, y) = (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]));
                (0.0..=10.0).contains(&x) && (0.0..=5.0).contains(&y)
            });
            if sampled {
                assert!(r.meets_segment(a, b), "{a:?} {b:?}");
            } else if !r.grow(0.05).meets_segment(a, b) {
                // Disjoint with a margin: both must say so.
                assert!(!r.meets_segment(a, b), "{a:?} {b:?}");
            }
        }
    }
}
