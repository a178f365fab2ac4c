//! PNG beside every SVG, rasterised by resvg (pure Rust: no Cairo, no
//! browser), with fonts compiled into sctc (`assets/fonts/`, the Liberation
//! faces): a PNG's text never depends on what a machine has installed, and
//! the same SVG gives the same PNG everywhere.
//!
//! An SVG names its fonts as CSS does — Graphviz writes
//! `font-family="Helvetica,sans-Serif"` and `"Times,serif"`, sctc's own
//! drawings `"sans-serif"` — and resvg matches them literally: no face is
//! called Helvetica, `sans-Serif` is not the keyword `sans-serif`, so the
//! text silently vanished. [`resolve_family`] reads a family list as a
//! browser does: each entry in turn, case-insensitively, generic keywords
//! to their faces, the common proprietary names to the metric-compatible
//! Liberation face, the first that resolves wins, serif when none does.
//!
//! The same faces measure text ([`sans_width`]) for pictures that place
//! labels themselves (`team_plot`).

use resvg::usvg::fontdb::{self, Database};
use resvg::usvg::{self, FontFamily};
use resvg::{tiny_skia, usvg::FontResolver};
use std::fmt;
use std::sync::{Arc, OnceLock};

/// The largest side of a PNG (px): a drawing of thousands of states is
/// scaled down rather than allocating gigabytes.
pub const MAX_SIDE: f32 = 4096.0;

/// The fonts text is drawn with.
#[derive(Clone)]
pub struct Fonts(pub Arc<Database>);

impl fmt::Debug for Fonts {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Fonts({} faces)", self.0.len())
    }
}

impl PartialEq for Fonts {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

/// The family names of the bundled faces, one per generic family.
pub const SANS: &str = "Liberation Sans";
/// See [`SANS`].
pub const SERIF: &str = "Liberation Serif";
/// See [`SANS`].
pub const MONO: &str = "Liberation Mono";

static BUNDLED: [&[u8]; 4] = [
    include_bytes!("../../assets/fonts/LiberationSans-Regular.ttf"),
    include_bytes!("../../assets/fonts/LiberationSans-Bold.ttf"),
    include_bytes!("../../assets/fonts/LiberationSerif-Regular.ttf"),
    include_bytes!("../../assets/fonts/LiberationMono-Regular.ttf"),
];

impl Fonts {
    /// The fonts compiled into sctc, and only those (built once; the font
    /// data is borrowed from the binary, not copied).
    pub fn bundled() -> Fonts {
        static DB: OnceLock<Arc<Database>> = OnceLock::new();
        Fonts(
            DB.get_or_init(|| {
                let mut db = Database::new();
                for data in BUNDLED {
                    db.load_font_source(fontdb::Source::Binary(Arc::new(data)));
                }
                db.set_sans_serif_family(SANS);
                db.set_serif_family(SERIF);
                db.set_monospace_family(MONO);
                db.set_cursive_family(SANS);
                db.set_fantasy_family(SANS);
                Arc::new(db)
            })
            .clone(),
        )
    }
}

/// The width (px) of `text` set in the bundled Liberation Sans, regular or
/// bold, at `size` px: the sum of its glyphs' advances, without kerning
/// (Liberation Sans' kerning pairs move a short label by less than a
/// pixel). It is the face a PNG's sans-serif text is drawn with, and it has
/// Arial's and Helvetica's metrics, so a picture can lay its text out by
/// measurement instead of a guess per character. A character the face
/// lacks counts as its `.notdef` glyph, as it is drawn.
pub fn sans_width(text: &str, size: f64, bold: bool) -> f64 {
    static FACES: OnceLock<[Option<ttf_parser::Face<'static>>; 2]> = OnceLock::new();
    let faces = FACES
        .get_or_init(|| [BUNDLED[0], BUNDLED[1]].map(|data| ttf_parser::Face::parse(data, 0).ok()));
    let Some(face) = &faces[usize::from(bold)] else {
        // Not reached with the fonts compiled in; a rough average then.
        return text.chars().count() as f64 * size * 0.56;
    };
    let units: u32 = text
        .chars()
        .map(|c| {
            let g = face.glyph_index(c).unwrap_or(ttf_parser::GlyphId(0));
            u32::from(face.glyph_hor_advance(g).unwrap_or(0))
        })
        .sum();
    f64::from(units) * size / f64::from(face.units_per_em())
}

/// The generic faces a family name can stand for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Generic {
    /// Liberation Sans (Arial's and Helvetica's metrics).
    SansSerif,
    /// Liberation Serif (Times New Roman's metrics).
    Serif,
    /// Liberation Mono (Courier New's metrics).
    Monospace,
}

impl Generic {
    /// The bundled family this generic face is drawn with.
    pub fn family(self) -> &'static str {
        match self {
            Generic::SansSerif => SANS,
            Generic::Serif => SERIF,
            Generic::Monospace => MONO,
        }
    }
}

/// What one entry of a `font-family` list stands for: a CSS generic keyword
/// (ASCII case-insensitive, as CSS keywords are) or a well-known family
/// mapped to the face with its metrics; `None` for a name this table does
/// not know, which the caller may still find among the loaded faces.
pub fn generic_of(name: &str) -> Option<Generic> {
    let key: String = name
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
        .to_ascii_lowercase();
    let key = key.trim_matches(|c| c == '"' || c == '\'');
    Some(match key {
        "sans-serif" | "system-ui" | "ui-sans-serif" | "ui-rounded" | "cursive" | "fantasy"
        | "emoji" | "math" => Generic::SansSerif,
        "serif" | "ui-serif" => Generic::Serif,
        "monospace" | "ui-monospace" => Generic::Monospace,
        // Graphviz's PostScript names come first (Helvetica, Times-Roman,
        // Courier), then their metric twins and the usual desktop faces.
        "helvetica"
        | "helvetica neue"
        | "arial"
        | "arimo"
        | "liberation sans"
        | "nimbus sans"
        | "nimbus sans l"
        | "dejavu sans"
        | "bitstream vera sans"
        | "verdana"
        | "tahoma"
        | "segoe ui"
        | "roboto"
        | "open sans"
        | "noto sans" => Generic::SansSerif,
        "times" | "times-roman" | "times roman" | "times new roman" | "tinos"
        | "liberation serif" | "nimbus roman" | "nimbus roman no9 l" | "dejavu serif"
        | "georgia" | "noto serif" => Generic::Serif,
        "courier" | "courier new" | "cousine" | "liberation mono" | "nimbus mono"
        | "nimbus mono l" | "nimbus mono ps" | "dejavu sans mono" | "consolas" | "menlo"
        | "monaco" | "noto sans mono" => Generic::Monospace,
        _ => return None,
    })
}

/// The family a `font-family` list is drawn with from `db`: the first
/// entry that resolves — a generic keyword or known name by
/// [`generic_of`], else a face of `db` whose family matches
/// case-insensitively — and serif, a browser's default, when none does.
pub fn resolve_family(families: &[FontFamily], db: &Database) -> String {
    for f in families {
        let name = match f {
            FontFamily::SansSerif | FontFamily::Cursive | FontFamily::Fantasy => {
                return SANS.to_string();
            }
            FontFamily::Serif => return SERIF.to_string(),
            FontFamily::Monospace => return MONO.to_string(),
            FontFamily::Named(n) => n,
        };
        if let Some(g) = generic_of(name) {
            return g.family().to_string();
        }
        let want = name.trim().to_lowercase();
        if let Some(found) = db
            .faces()
            .flat_map(|face| face.families.iter())
            .find(|(n, _)| n.to_lowercase() == want)
        {
            return found.0.clone();
        }
    }
    SERIF.to_string()
}

/// usvg's font selection through [`resolve_family`], keeping the text's
/// weight, style and stretch.
fn selector() -> usvg::FontSelectionFn<'static> {
    Box::new(|font, db| {
        let family = resolve_family(font.families(), db);
        let style = match font.style() {
            usvg::FontStyle::Normal => fontdb::Style::Normal,
            usvg::FontStyle::Italic => fontdb::Style::Italic,
            usvg::FontStyle::Oblique => fontdb::Style::Oblique,
        };
        let stretch = match font.stretch() {
            usvg::FontStretch::UltraCondensed => fontdb::Stretch::UltraCondensed,
            usvg::FontStretch::ExtraCondensed => fontdb::Stretch::ExtraCondensed,
            usvg::FontStretch::Condensed => fontdb::Stretch::Condensed,
            usvg::FontStretch::SemiCondensed => fontdb::Stretch::SemiCondensed,
            usvg::FontStretch::Normal => fontdb::Stretch::Normal,
            usvg::FontStretch::SemiExpanded => fontdb::Stretch::SemiExpanded,
            usvg::FontStretch::Expanded => fontdb::Stretch::Expanded,
            usvg::FontStretch::ExtraExpanded => fontdb::Stretch::ExtraExpanded,
            usvg::FontStretch::UltraExpanded => fontdb::Stretch::UltraExpanded,
        };
        let families = [fontdb::Family::Name(&family), fontdb::Family::SansSerif];
        db.query(&fontdb::Query {
            families: &families,
            weight: fontdb::Weight(font.weight()),
            stretch,
            style,
        })
    })
}

/// The PNG of an SVG document, at its own size (up to [`MAX_SIDE`]).
pub fn svg_to_png(svg: &str, fonts: &Fonts) -> Result<Vec<u8>, String> {
    let options = usvg::Options {
        fontdb: fonts.0.clone(),
        font_family: SERIF.to_string(),
        font_resolver: FontResolver {
            select_font: selector(),
            select_fallback: FontResolver::default_fallback_selector(),
        },
        ..usvg::Options::default()
    };
    let tree = usvg::Tree::from_str(svg, &options).map_err(|e| e.to_string())?;
    let size = tree.size();
    let k = (MAX_SIDE / size.width().max(size.height())).min(1.0);
    let (w, h) = (
        (size.width() * k).ceil() as u32,
        (size.height() * k).ceil() as u32,
    );
    let mut pixmap = tiny_skia::Pixmap::new(w.max(1), h.max(1)).ok_or("empty image")?;
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(k, k),
        &mut pixmap.as_mut(),
    );
    pixmap.encode_png().map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn named(s: &str) -> FontFamily {
        FontFamily::Named(s.to_string())
    }

    #[test]
    fn family_lists_resolve_as_a_browser_reads_them() {
        let db = Fonts::bundled().0;
        // Graphviz's two lists: the first entry already resolves.
        assert_eq!(
            resolve_family(&[named("Helvetica"), named("sans-Serif")], &db),
            SANS
        );
        assert_eq!(
            resolve_family(&[named("Times"), FontFamily::Serif], &db),
            SERIF
        );
        // Keywords in any case; unknown names are skipped, not fatal.
        assert_eq!(resolve_family(&[named("SANS-SERIF")], &db), SANS);
        assert_eq!(
            resolve_family(&[named("No Such Face"), named("Monospace")], &db),
            MONO
        );
        assert_eq!(resolve_family(&[named("courier new")], &db), MONO);
        assert_eq!(resolve_family(&[named("Times-Roman")], &db), SERIF);
        // A loaded face by its own name, case-insensitively.
        assert_eq!(resolve_family(&[named("liberation MONO")], &db), MONO);
        // Nothing resolves: serif, as in a browser.
        assert_eq!(resolve_family(&[named("Wingdings 9")], &db), SERIF);
        assert_eq!(resolve_family(&[], &db), SERIF);
    }

    #[test]
    fn text_widths_are_the_faces_advances() {
        // Liberation Sans has Arial's metrics: in units of 2048 per em,
        // "i" advances 455, "W" 1933 and the space 569 (Arial's AFM widths
        // 222, 944 and 278 per 1000).
        let em = |s: &str| sans_width(s, 2048.0, false);
        assert_eq!(em("i"), 455.0);
        assert_eq!(em("W"), 1933.0);
        assert_eq!(em(" "), 569.0);
        assert_eq!(em("iW i"), 455.0 * 2.0 + 1933.0 + 569.0);
        // Bold is wider; the width scales with the size.
        assert!(sans_width("leader", 13.0, true) > sans_width("leader", 13.0, false));
        assert!(
            (sans_width("leader", 26.0, false) - 2.0 * sans_width("leader", 13.0, false)).abs()
                < 1e-9
        );
        // The rendering agrees: a text's ink ends within a pixel or two of
        // its measured width.
        let w = sans_width("Distance to place", 20.0, false);
        let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" width="400" height="40"><text x="10" y="30" font-family="sans-serif" font-size="20">Distance to place</text></svg>"#;
        let png = svg_to_png(svg, &Fonts::bundled()).unwrap();
        let p = tiny_skia::Pixmap::decode_png(&png).unwrap();
        let right = (0..p.width())
            .filter(|&x| (0..p.height()).any(|y| p.pixel(x, y).unwrap().red() < 160))
            .max()
            .unwrap() as f64;
        assert!(
            (right - (10.0 + w)).abs() < 3.0,
            "ink ends at {right}, measured {}",
            10.0 + w
        );
    }

    #[test]
    fn bundled_fonts_hold_the_four_faces() {
        let db = Fonts::bundled().0;
        let mut names: Vec<(String, u16)> = db
            .faces()
            .map(|f| (f.families[0].0.clone(), f.weight.0))
            .collect();
        names.sort();
        assert_eq!(
            names,
            [
                (MONO.to_string(), 400),
                (SANS.to_string(), 400),
                (SANS.to_string(), 700),
                (SERIF.to_string(), 400)
            ]
        );
    }

    /// Ink (non-white pixels) of a rendering.
    fn ink(svg: &str) -> usize {
        let png = svg_to_png(svg, &Fonts::bundled()).unwrap();
        let p = tiny_skia::Pixmap::decode_png(&png).unwrap();
        p.pixels().iter().filter(|c| c.red() < 128).count()
    }

    #[test]
    fn text_is_drawn_for_every_way_an_svg_names_its_font() {
        for family in [
            "Helvetica,sans-Serif",
            "Times,serif",
            "sans-serif",
            "Helvetica, Arial, sans-serif",
            "Courier,monospace",
            "Unknown Face",
        ] {
            let svg = format!(
                r#"<svg xmlns="http://www.w3.org/2000/svg" width="200" height="40"><text x="5" y="30" font-family="{family}" font-size="20">Hello</text></svg>"#
            );
            assert!(ink(&svg) > 100, "no text drawn for font-family={family:?}");
        }
    }
}
