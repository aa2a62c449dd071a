//! Particle size distributions: sieve tables (size, percent passing by mass), envelopes
//! (lower/upper limits per sieve, AS 2758.7 by name), seeded sampling of grain sizes from a
//! distribution, and the achieved percent passing of a set of grains.
//!
//! A grain's *size* is the sieve it passes: its intermediate principal dimension (see
//! [`crate::shape::grain_dimensions`]). Between sieves, percent passing is interpolated
//! linearly in log(size), as on the usual semi-log grading chart.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::GrainError;

/// A grading curve: percent passing by mass at each sieve size.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct SieveTable {
    /// Sieve apertures, ascending [m].
    sizes: Vec<f64>,
    /// Percent of the mass passing each sieve, non-decreasing, 0 to 100 [%].
    passing: Vec<f64>,
}

impl SieveTable {
    /// A table from sieve sizes [m] (any order) and percent passing [%]; rows are sorted by
    /// size. Fails on unequal lengths, fewer than two rows, repeated or non-positive sizes,
    /// values outside 0-100, or a curve that decreases with size (naming the row).
    pub fn new(sizes: &[f64], passing: &[f64]) -> Result<SieveTable, GrainError> {
        if sizes.len() != passing.len() {
            return Err(GrainError::Sieve(format!("{} sizes but {} percentages", sizes.len(), passing.len())));
        }
        if sizes.len() < 2 {
            return Err(GrainError::Sieve("need at least two sieves".into()));
        }
        let mut rows: Vec<(f64, f64)> = sizes.iter().copied().zip(passing.iter().copied()).collect();
        for (i, &(s, p)) in rows.iter().enumerate() {
            if !(s.is_finite() && s > 0.0) {
                return Err(GrainError::Sieve(format!("row {}: size {s} m is not positive", i + 1)));
            }
            if !(p.is_finite() && (0.0..=100.0).contains(&p)) {
                return Err(GrainError::Sieve(format!("row {}: {p} % passing is outside 0-100", i + 1)));
            }
        }
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        for w in rows.windows(2) {
            if w[0].0 == w[1].0 {
                return Err(GrainError::Sieve(format!("sieve {} m given twice", w[0].0)));
            }
            if w[1].1 < w[0].1 {
                return Err(GrainError::Sieve(format!(
                    "{} % pass {} m but only {} % pass the larger {} m",
                    w[0].1, w[0].0, w[1].1, w[1].0
                )));
            }
        }
        Ok(SieveTable { sizes: rows.iter().map(|r| r.0).collect(), passing: rows.iter().map(|r| r.1).collect() })
    }

    /// Sieve sizes, ascending [m].
    pub fn sizes(&self) -> &[f64] {
        &self.sizes
    }

    /// Percent passing at each sieve [%].
    pub fn passing(&self) -> &[f64] {
        &self.passing
    }

    /// Percent passing at `size` [m], log-linear between sieves, constant beyond the ends [%].
    pub fn passing_at(&self, size: f64) -> f64 {
        let (s, p) = (&self.sizes, &self.passing);
        if size <= s[0] {
            return p[0];
        }
        let k = s.partition_point(|&x| x < size);
        if k >= s.len() {
            return p[p.len() - 1];
        }
        let t = (size / s[k - 1]).ln() / (s[k] / s[k - 1]).ln();
        p[k - 1] + t * (p[k] - p[k - 1])
    }

    /// Size [m] at which `percent` [%] passes (inverse of [`passing_at`](Self::passing_at) on
    /// the rising part of the curve).
    fn size_at(&self, percent: f64) -> f64 {
        let (s, p) = (&self.sizes, &self.passing);
        let k = p.partition_point(|&x| x < percent).clamp(1, p.len() - 1);
        let span = p[k] - p[k - 1];
        let t = if span > 0.0 { (percent - p[k - 1]) / span } else { 1.0 };
        s[k - 1] * (t * (s[k] / s[k - 1]).ln()).exp()
    }
}

/// Grading limits: lower and upper percent passing at each sieve.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct Envelope {
    /// Name (for reports).
    pub name: String,
    /// Lower limits (a valid sieve table).
    lower: SieveTable,
    /// Upper limits, same sieves.
    upper: SieveTable,
}

/// AS 2758.7 (Aggregates and rock for engineering purposes, Part 7: Railway ballast),
/// standard ballast grading: sieve [mm], lower [%], upper [%].
///
/// Source: Standards Australia AS 2758.7 grading as reproduced by Indraratna, Salim &
/// Rujikiatkamjorn (2011), *Advanced Rail Geotechnology - Ballasted Track*, CRC Press (the
/// ballast chapter's grading table), the grading the impact paper's sample follows.
///
/// NOTE: UNVERIFIED. The standard is not public; a search of public pages (session 2) found
/// ARTC ETA-04-01, RailCorp SPC 241 and CRN CP 241 ballast specifications citing AS 2758.7 but
/// not their tables' text, and one supplier's "standard track ballast" sheet with other limits
/// (53 mm 70-99 %, 37.5 mm 20-60 %), which is not this standard; two more searches (session
/// 3, for the 2015 table's sieve rows) found no grading table either. Check against
/// AS 2758.7:2015 Table (standard grading) before relying on the limits.
pub const AS_2758_7: [(f64, f64, f64); 8] = [
    (63.0, 100.0, 100.0),
    (53.0, 85.0, 100.0),
    (37.5, 20.0, 65.0),
    (26.5, 0.0, 20.0),
    (19.0, 0.0, 5.0),
    (13.2, 0.0, 2.0),
    (4.75, 0.0, 1.0),
    (0.075, 0.0, 1.0),
];

impl Envelope {
    /// An envelope from sieve sizes [m] and lower/upper percent passing [%].
    pub fn new(name: &str, sizes: &[f64], lower: &[f64], upper: &[f64]) -> Result<Envelope, GrainError> {
        let lo = SieveTable::new(sizes, lower)?;
        let hi = SieveTable::new(sizes, upper)?;
        for (i, (a, b)) in lo.passing.iter().zip(&hi.passing).enumerate() {
            if a > b {
                return Err(GrainError::Sieve(format!(
                    "{name}: at {} m the lower limit {a} % exceeds the upper {b} %",
                    lo.sizes[i]
                )));
            }
        }
        Ok(Envelope { name: name.into(), lower: lo, upper: hi })
    }

    /// The AS 2758.7 railway-ballast envelope ([`AS_2758_7`]).
    pub fn as2758_7() -> Envelope {
        let sizes: Vec<f64> = AS_2758_7.iter().map(|r| r.0 * 1e-3).collect();
        let lower: Vec<f64> = AS_2758_7.iter().map(|r| r.1).collect();
        let upper: Vec<f64> = AS_2758_7.iter().map(|r| r.2).collect();
        Envelope::new("AS 2758.7", &sizes, &lower, &upper).expect("the built-in table is valid")
    }

    /// An envelope by name: `as2758.7`, `as2758` (any case; spaces, dots, dashes and
    /// underscores ignored). None for an unknown name.
    pub fn by_name(name: &str) -> Option<Envelope> {
        let key: String =
            name.chars().filter(|c| !matches!(c, ' ' | '.' | '-' | '_')).flat_map(char::to_lowercase).collect();
        matches!(key.as_str(), "as27587" | "as2758").then(Envelope::as2758_7)
    }

    /// Sieve sizes, ascending [m].
    pub fn sizes(&self) -> &[f64] {
        self.lower.sizes()
    }

    /// Lower limits [%].
    pub fn lower(&self) -> &[f64] {
        self.lower.passing()
    }

    /// Upper limits [%].
    pub fn upper(&self) -> &[f64] {
        self.upper.passing()
    }

    /// A target curve inside the envelope: the mid-line, with nothing passing at or below
    /// `min_size` [m] (no fines: DEM samples start at a smallest grain size).
    pub fn mid_curve(&self, min_size: f64) -> SieveTable {
        let sizes = self.sizes().to_vec();
        let passing: Vec<f64> = sizes
            .iter()
            .zip(self.lower().iter().zip(self.upper()))
            .map(|(&s, (a, b))| if s <= min_size { 0.0 } else { 0.5 * (a + b) })
            .collect();
        SieveTable::new(&sizes, &passing).expect("mid-line of a valid envelope is valid")
    }

    /// Compare `achieved` with the limits at every sieve of the envelope.
    pub fn check(&self, achieved: &SieveTable) -> EnvelopeCheck {
        let rows = self
            .sizes()
            .iter()
            .zip(self.lower().iter().zip(self.upper()))
            .map(|(&s, (&lo, &hi))| SieveCheck { size: s, achieved: achieved.passing_at(s), lower: lo, upper: hi })
            .collect();
        EnvelopeCheck { rows }
    }
}

/// One sieve of an [`EnvelopeCheck`].
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct SieveCheck {
    /// Sieve size [m].
    pub size: f64,
    /// Achieved percent passing [%].
    pub achieved: f64,
    /// Lower limit [%].
    pub lower: f64,
    /// Upper limit [%].
    pub upper: f64,
}

impl SieveCheck {
    /// Within the limits (1e-9 % slack for round-off).
    pub fn ok(&self) -> bool {
        self.achieved >= self.lower - 1e-9 && self.achieved <= self.upper + 1e-9
    }
}

/// The achieved grading sieve by sieve against an envelope.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct EnvelopeCheck {
    /// One row per sieve, ascending size.
    pub rows: Vec<SieveCheck>,
}

impl EnvelopeCheck {
    /// True when every sieve is within its limits.
    pub fn inside(&self) -> bool {
        self.rows.iter().all(SieveCheck::ok)
    }
}

/// Draw `count` grain sizes [m] from `curve` (seeded): the sizes' mass distribution, with mass
/// proportional to size cubed (geometrically similar grains), follows the curve.
///
/// Sizes are drawn from the mass distribution by inverting the curve and accepted with
/// probability `(d_min / d)^3` (the number density is the mass density over d^3); `d_min` is
/// the largest sieve with 0 % passing. The curve must start at 0 % and end at 100 %.
pub fn sample_sizes(curve: &SieveTable, count: usize, seed: u64) -> Result<Vec<f64>, GrainError> {
    let p = curve.passing();
    if p[0] != 0.0 || p[p.len() - 1] != 100.0 {
        return Err(GrainError::Sieve(format!(
            "a sampling curve must run from 0 % to 100 % passing, got {} % to {} %",
            p[0],
            p[p.len() - 1]
        )));
    }
    let zero = p.partition_point(|&x| x == 0.0) - 1;
    let d_min = curve.sizes()[zero];
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        let u: f64 = rng.random::<f64>();
        let d = curve.size_at(100.0 * (1.0 - u)); // 1-u in (0, 1]: never the 0 % end
        let ratio = d_min / d;
        if rng.random::<f64>() < ratio * ratio * ratio {
            out.push(d);
        }
    }
    Ok(out)
}

/// Percent passing by mass at each of `sieves` [m] for grains of `sizes` [m] and `masses`
/// [kg]: a grain passes a sieve when its size is at most the aperture.
pub fn percent_passing(sizes: &[f64], masses: &[f64], sieves: &[f64]) -> Result<SieveTable, GrainError> {
    if sizes.len() != masses.len() || sizes.is_empty() {
        return Err(GrainError::Sieve(format!(
            "{} sizes and {} masses (need equal, non-zero counts)",
            sizes.len(),
            masses.len()
        )));
    }
    if let Some(m) = masses.iter().find(|m| !(m.is_finite() && **m > 0.0)) {
        return Err(GrainError::Sieve(format!("grain mass {m} kg is not positive")));
    }
    let total: f64 = masses.iter().sum();
    let passing: Vec<f64> = sieves
        .iter()
        .map(|&s| {
            let m: f64 = sizes.iter().zip(masses).filter(|(d, _)| **d <= s).map(|(_, m)| m).sum();
            // `+ 0.0`: an empty f64 sum is -0.0.
            (100.0 * (m + 0.0) / total).min(100.0)
        })
        .collect();
    SieveTable::new(sieves, &passing)
}
