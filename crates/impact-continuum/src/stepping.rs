//! The checked explicit step and the sub-cycled advance shared by the zone model and the
//! membrane: both integrate with central differences under their own stable step.

use crate::error::{ContinuumError, ContinuumResult};

/// What a solver provides for [`step_checked`] and [`advance_substeps`].
pub(crate) trait ExplicitSolver {
    /// Largest stable step [s].
    fn stable_step(&self) -> f64;
    /// One step of `dt` [s] without the stability check.
    fn step_unchecked(&mut self, dt: f64) -> ContinuumResult<()>;
    /// Drops the applied (coupling) forces once they have acted.
    fn clear_applied(&mut self);
}

/// One step of `dt` [s], refused if `dt` exceeds the stable step by more than 1e-9
/// relative; applied forces are cleared afterwards.
pub(crate) fn step_checked<S: ExplicitSolver>(s: &mut S, dt: f64) -> ContinuumResult<()> {
    let stable = s.stable_step();
    if !(dt > 0.0) || dt > stable * (1.0 + 1e-9) {
        return Err(ContinuumError::UnstableStep { dt, stable });
    }
    s.step_unchecked(dt)?;
    s.clear_applied();
    Ok(())
}

/// Advances by `dt` [s] in equal sub-steps no larger than the stable step, holding the
/// applied forces over them (sub-cycling under a larger DEM step); returns the sub-steps.
pub(crate) fn advance_substeps<S: ExplicitSolver>(s: &mut S, dt: f64) -> ContinuumResult<usize> {
    let stable = s.stable_step();
    if !(dt > 0.0) {
        return Err(ContinuumError::UnstableStep { dt, stable });
    }
    let n = (dt / stable).ceil().max(1.0) as usize;
    let h = dt / n as f64;
    for _ in 0..n {
        s.step_unchecked(h)?;
    }
    s.clear_applied();
    Ok(n)
}

/// The steps and their length [s] that cover `dt` [s] at the stable step `stable` [s]: one
/// when `dt` fits (within 1e-9 relative), else the fewest equal ones that fit.
pub(crate) fn fitted_split(dt: f64, stable: f64) -> (usize, f64) {
    let n = if dt <= stable * (1.0 + 1e-9) { 1 } else { (dt / stable).ceil().max(1.0) as usize };
    (n, if n == 1 { dt } else { dt / n as f64 })
}

/// Advances by `dt` [s]: one step when `dt` fits the stable step (within 1e-9 relative, so
/// round-off in a caller's clock never forces two half steps), else equal sub-steps as
/// [`advance_substeps`]; the stable step is computed once (on a large-strain solver it is a
/// pass over every element). Returns the number of steps taken.
pub(crate) fn advance_fitted<S: ExplicitSolver>(s: &mut S, dt: f64) -> ContinuumResult<usize> {
    let stable = s.stable_step();
    if !(dt > 0.0) {
        return Err(ContinuumError::UnstableStep { dt, stable });
    }
    let (n, h) = fitted_split(dt, stable);
    for _ in 0..n {
        s.step_unchecked(h)?;
    }
    s.clear_applied();
    Ok(n)
}
