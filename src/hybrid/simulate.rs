//! The closed-loop simulator of Sec. 7–8: ẋ = u(x) under the multi-affine
//! controller the supervisor selects, with region changes turned into
//! observation events.
//!
//! How it runs:
//! - the plant automaton (G, or the leader plant when the scenario has a
//!   leader) and the supervisor passed in are stepped together on event
//!   names; an event outside the supervisor's alphabet is not restricted by
//!   it (the parallel-composition convention);
//! - the follower starts in the detection state of its region and emits
//!   O\[i,j\]; an enabled Ob (the leader plant's warning) is emitted next;
//! - then the supervisor's enabled controllable event (one that the plant
//!   also enables) picks the controller. Exactly one should be enabled. If
//!   several are, the first in the order C0, Cr_plus, Cr_minus,
//!   Ctheta_plus, Ctheta_minus is taken and an `AmbiguousSupervisor`
//!   problem is recorded; if none is, the run stops with `Blocked`;
//! - the field of the active label in the current region is integrated by
//!   an adaptive Dormand–Prince 5(4) scheme (deterministic: fixed
//!   tolerances, no randomness, no wall clock). The region is fixed during
//!   a step: the region's multi-affine field extends continuously past its
//!   edges (λ clamped, see `RegionGeom::lambdas`), so a step that ends
//!   outside is valid;
//! - crossings are looked for along the whole of each accepted step, not
//!   only at its end: the edge clearances (r_{i+1} − r, r − r_i,
//!   θ_{j+1} − θ, θ − θ_j) are evaluated on the scheme's continuous
//!   extension ([`DenseOutput`], 4th order, free) at [`DENSE_POINTS`] + 1
//!   points of the step and at every local minimum between two of them.
//!   The first part of the step where some clearance is ≤ 0 (at its end or
//!   at an interior minimum: an excursion out and back) holds the crossing,
//!   which is then located by bisection on the continuous extension for
//!   every edge crossed there; the earliest root over all edges is the
//!   crossing. At a corner (two roots within twice the bisection's
//!   resolution) the commanded exit edge is preferred, so the run follows
//!   the supervisor's command when the trajectory leaves through a vertex.
//!   The state just past the crossing starts the next region, which is the
//!   neighbour across the crossed edge (not a point-location guess). One
//!   region's integration is [`integrate_segment`], public so that other
//!   implementations of the field (the generated controller code) can be
//!   driven by the same steps;
//! - problems are reported, not hidden: a crossing through an edge other
//!   than the commanded exit (`WrongExit`, the run stops: the plant and the
//!   continuous state no longer agree), |u| outside the bound
//!   (`VelocityBound`), no crossing within the certificate's exit-time bound
//!   (`Stall`, the run stops), entering the leader's region (`Collision`),
//!   leaving the control horizon (`LeftHorizon`), a supervisor that refuses
//!   an observation (`RejectedObservation`, the run stops).
//!
//! Measurements: `max_speed` is the largest |u| over the samples;
//! `min_leader_distance` is the closest approach to the leader along the
//! whole trajectory (over each step's continuous extension, not only at the
//! samples: a step can be 0.375 m long).
//!
//! A start exactly at the origin is rejected: the field is multi-valued
//! there (see `certificate`), and no certified trajectory reaches it. So is
//! a start nearer the origin than [`ORIGIN_CLEARANCE`]·R_m, where the
//! integrator's absolute tolerance is no longer small against the distance
//! and false wrong exits were reported.

use serde::Serialize;

use super::certificate::CertificateTable;
use super::geometry::{Edge, HybridDesign, Label, Partition, Region, RegionGeom, norm};
use super::plant::{derive_plant, leader_plant};
use super::plant_model::{PlantEvent, PlantModel, PlantState, event_map};
use super::run::{FollowerRun, Problem, ProblemKind, Run, RunEvent, RunLeader, SINGLE_FOLLOWER};
use crate::des::{Automaton, EventId, StateId};
use crate::diagnostics::Diagnostic;

/// One single-follower run to make.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Scenario {
    pub name: String,
    /// The name of the supervisor that drives it (for the run's record).
    pub supervisor: String,
    /// The follower's start in the relative frame (m).
    pub start: [f64; 2],
    /// The leader's fixed position in the relative frame, if it is inside the horizon.
    pub leader: Option<[f64; 2]>,
    /// Simulated time (s).
    pub duration: f64,
}

/// Why a start cannot be flown: the one rule for every start, of a single
/// follower or of a team's follower, in `check`, `build` and `simulate`
/// ([`check_start`]).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StartError {
    #[error(
        "the start ({}, {}) is {} m from the desired position, outside the control horizon of radius {r_max}", short(point[0]), short(point[1]), short(norm(*point))
    )]
    Outside { point: [f64; 2], r_max: f64 },
    #[error("{}", at_place(*distance, *min_distance))]
    AtPlace { distance: f64, min_distance: f64 },
}

/// A coordinate for a message: at most 6 decimals, no trailing zeros.
fn short(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

fn at_place(distance: f64, min_distance: f64) -> String {
    if distance == 0.0 {
        "the start is the desired position itself (the origin of the follower's frame), where the multi-affine field is multi-valued: the follower is at its place already".to_string()
    } else {
        format!(
            "the start is {distance:.2e} m from the desired position, nearer than {min_distance:.2e} m ({ORIGIN_CLEARANCE:e} of the horizon radius), where the integrator's absolute tolerance of {ATOL:e} m is no longer small against the distance: the follower is at its place already"
        )
    }
}

/// The region a start lies in, or why it cannot be flown: inside the
/// horizon (the closed disc, as [`Partition::locate`] has it) and at least
/// [`ORIGIN_CLEARANCE`]·R_m from the desired position (see there).
pub fn check_start(p: &Partition, start: [f64; 2]) -> Result<Region, StartError> {
    let Some(region) = p.locate(start) else {
        return Err(StartError::Outside {
            point: start,
            r_max: p.r_max(),
        });
    };
    let distance = norm(start);
    let min_distance = ORIGIN_CLEARANCE * p.r_max();
    if distance < min_distance {
        return Err(StartError::AtPlace {
            distance,
            min_distance,
        });
    }
    Ok(region)
}

/// Why a scenario cannot be simulated at all.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error(
        "scenario `{scenario}`: the duration must be a positive number of seconds, got {value}"
    )]
    BadDuration { scenario: String, value: f64 },
    #[error("scenario `{scenario}`: {source}")]
    Start {
        scenario: String,
        source: StartError,
    },
    #[error(
        "scenario `{scenario}`: the leader ({}, {}) is outside the control horizon of radius {r_max}; leave it out instead", point[0], point[1]
    )]
    LeaderOutside {
        scenario: String,
        point: [f64; 2],
        r_max: f64,
    },
    #[error("scenario `{scenario}`: the follower starts in the leader's region {region}")]
    StartInLeaderRegion { scenario: String, region: Region },
}

impl SimError {
    pub fn to_diagnostic(&self) -> Diagnostic {
        Diagnostic::error(self.to_string())
            .with_hint("a scenario starts inside the control horizon, away from the desired position and the leader")
    }
}

/// Integrator settings; fixed so that runs are reproducible.
const RTOL: f64 = 1e-9;
/// The absolute error tolerance per step (m). It dominates the relative
/// one below 0.1 m from the origin, which is why starts nearer than
/// [`ORIGIN_CLEARANCE`] are refused.
const ATOL: f64 = 1e-10;
const H_MAX: f64 = 0.25;
const H_MIN: f64 = 1e-10;

/// The least distance of a start from the desired position (the origin of
/// the follower's frame), as a fraction of the horizon radius R_m (2e-5 m
/// for the paper's 20 m). At the origin the field is multi-valued (see
/// `certificate`), and no certified trajectory reaches it. Nearer than this,
/// the absolute tolerance (1e-10 m) is a sizeable fraction of the distance,
/// so the computed angle of the state, and with it the sector edges'
/// clearances, can be off by more than the start's own clearance: starts at
/// 1e-9 m were reported leaving R\[1,1\] through E_theta^- although the exact
/// trajectory stays inside. Such a start is the desired position for any
/// practical purpose; [`StartError::AtPlace`] says so.
pub const ORIGIN_CLEARANCE: f64 = 1e-6;

/// The plant and the supervisor stepped together on the plant's event ids.
struct Loop<'a> {
    plant: &'a PlantModel,
    sup: &'a Automaton,
    /// The supervisor's id of each plant event; `None` for an event outside
    /// its alphabet, which it does not restrict (the parallel-composition
    /// convention).
    to_sup: Vec<Option<EventId>>,
    x: StateId,
    /// The supervisor's current state set (it may be nondeterministic or
    /// have several initial states).
    s: Vec<StateId>,
}

/// Who refused an event.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Refusal {
    Plant,
    Supervisor,
}

impl Loop<'_> {
    fn plant_enables(&self, e: PlantEvent) -> Option<StateId> {
        self.plant.successor(self.x, e)
    }

    /// The supervisor's states after plant event `e`, or `None` when it refuses it.
    fn sup_after(&self, e: EventId) -> Option<Vec<StateId>> {
        let Some(se) = self.to_sup[e as usize] else {
            return Some(self.s.clone());
        };
        let mut next: Vec<StateId> = self
            .s
            .iter()
            .flat_map(|&s| self.sup.targets(s, se).iter().map(|ed| ed.target))
            .collect();
        next.sort_unstable();
        next.dedup();
        (!next.is_empty()).then_some(next)
    }

    /// Both enable `e`.
    fn enables(&self, e: PlantEvent) -> bool {
        self.plant_enables(e).is_some()
            && self
                .plant
                .event(e)
                .is_some_and(|id| self.sup_after(id).is_some())
    }

    fn fire(&mut self, e: PlantEvent) -> Result<(), Refusal> {
        let x = self.plant_enables(e).ok_or(Refusal::Plant)?;
        let id = self.plant.event(e).ok_or(Refusal::Plant)?;
        let s = self.sup_after(id).ok_or(Refusal::Supervisor)?;
        self.x = x;
        self.s = s;
        Ok(())
    }

    fn state(&self) -> PlantState {
        self.plant.meaning(self.x)
    }
}

/// Simulates the scenario under the supervisor (see the module header).
pub fn simulate(
    design: &HybridDesign,
    certs: &CertificateTable,
    supervisor: &Automaton,
    scenario: &Scenario,
) -> Result<Run, SimError> {
    simulate_with_progress(design, certs, supervisor, scenario, &mut |_| {})
}

/// [`simulate`], calling `progress` with the simulated time of every sample
/// as it is taken (non-decreasing, at most the scenario's duration), so a
/// caller can show how far a long run has got. The callback only observes:
/// the run is the same with any callback.
pub fn simulate_with_progress(
    design: &HybridDesign,
    certs: &CertificateTable,
    supervisor: &Automaton,
    scenario: &Scenario,
    progress: &mut dyn FnMut(f64),
) -> Result<Run, SimError> {
    let p = &design.partition;
    let name = scenario.name.clone();
    if !(scenario.duration.is_finite() && scenario.duration > 0.0) {
        return Err(SimError::BadDuration {
            scenario: name,
            value: scenario.duration,
        });
    }
    let start_region = check_start(p, scenario.start).map_err(|source| SimError::Start {
        scenario: name.clone(),
        source,
    })?;
    let leader_region = match scenario.leader {
        None => None,
        Some(l) => Some(p.locate(l).ok_or_else(|| SimError::LeaderOutside {
            scenario: name.clone(),
            point: l,
            r_max: p.r_max(),
        })?),
    };
    if leader_region == Some(start_region) {
        return Err(SimError::StartInLeaderRegion {
            scenario: name,
            region: start_region,
        });
    }
    let plant = match leader_region {
        Some(l) => leader_plant(design, certs, l),
        None => derive_plant(design, certs),
    };
    let x0 = plant
        .state(PlantState::Detect(start_region))
        .expect("every region has a detection state");
    let mut lp = Loop {
        plant: &plant,
        sup: supervisor,
        to_sup: event_map(&plant.automaton, supervisor),
        x: x0,
        s: supervisor.initial().to_vec(),
    };

    let mut sim = Recorder {
        design,
        scenario,
        follower: FollowerRun {
            name: SINGLE_FOLLOWER.to_string(),
            prefix: plant.prefix.clone(),
            offset: [0.0, 0.0],
            start: scenario.start,
            start_region,
            samples: Vec::new(),
            regions_visited: vec![start_region],
            reached_ring1_at: (start_region.i == 1).then_some(0.0),
            final_distance: norm(scenario.start),
            final_region: start_region,
            max_speed: 0.0,
            min_leader_distance: scenario.leader.map(|l| dist(l, scenario.start)),
        },
        events: Vec::new(),
        problems: Vec::new(),
        progress,
    };
    let mut region = start_region;
    let mut y = scenario.start;
    let mut t = 0.0;
    let mut ambiguity_reported = false;

    if !sim.observe(&mut lp, t, region) {
        return Ok(sim.finish(leader_region, region, y, t));
    }
    let mut first = true;
    'run: while t < scenario.duration {
        // Pick the controller.
        let enabled: Vec<Label> = Label::ALL
            .into_iter()
            .filter(|&l| lp.enables(PlantEvent::Command(l)))
            .collect();
        let Some(&label) = enabled.first() else {
            sim.problem(
                t,
                region,
                ProblemKind::Blocked,
                format!(
                    "in plant state {} the supervisor enables no controller the plant can take",
                    lp.state()
                ),
            );
            break;
        };
        if enabled.len() > 1 && !ambiguity_reported {
            ambiguity_reported = true;
            sim.problem(
                t,
                region,
                ProblemKind::AmbiguousSupervisor,
                format!(
                    "the supervisor enables {} at once; taking {} (the first in the fixed label order)",
                    enabled.iter().map(|l| l.event_name()).collect::<Vec<_>>().join(", "),
                    label.event_name()
                ),
            );
        }
        lp.fire(PlantEvent::Command(label))
            .expect("the event was checked to be enabled in both");
        sim.log(t, PlantEvent::Command(label), lp.state());
        let cert = certs
            .get(region, label)
            .expect("the plant only offers labels with a feasible certificate");
        let g = p.region(region.i, region.j);
        let u = cert.vertex_values;
        let field = |q: [f64; 2]| g.interpolate(&u, q);
        if first {
            sim.sample(t, y, field(y), region, label);
            first = false;
        }
        let deadline = cert.exit_time_bound.map(|b| t + b * (1.0 + 1e-6) + 1e-9);
        let mut bound_reported = false;
        let end = integrate_segment(
            &g,
            &field,
            &mut t,
            &mut y,
            scenario.duration,
            deadline,
            label.exit_edge(),
            |t, y, dense| {
                let v = field(y);
                sim.sample(t, y, v, region, label);
                sim.check_bound(t, region, v, &mut bound_reported);
                sim.track_leader(dense);
            },
        );
        let edge = match end {
            SegmentEnd::Horizon => break 'run,
            SegmentEnd::Stall => {
                sim.problem(
                    t,
                    region,
                    ProblemKind::Stall,
                    format!(
                        "{} did not leave {region} within its certified exit-time bound of {:.3} s",
                        label.event_name(),
                        cert.exit_time_bound.unwrap()
                    ),
                );
                break 'run;
            }
            SegmentEnd::IntegratorFailure => {
                sim.problem(
                    t,
                    region,
                    ProblemKind::IntegratorFailure,
                    "the step size fell below 1e-10 s".into(),
                );
                break 'run;
            }
            SegmentEnd::Crossed(edge) => edge,
        };
        if label.exit_edge() != Some(edge) {
            sim.problem(
                t,
                region,
                ProblemKind::WrongExit,
                format!(
                    "under {} the trajectory left {region} through {} instead of {}",
                    label.event_name(),
                    edge.name(),
                    label
                        .exit_edge()
                        .map_or("no edge (C0 keeps the region invariant)", |e| e.name())
                ),
            );
            break 'run;
        }
        let Some(next) = p.neighbour(region, edge) else {
            sim.problem(
                t,
                region,
                ProblemKind::LeftHorizon,
                format!(
                    "the trajectory left the control horizon through {}",
                    edge.name()
                ),
            );
            break 'run;
        };
        region = next;
        sim.visit(t, region);
        if Some(region) == leader_region {
            sim.problem(
                t,
                region,
                ProblemKind::Collision,
                format!("the follower entered the leader's region {region}"),
            );
        }
        if !sim.observe(&mut lp, t, region) {
            break 'run;
        }
    }
    Ok(sim.finish(leader_region, region, y, t))
}

/// Bookkeeping of one run.
struct Recorder<'a> {
    design: &'a HybridDesign,
    scenario: &'a Scenario,
    follower: FollowerRun,
    events: Vec<RunEvent>,
    problems: Vec<Problem>,
    progress: &'a mut dyn FnMut(f64),
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

impl Recorder<'_> {
    fn sample(&mut self, t: f64, y: [f64; 2], v: [f64; 2], region: Region, label: Label) {
        let f = &mut self.follower;
        f.max_speed = f.max_speed.max(norm(v));
        f.samples.push(super::run::Sample {
            t,
            x: y,
            v,
            region,
            label,
        });
        (self.progress)(t);
    }

    fn visit(&mut self, t: f64, region: Region) {
        let f = &mut self.follower;
        if f.regions_visited.last() != Some(&region) {
            f.regions_visited.push(region);
        }
        if region.i == 1 && f.reached_ring1_at.is_none() {
            f.reached_ring1_at = Some(t);
        }
    }

    /// Lowers the smallest leader distance to the trajectory's closest
    /// approach over one step (between its end points too, where the
    /// closest approach of a long step usually lies).
    fn track_leader(&mut self, dense: &DenseOutput) {
        let f = &mut self.follower;
        if let (Some(l), Some(m)) = (self.scenario.leader, f.min_leader_distance.as_mut()) {
            *m = m.min(dense.min_distance_to(l));
        }
    }

    fn problem(&mut self, t: f64, region: Region, kind: ProblemKind, message: String) {
        self.problems.push(Problem {
            t,
            follower: Some(0),
            region: Some(region),
            kind,
            message,
        });
    }

    fn log(&mut self, t: f64, event: PlantEvent, state: PlantState) {
        self.events.push(RunEvent {
            t,
            follower: 0,
            event,
            state,
        });
    }

    fn check_bound(&mut self, t: f64, region: Region, v: [f64; 2], reported: &mut bool) {
        if !*reported && self.design.bound.slack(v) <= 0.0 {
            *reported = true;
            self.problem(
                t,
                region,
                ProblemKind::VelocityBound,
                format!(
                    "the velocity ({:.4}, {:.4}), speed {:.4}, is outside the bound {}",
                    v[0],
                    v[1],
                    norm(v),
                    self.design.bound.describe()
                ),
            );
        }
    }

    /// Emits O\[i,j\] for the region just entered, then Ob when the plant
    /// offers it. False when the run must stop.
    fn observe(&mut self, lp: &mut Loop, t: f64, region: Region) -> bool {
        let o = PlantEvent::Observe(region);
        match lp.fire(o) {
            Ok(()) => self.log(t, o, lp.state()),
            Err(who) => {
                let (kind, who) = match who {
                    Refusal::Supervisor => (ProblemKind::RejectedObservation, "the supervisor"),
                    Refusal::Plant => (ProblemKind::WrongExit, "the plant"),
                };
                self.problem(
                    t,
                    region,
                    kind,
                    format!(
                        "{who} cannot take the observation {o} in plant state {}",
                        lp.state()
                    ),
                );
                return false;
            }
        }
        let ob = PlantEvent::LeaderWarning;
        if lp.plant_enables(ob).is_some() {
            if lp.fire(ob).is_err() {
                self.problem(
                    t,
                    region,
                    ProblemKind::RejectedObservation,
                    format!("the supervisor cannot take the leader warning {ob}"),
                );
                return false;
            }
            self.log(t, ob, lp.state());
        }
        true
    }

    fn finish(mut self, leader_region: Option<Region>, region: Region, y: [f64; 2], t: f64) -> Run {
        self.follower.final_distance = norm(y);
        self.follower.final_region = region;
        let mut run = Run {
            name: self.scenario.name.clone(),
            supervisor: self.scenario.supervisor.clone(),
            duration: self.scenario.duration,
            end_time: t,
            d_min: 0.0,
            leader: self.scenario.leader.map(|position| RunLeader {
                position,
                regions: vec![leader_region.into_iter().collect()],
            }),
            followers: vec![self.follower],
            events: self.events,
            problems: self.problems,
            closest_pair: None,
        };
        run.check_goal();
        run
    }
}

/// How [`integrate_segment`] stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SegmentEnd {
    /// The time reached the end of the run.
    Horizon,
    /// The time passed the deadline (the certified exit-time bound) with no crossing.
    Stall,
    /// The step size fell below 1e-10 s.
    IntegratorFailure,
    /// The trajectory crossed this edge of the region; the state is just past it.
    Crossed(Edge),
}

/// The trajectory over one accepted integrator step: the Dormand–Prince
/// continuous extension (Hairer, Nørsett and Wanner, Solving ODEs I,
/// Sec. II.6), a polynomial of degree 4 in the step fraction s ∈ [0, 1]
/// that is 4th-order accurate everywhere in the step, matches the step's
/// start and end points and the field there, and costs no extra field
/// evaluation. It covers [`DenseOutput::t_start`] to
/// [`DenseOutput::t_end`]; for the step that crosses an edge, only the part
/// up to the crossing.
#[derive(Clone, Debug, PartialEq)]
pub struct DenseOutput {
    t0: f64,
    h: f64,
    /// The fraction of the step that was flown (1, or the crossing's).
    s_end: f64,
    y0: [f64; 2],
    /// p(s) = y0 + Σ_k coeffs\[k\]·s^(k+1).
    coeffs: [[f64; 2]; 4],
}

impl DenseOutput {
    /// Hairer's coefficients of the continuous extension of DOPRI5.
    const D: [f64; 7] = [
        -12715105075.0 / 11282082432.0,
        0.0,
        87487479700.0 / 32700410799.0,
        -10690763975.0 / 1880347072.0,
        701980252875.0 / 199316789632.0,
        -1453857185.0 / 822651844.0,
        69997945.0 / 29380423.0,
    ];

    /// The extension of the step of length `h` from (`t0`, `y0`) to `y1`
    /// with stage derivatives `k` (k\[6\] = f(y1)).
    fn new(t0: f64, h: f64, y0: [f64; 2], y1: [f64; 2], k: &[[f64; 2]; 7]) -> Self {
        // Hairer's form y0 + s(a + (1−s)(b + s(c + (1−s)d))), expanded into
        // powers of s so that the derivative is as cheap as the value.
        let mut coeffs = [[0.0; 2]; 4];
        for q in 0..2 {
            let a = y1[q] - y0[q];
            let b = h * k[0][q] - a;
            let c = a - h * k[6][q] - b;
            let d = h * (0..7).map(|m| Self::D[m] * k[m][q]).sum::<f64>();
            coeffs[0][q] = a + b;
            coeffs[1][q] = c + d - b;
            coeffs[2][q] = -(c + 2.0 * d);
            coeffs[3][q] = d;
        }
        DenseOutput {
            t0,
            h,
            s_end: 1.0,
            y0,
            coeffs,
        }
    }

    /// When the covered part starts (seconds).
    pub fn t_start(&self) -> f64 {
        self.t0
    }

    /// When the covered part ends (seconds): the step's end or the crossing.
    pub fn t_end(&self) -> f64 {
        self.t0 + self.s_end * self.h
    }

    /// The state at time `t`, clamped into [`t_start`, `t_end`].
    ///
    /// [`t_start`]: DenseOutput::t_start
    /// [`t_end`]: DenseOutput::t_end
    pub fn at(&self, t: f64) -> [f64; 2] {
        self.at_fraction(((t - self.t0) / self.h).clamp(0.0, self.s_end))
    }

    /// p(s), by Horner's rule.
    fn at_fraction(&self, s: f64) -> [f64; 2] {
        std::array::from_fn(|q| {
            let acc = self.coeffs.iter().rev().fold(0.0, |acc, c| acc * s + c[q]);
            self.y0[q] + acc * s
        })
    }

    /// dp/ds (m per step, not per second).
    fn rate_fraction(&self, s: f64) -> [f64; 2] {
        std::array::from_fn(|q| {
            (0..4)
                .rev()
                .fold(0.0, |acc, k| acc * s + (k + 1) as f64 * self.coeffs[k][q])
        })
    }

    /// The smallest distance from `point` to the trajectory over the
    /// covered part, endpoints included: the least of the distances at
    /// [`DENSE_POINTS`] + 1 evenly spaced fractions and at every interior
    /// local minimum between two of them (located by bisection on the
    /// derivative of the squared distance).
    pub fn min_distance_to(&self, point: [f64; 2]) -> f64 {
        let sq = |s: f64| {
            let p = self.at_fraction(s);
            (p[0] - point[0]).powi(2) + (p[1] - point[1]).powi(2)
        };
        let dsq = |s: f64| {
            let (p, v) = (self.at_fraction(s), self.rate_fraction(s));
            2.0 * ((p[0] - point[0]) * v[0] + (p[1] - point[1]) * v[1])
        };
        let grid = self.grid();
        let mut best = grid.iter().map(|&s| sq(s)).fold(f64::INFINITY, f64::min);
        for w in grid.windows(2) {
            if dsq(w[0]) < 0.0 && dsq(w[1]) > 0.0 {
                best = best.min(sq(stationary_point(&dsq, w[0], w[1])));
            }
        }
        best.sqrt()
    }

    /// The sample fractions 0, s_end/N, ..., s_end.
    fn grid(&self) -> [f64; DENSE_POINTS + 1] {
        std::array::from_fn(|m| self.s_end * m as f64 / DENSE_POINTS as f64)
    }
}

/// How many equal parts of each accepted step the clearances (and the
/// leader distance) are checked at on the dense output, on top of a search
/// for a local minimum inside each part. A clearance is a smooth function of
/// a degree-4 polynomial path, so within 1/8 of a step it has at most one
/// minimum in every case the simulator meets: a constant field makes the
/// path a line (one minimum of r in all), and the step-size control keeps
/// the path's turn over a step small.
pub const DENSE_POINTS: usize = 8;

/// The bisection stops when its bracket is this many seconds wide (times
/// the step length when that exceeds 1 s).
const ROOT_RESOLUTION: f64 = 1e-14;

/// How far outside an edge (in m for the arcs, rad for the rays) a point
/// may be and still count as on it, and so inside its closed region:
/// rounding, not a crossing. A follower that starts on an edge and holds
/// (C0 points inwards there) is, after a step of 10^-16 s (a teammate's
/// crossing at once), still exactly on the edge in floating point; counting
/// that as leaving reported "C under C0 left R[4,7] through E_r^-" at
/// t = 10^-16 s for 279 of formation3's 1 464 corner start sets.
const EDGE_ROUNDING: f64 = 1e-12;

/// Within [a, b], where `d` is negative at a and positive at b, a point where
/// it vanishes (to the last bit, by bisection).
fn stationary_point(d: &impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (a + b);
        if mid <= a || mid >= b {
            break;
        }
        if d(mid) < 0.0 {
            a = mid;
        } else {
            b = mid;
        }
    }
    0.5 * (a + b)
}

/// Integrates ẏ = field(y) inside one region `g` from (`t`, `y`) until the
/// trajectory crosses an edge of `g`, `t` reaches `t_end`, or `t` passes
/// `deadline`; `t` and `y` are left at the end point. `on_step` sees every
/// accepted step's end point and the crossing point, in time order, with
/// the trajectory since the previous one ([`DenseOutput`]).
///
/// Crossings are looked for along the whole of each step, not only at its
/// end (an excursion out and back within one step is a crossing): see
/// `first_crossing`. `exit` is the commanded exit edge: when two edges are
/// crossed at the same time (through a corner, to within the bisection's
/// resolution), the crossing is reported through `exit` if it is one of
/// them, so that the run follows the supervisor's command; otherwise through
/// the one crossed first (on an exact tie, the first in the order of
/// [`Edge::ALL`]).
///
/// This is the simulator's integrator (adaptive Dormand–Prince 5(4) with
/// fixed tolerances, see the module header), public so that other
/// implementations of the field (the generated controller code) can be
/// driven by exactly the same steps.
#[allow(clippy::too_many_arguments)]
pub fn integrate_segment(
    g: &RegionGeom,
    field: &impl Fn([f64; 2]) -> [f64; 2],
    t: &mut f64,
    y: &mut [f64; 2],
    t_end: f64,
    deadline: Option<f64>,
    exit: Option<Edge>,
    mut on_step: impl FnMut(f64, [f64; 2], &DenseOutput),
) -> SegmentEnd {
    let mut h: f64 = 0.05;
    loop {
        if *t >= t_end {
            return SegmentEnd::Horizon;
        }
        if let Some(d) = deadline
            && *t > d
        {
            return SegmentEnd::Stall;
        }
        let h_try = h.min(H_MAX).min(t_end - *t);
        let (y_new, err, k) = dp_step(field, *y, h_try);
        if !(err.is_finite()) || err > 1.0 {
            let shrink = if err.is_finite() {
                (0.9 * err.powf(-0.2)).clamp(0.1, 0.9)
            } else {
                0.1
            };
            h = h_try * shrink;
            if h < H_MIN {
                return SegmentEnd::IntegratorFailure;
            }
            continue;
        }
        let grow = if err == 0.0 {
            5.0
        } else {
            (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
        };
        let mut dense = DenseOutput::new(*t, h_try, *y, y_new, &k);
        if let Some((s, edge, y_c)) = first_crossing(g, &dense, y_new, exit) {
            dense.s_end = s;
            *t += s * h_try;
            *y = y_c;
            on_step(*t, *y, &dense);
            return SegmentEnd::Crossed(edge);
        }
        *t += h_try;
        *y = y_new;
        on_step(*t, *y, &dense);
        h = h_try * grow;
    }
}

/// One Dormand–Prince 5(4) step of ẏ = f(y): the 5th-order solution, the
/// scaled error estimate (≤ 1 means acceptable) and the stage derivatives
/// (the last is f at the solution), which the dense output reuses.
fn dp_step(
    f: &impl Fn([f64; 2]) -> [f64; 2],
    y: [f64; 2],
    h: f64,
) -> ([f64; 2], f64, [[f64; 2]; 7]) {
    const A: [[f64; 6]; 6] = [
        [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
        [
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
            0.0,
            0.0,
        ],
        [
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
            0.0,
        ],
        [
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ];
    const B: [f64; 7] = [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
        0.0,
    ];
    const B4: [f64; 7] = [
        5179.0 / 57600.0,
        0.0,
        7571.0 / 16695.0,
        393.0 / 640.0,
        -92097.0 / 339200.0,
        187.0 / 2100.0,
        1.0 / 40.0,
    ];
    let mut k = [[0.0; 2]; 7];
    k[0] = f(y);
    for s in 1..7 {
        let mut ys = y;
        for (m, km) in k.iter().enumerate().take(s) {
            ys[0] += h * A[s - 1][m] * km[0];
            ys[1] += h * A[s - 1][m] * km[1];
        }
        k[s] = f(ys);
    }
    let mut y5 = y;
    let mut e = [0.0; 2];
    for s in 0..7 {
        for d in 0..2 {
            y5[d] += h * B[s] * k[s][d];
            e[d] += h * (B[s] - B4[s]) * k[s][d];
        }
    }
    let err = (0..2)
        .map(|d| (e[d] / (ATOL + RTOL * y[d].abs().max(y5[d].abs()))).abs())
        .fold(0.0, f64::max);
    (y5, err, k)
}

/// d/ds of the clearances of [`RegionGeom::clearances`] along a path
/// through `p` with tangent `v`: ∓(p·v)/r for the arcs, ∓(p×v)/r² for the
/// rays.
fn clearance_rates(p: [f64; 2], v: [f64; 2]) -> [f64; 4] {
    let r2 = p[0] * p[0] + p[1] * p[1];
    let radial = (p[0] * v[0] + p[1] * v[1]) / r2.sqrt();
    let angular = (p[0] * v[1] - p[1] * v[0]) / r2;
    [-radial, radial, -angular, angular]
}

/// The earliest edge crossing along one accepted step (its dense output
/// `dense`, ending at `y_end`), as the step fraction s ∈ (0, 1], the edge
/// and the state just past the edge (its clearance ≤ 0); `None` when the
/// whole step stays inside.
///
/// The step is cut into [`DENSE_POINTS`] equal parts, taken in time order.
/// In each part an edge is crossed when its clearance is below
/// −[`EDGE_ROUNDING`] at the part's end (a point on the edge, or outside it
/// by rounding, is inside), or when the clearance has a local minimum
/// inside the part (its derivative goes from negative to positive; the
/// minimum is located by bisection on the derivative) below it: an
/// excursion out and back. The first part with a crossing is searched by
/// bisection on the dense output for each crossed edge's first root; the
/// earliest root wins, and roots within twice the resolution of each other
/// are a corner, where the commanded `exit` is preferred (see
/// [`integrate_segment`]). The start of the step counts as inside whatever
/// its clearances: after a crossing the trajectory starts on an edge of the
/// new region.
fn first_crossing(
    g: &RegionGeom,
    dense: &DenseOutput,
    y_end: [f64; 2],
    exit: Option<Edge>,
) -> Option<(f64, Edge, [f64; 2])> {
    let grid = dense.grid();
    let point = |m: usize| {
        if m == DENSE_POINTS {
            y_end
        } else {
            dense.at_fraction(grid[m])
        }
    };
    let clearance = |s: f64, k: usize| g.clearances(dense.at_fraction(s))[k];
    let rate = |s: f64, k: usize| clearance_rates(dense.at_fraction(s), dense.rate_fraction(s))[k];
    let resolution = ROOT_RESOLUTION * dense.h.max(1.0) / dense.h;
    let mut prev_rates = clearance_rates(point(0), dense.rate_fraction(0.0));
    for m in 1..=DENSE_POINTS {
        let (a, b) = (grid[m - 1], grid[m]);
        let y_b = point(m);
        let c_b = g.clearances(y_b);
        let rates = clearance_rates(y_b, dense.rate_fraction(b));
        // Each crossed edge with a bracket (a, hi] whose end is outside.
        let mut roots: Vec<(f64, Edge, [f64; 2])> = Vec::new();
        for (k, edge) in Edge::ALL.into_iter().enumerate() {
            // A region is closed: a point on its edge is inside it. (The
            // clearance's rate cannot tell a point on the edge moving in
            // from one moving out after a step of 10^-16 s: at that size
            // the dense output's derivative is rounding.)
            let bracket = if c_b[k] < -EDGE_ROUNDING {
                Some((b, y_b))
            } else if prev_rates[k] < 0.0 && rates[k] > 0.0 {
                let s_min = stationary_point(&|s| rate(s, k), a, b);
                (clearance(s_min, k) < -EDGE_ROUNDING).then(|| (s_min, dense.at_fraction(s_min)))
            } else {
                None
            };
            let Some((mut hi, mut y_hi)) = bracket else {
                continue;
            };
            let mut lo = a;
            // The bracket halves each time: 64 halvings of a part of the
            // step are far below the resolution (> 4e-14 of a step).
            for _ in 0..64 {
                if hi - lo <= resolution {
                    break;
                }
                let mid = 0.5 * (lo + hi);
                let y_mid = dense.at_fraction(mid);
                if g.clearances(y_mid)[k] > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                    y_hi = y_mid;
                }
            }
            roots.push((hi, edge, y_hi));
        }
        prev_rates = rates;
        let Some(first) = roots.iter().map(|r| r.0).reduce(f64::min) else {
            continue;
        };
        let tied = |r: &&(f64, Edge, [f64; 2])| r.0 <= first + 2.0 * resolution;
        let chosen = roots
            .iter()
            .filter(tied)
            .find(|r| Some(r.1) == exit)
            .or_else(|| roots.iter().find(|r| r.0 == first))
            .expect("the minimum is one of the roots");
        return Some(*chosen);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hybrid::geometry::Partition;

    /// ẏ = A y with A a rotation at 1 rad/s plus a contraction: the exact
    /// solution is known, so the dense output's error can be measured.
    fn spiral(y: [f64; 2]) -> [f64; 2] {
        [-0.1 * y[0] - y[1], y[0] - 0.1 * y[1]]
    }

    fn spiral_exact(y0: [f64; 2], t: f64) -> [f64; 2] {
        let (c, s, e) = (t.cos(), t.sin(), (-0.1 * t).exp());
        [e * (c * y0[0] - s * y0[1]), e * (s * y0[0] + c * y0[1])]
    }

    #[test]
    fn the_dense_output_is_fourth_order_and_matches_the_step_ends() {
        let y0 = [3.0, 1.0];
        let mut last = f64::NAN;
        for h in [0.4, 0.2, 0.1] {
            let (y1, _, k) = dp_step(&spiral, y0, h);
            let d = DenseOutput::new(0.0, h, y0, y1, &k);
            assert!(dist(d.at(0.0), y0) < 1e-15);
            assert!(dist(d.at(h), y1) < 1e-14);
            let worst = (1..10)
                .map(|q| {
                    let t = h * q as f64 / 10.0;
                    dist(d.at(t), spiral_exact(y0, t))
                })
                .fold(0.0, f64::max);
            // Halving h divides a 4th-order local error (O(h^5)) by ~32.
            if last.is_finite() {
                assert!(worst < last / 20.0, "{worst:e} after {last:e}");
            }
            last = worst;
            // The derivative at the ends is the field there.
            let v0 = d.rate_fraction(0.0);
            let f0 = spiral(y0);
            assert!((v0[0] / h - f0[0]).abs() < 1e-12 && (v0[1] / h - f0[1]).abs() < 1e-12);
        }
        assert!(last < 1e-7, "{last:e}");
    }

    #[test]
    fn the_dense_output_of_a_constant_field_is_the_straight_line() {
        let v = [0.3, -1.1];
        let (y1, err, k) = dp_step(&|_| v, [1.0, 2.0], 0.25);
        assert!(err < 1e-6, "{err}");
        let d = DenseOutput::new(5.0, 0.25, [1.0, 2.0], y1, &k);
        for q in 0..=8 {
            let t = 5.0 + 0.25 * q as f64 / 8.0;
            let want = [1.0 + (t - 5.0) * v[0], 2.0 + (t - 5.0) * v[1]];
            assert!(dist(d.at(t), want) < 1e-15, "{t}");
        }
        // A point whose closest approach lies inside the step, at t = 5.1,
        // 0.5·|v| from the line.
        let p = [
            1.0 + 0.1 * v[0] + 0.5 * -v[1],
            2.0 + 0.1 * v[1] + 0.5 * v[0],
        ];
        let exact = 0.5 * norm(v);
        assert!(dist(d.at(5.0), p) > exact + 1e-3 && dist(d.at(5.25), p) > exact + 1e-3);
        assert!((d.min_distance_to(p) - exact).abs() < 1e-14);
    }

    #[test]
    fn the_clearance_rates_are_the_derivatives_of_the_clearances() {
        let g = Partition::uniform(20.0, 4, 12).unwrap().region(3, 2);
        let (p, v) = ([9.0, 7.0], [0.4, -0.9]);
        let eps = 1e-6;
        let ahead = g.clearances([p[0] + eps * v[0], p[1] + eps * v[1]]);
        let behind = g.clearances([p[0] - eps * v[0], p[1] - eps * v[1]]);
        let rates = clearance_rates(p, v);
        for k in 0..4 {
            let numeric = (ahead[k] - behind[k]) / (2.0 * eps);
            assert!(
                (numeric - rates[k]).abs() < 1e-8,
                "{k}: {numeric} vs {}",
                rates[k]
            );
        }
    }
}
