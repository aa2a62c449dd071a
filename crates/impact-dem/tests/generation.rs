//! Seeded sphere generation: same seed => same spheres, no overlaps, inside the region, count
//! or porosity honoured, radii in range.

mod common;
use common::*;
use impact_dem::generate::{Amount, GenerateSpec, Region, generate_spheres};
use impact_dem::{ModelKind, Vec3};

fn spec(region: Region, amount: Amount, seed: u64, m: impact_dem::MaterialId) -> GenerateSpec {
    GenerateSpec { region, amount, r_min: 0.002, r_max: 0.004, material: m, seed, attempts_per_sphere: 10_000 }
}

#[test]
fn box_count_is_seeded_and_non_overlapping() {
    let region = Region::Box { min: Vec3::zeros(), max: Vec3::new(0.1, 0.08, 0.06) };
    let make = |seed| {
        let (mut w, m) = world_one_material(linear_material(2500.0, 1e5, 1e5, 0.5), ModelKind::Linear);
        generate_spheres(&mut w, &spec(region, Amount::Count(800), seed, m)).unwrap();
        w
    };
    let (a, b, c) = (make(1), make(1), make(2));
    assert_eq!(a.sphere_count(), 800);
    assert_eq!(a.positions(), b.positions());
    assert_eq!(a.radii(), b.radii());
    assert_ne!(a.positions(), c.positions());
    let (p, r) = (a.positions(), a.radii());
    for i in 0..p.len() {
        assert!(r[i] >= 0.002 && r[i] <= 0.004);
        assert!(
            (0..3).all(|k| p[i][k] - r[i] >= 0.0)
                && p[i].x + r[i] <= 0.1
                && p[i].y + r[i] <= 0.08
                && p[i].z + r[i] <= 0.06
        );
        for j in i + 1..p.len() {
            assert!((p[i] - p[j]).norm() >= r[i] + r[j], "spheres {i} and {j} overlap");
        }
    }
}

#[test]
fn cylinder_porosity_is_reached() {
    let region = Region::Cylinder { base: Vec3::zeros(), radius: 0.05, height: 0.05 };
    let (mut w, m) = world_one_material(linear_material(2500.0, 1e5, 1e5, 0.5), ModelKind::Linear);
    generate_spheres(&mut w, &spec(region, Amount::Porosity(0.8), 3, m)).unwrap();
    let solid: f64 = w.radii().iter().map(|r| 4.0 / 3.0 * std::f64::consts::PI * r * r * r).sum();
    let porosity = 1.0 - solid / region.volume();
    // Stops at the first sphere that reaches the target: within one sphere's volume.
    assert!(
        porosity <= 0.8
            && porosity > 0.8 - 4.0 / 3.0 * std::f64::consts::PI * 0.004f64.powi(3) / region.volume() - 1e-12
    );
    for (p, r) in w.positions().iter().zip(w.radii()) {
        assert!((p.x * p.x + p.y * p.y).sqrt() + r <= 0.05 + 1e-12 && p.z - r >= 0.0 && p.z + r <= 0.05);
    }
}

#[test]
fn impossible_request_fails_cleanly() {
    let region = Region::Box { min: Vec3::zeros(), max: Vec3::new(0.02, 0.02, 0.02) };
    let (mut w, m) = world_one_material(linear_material(2500.0, 1e5, 1e5, 0.5), ModelKind::Linear);
    let s = GenerateSpec { attempts_per_sphere: 2000, ..spec(region, Amount::Count(10_000), 1, m) };
    assert!(matches!(generate_spheres(&mut w, &s), Err(impact_dem::DemError::GenerationFailed { .. })));
}
