//! The files of a simulation run, as strings — the same for a single
//! follower and for a team (a [`Run`] of one or more followers): the
//! trajectory and the event log as CSV, the run's summary as JSON (the shape
//! of `summary.json`, of each run in `report.json` and of `simulate
//! --format json`), and the text table of runs.
//!
//! Everything here is deterministic: floats are written with a fixed number
//! of decimals in the CSV files (so a diff of two runs is a diff of
//! numbers) and as the shortest round-trip form in JSON, fields in a fixed
//! order, rows in time order then follower order. Names are made here from
//! the run's typed events and states.

use serde::Serialize;

use crate::hybrid::geometry::Region;
use crate::hybrid::plant_model::PlantEvent;
use crate::hybrid::run::{ProblemKind, Run};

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

/// One line per sample of every follower, in time order (then follower
/// order), header `t,follower,x,y,X,Y,vx,vy,ring,sector,label`: the time
/// (s), the follower, its position in its own frame (x, y) and in the
/// common frame (X, Y; the leader's frame for a team, the same as x, y for
/// a single follower), its velocity (m/s), the region whose controller
/// produced the velocity (1-based ring and sector) and that controller's
/// event name. A sample at a region crossing belongs to the region being
/// left (its field moved the follower there).
pub fn trajectory_csv(run: &Run) -> String {
    let mut rows: Vec<(f64, usize, usize)> = run
        .followers
        .iter()
        .enumerate()
        .flat_map(|(k, f)| f.samples.iter().enumerate().map(move |(i, s)| (s.t, k, i)))
        .collect();
    rows.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut out = String::from("t,follower,x,y,X,Y,vx,vy,ring,sector,label\n");
    for (_, k, i) in rows {
        let f = &run.followers[k];
        let s = &f.samples[i];
        let big = f.to_common(s.x);
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{}\n",
            fixed(s.t, T_DECIMALS),
            field(&f.name),
            fixed(s.x[0], X_DECIMALS),
            fixed(s.x[1], X_DECIMALS),
            fixed(big[0], X_DECIMALS),
            fixed(big[1], X_DECIMALS),
            fixed(s.v[0], X_DECIMALS),
            fixed(s.v[1], X_DECIMALS),
            s.region.i,
            s.region.j,
            field(s.label.event_name())
        ));
    }
    out
}

/// One row of the event log.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EventRow {
    pub t: f64,
    pub follower: String,
    pub event: String,
    /// The event's name in its plant's alphabet (`A.O[1,2]` for a team's
    /// follower A), which report.html links to the transition tables.
    pub name: String,
    /// The region the follower is in at that moment (the one observed or
    /// placed in last); empty before that.
    pub region: String,
    /// The command in force for this follower from that instant on: its
    /// controller event at the same time, if any.
    pub command: String,
    /// The follower's plant state after the event.
    pub state: String,
}

/// The closed loop's event log as rows (for `events.csv` and report.html).
pub fn event_rows(run: &Run) -> Vec<EventRow> {
    let mut region: Vec<Option<Region>> = vec![None; run.followers.len()];
    run.events
        .iter()
        .enumerate()
        .map(|(k, e)| {
            if let PlantEvent::Observe(r) | PlantEvent::Place(r) = e.event {
                region[e.follower] = Some(r);
            }
            let command = run.events[k..]
                .iter()
                .take_while(|n| n.t == e.t)
                .filter(|n| n.follower == e.follower)
                .find_map(|n| n.event.label())
                .map_or(String::new(), |l| l.event_name().to_string());
            // (`f` below: the follower whose event this is.)
            let f = &run.followers[e.follower];
            EventRow {
                t: e.t,
                follower: f.name.clone(),
                event: e.event.to_string(),
                name: format!("{}{}", f.prefix, e.event),
                region: region[e.follower]
                    .map(|r| r.to_string())
                    .unwrap_or_default(),
                command,
                state: e.state.to_string(),
            }
        })
        .collect()
}

/// The closed loop's event log, header
/// `t,follower,event,region,command,plant_state` ([`EventRow`]).
pub fn events_csv(run: &Run) -> String {
    let mut out = String::from("t,follower,event,region,command,plant_state\n");
    for r in event_rows(run) {
        out.push_str(&format!(
            "{},{},{},{},{},{}\n",
            fixed(r.t, T_DECIMALS),
            field(&r.follower),
            field(&r.event),
            field(&r.region),
            field(&r.command),
            field(&r.state)
        ));
    }
    out
}

/// One problem of a run, as written in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ProblemEntry {
    pub t: f64,
    /// The follower it concerns (`null`: the team, e.g. a pair too close).
    pub follower: Option<String>,
    pub region: Option<String>,
    pub kind: ProblemKind,
    pub message: String,
}

/// One follower of a run, as written in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FollowerSummary {
    pub follower: String,
    /// Its desired position in the common frame (m; 0 for a single follower).
    pub offset: [f64; 2],
    /// Its start in its own frame (m).
    pub start: [f64; 2],
    pub start_region: String,
    /// When it first was in ring 1 (s; 0 when it started there).
    pub reached_ring1_at: Option<f64>,
    /// Its distance to its desired position at the end (m).
    pub final_distance: f64,
    pub final_region: String,
    /// The largest |u| over its samples (m/s).
    pub max_speed: f64,
    /// Its smallest distance to the leader along the trajectory (m), between
    /// samples too (the closest approach over each integrator step).
    pub min_leader_distance: Option<f64>,
    /// Regions in the order visited (no consecutive repeats).
    pub regions_visited: Vec<String>,
    pub samples: usize,
    pub events: usize,
}

/// The leader of a run, as written in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LeaderSummary {
    /// In the common frame (m).
    pub position: [f64; 2],
    /// Per follower, the regions holding it.
    pub regions: Vec<Vec<String>>,
}

/// The closest pair of a team run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PairSummary {
    pub followers: [String; 2],
    pub distance: f64,
    pub t: f64,
}

/// What `summary.json` holds: the scenario as run and its outcome.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunSummary {
    pub scenario: String,
    pub supervisor: String,
    /// The scenario's duration (s).
    pub duration: f64,
    /// When the run ended (s): the duration, or earlier when it stopped on a problem.
    pub end_time: f64,
    /// True when the run has no problems (every follower in ring 1 at the end among them).
    pub clean: bool,
    /// When every follower had reached ring 1 (s), if all did.
    pub reached_formation_at: Option<f64>,
    /// The separation the run is measured against (m; 0 without one).
    pub d_min: f64,
    pub leader: Option<LeaderSummary>,
    pub followers: Vec<FollowerSummary>,
    /// Two or more followers: the pair that came closest.
    pub closest_pair: Option<PairSummary>,
    pub events: usize,
    pub problems: Vec<ProblemEntry>,
}

impl RunSummary {
    pub fn of(run: &Run) -> RunSummary {
        let names = |k: usize| run.followers[k].name.clone();
        RunSummary {
            scenario: run.name.clone(),
            supervisor: run.supervisor.clone(),
            duration: run.duration,
            end_time: run.end_time,
            clean: run.clean(),
            reached_formation_at: run.reached_formation_at(),
            d_min: run.d_min,
            leader: run.leader.as_ref().map(|l| LeaderSummary {
                position: l.position,
                regions: l
                    .regions
                    .iter()
                    .map(|rs| rs.iter().map(|r| r.to_string()).collect())
                    .collect(),
            }),
            followers: run
                .followers
                .iter()
                .enumerate()
                .map(|(k, f)| FollowerSummary {
                    follower: f.name.clone(),
                    offset: f.offset,
                    start: f.start,
                    start_region: f.start_region.to_string(),
                    reached_ring1_at: f.reached_ring1_at,
                    final_distance: f.final_distance,
                    final_region: f.final_region.to_string(),
                    max_speed: f.max_speed,
                    min_leader_distance: f.min_leader_distance,
                    regions_visited: f.regions_visited.iter().map(|r| r.to_string()).collect(),
                    samples: f.samples.len(),
                    events: run.events.iter().filter(|e| e.follower == k).count(),
                })
                .collect(),
            closest_pair: run.closest_pair.map(|p| PairSummary {
                followers: [names(p.followers[0]), names(p.followers[1])],
                distance: p.distance,
                t: p.t,
            }),
            events: run.events.len(),
            problems: run
                .problems
                .iter()
                .map(|p| ProblemEntry {
                    t: p.t,
                    follower: p.follower.map(names),
                    region: p.region.map(|r| r.to_string()),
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

/// A short table with one row per follower of every run (scenario,
/// follower, supervisor, when ring 1 was reached, final distance, largest
/// speed, smallest distance to the leader, the run's problems), each run's
/// closest pair, then each problem on its own line.
pub fn runs_table(runs: &[RunSummary]) -> String {
    let header = [
        "scenario",
        "follower",
        "supervisor",
        "ring 1 at (s)",
        "final distance (m)",
        "max speed (m/s)",
        "min leader distance (m)",
        "problems",
    ];
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
    let mut rows: Vec<[String; 8]> = Vec::new();
    for r in runs {
        for f in &r.followers {
            let own = r
                .problems
                .iter()
                .filter(|p| p.follower.as_deref().is_none_or(|n| n == f.follower))
                .count();
            rows.push([
                r.scenario.clone(),
                f.follower.clone(),
                r.supervisor.clone(),
                f.reached_ring1_at
                    .map_or("never".to_string(), |v| format!("{v:.3}")),
                format!("{:.3}", f.final_distance),
                format!("{:.3}", f.max_speed),
                opt(f.min_leader_distance),
                own.to_string(),
            ]);
        }
    }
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
            if c < 3 {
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
        if let Some(p) = &r.closest_pair {
            out.push_str(&format!(
                "  {}: closest pair {} and {} at {:.3} m, t = {:.2} s (d_min = {} m)\n",
                r.scenario, p.followers[0], p.followers[1], p.distance, p.t, r.d_min
            ));
        }
        for p in &r.problems {
            let who = p
                .follower
                .as_deref()
                .map_or(String::new(), |f| format!("{f} "));
            let at = p
                .region
                .as_deref()
                .map_or(String::new(), |g| format!(" in {g}"));
            out.push_str(&format!(
                "  {}: {who}t = {:.2} s{at}: {}\n",
                r.scenario, p.t, p.message
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hybrid::geometry::Label;
    use crate::hybrid::plant_model::PlantState;
    use crate::hybrid::run::{FollowerRun, Problem, RunEvent, Sample};

    fn region(i: usize, j: usize) -> Region {
        Region { i, j }
    }

    fn run() -> Run {
        let sample = |t: f64, x: f64, ring: usize, label: Label| Sample {
            t,
            x: [x, -0.0],
            v: [-1e-15, 0.5],
            region: region(ring, 1),
            label,
        };
        let ev = |t: f64, event: PlantEvent, state: PlantState| RunEvent {
            t,
            follower: 0,
            event,
            state,
        };
        Run {
            name: "s".into(),
            supervisor: "S".into(),
            duration: 2.0,
            end_time: 2.0,
            d_min: 0.0,
            leader: None,
            followers: vec![FollowerRun {
                name: "F".into(),
                prefix: String::new(),
                offset: [0.0, 0.0],
                start: [12.0, 0.0],
                start_region: region(3, 1),
                samples: vec![
                    sample(0.0, 12.0, 3, Label::RMinus),
                    sample(1.5, 9.0, 2, Label::C0),
                ],
                regions_visited: vec![region(3, 1), region(2, 1)],
                reached_ring1_at: None,
                final_distance: 9.0,
                final_region: region(2, 1),
                max_speed: 0.5,
                min_leader_distance: None,
            }],
            events: vec![
                ev(
                    0.0,
                    PlantEvent::Observe(region(3, 1)),
                    PlantState::Rest(region(3, 1)),
                ),
                ev(
                    0.0,
                    PlantEvent::Command(Label::RMinus),
                    PlantState::Detect(region(2, 1)),
                ),
                ev(
                    1.0,
                    PlantEvent::Observe(region(2, 1)),
                    PlantState::Rest(region(2, 1)),
                ),
            ],
            problems: vec![],
            closest_pair: None,
        }
    }

    #[test]
    fn trajectory_rows_have_fixed_decimals_and_no_negative_zero() {
        let csv = trajectory_csv(&run());
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "t,follower,x,y,X,Y,vx,vy,ring,sector,label");
        assert_eq!(
            lines[1],
            "0.000000000,F,12.000000000000,0.000000000000,12.000000000000,0.000000000000,0.000000000000,0.500000000000,3,1,Cr_minus"
        );
        assert_eq!(lines.len(), 3);
    }

    #[test]
    fn event_log_quotes_names_with_commas_and_names_the_command() {
        let csv = events_csv(&run());
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "t,follower,event,region,command,plant_state");
        assert_eq!(
            lines[1],
            "0.000000000,F,\"O[3,1]\",\"R[3,1]\",Cr_minus,\"R[3,1]\""
        );
        assert_eq!(
            lines[2],
            "0.000000000,F,Cr_minus,\"R[3,1]\",Cr_minus,\"d[2,1]\""
        );
        // No answer at t = 1: the command is empty.
        assert_eq!(lines[3], "1.000000000,F,\"O[2,1]\",\"R[2,1]\",,\"R[2,1]\"");
    }

    #[test]
    fn table_lists_runs_and_problems() {
        let mut r = run();
        let t = runs_table(&[RunSummary::of(&r)]);
        assert!(t.lines().nth(1).unwrap().starts_with("s         F"), "{t}");
        assert!(t.contains("never") && t.contains("9.000"), "{t}");
        r.problems.push(Problem {
            t: 1.25,
            follower: Some(0),
            region: Some(region(2, 1)),
            kind: ProblemKind::Stall,
            message: "stuck".into(),
        });
        let t = runs_table(&[RunSummary::of(&r)]);
        assert!(t.ends_with("  s: F t = 1.25 s in R[2,1]: stuck\n"), "{t}");
    }
}
