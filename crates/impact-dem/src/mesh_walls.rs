//! Contacts of spheres with triangle-mesh walls (`WallShape::Mesh`): detection through
//! `trimesh::MeshContactBatch`, the same contact laws as plane walls, and a shear history
//! matched from step to step by nearest contact point (not by triangle), so a sphere rolling
//! across triangle edges of a flat or smooth wall keeps its tangential state.

use crate::Vec3;
use crate::contact::{ContactInput, contact_force, normal_stiffness};
use crate::deformable::DeformableState;
use crate::forces::{ForceStats, Want};
use crate::material::{ContactConsts, PairLaw};
use crate::spheres::{NO_BODY, SphereSet};
use crate::trimesh::MeshContactBatch;
use crate::walls::{Wall, WallShape};

/// Persistent tangential state of one sphere-mesh contact.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy)]
pub(crate) struct MeshHistory {
    /// Sphere index.
    sphere: u32,
    /// Triangle of the contact.
    triangle: u32,
    /// Contact point on the mesh at the last step, world frame [m].
    point: Vec3,
    /// Shear state (force [N] for linear, displacement [m] for Hertz).
    shear: Vec3,
    /// Tangent normal stiffness at the current overlap [N/m] (critical time step).
    kn: f64,
    /// Tangent shear stiffness [N/m] (critical time step).
    kt: f64,
}

/// Contact state of one mesh wall.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Default)]
pub(crate) struct MeshWallState {
    /// Index of the wall in `World::walls`.
    pub wall: u16,
    /// Rigid body the mesh rides on (`NO_BODY` if static or prescribed).
    pub body: u32,
    /// Mesh frame in the body frame (for a riding mesh).
    pub body_to_mesh: nalgebra::Isometry3<f64>,
    batch: MeshContactBatch,
    /// Histories of the last step, sorted by sphere.
    hist: Vec<MeshHistory>,
    /// Histories being built this step (swapped with `hist`).
    next: Vec<MeshHistory>,
    /// Vertex forces and motion of a deformable wall (None for rigid meshes).
    pub deformable: Option<Box<DeformableState>>,
}

impl MeshWallState {
    /// Touching contacts of the last force stage: (sphere, normal stiffness [N/m], shear
    /// stiffness [N/m], contact point on the mesh [m]), in sphere order.
    pub(crate) fn contact_stiffness(&self) -> impl Iterator<Item = (usize, f64, f64, Vec3)> + '_ {
        self.hist.iter().map(|h| (h.sphere as usize, h.kn, h.kt, h.point))
    }

    /// Touching contacts of the last force stage: (triangle, normal stiffness [N/m]).
    pub(crate) fn contact_triangles(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.hist.iter().map(|h| (h.triangle as usize, h.kn))
    }

    /// Sets the candidate-list skin [m] (the world's Verlet skin).
    pub(crate) fn set_skin(&mut self, skin: f64) {
        if self.batch.skin != skin {
            self.batch.skin = skin;
            self.batch.invalidate();
        }
    }

    /// State of wall `wall`; `skin` [m] sizes the candidate lists of the batch query.
    pub(crate) fn new(wall: u16, skin: f64) -> Self {
        let mut batch = MeshContactBatch::default();
        batch.skin = skin;
        Self {
            wall,
            body: NO_BODY,
            body_to_mesh: nalgebra::Isometry3::identity(),
            batch,
            hist: Vec::new(),
            next: Vec::new(),
            deformable: None,
        }
    }

    /// Verlet skin of the candidate lists [m].
    pub(crate) fn skin(&self) -> f64 {
        self.batch.skin
    }

    /// Drops the candidate lists (the mesh moved relative to where they were built).
    pub(crate) fn invalidate_candidates(&mut self) {
        self.batch.invalidate();
    }
}

/// What the mesh stage reads besides the spheres and walls.
pub(crate) struct MeshStageCtx<'a> {
    /// Resolved laws, row-major by material pair.
    pub laws: &'a [PairLaw],
    /// Number of materials (row length of `laws`).
    pub n_materials: usize,
    /// Time step [s].
    pub dt: f64,
    /// Optional statistics.
    pub want: Want,
    /// Largest overlap as a fraction of the sphere radius [-].
    pub max_overlap_ratio: f64,
}

/// First mesh contact above its overlap bound.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy)]
pub(crate) struct MeshOverlap {
    pub sphere: usize,
    pub wall: usize,
    pub overlap: f64,
    pub bound: f64,
}

/// Adds every sphere-mesh contact force to the spheres and the walls, serially in (wall,
/// sphere, contact) order (the batch's order does not depend on the thread count).
pub(crate) fn mesh_stage(
    states: &mut [MeshWallState],
    s: &mut SphereSet,
    walls: &mut [Wall],
    ctx: &MeshStageCtx,
    stats: &mut ForceStats,
) -> Option<MeshOverlap> {
    let mut bad = None;
    for st in states.iter_mut() {
        let w = st.wall as usize;
        let wall = &mut walls[w];
        let (material, velocity) = (wall.material, wall.velocity);
        let WallShape::Mesh(mesh) = &mut wall.shape else {
            continue;
        };
        if st.body == NO_BODY {
            // A prescribed wall translates; its surface velocity is the wall's.
            mesh.velocity = velocity;
            mesh.angular_velocity = Vec3::zeros();
        }
        st.batch.query(mesh, &s.pos, &s.radius);
        let reference = mesh.pose.translation.vector;
        st.next.clear();
        if let Some(d) = st.deformable.as_mut() {
            d.clear_forces();
        }
        let mut o = 0;
        let (mut fw, mut tw) = (Vec3::zeros(), Vec3::zeros());
        for (sphere, c) in &st.batch.contacts {
            let i = *sphere as usize;
            if st.body != NO_BODY && s.body[i] == st.body {
                continue; // the body's own members do not touch its surface
            }
            if c.overlap.is_nan() || c.overlap <= 0.0 {
                continue;
            }
            while o < st.hist.len() && st.hist[o].sphere < *sphere {
                o += 1;
            }
            // Note 2 of the rigid-body notes: nearest previous contact point of the same
            // sphere on this wall, within the sphere radius, carries the shear state.
            let mut shear = Vec3::zeros();
            let mut best = s.radius[i] * s.radius[i];
            let mut j = o;
            while j < st.hist.len() && st.hist[j].sphere == *sphere {
                let d2 = (st.hist[j].point - c.point).norm_squared();
                if d2 < best {
                    best = d2;
                    shear = st.hist[j].shear;
                }
                j += 1;
            }
            let law = &ctx.laws[s.material[i].0 as usize * ctx.n_materials + material.0 as usize];
            let consts = ContactConsts::new(law, s.radius[i], s.mass[i]);
            let cri = s.radius[i] - 0.5 * c.overlap;
            let inp = ContactInput { n: c.normal, dn: c.overlap, vr: s.vel[i] - c.velocity, wr: s.omega[i] * cri };
            let out = contact_force(&consts, &inp, &mut shear, ctx.dt);
            st.next.push(MeshHistory {
                sphere: *sphere,
                triangle: c.triangle,
                point: c.point,
                shear,
                kn: normal_stiffness(&consts, c.overlap),
                kt: if consts.kind == 1 { consts.c_kt * c.overlap.sqrt() } else { consts.c_kt },
            });
            s.force[i] += out.f;
            s.torque[i] += out.tor * (-cri);
            let cp = s.pos[i] - c.normal * cri;
            fw -= out.f;
            tw -= (cp - reference).cross(&out.f);
            if let Some(d) = st.deformable.as_mut() {
                // NOTE: shared at the surface point with barycentric weights, so the vertex
                // forces sum to the contact force and carry its moment about any point.
                let t = c.triangle as usize;
                d.share(mesh.triangles()[t], mesh.barycentric(t, &c.point), -out.f);
            }
            stats.wall_contacts += 1;
            if ctx.want.energy {
                stats.slip += out.slip;
                stats.dash += out.dash;
                stats.strain += out.strain;
            }
            if ctx.want.force_sum {
                stats.sum_force += out.f.norm();
            }
            stats.max_overlap = stats.max_overlap.max(c.overlap);
            let bound = ctx.max_overlap_ratio * s.radius[i];
            if c.overlap > bound && bad.is_none() {
                bad = Some(MeshOverlap { sphere: i, wall: w, overlap: c.overlap, bound });
            }
        }
        wall.force += fw;
        wall.torque += tw;
        if let Some(d) = st.deformable.as_mut() {
            d.forces_done();
        }
        std::mem::swap(&mut st.hist, &mut st.next);
    }
    bad
}
