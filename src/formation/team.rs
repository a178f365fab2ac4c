//! The discrete model of a formation: one plant per follower with explicit
//! transit states, the interlock, the joint plant and the specification
//! (docs/formation.md explains every choice).
//!
//! Follower k's plant G_k (events prefixed `k.`, e.g. `A.C0`, `A.O[1,2]`):
//! - `U` (initial): not yet placed. `k.P[i,j]` (controllable) places it in
//!   R\[i,j\]: the team's start is a choice the supervisor admits or refuses,
//!   so a placement from which the formation cannot be reached is refused by
//!   disabling its `P` event, instead of forcing out the single initial
//!   state and emptying the supervisor (as an uncontrollable start would);
//! - `R[i,j]`: at rest under C0 (the C0 self-loop), marked in ring 1;
//! - `T[s>t]`: in transit from s to t under an exit label (Sec. 5.2's d\[t\],
//!   which remembers only the target, split by source). A follower in
//!   transit is still in s until it crosses, so it *occupies both s and t*;
//!   `k.O[t]` (uncontrollable) ends the transit in R\[t\].
//!
//! A command appears only where its certificate is feasible, as in
//! `derive_plant`.
//!
//! The interlock `Seq` places the followers in order (A, then B, ...) and
//! then, in the default [`Moves::OneAtATime`], admits a command only when no
//! follower is in transit. It restricts controllable events only, so it is
//! part of the specification; the joint plant is built as G ‖ Seq because
//! nothing outside Seq's behaviour can be reached under any supervisor that
//! respects it (Seq never blocks an uncontrollable event: an observation of
//! k is possible only in transit, where Seq waits for exactly it).
//!
//! The specification H keeps the states of G ‖ Seq where no two followers
//! occupy a conflicting pair of regions, no follower occupies a region
//! closer than d_min to the leader, and no follower is leaving ring 1 outward
//! (reach and keep ring 1); marked: every follower at rest in ring 1.

use serde::Serialize;

use super::conflict::{PairConflicts, conflicting_pairs, leader_forbidden};
use crate::des::multi::{Joint, check_bound, parallel_n, parallel_n_with};
use crate::des::{Automaton, AutomatonBuilder, BitSet, EventId, StateId, restrict};
use crate::des::{DesError, Limits};
use crate::hybrid::certificate::CertificateTable;
use crate::hybrid::geometry::{HybridDesign, Label, Region};
use crate::hybrid::plant::label_target;
use crate::hybrid::plant_model::{PlantBuilder, PlantEvent, PlantModel, PlantState};

/// One follower: its name, its desired position relative to the leader (in
/// the leader's frame) and its own hybrid design.
#[derive(Clone, Debug)]
pub struct Follower {
    pub name: String,
    pub offset: [f64; 2],
    pub design: HybridDesign,
}

/// How many followers may be in transit at once.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Moves {
    /// A command only when nobody is in transit (the default).
    OneAtATime,
    /// Followers move concurrently.
    Concurrent,
}

/// What a follower in transit occupies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Occupancy {
    /// Source and target (the default and the only sound choice).
    SourceAndTarget,
    /// Only the target, as the paper's d\[i,j\] remembers; kept to show, in
    /// a test, the run it lets through.
    TargetOnly,
}

/// A follower's plant, with the meaning of each of its states (`U`,
/// `R[i,j]`, `T[s>t]`) and events (`k.C0`, `k.O[i,j]`, `k.P[i,j]`).
#[derive(Clone, Debug)]
pub struct FollowerPlant {
    pub plant: PlantModel,
    /// `rest[index]` = the state R\[i,j\] of the region with ring-major
    /// index `index`.
    pub rest: Vec<StateId>,
}

impl FollowerPlant {
    pub fn automaton(&self) -> &Automaton {
        &self.plant.automaton
    }

    /// The meaning of state `x`.
    pub fn state(&self, x: StateId) -> PlantState {
        self.plant.states[x as usize]
    }

    /// The meaning of event `e`.
    pub fn event(&self, e: EventId) -> PlantEvent {
        self.plant.events[e as usize]
    }
}

/// A formation problem.
#[derive(Clone, Debug)]
pub struct Formation {
    pub followers: Vec<Follower>,
    pub d_min: f64,
    pub moves: Moves,
    pub occupancy: Occupancy,
}

impl Formation {
    /// The V of issue 11 and docs/formation.md: A (−15, 10), B (−15, −10)
    /// and C (−30, 0), each flying `design`, d_min = 1 m, one move at a
    /// time, a transit occupying its source and target regions.
    pub fn v(design: &HybridDesign) -> Formation {
        let f = |name: &str, x: f64, y: f64| Follower {
            name: name.into(),
            offset: [x, y],
            design: design.clone(),
        };
        Formation {
            followers: vec![
                f("A", -15.0, 10.0),
                f("B", -15.0, -10.0),
                f("C", -30.0, 0.0),
            ],
            d_min: 1.0,
            moves: Moves::OneAtATime,
            occupancy: Occupancy::SourceAndTarget,
        }
    }
}

/// Everything derived from a formation before synthesis.
pub struct FormationModel {
    pub formation: Formation,
    pub plants: Vec<FollowerPlant>,
    /// Conflicting region pairs for every pair of followers k < l.
    pub conflicts: Vec<PairConflicts>,
    /// Regions of each follower closer than d_min to the leader.
    pub leader_forbidden: Vec<Vec<(Region, f64)>>,
    /// The region (or regions, on a boundary) holding the leader in each
    /// follower's frame; empty when outside the horizon.
    pub leader_regions: Vec<Vec<Region>>,
    /// Dense conflict tables: `conflict[(k,l)][a * n_l + b]`.
    tables: Vec<Vec<bool>>,
    forbidden: Vec<Vec<bool>>,
    /// [`FormationModel::alone_safe`] of every local state of each follower,
    /// and [`FormationModel::pair_safe`] of every pair of local states of
    /// each pair of followers k < l (`x * n_l + y`, where the table is at
    /// most [`SAFE_PAIRS`] entries; computed when asked otherwise): the
    /// safety of a joint state is asked once per state of products of 10^6
    /// states.
    alone_ok: Vec<Vec<bool>>,
    pair_ok: Vec<Option<Vec<bool>>>,
}

/// The largest table of safe local state pairs kept for a pair of followers.
const SAFE_PAIRS: usize = 1 << 22;

/// Why a formation or a start is rejected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FormationError {
    #[error(
        "followers `{first}` and `{second}` conflict in their ring 1: {first}'s {a} and {second}'s {b} come within {distance:.3} m of each other (d_min = {d_min} m); move their offsets apart or use smaller inner rings"
    )]
    RingOneConflict {
        first: String,
        second: String,
        a: Region,
        b: Region,
        distance: f64,
        d_min: f64,
    },
    #[error("follower `{follower}`: every ring-1 region is within d_min of the leader")]
    RingOneAtLeader { follower: String },
    #[error(
        "follower `{follower}` has no certified C0 in {region}: holding is how a follower waits for the others, so every region needs it"
    )]
    NoHold { follower: String, region: Region },
    #[error("two followers are both called `{0}`")]
    DuplicateName(String),
    #[error("a formation needs at least one follower")]
    NoFollowers,
    #[error("the separation d_min must be finite and at least 0, not {0}")]
    BadSeparation(f64),
    #[error("{follower}: {source}")]
    Start {
        follower: String,
        source: crate::hybrid::simulate::StartError,
    },
    #[error(
        "unsafe start: {first} and {second} start {distance:.3} m apart, closer than d_min = {d_min} m"
    )]
    StartsTooClose {
        first: String,
        second: String,
        distance: f64,
        d_min: f64,
    },
    #[error(
        "unsafe start: {follower} starts {distance:.3} m from the leader, closer than d_min = {d_min} m"
    )]
    StartNearLeader {
        follower: String,
        distance: f64,
        d_min: f64,
    },
    #[error(
        "unsafe start: {first} in {a} and {second} in {b} may come within d_min = {d_min} m of each other (the regions come {distance:.3} m close; the starts are {points:.3} m apart), so the supervisor admits no such placement"
    )]
    UnsafeStart {
        first: String,
        second: String,
        a: Region,
        b: Region,
        distance: f64,
        points: f64,
        d_min: f64,
    },
    #[error(
        "unsafe start: {follower} in {region} may come within d_min = {d_min} m of the leader (the region comes {distance:.3} m close; the start is {point:.3} m away), so the supervisor admits no such placement"
    )]
    StartAtLeader {
        follower: String,
        region: Region,
        distance: f64,
        point: f64,
        d_min: f64,
    },
}

/// Follower k's plant (module header).
pub fn follower_plant(
    name: &str,
    design: &HybridDesign,
    certs: &CertificateTable,
) -> FollowerPlant {
    let p = &design.partition;
    let regions: Vec<Region> = p.regions().collect();
    let idx = |r: Region| (r.i - 1) * p.sectors() + (r.j - 1);
    let mut b = PlantBuilder::new(format!("G_{name}"), format!("{name}."));
    // Events in a fixed order: labels, observations, placements.
    for l in Label::ALL {
        b.event(PlantEvent::Command(l));
    }
    for &r in &regions {
        b.event(PlantEvent::Observe(r));
    }
    for &r in &regions {
        b.event(PlantEvent::Place(r));
    }
    let u = b.state(PlantState::Unplaced);
    b.set_initial(u);
    let rest: Vec<StateId> = regions
        .iter()
        .map(|&r| b.state(PlantState::Rest(r)))
        .collect();
    for (k, &r) in regions.iter().enumerate() {
        b.transition(u, PlantEvent::Place(r), rest[k]);
        if r.i == 1 {
            b.set_marked(rest[k]);
        }
        for label in Label::ALL {
            if !certs.feasible(r, label) {
                continue;
            }
            let Some(t) = label_target(p, r, label) else {
                continue;
            };
            if label == Label::C0 || t == r {
                b.transition(rest[k], PlantEvent::Command(label), rest[k]);
                continue;
            }
            let transit = PlantState::Transit { from: r, to: t };
            let fresh = !b.has_state(transit);
            let x = b.state(transit);
            if fresh {
                b.transition(x, PlantEvent::Observe(t), rest[idx(t)]);
            }
            b.transition(rest[k], PlantEvent::Command(label), x);
        }
    }
    FollowerPlant {
        plant: b.build(),
        rest,
    }
}

/// The interlock over followers `members` (names and plants): placing in
/// order, then one move at a time or concurrent moves.
pub fn interlock(members: &[(&str, &FollowerPlant)], moves: Moves) -> Automaton {
    let mut b = AutomatonBuilder::new("Seq");
    let n = members.len();
    let place: Vec<StateId> = (0..n).map(|k| b.state(&format!("place{k}"))).collect();
    let idle = b.state("run");
    let moving: Vec<StateId> = match moves {
        Moves::OneAtATime => members
            .iter()
            .map(|(name, _)| b.state(&format!("moving_{name}")))
            .collect(),
        Moves::Concurrent => Vec::new(),
    };
    b.set_initial(place[0]);
    b.set_marked(idle);
    for (k, (_, fp)) in members.iter().enumerate() {
        let after = if k + 1 < n { place[k + 1] } else { idle };
        for (id, ev) in fp.automaton().alphabet().iter() {
            let meaning = fp.event(id);
            if meaning == PlantEvent::Command(Label::C0) {
                // Holding is never restricted by the interlock.
                continue;
            }
            let e = b.add_event(&ev.name, ev.controllable);
            match (meaning, moves) {
                (PlantEvent::Place(_), _) => b.add_transition(place[k], e, after),
                (_, Moves::Concurrent) => b.add_transition(idle, e, idle),
                (PlantEvent::Observe(_), Moves::OneAtATime) => b.add_transition(moving[k], e, idle),
                (_, Moves::OneAtATime) => b.add_transition(idle, e, moving[k]),
            }
        }
    }
    b.build()
}

impl Formation {
    fn validate(&self) -> Result<(), FormationError> {
        if self.followers.is_empty() {
            return Err(FormationError::NoFollowers);
        }
        if !(self.d_min.is_finite() && self.d_min >= 0.0) {
            return Err(FormationError::BadSeparation(self.d_min));
        }
        for (k, f) in self.followers.iter().enumerate() {
            if self.followers[..k].iter().any(|g| g.name == f.name) {
                return Err(FormationError::DuplicateName(f.name.clone()));
            }
        }
        Ok(())
    }
}

impl FormationModel {
    /// Geometry and plants of a formation; rejects a design whose ring-1
    /// regions conflict (pairwise, or every one of them with the leader).
    pub fn new(
        formation: Formation,
        certs: &[CertificateTable],
    ) -> Result<FormationModel, FormationError> {
        formation.validate()?;
        let fs = &formation.followers;
        assert_eq!(
            certs.len(),
            fs.len(),
            "one certificate table per follower (a caller bug otherwise)"
        );
        for (f, c) in fs.iter().zip(certs) {
            if let Some(region) = f
                .design
                .partition
                .regions()
                .find(|&r| !c.feasible(r, Label::C0))
            {
                return Err(FormationError::NoHold {
                    follower: f.name.clone(),
                    region,
                });
            }
        }
        let plants: Vec<FollowerPlant> = fs
            .iter()
            .zip(certs)
            .map(|(f, c)| follower_plant(&f.name, &f.design, c))
            .collect();
        let mut conflicts = Vec::new();
        let mut tables = Vec::new();
        for k in 0..fs.len() {
            for l in k + 1..fs.len() {
                let pairs = conflicting_pairs(
                    &fs[k].design.partition,
                    fs[k].offset,
                    &fs[l].design.partition,
                    fs[l].offset,
                    formation.d_min,
                );
                if let Some(&(a, b, distance)) = pairs.iter().find(|(a, b, _)| a.i == 1 && b.i == 1)
                {
                    return Err(FormationError::RingOneConflict {
                        first: fs[k].name.clone(),
                        second: fs[l].name.clone(),
                        a,
                        b,
                        distance,
                        d_min: formation.d_min,
                    });
                }
                let (pk, pl) = (&fs[k].design.partition, &fs[l].design.partition);
                let nl = pl.rings() * pl.sectors();
                let mut t = vec![false; pk.rings() * pk.sectors() * nl];
                for &(a, b, _) in &pairs {
                    t[region_index(pk, a) * nl + region_index(pl, b)] = true;
                }
                tables.push(t);
                conflicts.push(PairConflicts {
                    first: k,
                    second: l,
                    pairs,
                });
            }
        }
        let mut forbidden_lists = Vec::new();
        let mut forbidden = Vec::new();
        let mut leader_regions = Vec::new();
        for f in fs {
            let p = &f.design.partition;
            let list = leader_forbidden(p, f.offset, formation.d_min);
            let ring1 = p.sectors();
            if list.iter().filter(|(r, _)| r.i == 1).count() == ring1 {
                return Err(FormationError::RingOneAtLeader {
                    follower: f.name.clone(),
                });
            }
            let mut t = vec![false; p.rings() * p.sectors()];
            for &(r, _) in &list {
                t[region_index(p, r)] = true;
            }
            forbidden.push(t);
            forbidden_lists.push(list);
            leader_regions.push(p.regions_containing([-f.offset[0], -f.offset[1]]));
        }
        let mut model = FormationModel {
            formation,
            plants,
            conflicts,
            leader_forbidden: forbidden_lists,
            leader_regions,
            tables,
            forbidden,
            alone_ok: Vec::new(),
            pair_ok: Vec::new(),
        };
        let states = |k: usize| model.plants[k].plant.states.as_slice();
        let n = model.len();
        let alone_ok = (0..n)
            .map(|k| states(k).iter().map(|&s| model.alone_safe(k, s)).collect())
            .collect();
        let mut pair_ok = Vec::new();
        for k in 0..n {
            for l in k + 1..n {
                let (sk, sl) = (states(k), states(l));
                pair_ok.push((sk.len().saturating_mul(sl.len()) <= SAFE_PAIRS).then(|| {
                    sk.iter()
                        .flat_map(|&a| sl.iter().map(move |&b| (a, b)))
                        .map(|(a, b)| model.pair_safe(k, a, l, b))
                        .collect()
                }));
            }
        }
        model.alone_ok = alone_ok;
        model.pair_ok = pair_ok;
        Ok(model)
    }

    pub fn len(&self) -> usize {
        self.plants.len()
    }

    pub fn is_empty(&self) -> bool {
        self.plants.is_empty()
    }

    fn pair_slot(&self, k: usize, l: usize) -> usize {
        let n = self.len();
        // Pairs are stored (0,1), (0,2), …, (1,2), …
        k * n - k * (k + 1) / 2 + (l - k - 1)
    }

    fn index(&self, k: usize, r: Region) -> usize {
        region_index(&self.formation.followers[k].design.partition, r)
    }

    /// Do regions a (of k) and b (of l), k < l, conflict?
    pub fn conflict(&self, k: usize, a: Region, l: usize, b: Region) -> bool {
        let (k, a, l, b) = if k < l { (k, a, l, b) } else { (l, b, k, a) };
        let pl = &self.formation.followers[l].design.partition;
        let nl = pl.rings() * pl.sectors();
        self.tables[self.pair_slot(k, l)][self.index(k, a) * nl + self.index(l, b)]
    }

    pub fn forbidden(&self, k: usize, r: Region) -> bool {
        self.forbidden[k][self.index(k, r)]
    }

    /// The regions a local state occupies under the formation's occupancy rule.
    pub fn occupies(&self, s: PlantState) -> impl Iterator<Item = Region> {
        let (a, b) = match s {
            PlantState::Unplaced => (None, None),
            // A formation follower's plant has no detection or warning
            // states; were it given one, it would occupy that region.
            PlantState::Rest(r) | PlantState::Detect(r) | PlantState::LeaderAhead(r) => {
                (Some(r), None)
            }
            PlantState::Transit { from, to } => match self.formation.occupancy {
                Occupancy::SourceAndTarget => (Some(from), Some(to)),
                Occupancy::TargetOnly => (Some(to), None),
            },
        };
        a.into_iter().chain(b)
    }

    /// Is the local state pair (of k and l) free of conflicts?
    pub fn pair_safe(&self, k: usize, sk: PlantState, l: usize, sl: PlantState) -> bool {
        self.occupies(sk)
            .all(|a| self.occupies(sl).all(|b| !self.conflict(k, a, l, b)))
    }

    /// Is the local state of follower k admissible on its own: not near the
    /// leader, not leaving ring 1 outward?
    pub fn alone_safe(&self, k: usize, s: PlantState) -> bool {
        if let PlantState::Transit { from, to } = s
            && from.i == 1
            && to.i > 1
        {
            return false;
        }
        self.occupies(s).all(|r| !self.forbidden(k, r))
    }

    /// The one rule for a team's starts (each in its follower's own frame,
    /// in follower order), in `check`, `build` and `simulate`: every start
    /// flyable ([`check_start`]); no two starts, nor a start and the leader,
    /// closer than d_min; and no placement the abstraction must refuse (a
    /// region within d_min of the leader, a conflicting pair of regions). The
    /// first offence is named with the distances that matter: the points'
    /// and the regions'. Returns each follower's region.
    ///
    /// [`check_start`]: crate::hybrid::simulate::check_start
    pub fn check_placement(&self, starts: &[[f64; 2]]) -> Result<Vec<Region>, FormationError> {
        let fs = &self.formation.followers;
        let d_min = self.formation.d_min;
        let mut regions = Vec::with_capacity(fs.len());
        for (f, &p) in fs.iter().zip(starts) {
            let r =
                crate::hybrid::simulate::check_start(&f.design.partition, p).map_err(|source| {
                    FormationError::Start {
                        follower: f.name.clone(),
                        source,
                    }
                })?;
            regions.push(r);
        }
        // In the leader's frame.
        let at = |k: usize| {
            let o = fs[k].offset;
            [starts[k][0] + o[0], starts[k][1] + o[1]]
        };
        let dist = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
        for k in 0..fs.len() {
            let d = dist(at(k), [0.0, 0.0]);
            if d < d_min {
                return Err(FormationError::StartNearLeader {
                    follower: fs[k].name.clone(),
                    distance: d,
                    d_min,
                });
            }
            for l in k + 1..fs.len() {
                let d = dist(at(k), at(l));
                if d < d_min {
                    return Err(FormationError::StartsTooClose {
                        first: fs[k].name.clone(),
                        second: fs[l].name.clone(),
                        distance: d,
                        d_min,
                    });
                }
            }
        }
        for (k, &r) in regions.iter().enumerate() {
            if let Some(&(_, d)) = self.leader_forbidden[k].iter().find(|(x, _)| *x == r) {
                return Err(FormationError::StartAtLeader {
                    follower: fs[k].name.clone(),
                    region: r,
                    distance: d,
                    point: dist(at(k), [0.0, 0.0]),
                    d_min,
                });
            }
        }
        for c in &self.conflicts {
            let (a, b) = (regions[c.first], regions[c.second]);
            if let Some(&(_, _, distance)) = c.pairs.iter().find(|(x, y, _)| *x == a && *y == b) {
                return Err(FormationError::UnsafeStart {
                    first: fs[c.first].name.clone(),
                    second: fs[c.second].name.clone(),
                    a,
                    b,
                    distance,
                    points: dist(at(c.first), at(c.second)),
                    d_min,
                });
            }
        }
        Ok(regions)
    }

    /// How many placements (one region per follower) are safe.
    pub fn count_safe_placements(&self) -> (u64, u64) {
        let regions: Vec<Vec<Region>> = self
            .formation
            .followers
            .iter()
            .map(|f| f.design.partition.regions().collect())
            .collect();
        let total: u64 = regions.iter().map(|r| r.len() as u64).product();
        let mut safe = 0u64;
        let mut chosen: Vec<Region> = Vec::with_capacity(regions.len());
        self.count_rec(&regions, &mut chosen, &mut safe);
        (safe, total)
    }

    fn count_rec(&self, regions: &[Vec<Region>], chosen: &mut Vec<Region>, safe: &mut u64) {
        let k = chosen.len();
        if k == regions.len() {
            *safe += 1;
            return;
        }
        for &r in &regions[k] {
            if self.forbidden(k, r) {
                continue;
            }
            if (0..k).any(|l| self.conflict(l, chosen[l], k, r)) {
                continue;
            }
            chosen.push(r);
            self.count_rec(regions, chosen, safe);
            chosen.pop();
        }
    }

    /// The components of the joint plant: G_1, …, G_N, Seq.
    pub fn joint_components(&self, members: &[usize]) -> Vec<Automaton> {
        let named: Vec<(&str, &FollowerPlant)> = members
            .iter()
            .map(|&k| (self.formation.followers[k].name.as_str(), &self.plants[k]))
            .collect();
        let mut v: Vec<Automaton> = members
            .iter()
            .map(|&k| self.plants[k].automaton().clone())
            .collect();
        v.push(interlock(&named, self.formation.moves));
        v
    }

    /// The joint plant G ‖ Seq over `members` (all followers for the
    /// monolithic problem, a pair for an avoidance supervisor).
    pub fn joint_plant(&self, members: &[usize]) -> Joint {
        let comps = self.joint_components(members);
        let refs: Vec<&Automaton> = comps.iter().collect();
        parallel_n(&refs, "G")
    }

    /// [`FormationModel::joint_plant`] within `limits`, refused before it
    /// is built when its size (known in advance: `des::multi::product_bound`
    /// is exact on a joint plant) passes the state limit.
    pub fn joint_plant_with(&self, members: &[usize], limits: &Limits) -> Result<Joint, DesError> {
        let comps = self.joint_components(members);
        let refs: Vec<&Automaton> = comps.iter().collect();
        let names: Vec<&str> = members
            .iter()
            .map(|&k| self.formation.followers[k].name.as_str())
            .collect();
        let what = format!("the joint plant of {}", names.join(", "));
        check_bound(&refs, &what, limits)?;
        parallel_n_with(&refs, "G", limits)
    }

    /// Is the joint state (tuple of local plant states of `members`, first
    /// entries of a tuple) safe?
    pub fn joint_safe(&self, members: &[usize], tuple: &[StateId]) -> bool {
        for (a, &k) in members.iter().enumerate() {
            if !self.alone_ok[k][tuple[a] as usize] {
                return false;
            }
            for (b, &l) in members.iter().enumerate().skip(a + 1) {
                if !self.local_pair_safe(k, tuple[a], l, tuple[b]) {
                    return false;
                }
            }
        }
        true
    }

    /// [`FormationModel::pair_safe`] of the local states `x` of `k` and `y`
    /// of `l` (state ids of their plants), from the table where there is one.
    fn local_pair_safe(&self, k: usize, x: StateId, l: usize, y: StateId) -> bool {
        let (k, x, l, y) = if k < l { (k, x, l, y) } else { (l, y, k, x) };
        match &self.pair_ok[self.pair_slot(k, l)] {
            Some(t) => t[x as usize * self.plants[l].plant.states.len() + y as usize],
            None => self.pair_safe(k, self.plants[k].state(x), l, self.plants[l].state(y)),
        }
    }

    /// The specification: the joint plant restricted to its safe states.
    pub fn spec(&self, members: &[usize], joint: &Joint) -> Automaton {
        let n = joint.automaton.num_states();
        let mut keep = BitSet::new(n);
        for k in 0..n {
            if self.joint_safe(members, joint.tuple(k as StateId)) {
                keep.insert(k);
            }
        }
        restrict(&joint.automaton, &keep).named("H")
    }
}

/// The ring-major index of a region.
pub fn region_index(p: &crate::hybrid::geometry::Partition, r: Region) -> usize {
    (r.i - 1) * p.sectors() + (r.j - 1)
}
