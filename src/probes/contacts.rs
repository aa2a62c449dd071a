//! Contact survey of the sample: touching sphere pairs between distinct particles with their
//! contact forces, the largest one (F_max), the count and the coordination number.
//!
//! The forces are the engine's (`World::pair_contact_forces`): per touching pair the normal
//! spring force and the shear force of its stored history, the dashpots left out (they vanish at
//! rest, where the drop's probes are taken). The survey keeps the pairs whose two spheres belong
//! to distinct sample particles.

use impact_dem::{PairContactForce, Vec3, World};

/// One touching pair of the survey.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct SurveyContact {
    /// Sphere indices (0-based, i < j).
    pub i: u32,
    pub j: u32,
    /// Contact point, midway through the overlap [m].
    pub point: Vec3,
    /// Contact force (normal plus shear) on sphere j [N].
    pub force: Vec3,
}

/// What the survey found.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Default)]
pub struct ContactSurvey {
    /// Touching pairs in (i, j) order.
    pub contacts: Vec<SurveyContact>,
    /// Largest contact force magnitude, normal and shear [N] (0 without contacts).
    pub max_force: f64,
    /// Particles taking part in the survey (bodies count once) [-].
    pub particles: usize,
    /// Mean contacts per particle, 2 N_c / N_p [-].
    pub coordination: f64,
    pairs: Vec<PairContactForce>,
}

impl ContactSurvey {
    /// Surveys the world's contacts now; `particle` gives each sphere's particle (spheres of
    /// one rigid body or bonded grain share it) or `None` for spheres left out (the plate, the
    /// hammer). Buffers are reused.
    pub fn run(&mut self, world: &World, particle: &[Option<u32>]) {
        world.pair_contact_forces(&mut self.pairs);
        self.select(particle);
    }

    /// Keeps the pairs of `self.pairs` between distinct particles and derives the figures.
    fn select(&mut self, particle: &[Option<u32>]) {
        self.contacts.clear();
        let part = |i: u32| particle.get(i as usize).copied().flatten();
        for c in &self.pairs {
            let (Some(a), Some(b)) = (part(c.i), part(c.j)) else { continue };
            if a == b {
                continue;
            }
            self.contacts.push(SurveyContact { i: c.i, j: c.j, point: c.point, force: -c.force_on_i() });
        }
        self.max_force = self.contacts.iter().map(|c| c.force.norm()).fold(0.0, f64::max);
        let mut ids: Vec<u32> = particle.iter().flatten().copied().collect();
        ids.sort_unstable();
        ids.dedup();
        self.particles = ids.len();
        self.coordination =
            if self.particles == 0 { 0.0 } else { 2.0 * self.contacts.len() as f64 / self.particles as f64 };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn contact(i: u32, j: u32, normal_force: f64, shear: Vec3) -> PairContactForce {
        PairContactForce {
            i,
            j,
            normal: Vec3::x(),
            point: Vec3::new(i as f64, 0.0, 0.0),
            overlap: 1e-3,
            normal_force,
            shear_force: shear,
        }
    }

    /// Four particles (the fifth sphere shares the fourth's) and one left-out sphere: pairs
    /// inside a particle or with the left-out sphere are dropped; F_max is the largest
    /// |normal + shear| (3-4-5 triangle: 5 N); C_n = 2 * 2 / 4; the force is the one on j.
    #[test]
    fn survey_keeps_pairs_between_distinct_particles() {
        let mut s = ContactSurvey::default();
        s.pairs = vec![
            contact(0, 1, 2.0, Vec3::zeros()),
            contact(1, 2, 3.0, Vec3::new(0.0, 4.0, 0.0)),
            contact(3, 4, 9.0, Vec3::zeros()),
            contact(2, 5, 9.0, Vec3::zeros()),
        ];
        let particle = [Some(0), Some(1), Some(2), Some(3), Some(3), None];
        s.select(&particle);
        assert_eq!(s.contacts.len(), 2);
        assert!((s.max_force - 5.0).abs() < 1e-12, "{}", s.max_force);
        assert_eq!(s.particles, 4);
        assert!((s.coordination - 1.0).abs() < 1e-12);
        assert_eq!(s.contacts[0].force, Vec3::new(-2.0, 0.0, 0.0));
    }
}
