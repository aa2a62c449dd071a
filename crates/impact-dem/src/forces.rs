//! The force stage: every contact's force (sphere-sphere then sphere-wall) and their sum on
//! each sphere. Pairs run in two fixed partitions, each scattering into its own load buffer in
//! pair order (a touching search, then the Hertz lane kernel or the one-pair kernel); the sums
//! are formed in a fixed order, so the results do not depend on the thread count.

use rayon::prelude::*;

use crate::Vec3;
use crate::contact::{ContactInput, ContactOutput, Roots, contact_force, contact_force_with};
use crate::hertz_block::{
    HertzBlock, LANES, compute_forces_only, compute_with_energy, linear_forces_only, linear_with_energy,
};
use crate::integrate::block_len;
use crate::material::ContactConsts;
use crate::pairs::{PairStore, WallContacts, WallResult};
use crate::spheres::SphereSet;
use crate::walls::Wall;

/// Pairs per statistics chunk. Float sums are formed per chunk then chained in chunk order,
/// so they do not depend on how rayon splits the work. NOTE: both paths must use it.
pub(crate) const CHUNK: usize = 2048;

/// Totals of one force evaluation.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct ForceStats {
    /// Touching sphere-sphere contacts.
    pub pair_contacts: usize,
    /// Touching sphere-wall contacts.
    pub wall_contacts: usize,
    /// Slip energy of this step [J].
    pub slip: f64,
    /// Dashpot energy of this step [J].
    pub dash: f64,
    /// Current strain energy [J].
    pub strain: f64,
    /// Sum of contact force magnitudes [N].
    pub sum_force: f64,
    /// Largest overlap [m].
    pub max_overlap: f64,
    /// First pair over its overlap limit.
    pub bad_pair: Option<usize>,
    /// First wall contact over its overlap limit.
    pub bad_wall: Option<usize>,
}

impl ForceStats {
    #[inline(always)]
    fn add_contact(&mut self, out: &ContactOutput, dn: f64, want: Want) {
        if want.energy {
            self.slip += out.slip;
            self.dash += out.dash;
            self.strain += out.strain;
        }
        if want.force_sum {
            self.sum_force += out.f.norm();
        }
        if dn > self.max_overlap {
            self.max_overlap = dn;
        }
    }

    fn chain(&mut self, o: &ForceStats) {
        self.pair_contacts += o.pair_contacts;
        self.wall_contacts += o.wall_contacts;
        self.slip += o.slip;
        self.dash += o.dash;
        self.strain += o.strain;
        self.sum_force += o.sum_force;
        self.max_overlap = self.max_overlap.max(o.max_overlap);
        if self.bad_pair.is_none() {
            self.bad_pair = o.bad_pair;
        }
        if self.bad_wall.is_none() {
            self.bad_wall = o.bad_wall;
        }
    }
}

/// Which optional statistics the caller needs (they cost time in the hot loop).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Want {
    /// Slip, dashpot and strain energy sums.
    pub energy: bool,
    /// Sum of contact force magnitudes (for the unbalanced-force ratio).
    pub force_sum: bool,
}

/// Hot per-sphere data of the pair loop packed in one record (one or two cache lines per
/// sphere instead of four arrays), refreshed at the start of each force stage.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, Default)]
pub(crate) struct Hot {
    x: Vec3,
    r: f64,
    v: Vec3,
    w: Vec3,
}

impl Hot {
    #[inline(always)]
    pub(crate) fn new(x: Vec3, r: f64, v: Vec3, w: Vec3) -> Self {
        Self { x, r, v, w }
    }
}

impl ForceScratch {
    /// Indices of the touching pairs of the last force stage that recorded them
    /// ([`StepInputs::touching`]), partition 0's then partition 1's: together in pair order.
    pub(crate) fn touching(&self) -> [&[u32]; PARTS] {
        [&self.chunks[0].touching, &self.chunks[1].touching]
    }

    /// The hot records for the drift to write (sized to `n`); the next force stage uses them
    /// as they are. NOTE: only for a drift that is followed by the force stage of that step
    /// with no change of sphere state in between.
    pub(crate) fn hot_for_drift(&mut self, n: usize) -> &mut [Hot] {
        self.hot.resize(n, Hot::default());
        self.hot_fresh = true;
        &mut self.hot
    }

    /// Forgets written hot records (state may have changed since).
    pub(crate) fn invalidate_hot(&mut self) {
        self.hot_fresh = false;
    }
}

fn refresh_hot(s: &SphereSet, hot: &mut Vec<Hot>) {
    hot.resize(s.len(), Hot::default());
    let block = block_len(s.len());
    hot.par_chunks_mut(block).enumerate().for_each(|(c, hs)| {
        let o = c * block;
        for (k, h) in hs.iter_mut().enumerate() {
            let i = o + k;
            *h = Hot { x: s.pos[i], r: s.radius[i], v: s.vel[i], w: s.omega[i] };
        }
    });
}

/// Read-only view of what the wall kernel needs.
pub(crate) struct ForceCtx<'a> {
    pub pos: &'a [Vec3],
    pub vel: &'a [Vec3],
    pub omega: &'a [Vec3],
    pub radius: &'a [f64],
    pub walls: &'a [Wall],
    pub dt: f64,
}

#[derive(serde::Serialize, serde::Deserialize)]
struct WallEval {
    out: ContactOutput,
    cri: f64,
    cp: Vec3,
    dn: f64,
}

#[inline(always)]
fn eval_wall(ctx: &ForceCtx, wc: &WallContacts, k: usize, shear: &mut Vec3) -> Option<WallEval> {
    let s = wc.sphere[k] as usize;
    let wall = &ctx.walls[wc.wall[k] as usize];
    let x = ctx.pos[s];
    let r = ctx.radius[s];
    let hit = match wall.hit(&x, r) {
        Some(h) if h.dn > 0.0 => h,
        _ => {
            *shear = Vec3::zeros();
            return None;
        }
    };
    let cri = r - 0.5 * hit.dn;
    let inp = ContactInput { n: hit.n, dn: hit.dn, vr: ctx.vel[s] - wall.velocity, wr: ctx.omega[s] * cri };
    let out = contact_force(&wc.consts[k], &inp, shear, ctx.dt);
    Some(WallEval { out, cri, cp: x - hit.n * cri, dn: hit.dn })
}

/// Per-step scalars of the force stage.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy)]
pub(crate) struct StepInputs {
    /// Gravity [m/s^2].
    pub gravity: Vec3,
    /// Time step [s].
    pub dt: f64,
    /// Optional statistics.
    pub want: Want,
    /// Record the touching pairs' indices ([`ForceScratch::touching`], for the rolling stage).
    pub touching: bool,
}

/// Computes all contact forces and the unbalanced force of every sphere.
pub(crate) fn compute_forces(
    s: &mut SphereSet,
    pairs: &mut PairStore,
    wc: &mut WallContacts,
    walls: &mut [Wall],
    step: StepInputs,
    scratch: &mut ForceScratch,
) -> ForceStats {
    let StepInputs { gravity, dt, want, touching } = step;
    for w in walls.iter_mut() {
        w.force = Vec3::zeros();
        w.torque = Vec3::zeros();
    }
    let mut stats = ForceStats::default();
    if !std::mem::take(&mut scratch.hot_fresh) {
        refresh_hot(s, &mut scratch.hot);
    }
    // The wall contacts are computed within the pair stage's two tasks (one fork-join
    // less a step); their loads are added after the sums below, as before.
    let mut wshear = std::mem::take(&mut wc.shear);
    let mut wres = std::mem::take(&mut wc.res);
    {
        let SphereSet { pos, vel, omega, radius, .. } = &*s;
        let ctx = ForceCtx { pos, vel, omega, radius, walls, dt };
        let job = WallJob { ctx: &ctx, wc, want, res: &mut wres, shear: &mut wshear };
        pair_stage(pairs, (dt, want, touching), scratch, &mut stats, job);
    }
    wc.shear = wshear;
    wc.res = wres;
    // NOTE: fixed summation order for every sphere: gravity, partition 0, partition 1, walls.
    let ForceScratch { loads, lo1, .. } = scratch;
    let lo1 = *lo1;
    let (l0, l1) = loads.split_at_mut(1);
    let (l0, l1) = (&mut l0[0], &mut l1[0]);
    let SphereSet { force, torque, mass, .. } = s;
    // Any blocking gives the same sums (one sphere at a time).
    let block = block_len(force.len());
    force
        .par_chunks_mut(block)
        .zip(torque.par_chunks_mut(block))
        .zip(l0.par_chunks_mut(block).zip(l1.par_chunks_mut(block)))
        .enumerate()
        .for_each(|(c, ((fs, ts), (l0s, l1s)))| {
            crate::stage_timers::block(c == 0, || {
                let o = c * block;
                for (k, (f, t)) in fs.iter_mut().zip(ts.iter_mut()).enumerate() {
                    let i = o + k;
                    // NOTE: the buffers are cleared as they are read (the lines are in cache
                    // then), so the next pair stage starts from +0.0 without a zeroing pass.
                    let a = std::mem::take(&mut l0s[k]);
                    // Below `lo1` partition 1 adds nothing. Leaving out its +0.0 is exact: a
                    // sum started at +0.0 is never -0.0, so x + 0.0 == x here.
                    if i < lo1 {
                        *f = gravity * mass[i] + a[0];
                        *t = a[1];
                    } else {
                        let b = std::mem::take(&mut l1s[k]);
                        *f = gravity * mass[i] + a[0] + b[0];
                        *t = a[1] + b[1];
                    }
                }
            })
        });
    crate::stage_timers::stage(2);
    wall_loads(s, wc, walls, &mut stats);
    stats
}

/// Pair partitions. NOTE: a constant, not the thread count: each partition scatters into its
/// own load buffer in pair order and the buffers are added in partition order, so the sums
/// are the same for any number of threads (two threads use both partitions at once).
const PARTS: usize = 2;

/// What `process_range` reads.
#[derive(Clone, Copy)]
struct RangeCtx<'a> {
    dt: f64,
    want: Want,
    hot: &'a [Hot],
    pairs: &'a PairStore,
    /// Some pair uses Hertz (its overlap roots are needed).
    hertz: bool,
    /// Every pair uses the one table entry (its constants are filled into the lanes once).
    uniform: bool,
    /// Record the touching pairs' indices in [`ChunkScratch::touching`].
    touching: bool,
}

/// Pairs per sub-range of the touching search: at most one lane block of touching pairs,
/// few enough that the spheres the search reads are still in L1 for the gather.
const SUB: usize = LANES;

/// The touching pairs of one sub-range in lane form. A first branch-free pass over the
/// sub-range finds them (in pair order), vector loops take the distance terms, and the
/// gather, the lane kernel and the scatter then run only over touching pairs.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Default)]
pub(crate) struct ChunkScratch {
    #[serde(skip)]
    lanes: Box<Lanes>,
    /// Indices of the partition's touching pairs this step, in pair order (when recorded).
    touching: Vec<u32>,
}

/// Per-lane data of one sub-range (lane `l` is its `l`-th touching pair).
#[derive(Debug, Clone)]
struct Lanes {
    /// Index in the sub-range of each touching pair.
    k: [u32; SUB],
    /// Index in the sub-range of each pair apart.
    apart: [u32; SUB],
    /// Squared centre distance [m^2] after the search, 1 / centre distance [1/m] after the
    /// distance pass.
    inv: [f64; SUB],
    /// Sum of the radii [m].
    rsum: [f64; SUB],
    /// Lever arms r_i - dn/2 and r_j - dn/2 [m].
    cr: [[f64; 2]; SUB],
    /// Kernel lanes (the distance pass writes `dn`, `sq`, `qd`).
    block: HertzBlock,
}

impl Default for Lanes {
    fn default() -> Self {
        Self {
            k: [0; SUB],
            apart: [0; SUB],
            inv: [0.0; SUB],
            rsum: [0.0; SUB],
            cr: [[0.0; 2]; SUB],
            block: HertzBlock::default(),
        }
    }
}

impl Lanes {
    /// Pass 1: touching pairs of the sub-range `base .. base + shear.len()` (a pair apart
    /// loses its history); returns their count.
    #[inline(always)]
    fn find_touching(&mut self, rc: &RangeCtx, base: usize, shear: &mut [Vec3]) -> usize {
        let m = shear.len().min(SUB);
        let (pi, pj) = (&rc.pairs.i[base..base + m], &rc.pairs.j[base..base + m]);
        let hot = rc.hot;
        let (mut cnt, mut apart) = (0, 0);
        for k in 0..m {
            let (ha, hb) = (&hot[pi[k] as usize], &hot[pj[k] as usize]);
            let d = ha.x - hb.x;
            let rsum = ha.r + hb.r;
            let d2 = d.dot(&d);
            // NOTE: a NaN distance counts as touching, as it always did.
            let touch = !(d2 >= rsum * rsum);
            // Both lists get the index, each keeps it only when it is theirs: no branch
            // (`% SUB` is exact, the counts stay below `m`, and lets the compiler drop the
            // bounds checks).
            self.k[cnt % SUB] = k as u32;
            self.apart[apart % SUB] = k as u32;
            self.inv[cnt % SUB] = d2;
            self.rsum[cnt % SUB] = rsum;
            cnt += touch as usize;
            apart += !touch as usize;
        }
        // A pair apart loses its history. Rarely taken (only pairs that just separated hold
        // one), so the branch predicts well and no other pair's history is stored.
        // NOTE: bits, not ==, so a -0.0 history is also made +0.0 as before.
        for &k in &self.apart[..apart] {
            let sh = &mut shear[k as usize];
            if (sh.x.to_bits() | sh.y.to_bits() | sh.z.to_bits()) != 0 {
                *sh = Vec3::zeros();
            }
        }
        cnt
    }

    /// Pass 2: distance, overlap and its roots of the `cnt` touching pairs (vector loops).
    #[inline(always)]
    fn distance_terms(&mut self, cnt: usize, hertz: bool) {
        let b = &mut self.block;
        let (inv, rs, dn) = (&mut self.inv[..cnt], &self.rsum[..cnt], &mut b.dn[..cnt]);
        for ((inv, rs), dn) in inv.iter_mut().zip(rs).zip(dn.iter_mut()) {
            let dist = inv.sqrt();
            *inv = 1.0 / dist;
            *dn = rs - dist;
        }
        if hertz {
            let (dn, sq, qd) = (&b.dn[..cnt], &mut b.sq[..cnt], &mut b.qd[..cnt]);
            for ((dn, sq), qd) in dn.iter().zip(sq.iter_mut()).zip(qd.iter_mut()) {
                let s = dn.sqrt();
                *sq = s;
                *qd = s.sqrt();
            }
        }
    }

    /// Fills the constants of every lane with `c` (a list with one table entry: then the
    /// gather leaves them alone).
    fn fill_consts(&mut self, c: &ContactConsts) {
        let b = &mut self.block;
        b.ckn.fill(c.c_kn);
        b.ckt.fill(c.c_kt);
        b.cgn.fill(c.c_gn);
        b.cgt.fill(c.c_gt);
        b.mu.fill(c.mu);
        b.nt.fill(if c.no_tension { 1.0 } else { 0.0 });
    }

    /// All `cnt` touching pairs of the sub-range at `base` use one law kind.
    fn one_kind(&self, pairs: &PairStore, base: usize, cnt: usize) -> bool {
        let kind = pairs.consts(base + self.k[0] as usize).kind;
        self.k[..cnt].iter().all(|&k| pairs.consts(base + k as usize).kind == kind)
    }
}

/// Computes the pairs `base .. base + shear.len()` and scatters each touching pair's force
/// and moments into `load` in pair order.
#[inline(always)]
fn process_range<const ENERGY: bool>(
    rc: &RangeCtx,
    base: usize,
    shear: &mut [Vec3],
    part: &mut ForceStats,
    cs: &mut ChunkScratch,
    load: &mut [[Vec3; 2]],
) {
    // NOTE: a compile-time energy flag lets the compiler drop the energy arithmetic.
    let lanes = &mut *cs.lanes;
    // The statistics still add up in pair order over the whole chunk.
    for (s, shear) in shear.chunks_mut(SUB).enumerate() {
        let base = base + s * SUB;
        let cnt = lanes.find_touching(rc, base, shear);
        if cnt == 0 {
            continue;
        }
        if rc.touching {
            cs.touching.extend(lanes.k[..cnt].iter().map(|&k| (base + k as usize) as u32));
        }
        lanes.distance_terms(cnt, rc.hertz);
        // One law for the whole block: its lane kernel; else pair by pair.
        if rc.uniform || lanes.one_kind(rc.pairs, base, cnt) {
            lane_block::<ENERGY>(rc, base, cnt, shear, part, lanes, &mut *load);
        } else {
            for t in 0..cnt {
                one_pair::<ENERGY>(rc, base, t, shear, part, lanes, &mut *load);
            }
        }
    }
}

/// Touching pair `t` of the sub-range through the one-pair kernel.
#[inline(always)]
fn one_pair<const ENERGY: bool>(
    rc: &RangeCtx,
    base: usize,
    t: usize,
    shear: &mut [Vec3],
    part: &mut ForceStats,
    lanes: &Lanes,
    load: &mut [[Vec3; 2]],
) {
    let RangeCtx { dt, want, hot, pairs, .. } = *rc;
    let want = Want { energy: ENERGY, ..want };
    let k = lanes.k[t] as usize;
    let p = base + k;
    let (a, b) = (pairs.i[p] as usize, pairs.j[p] as usize);
    let (ha, hb) = (&hot[a], &hot[b]);
    let d = ha.x - hb.x;
    let n = d * lanes.inv[t];
    let dn = lanes.block.dn[t];
    let cri = ha.r - 0.5 * dn;
    let crj = hb.r - 0.5 * dn;
    let inp = ContactInput { n, dn, vr: ha.v - hb.v, wr: ha.w * cri + hb.w * crj };
    let ci = pairs.cidx[p] as usize;
    let roots = Roots { sq: lanes.block.sq[t], qd: lanes.block.qd[t] };
    let out = contact_force_with(&pairs.table[ci], &inp, &mut shear[k], dt, roots);
    account(part, &out, dn, pairs.table_limit[ci], p, want);
    let la = &mut load[a];
    la[0] += out.f;
    la[1] += out.tor * (-cri);
    let lb = &mut load[b];
    lb[0] -= out.f;
    lb[1] += out.tor * (-crj);
}

/// The `cnt` touching pairs of the sub-range at `base` (all of one law kind) through its
/// lane kernel: gather, compute, then account and scatter in pair order (the same order as
/// `one_pair`).
#[inline(always)]
#[allow(clippy::needless_range_loop)] // one lane index over several arrays
fn lane_block<const ENERGY: bool>(
    rc: &RangeCtx,
    base: usize,
    cnt: usize,
    shear: &mut [Vec3],
    part: &mut ForceStats,
    lanes: &mut Lanes,
    load: &mut [[Vec3; 2]],
) {
    let RangeCtx { dt, want, hot, pairs, uniform, .. } = *rc;
    let m = shear.len();
    let (pi, pj) = (&pairs.i[base..base + m], &pairs.j[base..base + m]);
    let Lanes { k: ks, inv, cr, block: hb_, .. } = lanes;
    for l in 0..cnt {
        let k = ks[l] as usize;
        let (a, b) = (pi[k] as usize, pj[k] as usize);
        let (ha, hb) = (&hot[a], &hot[b]);
        let d = ha.x - hb.x;
        let n = d * inv[l];
        let dn = hb_.dn[l];
        let cri = ha.r - 0.5 * dn;
        let crj = hb.r - 0.5 * dn;
        cr[l] = [cri, crj];
        let vr = ha.v - hb.v;
        let wr = ha.w * cri + hb.w * crj;
        let s = shear[k];
        hb_.nx[l] = n.x;
        hb_.ny[l] = n.y;
        hb_.nz[l] = n.z;
        hb_.vrx[l] = vr.x;
        hb_.vry[l] = vr.y;
        hb_.vrz[l] = vr.z;
        hb_.wrx[l] = wr.x;
        hb_.wry[l] = wr.y;
        hb_.wrz[l] = wr.z;
        hb_.sx[l] = s.x;
        hb_.sy[l] = s.y;
        hb_.sz[l] = s.z;
        if !uniform {
            let c = pairs.consts(base + k);
            hb_.ckn[l] = c.c_kn;
            hb_.ckt[l] = c.c_kt;
            hb_.cgn[l] = c.c_gn;
            hb_.cgt[l] = c.c_gt;
            hb_.mu[l] = c.mu;
            hb_.nt[l] = if c.no_tension { 1.0 } else { 0.0 };
        }
    }
    let hertz = pairs.consts(base + ks[0] as usize).kind == 1;
    match (hertz, ENERGY) {
        (true, true) => compute_with_energy(hb_, cnt, dt),
        (true, false) => compute_forces_only(hb_, cnt, dt),
        (false, true) => linear_with_energy(hb_, cnt, dt),
        (false, false) => linear_forces_only(hb_, cnt, dt),
    }
    for l in 0..cnt {
        let k = ks[l] as usize;
        let (a, b) = (pi[k] as usize, pj[k] as usize);
        shear[k] = Vec3::new(hb_.sx[l], hb_.sy[l], hb_.sz[l]);
        let f = Vec3::new(hb_.fx[l], hb_.fy[l], hb_.fz[l]);
        let tor = Vec3::new(hb_.tx[l], hb_.ty[l], hb_.tz[l]);
        let [cri, crj] = cr[l];
        let la = &mut load[a];
        la[0] += f;
        la[1] += tor * (-cri);
        let lb = &mut load[b];
        lb[0] -= f;
        lb[1] += tor * (-crj);
    }
    // The statistics, each summed in pair order as `account` would.
    part.pair_contacts += cnt;
    if ENERGY {
        for l in 0..cnt {
            part.slip += hb_.slip[l];
            part.dash += hb_.dash[l];
            part.strain += hb_.strain[l];
        }
    }
    if want.force_sum {
        for l in 0..cnt {
            part.sum_force += Vec3::new(hb_.fx[l], hb_.fy[l], hb_.fz[l]).norm();
        }
    }
    let mut mx = part.max_overlap;
    for &dn in &hb_.dn[..cnt] {
        if dn > mx {
            mx = dn;
        }
    }
    part.max_overlap = mx;
    if part.bad_pair.is_none() {
        for l in 0..cnt {
            let p = base + ks[l] as usize;
            if hb_.dn[l] > pairs.limit(p) {
                part.bad_pair = Some(p);
                break;
            }
        }
    }
}

/// The reference kernel: one pass, one pair at a time (`isa::set_reference_pair_kernel`).
#[inline(always)]
fn process_range_reference<const ENERGY: bool>(
    rc: &RangeCtx,
    base: usize,
    shear: &mut [Vec3],
    (part, touching): (&mut ForceStats, &mut Vec<u32>),
    load: &mut [[Vec3; 2]],
) {
    let RangeCtx { dt, want, hot, pairs, .. } = *rc;
    let want = Want { energy: ENERGY, ..want };
    let m = shear.len();
    let (pi, pj) = (&pairs.i[base..base + m], &pairs.j[base..base + m]);
    for (k, sh) in shear.iter_mut().enumerate() {
        let p = base + k;
        let (a, b) = (pi[k] as usize, pj[k] as usize);
        let ci = pairs.cidx[p] as usize;
        let (ha, hb) = (&hot[a], &hot[b]);
        let d = ha.x - hb.x;
        let rsum = ha.r + hb.r;
        let d2 = d.dot(&d);
        if d2 >= rsum * rsum {
            *sh = Vec3::zeros();
            continue;
        }
        if rc.touching {
            touching.push(p as u32);
        }
        let dist = d2.sqrt();
        let n = d * (1.0 / dist);
        let dn = rsum - dist;
        let cri = ha.r - 0.5 * dn;
        let crj = hb.r - 0.5 * dn;
        let inp = ContactInput { n, dn, vr: ha.v - hb.v, wr: ha.w * cri + hb.w * crj };
        let out = contact_force(&pairs.table[ci], &inp, sh, dt);
        account(part, &out, dn, pairs.table_limit[ci], p, want);
        let la = &mut load[a];
        la[0] += out.f;
        la[1] += out.tor * (-cri);
        let lb = &mut load[b];
        lb[0] -= out.f;
        lb[1] += out.tor * (-crj);
    }
}

#[inline(always)]
fn account(part: &mut ForceStats, o: &ContactOutput, dn: f64, limit: f64, p: usize, want: Want) {
    part.pair_contacts += 1;
    part.add_contact(o, dn, want);
    if dn > limit && part.bad_pair.is_none() {
        part.bad_pair = Some(p);
    }
}

/// One partition's share of the pair stage.
struct Partition<'a> {
    /// First pair of the partition.
    base: usize,
    shear: &'a mut [Vec3],
    /// Loads of every sphere, all +0.0 on entry (the sum pass clears what it reads).
    load: &'a mut [[Vec3; 2]],
    cs: &'a mut ChunkScratch,
}

crate::isa::dispatch! {
    /// Pairs of one partition, chunk by chunk, scattered into its load buffer.
    fn run_partition(rc: &RangeCtx, part: Partition) -> ForceStats => run_partition_body
}

#[inline(always)]
fn run_partition_body(rc: &RangeCtx, part: Partition) -> ForceStats {
    let Partition { base, shear, load, cs } = part;
    if rc.uniform {
        cs.lanes.fill_consts(&rc.pairs.table[0]);
    }
    cs.touching.clear();
    let mut stats = ForceStats::default();
    let m = shear.len();
    let mut start = 0;
    while start < m {
        let end = (start + CHUNK).min(m);
        let mut part = ForceStats::default();
        let sh = &mut shear[start..end];
        if crate::isa::reference_pair_kernel() {
            if rc.want.energy {
                process_range_reference::<true>(rc, base + start, sh, (&mut part, &mut cs.touching), load);
            } else {
                process_range_reference::<false>(rc, base + start, sh, (&mut part, &mut cs.touching), load);
            }
        } else if rc.want.energy {
            process_range::<true>(rc, base + start, sh, &mut part, cs, load);
        } else {
            process_range::<false>(rc, base + start, sh, &mut part, cs, load);
        }
        stats.chain(&part);
        start = end;
    }
    stats
}

/// First pair of partition 1: on a chunk boundary (so the statistics chunks do not depend
/// on it). Up to two chunks, the first chunk (the rule of the first releases, kept so small
/// scenes round as before); above, the boundary that best halves the estimated work, a
/// candidate test per pair plus `TOUCH_COST` tests per touching pair, with each chunk's
/// touching pairs counted at the rebuild (`touch`). In a settling bed the first spheres
/// (low down) touch more of their candidates, so halving the candidates left one task with
/// 1.4 to 1.6 times the other's work for much of the settle bench.
/// NOTE: a function of the pair list only, never of the thread count; it changes only at
/// rebuilds.
fn partition_split(m: usize, touch: &[u32]) -> usize {
    if m <= 2 * CHUNK {
        return ((m / PARTS).div_ceil(CHUNK) * CHUNK).min(m);
    }
    let chunks = m.div_ceil(CHUNK);
    if touch.len() != chunks {
        return (m / PARTS + CHUNK / 2) / CHUNK * CHUNK;
    }
    let work = |c: usize| ((CHUNK.min(m - c * CHUNK)) as u64) + TOUCH_COST * touch[c] as u64;
    let total: u64 = (0..chunks).map(work).sum();
    // Smallest |2 W(b) - W| over the inner boundaries b (first one on ties).
    let (mut best, mut best_err, mut acc) = (1, u64::MAX, 0u64);
    for b in 1..chunks {
        acc += work(b - 1);
        let err = (2 * acc).abs_diff(total);
        if err < best_err {
            (best, best_err) = (b, err);
        }
    }
    best * CHUNK
}

/// Cost of a touching pair in candidate tests (gather, lane kernel and scatter against the
/// touching test alone; from the settle bench's profile, about 4).
const TOUCH_COST: u64 = 4;

fn pair_stage(
    pairs: &mut PairStore,
    (dt, want, touching): (f64, Want, bool),
    scratch: &mut ForceScratch,
    stats: &mut ForceStats,
    walls: WallJob,
) {
    let n = scratch.hot.len();
    let m = pairs.len();
    let split = partition_split(m, &pairs.chunk_touch);
    let mut shear = std::mem::take(&mut pairs.shear);
    {
        let ForceScratch { hot, loads, chunks, lo1, .. } = scratch;
        *lo1 = if split < m { pairs.i[split] as usize } else { n };
        loads[0].resize(n, [Vec3::zeros(), Vec3::zeros()]);
        loads[1].resize(n, [Vec3::zeros(), Vec3::zeros()]);
        let rc = RangeCtx {
            dt,
            want,
            hot,
            pairs,
            hertz: pairs.table.iter().any(|c| c.kind == 1),
            uniform: pairs.table.len() == 1,
            touching,
        };
        let (s0, s1) = shear.split_at_mut(split);
        let (l0, l1) = loads.split_at_mut(1);
        let (c0, c1) = chunks.split_at_mut(1);
        let (c0, c1) = (&mut c0[0], &mut c1[0]);
        let (l0, l1) = (&mut l0[0], &mut l1[0]);
        // Each task also computes half of the wall contacts (each contact alone: exact).
        let WallJob { res, shear: wsh, .. } = walls;
        let wsplit = res.len() / 2;
        let (r0, r1) = res.split_at_mut(wsplit);
        let (w0, w1) = wsh.split_at_mut(wsplit);
        let job = WallJob { res: &mut [], shear: &mut [], ..walls };
        let (rc, job) = (&rc, &job);
        let (a, b) = rayon::join(
            move || {
                crate::stage_timers::block(true, move || {
                    let p0 = Partition { base: 0, shear: s0, load: l0, cs: &mut *c0 };
                    let st = run_partition(rc, p0);
                    wall_range(job, rc.hot, 0, r0, w0, &mut c0.lanes);
                    st
                })
            },
            move || {
                crate::stage_timers::block(false, move || {
                    let p1 = Partition { base: split, shear: s1, load: l1, cs: &mut *c1 };
                    let st = run_partition(rc, p1);
                    wall_range(job, rc.hot, wsplit, r1, w1, &mut c1.lanes);
                    st
                })
            },
        );
        crate::stage_timers::stage(1);
        stats.chain(&a);
        stats.chain(&b);
    }
    pairs.shear = shear;
}

/// Reusable buffers of the force stage.
#[derive(serde::Serialize, serde::Deserialize, Debug, Default, Clone)]
pub(crate) struct ForceScratch {
    hot: Vec<Hot>,
    /// `hot` was written by the drift of this step (then the force stage skips its refresh).
    hot_fresh: bool,
    loads: [Vec<[Vec3; 2]>; PARTS],
    chunks: [ChunkScratch; PARTS],
    /// First sphere of partition 1's pairs (its buffer is +0.0 below).
    lo1: usize,
}

/// The wall contacts' share of the pair stage's tasks.
struct WallJob<'a> {
    ctx: &'a ForceCtx<'a>,
    wc: &'a WallContacts,
    want: Want,
    /// Per-contact results (taken out of `wc` meanwhile).
    res: &'a mut [WallResult],
    /// Shear history (taken out of `wc` meanwhile).
    shear: &'a mut [Vec3],
}

/// Contacts `base .. base + res.len()` of the wall list, one lane block at a time (each
/// contact alone, so any split is exact). `lanes` is the task's pair scratch, free by then;
/// the spheres are read from their hot records (one or two cache lines a sphere).
fn wall_range(job: &WallJob, hot: &[Hot], base: usize, res: &mut [WallResult], shear: &mut [Vec3], lanes: &mut Lanes) {
    if crate::isa::reference_pair_kernel() {
        wall_range_reference(job, base, res, shear);
        return;
    }
    for (c, (res, shear)) in res.chunks_mut(SUB).zip(shear.chunks_mut(SUB)).enumerate() {
        wall_block(job, hot, base + c * SUB, res, shear, lanes);
    }
}

crate::isa::dispatch! {
    /// Up to `SUB` wall contacts from `base`: the touching ones gathered into lanes, their
    /// law's lane kernel (one contact at a time if the block mixes laws), the results.
    fn wall_block(
        job: &WallJob,
        hot: &[Hot],
        base: usize,
        res: &mut [WallResult],
        shear: &mut [Vec3],
        lanes: &mut Lanes,
    ) => wall_block_body
}

#[inline(always)]
#[allow(clippy::needless_range_loop)] // one lane index over several arrays
fn wall_block_body(
    job: &WallJob,
    hot: &[Hot],
    base: usize,
    res: &mut [WallResult],
    shear: &mut [Vec3],
    lanes: &mut Lanes,
) {
    let (ctx, wc, want) = (job.ctx, job.wc, job.want);
    let Lanes { k: ks, cr, block: b, .. } = lanes;
    let mut cnt = 0;
    for (k, (r, sh)) in res.iter_mut().zip(shear.iter_mut()).enumerate().take(SUB) {
        let q = base + k;
        let s = wc.sphere[q] as usize;
        let wall = &ctx.walls[wc.wall[q] as usize];
        let h = &hot[s];
        let (x, rad) = (h.x, h.r);
        let hit = match wall.hit(&x, rad) {
            Some(h) if h.dn > 0.0 => h,
            _ => {
                *sh = Vec3::zeros();
                r.touching = false;
                continue;
            }
        };
        let cri = rad - 0.5 * hit.dn;
        let vr = h.v - wall.velocity;
        let wr = h.w * cri;
        r.cp = x - hit.n * cri;
        r.dn = hit.dn;
        r.touching = true;
        let c = &wc.consts[q];
        ks[cnt] = k as u32;
        cr[cnt][0] = cri;
        b.nx[cnt] = hit.n.x;
        b.ny[cnt] = hit.n.y;
        b.nz[cnt] = hit.n.z;
        b.dn[cnt] = hit.dn;
        b.vrx[cnt] = vr.x;
        b.vry[cnt] = vr.y;
        b.vrz[cnt] = vr.z;
        b.wrx[cnt] = wr.x;
        b.wry[cnt] = wr.y;
        b.wrz[cnt] = wr.z;
        b.sx[cnt] = sh.x;
        b.sy[cnt] = sh.y;
        b.sz[cnt] = sh.z;
        b.ckn[cnt] = c.c_kn;
        b.ckt[cnt] = c.c_kt;
        b.cgn[cnt] = c.c_gn;
        b.cgt[cnt] = c.c_gt;
        b.mu[cnt] = c.mu;
        b.nt[cnt] = if c.no_tension { 1.0 } else { 0.0 };
        cnt += 1;
    }
    if cnt == 0 {
        return;
    }
    let kind = wc.consts[base + ks[0] as usize].kind;
    if !ks[..cnt].iter().all(|&k| wc.consts[base + k as usize].kind == kind) {
        for &k in &ks[..cnt] {
            let k = k as usize;
            wall_one(job, base + k, &mut res[k], &mut shear[k]);
        }
        return;
    }
    // The overlap's roots as `contact::Roots::of` takes them.
    for l in 0..cnt {
        let s = b.dn[l].sqrt();
        b.sq[l] = s;
        b.qd[l] = s.sqrt();
    }
    match (kind == 1, want.energy) {
        (true, true) => compute_with_energy(b, cnt, ctx.dt),
        (true, false) => compute_forces_only(b, cnt, ctx.dt),
        (false, true) => linear_with_energy(b, cnt, ctx.dt),
        (false, false) => linear_forces_only(b, cnt, ctx.dt),
    }
    for l in 0..cnt {
        let k = ks[l] as usize;
        shear[k] = Vec3::new(b.sx[l], b.sy[l], b.sz[l]);
        let f = Vec3::new(b.fx[l], b.fy[l], b.fz[l]);
        let tor = Vec3::new(b.tx[l], b.ty[l], b.tz[l]);
        let r = &mut res[k];
        r.f = f;
        r.t = tor * (-cr[l][0]);
        // NOTE: without energy tracking the energy terms are not computed (nor read).
        (r.slip, r.dash, r.strain) = if want.energy { (b.slip[l], b.dash[l], b.strain[l]) } else { (0.0, 0.0, 0.0) };
        r.f_mag = if want.force_sum { f.norm() } else { 0.0 };
    }
}

/// Wall contact `k` through the one-contact kernel.
#[inline(always)]
fn wall_one(job: &WallJob, k: usize, r: &mut WallResult, sh: &mut Vec3) {
    match eval_wall(job.ctx, job.wc, k, sh) {
        Some(e) => {
            *r = WallResult {
                f: e.out.f,
                t: e.out.tor * (-e.cri),
                cp: e.cp,
                dn: e.dn,
                touching: true,
                slip: e.out.slip,
                dash: e.out.dash,
                strain: e.out.strain,
                f_mag: if job.want.force_sum { e.out.f.norm() } else { 0.0 },
            };
        }
        None => r.touching = false,
    }
}

/// The reference path: every contact alone through the one-contact kernel.
fn wall_range_reference(job: &WallJob, base: usize, res: &mut [WallResult], shear: &mut [Vec3]) {
    for (k, (r, sh)) in res.iter_mut().zip(shear.iter_mut()).enumerate() {
        wall_one(job, base + k, r, sh);
    }
}

/// Adds the wall contacts' loads to the spheres and walls in list order, serially (they are
/// few), and their statistics.
fn wall_loads(s: &mut SphereSet, wc: &WallContacts, walls: &mut [Wall], stats: &mut ForceStats) {
    if wc.len() == 0 {
        return;
    }
    let mut part = ForceStats::default();
    for (k, r) in wc.res.iter().enumerate() {
        if !r.touching {
            continue;
        }
        let sph = wc.sphere[k] as usize;
        s.force[sph] += r.f;
        s.torque[sph] += r.t;
        let wall = &mut walls[wc.wall[k] as usize];
        let arm = r.cp - wall.reference_point();
        wall.force -= r.f;
        wall.torque -= arm.cross(&r.f);
        part.wall_contacts += 1;
        part.slip += r.slip;
        part.dash += r.dash;
        part.strain += r.strain;
        part.sum_force += r.f_mag;
        part.max_overlap = part.max_overlap.max(r.dn);
        if r.dn > wc.limit[k] && part.bad_wall.is_none() {
            part.bad_wall = Some(k);
        }
    }
    stats.chain(&part);
}

#[cfg(test)]
mod tests {
    use super::{CHUNK, TOUCH_COST, partition_split};

    #[test]
    fn partition_split_halves_the_estimated_work() {
        // Small lists keep the first releases' rule.
        assert_eq!(partition_split(3000, &[10, 10]), CHUNK);
        // Eight full chunks, no touching pair: the middle boundary.
        assert_eq!(partition_split(8 * CHUNK, &[0; 8]), 4 * CHUNK);
        // Every pair of the first two chunks touches: their work is (1 + TOUCH_COST) CHUNK
        // each, so 2 + 6 chunks of work 5 + 5 + 6 = 16 units; half (8) falls inside chunk
        // 1, and the boundaries 1 (5 against 11) and 2 (10 against 6) are 6 and 4 from an
        // even split: boundary 2.
        let c = CHUNK as u32;
        let mut touch = [0; 8];
        touch[..2].fill(c);
        assert_eq!(TOUCH_COST, 4);
        assert_eq!(partition_split(8 * CHUNK, &touch), 2 * CHUNK);
        // A stale count (other length) falls back to halving the pairs.
        assert_eq!(partition_split(8 * CHUNK, &[0; 3]), 4 * CHUNK);
    }
}
