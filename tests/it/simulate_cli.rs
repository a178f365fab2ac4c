//! `sctc simulate` on the paper's design (`specs/formation.sct`): the
//! files of each run, their agreement with each other and with the
//! geometry (start in R[4,1], end in ring 1, the leader's region never
//! entered, speeds inside the bound), ad-hoc starts from every outer
//! region, determinism, exit codes, and that bad input writes nothing.

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use crate::common::sctc;

fn spec() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("specs/formation.sct")
        .display()
        .to_string()
}

/// A fresh, empty scratch folder for one test.
fn scratch(name: &str) -> PathBuf {
    crate::common::scratch(&format!("sim-{name}"))
}

/// Runs `sctc simulate formation.sct ARGS -o DIR` in `cwd` and expects exit 0.
fn simulate_into(cwd: &Path, dir: &str, args: &[&str]) -> PathBuf {
    let spec = spec();
    let mut all = vec!["simulate", spec.as_str()];
    all.extend_from_slice(args);
    all.extend_from_slice(&["-o", dir]);
    let (code, out, err) = sctc(&all, cwd);
    assert_eq!(code, 0, "sctc {all:?}\n{out}{err}");
    cwd.join(dir)
}

const FILES: [&str; 9] = [
    "trajectory.csv",
    "events.csv",
    "summary.json",
    "trajectory.svg",
    "velocity.svg",
    "distance.svg",
    "trajectory.png",
    "velocity.png",
    "distance.png",
];

/// One row of `trajectory.csv`.
#[derive(Debug)]
struct Row {
    t: f64,
    x: f64,
    y: f64,
    vx: f64,
    vy: f64,
    ring: usize,
    sector: usize,
}

fn trajectory(dir: &Path) -> Vec<Row> {
    let text = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("t,follower,x,y,X,Y,vx,vy,ring,sector,label")
    );
    let rows: Vec<Row> = lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), 11, "{l}");
            assert_eq!(f[1], "F", "the single follower: {l}");
            let num = |k: usize| f[k].parse::<f64>().unwrap_or_else(|e| panic!("{l}: {e}"));
            // A single follower's frame is the common frame.
            assert_eq!((f[2], f[3]), (f[4], f[5]), "{l}");
            assert!(
                ["C0", "Cr_plus", "Cr_minus", "Ctheta_plus", "Ctheta_minus"].contains(&f[10]),
                "{l}"
            );
            Row {
                t: num(0),
                x: num(2),
                y: num(3),
                vx: num(6),
                vy: num(7),
                ring: f[8].parse().unwrap(),
                sector: f[9].parse().unwrap(),
            }
        })
        .collect();
    assert!(!rows.is_empty());
    assert!(
        rows.windows(2).all(|w| w[0].t <= w[1].t),
        "time runs forward"
    );
    rows
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// The paper's partition: 4 rings of 5 m, 12 sectors of 30°.
const RING: f64 = 5.0;
const SECTOR: f64 = PI / 6.0;

/// Whether (x, y) is strictly inside R[i,j] of the paper's partition, by
/// geometry alone (not by the CSV's region columns).
fn strictly_inside(x: f64, y: f64, i: usize, j: usize) -> bool {
    let r = x.hypot(y);
    let th = y.atan2(x).rem_euclid(2.0 * PI);
    let eps = 1e-9;
    r > (i - 1) as f64 * RING + eps
        && r < i as f64 * RING - eps
        && th > (j - 1) as f64 * SECTOR + eps
        && th < j as f64 * SECTOR - eps
}

/// The checks every clean run of the paper's design must pass.
fn check_run(dir: &Path, start: (usize, usize)) -> (Vec<Row>, serde_json::Value) {
    for f in FILES {
        assert!(dir.join(f).is_file(), "missing {}", dir.join(f).display());
    }
    let rows = trajectory(dir);
    let s = summary(dir);
    assert_eq!(s["clean"], true, "{s}");
    assert_eq!(s["problems"], serde_json::json!([]));
    let (first, last) = (&rows[0], rows.last().unwrap());
    assert_eq!((first.ring, first.sector), start);
    assert!(
        strictly_inside(first.x, first.y, start.0, start.1),
        "{first:?}"
    );
    assert_eq!(first.t, 0.0);
    assert_eq!(last.ring, 1, "{last:?}");
    assert!(last.x.hypot(last.y) < RING, "{last:?}");
    // Speeds inside the bound |u| < 1.5, and the summary's largest speed
    // is the CSV's.
    let speeds: Vec<f64> = rows.iter().map(|r| r.vx.hypot(r.vy)).collect();
    let max = speeds.iter().cloned().fold(0.0, f64::max);
    assert!(speeds.iter().all(|&v| v < 1.5), "max speed {max}");
    let reported = s["followers"][0]["max_speed"].as_f64().unwrap();
    assert!((reported - max).abs() < 1e-9, "{reported} vs {max}");
    // Ring 1 is reached at the crossing: between the last sample before
    // the first ring-1 sample and that sample.
    let k = rows.iter().position(|r| r.ring == 1).unwrap();
    let at = s["followers"][0]["reached_ring1_at"].as_f64().unwrap();
    if k == 0 {
        assert_eq!(at, 0.0);
    } else {
        assert!(
            rows[k - 1].t - 1e-9 <= at && at <= rows[k].t + 1e-9,
            "reached ring 1 at {at}, samples at {} and {}",
            rows[k - 1].t,
            rows[k].t
        );
    }
    let d = s["followers"][0]["final_distance"].as_f64().unwrap();
    assert!((d - last.x.hypot(last.y)).abs() < 1e-9, "{d}");
    // The regions visited are the CSV's regions in order.
    let mut visited: Vec<String> = Vec::new();
    for r in &rows {
        let name = format!("R[{},{}]", r.ring, r.sector);
        if visited.last() != Some(&name) {
            visited.push(name);
        }
    }
    assert_eq!(
        s["followers"][0]["regions_visited"],
        serde_json::json!(visited)
    );
    (rows, s)
}

#[test]
fn fig23_reaches_ring_1_from_r41() {
    let d = scratch("fig23");
    let dir = simulate_into(&d, "o", &["--scenario", "fig23"]);
    let (_, s) = check_run(&dir, (4, 1));
    assert_eq!(s["scenario"], "fig23");
    assert_eq!(s["supervisor"], "S");
    assert_eq!(s["leader"], serde_json::Value::Null);
    // The event log starts with the observation of the start region.
    let log = std::fs::read_to_string(dir.join("events.csv")).unwrap();
    let mut lines = log.lines();
    assert_eq!(
        lines.next(),
        Some("t,follower,event,region,command,plant_state")
    );
    assert!(
        lines
            .next()
            .unwrap()
            .starts_with("0.000000000,F,\"O[4,1]\",\"R[4,1]\",Cr_minus,"),
        "{log}"
    );
    assert!(
        log.lines().any(|l| l.contains("\"O[1,1]\"")),
        "ring 1 is observed: {log}"
    );
}

#[test]
fn fig26_goes_around_the_leader() {
    let d = scratch("fig26");
    let dir = simulate_into(&d, "o", &["--scenario", "fig26"]);
    let (rows, s) = check_run(&dir, (4, 1));
    assert_eq!(s["leader"]["regions"][0][0], "R[3,1]");
    for r in &rows {
        assert_ne!((r.ring, r.sector), (3, 1), "{r:?}");
        assert!(!strictly_inside(r.x, r.y, 3, 1), "{r:?}");
    }
    // The smallest leader distance is taken along the trajectory, between
    // samples too: at most the CSV's smallest (to its rounding), and above
    // it by no more than the sagitta of a step (≤ 0.375 m long).
    let l = s["leader"]["position"].as_array().unwrap();
    let (lx, ly) = (l[0].as_f64().unwrap(), l[1].as_f64().unwrap());
    let min = rows
        .iter()
        .map(|r| (r.x - lx).hypot(r.y - ly))
        .fold(f64::INFINITY, f64::min);
    let reported = s["followers"][0]["min_leader_distance"].as_f64().unwrap();
    assert!(
        reported <= min + 1e-9 && reported > min - 0.01,
        "{reported} vs {min}"
    );
    // Sec. 6.2: the leader's warning makes the follower turn anticlockwise.
    let log = std::fs::read_to_string(dir.join("events.csv")).unwrap();
    assert!(
        log.contains("\n0.000000000,F,Ob,\"R[4,1]\",Ctheta_plus,"),
        "{log}"
    );
}

#[test]
fn all_scenarios_go_to_the_default_folders() {
    let d = scratch("default");
    let spec = spec();
    let (code, out, err) = sctc(&["simulate", &spec], &d);
    assert_eq!(code, 0, "{out}{err}");
    for sc in ["fig23", "fig26"] {
        let dir = d.join("out/formation/sim").join(sc);
        check_run(&dir, (4, 1));
        assert!(
            out.contains(&format!("for {sc} to out/formation/sim/{sc}")),
            "{out}"
        );
    }
    // The table has a row per run.
    let lines: Vec<&str> = out.lines().collect();
    assert!(lines[0].starts_with("scenario") && lines[0].contains("max speed"));
    assert!(
        lines[1].starts_with("fig23") && lines[2].starts_with("fig26"),
        "{out}"
    );
    // No temporary folders are left behind.
    let left: Vec<_> = std::fs::read_dir(d.join("out/formation/sim"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(left.len(), 2, "{left:?}");
    // With -o and several runs, one sub-folder per run.
    let (code, _, err) = sctc(&["simulate", &spec, "-o", "both"], &d);
    assert_eq!(code, 0, "{err}");
    check_run(&d.join("both/fig23"), (4, 1));
    check_run(&d.join("both/fig26"), (4, 1));
}

#[test]
fn ad_hoc_runs_from_every_outer_region_centre_reach_ring_1() {
    let d = scratch("adhoc");
    for i in 2..=4 {
        for j in 1..=12 {
            let r = (i as f64 - 0.5) * RING;
            let th = (j as f64 - 0.5) * SECTOR;
            let start = format!("{},{}", r * th.cos(), r * th.sin());
            let name = format!("r{i}_{j}");
            let dir = simulate_into(&d, &name, &["--start", &start]);
            let (_, s) = check_run(&dir, (i, j));
            assert_eq!(s["scenario"], "adhoc");
            // The defaults are fig23's supervisor and duration.
            assert_eq!(s["supervisor"], "S");
            assert_eq!(s["duration"], 60.0);
        }
    }
}

#[test]
fn ad_hoc_run_with_a_leader_avoids_it() {
    let d = scratch("adhoc-leader");
    // Leader at the centre of R[2,5], follower straight outside it in R[4,5].
    let th = 4.5 * SECTOR;
    let (l, f) = (7.5, 17.5);
    let leader = format!("{},{}", l * th.cos(), l * th.sin());
    let start = format!("{},{}", f * th.cos(), f * th.sin());
    let dir = simulate_into(
        &d,
        "o",
        &["--start", &start, "--leader", &leader, "--duration", "90"],
    );
    let (rows, s) = check_run(&dir, (4, 5));
    assert_eq!(s["leader"]["regions"][0][0], "R[2,5]");
    assert_eq!(s["duration"], 90.0);
    assert!(rows.iter().all(|r| !strictly_inside(r.x, r.y, 2, 5)));
}

#[test]
fn ad_hoc_run_from_the_scenario_start_is_the_scenario() {
    // fig23 starts at 17 @ 15deg with S for 60 s, the ad-hoc defaults: the
    // trajectory and the event log must be the same bytes.
    let d = scratch("adhoc-polar");
    let a = simulate_into(&d, "a", &["--scenario", "fig23"]);
    let b = simulate_into(&d, "b", &["--start", "17@15deg"]);
    let c = simulate_into(
        &d,
        "c",
        &["--start", &format!("17@{}rad", 15f64.to_radians())],
    );
    for f in ["trajectory.csv", "events.csv"] {
        let fa = std::fs::read(a.join(f)).unwrap();
        assert!(fa == std::fs::read(b.join(f)).unwrap(), "{f} differs");
        assert!(fa == std::fs::read(c.join(f)).unwrap(), "{f} differs");
    }
}

fn read_all(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        // `.sctc` is sctc's bookkeeping (manifest and lock), not an output.
        .filter(|e| e.as_ref().unwrap().file_name() != ".sctc")
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().into_string().unwrap(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect()
}

#[test]
fn two_runs_give_byte_identical_files() {
    let d = scratch("determinism");
    let a = simulate_into(&d, "a", &["--scenario", "fig26"]);
    let b = simulate_into(&d, "b", &["--scenario", "fig26"]);
    let (fa, fb) = (read_all(&a), read_all(&b));
    assert_eq!(fa.keys().collect::<Vec<_>>(), fb.keys().collect::<Vec<_>>());
    assert_eq!(fa.len(), FILES.len());
    for (name, bytes) in &fa {
        assert!(bytes == &fb[name], "{name} differs between two runs");
    }
}

#[test]
fn a_run_with_a_problem_exits_1_and_still_writes_its_files() {
    let d = scratch("problem");
    let spec = spec();
    // H alone knows nothing of the leader: it drives the follower into R[3,1].
    let (code, out, err) = sctc(
        &[
            "simulate",
            &spec,
            "--scenario",
            "fig26",
            "--supervisor",
            "H",
            "-o",
            "o",
        ],
        &d,
    );
    assert_eq!(code, 1, "{out}{err}");
    assert!(out.contains("entered the leader's region R[3,1]"), "{out}");
    let s = summary(&d.join("o"));
    assert_eq!(s["clean"], false);
    assert_eq!(s["problems"][0]["kind"], "Collision");
    assert_eq!(s["problems"][0]["region"], "R[3,1]");
    let (code, json, _) = sctc(
        &[
            "simulate",
            &spec,
            "--scenario",
            "fig26",
            "--supervisor",
            "H",
            "-o",
            "o",
            "--format",
            "json",
        ],
        &d,
    );
    assert_eq!(code, 1);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["clean"], false);
    assert_eq!(v["runs"][0]["summary"]["problems"][0]["kind"], "Collision");
}

#[test]
fn bad_input_exits_2_and_writes_nothing() {
    let spec = spec();
    let cases: &[(&[&str], &str)] = &[
        (&["--scenario", "nope"], "known scenarios: fig23, fig26"),
        (&["--start", "30,0"], "outside the control horizon"),
        (
            &["--start", "0,0"],
            "the start is the desired position itself",
        ),
        (
            &["--start", "1e-9,0"],
            "the start is 1.00e-9 m from the desired position, nearer than 2.00e-5 m",
        ),
        (
            &["--start", "17,1", "--leader", "16,1"],
            "starts in the leader's region R[4,1]",
        ),
        (
            &["--start", "12,0", "--leader", "25,0"],
            "the leader (25, 0) is outside",
        ),
        (
            &["--start", "3,4", "--scenario", "fig23"],
            "cannot be used with",
        ),
        (&["--leader", "3,4"], "--start"),
        (&["--start", "abc"], "expected a point"),
        (&["--start", "1,x"], "unknown name `x`"),
        (&["--start", "1,2,3"], "expected a point"),
        (&["--start", "17@15degrees"], "expected a point"),
        (&["--start", "far@15deg"], "unknown name `far`"),
        (&["--start", "17@15"], "the angle `15` needs its unit"),
        (&["--supervisor", "NOPE"], "supervisors: S_f, S_Ca, S"),
        (
            &["--duration", "0"],
            "the duration must be a positive number",
        ),
        (&["--scenario", "fig23", "--bogus"], "unexpected argument"),
    ];
    for (k, (args, expected)) in cases.iter().enumerate() {
        let d = scratch(&format!("bad{k}"));
        for out in [None, Some("o")] {
            let mut all = vec!["simulate", spec.as_str()];
            all.extend_from_slice(args);
            if let Some(o) = out {
                all.extend_from_slice(&["-o", o]);
            }
            let (code, stdout, err) = sctc(&all, &d);
            assert_eq!(code, 2, "{all:?}\n{stdout}{err}");
            assert!(err.contains(expected), "{all:?}: {err}");
            let written: Vec<_> = std::fs::read_dir(&d).unwrap().collect();
            assert!(written.is_empty(), "{all:?} wrote {written:?}");
        }
    }
    // A file that does not elaborate, and one that does not exist.
    let d = scratch("bad-file");
    let broken = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/it/errors/undeclared_event.sct");
    let (code, _, err) = sctc(&["simulate", broken.to_str().unwrap()], &d);
    assert_eq!(code, 2, "{err}");
    let (code, _, err) = sctc(&["simulate", "no/such.sct", "--format", "json"], &d);
    assert_eq!(code, 2, "{err}");
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0);
}

#[test]
fn summaries_of_the_paper_scenarios() {
    let d = scratch("snap");
    for sc in ["fig23", "fig26"] {
        let dir = simulate_into(&d, sc, &["--scenario", sc]);
        let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
        insta::with_settings!({ description => format!("sctc simulate specs/formation.sct --scenario {sc}"), omit_expression => true }, {
            insta::assert_snapshot!(format!("summary_{sc}"), text);
        });
    }
}

#[test]
fn progress_sees_every_sample_in_time_order() {
    let text = std::fs::read_to_string(spec()).unwrap();
    let file = sctc::diagnostics::SourceFile::new("formation.sct", text);
    let request = sctc::driver::SimulateRequest::default();
    let mut seen: Vec<(usize, usize, String, f64, f64)> = Vec::new();
    let out = sctc::driver::simulate(&file, &request, &mut |p| {
        seen.push((p.run, p.runs, p.scenario.to_string(), p.t, p.duration))
    })
    .unwrap();
    assert_eq!(out.runs.len(), 2);
    let quiet = sctc::driver::simulate(&file, &request, &mut |_| {}).unwrap();
    for (k, run) in out.runs.iter().enumerate() {
        let mine: Vec<_> = seen.iter().filter(|s| s.0 == k).collect();
        assert_eq!(mine.len(), run.run.followers[0].samples.len());
        assert!(mine.iter().all(|s| s.1 == 2 && s.2 == run.name()));
        assert!(mine.windows(2).all(|w| w[0].3 <= w[1].3));
        assert!(mine.iter().all(|s| s.3 <= s.4 && s.4 == run.run.duration));
        // Watching a run does not change it.
        assert_eq!(run.files, quiet.runs[k].files);
    }
    // Runs are reported in order.
    assert!(seen.windows(2).all(|w| w[0].0 <= w[1].0));
}
