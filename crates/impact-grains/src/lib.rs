//! Ballast grains for `impact`: seeded angular grain meshes (convex hulls of jittered
//! ellipsoid points), sphere filling by a distance field on a voxel grid, rigid-clump and
//! bonded-cluster templates, particle size distributions (AS 2758.7), a loose packing and its
//! compaction to a target void ratio.
//! Pure Rust, SI units, deterministic for a given seed.

pub mod compact;
pub mod error;
pub mod fill;
pub mod fragment;
pub mod gradation;
mod hull;
pub mod obj;
pub mod packing;
pub mod shape;
pub mod template;

pub use compact::{
    Sample, SampleSpec, StageSteps, draw_grains, generate_sample, scaled_clump, void_ratio, with_rest_damping,
};
pub use error::GrainError;
pub use fill::{FillParams, FillQuality, SphereFill, fill_mesh, fill_quality, grown_to_volume};
pub use fragment::{FragmentedGrain, fragment_grain};
pub use gradation::{Envelope, EnvelopeCheck, SieveTable, percent_passing, sample_sizes};
pub use hull::convex_hull;
pub use packing::{GrainPlacement, Packing, PackingParams, PackingTemplate, pack_cylinder, pack_grains};
pub use shape::{GrainDimensions, GrainShapeParams, ballast_grain, ballast_set, grain_dimensions};
pub use template::{BondedClusterTemplate, GrainTemplate, random_orientation, rigid_clump_template};
