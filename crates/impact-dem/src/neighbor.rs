//! Broad phase: a uniform cell grid (cell edge 2*r_max + skin, so any radius ratio is
//! handled) producing Verlet candidate pairs within the skin, in sorted (i, j) order.

use crate::Vec3;

/// Cell grid over the spheres' bounding box, rebuilt at each neighbour-list rebuild.
#[derive(serde::Serialize, serde::Deserialize, Debug, Default, Clone)]
pub(crate) struct CellGrid {
    origin: Vec3,
    inv_h: f64,
    dims: [usize; 3],
    /// First item of each cell in `items` (len cells + 1).
    cell_start: Vec<u32>,
    /// Sphere indices sorted by cell, ascending within a cell.
    items: Vec<u32>,
    cell_of: Vec<u32>,
}

impl CellGrid {
    /// Bins all spheres. `reach` is the largest centre distance that can make a pair [m].
    pub(crate) fn build(&mut self, pos: &[Vec3], reach: f64) {
        let n = pos.len();
        let mut lo = Vec3::repeat(f64::INFINITY);
        let mut hi = Vec3::repeat(f64::NEG_INFINITY);
        for p in pos {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        if n == 0 {
            lo = Vec3::zeros();
            hi = Vec3::zeros();
        }
        let mut h = reach.max(1e-12);
        // Keep the number of cells bounded (a few far-away spheres must not explode memory).
        let max_cells = (4 * n).max(64) as f64;
        loop {
            let cells: f64 = (0..3).map(|k| ((hi[k] - lo[k]) / h).floor() + 1.0).product();
            if cells <= max_cells {
                break;
            }
            h *= 1.26;
        }
        self.origin = lo;
        self.inv_h = 1.0 / h;
        for k in 0..3 {
            self.dims[k] = (((hi[k] - lo[k]) / h).floor() as usize) + 1;
        }
        let ncell = self.dims[0] * self.dims[1] * self.dims[2];
        self.cell_start.clear();
        self.cell_start.resize(ncell + 1, 0);
        self.cell_of.clear();
        for p in pos {
            let c = self.cell_index(p);
            self.cell_of.push(c as u32);
            self.cell_start[c + 1] += 1;
        }
        for c in 0..ncell {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.items.clear();
        self.items.resize(n, 0);
        let mut fill: Vec<u32> = self.cell_start[..ncell].to_vec();
        for (i, &c) in self.cell_of.iter().enumerate() {
            let slot = &mut fill[c as usize];
            self.items[*slot as usize] = i as u32;
            *slot += 1;
        }
    }

    fn coords(&self, p: &Vec3) -> [usize; 3] {
        let mut c = [0usize; 3];
        for k in 0..3 {
            let v = ((p[k] - self.origin[k]) * self.inv_h).floor();
            c[k] = (v.max(0.0) as usize).min(self.dims[k] - 1);
        }
        c
    }

    fn cell_index(&self, p: &Vec3) -> usize {
        let c = self.coords(p);
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    /// Calls `f(j)` for every sphere j in the 27 cells around sphere i's cell.
    #[inline]
    pub(crate) fn for_each_near(&self, p: &Vec3, mut f: impl FnMut(u32)) {
        let c = self.coords(p);
        let range = |k: usize| (c[k].saturating_sub(1), (c[k] + 1).min(self.dims[k] - 1));
        let (x0, x1) = range(0);
        let (y0, y1) = range(1);
        let (z0, z1) = range(2);
        for z in z0..=z1 {
            for y in y0..=y1 {
                let row = (z * self.dims[1] + y) * self.dims[0];
                let a = self.cell_start[row + x0] as usize;
                let b = self.cell_start[row + x1 + 1] as usize;
                for &j in &self.items[a..b] {
                    f(j);
                }
            }
        }
    }
}
