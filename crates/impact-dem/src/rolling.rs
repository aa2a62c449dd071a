//! Rolling resistance (the bending part of PFC's `rrlinear` model): at every touching linear
//! sphere-sphere and sphere-wall contact a moment resists the relative rolling of the two
//! surfaces, an incremental spring of stiffness `k_r = ks R*^2` capped at `mu_r R* Fn`, with an
//! optional dashpot below the cap that never carries the total past it (Ai, Chen, Rotter and
//! Ooi 2011, "Assessment of rolling resistance models in discrete element simulations",
//! Powder Technology 206: without it the spring alone keeps a pack at rest oscillating).
//!
//! Why a stage of its own: sphere clumps roll where angular grains would interlock, so a pack
//! of a few spheres a grain creeps under gravity at the paper's stiffness (docs/grains.md);
//! rolling resistance is the physical effect that stands in for the lost angularity. It reads
//! only positions, spins and the pair list, so it runs after the contact forces (per pair in
//! parallel, the moments added in pair order), and costs nothing when no law has it. Bonded
//! pairs (intact or broken) and mesh walls do not get it.

use rayon::prelude::*;

use crate::Vec3;
use crate::forces::ForceStats;
use crate::material::ContactConsts;
use crate::pairs::{PairStore, WallContacts};
use crate::spheres::SphereSet;
use crate::walls::Wall;

/// One contact's rolling moment update. `m` is the stored moment on body i [N m], `n` the unit
/// normal from j to i, `w_rel` the relative spin w_i - w_j [rad/s], `fn_spring` the normal
/// spring force [N], `dt` the step [s] (0: the stored moment, no increment).
#[inline]
pub(crate) fn rolling_moment(
    c: &ContactConsts,
    n: Vec3,
    w_rel: Vec3,
    fn_spring: f64,
    m: &mut Vec3,
    dt: f64,
) -> RollingOut {
    // The stored moment turned with the contact plane (as the shear force); only the bending
    // part of the relative spin loads it (PFC: no twisting).
    let mut mt = crate::contact::into_plane(m, &n);
    let m_old = mt;
    let w_bend = w_rel - n * w_rel.dot(&n);
    mt -= w_bend * (c.c_kr * dt);
    let lim = c.c_mr * fn_spring.max(0.0);
    let m2 = mt.dot(&mt);
    let (mut slip, mut dash) = (0.0, 0.0);
    // The dashpot's part of the moment (zero at the cap).
    let mut damper = Vec3::zeros();
    if m2 > lim * lim {
        let m_new = if m2 > 0.0 { mt * (lim / m2.sqrt()) } else { mt };
        // As eq. 14 for the shear spring: the mean moment times the slip part of the
        // rotation, (M_new - M_trial) / k_r.
        slip = -0.5 * (m_old + m_new).dot(&(m_new - mt)) / c.c_kr;
        mt = m_new;
    } else if c.c_gr > 0.0 {
        // The dashpot only below the cap (Ai et al. 2011, type C with f = 0), and at most the
        // room the spring leaves below it, so the contact never carries more than the cap
        // (a fast spin would otherwise meet a dashpot moment far above it).
        let room = lim - m2.sqrt();
        let w2 = w_bend.dot(&w_bend);
        let gain = if c.c_gr * c.c_gr * w2 > room * room { room / w2.sqrt() } else { c.c_gr };
        damper = -w_bend * gain;
        dash = gain * w2 * dt;
    }
    *m = mt;
    RollingOut { moment: mt + damper, slip, dash, strain: 0.5 * mt.dot(&mt) / c.c_kr }
}

/// One contact's rolling result.
#[derive(serde::Serialize, serde::Deserialize, Debug, Default, Clone, Copy)]
pub(crate) struct RollingOut {
    /// Moment on body i (j gets the opposite) [N m].
    pub moment: Vec3,
    /// Energy lost to rolling slip this step [J].
    pub slip: f64,
    /// Energy lost in the rolling dashpot this step [J].
    pub dash: f64,
    /// Strain energy of the rolling spring [J].
    pub strain: f64,
}

impl RollingOut {
    fn add(&mut self, o: &RollingOut) {
        self.slip += o.slip;
        self.dash += o.dash;
        self.strain += o.strain;
    }
}

/// True when some contact constants of the lists carry rolling resistance.
pub(crate) fn any_rolling(pairs: &PairStore, wc: &WallContacts) -> bool {
    pairs.table.iter().chain(wc.consts.iter()).any(|c| c.c_kr > 0.0)
}

/// Pairs whose energy terms are summed together, the partial sums then added in order [-].
/// NOTE: a constant, not the thread count, so the energy sums are the same for any thread
/// count; the grouping by pair index keeps them what they were when every pair was walked.
const CHUNK: usize = 2048;

/// Touching pairs a parallel task of the pair part takes [-].
const TASK: usize = 512;

/// Reusable buffers of the rolling stage.
#[derive(serde::Serialize, serde::Deserialize, Debug, Default, Clone)]
pub(crate) struct RollingScratch {
    /// The touching pairs of this step, in pair order.
    touching: Vec<u32>,
    /// The pairs that may hold a moment: the touching pairs of the last step.
    held: Vec<u32>,
    /// `PairStore::rebuilds` when `held` was taken (its indices are valid while it holds).
    held_at: Option<u64>,
    /// Each touching pair's result, in `touching` order.
    res: Vec<PairRolling>,
    /// Energy partials of each chunk of `CHUNK` pairs.
    sums: Vec<RollingOut>,
}

/// One touching pair's rolling update.
#[derive(serde::Serialize, serde::Deserialize, Debug, Default, Clone, Copy)]
struct PairRolling {
    /// The stored moment after the step [N m].
    stored: Vec3,
    /// The moment and energy terms; `None` for a pair without rolling resistance.
    out: Option<RollingOut>,
}

/// Adds the rolling moments of every touching pair and plane/cylinder wall contact to the
/// spheres' torques (and the walls'); slip, dashpot and strain energy go to `stats`.
/// `touching` holds the pair stage's touching pairs (partition 0's, then 1's: in pair order).
/// Pairs apart lose their moment; the touching pairs' moments are computed in parallel and
/// added serially in pair order, then the wall contacts' in list order.
pub(crate) fn rolling_stage(
    s: &mut SphereSet,
    (pairs, wc): (&mut PairStore, &mut WallContacts),
    walls: &mut [Wall],
    (dt, stats): (f64, &mut ForceStats),
    (touching, scratch): ([&[u32]; 2], &mut RollingScratch),
) {
    let m = pairs.len();
    pairs.rolling.resize(m, Vec3::zeros());
    scratch.touching.clear();
    for part in touching {
        scratch.touching.extend_from_slice(part);
    }
    forget_apart(pairs, scratch);
    let t = scratch.touching.len();
    scratch.res.resize(t, PairRolling::default());
    {
        let (pos, radius, omega) = (&s.pos, &s.radius, &s.omega);
        let PairStore { i: pi, j: pj, cidx, table, rolling, .. } = &*pairs;
        scratch.touching.par_chunks(TASK).zip(scratch.res.par_chunks_mut(TASK)).for_each(|(ps, rs)| {
            for (&p, r) in ps.iter().zip(rs.iter_mut()) {
                let p = p as usize;
                let c = &table[cidx[p] as usize];
                let (i, j) = (pi[p] as usize, pj[p] as usize);
                let d = pos[i] - pos[j];
                let reach = radius[i] + radius[j];
                let d2 = d.dot(&d);
                if c.c_kr <= 0.0 || d2 >= reach * reach || d2 == 0.0 {
                    *r = PairRolling::default();
                    continue;
                }
                let dist = d2.sqrt();
                let mut stored = rolling[p];
                let o = rolling_moment(c, d / dist, omega[i] - omega[j], c.c_kn * (reach - dist), &mut stored, dt);
                *r = PairRolling { stored, out: Some(o) };
            }
        });
    }
    scratch.sums.clear();
    scratch.sums.resize(m.div_ceil(CHUNK), RollingOut::default());
    scatter(s, pairs, scratch);
    let mut sum = RollingOut::default();
    for part in &scratch.sums {
        sum.add(part);
    }
    std::mem::swap(&mut scratch.held, &mut scratch.touching);
    scratch.held_at = Some(pairs.rebuilds);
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
        let o = rolling_moment(&c, h.n, s.omega[x], c.c_kn * h.dn, m, dt);
        s.torque[x] += o.moment;
        wall.torque -= o.moment;
        sum.add(&o);
    }
    stats.slip += sum.slip;
    stats.dash += sum.dash;
    stats.strain += sum.strain;
}

/// Stores the touching pairs' moments, sums their energy terms by chunk and adds their
/// moments to the spheres' torques, each in pair order. Two halves run at once: one owns the
/// spheres below the middle sphere and the pairs below the middle chunk, the other the rest;
/// each walks every touching pair and acts on what it owns, so every sphere's torque and
/// every chunk's sum take their terms in pair order, as one serial walk would.
fn scatter(s: &mut SphereSet, pairs: &mut PairStore, scratch: &mut RollingScratch) {
    let n = s.torque.len();
    let m = pairs.rolling.len();
    let (sphere_mid, chunk_mid) = (n / 2, m.div_ceil(CHUNK) / 2);
    let (t_lo, t_hi) = s.torque.split_at_mut(sphere_mid);
    let (r_lo, r_hi) = pairs.rolling.split_at_mut((chunk_mid * CHUNK).min(m));
    let (s_lo, s_hi) = scratch.sums.split_at_mut(chunk_mid);
    let walk = Walk { touching: &scratch.touching, res: &scratch.res, i: &pairs.i, j: &pairs.j };
    rayon::join(
        || walk.run(Owned { torque: t_lo, first_sphere: 0, rolling: r_lo, sums: s_lo, first_chunk: 0 }),
        || {
            walk.run(Owned {
                torque: t_hi,
                first_sphere: sphere_mid,
                rolling: r_hi,
                sums: s_hi,
                first_chunk: chunk_mid,
            })
        },
    );
}

/// What one half of the scatter reads.
#[derive(Clone, Copy)]
struct Walk<'a> {
    touching: &'a [u32],
    res: &'a [PairRolling],
    i: &'a [u32],
    j: &'a [u32],
}

/// What one half of the scatter owns: spheres from `first_sphere`, pairs from chunk
/// `first_chunk` on.
struct Owned<'a> {
    torque: &'a mut [Vec3],
    first_sphere: usize,
    rolling: &'a mut [Vec3],
    sums: &'a mut [RollingOut],
    first_chunk: usize,
}

impl Walk<'_> {
    fn run(&self, own: Owned<'_>) {
        let Owned { torque, first_sphere, rolling, sums, first_chunk } = own;
        let first_pair = first_chunk * CHUNK;
        for (&p, r) in self.touching.iter().zip(self.res) {
            let p = p as usize;
            let mine = p >= first_pair && p - first_pair < rolling.len();
            if mine {
                rolling[p - first_pair] = r.stored;
            }
            let Some(o) = &r.out else { continue };
            if mine {
                sums[p / CHUNK - first_chunk].add(o);
            }
            if o.moment != Vec3::zeros() {
                let (i, j) = (self.i[p] as usize, self.j[p] as usize);
                if let Some(t) = i.checked_sub(first_sphere).and_then(|k| torque.get_mut(k)) {
                    *t += o.moment;
                }
                if let Some(t) = j.checked_sub(first_sphere).and_then(|k| torque.get_mut(k)) {
                    *t -= o.moment;
                }
            }
        }
    }
}

/// Zeroes the moment of every pair not touching this step (a moment goes with its contact).
/// Between rebuilds only the pairs that touched at the last step can hold one; after a
/// rebuild (new indices) every pair is checked.
fn forget_apart(pairs: &mut PairStore, scratch: &RollingScratch) {
    let now = &scratch.touching;
    // NOTE: bits, not ==, so a -0.0 moment is also made +0.0, as the full write did.
    let clear = |m: &mut Vec3| {
        if (m.x.to_bits() | m.y.to_bits() | m.z.to_bits()) != 0 {
            *m = Vec3::zeros();
        }
    };
    if scratch.held_at == Some(pairs.rebuilds) {
        let mut k = 0;
        for &h in &scratch.held {
            while k < now.len() && now[k] < h {
                k += 1;
            }
            if k == now.len() || now[k] != h {
                clear(&mut pairs.rolling[h as usize]);
            }
        }
    } else {
        let mut k = 0;
        for (p, m) in pairs.rolling.iter_mut().enumerate() {
            if k < now.len() && now[k] as usize == p {
                k += 1;
            } else {
                clear(m);
            }
        }
    }
}
