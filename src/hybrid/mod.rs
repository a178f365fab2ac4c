//! The hybrid layer: polar partition geometry, certified multi-affine vertex
//! controllers, the DES plant derived from them, the leader (collision)
//! check and the closed-loop simulator.

pub mod certificate;
pub mod geometry;

pub use certificate::{Certificate, CertificateTable, Infeasibility, SampledCheck, certify};
pub use geometry::{
    ControllerDesign, GeometryError, HybridDesign, Label, Partition, Region, RegionGeom,
    RegionVars, VelocityBound,
};
