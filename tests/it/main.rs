//! The integration test binary: one binary, one module per area.

mod cli;
mod fuzz_lang;
mod grammar;
mod snapshots_lang;
