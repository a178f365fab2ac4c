//! Helpers of the `sctc` binary only (the library never writes files nor
//! starts processes): writing outputs so that a user's data is never lost,
//! and the system access the library is handed as data (Graphviz, fonts).

pub mod memory;
pub mod output;
pub mod system;
