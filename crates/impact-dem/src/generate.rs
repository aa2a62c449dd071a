//! Seeded generation of non-overlapping spheres in a box or cylinder region (random sequential
//! addition, radii uniform in a range), by count or by target porosity.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::Vec3;
use crate::error::{DemError, DemResult};
use crate::material::MaterialId;
use crate::world::World;

/// Region the sphere centres are drawn in (spheres lie wholly inside it).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub enum Region {
    /// Axis-aligned box between `min` and `max` [m].
    Box {
        /// Lower corner [m].
        min: Vec3,
        /// Upper corner [m].
        max: Vec3,
    },
    /// Vertical (z) cylinder: centre of the base disc, radius, height [m].
    Cylinder {
        /// Centre of the bottom disc [m].
        base: Vec3,
        /// Radius [m].
        radius: f64,
        /// Height [m].
        height: f64,
    },
}

impl Region {
    /// Volume [m^3].
    pub fn volume(&self) -> f64 {
        match *self {
            Region::Box { min, max } => (max - min).iter().product(),
            Region::Cylinder { radius, height, .. } => std::f64::consts::PI * radius * radius * height,
        }
    }
}

/// How many spheres to make.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub enum Amount {
    /// Exactly this many spheres.
    Count(usize),
    /// Until the solid fraction reaches 1 - porosity of the region volume [-].
    Porosity(f64),
}

/// A generation request.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct GenerateSpec {
    /// Where.
    pub region: Region,
    /// How many.
    pub amount: Amount,
    /// Smallest radius [m].
    pub r_min: f64,
    /// Largest radius [m].
    pub r_max: f64,
    /// Material of the new spheres.
    pub material: MaterialId,
    /// RNG seed (ChaCha8).
    pub seed: u64,
    /// Attempts per sphere before giving up.
    pub attempts_per_sphere: usize,
}

/// Places spheres that overlap neither each other nor the world's existing spheres.
/// Random sequential addition jams near 35-40 % solid fraction for one size: lower
/// porosities than about 0.62 usually fail with `GenerationFailed`.
pub fn generate_spheres(world: &mut World, spec: &GenerateSpec) -> DemResult<Vec<usize>> {
    if !(spec.r_min > 0.0 && spec.r_max >= spec.r_min && spec.r_max.is_finite()) {
        return Err(DemError::InvalidParameter {
            what: "radius range",
            detail: format!("[{}, {}] m", spec.r_min, spec.r_max),
        });
    }
    let (lo, hi) = match spec.region {
        Region::Box { min, max } => (min, max),
        Region::Cylinder { base, radius, height } => {
            (base - Vec3::new(radius, radius, 0.0), base + Vec3::new(radius, radius, height))
        }
    };
    if (0..3).any(|k| hi[k] - lo[k] < 2.0 * spec.r_max) {
        return Err(DemError::InvalidParameter { what: "region", detail: "smaller than the largest sphere".into() });
    }
    let (target_count, target_volume) = match spec.amount {
        Amount::Count(n) => (n, f64::INFINITY),
        Amount::Porosity(p) if (0.0..1.0).contains(&p) => (usize::MAX, (1.0 - p) * spec.region.volume()),
        Amount::Porosity(p) => {
            return Err(DemError::InvalidParameter { what: "porosity", detail: format!("{p} must be in [0, 1)") });
        }
    };
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    // Dense cell grid of placed spheres (existing ones included), cell edge 2 r_max.
    let h = 2.0 * spec.r_max;
    let dims: Vec<usize> = (0..3).map(|k| (((hi[k] - lo[k]) / h).ceil() as usize).max(1)).collect();
    if dims.iter().product::<usize>() > 50_000_000 {
        return Err(DemError::InvalidParameter {
            what: "region",
            detail: "too many cells for the radius range".into(),
        });
    }
    let mut cells: Vec<Vec<(Vec3, f64)>> = vec![Vec::new(); dims[0] * dims[1] * dims[2]];
    let cell_of = |p: &Vec3| -> [usize; 3] {
        let mut c = [0; 3];
        for k in 0..3 {
            c[k] = (((p[k] - lo[k]) / h).floor().max(0.0) as usize).min(dims[k] - 1);
        }
        c
    };
    let index = |c: [usize; 3]| (c[2] * dims[1] + c[1]) * dims[0] + c[0];
    let existing: Vec<(Vec3, f64)> = world.positions().iter().copied().zip(world.radii().iter().copied()).collect();
    for &(p, r) in &existing {
        if (0..3).all(|k| p[k] + r >= lo[k] - h && p[k] - r <= hi[k] + h) {
            cells[index(cell_of(&p))].push((p, r));
        }
    }
    // Existing spheres larger than r_max may reach beyond neighbouring cells: check them all.
    let big: Vec<(Vec3, f64)> = existing.iter().copied().filter(|&(_, r)| r > spec.r_max).collect();
    let mut placed = Vec::new();
    let mut volume = 0.0;
    let mut attempts = 0usize;
    let mut fails = 0usize;
    while placed.len() < target_count && volume < target_volume {
        if fails >= spec.attempts_per_sphere.max(1) {
            // Both amounts are unmet here (the loop condition checks them).
            return Err(DemError::GenerationFailed {
                placed: placed.len(),
                requested: if target_count == usize::MAX { placed.len() + 1 } else { target_count },
                attempts,
            });
        }
        attempts += 1;
        let r = if spec.r_max > spec.r_min { rng.random_range(spec.r_min..=spec.r_max) } else { spec.r_min };
        let p = match spec.region {
            Region::Box { min, max } => Vec3::new(
                rng.random_range(min.x + r..=max.x - r),
                rng.random_range(min.y + r..=max.y - r),
                rng.random_range(min.z + r..=max.z - r),
            ),
            Region::Cylinder { base, radius, height } => {
                if radius <= r {
                    return Err(DemError::InvalidParameter {
                        what: "region",
                        detail: "cylinder narrower than a sphere".into(),
                    });
                }
                let rr = radius - r;
                loop {
                    let x: f64 = rng.random_range(-rr..=rr);
                    let y: f64 = rng.random_range(-rr..=rr);
                    if x * x + y * y <= rr * rr {
                        break base + Vec3::new(x, y, rng.random_range(r..=height - r));
                    }
                }
            }
        };
        let c = cell_of(&p);
        let mut ok = true;
        'scan: for z in c[2].saturating_sub(1)..=(c[2] + 1).min(dims[2] - 1) {
            for y in c[1].saturating_sub(1)..=(c[1] + 1).min(dims[1] - 1) {
                for x in c[0].saturating_sub(1)..=(c[0] + 1).min(dims[0] - 1) {
                    for &(q, rq) in &cells[index([x, y, z])] {
                        if (p - q).norm_squared() < (r + rq) * (r + rq) {
                            ok = false;
                            break 'scan;
                        }
                    }
                }
            }
        }
        if ok {
            ok = big.iter().all(|&(q, rq)| (p - q).norm_squared() >= (r + rq) * (r + rq));
        }
        if !ok {
            fails += 1;
            continue;
        }
        fails = 0;
        cells[index(c)].push((p, r));
        placed.push(world.add_sphere(p, r, spec.material)?);
        volume += 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    }
    Ok(placed)
}
