//! Tests of the low-pass Butterworth filter of `impact::probes::filter` against analytic
//! results: the Butterworth magnitude, -3 dB at the cutoff, unit DC gain, the DC group delay,
//! zero phase of the forward-backward variant, stability near Nyquist, design errors.

use impact::probes::{Butterworth, FilterError};
use std::f64::consts::PI;

/// Steady-state amplitude of the filter's response to a unit sinusoid of `f` [Hz] sampled at
/// `fs` [Hz]: filter `seconds` of signal, then least-squares fit `a sin + b cos` over the last
/// half (transients of a 1 kHz Butterworth die out within milliseconds).
fn measured_gain(filter: &Butterworth, f: f64, fs: f64, seconds: f64) -> f64 {
    let n = (seconds * fs) as usize;
    let w = 2.0 * PI * f / fs;
    let x: Vec<f64> = (0..n).map(|i| (w * i as f64).sin()).collect();
    let y = filter.filter(&x);
    let (mut ss, mut cc, mut sc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (i, &v) in y.iter().enumerate().skip(n / 2) {
        let (s, c) = (w * i as f64).sin_cos();
        ss += s * s;
        cc += c * c;
        sc += s * c;
        ys += v * s;
        yc += v * c;
    }
    let det = ss * cc - sc * sc;
    let a = (ys * cc - yc * sc) / det;
    let b = (yc * ss - ys * sc) / det;
    a.hypot(b)
}

/// Analog Butterworth magnitude, `1/sqrt(1 + (f/fc)^(2n))` (Butterworth 1930; any filter
/// design text, e.g. Oppenheim & Schafer, Discrete-Time Signal Processing, sec. 7.2).
fn analog_gain(f: f64, fc: f64, order: i32) -> f64 {
    1.0 / (1.0 + (f / fc).powi(2 * order)).sqrt()
}

/// |H(f)| of the 4th-order filter matches the analog Butterworth curve within 1% where the
/// bilinear warping is negligible (fs = 200 fc; at 3 fc it moves |H| by 0.3%), at seven
/// frequencies from 0.1 fc to 3 fc.
#[test]
fn magnitude_matches_the_analog_butterworth_curve() {
    let (fc, fs) = (1000.0, 200_000.0);
    let bw = Butterworth::lowpass(4, fc, fs).unwrap();
    for ratio in [0.1, 0.5, 0.8, 1.0, 1.25, 2.0, 3.0] {
        let f = ratio * fc;
        let got = measured_gain(&bw, f, fs, 0.2);
        let want = analog_gain(f, fc, 4);
        let rel = (got - want).abs() / want;
        assert!(rel < 0.01, "f = {f} Hz: |H| = {got:.6}, analog {want:.6}, error {:.3}%", rel * 100.0);
    }
}

/// At a lab-like rate (fs = 20 fc) the response follows the bilinear-warped Butterworth curve
/// `1/sqrt(1 + (tan(pi f/fs)/tan(pi fc/fs))^8)` within 1%, up to 4 fc (gain ~0.002).
#[test]
fn magnitude_matches_the_warped_curve_at_lab_sample_rate() {
    let (fc, fs) = (1000.0, 20_000.0);
    let bw = Butterworth::lowpass(4, fc, fs).unwrap();
    for ratio in [0.2, 0.7, 1.0, 1.5, 2.5, 4.0] {
        let f = ratio * fc;
        let got = measured_gain(&bw, f, fs, 0.5);
        let want = bw.magnitude(f);
        let rel = (got - want).abs() / want;
        assert!(rel < 0.01, "f = {f} Hz: |H| = {got:.6}, designed {want:.6}");
    }
}

/// -3 dB at the cutoff: |H(fc)| = 1/sqrt(2), i.e. -3.0103 dB, within 0.02 dB, for orders 1-6.
#[test]
fn minus_three_db_at_the_cutoff_for_every_order() {
    let (fc, fs) = (2000.0, 50_000.0);
    for order in 1..=6 {
        let bw = Butterworth::lowpass(order, fc, fs).unwrap();
        let db = 20.0 * measured_gain(&bw, fc, fs, 0.2).log10();
        assert!((db + 3.0103).abs() < 0.02, "order {order}: {db:.4} dB at the cutoff");
    }
}

/// Unit DC gain: a unit step settles at exactly 1 (each section's H(1) = 1), and the
/// zero-phase variant returns a constant unchanged, edges included.
#[test]
fn unit_dc_gain() {
    let bw = Butterworth::lowpass(4, 500.0, 20_000.0).unwrap();
    for s in bw.sections() {
        assert!((s.dc_gain() - 1.0).abs() < 1e-12, "section DC gain {}", s.dc_gain());
    }
    let y = bw.filter(&vec![1.0; 4000]);
    assert!((y[3999] - 1.0).abs() < 1e-9, "step settles at {}", y[3999]);
    let z = bw.filtfilt(&vec![-2.5; 300]);
    let worst = z.iter().map(|v| (v + 2.5).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-9, "filtfilt of a constant deviates by {worst}");
}

/// Centroid (first moment) of a pulse: the shift it undergoes through a filter is the filter's
/// group delay at DC (centroids add under convolution).
fn centroid(y: &[f64]) -> f64 {
    let area: f64 = y.iter().sum();
    y.iter().enumerate().map(|(i, v)| i as f64 * v).sum::<f64>() / area
}

/// The causal filter delays a pulse by the DC group delay of the bilinear-mapped Butterworth,
/// `1 / (2 tan(pi fc/fs) sin(pi/(2n)))` samples (analog: `1/(2 pi fc sin(pi/2n))` s), within
/// 0.5%; the forward-backward filter shifts it by less than 1e-6 samples and keeps it symmetric.
#[test]
fn zero_phase_variant_has_no_lag_on_a_symmetric_pulse() {
    let (fc, fs) = (1000.0, 20_000.0);
    let bw = Butterworth::lowpass(4, fc, fs).unwrap();
    let n = 2001;
    let mid = 1000.0;
    let sigma = 40.0; // samples: a pulse of 2 ms, mostly below the cutoff
    let x: Vec<f64> = (0..n).map(|i| (-((i as f64 - mid) / sigma).powi(2) / 2.0).exp()).collect();

    let delay_want = 1.0 / (2.0 * (PI * fc / fs).tan() * (PI / 8.0).sin());
    let causal = bw.filter(&x);
    let delay = centroid(&causal) - centroid(&x);
    assert!((delay - delay_want).abs() / delay_want < 0.005, "causal delay {delay:.4} samples, want {delay_want:.4}");

    let zp = bw.filtfilt(&x);
    let shift = centroid(&zp) - centroid(&x);
    assert!(shift.abs() < 1e-6, "zero-phase shift {shift:e} samples");
    let peak = zp.iter().cloned().fold(f64::MIN, f64::max);
    let asym = (1..500).map(|k| (zp[1000 + k] - zp[1000 - k]).abs()).fold(0.0, f64::max);
    assert!(asym < 1e-9 * peak, "zero-phase output not symmetric: {asym:e}");
    let at = zp.iter().position(|&v| v == peak).unwrap();
    assert_eq!(at, 1000, "zero-phase peak moved");
}

/// Zero-phase magnitude is |H|^2: a sinusoid at the cutoff comes out at 1/2 (-6.02 dB), within 1%.
#[test]
fn zero_phase_variant_squares_the_magnitude() {
    let (fc, fs) = (1000.0, 20_000.0);
    let bw = Butterworth::lowpass(4, fc, fs).unwrap();
    let w = 2.0 * PI * fc / fs;
    let x: Vec<f64> = (0..20_000).map(|i| (w * i as f64).sin()).collect();
    let y = bw.filtfilt(&x);
    let amp = y[5000..15000].iter().map(|v| v.abs()).fold(0.0, f64::max);
    assert!((amp - 0.5).abs() < 0.005, "zero-phase gain at the cutoff {amp}");
}

/// Cutoffs close to Nyquist (0.45, 0.49, 0.499 fs) give stable sections (poles inside the unit
/// circle: |a2| < 1, |a1| < 1 + a2), a decaying impulse response and still unit DC gain and
/// -3 dB at the cutoff (designed curve).
#[test]
fn stable_close_to_nyquist() {
    let fs = 20_000.0;
    for frac in [0.45, 0.49, 0.499] {
        let fc = frac * fs;
        let bw = Butterworth::lowpass(4, fc, fs).unwrap();
        assert!(bw.sections().iter().all(|s| s.is_stable()), "unstable at fc = {fc}");
        let mut impulse = vec![0.0; 20_000];
        impulse[0] = 1.0;
        let h = bw.filter(&impulse);
        assert!(h.iter().all(|v| v.is_finite()));
        let tail = h[10_000..].iter().map(|v| v.abs()).fold(0.0, f64::max);
        assert!(tail < 1e-12, "fc = {fc}: impulse response tail {tail:e}");
        let dc: f64 = h.iter().sum();
        assert!((dc - 1.0).abs() < 1e-9, "fc = {fc}: DC gain {dc}");
        assert!((bw.magnitude(fc) - 0.5f64.sqrt()).abs() < 1e-12);
    }
}

/// The streaming filter gives bitwise the same samples as the batch one, and reset restarts it.
#[test]
fn streaming_matches_batch() {
    let bw = Butterworth::lowpass(4, 1500.0, 20_000.0).unwrap();
    let x: Vec<f64> = (0..1000).map(|i| ((i * 7919) % 113) as f64 - 56.0).collect();
    let batch = bw.filter(&x);
    let mut s = bw.stream();
    let streamed: Vec<f64> = x.iter().map(|&v| s.push(v)).collect();
    assert_eq!(batch, streamed);
    s.reset();
    assert_eq!(s.push(x[0]), batch[0]);
}

/// Cutoffs at or above Nyquist, non-positive or non-finite parameters and bad orders are errors
/// naming the offending value, never a panic.
#[test]
fn design_errors() {
    let e = Butterworth::lowpass(4, 10_000.0, 20_000.0).unwrap_err();
    assert!(matches!(e, FilterError::AboveNyquist { .. }), "{e:?}");
    let msg = e.to_string();
    assert!(msg.contains("10000") && msg.contains("Nyquist"), "{msg}");
    assert!(matches!(Butterworth::lowpass(4, 15_000.0, 20_000.0), Err(FilterError::AboveNyquist { .. })));
    assert!(matches!(Butterworth::lowpass(4, 0.0, 20_000.0), Err(FilterError::Cutoff { .. })));
    assert!(matches!(Butterworth::lowpass(4, f64::NAN, 20_000.0), Err(FilterError::Cutoff { .. })));
    assert!(matches!(Butterworth::lowpass(4, 100.0, -1.0), Err(FilterError::SampleRate { .. })));
    assert!(matches!(Butterworth::lowpass(4, 100.0, f64::INFINITY), Err(FilterError::SampleRate { .. })));
    assert!(matches!(Butterworth::lowpass(0, 100.0, 1000.0), Err(FilterError::Order { order: 0 })));
    assert!(matches!(Butterworth::lowpass(17, 100.0, 1000.0), Err(FilterError::Order { order: 17 })));
    // Degenerate inputs are fine: nothing in, nothing out; one sample passes.
    let bw = Butterworth::lowpass(4, 100.0, 1000.0).unwrap();
    assert!(bw.filtfilt(&[]).is_empty());
    let one = bw.filtfilt(&[3.0]);
    assert!(one.len() == 1 && (one[0] - 3.0).abs() < 1e-12, "{one:?}");
}
