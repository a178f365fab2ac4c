//! The fixpoints: forward and backward breadth-first search by event
//! clusters, supcon (the nonblocking backward fixpoint nested with the
//! controllability one), the controllability and nonblocking checks, and
//! shortest counterexamples read back out of the search's layers.
//!
//! Two ways to search. A search that must give its layers goes frontier
//! by frontier: each round takes the image (or preimage) of the states
//! found in the previous round only, under every cluster, so round k's new
//! states are exactly those at distance k. That is what makes a
//! counterexample shortest and a backward layer a rank.
//!
//! A search that needs only its set (supcon's fixpoints, the reachable
//! states) is chained instead (`saturate`): one cluster at a time, taken
//! to its own fixpoint before the next, each applied only to the states
//! added since it last ran. Breadth-first rounds keep every cluster in
//! step, and their sets and frontiers, which mix states of every distance,
//! are large BDDs: on ESCET's cluster tool (2·10^9 reachable states, a
//! final set of about a thousand nodes) the breadth-first reachability did
//! not finish in ten minutes, and chained it takes seconds. The set a
//! search closes is the same either way; only the route differs.

use super::dd::{Bdd, DdError};
use super::system::{Role, SymbolicError, System};
use crate::des::{Counterexample, EventId, StateId};
use oxidd::BooleanFunction;
use std::collections::BTreeMap;
use std::time::Instant;

/// A string of events and the state (component tuple) it reaches.
pub(crate) type Witness = (Vec<EventId>, Vec<StateId>);

/// Which events a search follows.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Events {
    All,
    Uncontrollable,
}

/// A breadth-first search's result: the set and, when asked for, its
/// layers (layer k = the states first found in round k).
pub struct Search {
    pub set: Bdd,
    pub layers: Vec<Bdd>,
    pub rounds: usize,
}

/// Time per phase, in order.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Phases(pub Vec<(String, f64)>);

impl Phases {
    pub(crate) fn time<T>(&mut self, name: &str, f: impl FnOnce() -> T) -> T {
        let t = Instant::now();
        let v = f();
        self.0.push((name.to_string(), t.elapsed().as_secs_f64()));
        v
    }

    pub fn total(&self) -> f64 {
        self.0.iter().map(|p| p.1).sum()
    }
}

impl System {
    /// The successors of `s` under a cluster: ∃x. s ∧ T, next renamed to current.
    pub(crate) fn image(&self, s: &Bdd, k: usize) -> Result<Bdd, DdError> {
        let c = &self.clusters[k];
        let i = self.dd.and_exists(s, &c.relation, &c.cube)?;
        self.dd.rename(&i, &c.to_current)
    }

    /// The predecessors of `s` under a cluster: ∃x'. T ∧ s[x := x'].
    pub(crate) fn preimage(&self, s: &Bdd, k: usize) -> Result<Bdd, DdError> {
        let c = &self.clusters[k];
        let p = self.dd.rename(s, &c.to_next)?;
        self.dd.and_exists(&p, &c.relation, &c.cube_next)
    }

    /// The predecessors of `s` under one event, through `relation`.
    pub(crate) fn event_preimage(
        &self,
        s: &Bdd,
        e: EventId,
        plant_only: bool,
    ) -> Result<Bdd, DdError> {
        let ev = &self.events[e as usize];
        let c = &self.clusters[ev.cluster];
        let p = self.dd.rename(s, &c.to_next)?;
        let rel = if plant_only {
            &ev.plant_relation
        } else {
            &ev.relation
        };
        self.dd.and_exists(&p, rel, &c.cube_next)
    }

    fn follows(&self, k: usize, which: Events) -> bool {
        which == Events::All || !self.clusters[k].controllable
    }

    /// The least set that holds `from ∧ within` and is closed, inside
    /// `within`, under the images (`forward`) or preimages of the `which`
    /// clusters; with the number of cluster applications.
    ///
    /// A workset of clusters, taken in `chain_order` (the first one still
    /// to do each time). A cluster runs to its own fixpoint, applied each
    /// time only to the states new since it last ran (`seen`): its image of
    /// the states it has seen is already in the set. When it adds states,
    /// the clusters that share a participant with it run again. The others
    /// need not when `within` restricts nothing the search can reach (every
    /// valid state: a relation maps valid codes to valid codes): two
    /// clusters over disjoint components commute, so the other cluster's
    /// image of the new states is the new image of states it has seen.
    /// Inside a restriction that does not hold (the intermediate state of
    /// the other order may be outside it), so there the search ends only
    /// after a sweep of every cluster has added nothing.
    pub(crate) fn saturate(
        &self,
        from: &Bdd,
        within: &Bdd,
        which: Events,
        forward: bool,
    ) -> Result<(Bdd, usize), DdError> {
        let dd = &self.dd;
        let mut set = dd.and(from, within)?;
        let ks: Vec<usize> = self
            .chain_order
            .iter()
            .copied()
            .filter(|&k| self.follows(k, which))
            .collect();
        let mut slot = vec![usize::MAX; self.clusters.len()];
        for (i, &k) in ks.iter().enumerate() {
            slot[k] = i;
        }
        // Images of valid states are valid: `valid` restricts nothing.
        let unrestricted = within.valid() || *within == self.valid;
        let mut todo = vec![true; ks.len()];
        let mut seen = vec![dd.f(); ks.len()];
        let mut applications = 0;
        let mut swept = true;
        loop {
            let Some(i) = todo.iter().position(|&d| d) else {
                // Restricted, the dependents may not be all that must run
                // again: sweep every cluster once more, until a sweep adds
                // nothing (each cluster's image of its `seen` is in the set,
                // so a sweep with nothing new costs one test per cluster).
                if unrestricted || swept {
                    break;
                }
                swept = true;
                todo.fill(true);
                continue;
            };
            todo[i] = false;
            let k = ks[i];
            let mut delta = dd.and_not(&set, &seen[i])?;
            let mut changed = false;
            while !super::dd::is_false(&delta) {
                applications += 1;
                let next = if forward {
                    self.image(&delta, k)?
                } else {
                    self.preimage(&delta, k)?
                };
                let next = if unrestricted {
                    next
                } else {
                    dd.and(&next, within)?
                };
                delta = dd.and_not(&next, &set)?;
                if !super::dd::is_false(&delta) {
                    set = dd.or(&set, &delta)?;
                    changed = true;
                }
            }
            seen[i] = set.clone();
            if changed {
                swept = false;
                for &j in &self.clusters[k].dependents {
                    if slot[j] != usize::MAX {
                        todo[slot[j]] = true;
                    }
                }
                dd.sample();
                dd.maybe_gc();
            }
        }
        Ok((set, applications))
    }

    /// States reachable from `from` inside `within` (from ∧ within first);
    /// with `layers`, breadth-first and layered, else chained (`rounds` is
    /// then the number of cluster applications).
    pub(crate) fn forward(
        &self,
        from: &Bdd,
        within: &Bdd,
        layers: bool,
    ) -> Result<Search, DdError> {
        if !layers {
            let (set, rounds) = self.saturate(from, within, Events::All, true)?;
            return Ok(Search {
                set,
                layers: Vec::new(),
                rounds,
            });
        }
        let dd = &self.dd;
        let mut set = dd.and(from, within)?;
        let mut front = set.clone();
        let mut out = Vec::new();
        let mut rounds = 0;
        let f = dd.f();
        while front != f {
            if layers {
                out.push(front.clone());
            }
            rounds += 1;
            let mut new = dd.f();
            for k in 0..self.clusters.len() {
                new = dd.or(&new, &self.image(&front, k)?)?;
            }
            front = dd.and_not(&dd.and(&new, within)?, &set)?;
            set = dd.or(&set, &front)?;
            dd.sample();
        }
        Ok(Search {
            set,
            layers: out,
            rounds,
        })
    }

    /// States inside `within` that reach `target ∧ within` by `which` events;
    /// breadth-first with `layers`, else chained (as [`System::forward`]).
    pub(crate) fn backward(
        &self,
        target: &Bdd,
        within: &Bdd,
        which: Events,
        layers: bool,
    ) -> Result<Search, DdError> {
        if !layers {
            let (set, rounds) = self.saturate(target, within, which, false)?;
            return Ok(Search {
                set,
                layers: Vec::new(),
                rounds,
            });
        }
        let dd = &self.dd;
        let mut set = dd.and(target, within)?;
        let mut front = set.clone();
        let mut out = Vec::new();
        let mut rounds = 0;
        let f = dd.f();
        while front != f {
            if layers {
                out.push(front.clone());
            }
            rounds += 1;
            let mut new = dd.f();
            for k in 0..self.clusters.len() {
                if self.follows(k, which) {
                    new = dd.or(&new, &self.preimage(&front, k)?)?;
                }
            }
            front = dd.and_not(&dd.and(&new, within)?, &set)?;
            set = dd.or(&set, &front)?;
            dd.sample();
        }
        Ok(Search {
            set,
            layers: out,
            rounds,
        })
    }

    /// Where the plants can take an uncontrollable event that a requirement
    /// automaton cannot.
    pub(crate) fn forbidden_uncontrollable(&self) -> Result<Bdd, DdError> {
        let dd = &self.dd;
        let mut bad = dd.f();
        for (e, ev) in self.events.iter().enumerate() {
            if self.alphabet.is_controllable(e as EventId) {
                continue;
            }
            let b = dd.and_not(&ev.plant_enabled, &ev.requirement_enabled)?;
            bad = dd.or(&bad, &b)?;
        }
        Ok(bad)
    }

    /// A shortest string from the initial state to a state of `target`,
    /// read back from forward layers: the events, and the tuple reached.
    pub(crate) fn shortest_to(
        &self,
        layers: &[Bdd],
        target: &Bdd,
        which: Events,
    ) -> Result<Option<Witness>, DdError> {
        let dd = &self.dd;
        let f = dd.f();
        let Some(i) = layers
            .iter()
            .map(|l| dd.and(l, target))
            .position(|x| x.map_or(true, |x| x != f))
        else {
            return Ok(None);
        };
        let hit = dd.and(&layers[i], target)?;
        let reached = self.pick(&hit).expect("the layer meets the target");
        let mut tuple = reached.clone();
        let mut string = Vec::with_capacity(i);
        for j in (0..i).rev() {
            let here = self.state(&tuple)?;
            let mut found = None;
            for e in 0..self.events.len() as EventId {
                if which == Events::Uncontrollable && self.alphabet.is_controllable(e) {
                    continue;
                }
                let pre = self.event_preimage(&here, e, false)?;
                let p = dd.and(&pre, &layers[j])?;
                if p != f {
                    found = Some((e, p));
                    break;
                }
            }
            let (e, p) = found.expect("a state of layer j+1 has a predecessor in layer j");
            string.push(e);
            tuple = self.pick(&p).expect("nonempty");
        }
        string.reverse();
        Ok(Some((string, reached)))
    }

    fn counterexample(&self, string: Vec<EventId>, state: Option<String>) -> Counterexample {
        Counterexample {
            alphabet: self.alphabet.clone(),
            string,
            uncontrollable_event: None,
            state,
            cycle: None,
        }
    }

    /// Forward layers from the initial state inside `within`: layer k holds
    /// the states at distance k.
    pub fn forward_layers(&self, within: &Bdd) -> Result<Vec<Bdd>, DdError> {
        Ok(self.forward(&self.initial, within, true)?.layers)
    }

    /// Layer `k` alone of [`System::forward_layers`] (the states at
    /// distance k from the initial state inside `within`): the search stops
    /// there.
    pub fn forward_layer(&self, within: &Bdd, k: usize) -> Result<Bdd, DdError> {
        let dd = &self.dd;
        let mut set = dd.and(&self.initial, within)?;
        let mut front = set.clone();
        for _ in 0..k {
            if super::dd::is_false(&front) {
                break;
            }
            let mut new = dd.f();
            for c in 0..self.clusters.len() {
                new = dd.or(&new, &self.image(&front, c)?)?;
            }
            front = dd.and_not(&dd.and(&new, within)?, &set)?;
            set = dd.or(&set, &front)?;
            dd.sample();
        }
        Ok(front)
    }

    /// The reachable states of the product of every component, layered.
    pub fn reachable(&self) -> Result<Search, DdError> {
        self.forward(&self.initial, &self.valid, true)
    }

    /// The reachable states of the product of every component, by a
    /// chained search, computed once: the checks of one system share them.
    pub fn reachable_set(&self) -> Result<Bdd, DdError> {
        if let Some(r) = self.reach_memo.get() {
            return Ok(r.clone());
        }
        let r = self.forward(&self.initial, &self.valid, false)?.set;
        Ok(self.reach_memo.get_or_init(|| r).clone())
    }

    /// A shortest string from the initial state to `target` inside
    /// `within`, if `target` has a state: the layers are computed only
    /// then, so a check that holds pays for a chained search alone.
    fn witness(&self, within: &Bdd, target: &Bdd) -> Result<Option<Witness>, DdError> {
        if super::dd::is_false(target) {
            return Ok(None);
        }
        let layers = self.forward_layers(within)?;
        self.shortest_to(&layers, target, Events::All)
    }

    /// Is the requirement automata's behaviour controllable with respect
    /// to the plants (`des::is_controllable` for sets of components)?
    pub fn is_controllable(&self) -> Result<Controllability, SymbolicError> {
        let mut phases = Phases::default();
        let reach = phases.time("reach", || self.reachable_set())?;
        let dd = &self.dd;
        let mut offending_pairs = 0.0;
        let mut disabled_events = Vec::new();
        let mut any = dd.f();
        for (e, ev) in self.events.iter().enumerate() {
            if self.alphabet.is_controllable(e as EventId) {
                continue;
            }
            let b = dd.and(
                &reach,
                &dd.and_not(&ev.plant_enabled, &ev.requirement_enabled)?,
            )?;
            if !super::dd::is_false(&b) {
                offending_pairs += self.count(&b);
                disabled_events.push(self.alphabet.name(e as EventId).to_string());
            }
            any = dd.or(&any, &b)?;
        }
        let counterexample = match self.witness(&self.valid, &any)? {
            None => None,
            Some((string, tuple)) => {
                let u = (0..self.events.len() as EventId).find(|&e| {
                    let ev = &self.events[e as usize];
                    !self.alphabet.is_controllable(e)
                        && self.contains(&ev.plant_enabled, &tuple)
                        && !self.contains(&ev.requirement_enabled, &tuple)
                });
                Some(Counterexample {
                    uncontrollable_event: u,
                    ..self.counterexample(string, Some(self.state_name(&tuple)))
                })
            }
        };
        Ok(Controllability {
            controllable: counterexample.is_none(),
            counterexample,
            offending_pairs,
            disabled_events,
            reachable_states: self.count(&reach),
            phases,
        })
    }

    /// Is the product of every component nonblocking (every reachable
    /// state reaches a marked one)?
    pub fn is_nonblocking(&self) -> Result<Nonblocking, SymbolicError> {
        let mut phases = Phases::default();
        let reach = phases.time("reach", || self.reachable_set())?;
        let co = phases.time("coreach", || {
            self.backward(&self.marked, &reach, Events::All, false)
        })?;
        let blocking = self.dd.and_not(&reach, &co.set)?;
        let counterexample = self
            .witness(&self.valid, &blocking)?
            .map(|(s, t)| self.counterexample(s, Some(self.state_name(&t))));
        Ok(Nonblocking {
            nonblocking: counterexample.is_none(),
            counterexample,
            blocking_states: self.count(&blocking),
            reachable_states: self.count(&reach),
            phases,
        })
    }

    /// Does every reachable state satisfy the state requirements?
    pub fn is_safe(&self) -> Result<Safety, SymbolicError> {
        let reach = self.reachable_set()?;
        let bad = self.dd.and_not(&reach, &self.invariant)?;
        let counterexample = self
            .witness(&self.valid, &bad)?
            .map(|(s, t)| self.counterexample(s, Some(self.state_name(&t))));
        Ok(Safety {
            safe: counterexample.is_none(),
            unsafe_states: self.count(&bad),
            counterexample,
        })
    }

    /// The supremal controllable and nonblocking sublanguage (`des::supcon`
    /// for sets of components), as a predicate and its reachable part.
    pub fn supcon(&self) -> Result<super::Supervisor<'_>, SymbolicError> {
        let dd = &self.dd;
        let mut phases = Phases::default();
        // On the full domain the product's reachable states are not
        // needed: a state removed by either fixpoint is removed because of
        // its successors, and every successor of a reachable state is
        // reachable, so the supervisor's reachable part is the same on
        // both domains (the predicate differs by unreachable states only).
        // CIF synthesises this way; on cluster_tool the reachable states
        // of the product cost most of the time.
        let reach = if self.options.full_domain {
            None
        } else {
            Some(phases.time("reach", || self.forward(&self.initial, &self.valid, false))?)
        };
        let domain = match &reach {
            Some(r) => r.set.clone(),
            None => self.valid.clone(),
        };
        let bad0 = dd.or(&self.forbidden_uncontrollable()?, &dd.not(&self.invariant)?)?;
        let mut good = dd.and_not(&domain, &bad0)?;
        let mut rounds = 0;
        let f = dd.f();
        let t = Instant::now();
        let (mut t_ctrl, mut t_nb) = (0.0, 0.0);
        loop {
            rounds += 1;
            // Controllability: what reaches a removed state by
            // uncontrollable events goes too.
            let t0 = Instant::now();
            let removed = dd.and_not(&domain, &good)?;
            let forced = self.backward(&removed, &domain, Events::Uncontrollable, false)?;
            good = dd.and_not(&good, &forced.set)?;
            t_ctrl += t0.elapsed().as_secs_f64();
            if dd.and(&good, &self.initial)? == f {
                break;
            }
            // Nonblocking: what cannot reach a marked state inside `good` goes.
            let t0 = Instant::now();
            let co = self.backward(&dd.and(&self.marked, &good)?, &good, Events::All, false)?;
            t_nb += t0.elapsed().as_secs_f64();
            if co.set == good {
                break;
            }
            good = co.set;
        }
        let _ = t;
        phases.0.push(("controllability".into(), t_ctrl));
        phases.0.push(("nonblocking".into(), t_nb));
        let sup = phases.time("supervisor reach", || {
            self.forward(&self.initial, &good, false)
        })?;
        let empty_reason = if sup.set == f {
            let reach = match &reach {
                Some(r) => r.set.clone(),
                None => self.forward(&self.initial, &self.valid, false)?.set,
            };
            Some(self.explain_empty(&reach, &bad0)?)
        } else {
            None
        };
        dd.sample();
        Ok(super::Supervisor {
            system: self,
            predicate: good,
            reachable: sup.set,
            rounds,
            product_reachable: reach.map(|r| r.set),
            empty_reason,
            phases,
            ranking: std::cell::OnceCell::new(),
        })
    }

    /// Why supcon is empty, in the explicit engine's words where it can.
    fn explain_empty(&self, reach: &Bdd, bad0: &Bdd) -> Result<String, DdError> {
        let dd = &self.dd;
        let f = dd.f();
        if let Some(g) = self.feedback_without_start.first() {
            return Ok(format!("the specification `{g}` has no initial state"));
        }
        for (r, a) in &self.components {
            if a.initial().is_empty() {
                return Ok(match r {
                    Role::Plant => format!("the plant `{}` has no initial state", a.name),
                    Role::Requirement => {
                        format!("the specification `{}` has no initial state", a.name)
                    }
                });
            }
        }
        if dd.and(reach, &self.marked)? == f {
            return Ok(
                "no marked state is reachable: no state is marked in both plant and specification"
                    .into(),
            );
        }
        // A shortest uncontrollable string from the initial state to a state
        // that must go whatever the supervisor does.
        let unc = self.forward_uncontrollable(reach)?;
        if let Some((string, tuple)) = self.shortest_to(&unc, bad0, Events::Uncontrollable)? {
            let names: Vec<&str> = string.iter().map(|&e| self.alphabet.name(e)).collect();
            let s = if names.is_empty() {
                "at the initial state".to_string()
            } else {
                format!("after the uncontrollable string `{}`", names.join(" "))
            };
            let forbidden = (0..self.events.len() as EventId).find(|&e| {
                let ev = &self.events[e as usize];
                !self.alphabet.is_controllable(e)
                    && self.contains(&ev.plant_enabled, &tuple)
                    && !self.contains(&ev.requirement_enabled, &tuple)
            });
            return Ok(match forbidden {
                Some(u) => format!(
                    "{s} the plant can take the uncontrollable event `{}`, which the specification forbids; the initial state cannot be kept",
                    self.alphabet.name(u)
                ),
                None => format!(
                    "{s} a state requirement is violated (state {}); the initial state cannot be kept",
                    self.state_name(&tuple)
                ),
            });
        }
        Ok("from the initial state no marked state can be reached under control; the initial state cannot be kept".into())
    }

    /// Forward layers from the initial state by uncontrollable events only.
    fn forward_uncontrollable(&self, within: &Bdd) -> Result<Vec<Bdd>, DdError> {
        let dd = &self.dd;
        let mut set = dd.and(&self.initial, within)?;
        let mut front = set.clone();
        let mut out = Vec::new();
        let f = dd.f();
        while front != f {
            out.push(front.clone());
            let mut new = dd.f();
            for k in 0..self.clusters.len() {
                if !self.clusters[k].controllable {
                    new = dd.or(&new, &self.image(&front, k)?)?;
                }
            }
            front = dd.and_not(&dd.and(&new, within)?, &set)?;
            set = dd.or(&set, &front)?;
        }
        Ok(out)
    }
}

/// [`System::is_controllable`]'s answer.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Controllability {
    pub controllable: bool,
    /// A shortest string to a reachable state where a plant can take an
    /// uncontrollable event (`uncontrollable_event`) that a requirement
    /// cannot, with that state.
    pub counterexample: Option<Counterexample>,
    /// Reachable (state, uncontrollable event) pairs that offend.
    pub offending_pairs: f64,
    /// The uncontrollable events some offending pair disables, in the
    /// alphabet's order (what CIF's controllability check lists).
    pub disabled_events: Vec<String>,
    pub reachable_states: f64,
    pub phases: Phases,
}

/// [`System::is_nonblocking`]'s answer.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Nonblocking {
    pub nonblocking: bool,
    /// A shortest string to a reachable state that cannot reach a marked one.
    pub counterexample: Option<Counterexample>,
    pub blocking_states: f64,
    pub reachable_states: f64,
    pub phases: Phases,
}

/// [`System::is_safe`]'s answer.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Safety {
    pub safe: bool,
    /// A shortest string to a reachable state outside the state requirements.
    pub counterexample: Option<Counterexample>,
    pub unsafe_states: f64,
}

/// [`System::compare_with_predicate`]'s answer: how the closed loop of
/// every component (plants ‖ requirement automata) relates to the plants
/// restricted to a predicate's states, on the strings both generate.
#[derive(Clone, Debug, serde::Serialize)]
pub struct LoopRelation {
    /// L equal: at every jointly reached state the two enable the same events.
    pub generated_equal: bool,
    /// Lm equal: computed on the two loops' trim parts when L differs
    /// ([`System::compare_with_predicate`]), where a blocking loop may
    /// still mark the same strings.
    pub marked_equal: bool,
    /// Jointly reached states.
    pub joint_states: f64,
    /// A shortest string after which they differ, and the state; with the
    /// event one enables and the other does not (in `uncontrollable_event`'s
    /// place: the differing event, whatever its kind), or none for marking.
    pub counterexample: Option<Counterexample>,
}

impl System {
    /// Compares L and Lm of two closed loops over the same plants: `self`'s
    /// product of every component (plants ‖ requirements), and the plants
    /// restricted to the states of `predicate` (a function of the plants'
    /// locations only, e.g. a monolithic supervisor imported with
    /// [`System::import`]), whose marked states are the plants'. Both are
    /// deterministic, so the languages are equal exactly when, on every
    /// state both reach by the same string, they enable the same events
    /// (and mark alike).
    pub fn compare_with_predicate(&self, predicate: &Bdd) -> Result<LoopRelation, SymbolicError> {
        let dd = &self.dd;
        // A chained search; the layers only for a counterexample.
        let joint = self.forward(&self.initial, predicate, false)?;
        let (plant_marked, req_marked) = (&self.plant_marked, &self.requirement_marked);
        let mut differ = dd.f();
        for (e, ev) in self.events.iter().enumerate() {
            let in_predicate = self.event_preimage(predicate, e as EventId, true)?;
            let mono = dd.and(&ev.plant_enabled, &in_predicate)?;
            let modular = dd.and(&ev.plant_enabled, &ev.requirement_enabled)?;
            let one = dd.or(&dd.and_not(&mono, &modular)?, &dd.and_not(&modular, &mono)?)?;
            differ = dd.or(&differ, &dd.and(&joint.set, &one)?)?;
        }
        let generated_equal = super::dd::is_false(&differ);
        let marks_differ = dd.and(&joint.set, &dd.and_not(plant_marked, req_marked)?)?;
        let marked_equal = if generated_equal {
            super::dd::is_false(&marks_differ)
        } else {
            self.trim_marked_equal(predicate)?
        };
        let target = if generated_equal {
            &marks_differ
        } else {
            &differ
        };
        let layers = if super::dd::is_false(target) {
            Vec::new()
        } else {
            self.forward(&self.initial, predicate, true)?.layers
        };
        let counterexample = match self.shortest_to(&layers, target, Events::All)? {
            None => None,
            Some((string, tuple)) => {
                let event = (!generated_equal).then(|| {
                    (0..self.events.len() as EventId)
                        .find(|&e| {
                            let ev = &self.events[e as usize];
                            let en = self.contains(&ev.plant_enabled, &tuple);
                            let next_in = self
                                .event_preimage(predicate, e, true)
                                .is_ok_and(|p| self.contains(&p, &tuple));
                            en && (next_in != self.contains(&ev.requirement_enabled, &tuple))
                        })
                        .expect("a differing state has a differing event")
                });
                Some(Counterexample {
                    uncontrollable_event: event,
                    ..self.counterexample(string, Some(self.state_name(&tuple)))
                })
            }
        };
        Ok(LoopRelation {
            generated_equal,
            marked_equal,
            joint_states: self.count(&joint.set),
            counterexample,
        })
    }

    /// Lm of the two closed loops of [`System::compare_with_predicate`]
    /// when their L differ: Lm is the marked language of the trim part
    /// (the states that can reach a marked one), and two deterministic
    /// trim automata mark the same strings exactly when they generate the
    /// same ones and mark alike where both are. So the comparison of L is
    /// made again on the trim parts: this closed loop's coreachable states
    /// (its own relations), the predicate's (the plants' relations inside
    /// it, to the plants' marked states).
    fn trim_marked_equal(&self, predicate: &Bdd) -> Result<bool, SymbolicError> {
        let dd = &self.dd;
        let co_a = self
            .backward(&self.marked, &self.valid, Events::All, false)?
            .set;
        // The plants' relations per cluster: the predicate's loop moves by
        // the plants alone.
        let mut parts: BTreeMap<usize, Bdd> = BTreeMap::new();
        for ev in &self.events {
            let r = match parts.remove(&ev.cluster) {
                Some(r) => dd.or(&r, &ev.plant_relation)?,
                None => ev.plant_relation.clone(),
            };
            parts.insert(ev.cluster, r);
        }
        let mut co_b = dd.and(&self.plant_marked, predicate)?;
        loop {
            let mut next = co_b.clone();
            for (&k, rel) in &parts {
                let c = &self.clusters[k];
                let p = dd.rename(&co_b, &c.to_next)?;
                let pre = dd.and_exists(&p, rel, &c.cube_next)?;
                next = dd.or(&next, &dd.and(&pre, predicate)?)?;
            }
            if next == co_b {
                break;
            }
            co_b = next;
            dd.sample();
        }
        let f = dd.f();
        let starts_a = dd.and(&self.initial, &co_a)? != f;
        let starts_b = dd.and(&self.initial, &co_b)? != f;
        if starts_a != starts_b {
            return Ok(false);
        }
        if !starts_a {
            return Ok(true);
        }
        let both = dd.and(&co_a, &co_b)?;
        let joint = self.forward(&self.initial, &both, false)?.set;
        for (e, ev) in self.events.iter().enumerate() {
            let a = self.event_preimage(&co_a, e as EventId, false)?;
            let b = self.event_preimage(&co_b, e as EventId, true)?;
            let one = dd.or(&dd.and_not(&a, &b)?, &dd.and_not(&b, &a)?)?;
            if dd.and(&joint, &dd.and(&ev.plant_enabled, &one)?)? != f {
                return Ok(false);
            }
        }
        let marks_differ = dd.and_not(&self.plant_marked, &self.requirement_marked)?;
        Ok(dd.and(&joint, &marks_differ)? == f)
    }
}
