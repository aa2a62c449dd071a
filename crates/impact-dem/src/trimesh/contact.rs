//! Sphere-mesh contact detection with the rule that keeps one contact per flat or convex
//! region.
//!
//! Rule: every triangle whose closest point lies within the radius gives a candidate (point q,
//! feature, normal n from q to the centre, overlap r - |c - q|). Candidates are processed
//! deepest first (ties: face before edge before vertex, then triangle index); a candidate is
//! DROPPED when
//! (a) shared feature: it is an edge or vertex contact and that edge or vertex belongs to the
//!     triangle of a deeper candidate (kept or dropped) -- its point lies on an already
//!     counted face; or
//! (b) same smooth region: its normal is within [`TriMesh::smooth_angle`] of a kept contact's,
//!     `n . n_k >= cos(smooth_angle)` (default 10 degrees).
//!
//! Why (a) suffices for flat and convex regions: an edge/vertex closest point of triangle C
//! is shared with a neighbour D (unless it is on the mesh boundary), and D's own closest point
//! is at least as close, so D comes first and C is dropped. Only an edge or vertex that is
//! itself the nearest feature among the triangles sharing it (a convex edge or corner) or a
//! boundary rim survives. Consequences:
//! - a sphere on a flat or convex region of any number of triangles gets one contact;
//! - a convex edge or vertex is counted once;
//! - a sphere resting on a floor against a step's edge, or in a concave corner sharper than
//!   `smooth_angle`, keeps every genuine contact (floor and edge, floor and wall);
//! - a finely faceted concave wall (a meshed cylinder seen from inside) gives one contact,
//!   not one per facet: the facets' face contacts merge by (b), their edges by (a);
//! - the far face of a plate thinner than the radius has the same normal: merged by (b).
//!
//! (a) needs shared vertex indices: meshes are welded on construction.

use nalgebra::Vector3;

use super::TriMesh;
use super::closest::{TriangleFeature, closest_point_on_triangle};

/// Which mesh feature a contact is on.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactFeature {
    /// The interior of triangle `triangle`.
    Face,
    /// Edge with this mesh-wide edge id (see [`TriMesh::triangle_edges`]).
    Edge(u32),
    /// Vertex with this index.
    Vertex(u32),
}

/// One sphere-mesh contact, world frame.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct MeshContact {
    /// Triangle that produced the contact.
    pub triangle: u32,
    /// Feature the contact point lies on.
    pub feature: ContactFeature,
    /// Contact point on the mesh surface [m].
    pub point: Vector3<f64>,
    /// Unit normal from the mesh toward the sphere centre [-].
    pub normal: Vector3<f64>,
    /// Overlap `radius - distance` (> 0) [m].
    pub overlap: f64,
    /// Velocity of the mesh at the contact point [m/s].
    pub velocity: Vector3<f64>,
}

/// Reusable buffers for mesh queries (one per thread; no allocation once warm).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Default)]
pub struct MeshQueryScratch {
    pub(crate) stack: Vec<u32>,
    pub(crate) triangles: Vec<u32>,
    pub(crate) candidates: Vec<Candidate>,
    pub(crate) kept: Vec<usize>,
}

#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy)]
pub(crate) struct Candidate {
    triangle: u32,
    feature: TriangleFeature,
    point: Vector3<f64>,
    normal: Vector3<f64>,
    overlap: f64,
}

impl TriMesh {
    /// Append to `out` the contacts of a sphere (world centre [m], radius [m]) with the mesh,
    /// one per flat/convex region (rule in the module docs), deepest first; returns how many
    /// were appended. Deterministic and allocation-free once `scratch` and `out` are warm.
    pub fn sphere_contacts(
        &self,
        centre: &Vector3<f64>,
        radius: f64,
        scratch: &mut MeshQueryScratch,
        out: &mut Vec<MeshContact>,
    ) -> usize {
        if radius.is_nan() || radius <= 0.0 || !centre.iter().all(|x| x.is_finite()) {
            return 0;
        }
        let c = self.pose.inverse_transform_point(&(*centre).into()).coords;
        let r = Vector3::repeat(radius);
        scratch.triangles.clear();
        self.bvh.query(&(c - r), &(c + r), &mut scratch.stack, &mut scratch.triangles);
        let MeshQueryScratch { triangles, candidates, kept, .. } = scratch;
        self.contacts_among(&c, radius, triangles, candidates, kept, out)
    }

    /// Whether the mesh frame is the world frame (no translation, no rotation).
    pub(crate) fn pose_is_identity(&self) -> bool {
        self.pose.translation.vector == Vector3::zeros()
            && self.pose.rotation.coords == nalgebra::Vector4::new(0.0, 0.0, 0.0, 1.0)
    }

    /// Mesh-frame centre of a world point [m].
    pub(crate) fn to_mesh_frame(&self, world: &Vector3<f64>) -> Vector3<f64> {
        self.pose.inverse_transform_point(&(*world).into()).coords
    }

    /// Append to `out` the triangles whose distance to the mesh-frame point `c` is at most
    /// `reach` [m] (BVH query, then exact closest-point filter), in BVH order.
    pub(crate) fn triangles_within(
        &self,
        c: &Vector3<f64>,
        reach: f64,
        scratch: &mut MeshQueryScratch,
        out: &mut Vec<u32>,
    ) {
        let r = Vector3::repeat(reach);
        scratch.triangles.clear();
        self.bvh.query(&(c - r), &(c + r), &mut scratch.stack, &mut scratch.triangles);
        let reach2 = reach * reach;
        out.extend(scratch.triangles.iter().copied().filter(|&t| {
            let [a, b, cc] = self.triangles[t as usize].map(|i| self.vertices[i as usize]);
            (closest_point_on_triangle(c, &a, &b, &cc).0 - c).norm_squared() <= reach2
        }));
    }

    /// The contact rule over a candidate triangle list (any superset of the triangles within
    /// `radius` gives the same result): mesh-frame centre `c` [m].
    pub(crate) fn contacts_among(
        &self,
        c: &Vector3<f64>,
        radius: f64,
        triangles: &[u32],
        candidates: &mut Vec<Candidate>,
        kept: &mut Vec<usize>,
        out: &mut Vec<MeshContact>,
    ) -> usize {
        let c = *c;
        candidates.clear();
        let r2 = radius * radius;
        for &t in triangles {
            let [a, b, cc] = self.triangles[t as usize].map(|i| self.vertices[i as usize]);
            // The distance to the triangle's plane bounds the distance to the triangle from
            // below: most candidates of a skin list are rejected here, before the closest
            // point.
            let plane = (c - a).dot(&self.normals[t as usize]);
            if plane * plane >= r2 {
                continue;
            }
            let (q, feature) = closest_point_on_triangle(&c, &a, &b, &cc);
            let d = c - q;
            let d2 = d.norm_squared();
            if d2 >= r2 {
                continue;
            }
            let dist = d2.sqrt();
            // A centre exactly on the surface has no direction: use the face normal.
            let normal = if dist > 1e-12 * radius { d / dist } else { self.normals[t as usize] };
            candidates.push(Candidate { triangle: t, feature, point: q, normal, overlap: radius - dist });
        }
        candidates.sort_unstable_by(|x, y| {
            y.overlap
                .total_cmp(&x.overlap)
                .then(x.feature.rank().cmp(&y.feature.rank()))
                .then(x.triangle.cmp(&y.triangle))
        });
        let cos_smooth = self.smooth_angle.cos();
        kept.clear();
        for (i, cand) in candidates.iter().enumerate() {
            let cands = &candidates;
            // NOTE: (a) looks at ALL deeper candidates, dropped ones included: the chain of
            // neighbours towards the nearest point is what removes far edges.
            let shared = match cand.feature {
                TriangleFeature::Face => false,
                TriangleFeature::Edge(k) => {
                    let e = self.edges[cand.triangle as usize][k as usize];
                    cands[..i].iter().any(|d| self.edges[d.triangle as usize].contains(&e))
                }
                TriangleFeature::Vertex(k) => {
                    let v = self.triangles[cand.triangle as usize][k as usize];
                    cands[..i].iter().any(|d| self.triangles[d.triangle as usize].contains(&v))
                }
            };
            if shared {
                continue;
            }
            let same_region = kept.iter().any(|&k| cands[k].normal.dot(&cand.normal) >= cos_smooth);
            if same_region {
                continue;
            }
            kept.push(i);
            let point = self.pose.transform_point(&cand.point.into()).coords;
            out.push(MeshContact {
                triangle: cand.triangle,
                feature: self.contact_feature(cand.triangle, cand.feature),
                point,
                normal: self.pose.rotation * cand.normal,
                overlap: cand.overlap,
                velocity: self.surface_velocity(cand.triangle as usize, &point),
            });
        }
        kept.len()
    }

    fn contact_feature(&self, t: u32, f: TriangleFeature) -> ContactFeature {
        match f {
            TriangleFeature::Face => ContactFeature::Face,
            TriangleFeature::Edge(k) => ContactFeature::Edge(self.edges[t as usize][k as usize]),
            TriangleFeature::Vertex(k) => ContactFeature::Vertex(self.triangles[t as usize][k as usize]),
        }
    }
}
