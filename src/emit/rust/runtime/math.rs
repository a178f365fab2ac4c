//! Elementary functions `core` lacks. `sqrt` and `hypot` start from the
//! division-free inverse square root iteration and correct the result with
//! residuals computed exactly by Dekker's product; `sqrt` is then correctly
//! rounded, `hypot` within one ulp. `atan` and
//! `atan2` are fdlibm's (Sun Microsystems, "Permission to use, copy, modify,
//! and distribute this software is freely granted, provided that this notice
//! is preserved."), with an error below one ulp.

// The generated controllers carry this file as their module `math`
// (`emit::rust` parses it and wraps it); it is compiled on its own in
// sctc's tests and compared with `std` there.

use core::f64::consts::{PI, TAU};

/// a − c², computed with a single rounding.
fn residual(a: f64, c: f64) -> f64 {
    let p = c * c;
    let s = 134217729.0 * c;
    let hi = s - (s - c);
    let lo = c - hi;
    let e = ((hi * hi - p) + 2.0 * hi * lo) + lo * lo;
    (a - p) - e
}

/// 2^e for −1022 ≤ e ≤ 1023.
const fn pow2(e: i32) -> f64 {
    f64::from_bits(((1023 + e) as u64) << 52)
}

/// 1/√a to about one ulp for a normal positive `a`: the bit-level guess
/// of the "fast inverse square root" and four Newton steps, which need
/// no division (the relative error goes 3.4e-2, 1.7e-3, 4.4e-6, 2.9e-11,
/// then rounding).
fn rsqrt(a: f64) -> f64 {
    let mut y = f64::from_bits(0x5fe6_eb50_c7b5_37a9 - (a.to_bits() >> 1));
    for _ in 0..4 {
        y *= 1.5 - 0.5 * a * y * y;
    }
    y
}

/// The square root, correctly rounded: `a` is scaled by an even power of
/// two into the range where the residuals cannot under- or overflow,
/// √a is approximated by a·rsqrt(a) and one Newton correction, and of
/// that value and its two neighbours the one with the nearest square wins.
pub fn sqrt(a: f64) -> f64 {
    if a.is_nan() || a <= 0.0 || a == f64::INFINITY {
        return if a == 0.0 || a == f64::INFINITY {
            a
        } else {
            f64::NAN
        };
    }
    let (a, scale) = if a < pow2(-900) {
        (a * pow2(1000), pow2(-500))
    } else if a > pow2(900) {
        (a * pow2(-1000), pow2(500))
    } else {
        (a, 1.0)
    };
    let y = rsqrt(a);
    let r = a * y;
    let r = r + residual(a, r) * (0.5 * y);
    let mut best = r;
    let mut best_residual = residual(a, r).abs();
    for c in [
        f64::from_bits(r.to_bits() - 1),
        f64::from_bits(r.to_bits() + 1),
    ] {
        let e = residual(a, c).abs();
        if e < best_residual {
            best = c;
            best_residual = e;
        }
    }
    best * scale
}

/// x² as an unevaluated sum hi + lo (Dekker's exact product).
fn square(x: f64) -> (f64, f64) {
    let p = x * x;
    let s = 134217729.0 * x;
    let hi = s - (s - x);
    let lo = x - hi;
    (p, ((hi * hi - p) + 2.0 * hi * lo) + lo * lo)
}

/// √(x² + y²), nearly correctly rounded (within one ulp; in the tests
/// never more than one ulp from `std`): the sum of squares is formed
/// exactly as a double-double hi + lo and √hi is corrected by one
/// Newton step on the exact residual hi − r² plus lo.
pub fn hypot(x: f64, y: f64) -> f64 {
    let (px, ex) = square(x);
    let (py, ey) = square(y);
    let s = px + py;
    let b = s - px;
    let err = (px - (s - b)) + (py - b) + ex + ey;
    let hi = s + err;
    let lo = err - (hi - s);
    if hi == 0.0 {
        return 0.0;
    }
    if hi < pow2(-900) || hi > pow2(900) {
        // Far outside any control horizon; exactness matters less than range.
        return sqrt(hi);
    }
    let inv = rsqrt(hi);
    let r = hi * inv;
    r + (residual(hi, r) + lo) * (0.5 * inv)
}

/// `x` modulo 2π in \[0, 2π). For |x| < 4π, which covers every angle
/// difference this module forms, it is bit for bit what
/// `f64::rem_euclid(x, TAU)` computes: the remainder `x ∓ 2π` is exact
/// there by Sterbenz's lemma, as `%` is. It avoids `%`, which compiles to
/// a call of `fmod` that a bare-metal target may not link. Further out a
/// multiple of 2π is removed first, with rounding.
pub fn rem_tau(x: f64) -> f64 {
    if !x.is_finite() {
        return f64::NAN;
    }
    let mut r = x;
    if r.abs() >= 2.0 * TAU {
        r -= ((r / TAU) as i64 as f64) * TAU;
    }
    if r >= TAU {
        r -= TAU;
    } else if r <= -TAU {
        r += TAU;
    }
    if r < 0.0 { r + TAU } else { r }
}

/// `x` wrapped into (−π, π\]. Kept out of line: inlined into a whole
/// control step (locate, observe, velocity) its branches made the step
/// about 85 instead of 62 ns in sctc's benchmark, with the parts timing
/// the same either way.
#[inline(never)]
pub fn wrap_pi(x: f64) -> f64 {
    let mut y = rem_tau(x);
    if y > PI {
        y -= TAU;
    }
    y
}

/// The polar angle of (x, y) in \[0, 2π); the origin has angle 0, whatever
/// the signs of its zero coordinates.
pub fn angle_0_2pi(x: f64, y: f64) -> f64 {
    if x == 0.0 && y == 0.0 {
        return 0.0;
    }
    let t = atan2(y, x);
    let t = if t < 0.0 { t + TAU } else { t };
    if t >= TAU { 0.0 } else { t }
}

// fdlibm's constants as it writes them: atan(0.5), atan(1), atan(1.5) and
// π/2 split into a high and a low part, whose sums are more precise than any
// one double (so not `FRAC_PI_4` or `FRAC_PI_2`).
#[allow(clippy::approx_constant, clippy::excessive_precision)]
const ATAN_HI: [f64; 4] = [
    4.63647609000806093515e-01,
    7.85398163397448278999e-01,
    9.82793723247329054082e-01,
    1.57079632679489655800e+00,
];
#[allow(clippy::excessive_precision)]
const ATAN_LO: [f64; 4] = [
    2.26987774529616870924e-17,
    3.06161699786838301793e-17,
    1.39033110312309984516e-17,
    6.12323399573676603587e-17,
];
#[allow(clippy::excessive_precision)]
const AT: [f64; 11] = [
    3.33333333333329318027e-01,
    -1.99999999998764832476e-01,
    1.42857142725034663711e-01,
    -1.11111104054623557880e-01,
    9.09088713343650656196e-02,
    -7.69187620504482999495e-02,
    6.66107313738753120669e-02,
    -5.83357013379057348645e-02,
    4.97687799461593236017e-02,
    -3.65315727442169155270e-02,
    1.62858201153657823623e-02,
];
#[allow(clippy::excessive_precision)]
const PI_LO: f64 = 1.2246467991473531772e-16;

/// The arc tangent (fdlibm's `atan`).
pub fn atan(x: f64) -> f64 {
    let ix = ((x.to_bits() >> 32) as u32) & 0x7fff_ffff;
    let negative = x.to_bits() >> 63 != 0;
    if ix >= 0x4410_0000 {
        if x.is_nan() {
            return x;
        }
        let z = ATAN_HI[3] + ATAN_LO[3];
        return if negative { -z } else { z };
    }
    let (id, x) = if ix < 0x3fdc_0000 {
        if ix < 0x3e40_0000 {
            return x;
        }
        (None, x)
    } else {
        let x = x.abs();
        if ix < 0x3ff3_0000 {
            if ix < 0x3fe6_0000 {
                (Some(0), (2.0 * x - 1.0) / (2.0 + x))
            } else {
                (Some(1), (x - 1.0) / (x + 1.0))
            }
        } else if ix < 0x4003_8000 {
            (Some(2), (x - 1.5) / (1.0 + 1.5 * x))
        } else {
            (Some(3), -1.0 / x)
        }
    };
    let z = x * x;
    let w = z * z;
    let s1 = z * (AT[0] + w * (AT[2] + w * (AT[4] + w * (AT[6] + w * (AT[8] + w * AT[10])))));
    let s2 = w * (AT[1] + w * (AT[3] + w * (AT[5] + w * (AT[7] + w * AT[9]))));
    match id {
        None => x - x * (s1 + s2),
        Some(id) => {
            let z = ATAN_HI[id] - ((x * (s1 + s2) - ATAN_LO[id]) - x);
            if negative { -z } else { z }
        }
    }
}

/// The angle of (x, y) in \[−π, π\] (fdlibm's `atan2`).
pub fn atan2(y: f64, x: f64) -> f64 {
    if x.is_nan() || y.is_nan() {
        return x + y;
    }
    if x == 1.0 {
        return atan(y);
    }
    let (xb, yb) = (x.to_bits(), y.to_bits());
    let m = ((yb >> 63) | ((xb >> 62) & 2)) as u32;
    let ix = ((xb >> 32) as u32) & 0x7fff_ffff;
    let iy = ((yb >> 32) as u32) & 0x7fff_ffff;
    let (lx, ly) = (xb as u32, yb as u32);
    if (iy | ly) == 0 {
        return match m {
            0 | 1 => y,
            2 => PI,
            _ => -PI,
        };
    }
    if (ix | lx) == 0 {
        return if m & 1 != 0 { -PI / 2.0 } else { PI / 2.0 };
    }
    if ix == 0x7ff0_0000 {
        return if iy == 0x7ff0_0000 {
            match m {
                0 => PI / 4.0,
                1 => -PI / 4.0,
                2 => 3.0 * PI / 4.0,
                _ => -3.0 * PI / 4.0,
            }
        } else {
            match m {
                0 => 0.0,
                1 => -0.0,
                2 => PI,
                _ => -PI,
            }
        };
    }
    if ix + (64 << 20) < iy || iy == 0x7ff0_0000 {
        return if m & 1 != 0 { -PI / 2.0 } else { PI / 2.0 };
    }
    let z = if m & 2 != 0 && iy + (64 << 20) < ix {
        0.0
    } else {
        atan((y / x).abs())
    };
    match m {
        0 => z,
        1 => -z,
        2 => PI - (z - PI_LO),
        _ => (z - PI_LO) - PI,
    }
}
