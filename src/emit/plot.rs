//! SVG plots of simulation runs, drawn with `plotters`' SVG backend only
//! (no font or system libraries: text is emitted as SVG `<text>` and laid
//! out by plotters' built-in size estimate):
//! - [`trajectory_svg`]: the partition, the trajectories of single-follower
//!   runs with their start and end, the leader with its region and the
//!   desired position (the paper's Figs. 23 and 26; with several runs, all
//!   of them together); a team's run is drawn in the leader's frame by
//!   `team_plot`;
//! - [`velocity_svg`]: each follower's speed |u| over time against its
//!   bound — the bound is on |u|, so the speed is what shows a violation
//!   (Fig. 24 plots V_x and V_y, which can stay inside ±1.5 while |u| does
//!   not);
//! - [`distance_svg`]: each follower's distance to its desired position
//!   over time, with its ring-1 boundary (Fig. 25).
//!
//! The velocity and distance plots take any [`Run`], one curve per
//! follower, so a team and a single follower have the same plots.
//!
//! Each plot has its legend in a column of its own to the right of the
//! data, so it never covers a curve; reference lines (bounds, ring 1) are
//! dashed, coloured and named in the legend, unlike the light grid.
//! Every function returns the SVG document as a string.
//!
//! Data are drawn at vector precision: plotters' backends take whole-pixel
//! coordinates, which turns a smooth curve into stair steps, so the curves
//! and markers are written by [`Fine`] — the chart's own mapping from data
//! to pixels, in `f64`, printed with two decimals — and plotters draws only
//! what lies on the pixel grid anyway (axes, ticks, grid, text, legend).

use plotters::coord::Shift;
use plotters::prelude::*;
use std::f64::consts::TAU;

use crate::emit::palette;
use crate::hybrid::geometry::{HybridDesign, VelocityBound, norm};
use crate::hybrid::run::Run;

/// A plot could not be drawn (plotters reported an error).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("could not draw the plot: {0}")]
pub struct PlotError(pub String);

fn err<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError(e.to_string())
}

/// Follower `k`'s colour, the build's ([`palette::follower_colour`]): the
/// same in the team's picture and in every plot. Successive runs of one
/// follower on a trajectory plot take them in turn.
fn colour_of(k: usize) -> RGBColor {
    let hex = palette::follower_colour(k);
    let byte = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).unwrap_or(0);
    RGBColor(byte(1), byte(3), byte(5))
}

// plotters writes 0.81 of these as the SVG font size: 22.6, 17.7, 14.5
// and 16.1 px.
const CAPTION: u32 = 28;
const AXIS_DESC: u32 = 22;
const TICKS: u32 = 18;
const LEGEND_FONT: u32 = 20;
/// Width of the legend column (px).
const LEGEND_W: u32 = 270;
const REFERENCE: RGBColor = RGBColor(200, 30, 30);
const RING1: RGBColor = RGBColor(90, 90, 90);

/// How a legend entry is drawn.
enum Key {
    Line(RGBColor),
    Dashed(RGBColor),
    Dot(RGBColor),
    Square(RGBColor),
    Cross(RGBColor),
    Patch(RGBColor),
}

/// Draws `entries` top to bottom in the legend column.
fn legend(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    entries: &[(Key, String)],
) -> Result<(), PlotError> {
    let font = ("sans-serif", LEGEND_FONT).into_font().color(&BLACK);
    for (k, (key, text)) in entries.iter().enumerate() {
        let y = 70 + 32 * k as i32;
        let (x0, x1) = (10, 40);
        match *key {
            Key::Line(c) => area
                .draw(&PathElement::new([(x0, y), (x1, y)], c.stroke_width(3)))
                .map_err(err)?,
            Key::Dashed(c) => {
                for s in [x0, x0 + 12, x0 + 24] {
                    area.draw(&PathElement::new([(s, y), (s + 7, y)], c.stroke_width(2)))
                        .map_err(err)?;
                }
            }
            Key::Dot(c) => area
                .draw(&Circle::new((25, y), 5, c.filled()))
                .map_err(err)?,
            Key::Square(c) => area
                .draw(&Rectangle::new([(20, y - 5), (30, y + 5)], c.filled()))
                .map_err(err)?,
            Key::Cross(c) => area
                .draw(&Cross::new((25, y), 6, c.stroke_width(2)))
                .map_err(err)?,
            Key::Patch(c) => area
                .draw(&Rectangle::new(
                    [(x0, y - 8), (x1, y + 8)],
                    c.mix(0.2).filled(),
                ))
                .map_err(err)?,
        }
        area.draw(&Text::new(text.clone(), (50, y - 9), font.clone()))
            .map_err(err)?;
    }
    Ok(())
}

/// The data → pixel mapping of a chart, without plotters' rounding: the
/// same affine map its `Cartesian2d` applies (x from the left edge to the
/// right one, y from the bottom up) before it floors to an `i32`.
struct Fine {
    x: (f64, f64, f64, f64),
    y: (f64, f64, f64, f64),
    /// SVG elements drawn over the chart, in order.
    overlay: String,
}

type Chart2d<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

impl Fine {
    fn of(chart: &Chart2d<'_, '_>, xr: std::ops::Range<f64>, yr: std::ops::Range<f64>) -> Fine {
        let (px, py) = chart.plotting_area().get_pixel_range();
        Fine {
            x: (xr.start, xr.end, px.start as f64, (px.end - 1) as f64),
            y: (yr.start, yr.end, (py.end - 1) as f64, py.start as f64),
            overlay: String::new(),
        }
    }

    fn map(&self, (x, y): (f64, f64)) -> (f64, f64) {
        let f = |(lo, hi, p0, p1): (f64, f64, f64, f64), v: f64| {
            if hi == lo {
                (p0 + p1) / 2.0
            } else {
                p0 + (p1 - p0) * (v - lo) / (hi - lo)
            }
        };
        (f(self.x, x), f(self.y, y))
    }

    /// A polyline through `points` (data coordinates), dashed as `dash`
    /// (an SVG dash array) when given.
    fn line(
        &mut self,
        points: impl IntoIterator<Item = (f64, f64)>,
        colour: RGBColor,
        width: f64,
        dash: Option<&str>,
    ) {
        use std::fmt::Write as _;
        let mut pts = String::new();
        for p in points {
            let (x, y) = self.map(p);
            if !pts.is_empty() {
                pts.push(' ');
            }
            let _ = write!(pts, "{x:.2},{y:.2}");
        }
        let dash = dash.map_or(String::new(), |d| format!(" stroke-dasharray=\"{d}\""));
        let _ = writeln!(
            self.overlay,
            "<polyline class=\"data\" points=\"{pts}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{width}\" stroke-linejoin=\"round\"{dash}/>",
            hex(colour)
        );
    }

    /// A filled disc of radius `r` px at `p`.
    fn dot(&mut self, p: (f64, f64), r: f64, colour: RGBColor) {
        use std::fmt::Write as _;
        let (x, y) = self.map(p);
        let _ = writeln!(
            self.overlay,
            "<circle cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"{r}\" fill=\"{}\"/>",
            hex(colour)
        );
    }

    /// A filled square of half-side `h` px centred at `p`.
    fn square(&mut self, p: (f64, f64), h: f64, colour: RGBColor) {
        use std::fmt::Write as _;
        let (x, y) = self.map(p);
        let _ = writeln!(
            self.overlay,
            "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{}\" height=\"{}\" fill=\"{}\"/>",
            x - h,
            y - h,
            2.0 * h,
            2.0 * h,
            hex(colour)
        );
    }

    /// A diagonal cross of half-size `h` px at `p`.
    fn cross(&mut self, p: (f64, f64), h: f64, colour: RGBColor, width: f64) {
        use std::fmt::Write as _;
        let (x, y) = self.map(p);
        let _ = writeln!(
            self.overlay,
            "<path d=\"M{:.2},{:.2} L{:.2},{:.2} M{:.2},{:.2} L{:.2},{:.2}\" stroke=\"{}\" stroke-width=\"{width}\"/>",
            x - h,
            y - h,
            x + h,
            y + h,
            x - h,
            y + h,
            x + h,
            y - h,
            hex(colour)
        );
    }

    /// `svg` (a finished plotters document) with the overlay drawn last.
    fn finish(self, mut svg: String) -> String {
        if let Some(end) = svg.rfind("</svg>") {
            svg.insert_str(end, &self.overlay);
        }
        svg
    }
}

fn hex(c: RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

/// Dashed horizontal reference line from `t0` to `t1` at `v`.
fn reference<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    t0: f64,
    t1: f64,
    v: f64,
    colour: RGBColor,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    chart
        .draw_series(DashedLineSeries::new(
            [(t0, v), (t1, v)],
            10,
            6,
            colour.stroke_width(2),
        ))
        .map_err(err)?;
    Ok(())
}

/// The partition (circles r_i and rays θ_j), each run's trajectory with
/// its start and end, the leader of each run with its region shaded, and
/// the desired position (the origin of the relative frame).
pub fn trajectory_svg(
    design: &HybridDesign,
    runs: &[&Run],
    title: &str,
) -> Result<String, PlotError> {
    let p = &design.partition;
    let r = p.r_max() * 1.05;
    let mut svg = String::new();
    let fine;
    {
        let root = SVGBackend::with_string(&mut svg, (720 + LEGEND_W, 720)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (plot, side) = root.split_horizontally(720);
        let mut chart = ChartBuilder::on(&plot)
            .caption(title, ("sans-serif", CAPTION))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(56)
            .build_cartesian_2d(-r..r, -r..r)
            .map_err(err)?;
        let mut f_ = Fine::of(&chart, -r..r, -r..r);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .axis_desc_style(("sans-serif", AXIS_DESC))
            .label_style(("sans-serif", TICKS))
            .draw()
            .map_err(err)?;
        let grey = RGBColor(170, 170, 170);
        // Leader regions first, so that lines are drawn over them.
        let mut leaders = std::collections::BTreeSet::new();
        for run in runs {
            for l in run.leader.iter().flat_map(|l| l.regions.iter().flatten()) {
                leaders.insert((l.i, l.j));
            }
        }
        for &(i, j) in &leaders {
            let g = p.region(i, j);
            let mut outline = arc(g.r_hi, g.theta_lo, g.theta_hi);
            let mut inner = arc(g.r_lo, g.theta_lo, g.theta_hi);
            inner.reverse();
            outline.extend(inner);
            chart
                .draw_series(std::iter::once(Polygon::new(outline, REFERENCE.mix(0.2))))
                .map_err(err)?;
        }
        for &ri in &p.radii()[1..] {
            f_.line(arc(ri, 0.0, TAU), grey, 1.0, None);
        }
        // Rays from the inner radius (the origin for a partition from 0).
        let r0 = p.radii()[0];
        for &t in &p.angles()[..p.angles().len() - 1] {
            let (c, s) = (t.cos(), t.sin());
            f_.line(
                [(r0 * c, r0 * s), (p.r_max() * c, p.r_max() * s)],
                grey,
                1.0,
                None,
            );
        }
        let mut keys: Vec<(Key, String)> = Vec::new();
        for (k, (run, f)) in runs
            .iter()
            .flat_map(|r| r.followers.iter().map(move |f| (r, f)))
            .enumerate()
        {
            let colour = colour_of(k);
            f_.line(
                f.samples.iter().map(|s| (s.x[0], s.x[1])),
                colour,
                2.0,
                None,
            );
            keys.push((Key::Line(colour), format!("trajectory {}", run.name)));
            let s = f.start;
            f_.dot((s[0], s[1]), 6.0, colour);
            if let Some(e) = f.samples.last() {
                f_.square((e.x[0], e.x[1]), 5.0, colour);
            }
            if let Some(l) = run.leader.as_ref().map(|l| l.position) {
                f_.cross((l[0], l[1]), 8.0, REFERENCE, 3.0);
            }
        }
        f_.cross((0.0, 0.0), 7.0, BLACK, 2.0);
        keys.push((Key::Dot(RGBColor(80, 80, 80)), "start".to_string()));
        keys.push((Key::Square(RGBColor(80, 80, 80)), "end".to_string()));
        let led: Vec<&str> = runs
            .iter()
            .filter(|r| r.leader.is_some())
            .map(|r| r.name.as_str())
            .collect();
        if !led.is_empty() {
            // With several runs, say whose leader it is.
            let whose = if runs.len() > 1 {
                format!("leader of {}", led.join(", "))
            } else {
                "leader".to_string()
            };
            keys.push((Key::Cross(REFERENCE), whose));
            let names: Vec<String> = leaders.iter().map(|(i, j)| format!("R[{i},{j}]")).collect();
            keys.push((
                Key::Patch(REFERENCE),
                format!("leader's region {}", names.join(", ")),
            ));
        }
        keys.push((Key::Cross(BLACK), "desired position (0, 0)".to_string()));
        keys.push((Key::Line(grey), "partition".to_string()));
        legend(&side, &keys)?;
        root.present().map_err(err)?;
        fine = f_;
    }
    Ok(fine.finish(svg))
}

/// Points of the arc of radius `r` from angle `a` to `b`.
fn arc(r: f64, a: f64, b: f64) -> Vec<(f64, f64)> {
    let n = (((b - a) / TAU) * 360.0).ceil().max(2.0) as usize;
    (0..=n)
        .map(|k| {
            let t = a + (b - a) * k as f64 / n as f64;
            (r * t.cos(), r * t.sin())
        })
        .collect()
}

fn time_range(run: &Run) -> std::ops::Range<f64> {
    let end = run
        .followers
        .iter()
        .filter_map(|f| f.samples.last())
        .map(|s| s.t)
        .fold(0.0, f64::max)
        .max(1e-9);
    0.0..end
}

/// A follower's label in a legend: its name in a team, nothing alone.
fn who(run: &Run, k: usize) -> String {
    if run.followers.len() == 1 {
        String::new()
    } else {
        format!("{} ", run.followers[k].name)
    }
}

/// Each follower's speed |u| over time against its bound (`designs[k]` is
/// follower k's design): a disk bound is a dashed line at its radius; a
/// polygon bound allows a different speed in each direction, so it is drawn
/// as the bound in the direction of the follower's velocity at each sample.
pub fn velocity_svg(designs: &[&HybridDesign], run: &Run) -> Result<String, PlotError> {
    let bound_at = |k: usize, v: [f64; 2]| designs[k].bound.max_speed_in(v[1].atan2(v[0]));
    let top = run
        .followers
        .iter()
        .enumerate()
        .flat_map(|(k, f)| {
            f.samples
                .iter()
                .map(move |s| norm(s.v).max(bound_at(k, s.v)))
        })
        .fold(0.0, f64::max)
        .max(1e-9);
    let lim = top * 1.15;
    let mut svg = String::new();
    let fine;
    {
        let root = SVGBackend::with_string(&mut svg, (760 + LEGEND_W, 440)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (plot, side) = root.split_horizontally(760);
        let mut chart = ChartBuilder::on(&plot)
            .caption(format!("Speed: {}", run.name), ("sans-serif", CAPTION))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(60)
            .build_cartesian_2d(time_range(run), 0.0..lim)
            .map_err(err)?;
        let mut f_ = Fine::of(&chart, time_range(run), 0.0..lim);
        chart
            .configure_mesh()
            .light_line_style(RGBColor(235, 235, 235))
            .bold_line_style(RGBColor(215, 215, 215))
            .x_desc("t (s)")
            .y_desc("|u| (m/s)")
            .axis_desc_style(("sans-serif", AXIS_DESC))
            .label_style(("sans-serif", TICKS))
            .draw()
            .map_err(err)?;
        let t_end = time_range(run).end;
        let mut keys = Vec::new();
        let mut bound_keys = Vec::new();
        let mut bounds_drawn: Vec<String> = Vec::new();
        for (k, f) in run.followers.iter().enumerate() {
            let colour = colour_of(k);
            let bound = &designs[k].bound;
            let desc = bound.describe();
            if !bounds_drawn.contains(&desc) {
                match bound {
                    VelocityBound::Disk { radius } => {
                        reference(&mut chart, 0.0, t_end, *radius, REFERENCE)?
                    }
                    VelocityBound::Polygon { .. } => f_.line(
                        f.samples.iter().map(|s| (s.t, bound_at(k, s.v))),
                        REFERENCE,
                        2.0,
                        Some("10,6"),
                    ),
                }
                let what = match bound {
                    VelocityBound::Disk { .. } => format!("bound {desc} m/s"),
                    VelocityBound::Polygon { .. } => {
                        format!("{}bound in the direction of u", who(run, k))
                    }
                };
                bound_keys.push((Key::Dashed(REFERENCE), what));
                bounds_drawn.push(desc);
            }
            f_.line(
                f.samples.iter().map(|s| (s.t, norm(s.v))),
                colour,
                2.0,
                None,
            );
            keys.push((Key::Line(colour), format!("{}|u|", who(run, k))));
        }
        keys.extend(bound_keys);
        legend(&side, &keys)?;
        root.present().map_err(err)?;
        fine = f_;
    }
    Ok(fine.finish(svg))
}

/// Each follower's distance to its desired position (in a team, its place
/// in the formation) over time, one curve per follower in its colour, with
/// the outer radius of its ring 1 (the goal) for reference.
pub fn distance_svg(designs: &[&HybridDesign], run: &Run) -> Result<String, PlotError> {
    let team = run.followers.len() > 1;
    let r1 = |k: usize| designs[k].partition.radii()[1];
    let dmax = run
        .followers
        .iter()
        .enumerate()
        .flat_map(|(k, f)| f.samples.iter().map(move |s| norm(s.x).max(r1(k))))
        .fold(0.0, f64::max)
        .max(1e-9)
        * 1.1;
    let mut svg = String::new();
    let fine;
    {
        let root = SVGBackend::with_string(&mut svg, (760 + LEGEND_W, 440)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (plot, side) = root.split_horizontally(760);
        let mut chart = ChartBuilder::on(&plot)
            .caption(
                if team {
                    format!("Distance of each follower to its place: {}", run.name)
                } else {
                    format!("Distance to the desired position: {}", run.name)
                },
                ("sans-serif", CAPTION),
            )
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(60)
            .build_cartesian_2d(time_range(run), 0.0..dmax)
            .map_err(err)?;
        let mut f_ = Fine::of(&chart, time_range(run), 0.0..dmax);
        chart
            .configure_mesh()
            .light_line_style(RGBColor(235, 235, 235))
            .bold_line_style(RGBColor(215, 215, 215))
            .x_desc("t (s)")
            .y_desc("|x| (m)")
            .axis_desc_style(("sans-serif", AXIS_DESC))
            .label_style(("sans-serif", TICKS))
            .draw()
            .map_err(err)?;
        let t_end = time_range(run).end;
        let mut keys = Vec::new();
        let mut rings: Vec<f64> = Vec::new();
        for (k, f) in run.followers.iter().enumerate() {
            let colour = colour_of(k);
            f_.line(
                f.samples.iter().map(|s| (s.t, norm(s.x))),
                colour,
                2.0,
                None,
            );
            // In a team, x is in the follower's own frame, centred on its
            // place: |x| is its distance to that place.
            let key = if team {
                format!("{} to its place", f.name)
            } else {
                "|x|".to_string()
            };
            keys.push((Key::Line(colour), key));
            if !rings.contains(&r1(k)) {
                rings.push(r1(k));
            }
        }
        for &r in &rings {
            reference(&mut chart, 0.0, t_end, r, RING1)?;
            keys.push((Key::Dashed(RING1), format!("ring 1 boundary, {r} m")));
        }
        legend(&side, &keys)?;
        root.present().map_err(err)?;
        fine = f_;
    }
    Ok(fine.finish(svg))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::des::AutomatonBuilder;
    use crate::hybrid::{Scenario, certify, simulate};

    /// A supervisor that moves inwards outside ring 1 and holds in it.
    fn inwards(design: &HybridDesign) -> crate::des::Automaton {
        let mut b = AutomatonBuilder::new("S_f");
        let c0 = b.add_event("C0", true);
        let down = b.add_event("Cr_minus", true);
        for e in ["Cr_plus", "Ctheta_plus", "Ctheta_minus"] {
            b.add_event(e, true);
        }
        let (wait, fin, outer) = (b.state("wait"), b.state("final"), b.state("outer"));
        for r in design.partition.regions() {
            let o = b.add_event(&r.observation_name(), false);
            b.add_transition(wait, o, if r.i == 1 { fin } else { outer });
        }
        b.add_transition(fin, c0, fin);
        b.add_transition(outer, down, wait);
        b.set_initial(wait);
        b.build()
    }

    #[test]
    fn fine_mapping_is_plotters_mapping_before_rounding() {
        let mut svg = String::new();
        let root = SVGBackend::with_string(&mut svg, (500, 300)).into_drawing_area();
        let chart = ChartBuilder::on(&root)
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..7.0, -2.0..3.0)
            .unwrap();
        let f = Fine::of(&chart, 0.0..7.0, -2.0..3.0);
        for k in 0..=100 {
            let p = (k as f64 * 0.07, -2.0 + k as f64 * 0.05);
            let (x, y) = f.map(p);
            let (bx, by) = chart.backend_coord(&p);
            assert!((x - bx as f64).abs() < 1.0, "{p:?}: x {x} vs {bx}");
            assert!((y - by as f64).abs() < 1.0, "{p:?}: y {y} vs {by}");
        }
    }

    #[test]
    fn plots_are_svg_documents_with_the_data() {
        let design = HybridDesign::paper();
        let certs = certify(&design);
        let run = simulate(
            &design,
            &certs,
            &inwards(&design),
            &Scenario {
                name: "Fig. 23".into(),
                supervisor: "S_f".into(),
                start: [17.0, 2.0],
                leader: None,
                duration: 60.0,
            },
        )
        .unwrap();
        let t = trajectory_svg(&design, &[&run], "Trajectory").unwrap();
        assert!(t.starts_with("<svg") && t.trim_end().ends_with("</svg>"));
        assert!(t.contains("Trajectory") && t.contains("Fig. 23"));
        assert!(
            t.matches("<polyline").count() > 4 + 12,
            "circles, rays, trajectory"
        );
        let v = velocity_svg(&[&design], &run).unwrap();
        assert!(v.contains("|u| (m/s)") && v.contains("t (s)"));
        assert!(v.contains("bound |u| &lt; 1.5 m/s"), "{v}");
        let d = distance_svg(&[&design], &run).unwrap();
        assert!(d.contains("|x| (m)") && d.contains("ring 1 boundary, 5 m"));
        for entry in [
            "start",
            "end",
            "desired position (0, 0)",
            "trajectory Fig. 23",
        ] {
            assert!(t.contains(&format!(">\n{entry}\n<")), "{entry}");
        }
        // Deterministic output.
        assert_eq!(t, trajectory_svg(&design, &[&run], "Trajectory").unwrap());
        // Curves at vector precision: two decimals, and the fraction is not
        // always zero (whole pixels made stair steps).
        for svg in [&t, &v, &d] {
            let pts: Vec<&str> = svg
                .split("<polyline class=\"data\" points=\"")
                .skip(1)
                .filter_map(|s| s.split('"').next())
                .flat_map(|p| p.split([' ', ',']))
                .collect();
            assert!(pts.len() > 100);
            let fractional = pts.iter().filter(|p| !p.ends_with(".00")).count();
            assert!(
                pts.iter()
                    .all(|p| p.split_once('.').is_some_and(|(_, f)| f.len() == 2)),
                "fixed decimals"
            );
            assert!(
                fractional * 2 > pts.len(),
                "sub-pixel: {fractional}/{}",
                pts.len()
            );
        }
    }
}
