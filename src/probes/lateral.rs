//! Lateral displacement of the sample as the lab measures it: the circumference at the top,
//! middle and bottom of the ballast (locations A, B, C of the paper's Fig. 8).
//!
//! The ballast height is cut into three equal bands (bottom, middle, top). In each band the
//! sample's outline is taken as, in each of `SECTORS` equal angular sectors about the axis, the
//! outermost extent `r_xy + radius` of the spheres whose centres lie in the band and sector; the
//! band's radius is the mean over the sectors that hold spheres. This is what a tape around the
//! sample reads, divided by 2 pi. The lateral displacement of a band is its radius now minus at
//! the reference (before the first drop); `L_d` is the mean of the three bands.

use impact_dem::Vec3;

/// Angular sectors of the outline: enough to follow a 300 mm sample of 40 mm grains (about 24
/// grains around), few enough that each sector holds some.
pub const SECTORS: usize = 16;

/// The three measuring bands, bottom to top.
pub const BANDS: [&str; 3] = ["bottom", "middle", "top"];

/// Where the outline is measured: the sample's vertical axis and its ballast height.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct Outline {
    /// Axis position in the horizontal plane (x, y) [m].
    pub axis: [f64; 2],
    /// Bottom of the ballast [m].
    pub z_bottom: f64,
    /// Top of the ballast [m].
    pub z_top: f64,
}

impl Outline {
    /// The outline of `positions`/`radii` where `include[i]`: axis at `axis`, height from the
    /// lowest sphere bottom to the highest sphere top. None when no sphere is included.
    pub fn of_sample(positions: &[Vec3], radii: &[f64], include: &[bool], axis: [f64; 2]) -> Option<Self> {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for i in 0..positions.len() {
            if include.get(i).copied().unwrap_or(false) {
                lo = lo.min(positions[i].z - radii[i]);
                hi = hi.max(positions[i].z + radii[i]);
            }
        }
        (lo < hi).then_some(Outline { axis, z_bottom: lo, z_top: hi })
    }

    /// The band (0 bottom, 1 middle, 2 top) holding height `z`, if any.
    fn band(&self, z: f64) -> Option<usize> {
        let h = (self.z_top - self.z_bottom) / 3.0;
        if h.is_nan() || h <= 0.0 || z < self.z_bottom || z > self.z_top {
            return None;
        }
        Some((((z - self.z_bottom) / h) as usize).min(2))
    }

    /// Radius of the outline in each band [m] (None for a band without spheres).
    pub fn band_radii(&self, positions: &[Vec3], radii: &[f64], include: &[bool]) -> [Option<f64>; 3] {
        let mut outer = [[f64::NEG_INFINITY; SECTORS]; 3];
        for i in 0..positions.len() {
            if !include.get(i).copied().unwrap_or(false) {
                continue;
            }
            let p = positions[i];
            let Some(b) = self.band(p.z) else { continue };
            let (dx, dy) = (p.x - self.axis[0], p.y - self.axis[1]);
            let angle = dy.atan2(dx).rem_euclid(std::f64::consts::TAU);
            let s = ((angle / std::f64::consts::TAU * SECTORS as f64) as usize).min(SECTORS - 1);
            let r = dx.hypot(dy) + radii[i];
            outer[b][s] = outer[b][s].max(r);
        }
        let mut out = [None; 3];
        for (b, sectors) in outer.iter().enumerate() {
            let held: Vec<f64> = sectors.iter().copied().filter(|r| r.is_finite()).collect();
            if !held.is_empty() {
                out[b] = Some(held.iter().sum::<f64>() / held.len() as f64);
            }
        }
        out
    }
}

/// Band displacements now minus reference [m] and their mean over the bands present in both
/// (0 if none).
pub fn displacements(reference: &[Option<f64>; 3], now: &[Option<f64>; 3]) -> ([f64; 3], f64) {
    let mut d = [0.0; 3];
    let (mut sum, mut count) = (0.0, 0);
    for b in 0..3 {
        if let (Some(r0), Some(r1)) = (reference[b], now[b]) {
            d[b] = r1 - r0;
            sum += d[b];
            count += 1;
        }
    }
    (d, if count == 0 { 0.0 } else { sum / count as f64 })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rings of spheres at three heights, expanded uniformly by 10%: each band's displacement
    /// is 0.1 times the ring radius of sphere centres (a tape round the ring lengthens by
    /// 2 pi 0.1 R), and L_d their mean.
    #[test]
    fn uniformly_expanded_rings() {
        let ring = |scale: f64| {
            let mut p = Vec::new();
            for (k, z) in [0.05, 0.15, 0.25].iter().enumerate() {
                let rc = 0.1 + 0.01 * k as f64;
                for a in 0..32 {
                    let t = a as f64 / 32.0 * std::f64::consts::TAU + 0.01;
                    p.push(Vec3::new(1.0 + scale * rc * t.cos(), 2.0 + scale * rc * t.sin(), *z));
                }
            }
            p
        };
        let (p0, p1) = (ring(1.0), ring(1.1));
        let radii = vec![0.02; p0.len()];
        let include = vec![true; p0.len()];
        let o = Outline::of_sample(&p0, &radii, &include, [1.0, 2.0]).unwrap();
        assert!((o.z_bottom - 0.03).abs() < 1e-12 && (o.z_top - 0.27).abs() < 1e-12);
        let (d, mean) = displacements(&o.band_radii(&p0, &radii, &include), &o.band_radii(&p1, &radii, &include));
        for (k, dk) in d.iter().enumerate() {
            let expect = 0.1 * (0.1 + 0.01 * k as f64);
            assert!((dk - expect).abs() < 1e-12, "band {k}: {dk} vs {expect}");
        }
        assert!((mean - 0.011).abs() < 1e-12);
    }
}
