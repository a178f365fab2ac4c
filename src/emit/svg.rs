//! SVG drawings of DOT graphs: Graphviz's `dot` when it is installed (the
//! best layout), otherwise the pure-Rust `layout-rs` renderer, so `sctc
//! build` produces pictures on a fresh machine too.

use std::io::Write as _;
use std::process::{Command, Stdio};

/// Renders with Graphviz when `dot` runs, otherwise with layout-rs.
pub fn render(dot: &str) -> String {
    render_graphviz(dot).unwrap_or_else(|| render_layout_rs(dot))
}

/// Runs `dot -Tsvg`; `None` when Graphviz is missing or fails.
pub fn render_graphviz(dot: &str) -> Option<String> {
    let mut child = Command::new("dot")
        .arg("-Tsvg")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .ok()?;
    child.stdin.take()?.write_all(dot.as_bytes()).ok()?;
    let out = child.wait_with_output().ok()?;
    if !out.status.success() {
        return None;
    }
    String::from_utf8(out.stdout).ok()
}

/// Lays the graph out with layout-rs. Its layout code asserts on inputs it
/// cannot handle; such a failure yields an SVG that says so instead of
/// taking the whole build down.
pub fn render_layout_rs(dot: &str) -> String {
    use layout::backends::svg::SVGWriter;
    use layout::gv::{DotParser, GraphBuilder};
    // layout-rs has no `point` shape; a small labelled box reads better
    // than the empty circle it would draw instead.
    let dot = dot.replace(
        "shape=\"point\" label=\"\"",
        "shape=\"box\" label=\"start\"",
    );
    let result = std::panic::catch_unwind(move || {
        let mut parser = DotParser::new(&dot);
        let graph = parser.process().ok()?;
        let mut builder = GraphBuilder::new();
        builder.visit_graph(&graph);
        let mut vg = builder.get();
        let mut svg = SVGWriter::new();
        vg.do_it(false, false, false, &mut svg);
        Some(svg.finalize())
    });
    match result {
        Ok(Some(svg)) => svg,
        _ => placeholder("this graph could not be laid out; render the .dot file with Graphviz"),
    }
}

fn placeholder(message: &str) -> String {
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"640\" height=\"40\"><text x=\"10\" y=\"25\" font-family=\"Helvetica\" font-size=\"14\">{}</text></svg>\n",
        message.replace('&', "&amp;").replace('<', "&lt;")
    )
}
