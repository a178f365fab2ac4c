//! One simulation run, of a single follower or of a team: the one type both
//! simulators produce (`hybrid::simulate` for one follower under its
//! supervisor, `formation::simulate` for a team under a joint supervisor)
//! and every output is made from — `summary.json`, `events.csv`,
//! `trajectory.csv`, `report.json`, `report.html` and the plots. A single
//! follower is a team of one.
//!
//! Frames. Every follower flies in its own relative frame, centred on its
//! desired position; the run's *common frame* is the leader's, in which
//! follower k's frame is translated by its `offset`. A single follower's
//! frame is the common frame (offset 0), and its leader, if any, sits where
//! the scenario puts it; a team's leader is the origin of the common frame.
//! So a point p of follower k is `p + offset` in the common frame, and the
//! leader is `leader − offset` in follower k's frame, whichever kind of run.
//!
//! Everything is data: events and states are [`PlantEvent`]s and
//! [`PlantState`]s with the follower's index, problems name their follower
//! by index; names are made at the edge (`emit::sim`).

use serde::Serialize;

use super::geometry::{Label, Region};
use super::plant_model::{PlantEvent, PlantState};

/// The name of the follower of a single-follower specification (which
/// declares none): the `F` of "leader L, follower F".
pub const SINGLE_FOLLOWER: &str = "F";

/// One point of a follower's trajectory: at an integrator step's end, at a
/// crossing, and at the start and end of the run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Sample {
    pub t: f64,
    /// Position in the follower's own frame (m).
    pub x: [f64; 2],
    /// Velocity (m/s): the field of the region's active controller there.
    pub v: [f64; 2],
    /// The region whose controller produced the velocity: a sample at a
    /// crossing belongs to the region being left.
    pub region: Region,
    pub label: Label,
}

/// One follower of a run and what it did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FollowerRun {
    pub name: String,
    /// The prefix of its plant's event names (`A.` for a formation's
    /// follower A; empty for a single follower's G).
    pub prefix: String,
    /// Its desired position in the common frame (module header).
    pub offset: [f64; 2],
    /// Its start, in its own frame.
    pub start: [f64; 2],
    pub start_region: Region,
    pub samples: Vec<Sample>,
    /// Regions in the order visited (no consecutive repeats).
    pub regions_visited: Vec<Region>,
    /// When it first was in ring 1 (0 when it started there).
    pub reached_ring1_at: Option<f64>,
    /// Its distance to its desired position at the end (m).
    pub final_distance: f64,
    pub final_region: Region,
    /// The largest |u| over its samples (m/s).
    pub max_speed: f64,
    /// Its closest approach to the leader over the whole trajectory (the
    /// closest-approach search on every integrator step), when there is a
    /// leader.
    pub min_leader_distance: Option<f64>,
}

impl FollowerRun {
    /// A point of this follower's frame in the common frame.
    pub fn to_common(&self, p: [f64; 2]) -> [f64; 2] {
        [p[0] + self.offset[0], p[1] + self.offset[1]]
    }

    /// True when the follower ended in its goal, ring 1.
    pub fn in_goal(&self) -> bool {
        self.final_region.i == 1
    }
}

/// One event of the closed loop, of one follower.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RunEvent {
    pub t: f64,
    /// The follower's index in [`Run::followers`].
    pub follower: usize,
    pub event: PlantEvent,
    /// The follower's plant state after the event.
    pub state: PlantState,
}

/// What went wrong in a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
pub enum ProblemKind {
    /// A crossing through an edge other than the commanded exit (or any
    /// crossing under C0); the run stops.
    WrongExit,
    /// |u| outside the velocity bound.
    VelocityBound,
    /// No crossing within the certified exit-time bound; the run stops.
    Stall,
    /// The follower entered the leader's region.
    Collision,
    /// A follower came closer than d_min to the leader.
    LeaderSeparation,
    /// Two followers came closer than d_min.
    Separation,
    /// A follower entered a region that conflicts with the region another
    /// follower is physically in.
    RegionConflict,
    /// The trajectory left the control horizon; the run stops.
    LeftHorizon,
    /// The supervisor enables no controller for a follower; the run stops.
    Blocked,
    /// The supervisor enables several controllers at once (the first in
    /// label order is taken).
    AmbiguousSupervisor,
    /// The supervisor refuses an observation; the run stops.
    RejectedObservation,
    /// The integrator's step size fell below its minimum; the run stops.
    IntegratorFailure,
    /// The run ended with a follower outside its goal (ring 1).
    GoalNotReached,
}

/// One problem: when, of which follower and where, what.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Problem {
    pub t: f64,
    /// The follower it concerns (`None`: the team as a whole, e.g. a pair).
    pub follower: Option<usize>,
    pub region: Option<Region>,
    pub kind: ProblemKind,
    pub message: String,
}

/// The two followers that came closest in a team run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ClosestPair {
    pub followers: [usize; 2],
    /// Their distance (m) and when (s).
    pub distance: f64,
    pub t: f64,
}

/// The leader of a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunLeader {
    /// Its position in the common frame (the origin for a team).
    pub position: [f64; 2],
    /// The regions holding it, per follower (several on a boundary; none
    /// when outside that follower's horizon).
    pub regions: Vec<Vec<Region>>,
}

/// A whole run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Run {
    /// The scenario's name (or the ad-hoc run's).
    pub name: String,
    /// The supervisor that drove it.
    pub supervisor: String,
    /// The simulated time asked for (s).
    pub duration: f64,
    /// When the run ended (s): the duration, or earlier when it stopped on
    /// a problem.
    pub end_time: f64,
    /// The separation d_min the run was measured against (0 without one).
    pub d_min: f64,
    pub leader: Option<RunLeader>,
    pub followers: Vec<FollowerRun>,
    /// Every event of every follower, in time order.
    pub events: Vec<RunEvent>,
    pub problems: Vec<Problem>,
    /// For two or more followers: the closest pair over the run.
    pub closest_pair: Option<ClosestPair>,
}

impl Run {
    /// True when nothing went wrong.
    pub fn clean(&self) -> bool {
        self.problems.is_empty()
    }

    /// When every follower had reached ring 1 (the latest of their times),
    /// if all did.
    pub fn reached_formation_at(&self) -> Option<f64> {
        self.followers
            .iter()
            .map(|f| f.reached_ring1_at)
            .try_fold(0.0f64, |acc, t| t.map(|t| acc.max(t)))
    }

    /// Adds a [`ProblemKind::GoalNotReached`] problem for every follower
    /// that ended outside ring 1. Both simulators call it last, so that "the
    /// team reaches its formation" is a property of every clean run. A run
    /// that stopped early stopped on a problem of its own, which is the
    /// reason and is not repeated.
    pub fn check_goal(&mut self) {
        if self.end_time < self.duration {
            return;
        }
        for (k, f) in self.followers.iter().enumerate() {
            if !f.in_goal() {
                self.problems.push(Problem {
                    t: self.end_time,
                    follower: Some(k),
                    region: Some(f.final_region),
                    kind: ProblemKind::GoalNotReached,
                    message: format!(
                        "{} ended in {}, outside ring 1, {:.3} m from its place",
                        f.name, f.final_region, f.final_distance
                    ),
                });
            }
        }
    }
}
