//! The decision-diagram layer: one OxiDD manager of BDDs with complement
//! edges, its variables, and the few operations the engine needs, each
//! counted so that a run can report what it did.
//!
//! Why OxiDD: measured on the formation instances with the same algorithm
//! (see the commit that added this module), it was as fast as
//! biodivine-lib-bdd on three and four followers and twice as fast on five,
//! where the diagrams reach 10^5–10^6 nodes: its shared unique table and
//! apply cache let one fixpoint iteration reuse the previous one's work,
//! where biodivine rebuilds every result in a fresh table.
//!
//! Variables are numbered in their order (level = variable number; the
//! engine chooses the order before it creates them, `order.rs`). Every
//! operation that can allocate returns `Result`: the manager has a fixed
//! node capacity, and running out of it is an error with a message, not an
//! abort.

use oxidd::bcdd::{BCDDFunction, BCDDManagerRef};
use oxidd::util::num::F64;
use oxidd::util::{OutOfMemory, SatCountCache};
use oxidd::{
    BooleanFunction, BooleanFunctionQuant, BooleanOperator, Function, FunctionSubst, HasLevel,
    LevelNo, Manager, ManagerRef, Node, Subst, VarNo,
};
use std::cell::Cell;

/// A Boolean function in the engine's manager.
pub type Bdd = BCDDFunction;

/// A variable renaming (or any substitution) prepared once and reused, so
/// that OxiDD's substitution cache recognises it across calls.
pub type Renaming = Subst<Bdd>;

/// Why a symbolic operation could not be finished.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum DdError {
    #[error(
        "the symbolic engine ran out of decision-diagram nodes ({capacity} nodes); raise the limit with `--max-nodes N` if the machine has the memory (about 40 bytes a node)"
    )]
    OutOfNodes { capacity: usize },
}

/// Counters of one manager's work: every call below adds one to its kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct OpCounts {
    /// Conjunctions, disjunctions, differences and negations.
    pub boolean: u64,
    /// Relational products (∧ fused with ∃), one per image or preimage of
    /// one event cluster.
    pub relational_products: u64,
    /// Variable renamings.
    pub renamings: u64,
    /// Cofactors, quantifications, model counts, cube picks.
    pub other: u64,
}

/// The manager and its variables (see the module header).
pub struct Dd {
    manager: BCDDManagerRef,
    vars: Vec<Bdd>,
    capacity: usize,
    counts: Cell<OpCounts>,
    peak_nodes: Cell<usize>,
    live_after_gc: Cell<usize>,
}

/// Default node capacity: 2^26 nodes, about 2.7 GB when full (the manager
/// reserves address space up front and touches it as nodes are made).
pub const DEFAULT_MAX_NODES: usize = 1 << 26;

impl Dd {
    /// A manager for `num_vars` variables holding at most `capacity` nodes.
    /// `cache_log2` sizes the apply cache (2^k entries, allocated up front),
    /// so small problems do not pay for a large one.
    pub fn new(num_vars: u32, capacity: usize, cache_log2: u32) -> Dd {
        // One worker thread: on the two shared cores of this project's
        // machine OxiDD's parallel apply measured slower than sequential.
        let manager = oxidd::bcdd::new_manager(capacity, 1 << cache_log2, 1);
        let vars = manager.with_manager_exclusive(|m| {
            m.add_vars(num_vars);
            (0..num_vars)
                .map(|v| Bdd::var(m, v).expect("a fresh manager holds its variables"))
                .collect()
        });
        Dd {
            manager,
            vars,
            capacity,
            counts: Cell::new(OpCounts::default()),
            peak_nodes: Cell::new(0),
            live_after_gc: Cell::new(0),
        }
    }

    pub fn num_vars(&self) -> u32 {
        self.vars.len() as u32
    }

    fn oom(&self) -> impl Fn(OutOfMemory) -> DdError + '_ {
        move |_| DdError::OutOfNodes {
            capacity: self.capacity,
        }
    }

    fn count(&self, f: impl FnOnce(&mut OpCounts)) {
        let mut c = self.counts.get();
        f(&mut c);
        self.counts.set(c);
    }

    pub fn counts(&self) -> OpCounts {
        self.counts.get()
    }

    /// Nodes in the manager now (live, and dead ones not yet collected).
    pub fn nodes_now(&self) -> usize {
        self.manager.with_manager_shared(|m| m.num_inner_nodes())
    }

    /// Samples the node count into the peak; called at the end of every
    /// fixpoint iteration (sampling, so the peak may miss a transient
    /// maximum inside one operation).
    pub fn sample(&self) {
        let n = self.nodes_now();
        if n > self.peak_nodes.get() {
            self.peak_nodes.set(n);
        }
    }

    pub fn peak_nodes(&self) -> usize {
        self.peak_nodes.get().max(self.nodes_now())
    }

    /// Collects dead nodes once the manager holds twice the live nodes of
    /// the last collection and a million more. OxiDD collects on its own
    /// only near its capacity (2^26 nodes by default), and a chained search
    /// leaves millions of dead intermediate nodes that slow every lookup of
    /// the unique table (cluster tool: 13.7 million nodes in the manager for
    /// sets of at most 40 000); the peak is sampled before collecting.
    pub fn maybe_gc(&self) {
        let now = self.nodes_now();
        if now > 2 * self.live_after_gc.get() + (1 << 20) {
            self.sample();
            self.gc();
            self.live_after_gc.set(self.nodes_now());
        }
    }

    /// Collects the nodes no function refers to.
    pub fn gc(&self) {
        self.manager.with_manager_shared(|m| m.gc());
    }

    pub fn t(&self) -> Bdd {
        self.manager.with_manager_shared(|m| Bdd::t(m))
    }

    pub fn f(&self) -> Bdd {
        self.manager.with_manager_shared(|m| Bdd::f(m))
    }

    pub fn constant(&self, b: bool) -> Bdd {
        if b { self.t() } else { self.f() }
    }

    /// The variable `v` (true where it is 1).
    pub fn var(&self, v: VarNo) -> &Bdd {
        &self.vars[v as usize]
    }

    /// The literal `v` or `¬v`.
    pub fn literal(&self, v: VarNo, value: bool) -> Result<Bdd, DdError> {
        if value {
            Ok(self.vars[v as usize].clone())
        } else {
            self.not(&self.vars[v as usize])
        }
    }

    pub fn and(&self, a: &Bdd, b: &Bdd) -> Result<Bdd, DdError> {
        self.count(|c| c.boolean += 1);
        a.and(b).map_err(self.oom())
    }

    pub fn or(&self, a: &Bdd, b: &Bdd) -> Result<Bdd, DdError> {
        self.count(|c| c.boolean += 1);
        a.or(b).map_err(self.oom())
    }

    /// a ∧ ¬b.
    pub fn and_not(&self, a: &Bdd, b: &Bdd) -> Result<Bdd, DdError> {
        self.count(|c| c.boolean += 1);
        b.imp_strict(a).map_err(self.oom())
    }

    pub fn not(&self, a: &Bdd) -> Result<Bdd, DdError> {
        self.count(|c| c.boolean += 1);
        a.not().map_err(self.oom())
    }

    /// if c then a else b.
    pub fn ite(&self, c: &Bdd, a: &Bdd, b: &Bdd) -> Result<Bdd, DdError> {
        self.count(|c| c.boolean += 1);
        c.ite(a, b).map_err(self.oom())
    }

    /// The conjunction of the variables `vars` (a cube, the form OxiDD
    /// takes a set of variables to quantify in).
    pub fn cube(&self, vars: &[VarNo]) -> Result<Bdd, DdError> {
        let mut sorted = vars.to_vec();
        sorted.sort_unstable();
        let mut c = self.t();
        // Bottom-up, so each conjunction adds one node on top.
        for &v in sorted.iter().rev() {
            c = self.and(&self.vars[v as usize], &c)?;
        }
        Ok(c)
    }

    /// ∃ cube. a ∧ b, in one pass.
    pub fn and_exists(&self, a: &Bdd, b: &Bdd, cube: &Bdd) -> Result<Bdd, DdError> {
        self.count(|c| c.relational_products += 1);
        a.apply_exists(BooleanOperator::And, b, cube)
            .map_err(self.oom())
    }

    pub fn exists(&self, a: &Bdd, cube: &Bdd) -> Result<Bdd, DdError> {
        self.count(|c| c.other += 1);
        a.exists(cube).map_err(self.oom())
    }

    /// A renaming of each `(from, to)`; it must keep the relative order of
    /// the variables it touches in `a` (the engine renames a variable to its
    /// neighbour), which is what makes it linear in the size of `a`.
    pub fn renaming(&self, pairs: &[(VarNo, VarNo)]) -> Renaming {
        Subst::new(
            pairs.iter().map(|p| p.0).collect::<Vec<_>>(),
            pairs
                .iter()
                .map(|p| self.vars[p.1 as usize].clone())
                .collect::<Vec<_>>(),
        )
    }

    pub fn rename(&self, a: &Bdd, r: &Renaming) -> Result<Bdd, DdError> {
        self.count(|c| c.renamings += 1);
        a.substitute(r).map_err(self.oom())
    }

    /// The cofactor of `a` at the partial assignment `lits` (a conjunction
    /// of literals).
    pub fn restrict(&self, a: &Bdd, lits: &Bdd) -> Result<Bdd, DdError> {
        self.count(|c| c.other += 1);
        a.restrict(lits).map_err(self.oom())
    }

    /// Satisfying assignments of `a` over all the manager's variables.
    pub fn sat_count(&self, a: &Bdd) -> f64 {
        self.count(|c| c.other += 1);
        let mut cache: SatCountCache<F64, rustc_hash::FxBuildHasher> = SatCountCache::default();
        a.sat_count(self.num_vars(), &mut cache).0
    }

    /// Evaluates `a` at an assignment given as a function of the variable.
    pub fn eval(&self, a: &Bdd, value: impl Fn(VarNo) -> bool) -> bool {
        a.eval((0..self.num_vars()).map(|v| (v, value(v))))
    }

    /// One satisfying assignment of `a`: for each variable, its value or
    /// `None` where it does not matter. Where a choice is needed it takes
    /// 0, so the result is the least assignment in the variable order.
    pub fn pick(&self, a: &Bdd) -> Option<Vec<Option<bool>>> {
        self.count(|c| c.other += 1);
        let cube = a.pick_cube(|_, _, _| false)?;
        Some(
            cube.into_iter()
                .map(|b| match b {
                    oxidd::util::OptBool::None => None,
                    oxidd::util::OptBool::False => Some(false),
                    oxidd::util::OptBool::True => Some(true),
                })
                .collect(),
        )
    }

    /// Nodes of `a` (its own diagram, shared nodes counted once).
    pub fn size(&self, a: &Bdd) -> usize {
        a.node_count()
    }
}

/// Is `f` the constant false (the empty set)?
pub fn is_false(f: &Bdd) -> bool {
    !f.satisfiable()
}

/// The level (= variable) of `f`'s top node; `None` for a constant.
pub fn top_level(f: &Bdd) -> Option<LevelNo> {
    f.with_manager_shared(|m, e| match m.get_node(e) {
        Node::Inner(n) => Some(n.level()),
        Node::Terminal(_) => None,
    })
}

impl Dd {
    /// Coudert and Madre's restrict: a function that agrees with `f`
    /// wherever `care` holds and is usually smaller (a guard needs to be
    /// right only on the states the closed loop can be in).
    // A `Bdd` hashes by its root edge, which never changes; its interior
    // mutability is the manager's reference count.
    #[allow(clippy::mutable_key_type)]
    pub fn restrict_care(&self, f: &Bdd, care: &Bdd) -> Result<Bdd, DdError> {
        let mut memo = rustc_hash::FxHashMap::default();
        self.restrict_rec(f, care, &mut memo)
    }

    #[allow(clippy::mutable_key_type)]
    fn restrict_rec(
        &self,
        f: &Bdd,
        c: &Bdd,
        memo: &mut rustc_hash::FxHashMap<(Bdd, Bdd), Bdd>,
    ) -> Result<Bdd, DdError> {
        if !c.satisfiable() {
            return Ok(self.f());
        }
        if c.valid() || top_level(f).is_none() {
            return Ok(f.clone());
        }
        if f == c {
            return Ok(self.t());
        }
        if let Some(r) = memo.get(&(f.clone(), c.clone())) {
            return Ok(r.clone());
        }
        let (tf, tc) = (top_level(f), top_level(c));
        let v = match (tf, tc) {
            (Some(a), Some(b)) => a.min(b),
            (Some(a), None) => a,
            (None, Some(b)) => b,
            (None, None) => unreachable!("f is not constant here"),
        };
        let split = |g: &Bdd, top: Option<LevelNo>| -> (Bdd, Bdd) {
            if top == Some(v) {
                g.cofactors().expect("an inner node has cofactors")
            } else {
                (g.clone(), g.clone())
            }
        };
        let (c1, c0) = split(c, tc);
        let r = if !c1.satisfiable() {
            let (_, f0) = split(f, tf);
            self.restrict_rec(&f0, &c0, memo)?
        } else if !c0.satisfiable() {
            let (f1, _) = split(f, tf);
            self.restrict_rec(&f1, &c1, memo)?
        } else if tf != Some(v) {
            // f does not test v: the care set may forget it.
            let c = self.or(&c1, &c0)?;
            self.restrict_rec(f, &c, memo)?
        } else {
            let (f1, f0) = split(f, tf);
            let r1 = self.restrict_rec(&f1, &c1, memo)?;
            let r0 = self.restrict_rec(&f0, &c0, memo)?;
            if r1 == r0 {
                r1
            } else {
                self.ite(&self.vars[v as usize].clone(), &r1, &r0)?
            }
        };
        memo.insert((f.clone(), c.clone()), r.clone());
        Ok(r)
    }

    /// `f` as a plain node table (no complement edges), for generated code
    /// and for moving a function to another manager: see [`NodeTable`].
    #[allow(clippy::mutable_key_type)]
    pub fn table_of(&self, roots: &[Bdd]) -> NodeTable {
        let mut table = NodeTable {
            nodes: Vec::new(),
            roots: Vec::new(),
        };
        let mut memo: rustc_hash::FxHashMap<Bdd, u32> = rustc_hash::FxHashMap::default();
        for r in roots {
            let id = table_rec(r, &mut table, &mut memo);
            table.roots.push(id);
        }
        table
    }
}

/// A BDD as plain nodes: ids 0 and 1 are false and true, node `k ≥ 2` is
/// `nodes[k - 2]`, whose children come before it. Variables are the
/// manager's; [`super::System::table_vars`] maps them to (component, bit).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NodeTable {
    pub nodes: Vec<TableNode>,
    pub roots: Vec<u32>,
}

/// One node: if `var` then `hi` else `lo`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TableNode {
    pub var: VarNo,
    pub lo: u32,
    pub hi: u32,
}

#[allow(clippy::mutable_key_type)]
fn table_rec(f: &Bdd, table: &mut NodeTable, memo: &mut rustc_hash::FxHashMap<Bdd, u32>) -> u32 {
    if f.valid() {
        return 1;
    }
    if !f.satisfiable() {
        return 0;
    }
    if let Some(&id) = memo.get(f) {
        return id;
    }
    let var = top_level(f).expect("not constant");
    let (hi, lo) = f.cofactors().expect("an inner node has cofactors");
    let hi = table_rec(&hi, table, memo);
    let lo = table_rec(&lo, table, memo);
    table.nodes.push(TableNode { var, lo, hi });
    let id = table.nodes.len() as u32 + 1;
    memo.insert(f.clone(), id);
    id
}
