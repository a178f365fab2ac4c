//! A formation's monolithic supervisor on the symbolic engine as the
//! supervisor of team runs: the move rule of [`super::policy`] computed on
//! decision diagrams, without building the joint plant or the closed loop
//! (`supervisor S = supcon(V, engine = symbolic);`, docs/formation.md).
//!
//! Ranks. The same attractor as `policy::ranks`, over the controlled
//! behaviour R (the supervisor's reachable states), restricted to the
//! states after placement D (no follower at `U`):
//!
//! - rank 0: the targets, the marked states of R where every follower is at
//!   rest in ring 1 and may hold;
//! - rank r + 1, for the states of D without a rank ≤ r: those with a
//!   command (an exit label other than C0) into rank r, and those where
//!   waiting is safe: some follower in transit, every follower at rest may
//!   hold (its C0 allowed), and every follower in transit has its crossing
//!   allowed and leading to a rank ≤ r. A follower's crossing is its one
//!   observation event (a transit `T[s>t]` has exactly one, `O[t]`), so
//!   "allowed and into ranks ≤ r" is a preimage of the ranked set, grown
//!   layer by layer; and a state can become a waiting state of rank r + 1
//!   only through a crossing into rank r, so each round tests only those.
//!
//! Each layer is a BDD; the layers and R are then written out as one
//! node table ([`crate::symbolic::NodeTable`]) and the manager is dropped:
//! [`SymbolicTeam`] is plain data, and the rule is evaluated at a concrete
//! joint state by membership tests — the state's rank, and for each
//! follower and label the rank of the command's successor (the interlock
//! and the follower's plant stepped explicitly, the successor kept only
//! when it is in R: exactly when the closed loop allows the command). The
//! choice is `TeamPolicy`'s: the command whose target has the smallest
//! rank below the state's (ties: first follower, then first label in
//! `Label::ALL`), else wait. tests/it/symbolic_team.rs compares the two on
//! every reachable joint state of formation3's explicit closed loop.

use super::policy::MoveRule;
use super::simulate::JointSupervisor;
use super::team::FormationModel;
use crate::des::{Automaton, EventId, StateId};
use crate::hybrid::geometry::Label;
use crate::hybrid::plant_model::{PlantEvent, PlantState};
use crate::symbolic::dd::Bdd;
use crate::symbolic::{self, NodeTable, Options, Predicate, SupconStats, SymbolicError, System};

/// The symbolic supervisor while its manager lives: what checks need.
pub struct Live {
    pub system: System,
    parts: symbolic::supervisor::Parts,
}

impl Live {
    /// Encodes the formation's monolithic problem (`super::symbolic::problem`)
    /// and synthesises it.
    pub fn synthesise(model: &FormationModel, options: Options) -> Result<Live, SymbolicError> {
        let system = System::new(&super::symbolic::problem(model), options)?;
        let parts = system.supcon()?.into_parts();
        Ok(Live { system, parts })
    }

    /// The supervisor, to query.
    pub fn supervisor(&self) -> symbolic::Supervisor<'_> {
        symbolic::Supervisor::from_parts(&self.system, self.parts.clone())
    }
}

/// The figures of a symbolic team supervisor (for notes and checks).
#[derive(Clone, Debug)]
pub struct TeamFigures {
    pub stats: SupconStats,
    /// Placements (one region per follower) the supervisor admits.
    pub admitted: f64,
    /// Joint states of the controlled behaviour after placement, and of
    /// those, the ranked ones.
    pub placed: f64,
    pub ranked: f64,
    /// Admitted placements without a rank: the rule cannot bring the team
    /// to its formation from them.
    pub unranked_admitted: f64,
    /// The first such placement (least in the variable order), as the
    /// followers' local states.
    pub first_unranked: Option<Vec<StateId>>,
    /// The largest rank of an admitted placement: no run under the rule
    /// takes more events to the formation.
    pub longest: u32,
    /// Why the supervisor is empty, when it is.
    pub empty_reason: Option<String>,
    /// Seconds to compute the ranks.
    pub rank_seconds: f64,
}

/// The symbolic supervisor of a formation with its move rule, as plain data
/// (module header).
pub struct SymbolicTeam {
    /// Per follower its plant, and the interlock (the last component).
    plants: Vec<Automaton>,
    seq: Automaton,
    /// `seq_event[k][e]`: the interlock's id of follower k's plant event e.
    seq_event: Vec<Vec<Option<EventId>>>,
    /// Per follower, its commands other than C0 in `Label::ALL` order:
    /// (label, plant event).
    commands: Vec<Vec<(Label, EventId)>>,
    table: NodeTable,
    /// Per manager variable: the component and bit it reads.
    vars: Vec<Option<(usize, u32)>>,
    pub figures: TeamFigures,
}

/// One follower's local states by meaning, as BDDs.
struct Kinds {
    unplaced: Bdd,
    rest: Bdd,
    transit: Bdd,
    ring1: Bdd,
}

fn kinds(sys: &System, model: &FormationModel, k: usize) -> Result<Kinds, SymbolicError> {
    let states = |f: &dyn Fn(PlantState) -> bool| -> Vec<StateId> {
        model.plants[k]
            .plant
            .states
            .iter()
            .enumerate()
            .filter(|&(_, &s)| f(s))
            .map(|(x, _)| x as StateId)
            .collect()
    };
    let set = |states: Vec<StateId>| {
        sys.predicate_bdd(&Predicate::In {
            component: k,
            states,
        })
    };
    Ok(Kinds {
        unplaced: set(states(&|s| s == PlantState::Unplaced))?,
        rest: set(states(&|s| matches!(s, PlantState::Rest(_))))?,
        transit: set(states(&|s| s.is_moving()))?,
        ring1: set(states(&|s| matches!(s, PlantState::Rest(r) if r.i == 1)))?,
    })
}

/// The union events of follower k whose meaning passes `f`.
fn events_of(
    sys: &System,
    model: &FormationModel,
    k: usize,
    f: impl Fn(PlantEvent) -> bool,
) -> Vec<EventId> {
    let fp = &model.plants[k];
    fp.automaton()
        .alphabet()
        .iter()
        .filter(|&(id, _)| f(fp.event(id)))
        .filter_map(|(_, e)| sys.alphabet().get(&e.name))
        .collect()
}

/// The rank layers of the module header, inside the supervisor's reachable
/// states `reach`: layer r holds the states of rank r.
pub fn rank_layers(
    model: &FormationModel,
    sys: &System,
    reach: &Bdd,
) -> Result<Vec<Bdd>, SymbolicError> {
    let dd = sys.dd();
    let n = model.len();
    let ks: Vec<Kinds> = (0..n)
        .map(|k| kinds(sys, model, k))
        .collect::<Result<_, _>>()?;
    let mut placed = reach.clone();
    let mut hold = dd.t();
    let mut moving = dd.f();
    let mut ring1 = dd.t();
    let mut commands = Vec::with_capacity(n);
    let mut observations = Vec::with_capacity(n);
    for (k, kd) in ks.iter().enumerate() {
        placed = dd.and_not(&placed, &kd.unplaced)?;
        // C0 is a self-loop of every rest state (`team::follower_plant`):
        // its preimage of R inside R is where the closed loop allows it.
        let c0 = sys.event_group(&events_of(sys, model, k, |e| {
            e == PlantEvent::Command(Label::C0)
        }))?;
        let may_hold = sys.group_preimage(reach, &c0)?;
        hold = dd.and(&hold, &dd.or(&dd.not(&kd.rest)?, &may_hold)?)?;
        moving = dd.or(&moving, &kd.transit)?;
        ring1 = dd.and(&ring1, &kd.ring1)?;
        commands.push(sys.event_group(&events_of(
            sys,
            model,
            k,
            |e| matches!(e, PlantEvent::Command(l) if l != Label::C0),
        ))?);
        observations.push(sys.event_group(&events_of(sys, model, k, |e| {
            matches!(e, PlantEvent::Observe(_))
        }))?);
    }
    let hold = dd.and(&placed, &hold)?;
    let target = dd.and(&dd.and(&hold, sys.marked())?, &ring1)?;
    // Waiting is possible where someone moves and everyone at rest holds.
    let may_wait = dd.and(&hold, &moving)?;
    let mut unranked = dd.and_not(&placed, &target)?;
    let mut layers = vec![target.clone()];
    let mut last = target;
    // Per follower: the states whose crossing (if in transit) is allowed
    // and leads into the ranked set, grown with each layer (a preimage of
    // a union is the union of the preimages).
    let mut crossing_ok: Vec<Bdd> = vec![dd.f(); n];
    loop {
        let mut by_command = dd.f();
        for group in &commands {
            by_command = dd.or(&by_command, &sys.group_preimage(&last, group)?)?;
        }
        // Waiting becomes safe only where some crossing newly leads into
        // the ranked set: the candidates, tested on every follower.
        let mut candidates = dd.f();
        for k in 0..n {
            let pre = sys.group_preimage(&last, &observations[k])?;
            candidates = dd.or(&candidates, &pre)?;
            crossing_ok[k] = dd.or(&crossing_ok[k], &pre)?;
        }
        let mut wait = dd.and(&dd.and(&candidates, &unranked)?, &may_wait)?;
        for k in 0..n {
            let bad = dd.and_not(&dd.and(&wait, &ks[k].transit)?, &crossing_ok[k])?;
            wait = dd.and_not(&wait, &bad)?;
        }
        let new = dd.or(&dd.and(&by_command, &unranked)?, &wait)?;
        if symbolic::dd::is_false(&new) {
            break;
        }
        unranked = dd.and_not(&unranked, &new)?;
        layers.push(new.clone());
        last = new;
        dd.sample();
        dd.maybe_gc();
    }
    Ok(layers)
}

impl SymbolicTeam {
    /// The supervisor of `live` with its ranks, written out as plain data.
    pub fn new(model: &FormationModel, live: &Live) -> Result<SymbolicTeam, SymbolicError> {
        let sys = &live.system;
        let sup = live.supervisor();
        let dd = sys.dd();
        let t = std::time::Instant::now();
        let layers = rank_layers(model, sys, &sup.reachable)?;
        let rank_seconds = t.elapsed().as_secs_f64();
        let n = model.len();
        let admitted = sys.forward_layer(&sup.reachable, n)?;
        let mut ranked = dd.f();
        let mut longest = 0;
        for (r, l) in layers.iter().enumerate() {
            ranked = dd.or(&ranked, l)?;
            if !symbolic::dd::is_false(&dd.and(l, &admitted)?) {
                longest = r as u32;
            }
        }
        let unranked = dd.and_not(&admitted, &ranked)?;
        let mut placed = sup.reachable.clone();
        for k in 0..n {
            placed = dd.and_not(&placed, &kinds(sys, model, k)?.unplaced)?;
        }
        let figures = TeamFigures {
            stats: sup.stats(),
            admitted: sys.count(&admitted),
            placed: sys.count(&placed),
            ranked: sys.count(&ranked),
            unranked_admitted: sys.count(&unranked),
            first_unranked: sys.pick(&unranked).map(|mut t| {
                t.truncate(n);
                t
            }),
            longest,
            empty_reason: sup.empty_reason.clone(),
            rank_seconds,
        };
        let mut roots = vec![sup.reachable.clone()];
        roots.extend(layers);
        let table = dd.table_of(&roots);
        let comps = sys.components();
        let seq = comps[n].1.clone();
        let plants: Vec<Automaton> = (0..n).map(|k| comps[k].1.clone()).collect();
        let seq_event = (0..n)
            .map(|k| {
                let a = model.plants[k].automaton();
                a.alphabet()
                    .iter()
                    .map(|(_, e)| seq.alphabet().get(&e.name))
                    .collect()
            })
            .collect();
        let commands = (0..n)
            .map(|k| {
                let fp = &model.plants[k];
                Label::ALL
                    .iter()
                    .filter(|&&l| l != Label::C0)
                    .filter_map(|&l| Some((l, fp.plant.event(PlantEvent::Command(l))?)))
                    .collect()
            })
            .collect();
        Ok(SymbolicTeam {
            plants,
            seq,
            seq_event,
            commands,
            table,
            vars: sys.table_vars(),
            figures,
        })
    }

    /// Root `root`'s function at the joint state `tuple` (followers, then
    /// the interlock).
    fn eval(&self, root: usize, tuple: &[StateId]) -> bool {
        let mut id = self.table.roots[root];
        while id > 1 {
            let node = self.table.nodes[id as usize - 2];
            let (c, shift) = self.vars[node.var as usize].expect("a table over current bits");
            id = if (tuple[c] >> shift) & 1 == 1 {
                node.hi
            } else {
                node.lo
            };
        }
        id == 1
    }

    /// Is `tuple` a state of the controlled behaviour?
    pub fn contains(&self, tuple: &[StateId]) -> bool {
        self.eval(0, tuple)
    }

    /// The rank of a state of the controlled behaviour, `None` without one.
    pub fn rank(&self, tuple: &[StateId]) -> Option<usize> {
        (1..self.table.roots.len())
            .find(|&r| self.eval(r, tuple))
            .map(|r| r - 1)
    }

    /// How many rank layers there are.
    pub fn layers(&self) -> usize {
        self.table.roots.len() - 1
    }

    /// The state after follower k's plant event `e` at `tuple`, when the
    /// closed loop allows it.
    pub fn step(&self, tuple: &[StateId], k: usize, e: EventId) -> Option<Vec<StateId>> {
        let n = self.plants.len();
        let mut next = tuple.to_vec();
        next[k] = self.plants[k].successor(tuple[k], e)?;
        if let Some(se) = self.seq_event[k][e as usize] {
            next[n] = self.seq.successor(tuple[n], se)?;
        }
        self.contains(&next).then_some(next)
    }

    /// The joint state of the followers' local states `locals`: the
    /// interlock's state is the one that puts it in the controlled
    /// behaviour (a function of the locals: the interlock follows the
    /// followers' plants), `None` when there is none.
    pub fn joint(&self, locals: &[StateId]) -> Option<Vec<StateId>> {
        let mut t = locals.to_vec();
        t.push(0);
        let n = locals.len();
        (0..self.seq.num_states() as StateId).find_map(|s| {
            t[n] = s;
            self.contains(&t).then(|| t.clone())
        })
    }

    /// The table's size in nodes (for reports).
    pub fn table_nodes(&self) -> usize {
        self.table.nodes.len()
    }
}

impl MoveRule for SymbolicTeam {
    fn decide(&self, locals: &[StateId]) -> Option<(usize, Label)> {
        let x = self.joint(locals)?;
        let r = self.rank(&x)?;
        if r == 0 {
            return None;
        }
        let mut best: Option<(usize, usize, usize, Label)> = None;
        for (k, cmds) in self.commands.iter().enumerate() {
            for (order, &(label, e)) in cmds.iter().enumerate() {
                let Some(y) = self.step(&x, k, e) else {
                    continue;
                };
                let ry = self.rank(&y).unwrap_or(usize::MAX);
                let key = (ry, k, order, label);
                if best.is_none_or(|b| (key.0, key.1, key.2) < (b.0, b.1, b.2)) {
                    best = Some(key);
                }
            }
        }
        best.filter(|b| b.0 < r).map(|b| (b.1, b.3))
    }
}

impl JointSupervisor for SymbolicTeam {
    fn start(&self) -> Option<Vec<StateId>> {
        let mut t: Vec<StateId> = self
            .plants
            .iter()
            .map(|a| a.initial().first().copied())
            .collect::<Option<_>>()?;
        t.push(*self.seq.initial().first()?);
        self.contains(&t).then_some(t)
    }

    fn after(&self, s: &[StateId], k: usize, e: EventId) -> Option<Vec<StateId>> {
        self.step(s, k, e)
    }
}
