//! `report.html`: the whole build in one self-contained page that opens
//! from disk in any browser — no network, no external scripts, fonts or
//! styles (a Content-Security-Policy forbids every fetch, so a slip would
//! show as a console error, which the browser test rejects).
//!
//! Sections: summary, checks (verdicts, counterexamples whose events link
//! to the transition tables), the design map (inline SVG; clicking a region
//! shows its certificates), every automaton (its drawing and a searchable
//! transition table) and every simulation (plots and event log).
//!
//! Every picture is shown at its natural size in a frame that pans and
//! zooms (drag, Ctrl + wheel, buttons, keys), never shrunk to the page,
//! where a drawing of thousands of pixels would have unreadable labels.
//! The page opens fast at any size of build: the drawings' SVG texts sit
//! in data blocks (`<script type="image/svg+xml">`, never parsed as markup)
//! and become `blob:` images — each an SVG document of its own, so their
//! ids cannot clash — when their frame comes into view; the transition
//! tables and the certificates are compact JSON, made into rows and panels
//! when shown.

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
figure.zoom{margin:8px 0;border:1px solid #cbd2d9;background:#fff;max-width:100%;box-sizing:border-box}
.zoom-bar{display:flex;gap:4px;align-items:center;padding:3px 6px;background:#f0f4f8;border-bottom:1px solid #cbd2d9;font-size:13px}
.zoom-bar button{min-width:34px;font:inherit;padding:1px 6px;cursor:pointer}
.zoom-size{margin-left:auto;color:#52606d}
.zoom-view{position:relative;overflow:hidden;cursor:grab;touch-action:none}
.zoom-view:focus{outline:2px solid #0057b8;outline-offset:-2px}
.zoom-view.dragging{cursor:grabbing}
.zoom-view>img,.zoom-view>svg{position:absolute;left:0;top:0;transform-origin:0 0;max-width:none;user-select:none}
.design{display:flex;gap:16px;align-items:flex-start;flex-wrap:wrap}
.design figure.zoom{flex:1 1 600px;min-width:0}
.design .region{cursor:pointer}
#cert-panel{flex:0 0 320px;font-size:14px}
input.search{padding:4px;width:280px;margin:6px 0}
a.ev{color:#0057b8;text-decoration:none;border-bottom:3px solid #1f2933}
details{margin:6px 0}
.hidden{display:none}
"#;

const SCRIPT: &str = r#"
function esc(t){return String(t).replace(/&/g,'&amp;').replace(/</g,'&lt;').replace(/>/g,'&gt;').replace(/"/g,'&quot;');}
// Transition tables arrive as JSON and become rows when first shown or filtered.
function fillTable(id){
  var t=document.getElementById(id),src=document.getElementById(id+'-data');
  if(!t||!src||t.dataset.filled)return;
  var d=JSON.parse(src.textContent);
  var h=[];
  d.rows.forEach(function(r){var e=d.events[r[1]];
    h.push('<tr><td>'+esc(d.states[r[0]])+'</td><td'+(e[1]?'':' class="unc"')+'>'+esc(e[0])+'</td><td>'+esc(d.states[r[2]])+'</td></tr>');});
  t.tBodies[0].innerHTML=h.join('');
  t.dataset.filled='yes';
}
function filterTable(input){
  fillTable(input.dataset.table);
  var q=input.value.toLowerCase();
  var rows=document.querySelectorAll('#'+input.dataset.table+' tbody tr');
  var shown=0;
  rows.forEach(function(r){var hit=r.textContent.toLowerCase().indexOf(q)>=0;r.classList.toggle('hidden',!hit);if(hit)shown++;});
  var c=document.getElementById(input.dataset.table+'-count');
  if(c)c.textContent=shown+' of '+rows.length+' rows';
}
document.querySelectorAll('details[data-table]').forEach(function(d){d.addEventListener('toggle',function(){if(d.open)fillTable(d.dataset.table);});});
document.querySelectorAll('input.search').forEach(function(i){i.addEventListener('input',function(){filterTable(i);});});
document.querySelectorAll('a.ev').forEach(function(a){a.addEventListener('click',function(){
  document.querySelectorAll('input.search').forEach(function(i){i.value=a.dataset.name;filterTable(i);
    var d=i.closest('details');if(d&&d.querySelectorAll('tbody tr:not(.hidden)').length>0)d.open=true;});
});});
// Drawings at their natural size in a frame: drag to pan, Ctrl + wheel (or
// the wheel once the frame is selected) and + and - to zoom, the arrow keys
// to pan, 0 for the natural size, f to fit the frame.
function Zoom(fig){
  var view=fig.querySelector('.zoom-view');
  var w=+fig.dataset.w,h=+fig.dataset.h,s=1,x=0,y=0,moved=0,drag=null;
  var level=fig.querySelector('.zoom-level');
  function clamp(){
    var vw=view.clientWidth,vh=view.clientHeight,iw=w*s,ih=h*s;
    x=iw<=vw?0:Math.min(0,Math.max(vw-iw,x));
    y=ih<=vh?0:Math.min(0,Math.max(vh-ih,y));
  }
  function show(){
    clamp();
    var item=view.firstElementChild;
    if(item)item.style.transform='translate('+x+'px,'+y+'px) scale('+s+')';
    view.dataset.scale=String(Math.round(s*1000)/1000);
    view.dataset.x=String(Math.round(x));view.dataset.y=String(Math.round(y));
    if(level)level.textContent=Math.round(s*100)+'%';
  }
  function zoomAt(f,cx,cy){
    var fit=Math.min(view.clientWidth/w,view.clientHeight/h,1);
    var n=Math.min(8,Math.max(Math.min(0.05,fit),s*f));
    x=cx-(cx-x)*n/s;y=cy-(cy-y)*n/s;s=n;show();
  }
  function centre(f){zoomAt(f,view.clientWidth/2,view.clientHeight/2);}
  var acts={'in':function(){centre(1.25);},'out':function(){centre(0.8);},
    'reset':function(){s=1;x=0;y=0;show();},
    'fit':function(){s=Math.min(view.clientWidth/w,view.clientHeight/h);x=0;y=0;show();}};
  fig.querySelectorAll('button[data-zoom]').forEach(function(b){b.addEventListener('click',function(){acts[b.dataset.zoom]();});});
  view.addEventListener('wheel',function(e){
    if(!(e.ctrlKey||e.metaKey||document.activeElement===view))return;
    e.preventDefault();
    var r=view.getBoundingClientRect();
    zoomAt(Math.pow(1.0015,-e.deltaY),e.clientX-r.left,e.clientY-r.top);
  },{passive:false});
  view.addEventListener('keydown',function(e){
    var k=e.key,pan={ArrowLeft:[80,0],ArrowRight:[-80,0],ArrowUp:[0,80],ArrowDown:[0,-80]}[k];
    if(pan){x+=pan[0];y+=pan[1];show();}
    else if(k==='+'||k==='=')acts['in']();
    else if(k==='-'||k==='_')acts.out();
    else if(k==='0')acts.reset();
    else if(k==='f')acts.fit();
    else return;
    e.preventDefault();
  });
  view.addEventListener('pointerdown',function(e){
    if(e.button!==0)return;
    drag={px:e.clientX,py:e.clientY,x:x,y:y};moved=0;
    try{view.setPointerCapture(e.pointerId);}catch(err){}
    view.classList.add('dragging');
  });
  view.addEventListener('pointermove',function(e){
    if(!drag)return;
    var dx=e.clientX-drag.px,dy=e.clientY-drag.py;
    moved=Math.max(moved,Math.abs(dx)+Math.abs(dy));
    x=drag.x+dx;y=drag.y+dy;show();
  });
  function end(){drag=null;view.classList.remove('dragging');}
  view.addEventListener('pointerup',end);view.addEventListener('pointercancel',end);
  // A drag is not a click on what lies under it (a region of the design map).
  view.addEventListener('click',function(e){if(moved>4){e.stopPropagation();e.preventDefault();}moved=0;},true);
  window.addEventListener('resize',show);
  view.addEventListener('drawn',show);
  // The natural size at the top left needs no layout yet: none is forced
  // while the page opens.
  view.dataset.scale='1';view.dataset.x='0';view.dataset.y='0';
}
document.querySelectorAll('figure.zoom').forEach(Zoom);
// A drawing's SVG is made into an image (the design map: into the page,
// its regions clickable) when its frame first comes into view.
function draw(el){
  if(el.dataset.drawn)return;
  el.dataset.drawn='yes';
  var text=document.getElementById(el.dataset.svg).textContent;
  if(el.tagName==='IMG'){el.src=URL.createObjectURL(new Blob([text],{type:'image/svg+xml'}));return;}
  el.innerHTML=text;
  el.querySelectorAll('.region').forEach(function(g){g.addEventListener('click',function(){showRegion(g.dataset.region);});});
  el.dispatchEvent(new Event('drawn'));
}
var lazy=document.querySelectorAll('[data-svg]');
if('IntersectionObserver' in window){
  var seen=new IntersectionObserver(function(es){es.forEach(function(e){if(e.isIntersecting){draw(e.target);seen.unobserve(e.target);}});},{rootMargin:'600px'});
  lazy.forEach(function(i){seen.observe(i);});
}else lazy.forEach(draw);
// Read when a region is first shown, not while the page opens.
var certs=null;
function f3(v){return v===null?'-':v.toFixed(3);}
function showRegion(name){
  var panel=document.getElementById('cert-panel');
  if(!certs)certs=JSON.parse(document.getElementById('certificates').textContent);
  var mine=certs.regions[name]||[];
  var h='<h3>'+esc(name)+'</h3>';
  if(mine.length===0){h+='<p>No certificate (outside the design).</p>';}
  // [label, feasible, vertex velocities (x, y per vertex), normal margins,
  //  max speed, min exit speed, sampled min exit speed, exit-time bound,
  //  sampled check agrees, samples, the exit speed bound is loose]
  mine.forEach(function(c){
    h+='<table><tr><th colspan="2">'+esc(certs.labels[c[0]])+(c[1]?'':' (infeasible)')+'</th></tr>';
    var v=[];for(var k=0;k<4;k++)v.push('('+c[2][2*k].toFixed(3)+', '+c[2][2*k+1].toFixed(3)+')');
    h+='<tr><td>vertex velocities (m/s)</td><td>'+v.join('<br>')+'</td></tr>';
    h+='<tr><td>normal margins (m/s)</td><td>'+c[3].map(function(m){return m.toFixed(3);}).join(', ')+'</td></tr>';
    h+='<tr><td>max speed (m/s)</td><td>'+c[4].toFixed(3)+'</td></tr>';
    if(c[5]!==null)h+='<tr><td>min exit speed (m/s)</td><td>'+c[5].toFixed(3)+' certified, '+f3(c[6])+' sampled</td></tr>';
    if(c[7]!==null)h+='<tr><td>exit-time bound (s)</td><td>'+c[7].toFixed(2)+'</td></tr>';
    h+='<tr><td>sampled check</td><td>'+(c[8]?'agrees':'DISAGREES')+' ('+c[9]+' samples)</td></tr>';
    if(c[10])h+='<tr><td>loose bound</td><td>the min exit speed '+c[5].toFixed(3)+' is a safe lower bound (the least n·u over the vertex conditions); the sampled minimum over the region is '+f3(c[6])+'; the exit-time bound is computed from the lower bound</td></tr>';
    h+='</table>';
  });
  panel.innerHTML=h;
}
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

/// The size of an SVG document in CSS pixels: its root's `width` and
/// `height` (px, or pt as Graphviz writes them), else its `viewBox`.
fn svg_size(svg: &str) -> Option<(f64, f64)> {
    let start = svg.find("<svg")?;
    let tag = &svg[start..start + svg[start..].find('>')?];
    let attr = |name: &str| {
        let key = format!(" {name}=\"");
        let from = tag.find(&key)? + key.len();
        Some(&tag[from..from + tag[from..].find('"')?])
    };
    let length = |v: &str| {
        let (num, k) = match v.strip_suffix("pt") {
            Some(n) => (n, 4.0 / 3.0),
            None => (v.strip_suffix("px").unwrap_or(v), 1.0),
        };
        num.trim().parse::<f64>().ok().map(|x| x * k)
    };
    match (
        attr("width").and_then(length),
        attr("height").and_then(length),
    ) {
        (Some(w), Some(h)) => Some((w, h)),
        _ => {
            let b: Vec<f64> = attr("viewBox")?
                .split([' ', ','])
                .filter_map(|t| t.parse().ok())
                .collect();
            (b.len() == 4).then(|| (b[2], b[3]))
        }
    }
}

/// A frame that shows `inner` (an element of `w` × `h` CSS pixels) at its
/// natural size, with the page's pan and zoom controls.
fn zoom_frame(
    h: &mut String,
    name: &str,
    (w, ht): (f64, f64),
    label: &str,
    view_attr: &str,
    inner: &str,
) {
    let label = esc(label);
    let _ = writeln!(
        h,
        "<figure class=\"zoom\" data-name=\"{}\" data-w=\"{w:.0}\" data-h=\"{ht:.0}\" style=\"width:min(100%,{:.0}px)\"><div class=\"zoom-bar\" role=\"toolbar\" aria-label=\"zoom {label}\"><button type=\"button\" data-zoom=\"in\" title=\"zoom in (+)\" aria-label=\"zoom in\">+</button><button type=\"button\" data-zoom=\"out\" title=\"zoom out (−)\" aria-label=\"zoom out\">−</button><button type=\"button\" data-zoom=\"fit\" title=\"fit the frame (f)\">fit</button><button type=\"button\" data-zoom=\"reset\" title=\"natural size (0)\">1:1</button><span class=\"zoom-level\">100%</span><span class=\"zoom-size\">{w:.0} × {ht:.0} px</span></div><div class=\"zoom-view\" tabindex=\"0\" role=\"group\" aria-label=\"{label}: drag or arrow keys to pan, + and − to zoom, 0 for natural size\" title=\"drag to pan; Ctrl + wheel, or the wheel once selected, to zoom\" style=\"height:min(75vh,{:.0}px)\"{view_attr}>{inner}</div></figure>",
        esc(name),
        (w + 2.0).max(300.0),
        ht.ceil()
    );
}

/// A drawing from the build's files: its SVG text in a data block (no
/// base64, no parsing by the page until shown), made into an image by the
/// page's script when its frame comes into view. `blocks` counts the data
/// blocks of the page, for their ids.
fn drawing(
    h: &mut String,
    blocks: &mut usize,
    files: &BTreeMap<String, Vec<u8>>,
    name: &str,
    alt: &str,
) {
    let Some(svg) = files.get(name) else {
        let _ = writeln!(h, "<p>(no drawing: {} was not made)</p>", esc(name));
        return;
    };
    let text = String::from_utf8_lossy(svg);
    let size = svg_size(&text).unwrap_or((800.0, 600.0));
    let lower = text.to_ascii_lowercase();
    if lower.contains("<script") || lower.contains("</script") {
        // Text a data block cannot hold: a data: URL instead.
        let img = format!(
            "<img class=\"drawing\" alt=\"{}\" width=\"{:.0}\" height=\"{:.0}\" src=\"data:image/svg+xml;base64,{}\">",
            esc(alt),
            size.0,
            size.1,
            base64(svg)
        );
        zoom_frame(h, name, size, alt, "", &img);
        return;
    }
    *blocks += 1;
    let id = format!("svg-{blocks}");
    let img = format!(
        "<img class=\"drawing\" alt=\"{}\" width=\"{:.0}\" height=\"{:.0}\" data-svg=\"{id}\">",
        esc(alt),
        size.0,
        size.1
    );
    zoom_frame(h, name, size, alt, "", &img);
    let _ = writeln!(
        h,
        "<script type=\"image/svg+xml\" id=\"{id}\">{}</script>",
        text.trim()
    );
}

/// The certificates as report.html's panel reads them: per region, one
/// array per certificate (the order is written in the page's script),
/// numbers to the digits the panel shows; report.json has them whole.
fn panel_certificates(certs: &[crate::emit::report::CertificateEntry]) -> String {
    // Shortest text of `x` rounded to `digits` decimals (`0.5`, `1`).
    let num = |x: f64, digits: usize| {
        let t = format!("{x:.digits$}");
        let t = if t.contains('.') {
            t.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            t
        };
        if t == "-0" { "0".to_string() } else { t }
    };
    let opt = |x: Option<f64>, digits: usize| x.map_or("null".to_string(), |v| num(v, digits));
    let mut labels: Vec<&str> = Vec::new();
    let mut regions: BTreeMap<&str, Vec<String>> = BTreeMap::new();
    let mut order: Vec<&str> = Vec::new();
    for c in certs {
        let l = match labels.iter().position(|&l| l == c.label) {
            Some(k) => k,
            None => {
                labels.push(&c.label);
                labels.len() - 1
            }
        };
        let v: Vec<String> = c
            .vertex_velocities_m_per_s
            .iter()
            .flat_map(|p| p.iter().map(|&x| num(x, 3)))
            .collect();
        let m: Vec<String> = c
            .normal_margins_m_per_s
            .iter()
            .map(|&x| num(x, 3))
            .collect();
        let entry = format!(
            "[{l},{},[{}],[{}],{},{},{},{},{},{},{}]",
            u8::from(c.feasible),
            v.join(","),
            m.join(","),
            num(c.max_speed_m_per_s, 3),
            opt(c.min_exit_speed_m_per_s, 3),
            opt(c.sampled_check.worst_exit_speed_m_per_s, 3),
            opt(c.exit_time_bound_s, 2),
            u8::from(c.sampled_check.agreed),
            c.sampled_check.samples,
            u8::from(!c.loose_bounds.is_empty())
        );
        if !regions.contains_key(c.region.as_str()) {
            order.push(&c.region);
        }
        regions.entry(&c.region).or_default().push(entry);
    }
    let labels: Vec<String> = labels
        .iter()
        .map(|l| serde_json::to_string(l).unwrap_or_default())
        .collect();
    let regions: Vec<String> = order
        .iter()
        .map(|r| {
            format!(
                "{}:[{}]",
                serde_json::to_string(r).unwrap_or_default(),
                regions[r].join(",")
            )
        })
        .collect();
    format!(
        "{{\"labels\":[{}],\"regions\":{{{}}}}}",
        labels.join(","),
        regions.join(",\n")
    )
}

/// A transition table as the page's script reads it: the state and event
/// names once each, rows of indices.
fn table_json(rows: &[crate::emit::table::TransitionRow]) -> String {
    let mut states: Vec<&str> = Vec::new();
    let mut state_ids: BTreeMap<&str, usize> = BTreeMap::new();
    let mut events: Vec<(&str, bool)> = Vec::new();
    let mut event_ids: BTreeMap<(&str, bool), usize> = BTreeMap::new();
    let mut out = Vec::with_capacity(rows.len());
    for t in rows {
        let s = *state_ids.entry(&t.source).or_insert_with(|| {
            states.push(&t.source);
            states.len() - 1
        });
        let e = *event_ids
            .entry((&t.event, t.controllable))
            .or_insert_with(|| {
                events.push((&t.event, t.controllable));
                events.len() - 1
            });
        let d = *state_ids.entry(&t.target).or_insert_with(|| {
            states.push(&t.target);
            states.len() - 1
        });
        out.push(format!("[{s},{e},{d}]"));
    }
    let states: Vec<String> = states
        .iter()
        .map(|n| serde_json::to_string(n).unwrap_or_default())
        .collect();
    let events: Vec<String> = events
        .iter()
        .map(|(n, c)| {
            format!(
                "[{},{}]",
                serde_json::to_string(n).unwrap_or_default(),
                u8::from(*c)
            )
        })
        .collect();
    format!(
        "{{\"states\":[{}],\"events\":[{}],\"rows\":[{}]}}",
        states.join(","),
        events.join(","),
        out.join(",")
    )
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
    let mut blocks = 0;
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; img-src data: blob:; style-src 'unsafe-inline'; script-src 'unsafe-inline'\">\n<title>{} — sctc report</title>\n<style>{STYLE}</style></head><body>\n",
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
    if !report.symbolic_supervisors.is_empty() {
        h.push_str("<p>Supervisors on the symbolic engine (decision diagrams, never an explicit automaton, so neither drawn nor tabulated):</p><table><thead><tr><th>supervisor</th><th>formation</th><th>states</th><th>BDD nodes</th><th>admitted placements</th><th>rank layers</th><th>origin</th></tr></thead><tbody>\n");
        for s in &report.symbolic_supervisors {
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td>{}</td><td>{:.0}</td><td>{}</td><td>{:.0}</td><td>{}</td><td>{}</td></tr>",
                esc(&s.name),
                esc(&s.formation),
                s.states,
                s.bdd_nodes,
                s.admitted_placements,
                s.rank_layers,
                esc(&s.origin)
            );
        }
        h.push_str("</tbody></table>\n");
    }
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
    let certs_json = report.design.as_ref().map_or_else(
        || "{\"labels\":[],\"regions\":{}}".to_string(),
        |d| panel_certificates(&d.certificates),
    );
    if report.design.is_some() {
        h.push_str("<section id=\"design\"><h2>Design</h2><p>Each region shows the field of the controller the supervisor commands there; hover for a summary, click for its certificates.</p><div class=\"design\">");
        match files.get("design.svg") {
            Some(svg) => {
                // Inline, so that its regions take clicks; put into the page
                // when its frame comes into view (a fine partition's map has
                // thousands of regions, which the page would otherwise
                // parse and lay out before it opens).
                let svg = String::from_utf8_lossy(svg);
                let size = svg_size(&svg).unwrap_or((1060.0, 820.0));
                blocks += 1;
                let id = format!("svg-{blocks}");
                zoom_frame(
                    &mut h,
                    "design.svg",
                    size,
                    "design map",
                    &format!(" data-svg=\"{id}\""),
                    "",
                );
                let _ = writeln!(
                    h,
                    "<script type=\"image/svg+xml\" id=\"{id}\">{}</script>",
                    svg.trim()
                );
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
    h.push_str("<section id=\"automata\"><h2>Automata</h2>\n<p>Every drawing is at its natural size in a frame: drag it (or use the arrow keys once it is selected) to pan, Ctrl + wheel (or the wheel once it is selected), + and − to zoom, 0 or 1:1 for the natural size, f or fit to see it whole.</p><noscript><p>The drawings and transition tables need JavaScript; the SVG files beside this page hold the drawings, <code>sctc show</code> the tables.</p></noscript>\n");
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
        drawing(
            &mut h,
            &mut blocks,
            files,
            &format!("{}.svg", a.name),
            &a.name,
        );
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
        // The rows are written by the page when the table is first opened
        // or filtered, from compact JSON: a page of every table's rows
        // would be megabytes and slow to open.
        let _ = writeln!(
            h,
            "<details data-table=\"{table}\"><summary>transition table ({} rows)</summary><input class=\"search\" type=\"search\" placeholder=\"filter: state or event\" data-table=\"{table}\"> <span id=\"{table}-count\"></span><table id=\"{table}\"><thead><tr><th>source</th><th>event</th><th>target</th></tr></thead><tbody></tbody></table></details>",
            a.transition_table.len()
        );
        let _ = writeln!(
            h,
            "<script type=\"application/json\" id=\"{table}-data\">{}</script>",
            table_json(&a.transition_table).replace('<', "\\u003c")
        );
    }
    h.push_str("</section>\n");
    // Simulations.
    if !report.simulations.is_empty() {
        h.push_str("<section id=\"simulations\"><h2>Simulations</h2>\n");
        if files.contains_key("scenarios.svg") {
            h.push_str("<h3>All scenarios</h3>");
            drawing(&mut h, &mut blocks, files, "scenarios.svg", "all scenarios");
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
                let file = format!("{}_{plot}.svg", s.scenario);
                drawing(
                    &mut h,
                    &mut blocks,
                    files,
                    &file,
                    &format!("{} {plot}", s.scenario),
                );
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
