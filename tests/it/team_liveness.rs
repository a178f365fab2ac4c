//! The team reaches its formation from every placement its supervisor
//! admits (issue 15): on specs/formation3.sct, the move rule
//! (`formation::policy`) is explored on the closed loop itself — the
//! monolithic supervisor's, composed, and the modular one's, without a
//! product — from each of the 88 116 admitted placements, and the rule the
//! generated team controller carries is replayed by that controller,
//! compiled, from every placement its modules admit. The rule used before
//! (a follower moves only when that lowers its own module's rank) is kept
//! here, as a `MoveRule`, to show that the check fails on a rule that
//! stalls, with the issue's numbers.

use std::sync::OnceLock;

use sctc::des::{Automaton, BitSet, StateId};
use sctc::diagnostics::SourceFile;
use sctc::formation::{ExplicitLoop, JointLoop, ModularLoop, Modules, MoveRule, verify};
use sctc::hybrid::{Label, PlantState};
use sctc::model::Model;

const FORMATION3: &str = include_str!("../../specs/formation3.sct");

/// formation3.sct elaborated once for every test here and in team_figure.rs
/// (its joint plant has 1.27 M states).
pub fn model() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(|| {
        sctc::driver::elaborate(&SourceFile::new("formation3.sct", FORMATION3.to_string()))
            .unwrap_or_else(|ds| panic!("{}", ds[0].render()))
    })
}

#[test]
fn the_move_rule_reaches_the_formation_from_every_admitted_placement() {
    let model = model();
    // The model's own checks: `check reaches(S_mono, V)` and
    // `reaches(S_mod, V)` are computed and hold.
    for name in ["reaches(S_mono, V)", "reaches(S_mod, V)"] {
        let c = model.checks.iter().find(|c| c.name == name).unwrap();
        assert!(c.passed, "{}", c.detail);
        assert!(
            c.detail.contains("each of the 88116 placements"),
            "{}",
            c.detail
        );
    }
    let spec = &model.formations[0];
    let lp = spec.modular_loop().unwrap();
    let policy = spec.modular_policy().unwrap();
    let check = verify(&lp, &*policy);
    assert_eq!(check.placements, 88116);
    assert!(check.holds(), "{:?}", check.failure);
    assert_eq!(check.longest, policy.longest);
    // The same rule on the monolithic supervisor's composed closed loop.
    let s_mono = &model.automaton("S_mono").unwrap().automaton;
    let mono = ExplicitLoop::new(&spec.model, s_mono).unwrap();
    let mono_check = verify(&mono, &*policy);
    assert_eq!(mono_check.placements, 88116);
    assert!(mono_check.holds(), "{:?}", mono_check.failure);
    // The rule computed on S_mono's closed loop is the modules' rule.
    let mono_policy = spec.policy("S_mono", s_mono, false).unwrap();
    assert_eq!(*mono_policy, *policy);
}

/// The rule before issue 15 (docs/formation.md of that time): followers
/// in order, a holding follower takes the exit label whose successor in its
/// own module S_k has the smallest rank (events to a marked state of S_k),
/// strictly below its current rank, among the labels every module sharing
/// it enables; nobody is commanded while someone moves.
struct OwnRankRule<'a> {
    lp: &'a ModularLoop<'a>,
    modules: &'a Modules,
    names: Vec<String>,
    own: Vec<usize>,
    rank: Vec<Vec<u32>>,
}

/// Events from every state to a marked one (backward breadth-first).
fn distance_to_marked(a: &Automaton) -> Vec<u32> {
    let rev = sctc::des::automaton::Reverse::new(a);
    let mut dist = vec![u32::MAX; a.num_states()];
    let mut seen = BitSet::new(a.num_states());
    let mut queue: std::collections::VecDeque<StateId> = a.marked_states().collect();
    for &x in &queue {
        seen.insert(x as usize);
        dist[x as usize] = 0;
    }
    while let Some(y) = queue.pop_front() {
        for e in rev.incoming(y) {
            if seen.insert(e.target as usize) {
                dist[e.target as usize] = dist[y as usize] + 1;
                queue.push_back(e.target);
            }
        }
    }
    dist
}

impl MoveRule for OwnRankRule<'_> {
    fn decide(&self, locals: &[StateId]) -> Option<(usize, Label)> {
        let n = self.names.len();
        if (0..n).any(|k| self.lp.meaning(k, locals[k]).is_moving()) {
            return None;
        }
        let states = self.lp.module_states(locals)?;
        for k in 0..n {
            let m = self.own[k];
            let here = self.rank[m][states[m] as usize];
            let mut best: Option<(u32, Label)> = None;
            for &l in &Label::ALL[1..] {
                let ev = format!("{}.{}", self.names[k], l.event_name());
                let mut next = states.clone();
                let enabled = self.modules.modules.iter().enumerate().all(|(mi, md)| {
                    let a = &md.supervisor;
                    match a.alphabet().get(&ev) {
                        None => true,
                        Some(e) => a.successor(states[mi], e).map(|x| next[mi] = x).is_some(),
                    }
                });
                let r = self.rank[m][next[m] as usize];
                if enabled && r < here && best.is_none_or(|b| r < b.0) {
                    best = Some((r, l));
                }
            }
            if let Some((_, l)) = best {
                return Some((k, l));
            }
        }
        None
    }
}

#[test]
fn the_check_fails_on_the_old_rule_with_the_stalled_placement() {
    let model = model();
    let spec = &model.formations[0];
    let modules = spec.modules().unwrap();
    let lp = spec.modular_loop().unwrap();
    let rule = OwnRankRule {
        lp: &lp,
        modules,
        names: spec
            .model
            .formation
            .followers
            .iter()
            .map(|f| f.name.clone())
            .collect(),
        own: (0..spec.model.len())
            .map(|k| {
                modules
                    .modules
                    .iter()
                    .position(|m| m.members == [k])
                    .unwrap()
            })
            .collect(),
        rank: modules
            .modules
            .iter()
            .map(|m| distance_to_marked(&m.supervisor))
            .collect(),
    };
    let check = verify(&lp, &rule);
    // The issue's measurement: 1 850 of the 88 116 placements, 314 dead ends.
    assert_eq!((check.failing, check.placements), (1850, 88116));
    assert_eq!(check.dead_ends, 314);
    let f = check.failure.as_ref().unwrap();
    assert!(
        matches!(f.kind, sctc::formation::policy::RuleFailureKind::Stall),
        "{f:?}"
    );
    // At the dead end nobody is moving and somebody is outside ring 1.
    assert!(!f.state_text.contains("T["), "{}", f.state_text);
    let mut loc = Vec::new();
    lp.locals(f.state, &mut loc);
    assert!(
        (0..loc.len()).any(|k| !matches!(lp.meaning(k, loc[k]), PlantState::Rest(r) if r.i == 1)),
        "{}",
        f.state_text
    );
}

/// The starts of a placement: each region's polar centre.
fn centres(model: &Model, placement: &[sctc::hybrid::Region]) -> Vec<[f64; 2]> {
    let spec = &model.formations[0];
    placement
        .iter()
        .zip(&spec.model.formation.followers)
        .map(|(&r, f)| crate::common::centre(&f.design.partition, r))
        .collect()
}

#[test]
fn the_simulated_team_reaches_the_formation_from_every_admitted_placement() {
    // Every placement S_mono admits, flown in continuous time under it with
    // its move rule, from the regions' centres, until the team is in
    // formation: each run must be clean (no wrong exit, stall, separation
    // or region conflict) and end in formation. A run has time enough: every
    // event of the rule's longest run within the largest certified exit time.
    let model = model();
    let spec = &model.formations[0];
    let sup = &model.automaton("S_mono").unwrap().automaton;
    let policy = spec.policy("S_mono", sup, false).unwrap();
    let max_exit = spec
        .certs
        .iter()
        .flat_map(|c| c.certificates.iter())
        .filter_map(|c| c.exit_time_bound)
        .fold(0.0, f64::max);
    let duration = f64::from(policy.longest) * max_exit + 1.0;
    let admitted = spec.modular_loop().unwrap().admitted();
    assert_eq!(admitted.len(), 88116);
    let policy = &*policy;
    let failures: Vec<String> = std::thread::scope(|s| {
        let half = admitted.len() / 2;
        let parts = [&admitted[..half], &admitted[half..]];
        let handles: Vec<_> = parts
            .into_iter()
            .map(|part| {
                s.spawn(move || {
                    let mut bad = Vec::new();
                    for (placement, _) in part {
                        let sc = sctc::formation::TeamScenario {
                            name: format!("{placement:?}"),
                            supervisor: "S_mono".into(),
                            starts: centres(model, placement),
                            duration,
                            script: Vec::new(),
                            until_formation: true,
                        };
                        let run = sctc::formation::simulate_team(
                            &spec.model,
                            &spec.certs,
                            sup,
                            policy,
                            &sc,
                        )
                        .unwrap();
                        let formed = run.followers.iter().all(|f| f.in_goal());
                        if !run.clean() || !formed {
                            bad.push(format!("{placement:?}: {:?}", run.problems));
                        }
                    }
                    bad
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    assert!(
        failures.is_empty(),
        "{} of {} runs fail, e.g. {}",
        failures.len(),
        admitted.len(),
        failures[0]
    );
}

#[test]
fn the_generated_team_controller_reaches_the_formation_from_every_placement() {
    // formation3's generated team controller, compiled with rustc, offered
    // every triple of regions by `Team::place`; from each placement its
    // modules admit it decides, each commanded follower's transit ends where
    // its plant says, until `Team::in_formation`. It must admit the
    // library's placements, never stall, and take at most the rule's
    // longest run.
    let model = model();
    let spec = &model.formations[0];
    let policy = spec.modular_policy().unwrap();
    let code = crate::common::team_controller_rs(spec, "specs/formation3.sct", "test");
    let dir = std::env::temp_dir().join(format!("sctc-team-liveness-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("team_controller.rs"), code).unwrap();
    let regions: Vec<usize> = spec
        .model
        .formation
        .followers
        .iter()
        .map(|f| f.design.partition.regions().count())
        .collect();
    assert_eq!(regions.len(), 3);
    let harness = format!(
        r#"#[path = "team_controller.rs"]
mod team_controller;
use team_controller::*;
fn main() {{
    let regions = [{}, {}, {}];
    let (mut admitted, mut longest, mut stalls) = (0u64, 0u32, 0u64);
    for a in 0..regions[0] {{ for b in 0..regions[1] {{ for c in 0..regions[2] {{
        let mut team = Team::new();
        if team.place(0, a).is_err() || team.place(1, b).is_err() || team.place(2, c).is_err() {{ continue; }}
        admitted += 1;
        let mut events = 0u32;
        while !team.in_formation() {{
            let commanded = team.decide();
            let Some(k) = (0..FOLLOWERS).find(|&k| commanded[k]) else {{ stalls += 1; break; }};
            let to = (0..regions[k]).find(|&r| plant_successor(k, team.local(k), (5 + r) as u16).is_some()).unwrap();
            team.observe(k, to).unwrap();
            events += 2;
            if events > 10_000 {{ stalls += 1; break; }}
        }}
        longest = longest.max(events);
    }}}}}}
    println!("{{admitted}} {{longest}} {{stalls}}");
}}
"#,
        regions[0], regions[1], regions[2]
    );
    std::fs::write(dir.join("main.rs"), harness).unwrap();
    let out = std::process::Command::new("rustc")
        .args(["--edition", "2024", "-C", "opt-level=1", "-A", "warnings"])
        .arg("-o")
        .arg(dir.join("harness"))
        .arg(dir.join("main.rs"))
        .output()
        .expect("rustc runs");
    assert!(
        out.status.success(),
        "the team controller does not compile:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let run = std::process::Command::new(dir.join("harness"))
        .output()
        .expect("the harness runs");
    let _ = std::fs::remove_dir_all(&dir);
    let text = String::from_utf8_lossy(&run.stdout);
    let numbers: Vec<u64> = text
        .split_whitespace()
        .map(|w| w.parse().unwrap())
        .collect();
    assert_eq!(
        numbers,
        [88116, u64::from(policy.longest), 0],
        "admitted, longest run, stalls"
    );
}

#[test]
fn a_team_started_on_region_corners_flies_clean() {
    // Each follower on a corner of its partition at r = 15 m (between rings
    // 3 and 4) and θ = 30°·k: a follower that holds there sits on an edge,
    // and one that moves may cross its exit edge at once. Before the
    // simulator counted a point on an edge as inside its (closed) region,
    // 279 of the 1 464 start sets it admits reported e.g. "C under C0 left
    // R[4,1] through E_r^-" at t ≈ 10^-16 s. Every start set the supervisor
    // admits must run clean and end in formation.
    let model = model();
    let spec = &model.formations[0];
    let sup = &model.automaton("S_mono").unwrap().automaton;
    let policy = spec.policy("S_mono", sup, false).unwrap();
    let corner = |k: usize| {
        let t = (30.0 * k as f64).to_radians();
        // Rounded as a user types them: (0, 15), not (9e-16, 15).
        let r = |x: f64| (x * 1e12).round() / 1e12 + 0.0;
        [r(15.0 * t.cos()), r(15.0 * t.sin())]
    };
    let (mut flown, mut failures) = (0, Vec::new());
    for a in 0..12 {
        for b in 0..12 {
            for c in 0..12 {
                let sc = sctc::formation::TeamScenario {
                    name: format!("{a},{b},{c}"),
                    supervisor: "S_mono".into(),
                    starts: vec![corner(a), corner(b), corner(c)],
                    duration: 200.0,
                    script: Vec::new(),
                    until_formation: true,
                };
                // Start sets the supervisor refuses (or that are unsafe)
                // are the planner's errors, not runs.
                let Ok(run) =
                    sctc::formation::simulate_team(&spec.model, &spec.certs, sup, &*policy, &sc)
                else {
                    continue;
                };
                flown += 1;
                let formed = run.followers.iter().all(|f| f.in_goal());
                if !run.clean() || !formed {
                    failures.push(format!("{}: {:?}", sc.name, run.problems));
                }
            }
        }
    }
    assert!(flown > 500, "only {flown} corner start sets admitted");
    assert!(
        failures.is_empty(),
        "{} of {flown} corner start sets failed, e.g. {:?}",
        failures.len(),
        &failures[..failures.len().min(3)]
    );
}
