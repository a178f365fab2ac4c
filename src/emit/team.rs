//! The files of a team run (several followers, `crate::formation`), as
//! strings: `trajectory.csv` with one row per follower per sample (all
//! followers sampled at the same times), `summary.json` (per follower the
//! time to ring 1 and the final distance; for the run the minimum pairwise
//! distance and the problems) and the conflicting region pairs for
//! `report.json`. Deterministic: fixed decimals in CSV, fields in a fixed
//! order, rows in simulation order then follower order.

use serde::Serialize;

use crate::formation::model::FormationModel;
use crate::formation::simulate::{TeamProblemKind, TeamResult};

// Times and positions are written as a single vehicle's run writes them.
use super::sim::{T_DECIMALS, X_DECIMALS, fixed};

/// Header `t,follower,x,y,X,Y,ring,sector,label`: the time (s), the
/// follower, its position in its own frame (x, y) and in the leader's frame
/// (X, Y), its region and the controller it runs.
pub fn trajectory_csv(run: &TeamResult) -> String {
    let mut out = String::from("t,follower,x,y,X,Y,ring,sector,label\n");
    for s in &run.samples {
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{},{}\n",
            fixed(s.t, T_DECIMALS),
            s.follower,
            fixed(s.x, X_DECIMALS),
            fixed(s.y, X_DECIMALS),
            fixed(s.big_x, X_DECIMALS),
            fixed(s.big_y, X_DECIMALS),
            s.ring,
            s.sector,
            s.label
        ));
    }
    out
}

#[derive(Serialize)]
pub struct FollowerEntry<'a> {
    follower: &'a str,
    start: [f64; 2],
    reached_ring1_at: Option<f64>,
    final_distance: f64,
    final_region: String,
    min_leader_distance: f64,
}

#[derive(Serialize)]
pub struct ProblemEntry<'a> {
    t: f64,
    kind: TeamProblemKind,
    message: &'a str,
}

/// A team run's summary, as `summary.json` holds it (and `simulate
/// --format json` prints it).
#[derive(Serialize)]
pub struct Summary<'a> {
    scenario: &'a str,
    duration: f64,
    end_time: f64,
    clean: bool,
    followers: Vec<FollowerEntry<'a>>,
    /// `null` for a single follower (no pair).
    min_pair_distance: Option<f64>,
    min_pair: Option<[&'a str; 2]>,
    min_pair_time: Option<f64>,
    samples: usize,
    events: usize,
    problems: Vec<ProblemEntry<'a>>,
}

/// `summary.json`, pretty-printed, ending with a line break.
pub fn summary_json(run: &TeamResult) -> String {
    let mut out = serde_json::to_string_pretty(&summary(run)).unwrap_or_else(|_| "{}".into());
    out.push('\n');
    out
}

/// The summary of `run`.
pub fn summary(run: &TeamResult) -> Summary<'_> {
    Summary {
        scenario: &run.scenario.name,
        duration: run.scenario.duration,
        end_time: run.end_time,
        clean: run.problems.is_empty(),
        followers: run
            .followers
            .iter()
            .zip(&run.scenario.starts)
            .map(|(f, &start)| FollowerEntry {
                follower: &f.follower,
                start,
                reached_ring1_at: f.reached_ring1_at,
                final_distance: f.final_distance,
                final_region: f.final_region.to_string(),
                min_leader_distance: f.min_leader_distance,
            })
            .collect(),
        min_pair_distance: run.closest_pair().map(|p| p.distance),
        min_pair: run.closest_pair().map(|p| p.followers),
        min_pair_time: run.closest_pair().map(|p| p.t),
        samples: run.samples.len(),
        events: run.events.len(),
        problems: run
            .problems
            .iter()
            .map(|p| ProblemEntry {
                t: p.t,
                kind: p.kind,
                message: &p.message,
            })
            .collect(),
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct PairEntry {
    first: String,
    second: String,
    count: usize,
    /// [region of first, region of second, footprint distance (m)].
    pairs: Vec<(String, String, f64)>,
}

#[derive(Clone, Debug, Serialize)]
pub struct LeaderEntry {
    follower: String,
    leader_regions: Vec<String>,
    forbidden: Vec<(String, f64)>,
}

/// The separation facts of a formation (the `formations` entries of `report.json`).
#[derive(Clone, Debug, Serialize)]
pub struct Separation {
    d_min: f64,
    conflicts: Vec<PairEntry>,
    leader: Vec<LeaderEntry>,
}

/// The separation part of `report.json`: the conflicting region pairs of
/// every pair of followers and each follower's leader-forbidden regions.
pub fn separation_json(model: &FormationModel) -> String {
    let mut out = serde_json::to_string_pretty(&separation(model)).unwrap_or_else(|_| "{}".into());
    out.push('\n');
    out
}

/// A formation in `report.json`: its name, followers and offsets, and its
/// separation facts (as [`separation_json`]).
#[derive(Clone, Debug, Serialize)]
pub struct FormationEntry {
    pub name: String,
    /// (follower, offset in the leader's frame (m)).
    pub followers: Vec<(String, [f64; 2])>,
    /// Each follower's own design (followers may differ), in follower order.
    pub designs: Vec<FollowerDesignEntry>,
    #[serde(flatten)]
    pub separation: Separation,
}

/// A follower's design in `report.json`: its partition and velocity bound.
#[derive(Clone, Debug, Serialize)]
pub struct FollowerDesignEntry {
    pub follower: String,
    /// Ring radii r_0 < … < r_M (m); the last is the horizon.
    pub radii: Vec<f64>,
    pub sectors: usize,
    pub bound: String,
}

/// [`FormationEntry`] of the formation `name`.
pub fn formation_entry(name: &str, model: &FormationModel) -> FormationEntry {
    FormationEntry {
        name: name.to_string(),
        followers: model
            .formation
            .followers
            .iter()
            .map(|f| (f.name.clone(), f.offset))
            .collect(),
        designs: model
            .formation
            .followers
            .iter()
            .map(|f| FollowerDesignEntry {
                follower: f.name.clone(),
                radii: f.design.partition.radii().to_vec(),
                sectors: f.design.partition.sectors(),
                bound: f.design.bound.describe(),
            })
            .collect(),
        separation: separation(model),
    }
}

/// The separation facts: every pair of followers' conflicting regions and
/// each follower's leader-forbidden regions.
pub fn separation(model: &FormationModel) -> Separation {
    let fs = &model.formation.followers;
    Separation {
        d_min: model.formation.d_min,
        conflicts: model
            .conflicts
            .iter()
            .map(|c| PairEntry {
                first: fs[c.first].name.clone(),
                second: fs[c.second].name.clone(),
                count: c.pairs.len(),
                pairs: c
                    .pairs
                    .iter()
                    .map(|(a, b, d)| (a.to_string(), b.to_string(), *d))
                    .collect(),
            })
            .collect(),
        leader: fs
            .iter()
            .enumerate()
            .map(|(k, f)| LeaderEntry {
                follower: f.name.clone(),
                leader_regions: model.leader_regions[k]
                    .iter()
                    .map(|r| r.to_string())
                    .collect(),
                forbidden: model.leader_forbidden[k]
                    .iter()
                    .map(|(r, d)| (r.to_string(), *d))
                    .collect(),
            })
            .collect(),
    }
}
