//! The team's choice rule: which follower moves, and under which
//! controller, decided from the modular supervisor's modules alone, so that
//! the generated per-follower controllers (`emit::team_rust`) can make the
//! same choice as the simulator without the joint supervisor.
//!
//! The rule (docs/formation.md, "Choosing the moves"):
//! - every module (S_k of one follower, S_kl of a conflicting pair) is
//!   stepped on the events of its own alphabet; an event is enabled when
//!   every module whose alphabet holds it has a transition on it;
//! - each follower's own module S_k carries a rank: the number of events
//!   from each of its states to a marked one (ring 1 with nobody of S_k's
//!   interlock moving), by a backward breadth-first search in S_k;
//! - a holding follower k may move under the exit label whose successor in
//!   S_k has the smallest rank, strictly below the rank of S_k's current
//!   state, among the labels every sharing module enables; ties go to the
//!   first label in `Label::ALL` order;
//! - the followers are asked in follower order (a fixed priority); under
//!   one move at a time the first that has such a move takes it and the
//!   others hold, under concurrent moves each holding follower is asked once.
//!
//! Every command lowers the mover's rank and its observation lowers it
//! again, so a run takes finitely many commands.

use super::synth::Modules;
use crate::des::automaton::Reverse;
use crate::des::{Automaton, BitSet, StateId};
use crate::hybrid::geometry::Label;

/// The modules with their ranks and each follower's own module.
pub struct TeamChoice<'a> {
    pub modules: Vec<&'a Automaton>,
    /// `members[m]`: the followers module `m` watches.
    pub members: Vec<Vec<usize>>,
    /// `own[k]`: the index of follower k's own module S_k.
    pub own: Vec<usize>,
    /// `rank[m][x]`: events from state `x` of module `m` to a marked state
    /// (`u32::MAX` when none is reachable).
    pub rank: Vec<Vec<u32>>,
}

/// Events from every state to a marked one (backward BFS).
pub fn distance_to_marked(sup: &Automaton) -> Vec<u32> {
    let n = sup.num_states();
    let rev = Reverse::new(sup);
    let mut dist = vec![u32::MAX; n];
    let mut seen = BitSet::new(n);
    let mut queue = std::collections::VecDeque::new();
    for x in sup.marked_states() {
        seen.insert(x as usize);
        dist[x as usize] = 0;
        queue.push_back(x);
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

impl<'a> TeamChoice<'a> {
    /// The rule over `modules` for `n` followers (every follower has its
    /// own module; `synth::modules` builds them first, in follower order).
    pub fn new(modules: &'a Modules, n: usize) -> Self {
        let own = (0..n)
            .map(|k| {
                modules
                    .modules
                    .iter()
                    .position(|m| m.members == [k])
                    .expect("synth::modules builds one module per follower")
            })
            .collect();
        TeamChoice {
            modules: modules.modules.iter().map(|m| &m.supervisor).collect(),
            members: modules.modules.iter().map(|m| m.members.clone()).collect(),
            own,
            rank: modules
                .modules
                .iter()
                .map(|m| distance_to_marked(&m.supervisor))
                .collect(),
        }
    }

    /// Every module's initial state (`None` when one is empty).
    pub fn initial(&self) -> Option<Vec<StateId>> {
        self.modules
            .iter()
            .map(|m| m.initial().first().copied())
            .collect()
    }

    /// The modules' states after `event`, or `None` when a module whose
    /// alphabet holds it refuses it. Modules without the event keep theirs.
    pub fn step(&self, states: &[StateId], event: &str) -> Option<Vec<StateId>> {
        self.modules
            .iter()
            .zip(states)
            .map(|(m, &x)| match m.alphabet().get(event) {
                Some(e) => m.successor(x, e),
                None => Some(x),
            })
            .collect()
    }

    /// Follower k's move (module header), among the labels `also` admits.
    pub fn choose(
        &self,
        states: &[StateId],
        k: usize,
        name: &str,
        also: impl Fn(&str) -> bool,
    ) -> Option<Label> {
        let m = self.own[k];
        let here = self.rank[m][states[m] as usize];
        let mut best: Option<(u32, Label)> = None;
        for l in &Label::ALL[1..] {
            let ev = format!("{name}.{}", l.event_name());
            let Some(next) = self.step(states, &ev) else {
                continue;
            };
            let r = self.rank[m][next[m] as usize];
            if r < here && best.is_none_or(|b| r < b.0) && also(&ev) {
                best = Some((r, *l));
            }
        }
        best.map(|b| b.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::des::AutomatonBuilder;

    #[test]
    fn the_rank_counts_events_to_the_nearest_marked_state() {
        // a -x-> b -x-> c (marked), a -y-> c, d has no way to a marked state.
        let mut b = AutomatonBuilder::new("S");
        let (x, y) = (b.add_event("x", true), b.add_event("y", true));
        let s: Vec<StateId> = ["a", "b", "c", "d"].iter().map(|n| b.state(n)).collect();
        b.set_initial(s[0]);
        b.set_marked(s[2]);
        b.add_transition(s[0], x, s[1]);
        b.add_transition(s[1], x, s[2]);
        b.add_transition(s[0], y, s[2]);
        b.add_transition(s[3], x, s[0]);
        let a = b.build();
        assert_eq!(distance_to_marked(&a), vec![1, 1, 0, 2]);
        let mut b = AutomatonBuilder::new("T");
        let s0 = b.state("a");
        let s1 = b.state("b");
        b.set_initial(s0);
        b.set_marked(s0);
        let e = b.add_event("x", true);
        b.add_transition(s1, e, s1);
        assert_eq!(distance_to_marked(&b.build()), vec![0, u32::MAX]);
    }
}
