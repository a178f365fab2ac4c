//! The report of a checked model: a table of its automata and the verdict
//! of each check, as JSON (`report.json`, `--format json`) and as plain
//! text for the terminal; plus a stable text form of an automaton for
//! snapshots and diffs.

use crate::des::Automaton;
use crate::model::{CheckOutcome, Model, ScenarioSpec};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;

#[derive(Clone, Debug, Serialize)]
pub struct EventSummary {
    pub name: String,
    pub controllable: bool,
}

/// One automaton of the model, as listed in the report.
#[derive(Clone, Debug, Serialize)]
pub struct AutomatonSummary {
    pub name: String,
    pub kind: String,
    /// How it was obtained (`explicit`, `supcon(G, H)`, ...).
    pub origin: String,
    pub states: usize,
    pub transitions: usize,
    pub events: Vec<EventSummary>,
    pub initial: Vec<String>,
    pub marked: Vec<String>,
    /// Every transition, by names (the rows of `sctc show`); empty past
    /// [`TABLE_LIMIT`] transitions (then `transition_table_omitted`).
    pub transition_table: Vec<crate::emit::table::TransitionRow>,
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub transition_table_omitted: bool,
}

/// The most transitions listed in a report's table. A table is for a
/// reader, and past a few thousand rows none is read (formation3's modules
/// have 100 000 transitions each, its joint automata millions: 8 MB of
/// report a module); `sctc show` prints every transition and the `.gen`
/// files hold them.
pub const TABLE_LIMIT: usize = 5_000;

impl AutomatonSummary {
    pub fn of(a: &Automaton, kind: &str, origin: &str) -> Self {
        AutomatonSummary {
            name: a.name.clone(),
            kind: kind.to_string(),
            origin: origin.to_string(),
            states: a.num_states(),
            transitions: a.num_transitions(),
            events: a
                .alphabet()
                .iter()
                .map(|(_, e)| EventSummary {
                    name: e.name.clone(),
                    controllable: e.controllable,
                })
                .collect(),
            initial: a.initial().iter().map(|&x| a.state_name(x)).collect(),
            marked: a.marked_states().map(|x| a.state_name(x)).collect(),
            transition_table: if a.num_transitions() <= TABLE_LIMIT {
                crate::emit::table::TransitionTable::of(a).transitions
            } else {
                Vec::new()
            },
            transition_table_omitted: a.num_transitions() > TABLE_LIMIT,
        }
    }
}

/// The certified controllers of one label, summarised over its regions.
#[derive(Clone, Debug, Serialize)]
pub struct LabelSummary {
    pub label: String,
    /// Regions where the label is defined (C_r^- not in ring 1, C_r^+ not in the last ring).
    pub regions: usize,
    /// The largest vertex speed: |u(x)| never exceeds it.
    pub max_speed: f64,
    /// For an exit controller, the least guaranteed exit speed over its regions (m/s).
    pub min_exit_speed: Option<f64>,
    /// For an exit controller, the largest bound on the time to leave a region (s).
    pub max_exit_time: Option<f64>,
}

/// The independent sampled check of one certificate.
#[derive(Clone, Debug, Serialize)]
pub struct SampledEntry {
    /// True when every sample agrees with the certificate.
    pub agreed: bool,
    pub samples: usize,
    pub worst_edge_margin_m_per_s: f64,
    /// The least exit speed seen over the samples: the true minimum, up to
    /// the sampling density.
    pub worst_exit_speed_m_per_s: Option<f64>,
    pub worst_bound_slack_m_per_s: f64,
    pub failure: Option<String>,
}

/// The certificate of one controller in one region (the hybrid layer's
/// `Certificate`, with units in the key names).
#[derive(Clone, Debug, Serialize)]
pub struct CertificateEntry {
    pub region: String,
    pub label: String,
    pub feasible: bool,
    /// u(v0), ..., u(v3), Cartesian.
    pub vertex_velocities_m_per_s: [[f64; 2]; 4],
    /// Per vertex, the least s·(n·u) over its conditions (> 0 when all hold).
    pub normal_margins_m_per_s: [f64; 4],
    /// Per vertex, the angular clearance of u(v_k) inside its legal cone.
    pub angular_margins_rad: [Option<f64>; 4],
    /// Per vertex, how far u(v_k) is inside the velocity bound.
    pub bound_slacks_m_per_s: [f64; 4],
    /// max_k |u(v_k)|: an exact bound of |u(x)| over the region.
    pub max_speed_m_per_s: f64,
    /// The least exit-normal speed over the vertices' exit conditions: a
    /// safe lower bound of the exit speed everywhere in the region.
    pub min_exit_speed_m_per_s: Option<f64>,
    /// An upper bound of the time to leave the region from any point.
    pub exit_time_bound_s: Option<f64>,
    pub sampled_check: SampledEntry,
    /// Bounds above that are safe but loose, in words (the sampled value
    /// beside the certified one).
    pub loose_bounds: Vec<String>,
}

impl CertificateEntry {
    pub fn of(c: &crate::hybrid::Certificate) -> Self {
        let s = &c.sampled_check;
        // The judgement is the certificate's; this only words it.
        let loose: Vec<String> = c
            .loose_exit_speed()
            .map(|(bound, seen)| format!(
                "min_exit_speed_m_per_s {bound:.3} is a safe lower bound (the least n·u over the vertex conditions); the sampled minimum over the region is {seen:.3}; exit_time_bound_s is computed from the lower bound"
            ))
            .into_iter()
            .collect();
        CertificateEntry {
            region: c.region.to_string(),
            label: c.label.event_name().to_string(),
            feasible: c.feasible,
            vertex_velocities_m_per_s: c.vertex_values,
            normal_margins_m_per_s: c.normal_margins,
            angular_margins_rad: c.angular_margins,
            bound_slacks_m_per_s: c.bound_slacks,
            max_speed_m_per_s: c.max_speed,
            min_exit_speed_m_per_s: c.min_exit_speed,
            exit_time_bound_s: c.exit_time_bound,
            sampled_check: SampledEntry {
                agreed: s.passed,
                samples: s.samples,
                worst_edge_margin_m_per_s: s.worst_edge_margin,
                worst_exit_speed_m_per_s: s.worst_exit_speed,
                worst_bound_slack_m_per_s: s.worst_bound_slack,
                failure: s.failure.clone(),
            },
            loose_bounds: loose,
        }
    }
}

/// The hybrid design behind the derived plants.
#[derive(Clone, Debug, Serialize)]
pub struct DesignSummary {
    pub rings: usize,
    pub sectors: usize,
    pub radii: Vec<f64>,
    pub angles: Vec<f64>,
    pub bound: String,
    pub labels: Vec<LabelSummary>,
    /// One per (region, label), sorted by region then label.
    pub certificates: Vec<CertificateEntry>,
}

/// The units of report.json's numbers whose keys do not name them.
pub const UNITS: &[(&str, &str)] = &[
    ("design.radii", "m"),
    ("design.angles", "rad"),
    ("design.labels[].max_speed", "m/s"),
    ("design.labels[].min_exit_speed", "m/s"),
    ("design.labels[].max_exit_time", "s"),
    ("scenarios[].start", "m (relative frame)"),
    ("scenarios[].leader", "m (relative frame)"),
    ("scenarios[].duration", "s"),
    (
        "simulations[].start, leader, final_distance, min_leader_distance",
        "m",
    ),
    (
        "simulations[].duration, end_time, reached_ring1_at, problems[].t",
        "s",
    ),
    ("simulations[].max_speed", "m/s"),
];

impl DesignSummary {
    pub fn of(c: &crate::model::hybrid_bridge::Certified) -> Self {
        let p = &c.design.partition;
        let labels = c
            .design
            .controllers
            .keys()
            .map(|&label| {
                let certs: Vec<_> = c
                    .certs
                    .certificates
                    .iter()
                    .filter(|x| x.label == label)
                    .collect();
                let min_opt = |v: Vec<f64>| v.into_iter().reduce(f64::min);
                let max_opt = |v: Vec<f64>| v.into_iter().reduce(f64::max);
                LabelSummary {
                    label: label.event_name().to_string(),
                    regions: certs.len(),
                    max_speed: max_opt(certs.iter().map(|x| x.max_speed).collect()).unwrap_or(0.0),
                    min_exit_speed: min_opt(
                        certs.iter().filter_map(|x| x.min_exit_speed).collect(),
                    ),
                    max_exit_time: max_opt(
                        certs.iter().filter_map(|x| x.exit_time_bound).collect(),
                    ),
                }
            })
            .collect();
        DesignSummary {
            rings: p.rings(),
            sectors: p.sectors(),
            radii: p.radii().to_vec(),
            angles: p.angles().to_vec(),
            bound: c.design.bound.describe(),
            labels,
            certificates: c
                .certs
                .certificates
                .iter()
                .map(CertificateEntry::of)
                .collect(),
        }
    }
}

/// A formation's supervisor on the symbolic engine (never an explicit
/// automaton, so not among the automata): what its synthesis counted.
#[derive(Clone, Debug, Serialize)]
pub struct SymbolicSummary {
    pub name: String,
    pub formation: String,
    /// The synthesis as written.
    pub origin: String,
    /// Reachable states of the controlled behaviour, and of the controlled
    /// predicate (exact below 2^53).
    pub states: f64,
    pub predicate_states: f64,
    /// Nodes of the decision diagram of its reachable states.
    pub bdd_nodes: usize,
    pub admitted_placements: f64,
    /// Layers of the move rule's ranks.
    pub rank_layers: usize,
}

impl SymbolicSummary {
    pub fn of(s: &crate::model::symbolic::SymbolicSupervisor) -> Self {
        let f = &s.team.figures;
        SymbolicSummary {
            name: s.name.clone(),
            formation: s.formation.clone(),
            origin: s.origin.clone(),
            states: f.stats.supervisor_states,
            predicate_states: f.stats.predicate_states,
            bdd_nodes: f.stats.supervisor_nodes,
            admitted_placements: f.admitted,
            rank_layers: s.team.layers(),
        }
    }
}

/// What `sctc check` reports.
#[derive(Clone, Debug, Serialize)]
pub struct CheckReport {
    pub system: String,
    /// The unit of every number whose key does not end in one (`_m`,
    /// `_m_per_s`, `_s`, `_rad`).
    pub units: BTreeMap<&'static str, &'static str>,
    /// The certified hybrid design, when the specification derives a plant.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub design: Option<DesignSummary>,
    pub automata: Vec<AutomatonSummary>,
    /// Supervisors on the symbolic engine, by name.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub symbolic_supervisors: Vec<SymbolicSummary>,
    pub checks: Vec<CheckOutcome>,
    pub scenarios: Vec<ScenarioSpec>,
    /// Simulation runs (only `build` runs the scenarios), in the shape of
    /// `sctc simulate`'s `summary.json`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub simulations: Vec<crate::emit::sim::RunSummary>,
    /// Formations: followers, offsets and conflicting region pairs.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub formations: Vec<crate::emit::team::FormationEntry>,
    pub notes: Vec<String>,
}

impl CheckReport {
    pub fn of(model: &Model) -> Self {
        CheckReport {
            system: model.name.clone(),
            units: UNITS.iter().copied().collect(),
            design: model.certified.as_deref().map(DesignSummary::of),
            automata: model
                .automata
                .iter()
                .map(|m| AutomatonSummary::of(&m.automaton, m.kind.as_str(), &m.origin))
                .collect(),
            symbolic_supervisors: model.symbolic.values().map(SymbolicSummary::of).collect(),
            checks: model.checks.clone(),
            scenarios: model.scenarios.clone(),
            simulations: Vec::new(),
            formations: model
                .formations
                .iter()
                .map(|f| crate::emit::team::formation_entry(&f.name, &f.model))
                .collect(),
            notes: model.notes.clone(),
        }
    }

    /// True when every check holds (vacuously when there are none).
    pub fn all_passed(&self) -> bool {
        self.checks.iter().all(|c| c.passed)
    }

    /// Pretty-printed JSON with a trailing newline.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self)
            .unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"));
        s.push('\n');
        s
    }

    /// A terminal table: automata with their sizes, then each check.
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "system {}", self.system);
        if let Some(d) = &self.design {
            let _ = writeln!(
                out,
                "\n  design: {} rings × {} sectors, R_m = {}, {}; every controller certified",
                d.rings,
                d.sectors,
                d.radii.last().copied().unwrap_or(0.0),
                d.bound
            );
            let _ = writeln!(
                out,
                "  {:<13}  {:>7}  {:>9}  {:>14}  {:>13}",
                "label", "regions", "max |u|", "min exit speed", "max exit time"
            );
            let opt = |v: Option<f64>, unit: &str| {
                v.map_or("-".to_string(), |x| format!("{x:.3} {unit}"))
            };
            for l in &d.labels {
                let _ = writeln!(
                    out,
                    "  {:<13}  {:>7}  {:>9}  {:>14}  {:>13}",
                    l.label,
                    l.regions,
                    format!("{:.3}", l.max_speed),
                    opt(l.min_exit_speed, "m/s"),
                    opt(l.max_exit_time, "s")
                );
            }
        }
        let w = self
            .automata
            .iter()
            .map(|a| a.name.len())
            .max()
            .unwrap_or(4)
            .max(9);
        let _ = writeln!(
            out,
            "\n  {:<w$}  {:<10}  {:>7}  {:>11}  {:>6}  origin",
            "automaton", "kind", "states", "transitions", "events"
        );
        for a in &self.automata {
            // Long origins (a quotient's classes) would wrap; the start says enough.
            let origin = if a.origin.chars().count() > 48 {
                format!("{}…", a.origin.chars().take(47).collect::<String>())
            } else {
                a.origin.clone()
            };
            let _ = writeln!(
                out,
                "  {:<w$}  {:<10}  {:>7}  {:>11}  {:>6}  {}",
                a.name,
                a.kind,
                a.states,
                a.transitions,
                a.events.len(),
                origin
            );
        }
        if !self.symbolic_supervisors.is_empty() {
            let w = self
                .symbolic_supervisors
                .iter()
                .map(|s| s.name.len())
                .max()
                .unwrap_or(0)
                .max(19);
            let _ = writeln!(
                out,
                "\n  {:<w$}  {:<9}  {:>13}  {:>9}  {:>10}  {:>5}  origin",
                "symbolic supervisor", "formation", "states", "BDD nodes", "placements", "ranks"
            );
            for s in &self.symbolic_supervisors {
                let _ = writeln!(
                    out,
                    "  {:<w$}  {:<9}  {:>13}  {:>9}  {:>10}  {:>5}  {}",
                    s.name,
                    s.formation,
                    format!("{:.0}", s.states),
                    s.bdd_nodes,
                    format!("{:.0}", s.admitted_placements),
                    s.rank_layers,
                    s.origin
                );
            }
        }
        if !self.checks.is_empty() {
            let _ = writeln!(out);
        }
        for c in &self.checks {
            let verdict = if c.passed { "ok  " } else { "FAIL" };
            let _ = writeln!(out, "  {verdict} line {:>3}: {}", c.line, c.name);
            let _ = writeln!(out, "              {}", c.detail);
            if let Some(cx) = &c.counterexample {
                let _ = writeln!(out, "              counterexample: {cx}");
                if let Some(x) = &cx.state {
                    let _ = writeln!(out, "              state: {x}");
                }
            }
        }
        for n in &self.notes {
            let _ = writeln!(out, "\n  note: {n}");
        }
        let failed = self.checks.iter().filter(|c| !c.passed).count();
        let _ = writeln!(
            out,
            "\n{} check{}, {} passed, {} failed",
            self.checks.len(),
            if self.checks.len() == 1 { "" } else { "s" },
            self.checks.len() - failed,
            failed
        );
        out
    }
}

/// A stable text form of an automaton: events with their controllability,
/// initial and marked states, then every transition in storage order.
pub fn automaton_text(a: &Automaton) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "automaton {} ({} states, {} transitions)",
        a.name,
        a.num_states(),
        a.num_transitions()
    );
    let events: Vec<String> = a
        .alphabet()
        .iter()
        .map(|(_, e)| {
            if e.controllable {
                e.name.clone()
            } else {
                format!("!{}", e.name)
            }
        })
        .collect();
    let _ = writeln!(out, "  events  {}", events.join(" "));
    let init: Vec<String> = a.initial().iter().map(|&x| a.state_name(x)).collect();
    let _ = writeln!(out, "  initial {}", init.join(" "));
    let marked: Vec<String> = a.marked_states().map(|x| a.state_name(x)).collect();
    let _ = writeln!(out, "  marked  {}", marked.join(" "));
    for (x, e, y) in a.transitions() {
        let _ = writeln!(
            out,
            "  {} -{}-> {}",
            a.state_name(x),
            a.alphabet().name(e),
            a.state_name(y)
        );
    }
    out
}
