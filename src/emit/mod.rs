//! Output writers: they turn the library's plain data into text (SVG here;
//! DOT, libFAUDES .gen, JSON and generated Rust elsewhere). No file I/O:
//! every function returns a string and the caller decides where it goes.

pub mod plot;
pub mod rust;
