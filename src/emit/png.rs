//! PNG beside every SVG, rasterised by resvg (pure Rust: no Cairo, no
//! browser). Text needs fonts, and finding them is file I/O, so the binary
//! loads the system's fonts once and hands them in as [`Fonts`]; the
//! library only reads the database it is given.

use resvg::{tiny_skia, usvg};
use std::fmt;
use std::sync::Arc;

/// The largest side of a PNG (px): a drawing of thousands of states is
/// scaled down rather than allocating gigabytes.
pub const MAX_SIDE: f32 = 4096.0;

/// The fonts text is drawn with.
#[derive(Clone)]
pub struct Fonts(pub Arc<usvg::fontdb::Database>);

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

/// The PNG of an SVG document, at its own size (up to [`MAX_SIDE`]).
pub fn svg_to_png(svg: &str, fonts: &Fonts) -> Result<Vec<u8>, String> {
    let options = usvg::Options {
        fontdb: fonts.0.clone(),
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
