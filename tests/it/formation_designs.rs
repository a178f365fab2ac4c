//! Followers with their own design in `.sct` (docs/formation.md, "A
//! follower's own design"): `follower B = (x, y) { partition = P2; bound
//! |u| < 1.2; controller C0 = auto(speed = 0.8); }`. The conflict geometry,
//! safe placements, supervisors and (for a follower's own controllers) the
//! certificates computed through the `.sct` path are compared with the
//! library computed directly on the same designs (the case of
//! `followers::followers_with_different_partitions_are_checked_the_same_way`),
//! and each mistake in a follower's design gives one error.

use crate::common::{check_lines, holds, rejected};
use sctc::diagnostics::SourceFile;
use sctc::driver;
use sctc::formation::*;
use sctc::hybrid::*;

/// A pair of followers' conflicts: (first, second, [(region, region, distance)]).
type PairTable = (usize, usize, Vec<(String, String, f64)>);

const DESIGNS: &str = include_str!("formations/designs.sct");

/// The head of designs.sct (design and formation) with `B`'s block replaced.
fn with_b(block: &str, rest: &str) -> String {
    let head: String = DESIGNS
        .lines()
        .take_while(|l| !l.starts_with("plant G_V"))
        .map(|l| {
            if l.trim_start().starts_with("follower B") {
                format!("    follower B = (-8, -5) {block}\n")
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    format!("{head}{rest}")
}

/// The file's controllers as the library's designs: every label `auto`
/// with speed 1 and margin 0.05 (designs.sct's declaration).
fn auto_design(r_max: f64, rings: usize, sectors: usize, bound: f64) -> HybridDesign {
    HybridDesign {
        partition: Partition::uniform(r_max, rings, sectors).unwrap(),
        bound: VelocityBound::Disk { radius: bound },
        controllers: Label::ALL
            .iter()
            .map(|&l| {
                (
                    l,
                    ControllerDesign::Auto {
                        speed: 1.0,
                        margin: 0.05,
                    },
                )
            })
            .collect(),
    }
}

#[test]
fn each_follower_uses_its_own_design_and_the_library_agrees() {
    let file = SourceFile::new("designs.sct", DESIGNS.to_string());
    let model = driver::elaborate(&file).unwrap();
    let spec = &model.formations[0];
    let fs = &spec.model.formation.followers;
    // A has the file's design, B its own partition and bound.
    assert_eq!(fs[0].design.partition.radii(), [0.0, 3.0, 6.0]);
    assert_eq!(fs[0].design.partition.sectors(), 6);
    assert_eq!(fs[0].design.bound.describe(), "|u| < 1.5");
    assert_eq!(fs[1].design.partition.radii(), [0.0, 2.5, 5.0, 7.5]);
    assert_eq!(fs[1].design.partition.sectors(), 8);
    assert_eq!(fs[1].design.bound.describe(), "|u| < 1.2");
    assert_eq!(spec.certs.len(), 2);

    // The library, on the same partitions, computed directly.
    let (da, db) = (auto_design(6.0, 2, 6, 1.5), auto_design(7.5, 3, 8, 1.2));
    let (ca, cb) = (certify(&da), certify(&db));
    // The same certificates (region, label, feasible) for each follower.
    let table = |t: &CertificateTable| -> Vec<(String, String, bool)> {
        t.certificates
            .iter()
            .map(|c| {
                (
                    c.region.to_string(),
                    c.label.event_name().to_string(),
                    c.feasible,
                )
            })
            .collect()
    };
    assert_eq!(table(&spec.certs[0]), table(&ca));
    assert_eq!(table(&spec.certs[1]), table(&cb));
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
    let lib = FormationModel::new(formation, &[ca, cb]).unwrap();
    let pairs = |m: &FormationModel| -> Vec<PairTable> {
        m.conflicts
            .iter()
            .map(|c| {
                let ps = c
                    .pairs
                    .iter()
                    .map(|(a, b, d)| (a.to_string(), b.to_string(), *d))
                    .collect();
                (c.first, c.second, ps)
            })
            .collect()
    };
    assert_eq!(pairs(&spec.model), pairs(&lib));
    // The numbers of the library test on these partitions.
    assert_eq!(spec.model.conflicts[0].pairs.len(), 26);
    assert_eq!(spec.model.count_safe_placements(), (262, 288));
    assert_eq!(lib.count_safe_placements(), (262, 288));
    assert_eq!(spec.model.leader_forbidden, lib.leader_forbidden);
    assert_eq!(spec.model.leader_regions, lib.leader_regions);
    // The same joint plant, and the same monolithic supervisor.
    let all = [0, 1];
    let (j, jl) = (spec.model.joint_plant(&all), lib.joint_plant(&all));
    assert_eq!(j.automaton.num_states(), jl.automaton.num_states());
    assert_eq!(
        j.automaton.num_transitions(),
        jl.automaton.num_transitions()
    );
    let mono = synth::monolithic(&spec.model).unwrap();
    let mono_lib = synth::monolithic(&lib).unwrap();
    assert_eq!(
        mono.supervisor.num_states(),
        mono_lib.supervisor.num_states()
    );
    assert_eq!(mono.supervisor.num_states(), 1647);

    // report.json's formations entry has each follower's design.
    let entry = sctc::emit::team::formation_entry(&spec.name, &spec.model);
    let json = serde_json::to_value(&entry).unwrap();
    insta::assert_snapshot!(serde_json::to_string_pretty(&json["designs"]).unwrap());
}

#[test]
fn every_claim_of_the_two_design_formation_is_computed_and_holds() {
    let report = driver::check(&SourceFile::new("designs.sct", DESIGNS.to_string())).unwrap();
    let lines = check_lines(&report);
    assert!(report.checks.iter().all(|c| c.passed), "{lines:#?}");
    insta::assert_snapshot!(lines.join("\n"));
}

#[test]
fn the_team_run_starts_each_follower_in_its_own_horizon() {
    let model = driver::elaborate(&SourceFile::new("designs.sct", DESIGNS.to_string())).unwrap();
    let sc = &model.scenarios[0];
    assert!(sc.formation.is_some());
    let run = driver::simulate::run_scenario(&model, sc, &mut |_| {}).unwrap();
    assert!(run.problems.is_empty(), "{:?}", run.problems);
    // B starts at 7 m, outside A's 6 m horizon but inside its own 7.5 m.
    let text = with_b(
        "{ partition = P2; bound |u| < 1.2; }",
        "plant G_V = derive(V);\nspec H_V = safe(V);\nsupervisor S = supcon(G_V, H_V);\n\
         simulate w { supervisor = S; start A = (5, 1); start B = (7.4, 0); duration = 1; }\n",
    );
    holds(&text);
    let text = with_b(
        "{ bound |u| < 1.2; }",
        "plant G_V = derive(V);\nspec H_V = safe(V);\nsupervisor S = supcon(G_V, H_V);\n\
         simulate w { supervisor = S; start A = (5, 1); start B = (7.4, 0); duration = 1; }\n",
    );
    let e = rejected(&text);
    assert_eq!(e.len(), 1, "{e:#?}");
    assert!(
        e[0].contains("B: the start (7.4, 0) is 7.4 m from the desired position, outside the control horizon of radius 6"),
        "{}",
        e[0]
    );
}

#[test]
fn an_unknown_partition_is_one_error() {
    let e = rejected(&with_b(
        "{ partition = P3; }",
        "plant G_V = derive(V);\nspec H_V = safe(V);\nsupervisor S = supcon(G_V, H_V);\n",
    ));
    assert_eq!(e.len(), 1, "{e:#?}");
    insta::assert_snapshot!(e.join("\n"));
}

#[test]
fn an_infeasible_bound_of_one_follower_is_one_error_at_the_vertex() {
    // C0's v1 has speed 1.3: inside the file's bound 1.5, not inside B's 1.2.
    let text = with_b("{ partition = P2; bound |u| < 1.2; }", "").replace(
        "controller C0, Cr_plus",
        "controller C0 = {\n    v0 = 1 @ pi/2 + theta_j - 0.1*(theta_j1 - theta_j);\n    v1 = 1.3 @ pi/2 + theta_j1 + 0.1*(theta_j1 - theta_j);\n    v2 = 1 @ 3*pi/2 + theta_j1 + 0.1*(theta_j1 - theta_j);\n    v3 = 1 @ 3*pi/2 + theta_j - 0.1*(theta_j1 - theta_j);\n}\ncontroller Cr_plus",
    );
    let text = format!(
        "{text}plant G_V = derive(V);\nspec H_V = safe(V);\nsupervisor S = supcon(G_V, H_V);\ncheck safe(S, V);\n"
    );
    let e = rejected(&text);
    assert_eq!(e.len(), 1, "{e:#?}");
    assert!(e[0].contains("u(v1)"), "{}", e[0]);
    assert!(e[0].contains("in follower `B`'s design"), "{}", e[0]);
    insta::assert_snapshot!(e.join("\n"));
    // Without B's own bound the same controllers are certified.
    let ok = text.replace("bound |u| < 1.2; ", "");
    holds(&ok);
}

#[test]
fn two_followers_sharing_a_failing_design_get_one_error() {
    // v1's speed grows with the outer radius: 1.2 at 6 m (P), 1.5 at 7.5 m
    // (P2), which is not strictly inside |u| < 1.5.
    let text = DESIGNS
        .lines()
        .take_while(|l| !l.starts_with("formation V"))
        .collect::<Vec<_>>()
        .join("\n")
        .replace(
            "controller C0, Cr_plus",
            "controller C0 = {\n    v0 = 1 @ pi/2 + theta_j - 0.1*(theta_j1 - theta_j);\n    v1 = (r_i1 / 5) @ pi/2 + theta_j1 + 0.1*(theta_j1 - theta_j);\n    v2 = 1 @ 3*pi/2 + theta_j1 + 0.1*(theta_j1 - theta_j);\n    v3 = 1 @ 3*pi/2 + theta_j - 0.1*(theta_j1 - theta_j);\n}\ncontroller Cr_plus",
        );
    let text = format!(
        "{text}\nformation V {{\n    separation = 1;\n    follower A = (-8, 4) {{ partition = P2; }}\n    follower B = (-8, -5) {{ partition = P2; }}\n}}\nplant G_V = derive(V);\n"
    );
    let e = rejected(&text);
    assert_eq!(e.len(), 1, "{e:#?}");
    assert!(e[0].contains("u(v1)"), "{}", e[0]);
    assert!(e[0].contains("in follower `A`'s design"), "{}", e[0]);
    // On the file's partition alone the design is certified.
    let ok = text.replace(" { partition = P2; }", ";");
    holds(&ok);
}

#[test]
fn other_mistakes_in_a_followers_design() {
    let rest = "plant G_V = derive(V);\n";
    // Two bounds in one block.
    let e = rejected(&with_b("{ bound |u| < 1.2; bound |u| < 1.0; }", rest));
    assert_eq!(e.len(), 1, "{e:#?}");
    assert!(e[0].contains("two velocity bounds"), "{}", e[0]);
    // A name that is not a partition.
    let e = rejected(&with_b("{ partition = A; }", rest));
    assert_eq!(e.len(), 1, "{e:#?}");
    assert!(e[0].contains("undeclared partition `A`"), "{}", e[0]);
    // derive takes the file's partition, not a follower's.
    let e = rejected(&with_b("{ partition = P2; }", "plant G = derive(P2);\n"));
    assert_eq!(e.len(), 1, "{e:#?}");
    insta::assert_snapshot!("derive_of_a_followers_partition", e.join("\n"));
    // A bad bound value.
    let e = rejected(&with_b("{ bound |u| < -1; }", rest));
    assert_eq!(e.len(), 1, "{e:#?}");
    assert!(e[0].contains("must be positive"), "{}", e[0]);
    // The file's partition named explicitly is the file's design.
    let text = with_b("{ partition = P; }", rest);
    holds(&text);
}

const OWN: &str = include_str!("formations/own_controllers.sct");

/// The speeds |u(v_k)| of `label`'s feasible certificates (auto puts every
/// vertex value at its speed under a disk bound).
fn speeds(t: &CertificateTable, label: Label) -> Vec<f64> {
    t.certificates
        .iter()
        .filter(|c| c.label == label && c.feasible)
        .flat_map(|c| c.vertex_values.map(|[x, y]| (x * x + y * y).sqrt()))
        .collect()
}

#[test]
fn a_followers_own_controllers_are_certified_with_its_speed() {
    let file = SourceFile::new("own_controllers.sct", OWN.to_string());
    let model = driver::elaborate(&file).unwrap();
    let spec = &model.formations[0];
    // The library, on the file's partition and bound, with each follower's
    // radial controllers at its own speed and the others at the file's.
    let with_radial = |speed: f64| {
        let mut d = auto_design(6.0, 2, 6, 1.5);
        for l in [Label::RPlus, Label::RMinus] {
            d.controllers.insert(
                l,
                ControllerDesign::Auto {
                    speed,
                    margin: 0.05,
                },
            );
        }
        d
    };
    let fs = &spec.model.formation.followers;
    for (k, speed) in [(0, 0.8), (1, 1.2)] {
        let lib = with_radial(speed);
        assert_eq!(
            format!("{:?}", fs[k].design.controllers),
            format!("{:?}", lib.controllers)
        );
        assert_eq!(spec.certs[k], certify(&lib));
        for label in [Label::RPlus, Label::RMinus] {
            let s = speeds(&spec.certs[k], label);
            assert!(!s.is_empty());
            assert!(s.iter().all(|v| (v - speed).abs() < 1e-9), "{s:?}");
        }
        // Labels not redeclared are the file's (speed 1).
        let s = speeds(&spec.certs[k], Label::C0);
        assert!(!s.is_empty() && s.iter().all(|v| (v - 1.0).abs() < 1e-9));
    }
    // Same partition and bound, different controllers: certified apart.
    assert_ne!(spec.certs[0], spec.certs[1]);
    let report = driver::check(&file).unwrap();
    assert_eq!(report.checks.len(), 3);
    assert!(report.checks.iter().all(|c| c.passed));
}

#[test]
fn followers_writing_the_same_controllers_share_them() {
    // A third follower repeats A's block: the same design and certificates.
    let text = OWN.replace(
        "    follower B",
        "    follower C = (-16, 0) { controller Cr_plus, Cr_minus = auto(speed = 0.8, margin = 0.05); }\n    follower B",
    );
    let text: String = text
        .lines()
        .take_while(|l| !l.starts_with("plant"))
        .map(|l| format!("{l}\n"))
        .collect();
    let model = driver::elaborate(&SourceFile::new("t.sct", text)).unwrap();
    let spec = &model.formations[0];
    let fs = &spec.model.formation.followers;
    assert_eq!(fs[0].name, "A");
    assert_eq!(fs[1].name, "C");
    assert_eq!(
        format!("{:?}", fs[0].design.controllers),
        format!("{:?}", fs[1].design.controllers)
    );
    assert_eq!(spec.certs[0], spec.certs[1]);
    assert_ne!(spec.certs[1], spec.certs[2]);
}

#[test]
fn an_infeasible_vertex_value_in_a_followers_controller_is_one_error_in_its_block() {
    // B's own C0 has v1 at speed 1.6, outside the file's bound |u| < 1.5.
    let block = "{\n        controller C0 = {\n            v0 = 1 @ pi/2 + theta_j - 0.1*(theta_j1 - theta_j);\n            v1 = 1.6 @ pi/2 + theta_j1 + 0.1*(theta_j1 - theta_j);\n            v2 = 1 @ 3*pi/2 + theta_j1 + 0.1*(theta_j1 - theta_j);\n            v3 = 1 @ 3*pi/2 + theta_j - 0.1*(theta_j1 - theta_j);\n        }\n    }";
    let text = OWN.replace(
        "{ controller Cr_plus, Cr_minus = auto(speed = 1.2, margin = 0.05); }",
        block,
    );
    assert!(text.contains("v1 = 1.6"));
    let e = rejected(&text);
    assert_eq!(e.len(), 1, "{e:#?}");
    assert!(e[0].contains("u(v1)"), "{}", e[0]);
    assert!(e[0].contains("in follower `B`'s design"), "{}", e[0]);
    insta::assert_snapshot!(e.join("\n"));
    // At 1.4 the same controller is certified.
    let ok = text.replace("v1 = 1.6", "v1 = 1.4");
    holds(&ok);
}

#[test]
fn other_mistakes_in_a_followers_controllers() {
    let own = "{ controller Cr_plus, Cr_minus = auto(speed = 1.2, margin = 0.05); }";
    let with = |block: &str| OWN.replace(own, block);
    // One label twice in one block.
    let e = rejected(&with(
        "{ controller Cr_plus = auto(speed = 1.2); controller Cr_plus = auto(speed = 1.1); }",
    ));
    assert_eq!(e.len(), 1, "{e:#?}");
    assert!(e[0].contains("declared twice in follower `B`"), "{}", e[0]);
    // Not a label.
    let e = rejected(&with("{ controller Cx = auto(speed = 1.2); }"));
    assert_eq!(e.len(), 1, "{e:#?}");
    assert!(e[0].contains("`Cx` is not a controller label"), "{}", e[0]);
    // A bad auto speed.
    let e = rejected(&with("{ controller C0 = auto(speed = -1); }"));
    assert_eq!(e.len(), 1, "{e:#?}");
    assert!(e[0].contains("positive speed"), "{}", e[0]);
    // Redeclaring a label the file declares is not an error.
    let text = with("{ controller C0 = auto(speed = 1.1, margin = 0.05); }");
    holds(&text);
}
