//! Instruction-set choice of the hot loops: the same Rust code compiled for baseline x86-64
//! and, chosen once per process at run time, for AVX2. Rust never contracts a*b+c into an
//! FMA and AVX2 keeps IEEE rounding, so both give bitwise-identical results (a test checks);
//! the choice is global, so every thread of a run uses the same code.

use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};

/// Code path of the hot loops.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Isa {
    /// Baseline x86-64 (SSE2) or the target's default.
    Baseline,
    /// x86-64 with AVX2 (256-bit vectors, VEX encoding), no FMA.
    Avx2,
}

const UNSET: u8 = 0;
const BASELINE: u8 = 1;
const AVX2: u8 = 2;

static CHOICE: AtomicU8 = AtomicU8::new(UNSET);

fn avx2_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The path in use: AVX2 when the CPU has it, unless `IMPACT_DEM_ISA=baseline` or
/// `set_isa` said otherwise.
#[inline]
pub fn isa() -> Isa {
    match CHOICE.load(Ordering::Relaxed) {
        BASELINE => Isa::Baseline,
        AVX2 => Isa::Avx2,
        _ => {
            let want_baseline = std::env::var("IMPACT_DEM_ISA").is_ok_and(|v| v == "baseline");
            let pick = if !want_baseline && avx2_available() { AVX2 } else { BASELINE };
            CHOICE.store(pick, Ordering::Relaxed);
            if pick == AVX2 { Isa::Avx2 } else { Isa::Baseline }
        }
    }
}

/// Chooses the path (tests and A/B measurements); returns false, keeping the current
/// choice, if the CPU lacks it. Call it between steps, not while a step runs.
pub fn set_isa(choice: Isa) -> bool {
    let v = match choice {
        Isa::Baseline => BASELINE,
        Isa::Avx2 if avx2_available() => AVX2,
        Isa::Avx2 => return false,
    };
    CHOICE.store(v, Ordering::Relaxed);
    true
}

static REFERENCE_PAIRS: AtomicBool = AtomicBool::new(false);

/// Uses the one-pass, one-pair reference kernel for sphere-sphere contacts instead of the
/// touching-search + lane kernel (tests compare the two bit for bit). Call between steps.
#[doc(hidden)]
pub fn set_reference_pair_kernel(on: bool) {
    REFERENCE_PAIRS.store(on, Ordering::Relaxed);
}

#[inline]
pub(crate) fn reference_pair_kernel() -> bool {
    REFERENCE_PAIRS.load(Ordering::Relaxed)
}

/// Defines `$name` calling the `#[inline(always)]` body `$body` compiled for the chosen ISA:
/// an AVX2 copy (behind `is_x86_feature_detected`, via `isa()`) and the baseline copy.
macro_rules! dispatch {
    ($(#[$m:meta])* $vis:vis fn $name:ident $(<$($g:tt),*>)? ($($a:ident : $t:ty),* $(,)?) $(-> $r:ty)? => $body:path) => {
        $(#[$m])*
        $vis fn $name $(<$($g),*>)? ($($a: $t),*) $(-> $r)? {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2")]
                unsafe fn avx2 $(<$($g),*>)? ($($a: $t),*) $(-> $r)? { $body($($a),*) }
                if $crate::isa::isa() == $crate::isa::Isa::Avx2 {
                    // SAFETY: `isa()` returns Avx2 only when the CPU reports AVX2.
                    return unsafe { avx2($($a),*) };
                }
            }
            $body($($a),*)
        }
    };
}
pub(crate) use dispatch;
