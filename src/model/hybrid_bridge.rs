//! The one place where the model talks to the hybrid layer: the design data
//! the language collects (partition, velocity bound, vertex controllers) and
//! the calls that turn it into certified controllers, the derived plant, the
//! refined plant and leader verdicts.
//!
//! The model validates everything it can point at in the source (ordering of
//! radii, counts of vertex values, names in expressions) before it gets
//! here, so errors from this layer are about the geometry itself.

use super::expr::RealExpr;
use crate::des::{Automaton, AutomatonBuilder};
use crate::diagnostics::{Diagnostic, Span};
use std::collections::BTreeMap;
use std::sync::Arc;

/// The velocity bound U.
#[derive(Clone, Debug, PartialEq)]
pub enum BoundSpec {
    Disk { radius: f64 },
    Polygon { vertices: Vec<[f64; 2]> },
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

    /// The region (ring, sector) holding point `p`, if it is inside the horizon.
    pub fn locate(&self, p: [f64; 2]) -> Option<(usize, usize)> {
        let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
        let r_max = *self.radii.last()?;
        if r >= r_max {
            return None;
        }
        let t = p[1].atan2(p[0]).rem_euclid(std::f64::consts::TAU);
        let i = self.radii.iter().rposition(|&x| x <= r)? + 1;
        let j = self
            .angles
            .iter()
            .rposition(|&x| x <= t)?
            .min(self.sectors() - 1)
            + 1;
        Some((i.min(self.rings()), j))
    }
}

/// Collects the design statements as they are elaborated.
#[derive(Clone, Debug, Default)]
pub struct DesignBuilder {
    pub partition: Option<(String, Vec<f64>, Vec<f64>, Span)>,
    pub bound: Option<(BoundSpec, Span)>,
    pub controllers: BTreeMap<String, (ControllerSpec, Span)>,
}

impl DesignBuilder {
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

    pub fn finish(self) -> Option<DesignSpec> {
        self.spec()
    }
}

/// The plant derived from the design (with the leader's obstacle event `Ob`
/// when `leader` is given).
pub fn derive_plant(
    _design: &DesignSpec,
    _leader: Option<(usize, usize)>,
) -> Result<Automaton, Diagnostic> {
    Err(Diagnostic::error(
        "deriving a plant needs the hybrid layer, which this build of sctc does not include yet",
    ))
}

/// Whether the supervisor keeps the follower out of the leader's region
/// (one region, or every region when `leader` is `None`).
pub fn collision_free(
    _design: &DesignSpec,
    _supervisor: &Automaton,
    _leader: Option<(usize, usize)>,
) -> Result<(bool, Option<String>, String), Diagnostic> {
    Err(Diagnostic::error(
        "checking collision freedom needs the hybrid layer, which this build of sctc does not include yet",
    ))
}

/// The quotient of `g` by the given classes of states (Sec. 5.3): each class
/// becomes one state named after the class; states in no class stay as
/// they are. A class is initial (marked) when one of its members is.
pub fn quotient(g: &Automaton, classes: &[(String, Vec<String>)]) -> Result<Automaton, Diagnostic> {
    let n = g.num_states();
    let mut class_of: Vec<Option<usize>> = vec![None; n];
    for (k, (_, members)) in classes.iter().enumerate() {
        for m in members {
            let x = g.find_state(m).ok_or_else(|| {
                Diagnostic::error(format!("`{m}` is not a state of `{}`", g.name))
            })?;
            class_of[x as usize] = Some(k);
        }
    }
    let mut b = AutomatonBuilder::new(g.name.clone());
    for (_, e) in g.alphabet().iter() {
        b.add_event(&e.name, e.controllable);
    }
    // Number the new states in order of the old ones' first member, so the
    // result is stable.
    let ids: Vec<u32> = (0..n as u32)
        .map(|x| match class_of[x as usize] {
            Some(k) => b.state(&classes[k].0),
            None => b.state(&g.state_name(x)),
        })
        .collect();
    for (x, e, y) in g.transitions() {
        b.add_transition(ids[x as usize], e, ids[y as usize]);
    }
    for &x in g.initial() {
        b.set_initial(ids[x as usize]);
    }
    for x in g.marked_states() {
        b.set_marked(ids[x as usize]);
    }
    Ok(b.build())
}
