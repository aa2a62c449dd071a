//! Symmetric 3x3 tensors in Voigt-like storage (xx, yy, zz, xy, yz, zx) for stress and strain.

use nalgebra::Matrix3;

/// A symmetric 3x3 tensor stored as [xx, yy, zz, xy, yz, zx] (tensor, not engineering, shear).
/// Used for stress [Pa] and strain [-]; sign convention: tension positive.
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, Default, PartialEq)]
pub struct Sym3(pub [f64; 6]);

impl Sym3 {
    /// The zero tensor.
    pub const ZERO: Sym3 = Sym3([0.0; 6]);

    /// An isotropic tensor `s I`.
    pub fn iso(s: f64) -> Sym3 {
        Sym3([s, s, s, 0.0, 0.0, 0.0])
    }

    /// Trace.
    pub fn trace(&self) -> f64 {
        self.0[0] + self.0[1] + self.0[2]
    }

    /// Mean (trace / 3).
    pub fn mean(&self) -> f64 {
        self.trace() / 3.0
    }

    /// Deviatoric part.
    pub fn dev(&self) -> Sym3 {
        let m = self.mean();
        let a = self.0;
        Sym3([a[0] - m, a[1] - m, a[2] - m, a[3], a[4], a[5]])
    }

    /// Full contraction `a : b` (shear terms counted twice).
    pub fn ddot(&self, b: &Sym3) -> f64 {
        let (a, b) = (self.0, b.0);
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + 2.0 * (a[3] * b[3] + a[4] * b[4] + a[5] * b[5])
    }

    /// `self + s * b`.
    pub fn add_scaled(&self, b: &Sym3, s: f64) -> Sym3 {
        let mut r = self.0;
        for (ri, bi) in r.iter_mut().zip(b.0.iter()) {
            *ri += s * bi;
        }
        Sym3(r)
    }

    /// `s * self`.
    pub fn scale(&self, s: f64) -> Sym3 {
        Sym3(self.0.map(|x| x * s))
    }

    /// Dense matrix form.
    pub fn to_matrix(&self) -> Matrix3<f64> {
        let a = self.0;
        Matrix3::new(a[0], a[3], a[5], a[3], a[1], a[4], a[5], a[4], a[2])
    }

    /// From a dense matrix (its symmetric part).
    pub fn from_matrix(m: &Matrix3<f64>) -> Sym3 {
        Sym3([
            m[(0, 0)],
            m[(1, 1)],
            m[(2, 2)],
            0.5 * (m[(0, 1)] + m[(1, 0)]),
            0.5 * (m[(1, 2)] + m[(2, 1)]),
            0.5 * (m[(0, 2)] + m[(2, 0)]),
        ])
    }

    /// Isotropic elastic response `C : e = K tr(e) I + 2 G dev(e)`, K and G in [Pa].
    pub fn elastic(e: &Sym3, bulk: f64, shear: f64) -> Sym3 {
        let tr = e.trace();
        e.dev().scale(2.0 * shear).add_scaled(&Sym3::iso(1.0), bulk * tr)
    }

    /// Isotropic compliance `C^-1 : s = tr(s)/(9K) I + dev(s)/(2G)`.
    pub fn compliance(s: &Sym3, bulk: f64, shear: f64) -> Sym3 {
        let tr = s.trace();
        s.dev().scale(0.5 / shear).add_scaled(&Sym3::iso(1.0), tr / (9.0 * bulk))
    }

    /// Complementary elastic energy density `1/2 s : C^-1 : s` [J/m^3] (for a stress in Pa).
    pub fn elastic_energy_density(&self, bulk: f64, shear: f64) -> f64 {
        let p = self.mean();
        let d = self.dev();
        0.5 * p * p / bulk + d.ddot(&d) / (4.0 * shear)
    }

    /// Jaumann (co-rotational) increment: `self + (W s - s W) dt`, W the spin [1/s].
    pub fn jaumann_rotate(&self, spin: &Matrix3<f64>, dt: f64) -> Sym3 {
        let s = self.to_matrix();
        let r = s + (spin * s - s * spin) * dt;
        Sym3::from_matrix(&r)
    }
}
