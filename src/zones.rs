//! The session's continuum part: named zone materials, declared layers, the zone model built
//! from them, standing face pressures, the membrane, the coupled walls, and how they move in
//! time with the DEM.
//!
//! Time rule without couplings: the DEM world owns the clock. After the world has taken its
//! steps, the zone model and the membrane are advanced to the world's time, each in equal
//! sub-steps no larger than its own stable step (one step when the DEM step already fits).
//! Standing pressures are applied afresh for every advance. A continuum-only script sets the
//! DEM step with `timestep fix zone.dt`. `solve` converges when the DEM ratio (if there are
//! spheres) and the continuum ratio [`Zones::ratio`] are both below the target.
//!
//! With couplings (`zone couple face`, `membrane couple`), every DEM step is one
//! [`coupled_step`] (paper eq. 7-8 and Appendix A, Itasca's wall-zone scheme):
//! 1. the vertex forces of the DEM's last force stage (time t) are added to the coupled
//!    gridpoints, as forces ON the continuum;
//! 2. the continuum advances from t to t + dt under them (held constant over its sub-steps
//!    when its stable step is smaller than the DEM's);
//! 3. the coupled walls' vertices are placed at the gridpoints' positions at t + dt, moving
//!    with their mean velocity over the step, (x(t + dt) - x(t)) / dt;
//! 4. the DEM steps from t to t + dt: its contacts see the surface at t + dt, the same time
//!    level as the spheres, and their forces become step 1 of the next exchange.
//!
//! Steps 2 and 3 run inside step 4 (`World::step_with`): the continuum advances at once with
//! the grains' move, which touches neither it nor the coupled walls, and the facets are
//! placed after the move, before the contact search. The numbers are those of 1-4 in turn;
//! on two cores the continuum's short passes then fill the grains' passes' idle time.
//!
//! With `zone couple every k` (k > 1) the exchange happens once per k DEM steps (a window):
//! step 1 applies the mean vertex force of the previous window's steps (every contact impulse
//! reaches the gridpoints, one window late), step 2 advances the continuum across the window,
//! and during it the wall vertices move straight along the continuum's own trajectory at its
//! velocity, landing on the gridpoints at the window's end. Between exchanges the zones are
//! ahead of the DEM by up to a window. k = 1 (the default) is the scheme above.
//!
//! Both parts integrate with central differences and forces at the start of their step, so
//! this exchange has no position lag: the continuum moves under the contact forces of the
//! configuration it starts from, and the grains meet the surface where it is. The one lag is
//! that a contact force acts on the continuum over the step after it was computed, as every
//! force does in an explicit scheme. The work of the coupling forces is counted on both sides
//! with the same trapezoidal rule, so it cancels across the interface.

use crate::session::Session;
use impact_continuum::{
    ContinuumError, ContinuumModel, CouplingSurface, LinearElastic, Membrane, MohrCoulomb, Rayleigh, Support, Vec3,
    ZoneDamping, ZoneMaterial,
};
use impact_dem::{MaterialId, SolveOutcome, WallId, World};
use impact_lang::RuntimeError;
use std::collections::BTreeMap;

/// The constitutive part of a zone material, as declared.
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, PartialEq)]
pub enum ZoneModelSpec {
    /// Linear elastic.
    Elastic,
    /// Mohr-Coulomb elastic-perfectly plastic.
    MohrCoulomb {
        /// Cohesion [Pa].
        cohesion: f64,
        /// Friction angle [deg].
        friction_deg: f64,
        /// Dilation angle [deg].
        dilation_deg: f64,
        /// Tensile strength [Pa] (`None`: the apex c / tan(phi)).
        tension: Option<f64>,
    },
}

/// A zone material as declared by `zone material` (built into a solver material per mesh).
#[derive(serde::Serialize, serde::Deserialize, Clone, Debug, PartialEq)]
pub struct ZoneMaterialSpec {
    /// Name.
    pub name: String,
    /// Mass density [kg/m^3].
    pub density: f64,
    /// Young's modulus [Pa].
    pub young: f64,
    /// Poisson's ratio [-].
    pub poisson: f64,
    /// Constitutive model.
    pub model: ZoneModelSpec,
    /// Damping.
    pub damping: ZoneDamping,
}

impl ZoneMaterialSpec {
    /// The solver material (checked ranges).
    pub fn build(&self) -> Result<ZoneMaterial, ContinuumError> {
        let model: Box<dyn impact_continuum::Constitutive> = match self.model {
            ZoneModelSpec::Elastic => Box::new(LinearElastic::new(self.young, self.poisson)?),
            ZoneModelSpec::MohrCoulomb { cohesion, friction_deg, dilation_deg, tension } => {
                Box::new(MohrCoulomb::new(self.young, self.poisson, cohesion, friction_deg, dilation_deg, tension)?)
            }
        };
        ZoneMaterial::new(&self.name, self.density, model, self.damping)
    }
}

/// Damping of a zone material from the script's keywords: `local` alpha, or a damping ratio
/// realised as local damping (no frequency) or stiffness-proportional Rayleigh damping at
/// `frequency` [Hz].
pub fn damping_from(local: Option<f64>, ratio: Option<f64>, frequency: Option<f64>) -> ZoneDamping {
    match (local, ratio, frequency) {
        (Some(a), _, _) => ZoneDamping { local: a, rayleigh: None },
        (None, Some(z), Some(f)) => ZoneDamping { local: 0.0, rayleigh: Some(Rayleigh::stiffness_proportional(z, f)) },
        (None, Some(z), None) => ZoneDamping::local_for_ratio(z),
        (None, None, _) => ZoneDamping::default(),
    }
}

/// A layer declared by `layer`, stacked bottom-up.
#[derive(serde::Serialize, serde::Deserialize, Clone, Debug, PartialEq)]
pub struct LayerDecl {
    /// Layer name.
    pub name: String,
    /// Thickness [m].
    pub thickness: f64,
    /// Zone material name.
    pub material: String,
    /// Elements through the thickness.
    pub elements: usize,
}

/// The built zone model and what the commands attached to it.
#[derive(serde::Serialize, serde::Deserialize)]
pub struct ZoneBody {
    /// The solver model.
    pub model: ContinuumModel,
    /// Zone indices per layer (a box is one layer, named by `zone box ... name`).
    pub layer_zones: BTreeMap<String, Vec<usize>>,
    /// Standing pressures per face set [Pa] (compressive positive), applied every advance.
    pub pressures: BTreeMap<String, f64>,
    /// Gravity the model was built with [m/s^2].
    pub gravity: [f64; 3],
    /// Per node, the supports the commands gave, mirrored for the ratio (the solver keeps its
    /// own): fixed components, and the unit normal a `normal` support holds (zero: none).
    pub constraints: Vec<([bool; 3], Vec3)>,
}

impl ZoneBody {
    /// The volume-mean vertical stress szz of the zones `zones` (a layer's), tension positive
    /// [Pa]; 0 for no zones.
    pub fn mean_szz(&self, zones: &[usize]) -> Result<f64, ContinuumError> {
        let (mut sv, mut v) = (0.0, 0.0);
        for &z in zones {
            let vol = self.model.zone_volume(z)?;
            sv += self.model.zone_stress(z)?.0[2] * vol;
            v += vol;
        }
        Ok(if v > 0.0 { sv / v } else { 0.0 })
    }

    /// A body around a freshly built model (no supports, no pressures).
    pub fn new(model: ContinuumModel, layer_zones: BTreeMap<String, Vec<usize>>, gravity: [f64; 3]) -> Self {
        let constraints = vec![([false; 3], Vec3::zeros()); model.node_count()];
        ZoneBody { model, layer_zones, pressures: BTreeMap::new(), gravity, constraints }
    }

    /// Applies a support to a face set and mirrors it in [`ZoneBody::constraints`].
    pub fn support(&mut self, set: &str, support: Support) -> Result<(), ContinuumError> {
        self.model.support(set, support)?;
        let nodes = self.model.face_set_nodes(set)?;
        if support == Support::Normal {
            let mut normal = vec![Vec3::zeros(); self.model.node_count()];
            let faces = self.model.faces();
            let x = self.model.positions();
            for &f in self.model.face_set(set)? {
                let n = faces[f].nodes;
                let av = (x[n[2] as usize] - x[n[0] as usize]).cross(&(x[n[3] as usize] - x[n[1] as usize]));
                for &i in &n {
                    normal[i as usize] += av.normalize();
                }
            }
            for &n in &nodes {
                self.constraints[n as usize].1 = normal[n as usize].normalize();
            }
            return Ok(());
        }
        for &n in &nodes {
            let c = &mut self.constraints[n as usize];
            match support {
                Support::Fixed => c.0 = [true; 3],
                Support::Roller(d) => c.0[d.min(2)] = true,
                Support::Free => *c = ([false; 3], Vec3::zeros()),
                Support::Normal => {}
            }
        }
        Ok(())
    }

    /// Largest unbalanced nodal force over the unconstrained directions [N].
    pub fn max_unbalanced(&self) -> f64 {
        let mut worst = 0.0f64;
        for (f, (fixed, normal)) in self.model.unbalanced_forces().iter().zip(&self.constraints) {
            let mut f = *f - normal * normal.dot(f);
            for d in 0..3 {
                if fixed[d] {
                    f[d] = 0.0;
                }
            }
            worst = worst.max(f.amax());
        }
        worst
    }
}

/// The membrane and its standing internal pressure.
#[derive(serde::Serialize, serde::Deserialize)]
pub struct MembraneBody {
    /// The solver membrane.
    pub membrane: Membrane,
    /// Internal pressure [Pa] (positive pushes outward).
    pub pressure: f64,
}

/// Everything continuum a session holds.
#[derive(serde::Serialize, serde::Deserialize, Default)]
pub struct Zones {
    /// Zone materials by name.
    pub materials: BTreeMap<String, ZoneMaterialSpec>,
    /// Layers bottom-up.
    pub layers: Vec<LayerDecl>,
    /// The zone model, once `zone cylinder` or `zone box` built it.
    pub body: Option<ZoneBody>,
    /// The membrane, once `membrane` built it.
    pub membrane: Option<MembraneBody>,
    /// Deformable DEM walls following continuum surfaces, in declaration order.
    pub couplings: Vec<Coupling>,
    /// DEM steps per continuum exchange (`zone couple every`; 0 or 1: every step).
    exchange_every: usize,
    /// The exchange window in progress.
    window: Window,
}

/// One exchange window: the continuum has advanced from `start` across the window under the
/// mean contact forces of the previous one; the DEM takes `left` more steps across it.
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, Default)]
struct Window {
    /// Time the window opened at [s].
    start: f64,
    /// DEM steps still to take in it.
    left: usize,
}

/// The continuum surface a coupled wall follows.
#[derive(serde::Serialize, serde::Deserialize, Clone, Debug, PartialEq)]
pub enum CoupledSurface {
    /// A face set of the zone model (its quads split into two triangles each).
    ZoneFaces(String),
    /// The membrane's triangles (grains touch its inner face).
    Membrane,
}

/// A deformable DEM wall glued to a continuum surface: wall vertex k is gridpoint `nodes[k]`.
#[derive(serde::Serialize, serde::Deserialize, Clone, Debug)]
pub struct Coupling {
    /// The deformable wall in the DEM world.
    pub wall: WallId,
    /// The surface it follows.
    pub surface: CoupledSurface,
    /// Gridpoint of each wall vertex (zone model or membrane node ids).
    pub nodes: Vec<u32>,
    /// Mass of each vertex's gridpoint [kg].
    masses: Vec<f64>,
    /// Forces acting on the continuum over the current window: the mean vertex force of the
    /// previous window's DEM steps [N] (so every contact impulse reaches the gridpoints).
    applied: Vec<Vec3>,
    /// Sum of the vertex forces at the end of each DEM step of the current window [N], and
    /// how many.
    force_sum: Vec<Vec3>,
    summed: usize,
    /// Vertex forces at the start of the current DEM step [N] (the work's trapezoid).
    step_force: Vec<Vec3>,
    /// Vertex positions at the start of the current DEM step [m].
    start: Vec<Vec3>,
    /// Gridpoint positions when the window opened [m] and their velocity across it [m/s].
    window_start: Vec<Vec3>,
    window_velocity: Vec<Vec3>,
    /// Vertex positions [m] handed to the wall for the current DEM step.
    positions: Vec<Vec3>,
    /// Work of the coupling forces on the continuum, accumulated [J] (trapezoidal, as the DEM
    /// counts the wall's work on the grains: the two cancel).
    pub work: f64,
}

impl Coupling {
    fn new(wall: WallId, surface: CoupledSurface, nodes: Vec<u32>, masses: Vec<f64>, positions: Vec<Vec3>) -> Self {
        let n = nodes.len();
        let z = vec![Vec3::zeros(); n];
        Coupling {
            wall,
            surface,
            nodes,
            masses,
            applied: z.clone(),
            force_sum: z.clone(),
            summed: 0,
            step_force: z.clone(),
            start: positions.clone(),
            window_start: positions.clone(),
            window_velocity: z,
            positions,
            work: 0.0,
        }
    }

    /// Sum of the magnitudes of the forces on the continuum this step [N].
    pub fn load(&self) -> f64 {
        self.applied.iter().map(|f| f.norm()).sum()
    }
}

impl Zones {
    /// Zones holding just `body` (no materials or layers declared: for tests and tools).
    pub fn with_body(body: ZoneBody) -> Zones {
        Zones { body: Some(body), ..Zones::default() }
    }

    /// Zones holding just `membrane`.
    pub fn with_membrane(membrane: MembraneBody) -> Zones {
        Zones { membrane: Some(membrane), ..Zones::default() }
    }

    /// Errors if the world's gravity differs from the one the zones were built with, or if
    /// the DEM has no time step to advance with.
    pub fn check_ready(&self, world: &impact_dem::World) -> Result<(), RuntimeError> {
        if self.body.is_none() && self.membrane.is_none() {
            return Ok(());
        }
        if !(world.dt() > 0.0 && world.dt().is_finite()) {
            return Err(RuntimeError::new("impact::zone::no_timestep", "the zones need a time step to advance with")
                .with_help("set one before cycling, e.g. `timestep fix zone.dt` (the continuum's stable step)"));
        }
        if let Some(b) = &self.body {
            let g = world.gravity();
            if [g.x, g.y, g.z] != b.gravity {
                return Err(RuntimeError::new(
                    "impact::zone::gravity_changed",
                    format!(
                        "gravity is now {:?} m/s^2 but the zones were built with {:?} m/s^2",
                        [g.x, g.y, g.z],
                        b.gravity
                    ),
                )
                .with_help("give `gravity` before `zone cylinder` / `zone box`"));
            }
        }
        Ok(())
    }

    /// Advances the zone model and the membrane to simulated time `time` [s] (see the module
    /// doc for the rule). Nothing happens for a part already at or past `time`.
    pub fn advance_to(&mut self, time: f64) -> Result<(), RuntimeError> {
        // NOTE: the zone model and the membrane share nothing between exchanges, so they
        // advance at once (each one's passes are parallel too): on two cores each fills the
        // other's serial stretches. Same results as one after the other; the zones' error first.
        let (zones, membrane) = rayon::join(
            || advance_zone_body(self.body.as_mut(), time),
            || advance_membrane(self.membrane.as_mut(), time),
        );
        zones.map_err(zone_error)?;
        membrane.map_err(zone_error)
    }

    /// The continuum's stable step [s]: the smaller of the zone model's and the membrane's
    /// (`None` when neither exists).
    pub fn stable_time_step(&self) -> Option<f64> {
        let a = self.body.as_ref().map(|b| b.model.stable_time_step());
        let b = self.membrane.as_ref().map(|m| m.membrane.stable_time_step());
        match (a, b) {
            (Some(x), Some(y)) => Some(x.min(y)),
            (x, y) => x.or(y),
        }
    }

    /// Continuum unbalanced-force ratio [-]: the largest unbalanced nodal force component over
    /// the mean applied load per node (weight under the model's gravity plus standing
    /// pressures times their set areas), FLAC's "maximum ratio" with the load as scale.
    /// Zero when nothing is loaded and nothing is unbalanced, infinite when unbalanced only.
    pub fn ratio(&self) -> f64 {
        let mut worst = 0.0f64;
        if let Some(b) = &self.body {
            let m = &b.model;
            let g = Vec3::from(b.gravity).norm();
            let weight: f64 = m.masses().iter().sum::<f64>() * g;
            let mut load = weight;
            for (set, &p) in &b.pressures {
                load += p.abs() * face_set_area(m, set);
            }
            load += self.coupling_load(false);
            worst = worst.max(scaled(b.max_unbalanced(), load / m.node_count().max(1) as f64));
        }
        if let Some(mb) = &self.membrane {
            let m = &mb.membrane;
            let area: f64 = m.masses().iter().sum::<f64>() / (m.material().density * m.material().thickness);
            let load = (mb.pressure.abs() * area + self.coupling_load(true)) / m.node_count().max(1) as f64;
            worst = worst.max(scaled(m.max_unbalanced_force(), load));
        }
        worst
    }

    /// Sum of the coupling force magnitudes on the membrane (`membrane`) or the zones [N].
    fn coupling_load(&self, membrane: bool) -> f64 {
        self.couplings.iter().filter(|c| (c.surface == CoupledSurface::Membrane) == membrane).map(Coupling::load).sum()
    }

    /// Glues a new deformable wall of DEM material `material` to face set `set` of the zone
    /// model (its quads split along their 0-2 diagonal), and returns the wall. The vertices
    /// carry their gridpoints' masses, so the DEM's critical step covers them too.
    pub fn couple_face_set(
        &mut self,
        world: &mut World,
        set: &str,
        material: MaterialId,
    ) -> Result<WallId, RuntimeError> {
        let surface = CoupledSurface::ZoneFaces(set.to_string());
        self.refuse_twice(&surface)?;
        let b = self.body()?;
        let mesh = b.model.face_set_surface(set).map_err(zone_error)?;
        let x: Vec<Vec3> = mesh.nodes.iter().map(|&n| b.model.positions()[n as usize]).collect();
        let wall =
            world.add_deformable_wall(x.clone(), mesh.triangles, material).map_err(crate::commands::engine_error)?;
        let masses: Vec<f64> = mesh.nodes.iter().map(|&n| b.model.masses()[n as usize]).collect();
        self.couplings.push(Coupling::new(wall, surface, mesh.nodes, masses, x));
        self.give_masses(world)?;
        Ok(wall)
    }

    /// Glues a new deformable wall of DEM material `material` to the membrane's triangles.
    pub fn couple_membrane(&mut self, world: &mut World, material: MaterialId) -> Result<WallId, RuntimeError> {
        self.refuse_twice(&CoupledSurface::Membrane)?;
        let m = &self.membrane()?.membrane;
        let x = m.positions().to_vec();
        let nodes = (0..x.len() as u32).collect();
        let wall = world
            .add_deformable_wall(x.clone(), m.triangles().to_vec(), material)
            .map_err(crate::commands::engine_error)?;
        self.couplings.push(Coupling::new(wall, CoupledSurface::Membrane, nodes, m.masses().to_vec(), x));
        self.give_masses(world)?;
        Ok(wall)
    }

    /// DEM steps per exchange with the continuum (1: every step).
    pub fn exchange_every(&self) -> usize {
        self.exchange_every.max(1)
    }

    /// Exchanges with the continuum once every `k` DEM steps from the next window on (module
    /// doc). A contact force is then held on a gridpoint for k DEM steps, so the walls' vertex
    /// masses given to the DEM become m / k^2: its critical step keeps k dt <= sqrt(m / kn).
    pub fn set_exchange_every(&mut self, world: &mut World, k: usize) -> Result<(), RuntimeError> {
        self.exchange_every = k.max(1);
        self.give_masses(world)
    }

    /// Hands every coupled wall its gridpoints' masses over k^2 (see [`Self::set_exchange_every`]).
    fn give_masses(&self, world: &mut World) -> Result<(), RuntimeError> {
        let k = self.exchange_every() as f64;
        for c in &self.couplings {
            let m: Vec<f64> = c.masses.iter().map(|m| m / (k * k)).collect();
            world.set_wall_vertex_masses(c.wall, &m).map_err(crate::commands::engine_error)?;
        }
        Ok(())
    }

    fn refuse_twice(&self, surface: &CoupledSurface) -> Result<(), RuntimeError> {
        if self.couplings.iter().any(|c| &c.surface == surface) {
            let what = match surface {
                CoupledSurface::ZoneFaces(set) => format!("face set `{set}` is already coupled"),
                CoupledSurface::Membrane => "the membrane is already coupled".to_string(),
            };
            return Err(RuntimeError::new("impact::zone::coupled_twice", what).with_help("couple each surface once"));
        }
        Ok(())
    }

    /// Step 1 of an exchange window of `k` DEM steps (module doc): the mean vertex force of
    /// the last window (at the first, the start state's) on the coupled gridpoints.
    fn apply_window_forces(&mut self, world: &World) -> Result<(), RuntimeError> {
        let Zones { body, membrane, couplings, .. } = self;
        for c in couplings.iter_mut() {
            if c.summed == 0 {
                let f = world.wall_vertex_forces(c.wall).map_err(crate::commands::engine_error)?;
                c.applied.copy_from_slice(f);
                c.step_force.copy_from_slice(f);
            } else {
                let inv = 1.0 / c.summed as f64;
                for (a, s) in c.applied.iter_mut().zip(c.force_sum.iter_mut()) {
                    *a = *s * inv;
                    *s = Vec3::zeros();
                }
                c.summed = 0;
            }
            for (&n, f) in c.nodes.iter().zip(&c.applied) {
                match &c.surface {
                    CoupledSurface::ZoneFaces(_) => {
                        let b = body.as_mut().ok_or_else(no_zones)?;
                        b.model.add_force(n as usize, *f).map_err(zone_error)?;
                    }
                    CoupledSurface::Membrane => {
                        let m = membrane
                            .as_mut()
                            .ok_or_else(|| RuntimeError::new("impact::zone::no_membrane", "there is no membrane"))?;
                        m.membrane.add_node_force(n as usize, *f).map_err(zone_error)?;
                    }
                }
            }
        }
        Ok(())
    }

    /// Step 2 of an exchange: the continuum advances across the window of DEM steps of `dt`
    /// [s] that starts at `start` [s]; each coupled wall then knows where its vertices go and
    /// how fast.
    fn advance_window(&mut self, start: f64, dt: f64) -> Result<(), RuntimeError> {
        let k = self.exchange_every();
        let w = k as f64 * dt;
        self.advance_to(start + w)?;
        let Zones { body, membrane, couplings, .. } = self;
        for c in couplings.iter_mut() {
            let x = surface_positions(c, body, membrane)?;
            for (k, &n) in c.nodes.iter().enumerate() {
                let p = x.get(n as usize).copied().unwrap_or(c.start[k]);
                c.window_start[k] = c.start[k];
                c.window_velocity[k] = (p - c.start[k]) / w;
            }
        }
        self.window = Window { start, left: k };
        Ok(())
    }

    /// Step 3 of [`coupled_step`]: the walls' vertices go where the continuum's trajectory is
    /// at the end of the coming DEM step `dt` [s] (straight across the window, as its central
    /// difference moves them; at the window's last step exactly onto the gridpoints).
    fn move_coupled_walls(&mut self, world: &mut World, next: f64) -> Result<(), RuntimeError> {
        let last = self.window.left <= 1;
        let s = next - self.window.start;
        let Zones { body, membrane, couplings, .. } = self;
        for c in couplings.iter_mut() {
            if last {
                let x = surface_positions(c, body, membrane)?;
                for (k, &n) in c.nodes.iter().enumerate() {
                    c.positions[k] = x.get(n as usize).copied().unwrap_or(c.start[k]);
                }
            } else {
                for k in 0..c.nodes.len() {
                    c.positions[k] = c.window_start[k] + c.window_velocity[k] * s;
                }
            }
            world.set_wall_vertices(c.wall, &c.positions, &c.window_velocity).map_err(crate::commands::engine_error)?;
        }
        Ok(())
    }

    /// After the DEM step: the work of the coupling forces over it, trapezoidal in the vertex
    /// forces at its start and end (the same rule and numbers as the DEM's
    /// `work_deformable_walls`, opposite sign), and the forces summed for the window's mean.
    fn close_step(&mut self, world: &World) -> Result<(), RuntimeError> {
        for c in self.couplings.iter_mut() {
            let f = world.wall_vertex_forces(c.wall).map_err(crate::commands::engine_error)?;
            for k in 0..c.nodes.len() {
                c.work += 0.5 * (c.step_force[k] + f[k]).dot(&(c.positions[k] - c.start[k]));
                c.force_sum[k] += f[k];
            }
            c.summed += 1;
            c.step_force.copy_from_slice(f);
            c.start.copy_from_slice(&c.positions);
        }
        self.window.left = self.window.left.saturating_sub(1);
        Ok(())
    }

    /// Work of the coupling forces on the continuum, accumulated over all couplings [J].
    pub fn coupling_work(&self) -> f64 {
        self.couplings.iter().map(|c| c.work).sum()
    }

    /// Energy dissipated by zone and membrane damping, accumulated: E_d of the paper's eq. 15
    /// [J].
    pub fn damping_energy(&self) -> f64 {
        let a = self.body.as_ref().map_or(0.0, |b| b.model.energy().damping());
        a + self.membrane.as_ref().map_or(0.0, |m| m.membrane.energy().damping())
    }

    /// The zones' and the membrane's energy ledgers added term by term [J].
    pub fn energy(&self) -> impact_continuum::ContinuumEnergy {
        let mut e = impact_continuum::ContinuumEnergy::default();
        let parts = self.body.iter().map(|b| b.model.energy()).chain(self.membrane.iter().map(|m| m.membrane.energy()));
        for p in parts {
            e.kinetic += p.kinetic;
            e.elastic += p.elastic;
            e.plastic += p.plastic;
            e.damping_viscous += p.damping_viscous;
            e.damping_local += p.damping_local;
            e.work_applied += p.work_applied;
            e.work_gravity += p.work_gravity;
            e.work_boundary += p.work_boundary;
            e.stress_work += p.stress_work;
            e.initial += p.initial;
        }
        e
    }

    /// The zone body, or an error saying how to build one.
    pub fn body(&self) -> Result<&ZoneBody, RuntimeError> {
        self.body.as_ref().ok_or_else(no_zones)
    }

    /// The membrane, or an error saying how to build one.
    pub fn membrane(&self) -> Result<&MembraneBody, RuntimeError> {
        self.membrane.as_ref().ok_or_else(|| {
            RuntimeError::new("impact::zone::no_membrane", "there is no membrane yet").with_help(
                "build one with `membrane radius ... height ... thickness ... young ... poisson ... density ...`",
            )
        })
    }
}

fn scaled(unbalanced: f64, load: f64) -> f64 {
    if load > 0.0 {
        unbalanced / load
    } else if unbalanced > 0.0 {
        f64::INFINITY
    } else {
        0.0
    }
}

/// Area of a face set on the reference geometry [m^2] (0 for an unknown set).
pub fn face_set_area(m: &ContinuumModel, set: &str) -> f64 {
    let Ok(ids) = m.face_set(set) else { return 0.0 };
    let faces = m.faces();
    let x = m.positions();
    ids.iter()
        .map(|&f| {
            let n = faces[f].nodes.map(|i| x[i as usize]);
            0.5 * (n[2] - n[0]).cross(&(n[3] - n[1])).norm()
        })
        .sum()
}

/// The error when a zone query or command needs a mesh that does not exist yet.
pub fn no_zones() -> RuntimeError {
    RuntimeError::new("impact::zone::no_zones", "there are no zones yet")
        .with_help("build them with `zone cylinder ...` (after `layer` commands) or `zone box ...`")
}

/// A continuum failure as a script runtime error with a stable code and a help line.
pub fn zone_error(e: ContinuumError) -> RuntimeError {
    let (code, help) = match &e {
        ContinuumError::InvalidMaterial { .. } => {
            ("impact::zone::material", "check the material's parameters and their ranges")
        }
        ContinuumError::InvalidMesh(_) => ("impact::zone::mesh", "check the mesh sizes and resolutions"),
        ContinuumError::InvertedZone { .. } => (
            "impact::zone::inverted",
            "a zone turned inside out: lower the load or the time step, or use `large_strain`",
        ),
        ContinuumError::UnstableStep { .. } => ("impact::zone::timestep", "the step must not exceed `zone.dt`"),
        ContinuumError::NonFinite { .. } => {
            ("impact::zone::non_finite", "the continuum went unstable: check moduli, densities and loads")
        }
        ContinuumError::UnknownFaceSet(_) => (
            "impact::zone::unknown_set",
            "face sets: bottom, top, side, side_LAYER, top_LAYER, interface_A_B (cylinder); xmin .. zmax (box)",
        ),
        ContinuumError::UnknownMaterial { .. }
        | ContinuumError::UnknownNode { .. }
        | ContinuumError::UnknownZone { .. }
        | ContinuumError::UnknownFacet { .. }
        | ContinuumError::PointOutsideFacet { .. } => {
            ("impact::zone::internal", "this is a bug in the zone glue; please report it")
        }
    };
    RuntimeError::new(code, e.to_string()).with_help(help)
}

/// Current positions of the gridpoints a coupling follows [m].
/// The zone model (if any) advanced to `time` [s] under its standing pressures.
fn advance_zone_body(body: Option<&mut ZoneBody>, time: f64) -> Result<(), ContinuumError> {
    let Some(b) = body else { return Ok(()) };
    let dt = time - b.model.time();
    if dt > 0.0 {
        for (set, &p) in &b.pressures {
            b.model.apply_pressure(set, p)?;
        }
        // One step when it fits (round-off in `time` must not force two half steps).
        b.model.advance_fitted(dt)?;
    }
    Ok(())
}

/// The membrane (if any) advanced to `time` [s] under its pressure.
fn advance_membrane(membrane: Option<&mut MembraneBody>, time: f64) -> Result<(), ContinuumError> {
    let Some(m) = membrane else { return Ok(()) };
    let dt = time - m.membrane.time();
    if dt > 0.0 {
        m.membrane.set_pressure(m.pressure);
        m.membrane.advance_fitted(dt)?;
    }
    Ok(())
}

fn surface_positions<'a>(
    c: &Coupling,
    body: &'a Option<ZoneBody>,
    membrane: &'a Option<MembraneBody>,
) -> Result<&'a [Vec3], RuntimeError> {
    Ok(match &c.surface {
        CoupledSurface::ZoneFaces(_) => body.as_ref().ok_or_else(no_zones)?.model.positions(),
        CoupledSurface::Membrane => membrane.as_ref().map(|m| m.membrane.positions()).unwrap_or(&[]),
    })
}

/// One coupled DEM step of the world and the continuum (order and time levels in the module
/// doc; with `exchange_every` k > 1 the continuum advances once per k of these).
///
/// Steps 2 and 3 run inside the DEM step ([`World::step_with`]): the continuum advances at
/// once with the grains' move (which neither reads nor writes the continuum or the coupled
/// walls), and the facets are placed before the contact search. The numbers are those of the
/// four steps one after the other.
pub fn coupled_step(world: &mut World, zones: &mut Zones) -> Result<(), RuntimeError> {
    world.prime_forces().map_err(crate::commands::engine_error)?; // start forces before step 1
    let (t, dt) = (world.time(), world.dt());
    let open = zones.window.left == 0;
    if open {
        zones.apply_window_forces(world)?; // 1. mean forces on the gridpoints
    }
    let mut partner = CoupledPartner { zones: &mut *zones, open, start: t, dt };
    // 2. continuum across (beside the grains' move); 3. facets at t + dt; 4. DEM t -> t + dt
    world.step_with(&mut partner).map_err(crate::commands::engine_error)??;
    zones.close_step(world) // work of the step across the interface, forces summed
}

/// Steps 2 and 3 of [`coupled_step`] as the DEM step's partner.
struct CoupledPartner<'a> {
    zones: &'a mut Zones,
    /// An exchange opens a window at this step (step 2 runs).
    open: bool,
    /// The step's start time [s].
    start: f64,
    /// The step [s].
    dt: f64,
}

impl impact_dem::StepPartner for CoupledPartner<'_> {
    type Error = RuntimeError;
    fn alongside(&mut self) -> Result<(), RuntimeError> {
        if self.open { self.zones.advance_window(self.start, self.dt) } else { Ok(()) }
    }
    fn between(&mut self, world: &mut World) -> Result<(), RuntimeError> {
        self.zones.move_coupled_walls(world, self.start + self.dt)
    }
}

/// Session-wide energy balance over the DEM and the continuum [J]: (supplied, accounted).
/// Supplied: both ledgers' start energies and their external work (gravity, walls, pressures,
/// boundaries); accounted: what each ledger holds and has dissipated (the DEM's from its own
/// balance, so every term it keeps counts; the continuum's kinetic, elastic, plastic and
/// damping E_d). The coupling work is in both external works with opposite signs (the DEM's
/// `work_deformable_walls`, the continuum's applied work one step later) and cancels.
pub fn session_energy(world: &World, zones: Option<&Zones>) -> (f64, f64) {
    let d = world.energy();
    let mut supplied = d.initial + d.external_work();
    let mut held = supplied - d.balance_residual();
    if let Some(z) = zones {
        let c = z.energy();
        supplied += c.initial + c.work();
        held += c.kinetic + c.elastic + c.plastic + c.damping();
    }
    (supplied, held)
}

fn coupled(s: &Session) -> bool {
    s.zones.as_ref().is_some_and(|z| !z.couplings.is_empty())
}

/// [`Session::advance`]'s continuum part: check, then either `n` coupled steps, or (nothing
/// coupled) `n` DEM steps after which the zones catch up to the world's time.
pub fn advance(s: &mut Session, n: u64) -> Result<(), RuntimeError> {
    if let Some(z) = &s.zones {
        z.check_ready(&s.world)?;
    }
    if coupled(s) {
        let zones = s.zones.as_mut().expect("coupled");
        for _ in 0..n {
            coupled_step(&mut s.world, zones)?;
        }
        return Ok(());
    }
    s.world.cycle(n).map_err(crate::commands::engine_error)?;
    if let Some(z) = &mut s.zones {
        z.advance_to(s.world.time())?;
    }
    Ok(())
}

/// [`Session::solve_ratio`] with zones: pieces of at most 10 DEM steps (coupled steps when
/// surfaces are coupled), the zones advanced after each; converged when the DEM ratio (only if
/// there are spheres) and [`Zones::ratio`] are both below `target`. The reported ratio is the
/// larger of the two that count.
pub fn solve_ratio(s: &mut Session, target: f64, max_steps: u64) -> Result<SolveOutcome, RuntimeError> {
    let Some(z) = &s.zones else {
        return s.world.solve_ratio(target, max_steps).map_err(crate::commands::engine_error);
    };
    z.check_ready(&s.world)?;
    let is_coupled = coupled(s);
    let mut out = SolveOutcome { steps: 0, ratio: f64::INFINITY, converged: false };
    while out.steps < max_steps {
        let piece = 10.min(max_steps - out.steps);
        let spheres = s.world.sphere_count() > 0;
        let dem = if is_coupled {
            let zones = s.zones.as_mut().expect("checked above");
            for _ in 0..piece {
                coupled_step(&mut s.world, zones)?;
            }
            let ratio = if spheres { s.world.unbalanced_ratio() } else { 0.0 };
            SolveOutcome { steps: piece, ratio, converged: ratio < target }
        } else if spheres {
            s.world.solve_ratio(target, piece).map_err(crate::commands::engine_error)?
        } else {
            s.world.cycle(piece).map_err(crate::commands::engine_error)?;
            SolveOutcome { steps: piece, ratio: 0.0, converged: true }
        };
        let zones = s.zones.as_mut().expect("checked above");
        zones.advance_to(s.world.time())?;
        let zr = zones.ratio();
        out.steps += dem.steps;
        out.ratio = dem.ratio.max(zr);
        if dem.converged && zr < target {
            out.converged = true;
            break;
        }
    }
    Ok(out)
}
