//! `build`: every output of a specification in memory — per automaton its
//! DOT, SVG (PNG) and `.gen`; per scenario its run's plots (a run with a
//! problem is a failed check); the design map; the generated controllers
//! (`controller.rs` for the single follower, `V_team_controller.rs` per
//! formation, whose move rule is checked from every admitted placement);
//! `report.json` and `report.html` — so that the caller writes them all or
//! none.

use std::sync::Arc;

use super::outputs;
use super::simulate::{Files, add_svg, run_plots, run_scenario};
use crate::diagnostics::{Diagnostic, SourceFile};
use crate::emit::palette::Palette;
use crate::emit::report::CheckReport;
use crate::emit::{dot, sim, svg};
use crate::model::{self, CheckOutcome, Model};

/// What `build` should produce besides the DOT files and the report.
#[derive(Clone, Debug)]
pub struct BuildOptions {
    /// Render an SVG per automaton.
    pub svg: bool,
    /// Who draws them: sctc's own renderer, or a DOT renderer the caller
    /// passes in (the binary passes Graphviz when it is installed).
    pub renderer: svg::Renderer,
    /// With fonts, a PNG beside every SVG.
    pub png: Option<crate::emit::png::Fonts>,
    /// The state and memory limits of the elaboration.
    pub budget: crate::des::Budget,
    /// Write the `.dot` and `.gen` files only of automata with at most
    /// this many states ([`outputs::FILE_LIMIT`] by default; `usize::MAX`
    /// for every automaton, `build --all-automata`).
    pub file_limit: usize,
    /// Reads the model files of `import`s (none by default).
    pub loader: crate::model::Loader,
}

impl Default for BuildOptions {
    fn default() -> Self {
        BuildOptions {
            svg: true,
            renderer: svg::Renderer::Builtin,
            png: None,
            budget: crate::des::Budget::default(),
            file_limit: outputs::FILE_LIMIT,
            loader: crate::model::Loader::default(),
        }
    }
}

/// Every output of a build, by path relative to the output folder.
#[derive(Clone, Debug)]
pub struct BuildOutput {
    pub files: Files,
    pub report: CheckReport,
}

/// Builds a specification (module header).
pub fn build(
    file: &Arc<SourceFile>,
    options: &BuildOptions,
) -> Result<BuildOutput, Vec<Diagnostic>> {
    let model = super::elaborate_with(file, &options.budget, &options.loader)?;
    outputs::check_output_names(&model).map_err(|d| vec![d])?;
    let mut report = CheckReport::of(&model);
    let mut files = Files::new();
    let mut errors = Vec::new();
    let mut logs = crate::emit::html::EventLogs::new();
    let mut singles = Vec::new();
    for sc in &model.scenarios {
        let run = match run_scenario(&model, sc, &mut |_| {}) {
            Ok(run) => run,
            Err(d) => {
                errors.push(d);
                continue;
            }
        };
        match run_plots(
            &model,
            sc,
            &run,
            &format!("{}_", sc.name),
            options.png.as_ref(),
        ) {
            Ok(plots) => files.extend(plots),
            Err(d) => {
                errors.push(d);
                continue;
            }
        }
        report.checks.push(run_outcome(sc, &run));
        report.simulations.push(sim::RunSummary::of(&run));
        logs.insert(sc.name.clone(), sim::event_rows(&run));
        if sc.formation.is_none() {
            singles.push(run);
        }
    }
    team_controllers(file, &model, &mut report, &mut files, &mut errors);
    if singles.len() > 1
        && let Some(certified) = &model.certified
    {
        // One more plot with every single-follower scenario's trajectory.
        let refs: Vec<&crate::hybrid::Run> = singles.iter().collect();
        let title = format!("{}: all scenarios", model.name);
        match crate::emit::plot::trajectory_svg(&certified.design, &refs, &title) {
            Ok(svg) => add_svg(
                &mut files,
                outputs::ALL_SCENARIOS,
                svg,
                options.png.as_ref(),
            )
            .unwrap_or_else(|d| errors.push(d)),
            Err(e) => errors.push(Diagnostic::error(format!(
                "cannot plot the scenarios: {}",
                e.0
            ))),
        }
    }
    if let Some(map) = design_map(&model) {
        add_svg(&mut files, outputs::DESIGN, map, options.png.as_ref())
            .unwrap_or_else(|d| errors.push(d));
    }
    match controller_source(file, &model, &mut report) {
        Some(Ok(code)) => {
            files.insert(outputs::CONTROLLER_RS.to_string(), code.into_bytes());
        }
        Some(Err(d)) => errors.push(d),
        None => {}
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    let partition = model.certified.as_ref().map(|c| &c.design.partition);
    // One colour per event family in every picture and in the report.
    let palette = Palette::new(model.automata.iter().map(|m| m.automaton.alphabet()));
    let mut held_back = Vec::new();
    for m in &model.automata {
        let n = m.automaton.num_states();
        let written = n <= options.file_limit;
        // The DOT text is the whole graph; Graphviz is handed it only for
        // what it can lay out (the renderer draws the rest itself).
        let d =
            (written || n <= dot::SUMMARY_LIMIT).then(|| dot::to_dot_with(&m.automaton, &palette));
        if options.svg {
            let (s, note) = svg::render_with_dot(
                &m.automaton,
                d.as_deref(),
                m.partition.as_ref().or(partition),
                &options.renderer,
                &palette,
            );
            add_svg(&mut files, &m.name, s, options.png.as_ref()).map_err(|d| vec![d])?;
            report.notes.extend(note);
        }
        if !written {
            held_back.push(format!("{} ({n} states)", m.name));
            continue;
        }
        if let Some(d) = d {
            files.insert(outputs::automaton_file(&m.name, "dot"), d.into_bytes());
        }
        files.insert(
            outputs::automaton_file(&m.name, "gen"),
            crate::faudes::write_gen(&m.automaton).into_bytes(),
        );
    }
    if !held_back.is_empty() {
        report.notes.push(format!(
            "no .dot or .gen written for {}: more than {} states each; `sctc build {} --all-automata` writes them, `sctc show {} NAME` prints one",
            held_back.join(", "),
            options.file_limit,
            file.name,
            file.name
        ));
    }
    files.insert(
        outputs::REPORT_JSON.to_string(),
        report.to_json().into_bytes(),
    );
    let html = crate::emit::html::report_html(&report, &files, &logs, &palette);
    files.insert(outputs::REPORT_HTML.to_string(), html.into_bytes());
    Ok(BuildOutput { files, report })
}

/// The outcome of a scenario's run as a check of `build`: a run with
/// problems (a follower outside ring 1 at the end among them) fails.
fn run_outcome(sc: &model::ScenarioSpec, run: &crate::hybrid::Run) -> CheckOutcome {
    let problems: Vec<String> = run
        .problems
        .iter()
        .map(|p| {
            let who = p
                .follower
                .map_or(String::new(), |k| format!("{} ", run.followers[k].name));
            let at = p.region.map_or(String::new(), |r| format!(" in {r}"));
            format!("{who}t = {:.2} s{at}: {}", p.t, p.message)
        })
        .collect();
    let holds = match &sc.formation {
        None => format!(
            "the run under `{}` has no problems and ends in ring 1",
            sc.supervisor
        ),
        Some(_) => format!(
            "the team run under `{}` has no problems (no separation violation) and every follower ends in ring 1",
            sc.supervisor
        ),
    };
    CheckOutcome::simulation(&sc.name, sc.line, &problems, holds)
}

/// The design map of a spec with a certified design. The commands drawn
/// are those of the first single-follower scenario's supervisor (the one
/// controller.rs compiles): every controller event it enables at a region
/// state of its closed loop with G, or with the leader plant when that
/// scenario has a leader. Without such a scenario the map shows the
/// partition and the leaders.
fn design_map(model: &Model) -> Option<String> {
    use crate::hybrid::geometry::Region;
    use crate::hybrid::plant_model::{PlantEvent, PlantState};
    let c = model.certified.as_ref()?;
    let first = model.scenarios.iter().find(|s| s.formation.is_none());
    let leader = first.and_then(|s| s.leader.map(|(r, _)| r));
    let mut commands: crate::emit::design_map::Commands = std::collections::BTreeMap::new();
    let mut supervisor = "no supervisor (no scenario)".to_string();
    if let Some(sup) = first.and_then(|s| model.automaton(&s.supervisor)) {
        supervisor = sup.name.clone();
        let plant = model::hybrid_bridge::derive_plant(c, leader);
        let (closed, pairs) = crate::des::parallel_with_pairs(&plant.automaton, &sup.automaton);
        let to_plant = crate::hybrid::plant_model::event_map(&closed, &plant.automaton);
        for (x, e, _) in closed.transitions() {
            let PlantState::Rest(r) = plant.meaning(pairs[x as usize].0) else {
                continue;
            };
            let Some(PlantEvent::Command(l)) =
                to_plant[e as usize].map(|pe| plant.events[pe as usize])
            else {
                continue;
            };
            let ls = commands.entry(r).or_default();
            if !ls.contains(&l) {
                ls.push(l);
            }
        }
    }
    let mut leaders: Vec<Region> = model
        .leaders
        .iter()
        .map(|l| Region {
            i: l.region.0,
            j: l.region.1,
        })
        .collect();
    leaders.extend(leader.map(|(i, j)| Region { i, j }));
    leaders.sort();
    leaders.dedup();
    Some(crate::emit::design_map::design_svg(
        &c.design,
        &c.certs,
        &commands,
        &leaders,
        &supervisor,
    ))
}

/// The generated Rust controller (`controller.rs`) for a spec with a
/// hybrid design: it compiles the supervisor that the spec's first
/// single-follower scenario drives — the one meant to fly the vehicle — and
/// the design's certified vertex tables. Without a design there is nothing
/// to generate; with a design but no such scenario, the report says how to
/// get one.
fn controller_source(
    file: &Arc<SourceFile>,
    model: &Model,
    report: &mut CheckReport,
) -> Option<Result<String, Diagnostic>> {
    let certified = model.certified.as_ref()?;
    let single: Vec<&model::ScenarioSpec> = model
        .scenarios
        .iter()
        .filter(|s| s.formation.is_none())
        .collect();
    let Some(sup) = single
        .first()
        .and_then(|sc| model.automaton(&sc.supervisor))
    else {
        report.notes.push(if model.formations.is_empty() {
            "no controller.rs: add a `simulate` block with `start = ...;` naming the supervisor that should fly the vehicle".to_string()
        } else {
            "no controller.rs: no scenario flies the file's single follower (each formation has its own NAME_team_controller.rs)".to_string()
        });
        return None;
    };
    let others: Vec<&str> = single
        .iter()
        .map(|sc| sc.supervisor.as_str())
        .filter(|&n| n != sup.name)
        .collect();
    if !others.is_empty() {
        report.notes.push(format!(
            "controller.rs compiles `{}`, the first scenario's supervisor; scenarios also use {}",
            sup.name,
            others.join(", ")
        ));
    }
    let source = crate::emit::rust::GenSource {
        spec_file: file.name.clone(),
        spec_name: model.name.clone(),
        supervisor_name: sup.name.clone(),
        sctc_version: env!("CARGO_PKG_VERSION").to_string(),
    };
    let tables = crate::lower::ControllerTables::of(
        &certified.design,
        &certified.certs,
        &sup.automaton,
        &sup.name,
    );
    Some(
        tables
            .and_then(|t| crate::emit::rust::controller_rs(&t, &source))
            .map_err(|e| e.to_diagnostic().at(sup.span.clone())),
    )
}

/// `build`'s generated team controller of each formation,
/// `NAME_team_controller.rs` (`lower::team`, `emit::rust::team`: one `no_std` file with a
/// module per follower and per avoidance supervisor, the move rule's table
/// and the `Team`). The rule it carries is the modular closed loop's; that
/// it brings the team to its formation from every placement the modules
/// admit is checked here, on that closed loop, and recorded as a check.
fn team_controllers(
    file: &Arc<SourceFile>,
    model: &Model,
    report: &mut CheckReport,
    files: &mut Files,
    errors: &mut Vec<Diagnostic>,
) {
    for f in &model.formations {
        let made = f
            .modules()
            .map_err(|e| Diagnostic::error(e.to_string()))
            .and_then(|modules| {
                let policy = f.modular_policy().map_err(|e| {
                    Diagnostic::error(format!("formation `{}`: the move rule: {e}", f.name))
                })?;
                let lp = f.modular_loop().map_err(Diagnostic::error)?;
                let reach = crate::formation::verify(&lp, &*policy);
                let code =
                    crate::lower::TeamTables::of(&f.name, &f.model, &f.certs, modules, &policy)
                        .and_then(|t| {
                            crate::emit::rust::team_controller_rs(
                                &t,
                                &file.name,
                                env!("CARGO_PKG_VERSION"),
                            )
                        })
                        .map_err(|e| e.to_diagnostic())?;
                Ok((code, reach))
            });
        match made {
            Ok((code, reach)) => {
                report.checks.push(CheckOutcome {
                    name: format!("team controller of {} reaches the formation", f.name),
                    passed: reach.holds(),
                    counterexample: None,
                    shown_controllable: None,
                    detail: match &reach.failure {
                        None => format!(
                            "{}: from each of the {} placements its modules admit, its move rule brings the team to the formation in at most {} events",
                            outputs::team_controller_file(&f.name),
                            reach.placements,
                            reach.longest
                        ),
                        Some(x) => format!(
                            "{}: its move rule fails from {} of the {} placements its modules admit, first in `{}`",
                            outputs::team_controller_file(&f.name),
                            reach.failing,
                            reach.placements,
                            x.state_text
                        ),
                    },
                    line: f.line,
                });
                files.insert(outputs::team_controller_file(&f.name), code.into_bytes());
            }
            Err(d) => errors.push(d),
        }
    }
}
