//! The hexahedral continuum model: gridpoints, zones (B-bar hexahedra with per-Gauss-point
//! stress and plastic state), boundary faces and face sets, supports, quiet boundaries, the
//! explicit step (small or large strain), the stable time step and the energy ledger.

use crate::Vec3;
use crate::coupling::{self, CouplingSurface, FacetId, FacetWeights};
use crate::energy::ContinuumEnergy;
use crate::error::{ContinuumError, ContinuumResult};
use crate::grid::GridpointSet;
use crate::hex::{self, HexGeometry};
use crate::material::{PlasticState, ZoneMaterial};
use crate::mesh::{HEX_FACES, HexMesh};
use crate::stepping;
use crate::tensor::Sym3;
use crate::zone::{HourglassBasis, ZoneEnergy, ZoneState, ZoneStep, zone_update};
use nalgebra::Matrix3;
use rayon::prelude::*;
use std::collections::BTreeMap;

/// Global settings of a model.
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct ModelSettings {
    /// Gravitational acceleration [m/s^2].
    pub gravity: Vec3,
    /// Large-strain (updated Lagrangian) mode: geometry recomputed every step from the current
    /// positions, stresses rotated with the Jaumann rate. Small strain keeps the initial geometry.
    pub large_strain: bool,
    /// Safety factor on the stable time step [-] (0 < s <= 1).
    pub safety: f64,
    /// Zone integration rule.
    pub integration: Integration,
}

impl Default for ModelSettings {
    fn default() -> Self {
        ModelSettings { gravity: Vec3::zeros(), large_strain: false, safety: 0.8, integration: Integration::BBar }
    }
}

/// How zones are integrated. Neither locks volumetrically.
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, PartialEq)]
pub enum Integration {
    /// 2x2x2 Gauss points with mean dilatation (B-bar): no hourglass modes; 8 stress points.
    BBar,
    /// One point (uniform gradient) with Flanagan-Belytschko stiffness hourglass control:
    /// about 4x cheaper; one stress point per zone. `hourglass` is the stiffness coefficient
    /// kappa [-] (0.05-0.15): k = kappa 2G V sum_a(b_a . b_a) / 8 per mode and axis.
    Reduced {
        /// Hourglass stiffness coefficient [-].
        hourglass: f64,
    },
}

/// Support conditions for a face set.
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, PartialEq)]
pub enum Support {
    /// All three velocity components fixed at zero.
    Fixed,
    /// Roller: the one axis-aligned component (0 = x, 1 = y, 2 = z) fixed at zero.
    Roller(usize),
    /// Skew roller: the velocity along the set's outward normal (averaged over the faces at
    /// each node, reference geometry) held at zero, e.g. a rigid ring around a cylinder.
    Normal,
    /// Free surface: releases all fixities of the set's nodes.
    Free,
}

/// A boundary face of a zone: 4 node ids counter-clockwise around the outward normal.
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct BoundaryFace {
    /// Node ids.
    pub nodes: [u32; 4],
    /// Zone that owns the face.
    pub zone: u32,
    /// Local face index into [`HEX_FACES`].
    pub local: u8,
}

/// A face set as a triangulated surface (see [`ContinuumModel::face_set_surface`]).
#[derive(serde::Serialize, serde::Deserialize, Clone, Debug, PartialEq)]
pub struct SurfaceMesh {
    /// Global node ids of the surface's vertices, sorted.
    pub nodes: Vec<u32>,
    /// Triangles as indices into `nodes`, counter-clockwise around the outward normal.
    pub triangles: Vec<[u32; 3]>,
    /// The quad facet each triangle belongs to.
    pub facets: Vec<FacetId>,
}

/// A face on a quiet (Lysmer-Kuhlemeyer viscous) boundary.
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug)]
struct QuietFace {
    face: u32,
    /// rho Cp [kg/(m^2 s)].
    rho_cp: f64,
    /// rho Cs [kg/(m^2 s)].
    rho_cs: f64,
}

/// The hexahedral continuum model.
#[derive(serde::Serialize, serde::Deserialize, Debug)]
pub struct ContinuumModel {
    grid: GridpointSet,
    zone_nodes: Vec<[u32; 8]>,
    zone_material: Vec<u32>,
    geometry: Vec<HexGeometry>,
    state: Vec<ZoneState>,
    zone_force: Vec<[Vec3; 8]>,
    zone_energy: Vec<ZoneEnergy>,
    zone_jacobian: Vec<f64>,
    /// Hourglass vectors per zone on the reference geometry (reduced integration; small strain
    /// reuses them every step, large strain rebuilds them per step). Empty for B-bar.
    hourglass_ref: Vec<HourglassBasis>,
    /// Node -> (zone, corner) incidence, CSR, in increasing zone order.
    incidence_offsets: Vec<u32>,
    incidence: Vec<(u32, u8)>,
    materials: Vec<ZoneMaterial>,
    faces: Vec<BoundaryFace>,
    face_sets: BTreeMap<String, Vec<FacetId>>,
    quiet: Vec<QuietFace>,
    settings: ModelSettings,
    energy: ContinuumEnergy,
    time: f64,
    steps: u64,
    last_dt: f64,
    /// Stable step on the reference geometry (small strain) [s].
    small_strain_dt: f64,
    /// Material whose damping a node's dissipation is booked to: the most damped of its zones.
    damping_owner: Vec<u32>,
    /// Stiffness-proportional (zone) damping dissipation per material, accumulated [J].
    zone_damped: Vec<f64>,
}

impl ContinuumModel {
    /// Builds a model from a mesh and its materials (zone material indices into `materials`).
    /// Masses are lumped (row sums); all nodes start free and at rest.
    pub fn new(mesh: HexMesh, materials: Vec<ZoneMaterial>, settings: ModelSettings) -> ContinuumResult<Self> {
        if !(settings.safety > 0.0 && settings.safety <= 1.0) {
            return Err(ContinuumError::InvalidMesh(format!(
                "safety factor must be in (0, 1], got {}",
                settings.safety
            )));
        }
        let nn = mesh.nodes.len();
        if mesh.zones.len() != mesh.zone_material.len() {
            return Err(ContinuumError::InvalidMesh("zone and zone_material lengths differ".into()));
        }
        for (z, (nodes, &m)) in mesh.zones.iter().zip(&mesh.zone_material).enumerate() {
            if m >= materials.len() {
                return Err(ContinuumError::UnknownMaterial { zone: z, material: m, count: materials.len() });
            }
            if let Some(&bad) = nodes.iter().find(|&&n| n as usize >= nn) {
                return Err(ContinuumError::UnknownNode { node: bad as usize, count: nn });
            }
        }
        let mut grid = GridpointSet::new(mesh.nodes.clone());
        let nz = mesh.zones.len();
        // NOTE: owner = the incident zone material with the largest damping (local alpha plus
        // mass-proportional alpha), the first in zone order on ties.
        let mut damping_owner = vec![u32::MAX; nn];
        let mut owner_level = vec![f64::NEG_INFINITY; nn];
        let mut geometry = vec![HexGeometry::default(); nz];
        for (z, nodes) in mesh.zones.iter().enumerate() {
            let x = nodes.map(|n| mesh.nodes[n as usize]);
            hex::geometry(&x, &mut geometry[z]);
            if !(geometry[z].min_jacobian > 0.0) {
                return Err(ContinuumError::InvertedZone { zone: z, jacobian: geometry[z].min_jacobian, step: 0 });
            }
            let mat = &materials[mesh.zone_material[z]];
            let lv = hex::lumped_volumes(&geometry[z]);
            let (alpha_m, local) = (mat.damping.rayleigh.map_or(0.0, |r| r.alpha), mat.damping.local);
            for (a, &n) in nodes.iter().enumerate() {
                let m = mat.density * lv[a];
                grid.mass[n as usize] += m;
                grid.mass_damping[n as usize] += alpha_m * m;
                let la = &mut grid.local_alpha[n as usize];
                *la = la.max(local);
                let level = local + alpha_m;
                if level > owner_level[n as usize] {
                    owner_level[n as usize] = level;
                    damping_owner[n as usize] = mesh.zone_material[z] as u32;
                }
            }
        }
        // CSR incidence in zone order: the gather sums in this fixed order.
        let mut count = vec![0u32; nn + 1];
        for nodes in &mesh.zones {
            for &n in nodes {
                count[n as usize + 1] += 1;
            }
        }
        for i in 0..nn {
            count[i + 1] += count[i];
        }
        let mut fill = count.clone();
        let mut incidence = vec![(0u32, 0u8); count[nn] as usize];
        for (z, nodes) in mesh.zones.iter().enumerate() {
            for (a, &n) in nodes.iter().enumerate() {
                let slot = &mut fill[n as usize];
                incidence[*slot as usize] = (z as u32, a as u8);
                *slot += 1;
            }
        }
        // Boundary faces: the union of all face sets, sorted by (zone, local face).
        let mut keys: Vec<(u32, u8)> = mesh.face_sets.values().flatten().copied().collect();
        keys.sort_unstable();
        keys.dedup();
        let faces: Vec<BoundaryFace> = keys
            .iter()
            .map(|&(z, l)| BoundaryFace {
                nodes: HEX_FACES[l as usize].map(|a| mesh.zones[z as usize][a]),
                zone: z,
                local: l,
            })
            .collect();
        let mut face_sets = BTreeMap::new();
        for (name, list) in &mesh.face_sets {
            let mut ids: Vec<FacetId> = list.iter().filter_map(|k| keys.binary_search(k).ok()).collect();
            ids.sort_unstable();
            face_sets.insert(name.clone(), ids);
        }
        let mut model = ContinuumModel {
            grid,
            zone_nodes: mesh.zones,
            zone_material: mesh.zone_material.iter().map(|&m| m as u32).collect(),
            geometry,
            state: vec![ZoneState::default(); nz],
            zone_force: vec![[Vec3::zeros(); 8]; nz],
            zone_energy: vec![ZoneEnergy::default(); nz],
            zone_jacobian: vec![0.0; nz],
            hourglass_ref: Vec::new(),
            incidence_offsets: count,
            incidence,
            materials,
            faces,
            face_sets,
            quiet: Vec::new(),
            settings,
            energy: ContinuumEnergy::default(),
            time: 0.0,
            steps: 0,
            last_dt: 0.0,
            small_strain_dt: 0.0,
            damping_owner,
            zone_damped: Vec::new(),
        };
        model.zone_damped = vec![0.0; model.materials.len()];
        if matches!(settings.integration, Integration::Reduced { .. }) {
            model.hourglass_ref = (0..nz)
                .map(|z| {
                    // The same gradients the small-strain zones use (their geometry at build).
                    let x = model.zone_nodes[z].map(|n| model.grid.reference[n as usize]);
                    HourglassBasis::new(&x, &model.geometry[z].bbar)
                })
                .collect();
        }
        model.small_strain_dt = model.compute_stable_step(&model.grid.reference);
        Ok(model)
    }

    // ----- queries -----

    /// Number of gridpoints.
    pub fn node_count(&self) -> usize {
        self.grid.len()
    }
    /// Number of zones.
    pub fn zone_count(&self) -> usize {
        self.zone_nodes.len()
    }
    /// Node positions x(n) [m].
    pub fn positions(&self) -> &[Vec3] {
        &self.grid.position
    }
    /// Node velocities, v(n+1/2) after a step [m/s].
    pub fn velocities(&self) -> &[Vec3] {
        &self.grid.velocity
    }
    /// Lumped nodal masses [kg].
    pub fn masses(&self) -> &[f64] {
        &self.grid.mass
    }
    /// Displacement of a node from its initial position [m].
    pub fn displacement(&self, node: usize) -> ContinuumResult<Vec3> {
        self.check_node(node)?;
        Ok(self.grid.position[node] - self.grid.reference[node])
    }
    /// Unbalanced (pre-damping) nodal forces of the last step [N].
    pub fn unbalanced_forces(&self) -> &[Vec3] {
        &self.grid.unbalanced
    }
    /// Largest unbalanced force component over free degrees of freedom [N].
    pub fn max_unbalanced_force(&self) -> f64 {
        let mut m = 0.0f64;
        for (f, fx) in self.grid.unbalanced.iter().zip(&self.grid.fixed) {
            for d in 0..3 {
                if !fx[d] {
                    m = m.max(f[d].abs());
                }
            }
        }
        m
    }
    /// Node ids of a zone.
    pub fn zone_nodes(&self, zone: usize) -> ContinuumResult<[u32; 8]> {
        self.check_zone(zone)?;
        Ok(self.zone_nodes[zone])
    }
    /// Material index of a zone.
    pub fn zone_material(&self, zone: usize) -> ContinuumResult<usize> {
        self.check_zone(zone)?;
        Ok(self.zone_material[zone] as usize)
    }
    /// Materials.
    pub fn materials(&self) -> &[ZoneMaterial] {
        &self.materials
    }
    /// Volume-averaged zone stress [Pa] (tension positive).
    pub fn zone_stress(&self, zone: usize) -> ContinuumResult<Sym3> {
        self.check_zone(zone)?;
        let g = &self.geometry[zone];
        let s = &self.state[zone].stress;
        let mut acc = Sym3::ZERO;
        for k in 0..8 {
            acc = acc.add_scaled(&s[k], g.wj[k]);
        }
        Ok(acc.scale(1.0 / g.volume))
    }
    /// Gauss-point stresses of a zone [Pa].
    pub fn gauss_stresses(&self, zone: usize) -> ContinuumResult<&[Sym3; 8]> {
        self.check_zone(zone)?;
        Ok(&self.state[zone].stress)
    }
    /// Gauss-point plastic states of a zone.
    pub fn plastic_states(&self, zone: usize) -> ContinuumResult<&[PlasticState; 8]> {
        self.check_zone(zone)?;
        Ok(&self.state[zone].plastic)
    }
    /// Zone centroid at the current positions [m].
    pub fn zone_centroid(&self, zone: usize) -> ContinuumResult<Vec3> {
        self.check_zone(zone)?;
        Ok(self.zone_nodes[zone].iter().fold(Vec3::zeros(), |a, &n| a + self.grid.position[n as usize]) / 8.0)
    }
    /// Zone volume (current geometry in large strain, initial otherwise) [m^3].
    pub fn zone_volume(&self, zone: usize) -> ContinuumResult<f64> {
        self.check_zone(zone)?;
        Ok(self.geometry[zone].volume)
    }
    /// Energy ledger.
    pub fn energy(&self) -> &ContinuumEnergy {
        &self.energy
    }
    /// Simulated time [s].
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Settings.
    pub fn settings(&self) -> &ModelSettings {
        &self.settings
    }
    /// Boundary faces (facets of the coupling API).
    pub fn faces(&self) -> &[BoundaryFace] {
        &self.faces
    }
    /// Names of the face sets.
    pub fn face_set_names(&self) -> impl Iterator<Item = &str> {
        self.face_sets.keys().map(|s| s.as_str())
    }
    /// Facet ids of a named face set.
    pub fn face_set(&self, name: &str) -> ContinuumResult<&[FacetId]> {
        self.face_sets.get(name).map(|v| v.as_slice()).ok_or_else(|| ContinuumError::UnknownFaceSet(name.into()))
    }
    /// Sorted unique node ids of a face set.
    pub fn face_set_nodes(&self, name: &str) -> ContinuumResult<Vec<u32>> {
        let mut v: Vec<u32> = self.face_set(name)?.iter().flat_map(|&f| self.faces[f].nodes).collect();
        v.sort_unstable();
        v.dedup();
        Ok(v)
    }
    /// The two triangles a quad facet splits into (diagonal 0-2), same orientation.
    pub fn facet_triangles(&self, facet: FacetId) -> ContinuumResult<[[u32; 3]; 2]> {
        let f = self.face(facet)?;
        let n = f.nodes;
        Ok([[n[0], n[1], n[2]], [n[0], n[2], n[3]]])
    }
    /// All triangles of a face set's quads (2 per facet, in facet order) with their facet id.
    pub fn face_set_triangles(&self, name: &str) -> ContinuumResult<Vec<([u32; 3], FacetId)>> {
        let mut out = Vec::new();
        for &f in self.face_set(name)? {
            for t in self.facet_triangles(f)? {
                out.push((t, f));
            }
        }
        Ok(out)
    }
    /// A face set as a triangle surface for a DEM mesh wall: the set's node ids (sorted),
    /// triangles as local indices into them (outward, diagonal 0-2 of each quad), and the
    /// facet each triangle came from. Vertex k of the surface is node `nodes[k]`.
    pub fn face_set_surface(&self, name: &str) -> ContinuumResult<SurfaceMesh> {
        let nodes = self.face_set_nodes(name)?;
        let local = |n: u32| nodes.binary_search(&n).map(|k| k as u32).unwrap_or(0);
        let mut triangles = Vec::new();
        let mut facets = Vec::new();
        for &f in self.face_set(name)? {
            for t in self.facet_triangles(f)? {
                triangles.push(t.map(local));
                facets.push(f);
            }
        }
        Ok(SurfaceMesh { nodes, triangles, facets })
    }

    /// Linear weights of `point` on triangle `tri` (node ids), point projected on its plane.
    pub fn triangle_weights(&self, tri: [u32; 3], point: &Vec3) -> ContinuumResult<FacetWeights> {
        for &n in &tri {
            self.check_node(n as usize)?;
        }
        let x = tri.map(|n| self.grid.position[n as usize]);
        coupling::triangle_facet_weights(usize::MAX, tri, &x, point)
    }
    /// Shares a point force [N] on triangle `tri` out to its 3 nodes (sum and moment kept).
    pub fn apply_triangle_point_force(
        &mut self,
        tri: [u32; 3],
        point: &Vec3,
        force: &Vec3,
    ) -> ContinuumResult<FacetWeights> {
        let w = self.triangle_weights(tri, point)?;
        self.apply_weighted_force(&w, force)?;
        Ok(w)
    }

    fn face(&self, facet: FacetId) -> ContinuumResult<&BoundaryFace> {
        self.faces.get(facet).ok_or(ContinuumError::UnknownFacet { facet, count: self.faces.len() })
    }
    fn check_zone(&self, zone: usize) -> ContinuumResult<()> {
        if zone < self.zone_count() {
            Ok(())
        } else {
            Err(ContinuumError::UnknownZone { zone, count: self.zone_count() })
        }
    }
    fn check_node(&self, node: usize) -> ContinuumResult<()> {
        if node < self.grid.len() { Ok(()) } else { Err(ContinuumError::UnknownNode { node, count: self.grid.len() }) }
    }

    /// Sets the stress [Pa] of every Gauss point of a zone (initial/geostatic state). Its
    /// elastic energy counts from the next step's reference on (see [`Self::reset_energy`]).
    pub fn set_zone_stress(&mut self, zone: usize, stress: Sym3) -> ContinuumResult<()> {
        let count = self.zone_count();
        let st = self.state.get_mut(zone).ok_or(ContinuumError::UnknownZone { zone, count })?;
        st.stress = [stress; 8];
        Ok(())
    }

    /// Restarts the energy ledger: accumulated terms to zero, the reference set to the current
    /// kinetic + elastic energy (e.g. at the start of each drop).
    pub fn reset_energy(&mut self) {
        let (k, e) = (self.energy.kinetic, self.energy.elastic);
        self.energy = ContinuumEnergy { kinetic: k, elastic: e, initial: k + e, ..ContinuumEnergy::default() };
        self.zone_damped.iter_mut().for_each(|d| *d = 0.0);
        self.grid.damped.iter_mut().for_each(|d| *d = 0.0);
    }

    /// Damping dissipation per zone material (index into [`Self::materials`]), accumulated [J]:
    /// each zone's stiffness-proportional part, and each gridpoint's local and mass-proportional
    /// part booked to the most damped material around it (so a damped mat on an undamped
    /// capping keeps its interface nodes). Sums to `energy().damping()` up to round-off.
    pub fn damping_by_material(&self) -> Vec<f64> {
        let mut d = self.zone_damped.clone();
        for (n, &e) in self.grid.damped.iter().enumerate() {
            if let Some(x) = d.get_mut(self.damping_owner[n] as usize) {
                *x += e;
            }
        }
        d
    }

    // ----- boundary conditions and loads -----

    /// Sets the fixity of one node's degrees of freedom (true = fixed at its current velocity).
    pub fn fix_node(&mut self, node: usize, dofs: [bool; 3]) -> ContinuumResult<()> {
        self.check_node(node)?;
        self.grid.fixed[node] = dofs;
        Ok(())
    }
    /// Applies a support condition to every node of a face set (fixing also zeroes velocity).
    pub fn support(&mut self, set: &str, support: Support) -> ContinuumResult<()> {
        if support == Support::Normal {
            let mut normal = vec![Vec3::zeros(); self.node_count()];
            for &f in self.face_set(set)? {
                let nodes = self.faces[f].nodes;
                let x = nodes.map(|i| self.grid.reference[i as usize]);
                let av = (x[2] - x[0]).cross(&(x[3] - x[1]));
                for &i in &nodes {
                    normal[i as usize] += av.normalize();
                }
            }
            for n in self.face_set_nodes(set)? {
                let n = n as usize;
                let u = normal[n].normalize();
                self.grid.normal_fix[n] = u;
                let v = self.grid.velocity[n];
                self.grid.velocity[n] = v - u * v.dot(&u);
            }
            return Ok(());
        }
        for n in self.face_set_nodes(set)? {
            let n = n as usize;
            match support {
                Support::Fixed => {
                    self.grid.fixed[n] = [true; 3];
                    self.grid.velocity[n] = Vec3::zeros();
                }
                Support::Roller(d) if d < 3 => {
                    self.grid.fixed[n][d] = true;
                    self.grid.velocity[n][d] = 0.0;
                }
                Support::Roller(d) => {
                    return Err(ContinuumError::InvalidMesh(format!("roller axis must be 0, 1 or 2, got {d}")));
                }
                Support::Free => {
                    self.grid.fixed[n] = [false; 3];
                    self.grid.normal_fix[n] = Vec3::zeros();
                }
                Support::Normal => {}
            }
        }
        Ok(())
    }
    /// Sets a node's velocity [m/s]; with `fix` the given components are held (prescribed).
    pub fn set_velocity(&mut self, node: usize, velocity: Vec3, fix: [bool; 3]) -> ContinuumResult<()> {
        self.check_node(node)?;
        self.grid.velocity[node] = velocity;
        for d in 0..3 {
            if fix[d] {
                self.grid.fixed[node][d] = true;
            }
        }
        Ok(())
    }
    /// Makes a face set a quiet (Lysmer-Kuhlemeyer) absorbing boundary: tractions
    /// `-rho Cp v_n n - rho Cs v_t`, with the properties of each face's zone.
    pub fn set_quiet(&mut self, set: &str) -> ContinuumResult<()> {
        let ids: Vec<FacetId> = self.face_set(set)?.to_vec();
        for f in ids {
            if self.quiet.iter().any(|q| q.face as usize == f) {
                continue;
            }
            let mat = &self.materials[self.zone_material[self.faces[f].zone as usize] as usize];
            self.quiet.push(QuietFace {
                face: f as u32,
                rho_cp: mat.density * mat.p_wave_speed(),
                rho_cs: mat.density * mat.s_wave_speed(),
            });
        }
        self.quiet.sort_by_key(|q| q.face);
        self.assemble_dashpots();
        Ok(())
    }

    /// Nodal dashpot matrices of the quiet faces on the reference geometry, with consistent
    /// nodal areas (integral of N_a dA). NOTE: large-strain mode keeps these reference normals.
    fn assemble_dashpots(&mut self) {
        for (c, h) in self.grid.dashpot.iter_mut().zip(self.grid.has_dashpot.iter_mut()) {
            *c = Matrix3::zeros();
            *h = false;
        }
        for q in &self.quiet {
            let nodes = self.faces[q.face as usize].nodes;
            let x = nodes.map(|i| self.grid.reference[i as usize]);
            let av = 0.5 * (x[2] - x[0]).cross(&(x[3] - x[1]));
            let n = av / av.norm();
            let nn = n * n.transpose();
            let c = nn * q.rho_cp + (Matrix3::identity() - nn) * q.rho_cs;
            let areas = hex::quad_nodal_areas(&x);
            for (k, &i) in nodes.iter().enumerate() {
                self.grid.dashpot[i as usize] += c * areas[k].norm();
                self.grid.has_dashpot[i as usize] = true;
            }
        }
    }

    /// Adds a uniform pressure [Pa] (positive: compressive, pushing into the body) on a face
    /// set for the next step (consistent nodal areas, integral of N_a dA), on the current geometry in
    /// large strain and on the reference geometry in small strain (consistent with the zones).
    pub fn apply_pressure(&mut self, set: &str, pressure: f64) -> ContinuumResult<()> {
        let ids = self.face_sets.get(set).ok_or_else(|| ContinuumError::UnknownFaceSet(set.into()))?;
        let pos = if self.settings.large_strain { &self.grid.position } else { &self.grid.reference };
        for &f in ids {
            let n = self.faces[f].nodes;
            let x = n.map(|i| pos[i as usize]);
            let areas = hex::quad_nodal_areas(&x);
            for (k, &i) in n.iter().enumerate() {
                self.grid.applied[i as usize] -= areas[k] * pressure;
            }
        }
        Ok(())
    }
    /// Adds a force [N] on a node for the next step.
    pub fn add_force(&mut self, node: usize, force: Vec3) -> ContinuumResult<()> {
        self.check_node(node)?;
        self.grid.applied[node] += force;
        Ok(())
    }

    // ----- time stepping -----

    /// Stable time step [s]: `safety * min over zones of dt_z`, with `dt_z = L / Cp`,
    /// L = V / A_max (zone volume over its largest face), reduced for stiffness-proportional
    /// Rayleigh damping to `(2/w)(sqrt(1 + l^2) - l)`, w = 2 Cp / L, l = beta w / 2, and
    /// divided by sqrt(1 + alpha) for local damping alpha. The default safety 0.8 covers the
    /// 2x2x2 hexahedron's highest mode, up to 1.11 x 2 Cp / L for cubes (tests/timestep.rs).
    pub fn stable_time_step(&self) -> f64 {
        if self.settings.large_strain { self.compute_stable_step(&self.grid.position) } else { self.small_strain_dt }
    }

    /// The stable step on node positions `pos` (reference positions in small strain).
    fn compute_stable_step(&self, pos: &[Vec3]) -> f64 {
        let mut dt = f64::INFINITY;
        for z in 0..self.zone_count() {
            let x = self.zone_nodes[z].map(|n| pos[n as usize]);
            let amax =
                HEX_FACES.iter().map(|f| hex::quad_area(&x[f[0]], &x[f[1]], &x[f[2]], &x[f[3]])).fold(0.0, f64::max);
            let mat = &self.materials[self.zone_material[z] as usize];
            let l = self.geometry[z].volume / amax;
            let cp = mat.p_wave_speed();
            let mut dz = l / cp;
            if let Some(r) = mat.damping.rayleigh {
                let w = 2.0 / dz;
                let lam = 0.5 * r.beta * w;
                dz = (2.0 / w) * ((1.0 + lam * lam).sqrt() - lam);
            }
            // NOTE: local damping adds alpha |F| along F while a node decelerates, which acts
            // like a (1 + alpha) stiffer system in the highest mode: step / sqrt(1 + alpha).
            dz /= (1.0 + mat.damping.local).sqrt();
            dt = dt.min(dz);
        }
        dt * self.settings.safety
    }

    /// One explicit step of `dt` [s]: zone stresses and forces at time n, nodal update to
    /// v(n+1/2), x(n+1); applied forces are then cleared. Fails (model unchanged in its
    /// positions) if `dt` exceeds the stable step by more than 1e-9 relative.
    pub fn step(&mut self, dt: f64) -> ContinuumResult<()> {
        stepping::step_checked(self, dt)
    }

    /// Advances by `dt` [s] in equal sub-steps no larger than the stable step, holding the
    /// applied forces constant over them (sub-cycling under a larger DEM step). Returns the
    /// number of sub-steps.
    pub fn advance(&mut self, dt: f64) -> ContinuumResult<usize> {
        stepping::advance_substeps(self, dt)
    }

    /// Advances by `dt` [s] in one step when it fits the stable step (1e-9 relative), else in
    /// equal sub-steps as [`Self::advance`]; the stable step is computed once. Returns the
    /// number of steps.
    pub fn advance_fitted(&mut self, dt: f64) -> ContinuumResult<usize> {
        stepping::advance_fitted(self, dt)
    }

    fn clear_applied_forces(&mut self) {
        for f in self.grid.applied.iter_mut() {
            *f = Vec3::zeros();
        }
    }

    fn step_unchecked_impl(&mut self, dt: f64) -> ContinuumResult<()> {
        self.compute_zone_forces()?;
        self.gather_internal_forces();
        let e = self.grid.integrate(dt, self.settings.gravity);
        self.account_energy(&e);
        self.last_dt = dt;
        self.time += dt;
        self.steps += 1;
        if !(e.kinetic.is_finite() && self.energy.elastic.is_finite()) {
            let node = self.grid.velocity.iter().position(|v| !v.iter().all(|c| c.is_finite())).unwrap_or(0);
            return Err(ContinuumError::NonFinite { what: "velocity or stress", node, step: self.steps });
        }
        Ok(())
    }

    /// Per zone, in parallel: geometry (large strain), strain increment from the nodal
    /// displacement increments, stress update, viscous stress, nodal forces and energy.
    fn compute_zone_forces(&mut self) -> ContinuumResult<()> {
        let large = self.settings.large_strain;
        let integ = self.settings.integration;
        let dt_prev = self.last_dt;
        let pos = &self.grid.position;
        let dinc = &self.grid.disp_inc;
        let mats = &self.materials;
        let nodes = &self.zone_nodes;
        let zmat = &self.zone_material;
        let hg_ref = &self.hourglass_ref;
        self.geometry
            .par_iter_mut()
            .zip(self.state.par_iter_mut())
            .zip(self.zone_force.par_iter_mut())
            .zip(self.zone_energy.par_iter_mut())
            .zip(self.zone_jacobian.par_iter_mut())
            .enumerate()
            .for_each(|(z, ((((geo, st), force), en), jac))| {
                let ids = nodes[z];
                let dx = ids.map(|n| dinc[n as usize]);
                let mat = &mats[zmat[z] as usize];
                if large {
                    // NOTE: kinematics on the mid-increment configuration make a rigid rotation
                    // increment exactly strain-free (Cayley); forces on the current one.
                    let x = ids.map(|n| pos[n as usize]);
                    let mut mid = HexGeometry::default();
                    let xm: [Vec3; 8] = std::array::from_fn(|a| x[a] - dx[a] * 0.5);
                    if matches!(integ, Integration::Reduced { .. }) {
                        hex::uniform_geometry(&xm, &mut mid);
                        hex::uniform_geometry(&x, geo);
                    } else {
                        hex::geometry(&xm, &mut mid);
                        hex::geometry(&x, geo);
                    }
                    *jac = geo.min_jacobian.min(mid.min_jacobian);
                    let hg = matches!(integ, Integration::Reduced { .. }).then(|| HourglassBasis::new(&x, &geo.bbar));
                    let zs = ZoneStep {
                        kin: &mid,
                        geo: &*geo,
                        dx: &dx,
                        mat,
                        large: true,
                        dt_prev,
                        integration: integ,
                        hourglass: hg.as_ref(),
                    };
                    zone_update(&zs, st, force, en);
                } else {
                    *jac = geo.min_jacobian;
                    let zs = ZoneStep {
                        kin: geo,
                        geo,
                        dx: &dx,
                        mat,
                        large: false,
                        dt_prev,
                        integration: integ,
                        hourglass: hg_ref.get(z),
                    };
                    zone_update(&zs, st, force, en);
                }
            });
        if large {
            if let Some((z, &j)) = self.zone_jacobian.iter().enumerate().find(|(_, j)| !(**j > 0.0)) {
                return Err(ContinuumError::InvertedZone { zone: z, jacobian: j, step: self.steps });
            }
        }
        Ok(())
    }

    /// Gathers zone corner forces into nodes in CSR (zone) order, in parallel over nodes.
    fn gather_internal_forces(&mut self) {
        let off = &self.incidence_offsets;
        let inc = &self.incidence;
        let zf = &self.zone_force;
        self.grid.internal.par_iter_mut().enumerate().for_each(|(i, f)| {
            let mut s = Vec3::zeros();
            for &(z, a) in &inc[off[i] as usize..off[i + 1] as usize] {
                s += zf[z as usize][a as usize];
            }
            *f = s;
        });
    }

    fn account_energy(&mut self, e: &crate::grid::NodeEnergy) {
        let mut zs = ZoneEnergy::default();
        // NOTE: serial sum in zone order for reproducibility.
        for (z, ze) in self.zone_energy.iter().enumerate() {
            self.zone_damped[self.zone_material[z] as usize] += ze.viscous;
            zs.stress_work += ze.stress_work;
            zs.viscous += ze.viscous;
            zs.plastic += ze.plastic;
            zs.elastic += ze.elastic;
        }
        let en = &mut self.energy;
        en.kinetic = e.kinetic;
        en.elastic = zs.elastic;
        en.plastic += zs.plastic;
        en.stress_work += zs.stress_work;
        en.damping_viscous += zs.viscous + e.d_viscous;
        en.damping_local += e.d_local;
        en.work_applied += e.w_applied;
        en.work_gravity += e.w_gravity;
        en.work_boundary += e.w_boundary;
        if self.steps == 0 {
            en.initial = en.kinetic + en.elastic;
        }
    }

    /// Largest natural angular frequency of the undamped elastic mesh [rad/s], by power
    /// iteration on M^-1 K over the free degrees of freedom (a check on the stable step:
    /// central differences are stable for dt < 2 / w_max).
    pub fn max_frequency(&self, iterations: usize) -> f64 {
        let n = self.node_count();
        let mut u: Vec<Vec3> = (0..n)
            .map(|i| {
                let s = if i % 2 == 0 { 1.0 } else { -1.0 };
                Vec3::new(s, -0.7 * s, 0.3 + 0.1 * (i % 5) as f64)
            })
            .collect();
        let mut lam = 0.0;
        let mut f = vec![Vec3::zeros(); n];
        for _ in 0..iterations {
            for (i, ui) in u.iter_mut().enumerate() {
                for d in 0..3 {
                    if self.grid.fixed[i][d] {
                        ui[d] = 0.0;
                    }
                }
            }
            let norm = u.iter().map(|v| v.norm_squared()).sum::<f64>().sqrt();
            u.iter_mut().for_each(|v| *v /= norm);
            f.iter_mut().for_each(|v| *v = Vec3::zeros());
            for z in 0..self.zone_count() {
                let ids = self.zone_nodes[z];
                let du = ids.map(|k| u[k as usize]);
                let mat = &self.materials[self.zone_material[z] as usize];
                let mut st = ZoneState::default();
                let mut force = [Vec3::zeros(); 8];
                let mut en = ZoneEnergy::default();
                let elastic = ZoneMaterial {
                    name: String::new(),
                    density: mat.density,
                    model: Box::new(crate::material::LinearElastic { moduli: mat.model.moduli() }),
                    damping: Default::default(),
                };
                let g = &self.geometry[z];
                let zs = ZoneStep {
                    kin: g,
                    geo: g,
                    dx: &du,
                    mat: &elastic,
                    large: false,
                    dt_prev: 0.0,
                    integration: self.settings.integration,
                    hourglass: self.hourglass_ref.get(z),
                };
                zone_update(&zs, &mut st, &mut force, &mut en);
                for a in 0..8 {
                    f[ids[a] as usize] -= force[a];
                }
            }
            for i in 0..n {
                let m = self.grid.mass[i];
                let mut ku = f[i];
                for d in 0..3 {
                    if self.grid.fixed[i][d] {
                        ku[d] = 0.0;
                    }
                }
                u[i] = if m > 0.0 { ku / m } else { Vec3::zeros() };
            }
            // |M^-1 K u| for a unit u converges to the largest eigenvalue w_max^2.
            lam = u.iter().map(|v| v.norm_squared()).sum::<f64>().sqrt();
        }
        lam.sqrt()
    }
}

impl CouplingSurface for ContinuumModel {
    fn facet_count(&self) -> usize {
        self.faces.len()
    }
    fn facet_nodes(&self, facet: FacetId) -> ContinuumResult<&[u32]> {
        Ok(&self.face(facet)?.nodes)
    }
    fn node_positions(&self) -> &[Vec3] {
        &self.grid.position
    }
    fn node_velocities(&self) -> &[Vec3] {
        &self.grid.velocity
    }
    fn add_node_force(&mut self, node: usize, force: Vec3) -> ContinuumResult<()> {
        self.add_force(node, force)
    }
}

impl stepping::ExplicitSolver for ContinuumModel {
    fn stable_step(&self) -> f64 {
        self.stable_time_step()
    }
    fn step_unchecked(&mut self, dt: f64) -> ContinuumResult<()> {
        self.step_unchecked_impl(dt)
    }
    fn clear_applied(&mut self) {
        self.clear_applied_forces()
    }
}
