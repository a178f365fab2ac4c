//! report.json: a certificate per (region, label) with units in its keys,
//! loose bounds named, a `units` block for the other numbers, and every
//! automaton's transitions.

/// specs/formation.sct's report.json, checked once for the tests here.
fn report() -> &'static serde_json::Value {
    static REPORT: std::sync::OnceLock<serde_json::Value> = std::sync::OnceLock::new();
    REPORT.get_or_init(|| {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/formation.sct");
        let file = sctc::diagnostics::SourceFile::new(
            path.display().to_string(),
            std::fs::read_to_string(&path).unwrap(),
        );
        serde_json::from_str(&sctc::driver::check(&file).unwrap().to_json()).unwrap()
    })
}

#[test]
fn one_certificate_per_region_and_label() {
    let r = report();
    let certs = r["design"]["certificates"].as_array().unwrap();
    // 48 regions: C0 and C_theta± everywhere, C_r^- outside ring 1, C_r^+ inside ring 4.
    assert_eq!(certs.len(), 48 * 3 + 36 * 2);
    for c in certs {
        assert_eq!(c["feasible"], true);
        assert_eq!(c["sampled_check"]["agreed"], true, "{c}");
        assert_eq!(c["vertex_velocities_m_per_s"].as_array().unwrap().len(), 4);
        assert!(c["max_speed_m_per_s"].as_f64().unwrap() <= 1.5);
    }
    let cr = certs
        .iter()
        .find(|c| c["region"] == "R[2,1]" && c["label"] == "Cr_minus")
        .unwrap();
    assert_eq!(cr["min_exit_speed_m_per_s"].as_f64().unwrap(), 0.5);
    let seen = cr["sampled_check"]["worst_exit_speed_m_per_s"]
        .as_f64()
        .unwrap();
    assert!((seen - 0.707).abs() < 0.01, "{seen}");
    let loose = cr["loose_bounds"][0].as_str().unwrap();
    assert!(
        loose.contains("0.500 is a safe lower bound") && loose.contains("0.707"),
        "{loose}"
    );
}

#[test]
fn units_are_named_and_transitions_listed() {
    let r = report();
    assert_eq!(r["units"]["design.radii"], "m");
    assert_eq!(r["units"]["scenarios[].duration"], "s");
    let g = r["automata"]
        .as_array()
        .unwrap()
        .iter()
        .find(|a| a["name"] == "G")
        .unwrap();
    let rows = g["transition_table"].as_array().unwrap();
    assert_eq!(rows.len(), g["transitions"].as_u64().unwrap() as usize);
    assert!(
        rows.iter().any(|t| t["source"] == "d[1,1]"
            && t["event"] == "O[1,1]"
            && t["controllable"] == false)
    );
}

/// One fact, one shape: a counterexample in `report.json` and in the `.gen`
/// commands' `--format json` is the same object, events by name, the
/// uncontrollable event of a controllability failure given separately, and
/// the state reached; a language witness and a blocking string likewise.
#[test]
fn counterexamples_have_one_json_shape_in_report_json_and_the_gen_commands() {
    let d = crate::oracle::scratch("report_json_cex");
    let spec = d.join("fail.sct");
    std::fs::write(
        &spec,
        format!(
            "{}check nonblocking(H);\ncheck L(G) <= L(H);\n",
            crate::common::FAIL_SCT
        ),
    )
    .unwrap();
    let (code, _, err) = crate::common::sctc(&["build", "fail.sct", "-o", "out"], &d);
    assert_eq!(code, 1, "{err}");
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("out/report.json")).unwrap()).unwrap();
    let cex: Vec<&serde_json::Value> = report["checks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| &c["counterexample"])
        .collect();
    assert_eq!(
        cex,
        [
            &serde_json::json!({"string": ["a"], "uncontrollable_event": "u", "state": "(1, 1)"}),
            &serde_json::json!({"string": ["a"], "state": "1"}),
            &serde_json::json!({"string": ["a", "u"]}),
        ]
    );
    let json = |args: &[&str]| -> serde_json::Value {
        let (_, out, err) = crate::common::sctc(args, &d);
        serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out} {err}"))
    };
    let c = json(&["controllable", "out/G.gen", "out/H.gen", "--format", "json"]);
    assert_eq!(&c["counterexample"], cex[0]);
    assert_eq!(c["offenders"][0]["event"], "u");
    let n = json(&["nonblocking", "out/H.gen", "--format", "json"]);
    assert_eq!(&n["counterexample"], cex[1]);
    let l = json(&["langeq", "out/G.gen", "out/H.gen", "--format", "json"]);
    assert_eq!(l["generated"]["relation"], "superset");
    assert_eq!(&l["generated"]["witness"], cex[2]);
}

/// Every check kind with a witness, failing, as the text report renders its
/// structured counterexample and as report.json gives it.
#[test]
fn failing_checks_render_their_counterexamples() {
    let file = sctc::diagnostics::SourceFile::new(
        "failing.sct",
        "controllable a, b; uncontrollable u;\n\
         plant G { initial 0; marked 0; 0 -a-> 1; 1 -u-> 0; 0 -b-> 2; }\n\
         spec H { alphabet u; initial 0; marked 0; 0 -a-> 1; }\n\
         check controllable(H, G);\n\
         check nonblocking(G);\n\
         check L(G) <= L(H);\n\
         check Lm(H) == Lm(G);\n\
         check empty(G);\n\
         check nonconflicting(G, H);\n"
            .to_string(),
    );
    let report = sctc::driver::check(&file).unwrap();
    let json: serde_json::Value = serde_json::from_str(&report.to_json()).unwrap();
    let cex: Vec<String> = json["checks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| format!("{}: {}", c["name"], c["counterexample"]))
        .collect();
    insta::assert_snapshot!(format!("{}\n{}", report.to_text(), cex.join("\n")));
}
