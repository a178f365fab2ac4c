//! The move rule on the symbolic supervisor (`formation::symbolic_team`)
//! against the tabulated one on the explicit closed loop
//! (`formation::policy::TeamPolicy`): on a pair and on formation3's V,
//! `decide` at every reachable joint state of the explicit closed loop of
//! the monolithic supervisor, the counts (admitted placements, ranked
//! states, the longest run), and a simulated run under each, byte for byte.

use sctc::des::StateId;
use sctc::formation::symbolic_team::Live;
use sctc::formation::{
    ExplicitLoop, FormationModel, JointLoop, MoveRule, SymbolicTeam, TeamPolicy, closed_loop,
    monolithic, simulate_team, simulate_team_with,
};
use sctc::hybrid::PlantState;
use sctc::symbolic::Options;

/// Compares the two rules on `model`; returns how many joint states.
fn same_rule(model: &FormationModel, sup: &sctc::des::Automaton) -> (SymbolicTeam, TeamPolicy) {
    let lp = ExplicitLoop::new(model, sup).unwrap();
    let policy = TeamPolicy::of(&lp).unwrap();
    let live = Live::synthesise(model, Options::default()).unwrap();
    let team = SymbolicTeam::new(model, &live).unwrap();
    let reach = closed_loop::reachable(&lp);
    let mut loc: Vec<StateId> = Vec::new();
    let mut compared = 0usize;
    for x in reach.iter() {
        lp.locals(x as u32, &mut loc);
        if loc
            .iter()
            .enumerate()
            .any(|(k, &s)| model.plants[k].state(s) == PlantState::Unplaced)
        {
            continue;
        }
        assert_eq!(
            team.decide(&loc),
            policy.decide(&loc),
            "at {}",
            lp.describe(x as u32)
        );
        compared += 1;
    }
    assert!(compared > 0);
    let f = &team.figures;
    assert_eq!(f.admitted, lp.admitted().len() as f64);
    assert_eq!(f.ranked, policy.ranked as f64);
    assert_eq!(f.longest, policy.longest);
    assert_eq!(f.unranked_admitted, 0.0);
    (team, policy)
}

#[test]
fn a_pair_decides_as_the_table_does() {
    let (f, certs) = crate::followers::v_formation();
    let mut pair = f.clone();
    pair.followers.truncate(2);
    let model = FormationModel::new(pair, &certs[..2]).unwrap();
    let mono = monolithic(&model).unwrap();
    same_rule(&model, &mono.supervisor);
}

#[test]
fn formation3_decides_and_flies_as_the_table_does() {
    let model = crate::team_liveness::model();
    let spec = &model.formations[0];
    let s_mono = &model.automaton("S_mono").unwrap().automaton;
    let (team, policy) = same_rule(&spec.model, s_mono);
    let sc = &model.scenarios[0];
    let scenario = sctc::driver::simulate::team_scenario(sc);
    let a = simulate_team(&spec.model, &spec.certs, s_mono, &policy, &scenario).unwrap();
    let b = simulate_team_with(&spec.model, &spec.certs, &team, &team, &scenario).unwrap();
    assert_same_run(&a, &b);
    assert!(a.problems.is_empty(), "{:?}", a.problems);
}

/// formation3.sct with its monolithic supervisor also declared on the
/// symbolic engine, checked and flown.
const SYMBOLIC: &str = "
supervisor S_sym = supcon(V, engine = symbolic);
check controllable(S_sym, derive(V));
check nonblocking(S_sym || derive(V));
check safe(S_sym, V);
check reaches(S_sym, V);
simulate v_sym {
    supervisor = S_sym;
    start A = (14, 6);
    start B = (14, -6);
    start C = (15, 1);
    duration = 80;
}
";

#[test]
fn the_symbolic_supervisor_in_sct_checks_and_flies_as_the_explicit_one() {
    use sctc::diagnostics::SourceFile;
    let text = format!("{}{SYMBOLIC}", include_str!("../../specs/formation3.sct"));
    let model = sctc::driver::elaborate(&SourceFile::new("formation3s.sct", text))
        .unwrap_or_else(|ds| panic!("{}", ds[0].render()));
    assert!(model.symbolic.contains_key("S_sym"));
    assert!(model.automaton("S_sym").is_none(), "never made explicit");
    // The report lists it beside the automata, with its synthesis's counts.
    let report = sctc::emit::report::CheckReport::of(&model);
    let s = &report.symbolic_supervisors;
    assert_eq!(s.len(), 1);
    assert_eq!(
        (s[0].name.as_str(), s[0].formation.as_str()),
        ("S_sym", "V")
    );
    assert_eq!(s[0].states, 897_936.0);
    let row = report
        .to_text()
        .lines()
        .find(|l| l.trim_start().starts_with("S_sym "))
        .map(str::to_string)
        .unwrap_or_default();
    assert!(row.contains(" 897936 "), "{row}");
    let json: serde_json::Value = serde_json::from_str(&report.to_json()).unwrap();
    assert_eq!(json["symbolic_supervisors"][0]["states"], 897_936.0);
    let check = |name: &str| {
        let c = model.checks.iter().find(|c| c.name == name).unwrap();
        assert!(c.passed, "{name}: {}", c.detail);
        c.detail.clone()
    };
    assert_eq!(
        check("controllable(S_sym, derive(V))"),
        "L(S_sym) is controllable with respect to L(derive(V))"
    );
    assert_eq!(
        check("nonblocking(S_sym || derive(V))"),
        "every reachable state of `S_sym || derive(V)` can reach a marked state"
    );
    // The same counts as the explicit supervisor's checks.
    let safe = check("safe(S_sym, V)");
    let explicit_safe = check("safe(S_mono, V)");
    let admits = |d: &str| {
        d[d.find("it admits").unwrap()..]
            .split(';')
            .next()
            .unwrap()
            .to_string()
    };
    assert_eq!(admits(&safe), admits(&explicit_safe));
    assert!(safe.contains("(897936 states)"), "{safe}");
    let reaches = check("reaches(S_sym, V)");
    let explicit = check("reaches(S_mono, V)");
    let head = |d: &str| d[..d.find(" events").unwrap()].replace("S_mono", "S_sym");
    assert_eq!(head(&reaches), head(&explicit));
    // The runs, byte for byte.
    let run = |name: &str| {
        let sc = model.scenarios.iter().find(|s| s.name == name).unwrap();
        sctc::driver::simulate::run_scenario(&model, sc, &mut |_| {}).unwrap()
    };
    let (a, b) = (run("v"), run("v_sym"));
    assert_same_run(&a, &b);
    assert!(b.problems.is_empty());
}

/// Two runs flew alike: the same events and the same trajectory, byte for
/// byte.
fn assert_same_run(a: &sctc::hybrid::Run, b: &sctc::hybrid::Run) {
    assert_eq!(
        sctc::emit::sim::events_csv(a),
        sctc::emit::sim::events_csv(b)
    );
    assert_eq!(
        sctc::emit::sim::trajectory_csv(a),
        sctc::emit::sim::trajectory_csv(b)
    );
}
