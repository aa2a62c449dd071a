//! Contact force kernels (linear PFC model and Hertz-Mindlin with tangential history) for one
//! contact, shared by sphere-sphere and sphere-wall contacts.

use crate::Vec3;
use crate::material::ContactConsts;

/// Kinematics of one touching contact, measured on body i relative to body j.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy)]
pub(crate) struct ContactInput {
    /// Unit normal from j to i [-].
    pub n: Vec3,
    /// Overlap, positive in compression [m].
    pub dn: f64,
    /// Relative velocity of the centres v_i - v_j [m/s].
    pub vr: Vec3,
    /// Lever-arm-weighted spins cri*w_i + crj*w_j [m/s].
    pub wr: Vec3,
}

/// Result of one contact: force on i (j gets the opposite), `n x Ft` for the torques, and the
/// energy dissipated during this step.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, Default)]
pub(crate) struct ContactOutput {
    /// Force on i [N].
    pub f: Vec3,
    /// n x Ft [N]; torque on i is -cri * tor, on j -crj * tor.
    pub tor: Vec3,
    /// Energy lost to frictional slip this step [J].
    pub slip: f64,
    /// Energy lost in the dashpots this step [J].
    pub dash: f64,
    /// Strain energy stored in the contact after this step [J].
    pub strain: f64,
}

/// Roots of the overlap the Hertz law needs: sqrt(dn) [m^0.5] and dn^(1/4) [m^0.25]
/// (the pair stage computes them for a whole chunk in one vector loop).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy)]
pub(crate) struct Roots {
    pub sq: f64,
    pub qd: f64,
}

impl Roots {
    #[inline(always)]
    pub(crate) fn of(dn: f64) -> Self {
        let sq = dn.sqrt();
        Self { sq, qd: sq.sqrt() }
    }
}

/// Computes one contact. `shear` is the persistent tangential state: the shear displacement
/// [m] for Hertz, the shear force [N] for the linear model.
#[inline(always)]
pub(crate) fn contact_force(c: &ContactConsts, inp: &ContactInput, shear: &mut Vec3, dt: f64) -> ContactOutput {
    let roots = if c.kind == 1 { Roots::of(inp.dn) } else { Roots { sq: 0.0, qd: 0.0 } };
    contact_force_with(c, inp, shear, dt, roots)
}

/// `contact_force` with the overlap's roots given (used by Hertz only).
#[inline(always)]
pub(crate) fn contact_force_with(
    c: &ContactConsts,
    inp: &ContactInput,
    shear: &mut Vec3,
    dt: f64,
    roots: Roots,
) -> ContactOutput {
    let n = inp.n;
    let vn = inp.vr.dot(&n);
    let vt = inp.vr - n * vn;
    // Relative velocity of the contact points: v_r + n x (cri w_i + crj w_j).
    let vtr = vt + n.cross(&inp.wr);
    if c.kind == 1 {
        hertz(c, n, (inp.dn, roots), vn, vtr, shear, dt)
    } else {
        linear(c, n, inp.dn, vn, vtr, shear, dt)
    }
}

/// LIGGGHTS 3.8 `hertz tangential history` (rules of ../shared/reference/formulas.md).
#[inline(always)]
fn hertz(
    c: &ContactConsts,
    n: Vec3,
    (dn, roots): (f64, Roots),
    vn: f64,
    vtr: Vec3,
    s: &mut Vec3,
    dt: f64,
) -> ContactOutput {
    let Roots { sq, qd } = roots;
    let kn = c.c_kn * sq;
    let kt = c.c_kt * sq;
    let gn = c.c_gn * qd;
    let gt = c.c_gt * qd;
    let fnorm = kn * dn - gn * vn;
    // History: project the old displacement into the new tangent plane and integrate
    // (vtr lies in that plane, so this equals LIGGGHTS' add-then-project).
    let s_old = *s - n * s.dot(&n);
    let mut sh = s_old + vtr * dt;
    let s2 = sh.dot(&sh);
    let ft_shear2 = kt * kt * s2;
    let ft_fric = c.mu * fnorm.abs();
    let mut dash = gn * vn * vn * dt;
    let mut slip = 0.0;
    let ft;
    if ft_shear2 > ft_fric * ft_fric {
        let smag = s2.sqrt();
        if smag > 0.0 {
            let ratio = ft_fric / (kt * smag);
            ft = sh * (-ratio * kt);
            let s_new = sh * ratio;
            // Paper eq. 14: mean spring force times the slip part of the displacement.
            slip = 0.5 * kt * (s_old + s_new).dot(&(sh - s_new));
            sh = s_new;
        } else {
            ft = Vec3::zeros();
        }
    } else {
        ft = -(sh * kt + vtr * gt);
        dash += gt * vtr.dot(&vtr) * dt;
    }
    *s = sh;
    let strain = 0.4 * kn * dn * dn + 0.5 * kt * sh.dot(&sh);
    ContactOutput { f: n * fnorm + ft, tor: n.cross(&ft), slip, dash, strain }
}

/// PFC linear model: incremental shear force with Coulomb slip, optional dashpots.
#[inline(always)]
fn linear(c: &ContactConsts, n: Vec3, dn: f64, vn: f64, vtr: Vec3, fs: &mut Vec3, dt: f64) -> ContactOutput {
    let fn_spring = c.c_kn * dn;
    let mut fnorm = fn_spring - c.c_gn * vn;
    let mut dash = c.c_gn * vn * vn * dt;
    if c.no_tension && fnorm < 0.0 {
        // The applied dashpot force is -fn_spring; it dissipates fn_spring * vn.
        dash = fn_spring * vn * dt;
        fnorm = 0.0;
    }
    let mut f = into_plane(fs, &n);
    let f_old = f;
    f -= vtr * (c.c_kt * dt);
    let f2 = f.dot(&f);
    let lim = c.mu * fn_spring;
    let mut slip = 0.0;
    let mut ft = f;
    if f2 > lim * lim {
        let ratio = lim / f2.sqrt();
        let fnew = f * ratio;
        if c.c_kt > 0.0 {
            // Paper eq. 14: -<Fs> . dU_slip with dU_slip = (F_new - F_trial) / ks.
            slip = -0.5 * (f_old + fnew).dot(&(fnew - f)) / c.c_kt;
        }
        f = fnew;
        ft = fnew;
    } else if c.c_gt > 0.0 {
        ft = f - vtr * c.c_gt;
        dash += c.c_gt * vtr.dot(&vtr) * dt;
    }
    *fs = f;
    let mut strain = 0.5 * fn_spring * dn;
    if c.c_kt > 0.0 {
        strain += 0.5 * f.dot(&f) / c.c_kt;
    }
    ContactOutput { f: n * fnorm + ft, tor: n.cross(&ft), slip, dash, strain }
}

/// A stored tangential vector (shear force, rolling moment) rotated into the contact plane of
/// unit normal `n`, keeping its magnitude (the plane turned since the vector was stored).
#[inline(always)]
pub(crate) fn into_plane(v: &Vec3, n: &Vec3) -> Vec3 {
    let old2 = v.dot(v);
    let mut t = *v - n * v.dot(n);
    let p2 = t.dot(&t);
    if p2 > 0.0 && p2 != old2 {
        t *= (old2 / p2).sqrt();
    }
    t
}

/// Tangent normal stiffness at overlap `dn` [N/m], for the critical time step.
pub(crate) fn normal_stiffness(c: &ContactConsts, dn: f64) -> f64 {
    if c.kind == 1 { 1.5 * c.c_kn * dn.max(0.0).sqrt() } else { c.c_kn }
}
