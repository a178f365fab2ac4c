//! Automaton drawings, both renderers: sctc's own (layered, and on the
//! partition for derived plants) and Graphviz through the binary. Each test
//! reads the SVG back and checks what it draws: every state, the initial
//! arrows, double circles for marked states, dashed uncontrollable edges,
//! the labels, the automaton's name; and that builds are byte-identical.

use sctc::des::Automaton;
use sctc::des::random::{RandomParams, SplitMix64, random_alphabet, random_automaton};
use sctc::emit::dot::grouped_edges;
use sctc::emit::svg::{self, Renderer};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn count(hay: &str, needle: &str) -> usize {
    hay.matches(needle).count()
}

fn model(spec: &str) -> sctc::model::Model {
    let path = root().join(spec);
    let text = std::fs::read_to_string(&path).unwrap();
    let file = sctc::diagnostics::SourceFile::new(path.display().to_string(), text);
    sctc::driver::elaborate(&file).unwrap()
}

/// Checks the builtin drawing of `a` shows everything it must.
fn assert_draws_everything(a: &Automaton, svg: &str) {
    assert!(svg.starts_with("<svg"), "{}", &svg[..80.min(svg.len())]);
    assert!(svg.contains(&format!(">{} — {} states", a.name, a.num_states())));
    assert_eq!(count(svg, "<g class=\"state"), a.num_states());
    assert_eq!(count(svg, "<g class=\"state marked\""), a.num_marked());
    assert_eq!(count(svg, "class=\"initial\""), a.initial().len());
    let titles: std::collections::HashSet<&str> = svg
        .split("<title>")
        .skip(1)
        .filter_map(|t| t.split("</title>").next())
        .collect();
    for x in 0..a.num_states() as u32 {
        let name = a.state_name(x);
        assert!(titles.contains(name.as_str()), "state {name} missing");
    }
    let edges = grouped_edges(a);
    assert_eq!(count(svg, "<path class=\"edge\""), edges.len());
    let dashed = edges.keys().filter(|(_, _, c)| !c).count();
    let dashed_drawn = svg
        .lines()
        .filter(|l| l.starts_with("<path class=\"edge\"") && l.contains("stroke-dasharray"))
        .count();
    assert_eq!(dashed_drawn, dashed);
}

#[test]
fn builtin_draws_small_automata_in_full_with_labels_on_edges() {
    let m = model("specs/small_factory.sct");
    for ma in &m.automata {
        let (s, note) = svg::render(&ma.automaton, None, &Renderer::Builtin);
        assert_eq!(note, None);
        assert_draws_everything(&ma.automaton, &s);
        // One label per edge, carrying the (collapsed) event names.
        let edges = grouped_edges(&ma.automaton);
        assert_eq!(count(&s, "<g class=\"edge-label\">"), edges.len());
        for events in edges.values() {
            let label = sctc::emit::dot::compress_events(events);
            assert!(s.contains(&format!(">{label}</text>")), "label {label}");
        }
    }
}

#[test]
fn builtin_collapses_families_as_dot_does() {
    let m = model("specs/formation.sct");
    let h = &m.automaton("H").unwrap().automaton;
    let (s, _) = svg::render(h, None, &Renderer::Builtin);
    assert_draws_everything(h, &s);
    assert!(s.contains(">O[2..4,1..12]</text>"), "{s}");
}

#[test]
fn builtin_draws_2000_states_in_full() {
    // Sizes doubling to 2 000, so the printed times show the growth.
    for states in [250, 500, 1000, 2000] {
        let mut rng = SplitMix64::new(9);
        let alphabet = random_alphabet(&mut rng, 6, 0.5);
        let params = RandomParams {
            states,
            density: 0.15,
            named_states: true,
            ..RandomParams::default()
        };
        let a = random_automaton(&mut rng, "Big", &alphabet, &params);
        let t = std::time::Instant::now();
        let (s, _) = svg::render(&a, None, &Renderer::Builtin);
        let took = t.elapsed();
        eprintln!(
            "{states} states, {} transitions: drawn in {took:?}",
            a.num_transitions()
        );
        assert_draws_everything(&a, &s);
        // A debug build; generous, so that only a blow-up fails.
        assert!(took.as_secs() < 60, "took {took:?}");
    }
}

#[test]
fn larger_automata_get_a_summary_that_names_where_transitions_are() {
    let mut rng = SplitMix64::new(3);
    let alphabet = random_alphabet(&mut rng, 3, 0.5);
    let params = RandomParams {
        states: 2001,
        ..RandomParams::default()
    };
    let a = random_automaton(&mut rng, "Huge", &alphabet, &params);
    let (s, _) = svg::render(&a, None, &Renderer::Builtin);
    assert!(s.contains("2001 states"), "{s}");
    assert!(
        s.contains("report.html and `sctc show` list every transition"),
        "{s}"
    );
}

/// The region a state is drawn in must be the one its name says: the
/// state's circle is at an angle inside the region's sector.
fn assert_on_partition(a: &Automaton, s: &str, p: &sctc::hybrid::Partition) {
    assert_draws_everything(a, s);
    let (cx, cy) = {
        // The partition's circles are centred on the plane's origin.
        let l = s.lines().find(|l| l.starts_with("<circle cx=")).unwrap();
        let num = |k: &str| -> f64 {
            let at = l.find(&format!("{k}=\"")).unwrap() + k.len() + 2;
            l[at..].split('"').next().unwrap().parse().unwrap()
        };
        (num("cx"), num("cy"))
    };
    for line in s.lines().filter(|l| l.starts_with("<g class=\"state")) {
        let name = line
            .split("<title>")
            .nth(1)
            .unwrap()
            .split("</title>")
            .next()
            .unwrap();
        let head = name.split("|").find(|p| p.contains("[")).unwrap();
        let head = &head[head.find("[").unwrap() - 1..];
        let idx = &head[2..head.len() - 1];
        let (_, j) = idx.split_once(',').unwrap();
        let j: usize = j.parse().unwrap();
        let num = |k: &str| -> f64 {
            let at = line.find(&format!(" {k}=\"")).unwrap() + k.len() + 3;
            line[at..].split('"').next().unwrap().parse().unwrap()
        };
        let theta = (cy - num("cy"))
            .atan2(num("cx") - cx)
            .rem_euclid(std::f64::consts::TAU);
        let (lo, hi) = (p.angles()[j - 1], p.angles()[j]);
        assert!(
            theta > lo && theta < hi,
            "{name} at {theta} not in ({lo}, {hi})"
        );
    }
    assert!(s.contains("class=\"legend\""));
}

#[test]
fn derived_plants_are_drawn_on_the_partition() {
    let m = model("specs/formation.sct");
    let p = &m.certified.as_ref().unwrap().design.partition;
    for name in ["G", "G_L", "G_cl", "G_clL"] {
        let a = &m.automaton(name).unwrap().automaton;
        let (s, _) = svg::render(a, Some(p), &Renderer::Builtin);
        assert_on_partition(a, &s, p);
    }
    // Not a partition plant: drawn layered, even with a partition at hand.
    let h = &m.automaton("H").unwrap().automaton;
    let (s, _) = svg::render(h, Some(p), &Renderer::Builtin);
    assert!(!s.contains("class=\"legend\""));
}

#[test]
fn a_10_by_36_plant_is_drawn_on_its_partition() {
    let mut design = sctc::hybrid::HybridDesign::paper();
    design.partition = sctc::hybrid::Partition::uniform(20.0, 10, 36).unwrap();
    let certs = sctc::hybrid::certify(&design);
    let g = sctc::hybrid::derive_plant(&design, &certs);
    assert_eq!(g.num_states(), 720);
    let (s, _) = svg::render(&g, Some(&design.partition), &Renderer::Builtin);
    assert_on_partition(&g, &s, &design.partition);
    // Legible: state circles stay at least 12 px in radius.
    let r: f64 = s
        .lines()
        .find(|l| l.starts_with("<g class=\"state"))
        .and_then(|l| l.split(" r=\"").nth(1))
        .and_then(|v| v.split('"').next())
        .unwrap()
        .parse()
        .unwrap();
    assert!(r >= 12.0, "radius {r}");
}

fn sctc_build(spec: &Path, out: &Path, renderer: &str) -> (i32, String) {
    let o = crate::common::sctc_command()
        .args(["build", spec.to_str().unwrap(), "-o", out.to_str().unwrap()])
        .args(["--renderer", renderer])
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn scratch(name: &str) -> PathBuf {
    crate::common::scratch(&format!("draw-{name}"))
}

fn read_dir(d: &Path) -> Vec<(String, Vec<u8>)> {
    // `.sctc/` is sctc's bookkeeping (manifest, lock), not an output.
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(d)
        .unwrap()
        .filter(|e| e.as_ref().is_ok_and(|e| e.file_name() != ".sctc"))
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn builtin_builds_are_byte_identical_from_run_to_run() {
    let d = scratch("det");
    let spec = root().join("specs/formation.sct");
    for k in ["a", "b"] {
        assert_eq!(sctc_build(&spec, &d.join(k), "builtin").0, 0);
    }
    let (a, b) = (read_dir(&d.join("a")), read_dir(&d.join("b")));
    assert!(a.iter().any(|(n, _)| n == "S_f.svg"));
    // A PNG beside every SVG (resvg), with text drawn (fonts found).
    for (name, _) in a.iter().filter(|(n, _)| n.ends_with(".svg")) {
        let png = name.replace(".svg", ".png");
        let bytes = &a
            .iter()
            .find(|(n, _)| *n == png)
            .unwrap_or_else(|| panic!("no {png}"))
            .1;
        assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "{png}");
    }
    // Every scenario in one more plot.
    let all = String::from_utf8(
        a.iter()
            .find(|(n, _)| n == "scenarios.svg")
            .unwrap()
            .1
            .clone(),
    )
    .unwrap();
    assert!(all.contains("trajectory fig23") && all.contains("trajectory fig26"));
    assert_eq!(a.len(), b.len());
    for ((na, ba), (nb, bb)) in a.iter().zip(&b) {
        assert_eq!(na, nb);
        assert!(ba == bb, "{na} differs between two builds");
    }
}

#[test]
fn graphviz_renderer_draws_through_dot() {
    // CI installs Graphviz (.ci/run); the renderer must work there.
    crate::system_tools::require("dot", "graphviz");
    let d = scratch("gv");
    let spec = root().join("specs/small_factory.sct");
    let (code, err) = sctc_build(&spec, &d, "graphviz");
    assert_eq!(code, 0, "{err}");
    let m = model("specs/small_factory.sct");
    for ma in &m.automata {
        let s = std::fs::read_to_string(d.join(format!("{}.svg", ma.name))).unwrap();
        // Graphviz's own SVG: a graph group per automaton, a node per state.
        assert!(s.contains("class=\"graph\""), "{}", ma.name);
        assert_eq!(
            count(&s, "class=\"node\""),
            ma.automaton.num_states() + ma.automaton.initial().len()
        );
        for x in 0..ma.automaton.num_states() as u32 {
            let name = ma.automaton.state_name(x);
            assert!(s.contains(&format!(">{name}</text>")), "{name}");
        }
        let dashed = grouped_edges(&ma.automaton).keys().filter(|k| !k.2).count();
        assert_eq!(count(&s, "stroke-dasharray"), dashed, "{}", ma.name);
    }
}

#[test]
fn report_json_and_summary_json_share_one_run_shape() {
    let d = scratch("schema");
    let spec = root().join("specs/formation.sct");
    assert_eq!(sctc_build(&spec, &d.join("b"), "builtin").0, 0);
    let o = crate::common::sctc_command()
        .args([
            "simulate",
            spec.to_str().unwrap(),
            "--scenario",
            "fig26",
            "-o",
        ])
        .arg(d.join("s"))
        .output()
        .unwrap();
    assert!(o.status.success());
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("b/report.json")).unwrap()).unwrap();
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("s/summary.json")).unwrap()).unwrap();
    let from_report = report["simulations"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["scenario"] == "fig26")
        .unwrap();
    assert_eq!(from_report, &summary);
}

#[test]
fn design_map_shows_every_region_its_command_and_the_leader() {
    let path = root().join("specs/formation.sct");
    let file = sctc::diagnostics::SourceFile::new(
        path.display().to_string(),
        std::fs::read_to_string(&path).unwrap(),
    );
    let out = sctc::driver::build(&file, &sctc::driver::BuildOptions::default()).unwrap();
    let s = String::from_utf8(out.files["design.svg"].clone()).unwrap();
    assert_eq!(count(&s, "<g class=\"region\""), 48);
    for r in ["R[1,1]", "R[4,12]", "R[3,1]"] {
        assert!(s.contains(&format!("data-region=\"{r}\"")), "{r}");
    }
    // S holds in ring 1 (C0, no exit edge) and moves inwards elsewhere.
    assert!(s.contains("<title>R[1,1]: C0 commanded"), "{s}");
    assert!(s.contains("<title>R[4,6]: Cr_minus commanded"));
    // 3 x 3 arrows in every commanded region, an exit edge in each outside ring 1.
    let commanded = count(&s, " commanded; margin");
    assert_eq!(count(&s, "marker-end=\"url(#vel)\"") - 1, 9 * commanded);
    assert!(count(&s, "class=\"exit\"") >= 36);
    assert!(s.contains("leader's region R[3,1]") && s.contains("desired position (0, 0)"));
    assert!(s.contains("certificate margin (m/s)"));
    let small = root().join("specs/small_factory.sct");
    let file = sctc::diagnostics::SourceFile::new(
        small.display().to_string(),
        std::fs::read_to_string(&small).unwrap(),
    );
    let out = sctc::driver::build(&file, &sctc::driver::BuildOptions::default()).unwrap();
    assert!(!out.files.contains_key("design.svg"));
}

#[test]
fn without_graphviz_auto_falls_back_and_graphviz_is_an_error() {
    let d = scratch("nodot");
    let spec = root().join("specs/small_factory.sct");
    let run = |renderer: &str, out: &str| {
        crate::common::sctc_command()
            .args(["build", spec.to_str().unwrap(), "-o"])
            .arg(d.join(out))
            .args(["--renderer", renderer])
            .env("PATH", "")
            .output()
            .unwrap()
    };
    let o = run("graphviz", "g");
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("`--renderer graphviz` needs Graphviz's `dot`"),
        "{err}"
    );
    assert!(!d.join("g").exists());
    let o = run("auto", "a");
    assert_eq!(o.status.code(), Some(0));
    let s = std::fs::read_to_string(d.join("a/SUPER.svg")).unwrap();
    assert!(
        s.contains("<g class=\"state"),
        "drawn by the builtin renderer"
    );
}

#[test]
fn a_dot_renderer_is_not_given_automata_past_its_limit() {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicUsize, Ordering};
    let calls = Arc::new(AtomicUsize::new(0));
    let seen = calls.clone();
    let renderer = Renderer::Dot(Arc::new(move |_dot: &str| {
        seen.fetch_add(1, Ordering::SeqCst);
        Ok("<svg xmlns=\"http://www.w3.org/2000/svg\"/>".to_string())
    }));
    let mut rng = SplitMix64::new(5);
    let alphabet = random_alphabet(&mut rng, 3, 0.5);
    for (states, by_dot) in [(svg::DOT_LIMIT, true), (svg::DOT_LIMIT + 1, false)] {
        let params = RandomParams {
            states,
            ..RandomParams::default()
        };
        let a = random_automaton(&mut rng, "A", &alphabet, &params);
        let before = calls.load(Ordering::SeqCst);
        let (s, note) = svg::render(&a, None, &renderer);
        assert_eq!(
            calls.load(Ordering::SeqCst) > before,
            by_dot,
            "{states} states"
        );
        assert_eq!(note.is_some(), !by_dot);
        if !by_dot {
            assert_draws_everything(&a, &s);
        }
    }
    // A failing DOT renderer: the builtin one stands in, with a note.
    let failing = Renderer::Dot(Arc::new(|_: &str| Err("no".to_string())));
    let m = model("specs/small_factory.sct");
    let a = &m.automaton("SUPER").unwrap().automaton;
    let (s, note) = svg::render(a, None, &failing);
    assert_draws_everything(a, &s);
    assert!(note.unwrap().contains("the DOT renderer failed (no)"));
}

/// The centre of every state circle of a drawing, by the state's name.
fn state_centres(s: &str) -> Vec<(String, f64, f64)> {
    s.lines()
        .filter(|l| l.starts_with("<g class=\"state"))
        .map(|line| {
            let name = line.split("<title>").nth(1).unwrap();
            let name = name.split("</title>").next().unwrap().replace("&gt;", ">");
            let num = |k: &str| -> f64 {
                let at = line.find(&format!(" {k}=\"")).unwrap() + k.len() + 3;
                line[at..].split('"').next().unwrap().parse().unwrap()
            };
            (name, num("cx"), num("cy"))
        })
        .collect()
}

#[test]
fn a_followers_module_is_drawn_on_that_followers_partition() {
    // A uses the file's 2 × 6 partition, B its own 3 × 8 one.
    let m = model("tests/it/formations/designs.sct");
    for (name, rings, sectors) in [("S_mod_A", 2, 6), ("S_mod_B", 3, 8)] {
        let ma = m.automaton(name).unwrap();
        let p = ma.partition.as_ref().expect("a module knows its partition");
        assert_eq!((p.rings(), p.sectors()), (rings, sectors), "{name}");
        let a = &ma.automaton;
        let (s, note) = svg::render(a, Some(p), &Renderer::Builtin);
        assert_eq!(note, None);
        assert!(
            s.contains("class=\"legend\""),
            "{name} is not on its partition"
        );
        // Every transition is drawn: a full arrow, or a short one at the
        // region end of an arrow from the unplaced state.
        let edges = grouped_edges(a);
        let stubs = count(&s, "<g class=\"edge stub\">");
        assert_eq!(count(&s, "<path class=\"edge\"") + stubs, edges.len());
        assert!(stubs > 0, "placements from U are drawn short");
        assert_eq!(count(&s, "<g class=\"state"), a.num_states());
        let l = s.lines().find(|l| l.starts_with("<circle cx=")).unwrap();
        let num = |k: &str| -> f64 {
            let at = l.find(&format!("{k}=\"")).unwrap() + k.len() + 2;
            l[at..].split('"').next().unwrap().parse().unwrap()
        };
        let (cx, cy) = (num("cx"), num("cy"));
        // The outermost ring's circle: the partition's edge.
        let outer = s
            .lines()
            .filter(|l| l.starts_with("<circle cx="))
            .filter_map(|l| {
                l.split(" r=\"")
                    .nth(1)?
                    .split('"')
                    .next()?
                    .parse::<f64>()
                    .ok()
            })
            .fold(0.0, f64::max);
        let angle = |x: f64, y: f64| (cy - y).atan2(x - cx).rem_euclid(std::f64::consts::TAU);
        let inside = |t: f64, j: usize| t > p.angles()[j - 1] - 1e-9 && t < p.angles()[j] + 1e-9;
        let (mut rest, mut transit, mut unplaced) = (0, 0, 0);
        for (state, x, y) in state_centres(&s) {
            // The module's states: plant and specification components
            // agree, so the follower's own state names the place.
            let plant = state.split('|').next().unwrap();
            let region = |t: &str| -> (usize, usize) {
                let (i, j) = t.split_once(',').unwrap();
                (i.parse().unwrap(), j.parse().unwrap())
            };
            if plant == "U" {
                unplaced += 1;
                assert!(y > cy + outer, "{state} is under the partition");
            } else if let Some(r) = plant.strip_prefix("R[") {
                rest += 1;
                let (_, j) = region(r.trim_end_matches(']'));
                assert!(inside(angle(x, y), j), "{state} in its sector");
                assert!((x - cx).hypot(y - cy) < outer, "{state} inside");
            } else if let Some(t) = plant.strip_prefix("T[") {
                transit += 1;
                let (from, to) = t.trim_end_matches(']').split_once('>').unwrap();
                let ((_, j0), (_, j1)) = (region(from), region(to));
                // On the boundary it crosses: in the sector of both ends
                // (their shared ray) or, moving radially, in their sector.
                let t = angle(x, y);
                assert!(inside(t, j0) || inside(t, j1), "{state} at {t}");
            } else {
                panic!("{state}: not a follower's state");
            }
        }
        assert_eq!(unplaced, 1);
        // One state a region the module lets the follower rest in.
        assert!(rest > 0 && rest <= rings * sectors, "{name}: {rest}");
        assert!(transit > 0);
    }
    // A module of two followers has two places a state: drawn layered, at
    // a readable aspect although most of its states follow the placements.
    let pair = &m.automaton("S_mod_AB").unwrap().automaton;
    let (s, _) = svg::render(
        pair,
        m.automaton("S_mod_AB").unwrap().partition.as_ref(),
        &Renderer::Builtin,
    );
    assert!(!s.contains("class=\"legend\""));
    let size = |k: &str| -> f64 {
        let at = s.find(&format!("{k}=\"")).unwrap() + k.len() + 2;
        s[at..].split('"').next().unwrap().parse().unwrap()
    };
    let (w, h) = (size("width"), size("height"));
    assert!(w / h > 0.5 && w / h < 3.0, "{w} × {h}");
}
