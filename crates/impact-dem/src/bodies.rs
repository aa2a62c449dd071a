//! Rigid bodies inside the `World`: clumps of member spheres and general bodies (a hammer, a
//! loading plate) that may carry member spheres and ride meshes. Owns the per-body step:
//! loads (member sums, gravity once on the body mass, riding mesh walls) -> `RigidBody::
//! advance` (central differences + splitting rotation, local damping, DOF masks, prescribed
//! velocity) -> members' and meshes' kinematics before contact detection.

use nalgebra::{Isometry3, Translation3};

use crate::Vec3;
use crate::rigid::RigidBody;
use crate::spheres::SphereSet;
use crate::walls::{Wall, WallShape};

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

    /// Places the members (`v + w x r`, spin w) and the riding meshes at the body's state.
    pub fn sync(&self, members: &[u32], s: &mut SphereSet, walls: &mut [Wall]) {
        let w = self.body.angular_velocity();
        for (&m, off) in members.iter().zip(&self.offsets) {
            let m = m as usize;
            let r = self.body.orientation * off;
            s.pos[m] = self.body.position + r;
            s.vel[m] = self.body.velocity + w.cross(&r);
            s.omega[m] = w;
        }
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
