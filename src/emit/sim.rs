//! The files of `sctc simulate`, as strings: the trajectory and the event
//! log as CSV, the run's summary as JSON, and the text table of runs.
//!
//! Everything here is deterministic: floats are written with a fixed number
//! of decimals in the CSV files (so a diff of two runs is a diff of
//! numbers) and as the shortest round-trip form in JSON, fields in a fixed
//! order, rows in simulation order.

use serde::Serialize;
use std::collections::BTreeMap;

use crate::hybrid::geometry::{Partition, Region};
use crate::hybrid::simulate::{ProblemKind, SimResult};

/// Decimals of times in the CSV files.
pub(crate) const T_DECIMALS: usize = 9;
/// Decimals of positions and velocities in the CSV files: fine enough that
/// speeds recomputed from the CSV agree with the summary to 1e-9.
pub(crate) const X_DECIMALS: usize = 12;

/// `v` with `decimals` fixed decimals; a value that rounds to zero is
/// written without a sign, so `-0.000…` never appears.
pub(crate) fn fixed(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_string(),
        _ => s,
    }
}

/// A CSV field, quoted when it holds a comma, a quote or a line break
/// (RFC 4180): event and region names such as `O[4,1]` contain commas.
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// One line per sample, header `t,x,y,vx,vy,ring,sector,label`: the time
/// (s), the position and velocity in the relative frame (m, m/s), the
/// region whose controller produced the velocity (1-based ring and sector)
/// and that controller's event name. A sample at a region crossing belongs
/// to the region being left (its field moved the follower there).
pub fn trajectory_csv(run: &SimResult) -> String {
    let mut out = String::from("t,x,y,vx,vy,ring,sector,label\n");
    for s in &run.samples {
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{}\n",
            fixed(s.t, T_DECIMALS),
            fixed(s.x, X_DECIMALS),
            fixed(s.y, X_DECIMALS),
            fixed(s.vx, X_DECIMALS),
            fixed(s.vy, X_DECIMALS),
            s.ring,
            s.sector,
            field(&s.label)
        ));
    }
    out
}

/// The closed loop's event log, header `t,event,region,command,plant_state`:
/// the time of the event, its name (`O[i,j]`, `Ob` or a controller), the
/// region the follower is in at that moment (the one observed last), the
/// command in force from that instant on (the controller event the
/// supervisor answers with at the same time; empty when it gives none, e.g.
/// when the run stops there), and the plant state after the event.
pub fn events_csv(partition: &Partition, run: &SimResult) -> String {
    let observed: BTreeMap<String, Region> = partition
        .regions()
        .map(|r| (r.observation_name(), r))
        .collect();
    let is_command = |e: &str| crate::hybrid::Label::from_event_name(e).is_some();
    let mut out = String::from("t,event,region,command,plant_state\n");
    let mut region: Option<Region> = None;
    for (k, e) in run.events.iter().enumerate() {
        if let Some(&r) = observed.get(&e.event) {
            region = Some(r);
        }
        // The command in force after this instant: the first controller
        // event from here on, if it happens at the same time.
        let command = run.events[k..]
            .iter()
            .take_while(|n| n.t == e.t)
            .find(|n| is_command(&n.event))
            .map_or("", |n| n.event.as_str());
        out.push_str(&format!(
            "{},{},{},{},{}\n",
            fixed(e.t, T_DECIMALS),
            field(&e.event),
            field(&region.map(|r| r.to_string()).unwrap_or_default()),
            field(command),
            field(&e.plant_state)
        ));
    }
    out
}

/// One problem of a run, as written in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ProblemEntry {
    pub t: f64,
    pub region: String,
    pub kind: ProblemKind,
    pub message: String,
}

/// What `summary.json` holds: the scenario as run and its outcome.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunSummary {
    pub scenario: String,
    pub supervisor: String,
    /// The follower's start in the relative frame (m).
    pub start: [f64; 2],
    /// The leader's position (m), if there is a leader.
    pub leader: Option<[f64; 2]>,
    pub leader_region: Option<String>,
    /// The scenario's duration (s).
    pub duration: f64,
    /// True when the run has no problems.
    pub clean: bool,
    /// When the follower first was in ring 1 (s; 0 when it started there).
    pub reached_ring1_at: Option<f64>,
    /// |x| at the end: the distance to the desired position (m).
    pub final_distance: f64,
    pub final_region: String,
    /// When the run ended (s): the duration, or earlier when it stopped on a problem.
    pub end_time: f64,
    /// The largest |v| over the samples (m/s).
    pub max_speed: f64,
    /// The smallest distance to the leader along the trajectory (m), between
    /// samples too (the closest approach over each integrator step).
    pub min_leader_distance: Option<f64>,
    /// Regions in the order visited (no consecutive repeats).
    pub regions_visited: Vec<String>,
    pub samples: usize,
    pub events: usize,
    pub problems: Vec<ProblemEntry>,
}

impl RunSummary {
    pub fn of(run: &SimResult, supervisor: &str) -> RunSummary {
        let s = &run.summary;
        RunSummary {
            scenario: run.scenario.name.clone(),
            supervisor: supervisor.to_string(),
            start: run.scenario.start,
            leader: run.scenario.leader,
            leader_region: run.leader_region.map(|r| r.to_string()),
            duration: run.scenario.duration,
            clean: run.clean(),
            reached_ring1_at: s.reached_ring1_at,
            final_distance: s.final_distance,
            final_region: s.final_region.to_string(),
            end_time: s.end_time,
            max_speed: s.max_speed,
            min_leader_distance: s.min_leader_distance,
            regions_visited: s.regions_visited.iter().map(|r| r.to_string()).collect(),
            samples: run.samples.len(),
            events: run.events.len(),
            problems: run
                .problems
                .iter()
                .map(|p| ProblemEntry {
                    t: p.t,
                    region: p.region.to_string(),
                    kind: p.kind,
                    message: p.message.clone(),
                })
                .collect(),
        }
    }

    /// The pretty-printed JSON document, ending with a line break.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).unwrap_or_else(|_| "{}".into());
        s.push('\n');
        s
    }
}

/// A short table with one row per run (scenario, supervisor, when ring 1
/// was reached, final distance, largest speed, smallest distance to the
/// leader, number of problems), then each problem on its own line.
pub fn runs_table(runs: &[RunSummary]) -> String {
    let header = [
        "scenario",
        "supervisor",
        "ring 1 at (s)",
        "final distance (m)",
        "max speed (m/s)",
        "min leader distance (m)",
        "problems",
    ];
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
    let rows: Vec<[String; 7]> = runs
        .iter()
        .map(|r| {
            [
                r.scenario.clone(),
                r.supervisor.clone(),
                r.reached_ring1_at
                    .map_or("never".to_string(), |v| format!("{v:.3}")),
                format!("{:.3}", r.final_distance),
                format!("{:.3}", r.max_speed),
                opt(r.min_leader_distance),
                r.problems.len().to_string(),
            ]
        })
        .collect();
    let widths: Vec<usize> = (0..header.len())
        .map(|c| {
            rows.iter()
                .map(|row| row[c].chars().count())
                .chain([header[c].chars().count()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let line = |cells: &[&str]| {
        let mut s = String::new();
        for (c, cell) in cells.iter().enumerate() {
            if c > 0 {
                s.push_str("  ");
            }
            // Text left-aligned, numbers right-aligned.
            if c < 2 {
                s.push_str(&format!("{cell:<w$}", w = widths[c]));
            } else {
                s.push_str(&format!("{cell:>w$}", w = widths[c]));
            }
        }
        s.trim_end().to_string() + "\n"
    };
    let mut out = line(&header);
    for row in &rows {
        out.push_str(&line(&row.iter().map(String::as_str).collect::<Vec<_>>()));
    }
    for r in runs {
        for p in &r.problems {
            out.push_str(&format!(
                "  {}: t = {:.2} s in {}: {}\n",
                r.scenario, p.t, p.region, p.message
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hybrid::simulate::{LoggedEvent, Sample, Scenario, Summary};

    fn run() -> SimResult {
        let sample = |t: f64, x: f64, ring: usize, label: &str| Sample {
            t,
            x,
            y: -0.0,
            vx: -1e-15,
            vy: 0.5,
            ring,
            sector: 1,
            label: label.into(),
        };
        let ev = |t: f64, e: &str, x: &str| LoggedEvent {
            t,
            event: e.into(),
            plant_state: x.into(),
        };
        SimResult {
            scenario: Scenario {
                name: "s".into(),
                start: [12.0, 0.0],
                leader: None,
                duration: 2.0,
            },
            leader_region: None,
            samples: vec![sample(0.0, 12.0, 3, "Cr_minus"), sample(1.5, 9.0, 2, "C0")],
            events: vec![
                ev(0.0, "O[3,1]", "R[3,1]"),
                ev(0.0, "Cr_minus", "d[2,1]"),
                ev(1.0, "O[2,1]", "R[2,1]"),
            ],
            summary: Summary {
                reached_ring1_at: None,
                final_distance: 9.0,
                final_region: Region { i: 2, j: 1 },
                end_time: 2.0,
                max_speed: 0.5,
                min_leader_distance: None,
                regions_visited: vec![Region { i: 3, j: 1 }, Region { i: 2, j: 1 }],
            },
            problems: vec![],
        }
    }

    #[test]
    fn trajectory_rows_have_fixed_decimals_and_no_negative_zero() {
        let csv = trajectory_csv(&run());
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "t,x,y,vx,vy,ring,sector,label");
        assert_eq!(
            lines[1],
            "0.000000000,12.000000000000,0.000000000000,0.000000000000,0.500000000000,3,1,Cr_minus"
        );
        assert_eq!(lines.len(), 3);
    }

    #[test]
    fn event_log_quotes_names_with_commas_and_names_the_command() {
        let p = Partition::uniform(20.0, 4, 12).unwrap();
        let csv = events_csv(&p, &run());
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "t,event,region,command,plant_state");
        assert_eq!(
            lines[1],
            "0.000000000,\"O[3,1]\",\"R[3,1]\",Cr_minus,\"R[3,1]\""
        );
        assert_eq!(
            lines[2],
            "0.000000000,Cr_minus,\"R[3,1]\",Cr_minus,\"d[2,1]\""
        );
        // No answer at t = 1: the command is empty.
        assert_eq!(lines[3], "1.000000000,\"O[2,1]\",\"R[2,1]\",,\"R[2,1]\"");
    }

    #[test]
    fn table_lists_runs_and_problems() {
        let mut r = RunSummary::of(&run(), "S");
        let t = runs_table(std::slice::from_ref(&r));
        assert!(t.lines().nth(1).unwrap().starts_with("s         S"), "{t}");
        assert!(t.contains("never") && t.contains("9.000"), "{t}");
        r.problems.push(ProblemEntry {
            t: 1.25,
            region: "R[2,1]".into(),
            kind: ProblemKind::Stall,
            message: "stuck".into(),
        });
        let t = runs_table(&[r]);
        assert!(t.ends_with("  s: t = 1.25 s in R[2,1]: stuck\n"), "{t}");
    }
}
