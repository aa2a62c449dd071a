//! The facet coupling API: shape-function weights of a contact point on a quad or triangle
//! facet, point forces shared out to the facet's nodes (sum and moment preserved), and the
//! facet velocity at a point. Implemented by the hexahedral model and by the membrane.

use crate::Vec3;
use crate::error::{ContinuumError, ContinuumResult};

/// Index of a boundary facet of a surface (a quad of the hex model, a triangle of the membrane).
pub type FacetId = usize;

/// How far outside the facet (in natural coordinates) a point may lie and still be accepted;
/// weights are then extrapolated (still summing to 1 and preserving the moment).
pub const OUTSIDE_TOLERANCE: f64 = 0.05;

/// Shape-function weights of a point on a facet.
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct FacetWeights {
    /// Node ids (the first `count` are valid).
    pub nodes: [u32; 4],
    /// Weights N_a at the point (sum 1) [-].
    pub weights: [f64; 4],
    /// 3 (triangle) or 4 (quad).
    pub count: usize,
    /// The point the weights reproduce: the projection of the asked point on the facet [m].
    pub point: Vec3,
}

/// Bilinear weights of the projection of `p` on the quad `x` (nodes counter-clockwise around
/// the outward normal), by Gauss-Newton on x(xi, eta) = sum N_a x_a. Returns the weights, the
/// natural coordinates and the projected point.
pub fn quad_weights(x: &[Vec3; 4], p: &Vec3) -> ([f64; 4], [f64; 2], Vec3) {
    const XI: [[f64; 2]; 4] = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];
    let shape = |s: f64, t: f64| XI.map(|c| 0.25 * (1.0 + c[0] * s) * (1.0 + c[1] * t));
    let (mut s, mut t) = (0.0, 0.0);
    for _ in 0..20 {
        let n = shape(s, t);
        let mut r = -p;
        let mut ds = Vec3::zeros();
        let mut dt = Vec3::zeros();
        for a in 0..4 {
            r += x[a] * n[a];
            ds += x[a] * (0.25 * XI[a][0] * (1.0 + XI[a][1] * t));
            dt += x[a] * (0.25 * XI[a][1] * (1.0 + XI[a][0] * s));
        }
        // Normal equations of the 3x2 system [ds dt] d = -r.
        let (a11, a12, a22) = (ds.dot(&ds), ds.dot(&dt), dt.dot(&dt));
        let (b1, b2) = (-ds.dot(&r), -dt.dot(&r));
        let det = a11 * a22 - a12 * a12;
        if det.abs() <= f64::MIN_POSITIVE {
            break;
        }
        let (u, w) = ((a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det);
        s += u;
        t += w;
        if u.abs() + w.abs() < 1e-14 {
            break;
        }
    }
    let n = shape(s, t);
    let q = x[0] * n[0] + x[1] * n[1] + x[2] * n[2] + x[3] * n[3];
    (n, [s, t], q)
}

/// Barycentric weights of the projection of `p` on the plane of triangle `x`, and that point.
pub fn triangle_weights(x: &[Vec3; 3], p: &Vec3) -> ([f64; 3], Vec3) {
    let e1 = x[1] - x[0];
    let e2 = x[2] - x[0];
    let r = p - x[0];
    let (a11, a12, a22) = (e1.dot(&e1), e1.dot(&e2), e2.dot(&e2));
    let (b1, b2) = (e1.dot(&r), e2.dot(&r));
    let det = a11 * a22 - a12 * a12;
    let (u, v) = if det.abs() > f64::MIN_POSITIVE {
        ((a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det)
    } else {
        (1.0 / 3.0, 1.0 / 3.0)
    };
    let w = [1.0 - u - v, u, v];
    (w, x[0] * w[0] + x[1] * w[1] + x[2] * w[2])
}

/// Checks natural coordinates against the facet's reference domain.
pub(crate) fn check_inside(facet: FacetId, p: &Vec3, outside: f64) -> ContinuumResult<()> {
    if outside > OUTSIDE_TOLERANCE || !outside.is_finite() {
        return Err(ContinuumError::PointOutsideFacet { facet, x: p.x, y: p.y, z: p.z, distance: outside });
    }
    Ok(())
}

/// Weights of `p` on quad nodes `ids` at positions `x`, with the domain check.
pub(crate) fn quad_facet_weights(
    facet: FacetId,
    ids: [u32; 4],
    x: &[Vec3; 4],
    p: &Vec3,
) -> ContinuumResult<FacetWeights> {
    let (w, st, q) = quad_weights(x, p);
    check_inside(facet, p, (st[0].abs().max(st[1].abs()) - 1.0).max(0.0))?;
    Ok(FacetWeights { nodes: ids, weights: w, count: 4, point: q })
}

/// Weights of `p` on triangle nodes `ids` at positions `x`, with the domain check.
pub(crate) fn triangle_facet_weights(
    facet: FacetId,
    ids: [u32; 3],
    x: &[Vec3; 3],
    p: &Vec3,
) -> ContinuumResult<FacetWeights> {
    let (w, q) = triangle_weights(x, p);
    let outside = w.iter().fold(0.0f64, |m, &wi| m.max(-wi));
    check_inside(facet, p, outside)?;
    Ok(FacetWeights { nodes: [ids[0], ids[1], ids[2], 0], weights: [w[0], w[1], w[2], 0.0], count: 3, point: q })
}

/// A surface that exchanges forces and velocities with discrete bodies through its facets.
/// Forces added here act during the next `step` only.
pub trait CouplingSurface {
    /// Number of facets.
    fn facet_count(&self) -> usize;
    /// Node ids of a facet (3 or 4, counter-clockwise around the outward normal).
    fn facet_nodes(&self, facet: FacetId) -> ContinuumResult<&[u32]>;
    /// Current node positions x(n) [m].
    fn node_positions(&self) -> &[Vec3];
    /// Node velocities: v(n+1/2) after a step [m/s].
    fn node_velocities(&self) -> &[Vec3];
    /// Adds a force [N] on node `node` for the next step.
    fn add_node_force(&mut self, node: usize, force: Vec3) -> ContinuumResult<()>;

    /// Shape-function weights of `point` [m] on `facet` (the point is projected on the facet).
    fn facet_weights(&self, facet: FacetId, point: &Vec3) -> ContinuumResult<FacetWeights> {
        let ids = self.facet_nodes(facet)?;
        let x = self.node_positions();
        match ids.len() {
            4 => {
                let ids4 = [ids[0], ids[1], ids[2], ids[3]];
                let xs = ids4.map(|i| x[i as usize]);
                quad_facet_weights(facet, ids4, &xs, point)
            }
            _ => {
                let ids3 = [ids[0], ids[1], ids[2]];
                let xs = ids3.map(|i| x[i as usize]);
                triangle_facet_weights(facet, ids3, &xs, point)
            }
        }
    }

    /// Outward unit normal of `facet` at the current geometry.
    fn facet_normal(&self, facet: FacetId) -> ContinuumResult<Vec3> {
        let ids = self.facet_nodes(facet)?;
        let x = self.node_positions();
        let n = if ids.len() == 4 {
            (x[ids[2] as usize] - x[ids[0] as usize]).cross(&(x[ids[3] as usize] - x[ids[1] as usize]))
        } else {
            (x[ids[1] as usize] - x[ids[0] as usize]).cross(&(x[ids[2] as usize] - x[ids[0] as usize]))
        };
        Ok(n.normalize())
    }

    /// Shares `force` [N] acting at `point` [m] on `facet` out to its nodes with the shape
    /// functions (paper eq. 8): the nodal forces sum to `force` and, for a flat facet, have the
    /// same moment about any point as `force` at the (projected) point.
    fn apply_point_force(&mut self, facet: FacetId, point: &Vec3, force: &Vec3) -> ContinuumResult<FacetWeights> {
        let w = self.facet_weights(facet, point)?;
        self.apply_weighted_force(&w, force)?;
        Ok(w)
    }

    /// Adds `force` [N] to the nodes of `w` with its weights.
    fn apply_weighted_force(&mut self, w: &FacetWeights, force: &Vec3) -> ContinuumResult<()> {
        for a in 0..w.count {
            self.add_node_force(w.nodes[a] as usize, force * w.weights[a])?;
        }
        Ok(())
    }

    /// Velocity [m/s] of the facet at `point` [m] interpolated from its nodes (paper eq. 7).
    fn facet_velocity_at(&self, facet: FacetId, point: &Vec3) -> ContinuumResult<Vec3> {
        let w = self.facet_weights(facet, point)?;
        let v = self.node_velocities();
        Ok((0..w.count).fold(Vec3::zeros(), |acc, a| acc + v[w.nodes[a] as usize] * w.weights[a]))
    }
}
