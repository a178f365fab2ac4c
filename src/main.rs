//! The `sctc` command line: parses arguments, calls the library, maps errors to exit codes.
//!
//! Exit codes: 0 when the command succeeded and the property it checks
//! holds, 1 when the property fails (not controllable, blocking, languages
//! differ, empty supervisor), 2 for bad input or usage.

use clap::{Parser, Subcommand, ValueEnum};
use sctc::commands::Outcome;
use sctc::des::Automaton;
use sctc::diagnostics::{Diagnostic, SourceFile};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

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

#[derive(Subcommand)]
enum Command {
    /// The supremal controllable and nonblocking sublanguage of PLANT under SPEC (libFAUDES .gen files).
    Supcon {
        plant: PathBuf,
        spec: PathBuf,
        /// Where to write the supervisor (.gen).
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// The parallel composition A ‖ B ‖ … (.gen files).
    Compose {
        #[arg(required = true, num_args = 2..)]
        automata: Vec<PathBuf>,
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Is SPEC controllable with respect to PLANT? Exit 1 when not.
    Controllable {
        plant: PathBuf,
        spec: PathBuf,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Is G nonblocking? Exit 1 when not.
    Nonblocking {
        automaton: PathBuf,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Do A and B generate and mark the same languages? Exit 1 when not.
    Langeq {
        a: PathBuf,
        b: PathBuf,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// States, transitions, events, initial and marked states of G.
    Info {
        automaton: PathBuf,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
}

const EXIT_OK: u8 = 0;
const EXIT_PROPERTY_FAILS: u8 = 1;
const EXIT_BAD_INPUT: u8 = 2;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Supcon {
            plant,
            spec,
            out,
            format,
        } => gen_command(&[&plant, &spec], out.as_deref(), format, |a| {
            sctc::commands::supcon(&a[0], &a[1])
        }),
        Command::Compose {
            automata,
            out,
            format,
        } => {
            let paths: Vec<&Path> = automata.iter().map(PathBuf::as_path).collect();
            gen_command(&paths, out.as_deref(), format, |a| {
                Ok(sctc::commands::compose(a))
            })
        }
        Command::Controllable {
            plant,
            spec,
            format,
        } => gen_command(&[&plant, &spec], None, format, |a| {
            sctc::commands::controllable(&a[0], &a[1])
        }),
        Command::Nonblocking { automaton, format } => {
            gen_command(&[&automaton], None, format, |a| {
                Ok(sctc::commands::nonblocking(&a[0]))
            })
        }
        Command::Langeq { a, b, format } => gen_command(&[&a, &b], None, format, |g| {
            Ok(sctc::commands::langeq(&g[0], &g[1]))
        }),
        Command::Info { automaton, format } => gen_command(&[&automaton], None, format, |a| {
            Ok(sctc::commands::info(&a[0]))
        }),
    }
}

/// Shows diagnostics on stderr (text) or stdout (JSON) and returns exit code 2.
fn report_errors(diags: &[Diagnostic], format: Format) -> ExitCode {
    match format {
        Format::Text => {
            for d in diags {
                eprint!("{}", d.render());
            }
        }
        Format::Json => {
            let json: Vec<_> = diags.iter().map(|d| d.to_json()).collect();
            let body = serde_json::json!({ "diagnostics": json });
            println!(
                "{}",
                serde_json::to_string_pretty(&body).unwrap_or_default()
            );
        }
    }
    ExitCode::from(EXIT_BAD_INPUT)
}

fn read_gen(path: &Path) -> Result<Automaton, Diagnostic> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Diagnostic::error(format!("cannot read `{}`: {e}", path.display())))?;
    sctc::faudes::parse_gen(&SourceFile::new(path.display().to_string(), text))
}

/// Reads the .gen inputs, runs `op`, prints its outcome, writes the
/// automaton it made to `out` (all or nothing) and picks the exit code.
fn gen_command(
    inputs: &[&Path],
    out: Option<&Path>,
    format: Format,
    op: impl FnOnce(&[Automaton]) -> Result<Outcome, Diagnostic>,
) -> ExitCode {
    let mut automata = Vec::new();
    for p in inputs {
        match read_gen(p) {
            Ok(a) => automata.push(a),
            Err(d) => return report_errors(&[d], format),
        }
    }
    let outcome = match op(&automata) {
        Ok(o) => o,
        Err(d) => return report_errors(&[d], format),
    };
    if let (Some(path), Some(a)) = (out, &outcome.automaton)
        && let Err(e) = write_atomically(path, sctc::faudes::write_gen(a).as_bytes())
    {
        let d = Diagnostic::error(format!("cannot write `{}`: {e}", path.display()));
        return report_errors(&[d], format);
    }
    match format {
        Format::Text => print!("{}", outcome.text),
        Format::Json => println!(
            "{}",
            serde_json::to_string_pretty(&outcome.json).unwrap_or_default()
        ),
    }
    ExitCode::from(if outcome.holds {
        EXIT_OK
    } else {
        EXIT_PROPERTY_FAILS
    })
}

/// Writes `bytes` to a temporary file beside `path` and renames it into
/// place, so a failure never leaves a partial file behind.
fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let file_name = path
        .file_name()
        .ok_or_else(|| std::io::Error::other("the output path names no file"))?;
    let tmp = path.with_file_name(format!(".{}.tmp", file_name.to_string_lossy()));
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(&tmp, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}
