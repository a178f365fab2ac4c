//! Formations of several followers around one leader (the paper's Sec. 9
//! plan, issue 11; docs/formation.md): separation between followers at the
//! level of regions ([`conflict`]), the per-follower plants with transit
//! states and the joint specification ([`team`]), and the monolithic and
//! modular supervisors with their checks ([`synth`]), the modular
//! supervisor's verification without any product ([`implicit`]), the
//! monolithic supervisor on the symbolic engine with its move rule
//! ([`symbolic`], [`symbolic_team`]), and the team's continuous-time run
//! ([`simulate`]).
//!
//! ```text
//!   followers (offset, design) ──conflict──▶ conflicting pairs, leader-forbidden regions
//!        │                                        │
//!        └──certify──▶ G_k (U, R, T[s>t]) ──team──▶ G ‖ Seq, H ──synth──▶ monolithic / modular + checks
//! ```

pub mod closed_loop;
pub mod conflict;
pub mod implicit;
pub mod policy;
pub mod simulate;
pub mod symbolic;
pub mod symbolic_team;
pub mod synth;
pub mod team;

pub use closed_loop::{ExplicitLoop, JointLoop, LoopError, ModularLoop, Step};
pub use conflict::{Footprint, PairConflicts, conflicting_pairs, leader_forbidden};
pub use policy::{MoveRule, RuleCheck, RuleFailure, TeamPolicy, verify};
pub use simulate::{
    ExplicitSupervisor, JointSupervisor, TeamScenario, TeamSimError, simulate_team,
    simulate_team_with,
};
pub use symbolic_team::SymbolicTeam;
pub use synth::{
    LoopChecks, ModularProduct, Module, Modules, Monolithic, Safety, modular_product, modules,
    monolithic,
};
pub use team::{
    Follower, FollowerPlant, Formation, FormationError, FormationModel, Moves, Occupancy,
};
