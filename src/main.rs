//! The `sctc` command line: parses arguments, calls the library, maps errors to exit codes.
//!
//! Exit codes: 0 when every check holds, 1 when a check fails, 2 for bad
//! input (a file that cannot be read, parsed or elaborated) or a failed write.

use clap::{Parser, Subcommand, ValueEnum};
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
    /// Build a .sct specification: write DOT, SVG and report.json for every automaton.
    Build {
        /// The specification file.
        file: PathBuf,
        /// Output folder (default `out/<system name>/`).
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Check { file, format } => run_check(&file, format),
        Command::Build { file, out, format } => run_build(&file, out.as_deref(), format),
    }
}

// ---------------------------------------------------------------- .sct files

const EXIT_OK: u8 = 0;
const EXIT_CHECK_FAILED: u8 = 1;
const EXIT_BAD_INPUT: u8 = 2;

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

/// Shows diagnostics on stderr (text) or stdout (JSON) and returns exit code 2.
fn report_errors(diags: &[Diagnostic], format: Format) -> ExitCode {
    match format {
        Format::Text => {
            for d in diags {
                eprint!("{}", d.render());
            }
            let n = diags.len();
            eprintln!("{n} error{}", if n == 1 { "" } else { "s" });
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

fn verdict(report: &sctc::driver::CheckReport) -> ExitCode {
    ExitCode::from(if report.all_passed() {
        EXIT_OK
    } else {
        EXIT_CHECK_FAILED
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
