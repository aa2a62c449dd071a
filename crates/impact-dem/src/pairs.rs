//! Contact stores: the Verlet pair list of sphere-sphere contacts (sorted by (i, j), with
//! persistent shear history and per-pair constants) and the sphere-wall contact list (sorted
//! by (sphere, wall, feature)).

use rayon::prelude::*;

use crate::Vec3;
use crate::material::{ContactConsts, PairLaw};
use crate::neighbor::CellGrid;
use crate::spheres::{NO_BODY, SphereSet};
use crate::walls::Wall;

/// Sphere-sphere candidate pairs (within the skin), sorted by (i, j) with i < j.
#[derive(serde::Serialize, serde::Deserialize, Debug, Default, Clone)]
pub(crate) struct PairStore {
    pub i: Vec<u32>,
    pub j: Vec<u32>,
    /// Index of each pair's constants in `table` (pairs of equal spheres share one entry,
    /// so a monodisperse scene streams 4 bytes a pair instead of a whole constants record).
    pub cidx: Vec<u32>,
    /// Distinct per-pair constants.
    pub table: Vec<ContactConsts>,
    /// Largest allowed overlap of each table entry [m].
    pub table_limit: Vec<f64>,
    /// Shear history: displacement [m] (Hertz) or force [N] (linear); zero when apart.
    pub shear: Vec<Vec3>,
    /// Rolling moment on i [N m] (`rolling` module); empty when no law has rolling resistance.
    pub rolling: Vec<Vec3>,
    scratch_i: Vec<u32>,
    scratch_j: Vec<u32>,
    scratch_shear: Vec<Vec3>,
    scratch_rolling: Vec<Vec3>,
    /// Touching pairs at the last rebuild per chunk of `forces::CHUNK` pairs (to balance the
    /// pair partitions).
    pub chunk_touch: Vec<u32>,
    /// Per-block candidate lists of the parallel search.
    blocks: Vec<SearchBlock>,
    /// Rebuilds so far: pair indices are valid within one rebuild (the rolling stage keeps
    /// the indices of the pairs that hold a moment between rebuilds).
    pub rebuilds: u64,
}

/// Candidate pairs of one block of spheres.
#[derive(serde::Serialize, serde::Deserialize, Debug, Default, Clone)]
struct SearchBlock {
    i: Vec<u32>,
    j: Vec<u32>,
    near: Vec<u32>,
}

impl SearchBlock {
    /// Pairs (i, j), j > i, within the skin for the spheres i of `range`, in (i, j) order.
    fn search(&mut self, ctx: &RebuildCtx, grid: &CellGrid, range: std::ops::Range<usize>) {
        let s = ctx.spheres;
        self.i.clear();
        self.j.clear();
        for i in range {
            let pi = s.pos[i];
            let ri = s.radius[i];
            let bi = s.body[i];
            self.near.clear();
            let near = &mut self.near;
            grid.for_each_near(&pi, |j| {
                let ju = j as usize;
                if ju <= i || (bi != NO_BODY && s.body[ju] == bi) {
                    return;
                }
                // Bonded pairs (intact or broken) are the bond stage's, not the pair list's.
                if ctx.bonded.is_some_and(|b| b.contains(i, j)) {
                    return;
                }
                let reach = ri + s.radius[ju] + ctx.skin;
                let d = s.pos[ju] - pi;
                if d.dot(&d) < reach * reach {
                    near.push(j);
                }
            });
            near.sort_unstable();
            for &j in near.iter() {
                self.i.push(i as u32);
                self.j.push(j);
            }
        }
    }
}

/// Inputs of a rebuild that do not change during it.
pub(crate) struct RebuildCtx<'a> {
    pub spheres: &'a SphereSet,
    pub laws: &'a [PairLaw],
    pub n_materials: usize,
    pub skin: f64,
    pub max_overlap_ratio: f64,
    /// Bonded pairs, left out of the list (the bond stage computes their contact).
    pub bonded: Option<&'a crate::world::BondPartners>,
}

impl RebuildCtx<'_> {
    pub(crate) fn law(&self, a: u16, b: u16) -> &PairLaw {
        &self.laws[a as usize * self.n_materials + b as usize]
    }
}

impl PairStore {
    pub(crate) fn len(&self) -> usize {
        self.i.len()
    }

    /// Constants of pair `p`.
    #[inline(always)]
    pub(crate) fn consts(&self, p: usize) -> &ContactConsts {
        &self.table[self.cidx[p] as usize]
    }

    /// Largest allowed overlap of pair `p` [m].
    #[inline(always)]
    pub(crate) fn limit(&self, p: usize) -> f64 {
        self.table_limit[self.cidx[p] as usize]
    }

    /// Rebuilds the candidate list and carries the shear history of pairs that persist.
    pub(crate) fn rebuild(&mut self, ctx: &RebuildCtx, grid: &CellGrid) {
        let s = ctx.spheres;
        let n = s.len();
        // Spheres in one block per thread, searched in parallel, each block's pairs in
        // (i, j) order; the blocks are concatenated in order, so the list is the same for
        // any thread count.
        let block = n.div_ceil(rayon::current_num_threads()).max(1024);
        let nblocks = n.div_ceil(block);
        self.blocks.resize_with(nblocks, Default::default);
        self.blocks
            .par_iter_mut()
            .enumerate()
            .for_each(|(c, b)| b.search(ctx, grid, c * block..((c + 1) * block).min(n)));
        self.scratch_i.clear();
        self.scratch_j.clear();
        for b in &self.blocks[..nblocks] {
            self.scratch_i.extend_from_slice(&b.i);
            self.scratch_j.extend_from_slice(&b.j);
        }
        // Merge the history: both lists are sorted by (i, j).
        self.scratch_shear.clear();
        self.scratch_rolling.clear();
        let rolling = !self.rolling.is_empty();
        let mut o = 0;
        let old = self.i.len();
        for k in 0..self.scratch_i.len() {
            let key = (self.scratch_i[k], self.scratch_j[k]);
            while o < old && (self.i[o], self.j[o]) < key {
                o += 1;
            }
            let kept = o < old && (self.i[o], self.j[o]) == key;
            self.scratch_shear.push(if kept { self.shear[o] } else { Vec3::zeros() });
            if rolling {
                self.scratch_rolling.push(if kept { self.rolling[o] } else { Vec3::zeros() });
            }
        }
        std::mem::swap(&mut self.i, &mut self.scratch_i);
        std::mem::swap(&mut self.j, &mut self.scratch_j);
        std::mem::swap(&mut self.shear, &mut self.scratch_shear);
        std::mem::swap(&mut self.rolling, &mut self.scratch_rolling);
        self.rebuilds += 1;
        let m = self.i.len();
        self.cidx.clear();
        self.table.clear();
        self.table_limit.clear();
        self.chunk_touch.clear();
        self.chunk_touch.resize(m.div_ceil(crate::forces::CHUNK), 0);
        // Key of the last entry: the two spheres' (radius, mass, material) bits.
        let mut last: Option<[u64; 6]> = None;
        for k in 0..m {
            let (a, b) = (self.i[k] as usize, self.j[k] as usize);
            let (ra, rb) = (s.radius[a], s.radius[b]);
            let d = s.pos[a] - s.pos[b];
            self.chunk_touch[k / crate::forces::CHUNK] += (d.dot(&d) < (ra + rb) * (ra + rb)) as u32;
            let (ma, mb) = (s.mass[a], s.mass[b]);
            let key = [
                ra.to_bits(),
                rb.to_bits(),
                ma.to_bits(),
                mb.to_bits(),
                s.material[a].0 as u64,
                s.material[b].0 as u64,
            ];
            if last != Some(key) {
                let rstar = ra * rb / (ra + rb);
                let mstar = ma * mb / (ma + mb);
                let law = ctx.law(s.material[a].0, s.material[b].0);
                // About the contact point each sphere turns with I + m r^2 = 1.4 m r^2.
                let i_r = 1.0 / (1.0 / (1.4 * ma * ra * ra) + 1.0 / (1.4 * mb * rb * rb));
                self.table.push(ContactConsts::new(law, rstar, mstar).with_rolling_inertia(law, i_r));
                self.table_limit.push(ctx.max_overlap_ratio * ra.min(rb));
                last = Some(key);
            }
            self.cidx.push(self.table.len() as u32 - 1);
        }
    }
}

/// Result of one sphere-wall contact in the parallel path.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, Default)]
pub(crate) struct WallResult {
    /// Force on the sphere [N].
    pub f: Vec3,
    /// Moment on the sphere [N m].
    pub t: Vec3,
    /// Contact point [m].
    pub cp: Vec3,
    pub slip: f64,
    pub dash: f64,
    pub strain: f64,
    pub f_mag: f64,
    pub dn: f64,
    pub touching: bool,
}

/// Sphere-wall candidate contacts sorted by (sphere, wall, feature).
#[derive(serde::Serialize, serde::Deserialize, Debug, Default, Clone)]
pub(crate) struct WallContacts {
    pub sphere: Vec<u32>,
    pub wall: Vec<u16>,
    /// Wall feature (triangle of a mesh wall; 0 for planes and cylinders).
    pub feature: Vec<u32>,
    pub consts: Vec<ContactConsts>,
    pub limit: Vec<f64>,
    pub shear: Vec<Vec3>,
    /// Rolling moment on the sphere [N m] (`rolling` module); empty when unused.
    pub rolling: Vec<Vec3>,
    pub res: Vec<WallResult>,
    /// Per-sphere range into the list (len spheres + 1).
    pub start: Vec<u32>,
    scratch_sphere: Vec<u32>,
    scratch_wall: Vec<u16>,
    scratch_feature: Vec<u32>,
    scratch_shear: Vec<Vec3>,
    scratch_rolling: Vec<Vec3>,
}

impl WallContacts {
    pub(crate) fn len(&self) -> usize {
        self.sphere.len()
    }

    /// Rebuilds the candidates (gap below the skin) and carries the shear history.
    pub(crate) fn rebuild(&mut self, ctx: &RebuildCtx, walls: &[Wall]) {
        let s = ctx.spheres;
        let n = s.len();
        self.scratch_sphere.clear();
        self.scratch_wall.clear();
        self.scratch_feature.clear();
        self.start.clear();
        self.start.push(0);
        for i in 0..n {
            for (w, wall) in walls.iter().enumerate() {
                if let Some(h) = wall.hit(&s.pos[i], s.radius[i]) {
                    if -h.dn < ctx.skin {
                        self.scratch_sphere.push(i as u32);
                        self.scratch_wall.push(w as u16);
                        self.scratch_feature.push(0);
                    }
                }
            }
            self.start.push(self.scratch_sphere.len() as u32);
        }
        self.scratch_shear.clear();
        self.scratch_rolling.clear();
        let rolling = !self.rolling.is_empty();
        let old = self.sphere.len();
        let mut o = 0;
        for k in 0..self.scratch_sphere.len() {
            let key = (self.scratch_sphere[k], self.scratch_wall[k], self.scratch_feature[k]);
            while o < old && (self.sphere[o], self.wall[o], self.feature[o]) < key {
                o += 1;
            }
            let kept = o < old && (self.sphere[o], self.wall[o], self.feature[o]) == key;
            self.scratch_shear.push(if kept { self.shear[o] } else { Vec3::zeros() });
            if rolling {
                self.scratch_rolling.push(if kept { self.rolling[o] } else { Vec3::zeros() });
            }
        }
        std::mem::swap(&mut self.sphere, &mut self.scratch_sphere);
        std::mem::swap(&mut self.wall, &mut self.scratch_wall);
        std::mem::swap(&mut self.feature, &mut self.scratch_feature);
        std::mem::swap(&mut self.shear, &mut self.scratch_shear);
        std::mem::swap(&mut self.rolling, &mut self.scratch_rolling);
        self.consts.clear();
        self.limit.clear();
        for k in 0..self.sphere.len() {
            let a = self.sphere[k] as usize;
            let law = ctx.law(s.material[a].0, walls[self.wall[k] as usize].material.0);
            self.consts.push(
                ContactConsts::new(law, s.radius[a], s.mass[a])
                    .with_rolling_inertia(law, 1.4 * s.mass[a] * s.radius[a] * s.radius[a]),
            );
            self.limit.push(ctx.max_overlap_ratio * s.radius[a]);
        }
        self.res.clear();
        self.res.resize(self.sphere.len(), WallResult::default());
    }
}
