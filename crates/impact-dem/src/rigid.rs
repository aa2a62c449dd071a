//! Rigid bodies and clumps: mass properties, central-difference translation, splitting-method
//! rotation, per-DOF local damping, member-sphere kinematics and load summation.
//!
//! Frames: the *body frame* is the principal frame of the body (axes along the principal axes,
//! origin at the centre of mass); `orientation` rotates body-frame vectors into the world frame.
//!
//! Time levels (PFC-style central differences): position and orientation live at `t`, velocity
//! and angular momentum at `t - dt/2`; [`RigidBody::advance`] moves them to `t + dt` and
//! `t + dt/2` using the loads accumulated at `t`.
//!
//! Rotation uses a symmetric (Strang) splitting of the free-rigid-body Hamiltonian
//! `H = sum_k L_k^2 / (2 I_k)` into three exactly integrable rotations about the principal axes
//! (the scheme of McLachlan 1993, Touma & Wisdom 1994, Fassò 2003). Each sub-flow rotates the
//! body-frame angular momentum and the orientation by the same angle, so the world angular
//! momentum is conserved to round-off and the energy error stays bounded, O((omega dt)^2).

use crate::integrate::sgn;
use nalgebra::{Matrix3, SymmetricEigen, UnitQuaternion, Vector3};
use rayon::prelude::*;
use thiserror::Error;

/// A failure building a body or a clump from user data.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RigidError {
    /// A mass, volume, density or inertia that is not finite and positive.
    #[error("{what} must be finite and positive, got {value}")]
    NotPositive {
        /// Which quantity.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A vector with a NaN or infinite component.
    #[error("{what} is not finite: {value:?}")]
    NotFinite {
        /// Which quantity.
        what: &'static str,
        /// The offending value.
        value: [f64; 3],
    },
    /// A clump template with no member spheres, or centre/radius lists of different lengths.
    #[error("clump members: {0}")]
    Members(String),
    /// An inertia tensor that is not symmetric positive definite (or violates the triangle
    /// inequality of principal moments).
    #[error("inertia tensor is not physical: principal moments {0:?}")]
    Inertia([f64; 3]),
}

fn check_positive(what: &'static str, value: f64) -> Result<(), RigidError> {
    if value.is_finite() && value > 0.0 { Ok(()) } else { Err(RigidError::NotPositive { what, value }) }
}

fn check_finite(what: &'static str, v: &Vector3<f64>) -> Result<(), RigidError> {
    if v.iter().all(|x| x.is_finite()) { Ok(()) } else { Err(RigidError::NotFinite { what, value: [v.x, v.y, v.z] }) }
}

/// Mass properties of a body in the frame it was described in (a template's input frame).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Mass [kg].
    pub mass: f64,
    /// Volume [m^3].
    pub volume: f64,
    /// Centre of mass in the input frame [m].
    pub centroid: Vector3<f64>,
    /// Inertia tensor about the centre of mass, input-frame axes [kg m^2].
    pub inertia: Matrix3<f64>,
}

/// Principal moments and axes of an inertia tensor.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct PrincipalInertia {
    /// Principal moments, ascending [kg m^2].
    pub moments: Vector3<f64>,
    /// Rotation from the principal frame to the input frame: column k of its matrix is
    /// principal axis k (right-handed).
    pub axes: UnitQuaternion<f64>,
}

impl MassProperties {
    /// Principal moments (ascending) and axes of the inertia tensor.
    ///
    /// Fails when a moment is not positive or the moments violate `I_a + I_b >= I_c`
    /// (beyond a relative 1e-9), which no real mass distribution does.
    pub fn principal(&self) -> Result<PrincipalInertia, RigidError> {
        principal_inertia(&self.inertia)
    }
}

/// Eigen-decomposition of a symmetric inertia tensor into ascending moments and a right-handed
/// rotation whose columns are the principal axes.
pub fn principal_inertia(inertia: &Matrix3<f64>) -> Result<PrincipalInertia, RigidError> {
    let sym = (inertia + inertia.transpose()) * 0.5;
    if !sym.iter().all(|x| x.is_finite()) {
        return Err(RigidError::Inertia([f64::NAN; 3]));
    }
    let eig = SymmetricEigen::new(sym);
    // Sort ascending with a stable index tie-break so the result is deterministic.
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]).then(a.cmp(&b)));
    let moments = Vector3::new(eig.eigenvalues[order[0]], eig.eigenvalues[order[1]], eig.eigenvalues[order[2]]);
    let tol = 1e-9 * moments.abs().max();
    if moments[0] <= 0.0 || moments[0] + moments[1] < moments[2] - tol {
        return Err(RigidError::Inertia([moments[0], moments[1], moments[2]]));
    }
    let mut cols = [Vector3::zeros(); 3];
    for (k, &i) in order.iter().enumerate() {
        cols[k] = eig.eigenvectors.column(i).normalize();
    }
    // Fix signs deterministically (largest component positive) then make it right-handed.
    for c in cols.iter_mut().take(2) {
        let imax = c.iamax();
        if c[imax] < 0.0 {
            *c = -*c;
        }
    }
    cols[2] = cols[0].cross(&cols[1]).normalize();
    let m = Matrix3::from_columns(&cols);
    let rot = nalgebra::Rotation3::from_matrix_eps(&m, 1e-15, 64, nalgebra::Rotation3::identity());
    Ok(PrincipalInertia { moments, axes: UnitQuaternion::from_rotation_matrix(&rot) })
}

/// Which degrees of freedom move. `true` = free. Components are world axes x, y, z.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
pub struct DofMask {
    /// Translation along world x, y, z is free.
    pub translation: [bool; 3],
    /// Rotation about world x, y, z is free.
    pub rotation: [bool; 3],
}

impl DofMask {
    /// All six degrees of freedom free.
    pub const FREE: DofMask = DofMask { translation: [true; 3], rotation: [true; 3] };
    /// Translation along world z only (e.g. a guided drop hammer).
    pub const VERTICAL_ONLY: DofMask = DofMask { translation: [false, false, true], rotation: [false; 3] };
}

impl Default for DofMask {
    fn default() -> Self {
        DofMask::FREE
    }
}

/// A rigid body: a clump, a hammer, a plate.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct RigidBody {
    /// Mass [kg].
    mass: f64,
    /// Principal moments of inertia about the centre of mass, body-frame axes [kg m^2].
    principal_inertia: Vector3<f64>,
    /// Centre-of-mass position at time t [m].
    pub position: Vector3<f64>,
    /// Centre-of-mass velocity at t - dt/2 [m/s].
    pub velocity: Vector3<f64>,
    /// Rotation from the body (principal) frame to the world frame, at time t.
    pub orientation: UnitQuaternion<f64>,
    /// Angular momentum about the centre in the BODY frame at t - dt/2 [kg m^2/s].
    // NOTE: stored in the body frame so each splitting sub-flow is a plane rotation of it;
    // the world-frame value is derived and conserved to round-off without torque.
    body_angular_momentum: Vector3<f64>,
    /// Accumulated force on the body at time t, world frame [N] (include gravity).
    pub force: Vector3<f64>,
    /// Accumulated torque about the centre at time t, world frame [N m].
    pub torque: Vector3<f64>,
    /// Free / fixed degrees of freedom (world axes).
    pub dof: DofMask,
    /// Prescribed centre velocity [m/s]: when set, forces do not move the body.
    pub prescribed_velocity: Option<Vector3<f64>>,
    /// Prescribed world angular velocity [rad/s]: when set, torques do not turn the body.
    pub prescribed_angular_velocity: Option<Vector3<f64>>,
    /// PFC local damping coefficient alpha [-] (0 = off; the paper uses 0.7): each free DOF's
    /// load is reduced by `alpha |F_i| sign(v_i)`.
    pub local_damping: f64,
    /// Free-rotation substeps per step (>= 1) [-]: raise for fast spinning bodies.
    pub rotation_substeps: u32,
    /// Density scaling [-]: the body moves as if its mass and moments of inertia were this
    /// many times larger (1 = true inertia). For quasi-static stages only (a heavier body
    /// allows a longer stable step, see `World::critical_timestep`); gravity still acts on
    /// the true mass, so a state at rest is the same, and kinetic energies are reported
    /// with the true inertia at the scaled motion (the energy ledger does not close while
    /// a body is scaled).
    pub inertia_scale: f64,
}

/// Kinetic energies of a body [J].
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct KineticEnergy {
    /// Translational kinetic energy [J].
    pub translational: f64,
    /// Rotational kinetic energy [J].
    pub rotational: f64,
}

impl RigidBody {
    /// A body at rest with the given mass [kg], principal moments [kg m^2] (body frame) and
    /// centre position [m]; orientation is identity (body axes = world axes).
    pub fn new(mass: f64, principal_inertia: Vector3<f64>, position: Vector3<f64>) -> Result<RigidBody, RigidError> {
        check_positive("mass", mass)?;
        for k in 0..3 {
            check_positive("principal moment of inertia", principal_inertia[k])?;
        }
        check_finite("position", &position)?;
        Ok(RigidBody {
            mass,
            principal_inertia,
            position,
            velocity: Vector3::zeros(),
            orientation: UnitQuaternion::identity(),
            body_angular_momentum: Vector3::zeros(),
            force: Vector3::zeros(),
            torque: Vector3::zeros(),
            dof: DofMask::FREE,
            prescribed_velocity: None,
            prescribed_angular_velocity: None,
            local_damping: 0.0,
            rotation_substeps: 1,
            inertia_scale: 1.0,
        })
    }

    /// Mass [kg].
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Principal moments of inertia [kg m^2], body-frame axes.
    pub fn principal_inertia(&self) -> Vector3<f64> {
        self.principal_inertia
    }

    /// Inertia tensor about the centre in world axes [kg m^2].
    pub fn world_inertia(&self) -> Matrix3<f64> {
        let r = self.orientation.to_rotation_matrix();
        r.matrix() * Matrix3::from_diagonal(&self.principal_inertia) * r.matrix().transpose()
    }

    /// Angular momentum about the centre, world frame, at t - dt/2 [kg m^2/s].
    pub fn angular_momentum(&self) -> Vector3<f64> {
        self.orientation * self.body_angular_momentum
    }

    /// Angular momentum about the centre, body frame, at t - dt/2 [kg m^2/s].
    pub fn body_angular_momentum(&self) -> Vector3<f64> {
        self.body_angular_momentum
    }

    /// Angular velocity in the body frame [rad/s].
    pub fn body_angular_velocity(&self) -> Vector3<f64> {
        self.body_angular_momentum.component_div(&self.principal_inertia)
    }

    /// Angular velocity in the world frame [rad/s]: the t - dt/2 momentum seen through the
    /// orientation at t (the half-step mismatch is O(omega dt) in direction, negligible at
    /// DEM steps, and exact for spheres and symmetric spins).
    pub fn angular_velocity(&self) -> Vector3<f64> {
        self.orientation * self.body_angular_velocity()
    }

    /// Set the world angular velocity [rad/s] (angular momentum follows). Uses the current
    /// orientation: set `orientation` first (changing it afterwards keeps the body-frame
    /// momentum, i.e. turns the spin with the body).
    pub fn set_angular_velocity(&mut self, omega_world: Vector3<f64>) {
        let wb = self.orientation.inverse() * omega_world;
        self.body_angular_momentum = wb.component_mul(&self.principal_inertia);
    }

    /// Kinetic energies [J] from the stored (half-step) velocities.
    pub fn kinetic_energy(&self) -> KineticEnergy {
        let l = &self.body_angular_momentum;
        let i = &self.principal_inertia;
        KineticEnergy {
            translational: 0.5 * self.mass * self.velocity.norm_squared(),
            rotational: 0.5 * (l.x * l.x / i.x + l.y * l.y / i.y + l.z * l.z / i.z),
        }
    }

    /// Velocity of a world point rigidly attached to the body: `v + omega x (p - x)` [m/s].
    pub fn point_velocity(&self, point: &Vector3<f64>) -> Vector3<f64> {
        self.velocity + self.angular_velocity().cross(&(point - self.position))
    }

    /// The accumulated force on the free translational DOFs only [N]: fixed components and a
    /// prescribed velocity carry reactions (a held or guided hammer's weight), not imbalance.
    pub fn free_force(&self) -> Vector3<f64> {
        if self.prescribed_velocity.is_some() {
            return Vector3::zeros();
        }
        Vector3::from_fn(|i, _| if self.dof.translation[i] { self.force[i] } else { 0.0 })
    }

    /// Zero the accumulated force and torque (call once per step before summing loads).
    pub fn clear_loads(&mut self) {
        self.force = Vector3::zeros();
        self.torque = Vector3::zeros();
    }

    /// Add a force [N] acting at a world point [m]: adds to force and to the torque about
    /// the centre.
    pub fn add_force_at(&mut self, force: &Vector3<f64>, point: &Vector3<f64>) {
        self.force += force;
        self.torque += (point - self.position).cross(force);
    }

    /// One central-difference step of `dt` [s] with the loads accumulated at t.
    ///
    /// Translation: `v(t+dt/2) = v(t-dt/2) + F/m dt`, `x(t+dt) = x(t) + v(t+dt/2) dt`.
    /// Rotation: `L(t+dt/2) = L(t-dt/2) + T dt`, then a torque-free rotation over `dt` at that
    /// momentum by Strang splitting (1,2,3,2,1 principal-axis rotations, `rotation_substeps`
    /// times). Fixed DOFs keep zero velocity, prescribed velocities override forces, local
    /// damping (if any) reduces the loads first. Loads are left in place (call
    /// [`clear_loads`](Self::clear_loads) before the next accumulation).
    ///
    /// Returns the energy dissipated by local damping during the step [J]: the damping load
    /// times the mean of the old and new (half-step) velocities times `dt` (0 without damping).
    pub fn advance(&mut self, dt: f64) -> f64 {
        let (force, torque) = self.damped_loads();
        let (v_old, w_old) = (self.velocity, self.angular_velocity());
        if self.inertia_scale == 1.0 {
            self.advance_translation(dt, &force);
            self.advance_rotation(dt, &torque);
        } else {
            // Inertia s times larger: dv = F/(s m) dt, and for rotation dL~ = T/s dt with
            // L~ = L/s the momentum of the true inertia at the same spin, so the free-rotation
            // flow (in L~) is unchanged.
            let inv = 1.0 / self.inertia_scale;
            self.advance_translation(dt, &(force * inv));
            self.advance_rotation(dt, &(torque * inv));
        }
        if self.local_damping <= 0.0 {
            return 0.0;
        }
        let v_mean = (v_old + self.velocity) * 0.5;
        let w_mean = (w_old + self.angular_velocity()) * 0.5;
        ((self.force - force).dot(&v_mean) + (self.torque - torque).dot(&w_mean)) * dt
    }

    /// Loads after PFC local damping: each free component reduced by `alpha |F_i| sign(v_i)`
    /// (Cundall's non-viscous damping, applied per DOF with the t - dt/2 velocity). Fixed and
    /// prescribed DOFs are not damped.
    fn damped_loads(&self) -> (Vector3<f64>, Vector3<f64>) {
        let alpha = self.local_damping;
        if alpha <= 0.0 {
            return (self.force, self.torque);
        }
        let omega = self.angular_velocity();
        let damp = |f: f64, v: f64, free: bool| {
            if free { f - alpha * f.abs() * sgn(v) } else { f }
        };
        let tfree = self.prescribed_velocity.is_none();
        let rfree = self.prescribed_angular_velocity.is_none();
        let force = Vector3::from_fn(|i, _| damp(self.force[i], self.velocity[i], tfree && self.dof.translation[i]));
        let torque = Vector3::from_fn(|i, _| damp(self.torque[i], omega[i], rfree && self.dof.rotation[i]));
        (force, torque)
    }

    fn advance_translation(&mut self, dt: f64, force: &Vector3<f64>) {
        if let Some(v) = self.prescribed_velocity {
            self.velocity = v;
        } else {
            let inv_m = 1.0 / self.mass;
            for i in 0..3 {
                if self.dof.translation[i] {
                    self.velocity[i] += force[i] * inv_m * dt;
                } else {
                    self.velocity[i] = 0.0;
                }
            }
        }
        self.position += self.velocity * dt;
    }

    fn advance_rotation(&mut self, dt: f64, torque: &Vector3<f64>) {
        let free = self.dof.rotation;
        if let Some(w) = self.prescribed_angular_velocity {
            self.set_angular_velocity(w);
            self.rotate_by(&(w * dt));
        } else if free == [true; 3] {
            self.body_angular_momentum += self.orientation.inverse() * (torque * dt);
            let n = self.rotation_substeps.max(1);
            let h = dt / n as f64;
            for _ in 0..n {
                self.free_rotation_strang(h);
            }
        } else if free == [false; 3] {
            self.body_angular_momentum = Vector3::zeros();
        } else {
            // Partially constrained rotation (rare: e.g. a wheel on an axle). Project the
            // world angular velocity onto the free axes and turn by the exponential map;
            // first order, documented as such.
            let l_world = self.angular_momentum() + torque * dt;
            let mut w = self.world_inertia().try_inverse().unwrap_or_else(Matrix3::zeros) * l_world;
            for i in 0..3 {
                if !free[i] {
                    w[i] = 0.0;
                }
            }
            self.set_angular_velocity(w);
            self.rotate_by(&(w * dt));
        }
    }

    /// Turn the orientation by a world rotation vector [rad], keeping the world angular
    /// momentum direction consistent (body-frame momentum is re-expressed).
    fn rotate_by(&mut self, rotation_vector: &Vector3<f64>) {
        let l_world = self.angular_momentum();
        self.orientation = UnitQuaternion::from_scaled_axis(*rotation_vector) * self.orientation;
        self.orientation.renormalize_fast();
        self.body_angular_momentum = self.orientation.inverse() * l_world;
    }

    /// Torque-free rotation over `h` [s]: symmetric composition of the exact flows of
    /// `L_k^2/(2 I_k)` in the fixed order 1,2,3,2,1 (body axes; 3 is the largest moment for
    /// templates, whose moments are ascending).
    fn free_rotation_strang(&mut self, h: f64) {
        self.axis_flow(0, 0.5 * h);
        self.axis_flow(1, 0.5 * h);
        self.axis_flow(2, h);
        self.axis_flow(1, 0.5 * h);
        self.axis_flow(0, 0.5 * h);
        self.orientation.renormalize_fast();
    }

    /// Exact flow of `H_k = L_k^2 / (2 I_k)` for time `tau`: the body turns about its axis k by
    /// `theta = tau L_k / I_k`; in the body frame the momentum turns by `-theta`.
    #[inline(always)]
    fn axis_flow(&mut self, k: usize, tau: f64) {
        let l = &mut self.body_angular_momentum;
        let theta = tau * l[k] / self.principal_inertia[k];
        // One half-angle sine and cosine serve both rotations (double-angle identities).
        let (sh, ch) = sin_cos_small(0.5 * theta);
        let (s, c) = (2.0 * sh * ch, 1.0 - 2.0 * sh * sh);
        let (a, b) = ((k + 1) % 3, (k + 2) % 3);
        let (la, lb) = (l[a], l[b]);
        // R_k(-theta) applied to (la, lb).
        l[a] = c * la + s * lb;
        l[b] = -s * la + c * lb;
        self.orientation = UnitQuaternion::new_unchecked(turn_about_axis(self.orientation.into_inner(), k, sh, ch));
    }
}

/// `q * (ch + sh e_k)`, the product with a rotation about body axis k (half-angle sine `sh`
/// and cosine `ch`), with the zero terms of the general product left out: each component
/// keeps the general product's two non-zero terms in its order, so the result is the same
/// bit for bit (subtracting or adding a zero product is exact) at half the multiplies.
#[inline(always)]
fn turn_about_axis(q: nalgebra::Quaternion<f64>, k: usize, sh: f64, ch: f64) -> nalgebra::Quaternion<f64> {
    let [a0, a1, a2, a3] = [q.coords[0], q.coords[1], q.coords[2], q.coords[3]]; // (i, j, k, w)
    match k {
        0 => nalgebra::Quaternion::new(a3 * ch - a0 * sh, a3 * sh + a0 * ch, a1 * ch + a2 * sh, a2 * ch - a1 * sh),
        1 => nalgebra::Quaternion::new(a3 * ch - a1 * sh, a0 * ch - a2 * sh, a3 * sh + a1 * ch, a0 * sh + a2 * ch),
        _ => nalgebra::Quaternion::new(a3 * ch - a2 * sh, a0 * ch + a1 * sh, a1 * ch - a0 * sh, a3 * sh + a2 * ch),
    }
}

/// sin(x) and cos(x) [-] of an angle x [rad]: below 0.02 rad (a body turns by omega dt / 4
/// per sub-flow, a bond's plane by its mean twist omega dt, about 1e-5 rad at DEM steps) by their Taylor series to x^7 and x^8, whose
/// first dropped terms are below 1e-19 of the value there, a fifth of the cost of `sin_cos`
/// (sin_cos took 9% of the perf samples of a full-size drop-test step); above it by `sin_cos`.
#[inline]
pub(crate) fn sin_cos_small(x: f64) -> (f64, f64) {
    // Horner forms with the coefficients as products (a division per term cost more than
    // `sin_cos`).
    const S: [f64; 3] = [-1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0];
    const C: [f64; 4] = [-0.5, 1.0 / 24.0, -1.0 / 720.0, 1.0 / 40320.0];
    if x.abs() < 0.02 {
        let x2 = x * x;
        let s = x + x * x2 * (S[0] + x2 * (S[1] + x2 * S[2]));
        let c = 1.0 + x2 * (C[0] + x2 * (C[1] + x2 * (C[2] + x2 * C[3])));
        (s, c)
    } else {
        x.sin_cos()
    }
}

/// Grid resolution for the union-of-spheres integral.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
pub struct UnionGrid {
    /// Columns along the longer side of the template's bounding box in the x-y plane [-];
    /// the other side gets proportionally many. Error falls roughly as n^-1.5 (about 1e-4
    /// relative at the default 400).
    pub cells: usize,
}

impl Default for UnionGrid {
    fn default() -> Self {
        UnionGrid { cells: 400 }
    }
}

/// Mass properties of the union of (possibly overlapping) spheres of uniform density.
///
/// Deterministic quadrature: the x-y bounding rectangle is cut into square columns; along each
/// column's mid-line the z-intervals covered by the spheres are merged and the integrals of
/// 1, z and z^2 over them are taken exactly; x and y use the midpoint rule. No sampling.
pub fn union_of_spheres_properties(
    centres: &[Vector3<f64>],
    radii: &[f64],
    density: f64,
    grid: UnionGrid,
) -> Result<MassProperties, RigidError> {
    check_members(centres, radii)?;
    check_positive("density", density)?;
    if !(2..=20_000).contains(&grid.cells) {
        return Err(RigidError::Members(format!("union grid needs 2 to 20000 cells, got {}", grid.cells)));
    }
    let (mut lo, mut hi) = (Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY));
    for (c, &r) in centres.iter().zip(radii) {
        lo = lo.inf(&(c - Vector3::repeat(r)));
        hi = hi.sup(&(c + Vector3::repeat(r)));
    }
    let ext = hi - lo;
    let h = ext.x.max(ext.y) / grid.cells as f64;
    let nx = ((ext.x / h).ceil() as usize).max(1);
    let ny = ((ext.y / h).ceil() as usize).max(1);
    // Moments: [1, x, y, z, xx, yy, zz, xy, xz, yz], relative to `lo` for conditioning.
    // Rows in parallel, summed in row order: the same bits for any pool size.
    let column = UnionColumns { centres, radii, lo, h, nx };
    let rows: Vec<[f64; 10]> = (0..ny).into_par_iter().map(|iy| column.row(iy)).collect();
    let mut m = [0.0f64; 10];
    for row in &rows {
        for (acc, r) in m.iter_mut().zip(row) {
            *acc += r;
        }
    }
    let area = h * h;
    let vol = m[0] * area;
    let cen = Vector3::new(m[1], m[2], m[3]) * area / vol;
    // Second moments about the centroid (per unit density).
    let (xx, yy, zz) =
        (m[4] * area - vol * cen.x * cen.x, m[5] * area - vol * cen.y * cen.y, m[6] * area - vol * cen.z * cen.z);
    let xy = m[7] * area - vol * cen.x * cen.y;
    let xz = m[8] * area - vol * cen.x * cen.z;
    let yz = m[9] * area - vol * cen.y * cen.z;
    let inertia = Matrix3::new(
        yy + zz,
        -xy,
        -xz, //
        -xy,
        xx + zz,
        -yz, //
        -xz,
        -yz,
        xx + yy,
    ) * density;
    Ok(MassProperties { mass: vol * density, volume: vol, centroid: cen + lo, inertia })
}

/// One row of columns of the union-of-spheres quadrature.
struct UnionColumns<'a> {
    centres: &'a [Vector3<f64>],
    radii: &'a [f64],
    lo: Vector3<f64>,
    h: f64,
    nx: usize,
}

impl UnionColumns<'_> {
    /// Moments [1, x, y, z, xx, yy, zz, xy, xz, yz] per unit cell area of row `iy`.
    fn row(&self, iy: usize) -> [f64; 10] {
        let (lo, h) = (self.lo, self.h);
        let y = (iy as f64 + 0.5) * h;
        let mut row = [0.0f64; 10];
        let mut intervals: Vec<(f64, f64)> = Vec::with_capacity(self.centres.len());
        for ix in 0..self.nx {
            let x = (ix as f64 + 0.5) * h;
            intervals.clear();
            for (c, &r) in self.centres.iter().zip(self.radii) {
                let (dx, dy) = (lo.x + x - c.x, lo.y + y - c.y);
                let d2 = r * r - dx * dx - dy * dy;
                if d2 > 0.0 {
                    let hz = d2.sqrt();
                    intervals.push((c.z - lo.z - hz, c.z - lo.z + hz));
                }
            }
            if intervals.is_empty() {
                continue;
            }
            intervals.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
            let (mut s0, mut s1, mut s2) = (0.0, 0.0, 0.0);
            let mut cur = intervals[0];
            let mut flush = |(a, b): (f64, f64)| {
                s0 += b - a;
                s1 += (b * b - a * a) * 0.5;
                s2 += (b * b * b - a * a * a) / 3.0;
            };
            for &iv in &intervals[1..] {
                if iv.0 <= cur.1 {
                    cur.1 = cur.1.max(iv.1);
                } else {
                    flush(cur);
                    cur = iv;
                }
            }
            flush(cur);
            row[0] += s0;
            row[1] += x * s0;
            row[2] += y * s0;
            row[3] += s1;
            // The midpoint rule on x^2 over a cell misses h^2/12 per unit length.
            row[4] += (x * x + h * h / 12.0) * s0;
            row[5] += (y * y + h * h / 12.0) * s0;
            row[6] += s2;
            row[7] += x * y * s0;
            row[8] += x * s1;
            row[9] += y * s1;
        }
        row
    }
}

fn check_members(centres: &[Vector3<f64>], radii: &[f64]) -> Result<(), RigidError> {
    if centres.is_empty() {
        return Err(RigidError::Members("no member spheres".into()));
    }
    if centres.len() != radii.len() {
        return Err(RigidError::Members(format!("{} centres but {} radii", centres.len(), radii.len())));
    }
    for (c, &r) in centres.iter().zip(radii) {
        check_finite("member centre", c)?;
        check_positive("member radius", r)?;
    }
    Ok(())
}

/// A clump template: member spheres in the body (principal) frame plus mass properties.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct ClumpTemplate {
    /// Mass properties in the input frame the members were given in.
    pub properties: MassProperties,
    /// Principal moments [kg m^2] and the rotation principal frame -> input frame.
    pub principal: PrincipalInertia,
    /// Member centres relative to the centre of mass, body (principal) frame [m].
    pub offsets: Vec<Vector3<f64>>,
    /// Member radii [m].
    pub radii: Vec<f64>,
}

impl ClumpTemplate {
    /// Template whose mass properties are those of the union of its spheres (overlaps
    /// counted once) at `density` [kg/m^3].
    pub fn from_sphere_union(
        centres: &[Vector3<f64>],
        radii: &[f64],
        density: f64,
        grid: UnionGrid,
    ) -> Result<ClumpTemplate, RigidError> {
        let props = union_of_spheres_properties(centres, radii, density, grid)?;
        Self::with_properties(centres, radii, props)
    }

    /// Template with given mass properties (e.g. those of the grain's mesh), members at
    /// `centres` [m] (same input frame as `props.centroid`) with `radii` [m].
    pub fn with_properties(
        centres: &[Vector3<f64>],
        radii: &[f64],
        props: MassProperties,
    ) -> Result<ClumpTemplate, RigidError> {
        check_members(centres, radii)?;
        check_positive("mass", props.mass)?;
        check_positive("volume", props.volume)?;
        check_finite("centroid", &props.centroid)?;
        let principal = props.principal()?;
        let inv = principal.axes.inverse();
        let offsets = centres.iter().map(|c| inv * (c - props.centroid)).collect();
        Ok(ClumpTemplate { properties: props, principal, offsets, radii: radii.to_vec() })
    }

    /// A body for this template, at rest: the centroid goes to world `position` [m] and the
    /// template's input-frame axes are turned by `rotation` (input-frame point `p` ends at
    /// `position + rotation * (p - centroid)`).
    pub fn body(&self, position: Vector3<f64>, rotation: UnitQuaternion<f64>) -> Result<RigidBody, RigidError> {
        let mut b = RigidBody::new(self.properties.mass, self.principal.moments, position)?;
        b.orientation = rotation * self.principal.axes;
        Ok(b)
    }
}

/// A rigid clump of spheres: a body and its members' current world kinematics.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct Clump {
    /// The rigid body carrying the members.
    pub body: RigidBody,
    /// Member centres relative to the body centre, body frame [m].
    offsets: Vec<Vector3<f64>>,
    /// Member radii [m].
    radii: Vec<f64>,
    /// Member centres, world frame [m] (after [`update_members`](Self::update_members)).
    positions: Vec<Vector3<f64>>,
    /// Member velocities `v + omega x r`, world frame [m/s].
    velocities: Vec<Vector3<f64>>,
}

impl Clump {
    /// A clump of `template` with its centroid at `position` [m], input frame turned by
    /// `rotation`; members are already updated.
    pub fn new(
        template: &ClumpTemplate,
        position: Vector3<f64>,
        rotation: UnitQuaternion<f64>,
    ) -> Result<Clump, RigidError> {
        let body = template.body(position, rotation)?;
        let n = template.offsets.len();
        let mut c = Clump {
            body,
            offsets: template.offsets.clone(),
            radii: template.radii.clone(),
            positions: vec![Vector3::zeros(); n],
            velocities: vec![Vector3::zeros(); n],
        };
        c.update_members();
        Ok(c)
    }

    /// Recompute member world positions and velocities from the body state (no allocation).
    pub fn update_members(&mut self) {
        let omega = self.body.angular_velocity();
        for ((p, v), o) in self.positions.iter_mut().zip(&mut self.velocities).zip(&self.offsets) {
            let r = self.body.orientation * o;
            *p = self.body.position + r;
            *v = self.body.velocity + omega.cross(&r);
        }
    }

    /// Number of member spheres.
    pub fn len(&self) -> usize {
        self.radii.len()
    }

    /// True when the clump has no members (never, for a clump built from a template).
    pub fn is_empty(&self) -> bool {
        self.radii.is_empty()
    }

    /// Member radii [m].
    pub fn radii(&self) -> &[f64] {
        &self.radii
    }

    /// Member centre offsets, body frame [m].
    pub fn offsets(&self) -> &[Vector3<f64>] {
        &self.offsets
    }

    /// Member centres, world frame [m].
    pub fn positions(&self) -> &[Vector3<f64>] {
        &self.positions
    }

    /// Member velocities, world frame [m/s].
    pub fn velocities(&self) -> &[Vector3<f64>] {
        &self.velocities
    }

    /// Add members' contact loads to the body, in member order: see [`sum_member_loads`].
    pub fn add_member_loads(&mut self, forces: &[Vector3<f64>], moments: &[Vector3<f64>]) {
        let (f, t) = sum_member_loads(&self.body.position, &self.positions, forces, moments);
        self.body.force += f;
        self.body.torque += t;
    }
}

/// Resultant force [N] and torque about `centre` [N m] of member loads: member i carries
/// force `forces[i]` [N] through its centre `positions[i]` [m] plus a moment `moments[i]`
/// [N m] about its own centre (e.g. `(contact_point - member_centre) x F` summed over its
/// contacts). `moments` may be empty. Summed serially in index order (deterministic).
pub fn sum_member_loads(
    centre: &Vector3<f64>,
    positions: &[Vector3<f64>],
    forces: &[Vector3<f64>],
    moments: &[Vector3<f64>],
) -> (Vector3<f64>, Vector3<f64>) {
    let mut f = Vector3::zeros();
    let mut t = Vector3::zeros();
    for (i, (p, fi)) in positions.iter().zip(forces).enumerate() {
        f += fi;
        t += (p - centre).cross(fi);
        if let Some(m) = moments.get(i) {
            t += m;
        }
    }
    (f, t)
}
