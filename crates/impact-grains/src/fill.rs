//! Sphere filling of a closed mesh by a distance field on a voxel grid, in the spirit of the
//! Euclidean-distance-transform method of the CLUMP library (Angelidakis, Nadimi & Utili
//! 2021): repeatedly place the largest sphere that fits the solid left uncovered, then report
//! how well the union of spheres matches the mesh.
//!
//! Method (deterministic, no sampling):
//! 1. voxelise the bounding box (`resolution` cells on its longest side); a voxel centre is
//!    inside when the signed crossings of a +z ray through its column say so (ray parity
//!    with orientation; columns are nudged by ~1e-9 cell so they miss edges);
//! 2. at each inside centre `p` the exact Euclidean distance to the surface `d(p)` is taken
//!    (BVH nearest point; sharper than a voxel distance transform, same idea);
//! 3. the allowed radius starts as `a(p) = d(p)`; each step places a sphere at the first voxel
//!    of largest `a` (ties: lowest index), radius `a`, then lowers
//!    `a(p) <- min(a(p), |p - c| - (1 - overlap) r)`: a later sphere stays inside the mesh
//!    and may reach into an earlier one by at most `overlap` times that one's radius;
//!    the centre is then refined off the grid by a pattern search (26 directions, steps
//!    h/2, h/4, ..., h/64) on the exact allowed radius, so a sphere is not limited by the voxel snapping;
//! 4. stop at `max_spheres`, or when the largest `a` is below `min_radius`.

use impact_dem::rigid::{UnionGrid, union_of_spheres_properties};
use impact_dem::trimesh::{MeshQueryScratch, TriMesh};
use nalgebra::Vector3;
use rayon::prelude::*;

use crate::error::{GrainError, positive};

/// Controls of [`fill_mesh`].
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct FillParams {
    /// Largest number of spheres [-].
    pub max_spheres: usize,
    /// Smallest sphere radius placed [m].
    pub min_radius: f64,
    /// Allowed overlap in [0, 1): how deep, as a fraction of its radius, a new sphere may
    /// reach into an earlier one [-]. 0 gives touching spheres.
    pub overlap: f64,
    /// Voxels along the longest side of the bounding box [-], 8 to 400.
    pub resolution: usize,
}

impl FillParams {
    /// `max_spheres` spheres, minimum radius `min_radius` [m], overlap 0.5, 64 voxels.
    pub fn new(max_spheres: usize, min_radius: f64) -> FillParams {
        FillParams { max_spheres, min_radius, overlap: 0.5, resolution: 64 }
    }

    fn validate(&self) -> Result<(), GrainError> {
        positive("minimum radius", self.min_radius)?;
        if self.max_spheres == 0 {
            return Err(GrainError::Invalid { what: "number of spheres", message: "must be at least 1".into() });
        }
        if !(self.overlap.is_finite() && (0.0..1.0).contains(&self.overlap)) {
            return Err(GrainError::Invalid {
                what: "overlap",
                message: format!("must be in [0, 1), got {}", self.overlap),
            });
        }
        if !(8..=400).contains(&self.resolution) {
            return Err(GrainError::Invalid {
                what: "resolution",
                message: format!("must be 8 to 400 voxels, got {}", self.resolution),
            });
        }
        Ok(())
    }
}

/// Spheres filling a mesh, in placement order (largest first), mesh world frame.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct SphereFill {
    /// Sphere centres [m].
    pub centres: Vec<Vector3<f64>>,
    /// Sphere radii [m].
    pub radii: Vec<f64>,
    /// Edge of a voxel of the grid used [m].
    pub voxel_size: f64,
}

impl SphereFill {
    /// The fill of the mesh scaled by `factor` [-] about the mesh-frame origin (as
    /// `TriMesh::scale` does): centres, radii and voxel size times `factor`.
    pub fn scaled(&self, factor: f64) -> SphereFill {
        SphereFill {
            centres: self.centres.iter().map(|c| c * factor).collect(),
            radii: self.radii.iter().map(|r| r * factor).collect(),
            voxel_size: self.voxel_size * factor,
        }
    }
}

/// How well a sphere fill reproduces its mesh (union of spheres vs solid, same density).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct FillQuality {
    /// Volume of the union of the spheres / mesh volume [-].
    pub volume_ratio: f64,
    /// Principal moments of inertia of the union / those of the mesh, both ascending [-].
    pub inertia_ratios: Vector3<f64>,
    /// Distance between the union's and the mesh's centroids [m].
    pub centroid_offset: f64,
    /// `centroid_offset` over the mesh's volume-equivalent diameter [-].
    pub relative_centroid_offset: f64,
}

/// Fill the closed mesh `mesh` with spheres (method in the module doc).
pub fn fill_mesh(mesh: &TriMesh, params: &FillParams) -> Result<SphereFill, GrainError> {
    params.validate()?;
    mesh.mass_properties(1.0)?; // closed, outward, positive volume
    let grid = VoxelGrid::around(mesh, params.resolution);
    let inside = grid.inside(mesh);
    let mut allowed = grid.surface_distance(mesh, &inside);
    let mut scratch = MeshQueryScratch::default();
    let mut fill = SphereFill { centres: Vec::new(), radii: Vec::new(), voxel_size: grid.h };
    while fill.centres.len() < params.max_spheres {
        let mut best = (usize::MAX, f64::NEG_INFINITY);
        for (i, &a) in allowed.iter().enumerate() {
            if a > best.1 {
                best = (i, a);
            }
        }
        if best.0 == usize::MAX || best.1 < params.min_radius {
            break;
        }
        let (c, r) = refine(mesh, &fill, params.overlap, grid.centre(best.0), best.1, grid.h, &mut scratch);
        let shrunk = (1.0 - params.overlap) * r;
        allowed.par_chunks_mut(grid.n[0]).enumerate().for_each(|(row, chunk)| {
            for (ix, a) in chunk.iter_mut().enumerate() {
                if *a > f64::NEG_INFINITY {
                    let p = grid.centre(row * grid.n[0] + ix);
                    *a = a.min((p - c).norm() - shrunk);
                }
            }
        });
        fill.centres.push(c);
        fill.radii.push(r);
    }
    if fill.centres.is_empty() {
        return Err(GrainError::Fill {
            mesh: mesh.name().into(),
            message: format!("no sphere of radius >= {} m fits (voxel size {} m)", params.min_radius, grid.h),
        });
    }
    Ok(fill)
}

/// Pattern search around voxel centre `c0` (allowed radius `r0`) for a centre with a larger
/// exact allowed radius: `min(distance to the surface, distance to each placed sphere shrunk
/// by (1 - overlap))`, the centre staying inside the mesh. Moves of `step` toward the 26
/// neighbours of a cube (diagonals matter: the allowed radius is a minimum of distances),
/// taken in a fixed order whenever they improve; step halved from h/2 to h/64.
fn refine(
    mesh: &TriMesh,
    fill: &SphereFill,
    overlap: f64,
    c0: Vector3<f64>,
    r0: f64,
    h: f64,
    scratch: &mut MeshQueryScratch,
) -> (Vector3<f64>, f64) {
    let mut allowed = |q: &Vector3<f64>| -> f64 {
        let Some(np) = mesh.nearest_point(q, scratch) else {
            return f64::NEG_INFINITY;
        };
        let mut a = np.distance;
        for (c, r) in fill.centres.iter().zip(&fill.radii) {
            a = a.min((q - c).norm() - (1.0 - overlap) * r);
        }
        a
    };
    let (mut c, mut r) = (c0, r0);
    let mut step = 0.5 * h;
    while step >= h / 64.0 {
        let mut moved = false;
        for d in 0..27 {
            if d == 13 {
                continue; // the centre itself
            }
            let dir = Vector3::new((d % 3) as f64 - 1.0, ((d / 3) % 3) as f64 - 1.0, (d / 9) as f64 - 1.0);
            let q = c + dir * step;
            let a = allowed(&q);
            if a > r && mesh.contains(&q) {
                (c, r) = (q, a);
                moved = true;
            }
        }
        if !moved {
            step *= 0.5;
        }
    }
    (c, r)
}

/// Compare the union of `fill`'s spheres with `mesh` (closed) on a `grid` quadrature.
pub fn fill_quality(mesh: &TriMesh, fill: &SphereFill, grid: UnionGrid) -> Result<FillQuality, GrainError> {
    let m = mesh.mass_properties(1.0)?;
    let u = union_of_spheres_properties(&fill.centres, &fill.radii, 1.0, grid)?;
    let (pm, pu) = (m.principal()?.moments, u.principal()?.moments);
    let offset = (u.centroid - m.centroid).norm();
    let d_eq = (6.0 * m.volume / std::f64::consts::PI).cbrt();
    Ok(FillQuality {
        volume_ratio: u.volume / m.volume,
        inertia_ratios: pu.component_div(&pm),
        centroid_offset: offset,
        relative_centroid_offset: offset / d_eq,
    })
}

/// The fill with every radius times one factor (centres kept), chosen so that the union of
/// the spheres has `volume_ratio` times the mesh's volume [-] (1: the mesh's volume).
///
/// An inscribed fill of few spheres covers only part of an angular mesh (10 spheres: about
/// 70 %), so grains packed to a void ratio counted on mesh volumes stand far looser as
/// spheres; grown to the mesh's volume, the spheres reach out past the faces where the
/// corners stay uncovered, and the grain's contact envelope has about its mesh's size.
/// The factor is found by bisection on the union volume (which grows with it) to a relative
/// 1e-6 of the volume, on the quadrature `grid`.
pub fn grown_to_volume(
    mesh: &TriMesh,
    fill: &SphereFill,
    volume_ratio: f64,
    grid: UnionGrid,
) -> Result<SphereFill, GrainError> {
    if !(volume_ratio.is_finite() && volume_ratio > 0.0 && volume_ratio <= 2.0) {
        return Err(GrainError::Invalid {
            what: "fill volume",
            message: format!("must be in (0, 2] times the mesh's volume, got {volume_ratio}"),
        });
    }
    let target = volume_ratio * mesh.mass_properties(1.0)?.volume;
    let volume = |f: f64| -> Result<f64, GrainError> {
        let radii: Vec<f64> = fill.radii.iter().map(|r| r * f).collect();
        Ok(union_of_spheres_properties(&fill.centres, &radii, 1.0, grid)?.volume)
    };
    // Bracket: shrink or grow by doubling until the target lies between the two factors.
    let (mut lo, mut hi) = (1.0, 1.0);
    while volume(hi)? < target {
        hi *= 2.0;
    }
    while volume(lo)? > target {
        lo *= 0.5;
    }
    while hi - lo > 1e-7 * hi {
        let mid = 0.5 * (lo + hi);
        let v = volume(mid)?;
        if (v - target).abs() <= 1e-6 * target {
            (lo, hi) = (mid, mid);
            break;
        }
        if v < target { lo = mid } else { hi = mid }
    }
    let f = 0.5 * (lo + hi);
    Ok(SphereFill {
        centres: fill.centres.clone(),
        radii: fill.radii.iter().map(|r| r * f).collect(),
        voxel_size: fill.voxel_size,
    })
}

/// A regular grid of voxel centres over a mesh's bounding box; index `(iz * ny + iy) * nx + ix`.
#[derive(serde::Serialize, serde::Deserialize)]
struct VoxelGrid {
    lo: Vector3<f64>,
    h: f64,
    n: [usize; 3],
}

impl VoxelGrid {
    fn around(mesh: &TriMesh, resolution: usize) -> VoxelGrid {
        let (lo, hi) = mesh.world_bounds();
        let ext = hi - lo;
        let h = ext.max() / resolution as f64;
        let n = [0, 1, 2].map(|k| ((ext[k] / h).ceil() as usize).max(1));
        // Centre the grid on the box so that both sides get the same margin.
        let span = Vector3::new(n[0] as f64, n[1] as f64, n[2] as f64) * h;
        VoxelGrid { lo: lo - (span - ext) * 0.5, h, n }
    }

    fn len(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    fn centre(&self, i: usize) -> Vector3<f64> {
        let ix = i % self.n[0];
        let iy = (i / self.n[0]) % self.n[1];
        let iz = i / (self.n[0] * self.n[1]);
        self.lo + Vector3::new(ix as f64 + 0.5, iy as f64 + 0.5, iz as f64 + 0.5) * self.h
    }

    /// Inside flags of the voxel centres by signed ray crossings along +z per column.
    fn inside(&self, mesh: &TriMesh) -> Vec<bool> {
        let [nx, ny, nz] = self.n;
        // Nudge the columns off the grid lines so a column never runs along a mesh edge
        // that sits on a voxel-centre line (cube faces, symmetric meshes).
        let nudge = Vector3::new(1.41421356e-9, 1.73205081e-9, 0.0) * self.h;
        let mut crossings: Vec<Vec<(f64, i32)>> = vec![Vec::new(); nx * ny];
        let world: Vec<Vector3<f64>> = (0..mesh.vertices().len()).map(|i| mesh.world_vertex(i)).collect();
        for t in mesh.triangles() {
            let [a, b, c] = t.map(|i| world[i as usize]);
            let nz_t = (b - a).cross(&(c - a)).z;
            if nz_t == 0.0 {
                continue;
            }
            let lo = a.inf(&b).inf(&c);
            let hi = a.sup(&b).sup(&c);
            let col = |v: f64, k: usize| (v - self.lo[k]) / self.h - 0.5;
            let x0 = col(lo.x, 0).ceil().max(0.0) as usize;
            let x1 = (col(hi.x, 0).floor() as i64).min(nx as i64 - 1);
            let y0 = col(lo.y, 1).ceil().max(0.0) as usize;
            let y1 = (col(hi.y, 1).floor() as i64).min(ny as i64 - 1);
            if x1 < 0 || y1 < 0 {
                continue;
            }
            for iy in y0..=y1 as usize {
                for ix in x0..=x1 as usize {
                    let p = self.lo + Vector3::new(ix as f64 + 0.5, iy as f64 + 0.5, 0.0) * self.h + nudge;
                    if let Some(z) = column_hit(&p, &a, &b, &c, nz_t) {
                        // Entering (normal down) counts +1, leaving -1.
                        crossings[iy * nx + ix].push((z, if nz_t < 0.0 { 1 } else { -1 }));
                    }
                }
            }
        }
        let mut inside = vec![false; self.len()];
        for (column, hits) in crossings.iter_mut().enumerate() {
            hits.sort_by(|p, q| p.0.total_cmp(&q.0).then(p.1.cmp(&q.1)));
            let (ix, iy) = (column % nx, column / nx);
            let mut k = 0;
            let mut winding = 0;
            for iz in 0..nz {
                let z = self.lo.z + (iz as f64 + 0.5) * self.h;
                while k < hits.len() && hits[k].0 < z {
                    winding += hits[k].1;
                    k += 1;
                }
                inside[(iz * ny + iy) * nx + ix] = winding > 0;
            }
        }
        inside
    }

    /// Distance to the surface at inside centres, -inf elsewhere [m]; rows in parallel.
    fn surface_distance(&self, mesh: &TriMesh, inside: &[bool]) -> Vec<f64> {
        let mut out = vec![f64::NEG_INFINITY; self.len()];
        let nx = self.n[0];
        out.par_chunks_mut(nx).enumerate().for_each_init(MeshQueryScratch::default, |scratch, (row, chunk)| {
            for (ix, d) in chunk.iter_mut().enumerate() {
                let i = row * nx + ix;
                if inside[i] {
                    if let Some(np) = mesh.nearest_point(&self.centre(i), scratch) {
                        *d = np.distance;
                    }
                }
            }
        });
        out
    }
}

/// Height `z` where the vertical line through `p` (x, y) crosses triangle abc, if it does.
fn column_hit(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>, c: &Vector3<f64>, nz: f64) -> Option<f64> {
    let edge = |u: &Vector3<f64>, v: &Vector3<f64>| (v.x - u.x) * (p.y - u.y) - (v.y - u.y) * (p.x - u.x);
    let (w0, w1, w2) = (edge(b, c), edge(c, a), edge(a, b));
    let inside = if nz > 0.0 { w0 >= 0.0 && w1 >= 0.0 && w2 >= 0.0 } else { w0 <= 0.0 && w1 <= 0.0 && w2 <= 0.0 };
    if !inside {
        return None;
    }
    // Barycentric weights are the edge functions over twice the projected area (= nz).
    Some((w0 * a.z + w1 * b.z + w2 * c.z) / nz)
}
