//! `sctc simulate` and `sctc build` on a formation (the small pair of
//! tests/it/formations/pair.sct; specs/formation3.sct takes ~10 s in a
//! release build and is measured in docs/formation.md).

use crate::common::sctc;
use std::path::PathBuf;

fn scratch(name: &str) -> PathBuf {
    let d = crate::common::scratch(&format!("formation-cli-{name}"));
    std::fs::copy(
        concat!(env!("CARGO_MANIFEST_DIR"), "/tests/it/formations/pair.sct"),
        d.join("pair.sct"),
    )
    .unwrap();
    d
}

#[test]
fn simulate_writes_the_team_files_for_a_declared_scenario_and_an_adhoc_start() {
    let d = scratch("sim");
    let (code, out, err) = sctc(&["simulate", "pair.sct"], &d);
    assert_eq!(code, 0, "{out}{err}");
    let dir = d.join("out/pair/sim/v");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        // `.sctc/` is the folder's manifest and lock, not an output.
        .filter(|n| n != ".sctc")
        .collect();
    names.sort();
    // A team run has a single follower's files: the same names, the same
    // schema.
    assert_eq!(
        names,
        [
            "distance.png",
            "distance.svg",
            "events.csv",
            "summary.json",
            "trajectory.csv",
            "trajectory.png",
            "trajectory.svg",
            "velocity.png",
            "velocity.svg"
        ]
    );
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    assert!(csv.starts_with("t,follower,x,y,X,Y,vx,vy,ring,sector,label\n"));
    // Both followers' samples, in time order; X, Y is x, y moved by the
    // follower's offset (A at (−8, 4), B at (−8, −4)).
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let t: Vec<f64> = rows.iter().map(|r| r[0].parse().unwrap()).collect();
    assert!(t.windows(2).all(|w| w[0] <= w[1]));
    for r in &rows {
        let n = |k: usize| r[k].parse::<f64>().unwrap();
        let dy = if r[1] == "A" { 4.0 } else { -4.0 };
        assert!((n(4) - (n(2) - 8.0)).abs() < 1e-9 && (n(5) - (n(3) + dy)).abs() < 1e-9);
    }
    assert!(rows.iter().any(|r| r[1] == "A") && rows.iter().any(|r| r[1] == "B"));
    let log = std::fs::read_to_string(dir.join("events.csv")).unwrap();
    assert!(log.starts_with("t,follower,event,region,command,plant_state\n"));
    assert!(log.contains(",A,\"P[") && log.contains(",B,\"O["), "{log}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["clean"], true);
    assert!(summary["closest_pair"]["distance"].as_f64().unwrap() >= 1.0);
    assert!(summary["reached_formation_at"].as_f64().is_some());
    for f in summary["followers"].as_array().unwrap() {
        assert!(f["reached_ring1_at"].as_f64().is_some(), "{f}");
    }
    // The same run from the command line, each start in its own frame.
    let (code, out, err) = sctc(
        &[
            "simulate",
            "pair.sct",
            "--start",
            "A=5,1",
            "--start",
            "B=5,-1",
            "--duration",
            "30",
            "-o",
            "adhoc",
        ],
        &d,
    );
    assert_eq!(code, 0, "{out}{err}");
    let a = std::fs::read_to_string(d.join("adhoc/trajectory.csv")).unwrap();
    assert_eq!(
        a, csv,
        "the ad-hoc run with the scenario's starts is the scenario's run"
    );
}

#[test]
fn an_unsafe_or_incomplete_start_is_refused_and_nothing_is_written() {
    let d = scratch("bad");
    let (code, _, err) = sctc(
        &[
            "simulate", "pair.sct", "--start", "A=0.5,-5", "--start", "B=0.5,5",
        ],
        &d,
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("unsafe start: A in R[2,5] and B in R[2,2] may come within"),
        "{err}"
    );
    // A start missing: the follower without one is named.
    let (code, _, err) = sctc(&["simulate", "pair.sct", "--start", "A=1,1"], &d);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("B of formation `V` (A, B) has no start"),
        "{err}"
    );
    let (code, _, err) = sctc(&["simulate", "pair.sct", "--start", "Z=1,1"], &d);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("Z is not a follower of any formation"),
        "{err}"
    );
    let (code, _, err) = sctc(
        &[
            "simulate", "pair.sct", "--start", "A=5,1", "--start", "B=5,-1", "--leader", "3,0",
        ],
        &d,
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("the leader is the origin"), "{err}");
    assert!(!d.join("out").exists());
}

/// A team run's `--name` is a folder name, checked as a single run's is:
/// `../x` used to put the run beside `sim/` instead of in it.
#[test]
fn a_team_run_name_that_leaves_its_folder_is_refused_and_nothing_is_written() {
    let d = scratch("name");
    for bad in ["../escaped", "a/b", ""] {
        let (code, _, err) = sctc(
            &[
                "simulate", "pair.sct", "--start", "A=4,1", "--start", "B=4,-1", "--name", bad,
            ],
            &d,
        );
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(
            err.contains("may only use letters, digits, `_` and `-`"),
            "{bad}: {err}"
        );
    }
    assert!(!d.join("out").exists());
}

#[test]
fn build_writes_the_modules_the_team_plot_and_the_conflicts() {
    let d = scratch("build");
    let (code, out, err) = sctc(&["build", "pair.sct", "-o", "b"], &d);
    assert_eq!(code, 0, "{out}{err}");
    for f in [
        "S_mono.gen",
        "S_mod.gen",
        "S_mod_A.gen",
        "S_mod_B.gen",
        "S_mod_AB.gen",
        "v_trajectory.svg",
        "v_velocity.svg",
        "v_distance.svg",
        "V_team_controller.rs",
    ] {
        assert!(d.join("b").join(f).exists(), "{f}");
    }
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("b/report.json")).unwrap()).unwrap();
    let f = &report["formations"][0];
    assert_eq!(f["name"], "V");
    assert_eq!(f["d_min"], 1.0);
    let c = &f["conflicts"][0];
    assert_eq!(
        (c["first"].as_str(), c["second"].as_str()),
        (Some("A"), Some("B"))
    );
    // The pairs are the library's, computed here on the file's geometry.
    let p = sctc::hybrid::Partition::uniform(6.0, 2, 6).unwrap();
    let pairs = sctc::formation::conflicting_pairs(&p, [-8.0, 4.0], &p, [-8.0, -4.0], 1.0);
    assert!(!pairs.is_empty());
    assert_eq!(c["count"].as_u64().unwrap() as usize, pairs.len());
    let listed: Vec<(String, String)> = c["pairs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| (x[0].as_str().unwrap().into(), x[1].as_str().unwrap().into()))
        .collect();
    let expected: Vec<(String, String)> = pairs
        .iter()
        .map(|(a, b, _)| (a.to_string(), b.to_string()))
        .collect();
    assert_eq!(listed, expected);
    let checks = report["checks"].as_array().unwrap();
    let passed = |name: &str| {
        checks
            .iter()
            .find(|c| c["name"] == name)
            .unwrap_or_else(|| panic!("no check {name}"))["passed"]
            == true
    };
    assert!(passed("simulate v"));
    assert!(passed("team controller of V reaches the formation"));
    // The team run is in the report as a single run is.
    let sims = report["simulations"].as_array().unwrap();
    assert_eq!(sims.len(), 1);
    assert_eq!(sims[0]["scenario"], "v");
    assert_eq!(sims[0]["followers"].as_array().unwrap().len(), 2);
    let html = std::fs::read_to_string(d.join("b/report.html")).unwrap();
    assert!(html.contains("<a href=\"#simulations\">Simulations</a>"));
}

/// A formation of one follower has no pair: nothing reports one (the run
/// used to print "closest pair A and A at inf m" and write that pair).
#[test]
fn a_single_follower_run_reports_no_pair() {
    let d = scratch("one");
    let one: String = std::fs::read_to_string(d.join("pair.sct"))
        .unwrap()
        .lines()
        .filter(|l| !l.contains("follower B") && !l.contains("start B"))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(d.join("one.sct"), one).unwrap();
    let (code, out, err) = sctc(&["simulate", "one.sct"], &d);
    assert_eq!(code, 0, "{out}{err}");
    assert!(!out.contains("closest pair"), "{out}");
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("out/pair/sim/v/summary.json")).unwrap())
            .unwrap();
    assert!(
        summary["closest_pair"].is_null(),
        "{}",
        summary["closest_pair"]
    );
    let svg = std::fs::read_to_string(d.join("out/pair/sim/v/trajectory.svg")).unwrap();
    assert!(
        svg.contains("no pair") && !svg.contains("inf m"),
        "the plot's title"
    );
}
