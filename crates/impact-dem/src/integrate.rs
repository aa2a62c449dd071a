//! Time integration of free spheres: velocity Verlet in the LAMMPS/LIGGGHTS split (half kick +
//! drift before the forces, half kick after), equivalent to PFC's central differences (the
//! forces see the half-step velocity), with PFC local damping applied per degree of freedom.
//! The same passes detect non-finite state and spheres outside the domain.

use rayon::prelude::*;

use crate::Vec3;
use crate::bodies::MemberPlacer;
use crate::forces::Hot;
use crate::spheres::{NO_BODY, SphereSet};

/// sign(x) with sign(0) = 0 (so a sphere or a body's DOF at rest gets no damping, and -0.0
/// never matters); PFC local damping of free spheres here and of rigid bodies (`rigid`).
#[inline(always)]
pub(crate) fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Outputs of the first half kick.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy)]
pub(crate) struct DriftOutcome {
    /// Largest squared displacement of a sphere since the last rebuild [m^2].
    pub max_disp2: f64,
    /// First sphere with a non-finite position or velocity (usize::MAX if none).
    pub first_nonfinite: usize,
    /// First sphere outside the domain (usize::MAX if none).
    pub first_outside: usize,
}

impl DriftOutcome {
    fn merge(a: Self, b: Self) -> Self {
        Self {
            max_disp2: a.max_disp2.max(b.max_disp2),
            first_nonfinite: a.first_nonfinite.min(b.first_nonfinite),
            first_outside: a.first_outside.min(b.first_outside),
        }
    }
    const NONE: Self = Self { max_disp2: 0.0, first_nonfinite: usize::MAX, first_outside: usize::MAX };
}

/// Spheres per parallel block: one block per thread (at least 512 spheres), the first to
/// the calling thread, so with two threads each core keeps working on the same half of the
/// spheres in every pass (and in the pair partition that starts with them). Any blocking
/// gives the same results: every sphere is updated alone and the block outcomes are merged
/// with order-independent min/max.
pub(crate) fn block_len(n: usize) -> usize {
    n.div_ceil(rayon::current_num_threads()).max(512)
}

/// NaN if any component of `a` or `b` is not finite, else +-0 (x * 0 is NaN only for
/// non-finite x): one branch for six checks.
#[inline(always)]
fn nonfinite_probe(a: &Vec3, b: &Vec3) -> f64 {
    (a.x * 0.0 + a.y * 0.0) + (a.z * 0.0 + b.x * 0.0) + (b.y * 0.0 + b.z * 0.0)
}

/// v += dt/2 (F + F_damp)/m ; x += v dt (free spheres only); members are placed at their
/// bodies' new state by `placer` in the same pass. When `step.energy`, writes each free
/// sphere's gravity work m g . dx into `gwork` [J] (a slot per sphere either way; members'
/// slots are not written: the ledger adds free spheres' terms only). `domain` = (min, max)
/// corners [m]. `damped` = some sphere has local damping (else the
/// damping terms are zero and not read). Also writes every sphere's hot record (position,
/// radius, velocities) for the force stage.
pub(crate) fn kick_drift(
    s: &mut SphereSet,
    step: DriftStep,
    placer: MemberPlacer<'_>,
    gwork: &mut [f64],
    hot: &mut [Hot],
) -> DriftOutcome {
    match (step.damped, step.energy) {
        (true, true) => kick_drift_blocks::<true, true>(s, step, placer, gwork, hot),
        (true, false) => kick_drift_blocks::<true, false>(s, step, placer, gwork, hot),
        (false, true) => kick_drift_blocks::<false, true>(s, step, placer, gwork, hot),
        (false, false) => kick_drift_blocks::<false, false>(s, step, placer, gwork, hot),
    }
}

/// Per-step inputs of the drift.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy)]
pub(crate) struct DriftStep {
    /// Time step [s].
    pub dt: f64,
    /// Gravity [m/s^2].
    pub gravity: Vec3,
    /// Domain (min, max) corners [m].
    pub domain: Option<(Vec3, Vec3)>,
    /// Some sphere has local damping.
    pub damped: bool,
    /// Write each sphere's gravity work (energy tracking).
    pub energy: bool,
}

fn kick_drift_blocks<const DAMPED: bool, const ENERGY: bool>(
    s: &mut SphereSet,
    step: DriftStep,
    placer: MemberPlacer<'_>,
    gwork: &mut [f64],
    hot: &mut [Hot],
) -> DriftOutcome {
    let DriftStep { dt, gravity, domain, .. } = step;
    let half = 0.5 * dt;
    let n_all = s.len();
    let block = block_len(n_all);
    let SphereSet {
        pos,
        vel,
        omega,
        force,
        torque,
        damp_force,
        damp_torque,
        inv_mass,
        inv_inertia,
        mass,
        body,
        member,
        pos_at_rebuild,
        radius,
        ..
    } = s;
    let (force, torque, damp_force, damp_torque) = (&*force, &*torque, &*damp_force, &*damp_torque);
    let (inv_mass, inv_inertia, body, pos_at_rebuild) = (&*inv_mass, &*inv_inertia, &*body, &*pos_at_rebuild);
    let (radius, mass, member) = (&*radius, &*mass, &*member);
    let blocks = pos.par_chunks_mut(block).zip(vel.par_chunks_mut(block)).zip(omega.par_chunks_mut(block));
    blocks
        .zip(hot.par_chunks_mut(block))
        .zip(gwork[..n_all].par_chunks_mut(block))
        .enumerate()
        .map(|(c, ((((xs, vs), ws), hs), gs))| {
            crate::stage_timers::block(c == 0, || {
                let o = c * block;
                let n = xs.len();
                let mut acc = DriftOutcome::NONE;
                let (f, t) = (&force[o..o + n], &torque[o..o + n]);
                let (im, ii, bd, x0) =
                    (&inv_mass[o..o + n], &inv_inertia[o..o + n], &body[o..o + n], &pos_at_rebuild[o..o + n]);
                let (ms, mb) = (&mass[o..o + n], &member[o..o + n]);
                let (vs, ws, hs) = (&mut vs[..n], &mut ws[..n], &mut hs[..n]);
                let mut probe = 0.0;
                let mut mx = [0.0f64; 4];
                for k in 0..n {
                    let x = &mut xs[k];
                    if bd[k] == NO_BODY {
                        // NOTE: without damping the terms are +0.0, exactly what is stored then.
                        let (df, dtq) = if DAMPED {
                            (damp_force[o + k], damp_torque[o + k])
                        } else {
                            (Vec3::zeros(), Vec3::zeros())
                        };
                        vs[k] += (f[k] + df) * (half * im[k]);
                        ws[k] += (t[k] + dtq) * (half * ii[k]);
                        *x += vs[k] * dt;
                        if ENERGY {
                            gs[k] = ms[k] * gravity.dot(&vs[k]) * dt;
                        }
                    } else if let Some(m) = placer.place(bd[k], mb[k]) {
                        (*x, vs[k], ws[k]) = (m.pos, m.vel, m.spin);
                    }
                    hs[k] = Hot::new(*x, radius[o + k], vs[k], ws[k]);
                    // Body members are moved by their body; their displacement still counts.
                    let d = *x - x0[k];
                    let d2 = d.dot(&d);
                    // Four running maxima: no loop-carried max chain (max is order-free).
                    mx[k & 3] = mx[k & 3].max(d2);
                    // A non-finite velocity or position shows here as a non-finite d2.
                    probe += d2 * 0.0;
                }
                acc.max_disp2 = mx[0].max(mx[1]).max(mx[2].max(mx[3]));
                if probe.is_nan() {
                    for (k, x) in xs.iter().enumerate() {
                        let d = *x - x0[k];
                        if !d.dot(&d).is_finite() {
                            acc.first_nonfinite = o + k;
                            break;
                        }
                    }
                }
                if let Some((lo, hi)) = domain {
                    for (k, x) in xs.iter().enumerate() {
                        if x.x < lo.x || x.y < lo.y || x.z < lo.z || x.x > hi.x || x.y > hi.y || x.z > hi.z {
                            acc.first_outside = o + k;
                            break;
                        }
                    }
                }
                acc
            })
        })
        .reduce(|| DriftOutcome::NONE, DriftOutcome::merge)
}

/// Local damping from the current (half-step) velocity, then v += dt/2 (F + F_damp)/m.
/// `alpha` is each sphere's local damping coefficient. When `energy`, `ldamp` (a slot per
/// sphere either way) receives each free sphere's energy removed by local damping this step
/// [J] in the same pass (members' slots are not written, as in `kick_drift`). Returns the first sphere with a non-finite force or moment (usize::MAX
/// if none).
pub(crate) fn kick_final(
    s: &mut SphereSet,
    dt: f64,
    alpha: &[f64],
    (any_damping, energy): (bool, bool),
    ldamp: &mut [f64],
) -> usize {
    match (any_damping, energy) {
        (true, true) => kick_final_blocks::<true, true>(s, dt, alpha, ldamp),
        (true, false) => kick_final_blocks::<true, false>(s, dt, alpha, ldamp),
        (false, true) => kick_final_blocks::<false, true>(s, dt, alpha, ldamp),
        (false, false) => kick_final_blocks::<false, false>(s, dt, alpha, ldamp),
    }
}

fn kick_final_blocks<const DAMPED: bool, const ENERGY: bool>(
    s: &mut SphereSet,
    dt: f64,
    alpha: &[f64],
    ldamp: &mut [f64],
) -> usize {
    let half = 0.5 * dt;
    let n_all = s.len();
    let block = block_len(n_all);
    let SphereSet { vel, omega, force, torque, damp_force, damp_torque, inv_mass, inv_inertia, body, .. } = s;
    let (force, torque, inv_mass, inv_inertia, body) = (&*force, &*torque, &*inv_mass, &*inv_inertia, &*body);
    vel.par_chunks_mut(block)
        .zip(omega.par_chunks_mut(block))
        .zip(damp_force.par_chunks_mut(block).zip(damp_torque.par_chunks_mut(block)))
        .zip(ldamp[..n_all].par_chunks_mut(block))
        .enumerate()
        .map(|(c, (((vs, ws), (dfs, dts)), ls))| {
            crate::stage_timers::block(c == 0, || {
                let o = c * block;
                let n = vs.len();
                let (f, t) = (&force[o..o + n], &torque[o..o + n]);
                let (im, ii, bd) = (&inv_mass[o..o + n], &inv_inertia[o..o + n], &body[o..o + n]);
                let (ws, dfs, dts, ls) = (&mut ws[..n], &mut dfs[..n], &mut dts[..n], &mut ls[..n]);
                let mut probe = 0.0;
                for k in 0..n {
                    probe += nonfinite_probe(&f[k], &t[k]);
                    if bd[k] == NO_BODY {
                        let (v, w) = (&mut vs[k], &mut ws[k]);
                        let (df, dtq) = if DAMPED {
                            let a = alpha[o + k];
                            let (f, t) = (&f[k], &t[k]);
                            dfs[k] = Vec3::new(
                                -a * f.x.abs() * sgn(v.x),
                                -a * f.y.abs() * sgn(v.y),
                                -a * f.z.abs() * sgn(v.z),
                            );
                            dts[k] = Vec3::new(
                                -a * t.x.abs() * sgn(w.x),
                                -a * t.y.abs() * sgn(w.y),
                                -a * t.z.abs() * sgn(w.z),
                            );
                            (dfs[k], dts[k])
                        } else {
                            // NOTE: never written without damping, so the stored terms are +0.0.
                            (Vec3::zeros(), Vec3::zeros())
                        };
                        *v += (f[k] + df) * (half * im[k]);
                        *w += (t[k] + dtq) * (half * ii[k]);
                        if ENERGY {
                            ls[k] = -(dfs[k].dot(v) + dts[k].dot(w)) * dt;
                        }
                    }
                }
                if probe.is_nan() {
                    for k in 0..n {
                        if nonfinite_probe(&f[k], &t[k]).is_nan() {
                            return o + k;
                        }
                    }
                }
                usize::MAX
            })
        })
        .reduce(|| usize::MAX, usize::min)
}
