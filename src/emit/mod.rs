//! Output writers: they turn the library's plain data into text or bytes
//! (DOT, SVG drawings and plots, JSON reports, simulation CSV files,
//! generated Rust controller code). No file I/O: every function returns its
//! output and the caller decides where it goes.

pub mod design_map;
pub mod diagram;
pub mod dot;
pub mod html;
pub mod layout;
pub mod palette;
pub mod plot;
pub mod png;
pub mod report;
pub mod rust;
pub mod sim;
pub mod svg;
pub mod table;
pub mod team;
pub mod team_plot;
