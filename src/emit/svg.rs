//! SVG drawings of automata, by the renderer the caller chooses: sctc's own
//! drawing ([`crate::emit::diagram`], pure Rust, always available) or an
//! external DOT renderer the binary supplies (Graphviz's `dot`, run as a
//! subprocess by the binary; the library starts no process).
//!
//! An automaton derived from a partition (a plant, a closed loop with it,
//! a supervisor synthesised on it, a formation follower's module) is always
//! drawn on the partition by sctc's own code: Graphviz's layered picture of
//! it says less than the plane does.

use crate::des::Automaton;
use crate::emit::palette::Palette;
use crate::emit::{diagram, dot};
use crate::hybrid::Partition;
use std::fmt;
use std::sync::Arc;

/// The largest automaton handed to a DOT renderer. Graphviz's `dot` grows
/// steeply with size: on random automata with 1.75 transitions per state
/// (all labelled, on this project's 2-core machine) it took 0.3 s at 100
/// states, 1.8 s at 150, 7.8 s at 200, 18 s at 300, over 120 s at 600 and
/// over 300 s at 2 000, where sctc's own layout takes 0.4 s (debug build).
/// Larger automata are drawn by sctc itself, and the report says so.
pub const DOT_LIMIT: usize = 150;

/// Turns DOT text into SVG text, or says why it could not.
pub type DotToSvg = dyn Fn(&str) -> Result<String, String> + Send + Sync;

/// Which code draws the automata.
#[derive(Clone, Default)]
pub enum Renderer {
    /// sctc's own layered layout.
    #[default]
    Builtin,
    /// An external DOT renderer (the binary passes Graphviz). When it fails
    /// for an automaton, that automaton is drawn by the builtin renderer and
    /// the failure is returned as a note.
    Dot(Arc<DotToSvg>),
}

impl fmt::Debug for Renderer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Renderer::Builtin => "Builtin",
            Renderer::Dot(_) => "Dot",
        })
    }
}

/// The SVG of `a`, and a note when the picture is not what a reader would
/// expect: a summary box past [`dot::SUMMARY_LIMIT`] states, or sctc's own
/// drawing standing in for the chosen renderer. `partition` is the
/// partition `a` was derived from, if any: an automaton whose states are
/// places of it (by its plant components' tags) is drawn on it. Colours come
/// from `a`'s own events; a build passes its palette to
/// [`render_with_dot`] instead.
pub fn render(
    a: &Automaton,
    partition: Option<&Partition>,
    renderer: &Renderer,
) -> (String, Option<String>) {
    let palette = Palette::new([a.alphabet()]);
    render_with_dot(a, None, partition, renderer, &palette)
}

/// [`render`] given `a`'s DOT text when the caller already has it (a build
/// writes `NAME.dot` too), so that Graphviz is not handed a second copy
/// made for it alone, and the build's palette, so that an event family has
/// one colour in every picture.
pub fn render_with_dot(
    a: &Automaton,
    dot_text: Option<&str>,
    partition: Option<&Partition>,
    renderer: &Renderer,
    palette: &Palette,
) -> (String, Option<String>) {
    if a.num_states() > dot::SUMMARY_LIMIT {
        return (
            summary_svg(a),
            Some(format!(
                "{}.svg is a summary box, not a drawing: {} has {} states, and sctc draws automata of up to {}",
                a.name,
                a.name,
                a.num_states(),
                dot::SUMMARY_LIMIT
            )),
        );
    }
    if let Some(svg) = partition.and_then(|p| diagram::partition_svg(a, p, palette)) {
        return (svg, None);
    }
    match renderer {
        Renderer::Builtin => (builtin(a, palette), None),
        Renderer::Dot(_) if a.num_states() > DOT_LIMIT => (
            builtin(a, palette),
            Some(format!(
                "{}.svg ({} states) was drawn by sctc's own renderer: Graphviz takes seconds to minutes past {DOT_LIMIT} states",
                a.name,
                a.num_states()
            )),
        ),
        Renderer::Dot(run) => {
            let drawn = match dot_text {
                Some(text) => run(text),
                None => run(&dot::to_dot_with(a, palette)),
            };
            match drawn {
                Ok(svg) => (svg, None),
                Err(e) => (
                    builtin(a, palette),
                    Some(format!(
                        "{}.svg was drawn by sctc's own renderer: the DOT renderer failed ({e})",
                        a.name
                    )),
                ),
            }
        }
    }
}

/// sctc's own drawing, or the summary box past [`dot::SUMMARY_LIMIT`] states.
pub fn builtin(a: &Automaton, palette: &Palette) -> String {
    if a.num_states() > dot::SUMMARY_LIMIT {
        return summary_svg(a);
    }
    diagram::automaton_svg(a, palette)
}

fn summary_svg(a: &Automaton) -> String {
    let lines: Vec<String> = dot::summary(a).lines().map(diagram::esc).collect();
    let width = lines.iter().map(|l| l.chars().count()).max().unwrap_or(10) as f64 * 9.0 + 40.0;
    let height = lines.len() as f64 * 22.0 + 30.0;
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width:.0}\" height=\"{height:.0}\" font-family=\"Helvetica, Arial, sans-serif\">\n<rect x=\"1\" y=\"1\" width=\"{:.0}\" height=\"{:.0}\" fill=\"white\" stroke=\"#1f2933\"/>\n",
        width - 2.0,
        height - 2.0
    );
    for (k, l) in lines.iter().enumerate() {
        out.push_str(&format!(
            "<text x=\"20\" y=\"{:.0}\" font-size=\"15\"{}>{l}</text>\n",
            30.0 + k as f64 * 22.0,
            if k == 0 { " font-weight=\"bold\"" } else { "" }
        ));
    }
    out.push_str("</svg>\n");
    out
}
