//! Formations of several followers (issue 11): the conflict geometry against
//! dense sampling and the issue's numbers on the V example, the discrete
//! model (safe placements, refused starts), both supervisors and their
//! checks, and the run where a transit must occupy both regions.

use sctc::formation::*;
use sctc::hybrid::*;

/// The issue's V: A (−15, 10), B (−15, −10), C (−30, 0), each the paper's
/// design (R_m = 20, 4 × 12, |u| < 1.5), d_min = 1.
pub fn v_formation() -> (Formation, Vec<CertificateTable>) {
    let d = HybridDesign::paper();
    let c = certify(&d);
    let f = |name: &str, x: f64, y: f64| Follower {
        name: name.into(),
        offset: [x, y],
        design: d.clone(),
    };
    let formation = Formation {
        followers: vec![
            f("A", -15.0, 10.0),
            f("B", -15.0, -10.0),
            f("C", -30.0, 0.0),
        ],
        d_min: 1.0,
        moves: Moves::OneAtATime,
        occupancy: Occupancy::SourceAndTarget,
    };
    (formation, vec![c.clone(), c.clone(), c])
}

/// Dense samples of a closed footprint: a grid in (r, θ) with `n` steps each
/// way, boundaries included.
fn samples(f: &Footprint, n: usize) -> Vec<[f64; 2]> {
    let mut out = Vec::with_capacity((n + 1) * (n + 1));
    for a in 0..=n {
        let r = f.r_lo + (f.r_hi - f.r_lo) * a as f64 / n as f64;
        for b in 0..=n {
            let t = f.a + (f.b - f.a) * b as f64 / n as f64;
            out.push([f.centre[0] + r * t.cos(), f.centre[1] + r * t.sin()]);
        }
    }
    out
}

/// The largest distance from any point of the footprint to its nearest
/// sample: half the diagonal of a grid cell, bounded by the radial step and
/// the arc step on the outer circle.
fn sample_gap(f: &Footprint, n: usize) -> f64 {
    let dr = (f.r_hi - f.r_lo) / n as f64;
    let ds = f.r_hi * (f.b - f.a) / n as f64;
    0.5 * dr.hypot(ds)
}

#[test]
fn exact_distances_agree_with_dense_sampling_on_the_v_example() {
    let (formation, _) = v_formation();
    let p = &formation.followers[0].design.partition;
    let n = 12;
    let fs = &formation.followers;
    for k in 0..fs.len() {
        for l in k + 1..fs.len() {
            let a: Vec<(Region, Footprint, Vec<[f64; 2]>)> = p
                .regions()
                .map(|r| {
                    let f = Footprint::of(p, r, fs[k].offset);
                    (r, f, samples(&f, n))
                })
                .collect();
            let b: Vec<(Region, Footprint, Vec<[f64; 2]>)> = p
                .regions()
                .map(|r| {
                    let f = Footprint::of(p, r, fs[l].offset);
                    (r, f, samples(&f, n))
                })
                .collect();
            for (ra, fa, sa) in &a {
                for (rb, fb, sb) in &b {
                    let exact = fa.distance(fb);
                    let mut sampled = f64::INFINITY;
                    for x in sa {
                        for y in sb {
                            sampled = sampled.min((x[0] - y[0]).hypot(x[1] - y[1]));
                        }
                    }
                    // Sampled points are in the footprints, so the exact
                    // distance is never above the sampled one; and every
                    // point is within the gap of a sample, so the sampled
                    // distance exceeds the exact one by at most both gaps.
                    let gap = sample_gap(fa, n) + sample_gap(fb, n);
                    assert!(
                        exact <= sampled + 1e-9,
                        "{} {ra} vs {} {rb}: exact {exact} > sampled {sampled}",
                        fs[k].name,
                        fs[l].name
                    );
                    assert!(
                        sampled - exact <= gap + 1e-9,
                        "{} {ra} vs {} {rb}: exact {exact} much below sampled {sampled}",
                        fs[k].name,
                        fs[l].name
                    );
                }
            }
        }
    }
}

#[test]
fn point_distances_agree_with_dense_sampling() {
    let (formation, _) = v_formation();
    let p = &formation.followers[0].design.partition;
    for f in &formation.followers {
        for r in p.regions() {
            let fp = Footprint::of(p, r, f.offset);
            let exact = fp.distance_to_point([0.0, 0.0]);
            let sampled = samples(&fp, 200)
                .iter()
                .map(|x| x[0].hypot(x[1]))
                .fold(f64::INFINITY, f64::min);
            assert!(exact <= sampled + 1e-9, "{} {r}", f.name);
            assert!(
                sampled - exact <= sample_gap(&fp, 200) + 1e-9,
                "{} {r}",
                f.name
            );
        }
    }
}

#[test]
fn v_example_has_the_issues_conflicts_and_leader_regions() {
    let (formation, certs) = v_formation();
    let model = FormationModel::new(formation, &certs).unwrap();
    let counts: Vec<(usize, usize, usize)> = model
        .conflicts
        .iter()
        .map(|c| (c.first, c.second, c.pairs.len()))
        .collect();
    assert_eq!(counts, vec![(0, 1, 142), (0, 2, 139), (1, 2, 139)]);
    assert_eq!(model.leader_regions[0], vec![Region { i: 4, j: 11 }]);
    assert_eq!(model.leader_regions[1], vec![Region { i: 4, j: 2 }]);
    assert!(model.leader_regions[2].is_empty());
    let (safe, total) = model.count_safe_placements();
    assert_eq!((safe, total), (88_116, 110_592));
}
