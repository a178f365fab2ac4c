//! Seeded random automata for differential and property tests.
//!
//! The generator uses its own SplitMix64 so that a seed gives the same
//! automaton on every platform and with every version of every dependency;
//! tests can then name a failing instance by its seed. Everything here is
//! pure and deterministic: no clock, no global state, no I/O.
//!
//! An automaton has a reachable core (a random spanning tree from the
//! initial state plus random extra transitions), optionally an unreachable
//! part (states no core state leads to) and a blocking part (states from
//! which no marked state can be reached). By default its transition
//! function is deterministic and it has exactly one initial state, which is
//! what libFAUDES requires of the inputs to `SupCon`; the knobs add
//! nondeterminism, further initial states or none at all.

use super::automaton::{Automaton, AutomatonBuilder, EventId, StateId};

/// The SplitMix64 generator (Steele, Lea and Flood, 2014): 64 bits of state,
/// a full period and good statistical quality for test-case generation.
#[derive(Clone, Debug)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        SplitMix64 { state: seed }
    }

    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform number in `0..n` (`n > 0`), by rejection so that there is
    /// no modulo bias.
    pub fn below(&mut self, n: u64) -> u64 {
        assert!(n > 0, "below(0) has no value");
        let zone = u64::MAX - u64::MAX % n;
        loop {
            let v = self.next_u64();
            if v < zone {
                return v % n;
            }
        }
    }

    /// True with probability `p` (clamped to [0, 1]). Uses the top 53 bits,
    /// which convert to `f64` exactly, so the outcome is the same everywhere.
    pub fn chance(&mut self, p: f64) -> bool {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        u < p
    }
}

/// An event of a random alphabet.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RandomEvent {
    pub name: String,
    pub controllable: bool,
}

/// The knobs of [`random_automaton`].
#[derive(Clone, Debug)]
pub struct RandomParams {
    /// States of the reachable core (at least 1).
    pub states: usize,
    /// Probability that a (state, event) pair of the core has a transition,
    /// beyond the spanning tree that makes every core state reachable.
    pub density: f64,
    /// Fraction of core states that are marked (at least one is).
    pub marked: f64,
    /// Extra states that no core state leads to.
    pub unreachable: usize,
    /// Extra unmarked states, reachable from the core, from which no marked
    /// state is reachable.
    pub blocking: usize,
    /// Name states `q0, q1, ...` instead of leaving them anonymous.
    pub named_states: bool,
    /// Initial states: state 0 and up to `initial_states - 1` further random
    /// core states; 0 leaves the automaton without an initial state (it
    /// generates the empty language).
    pub initial_states: usize,
    /// Probability that a core transition gets a second, random target on
    /// the same event (0 keeps the transition function deterministic).
    pub nondeterminism: f64,
}

impl Default for RandomParams {
    fn default() -> Self {
        RandomParams {
            states: 4,
            density: 0.3,
            marked: 0.3,
            unreachable: 0,
            blocking: 0,
            named_states: false,
            initial_states: 1,
            nondeterminism: 0.0,
        }
    }
}

/// An alphabet of `events` events `e0, e1, ...`, each controllable with
/// probability `controllable`.
pub fn random_alphabet(rng: &mut SplitMix64, events: usize, controllable: f64) -> Vec<RandomEvent> {
    (0..events)
        .map(|i| RandomEvent {
            name: format!("e{i}"),
            controllable: rng.chance(controllable),
        })
        .collect()
}

/// A subset of `alphabet` with each event kept with probability `fraction`;
/// never empty when `alphabet` is not.
pub fn random_subalphabet(
    rng: &mut SplitMix64,
    alphabet: &[RandomEvent],
    fraction: f64,
) -> Vec<RandomEvent> {
    let mut sub: Vec<RandomEvent> = alphabet
        .iter()
        .filter(|_| rng.chance(fraction))
        .cloned()
        .collect();
    if sub.is_empty() && !alphabet.is_empty() {
        sub.push(alphabet[rng.below(alphabet.len() as u64) as usize].clone());
    }
    sub
}

/// A random automaton over `alphabet` with a deterministic transition
/// function (unless `params.nondeterminism > 0`), initial state 0 (more if
/// `params.initial_states > 1`, none if it is 0) and the shape `params`
/// asks for.
pub fn random_automaton(
    rng: &mut SplitMix64,
    name: &str,
    alphabet: &[RandomEvent],
    params: &RandomParams,
) -> Automaton {
    let core = params.states.max(1);
    let total = core + params.unreachable + params.blocking;
    let nev = alphabet.len();
    let mut b = AutomatonBuilder::new(name);
    let events: Vec<EventId> = alphabet
        .iter()
        .map(|e| b.add_event(&e.name, e.controllable))
        .collect();
    for i in 0..total {
        if params.named_states {
            b.state(&format!("q{i}"));
        } else {
            b.add_state();
        }
    }
    // used[x * nev + e] records that x already has a transition on e, which
    // keeps the transition function deterministic.
    let mut used = vec![false; total * nev];
    let mut add = |b: &mut AutomatonBuilder, x: usize, e: usize, y: usize| -> bool {
        let free = !used[x * nev + e];
        if free {
            used[x * nev + e] = true;
            b.add_transition(x as StateId, events[e], y as StateId);
        }
        free
    };
    if nev > 0 {
        // Spanning tree: each core state i > 0 gets an edge from an earlier
        // state on an event that state has not used yet (if it has one free).
        for i in 1..core {
            for _ in 0..8 {
                let p = rng.below(i as u64) as usize;
                let e = rng.below(nev as u64) as usize;
                if add(&mut b, p, e, i) {
                    break;
                }
            }
        }
        // Extra transitions inside the core.
        for x in 0..core {
            for e in 0..nev {
                if rng.chance(params.density) {
                    let y = rng.below(core as u64) as usize;
                    let _ = add(&mut b, x, e, y);
                }
            }
        }
        // The unreachable part leads into the core and among itself, but
        // nothing leads into it.
        let un = core..core + params.unreachable;
        for x in un.clone() {
            for e in 0..nev {
                if rng.chance(params.density.max(0.3)) {
                    let y = rng.below((core + params.unreachable) as u64) as usize;
                    let _ = add(&mut b, x, e, y);
                }
            }
        }
        // The blocking part: entered from random core states, and closed
        // under its own transitions, so no marked state is reachable from it.
        let bl = core + params.unreachable..total;
        for x in bl.clone() {
            let from = rng.below(core as u64) as usize;
            let e = rng.below(nev as u64) as usize;
            let _ = add(&mut b, from, e, x);
            for e in 0..nev {
                if rng.chance(params.density) {
                    let y = bl.start + rng.below(params.blocking as u64) as usize;
                    let _ = add(&mut b, x, e, y);
                }
            }
        }
        // Second targets, for tests of determinisation.
        if params.nondeterminism > 0.0 {
            for x in 0..core {
                for e in 0..nev {
                    if used[x * nev + e] && rng.chance(params.nondeterminism) {
                        let y = rng.below(core as u64) as StateId;
                        b.add_transition(x as StateId, events[e], y);
                    }
                }
            }
        }
    }
    if params.initial_states > 0 {
        b.set_initial(0);
    }
    for _ in 1..params.initial_states {
        b.set_initial(rng.below(core as u64) as StateId);
    }
    let mut any_marked = false;
    for x in 0..core {
        if rng.chance(params.marked) {
            b.set_marked(x as StateId);
            any_marked = true;
        }
    }
    if !any_marked {
        b.set_marked(rng.below(core as u64) as StateId);
    }
    for x in core..core + params.unreachable {
        if rng.chance(params.marked) {
            b.set_marked(x as StateId);
        }
    }
    b.build()
}

/// The knobs of [`random_instance`]: a plant and a specification over a
/// common alphabet.
#[derive(Clone, Debug)]
pub struct InstanceParams {
    pub events: usize,
    /// Probability that an event is controllable.
    pub controllable: f64,
    /// Fraction of the plant's events the specification uses (the rest are
    /// self-looped by libFAUDES-style lifting before synthesis).
    pub spec_alphabet: f64,
    pub plant: RandomParams,
    pub spec: RandomParams,
}

impl Default for InstanceParams {
    fn default() -> Self {
        InstanceParams {
            events: 4,
            controllable: 0.5,
            spec_alphabet: 1.0,
            plant: RandomParams::default(),
            spec: RandomParams::default(),
        }
    }
}

/// A random (plant, spec) pair from `seed`: the spec's alphabet is a subset
/// of the plant's with the same controllability.
pub fn random_instance(seed: u64, params: &InstanceParams) -> (Automaton, Automaton) {
    let mut rng = SplitMix64::new(seed);
    let alphabet = random_alphabet(&mut rng, params.events.max(1), params.controllable);
    let spec_events = random_subalphabet(&mut rng, &alphabet, params.spec_alphabet);
    let plant = random_automaton(&mut rng, "plant", &alphabet, &params.plant);
    let spec = random_automaton(&mut rng, "spec", &spec_events, &params.spec);
    (plant, spec)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_matches_reference_values() {
        // First outputs of SplitMix64 from seed 1234567, as in the reference
        // implementation by Vigna.
        let mut r = SplitMix64::new(1234567);
        assert_eq!(r.next_u64(), 6457827717110365317);
        assert_eq!(r.next_u64(), 3203168211198807973);
        assert_eq!(r.next_u64(), 9817491932198370423);
    }

    #[test]
    fn same_seed_same_automaton() {
        let p = InstanceParams {
            plant: RandomParams {
                unreachable: 2,
                blocking: 2,
                ..RandomParams::default()
            },
            ..InstanceParams::default()
        };
        let (a1, s1) = random_instance(42, &p);
        let (a2, s2) = random_instance(42, &p);
        let t = |a: &Automaton| a.transitions().collect::<Vec<_>>();
        assert_eq!(t(&a1), t(&a2));
        assert_eq!(t(&s1), t(&s2));
        assert!(a1.is_deterministic() && s1.is_deterministic());
        assert_eq!(a1.initial(), &[0]);
        assert_eq!(a1.num_states(), 8);
    }
}
