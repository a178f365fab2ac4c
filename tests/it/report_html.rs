//! report.html in a real browser: headless Chromium (installed by
//! .ci/run) loads the page from disk. The page must load with no console
//! message at all (errors, CSP violations from any attempted fetch), make
//! no resource request, hold every section, show a region's certificates
//! when linked, and render to a screenshot that is not blank.

use std::path::{Path, PathBuf};
use std::process::Command;

fn chromium(name: &str, args: &[&str], url: &str) -> (String, String) {
    let chromium = crate::system_tools::require("chromium", "chromium");
    let profile = std::env::temp_dir().join(format!("sctc-chromium-{name}-{}", std::process::id()));
    let o = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--no-first-run",
            "--disable-extensions",
            "--disable-sync",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(args)
        .arg(url)
        .output()
        .expect("run chromium");
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// specs/formation.sct's report.html, built once for the tests that open
/// it in the browser (each build runs every check and scenario).
fn formation_report() -> PathBuf {
    static PAGE: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    PAGE.get_or_init(|| built_from("formation", "specs/formation.sct"))
        .clone()
}

fn built_from(name: &str, spec: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sctc-html-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join(spec);
    let o = crate::common::sctc_command()
        .args(["build", spec.to_str().unwrap(), "-o", d.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    d.join("report.html")
}

#[test]
fn report_loads_in_chromium_with_every_section_and_no_network() {
    let page = formation_report();
    let html = std::fs::read_to_string(&page).unwrap();
    // Self-contained: nothing refers outside the file.
    for bad in ["src=\"http", "href=\"http", "<link", "@import", "url(http"] {
        assert!(!html.contains(bad), "{bad}");
    }
    let url = format!("file://{}#region-R%5B2%2C1%5D", page.display());
    let (dom, log) = chromium("load", &["--dump-dom"], &url);
    let console: Vec<&str> = log.lines().filter(|l| l.contains(":CONSOLE")).collect();
    assert!(console.is_empty(), "console messages: {console:#?}");
    assert!(
        dom.contains("data-ready=\"yes\""),
        "the script did not finish"
    );
    assert!(
        dom.contains("data-resources=\"0\""),
        "resource requests made"
    );
    for id in ["summary", "checks", "design", "automata", "simulations"] {
        assert!(dom.contains(&format!("<section id=\"{id}\"")), "{id}");
    }
    for a in ["G", "G_L", "G_cl", "G_clL", "H", "S_f", "S_Ca", "S"] {
        assert!(dom.contains(&format!("id=\"automaton-{a}\"")), "{a}");
    }
    for s in ["fig23", "fig26"] {
        assert!(dom.contains(&format!("id=\"scenario-{s}\"")), "{s}");
        assert!(
            dom.contains(&format!("id=\"scenario-{s}-events\"")),
            "{s} log"
        );
    }
    // The linked region's certificates, rendered by the page's script.
    assert!(dom.contains("<h3>R[2,1]</h3>"), "certificate panel");
    assert!(
        dom.contains("0.500 certified, 0.707 sampled"),
        "loose bound shown"
    );
    // Transition tables hold every row.
    assert!(dom.contains("<td>d[1,1]</td><td class=\"unc\">O[1,1]</td><td>R[1,1]</td>"));
}

#[test]
fn report_screenshot_is_not_blank() {
    let page = formation_report();
    let shot = page.with_file_name("shot.png");
    let (_, log) = chromium(
        "shot",
        &[
            "--hide-scrollbars",
            "--window-size=1280,1600",
            &format!("--screenshot={}", shot.display()),
        ],
        &format!("file://{}", page.display()),
    );
    let png = std::fs::read(&shot).unwrap_or_else(|e| panic!("no screenshot ({e}): {log}"));
    let pixmap = resvg::tiny_skia::Pixmap::decode_png(&png).unwrap();
    assert_eq!((pixmap.width(), pixmap.height()), (1280, 1600));
    // Count distinct colours and non-background pixels.
    let px = pixmap.pixels();
    let mut colours = std::collections::BTreeSet::new();
    let mut dark = 0usize;
    for p in px {
        let c = p.demultiply();
        colours.insert((c.red(), c.green(), c.blue()));
        if u16::from(c.red()) + u16::from(c.green()) + u16::from(c.blue()) < 300 {
            dark += 1;
        }
    }
    assert!(colours.len() > 50, "{} colours", colours.len());
    // Text, lines and the header bar: well over 1% of the pixels are dark.
    assert!(dark > px.len() / 100, "{dark} dark pixels");
}

#[test]
fn a_report_without_design_or_scenarios_loads_cleanly() {
    let page = built_from("plain", "specs/small_factory.sct");
    let (dom, log) = chromium(
        "plain",
        &["--dump-dom"],
        &format!("file://{}", page.display()),
    );
    let console: Vec<&str> = log.lines().filter(|l| l.contains(":CONSOLE")).collect();
    assert!(console.is_empty(), "console messages: {console:#?}");
    assert!(dom.contains("data-ready=\"yes\"") && dom.contains("data-resources=\"0\""));
    assert!(dom.contains("<section id=\"automata\"") && !dom.contains("<section id=\"design\""));
    assert!(dom.contains("id=\"automaton-SUPER\""));
}

#[test]
fn a_failed_check_shows_its_counterexample_events_as_links() {
    let file = sctc::diagnostics::SourceFile::new(
        "fail.sct",
        format!("{}check nonblocking(H);\n", crate::common::FAIL_SCT),
    );
    let out = sctc::driver::build(&file, &sctc::driver::BuildOptions::default()).unwrap();
    let html = String::from_utf8(out.files["report.html"].clone()).unwrap();
    assert!(html.contains("<td class=\"fail\">FAILS</td>"), "{html}");
    // The uncontrollable event stands apart; a state of H's table links to
    // it, the product's pair state (in no table) stays text.
    // The event's link is underlined in its family's colour, the one it
    // has in every drawing of the build.
    let palette = sctc::emit::palette::Palette::new(
        sctc::driver::elaborate(&file)
            .unwrap()
            .automata
            .iter()
            .map(|m| m.automaton.alphabet()),
    );
    let colour = palette.event_colour("u");
    assert!(
        html.contains(&format!("then <span class=\"unc\"><a class=\"ev\" href=\"#automata\" data-name=\"u\" style=\"border-bottom-color:{colour}\">u</a></span> <span class=\"state\">(state (1, 1))</span>")),
        "{html}"
    );
    assert!(
        html.contains("<span class=\"state\">(state <a class=\"ev\" href=\"#automata\" data-name=\"1\">1</a>)</span>"),
        "{html}"
    );
    for e in ["a", "u"] {
        assert!(
            html.contains(&format!(
                "<a class=\"ev\" href=\"#automata\" data-name=\"{e}\" style=\"border-bottom-color:{}\">{e}</a>",
                palette.event_colour(e)
            )),
            "{e}"
        );
    }
}

#[test]
fn the_tables_filter_in_the_browser() {
    let page = formation_report();
    let url = format!("file://{}#filter-Cr_minus", page.display());
    let (dom, log) = chromium("filter", &["--dump-dom"], &url);
    assert!(!log.contains(":CONSOLE"), "{log}");
    // G has 36 Cr_minus transitions (rings 2 to 4) among its 264.
    assert!(
        dom.contains("id=\"automaton-G-table-count\">36 of 264 rows<"),
        "G's filter count"
    );
    let g_table = dom.split("id=\"automaton-G-table\"").nth(1).unwrap();
    let g_table = g_table.split("</table>").next().unwrap();
    let shown = g_table.matches("<tr>").count();
    let hidden = g_table.matches("<tr class=\"hidden\">").count();
    assert_eq!(
        (shown, hidden),
        (1 + 36, 264 - 36),
        "header row + matches shown"
    );
}
