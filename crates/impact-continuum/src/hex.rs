//! 8-node hexahedron kinematics: 2x2x2 Gauss geometry (shape-function gradients, weights) and
//! the mean-dilatation (B-bar) volumetric gradients that keep nu -> 0.5 from locking.

use crate::Vec3;
use nalgebra::Matrix3;

/// Natural coordinates of the 8 nodes.
pub const NODE_XI: [[f64; 3]; 8] = [
    [-1.0, -1.0, -1.0],
    [1.0, -1.0, -1.0],
    [1.0, 1.0, -1.0],
    [-1.0, 1.0, -1.0],
    [-1.0, -1.0, 1.0],
    [1.0, -1.0, 1.0],
    [1.0, 1.0, 1.0],
    [-1.0, 1.0, 1.0],
];

const G: f64 = 0.577_350_269_189_625_8; // 1/sqrt(3)

/// Shape function values at natural point `p`.
pub fn shape(p: [f64; 3]) -> [f64; 8] {
    let mut n = [0.0; 8];
    for (a, x) in NODE_XI.iter().enumerate() {
        n[a] = 0.125 * (1.0 + x[0] * p[0]) * (1.0 + x[1] * p[1]) * (1.0 + x[2] * p[2]);
    }
    n
}

/// Natural derivatives dN_a/dxi_k at `p`.
fn shape_deriv(p: [f64; 3]) -> [[f64; 3]; 8] {
    let mut d = [[0.0; 3]; 8];
    for (a, x) in NODE_XI.iter().enumerate() {
        let f = [1.0 + x[0] * p[0], 1.0 + x[1] * p[1], 1.0 + x[2] * p[2]];
        d[a] = [0.125 * x[0] * f[1] * f[2], 0.125 * x[1] * f[0] * f[2], 0.125 * x[2] * f[0] * f[1]];
    }
    d
}

/// Gauss points (natural coordinates), index g = corner a's octant.
pub fn gauss_points() -> [[f64; 3]; 8] {
    NODE_XI.map(|x| [G * x[0], G * x[1], G * x[2]])
}

/// Geometry of one zone at its current (or reference) configuration.
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug)]
pub struct HexGeometry {
    /// Spatial gradients dN_a/dx_j at each Gauss point: grad[g][a] [1/m].
    pub grad: [[Vec3; 8]; 8],
    /// Gauss weight times Jacobian determinant at each Gauss point [m^3].
    pub wj: [f64; 8],
    /// Volume-averaged gradients (mean dilatation): bbar[a] [1/m].
    pub bbar: [Vec3; 8],
    /// Zone volume [m^3].
    pub volume: f64,
    /// Smallest Jacobian determinant over the Gauss points [m^3] (negative: inverted).
    pub min_jacobian: f64,
}

impl Default for HexGeometry {
    fn default() -> Self {
        HexGeometry {
            grad: [[Vec3::zeros(); 8]; 8],
            wj: [0.0; 8],
            bbar: [Vec3::zeros(); 8],
            volume: 0.0,
            min_jacobian: 0.0,
        }
    }
}

/// Computes the geometry of a hex with node positions `x`.
pub fn geometry(x: &[Vec3; 8], out: &mut HexGeometry) {
    let gp = gauss_points();
    let mut vol = 0.0;
    let mut bbar = [Vec3::zeros(); 8];
    let mut min_j = f64::INFINITY;
    for (g, p) in gp.iter().enumerate() {
        let dn = shape_deriv(*p);
        // J_ij = dx_i / dxi_j
        let mut j = Matrix3::zeros();
        for a in 0..8 {
            for r in 0..3 {
                for c in 0..3 {
                    j[(r, c)] += x[a][r] * dn[a][c];
                }
            }
        }
        let det = j.determinant();
        min_j = min_j.min(det);
        let inv = j.try_inverse().unwrap_or_else(Matrix3::zeros);
        for a in 0..8 {
            let d = Vec3::new(dn[a][0], dn[a][1], dn[a][2]);
            // dN/dx = J^-T dN/dxi
            let gx = inv.transpose() * d;
            out.grad[g][a] = gx;
            bbar[a] += gx * det;
        }
        out.wj[g] = det; // Gauss weights are 1 for 2x2x2
        vol += det;
    }
    let inv_v = if vol.abs() > 0.0 { 1.0 / vol } else { 0.0 };
    for b in bbar.iter_mut() {
        *b *= inv_v;
    }
    out.bbar = bbar;
    out.volume = vol;
    out.min_jacobian = min_j;
}

/// Lumped (row-sum) nodal volumes of a zone: integral of N_a over the zone [m^3].
pub fn lumped_volumes(geo: &HexGeometry) -> [f64; 8] {
    let mut m = [0.0; 8];
    for (g, p) in gauss_points().iter().enumerate() {
        let n = shape(*p);
        for a in 0..8 {
            m[a] += n[a] * geo.wj[g];
        }
    }
    m
}

/// Area of the planar-ish quad a-b-c-d (half the norm of the diagonal cross product) [m^2].
pub fn quad_area(a: &Vec3, b: &Vec3, c: &Vec3, d: &Vec3) -> f64 {
    0.5 * (c - a).cross(&(d - b)).norm()
}

/// Consistent nodal area vectors of a bilinear quad a-b-c-d: integral of N_a n dA over the
/// face (2x2 Gauss, exact for a bilinear surface) [m^2]; they sum to the face's area vector.
pub fn quad_nodal_areas(x: &[Vec3; 4]) -> [Vec3; 4] {
    const XI: [[f64; 2]; 4] = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];
    let mut out = [Vec3::zeros(); 4];
    for gp in XI {
        let (s, t) = (G * gp[0], G * gp[1]);
        let mut ds = Vec3::zeros();
        let mut dt = Vec3::zeros();
        for a in 0..4 {
            ds += x[a] * (0.25 * XI[a][0] * (1.0 + XI[a][1] * t));
            dt += x[a] * (0.25 * XI[a][1] * (1.0 + XI[a][0] * s));
        }
        let da = ds.cross(&dt);
        for a in 0..4 {
            out[a] += da * (0.25 * (1.0 + XI[a][0] * s) * (1.0 + XI[a][1] * t));
        }
    }
    out
}

/// Flanagan-Belytschko hourglass shape vectors gamma[alpha][a] of a zone with node positions
/// `x` and uniform gradients `b`: the base modes h = (eta zeta, zeta xi, xi eta, xi eta zeta)
/// at the nodes, made orthogonal to every linear field (so the patch test is untouched).
pub fn hourglass_vectors(x: &[Vec3; 8], b: &[Vec3; 8]) -> [[f64; 8]; 4] {
    let mut g = [[0.0; 8]; 4];
    for (alpha, ga) in g.iter_mut().enumerate() {
        let h: [f64; 8] = std::array::from_fn(|a| {
            let n = NODE_XI[a];
            match alpha {
                0 => n[1] * n[2],
                1 => n[2] * n[0],
                2 => n[0] * n[1],
                _ => n[0] * n[1] * n[2],
            }
        });
        let hx = (0..8).fold(Vec3::zeros(), |acc, a| acc + x[a] * h[a]);
        for a in 0..8 {
            ga[a] = h[a] - hx.dot(&b[a]);
        }
    }
    g
}

/// Volume, uniform gradients b_a = (1/V) integral of grad N_a (exact with 2x2x2 points) and the
/// smallest Jacobian, without the per-point gradients: the one-point zones' geometry.
pub fn uniform_geometry(x: &[Vec3; 8], out: &mut HexGeometry) {
    let mut vol = 0.0;
    let mut bsum = [Vec3::zeros(); 8];
    let mut min_j = f64::INFINITY;
    for p in gauss_points().iter() {
        let dn = shape_deriv(*p);
        let mut j = Matrix3::zeros();
        for a in 0..8 {
            for r in 0..3 {
                for c in 0..3 {
                    j[(r, c)] += x[a][r] * dn[a][c];
                }
            }
        }
        let det = j.determinant();
        min_j = min_j.min(det);
        // det * J^-T = cofactor matrix of J.
        let cof = Matrix3::from_columns(&[
            j.column(1).cross(&j.column(2)),
            j.column(2).cross(&j.column(0)),
            j.column(0).cross(&j.column(1)),
        ]);
        for a in 0..8 {
            bsum[a] += cof * Vec3::new(dn[a][0], dn[a][1], dn[a][2]);
        }
        vol += det;
    }
    let inv_v = if vol.abs() > 0.0 { 1.0 / vol } else { 0.0 };
    for (b, s) in out.bbar.iter_mut().zip(bsum.iter()) {
        *b = s * inv_v;
    }
    out.volume = vol;
    out.min_jacobian = min_j;
    out.wj = [vol / 8.0; 8];
}
