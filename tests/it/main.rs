//! The integration test binary: one binary, one module per area.

mod cli;
mod fuzz_lang;
mod grammar;
mod hybrid;
mod snapshots_lang;
