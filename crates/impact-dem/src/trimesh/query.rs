//! Point queries on a mesh: nearest surface point (BVH branch and bound) and inside/outside by
//! the generalised winding number, for filling grains with spheres and for diagnostics.

use nalgebra::Vector3;
use std::f64::consts::PI;

use super::TriMesh;
use super::closest::closest_point_on_triangle;
use super::contact::MeshQueryScratch;

/// The nearest point of a mesh to a query point.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct NearestPoint {
    /// Nearest surface point, world frame [m].
    pub point: Vector3<f64>,
    /// Distance from the query point [m].
    pub distance: f64,
    /// Triangle holding it (lowest index on ties).
    pub triangle: u32,
}

impl TriMesh {
    /// Nearest surface point to world point `p` [m] (None for a non-finite point).
    pub fn nearest_point(&self, p: &Vector3<f64>, scratch: &mut MeshQueryScratch) -> Option<NearestPoint> {
        if !p.iter().all(|x| x.is_finite()) {
            return None;
        }
        let c = self.to_mesh_frame(p);
        let tri = |t: u32| self.triangles[t as usize].map(|i| self.vertices[i as usize]);
        let (d2, t) = self.bvh.nearest(&c, &mut scratch.stack, |t| {
            let [a, b, cc] = tri(t);
            (closest_point_on_triangle(&c, &a, &b, &cc).0 - c).norm_squared()
        })?;
        let [a, b, cc] = tri(t);
        let q = closest_point_on_triangle(&c, &a, &b, &cc).0;
        Some(NearestPoint { point: self.pose.transform_point(&q.into()).coords, distance: d2.sqrt(), triangle: t })
    }

    /// Generalised winding number of the mesh about world point `p` [-]: the summed solid
    /// angle of the triangles over 4 pi (Van Oosterom & Strackee 1983 for each triangle's
    /// solid angle; Jacobson et al. 2013). 1 inside and 0 outside a closed outward mesh,
    /// fractional near holes. O(triangles); meant for set-up, not for every step.
    pub fn winding_number(&self, p: &Vector3<f64>) -> f64 {
        let c = self.to_mesh_frame(p);
        let mut sum = 0.0;
        for t in &self.triangles {
            let [a, b, cc] = t.map(|i| self.vertices[i as usize] - c);
            let (la, lb, lc) = (a.norm(), b.norm(), cc.norm());
            let num = a.dot(&b.cross(&cc));
            let den = la * lb * lc + a.dot(&b) * lc + b.dot(&cc) * la + cc.dot(&a) * lb;
            sum += 2.0 * num.atan2(den);
        }
        sum / (4.0 * PI)
    }

    /// True when world point `p` is inside the closed mesh (winding number above 1/2).
    pub fn contains(&self, p: &Vector3<f64>) -> bool {
        self.winding_number(p) > 0.5
    }
}
