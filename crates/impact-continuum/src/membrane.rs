//! A thin triangulated elastic membrane: constant-strain triangles, membrane action only, large
//! displacements and rotations through the Green-Lagrange strain (St. Venant-Kirchhoff, plane
//! stress), lumped masses, follower pressure, local damping, and the facet coupling API.

use crate::Vec3;
use crate::coupling::{CouplingSurface, FacetId};
use crate::energy::ContinuumEnergy;
use crate::error::{ContinuumError, ContinuumResult};
use crate::grid::GridpointSet;
use crate::stepping;
use nalgebra::{Matrix2, Matrix3, Matrix3x2, Vector2};
use rayon::prelude::*;

/// Fewest triangles per parallel task of the stable-step scan.
const TRIANGLE_TASK: usize = 1024;

/// Membrane material (the paper's Table 3: 7 mm, 34.65 MPa, 0.42, 1060 kg/m^3).
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct MembraneMaterial {
    /// Thickness [m].
    pub thickness: f64,
    /// Young's modulus [Pa].
    pub young: f64,
    /// Poisson's ratio [-].
    pub poisson: f64,
    /// Density [kg/m^3].
    pub density: f64,
}

impl MembraneMaterial {
    /// The paper's rubber membrane: 7 mm, E = 34.65 MPa, nu = 0.42, rho = 1060 kg/m^3.
    pub fn paper() -> Self {
        MembraneMaterial { thickness: 0.007, young: 34.65e6, poisson: 0.42, density: 1060.0 }
    }

    fn check(&self) -> ContinuumResult<()> {
        let ok =
            self.thickness > 0.0 && self.young > 0.0 && self.density > 0.0 && self.poisson > -1.0 && self.poisson < 0.5;
        if ok && [self.thickness, self.young, self.density].iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(ContinuumError::InvalidMaterial {
                material: "membrane".into(),
                what: format!("needs t, E, rho > 0 and -1 < nu < 0.5, got {self:?}"),
            })
        }
    }

    /// In-plane wave speed sqrt(E / (rho (1 - nu^2))) [m/s].
    pub fn wave_speed(&self) -> f64 {
        (self.young / (self.density * (1.0 - self.poisson * self.poisson))).sqrt()
    }
}

/// Membrane settings.
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct MembraneSettings {
    /// Gravitational acceleration [m/s^2].
    pub gravity: Vec3,
    /// Local damping coefficient [-] (0: none; 0.7-0.8 for static relaxation).
    pub local_damping: f64,
    /// Safety factor on the stable step [-].
    pub safety: f64,
}

impl Default for MembraneSettings {
    fn default() -> Self {
        MembraneSettings { gravity: Vec3::zeros(), local_damping: 0.0, safety: 0.8 }
    }
}

/// Reference data of one triangle.
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, Default)]
struct TriRef {
    /// Reference area [m^2].
    area: f64,
    /// Gradients of the 3 shape functions in the triangle's reference plane frame [1/m].
    grad: [Vector2<f64>; 3],
}

/// The membrane.
#[derive(serde::Serialize, serde::Deserialize, Debug)]
pub struct Membrane {
    grid: GridpointSet,
    triangles: Vec<[u32; 3]>,
    reference: Vec<TriRef>,
    material: MembraneMaterial,
    settings: MembraneSettings,
    tri_force: Vec<[Vec3; 3]>,
    tri_energy: Vec<f64>,
    incidence_offsets: Vec<u32>,
    incidence: Vec<(u32, u8)>,
    pressure: f64,
    /// Coupling forces gathered for the next step [N] (pressure is added on top each sub-step).
    external: Vec<Vec3>,
    energy: ContinuumEnergy,
    time: f64,
    steps: u64,
}

impl Membrane {
    /// A membrane from node positions [m] and triangles (counter-clockwise around the normal
    /// that positive pressure pushes along).
    pub fn from_triangles(
        positions: Vec<Vec3>,
        triangles: Vec<[u32; 3]>,
        material: MembraneMaterial,
        settings: MembraneSettings,
    ) -> ContinuumResult<Self> {
        material.check()?;
        let nn = positions.len();
        let mut grid = GridpointSet::new(positions);
        let mut reference = Vec::with_capacity(triangles.len());
        for (t, tri) in triangles.iter().enumerate() {
            if let Some(&bad) = tri.iter().find(|&&n| n as usize >= nn) {
                return Err(ContinuumError::UnknownNode { node: bad as usize, count: nn });
            }
            let x = tri.map(|n| grid.position[n as usize]);
            let r = tri_reference(&x);
            if !(r.area > 0.0) {
                return Err(ContinuumError::InvalidMesh(format!("triangle {t} is degenerate")));
            }
            let m = material.density * material.thickness * r.area / 3.0;
            for &n in tri {
                grid.mass[n as usize] += m;
                grid.local_alpha[n as usize] = settings.local_damping;
            }
            reference.push(r);
        }
        let mut off = vec![0u32; nn + 1];
        for tri in &triangles {
            for &n in tri {
                off[n as usize + 1] += 1;
            }
        }
        for i in 0..nn {
            off[i + 1] += off[i];
        }
        let mut fill = off.clone();
        let mut incidence = vec![(0u32, 0u8); off[nn] as usize];
        for (t, tri) in triangles.iter().enumerate() {
            for (a, &n) in tri.iter().enumerate() {
                incidence[fill[n as usize] as usize] = (t as u32, a as u8);
                fill[n as usize] += 1;
            }
        }
        let nt = triangles.len();
        Ok(Membrane {
            grid,
            triangles,
            reference,
            material,
            settings,
            tri_force: vec![[Vec3::zeros(); 3]; nt],
            tri_energy: vec![0.0; nt],
            incidence_offsets: off,
            incidence,
            pressure: 0.0,
            external: vec![Vec3::zeros(); nn],
            energy: ContinuumEnergy::default(),
            time: 0.0,
            steps: 0,
        })
    }

    /// A cylindrical membrane around the z axis: `circumferential` nodes per ring, `axial`
    /// cells along the height; triangles face outward. Node (k, j) has id `j * circumferential + k`.
    pub fn cylinder(
        radius: f64,
        height: f64,
        base_z: f64,
        circumferential: usize,
        axial: usize,
        material: MembraneMaterial,
        settings: MembraneSettings,
    ) -> ContinuumResult<Self> {
        if circumferential < 3 || axial == 0 || !(radius > 0.0 && height > 0.0) {
            return Err(ContinuumError::InvalidMesh(
                "membrane cylinder needs radius, height > 0, >= 3 circumferential and >= 1 axial divisions".into(),
            ));
        }
        let nc = circumferential;
        let mut pos = Vec::with_capacity(nc * (axial + 1));
        for j in 0..=axial {
            let z = base_z + height * j as f64 / axial as f64;
            for k in 0..nc {
                let th = 2.0 * std::f64::consts::PI * k as f64 / nc as f64;
                pos.push(Vec3::new(radius * th.cos(), radius * th.sin(), z));
            }
        }
        let id = |k: usize, j: usize| (j * nc + k % nc) as u32;
        let mut tris = Vec::with_capacity(2 * nc * axial);
        for j in 0..axial {
            for k in 0..nc {
                tris.push([id(k, j), id(k + 1, j), id(k + 1, j + 1)]);
                tris.push([id(k, j), id(k + 1, j + 1), id(k, j + 1)]);
            }
        }
        Membrane::from_triangles(pos, tris, material, settings)
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.grid.len()
    }
    /// Triangles.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }
    /// Material.
    pub fn material(&self) -> &MembraneMaterial {
        &self.material
    }
    /// Node positions [m].
    pub fn positions(&self) -> &[Vec3] {
        &self.grid.position
    }
    /// Node velocities [m/s].
    pub fn velocities(&self) -> &[Vec3] {
        &self.grid.velocity
    }
    /// Initial node positions [m].
    pub fn reference_positions(&self) -> &[Vec3] {
        &self.grid.reference
    }
    /// Lumped masses [kg].
    pub fn masses(&self) -> &[f64] {
        &self.grid.mass
    }
    /// Energy ledger (elastic = membrane strain energy, work_applied includes pressure).
    pub fn energy(&self) -> &ContinuumEnergy {
        &self.energy
    }
    /// Simulated time [s].
    pub fn time(&self) -> f64 {
        self.time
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

    /// Restarts the energy ledger (accumulated terms to zero, reference = current energy).
    pub fn reset_energy(&mut self) {
        let (k, e) = (self.energy.kinetic, self.energy.elastic);
        self.energy = ContinuumEnergy { kinetic: k, elastic: e, initial: k + e, ..ContinuumEnergy::default() };
    }

    /// Sets a uniform pressure [Pa] held until changed; positive pushes along the triangles'
    /// normals (outward for [`Membrane::cylinder`], i.e. an internal pressure).
    pub fn set_pressure(&mut self, pressure: f64) {
        self.pressure = pressure;
    }
    /// Fixes degrees of freedom of a node (held at its current velocity).
    pub fn fix_node(&mut self, node: usize, dofs: [bool; 3]) -> ContinuumResult<()> {
        if node >= self.grid.len() {
            return Err(ContinuumError::UnknownNode { node, count: self.grid.len() });
        }
        self.grid.fixed[node] = dofs;
        Ok(())
    }
    /// Sets a node's velocity [m/s]; `fix` components are held (prescribed).
    pub fn set_velocity(&mut self, node: usize, velocity: Vec3, fix: [bool; 3]) -> ContinuumResult<()> {
        if node >= self.grid.len() {
            return Err(ContinuumError::UnknownNode { node, count: self.grid.len() });
        }
        self.grid.velocity[node] = velocity;
        for d in 0..3 {
            if fix[d] {
                self.grid.fixed[node][d] = true;
            }
        }
        Ok(())
    }

    /// Stable step [s]: safety x min over triangles of (smallest altitude / wave speed).
    pub fn stable_time_step(&self) -> f64 {
        let c = self.material.wave_speed();
        // Recomputed every step (the membrane deforms); a minimum is the same in any order,
        // so the triangles are taken in parallel.
        let pos = &self.grid.position;
        let min = self
            .triangles
            .par_iter()
            .with_min_len(TRIANGLE_TASK)
            .map(|tri| triangle_step(&tri.map(|n| pos[n as usize]), c))
            .reduce(|| f64::INFINITY, f64::min);
        self.stable_from_min(min)
    }

    /// The stable step [s] from the smallest triangle step (altitude over wave speed) [s].
    fn stable_from_min(&self, min: f64) -> f64 {
        // Local damping: see ContinuumModel::stable_time_step.
        min * self.settings.safety / (1.0 + self.settings.local_damping).sqrt()
    }

    /// One explicit step of `dt` [s]; applied (coupling) forces are cleared afterwards.
    pub fn step(&mut self, dt: f64) -> ContinuumResult<()> {
        stepping::step_checked(self, dt)
    }

    /// Advances by `dt` [s] in equal sub-steps no larger than the stable step, holding the
    /// applied forces over them; returns the number of sub-steps.
    pub fn advance(&mut self, dt: f64) -> ContinuumResult<usize> {
        stepping::advance_substeps(self, dt)
    }

    /// Advances by `dt` [s] in one step when it fits the stable step (1e-9 relative), else in
    /// equal sub-steps as [`Self::advance`]; the stable step is computed once. Returns the
    /// number of steps.
    pub fn advance_fitted(&mut self, dt: f64) -> ContinuumResult<usize> {
        // NOTE: the stable step is taken in the first step's triangle pass, over the same
        // positions, so the step costs one parallel pass less (the same numbers as
        // `stepping::advance_fitted`: the triangle forces do not depend on the step).
        let stable = self.compute_triangle_forces();
        if !(dt > 0.0) {
            return Err(ContinuumError::UnstableStep { dt, stable });
        }
        let (n, h) = stepping::fitted_split(dt, stable);
        for k in 0..n {
            if k > 0 {
                self.compute_triangle_forces();
            }
            self.finish_step(h)?;
        }
        self.clear_applied_forces();
        Ok(n)
    }

    fn clear_applied_forces(&mut self) {
        for f in self.external.iter_mut() {
            *f = Vec3::zeros();
        }
    }

    fn step_unchecked_impl(&mut self, dt: f64) -> ContinuumResult<()> {
        self.compute_triangle_forces();
        self.finish_step(dt)
    }

    /// The step of `dt` [s] after the triangle forces of the current positions.
    fn finish_step(&mut self, dt: f64) -> ContinuumResult<()> {
        self.gather_forces();
        self.apply_pressure_forces();
        let e = self.grid.integrate(dt, self.settings.gravity);
        let elastic: f64 = self.tri_energy.iter().sum();
        let en = &mut self.energy;
        en.kinetic = e.kinetic;
        en.elastic = elastic;
        en.damping_viscous += e.d_viscous;
        en.damping_local += e.d_local;
        en.work_applied += e.w_applied;
        en.work_gravity += e.w_gravity;
        en.work_boundary += e.w_boundary;
        if self.steps == 0 {
            en.initial = en.kinetic + en.elastic;
        }
        self.time += dt;
        self.steps += 1;
        for (i, x) in self.grid.position.iter().enumerate() {
            if !x.iter().all(|v| v.is_finite()) {
                return Err(ContinuumError::NonFinite { what: "membrane position", node: i, step: self.steps });
            }
        }
        Ok(())
    }

    /// Each triangle's nodal forces and strain energy at the current positions; returns the
    /// stable step there [s] (`stable_time_step`).
    fn compute_triangle_forces(&mut self) -> f64 {
        let pos = &self.grid.position;
        let tris = &self.triangles;
        let refs = &self.reference;
        let mat = self.material;
        let c = mat.wave_speed();
        let tri_out = self.tri_force.par_iter_mut().zip(self.tri_energy.par_iter_mut());
        let min = tri_out.enumerate().map(|(t, (f, e))| {
            let x = tris[t].map(|n| pos[n as usize]);
            let r = &refs[t];
            let fm = deformation_gradient(&x, r);
            let (s, strain) = pk2(&fm, &mat);
            let fs = fm * s;
            let k = r.area * mat.thickness;
            for a in 0..3 {
                f[a] = -(fs * r.grad[a]) * k;
            }
            *e = 0.5 * (s[(0, 0)] * strain[(0, 0)] + s[(1, 1)] * strain[(1, 1)] + 2.0 * s[(0, 1)] * strain[(0, 1)]) * k;
            triangle_step(&x, c)
        });
        // A minimum is the same in any order.
        let min = min.reduce(|| f64::INFINITY, f64::min);
        self.stable_from_min(min)
    }

    fn gather_forces(&mut self) {
        let off = &self.incidence_offsets;
        let inc = &self.incidence;
        let tf = &self.tri_force;
        self.grid.internal.par_iter_mut().enumerate().for_each(|(i, f)| {
            let mut s = Vec3::zeros();
            for &(t, a) in &inc[off[i] as usize..off[i + 1] as usize] {
                s += tf[t as usize][a as usize];
            }
            *f = s;
        });
    }

    /// Applied forces of this sub-step: coupling forces plus the follower pressure.
    fn apply_pressure_forces(&mut self) {
        self.grid.applied.copy_from_slice(&self.external);
        if self.pressure == 0.0 {
            return;
        }
        for tri in &self.triangles {
            let x = tri.map(|n| self.grid.position[n as usize]);
            let av = 0.5 * (x[1] - x[0]).cross(&(x[2] - x[0]));
            for &n in tri {
                self.grid.applied[n as usize] += av * (self.pressure / 3.0);
            }
        }
    }

    /// Cauchy stress of a triangle [Pa] as a 3x3 tensor in global axes (plane stress in the
    /// current membrane plane; thickness change from the St. Venant-Kirchhoff plane-stress E33).
    pub fn triangle_stress(&self, tri: usize) -> ContinuumResult<Matrix3<f64>> {
        let count = self.triangles.len();
        let t = self.triangles.get(tri).ok_or(ContinuumError::UnknownFacet { facet: tri, count })?;
        let x = t.map(|n| self.grid.position[n as usize]);
        let r = &self.reference[tri];
        let fm = deformation_gradient(&x, r);
        let (s, e) = pk2(&fm, &self.material);
        let nu = self.material.poisson;
        let e33 = -nu / (1.0 - nu) * (e[(0, 0)] + e[(1, 1)]);
        let l3 = (1.0 + 2.0 * e33).sqrt();
        let area = 0.5 * (x[1] - x[0]).cross(&(x[2] - x[0])).norm();
        let j = l3 * area / r.area;
        Ok(fm * s * fm.transpose() / j)
    }

    /// Current thickness of a triangle [m].
    pub fn triangle_thickness(&self, tri: usize) -> ContinuumResult<f64> {
        let count = self.triangles.len();
        let t = self.triangles.get(tri).ok_or(ContinuumError::UnknownFacet { facet: tri, count })?;
        let x = t.map(|n| self.grid.position[n as usize]);
        let fm = deformation_gradient(&x, &self.reference[tri]);
        let (_, e) = pk2(&fm, &self.material);
        let nu = self.material.poisson;
        let e33 = -nu / (1.0 - nu) * (e[(0, 0)] + e[(1, 1)]);
        Ok(self.material.thickness * (1.0 + 2.0 * e33).sqrt())
    }
}

fn tri_reference(x: &[Vec3; 3]) -> TriRef {
    let e1 = x[1] - x[0];
    let e2 = x[2] - x[0];
    let n = e1.cross(&e2);
    let area = 0.5 * n.norm();
    let u = e1.normalize();
    let w = n.normalize().cross(&u);
    // Local 2D coordinates of the 3 nodes.
    let p = [Vector2::new(0.0, 0.0), Vector2::new(e1.norm(), 0.0), Vector2::new(e2.dot(&u), e2.dot(&w))];
    let m = Matrix2::new(p[1].x - p[0].x, p[2].x - p[0].x, p[1].y - p[0].y, p[2].y - p[0].y);
    let inv = m.try_inverse().unwrap_or_else(Matrix2::zeros);
    // N1 = 1 - r - s, N2 = r, N3 = s with (r, s) = inv (X - X0): grad N2 = row 0, N3 = row 1.
    let g2 = Vector2::new(inv[(0, 0)], inv[(0, 1)]);
    let g3 = Vector2::new(inv[(1, 0)], inv[(1, 1)]);
    TriRef { area, grad: [-g2 - g3, g2, g3] }
}

fn deformation_gradient(x: &[Vec3; 3], r: &TriRef) -> Matrix3x2<f64> {
    let mut f = Matrix3x2::zeros();
    for a in 0..3 {
        f += x[a] * r.grad[a].transpose();
    }
    f
}

/// Second Piola-Kirchhoff stress [Pa] and Green-Lagrange strain of plane-stress SVK.
fn pk2(f: &Matrix3x2<f64>, m: &MembraneMaterial) -> (Matrix2<f64>, Matrix2<f64>) {
    let e = 0.5 * (f.transpose() * f - Matrix2::identity());
    let k = m.young / (1.0 - m.poisson * m.poisson);
    let nu = m.poisson;
    let s11 = k * (e[(0, 0)] + nu * e[(1, 1)]);
    let s22 = k * (e[(1, 1)] + nu * e[(0, 0)]);
    let s12 = k * (1.0 - nu) * e[(0, 1)];
    (Matrix2::new(s11, s12, s12, s22), e)
}

impl CouplingSurface for Membrane {
    fn facet_count(&self) -> usize {
        self.triangles.len()
    }
    fn facet_nodes(&self, facet: FacetId) -> ContinuumResult<&[u32]> {
        self.triangles
            .get(facet)
            .map(|t| t.as_slice())
            .ok_or(ContinuumError::UnknownFacet { facet, count: self.triangles.len() })
    }
    fn node_positions(&self) -> &[Vec3] {
        &self.grid.position
    }
    fn node_velocities(&self) -> &[Vec3] {
        &self.grid.velocity
    }
    fn add_node_force(&mut self, node: usize, force: Vec3) -> ContinuumResult<()> {
        if node >= self.grid.len() {
            return Err(ContinuumError::UnknownNode { node, count: self.grid.len() });
        }
        self.external[node] += force;
        Ok(())
    }
}

/// A triangle's step bound [s]: its smallest altitude (twice the area over the longest edge)
/// over the wave speed `c` [m/s]; `x` its corners [m].
fn triangle_step(x: &[Vec3; 3], c: f64) -> f64 {
    let a2 = (x[1] - x[0]).cross(&(x[2] - x[0])).norm();
    let emax = [(x[1] - x[0]).norm(), (x[2] - x[1]).norm(), (x[0] - x[2]).norm()].into_iter().fold(0.0, f64::max);
    a2 / emax / c
}

impl stepping::ExplicitSolver for Membrane {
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
