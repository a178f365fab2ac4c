//! The one place where the model talks to the hybrid layer: the design data
//! the language collects (partition, velocity bound, vertex controllers) and
//! the calls that turn it into certified controllers, the derived plant, the
//! refined plant and leader verdicts.
//!
//! The model validates everything it can point at in the source (ordering of
//! radii, counts of vertex values, names in expressions) before it gets
//! here, so errors from this layer are about the geometry itself.

use super::expr::RealExpr;
use crate::des::{Automaton, Counterexample};
use crate::diagnostics::{Diagnostic, Span};
use crate::hybrid;
use std::collections::BTreeMap;
use std::sync::Arc;

/// The velocity bound U.
#[derive(Clone, Debug, PartialEq)]
pub enum BoundSpec {
    Disk { radius: f64 },
    Polygon { vertices: Vec<[f64; 2]> },
}

impl BoundSpec {
    /// The largest speed any direction allows: the radius, or the farthest
    /// vertex of the polygon.
    pub fn largest_speed(&self) -> f64 {
        match self {
            BoundSpec::Disk { radius } => *radius,
            BoundSpec::Polygon { vertices } => vertices
                .iter()
                .map(|v| v[0].hypot(v[1]))
                .fold(0.0, f64::max),
        }
    }

    /// The bound as written, for messages.
    pub fn describe(&self) -> String {
        match self {
            BoundSpec::Disk { radius } => format!("|u| < {radius}"),
            BoundSpec::Polygon { vertices } => format!("a polygon of {} vertices", vertices.len()),
        }
    }
}

/// One vertex value: polar `speed @ angle` or Cartesian `(x, y)`.
#[derive(Clone, Debug)]
pub struct VertexExpr {
    pub polar: bool,
    pub a: RealExpr,
    pub b: RealExpr,
}

/// The variables a vertex expression may use, in the order [`VertexExpr`]
/// evaluates them.
pub const REGION_VARS: [&str; 8] = [
    "i", "j", "r_i", "r_i1", "theta_j", "theta_j1", "dtheta", "dr",
];

impl VertexExpr {
    /// The Cartesian vector for a region with ring `i`, sector `j`, radii
    /// `r_lo..r_hi` and angles `t_lo..t_hi`.
    pub fn eval(&self, i: usize, j: usize, r: (f64, f64), t: (f64, f64)) -> [f64; 2] {
        let vars = [i as f64, j as f64, r.0, r.1, t.0, t.1, t.1 - t.0, r.1 - r.0];
        let (a, b) = (self.a.eval(&vars), self.b.eval(&vars));
        if self.polar {
            [a * b.cos(), a * b.sin()]
        } else {
            [a, b]
        }
    }
}

/// How the vertex values of one controller label are obtained.
#[derive(Clone, Debug)]
pub enum ControllerSpec {
    Auto { speed: f64, margin: f64 },
    Explicit(Arc<[VertexExpr; 4]>),
}

/// Everything `derive` needs, as plain data.
#[derive(Clone, Debug)]
pub struct DesignSpec {
    pub partition_name: String,
    pub radii: Vec<f64>,
    pub angles: Vec<f64>,
    pub bound: Option<BoundSpec>,
    /// By plant event name (`C0`, `Cr_plus`, ...).
    pub controllers: BTreeMap<String, ControllerSpec>,
}

impl DesignSpec {
    pub fn rings(&self) -> usize {
        self.radii.len() - 1
    }

    pub fn sectors(&self) -> usize {
        self.angles.len() - 1
    }

    /// The partition these radii and angles make (they were checked when
    /// declared).
    pub fn partition(&self) -> Option<hybrid::Partition> {
        hybrid::Partition::new(self.radii.clone(), self.angles.clone()).ok()
    }

    /// The region (ring, sector) holding point `p`, if it is inside the
    /// horizon: [`hybrid::Partition::locate`]'s rule, the one every stage
    /// uses.
    pub fn locate(&self, p: [f64; 2]) -> Option<(usize, usize)> {
        self.partition()?.locate(p).map(|r| (r.i, r.j))
    }
}

/// Collects the design statements as they are elaborated.
#[derive(Clone, Debug, Default)]
pub struct DesignBuilder {
    pub partition: Option<(String, Vec<f64>, Vec<f64>, Span)>,
    pub bound: Option<(BoundSpec, Span)>,
    pub controllers: BTreeMap<String, (ControllerSpec, Span)>,
    /// Where each vertex value of an explicit controller is written, by
    /// label, for errors that concern one value.
    pub vertex_spans: BTreeMap<String, [Span; 4]>,
    /// The certified design, once something needed it; cleared whenever
    /// the design changes.
    pub certified: Option<Arc<Certified>>,
    /// Certifying the current design failed and was reported: later uses
    /// stay silent instead of reporting it again.
    pub certify_failed: bool,
}

impl DesignBuilder {
    /// The design changed: forget its certification, good or failed.
    pub fn changed(&mut self) {
        self.certified = None;
        self.certify_failed = false;
    }

    pub fn spec(&self) -> Option<DesignSpec> {
        let (name, radii, angles, _) = self.partition.clone()?;
        Some(DesignSpec {
            partition_name: name,
            radii,
            angles,
            bound: self.bound.as_ref().map(|(b, _)| b.clone()),
            controllers: self
                .controllers
                .iter()
                .map(|(k, (c, _))| (k.clone(), c.clone()))
                .collect(),
        })
    }
}

/// A design accepted by the hybrid layer, with the certificate of every
/// (region, label). Computed once per design and shared.
#[derive(Clone, Debug)]
pub struct Certified {
    pub design: hybrid::HybridDesign,
    pub certs: hybrid::CertificateTable,
}

/// Why a design was not certified: each error with the controller label
/// (event name) it concerns, if any, and the failing vertex (0..3), so the
/// caller can point at that vertex value in the source.
pub struct CertifyError {
    pub label: Option<String>,
    pub vertex: Option<usize>,
    pub diagnostic: Diagnostic,
}

/// Hands the design to the hybrid layer and certifies every controller in
/// every region. An infeasible certificate is an error, tagged with its
/// label's event name and failing vertex so the caller can point at the
/// vertex value: a plant that silently lacked the move would mislead. One
/// error per infeasible label (one bad value usually fails in every region),
/// naming the first region and how many others fail.
pub fn certify(spec: &DesignSpec) -> Result<Certified, Vec<CertifyError>> {
    let one = |d: Diagnostic| {
        vec![CertifyError {
            label: None,
            vertex: None,
            diagnostic: d,
        }]
    };
    let partition = hybrid::Partition::new(spec.radii.clone(), spec.angles.clone())
        .map_err(|e| one(e.to_diagnostic()))?;
    let bound = match spec.bound.clone() {
        Some(BoundSpec::Disk { radius }) => hybrid::VelocityBound::Disk { radius },
        Some(BoundSpec::Polygon { vertices }) => hybrid::VelocityBound::Polygon { vertices },
        None => return Err(one(Diagnostic::error("the design has no velocity bound"))),
    };
    bound.validate().map_err(|e| one(e.to_diagnostic()))?;
    let mut controllers = BTreeMap::new();
    for (name, c) in &spec.controllers {
        let Some(label) = hybrid::Label::from_event_name(name) else {
            return Err(one(Diagnostic::error(format!(
                "`{name}` is not a controller label"
            ))));
        };
        let design = match c {
            ControllerSpec::Auto { speed, margin } => hybrid::ControllerDesign::Auto {
                speed: *speed,
                margin: *margin,
            },
            ControllerSpec::Explicit(vs) => {
                let vs = vs.clone();
                hybrid::ControllerDesign::Explicit(Arc::new(move |v: &hybrid::RegionVars| {
                    let r = (v.r_lo, v.r_hi);
                    let t = (v.theta_lo, v.theta_hi);
                    std::array::from_fn(|k| vs[k].eval(v.i, v.j, r, t))
                }))
            }
        };
        controllers.insert(label, design);
    }
    let design = hybrid::HybridDesign {
        partition,
        bound,
        controllers,
    };
    let certs = hybrid::certify(&design);
    let mut by_label: BTreeMap<hybrid::Label, Vec<&hybrid::Certificate>> = BTreeMap::new();
    for c in certs.infeasible() {
        by_label.entry(c.label).or_default().push(c);
    }
    if by_label.is_empty() {
        return Ok(Certified { design, certs });
    }
    let mut out = Vec::new();
    for (label, bad) in by_label {
        let first = bad[0];
        let mut d = match &first.infeasible {
            Some(inf) => inf.to_diagnostic(),
            None => Diagnostic::error(format!(
                "controller {} is not certified in {}",
                label.event_name(),
                first.region
            )),
        };
        let vertex = first.infeasible.as_ref().and_then(|i| i.vertex);
        let at = match vertex {
            Some(k) => format!("u(v{k}) fails in {}", first.region),
            None => format!("fails in {}", first.region),
        };
        d = d.with_label(match bad.len() {
            1 => at,
            2 => format!("{at} and in {}", bad[1].region),
            n => format!("{at} and in {} more regions", n - 1),
        });
        out.push(CertifyError {
            label: Some(label.event_name().to_string()),
            vertex,
            diagnostic: d,
        });
    }
    Err(out)
}

/// The events of the plant `derive` builds for a partition of `rings` ×
/// `sectors` regions, with their controllability: the five controller
/// labels, `O[i,j]` per region and, with a leader, `Ob`. Known without
/// certifying, so that a `derive` that fails still declares them.
pub fn plant_events(rings: usize, sectors: usize, leader: bool) -> Vec<(String, bool)> {
    let mut out: Vec<(String, bool)> = hybrid::Label::ALL
        .iter()
        .map(|l| (l.event_name().to_string(), true))
        .collect();
    for i in 1..=rings {
        for j in 1..=sectors {
            out.push((hybrid::Region { i, j }.observation_name(), false));
        }
    }
    if leader {
        out.push((hybrid::plant::OB.to_string(), false));
    }
    out
}

/// True when `name` is an event `derive` would declare for some partition.
pub fn is_plant_event_name(name: &str) -> bool {
    name == hybrid::plant::OB
        || hybrid::Label::from_event_name(name).is_some()
        || name.starts_with("O[")
}

fn region((i, j): (usize, usize)) -> hybrid::Region {
    hybrid::Region { i, j }
}

/// The plant derived from the design (with the leader's obstacle event `Ob`
/// when `leader` is given), with the meaning of its states and events.
pub fn derive_plant(c: &Certified, leader: Option<(usize, usize)>) -> hybrid::PlantModel {
    match leader {
        None => hybrid::derive_plant(&c.design, &c.certs),
        Some(l) => hybrid::leader_plant(&c.design, &c.certs, region(l)),
    }
}

/// Why a closed-loop verdict failed, in one sentence, and its
/// counterexample (event ids of the closed loop, rendered at the edge).
fn explain(v: &hybrid::plant::ClosedLoopVerdict) -> (String, Option<Counterexample>) {
    let (why, s) = if !v.collision_free {
        (
            "the follower enters the leader's region",
            &v.collision_string,
        )
    } else if !v.controllable {
        (
            "the supervisor would have to disable an uncontrollable event",
            &v.controllability_counterexample,
        )
    } else if !v.nonblocking {
        (
            "the closed loop can reach a state from which ring 1 is unreachable",
            &v.blocking_string,
        )
    } else if !v.livelock_free {
        (
            "the closed loop can cycle forever outside ring 1",
            &v.livelock,
        )
    } else if !v.always_commanded {
        (
            "the supervisor leaves the follower in a region with no controller enabled",
            &v.uncommanded_string,
        )
    } else if !v.stays_in_ring1 {
        (
            "the follower can leave ring 1 again after reaching it",
            &v.ring1_exit_string,
        )
    } else {
        ("the closed loop fails", &None)
    };
    (why.to_string(), s.clone())
}

/// Whether the supervisor keeps the follower out of the leader's region
/// and still brings it to ring 1 (one region, or every region when `leader`
/// is `None`): S ‖ G_leader must be controllable, nonblocking, free of
/// cycles outside ring 1, always have a controller enabled in a region,
/// stay in ring 1 once there and never enter the leader's region.
pub fn collision_free(
    c: &Certified,
    supervisor: &Automaton,
    leader: Option<(usize, usize)>,
) -> Result<(bool, Option<Counterexample>, String), Diagnostic> {
    let verdict_in = |l: hybrid::Region| hybrid::LeaderVerdict {
        leader: l,
        verdict: hybrid::plant::verify_closed_loop(
            &hybrid::leader_plant(&c.design, &c.certs, l),
            supervisor,
            Some(l),
        ),
    };
    // Every region: decided at once (`all_leaders_ok`, without a leader
    // plant per region); the first failing region is then checked on its
    // own leader plant for the explanation and its string.
    // (regions checked, the first failing verdict, how many fail)
    let (total, first, failing): (usize, Option<hybrid::LeaderVerdict>, usize) = match leader {
        Some(l) => {
            let v = verdict_in(region(l));
            let bad = usize::from(!v.verdict.ok);
            (1, (bad == 1).then_some(v), bad)
        }
        None => match hybrid::plant::all_leaders_ok(&c.design, &c.certs, supervisor) {
            Some(ok) => {
                let regions: Vec<hybrid::Region> = c.design.partition.regions().collect();
                let first_bad = ok.iter().position(|ok| !ok);
                let failing = ok.iter().filter(|ok| !**ok).count();
                (
                    regions.len(),
                    first_bad.map(|k| verdict_in(regions[k])),
                    failing,
                )
            }
            None => {
                let all = hybrid::verify_all_leaders(&c.design, &c.certs, supervisor);
                let failing = all.iter().filter(|v| !v.verdict.ok).count();
                (all.len(), all.into_iter().find(|v| !v.verdict.ok), failing)
            }
        },
    };
    if let Some(e) = first.as_ref().and_then(|v| v.verdict.error.clone()) {
        return Err(Diagnostic::error(e).with_label("in this check"));
    }
    match &first {
        None => Ok((
            true,
            None,
            match leader {
                Some(l) => format!(
                    "with the leader in {}, the follower never enters its region and always reaches ring 1",
                    region(l)
                ),
                None => format!(
                    "for each of the {total} leader regions, the follower never enters it and always reaches ring 1"
                ),
            },
        )),
        Some(v) => {
            let (why, s) = explain(&v.verdict);
            let others = if failing > 1 {
                format!(" ({failing} leader regions fail)")
            } else {
                String::new()
            };
            Ok((
                false,
                s,
                format!("with the leader in {}, {why}{others}", v.leader),
            ))
        }
    }
}

/// The quotient of `g` by named classes of states (Sec. 5.3), computed by
/// the hybrid layer; every state must be in exactly one class.
pub fn quotient(g: &Automaton, classes: &[(String, Vec<String>)]) -> Result<Automaton, Diagnostic> {
    hybrid::refine(g, classes).map_err(|e| e.to_diagnostic())
}
