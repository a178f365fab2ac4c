//! The pipeline behind `sctc check` and `sctc build`: parse, elaborate,
//! report, and (for build) emit every output file in memory so the caller
//! can write them all or none.

use crate::des::Budget;
use crate::diagnostics::{Diagnostic, SourceFile};
use crate::emit::{dot, report, svg};
use crate::model::{self, Model};
use std::collections::BTreeMap;
use std::sync::Arc;

pub use crate::emit::report::{AutomatonSummary, CheckReport};

/// Stack for parsing and elaboration: both recurse over the input's
/// nesting (bounded by the syntax layer), and a debug build's frames are
/// large, so the default 2–8 MB of a thread is not enough for the deepest
/// input the grammar accepts. The memory is reserved, not committed.
const STACK_BYTES: usize = 256 << 20;

/// Parses and elaborates a `.sct` file within the default limits.
pub fn elaborate(file: &Arc<SourceFile>) -> Result<Model, Vec<Diagnostic>> {
    elaborate_with(file, &Budget::default())
}

/// [`elaborate`] within `budget`: every product, synthesis and joint plant
/// the file builds stops at its state and memory limits with an error.
pub fn elaborate_with(file: &Arc<SourceFile>, budget: &Budget) -> Result<Model, Vec<Diagnostic>> {
    let run = || {
        let ast = crate::syntax::parse(file)?;
        model::elaborate_with(file, &ast, *budget)
    };
    std::thread::scope(|scope| {
        match std::thread::Builder::new()
            .name("sctc-elaborate".into())
            .stack_size(STACK_BYTES)
            .spawn_scoped(scope, run)
        {
            Ok(handle) => handle
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic)),
            // No thread to be had: run here and rely on the depth bound.
            Err(_) => run(),
        }
    })
}

/// Checks a specification: its automata and the verdict of every `check`.
pub fn check(file: &Arc<SourceFile>) -> Result<CheckReport, Vec<Diagnostic>> {
    check_with(file, &Budget::default())
}

/// [`check`] within `budget` (see [`elaborate_with`]).
pub fn check_with(file: &Arc<SourceFile>, budget: &Budget) -> Result<CheckReport, Vec<Diagnostic>> {
    Ok(CheckReport::of(&elaborate_with(file, budget)?))
}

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
    pub budget: Budget,
}

impl Default for BuildOptions {
    fn default() -> Self {
        BuildOptions {
            svg: true,
            renderer: svg::Renderer::Builtin,
            png: None,
            budget: Budget::default(),
        }
    }
}

/// Every output of a build, by path relative to the output folder.
#[derive(Clone, Debug)]
pub struct BuildOutput {
    pub files: BTreeMap<String, Vec<u8>>,
    pub report: CheckReport,
}

/// Builds a specification: per automaton `NAME.dot`, `NAME.svg` and
/// `NAME.gen` (libFAUDES); per scenario `NAME_trajectory.svg`,
/// `NAME_velocity.svg` and `NAME_distance.svg` (a scenario whose run has
/// problems counts as a failed check); `scenarios.svg` with every
/// trajectory when there are several; `design.svg` for a spec with a
/// design; a PNG beside each SVG when [`BuildOptions::png`] has fonts;
/// `report.json`; and `report.html`, all of it in one page. The driver runs the
/// simulations and draws their plots (the model layer does neither).
pub fn build(
    file: &Arc<SourceFile>,
    options: &BuildOptions,
) -> Result<BuildOutput, Vec<Diagnostic>> {
    let model = elaborate_with(file, &options.budget)?;
    check_output_names(&model).map_err(|d| vec![d])?;
    let mut report = CheckReport::of(&model);
    let mut files = BTreeMap::new();
    let mut errors = Vec::new();
    let mut all_runs = Vec::new();
    let mut logs = crate::emit::html::EventLogs::new();
    for sc in &model.scenarios {
        let (Some(certified), Some(sup)) = (&model.certified, model.automaton(&sc.supervisor))
        else {
            errors.push(Diagnostic::error(format!(
                "scenario `{}` cannot be simulated: its design or supervisor is missing",
                sc.name
            )));
            continue;
        };
        let scenario = model::hybrid_bridge::scenario(sc);
        let run = match run_scenario(certified, &sup.automaton, &scenario, &mut |_| {}) {
            Ok(run) => run,
            Err(d) => {
                errors.push(d);
                continue;
            }
        };
        match plot_files(
            certified,
            &run,
            &sc.supervisor,
            &format!("{}_", sc.name),
            options.png.as_ref(),
        ) {
            Ok(plots) => files.extend(plots),
            Err(d) => {
                errors.push(d);
                continue;
            }
        }
        let problems: Vec<String> = run.problems.iter().map(describe_problem).collect();
        report.checks.push(model::CheckOutcome::simulation(
            &sc.name,
            sc.line,
            &problems,
            format!("the run under `{}` has no problems", sc.supervisor),
        ));
        report
            .simulations
            .push(crate::emit::sim::RunSummary::of(&run, &sc.supervisor));
        logs.insert(
            sc.name.clone(),
            crate::emit::sim::events_csv(&certified.design.partition, &run),
        );
        all_runs.push(run);
    }
    team_build_runs(&model, options, &mut report, &mut files, &mut errors);
    team_controllers(file, &model, &mut files, &mut errors);
    if all_runs.len() > 1
        && let Some(certified) = &model.certified
    {
        // One more plot with every scenario's trajectory.
        let refs: Vec<&crate::hybrid::SimResult> = all_runs.iter().collect();
        let title = format!("{}: all scenarios", model.name);
        match crate::emit::plot::trajectory_svg(&certified.design, &refs, &title) {
            Ok(svg) => add_svg(&mut files, "scenarios", svg, options.png.as_ref())
                .unwrap_or_else(|d| errors.push(d)),
            Err(e) => errors.push(Diagnostic::error(format!(
                "cannot plot the scenarios: {}",
                e.0
            ))),
        }
    }
    if let Some(map) = design_map(&model) {
        add_svg(&mut files, "design", map, options.png.as_ref()).unwrap_or_else(|d| errors.push(d));
    }
    match controller_source(file, &model, &mut report) {
        Some(Ok(code)) => {
            files.insert("controller.rs".to_string(), code.into_bytes());
        }
        Some(Err(d)) => errors.push(d),
        None => {}
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    let partition = model.certified.as_ref().map(|c| &c.design.partition);
    for m in &model.automata {
        let d = dot::to_dot(&m.automaton);
        if options.svg {
            let (s, note) =
                svg::render_with_dot(&m.automaton, Some(&d), partition, &options.renderer);
            add_svg(&mut files, &m.name, s, options.png.as_ref()).map_err(|d| vec![d])?;
            report.notes.extend(note);
        }
        files.insert(format!("{}.dot", m.name), d.into_bytes());
        files.insert(
            format!("{}.gen", m.name),
            crate::faudes::write_gen(&m.automaton).into_bytes(),
        );
    }
    files.insert("report.json".to_string(), report.to_json().into_bytes());
    let html = crate::emit::html::report_html(&report, &files, &logs);
    files.insert("report.html".to_string(), html.into_bytes());
    Ok(BuildOutput { files, report })
}

/// Adds `STEM.svg` and, with fonts, `STEM.png`.
fn add_svg(
    files: &mut BTreeMap<String, Vec<u8>>,
    stem: &str,
    svg: String,
    png: Option<&crate::emit::png::Fonts>,
) -> Result<(), Diagnostic> {
    if let Some(fonts) = png {
        let bytes = crate::emit::png::svg_to_png(&svg, fonts)
            .map_err(|e| Diagnostic::error(format!("cannot rasterise `{stem}.svg` to PNG: {e}")))?;
        files.insert(format!("{stem}.png"), bytes);
    }
    files.insert(format!("{stem}.svg"), svg.into_bytes());
    Ok(())
}

/// The plots of a run, as files `PREFIXtrajectory.svg`, `PREFIXvelocity.svg`
/// and `PREFIXdistance.svg` (with PNGs when there are fonts): the partition
/// with the trajectory and the leader (Figs. 23, 26), V_x and V_y over time
/// (Fig. 24) and the distance to the desired position (Fig. 25).
fn plot_files(
    c: &model::hybrid_bridge::Certified,
    run: &crate::hybrid::SimResult,
    supervisor: &str,
    prefix: &str,
    png: Option<&crate::emit::png::Fonts>,
) -> Result<BTreeMap<String, Vec<u8>>, Diagnostic> {
    use crate::emit::plot;
    let name = &run.scenario.name;
    let plot_error =
        |e: plot::PlotError| Diagnostic::error(format!("cannot plot scenario `{name}`: {}", e.0));
    let title = format!("{name} (supervisor {supervisor})");
    let mut files = BTreeMap::new();
    for (suffix, svg) in [
        (
            "trajectory",
            plot::trajectory_svg(&c.design, &[run], &title),
        ),
        ("velocity", plot::velocity_svg(&c.design, run)),
        ("distance", plot::distance_svg(&c.design, run)),
    ] {
        add_svg(
            &mut files,
            &format!("{prefix}{suffix}"),
            svg.map_err(plot_error)?,
            png,
        )?;
    }
    Ok(files)
}

/// The design map of a spec with a certified design. The commands drawn
/// are those of the first scenario's supervisor (the one controller.rs
/// compiles): every controller event it enables at a region state of its
/// closed loop with G, or with the leader plant when that scenario has a
/// leader. Without a scenario the map shows the partition and the leaders.
fn design_map(model: &Model) -> Option<String> {
    use crate::hybrid::geometry::{Label, Region};
    let c = model.certified.as_ref()?;
    let first = model.scenarios.first();
    let leader = first.and_then(|s| s.leader.map(|(r, _)| r));
    let mut commands: crate::emit::design_map::Commands = BTreeMap::new();
    let mut supervisor = "no supervisor (no scenario)".to_string();
    if let Some(sup) = first.and_then(|s| model.automaton(&s.supervisor)) {
        supervisor = sup.name.clone();
        let plant = model::hybrid_bridge::derive_plant(c, leader);
        let (closed, pairs) = crate::des::parallel_with_pairs(&plant, &sup.automaton);
        let regions: BTreeMap<String, Region> = c
            .design
            .partition
            .regions()
            .map(|r| (r.state_name(), r))
            .collect();
        for (x, e, _) in closed.transitions() {
            let name = plant.state_name(pairs[x as usize].0);
            let (Some(&r), Some(l)) = (
                regions.get(&name),
                Label::from_event_name(closed.alphabet().name(e)),
            ) else {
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

/// Files of a build folder that no declaration names.
pub const FIXED_OUTPUTS: &[&str] = &[
    "report.json",
    "report.html",
    "controller.rs",
    "design.svg",
    "design.png",
    "scenarios.svg",
    "scenarios.png",
];

/// What `build` writes for an automaton `NAME`: `NAME` + each suffix.
pub const AUTOMATON_OUTPUTS: &[&str] = &[".dot", ".svg", ".png", ".gen"];

/// What `build` writes for a scenario `NAME`: `NAME_` + each suffix.
pub const SCENARIO_OUTPUTS: &[&str] = &[
    "trajectory.svg",
    "trajectory.png",
    "velocity.svg",
    "velocity.png",
    "distance.svg",
    "distance.png",
];

/// What `build` writes for a formation scenario `NAME`: `NAME_` + each suffix.
pub const TEAM_SCENARIO_OUTPUTS: &[&str] = &["team.svg", "team.png"];

/// What `build` writes for a formation `NAME`: `NAME_` + each suffix.
pub const FORMATION_OUTPUTS: &[&str] = &["team_controller.rs"];

/// Rejects a spec in which two declarations would write the same file of
/// a build folder (an automaton `fig23_trajectory` and scenario `fig23`'s
/// plot, an automaton `design` and the design map), compared without case
/// because macOS and Windows file systems ignore it (`G` and `g`). The
/// error points at the later declaration.
pub fn check_output_names(model: &Model) -> Result<(), Diagnostic> {
    use crate::diagnostics::Span;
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
        claim(m.name.clone(), AUTOMATON_OUTPUTS, what, Some(&m.span));
    }
    for sc in &model.scenarios {
        let what = format!("scenario `{}`", sc.name);
        claim(
            format!("{}_", sc.name),
            SCENARIO_OUTPUTS,
            what,
            Some(&sc.span),
        );
    }
    for sc in &model.team_scenarios {
        let what = format!("scenario `{}`", sc.name);
        claim(
            format!("{}_", sc.name),
            TEAM_SCENARIO_OUTPUTS,
            what,
            sc.span.as_ref(),
        );
    }
    for f in &model.formations {
        let what = format!("formation `{}`", f.name);
        claim(
            format!("{}_", f.name),
            FORMATION_OUTPUTS,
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

/// The generated Rust controller (`controller.rs`) for a spec with a
/// hybrid design: it compiles the supervisor that the spec's `simulate`
/// scenarios drive — the one meant to fly the vehicle — and the design's
/// certified vertex tables. Without a design there is nothing to generate;
/// with a design but no scenario, the report says how to get one.
fn controller_source(
    file: &Arc<SourceFile>,
    model: &Model,
    report: &mut CheckReport,
) -> Option<Result<String, Diagnostic>> {
    let certified = model.certified.as_ref()?;
    let Some(sup) = model
        .scenarios
        .first()
        .and_then(|sc| model.automaton(&sc.supervisor))
    else {
        report.notes.push(
            "no controller.rs: add a `simulate` block naming the supervisor that should fly the vehicle"
                .to_string(),
        );
        return None;
    };
    let others: Vec<&str> = model
        .scenarios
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
    Some(
        crate::emit::rust::controller_rs(
            &certified.design,
            &certified.certs,
            &sup.automaton,
            &source,
        )
        .map_err(|e| e.to_diagnostic().at(sup.span.clone())),
    )
}

/// The stable text form of every automaton of a model, for snapshots.
pub fn model_text(model: &Model) -> String {
    let mut out = String::new();
    for m in &model.automata {
        out.push_str(&format!(
            "// {} {} = {}\n",
            m.kind.as_str(),
            m.name,
            m.origin
        ));
        out.push_str(&report::automaton_text(&m.automaton));
        out.push('\n');
    }
    out
}

/// The name of the run `sctc simulate --start X,Y` makes.
pub const ADHOC_SCENARIO: &str = "adhoc";

/// What `simulate` should run: the declared scenarios (all, or the one
/// named), or one ad-hoc run from `start`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SimulateRequest {
    /// Run only the declared scenario of this name.
    pub scenario: Option<String>,
    /// Make one ad-hoc run (named [`ADHOC_SCENARIO`]) from this start
    /// instead; it may not be combined with `scenario`.
    pub start: Option<[f64; 2]>,
    /// The ad-hoc run's leader position (no leader when absent); only with `start`.
    pub leader: Option<[f64; 2]>,
    /// The simulated time (s). Overrides the scenarios' durations; an
    /// ad-hoc run takes the first declared scenario's when absent.
    pub duration: Option<f64>,
    /// The supervisor automaton to run. Overrides the scenarios'
    /// supervisors; an ad-hoc run takes the first declared scenario's when
    /// absent. It must be a supervisor, or a specification that a passing
    /// `check controllable(SPEC, ...)` shows controllable.
    pub supervisor: Option<String>,
    /// With fonts, a PNG beside every plot.
    pub png: Option<crate::emit::png::Fonts>,
    /// The ad-hoc run's name (its output folder); [`ADHOC_SCENARIO`] when absent.
    pub name: Option<String>,
    /// The state and memory limits of the elaboration.
    pub budget: Budget,
}

impl SimulateRequest {
    /// The checks that need no specification, made before elaborating it.
    pub fn validate(&self) -> Result<(), Diagnostic> {
        if self.start.is_some() && self.scenario.is_some() {
            return Err(Diagnostic::error(
                "a run is either a declared scenario or an ad-hoc start, not both",
            )
            .with_hint("drop `--scenario` or `--start`"));
        }
        if self.leader.is_some() && self.start.is_none() {
            return Err(
                Diagnostic::error("a leader position is only taken by an ad-hoc run")
                    .with_hint("give `--start X,Y` too, or declare the leader in the scenario"),
            );
        }
        check_duration(self.duration)?;
        if let Some(n) = &self.name {
            if self.start.is_none() {
                return Err(Diagnostic::error("`--name` names an ad-hoc run")
                    .with_hint("give `--start X,Y` too; a declared scenario has its own name"));
            }
            check_run_name(n)?;
        }
        Ok(())
    }
}

/// A `--duration`: positive, finite, at most [`model::MAX_DURATION_S`].
fn check_duration(duration: Option<f64>) -> Result<(), Diagnostic> {
    match duration {
        Some(d) if !(d.is_finite() && d > 0.0 && d <= model::MAX_DURATION_S) => {
            Err(Diagnostic::error(format!(
                "the duration must be a positive number of seconds (at most 1e5), got {d}"
            )))
        }
        _ => Ok(()),
    }
}

/// A `--name`: it becomes a folder name, so no separators and no `..`.
fn check_run_name(n: &str) -> Result<(), Diagnostic> {
    if n.is_empty()
        || !n
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        return Err(Diagnostic::error(format!(
            "the run name `{n}` may only use letters, digits, `_` and `-`"
        ))
        .with_hint("it names the run's output folder, e.g. `--name far_start`"));
    }
    Ok(())
}

/// How far `simulate` has got: run `run` (0-based) of `runs`, at simulated
/// time `t` of `duration`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimProgress<'a> {
    pub run: usize,
    pub runs: usize,
    pub scenario: &'a str,
    pub t: f64,
    pub duration: f64,
}

/// One simulated run with its output files.
#[derive(Clone, Debug)]
pub struct SimulatedRun {
    /// The name of the supervisor automaton that drove the run.
    pub supervisor: String,
    pub result: crate::hybrid::SimResult,
    pub summary: crate::emit::sim::RunSummary,
    /// By file name: `trajectory.csv`, `events.csv`, `summary.json`,
    /// `trajectory.svg`, `velocity.svg`, `distance.svg`.
    pub files: BTreeMap<String, Vec<u8>>,
}

impl SimulatedRun {
    pub fn name(&self) -> &str {
        &self.result.scenario.name
    }
}

/// Every run of a `simulate` command, in declaration order.
#[derive(Clone, Debug)]
pub struct SimulateOutput {
    /// The system's name (`system NAME;`, or the file stem).
    pub system: String,
    pub runs: Vec<SimulatedRun>,
}

impl SimulateOutput {
    /// True when no run reports a problem.
    pub fn all_clean(&self) -> bool {
        self.runs.iter().all(|r| r.result.clean())
    }
}

/// One run to make: the scenario for the hybrid layer and the name of its supervisor.
struct PlannedRun {
    scenario: crate::hybrid::Scenario,
    supervisor: String,
}

/// An ad-hoc run's supervisor and duration: the request's, else those of
/// `first`, the scenario it takes them from; `none` says why there is none.
fn adhoc_defaults(
    supervisor: Option<&str>,
    duration: Option<f64>,
    first: Option<(&str, f64)>,
    none: &str,
) -> Result<(String, f64), Diagnostic> {
    let supervisor = match (supervisor, first) {
        (Some(s), _) => s.to_string(),
        (None, Some((s, _))) => s.to_string(),
        (None, None) => {
            return Err(Diagnostic::error(format!(
                "an ad-hoc run needs a supervisor, and {none} to take it from"
            ))
            .with_hint("give `--supervisor NAME`"));
        }
    };
    let duration = match (duration, first) {
        (Some(d), _) | (None, Some((_, d))) => d,
        (None, None) => {
            return Err(Diagnostic::error(format!(
                "an ad-hoc run needs a duration, and {none} to take it from"
            ))
            .with_hint("give `--duration T` (seconds)"));
        }
    };
    Ok((supervisor, duration))
}

/// Chooses the runs of a request, or says why the request does not fit the model.
fn plan_runs(model: &Model, request: &SimulateRequest) -> Result<Vec<PlannedRun>, Diagnostic> {
    request.validate()?;
    let known = || {
        if model.scenarios.is_empty() {
            "the specification declares no scenario".to_string()
        } else {
            let names: Vec<&str> = model.scenarios.iter().map(|s| s.name.as_str()).collect();
            format!("known scenarios: {}", names.join(", "))
        }
    };
    let mut runs = Vec::new();
    if let Some(start) = request.start {
        let first = model.scenarios.first();
        let (supervisor, duration) = adhoc_defaults(
            request.supervisor.as_deref(),
            request.duration,
            first.map(|f| (f.supervisor.as_str(), f.duration)),
            "the specification declares no scenario",
        )?;
        let name = request.name.as_deref().unwrap_or(ADHOC_SCENARIO);
        if model.scenarios.iter().any(|s| s.name == name) {
            return Err(Diagnostic::error(format!(
                "the ad-hoc run would be named `{name}`, like a declared scenario"
            ))
            .with_hint("give it another name with `--name`, so the scenario's outputs stay"));
        }
        runs.push(PlannedRun {
            scenario: crate::hybrid::Scenario {
                name: name.to_string(),
                start,
                leader: request.leader,
                duration,
            },
            supervisor,
        });
    } else {
        let chosen: Vec<&model::ScenarioSpec> = match &request.scenario {
            Some(name) => match model.scenarios.iter().find(|s| &s.name == name) {
                Some(s) => vec![s],
                None => {
                    return Err(
                        Diagnostic::error(format!("no scenario `{name}`")).with_hint(known())
                    );
                }
            },
            None => model.scenarios.iter().collect(),
        };
        if chosen.is_empty() {
            return Err(Diagnostic::error("there is no scenario to simulate")
                .with_hint("declare one with `simulate NAME { ... }`, or give `--start X,Y`"));
        }
        for s in chosen {
            let mut scenario = model::hybrid_bridge::scenario(s);
            if let Some(d) = request.duration {
                scenario.duration = d;
            }
            runs.push(PlannedRun {
                scenario,
                supervisor: request
                    .supervisor
                    .clone()
                    .unwrap_or_else(|| s.supervisor.clone()),
            });
        }
    }
    for r in &runs {
        if let Some(a) = model.automaton(&r.supervisor) {
            check_runnable(model, a)?;
        } else {
            let supervisors: Vec<&str> = model
                .automata
                .iter()
                .filter(|a| a.kind == crate::syntax::ast::AutomatonKind::Supervisor)
                .map(|a| a.name.as_str())
                .collect();
            let hint = if supervisors.is_empty() {
                "the specification declares no supervisor".to_string()
            } else {
                format!("supervisors: {}", supervisors.join(", "))
            };
            return Err(
                Diagnostic::error(format!("no automaton `{}`", r.supervisor)).with_hint(hint),
            );
        }
    }
    Ok(runs)
}

/// A run is driven by a supervisor, or by a specification that a passing
/// `check controllable(SPEC, ...)` shows controllable: anything else (a
/// plant, a closed loop) would be simulated as if it were a controller.
fn check_runnable(model: &Model, a: &model::ModelAutomaton) -> Result<(), Diagnostic> {
    use crate::syntax::ast::AutomatonKind;
    let shown = model
        .automata
        .iter()
        .position(|m| m.name == a.name)
        .is_some_and(|i| model.shown_controllable(i));
    match a.kind {
        AutomatonKind::Supervisor => Ok(()),
        AutomatonKind::Spec if shown => Ok(()),
        kind => {
            let what = match kind {
                AutomatonKind::Plant => "a plant",
                AutomatonKind::Spec => "a specification not shown controllable",
                _ => "an automaton that is not a supervisor",
            };
            let supervisors: Vec<&str> = model
                .automata
                .iter()
                .filter(|m| m.kind == AutomatonKind::Supervisor)
                .map(|m| m.name.as_str())
                .collect();
            let mut hint = "give a supervisor (`supervisor S = supcon(G, H);`), or a specification with a passing `check controllable(H, G);`".to_string();
            if !supervisors.is_empty() {
                hint.push_str(&format!("; supervisors: {}", supervisors.join(", ")));
            }
            Err(Diagnostic::error(format!(
                "`{}` is {what}, so it cannot drive a simulation",
                a.name
            ))
            .with_hint(hint))
        }
    }
}

/// Simulates a specification's scenarios (or one ad-hoc run) under the
/// supervisors the specification defines, and makes every output file of
/// each run in memory (see [`SimulatedRun::files`]). `progress` sees each
/// run advance. Any run that cannot be made (an unknown scenario or
/// supervisor, a start outside the horizon, ...) fails the whole command;
/// problems found during a run are in its result.
pub fn simulate(
    file: &Arc<SourceFile>,
    request: &SimulateRequest,
    progress: &mut dyn FnMut(SimProgress<'_>),
) -> Result<SimulateOutput, Vec<Diagnostic>> {
    use crate::emit::sim;
    // Arguments that are wrong whatever the file says fail before the
    // (possibly long) elaboration.
    request.validate().map_err(|d| vec![d])?;
    let model = elaborate_with(file, &request.budget)?;
    let plan = plan_runs(&model, request).map_err(|d| vec![d])?;
    let Some(certified) = &model.certified else {
        return Err(vec![
            Diagnostic::error("the specification has no certified hybrid design to simulate")
                .with_hint("a simulation needs a partition, a velocity bound and controllers"),
        ]);
    };
    let mut runs = Vec::new();
    let count = plan.len();
    for (k, planned) in plan.into_iter().enumerate() {
        let sup = model
            .automaton(&planned.supervisor)
            .expect("plan_runs checked the supervisor");
        let sc = &planned.scenario;
        let result = run_scenario(certified, &sup.automaton, sc, &mut |t| {
            progress(SimProgress {
                run: k,
                runs: count,
                scenario: &sc.name,
                t,
                duration: sc.duration,
            })
        })
        .map_err(|d| vec![d])?;
        let summary = sim::RunSummary::of(&result, &planned.supervisor);
        let mut files = BTreeMap::new();
        files.insert(
            "trajectory.csv".to_string(),
            sim::trajectory_csv(&result).into_bytes(),
        );
        files.insert(
            "events.csv".to_string(),
            sim::events_csv(&certified.design.partition, &result).into_bytes(),
        );
        files.insert("summary.json".to_string(), summary.to_json().into_bytes());
        files.extend(
            plot_files(
                certified,
                &result,
                &planned.supervisor,
                "",
                request.png.as_ref(),
            )
            .map_err(|d| vec![d])?,
        );
        runs.push(SimulatedRun {
            supervisor: planned.supervisor,
            result,
            summary,
            files,
        });
    }
    Ok(SimulateOutput {
        system: model.name.clone(),
        runs,
    })
}

/// The sampling period of a team run's `trajectory.csv` (s).
pub const TEAM_SAMPLE_PERIOD: f64 = 0.1;

/// Runs a formation's scenario under its supervisor.
/// The formation a team scenario flies.
fn team_formation<'m>(
    model: &'m Model,
    sc: &model::formation::TeamScenarioSpec,
) -> Result<&'m model::formation::FormationSpec, Diagnostic> {
    model.formation(&sc.formation).ok_or_else(|| {
        Diagnostic::error(format!(
            "scenario `{}`: no formation `{}`",
            sc.name, sc.formation
        ))
    })
}

pub fn run_team(
    model: &Model,
    sc: &model::formation::TeamScenarioSpec,
) -> Result<crate::formation::TeamResult, Diagnostic> {
    let spec = team_formation(model, sc)?;
    let Some(sup) = model.automaton(&sc.supervisor) else {
        let names: Vec<&str> = model.automata.iter().map(|a| a.name.as_str()).collect();
        return Err(
            Diagnostic::error(format!("no automaton `{}`", sc.supervisor))
                .with_hint(format!("automata: {}", names.join(", "))),
        );
    };
    check_runnable(model, sup)?;
    let scenario = crate::formation::TeamScenario {
        name: sc.name.clone(),
        starts: sc.starts.clone(),
        duration: sc.duration,
        sample_period: TEAM_SAMPLE_PERIOD,
        script: Vec::new(),
    };
    let modules = spec
        .modules()
        .map_err(|e| Diagnostic::error(format!("team run `{}`: {e}", sc.name)))?;
    let choice = crate::formation::TeamChoice::new(modules, spec.model.len());
    crate::formation::simulate_team_with(
        &spec.model,
        &spec.certs,
        &sup.automaton,
        &choice,
        &scenario,
    )
    .map_err(|e| Diagnostic::error(e.to_string()))
}

/// The files of a team run: `trajectory.csv`, `summary.json` and the plot
/// `team.svg` (with `team.png` when there are fonts), each named `PREFIX...`.
pub fn team_files(
    model: &Model,
    run: &crate::formation::TeamResult,
    formation: &str,
    prefix: &str,
    png: Option<&crate::emit::png::Fonts>,
) -> Result<BTreeMap<String, Vec<u8>>, Diagnostic> {
    use crate::emit::{team, team_plot};
    let spec = model
        .formation(formation)
        .ok_or_else(|| Diagnostic::error(format!("no formation `{formation}`")))?;
    let mut files = BTreeMap::new();
    files.insert(
        format!("{prefix}trajectory.csv"),
        team::trajectory_csv(run).into_bytes(),
    );
    files.insert(
        format!("{prefix}summary.json"),
        team::summary_json(run).into_bytes(),
    );
    let svg = team_plot::team_svg(&spec.model, run, 800.0);
    add_svg(&mut files, &format!("{prefix}team"), svg, png)?;
    Ok(files)
}

/// The problems of a team run, one sentence each (a separation violation
/// is one of them).
pub fn team_problems(run: &crate::formation::TeamResult) -> Vec<String> {
    run.problems
        .iter()
        .map(|p| format!("t = {:.3} s: {:?}: {}", p.t, p.kind, p.message))
        .collect()
}

/// A `simulate` of a formation: its declared scenarios (all, or the one
/// named), or one ad-hoc run with a start per follower.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TeamRequest {
    pub scenario: Option<String>,
    /// `--start A=X,Y`, one per follower (in that follower's frame).
    pub starts: Vec<(String, [f64; 2])>,
    /// `--leader X,Y`: refused, see [`simulate_formation`].
    pub leader: Option<[f64; 2]>,
    pub duration: Option<f64>,
    pub supervisor: Option<String>,
    pub name: Option<String>,
    pub png: Option<crate::emit::png::Fonts>,
    /// The state and memory limits of the elaboration.
    pub budget: Budget,
}

/// One team run and its files (`trajectory.csv`, `summary.json`, `team.svg`).
#[derive(Clone, Debug)]
pub struct TeamRun {
    pub supervisor: String,
    pub result: crate::formation::TeamResult,
    pub files: BTreeMap<String, Vec<u8>>,
}

/// Every run of a formation `simulate`.
#[derive(Clone, Debug)]
pub struct TeamOutput {
    pub system: String,
    pub runs: Vec<TeamRun>,
}

impl TeamOutput {
    /// True when no run has a problem (a separation violation is one).
    pub fn all_clean(&self) -> bool {
        self.runs.iter().all(|r| r.result.problems.is_empty())
    }
}

/// Simulates a formation's scenarios, or one ad-hoc run from `--start
/// A=X,Y ...`. The leader is the origin of the leader's frame, where the
/// supervisor's leader-forbidden regions were computed, so a `--leader`
/// elsewhere is refused: the guarantee would not hold for it.
pub fn simulate_formation(
    file: &Arc<SourceFile>,
    request: &TeamRequest,
) -> Result<TeamOutput, Vec<Diagnostic>> {
    let one = |d: Diagnostic| vec![d];
    if request.leader.is_some_and(|l| l != [0.0, 0.0]) {
        return Err(one(Diagnostic::error(
            "in a formation the leader is the origin of the leader's frame",
        )
        .with_hint("the supervisor keeps every follower d_min away from it there; drop `--leader` (or give `--leader 0,0`)")));
    }
    check_duration(request.duration).map_err(one)?;
    // A team run's name is a folder name too (it was not checked here, so
    // `--name ../x` wrote outside `sim/`).
    if let Some(n) = &request.name {
        check_run_name(n).map_err(one)?;
    }
    let model = elaborate_with(file, &request.budget)?;
    let mut plan: Vec<model::formation::TeamScenarioSpec> = Vec::new();
    if request.starts.is_empty() {
        let chosen: Vec<&model::formation::TeamScenarioSpec> = match &request.scenario {
            Some(n) => model
                .team_scenarios
                .iter()
                .filter(|s| &s.name == n)
                .collect(),
            None => model.team_scenarios.iter().collect(),
        };
        if chosen.is_empty() {
            let names: Vec<&str> = model
                .team_scenarios
                .iter()
                .map(|s| s.name.as_str())
                .collect();
            return Err(one(match &request.scenario {
                Some(n) => Diagnostic::error(format!("no formation scenario `{n}`"))
                    .with_hint(format!("formation scenarios: {}", names.join(", "))),
                None => Diagnostic::error("there is no formation scenario to simulate")
                    .with_hint("declare one with `simulate NAME { start A = (x, y); ... }`, or give `--start A=X,Y` per follower"),
            }));
        }
        for s in chosen {
            let mut s = s.clone();
            if let Some(d) = request.duration {
                s.duration = d;
            }
            if let Some(sup) = &request.supervisor {
                s.supervisor = sup.clone();
            }
            plan.push(s);
        }
    } else {
        plan.push(adhoc_team(&model, request).map_err(one)?);
    }
    let mut runs = Vec::new();
    for sc in plan {
        let result = run_team(&model, &sc).map_err(one)?;
        let files =
            team_files(&model, &result, &sc.formation, "", request.png.as_ref()).map_err(one)?;
        runs.push(TeamRun {
            supervisor: sc.supervisor.clone(),
            result,
            files,
        });
    }
    Ok(TeamOutput {
        system: model.name.clone(),
        runs,
    })
}

/// The ad-hoc run of `--start A=X,Y ...`: the formation whose followers the
/// starts name; supervisor and duration from the request or its first scenario.
fn adhoc_team(
    model: &Model,
    request: &TeamRequest,
) -> Result<model::formation::TeamScenarioSpec, Diagnostic> {
    let names: Vec<&str> = request.starts.iter().map(|(n, _)| n.as_str()).collect();
    for (k, n) in names.iter().enumerate() {
        if names[..k].contains(n) {
            return Err(Diagnostic::error(format!(
                "`--start {n}=...` is given twice"
            )));
        }
    }
    let Some(spec) = model.formations.iter().find(|f| f.has_followers(&names)) else {
        let known: Vec<String> = model.formations.iter().map(|f| f.describe()).collect();
        return Err(Diagnostic::error(format!(
            "the starts name {}, which are not the followers of any formation",
            names.join(", ")
        ))
        .with_hint(if known.is_empty() {
            "the specification declares no formation".to_string()
        } else {
            format!(
                "give `--start NAME=X,Y` for every follower of one formation: {}",
                known.join("; ")
            )
        }));
    };
    let first = model
        .team_scenarios
        .iter()
        .find(|s| s.formation == spec.name);
    let (supervisor, duration) = adhoc_defaults(
        request.supervisor.as_deref(),
        request.duration,
        first.map(|f| (f.supervisor.as_str(), f.duration)),
        "the formation has no scenario",
    )?;
    let name = request
        .name
        .clone()
        .unwrap_or_else(|| ADHOC_SCENARIO.to_string());
    if model.team_scenarios.iter().any(|s| s.name == name)
        || model.scenarios.iter().any(|s| s.name == name)
    {
        return Err(Diagnostic::error(format!(
            "the ad-hoc run would be named `{name}`, like a declared scenario"
        ))
        .with_hint("give it another name with `--name`, so the scenario's outputs stay"));
    }
    let starts: Vec<[f64; 2]> = spec
        .in_follower_order(&request.starts, |(n, _)| n.as_str())
        .into_iter()
        .map(|(_, p)| *p)
        .collect();
    Ok(model::formation::TeamScenarioSpec {
        name,
        formation: spec.name.clone(),
        supervisor,
        starts,
        duration,
        line: 0,
        span: None,
    })
}

/// `build`'s part for formations: each formation scenario is run, its plot
/// written as `NAME_team.svg` (and PNG), and its problems (a separation
/// violation is one) make its `simulate NAME` check fail.
fn team_build_runs(
    model: &Model,
    options: &BuildOptions,
    report: &mut CheckReport,
    files: &mut BTreeMap<String, Vec<u8>>,
    errors: &mut Vec<Diagnostic>,
) {
    for sc in &model.team_scenarios {
        let (spec, run) =
            match team_formation(model, sc).and_then(|f| Ok((f, run_team(model, sc)?))) {
                Ok(r) => r,
                Err(d) => {
                    errors.push(d);
                    continue;
                }
            };
        let svg = crate::emit::team_plot::team_svg(&spec.model, &run, 800.0);
        if let Err(d) = add_svg(
            files,
            &format!("{}_team", sc.name),
            svg,
            options.png.as_ref(),
        ) {
            errors.push(d);
            continue;
        }
        report
            .checks
            .push(model::formation::run_outcome(sc, &team_problems(&run)));
    }
}

/// `build`'s generated team controller of each formation,
/// `NAME_team_controller.rs` (`emit::team_rust`: one `no_std` file with a
/// module per follower and per avoidance supervisor, and the `Team`).
fn team_controllers(
    file: &Arc<SourceFile>,
    model: &Model,
    files: &mut BTreeMap<String, Vec<u8>>,
    errors: &mut Vec<Diagnostic>,
) {
    for f in &model.formations {
        let code = f
            .modules()
            .map_err(|e| Diagnostic::error(e.to_string()))
            .and_then(|modules| {
                crate::emit::team_rust::team_controller_rs(
                    &f.model,
                    &f.certs,
                    modules,
                    &f.name,
                    &file.name,
                    env!("CARGO_PKG_VERSION"),
                )
                .map_err(|e| e.to_diagnostic())
            });
        match code {
            Ok(code) => {
                files.insert(format!("{}_team_controller.rs", f.name), code.into_bytes());
            }
            Err(d) => errors.push(d),
        }
    }
}

/// True when the file parses and declares a formation: its scenarios are
/// team runs (`sctc simulate` then takes [`simulate_formation`]'s path).
/// Parsing only, no elaboration: cheap even for a large formation.
pub fn declares_formation(file: &Arc<SourceFile>) -> bool {
    crate::syntax::parse(file).is_ok_and(|ast| {
        ast.statements
            .iter()
            .any(|s| matches!(s, crate::syntax::ast::Statement::Formation(_)))
    })
}

/// Runs one scenario under `supervisor` (the driver runs simulations; the
/// model layer only describes them), calling `progress` with the
/// simulated time as the run advances (see
/// [`crate::hybrid::simulate_with_progress`]). A scenario that cannot be run at
/// all (a start outside the horizon, in the leader's region, ...) is an
/// error; problems found during the run are in the result.
fn run_scenario(
    c: &model::hybrid_bridge::Certified,
    supervisor: &crate::des::Automaton,
    scenario: &crate::hybrid::Scenario,
    progress: &mut dyn FnMut(f64),
) -> Result<crate::hybrid::SimResult, Diagnostic> {
    crate::hybrid::simulate_with_progress(&c.design, &c.certs, supervisor, scenario, progress)
        .map_err(|e| e.to_diagnostic())
}

/// A problem of a run in one line: when, where and what.
fn describe_problem(p: &crate::hybrid::simulate::Problem) -> String {
    format!("t = {:.2} s in {}: {}", p.t, p.region, p.message)
}
