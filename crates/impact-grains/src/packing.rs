//! Initial placement of a ballast sample: scaled, randomly chosen and oriented grain templates
//! deposited without overlap in a cylinder, as data (position, orientation, scale) for the
//! World to instantiate. The placement is loose (void ratio about 1.5); `crate::compact`
//! settles and compacts it to a target void ratio.
//!
//! Method: sequential vertical deposition ("drop and stop"). Each grain, in the order given,
//! gets a random template and a uniformly random orientation; for `candidates` random points
//! of the cylinder's cross-section it is lowered from above until one of its member spheres
//! touches a placed sphere or the floor, and the lowest of these resting places is kept. The
//! member spheres (the DEM's contact geometry) do not overlap each other, the floor or the
//! wall. Seeded, serial, deterministic.

use impact_dem::rigid::{UnionGrid, union_of_spheres_properties};
use impact_dem::trimesh::TriMesh;
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{GrainError, positive};
use crate::fill::SphereFill;
use crate::shape::grain_dimensions;

/// A grain template for packing: its solid volume, sieve size and member spheres.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct PackingTemplate {
    /// Mesh volume [m^3].
    pub volume: f64,
    /// Volume of the union of the member spheres (the DEM's contact geometry) [m^3].
    pub sphere_volume: f64,
    /// Inertia tensor of the mesh per unit density about its centroid, mesh axes [m^5].
    pub unit_inertia: Matrix3<f64>,
    /// Sieve size (intermediate principal dimension) [m].
    pub sieve_size: f64,
    /// Member centres relative to the mesh centroid, mesh axes [m].
    pub centres: Vec<Vector3<f64>>,
    /// Member radii [m].
    pub radii: Vec<f64>,
}

impl PackingTemplate {
    /// Quadrature of the union of a template's spheres (`sphere_volume`); a fill grown to a
    /// volume (`grown_to_volume`) should be measured on the same grid.
    pub const UNION_GRID: UnionGrid = UnionGrid { cells: 200 };

    /// From a closed mesh and its sphere fill.
    pub fn new(mesh: &TriMesh, fill: &SphereFill) -> Result<PackingTemplate, GrainError> {
        let props = mesh.mass_properties(1.0)?;
        let centres: Vec<Vector3<f64>> = fill.centres.iter().map(|c| c - props.centroid).collect();
        let union = union_of_spheres_properties(&centres, &fill.radii, 1.0, Self::UNION_GRID)?;
        Ok(PackingTemplate {
            volume: props.volume,
            sphere_volume: union.volume,
            unit_inertia: props.inertia,
            sieve_size: grain_dimensions(mesh)?.intermediate,
            centres,
            radii: fill.radii.clone(),
        })
    }

    /// Largest member radius relative to the sieve size [-].
    pub fn max_radius_ratio(&self) -> f64 {
        self.radii.iter().fold(0.0f64, |a, &b| a.max(b)) / self.sieve_size
    }
}

/// Controls of [`pack_cylinder`].
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct PackingParams {
    /// Inner radius of the cylinder [m] (0.15 for the paper's 300 mm mould).
    pub radius: f64,
    /// Height the sample may reach: deposition stops at the first grain whose top would pass
    /// it [m].
    pub height: f64,
    /// Trial drop points per grain; the lowest resting place wins [-].
    pub candidates: usize,
    /// Seed of the template, orientation and drop-point draws [-].
    pub seed: u64,
}

/// Where one grain goes.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct GrainPlacement {
    /// Index of its template [-].
    pub template: usize,
    /// World position of the template's centroid [m].
    pub position: Vector3<f64>,
    /// Rotation of the template's mesh axes into the world [-].
    pub orientation: UnitQuaternion<f64>,
    /// Scale factor applied to the template [-].
    pub scale: f64,
    /// Sieve size of the scaled grain [m].
    pub size: f64,
}

impl GrainPlacement {
    /// World centre of member `i` of `template` [m].
    pub fn member_centre(&self, template: &PackingTemplate, i: usize) -> Vector3<f64> {
        self.position + self.orientation * (template.centres[i] * self.scale)
    }
}

/// A deposited sample.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct Packing {
    /// Placed grains, in deposition order.
    pub grains: Vec<GrainPlacement>,
    /// Grains of the input list not placed (the sample reached the height) [-].
    pub unplaced: usize,
    /// Solid volume of the placed grains (mesh volumes) [m^3].
    pub solid_volume: f64,
    /// Height of the highest grain top (member sphere) [m].
    pub bed_height: f64,
    /// Void ratio of the cylinder up to `bed_height`: (V - V_solid) / V_solid [-]. The rough
    /// top makes it an overestimate.
    pub void_ratio: f64,
}

/// Deposit grains of sieve sizes `sizes` [m] (in that order) built from `templates` chosen at
/// random (seeded) in a cylinder with its axis along z and its floor at z = 0, centred on the
/// origin.
pub fn pack_cylinder(
    templates: &[PackingTemplate],
    sizes: &[f64],
    params: &PackingParams,
) -> Result<Packing, GrainError> {
    if templates.is_empty() {
        return Err(GrainError::Invalid { what: "packing", message: "needs at least one template".into() });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(params.seed ^ 0x5eed_7e3a_u64);
    let grains: Vec<(usize, f64)> = sizes.iter().map(|&s| (rng.random_range(0..templates.len()), s)).collect();
    pack_grains(templates, &grains, params)
}

/// Deposit grains given as (template index, sieve size [m]) pairs, in that order, in the
/// cylinder of [`pack_cylinder`]; orientations and drop points are drawn from `params.seed`.
pub fn pack_grains(
    templates: &[PackingTemplate],
    grains: &[(usize, f64)],
    params: &PackingParams,
) -> Result<Packing, GrainError> {
    positive("cylinder radius", params.radius)?;
    positive("sample height", params.height)?;
    if templates.is_empty() || params.candidates == 0 {
        return Err(GrainError::Invalid {
            what: "packing",
            message: "needs at least one template and one candidate".into(),
        });
    }
    for &(k, s) in grains {
        positive("grain size", s)?;
        if k >= templates.len() {
            return Err(GrainError::Invalid {
                what: "packing",
                message: format!("template {k} of {} does not exist", templates.len()),
            });
        }
    }
    // Largest member radius any grain can have: the column cells are twice that.
    let size_max = grains.iter().fold(0.0f64, |a, &(_, b)| a.max(b));
    let r_max = templates
        .iter()
        .map(|t| t.radii.iter().fold(0.0f64, |a, &b| a.max(b)) * size_max / t.sieve_size)
        .fold(0.0, f64::max);
    let mut columns = ColumnGrid::new(params.radius, 2.0 * r_max);
    let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
    let mut out =
        Packing { grains: Vec::new(), unplaced: 0, solid_volume: 0.0, bed_height: 0.0, void_ratio: f64::INFINITY };
    let mut members: Vec<(Vector3<f64>, f64)> = Vec::new();
    for (g, &(k, size)) in grains.iter().enumerate() {
        let t = &templates[k];
        let scale = size / t.sieve_size;
        let q = random_rotation(&mut rng);
        members.clear();
        members.extend(t.centres.iter().zip(&t.radii).map(|(c, r)| (q * (c * scale), r * scale)));
        let reach = members.iter().map(|(o, r)| (o.x * o.x + o.y * o.y).sqrt() + r).fold(0.0, f64::max);
        let mut best: Option<(f64, Vector3<f64>)> = None;
        for _ in 0..params.candidates {
            // Uniform point of the disc the grain fits in (rejection from the square).
            let lim = params.radius - reach;
            if lim <= 0.0 {
                break;
            }
            let (x, y) = loop {
                let (x, y) = (lim * (2.0 * rng.random::<f64>() - 1.0), lim * (2.0 * rng.random::<f64>() - 1.0));
                if x * x + y * y <= lim * lim {
                    break (x, y);
                }
            };
            let z = columns.resting_height(x, y, &members);
            if best.is_none_or(|(bz, _)| z < bz) {
                best = Some((z, Vector3::new(x, y, z)));
            }
        }
        let Some((_, position)) = best else {
            return Err(GrainError::Invalid {
                what: "packing",
                message: format!("grain {g} ({size} m) is wider than the cylinder"),
            });
        };
        let top = members.iter().map(|(o, r)| position.z + o.z + r).fold(f64::NEG_INFINITY, f64::max);
        if top > params.height {
            out.unplaced = grains.len() - g;
            break;
        }
        for (o, r) in &members {
            columns.insert(position + o, *r);
        }
        out.bed_height = out.bed_height.max(top);
        out.solid_volume += t.volume * scale * scale * scale;
        out.grains.push(GrainPlacement { template: k, position, orientation: q, scale, size });
    }
    if out.solid_volume > 0.0 {
        let v = std::f64::consts::PI * params.radius * params.radius * out.bed_height;
        out.void_ratio = (v - out.solid_volume) / out.solid_volume;
    }
    Ok(out)
}

/// Uniform random rotation: a uniform point of the unit 4-ball (rejection), normalised.
fn random_rotation(rng: &mut ChaCha8Rng) -> UnitQuaternion<f64> {
    loop {
        let q = Quaternion::new(
            2.0 * rng.random::<f64>() - 1.0,
            2.0 * rng.random::<f64>() - 1.0,
            2.0 * rng.random::<f64>() - 1.0,
            2.0 * rng.random::<f64>() - 1.0,
        );
        let n2 = q.norm_squared();
        if (1e-6..=1.0).contains(&n2) {
            return UnitQuaternion::from_quaternion(q);
        }
    }
}

/// Placed spheres binned by vertical column (square cells over the cylinder's square).
#[derive(serde::Serialize, serde::Deserialize)]
struct ColumnGrid {
    lo: f64,
    cell: f64,
    n: usize,
    cells: Vec<Vec<(Vector3<f64>, f64)>>,
}

impl ColumnGrid {
    fn new(radius: f64, cell: f64) -> ColumnGrid {
        let cell = cell.max(radius / 256.0);
        let n = ((2.0 * radius / cell).ceil() as usize).max(1);
        ColumnGrid { lo: -radius, cell, n, cells: vec![Vec::new(); n * n] }
    }

    fn index(&self, v: f64) -> usize {
        (((v - self.lo) / self.cell).floor().max(0.0) as usize).min(self.n - 1)
    }

    fn insert(&mut self, c: Vector3<f64>, r: f64) {
        let (i, j) = (self.index(c.x), self.index(c.y));
        self.cells[j * self.n + i].push((c, r));
    }

    /// Lowest height of the template origin at (x, y) such that the members (offsets, radii),
    /// lowered from above, rest on the floor or on placed spheres [m].
    fn resting_height(&self, x: f64, y: f64, members: &[(Vector3<f64>, f64)]) -> f64 {
        let mut z = f64::NEG_INFINITY;
        for (o, r) in members {
            z = z.max(r - o.z); // floor
            let (cx, cy) = (x + o.x, y + o.y);
            // Cells within reach r + r_other <= r + cell of the member's column.
            let reach = r + self.cell;
            let (i0, i1) = (self.index(cx - reach), self.index(cx + reach));
            let (j0, j1) = (self.index(cy - reach), self.index(cy + reach));
            for j in j0..=j1 {
                for i in i0..=i1 {
                    for (c, rc) in &self.cells[j * self.n + i] {
                        let sum = r + rc;
                        let (dx, dy) = (cx - c.x, cy - c.y);
                        let h2 = sum * sum - dx * dx - dy * dy;
                        if h2 > 0.0 {
                            z = z.max(c.z + h2.sqrt() - o.z);
                        }
                    }
                }
            }
        }
        z
    }
}
