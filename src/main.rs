//! The `sctc` command line: parses arguments, calls the library, maps errors to exit codes.
//!
//! Exit codes: 0 when the command succeeded and the property it checks
//! holds (for `check`/`build`: every check of the specification holds), 1
//! when the property fails (not controllable, blocking, languages differ,
//! empty supervisor, a failed check), 2 for bad input or usage.

mod cli;

use cli::{output, system};

use clap::{Parser, Subcommand, ValueEnum};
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

#[derive(Parser)]
#[command(
    name = "sctc",
    version,
    about = "Supervisory-control synthesis for hybrid formation control"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Format {
    Text,
    Json,
}

/// Output formats of `show`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum TableFormat {
    Text,
    Json,
    Csv,
}

/// Who draws the automata of `build`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum RendererChoice {
    /// Graphviz when `dot` is installed, else sctc's own.
    Auto,
    /// sctc's own layered layout (pure Rust).
    Builtin,
    /// Graphviz `dot` (an error when it is not installed).
    Graphviz,
}

/// `--max-states`, on every `.gen` command and on check, build, show and
/// simulate: it bounds the files read and every product, determinisation,
/// synthesis and joint plant built.
#[derive(clap::Args, Clone, Copy)]
struct LimitArgs {
    /// Stop with exit code 2 when a file declares, or a product, determinisation, synthesis or joint plant would reach, more than N states.
    #[arg(long, value_name = "N", default_value_t = sctc::des::DEFAULT_MAX_STATES, value_parser = parse_max_states, allow_hyphen_values = true)]
    max_states: usize,
}

impl LimitArgs {
    /// The limits of a command: `--max-states` and the memory available.
    fn budget(self) -> sctc::des::Budget {
        sctc::des::Budget {
            max_states: self.max_states,
            max_bytes: cli::memory::budget(),
        }
    }
}

/// A `--max-states N`: a whole number of states (a negative one is taken
/// as a value, so that it gets this message rather than clap's "unexpected
/// argument").
fn parse_max_states(s: &str) -> Result<usize, String> {
    s.trim().parse::<usize>().map_err(|_| {
        format!("the state limit is a whole number of states, 0 or more (e.g. `--max-states 1000000`), not `{s}`")
    })
}

#[derive(Subcommand)]
enum Command {
    /// Check a .sct specification: elaborate it and run its checks.
    ///
    /// Writes nothing and runs no simulation (`build` also runs the scenarios).
    #[command(after_help = EXIT_CODES_SCT)]
    Check {
        /// The specification file.
        file: PathBuf,
        #[command(flatten)]
        limits: LimitArgs,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Build a .sct specification: DOT, SVG, PNG and .gen for every automaton, plots of every scenario, report.json.
    ///
    /// Runs the same checks as `check`, and also every `simulate` scenario
    /// (a run with a problem is a failed check).
    #[command(after_help = EXIT_CODES_SCT)]
    Build {
        /// The specification file.
        file: PathBuf,
        /// Output folder (default `out/<system name>/`).
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
        /// Who draws the automata's SVGs.
        #[arg(long, value_enum, default_value_t = RendererChoice::Auto)]
        renderer: RendererChoice,
        #[command(flatten)]
        limits: LimitArgs,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Simulate the hybrid closed loop of a .sct specification: every declared scenario, the one named, or an ad-hoc start.
    ///
    /// Writes trajectory.csv, events.csv, summary.json and the plots
    /// (trajectory.svg, velocity.svg, distance.svg) of each run into
    /// `out/<system>/sim/<scenario>/`, or into DIR (DIR/<scenario>/ when
    /// there are several runs). An ad-hoc run (`--start`) is named `adhoc`
    /// and takes its supervisor and duration from the first declared
    /// scenario unless `--supervisor`/`--duration` are given. Exit 1 when a
    /// run reports a problem.
    Simulate {
        /// The specification file.
        file: PathBuf,
        /// Run only this declared scenario.
        #[arg(long, value_name = "NAME", conflicts_with = "start")]
        scenario: Option<String>,
        /// Run once from this start instead of the declared scenarios: `X,Y` (m) or `D@A` with the angle's unit (`17@15deg`, `17@0.26rad`). For a formation, one `NAME=X,Y` per follower, each in that follower's own frame (`--start A=14,6 --start B=14,-6`).
        #[arg(long, value_name = "X,Y", value_parser = parse_start, allow_hyphen_values = true, action = clap::ArgAction::Append)]
        start: Vec<(Option<String>, [f64; 2])>,
        /// The leader's position for the `--start` run, `X,Y` or `D@A` (default: no leader).
        #[arg(long, value_name = "X,Y", value_parser = parse_point, allow_hyphen_values = true, requires = "start")]
        leader: Option<[f64; 2]>,
        /// Simulated time in seconds (overrides the scenarios' durations).
        #[arg(long, value_name = "T", allow_hyphen_values = true)]
        duration: Option<f64>,
        /// The supervisor automaton to run (overrides the scenarios' supervisors): a supervisor, or a specification shown controllable by a passing check.
        #[arg(long, value_name = "NAME")]
        supervisor: Option<String>,
        /// The name of the `--start` run and of its output folder (default `adhoc`).
        #[arg(long, value_name = "NAME", requires = "start")]
        name: Option<String>,
        /// Output folder (default `out/<system>/sim/<scenario>/` per run).
        #[arg(short = 'o', long = "out", value_name = "DIR")]
        out: Option<PathBuf>,
        #[command(flatten)]
        limits: LimitArgs,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Print an automaton as a transition table: `show FILE.sct AUTOMATON` or `show FILE.gen`.
    ///
    /// Text marks uncontrollable events with `!`; JSON also lists every
    /// state with its initial and marked flags; CSV has one row per
    /// transition (`source,event,controllable,target`).
    Show {
        /// A .sct specification or a libFAUDES .gen file.
        file: PathBuf,
        /// The automaton of the specification to show (not for .gen files).
        automaton: Option<String>,
        #[command(flatten)]
        limits: LimitArgs,
        #[arg(long, value_enum, default_value_t = TableFormat::Text)]
        format: TableFormat,
    },
    /// The supremal controllable and nonblocking sublanguage of PLANT under SPEC (libFAUDES .gen files).
    Supcon {
        /// The plant G (.gen).
        plant: PathBuf,
        /// The specification H (.gen); it may use a subset of the plant's events.
        spec: PathBuf,
        /// Where to write the supervisor (.gen).
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
        #[command(flatten)]
        limits: LimitArgs,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// The parallel composition A ‖ B ‖ … (.gen files).
    Compose {
        /// Two or more automata (.gen) to compose.
        #[arg(required = true, num_args = 2..)]
        automata: Vec<PathBuf>,
        /// Where to write the composition (.gen).
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
        #[command(flatten)]
        limits: LimitArgs,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Is SPEC controllable with respect to PLANT? Exit 1 when not.
    Controllable {
        /// The plant G (.gen).
        plant: PathBuf,
        /// The specification H (.gen).
        spec: PathBuf,
        #[command(flatten)]
        limits: LimitArgs,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Is G nonblocking? Exit 1 when not.
    Nonblocking {
        /// The automaton G (.gen).
        automaton: PathBuf,
        #[command(flatten)]
        limits: LimitArgs,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Do A and B generate and mark the same languages? Exit 1 when not.
    Langeq {
        /// The first automaton A (.gen).
        a: PathBuf,
        /// The second automaton B (.gen).
        b: PathBuf,
        #[command(flatten)]
        limits: LimitArgs,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Print a shell completion script: `sctc completions bash > ~/.local/share/bash-completion/completions/sctc`.
    Completions {
        /// The shell: bash, zsh, fish, elvish or powershell.
        shell: clap_complete::Shell,
    },
    /// States, transitions, events, initial and marked states of G.
    Info {
        /// The automaton G (.gen).
        automaton: PathBuf,
        #[command(flatten)]
        limits: LimitArgs,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
}

/// The exit codes of `check` and `build`, for their `--help`.
const EXIT_CODES_SCT: &str = "Exit codes: 0 every check holds, 1 a check fails (with a counterexample), 2 the file cannot be read, parsed or elaborated (errors with file:line:column), or an output cannot be written (then nothing is written).";

const EXIT_OK: u8 = 0;
const EXIT_PROPERTY_FAILS: u8 = 1;
const EXIT_BAD_INPUT: u8 = 2;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Check {
            file,
            limits,
            format,
        } => run_check(&file, limits, format),
        Command::Build {
            file,
            out,
            renderer,
            limits,
            format,
        } => run_build(&file, out.as_deref(), renderer, limits, format),
        Command::Simulate {
            file,
            scenario,
            start,
            leader,
            duration,
            supervisor,
            name,
            out,
            limits,
            format,
        } => {
            // Read once: the file says whether it flies a formation, and
            // its errors are reported where the run would read it.
            let source = read_source(&file);
            let formation = source.as_ref().is_ok_and(sctc::driver::declares_formation);
            if start.iter().any(|(n, _)| n.is_some()) || formation {
                let request = sctc::driver::TeamRequest {
                    scenario,
                    starts: match team_starts(start) {
                        Ok(s) => s,
                        Err(d) => return report_errors(&[d], format),
                    },
                    leader,
                    duration,
                    supervisor,
                    name,
                    png: system::fonts(),
                    budget: limits.budget(),
                };
                return run_simulate_team(source, &request, out.as_deref(), format);
            }
            if start.len() > 1 {
                let d = Diagnostic::error("`--start` is given several times")
                    .with_hint("one follower has one start; a formation's starts are named: `--start A=X,Y --start B=X,Y`");
                return report_errors(&[d], format);
            }
            let start = start.first().map(|(_, p)| *p);
            let request = sctc::driver::SimulateRequest {
                scenario,
                start,
                leader,
                duration,
                supervisor,
                png: system::fonts(),
                name,
                budget: limits.budget(),
            };
            run_simulate(source, &request, out.as_deref(), format)
        }
        Command::Show {
            file,
            automaton,
            limits,
            format,
        } => run_show(&file, automaton.as_deref(), limits, format),
        Command::Supcon {
            plant,
            spec,
            out,
            limits,
            format,
        } => gen_command(&[&plant, &spec], out.as_deref(), format, limits, |a, l| {
            sctc::commands::supcon(&a[0], &a[1], l)
        }),
        Command::Compose {
            automata,
            out,
            limits,
            format,
        } => {
            let paths: Vec<&Path> = automata.iter().map(PathBuf::as_path).collect();
            gen_command(&paths, out.as_deref(), format, limits, |a, l| {
                sctc::commands::compose(a, l)
            })
        }
        Command::Controllable {
            plant,
            spec,
            limits,
            format,
        } => gen_command(&[&plant, &spec], None, format, limits, |a, l| {
            sctc::commands::controllable(&a[0], &a[1], l)
        }),
        Command::Nonblocking {
            automaton,
            limits,
            format,
        } => gen_command(&[&automaton], None, format, limits, |a, l| {
            sctc::commands::nonblocking(&a[0], l)
        }),
        Command::Langeq {
            a,
            b,
            limits,
            format,
        } => gen_command(&[&a, &b], None, format, limits, |g, l| {
            sctc::commands::langeq(&g[0], &g[1], l)
        }),
        Command::Info {
            automaton,
            limits,
            format,
        } => gen_command(&[&automaton], None, format, limits, |a, _| {
            Ok(sctc::commands::info(&a[0]))
        }),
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

fn read_gen(path: &Path, max_states: usize) -> Result<(Automaton, Arc<SourceFile>), Diagnostic> {
    let options = sctc::faudes::ReadOptions {
        max_states,
        ..sctc::faudes::ReadOptions::default()
    };
    let file = read_file(path)?;
    sctc::faudes::parse_gen_with(&file, &options).map(|a| (a, file))
}

/// Reads the .gen inputs (concurrently: each file on its own thread),
/// runs `op` within the state limit, prints its outcome, writes the
/// automaton it made to `out` (all or nothing) and picks the exit code.
fn gen_command(
    inputs: &[&Path],
    out: Option<&Path>,
    format: Format,
    limits: LimitArgs,
    op: impl FnOnce(&[Automaton], &sctc::des::Limits) -> Result<Outcome, sctc::des::DesError>,
) -> ExitCode {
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
        max_bytes: cli::memory::budget(),
        progress: Some(&tick),
    };
    let result = op(&automata, &lim);
    bar.finish_and_clear();
    let outcome = match result {
        Ok(o) => o,
        Err(e) => {
            // In the two-file commands the second file is the specification.
            return report_errors(&[sctc::commands::diagnostic(e, spec_file.as_ref())], format);
        }
    };
    // The text goes to the file as it is made: a product's text can be
    // larger than the product.
    if let (Some(path), Some(a)) = (out, &outcome.automaton)
        && let Err(e) = output::write_file_with(path, |w| sctc::faudes::write_gen_to(a, w))
    {
        return report_errors(&[output_error(&e)], format);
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
fn output_error(e: &output::OutputError) -> Diagnostic {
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

fn run_check(path: &Path, limits: LimitArgs, format: Format) -> ExitCode {
    let budget = limits.budget();
    let report = match read_source(path).and_then(|f| sctc::driver::check_with(&f, &budget)) {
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
        png: system::fonts(),
        budget: limits.budget(),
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
    let automaton = if is_gen {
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
        let model = match read_source(path).and_then(|f| sctc::driver::elaborate_with(&f, &budget))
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

/// A point of the relative frame: Cartesian `X,Y` in metres, or polar
/// `D@A` (distance in metres, angle in radians, or in degrees with a `deg`
/// suffix), as in a scenario's `start = 17 @ 15deg;`.
fn parse_point(s: &str) -> Result<[f64; 2], String> {
    let num = |v: &str| {
        v.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("`{}` is not a number", v.trim()))
    };
    if let Some((d, a)) = s.split_once('@') {
        let a = a.trim();
        // A bare angle is ambiguous (`17@15` was read as 15 rad): the unit
        // is required, as a start is written `17 @ 15deg` in a file.
        let angle = if let Some(deg) = a.strip_suffix("deg") {
            num(deg)?.to_radians()
        } else if let Some(rad) = a.strip_suffix("rad") {
            num(rad)?
        } else {
            num(a)?;
            return Err(format!(
                "the angle `{a}` needs its unit: `{a}deg` or `{a}rad`"
            ));
        };
        let d = num(d)?;
        if d < 0.0 {
            return Err(format!(
                "the distance `{d}` must not be negative; turn the angle by 180deg instead"
            ));
        }
        return Ok([d * angle.cos(), d * angle.sin()]);
    }
    let parts: Vec<&str> = s.split(',').collect();
    let [x, y] = parts[..] else {
        return Err(format!(
            "expected a point `X,Y` (two numbers separated by a comma) or `D@A` (distance @ angle), got `{s}`"
        ));
    };
    Ok([num(x)?, num(y)?])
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
    source: Result<Arc<SourceFile>, Vec<Diagnostic>>,
    request: &sctc::driver::SimulateRequest,
    out: Option<&Path>,
    format: Format,
) -> ExitCode {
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
    let result = source.and_then(|f| sctc::driver::simulate(&f, request, &mut progress));
    bar.finish_and_clear();
    let sims = match result {
        Ok(s) => s,
        Err(d) => return report_errors(&d, format),
    };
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
            // Where each run started, as a start is written in a file
            // (`17 @ 15deg`), so a mistyped `--start` shows at once.
            for r in &summaries {
                let [x, y] = r.start;
                let deg = y.atan2(x).to_degrees().rem_euclid(360.0);
                outln!(
                    "{} starts at {:.3} @ {:.2}deg = ({:.3}, {:.3}) in {}",
                    r.scenario,
                    x.hypot(y),
                    deg,
                    x,
                    y,
                    r.regions_visited.first().map_or("?", String::as_str)
                );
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

/// A `--start`: `X,Y` or `D@A` (see [`parse_point`]), or `NAME=X,Y` for one
/// follower of a formation (in its own frame).
fn parse_start(s: &str) -> Result<(Option<String>, [f64; 2]), String> {
    match s.split_once('=') {
        Some((name, p)) => {
            let name = name.trim();
            if name.is_empty()
                || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                || name.starts_with(|c: char| c.is_ascii_digit())
            {
                return Err(format!(
                    "`{name}` is not a follower's name (expected `NAME=X,Y`, e.g. `A=14,6`)"
                ));
            }
            Ok((Some(name.to_string()), parse_point(p)?))
        }
        None => Ok((None, parse_point(s)?)),
    }
}

/// Every start of a formation run must name its follower.
fn team_starts(
    starts: Vec<(Option<String>, [f64; 2])>,
) -> Result<Vec<(String, [f64; 2])>, Diagnostic> {
    starts
        .into_iter()
        .map(|(n, p)| {
            n.map(|n| (n, p)).ok_or_else(|| {
                Diagnostic::error("a formation's `--start` names its follower")
                    .with_hint("give one `--start NAME=X,Y` per follower, e.g. `--start A=14,6 --start B=14,-6`")
            })
        })
        .collect()
}

/// True when the file declares a formation (its scenarios are team runs);
/// a file that cannot be read or parsed takes the usual path, which reports why.
fn run_simulate_team(
    source: Result<Arc<SourceFile>, Vec<Diagnostic>>,
    request: &sctc::driver::TeamRequest,
    out: Option<&Path>,
    format: Format,
) -> ExitCode {
    let result = source.and_then(|f| sctc::driver::simulate_formation(&f, request));
    let sims = match result {
        Ok(s) => s,
        Err(d) => return report_errors(&d, format),
    };
    let runs: Vec<(String, &output::Files)> = sims
        .runs
        .iter()
        .map(|r| (r.result.scenario.name.clone(), &r.files))
        .collect();
    let dirs = match write_runs(&sims.system, &runs, out) {
        Ok(dirs) => dirs,
        Err(d) => return report_errors(&[d], format),
    };
    match format {
        Format::Text => {
            for (run, dir) in sims.runs.iter().zip(&dirs) {
                let r = &run.result;
                outln!(
                    "{} under {}: {} ({} events, {})",
                    r.scenario.name,
                    run.supervisor,
                    if r.problems.is_empty() {
                        "no problems"
                    } else {
                        "PROBLEMS"
                    },
                    r.events.len(),
                    r.closest_pair()
                        .map_or("a single follower".to_string(), |p| format!(
                            "closest pair {} and {} at {:.3} m, t = {:.2} s",
                            p.followers[0], p.followers[1], p.distance, p.t
                        ))
                );
                for f in &r.followers {
                    outln!(
                        "  {}: ring 1 at {}, final distance {:.3} m in {}, closest to the leader {:.3} m",
                        f.follower,
                        f.reached_ring1_at
                            .map_or("never".to_string(), |t| format!("{t:.2} s")),
                        f.final_distance,
                        f.final_region,
                        f.min_leader_distance
                    );
                }
                for p in sctc::driver::team_problems(r) {
                    outln!("  problem: {p}");
                }
                outln!(
                    "wrote {} files for {} to {}",
                    run.files.len(),
                    r.scenario.name,
                    dir.display()
                );
            }
        }
        Format::Json => {
            let runs: Vec<serde_json::Value> = sims
                .runs
                .iter()
                .zip(&dirs)
                .map(|(run, d)| {
                    let summary = serde_json::to_value(sctc::emit::team::summary(&run.result))
                        .unwrap_or_default();
                    serde_json::json!({ "dir": d.display().to_string(), "summary": summary })
                })
                .collect();
            let body = serde_json::json!({
                "system": sims.system,
                "clean": sims.all_clean(),
                "runs": runs,
            });
            outln!(
                "{}",
                serde_json::to_string_pretty(&body).unwrap_or_default()
            );
        }
    }
    exit_code(sims.all_clean())
}
