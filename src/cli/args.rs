//! The command line's arguments (clap) and their value parsers. Points are
//! read by the library's own point syntax and rules
//! ([`sctc::model::scenario::point_arg`]), so that `--start 17@15deg` and
//! `start = 17 @ 15deg;` never disagree.

use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "sctc",
    version,
    about = "Supervisory-control synthesis for hybrid formation control"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    Text,
    Json,
}

/// Output formats of `show`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum TableFormat {
    Text,
    Json,
    Csv,
}

/// Who draws the automata of `build`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum RendererChoice {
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
pub struct LimitArgs {
    /// Stop with exit code 2 when a file declares, or a product, determinisation, synthesis or joint plant would reach, more than N states.
    #[arg(long, value_name = "N", default_value_t = sctc::des::DEFAULT_MAX_STATES, value_parser = parse_max_states, allow_hyphen_values = true)]
    pub max_states: usize,
}

impl LimitArgs {
    /// The limits of a command: `--max-states` and the memory available.
    pub fn budget(self) -> sctc::des::Budget {
        sctc::des::Budget {
            max_states: self.max_states,
            max_bytes: super::memory::budget(),
        }
    }
}

/// `--engine`, on every synthesis and check of `.gen` files (`sctc check`
/// of a `.sct` file has its own, with its own help).
#[derive(clap::Args, Clone, Copy)]
pub struct EngineArgs {
    /// Explicit states, decision diagrams, or explicit until its construction passes 10^7 states, then decision diagrams.
    #[arg(long, value_enum, default_value_t = EngineChoice::Auto)]
    pub engine: EngineChoice,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum EngineChoice {
    Explicit,
    Symbolic,
    Auto,
}

impl From<EngineChoice> for sctc::engine::Engine {
    fn from(e: EngineChoice) -> Self {
        match e {
            EngineChoice::Explicit => sctc::engine::Engine::Explicit,
            EngineChoice::Symbolic => sctc::engine::Engine::Symbolic,
            EngineChoice::Auto => sctc::engine::Engine::Auto,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum DomainChoice {
    Reachable,
    Full,
}

impl From<DomainChoice> for sctc::engine::Domain {
    fn from(d: DomainChoice) -> Self {
        match d {
            DomainChoice::Reachable => sctc::engine::Domain::Reachable,
            DomainChoice::Full => sctc::engine::Domain::Full,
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
pub enum Command {
    /// Check a .sct specification (elaborate it, run its checks), or a model file's supervisors.
    ///
    /// Writes nothing and runs no simulation (`build` also runs the scenarios).
    /// For a model file (.cif, .wmod, .gen): is each supervisor automaton
    /// controllable with respect to the composition of the plants, and is
    /// the closed loop nonblocking?
    #[command(after_help = EXIT_CODES_SCT)]
    Check {
        /// The specification file, or a model file.
        file: PathBuf,
        #[command(flatten)]
        limits: LimitArgs,
        /// The engine of every `supcon(G, H)` and of every `controllable`, `nonblocking`, `nonconflicting` and language check of a .sct file that names none (a formation's `supcon(V)` and `modular(V)` keep `auto`); of a model file, the engine its supervisors are checked on.
        #[arg(long, value_enum, default_value_t = EngineChoice::Auto)]
        engine: EngineChoice,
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
        /// Also write the .dot and .gen files of automata past 20 000 states (specs/formation3.sct's joint automata: 100–300 MB each).
        #[arg(long)]
        all_automata: bool,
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
        /// Elaborate the file in full even when the run cache holds its supervisors (and store nothing). The cache is `$SCTC_CACHE_DIR`, else `$XDG_CACHE_HOME/sctc`, else `~/.cache/sctc`; `SCTC_NO_CACHE=1` turns it off too.
        #[arg(long)]
        no_cache: bool,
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
        /// A .sct specification, or a model file (.gen, .cif, .wmod).
        file: PathBuf,
        /// The automaton of the specification or model to show (not for .gen files).
        automaton: Option<String>,
        #[command(flatten)]
        limits: LimitArgs,
        #[arg(long, value_enum, default_value_t = TableFormat::Text)]
        format: TableFormat,
    },
    /// The supremal controllable and nonblocking sublanguage of PLANT under SPEC, or the supervisor of a model file's plants and requirements.
    ///
    /// Files are .gen (libFAUDES), .cif (CIF) or .wmod (Waters/Supremica); a
    /// file with several automata stands for their composition. With one
    /// file, it is a model: every plant is synthesised against every
    /// requirement (requirement automata, state requirements as forbidden
    /// states, state-event requirements as disablements).
    Supcon {
        /// The plant G, or the model file.
        plant: PathBuf,
        /// The specification H; it may use a subset of the plant's events.
        spec: Option<PathBuf>,
        /// Where to write the supervisor (.gen, .cif or .wmod, by the extension).
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
        #[command(flatten)]
        limits: LimitArgs,
        #[command(flatten)]
        engine: EngineArgs,
        /// The symbolic engine's domain: the product's reachable states (computed first), or every valid state, as CIF does (the same supervisor; the predicate then counts unreachable states too).
        #[arg(long, value_enum, default_value_t = DomainChoice::Reachable)]
        domain: DomainChoice,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// The parallel composition A ‖ B ‖ … (.gen, .cif or .wmod files; a model file's automata are composed).
    Compose {
        /// The automata to compose (a file with several stands for all of them).
        #[arg(required = true, num_args = 1..)]
        automata: Vec<PathBuf>,
        /// Where to write the composition (.gen, .cif or .wmod, by the extension).
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
        #[command(flatten)]
        limits: LimitArgs,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Is SPEC controllable with respect to PLANT? Exit 1 when not.
    Controllable {
        /// The plant G (.gen, .cif or .wmod).
        plant: PathBuf,
        /// The specification H (.gen, .cif or .wmod).
        spec: PathBuf,
        #[command(flatten)]
        limits: LimitArgs,
        #[command(flatten)]
        engine: EngineArgs,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Is G nonblocking? Exit 1 when not.
    Nonblocking {
        /// The automaton G (.gen, .cif or .wmod).
        automaton: PathBuf,
        #[command(flatten)]
        limits: LimitArgs,
        #[command(flatten)]
        engine: EngineArgs,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Do A and B generate and mark the same languages? Exit 1 when not.
    Langeq {
        /// The first automaton A (.gen, .cif or .wmod).
        a: PathBuf,
        /// The second automaton B; without it, A is a model file of exactly two automata.
        b: Option<PathBuf>,
        #[command(flatten)]
        limits: LimitArgs,
        #[command(flatten)]
        engine: EngineArgs,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Convert a model between .cif, .wmod and .gen (the formats by the extensions).
    ///
    /// A .gen file holds one automaton, so a model of several is composed;
    /// a plain .wmod cannot hold CIF's guards and predicates.
    Convert {
        /// The model file to read.
        input: PathBuf,
        /// The file to write.
        #[arg(short = 'o', long = "out")]
        out: PathBuf,
        #[command(flatten)]
        limits: LimitArgs,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// The trim part of G: its accessible and coaccessible states.
    Trim {
        /// The automaton G (.gen, .cif or .wmod).
        automaton: PathBuf,
        /// Where to write the result (.gen, .cif or .wmod, by the extension).
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
        #[command(flatten)]
        limits: LimitArgs,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// The minimal deterministic automaton with the same languages L(G) and Lm(G).
    Minimize {
        /// The automaton G (.gen, .cif or .wmod).
        automaton: PathBuf,
        /// Where to write the result (.gen, .cif or .wmod, by the extension).
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
        #[command(flatten)]
        limits: LimitArgs,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// A deterministic automaton with the same languages (subset construction).
    Determinize {
        /// The automaton G (.gen, .cif or .wmod).
        automaton: PathBuf,
        /// Where to write the result (.gen, .cif or .wmod, by the extension).
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
        #[command(flatten)]
        limits: LimitArgs,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// The natural projection of G onto a set of events, as a deterministic automaton.
    Project {
        /// The automaton G (.gen, .cif or .wmod).
        automaton: PathBuf,
        /// The events to keep, separated by commas (`--onto a,b`; `--onto ''` erases every event).
        #[arg(long, value_name = "EVENTS", value_delimiter = ',', num_args = 0..)]
        onto: Vec<String>,
        /// Where to write the result (.gen, .cif or .wmod, by the extension).
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
        #[command(flatten)]
        limits: LimitArgs,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Are the automata nonconflicting (is their composition nonblocking)? Exit 1 when not.
    ///
    /// With one model file, its automata are the set; with several files, each file's automaton.
    Nonconflicting {
        /// The automata (.gen, .cif or .wmod).
        #[arg(required = true, num_args = 1..)]
        automata: Vec<PathBuf>,
        #[command(flatten)]
        limits: LimitArgs,
        #[command(flatten)]
        engine: EngineArgs,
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
        /// The automaton G (.gen, .cif or .wmod).
        automaton: PathBuf,
        #[command(flatten)]
        limits: LimitArgs,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
}

/// The exit codes of `check` and `build`, for their `--help`.
pub const EXIT_CODES_SCT: &str = "Exit codes: 0 every check holds, 1 a check fails (with a counterexample), 2 the file cannot be read, parsed or elaborated (errors with file:line:column), or an output cannot be written (then nothing is written).";

/// A point of the relative frame, `X,Y` (m) or `D@A` with the angle's unit,
/// read as a `.sct` file reads a point (one line: the message and its hint).
pub fn parse_point(s: &str) -> Result<[f64; 2], String> {
    sctc::model::scenario::point_arg(s).map_err(|d| match &d.hint {
        Some(h) => format!("{} ({h})", d.message),
        None => d.message.clone(),
    })
}

/// A `--start`: `X,Y` or `D@A` (see [`parse_point`]), or `NAME=X,Y` for one
/// follower of a formation (in its own frame).
pub fn parse_start(s: &str) -> Result<(Option<String>, [f64; 2]), String> {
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
