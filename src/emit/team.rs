//! A formation's facts for `report.json`: its followers, their offsets and
//! designs, the conflicting region pairs of every pair of followers and
//! each follower's leader-forbidden regions. (A team's run has the same
//! files as a single follower's: `emit::sim`.)

use serde::Serialize;

use crate::formation::team::FormationModel;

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
