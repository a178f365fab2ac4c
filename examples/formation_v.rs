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
    let sc = TeamScenario {
        name: "V".into(),
        starts: vec![[14.0, 6.0], [14.0, -6.0], [15.0, 1.0]],
        duration: 60.0,
        sample_period: 0.25,
        script: vec![],
    };
    let run = simulate_team(&model, &certs, &mono.supervisor, &sc).expect("safe start");
    for e in &run.events {
        println!("{:8.3} {}", e.t, e.event);
    }
    println!("problems: {}", run.problems.len());
    println!(
        "min pairwise distance {:.3} m ({}, {}) at t = {:.3} s",
        run.min_pair_distance, run.min_pair.0, run.min_pair.1, run.min_pair_time
    );
    std::fs::write(&out, sctc::emit::team_plot::team_svg(&model, &run, 900.0))
        .expect("write the picture");
    println!("wrote {out}");
}
