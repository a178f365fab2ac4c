//! The team's move rule, live by construction, and the check that explores
//! the closed loop under a rule (docs/formation.md, "Choosing the moves").
//!
//! The supervisor is maximally permissive: it says which moves are safe,
//! not which to make. The rule chooses, and it must bring the team to its
//! formation from every placement the supervisor admits. A rule that only
//! lowers the mover's own distance to ring 1 stalls wherever a follower must
//! first step aside for another (1 850 of formation3's 88 116 placements), so
//! the rule here is computed on the closed loop itself:
//!
//! - a *rank* per joint state: the attractor of the target states (every
//!   follower at rest in ring 1, the supervisor marked) in the game where the
//!   rule chooses commands and the plant chooses which pending crossing comes
//!   next. Rank 0: the targets. A state gets rank r + 1 when some command
//!   leads to rank r, or when some follower is in transit, every pending
//!   crossing is allowed and all of them lead to ranks ≤ r (waiting is then
//!   safe: every transit ends, by its certificate). A state where a follower
//!   at rest could not hold (its C0 refused) is never a target or a waiting
//!   state. With one move at a time the rank is the number of events to the
//!   formation along the closed loop;
//! - the rule, in a joint state of rank r > 0: the command whose target has
//!   the smallest rank, if that rank is below r (ties: the first follower,
//!   then the first label in `Label::ALL` order); otherwise wait for the
//!   next crossing. Every event lowers the rank, so every run from a ranked
//!   state reaches the formation; [`verify`] checks that from every admitted
//!   placement rather than taking it on trust.
//!
//! The rule is a table over the followers' local plant states ([`TeamPolicy`],
//! keys sorted): the simulator and the generated team controller
//! (`lower::team`, `emit::rust::team`) look their moves up in the same table.

use serde::Serialize;

use super::closed_loop::{JointLoop, LoopError, Step};
use crate::des::{BitSet, StateId};
use crate::hybrid::geometry::{Label, Region};

/// A rule that chooses the team's moves from the followers' local states.
pub trait MoveRule {
    /// The command to issue now (follower, label), or `None` to wait (or
    /// hold, at the formation).
    fn decide(&self, locals: &[StateId]) -> Option<(usize, Label)>;
}

/// The first bytes of a move rule's binary form, with its version.
const POLICY_MAGIC: &[u8; 8] = b"SCTCPOL1";

/// No rank: not in the attractor.
const UNRANKED: u16 = u16::MAX;

/// The rule of the module header, as a table.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TeamPolicy {
    /// Mixed radix of the keys: per follower, its plant's state count.
    radix: Vec<u64>,
    /// Keys of the joint states where the rule commands a move, sorted.
    keys: Vec<u64>,
    /// The move at each key: follower and label.
    moves: Vec<(u16, Label)>,
    /// The largest rank of an admitted placement: no run under the rule
    /// takes more events to reach the formation.
    pub longest: u32,
    /// Joint states reachable from the admitted placements, and ranked.
    pub reachable: u64,
    pub ranked: u64,
}

/// Why the rule could not be computed.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PolicyError {
    #[error(transparent)]
    Loop(#[from] LoopError),
    #[error(
        "the followers' plants have {0} joint local states, too many to key the move rule by (at most 2^64)"
    )]
    KeySpace(String),
    #[error(
        "a joint state is {0} events from the formation, more than the rule's table holds (65 534)"
    )]
    TooDeep(u32),
}

impl TeamPolicy {
    /// The rule on `lp` (module header).
    pub fn of(lp: &dyn JointLoop) -> Result<TeamPolicy, PolicyError> {
        let model = lp.model();
        let mut radix = Vec::with_capacity(model.len());
        let mut space: u64 = 1;
        for p in &model.plants {
            let n = p.automaton().num_states() as u64;
            space = space.checked_mul(n).ok_or_else(|| {
                PolicyError::KeySpace(
                    model
                        .plants
                        .iter()
                        .map(|p| p.automaton().num_states().to_string())
                        .collect::<Vec<_>>()
                        .join(" × "),
                )
            })?;
            radix.push(n);
        }
        let n = lp.num_states();
        let admitted = lp.admitted();
        let mut steps = Steps::of(lp, &admitted)?;
        let rank = ranks(lp, &mut steps)?;
        let reach = &steps.reach;
        let mut moves: Vec<(u64, (u16, Label))> = Vec::new();
        let mut loc = Vec::new();
        let mut ranked = 0u64;
        for x in reach.iter() {
            let r = rank[x];
            if r == UNRANKED {
                continue;
            }
            ranked += 1;
            if r == 0 {
                continue;
            }
            let best = steps
                .successors(x as u32)
                .filter_map(|(s, y)| match s {
                    Step::Command { follower, label } => {
                        Some((rank[y as usize], follower, label_order(label), label))
                    }
                    Step::Observe { .. } => None,
                })
                .min();
            if let Some((ry, follower, _, label)) = best
                && ry < r
            {
                lp.locals(x as u32, &mut loc);
                moves.push((key(&radix, &loc), (follower as u16, label)));
            }
        }
        moves.sort_unstable_by_key(|m| m.0);
        moves.dedup();
        if moves.windows(2).any(|w| w[0].0 == w[1].0) {
            return Err(LoopError::NotStateBased("the closed loop".into()).into());
        }
        let longest = admitted
            .iter()
            .map(|&(_, x)| rank[x as usize])
            .filter(|&r| r != UNRANKED)
            .max()
            .map_or(0, u32::from);
        debug_assert!(n >= reach.len());
        Ok(TeamPolicy {
            radix,
            keys: moves.iter().map(|m| m.0).collect(),
            moves: moves.iter().map(|m| m.1).collect(),
            longest,
            reachable: reach.count() as u64,
            ranked,
        })
    }

    /// The table's entries, in key order: (key, follower, label). The key of
    /// local states `s` is Σ_k s_k · Π_{j<k} radix_j ([`TeamPolicy::radix`]).
    pub fn entries(&self) -> impl Iterator<Item = (u64, usize, Label)> + '_ {
        self.keys
            .iter()
            .zip(&self.moves)
            .map(|(&k, &(f, l))| (k, usize::from(f), l))
    }

    /// Appends the table's binary form to `out` (for the run cache:
    /// `driver::kit`).
    pub fn encode_into(&self, out: &mut Vec<u8>) {
        let put64 = |out: &mut Vec<u8>, x: u64| out.extend_from_slice(&x.to_le_bytes());
        out.extend_from_slice(POLICY_MAGIC);
        put64(out, self.radix.len() as u64);
        for &r in &self.radix {
            put64(out, r);
        }
        put64(out, self.keys.len() as u64);
        for (&k, &(f, l)) in self.keys.iter().zip(&self.moves) {
            put64(out, k);
            out.extend_from_slice(&f.to_le_bytes());
            out.push(label_order(l) as u8);
        }
        out.extend_from_slice(&self.longest.to_le_bytes());
        put64(out, self.reachable);
        put64(out, self.ranked);
    }

    /// The table `encode_into` wrote, for followers whose plants have
    /// `radix` states each, and the bytes after it. Everything is checked
    /// (the radix against the followers' plants, keys sorted and in the key
    /// space, followers and labels in range): a table made for another
    /// model, or corrupted bytes, is refused.
    pub fn decode_prefix<'b>(
        bytes: &'b [u8],
        radix: &[u64],
    ) -> Result<(TeamPolicy, &'b [u8]), crate::des::codec::DecodeError> {
        use crate::des::codec::{DecodeError, Reader};
        let bad = |w: &str| DecodeError(format!("not a move rule: {w}"));
        let mut r = Reader { rest: bytes };
        if r.take(POLICY_MAGIC.len())? != POLICY_MAGIC {
            return Err(bad("wrong header"));
        }
        let followers = r.u64()?;
        if followers != radix.len() as u64 {
            return Err(bad("another number of followers"));
        }
        for &want in radix {
            if r.u64()? != want {
                return Err(bad("made for other plants"));
            }
        }
        let space = radix
            .iter()
            .try_fold(1u64, |s, &n| s.checked_mul(n))
            .ok_or_else(|| bad("key space too large"))?;
        let n = r.u64()?;
        if n.saturating_mul(11) > r.rest.len() as u64 {
            return Err(bad("truncated"));
        }
        let mut keys = Vec::with_capacity(n as usize);
        let mut moves = Vec::with_capacity(n as usize);
        for _ in 0..n {
            let k = r.u64()?;
            let f = r.take(2)?;
            let f = u16::from_le_bytes([f[0], f[1]]);
            let l = *Label::ALL
                .get(usize::from(r.u8()?))
                .ok_or_else(|| bad("unknown label"))?;
            if k >= space || keys.last().is_some_and(|&p| p >= k) || usize::from(f) >= radix.len() {
                return Err(bad("keys unsorted or out of range"));
            }
            keys.push(k);
            moves.push((f, l));
        }
        let longest = r.u32()?;
        let reachable = r.u64()?;
        let ranked = r.u64()?;
        Ok((
            TeamPolicy {
                radix: radix.to_vec(),
                keys,
                moves,
                longest,
                reachable,
                ranked,
            },
            r.rest,
        ))
    }

    /// Per follower, its plant's number of states: the radix of the keys.
    pub fn radix(&self) -> &[u64] {
        &self.radix
    }

    /// How many joint states the rule commands a move in.
    pub fn len(&self) -> usize {
        self.keys.len()
    }

    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }
}

impl MoveRule for TeamPolicy {
    fn decide(&self, locals: &[StateId]) -> Option<(usize, Label)> {
        let k = key(&self.radix, locals);
        self.keys
            .binary_search(&k)
            .ok()
            .map(|i| (usize::from(self.moves[i].0), self.moves[i].1))
    }
}

/// The key of local states (little-endian mixed radix).
fn key(radix: &[u64], locals: &[StateId]) -> u64 {
    let mut k = 0u64;
    for (i, &s) in locals.iter().enumerate().rev() {
        k = k * radix[i] + u64::from(s);
    }
    k
}

fn label_order(l: Label) -> usize {
    Label::ALL
        .iter()
        .position(|&m| m == l)
        .unwrap_or(usize::MAX)
}

/// The steps of a closed loop between the states reachable from its
/// admitted placements, asked of the loop once per state and kept as
/// tables, forwards and backwards: the ranks and the rule read a state's
/// successors up to three times and its predecessors once, and an implicit
/// loop computes each from the plants and the modules (10^6 states).
/// A step is kept as a code ([`Steps::code`]), 8 bytes with its target.
/// The facts the ranks read of each state are asked with its steps
/// ([`JointLoop::successors_with_facts`]) and kept too.
struct Steps {
    reach: BitSet,
    /// The reachable targets where every follower may hold: rank 0.
    targets: BitSet,
    /// Per reachable state, its pending crossings while none is known to
    /// lead into the attractor (the ranks' `left`): its allowed crossings
    /// when waiting is safe there (it holds, every pending crossing is
    /// allowed, and there is one), `NEVER` otherwise.
    wait: Vec<u8>,
    /// Per state, its row of successors: `succ[start[x]..end[x]]`.
    start: Vec<u32>,
    end: Vec<u32>,
    succ: Vec<(u32, u32)>,
    /// Per state, its reachable predecessors: `pred[pred_off[y]..pred_off[y + 1]]`.
    pred_off: Vec<u32>,
    pred: Vec<(u32, u32)>,
}

/// The tables [`Steps::of`] fills, row by row.
struct Rows<'a> {
    start: &'a mut Vec<u32>,
    end: &'a mut Vec<u32>,
    succ: &'a mut Vec<(u32, u32)>,
    targets: &'a mut BitSet,
    wait: &'a mut Vec<u8>,
}

impl Rows<'_> {
    /// Asks `lp` for the steps and facts of `x` and records them.
    fn fill(
        &mut self,
        lp: &dyn JointLoop,
        x: u32,
        out: &mut Vec<(Step, u32)>,
    ) -> Result<(), PolicyError> {
        let facts = lp.successors_with_facts(x, out);
        let x = x as usize;
        self.start[x] = Steps::offset(self.succ.len())?;
        let mut allowed = 0usize;
        for &(step, y) in out.iter() {
            allowed += usize::from(matches!(step, Step::Observe { .. }));
            self.succ.push((Steps::code(step), y));
        }
        self.end[x] = Steps::offset(self.succ.len())?;
        if facts.target && facts.holds {
            self.targets.insert(x);
        }
        if facts.holds && allowed == facts.pending && allowed > 0 {
            self.wait[x] = u8::try_from(allowed).unwrap_or(NEVER).min(NEVER - 1);
        }
        Ok(())
    }
}

impl Steps {
    /// The states reachable from the admitted placements, and their steps.
    fn of(lp: &dyn JointLoop, admitted: &[(Vec<Region>, u32)]) -> Result<Steps, PolicyError> {
        let n = lp.num_states();
        let mut reach = BitSet::new(n);
        let mut targets = BitSet::new(n);
        let mut wait = vec![NEVER; n];
        let mut start = vec![0u32; n];
        let mut end = vec![0u32; n];
        let mut succ: Vec<(u32, u32)> = Vec::new();
        let mut stack: Vec<u32> = Vec::new();
        for &(_, x) in admitted {
            if reach.insert(x as usize) {
                stack.push(x);
            }
        }
        let mut out = Vec::new();
        let mut rows = Rows {
            start: &mut start,
            end: &mut end,
            succ: &mut succ,
            targets: &mut targets,
            wait: &mut wait,
        };
        while let Some(x) = stack.pop() {
            rows.fill(lp, x, &mut out)?;
            let x = x as usize;
            for &(_, y) in &rows.succ[rows.start[x] as usize..rows.end[x] as usize] {
                if reach.insert(y as usize) {
                    stack.push(y);
                }
            }
        }
        let mut pred_off = vec![0u32; n + 1];
        for x in reach.iter() {
            for &(_, y) in &succ[start[x] as usize..end[x] as usize] {
                pred_off[y as usize + 1] += 1;
            }
        }
        for y in 0..n {
            pred_off[y + 1] += pred_off[y];
        }
        let mut fill = pred_off.clone();
        let mut pred = vec![(0u32, 0u32); pred_off[n] as usize];
        for x in reach.iter() {
            for &(c, y) in &succ[start[x] as usize..end[x] as usize] {
                let slot = &mut fill[y as usize];
                pred[*slot as usize] = (c, x as u32);
                *slot += 1;
            }
        }
        Ok(Steps {
            reach,
            targets,
            wait,
            start,
            end,
            succ,
            pred_off,
            pred,
        })
    }

    fn offset(len: usize) -> Result<u32, PolicyError> {
        u32::try_from(len).map_err(|_| PolicyError::Loop(LoopError::TooLarge(len as u64)))
    }

    /// A step as a number: the follower times 8, plus 0 for its crossing or
    /// 1 + the label's place in [`Label::ALL`] for a command.
    fn code(step: Step) -> u32 {
        match step {
            Step::Observe { follower } => (follower as u32) << 3,
            Step::Command { follower, label } => {
                (follower as u32) << 3 | (1 + label_order(label) as u32)
            }
        }
    }

    fn step(code: u32) -> Step {
        let follower = (code >> 3) as usize;
        match code & 7 {
            0 => Step::Observe { follower },
            l => Step::Command {
                follower,
                label: Label::ALL[l as usize - 1],
            },
        }
    }

    /// The allowed steps of reachable state `x`, with their targets.
    fn successors(&self, x: u32) -> impl Iterator<Item = (Step, u32)> + '_ {
        let x = x as usize;
        self.succ[self.start[x] as usize..self.end[x] as usize]
            .iter()
            .map(|&(c, y)| (Self::step(c), y))
    }

    /// The reachable states with a step to `y`, with that step.
    fn predecessors(&self, y: u32) -> impl Iterator<Item = (Step, u32)> + '_ {
        let y = y as usize;
        self.pred[self.pred_off[y] as usize..self.pred_off[y + 1] as usize]
            .iter()
            .map(|&(c, x)| (Self::step(c), x))
    }
}

/// A state where waiting is not safe ([`Steps::wait`]).
const NEVER: u8 = u8::MAX - 1;

/// The attractor ranks of the module header, over the reachable states.
fn ranks(lp: &dyn JointLoop, steps: &mut Steps) -> Result<Vec<u16>, PolicyError> {
    let n = lp.num_states();
    let mut rank = vec![UNRANKED; n];
    // Pending crossings of a waiting state not yet known to lead into the
    // attractor (NEVER when waiting is not safe there).
    let mut left = std::mem::take(&mut steps.wait);
    let steps = &*steps;
    let reach = &steps.reach;
    let mut current: Vec<u32> = steps.targets.iter().map(|x| x as u32).collect();
    for &x in &current {
        rank[x as usize] = 0;
    }
    let mut level: u32 = 0;
    while !current.is_empty() {
        let next_rank = level + 1;
        if next_rank >= u32::from(UNRANKED) {
            return Err(PolicyError::TooDeep(next_rank));
        }
        let mut next = Vec::new();
        for &y in &current {
            for (step, x) in steps.predecessors(y) {
                let xi = x as usize;
                if !reach.contains(xi) || rank[xi] != UNRANKED {
                    continue;
                }
                match step {
                    Step::Command { .. } => {
                        rank[xi] = next_rank as u16;
                        next.push(x);
                    }
                    Step::Observe { .. } => {
                        if left[xi] != NEVER {
                            left[xi] -= 1;
                            if left[xi] == 0 {
                                rank[xi] = next_rank as u16;
                                next.push(x);
                            }
                        }
                    }
                }
            }
        }
        current = next;
        level = next_rank;
    }
    Ok(rank)
}

/// How a rule fails.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub enum RuleFailureKind {
    /// Nobody is commanded and nobody is in transit, outside the formation.
    Stall,
    /// The rule commands a move the closed loop does not allow.
    Refused { follower: usize, label: Label },
    /// A follower at rest cannot hold: its C0 is refused.
    CannotHold,
    /// A pending crossing is refused by the supervisor.
    CrossingRefused,
    /// The rule can go round a cycle of joint states for ever; the cycle's
    /// steps, from the state reported.
    Cycle { steps: Vec<Step> },
}

/// A placement from which the rule does not bring the team to its formation.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RuleFailure {
    pub placement: Vec<Region>,
    /// The steps from the placement to `state`.
    pub path: Vec<Step>,
    /// The joint state where it fails, and that state as text.
    pub state: u32,
    pub state_text: String,
    pub kind: RuleFailureKind,
}

/// What [`verify`] found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RuleCheck {
    /// Placements the supervisor admits.
    pub placements: usize,
    /// Of which the rule fails from.
    pub failing: usize,
    /// Joint states visited under the rule.
    pub explored: usize,
    /// Distinct joint states where the rule fails.
    pub dead_ends: usize,
    /// The most events the rule takes from an admitted placement to the
    /// formation (over the placements it succeeds from).
    pub longest: u32,
    /// The first placement it fails from (in placement order), with where.
    pub failure: Option<RuleFailure>,
}

impl RuleCheck {
    pub fn holds(&self) -> bool {
        self.failing == 0
    }
}

/// A state's result under the rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Visit {
    /// On the current depth-first path.
    OnStack,
    /// Every path from it reaches the formation, in at most this many events.
    Reaches(u32),
    /// Some path from it fails.
    Fails,
}

/// Each joint state's [`Visit`], in a dense table (the states are
/// `0..num_states()`), and how many states have one.
struct Memo {
    /// 0: not visited; 1: on the stack; 2: fails; 3 + d: reaches in d.
    codes: Vec<u32>,
    len: usize,
}

impl Memo {
    fn new(n: usize) -> Memo {
        Memo {
            codes: vec![0; n],
            len: 0,
        }
    }

    fn get(&self, x: u32) -> Option<Visit> {
        match self.codes[x as usize] {
            0 => None,
            1 => Some(Visit::OnStack),
            2 => Some(Visit::Fails),
            c => Some(Visit::Reaches(c - 3)),
        }
    }

    fn insert(&mut self, x: u32, v: Visit) {
        let slot = &mut self.codes[x as usize];
        if *slot == 0 {
            self.len += 1;
        }
        *slot = match v {
            Visit::OnStack => 1,
            Visit::Fails => 2,
            Visit::Reaches(d) => d.saturating_add(3),
        };
    }
}

/// The children of `x` under `rule`, or why the rule fails at `x`; `Ok(None)`
/// at the formation.
fn expand(
    lp: &dyn JointLoop,
    rule: &dyn MoveRule,
    x: u32,
    loc: &mut Vec<StateId>,
    succ: &mut Vec<(Step, u32)>,
) -> Result<Option<Vec<(Step, u32)>>, RuleFailureKind> {
    // One query for the steps and facts (a modular loop computes each
    // from the modules' states at x).
    let facts = lp.successors_with_facts(x, succ);
    if facts.target {
        return if facts.holds {
            Ok(None)
        } else {
            Err(RuleFailureKind::CannotHold)
        };
    }
    lp.locals(x, loc);
    match rule.decide(loc) {
        Some((follower, label)) => {
            let step = Step::Command { follower, label };
            match succ.iter().find(|(s, _)| *s == step) {
                Some(&c) => Ok(Some(vec![c])),
                None => Err(RuleFailureKind::Refused { follower, label }),
            }
        }
        None => {
            if !facts.holds {
                return Err(RuleFailureKind::CannotHold);
            }
            let pending = facts.pending;
            if pending == 0 {
                return Err(RuleFailureKind::Stall);
            }
            let obs: Vec<(Step, u32)> = succ
                .iter()
                .copied()
                .filter(|(s, _)| matches!(s, Step::Observe { .. }))
                .collect();
            if obs.len() < pending {
                return Err(RuleFailureKind::CrossingRefused);
            }
            Ok(Some(obs))
        }
    }
}

/// Explores `lp` under `rule` from every admitted placement: the rule's
/// command must be allowed, waiting must be possible (someone in transit,
/// every resting follower able to hold, every pending crossing allowed),
/// and every path must end at the formation without a cycle. The plant's
/// choice of which pending crossing comes first is explored in full; a
/// state's verdict is shared by every path through it.
pub fn verify(lp: &dyn JointLoop, rule: &dyn MoveRule) -> RuleCheck {
    struct Frame {
        x: u32,
        children: Vec<(Step, u32)>,
        next: usize,
        depth: u32,
    }
    let admitted = lp.admitted();
    let mut memo = Memo::new(lp.num_states());
    let mut check = RuleCheck {
        placements: admitted.len(),
        failing: 0,
        explored: 0,
        dead_ends: 0,
        longest: 0,
        failure: None,
    };
    let (mut loc, mut succ) = (Vec::new(), Vec::new());
    for (placement, start) in &admitted {
        let mut frames: Vec<Frame> = Vec::new();
        // path[i] is the step from frames[i].x to the next frame's state.
        let mut path: Vec<Step> = Vec::new();
        // Where the rule fails on this placement's paths (a new dead end),
        // or None when it only meets a state already known to fail.
        let mut failure: Option<(u32, RuleFailureKind)> = None;
        let mut failed = false;
        let mut result = 0u32;
        let mut todo: Option<(Option<Step>, u32)> = Some((None, *start));
        loop {
            if let Some((step, x)) = todo.take() {
                match memo.get(x) {
                    Some(Visit::Reaches(d)) => match frames.last_mut() {
                        Some(top) => top.depth = top.depth.max(d + 1),
                        None => result = d,
                    },
                    Some(Visit::Fails) => failed = true,
                    Some(Visit::OnStack) => {
                        let i = frames
                            .iter()
                            .position(|f| f.x == x)
                            .expect("a state on the stack has a frame");
                        let mut steps = path[i..].to_vec();
                        steps.extend(step);
                        failure = Some((x, RuleFailureKind::Cycle { steps }));
                        failed = true;
                    }
                    None => match expand(lp, rule, x, &mut loc, &mut succ) {
                        Ok(None) => {
                            memo.insert(x, Visit::Reaches(0));
                            match frames.last_mut() {
                                Some(top) => top.depth = top.depth.max(1),
                                None => result = 0,
                            }
                        }
                        Ok(Some(children)) => {
                            memo.insert(x, Visit::OnStack);
                            path.extend(step);
                            frames.push(Frame {
                                x,
                                children,
                                next: 0,
                                depth: 0,
                            });
                        }
                        Err(kind) => {
                            path.extend(step);
                            memo.insert(x, Visit::Fails);
                            failure = Some((x, kind));
                            failed = true;
                        }
                    },
                }
            }
            if failed {
                break;
            }
            let Some(top) = frames.last_mut() else {
                break;
            };
            if top.next < top.children.len() {
                let (step, y) = top.children[top.next];
                top.next += 1;
                todo = Some((Some(step), y));
                continue;
            }
            let done = frames.pop().expect("a frame");
            memo.insert(done.x, Visit::Reaches(done.depth));
            if !frames.is_empty() {
                path.pop();
            }
            match frames.last_mut() {
                Some(parent) => parent.depth = parent.depth.max(done.depth + 1),
                None => result = done.depth,
            }
        }
        if failed {
            check.failing += 1;
            for f in &frames {
                memo.insert(f.x, Visit::Fails);
            }
            if let Some((x, kind)) = failure {
                check.dead_ends += 1;
                if check.failure.is_none() {
                    check.failure = Some(RuleFailure {
                        placement: placement.clone(),
                        path: path.clone(),
                        state: x,
                        state_text: lp.describe(x),
                        kind,
                    });
                }
            }
        } else {
            check.longest = check.longest.max(result);
        }
    }
    check.explored = memo.len;
    check
}
