// The generated controllers' supervisor lookups and state machine, included into every `controller.rs`
// and team controller by `emit::rust` (its items are parsed and appended
// after the tables it refers to, which the generated file defines). It is
// real Rust: the tests compile it inside generated files with rustc and
// clippy at `-D warnings`.

/// The target of `state` under `event`, if the supervisor has that transition.
pub fn successor(state: State, event: Event) -> Option<State> {
    let lo = TRANSITION_OFFSETS[state as usize] as usize;
    let hi = TRANSITION_OFFSETS[state as usize + 1] as usize;
    match TRANSITION_EVENTS[lo..hi].binary_search(&event) {
        Ok(k) => Some(TRANSITION_TARGETS[lo + k]),
        Err(_) => None,
    }
}

/// The controllers the supervisor enables in `state`, as [`Label::index`] values.
pub fn enabled_labels(state: State) -> &'static [u8] {
    let lo = ENABLED_OFFSETS[state as usize] as usize;
    let hi = ENABLED_OFFSETS[state as usize + 1] as usize;
    &ENABLED_LABELS[lo..hi]
}

/// The name of a supervisor event.
pub fn event_name(event: Event) -> Option<&'static str> {
    EVENT_NAMES.get(event as usize).copied()
}

/// What the Detector tells the supervisor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Observation {
    /// The follower entered this region: the event O\[i,j\].
    Region(Region),
    /// The leader is in the region the follower would enter next: the event Ob.
    LeaderAhead,
}

impl Observation {
    /// The observation's supervisor event, or [`NO_EVENT`] when the supervisor does not mention it.
    pub fn event(self) -> Event {
        match self {
            Observation::Region(r) => {
                if r.is_valid() { OBSERVATION_EVENTS[r.index()] } else { NO_EVENT }
            }
            Observation::LeaderAhead => LEADER_WARNING,
        }
    }
}

/// What the supervisor tells the Actuator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Command {
    /// Run this controller.
    Run(Label),
    /// No controller is enabled until a further observation arrives (after
    /// O\[i,j\] of a region whose inward neighbour holds the leader, the
    /// supervisor waits for Ob).
    Wait,
}

/// An observation the supervisor cannot take in its current state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rejected {
    pub state: State,
    pub observation: Observation,
}

/// The supervisor as a state machine over observations.
///
/// A region change O\[i,j\] is the outcome of the controller that was
/// running, so `observe` first takes the pending command's event (when a
/// controller is commanded) and then O\[i,j\]. The leader warning Ob arrives
/// together with the O\[i,j\] of the region it concerns, before any
/// controller acts there, so it is taken in the current state. An
/// observation the supervisor does not mention is not restricted by it:
/// O\[i,j\] then only completes the pending command, Ob changes nothing. This
/// is how sctc's simulator steps a supervisor. Call `observe` once per
/// region change, not on every reading.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Supervisor {
    state: State,
}

impl Default for Supervisor {
    fn default() -> Self {
        Supervisor::new()
    }
}

impl Supervisor {
    /// The supervisor in its initial state, before the first observation.
    pub const fn new() -> Self {
        Supervisor { state: INITIAL_STATE }
    }

    /// The current state.
    pub const fn state(&self) -> State {
        self.state
    }

    /// The command in the current state: the first enabled controller in
    /// [`Label::ALL`] order, or [`Command::Wait`].
    pub fn command(&self) -> Command {
        match enabled_labels(self.state).first() {
            Some(&k) => Command::Run(Label::ALL[k as usize]),
            None => Command::Wait,
        }
    }

    /// The state after the pending command, or the current one when there is none.
    fn after_command(&self) -> State {
        match self.command() {
            Command::Run(label) => {
                successor(self.state, LABEL_EVENTS[label.index()]).unwrap_or(self.state)
            }
            Command::Wait => self.state,
        }
    }

    /// Steps on an observation (see the type's docs) and returns the new
    /// command. A region outside the partition is rejected.
    pub fn observe(&mut self, observation: Observation) -> Result<Command, Rejected> {
        let from = match observation {
            Observation::Region(r) => {
                if !r.is_valid() {
                    return Err(Rejected { state: self.state, observation });
                }
                self.after_command()
            }
            Observation::LeaderAhead => self.state,
        };
        let event = observation.event();
        if event == NO_EVENT {
            self.state = from;
            return Ok(self.command());
        }
        match successor(from, event) {
            Some(next) => {
                self.state = next;
                Ok(self.command())
            }
            None => Err(Rejected { state: self.state, observation }),
        }
    }
}
