//! The settle benchmark of ../shared/bench: reads a LIGGGHTS data file, builds the scene of
//! `in.bench_liggghts` (five plane walls, gravity, Hertz-Mindlin with tangential history, or the
//! linear model), runs it and reports throughput and the end state.

use std::time::Instant;

use crate::Vec3;
use crate::error::{DemError, DemResult};
use crate::material::{Material, ModelKind};
use crate::walls::WallShape;
use crate::world::World;

/// One sphere of a LIGGGHTS `atom_style granular` data file.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct DataAtom {
    /// Atom id.
    pub id: u64,
    /// Atom type.
    pub kind: u32,
    /// Diameter [m].
    pub diameter: f64,
    /// Density [kg/m^3].
    pub density: f64,
    /// Position [m].
    pub pos: Vec3,
}

/// Parses the `Atoms` section (`id type diameter density x y z`) of a LIGGGHTS data file.
/// Atoms are returned sorted by id.
pub fn parse_liggghts_data(text: &str, path: &str) -> DemResult<Vec<DataAtom>> {
    let mut atoms = Vec::new();
    let mut in_atoms = false;
    let err = |line: usize, detail: String| DemError::Input { path: path.to_string(), line, detail };
    for (ln, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let first = line.split_whitespace().next().unwrap_or("");
        if first.chars().next().is_some_and(|c| c.is_ascii_alphabetic()) {
            in_atoms = first == "Atoms";
            continue;
        }
        if !in_atoms {
            continue;
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.len() < 7 {
            return Err(err(ln + 1, format!("expected `id type diameter density x y z`, got {} fields", f.len())));
        }
        let num = |k: usize| f[k].parse::<f64>().map_err(|e| err(ln + 1, format!("field {}: {e}", k + 1)));
        let id = f[0].parse::<u64>().map_err(|e| err(ln + 1, format!("atom id: {e}")))?;
        let kind = f[1].parse::<u32>().map_err(|e| err(ln + 1, format!("atom type: {e}")))?;
        atoms.push(DataAtom {
            id,
            kind,
            diameter: num(2)?,
            density: num(3)?,
            pos: Vec3::new(num(4)?, num(5)?, num(6)?),
        });
    }
    if atoms.is_empty() {
        return Err(err(0, "no `Atoms` section with atoms".into()));
    }
    atoms.sort_by_key(|a| a.id);
    Ok(atoms)
}

/// Contact model of the benchmark run.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
pub enum BenchModel {
    /// Hertz-Mindlin with tangential history (LIGGGHTS' scene).
    Hertz,
    /// PFC linear with kn = 2 E* sqrt(R* d_ref), d_ref = 1 % of R*, the Hertz tangent
    /// stiffness at that overlap (about 1.2e4 N/m here), ks = kn, no dashpots, same friction.
    Linear,
}

/// Benchmark options.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct BenchOptions {
    /// Steps to run.
    pub steps: u64,
    /// Contact model.
    pub model: BenchModel,
    /// Verlet skin [m] (LIGGGHTS uses 0.001).
    pub skin: f64,
}

impl Default for BenchOptions {
    fn default() -> Self {
        Self { steps: 20_000, model: BenchModel::Hertz, skin: 0.001 }
    }
}

/// What a benchmark run measured.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct BenchReport {
    /// Steps run.
    pub steps: u64,
    /// Spheres.
    pub spheres: usize,
    /// Rayon threads used.
    pub threads: usize,
    /// Wall-clock time of the stepping loop [s].
    pub wall_time: f64,
    /// Spheres times steps per second [1/s].
    pub sphere_steps_per_s: f64,
    /// Sphere-sphere contacts at the end.
    pub pair_contacts: usize,
    /// Sphere-wall contacts at the end.
    pub wall_contacts: usize,
    /// Candidate pairs in the Verlet list at the end.
    pub neighbour_pairs: usize,
    /// Translational kinetic energy at the end [J].
    pub kinetic_translational: f64,
    /// Rotational kinetic energy at the end [J].
    pub kinetic_rotational: f64,
}

/// Box side of the scene [m].
pub const BOX_SIDE: f64 = 0.275;

/// Builds the benchmark world (uses the data file's diameter and density of each atom).
pub fn build_settle_world(atoms: &[DataAtom], opts: &BenchOptions) -> DemResult<World> {
    let mut w = World::new();
    let density = atoms[0].density;
    let young = 1e7;
    let poisson = 0.3;
    let r = 0.5 * atoms[0].diameter;
    let e_star = young / (2.0 * (1.0 - poisson * poisson));
    let rstar = 0.5 * r;
    let kn = 2.0 * e_star * (rstar * 0.01 * rstar).sqrt();
    let mat = w.add_material(Material {
        density,
        kn,
        ks: kn,
        friction: 0.5,
        local_damping: 0.0,
        young,
        poisson,
        restitution: 0.5,
        normal_damping_ratio: 0.0,
        shear_damping_ratio: 0.0,
        rolling_friction: 0.0,
        rolling_damping: 0.0,
    })?;
    let kind = match opts.model {
        BenchModel::Hertz => ModelKind::HertzMindlin,
        BenchModel::Linear => ModelKind::Linear,
    };
    w.set_contact_model(mat, mat, kind)?;
    for a in atoms {
        if a.density != density {
            return Err(DemError::Input {
                path: String::new(),
                line: 0,
                detail: format!("atom {} has density {} kg/m^3, expected one material of {density}", a.id, a.density),
            });
        }
        w.add_sphere(a.pos, 0.5 * a.diameter, mat)?;
    }
    let planes = [
        (Vec3::zeros(), Vec3::z()),
        (Vec3::zeros(), Vec3::x()),
        (Vec3::new(BOX_SIDE, 0.0, 0.0), -Vec3::x()),
        (Vec3::zeros(), Vec3::y()),
        (Vec3::new(0.0, BOX_SIDE, 0.0), -Vec3::y()),
    ];
    for (point, normal) in planes {
        w.add_wall(WallShape::Plane { point, normal }, mat)?;
    }
    w.set_gravity(Vec3::new(0.0, 0.0, -9.81));
    w.settings.skin = Some(opts.skin);
    w.settings.track_energy = false;
    w.settings.force_statistics = false;
    w.set_timestep(1e-5)?;
    Ok(w)
}

/// Reads `path`, builds the scene and runs it in the current rayon pool.
pub fn run_settle(path: &str, opts: &BenchOptions) -> DemResult<BenchReport> {
    let text = std::fs::read_to_string(path).map_err(|e| DemError::Input {
        path: path.to_string(),
        line: 0,
        detail: e.to_string(),
    })?;
    let atoms = parse_liggghts_data(&text, path)?;
    let mut w = build_settle_world(&atoms, opts)?;
    let t0 = Instant::now();
    w.cycle(opts.steps)?;
    let wall_time = t0.elapsed().as_secs_f64();
    let (kt, kr) = w.kinetic_energy();
    Ok(BenchReport {
        steps: opts.steps,
        spheres: w.sphere_count(),
        threads: rayon::current_num_threads(),
        wall_time,
        sphere_steps_per_s: w.sphere_count() as f64 * opts.steps as f64 / wall_time.max(1e-12),
        pair_contacts: w.pair_contact_count(),
        wall_contacts: w.wall_contact_count(),
        neighbour_pairs: w.neighbour_pair_count(),
        kinetic_translational: kt,
        kinetic_rotational: kr,
    })
}
