//! Emitters: everything sctc writes is produced here as bytes in memory;
//! the caller decides where (and whether) to write it.

pub mod dot;
pub mod report;
pub mod svg;
