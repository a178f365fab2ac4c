//! The benchmark instances, shared by `benches/supcon.rs` and
//! `benches/gen_io.rs` (included with `#[path]`), so that both measure the
//! same plants and specifications.

use sctc::des::{self, Automaton, AutomatonBuilder};
use sctc::hybrid::certificate::certify;
use sctc::hybrid::geometry::{ControllerDesign, HybridDesign, Label, Partition, VelocityBound};
use std::collections::BTreeMap;

/// A plant and a specification.
pub struct Instance {
    pub family: &'static str,
    pub name: String,
    pub plant: Automaton,
    pub spec: Automaton,
}

/// The paper's plant at `rings` × `sectors`, through the real pipeline:
/// certificates for every label, then the Sec. 5.2 construction,
/// determinised to its single-initial-state variant (libFAUDES demands
/// one); the spec "move inwards with Cr_minus, hold in ring 1 with C0"
/// has one observation event per region.
pub fn formation(rings: usize, sectors: usize) -> Instance {
    let controllers: BTreeMap<Label, ControllerDesign> = Label::ALL
        .iter()
        .map(|&l| {
            (
                l,
                ControllerDesign::Auto {
                    speed: 1.0,
                    margin: 1e-3,
                },
            )
        })
        .collect();
    let design = HybridDesign {
        partition: Partition::uniform(20.0, rings, sectors).expect("partition"),
        bound: VelocityBound::Disk { radius: 1.5 },
        controllers,
    };
    let certs = certify(&design);
    let g = sctc::hybrid::plant::derive_plant(&design, &certs);
    let plant = des::determinize(&g).named("G");
    let mut h = AutomatonBuilder::new("H");
    for (_, e) in plant.alphabet().iter() {
        h.add_event(&e.name, e.controllable);
    }
    let det = h.state("detect");
    let outer = h.state("outer");
    let inner = h.state("ring1");
    for i in 1..=rings {
        for j in 1..=sectors {
            let o = h.alphabet().get(&format!("O[{i},{j}]")).expect("O event");
            h.add_transition(det, o, if i == 1 { inner } else { outer });
        }
    }
    let crm = h.alphabet().get("Cr_minus").unwrap();
    let c0 = h.alphabet().get("C0").unwrap();
    h.add_transition(outer, crm, det);
    h.add_transition(inner, c0, inner);
    h.set_initial(det);
    h.set_marked(inner);
    Instance {
        family: "formation",
        name: format!("{rings}x{sectors}"),
        plant,
        spec: h.build(),
    }
}

/// A seeded random pair (`des::random`) whose product has roughly
/// `plant_states × spec_states` states; `named` names the states `q0, q1, …`.
pub fn random(seed: u64, plant_states: usize, spec_states: usize, named: bool) -> Instance {
    use des::random::{InstanceParams, RandomParams, random_instance};
    let params = InstanceParams {
        events: 10,
        controllable: 0.8,
        spec_alphabet: 0.4,
        plant: RandomParams {
            states: plant_states,
            density: 0.2,
            marked: 0.3,
            named_states: named,
            ..RandomParams::default()
        },
        spec: RandomParams {
            states: spec_states,
            density: 0.97,
            marked: 0.5,
            named_states: named,
            ..RandomParams::default()
        },
    };
    let (plant, spec) = random_instance(seed, &params);
    Instance {
        family: "random",
        name: format!(
            "seed {seed}, {plant_states}x{spec_states}{}",
            if named { " named" } else { "" }
        ),
        plant,
        spec,
    }
}

/// How [`unpatterned`] names states.
#[allow(dead_code)]
#[derive(Clone, Copy)]
pub enum Naming {
    /// `busy_1041`: a word and a number, as other tools name states.
    Words,
    /// `q1041`: the shortest names, so the most lookups per megabyte, and
    /// the worst case for a reader.
    Shuffled,
}

/// `inst` with the plant's and the specification's states renamed out of
/// any pattern a reader could compute (state k gets number k·p mod n, in
/// a shuffled order): every reference is then a lookup by name.
/// (`benches/gen_io.rs` alone uses it.)
#[allow(dead_code)]
pub fn unpatterned(inst: Instance, naming: Naming) -> Instance {
    const WORDS: [&str; 8] = [
        "idle", "busy", "down", "full", "empty", "wait", "ready", "done",
    ];
    let rename = |a: Automaton| {
        let n = a.num_states();
        // k ↦ k·p mod n is a permutation when p and n are coprime.
        let p = (7919..).find(|p| gcd(*p, n) == 1).unwrap_or(1);
        let names: Vec<String> = (0..n)
            .map(|k| {
                let m = k * p % n;
                match naming {
                    Naming::Words => format!("{}_{}", WORDS[m % WORDS.len()], m / WORDS.len()),
                    Naming::Shuffled => format!("q{m}"),
                }
            })
            .collect();
        a.with_state_names(names)
    };
    let what = match naming {
        Naming::Words => "unpatterned",
        Naming::Shuffled => "shuffled",
    };
    Instance {
        name: format!("{}, {what}", inst.name),
        plant: rename(inst.plant),
        spec: rename(inst.spec),
        ..inst
    }
}

#[allow(dead_code)]
fn gcd(a: usize, b: usize) -> usize {
    if b == 0 { a } else { gcd(b, a % b) }
}
