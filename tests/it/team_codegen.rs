//! Tests of the generated team controller (`lower::team`, `emit::rust::team`) for the
//! small formation tests/it/formations/pair.sct: the generated file is
//! checked in under tests/it/team_generated/ (a test fails when it is
//! stale; `SCTC_BLESS=1` rewrites it) and serves as its snapshot, it is
//! compiled with rustc under `#![no_std]` (one invocation for every module),
//! and, compiled into this binary, its `Team` drives both followers through
//! the simulator's own integrator to the same joint run as
//! `formation::simulate_team`: the same commands and observations, at the
//! same times and positions to 1e-9.

use std::path::PathBuf;
use std::process::Command;

use sctc::diagnostics::SourceFile;
use sctc::driver;
use sctc::hybrid::simulate::{SegmentEnd, integrate_segment};
use sctc::hybrid::{Label, Region};

use crate::common::centre;

// The checked-in generated file (it carries `rustfmt::skip`), of which
// this binary uses a part.
#[allow(dead_code)]
#[path = "team_generated/pair.rs"]
mod team_pair;

use team_pair::{Team, follower_a, follower_b};

const PAIR: &str = include_str!("formations/pair.sct");

fn model() -> sctc::model::Model {
    driver::elaborate(&SourceFile::new("pair.sct", PAIR.to_string())).unwrap()
}

fn generate(model: &sctc::model::Model) -> String {
    crate::common::team_controller_rs(&model.formations[0], "tests/it/formations/pair.sct", "test")
}

fn checked_in() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/it/team_generated/pair.rs")
}

#[test]
fn the_checked_in_team_controller_is_up_to_date_and_deterministic() {
    let m = model();
    let code = generate(&m);
    assert_eq!(code, generate(&m), "two generations differ");
    if std::env::var_os("SCTC_BLESS").is_some() {
        std::fs::write(checked_in(), &code).unwrap();
    }
    let on_disk = std::fs::read_to_string(checked_in()).unwrap_or_default();
    assert!(
        on_disk == code,
        "tests/it/team_generated/pair.rs is stale; rerun with SCTC_BLESS=1 and review the diff"
    );
    // One module per follower and one avoidance supervisor for the pair.
    assert_eq!(team_pair::NUM_MODULES, 3);
    assert!(code.contains("pub mod follower_a") && code.contains("pub mod avoid_a_b"));
}

#[test]
fn the_team_controller_compiles_under_no_std() {
    let dir = std::env::temp_dir().join(format!("sctc-team-codegen-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("team_controller.rs"), generate(&model())).unwrap();
    let lib = dir.join("lib.rs");
    std::fs::write(
        &lib,
        "#![no_std]\n#[path = \"team_controller.rs\"]\npub mod team_controller;\n",
    )
    .unwrap();
    let out = Command::new("rustc")
        .args(["--edition", "2024", "--crate-type", "lib", "-D", "warnings"])
        .arg("--out-dir")
        .arg(&dir)
        .arg(&lib)
        .output()
        .expect("rustc runs");
    assert!(
        out.status.success(),
        "the team controller does not compile under no_std:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    crate::codegen::clippy_and_rustfmt_clean(&dir.join("team_controller.rs"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The generated Detector of follower k: (ring, sector, region index).
fn locate(k: usize, y: [f64; 2]) -> (usize, usize, usize) {
    match k {
        0 => follower_a::locate(y[0], y[1]).map(|r| (r.i as usize, r.j as usize, r.index())),
        _ => follower_b::locate(y[0], y[1]).map(|r| (r.i as usize, r.j as usize, r.index())),
    }
    .expect("inside the horizon")
}

/// The generated Actuator of follower k.
fn velocity(k: usize, (i, j): (usize, usize), label: u8, q: [f64; 2]) -> [f64; 2] {
    match k {
        0 => follower_a::velocity(
            follower_a::Region {
                i: i as _,
                j: j as _,
            },
            follower_a::Label::ALL[label as usize],
            q[0],
            q[1],
        ),
        _ => follower_b::velocity(
            follower_b::Region {
                i: i as _,
                j: j as _,
            },
            follower_b::Label::ALL[label as usize],
            q[0],
            q[1],
        ),
    }
    .expect("a certified controller")
}

/// A generated run: events with times, final positions, final regions.
type TeamRun = (Vec<(f64, String)>, Vec<[f64; 2]>, Vec<(usize, usize)>);

/// The generated `Team`'s joint run from `starts`, scheduled as
/// `formation::simulate_team` schedules the simulator's: every follower to
/// its own next crossing, the earliest is the next event. Returns the
/// events with their times, the final positions and regions.
fn fly_team(
    spec: &sctc::model::formation::FormationSpec,
    starts: &[[f64; 2]],
    duration: f64,
) -> TeamRun {
    let fs = &spec.model.formation.followers;
    let n = fs.len();
    let mut team = Team::new();
    let mut events: Vec<(f64, String)> = Vec::new();
    let mut y: Vec<[f64; 2]> = starts.to_vec();
    let mut at: Vec<(usize, usize)> = Vec::new();
    for k in 0..n {
        let (i, j, idx) = locate(k, y[k]);
        team.place(k, idx).unwrap();
        events.push((0.0, format!("{}.P[{i},{j}]", fs[k].name)));
        at.push((i, j));
    }
    let mut deadline: Vec<Option<f64>> = vec![None; n];
    let mut t = 0.0;
    loop {
        let commanded = team.decide();
        for k in 0..n {
            if commanded[k] {
                let l = Label::ALL[team.label(k) as usize];
                events.push((t, format!("{}.{}", fs[k].name, l.event_name())));
                let r = Region {
                    i: at[k].0,
                    j: at[k].1,
                };
                let cert = spec.certs[k].get(r, l).unwrap();
                deadline[k] = cert.exit_time_bound.map(|b| t + b * (1.0 + 1e-6) + 1e-9);
            }
            assert!(
                team.label(k) != 0 || team.may_hold(k),
                "no C0 for holding follower {k}"
            );
        }
        if t >= duration {
            break;
        }
        let fly = |k: usize, y0: [f64; 2], until: f64| {
            let g = fs[k].design.partition.region(at[k].0, at[k].1);
            let label = team.label(k);
            let exit = Label::ALL[label as usize].exit_edge();
            let (mut tk, mut yk) = (t, y0);
            let end = integrate_segment(
                &g,
                &|q| velocity(k, at[k], label, q),
                &mut tk,
                &mut yk,
                until,
                deadline[k],
                exit,
                |_, _, _| {},
            );
            (tk, yk, end)
        };
        let tentative: Vec<_> = (0..n).map(|k| fly(k, y[k], duration)).collect();
        let first = (0..n)
            .filter(|&k| !matches!(tentative[k].2, SegmentEnd::Horizon))
            .min_by(|&a, &b| tentative[a].0.total_cmp(&tentative[b].0));
        let t_next = first.map_or(duration, |k| tentative[k].0);
        let mut crossing = None;
        for k in 0..n {
            if Some(k) == first || first.is_none() {
                y[k] = tentative[k].1;
                if Some(k) == first {
                    crossing = Some((k, tentative[k].2));
                }
                continue;
            }
            let (_, yk, end) = fly(k, y[k], t_next);
            y[k] = yk;
            if !matches!(end, SegmentEnd::Horizon) && crossing.is_none() {
                crossing = Some((k, end));
            }
        }
        t = t_next;
        let Some((k, end)) = crossing else { continue };
        assert!(
            matches!(end, SegmentEnd::Crossed(_)),
            "follower {k}: {end:?}"
        );
        // As in codegen.rs: a crossing exactly on a circle belongs to the
        // outer ring, so the Detector is asked a nanosecond further along.
        let v = velocity(k, at[k], team.label(k), y[k]);
        let (mut i, mut j, mut idx) = locate(k, y[k]);
        if (i, j) == at[k] {
            (i, j, idx) = locate(k, [y[k][0] + 1e-9 * v[0], y[k][1] + 1e-9 * v[1]]);
        }
        at[k] = (i, j);
        team.observe(k, idx).unwrap();
        deadline[k] = None;
        events.push((t, format!("{}.O[{i},{j}]", fs[k].name)));
    }
    (events, y, at)
}

/// Asserts that the generated team's run equals the simulator's: the same
/// events in the same order, times within 1e-9 s, the same final regions
/// and final positions within 1e-9 m. Returns the worst time difference.
fn assert_same_team_run(generated: &TeamRun, reference: &sctc::hybrid::Run) -> f64 {
    let (events, y, at) = generated;
    let names: Vec<&str> = events.iter().map(|e| e.1.as_str()).collect();
    let expected: Vec<String> = reference
        .events
        .iter()
        .map(|e| format!("{}.{}", reference.followers[e.follower].name, e.event))
        .collect();
    assert_eq!(
        names, expected,
        "the command and observation sequences differ"
    );
    let worst_time = events
        .iter()
        .zip(&reference.events)
        .map(|(a, b)| (a.0 - b.t).abs())
        .fold(0.0, f64::max);
    assert!(worst_time < 1e-9, "event times differ by {worst_time:e} s");
    for (k, f) in reference.followers.iter().enumerate() {
        let d = (y[k][0].hypot(y[k][1]) - f.final_distance).abs();
        assert!(d < 1e-9, "{}: final distance differs by {d:e} m", f.name);
        assert_eq!(at[k], (f.final_region.i, f.final_region.j), "{}", f.name);
    }
    worst_time
}

/// The ad-hoc team run from `starts` under `supervisor`, through the
/// driver's one path (the simulator with the move rule of that supervisor).
fn team_run(
    model: &sctc::model::Model,
    supervisor: &str,
    starts: &[[f64; 2]],
    duration: f64,
) -> Result<sctc::hybrid::Run, sctc::diagnostics::Diagnostic> {
    let sc = sctc::model::ScenarioSpec {
        name: "adhoc".into(),
        supervisor: supervisor.into(),
        duration,
        formation: Some(model.formations[0].name.clone()),
        starts: starts.to_vec(),
        leader: None,
        line: 0,
        span: None,
    };
    driver::simulate::run_scenario(model, &sc, &mut |_| {})
}

#[test]
fn the_generated_team_flies_the_joint_run_like_the_simulator() {
    let model = model();
    let spec = &model.formations[0];
    let sc = &model.scenarios[0];
    let reference = driver::simulate::run_scenario(&model, sc, &mut |_| {}).unwrap();
    assert!(reference.problems.is_empty(), "{:?}", reference.problems);
    let generated = fly_team(spec, &sc.starts, sc.duration);
    assert_same_team_run(&generated, &reference);
    // The rule on S_mono's closed loop is the rule on the modules' (the
    // closed loops are the same, `check L(S_mod || G_V) == ...`): the run
    // under S_mod is the run under S_mono.
    let r = team_run(&model, "S_mod", &sc.starts, sc.duration).unwrap();
    assert_eq!(r.events, reference.events);
    // The run commands both followers and ends in the formation.
    assert!(reference.followers.iter().all(|f| f.final_region.i == 1));
    for f in ["A.", "B."] {
        assert!(
            generated
                .0
                .iter()
                .any(|e| e.1.starts_with(f) && e.1.contains("_")),
            "{f} is never commanded"
        );
    }
}

#[test]
fn the_generated_team_flies_like_the_simulator_from_every_admitted_placement() {
    // Both followers start at the polar centre of every placement the
    // modules admit; every run must succeed, be clean, reach the formation,
    // and agree with the generated controller's.
    let model = model();
    let spec = &model.formations[0];
    let p = &spec.model.formation.followers[0].design.partition;
    let lp = spec.modular_loop().unwrap();
    use sctc::formation::JointLoop as _;
    let admitted = lp.admitted();
    assert_eq!(admitted.len(), 131);
    let mut worst = 0.0f64;
    for (placement, _) in &admitted {
        let starts: Vec<[f64; 2]> = placement.iter().map(|&r| centre(p, r)).collect();
        let reference = team_run(&model, "S_mono", &starts, 60.0)
            .unwrap_or_else(|d| panic!("{placement:?}: {}", d.render()));
        assert!(
            reference.problems.is_empty(),
            "{placement:?}: {:?}",
            reference.problems
        );
        assert!(reference.followers.iter().all(|f| f.final_region.i == 1));
        worst = worst.max(assert_same_team_run(
            &fly_team(spec, &starts, 60.0),
            &reference,
        ));
    }
    eprintln!(
        "{} joint runs agree and reach the formation; worst event time difference {worst:e} s",
        admitted.len()
    );
}

#[test]
fn the_generated_team_reaches_the_formation_from_every_placement_its_modules_admit() {
    // The discrete closed loop as the generated controller sees it: every
    // pair of regions is offered to `Team::place`; from each placement the
    // modules admit, decide, and let each commanded follower's transit end
    // in the region its plant says, until the team is in formation. The
    // rule's longest run bounds the events; the placements admitted are the
    // library's.
    let model = model();
    let spec = &model.formations[0];
    let policy = spec.modular_policy().unwrap();
    let regions = spec.model.formation.followers[0]
        .design
        .partition
        .regions()
        .count();
    let mut admitted = 0;
    for a in 0..regions {
        for b in 0..regions {
            let mut team = Team::new();
            if team.place(0, a).is_err() || team.place(1, b).is_err() {
                continue;
            }
            admitted += 1;
            let mut events = 0u32;
            while !team.in_formation() {
                let commanded = team.decide();
                let k = (0..2).find(|&k| commanded[k]).unwrap_or_else(|| {
                    panic!(
                        "placement {a} {b}: the generated rule stalls in {:?}",
                        team.locals
                    )
                });
                // The transit's only way out is its observation.
                let to = transit_target(k, team.local(k));
                team.observe(k, to).unwrap();
                events += 2;
                assert!(
                    events <= policy.longest,
                    "placement {a} {b}: over {} events",
                    policy.longest
                );
            }
        }
    }
    use sctc::formation::JointLoop as _;
    assert_eq!(admitted, spec.modular_loop().unwrap().admitted().len());
}

/// The region index a follower's transit ends in: the one observation its
/// plant state has (asked of the generated plant).
fn transit_target(k: usize, state: u32) -> usize {
    let regions = follower_a::REGIONS;
    let out: Vec<usize> = (0..regions)
        .filter(|&r| team_pair::plant_successor(k, state, (5 + r) as u16).is_some())
        .collect();
    assert_eq!(out.len(), 1, "a transit has one way out");
    out[0]
}
