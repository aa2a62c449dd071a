//! Packing: a paper-size sample (300 mm cylinder, AS 2758.7 sizes, the ten shipped grains
//! filled with 20 spheres) is deposited without overlap, inside the mould, deterministically;
//! the achieved void ratio and gradation are reported.

mod common;

use impact_dem::trimesh::TriMesh;
use impact_grains::{
    Envelope, FillParams, PackingParams, PackingTemplate, fill_mesh, pack_cylinder, percent_passing, sample_sizes,
};

fn templates() -> Vec<PackingTemplate> {
    (1..=10)
        .map(|k| {
            let mesh = TriMesh::read(common::shipped_dir().join(format!("ballast_{k:02}.obj"))).unwrap();
            let fill = fill_mesh(&mesh, &FillParams::new(20, 0.5e-3)).unwrap();
            PackingTemplate::new(&mesh, &fill).unwrap()
        })
        .collect()
}

/// The paper's mould (300 mm diameter, ballast 350 mm high here): no two member spheres of
/// different grains overlap (brute force over all pairs, 1e-9 m slack), every sphere is inside
/// the wall and above the floor, the placed grains' gradation (mass = density x mesh volume)
/// lies inside AS 2758.7, the loose void ratio is printed (the engine's settling and
/// compaction take it to 0.74), and a second run gives the identical placement.
#[test]
fn paper_size_sample_is_deposited_without_overlap() {
    let t0 = std::time::Instant::now();
    let templates = templates();
    let env = Envelope::as2758_7();
    let sizes = sample_sizes(&env.mid_curve(0.019), 1500, 42).unwrap();
    let params = PackingParams { radius: 0.15, height: 0.35, candidates: 32, seed: 42 };
    let packing = pack_cylinder(&templates, &sizes, &params).unwrap();
    let elapsed = t0.elapsed();
    let n = packing.grains.len();
    assert!(n > 200 && packing.unplaced > 0, "{n} placed, {} unplaced", packing.unplaced);
    let mut spheres = Vec::new();
    for (g, p) in packing.grains.iter().enumerate() {
        let t = &templates[p.template];
        for i in 0..t.radii.len() {
            spheres.push((g, p.member_centre(t, i), t.radii[i] * p.scale));
        }
    }
    for (_, c, r) in &spheres {
        assert!(c.z - r >= -1e-9, "below the floor");
        assert!((c.x * c.x + c.y * c.y).sqrt() + r <= 0.15 + 1e-9, "through the wall");
        assert!(c.z + r <= 0.35 + 1e-9);
    }
    for a in 0..spheres.len() {
        for b in a + 1..spheres.len() {
            let (ga, ca, ra) = spheres[a];
            let (gb, cb, rb) = spheres[b];
            if ga != gb {
                assert!((ca - cb).norm() >= ra + rb - 1e-9, "grains {ga} and {gb} overlap");
            }
        }
    }
    let placed: Vec<f64> = packing.grains.iter().map(|p| p.size).collect();
    let masses: Vec<f64> =
        packing.grains.iter().map(|p| 2500.0 * templates[p.template].volume * p.scale.powi(3)).collect();
    let achieved = percent_passing(&placed, &masses, env.sizes()).unwrap();
    let check = env.check(&achieved);
    println!(
        "{n} grains ({} spheres) in {:.2} s; bed {:.3} m, solid {:.5} m^3, loose void ratio {:.3}",
        spheres.len(),
        elapsed.as_secs_f64(),
        packing.bed_height,
        packing.solid_volume,
        packing.void_ratio
    );
    for r in &check.rows {
        println!("  {:>7.3} mm: {:6.2} % passing (limits {} - {})", r.size * 1e3, r.achieved, r.lower, r.upper);
    }
    assert!(check.inside());
    assert!(packing.void_ratio > 0.5 && packing.void_ratio < 3.0);
    let again = pack_cylinder(&templates, &sizes, &params).unwrap();
    assert_eq!(again, packing);
}

/// A grain wider than the mould is refused with a message; bad parameters too.
#[test]
fn impossible_packing_is_refused() {
    let templates = templates();
    let p = PackingParams { radius: 0.01, height: 0.3, candidates: 4, seed: 1 };
    let e = pack_cylinder(&templates, &[0.04], &p).unwrap_err();
    assert!(e.to_string().contains("wider than the cylinder"), "{e}");
    let p = PackingParams { radius: -1.0, ..p };
    assert!(pack_cylinder(&templates, &[0.04], &p).is_err());
}
