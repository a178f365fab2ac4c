use sctc::des::*;
use std::time::Instant;

fn formation(rings: usize, sectors: usize) -> (Automaton, Automaton) {
    let mut b = AutomatonBuilder::new("G");
    let c0 = b.add_event("C0", true);
    let crp = b.add_event("Cr_plus", true);
    let crm = b.add_event("Cr_minus", true);
    let ctp = b.add_event("Ctheta_plus", true);
    let ctm = b.add_event("Ctheta_minus", true);
    let mut o = vec![0; rings * sectors];
    for i in 0..rings {
        for j in 0..sectors {
            o[i * sectors + j] = b.add_event(&format!("O[{},{}]", i + 1, j + 1), false);
        }
    }
    let r = |i: usize, j: usize| (2 * (i * sectors + j)) as u32;
    let d = |i: usize, j: usize| (2 * (i * sectors + j) + 1) as u32;
    for i in 0..rings {
        for j in 0..sectors {
            b.state(&format!("R[{},{}]", i + 1, j + 1));
            b.state(&format!("d[{},{}]", i + 1, j + 1));
        }
    }
    for i in 0..rings {
        for j in 0..sectors {
            b.add_transition(r(i, j), c0, r(i, j));
            if i + 1 < rings {
                b.add_transition(r(i, j), crp, d(i + 1, j));
            }
            if i > 0 {
                b.add_transition(r(i, j), crm, d(i - 1, j));
            }
            b.add_transition(r(i, j), ctp, d(i, (j + 1) % sectors));
            b.add_transition(r(i, j), ctm, d(i, (j + sectors - 1) % sectors));
            b.add_transition(d(i, j), o[i * sectors + j], r(i, j));
            b.set_initial(d(i, j));
            if i == 0 {
                b.set_marked(r(i, j));
            }
        }
    }
    let g = b.build();
    let mut h = AutomatonBuilder::new("H");
    for (_, e) in g.alphabet().iter() {
        h.add_event(&e.name, e.controllable);
    }
    let det = h.state("det");
    let outer = h.state("outer");
    let inner = h.state("inner");
    for i in 0..rings {
        for j in 0..sectors {
            h.add_transition(det, o[i * sectors + j], if i == 0 { inner } else { outer });
        }
    }
    h.add_transition(outer, crm, det);
    h.add_transition(inner, c0, inner);
    h.set_initial(det);
    h.set_marked(inner);
    (g, h.build())
}

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let (rings, sectors) = (args[0], args[1]);
    let t = Instant::now();
    let (g, h) = formation(rings, sectors);
    println!(
        "build {:?}: G {} states {} trans",
        t.elapsed(),
        g.num_states(),
        g.num_transitions()
    );
    let t = Instant::now();
    let gd = determinize(&g);
    println!("determinize {:?}: {} states", t.elapsed(), gd.num_states());
    let t = Instant::now();
    let p = parallel(&gd, &h);
    println!(
        "parallel {:?}: {} states {} trans",
        t.elapsed(),
        p.num_states(),
        p.num_transitions()
    );
    let t = Instant::now();
    let s = supcon(&gd, &h).unwrap();
    println!(
        "supcon {:?}: {} states {} trans, product {} rounds {}",
        t.elapsed(),
        s.supervisor.num_states(),
        s.supervisor.num_transitions(),
        s.product_states,
        s.rounds
    );
    let t = Instant::now();
    let s2 = supcon(&g, &h).unwrap();
    println!(
        "supcon (with det) {:?}: {} states",
        t.elapsed(),
        s2.supervisor.num_states()
    );
    let t = Instant::now();
    let c = is_controllable(&gd, &h).unwrap();
    println!("controllable {:?}: {}", t.elapsed(), c.controllable);
    let t = Instant::now();
    let m = minimize(&s.supervisor);
    println!("minimize {:?}: {} states", t.elapsed(), m.num_states());
}
