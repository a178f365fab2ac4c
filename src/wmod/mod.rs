//! Waters / Supremica modules (`.wmod`, XML), the plain subset: events
//! (`EventDecl` with `Kind` CONTROLLABLE, UNCONTROLLABLE or PROPOSITION),
//! automata (`SimpleComponent` with `Kind` PLANT, SPEC or SUPERVISOR)
//! whose graphs have nodes (`Initial`, the `:accepting` proposition),
//! edges labelled with one or more events, and blocked events (the
//! graph's own `LabelBlock`: in the alphabet, on no edge). Names may be
//! indexed (`IndexedIdentifier`, read as `M[1]`, and `EventDecl` arrays
//! over integer ranges) and may contain `:`. Elements are matched by
//! namespace URI, not by prefix (Supremica writes `B:`, ESCET `ns2:`);
//! geometry and comments are ignored.
//!
//! Refused with a located error naming the element: guards and actions
//! (`GuardActionBlock`), variables, group nodes, module instances,
//! `foreach` blocks, aliases and constants, propositions other than
//! `:accepting`. A component whose nodes never carry `:accepting` has
//! every state marked, as in Waters (the proposition is not in its
//! alphabet).
//!
//! Read with roxmltree and written with quick-xml (see the commit that
//! added this module for why these two).

mod read;
mod write;

pub use read::parse_wmod;
pub use write::write_wmod;

/// The namespace of a Waters module's elements.
pub const MODULE_NS: &str = "http://waters.sourceforge.net/xsd/module";
/// The namespace of Waters' base elements (comments, …).
pub const BASE_NS: &str = "http://waters.sourceforge.net/xsd/base";
/// The proposition that marks a node.
pub const ACCEPTING: &str = ":accepting";

#[cfg(test)]
mod tests;
