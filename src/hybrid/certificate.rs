//! Certified multi-affine vertex controllers (Sec. 4 of the paper, Theorems
//! 1–2, as corrected in PAPER-NOTES.md).
//!
//! For every region and every controller label we list, at each vertex, the
//! conditions of the theorems: "stay off edge E" (n·u < 0 for E's outer
//! normal, for every normal β of an arc) for each incident edge that is not
//! the exit edge, and, for an exit controller, "leave through the exit edge"
//! (n·u > 0) at all four vertices. Each condition is an open cone of
//! directions; the vertex's legal set U_i is their intersection with the
//! velocity bound. We then either check the user's explicit vertex values
//! or choose them (`Auto`: the cone bisector at the requested speed), and
//! report an infeasible vertex precisely: which conditions cannot hold
//! together, or which one the user's value breaks.
//!
//! Each certificate is checked a second, independent way, on the code path
//! the simulator uses: Cartesian points r·(cos θ, sin θ), densely along
//! every edge and on a grid over the closed region, go through
//! [`RegionGeom::interpolate`], and the field there is compared with the
//! edge's actual outer normal at the sample (and, inside, with the exit
//! direction and the velocity bound). The vertex conditions are
//! sufficient, the sampled ones are what the proofs need pointwise, so a
//! certificate is feasible only when both hold. Vertex values that pass
//! the vertex conditions but fail sampling reveal a bug in sctc and are
//! reported as an internal inconsistency; user values that fail the vertex
//! conditions but pass sampling are still infeasible, and the message says
//! that the field may work all the same.
//!
//! The origin. In ring 1, v0 and v2 are both the origin with different θ,
//! so the field of Eq. 7 is multi-valued there. sctc keeps the general
//! conditions at v0 and v2, including "stay off E_r^−" read as n·u < 0 for
//! every inner normal 1∠(β+π), β in the sector. That makes u(v0) and u(v2)
//! point outwards along every ray of the sector, so ṙ > 0 near the origin
//! inside the region: no trajectory that starts with r > 0 reaches the
//! origin, and the multi-valued point is never visited. (The simulator
//! rejects a start exactly at the origin for the same reason.) C_r^− is not
//! defined in ring 1 and C_r^+ not in the last ring (Remark 5); no
//! certificate is produced for them.

use serde::Serialize;
use std::f64::consts::{PI, TAU};

use crate::diagnostics::Diagnostic;

use super::geometry::{
    ControllerDesign, Edge, HybridDesign, Label, Region, RegionGeom, RegionVars, VelocityBound,
    dot, interpolate_lambdas, norm, unit,
};

/// Widths below this are treated as empty: the cones are open, and a sector
/// of exactly π/2 gives cones of width 0 up to rounding.
const EMPTY_WIDTH: f64 = 1e-12;

/// Under a polygon velocity bound, `Auto` never picks more than this
/// fraction of the largest speed the polygon allows in the chosen direction.
pub const AUTO_POLYGON_FRACTION: f64 = 0.9;

/// Samples per edge in the independent check, and the grid's size per side.
const EDGE_SAMPLES: usize = 257;
const GRID: usize = 24;

/// One condition of Theorems 1–2 at a vertex.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Condition {
    pub edge: Edge,
    /// True: n·u > 0 (leave through the edge); false: n·u < 0 (stay off it).
    pub exit: bool,
}

/// An open cone of directions (lo, hi), lo in [0, 2π), 0 < hi − lo < 2π.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Cone {
    pub lo: f64,
    pub hi: f64,
}

impl Cone {
    fn new(lo: f64, hi: f64) -> Option<Cone> {
        (hi - lo > EMPTY_WIDTH).then(|| {
            let shift = lo.rem_euclid(TAU) - lo;
            Cone {
                lo: lo + shift,
                hi: hi + shift,
            }
        })
    }

    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }

    pub fn bisector(&self) -> f64 {
        (self.lo + self.hi) / 2.0
    }

    /// The intersection of two cones of width at most π each, which is one
    /// cone or empty (two such arcs cannot meet in two pieces).
    fn intersect(self, other: Cone) -> Option<Cone> {
        let s = self.lo + (other.lo - self.lo).rem_euclid(TAU);
        let w = other.width();
        let pieces = [
            (s.max(self.lo), (s + w).min(self.hi)),
            ((s - TAU).max(self.lo), (s - TAU + w).min(self.hi)),
        ];
        pieces
            .into_iter()
            .filter(|(lo, hi)| hi - lo > EMPTY_WIDTH)
            .max_by(|a, b| (a.1 - a.0).total_cmp(&(b.1 - b.0)))
            .and_then(|(lo, hi)| Cone::new(lo, hi))
    }

    /// Signed angular clearance of direction φ: the distance to the nearer
    /// side when inside, minus the distance to the nearer side when outside.
    pub fn clearance(&self, phi: f64) -> f64 {
        let p = self.lo + (phi - self.lo).rem_euclid(TAU);
        if p < self.hi {
            (p - self.lo).min(self.hi - p)
        } else {
            -(p - self.hi).min(self.lo + TAU - p)
        }
    }
}

impl Condition {
    /// The outer normal angles [lo, hi] of the edge and the required sign.
    fn normals(&self, g: &RegionGeom) -> (f64, f64, f64) {
        let (lo, hi) = self.edge.normal_range(g.theta_lo, g.theta_hi);
        (lo, hi, if self.exit { 1.0 } else { -1.0 })
    }

    /// The directions φ of u for which the condition holds for every normal.
    pub fn cone(&self, g: &RegionGeom) -> Option<Cone> {
        let (lo, hi, s) = self.normals(g);
        if s > 0.0 {
            Cone::new(hi - PI / 2.0, lo + PI / 2.0)
        } else {
            Cone::new(hi + PI / 2.0, lo + 1.5 * PI)
        }
    }

    /// The worst value of s·(n·u) over the edge's normals (s = +1 for an exit
    /// condition, −1 for a stay-off one): positive exactly when `u` satisfies
    /// the condition. For an exit condition it is the least speed along the
    /// exit normal that `u` contributes.
    pub fn margin(&self, g: &RegionGeom, u: [f64; 2]) -> f64 {
        let (lo, hi, s) = self.normals(g);
        let speed = norm(u);
        if speed == 0.0 {
            return 0.0;
        }
        let phi = u[1].atan2(u[0]);
        // s·cos(φ − β) is smallest at an end of [lo, hi] or at its interior
        // critical point: β = φ − π for s = +1, β = φ for s = −1.
        let critical = if s > 0.0 { phi - PI } else { phi };
        let c = lo + (critical - lo).rem_euclid(TAU);
        let mut candidates = vec![lo, hi];
        if c <= hi {
            candidates.push(c);
        }
        candidates
            .into_iter()
            .map(|beta| s * dot(unit(beta), u))
            .fold(f64::INFINITY, f64::min)
    }

    /// The condition in words, in the paper's notation.
    pub fn describe(&self) -> String {
        let normal = match self.edge {
            Edge::RPlus => "for every outer normal 1∠β, β ∈ [θ_j, θ_{j+1}]",
            Edge::RMinus => "for every inner-arc normal 1∠(β+π), β ∈ [θ_j, θ_{j+1}]",
            Edge::ThetaPlus => "for the normal 1∠(θ_{j+1}+π/2)",
            Edge::ThetaMinus => "for the normal 1∠(θ_j−π/2)",
        };
        if self.exit {
            format!("leave through {}: n·u > 0 {normal}", self.edge.name())
        } else {
            format!("stay off {}: n·u < 0 {normal}", self.edge.name())
        }
    }
}

/// The edges meeting at vertex `k` (v0..v3).
fn incident_edges(k: usize) -> [Edge; 2] {
    match k {
        0 => [Edge::RMinus, Edge::ThetaMinus],
        1 => [Edge::RPlus, Edge::ThetaMinus],
        2 => [Edge::RMinus, Edge::ThetaPlus],
        _ => [Edge::RPlus, Edge::ThetaPlus],
    }
}

/// The conditions at vertex `k` for `label` (Theorem 1 for C0, Theorem 2 with
/// the notes' sign correction of Eq. 11 for the exit controllers).
pub fn vertex_conditions(label: Label, k: usize) -> Vec<Condition> {
    let exit = label.exit_edge();
    let mut out = Vec::new();
    if let Some(e) = exit {
        out.push(Condition {
            edge: e,
            exit: true,
        });
    }
    for e in incident_edges(k) {
        if Some(e) != exit {
            out.push(Condition {
                edge: e,
                exit: false,
            });
        }
    }
    out
}

/// The outcome of the independent dense sampling of one certificate.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SampledCheck {
    pub passed: bool,
    /// Number of points evaluated.
    pub samples: usize,
    /// The least s·(n·u) over all edge samples (positive when every edge
    /// sample points as required; n is the actual normal at the sample).
    pub worst_edge_margin: f64,
    /// For an exit controller, the least speed along the exit normal over
    /// the edge samples and the interior grid.
    pub worst_exit_speed: Option<f64>,
    /// The least slack of the velocity bound over all samples.
    pub worst_bound_slack: f64,
    /// The first failing sample, in words.
    pub failure: Option<String>,
}

/// Why a controller is infeasible at a vertex.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Infeasibility {
    /// The first failing vertex (0..3 for v0..v3); `None` when every vertex
    /// condition holds but the sampled check fails (an internal inconsistency).
    pub vertex: Option<usize>,
    /// The conditions that cannot hold together there (or that the user's
    /// value breaks), in words.
    pub conditions: Vec<String>,
    /// A full sentence for the user.
    pub message: String,
    /// All failing vertices, including `vertex`.
    pub failing_vertices: Vec<usize>,
    /// Some vertex's legal cone is empty because the sector is too wide
    /// (π/2 or more): no vertex value can help, only narrower sectors.
    pub sector_too_wide: bool,
}

impl Infeasibility {
    /// The infeasibility as a diagnostic without a location; the language
    /// layer adds the span of the controller's declaration.
    pub fn to_diagnostic(&self) -> Diagnostic {
        // Narrower sectors help only when a cone is empty, which needs a
        // sector at least π/2 wide; for a bad value in a narrow sector that
        // advice would send the user the wrong way.
        let hint = if self.sector_too_wide {
            "use sectors narrower than 90deg (π/2): no vertex value can satisfy these conditions together"
        } else {
            "choose vertex values inside the legal directions shown (or let sctc choose them with `auto(speed = ...)`)"
        };
        Diagnostic::error(self.message.clone()).with_hint(hint)
    }
}

/// The certificate of one controller label in one region.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Certificate {
    pub region: Region,
    pub label: Label,
    pub feasible: bool,
    /// u(v0..v3), Cartesian (zeros where sctc could not choose a value).
    pub vertex_values: [[f64; 2]; 4],
    /// The legal cone of directions at each vertex, before the speed bound;
    /// `None` where the conditions cannot hold together.
    pub vertex_cones: [Option<Cone>; 4],
    /// Per vertex, the signed angular clearance (radians) of u(v_k)'s
    /// direction from the sides of its cone; `None` where the cone is empty.
    pub angular_margins: [Option<f64>; 4],
    /// Per vertex, the least s·(n·u) over its conditions (m/s; > 0 when all hold).
    pub normal_margins: [f64; 4],
    /// Per vertex, how far u(v_k) is inside the velocity bound (> 0 when inside).
    pub bound_slacks: [f64; 4],
    /// max_k |u(v_k)|, which bounds |u(x)| over the region (convex combination).
    pub max_speed: f64,
    /// For an exit controller, min_k of the least n·u(v_k) over the exit
    /// normals: a lower bound of the exit speed everywhere in the region.
    pub min_exit_speed: Option<f64>,
    /// For a feasible exit controller, an upper bound on the time to leave
    /// the region from anywhere in it (seconds).
    pub exit_time_bound: Option<f64>,
    pub infeasible: Option<Infeasibility>,
    pub sampled_check: SampledCheck,
}

impl Certificate {
    /// The certified lower bound of the exit speed and the sampled minimum,
    /// when the bound is safe but loose: the sample lies more than 5 %
    /// above it. The bound is the least n·u over the vertex conditions
    /// (exact at a vertex, conservative inside), and the exit-time bound is
    /// computed from it, so a loose bound means a pessimistic exit time.
    pub fn loose_exit_speed(&self) -> Option<(f64, f64)> {
        let bound = self.min_exit_speed?;
        let seen = self.sampled_check.worst_exit_speed?;
        (seen > bound * 1.05 + 1e-9).then_some((bound, seen))
    }
}

/// All certificates of a design, sorted by (region, label).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CertificateTable {
    pub certificates: Vec<Certificate>,
}

impl CertificateTable {
    pub fn get(&self, region: Region, label: Label) -> Option<&Certificate> {
        self.certificates
            .binary_search_by(|c| (c.region, c.label).cmp(&(region, label)))
            .ok()
            .map(|k| &self.certificates[k])
    }

    /// True when a certificate exists and is feasible.
    pub fn feasible(&self, region: Region, label: Label) -> bool {
        self.get(region, label).is_some_and(|c| c.feasible)
    }

    pub fn infeasible(&self) -> impl Iterator<Item = &Certificate> {
        self.certificates.iter().filter(|c| !c.feasible)
    }

    pub fn all_feasible(&self) -> bool {
        self.certificates.iter().all(|c| c.feasible)
    }
}

/// Certifies every (region, label) of the design whose label is defined in
/// the region (see the module header).
///
/// Regions are independent, so they are certified on every available core
/// (in contiguous chunks, joined in order: the table is the same however
/// many threads ran).
pub fn certify(design: &HybridDesign) -> CertificateTable {
    let p = &design.partition;
    let regions: Vec<Region> = p.regions().collect();
    let one_chunk = |rs: &[Region]| -> Vec<Certificate> {
        let mut out = Vec::new();
        for &region in rs {
            let g = p.region(region.i, region.j);
            let samples = Samples::of(&g);
            for (&label, controller) in &design.controllers {
                if label.defined_in(p, region) {
                    out.push(certify_one_with(
                        &g,
                        &samples,
                        label,
                        controller,
                        &design.bound,
                    ));
                }
            }
        }
        out
    };
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(regions.len() / 64)
        .max(1);
    let mut certificates: Vec<Certificate> = if threads == 1 {
        one_chunk(&regions)
    } else {
        let chunk = regions.len().div_ceil(threads);
        std::thread::scope(|scope| {
            let handles: Vec<_> = regions
                .chunks(chunk)
                .map(|rs| scope.spawn(move || one_chunk(rs)))
                .collect();
            handles
                .into_iter()
                .flat_map(|h| h.join().expect("a certification thread panicked"))
                .collect()
        })
    };
    certificates.sort_by_key(|c| (c.region, c.label));
    CertificateTable { certificates }
}

/// An angle in degrees, as a user writes it (`45deg`), to 0.01°.
pub fn fmt_deg(a: f64) -> String {
    let d = format!("{:.2}", a.to_degrees());
    let d = d.trim_end_matches('0').trim_end_matches('.');
    format!("{}deg", if d == "-0" { "0" } else { d })
}

/// A number to 4 decimals without trailing zeros.
fn fmt_short(v: f64) -> String {
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// A vector as `speed @ angle`, the form vertex values are written in.
fn fmt_u(u: [f64; 2]) -> String {
    format!(
        "{} @ {}",
        fmt_short(norm(u)),
        fmt_deg(u[1].atan2(u[0]).rem_euclid(TAU))
    )
}

fn fmt_cone(c: &Cone) -> String {
    format!("({}, {})", fmt_deg(c.lo), fmt_deg(c.hi))
}

/// Certifies one label in one region.
pub fn certify_one(
    g: &RegionGeom,
    label: Label,
    controller: &ControllerDesign,
    bound: &VelocityBound,
) -> Certificate {
    certify_one_with(g, &Samples::of(g), label, controller, bound)
}

/// [`certify_one`] with the region's sample points already computed
/// (shared by every label of the region).
pub fn certify_one_with(
    g: &RegionGeom,
    samples: &Samples,
    label: Label,
    controller: &ControllerDesign,
    bound: &VelocityBound,
) -> Certificate {
    let region = g.region;
    let conds: [Vec<Condition>; 4] = std::array::from_fn(|k| vertex_conditions(label, k));
    let cones: [Option<Cone>; 4] = std::array::from_fn(|k| intersect_all(g, &conds[k]));
    let mut failures: Vec<(usize, Vec<String>, String)> = Vec::new();
    let bound_error = bound.validate().err();

    let values: [[f64; 2]; 4] = match controller {
        ControllerDesign::Explicit(f) => f(&RegionVars::of(g)),
        ControllerDesign::Auto { speed, margin } => std::array::from_fn(|k| {
            let Some(cone) = cones[k] else {
                return [0.0, 0.0];
            };
            let phi = cone.bisector();
            let half = cone.width() / 2.0;
            if !(speed.is_finite() && *speed > 0.0) {
                failures.push((
                    k,
                    vec![],
                    format!("the requested speed {speed} is not a positive number"),
                ));
                return [0.0, 0.0];
            }
            if !(margin.is_finite() && *margin >= 0.0) {
                failures.push((
                    k,
                    vec![],
                    format!(
                        "the requested margin {margin} is not a non-negative number of radians"
                    ),
                ));
                return [0.0, 0.0];
            }
            // "At least `margin` on either side": a cone exactly twice the
            // margin wide is accepted (its bisector is then `margin` from each
            // open side, so still strictly inside).
            if half < *margin {
                failures.push((
                    k,
                    conds[k].iter().map(|c| c.describe()).collect(),
                    format!(
                        "the legal cone {} is {} wide, which leaves less than the margin {margin} rad ({}) on either side of its bisector",
                        fmt_cone(&cone),
                        fmt_deg(cone.width()),
                        fmt_deg(*margin)
                    ),
                ));
            }
            // A polygon's limit depends on the direction chosen here, which
            // the user cannot easily foresee, so the speed is capped below
            // it rather than reported infeasible; a disk's limit is the same
            // in every direction, and a speed above it is reported.
            let speed = match bound {
                VelocityBound::Polygon { .. } if bound_error.is_none() => {
                    speed.min(AUTO_POLYGON_FRACTION * bound.max_speed_in(phi))
                }
                _ => *speed,
            };
            let u = unit(phi);
            [speed * u[0], speed * u[1]]
        }),
    };

    // Empty cones: find the smallest set of conditions that conflict.
    for k in 0..4 {
        if cones[k].is_none() {
            let conflict = minimal_conflict(g, &conds[k]);
            let words: Vec<String> = conflict.iter().map(|c| c.describe()).collect();
            let detail = conflict
                .iter()
                .map(|c| match c.cone(g) {
                    Some(cone) => format!("{} allows {}", c.edge.name(), fmt_cone(&cone)),
                    None => format!("{} allows no direction", c.edge.name()),
                })
                .collect::<Vec<_>>()
                .join("; ");
            failures.push((
                k,
                words.clone(),
                format!(
                    "no direction satisfies {} together ({detail}); the sector is {} wide and these cones need it narrower than 90deg (π/2)",
                    words
                        .iter()
                        .map(|w| format!("'{w}'"))
                        .collect::<Vec<_>>()
                        .join(" and "),
                    fmt_deg(g.width())
                ),
            ));
        }
    }

    let normal_margins: [f64; 4] = std::array::from_fn(|k| {
        conds[k]
            .iter()
            .map(|c| c.margin(g, values[k]))
            .fold(f64::INFINITY, f64::min)
    });
    let bound_slacks: [f64; 4] = std::array::from_fn(|k| bound.slack(values[k]));
    let angular_margins: [Option<f64>; 4] =
        std::array::from_fn(|k| cones[k].map(|c| c.clearance(values[k][1].atan2(values[k][0]))));

    // The user's (or our) values against each condition and the bound.
    for k in 0..4 {
        let u = values[k];
        if cones[k].is_none() {
            continue;
        }
        if !(u[0].is_finite() && u[1].is_finite()) {
            failures.push((k, vec![], format!("u(v{k}) = {u:?} is not a finite vector")));
            continue;
        }
        let broken: Vec<&Condition> = conds[k].iter().filter(|c| c.margin(g, u) <= 0.0).collect();
        if !broken.is_empty() {
            failures.push((
                k,
                broken.iter().map(|c| c.describe()).collect(),
                format!(
                    "u(v{k}) = {} breaks {}; the legal directions there are {}",
                    fmt_u(u),
                    broken
                        .iter()
                        .map(|c| format!(
                            "'{}' (worst s·n·u = {:.4})",
                            c.describe(),
                            c.margin(g, u)
                        ))
                        .collect::<Vec<_>>()
                        .join(" and "),
                    fmt_cone(&cones[k].unwrap())
                ),
            ));
        }
        if let Some(e) = &bound_error {
            failures.push((k, vec![], format!("{e}")));
        } else if bound_slacks[k] <= 0.0 {
            failures.push((
                k,
                vec![format!("the velocity bound {}", bound.describe())],
                format!(
                    "u(v{k}) = {} is not strictly inside the velocity bound {} (the largest speed in its direction is {:.4})",
                    fmt_u(u),
                    bound.describe(),
                    bound.max_speed_in(u[1].atan2(u[0]))
                ),
            ));
        }
    }

    failures.sort_by_key(|f| f.0);
    // The second, independent check; a certificate needs both.
    let sampled_check = sampled_check(samples, label, &values, bound);
    let explicit = matches!(controller, ControllerDesign::Explicit(_));
    let sector_too_wide = cones.iter().any(Option::is_none);
    let (feasible, infeasible) = combine_checks(
        region,
        label,
        explicit,
        sector_too_wide,
        &failures,
        &sampled_check,
    );

    let max_speed = values.iter().map(|&u| norm(u)).fold(0.0, f64::max);
    let (min_exit_speed, exit_time_bound) = match label.exit_edge() {
        None => (None, None),
        Some(e) => {
            let exit = Condition {
                edge: e,
                exit: true,
            };
            let m = values
                .iter()
                .map(|&u| exit.margin(g, u))
                .fold(f64::INFINITY, f64::min);
            let distance = match e {
                Edge::RPlus | Edge::RMinus => Some(g.r_hi - g.r_lo),
                // The largest distance of a region point from the exit ray's
                // line, which the trajectory approaches at speed ≥ m.
                Edge::ThetaPlus | Edge::ThetaMinus => {
                    (g.width() < PI / 2.0).then(|| g.r_hi * g.width().sin())
                }
            };
            let t = if feasible && m > 0.0 {
                distance.map(|d| d / m)
            } else {
                None
            };
            (Some(m), t)
        }
    };

    Certificate {
        region,
        label,
        feasible,
        vertex_values: values,
        vertex_cones: cones,
        angular_margins,
        normal_margins,
        bound_slacks,
        max_speed,
        min_exit_speed,
        exit_time_bound,
        infeasible,
        sampled_check,
    }
}

/// The verdict of both checks: feasible only when every vertex condition
/// holds and the sampled check passes. A failing vertex is reported first
/// (with a note when the user's `explicit` values pass the sampled check
/// anyway; sctc's own choice failing only means it found no value); a sampled
/// failure with every vertex condition holding is an internal
/// inconsistency and is reported as one.
fn combine_checks(
    region: Region,
    label: Label,
    explicit: bool,
    sector_too_wide: bool,
    failures: &[(usize, Vec<String>, String)],
    sampled_check: &SampledCheck,
) -> (bool, Option<Infeasibility>) {
    let feasible = failures.is_empty() && sampled_check.passed;
    let infeasible = match failures.first() {
        Some((k, conditions, why)) => {
            let mut failing: Vec<usize> = failures.iter().map(|f| f.0).collect();
            failing.dedup();
            let others = if failing.len() > 1 {
                format!(
                    " (failing vertices: {})",
                    failing
                        .iter()
                        .map(|v| format!("v{v}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            } else {
                String::new()
            };
            // The vertex conditions are sufficient, not necessary: say so
            // when the field itself passes the sampled check.
            let sampled_note = if explicit && sampled_check.passed {
                ". The dense sampled check of the interpolated field passes nonetheless: the vertex conditions are sufficient, not necessary, so this field may well work, but sctc certifies only what the vertex conditions prove."
            } else {
                ""
            };
            Some(Infeasibility {
                vertex: Some(*k),
                conditions: conditions.clone(),
                message: format!(
                    "{} {} is infeasible at vertex v{k}: {why}{others}{sampled_note}",
                    region,
                    label.event_name(),
                ),
                failing_vertices: failing,
                sector_too_wide,
            })
        }
        None if !sampled_check.passed => Some(Infeasibility {
            vertex: None,
            conditions: vec![],
            message: format!(
                "{} {} is not certified because of an internal inconsistency: the vertex values satisfy every vertex condition, which should imply the sampled ones, but the dense sampled check of the interpolated field fails ({}); this is a bug in sctc, please report it",
                region,
                label.event_name(),
                sampled_check
                    .failure
                    .as_deref()
                    .unwrap_or("no failure recorded")
            ),
            failing_vertices: vec![],
            sector_too_wide: false,
        }),
        None => None,
    };
    (feasible, infeasible)
}

fn intersect_all(g: &RegionGeom, conds: &[Condition]) -> Option<Cone> {
    let mut acc = conds.first()?.cone(g)?;
    for c in &conds[1..] {
        acc = acc.intersect(c.cone(g)?)?;
    }
    Some(acc)
}

/// The smallest subset of `conds` (one alone, then pairs, then all) whose
/// cones have an empty intersection.
fn minimal_conflict(g: &RegionGeom, conds: &[Condition]) -> Vec<Condition> {
    for c in conds {
        if c.cone(g).is_none() {
            return vec![*c];
        }
    }
    for a in 0..conds.len() {
        for b in a + 1..conds.len() {
            let pair = [conds[a], conds[b]];
            if intersect_all(g, &pair).is_none() {
                return pair.to_vec();
            }
        }
    }
    conds.to_vec()
}

/// The outer normals that hold at one edge sample.
enum Normals {
    One([[f64; 2]; 1]),
    /// Every inner normal of the sector, at the origin.
    Fan(Vec<[f64; 2]>),
}

impl Normals {
    fn as_slice(&self) -> &[[f64; 2]] {
        match self {
            Normals::One(n) => n,
            Normals::Fan(v) => v,
        }
    }
}

/// The independent check, on the same code path as the simulator: points
/// r·(cos θ, sin θ) in Cartesian coordinates, the field at each through
/// [`RegionGeom::interpolate`] (polar angle from `atan2`, clamped λ, the
/// origin convention). Every edge is sampled densely and the field compared
/// with the edge's actual outer normal at the sample; a grid over the
/// closed region (edges and vertices included) gives the speed towards the
/// exit; the velocity bound is checked everywhere sampled.
///
/// In ring 1 the inner arc is the origin, sampled once as a Cartesian point
/// and held to the certificate's reading of that edge there: n·u < 0 for
/// every inner normal 1∠(β+π) of the sector. The rays are sampled for
/// r > 0 only, since their end at the origin is that same point.
/// The points of a region's sampled check with what the check needs at
/// each, computed once per region and shared by its labels: the field at a
/// point depends on the label only through the vertex values (the λ weights
/// are the region's), so the transcendental work (point, normals, λ) is done
/// once, not once per label. The values are exactly those the per-label
/// computation gave.
pub struct Samples {
    /// Per edge of [`Edge::ALL`]: (point, λ_r, λ_θ, the outer normals there).
    edges: [Vec<EdgeSample>; 4],
    /// The grid over the closed region: (point, λ_r, λ_θ, the normal of each edge of
    /// [`Edge::ALL`] at the point's angle).
    grid: Vec<GridSample>,
}

type EdgeSample = ([f64; 2], f64, f64, Normals);
type GridSample = ([f64; 2], f64, f64, [[f64; 2]; 4]);

impl Samples {
    pub fn of(g: &RegionGeom) -> Samples {
        let point = |r: f64, theta: f64| [r * theta.cos(), r * theta.sin()];
        let ts = |n: usize| (0..n).map(move |s| s as f64 / (n - 1) as f64);
        let one = |n: [f64; 2]| Normals::One([n]);
        let with_lambdas = |pts: Vec<([f64; 2], Normals)>| {
            pts.into_iter()
                .map(|(p, n)| {
                    let (lr, lt) = g.lambdas(p);
                    (p, lr, lt, n)
                })
                .collect::<Vec<_>>()
        };
        let edges = Edge::ALL.map(|edge| {
            // (point, the outer normals that hold there) for each sample; one
            // normal except at the origin, kept inline.
            let pts: Vec<([f64; 2], Normals)> = match edge {
                Edge::RPlus => ts(EDGE_SAMPLES)
                    .map(|t| {
                        let th = g.theta_lo + t * g.width();
                        (point(g.r_hi, th), one(unit(th)))
                    })
                    .collect(),
                Edge::RMinus if g.r_lo == 0.0 => vec![(
                    [0.0, 0.0],
                    Normals::Fan(
                        ts(EDGE_SAMPLES)
                            .map(|t| unit(g.theta_lo + t * g.width() + PI))
                            .collect(),
                    ),
                )],
                Edge::RMinus => ts(EDGE_SAMPLES)
                    .map(|t| {
                        let th = g.theta_lo + t * g.width();
                        (point(g.r_lo, th), one(unit(th + PI)))
                    })
                    .collect(),
                Edge::ThetaPlus | Edge::ThetaMinus => {
                    let th = if edge == Edge::ThetaPlus {
                        g.theta_hi
                    } else {
                        g.theta_lo
                    };
                    let n = edge.normal_at(th, g.theta_lo, g.theta_hi);
                    ts(EDGE_SAMPLES)
                        .map(|t| g.r_lo + t * (g.r_hi - g.r_lo))
                        .filter(|&r| r > 0.0)
                        .map(|r| (point(r, th), one(n)))
                        .collect()
                }
            };
            with_lambdas(pts)
        });
        // The grid covers the closed region, its edges and vertices
        // included: the exit speed is smallest at a vertex (the certified
        // bound is exact there), and a grid of cell midpoints reported a
        // worst exit speed above the field's minimum. The origin (ring 1's
        // inner "arc") is left to the edge samples and its convention.
        let mut grid = Vec::with_capacity(GRID * GRID);
        for a in 0..GRID {
            for b in 0..GRID {
                let (lr, lt) = (a as f64 / (GRID - 1) as f64, b as f64 / (GRID - 1) as f64);
                let r = g.r_lo + lr * (g.r_hi - g.r_lo);
                if r == 0.0 {
                    continue;
                }
                let th = g.theta_lo + lt * g.width();
                let p = point(r, th);
                let (plr, plt) = g.lambdas(p);
                let normals = Edge::ALL.map(|e| e.normal_at(th, g.theta_lo, g.theta_hi));
                grid.push((p, plr, plt, normals));
            }
        }
        Samples { edges, grid }
    }
}

fn sampled_check(
    samples: &Samples,
    label: Label,
    u: &[[f64; 2]; 4],
    bound: &VelocityBound,
) -> SampledCheck {
    let exit = label.exit_edge();
    let mut count = 0usize;
    let mut worst_edge = f64::INFINITY;
    let mut worst_exit: Option<f64> = exit.map(|_| f64::INFINITY);
    let mut worst_slack = f64::INFINITY;
    let mut failure: Option<String> = None;
    let fmt_p = |p: [f64; 2]| format!("({:.4}, {:.4})", p[0], p[1]);
    // `edge` is the sampled edge, or None inside the region; the place is
    // only put into words when the check fails (this runs for every sample).
    let check_bound = |edge: Option<Edge>,
                       p: [f64; 2],
                       v: [f64; 2],
                       worst: &mut f64,
                       failure: &mut Option<String>| {
        let slack = bound.slack(v);
        *worst = worst.min(slack);
        if slack <= 0.0 && failure.is_none() {
            let where_ = edge.map_or("inside the region".to_string(), |e| {
                format!("on {}", e.name())
            });
            *failure = Some(format!(
                "{where_} at {} the field {} is outside the velocity bound {}",
                fmt_p(p),
                fmt_u(v),
                bound.describe()
            ));
        }
    };

    for (k, edge) in Edge::ALL.into_iter().enumerate() {
        let sign = if Some(edge) == exit { 1.0 } else { -1.0 };
        for (p, lr, lt, normals) in &samples.edges[k] {
            let (p, v) = (*p, interpolate_lambdas(u, *lr, *lt));
            count += 1;
            for &n in normals.as_slice() {
                let m = sign * dot(n, v);
                worst_edge = worst_edge.min(m);
                if m <= 0.0 && failure.is_none() {
                    failure = Some(format!(
                        "on {} at {} the field {} gives n·u = {:.4} for the normal {}, which should be {} 0",
                        edge.name(),
                        fmt_p(p),
                        fmt_u(v),
                        dot(n, v),
                        fmt_u(n),
                        if sign > 0.0 { ">" } else { "<" }
                    ));
                }
            }
            check_bound(Some(edge), p, v, &mut worst_slack, &mut failure);
        }
    }
    let exit_k = exit.and_then(|e| Edge::ALL.iter().position(|&x| x == e));
    for (p, lr, lt, normals) in &samples.grid {
        let (p, v) = (*p, interpolate_lambdas(u, *lr, *lt));
        count += 1;
        check_bound(None, p, v, &mut worst_slack, &mut failure);
        if let (Some(e), Some(k), Some(w)) = (exit, exit_k, worst_exit.as_mut()) {
            // ṙ (or −ṙ) for an arc, n·u with the fixed normal for a ray.
            let s = dot(normals[k], v);
            *w = w.min(s);
            if s <= 0.0 && failure.is_none() {
                failure = Some(format!(
                    "inside the region at {} the field {} does not move towards {} (speed along its normal {:.4})",
                    fmt_p(p),
                    fmt_u(v),
                    e.name(),
                    s
                ));
            }
        }
    }
    let samples = count;
    SampledCheck {
        passed: failure.is_none(),
        samples,
        worst_edge_margin: worst_edge,
        worst_exit_speed: worst_exit,
        worst_bound_slack: worst_slack,
        failure,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hybrid::geometry::Partition;
    use std::collections::BTreeMap;
    use std::sync::Arc;

    fn all_auto(partition: Partition) -> HybridDesign {
        let mut controllers = BTreeMap::new();
        for l in Label::ALL {
            controllers.insert(
                l,
                ControllerDesign::Auto {
                    speed: 1.0,
                    margin: 0.05,
                },
            );
        }
        HybridDesign {
            partition,
            bound: VelocityBound::Disk { radius: 1.5 },
            controllers,
        }
    }

    #[test]
    fn cone_arithmetic() {
        let a = Cone::new(0.0, PI).unwrap();
        let b = Cone::new(PI / 2.0, 1.5 * PI).unwrap();
        let c = a.intersect(b).unwrap();
        assert!((c.lo - PI / 2.0).abs() < 1e-12 && (c.hi - PI).abs() < 1e-12);
        // Wrapping: (−π/4, π/4) ∩ (0, π) = (0, π/4).
        let d = Cone::new(-PI / 4.0, PI / 4.0).unwrap();
        let e = d.intersect(a).unwrap();
        assert!(
            (e.lo - 0.0).abs() < 1e-12 && (e.hi - PI / 4.0).abs() < 1e-12,
            "{e:?}"
        );
        assert!(
            Cone::new(0.0, 1.0)
                .unwrap()
                .intersect(Cone::new(2.0, 3.0).unwrap())
                .is_none()
        );
        assert!((a.clearance(PI / 4.0) - PI / 4.0).abs() < 1e-12);
        assert!((a.clearance(-0.1) + 0.1).abs() < 1e-12);
    }

    #[test]
    fn c0_cones_match_eq_14() {
        let p = Partition::uniform(20.0, 4, 12).unwrap();
        let g = p.region(2, 3);
        let (a, b) = (g.theta_lo, g.theta_hi);
        let expected = [
            (a, a + PI / 2.0),
            (PI / 2.0 + b, PI + a),
            (b - PI / 2.0, b),
            (PI + b, a + 1.5 * PI),
        ];
        for (k, &(lo, hi)) in expected.iter().enumerate() {
            let c = intersect_all(&g, &vertex_conditions(Label::C0, k)).unwrap();
            let shift = c.lo - lo;
            assert!(
                (shift / TAU - (shift / TAU).round()).abs() < 1e-12
                    && (c.width() - (hi - lo)).abs() < 1e-12,
                "v{k}: {c:?} vs ({lo}, {hi})"
            );
        }
        // Eq. 15: C_r^- at v0 and v1 is (θ_{j+1}+π/2, θ_j+π), at v2 and v3 (θ_{j+1}+π, θ_j+3π/2).
        for (k, (lo, hi)) in [
            (0, (b + PI / 2.0, a + PI)),
            (1, (b + PI / 2.0, a + PI)),
            (2, (b + PI, a + 1.5 * PI)),
            (3, (b + PI, a + 1.5 * PI)),
        ] {
            let c = intersect_all(&g, &vertex_conditions(Label::RMinus, k)).unwrap();
            assert!((c.width() - (hi - lo)).abs() < 1e-12);
            assert!(((c.lo - lo).rem_euclid(TAU)).min(TAU - (c.lo - lo).rem_euclid(TAU)) < 1e-9);
        }
    }

    #[test]
    fn paper_parameters_are_feasible_everywhere_defined() {
        let design = all_auto(Partition::uniform(20.0, 4, 12).unwrap());
        let table = certify(&design);
        // 48 regions × 5 labels, minus C_r^- in ring 1 and C_r^+ in ring 4.
        assert_eq!(table.certificates.len(), 48 * 5 - 12 - 12);
        for c in &table.certificates {
            assert!(c.feasible, "{:?}", c.infeasible);
            assert!(c.sampled_check.passed, "{:?}", c.sampled_check.failure);
            assert!(c.max_speed < 1.5);
            if c.label != Label::C0 {
                assert!(c.min_exit_speed.unwrap() > 0.0);
                let t = c.exit_time_bound.unwrap();
                assert!(t > 0.0 && t.is_finite());
                assert!(
                    c.sampled_check.worst_exit_speed.unwrap() >= c.min_exit_speed.unwrap() - 1e-12
                );
            }
        }
        assert!(table.get(Region { i: 1, j: 1 }, Label::RMinus).is_none());
        assert!(table.get(Region { i: 4, j: 1 }, Label::RPlus).is_none());
        assert!(table.feasible(Region { i: 4, j: 12 }, Label::ThetaPlus));
    }

    #[test]
    fn section_8_c0_values_pass() {
        let design = HybridDesign::paper();
        let table = certify(&design);
        let c0: Vec<_> = table
            .certificates
            .iter()
            .filter(|c| c.label == Label::C0)
            .collect();
        assert_eq!(c0.len(), 48);
        for c in c0 {
            assert!(c.feasible, "{:?}", c.infeasible);
            assert!(c.sampled_check.passed);
            assert!((c.max_speed - 1.0).abs() < 1e-12);
            // The paper's values sit 0.1 Δθ inside the cone sides at v0.
            let m = c.angular_margins[0].unwrap();
            assert!((m - 0.1 * PI / 6.0).abs() < 1e-9, "{m}");
        }
        assert!(table.all_feasible());
    }

    #[test]
    fn the_sampled_exit_speed_reaches_the_vertices() {
        // The sampled check covers the closed region, vertices included,
        // so its least exit speed is the field's minimum, never above it:
        // a grid of cell midpoints reported 0.720 for Cr_plus where the
        // field's minimum, at the vertices on the sector rays, is 1/√2 (auto
        // speed 1 at 45° to the radius). It is never below the certified
        // lower bound either.
        let design = HybridDesign::paper();
        let table = certify(&design);
        for c in &table.certificates {
            if let (Some(bound), Some(seen)) = (c.min_exit_speed, c.sampled_check.worst_exit_speed)
            {
                assert!(
                    seen >= bound - 1e-9,
                    "{} {:?}: {seen} < {bound}",
                    c.region,
                    c.label
                );
            }
        }
        let cr_plus = table
            .certificates
            .iter()
            .filter(|c| c.label == Label::RPlus && c.region.i >= 2)
            .map(|c| c.sampled_check.worst_exit_speed.unwrap())
            .fold(f64::INFINITY, f64::min);
        assert!(
            (cr_plus - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-9,
            "{cr_plus}"
        );
    }

    #[test]
    fn a_quarter_sector_is_reported_precisely() {
        // Four sectors of exactly π/2: C0 is still feasible, the θ exits are not.
        let design = all_auto(Partition::uniform(10.0, 2, 4).unwrap());
        let table = certify(&design);
        let c = table.get(Region { i: 2, j: 1 }, Label::ThetaPlus).unwrap();
        assert!(!c.feasible);
        let inf = c.infeasible.as_ref().unwrap();
        assert_eq!(inf.vertex, Some(0));
        assert_eq!(inf.conditions.len(), 2, "{inf:?}");
        assert!(
            inf.conditions
                .iter()
                .any(|w| w.contains("leave through E_theta^+"))
        );
        assert!(inf.conditions.iter().any(|w| w.contains("stay off E_r^-")));
        assert!(
            inf.message
                .contains("R[2,1] Ctheta_plus is infeasible at vertex v0"),
            "{}",
            inf.message
        );
        assert!(inf.message.contains("narrower than 90deg (π/2)"));
        assert!(inf.sector_too_wide);
        assert!(
            inf.to_diagnostic()
                .render()
                .contains("error: R[2,1] Ctheta_plus")
        );
        // v3 only meets E_r^+ and E_theta^+, whose cones still overlap at π/2.
        assert_eq!(inf.failing_vertices, vec![0, 1, 2]);
        assert!(!c.sampled_check.passed);
        assert!(c.exit_time_bound.is_none());
        // C0 needs it too: Ω1 = (θ_{j+1}+π/2, θ_j+π) and Ω3 are empty at π/2.
        let c0 = table.get(Region { i: 2, j: 1 }, Label::C0).unwrap();
        assert_eq!(c0.infeasible.as_ref().unwrap().failing_vertices, vec![1, 3]);
        // C_r^+ alone only needs sectors narrower than π (its cones are (θ_j, θ_j+π/2) and the like).
        assert!(table.feasible(Region { i: 1, j: 1 }, Label::RPlus));
        // A wider sector (2π/3) also breaks C0.
        let wide = all_auto(
            Partition::new(
                vec![0.0, 5.0],
                vec![0.0, 2.0 * PI / 3.0, 4.0 * PI / 3.0, TAU],
            )
            .unwrap(),
        );
        let t = certify(&wide);
        let c0 = t.get(Region { i: 1, j: 2 }, Label::C0).unwrap();
        assert!(!c0.feasible);
        assert_eq!(c0.infeasible.as_ref().unwrap().conditions.len(), 2);
    }

    #[test]
    fn explicit_values_are_checked_against_each_condition_and_the_bound() {
        let p = Partition::uniform(20.0, 4, 12).unwrap();
        let mut design = all_auto(p);
        // C0 with all vertex values pointing radially inwards breaks the inner-arc
        // condition at v0 and v2.
        design.controllers.insert(
            Label::C0,
            ControllerDesign::Explicit(Arc::new(|v: &RegionVars| {
                let m = (v.theta_lo + v.theta_hi) / 2.0 + PI;
                [[m.cos(), m.sin()]; 4]
            })),
        );
        // C_theta^+ at speed 2 exceeds the bound.
        design.controllers.insert(
            Label::ThetaPlus,
            ControllerDesign::Auto {
                speed: 2.0,
                margin: 0.0,
            },
        );
        let t = certify(&design);
        let c = t.get(Region { i: 2, j: 1 }, Label::C0).unwrap();
        let inf = c.infeasible.as_ref().unwrap();
        assert_eq!(inf.vertex, Some(0));
        assert!(inf.conditions[0].contains("stay off E_r^-"), "{inf:?}");
        assert!(inf.message.contains("breaks"));
        // Radially inwards also crosses the rays at v1..v3.
        assert!(c.normal_margins.iter().all(|&m| m < 0.0));
        // The sampled check agrees: the field crosses the inner arc.
        assert!(!c.sampled_check.passed);
        assert!(c.sampled_check.failure.as_ref().unwrap().contains("E_r^-"));
        let c = t.get(Region { i: 2, j: 1 }, Label::ThetaPlus).unwrap();
        assert!(!c.feasible);
        assert!(
            c.infeasible
                .as_ref()
                .unwrap()
                .message
                .contains("velocity bound")
        );
        assert!(!c.sampled_check.passed);
    }

    #[test]
    fn a_polygon_bound_limits_the_auto_speed() {
        let mut design = all_auto(Partition::uniform(20.0, 4, 12).unwrap());
        design.bound = VelocityBound::Polygon {
            vertices: vec![[1.2, 1.2], [-1.2, 1.2], [-1.2, -1.2], [1.2, -1.2]],
        };
        let t = certify(&design);
        assert!(t.all_feasible());
        design.bound = VelocityBound::Polygon {
            vertices: vec![[0.9, 0.9], [-0.9, 0.9], [-0.9, -0.9], [0.9, -0.9]],
        };
        let t = certify(&design);
        // Directions near the axes allow only about 0.9 < 1: `auto` lowers the
        // speed there to 90% of the limit instead of failing.
        assert!(t.all_feasible(), "{:?}", t.infeasible().next());
        let mut capped = 0;
        for c in &t.certificates {
            for u in c.vertex_values {
                let limit = design.bound.max_speed_in(u[1].atan2(u[0]));
                let want = (AUTO_POLYGON_FRACTION * limit).min(1.0);
                assert!(
                    (norm(u) - want).abs() < 1e-9,
                    "{:?} {:?}",
                    c.region,
                    c.label
                );
                capped += usize::from(want < 1.0);
            }
        }
        assert!(capped > 0);
        // A disk's limit does not depend on the direction: too fast is an error.
        design.bound = VelocityBound::Disk { radius: 0.9 };
        let t = certify(&design);
        assert_eq!(t.infeasible().count(), t.certificates.len());
        for c in t.infeasible() {
            assert!(
                c.infeasible
                    .as_ref()
                    .unwrap()
                    .message
                    .contains("velocity bound")
            );
        }
    }

    #[test]
    fn the_auto_margin_is_at_least_and_not_more_than_asked() {
        let p = Partition::uniform(20.0, 4, 12).unwrap();
        let g = p.region(2, 3);
        let bound = VelocityBound::Disk { radius: 1.5 };
        let auto = |margin: f64| ControllerDesign::Auto { speed: 1.0, margin };
        let cones = certify_one(&g, Label::C0, &auto(0.0), &bound).vertex_cones;
        let half = cones
            .iter()
            .map(|c| c.unwrap().width() / 2.0)
            .fold(f64::INFINITY, f64::min);
        // (margin, feasible): exactly half the cone's width is still "at least".
        for (margin, feasible) in [
            (0.0, true),
            (half / 2.0, true),
            (half, true),
            (half.next_up(), false),
            (half * 1.5, false),
        ] {
            let c = certify_one(&g, Label::C0, &auto(margin), &bound);
            assert_eq!(
                c.feasible, feasible,
                "margin {margin} vs half {half}: {:?}",
                c.infeasible
            );
            if !feasible {
                let m = &c.infeasible.as_ref().unwrap().message;
                assert!(m.contains("less than the margin"), "{m}");
                assert!(!m.contains("nonetheless"), "{m}");
            } else {
                assert!(
                    c.angular_margins
                        .iter()
                        .all(|m| m.unwrap() >= margin - 1e-12)
                );
            }
        }
    }

    #[test]
    fn values_outside_the_vertex_cones_that_pass_sampling_say_so() {
        // Sec. 8's C0, except u(v1) turned 0.05 rad past the side
        // θ_{j+1} + π/2 of its cone Ω1: it breaks "stay off E_r^+" for the
        // normals near θ_{j+1}, but at v1 itself the normal is θ_j, and along
        // the arc u(v3) dominates where those normals apply.
        let mut design = HybridDesign::paper();
        let ControllerDesign::Explicit(paper) = ControllerDesign::paper_c0(1.0) else {
            panic!("the paper's C0 has explicit values")
        };
        design.controllers.insert(
            Label::C0,
            ControllerDesign::Explicit(Arc::new(move |v: &RegionVars| {
                let mut u = paper(v);
                u[1] = unit(v.theta_hi + PI / 2.0 - 0.05);
                u
            })),
        );
        let t = certify(&design);
        for c in t.certificates.iter().filter(|c| c.label == Label::C0) {
            assert!(!c.feasible, "{:?}", c.region);
            assert!(c.sampled_check.passed, "{:?}", c.sampled_check.failure);
            let inf = c.infeasible.as_ref().unwrap();
            assert_eq!(inf.vertex, Some(1));
            assert!(inf.message.contains("stay off E_r^+"), "{}", inf.message);
            assert!(
                inf.message.contains(
                    "sampled check of the interpolated field passes nonetheless: the vertex conditions are sufficient, not necessary"
                ),
                "{}",
                inf.message
            );
        }
    }

    #[test]
    fn a_failing_sampled_check_is_never_feasible() {
        let sampled = |failure: Option<&str>| SampledCheck {
            passed: failure.is_none(),
            samples: 1,
            worst_edge_margin: 0.0,
            worst_exit_speed: None,
            worst_bound_slack: 0.0,
            failure: failure.map(str::to_string),
        };
        let r = Region { i: 2, j: 3 };
        let vertex_failure = vec![(2, vec!["c".to_string()], "u(v2) breaks c".to_string())];
        // (vertex failures, sampled failure, feasible, vertex, message part)
        type Case<'a> = (
            &'a [(usize, Vec<String>, String)],
            Option<&'a str>,
            bool,
            Option<usize>,
            &'a str,
        );
        let cases: &[Case] = &[
            (&[], None, true, None, ""),
            (
                &[],
                Some("on E_r^+ at (1, 2) ..."),
                false,
                None,
                "R[2,3] C0 is not certified because of an internal inconsistency: the vertex values satisfy every vertex condition, which should imply the sampled ones, but the dense sampled check of the interpolated field fails (on E_r^+ at (1, 2) ...)",
            ),
            (
                &vertex_failure,
                Some("x"),
                false,
                Some(2),
                "R[2,3] C0 is infeasible at vertex v2: u(v2) breaks c",
            ),
            (&vertex_failure, None, false, Some(2), "passes nonetheless"),
        ];
        for &(failures, failure, feasible, vertex, message) in cases {
            let (f, inf) = combine_checks(r, Label::C0, true, false, failures, &sampled(failure));
            assert_eq!(f, feasible, "{failure:?}");
            assert_eq!(inf.is_none(), feasible);
            if let Some(inf) = inf {
                assert_eq!(inf.vertex, vertex);
                assert!(inf.message.contains(message), "{}", inf.message);
            }
        }
    }

    #[test]
    fn the_sampled_check_visits_cartesian_points_and_the_origin_once() {
        // Ring 1: the outer arc, the origin once (the degenerate inner arc),
        // both rays without their end at the origin, and the grid over the
        // closed region without its row at the origin.
        let design = HybridDesign::paper();
        let t = certify(&design);
        let ring1 = EDGE_SAMPLES + 1 + 2 * (EDGE_SAMPLES - 1) + GRID * (GRID - 1);
        let outer = 4 * EDGE_SAMPLES + GRID * GRID;
        for c in &t.certificates {
            let want = if c.region.i == 1 { ring1 } else { outer };
            assert_eq!(
                c.sampled_check.samples, want,
                "{:?} {:?}",
                c.region, c.label
            );
            assert!(c.feasible && c.sampled_check.passed);
        }
        // A failure names the Cartesian point where it happens.
        let mut design = HybridDesign::paper();
        design.controllers.insert(
            Label::C0,
            ControllerDesign::Explicit(Arc::new(|_: &RegionVars| [[1.0, 0.0]; 4])),
        );
        let t = certify(&design);
        let c = t.get(Region { i: 1, j: 4 }, Label::C0).unwrap();
        let f = c.sampled_check.failure.as_deref().unwrap();
        assert!(f.contains(" at (") && f.contains("the field"), "{f}");
    }

    #[test]
    fn sampled_checks_agree_with_vertex_certificates_on_non_uniform_partitions() {
        let radii = vec![0.0, 1.0, 4.0, 9.0, 20.0];
        let angles = vec![0.0, 0.3, 0.9, 1.4, 2.0, 2.6, 3.1, 3.7, 4.4, 5.0, 5.6, TAU];
        let design = all_auto(Partition::new(radii, angles).unwrap());
        let t = certify(&design);
        for c in &t.certificates {
            assert_eq!(
                c.feasible, c.sampled_check.passed,
                "{:?} {:?}",
                c.region, c.label
            );
        }
        assert!(t.all_feasible());
    }
}
