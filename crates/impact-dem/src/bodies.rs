//! Rigid bodies inside the `World`: clumps of member spheres and general bodies (a hammer, a
//! loading plate) that may carry member spheres and ride meshes. Owns the per-body step:
//! loads (member sums, gravity once on the body mass, riding mesh walls) -> `RigidBody::
//! advance` (central differences + splitting rotation, local damping, DOF masks, prescribed
//! velocity) -> members' and meshes' kinematics before contact detection. Each stage runs
//! body by body in parallel (members sphere by sphere); every body's arithmetic is the same
//! as a serial loop's, and the energy terms are summed in body order, so results do not
//! depend on the thread count.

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
#[derive(Debug, Clone)]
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
#[derive(Debug, Clone, Copy, Default)]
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
#[derive(Debug, Clone, Default)]
pub(crate) struct BodyScratch {
    /// Each body's energy terms of this step (summed in body order).
    energy: Vec<BodyEnergy>,
    /// Each body's angular velocity, world frame [rad/s] (its members' spin).
    spin: Vec<Vec3>,
}

/// Body loads from their members' summed loads and riding walls (`RigidSlot::set_loads`),
/// body by body in parallel; each body sums its members in member order.
pub(crate) fn sum_loads(
    links: &mut [BodyLink],
    rigid: &mut [Option<RigidSlot>],
    s: &SphereSet,
    walls: &[Wall],
    gravity: Vec3,
) {
    links.par_iter_mut().zip(rigid.par_iter_mut()).with_min_len(BODY_TASK).for_each(|(b, slot)| {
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
        }
    });
}

/// Advances every body by `dt` [s] in parallel; returns the step's energy terms, summed in
/// body order.
pub(crate) fn advance(
    rigid: &mut [Option<RigidSlot>],
    dt: f64,
    gravity: Vec3,
    scratch: &mut BodyScratch,
) -> BodyEnergy {
    scratch.energy.resize(rigid.len(), BodyEnergy::default());
    rigid.par_iter_mut().zip(scratch.energy.par_iter_mut()).with_min_len(BODY_TASK).for_each(|(slot, e)| {
        if let Some(slot) = slot {
            *e = slot.advance(dt, gravity);
        }
    });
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
    let spin = &scratch.spin;
    let SphereSet { pos, vel, omega, body, member, .. } = s;
    pos.par_iter_mut()
        .zip(vel.par_iter_mut())
        .zip(omega.par_iter_mut())
        .zip(body.par_iter().zip(member.par_iter()))
        .with_min_len(MEMBER_TASK)
        .for_each(|(((p, v), w), (&b, &k))| {
            if b == NO_BODY {
                return;
            }
            let Some(slot) = &rigid[b as usize] else { return };
            let r = slot.body.orientation * slot.offsets[k as usize];
            *p = slot.body.position + r;
            *v = slot.body.velocity + spin[b as usize].cross(&r);
            *w = spin[b as usize];
        });
    for slot in rigid.iter().flatten().filter(|slot| !slot.meshes.is_empty()) {
        slot.sync_meshes(walls);
    }
}
