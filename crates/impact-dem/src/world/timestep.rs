//! The critical time step estimate of the `World` (what `timestep auto` multiplies by its
//! safety factor, re-estimated at every neighbour rebuild): per free sphere from its contacts'
//! summed stiffness, per rigid body from the highest natural frequency of its six degrees of
//! freedom on its contacts' springs.
//!
//! Why a rigid body gets an eigenvalue and not a sum: the translational estimate
//! `sqrt(M / sum kn)` is tight, but a bound on the rotation that only uses scalars (each
//! contact's stiffness on the largest lever it could have, against the smallest principal
//! moment) was 2-4x too high in the frequency squared for the paper's small grains, so the
//! small clumps set a step about half of what they allow (measured: 2.0e-6 s against 4.4e-6 s
//! on the paper-size drop test). The body's stiffness matrix over its current contacts, each a
//! normal spring and two shear springs at the contact point, mass-normalised by the body's
//! mass and world inertia tensor, has as its largest eigenvalue the body's highest frequency
//! squared with its neighbours held: `dt = 1 / omega_max`, as `sqrt(m / k)` is for one spring.
//! Neighbours that move as well raise the frequency by at most about sqrt(2) (two equal bodies),
//! inside the factor 2 between `1 / omega` and the central-difference limit `2 / omega`.

use nalgebra::{Matrix3, Matrix6, Vector6};

use super::World;
use crate::Vec3;
use crate::bond::BondStiffness;
use crate::contact::normal_stiffness;
use crate::material::PairLaw;
use crate::spheres::NO_BODY;

/// Stiffness of one rigid body's contacts about its centre of mass, world axes, in the
/// generalised coordinates (translation [m], rotation [rad]): blocks [N/m], [N], [N m].
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy)]
struct BodySprings {
    k: Matrix6<f64>,
    contacts: u32,
}

impl BodySprings {
    fn empty() -> Self {
        Self { k: Matrix6::zeros(), contacts: 0 }
    }

    /// Adds a contact at `lever` from the body centre [m] with unit normal `n`, a normal
    /// spring `kn` and two shear springs `kt` across it [N/m].
    fn add(&mut self, lever: Vec3, n: Vec3, kn: f64, kt: f64) {
        let (t1, t2) = tangents(&n);
        for (dir, k) in [(n, kn), (t1, kt), (t2, kt)] {
            if k > 0.0 {
                let m = lever.cross(&dir);
                let g = Vector6::new(dir.x, dir.y, dir.z, m.x, m.y, m.z);
                self.k.ger(k, &g, &g, 1.0);
            }
        }
        self.contacts += 1;
    }

    /// Adds a rolling spring `kr` [N m/rad] on the two bending axes across `n` (rotation only).
    fn add_rolling(&mut self, n: Vec3, kr: f64) {
        self.add_rotational(n, kr, 0.0);
    }

    /// Adds rotational springs: `bending` [N m/rad] on the two axes across `n`, `twist`
    /// [N m/rad] about `n` (a bond's moments; rotation only).
    fn add_rotational(&mut self, n: Vec3, bending: f64, twist: f64) {
        let (t1, t2) = tangents(&n);
        for (t, k) in [(t1, bending), (t2, bending), (n, twist)] {
            if k > 0.0 {
                let g = Vector6::new(0.0, 0.0, 0.0, t.x, t.y, t.z);
                self.k.ger(k, &g, &g, 1.0);
            }
        }
    }
}

/// The springs of one contact on one of its spheres.
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy)]
struct Springs {
    /// Normal tangent stiffness [N/m].
    kn: f64,
    /// Shear stiffness [N/m].
    kt: f64,
    /// Rolling stiffness [N m/rad] (0 without rolling resistance).
    kr: f64,
    /// The contact uses the linear law.
    linear: bool,
}

/// Two unit vectors completing `n` (unit) to an orthonormal frame.
fn tangents(n: &Vec3) -> (Vec3, Vec3) {
    let helper = if n.x.abs() < 0.9 { Vec3::x() } else { Vec3::y() };
    let t1 = n.cross(&helper).normalize();
    (t1, n.cross(&t1))
}

/// Largest eigenvalue of `D K D`, `D` the inverse square root of the body's mass matrix
/// (mass [kg] on the translations, world inertia tensor [kg m^2] on the rotations): the
/// body's highest natural frequency squared on springs `k` [1/s^2].
fn highest_frequency2(k: &Matrix6<f64>, mass: f64, inertia_world_inv_sqrt: &Matrix3<f64>) -> f64 {
    let mut d = Matrix6::zeros();
    let t = 1.0 / mass.sqrt();
    for a in 0..3 {
        d[(a, a)] = t;
    }
    d.fixed_view_mut::<3, 3>(3, 3).copy_from(inertia_world_inv_sqrt);
    let a = d * k * d;
    a.symmetric_eigenvalues().iter().copied().fold(0.0, f64::max)
}

impl World {
    /// Critical time step estimate and the sphere that limits it [s]:
    /// - a free sphere: `sqrt(m / sum kn)` and `sqrt(I / sum kt r^2)` over its current
    ///   contacts and bonds; without contacts, one contact with its own material (linear: its
    ///   kn; Hertz: the Rayleigh step `pi R sqrt(rho/G) / (0.1631 nu + 0.8766)`);
    /// - a rigid body with contacts or bonds: `1 / omega_max`, the highest natural frequency
    ///   of its six degrees of freedom on its contacts' and bonds' normal and shear springs at
    ///   their contact points and the bonds' bending and twisting springs (module doc), at its
    ///   density-scaled inertia;
    /// - a rigid body with members but no contact or bond: `sqrt(M / sum kn)` and
    ///   `sqrt(I_min / sum (kn d^2 + ks (d + r)^2))` for one contact of its own material on
    ///   each member (d: member centre to body centre), the worst levers a first touch can
    ///   have;
    /// - deformable walls' vertices against their contacts;
    /// - a rolling spring (`k_r`, rolling resistance) on a free sphere's rotation or a body's
    ///   two bending axes at that contact (the first-touch bound leaves it out: it is below the
    ///   shear springs' `ks (d + r)^2` there).
    ///
    /// The sphere reported for a body is its first member.
    pub fn critical_timestep(&self) -> (f64, usize) {
        let s = &self.spheres;
        let n = s.len();
        // The rigid body a sphere moves with, if any (a member of a link without a rigid
        // body moves as a free sphere).
        let body_of = |i: usize| {
            let b = s.body[i];
            (b != NO_BODY && self.rigid[b as usize].is_some()).then_some(b as usize)
        };
        let centre = |b: usize| self.rigid[b].as_ref().map_or(Vec3::zeros(), |r| r.body.position);
        let mut springs = vec![BodySprings::empty(); self.bodies.len()];
        let mut kn_sum = vec![0.0f64; n];
        let mut kr_sum = vec![0.0f64; n];
        let mut hertz_only = vec![true; n];
        // One contact of sphere x: on its body's springs, or on the sphere's own sums.
        let mut add = |x: usize, point: Vec3, nrm: Vec3, sp: Springs, springs: &mut [BodySprings]| {
            if let Some(b) = body_of(x) {
                springs[b].add(point - centre(b), nrm, sp.kn, sp.kt);
                if sp.kr > 0.0 {
                    springs[b].add_rolling(nrm, sp.kr);
                }
            } else {
                kn_sum[x] += sp.kn;
                kr_sum[x] += sp.kt * s.radius[x] * s.radius[x] + sp.kr;
                if sp.linear {
                    hertz_only[x] = false;
                }
            }
        };
        for p in 0..self.pairs.len() {
            let (a, b) = (self.pairs.i[p] as usize, self.pairs.j[p] as usize);
            let d = s.pos[a] - s.pos[b];
            let dist = d.norm();
            let dn = s.radius[a] + s.radius[b] - dist;
            if dn <= 0.0 || dist == 0.0 {
                continue;
            }
            let c = self.pairs.consts(p);
            let k = normal_stiffness(c, dn);
            let kt = if c.kind == 1 { c.c_kt * dn.sqrt() } else { c.c_kt };
            let nrm = d / dist;
            let point = s.pos[b] + nrm * (s.radius[b] - 0.5 * dn);
            let sp = Springs { kn: k, kt, kr: c.c_kr, linear: c.kind == 0 };
            add(a, point, nrm, sp, &mut springs);
            add(b, point, nrm, sp, &mut springs);
        }
        for k in 0..self.wall_contacts.len() {
            let x = self.wall_contacts.sphere[k] as usize;
            let wall = &self.walls[self.wall_contacts.wall[k] as usize];
            if let Some(h) = wall.hit(&s.pos[x], s.radius[x]) {
                if h.dn > 0.0 {
                    let c = &self.wall_contacts.consts[k];
                    let kt = if c.kind == 1 { c.c_kt * h.dn.sqrt() } else { c.c_kt };
                    let point = s.pos[x] - h.n * (s.radius[x] - 0.5 * h.dn);
                    let sp = Springs { kn: normal_stiffness(c, h.dn), kt, kr: c.c_kr, linear: c.kind == 0 };
                    add(x, point, h.n, sp, &mut springs);
                }
            }
        }
        // Mesh-wall contacts count like plane-wall ones; a mesh riding on a body adds them to
        // that body's springs too.
        for m in &self.mesh_walls {
            for (x, k, kt, point) in m.contact_stiffness() {
                let nrm = (s.pos[x] - point).try_normalize(0.0).unwrap_or_else(Vec3::z);
                add(x, point, nrm, Springs { kn: k, kt, kr: 0.0, linear: true }, &mut springs);
                if m.body != NO_BODY && self.rigid[m.body as usize].is_some() {
                    let b = m.body as usize;
                    springs[b].add(point - centre(b), nrm, k, kt);
                }
            }
        }
        // Bonds count in a free sphere's own sums; on a body's member (a fragment of a
        // breakable grain) they are springs of the body at the bond's contact point, as its
        // contacts are, with the bond's bending and twisting springs on its rotation.
        self.for_each_bond_spring(|x, sp| {
            if let Some(b) = body_of(x) {
                let k = sp.bond.unwrap_or(BondStiffness { axial: 0.0, shear: 0.0, twist: 0.0, bending: 0.0 });
                springs[b].add(sp.point - centre(b), sp.normal, sp.kn + k.axial, sp.ks + k.shear);
                springs[b].add_rotational(sp.normal, k.bending, k.twist);
            } else {
                let (kt, kr) = sp.on_free_sphere(s.radius[x]);
                kn_sum[x] += kt;
                kr_sum[x] += kr;
                hertz_only[x] = false;
            }
        });
        let mut best = (f64::INFINITY, 0usize);
        // The resolved table when it is current (no map look-up per sphere).
        let nm = self.materials.len();
        let current = !self.dirty && self.laws.len() == nm * nm;
        for i in 0..n {
            if body_of(i).is_some() {
                continue; // a member moves with its body: see the body terms below
            }
            let mat = s.material[i];
            let law = match self.laws.get(mat.0 as usize * (nm + 1)) {
                Some(l) if current => Some(*l),
                _ => self.pair_law(mat, mat).ok(),
            };
            let mut dt = f64::INFINITY;
            if kn_sum[i] > 0.0 {
                dt = dt.min((s.mass[i] / kn_sum[i]).sqrt());
            }
            if kr_sum[i] > 0.0 {
                dt = dt.min((s.inertia[i] / kr_sum[i]).sqrt());
            }
            match law {
                Some(PairLaw::Linear { kn, ks, .. }) if kn_sum[i] == 0.0 || hertz_only[i] => {
                    if kn > 0.0 {
                        dt = dt.min((s.mass[i] / kn).sqrt());
                    }
                    if ks > 0.0 {
                        dt = dt.min((s.inertia[i] / (ks * s.radius[i] * s.radius[i])).sqrt());
                    }
                }
                Some(PairLaw::Hertz { .. }) => {
                    let m = &self.materials[mat.0 as usize];
                    let g = m.young / (2.0 * (1.0 + m.poisson));
                    let rayleigh =
                        std::f64::consts::PI * s.radius[i] * (m.density / g).sqrt() / (0.1631 * m.poisson + 0.8766);
                    dt = dt.min(rayleigh);
                }
                _ => {}
            }
            if dt < best.0 {
                best = (dt, i);
            }
        }
        for (b, (link, slot)) in self.bodies.iter().zip(&self.rigid).enumerate() {
            let Some(slot) = slot else { continue };
            let body = &slot.body;
            let mass = body.mass() * body.inertia_scale;
            let moments = body.principal_inertia() * body.inertia_scale;
            let i_min = moments.min();
            let sp = &springs[b];
            // A body without contacts or bonds gets the first touch of one member with a
            // contact of its own material, at its outermost point along the member's offset
            // (normal spring through the centre: kn / M; two shear springs on the lever
            // d + r: at most (2 ks / M + 2 ks (d + r)^2 / I_min), the trace bound).
            let mut touch = 0.0f64;
            if sp.contacts == 0 {
                for &m in &link.members {
                    let m = m as usize;
                    let lever = (s.pos[m] - body.position).norm() + s.radius[m];
                    if let Ok(PairLaw::Linear { kn: kl, ks, .. }) = self.pair_law(s.material[m], s.material[m]) {
                        touch = touch.max((kl + 2.0 * ks) / mass + 2.0 * ks * lever * lever / i_min);
                    }
                }
            }
            let mut w2 = touch;
            if sp.contacts > 0 {
                let r = body.orientation.to_rotation_matrix();
                let inv_sqrt = Vec3::new(1.0 / moments.x.sqrt(), 1.0 / moments.y.sqrt(), 1.0 / moments.z.sqrt());
                let inertia_inv_sqrt = r.matrix() * Matrix3::from_diagonal(&inv_sqrt) * r.matrix().transpose();
                w2 += highest_frequency2(&sp.k, mass, &inertia_inv_sqrt);
            }
            if w2 > 0.0 {
                let dt = 1.0 / w2.sqrt();
                if dt < best.0 {
                    // NOTE: a body without members reports the sphere index 0 as the limit.
                    best = (dt, link.members.first().map_or(0, |&m| m as usize));
                }
            }
        }
        // Deformable walls' vertices against their contacts; NOTE: when they limit the step,
        // the sphere reported is still the spheres' own limit.
        best.0 = best.0.min(self.deformable_critical_step());
        best
    }
}
