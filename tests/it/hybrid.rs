//! Integration tests of the hybrid layer: the derived plant, its refinement,
//! the leader plant, the supervisors S_f and S_Ca of Sec. 6 (built in
//! `common`) and the simulator.

use crate::common::{centre, paper, s_ca, s_f, scenario};
use sctc::des::{self, Automaton, AutomatonBuilder, Relation};
use sctc::hybrid::plant::{OB, refinement_relation, verify_closed_loop};
use sctc::hybrid::*;

fn count_event(g: &Automaton, name: &str) -> usize {
    let e = g.alphabet().get(name).unwrap();
    g.transitions().filter(|t| t.1 == e).count()
}

fn target(g: &Automaton, from: &str, event: &str) -> Option<String> {
    let x = g.find_state(from)?;
    let e = g.alphabet().get(event)?;
    g.successor(x, e).map(|y| g.state_name(y))
}

#[test]
fn derived_plant_has_the_shape_of_sec_5_2() {
    let (d, c) = paper();
    let g = derive_plant(&d, &c);
    assert_eq!(g.num_states(), 96);
    assert_eq!(g.initial().len(), 48);
    assert_eq!(g.num_marked(), 12);
    assert!(
        g.initial()
            .iter()
            .all(|&x| g.state_name(x).starts_with("d["))
    );
    assert!(
        g.marked_states()
            .all(|x| g.state_name(x).starts_with("R[1,"))
    );
    assert_eq!(count_event(&g, "C0"), 48);
    assert_eq!(count_event(&g, "Cr_plus"), 36);
    assert_eq!(count_event(&g, "Cr_minus"), 36);
    assert_eq!(count_event(&g, "Ctheta_plus"), 48);
    assert_eq!(count_event(&g, "Ctheta_minus"), 48);
    assert_eq!(g.num_transitions(), 48 * 5 - 24 + 48);
    // Wrap-around both ways.
    assert_eq!(
        target(&g, "R[1,12]", "Ctheta_plus").as_deref(),
        Some("d[1,1]")
    );
    assert_eq!(
        target(&g, "R[2,1]", "Ctheta_minus").as_deref(),
        Some("d[2,12]")
    );
    assert_eq!(target(&g, "R[3,4]", "Cr_minus").as_deref(), Some("d[2,4]"));
    assert_eq!(target(&g, "R[3,4]", "Cr_plus").as_deref(), Some("d[4,4]"));
    assert_eq!(target(&g, "R[1,4]", "Cr_minus"), None);
    assert_eq!(target(&g, "R[4,4]", "Cr_plus"), None);
    assert_eq!(target(&g, "d[3,4]", "O[3,4]").as_deref(), Some("R[3,4]"));
    assert!(
        !g.alphabet()
            .is_controllable(g.alphabet().get("O[2,2]").unwrap())
    );
    assert!(g.is_deterministic());
}

#[test]
fn infeasible_labels_are_left_out_of_the_plant() {
    let mut d = HybridDesign::paper();
    // Quarter sectors: the θ exits, C0 and C_r^- are infeasible; C_r^+ is not.
    d.partition = Partition::uniform(20.0, 4, 4).unwrap();
    let c = certify(&d);
    let g = derive_plant(&d, &c);
    assert_eq!(count_event(&g, "Ctheta_plus"), 0);
    assert_eq!(count_event(&g, "Ctheta_minus"), 0);
    assert_eq!(count_event(&g, "C0"), 0);
    assert_eq!(count_event(&g, "Cr_minus"), 0);
    assert_eq!(count_event(&g, "Cr_plus"), 12);
    // The events stay in the alphabet so specifications still share them.
    assert!(g.alphabet().contains("C0"));
}

#[test]
fn refinement_over_approximates_and_the_relation_is_computed() {
    let (d, c) = paper();
    let g = derive_plant(&d, &c);
    let classes = paper_classes(&d.partition);
    assert_eq!(
        classes.iter().map(|c| c.0.as_str()).collect::<Vec<_>>(),
        ["R_final", "R_middle", "R_last", "d"]
    );
    let r = refine(&g, &classes).unwrap();
    assert_eq!(r.num_states(), 4);
    assert_eq!(r.initial().len(), 1);
    let rel = refinement_relation(&g, &r);
    // The quotient forgets which region a detection state stands for.
    let Relation::Subset { witness } = &rel.generated else {
        panic!("expected L(G) ⊂ L(G_ref), got {:?}", rel.generated);
    };
    assert!(des::included(&g, &r, des::Lang::Generated).is_ok());
    assert!(!witness.string.is_empty());
    assert!(matches!(rel.marked, Relation::Subset { .. }));
    // A plant whose ring index does not matter and with one sector per class
    // collapses exactly: a single ring and a single class per state kind.
    let mut one = HybridDesign::paper();
    one.partition = Partition::uniform(5.0, 1, 12).unwrap();
    let c1 = certify(&one);
    let g1 = derive_plant(&one, &c1);
    let trivial: Vec<(String, Vec<String>)> = (0..g1.num_states())
        .map(|x| (format!("c{x}"), vec![g1.state_name(x as u32)]))
        .collect();
    let r1 = refine(&g1, &trivial).unwrap();
    assert_eq!(refinement_relation(&g1, &r1).generated, Relation::Equal);
}

#[test]
fn refinement_rejects_bad_classes() {
    let (d, c) = paper();
    let g = derive_plant(&d, &c);
    let mut classes = paper_classes(&d.partition);
    classes[0].1.push("R[9,9]".into());
    assert!(matches!(
        refine(&g, &classes),
        Err(PlantError::UnknownState { .. })
    ));
    let mut classes = paper_classes(&d.partition);
    classes[0].1.push("R[2,1]".into());
    let err = refine(&g, &classes).unwrap_err();
    assert!(
        matches!(err, PlantError::OverlappingClasses { .. }),
        "{err}"
    );
    let mut classes = paper_classes(&d.partition);
    classes.pop();
    let err = refine(&g, &classes).unwrap_err();
    assert!(err.to_string().contains("d[1,1]"), "{err}");
    assert!(err.to_diagnostic().render().contains("exactly once"));
}

#[test]
fn s_f_on_the_plant_is_controllable_nonblocking_and_reaches_ring_1() {
    let (d, c) = paper();
    let g = derive_plant(&d, &c);
    let v = verify_closed_loop(&g, &s_f(&d.partition, false), None);
    assert!(v.ok, "{v:?}");
    let sup = des::supcon(&g, &s_f(&d.partition, false)).unwrap();
    assert!(sup.empty_reason.is_none());
    assert!(sup.supervisor.num_states() > 0);
}

#[test]
fn s_f_with_s_ca_avoids_every_leader_position() {
    let (d, c) = paper();
    let s = des::parallel(&s_f(&d.partition, true), &s_ca());
    let verdicts = verify_all_leaders(&d, &c, &s);
    assert_eq!(verdicts.len(), 48);
    for v in &verdicts {
        assert!(v.verdict.ok, "{:?}", v);
    }
}

#[test]
fn s_f_alone_collides_with_a_leader_inside_the_horizon() {
    let (d, c) = paper();
    let verdicts = verify_all_leaders(&d, &c, &s_f(&d.partition, false));
    for v in &verdicts {
        if v.leader.i == 4 {
            // Nothing lies outside the last ring, so no inward path crosses it.
            assert!(v.verdict.ok, "{v:?}");
        } else {
            assert!(!v.verdict.collision_free, "{v:?}");
            let s = v.verdict.collision_string.as_ref().unwrap();
            let from = Region {
                i: v.leader.i + 1,
                j: v.leader.j,
            };
            assert_eq!(
                s.names(),
                [
                    from.observation_name(),
                    OB.to_string(),
                    "Cr_minus".to_string()
                ]
            );
        }
    }
    let lp = leader_plant(&d, &c, Region { i: 3, j: 1 });
    assert_eq!(lp.initial().len(), 47);
    assert_eq!(target(&lp, "d[4,1]", "O[4,1]").as_deref(), Some("b[4,1]"));
    assert_eq!(target(&lp, "b[4,1]", OB).as_deref(), Some("R[4,1]"));
}

#[test]
fn closed_loop_defects_are_reported_with_strings() {
    let (d, c) = paper();
    let g = derive_plant(&d, &c);
    // A supervisor that ignores O[3,5] cannot be controllable.
    let mut b = AutomatonBuilder::new("deaf");
    let wait = b.state("wait");
    let outer = b.state("outer");
    let fin = b.state("final");
    let c0 = b.add_event("C0", true);
    let down = b.add_event("Cr_minus", true);
    let turn = b.add_event("Ctheta_plus", true);
    b.add_event("Cr_plus", true);
    b.add_event("Ctheta_minus", true);
    for r in d.partition.regions() {
        let o = b.add_event(&r.observation_name(), false);
        if r != (Region { i: 3, j: 5 }) {
            b.add_transition(wait, o, if r.i == 1 { fin } else { outer });
        }
    }
    b.add_transition(fin, c0, fin);
    b.add_transition(outer, down, wait);
    b.set_initial(wait);
    for x in [wait, outer, fin] {
        b.set_marked(x);
    }
    let deaf = b.clone().build();
    let v = verify_closed_loop(&g, &deaf, None);
    assert!(!v.controllable);
    let ce = v.controllability_counterexample.unwrap();
    assert_eq!(
        (ce.string.len(), ce.uncontrollable_name()),
        (0, Some("O[3,5]"))
    );
    // One that may also turn forever in the outer rings: nonblocking, but a livelock.
    b.add_transition(outer, turn, wait);
    let o35 = b.add_event("O[3,5]", false);
    b.add_transition(wait, o35, outer);
    let restless = b.build();
    let v = verify_closed_loop(&g, &restless, None);
    assert!(v.controllable && v.nonblocking, "{v:?}");
    assert!(!v.livelock_free);
    let l = v.livelock.unwrap();
    let cycle = l.cycle_names().unwrap();
    assert!(cycle.iter().any(|e| e == "Ctheta_plus"), "{l}");
}

/// S_f with its ring-1 behaviour changed: `Hold` is the paper's (C0),
/// `Nothing` enables no controller in ring 1, `Bounce` goes back out with
/// C_r^+ (and S_f then brings it in again, forever).
#[derive(Clone, Copy, Debug)]
enum Ring1 {
    Hold,
    Nothing,
    Bounce,
}

fn s_f_in_ring1(p: &Partition, ring1: Ring1) -> Automaton {
    let mut b = AutomatonBuilder::new("S_f_variant");
    let c0 = b.add_event("C0", true);
    let down = b.add_event("Cr_minus", true);
    let up = b.add_event("Cr_plus", true);
    b.add_event("Ctheta_minus", true);
    b.add_event("Ctheta_plus", true);
    let wait = b.state("wait");
    let fin = b.state("final");
    let outer = b.state("outer");
    for r in p.regions() {
        let o = b.add_event(&r.observation_name(), false);
        b.add_transition(wait, o, if r.i == 1 { fin } else { outer });
    }
    match ring1 {
        Ring1::Hold => b.add_transition(fin, c0, fin),
        Ring1::Nothing => {}
        Ring1::Bounce => b.add_transition(fin, up, wait),
    }
    b.add_transition(outer, down, wait);
    b.set_initial(wait);
    for x in [wait, fin, outer] {
        b.set_marked(x);
    }
    b.build()
}

#[test]
fn the_follower_must_reach_ring_1_with_a_controller_and_stay_there() {
    let (d, c) = paper();
    let g = derive_plant(&d, &c);
    // (variant, always_commanded, its string, stays_in_ring1, its string)
    type Case<'a> = (
        Ring1,
        bool,
        Option<&'a [&'a str]>,
        bool,
        Option<&'a [&'a str]>,
    );
    let cases: &[Case] = &[
        (Ring1::Hold, true, None, true, None),
        // Nonblocking and livelock-free, but the follower has no vector field in ring 1.
        (Ring1::Nothing, false, Some(&["O[1,1]"]), true, None),
        // Every cycle passes through ring 1 (marked), so only the ring-1 check sees it.
        (
            Ring1::Bounce,
            true,
            None,
            false,
            Some(&["O[1,1]", "Cr_plus"]),
        ),
    ];
    let owned = |s: Option<&[&str]>| s.map(|s| s.iter().map(|e| e.to_string()).collect::<Vec<_>>());
    for &(variant, commanded, c_str, stays, s_str) in cases {
        let v = verify_closed_loop(&g, &s_f_in_ring1(&d.partition, variant), None);
        assert!(v.error.is_none(), "{variant:?}: {v:?}");
        assert!(
            v.controllable && v.nonblocking && v.livelock_free,
            "{variant:?}: {v:?}"
        );
        assert_eq!(v.always_commanded, commanded, "{variant:?}");
        assert_eq!(
            v.uncommanded_string.map(|c| c.names()),
            owned(c_str),
            "{variant:?}"
        );
        assert_eq!(v.stays_in_ring1, stays, "{variant:?}");
        assert_eq!(
            v.ring1_exit_string.map(|c| c.names()),
            owned(s_str),
            "{variant:?}"
        );
        assert_eq!(v.ok, commanded && stays, "{variant:?}");
    }
}

/// The closed-loop verdicts need the meaning of every plant state (region,
/// detection, warning), which only a derived plant carries
/// (`hybrid::PlantModel`): a quotient or a renamed automaton cannot be
/// passed at all, so it can never pass vacuously. On the leader plant
/// itself, S_f alone runs into the leader.
#[test]
fn s_f_alone_runs_into_the_leader_on_the_leader_plant() {
    let (d, c) = paper();
    let leader = Region { i: 3, j: 1 };
    let lp = leader_plant(&d, &c, leader);
    let sf = s_f(&d.partition, false);
    let v = verify_closed_loop(&lp, &sf, Some(leader));
    assert!(v.error.is_none() && !v.collision_free && !v.ok, "{v:?}");
}

#[test]
fn a_leader_on_a_boundary_forbids_every_region_it_touches() {
    let (d, c) = paper();
    // On the ray θ = π/6 between R[3,1] and R[3,2].
    let t = std::f64::consts::PI / 6.0;
    let point = [12.5 * t.cos(), 12.5 * t.sin()];
    let touched = d.partition.regions_containing(point);
    assert_eq!(touched, [Region { i: 3, j: 1 }, Region { i: 3, j: 2 }]);
    let s = des::parallel(&s_f(&d.partition, true), &s_ca());
    // Warned about both, S_f ‖ S_Ca turns twice past them and still reaches ring 1.
    let both = leader_plant_in(&d, &c, &touched);
    assert_eq!(both.initial().len(), 46);
    assert_eq!(target(&both, "d[4,1]", "O[4,1]").as_deref(), Some("b[4,1]"));
    assert_eq!(target(&both, "d[4,2]", "O[4,2]").as_deref(), Some("b[4,2]"));
    let v = verify_closed_loop_avoiding(&both, &s, &touched);
    assert!(v.ok, "{v:?}");
    // Built only for the region `locate` picks, the plant lets the follower
    // start in R[3,1], which touches the leader's point (the empty string).
    let one = leader_plant(&d, &c, d.partition.locate(point).unwrap());
    let v = verify_closed_loop_avoiding(&one, &s, &touched);
    assert!(!v.collision_free && !v.ok, "{v:?}");
    assert_eq!(v.collision_string.unwrap().names(), Vec::<String>::new());
    // One region is the old construction.
    let single = leader_plant_in(&d, &c, &[Region { i: 3, j: 1 }]);
    let old = leader_plant(&d, &c, Region { i: 3, j: 1 });
    assert_eq!(
        (
            single.num_states(),
            single.num_transitions(),
            single.initial()
        ),
        (old.num_states(), old.num_transitions(), old.initial())
    );
}

#[test]
fn every_outer_start_reaches_ring_1_under_the_synthesised_supervisor() {
    let (d, c) = paper();
    let g = derive_plant(&d, &c);
    let sup = des::supcon(&g, &s_f(&d.partition, false))
        .unwrap()
        .supervisor;
    for r in d.partition.regions().filter(|r| r.i > 1) {
        let res = simulate(
            &d,
            &c,
            &sup,
            &scenario("outer", centre(&d.partition, r), None),
        )
        .unwrap();
        assert!(res.clean(), "{r}: {:?}", res.problems);
        let s = &res.followers[0];
        assert_eq!(s.final_region.i, 1, "{r}: {s:?}");
        assert!(s.max_speed < 1.5);
        // Straight inwards: one region per ring, same sector.
        let expect: Vec<Region> = (1..=r.i).rev().map(|i| Region { i, j: r.j }).collect();
        assert_eq!(s.regions_visited, expect);
        // Within the sum of the certified exit-time bounds.
        let bound: f64 = (2..=r.i)
            .map(|i| {
                c.get(Region { i, j: r.j }, Label::RMinus)
                    .unwrap()
                    .exit_time_bound
                    .unwrap()
            })
            .sum();
        assert!(
            s.reached_ring1_at.unwrap() <= bound,
            "{r}: {s:?} vs {bound}"
        );
        // The events alternate observation and command, starting with O of the start.
        assert_eq!(res.events[0].event.to_string(), r.observation_name());
        assert_eq!(res.events[1].event.to_string(), "Cr_minus");
        assert_eq!(res.events.last().unwrap().event.to_string(), "C0");
        // C0 holds it in ring 1: it settles inside R[1,j], away from the origin.
        assert!(s.final_distance > 0.5 && s.final_distance < 5.0, "{s:?}");
    }
}

#[test]
fn the_fig_26_collision_scenario_goes_around_the_leader() {
    let (d, c) = paper();
    let leader_region = Region { i: 3, j: 1 };
    let leader = centre(&d.partition, leader_region);
    let s = des::parallel(&s_f(&d.partition, true), &s_ca());
    // The compiler's supervisor: supcon of the leader plant against S.
    let plant = leader_plant(&d, &c, leader_region);
    let sup = des::supcon(&plant, &s).unwrap().supervisor;
    for supervisor in [&s, &sup] {
        let res = simulate(
            &d,
            &c,
            supervisor,
            &scenario(
                "fig26",
                centre(&d.partition, Region { i: 4, j: 1 }),
                Some(leader),
            ),
        )
        .unwrap();
        assert!(res.clean(), "{:?}", res.problems);
        let v = &res.followers[0].regions_visited;
        assert!(!v.contains(&leader_region), "{v:?}");
        assert_eq!(
            v,
            &[
                Region { i: 4, j: 1 },
                Region { i: 4, j: 2 },
                Region { i: 3, j: 2 },
                Region { i: 2, j: 2 },
                Region { i: 1, j: 2 }
            ]
        );
        let ev: Vec<String> = res
            .events
            .iter()
            .take(4)
            .map(|e| e.event.to_string())
            .collect();
        assert_eq!(ev, ["O[4,1]", "Ob", "Ctheta_plus", "O[4,2]"]);
        assert_eq!(
            res.leader.as_ref().map(|l| l.regions[0][0]),
            Some(leader_region)
        );
        assert!(res.followers[0].min_leader_distance.unwrap() > 0.0);
        assert!(res.followers[0].max_speed < 1.5);
    }
    // Without S_Ca the follower runs into the leader's region, and the simulator says so.
    let res = simulate(
        &d,
        &c,
        &s_f(&d.partition, false),
        &scenario(
            "no-avoidance",
            centre(&d.partition, Region { i: 4, j: 1 }),
            Some(leader),
        ),
    )
    .unwrap();
    assert!(
        res.problems
            .iter()
            .any(|p| p.kind == sctc::hybrid::ProblemKind::Collision)
    );
}

#[test]
fn the_simulator_reports_wrong_exits_stalls_and_speeding() {
    use sctc::hybrid::ProblemKind;
    let (d, c) = paper();
    let sup = s_f(&d.partition, false);
    let start = centre(&d.partition, Region { i: 3, j: 1 });
    let tamper = |f: &dyn Fn(&mut Certificate)| {
        let mut t = c.clone();
        for cert in t.certificates.iter_mut() {
            if cert.region == (Region { i: 3, j: 1 }) && cert.label == Label::RMinus {
                f(cert);
            }
        }
        t
    };
    let theta_plus = c
        .get(Region { i: 3, j: 1 }, Label::ThetaPlus)
        .unwrap()
        .vertex_values;
    let wrong = tamper(&|cert| cert.vertex_values = theta_plus);
    let res = simulate(&d, &wrong, &sup, &scenario("wrong", start, None)).unwrap();
    assert_eq!(res.problems.len(), 1, "{:?}", res.problems);
    assert_eq!(res.problems[0].kind, ProblemKind::WrongExit);
    assert!(
        res.problems[0]
            .message
            .contains("E_theta^+ instead of E_r^-")
    );
    let hold = c
        .get(Region { i: 3, j: 1 }, Label::C0)
        .unwrap()
        .vertex_values;
    let stall = tamper(&|cert| cert.vertex_values = hold);
    let res = simulate(&d, &stall, &sup, &scenario("stall", start, None)).unwrap();
    assert_eq!(
        res.problems[0].kind,
        ProblemKind::Stall,
        "{:?}",
        res.problems
    );
    let fast = tamper(&|cert| {
        for v in cert.vertex_values.iter_mut() {
            *v = [v[0] * 2.5, v[1] * 2.5];
        }
    });
    let res = simulate(&d, &fast, &sup, &scenario("fast", start, None)).unwrap();
    assert_eq!(res.problems.len(), 1, "{:?}", res.problems);
    assert_eq!(res.problems[0].kind, ProblemKind::VelocityBound);
    assert_eq!(res.followers[0].final_region.i, 1);
    // The same run twice gives the same result, bit for bit.
    let a = simulate(&d, &c, &sup, &scenario("again", start, None)).unwrap();
    let b = simulate(&d, &c, &sup, &scenario("again", start, None)).unwrap();
    assert_eq!(a, b);
}

#[test]
fn bad_scenarios_are_rejected() {
    let (d, c) = paper();
    let sup = s_f(&d.partition, false);
    let run = |start: [f64; 2], leader: Option<[f64; 2]>, duration: f64| {
        let s = Scenario {
            name: "bad".into(),
            supervisor: "S_f".into(),
            start,
            leader,
            duration,
        };
        simulate(&d, &c, &sup, &s).unwrap_err()
    };
    assert!(matches!(
        run([30.0, 0.0], None, 10.0),
        SimError::Start {
            source: sctc::hybrid::StartError::Outside { .. },
            ..
        }
    ));
    assert!(matches!(
        run([0.0, 0.0], None, 10.0),
        SimError::Start {
            source: sctc::hybrid::StartError::AtPlace { .. },
            ..
        }
    ));
    assert!(matches!(
        run([1.0, 1.0], None, 0.0),
        SimError::BadDuration { .. }
    ));
    assert!(matches!(
        run([1.0, 1.0], Some([0.0, 40.0]), 5.0),
        SimError::LeaderOutside { .. }
    ));
    let e = run([1.0, 1.0], Some([1.5, 1.5]), 5.0);
    assert!(matches!(e, SimError::StartInLeaderRegion { .. }));
    assert!(e.to_diagnostic().render().contains("region R[1,2]"));
}

#[test]
fn the_run_report_serialises_without_samples() {
    // A run has one JSON shape, `RunSummary` (report.json and summary.json).
    let (d, c) = paper();
    let sup = s_f(&d.partition, false);
    let res = simulate(&d, &c, &sup, &scenario("json", [17.0, 2.0], None)).unwrap();
    let json = serde_json::to_value(sctc::emit::sim::RunSummary::of(&res)).unwrap();
    assert_eq!(json["clean"], true);
    let f = &json["followers"][0];
    assert!(f["final_region"].as_str().unwrap().starts_with("R[1,"));
    assert_eq!(
        f["samples"].as_u64().unwrap() as usize,
        res.followers[0].samples.len()
    );
    assert_eq!(json["events"].as_u64().unwrap() as usize, res.events.len());
    assert_eq!(f["regions_visited"][0], "R[4,1]");
    let certs = serde_json::to_value(&c).unwrap();
    assert_eq!(
        certs["certificates"].as_array().unwrap().len(),
        c.certificates.len()
    );
    assert_eq!(certs["certificates"][0]["label"], "C0");
}

/// A point of region `r` at (λ_r, λ_θ).
fn at(p: &Partition, r: Region, lr: f64, lt: f64) -> [f64; 2] {
    let g = p.region(r.i, r.j);
    let (rr, t) = (
        g.r_lo + lr * (g.r_hi - g.r_lo),
        g.theta_lo + lt * (g.theta_hi - g.theta_lo),
    );
    [rr * t.cos(), rr * t.sin()]
}

#[test]
fn starts_near_every_corner_behave_too() {
    let (d, c) = paper();
    let sup = s_f(&d.partition, false);
    let corners = [(0.01, 0.01), (0.99, 0.01), (0.01, 0.99), (0.99, 0.99)];
    for r in d.partition.regions() {
        for &(lr, lt) in &corners {
            let start = at(&d.partition, r, lr, lt);
            let res = simulate(&d, &c, &sup, &scenario("corner", start, None)).unwrap();
            assert!(res.clean(), "{r} ({lr}, {lt}): {:?}", res.problems);
            assert_eq!(
                res.followers[0].final_region,
                Region { i: 1, j: r.j },
                "{r}"
            );
            assert!(res.followers[0].max_speed < 1.5);
            if r.i == 1 {
                // C0 keeps a ring-1 start in its region.
                assert_eq!(res.followers[0].regions_visited, vec![r]);
            }
        }
    }
}

#[test]
fn a_smaller_first_ring_reduces_the_steady_state_error() {
    // Sec. 8: only the first ring sets the final precision.
    let (d, c) = paper();
    let sup = s_f(&d.partition, false);
    let uniform = simulate(&d, &c, &sup, &scenario("uniform", [17.0, 2.0], None)).unwrap();
    let mut fine = HybridDesign::paper();
    fine.partition = Partition::new(
        vec![0.0, 1.0, 7.0, 13.0, 20.0],
        fine.partition.angles().to_vec(),
    )
    .unwrap();
    let cf = certify(&fine);
    assert!(cf.all_feasible());
    let small = simulate(
        &fine,
        &cf,
        &sup,
        &scenario("small ring 1", [17.0, 2.0], None),
    )
    .unwrap();
    assert!(uniform.clean() && small.clean());
    // The C0 equilibrium sits near the middle of the ring-1 region.
    assert!(
        (uniform.followers[0].final_distance - 2.5).abs() < 0.5,
        "{:?}",
        uniform.followers[0]
    );
    assert!(
        small.followers[0].final_distance < 1.0,
        "{:?}",
        small.followers[0]
    );
}

/// A deterministic supervisor with `m` states over the leader plant's whole
/// alphabet, drawn from `seed`: observations move between states by ring,
/// each label and `Ob` is enabled in some states. Most draws fail some
/// closed-loop check for some leader, some pass everywhere.
fn random_supervisor(p: &Partition, seed: u64, m: u32) -> Automaton {
    let mut x = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut next = move |n: u32| {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((x >> 33) % n as u64) as u32
    };
    let mut b = AutomatonBuilder::new(format!("R{seed}"));
    let labels: Vec<_> = Label::ALL
        .iter()
        .map(|l| b.add_event(l.event_name(), true))
        .collect();
    let ob = b.add_event(OB, false);
    let states: Vec<_> = (0..m).map(|k| b.state(&format!("s{k}"))).collect();
    // Per state and ring, where an observation leads.
    let rings: Vec<Vec<u32>> = (0..m)
        .map(|_| (0..p.rings()).map(|_| next(m)).collect())
        .collect();
    for r in p.regions() {
        let o = b.add_event(&r.observation_name(), false);
        for s in 0..m {
            // Rarely refuse an observation (a controllability failure).
            if next(40) != 0 {
                b.add_transition(
                    states[s as usize],
                    o,
                    states[rings[s as usize][r.i - 1] as usize],
                );
            }
        }
    }
    for s in 0..m {
        for &l in &labels {
            if next(3) == 0 {
                b.add_transition(states[s as usize], l, states[next(m) as usize]);
            }
        }
        if next(2) == 0 {
            b.add_transition(states[s as usize], ob, states[next(m) as usize]);
        }
        if next(3) != 0 {
            b.set_marked(states[s as usize]);
        }
    }
    b.set_initial(states[0]);
    b.build()
}

/// `good` with a few transitions changed at random (dropped, added with a
/// controller label, or redirected), drawn from `seed`: supervisors that
/// fail for some leader positions only.
fn perturbed(good: &Automaton, seed: u64) -> Automaton {
    let mut x = seed.wrapping_mul(0x9E3779B97F4A7C15).wrapping_add(7);
    let mut next = move |n: usize| {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x % n as u64) as usize
    };
    let n = good.num_states();
    let mut edges: Vec<(u32, u32, u32)> = good.transitions().collect();
    for _ in 0..1 + next(3) {
        match next(3) {
            0 if !edges.is_empty() => {
                let k = next(edges.len());
                edges.remove(k);
            }
            1 => {
                let l = Label::ALL[next(5)];
                let e = good.alphabet().get(l.event_name()).unwrap();
                let s = next(n) as u32;
                if good.successor(s, e).is_none() {
                    edges.push((s, e, next(n) as u32));
                }
            }
            _ if !edges.is_empty() => {
                let k = next(edges.len());
                edges[k].2 = next(n) as u32;
            }
            _ => {}
        }
    }
    let mut b = AutomatonBuilder::new(format!("P{seed}"));
    for (_, e) in good.alphabet().iter() {
        b.add_event(&e.name, e.controllable);
    }
    let ids: Vec<_> = (0..n as u32).map(|s| b.state(&format!("s{s}"))).collect();
    for (s, e, t) in edges {
        b.add_transition(ids[s as usize], e, ids[t as usize]);
    }
    for &s in good.initial() {
        b.set_initial(ids[s as usize]);
    }
    for s in good.marked_states() {
        b.set_marked(ids[s as usize]);
    }
    b.build()
}

/// `all_leaders_ok` (one product, each leader only where it changes
/// something) agrees with `verify_closed_loop` on every region's own leader
/// plant, for the paper's supervisors and for random ones, on a uniform and
/// a non-uniform partition.
#[test]
fn fast_leader_check_agrees_with_the_per_region_check() {
    let (d, c) = paper();
    let mut designs = vec![(d, c)];
    let mut nonuniform = HybridDesign::paper();
    nonuniform.partition = Partition::new(
        vec![0.0, 3.0, 7.0, 12.0, 20.0],
        (0..=10)
            .map(|k| std::f64::consts::TAU * k as f64 / 10.0)
            .collect(),
    )
    .unwrap();
    let nc = certify(&nonuniform);
    designs.push((nonuniform, nc));
    let (mut passes, mut fails, mut mixed) = (0, 0, 0);
    for (d, c) in &designs {
        let p = &d.partition;
        let mut sups = vec![
            des::parallel(&s_f(p, true), &s_ca()),
            s_f(p, false),
            s_f(p, true),
        ];
        for seed in 0..20 {
            sups.push(random_supervisor(p, seed, 2 + (seed % 4) as u32));
        }
        let good = des::parallel(&s_f(p, true), &s_ca());
        for seed in 0..40 {
            sups.push(perturbed(&good, seed));
        }
        for s in &sups {
            let slow: Vec<bool> = verify_all_leaders(d, c, s)
                .iter()
                .map(|v| v.verdict.ok)
                .collect();
            let fast =
                sctc::hybrid::plant::all_leaders_ok(d, c, s).expect("a deterministic supervisor");
            assert_eq!(fast, slow, "supervisor {}", s.name);
            let ok = slow.iter().filter(|&&b| b).count();
            passes += ok;
            fails += slow.len() - ok;
            mixed += usize::from(ok > 0 && ok < slow.len());
        }
    }
    // Both verdicts occur, also for one supervisor over different leaders,
    // so the comparison is not vacuous.
    assert!(
        passes > 100 && fails > 100 && mixed >= 20,
        "{passes} pass, {fails} fail, {mixed} mixed"
    );
}
