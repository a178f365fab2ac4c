// The generated controllers' Detector, included into every `controller.rs`
// and team controller by `emit::rust` (its items are parsed and appended
// after the tables it refers to, which the generated file defines). It is
// real Rust: the tests compile it inside generated files with rustc and
// clippy at `-D warnings`.

/// The Detector: the region that contains (x, y), or `None` outside the
/// control horizon (or for a non-finite point). Rings and sectors are
/// half-open, \[r_i, r_{i+1}) and \[θ_j, θ_{j+1}), except that the outer circle
/// belongs to the last ring; the origin is in R\[1,1\]. The same rule as sctc's
/// `Partition::locate`.
pub fn locate(x: f64, y: f64) -> Option<Region> {
    if !(x.is_finite() && y.is_finite()) {
        return None;
    }
    let r = math::hypot(x, y);
    if r > RADII[RINGS] {
        return None;
    }
    let theta = math::angle_0_2pi(x, y);
    let i = RADII[1..RINGS].partition_point(|&ri| ri <= r) + 1;
    let j = ANGLES[1..SECTORS].partition_point(|&tj| tj <= theta) + 1;
    Some(Region { i: i as _, j: j as _ })
}
