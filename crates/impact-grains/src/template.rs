//! Grain templates built from a mesh and its sphere fill: a rigid clump (mass and inertia of
//! the mesh) and a bonded cluster (the spheres plus the pairs to join by parallel bonds), and
//! [`GrainTemplate`], a filled mesh that places either at any size.

use impact_dem::rigid::{ClumpTemplate, MassProperties, UnionGrid};
use impact_dem::trimesh::TriMesh;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{GrainError, positive};
use crate::fill::{FillParams, FillQuality, SphereFill, fill_mesh, fill_quality};
use crate::shape::grain_dimensions;

/// A rigid, unbreakable clump: members from `fill`, mass properties of the solid `mesh` at
/// `density` [kg/m^3] (not those of the union of spheres).
pub fn rigid_clump_template(mesh: &TriMesh, fill: &SphereFill, density: f64) -> Result<ClumpTemplate, GrainError> {
    let props = mesh.mass_properties(density)?;
    Ok(ClumpTemplate::with_properties(&fill.centres, &fill.radii, props)?)
}

/// A breakable grain: free spheres joined by parallel bonds between touching or overlapping
/// members.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct BondedClusterTemplate {
    /// Member centres relative to the mesh's centroid, mesh axes [m].
    pub centres: Vec<Vector3<f64>>,
    /// Member radii [m].
    pub radii: Vec<f64>,
    /// Bonded member pairs `[i, j]`, `i < j`, in lexicographic order.
    pub bonds: Vec<[u32; 2]>,
    /// Overlap `ri + rj - |ci - cj|` of each bonded pair at creation (0 for a gap) [m].
    ///
    /// NOTE: fills with `overlap > 0` make bonded members overlap; the contact law between
    /// them must take this as its reference (zero-force) overlap, or skip former bond
    /// partners, or a break releases the overlap as a spurious repulsion.
    pub initial_overlaps: Vec<f64>,
    /// Member density that gives the cluster the mesh's mass when each sphere counts its full
    /// volume (overlaps double-counted, as a DEM engine integrates them) [kg/m^3].
    pub member_density: f64,
    /// Number of connected pieces of the bond graph (1 for a sound grain) [-].
    pub pieces: usize,
}

impl BondedClusterTemplate {
    /// Bond every pair whose surfaces are at most `gap` [m] apart (`|ci - cj| <= ri + rj +
    /// gap`; 0 bonds touching and overlapping pairs only) and choose the member density so
    /// the cluster's mass is the mesh's at `density` [kg/m^3].
    pub fn new(mesh: &TriMesh, fill: &SphereFill, density: f64, gap: f64) -> Result<BondedClusterTemplate, GrainError> {
        positive("density", density)?;
        let props = mesh.mass_properties(density)?;
        BondedClusterTemplate::from_fill(&props, fill, gap)
    }

    /// As [`new`](Self::new), from the solid's mass properties `props` (mass [kg], centroid
    /// [m], same frame as `fill`) instead of its mesh.
    pub fn from_fill(props: &MassProperties, fill: &SphereFill, gap: f64) -> Result<BondedClusterTemplate, GrainError> {
        positive("mass", props.mass)?;
        if !(gap.is_finite() && gap >= 0.0) {
            return Err(GrainError::Invalid {
                what: "bond gap",
                message: format!("must be finite and >= 0, got {gap}"),
            });
        }
        let centres: Vec<Vector3<f64>> = fill.centres.iter().map(|c| c - props.centroid).collect();
        let radii = fill.radii.clone();
        let mut bonds = Vec::new();
        for i in 0..centres.len() {
            for j in i + 1..centres.len() {
                if (centres[i] - centres[j]).norm() <= radii[i] + radii[j] + gap {
                    bonds.push([i as u32, j as u32]);
                }
            }
        }
        let sphere_volume: f64 = radii.iter().map(|r| 4.0 / 3.0 * std::f64::consts::PI * r * r * r).sum();
        let pieces = count_pieces(centres.len(), &bonds);
        let initial_overlaps = bonds
            .iter()
            .map(|&[i, j]| {
                let (i, j) = (i as usize, j as usize);
                (radii[i] + radii[j] - (centres[i] - centres[j]).norm()).max(0.0)
            })
            .collect();
        Ok(BondedClusterTemplate {
            centres,
            radii,
            bonds,
            initial_overlaps,
            member_density: props.mass / sphere_volume,
            pieces,
        })
    }
}

/// A grain shape ready to be placed at any size: its mesh, the mesh's sphere fill, how well
/// the fill matches, and the mesh's mass properties and sieve size, all at the mesh's own
/// scale. Placing scales everything by `size / sieve_size` (mass properties analytically).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone)]
pub struct GrainTemplate {
    /// The closed grain mesh, as read [m].
    pub mesh: TriMesh,
    /// Its sphere fill, mesh frame [m].
    pub fill: SphereFill,
    /// Fill quality: volume, principal inertia and centroid agreement with the mesh.
    pub quality: FillQuality,
    /// Mass properties of the mesh at unit density (mass = volume) [kg, m^3, m, kg m^2].
    pub unit_properties: MassProperties,
    /// Sieve size: intermediate principal dimension of the mesh [m].
    pub sieve_size: f64,
}

impl GrainTemplate {
    /// Fill `mesh` (closed) with `params` and measure the fill (union on a 64-cell grid).
    pub fn new(mesh: TriMesh, params: &FillParams) -> Result<GrainTemplate, GrainError> {
        let fill = fill_mesh(&mesh, params)?;
        let quality = fill_quality(&mesh, &fill, UnionGrid::default())?;
        let unit_properties = mesh.mass_properties(1.0)?;
        let sieve_size = grain_dimensions(&mesh)?.intermediate;
        Ok(GrainTemplate { mesh, fill, quality, unit_properties, sieve_size })
    }

    /// Grows the fill (every radius times one factor, centres kept) until the union of its
    /// spheres holds `target` times the mesh's volume ([`crate::grown_to_volume`], on the
    /// sample generator's grid) and measures it again.
    pub fn grow_to_volume(&mut self, target: f64) -> Result<(), GrainError> {
        self.fill = crate::grown_to_volume(&self.mesh, &self.fill, target, crate::PackingTemplate::UNION_GRID)?;
        self.quality = fill_quality(&self.mesh, &self.fill, UnionGrid::default())?;
        Ok(())
    }

    /// Scale factor that gives the grain sieve size `size` [m] [-].
    pub fn scale_for(&self, size: f64) -> Result<f64, GrainError> {
        positive("grain size", size)?;
        Ok(size / self.sieve_size)
    }

    /// Mass properties of the grain scaled by `scale` [-] at `density` [kg/m^3]: volume
    /// times s^3, centroid times s, inertia times density s^5.
    pub fn mass_properties(&self, scale: f64, density: f64) -> MassProperties {
        let u = &self.unit_properties;
        let s3 = scale * scale * scale;
        MassProperties {
            mass: u.mass * density * s3,
            volume: u.volume * s3,
            centroid: u.centroid * scale,
            inertia: u.inertia * (density * s3 * scale * scale),
        }
    }

    /// The rigid clump of the grain scaled by `scale` [-] at `density` [kg/m^3] (mass
    /// properties of the mesh, members from the fill).
    pub fn clump(&self, scale: f64, density: f64) -> Result<ClumpTemplate, GrainError> {
        positive("scale", scale)?;
        positive("density", density)?;
        let fill = self.fill.scaled(scale);
        Ok(ClumpTemplate::with_properties(&fill.centres, &fill.radii, self.mass_properties(scale, density))?)
    }

    /// The bonded cluster of the grain scaled by `scale` [-] at `density` [kg/m^3], bonding
    /// members whose surfaces are at most `gap` [m] apart (at the scaled size).
    pub fn bonded(&self, scale: f64, density: f64, gap: f64) -> Result<BondedClusterTemplate, GrainError> {
        positive("scale", scale)?;
        positive("density", density)?;
        BondedClusterTemplate::from_fill(&self.mass_properties(scale, density), &self.fill.scaled(scale), gap)
    }
}

/// A rotation drawn uniformly over all orientations from `seed` (a normalised 4-D Gaussian
/// quaternion, Marsaglia's method via ChaCha8) [-].
pub fn random_orientation(seed: u64) -> UnitQuaternion<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    loop {
        // Uniform in the 4-ball by rejection, then normalised: uniform on the 3-sphere.
        let q = Quaternion::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let n2 = q.norm_squared();
        if n2 > 1e-12 && n2 <= 1.0 {
            return UnitQuaternion::from_quaternion(q);
        }
    }
}

/// Connected components of the graph with `n` nodes and `edges` (union-find).
pub(crate) fn count_pieces(n: usize, edges: &[[u32; 2]]) -> usize {
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for &[a, b] in edges {
        let (ra, rb) = (root(&mut parent, a as usize), root(&mut parent, b as usize));
        if ra != rb {
            parent[ra.max(rb)] = ra.min(rb);
        }
    }
    (0..n).filter(|&i| root(&mut parent, i) == i).count()
}
