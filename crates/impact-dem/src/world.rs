//! The DEM `World`: materials, spheres, walls, contacts, gravity, time, the step pipeline and
//! the queries used for histories and output.

use std::collections::BTreeMap;

use nalgebra::UnitQuaternion;

use crate::Vec3;
use crate::bodies::{BodyEnergy, LoadInputs, RigidSlot};
use crate::energy::EnergyLedger;
use crate::error::{DemError, DemResult};
use crate::forces::{ForceScratch, ForceStats, StepInputs, Want, compute_forces};
use crate::integrate::{DriftOutcome, DriftStep, kick_drift, kick_final};
use crate::material::{Material, MaterialId, ModelKind, PairLaw};
use crate::mesh_walls::{MeshStageCtx, MeshWallState, mesh_stage};
use crate::neighbor::CellGrid;
use crate::pairs::{PairStore, RebuildCtx, WallContacts};
use crate::rigid::{ClumpTemplate, RigidBody};
use crate::spheres::{BodyId, NO_BODY, SphereSet};
use crate::walls::{Wall, WallId, WallShape};

mod bonds;
mod query;
mod timestep;
pub(crate) use bonds::BondPartners;
pub use bonds::{BondParamsId, NO_GRAIN};
pub use query::PairContactForce;

/// Tunable settings of a `World`.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct Settings {
    /// Verlet skin [m]; None = 0.2 * largest radius.
    pub skin: Option<f64>,
    /// Largest overlap allowed, as a fraction of the smaller radius of the contact [-].
    pub max_overlap_ratio: f64,
    /// Domain bounds (min, max corner) [m]; a sphere centre outside is an error.
    pub domain: Option<(Vec3, Vec3)>,
    /// Keep the energy ledger each step (costs a few passes over spheres and contacts).
    pub track_energy: bool,
    /// Runaway bound: kinetic + strain above this factor times the energy supplied [-].
    pub runaway_factor: f64,
    /// Check the time step against the critical estimate at every neighbour rebuild.
    pub check_timestep: bool,
    /// Sum the contact force magnitudes every step, so `unbalanced_ratio` is always
    /// available (one sqrt per contact); `solve_ratio` computes it when it needs it anyway.
    pub force_statistics: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            skin: None,
            max_overlap_ratio: 0.5,
            domain: None,
            track_energy: true,
            runaway_factor: 10.0,
            check_timestep: true,
            force_statistics: true,
        }
    }
}

/// Outcome of `solve_ratio`.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct SolveOutcome {
    /// Steps taken.
    pub steps: u64,
    /// Mean unbalanced-force ratio at the end [-].
    pub ratio: f64,
    /// True if the ratio fell below the target.
    pub converged: bool,
}

/// Spheres rigidly attached to a body: their loads are summed, the body's integrator (see
/// the `rigid` module) moves them.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct BodyLink {
    /// Centre (reference point) of the body the moments are taken about [m].
    pub centre: Vec3,
    /// Member spheres in ascending order.
    pub members: Vec<u32>,
    /// Sum of member forces (contacts, walls, gravity) [N].
    pub force: Vec3,
    /// Sum of member moments about `centre` [N m].
    pub torque: Vec3,
}

/// Work that runs beside a DEM step ([`World::step_with`]): a coupled continuum advancing
/// under the last force stage's wall loads while the spheres move, then placing the coupled
/// walls before the contacts are found.
pub trait StepPartner: Send {
    /// The partner's error.
    type Error: Send;
    /// Runs at once with the bodies' and spheres' move (it cannot see the world).
    fn alongside(&mut self) -> Result<(), Self::Error>;
    /// Runs after the move and before the contact search, with the world.
    fn between(&mut self, world: &mut World) -> Result<(), Self::Error>;
}

/// No partner (`World::step`).
struct NoPartner;

impl StepPartner for NoPartner {
    type Error = std::convert::Infallible;
    fn alongside(&mut self) -> Result<(), Self::Error> {
        Ok(())
    }
    fn between(&mut self, _: &mut World) -> Result<(), Self::Error> {
        Ok(())
    }
}

/// The DEM world. All quantities in SI units.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Default)]
pub struct World {
    materials: Vec<Material>,
    models: BTreeMap<(u16, u16), ModelKind>,
    overrides: BTreeMap<(u16, u16), PairLaw>,
    laws: Vec<PairLaw>,
    pub(crate) spheres: SphereSet,
    pub(crate) walls: Vec<Wall>,
    bodies: Vec<BodyLink>,
    /// Dynamics of each body (None for a plain `add_body` link moved by the caller).
    rigid: Vec<Option<RigidSlot>>,
    /// Contact state of each mesh wall.
    pub(crate) mesh_walls: Vec<MeshWallState>,
    /// Bodies' energy terms of the current step.
    body_energy: BodyEnergy,
    /// Per-body scratch of the parallel body stages.
    body_scratch: crate::bodies::BodyScratch,
    pairs: PairStore,
    wall_contacts: WallContacts,
    grid: CellGrid,
    /// Gravity [m/s^2].
    gravity: Vec3,
    /// Simulated time [s].
    time: f64,
    step_count: u64,
    /// Time step [s]; 0 until set.
    dt: f64,
    /// Settings.
    pub settings: Settings,
    energy: EnergyLedger,
    energy_started: bool,
    stats: ForceStats,
    dirty: bool,
    forces_valid: bool,
    wall_force_prev: Vec<Vec3>,
    alpha: Vec<f64>,
    any_damping: bool,
    scratch_g: Vec<f64>,
    scratch_l: Vec<f64>,
    scratch_parts: ForceScratch,
    want_force_sum: bool,
    auto_safety: Option<f64>,
    /// Parallel bonds and the linear part of every bonded pair (`bonds` module).
    bonded: bonds::BondedContacts,
    /// Some contact of the lists has rolling resistance (set at each rebuild).
    rolling_on: bool,
    rolling_scratch: crate::rolling::RollingScratch,
}

impl World {
    /// An empty world with no gravity and no time step.
    pub fn new() -> Self {
        Self { dirty: true, ..Default::default() }
    }

    // ----- construction -------------------------------------------------------------------

    /// Adds a material; contacts involving it use the linear model until told otherwise.
    pub fn add_material(&mut self, m: Material) -> DemResult<MaterialId> {
        m.validate()?;
        if self.materials.len() >= u16::MAX as usize {
            return Err(DemError::InvalidParameter { what: "material", detail: "too many materials".into() });
        }
        self.materials.push(m);
        self.invalidate();
        Ok(MaterialId(self.materials.len() as u16 - 1))
    }

    /// The material `id`.
    pub fn material(&self, id: MaterialId) -> Option<&Material> {
        self.materials.get(id.0 as usize)
    }

    fn check_material(&self, id: MaterialId) -> DemResult<()> {
        if (id.0 as usize) < self.materials.len() {
            Ok(())
        } else {
            Err(DemError::UnknownId { what: "material", index: id.0 as usize })
        }
    }

    fn key(a: MaterialId, b: MaterialId) -> (u16, u16) {
        (a.0.min(b.0), a.0.max(b.0))
    }

    /// Chooses the contact model of the material pair (a, b) (symmetric).
    pub fn set_contact_model(&mut self, a: MaterialId, b: MaterialId, kind: ModelKind) -> DemResult<()> {
        self.check_material(a)?;
        self.check_material(b)?;
        self.models.insert(Self::key(a, b), kind);
        self.overrides.remove(&Self::key(a, b));
        self.invalidate();
        Ok(())
    }

    /// Sets the contact model of every material pair.
    pub fn set_contact_model_all(&mut self, kind: ModelKind) {
        let n = self.materials.len() as u16;
        for a in 0..n {
            for b in a..n {
                self.models.insert((a, b), kind);
            }
        }
        self.overrides.clear();
        self.invalidate();
    }

    /// Overrides the resolved law of the material pair (a, b) with explicit parameters.
    pub fn set_pair_law(&mut self, a: MaterialId, b: MaterialId, law: PairLaw) -> DemResult<()> {
        self.check_material(a)?;
        self.check_material(b)?;
        self.overrides.insert(Self::key(a, b), law);
        self.invalidate();
        Ok(())
    }

    /// The law in force for the pair (a, b).
    pub fn pair_law(&self, a: MaterialId, b: MaterialId) -> DemResult<PairLaw> {
        self.check_material(a)?;
        self.check_material(b)?;
        let k = Self::key(a, b);
        if let Some(l) = self.overrides.get(&k) {
            return Ok(*l);
        }
        let kind = self.models.get(&k).copied().unwrap_or(ModelKind::Linear);
        Ok(PairLaw::mix(kind, &self.materials[k.0 as usize], &self.materials[k.1 as usize]))
    }

    /// Adds a sphere at rest; returns its index.
    pub fn add_sphere(&mut self, pos: Vec3, radius: f64, material: MaterialId) -> DemResult<usize> {
        self.check_material(material)?;
        if !(radius > 0.0 && radius.is_finite() && pos.iter().all(|c| c.is_finite())) {
            return Err(DemError::InvalidParameter {
                what: "sphere",
                detail: format!("radius {radius} m at ({}, {}, {}) m", pos.x, pos.y, pos.z),
            });
        }
        let density = self.materials[material.0 as usize].density;
        let i = self.spheres.push(pos, Vec3::zeros(), radius, density, material);
        self.invalidate();
        Ok(i)
    }

    fn check_sphere(&self, i: usize) -> DemResult<()> {
        if i < self.spheres.len() { Ok(()) } else { Err(DemError::UnknownId { what: "sphere", index: i }) }
    }

    /// Sets a sphere's velocity [m/s].
    pub fn set_velocity(&mut self, i: usize, v: Vec3) -> DemResult<()> {
        self.check_sphere(i)?;
        self.spheres.vel[i] = v;
        self.forces_valid = false;
        Ok(())
    }

    /// Sets a sphere's angular velocity [rad/s].
    pub fn set_angular_velocity(&mut self, i: usize, w: Vec3) -> DemResult<()> {
        self.check_sphere(i)?;
        self.spheres.omega[i] = w;
        self.forces_valid = false;
        Ok(())
    }

    /// Moves a sphere to `pos` [m] (e.g. a body member placed by its body).
    pub fn set_position(&mut self, i: usize, pos: Vec3) -> DemResult<()> {
        self.check_sphere(i)?;
        self.spheres.pos[i] = pos;
        self.forces_valid = false;
        Ok(())
    }

    /// Adds a wall.
    pub fn add_wall(&mut self, shape: WallShape, material: MaterialId) -> DemResult<WallId> {
        self.check_material(material)?;
        let shape = match shape {
            WallShape::Plane { point, normal } => {
                let l = normal.norm();
                if !(l > 0.0 && l.is_finite()) {
                    return Err(DemError::InvalidParameter { what: "plane normal", detail: "zero length".into() });
                }
                WallShape::Plane { point, normal: normal / l }
            }
            WallShape::Cylinder { base, axis, radius, inside, length } => {
                let l = axis.norm();
                if !(l > 0.0 && radius > 0.0) || length.is_some_and(|x| x <= 0.0) {
                    return Err(DemError::InvalidParameter {
                        what: "cylinder",
                        detail: format!("axis length {l}, radius {radius} m, length {length:?}"),
                    });
                }
                WallShape::Cylinder { base, axis: axis / l, radius, inside, length }
            }
            m @ WallShape::Mesh(_) => m,
        };
        if self.walls.len() >= u16::MAX as usize {
            return Err(DemError::InvalidParameter { what: "wall", detail: "too many walls".into() });
        }
        if matches!(shape, WallShape::Mesh(_)) {
            let skin = self.skin();
            self.mesh_walls.push(MeshWallState::new(self.walls.len() as u16, skin));
        }
        self.walls.push(Wall {
            shape,
            material,
            velocity: Vec3::zeros(),
            force: Vec3::zeros(),
            torque: Vec3::zeros(),
            moved: 0.0,
        });
        self.invalidate();
        Ok(WallId(self.walls.len() as u16 - 1))
    }

    /// Sets a wall's prescribed velocity [m/s] (not for a mesh riding on a body: move the
    /// body instead).
    pub fn set_wall_velocity(&mut self, w: WallId, v: Vec3) -> DemResult<()> {
        self.refuse_deformable(w, "wall velocity")?;
        if self.mesh_walls.iter().any(|m| m.wall == w.0 && m.body != NO_BODY) {
            return Err(DemError::InvalidParameter {
                what: "wall velocity",
                detail: format!("wall {} rides on a rigid body; set the body's velocity", w.0),
            });
        }
        let wall = self.walls.get_mut(w.0 as usize).ok_or(DemError::UnknownId { what: "wall", index: w.0 as usize })?;
        wall.velocity = v;
        Ok(())
    }

    /// Attaches spheres to a new body with reference point `centre` [m]. Members are then
    /// not integrated by the world; `body_link` gives their summed load.
    pub fn add_body(&mut self, centre: Vec3, members: &[usize]) -> DemResult<BodyId> {
        let id = self.bodies.len() as u32;
        let mut m: Vec<u32> = Vec::with_capacity(members.len());
        for &i in members {
            self.check_sphere(i)?;
            if self.spheres.body[i] != NO_BODY {
                return Err(DemError::InvalidParameter {
                    what: "body member",
                    detail: format!("sphere {i} already belongs to a body"),
                });
            }
            m.push(i as u32);
        }
        m.sort_unstable();
        m.dedup();
        for (k, &i) in m.iter().enumerate() {
            self.spheres.body[i as usize] = id;
            self.spheres.member[i as usize] = k as u32;
            // A member is not damped on its own: no stale term of its free past stays.
            self.spheres.damp_force[i as usize] = Vec3::zeros();
            self.spheres.damp_torque[i as usize] = Vec3::zeros();
        }
        self.bodies.push(BodyLink { centre, members: m, force: Vec3::zeros(), torque: Vec3::zeros() });
        self.rigid.push(None);
        self.invalidate();
        Ok(BodyId(id))
    }

    /// Adds a clump of `template` with its centroid at `position` [m] and its input frame
    /// turned by `orientation`: member spheres of `material` are created (flagged as members,
    /// not integrated individually) and the body gets the template's mass and inertia, and the
    /// material's local damping.
    pub fn add_clump(
        &mut self,
        template: &ClumpTemplate,
        position: Vec3,
        orientation: UnitQuaternion<f64>,
        material: MaterialId,
    ) -> DemResult<BodyId> {
        self.check_material(material)?;
        let mut body = template
            .body(position, orientation)
            .map_err(|e| DemError::InvalidParameter { what: "clump", detail: e.to_string() })?;
        body.local_damping = self.materials[material.0 as usize].local_damping;
        let spheres: Vec<(Vec3, f64)> = template
            .offsets
            .iter()
            .zip(&template.radii)
            .map(|(o, &r)| (body.position + body.orientation * o, r))
            .collect();
        self.add_rigid_body(body, &spheres, Some(material))
    }

    /// Adds a general rigid body (e.g. a hammer) with optional member spheres given by their
    /// world centres [m] and radii [m] at the body's current pose, made of `material`
    /// (required when there are members). Its mass and inertia are the body's, not the
    /// members'. A mesh surface is added with `add_wall(WallShape::Mesh ..)` and
    /// `attach_wall_to_body`. DOF masks, prescribed velocity and local damping are set on the
    /// body (`rigid_body_mut`).
    pub fn add_rigid_body(
        &mut self,
        body: RigidBody,
        spheres: &[(Vec3, f64)],
        material: Option<MaterialId>,
    ) -> DemResult<BodyId> {
        let mut members = Vec::with_capacity(spheres.len());
        if !spheres.is_empty() {
            let mat = material.ok_or(DemError::InvalidParameter {
                what: "rigid body",
                detail: "member spheres need a material".into(),
            })?;
            self.check_material(mat)?;
            for &(c, r) in spheres {
                members.push(self.add_sphere(c, r, mat)?);
            }
        }
        let id = self.add_body(body.position, &members)?;
        let inv = body.orientation.inverse();
        let offsets: Vec<Vec3> = spheres.iter().map(|(c, _)| inv * (c - body.position)).collect();
        let masses: Vec<f64> = members.iter().map(|&m| self.spheres.mass[m]).collect();
        if self.energy_started {
            // A body added mid-run brings its kinetic energy in as energy supplied.
            let k = body.kinetic_energy();
            self.energy.initial += k.translational + k.rotational;
        }
        self.rigid[id.0 as usize] = Some(RigidSlot::new(body, offsets, &masses));
        Ok(id)
    }

    /// Makes the mesh wall `wall` ride on rigid body `body` at their current relative pose:
    /// the mesh takes the body's motion, and its contact loads act on the body.
    pub fn attach_wall_to_body(&mut self, wall: WallId, body: BodyId) -> DemResult<()> {
        self.refuse_deformable(wall, "wall on a body")?;
        let slot = self
            .rigid
            .get_mut(body.0 as usize)
            .and_then(|s| s.as_mut())
            .ok_or(DemError::UnknownId { what: "rigid body", index: body.0 as usize })?;
        let w = wall.0 as usize;
        let Some(WallShape::Mesh(mesh)) = self.walls.get(w).map(|w| &w.shape) else {
            return Err(DemError::InvalidParameter { what: "wall", detail: format!("wall {w} is not a mesh wall") });
        };
        let body_to_mesh = slot.pose().inverse() * mesh.pose;
        slot.meshes.push((wall.0, body_to_mesh));
        if let Some(st) = self.mesh_walls.iter_mut().find(|s| s.wall == wall.0) {
            st.body = body.0;
            st.body_to_mesh = body_to_mesh;
        }
        self.walls[w].velocity = Vec3::zeros();
        self.invalidate();
        Ok(())
    }

    /// The rigid body `id` (None for unknown ids and plain `add_body` links).
    pub fn rigid_body(&self, id: BodyId) -> Option<&RigidBody> {
        self.rigid.get(id.0 as usize).and_then(|s| s.as_ref()).map(|s| &s.body)
    }

    /// Sets the velocity [m/s] of rigid body `id` (fixed DOFs stay at zero); the change of
    /// kinetic energy enters the ledger as energy supplied.
    pub fn set_body_velocity(&mut self, id: BodyId, v: Vec3) -> DemResult<()> {
        let started = self.energy_started;
        let body = self.rigid_body_mut(id).ok_or(DemError::UnknownId { what: "rigid body", index: id.0 as usize })?;
        let before = body.kinetic_energy().translational;
        body.velocity = v;
        for k in 0..3 {
            if !body.dof.translation[k] {
                body.velocity[k] = 0.0;
            }
        }
        let after = body.kinetic_energy().translational;
        if started {
            self.energy.initial += after - before;
        }
        Ok(())
    }

    /// Mutable access to the rigid body `id` (velocity, spin, DOF mask, prescribed
    /// velocity, damping, pose); members and meshes follow before the next force evaluation.
    /// Kinetic energy changed here is not in the ledger (see `set_body_velocity`).
    pub fn rigid_body_mut(&mut self, id: BodyId) -> Option<&mut RigidBody> {
        self.forces_valid = false;
        self.rigid.get_mut(id.0 as usize).and_then(|s| s.as_mut()).map(|s| &mut s.body)
    }

    /// Books the contact strain and bond energy that an edit made between steps (a body moved
    /// by hand with [`World::rigid_body_mut`], e.g. into an overlap) adds or removes, as energy
    /// supplied, so the ledger balances across the edit: the current state's forces are
    /// computed now (the next step would do it anyway) and the change of strain + bond energy
    /// enters `initial`. Kinetic energy set with [`World::set_body_velocity`] is booked there.
    /// Does nothing before the ledger starts or when the step is not set.
    pub fn book_edit_energy(&mut self) -> DemResult<()> {
        if !self.settings.track_energy || !self.energy_started || self.dt <= 0.0 {
            return Ok(());
        }
        self.prepare()?;
        if !self.forces_valid {
            self.sync_bodies();
            // No shear increment either: the state has not moved since the last step
            // integrated its contacts (a second increment would add a step of shear at the
            // edited velocities that no ledger term records).
            self.force_stage(0.0)?;
            self.bond_stage(0.0)?; // stored bond loads, no increment: the state has not moved
            self.accumulate_body_loads();
            self.forces_valid = true;
        }
        let bond = if self.bonded.set.is_empty() { 0.0 } else { self.bond_energy() };
        let e = &mut self.energy;
        e.initial += (self.stats.strain - e.strain) + (bond - e.bond);
        e.strain = self.stats.strain;
        e.bond = bond;
        Ok(())
    }

    /// Number of bodies (links and rigid bodies).
    pub fn body_count(&self) -> usize {
        self.bodies.len()
    }

    /// Number of rigid bodies with member spheres (clumps and sphere-surfaced bodies).
    pub fn clump_count(&self) -> usize {
        self.rigid.iter().zip(&self.bodies).filter(|(s, b)| s.is_some() && !b.members.is_empty()).count()
    }

    /// The body `id` with its load from the last force evaluation.
    pub fn body_link(&self, id: BodyId) -> Option<&BodyLink> {
        self.bodies.get(id.0 as usize)
    }

    /// Moves a body's reference point [m] (members are placed with `set_position`).
    pub fn set_body_centre(&mut self, id: BodyId, centre: Vec3) -> DemResult<()> {
        let b = self.bodies.get_mut(id.0 as usize).ok_or(DemError::UnknownId { what: "body", index: id.0 as usize })?;
        b.centre = centre;
        Ok(())
    }

    /// Sets gravity [m/s^2].
    pub fn set_gravity(&mut self, g: Vec3) {
        self.gravity = g;
        self.forces_valid = false;
    }

    /// Gravity [m/s^2].
    pub fn gravity(&self) -> Vec3 {
        self.gravity
    }

    fn invalidate(&mut self) {
        self.dirty = true;
        self.forces_valid = false;
    }

    // ----- time step ----------------------------------------------------------------------

    /// Sets a fixed time step [s], checked against the critical estimate.
    pub fn set_timestep(&mut self, dt: f64) -> DemResult<()> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(DemError::InvalidParameter { what: "time step", detail: format!("{dt} s must be positive") });
        }
        self.prepare()?;
        let (crit, sphere) = self.critical_timestep();
        if self.settings.check_timestep && dt > crit {
            return Err(DemError::TimestepTooLarge { dt, critical: crit, sphere });
        }
        self.dt = dt;
        self.auto_safety = None;
        self.forces_valid = false;
        Ok(())
    }

    /// Sets the time step to `safety` times the critical estimate and returns it [s]. The step
    /// stays automatic: it is re-estimated at every neighbour rebuild (PFC `timestep auto`).
    pub fn set_auto_timestep(&mut self, safety: f64) -> DemResult<f64> {
        if !(safety > 0.0 && safety <= 1.0) {
            return Err(DemError::InvalidParameter {
                what: "safety factor",
                detail: format!("{safety} must be in (0, 1]"),
            });
        }
        self.prepare()?;
        let (crit, _) = self.critical_timestep();
        if !crit.is_finite() {
            return Err(DemError::InvalidParameter {
                what: "time step",
                detail: "no sphere to estimate it from".into(),
            });
        }
        self.dt = safety * crit;
        self.auto_safety = Some(safety);
        self.forces_valid = false;
        Ok(self.dt)
    }

    /// Time step [s].
    pub fn dt(&self) -> f64 {
        self.dt
    }

    // ----- the step -----------------------------------------------------------------------

    fn resolve_laws(&mut self) -> DemResult<()> {
        let n = self.materials.len();
        let mut laws = Vec::with_capacity(n * n);
        for a in 0..n {
            for b in 0..n {
                laws.push(self.pair_law(MaterialId(a as u16), MaterialId(b as u16))?);
            }
        }
        self.laws = laws;
        self.alpha = self.spheres.material.iter().map(|m| self.materials[m.0 as usize].local_damping).collect();
        self.any_damping = self.alpha.iter().any(|&a| a > 0.0);
        Ok(())
    }

    fn skin(&self) -> f64 {
        self.settings.skin.unwrap_or_else(|| 0.2 * self.spheres.radius.iter().cloned().fold(0.0, f64::max))
    }

    fn rebuild(&mut self) {
        let skin = self.skin();
        let rmax = self.spheres.radius.iter().cloned().fold(0.0, f64::max);
        self.grid.build(&self.spheres.pos, 2.0 * rmax + skin);
        let n = self.spheres.len();
        let bonded = (!self.bonded.set.is_empty()).then(|| self.bonded.partners(n));
        let ctx = RebuildCtx {
            spheres: &self.spheres,
            laws: &self.laws,
            n_materials: self.materials.len(),
            skin,
            max_overlap_ratio: self.settings.max_overlap_ratio,
            bonded,
        };
        self.pairs.rebuild(&ctx, &self.grid);
        self.wall_contacts.rebuild(&ctx, &self.walls);
        self.rolling_on = crate::rolling::any_rolling(&self.pairs, &self.wall_contacts);
        if !self.rolling_on {
            // No stale moments if rolling resistance is switched on again later.
            self.pairs.rolling.clear();
            self.wall_contacts.rolling.clear();
        }
        self.spheres.pos_at_rebuild.clone_from(&self.spheres.pos);
        for w in &mut self.walls {
            w.moved = 0.0;
        }
    }

    /// Resolves laws and rebuilds the lists if the scene changed.
    fn prepare(&mut self) -> DemResult<()> {
        if self.dirty {
            self.resolve_laws()?;
            self.refresh_bond_constants(); // radii, masses or materials may have changed
            self.rebuild();
            let n = self.spheres.len();
            // A slot per sphere whether or not energy is tracked: the kicks write them in
            // their own passes when it is.
            self.scratch_g.resize(n, 0.0);
            self.scratch_l.resize(n, 0.0);
            self.wall_force_prev.resize(self.walls.len(), Vec3::zeros());
            let skin = self.skin();
            for m in &mut self.mesh_walls {
                m.set_skin(skin);
            }
            self.dirty = false;
        }
        Ok(())
    }

    /// Force stage plus the checks that must stop the step before integration.
    /// Contact forces at the current state; the shear springs and dashpots integrate over
    /// `dt` [s] (0: the forces of the stored state, for a state whose contacts this step has
    /// already integrated).
    fn force_stage(&mut self, dt: f64) -> DemResult<()> {
        self.stats = compute_forces(
            &mut self.spheres,
            &mut self.pairs,
            &mut self.wall_contacts,
            &mut self.walls,
            StepInputs {
                gravity: self.gravity,
                dt,
                want: Want {
                    energy: self.settings.track_energy,
                    force_sum: self.want_force_sum || self.settings.force_statistics,
                },
                touching: self.rolling_on,
            },
            &mut self.scratch_parts,
        );
        if self.rolling_on {
            let lists = (&mut self.pairs, &mut self.wall_contacts);
            let step = (dt, &mut self.stats);
            let touching = (self.scratch_parts.touching(), &mut self.rolling_scratch);
            crate::rolling::rolling_stage(&mut self.spheres, lists, &mut self.walls, step, touching);
        }
        self.mesh_wall_stage(dt)?;
        if let Some(p) = self.stats.bad_pair {
            let (i, j) = (self.pairs.i[p] as usize, self.pairs.j[p] as usize);
            let s = &self.spheres;
            return Err(DemError::ExcessiveOverlap {
                i,
                j,
                overlap: s.radius[i] + s.radius[j] - (s.pos[i] - s.pos[j]).norm(),
                bound: self.pairs.limit(p),
                step: self.step_count,
            });
        }
        if let Some(k) = self.stats.bad_wall {
            let sphere = self.wall_contacts.sphere[k] as usize;
            let wall = self.wall_contacts.wall[k] as usize;
            let overlap =
                self.walls[wall].hit(&self.spheres.pos[sphere], self.spheres.radius[sphere]).map_or(0.0, |h| h.dn);
            return Err(DemError::ExcessiveWallOverlap {
                sphere,
                wall,
                overlap,
                bound: self.wall_contacts.limit[k],
                step: self.step_count,
            });
        }
        Ok(())
    }

    fn accumulate_body_loads(&mut self) {
        let input = LoadInputs { spheres: &self.spheres, walls: &self.walls, gravity: self.gravity, dt: self.dt };
        crate::bodies::sum_loads(&mut self.bodies, &mut self.rigid, input, &mut self.body_scratch);
    }

    /// Sphere-mesh contacts, added after the plane/cylinder wall stage.
    fn mesh_wall_stage(&mut self, dt: f64) -> DemResult<()> {
        if self.mesh_walls.is_empty() {
            return Ok(());
        }
        let ctx = MeshStageCtx {
            laws: &self.laws,
            n_materials: self.materials.len(),
            dt,
            want: Want {
                energy: self.settings.track_energy,
                force_sum: self.want_force_sum || self.settings.force_statistics,
            },
            max_overlap_ratio: self.settings.max_overlap_ratio,
        };
        let bad = mesh_stage(&mut self.mesh_walls, &mut self.spheres, &mut self.walls, &ctx, &mut self.stats);
        if let Some(b) = bad {
            return Err(DemError::ExcessiveWallOverlap {
                sphere: b.sphere,
                wall: b.wall,
                overlap: b.overlap,
                bound: b.bound,
                step: self.step_count,
            });
        }
        Ok(())
    }

    /// Places every rigid body's members and riding meshes at the body state.
    fn sync_bodies(&mut self) {
        let scratch = &mut self.body_scratch;
        crate::bodies::place_members(&mut self.bodies, &self.rigid, &mut self.spheres, &mut self.walls, scratch);
    }

    /// Advances every rigid body by `dt` with the loads of the last force stage and moves its
    /// meshes (before contact detection); its members follow in `kick_and_drift`.
    fn advance_bodies(&mut self, dt: f64) {
        let (links, rigid, walls) = (&mut self.bodies, &mut self.rigid, &mut self.walls);
        self.body_energy = crate::bodies::advance(links, rigid, (dt, self.gravity), &mut self.body_scratch, walls);
    }

    /// Advances the world by one time step.
    pub fn step(&mut self) -> DemResult<()> {
        self.step_inner(None::<&mut NoPartner>).map(|_| ())
    }

    /// Advances the world by one time step with a partner (the coupled continuum): its
    /// `alongside` runs at once with the bodies' and spheres' move, its `between` after it,
    /// with the world, before the contacts are found. The numbers are those of the partner's
    /// two parts and then `step` in turn: a step that must first rebuild its lists (a scene
    /// change) or compute its start forces (the first step) runs both parts before it. The
    /// partner's error comes inside the world's result.
    pub fn step_with<P: StepPartner>(&mut self, partner: &mut P) -> DemResult<Result<(), P::Error>> {
        self.step_inner(Some(partner))
    }

    fn step_inner<P: StepPartner>(&mut self, mut partner: Option<&mut P>) -> DemResult<Result<(), P::Error>> {
        crate::stage_timers::step_begin();
        // A step that must rebuild its lists or find its start forces first runs the partner
        // before it, so that both see what `between` sets, as in turn.
        if (self.dirty || !self.forces_valid)
            && let Some(p) = partner.take()
        {
            let side = p.alongside().and_then(|()| p.between(self));
            if side.is_err() {
                return Ok(side);
            }
        }
        self.begin_step()?; // dt set, forces of the start state known, ledger started
        let dt = self.dt;
        // Rigid bodies move first: their members are then placed in the half kick with last
        // step's forces and the drift; the partner's own work runs beside them.
        let (drift, side) = match partner.as_deref_mut() {
            None => (self.advance_and_drift(dt), Ok(())),
            Some(p) => rayon::join(|| self.advance_and_drift(dt), || p.alongside()),
        };
        if side.is_err() {
            return Ok(side);
        }
        crate::stage_timers::stage(0);
        let wall_moved = self.move_walls(dt); // walls at the same time level as the spheres
        self.time += dt;
        self.step_count += 1;
        self.check_drift(&drift)?; // stop before bad positions reach the contact search
        if let Some(p) = partner {
            let side = p.between(self); // e.g. coupled walls placed at t + dt
            if side.is_err() {
                return Ok(side);
            }
        }
        let next_dt = self.refresh_neighbours(drift.max_disp2.sqrt(), wall_moved)?; // Verlet list, step check
        self.force_stage(dt)?; // contacts, walls, meshes: fixed-order reductions
        self.bond_stage(dt)?; // bonded pairs (left out of the pair list): bond + linear part, breaks
        self.accumulate_body_loads(); // members' contact and bond loads summed on their bodies
        self.final_kick(dt)?; // second half kick, local damping on this step's unbalanced force
        crate::stage_timers::stage(3);
        crate::stage_timers::step_end();
        if self.settings.track_energy {
            self.account_energy();
            self.check_runaway()?;
        }
        // NOTE: an automatic step changes only after the step, so the whole step used one dt.
        if let Some(d) = next_dt {
            self.dt = d;
        }
        Ok(Ok(()))
    }

    /// The bodies advanced, then the free spheres' half kick and drift with the members
    /// placed.
    fn advance_and_drift(&mut self, dt: f64) -> DriftOutcome {
        self.advance_bodies(dt);
        self.kick_and_drift(dt)
    }

    /// Computes the current state's forces now if no step has yet (the first step would), so
    /// loads such as [`World::wall_vertex_forces`] can be read before it; starts the ledger.
    pub fn prime_forces(&mut self) -> DemResult<()> {
        self.begin_step()
    }

    /// Checks the step is set and, on the first step, computes the start state's forces
    /// (the first half kick needs them) and starts the energy ledger.
    fn begin_step(&mut self) -> DemResult<()> {
        if self.dt <= 0.0 {
            return Err(DemError::InvalidParameter { what: "time step", detail: "not set (call set_timestep)".into() });
        }
        self.prepare()?;
        self.scratch_parts.invalidate_hot();
        if !self.forces_valid {
            self.sync_bodies();
            // No shear increment either: the state has not moved since the last step
            // integrated its contacts (a second increment would add a step of shear at the
            // edited velocities that no ledger term records).
            self.force_stage(0.0)?;
            self.bond_stage(0.0)?; // stored bond loads, no increment: the state has not moved
            self.accumulate_body_loads();
            self.forces_valid = true;
        }
        if self.settings.track_energy && !self.energy_started {
            self.start_energy();
        }
        Ok(())
    }

    /// First half kick and drift of the free spheres, and the members placed at their
    /// bodies' new state (gravity work tallied when tracking).
    fn kick_and_drift(&mut self, dt: f64) -> DriftOutcome {
        let energy = self.settings.track_energy;
        let step =
            DriftStep { dt, gravity: self.gravity, domain: self.settings.domain, damped: self.any_damping, energy };
        let hot = self.scratch_parts.hot_for_drift(self.spheres.len());
        let placer = self.body_scratch.placer(&self.rigid);
        kick_drift(&mut self.spheres, step, placer, &mut self.scratch_g, hot)
    }

    /// Moves walls with their prescribed velocity; returns the largest displacement of a
    /// wall since the last neighbour rebuild [m].
    fn move_walls(&mut self, dt: f64) -> f64 {
        let mut moved: f64 = 0.0;
        for w in &mut self.walls {
            if w.velocity != Vec3::zeros() {
                w.translate(w.velocity * dt);
            }
            moved = moved.max(w.moved);
        }
        moved
    }

    /// Rebuilds the Verlet list when a sphere moved more than half the skin (or a wall
    /// plus a sphere more than the skin), and at each rebuild re-estimates the critical step:
    /// returns the next automatic step, or an error when a fixed step is above it.
    fn refresh_neighbours(&mut self, disp: f64, wall_moved: f64) -> DemResult<Option<f64>> {
        let skin = self.skin();
        if 2.0 * disp < skin && disp + wall_moved < skin {
            return Ok(None);
        }
        self.rebuild();
        if let Some(safety) = self.auto_safety {
            let (crit, _) = self.critical_timestep();
            return Ok(crit.is_finite().then_some(safety * crit));
        }
        if self.settings.check_timestep {
            let (crit, sphere) = self.critical_timestep();
            if self.dt > crit {
                return Err(DemError::TimestepTooLarge { dt: self.dt, critical: crit, sphere });
            }
        }
        Ok(None)
    }

    /// Second half kick with local damping; a non-finite force stops the run naming the sphere.
    fn final_kick(&mut self, dt: f64) -> DemResult<()> {
        let flags = (self.any_damping, self.settings.track_energy);
        let bad = kick_final(&mut self.spheres, dt, &self.alpha, flags, &mut self.scratch_l);
        if bad != usize::MAX {
            return Err(DemError::NonFinite { what: "force", sphere: bad, step: self.step_count });
        }
        Ok(())
    }

    fn check_drift(&self, d: &DriftOutcome) -> DemResult<()> {
        if d.first_nonfinite != usize::MAX {
            return Err(DemError::NonFinite {
                what: "position or velocity",
                sphere: d.first_nonfinite,
                step: self.step_count,
            });
        }
        if d.first_outside != usize::MAX {
            let p = self.spheres.pos[d.first_outside];
            return Err(DemError::LeftDomain {
                sphere: d.first_outside,
                x: p.x,
                y: p.y,
                z: p.z,
                step: self.step_count,
            });
        }
        Ok(())
    }

    fn start_energy(&mut self) {
        let (kt, kr) = self.kinetic_energy();
        let bond = self.bond_energy();
        self.energy = EnergyLedger {
            kinetic_translational: kt,
            kinetic_rotational: kr,
            strain: self.stats.strain,
            bond,
            initial: kt + kr + self.stats.strain + bond,
            ..Default::default()
        };
        for (p, w) in self.wall_force_prev.iter_mut().zip(&self.walls) {
            *p = w.force;
        }
        crate::deformable::start_work(&mut self.mesh_walls);
        self.energy_started = true;
    }

    /// Restarts the energy ledger from the current state.
    pub fn reset_energy(&mut self) {
        self.energy_started = false;
        if self.forces_valid {
            self.start_energy();
        }
    }

    fn account_energy(&mut self) {
        // The bodies' part as the step's load sum recorded it (the same terms in the same
        // order as `kinetic_energy`, which it falls back to).
        let recorded = self.body_scratch.kinetic(&self.rigid, self.dt, kinetic(&self.spheres));
        let (kt, kr) = recorded.unwrap_or_else(|| self.kinetic_energy());
        // The step's bond stage summed it (`bond_energy` would give the same bits).
        let bond = if self.bonded.set.is_empty() { 0.0 } else { self.bonded.stage_strain };
        self.energy.bond = bond;
        let e = &mut self.energy;
        // Only free spheres' terms: the kicks write no member's slot (a member's term was an
        // exact zero, so the sums are those over every sphere).
        let body = &self.spheres.body;
        let free_sum = |v: &[f64]| v.iter().zip(body).filter(|&(_, &b)| b == NO_BODY).map(|(x, _)| *x).sum::<f64>();
        e.work_gravity += free_sum(&self.scratch_g) + self.body_energy.gravity_work;
        e.local_damping += free_sum(&self.scratch_l) + self.body_energy.damping;
        for (prev, w) in self.wall_force_prev.iter_mut().zip(&self.walls) {
            // Force on the spheres is minus the wall's; trapezoidal over the wall's move.
            e.work_walls -= 0.5 * (*prev + w.force).dot(&w.velocity) * self.dt;
            *prev = w.force;
        }
        e.work_deformable_walls += crate::deformable::count_work(&mut self.mesh_walls);
        e.slip += self.stats.slip;
        e.dashpot += self.stats.dash;
        e.strain = self.stats.strain;
        e.bond_breakage += self.bonded.step_breakage;
        e.kinetic_translational = kt;
        e.kinetic_rotational = kr;
    }

    fn check_runaway(&self) -> DemResult<()> {
        let e = &self.energy;
        let mech = e.kinetic() + e.strain + e.bond;
        let supplied = e.initial.abs() + e.work_gravity.abs() + e.work_walls.abs() + e.work_deformable_walls.abs();
        let bound = self.settings.runaway_factor * supplied;
        if mech > bound && mech > 1e-300 {
            return Err(DemError::RunawayEnergy { energy: mech, bound, step: self.step_count });
        }
        Ok(())
    }

    /// Runs `n` steps.
    pub fn cycle(&mut self, n: u64) -> DemResult<()> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    /// Cycles until the mean unbalanced-force ratio is below `target` (checked every 10
    /// steps) or `max_steps` were taken.
    pub fn solve_ratio(&mut self, target: f64, max_steps: u64) -> DemResult<SolveOutcome> {
        let mut steps = 0;
        let mut ratio = f64::INFINITY;
        while steps < max_steps {
            let chunk = 10.min(max_steps - steps);
            self.cycle(chunk - 1)?;
            self.want_force_sum = true;
            let r = self.step();
            self.want_force_sum = false;
            r?;
            steps += chunk;
            ratio = self.unbalanced_ratio();
            if ratio < target {
                return Ok(SolveOutcome { steps, ratio, converged: true });
            }
        }
        Ok(SolveOutcome { steps, ratio, converged: false })
    }

    // ----- queries ------------------------------------------------------------------------

    /// Simulated time [s].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        self.step_count
    }

    /// Number of spheres.
    pub fn sphere_count(&self) -> usize {
        self.spheres.len()
    }

    /// Touching sphere-sphere contacts at the last force evaluation.
    pub fn pair_contact_count(&self) -> usize {
        self.stats.pair_contacts
    }

    /// Touching sphere-wall contacts at the last force evaluation.
    pub fn wall_contact_count(&self) -> usize {
        self.stats.wall_contacts
    }

    /// Candidate pairs in the Verlet list.
    pub fn neighbour_pair_count(&self) -> usize {
        self.pairs.len()
    }

    /// Positions [m], in creation order.
    pub fn positions(&self) -> &[Vec3] {
        &self.spheres.pos
    }

    /// Velocities [m/s].
    pub fn velocities(&self) -> &[Vec3] {
        &self.spheres.vel
    }

    /// Angular velocities [rad/s].
    pub fn angular_velocities(&self) -> &[Vec3] {
        &self.spheres.omega
    }

    /// Radii [m].
    pub fn radii(&self) -> &[f64] {
        &self.spheres.radius
    }

    /// Masses [kg].
    pub fn masses(&self) -> &[f64] {
        &self.spheres.mass
    }

    /// Unbalanced forces (without local damping) [N].
    pub fn forces(&self) -> &[Vec3] {
        &self.spheres.force
    }

    /// Unbalanced moments [N m].
    pub fn torques(&self) -> &[Vec3] {
        &self.spheres.torque
    }

    /// All walls (with the force and moment of the last step).
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// Wall `id`.
    pub fn wall(&self, id: WallId) -> Option<&Wall> {
        self.walls.get(id.0 as usize)
    }

    /// Kinetic energy (translational, rotational) of free spheres and rigid bodies [J]
    /// (bodies at their stored half-step velocity, see `rigid`).
    pub fn kinetic_energy(&self) -> (f64, f64) {
        let (mut kt, mut kr) = kinetic(&self.spheres);
        for slot in self.rigid.iter().flatten() {
            let (t, r) = crate::bodies::body_kinetic(&slot.body, self.dt);
            kt += t;
            kr += r;
        }
        (kt, kr)
    }

    /// The energy ledger (kept when `settings.track_energy`).
    pub fn energy(&self) -> &EnergyLedger {
        &self.energy
    }

    /// Largest overlap at the last force evaluation [m].
    pub fn max_overlap(&self) -> f64 {
        self.stats.max_overlap
    }

    /// Mean contacts per sphere, (2 * sphere-sphere + sphere-wall) / spheres [-].
    pub fn coordination_number(&self) -> f64 {
        let n = self.spheres.len();
        if n == 0 { 0.0 } else { (2 * self.stats.pair_contacts + self.stats.wall_contacts) as f64 / n as f64 }
    }

    /// PFC mean unbalanced-force ratio: mean |unbalanced force| over free spheres and rigid
    /// bodies with a free translation (their force on the free DOFs only) divided by the mean
    /// contact force magnitude; infinite without contacts [-].
    pub fn unbalanced_ratio(&self) -> f64 {
        let s = &self.spheres;
        let (mut sum, mut count) = (0.0, 0usize);
        for i in 0..s.len() {
            if s.body[i] == NO_BODY {
                sum += s.force[i].norm();
                count += 1;
            }
        }
        // A rigid body is one item with its body load (gravity once, members and meshes) on
        // its free DOFs: a held or guided body's reaction is not an imbalance.
        for slot in self.rigid.iter().flatten() {
            let b = &slot.body;
            if b.prescribed_velocity.is_some() || b.dof.translation == [false; 3] {
                continue; // no free translation: not an item of the ratio
            }
            sum += b.free_force().norm();
            count += 1;
        }
        let nc = self.stats.pair_contacts + self.stats.wall_contacts;
        if nc == 0 || count == 0 || self.stats.sum_force == 0.0 {
            return f64::INFINITY;
        }
        (sum / count as f64) / (self.stats.sum_force / nc as f64)
    }
}

fn kinetic(s: &SphereSet) -> (f64, f64) {
    let (mut kt, mut kr) = (0.0, 0.0);
    for i in 0..s.len() {
        if s.body[i] == NO_BODY {
            kt += 0.5 * s.mass[i] * s.vel[i].dot(&s.vel[i]);
            kr += 0.5 * s.inertia[i] * s.omega[i].dot(&s.omega[i]);
        }
    }
    (kt, kr)
}
