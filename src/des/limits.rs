//! Resource limits of the algorithms that build state spaces (products,
//! subset constructions): a tiny input can describe a product of 10^20
//! states, and filling memory until the allocator aborts is not an answer.
//!
//! Each construction counts the states it has made and stops with
//! [`DesError::StateLimit`](super::DesError::StateLimit) past
//! [`Limits::max_states`]. State ids and CSR offsets are `u32`, so 2^32 - 1
//! states or transitions is a hard ceiling whatever the limit says. The
//! optional progress callback lets a caller draw a bar; des/ itself does
//! no I/O.

use super::control::DesError;

/// The default state limit of a command. A product state costs about 40
/// bytes in its tables plus 8 bytes per transition and its name; at the
/// ~250 bytes a state of a 20-component composition takes, 50 million
/// states fit in 12.5 GB, half of a 24 GB machine, and the formation plant
/// of 401×1441 regions (1.15 million states) is far below.
pub const DEFAULT_MAX_STATES: usize = 50_000_000;

/// The hard ceiling: state ids and edge offsets are `u32`.
const ID_CEILING: usize = u32::MAX as usize - 1;

/// How often (in states expanded) a construction reports progress.
const PROGRESS_EVERY: usize = 1 << 16;

/// What a construction is allowed to build, and whom to tell how far it got.
#[derive(Clone, Copy)]
pub struct Limits<'a> {
    pub max_states: usize,
    /// Called now and then with the number of states built so far.
    pub progress: Option<&'a (dyn Fn(usize) + Sync)>,
}

impl Limits<'_> {
    /// No limit but the hard ceiling of `u32` ids.
    pub const NONE: Limits<'static> = Limits {
        max_states: usize::MAX,
        progress: None,
    };

    pub fn new(max_states: usize) -> Self {
        Limits {
            max_states,
            progress: None,
        }
    }

    /// Ok while `states` and `transitions` fit; `what` names the
    /// construction for the error. Reports progress every
    /// [`PROGRESS_EVERY`]-th expanded state `k`.
    #[inline]
    pub(crate) fn check(
        &self,
        what: impl FnOnce() -> String,
        k: usize,
        states: usize,
        transitions: usize,
    ) -> Result<(), DesError> {
        if states > self.max_states.min(ID_CEILING) || transitions > ID_CEILING {
            return Err(DesError::StateLimit {
                what: what(),
                limit: self.max_states.min(ID_CEILING),
                transitions: transitions > ID_CEILING,
            });
        }
        if k.is_multiple_of(PROGRESS_EVERY)
            && let Some(p) = self.progress
        {
            p(states);
        }
        Ok(())
    }
}
