//! The `sctc` command line: parses arguments, calls the library, maps errors to exit codes.
//!
//! Exit codes: 0 when the command succeeded and the property it checks
//! holds (for `check`/`build`: every check of the specification holds), 1
//! when the property fails (not controllable, blocking, languages differ,
//! empty supervisor, a failed check), 2 for bad input or usage.

use clap::{Parser, Subcommand, ValueEnum};
use sctc::commands::Outcome;
use sctc::des::Automaton;
use sctc::diagnostics::{Diagnostic, SourceFile};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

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
    /// Check a .sct specification: elaborate it and run its checks.
    Check {
        /// The specification file.
        file: PathBuf,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Build a .sct specification: DOT, SVG and report.json for every automaton, plots of every scenario.
    Build {
        /// The specification file.
        file: PathBuf,
        /// Output folder (default `out/<system name>/`).
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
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
        Command::Check { file, format } => run_check(&file, format),
        Command::Build { file, out, format } => run_build(&file, out.as_deref(), format),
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

// ------------------------------------------------- .sct specifications

fn read_source(path: &Path) -> Result<Arc<SourceFile>, Vec<Diagnostic>> {
    std::fs::read_to_string(path)
        .map(|text| SourceFile::new(path.display().to_string(), text))
        .map_err(|e| {
            vec![Diagnostic::error(format!(
                "cannot read `{}`: {e}",
                path.display()
            ))]
        })
}

fn verdict(report: &sctc::driver::CheckReport) -> ExitCode {
    ExitCode::from(if report.all_passed() {
        EXIT_OK
    } else {
        EXIT_PROPERTY_FAILS
    })
}

fn run_check(path: &Path, format: Format) -> ExitCode {
    let report = match read_source(path).and_then(|f| sctc::driver::check(&f)) {
        Ok(r) => r,
        Err(d) => return report_errors(&d, format),
    };
    match format {
        Format::Text => print!("{}", report.to_text()),
        Format::Json => print!("{}", report.to_json()),
    }
    verdict(&report)
}

fn run_build(path: &Path, out: Option<&Path>, format: Format) -> ExitCode {
    let built = match read_source(path)
        .and_then(|f| sctc::driver::build(&f, &sctc::driver::BuildOptions::default()))
    {
        Ok(b) => b,
        Err(d) => return report_errors(&d, format),
    };
    let dir = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| Path::new("out").join(&built.report.system));
    if let Err(e) = write_all_or_nothing(&dir, &built.files) {
        let d = Diagnostic::error(format!("cannot write `{}`: {e}", dir.display()))
            .with_hint("nothing was written; check that the folder's parent is writable");
        return report_errors(&[d], format);
    }
    match format {
        Format::Text => {
            print!("{}", built.report.to_text());
            println!("wrote {} files to {}", built.files.len(), dir.display());
        }
        Format::Json => print!("{}", built.report.to_json()),
    }
    verdict(&built.report)
}

/// Writes every file into a fresh folder next to `dir`, then swaps it into
/// place, so a failed build leaves the previous output untouched.
fn write_all_or_nothing(
    dir: &Path,
    files: &std::collections::BTreeMap<String, Vec<u8>>,
) -> std::io::Result<()> {
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&parent)?;
    let base = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = parent.join(format!(".{base}.tmp-{}", std::process::id()));
    let old = parent.join(format!(".{base}.old-{}", std::process::id()));
    let result = (|| {
        std::fs::create_dir(&tmp)?;
        for (rel, bytes) in files {
            let p = tmp.join(rel);
            if let Some(d) = p.parent() {
                std::fs::create_dir_all(d)?;
            }
            std::fs::write(p, bytes)?;
        }
        if dir.exists() {
            std::fs::rename(dir, &old)?;
        }
        if let Err(e) = std::fs::rename(&tmp, dir) {
            // Put the previous output back before reporting.
            if old.exists() {
                let _ = std::fs::rename(&old, dir);
            }
            return Err(e);
        }
        if old.exists() {
            std::fs::remove_dir_all(&old)?;
        }
        Ok(())
    })();
    if result.is_err() && tmp.exists() {
        let _ = std::fs::remove_dir_all(&tmp);
    }
    result
}
