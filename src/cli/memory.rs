//! The memory a command may use, read from the system when it starts (the
//! library does no I/O; it is handed the figure in `des::Limits`): the
//! memory available (`MemAvailable` of `/proc/meminfo`) and, under
//! `ulimit -v`, the address space left (`/proc/self/limits` less
//! `/proc/self/status`'s `VmSize`), each less a margin. A product that
//! would need more stops with exit 2 and a message naming the limit,
//! before the allocator or the kernel's OOM killer ends the process.

/// The share of the available memory a construction may take: the machine
/// is shared, and what was free at the start need not stay free.
const SHARE_OF_AVAILABLE: f64 = 0.85;

/// Address space kept back under `ulimit -v`: thread stacks (the
/// elaboration thread reserves 256 MB), malloc's per-thread arenas (64 MB
/// each) and the text of the inputs.
const ADDRESS_SPACE_MARGIN: usize = 512 << 20;

/// The byte budget of a construction, `usize::MAX` when nothing can be read
/// (not Linux): then only fallible allocation guards the tables.
pub fn budget() -> usize {
    let available = meminfo_available().map(|b| (b as f64 * SHARE_OF_AVAILABLE) as usize);
    let address_space = address_space_left().map(|b| b.saturating_sub(ADDRESS_SPACE_MARGIN));
    match (available, address_space) {
        (Some(a), Some(s)) => a.min(s),
        (Some(a), None) => a,
        (None, Some(s)) => s,
        (None, None) => usize::MAX,
    }
}

/// `MemAvailable`, in bytes.
fn meminfo_available() -> Option<usize> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    kb_field(&text, "MemAvailable:")
}

/// The soft address-space limit less the address space already mapped, in
/// bytes; `None` when there is no limit.
fn address_space_left() -> Option<usize> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = limits
        .lines()
        .find(|l| l.starts_with("Max address space"))?;
    let soft = line
        .trim_start_matches("Max address space")
        .split_whitespace()
        .next()?;
    let soft: usize = soft.parse().ok()?; // "unlimited" does not parse
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let used = kb_field(&status, "VmSize:").unwrap_or(0);
    Some(soft.saturating_sub(used))
}

/// The value of a `Name:   1234 kB` line, in bytes.
fn kb_field(text: &str, name: &str) -> Option<usize> {
    let line = text.lines().find(|l| l.starts_with(name))?;
    let kb: usize = line[name.len()..].split_whitespace().next()?.parse().ok()?;
    Some(kb.saturating_mul(1024))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_fields_it_needs() {
        assert_eq!(
            kb_field(
                "MemTotal: 10 kB\nMemAvailable:   2048 kB\n",
                "MemAvailable:"
            ),
            Some(2048 * 1024)
        );
        assert_eq!(kb_field("MemTotal: 10 kB\n", "MemAvailable:"), None);
        // On this machine (Linux) both are read; the budget is finite.
        assert!(meminfo_available().is_some());
        assert!(budget() < usize::MAX);
    }
}
