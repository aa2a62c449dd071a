//! Rigid bodies inside the `World`: clumps of member spheres and general bodies (a hammer, a
//! loading plate) that may carry member spheres and ride meshes. Owns the per-body step:
//! loads (member sums, gravity once on the body mass, riding mesh walls) -> `RigidBody::
//! advance` (central differences + splitting rotation, local damping, DOF masks, prescribed
//! velocity) -> members' and meshes' kinematics before contact detection. Each stage runs
//! body by body in parallel (members sphere by sphere); every body's arithmetic is the same
//! as a serial loop's, and the energy terms are summed in body order, so results do not
//! depend on the thread count. In a step the passes are fused where their data meet (the
//! advance sets each link's centre and spin; the members are placed inside the spheres'
//! first half kick, `integrate::kick_drift`; the load sum records each body's kinetic
//! energy): each parallel pass costs a fork and a join, which on two cores weighed as much
//! as the short passes themselves.

use nalgebra::{Isometry3, Translation3};
use rayon::prelude::*;

use crate::Vec3;
use crate::rigid::RigidBody;
use crate::spheres::{NO_BODY, SphereSet};
use crate::walls::{Wall, WallShape};
use crate::world::BodyLink;

/// Fewest bodies per parallel task: one body's step is a few hundred flops, so smaller
/// tasks would cost more in scheduling than they save.
const BODY_TASK: usize = 64;

/// Fewest spheres per parallel task when placing the members.
const MEMBER_TASK: usize = 1024;

/// Dynamics of one body of the World (indexed like `World::body_link`).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone)]
pub(crate) struct RigidSlot {
    /// The body (state at the time levels documented in `rigid`).
    pub body: RigidBody,
    /// Members' centres relative to the body centre, body frame [m], in member order.
    pub offsets: Vec<Vec3>,
    /// Sum of the members' sphere masses [kg] (their gravity is replaced by the body's).
    pub member_mass: f64,
    /// First moment of the members' sphere masses about the body centre, body frame [kg m]:
    /// their gravity's torque about the centre, taken out again (gravity acts at the centre
    /// of mass; a fill's overlapping spheres need not balance about the mesh's centroid).
    pub member_moment: Vec3,
    /// Walls riding on the body with the mesh frame in the body frame.
    pub meshes: Vec<(u16, Isometry3<f64>)>,
}

/// Per-step energy of all bodies.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, Default)]
pub(crate) struct BodyEnergy {
    /// Gravity work M g . dx of this step [J].
    pub gravity_work: f64,
    /// Local damping dissipation of this step [J].
    pub damping: f64,
}

impl RigidSlot {
    /// The slot of `body` with members at `offsets` (body frame [m]) of sphere masses
    /// `masses` [kg], in member order.
    pub fn new(body: RigidBody, offsets: Vec<Vec3>, masses: &[f64]) -> Self {
        let member_mass = masses.iter().sum();
        let member_moment = offsets.iter().zip(masses).fold(Vec3::zeros(), |acc, (o, &m)| acc + o * m);
        RigidSlot { body, offsets, member_mass, member_moment, meshes: Vec::new() }
    }

    /// Body pose as an isometry (centre, orientation).
    pub fn pose(&self) -> Isometry3<f64> {
        Isometry3::from_parts(Translation3::from(self.body.position), self.body.orientation)
    }

    /// Places the riding meshes at the body's pose.
    fn sync_meshes(&self, walls: &mut [Wall]) {
        for (wall, body_to_mesh) in &self.meshes {
            if let WallShape::Mesh(mesh) = &mut walls[*wall as usize].shape {
                mesh.attach_to(&self.body, body_to_mesh);
            }
        }
    }

    /// Sets the body loads from the members' summed load `(f, t)` (about the body centre,
    /// member gravity included) and the riding walls' recorded loads; gravity then acts once,
    /// on the body's mass at its centre.
    pub fn set_loads(&mut self, f: Vec3, t: Vec3, gravity: Vec3, walls: &[Wall]) {
        // Note 1 of the rigid-body notes: gravity acts once on the body mass.
        let mut force = f + gravity * (self.body.mass() - self.member_mass);
        // The members' gravity acted at their centres: remove its torque about the centre.
        let lever = self.body.orientation * self.member_moment;
        let mut torque = t - lever.cross(&gravity);
        for (wall, _) in &self.meshes {
            let w = &walls[*wall as usize];
            force += w.force;
            torque += w.torque + (w.reference_point() - self.body.position).cross(&w.force);
        }
        self.body.force = force;
        self.body.torque = torque;
    }

    /// One step of `dt` [s]; returns this body's energy terms.
    pub fn advance(&mut self, dt: f64, gravity: Vec3) -> BodyEnergy {
        let damping = self.body.advance(dt);
        BodyEnergy { gravity_work: self.body.mass() * gravity.dot(&self.body.velocity) * dt, damping }
    }
}

/// Scratch of the body stages, one entry per body (resized when bodies are added).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Default)]
pub(crate) struct BodyScratch {
    /// Each body's energy terms of this step (summed in body order).
    energy: Vec<BodyEnergy>,
    /// Each body's angular velocity, world frame [rad/s] (its members' spin).
    spin: Vec<Vec3>,
    /// Each body's kinetic energy, translational and rotational [J], as
    /// `World::kinetic_energy` takes it, recorded by the load sum of the step's force stage.
    kinetic: Vec<(f64, f64)>,
    /// The time step [s] `kinetic` was taken with (`None` before the first load sum).
    kinetic_dt: Option<f64>,
}

impl BodyScratch {
    /// `spheres` (the free spheres' kinetic energy, translational and rotational [J]) plus
    /// the bodies' added in body order, if the last load sum recorded them with the time step
    /// `dt` [s].
    pub fn kinetic(&self, rigid: &[Option<RigidSlot>], dt: f64, spheres: (f64, f64)) -> Option<(f64, f64)> {
        if self.kinetic_dt.map(f64::to_bits) != Some(dt.to_bits()) || self.kinetic.len() != rigid.len() {
            return None;
        }
        let (mut kt, mut kr) = spheres;
        for (slot, &(t, r)) in rigid.iter().zip(&self.kinetic) {
            if slot.is_some() {
                kt += t;
                kr += r;
            }
        }
        Some((kt, kr))
    }
}

/// A body's kinetic energy (translational, rotational) [J] at the spheres' time level: the
/// translation brought to the full step, v(t+dt/2) + F(t+dt)/M dt/2 on the free,
/// unprescribed DOFs; the rotation at the half step.
pub(crate) fn body_kinetic(b: &RigidBody, dt: f64) -> (f64, f64) {
    let mut v = b.velocity;
    if b.prescribed_velocity.is_none() {
        for k in 0..3 {
            if b.dof.translation[k] {
                v[k] += 0.5 * dt * b.force[k] / b.mass();
            }
        }
    }
    (0.5 * b.mass() * v.norm_squared(), b.kinetic_energy().rotational)
}

/// The inputs of the load sum that are not the bodies' own.
pub(crate) struct LoadInputs<'a> {
    /// The spheres with this step's forces.
    pub spheres: &'a SphereSet,
    /// The walls with their recorded loads.
    pub walls: &'a [Wall],
    /// Gravity [m/s^2].
    pub gravity: Vec3,
    /// The step's time step [s] (for the recorded kinetic energy).
    pub dt: f64,
}

/// Body loads from their members' summed loads and riding walls (`RigidSlot::set_loads`),
/// body by body in parallel; each body sums its members in member order, and its kinetic
/// energy at the new loads is recorded (`BodyScratch::kinetic`).
pub(crate) fn sum_loads(
    links: &mut [BodyLink],
    rigid: &mut [Option<RigidSlot>],
    input: LoadInputs<'_>,
    scratch: &mut BodyScratch,
) {
    let LoadInputs { spheres: s, walls, gravity, dt } = input;
    scratch.kinetic.resize(rigid.len(), (0.0, 0.0));
    scratch.kinetic_dt = Some(dt);
    let bodies = links.par_iter_mut().zip(rigid.par_iter_mut()).zip(scratch.kinetic.par_iter_mut());
    bodies.with_min_len(BODY_TASK).for_each(|((b, slot), ke)| {
        let (mut f, mut t) = (Vec3::zeros(), Vec3::zeros());
        for &m in &b.members {
            let m = m as usize;
            f += s.force[m];
            t += s.torque[m] + (s.pos[m] - b.centre).cross(&s.force[m]);
        }
        b.force = f;
        b.torque = t;
        if let Some(slot) = slot {
            slot.set_loads(f, t, gravity, walls);
            *ke = body_kinetic(&slot.body, dt);
        }
    });
}

/// Advances every body by `dt` [s] in parallel and takes its new centre and spin for its
/// members (`MemberPlacer`); returns the step's energy terms, summed in body order. The
/// riding meshes are placed after it; the members are not (the caller places them).
pub(crate) fn advance(
    links: &mut [BodyLink],
    rigid: &mut [Option<RigidSlot>],
    (dt, gravity): (f64, Vec3),
    scratch: &mut BodyScratch,
    walls: &mut [Wall],
) -> BodyEnergy {
    scratch.energy.resize(rigid.len(), BodyEnergy::default());
    scratch.spin.resize(rigid.len(), Vec3::zeros());
    let out = scratch.energy.par_iter_mut().zip(scratch.spin.par_iter_mut());
    let bodies = links.par_iter_mut().zip(rigid.par_iter_mut()).zip(out);
    bodies.with_min_len(BODY_TASK).for_each(|((link, slot), (e, spin))| {
        if let Some(slot) = slot {
            *e = slot.advance(dt, gravity);
            link.centre = slot.body.position;
            *spin = slot.body.angular_velocity();
        }
    });
    sync_riding_meshes(rigid, walls);
    let mut total = BodyEnergy::default();
    for (slot, e) in rigid.iter().zip(&scratch.energy) {
        if slot.is_some() {
            total.gravity_work += e.gravity_work;
            total.damping += e.damping;
        }
    }
    total
}

/// Places every rigid body's members (`x + R r`, `v + w x R r`, spin `w`) and riding meshes
/// at the body's state; members of plain links (no dynamics) are left where they are.
pub(crate) fn place_members(
    links: &mut [BodyLink],
    rigid: &[Option<RigidSlot>],
    s: &mut SphereSet,
    walls: &mut [Wall],
    scratch: &mut BodyScratch,
) {
    scratch.spin.resize(rigid.len(), Vec3::zeros());
    links.par_iter_mut().zip(rigid.par_iter()).zip(scratch.spin.par_iter_mut()).with_min_len(BODY_TASK).for_each(
        |((link, slot), spin)| {
            if let Some(slot) = slot {
                link.centre = slot.body.position;
                *spin = slot.body.angular_velocity();
            }
        },
    );
    let placer = scratch.placer(rigid);
    let SphereSet { pos, vel, omega, body, member, .. } = s;
    pos.par_iter_mut()
        .zip(vel.par_iter_mut())
        .zip(omega.par_iter_mut())
        .zip(body.par_iter().zip(member.par_iter()))
        .with_min_len(MEMBER_TASK)
        .for_each(|(((p, v), w), (&b, &k))| {
            if let Some(m) = placer.place(b, k) {
                (*p, *v, *w) = (m.pos, m.vel, m.spin);
            }
        });
    sync_riding_meshes(rigid, walls);
}

/// Places the meshes riding on bodies at their bodies' poses.
fn sync_riding_meshes(rigid: &[Option<RigidSlot>], walls: &mut [Wall]) {
    for slot in rigid.iter().flatten().filter(|slot| !slot.meshes.is_empty()) {
        slot.sync_meshes(walls);
    }
}

/// A member sphere's kinematics from its body.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy)]
pub(crate) struct MemberState {
    /// Centre [m].
    pub pos: Vec3,
    /// Velocity [m/s].
    pub vel: Vec3,
    /// Angular velocity [rad/s] (the body's).
    pub spin: Vec3,
}

/// Places member spheres at their bodies' state (the bodies' spins as the last advance or
/// `place_members` took them).
#[derive(Clone, Copy)]
pub(crate) struct MemberPlacer<'a> {
    rigid: &'a [Option<RigidSlot>],
    spin: &'a [Vec3],
}

impl BodyScratch {
    /// The placer of the members of `rigid` (after `advance` or `place_members`).
    pub fn placer<'a>(&'a self, rigid: &'a [Option<RigidSlot>]) -> MemberPlacer<'a> {
        MemberPlacer { rigid, spin: &self.spin }
    }
}

impl MemberPlacer<'_> {
    /// Member `k` of body `b`: `x + R r`, `v + w x R r`, spin `w`; `None` for a sphere of
    /// no body or of a plain link (no dynamics: left where it is).
    #[inline(always)]
    pub fn place(&self, b: u32, k: u32) -> Option<MemberState> {
        if b == NO_BODY {
            return None;
        }
        let slot = self.rigid[b as usize].as_ref()?;
        let spin = self.spin[b as usize];
        let r = slot.body.orientation * slot.offsets[k as usize];
        Some(MemberState { pos: slot.body.position + r, vel: slot.body.velocity + spin.cross(&r), spin })
    }
}
