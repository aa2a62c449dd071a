//! Closest point on a triangle to a point, with the Voronoi feature it lies on.
//!
//! Region method of Ericson (Real-Time Collision Detection, 2005, sect. 5.1.5): barycentric
//! tests decide which vertex, edge or the face interior holds the closest point.

use nalgebra::Vector3;

/// The part of a triangle a closest point lies on. Edge k joins vertices k and (k+1) % 3.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum TriangleFeature {
    /// The interior of the face.
    Face,
    /// Edge k (vertices k and (k + 1) % 3).
    Edge(u8),
    /// Vertex k.
    Vertex(u8),
}

impl TriangleFeature {
    /// Rank used to break depth ties: face before edge before vertex.
    pub(crate) fn rank(self) -> u8 {
        match self {
            TriangleFeature::Face => 0,
            TriangleFeature::Edge(_) => 1,
            TriangleFeature::Vertex(_) => 2,
        }
    }
}

/// The closest point on triangle (a, b, c) to `p` and the feature holding it.
/// The triangle must not be degenerate (meshes reject those on construction).
pub fn closest_point_on_triangle(
    p: &Vector3<f64>,
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    c: &Vector3<f64>,
) -> (Vector3<f64>, TriangleFeature) {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(&ap);
    let d2 = ac.dot(&ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (*a, TriangleFeature::Vertex(0));
    }
    let bp = p - b;
    let d3 = ab.dot(&bp);
    let d4 = ac.dot(&bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (*b, TriangleFeature::Vertex(1));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let t = d1 / (d1 - d3);
        return (a + ab * t, TriangleFeature::Edge(0));
    }
    let cp = p - c;
    let d5 = ab.dot(&cp);
    let d6 = ac.dot(&cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (*c, TriangleFeature::Vertex(2));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let t = d2 / (d2 - d6);
        return (a + ac * t, TriangleFeature::Edge(2));
    }
    let va = d3 * d6 - d5 * d4;
    let (e, f) = (d4 - d3, d5 - d6);
    if va <= 0.0 && e >= 0.0 && f >= 0.0 {
        let t = e / (e + f);
        return (b + (c - b) * t, TriangleFeature::Edge(1));
    }
    let inv = 1.0 / (va + vb + vc);
    (a + ab * (vb * inv) + ac * (vc * inv), TriangleFeature::Face)
}
