//! Errors of the grain tools: each names what was wrong and where (mesh name, table row).

use impact_dem::DemError;
use impact_dem::rigid::RigidError;
use impact_dem::trimesh::MeshError;
use thiserror::Error;

/// A failure building, filling or grading grains.
#[derive(Debug, Error)]
pub enum GrainError {
    /// Reading or validating a mesh failed.
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// Mass properties or a clump template could not be built.
    #[error(transparent)]
    Rigid(#[from] RigidError),
    /// The DEM world compacting a sample failed.
    #[error("compaction: {0}")]
    Engine(#[from] DemError),
    /// A parameter out of range.
    #[error("{what}: {message}")]
    Invalid {
        /// Which parameter.
        what: &'static str,
        /// What is wrong with it.
        message: String,
    },
    /// The convex hull of a point set could not be built (too few or coplanar points).
    #[error("convex hull: {0}")]
    Hull(String),
    /// Filling a mesh with spheres failed.
    #[error("filling {mesh}: {message}")]
    Fill {
        /// Mesh name.
        mesh: String,
        /// What went wrong.
        message: String,
    },
    /// A malformed sieve table or envelope.
    #[error("sieve table: {0}")]
    Sieve(String),
}

/// Check `value` is finite and positive.
pub(crate) fn positive(what: &'static str, value: f64) -> Result<(), GrainError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(GrainError::Invalid { what, message: format!("must be finite and positive, got {value}") })
    }
}
