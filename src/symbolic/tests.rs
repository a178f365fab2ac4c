//! Unit tests of the symbolic engine against the explicit one on small
//! instances (the broad differential test is tests/it/symbolic.rs).

use super::*;
use crate::des::{self, Automaton, AutomatonBuilder, Relation};

fn machine(name: &str, start: &str, finish: &str) -> Automaton {
    let mut b = AutomatonBuilder::new(name);
    let s = b.add_event(start, true);
    let f = b.add_event(finish, false);
    let idle = b.state("I");
    let work = b.state("W");
    b.set_initial(idle);
    b.set_marked(idle);
    b.add_transition(idle, s, work);
    b.add_transition(work, f, idle);
    b.build()
}

fn buffer(put: &str, take: &str) -> Automaton {
    let mut b = AutomatonBuilder::new("BUF");
    let p = b.add_event(put, false);
    let t = b.add_event(take, true);
    let e = b.state("0");
    let f = b.state("1");
    b.set_initial(e);
    b.set_marked(e);
    b.add_transition(e, p, f);
    b.add_transition(f, t, e);
    b.build()
}

#[test]
fn supcon_of_two_machines_and_a_buffer_matches_the_explicit_engine() {
    let m1 = machine("M1", "s1", "f1");
    let m2 = machine("M2", "s2", "f2");
    let buf = buffer("f1", "s2");
    let p = Problem::new(&[&m1, &m2], &[&buf]);
    let sys = System::new(&p, Options::default()).unwrap();
    let sup = sys.supcon().unwrap();
    let explicit = des::supcon(&des::parallel(&m1, &m2), &buf)
        .unwrap()
        .supervisor;
    assert_eq!(sup.states(), explicit.num_states() as f64);
    let a = sup.to_automaton(1000).unwrap();
    let rel = des::compare(&a, &explicit);
    assert_eq!(rel.generated, Relation::Equal);
    assert_eq!(rel.marked, Relation::Equal);
    let v = sup.verify().unwrap();
    assert!(v.controllable && v.nonblocking && v.safe, "{v:?}");
}
