//! Runs the V example (three followers, docs/formation.md) and
//! writes the picture of its run to the path given (default
//! `formation-v.svg`): `cargo run --release --example formation_v -- docs/formation-v.svg`.

use sctc::formation::*;
use sctc::hybrid::*;

fn main() {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "formation-v.svg".into());
    let d = HybridDesign::paper();
    let c = certify(&d);
    let formation = Formation::v(&d);
    let certs = vec![c.clone(), c.clone(), c];
    let model = FormationModel::new(formation, &certs).expect("valid formation");
    let mono = monolithic(&model).expect("alphabets agree");
    let lp = ExplicitLoop::new(&model, &mono.supervisor).expect("a state-based supervisor");
    let rule = TeamPolicy::of(&lp).expect("the move rule");
    let sc = TeamScenario {
        name: "V".into(),
        supervisor: "S_mono".into(),
        starts: vec![[14.0, 6.0], [14.0, -6.0], [15.0, 1.0]],
        duration: 60.0,
        script: vec![],
        until_formation: false,
    };
    let run = simulate_team(&model, &certs, &mono.supervisor, &rule, &sc).expect("safe start");
    for e in &run.events {
        println!("{:8.3} {}.{}", e.t, run.followers[e.follower].name, e.event);
    }
    println!("problems: {}", run.problems.len());
    if let Some(p) = run.closest_pair {
        println!(
            "min pairwise distance {:.3} m ({}, {}) at t = {:.3} s",
            p.distance, run.followers[p.followers[0]].name, run.followers[p.followers[1]].name, p.t
        );
    }
    std::fs::write(&out, sctc::emit::team_plot::team_svg(&model, &run, 1000.0))
        .expect("write the picture");
    println!("wrote {out}");
}
