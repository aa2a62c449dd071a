//! Gridpoints (nodes) as structure-of-arrays and their central-difference update, shared by the
//! hexahedral model and the membrane: damping, fixities, velocities at half steps, energy.

use crate::Vec3;
use nalgebra::Matrix3;
use rayon::prelude::*;

/// Nodal state, one entry per gridpoint.
#[derive(serde::Serialize, serde::Deserialize, Clone, Debug, Default)]
pub(crate) struct GridpointSet {
    /// Current position x(n) [m].
    pub position: Vec<Vec3>,
    /// Reference (initial) position [m].
    pub reference: Vec<Vec3>,
    /// Velocity v(n-1/2) before a step, v(n+1/2) after it [m/s].
    pub velocity: Vec<Vec3>,
    /// Lumped mass [kg].
    pub mass: Vec<f64>,
    /// Fixity per degree of freedom (fixed: velocity kept at its prescribed value).
    pub fixed: Vec<[bool; 3]>,
    /// Skew roller: unit direction along which the velocity is held at zero (zero: none).
    pub normal_fix: Vec<Vec3>,
    /// Forces applied for the current step (coupling, pressure) [N]; cleared after the step.
    pub applied: Vec<Vec3>,
    /// Internal (stress) force of the current step [N].
    pub internal: Vec<Vec3>,
    /// Quiet-boundary dashpot matrix per node (sum of A_a (rho Cp n n + rho Cs (I - n n)))
    /// [kg/s]; zero where there is none.
    pub dashpot: Vec<Matrix3<f64>>,
    /// Whether a node has a dashpot.
    pub has_dashpot: Vec<bool>,
    /// Unbalanced force of the last step, before damping [N].
    pub unbalanced: Vec<Vec3>,
    /// Last displacement increment x(n) - x(n-1) [m].
    pub disp_inc: Vec<Vec3>,
    /// Local damping coefficient per node [-].
    pub local_alpha: Vec<f64>,
    /// Mass-proportional damping coefficient per node [kg/s].
    pub mass_damping: Vec<f64>,
    /// Nodal damping dissipation (local + mass-proportional), accumulated per node [J].
    pub damped: Vec<f64>,
    prev_applied: Vec<Vec3>,
    prev_boundary: Vec<Vec3>,
    prev_viscous: Vec<Vec3>,
    prev_local: Vec<Vec3>,
    scratch: Vec<NodeUpdate>,
}

/// Per-node result of one update (computed in parallel, applied in node order).
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, Default)]
struct NodeUpdate {
    v: Vec3,
    dx: Vec3,
    boundary_total: Vec3,
    viscous: Vec3,
    local: Vec3,
    unbalanced: Vec3,
    kinetic: f64,
    w_applied: f64,
    w_gravity: f64,
    w_boundary: f64,
    d_viscous: f64,
    d_local: f64,
}

/// Energy sums of one nodal update [J].
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, Default)]
pub(crate) struct NodeEnergy {
    pub kinetic: f64,
    pub w_applied: f64,
    pub w_gravity: f64,
    pub w_boundary: f64,
    pub d_viscous: f64,
    pub d_local: f64,
}

impl GridpointSet {
    /// Nodes at `positions`, at rest, masses set later.
    pub fn new(positions: Vec<Vec3>) -> Self {
        let n = positions.len();
        let z = vec![Vec3::zeros(); n];
        GridpointSet {
            reference: positions.clone(),
            position: positions,
            velocity: z.clone(),
            mass: vec![0.0; n],
            fixed: vec![[false; 3]; n],
            normal_fix: z.clone(),
            applied: z.clone(),
            internal: z.clone(),
            dashpot: vec![Matrix3::zeros(); n],
            has_dashpot: vec![false; n],
            unbalanced: z.clone(),
            disp_inc: z.clone(),
            local_alpha: vec![0.0; n],
            mass_damping: vec![0.0; n],
            damped: vec![0.0; n],
            prev_applied: z.clone(),
            prev_boundary: z.clone(),
            prev_viscous: z.clone(),
            prev_local: z,
            scratch: Vec::with_capacity(n),
        }
    }

    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// Central-difference update with time step `dt` [s] and gravity `g` [m/s^2]: forces at
    /// time n (internal + applied + gravity, damping, dashpots), v(n+1/2), x(n+1); and
    /// the energy increments over the previous half step (trapezoidal force x disp_inc).
    pub fn integrate(&mut self, dt: f64, g: Vec3) -> NodeEnergy {
        let mut scratch = std::mem::take(&mut self.scratch);
        let this = &*self;
        (0..this.len()).into_par_iter().map(|i| this.update_node(i, dt, g)).collect_into_vec(&mut scratch);
        let mut e = NodeEnergy::default();
        // NOTE: serial apply in node order keeps the energy sums bitwise reproducible.
        for (i, u) in scratch.iter().enumerate() {
            self.velocity[i] = u.v;
            self.position[i] += u.dx;
            self.disp_inc[i] = u.dx;
            self.prev_applied[i] = self.applied[i];
            self.prev_boundary[i] = u.boundary_total;
            self.prev_viscous[i] = u.viscous;
            self.prev_local[i] = u.local;
            self.unbalanced[i] = u.unbalanced;
            e.kinetic += u.kinetic;
            e.w_applied += u.w_applied;
            e.w_gravity += u.w_gravity;
            e.w_boundary += u.w_boundary;
            e.d_viscous += u.d_viscous;
            e.d_local += u.d_local;
            self.damped[i] += u.d_viscous + u.d_local;
        }
        self.scratch = scratch;
        e
    }

    fn update_node(&self, i: usize, dt: f64, g: Vec3) -> NodeUpdate {
        let m = self.mass[i];
        let v0 = self.velocity[i];
        let grav = g * m;
        let fixed = self.fixed[i];
        let f = self.internal[i] + self.applied[i] + grav;
        let alpha = self.local_alpha[i];
        let mut viscous = -v0 * self.mass_damping[i];
        let mut local = Vec3::zeros();
        let mut total = Vec3::zeros();
        for d in 0..3 {
            if fixed[d] {
                viscous[d] = 0.0;
                continue;
            }
            let fu = f[d] + viscous[d];
            if alpha > 0.0 && v0[d] != 0.0 {
                local[d] = -alpha * fu.abs() * v0[d].signum();
            }
            total[d] = fu + local[d];
        }
        let mut v = v0;
        let mut dashpot_force = Vec3::zeros();
        if self.has_dashpot[i] && m > 0.0 {
            // NOTE: the dashpot acts on the mean of v(n-1/2) and v(n+1/2) (trapezoidal, so
            // unconditionally stable): (m + dt C / 2) v+ = (m - dt C / 2) v- + dt F.
            let mut c = self.dashpot[i];
            for d in 0..3 {
                if fixed[d] {
                    for k in 0..3 {
                        c[(d, k)] = 0.0;
                        c[(k, d)] = 0.0;
                    }
                }
            }
            let a = Matrix3::identity() * m + c * (0.5 * dt);
            let b = (Matrix3::identity() * m - c * (0.5 * dt)) * v0 + total * dt;
            if let Some(sol) = a.lu().solve(&b) {
                for d in 0..3 {
                    if !fixed[d] {
                        v[d] = sol[d];
                    }
                }
            }
            dashpot_force = -(c * (v0 + v)) * 0.5;
        } else if m > 0.0 {
            for d in 0..3 {
                if !fixed[d] {
                    v[d] += dt * total[d] / m;
                }
            }
        }
        let mut reaction = Vec3::zeros();
        for d in 0..3 {
            if fixed[d] {
                reaction[d] = -(f[d] + dashpot_force[d]);
            }
        }
        let nf = self.normal_fix[i];
        if nf != Vec3::zeros() && m > 0.0 {
            // Skew roller: remove the normal velocity; the reaction is the force that did it
            // (v(n-1/2) already has no normal component).
            let vn = v.dot(&nf);
            v -= nf * vn;
            reaction -= nf * (m * vn / dt);
        }
        let boundary_total = dashpot_force + reaction;
        let dx = v * dt;
        let old = self.disp_inc[i];
        NodeUpdate {
            v,
            dx,
            boundary_total,
            viscous,
            local,
            unbalanced: f + dashpot_force,
            kinetic: 0.5 * m * v0.dot(&v),
            w_applied: 0.5 * (self.prev_applied[i] + self.applied[i]).dot(&old),
            w_gravity: grav.dot(&old),
            w_boundary: 0.5 * (self.prev_boundary[i] + boundary_total).dot(&old),
            d_viscous: -0.5 * (self.prev_viscous[i] + viscous).dot(&old),
            d_local: -0.5 * (self.prev_local[i] + local).dot(&old),
        }
    }
}
