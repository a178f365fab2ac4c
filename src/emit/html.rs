//! `report.html`: the whole build in one self-contained page that opens
//! from disk in any browser — no network, no external scripts, fonts or
//! styles (a Content-Security-Policy forbids every fetch, so a slip would
//! show as a console error, which the browser test rejects).
//!
//! Sections: summary, checks (verdicts, counterexamples whose events link
//! to the transition tables), the design map (inline SVG; clicking a region
//! shows its certificates), every automaton (its drawing and a searchable
//! transition table) and every simulation (plots and event log). Drawings
//! other than the design map are `data:` images, so their SVG ids cannot
//! clash with each other.

use crate::emit::diagram::esc;
use crate::emit::palette::Palette;
use crate::emit::report::CheckReport;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// The event log of one run, as `events.csv` text, by scenario name.
pub type EventLogs = BTreeMap<String, Vec<crate::emit::sim::EventRow>>;

const STYLE: &str = r#"
body{font-family:Helvetica,Arial,sans-serif;margin:0;color:#1f2933;background:#fafbfc}
header{background:#1f2933;color:#fff;padding:14px 24px}
header h1{margin:0;font-size:22px}
nav{position:sticky;top:0;background:#e4e7eb;padding:8px 24px;z-index:2}
nav a{margin-right:18px;color:#1f2933;font-weight:bold;text-decoration:none}
main{padding:0 24px 40px}
section{margin-top:28px}
h2{border-bottom:2px solid #9aa5b1;padding-bottom:4px}
table{border-collapse:collapse;margin:8px 0;font-size:14px;background:#fff}
th,td{border:1px solid #cbd2d9;padding:3px 8px;text-align:left;vertical-align:top}
th{background:#f0f4f8}
.pass{color:#0b6e4f;font-weight:bold}.fail{color:#b00020;font-weight:bold}
.unc{color:#b45309}
img.drawing{max-width:100%;border:1px solid #cbd2d9;background:#fff}
.design{display:flex;gap:16px;align-items:flex-start;flex-wrap:wrap}
.design svg{max-width:100%;height:auto;border:1px solid #cbd2d9}
.design .region{cursor:pointer}
#cert-panel{min-width:320px;max-width:520px;font-size:14px}
input.search{padding:4px;width:280px;margin:6px 0}
a.ev{color:#0057b8;text-decoration:none;border-bottom:3px solid #1f2933}
details{margin:6px 0}
.hidden{display:none}
"#;

const SCRIPT: &str = r#"
function filterTable(input){
  var q=input.value.toLowerCase();
  var rows=document.querySelectorAll('#'+input.dataset.table+' tbody tr');
  var shown=0;
  rows.forEach(function(r){var hit=r.textContent.toLowerCase().indexOf(q)>=0;r.classList.toggle('hidden',!hit);if(hit)shown++;});
  var c=document.getElementById(input.dataset.table+'-count');
  if(c)c.textContent=shown+' of '+rows.length+' rows';
}
document.querySelectorAll('input.search').forEach(function(i){i.addEventListener('input',function(){filterTable(i);});});
document.querySelectorAll('a.ev').forEach(function(a){a.addEventListener('click',function(){
  document.querySelectorAll('input.search').forEach(function(i){i.value=a.dataset.name;filterTable(i);
    var d=i.closest('details');if(d&&d.querySelectorAll('tbody tr:not(.hidden)').length>0)d.open=true;});
});});
var certs=JSON.parse(document.getElementById('certificates').textContent);
function showRegion(name){
  var panel=document.getElementById('cert-panel');
  var mine=certs.filter(function(c){return c.region===name;});
  var h='<h3>'+name+'</h3>';
  if(mine.length===0){h+='<p>No certificate (outside the design).</p>';}
  mine.forEach(function(c){
    h+='<table><tr><th colspan="2">'+c.label+(c.feasible?'':' (infeasible)')+'</th></tr>';
    h+='<tr><td>vertex velocities (m/s)</td><td>'+c.vertex_velocities_m_per_s.map(function(v){return '('+v[0].toFixed(3)+', '+v[1].toFixed(3)+')';}).join('<br>')+'</td></tr>';
    h+='<tr><td>normal margins (m/s)</td><td>'+c.normal_margins_m_per_s.map(function(v){return v.toFixed(3);}).join(', ')+'</td></tr>';
    h+='<tr><td>max speed (m/s)</td><td>'+c.max_speed_m_per_s.toFixed(3)+'</td></tr>';
    if(c.min_exit_speed_m_per_s!==null)h+='<tr><td>min exit speed (m/s)</td><td>'+c.min_exit_speed_m_per_s.toFixed(3)+' certified, '+(c.sampled_check.worst_exit_speed_m_per_s===null?'-':c.sampled_check.worst_exit_speed_m_per_s.toFixed(3))+' sampled</td></tr>';
    if(c.exit_time_bound_s!==null)h+='<tr><td>exit-time bound (s)</td><td>'+c.exit_time_bound_s.toFixed(2)+'</td></tr>';
    h+='<tr><td>sampled check</td><td>'+(c.sampled_check.agreed?'agrees':'DISAGREES')+' ('+c.sampled_check.samples+' samples)</td></tr>';
    c.loose_bounds.forEach(function(l){h+='<tr><td>loose bound</td><td>'+l+'</td></tr>';});
    h+='</table>';
  });
  panel.innerHTML=h;
}
document.querySelectorAll('.design .region').forEach(function(g){g.addEventListener('click',function(){showRegion(g.dataset.region);});});
// A link such as report.html#region-R[2,1] opens that region's certificates.
var hash=decodeURIComponent(location.hash||'');
if(hash.indexOf('#region-')===0)showRegion(hash.slice(8));
// report.html#filter-TEXT filters every table, as clicking an event does.
if(hash.indexOf('#filter-')===0)document.querySelectorAll('input.search').forEach(function(i){i.value=hash.slice(8);filterTable(i);});
document.body.dataset.resources=String(performance.getEntriesByType('resource').length);
document.body.dataset.ready='yes';
"#;

/// RFC 4648 base64, for `data:` URLs.
fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(A[(n >> (18 - 6 * k)) as usize & 63] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

fn img(files: &BTreeMap<String, Vec<u8>>, name: &str, alt: &str) -> String {
    match files.get(name) {
        Some(svg) => format!(
            "<img class=\"drawing\" alt=\"{}\" src=\"data:image/svg+xml;base64,{}\">",
            esc(alt),
            base64(svg)
        ),
        None => format!("<p>(no drawing: {} was not made)</p>", esc(name)),
    }
}

/// An anchor id from a name (automaton and scenario names are identifiers).
fn anchor(kind: &str, name: &str) -> String {
    let clean: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '-'
            }
        })
        .collect();
    format!("{kind}-{clean}")
}

/// A list of state names, cut after 12 with a count of the rest (the
/// table has them all).
fn short_list(names: &[String]) -> String {
    if names.len() <= 12 {
        return names.join(", ");
    }
    format!("{}, … ({} in all)", names[..12].join(", "), names.len())
}

/// The page. `files` are the build's other outputs (the drawings are
/// taken from there), `logs` each run's event log, `palette` the build's
/// event colours: an event's link is underlined in the colour its family
/// has in every drawing.
pub fn report_html(
    report: &CheckReport,
    files: &BTreeMap<String, Vec<u8>>,
    logs: &EventLogs,
    palette: &Palette,
) -> String {
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; img-src data:; style-src 'unsafe-inline'; script-src 'unsafe-inline'\">\n<title>{} — sctc report</title>\n<style>{STYLE}</style></head><body>\n",
        esc(&report.system)
    );
    let _ = writeln!(
        h,
        "<header><h1>{} — sctc {}</h1></header>",
        esc(&report.system),
        env!("CARGO_PKG_VERSION")
    );
    h.push_str("<nav><a href=\"#summary\">Summary</a><a href=\"#checks\">Checks</a>");
    if report.design.is_some() {
        h.push_str("<a href=\"#design\">Design</a>");
    }
    h.push_str("<a href=\"#automata\">Automata</a>");
    if !report.simulations.is_empty() {
        h.push_str("<a href=\"#simulations\">Simulations</a>");
    }
    h.push_str("</nav><main>\n");
    // Summary.
    let failed = report.checks.iter().filter(|c| !c.passed).count();
    let _ = writeln!(
        h,
        "<section id=\"summary\"><h2>Summary</h2><p>{} automata, {} checks: <span class=\"{}\">{} passed, {} failed</span>; {} simulated scenarios.</p>",
        report.automata.len(),
        report.checks.len(),
        if failed == 0 { "pass" } else { "fail" },
        report.checks.len() - failed,
        failed,
        report.simulations.len()
    );
    if let Some(d) = &report.design {
        let _ = writeln!(
            h,
            "<p>Design: {} rings × {} sectors, horizon {} m, {}; {} certificates.</p>",
            d.rings,
            d.sectors,
            d.radii.last().copied().unwrap_or(0.0),
            esc(&d.bound),
            d.certificates.len()
        );
    }
    h.push_str("<table><thead><tr><th>automaton</th><th>kind</th><th>states</th><th>transitions</th><th>events</th><th>origin</th></tr></thead><tbody>\n");
    for a in &report.automata {
        let _ = writeln!(
            h,
            "<tr><td><a href=\"#{}\">{}</a></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            anchor("automaton", &a.name),
            esc(&a.name),
            esc(&a.kind),
            a.states,
            a.transitions,
            a.events.len(),
            esc(&a.origin)
        );
    }
    h.push_str("</tbody></table>\n");
    for n in &report.notes {
        let _ = writeln!(h, "<p>Note: {}</p>", esc(n));
    }
    h.push_str("</section>\n");
    // Checks.
    h.push_str("<section id=\"checks\"><h2>Checks</h2><table><thead><tr><th>line</th><th>check</th><th>verdict</th><th>detail</th><th>counterexample</th></tr></thead><tbody>\n");
    let known_events: std::collections::BTreeSet<&str> = report
        .automata
        .iter()
        .flat_map(|a| a.events.iter().map(|e| e.name.as_str()))
        .collect();
    // States that appear in some transition table: a counterexample's state
    // links to them (the click filters the tables by its name, as an
    // event's does). A product's state, in no table, stays text.
    let known_states: std::collections::BTreeSet<&str> = report
        .automata
        .iter()
        .flat_map(|a| {
            a.transition_table
                .iter()
                .flat_map(|t| [t.source.as_str(), t.target.as_str()])
        })
        .collect();
    for c in &report.checks {
        // Built from the structured counterexample: each event (of the
        // string, the uncontrollable event, the cycle) and the state link to
        // the automata section when some automaton of the report has them.
        let link = |name: &str| {
            if known_events.contains(name) {
                format!(
                    "<a class=\"ev\" href=\"#automata\" data-name=\"{0}\" style=\"border-bottom-color:{1}\">{0}</a>",
                    esc(name),
                    palette.event_colour(name)
                )
            } else {
                esc(name)
            }
        };
        let cex = c.counterexample.as_ref().map_or(String::new(), |cx| {
            let names = cx.names();
            let mut t = if names.is_empty() {
                "ε".to_string()
            } else {
                names.iter().map(|n| link(n)).collect::<Vec<_>>().join(" ")
            };
            if let Some(u) = cx.uncontrollable_name() {
                t.push_str(&format!(" then <span class=\"unc\">{}</span>", link(u)));
            }
            if let Some(cy) = cx.cycle_names() {
                let cy: Vec<String> = cy.iter().map(|n| link(n)).collect();
                t.push_str(&format!(" then forever {}", cy.join(" ")));
            }
            if let Some(x) = &cx.state {
                let x = if known_states.contains(x.as_str()) {
                    format!(
                        "<a class=\"ev\" href=\"#automata\" data-name=\"{0}\">{0}</a>",
                        esc(x)
                    )
                } else {
                    esc(x)
                };
                t.push_str(&format!(" <span class=\"state\">(state {x})</span>"));
            }
            t
        });
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td class=\"{}\">{}</td><td>{}</td><td>{}</td></tr>",
            c.line,
            esc(&c.name),
            if c.passed { "pass" } else { "fail" },
            if c.passed { "holds" } else { "FAILS" },
            esc(&c.detail),
            cex
        );
    }
    h.push_str("</tbody></table></section>\n");
    // Design.
    let certs_json = report
        .design
        .as_ref()
        .map(|d| serde_json::to_string(&d.certificates).unwrap_or_else(|_| "[]".into()))
        .unwrap_or_else(|| "[]".into());
    if report.design.is_some() {
        h.push_str("<section id=\"design\"><h2>Design</h2><p>Each region shows the field of the controller the supervisor commands there; hover for a summary, click for its certificates.</p><div class=\"design\">");
        match files.get("design.svg") {
            Some(svg) => {
                let svg = String::from_utf8_lossy(svg);
                h.push_str(svg.trim());
            }
            None => h.push_str("<p>(no design map)</p>"),
        }
        h.push_str("<div id=\"cert-panel\"><p>Click a region.</p></div></div></section>\n");
    }
    // The certificates for the panel; `<` escaped so no `</script>` can occur.
    let _ = writeln!(
        h,
        "<script type=\"application/json\" id=\"certificates\">{}</script>",
        certs_json.replace('<', "\\u003c")
    );
    // Automata.
    h.push_str("<section id=\"automata\"><h2>Automata</h2>\n");
    for a in &report.automata {
        let id = anchor("automaton", &a.name);
        let _ = writeln!(
            h,
            "<h3 id=\"{id}\">{} <small>({}, {} states, {} transitions)</small></h3><p>initial: {}<br>marked: {}</p>",
            esc(&a.name),
            esc(&a.kind),
            a.states,
            a.transitions,
            esc(&short_list(&a.initial)),
            esc(&short_list(&a.marked))
        );
        h.push_str(&img(files, &format!("{}.svg", a.name), &a.name));
        if a.transition_table_omitted {
            // Too many rows to read: say where every transition is.
            let gen_file = format!("{}.gen", a.name);
            let also = if files.contains_key(&gen_file) {
                format!(" and in <code>{}</code>", esc(&gen_file))
            } else {
                String::new()
            };
            let _ = writeln!(
                h,
                "<p>transition table omitted ({} transitions, more than the report lists): <code>sctc show SPEC {} --format csv</code> prints every transition{also}</p>",
                a.transitions,
                esc(&a.name)
            );
        }
        if a.transition_table.is_empty() {
            continue;
        }
        let table = format!("{id}-table");
        let _ = writeln!(
            h,
            "<details><summary>transition table ({} rows)</summary><input class=\"search\" type=\"search\" placeholder=\"filter: state or event\" data-table=\"{table}\"> <span id=\"{table}-count\"></span><table id=\"{table}\"><thead><tr><th>source</th><th>event</th><th>target</th></tr></thead><tbody>",
            a.transition_table.len()
        );
        for t in &a.transition_table {
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td{}>{}</td><td>{}</td></tr>",
                esc(&t.source),
                if t.controllable { "" } else { " class=\"unc\"" },
                esc(&t.event),
                esc(&t.target)
            );
        }
        h.push_str("</tbody></table></details>\n");
    }
    h.push_str("</section>\n");
    // Simulations.
    if !report.simulations.is_empty() {
        h.push_str("<section id=\"simulations\"><h2>Simulations</h2>\n");
        if files.contains_key("scenarios.svg") {
            h.push_str("<h3>All scenarios</h3>");
            h.push_str(&img(files, "scenarios.svg", "all scenarios"));
        }
        for s in &report.simulations {
            let id = anchor("scenario", &s.scenario);
            let team = s.followers.len() > 1;
            let _ = writeln!(
                h,
                "<h3 id=\"{id}\">{} <small>(supervisor {}{})</small></h3><p class=\"{}\">{}</p>",
                esc(&s.scenario),
                esc(&s.supervisor),
                if team {
                    format!(", {} followers", s.followers.len())
                } else {
                    String::new()
                },
                if s.clean { "pass" } else { "fail" },
                if s.clean {
                    "no problems, every follower in ring 1 at the end".to_string()
                } else {
                    format!("{} problems", s.problems.len())
                }
            );
            let _ = writeln!(
                h,
                "<table><thead><tr><th>follower</th><th>start (m)</th><th>end</th><th>reached ring 1</th><th>max speed</th><th>closest to the leader</th><th>regions visited</th></tr></thead><tbody>"
            );
            for f in &s.followers {
                let _ = writeln!(
                    h,
                    "<tr><td>{}</td><td>({:.3}, {:.3}) in {}</td><td>t = {:.2} s in {}, {:.3} m from its place</td><td>{}</td><td>{:.3} m/s</td><td>{}</td><td>{}</td></tr>",
                    esc(&f.follower),
                    f.start[0],
                    f.start[1],
                    esc(&f.start_region),
                    s.end_time,
                    esc(&f.final_region),
                    f.final_distance,
                    f.reached_ring1_at
                        .map_or("never".to_string(), |t| format!("at t = {t:.2} s")),
                    f.max_speed,
                    f.min_leader_distance
                        .map_or("no leader".to_string(), |d| format!("{d:.3} m")),
                    esc(&f.regions_visited.join(" → "))
                );
            }
            h.push_str("</tbody></table>\n");
            if let Some(p) = &s.closest_pair {
                let _ = writeln!(
                    h,
                    "<p>Closest pair: {} and {}, {:.3} m apart at t = {:.2} s (d_min = {} m).</p>",
                    esc(&p.followers[0]),
                    esc(&p.followers[1]),
                    p.distance,
                    p.t,
                    s.d_min
                );
            }
            for p in &s.problems {
                let who = p
                    .follower
                    .as_deref()
                    .map_or(String::new(), |f| format!("{f}: "));
                let at = p
                    .region
                    .as_deref()
                    .map_or(String::new(), |r| format!(" in {r}"));
                let _ = writeln!(
                    h,
                    "<p class=\"fail\">{}t = {:.2} s{}: {}</p>",
                    esc(&who),
                    p.t,
                    esc(&at),
                    esc(&p.message)
                );
            }
            for plot in crate::driver::outputs::PLOTS {
                h.push_str(&img(files, &format!("{}_{plot}.svg", s.scenario), plot));
            }
            if let Some(log) = logs.get(&s.scenario) {
                let table = format!("{id}-events");
                let _ = writeln!(
                    h,
                    "<details><summary>event log ({} events)</summary><input class=\"search\" type=\"search\" placeholder=\"filter\" data-table=\"{table}\"> <span id=\"{table}-count\"></span><table id=\"{table}\"><thead><tr><th>t (s)</th><th>follower</th><th>event</th><th>region</th><th>command</th><th>plant state</th></tr></thead><tbody>",
                    log.len()
                );
                // The event and the command link to the transition tables.
                let link = |name: &str, shown: &str| {
                    if known_events.contains(name) {
                        format!(
                            "<td><a class=\"ev\" href=\"#automata\" data-name=\"{}\" style=\"border-bottom-color:{}\">{}</a></td>",
                            esc(name),
                            palette.event_colour(name),
                            esc(shown)
                        )
                    } else {
                        format!("<td>{}</td>", esc(shown))
                    }
                };
                for r in log {
                    let prefix = r.name.strip_suffix(r.event.as_str()).unwrap_or("");
                    let _ = writeln!(
                        h,
                        "<tr><td>{:.9}</td><td>{}</td>{}<td>{}</td>{}<td>{}</td></tr>",
                        r.t,
                        esc(&r.follower),
                        link(&r.name, &r.event),
                        esc(&r.region),
                        if r.command.is_empty() {
                            "<td></td>".to_string()
                        } else {
                            link(&format!("{prefix}{}", r.command), &r.command)
                        },
                        esc(&r.state)
                    );
                }
                h.push_str("</tbody></table></details>\n");
            }
        }
        h.push_str("</section>\n");
    }
    h.push_str("</main>\n");
    let _ = writeln!(h, "<script>{SCRIPT}</script></body></html>");
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648_vectors() {
        for (i, o) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(i.as_bytes()), o);
        }
    }
}
