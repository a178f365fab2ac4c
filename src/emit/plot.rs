//! SVG plots of simulation runs, drawn with `plotters`' SVG backend only
//! (no font or system libraries: text is emitted as SVG `<text>` and laid
//! out by plotters' built-in size estimate):
//! - [`trajectory_svg`]: the partition, the trajectories and the leader
//!   with its region (the paper's Figs. 23 and 26);
//! - [`velocity_svg`]: V_x and V_y over time with the speed bound (Fig. 24);
//! - [`distance_svg`]: the distance to the desired position over time (Fig. 25).
//!
//! Every function returns the SVG document as a string.

use plotters::prelude::*;
use std::f64::consts::TAU;

use crate::hybrid::geometry::{HybridDesign, VelocityBound};
use crate::hybrid::simulate::SimResult;

/// A plot could not be drawn (plotters reported an error).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("could not draw the plot: {0}")]
pub struct PlotError(pub String);

fn err<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError(e.to_string())
}

/// Colours for successive trajectories.
const PALETTE: [RGBColor; 5] = [
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// The partition (circles r_i and rays θ_j), each run's trajectory with its
/// start, and the leader of each run with its region shaded.
pub fn trajectory_svg(
    design: &HybridDesign,
    runs: &[&SimResult],
    title: &str,
) -> Result<String, PlotError> {
    let p = &design.partition;
    let r = p.r_max() * 1.05;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (640, 640)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(44)
            .build_cartesian_2d(-r..r, -r..r)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .draw()
            .map_err(err)?;
        let grey = RGBColor(160, 160, 160);
        // Leader regions first, so that lines are drawn over them.
        for run in runs {
            if let Some(l) = run.leader_region {
                let g = p.region(l.i, l.j);
                let mut outline = arc(g.r_hi, g.theta_lo, g.theta_hi);
                let mut inner = arc(g.r_lo, g.theta_lo, g.theta_hi);
                inner.reverse();
                outline.extend(inner);
                chart
                    .draw_series(std::iter::once(Polygon::new(outline, RED.mix(0.15))))
                    .map_err(err)?;
            }
        }
        for &ri in &p.radii()[1..] {
            chart
                .draw_series(LineSeries::new(arc(ri, 0.0, TAU), &grey))
                .map_err(err)?;
        }
        for &t in &p.angles()[..p.angles().len() - 1] {
            let e = [p.r_max() * t.cos(), p.r_max() * t.sin()];
            chart
                .draw_series(LineSeries::new([(0.0, 0.0), (e[0], e[1])], &grey))
                .map_err(err)?;
        }
        for (k, run) in runs.iter().enumerate() {
            let colour = PALETTE[k % PALETTE.len()];
            chart
                .draw_series(LineSeries::new(
                    run.samples.iter().map(|s| (s.x, s.y)),
                    colour.stroke_width(2),
                ))
                .map_err(err)?
                .label(run.scenario.name.clone())
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 18, y)], colour.stroke_width(2))
                });
            let s = run.scenario.start;
            chart
                .draw_series(std::iter::once(Circle::new(
                    (s[0], s[1]),
                    4,
                    colour.filled(),
                )))
                .map_err(err)?;
            if let Some(l) = run.scenario.leader {
                chart
                    .draw_series(std::iter::once(Cross::new(
                        (l[0], l[1]),
                        6,
                        RED.stroke_width(2),
                    )))
                    .map_err(err)?;
            }
        }
        chart
            .draw_series(std::iter::once(Cross::new(
                (0.0, 0.0),
                5,
                BLACK.stroke_width(1),
            )))
            .map_err(err)?;
        if !runs.is_empty() {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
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

fn time_range(run: &SimResult) -> std::ops::Range<f64> {
    let end = run.samples.last().map_or(1.0, |s| s.t).max(1e-9);
    0.0..end
}

/// V_x and V_y over time, with the speed bound ±v drawn in red for a disk bound.
pub fn velocity_svg(design: &HybridDesign, run: &SimResult) -> Result<String, PlotError> {
    let vmax = match &design.bound {
        VelocityBound::Disk { radius } => *radius,
        VelocityBound::Polygon { vertices } => vertices
            .iter()
            .map(|v| v[0].abs().max(v[1].abs()))
            .fold(0.0, f64::max),
    };
    let lim = vmax * 1.15;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (720, 400)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("Velocities: {}", run.scenario.name),
                ("sans-serif", 20),
            )
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(48)
            .build_cartesian_2d(time_range(run), -lim..lim)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .y_desc("velocity (m/s)")
            .draw()
            .map_err(err)?;
        let t_end = time_range(run).end;
        if matches!(design.bound, VelocityBound::Disk { .. }) {
            for s in [vmax, -vmax] {
                chart
                    .draw_series(LineSeries::new([(0.0, s), (t_end, s)], RED.mix(0.6)))
                    .map_err(err)?;
            }
        }
        chart
            .draw_series(LineSeries::new(
                run.samples.iter().map(|s| (s.t, s.vx)),
                PALETTE[0].stroke_width(2),
            ))
            .map_err(err)?
            .label("Vx")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 18, y)], PALETTE[0].stroke_width(2)));
        chart
            .draw_series(LineSeries::new(
                run.samples.iter().map(|s| (s.t, s.vy)),
                PALETTE[3].stroke_width(2),
            ))
            .map_err(err)?
            .label("Vy")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 18, y)], PALETTE[3].stroke_width(2)));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// |x(t)|, the distance to the desired position, over time, with the radius
/// of ring 1 for reference.
pub fn distance_svg(design: &HybridDesign, run: &SimResult) -> Result<String, PlotError> {
    let dmax = run
        .samples
        .iter()
        .map(|s| s.x.hypot(s.y))
        .fold(design.partition.radii()[1], f64::max)
        * 1.1;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (720, 400)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("Distance to the desired position: {}", run.scenario.name),
                ("sans-serif", 20),
            )
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(48)
            .build_cartesian_2d(time_range(run), 0.0..dmax)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .y_desc("|x| (m)")
            .draw()
            .map_err(err)?;
        let r2 = design.partition.radii()[1];
        let t_end = time_range(run).end;
        chart
            .draw_series(LineSeries::new(
                [(0.0, r2), (t_end, r2)],
                RGBColor(160, 160, 160),
            ))
            .map_err(err)?
            .label("ring 1")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 18, y)], RGBColor(160, 160, 160)));
        chart
            .draw_series(LineSeries::new(
                run.samples.iter().map(|s| (s.t, s.x.hypot(s.y))),
                PALETTE[0].stroke_width(2),
            ))
            .map_err(err)?
            .label("|x|")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 18, y)], PALETTE[0].stroke_width(2)));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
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
    fn plots_are_svg_documents_with_the_data() {
        let design = HybridDesign::paper();
        let certs = certify(&design);
        let run = simulate(
            &design,
            &certs,
            &inwards(&design),
            &Scenario {
                name: "Fig. 23".into(),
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
        let v = velocity_svg(&design, &run).unwrap();
        assert!(v.contains("Vx") && v.contains("Vy") && v.contains("t (s)"));
        let d = distance_svg(&design, &run).unwrap();
        assert!(d.contains("|x| (m)"));
        // Deterministic output.
        assert_eq!(t, trajectory_svg(&design, &[&run], "Trajectory").unwrap());
    }
}
