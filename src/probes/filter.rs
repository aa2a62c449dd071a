//! Low-pass Butterworth filter of sampled probe signals (the lab filters the impact force with a
//! 4th-order one): cascaded biquads from the bilinear transform with prewarping, causal and
//! zero-phase (forward-backward) variants.

use std::f64::consts::PI;

/// Highest supported order; beyond it single-precision-like coefficient sensitivity is not the
/// issue, but no probe needs it and the tests cover up to here.
pub const MAX_ORDER: usize = 16;

/// A filter that cannot be designed from the given parameters.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq, thiserror::Error)]
pub enum FilterError {
    #[error("Butterworth order must be between 1 and {MAX_ORDER}, got {order}")]
    Order { order: usize },
    #[error("sample rate must be a positive finite number of Hz, got {sample_rate_hz}")]
    SampleRate { sample_rate_hz: f64 },
    #[error("cutoff must be a positive finite number of Hz, got {cutoff_hz}")]
    Cutoff { cutoff_hz: f64 },
    #[error(
        "cutoff {cutoff_hz} Hz must be below the Nyquist frequency {nyquist_hz} Hz \
         (half the sample rate {sample_rate_hz} Hz); sample faster or lower the cutoff"
    )]
    AboveNyquist { cutoff_hz: f64, nyquist_hz: f64, sample_rate_hz: f64 },
}

/// One second-order (or first-order, when `b2 = a2 = 0`) section, normalised so `a0 = 1`:
/// `H(z) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2)`.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    pub b0: f64,
    pub b1: f64,
    pub b2: f64,
    pub a1: f64,
    pub a2: f64,
}

impl Biquad {
    /// Gain at zero frequency, `H(z = 1)`.
    pub fn dc_gain(&self) -> f64 {
        (self.b0 + self.b1 + self.b2) / (1.0 + self.a1 + self.a2)
    }

    /// Both poles strictly inside the unit circle (the stability triangle of a second-order
    /// denominator: |a2| < 1 and |a1| < 1 + a2).
    pub fn is_stable(&self) -> bool {
        self.a2.abs() < 1.0 && self.a1.abs() < 1.0 + self.a2
    }

    /// The transposed direct form II state that a constant input `u` holds at rest, so a
    /// signal starting at `u` produces no start-up transient.
    fn steady_state(&self, u: f64) -> [f64; 2] {
        let y = self.dc_gain() * u;
        [y - self.b0 * u, self.b2 * u - self.a2 * y]
    }

    /// One sample through the section (transposed direct form II: best numerical behaviour
    /// for floating point among the direct forms).
    #[inline]
    fn step(&self, x: f64, s: &mut [f64; 2]) -> f64 {
        let y = self.b0 * x + s[0];
        s[0] = self.b1 * x - self.a1 * y + s[1];
        s[1] = self.b2 * x - self.a2 * y;
        y
    }
}

/// A digital low-pass Butterworth filter: maximally flat pass band, `|H| = 1/sqrt(2)` (-3 dB)
/// exactly at the cutoff (prewarping puts the analog cutoff where the digital one must be).
/// The digital magnitude is `1/sqrt(1 + (tan(pi f/fs) / tan(pi fc/fs))^(2n))`, which is the
/// analog `1/sqrt(1 + (f/fc)^(2n))` for `f << fs`.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct Butterworth {
    order: usize,
    /// Cutoff (-3 dB) frequency [Hz].
    cutoff_hz: f64,
    /// Sample rate [Hz].
    sample_rate_hz: f64,
    sections: Vec<Biquad>,
}

impl Butterworth {
    /// Designs a low-pass filter of `order` (the lab's is 4) with its -3 dB point at
    /// `cutoff_hz` [Hz] for signals sampled at `sample_rate_hz` [Hz].
    pub fn lowpass(order: usize, cutoff_hz: f64, sample_rate_hz: f64) -> Result<Self, FilterError> {
        if order == 0 || order > MAX_ORDER {
            return Err(FilterError::Order { order });
        }
        if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
            return Err(FilterError::SampleRate { sample_rate_hz });
        }
        if !(cutoff_hz.is_finite() && cutoff_hz > 0.0) {
            return Err(FilterError::Cutoff { cutoff_hz });
        }
        let nyquist_hz = sample_rate_hz / 2.0;
        if cutoff_hz >= nyquist_hz {
            return Err(FilterError::AboveNyquist { cutoff_hz, nyquist_hz, sample_rate_hz });
        }
        // Prewarped analog cutoff, in units where the bilinear transform is s = (1 - z^-1)/(1 + z^-1).
        let k = (PI * cutoff_hz / sample_rate_hz).tan();
        let k2 = k * k;
        let mut sections = Vec::with_capacity(order.div_ceil(2));
        // Conjugate pole pairs of the normalised prototype: 1/(s^2 + s/Q + 1) with
        // 1/Q = 2 sin((2i+1) pi / (2n)).
        for i in 0..order / 2 {
            let inv_q = 2.0 * ((2 * i + 1) as f64 * PI / (2 * order) as f64).sin();
            let norm = 1.0 / (1.0 + k * inv_q + k2);
            let b0 = k2 * norm;
            sections.push(Biquad {
                b0,
                b1: 2.0 * b0,
                b2: b0,
                a1: 2.0 * (k2 - 1.0) * norm,
                a2: (1.0 - k * inv_q + k2) * norm,
            });
        }
        // Odd order: the real pole, 1/(s + 1).
        if order % 2 == 1 {
            let b0 = k / (1.0 + k);
            sections.push(Biquad { b0, b1: b0, b2: 0.0, a1: (k - 1.0) / (k + 1.0), a2: 0.0 });
        }
        Ok(Self { order, cutoff_hz, sample_rate_hz, sections })
    }

    /// The filter order.
    pub fn order(&self) -> usize {
        self.order
    }

    /// Cutoff (-3 dB) frequency [Hz].
    pub fn cutoff_hz(&self) -> f64 {
        self.cutoff_hz
    }

    /// Sample rate [Hz].
    pub fn sample_rate_hz(&self) -> f64 {
        self.sample_rate_hz
    }

    /// The cascaded sections, first applied first.
    pub fn sections(&self) -> &[Biquad] {
        &self.sections
    }

    /// The designed magnitude response at `f_hz` [Hz] (the bilinear-warped Butterworth curve).
    pub fn magnitude(&self, f_hz: f64) -> f64 {
        let w = (PI * f_hz / self.sample_rate_hz).tan() / (PI * self.cutoff_hz / self.sample_rate_hz).tan();
        1.0 / (1.0 + w.powi(2 * self.order as i32)).sqrt()
    }

    /// Causal filtering, as an instrument filters: starts at rest (zero state), so a signal that
    /// starts at zero, like the force before impact, has no start-up transient. Lags the input by
    /// the filter's group delay.
    pub fn filter(&self, x: &[f64]) -> Vec<f64> {
        let mut y = x.to_vec();
        for s in &self.sections {
            run(s, &mut y, [0.0; 2]);
        }
        y
    }

    /// Zero-phase filtering: forward then backward, so no lag and a symmetric response; the
    /// magnitude is squared (`|H|^2`, -6 dB at the cutoff) and the effective order doubled.
    /// Edges are extended by odd reflection and each pass starts from the steady state of its
    /// first sample, so constant and linear trends pass the edges unchanged.
    pub fn filtfilt(&self, x: &[f64]) -> Vec<f64> {
        if x.is_empty() {
            return Vec::new();
        }
        let n = x.len();
        // Long enough for the start-up of every section to die out near the real samples.
        let pad = (3 * (2 * self.sections.len() + 1)).min(n - 1);
        let mut y = Vec::with_capacity(n + 2 * pad);
        // Odd reflection about the end points: 2 x[0] - x[i], keeps value and slope continuous.
        y.extend((1..=pad).rev().map(|i| 2.0 * x[0] - x[i]));
        y.extend_from_slice(x);
        y.extend((1..=pad).map(|i| 2.0 * x[n - 1] - x[n - 1 - i]));
        self.pass(&mut y);
        y.reverse();
        self.pass(&mut y);
        y.reverse();
        y.drain(..pad);
        y.truncate(n);
        y
    }

    /// A streaming filter for samples that arrive one at a time (a probe sampled during a run).
    pub fn stream(&self) -> ButterworthStream {
        ButterworthStream { sections: self.sections.clone(), state: vec![[0.0; 2]; self.sections.len()] }
    }

    /// One in-place pass through every section, each starting in the steady state of its own
    /// first input.
    fn pass(&self, y: &mut [f64]) {
        for s in &self.sections {
            let init = s.steady_state(y[0]);
            run(s, y, init);
        }
    }
}

fn run(s: &Biquad, y: &mut [f64], mut state: [f64; 2]) {
    for v in y.iter_mut() {
        *v = s.step(*v, &mut state);
    }
}

/// The causal filter with its state kept between samples; [`ButterworthStream::push`] allocates
/// nothing, so it may sit in a time-step loop.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone)]
pub struct ButterworthStream {
    sections: Vec<Biquad>,
    state: Vec<[f64; 2]>,
}

impl ButterworthStream {
    /// Filters one sample and returns the filtered value.
    pub fn push(&mut self, x: f64) -> f64 {
        let mut v = x;
        for (s, st) in self.sections.iter().zip(self.state.iter_mut()) {
            v = s.step(v, st);
        }
        v
    }

    /// Back to rest (zero state), as before the first sample.
    pub fn reset(&mut self) {
        self.state.iter_mut().for_each(|s| *s = [0.0; 2]);
    }
}
