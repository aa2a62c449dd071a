//! A ballast sample at a target void ratio: grains drawn from a grading curve, deposited
//! without overlap (`crate::packing`), then settled and compacted as rigid clumps in a private
//! DEM `World` (floor, cylinder wall, servo-driven top platen) and brought to rest.
//!
//! Void ratio (the lab's definition, `e = G_s rho_w / rho_d - 1`):
//! `e = V / V_s - 1`, with `V_s` the sum of the grains' mesh volumes (their mass over the
//! rock density) and `V = pi R^2 H` the mould volume under a horizontal plate resting on the
//! sample: `H` is the height of the highest member-sphere top above the floor (the lab fits
//! its loading plate on the ballast and reads the height the same way; the platen presses
//! until it stands at the target height). [`Sample::sphere_void_ratio`] gives the same with
//! `V_s` the union-of-spheres volume (the DEM's contact geometry);
//! [`Sample::surface_void_ratio`] uses the mean rough surface ([`surface_height`]) for `H`.
//!
//! Stages (each stops on its own criterion; the step budget is shared):
//! 1. draw (template, size) pairs bin by bin of the curve so that the mass in each sieve
//!    interval follows the curve within one grain, until the solid volume that fills the
//!    mould to `height` at the target void ratio is reached; shuffle; deposit;
//! 2. press with the top platen down to the target height; its speed is cut as its stress
//!    nears `max_stress`, as it nears the target and while the grains move; the friction is
//!    lowered step by step (not below `compaction_friction`) only while the platen stalls;
//! 3. hold the platen, restore the friction, rest (to `settle_ratio`, at most `stage_steps`);
//! 4. lift the platen off, rest under gravity between floor and wall alone, to `ratio` (at
//!    most `stage_steps`); while the sample then stands above the target, the platen aims
//!    lower by the excess and stages 2-4 run again (at most `PRESS_ROUNDS` rounds);
//!    then, with `shake_cycles`, the mould is shaken vertically and the pack rests again;
//! 5. restore the true stiffness (when `stiffness_scale` < 1, doubling it every `ramp_steps`)
//!    and rest to `ratio`;
//! 6. restore the true inertia and, unless it is kept, remove the rest dashpot, and check the
//!    rest under the material's own law: the state handed back.
//!
//! With `calm` the rests (3-5) also use kinetic damping (`Compaction::solve_calm`).
//! Stages 2-5 run with a contact dashpot (`rest_damping`, normal and shear) on top of the
//! material's local damping (or `stage_damping`): local damping alone lets stiff clump packs
//! creep-tip for millions of steps (crates/impact-dem/tests/clump_rest.rs). They also run density-scaled
//! (`density_scale`): the small grains are made heavier, so they no longer set the time step;
//! gravity acts on the true masses, so a state at rest is one at the true inertia.

use impact_dem::rigid::{ClumpTemplate, MassProperties, RigidBody};
use impact_dem::{BodyId, Material, ModelKind, PairLaw, Vec3, WallId, WallShape, World};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{GrainError, positive};
use crate::gradation::{SieveTable, percent_passing};
use crate::packing::{GrainPlacement, PackingParams, PackingTemplate, pack_grains};

/// What to generate and how to compact it.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct SampleSpec {
    /// Inner radius of the mould [m] (0.15 for the paper).
    pub radius: f64,
    /// Height of the sample at the target void ratio [m].
    pub height: f64,
    /// Target void ratio (mesh volumes) [-] (0.74 for the paper).
    pub void_ratio: f64,
    /// Seed of every random draw [-].
    pub seed: u64,
    /// Grain material: density, contact stiffness, friction, local damping.
    pub material: Material,
    /// Contact law of grain-grain and grain-wall contacts.
    pub model: ModelKind,
    /// Gravity along -z [m/s^2].
    pub gravity: f64,
    /// Friction coefficient while the platen presses [-].
    pub compaction_friction: f64,
    /// Factor on the contact stiffness while the platen presses [-]: softer contacts allow a
    /// longer time step (by its inverse square root); the true stiffness is restored for the
    /// rest stages, so the final state does not depend on it beyond the rearrangement it
    /// allows.
    pub stiffness_scale: f64,
    /// Largest platen speed [m/s].
    pub platen_speed: f64,
    /// Platen stress at which the platen stops advancing [Pa].
    pub max_stress: f64,
    /// Unbalanced-force ratio ending the rest under the held platen [-].
    pub settle_ratio: f64,
    /// Unbalanced-force ratio of the final rest [-] (1e-5 for the paper's `solve ratio`).
    pub ratio: f64,
    /// Most steps of each intermediate rest (under the platen, after lifting it) [-].
    pub stage_steps: u64,
    /// Steps over which the stiffness doubles on the way back from `stiffness_scale`, in
    /// eight equal factors 2^(1/8) [-].
    pub ramp_steps: u64,
    /// Step budget of all stages together [-].
    pub max_steps: u64,
    /// Cycles of vertical shaking after the last rest at the scaled stiffness, before the
    /// stiffness is restored (0 = none) [-]: the mould moves up and down, which in its frame
    /// is gravity `g (1 + shake_amplitude sin(2 pi shake_frequency t))`. Soft contacts wedge
    /// small grains in throats that open when the overlaps shrink, and they then percolate
    /// at the paper's stiffness for a million steps (docs/grains.md); shaken while the
    /// steps are long, they fall through first.
    pub shake_cycles: u64,
    /// Peak acceleration of the shaking, as a fraction of gravity [-] (1 = the grains weigh
    /// nothing at the top of each cycle, where the mould accelerates down at g).
    pub shake_amplitude: f64,
    /// Frequency of the shaking [Hz].
    pub shake_frequency: f64,
    /// Trial drop points per grain in the deposition [-].
    pub candidates: usize,
    /// Time step as a fraction of the critical step [-].
    pub safety: f64,
    /// Time step as a fraction of the critical step from the stiffness ramp on (stages 5-6)
    /// [-]; `None` = `safety`. The rest at the paper's stiffness takes most of the steps and
    /// its length is set in model time (grains creeping under gravity), so its step count
    /// falls as the step grows; the soft stages are kept at `safety`, where a longer step
    /// changed how the pack springs back after each lift (docs/grains.md).
    pub rest_safety: Option<f64>,
    /// Contact dashpot while pressing and resting, fraction of critical damping [-] (linear:
    /// normal and shear ratios `beta_n`, `beta_s`; Hertz: the damping of that ratio): local
    /// damping alone lets stiff clump packs creep-tip for millions of steps
    /// (crates/impact-dem/tests/clump_rest.rs); 0 = local damping only.
    pub rest_damping: f64,
    /// Keep the rest dashpot in the final rest (the state handed back) instead of checking
    /// the rest under the material's own law [-].
    pub keep_rest_damping: bool,
    /// Largest density-scaling factor of a grain while pressing and resting [-] (1 = true
    /// inertia throughout): each grain's inertia is raised until its own critical step
    /// reaches the heaviest grain's, at most by this factor, so the small grains no longer
    /// set the time step. Gravity acts on the true masses, so a state at rest is one at true
    /// inertia; the final check runs with the true inertia.
    pub density_scale: f64,
    /// Local damping coefficient of the grains while pressing and resting (stages 2-5) [-],
    /// `None` = the material's; the material's is restored for the final check. On the
    /// 200 mm pack at 1/1000 of the paper's stiffness the rest after lifting the platen
    /// ended in 33,650 steps at 0.3 and was still at ratio 3e-2 after 100,000 at 0.7
    /// (docs/grains.md).
    pub stage_damping: Option<f64>,
    /// Local damping coefficient of the grains while they fall from the loose placement and
    /// the platen first presses them (the first press round) [-], `None` = `stage_damping`.
    /// A grain falling freely under local damping alpha accelerates at (1 - alpha) g, so a
    /// higher value lands the grains more gently and the deposit looser: for seeds whose
    /// deposit settles under gravity alone denser than the target, which the platen cannot
    /// loosen (docs/grains.md, Session 10).
    pub deposit_damping: Option<f64>,
    /// Kinetic damping in every rest (stages 3-5): each time the grains' total kinetic
    /// energy (at the inertia they move with) passes a peak, every grain is stopped (dynamic
    /// relaxation; PFC's `calm` applied at kinetic-energy peaks). A numerical device of the
    /// rest only: a state at rest does not depend on it. Measured on the paper-size pack
    /// (docs/grains.md): the rest under the platen ended in about 20,000 steps instead of
    /// standing at ratio 1e-2 after 30,000. `false` = damping alone.
    pub calm: bool,
    /// Print each stage's end (and every 20,000 steps of a rest: ratio, void ratio, time,
    /// energies, the grains out of balance) to standard error, for long generations. The
    /// private world keeps its energy ledger only then (about 4% of a step).
    pub trace: bool,
}

impl SampleSpec {
    /// A spec with the usual controls: linear contacts, friction not below 0.1 while pressing,
    /// true stiffness, platen at most 0.5 m/s and 20 kPa, intermediate rests to ratio 1e-3 in at
    /// most 100,000 steps, final rest to 1e-5, 2 million steps in all, 16 drop points, time
    /// step 0.3 of the critical step, gravity 9.81 m/s^2, rest dashpots at 0.5 of critical
    /// (removed for the final check), density scaling up to 10, the material's local damping
    /// throughout.
    pub fn new(radius: f64, height: f64, void_ratio: f64, material: Material, seed: u64) -> SampleSpec {
        SampleSpec {
            radius,
            height,
            void_ratio,
            seed,
            material,
            model: ModelKind::Linear,
            gravity: 9.81,
            compaction_friction: 0.1,
            stiffness_scale: 1.0,
            platen_speed: 0.5,
            max_stress: 20e3,
            settle_ratio: 1e-3,
            ratio: 1e-5,
            stage_steps: 100_000,
            ramp_steps: 1000,
            max_steps: 2_000_000,
            shake_cycles: 0,
            shake_amplitude: 1.0,
            shake_frequency: 25.0,
            candidates: 16,
            safety: 0.3,
            rest_safety: None,
            rest_damping: 0.5,
            keep_rest_damping: false,
            density_scale: 10.0,
            stage_damping: None,
            deposit_damping: None,
            calm: false,
            trace: false,
        }
    }

    fn validate(&self) -> Result<(), GrainError> {
        positive("sample radius", self.radius)?;
        positive("sample height", self.height)?;
        positive("void ratio", self.void_ratio)?;
        positive("gravity", self.gravity)?;
        positive("platen speed", self.platen_speed)?;
        positive("maximum platen stress", self.max_stress)?;
        if !(self.stiffness_scale > 0.0 && self.stiffness_scale <= 1.0) {
            return Err(GrainError::Invalid {
                what: "stiffness scale",
                message: format!("must be in (0, 1], got {}", self.stiffness_scale),
            });
        }
        positive("settling ratio", self.settle_ratio)?;
        if self.shake_cycles > 0 {
            positive("shaking frequency", self.shake_frequency)?;
            if !(self.shake_amplitude.is_finite() && self.shake_amplitude >= 0.0) {
                return Err(GrainError::Invalid {
                    what: "shaking amplitude",
                    message: format!("must be a fraction of gravity >= 0, got {}", self.shake_amplitude),
                });
            }
        }
        positive("rest ratio", self.ratio)?;
        if self.ramp_steps < RAMP_PIECES {
            return Err(GrainError::Invalid {
                what: "stiffness ramp",
                message: format!(
                    "ramp_steps must be at least {RAMP_PIECES} (one step a factor), got {}",
                    self.ramp_steps
                ),
            });
        }
        if !(self.compaction_friction.is_finite() && self.compaction_friction >= 0.0) {
            return Err(GrainError::Invalid {
                what: "compaction friction",
                message: format!("must be >= 0, got {}", self.compaction_friction),
            });
        }
        if !(self.rest_damping.is_finite() && self.rest_damping >= 0.0) {
            return Err(GrainError::Invalid {
                what: "rest damping",
                message: format!("must be a damping ratio >= 0, got {}", self.rest_damping),
            });
        }
        if !(self.density_scale.is_finite() && self.density_scale >= 1.0) {
            return Err(GrainError::Invalid {
                what: "density scale",
                message: format!("must be >= 1 (1 = true inertia), got {}", self.density_scale),
            });
        }
        for (what, value) in [("stage damping", self.stage_damping), ("deposit damping", self.deposit_damping)] {
            if let Some(d) = value
                && !(d.is_finite() && (0.0..1.0).contains(&d))
            {
                return Err(GrainError::Invalid {
                    what,
                    message: format!("must be a local damping coefficient in [0, 1), got {d}"),
                });
            }
        }
        for (what, value) in [("time step safety", Some(self.safety)), ("rest time step safety", self.rest_safety)] {
            if let Some(s) = value
                && !(s > 0.0 && s <= 1.0)
            {
                return Err(GrainError::Invalid { what, message: format!("must be in (0, 1], got {s}") });
            }
        }
        if self.candidates == 0 || self.max_steps == 0 {
            return Err(GrainError::Invalid {
                what: "sample",
                message: "needs at least one drop point and one step".into(),
            });
        }
        Ok(())
    }
}

/// Steps taken by each stage.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StageSteps {
    /// Pressing with the platen [-].
    pub press: u64,
    /// Rest under the held platen, friction restored [-].
    pub hold: u64,
    /// Platen lifted off, rest under gravity [-].
    pub release: u64,
    /// Shaking and the rest after it (`SampleSpec::shake_cycles`) [-].
    pub shake: u64,
    /// Rest with the true contact stiffness (ramp included) [-].
    pub rest: u64,
    /// Rest check under the material's own law once the rest dashpot is removed [-].
    pub check: u64,
}

impl StageSteps {
    /// Steps of all stages [-].
    pub fn total(&self) -> u64 {
        self.press + self.hold + self.release + self.shake + self.rest + self.check
    }
}

/// A generated sample at rest.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct Sample {
    /// Final poses: the template's centroid and the rotation of its mesh axes.
    pub grains: Vec<GrainPlacement>,
    /// Sum of the grains' mesh volumes [m^3].
    pub solid_volume: f64,
    /// Sum of the grains' union-of-spheres volumes [m^3].
    pub sphere_volume: f64,
    /// Height of a plate resting on the sample at the end: the highest sphere top [m].
    pub bed_height: f64,
    /// Void ratio under the mean surface ([`surface_height`]) instead of the plate [-].
    pub surface_void_ratio: f64,
    /// Void ratio at the end (module doc) [-].
    pub void_ratio: f64,
    /// Void ratio with the union-of-spheres volumes [-].
    pub sphere_void_ratio: f64,
    /// Void ratio of the deposited (loose) placement [-].
    pub loose_void_ratio: f64,
    /// Void ratio when the platen reached the target height [-].
    pub pressed_void_ratio: f64,
    /// Void ratio when the stiffness ramp began, the end of the soft stages [-]: the rest at
    /// the true stiffness can compact a pack further (grains creeping into a denser packing).
    pub soft_void_ratio: f64,
    /// Lowest friction coefficient the pressing needed [-].
    pub pressing_friction: f64,
    /// Achieved percent passing by mass at the curve's sieves [%].
    pub passing: SieveTable,
    /// Unbalanced-force ratio at the end [-].
    pub ratio: f64,
    /// Steps of each stage.
    pub steps: StageSteps,
    /// Time step of the compaction world [s].
    pub dt: f64,
    /// Member spheres in the sample [-].
    pub spheres: usize,
    /// Column width of [`surface_height`] for this sample: the grains' mean sieve size [m].
    pub column: f64,
}

/// Void ratio of `solid_volume` [m^3] in a mould of `radius` [m] filled to `height` [m].
pub fn void_ratio(radius: f64, height: f64, solid_volume: f64) -> f64 {
    std::f64::consts::PI * radius * radius * height / solid_volume - 1.0
}

/// Draw (template index, sieve size [m]) pairs until their mesh volume reaches
/// `solid_volume` [m^3]: each grain gets a random template, then the sieve interval of
/// `curve` whose share of the volume so far lags its target share most (`m_k / f_k`
/// smallest), then a size log-uniform in that interval. The mass in every interval follows the
/// curve within about one grain; the list is shuffled. The curve must run from 0 % to 100 %.
pub fn draw_grains(
    templates: &[PackingTemplate],
    curve: &SieveTable,
    solid_volume: f64,
    seed: u64,
) -> Result<Vec<(usize, f64)>, GrainError> {
    positive("solid volume", solid_volume)?;
    let (s, p) = (curve.sizes(), curve.passing());
    if p[0] != 0.0 || p[p.len() - 1] != 100.0 {
        return Err(GrainError::Sieve(format!(
            "a sample's curve must run from 0 % to 100 % passing, got {} % to {} %",
            p[0],
            p[p.len() - 1]
        )));
    }
    if templates.is_empty() {
        return Err(GrainError::Invalid { what: "sample", message: "needs at least one grain template".into() });
    }
    // Sieve intervals with a positive share: (lower size, upper size, share).
    let bins: Vec<(f64, f64, f64)> =
        (1..s.len()).filter(|&k| p[k] > p[k - 1]).map(|k| (s[k - 1], s[k], (p[k] - p[k - 1]) / 100.0)).collect();
    let mut mass = vec![0.0; bins.len()];
    let mut total = 0.0;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    loop {
        let t = rng.random_range(0..templates.len());
        let mut k = 0;
        for j in 1..bins.len() {
            let (lag_j, lag_k) = (mass[j] / bins[j].2, mass[k] / bins[k].2);
            if lag_j < lag_k || (lag_j == lag_k && bins[j].2 > bins[k].2) {
                k = j;
            }
        }
        let (lo, hi, _) = bins[k];
        let d = lo * (hi / lo).powf(rng.random::<f64>());
        let v = templates[t].volume * (d / templates[t].sieve_size).powi(3);
        // Stop at the count whose volume is nearest the target.
        if total + v > solid_volume && total + v - solid_volume > solid_volume - total {
            break;
        }
        out.push((t, d));
        mass[k] += v;
        total += v;
        if total >= solid_volume {
            break;
        }
    }
    for i in (1..out.len()).rev() {
        let j = rng.random_range(0..=i);
        out.swap(i, j);
    }
    Ok(out)
}

/// A rigid clump of `t` scaled by `scale` at `density` [kg/m^3]: the mesh's mass properties.
pub fn scaled_clump(t: &PackingTemplate, scale: f64, density: f64) -> Result<ClumpTemplate, GrainError> {
    let s3 = scale * scale * scale;
    let props = MassProperties {
        mass: density * t.volume * s3,
        volume: t.volume * s3,
        centroid: Vector3::zeros(),
        inertia: t.unit_inertia * (density * s3 * scale * scale),
    };
    let centres: Vec<Vector3<f64>> = t.centres.iter().map(|c| c * scale).collect();
    let radii: Vec<f64> = t.radii.iter().map(|r| r * scale).collect();
    Ok(ClumpTemplate::with_properties(&centres, &radii, props)?)
}

/// Generate a sample of grains from `templates` graded by `curve` (module doc).
pub fn generate_sample(
    templates: &[PackingTemplate],
    curve: &SieveTable,
    spec: &SampleSpec,
) -> Result<Sample, GrainError> {
    spec.validate()?;
    let area = std::f64::consts::PI * spec.radius * spec.radius;
    let target_solid = area * spec.height / (1.0 + spec.void_ratio);
    let grains = draw_grains(templates, curve, target_solid, spec.seed)?;
    let packing = pack_grains(
        templates,
        &grains,
        &PackingParams {
            radius: spec.radius,
            height: f64::MAX,
            candidates: spec.candidates,
            seed: spec.seed.wrapping_add(1),
        },
    )?;
    let mut c = Compaction::new(templates, &packing.grains, spec)?;
    let loose_void_ratio = c.void_ratio();
    c.press()?;
    let pressed_void_ratio = c.void_ratio();
    // Under the platen the pack is squeezed (its top overlaps the platen, more so at a scaled
    // stiffness); lifted off, it springs back. While it then rests above the target, the
    // platen aims lower by the excess and presses again.
    for round in 1..=PRESS_ROUNDS {
        c.hold()?;
        c.release()?;
        if c.void_ratio() <= spec.void_ratio + 0.25 * VOID_RATIO_TOLERANCE || round == PRESS_ROUNDS {
            break;
        }
        c.aim -= top_of(&c.world) - c.target_height;
        c.press()?;
    }
    if spec.shake_cycles > 0 {
        c.shake()?;
    }
    c.stiffen()?;
    c.finish(templates, packing.grains, loose_void_ratio, pressed_void_ratio, curve)
}

/// The private world a sample is compacted in.
struct Compaction<'a> {
    spec: &'a SampleSpec,
    world: World,
    law: PairLaw,
    material: impact_dem::MaterialId,
    platen: WallId,
    bodies: Vec<BodyId>,
    clumps: Vec<ClumpTemplate>,
    solid_volume: f64,
    /// Platen height at the target void ratio [m].
    target_height: f64,
    /// Height the platen presses down to [m]: `target_height` at first, lowered by what the
    /// sample stood above the target after each release (`generate_sample`).
    aim: f64,
    /// Mean sieve size, the length scale of the platen's approach [m].
    mean_size: f64,
    steps: StageSteps,
    /// The stiffness ramp has begun: the step is `rest_safety` of the critical one.
    stiffening: bool,
    /// The first press round (the deposit) is over.
    deposited: bool,
    /// Void ratio when the stiffness ramp began [-].
    soft_void_ratio: f64,
    used: u64,
    /// Lowest friction the pressing needed [-].
    lowest_friction: f64,
    /// Column maxima of [`surface_height`].
    columns: Vec<f64>,
    /// Kinetic energy at which the platen stops [J].
    calm_energy: f64,
    /// Each grain's density-scaling factor while pressing [-].
    scales: Vec<f64>,
}

/// Most press-hold-release rounds [-].
const PRESS_ROUNDS: usize = 4;

/// Half-width of the void ratio band the sample must end in [-] (the brief's +- 0.02).
pub const VOID_RATIO_TOLERANCE: f64 = 0.02;

/// Steps between two trace lines of a rest [-].
const TRACE_STEPS: u64 = 20_000;

/// Steps between two platen speed updates [-].
const CONTROL_INTERVAL: u64 = 10;

/// Pieces of each doubling of the contact stiffness back to the material's [-].
const RAMP_PIECES: u64 = 8;

/// Time over which a loaded platen must keep 5 % of its speed, or the friction is cut [s].
const STALL_WINDOW: f64 = 0.005;

impl<'a> Compaction<'a> {
    fn new(
        templates: &[PackingTemplate],
        grains: &[GrainPlacement],
        spec: &'a SampleSpec,
    ) -> Result<Compaction<'a>, GrainError> {
        let mut world = World::new();
        // Only the trace reads the private world's energy ledger: without it the pair kernel,
        // the kicks and the ledger skip their energy terms (the motion is the same, bit for bit).
        world.settings.track_energy = spec.trace;
        let material = world.add_material(spec.material)?;
        world.set_contact_model(material, material, spec.model)?;
        let law = world.pair_law(material, material)?;
        let z = Vec3::z();
        world.add_wall(WallShape::Plane { point: Vec3::zeros(), normal: z }, material)?;
        world.add_wall(
            WallShape::Cylinder { base: Vec3::zeros(), axis: z, radius: spec.radius, inside: true, length: None },
            material,
        )?;
        let mut bodies = Vec::with_capacity(grains.len());
        let mut clumps = Vec::with_capacity(grains.len());
        let mut solid_volume = 0.0;
        for g in grains {
            let t = &templates[g.template];
            let clump = scaled_clump(t, g.scale, spec.material.density)?;
            solid_volume += clump.properties.volume;
            bodies.push(world.add_clump(&clump, g.position, g.orientation, material)?);
            clumps.push(clump);
        }
        if bodies.is_empty() {
            return Err(GrainError::Invalid { what: "sample", message: "no grain fits the mould".into() });
        }
        let scales = density_scales(&clumps, spec.material.kn, spec.material.ks, spec.density_scale);
        let top = top_of(&world) + 1e-3;
        let platen = world.add_wall(WallShape::Plane { point: Vec3::new(0.0, 0.0, top), normal: -z }, material)?;
        world.set_gravity(Vec3::new(0.0, 0.0, -spec.gravity));
        world.set_auto_timestep(spec.safety)?;
        let area = std::f64::consts::PI * spec.radius * spec.radius;
        let mean_size = grains.iter().map(|g| g.size).sum::<f64>() / grains.len() as f64;
        Ok(Compaction {
            spec,
            world,
            law,
            material,
            platen,
            bodies,
            clumps,
            solid_volume,
            target_height: solid_volume * (1.0 + spec.void_ratio) / area,
            aim: solid_volume * (1.0 + spec.void_ratio) / area,
            mean_size,
            steps: StageSteps::default(),
            stiffening: false,
            deposited: false,
            soft_void_ratio: f64::NAN,
            used: 0,
            lowest_friction: spec.material.friction,
            columns: Vec::new(),
            scales,
            calm_energy: 1e-3
                * solid_volume
                * spec.material.density
                * spec.gravity
                * solid_volume
                * (1.0 + spec.void_ratio)
                / area,
        })
    }

    /// Surface height of the sample now ([`surface_height`]) [m].
    fn surface(&mut self) -> f64 {
        let w = &self.world;
        let spheres = w.positions().iter().copied().zip(w.radii().iter().copied());
        surface_height(spheres, self.spec.radius, self.mean_size, &mut self.columns)
    }

    fn void_ratio(&self) -> f64 {
        void_ratio(self.spec.radius, top_of(&self.world), self.solid_volume)
    }

    fn budget(&mut self, stage: &str) -> Result<u64, GrainError> {
        let left = self.spec.max_steps.saturating_sub(self.used);
        if left == 0 {
            return Err(GrainError::Invalid {
                what: "sample",
                message: format!(
                    "the step budget of {} ran out before {stage} (void ratio {:.4}; {} grains, {} spheres)",
                    self.spec.max_steps,
                    self.void_ratio(),
                    self.bodies.len(),
                    self.world.sphere_count()
                ),
            });
        }
        Ok(left)
    }

    /// Solve to `ratio` within `cap` steps (and the budget); an error only when `strict`.
    /// The rest has the material's local damping and whatever dashpot the law in force has,
    /// and with `SampleSpec::calm` kinetic damping ([`Self::solve_calm`]).
    fn solve(&mut self, ratio: f64, cap: u64, strict: bool, stage: &str) -> Result<u64, GrainError> {
        let left = self.budget(stage)?.min(cap);
        // With `trace`, in pieces of TRACE_STEPS with a line after each.
        let piece = if self.spec.trace { TRACE_STEPS } else { u64::MAX };
        let (mut steps, mut converged, mut r) = (0, false, f64::INFINITY);
        while steps < left && !converged {
            let n = piece.min(left - steps);
            let (k, c, rr) = if self.spec.calm {
                self.solve_calm(ratio, n)?
            } else {
                let o = self.world.solve_ratio(ratio, n)?;
                (o.steps, o.converged, o.ratio)
            };
            (steps, converged, r) = (steps + k, c, rr);
            self.trace(stage, steps, r);
        }
        self.used += steps;
        if strict && !converged {
            return Err(GrainError::Invalid {
                what: "sample",
                message: format!("{stage}: unbalanced ratio {r:.3e} after {steps} steps, target {ratio:e}"),
            });
        }
        Ok(steps)
    }

    /// One trace line (`SampleSpec::trace`).
    fn trace(&self, stage: &str, steps: u64, ratio: f64) {
        if self.spec.trace {
            let (kt, kr) = self.world.kinetic_energy();
            let e = self.world.energy();
            eprintln!(
                "sample: {stage}: {steps} steps, ratio {ratio:.3e}, void ratio {:.4}, dt {:.3e} s, {} steps in all; \
                 kinetic {:.3e} J, gravity work {:.5e} J, slip {:.5e} J, local damping {:.5e} J, dashpots {:.5e} J",
                self.void_ratio(),
                self.world.dt(),
                self.used + steps,
                kt + kr,
                e.work_gravity,
                e.slip,
                e.local_damping,
                e.dashpot
            );
            eprintln!("{}", self.imbalance_line());
        }
    }

    /// The trace's second line: how many grains carry an unbalanced force above a tenth and a
    /// hundredth of their weight, and the four worst (their mass, force over weight, speed,
    /// spin, distance from the axis and height), which says what a long rest waits for: a few
    /// grains creeping or falling through the pack, or the whole pack ringing.
    fn imbalance_line(&self) -> String {
        // Without gravity the force itself is listed (over 1 N).
        let g = self.world.gravity().norm();
        let weight = |b: &RigidBody| if g > 0.0 { b.mass() * g } else { 1.0 };
        let mut worst: Vec<(f64, &RigidBody)> = self
            .bodies
            .iter()
            .filter_map(|&id| self.world.rigid_body(id))
            .map(|b| (b.free_force().norm() / weight(b), b))
            .collect();
        let tenth = worst.iter().filter(|w| w.0 > 0.1).count();
        let hundredth = worst.iter().filter(|w| w.0 > 0.01).count();
        worst.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut line = format!(
            "sample:   grains out of balance: {tenth} above 0.1 of their weight, {hundredth} above 0.01; worst:"
        );
        for (q, b) in worst.iter().take(4) {
            let p = b.position;
            line += &format!(
                " [{:.0} g, F/W {q:.3}, v {:.1e} m/s, spin {:.1e} rad/s, r {:.0} mm, z {:.0} mm]",
                b.mass() * 1e3,
                b.velocity.norm(),
                b.angular_velocity().norm(),
                p.x.hypot(p.y) * 1e3,
                p.z * 1e3
            );
        }
        line
    }

    /// Cycle until the unbalanced ratio is below `ratio` (checked every 10 steps, as
    /// `World::solve_ratio` does) or `cap` steps, with kinetic damping: after each step the
    /// grains' kinetic energy at the inertia they move with is compared with the step before,
    /// and when it falls after having risen (a peak) every grain is stopped. Returns (steps,
    /// converged, last ratio).
    fn solve_calm(&mut self, ratio: f64, cap: u64) -> Result<(u64, bool, f64), GrainError> {
        let (mut steps, mut last, mut rising, mut r) = (0, 0.0, false, f64::INFINITY);
        while steps < cap {
            self.world.cycle(1)?;
            steps += 1;
            let ke = self.inertial_energy();
            if rising && ke < last {
                self.stop_grains();
                (last, rising) = (0.0, false);
            } else {
                (last, rising) = (ke, ke > last);
            }
            if steps % 10 == 0 {
                r = self.world.unbalanced_ratio();
                if r < ratio {
                    return Ok((steps, true, r));
                }
            }
        }
        Ok((steps, false, r))
    }

    /// Every grain at rest (velocity and spin zero).
    fn stop_grains(&mut self) {
        for &id in &self.bodies {
            if let Some(b) = self.world.rigid_body_mut(id) {
                b.velocity = Vec3::zeros();
                b.set_angular_velocity(Vec3::zeros());
            }
        }
    }

    /// The compaction law: friction `friction`, stiffness (linear kn, ks; Hertz E*, G*) times
    /// `scale`, and with `damped` the rest dashpot (`rest_damping`, never below the
    /// material's own; a dashpot that would pull is cut, PFC's no-tension mode); the time
    /// step follows.
    fn set_compaction_law(&mut self, friction: f64, scale: f64, damped: bool) -> Result<(), GrainError> {
        let law = match self.law {
            PairLaw::Linear { kn, ks, beta_n, beta_s, no_tension_dashpot, rolling, .. } => PairLaw::Linear {
                kn: kn * scale,
                ks: ks * scale,
                friction,
                beta_n,
                beta_s,
                no_tension_dashpot,
                rolling,
            },
            PairLaw::Hertz { e_star, g_star, damp, .. } => {
                PairLaw::Hertz { e_star: e_star * scale, g_star: g_star * scale, damp, friction }
            }
        };
        let law = if damped { with_rest_damping(law, self.spec.rest_damping) } else { law };
        self.world.set_pair_law(self.material, self.material, law)?;
        self.world.set_auto_timestep(self.safety())?;
        Ok(())
    }

    /// Fraction of the critical step the current stage runs at [-].
    fn safety(&self) -> f64 {
        if self.stiffening { self.spec.rest_safety.unwrap_or(self.spec.safety) } else { self.spec.safety }
    }

    fn platen_height(&self) -> f64 {
        self.world.wall(self.platen).map_or(0.0, |w| w.reference_point().z)
    }

    fn platen_force(&self) -> f64 {
        self.world.wall(self.platen).map_or(0.0, |w| w.force.z)
    }

    /// Platen down to the target height: full speed in free space, slowed linearly over the
    /// last mean grain size and as its stress nears `max_stress`. The friction starts at the
    /// material's and is cut by a fifth (down to `compaction_friction`) after every
    /// `STALL_WINDOW` in which the loaded platen kept less than 5 % of its speed: only
    /// as low as the platen needs, so that gravity alone never packs the sample past the target.
    /// Kinetic energy of the grains at the inertia they move with (density scaling
    /// included: a heavier grain at the same speed carries more) [J].
    fn inertial_energy(&self) -> f64 {
        self.bodies
            .iter()
            .filter_map(|&id| self.world.rigid_body(id))
            .map(|b| {
                let e = b.kinetic_energy();
                b.inertia_scale * (e.translational + e.rotational)
            })
            .sum()
    }

    /// Grains at their density-scaled inertia and the stage damping (`scaled`), or at their
    /// true inertia and the material's local damping.
    fn set_inertia(&mut self, scaled: bool) {
        let damping = match self.spec.stage_damping {
            Some(d) if scaled => d,
            _ => self.spec.material.local_damping,
        };
        for (&id, &scale) in self.bodies.iter().zip(&self.scales) {
            if let Some(b) = self.world.rigid_body_mut(id) {
                b.inertia_scale = if scaled { scale } else { 1.0 };
            }
        }
        self.set_local_damping(damping);
    }

    /// Every grain's local damping coefficient [-].
    fn set_local_damping(&mut self, damping: f64) {
        for &id in &self.bodies {
            if let Some(b) = self.world.rigid_body_mut(id) {
                b.local_damping = damping;
            }
        }
    }

    fn press(&mut self) -> Result<(), GrainError> {
        self.set_inertia(true);
        let deposit = if self.deposited { None } else { self.spec.deposit_damping };
        if let Some(d) = deposit {
            self.set_local_damping(d);
        }
        let mut friction = self.law.friction();
        self.set_compaction_law(friction, self.spec.stiffness_scale, true)?;
        let area = std::f64::consts::PI * self.spec.radius * self.spec.radius;
        let (mut window_start, mut window_time) = (self.platen_height(), 0.0);
        // NOTE: the speed is cut to land the platen on the target; a tolerance ends it.
        loop {
            let gap = self.platen_height() - self.aim;
            if gap <= 1e-4 * self.mean_size {
                break;
            }
            let left = self.budget("pressing")?;
            let stress = self.platen_force() / area;
            let approach = (gap / self.mean_size).clamp(0.02, 1.0);
            let load = (1.0 - stress / self.spec.max_stress).clamp(0.0, 1.0);
            // Quasi-static: the platen waits while the grains move (kinetic energy above a
            // thousandth of the sample's potential energy m g H).
            let calm = (1.0 - self.inertial_energy() / self.calm_energy).clamp(0.0, 1.0);
            let load = load * calm;
            // Do not pass the target within the interval.
            let dt = self.world.dt();
            let v = (self.spec.platen_speed * approach * load).min(gap / (CONTROL_INTERVAL as f64 * dt));
            self.world.set_wall_velocity(self.platen, Vec3::new(0.0, 0.0, -v))?;
            let n = CONTROL_INTERVAL.min(left);
            self.world.cycle(n)?;
            self.used += n;
            self.steps.press += n;
            window_time += n as f64 * dt;
            if window_time >= STALL_WINDOW {
                let speed = (window_start - self.platen_height()) / window_time;
                if speed < 0.05 * self.spec.platen_speed && stress > 0.5 * self.spec.max_stress && calm > 0.5 {
                    if friction <= self.spec.compaction_friction {
                        return Err(GrainError::Invalid {
                            what: "sample",
                            message: format!(
                                "the platen stalled at {:.0} Pa with void ratio {:.4} (target {}) and friction {}: lower the compaction friction or raise the platen stress",
                                stress,
                                self.void_ratio(),
                                self.spec.void_ratio,
                                friction
                            ),
                        });
                    }
                    friction = (0.8 * friction).max(self.spec.compaction_friction);
                    self.set_compaction_law(friction, self.spec.stiffness_scale, true)?;
                }
                (window_start, window_time) = (self.platen_height(), 0.0);
            }
        }
        self.world.set_wall_velocity(self.platen, Vec3::zeros())?;
        if deposit.is_some() {
            self.set_inertia(true);
        }
        self.deposited = true;
        self.lowest_friction = friction;
        self.trace("pressed", 0, self.world.unbalanced_ratio());
        Ok(())
    }

    /// Friction restored, stiffness still scaled, platen held: rest to `settle_ratio`.
    fn hold(&mut self) -> Result<(), GrainError> {
        self.set_compaction_law(self.law.friction(), self.spec.stiffness_scale, true)?;
        self.steps.hold += self.solve(self.spec.settle_ratio, self.spec.stage_steps, false, "rest under the platen")?;
        Ok(())
    }

    fn release(&mut self) -> Result<(), GrainError> {
        // Lift the platen at its speed until it touches nothing, then clear of the sample,
        // then rest under gravity alone.
        let before = self.used;
        self.world.set_wall_velocity(self.platen, Vec3::new(0.0, 0.0, self.spec.platen_speed))?;
        while self.platen_force() != 0.0 || self.platen_height() < top_of(&self.world) {
            let n = CONTROL_INTERVAL.min(self.budget("lifting the platen")?);
            self.world.cycle(n)?;
            self.used += n;
        }
        let clear = top_of(&self.world) + self.mean_size;
        self.jump_platen(clear)?;
        self.steps.release += self.used - before;
        // To the final ratio already: at a scaled stiffness the steps are longer, and the
        // stiffness ramp then starts from a pack at rest.
        self.steps.release +=
            self.solve(self.spec.ratio, self.spec.stage_steps, false, "rest after lifting the platen")?;
        Ok(())
    }

    /// Shake the mould vertically (`SampleSpec::shake_cycles`; gravity modulated in the
    /// mould's frame, updated every `CONTROL_INTERVAL` steps), then rest to `ratio`.
    fn shake(&mut self) -> Result<(), GrainError> {
        let before = self.used;
        let (g, dt) = (self.spec.gravity, self.world.dt());
        let omega = 2.0 * std::f64::consts::PI * self.spec.shake_frequency;
        let total = (self.spec.shake_cycles as f64 / self.spec.shake_frequency / dt).ceil() as u64;
        let mut k = 0;
        while k < total {
            let t = (k as f64 + 0.5 * CONTROL_INTERVAL as f64) * dt;
            let gz = g * (1.0 + self.spec.shake_amplitude * (omega * t).sin());
            self.world.set_gravity(Vec3::new(0.0, 0.0, -gz));
            let n = CONTROL_INTERVAL.min(total - k).min(self.budget("shaking")?);
            self.world.cycle(n)?;
            (self.used, k) = (self.used + n, k + n);
        }
        self.world.set_gravity(Vec3::new(0.0, 0.0, -g));
        self.trace("shaken", 0, self.world.unbalanced_ratio());
        self.steps.shake =
            self.used - before + self.solve(self.spec.ratio, self.spec.stage_steps, false, "rest after shaking")?;
        Ok(())
    }

    /// Back to the material's stiffness, doubling it every `ramp_steps` steps (in eight
    /// factors) so the overlaps shrink without a jolt, and rest to `ratio` with the rest dashpot; then, unless it is
    /// kept, the dashpot is removed and the rest checked under the material's own law (a
    /// dashpot carries no force at rest, so this takes a few checks).
    fn stiffen(&mut self) -> Result<(), GrainError> {
        let before = self.used;
        self.stiffening = true;
        self.soft_void_ratio = self.void_ratio();
        let mut scale = self.spec.stiffness_scale;
        let factor = 2f64.powf(1.0 / RAMP_PIECES as f64);
        let piece = self.spec.ramp_steps / RAMP_PIECES;
        while scale < 1.0 {
            scale = (factor * scale).min(1.0);
            self.set_compaction_law(self.law.friction(), scale, true)?;
            let n = piece.min(self.budget("restoring the stiffness")?);
            if self.spec.calm {
                // Kinetic damping through the ramp too; it ends early only at rest.
                let (steps, ..) = self.solve_calm(self.spec.ratio, n)?;
                self.used += steps;
            } else {
                self.world.cycle(n)?;
                self.used += n;
            }
        }
        self.trace("stiffness restored", 0, self.world.unbalanced_ratio());
        self.set_compaction_law(self.law.friction(), 1.0, true)?;
        self.steps.rest = self.used - before + self.solve(self.spec.ratio, u64::MAX, true, "final rest")?;
        // The state handed back: true inertia, and the material's own law unless the
        // dashpot is kept.
        self.set_inertia(false);
        if self.spec.keep_rest_damping {
            self.set_compaction_law(self.law.friction(), 1.0, true)?;
        } else {
            self.world.set_pair_law(self.material, self.material, self.law)?;
            self.world.set_auto_timestep(self.safety())?;
        }
        self.steps.check = self.solve(self.spec.ratio, self.spec.stage_steps, true, "final rest check")?;
        Ok(())
    }

    /// Put the platen at height `z` [m] in one step (only while it touches nothing).
    fn jump_platen(&mut self, z: f64) -> Result<(), GrainError> {
        let dt = self.world.dt();
        let v = (z - self.platen_height()) / dt;
        self.world.set_wall_velocity(self.platen, Vec3::new(0.0, 0.0, v))?;
        self.world.cycle(1)?;
        self.used += 1;
        self.world.set_wall_velocity(self.platen, Vec3::zeros())?;
        Ok(())
    }

    fn finish(
        mut self,
        templates: &[PackingTemplate],
        mut grains: Vec<GrainPlacement>,
        loose_void_ratio: f64,
        pressed_void_ratio: f64,
        curve: &SieveTable,
    ) -> Result<Sample, GrainError> {
        let mut sphere_volume = 0.0;
        for ((g, &id), clump) in grains.iter_mut().zip(&self.bodies).zip(&self.clumps) {
            let Some(b) = self.world.rigid_body(id) else { continue };
            g.position = b.position;
            g.orientation = b.orientation * clump.principal.axes.inverse();
            sphere_volume += templates[g.template].sphere_volume * g.scale.powi(3);
        }
        let sizes: Vec<f64> = grains.iter().map(|g| g.size).collect();
        let volumes: Vec<f64> = self.clumps.iter().map(|c| c.properties.volume).collect();
        let passing = percent_passing(&sizes, &volumes, curve.sizes())?;
        let bed_height = top_of(&self.world);
        let surface = self.surface();
        let ratio = self.world.unbalanced_ratio();
        Ok(Sample {
            spheres: self.world.sphere_count(),
            column: self.mean_size,
            dt: self.world.dt(),
            grains,
            solid_volume: self.solid_volume,
            sphere_volume,
            bed_height,
            void_ratio: void_ratio(self.spec.radius, bed_height, self.solid_volume),
            sphere_void_ratio: void_ratio(self.spec.radius, bed_height, sphere_volume),
            surface_void_ratio: void_ratio(self.spec.radius, surface, self.solid_volume),
            loose_void_ratio,
            pressed_void_ratio,
            soft_void_ratio: self.soft_void_ratio,
            pressing_friction: self.lowest_friction,
            passing,
            ratio,
            steps: self.steps,
        })
    }
}

/// `law` with contact dashpots of damping ratio `beta` [-] (never below its own): linear,
/// `beta_n` and `beta_s` (a normal dashpot force that would pull is cut, PFC's no-tension
/// mode); Hertz, the damping factor of that ratio, 2 sqrt(5/6) beta (LIGGGHTS' definition),
/// which damps both directions.
pub fn with_rest_damping(law: PairLaw, beta: f64) -> PairLaw {
    match law {
        PairLaw::Linear { kn, ks, friction, beta_n, beta_s, no_tension_dashpot, rolling } => PairLaw::Linear {
            kn,
            ks,
            friction,
            rolling,
            beta_n: beta_n.max(beta),
            beta_s: beta_s.max(beta),
            no_tension_dashpot: no_tension_dashpot || beta > beta_n,
        },
        PairLaw::Hertz { e_star, g_star, damp, friction } => {
            PairLaw::Hertz { e_star, g_star, damp: damp.max(2.0 * (5.0f64 / 6.0).sqrt() * beta), friction }
        }
    }
}

/// Density-scaling factor of each clump [-]: its own critical step without contacts (as
/// `World::critical_timestep` counts it: one contact `kn` per member, shear `ks` on the lever
/// |offset| + r) raised to the largest clump's by scaling its inertia, at most by `largest`.
fn density_scales(clumps: &[ClumpTemplate], kn: f64, ks: f64, largest: f64) -> Vec<f64> {
    let own_step = |c: &ClumpTemplate| {
        let n = c.radii.len() as f64;
        let kr: f64 = c
            .offsets
            .iter()
            .zip(&c.radii)
            .map(|(d, r)| kn * d.norm_squared() + ks * (d.norm() + r) * (d.norm() + r))
            .sum();
        let m = c.properties.mass;
        (m / (n * kn)).sqrt().min((c.principal.moments.min() / kr).sqrt())
    };
    let steps: Vec<f64> = clumps.iter().map(own_step).collect();
    let reference = steps.iter().copied().fold(0.0, f64::max);
    steps.iter().map(|dt| (reference / dt).powi(2).clamp(1.0, largest)).collect()
}

/// Height of a rough sample's surface above its floor [m], as a profilometer reads it: the
/// mould's cross-section (radius `radius` [m], centred on x = y = 0) is cut into square columns
/// of side `cell` [m]; in each column the highest top of the spheres (centre, radius [m]) whose
/// centres fall in it counts; the height is the mean over the columns that hold a sphere. One
/// grain rolling up moves it by one column's share, not by its whole rise.
pub fn surface_height(
    spheres: impl Iterator<Item = (Vec3, f64)>,
    radius: f64,
    cell: f64,
    scratch: &mut Vec<f64>,
) -> f64 {
    let n = ((2.0 * radius / cell).ceil() as usize).max(1);
    scratch.clear();
    scratch.resize(n * n, f64::NEG_INFINITY);
    let index = |v: f64| (((v + radius) / cell).floor().max(0.0) as usize).min(n - 1);
    for (c, r) in spheres {
        let k = index(c.y) * n + index(c.x);
        scratch[k] = scratch[k].max(c.z + r);
    }
    let (sum, count) = scratch.iter().filter(|h| h.is_finite()).fold((0.0, 0usize), |(s, k), h| (s + h, k + 1));
    if count == 0 { 0.0 } else { sum / count as f64 }
}

/// Height of the highest sphere top in `world` [m].
fn top_of(world: &World) -> f64 {
    world.positions().iter().zip(world.radii()).map(|(c, r)| c.z + r).fold(0.0, f64::max)
}
