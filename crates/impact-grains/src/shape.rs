//! Seeded ballast-like grain shapes: convex hulls of jittered points on an ellipsoid with
//! controlled elongation, flatness and angularity, scaled to a sieve size; and the grain
//! dimensions (long, intermediate, short) that define that size.
//!
//! Only `+ - * /` and `sqrt` enter the geometry (points on the sphere come from rejection
//! sampling, not trigonometry), so a seed gives the same bits on every IEEE-754 machine.

use impact_dem::trimesh::TriMesh;
use nalgebra::{Matrix3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{GrainError, positive};
use crate::hull::convex_hull;

/// How a ballast grain is drawn.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct GrainShapeParams {
    /// Sieve size: the intermediate principal dimension of the finished grain [m].
    pub size: f64,
    /// Range of the elongation ratio intermediate / long axis of the ellipsoid [-], in (0, 1].
    pub elongation: (f64, f64),
    /// Range of the flatness ratio short / intermediate axis of the ellipsoid [-], in (0, 1].
    pub flatness: (f64, f64),
    /// Number of points sampled on the ellipsoid (the hull keeps most of them): fewer points
    /// give larger facets and sharper edges [-], at least 8.
    pub points: usize,
    /// Angularity in [0, 1): each point is pulled toward the centre by a uniform random
    /// fraction up to this value, so some points fall inside and the faces merge into larger,
    /// flatter facets with sharper corners [-].
    pub angularity: f64,
}

impl Default for GrainShapeParams {
    /// 40 mm grains, elongation 0.6-0.9, flatness 0.6-0.9, 200 points, angularity 0.35:
    /// 150-200 triangles each.
    fn default() -> Self {
        GrainShapeParams { size: 0.040, elongation: (0.6, 0.9), flatness: (0.6, 0.9), points: 200, angularity: 0.35 }
    }
}

impl GrainShapeParams {
    fn validate(&self) -> Result<(), GrainError> {
        positive("grain size", self.size)?;
        for (what, (a, b)) in [("elongation", self.elongation), ("flatness", self.flatness)] {
            if !(a.is_finite() && b.is_finite() && 0.0 < a && a <= b && b <= 1.0) {
                return Err(GrainError::Invalid {
                    what,
                    message: format!("range must satisfy 0 < min <= max <= 1, got ({a}, {b})"),
                });
            }
        }
        if self.points < 8 {
            return Err(GrainError::Invalid {
                what: "points",
                message: format!("need at least 8, got {}", self.points),
            });
        }
        if !(self.angularity.is_finite() && (0.0..1.0).contains(&self.angularity)) {
            return Err(GrainError::Invalid {
                what: "angularity",
                message: format!("must be in [0, 1), got {}", self.angularity),
            });
        }
        Ok(())
    }
}

/// One grain from `seed`: a closed, outward-oriented convex mesh named `name`, centred on its
/// volume centroid, long/intermediate/short ellipsoid axes along x/y/z, scaled so that its
/// intermediate principal dimension ([`grain_dimensions`]) equals `params.size`.
pub fn ballast_grain(params: &GrainShapeParams, seed: u64, name: &str) -> Result<TriMesh, GrainError> {
    params.validate()?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let uniform = |rng: &mut ChaCha8Rng, (a, b): (f64, f64)| a + (b - a) * rng.random::<f64>();
    let elong = uniform(&mut rng, params.elongation);
    let flat = uniform(&mut rng, params.flatness);
    let axes = Vector3::new(1.0, elong, elong * flat);
    let mut points = Vec::with_capacity(params.points);
    while points.len() < params.points {
        let q = Vector3::new(
            2.0 * rng.random::<f64>() - 1.0,
            2.0 * rng.random::<f64>() - 1.0,
            2.0 * rng.random::<f64>() - 1.0,
        );
        let r2 = q.norm_squared();
        if !(1e-4..=1.0).contains(&r2) {
            continue;
        }
        let pull = 1.0 - params.angularity * rng.random::<f64>();
        points.push((q / r2.sqrt()).component_mul(&axes) * pull);
    }
    let (vertices, triangles) = convex_hull(&points)?;
    let mesh = TriMesh::from_triangles(name, vertices, triangles)?;
    let props = mesh.mass_properties(1.0)?;
    let dims = grain_dimensions(&mesh)?;
    let factor = params.size / dims.intermediate;
    let vertices: Vec<Vector3<f64>> = mesh.vertices().iter().map(|p| (p - props.centroid) * factor).collect();
    Ok(TriMesh::from_triangles(name, vertices, mesh.triangles().to_vec())?)
}

/// `count` grains, grain `k` (1-based) drawn from the stream seeded by `seed * 1000 + k` and
/// named `ballast_kk`.
pub fn ballast_set(params: &GrainShapeParams, seed: u64, count: usize) -> Result<Vec<TriMesh>, GrainError> {
    (1..=count)
        .map(|k| {
            let s = seed.wrapping_mul(1000).wrapping_add(k as u64);
            ballast_grain(params, s, &format!("ballast_{k:02}"))
        })
        .collect()
}

/// The three dimensions of a grain, measured along its principal axes of inertia.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct GrainDimensions {
    /// Longest extent [m].
    pub long: f64,
    /// Intermediate extent [m]: the grain's sieve size (below).
    pub intermediate: f64,
    /// Shortest extent [m].
    pub short: f64,
}

/// Extents of a closed mesh along its principal axes of inertia, sorted long >= intermediate
/// >= short [m].
///
/// NOTE: the *sieve size* of a grain is taken as its intermediate dimension: a grain passes a
/// square aperture when its intermediate dimension fits through it, whatever its length (the
/// usual proxy in sieve-analysis simulations; the aperture diagonal is ignored).
pub fn grain_dimensions(mesh: &TriMesh) -> Result<GrainDimensions, GrainError> {
    let props = mesh.mass_properties(1.0)?;
    let axes: Matrix3<f64> = props.principal()?.axes.to_rotation_matrix().into_inner();
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for p in mesh.vertices() {
        let q = axes.transpose() * (p - props.centroid);
        lo = lo.inf(&q);
        hi = hi.sup(&q);
    }
    let mut e = [hi.x - lo.x, hi.y - lo.y, hi.z - lo.z];
    e.sort_by(|a, b| b.total_cmp(a));
    Ok(GrainDimensions { long: e[0], intermediate: e[1], short: e[2] })
}
