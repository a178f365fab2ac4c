//! Runs a parsed command line: reads the inputs, calls the library, prints
//! its outcome (text or JSON), writes the outputs all or none
//! ([`super::output`]) and maps the result to the exit code — 0 when the
//! command succeeded and the property it checks holds (for `check`/`build`:
//! every check of the specification holds), 1 when the property fails (not
//! controllable, blocking, languages differ, empty supervisor, a failed
//! check or run), 2 for bad input or usage.

use super::args::{Cli, Command, Format, LimitArgs, RendererChoice, TableFormat};
use super::{output, system};
use sctc::commands::Outcome;
use sctc::des::Automaton;
use sctc::diagnostics::{Diagnostic, SourceFile};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

/// `print!` that does not panic when stdout is closed (`sctc … | head`):
/// output that nobody reads is dropped, and the exit code still reports
/// the result.
macro_rules! out {
    ($($t:tt)*) => { write_stdout(&format!($($t)*)) };
}

/// `println!` with the same behaviour as [`out!`].
macro_rules! outln {
    ($($t:tt)*) => { write_stdout(&(format!($($t)*) + "\n")) };
}

fn write_stdout(text: &str) {
    use std::io::Write as _;
    let mut stdout = std::io::stdout().lock();
    let _ = stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush());
}

const EXIT_OK: u8 = 0;
const EXIT_PROPERTY_FAILS: u8 = 1;
const EXIT_BAD_INPUT: u8 = 2;

/// Runs one command line.
pub fn run(cli: Cli) -> ExitCode {
    match cli.command {
        Command::Check {
            file,
            limits,
            format,
            engine,
        } if is_model_file(&file) => model_command(
            &file,
            None,
            sctc::system::Kind::None,
            format,
            limits,
            |s, l| sctc::engine::check_model(s, l, engine.into()),
        ),
        Command::Check {
            file,
            limits,
            format,
            engine,
        } => run_check(&file, limits, engine.into(), format),
        Command::Build {
            file,
            out,
            renderer,
            all_automata,
            limits,
            format,
        } => run_build(
            &file,
            out.as_deref(),
            renderer,
            all_automata,
            limits,
            format,
        ),
        Command::Simulate {
            file,
            scenario,
            start,
            leader,
            duration,
            supervisor,
            name,
            out,
            no_cache,
            limits,
            format,
        } => {
            let request = sctc::driver::SimulateRequest {
                scenario,
                starts: start,
                leader,
                duration,
                supervisor,
                png: Some(sctc::emit::png::Fonts::bundled()),
                name,
                budget: limits.budget(),
                loader: loader(),
            };
            run_simulate(&file, &request, out.as_deref(), no_cache, format)
        }
        Command::Show {
            file,
            automaton,
            limits,
            format,
        } => run_show(&file, automaton.as_deref(), limits, format),
        Command::Supcon {
            plant,
            spec: None,
            out,
            limits,
            engine,
            domain,
            format,
        } => {
            let export = out.is_some();
            let domain = match domain_for(engine.engine, domain) {
                Ok(d) => d,
                Err(d) => return report_errors(&[d], format),
            };
            model_command(
                &plant,
                out.as_deref(),
                sctc::system::Kind::Supervisor,
                format,
                limits,
                |s, l| sctc::engine::supcon_model(s, l, engine.engine.into(), domain, export),
            )
        }
        Command::Supcon {
            plant,
            spec: Some(spec),
            out,
            limits,
            engine,
            domain,
            format,
        } => {
            let export = out.is_some();
            let domain = match domain_for(engine.engine, domain) {
                Ok(d) => d,
                Err(d) => return report_errors(&[d], format),
            };
            gen_command(
                &[&plant, &spec],
                out.as_deref(),
                sctc::system::Kind::Supervisor,
                format,
                limits,
                |a, l| sctc::engine::supcon(&a[0], &a[1], l, engine.engine.into(), domain, export),
            )
        }
        Command::Compose {
            automata,
            out,
            limits,
            format,
        } => {
            let paths: Vec<&Path> = automata.iter().map(PathBuf::as_path).collect();
            gen_command(
                &paths,
                out.as_deref(),
                sctc::system::Kind::Plant,
                format,
                limits,
                sctc::commands::compose,
            )
        }
        Command::Controllable {
            plant,
            spec,
            limits,
            engine,
            format,
        } => gen_command(
            &[&plant, &spec],
            None,
            sctc::system::Kind::None,
            format,
            limits,
            |a, l| sctc::engine::controllable(&a[0], &a[1], l, engine.engine.into()),
        ),
        Command::Nonblocking {
            automaton,
            limits,
            engine,
            format,
        } => gen_command(
            &[&automaton],
            None,
            sctc::system::Kind::None,
            format,
            limits,
            |a, l| sctc::engine::nonblocking(&a[0], l, engine.engine.into()),
        ),
        Command::Langeq {
            a,
            b: None,
            limits,
            engine,
            format,
        } => model_command(
            &a,
            None,
            sctc::system::Kind::None,
            format,
            limits,
            |s, l| sctc::engine::langeq_model(s, l, engine.engine.into()),
        ),
        Command::Langeq {
            a,
            b: Some(b),
            limits,
            engine,
            format,
        } => gen_command(
            &[&a, &b],
            None,
            sctc::system::Kind::None,
            format,
            limits,
            |g, l| sctc::engine::langeq(&g[0], &g[1], l, engine.engine.into()),
        ),
        Command::Info {
            automaton,
            limits,
            format,
        } => gen_command(
            &[&automaton],
            None,
            sctc::system::Kind::None,
            format,
            limits,
            |a, _| Ok::<_, sctc::des::DesError>(sctc::commands::info(&a[0])),
        ),
        Command::Convert {
            input,
            out,
            limits,
            format,
        } => run_convert(&input, &out, limits, format),
        Command::Trim {
            automaton,
            out,
            limits,
            format,
        } => gen_command(
            &[&automaton],
            out.as_deref(),
            sctc::system::Kind::None,
            format,
            limits,
            |a, _| Ok::<_, sctc::des::DesError>(sctc::commands::trim(&a[0])),
        ),
        Command::Minimize {
            automaton,
            out,
            limits,
            format,
        } => gen_command(
            &[&automaton],
            out.as_deref(),
            sctc::system::Kind::None,
            format,
            limits,
            |a, l| sctc::commands::minimize(&a[0], l),
        ),
        Command::Determinize {
            automaton,
            out,
            limits,
            format,
        } => gen_command(
            &[&automaton],
            out.as_deref(),
            sctc::system::Kind::None,
            format,
            limits,
            |a, l| sctc::commands::determinize(&a[0], l),
        ),
        Command::Project {
            automaton,
            onto,
            out,
            limits,
            format,
        } => {
            let keep: Vec<String> = onto
                .iter()
                .map(|e| e.trim().to_string())
                .filter(|e| !e.is_empty())
                .collect();
            model_command(
                &automaton,
                out.as_deref(),
                sctc::system::Kind::None,
                format,
                limits,
                |s, l| {
                    let a = s.automaton(l)?;
                    let keep: Vec<&str> = keep.iter().map(String::as_str).collect();
                    Ok(sctc::commands::project(&a, &keep, l)??)
                },
            )
        }
        Command::Nonconflicting {
            automata,
            limits,
            engine,
            format,
        } if automata.len() == 1 => model_command(
            &automata[0],
            None,
            sctc::system::Kind::None,
            format,
            limits,
            |s, l| {
                let comps: Vec<Automaton> = (0..s.components.len())
                    .map(|c| {
                        s.compose(&[c], &s.components[c].automaton.name, l)
                            .map(|j| j.automaton)
                    })
                    .collect::<Result<_, _>>()?;
                if comps.len() < 2 {
                    return Err(Diagnostic::error(format!(
                        "`{}` holds {} automaton; nonconflicting is about two or more",
                        s.name,
                        comps.len()
                    ))
                    .into());
                }
                sctc::engine::nonconflicting(&comps, l, engine.engine.into())
                    .map_err(sctc::engine::system_error)
            },
        ),
        Command::Nonconflicting {
            automata,
            limits,
            engine,
            format,
        } => {
            let paths: Vec<&Path> = automata.iter().map(PathBuf::as_path).collect();
            gen_command(
                &paths,
                None,
                sctc::system::Kind::None,
                format,
                limits,
                |a, l| sctc::engine::nonconflicting(a, l, engine.engine.into()),
            )
        }
        Command::Completions { shell } => {
            use clap::CommandFactory as _;
            let mut script = Vec::new();
            clap_complete::generate(shell, &mut Cli::command(), "sctc", &mut script);
            out!("{}", String::from_utf8_lossy(&script));
            ExitCode::from(EXIT_OK)
        }
    }
}

/// Shows diagnostics on stderr (text) or stdout (JSON) and returns exit code 2.
/// `supcon --domain`: a choice of the symbolic engine, refused with
/// `--engine explicit` (whose supervisor is always computed on the
/// reachable states) rather than ignored.
fn domain_for(
    engine: super::args::EngineChoice,
    domain: super::args::DomainChoice,
) -> Result<sctc::engine::Domain, Diagnostic> {
    if engine == super::args::EngineChoice::Explicit && domain == super::args::DomainChoice::Full {
        return Err(Diagnostic::error(
            "`--domain full` is the symbolic engine's: the explicit engine works on the product's reachable states",
        )
        .with_hint("use `--engine symbolic` (or `auto`) with `--domain full`, or leave `--domain` out"));
    }
    Ok(domain.into())
}

fn report_errors(diags: &[Diagnostic], format: Format) -> ExitCode {
    match format {
        Format::Text => {
            let color = use_color();
            for d in diags {
                eprint!("{}", d.render_with(color));
            }
        }
        Format::Json => {
            let json: Vec<_> = diags.iter().map(|d| d.to_json()).collect();
            let body = serde_json::json!({ "diagnostics": json });
            outln!(
                "{}",
                serde_json::to_string_pretty(&body).unwrap_or_default()
            );
        }
    }
    ExitCode::from(EXIT_BAD_INPUT)
}

/// Colour diagnostics only on a terminal, and never when `NO_COLOR` is set
/// to anything but the empty string (https://no-color.org).
fn use_color() -> bool {
    use std::io::IsTerminal;
    std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty())
}

/// Reads a model file (`.gen`, `.cif`, `.wmod`) as one automaton: its
/// only automaton, or the composition of its automata.
fn read_gen(path: &Path, max_states: usize) -> Result<(Automaton, Arc<SourceFile>), Diagnostic> {
    let (system, file) = super::models::read_model(path, max_states, read_file)?;
    let a = system
        .into_automaton(&sctc::des::Limits::new(max_states))
        .map_err(super::models::diagnostic)?;
    Ok((a, file))
}

/// Reads the .gen inputs (concurrently: each file on its own thread),
/// runs `op` within the state limit, prints its outcome, writes the
/// automaton it made to `out` (all or nothing) and picks the exit code.
fn gen_command<E: Into<sctc::engine::EngineError>>(
    inputs: &[&Path],
    out: Option<&Path>,
    kind: sctc::system::Kind,
    format: Format,
    limits: LimitArgs,
    op: impl FnOnce(&[Automaton], &sctc::des::Limits) -> Result<Outcome, E>,
) -> ExitCode {
    // An `-o` sctc cannot write is refused before the work, not after it.
    if let Some(path) = out
        && let Err(d) = sctc::system::Format::require(&path.display().to_string())
    {
        return report_errors(&[d], format);
    }
    let read: Vec<Result<(Automaton, Arc<SourceFile>), Diagnostic>> = std::thread::scope(|s| {
        let handles: Vec<_> = inputs
            .iter()
            .map(|p| s.spawn(|| read_gen(p, limits.max_states)))
            .collect();
        handles
            .into_iter()
            .zip(inputs)
            .map(|(h, p)| {
                h.join().unwrap_or_else(|_| {
                    Err(Diagnostic::error(format!(
                        "internal error while reading `{}`",
                        p.display()
                    )))
                })
            })
            .collect()
    });
    let mut automata = Vec::new();
    let mut files = Vec::new();
    for r in read {
        match r {
            Ok((a, f)) => {
                automata.push(a);
                files.push(f);
            }
            Err(d) => return report_errors(&[d], format),
        }
    }
    // Only the specification's text is kept (an error about one of its
    // events points into it); a plant's text can be gigabytes.
    let spec_file = if files.len() == 2 { files.pop() } else { None };
    drop(files);
    let bar = state_counter(format);
    let tick = |n: usize| bar.set_position(n as u64);
    let lim = sctc::des::Limits {
        max_states: limits.max_states,
        max_bytes: super::memory::budget(),
        progress: Some(&tick),
    };
    let result = op(&automata, &lim);
    bar.finish_and_clear();
    let outcome = match result {
        Ok(o) => o,
        Err(e) => {
            // In the two-file commands the second file is the specification.
            let e = e.into();
            return report_errors(&[sctc::engine::diagnostic(e, spec_file.as_ref())], format);
        }
    };
    if let (Some(path), Some(a)) = (out, &outcome.automaton)
        && let Err(d) = super::models::write_automaton(path, a, kind)
    {
        return report_errors(&[d], format);
    }
    match format {
        Format::Text => out!("{}", outcome.text),
        Format::Json => outln!(
            "{}",
            serde_json::to_string_pretty(&outcome.json).unwrap_or_default()
        ),
    }
    exit_code(outcome.holds)
}

/// Writes the files of simulation runs, all or nothing, and returns each
/// run's folder: by default `out/<system>/sim/<run>/`; with `-o DIR`, DIR
/// itself for one run, or one sub-folder per run inside it.
fn write_runs(
    system: &str,
    runs: &[(String, &output::Files)],
    out: Option<&Path>,
) -> Result<Vec<PathBuf>, Diagnostic> {
    let mut units: Vec<(PathBuf, output::Files)> = Vec::new();
    let mut dirs: Vec<PathBuf> = Vec::new();
    match out {
        Some(dir) if runs.len() == 1 => {
            units.push((dir.to_path_buf(), runs[0].1.clone()));
            dirs.push(dir.to_path_buf());
        }
        Some(dir) => {
            let mut files = output::Files::new();
            for (name, run_files) in runs {
                for (f, bytes) in run_files.iter() {
                    files.insert(format!("{name}/{f}"), bytes.clone());
                }
                dirs.push(dir.join(name));
            }
            units.push((dir.to_path_buf(), files));
        }
        None => {
            for (name, run_files) in runs {
                let dir = Path::new("out").join(system).join("sim").join(name);
                units.push((dir.clone(), (*run_files).clone()));
                dirs.push(dir);
            }
        }
    }
    let refs: Vec<(&Path, &output::Files)> = units.iter().map(|(d, f)| (d.as_path(), f)).collect();
    output::write_folders(&refs).map_err(|e| output_error(&e))?;
    Ok(dirs)
}

/// The diagnostic of a failed write, saying truthfully whether the
/// outputs are as they were.
pub(super) fn output_error(e: &output::OutputError) -> Diagnostic {
    let d = Diagnostic::error(e.to_string());
    if e.nothing_written() {
        d.with_hint("nothing was written; every output is as it was")
    } else {
        d.with_hint(format!(
            "the output under `{}` may be incomplete; run the command again",
            e.path().display()
        ))
    }
}

// ------------------------------------------------- .sct specifications

/// Reads an input file, named as the user wrote its path. Text that is
/// not UTF-8 is an error at the first bad byte (file:line:col).
fn read_file(path: &Path) -> Result<Arc<SourceFile>, Diagnostic> {
    let bytes = std::fs::read(path)
        .map_err(|e| Diagnostic::error(format!("cannot read `{}`: {e}", path.display())))?;
    let name = path.display().to_string();
    match String::from_utf8(bytes) {
        Ok(text) => Ok(SourceFile::new(name, text)),
        Err(e) => {
            let at = e.utf8_error().valid_up_to();
            let bad = e.as_bytes()[at];
            // The lossy text keeps every byte before `at` where it was, so
            // the span points at the bad byte.
            let file = SourceFile::new(name, String::from_utf8_lossy(e.as_bytes()).into_owned());
            Err(Diagnostic::error("the file is not UTF-8 text")
                .at(sctc::diagnostics::Span::new(&file, at, at + 1))
                .with_label(format!("byte 0x{bad:02x} is not UTF-8"))
                .with_hint("save the file as UTF-8 (names in .gen files are ASCII)"))
        }
    }
}

/// What `import` in a `.sct` file reads: the file at the path the library
/// resolved (relative to the importing file), as [`read_file`] reads it.
fn loader() -> sctc::driver::Loader {
    sctc::driver::Loader::new(|path| read_file(Path::new(path)))
}

fn read_source(path: &Path) -> Result<Arc<SourceFile>, Vec<Diagnostic>> {
    read_file(path).map_err(|d| vec![d])
}

/// Exit 0 when the property holds, 1 when it fails.
fn exit_code(holds: bool) -> ExitCode {
    ExitCode::from(if holds { EXIT_OK } else { EXIT_PROPERTY_FAILS })
}

fn verdict(report: &sctc::driver::CheckReport) -> ExitCode {
    exit_code(report.all_passed())
}

fn run_check(
    path: &Path,
    limits: LimitArgs,
    engine: sctc::engine::Engine,
    format: Format,
) -> ExitCode {
    let budget = limits.budget();
    let report = match read_source(path)
        .and_then(|f| sctc::driver::check_on(&f, &budget, &loader(), engine))
    {
        Ok(r) => r,
        Err(d) => return report_errors(&d, format),
    };
    match format {
        Format::Text => out!("{}", report.to_text()),
        Format::Json => out!("{}", report.to_json()),
    }
    verdict(&report)
}

fn run_build(
    path: &Path,
    out: Option<&Path>,
    renderer: RendererChoice,
    all_automata: bool,
    limits: LimitArgs,
    format: Format,
) -> ExitCode {
    use sctc::emit::svg::Renderer;
    let renderer = match renderer {
        RendererChoice::Builtin => Renderer::Builtin,
        RendererChoice::Graphviz if !system::available() => {
            let d = Diagnostic::error("`--renderer graphviz` needs Graphviz's `dot` on the PATH")
                .with_hint("install Graphviz, or use `--renderer builtin`");
            return report_errors(&[d], format);
        }
        RendererChoice::Graphviz => system::renderer(),
        RendererChoice::Auto if system::available() => system::renderer(),
        RendererChoice::Auto => Renderer::Builtin,
    };
    let options = sctc::driver::BuildOptions {
        svg: true,
        renderer,
        png: Some(sctc::emit::png::Fonts::bundled()),
        budget: limits.budget(),
        file_limit: if all_automata {
            usize::MAX
        } else {
            sctc::driver::outputs::FILE_LIMIT
        },
        loader: loader(),
    };
    let built = match read_source(path).and_then(|f| sctc::driver::build(&f, &options)) {
        Ok(b) => b,
        Err(d) => return report_errors(&d, format),
    };
    let dir = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| Path::new("out").join(&built.report.system));
    if let Err(e) = output::write_folders(&[(&dir, &built.files)]) {
        return report_errors(&[output_error(&e)], format);
    }
    match format {
        Format::Text => {
            out!("{}", built.report.to_text());
            outln!("wrote {} files to {}", built.files.len(), dir.display());
        }
        Format::Json => out!("{}", built.report.to_json()),
    }
    verdict(&built.report)
}

fn run_show(path: &Path, name: Option<&str>, limits: LimitArgs, format: TableFormat) -> ExitCode {
    let max_states = limits.max_states;
    let errors_as = if format == TableFormat::Json {
        Format::Json
    } else {
        Format::Text
    };
    let is_gen = path.extension().is_some_and(|e| e == "gen");
    let is_model = path.extension().is_some_and(|e| e == "cif" || e == "wmod");
    let automaton = if is_model {
        // A model file: the automaton named, or the file's automaton (its
        // only one, or the composition of all).
        let system = match super::models::read_model(path, max_states, read_file) {
            Ok((s, _)) => s,
            Err(d) => return report_errors(&[d], errors_as),
        };
        let budget = limits.budget().limits();
        let picked = match name {
            None => system.automaton(&budget),
            Some(n) => match system.components.iter().position(|c| c.automaton.name == n) {
                // As written (with its state names), unless its guards
                // need the composition to be read.
                Some(c) if system.components[c].guards.is_empty() => {
                    Ok(system.components[c].automaton.clone())
                }
                Some(c) => system.compose(&[c], n, &budget).map(|j| j.automaton),
                None => {
                    let names: Vec<&str> = system
                        .components
                        .iter()
                        .map(|c| c.automaton.name.as_str())
                        .collect();
                    let d = Diagnostic::error(format!("no automaton `{n}`"))
                        .with_hint(format!("automata: {}", names.join(", ")));
                    return report_errors(&[d], errors_as);
                }
            },
        };
        match picked {
            Ok(a) => a,
            Err(e) => return report_errors(&[super::models::diagnostic(e)], errors_as),
        }
    } else if is_gen {
        if let Some(n) = name {
            let d = Diagnostic::error(format!("a .gen file holds one automaton; drop `{n}`"));
            return report_errors(&[d], errors_as);
        }
        match read_gen(path, max_states) {
            Ok((a, _)) => a,
            Err(d) => return report_errors(&[d], errors_as),
        }
    } else {
        let budget = limits.budget();
        let model = match read_source(path)
            .and_then(|f| sctc::driver::elaborate_with(&f, &budget, &loader()))
        {
            Ok(m) => m,
            Err(d) => return report_errors(&d, errors_as),
        };
        let names: Vec<&str> = model.automata.iter().map(|a| a.name.as_str()).collect();
        let Some(n) = name else {
            let d = Diagnostic::error("which automaton? `sctc show FILE.sct AUTOMATON`")
                .with_hint(format!("automata: {}", names.join(", ")));
            return report_errors(&[d], errors_as);
        };
        match model.automaton(n) {
            Some(m) => m.automaton.clone(),
            None => {
                let d = Diagnostic::error(format!("no automaton `{n}`"))
                    .with_hint(format!("automata: {}", names.join(", ")));
                return report_errors(&[d], errors_as);
            }
        }
    };
    let table = sctc::emit::table::TransitionTable::of(&automaton);
    match format {
        TableFormat::Text => out!("{}", table.to_text()),
        TableFormat::Csv => out!("{}", table.to_csv()),
        TableFormat::Json => outln!(
            "{}",
            serde_json::to_string_pretty(&table).unwrap_or_default()
        ),
    }
    ExitCode::from(EXIT_OK)
}

/// The progress bar of `simulate`: one bar over all runs, drawn on stderr
/// only when stderr is a terminal and the output is text (so it never
/// mixes with JSON on a pipe, nor appears in tests or logs).
fn progress_bar(format: Format) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if format != Format::Text || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(0);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{msg:>16} [{bar:40}] {percent:>3}% {elapsed}")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}

/// The progress display of a product being built: a counter of states on
/// stderr, only when stderr is a terminal and the output is text.
fn state_counter(format: Format) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if format != Format::Text || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new_spinner();
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{spinner} building: {human_pos} states {elapsed}")
    {
        bar.set_style(style);
    }
    bar
}

fn run_simulate(
    path: &Path,
    request: &sctc::driver::SimulateRequest,
    out: Option<&Path>,
    no_cache: bool,
    format: Format,
) -> ExitCode {
    let cache = super::cache::DirCache::open(no_cache);
    if let Err(super::cache::NoCache::Refused(why)) = &cache {
        eprintln!("note: running without the run cache: {why}");
    }
    // Each run is 1000 steps of the bar, whatever its duration.
    const STEPS: u64 = 1000;
    let bar = progress_bar(format);
    let mut current = None;
    let mut progress = |p: sctc::driver::SimProgress<'_>| {
        if current != Some(p.run) {
            current = Some(p.run);
            bar.set_length(p.runs as u64 * STEPS);
            bar.set_message(format!("{} {}/{}", p.scenario, p.run + 1, p.runs));
        }
        let done = (p.t / p.duration).clamp(0.0, 1.0);
        bar.set_position(p.run as u64 * STEPS + (done * STEPS as f64) as u64);
    };
    let result = read_source(path).and_then(|f| match &cache {
        Ok(c) => sctc::driver::simulate::simulate_cached(&f, request, c, &mut progress),
        Err(_) => sctc::driver::simulate(&f, request, &mut progress),
    });
    bar.finish_and_clear();
    let sims = match result {
        Ok(s) => s,
        Err(d) => return report_errors(&d, format),
    };
    if let (Ok(c), sctc::driver::CacheUse::Hit) = (&cache, sims.cache) {
        eprintln!(
            "note: the supervisors and move rules are from the run cache in {} (`--no-cache` computes them again)",
            c.dir().display()
        );
    }
    let runs: Vec<(String, &output::Files)> = sims
        .runs
        .iter()
        .map(|r| (r.name().to_string(), &r.files))
        .collect();
    let dirs = match write_runs(&sims.system, &runs, out) {
        Ok(dirs) => dirs,
        Err(d) => return report_errors(&[d], format),
    };
    let summaries: Vec<sctc::emit::sim::RunSummary> =
        sims.runs.iter().map(|r| r.summary.clone()).collect();
    match format {
        Format::Text => {
            out!("{}", sctc::emit::sim::runs_table(&summaries));
            // Where each follower started, as a start is written in a file
            // (`17 @ 15deg`), so a mistyped `--start` shows at once.
            for r in &summaries {
                for f in &r.followers {
                    let [x, y] = f.start;
                    let deg = y.atan2(x).to_degrees().rem_euclid(360.0);
                    let who = if r.followers.len() > 1 {
                        format!("{} {}", r.scenario, f.follower)
                    } else {
                        r.scenario.clone()
                    };
                    outln!(
                        "{who} starts at {:.3} @ {:.2}deg = ({:.3}, {:.3}) in {}",
                        x.hypot(y),
                        deg,
                        x,
                        y,
                        f.start_region
                    );
                }
            }
            for (run, dir) in sims.runs.iter().zip(&dirs) {
                outln!(
                    "wrote {} files for {} to {}",
                    run.files.len(),
                    run.name(),
                    dir.display()
                );
            }
        }
        Format::Json => {
            // Structs rather than `json!`, so the fields keep the order of
            // summary.json.
            #[derive(serde::Serialize)]
            struct Run<'a> {
                dir: String,
                summary: &'a sctc::emit::sim::RunSummary,
            }
            #[derive(serde::Serialize)]
            struct Body<'a> {
                system: &'a str,
                clean: bool,
                runs: Vec<Run<'a>>,
            }
            let body = Body {
                system: &sims.system,
                clean: sims.all_clean(),
                runs: summaries
                    .iter()
                    .zip(&dirs)
                    .map(|(summary, d)| Run {
                        dir: d.display().to_string(),
                        summary,
                    })
                    .collect(),
            };
            outln!(
                "{}",
                serde_json::to_string_pretty(&body).unwrap_or_default()
            );
        }
    }
    exit_code(sims.all_clean())
}

// ------------------------------------------------------------ model files

/// True when `path` names a model file (.cif, .wmod, .gen) rather than a
/// `.sct` specification.
fn is_model_file(path: &Path) -> bool {
    sctc::system::Format::of(&path.display().to_string()).is_some()
}

/// Reads one model file, runs `op` on its system within the state limit,
/// prints the outcome, writes the automaton it made to `out` as `kind`
/// (in the format of `out`'s extension) and picks the exit code.
fn model_command(
    input: &Path,
    out: Option<&Path>,
    kind: sctc::system::Kind,
    format: Format,
    limits: LimitArgs,
    op: impl FnOnce(
        &sctc::system::System,
        &sctc::des::Limits,
    ) -> Result<Outcome, sctc::system::SystemError>,
) -> ExitCode {
    // An `-o` sctc cannot write is refused before the work, not after it.
    if let Some(path) = out
        && let Err(d) = sctc::system::Format::require(&path.display().to_string())
    {
        return report_errors(&[d], format);
    }
    let (system, _) = match super::models::read_model(input, limits.max_states, read_file) {
        Ok(s) => s,
        Err(d) => return report_errors(&[d], format),
    };
    if format == Format::Text {
        let color = use_color();
        for w in &system.warnings {
            eprint!("{}", w.render_with(color));
        }
    }
    let bar = state_counter(format);
    let tick = |n: usize| bar.set_position(n as u64);
    let lim = sctc::des::Limits {
        max_states: limits.max_states,
        max_bytes: super::memory::budget(),
        progress: Some(&tick),
    };
    let result = op(&system, &lim);
    bar.finish_and_clear();
    let outcome = match result {
        Ok(o) => o,
        Err(e) => return report_errors(&[super::models::diagnostic(e)], format),
    };
    if let (Some(path), Some(a)) = (out, &outcome.automaton)
        && let Err(d) = super::models::write_automaton(path, a, kind)
    {
        return report_errors(&[d], format);
    }
    match format {
        Format::Text => out!("{}", outcome.text),
        Format::Json => outln!(
            "{}",
            serde_json::to_string_pretty(&outcome.json).unwrap_or_default()
        ),
    }
    exit_code(outcome.holds)
}

/// `sctc convert A -o B`.
fn run_convert(input: &Path, out: &Path, limits: LimitArgs, format: Format) -> ExitCode {
    let (system, _) = match super::models::read_model(input, limits.max_states, read_file) {
        Ok(s) => s,
        Err(d) => return report_errors(&[d], format),
    };
    let lim = limits.budget().limits();
    if let Err(d) = super::models::write_system(out, &system, &lim) {
        return report_errors(&[d], format);
    }
    match format {
        Format::Text => outln!(
            "wrote {} ({} automat{}) to {}",
            system.name,
            system.components.len(),
            if system.components.len() == 1 {
                "on"
            } else {
                "a"
            },
            out.display()
        ),
        Format::Json => outln!(
            "{}",
            serde_json::json!({ "model": system.name, "automata": system.components.len(), "out": out.display().to_string() })
        ),
    }
    ExitCode::from(EXIT_OK)
}
