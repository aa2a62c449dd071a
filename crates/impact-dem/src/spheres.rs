//! The sphere set: structure-of-arrays state of every sphere (kinematics, loads, properties).

use crate::Vec3;
use crate::material::MaterialId;

/// Sentinel of `SphereSet::body` for a free sphere (not a member of a rigid body).
pub const NO_BODY: u32 = u32::MAX;

/// Index of a rigid body owning member spheres.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct BodyId(pub u32);

/// All spheres, one entry per array per sphere, in creation order (the order of every output).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Default)]
pub struct SphereSet {
    /// Centre position [m].
    pub(crate) pos: Vec<Vec3>,
    /// Velocity [m/s] (full step after `step`, half step inside the force stage).
    pub(crate) vel: Vec<Vec3>,
    /// Angular velocity [rad/s].
    pub(crate) omega: Vec<Vec3>,
    /// Unbalanced force: contacts + walls + gravity, without local damping [N].
    pub(crate) force: Vec<Vec3>,
    /// Unbalanced moment about the centre [N m].
    pub(crate) torque: Vec<Vec3>,
    /// Local damping force of the current step [N].
    pub(crate) damp_force: Vec<Vec3>,
    /// Local damping moment of the current step [N m].
    pub(crate) damp_torque: Vec<Vec3>,
    /// Radius [m].
    pub(crate) radius: Vec<f64>,
    /// Mass [kg].
    pub(crate) mass: Vec<f64>,
    /// Moment of inertia of a solid sphere 2/5 m r^2 [kg m^2].
    pub(crate) inertia: Vec<f64>,
    /// 1 / mass [1/kg].
    pub(crate) inv_mass: Vec<f64>,
    /// 1 / inertia [1/(kg m^2)].
    pub(crate) inv_inertia: Vec<f64>,
    /// Material of each sphere.
    pub(crate) material: Vec<MaterialId>,
    /// Owning rigid body or `NO_BODY`. Members are not integrated individually.
    pub(crate) body: Vec<u32>,
    /// Index of the sphere in its body's member list (`BodyLink::members`), or `NO_BODY`.
    pub(crate) member: Vec<u32>,
    /// Position at the last neighbour-list rebuild [m].
    pub(crate) pos_at_rebuild: Vec<Vec3>,
}

impl SphereSet {
    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True when there is no sphere.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    pub(crate) fn push(&mut self, pos: Vec3, vel: Vec3, radius: f64, density: f64, material: MaterialId) -> usize {
        let mass = density * 4.0 / 3.0 * std::f64::consts::PI * radius * radius * radius;
        self.pos.push(pos);
        self.vel.push(vel);
        self.omega.push(Vec3::zeros());
        self.force.push(Vec3::zeros());
        self.torque.push(Vec3::zeros());
        self.damp_force.push(Vec3::zeros());
        self.damp_torque.push(Vec3::zeros());
        self.radius.push(radius);
        self.mass.push(mass);
        self.inertia.push(0.4 * mass * radius * radius);
        self.inv_mass.push(1.0 / mass);
        self.inv_inertia.push(1.0 / (0.4 * mass * radius * radius));
        self.material.push(material);
        self.body.push(NO_BODY);
        self.member.push(NO_BODY);
        self.pos_at_rebuild.push(pos);
        self.pos.len() - 1
    }
}
