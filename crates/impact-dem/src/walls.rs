//! Walls: infinite planes and finite or infinite cylinders (contact inside or outside), moving
//! with a prescribed velocity, with the contact force and moment on each wall recorded.
//! Triangle-mesh walls are a variant here; their contacts live in `mesh_walls`.

use crate::Vec3;
use crate::material::MaterialId;
use crate::trimesh::TriMesh;

/// Index of a wall in the `World`.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct WallId(pub u16);

/// Geometry of a wall.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub enum WallShape {
    /// Infinite plane through `point`; spheres live on the side `normal` points to.
    Plane {
        /// A point of the plane [m].
        point: Vec3,
        /// Unit normal towards the spheres [-].
        normal: Vec3,
    },
    /// Cylinder of axis `base + t * axis`, `0 <= t <= length` (infinite if `length` is None).
    Cylinder {
        /// A point of the axis, the start of the finite cylinder [m].
        base: Vec3,
        /// Unit axis direction [-].
        axis: Vec3,
        /// Radius [m].
        radius: f64,
        /// Spheres inside (true) or outside (false).
        inside: bool,
        /// Length along the axis [m], None for infinite.
        length: Option<f64>,
    },
    /// Triangle mesh (from STL/OBJ) placed by its `pose`: static, moving with the wall's
    /// prescribed velocity, or riding on a rigid body (`World::attach_wall_to_body`). Its
    /// contacts are found by `mesh_walls`, not by the plane/cylinder lists.
    Mesh(Box<TriMesh>),
}

/// One wall with its motion and its recorded load.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct Wall {
    /// Geometry at the current time.
    pub shape: WallShape,
    /// Material used for the contact law.
    pub material: MaterialId,
    /// Prescribed translational velocity [m/s].
    pub velocity: Vec3,
    /// Total contact force exerted by the spheres on the wall at the last step [N].
    pub force: Vec3,
    /// Moment of that force about the wall's reference point (plane point, cylinder base) [N m].
    pub torque: Vec3,
    /// Accumulated displacement since the last neighbour rebuild [m].
    pub(crate) moved: f64,
}

/// Contact geometry between a sphere and a wall.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy)]
pub(crate) struct WallHit {
    /// Unit normal from the wall to the sphere centre [-].
    pub n: Vec3,
    /// Overlap, positive in compression [m].
    pub dn: f64,
}

impl Wall {
    /// Reference point of the wall [m].
    pub fn reference_point(&self) -> Vec3 {
        match &self.shape {
            WallShape::Plane { point, .. } => *point,
            WallShape::Cylinder { base, .. } => *base,
            WallShape::Mesh(m) => m.pose.translation.vector,
        }
    }

    /// Translates the wall by `d` [m].
    pub(crate) fn translate(&mut self, d: Vec3) {
        match &mut self.shape {
            WallShape::Plane { point, .. } => *point += d,
            WallShape::Cylinder { base, .. } => *base += d,
            WallShape::Mesh(m) => m.pose.translation.vector += d,
        }
        self.moved += d.norm();
    }

    /// Signed surface gap of a sphere (centre `x`, radius `r`), None if it cannot touch
    /// (outside a finite cylinder's length). Negative gap = overlap.
    #[inline(always)]
    pub(crate) fn hit(&self, x: &Vec3, r: f64) -> Option<WallHit> {
        match &self.shape {
            WallShape::Plane { point, normal } => {
                let d = (x - point).dot(normal);
                Some(WallHit { n: *normal, dn: r - d })
            }
            WallShape::Cylinder { base, axis, radius, inside, length } => {
                let rel = x - base;
                let t = rel.dot(axis);
                if let Some(l) = length {
                    if t < 0.0 || t > *l {
                        return None;
                    }
                }
                let radial = rel - axis * t;
                let rho = radial.norm();
                if rho == 0.0 {
                    // On the axis: no defined normal; only an inside wall far away can matter.
                    return if *inside {
                        None
                    } else {
                        Some(WallHit { n: axis.cross(&Vec3::x()).normalize(), dn: r + radius })
                    };
                }
                let u = radial / rho;
                if *inside {
                    Some(WallHit { n: -u, dn: r - (radius - rho) })
                } else {
                    Some(WallHit { n: u, dn: r - (rho - radius) })
                }
            }
            // Mesh contacts are handled by `mesh_walls` (several per sphere, own history).
            WallShape::Mesh(_) => None,
        }
    }
}
