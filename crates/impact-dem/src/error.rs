//! Error values of the DEM engine: what failed and where (sphere, pair, wall, step).

use thiserror::Error;

/// A failure of the DEM engine. Each variant names the object and the step involved.
/// After any of these the `World` is still structurally consistent (all arrays aligned,
/// contact lists valid), so the caller can still write its output.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DemError {
    /// A non-finite force, position or velocity appeared.
    #[error("non-finite {what} on sphere {sphere} at step {step}")]
    NonFinite {
        /// Which quantity ("force", "position", ...).
        what: &'static str,
        /// Sphere index (creation order).
        sphere: usize,
        /// Step count when detected.
        step: u64,
    },
    /// The kinetic plus strain energy grew far beyond the energy supplied.
    #[error("runaway energy at step {step}: {energy:.6e} J against a bound of {bound:.6e} J")]
    RunawayEnergy {
        /// Mechanical energy (kinetic + strain) [J].
        energy: f64,
        /// Bound it exceeded [J].
        bound: f64,
        /// Step count.
        step: u64,
    },
    /// Two spheres overlap more than the allowed fraction of the smaller radius.
    #[error("overlap {overlap:.4e} m between spheres {i} and {j} exceeds {bound:.4e} m at step {step}")]
    ExcessiveOverlap {
        /// First sphere.
        i: usize,
        /// Second sphere.
        j: usize,
        /// Overlap [m].
        overlap: f64,
        /// Allowed overlap [m].
        bound: f64,
        /// Step count.
        step: u64,
    },
    /// A sphere overlaps a wall more than allowed.
    #[error("overlap {overlap:.4e} m between sphere {sphere} and wall {wall} exceeds {bound:.4e} m at step {step}")]
    ExcessiveWallOverlap {
        /// Sphere index.
        sphere: usize,
        /// Wall index.
        wall: usize,
        /// Overlap [m].
        overlap: f64,
        /// Allowed overlap [m].
        bound: f64,
        /// Step count.
        step: u64,
    },
    /// A sphere left the domain bounds.
    #[error("sphere {sphere} left the domain at step {step}: position ({x:.4e}, {y:.4e}, {z:.4e}) m")]
    LeftDomain {
        /// Sphere index.
        sphere: usize,
        /// Position x [m].
        x: f64,
        /// Position y [m].
        y: f64,
        /// Position z [m].
        z: f64,
        /// Step count.
        step: u64,
    },
    /// The time step is above the stable one.
    #[error("time step {dt:.4e} s is above the critical step {critical:.4e} s (limited by sphere {sphere})")]
    TimestepTooLarge {
        /// Requested step [s].
        dt: f64,
        /// Critical step estimate [s].
        critical: f64,
        /// Sphere giving the smallest critical step.
        sphere: usize,
    },
    /// A parameter is out of range.
    #[error("invalid {what}: {detail}")]
    InvalidParameter {
        /// The parameter's name.
        what: &'static str,
        /// Why it is invalid.
        detail: String,
    },
    /// An index does not name an existing object.
    #[error("unknown {what} {index}")]
    UnknownId {
        /// Kind of object ("material", "sphere", "wall").
        what: &'static str,
        /// The index given.
        index: usize,
    },
    /// Sphere generation could not place the requested number of spheres.
    #[error("generation placed only {placed} of {requested} spheres after {attempts} attempts")]
    GenerationFailed {
        /// Spheres placed.
        placed: usize,
        /// Spheres requested.
        requested: usize,
        /// Attempts made.
        attempts: usize,
    },
    /// Reading an input file failed.
    #[error("{path}:{line}: {detail}")]
    Input {
        /// File path.
        path: String,
        /// Line number (1-based, 0 if not known).
        line: usize,
        /// What went wrong.
        detail: String,
    },
}

/// Result alias of the engine.
pub type DemResult<T> = Result<T, DemError>;
