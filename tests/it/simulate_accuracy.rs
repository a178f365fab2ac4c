//! Accuracy tests of the simulator's event location and measurements, on
//! fields whose exact trajectories are known: a crossing inside one
//! integrator step (out and back, or before another edge's), a trajectory
//! through a corner, the smallest leader distance between samples, and
//! starts too close to the origin to simulate.
//!
//! The fields are uncertified constant velocities written over one
//! certificate's vertex values, so the trajectory is a straight line and
//! every crossing time and distance has a closed form.

use crate::common::{paper, s_f};
use sctc::des::{self, Automaton, AutomatonBuilder};
use sctc::hybrid::ProblemKind;
use sctc::hybrid::geometry::Edge;
use sctc::hybrid::*;
use std::f64::consts::TAU;

/// A one-state supervisor that observes every region and always commands `only`.
fn always(p: &Partition, only: Label) -> Automaton {
    let mut b = AutomatonBuilder::new("always");
    let x = b.state("x");
    for l in Label::ALL {
        let e = b.add_event(l.event_name(), true);
        if l == only {
            b.add_transition(x, e, x);
        }
    }
    for r in p.regions() {
        let o = b.add_event(&r.observation_name(), false);
        b.add_transition(x, o, x);
    }
    b.set_initial(x);
    b.set_marked(x);
    b.build()
}

/// The paper's certificates with the field of `label` in `region` replaced
/// by the constant velocity `v` (and no exit-time bound, so no Stall).
fn with_constant_field(
    c: &CertificateTable,
    region: Region,
    label: Label,
    v: [f64; 2],
) -> CertificateTable {
    let mut t = c.clone();
    let cert = t
        .certificates
        .iter_mut()
        .find(|x| x.region == region && x.label == label)
        .unwrap();
    cert.vertex_values = [v; 4];
    cert.exit_time_bound = None;
    t
}

fn run(
    d: &HybridDesign,
    c: &CertificateTable,
    sup: &Automaton,
    start: [f64; 2],
    leader: Option<[f64; 2]>,
    duration: f64,
) -> sctc::hybrid::Run {
    let sc = Scenario {
        name: "accuracy".into(),
        supervisor: "S".into(),
        start,
        leader,
        duration,
    };
    simulate(d, c, sup, &sc).unwrap()
}

const R41: Region = Region { i: 4, j: 1 };

/// A unit-speed line in R[4,1] moving clockwise (towards E_theta^-) that
/// passes closest to the origin at angle `t0`, at distance `r_min`, 0.03 s
/// after the start; the (first) time at which it reaches radius 15 when
/// `r_min` < 15.
fn grazing_line(t0: f64, r_min: f64) -> ([f64; 2], [f64; 2], f64) {
    let dir = [t0.sin(), -t0.cos()];
    let s0 = -0.03;
    let start = [
        r_min * t0.cos() + s0 * dir[0],
        r_min * t0.sin() + s0 * dir[1],
    ];
    let t_in = -s0 - (15.0f64 * 15.0 - r_min * r_min).max(0.0).sqrt();
    (start, dir, t_in)
}

#[test]
fn an_excursion_out_and_back_within_one_step_is_a_wrong_exit() {
    // The line dips to r = 15 − 1e-5 < r_lo = 15 at t = 0.03 s and is back
    // inside R[4,1] (r ≈ 15.000003) at t = 0.05 s, the end of the first
    // step: checking the step's end alone sees nothing.
    let (d, c) = paper();
    let (start, dir, t_in) = grazing_line(0.2, 15.0 - 1e-5);
    let certs = with_constant_field(&c, R41, Label::ThetaMinus, dir);
    let sup = always(&d.partition, Label::ThetaMinus);
    let res = run(&d, &certs, &sup, start, None, 0.3);
    assert_eq!(res.problems.len(), 1, "{:?}", res.problems);
    let p = &res.problems[0];
    assert_eq!(p.kind, ProblemKind::WrongExit, "{p:?}");
    assert!(p.message.contains("E_r^- instead of E_theta^-"), "{p:?}");
    assert!((p.t - t_in).abs() < 1e-9, "{} vs {t_in}", p.t);
    let last = res.followers[0].samples.last().unwrap();
    assert!((last.x[0].hypot(last.x[1]) - 15.0).abs() < 1e-9, "{last:?}");
}

#[test]
fn the_earliest_crossing_over_all_edges_is_the_one_reported() {
    // The same dip below r = 15, close enough to the ray θ = 0 that the
    // first step ends past E_theta^- (the commanded exit): the trajectory
    // left through E_r^- first, and that is what must be reported.
    let (d, c) = paper();
    let (start, dir, t_in) = grazing_line(0.001, 15.0 - 1e-5);
    let g = d.partition.region(4, 1);
    let end = [start[0] + 0.05 * dir[0], start[1] + 0.05 * dir[1]];
    let cl = g.clearances(end);
    assert!(cl[1] > 0.0 && cl[3] < 0.0, "{cl:?}");
    let certs = with_constant_field(&c, R41, Label::ThetaMinus, dir);
    let sup = always(&d.partition, Label::ThetaMinus);
    let res = run(&d, &certs, &sup, start, None, 0.3);
    assert_eq!(res.problems.len(), 1, "{:?}", res.problems);
    let p = &res.problems[0];
    assert_eq!(p.kind, ProblemKind::WrongExit, "{p:?}");
    assert!(p.message.contains("E_r^- instead of E_theta^-"), "{p:?}");
    assert!((p.t - t_in).abs() < 1e-9, "{} vs {t_in}", p.t);
}

#[test]
fn the_first_of_several_crossings_of_one_edge_in_a_step_is_found() {
    // A path near the ray θ = 0 of R[4,1] (the x axis) along which
    // y(t) = −C(t − 0.1)(t − 0.15)(t − 0.2): it crosses the ray out at
    // t = 0.1, back in at 0.15 and out again at 0.2. The field (1, y'(x − x0))
    // is quadratic along the path, which Dormand–Prince integrates exactly,
    // so after a first step of 0.05 s the error estimate lets the step grow
    // to its maximum of 0.25 s: one step spans all three roots and ends
    // outside. Bisecting that step from its ends finds the root at 0.2; the
    // trajectory left at 0.1.
    let d = HybridDesign::paper();
    let g = d.partition.region(4, 1);
    let (c, r1, r2, r3) = (10.0, 0.1, 0.15, 0.2);
    let x0 = 17.0;
    let field = |q: [f64; 2]| {
        let s = q[0] - x0;
        [
            1.0,
            -c * (3.0 * s * s - 2.0 * (r1 + r2 + r3) * s + (r1 * r2 + r1 * r3 + r2 * r3)),
        ]
    };
    let mut t = 0.0;
    let mut y = [x0, c * r1 * r2 * r3];
    let mut ends = Vec::new();
    let end = simulate::integrate_segment(
        &g,
        &field,
        &mut t,
        &mut y,
        1.0,
        None,
        Some(Edge::ThetaMinus),
        |t, _, _| ends.push(t),
    );
    assert_eq!(end, simulate::SegmentEnd::Crossed(Edge::ThetaMinus));
    assert_eq!(ends.len(), 2, "{ends:?}");
    assert!(ends[0] == 0.05, "{ends:?}");
    assert!((t - r1).abs() < 1e-12, "crossed at {t}, steps {ends:?}");
    assert!(y[1] <= 0.0 && y[1] > -1e-12, "{y:?}");
}

#[test]
fn a_corner_crossing_takes_the_commanded_exit() {
    // A line straight through the vertex (15, 0) of R[4,1], where E_r^- and
    // E_theta^- meet: both edges are crossed at the same time, and the
    // simulator must follow the commanded one.
    let (d, c) = paper();
    let start = [16.0, 0.5];
    let v = [(15.0 - start[0]) / 2.0, (0.0 - start[1]) / 2.0];
    for (label, next) in [
        (Label::RMinus, Region { i: 3, j: 1 }),
        (Label::ThetaMinus, Region { i: 4, j: 12 }),
    ] {
        let certs = with_constant_field(&c, R41, label, v);
        let sup = always(&d.partition, label);
        let res = run(&d, &certs, &sup, start, None, 2.5);
        assert!(
            res.problems
                .iter()
                .all(|p| p.kind != ProblemKind::WrongExit || p.region != Some(R41)),
            "{label:?}: {:?}",
            res.problems
        );
        assert_eq!(
            res.followers[0].regions_visited[..2],
            [R41, next],
            "{label:?}"
        );
        let crossed = res.events.iter().find(|e| e.t > 0.0).unwrap();
        assert!((crossed.t - 2.0).abs() < 1e-9, "{crossed:?}");
    }
}

#[test]
fn the_smallest_leader_distance_is_taken_between_samples_too() {
    // A straight line at 0.5 m/s past the leader (the centre of R[3,1]): its
    // closest approach lies between two integrator steps.
    let (d, c) = paper();
    let a = 15f64.to_radians();
    let leader = [12.5 * a.cos(), 12.5 * a.sin()];
    let b = 5f64.to_radians();
    let start = [17.5 * b.cos(), 17.5 * b.sin()];
    let dir = [-a.sin(), a.cos()];
    let v = [0.5 * dir[0], 0.5 * dir[1]];
    let certs = with_constant_field(&c, R41, Label::ThetaPlus, v);
    let sup = always(&d.partition, Label::ThetaPlus);
    let res = run(&d, &certs, &sup, start, Some(leader), 10.0);
    // Ten seconds inside R[4,1]: the run ends outside ring 1, its only problem.
    assert!(
        res.problems
            .iter()
            .all(|p| p.kind == ProblemKind::GoalNotReached),
        "{:?}",
        res.problems
    );
    assert_eq!(res.followers[0].regions_visited, vec![R41]);
    // The exact closest approach: 17.5·cos(10°) − 12.5 at t = 17.5·sin(10°)/0.5.
    let exact = 17.5 * 10f64.to_radians().cos() - 12.5;
    let at_samples = res.followers[0]
        .samples
        .iter()
        .map(|s| (s.x[0] - leader[0]).hypot(s.x[1] - leader[1]))
        .fold(f64::INFINITY, f64::min);
    assert!(
        at_samples > exact + 1e-7,
        "the test needs a minimum between samples"
    );
    let reported = res.followers[0].min_leader_distance.unwrap();
    assert!((reported - exact).abs() < 1e-9, "{reported} vs {exact}");
}

#[test]
fn starts_too_close_to_the_origin_are_rejected() {
    let (d, c) = paper();
    let g = derive_plant(&d, &c);
    let sup = des::supcon(&g, &s_f(&d.partition, false))
        .unwrap()
        .supervisor;
    let eps = simulate::ORIGIN_CLEARANCE * d.partition.r_max();
    for r in [1e-10, 1e-9, 1e-7, 0.99 * eps] {
        let sc = Scenario {
            name: "near".into(),
            supervisor: "S".into(),
            start: [r * 0.05f64.cos(), r * 0.05f64.sin()],
            leader: None,
            duration: 5.0,
        };
        let e = simulate(&d, &c, &sup, &sc).unwrap_err();
        assert!(
            matches!(
                e,
                SimError::Start {
                    source: sctc::hybrid::StartError::AtPlace { .. },
                    ..
                }
            ),
            "{r}: {e:?}"
        );
        assert!(e.to_string().contains("from the desired position"), "{e}");
    }
    // Just beyond ε every direction runs clean.
    for r in [1.01 * eps, 1e-4, 1e-3] {
        for k in 0..48 {
            let th = 0.0005 + k as f64 * TAU / 48.0;
            let sc = Scenario {
                name: "near".into(),
                supervisor: "S".into(),
                start: [r * th.cos(), r * th.sin()],
                leader: None,
                duration: 5.0,
            };
            let res = simulate(&d, &c, &sup, &sc).unwrap();
            assert!(res.clean(), "r = {r}, θ = {th}: {:?}", res.problems);
        }
    }
}
