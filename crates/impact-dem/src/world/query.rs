//! Per-contact force query of the `World`: the normal and shear force of every touching
//! sphere-sphere pair, recomputed at query time from positions, the pair's constants and its
//! stored shear history (never in the step's hot loop).
//!
//! What is reported is the contact's spring part, the part that persists at rest:
//! - normal: `kn d` (linear) or `c_kn sqrt(d) d` = 4/3 E* sqrt(R*) d^1.5 (Hertz), d the overlap;
//! - shear: the stored history as a force on sphere i: the linear model stores the shear force
//!   itself, Hertz stores the shear displacement s, whose force is `-kt(d) s` with
//!   kt = c_kt sqrt(d); both are already capped by Coulomb slip when the step stored them.
//!
//! Dashpot forces are left out: they act on the step's mid-step velocities, which are not kept,
//! and vanish at rest. Bonded pairs are not in the pair list (the bond stage owns them), so
//! they are not reported either; neither are pairs inside one rigid body.
//!
//! The pair list is read through [`World::pair_entry`] only, so a change of the pair store's
//! layout touches that one function.

use super::World;
use crate::Vec3;
use crate::material::ContactConsts;

/// One touching sphere-sphere contact with its forces (see the module doc).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct PairContactForce {
    /// Sphere indices, `i < j` (creation order, 0-based).
    pub i: u32,
    pub j: u32,
    /// Unit normal from sphere j to sphere i [-].
    pub normal: Vec3,
    /// Contact point, midway through the overlap [m].
    pub point: Vec3,
    /// Overlap, positive in compression [m].
    pub overlap: f64,
    /// Normal spring force, positive in compression; on i it acts along `normal` [N].
    pub normal_force: f64,
    /// Shear spring force on sphere i, tangent to the contact [N] (j gets the opposite).
    pub shear_force: Vec3,
}

impl PairContactForce {
    /// Total contact force on sphere i, normal plus shear [N].
    pub fn force_on_i(&self) -> Vec3 {
        self.normal * self.normal_force + self.shear_force
    }
}

impl World {
    /// Every touching sphere-sphere pair of the pair list with its normal and shear spring
    /// forces, in (i, j) order, written into `out` (cleared first; its capacity is reused).
    /// The pair list is that of the last step; before the first step it is empty.
    pub fn pair_contact_forces(&self, out: &mut Vec<PairContactForce>) {
        out.clear();
        let s = &self.spheres;
        for p in 0..self.pair_list_len() {
            let (i, j, consts, shear) = self.pair_entry(p);
            if i >= s.len() || j >= s.len() {
                continue; // spheres removed since the last step
            }
            let (ri, rj) = (s.radius[i], s.radius[j]);
            let d = s.pos[i] - s.pos[j];
            let dist2 = d.dot(&d);
            let rsum = ri + rj;
            if dist2 >= rsum * rsum || dist2 == 0.0 {
                continue;
            }
            let dist = dist2.sqrt();
            let n = d / dist;
            let dn = rsum - dist;
            let (normal_force, shear_force) = spring_forces(consts, n, dn, shear);
            out.push(PairContactForce {
                i: i as u32,
                j: j as u32,
                normal: n,
                point: s.pos[j] + n * (rj - 0.5 * dn),
                overlap: dn,
                normal_force,
                shear_force,
            });
        }
    }

    /// Candidate pairs in the pair list (touching or not).
    fn pair_list_len(&self) -> usize {
        self.pairs.len()
    }

    /// Pair `p` of the list: spheres (i, j), its constants and its shear history (displacement
    /// [m] for Hertz, force on i [N] for the linear model).
    fn pair_entry(&self, p: usize) -> (usize, usize, &ContactConsts, Vec3) {
        let pairs = &self.pairs;
        (pairs.i[p] as usize, pairs.j[p] as usize, pairs.consts(p), pairs.shear[p])
    }
}

/// Normal spring force [N] and shear force on i [N] of a contact with normal `n` (j to i),
/// overlap `dn` [m] and stored history `shear`, projected into the contact plane.
fn spring_forces(c: &ContactConsts, n: Vec3, dn: f64, shear: Vec3) -> (f64, Vec3) {
    let tangent = shear - n * shear.dot(&n);
    if c.kind == 1 {
        let sq = dn.sqrt();
        (c.c_kn * sq * dn, tangent * (-c.c_kt * sq))
    } else {
        (c.c_kn * dn, tangent)
    }
}
