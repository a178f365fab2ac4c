//! Polar partition geometry (Sec. 3.1 of the paper, as corrected in
//! PAPER-NOTES.md), the velocity bound, controller labels and the plain-data
//! design that the language layer hands to the hybrid layer.
//!
//! Conventions (PAPER-NOTES.md, "Partition"):
//! - radii r_1 = 0 < … < r_{n_r} = R_m, angles θ_1 = 0 < … < θ_{n_θ} = 2π;
//! - region R\[i,j\] = {r_i ≤ r ≤ r_{i+1}, θ_j ≤ θ ≤ θ_{j+1}}, 1-based, ring 1
//!   innermost;
//! - vertices v0 = (r_i, θ_j), v1 = (r_{i+1}, θ_j), v2 = (r_i, θ_{j+1}),
//!   v3 = (r_{i+1}, θ_{j+1});
//! - edges E_r^+ (outer arc v1 v3, normal 1∠β, β ∈ \[θ_j, θ_{j+1}\]), E_r^−
//!   (inner arc v0 v2, normal 1∠(β+π)), E_θ^+ (ray θ_{j+1}, v2 v3, normal
//!   1∠(θ_{j+1}+π/2)), E_θ^− (ray θ_j, v0 v1, normal 1∠(θ_j−π/2)).
//!
//! The multi-affine interpolation is in (r, θ), not in (x, y) (the notes'
//! correction of Eq. 7); [`RegionGeom::interpolate`] implements it.

use serde::Serialize;
use std::collections::BTreeMap;
use std::f64::consts::{PI, TAU};
use std::fmt;
use std::sync::Arc;

use crate::diagnostics::Diagnostic;

/// How close to a region boundary (metres for radii, radians for angles) a
/// point counts as on it in [`Partition::regions_containing`].
pub const BOUNDARY_TOLERANCE: f64 = 1e-9;

/// Tolerance for "the last angle is 2π" and similar input checks.
pub const INPUT_TOLERANCE: f64 = 1e-9;

/// Why a partition or a velocity bound was rejected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GeometryError {
    #[error("a partition needs at least {min} {what}, got {got}")]
    TooFew {
        what: &'static str,
        min: usize,
        got: usize,
    },
    #[error("{what} must be finite numbers, but entry {index} is {value}")]
    NotFinite {
        what: &'static str,
        index: usize,
        value: f64,
    },
    #[error("{what} must start at 0, but the first one is {value}")]
    DoesNotStartAtZero { what: &'static str, value: f64 },
    #[error(
        "{what} must be strictly increasing, but entry {index} ({value}) is not greater than the one before ({previous})"
    )]
    NotIncreasing {
        what: &'static str,
        index: usize,
        value: f64,
        previous: f64,
    },
    #[error("angles must end at 2π (6.283185307…), but the last one is {value}")]
    AnglesDoNotEndAtTwoPi { value: f64 },
    #[error("the control horizon R_m must be positive and finite, got {value}")]
    BadRadius { value: f64 },
    #[error("the velocity bound {what}")]
    BadBound { what: String },
}

impl GeometryError {
    /// The error as a diagnostic without a location; the language layer adds
    /// the span of the offending declaration.
    pub fn to_diagnostic(&self) -> Diagnostic {
        let hint = match self {
            GeometryError::AnglesDoNotEndAtTwoPi { .. } => {
                "write the last angle as `2*pi` so that the sectors close the circle"
            }
            GeometryError::BadBound { .. } => {
                "a velocity bound is a disk `|u| < v` or a convex polygon around the origin"
            }
            _ => "radii run from 0 to R_m and angles from 0 to 2π, each strictly increasing",
        };
        Diagnostic::error(self.to_string()).with_hint(hint)
    }
}

/// A polar partition of the disk of radius R_m.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Partition {
    radii: Vec<f64>,
    angles: Vec<f64>,
}

/// A region R\[i,j\]: 1-based ring `i` (1 innermost) and sector `j`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub struct Region {
    pub i: usize,
    pub j: usize,
}

impl fmt::Display for Region {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "R[{},{}]", self.i, self.j)
    }
}

impl Region {
    /// The plant state name `R[i,j]`.
    pub fn state_name(&self) -> String {
        self.to_string()
    }

    /// The detection state name `d[i,j]`.
    pub fn detection_name(&self) -> String {
        format!("d[{},{}]", self.i, self.j)
    }

    /// The observation event name `O[i,j]`.
    pub fn observation_name(&self) -> String {
        format!("O[{},{}]", self.i, self.j)
    }
}

fn check_sequence(what: &'static str, v: &[f64]) -> Result<(), GeometryError> {
    if v.len() < 2 {
        return Err(GeometryError::TooFew {
            what,
            min: 2,
            got: v.len(),
        });
    }
    for (index, &value) in v.iter().enumerate() {
        if !value.is_finite() {
            return Err(GeometryError::NotFinite { what, index, value });
        }
    }
    if v[0] != 0.0 {
        return Err(GeometryError::DoesNotStartAtZero { what, value: v[0] });
    }
    for index in 1..v.len() {
        if v[index] <= v[index - 1] {
            return Err(GeometryError::NotIncreasing {
                what,
                index,
                value: v[index],
                previous: v[index - 1],
            });
        }
    }
    Ok(())
}

impl Partition {
    /// The paper's uniform partition: `rings` rings of equal width and
    /// `sectors` sectors of equal angle (so n_r = rings + 1, n_θ = sectors + 1).
    pub fn uniform(r_max: f64, rings: usize, sectors: usize) -> Result<Partition, GeometryError> {
        if !(r_max.is_finite() && r_max > 0.0) {
            return Err(GeometryError::BadRadius { value: r_max });
        }
        if rings < 1 {
            return Err(GeometryError::TooFew {
                what: "rings",
                min: 1,
                got: rings,
            });
        }
        if sectors < 2 {
            // One sector would be the whole disk, whose two rays coincide.
            return Err(GeometryError::TooFew {
                what: "sectors",
                min: 2,
                got: sectors,
            });
        }
        let radii = (0..=rings)
            .map(|k| r_max * k as f64 / rings as f64)
            .collect();
        let angles = (0..=sectors)
            .map(|k| TAU * k as f64 / sectors as f64)
            .collect();
        Partition::new(radii, angles)
    }

    /// A partition with explicit radii and angles: both strictly increasing
    /// and starting at 0, angles ending at 2π (within 1e-9; the last angle is
    /// then stored as exactly 2π so that sectors close the circle).
    pub fn new(radii: Vec<f64>, mut angles: Vec<f64>) -> Result<Partition, GeometryError> {
        check_sequence("radii", &radii)?;
        check_sequence("angles", &angles)?;
        if angles.len() < 3 {
            return Err(GeometryError::TooFew {
                what: "angles (two sectors)",
                min: 3,
                got: angles.len(),
            });
        }
        let last = *angles.last().unwrap();
        if (last - TAU).abs() > INPUT_TOLERANCE {
            return Err(GeometryError::AnglesDoNotEndAtTwoPi { value: last });
        }
        *angles.last_mut().unwrap() = TAU;
        Ok(Partition { radii, angles })
    }

    /// Number of rings, n_r − 1.
    pub fn rings(&self) -> usize {
        self.radii.len() - 1
    }

    /// Number of sectors, n_θ − 1.
    pub fn sectors(&self) -> usize {
        self.angles.len() - 1
    }

    pub fn radii(&self) -> &[f64] {
        &self.radii
    }

    pub fn angles(&self) -> &[f64] {
        &self.angles
    }

    /// The control horizon R_m.
    pub fn r_max(&self) -> f64 {
        *self.radii.last().unwrap()
    }

    /// Every region in ring-major order (R\[1,1\], R\[1,2\], …).
    pub fn regions(&self) -> impl Iterator<Item = Region> + '_ {
        (1..=self.rings()).flat_map(move |i| (1..=self.sectors()).map(move |j| Region { i, j }))
    }

    /// The sector after `j`, anticlockwise, wrapping from the last to 1.
    pub fn next_sector(&self, j: usize) -> usize {
        if j == self.sectors() { 1 } else { j + 1 }
    }

    /// The sector before `j`, clockwise, wrapping from 1 to the last.
    pub fn prev_sector(&self, j: usize) -> usize {
        if j == 1 { self.sectors() } else { j - 1 }
    }

    /// The region that contains `p`, or `None` outside the control horizon
    /// (or for a non-finite point).
    ///
    /// Boundary rule: rings and sectors are half-open, [r_i, r_{i+1}) and
    /// [θ_j, θ_{j+1}), so a point on a boundary belongs to the region on its
    /// outer / anticlockwise side; the exceptions are the outer circle
    /// r = R_m, which belongs to the last ring, and the origin, whose angle
    /// is taken as 0 and which therefore lies in R\[1,1\]. The angle of p is
    /// `atan2` mapped into [0, 2π).
    pub fn locate(&self, p: [f64; 2]) -> Option<Region> {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return None;
        }
        let r = p[0].hypot(p[1]);
        if r > self.r_max() {
            return None;
        }
        let theta = angle_0_2pi(p);
        let i = self.radii[1..self.radii.len() - 1].partition_point(|&ri| ri <= r) + 1;
        let j = self.angles[1..self.angles.len() - 1].partition_point(|&tj| tj <= theta) + 1;
        Some(Region { i, j })
    }

    /// Every region whose closed set {r_i ≤ r ≤ r_{i+1}, θ_j ≤ θ ≤ θ_{j+1}}
    /// contains `p`, in ring-major order: one region for an interior point,
    /// two on an edge, up to four at a vertex and the whole of ring 1 at the
    /// origin; none outside the horizon or for a non-finite point. A point
    /// within [`BOUNDARY_TOLERANCE`] of a boundary counts as on it, so that a
    /// point meant to lie on a boundary but rounded off it is treated the
    /// conservative way.
    ///
    /// [`Partition::locate`] picks one of these regions. A leader exactly on a
    /// boundary occupies all of them, so collision avoidance must forbid them
    /// all (see [`crate::hybrid::plant::leader_plant_in`]).
    pub fn regions_containing(&self, p: [f64; 2]) -> Vec<Region> {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return Vec::new();
        }
        let r = p[0].hypot(p[1]);
        if r > self.r_max() + BOUNDARY_TOLERANCE {
            return Vec::new();
        }
        let rings: Vec<usize> = (1..=self.rings())
            .filter(|&i| {
                self.radii[i - 1] - BOUNDARY_TOLERANCE <= r
                    && r <= self.radii[i] + BOUNDARY_TOLERANCE
            })
            .collect();
        let sectors: Vec<usize> = if r <= BOUNDARY_TOLERANCE {
            (1..=self.sectors()).collect()
        } else {
            let theta = angle_0_2pi(p);
            (1..=self.sectors())
                .filter(|&j| {
                    let (a, b) = (self.angles[j - 1], self.angles[j]);
                    // θ near 0 is also θ near 2π, the end of the last sector.
                    let near = |x: f64, t: f64| (x - t).abs() <= BOUNDARY_TOLERANCE;
                    (a - BOUNDARY_TOLERANCE <= theta && theta <= b + BOUNDARY_TOLERANCE)
                        || (j == self.sectors() && near(theta, 0.0))
                        || (j == 1 && near(theta, TAU))
                })
                .collect()
        };
        rings
            .iter()
            .flat_map(|&i| sectors.iter().map(move |&j| Region { i, j }))
            .collect()
    }

    /// The geometry of R\[i,j\] (1-based). Panics on indices out of range,
    /// which is a caller bug, not bad input: regions come from [`Partition::regions`]
    /// or [`Partition::locate`].
    pub fn region(&self, i: usize, j: usize) -> RegionGeom {
        assert!(
            (1..=self.rings()).contains(&i) && (1..=self.sectors()).contains(&j),
            "region R[{i},{j}] is outside a partition of {} rings and {} sectors",
            self.rings(),
            self.sectors()
        );
        RegionGeom::new(
            Region { i, j },
            self.radii[i - 1],
            self.radii[i],
            self.angles[j - 1],
            self.angles[j],
        )
    }

    /// The region next to `region` across `edge`, or `None` when the edge is
    /// the outer circle of the horizon or the origin.
    pub fn neighbour(&self, region: Region, edge: Edge) -> Option<Region> {
        let Region { i, j } = region;
        match edge {
            Edge::RPlus => (i < self.rings()).then_some(Region { i: i + 1, j }),
            Edge::RMinus => (i > 1).then_some(Region { i: i - 1, j }),
            Edge::ThetaPlus => Some(Region {
                i,
                j: self.next_sector(j),
            }),
            Edge::ThetaMinus => Some(Region {
                i,
                j: self.prev_sector(j),
            }),
        }
    }
}

/// The polar angle of `p` in [0, 2π); the origin has angle 0, whatever the
/// signs of its zero coordinates (`atan2(0, −0)` alone would give π).
pub fn angle_0_2pi(p: [f64; 2]) -> f64 {
    if is_origin(p) {
        return 0.0;
    }
    let t = p[1].atan2(p[0]);
    let t = if t < 0.0 { t + TAU } else { t };
    // −tiny + 2π rounds to 2π, which belongs to angle 0.
    if t >= TAU { 0.0 } else { t }
}

/// True for the origin, including its signed-zero spellings.
fn is_origin(p: [f64; 2]) -> bool {
    p[0] == 0.0 && p[1] == 0.0
}

/// `x` wrapped into (−π, π].
pub fn wrap_pi(x: f64) -> f64 {
    let mut y = x.rem_euclid(TAU);
    if y > PI {
        y -= TAU;
    }
    y
}

/// The unit vector 1∠φ.
pub fn unit(phi: f64) -> [f64; 2] {
    [phi.cos(), phi.sin()]
}

pub fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

pub fn norm(a: [f64; 2]) -> f64 {
    a[0].hypot(a[1])
}

/// One of the four edges of a region.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub enum Edge {
    /// The outer arc r = r_{i+1} (vertices v1, v3).
    RPlus,
    /// The inner arc r = r_i (vertices v0, v2); a point in ring 1.
    RMinus,
    /// The ray θ = θ_{j+1} (vertices v2, v3).
    ThetaPlus,
    /// The ray θ = θ_j (vertices v0, v1).
    ThetaMinus,
}

impl Edge {
    pub const ALL: [Edge; 4] = [Edge::RPlus, Edge::RMinus, Edge::ThetaPlus, Edge::ThetaMinus];

    /// The paper's name of the edge.
    pub fn name(self) -> &'static str {
        match self {
            Edge::RPlus => "E_r^+",
            Edge::RMinus => "E_r^-",
            Edge::ThetaPlus => "E_theta^+",
            Edge::ThetaMinus => "E_theta^-",
        }
    }

    /// The two vertices (indices into v0..v3) on this edge.
    pub fn vertices(self) -> [usize; 2] {
        match self {
            Edge::RPlus => [1, 3],
            Edge::RMinus => [0, 2],
            Edge::ThetaPlus => [2, 3],
            Edge::ThetaMinus => [0, 1],
        }
    }

    /// The range [lo, hi] of outer-normal angles of this edge in a sector
    /// [a, b]: an interval for an arc, a single angle for a ray.
    pub fn normal_range(self, a: f64, b: f64) -> (f64, f64) {
        match self {
            Edge::RPlus => (a, b),
            Edge::RMinus => (a + PI, b + PI),
            Edge::ThetaPlus => (b + PI / 2.0, b + PI / 2.0),
            Edge::ThetaMinus => (a - PI / 2.0, a - PI / 2.0),
        }
    }

    /// The outer normal at a boundary point with polar angle `theta` (arcs)
    /// or the fixed normal (rays).
    pub fn normal_at(self, theta: f64, a: f64, b: f64) -> [f64; 2] {
        match self {
            Edge::RPlus => unit(theta),
            Edge::RMinus => unit(theta + PI),
            Edge::ThetaPlus => unit(b + PI / 2.0),
            Edge::ThetaMinus => unit(a - PI / 2.0),
        }
    }
}

/// The geometry of one region: its bounds, vertices (Cartesian), edges and
/// outer normals.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RegionGeom {
    pub region: Region,
    pub r_lo: f64,
    pub r_hi: f64,
    pub theta_lo: f64,
    pub theta_hi: f64,
    /// v0..v3 in Cartesian coordinates. In ring 1, v0 and v2 are both the origin.
    pub vertices: [[f64; 2]; 4],
    /// v0..v3 in polar coordinates (r, θ); v0 and v2 keep different θ in ring 1.
    pub polar_vertices: [[f64; 2]; 4],
    pub edges: [EdgeGeom; 4],
}

/// One edge of a region with its vertices and outer-normal angles.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EdgeGeom {
    pub edge: Edge,
    pub vertices: [usize; 2],
    /// The outer normal is 1∠β for β in [normal_lo, normal_hi]; equal bounds
    /// mean a fixed normal (a ray).
    pub normal_lo: f64,
    pub normal_hi: f64,
    /// True for the inner arc of ring 1, which is the single point at the origin.
    pub degenerate: bool,
}

impl RegionGeom {
    fn new(region: Region, r_lo: f64, r_hi: f64, theta_lo: f64, theta_hi: f64) -> Self {
        let polar_vertices = [
            [r_lo, theta_lo],
            [r_hi, theta_lo],
            [r_lo, theta_hi],
            [r_hi, theta_hi],
        ];
        let vertices = polar_vertices.map(|[r, t]| [r * t.cos(), r * t.sin()]);
        let edges = Edge::ALL.map(|edge| {
            let (normal_lo, normal_hi) = edge.normal_range(theta_lo, theta_hi);
            EdgeGeom {
                edge,
                vertices: edge.vertices(),
                normal_lo,
                normal_hi,
                degenerate: edge == Edge::RMinus && r_lo == 0.0,
            }
        });
        RegionGeom {
            region,
            r_lo,
            r_hi,
            theta_lo,
            theta_hi,
            vertices,
            polar_vertices,
            edges,
        }
    }

    /// The sector angle Δθ = θ_{j+1} − θ_j.
    pub fn width(&self) -> f64 {
        self.theta_hi - self.theta_lo
    }

    /// The angle of `p` measured so that it is continuous across the
    /// sector: θ_j + (an offset in (Δθ/2 − π, Δθ/2 + π]). Points slightly
    /// outside the region (Runge–Kutta stages) get a nearby, not a wrapped, angle.
    /// The origin has angle 0 here as in [`angle_0_2pi`].
    pub fn local_theta(&self, p: [f64; 2]) -> f64 {
        let mid = self.theta_lo + self.width() / 2.0;
        let t = if is_origin(p) { 0.0 } else { p[1].atan2(p[0]) };
        mid + wrap_pi(t - mid)
    }

    /// (λ_r, λ_θ) of `p` for this region's multi-affine interpolation,
    /// each clamped to [0, 1].
    ///
    /// Clamping. A point slightly outside the region (a Runge–Kutta stage,
    /// rounding on an edge) gets the field of the nearest point of the
    /// region in (r, θ), never an extrapolation: the field is then a
    /// convex combination of the vertex values everywhere, so |u| never
    /// exceeds the largest vertex speed, which the certificates rely on.
    ///
    /// The origin. In ring 1 the origin is the degenerate inner arc, where
    /// the field of Eq. 7 is multi-valued (v0 and v2 are the same point).
    /// sctc's convention: there λ_r = 0 and the origin's angle is 0 (as in
    /// [`Partition::locate`]), measured continuously from the middle of the
    /// sector (see [`RegionGeom::local_theta`]) and clamped. So λ_θ = 0 and
    /// the field is u(v0) in sectors whose middle lies below π, and λ_θ = 1
    /// and the field is u(v2) in the others. Both values satisfy "stay off
    /// E_r^−" for every inner normal of the sector (the certificate's
    /// reading of the origin), and without the clamp λ_θ would reach 6 in
    /// R\[1,7\] of the paper's partition, an extrapolation of 10.5 m/s.
    pub fn lambdas(&self, p: [f64; 2]) -> (f64, f64) {
        let r = norm(p);
        let lr = (r - self.r_lo) / (self.r_hi - self.r_lo);
        // At the origin the convention is applied exactly: the continuous
        // angle would give it only up to rounding (5e-16 in R[1,1]).
        let lt = if is_origin(p) {
            if self.theta_lo + self.width() / 2.0 < PI {
                0.0
            } else {
                1.0
            }
        } else {
            (self.local_theta(p) - self.theta_lo) / self.width()
        };
        (lr.clamp(0.0, 1.0), lt.clamp(0.0, 1.0))
    }

    /// The multi-affine field in (r, θ) with vertex values `u`:
    /// (1−λ_θ)(1−λ_r)u0 + (1−λ_θ)λ_r u1 + λ_θ(1−λ_r)u2 + λ_θλ_r u3, with
    /// (λ_r, λ_θ) from [`RegionGeom::lambdas`] (clamped; the origin
    /// convention is documented there).
    pub fn interpolate(&self, u: &[[f64; 2]; 4], p: [f64; 2]) -> [f64; 2] {
        let (lr, lt) = self.lambdas(p);
        interpolate_lambdas(u, lr, lt)
    }

    /// The signed clearances of `p` from the four edges, in the order of
    /// [`Edge::ALL`]; all are ≥ 0 inside the region. Radial ones are in
    /// metres, angular ones in radians (θ measured continuously across the
    /// sector, see [`RegionGeom::local_theta`]).
    pub fn clearances(&self, p: [f64; 2]) -> [f64; 4] {
        let r = norm(p);
        let t = self.local_theta(p);
        [
            self.r_hi - r,
            r - self.r_lo,
            self.theta_hi - t,
            t - self.theta_lo,
        ]
    }
}

/// The interpolation formula for given λ_r, λ_θ.
pub fn interpolate_lambdas(u: &[[f64; 2]; 4], lr: f64, lt: f64) -> [f64; 2] {
    let w = [
        (1.0 - lt) * (1.0 - lr),
        (1.0 - lt) * lr,
        lt * (1.0 - lr),
        lt * lr,
    ];
    let mut out = [0.0; 2];
    for k in 0..4 {
        out[0] += w[k] * u[k][0];
        out[1] += w[k] * u[k][1];
    }
    out
}

/// The velocity bound U: an open convex set containing the origin. The
/// bound is strict, |u| < v for a disk, strictly inside for a polygon.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum VelocityBound {
    Disk { radius: f64 },
    Polygon { vertices: Vec<[f64; 2]> },
}

impl VelocityBound {
    /// Checks that the bound is a disk of positive radius or a convex
    /// polygon (either orientation) with the origin strictly inside.
    pub fn validate(&self) -> Result<(), GeometryError> {
        match self {
            VelocityBound::Disk { radius } => {
                if radius.is_finite() && *radius > 0.0 {
                    Ok(())
                } else {
                    Err(GeometryError::BadBound {
                        what: format!("needs a positive finite speed, got {radius}"),
                    })
                }
            }
            VelocityBound::Polygon { vertices } => {
                if vertices.len() < 3 {
                    return Err(GeometryError::BadBound {
                        what: format!("polygon needs at least 3 vertices, got {}", vertices.len()),
                    });
                }
                if vertices
                    .iter()
                    .any(|v| !(v[0].is_finite() && v[1].is_finite()))
                {
                    return Err(GeometryError::BadBound {
                        what: "polygon has a non-finite vertex".into(),
                    });
                }
                let n = vertices.len();
                let mut sign = 0.0f64;
                for k in 0..n {
                    let (p, q, s) = (vertices[k], vertices[(k + 1) % n], vertices[(k + 2) % n]);
                    let cross = (q[0] - p[0]) * (s[1] - q[1]) - (q[1] - p[1]) * (s[0] - q[0]);
                    if cross.abs() < 1e-15 {
                        return Err(GeometryError::BadBound {
                            what: format!(
                                "polygon has collinear or repeated vertices around vertex {}",
                                (k + 1) % n + 1
                            ),
                        });
                    }
                    if sign == 0.0 {
                        sign = cross.signum();
                    } else if cross.signum() != sign {
                        return Err(GeometryError::BadBound {
                            what: "polygon is not convex".into(),
                        });
                    }
                }
                // A convex polygon with consistent turning can still wind
                // twice (a pentagram); the turning angle rules that out.
                let mut turning = 0.0;
                for k in 0..n {
                    let (p, q, s) = (vertices[k], vertices[(k + 1) % n], vertices[(k + 2) % n]);
                    let d1 = (q[1] - p[1]).atan2(q[0] - p[0]);
                    let d2 = (s[1] - q[1]).atan2(s[0] - q[0]);
                    turning += wrap_pi(d2 - d1);
                }
                if (turning.abs() - TAU).abs() > 1e-6 {
                    return Err(GeometryError::BadBound {
                        what: "polygon winds more than once".into(),
                    });
                }
                if self.half_planes().iter().any(|&(_, h)| h <= 0.0) {
                    return Err(GeometryError::BadBound {
                        what: "polygon must contain the origin strictly inside".into(),
                    });
                }
                Ok(())
            }
        }
    }

    /// The polygon as half-planes n·x < h with unit outer normals n.
    fn half_planes(&self) -> Vec<([f64; 2], f64)> {
        let VelocityBound::Polygon { vertices } = self else {
            return Vec::new();
        };
        let n = vertices.len();
        // Orientation from the signed area; outer normals depend on it.
        let area: f64 = (0..n)
            .map(|k| {
                let (p, q) = (vertices[k], vertices[(k + 1) % n]);
                p[0] * q[1] - p[1] * q[0]
            })
            .sum();
        let ccw = area > 0.0;
        (0..n)
            .map(|k| {
                let (p, q) = (vertices[k], vertices[(k + 1) % n]);
                let d = [q[0] - p[0], q[1] - p[1]];
                let len = norm(d);
                let nrm = if ccw {
                    [d[1] / len, -d[0] / len]
                } else {
                    [-d[1] / len, d[0] / len]
                };
                (nrm, dot(nrm, p))
            })
            .collect()
    }

    /// The supremum of speeds allowed in direction φ (the bound itself is strict).
    pub fn max_speed_in(&self, phi: f64) -> f64 {
        match self {
            VelocityBound::Disk { radius } => *radius,
            VelocityBound::Polygon { .. } => {
                let d = unit(phi);
                self.half_planes()
                    .iter()
                    .filter_map(|&(n, h)| {
                        let c = dot(n, d);
                        (c > 0.0).then(|| h / c)
                    })
                    .fold(f64::INFINITY, f64::min)
            }
        }
    }

    /// How far `u` is inside the bound: positive inside, ≤ 0 on or outside.
    /// For a disk it is v − |u|; for a polygon the least distance to an edge line.
    pub fn slack(&self, u: [f64; 2]) -> f64 {
        match self {
            VelocityBound::Disk { radius } => radius - norm(u),
            VelocityBound::Polygon { .. } => self
                .half_planes()
                .iter()
                .map(|&(n, h)| h - dot(n, u))
                .fold(f64::INFINITY, f64::min),
        }
    }

    /// A description for messages, e.g. "|u| < 1.5".
    pub fn describe(&self) -> String {
        match self {
            VelocityBound::Disk { radius } => format!("|u| < {radius}"),
            VelocityBound::Polygon { vertices } => format!(
                "u inside the polygon {}",
                vertices
                    .iter()
                    .map(|v| format!("({}, {})", v[0], v[1]))
                    .collect::<Vec<_>>()
                    .join(" ")
            ),
        }
    }
}

/// A controller label: the invariant controller C0 or an exit controller C_q^s.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub enum Label {
    C0,
    RPlus,
    RMinus,
    ThetaPlus,
    ThetaMinus,
}

impl Label {
    pub const ALL: [Label; 5] = [
        Label::C0,
        Label::RPlus,
        Label::RMinus,
        Label::ThetaPlus,
        Label::ThetaMinus,
    ];

    /// The plant event name, fixed for the whole project.
    pub fn event_name(self) -> &'static str {
        match self {
            Label::C0 => "C0",
            Label::RPlus => "Cr_plus",
            Label::RMinus => "Cr_minus",
            Label::ThetaPlus => "Ctheta_plus",
            Label::ThetaMinus => "Ctheta_minus",
        }
    }

    /// The label of an event name, if it is one of the five.
    pub fn from_event_name(name: &str) -> Option<Label> {
        Label::ALL.into_iter().find(|l| l.event_name() == name)
    }

    /// The edge this controller drives trajectories out through; `None` for C0.
    pub fn exit_edge(self) -> Option<Edge> {
        match self {
            Label::C0 => None,
            Label::RPlus => Some(Edge::RPlus),
            Label::RMinus => Some(Edge::RMinus),
            Label::ThetaPlus => Some(Edge::ThetaPlus),
            Label::ThetaMinus => Some(Edge::ThetaMinus),
        }
    }

    /// Whether the label is defined in `region` at all: C_r^− does not exist
    /// in ring 1 (Remark 5, its target would be ambiguous) and C_r^+ does not
    /// exist in the last ring (it would leave the control horizon).
    pub fn defined_in(self, partition: &Partition, region: Region) -> bool {
        match self {
            Label::RMinus => region.i > 1,
            Label::RPlus => region.i < partition.rings(),
            _ => true,
        }
    }
}

/// The variables a user's vertex-value expressions may mention for one region.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RegionVars {
    pub i: usize,
    pub j: usize,
    pub r_lo: f64,
    pub r_hi: f64,
    pub theta_lo: f64,
    pub theta_hi: f64,
}

impl RegionVars {
    pub fn of(g: &RegionGeom) -> Self {
        RegionVars {
            i: g.region.i,
            j: g.region.j,
            r_lo: g.r_lo,
            r_hi: g.r_hi,
            theta_lo: g.theta_lo,
            theta_hi: g.theta_hi,
        }
    }
}

/// How the vertex values of one controller label are obtained.
#[derive(Clone)]
pub enum ControllerDesign {
    /// sctc chooses: at each vertex the bisector of the legal cone at `speed`,
    /// provided the cone leaves at least `margin` radians on either side of it
    /// (a cone exactly 2·margin wide is accepted). Under a polygon velocity
    /// bound the speed is capped at
    /// [`AUTO_POLYGON_FRACTION`](super::certificate::AUTO_POLYGON_FRACTION)
    /// (90%) of the largest speed the polygon allows in the bisector's
    /// direction, since that limit depends on the direction sctc picks; under
    /// a disk a `speed` at or above the radius is reported as infeasible.
    Auto { speed: f64, margin: f64 },
    /// The user's vertex values u(v0..v3), Cartesian, as a function of the region.
    Explicit(Arc<VertexValuesFn>),
}

/// The user's vertex values as a function of the region: u(v0..v3), Cartesian.
pub type VertexValuesFn = dyn Fn(&RegionVars) -> [[f64; 2]; 4] + Send + Sync;

impl fmt::Debug for ControllerDesign {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ControllerDesign::Auto { speed, margin } => f
                .debug_struct("Auto")
                .field("speed", speed)
                .field("margin", margin)
                .finish(),
            ControllerDesign::Explicit(_) => f.write_str("Explicit(..)"),
        }
    }
}

impl ControllerDesign {
    /// Sec. 8's C0 vertex values at speed `speed` (the paper uses 1):
    /// u(v0) = s∠(π/2 + θ_j − 0.1Δθ), u(v1) = s∠(π/2 + θ_{j+1} + 0.1Δθ),
    /// u(v2) = s∠(3π/2 + θ_{j+1} + 0.1Δθ), u(v3) = s∠(3π/2 + θ_j − 0.1Δθ).
    pub fn paper_c0(speed: f64) -> ControllerDesign {
        ControllerDesign::Explicit(Arc::new(move |v: &RegionVars| {
            let d = v.theta_hi - v.theta_lo;
            let at = |phi: f64| [speed * phi.cos(), speed * phi.sin()];
            [
                at(PI / 2.0 + v.theta_lo - 0.1 * d),
                at(PI / 2.0 + v.theta_hi + 0.1 * d),
                at(3.0 * PI / 2.0 + v.theta_hi + 0.1 * d),
                at(3.0 * PI / 2.0 + v.theta_lo - 0.1 * d),
            ]
        }))
    }
}

/// Everything the hybrid layer needs: the partition, the velocity bound and
/// a design for each controller label to provide.
#[derive(Clone, Debug)]
pub struct HybridDesign {
    pub partition: Partition,
    pub bound: VelocityBound,
    pub controllers: BTreeMap<Label, ControllerDesign>,
}

impl HybridDesign {
    /// The paper's Sec. 8 set-up: R_m = 20 m, 4 rings × 12 sectors,
    /// |u| < 1.5 m/s, the paper's C0 values at speed 1 and automatically
    /// chosen exit controllers at speed 1 with a 0.05 rad margin.
    pub fn paper() -> HybridDesign {
        let mut controllers = BTreeMap::new();
        controllers.insert(Label::C0, ControllerDesign::paper_c0(1.0));
        for l in [
            Label::RPlus,
            Label::RMinus,
            Label::ThetaPlus,
            Label::ThetaMinus,
        ] {
            controllers.insert(
                l,
                ControllerDesign::Auto {
                    speed: 1.0,
                    margin: 0.05,
                },
            );
        }
        HybridDesign {
            partition: Partition::uniform(20.0, 4, 12).expect("the paper's partition is valid"),
            bound: VelocityBound::Disk { radius: 1.5 },
            controllers,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> Partition {
        Partition::uniform(20.0, 4, 12).unwrap()
    }

    #[test]
    fn uniform_partition_has_the_paper_shape() {
        let p = paper();
        assert_eq!((p.rings(), p.sectors()), (4, 12));
        assert_eq!(p.radii(), &[0.0, 5.0, 10.0, 15.0, 20.0]);
        assert_eq!(p.angles()[12], TAU);
        assert_eq!(p.regions().count(), 48);
    }

    #[test]
    fn bad_partitions_are_rejected_with_the_reason() {
        let check = |radii: Vec<f64>, angles: Vec<f64>, expected: &str| {
            let err = Partition::new(radii, angles).unwrap_err();
            assert!(
                err.to_string().contains(expected),
                "{err} does not mention {expected}"
            );
        };
        let quarter = vec![0.0, PI / 2.0, PI, 1.5 * PI, TAU];
        check(vec![1.0, 2.0], quarter.clone(), "start at 0");
        check(vec![0.0, 2.0, 2.0], quarter.clone(), "strictly increasing");
        check(vec![0.0], quarter.clone(), "at least 2 radii");
        check(vec![0.0, f64::NAN], quarter.clone(), "finite");
        check(vec![0.0, 1.0], vec![0.0, 1.0, 6.0], "end at 2π");
        check(vec![0.0, 1.0], vec![0.0, TAU], "two sectors");
        // Within the tolerance the last angle is accepted and snapped to 2π.
        let p = Partition::new(vec![0.0, 1.0], vec![0.0, PI, TAU - 1e-10]).unwrap();
        assert_eq!(p.angles()[2], TAU);
        assert!(Partition::uniform(0.0, 1, 4).is_err());
        assert!(Partition::uniform(1.0, 0, 4).is_err());
        assert!(
            GeometryError::BadRadius { value: 0.0 }
                .to_diagnostic()
                .render()
                .contains("R_m")
        );
    }

    #[test]
    fn locate_follows_the_documented_boundary_rule() {
        let p = paper();
        let at = |r: f64, t: f64| [r * t.cos(), r * t.sin()];
        type Case = ([f64; 2], Option<(usize, usize)>);
        let cases: &[Case] = &[
            ([0.0, 0.0], Some((1, 1))),
            (at(2.0, 0.1), Some((1, 1))),
            (at(7.0, PI / 6.0 + 0.01), Some((2, 2))),
            // On a circle: the outer ring.
            (at(5.0, 0.1), Some((2, 1))),
            // On a ray: the anticlockwise sector.
            ([0.0, 3.0], Some((1, 4))),
            // Just below the positive x axis: the last sector.
            ([3.0, -1e-12], Some((1, 12))),
            // The outer circle belongs to the last ring; beyond it, nothing.
            ([20.0, 0.0], Some((4, 1))),
            ([20.0 + 1e-9, 0.0], None),
            ([f64::NAN, 0.0], None),
            (at(19.0, 1.5 * PI + 0.2), Some((4, 10))),
        ];
        for &(pt, want) in cases {
            let got = p.locate(pt).map(|r| (r.i, r.j));
            assert_eq!(got, want, "locate({pt:?})");
        }
    }

    #[test]
    fn a_boundary_point_lies_in_every_region_that_contains_it() {
        let p = paper();
        let at = |r: f64, t: f64| [r * t.cos(), r * t.sin()];
        let regions = |v: &[(usize, usize)]| -> Vec<Region> {
            v.iter().map(|&(i, j)| Region { i, j }).collect()
        };
        let ring1: Vec<(usize, usize)> = (1..=12).map(|j| (1, j)).collect();
        type Case = ([f64; 2], Vec<(usize, usize)>);
        let cases: Vec<Case> = vec![
            (at(7.0, PI / 6.0 + 0.01), vec![(2, 2)]),
            // On a circle, on a ray, at a vertex.
            (at(5.0, 0.1), vec![(1, 1), (2, 1)]),
            (at(7.5, PI / 6.0), vec![(2, 1), (2, 2)]),
            (at(10.0, PI / 6.0), vec![(2, 1), (2, 2), (3, 1), (3, 2)]),
            // The ray θ = 0 = 2π, from both sides and rounded off it.
            ([7.0, 0.0], vec![(2, 1), (2, 12)]),
            ([3.0, -1e-12], vec![(1, 1), (1, 12)]),
            ([3.0, 1e-12], vec![(1, 1), (1, 12)]),
            // The origin touches all of ring 1; the outer circle belongs to ring 4.
            ([0.0, 0.0], ring1.clone()),
            ([-0.0, 0.0], ring1),
            ([20.0, 0.0], vec![(4, 1), (4, 12)]),
            (at(20.0, 1.0), vec![(4, 2)]),
            ([20.1, 0.0], vec![]),
            ([f64::NAN, 0.0], vec![]),
        ];
        for (pt, want) in cases {
            let got = p.regions_containing(pt);
            assert_eq!(got, regions(&want), "{pt:?}");
            // locate picks one of them.
            if let Some(r) = p.locate(pt) {
                assert!(got.contains(&r), "{pt:?}: {r}");
            }
        }
    }

    #[test]
    fn region_geometry_follows_the_notes() {
        let p = paper();
        let g = p.region(2, 3);
        assert_eq!((g.r_lo, g.r_hi), (5.0, 10.0));
        assert!((g.theta_lo - PI / 3.0).abs() < 1e-15);
        assert!((g.theta_hi - PI / 2.0).abs() < 1e-15);
        let close =
            |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12;
        assert!(close(g.vertices[1], [10.0 * 0.5, 10.0 * 3f64.sqrt() / 2.0]));
        assert!(close(g.vertices[2], [0.0, 5.0]));
        assert!(close(g.vertices[3], [0.0, 10.0]));
        // Outer normal of E_theta^+ (ray at π/2) points to −x.
        let n = Edge::ThetaPlus.normal_at(0.0, g.theta_lo, g.theta_hi);
        assert!(close(n, [-1.0, 0.0]));
        let n = Edge::RMinus.normal_at(PI / 2.0, g.theta_lo, g.theta_hi);
        assert!(close(n, [0.0, -1.0]));
        let g1 = p.region(1, 5);
        assert!(g1.edges[1].degenerate && !g.edges[1].degenerate);
        assert_eq!(g1.vertices[0], [0.0, 0.0]);
        assert_eq!(g1.vertices[2], [0.0, 0.0]);
        assert_ne!(g1.polar_vertices[0][1], g1.polar_vertices[2][1]);
    }

    #[test]
    fn interpolation_is_multi_affine_in_polar_coordinates() {
        let p = paper();
        let g = p.region(3, 12);
        let u = [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]];
        // At the vertices the field takes the vertex values.
        for k in 0..4 {
            let v = g.interpolate(&u, g.vertices[k]);
            assert!((v[0] - u[k][0]).abs() < 1e-12 && (v[1] - u[k][1]).abs() < 1e-12);
        }
        // At the polar midpoint it is the mean; the last sector's upper ray
        // (θ = 2π) is not wrapped to 0.
        let mid = g.theta_lo + g.width() / 2.0;
        let v = g.interpolate(&u, [12.5 * mid.cos(), 12.5 * mid.sin()]);
        assert!(v[0].abs() < 1e-12 && v[1].abs() < 1e-12);
        let (_, lt) = g.lambdas([11.0, -1e-9]);
        assert!((lt - 1.0).abs() < 1e-6);
        let c = g.clearances([11.0, -0.5]);
        assert!(c.iter().all(|&x| x > 0.0), "{c:?}");
    }

    #[test]
    fn lambdas_are_clamped_and_the_origin_follows_the_convention() {
        let p = paper();
        let c0 = |g: &RegionGeom| -> [[f64; 2]; 4] {
            let ControllerDesign::Explicit(f) = ControllerDesign::paper_c0(1.0) else {
                unreachable!("paper_c0 gives explicit values")
            };
            f(&RegionVars::of(g))
        };
        // (sector, λ_θ at the origin): u(v0) below π, u(v2) from π on.
        let cases = [(1, 0.0), (3, 0.0), (6, 0.0), (7, 1.0), (9, 1.0), (12, 1.0)];
        for (j, want) in cases {
            let g = p.region(1, j);
            let u = c0(&g);
            // The origin with every sign of zero gives the same λ and field.
            for origin in [[0.0, 0.0], [-0.0, 0.0], [0.0, -0.0], [-0.0, -0.0]] {
                assert_eq!(g.lambdas(origin), (0.0, want), "R[1,{j}] at {origin:?}");
                let v = g.interpolate(&u, origin);
                let expect = if want == 0.0 { u[0] } else { u[2] };
                assert_eq!(v, expect, "R[1,{j}]");
                assert!((norm(v) - 1.0).abs() < 1e-12, "R[1,{j}]: |u| = {}", norm(v));
            }
        }
        // Points outside a region get the field of the nearest region point.
        let g = p.region(2, 2);
        let (a, b) = (g.theta_lo, g.theta_hi);
        let at = |r: f64, t: f64| [r * t.cos(), r * t.sin()];
        let outside = [
            (at(11.0, (a + b) / 2.0), (1.0, 0.5)),
            (at(4.0, (a + b) / 2.0), (0.0, 0.5)),
            (at(7.5, b + 0.2), (0.5, 1.0)),
            (at(7.5, a - 0.2), (0.5, 0.0)),
            (at(30.0, a - 1.0), (1.0, 0.0)),
        ];
        for (pt, (lr, lt)) in outside {
            let (gr, gt) = g.lambdas(pt);
            assert!(
                (gr - lr).abs() < 1e-12 && (gt - lt).abs() < 1e-12,
                "{pt:?}: ({gr}, {gt})"
            );
        }
        assert_eq!(angle_0_2pi([-0.0, 0.0]), 0.0);
        assert_eq!(p.locate([-0.0, -0.0]), Some(Region { i: 1, j: 1 }));
    }

    #[test]
    fn neighbours_wrap_around_the_circle_both_ways() {
        let p = paper();
        let r = Region { i: 1, j: 12 };
        assert_eq!(p.neighbour(r, Edge::ThetaPlus), Some(Region { i: 1, j: 1 }));
        assert_eq!(
            p.neighbour(Region { i: 2, j: 1 }, Edge::ThetaMinus),
            Some(Region { i: 2, j: 12 })
        );
        assert_eq!(p.neighbour(r, Edge::RMinus), None);
        assert_eq!(p.neighbour(Region { i: 4, j: 3 }, Edge::RPlus), None);
    }

    #[test]
    fn velocity_bounds_validate_and_measure() {
        let disk = VelocityBound::Disk { radius: 1.5 };
        disk.validate().unwrap();
        assert!((disk.slack([1.0, 0.0]) - 0.5).abs() < 1e-15);
        let square = VelocityBound::Polygon {
            vertices: vec![[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]],
        };
        square.validate().unwrap();
        assert!((square.max_speed_in(PI / 4.0) - 2f64.sqrt()).abs() < 1e-12);
        assert!((square.max_speed_in(0.0) - 1.0).abs() < 1e-12);
        assert!(square.slack([0.9, 0.0]) > 0.0 && square.slack([1.1, 0.0]) < 0.0);
        let bad = [
            VelocityBound::Disk { radius: 0.0 },
            VelocityBound::Polygon {
                vertices: vec![[1.0, 0.0], [2.0, 0.0], [2.0, 1.0]],
            },
            VelocityBound::Polygon {
                vertices: vec![[1.0, 1.0], [-1.0, 1.0], [0.0, 0.0], [1.0, -1.0]],
            },
            VelocityBound::Polygon {
                vertices: vec![[1.0, 1.0]],
            },
        ];
        for b in bad {
            assert!(b.validate().is_err(), "{b:?} should be rejected");
        }
    }

    #[test]
    fn labels_have_the_project_event_names() {
        let names: Vec<_> = Label::ALL.iter().map(|l| l.event_name()).collect();
        assert_eq!(
            names,
            ["C0", "Cr_plus", "Cr_minus", "Ctheta_plus", "Ctheta_minus"]
        );
        assert_eq!(
            Label::from_event_name("Ctheta_minus"),
            Some(Label::ThetaMinus)
        );
        let p = paper();
        assert!(!Label::RMinus.defined_in(&p, Region { i: 1, j: 1 }));
        assert!(!Label::RPlus.defined_in(&p, Region { i: 4, j: 1 }));
        assert!(Label::RPlus.defined_in(&p, Region { i: 3, j: 1 }));
    }
}
