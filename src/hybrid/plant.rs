//! The DES plant derived from a certified design (Sec. 5.2), its refinement
//! by state classes (Sec. 5.3), the leader-modified plant (Sec. 6.2,
//! Fig. 17) and the check of a supervisor against every leader position.
//!
//! G has states R\[i,j\] and d\[i,j\], all detection states initial and the
//! ring-1 region states marked. A controller label appears as a transition
//! R\[i,j\] −C→ … only where its certificate is feasible, so the plant never
//! promises a move the continuous layer cannot make. C_θ^± wrap around the
//! circle both ways (the notes' correction of the paper's transition list).
//!
//! The refined plant G_ref is a quotient; it over-approximates G in general
//! (L(G) ⊆ L(G_ref)), so [`refinement_relation`] computes the relation with
//! `des::language` instead of assuming equality, and everything that matters
//! to the user is verified on G itself.
//!
//! The leader plant. The leader sits at a fixed point of the relative frame,
//! in region L = R\[k,l\]. Its construction here:
//! - for every region R\[i,j\] whose inward neighbour R\[i−1,j\] is L, the
//!   observation no longer leads straight to R\[i,j\]: d\[i,j\] −O\[i,j\]→
//!   b\[i,j\] −Ob→ R\[i,j\], where b\[i,j\] ("leader ahead") enables nothing
//!   but the uncontrollable Ob. The detector knows the leader's position, so
//!   the warning comes with the observation, before the supervisor can issue
//!   the next command; a supervisor therefore always sees Ob in that
//!   situation and never races it;
//! - d\[k,l\] is not initial (the follower does not start inside the
//!   leader's region); R\[k,l\] and d\[k,l\] stay in the plant with all
//!   their transitions, so that entering the leader's region remains
//!   possible in the plant and a supervisor that allows it is caught.
//!
//! "Enters the leader's region" means reaching d\[k,l\] (a command that
//! drives the follower into L) or R\[k,l\]. A leader exactly on a region
//! boundary lies in every region whose closed set contains its point
//! ([`Partition::regions_containing`]: two on an edge, up to four at a
//! vertex, all of ring 1 at the origin); [`leader_plant_in`] and
//! [`verify_closed_loop_avoiding`] then forbid all of them, since the
//! follower touching the leader's point from either side is a collision.
//!
//! The closed-loop check ([`verify_closed_loop`]). The notes require that
//! the follower reaches ring 1 and stays there. Controllability,
//! nonblocking and livelock freedom say that every run can and does reach
//! ring 1; two more checks say it gets there under control and stays:
//! every reachable region state has a controller enabled (otherwise the
//! continuous layer has no vector field), and no transition leaves ring 1
//! (R\[1,j\], d\[1,j\]) once the follower is in it (moving between ring-1
//! regions is allowed). All of them test the plant component of a product
//! state by its id, so they cannot pass by a name that failed to match.

use serde::Serialize;
use std::collections::BTreeMap;

use super::certificate::CertificateTable;
use super::geometry::{HybridDesign, Label, Partition, Region};
use super::plant_model::{PlantBuilder, PlantEvent, PlantModel, PlantState};
use crate::des::{
    self, Automaton, AutomatonBuilder, BitSet, Counterexample, LanguageRelation, StateId,
};
use crate::diagnostics::Diagnostic;

pub use super::plant_model::OB;

/// Why a refinement could not be built.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PlantError {
    #[error("state class `{class}` names state `{state}`, which the plant `{plant}` does not have")]
    UnknownState {
        class: String,
        state: String,
        plant: String,
    },
    #[error("state `{state}` is in both class `{first}` and class `{second}`")]
    OverlappingClasses {
        state: String,
        first: String,
        second: String,
    },
    #[error("state `{state}` of the plant `{plant}` is in no class")]
    UncoveredState { state: String, plant: String },
    #[error("state class `{class}` is empty")]
    EmptyClass { class: String },
    #[error("two state classes are both called `{class}`")]
    DuplicateClass { class: String },
}

impl PlantError {
    pub fn to_diagnostic(&self) -> Diagnostic {
        Diagnostic::error(self.to_string())
            .with_hint("the classes of a refinement must cover every plant state exactly once")
    }
}

/// A plant builder over the events every plant of partition `p` has, in a
/// fixed order: the five labels, then `O[i,j]` in ring-major order.
fn builder_with_events(name: &str, p: &Partition) -> PlantBuilder {
    let mut b = PlantBuilder::new(name, "");
    // All five controllable events are always in the alphabet, so that a
    // specification mentioning a label the design lacks still shares it
    // with the plant (and the plant simply never takes it).
    for l in Label::ALL {
        b.event(PlantEvent::Command(l));
    }
    for r in p.regions() {
        b.event(PlantEvent::Observe(r));
    }
    b
}

/// The target of `label` from `region`, when the label is defined there.
pub fn label_target(p: &Partition, region: Region, label: Label) -> Option<Region> {
    match label.exit_edge() {
        None => Some(region),
        Some(e) => label
            .defined_in(p, region)
            .then(|| p.neighbour(region, e))
            .flatten(),
    }
}

/// Adds R\[i,j\] and d\[i,j\] for every region (all R first, then all d, in
/// ring-major order) and the controllable transitions of feasible labels.
fn add_regions_and_commands(
    b: &mut PlantBuilder,
    design: &HybridDesign,
    certs: &CertificateTable,
) -> (Vec<StateId>, Vec<StateId>) {
    let p = &design.partition;
    let regions: Vec<Region> = p.regions().collect();
    let rs: Vec<StateId> = regions
        .iter()
        .map(|&r| b.state(PlantState::Rest(r)))
        .collect();
    let ds: Vec<StateId> = regions
        .iter()
        .map(|&r| b.state(PlantState::Detect(r)))
        .collect();
    let index = |r: Region| (r.i - 1) * p.sectors() + (r.j - 1);
    for (k, &region) in regions.iter().enumerate() {
        for label in Label::ALL {
            if !certs.feasible(region, label) {
                continue;
            }
            let Some(target) = label_target(p, region, label) else {
                continue;
            };
            let to = if label == Label::C0 {
                rs[k]
            } else {
                ds[index(target)]
            };
            b.transition(rs[k], PlantEvent::Command(label), to);
        }
        if region.i == 1 {
            b.set_marked(rs[k]);
        }
    }
    (rs, ds)
}

/// The plant G of Sec. 5.2 with the notes' corrections (see the module header).
pub fn derive_plant(design: &HybridDesign, certs: &CertificateTable) -> PlantModel {
    let p = &design.partition;
    let mut b = builder_with_events("G", p);
    let (rs, ds) = add_regions_and_commands(&mut b, design, certs);
    for (k, region) in p.regions().enumerate() {
        b.transition(ds[k], PlantEvent::Observe(region), rs[k]);
        b.set_initial(ds[k]);
    }
    b.build()
}

/// The leader-modified plant for a leader in region `leader` (construction
/// in the module header).
pub fn leader_plant(design: &HybridDesign, certs: &CertificateTable, leader: Region) -> PlantModel {
    leader_plant_in(design, certs, &[leader])
}

/// The leader-modified plant for a leader occupying every region of
/// `leader`: a leader exactly on a boundary lies in all the regions that
/// contain its point ([`Partition::regions_containing`]), and the follower
/// must enter none of them. The construction of the module header is
/// applied to each: Ob warns whenever the next inward region is one of
/// them, and none of their detection states is initial.
pub fn leader_plant_in(
    design: &HybridDesign,
    certs: &CertificateTable,
    leader: &[Region],
) -> PlantModel {
    let p = &design.partition;
    let name = leader
        .iter()
        .map(|r| r.to_string())
        .collect::<Vec<_>>()
        .join("+");
    let mut b = builder_with_events(&format!("G_leader{name}"), p);
    b.event(PlantEvent::LeaderWarning);
    let (rs, ds) = add_regions_and_commands(&mut b, design, certs);
    for (k, region) in p.regions().enumerate() {
        let leader_ahead = region.i > 1
            && leader.contains(&Region {
                i: region.i - 1,
                j: region.j,
            });
        if leader_ahead {
            let warn = b.state(PlantState::LeaderAhead(region));
            b.transition(ds[k], PlantEvent::Observe(region), warn);
            b.transition(warn, PlantEvent::LeaderWarning, rs[k]);
        } else {
            b.transition(ds[k], PlantEvent::Observe(region), rs[k]);
        }
        if !leader.contains(&region) {
            b.set_initial(ds[k]);
        }
    }
    b.build()
}

/// The paper's default state classes (Sec. 5.3): the final ring R\[1,*\],
/// the last ring R\[n_r−1,*\], the middle rings, and all detection states.
/// Empty classes (fewer than three rings) are left out.
pub fn paper_classes(p: &Partition) -> Vec<(String, Vec<String>)> {
    let n = p.rings();
    let ring = |i: usize| -> Vec<String> {
        (1..=p.sectors())
            .map(|j| Region { i, j }.state_name())
            .collect()
    };
    let mut classes = vec![("R_final".to_string(), ring(1))];
    let middle: Vec<String> = (2..n).flat_map(ring).collect();
    if !middle.is_empty() {
        classes.push(("R_middle".to_string(), middle));
    }
    if n > 1 {
        classes.push(("R_last".to_string(), ring(n)));
    }
    classes.push((
        "d".to_string(),
        p.regions().map(|r| r.detection_name()).collect(),
    ));
    classes
}

/// The quotient of `g` by named state classes: one state per class, a
/// transition between classes for every transition between members,
/// initial (marked) when some member is. Every state must be in exactly
/// one class.
pub fn refine(g: &Automaton, classes: &[(String, Vec<String>)]) -> Result<Automaton, PlantError> {
    let mut class_of: Vec<Option<usize>> = vec![None; g.num_states()];
    let mut seen_names = BTreeMap::new();
    // One index of the names (`find_state` scans, which made this quadratic).
    let by_name: rustc_hash::FxHashMap<String, StateId> = (0..g.num_states() as StateId)
        .map(|x| (g.state_name(x), x))
        .collect();
    for (c, (name, members)) in classes.iter().enumerate() {
        if seen_names.insert(name.clone(), c).is_some() {
            return Err(PlantError::DuplicateClass {
                class: name.clone(),
            });
        }
        if members.is_empty() {
            return Err(PlantError::EmptyClass {
                class: name.clone(),
            });
        }
        for m in members {
            let x = by_name
                .get(m)
                .copied()
                .ok_or_else(|| PlantError::UnknownState {
                    class: name.clone(),
                    state: m.clone(),
                    plant: g.name.clone(),
                })?;
            if let Some(prev) = class_of[x as usize]
                && prev != c
            {
                return Err(PlantError::OverlappingClasses {
                    state: m.clone(),
                    first: classes[prev].0.clone(),
                    second: name.clone(),
                });
            }
            class_of[x as usize] = Some(c);
        }
    }
    if let Some(x) = class_of.iter().position(|c| c.is_none()) {
        return Err(PlantError::UncoveredState {
            state: g.state_name(x as StateId),
            plant: g.name.clone(),
        });
    }
    let mut b = AutomatonBuilder::from_parts(
        format!("{}_ref", g.name),
        g.alphabet_arc().clone(),
        Vec::new(),
        0,
    );
    let ids: Vec<StateId> = classes.iter().map(|(n, _)| b.state(n)).collect();
    let cls = |x: StateId| ids[class_of[x as usize].unwrap()];
    for (x, e, y) in g.transitions() {
        b.add_transition(cls(x), e, cls(y));
    }
    for &x in g.initial() {
        b.set_initial(cls(x));
    }
    for x in g.marked_states() {
        b.set_marked(cls(x));
    }
    Ok(b.build())
}

/// How L(G) and Lm(G) relate to those of a refinement, computed (never assumed).
pub fn refinement_relation(g: &Automaton, g_ref: &Automaton) -> LanguageRelation {
    des::compare(g, g_ref)
}

/// The result of checking S ‖ plant.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ClosedLoopVerdict {
    /// All of the checks below hold.
    pub ok: bool,
    pub controllable: bool,
    /// A shortest string s and uncontrollable σ the supervisor would have to disable.
    pub controllability_counterexample: Option<Counterexample>,
    pub nonblocking: bool,
    /// A shortest string to a state from which ring 1 cannot be reached.
    pub blocking_string: Option<Counterexample>,
    /// No reachable cycle avoids the marked states, so every run reaches
    /// ring 1 (nonblocking alone only says it can).
    pub livelock_free: bool,
    /// A shortest string to a state of such a cycle, then the cycle's events.
    pub livelock: Option<Counterexample>,
    /// Every reachable closed-loop state whose plant state is a region
    /// state R\[i,j\] enables a controllable event: the follower always has
    /// a controller to run (a region state without one leaves the
    /// continuous layer with no vector field).
    pub always_commanded: bool,
    /// A shortest string to a region state where no controller is enabled.
    pub uncommanded_string: Option<Counterexample>,
    /// Once in ring 1 the follower stays there: no reachable transition
    /// leads from a ring-1 plant state (R\[1,j\] or d\[1,j\]) to a plant state
    /// outside ring 1.
    pub stays_in_ring1: bool,
    /// A shortest string to a ring-1 state followed by the event that leaves ring 1.
    pub ring1_exit_string: Option<Counterexample>,
    /// Never enters the forbidden region (the leader's), when there is one.
    pub collision_free: bool,
    pub collision_string: Option<Counterexample>,
    /// Number of reachable closed-loop states.
    pub states: usize,
    /// The check could not be made: the supervisor could not be composed
    /// with the plant (alphabet mismatch), or the plant is not an
    /// unreduced plant whose ring-1 and leader states are known.
    pub error: Option<String>,
}

impl ClosedLoopVerdict {
    /// The verdict of a check that could not be made.
    fn failed(error: String) -> ClosedLoopVerdict {
        ClosedLoopVerdict {
            ok: false,
            controllable: false,
            controllability_counterexample: None,
            nonblocking: false,
            blocking_string: None,
            livelock_free: false,
            livelock: None,
            always_commanded: false,
            uncommanded_string: None,
            stays_in_ring1: false,
            ring1_exit_string: None,
            collision_free: false,
            collision_string: None,
            states: 0,
            error: Some(error),
        }
    }
}

/// The verdict for one leader position.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LeaderVerdict {
    pub leader: Region,
    pub verdict: ClosedLoopVerdict,
}

/// Whether `plant` has a ring-1 region state: without one, reaching and
/// staying in ring 1 cannot be checked (a vacuous pass otherwise).
fn has_ring1(plant: &PlantModel) -> Result<(), String> {
    if plant
        .states
        .iter()
        .any(|s| matches!(s, PlantState::Rest(r) if r.i == 1))
    {
        Ok(())
    } else {
        Err(format!(
            "the plant `{}` has no ring-1 region state R[1,j], so reaching and staying in ring 1 cannot be checked",
            plant.automaton.name
        ))
    }
}

/// In ring 1 for the closed-loop checks: a region or detection state of
/// ring 1 (a leader warning b\[1,j\] cannot exist: nothing is behind ring 0).
fn in_ring1(s: PlantState) -> bool {
    matches!(s, PlantState::Rest(r) | PlantState::Detect(r) if r.i == 1)
}

/// Checks S ‖ plant: controllability of the closed-loop language with
/// respect to the plant, nonblocking, livelock freedom, that every region
/// state reached has a controller enabled, that ring 1 is never left once
/// reached and, when `forbidden` is given, that no state of that region is
/// ever entered.
///
/// The plant is a [`PlantModel`] (the unreduced plant of [`derive_plant`]
/// or [`leader_plant`]), whose state table says what each state is; every
/// test on the closed loop compares the plant component of a product
/// state, by id, through [`des::parallel_with_pairs`]. A quotient by
/// [`refine`] has no such table, so it cannot be checked here at all.
pub fn verify_closed_loop(
    plant: &PlantModel,
    supervisor: &Automaton,
    forbidden: Option<Region>,
) -> ClosedLoopVerdict {
    verify_closed_loop_avoiding(plant, supervisor, forbidden.as_slice())
}

/// [`verify_closed_loop`] with every region of `forbidden` to be avoided
/// (a leader on a boundary occupies several, see [`leader_plant_in`]).
pub fn verify_closed_loop_avoiding(
    model: &PlantModel,
    supervisor: &Automaton,
    forbidden: &[Region],
) -> ClosedLoopVerdict {
    let plant = &model.automaton;
    // The leader's regions first: without their states a collision check
    // would find nothing to hit and pass silently.
    let mut forbidden_ids: Vec<StateId> = Vec::new();
    for &r in forbidden {
        let (rest, detect) = (PlantState::Rest(r), PlantState::Detect(r));
        match (model.state(rest), model.state(detect)) {
            (Some(x), Some(d)) => forbidden_ids.extend([x, d]),
            _ => {
                return ClosedLoopVerdict::failed(format!(
                    "the plant `{}` has no state for the leader's region {r} ({rest} and {detect} are needed)",
                    plant.name,
                ));
            }
        }
    }
    if let Err(e) = has_ring1(model) {
        return ClosedLoopVerdict::failed(e);
    }
    let ctrl = match des::is_controllable(plant, supervisor) {
        Ok(c) => c,
        Err(e) => return ClosedLoopVerdict::failed(e.to_string()),
    };
    // pairs[k] = (supervisor state, plant state), in this operand order.
    let (cl, pairs) = des::parallel_with_pairs(supervisor, plant);
    let plant_of = |x: StateId| pairs[x as usize].1;
    let nb = des::is_nonblocking(&cl);
    let tree = des::reach::BfsTree::new(&cl);

    let collision = tree
        .order
        .iter()
        .copied()
        .find(|&x| forbidden_ids.contains(&plant_of(x)));
    let collision_free = collision.is_none();
    let collision_string = collision.map(|x| Counterexample::of(&cl, tree.events_to(x)));

    let uncommanded = tree.order.iter().copied().find(|&x| {
        matches!(model.meaning(plant_of(x)), PlantState::Rest(_))
            && !cl
                .edges(x)
                .iter()
                .any(|e| cl.alphabet().is_controllable(e.event))
    });
    let always_commanded = uncommanded.is_none();
    let uncommanded_string = uncommanded.map(|x| Counterexample::of(&cl, tree.events_to(x)));

    let in_ring1 = |x: StateId| in_ring1(model.meaning(plant_of(x)));
    let ring1_exit = tree.order.iter().copied().find_map(|x| {
        if !in_ring1(x) {
            return None;
        }
        cl.edges(x)
            .iter()
            .find(|e| !in_ring1(e.target))
            .map(|e| (x, e.event))
    });
    let stays_in_ring1 = ring1_exit.is_none();
    let ring1_exit_string = ring1_exit.map(|(x, e)| {
        let mut s = tree.events_to(x);
        s.push(e);
        Counterexample::of(&cl, s)
    });

    let livelock = find_livelock(&cl, &tree);
    let ok = ctrl.controllable
        && nb.nonblocking
        && livelock.is_none()
        && always_commanded
        && stays_in_ring1
        && collision_free;
    ClosedLoopVerdict {
        ok,
        controllable: ctrl.controllable,
        controllability_counterexample: ctrl.counterexample,
        nonblocking: nb.nonblocking,
        blocking_string: nb.counterexample,
        livelock_free: livelock.is_none(),
        livelock,
        always_commanded,
        uncommanded_string,
        stays_in_ring1,
        ring1_exit_string,
        collision_free,
        collision_string,
        states: cl.num_states(),
        error: None,
    }
}

/// A reachable cycle of unmarked states: the string to it, and the cycle's events.
/// Kahn's peeling on the unmarked reachable subgraph leaves exactly the
/// states on or after such cycles; walking predecessors inside that rest
/// must repeat a state, which lies on a cycle.
fn find_livelock(a: &Automaton, tree: &des::reach::BfsTree) -> Option<Counterexample> {
    let n = a.num_states();
    let mut inside = BitSet::new(n);
    for &x in &tree.order {
        if !a.is_marked(x) {
            inside.insert(x as usize);
        }
    }
    let mut indeg = vec![0u32; n];
    for x in inside.iter() {
        for e in a.edges(x as StateId) {
            if inside.contains(e.target as usize) {
                indeg[e.target as usize] += 1;
            }
        }
    }
    let mut stack: Vec<usize> = inside.iter().filter(|&x| indeg[x] == 0).collect();
    let mut removed = BitSet::new(n);
    while let Some(x) = stack.pop() {
        removed.insert(x);
        for e in a.edges(x as StateId) {
            let t = e.target as usize;
            if inside.contains(t) && !removed.contains(t) {
                indeg[t] -= 1;
                if indeg[t] == 0 {
                    stack.push(t);
                }
            }
        }
    }
    let rest: Vec<usize> = tree
        .order
        .iter()
        .map(|&x| x as usize)
        .filter(|&x| inside.contains(x) && !removed.contains(x))
        .collect();
    let start = *rest.first()?;
    let in_rest = |x: usize| inside.contains(x) && !removed.contains(x);
    // Predecessors inside the rest, in a deterministic order.
    let rev = des::automaton::Reverse::new(a);
    let mut walk = vec![start];
    let mut pos = BTreeMap::new();
    pos.insert(start, 0usize);
    let cycle_start = loop {
        let cur = *walk.last().unwrap();
        let pred = rev
            .incoming(cur as StateId)
            .iter()
            .map(|e| e.target as usize)
            .filter(|&p| in_rest(p))
            .min()
            .expect("every state left by the peeling has a predecessor in the rest");
        if let Some(&k) = pos.get(&pred) {
            break k;
        }
        pos.insert(pred, walk.len());
        walk.push(pred);
    };
    // walk[cycle_start..] is the cycle backwards; turn it into events forwards.
    let mut cyc: Vec<usize> = walk[cycle_start..].to_vec();
    cyc.reverse();
    let mut events = Vec::new();
    for k in 0..cyc.len() {
        let (x, y) = (cyc[k], cyc[(k + 1) % cyc.len()]);
        let e = a
            .edges(x as StateId)
            .iter()
            .find(|e| e.target as usize == y)
            .expect("consecutive cycle states are connected");
        events.push(e.event);
    }
    let entry = cyc[0] as StateId;
    Some(Counterexample {
        cycle: Some(events),
        ..Counterexample::of(a, tree.events_to(entry))
    })
}

/// Checks the supervisor against the leader plant of every region: S ‖
/// G_leader controllable, nonblocking, livelock-free and never entering the
/// leader's region. One verdict per region, in ring-major order.
pub fn verify_all_leaders(
    design: &HybridDesign,
    certs: &CertificateTable,
    supervisor: &Automaton,
) -> Vec<LeaderVerdict> {
    design
        .partition
        .regions()
        .map(|leader| LeaderVerdict {
            leader,
            verdict: verify_closed_loop(
                &leader_plant(design, certs, leader),
                supervisor,
                Some(leader),
            ),
        })
        .collect()
}

/// Whether [`verify_closed_loop`] would pass for the leader plant of every
/// region (ring-major order), computed without building a leader plant per
/// region. `None` when the fast method does not apply (a supervisor that is
/// nondeterministic, has several initial states or does not fit the
/// plant's alphabet, or a product of more than 2·10⁷ pairs); the caller
/// then checks region by region.
///
/// The method. Every leader plant G_L is the same plant G⁺ (G with `Ob` in
/// its alphabet, all detection states initial) changed in three places:
/// d\[L\] is not initial; d\[w\] −O\[w\]→ goes to b\[w\] −Ob→ R\[w\] instead of
/// R\[w\] for the region w = R\[k+1,l\] behind the leader L = R\[k,l\]; and
/// R\[L\], d\[L\] must not be reached. So the product P = S ‖ G⁺ is built once
/// over all (supervisor state, plant state) pairs, and for each state the
/// base verdicts are computed once: whether it is locally bad (an
/// uncontrollable event the supervisor disables, a region state with no
/// controller enabled, a step out of ring 1), whether it can reach a marked
/// state, whether it can reach a cycle of unmarked states, and `bad`: it can
/// reach a state that fails one of these. The local flags of a state do not
/// depend on the leader (b\[w\] only replaces a target of d\[w\], which is
/// neither a region state nor in ring 1).
///
/// For leader L, let A_L be the states of P that can reach d\[w\], d\[L\] or
/// R\[L\] (computed backwards). A state outside A_L has exactly its base
/// future in S ‖ G_L, and none of A_L is reachable from it. So the closed
/// loop fails iff an initial state outside A_L is `bad`, or the part E of
/// S ‖ G_L reachable from the initial states inside A_L (explored forwards,
/// with the b\[w\] states, stopping at states outside A_L) contains a
/// locally bad state, a state of L, a state that cannot reach a marked state
/// (within E or through an exit), a cycle of unmarked states (cycles cannot
/// leave E and come back), or an exit that is `bad`. The work per leader is
/// the size of A_L and E, which for a supervisor that drives the follower
/// inwards is one column of the partition, not the whole plant.
/// `tests/it/hybrid.rs` cross-checks this against [`verify_closed_loop`].
pub fn all_leaders_ok(
    design: &HybridDesign,
    certs: &CertificateTable,
    supervisor: &Automaton,
) -> Option<Vec<bool>> {
    let model = leader_plant_in(design, certs, &[]);
    let plant = &model.automaton;
    let sup = supervisor;
    let [s0] = *sup.initial() else {
        return None;
    };
    if sup.first_nondeterminism().is_some() || des::control::check_alphabets(plant, sup).is_err() {
        return None;
    }
    let p = &design.partition;
    has_ring1(&model).ok()?;
    let np = plant.num_states();
    let ns = sup.num_states();
    let n = ns * np;
    // P holds every pair, reachable or not; for a large supervisor at a
    // fine partition that would not fit, and the per-region check (which
    // builds only reachable products) is used instead.
    const MAX_PAIRS: usize = 20_000_000;
    if n > MAX_PAIRS {
        return None;
    }
    // Plant state ids by region, from the plant's state table.
    let regions: Vec<Region> = p.regions().collect();
    let index = |r: Region| (r.i - 1) * p.sectors() + (r.j - 1);
    let mut r_id = vec![StateId::MAX; regions.len()];
    let mut d_id = vec![StateId::MAX; regions.len()];
    for (x, &s) in model.states.iter().enumerate() {
        match s {
            PlantState::Rest(r) => r_id[index(r)] = x as StateId,
            PlantState::Detect(r) => d_id[index(r)] = x as StateId,
            _ => return None,
        }
    }
    if r_id.contains(&StateId::MAX) || d_id.contains(&StateId::MAX) {
        return None;
    }
    let ob_plant = model.event(PlantEvent::LeaderWarning)?;
    // The supervisor's id of each plant event (u32::MAX: not in its alphabet).
    let sev: Vec<u32> = plant
        .alphabet()
        .iter()
        .map(|(_, e)| sup.alphabet().get(&e.name).unwrap_or(u32::MAX))
        .collect();
    let ctrl = |e: u32| plant.alphabet().is_controllable(e);
    // Synchronous step of the supervisor on plant event e from s.
    let step = |s: usize, e: u32| -> Option<usize> {
        match sev[e as usize] {
            u32::MAX => Some(s),
            se => sup.successor(s as StateId, se).map(|t| t as usize),
        }
    };
    let id = |s: usize, x: usize| s * np + x;

    // P = S ‖ G⁺ over every pair, as CSR with event labels, and its reverse.
    let mut off = Vec::with_capacity(n + 1);
    let mut tgt: Vec<u32> = Vec::new();
    let mut evs: Vec<u32> = Vec::new();
    off.push(0u32);
    for s in 0..ns {
        for x in 0..np {
            for e in plant.edges(x as StateId) {
                if let Some(t) = step(s, e.event) {
                    tgt.push(id(t, e.target as usize) as u32);
                    evs.push(e.event);
                }
            }
            off.push(tgt.len() as u32);
        }
    }
    let succ = |v: usize| &tgt[off[v] as usize..off[v + 1] as usize];
    let mut roff = vec![0u32; n + 1];
    for &t in &tgt {
        roff[t as usize + 1] += 1;
    }
    for v in 0..n {
        roff[v + 1] += roff[v];
    }
    let mut rsrc = vec![0u32; tgt.len()];
    let mut fill = roff.clone();
    for v in 0..n {
        for &t in succ(v) {
            rsrc[fill[t as usize] as usize] = v as u32;
            fill[t as usize] += 1;
        }
    }
    let pred = |v: usize| &rsrc[roff[v] as usize..roff[v + 1] as usize];

    let plant_of = |v: usize| v % np;
    let sup_of = |v: usize| v / np;
    let marked =
        |v: usize| sup.is_marked(sup_of(v) as StateId) && plant.is_marked(plant_of(v) as StateId);
    let in_ring1 = |x: usize| in_ring1(model.states[x]);
    // Local flags (the same in every leader's closed loop, see above).
    let local_bad = |v: usize| -> bool {
        let (s, x) = (sup_of(v), plant_of(v));
        let row = &evs[off[v] as usize..off[v + 1] as usize];
        // An uncontrollable plant event the supervisor shares but disables.
        let disables = plant.edges(x as StateId).iter().any(|e| {
            !ctrl(e.event) && sev[e.event as usize] != u32::MAX && step(s, e.event).is_none()
        });
        let uncommanded =
            matches!(model.states[x], PlantState::Rest(_)) && !row.iter().any(|&e| ctrl(e));
        let leaves_ring1 = in_ring1(x) && succ(v).iter().any(|&t| !in_ring1(plant_of(t as usize)));
        disables || uncommanded || leaves_ring1
    };
    // Can reach a marked state (backwards from the marked states).
    let mut co = vec![false; n];
    let mut stack: Vec<usize> = (0..n).filter(|&v| marked(v)).collect();
    for &v in &stack {
        co[v] = true;
    }
    while let Some(v) = stack.pop() {
        for &u in pred(v) {
            if !co[u as usize] {
                co[u as usize] = true;
                stack.push(u as usize);
            }
        }
    }
    // Can reach a cycle of unmarked states: what is left of the unmarked
    // subgraph after peeling states without unmarked successors.
    let reaches_cycle = peel_to_cycles(n, |v| !marked(v), succ, pred);
    let mut bad = vec![false; n];
    let mut stack: Vec<usize> = (0..n)
        .filter(|&v| local_bad(v) || !co[v] || reaches_cycle[v])
        .collect();
    for &v in &stack {
        bad[v] = true;
    }
    while let Some(v) = stack.pop() {
        for &u in pred(v) {
            if !bad[u as usize] {
                bad[u as usize] = true;
                stack.push(u as usize);
            }
        }
    }
    let initial: Vec<usize> = d_id.iter().map(|&d| id(s0 as usize, d as usize)).collect();
    let bad_initials = initial.iter().filter(|&&v| bad[v]).count();

    // Per leader: stamps instead of clearing, so each costs only its part.
    let mut in_a = vec![0u32; n];
    let mut in_e = vec![0u32; n + ns];
    // The index in `order` of each state of E (valid while in_e is stamped).
    let mut pos = vec![0u32; n + ns];
    let mut verdicts = Vec::with_capacity(regions.len());
    for (li, &leader) in regions.iter().enumerate() {
        let stamp = li as u32 + 1;
        let w = (leader.i < p.rings()).then(|| {
            index(Region {
                i: leader.i + 1,
                j: leader.j,
            })
        });
        let (dl, rl) = (d_id[li] as usize, r_id[li] as usize);
        let dw = w.map(|w| d_id[w] as usize);
        let rw = w.map(|w| r_id[w] as usize);
        // A_L, backwards from the states whose future changes or that collide.
        let mut stack: Vec<usize> = Vec::new();
        for s in 0..ns {
            for x in [Some(dl), Some(rl), dw].into_iter().flatten() {
                let v = id(s, x);
                if in_a[v] != stamp {
                    in_a[v] = stamp;
                    stack.push(v);
                }
            }
        }
        while let Some(v) = stack.pop() {
            for &u in pred(v) {
                if in_a[u as usize] != stamp {
                    in_a[u as usize] = stamp;
                    stack.push(u as usize);
                }
            }
        }
        let inside = |v: usize| in_a[v] == stamp;
        let mut ok = bad_initials == initial.iter().filter(|&&v| inside(v) && bad[v]).count();
        // E: forwards from the initial states in A_L (not d[L]) in S ‖ G_L.
        // Ids n + s stand for (s, b[w]).
        let successors = |v: usize, out: &mut Vec<usize>| {
            out.clear();
            if v >= n {
                if let (Some(t), Some(rw)) = (step(v - n, ob_plant), rw) {
                    out.push(id(t, rw));
                }
            } else if Some(plant_of(v)) == dw {
                // d[w]'s only edge is its observation; it now leads to b[w].
                for &t in succ(v) {
                    out.push(n + sup_of(t as usize));
                }
            } else {
                out.extend(succ(v).iter().map(|&t| t as usize));
            }
        };
        let mut order: Vec<usize> = Vec::new();
        for &v in &initial {
            if inside(v) && plant_of(v) != dl && in_e[v] != stamp {
                in_e[v] = stamp;
                pos[v] = order.len() as u32;
                order.push(v);
            }
        }
        let mut out = Vec::new();
        let mut k = 0;
        while ok && k < order.len() {
            let v = order[k];
            k += 1;
            if v < n {
                let x = plant_of(v);
                if x == dl || x == rl || local_bad(v) {
                    ok = false;
                    break;
                }
            } else if sev[ob_plant as usize] != u32::MAX && step(v - n, ob_plant).is_none() {
                // b[w] offers the uncontrollable Ob, which the supervisor refuses.
                ok = false;
                break;
            }
            successors(v, &mut out);
            for &t in &out {
                if t < n && !inside(t) {
                    if bad[t] {
                        ok = false;
                    }
                } else if in_e[t] != stamp {
                    in_e[t] = stamp;
                    pos[t] = order.len() as u32;
                    order.push(t);
                }
            }
        }
        if ok {
            // Within E (local indices 0..m in `order`): every state reaches a
            // marked one (through E or an exit), and no cycle of unmarked
            // states. Predecessors as a local CSR.
            let m = order.len();
            let is_marked = |v: usize| v < n && marked(v);
            let mut reaches = vec![false; m];
            let mut unmarked_out = vec![0u32; m];
            let mut edges: Vec<(u32, u32)> = Vec::new();
            for (i, &v) in order.iter().enumerate() {
                successors(v, &mut out);
                reaches[i] = is_marked(v);
                for &t in &out {
                    if t < n && !inside(t) {
                        reaches[i] |= co[t];
                    } else {
                        let j = pos[t] as usize;
                        edges.push((j as u32, i as u32));
                        if !is_marked(v) && !is_marked(t) {
                            unmarked_out[i] += 1;
                        }
                    }
                }
            }
            let mut poff = vec![0u32; m + 1];
            for &(j, _) in &edges {
                poff[j as usize + 1] += 1;
            }
            for j in 0..m {
                poff[j + 1] += poff[j];
            }
            let mut psrc = vec![0u32; edges.len()];
            let mut fill = poff.clone();
            for &(j, i) in &edges {
                psrc[fill[j as usize] as usize] = i;
                fill[j as usize] += 1;
            }
            let preds_of = |j: usize| &psrc[poff[j] as usize..poff[j + 1] as usize];
            let mut stack: Vec<usize> = (0..m).filter(|&i| reaches[i]).collect();
            while let Some(j) = stack.pop() {
                for &i in preds_of(j) {
                    if !reaches[i as usize] {
                        reaches[i as usize] = true;
                        stack.push(i as usize);
                    }
                }
            }
            ok = reaches.iter().all(|&r| r);
            // Peel unmarked states with no unmarked successor in E; a
            // state that remains lies on or before an unmarked cycle.
            let unmarked = |i: usize| !is_marked(order[i]);
            let mut peel: Vec<usize> = (0..m)
                .filter(|&i| unmarked(i) && unmarked_out[i] == 0)
                .collect();
            let mut removed = 0usize;
            while let Some(j) = peel.pop() {
                removed += 1;
                for &i in preds_of(j) {
                    let i = i as usize;
                    if !unmarked(i) {
                        continue;
                    }
                    unmarked_out[i] -= 1;
                    if unmarked_out[i] == 0 {
                        peel.push(i);
                    }
                }
            }
            ok &= removed == (0..m).filter(|&i| unmarked(i)).count();
        }
        verdicts.push(ok);
    }
    Some(verdicts)
}

/// The states of a graph that can reach a cycle within `keep` (following
/// only `keep` states): peel `keep` states without `keep` successors until
/// none is left; the rest lie on or before such a cycle.
fn peel_to_cycles<'a>(
    n: usize,
    keep: impl Fn(usize) -> bool,
    succ: impl Fn(usize) -> &'a [u32],
    pred: impl Fn(usize) -> &'a [u32],
) -> Vec<bool> {
    let mut outdeg = vec![0u32; n];
    let mut rest = vec![false; n];
    for v in 0..n {
        if keep(v) {
            rest[v] = true;
            outdeg[v] = succ(v).iter().filter(|&&t| keep(t as usize)).count() as u32;
        }
    }
    let mut stack: Vec<usize> = (0..n).filter(|&v| rest[v] && outdeg[v] == 0).collect();
    for &v in &stack {
        rest[v] = false;
    }
    while let Some(v) = stack.pop() {
        for &u in pred(v) {
            let u = u as usize;
            if rest[u] {
                outdeg[u] -= 1;
                if outdeg[u] == 0 {
                    rest[u] = false;
                    stack.push(u);
                }
            }
        }
    }
    rest
}
