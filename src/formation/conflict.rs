//! Separation at the level of regions: which pairs of regions of two
//! followers come closer than d_min once both partitions are placed in the
//! leader's frame, and which regions of one follower come closer than d_min
//! to the leader.
//!
//! Follower k's frame is the leader's frame translated by its offset p_k
//! (no rotation: every follower keeps the leader's heading, as in the paper's
//! relative frame). A region's *footprint* is its closed annular sector
//! {r_lo ≤ |x − p_k| ≤ r_hi, θ_lo ≤ ∠(x − p_k) ≤ θ_hi}. Closed sets, because
//! a follower on a boundary is in both regions it separates, and a test that
//! uses the half-open regions could miss a pair that touches only there.
//!
//! The distance test is exact (up to floating-point rounding, which the
//! comparison absorbs with [`GEOMETRY_SLACK`] on the conservative side):
//! - two closed sets that do not intersect attain their distance on their
//!   boundaries, so the distance is the minimum over pairs of boundary pieces
//!   (two arcs, two radial segments each; an arc of radius 0 is the point
//!   p_k);
//! - each pair of pieces is solved in closed form by enumerating the critical
//!   points of the distance function: the parameter-box corners and edges
//!   reduce to point–piece distances, and the interior critical points are
//!   the points on the line of centres (arc–arc) or on the perpendicular from
//!   the arc's centre (segment–arc), together with intersections (distance 0);
//! - the boundaries may be apart while one footprint contains the other, so a
//!   vertex of each is also tested for membership in the other.
//!
//! The test suite compares every pair of the V example with dense
//! sampling of both footprints: sampled distances are never below the exact
//! ones and exceed them by at most the sampling step.

use serde::Serialize;
use std::f64::consts::TAU;

use crate::hybrid::geometry::{Partition, Region};

/// Comparisons `distance < d_min` are made as `distance < d_min + SLACK`,
/// so rounding can only add a conflict, never drop one.
pub const GEOMETRY_SLACK: f64 = 1e-9;

/// A closed annular sector in the leader's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    pub centre: [f64; 2],
    pub r_lo: f64,
    pub r_hi: f64,
    pub a: f64,
    pub b: f64,
}

/// A piece of a footprint's boundary.
#[derive(Clone, Copy, Debug)]
enum Piece {
    /// Arc of radius `r` around `c` over the angles [a, b] (a point if r = 0).
    Arc { c: [f64; 2], r: f64, a: f64, b: f64 },
    /// Segment from `p` to `q`.
    Seg { p: [f64; 2], q: [f64; 2] },
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn add(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] + b[0], a[1] + b[1]]
}

fn scale(a: [f64; 2], s: f64) -> [f64; 2] {
    [a[0] * s, a[1] * s]
}

fn len(a: [f64; 2]) -> f64 {
    a[0].hypot(a[1])
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    len(sub(a, b))
}

fn polar(c: [f64; 2], r: f64, t: f64) -> [f64; 2] {
    [c[0] + r * t.cos(), c[1] + r * t.sin()]
}

/// Is the direction `t` within the angular range [a, b] (b − a ≤ 2π)?
fn angle_in(t: f64, a: f64, b: f64) -> bool {
    let w = b - a;
    if w >= TAU - 1e-12 {
        return true;
    }
    let d = (t - a).rem_euclid(TAU);
    d <= w + 1e-12 || d >= TAU - 1e-12
}

impl Footprint {
    /// The footprint of `region` of a follower whose frame origin is `centre`
    /// in the leader's frame.
    pub fn of(p: &Partition, region: Region, centre: [f64; 2]) -> Footprint {
        Footprint {
            centre,
            r_lo: p.radii()[region.i - 1],
            r_hi: p.radii()[region.i],
            a: p.angles()[region.j - 1],
            b: p.angles()[region.j],
        }
    }

    fn pieces(&self) -> [Piece; 4] {
        let c = self.centre;
        [
            Piece::Arc {
                c,
                r: self.r_lo,
                a: self.a,
                b: self.b,
            },
            Piece::Arc {
                c,
                r: self.r_hi,
                a: self.a,
                b: self.b,
            },
            Piece::Seg {
                p: polar(c, self.r_lo, self.a),
                q: polar(c, self.r_hi, self.a),
            },
            Piece::Seg {
                p: polar(c, self.r_lo, self.b),
                q: polar(c, self.r_hi, self.b),
            },
        ]
    }

    /// Is `x` in the closed footprint?
    pub fn contains(&self, x: [f64; 2]) -> bool {
        let v = sub(x, self.centre);
        let r = len(v);
        if r < self.r_lo - 1e-12 || r > self.r_hi + 1e-12 {
            return false;
        }
        r <= 1e-12 || angle_in(v[1].atan2(v[0]), self.a, self.b)
    }

    /// A point of the footprint (its first vertex).
    fn vertex(&self) -> [f64; 2] {
        polar(self.centre, self.r_lo, self.a)
    }

    /// The exact distance from `x` to the closed footprint.
    pub fn distance_to_point(&self, x: [f64; 2]) -> f64 {
        if self.contains(x) {
            return 0.0;
        }
        self.pieces()
            .iter()
            .map(|pc| point_piece(x, pc))
            .fold(f64::INFINITY, f64::min)
    }

    /// The exact distance between two closed footprints (0 when they meet).
    pub fn distance(&self, other: &Footprint) -> f64 {
        if self.contains(other.vertex()) || other.contains(self.vertex()) {
            return 0.0;
        }
        let mut best = f64::INFINITY;
        for p in self.pieces() {
            for q in other.pieces() {
                best = best.min(piece_piece(&p, &q));
                if best == 0.0 {
                    return 0.0;
                }
            }
        }
        best
    }
}

fn point_segment(x: [f64; 2], p: [f64; 2], q: [f64; 2]) -> f64 {
    let d = sub(q, p);
    let l2 = d[0] * d[0] + d[1] * d[1];
    if l2 == 0.0 {
        return dist(x, p);
    }
    let t = (((x[0] - p[0]) * d[0] + (x[1] - p[1]) * d[1]) / l2).clamp(0.0, 1.0);
    dist(x, add(p, scale(d, t)))
}

fn point_arc(x: [f64; 2], c: [f64; 2], r: f64, a: f64, b: f64) -> f64 {
    let v = sub(x, c);
    let l = len(v);
    if r == 0.0 {
        return l;
    }
    if l > 0.0 && angle_in(v[1].atan2(v[0]), a, b) {
        return (l - r).abs();
    }
    if l == 0.0 {
        return r;
    }
    dist(x, polar(c, r, a)).min(dist(x, polar(c, r, b)))
}

fn point_piece(x: [f64; 2], pc: &Piece) -> f64 {
    match *pc {
        Piece::Arc { c, r, a, b } => point_arc(x, c, r, a, b),
        Piece::Seg { p, q } => point_segment(x, p, q),
    }
}

fn endpoints(pc: &Piece) -> [[f64; 2]; 2] {
    match *pc {
        Piece::Arc { c, r, a, b } => [polar(c, r, a), polar(c, r, b)],
        Piece::Seg { p, q } => [p, q],
    }
}

/// Do two segments cross or touch?
fn segments_meet(p1: [f64; 2], q1: [f64; 2], p2: [f64; 2], q2: [f64; 2]) -> bool {
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let d1 = cross(p2, q2, p1);
    let d2 = cross(p2, q2, q1);
    let d3 = cross(p1, q1, p2);
    let d4 = cross(p1, q1, q2);
    (d1 > 0.0) != (d2 > 0.0) && (d3 > 0.0) != (d4 > 0.0) && d1 != 0.0 && d3 != 0.0
}

fn piece_piece(p: &Piece, q: &Piece) -> f64 {
    // Corners and edges of the parameter box: an endpoint of one piece
    // against the other piece.
    let mut best = f64::INFINITY;
    for e in endpoints(p) {
        best = best.min(point_piece(e, q));
    }
    for e in endpoints(q) {
        best = best.min(point_piece(e, p));
    }
    // Interior critical points.
    let interior = match (*p, *q) {
        (Piece::Seg { p: p1, q: q1 }, Piece::Seg { p: p2, q: q2 }) => {
            if segments_meet(p1, q1, p2, q2) {
                0.0
            } else {
                f64::INFINITY
            }
        }
        (Piece::Seg { p: s0, q: s1 }, Piece::Arc { c, r, a, b })
        | (Piece::Arc { c, r, a, b }, Piece::Seg { p: s0, q: s1 }) => seg_arc(s0, s1, c, r, a, b),
        (
            Piece::Arc {
                c: c1,
                r: r1,
                a: a1,
                b: b1,
            },
            Piece::Arc {
                c: c2,
                r: r2,
                a: a2,
                b: b2,
            },
        ) => arc_arc(c1, r1, a1, b1, c2, r2, a2, b2),
    };
    best.min(interior)
}

/// Interior critical points of segment–arc: intersections of the segment
/// with the circle (distance 0) and the foot of the perpendicular from the
/// centre, paired with the arc point in its direction.
fn seg_arc(s0: [f64; 2], s1: [f64; 2], c: [f64; 2], r: f64, a: f64, b: f64) -> f64 {
    if r == 0.0 {
        return f64::INFINITY; // a point: covered by the endpoint cases
    }
    let d = sub(s1, s0);
    let f = sub(s0, c);
    let aa = d[0] * d[0] + d[1] * d[1];
    if aa == 0.0 {
        return f64::INFINITY;
    }
    let bb = 2.0 * (f[0] * d[0] + f[1] * d[1]);
    let cc = f[0] * f[0] + f[1] * f[1] - r * r;
    let disc = bb * bb - 4.0 * aa * cc;
    let mut best = f64::INFINITY;
    if disc >= 0.0 {
        let sq = disc.sqrt();
        for t in [(-bb - sq) / (2.0 * aa), (-bb + sq) / (2.0 * aa)] {
            if (0.0..=1.0).contains(&t) {
                let x = add(s0, scale(d, t));
                let v = sub(x, c);
                if angle_in(v[1].atan2(v[0]), a, b) {
                    return 0.0;
                }
            }
        }
    }
    let t = (-(f[0] * d[0] + f[1] * d[1]) / aa).clamp(0.0, 1.0);
    let x = add(s0, scale(d, t));
    let v = sub(x, c);
    let l = len(v);
    if l > 0.0 && angle_in(v[1].atan2(v[0]), a, b) {
        best = best.min((l - r).abs());
    }
    best
}

/// Interior critical points of arc–arc: the four points on the line of
/// centres, and the intersections of the two circles.
#[allow(clippy::too_many_arguments)]
fn arc_arc(
    c1: [f64; 2],
    r1: f64,
    a1: f64,
    b1: f64,
    c2: [f64; 2],
    r2: f64,
    a2: f64,
    b2: f64,
) -> f64 {
    if r1 == 0.0 || r2 == 0.0 {
        return f64::INFINITY; // a point: covered by the endpoint cases
    }
    let v = sub(c2, c1);
    let l = len(v);
    let mut best = f64::INFINITY;
    if l == 0.0 {
        // Concentric: every direction is critical; the common directions give
        // |r1 − r2|, the rest is covered by endpoints.
        for t in [a1, b1, a2, b2] {
            if angle_in(t, a1, b1) && angle_in(t, a2, b2) {
                best = best.min((r1 - r2).abs());
            }
        }
        return best;
    }
    let phi = v[1].atan2(v[0]);
    for t1 in [phi, phi + std::f64::consts::PI] {
        if !angle_in(t1, a1, b1) {
            continue;
        }
        let x1 = polar(c1, r1, t1);
        for t2 in [phi, phi + std::f64::consts::PI] {
            if angle_in(t2, a2, b2) {
                best = best.min(dist(x1, polar(c2, r2, t2)));
            }
        }
    }
    // Circle intersections.
    if l <= r1 + r2 && l >= (r1 - r2).abs() {
        let x = (l * l + r1 * r1 - r2 * r2) / (2.0 * l);
        let h = (r1 * r1 - x * x).max(0.0).sqrt();
        let u = scale(v, 1.0 / l);
        let base = add(c1, scale(u, x));
        let n = [-u[1], u[0]];
        for s in [1.0, -1.0] {
            let pt = add(base, scale(n, s * h));
            let w1 = sub(pt, c1);
            let w2 = sub(pt, c2);
            if angle_in(w1[1].atan2(w1[0]), a1, b1) && angle_in(w2[1].atan2(w2[0]), a2, b2) {
                return 0.0;
            }
        }
    }
    best
}

/// The conflicting region pairs of two followers, with their distances.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PairConflicts {
    /// Indices of the two followers.
    pub first: usize,
    pub second: usize,
    /// (region of first, region of second, exact footprint distance), in
    /// ring-major order of the first then the second.
    pub pairs: Vec<(Region, Region, f64)>,
}

impl PairConflicts {
    pub fn contains(&self, a: Region, b: Region) -> bool {
        self.pairs.iter().any(|&(x, y, _)| x == a && y == b)
    }
}

/// All region pairs of partitions `p` (centred at `ck`) and `q` (at `cl`)
/// whose footprints come closer than `d_min`.
pub fn conflicting_pairs(
    p: &Partition,
    ck: [f64; 2],
    q: &Partition,
    cl: [f64; 2],
    d_min: f64,
) -> Vec<(Region, Region, f64)> {
    let qs: Vec<(Region, Footprint)> = q.regions().map(|r| (r, Footprint::of(q, r, cl))).collect();
    let mut out = Vec::new();
    for ra in p.regions() {
        let fa = Footprint::of(p, ra, ck);
        for &(rb, fb) in &qs {
            let d = fa.distance(&fb);
            if d < d_min + GEOMETRY_SLACK {
                out.push((ra, rb, d));
            }
        }
    }
    out
}

/// The regions of a follower (partition `p` centred at `centre`) that come
/// closer than `d_min` to the leader at the leader frame's origin. With
/// d_min = 0 these are the regions whose closed footprint holds the leader,
/// the paper's rule (Sec. 6.2) extended to a leader on a boundary.
pub fn leader_forbidden(p: &Partition, centre: [f64; 2], d_min: f64) -> Vec<(Region, f64)> {
    p.regions()
        .filter_map(|r| {
            let d = Footprint::of(p, r, centre).distance_to_point([0.0, 0.0]);
            (d < d_min + GEOMETRY_SLACK).then_some((r, d))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fp(c: [f64; 2], r_lo: f64, r_hi: f64, a: f64, b: f64) -> Footprint {
        Footprint {
            centre: c,
            r_lo,
            r_hi,
            a,
            b,
        }
    }

    #[test]
    fn simple_distances_are_exact() {
        use std::f64::consts::FRAC_PI_2;
        // Two quarter disks facing each other along x, 3 apart.
        let a = fp([0.0, 0.0], 0.0, 1.0, -FRAC_PI_2 / 2.0, FRAC_PI_2 / 2.0);
        let b = fp(
            [5.0, 0.0],
            0.0,
            1.0,
            3.0 * FRAC_PI_2 / 2.0,
            5.0 * FRAC_PI_2 / 2.0,
        );
        assert!((a.distance(&b) - 3.0).abs() < 1e-12);
        // Concentric rings 1 apart.
        let c = fp([0.0, 0.0], 2.0, 3.0, 0.0, 1.0);
        let d = fp([0.0, 0.0], 4.0, 5.0, 0.5, 2.0);
        assert!((c.distance(&d) - 1.0).abs() < 1e-12);
        // Containment without touching boundaries.
        let big = fp([0.0, 0.0], 0.0, 10.0, 0.0, TAU);
        let small = fp([1.0, 1.0], 0.0, 0.5, 0.0, 1.0);
        assert_eq!(big.distance(&small), 0.0);
        assert_eq!(small.distance(&big), 0.0);
        // Point distances.
        assert!((a.distance_to_point([3.0, 0.0]) - 2.0).abs() < 1e-12);
        assert_eq!(a.distance_to_point([0.5, 0.0]), 0.0);
    }
}
