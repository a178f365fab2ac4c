//! Helpers of the `sctc` binary only (the library never writes files nor
//! starts processes): the arguments, running a command and printing its
//! outcome, writing outputs so that a user's data is never lost, and the
//! system access the library is handed as data (Graphviz, fonts).

pub mod args;
pub mod cache;
pub mod memory;
pub mod models;
pub mod output;
pub mod run;
pub mod system;
