//! The hybrid layer: polar partition geometry, certified multi-affine vertex
//! controllers, the DES plant derived from them, the leader (collision)
//! check and the closed-loop simulator.
//!
//! ```text
//!   HybridDesign ──certify──▶ CertificateTable ──derive_plant──▶ G ──refine──▶ G_ref
//!                                      │                          └─leader_plant─▶ G_leader
//!                                      └──────────── simulate(design, certs, supervisor, scenario)
//! ```
//!
//! Inputs are plain data ([`geometry::HybridDesign`]); the language layer
//! builds them and knows nothing of the algorithms here. Automata are built
//! only through `crate::des`'s public API.

pub mod certificate;
pub mod geometry;
pub mod plant;
pub mod plant_model;
pub mod run;
pub mod simulate;

pub use certificate::{Certificate, CertificateTable, Infeasibility, SampledCheck, certify};
pub use geometry::{
    ControllerDesign, GeometryError, HybridDesign, Label, Partition, Region, RegionGeom,
    RegionVars, VelocityBound,
};
pub use plant::{
    LeaderVerdict, PlantError, derive_plant, leader_plant, leader_plant_in, paper_classes, refine,
    verify_all_leaders, verify_closed_loop_avoiding,
};
pub use plant_model::{PlantBuilder, PlantEvent, PlantModel, PlantState};
pub use run::{FollowerRun, Problem, ProblemKind, Run, RunEvent};
pub use simulate::{Scenario, SimError, StartError, check_start, simulate, simulate_with_progress};
