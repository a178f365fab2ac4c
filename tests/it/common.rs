//! Helpers shared by the integration tests: the paper's design, the
//! supervisors S_f and S_Ca of Sec. 6 built with `AutomatonBuilder` from
//! PAPER-NOTES.md's description (the DSL versions come from the language
//! layer), and scenario construction.

use sctc::des::{Automaton, AutomatonBuilder};
use sctc::hybrid::plant::OB;
use sctc::hybrid::*;
use std::path::Path;
use std::process::Command;

/// The `sctc` binary under test, as a `Command` to add arguments,
/// environment or pipes to: every test that runs sctc starts it here.
pub fn sctc_command() -> Command {
    let mut c = Command::new(sctc_path());
    // No test reads or writes the user's run cache; the cache's own tests
    // (tests/it/run_cache.rs) give theirs a folder of their own.
    c.env("SCTC_NO_CACHE", "1");
    c
}

/// The path of the `sctc` binary under test (for a shell line, e.g. under
/// `ulimit`).
pub fn sctc_path() -> &'static str {
    env!("CARGO_BIN_EXE_sctc")
}

/// Runs the `sctc` binary with `args` in `cwd`: the one runner of the
/// integration tests.
pub fn run_sctc(args: &[&str], cwd: &Path) -> std::process::Output {
    sctc_command()
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run sctc")
}

/// A fresh, empty scratch folder for one test, `sctc-{name}-{pid}` in the
/// system's temporary folder (whatever an earlier run left is removed).
pub fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("sctc-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create a scratch folder");
    d
}

/// [`run_sctc`] as (exit code, stdout, stderr); a signal's death is exit
/// code -1.
pub fn sctc(args: &[&str], cwd: &Path) -> (i32, String, String) {
    let out = run_sctc(args, cwd);
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The paper's Sec. 8 design and its certificates.
pub fn paper() -> (HybridDesign, CertificateTable) {
    let d = HybridDesign::paper();
    let c = certify(&d);
    (d, c)
}

/// S_f: wait for an observation; in ring 1 hold (C0), elsewhere move
/// inwards (C_r^-). Every other controllable event is in its alphabet and
/// never enabled, so it is disabled in the composition (events a supervisor
/// does not mention are not restricted by it). With `modular`, S_f leaves
/// C_theta^+ to S_Ca (it is not in S_f's alphabet) and an Ob in the outer
/// state hands over by going back to waiting (the modified S_f "does
/// nothing").
pub fn s_f(p: &Partition, modular: bool) -> Automaton {
    let mut b = AutomatonBuilder::new("S_f");
    let c0 = b.add_event("C0", true);
    let down = b.add_event("Cr_minus", true);
    b.add_event("Cr_plus", true);
    b.add_event("Ctheta_minus", true);
    if !modular {
        b.add_event("Ctheta_plus", true);
    }
    let wait = b.state("wait");
    let fin = b.state("final");
    let outer = b.state("outer");
    for r in p.regions() {
        let o = b.add_event(&r.observation_name(), false);
        b.add_transition(wait, o, if r.i == 1 { fin } else { outer });
    }
    b.add_transition(fin, c0, fin);
    b.add_transition(outer, down, wait);
    if modular {
        let ob = b.add_event(OB, false);
        b.add_transition(outer, ob, wait);
    }
    b.set_initial(wait);
    for x in [wait, fin, outer] {
        b.set_marked(x);
    }
    b.build()
}

/// S_Ca: after Ob, turn anticlockwise once (C_theta^+); C_theta^+ is
/// disabled otherwise.
pub fn s_ca() -> Automaton {
    let mut b = AutomatonBuilder::new("S_Ca");
    let ob = b.add_event(OB, false);
    let turn = b.add_event("Ctheta_plus", true);
    let free = b.state("free");
    let avoid = b.state("avoid");
    b.add_transition(free, ob, avoid);
    b.add_transition(avoid, turn, free);
    b.set_initial(free);
    b.set_marked(free);
    b.set_marked(avoid);
    b.build()
}

/// The polar centre of region `r`.
pub fn centre(p: &Partition, r: Region) -> [f64; 2] {
    let g = p.region(r.i, r.j);
    let (rr, t) = ((g.r_lo + g.r_hi) / 2.0, (g.theta_lo + g.theta_hi) / 2.0);
    [rr * t.cos(), rr * t.sin()]
}

pub fn scenario(name: &str, start: [f64; 2], leader: Option<[f64; 2]>) -> Scenario {
    Scenario {
        name: name.into(),
        supervisor: "S".into(),
        start,
        leader,
        duration: 150.0,
    }
}

/// Specs of `specs/` too large for the debug-build corpus tests (snapshots,
/// fuzzing): formation3.sct's automata have about 10^6 states (its DOT
/// snapshot would be hundreds of MB, and one elaboration takes minutes in a
/// debug build). Its claims are checked on the release binary
/// (docs/formation.md), and the same statements on a small formation in
/// tests/it/formation_lang.rs. formation4.sct and formation5.sct elaborate
/// quickly but their report snapshots would list every conflicting region
/// pair of six and ten pairs of followers (0.4 MB each); tests/it/symbolic.rs
/// checks what they claim.
pub const LARGE_SPECS: &[&str] = &["formation3.sct", "formation4.sct", "formation5.sct"];

/// True for a file of [`LARGE_SPECS`].
pub fn is_large_spec(path: &std::path::Path) -> bool {
    path.file_name()
        .is_some_and(|n| LARGE_SPECS.iter().any(|l| n == *l))
}

/// One line a check of a report, `ok NAME: DETAIL` or `FAIL NAME: DETAIL`
/// (what the snapshots of the formation tests hold).
pub fn check_lines(report: &sctc::driver::CheckReport) -> Vec<String> {
    report
        .checks
        .iter()
        .map(|c| {
            format!(
                "{} {}: {}",
                if c.passed { "ok" } else { "FAIL" },
                c.name,
                c.detail
            )
        })
        .collect()
}

/// The rendered errors of a spec text that `check` must reject.
pub fn rejected(text: &str) -> Vec<String> {
    match sctc::driver::check(&sctc::diagnostics::SourceFile::new(
        "t.sct",
        text.to_string(),
    )) {
        Ok(_) => panic!("should be rejected"),
        Err(ds) => ds.iter().map(|d| d.render()).collect(),
    }
}

/// The report of a spec that must elaborate and whose every check must
/// hold (the test fails with the errors or the failing checks otherwise).
pub fn holds(text: &str) -> sctc::driver::CheckReport {
    let report = match sctc::driver::check(&sctc::diagnostics::SourceFile::new(
        "t.sct",
        text.to_string(),
    )) {
        Ok(r) => r,
        Err(ds) => panic!(
            "should elaborate:\n{}",
            ds.iter().map(|d| d.render()).collect::<String>()
        ),
    };
    assert!(report.all_passed(), "{:#?}", check_lines(&report));
    report
}

/// A spec whose `controllable(H, G)` fails (after `a`, G may do the
/// uncontrollable `u`, which H forbids); tests append further checks.
pub const FAIL_SCT: &str = "controllable a; uncontrollable u;\n\
     plant G { initial 0; marked 0; 0 -a-> 1; 1 -u-> 0; }\n\
     spec H { alphabet u; initial 0; marked 0; 0 -a-> 1; }\n\
     check controllable(H, G);\n";

/// The generated `controller.rs` of `sup` on a design: lowered
/// (`lower::ControllerTables`), then written (`emit::rust::controller_rs`),
/// as `sctc build` does.
pub fn controller_rs(
    d: &sctc::hybrid::HybridDesign,
    c: &sctc::hybrid::CertificateTable,
    sup: &sctc::des::Automaton,
    src: &sctc::emit::rust::GenSource,
) -> Result<String, sctc::lower::CodegenError> {
    sctc::lower::ControllerTables::of(d, c, sup, &src.supervisor_name)
        .and_then(|t| sctc::emit::rust::controller_rs(&t, src))
}

/// The generated team controller of a formation of `model`, as `sctc
/// build` writes it (lowered with the modular move rule, then written).
pub fn team_controller_rs(
    spec: &sctc::model::formation::FormationSpec,
    spec_file: &str,
    version: &str,
) -> String {
    let modules = spec.modules().unwrap();
    let policy = spec.modular_policy().unwrap();
    let t = sctc::lower::TeamTables::of(&spec.name, &spec.model, &spec.certs, modules, &policy)
        .unwrap();
    sctc::emit::rust::team_controller_rs(&t, spec_file, version).unwrap()
}

/// What `import` reads in the tests of the repository's files: the file at
/// the resolved path (relative to the repository root, as the corpus
/// files are named), read from disk.
pub fn disk_loader() -> sctc::driver::Loader {
    sctc::driver::Loader::new(|path| {
        let full = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
        std::fs::read_to_string(&full)
            .map(|text| sctc::diagnostics::SourceFile::new(path, text))
            .map_err(|e| sctc::diagnostics::Diagnostic::error(format!("cannot read `{path}`: {e}")))
    })
}
