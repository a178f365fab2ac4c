// The generated controllers' Actuator, included into every `controller.rs`
// and team controller by `emit::rust` (its items are parsed and appended
// after the tables it refers to, which the generated file defines). It is
// real Rust: the tests compile it inside generated files with rustc and
// clippy at `-D warnings`.

/// The certified vertex velocities of `label` in `region`, or `None` when
/// sctc certified no such controller there.
pub fn vertex_velocities(region: Region, label: Label) -> Option<&'static [[f64; 2]; 4]> {
    if !region.is_valid() {
        return None;
    }
    let k = CONTROLLER_INDEX[region.index()][label.index()];
    if k == NO_CONTROLLER {
        None
    } else {
        Some(&VERTEX_VELOCITIES[k as usize])
    }
}

/// The Actuator: the velocity (m/s) that controller `label` commands at
/// (x, y) in `region`, the multi-affine interpolation in (r, θ)
/// (1−λ_θ)(1−λ_r)u(v0) + (1−λ_θ)λ_r u(v1) + λ_θ(1−λ_r)u(v2) + λ_θλ_r u(v3) with
/// λ_r = (r − r_i)/(r_{i+1} − r_i), λ_θ = (θ − θ_j)/(θ_{j+1} − θ_j), θ measured
/// continuously across the sector, both clamped to \[0, 1\] (a point slightly
/// outside the region gets the field of the nearest region point). At the
/// origin λ_θ is 0 in sectors whose middle lies below π and 1 in the others,
/// sctc's convention (`RegionGeom::lambdas`). `None` when no such controller
/// is certified.
pub fn velocity(region: Region, label: Label, x: f64, y: f64) -> Option<[f64; 2]> {
    let u = vertex_velocities(region, label)?;
    let (i, j) = (region.i as usize, region.j as usize);
    let (r_lo, r_hi) = (RADII[i - 1], RADII[i]);
    let (theta_lo, theta_hi) = (ANGLES[j - 1], ANGLES[j]);
    let width = theta_hi - theta_lo;
    let mid = theta_lo + width / 2.0;
    let lr = ((math::hypot(x, y) - r_lo) / (r_hi - r_lo)).clamp(0.0, 1.0);
    let lt = if x == 0.0 && y == 0.0 {
        if mid < core::f64::consts::PI { 0.0 } else { 1.0 }
    } else {
        let theta = mid + math::wrap_pi(math::atan2(y, x) - mid);
        ((theta - theta_lo) / width).clamp(0.0, 1.0)
    };
    let w = [(1.0 - lt) * (1.0 - lr), (1.0 - lt) * lr, lt * (1.0 - lr), lt * lr];
    let mut out = [0.0; 2];
    for (wk, uk) in w.iter().zip(u) {
        out[0] += wk * uk[0];
        out[1] += wk * uk[1];
    }
    Some(out)
}
