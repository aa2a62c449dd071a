//! Parallel bonds inside the `World`: bond parameter sets, bonds between spheres (free, or
//! members of different rigid bodies), the bond stage of the step (bond law plus the linear
//! part of the bonded contact), breakage records, bond energy and the bonds' share of the
//! critical time step.
//!
//! The PFC linear parallel bond is a linear contact in parallel with the bond. Here every
//! bonded pair (intact or broken) is taken out of the ordinary pair list (see
//! `BondPartners`) and its whole contact is computed in [`World::bond_stage`]:
//! - the linear part uses the pair's ordinary law with a reference overlap: the overlap the
//!   pair had when it was bonded (PFC's reference gap `rgap`, set to the gap at bonding), so a
//!   cluster made of overlapping spheres is force-free at rest. The normal spring acts on
//!   `overlap - reference`; shear is incremental with Coulomb friction as in the linear law;
//! - the bond part is `bond::update` (Potyondy & Cundall 2004), absent once broken;
//! - a broken bond leaves the linear part with its reference overlap until the two surfaces
//!   separate (real gap), from then on the pair is a plain linear frictional contact with no
//!   reference (no energy is created or lost when the reference is dropped: the pair carries
//!   no force then).
//!
//! Determinism: each bond's loads are computed in parallel into its own slot; they are added
//! to the spheres serially in bond order, and breakages are recorded in bond order.

use std::collections::BTreeSet;

use rayon::prelude::*;

use super::World;
use crate::Vec3;
use crate::bond::{BondBreak, BondParams, BondSet, BondShape, BreakRecord, PairKinematics, update_shaped};
use crate::contact::{ContactInput, ContactOutput, contact_force, normal_stiffness};
use crate::error::{DemError, DemResult};
use crate::material::ContactConsts;
use crate::spheres::NO_BODY;

/// Index of a bond parameter set added with [`World::add_bond_params`].
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct BondParamsId(pub u32);

/// Grain tag of a bond that belongs to no grain.
pub const NO_GRAIN: u32 = u32::MAX;

/// Per-sphere sorted lists of bond partners (compressed rows), so the Verlet rebuild can
/// leave bonded pairs to the bond stage.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Default)]
pub(crate) struct BondPartners {
    start: Vec<u32>,
    partner: Vec<u32>,
}

impl BondPartners {
    /// True when spheres `i < j` are (or were) bonded.
    #[inline(always)]
    pub(crate) fn contains(&self, i: usize, j: u32) -> bool {
        if i + 1 >= self.start.len() {
            return false;
        }
        let (a, b) = (self.start[i] as usize, self.start[i + 1] as usize);
        a != b && self.partner[a..b].binary_search(&j).is_ok()
    }

    fn build(&mut self, n: usize, pairs: &[[u32; 2]]) {
        self.start.clear();
        self.start.resize(n + 1, 0);
        for &[i, _] in pairs {
            self.start[i as usize + 1] += 1;
        }
        for k in 0..n {
            self.start[k + 1] += self.start[k];
        }
        self.partner.clear();
        self.partner.resize(pairs.len(), 0);
        let mut fill: Vec<u32> = self.start[..n].to_vec();
        for &[i, j] in pairs {
            let slot = &mut fill[i as usize];
            self.partner[*slot as usize] = j;
            *slot += 1;
        }
        for k in 0..n {
            self.partner[self.start[k] as usize..self.start[k + 1] as usize].sort_unstable();
        }
    }
}

/// One bonded contact's result of a step (scratch, one per bond).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, Default)]
struct BondedOut {
    /// Force on sphere i [N] (j gets the opposite).
    f: Vec3,
    /// Moment on sphere i about its centre [N m].
    t1: Vec3,
    /// Moment on sphere j about its centre [N m].
    t2: Vec3,
    /// Linear part's slip and dashpot energy of the step, its strain energy now [J].
    slip: f64,
    dash: f64,
    strain: f64,
    /// True when the linear part or an intact bond carries load.
    active: bool,
    /// Overlap beyond the reference of the linear part [m] (0 when apart).
    dn: f64,
    /// The intact bond's strain energy after the step (eq. 13), when energy is tracked [J].
    bond_strain: f64,
}

/// A bonded pair's spheres and their separation this step.
#[derive(serde::Serialize, serde::Deserialize)]
struct PairSeparation {
    i: usize,
    j: usize,
    /// `pos_i - pos_j` [m].
    d: Vec3,
    /// `|d|` [m].
    dist: f64,
}

/// The bonded contacts: the bond store plus the linear part of each bonded pair.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Default)]
pub(crate) struct BondedContacts {
    /// The bonds (pairs `[i, j]` with `i < j`, grains, parameters, states, breakages).
    pub set: BondSet,
    /// Reference overlap of each bonded pair's linear part [m] (>= 0; 0 once dropped).
    reference: Vec<f64>,
    /// Linear part's shear state of each bonded pair [N] (linear) or [m] (Hertz).
    shear: Vec<Vec3>,
    /// Each bonded pair's contact-law constants, from its spheres' radii, masses and
    /// materials: made when the scene changes (`World::prepare`), not every step.
    consts: Vec<ContactConsts>,
    /// Each bond's disc and stiffnesses, from its spheres' radii (made with `consts`).
    shapes: Vec<BondShape>,
    /// The intact bonds' strain energy summed in bond order by the last bond stage, when
    /// energy is tracked [J].
    pub stage_strain: f64,
    out: Vec<BondedOut>,
    /// Breakage of each bond during the last stage (scratch).
    events: Vec<Option<BondBreak>>,
    partners: BondPartners,
    partners_dirty: bool,
    /// Every bonded pair `(i, j)`, `i < j`, for the duplicate check while building.
    index: BTreeSet<(u32, u32)>,
    /// Breakages not yet taken by `drain_bond_breaks` start here in `set.breaks`.
    drained: usize,
    /// Bond energy released by breakages during the last stage [J].
    pub step_breakage: f64,
}

impl BondedContacts {
    /// Partner lists for `n` spheres, rebuilt if bonds were added.
    pub(crate) fn partners(&mut self, n: usize) -> &BondPartners {
        if self.partners_dirty || self.partners.start.len() != n + 1 {
            self.partners.build(n, &self.set.pairs);
            self.partners_dirty = false;
        }
        &self.partners
    }
}

impl World {
    /// Adds a parallel-bond parameter set (validated).
    pub fn add_bond_params(&mut self, params: BondParams) -> DemResult<BondParamsId> {
        params.validate().map_err(|e| DemError::InvalidParameter { what: "parallel bond", detail: e.to_string() })?;
        self.bonded.set.params.push(params);
        Ok(BondParamsId(self.bonded.set.params.len() as u32 - 1))
    }

    /// The parameter set `id`.
    pub fn bond_params(&self, id: BondParamsId) -> Option<&BondParams> {
        self.bonded.set.params.get(id.0 as usize)
    }

    /// Bonds spheres `i` and `j` with parameters `params`, tagged with `grain` (or
    /// [`NO_GRAIN`]); the pair's current overlap becomes its reference overlap. Returns the
    /// bond's index. Either sphere may be free or a member of a rigid body (a fragment of a
    /// breakable grain: the bond's loads on a member go to its body with the contacts'), but
    /// not both of one body; a pair is bonded at most once. Bonding a pair that is compressed
    /// in ordinary contact after the first step restarts the energy ledger.
    pub fn add_bond(&mut self, i: usize, j: usize, params: BondParamsId, grain: u32) -> DemResult<usize> {
        self.check_sphere(i)?;
        self.check_sphere(j)?;
        let invalid = |detail: String| DemError::InvalidParameter { what: "bond", detail };
        if i == j {
            return Err(invalid(format!("sphere {i} cannot be bonded to itself")));
        }
        if self.bonded.set.params.get(params.0 as usize).is_none() {
            return Err(DemError::UnknownId { what: "bond parameter set", index: params.0 as usize });
        }
        let (bi, bj) = (self.spheres.body[i], self.spheres.body[j]);
        if bi != NO_BODY && bi == bj {
            return Err(invalid(format!(
                "spheres {i} and {j} are members of the same rigid body; a bond joins free spheres or members of \
                 different bodies"
            )));
        }
        let (a, b) = (i.min(j), i.max(j));
        if !self.bonded.index.insert((a as u32, b as u32)) {
            return Err(invalid(format!("spheres {a} and {b} are bonded already")));
        }
        let s = &self.spheres;
        let d = s.pos[b] - s.pos[a];
        let overlap = s.radius[a] + s.radius[b] - d.norm();
        let c = &mut self.bonded;
        let id = c.set.add(a as u32, b as u32, grain, params.0, d);
        c.reference.push(overlap.max(0.0));
        c.shear.push(Vec3::zeros());
        c.partners_dirty = true;
        // NOTE: a pair already compressed in the pair list has its contact strain energy in
        // the ledger; bonded, it is force-free at its reference overlap, so that energy would
        // vanish: the ledger restarts from the new state to stay closed. Pairs of spheres added
        // since the last force evaluation are not listed yet and change nothing.
        if self.energy_started && overlap > 0.0 && self.pair_listed(a as u32, b as u32) {
            self.energy_started = false;
        }
        // The Verlet list must drop the pair; forces change.
        self.invalidate();
        Ok(id as usize)
    }

    /// True when `(i, j)`, `i < j`, is in the current Verlet list (sorted by (i, j)).
    fn pair_listed(&self, i: u32, j: u32) -> bool {
        let p = &self.pairs;
        let start = p.i.partition_point(|&x| x < i);
        let end = p.i.partition_point(|&x| x <= i);
        p.j[start..end].binary_search(&j).is_ok()
    }

    /// Bonds every pair of `spheres` whose surfaces are at most `gap` [m] apart (touching and
    /// overlapping pairs for `gap = 0`), in (i, j) order; returns the number of bonds added.
    /// Pairs bonded already are skipped.
    pub fn bond_touching(&mut self, spheres: &[usize], params: BondParamsId, gap: f64, grain: u32) -> DemResult<usize> {
        if !(gap.is_finite() && gap >= 0.0) {
            return Err(DemError::InvalidParameter { what: "bond gap", detail: format!("{gap} m must be >= 0") });
        }
        for &i in spheres {
            self.check_sphere(i)?;
        }
        let mut ids: Vec<usize> = spheres.to_vec();
        ids.sort_unstable();
        ids.dedup();
        // Sweep along x: only pairs whose x extents come within `gap` are tested.
        let s = &self.spheres;
        let mut by_x = ids.clone();
        by_x.sort_by(|&a, &b| (s.pos[a].x - s.radius[a]).total_cmp(&(s.pos[b].x - s.radius[b])).then(a.cmp(&b)));
        let mut pairs = Vec::new();
        for (k, &a) in by_x.iter().enumerate() {
            let right = s.pos[a].x + s.radius[a] + gap;
            for &b in &by_x[k + 1..] {
                if s.pos[b].x - s.radius[b] > right {
                    break;
                }
                let reach = s.radius[a] + s.radius[b] + gap;
                if (s.pos[a] - s.pos[b]).norm_squared() <= reach * reach {
                    pairs.push((a.min(b), a.max(b)));
                }
            }
        }
        pairs.sort_unstable();
        let mut added = 0;
        for (a, b) in pairs {
            if self.bonded.index.contains(&(a as u32, b as u32)) {
                continue;
            }
            self.add_bond(a, b, params, grain)?;
            added += 1;
        }
        Ok(added)
    }

    /// Sets sphere `i`'s density [kg/m^3] (mass and inertia follow), e.g. the member density
    /// of a bonded grain whose spheres overlap.
    pub fn set_sphere_density(&mut self, i: usize, density: f64) -> DemResult<()> {
        self.check_sphere(i)?;
        if !(density.is_finite() && density > 0.0) {
            return Err(DemError::InvalidParameter {
                what: "density",
                detail: format!("{density} kg/m^3 must be positive"),
            });
        }
        let s = &mut self.spheres;
        let r = s.radius[i];
        let m = density * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        s.mass[i] = m;
        s.inertia[i] = 0.4 * m * r * r;
        s.inv_mass[i] = 1.0 / m;
        s.inv_inertia[i] = 1.0 / s.inertia[i];
        self.invalidate();
        Ok(())
    }

    /// All bonds (pairs, grains, parameters, states, every breakage so far).
    pub fn bonds(&self) -> &BondSet {
        &self.bonded.set
    }

    /// Number of bonds, broken ones included.
    pub fn bond_count(&self) -> usize {
        self.bonded.set.len()
    }

    /// Number of broken bonds.
    pub fn broken_bond_count(&self) -> usize {
        self.bonded.set.len() - self.bonded.set.intact()
    }

    /// The breakages recorded since the last call, in (step, bond) order.
    pub fn drain_bond_breaks(&mut self) -> &[BreakRecord] {
        let from = self.bonded.drained.min(self.bonded.set.breaks.len());
        self.bonded.drained = self.bonded.set.breaks.len();
        &self.bonded.set.breaks[from..]
    }

    /// Largest ratio of peak stress to strength over the intact bonds, `max(sigma / sigma_c,
    /// tau / tau_c)` (eq. 18; a bond breaks when it reaches 1), 0 without intact bonds [-].
    pub fn bond_utilisation(&self) -> f64 {
        let set = &self.bonded.set;
        let r = &self.spheres.radius;
        let mut worst: f64 = 0.0;
        for (b, st) in set.states.iter().enumerate() {
            if st.broken {
                continue;
            }
            let p = &set.params[set.kinds[b] as usize];
            let [i, j] = set.pairs[b].map(|k| k as usize);
            let s = st.stresses(p, &p.geometry(r[i], r[j]));
            // A shear strength at or below zero (tension with a friction angle) means broken next.
            let tau_c = p.shear_strength(s.tensile).max(f64::MIN_POSITIVE);
            worst = worst.max(s.tensile / p.tensile_strength).max(s.shear / tau_c);
        }
        worst
    }

    /// Bond strain energy stored now, impact paper eq. 13, in bond order [J].
    pub fn bond_energy(&self) -> f64 {
        let r = &self.spheres.radius;
        self.bonded.set.strain_energy(|i| r[i as usize])
    }

    /// Makes each bond's constant parts (its linear part's contact constants and its disc)
    /// from the spheres' radii, masses and materials, as the bond stage used to every step.
    pub(super) fn refresh_bond_constants(&mut self) {
        let s = &self.spheres;
        let nm = self.materials.len();
        let c = &mut self.bonded;
        let set = &c.set;
        c.consts.clear();
        c.shapes.clear();
        for (b, &[i, j]) in set.pairs.iter().enumerate() {
            let [i, j] = [i as usize, j as usize];
            let law = &self.laws[s.material[i].0 as usize * nm + s.material[j].0 as usize];
            let (ri, rj) = (s.radius[i], s.radius[j]);
            let (mi, mj) = (s.mass[i], s.mass[j]);
            c.consts.push(ContactConsts::new(law, ri * rj / (ri + rj), mi * mj / (mi + mj)));
            c.shapes.push(set.params[set.kinds[b] as usize].shape(ri, rj));
        }
    }

    /// The bond stage: every bonded pair's linear part and intact bond from the positions
    /// (full step) and mid-step velocities, increments over `dt` [s] (0 re-evaluates the
    /// stored loads without advancing them); loads added in bond order, breakages recorded.
    ///
    /// Fails, like an ordinary contact, when a linear part's overlap beyond its reference
    /// exceeds `settings.max_overlap_ratio` of the smaller radius (first such bond reported).
    pub(super) fn bond_stage(&mut self, dt: f64) -> DemResult<()> {
        let c = &mut self.bonded;
        let nb = c.set.len();
        c.step_breakage = 0.0;
        if nb == 0 {
            return Ok(());
        }
        if c.consts.len() != nb {
            self.refresh_bond_constants();
        }
        let c = &mut self.bonded;
        c.out.resize(nb, BondedOut::default());
        c.events.resize(nb, None);
        let s = &self.spheres;
        let time = self.time;
        let energy = self.settings.track_energy;
        let set = &mut c.set;
        let (pairs, kinds, params) = (&set.pairs, &set.kinds, &set.params);
        let (consts, shapes) = (&c.consts, &c.shapes);
        set.states
            .par_iter_mut()
            .zip(c.reference.par_iter_mut())
            .zip(c.shear.par_iter_mut())
            .zip(c.out.par_iter_mut())
            .zip(c.events.par_iter_mut())
            .enumerate()
            .for_each(|(b, ((((state, reference), shear), out), event))| {
                let [i, j] = pairs[b].map(|k| k as usize);
                let d = s.pos[i] - s.pos[j];
                // One distance for both parts (|pos_j - pos_i| is |d| to the bit).
                let sep = PairSeparation { i, j, d, dist: d.norm() };
                *out = linear_part(s, &sep, &consts[b], (reference, shear), state.broken, dt);
                let p = &params[kinds[b] as usize];
                let kin = PairKinematics {
                    centre1: s.pos[i],
                    centre2: s.pos[j],
                    radius1: s.radius[i],
                    radius2: s.radius[j],
                    velocity1: s.vel[i],
                    velocity2: s.vel[j],
                    angular_velocity1: s.omega[i],
                    angular_velocity2: s.omega[j],
                    dt,
                };
                let u = update_shaped(state, p, &shapes[b], &kin, sep.dist);
                if !state.broken {
                    out.f += u.loads.force1;
                    out.t1 += u.loads.moment1;
                    out.t2 += u.loads.moment2;
                    out.active = true;
                    if energy {
                        out.bond_strain = state.strain_energy(p, &shapes[b].geometry);
                    }
                }
                *event = u.broken;
            });
        for (b, e) in c.events.iter().enumerate() {
            if let Some(event) = e {
                set.breakage_energy += event.energy;
                c.step_breakage += event.energy;
                set.breaks.push(BreakRecord {
                    time,
                    bond: b as u32,
                    spheres: set.pairs[b],
                    grain: set.grains[b],
                    event: *event,
                });
            }
        }
        let s = &mut self.spheres;
        let st = &mut self.stats;
        let ratio = self.settings.max_overlap_ratio;
        let mut too_deep = None;
        let mut strain = 0.0;
        for (b, o) in c.out.iter().enumerate() {
            // The ledger's bond energy, as `BondSet::strain_energy` sums it.
            if !set.states[b].broken {
                strain += o.bond_strain;
            }
            let [i, j] = set.pairs[b].map(|k| k as usize);
            s.force[i] += o.f;
            s.force[j] -= o.f;
            s.torque[i] += o.t1;
            s.torque[j] += o.t2;
            st.slip += o.slip;
            st.dash += o.dash;
            st.strain += o.strain;
            if o.active {
                st.pair_contacts += 1;
                st.sum_force += o.f.norm();
            }
            let bound = ratio * s.radius[i].min(s.radius[j]);
            if too_deep.is_none() && o.dn > bound {
                too_deep = Some(DemError::ExcessiveOverlap { i, j, overlap: o.dn, bound, step: self.step_count });
            }
            st.max_overlap = st.max_overlap.max(o.dn);
        }
        c.stage_strain = strain;
        too_deep.map_or(Ok(()), Err)
    }

    /// Each bonded pair's springs on each of its two spheres, for the critical time step:
    /// `add(sphere, springs)`. Intact bonds act in parallel with the linear part (normal
    /// `kn + kn_b A`, shear `ks + ks_b A`, bending `kn_b I`, twist `ks_b J`); broken ones are
    /// the linear part alone.
    pub(super) fn for_each_bond_spring(&self, mut add: impl FnMut(usize, &BondSpring)) {
        let s = &self.spheres;
        let set = &self.bonded.set;
        let nm = self.materials.len();
        for (b, state) in set.states.iter().enumerate() {
            let [i, j] = set.pairs[b].map(|k| k as usize);
            let law = &self.laws[s.material[i].0 as usize * nm + s.material[j].0 as usize];
            let (ri, rj) = (s.radius[i], s.radius[j]);
            let consts = ContactConsts::new(law, ri * rj / (ri + rj), 1.0);
            let d = s.pos[i] - s.pos[j];
            let dist = d.norm();
            let dn = (ri + rj - dist).max(0.0);
            let normal = if dist > 0.0 { d / dist } else { Vec3::z() };
            let mut sp = BondSpring {
                point: s.pos[j] + normal * (rj - 0.5 * dn),
                normal,
                kn: normal_stiffness(&consts, dn.max(1e-3 * ri.min(rj))),
                ks: consts.c_kt,
                bond: None,
            };
            if !state.broken {
                sp.bond = Some(set.params[set.kinds[b] as usize].stiffness(ri, rj));
            }
            add(i, &sp);
            add(j, &sp);
        }
    }
}

/// One bonded pair's springs at its contact point, for the critical time step.
#[derive(serde::Serialize, serde::Deserialize)]
pub(super) struct BondSpring {
    /// Contact point: the middle of the overlap [m].
    pub point: Vec3,
    /// Unit normal along the line of centres (from the second sphere to the first).
    pub normal: Vec3,
    /// Linear part's normal stiffness [N/m].
    pub kn: f64,
    /// Linear part's shear stiffness [N/m].
    pub ks: f64,
    /// The intact bond's stiffnesses (none once broken).
    pub bond: Option<crate::bond::BondStiffness>,
}

impl BondSpring {
    /// On a free sphere of radius `r` [m]: translational `kn + max(kn_b A, ks_b A)` [N/m] and
    /// rotational `max(kn_b I, ks_b J) + max(ks, ks_b A) r^2` [N m/rad] (the estimate the
    /// bonded clusters have used since their first session).
    pub fn on_free_sphere(&self, r: f64) -> (f64, f64) {
        match &self.bond {
            Some(k) => (self.kn + k.axial.max(k.shear), k.bending.max(k.twist) + self.ks.max(k.shear) * r * r),
            None => (self.kn, self.ks * r * r),
        }
    }
}

/// The linear part of bonded pair (i, j): the pair's law on `overlap - reference`, lever arms
/// from the real overlap. Drops the reference of a broken bond once the surfaces separate.
/// `history` is the pair's reference overlap [m] and shear state.
fn linear_part(
    s: &crate::spheres::SphereSet,
    sep: &PairSeparation,
    consts: &ContactConsts,
    history: (&mut f64, &mut Vec3),
    broken: bool,
    dt: f64,
) -> BondedOut {
    let (reference, shear) = history;
    let PairSeparation { i, j, d, dist } = *sep;
    let (ri, rj) = (s.radius[i], s.radius[j]);
    let overlap = ri + rj - dist;
    if broken && overlap < 0.0 {
        *reference = 0.0;
    }
    let dn = overlap - *reference;
    if dn <= 0.0 || dist == 0.0 {
        *shear = Vec3::zeros();
        return BondedOut::default();
    }
    let n = d / dist;
    let (cri, crj) = (ri - 0.5 * overlap, rj - 0.5 * overlap);
    let inp = ContactInput { n, dn, vr: s.vel[i] - s.vel[j], wr: s.omega[i] * cri + s.omega[j] * crj };
    let o: ContactOutput = contact_force(consts, &inp, shear, dt);
    BondedOut {
        f: o.f,
        t1: -o.tor * cri,
        t2: -o.tor * crj,
        slip: o.slip,
        dash: o.dash,
        strain: o.strain,
        active: true,
        dn,
        bond_strain: 0.0,
    }
}
