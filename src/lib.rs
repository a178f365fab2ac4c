//! sctc: a supervisory-control synthesis toolchain.
//!
//! ```text
//!   .sct text ──syntax──▶ AST ──model──▶ Model ──hybrid──▶ automata ──des──▶ supervisors, reports ──emit──▶ files
//!   .gen text ──faudes──────────────────────────────────▶ automata ──des──▶ …
//! ```
//!
//! Each stage is a module with plain data at its boundary; `main.rs` only
//! parses arguments, calls these functions and maps errors to exit codes.
//! `driver` runs the stages in order for a `.sct` file (elaborate, then
//! simulate the scenarios through `hybrid`, then draw and report through
//! `emit`); no stage calls one to its right. What touches the system —
//! Graphviz as a subprocess, the installed fonts — is the binary's, handed
//! in as options.

pub mod cif;
pub mod commands;
pub mod des;
pub mod diagnostics;
pub mod driver;
pub mod emit;
pub mod engine;
pub mod faudes;
pub mod formation;
pub mod hybrid;
pub mod lower;
pub mod model;
pub mod symbolic;
pub mod syntax;
pub mod system;
pub mod wmod;
