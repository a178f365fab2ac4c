//! Every picture of a build carries its text, whoever laid it out: the PNG
//! of each SVG (Graphviz's and sctc's own) is compared with the same SVG
//! rendered with its text removed — the difference is the text, so it must
//! be there — and read back by OCR (tesseract), which must find the words
//! the SVG writes. Graphviz names its fonts `Helvetica,sans-Serif` and
//! `Times,serif`, which once matched no font, and its PNGs came out as
//! circles and arrows without a word. A team run's pictures (its
//! trajectory in the leader's frame, its distance plot) are read too, and
//! their titles, axis labels and legends must be legible.

use sctc::emit::png::{Fonts, svg_to_png};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The visible text of an SVG: the content of each `<text>` element, its
/// `<tspan>`s' (subscripts) included, entities decoded.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = t.split_once('>')?.1;
            let body = body.split("</text>").next()?;
            let body: String = body
                .split('<')
                .enumerate()
                .map(|(k, piece)| {
                    if k == 0 {
                        piece
                    } else {
                        piece.split_once('>').map_or("", |(_, rest)| rest)
                    }
                })
                .collect();
            Some(
                body.replace("&#45;", "-")
                    .replace("&lt;", "<")
                    .replace("&gt;", ">")
                    .replace("&quot;", "\"")
                    .replace("&amp;", "&"),
            )
        })
        .filter(|s| !s.trim().is_empty())
        .collect()
}

/// `svg` without its `<text>` elements.
fn without_text(svg: &str) -> String {
    let mut out = String::new();
    let mut rest = svg;
    while let Some(k) = rest.find("<text") {
        out.push_str(&rest[..k]);
        let after = &rest[k..];
        let end = after
            .find("</text>")
            .map(|e| e + "</text>".len())
            .unwrap_or(after.len());
        rest = &after[end..];
    }
    out.push_str(rest);
    out
}

/// Pixels that differ between two PNGs of the same size.
fn differing(a: &[u8], b: &[u8]) -> usize {
    let (a, b) = (
        resvg::tiny_skia::Pixmap::decode_png(a).unwrap(),
        resvg::tiny_skia::Pixmap::decode_png(b).unwrap(),
    );
    assert_eq!((a.width(), a.height()), (b.width(), b.height()));
    a.pixels()
        .iter()
        .zip(b.pixels())
        .filter(|(p, q)| {
            let d = |x: u8, y: u8| x.abs_diff(y) as u32;
            d(p.red(), q.red()) + d(p.green(), q.green()) + d(p.blue(), q.blue()) > 96
        })
        .count()
}

/// The words an OCR should find: runs of four or more ASCII letters.
fn words(texts: &[String]) -> BTreeSet<String> {
    texts
        .iter()
        .flat_map(|t| {
            t.split(|c: char| !c.is_ascii_alphabetic())
                .filter(|w| w.len() >= 4)
                .map(|w| w.to_ascii_lowercase())
                .collect::<Vec<_>>()
        })
        .collect()
}

/// What tesseract reads in a PNG, scaled up three times first (bicubic):
/// its models want text taller than the 12–14 px labels of a drawing.
fn ocr(tesseract: &Path, png: &[u8], scratch: &Path) -> String {
    ocr_turned(tesseract, png, scratch, false)
}

/// [`ocr`], of the picture turned a quarter clockwise when `turned`: a
/// y-axis label, written bottom to top, then reads left to right.
fn ocr_turned(tesseract: &Path, png: &[u8], scratch: &Path, turned: bool) -> String {
    use resvg::tiny_skia::{Color, FilterQuality, Pixmap, PixmapPaint, Transform};
    let small = Pixmap::decode_png(png).unwrap();
    let (w, h) = (small.width(), small.height());
    let (mut big, transform) = if turned {
        // (x, y) → (3 (h − y), 3 x)
        (
            Pixmap::new(h * 3, w * 3).unwrap(),
            Transform::from_row(0.0, 3.0, -3.0, 0.0, 3.0 * h as f32, 0.0),
        )
    } else {
        (
            Pixmap::new(w * 3, h * 3).unwrap(),
            Transform::from_scale(3.0, 3.0),
        )
    };
    big.fill(Color::WHITE);
    big.draw_pixmap(
        0,
        0,
        small.as_ref(),
        &PixmapPaint {
            quality: FilterQuality::Bicubic,
            ..PixmapPaint::default()
        },
        transform,
        None,
    );
    std::fs::create_dir_all(scratch).unwrap();
    let path = scratch.join("ocr.png");
    big.save_png(&path).unwrap();
    let o = Command::new(tesseract)
        .arg(&path)
        .arg("stdout")
        .args(["--psm", "11"])
        .output()
        .expect("run tesseract");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).to_ascii_lowercase()
}

/// (label, stroke colour) of each labelled edge of a drawing: Graphviz's
/// `<g class="edge">` with its `<text>`, or sctc's `<path class="edge">`
/// with its `<title>` "a → b: LABEL".
fn edge_colours(svg: &str) -> Vec<(String, String)> {
    svg.split("class=\"edge\"")
        .skip(1)
        .filter_map(|chunk| {
            let chunk = chunk.split("</g>").next()?;
            let colour = chunk.split_once("stroke=\"")?.1.split('"').next()?;
            let label = if chunk.starts_with('>') {
                // Graphviz: the group's text, if the edge has a label.
                let t = chunk.split_once("<text")?.1.split_once('>')?.1;
                t.split("</text>").next()?.to_string()
            } else {
                let t = chunk.split_once("<title>")?.1.split("</title>").next()?;
                t.rsplit_once(": ")?.1.to_string()
            };
            Some((label.replace("&amp;", "&"), colour.to_string()))
        })
        .collect()
}

fn scratch() -> PathBuf {
    let d = std::env::temp_dir().join(format!("sctc-picture-text-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn every_picture_of_a_graphviz_build_has_its_text() {
    crate::system_tools::require("dot", "graphviz");
    let tesseract = crate::system_tools::optional("tesseract", "tesseract-ocr");
    if tesseract.is_none() {
        eprintln!(
            "\n*** SKIPPING the OCR half of every_picture_of_a_graphviz_build_has_its_text: \
             `tesseract` is not installed (apt-get install tesseract-ocr; CI installs it). \
             The pixel comparison still runs. ***\n"
        );
    }
    let out = scratch();
    let spec = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("specs/formation.sct");
    let (code, _, err) = crate::common::sctc(
        &[
            "build",
            spec.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--renderer",
            "graphviz",
        ],
        out.parent().unwrap(),
    );
    assert_eq!(code, 0, "{err}");
    let mut svgs: Vec<PathBuf> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .collect();
    svgs.sort();
    // Both renderers are exercised: Graphviz's pictures and sctc's own.
    let by_graphviz = |p: &PathBuf| {
        std::fs::read_to_string(p)
            .unwrap()
            .contains("Generated by graphviz")
    };
    assert!(svgs.iter().filter(|p| by_graphviz(p)).count() >= 5);
    assert!(svgs.iter().filter(|p| !by_graphviz(p)).count() >= 5);
    let fonts = Fonts::bundled();
    let ocr_dir = out.with_extension("ocr");
    std::fs::create_dir_all(&ocr_dir).unwrap();
    // Two threads: OCR dominates the test's time.
    let check = |svg_path: &PathBuf, k: usize| -> Vec<String> {
        let mut failures = Vec::new();
        let name = svg_path.file_name().unwrap().to_string_lossy().into_owned();
        let svg = std::fs::read_to_string(svg_path).unwrap();
        let png_path = svg_path.with_extension("png");
        let png = std::fs::read(&png_path).unwrap_or_else(|e| panic!("no PNG for {name}: {e}"));
        let texts = texts(&svg);
        assert!(!texts.is_empty(), "{name} has no text at all");
        // The text's own pixels: a few per visible character at least.
        let chars: usize = texts.iter().map(|t| t.trim().chars().count()).sum();
        let bare = svg_to_png(&without_text(&svg), &fonts).unwrap();
        let ink = differing(&png, &bare);
        if ink < 3 * chars {
            failures.push(format!(
                "{name}: its text changes {ink} pixels for {chars} characters"
            ));
        }
        if let Some(t) = &tesseract {
            let want = words(&texts);
            let read = ocr(t, &png, &ocr_dir.join(k.to_string()));
            let found = want.iter().filter(|w| read.contains(w.as_str())).count();
            // OCR of a diagram misses words (labels on curves, crossed by
            // arrows); it must read some, which a PNG without text fails.
            if !want.is_empty() && found == 0 {
                failures.push(format!(
                    "{name}: OCR found none of {} words ({want:?}) in {read:?}",
                    want.len()
                ));
            }
        }
        failures
    };
    let failures: Vec<String> = std::thread::scope(|s| {
        let workers: Vec<_> = (0..2)
            .map(|k| {
                let (svgs, check) = (&svgs, &check);
                s.spawn(move || {
                    svgs.iter()
                        .skip(k)
                        .step_by(2)
                        .flat_map(|p| check(p, k))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().unwrap())
            .collect()
    });
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // One colour per event family across every drawing of the build,
    // Graphviz's and sctc's own (it once depended on each picture's order).
    let mut colour_of: std::collections::BTreeMap<String, (String, String)> = Default::default();
    let mut edges_seen = 0;
    for svg_path in &svgs {
        let name = svg_path.file_name().unwrap().to_string_lossy().into_owned();
        let svg = std::fs::read_to_string(svg_path).unwrap();
        for (label, colour) in edge_colours(&svg) {
            if label.contains(", ") {
                continue; // several families on one edge: the neutral colour
            }
            edges_seen += 1;
            let family = sctc::emit::palette::family_name(&label);
            let (first, where_) = colour_of
                .entry(family.clone())
                .or_insert((colour.clone(), name.clone()));
            assert_eq!(
                *first, colour,
                "{family} is {first} in {where_} but {colour} in {name}"
            );
        }
    }
    assert!(edges_seen > 100 && colour_of.len() >= 6, "{colour_of:?}");
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_dir_all(&ocr_dir);
}

/// The team's picture and distance plot of tests/it/formations/pair.sct's
/// run, as `sctc simulate` writes them: their text is drawn, and OCR reads
/// the title, the axis labels and the legend's words.
#[test]
fn a_team_runs_pictures_have_legible_titles_axes_and_legends() {
    let out = scratch().with_extension("team");
    std::fs::create_dir_all(&out).unwrap();
    let spec = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/it/formations/pair.sct");
    let (code, _, err) = crate::common::sctc(
        &[
            "simulate",
            spec.to_str().unwrap(),
            "-o",
            out.join("v").to_str().unwrap(),
        ],
        &out,
    );
    assert_eq!(code, 0, "{err}");
    let fonts = Fonts::bundled();
    let tesseract = crate::system_tools::optional("tesseract", "tesseract-ocr");
    if tesseract.is_none() {
        eprintln!(
            "\n*** SKIPPING the OCR half of a_team_runs_pictures_have_legible_titles_axes_and_legends: \
             `tesseract` is not installed (apt-get install tesseract-ocr; CI installs it). ***\n"
        );
    }
    // (picture, what OCR must read: the title's, the x axis label's and the
    // legend's words; then the y axis label's, read turned a quarter)
    for (stem, want, y_axis) in [
        (
            "trajectory",
            &[
                "team",
                "leader",
                "frame",
                "x (m)",
                "place",
                "start",
                "partition",
                "goal",
            ][..],
            "y (m)",
        ),
        (
            "distance",
            &["distance", "follower", "place", "t (s)", "ring"][..],
            // "|x| (m)": tesseract takes the bars for brackets.
            "(m)",
        ),
    ] {
        let svg = std::fs::read_to_string(out.join(format!("v/{stem}.svg"))).unwrap();
        let png = std::fs::read(out.join(format!("v/{stem}.png"))).unwrap();
        let chars: usize = texts(&svg).iter().map(|t| t.trim().chars().count()).sum();
        let ink = differing(&png, &svg_to_png(&without_text(&svg), &fonts).unwrap());
        assert!(
            ink >= 3 * chars,
            "{stem}: {ink} pixels for {chars} characters"
        );
        if let Some(t) = &tesseract {
            let read = ocr(t, &png, &out.join(format!("ocr-{stem}")));
            // Spaces aside: tesseract reads "t (s)" as "t(s)".
            let squeeze = |t: &str| t.replace(char::is_whitespace, "");
            let read = squeeze(&read);
            let missed: Vec<&&str> = want
                .iter()
                .filter(|w| !read.contains(&squeeze(w)))
                .collect();
            assert!(
                missed.is_empty(),
                "{stem}: OCR missed {missed:?} in {read:?}"
            );
            let turned = ocr_turned(t, &png, &out.join(format!("ocr-{stem}-turned")), true);
            assert!(
                squeeze(&turned).contains(&squeeze(y_axis)),
                "{stem}: OCR missed {y_axis:?} in {turned:?}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&out);
}
