//! The continuum side of `impact`: explicit dynamic hexahedral zones (8-node, B-bar mean
//! dilatation), constitutive models (linear elastic, Mohr-Coulomb), local and Rayleigh damping,
//! fixities and quiet boundaries, layered cylinder and box meshes, a triangulated membrane, and
//! the facet coupling API (point forces in, facet velocities out). Pure Rust, SI units.
//!
//! A coupler drives a [`ContinuumModel`] (or a [`Membrane`]) each step like this:
//! 1. read facet geometry ([`CouplingSurface::facet_nodes`], node positions at time n);
//! 2. for each contact, [`CouplingSurface::apply_point_force`] with the force ON the continuum;
//! 3. [`ContinuumModel::step`] (or [`ContinuumModel::advance`] to sub-cycle);
//! 4. read [`CouplingSurface::facet_velocity_at`] / node velocities (v at n+1/2) to move facets.
//!
//! The `impact` session's `zones::coupled_step` applies the DEM's forces of time t (1-2), steps
//! to t + dt (3), then places the DEM wall at the new positions before the DEM steps (4).

// `!(x > 0.0)` is deliberate: it also rejects NaN. Index loops mirror the formulas.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

pub mod coupling;
pub mod energy;
pub mod error;
mod grid;
mod hex;
pub mod material;
pub mod membrane;
pub mod mesh;
pub mod model;
pub mod paper;
mod stepping;
pub mod tensor;
mod zone;

/// 3-vector of f64 used throughout [unit given by each field].
pub type Vec3 = nalgebra::Vector3<f64>;

pub use coupling::{CouplingSurface, FacetId, FacetWeights};
pub use energy::ContinuumEnergy;
pub use error::{ContinuumError, ContinuumResult};
pub use material::{
    Constitutive, LinearElastic, Moduli, MohrCoulomb, PlasticState, Rayleigh, ZoneDamping, ZoneMaterial,
};
pub use membrane::{Membrane, MembraneMaterial, MembraneSettings};
pub use mesh::{CylinderSpec, HexMesh, LayerSpec};
pub use model::{BoundaryFace, ContinuumModel, Integration, ModelSettings, Support, SurfaceMesh};
pub use tensor::Sym3;
