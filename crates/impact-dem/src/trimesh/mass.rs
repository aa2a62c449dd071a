//! Volume, centroid and inertia of a closed triangle mesh by the divergence theorem: a sum of
//! signed tetrahedra from a reference point to each face.

use nalgebra::{Matrix3, Vector3};

/// Unit-density volume integrals of a closed mesh.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub(crate) struct VolumeIntegrals {
    /// Signed volume [m^3] (positive for outward-oriented faces).
    pub volume: f64,
    /// Centroid [m].
    pub centroid: Vector3<f64>,
    /// Second moment about the centroid, `integral of x x^T dV` [m^5].
    pub covariance: Matrix3<f64>,
}

/// Signed-tetrahedra integrals. For the tetrahedron (o, a, b, c) with `d = a . (b x c)`
/// (relative to o): volume d/6, first moment d/24 (a + b + c), second moment
/// d/120 (a a^T + b b^T + c c^T + s s^T) with s = a + b + c (Tonon 2004, J. Math. Stat. 1).
/// The reference o is the bounding-box centre, which keeps the sums well conditioned.
pub(crate) fn volume_integrals(vertices: &[Vector3<f64>], triangles: &[[u32; 3]]) -> VolumeIntegrals {
    let (mut lo, mut hi) = (Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY));
    for p in vertices {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let o = (lo + hi) * 0.5;
    let mut vol6 = 0.0;
    let mut first24 = Vector3::zeros();
    let mut second120 = Matrix3::zeros();
    for t in triangles {
        let [a, b, c] = t.map(|i| vertices[i as usize] - o);
        let d = a.dot(&b.cross(&c));
        let s = a + b + c;
        vol6 += d;
        first24 += s * d;
        second120 += (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose()) * d;
    }
    let volume = vol6 / 6.0;
    let rel_centroid = first24 / 24.0 / volume;
    let covariance = second120 / 120.0 - rel_centroid * rel_centroid.transpose() * volume;
    VolumeIntegrals { volume, centroid: rel_centroid + o, covariance }
}

/// Inertia tensor [kg m^2] from the second moment about the centroid at `density` [kg/m^3]:
/// I = rho (tr(C) 1 - C).
pub(crate) fn inertia_from_covariance(c: &Matrix3<f64>, density: f64) -> Matrix3<f64> {
    (Matrix3::identity() * c.trace() - c) * density
}
