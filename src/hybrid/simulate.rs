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
//!   a step: the region's multi-affine field extends smoothly past its
//!   edges, so a step that ends outside is valid, and the crossing time is
//!   then found by bisection on the step length τ of a single step from the
//!   step's start, on each edge function (r − r_i, r_{i+1} − r, θ − θ_j,
//!   θ_{j+1} − θ). The earliest root is the crossing; the state just past
//!   it starts the next region, which is the neighbour across the crossed
//!   edge (not a point-location guess). One region's integration is
//!   [`integrate_segment`], public so that other implementations of the
//!   field (the generated controller code) can be driven by the same steps;
//! - problems are reported, not hidden: a crossing through an edge other
//!   than the commanded exit (`WrongExit`, the run stops: the plant and the
//!   continuous state no longer agree), |u| outside the bound
//!   (`VelocityBound`), no crossing within the certificate's exit-time bound
//!   (`Stall`, the run stops), entering the leader's region (`Collision`),
//!   leaving the control horizon (`LeftHorizon`), a supervisor that refuses
//!   an observation (`RejectedObservation`, the run stops).
//!
//! A start exactly at the origin is rejected: the field is multi-valued
//! there (see `certificate`), and no certified trajectory reaches it.

use serde::Serialize;

use super::certificate::CertificateTable;
use super::geometry::{Edge, HybridDesign, Label, Region, RegionGeom, norm};
use super::plant::{OB, derive_plant, leader_plant};
use crate::des::{Automaton, StateId};
use crate::diagnostics::Diagnostic;

/// One simulation run to make.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Scenario {
    pub name: String,
    /// The follower's start in the relative frame (m).
    pub start: [f64; 2],
    /// The leader's fixed position in the relative frame, if it is inside the horizon.
    pub leader: Option<[f64; 2]>,
    /// Simulated time (s).
    pub duration: f64,
}

/// Why a scenario cannot be simulated at all.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error(
        "scenario `{scenario}`: the duration must be a positive number of seconds, got {value}"
    )]
    BadDuration { scenario: String, value: f64 },
    #[error(
        "scenario `{scenario}`: the start ({}, {}) is outside the control horizon of radius {r_max}", point[0], point[1]
    )]
    StartOutside {
        scenario: String,
        point: [f64; 2],
        r_max: f64,
    },
    #[error(
        "scenario `{scenario}`: the start is the origin, where the multi-affine field is multi-valued (the follower is already at the desired position)"
    )]
    StartAtOrigin { scenario: String },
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
            .with_hint("a scenario starts strictly inside the control horizon, away from the origin and the leader")
    }
}

/// One point of the trajectory.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sample {
    pub t: f64,
    pub x: f64,
    pub y: f64,
    pub vx: f64,
    pub vy: f64,
    pub ring: usize,
    pub sector: usize,
    /// The active controller's event name.
    pub label: String,
}

/// One event of the closed loop.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LoggedEvent {
    pub t: f64,
    pub event: String,
    /// The plant state after the event.
    pub plant_state: String,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum ProblemKind {
    WrongExit,
    VelocityBound,
    Stall,
    Collision,
    LeftHorizon,
    Blocked,
    AmbiguousSupervisor,
    RejectedObservation,
    IntegratorFailure,
}

/// Something that went wrong in the run, with where and when.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Problem {
    pub t: f64,
    pub region: Region,
    pub kind: ProblemKind,
    pub message: String,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// When the follower first was in ring 1 (0 when it started there).
    pub reached_ring1_at: Option<f64>,
    /// |x| at the end: the distance to the desired position (the origin).
    pub final_distance: f64,
    pub final_region: Region,
    pub end_time: f64,
    pub max_speed: f64,
    pub min_leader_distance: Option<f64>,
    /// Regions in the order visited (no repeats of consecutive entries).
    pub regions_visited: Vec<Region>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimResult {
    pub scenario: Scenario,
    pub leader_region: Option<Region>,
    pub samples: Vec<Sample>,
    pub events: Vec<LoggedEvent>,
    pub summary: Summary,
    pub problems: Vec<Problem>,
}

impl SimResult {
    /// True when nothing went wrong.
    pub fn clean(&self) -> bool {
        self.problems.is_empty()
    }

    /// The run without its samples, for the JSON report.
    pub fn report(&self) -> SimReport {
        SimReport {
            scenario: self.scenario.clone(),
            leader_region: self.leader_region,
            clean: self.clean(),
            summary: self.summary.clone(),
            problems: self.problems.clone(),
            events: self.events.clone(),
            samples: self.samples.len(),
        }
    }
}

/// What a report shows of a run: everything but the samples themselves.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimReport {
    pub scenario: Scenario,
    pub leader_region: Option<Region>,
    pub clean: bool,
    pub summary: Summary,
    pub problems: Vec<Problem>,
    pub events: Vec<LoggedEvent>,
    /// How many samples the run has.
    pub samples: usize,
}

/// Integrator settings; fixed so that runs are reproducible.
const RTOL: f64 = 1e-9;
const ATOL: f64 = 1e-10;
const H_MAX: f64 = 0.25;
const H_MIN: f64 = 1e-10;

/// The plant and the supervisor stepped together on event names.
struct Loop<'a> {
    plant: &'a Automaton,
    sup: &'a Automaton,
    x: StateId,
    /// The supervisor's current state set (it may be nondeterministic or
    /// have several initial states).
    s: Vec<StateId>,
}

impl Loop<'_> {
    fn plant_enables(&self, name: &str) -> Option<StateId> {
        let e = self.plant.alphabet().get(name)?;
        self.plant.successor(self.x, e)
    }

    /// The supervisor's states after `name`, or `None` when it refuses it.
    fn sup_after(&self, name: &str) -> Option<Vec<StateId>> {
        let Some(e) = self.sup.alphabet().get(name) else {
            return Some(self.s.clone());
        };
        let mut next: Vec<StateId> = self
            .s
            .iter()
            .flat_map(|&s| self.sup.targets(s, e).iter().map(|ed| ed.target))
            .collect();
        next.sort_unstable();
        next.dedup();
        (!next.is_empty()).then_some(next)
    }

    fn fire(&mut self, name: &str) -> Result<(), &'static str> {
        let x = self.plant_enables(name).ok_or("the plant")?;
        let s = self.sup_after(name).ok_or("the supervisor")?;
        self.x = x;
        self.s = s;
        Ok(())
    }
}

/// Simulates the scenario under the supervisor (see the module header).
pub fn simulate(
    design: &HybridDesign,
    certs: &CertificateTable,
    supervisor: &Automaton,
    scenario: &Scenario,
) -> Result<SimResult, SimError> {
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
) -> Result<SimResult, SimError> {
    let p = &design.partition;
    let name = scenario.name.clone();
    if !(scenario.duration.is_finite() && scenario.duration > 0.0) {
        return Err(SimError::BadDuration {
            scenario: name,
            value: scenario.duration,
        });
    }
    let Some(start_region) = p.locate(scenario.start) else {
        return Err(SimError::StartOutside {
            scenario: name,
            point: scenario.start,
            r_max: p.r_max(),
        });
    };
    if norm(scenario.start) == 0.0 {
        return Err(SimError::StartAtOrigin { scenario: name });
    }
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
        .find_state(&start_region.detection_name())
        .expect("every region has a detection state");
    let mut lp = Loop {
        plant: &plant,
        sup: supervisor,
        x: x0,
        s: supervisor.initial().to_vec(),
    };

    let mut sim = Run {
        design,
        scenario,
        samples: Vec::new(),
        events: Vec::new(),
        problems: Vec::new(),
        visited: vec![start_region],
        max_speed: 0.0,
        min_leader: scenario.leader.map(|l| dist(l, scenario.start)),
        ring1_at: (start_region.i == 1).then_some(0.0),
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
            .filter(|l| {
                lp.plant_enables(l.event_name()).is_some() && lp.sup_after(l.event_name()).is_some()
            })
            .collect();
        let Some(&label) = enabled.first() else {
            sim.problem(
                t,
                region,
                ProblemKind::Blocked,
                format!(
                    "in plant state {} the supervisor enables no controller the plant can take",
                    plant.state_name(lp.x)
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
        lp.fire(label.event_name())
            .expect("the event was checked to be enabled in both");
        sim.log(t, label.event_name(), &plant, lp.x);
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
            |t, y| {
                let v = field(y);
                sim.sample(t, y, v, region, label);
                sim.check_bound(t, region, v, &mut bound_reported);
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
        if sim.visited.last() != Some(&region) {
            sim.visited.push(region);
        }
        if region.i == 1 && sim.ring1_at.is_none() {
            sim.ring1_at = Some(t);
        }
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
struct Run<'a> {
    design: &'a HybridDesign,
    scenario: &'a Scenario,
    samples: Vec<Sample>,
    events: Vec<LoggedEvent>,
    problems: Vec<Problem>,
    visited: Vec<Region>,
    max_speed: f64,
    min_leader: Option<f64>,
    ring1_at: Option<f64>,
    progress: &'a mut dyn FnMut(f64),
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

impl Run<'_> {
    fn sample(&mut self, t: f64, y: [f64; 2], v: [f64; 2], region: Region, label: Label) {
        self.max_speed = self.max_speed.max(norm(v));
        if let (Some(l), Some(m)) = (self.scenario.leader, self.min_leader.as_mut()) {
            *m = m.min(dist(l, y));
        }
        self.samples.push(Sample {
            t,
            x: y[0],
            y: y[1],
            vx: v[0],
            vy: v[1],
            ring: region.i,
            sector: region.j,
            label: label.event_name().to_string(),
        });
        (self.progress)(t);
    }

    fn problem(&mut self, t: f64, region: Region, kind: ProblemKind, message: String) {
        self.problems.push(Problem {
            t,
            region,
            kind,
            message,
        });
    }

    fn log(&mut self, t: f64, event: &str, plant: &Automaton, x: StateId) {
        self.events.push(LoggedEvent {
            t,
            event: event.to_string(),
            plant_state: plant.state_name(x),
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
        let o = region.observation_name();
        match lp.fire(&o) {
            Ok(()) => self.log(t, &o, lp.plant, lp.x),
            Err(who) => {
                let kind = if who == "the supervisor" {
                    ProblemKind::RejectedObservation
                } else {
                    ProblemKind::WrongExit
                };
                self.problem(
                    t,
                    region,
                    kind,
                    format!(
                        "{who} cannot take the observation {o} in plant state {}",
                        lp.plant.state_name(lp.x)
                    ),
                );
                return false;
            }
        }
        if lp.plant_enables(OB).is_some() {
            if let Err(who) = lp.fire(OB) {
                self.problem(
                    t,
                    region,
                    ProblemKind::RejectedObservation,
                    format!("{who} cannot take the leader warning {OB}"),
                );
                return false;
            }
            self.log(t, OB, lp.plant, lp.x);
        }
        true
    }

    fn finish(
        self,
        leader_region: Option<Region>,
        region: Region,
        y: [f64; 2],
        t: f64,
    ) -> SimResult {
        SimResult {
            scenario: self.scenario.clone(),
            leader_region,
            summary: Summary {
                reached_ring1_at: self.ring1_at,
                final_distance: norm(y),
                final_region: region,
                end_time: t,
                max_speed: self.max_speed,
                min_leader_distance: self.min_leader,
                regions_visited: self.visited,
            },
            samples: self.samples,
            events: self.events,
            problems: self.problems,
        }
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

/// Integrates ẏ = field(y) inside one region `g` from (`t`, `y`) until the
/// trajectory crosses an edge of `g`, `t` reaches `t_end`, or `t` passes
/// `deadline`; `t` and `y` are left at the end point. `on_step` sees every
/// accepted step's end point and the crossing point, in time order.
///
/// This is the simulator's integrator (adaptive Dormand–Prince 5(4) with
/// fixed tolerances and crossings found by bisection, see the module
/// header), public so that other implementations of the field (the
/// generated controller code) can be driven by exactly the same steps.
pub fn integrate_segment(
    g: &RegionGeom,
    field: &impl Fn([f64; 2]) -> [f64; 2],
    t: &mut f64,
    y: &mut [f64; 2],
    t_end: f64,
    deadline: Option<f64>,
    mut on_step: impl FnMut(f64, [f64; 2]),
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
        let (y_new, err) = dp_step(field, *y, h_try);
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
        let c_new = g.clearances(y_new);
        if c_new.iter().all(|&c| c > 0.0) {
            *t += h_try;
            *y = y_new;
            on_step(*t, *y);
            h = h_try * grow;
            continue;
        }
        // A crossing inside this step: the earliest root over the edges.
        let (tau, edge, y_c) = earliest_crossing(g, field, *y, h_try, &c_new);
        *t += tau;
        *y = y_c;
        on_step(*t, *y);
        return SegmentEnd::Crossed(edge);
    }
}

/// One Dormand–Prince 5(4) step of ẏ = f(y): the 5th-order solution and
/// the scaled error estimate (≤ 1 means acceptable).
fn dp_step(f: &impl Fn([f64; 2]) -> [f64; 2], y: [f64; 2], h: f64) -> ([f64; 2], f64) {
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
    (y5, err)
}

/// The earliest edge crossing within a step of length `h` from `y`, by
/// bisection on τ for each edge whose clearance is negative at the step's
/// end. Returns τ, the edge and the state just past the edge.
fn earliest_crossing(
    g: &RegionGeom,
    f: &impl Fn([f64; 2]) -> [f64; 2],
    y: [f64; 2],
    h: f64,
    c_end: &[f64; 4],
) -> (f64, Edge, [f64; 2]) {
    let mut best: Option<(f64, Edge, [f64; 2])> = None;
    for (k, edge) in Edge::ALL.into_iter().enumerate() {
        if c_end[k] > 0.0 {
            continue;
        }
        let (mut lo, mut hi) = (0.0, h);
        let mut y_hi = dp_step(f, y, h).0;
        for _ in 0..200 {
            if hi - lo <= 1e-14 * h.max(1.0) {
                break;
            }
            let mid = 0.5 * (lo + hi);
            let y_mid = dp_step(f, y, mid).0;
            if g.clearances(y_mid)[k] > 0.0 {
                lo = mid;
            } else {
                hi = mid;
                y_hi = y_mid;
            }
        }
        if best.as_ref().is_none_or(|b| hi < b.0) {
            best = Some((hi, edge, y_hi));
        }
    }
    best.expect("called only when some clearance is not positive")
}
