//! Resource limits of the algorithms that build state spaces (products,
//! subset constructions, synthesis): a tiny input can describe a product
//! of 10^20 states, and filling memory until the allocator aborts is not an
//! answer.
//!
//! Each construction counts the states it has made and stops with
//! [`DesError::StateLimit`](super::DesError::StateLimit) past
//! [`Limits::max_states`]. It also counts the heap bytes of its growing
//! tables (their capacities) plus what its caller says it will need per
//! state and transition afterwards ([`Cost`]), and stops with
//! [`DesError::MemoryLimit`](super::DesError::MemoryLimit) past
//! [`Limits::max_bytes`], which the binary derives from the memory actually
//! available (des/ itself does no I/O). The tables grow by fallible
//! allocation ([`try_push`]), so an allocation the system refuses anyway
//! (`ulimit -v`, a machine that is filling up) ends in
//! [`DesError::OutOfMemory`](super::DesError::OutOfMemory), not an abort.
//! State ids and CSR offsets are `u32`, so 2^32 - 1 states or transitions
//! is a hard ceiling whatever the limit says. The optional progress
//! callback lets a caller draw a bar.

use super::control::DesError;
use std::collections::TryReserveError;

/// The default state limit of a command. Measured (docs/benchmarks.md,
/// "What a state costs", whole commands at about 8 transitions a state):
/// a composition peaks at about 110 bytes a state, a determinisation at
/// 110, a synthesis at 200–280 with its plant; so 50 million states need
/// at most about 12.5 GB, half of this project's 24 GB machine. On a
/// smaller machine the memory limit (from the memory available) stops a
/// construction first.
pub const DEFAULT_MAX_STATES: usize = 50_000_000;

/// What the hints say a state of a composition or synthesis costs at its
/// peak, in bytes: the largest of the measured figures, rounded up.
pub const BYTES_PER_STATE: usize = 250;

/// The hard ceiling: state ids and edge offsets are `u32`.
const ID_CEILING: usize = u32::MAX as usize - 1;

/// How often (in states expanded) a construction reports progress.
const PROGRESS_EVERY: usize = 1 << 16;

/// What a construction is allowed to build, and whom to tell how far it got.
#[derive(Clone, Copy)]
pub struct Limits<'a> {
    pub max_states: usize,
    /// The most heap bytes a construction may hold at once (its tables and
    /// what its caller needs per state afterwards); `usize::MAX` for none.
    pub max_bytes: usize,
    /// Called now and then with the number of states built so far.
    pub progress: Option<&'a (dyn Fn(usize) + Sync)>,
}

/// The limits of a command as plain data (no callback), for options and
/// requests that derive `Clone`, `Debug` and `PartialEq`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Budget {
    pub max_states: usize,
    pub max_bytes: usize,
}

impl Default for Budget {
    /// [`DEFAULT_MAX_STATES`] and no memory limit (the binary sets one from
    /// the memory available).
    fn default() -> Self {
        Budget {
            max_states: DEFAULT_MAX_STATES,
            max_bytes: usize::MAX,
        }
    }
}

impl Budget {
    pub fn limits(&self) -> Limits<'static> {
        Limits {
            max_states: self.max_states,
            max_bytes: self.max_bytes,
            progress: None,
        }
    }
}

/// What a construction's caller will hold besides the construction's own
/// tables, per state and per transition of the result (and a fixed part,
/// such as an earlier operand kept alive): counted against
/// [`Limits::max_bytes`] while the construction grows, so that the limit is
/// met before the memory is spent, not after.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Cost {
    pub fixed: usize,
    pub per_state: usize,
    pub per_transition: usize,
}

impl Cost {
    pub(crate) fn of(&self, states: usize, transitions: usize) -> usize {
        self.fixed
            .saturating_add(self.per_state.saturating_mul(states))
            .saturating_add(self.per_transition.saturating_mul(transitions))
    }
}

impl Limits<'_> {
    /// No limit but the hard ceiling of `u32` ids.
    pub const NONE: Limits<'static> = Limits {
        max_states: usize::MAX,
        max_bytes: usize::MAX,
        progress: None,
    };

    /// At most `max_states` states, no memory limit.
    pub fn new(max_states: usize) -> Self {
        Limits {
            max_states,
            max_bytes: usize::MAX,
            progress: None,
        }
    }

    /// Ok while `states` and `transitions` fit and the construction holds
    /// at most `bytes` within the memory limit; `what` names the
    /// construction for the error. Reports progress every
    /// [`PROGRESS_EVERY`]-th expanded state `k`.
    #[inline]
    pub(crate) fn check(
        &self,
        what: impl FnOnce() -> String,
        k: usize,
        states: usize,
        transitions: usize,
        bytes: usize,
    ) -> Result<(), DesError> {
        if states > self.max_states.min(ID_CEILING) || transitions > ID_CEILING {
            return Err(DesError::StateLimit {
                what: what(),
                limit: self.max_states.min(ID_CEILING),
                transitions: transitions > ID_CEILING,
            });
        }
        if bytes > self.max_bytes {
            return Err(DesError::MemoryLimit {
                what: what(),
                limit: self.max_bytes,
                states,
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

/// An allocation the system refused: `bytes` more were asked for.
#[derive(Clone, Copy, Debug)]
pub(crate) struct AllocFailed {
    pub bytes: usize,
}

impl AllocFailed {
    /// The error of construction `what` at `states` states.
    pub(crate) fn at(self, what: String, states: usize) -> DesError {
        DesError::OutOfMemory {
            what,
            bytes: self.bytes,
            states,
        }
    }
}

fn refused<T>(more: usize) -> impl FnOnce(TryReserveError) -> AllocFailed {
    move |_| AllocFailed {
        bytes: more.saturating_mul(size_of::<T>()),
    }
}

/// Pushes `x` onto `v`, growing it (amortised, as `push` does) by a
/// fallible allocation: the growing tables of a construction use this so
/// that a refused allocation is an error, not an abort.
#[inline]
pub(crate) fn try_push<T>(v: &mut Vec<T>, x: T) -> Result<(), AllocFailed> {
    if v.len() == v.capacity() {
        grow(v, 1)?;
    }
    v.push(x);
    Ok(())
}

/// Appends `xs` to `v` with a fallible allocation.
#[inline]
pub(crate) fn try_extend<T: Copy>(v: &mut Vec<T>, xs: &[T]) -> Result<(), AllocFailed> {
    if v.capacity() - v.len() < xs.len() {
        grow(v, xs.len())?;
    }
    v.extend_from_slice(xs);
    Ok(())
}

#[cold]
fn grow<T>(v: &mut Vec<T>, at_least: usize) -> Result<(), AllocFailed> {
    let more = at_least.max(v.len()).max(16);
    v.try_reserve(more).map_err(refused::<T>(more))
}

/// Makes room for one more entry in `map` by a fallible allocation.
#[inline]
pub(crate) fn try_room<K: Eq + std::hash::Hash, V, S: std::hash::BuildHasher>(
    map: &mut std::collections::HashMap<K, V, S>,
) -> Result<(), AllocFailed> {
    if map.len() == map.capacity() {
        let more = map.len().max(16);
        map.try_reserve(more).map_err(refused::<(K, V)>(more))?;
    }
    Ok(())
}

/// The heap bytes of a hash map's table: its buckets (a power of two at
/// least 8/7 of the capacity) of an entry and a control byte each.
pub(crate) fn map_bytes<K, V, S>(map: &std::collections::HashMap<K, V, S>) -> usize {
    let buckets = (map.capacity() * 8 / 7).next_power_of_two();
    buckets * (size_of::<(K, V)>() + 1)
}

/// The bytes of a construction's growing tables (their capacities, in
/// `tables`) and of the next growth of the largest: a table doubles when
/// full, and the limit must be met before that allocation, not by it.
pub(crate) fn with_growth(tables: &[usize]) -> usize {
    let sum = tables.iter().fold(0usize, |s, &t| s.saturating_add(t));
    sum.saturating_add(tables.iter().copied().max().unwrap_or(0))
}

/// The heap bytes of a vector's buffer.
pub(crate) fn vec_bytes<T>(v: &Vec<T>) -> usize {
    v.capacity() * size_of::<T>()
}

/// A byte count for a message: `512 MB`, `3.2 GB`.
pub fn fmt_bytes(bytes: usize) -> String {
    const MB: f64 = 1e6;
    let b = bytes as f64;
    if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else if b >= MB {
        format!("{:.0} MB", b / MB)
    } else {
        format!("{bytes} bytes")
    }
}
