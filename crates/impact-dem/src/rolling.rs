//! Rolling resistance (the bending part of PFC's `rrlinear` model): at every touching linear
//! sphere-sphere and sphere-wall contact a moment resists the relative rolling of the two
//! surfaces, an incremental spring of stiffness `k_r = ks R*^2` capped at `mu_r R* Fn`.
//!
//! Why a stage of its own: sphere clumps roll where angular grains would interlock, so a pack
//! of a few spheres a grain creeps under gravity at the paper's stiffness (docs/grains.md);
//! rolling resistance is the physical effect that stands in for the lost angularity. It reads
//! only positions, spins and the pair list, so it runs after the contact forces, in pair
//! order (a fixed-order sum), and costs nothing when no law has it. Bonded pairs (intact or
//! broken) and mesh walls do not get it.

use crate::Vec3;
use crate::forces::ForceStats;
use crate::material::ContactConsts;
use crate::pairs::{PairStore, WallContacts};
use crate::spheres::SphereSet;
use crate::walls::Wall;

/// One contact's rolling moment update. `m` is the stored moment on body i [N m], `n` the unit
/// normal from j to i, `w_rel` the relative spin w_i - w_j [rad/s], `fn_spring` the normal
/// spring force [N], `dt` the step [s] (0: the stored moment, no increment). Returns the
/// moment on i (j gets the opposite), the energy lost to rolling slip this step [J] and the
/// strain energy held by the rolling spring [J].
#[inline]
pub(crate) fn rolling_moment(c: &ContactConsts, n: Vec3, w_rel: Vec3, fn_spring: f64, m: &mut Vec3, dt: f64) -> (Vec3, f64, f64) {
    // Rotate the stored moment into the new tangent plane, keeping its magnitude (as the
    // shear force); only the bending part of the relative spin loads it (PFC: no twisting).
    let old2 = m.dot(m);
    let mut mt = *m - n * m.dot(&n);
    let p2 = mt.dot(&mt);
    if p2 > 0.0 && p2 != old2 {
        mt *= (old2 / p2).sqrt();
    }
    let m_old = mt;
    let w_bend = w_rel - n * w_rel.dot(&n);
    mt -= w_bend * (c.c_kr * dt);
    let lim = c.c_mr * fn_spring.max(0.0);
    let m2 = mt.dot(&mt);
    let mut slip = 0.0;
    if m2 > lim * lim {
        let m_new = if m2 > 0.0 { mt * (lim / m2.sqrt()) } else { mt };
        // As eq. 14 for the shear spring: the mean moment times the slip part of the
        // rotation, (M_new - M_trial) / k_r.
        slip = -0.5 * (m_old + m_new).dot(&(m_new - mt)) / c.c_kr;
        mt = m_new;
    }
    *m = mt;
    (mt, slip, 0.5 * mt.dot(&mt) / c.c_kr)
}

/// True when some contact constants of the lists carry rolling resistance.
pub(crate) fn any_rolling(pairs: &PairStore, wc: &WallContacts) -> bool {
    pairs.table.iter().chain(wc.consts.iter()).any(|c| c.c_kr > 0.0)
}

/// Adds the rolling moments of every touching pair and plane/cylinder wall contact to the
/// spheres' torques (and the walls'), in list order; slip and strain go to `stats`.
pub(crate) fn rolling_stage(s: &mut SphereSet, pairs: &mut PairStore, wc: &mut WallContacts, walls: &mut [Wall], dt: f64, stats: &mut ForceStats) {
    let (mut slip, mut strain) = (0.0, 0.0);
    pairs.rolling.resize(pairs.len(), Vec3::zeros());
    for p in 0..pairs.len() {
        let c = *pairs.consts(p);
        let m = &mut pairs.rolling[p];
        if c.c_kr <= 0.0 {
            *m = Vec3::zeros();
            continue;
        }
        let (i, j) = (pairs.i[p] as usize, pairs.j[p] as usize);
        let d = s.pos[i] - s.pos[j];
        let dist = d.norm();
        let dn = s.radius[i] + s.radius[j] - dist;
        if dn <= 0.0 || dist == 0.0 {
            *m = Vec3::zeros(); // apart: the moment goes with the contact
            continue;
        }
        let (mi, sl, st) = rolling_moment(&c, d / dist, s.omega[i] - s.omega[j], c.c_kn * dn, m, dt);
        s.torque[i] += mi;
        s.torque[j] -= mi;
        slip += sl;
        strain += st;
    }
    wc.rolling.resize(wc.len(), Vec3::zeros());
    for k in 0..wc.len() {
        let c = wc.consts[k];
        let m = &mut wc.rolling[k];
        if c.c_kr <= 0.0 {
            *m = Vec3::zeros();
            continue;
        }
        let x = wc.sphere[k] as usize;
        let wall = &mut walls[wc.wall[k] as usize];
        let hit = wall.hit(&s.pos[x], s.radius[x]).filter(|h| h.dn > 0.0);
        let Some(h) = hit else {
            *m = Vec3::zeros();
            continue;
        };
        // Plane and cylinder walls translate only: the relative spin is the sphere's.
        let (mi, sl, st) = rolling_moment(&c, h.n, s.omega[x], c.c_kn * h.dn, m, dt);
        s.torque[x] += mi;
        wall.torque -= mi;
        slip += sl;
        strain += st;
    }
    stats.slip += slip;
    stats.strain += strain;
}
