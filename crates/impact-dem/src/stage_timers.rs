//! Optional stage timers of `World::step` (cargo feature `stage-timers`, off by default: then
//! every function here is an empty inline wrapper). With it, each per-sphere pass block and
//! each pair task records its thread's CPU time, so the two-thread step's critical path (per
//! stage the slower of the two halves, plus the calling thread's time outside them) can be
//! read on a host shared with other jobs, where wall-clock rates are noise.

#[cfg(feature = "stage-timers")]
mod on {
    use std::cell::Cell;
    use std::sync::atomic::{AtomicU64, Ordering::Relaxed};

    /// Stages with two halves (drift, pair tasks, load sum, final kick).
    pub const STAGES: usize = 4;
    const NAMES: [&str; STAGES] = ["drift", "pairs", "sum", "final"];

    #[repr(C)]
    #[derive(serde::Serialize, serde::Deserialize)]
    struct Timespec {
        s: i64,
        ns: i64,
    }
    unsafe extern "C" {
        fn clock_gettime(clock: i32, t: *mut Timespec) -> i32;
    }
    /// Linux `CLOCK_THREAD_CPUTIME_ID`.
    const THREAD_CPU: i32 = 3;

    /// CPU time of the calling thread [ns].
    fn thread_cpu() -> u64 {
        let mut t = Timespec { s: 0, ns: 0 };
        // SAFETY: `t` is a valid out pointer; the clock id is Linux's thread CPU clock.
        unsafe { clock_gettime(THREAD_CPU, &mut t) };
        t.s as u64 * 1_000_000_000 + t.ns as u64
    }

    thread_local! {
        static STEPPING: Cell<bool> = const { Cell::new(false) };
        static STEP_START: Cell<u64> = const { Cell::new(0) };
    }
    static HALF: [AtomicU64; 2] = [const { AtomicU64::new(0) }; 2];
    static ON_STEPPING: AtomicU64 = AtomicU64::new(0);
    static CRIT: [AtomicU64; STAGES] = [const { AtomicU64::new(0) }; STAGES];
    static SUM: [AtomicU64; STAGES] = [const { AtomicU64::new(0) }; STAGES];
    static SERIAL: AtomicU64 = AtomicU64::new(0);

    pub fn block<R>(first: bool, f: impl FnOnce() -> R) -> R {
        let t = thread_cpu();
        let r = f();
        let d = thread_cpu() - t;
        HALF[!first as usize].fetch_add(d, Relaxed);
        if STEPPING.with(|s| s.get()) {
            ON_STEPPING.fetch_add(d, Relaxed);
        }
        r
    }

    pub fn stage(k: usize) {
        let (a, b) = (HALF[0].swap(0, Relaxed), HALF[1].swap(0, Relaxed));
        CRIT[k].fetch_add(a.max(b), Relaxed);
        SUM[k].fetch_add(a + b, Relaxed);
    }

    pub fn step_begin() {
        STEPPING.with(|s| s.set(true));
        STEP_START.with(|t| t.set(thread_cpu()));
    }

    pub fn step_end() {
        let d = thread_cpu() - STEP_START.with(|t| t.get());
        let inside = ON_STEPPING.swap(0, Relaxed);
        SERIAL.fetch_add(d.saturating_sub(inside), Relaxed);
    }

    pub fn report() -> Option<String> {
        let sec = |a: &AtomicU64| a.load(Relaxed) as f64 * 1e-9;
        let mut s = String::new();
        let (mut path, mut total) = (sec(&SERIAL), sec(&SERIAL));
        for k in 0..STAGES {
            path += sec(&CRIT[k]);
            total += sec(&SUM[k]);
            s += &format!("{} {:.3} of {:.3} s, ", NAMES[k], sec(&CRIT[k]), sec(&SUM[k]));
        }
        s += &format!("outside {:.3} s; critical path {path:.3} s (two threads), CPU {total:.3} s", sec(&SERIAL));
        Some(s)
    }
}

/// Runs one half of a stage (`first`: the calling thread's half) and, with the feature,
/// adds its thread CPU time to that half.
#[inline(always)]
pub(crate) fn block<R>(first: bool, f: impl FnOnce() -> R) -> R {
    #[cfg(feature = "stage-timers")]
    return on::block(first, f);
    #[cfg(not(feature = "stage-timers"))]
    {
        let _ = first;
        f()
    }
}

/// Closes stage `k`: the slower half goes to its critical path, both to its CPU total.
#[inline(always)]
pub(crate) fn stage(k: usize) {
    #[cfg(feature = "stage-timers")]
    on::stage(k);
    let _ = k;
}

/// The calling thread starts a step.
#[inline(always)]
pub(crate) fn step_begin() {
    #[cfg(feature = "stage-timers")]
    on::step_begin();
}

/// The calling thread ends a step: its CPU time outside the halves is the serial part
/// (rebuilds, wall loads, waits for the other half, fork-join overhead).
#[inline(always)]
pub(crate) fn step_end() {
    #[cfg(feature = "stage-timers")]
    on::step_end();
}

/// Totals so far: per stage its critical path "of" its CPU time, the calling thread's time
/// outside the halves, the critical path (meaningful for two threads: with one, the step
/// costs the CPU total) and the CPU total (None without the feature).
pub fn report() -> Option<String> {
    #[cfg(feature = "stage-timers")]
    return on::report();
    #[cfg(not(feature = "stage-timers"))]
    None
}
