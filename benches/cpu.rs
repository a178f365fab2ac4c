//! The CPU time of the benchmark process, shared by the benches that
//! report it (`#[path = "cpu.rs"] mod cpu;`, as `alloc.rs`): the machine is
//! shared, so wall-clock time overstates the work.

/// The CPU time (user + system, all threads) this process has used, in
/// seconds, from `/proc/self/stat` (clock ticks of 1/100 s).
pub fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // The fields after the command name (which is in parentheses and may
    // hold spaces).
    let rest = stat.rsplit(')').next().unwrap_or_default();
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    // utime and stime are fields 14 and 15 of the line, 11 and 12 counted
    // from the state (field 3).
    (ticks(11) + ticks(12)) / 100.0
}
