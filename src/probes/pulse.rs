//! The shape of a sampled force pulse: its width at half the peak and its impulse, the
//! measures Fig. 11 of the paper gives for the first impact peak P1 (about 10 ms long).

/// Width of the pulse at half its peak [s]: the time around the largest sample during which
/// the signal stays at or above half of it, with the two crossings placed by linear
/// interpolation between samples. Later peaks that rise above half again are not counted:
/// this is the width of the peak itself. Zero for fewer than two samples or a peak of zero.
///
/// `time` [s] and `value` (any unit) are the samples, `time` increasing.
pub fn half_peak_width(time: &[f64], value: &[f64]) -> f64 {
    let n = time.len().min(value.len());
    if n < 2 {
        return 0.0;
    }
    let (peak_at, peak) =
        value[..n].iter().copied().enumerate().fold((0, f64::MIN), |b, (i, v)| if v > b.1 { (i, v) } else { b });
    if peak <= 0.0 {
        return 0.0;
    }
    let half = 0.5 * peak;
    // The crossing between samples a and b (value[a] >= half > value[b], or the reverse).
    let cross = |a: usize, b: usize| {
        let (va, vb) = (value[a], value[b]);
        time[a] + (time[b] - time[a]) * (va - half) / (va - vb)
    };
    let mut lo = peak_at;
    while lo > 0 && value[lo - 1] >= half {
        lo -= 1;
    }
    let start = if lo == 0 { time[0] } else { cross(lo, lo - 1) };
    let mut hi = peak_at;
    while hi + 1 < n && value[hi + 1] >= half {
        hi += 1;
    }
    let end = if hi + 1 == n { time[n - 1] } else { cross(hi, hi + 1) };
    end - start
}

/// Time integral of the samples by the trapezoidal rule, starting from `(t0, v0)` [s, unit s]
/// (the instant of release and the value then, before the first sample).
pub fn impulse(t0: f64, v0: f64, time: &[f64], value: &[f64]) -> f64 {
    let (mut t_prev, mut v_prev, mut sum) = (t0, v0, 0.0);
    for (&t, &v) in time.iter().zip(value) {
        sum += 0.5 * (v + v_prev) * (t - t_prev);
        (t_prev, v_prev) = (t, v);
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn sampled(duration: f64, n: usize, f: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..=n).map(|i| duration * i as f64 / n as f64).collect();
        let v = t.iter().map(|&x| f(x)).collect();
        (t, v)
    }

    /// A half-sine of length T is at or above half its peak for 2T/3 (sin >= 1/2 on
    /// [pi/6, 5 pi/6]), and its impulse is 2 F T / pi.
    #[test]
    fn half_sine_width_and_impulse() {
        let (tp, f) = (0.01, 2.0e5);
        let (t, v) = sampled(0.03, 3000, |x| if x < tp { f * (PI * x / tp).sin() } else { 0.0 });
        let w = half_peak_width(&t, &v);
        assert!((w - 2.0 * tp / 3.0).abs() < 1e-6, "width {w} s");
        let j = impulse(0.0, 0.0, &t, &v);
        assert!((j - 2.0 * f * tp / PI).abs() < 1e-4 * j, "impulse {j} N s");
    }

    /// A triangle of base T and height h is at or above a level L for T (1 - L / h); with L
    /// half the largest sample p (not the apex, between samples here) that is T (1 - p / 2h),
    /// exact since the flanks are straight. A later, lower second peak that rises above half
    /// again is not part of the first's width.
    #[test]
    fn triangle_width_ignores_a_later_peak() {
        let tri = |x: f64, a: f64, b: f64, h: f64| {
            let m = 0.5 * (a + b);
            if x <= a || x >= b {
                0.0
            } else if x < m {
                h * (x - a) / (m - a)
            } else {
                h * (b - x) / (b - m)
            }
        };
        let (t, v) = sampled(0.05, 997, |x| tri(x, 0.0013, 0.0113, 247.0) + tri(x, 0.02, 0.04, 160.0));
        let w = half_peak_width(&t, &v);
        let p = v.iter().copied().fold(0.0, f64::max);
        assert!(p < 247.0 && p > 246.0, "the apex falls between samples: {p}");
        let expect = 0.01 * (1.0 - p / (2.0 * 247.0));
        assert!((w - expect).abs() < 1e-12, "width {w} s, expected {expect} s");
    }

    #[test]
    fn degenerate_signals_have_no_width() {
        assert_eq!(half_peak_width(&[0.0], &[1.0]), 0.0);
        assert_eq!(half_peak_width(&[0.0, 1.0], &[0.0, 0.0]), 0.0);
        // A signal at its peak throughout spans the whole record.
        assert_eq!(half_peak_width(&[0.0, 1.0, 2.0], &[3.0, 3.0, 3.0]), 2.0);
    }
}
