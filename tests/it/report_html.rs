//! report.html in a real browser: headless Chromium (installed by
//! .ci/run) loads the page from disk. The page must load with no console
//! message at all (errors, CSP violations from any attempted fetch), make
//! no resource request, hold every section, show a region's certificates
//! when linked, draw its pictures at their natural size in frames that pan
//! and zoom, and render to a screenshot that is not blank.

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
    // Frames are rendered, and time given, so that the drawings in view
    // are made (lazily, as their frames come into view).
    let (dom, log) = chromium(
        "load",
        &[
            "--run-all-compositor-stages-before-draw",
            "--virtual-time-budget=5000",
            "--dump-dom",
        ],
        &url,
    );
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
    // The design map, near the top, was put into the page when its frame
    // came into view, with its regions; a drawing far down the page (the
    // last plot) is not made until a reader gets there.
    assert!(
        dom.contains("<g class=\"region\" data-region=\"R[2,1]\">"),
        "design map"
    );
    let last = dom
        .rsplit("<figure class=\"zoom\" data-name=\"")
        .next()
        .unwrap();
    assert!(last.starts_with("fig26_distance.svg"), "{}", &last[..40]);
    let img = last
        .split("<img")
        .nth(1)
        .unwrap()
        .split('>')
        .next()
        .unwrap();
    assert!(img.contains("data-svg=") && !img.contains("src="), "{img}");
    // Natural size: G's image keeps its own width in a frame at 1:1.
    let g = dom
        .split("<figure class=\"zoom\" data-name=\"G.svg\"")
        .nth(1)
        .expect("G's frame");
    let img = g.split("<img").nth(1).unwrap().split('>').next().unwrap();
    assert!(img.contains("width=\"1413\""), "{img}");
    assert!(g.contains("data-scale=\"1\""), "G's frame at 1:1");
}

#[test]
fn report_screenshot_is_not_blank() {
    let page = formation_report();
    let shot = page.with_file_name("shot.png");
    let (_, log) = chromium(
        "shot",
        &[
            "--hide-scrollbars",
            "--virtual-time-budget=5000",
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
    // Tables hold every row once written (hidden or not).
    assert!(dom.contains("<td>d[1,1]</td><td class=\"unc\">O[1,1]</td><td>R[1,1]</td>"));
}

/// Drives the pan and zoom of `name`'s frame in `page` the way a reader
/// does — Ctrl + wheel at a point, keys, a button, a drag — from a script
/// added to a copy of the page, and returns what the frame reported after
/// each step: `step=scale,x,y` and the frame's size.
fn zoom_probe(page: &Path, name: &str, tag: &str) -> String {
    let html = std::fs::read_to_string(page).unwrap();
    let probe = format!(
        r#"<script>(function(){{
var fig=document.querySelector('figure[data-name="{name}"]');
var v=fig&&fig.querySelector('.zoom-view');
var out=[];
if(!v){{document.body.dataset.probe='no frame';return;}}
function st(step){{out.push(step+'='+v.dataset.scale+','+v.dataset.x+','+v.dataset.y);}}
var r=v.getBoundingClientRect();
out.push('view='+v.clientWidth+','+v.clientHeight);
out.push('shown='+Math.round(v.firstElementChild.getBoundingClientRect().width)+',0,0');
st('start');
v.dispatchEvent(new WheelEvent('wheel',{{deltaY:-300,ctrlKey:true,clientX:r.left+200,clientY:r.top+100,bubbles:true,cancelable:true}}));
st('wheel');
v.dispatchEvent(new KeyboardEvent('keydown',{{key:'0',bubbles:true,cancelable:true}}));
st('reset');
v.dispatchEvent(new PointerEvent('pointerdown',{{button:0,clientX:r.left+500,clientY:r.top+300,pointerId:7,bubbles:true}}));
v.dispatchEvent(new PointerEvent('pointermove',{{clientX:r.left+400,clientY:r.top+250,pointerId:7,bubbles:true}}));
v.dispatchEvent(new PointerEvent('pointerup',{{clientX:r.left+400,clientY:r.top+250,pointerId:7,bubbles:true}}));
st('drag');
v.dispatchEvent(new KeyboardEvent('keydown',{{key:'ArrowRight',bubbles:true,cancelable:true}}));
st('right');
fig.querySelector('button[data-zoom="reset"]').click();
fig.querySelector('button[data-zoom="in"]').click();
st('button');
v.dispatchEvent(new KeyboardEvent('keydown',{{key:'f',bubbles:true,cancelable:true}}));
st('fit');
document.body.dataset.probe=out.join(' ');
}})();</script></body>"#
    );
    let probed = page.with_file_name(format!("probe-{tag}.html"));
    std::fs::write(&probed, html.replacen("</body>", &probe, 1)).unwrap();
    let (dom, log) = chromium(
        &format!("zoom-{tag}"),
        &["--window-size=1280,1000", "--dump-dom"],
        &format!("file://{}", probed.display()),
    );
    assert!(!log.contains(":CONSOLE"), "{log}");
    dom.split("data-probe=\"")
        .nth(1)
        .and_then(|p| p.split('"').next())
        .unwrap_or("no probe ran")
        .to_string()
}

/// What a frame showing a `w` × `h` picture must report after the steps
/// of [`zoom_probe`], or what it got wrong.
fn check_zoom(probe: &str, w: f64, h: f64) -> Result<(), String> {
    let get = |step: &str| -> Result<Vec<f64>, String> {
        let v = probe
            .split(' ')
            .find_map(|p| p.strip_prefix(&format!("{step}=")))
            .ok_or(format!("no {step} in `{probe}`"))?;
        v.split(',')
            .map(|x| {
                x.parse::<f64>()
                    .map_err(|_| format!("{step}: `{v}` in `{probe}`"))
            })
            .collect()
    };
    let view = get("view")?;
    let (vw, vh) = (view[0], view[1]);
    let near = |a: &[f64], b: [f64; 3], step: &str| {
        // The scale to its three decimals, the offsets to the pixel.
        let ok = a.len() == 3
            && (a[0] - b[0]).abs() <= 0.0015
            && (a[1] - b[1]).abs() <= 1.01
            && (a[2] - b[2]).abs() <= 1.01;
        if ok {
            Ok(())
        } else {
            Err(format!("{step}: {a:?}, expected {b:?} ({probe})"))
        }
    };
    // Natural size first; the wheel zooms about the cursor (200, 100).
    near(&get("start")?, [1.0, 0.0, 0.0], "start")?;
    // As wide as the picture, whatever the page's width.
    let shown = get("shown")?;
    if (shown[0] - w).abs() > 1.0 {
        return Err(format!("drawn {} px wide, not its natural {w}", shown[0]));
    }
    let k = 1.0015f64.powf(300.0);
    let k3 = (k * 1000.0).round() / 1000.0;
    near(
        &get("wheel")?,
        [k3, 200.0 - 200.0 * k, 100.0 - 100.0 * k],
        "wheel",
    )?;
    near(&get("reset")?, [1.0, 0.0, 0.0], "reset")?;
    // A drag by (-100, -50) moves the picture with the pointer; the right
    // arrow shows what lies to the right.
    near(&get("drag")?, [1.0, -100.0, -50.0], "drag")?;
    near(&get("right")?, [1.0, -180.0, -50.0], "right")?;
    // The button zooms about the frame's middle.
    let (cx, cy) = (vw / 2.0, vh / 2.0);
    near(
        &get("button")?,
        [1.25, cx - cx * 1.25, cy - cy * 1.25],
        "button",
    )?;
    // Fit: the whole picture in the frame.
    let fit = (vw / w).min(vh / h);
    near(
        &get("fit")?,
        [(fit * 1000.0).round() / 1000.0, 0.0, 0.0],
        "fit",
    )?;
    if vw >= w || vh >= h {
        return Err(format!(
            "{w} × {h} fits the {vw} × {vh} frame: nothing to pan"
        ));
    }
    Ok(())
}

#[test]
fn drawings_pan_and_zoom_at_their_natural_size() {
    let page = formation_report();
    // G_cl: 3805 × 3995 px, drawn on the partition.
    let probe = zoom_probe(&page, "G_cl.svg", "real");
    check_zoom(&probe, 3805.0, 3995.0).unwrap();
    // The same steps on the page without its pan and zoom script must be
    // caught: the check is not one that passes whatever the page does.
    let html = std::fs::read_to_string(&page).unwrap();
    let call = "document.querySelectorAll('figure.zoom').forEach(Zoom);";
    assert!(html.contains(call));
    let bare = page.with_file_name("bare.html");
    std::fs::write(&bare, html.replace(call, "")).unwrap();
    let probe = zoom_probe(&bare, "G_cl.svg", "bare");
    assert!(check_zoom(&probe, 3805.0, 3995.0).is_err(), "{probe}");
}

/// How long the page takes to open in Chromium, measured by the browser:
/// a wrapper page loads it in a 1280 × 900 frame and, in the frame's load
/// handler, forces the frame's layout and writes the time since the
/// frame's navigation started (in the frame's own clock) and its section
/// count into its own DOM, which `--dump-dom` prints once the wrapper has
/// loaded. The median of three loads, in milliseconds, and the sections.
fn open_time(page: &Path, name: &str) -> (f64, usize) {
    let wrapper = page.with_file_name(format!("open-{name}.html"));
    std::fs::write(
        &wrapper,
        format!(
            "<!doctype html><html><body><script>
const f = document.createElement('iframe');
f.style.width = '1280px'; f.style.height = '900px';
f.onload = () => {{
  const w = f.contentWindow, d = f.contentDocument;
  const laid = d.documentElement.getBoundingClientRect().height;
  const p = document.createElement('pre');
  p.textContent = 'OPEN ' + w.performance.now().toFixed(1) + ' ' + d.querySelectorAll('section').length + ' ' + (laid > 0 ? 1 : 0) + ' END';
  document.body.appendChild(p);
}};
f.src = {:?};
document.body.appendChild(f);
</script></body></html>",
            format!("file://{}", page.display())
        ),
    )
    .unwrap();
    let mut runs = Vec::new();
    for i in 0..3 {
        let (dom, log) = chromium(
            &format!("open-{name}-{i}"),
            &[
                // The wrapper reads the frame's timing: both are files.
                "--allow-file-access-from-files",
                "--timeout=20000",
                "--dump-dom",
            ],
            &format!("file://{}", wrapper.display()),
        );
        let line = dom
            .split("<pre>OPEN ")
            .nth(1)
            .and_then(|s| s.split(" END").next())
            .unwrap_or_else(|| panic!("no timing in the wrapper's DOM: {dom}\n{log}"));
        let v: Vec<f64> = line
            .split(' ')
            .map(|x| x.parse().unwrap_or_else(|_| panic!("{line:?}")))
            .collect();
        assert_eq!(v[2], 1.0, "{name}: the frame was not laid out");
        runs.push((v[0], v[1] as usize));
    }
    runs.sort_by(|a, b| a.0.total_cmp(&b.0));
    runs[1]
}

/// Issue 16: report.html at most 5 MB and open in Chromium in under 2 s,
/// for the paper's partition and a 30 × 60 one (14.1 MB before the
/// drawings and tables were made lazily). The time is the browser's own,
/// from navigation to the page loaded and laid out, of a page read from
/// disk; Chromium's start-up is not in it. An upper bound on a loaded
/// machine.
#[test]
fn reports_are_small_and_open_in_under_two_seconds() {
    let fine = built_from("fine", "tests/fixtures/formation_30x60.sct");
    for (name, page) in [("formation", formation_report()), ("fine", fine)] {
        let bytes = std::fs::metadata(&page).unwrap().len();
        assert!(bytes <= 5_000_000, "{name}: report.html is {bytes} bytes");
        let (open, sections) = open_time(&page, name);
        eprintln!("{name}: {bytes} bytes, open in {open:.0} ms");
        assert!(sections >= 4, "{name}: {sections} sections: not the report");
        assert!(open < 2000.0, "{name}: opened in {open} ms");
    }
}
