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

use crate::common::{rejected, sctc};
use crate::oracle::scratch;
use std::path::Path;

/// `n` automata of `states` states each, a cycle on a private event (and a
/// private uncontrollable exit from state 3): their product has states^n
/// states, so a few of them exhaust any limit.
fn private_cycles(dir: &Path, n: usize, states: usize) -> Vec<String> {
    (0..n)
        .map(|i| {
            let mut t = format!(
                "<Generator name=\"A{i}\">\n<Alphabet>\ne{i} +C+\nu{i}\n</Alphabet>\n<States>\n"
            );
            for k in 0..states {
                t += &format!("s{k}\n");
            }
            t += "</States>\n<TransRel>\n";
            for k in 0..states {
                t += &format!("s{k} e{i} s{}\n", (k + 1) % states);
            }
            t += &format!("s3 u{i} s0\n</TransRel>\n<InitStates>\ns0\n</InitStates>\n<MarkedStates>\ns0\n</MarkedStates>\n</Generator>\n");
            let p = dir.join(format!("a{i}.gen"));
            std::fs::write(&p, t).unwrap();
            p.display().to_string()
        })
        .collect()
}

/// An automaton of `k + 1` states whose determinisation has 2^k states
/// (the classic "the k-th letter from the end is an `a`").
fn exponential_nfa(dir: &Path, k: usize) -> String {
    let mut t =
        String::from("<Generator name=\"N\">\n<Alphabet>\na +C+\nb\n</Alphabet>\n<States>\n");
    for i in 0..=k {
        t += &format!("q{i}\n");
    }
    t += "</States>\n<TransRel>\nq0 a q0\nq0 a q1\nq0 b q0\n";
    for i in 1..k {
        t += &format!("q{i} a q{}\nq{i} b q{}\n", i + 1, i + 1);
    }
    t += &format!(
        "</TransRel>\n<InitStates>\nq0\n</InitStates>\n<MarkedStates>\nq{k}\n</MarkedStates>\n</Generator>\n"
    );
    let p = dir.join(format!("nfa{k}.gen"));
    std::fs::write(&p, t).unwrap();
    p.display().to_string()
}

/// Runs sctc under `ulimit -v` (KB) in `dir`.
fn under_ulimit(kb: usize, args: &[&str], dir: &Path) -> (Option<i32>, String) {
    let quoted: Vec<String> = args.iter().map(|a| format!("'{a}'")).collect();
    let script = format!(
        "ulimit -v {kb} && exec '{}' {}",
        crate::common::sctc_path(),
        quoted.join(" ")
    );
    let out = std::process::Command::new("sh")
        .args(["-c", &script])
        .current_dir(dir)
        .output()
        .expect("run sh");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Issue 19: under `ulimit -v 4000000`, composing twenty 10-state automata
/// aborted with "memory allocation of 2147483648 bytes failed" (exit 134)
/// before the 50 M state limit. Products, determinisations and syntheses
/// now stop with exit 2 and a message naming the memory limit and what to
/// do (here under 1 GB, so that the test is quick; the 4 GB case is in
/// docs/benchmarks.md).
#[test]
fn memory_running_out_is_exit_2_with_a_message_never_an_abort() {
    let d = scratch("limits_ulimit");
    let comps = private_cycles(&d, 20, 10);
    let nfa = exponential_nfa(&d, 28);
    let mut compose: Vec<&str> = vec!["compose"];
    compose.extend(comps.iter().map(String::as_str));
    compose.extend(["-o", "p.gen"]);
    // The same twenty as a `.sct` composition.
    let mut sct = String::new();
    for i in 0..20 {
        sct += &format!(
            "controllable e{i};\nplant A{i} {{ initial s[0]; marked s[0]; for k in 0..9: s[k] -e{i}-> s[(k + 1) % 10]; }}\n"
        );
    }
    let names: Vec<String> = (0..20).map(|i| format!("A{i}")).collect();
    sct += &format!("automaton P = {};\n", names.join(" || "));
    std::fs::write(d.join("p.sct"), sct).unwrap();
    for args in [
        compose,
        vec!["nonblocking", &nfa],
        vec!["supcon", &nfa, &nfa],
        vec!["check", "p.sct"],
    ] {
        let (code, err) = under_ulimit(1_000_000, &args, &d);
        assert_eq!(code, Some(2), "{}: {err}", args[0]);
        assert!(
            err.contains("the memory limit") || err.contains("ran out of memory"),
            "{}: {err}",
            args[0]
        );
        assert!(err.contains("--max-states"), "{}: {err}", args[0]);
        assert!(!err.contains("memory allocation of"), "{}: {err}", args[0]);
    }
    assert!(!d.join("p.gen").exists());
}

/// Issue 19: the limit of the `.gen` commands now bounds every product a
/// `.sct` file builds too, on check, build, show and simulate.
#[test]
fn max_states_bounds_the_products_of_a_sct_file_on_every_command() {
    let d = scratch("limits_sct_max_states");
    let mut sct = String::new();
    for i in 0..5 {
        sct += &format!(
            "controllable e{i};\nplant A{i} {{ initial s[0]; marked s[0]; for k in 0..9: s[k] -e{i}-> s[(k + 1) % 10]; }}\n"
        );
    }
    sct += "automaton P = A0 || A1 || A2 || A3 || A4;\n";
    std::fs::write(d.join("p.sct"), &sct).unwrap();
    for args in [
        &["check", "p.sct"][..],
        &["build", "p.sct", "-o", "out"],
        &["show", "p.sct", "P"],
        &["simulate", "p.sct"],
    ] {
        let mut a = args.to_vec();
        a.extend(["--max-states", "1000"]);
        let (code, _, err) = sctc(&a, &d);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("has more than 1000 states"), "{args:?}: {err}");
        assert!(err.contains("p.sct:11:"), "{args:?}: {err}");
        assert!(err.contains("--max-states N"), "{args:?}: {err}");
    }
    assert!(!d.join("out").exists());
    // 10^5 states fit a limit of 10^5.
    let (code, out, err) = sctc(&["check", "p.sct", "--max-states", "100000"], &d);
    assert_eq!(code, 0, "{out}{err}");
}

/// Issue 19: README said a `.gen` declaring more states than `--max-states`
/// stops with exit 2, but only `<Consecutive>` ranges were counted
/// (`info --max-states 0` on an 18-state file exited 0).
#[test]
fn every_declared_state_counts_against_max_states() {
    let d = scratch("limits_declared_states");
    let mut named = String::from("<Generator name=\"G\">\n<Alphabet>\na\n</Alphabet>\n<States>\n");
    for k in 1..=18 {
        named += &format!("x{k}\n");
    }
    named += "</States>\n<TransRel>\nx1 a x2\n</TransRel>\n<InitStates>\nx1\n</InitStates>\n</Generator>\n";
    std::fs::write(d.join("named.gen"), &named).unwrap();
    // The same by index, in the XML format, and by use alone.
    let numbered = named.replace('x', "");
    std::fs::write(d.join("numbered.gen"), &numbered).unwrap();
    let mut xml = String::from(
        "<Generator name=\"G\">\n<Alphabet>\n<Event name=\"a\"/>\n</Alphabet>\n<StateSet>\n",
    );
    for k in 1..=18 {
        xml += &format!("<State id=\"{k}\"/>\n");
    }
    xml += "</StateSet>\n<TransitionRelation/>\n</Generator>\n";
    std::fs::write(d.join("xml.gen"), &xml).unwrap();
    let mut used = String::from("<Generator name=\"G\">\n<TransRel>\n");
    for k in 1..18 {
        used += &format!("x{k} a x{}\n", k + 1);
    }
    used += "</TransRel>\n</Generator>\n";
    std::fs::write(d.join("used.gen"), &used).unwrap();
    for f in ["named.gen", "numbered.gen", "xml.gen", "used.gen"] {
        for limit in ["0", "17"] {
            let (code, _, err) = sctc(&["info", f, "--max-states", limit], &d);
            assert_eq!(code, 2, "{f} --max-states {limit}: {err}");
            assert!(
                err.contains(&format!("declares more than {limit} states")),
                "{f}: {err}"
            );
            assert!(err.contains(&format!("{f}:")), "{f}: {err}");
        }
        let (code, out, err) = sctc(&["info", f, "--max-states", "18"], &d);
        assert_eq!(code, 0, "{f}: {err}");
        assert!(out.contains("states        18"), "{f}: {out}");
    }
}

/// Issue 19: `--duration -1`, `-0`, `-inf` and `--max-states -1` gave
/// clap's "unexpected argument '-1' found"; they are values, refused with
/// the option's own message.
#[test]
fn negative_option_values_get_the_options_own_message() {
    let d = scratch("limits_negative_options");
    let spec = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("specs/formation.sct")
        .display()
        .to_string();
    for v in ["-1", "-0", "-inf"] {
        let (code, _, err) = sctc(&["simulate", &spec, "--duration", v], &d);
        assert_eq!(code, 2, "{v}: {err}");
        assert!(
            err.contains(&format!(
                "the duration must be a positive number of seconds (at most 1e5), got {v}"
            )),
            "{v}: {err}"
        );
        assert!(!err.contains("unexpected argument"), "{v}: {err}");
    }
    for cmd in [&["info", &spec][..], &["check", &spec]] {
        let mut a = cmd.to_vec();
        a.extend(["--max-states", "-1"]);
        let (code, _, err) = sctc(&a, &d);
        assert_eq!(code, 2, "{cmd:?}: {err}");
        assert!(
            err.contains("the state limit is a whole number of states"),
            "{cmd:?}: {err}"
        );
        assert!(!err.contains("unexpected argument"), "{cmd:?}: {err}");
    }
}

/// Issue 19: `rings = 2147483648` aborted after trying to allocate 17 GB of
/// radii (exit 134); `rings = 550000000` answered after 7.6 s and 4.3 GB.
/// Counts are checked before they size anything.
#[test]
fn a_partition_count_is_refused_before_it_sizes_anything() {
    for (text, caret) in [
        (
            "partition P { horizon = 20; rings = 2147483648; sectors = 12; }",
            "1:37",
        ),
        (
            "partition P { horizon = 20; rings = 550000000; sectors = 12; }",
            "1:37",
        ),
        (
            "partition P { horizon = 20; rings = 4; sectors = 2147483648; }",
            "1:50",
        ),
        (
            "partition P { radii = [0, 5, 10]; sectors = 4294967296; }",
            "1:45",
        ),
    ] {
        let t = Instant::now();
        let e = rejected(text);
        assert!(t.elapsed().as_secs_f64() < 1.0, "{text}: {:?}", t.elapsed());
        assert_eq!(e.len(), 1, "{e:?}");
        assert!(e[0].contains("sctc handles at most 20000"), "{}", e[0]);
        assert!(e[0].contains(&format!("t.sct:{caret}:")), "{}", e[0]);
    }
}

/// Issue 19: the family limit is per automaton, while the message said
/// "this family has 600000 members … at most 1000000" and the docs said
/// per statement; and a second loop of 1 000 000 said "has 1000000
/// members … at most 1000000". The message names what is counted.
#[test]
fn the_family_limit_names_what_it_counts() {
    let e = rejected(
        "for i in 1..600000: controllable a[i];\n\
         plant G {\n  initial s[0];\n  for i in 1..600000: s[i-1] -a[i]-> s[i];\n  for i in 1..600000: s[i] -a[i]-> s[i-1];\n}\n",
    );
    assert_eq!(e.len(), 1, "{e:?}");
    assert!(
        e[0].contains("these loops would run 600000 times after the 600000 iterations of the loops before them in automaton `G`: 1200000 in all"),
        "{}",
        e[0]
    );
    assert!(e[0].contains("t.sct:5:12"), "{}", e[0]);
    let e = rejected("for i in 1..2000000: controllable a[i];\n");
    assert!(
        e[0].contains("these loops would run 2000000 times; sctc runs at most 1000000 loop iterations in one event declaration"),
        "{}",
        e[0]
    );
}

/// Issue 19: angle units on lengths were accepted (`separation = 360deg`
/// became d_min = 6.283 m; `(-8, 1e9deg)` and `(-360deg, 4)` passed). A
/// length, speed or time with an angle unit is an error at the unit.
#[test]
fn a_length_with_an_angle_unit_is_refused_at_the_unit() {
    const DESIGN: &str = "partition P { horizon = 20; rings = 2; sectors = 6; }\nbound |u| < 1.5;\ncontroller C0, Cr_plus, Cr_minus, Ctheta_plus, Ctheta_minus = auto(speed = 1, margin = 0.05);\n";
    for (body, caret, what) in [
        (
            "formation V { separation = 360deg; follower A = (-8, 4); }",
            "4:28",
            "the separation is written with the angle unit `deg`",
        ),
        (
            "formation V { separation = 1deg; follower A = (-8, 4); }",
            "4:28",
            "the separation is written with the angle unit `deg`",
        ),
        (
            "formation V { separation = 1; follower A = (-8, 1e9deg); }",
            "4:49",
            "the y coordinate is written with the angle unit `deg`",
        ),
        (
            "formation V { separation = 1; follower A = (-360deg, 4); }",
            "4:46",
            "the x coordinate is written with the angle unit `deg`",
        ),
        (
            "const a = 30deg;\nformation V { separation = 1; follower A = (a, 4); }",
            "5:45",
            "the x coordinate is written with the angle `a`",
        ),
        (
            "leader L = (2 * 1rad, 3);",
            "4:17",
            "the x coordinate is written with the angle unit `rad`",
        ),
    ] {
        let e = rejected(&format!("{DESIGN}{body}\n"));
        assert_eq!(e.len(), 1, "{body}: {e:?}");
        assert!(e[0].contains(what), "{body}: {}", e[0]);
        assert!(
            e[0].contains(&format!("t.sct:{caret}:")),
            "{body}: {}",
            e[0]
        );
    }
    for (text, what) in [
        (
            "partition P { horizon = 20deg; rings = 2; sectors = 6; }",
            "the horizon",
        ),
        (
            "partition P { radii = [0, 5rad]; sectors = 6; }",
            "a radius",
        ),
        ("bound |u| < 90deg;", "the speed bound"),
    ] {
        let e = rejected(text);
        assert!(
            e[0].contains(&format!("{what} is written with")),
            "{}",
            e[0]
        );
    }
    // A length made from an angle by a trigonometric function is a length.
    let ok =
        format!("{DESIGN}formation V {{ separation = 1; follower A = (-8 * cos(30deg), 4); }}\n");
    let f = sctc::diagnostics::SourceFile::new("t.sct", ok);
    sctc::driver::check(&f).unwrap_or_else(|d| panic!("{}", d[0].render()));
}

/// `tests/it/formations/pair.sct` at rings × sectors, up to its checks
/// that need more than the joint plant (`what` keeps the lines before).
fn pair_at(rings: usize, sectors: usize, upto: &str) -> String {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/it/formations/pair.sct"),
    )
    .unwrap();
    let text = text.replace(
        "rings = 2; sectors = 6;",
        &format!("rings = {rings}; sectors = {sectors};"),
    );
    text.lines()
        .take_while(|l| !l.starts_with(upto))
        .map(|l| format!("{l}\n"))
        .collect()
}

/// Issue 19: `derive(V)` had no size guard: pair.sct at 50 × 50 (2 500
/// regions a follower, far under the partition limit) ran past 500 s and
/// 4.9 GB with no word. The joint plant's size is known before it is built
/// (`des::multi::product_bound`, exact there), so a joint plant past the
/// limit is refused at once, naming its size and how to raise the limit.
#[test]
fn a_joint_plant_past_the_limit_is_refused_before_it_is_built() {
    let d = scratch("limits_joint_plant");
    std::fs::write(d.join("p50.sct"), pair_at(50, 50, "spec H_V")).unwrap();
    let t = Instant::now();
    let (code, _, err) = sctc(&["check", "p50.sct"], &d);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("the joint plant of A, B would have")
            && err.contains("states, more than the state limit of 50000000"),
        "{err}"
    );
    assert!(err.contains("--max-states N"), "{err}");
    assert!(err.contains("p50.sct:11:13"), "{err}");
    // Before, the same check ran past 500 s (release build) with no word;
    // the refusal comes after certification and the conflict analysis.
    assert!(t.elapsed().as_secs() < 300, "{:?}", t.elapsed());
    // The bound is the size: at 6 × 6 the joint plant has 10 837 states.
    let small = pair_at(6, 6, "spec H_V");
    let f = sctc::diagnostics::SourceFile::new("p.sct", small.clone());
    let m = sctc::driver::elaborate(&f).unwrap_or_else(|d| panic!("{}", d[0].render()));
    assert_eq!(m.automaton("G_V").unwrap().automaton.num_states(), 10_837);
    for (limit, ok) in [(10_836, false), (10_837, true)] {
        let budget = sctc::des::Budget {
            max_states: limit,
            ..Default::default()
        };
        let r = sctc::driver::check_with(&f, &budget, &Default::default());
        assert_eq!(r.is_ok(), ok, "limit {limit}");
        if let Err(e) = r {
            assert!(
                e[0].message
                    .contains("would have 10837 states, more than the state limit of 10836"),
                "{}",
                e[0].message
            );
        }
    }
    // A module's joint plant is guarded as well (modular(V) alone).
    let modular = pair_at(6, 6, "spec H_V") + "supervisor S_mod = modular(V);\n";
    let modular = modular.replace("plant G_V = derive(V);\n", "");
    let f = sctc::diagnostics::SourceFile::new("m.sct", modular);
    let budget = sctc::des::Budget {
        max_states: 10_000,
        ..Default::default()
    };
    let e = sctc::driver::check_with(&f, &budget, &Default::default()).unwrap_err();
    assert!(
        e[0].message
            .contains("the joint plant of a module would have"),
        "{}",
        e[0].message
    );
}

/// Seventeen two-state automata: eight private toggles and a ring of nine
/// that pass a token (`pass[k]` is shared by members k-1 and k), so that
/// the product's names have 17 parts while it has 256 × 9 states.
fn seventeen() -> Vec<Automaton> {
    let mut v = Vec::new();
    for i in 0..8 {
        let mut b = AutomatonBuilder::new(format!("T{i}"));
        let t = b.add_event(&format!("toggle{i}"), true);
        let (off, on) = (b.state(&format!("off{i}")), b.state(&format!("on{i}")));
        b.add_transition(off, t, on);
        b.add_transition(on, t, off);
        b.set_initial(off);
        b.set_marked(off);
        v.push(b.build());
    }
    for k in 0..9 {
        let mut b = AutomatonBuilder::new(format!("R{k}"));
        let take = b.add_event(&format!("pass{k}"), false);
        let give = b.add_event(&format!("pass{}", (k + 1) % 9), false);
        let (idle, busy) = (b.state(&format!("idle{k}")), b.state(&format!("busy{k}")));
        b.add_transition(idle, take, busy);
        b.add_transition(busy, give, idle);
        b.set_initial(if k == 0 { busy } else { idle });
        b.set_marked(idle);
        b.set_marked(busy);
        v.push(b.build());
    }
    v
}

/// Issue 19: composed state names grew with the components and were
/// written at every reference (ESCET's mri_event, 17 automata: 281 MB for
/// 62 720 states). A composed state keeps its component tuple as data; its
/// name is built from the components' names only when shown or written,
/// once, in `<States>`; every other reference is its index — and
/// libFAUDES reads the file back to the same automaton.
#[test]
fn composed_states_are_tuples_named_once_in_the_gen_file() {
    let comps = seventeen();
    let refs: Vec<&Automaton> = comps.iter().collect();
    let p = sctc::des::parallel_all(&refs);
    assert_eq!(p.num_states(), 256 * 9);
    // The tuple is data, nested one pair per fold; the name is built.
    let t = p.state_tuple(0).expect("a composed state");
    assert_eq!(t.len(), 2);
    let name0 = p.state_name(0);
    assert_eq!(name0.split('|').count(), 17, "{name0}");
    assert!(p.given_state_name(0).is_none());
    let joint = sctc::des::multi::parallel_n(&refs, "J");
    assert_eq!(joint.tuple(0).len(), 17);
    assert_eq!(joint.automaton.state_name(0), name0);
    let text = sctc::faudes::write_gen(&p);
    // Each name once: the file is about one name a state plus a short line
    // a transition, not two names a transition.
    let names: usize = (0..p.num_states() as u32)
        .map(|x| p.state_name(x).len() + 1)
        .sum();
    assert_eq!(text.matches(&format!("\n{name0}\n")).count(), 1);
    assert!(
        text.len() < names + 24 * p.num_transitions() + 1000,
        "{} bytes for {} bytes of names and {} transitions",
        text.len(),
        names,
        p.num_transitions()
    );
    // sctc and libFAUDES read it back to the same states and transitions.
    let d = scratch("limits_composed_names");
    let path = d.join("p.gen");
    std::fs::write(&path, &text).unwrap();
    let back = crate::oracle::read_gen(&path);
    assert_eq!(back.num_states(), p.num_states());
    assert_eq!(back.num_transitions(), p.num_transitions());
    assert_eq!(back.state_name(7), p.state_name(7));
    let faudes = crate::oracle::run(&["info", path.to_str().unwrap()]);
    assert_eq!(faudes["states"], p.num_states());
    assert_eq!(faudes["transitions"], p.num_transitions());
    let mut ours: Vec<Vec<String>> = p
        .transitions()
        .map(|(x, e, y)| {
            vec![
                p.state_name(x),
                p.alphabet().name(e).to_string(),
                p.state_name(y),
            ]
        })
        .collect();
    ours.sort();
    let mut theirs: Vec<Vec<String>> =
        serde_json::from_value(faudes["transition_list"].clone()).unwrap();
    theirs.sort();
    let first_difference = ours.iter().zip(&theirs).find(|(a, b)| a != b);
    assert!(
        ours.len() == theirs.len() && first_difference.is_none(),
        "libFAUDES reads other transitions, e.g. {first_difference:?}"
    );
}
