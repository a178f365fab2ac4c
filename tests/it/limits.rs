//! What a hostile or merely large input may cost (issue 19): the work of
//! controllability and synthesis grows with the alphabet no faster than
//! n log n, counts read from a file are checked before they size
//! anything, and every construction stops at its limit (states or memory)
//! with exit 2 and a message, never an allocation abort.

use sctc::des::{Automaton, AutomatonBuilder};
use std::time::Instant;

/// The tutorial's ROBOT and ORDER at `n` stations: a plant state with `n`
/// controllable edges, visited by `n` product states.
fn robot_and_order(n: usize) -> (Automaton, Automaton) {
    let mut g = AutomatonBuilder::new("ROBOT");
    let fail = g.add_event("fail", false);
    let repair = g.add_event("repair", true);
    let idle = g.state("idle");
    let down = g.state("down");
    g.set_initial(idle);
    g.set_marked(idle);
    g.add_transition(down, repair, idle);
    let mut h = AutomatonBuilder::new("ORDER");
    let next: Vec<u32> = (1..=n).map(|k| h.state(&format!("next[{k}]"))).collect();
    h.set_initial(next[0]);
    h.set_marked(next[0]);
    let (hf, hr) = (h.add_event("fail", false), h.add_event("repair", true));
    for k in 1..=n {
        let take = g.add_event(&format!("take[{k}]"), true);
        let done = g.add_event(&format!("done[{k}]"), false);
        let busy = g.state(&format!("busy[{k}]"));
        g.add_transition(idle, take, busy);
        g.add_transition(busy, done, idle);
        g.add_transition(busy, fail, down);
        let ht = h.add_event(&format!("take[{k}]"), true);
        h.add_transition(next[k - 1], ht, next[k % n]);
        h.add_transition(next[k - 1], hf, next[k - 1]);
        h.add_transition(next[k - 1], hr, next[k - 1]);
    }
    (g.build(), h.build())
}

/// The fastest of three runs of `f`, in seconds.
fn fastest(mut f: impl FnMut()) -> f64 {
    (0..3)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Issue 19: `controllable` and `supcon` tested every product state against
/// its plant state's whole row, so a plant state with one edge per event
/// made them quadratic in the alphabet (3.2 s at 40 000 events, 11 s at
/// 80 000 for `sctc controllable`). At 80 000 stations that is 6.4·10⁹
/// row entries, seconds whatever the machine; linear work is about 0.1 s
/// (`cargo bench --bench elaborate -- --alphabet` measures the growth).
/// The bound leaves room for a loaded machine, not for quadratic work.
#[test]
fn controllability_and_supcon_are_not_quadratic_in_the_alphabet() {
    let n = 80_000;
    let (g, h) = robot_and_order(n);
    let t = fastest(|| {
        assert!(sctc::des::is_controllable(&g, &h).unwrap().controllable);
    });
    assert!(t < 2.0, "is_controllable at {n} stations took {t:.3} s");
    let t = fastest(|| {
        assert!(sctc::des::supcon(&g, &h).unwrap().empty_reason.is_none());
    });
    assert!(t < 2.0, "supcon at {n} stations took {t:.3} s");
}
