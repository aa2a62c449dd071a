//! The script commands and host functions that reach the engine, registered in one registry.
//! Each submodule owns one family of keywords; `registry()` is the whole vocabulary.

mod ball;
mod body;
pub(crate) mod bond;
mod drop;
mod functions;
pub mod grain;
mod history;
mod material;
mod model;
pub mod model_io;
mod sample;
mod sample_io;
mod snapshot;
mod wall;
mod zone;

pub use sample::SampleState;

use crate::session::Session;
use impact_dem::DemError;
use impact_lang::{Registry, RuntimeError};

/// Every command, function and event a script can use: the language's own plus the engine's.
pub fn registry() -> Registry<Session> {
    let mut r = Registry::new();
    model::register(&mut r);
    material::register(&mut r);
    ball::register(&mut r);
    wall::register(&mut r);
    body::register(&mut r);
    grain::register(&mut r);
    bond::register(&mut r);
    history::register(&mut r);
    functions::register(&mut r);
    zone::register(&mut r);
    sample::register(&mut r);
    sample_io::register(&mut r);
    model_io::register(&mut r);
    drop::register(&mut r);
    snapshot::register(&mut r);
    r.add_event("cycle", "after every step of `cycle` and `solve`; the function gets the step count");
    r.add_event(
        "bond_break",
        "after a step in which a parallel bond broke, once per bond; the function gets sphere_1, sphere_2 (ids), \
         the mode (\"tension\" or \"shear\") and the grain number (0 for none)",
    );
    r
}

/// Every run-time error code the engine commands raise, with its meaning (docs/commands.md
/// lists them; `tests/commands_doc.rs` fails when a code in `src/` is missing here).
pub const ENGINE_CODES: &[(&str, &str)] = &[
    ("impact::arg::combination", "arguments that exclude or need each other (e.g. `count` and `porosity`)"),
    ("impact::arg::range", "a value outside its range (negative count, zero vector, inverted domain)"),
    ("impact::bond::duplicate", "a bond property name used twice"),
    ("impact::bond::unknown", "no bond property of that name"),
    ("impact::drop::filter", "the force filter cannot be designed (cutoff at or above half the sampling rate)"),
    ("impact::drop::material", "the sample's material is ambiguous: name it with `material`"),
    ("impact::drop::no_gravity", "a drop without gravity pointing down"),
    ("impact::drop::no_sample", "no sample spheres besides the hammer's and the plate's"),
    ("impact::drop::no_timestep", "a drop before the time step is set"),
    ("impact::drop::not_rigid", "the hammer or the plate is not a rigid body"),
    ("impact::engine::duplicate_body", "a body name used twice"),
    ("impact::engine::duplicate_material", "a material name used twice"),
    ("impact::engine::duplicate_wall", "a wall name used twice"),
    ("impact::engine::generation", "random placement could not fit the requested spheres"),
    ("impact::engine::input", "an input file (mesh, packing) could not be read; names file and line"),
    ("impact::engine::left_domain", "a sphere left the domain; names the sphere, position and step"),
    ("impact::engine::mesh", "a mesh file is invalid (open, non-manifold, degenerate)"),
    ("impact::engine::non_finite", "NaN or infinity in the state; names the sphere and step"),
    ("impact::engine::not_converged", "`solve ... strict` did not reach its ratio"),
    ("impact::engine::overlap", "an overlap beyond the allowed fraction of a radius; names the pair and step"),
    ("impact::engine::parameter", "an engine parameter out of range (material, bond, body)"),
    ("impact::engine::runaway_energy", "kinetic plus strain energy grew beyond the energy supplied"),
    ("impact::engine::timestep", "a fixed time step above the critical step; names the limiting sphere"),
    ("impact::engine::unknown_body", "no body of that name"),
    ("impact::engine::unknown_id", "no sphere (or object) with that id; ids are 1-based"),
    ("impact::engine::unknown_material", "no material of that name"),
    ("impact::engine::unknown_wall", "no wall of that name"),
    ("impact::grain::duplicate_template", "a grain template name used twice"),
    ("impact::grain::template", "a grain template could not be built or placed (mesh, fill, size)"),
    ("impact::grain::unknown_template", "no grain template of that name"),
    ("impact::history::duplicate", "a history name used twice"),
    ("impact::history::not_number", "a history expression that is not a number"),
    ("impact::history::units_changed", "a history or record whose unit changed between samples"),
    ("impact::model::after_drops", "`model restore` in a run that has dropped already (restore first)"),
    ("impact::model::encode", "the model could not be encoded for `model save`"),
    ("impact::model::file", "a model file that cannot be written or read, or was written by another build's layout"),
    ("impact::output::name", "a name that cannot name an HDF5 dataset"),
    ("impact::output::write", "the results file could not be written"),
    ("impact::sample::exists", "`sample generate` ran already (one sample per run)"),
    ("impact::sample::file", "a sample file that cannot be written or read, or does not match the script's templates"),
    (
        "impact::sample::generation",
        "a sample could not be generated or compacted (names the stage and the void ratio reached)",
    ),
    ("impact::sample::gradation", "an unknown or malformed sieve table or grading name"),
    ("impact::sample::kind", "an unknown grain kind for `sample generate`"),
    ("impact::sample::none", "a `sample.*` query before `sample generate`"),
    ("impact::zone::coupled_twice", "a face set or the membrane coupled to the grains twice"),
    ("impact::zone::damping", "invalid zone damping (ratio, frequency or local coefficient)"),
    ("impact::zone::duplicate_layer", "a layer name used twice"),
    ("impact::zone::duplicate_material", "a zone material name used twice"),
    ("impact::zone::exists", "zones were meshed already"),
    ("impact::zone::gravity_changed", "gravity changed after the zones were meshed"),
    ("impact::zone::internal", "an internal continuum failure (reported with its cause)"),
    ("impact::zone::inverted", "a zone turned inside out (negative volume)"),
    ("impact::zone::material", "an invalid zone material (moduli, density, angles)"),
    ("impact::zone::membrane_exists", "a membrane exists already"),
    ("impact::zone::mesh", "the zone mesh could not be built from the given sizes"),
    ("impact::zone::no_layers", "`zone cylinder` before any `layer`"),
    ("impact::zone::no_membrane", "a membrane query or command without a membrane"),
    ("impact::zone::no_timestep", "zones cannot step: the DEM time step is not set"),
    ("impact::zone::no_zones", "a zone query or command before zones were meshed"),
    ("impact::zone::non_finite", "NaN or infinity in the zone state"),
    ("impact::zone::not_plastic", "plastic parameters given to an elastic zone material"),
    ("impact::zone::timestep", "a step above the continuum's stable step"),
    ("impact::zone::unknown_layer", "no layer of that name"),
    ("impact::zone::unknown_material", "no zone material of that name"),
    ("impact::zone::unknown_set", "no face set of that name"),
];

/// An engine failure as a script runtime error with a stable code and a help line.
pub fn engine_error(e: DemError) -> RuntimeError {
    let (code, help) = match &e {
        DemError::NonFinite { .. } => (
            "impact::engine::non_finite",
            "the system went unstable: reduce the time step (`timestep auto safety 0.1`) or check stiffness and mass",
        ),
        DemError::RunawayEnergy { .. } => (
            "impact::engine::runaway_energy",
            "kinetic plus strain energy grew beyond what was supplied: the time step is likely too large",
        ),
        DemError::ExcessiveOverlap { .. } | DemError::ExcessiveWallOverlap { .. } => (
            "impact::engine::overlap",
            "contacts are too soft for the load or the step is too large: raise kn or lower the time step",
        ),
        DemError::LeftDomain { .. } => (
            "impact::engine::left_domain",
            "a sphere escaped: check the walls, or enlarge the domain with `domain min ... max ...`",
        ),
        DemError::TimestepTooLarge { .. } => {
            ("impact::engine::timestep", "use `timestep auto` or a fixed step below the critical one")
        }
        DemError::InvalidParameter { .. } => ("impact::engine::parameter", "check the value's range"),
        DemError::UnknownId { .. } => ("impact::engine::unknown_id", "ids are 1-based and must exist"),
        DemError::GenerationFailed { .. } => (
            "impact::engine::generation",
            "the region is too full: enlarge it, ask for fewer spheres or a higher porosity",
        ),
        DemError::Input { .. } => ("impact::engine::input", "check the file's format"),
    };
    RuntimeError::new(code, e.to_string()).with_help(help)
}

/// A 3-array as the engine's vector type.
pub(crate) fn v3(a: [f64; 3]) -> impact_dem::Vec3 {
    impact_dem::Vec3::new(a[0], a[1], a[2])
}
