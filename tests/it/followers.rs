//! Formations of several followers (issue 11): the conflict geometry against
//! dense sampling and the issue's numbers on the V example, the discrete
//! model (safe placements, refused starts), both supervisors and their
//! checks, and the run where a transit must occupy both regions.

use crate::common::centre;
use sctc::formation::synth::Monolithic;
use sctc::formation::*;
use sctc::hybrid::*;

/// The issue's V: A (−15, 10), B (−15, −10), C (−30, 0), each the paper's
/// design (R_m = 20, 4 × 12, |u| < 1.5), d_min = 1.
pub fn v_formation() -> (Formation, Vec<CertificateTable>) {
    let d = HybridDesign::paper();
    let c = certify(&d);
    let formation = Formation::v(&d);
    (formation, vec![c.clone(), c.clone(), c])
}

/// Dense samples of a closed footprint: a grid in (r, θ) with `n` steps each
/// way, boundaries included.
fn samples(f: &Footprint, n: usize) -> Vec<[f64; 2]> {
    let mut out = Vec::with_capacity((n + 1) * (n + 1));
    for a in 0..=n {
        let r = f.r_lo + (f.r_hi - f.r_lo) * a as f64 / n as f64;
        for b in 0..=n {
            let t = f.a + (f.b - f.a) * b as f64 / n as f64;
            out.push([f.centre[0] + r * t.cos(), f.centre[1] + r * t.sin()]);
        }
    }
    out
}

/// The largest distance from any point of the footprint to its nearest
/// sample: half the diagonal of a grid cell, bounded by the radial step and
/// the arc step on the outer circle.
fn sample_gap(f: &Footprint, n: usize) -> f64 {
    let dr = (f.r_hi - f.r_lo) / n as f64;
    let ds = f.r_hi * (f.b - f.a) / n as f64;
    0.5 * dr.hypot(ds)
}

#[test]
fn exact_distances_agree_with_dense_sampling_on_the_v_example() {
    let (formation, _) = v_formation();
    let p = &formation.followers[0].design.partition;
    let n = 12;
    let fs = &formation.followers;
    for k in 0..fs.len() {
        for l in k + 1..fs.len() {
            let a: Vec<(Region, Footprint, Vec<[f64; 2]>)> = p
                .regions()
                .map(|r| {
                    let f = Footprint::of(p, r, fs[k].offset);
                    (r, f, samples(&f, n))
                })
                .collect();
            let b: Vec<(Region, Footprint, Vec<[f64; 2]>)> = p
                .regions()
                .map(|r| {
                    let f = Footprint::of(p, r, fs[l].offset);
                    (r, f, samples(&f, n))
                })
                .collect();
            for (ra, fa, sa) in &a {
                for (rb, fb, sb) in &b {
                    let exact = fa.distance(fb);
                    let mut sampled = f64::INFINITY;
                    for x in sa {
                        for y in sb {
                            sampled = sampled.min((x[0] - y[0]).hypot(x[1] - y[1]));
                        }
                    }
                    // Sampled points are in the footprints, so the exact
                    // distance is never above the sampled one; and every
                    // point is within the gap of a sample, so the sampled
                    // distance exceeds the exact one by at most both gaps.
                    let gap = sample_gap(fa, n) + sample_gap(fb, n);
                    assert!(
                        exact <= sampled + 1e-9,
                        "{} {ra} vs {} {rb}: exact {exact} > sampled {sampled}",
                        fs[k].name,
                        fs[l].name
                    );
                    assert!(
                        sampled - exact <= gap + 1e-9,
                        "{} {ra} vs {} {rb}: exact {exact} much below sampled {sampled}",
                        fs[k].name,
                        fs[l].name
                    );
                }
            }
        }
    }
}

#[test]
fn point_distances_agree_with_dense_sampling() {
    let (formation, _) = v_formation();
    let p = &formation.followers[0].design.partition;
    for f in &formation.followers {
        for r in p.regions() {
            let fp = Footprint::of(p, r, f.offset);
            let exact = fp.distance_to_point([0.0, 0.0]);
            let sampled = samples(&fp, 200)
                .iter()
                .map(|x| x[0].hypot(x[1]))
                .fold(f64::INFINITY, f64::min);
            assert!(exact <= sampled + 1e-9, "{} {r}", f.name);
            assert!(
                sampled - exact <= sample_gap(&fp, 200) + 1e-9,
                "{} {r}",
                f.name
            );
        }
    }
}

#[test]
fn v_example_has_the_issues_conflicts_and_leader_regions() {
    let (formation, certs) = v_formation();
    let model = FormationModel::new(formation, &certs).unwrap();
    let counts: Vec<(usize, usize, usize)> = model
        .conflicts
        .iter()
        .map(|c| (c.first, c.second, c.pairs.len()))
        .collect();
    assert_eq!(counts, vec![(0, 1, 142), (0, 2, 139), (1, 2, 139)]);
    assert_eq!(model.leader_regions[0], vec![Region { i: 4, j: 11 }]);
    assert_eq!(model.leader_regions[1], vec![Region { i: 4, j: 2 }]);
    assert!(model.leader_regions[2].is_empty());
    let (safe, total) = model.count_safe_placements();
    assert_eq!((safe, total), (88_116, 110_592));
}

fn auto_design(r_max: f64, rings: usize, sectors: usize) -> HybridDesign {
    let controllers = Label::ALL[1..]
        .iter()
        .map(|&l| {
            (
                l,
                ControllerDesign::Auto {
                    speed: 1.0,
                    margin: 1e-3,
                },
            )
        })
        .chain([(Label::C0, ControllerDesign::paper_c0(1.0))])
        .collect();
    HybridDesign {
        partition: Partition::uniform(r_max, rings, sectors).unwrap(),
        bound: VelocityBound::Disk { radius: 1.5 },
        controllers,
    }
}

/// Two followers on 2 × 6 partitions of radius 6 whose horizons overlap a
/// lot: A at (−8, 4), B at (−8, −4), d_min = 1.
fn small_pair(moves: Moves, occupancy: Occupancy) -> FormationModel {
    let d = auto_design(6.0, 2, 6);
    let c = certify(&d);
    let f = |name: &str, x: f64, y: f64| Follower {
        name: name.into(),
        offset: [x, y],
        design: d.clone(),
    };
    let formation = Formation {
        followers: vec![f("A", -8.0, 4.0), f("B", -8.0, -4.0)],
        d_min: 1.0,
        moves,
        occupancy,
    };
    FormationModel::new(formation, &[c.clone(), c]).unwrap()
}

/// Every claim of both supervisors, as one text for a snapshot.
fn claims(model: &FormationModel, mono: &Monolithic) -> String {
    let mods = modules(model).unwrap();
    let ml = modular_product(model, &mods).unwrap();
    let rel = sctc::formation::synth::relation(&ml, mono);
    let (safe, total) = model.count_safe_placements();
    let mut out = format!(
        "conflicting pairs: {:?}\nsafe placements: {safe} of {total}\n",
        model
            .conflicts
            .iter()
            .map(|c| c.pairs.len())
            .collect::<Vec<_>>()
    );
    let c = &mono.checks;
    out += &format!(
        "monolithic: joint plant {} states, spec {} states, supervisor {} states\n  controllable {} nonblocking {} safe {} admitted {} refused {}\n",
        mono.joint.automaton.num_states(),
        mono.spec_states,
        mono.supervisor.num_states(),
        c.controllable.controllable,
        c.nonblocking.nonblocking,
        c.safety.safe,
        c.admitted,
        mono.refused.len()
    );
    for m in &mods.modules {
        out += &format!(
            "module {}: plant {} states, supervisor {} states, controllable {} nonblocking {}\n",
            m.supervisor.name,
            m.plant_states,
            m.supervisor.num_states(),
            m.controllable.controllable,
            m.nonblocking.nonblocking
        );
    }
    let c = &ml.checks;
    out += &format!(
        "modular closed loop: {} states, nonconflicting {} controllable {} safe {} admitted {}\n",
        c.states, c.nonblocking.nonblocking, c.controllable.controllable, c.safety.safe, c.admitted
    );
    // The implicit verification (no product) against the explicit loop.
    let n = model.len();
    let run_phase = (0..ml.closed_loop.automaton.num_states() as u32)
        .filter(|&x| {
            ml.closed_loop.tuple(x)[..n]
                .iter()
                .enumerate()
                .all(|(k, &s)| model.plants[k].state(s) != PlantState::Unplaced)
        })
        .count() as u64;
    let imp = sctc::formation::implicit::verify_modular(model, &mods).unwrap();
    assert_eq!(imp.states, run_phase);
    assert_eq!(imp.admitted, c.admitted as u64);
    assert_eq!(imp.nonconflicting, c.nonblocking.nonblocking);
    assert_eq!(imp.safe, c.safety.safe);
    out += &format!(
        "implicit (no product): {} run-phase states, admitted {}, controllable {} nonconflicting {} safe {}\n",
        imp.states, imp.admitted, imp.controllable, imp.nonconflicting, imp.safe
    );
    out += &format!(
        "L(modular) {} L(monolithic), Lm(modular) {} Lm(monolithic)\n",
        rel.generated.symbol(),
        rel.marked.symbol()
    );
    out
}

#[test]
fn both_supervisors_of_a_small_pair_are_checked() {
    let model = small_pair(Moves::OneAtATime, Occupancy::SourceAndTarget);
    let text = claims(&model, &monolithic(&model).unwrap());
    insta::assert_snapshot!(text);
    assert!(!text.contains("false"), "{text}");
}

#[test]
fn both_supervisors_of_the_v_example_admit_every_safe_placement() {
    let (formation, certs) = v_formation();
    let model = FormationModel::new(formation, &certs).unwrap();
    let mono = monolithic(&model).unwrap();
    let text = claims(&model, &mono);
    insta::assert_snapshot!(text);
    assert!(text.contains("admitted 88116 refused 0"), "{text}");
    assert!(!text.contains("false"), "{text}");
    // The same supervisor drives the three followers in continuous time:
    // A and B start on the far side of the leader's line from their
    // places, C behind them, so moves have to be sequenced around the
    // conflicts.
    let sc = TeamScenario {
        name: "v".into(),
        supervisor: "S_mono".into(),
        starts: vec![[14.0, 6.0], [14.0, -6.0], [15.0, 1.0]],
        duration: 60.0,
        script: vec![],
        until_formation: false,
    };
    let r = simulate_team(
        &model,
        &certs,
        &mono.supervisor,
        &rule(&model, &mono.supervisor),
        &sc,
    )
    .unwrap();
    let text = run_text(&r);
    insta::assert_snapshot!("v_run", text);
    assert!(r.problems.is_empty(), "{text}");
    assert!(r.followers.iter().all(|f| f.final_region.i == 1), "{text}");
    assert!(r.closest_pair.unwrap().distance >= 1.0, "{text}");
}

#[test]
fn the_monolithic_supervisor_equals_libfaudes_supcon() {
    let model = small_pair(Moves::OneAtATime, Occupancy::SourceAndTarget);
    let all = [0, 1];
    let joint = model.joint_plant(&all);
    let h = model.spec(&all, &joint);
    let ours = sctc::des::supcon(&joint.automaton, &h).unwrap().supervisor;
    let dir = crate::oracle::scratch("formation_faudes");
    let (g, s, r) = (dir.join("g.gen"), dir.join("h.gen"), dir.join("sup.gen"));
    std::fs::write(&g, sctc::faudes::write_gen(&joint.automaton)).unwrap();
    std::fs::write(&s, sctc::faudes::write_gen(&h)).unwrap();
    let answer = crate::oracle::run(&[
        "supcon",
        &crate::oracle::arg(&g),
        &crate::oracle::arg(&s),
        &crate::oracle::arg(&r),
    ]);
    assert_eq!(answer["states"], ours.num_states(), "{answer}");
    assert_eq!(answer["transitions"], ours.num_transitions(), "{answer}");
    let theirs = crate::oracle::read_gen(&r);
    let rel = sctc::des::compare(&ours, &theirs);
    assert_eq!(rel.generated, sctc::des::Relation::Equal);
    assert_eq!(rel.marked, sctc::des::Relation::Equal);
}

#[test]
fn an_unsafe_start_is_refused_naming_the_pair() {
    let (formation, certs) = v_formation();
    let model = FormationModel::new(formation, &certs).unwrap();
    let p = &model.formation.followers[0].design.partition;
    let (a, b, _) = model.conflicts[0].pairs[0];
    let inner = centre(p, Region { i: 1, j: 1 });
    // Regions that conflict although the points are far apart.
    let err = model
        .check_placement(&[centre(p, a), centre(p, b), inner])
        .unwrap_err();
    insta::assert_snapshot!(err.to_string());
    // Next to the leader: A's R[4,11] holds it; the start there is the
    // region's centre, metres from the leader.
    let err = model
        .check_placement(&[centre(p, Region { i: 4, j: 11 }), inner, inner])
        .unwrap_err();
    insta::assert_snapshot!(err.to_string());
    assert!(err.to_string().contains("the start is"), "{err}");
    // Two starts closer than d_min, whatever their regions: named by the
    // points' distance.
    // A at (1, −9) is (−14, 1) in the leader's frame, B at (1, 10.5) is
    // (−14, 0.5).
    let (a_start, b_start) = ([1.0, -9.0], [1.0, 10.5]);
    let err = model
        .check_placement(&[a_start, b_start, [0.0, 3.0]])
        .unwrap_err();
    assert!(
        err.to_string().contains("A and B start 0.500 m apart"),
        "{err}"
    );
    assert!(model.check_placement(&[inner, inner, inner]).is_ok());
}

#[test]
fn a_design_whose_ring_one_regions_conflict_is_rejected() {
    let d = HybridDesign::paper();
    let c = certify(&d);
    let f = |name: &str, y: f64| Follower {
        name: name.into(),
        offset: [-15.0, y],
        design: d.clone(),
    };
    let formation = Formation {
        followers: vec![f("A", 5.0), f("B", -5.0)],
        d_min: 1.0,
        moves: Moves::OneAtATime,
        occupancy: Occupancy::SourceAndTarget,
    };
    let err = FormationModel::new(formation, &[c.clone(), c])
        .err()
        .unwrap();
    insta::assert_snapshot!(err.to_string());
}

#[test]
fn placements_that_cannot_reach_the_formation_are_refused_with_the_reason() {
    // Without C_r^- nobody outside ring 1 can ever get there; the
    // supervisor keeps the ring-1 placements instead of becoming empty.
    let mut d = auto_design(6.0, 2, 6);
    d.controllers.remove(&Label::RMinus);
    let c = certify(&d);
    let f = |name: &str, x: f64, y: f64| Follower {
        name: name.into(),
        offset: [x, y],
        design: d.clone(),
    };
    let formation = Formation {
        followers: vec![f("A", -8.0, 4.0), f("B", -8.0, -4.0)],
        d_min: 1.0,
        moves: Moves::OneAtATime,
        occupancy: Occupancy::SourceAndTarget,
    };
    let model = FormationModel::new(formation, &[c.clone(), c]).unwrap();
    let mono = monolithic(&model).unwrap();
    assert!(mono.supervisor.num_states() > 0);
    assert!(mono.checks.admitted > 0);
    assert!(!mono.refused.is_empty());
    for r in &mono.refused {
        assert!(r.placement.iter().any(|x| x.i > 1), "{r:?}");
        assert_eq!(
            r.reason,
            "no safe sequence of moves reaches the formation from here"
        );
    }
    let (safe, _) = model.count_safe_placements();
    assert_eq!(mono.checks.admitted + mono.refused.len(), safe as usize);
}

#[test]
fn a_transit_must_occupy_its_source_region() {
    // With concurrent moves, a supervisor built on the paper's detection
    // state (a transit occupies only its target) lets a follower into the
    // source region of another's move still under way; judged by the sound
    // rule (source and target) its closed loop is unsafe, with a shortest
    // witness. The supervisor built on the sound rule is safe.
    let naive = small_pair(Moves::Concurrent, Occupancy::TargetOnly);
    let sound = small_pair(Moves::Concurrent, Occupancy::SourceAndTarget);
    let sup = monolithic(&naive).unwrap();
    let all = [0, 1];
    let comps = sound.joint_components(&all);
    let mut refs: Vec<&sctc::des::Automaton> = comps.iter().collect();
    refs.push(&sup.supervisor);
    let cl = sctc::des::multi::parallel_n(&refs, "naive closed loop");
    let verdict = sctc::formation::synth::safety(&sound, &all, &cl);
    assert!(!verdict.safe);
    insta::assert_snapshot!(format!(
        "{}\n{}",
        verdict.counterexample.as_ref().unwrap(),
        verdict.state.unwrap()
    ));
    let good = monolithic(&sound).unwrap();
    assert!(good.checks.safety.safe);
    assert!(good.checks.controllable.controllable && good.checks.nonblocking.nonblocking);
}

/// The move rule on the explicit closed loop of `sup`.
fn rule(model: &FormationModel, sup: &sctc::des::Automaton) -> TeamPolicy {
    TeamPolicy::of(&ExplicitLoop::new(model, sup).unwrap()).unwrap()
}

/// A compact text of a team run: events, problems and the summary.
fn run_text(r: &sctc::hybrid::Run) -> String {
    let mut out = String::new();
    for e in &r.events {
        out += &format!("{:9.4} {}.{}\n", e.t, r.followers[e.follower].name, e.event);
    }
    for p in &r.problems {
        out += &format!("problem at {:.4}: {:?} {}\n", p.t, p.kind, p.message);
    }
    for f in &r.followers {
        out += &format!(
            "{}: ring 1 at {:?}, final distance {:.4}, final region {}, min leader distance {:.4}\n",
            f.name,
            f.reached_ring1_at.map(|t| (t * 1e4).round() / 1e4),
            f.final_distance,
            f.final_region,
            f.min_leader_distance.unwrap_or(f64::NAN)
        );
    }
    let p = r.closest_pair.expect("a pair");
    out += &format!(
        "min pair distance {:.4} ({} {}) at {:.4}, end {:.4}, {} samples\n",
        p.distance,
        r.followers[p.followers[0]].name,
        r.followers[p.followers[1]].name,
        p.t,
        r.end_time,
        r.followers.iter().map(|f| f.samples.len()).sum::<usize>()
    );
    out
}

#[test]
fn a_small_pair_reaches_its_formation_in_continuous_time() {
    let model = small_pair(Moves::OneAtATime, Occupancy::SourceAndTarget);
    let d = auto_design(6.0, 2, 6);
    let c = certify(&d);
    let mono = monolithic(&model).unwrap();
    let sc = TeamScenario {
        name: "pair".into(),
        supervisor: "S_mono".into(),
        starts: vec![[-4.0, 1.0], [-4.0, -1.0]],
        duration: 60.0,
        script: vec![],
        until_formation: false,
    };
    let r = simulate_team(
        &model,
        &[c.clone(), c],
        &mono.supervisor,
        &rule(&model, &mono.supervisor),
        &sc,
    )
    .unwrap();
    let text = run_text(&r);
    println!("{text}");
    assert!(r.problems.is_empty(), "{text}");
    assert!(r.followers.iter().all(|f| f.final_region.i == 1), "{text}");
    assert!(r.closest_pair.unwrap().distance >= 1.0, "{text}");
    insta::assert_snapshot!(text);
    // The picture: one trajectory and one name by its start per follower,
    // both partitions drawn (2 ring circles and 6 rays each).
    let fig = sctc::emit::team_plot::team_figure(&model, &r, 600.0);
    let svg = &fig.svg;
    assert_eq!(svg.matches("<polyline").count(), 2);
    assert_eq!(svg.matches("class=\"ring\"").count(), 4);
    assert_eq!(svg.matches("class=\"ray\"").count(), 12);
    for name in ["A", "B", "p_A", "p_B", "leader"] {
        assert!(fig.labels.iter().any(|l| l.text == name), "{name}");
    }
    assert_eq!(*svg, sctc::emit::team_plot::team_svg(&model, &r, 600.0));
    // The files: one row per sample of each follower, in time order.
    let csv = sctc::emit::sim::trajectory_csv(&r);
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let samples: usize = r.followers.iter().map(|f| f.samples.len()).sum();
    assert_eq!(rows.len(), samples);
    let times: Vec<f64> = rows.iter().map(|r| r[0].parse().unwrap()).collect();
    assert!(times.windows(2).all(|w| w[0] <= w[1]));
    for (k, f) in r.followers.iter().enumerate() {
        let own = rows.iter().filter(|row| row[1] == f.name).count();
        assert_eq!(own, r.followers[k].samples.len());
    }
    insta::assert_snapshot!(
        "pair_files",
        format!(
            "{}\n{}\n{}",
            csv.lines().take(5).collect::<Vec<_>>().join("\n"),
            sctc::emit::sim::RunSummary::of(&r).to_json(),
            sctc::emit::team::separation_json(&model)
        )
    );
}

#[test]
fn in_continuous_time_the_target_only_supervisor_lets_followers_into_conflicting_regions() {
    // The discrete witness above, replayed: both moves are commanded at
    // once; A enters R[1,6] while B is still physically in R[2,2], a
    // conflicting pair the naive supervisor did not see. The sound
    // supervisor refuses the second command, and its run has no conflict.
    let d = auto_design(6.0, 2, 6);
    let c = certify(&d);
    let certs = [c.clone(), c];
    let script = vec![(1, Label::RMinus), (0, Label::ThetaMinus)];
    let sc = TeamScenario {
        name: "transit".into(),
        supervisor: "S_mono".into(),
        starts: vec![[2.0, 0.5], [-0.5, 4.0]],
        duration: 20.0,
        script,
        until_formation: false,
    };
    let naive = small_pair(Moves::Concurrent, Occupancy::TargetOnly);
    let sup = monolithic(&naive).unwrap().supervisor;
    let r = simulate_team(&naive, &certs, &sup, &rule(&naive, &sup), &sc).unwrap();
    let text = run_text(&r);
    assert!(
        r.problems
            .iter()
            .any(|p| p.kind == sctc::hybrid::ProblemKind::RegionConflict),
        "{text}"
    );
    insta::assert_snapshot!("naive", text);
    let sound = small_pair(Moves::Concurrent, Occupancy::SourceAndTarget);
    let sup = monolithic(&sound).unwrap().supervisor;
    let r = simulate_team(&sound, &certs, &sup, &rule(&sound, &sup), &sc).unwrap();
    let text = run_text(&r);
    assert!(r.problems.is_empty(), "{text}");
    insta::assert_snapshot!("sound", text);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]

    /// Random footprints (any centres, inner radius 0 or not, sectors up to
    /// the whole circle, angles past 2π): the exact distance is never above
    /// the sampled one and never further below it than the sampling gaps.
    #[test]
    fn exact_distances_agree_with_sampling_on_random_footprints(
        c in proptest::array::uniform4(-8.0f64..8.0),
        r in proptest::array::uniform4(0.0f64..4.0),
        a in proptest::array::uniform2(0.0f64..std::f64::consts::TAU),
        w in proptest::array::uniform2(0.05f64..std::f64::consts::TAU),
        hollow in proptest::array::uniform2(proptest::bool::ANY),
    ) {
        let fp = |k: usize| Footprint {
            centre: [c[2 * k], c[2 * k + 1]],
            r_lo: if hollow[k] { r[2 * k] } else { 0.0 },
            r_hi: if hollow[k] { r[2 * k] } else { 0.0 } + 0.2 + r[2 * k + 1],
            a: a[k],
            b: a[k] + w[k],
        };
        let (f, g) = (fp(0), fp(1));
        let n = 30;
        let (sf, sg) = (samples(&f, n), samples(&g, n));
        let mut sampled = f64::INFINITY;
        for x in &sf {
            for y in &sg {
                sampled = sampled.min((x[0] - y[0]).hypot(x[1] - y[1]));
            }
        }
        let exact = f.distance(&g);
        proptest::prop_assert!((exact - g.distance(&f)).abs() < 1e-12);
        proptest::prop_assert!(exact <= sampled + 1e-9, "exact {} sampled {}", exact, sampled);
        proptest::prop_assert!(
            sampled - exact <= sample_gap(&f, n) + sample_gap(&g, n) + 1e-9,
            "exact {} sampled {}", exact, sampled
        );
    }
}

#[test]
fn without_the_avoidance_module_both_verifications_find_the_conflict() {
    // Drop S_AB: the followers' own modules do not keep them apart, and the
    // implicit verification must say so, as the explicit one does.
    let model = small_pair(Moves::OneAtATime, Occupancy::SourceAndTarget);
    let mut mods = modules(&model).unwrap();
    mods.modules.retain(|m| m.members.len() == 1);
    let ml = modular_product(&model, &mods).unwrap();
    assert!(!ml.checks.safety.safe);
    let imp = sctc::formation::implicit::verify_modular(&model, &mods).unwrap();
    assert!(!imp.safe);
    assert_eq!(imp.admitted, ml.checks.admitted as u64);
    assert!(imp.witness.is_some());
}

#[test]
fn the_modular_closed_loop_agrees_with_libfaudes() {
    // libFAUDES composes G_A, G_B, Seq and the three modules pairwise and
    // decides nonblocking; sctc's one-pass composition must have the same
    // size and verdict, with and without the avoidance module.
    let model = small_pair(Moves::OneAtATime, Occupancy::SourceAndTarget);
    let full = modules(&model).unwrap();
    let mut partial = modules(&model).unwrap();
    partial.modules.retain(|m| m.members.len() == 1);
    for (tag, mods) in [("full", &full), ("no_pair", &partial)] {
        let ml = modular_product(&model, mods).unwrap();
        let dir = crate::oracle::scratch(&format!("formation_modular_{tag}"));
        let mut comps = model.joint_components(&[0, 1]);
        comps.extend(mods.modules.iter().map(|m| m.supervisor.clone()));
        let mut cmds = Vec::new();
        let mut acc = dir.join("c0.gen");
        for (k, c) in comps.iter().enumerate() {
            let p = dir.join(format!("c{k}.gen"));
            std::fs::write(&p, sctc::faudes::write_gen(c)).unwrap();
            if k > 0 {
                let out = dir.join(format!("p{k}.gen"));
                cmds.push(vec![
                    "parallel".to_string(),
                    crate::oracle::arg(&acc),
                    crate::oracle::arg(&p),
                    crate::oracle::arg(&out),
                ]);
                acc = out;
            }
        }
        cmds.push(vec!["nonblocking".to_string(), crate::oracle::arg(&acc)]);
        let answers = crate::oracle::batch(&dir, &cmds);
        let last = answers[answers.len() - 2].clone().unwrap();
        assert_eq!(last["states"], ml.checks.states, "{tag}: {last}");
        assert_eq!(last["transitions"], ml.checks.transitions, "{tag}: {last}");
        let nb = answers.last().unwrap().clone().unwrap();
        assert_eq!(nb, ml.checks.nonblocking.nonblocking, "{tag}");
    }
}

#[test]
fn followers_with_different_partitions_are_checked_the_same_way() {
    // A on 2 × 6 of radius 6, B on 3 × 8 of radius 7.5: the conflict table,
    // the joint numbering and both supervisors handle unequal plants.
    let da = auto_design(6.0, 2, 6);
    let db = auto_design(7.5, 3, 8);
    let (ca, cb) = (certify(&da), certify(&db));
    let formation = Formation {
        followers: vec![
            Follower {
                name: "A".into(),
                offset: [-8.0, 4.0],
                design: da,
            },
            Follower {
                name: "B".into(),
                offset: [-8.0, -5.0],
                design: db,
            },
        ],
        d_min: 1.0,
        moves: Moves::OneAtATime,
        occupancy: Occupancy::SourceAndTarget,
    };
    let model = FormationModel::new(formation, &[ca, cb]).unwrap();
    // The table agrees with the exact distance in both orders.
    let (pa, pb) = (
        &model.formation.followers[0].design.partition,
        &model.formation.followers[1].design.partition,
    );
    for a in pa.regions() {
        for b in pb.regions() {
            let d = Footprint::of(pa, a, [-8.0, 4.0]).distance(&Footprint::of(pb, b, [-8.0, -5.0]));
            assert_eq!(model.conflict(0, a, 1, b), d < 1.0 + 1e-9);
            assert_eq!(model.conflict(1, b, 0, a), d < 1.0 + 1e-9);
        }
    }
    let text = claims(&model, &monolithic(&model).unwrap());
    assert!(!text.contains("false"), "{text}");
    insta::assert_snapshot!(text);
}
