//! Every file name a `build` or a `simulate` writes, in one place: the
//! fixed outputs, an automaton's, a run's and a formation's. The build, the
//! simulate command, the report page (which links to them) and the check
//! that no two declarations write one file all take their names from here.

use std::collections::BTreeMap;

use crate::diagnostics::{Diagnostic, Span};
use crate::model::Model;

/// `report.json`: the checks, automata, certificates and runs.
pub const REPORT_JSON: &str = "report.json";
/// `report.html`: the same as one self-contained page.
pub const REPORT_HTML: &str = "report.html";
/// The generated single-follower controller.
pub const CONTROLLER_RS: &str = "controller.rs";
/// The design map's stem (`design.svg`, `design.png`).
pub const DESIGN: &str = "design";
/// Every single-follower run together (`scenarios.svg`, `.png`).
pub const ALL_SCENARIOS: &str = "scenarios";

/// A run's own files, in its folder (`simulate`) or prefixed by the
/// scenario's name and `_` (`build`, for the plots).
pub const TRAJECTORY_CSV: &str = "trajectory.csv";
pub const EVENTS_CSV: &str = "events.csv";
pub const SUMMARY_JSON: &str = "summary.json";
/// The stems of a run's plots: every run, of one follower or a team, has
/// the same three.
pub const PLOTS: [&str; 3] = ["trajectory", "velocity", "distance"];

/// The files of a build folder that no declaration names.
pub const FIXED_OUTPUTS: &[&str] = &[
    REPORT_JSON,
    REPORT_HTML,
    CONTROLLER_RS,
    "design.svg",
    "design.png",
    "scenarios.svg",
    "scenarios.png",
];

/// What `build` writes for an automaton `NAME`: `NAME` + each suffix.
pub const AUTOMATON_SUFFIXES: &[&str] = &[".dot", ".svg", ".png", ".gen"];

/// What `build` writes for a scenario `NAME`: `NAME_` + each suffix.
pub const SCENARIO_SUFFIXES: &[&str] = &[
    "trajectory.svg",
    "trajectory.png",
    "velocity.svg",
    "velocity.png",
    "distance.svg",
    "distance.png",
];

/// What `build` writes for a formation `NAME`: `NAME_` + each suffix.
pub const FORMATION_SUFFIXES: &[&str] = &["team_controller.rs"];

/// An automaton's file with extension `ext` (`"svg"`).
/// The most states of an automaton whose `.dot` and `.gen` files a default
/// build writes. A formation's joint automata have a million states and
/// 100–300 MB of text each (specs/formation3.sct wrote 740 MB); past this
/// they are written only on request (`build --all-automata`), and `sctc
/// show` prints any of them. Their pictures (summaries) and report entries
/// are always there.
pub const FILE_LIMIT: usize = 20_000;

pub fn automaton_file(name: &str, ext: &str) -> String {
    format!("{name}.{ext}")
}

/// The stem of a build's plot `what` of scenario `name` (`fig23_velocity`).
pub fn scenario_plot(name: &str, what: &str) -> String {
    format!("{name}_{what}")
}

/// A formation's generated team controller.
pub fn team_controller_file(formation: &str) -> String {
    format!("{formation}_team_controller.rs")
}

/// Rejects a spec in which two declarations would write the same file of
/// a build folder (an automaton `fig23_trajectory` and scenario `fig23`'s
/// plot, an automaton `design` and the design map), compared without case
/// because macOS and Windows file systems ignore it (`G` and `g`). The
/// error points at the later declaration.
pub fn check_output_names(model: &Model) -> Result<(), Diagnostic> {
    struct Owner {
        what: String,
        span: Option<Span>,
    }
    let mut owners: Vec<(String, String, Owner)> = FIXED_OUTPUTS
        .iter()
        .map(|f| {
            (
                f.to_lowercase(),
                f.to_string(),
                Owner {
                    what: "sctc itself".to_string(),
                    span: None,
                },
            )
        })
        .collect();
    // Each declaration's files: its name followed by each suffix.
    let mut claim = |stem: String, suffixes: &[&str], what: String, span: Option<&Span>| {
        for suffix in suffixes {
            let f = format!("{stem}{suffix}");
            owners.push((
                f.to_lowercase(),
                f,
                Owner {
                    what: what.clone(),
                    span: span.cloned(),
                },
            ));
        }
    };
    for m in &model.automata {
        let what = format!("automaton `{}`", m.name);
        claim(m.name.clone(), AUTOMATON_SUFFIXES, what, Some(&m.span));
    }
    for sc in &model.scenarios {
        let what = format!("scenario `{}`", sc.name);
        claim(
            format!("{}_", sc.name),
            SCENARIO_SUFFIXES,
            what,
            sc.span.as_ref(),
        );
    }
    for f in &model.formations {
        let what = format!("formation `{}`", f.name);
        claim(
            format!("{}_", f.name),
            FORMATION_SUFFIXES,
            what,
            Some(&f.span),
        );
    }
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    for (k, (key, _, _)) in owners.iter().enumerate() {
        let Some(&first) = seen.get(key) else {
            seen.insert(key.clone(), k);
            continue;
        };
        let (a, b) = (&owners[first], &owners[k]);
        // The later declaration is at fault; sctc's own names come first.
        let (earlier, later) = match (&a.2.span, &b.2.span) {
            (Some(x), Some(y)) if x.start > y.start => (b, a),
            _ => (a, b),
        };
        let mut d = Diagnostic::error(format!(
            "{} would write `{}`, which {} also writes",
            later.2.what, later.1, earlier.2.what
        ))
        .with_hint(if earlier.2.span.is_none() {
            format!("rename it: `{}` is a file of every build", earlier.1)
        } else if earlier.1 == later.1 {
            "rename one of them".to_string()
        } else {
            format!(
                "`{}` and `{}` are the same file where case is ignored (macOS, Windows); rename one of them",
                earlier.1, later.1
            )
        });
        if let Some(s) = &later.2.span {
            d = d.at(s.clone()).with_label("declared here");
        }
        if let Some(s) = &earlier.2.span {
            d = d.with_secondary(s.clone(), format!("{} declared here", earlier.2.what));
        }
        return Err(d);
    }
    Ok(())
}
