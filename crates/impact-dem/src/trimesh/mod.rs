//! Triangle meshes for walls and grain shapes: STL/OBJ import with welding, topology checks,
//! mass properties, closest-point queries and sphere contacts on a rigidly moving mesh.

mod batch;
mod bvh;
mod closest;
mod contact;
mod io;
mod mass;
mod query;
mod topology;

pub use batch::MeshContactBatch;
pub use closest::{TriangleFeature, closest_point_on_triangle};
pub use contact::{ContactFeature, MeshContact, MeshQueryScratch};
pub use io::MeshError;
pub use query::NearestPoint;
pub use topology::TopologyError;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use std::path::Path;

use crate::rigid::{MassProperties, RigidBody};

/// Default [`TriMesh::smooth_angle`]: 10 degrees [rad].
pub const DEFAULT_SMOOTH_ANGLE: f64 = 10.0 * std::f64::consts::PI / 180.0;

/// Barycentric weights `(1 - u - v, u, v)` of the projection of `p` on the plane of
/// triangle (a, b, c), from the 2x2 normal equations; a degenerate triangle gives 1/3 each.
pub fn triangle_barycentric(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>, c: &Vector3<f64>) -> [f64; 3] {
    let (e1, e2, r) = (b - a, c - a, p - a);
    let (a11, a12, a22) = (e1.dot(&e1), e1.dot(&e2), e2.dot(&e2));
    let (b1, b2) = (e1.dot(&r), e2.dot(&r));
    let det = a11 * a22 - a12 * a12;
    if det.is_nan() || det.abs() <= f64::MIN_POSITIVE {
        return [1.0 / 3.0; 3];
    }
    let u = (a22 * b1 - a12 * b2) / det;
    let v = (a11 * b2 - a12 * b1) / det;
    [1.0 - u - v, u, v]
}

/// A triangle mesh in its own frame, placed in the world by a rigid `pose` that may move.
///
/// Vertices are welded on import; triangles are non-degenerate. Per-triangle unit normals
/// follow the vertex order (counter-clockwise = outward for closed meshes).
///
/// Contacts are two-sided: the normal always points from the nearest surface point to the
/// sphere centre, whatever the face orientation, so open meshes (a floor, a funnel) work as
/// walls. A sphere whose centre has crossed the surface is pushed out on the far side; keep
/// the time step small enough (the core's overlap bound) that this cannot happen.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct TriMesh {
    /// Where the mesh came from (file name or a label), used in error messages.
    name: String,
    /// Vertex positions, mesh frame [m].
    vertices: Vec<Vector3<f64>>,
    /// Vertex indices of each triangle.
    triangles: Vec<[u32; 3]>,
    /// Mesh-wide undirected edge id of each triangle's edge k (vertices k, k+1).
    edges: Vec<[u32; 3]>,
    /// Number of distinct edges.
    edge_count: usize,
    /// Unit normal of each triangle, mesh frame [-].
    normals: Vec<Vector3<f64>>,
    bvh: bvh::Bvh,
    /// Rigid placement: mesh-frame point p is at `pose * p` in the world [m].
    pub pose: Isometry3<f64>,
    /// Velocity of the mesh-frame origin, world frame [m/s].
    pub velocity: Vector3<f64>,
    /// Angular velocity about the mesh-frame origin, world frame [rad/s].
    pub angular_velocity: Vector3<f64>,
    /// Contacts whose normals differ by less than this angle count as one smooth region
    /// (only the deepest is kept) [rad]; default 10 degrees. See [`TriMesh::sphere_contacts`].
    pub smooth_angle: f64,
    /// Per-vertex velocities of a deformable mesh, mesh frame [m/s]; empty for a rigid mesh.
    /// When set, the surface velocity at a contact is interpolated from them (barycentric).
    vertex_velocities: Vec<Vector3<f64>>,
}

impl TriMesh {
    /// Read a `.stl` (ASCII or binary) or `.obj` file; coordinates are taken as metres (use
    /// [`scale`](Self::scale) for other units).
    pub fn read(path: impl AsRef<Path>) -> Result<TriMesh, MeshError> {
        let path = path.as_ref();
        let soup = io::read_soup(path)?;
        Ok(Self::build(path.display().to_string(), soup.vertices, soup.triangles))
    }

    /// Parse STL bytes; `name` labels errors.
    pub fn parse_stl(bytes: &[u8], name: &str) -> Result<TriMesh, MeshError> {
        let soup = io::parse_stl(bytes, name)?;
        Ok(Self::build(name.into(), soup.vertices, soup.triangles))
    }

    /// Parse Wavefront OBJ bytes; `name` labels errors.
    pub fn parse_obj(bytes: &[u8], name: &str) -> Result<TriMesh, MeshError> {
        let soup = io::parse_obj(bytes, name)?;
        Ok(Self::build(name.into(), soup.vertices, soup.triangles))
    }

    /// A mesh from vertices [m] and triangles (indices into `vertices`). Coincident vertices
    /// are welded (indices then refer to the first of them; unchanged when all differ).
    pub fn from_triangles(
        name: &str,
        vertices: Vec<Vector3<f64>>,
        triangles: Vec<[u32; 3]>,
    ) -> Result<TriMesh, MeshError> {
        if triangles.is_empty() {
            return Err(MeshError::Empty { file: name.into() });
        }
        if let Some(p) = vertices.iter().find(|p| !p.iter().all(|x| x.is_finite())) {
            return Err(MeshError::Syntax {
                file: name.into(),
                line: 0,
                message: format!("vertex {p:?} is not finite"),
            });
        }
        for (i, t) in triangles.iter().enumerate() {
            if let Some(&v) = t.iter().find(|&&v| v as usize >= vertices.len()) {
                return Err(MeshError::IndexOutOfRange {
                    file: name.into(),
                    line: i + 1,
                    index: v as i64,
                    count: vertices.len(),
                });
            }
        }
        let (vertices, map) = io::weld(&vertices);
        let triangles: Vec<[u32; 3]> = triangles.iter().map(|t| t.map(|i| map[i as usize])).collect();
        if let Some(i) = triangles.iter().position(|t| io::is_degenerate(&vertices, t)) {
            return Err(MeshError::DegenerateFace { file: name.into(), location: format!("triangle {i}") });
        }
        Ok(Self::build(name.into(), vertices, triangles))
    }

    fn build(name: String, vertices: Vec<Vector3<f64>>, triangles: Vec<[u32; 3]>) -> TriMesh {
        let (edges, edge_count) = topology::triangle_edges(&triangles);
        let mut mesh = TriMesh {
            name,
            vertices,
            triangles,
            edges,
            edge_count,
            normals: Vec::new(),
            bvh: bvh::Bvh::default(),
            pose: Isometry3::identity(),
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            smooth_angle: DEFAULT_SMOOTH_ANGLE,
            vertex_velocities: Vec::new(),
        };
        mesh.rebuild_geometry();
        mesh
    }

    fn rebuild_geometry(&mut self) {
        let v = &self.vertices;
        self.normals = self
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| v[i as usize]);
                (b - a).cross(&(c - a)).normalize()
            })
            .collect();
        let boxes: Vec<_> = self
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| v[i as usize]);
                (a.inf(&b).inf(&c), a.sup(&b).sup(&c))
            })
            .collect();
        self.bvh = bvh::Bvh::build(&boxes);
    }

    /// Moves every vertex of a deformable mesh to `positions` [m] (mesh frame, same count and
    /// order as [`vertices`](Self::vertices)) with surface `velocities` [m/s]: normals are
    /// recomputed (a triangle that collapsed keeps its last normal) and the BVH is refitted
    /// (same tree, boxes grown or shrunk to the new triangles; no allocation). Candidate lists
    /// of a [`MeshContactBatch`] over this mesh must be invalidated by the caller once the
    /// vertices moved more than a quarter of its skin. Returns false (mesh unchanged) when a
    /// length differs or a value is not finite.
    pub fn set_deformed(&mut self, positions: &[Vector3<f64>], velocities: &[Vector3<f64>]) -> bool {
        let n = self.vertices.len();
        let finite = |v: &[Vector3<f64>]| v.iter().all(|p| p.iter().all(|x| x.is_finite()));
        if positions.len() != n || velocities.len() != n || !finite(positions) || !finite(velocities) {
            return false;
        }
        self.vertices.copy_from_slice(positions);
        self.vertex_velocities.clear();
        self.vertex_velocities.extend_from_slice(velocities);
        let v = &self.vertices;
        for (t, nrm) in self.triangles.iter().zip(self.normals.iter_mut()) {
            let [a, b, c] = t.map(|i| v[i as usize]);
            let cr = (b - a).cross(&(c - a));
            let l = cr.norm();
            if l > 0.0 {
                *nrm = cr / l;
            }
        }
        let (tris, verts) = (&self.triangles, &self.vertices);
        self.bvh.refit(|t| {
            let [a, b, c] = tris[t as usize].map(|i| verts[i as usize]);
            (a.inf(&b).inf(&c), a.sup(&b).sup(&c))
        });
        true
    }

    /// True once [`set_deformed`](Self::set_deformed) gave the mesh vertex velocities.
    pub fn is_deformable(&self) -> bool {
        !self.vertex_velocities.is_empty()
    }

    /// Velocity of the surface at `point` [m] (world frame) on triangle `t` [m/s]: the rigid
    /// motion, plus for a deformable mesh the vertex velocities interpolated with the
    /// barycentric weights of the point (paper eq. 7 on a triangle).
    pub fn surface_velocity(&self, t: usize, point: &Vector3<f64>) -> Vector3<f64> {
        let rigid = self.point_velocity(point);
        if self.vertex_velocities.is_empty() {
            return rigid;
        }
        let w = self.barycentric(t, point);
        let ids = self.triangles[t];
        let local = (0..3).fold(Vector3::zeros(), |acc, k| acc + self.vertex_velocities[ids[k] as usize] * w[k]);
        rigid + self.pose.rotation * local
    }

    /// Barycentric weights of the projection of the world point `point` [m] on the plane of
    /// triangle `t` [-] (sum 1; all in [0, 1] for a point on the triangle). They share a force
    /// at the point out to the vertices keeping its resultant and its moment about any point.
    pub fn barycentric(&self, t: usize, point: &Vector3<f64>) -> [f64; 3] {
        let p = self.to_mesh_frame(point);
        let [a, b, c] = self.triangles[t].map(|i| self.vertices[i as usize]);
        triangle_barycentric(&p, &a, &b, &c)
    }

    /// Scale the vertex coordinates about the mesh-frame origin by `factor` [-] (e.g. 1e-3
    /// for a file in millimetres). Non-finite or non-positive factors are ignored.
    pub fn scale(&mut self, factor: f64) {
        if factor.is_finite() && factor > 0.0 {
            for p in &mut self.vertices {
                *p *= factor;
            }
            self.rebuild_geometry();
        }
    }

    /// Name (file or label) used in messages.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Vertex positions, mesh frame [m].
    pub fn vertices(&self) -> &[Vector3<f64>] {
        &self.vertices
    }

    /// Triangles as vertex-index triples.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Mesh-wide edge id of each triangle's edge k (vertices k, k+1), and the edge count.
    pub fn triangle_edges(&self) -> (&[[u32; 3]], usize) {
        (&self.edges, self.edge_count)
    }

    /// Unit normal of triangle `t` in the world frame [-]. Panics if `t` is out of range.
    pub fn normal(&self, t: usize) -> Vector3<f64> {
        self.pose.rotation * self.normals[t]
    }

    /// World-frame axis-aligned bounds of the mesh `(lo, hi)` [m] (for broad-phase culling).
    pub fn world_bounds(&self) -> (Vector3<f64>, Vector3<f64>) {
        let (mut lo, mut hi) = (Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY));
        for p in &self.vertices {
            let w = self.pose.transform_point(&(*p).into()).coords;
            lo = lo.inf(&w);
            hi = hi.sup(&w);
        }
        (lo, hi)
    }

    /// Vertex `i` in the world frame [m]. Panics if `i` is out of range.
    pub fn world_vertex(&self, i: usize) -> Vector3<f64> {
        self.pose.transform_point(&self.vertices[i].into()).coords
    }

    /// Check the mesh is closed, edge-manifold and consistently oriented (names the first bad
    /// edge).
    pub fn check_closed(&self) -> Result<(), TopologyError> {
        topology::check_closed(&self.vertices, &self.triangles)
    }

    /// Signed enclosed volume [m^3] (sum of signed tetrahedra; meaningful for closed meshes).
    pub fn signed_volume(&self) -> f64 {
        mass::volume_integrals(&self.vertices, &self.triangles).volume
    }

    /// Mass properties of the solid at `density` [kg/m^3], mesh frame: volume, centroid,
    /// inertia about the centroid. Fails unless the mesh is closed and outward-oriented.
    pub fn mass_properties(&self, density: f64) -> Result<MassProperties, MeshError> {
        self.check_closed().map_err(|source| MeshError::Topology { file: self.name.clone(), source })?;
        let vi = mass::volume_integrals(&self.vertices, &self.triangles);
        if vi.volume.is_nan() || vi.volume <= 0.0 {
            return Err(MeshError::NonPositiveVolume { file: self.name.clone(), volume: vi.volume });
        }
        Ok(MassProperties {
            mass: vi.volume * density,
            volume: vi.volume,
            centroid: vi.centroid,
            inertia: mass::inertia_from_covariance(&vi.covariance, density),
        })
    }

    /// Velocity of the mesh at a world point [m/s]: `v + omega x (p - origin)`.
    pub fn point_velocity(&self, point: &Vector3<f64>) -> Vector3<f64> {
        self.velocity + self.angular_velocity.cross(&(point - self.pose.translation.vector))
    }

    /// Make the mesh ride on a rigid body (a hammer or plate given by a mesh): the mesh frame
    /// sits at `body_to_mesh` in the body frame, and the mesh takes the body's pose,
    /// angular velocity and the velocity of its frame origin. Call after each body step; the
    /// reaction of a sphere contact force `f` [N] at `point` is `body.add_force_at(-f, point)`.
    pub fn attach_to(&mut self, body: &RigidBody, body_to_mesh: &Isometry3<f64>) {
        let body_pose = Isometry3::from_parts(Translation3::from(body.position), body.orientation);
        self.pose = body_pose * body_to_mesh;
        self.velocity = body.point_velocity(&self.pose.translation.vector);
        self.angular_velocity = body.angular_velocity();
    }

    /// Move the mesh rigidly over `dt` [s] with its velocity and angular velocity.
    pub fn advance(&mut self, dt: f64) {
        let t = self.pose.translation.vector + self.velocity * dt;
        let r = UnitQuaternion::from_scaled_axis(self.angular_velocity * dt) * self.pose.rotation;
        self.pose = Isometry3::from_parts(Translation3::from(t), r);
    }
}
