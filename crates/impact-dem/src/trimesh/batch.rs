//! Sphere-mesh contacts for many spheres at once, in parallel, with a thread-count
//! independent result order and optional Verlet-style candidate lists.

use nalgebra::Vector3;
use rayon::prelude::*;

use super::TriMesh;
use super::contact::{MeshContact, MeshQueryScratch};

/// Spheres per parallel chunk: fixed, so the work split (and hence nothing) depends on the
/// pool size.
const CHUNK: usize = 256;

/// Reusable buffers for [`MeshContactBatch::query`]; keep one per mesh wall across steps (no
/// allocation once warm).
///
/// With `skin > 0` each chunk of spheres keeps, per sphere, the triangles within
/// `radius + skin` of where it was at the last rebuild (in the mesh frame, so a moving mesh
/// is handled); the list is rebuilt when a sphere of the chunk has moved more than `skin / 2`
/// relative to the mesh or changed radius, and all lists are rebuilt when a vertex of a
/// deformable mesh ([`TriMesh::set_deformed`]) has moved more than `skin / 2` since the lists
/// were last rebuilt for it (sphere and surface motion then add up to less than the skin).
/// Contacts are identical to a fresh query (the rule only sees triangles within the radius),
/// just cheaper. Call [`invalidate`](Self::invalidate) after changing the mesh's vertices
/// in any other way (e.g. `scale`).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Default)]
pub struct MeshContactBatch {
    chunks: Vec<ChunkBuffers>,
    /// All contacts of the last query as (sphere index, contact), spheres ascending and each
    /// sphere's contacts deepest first.
    pub contacts: Vec<(u32, MeshContact)>,
    /// Verlet skin of the candidate lists [m]; 0 (default) queries the BVH every time.
    pub skin: f64,
    /// A deformable mesh's vertices (mesh frame) when every list was last invalidated for
    /// its deformation [m].
    vertex_ref: Vec<Vector3<f64>>,
}

#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Default)]
struct ChunkBuffers {
    scratch: MeshQueryScratch,
    found: Vec<MeshContact>,
    out: Vec<(u32, MeshContact)>,
    lists: CandidateLists,
}

/// Candidate triangles of one chunk's spheres (CSR layout over the near spheres only: most
/// spheres of a chunk have none, and the per-step pass then skips them without a look).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Default)]
struct CandidateLists {
    valid: bool,
    skin: f64,
    /// Mesh-frame centre at the rebuild [m].
    centre: Vec<Vector3<f64>>,
    /// Radius at the rebuild [m].
    radius: Vec<f64>,
    /// Chunk-local indices of the spheres with candidates, ascending.
    near: Vec<u32>,
    /// Near sphere k's triangles are `tris[start[k]..start[k + 1]]`.
    start: Vec<u32>,
    tris: Vec<u32>,
}

impl CandidateLists {
    /// Whether a sphere moved more than `skin / 2` relative to the mesh or changed radius
    /// since the rebuild (a NaN centre counts as moved). No early exit: the pass over a chunk
    /// is a branch-free reduction the compiler vectorises, cheaper than stopping at the first.
    fn stale(
        &self,
        centres: &[Vector3<f64>],
        radii: &[f64],
        skin: f64,
        local: impl Fn(&Vector3<f64>) -> Vector3<f64>,
    ) -> bool {
        if !self.valid || self.skin != skin || self.centre.len() != centres.len() {
            return true;
        }
        let half2 = 0.25 * skin * skin;
        let mut moved = false;
        for ((c, &r), (c0, &r0)) in centres.iter().zip(radii).zip(self.centre.iter().zip(&self.radius)) {
            let moved2 = (local(c) - c0).norm_squared();
            moved |= !(moved2 <= half2) | (r != r0);
        }
        moved
    }
}

impl MeshContactBatch {
    /// Forget the candidate lists (after the mesh geometry changed).
    pub fn invalidate(&mut self) {
        for c in &mut self.chunks {
            c.lists.valid = false;
        }
        self.vertex_ref.clear();
    }

    /// Invalidates the lists once a vertex of a deformable `mesh` has moved more than
    /// `skin / 2` since the reference; the current vertices become the reference.
    fn track_deformation(&mut self, mesh: &TriMesh, skin: f64) {
        if !mesh.is_deformable() {
            return;
        }
        let limit = (0.5 * skin) * (0.5 * skin);
        let v = mesh.vertices();
        let moved = self.vertex_ref.len() != v.len()
            || v.iter().zip(&self.vertex_ref).any(|(a, b)| !((a - b).norm_squared() <= limit));
        if moved {
            self.invalidate();
            self.vertex_ref.extend_from_slice(v);
        }
    }

    /// Query every sphere (`centres` [m], `radii` [m], same length; extra entries of the longer
    /// slice are ignored) against `mesh`; results replace [`contacts`](Self::contacts).
    /// Without skin, spheres whose box misses the mesh's world bounds are skipped cheaply.
    /// The result is bitwise identical for any rayon pool size (fixed chunks, concatenated in
    /// order) and for any skin.
    pub fn query(&mut self, mesh: &TriMesh, centres: &[Vector3<f64>], radii: &[f64]) {
        let n = centres.len().min(radii.len());
        let nchunks = n.div_ceil(CHUNK);
        if self.chunks.len() < nchunks {
            self.chunks.resize_with(nchunks, ChunkBuffers::default);
        }
        let skin = if self.skin.is_finite() && self.skin > 0.0 { self.skin } else { 0.0 };
        if skin > 0.0 {
            self.track_deformation(mesh, skin);
        }
        let bounds = (skin == 0.0).then(|| mesh.world_bounds());
        self.chunks[..nchunks].par_iter_mut().enumerate().for_each(|(k, buf)| {
            let range = k * CHUNK..((k + 1) * CHUNK).min(n);
            buf.out.clear();
            if skin > 0.0 {
                buf.query_listed(mesh, &centres[range.clone()], &radii[range], k * CHUNK, skin);
                return;
            }
            let (lo, hi) = bounds.unwrap_or_default();
            for i in range {
                let (c, r) = (&centres[i], radii[i]);
                if (0..3).any(|a| c[a] + r < lo[a] || c[a] - r > hi[a]) {
                    continue;
                }
                buf.found.clear();
                mesh.sphere_contacts(c, r, &mut buf.scratch, &mut buf.found);
                buf.out.extend(buf.found.iter().map(|m| (i as u32, *m)));
            }
        });
        self.contacts.clear();
        for buf in &self.chunks[..nchunks] {
            self.contacts.extend_from_slice(&buf.out);
        }
    }
}

impl ChunkBuffers {
    fn query_listed(&mut self, mesh: &TriMesh, centres: &[Vector3<f64>], radii: &[f64], first: usize, skin: f64) {
        // Every sphere is checked at every step: a mesh in the world frame (the deformable
        // walls) skips the transform, which is exact then.
        let identity = mesh.pose_is_identity();
        let stale = if identity {
            self.lists.stale(centres, radii, skin, |c| *c)
        } else {
            self.lists.stale(centres, radii, skin, |c| mesh.to_mesh_frame(c))
        };
        if stale {
            self.rebuild(mesh, identity, centres, radii, skin);
        }
        let lists = &self.lists;
        let MeshQueryScratch { candidates, kept, .. } = &mut self.scratch;
        for (k, &local_index) in lists.near.iter().enumerate() {
            let i = local_index as usize;
            let tris = &lists.tris[lists.start[k] as usize..lists.start[k + 1] as usize];
            let c = if identity { centres[i] } else { mesh.to_mesh_frame(&centres[i]) };
            self.found.clear();
            mesh.contacts_among(&c, radii[i], tris, candidates, kept, &mut self.found);
            self.out.extend(self.found.iter().map(|m| ((first + i) as u32, *m)));
        }
    }

    /// New candidate lists for the chunk: per sphere the triangles within `radius + skin`
    /// (`identity`: the mesh frame is the world frame).
    fn rebuild(&mut self, mesh: &TriMesh, identity: bool, centres: &[Vector3<f64>], radii: &[f64], skin: f64) {
        let lists = &mut self.lists;
        lists.centre.clear();
        lists.radius.clear();
        lists.near.clear();
        lists.start.clear();
        lists.tris.clear();
        lists.start.push(0);
        for (k, (c, &r)) in centres.iter().zip(radii).enumerate() {
            let cl = if identity { *c } else { mesh.to_mesh_frame(c) };
            if r > 0.0 && cl.iter().all(|x| x.is_finite()) {
                let before = lists.tris.len();
                mesh.triangles_within(&cl, r + skin, &mut self.scratch, &mut lists.tris);
                if lists.tris.len() > before {
                    lists.near.push(k as u32);
                    lists.start.push(lists.tris.len() as u32);
                }
            }
            lists.centre.push(cl);
            lists.radius.push(r);
        }
        lists.skin = skin;
        lists.valid = true;
    }
}
