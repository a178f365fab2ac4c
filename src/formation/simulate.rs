//! The team in continuous time: every follower integrated under its own
//! multi-affine controller, region crossings of any follower turned into
//! that follower's observation event at its own time, and the joint
//! supervisor stepped on them.
//!
//! How it runs:
//! - the start of each follower (in its own frame) is located and the start
//!   is checked ([`FormationModel::check_start`]: an unsafe placement is
//!   refused naming the pair); the supervisor takes the placement events
//!   `k.P[i,j]` in follower order and must admit them;
//! - the supervisor is maximally permissive, so a run needs a choice; it is
//!   made from the modular supervisor's modules alone ([`TeamChoice`]: per
//!   follower the exit label that most lowers its own module's rank, among
//!   those every sharing module and the run's supervisor enable, followers
//!   asked in order), which is what the generated team controller computes
//!   too (`emit::team_rust`). With one move at a time that is one follower
//!   moving, the rest holding in their regions with C0;
//! - between two events every follower's field is fixed. Each follower is
//!   integrated by the single-follower simulator's [`integrate_segment`]
//!   (same Dormand–Prince scheme and crossing location) up to its own next
//!   crossing; the earliest crossing over the team is the next event, and
//!   the others are integrated up to that time. The crossing follower's
//!   observation goes to the supervisor, which may then command anyone;
//! - separation is measured on the trajectories themselves: the pairwise
//!   distances in the leader's frame are evaluated on every follower's dense
//!   output at the ends and [`DENSE_POINTS`] interior points of every step
//!   of any follower (steps are at most 0.25 s long, so at |u| < 1.5 m/s two
//!   consecutive evaluation times are at most 0.03 s and 0.09 m of relative
//!   motion apart); the distance to the leader uses the single-follower
//!   simulator's closest-approach search on each step. Coming closer than
//!   d_min to another follower or to the leader is a problem of the run,
//!   as are a crossing through an edge other than the commanded exit (or
//!   any crossing under C0), a stall past the certified exit-time bound, an
//!   observation the supervisor refuses and a supervisor that enables no C0
//!   for a holding follower. Entering a region that conflicts with the
//!   region another follower is physically in at that moment (whatever the
//!   supervisor believes) is reported as `RegionConflict`: the region-level
//!   guarantee the supervisor is meant to give.

use serde::Serialize;

use super::choice::TeamChoice;
use super::model::{FormationModel, Moves};
use crate::des::{Automaton, StateId};
use crate::hybrid::certificate::CertificateTable;
use crate::hybrid::geometry::{Edge, Label, Region, norm};
use crate::hybrid::simulate::{DENSE_POINTS, DenseOutput, SegmentEnd, integrate_segment};

/// One run of the team.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TeamScenario {
    pub name: String,
    /// Each follower's start in its own frame (m), in follower order.
    pub starts: Vec<[f64; 2]>,
    pub duration: f64,
    /// The common sampling period of `trajectory.csv` (s).
    pub sample_period: f64,
    /// Commands to issue first, in order, each as soon as the supervisor
    /// enables it (before the nearest-to-formation choice); for replaying a
    /// chosen run, such as a counterexample.
    pub script: Vec<String>,
}

/// One follower at one sample time.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TeamSample {
    pub t: f64,
    pub follower: String,
    /// Position in the follower's frame.
    pub x: f64,
    pub y: f64,
    /// Position in the leader's frame.
    #[serde(rename = "X")]
    pub big_x: f64,
    #[serde(rename = "Y")]
    pub big_y: f64,
    pub ring: usize,
    pub sector: usize,
    pub label: String,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TeamEvent {
    pub t: f64,
    pub event: String,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum TeamProblemKind {
    Separation,
    /// Two followers are physically in a conflicting pair of regions.
    RegionConflict,
    LeaderSeparation,
    WrongExit,
    Stall,
    LeftHorizon,
    RejectedObservation,
    Blocked,
    IntegratorFailure,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TeamProblem {
    pub t: f64,
    pub kind: TeamProblemKind,
    pub message: String,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FollowerSummary {
    pub follower: String,
    pub reached_ring1_at: Option<f64>,
    /// Distance to the desired position at the end.
    pub final_distance: f64,
    pub final_region: Region,
    pub min_leader_distance: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TeamResult {
    pub scenario: TeamScenario,
    pub samples: Vec<TeamSample>,
    pub events: Vec<TeamEvent>,
    pub problems: Vec<TeamProblem>,
    pub followers: Vec<FollowerSummary>,
    /// The smallest distance between two followers over the run, and when
    /// (infinite for a single follower: see [`TeamResult::closest_pair`]).
    pub min_pair_distance: f64,
    pub min_pair: (String, String),
    pub min_pair_time: f64,
    pub end_time: f64,
}

/// The two followers that came closest in a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosestPair<'a> {
    pub followers: [&'a str; 2],
    /// Their distance (m) and when (s).
    pub distance: f64,
    pub t: f64,
}

impl TeamResult {
    /// The closest pair of followers; `None` when the formation has a
    /// single follower, so that no pair is ever reported that was not
    /// measured.
    pub fn closest_pair(&self) -> Option<ClosestPair<'_>> {
        (self.followers.len() >= 2).then(|| ClosestPair {
            followers: [&self.min_pair.0, &self.min_pair.1],
            distance: self.min_pair_distance,
            t: self.min_pair_time,
        })
    }
}

/// Why a team run cannot start.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TeamSimError {
    #[error("scenario `{0}`: give one start per follower")]
    WrongStarts(String),
    #[error(
        "scenario `{scenario}`: the duration and sample period must be positive numbers of seconds"
    )]
    BadTimes { scenario: String },
    #[error("scenario `{scenario}`: follower `{follower}` starts at ({}, {}), outside its horizon", point[0], point[1])]
    StartOutside {
        scenario: String,
        follower: String,
        point: [f64; 2],
    },
    #[error("scenario `{scenario}`: {source}")]
    Unsafe {
        scenario: String,
        source: super::model::FormationError,
    },
    #[error("scenario `{scenario}`: the supervisor refuses this placement ({event})")]
    Refused { scenario: String, event: String },
    #[error("scenario `{scenario}`: the modules of the choice rule: {message}")]
    Modules { scenario: String, message: String },
}

/// The run's supervisor, stepped by event name.
struct Guide<'a> {
    sup: &'a Automaton,
}

impl Guide<'_> {
    fn step(&self, s: StateId, name: &str) -> Option<StateId> {
        let e = self.sup.alphabet().get(name)?;
        self.sup.successor(s, e)
    }
}

/// One follower's continuous state.
struct Body {
    y: [f64; 2],
    region: Region,
    label: Label,
    /// When the active exit label must have crossed by.
    deadline: Option<f64>,
    ring1_at: Option<f64>,
    min_leader: f64,
    /// The steps of the current slice.
    steps: Vec<DenseOutput>,
}

/// Simulates the team under `sup` (a supervisor over the joint plant's
/// events, e.g. the monolithic one) from `scenario` (see the module header),
/// choosing moves by the modules of `synth::modules(model)`.
pub fn simulate_team(
    model: &FormationModel,
    certs: &[CertificateTable],
    sup: &Automaton,
    scenario: &TeamScenario,
) -> Result<TeamResult, TeamSimError> {
    let modules = super::synth::modules(model).map_err(|e| TeamSimError::Modules {
        scenario: scenario.name.clone(),
        message: e.to_string(),
    })?;
    let choice = TeamChoice::new(&modules, model.len());
    simulate_team_with(model, certs, sup, &choice, scenario)
}

/// [`simulate_team`] with the choice rule's modules already built.
pub fn simulate_team_with(
    model: &FormationModel,
    certs: &[CertificateTable],
    sup: &Automaton,
    choice: &TeamChoice,
    scenario: &TeamScenario,
) -> Result<TeamResult, TeamSimError> {
    let fs = &model.formation.followers;
    let n = fs.len();
    let name = scenario.name.clone();
    if scenario.starts.len() != n {
        return Err(TeamSimError::WrongStarts(name));
    }
    if !(scenario.duration.is_finite()
        && scenario.duration > 0.0
        && scenario.sample_period.is_finite()
        && scenario.sample_period > 0.0)
    {
        return Err(TeamSimError::BadTimes { scenario: name });
    }
    let mut regions = Vec::with_capacity(n);
    for (f, &p) in fs.iter().zip(&scenario.starts) {
        match f.design.partition.locate(p) {
            Some(r) if norm(p) > 0.0 => regions.push(r),
            _ => {
                return Err(TeamSimError::StartOutside {
                    scenario: name,
                    follower: f.name.clone(),
                    point: p,
                });
            }
        }
    }
    model
        .check_start(&regions)
        .map_err(|source| TeamSimError::Unsafe {
            scenario: name.clone(),
            source,
        })?;
    let guide = Guide { sup };
    let (Some(&s0), Some(mut ms)) = (sup.initial().first(), choice.initial()) else {
        return Err(TeamSimError::Refused {
            scenario: name,
            event: "the supervisor is empty".into(),
        });
    };
    let mut s = s0;
    let mut events = Vec::new();
    for (f, r) in fs.iter().zip(&regions) {
        let ev = format!("{}.P[{},{}]", f.name, r.i, r.j);
        match (guide.step(s, &ev), choice.step(&ms, &ev)) {
            (Some(next), Some(m)) => (s, ms) = (next, m),
            _ => {
                return Err(TeamSimError::Refused {
                    scenario: name,
                    event: ev,
                });
            }
        }
        events.push(TeamEvent { t: 0.0, event: ev });
    }
    let leader_at = |k: usize| [-fs[k].offset[0], -fs[k].offset[1]];
    let mut bodies: Vec<Body> = (0..n)
        .map(|k| Body {
            y: scenario.starts[k],
            region: regions[k],
            label: Label::C0,
            deadline: None,
            ring1_at: (regions[k].i == 1).then_some(0.0),
            min_leader: norm([
                scenario.starts[k][0] - leader_at(k)[0],
                scenario.starts[k][1] - leader_at(k)[1],
            ]),
            steps: Vec::new(),
        })
        .collect();
    let mut run = TeamRun {
        model,
        scenario,
        samples: Vec::new(),
        problems: Vec::new(),
        min_pair: (f64::INFINITY, 0, 0, 0.0),
        next_sample: 0.0,
        reported_pairs: Vec::new(),
        reported_leader: vec![false; n],
    };
    let mut t = 0.0;
    let mut script = scenario.script.clone();
    'run: loop {
        // Commands: the enabled moves nearest the formation, one at a time,
        // while one brings the supervisor closer to a marked state.
        while let Some(ev) = script.first() {
            let Some((k, label)) = fs.iter().enumerate().find_map(|(k, f)| {
                let local = ev.strip_prefix(f.name.as_str())?.strip_prefix('.')?;
                Label::from_event_name(local).map(|l| (k, l))
            }) else {
                break;
            };
            let (Some(next), Some(m)) = (guide.step(s, ev), choice.step(&ms, ev)) else {
                break;
            };
            if bodies[k].label != Label::C0 {
                break;
            }
            (s, ms) = (next, m);
            if label != Label::C0 {
                let cert = certs[k]
                    .get(bodies[k].region, label)
                    .expect("the plant offers only certified labels");
                bodies[k].label = label;
                bodies[k].deadline = cert.exit_time_bound.map(|b| t + b * (1.0 + 1e-6) + 1e-9);
            }
            events.push(TeamEvent {
                t,
                event: ev.clone(),
            });
            script.remove(0);
        }
        // The choice rule (module header): followers in order, each holding
        // one asked once; under one move at a time only while nobody moves.
        for (k, f) in fs.iter().enumerate() {
            let moving = bodies.iter().any(|b| b.label != Label::C0);
            if bodies[k].label != Label::C0
                || (moving && model.formation.moves == Moves::OneAtATime)
            {
                continue;
            }
            let Some(label) = choice.choose(&ms, k, &f.name, |ev| guide.step(s, ev).is_some())
            else {
                continue;
            };
            let ev = format!("{}.{}", f.name, label.event_name());
            s = guide
                .step(s, &ev)
                .expect("the choice admits only enabled events");
            ms = choice
                .step(&ms, &ev)
                .expect("the choice admits only enabled events");
            let cert = certs[k]
                .get(bodies[k].region, label)
                .expect("the plant offers only certified labels");
            bodies[k].label = label;
            bodies[k].deadline = cert.exit_time_bound.map(|b| t + b * (1.0 + 1e-6) + 1e-9);
            events.push(TeamEvent { t, event: ev });
        }
        for (k, f) in fs.iter().enumerate() {
            if bodies[k].label == Label::C0 && guide.step(s, &format!("{}.C0", f.name)).is_none() {
                run.problem(
                    t,
                    TeamProblemKind::Blocked,
                    format!(
                        "the supervisor enables neither a move nor C0 for {} in {}",
                        f.name, bodies[k].region
                    ),
                );
                break 'run;
            }
        }
        if t >= scenario.duration {
            break;
        }
        // Each follower up to its own next crossing (tentatively), then the
        // earliest of them is the next event.
        // Follower k from t in its region under its controller, up to
        // `until` (or its crossing): where it ends, its state, how, and
        // the steps on the way.
        let advance = |k: usize, b: &Body, until: f64| {
            let (mut tk, mut yk) = (t, b.y);
            let mut steps = Vec::new();
            let g = fs[k].design.partition.region(b.region.i, b.region.j);
            let u = certs[k]
                .get(b.region, b.label)
                .expect("certified")
                .vertex_values;
            let end = integrate_segment(
                &g,
                &|q| g.interpolate(&u, q),
                &mut tk,
                &mut yk,
                until,
                b.deadline,
                b.label.exit_edge(),
                |_, _, d| steps.push(d.clone()),
            );
            (tk, yk, end, steps)
        };
        let mut tentative: Vec<(f64, [f64; 2], SegmentEnd, Vec<DenseOutput>)> = bodies
            .iter()
            .enumerate()
            .map(|(k, b)| advance(k, b, scenario.duration))
            .collect();
        let first = (0..n)
            .filter(|&k| !matches!(tentative[k].2, SegmentEnd::Horizon))
            .min_by(|&a, &b| tentative[a].0.total_cmp(&tentative[b].0));
        let t_next = first.map_or(scenario.duration, |k| tentative[k].0);
        let mut crossing: Option<(usize, SegmentEnd)> = None;
        for k in 0..n {
            let b = &mut bodies[k];
            // The tentative run is the real one for the earliest crossing,
            // and for everybody when nobody crosses before the end.
            if Some(k) == first || first.is_none() {
                b.y = tentative[k].1;
                b.steps = std::mem::take(&mut tentative[k].3);
                if Some(k) == first {
                    crossing = Some((k, tentative[k].2));
                }
                continue;
            }
            let (_, yk, end, steps) = advance(k, b, t_next);
            b.y = yk;
            b.steps = steps;
            if !matches!(end, SegmentEnd::Horizon) && crossing.is_none() {
                // Rounding put this follower's event at the same time.
                crossing = Some((k, end));
            }
        }
        run.measure(&mut bodies, t, t_next);
        t = t_next;
        let Some((k, end)) = crossing else {
            continue;
        };
        let b = &mut bodies[k];
        let fname = &fs[k].name;
        let edge: Edge = match end {
            SegmentEnd::Crossed(e) => e,
            SegmentEnd::Stall => {
                run.problem(
                    t,
                    TeamProblemKind::Stall,
                    format!(
                        "{fname} under {} did not leave {} within its certified exit-time bound",
                        b.label.event_name(),
                        b.region
                    ),
                );
                break 'run;
            }
            SegmentEnd::IntegratorFailure => {
                run.problem(
                    t,
                    TeamProblemKind::IntegratorFailure,
                    format!("{fname}: the step size fell below 1e-10 s"),
                );
                break 'run;
            }
            SegmentEnd::Horizon => unreachable!("a horizon end is not a crossing"),
        };
        if b.label.exit_edge() != Some(edge) {
            run.problem(
                t,
                TeamProblemKind::WrongExit,
                format!(
                    "{fname} under {} left {} through {}",
                    b.label.event_name(),
                    b.region,
                    edge.name()
                ),
            );
            break 'run;
        }
        let Some(next) = fs[k].design.partition.neighbour(b.region, edge) else {
            run.problem(
                t,
                TeamProblemKind::LeftHorizon,
                format!("{fname} left its control horizon"),
            );
            break 'run;
        };
        b.region = next;
        b.label = Label::C0;
        for (l, other) in fs.iter().enumerate() {
            let r = if l == k { continue } else { bodies[l].region };
            if model.conflict(k, next, l, r) {
                run.problem(
                    t,
                    TeamProblemKind::RegionConflict,
                    format!(
                        "{fname} entered {next} while {} is in {r}: a conflicting pair of regions",
                        other.name
                    ),
                );
            }
        }
        let b = &mut bodies[k];
        b.deadline = None;
        if next.i == 1 && b.ring1_at.is_none() {
            b.ring1_at = Some(t);
        }
        let ev = format!("{fname}.{}", next.observation_name());
        match (guide.step(s, &ev), choice.step(&ms, &ev)) {
            (Some(x), Some(m)) => (s, ms) = (x, m),
            _ => {
                run.problem(
                    t,
                    TeamProblemKind::RejectedObservation,
                    format!("the supervisor or a module refuses {ev}"),
                );
                break 'run;
            }
        }
        events.push(TeamEvent { t, event: ev });
    }
    run.sample_now(&bodies, t);
    let followers = fs
        .iter()
        .zip(&bodies)
        .map(|(f, b)| FollowerSummary {
            follower: f.name.clone(),
            reached_ring1_at: b.ring1_at,
            final_distance: norm(b.y),
            final_region: b.region,
            min_leader_distance: b.min_leader,
        })
        .collect();
    let (d, a, b, when) = run.min_pair;
    Ok(TeamResult {
        scenario: scenario.clone(),
        samples: run.samples,
        events,
        problems: run.problems,
        followers,
        min_pair_distance: d,
        min_pair: (fs[a].name.clone(), fs[b].name.clone()),
        min_pair_time: when,
        end_time: t,
    })
}

struct TeamRun<'a> {
    model: &'a FormationModel,
    scenario: &'a TeamScenario,
    samples: Vec<TeamSample>,
    problems: Vec<TeamProblem>,
    min_pair: (f64, usize, usize, f64),
    next_sample: f64,
    reported_pairs: Vec<(usize, usize)>,
    reported_leader: Vec<bool>,
}

/// The position at `t` on a list of consecutive steps (the last one's end
/// when `t` is past it).
fn position(steps: &[DenseOutput], y_end: [f64; 2], t: f64) -> [f64; 2] {
    let k = steps.partition_point(|d| d.t_end() < t);
    steps.get(k).map_or(y_end, |d| d.at(t))
}

impl TeamRun<'_> {
    fn problem(&mut self, t: f64, kind: TeamProblemKind, message: String) {
        self.problems.push(TeamProblem { t, kind, message });
    }

    fn leader_frame(&self, k: usize, y: [f64; 2]) -> [f64; 2] {
        let o = self.model.formation.followers[k].offset;
        [y[0] + o[0], y[1] + o[1]]
    }

    /// Separation over the slice [t0, t1] and the common samples in it.
    fn measure(&mut self, bodies: &mut [Body], t0: f64, t1: f64) {
        let n = bodies.len();
        let fs = &self.model.formation.followers;
        let d_min = self.model.formation.d_min;
        // Evaluation times: every step's ends and interior points.
        let mut times = vec![t0, t1];
        for b in bodies.iter() {
            for d in &b.steps {
                for m in 0..=DENSE_POINTS {
                    let f = m as f64 / DENSE_POINTS as f64;
                    times.push(d.t_start() + f * (d.t_end() - d.t_start()));
                }
            }
        }
        times.sort_by(f64::total_cmp);
        times.dedup();
        for &t in &times {
            let pos: Vec<[f64; 2]> = (0..n)
                .map(|k| self.leader_frame(k, position(&bodies[k].steps, bodies[k].y, t)))
                .collect();
            for a in 0..n {
                for b in a + 1..n {
                    let d = (pos[a][0] - pos[b][0]).hypot(pos[a][1] - pos[b][1]);
                    if d < self.min_pair.0 {
                        self.min_pair = (d, a, b, t);
                    }
                    if d < d_min && !self.reported_pairs.contains(&(a, b)) {
                        self.reported_pairs.push((a, b));
                        self.problem(
                            t,
                            TeamProblemKind::Separation,
                            format!(
                                "{} and {} are {d:.4} m apart, closer than d_min = {d_min} m",
                                fs[a].name, fs[b].name
                            ),
                        );
                    }
                }
            }
        }
        for k in 0..n {
            let leader = [-fs[k].offset[0], -fs[k].offset[1]];
            for d in &bodies[k].steps {
                bodies[k].min_leader = bodies[k].min_leader.min(d.min_distance_to(leader));
            }
            if bodies[k].min_leader < d_min && !self.reported_leader[k] {
                self.reported_leader[k] = true;
                self.problem(
                    t1,
                    TeamProblemKind::LeaderSeparation,
                    format!(
                        "{} came within {:.4} m of the leader, closer than d_min = {d_min} m",
                        fs[k].name, bodies[k].min_leader
                    ),
                );
            }
        }
        while self.next_sample < t1 {
            let t = self.next_sample;
            for (k, b) in bodies.iter().enumerate() {
                let y = position(&b.steps, b.y, t);
                self.push_sample(k, b, y, t);
            }
            self.next_sample += self.scenario.sample_period;
        }
    }

    fn push_sample(&mut self, k: usize, b: &Body, y: [f64; 2], t: f64) {
        let big = self.leader_frame(k, y);
        self.samples.push(TeamSample {
            t,
            follower: self.model.formation.followers[k].name.clone(),
            x: y[0],
            y: y[1],
            big_x: big[0],
            big_y: big[1],
            ring: b.region.i,
            sector: b.region.j,
            label: b.label.event_name().to_string(),
        });
    }

    /// The final sample of every follower at `t`.
    fn sample_now(&mut self, bodies: &[Body], t: f64) {
        for (k, b) in bodies.iter().enumerate() {
            self.push_sample(k, b, b.y, t);
        }
    }
}
