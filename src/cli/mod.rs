//! Helpers of the `sctc` binary only (the library never writes files):
//! writing outputs so that a user's data is never lost.

pub mod output;
