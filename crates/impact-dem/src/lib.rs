//! The discrete element engine of `impact`: spheres, contacts (linear and Hertz-Mindlin),
//! walls, local damping, energy ledger, deterministic parallel stepping. Pure Rust, SI units.
//!
//! One `World::step` (velocity Verlet in the LAMMPS split, equal to PFC central differences):
//!
//! | stage | module | reads -> writes |
//! |---|---|---|
//! | half kick + drift, NaN/domain check | `integrate` | force, damping -> vel, pos |
//! | move walls | `walls` | wall velocity -> wall geometry |
//! | Verlet rebuild when a sphere moved > skin/2 | `neighbor`, `pairs` | pos -> pair/wall lists (history carried) |
//! | contact forces, pair order, fixed-order sums | `forces`, `contact` | pos, vel, history -> force, torque, wall loads |
//! | (rolling resistance) bending moments, pair order | `rolling` | pos, spin, moments -> torque, wall loads |
//! | mesh-wall contacts (history by nearest point) | `mesh_walls` | pos, vel -> force, wall loads |
//! | (deformable walls) contact forces shared to vertices | `mesh_walls`, `deformable` | contacts -> vertex forces |
//! | body loads (gravity once on the body mass) | `world`, `bodies` | member + mesh loads -> body |
//! | bonded pairs: parallel bond + linear part, breakages, in bond order | `world::bonds`, `bond` | pos, vel, bond states -> force, torque, break records |
//! | (next step, before the drift) body advance, members v + w x r | `bodies`, `rigid` | body loads -> members, meshes |
//! | local damping + half kick | `integrate` | force -> vel |
//! | energy ledger, runaway check | `world`, `energy` | state -> `EnergyLedger` |
//!
//! Determinism: pairs sorted by (i, j) are split into a fixed number of partitions (not the
//! thread count); each scatters in pair order into its own load buffer and the buffers are
//! added in partition order, so every sum is formed in the same order for any thread count.
//! The lane kernel (`hertz_block`) and the AVX2 build (`isa`) repeat the one-pair kernel's
//! operations exactly, so they change speed, not bits.

// Units are written in brackets, `[N/m]`, which rustdoc would take for links.
#![allow(rustdoc::broken_intra_doc_links)]

pub mod bench;
mod bodies;
pub mod bond;
mod contact;
mod deformable;
pub mod energy;
pub mod error;
mod forces;
pub mod generate;
mod hertz_block;
mod integrate;
pub mod isa;
pub mod material;
mod mesh_walls;
mod neighbor;
mod pairs;
pub mod rigid;
mod rolling;
pub mod spheres;
pub mod stage_timers;
pub mod trimesh;
pub mod walls;
pub mod world;

/// 3-vector of f64 used throughout [unit given by each field].
pub type Vec3 = nalgebra::Vector3<f64>;

pub use bond::{BondParams, BreakMode, BreakRecord};
pub use deformable::DEFORMABLE_SMOOTH_ANGLE;
pub use energy::EnergyLedger;
pub use error::{DemError, DemResult};
pub use material::{Material, MaterialId, ModelKind, PairLaw, RollingLaw};
pub use spheres::BodyId;
pub use walls::{Wall, WallId, WallShape};
pub use world::{BodyLink, BondParamsId, NO_GRAIN, PairContactForce, Settings, SolveOutcome, StepPartner, World};
