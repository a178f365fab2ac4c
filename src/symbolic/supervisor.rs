//! The symbolic supervisor: the controlled predicate and its reachable
//! part, and what can be done with them without building the explicit
//! automaton — counts and statistics, independent checks of the closed
//! loop, "is event e enabled in state x", the rank of a state (its
//! distance to a marked state inside the closed loop), guards per
//! controllable event, and the explicit automaton when it is small enough.

use super::dd::{Bdd, DdError, NodeTable, OpCounts, is_false};
use super::fixpoint::{Events, Phases};
use super::system::{SymbolicError, System};
use crate::des::{Automaton, AutomatonBuilder, Counterexample, DesError, EventId, StateId};
use std::cell::OnceCell;
use std::collections::VecDeque;

/// The result of [`System::supcon`].
pub struct Supervisor<'a> {
    pub system: &'a System,
    /// The controlled predicate: the states supcon keeps (inside the
    /// reachable states of the product, or every valid state with
    /// `Options::full_domain`).
    pub predicate: Bdd,
    /// The controlled behaviour's states: those of `predicate` reachable
    /// from the initial state inside it.
    pub reachable: Bdd,
    /// Rounds of the outer (controllability, nonblocking) fixpoint.
    pub rounds: usize,
    /// The product's reachable states; `None` on the full domain, where
    /// supcon does not compute them.
    pub(crate) product_reachable: Option<Bdd>,
    /// Why the supervisor is empty, when it is.
    pub empty_reason: Option<String>,
    pub phases: Phases,
    pub(crate) ranking: OnceCell<Vec<Bdd>>,
}

/// What the field reports about a symbolic synthesis.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SupconStats {
    pub components: usize,
    pub variables: u32,
    /// Π of the component state counts.
    pub product_bound: f64,
    /// Reachable states of the uncontrolled product (not computed on the
    /// full domain: `None`).
    pub product_reachable: Option<f64>,
    /// States of the controlled predicate.
    pub predicate_states: f64,
    /// Reachable states of the controlled behaviour.
    pub supervisor_states: f64,
    pub rounds: usize,
    pub predicate_nodes: usize,
    pub supervisor_nodes: usize,
    /// Peak of the manager's node count, sampled after every search round.
    pub peak_nodes: usize,
    pub operations: OpCounts,
    /// Seconds per phase: encoding, then the fixpoints.
    pub phases: Vec<(String, f64)>,
}

/// The independent checks of a symbolic closed loop (the product of every
/// component restricted to the supervisor's states).
#[derive(Clone, Debug, serde::Serialize)]
pub struct Verification {
    pub controllable: bool,
    pub nonblocking: bool,
    pub safe: bool,
    /// A shortest string to a state that fails a check, per check.
    pub counterexamples: Vec<(String, Counterexample)>,
}

/// A controllable event's guard: the condition on the state under which
/// the supervisor enables it.
pub struct Guard {
    pub event: EventId,
    /// Exact: the reachable states where the event is enabled.
    pub exact: Bdd,
    /// The smaller of `exact` and its restriction to the reachable states
    /// (equal to it on every reachable state; computed, not assumed).
    pub simplified: Bdd,
}

impl Supervisor<'_> {
    pub fn is_empty(&self) -> bool {
        self.empty_reason.is_some()
    }

    /// States of the controlled behaviour.
    pub fn states(&self) -> f64 {
        self.system.count(&self.reachable)
    }

    pub fn stats(&self) -> SupconStats {
        let s = self.system;
        let mut phases = vec![("encode".to_string(), s.encode_seconds)];
        phases.extend(self.phases.0.iter().cloned());
        SupconStats {
            components: s.components.len(),
            variables: s.num_vars(),
            product_bound: s
                .components
                .iter()
                .map(|(_, a)| a.num_states() as f64)
                .product(),
            product_reachable: self.product_reachable.as_ref().map(|r| s.count(r)),
            predicate_states: s.count(&self.predicate),
            supervisor_states: s.count(&self.reachable),
            rounds: self.rounds,
            predicate_nodes: s.dd.size(&self.predicate),
            supervisor_nodes: s.dd.size(&self.reachable),
            peak_nodes: s.dd.peak_nodes(),
            operations: s.dd.counts(),
            phases,
        }
    }

    /// Is `e` enabled in the closed loop at `tuple` (a state of the
    /// controlled behaviour)? Every component that has `e` can take it and
    /// the successor is kept.
    pub fn enabled(&self, tuple: &[StateId], e: EventId) -> bool {
        self.system.contains(&self.reachable, tuple)
            && self
                .system
                .successor(tuple, e)
                .is_some_and(|t| self.system.contains(&self.reachable, &t))
    }

    /// The backward layers from the marked states inside the controlled
    /// behaviour: layer k holds the states whose shortest path to a marked
    /// state has k events. Computed once.
    pub fn ranking(&self) -> Result<&[Bdd], DdError> {
        if let Some(r) = self.ranking.get() {
            return Ok(r);
        }
        let s = self.system;
        let b = s.backward(&s.marked, &self.reachable, Events::All, true)?;
        Ok(self.ranking.get_or_init(|| b.layers))
    }

    /// The rank of a state of the controlled behaviour (see
    /// [`Supervisor::ranking`]): every state of rank k > 0 has an event to
    /// a state of rank k − 1, so a move rule that follows it is live.
    /// `None` outside the controlled behaviour.
    pub fn rank(&self, tuple: &[StateId]) -> Result<Option<usize>, DdError> {
        Ok(self
            .ranking()?
            .iter()
            .position(|l| self.system.contains(l, tuple)))
    }

    /// The guard of every controllable event.
    pub fn guards(&self) -> Result<Vec<Guard>, DdError> {
        let s = self.system;
        let dd = &s.dd;
        let mut out = Vec::new();
        for e in 0..s.events.len() as EventId {
            if !s.alphabet.is_controllable(e) {
                continue;
            }
            let pre = s.event_preimage(&self.reachable, e, false)?;
            let exact = dd.and(&pre, &self.reachable)?;
            let r = dd.restrict_care(&exact, &self.reachable)?;
            // The restriction must agree on the care set; checked here.
            let differ = dd.and(
                &dd.or(&dd.and_not(&r, &exact)?, &dd.and_not(&exact, &r)?)?,
                &self.reachable,
            )?;
            assert!(
                is_false(&differ),
                "restrict changed a guard on its care set"
            );
            let simplified = if dd.size(&r) < dd.size(&exact) {
                r
            } else {
                exact.clone()
            };
            out.push(Guard {
                event: e,
                exact,
                simplified,
            });
        }
        Ok(out)
    }

    /// Checks the closed loop afresh, without trusting the fixpoint:
    /// controllable (every uncontrollable event a plant can take at a
    /// state of the controlled behaviour stays inside it), nonblocking and
    /// safe (every state satisfies the state requirements).
    pub fn verify(&self) -> Result<Verification, SymbolicError> {
        let s = self.system;
        let dd = &s.dd;
        let reach = s.forward(&s.initial, &self.reachable, false)?;
        let mut uncontrollable = dd.f();
        for (e, ev) in s.events.iter().enumerate() {
            if s.alphabet.is_controllable(e as EventId) {
                continue;
            }
            let stays = s.event_preimage(&reach.set, e as EventId, false)?;
            let bad = dd.and(&reach.set, &dd.and_not(&ev.plant_enabled, &stays)?)?;
            uncontrollable = dd.or(&uncontrollable, &bad)?;
        }
        let co = s.backward(&s.marked, &reach.set, Events::All, false)?;
        let blocking = dd.and_not(&reach.set, &co.set)?;
        let unsafe_ = dd.and_not(&reach.set, &s.invariant)?;
        let mut counterexamples = Vec::new();
        // Layers only for a check that fails (each set is inside `reach`).
        let mut layers = None;
        for (name, set) in [
            ("controllable", &uncontrollable),
            ("nonblocking", &blocking),
            ("safe", &unsafe_),
        ] {
            if is_false(set) {
                continue;
            }
            if layers.is_none() {
                layers = Some(s.forward_layers(&self.reachable)?);
            }
            let layers = layers.as_deref().expect("computed above");
            if let Some((string, t)) = s.shortest_to(layers, set, Events::All)? {
                counterexamples.push((
                    name.to_string(),
                    Counterexample {
                        alphabet: s.alphabet.clone(),
                        string,
                        uncontrollable_event: None,
                        state: Some(s.state_name(&t)),
                        cycle: None,
                    },
                ));
            }
        }
        Ok(Verification {
            controllable: is_false(&uncontrollable),
            nonblocking: is_false(&blocking),
            safe: is_false(&unsafe_),
            counterexamples,
        })
    }

    /// The controlled behaviour as an explicit automaton over the union
    /// alphabet: states numbered breadth-first from the initial state (events
    /// in alphabet order), each named by its components' states joined by
    /// `|`. Refused past `max_states` states, before anything is built.
    pub fn to_automaton(&self, max_states: usize) -> Result<Automaton, SymbolicError> {
        let s = self.system;
        let n = self.states();
        if n > max_states as f64 {
            return Err(DesError::StateLimit {
                what: "the symbolic supervisor".into(),
                limit: max_states,
                transitions: false,
            }
            .into());
        }
        let name = format!(
            "supcon({})",
            s.components
                .iter()
                .map(|(_, a)| a.name.as_str())
                .collect::<Vec<_>>()
                .join(",")
        );
        let mut b = AutomatonBuilder::from_parts(name, s.alphabet.clone(), Vec::new(), 0);
        let mut names = Vec::new();
        let Some(init) = s.initial_tuple().filter(|t| s.contains(&self.reachable, t)) else {
            return Ok(b.build());
        };
        // Each event is generated by its first participant's edges.
        let union_of: Vec<Vec<EventId>> = s
            .components
            .iter()
            .map(|(_, a)| {
                a.alphabet()
                    .iter()
                    .map(|(_, e)| s.alphabet.get(&e.name).expect("in the union"))
                    .collect()
            })
            .collect();
        let mut index: rustc_hash::FxHashMap<Vec<StateId>, StateId> = Default::default();
        let mut queue = VecDeque::new();
        index.insert(init.clone(), 0);
        b.add_state();
        b.set_initial(0);
        names.push(s.state_name(&init));
        queue.push_back(init);
        let mut k: StateId = 0;
        while let Some(t) = queue.pop_front() {
            if s.contains(&s.marked, &t) {
                b.set_marked(k);
            }
            let mut out: Vec<(EventId, StateId)> = Vec::new();
            for (c, (_, a)) in s.components.iter().enumerate() {
                for edge in a.edges(t[c]) {
                    let e = union_of[c][edge.event as usize];
                    if s.events[e as usize].participants[0] != c {
                        continue;
                    }
                    let Some(next) = s.successor(&t, e) else {
                        continue;
                    };
                    if !s.contains(&self.reachable, &next) {
                        continue;
                    }
                    let id = match index.get(&next) {
                        Some(&id) => id,
                        None => {
                            let id = b.add_state();
                            names.push(s.state_name(&next));
                            index.insert(next.clone(), id);
                            queue.push_back(next);
                            id
                        }
                    };
                    out.push((e, id));
                }
            }
            for (e, id) in out {
                b.add_transition(k, e, id);
            }
            k += 1;
        }
        Ok(b.build().with_state_names(names))
    }

    /// The guards of the controllable events as one node table (roots in
    /// the order of `guards`), for generated code.
    pub fn guard_table(&self, guards: &[Guard]) -> NodeTable {
        let roots: Vec<Bdd> = guards.iter().map(|g| g.simplified.clone()).collect();
        self.system.dd.table_of(&roots)
    }
}

impl System {
    /// For each variable of the manager: `Some((component, shift))` for a
    /// current-state bit (the bit is `(state >> shift) & 1`), `None` for a
    /// next-state one.
    pub fn table_vars(&self) -> Vec<Option<(usize, u32)>> {
        let mut out = vec![None; self.num_vars() as usize];
        for (c, vars) in self.bits.iter().enumerate() {
            let b = vars.len() as u32;
            for (k, &v) in vars.iter().enumerate() {
                out[v as usize] = Some((c, b - 1 - k as u32));
            }
        }
        out
    }

    /// A function given as a node table over another system's variables
    /// (`vars` as [`System::table_vars`] gives them), rebuilt here with
    /// that system's component `c` read as this one's `component_map[c]`.
    pub fn import(
        &self,
        table: &NodeTable,
        vars: &[Option<(usize, u32)>],
        component_map: &[usize],
    ) -> Result<Vec<Bdd>, DdError> {
        let dd = &self.dd;
        let mut built: Vec<Bdd> = vec![dd.f(), dd.t()];
        for node in &table.nodes {
            let (c, shift) = vars[node.var as usize].expect("a table over current bits");
            let here = component_map[c];
            let bits = &self.bits[here];
            let v = bits[bits.len() - 1 - shift as usize];
            let f = dd.ite(
                dd.var(v),
                &built[node.hi as usize],
                &built[node.lo as usize],
            )?;
            built.push(f);
        }
        Ok(table
            .roots
            .iter()
            .map(|&r| built[r as usize].clone())
            .collect())
    }
}
