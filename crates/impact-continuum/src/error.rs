//! Error values of the continuum solver: what failed and where (zone, node, face, step).

use thiserror::Error;

/// A failure of the continuum solver or of its inputs. Each variant names the object involved.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ContinuumError {
    /// A material parameter is out of its physical range.
    #[error("material `{material}`: {what}")]
    InvalidMaterial {
        /// Material name.
        material: String,
        /// What is wrong, with the value.
        what: String,
    },
    /// A mesh request or mesh data is invalid.
    #[error("invalid mesh: {0}")]
    InvalidMesh(String),
    /// A zone has a non-positive Jacobian (inverted or degenerate).
    #[error("zone {zone} is inverted or degenerate (jacobian {jacobian:.3e}) at step {step}")]
    InvertedZone {
        /// Zone index.
        zone: usize,
        /// Smallest Gauss-point Jacobian determinant [m^3].
        jacobian: f64,
        /// Step count when detected.
        step: u64,
    },
    /// A zone refers to a material index that does not exist.
    #[error("zone {zone} refers to material {material}, but only {count} materials exist")]
    UnknownMaterial {
        /// Zone index.
        zone: usize,
        /// Material index asked for.
        material: usize,
        /// Number of materials defined.
        count: usize,
    },
    /// A face set name is not defined on the mesh.
    #[error("no face set named `{0}`")]
    UnknownFaceSet(String),
    /// A node index is out of range.
    #[error("node {node} out of range (model has {count} nodes)")]
    UnknownNode {
        /// Node index asked for.
        node: usize,
        /// Number of nodes.
        count: usize,
    },
    /// A zone index is out of range.
    #[error("zone {zone} out of range (model has {count} zones)")]
    UnknownZone {
        /// Zone index asked for.
        zone: usize,
        /// Number of zones.
        count: usize,
    },
    /// A facet index is out of range.
    #[error("facet {facet} out of range (surface has {count} facets)")]
    UnknownFacet {
        /// Facet index asked for.
        facet: usize,
        /// Number of facets.
        count: usize,
    },
    /// The contact point does not lie on the facet (natural coordinates out of range).
    #[error(
        "point ({x:.4e}, {y:.4e}, {z:.4e}) m is outside facet {facet} (distance {distance:.3e} in natural coordinates)"
    )]
    PointOutsideFacet {
        /// Facet index.
        facet: usize,
        /// Point [m].
        x: f64,
        /// Point [m].
        y: f64,
        /// Point [m].
        z: f64,
        /// How far outside the reference square/triangle [-].
        distance: f64,
    },
    /// The requested time step exceeds the stable one.
    #[error("time step {dt:.4e} s exceeds the stable step {stable:.4e} s")]
    UnstableStep {
        /// Requested step [s].
        dt: f64,
        /// Stable step [s].
        stable: f64,
    },
    /// A non-finite quantity appeared.
    #[error("non-finite {what} at node {node}, step {step}")]
    NonFinite {
        /// Which quantity.
        what: &'static str,
        /// Node index.
        node: usize,
        /// Step count.
        step: u64,
    },
}

/// Result alias of this crate.
pub type ContinuumResult<T> = Result<T, ContinuumError>;
