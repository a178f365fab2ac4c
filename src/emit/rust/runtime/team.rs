// The generated team controller's `Team`, included into every
// `V_team_controller.rs` by `emit::rust` (its items are parsed and appended
// after the tables it refers to). It is real Rust: the tests compile it
// inside generated files with rustc and clippy at `-D warnings`.

/// An event some module refused: the event and the module.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rejected {
    pub event: Event,
    pub module: usize,
}

/// The modules' states, every follower's plant state and running label.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Team {
    /// Each module's current state.
    pub states: [u32; NUM_MODULES],
    /// Each follower's local plant state (`U`, `R[i,j]`, `T[s>t]`).
    pub locals: [u32; FOLLOWERS],
    /// Each follower's label as `Label::index` (0 is C0, holding).
    pub labels: [u8; FOLLOWERS],
}

impl Default for Team {
    fn default() -> Self {
        Self::new()
    }
}

/// The rule's move for the followers' local states `locals`: (follower,
/// label index), or `None` to wait (or hold, at the formation).
pub fn policy_move(locals: &[u32; FOLLOWERS]) -> Option<(usize, u8)> {
    let mut key: u64 = 0;
    for k in (0..FOLLOWERS).rev() {
        key = key * POLICY_RADIX[k] + u64::from(locals[k]);
    }
    let k = POLICY_KEYS.binary_search(&key).ok()?;
    let m = POLICY_MOVES[k];
    Some((usize::from(m / 8), m % 8))
}

impl Team {
    /// Every module in its initial state, no follower placed, every follower holding.
    pub const fn new() -> Self {
        Team { states: INITIAL_STATES, locals: PLANT_INITIAL_STATES, labels: [0; FOLLOWERS] }
    }

    /// The states after `event`, broadcast to every module that shares it,
    /// or the first module that refuses it.
    pub fn after(&self, event: Event) -> Result<[u32; NUM_MODULES], Rejected> {
        let mut next = self.states;
        for &m in modules_of(follower_of(event)) {
            match module_successor(m, next[m], event) {
                Some(x) => next[m] = x,
                None => return Err(Rejected { event, module: m }),
            }
        }
        Ok(next)
    }

    /// Takes follower `k`'s own event `local` (its number within the
    /// follower): in every module that shares it, and in its plant.
    fn take(&mut self, k: usize, local: Event) -> Result<(), Rejected> {
        let event = EVENT_BASE[k] + local;
        let next = self.after(event)?;
        let Some(x) = plant_successor(k, self.locals[k], local) else {
            return Err(Rejected { event, module: NUM_MODULES + k });
        };
        self.states = next;
        self.locals[k] = x;
        Ok(())
    }

    /// Follower k's running label, as `Label::index` of its module's `Label`.
    pub fn label(&self, k: usize) -> u8 {
        self.labels[k]
    }

    /// Places follower `k` in R\[i,j\] (`region_index` = its `Region::index`);
    /// the followers are placed once each, in order.
    pub fn place(&mut self, k: usize, region_index: usize) -> Result<(), Rejected> {
        let regions = (EVENT_BASE[k + 1] - EVENT_BASE[k]) as usize / 2 - 2;
        self.take(k, (5 + regions + region_index) as Event)
    }

    /// Follower `k` entered the region with index `region_index`: its
    /// observation, after which it holds (C0) until the next decision.
    pub fn observe(&mut self, k: usize, region_index: usize) -> Result<(), Rejected> {
        self.take(k, (5 + region_index) as Event)?;
        self.labels[k] = 0;
        Ok(())
    }

    /// The move rule: while its table has a move for the followers' local
    /// states, command it (a follower commanded once per call at most).
    /// Returns which followers were commanded. A move the modules refuse
    /// is not taken (it never happens for the rule sctc computed from these
    /// modules).
    pub fn decide(&mut self) -> [bool; FOLLOWERS] {
        let mut commanded = [false; FOLLOWERS];
        while let Some((k, l)) = policy_move(&self.locals) {
            if k >= FOLLOWERS
                || commanded[k]
                || self.labels[k] != 0
                || self.take(k, Event::from(l)).is_err()
            {
                break;
            }
            self.labels[k] = l;
            commanded[k] = true;
        }
        commanded
    }

    /// Whether the team is in its formation: every follower at rest in
    /// ring 1 (the rule then holds everyone for ever).
    pub fn in_formation(&self) -> bool {
        (0..FOLLOWERS).all(|k| self.labels[k] == 0 && plant_marked(k, self.locals[k]))
    }

    /// Follower k's local plant state.
    pub fn local(&self, k: usize) -> u32 {
        self.locals[k]
    }

    /// Whether every module enables C0 for follower `k` (holding is allowed).
    pub fn may_hold(&self, k: usize) -> bool {
        self.after(EVENT_BASE[k]).is_ok()
    }
}
