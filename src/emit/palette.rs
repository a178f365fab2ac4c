//! One colour per event family for every picture of a build: a paper has
//! several figures, and `C0` or `O[i,j]` must look the same in each (and
//! in report.html). The assignment is made once, from every automaton of
//! the model in order, and handed to each emitter; colouring by the order
//! in which one picture meets its events gave `C0` a different colour in
//! G and in G_cl.
//!
//! Followers have colours of their own ([`follower_colour`]), by index.
//!
//! Dash is not the palette's: an uncontrollable event is dashed
//! everywhere, a property of the event rather than of a picture.

use crate::des::Alphabet;
use std::collections::HashMap;

/// Distinct colours for event families (colour-blind safe, Okabe–Ito),
/// in assignment order. Past eight families they repeat; the dash and the
/// legend still tell families apart.
pub const COLOURS: [&str; 8] = [
    "#0072b2", "#d55e00", "#009e73", "#cc79a7", "#e69f00", "#56b4e9", "#000000", "#999999",
];

/// One colour per follower of a run, by its index: follower k has
/// `FOLLOWERS[k]` in the team's picture and in the speed and distance
/// plots, so a reader matches its curves across figures. Okabe–Ito, as
/// [`COLOURS`], without black (the leader's) and grey (the partition's);
/// vermillion last, as it is nearest the plots' red reference lines.
pub const FOLLOWERS: [&str; 6] = [
    "#0072b2", "#009e73", "#cc79a7", "#e69f00", "#56b4e9", "#d55e00",
];

/// Follower `k`'s colour ([`FOLLOWERS`], repeating past six).
pub fn follower_colour(k: usize) -> &'static str {
    FOLLOWERS[k % FOLLOWERS.len()]
}

/// The colour of an edge whose events belong to several families (it
/// cannot take any one family's colour without lying about the others).
pub const MIXED: &str = "#1f2933";

/// Event family → colour, fixed for a build.
#[derive(Clone, Debug, Default)]
pub struct Palette {
    families: Vec<String>,
    /// Family → its index in `families`.
    index: HashMap<String, usize>,
}

impl Palette {
    /// The families of `alphabets`' events, numbered in order of first
    /// appearance (deterministic: the model's automata in order, each
    /// alphabet in its insertion order).
    pub fn new<'a>(alphabets: impl IntoIterator<Item = &'a Alphabet>) -> Palette {
        let mut p = Palette::default();
        for alphabet in alphabets {
            for e in 0..alphabet.len() as u32 {
                let f = family_name(alphabet.name(e));
                if !p.index.contains_key(&f) {
                    p.index.insert(f.clone(), p.families.len());
                    p.families.push(f);
                }
            }
        }
        p
    }

    /// The families in assignment order.
    pub fn families(&self) -> &[String] {
        &self.families
    }

    /// The colour of an event family ([`MIXED`] for one the palette has
    /// not seen).
    pub fn family_colour(&self, family: &str) -> &'static str {
        self.rank(family)
            .map_or(MIXED, |k| COLOURS[k % COLOURS.len()])
    }

    /// A family's place in the assignment order.
    pub fn rank(&self, family: &str) -> Option<usize> {
        self.index.get(family).copied()
    }

    /// The colour of an event, by its family.
    pub fn event_colour(&self, event: &str) -> &'static str {
        self.family_colour(&family_name(event))
    }

    /// The colour of an edge carrying `events`: their family's, or
    /// [`MIXED`] when they belong to several.
    pub fn edge_colour(&self, events: &[String]) -> &'static str {
        match events.split_first() {
            Some((first, rest)) => {
                let f = family_name(first);
                if rest.iter().all(|e| family_name(e) == f) {
                    self.family_colour(&f)
                } else {
                    MIXED
                }
            }
            None => MIXED,
        }
    }
}

/// The family of an event or of a compressed edge label: `O[2,3]` →
/// `O[i,j]`, `O[1..4,2]` → `O[i,j]`, `Cr_plus` stays; a list of events
/// (`a, b`) stays as it is.
pub fn family_name(label: &str) -> String {
    match label.split_once('[') {
        Some((base, rest)) if !label.contains(", ") => {
            let arity = rest.split(',').count();
            let idx: Vec<&str> = ["i", "j", "k", "l"].iter().take(arity).copied().collect();
            format!("{base}[{}]", idx.join(","))
        }
        _ => label.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::des::AutomatonBuilder;

    #[test]
    fn family_names_generalise_indices() {
        assert_eq!(family_name("O[2,3]"), "O[i,j]");
        assert_eq!(family_name("O[1..4,2]"), "O[i,j]");
        assert_eq!(family_name("Cr_plus"), "Cr_plus");
        assert_eq!(family_name("a, b"), "a, b");
    }

    #[test]
    fn a_family_keeps_its_colour_whichever_automaton_meets_it_first() {
        let mut g = AutomatonBuilder::new("G");
        for e in ["C0", "Cr_plus", "O[1,1]", "O[2,1]"] {
            g.add_event(e, true);
        }
        let mut h = AutomatonBuilder::new("H");
        for e in ["O[3,3]", "C0", "extra"] {
            h.add_event(e, true);
        }
        let (g, h) = (g.build(), h.build());
        let p = Palette::new([g.alphabet(), h.alphabet()]);
        assert_eq!(p.families(), ["C0", "Cr_plus", "O[i,j]", "extra"]);
        assert_eq!(p.event_colour("O[3,3]"), COLOURS[2]);
        assert_eq!(p.event_colour("C0"), COLOURS[0]);
        assert_eq!(p.event_colour("extra"), COLOURS[3]);
        assert_eq!(p.event_colour("unseen"), MIXED);
        let edge = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        assert_eq!(p.edge_colour(&edge(&["O[1,1]", "O[2,1]"])), COLOURS[2]);
        assert_eq!(p.edge_colour(&edge(&["C0", "O[2,1]"])), MIXED);
    }
}
