//! Deformable mesh walls: triangle surfaces whose vertices are placed from outside every step
//! (a continuum's boundary nodes), whose contacts see the surface velocity interpolated at the
//! contact point, and which report the contact forces shared out to their vertices.
//!
//! Protocol for a coupler, per DEM step (see `src/zones.rs` of the `impact` crate):
//! 1. [`World::set_wall_vertices`] with the positions the vertices have at the end of the
//!    coming step and their velocity over it;
//! 2. [`World::step`]: contacts use the new geometry and the vertex velocities;
//! 3. [`World::wall_vertex_forces`]: the forces ON the vertices from that step's contacts.
//!
//! The work of these walls on the spheres is its own ledger term
//! (`EnergyLedger::work_deformable_walls`): trapezoidal, `-1/2 (F_prev + F) . dx` per vertex,
//! the same rule the continuum applies to the forces it receives, so the two cancel.

use crate::Vec3;
use crate::error::{DemError, DemResult};
use crate::material::MaterialId;
use crate::mesh_walls::MeshWallState;
use crate::trimesh::TriMesh;
use crate::walls::{WallId, WallShape};
use crate::world::World;

/// Smooth angle of deformable walls (see `TriMesh::smooth_angle`): 30 degrees [rad]. A grain
/// pressing a dent into a soft surface sees its facets tilt; with the rigid meshes' 10 degrees
/// their normals cross the threshold back and forth, and a second contact appearing or
/// vanishing at finite overlap makes or loses energy (seen: 1 % of a grain's energy on a
/// membrane). Above it, one contact per dent, whose overlap is continuous when the deepest
/// facet changes.
pub const DEFORMABLE_SMOOTH_ANGLE: f64 = 30.0 * std::f64::consts::PI / 180.0;

/// Vertex loads and motion of one deformable wall.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Default)]
pub(crate) struct DeformableState {
    /// Forces on the vertices from the last force stage [N].
    forces: Vec<Vec3>,
    /// Vertex forces when the ledger last counted the work [N].
    forces_counted: Vec<Vec3>,
    /// Vertex displacement given by the last `set_wall_vertices` not yet counted [m].
    moved: Vec<Vec3>,
    /// Vertex positions when the contact candidate lists were last dropped [m].
    at_invalidation: Vec<Vec3>,
    /// Mass the coupler gives each vertex (its gridpoint's) [kg]; 0: not limiting the step.
    masses: Vec<f64>,
    /// Whether `forces_counted` holds forces of this wall (false until its first force stage,
    /// so a wall added to a running ledger starts its work count at its own first forces).
    counted: bool,
}

impl DeformableState {
    fn new(n: usize, positions: &[Vec3]) -> Self {
        let z = vec![Vec3::zeros(); n];
        Self {
            forces: z.clone(),
            forces_counted: z.clone(),
            moved: z,
            at_invalidation: positions.to_vec(),
            masses: vec![0.0; n],
            counted: false,
        }
    }

    pub(crate) fn clear_forces(&mut self) {
        self.forces.iter_mut().for_each(|f| *f = Vec3::zeros());
    }

    /// After a force stage: a wall that has not been counted yet starts from these forces.
    pub(crate) fn forces_done(&mut self) {
        if !self.counted {
            self.forces_counted.clone_from(&self.forces);
            self.counted = true;
        }
    }

    /// Adds `force` [N] at a point of triangle `tri` with barycentric `weights` [-].
    pub(crate) fn share(&mut self, tri: [u32; 3], weights: [f64; 3], force: Vec3) {
        for k in 0..3 {
            self.forces[tri[k] as usize] += force * weights[k];
        }
    }
}

/// Starts the deformable walls' work count at the current forces.
pub(crate) fn start_work(states: &mut [MeshWallState]) {
    for d in states.iter_mut().filter_map(|s| s.deformable.as_mut()) {
        d.forces_counted.clone_from(&d.forces);
        d.counted = true;
        d.moved.iter_mut().for_each(|m| *m = Vec3::zeros());
    }
}

/// Work done on the spheres by the deformable walls since the last call [J], in wall and
/// vertex order: the force on a sphere is minus the vertex force.
pub(crate) fn count_work(states: &mut [MeshWallState]) -> f64 {
    let mut w = 0.0;
    for d in states.iter_mut().filter_map(|s| s.deformable.as_mut()) {
        for ((f, f0), dx) in d.forces.iter().zip(d.forces_counted.iter_mut()).zip(d.moved.iter_mut()) {
            w -= 0.5 * (*f + *f0).dot(dx);
            *f0 = *f;
            *dx = Vec3::zeros();
        }
    }
    w
}

impl World {
    /// Adds a deformable triangle-mesh wall with `vertices` [m] (world frame) and `triangles`
    /// (indices into `vertices`, each vertex used once: no two may coincide, since vertex k is
    /// the coupler's node k). Contacts are two-sided, as for every mesh wall; facets within
    /// [`DEFORMABLE_SMOOTH_ANGLE`] of each other give a grain one contact.
    pub fn add_deformable_wall(
        &mut self,
        vertices: Vec<Vec3>,
        triangles: Vec<[u32; 3]>,
        material: MaterialId,
    ) -> DemResult<WallId> {
        let n = vertices.len();
        let bad = |detail: String| DemError::InvalidParameter { what: "deformable wall", detail };
        let mut mesh =
            TriMesh::from_triangles("deformable wall", vertices.clone(), triangles).map_err(|e| bad(e.to_string()))?;
        mesh.smooth_angle = DEFORMABLE_SMOOTH_ANGLE;
        if mesh.vertices().len() != n {
            return Err(bad(format!(
                "{} of its {n} vertices coincide with others; each vertex must be distinct",
                n - mesh.vertices().len()
            )));
        }
        let id = self.add_wall(WallShape::Mesh(Box::new(mesh)), material)?;
        let st = self.mesh_state_mut(id)?;
        st.deformable = Some(Box::new(DeformableState::new(n, &vertices)));
        let zeros = vec![Vec3::zeros(); n];
        self.set_wall_vertices(id, &vertices, &zeros)?;
        Ok(id)
    }

    /// Places the vertices of deformable wall `id` at `positions` [m] moving with
    /// `velocities` [m/s] (same order and count as at creation). Call before each step with
    /// the geometry of the end of that step; the displacement from the previous positions
    /// enters the work of the wall. Contact candidate lists are rebuilt once any vertex moved
    /// more than a quarter of the skin (with the spheres' half skin, nothing is missed).
    pub fn set_wall_vertices(&mut self, id: WallId, positions: &[Vec3], velocities: &[Vec3]) -> DemResult<()> {
        let w = self.check_deformable(id)?;
        let WallShape::Mesh(mesh) = &mut self.walls[w].shape else {
            unreachable!("checked to be a deformable mesh wall")
        };
        let old: &[Vec3] = mesh.vertices();
        if positions.len() != old.len() || velocities.len() != old.len() {
            return Err(DemError::InvalidParameter {
                what: "deformable wall vertices",
                detail: format!(
                    "wall {w} has {} vertices, got {} positions and {} velocities",
                    old.len(),
                    positions.len(),
                    velocities.len()
                ),
            });
        }
        let st = self.mesh_walls.iter_mut().find(|s| s.wall == id.0).expect("checked");
        let skin = st.skin();
        let d = st.deformable.as_mut().expect("checked");
        let mut far: f64 = 0.0;
        for k in 0..old.len() {
            d.moved[k] += positions[k] - old[k];
            far = far.max((positions[k] - d.at_invalidation[k]).norm());
        }
        if !mesh.set_deformed(positions, velocities) {
            return Err(DemError::InvalidParameter {
                what: "deformable wall vertices",
                detail: format!("wall {w}: a position or velocity is not finite"),
            });
        }
        // NOTE: skin / 4 for the vertices plus skin / 2 for the spheres stays within the
        // candidate lists' reach of radius + skin.
        if far.is_nan() || far > 0.25 * skin {
            d.at_invalidation.copy_from_slice(positions);
            st.invalidate_candidates();
        }
        Ok(())
    }

    /// Forces ON the vertices of deformable wall `id` from the last force stage [N]: each
    /// contact's force shared with the barycentric weights of its point, so they sum to the
    /// wall's contact force and give its moment about any point.
    pub fn wall_vertex_forces(&self, id: WallId) -> DemResult<&[Vec3]> {
        self.check_deformable(id)?;
        let st = self.mesh_walls.iter().find(|s| s.wall == id.0).expect("checked");
        Ok(&st.deformable.as_ref().expect("checked").forces)
    }

    /// Gives the vertices of deformable wall `id` the masses [kg] of the gridpoints they
    /// follow, so the critical time step also covers a contact spring on a light vertex:
    /// `sqrt(m / kn)` with m the lightest vertex of the touched triangle (the staggered
    /// exchange holds a contact force over the whole DEM step, like a sphere's). Without
    /// contacts, the stiffest linear law of the wall's material stands in, as for spheres.
    pub fn set_wall_vertex_masses(&mut self, id: WallId, masses: &[f64]) -> DemResult<()> {
        let w = self.check_deformable(id)?;
        let st = self.mesh_state_mut(id)?;
        let d = st.deformable.as_mut().expect("checked");
        if masses.len() != d.masses.len() || masses.iter().any(|m| !(m.is_finite() && *m >= 0.0)) {
            return Err(DemError::InvalidParameter {
                what: "deformable wall masses",
                detail: format!("wall {w} needs {} finite masses >= 0, got {}", d.masses.len(), masses.len()),
            });
        }
        d.masses.copy_from_slice(masses);
        Ok(())
    }

    /// Critical time step of the deformable walls' vertices [s] (infinite when no masses were
    /// given): `sqrt(m / kn)` per touching contact, m the lightest vertex of its triangle, and
    /// without contacts the lightest vertex against the stiffest linear law of the wall's
    /// material with any material.
    pub(crate) fn deformable_critical_step(&self) -> f64 {
        let mut dt = f64::INFINITY;
        for st in &self.mesh_walls {
            let Some(d) = st.deformable.as_ref() else { continue };
            let WallShape::Mesh(mesh) = &self.walls[st.wall as usize].shape else { continue };
            let lightest =
                |t: usize| mesh.triangles()[t].iter().map(|&v| d.masses[v as usize]).fold(f64::INFINITY, f64::min);
            let mut any = false;
            for (t, kn) in st.contact_triangles() {
                any = true;
                let m = lightest(t);
                if m > 0.0 && kn > 0.0 {
                    dt = dt.min((m / kn).sqrt());
                }
            }
            if any {
                continue;
            }
            let wm = self.walls[st.wall as usize].material;
            let mut kn_max: f64 = 0.0;
            let mut k = 0u16;
            while self.material(MaterialId(k)).is_some() {
                if let Ok(crate::material::PairLaw::Linear { kn, .. }) = self.pair_law(wm, MaterialId(k)) {
                    kn_max = kn_max.max(kn);
                }
                k += 1;
            }
            let m = d.masses.iter().copied().filter(|&m| m > 0.0).fold(f64::INFINITY, f64::min);
            if kn_max > 0.0 && m.is_finite() {
                dt = dt.min((m / kn_max).sqrt());
            }
        }
        dt
    }

    /// Whether wall `id` is a deformable wall.
    pub fn is_deformable_wall(&self, id: WallId) -> bool {
        self.mesh_walls.iter().any(|s| s.wall == id.0 && s.deformable.is_some())
    }

    /// The wall's index if `id` is a deformable wall, else an error naming it.
    fn check_deformable(&self, id: WallId) -> DemResult<usize> {
        if (id.0 as usize) >= self.walls.len() {
            return Err(DemError::UnknownId { what: "wall", index: id.0 as usize });
        }
        if !self.is_deformable_wall(id) {
            return Err(DemError::InvalidParameter {
                what: "deformable wall",
                detail: format!("wall {} is not a deformable wall", id.0),
            });
        }
        Ok(id.0 as usize)
    }

    /// Errors if wall `id` is deformable (its vertices are moved by the coupler, not by a
    /// velocity or a body).
    pub(crate) fn refuse_deformable(&self, id: WallId, what: &'static str) -> DemResult<()> {
        if self.is_deformable_wall(id) {
            return Err(DemError::InvalidParameter {
                what,
                detail: format!("wall {} is deformable: its vertices are set by `set_wall_vertices`", id.0),
            });
        }
        Ok(())
    }

    fn mesh_state_mut(&mut self, id: WallId) -> DemResult<&mut MeshWallState> {
        self.mesh_walls
            .iter_mut()
            .find(|s| s.wall == id.0)
            .ok_or(DemError::UnknownId { what: "mesh wall", index: id.0 as usize })
    }
}
