//! The runtime of a generated guard-form supervisor (`emit::rust::guard`):
//! this file is copied verbatim into every generated controller, after its
//! header and before its tables, and is compiled as part of sctc so that
//! the code users get is code the test suite builds. It uses only `core`.
//!
//! The supervisor's state is one location per component (plant and
//! requirement automata). An event is *possible* when every component that
//! has it in its alphabet can take it, and *enabled* when its guard holds:
//! a decision diagram over the locations' bits, true for every
//! uncontrollable event. The closed loop takes an event when it is both.

/// "No transition" / "not in the alphabet" in the tables.
pub const NONE: u32 = u32::MAX;

/// A guard node: if bit `shift` of component `component`'s location is 1,
/// go to `hi`, else to `lo`. Ids 0 and 1 are false and true; id k ≥ 2 is
/// node k − 2.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Node {
    pub component: u16,
    pub shift: u8,
    pub lo: u32,
    pub hi: u32,
}

/// One component: its initial location, the index of each event in its
/// alphabet (`NONE` when it does not have it) and its transitions,
/// `next[location * locals + local event]`.
#[derive(Clone, Copy, Debug)]
pub struct Component {
    pub name: &'static str,
    pub initial: u32,
    pub locals: u32,
    pub local: &'static [u32],
    pub next: &'static [u32],
}

/// Everything a supervisor reads.
#[derive(Clone, Copy, Debug)]
pub struct Tables {
    pub events: &'static [&'static str],
    pub controllable: &'static [bool],
    pub components: &'static [Component],
    pub nodes: &'static [Node],
    /// Per event, the root of its guard.
    pub guards: &'static [u32],
}

/// Why an event was refused by [`Supervisor::step`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refused {
    /// No such event.
    Unknown,
    /// A component cannot take it in its current location.
    Impossible,
    /// The supervisor disables it here.
    Disabled,
}

/// A guard-form supervisor over `N` components.
#[derive(Clone, Copy, Debug)]
pub struct Supervisor<const N: usize> {
    tables: &'static Tables,
    state: [u32; N],
}

impl<const N: usize> Supervisor<N> {
    /// The supervisor in its initial state.
    pub fn new(tables: &'static Tables) -> Self {
        let mut state = [0; N];
        let mut c = 0;
        while c < N {
            state[c] = tables.components[c].initial;
            c += 1;
        }
        Supervisor { tables, state }
    }

    /// The location of every component.
    pub fn state(&self) -> &[u32; N] {
        &self.state
    }

    /// The event called `name`.
    pub fn event(&self, name: &str) -> Option<usize> {
        self.tables.events.iter().position(|&e| e == name)
    }

    /// Can every component that has `event` take it now?
    pub fn possible(&self, event: usize) -> bool {
        self.tables
            .components
            .iter()
            .zip(self.state.iter())
            .all(|(c, &x)| match c.local[event] {
                NONE => true,
                l => c.next[x as usize * c.locals as usize + l as usize] != NONE,
            })
    }

    /// Does the guard of `event` hold now? Always for an uncontrollable event.
    pub fn enabled(&self, event: usize) -> bool {
        let mut k = self.tables.guards[event];
        loop {
            match k {
                0 => return false,
                1 => return true,
                _ => {
                    let n = self.tables.nodes[(k - 2) as usize];
                    let bit = (self.state[n.component as usize] >> n.shift) & 1;
                    k = if bit == 1 { n.hi } else { n.lo };
                }
            }
        }
    }

    /// Possible and enabled: the closed loop may take `event`.
    pub fn allows(&self, event: usize) -> bool {
        event < self.tables.events.len() && self.possible(event) && self.enabled(event)
    }

    /// Takes `event`: every component that has it moves. A controllable
    /// event the guard disables is refused (the state is unchanged); an
    /// uncontrollable one is taken whenever it is possible.
    pub fn step(&mut self, event: usize) -> Result<(), Refused> {
        if event >= self.tables.events.len() {
            return Err(Refused::Unknown);
        }
        if !self.possible(event) {
            return Err(Refused::Impossible);
        }
        if !self.enabled(event) {
            return Err(Refused::Disabled);
        }
        for (c, x) in self.tables.components.iter().zip(self.state.iter_mut()) {
            let l = c.local[event];
            if l != NONE {
                *x = c.next[*x as usize * c.locals as usize + l as usize];
            }
        }
        Ok(())
    }
}
