//! `simulate`, and the runs `build` makes: one path for a single follower
//! and for a team. A scenario — declared, or ad hoc from `--start` — is a
//! [`ScenarioSpec`]; [`run_scenario`] flies it under its supervisor (the
//! hybrid simulator for the file's follower, the formation's with the move
//! rule for a team) into one [`Run`], and [`run_files`] makes every file of
//! that run from it.

use std::collections::BTreeMap;
use std::sync::Arc;

use super::outputs;
use crate::diagnostics::{Diagnostic, SourceFile};
use crate::emit::png::Fonts;
use crate::emit::{plot, sim, team_plot};
use crate::hybrid::HybridDesign;
use crate::hybrid::run::Run;
use crate::model::{self, DriveRefusal, Model, ScenarioSpec};

/// The files of one run (or of a build), by name.
pub type Files = BTreeMap<String, Vec<u8>>;

/// The name of the run `sctc simulate --start …` makes.
pub const ADHOC_SCENARIO: &str = "adhoc";

/// What `simulate` should run: the declared scenarios (all, or the one
/// named), or one ad-hoc run from `starts`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SimulateRequest {
    /// Run only the declared scenario of this name.
    pub scenario: Option<String>,
    /// Make one ad-hoc run (named [`ADHOC_SCENARIO`]) from these starts
    /// instead: one unnamed start for the file's single follower, or one
    /// `NAME=` start per follower of a formation (each in its own frame).
    pub starts: Vec<(Option<String>, [f64; 2])>,
    /// The ad-hoc single follower's leader position (no leader when absent).
    pub leader: Option<[f64; 2]>,
    /// The simulated time (s). Overrides the scenarios' durations; an
    /// ad-hoc run takes its first like scenario's when absent.
    pub duration: Option<f64>,
    /// The supervisor automaton to run. Overrides the scenarios'
    /// supervisors; an ad-hoc run takes its first like scenario's when
    /// absent. It must be a supervisor, or a specification that a passing
    /// `check controllable(SPEC, ...)` shows controllable.
    pub supervisor: Option<String>,
    /// With fonts, a PNG beside every plot.
    pub png: Option<Fonts>,
    /// The ad-hoc run's name (its output folder); [`ADHOC_SCENARIO`] when absent.
    pub name: Option<String>,
    /// The state and memory limits of the elaboration.
    pub budget: crate::des::Budget,
    /// Reads the model files of `import`s (none by default).
    pub loader: crate::model::Loader,
}

impl SimulateRequest {
    /// The checks that need no specification, made before elaborating it.
    pub fn validate(&self) -> Result<(), Diagnostic> {
        let adhoc = !self.starts.is_empty();
        if adhoc && self.scenario.is_some() {
            return Err(Diagnostic::error(
                "a run is either a declared scenario or an ad-hoc start, not both",
            )
            .with_hint("drop `--scenario` or `--start`"));
        }
        let named = self.starts.iter().filter(|(n, _)| n.is_some()).count();
        if named > 0 && named < self.starts.len() {
            return Err(Diagnostic::error(
                "`--start X,Y` (the file's single follower) and `--start NAME=X,Y` (a formation's followers) are mixed",
            )
            .with_hint("give one `--start X,Y`, or one `--start NAME=X,Y` per follower of a formation"));
        }
        if named == 0 && self.starts.len() > 1 {
            return Err(Diagnostic::error("`--start` is given several times")
                .with_hint("one follower has one start; a formation's starts are named: `--start A=X,Y --start B=X,Y`"));
        }
        if self.leader.is_some() && !adhoc {
            return Err(
                Diagnostic::error("a leader position is only taken by an ad-hoc run")
                    .with_hint("give `--start X,Y` too, or declare the leader in the scenario"),
            );
        }
        if self.leader.is_some() && named > 0 {
            return Err(Diagnostic::error(
                "in a formation the leader is the origin of the leader's frame",
            )
            .with_hint(
                "the supervisor keeps every follower d_min away from it there; drop `--leader`",
            ));
        }
        check_duration(self.duration)?;
        if let Some(n) = &self.name {
            if !adhoc {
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
    pub run: Run,
    pub summary: sim::RunSummary,
    /// By file name: `trajectory.csv`, `events.csv`, `summary.json` and the
    /// plots (`trajectory.svg`, `velocity.svg`, `distance.svg`, with PNGs).
    pub files: Files,
}

impl SimulatedRun {
    pub fn name(&self) -> &str {
        &self.run.name
    }
}

/// Every run of a `simulate` command, in declaration order.
#[derive(Clone, Debug)]
pub struct SimulateOutput {
    /// The system's name (`system NAME;`, or the file stem).
    pub system: String,
    pub runs: Vec<SimulatedRun>,
    /// Whether the supervisors came from the run cache.
    pub cache: super::CacheUse,
}

impl SimulateOutput {
    /// True when no run reports a problem.
    pub fn all_clean(&self) -> bool {
        self.runs.iter().all(|r| r.run.clean())
    }
}

/// The supervisor and duration of an ad-hoc run: the request's, else those
/// of `first`, the like scenario it takes them from; `none` says why there
/// is none.
fn adhoc_defaults(
    request: &SimulateRequest,
    first: Option<&ScenarioSpec>,
    none: &str,
) -> Result<(String, f64), Diagnostic> {
    let supervisor = match (&request.supervisor, first) {
        (Some(s), _) => s.clone(),
        (None, Some(f)) => f.supervisor.clone(),
        (None, None) => {
            return Err(Diagnostic::error(format!(
                "an ad-hoc run needs a supervisor, and {none} to take it from"
            ))
            .with_hint("give `--supervisor NAME`"));
        }
    };
    let duration = match (request.duration, first) {
        (Some(d), _) => d,
        (None, Some(f)) => f.duration,
        (None, None) => {
            return Err(Diagnostic::error(format!(
                "an ad-hoc run needs a duration, and {none} to take it from"
            ))
            .with_hint("give `--duration T` (seconds)"));
        }
    };
    Ok((supervisor, duration))
}

/// The runs of a request, or why the request does not fit the model.
pub fn plan(model: &Model, request: &SimulateRequest) -> Result<Vec<ScenarioSpec>, Diagnostic> {
    request.validate()?;
    let mut runs = Vec::new();
    if !request.starts.is_empty() {
        let name = request
            .name
            .clone()
            .unwrap_or_else(|| ADHOC_SCENARIO.to_string());
        if model.scenarios.iter().any(|s| s.name == name) {
            return Err(Diagnostic::error(format!(
                "the ad-hoc run would be named `{name}`, like a declared scenario"
            ))
            .with_hint("give it another name with `--name`, so the scenario's outputs stay"));
        }
        let names: Vec<&str> = request
            .starts
            .iter()
            .filter_map(|(n, _)| n.as_deref())
            .collect();
        let spec = if names.is_empty() {
            let first = model.scenarios.iter().find(|s| s.formation.is_none());
            let (supervisor, duration) = adhoc_defaults(
                request,
                first,
                "the file declares no single-follower scenario",
            )?;
            let leader = match (request.leader, &model.certified) {
                (None, _) => None,
                (Some(l), Some(c)) => Some((
                    c.design
                        .partition
                        .locate(l)
                        .map(|r| (r.i, r.j))
                        .ok_or_else(|| {
                            Diagnostic::error(format!(
                                "the leader ({}, {}) is outside the control horizon of radius {}",
                                l[0],
                                l[1],
                                c.design.partition.r_max()
                            ))
                            .with_hint("leave `--leader` out for a run without one")
                        })?,
                    l,
                )),
                (Some(_), None) => None,
            };
            ScenarioSpec {
                name,
                supervisor,
                duration,
                formation: None,
                starts: vec![request.starts[0].1],
                leader,
                line: 0,
                span: None,
            }
        } else {
            let f = model::scenario::formation_for(&model.formations, &names).map_err(|e| {
                Diagnostic::error(format!("the starts do not fit a formation: {e}")).with_hint(
                    "give `--start NAME=X,Y` for every follower of one formation, each in its own frame",
                )
            })?;
            let first = model
                .scenarios
                .iter()
                .find(|s| s.formation.as_deref() == Some(&f.name));
            let (supervisor, duration) =
                adhoc_defaults(request, first, "the formation has no scenario")?;
            let starts = f
                .in_follower_order(&request.starts, |(n, _)| n.as_deref().unwrap_or(""))
                .into_iter()
                .map(|(_, p)| *p)
                .collect();
            ScenarioSpec {
                name,
                supervisor,
                duration,
                formation: Some(f.name.clone()),
                starts,
                leader: None,
                line: 0,
                span: None,
            }
        };
        runs.push(spec);
    } else {
        let chosen: Vec<&ScenarioSpec> = match &request.scenario {
            Some(name) => match model.scenarios.iter().find(|s| &s.name == name) {
                Some(s) => vec![s],
                None => {
                    let hint = if model.scenarios.is_empty() {
                        "the specification declares no scenario".to_string()
                    } else {
                        let names: Vec<&str> =
                            model.scenarios.iter().map(|s| s.name.as_str()).collect();
                        format!("known scenarios: {}", names.join(", "))
                    };
                    return Err(Diagnostic::error(format!("no scenario `{name}`")).with_hint(hint));
                }
            },
            None => model.scenarios.iter().collect(),
        };
        if chosen.is_empty() {
            return Err(Diagnostic::error("there is no scenario to simulate")
                .with_hint("declare one with `simulate NAME { ... }`, or give `--start X,Y` (`--start A=X,Y` per follower of a formation)"));
        }
        for s in chosen {
            let mut s = s.clone();
            if let Some(d) = request.duration {
                s.duration = d;
            }
            if let Some(sup) = &request.supervisor {
                s.supervisor = sup.clone();
            }
            runs.push(s);
        }
    }
    for r in &runs {
        if let Some(s) = model.symbolic.get(&r.supervisor) {
            if r.formation.as_deref() != Some(s.formation.as_str()) {
                return Err(Diagnostic::error(format!(
                    "`{}` supervises the formation `{}`, not the followers of scenario `{}`",
                    r.supervisor, s.formation, r.name
                ))
                .with_hint(format!("give one start per follower of `{}`", s.formation)));
            }
            continue;
        }
        if let Err(why) = model.drives(&r.supervisor) {
            let supervisors = model.supervisors();
            let list = if supervisors.is_empty() {
                "the specification declares no supervisor".to_string()
            } else {
                format!("supervisors: {}", supervisors.join(", "))
            };
            return Err(match why {
                DriveRefusal::Unknown => {
                    Diagnostic::error(format!("no automaton `{}`", r.supervisor)).with_hint(list)
                }
                DriveRefusal::Not(what) => Diagnostic::error(format!(
                    "`{}` is {what}, so it cannot drive a simulation",
                    r.supervisor
                ))
                .with_hint(format!(
                    "give a supervisor (`supervisor S = supcon(G, H);`), or a specification with a passing `check controllable(H, G);`; {list}"
                )),
            });
        }
    }
    Ok(runs)
}

/// Flies one scenario under its supervisor (the model has checked that it
/// may drive a run). A scenario that cannot be flown at all (a start outside
/// the horizon, an unsafe placement, ...) is an error; problems found during
/// the run are in the result.
pub fn run_scenario(
    model: &Model,
    sc: &ScenarioSpec,
    progress: &mut dyn FnMut(f64),
) -> Result<Run, Diagnostic> {
    if let Some(s) = model.symbolic.get(&sc.supervisor) {
        return run_symbolic(model, sc, s, progress);
    }
    let sup = model
        .automaton(&sc.supervisor)
        .ok_or_else(|| Diagnostic::error(format!("no automaton `{}`", sc.supervisor)))?;
    match &sc.formation {
        None => {
            let Some(c) = &model.certified else {
                return Err(Diagnostic::error(
                    "the specification has no certified hybrid design to simulate",
                )
                .with_hint("a simulation needs a partition, a velocity bound and controllers"));
            };
            let scenario = crate::hybrid::Scenario {
                name: sc.name.clone(),
                supervisor: sc.supervisor.clone(),
                start: sc.starts[0],
                leader: sc.leader.map(|(_, p)| p),
                duration: sc.duration,
            };
            crate::hybrid::simulate_with_progress(
                &c.design,
                &c.certs,
                &sup.automaton,
                &scenario,
                progress,
            )
            .map_err(|e| e.to_diagnostic())
        }
        Some(name) => {
            let f = model
                .formation(name)
                .ok_or_else(|| Diagnostic::error(format!("no formation `{name}`")))?;
            let modular = model.modular.get(&sc.supervisor) == Some(name);
            let policy = f
                .policy(&sc.supervisor, &sup.automaton, modular)
                .map_err(|e| {
                    Diagnostic::error(format!(
                        "scenario `{}`: the move rule for `{}`: {e}",
                        sc.name, sc.supervisor
                    ))
                })?;
            let run = crate::formation::simulate_team(
                &f.model,
                &f.certs,
                &sup.automaton,
                &*policy,
                &team_scenario(sc),
            )
            .map_err(team_error)?;
            progress(run.end_time);
            Ok(run)
        }
    }
}

/// A team scenario under a formation's symbolic supervisor: stepped and
/// ranked by membership tests on its decision diagrams
/// (`formation::symbolic_team`), never made explicit.
fn run_symbolic(
    model: &Model,
    sc: &ScenarioSpec,
    s: &crate::model::SymbolicSupervisor,
    progress: &mut dyn FnMut(f64),
) -> Result<Run, Diagnostic> {
    let f = model
        .formation(&s.formation)
        .ok_or_else(|| Diagnostic::error(format!("no formation `{}`", s.formation)))?;
    let run = crate::formation::simulate_team_with(
        &f.model,
        &f.certs,
        &*s.team,
        &*s.team,
        &team_scenario(sc),
    )
    .map_err(team_error)?;
    progress(run.end_time);
    Ok(run)
}

/// A `.sct` team scenario as the formation simulator takes it: for its
/// whole duration, under the move rule alone (no script).
pub fn team_scenario(sc: &ScenarioSpec) -> crate::formation::TeamScenario {
    crate::formation::TeamScenario {
        name: sc.name.clone(),
        supervisor: sc.supervisor.clone(),
        starts: sc.starts.clone(),
        duration: sc.duration,
        script: Vec::new(),
        until_formation: false,
    }
}

/// A team run the simulator refuses (starts, times, safety, admission),
/// under either kind of supervisor.
fn team_error(e: crate::formation::TeamSimError) -> Diagnostic {
    Diagnostic::error(e.to_string())
        .with_hint("each start is in its follower's own frame, inside its horizon")
}

/// Each follower's design, in follower order.
pub fn designs<'m>(model: &'m Model, sc: &ScenarioSpec) -> Vec<&'m HybridDesign> {
    match &sc.formation {
        None => model.certified.iter().map(|c| &c.design).collect(),
        Some(f) => model
            .formation(f)
            .map(|f| {
                f.model
                    .formation
                    .followers
                    .iter()
                    .map(|x| &x.design)
                    .collect()
            })
            .unwrap_or_default(),
    }
}

/// Adds `STEM.svg` and, with fonts, `STEM.png`.
pub fn add_svg(
    files: &mut Files,
    stem: &str,
    svg: String,
    png: Option<&Fonts>,
) -> Result<(), Diagnostic> {
    if let Some(fonts) = png {
        let bytes = crate::emit::png::svg_to_png(&svg, fonts)
            .map_err(|e| Diagnostic::error(format!("cannot rasterise `{stem}.svg` to PNG: {e}")))?;
        files.insert(format!("{stem}.png"), bytes);
    }
    files.insert(format!("{stem}.svg"), svg.into_bytes());
    Ok(())
}

/// The plots of a run, as files `PREFIXtrajectory.svg`,
/// `PREFIXvelocity.svg` and `PREFIXdistance.svg` (with PNGs when there are
/// fonts): the trajectory (a single follower on its partition, Figs. 23
/// and 26; a team in the leader's frame), each follower's speed against its
/// bound (Fig. 24) and its distance to its place (Fig. 25).
pub fn run_plots(
    model: &Model,
    sc: &ScenarioSpec,
    run: &Run,
    prefix: &str,
    png: Option<&Fonts>,
) -> Result<Files, Diagnostic> {
    let plot_error = |e: plot::PlotError| {
        Diagnostic::error(format!("cannot plot scenario `{}`: {}", run.name, e.0))
    };
    let ds = designs(model, sc);
    if ds.len() != run.followers.len() {
        return Err(Diagnostic::error(format!(
            "scenario `{}` has no design to plot",
            run.name
        )));
    }
    let trajectory = match sc.formation.as_deref().and_then(|f| model.formation(f)) {
        Some(f) => team_plot::team_svg(&f.model, run, 1000.0),
        None => plot::trajectory_svg(
            ds[0],
            &[run],
            &format!("{} (supervisor {})", run.name, run.supervisor),
        )
        .map_err(plot_error)?,
    };
    let mut files = Files::new();
    let [t, v, d] = outputs::PLOTS;
    add_svg(&mut files, &format!("{prefix}{t}"), trajectory, png)?;
    let velocity = plot::velocity_svg(&ds, run).map_err(plot_error)?;
    add_svg(&mut files, &format!("{prefix}{v}"), velocity, png)?;
    let distance = plot::distance_svg(&ds, run).map_err(plot_error)?;
    add_svg(&mut files, &format!("{prefix}{d}"), distance, png)?;
    Ok(files)
}

/// Every file of a run's folder: `trajectory.csv`, `events.csv`,
/// `summary.json` and the plots.
pub fn run_files(
    model: &Model,
    sc: &ScenarioSpec,
    run: &Run,
    summary: &sim::RunSummary,
    png: Option<&Fonts>,
) -> Result<Files, Diagnostic> {
    let mut files = run_plots(model, sc, run, "", png)?;
    files.insert(
        outputs::TRAJECTORY_CSV.to_string(),
        sim::trajectory_csv(run).into_bytes(),
    );
    files.insert(
        outputs::EVENTS_CSV.to_string(),
        sim::events_csv(run).into_bytes(),
    );
    files.insert(
        outputs::SUMMARY_JSON.to_string(),
        summary.to_json().into_bytes(),
    );
    Ok(files)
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
    simulate_cached(file, request, &super::NoCache, progress)
}

/// [`simulate`], with the supervisors and move rules from `cache` when it
/// holds them for this input, and stored there when it does not
/// (`driver::kit`). The runs and their files are the same either way.
pub fn simulate_cached(
    file: &Arc<SourceFile>,
    request: &SimulateRequest,
    cache: &dyn super::RunCache,
    progress: &mut dyn FnMut(SimProgress<'_>),
) -> Result<SimulateOutput, Vec<Diagnostic>> {
    // Arguments that are wrong whatever the file says fail before the
    // (possibly long) elaboration.
    request.validate().map_err(|d| vec![d])?;
    let mut planned = super::kit::model_and_plan(file, request, cache)?;
    let (model, plan) = (&planned.model, &planned.plan);
    let count = plan.len();
    let mut runs = Vec::new();
    for (k, sc) in plan.iter().enumerate() {
        let run = run_scenario(model, sc, &mut |t| {
            progress(SimProgress {
                run: k,
                runs: count,
                scenario: &sc.name,
                t,
                duration: sc.duration,
            })
        })
        .map_err(|d| vec![d])?;
        let summary = sim::RunSummary::of(&run);
        let files =
            run_files(model, sc, &run, &summary, request.png.as_ref()).map_err(|d| vec![d])?;
        runs.push(SimulatedRun {
            run,
            summary,
            files,
        });
    }
    let system = model.name.clone();
    super::kit::store_after(&mut planned, cache);
    Ok(SimulateOutput {
        system,
        runs,
        cache: planned.cache,
    })
}
