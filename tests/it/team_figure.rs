//! The team's picture keeps its geometric promises on real runs: on
//! specs/formation3.sct's `v` scenario and other starts of that V, and on
//! tests/it/formations/pair.sct's scenario and a sweep of its placements,
//! no label touches a trajectory, a marker or another label, every label
//! found a place, both axes have one scale, and the ticks are round. The
//! claims are checked here on the boxes the SVG was written from, with a
//! test of their own (dense points along each path, not the layout's
//! clipping).

use sctc::diagnostics::SourceFile;
use sctc::driver::simulate::{SimulateRequest, plan, run_scenario};
use sctc::emit::team_plot::{Rect, TeamFigure, team_figure};
use sctc::hybrid::run::Run;
use sctc::model::{Model, ScenarioSpec};

/// True when a point of the segment from `a` to `b`, taken every 0.2 px,
/// lies in `r`.
fn crosses(r: &Rect, a: [f64; 2], b: [f64; 2]) -> bool {
    let n = ((b[0] - a[0]).hypot(b[1] - a[1]) / 0.2).ceil().max(1.0) as usize;
    (0..=n).any(|i| {
        let t = i as f64 / n as f64;
        let (x, y) = (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]));
        (r.x0..=r.x1).contains(&x) && (r.y0..=r.y1).contains(&y)
    })
}

fn disjoint(a: &Rect, b: &Rect) -> bool {
    a.x1 <= b.x0 || b.x1 <= a.x0 || a.y1 <= b.y0 || b.y1 <= a.y0
}

/// Every claim of the module header on one figure of a run of `n`
/// followers.
fn check(fig: &TeamFigure, n: usize, what: &str) {
    assert!(
        fig.unplaced.is_empty(),
        "{what}: no place for {:?}",
        fig.unplaced
    );
    // A name by each start, p_X by each place, and the leader.
    assert_eq!(fig.labels.len(), 2 * n + 1, "{what}");
    assert_eq!(fig.paths.len(), n, "{what}");
    for (k, l) in fig.labels.iter().enumerate() {
        // The drawn stroke is 2 px wide: its edge, not only its centre
        // line, stays out of the label.
        let ink = l.rect.grow(1.0);
        for (p, path) in fig.paths.iter().enumerate() {
            for w in path.windows(2) {
                assert!(
                    !crosses(&ink, w[0], w[1]),
                    "{what}: label {} {:?} crosses trajectory {p} at {:?}–{:?}",
                    l.text,
                    l.rect,
                    w[0],
                    w[1]
                );
            }
        }
        for m in &fig.markers {
            assert!(disjoint(&l.rect, m), "{what}: {} on a marker {m:?}", l.text);
        }
        for o in &fig.labels[k + 1..] {
            assert!(
                disjoint(&l.rect, &o.rect),
                "{what}: {} on {}",
                l.text,
                o.text
            );
        }
        let p = &fig.plot;
        assert!(
            l.rect.x0 >= p.x0 && l.rect.x1 <= p.x1 && l.rect.y0 >= p.y0 && l.rect.y1 <= p.y1,
            "{what}: {} outside the plot",
            l.text
        );
        // The label names what it stands by: it is drawn in the SVG, near
        // its point.
        let gap = (l.anchor[0].clamp(l.rect.x0, l.rect.x1) - l.anchor[0])
            .hypot(l.anchor[1].clamp(l.rect.y0, l.rect.y1) - l.anchor[1]);
        assert!(gap < 100.0, "{what}: {} is {gap} px from its point", l.text);
    }
    // One scale on both axes, and the whole window in the plot.
    assert!(
        (fig.scale_x - fig.scale_y).abs() < 1e-9 * fig.scale_x,
        "{what}: {} vs {} px/m",
        fig.scale_x,
        fig.scale_y
    );
    // Round ticks: one step of 1, 2 or 5 times a power of ten on both axes,
    // every tick a multiple of it, at least 60 px apart, three or more on
    // each axis, each written in the SVG.
    let mantissa = fig.step / 10f64.powf(fig.step.log10().floor());
    assert!(
        [1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-9),
        "{what}: step {}",
        fig.step
    );
    assert!(fig.step * fig.scale_x >= 60.0 - 1e-9, "{what}");
    for (axis, ticks, lo, hi) in [
        ("x", &fig.x_ticks, fig.view.x0, fig.view.x1),
        ("y", &fig.y_ticks, fig.view.y0, fig.view.y1),
    ] {
        assert!(ticks.len() >= 3, "{what}: {axis} ticks {ticks:?}");
        for t in ticks.iter() {
            let k = t / fig.step;
            assert!((k - k.round()).abs() < 1e-9, "{what}: {axis} tick {t}");
            assert!((lo..=hi).contains(t), "{what}: {axis} tick {t}");
            let label = format!("{}", k.round() as i64 * fig.step as i64).replace('-', "\u{2212}");
            if fig.step >= 1.0 {
                assert!(
                    fig.svg.contains(&format!(">{label}</text>")),
                    "{what}: {label}"
                );
            }
        }
        assert!(
            ticks
                .windows(2)
                .all(|w| (w[1] - w[0] - fig.step).abs() < 1e-9)
        );
    }
}

fn elaborate(name: &str, text: &str) -> Model {
    sctc::driver::elaborate(&SourceFile::new(name, text.to_string()))
        .unwrap_or_else(|ds| panic!("{}", ds[0].render()))
}

/// The run of `sc` and its picture.
fn figure(model: &Model, sc: &ScenarioSpec) -> (Run, TeamFigure) {
    let run = run_scenario(model, sc, &mut |_| {}).unwrap_or_else(|d| panic!("{}", d.render()));
    let f = model.formation(sc.formation.as_deref().unwrap()).unwrap();
    let fig = team_figure(&f.model, &run, 1000.0);
    (run, fig)
}

/// The ad-hoc run of `model` from `starts` (each in its follower's frame).
fn adhoc(model: &Model, starts: &[(&str, [f64; 2])]) -> ScenarioSpec {
    let request = SimulateRequest {
        starts: starts
            .iter()
            .map(|(n, p)| (Some(n.to_string()), *p))
            .collect(),
        ..Default::default()
    };
    plan(model, &request).unwrap().remove(0)
}

#[test]
fn formation3_pictures_keep_labels_off_the_paths() {
    let model = crate::team_liveness::model();
    let v = plan(model, &SimulateRequest::default())
        .unwrap()
        .into_iter()
        .find(|s| s.name == "v")
        .unwrap();
    let (run, fig) = figure(model, &v);
    assert!(run.clean(), "{:?}", run.problems);
    check(&fig, 3, "formation3 v");
    assert_eq!(fig, figure(model, &v).1, "deterministic");
    // Other starts of the same V (each in its follower's frame): spread
    // out, crossing over, and each on another side of its place.
    for starts in [
        [
            ("A", [12.0, 12.0]),
            ("B", [12.0, -12.0]),
            ("C", [0.0, 17.0]),
        ],
        [("A", [5.0, -15.0]), ("B", [5.0, 15.0]), ("C", [-16.0, 4.0])],
        [
            ("A", [-16.0, 5.0]),
            ("B", [-16.0, -5.0]),
            ("C", [16.0, -3.0]),
        ],
        [
            ("A", [18.0, 0.0]),
            ("B", [0.0, -18.0]),
            ("C", [-5.0, -16.0]),
        ],
    ] {
        let sc = adhoc(model, &starts);
        let (_, fig) = figure(model, &sc);
        check(&fig, 3, &format!("formation3 from {starts:?}"));
    }
}

#[test]
fn pair_pictures_keep_labels_off_the_paths() {
    let model = elaborate("pair.sct", include_str!("formations/pair.sct"));
    let v = plan(&model, &SimulateRequest::default()).unwrap().remove(0);
    let (run, fig) = figure(&model, &v);
    assert!(run.clean(), "{:?}", run.problems);
    check(&fig, 2, "pair v");
    // Every pair of starts on ring 2's middle circle (4.5 m) at the
    // sectors' middles, in each follower's own frame, that the formation
    // admits.
    let f = &model.formation("V").unwrap().model;
    let at = |k: usize| {
        let a = (30.0 + 60.0 * k as f64).to_radians();
        [4.5 * a.cos(), 4.5 * a.sin()]
    };
    let mut flown = 0;
    for a in 0..6 {
        for b in 0..6 {
            let (sa, sb) = (at(a), at(b));
            if f.check_placement(&[sa, sb]).is_err() {
                continue;
            }
            let sc = adhoc(&model, &[("A", sa), ("B", sb)]);
            let (_, fig) = figure(&model, &sc);
            check(&fig, 2, &format!("pair from A {sa:?}, B {sb:?}"));
            flown += 1;
        }
    }
    assert!(flown >= 10, "only {flown} placements flown");
}
