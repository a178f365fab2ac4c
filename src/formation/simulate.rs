//! The team in continuous time: every follower integrated under its own
//! multi-affine controller, region crossings of any follower turned into
//! that follower's observation event at its own time, and the joint
//! supervisor stepped on them. The result is a [`Run`], the type a single
//! follower's run has too.
//!
//! How it runs:
//! - the starts (each in its follower's frame) are checked by the one rule
//!   of every team start, [`FormationModel::check_placement`] (an unsafe
//!   placement is refused naming the pair); the supervisor takes the
//!   placement events `k.P[i,j]` in follower order and must admit them;
//! - the supervisor is maximally permissive, so a run needs a choice: a
//!   [`MoveRule`] makes it from the followers' local plant states — the
//!   team's rule is [`super::policy::TeamPolicy`], live by construction,
//!   which the generated team controller (`lower::team`, `emit::rust::team`) looks up in
//!   the same table. At every event time the rule is asked until it waits;
//!   every command must be allowed by the run's supervisor (else a
//!   `Blocked` problem), and every follower at rest holds with C0, which the
//!   supervisor must allow too;
//! - between two events every follower's field is fixed. Each follower is
//!   integrated by the single-follower simulator's [`integrate_segment`]
//!   (same Dormand–Prince scheme and crossing location) up to its own next
//!   crossing; the earliest crossing over the team is the next event, and
//!   the others are integrated up to that time. The crossing follower's
//!   observation goes to the supervisor;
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
//!   observation the supervisor refuses, |u| outside a follower's bound, and
//!   a follower outside ring 1 at the end. Entering a region that conflicts
//!   with the region another follower is physically in at that moment
//!   (whatever the supervisor believes) is reported as `RegionConflict`: the
//!   region-level guarantee the supervisor is meant to give.

use serde::Serialize;

use super::policy::MoveRule;
use super::team::FormationModel;
use crate::des::{Automaton, EventId, StateId};
use crate::hybrid::certificate::CertificateTable;
use crate::hybrid::geometry::{Edge, Label, Region, norm};
use crate::hybrid::plant_model::{PlantEvent, PlantState, event_map};
use crate::hybrid::run::{
    ClosestPair, FollowerRun, Problem, ProblemKind, Run, RunEvent, RunLeader, Sample,
};
use crate::hybrid::simulate::{DENSE_POINTS, DenseOutput, SegmentEnd, integrate_segment};

/// One run of the team to make.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TeamScenario {
    pub name: String,
    /// The name of the supervisor that drives it (for the run's record).
    pub supervisor: String,
    /// Each follower's start in its own frame (m), in follower order.
    pub starts: Vec<[f64; 2]>,
    pub duration: f64,
    /// Commands to issue first, in order, each as soon as the supervisor
    /// enables it and its follower is at rest (before the rule is asked);
    /// for replaying a chosen run, such as a counterexample.
    pub script: Vec<(usize, Label)>,
    /// End the run as soon as the team is in formation (every follower at
    /// rest in ring 1) instead of holding it there until the duration: for
    /// checks over many placements, where the rest is C0 holding.
    pub until_formation: bool,
}

/// Why a team run cannot start.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TeamSimError {
    #[error("scenario `{0}`: give one start per follower")]
    WrongStarts(String),
    #[error("scenario `{scenario}`: the duration must be a positive number of seconds")]
    BadTimes { scenario: String },
    #[error("scenario `{scenario}`: {source}")]
    Unsafe {
        scenario: String,
        source: super::team::FormationError,
    },
    #[error("scenario `{scenario}`: the supervisor refuses this placement ({event})")]
    Refused { scenario: String, event: String },
}

/// A supervisor over the joint plant's events, as a run steps it: an
/// explicit automaton ([`ExplicitSupervisor`]) or a formation's symbolic
/// supervisor (`symbolic_team::SymbolicTeam`, whose state is the joint
/// state itself).
pub trait JointSupervisor {
    /// Its initial state, `None` when it is empty.
    fn start(&self) -> Option<Vec<StateId>>;
    /// Its state after follower k's plant event `e` in state `s`, when it
    /// allows the event.
    fn after(&self, s: &[StateId], k: usize, e: EventId) -> Option<Vec<StateId>>;
}

/// An explicit supervisor automaton over the joint plant's events.
pub struct ExplicitSupervisor<'a> {
    sup: &'a Automaton,
    /// `to_sup[k][e]`: the supervisor's id of follower k's plant event e.
    to_sup: Vec<Vec<Option<EventId>>>,
}

impl<'a> ExplicitSupervisor<'a> {
    pub fn new(model: &FormationModel, sup: &'a Automaton) -> Self {
        ExplicitSupervisor {
            sup,
            to_sup: model
                .plants
                .iter()
                .map(|p| event_map(p.automaton(), sup))
                .collect(),
        }
    }
}

impl JointSupervisor for ExplicitSupervisor<'_> {
    fn start(&self) -> Option<Vec<StateId>> {
        self.sup.initial().first().map(|&s| vec![s])
    }

    /// An event outside its alphabet is not restricted.
    fn after(&self, s: &[StateId], k: usize, e: EventId) -> Option<Vec<StateId>> {
        match self.to_sup[k][e as usize] {
            None => Some(s.to_vec()),
            Some(se) => self.sup.successor(s[0], se).map(|x| vec![x]),
        }
    }
}

/// The run's supervisor and its current state.
struct Guide<'a> {
    sup: &'a dyn JointSupervisor,
    s: Vec<StateId>,
}

impl Guide<'_> {
    fn after(&self, k: usize, e: EventId) -> Option<Vec<StateId>> {
        self.sup.after(&self.s, k, e)
    }
}

/// One follower's continuous and discrete state.
struct Body {
    y: [f64; 2],
    region: Region,
    label: Label,
    /// Its local plant state.
    local: StateId,
    /// When the active exit label must have crossed by.
    deadline: Option<f64>,
    /// The steps of the current slice.
    steps: Vec<DenseOutput>,
    run: FollowerRun,
}

/// Simulates the team under `sup` (a supervisor over the joint plant's
/// events, e.g. the monolithic one) from `scenario`, with moves chosen by
/// `rule` (see the module header).
pub fn simulate_team(
    model: &FormationModel,
    certs: &[CertificateTable],
    sup: &Automaton,
    rule: &dyn MoveRule,
    scenario: &TeamScenario,
) -> Result<Run, TeamSimError> {
    simulate_team_with(
        model,
        certs,
        &ExplicitSupervisor::new(model, sup),
        rule,
        scenario,
    )
}

/// [`simulate_team`] under any [`JointSupervisor`] (a formation's symbolic
/// supervisor).
pub fn simulate_team_with(
    model: &FormationModel,
    certs: &[CertificateTable],
    sup: &dyn JointSupervisor,
    rule: &dyn MoveRule,
    scenario: &TeamScenario,
) -> Result<Run, TeamSimError> {
    let fs = &model.formation.followers;
    let n = fs.len();
    let name = scenario.name.clone();
    if scenario.starts.len() != n {
        return Err(TeamSimError::WrongStarts(name));
    }
    if !(scenario.duration.is_finite() && scenario.duration > 0.0) {
        return Err(TeamSimError::BadTimes { scenario: name });
    }
    let regions =
        model
            .check_placement(&scenario.starts)
            .map_err(|source| TeamSimError::Unsafe {
                scenario: name.clone(),
                source,
            })?;
    let Some(s0) = sup.start() else {
        return Err(TeamSimError::Refused {
            scenario: name,
            event: "the supervisor is empty".into(),
        });
    };
    let mut guide = Guide { sup, s: s0 };
    let mut events = Vec::new();
    let leader_at = |k: usize| [-fs[k].offset[0], -fs[k].offset[1]];
    let mut bodies: Vec<Body> = Vec::with_capacity(n);
    for (k, f) in fs.iter().enumerate() {
        let fp = &model.plants[k];
        let r = regions[k];
        let place = PlantEvent::Place(r);
        let e = fp
            .plant
            .event(place)
            .expect("every region has its placement");
        let unplaced = fp.plant.state(PlantState::Unplaced);
        let local = unplaced.and_then(|u| fp.plant.successor(u, place));
        let (Some(next), Some(local)) = (guide.after(k, e), local) else {
            return Err(TeamSimError::Refused {
                scenario: name,
                event: format!("{}.{place}", f.name),
            });
        };
        guide.s = next;
        events.push(RunEvent {
            t: 0.0,
            follower: k,
            event: place,
            state: fp.state(local),
        });
        let start = scenario.starts[k];
        bodies.push(Body {
            y: start,
            region: r,
            label: Label::C0,
            local,
            deadline: None,
            steps: Vec::new(),
            run: FollowerRun {
                name: f.name.clone(),
                prefix: fp.plant.prefix.clone(),
                offset: f.offset,
                start,
                start_region: r,
                samples: Vec::new(),
                regions_visited: vec![r],
                reached_ring1_at: (r.i == 1).then_some(0.0),
                final_distance: norm(start),
                final_region: r,
                max_speed: 0.0,
                min_leader_distance: Some(norm([
                    start[0] - leader_at(k)[0],
                    start[1] - leader_at(k)[1],
                ])),
            },
        });
    }
    let mut run = TeamRun {
        model,
        problems: Vec::new(),
        min_pair: (f64::INFINITY, 0, 0, 0.0),
        reported_pairs: Vec::new(),
        reported_leader: vec![false; n],
    };
    let mut t = 0.0;
    let mut script = scenario.script.clone();
    let mut locals: Vec<StateId> = bodies.iter().map(|b| b.local).collect();
    let mut started = false;
    'run: loop {
        // Commands at this instant: the script's first, then the rule's,
        // until the rule waits (one command per follower at most).
        let mut issued = 0;
        loop {
            let (k, label, scripted) = match script.first() {
                Some(&(k, label))
                    if bodies[k].label == Label::C0
                        && model.plants[k]
                            .plant
                            .event(PlantEvent::Command(label))
                            .and_then(|e| guide.after(k, e))
                            .is_some() =>
                {
                    (k, label, true)
                }
                _ => {
                    for (k, b) in bodies.iter().enumerate() {
                        locals[k] = b.local;
                    }
                    match rule.decide(&locals) {
                        Some((k, label)) => (k, label, false),
                        None => break,
                    }
                }
            };
            if scripted {
                script.remove(0);
            }
            let fp = &model.plants[k];
            let cmd = PlantEvent::Command(label);
            let allowed = (bodies[k].label == Label::C0 && label != Label::C0)
                .then(|| fp.plant.event(cmd))
                .flatten()
                .and_then(|e| {
                    Some((
                        guide.after(k, e)?,
                        fp.automaton().successor(bodies[k].local, e)?,
                    ))
                });
            let Some((s, local)) = allowed else {
                run.problem(
                    t,
                    Some(k),
                    Some(bodies[k].region),
                    ProblemKind::Blocked,
                    format!(
                        "the move rule commands {}.{cmd} in {}, which the supervisor or the plant refuses",
                        fs[k].name, bodies[k].region
                    ),
                );
                break 'run;
            };
            guide.s = s;
            let b = &mut bodies[k];
            let cert = certs[k]
                .get(b.region, label)
                .expect("the plant offers only certified labels");
            b.label = label;
            b.local = local;
            b.deadline = cert
                .exit_time_bound
                .map(|bound| t + bound * (1.0 + 1e-6) + 1e-9);
            events.push(RunEvent {
                t,
                follower: k,
                event: cmd,
                state: fp.state(local),
            });
            issued += 1;
            if issued > n + scenario.script.len() {
                run.problem(
                    t,
                    Some(k),
                    Some(bodies[k].region),
                    ProblemKind::Blocked,
                    "the move rule keeps commanding at one instant".to_string(),
                );
                break 'run;
            }
        }
        for (k, f) in fs.iter().enumerate() {
            let b = &bodies[k];
            if b.label != Label::C0 {
                continue;
            }
            let hold = model.plants[k].plant.event(PlantEvent::Command(Label::C0));
            if hold.and_then(|e| guide.after(k, e)).is_none() {
                run.problem(
                    t,
                    Some(k),
                    Some(b.region),
                    ProblemKind::Blocked,
                    format!(
                        "the supervisor enables neither a move nor C0 for {} in {}",
                        f.name, b.region
                    ),
                );
                break 'run;
            }
        }
        if !started {
            // The first sample of each follower, under the controller the
            // first decisions gave it (as a single follower's run starts).
            started = true;
            for (k, b) in bodies.iter_mut().enumerate() {
                let v = field_at(model, certs, k, b);
                sample(b, t, v);
            }
        }
        if t >= scenario.duration {
            break;
        }
        if scenario.until_formation
            && bodies.iter().enumerate().all(|(k, b)| {
                b.label == Label::C0 && model.plants[k].automaton().is_marked(b.local)
            })
        {
            break;
        }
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
        // Each moving follower up to its own next crossing (tentatively);
        // the earliest of them is the next event. A holding follower's C0
        // keeps it in its region (its certificate), so it is integrated only
        // up to that event; should it cross all the same, its crossing is
        // earlier and everybody is integrated up to it instead.
        let mut tentative: Vec<Option<Segment>> = bodies
            .iter()
            .enumerate()
            .map(|(k, b)| (b.label != Label::C0).then(|| advance(k, b, scenario.duration)))
            .collect();
        let crossing_at = |x: &Option<Segment>| {
            x.as_ref()
                .filter(|x| !matches!(x.2, SegmentEnd::Horizon))
                .map(|x| x.0)
        };
        let mut first = (0..n)
            .filter_map(|k| crossing_at(&tentative[k]).map(|at| (at, k)))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, k)| k);
        let mut t_next = first.map_or(scenario.duration, |k| crossing_at(&tentative[k]).unwrap());
        for k in 0..n {
            if tentative[k].is_none() {
                let real = advance(k, &bodies[k], t_next);
                if !matches!(real.2, SegmentEnd::Horizon) && real.0 < t_next {
                    // A holder crossed (a broken certificate): it is first.
                    first = Some(k);
                    t_next = real.0;
                }
                tentative[k] = Some(real);
            }
        }
        let mut crossing: Option<(usize, SegmentEnd)> = None;
        for k in 0..n {
            let mine = tentative[k].take().expect("every follower was integrated");
            // The tentative run is the real one for the earliest crossing,
            // and for everybody whose run ends at the next event already.
            let (yk, end, steps) = if Some(k) == first || mine.0 == t_next {
                (mine.1, mine.2, mine.3)
            } else {
                let (_, yk, end, steps) = advance(k, &bodies[k], t_next);
                (yk, end, steps)
            };
            let b = &mut bodies[k];
            b.y = yk;
            b.steps = steps;
            // The first crossing; without one, a rounding-close one.
            let crossed = !matches!(end, SegmentEnd::Horizon);
            if Some(k) == first || (crossed && crossing.is_none() && first.is_none()) {
                crossing = Some((k, end));
            }
        }
        for (k, b) in bodies.iter_mut().enumerate() {
            record_steps(model, certs, k, b, &mut run, t_next);
        }
        run.measure(&mut bodies, t, t_next);
        t = t_next;
        let Some((k, end)) = crossing else {
            continue;
        };
        let fname = &fs[k].name;
        let b = &mut bodies[k];
        let edge: Edge = match end {
            SegmentEnd::Crossed(e) => e,
            SegmentEnd::Stall => {
                let message = format!(
                    "{fname} under {} did not leave {} within its certified exit-time bound",
                    b.label.event_name(),
                    b.region
                );
                run.problem(t, Some(k), Some(b.region), ProblemKind::Stall, message);
                break 'run;
            }
            SegmentEnd::IntegratorFailure => {
                let message = format!("{fname}: the step size fell below 1e-10 s");
                let kind = ProblemKind::IntegratorFailure;
                run.problem(t, Some(k), Some(b.region), kind, message);
                break 'run;
            }
            SegmentEnd::Horizon => unreachable!("a horizon end is not a crossing"),
        };
        if b.label.exit_edge() != Some(edge) {
            let message = format!(
                "{fname} under {} left {} through {}",
                b.label.event_name(),
                b.region,
                edge.name()
            );
            run.problem(t, Some(k), Some(b.region), ProblemKind::WrongExit, message);
            break 'run;
        }
        let Some(next) = fs[k].design.partition.neighbour(b.region, edge) else {
            let message = format!("{fname} left its control horizon");
            run.problem(
                t,
                Some(k),
                Some(b.region),
                ProblemKind::LeftHorizon,
                message,
            );
            break 'run;
        };
        b.region = next;
        b.label = Label::C0;
        b.deadline = None;
        if b.run.regions_visited.last() != Some(&next) {
            b.run.regions_visited.push(next);
        }
        if next.i == 1 && b.run.reached_ring1_at.is_none() {
            b.run.reached_ring1_at = Some(t);
        }
        for (l, other) in fs.iter().enumerate() {
            let r = if l == k { continue } else { bodies[l].region };
            if model.conflict(k, next, l, r) {
                run.problem(
                    t,
                    Some(k),
                    Some(next),
                    ProblemKind::RegionConflict,
                    format!(
                        "{fname} entered {next} while {} is in {r}: a conflicting pair of regions",
                        other.name
                    ),
                );
            }
        }
        let fp = &model.plants[k];
        let obs = PlantEvent::Observe(next);
        let b = &mut bodies[k];
        let allowed = fp
            .plant
            .event(obs)
            .and_then(|e| Some((guide.after(k, e)?, fp.automaton().successor(b.local, e)?)));
        let Some((s, local)) = allowed else {
            run.problem(
                t,
                Some(k),
                Some(next),
                ProblemKind::RejectedObservation,
                format!("the supervisor refuses {fname}.{obs}"),
            );
            break 'run;
        };
        guide.s = s;
        b.local = local;
        events.push(RunEvent {
            t,
            follower: k,
            event: obs,
            state: fp.state(local),
        });
    }
    // The last sample of everyone at the end.
    for (k, b) in bodies.iter_mut().enumerate() {
        if b.run.samples.last().is_none_or(|s| s.t < t) {
            let v = field_at(model, certs, k, b);
            sample(b, t, v);
        }
    }
    let (d, a, b, when) = run.min_pair;
    let mut out = Run {
        name: scenario.name.clone(),
        supervisor: scenario.supervisor.clone(),
        // A run that ended in formation early was asked for up to then.
        duration: if scenario.until_formation {
            t.min(scenario.duration)
        } else {
            scenario.duration
        },
        end_time: t,
        d_min: model.formation.d_min,
        leader: Some(RunLeader {
            position: [0.0, 0.0],
            regions: model.leader_regions.clone(),
        }),
        followers: bodies
            .into_iter()
            .map(|b| FollowerRun {
                final_distance: norm(b.y),
                final_region: b.region,
                ..b.run
            })
            .collect(),
        events,
        problems: run.problems,
        closest_pair: (n >= 2).then_some(ClosestPair {
            followers: [a, b],
            distance: d,
            t: when,
        }),
    };
    out.check_goal();
    Ok(out)
}

/// Where a follower's integration up to some time ended: the time, the
/// state, how, and the steps on the way.
type Segment = (f64, [f64; 2], SegmentEnd, Vec<DenseOutput>);

/// The field of follower k's active controller at its position.
fn field_at(model: &FormationModel, certs: &[CertificateTable], k: usize, b: &Body) -> [f64; 2] {
    let g = model.formation.followers[k]
        .design
        .partition
        .region(b.region.i, b.region.j);
    let u = certs[k]
        .get(b.region, b.label)
        .expect("certified")
        .vertex_values;
    g.interpolate(&u, b.y)
}

fn sample(b: &mut Body, t: f64, v: [f64; 2]) {
    b.run.max_speed = b.run.max_speed.max(norm(v));
    b.run.samples.push(Sample {
        t,
        x: b.y,
        v,
        region: b.region,
        label: b.label,
    });
}

/// A sample at every step end of follower k's slice (up to `t1`), and the
/// velocity bound checked there (once per slice).
fn record_steps(
    model: &FormationModel,
    certs: &[CertificateTable],
    k: usize,
    b: &mut Body,
    run: &mut TeamRun,
    t1: f64,
) {
    let f = &model.formation.followers[k];
    let g = f.design.partition.region(b.region.i, b.region.j);
    let u = certs[k]
        .get(b.region, b.label)
        .expect("certified")
        .vertex_values;
    let mut reported = false;
    let ends: Vec<(f64, [f64; 2])> = b
        .steps
        .iter()
        .map(|d| (d.t_end(), d.at(d.t_end())))
        .filter(|&(t, _)| t <= t1)
        .collect();
    for (t, y) in ends {
        let v = g.interpolate(&u, y);
        b.run.max_speed = b.run.max_speed.max(norm(v));
        b.run.samples.push(Sample {
            t,
            x: y,
            v,
            region: b.region,
            label: b.label,
        });
        if !reported && f.design.bound.slack(v) <= 0.0 {
            reported = true;
            run.problem(
                t,
                Some(k),
                Some(b.region),
                ProblemKind::VelocityBound,
                format!(
                    "{}'s velocity ({:.4}, {:.4}), speed {:.4}, is outside the bound {}",
                    f.name,
                    v[0],
                    v[1],
                    norm(v),
                    f.design.bound.describe()
                ),
            );
        }
    }
}

struct TeamRun<'a> {
    model: &'a FormationModel,
    problems: Vec<Problem>,
    min_pair: (f64, usize, usize, f64),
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
    fn problem(
        &mut self,
        t: f64,
        follower: Option<usize>,
        region: Option<Region>,
        kind: ProblemKind,
        message: String,
    ) {
        self.problems.push(Problem {
            t,
            follower,
            region,
            kind,
            message,
        });
    }

    fn leader_frame(&self, k: usize, y: [f64; 2]) -> [f64; 2] {
        let o = self.model.formation.followers[k].offset;
        [y[0] + o[0], y[1] + o[1]]
    }

    /// Separation over the slice [t0, t1].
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
                            None,
                            None,
                            ProblemKind::Separation,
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
            let b = &mut bodies[k];
            let mut m = b.run.min_leader_distance.unwrap_or(f64::INFINITY);
            for d in &b.steps {
                m = m.min(d.min_distance_to(leader));
            }
            b.run.min_leader_distance = Some(m);
            if m < d_min && !self.reported_leader[k] {
                self.reported_leader[k] = true;
                let region = bodies[k].region;
                self.problem(
                    t1,
                    Some(k),
                    Some(region),
                    ProblemKind::LeaderSeparation,
                    format!(
                        "{} came within {m:.4} m of the leader, closer than d_min = {d_min} m",
                        fs[k].name
                    ),
                );
            }
        }
    }
}
