//! A pack settled under gravity with PFC local damping (alpha = 0.7, the paper's value) until
//! the mean unbalanced-force ratio is below 2e-2 (a few free spheres roll on the floor
//! without any unbalanced force, which local damping cannot stop): at rest (kinetic energy a tiny fraction of
//! the potential energy released) and inside its box.

mod common;
use common::*;
use impact_dem::generate::{Amount, GenerateSpec, Region, generate_spheres};
use impact_dem::{Material, ModelKind, Vec3};

#[test]
fn settled_pack_is_at_rest_and_inside_box() {
    let mat = Material { local_damping: 0.7, ..linear_material(2500.0, 1e5, 1e5, 0.5) };
    let (mut w, m) = world_one_material(mat, ModelKind::Linear);
    let l = 0.04;
    add_floor(&mut w, m);
    add_side_walls(&mut w, m, l);
    let spec = GenerateSpec {
        region: Region::Box { min: Vec3::zeros(), max: Vec3::new(l, l, 0.05) },
        amount: Amount::Porosity(0.75),
        r_min: 0.003,
        r_max: 0.005,
        material: m,
        seed: 42,
        attempts_per_sphere: 10_000,
    };
    let ids = generate_spheres(&mut w, &spec).unwrap();
    assert!(ids.len() > 50);
    let n = ids.len();
    w.settings.domain = Some((Vec3::new(-0.01, -0.01, -0.01), Vec3::new(l + 0.01, l + 0.01, 0.2)));
    w.set_gravity(Vec3::new(0.0, 0.0, -9.81));
    w.set_auto_timestep(0.5).unwrap();
    let out = w.solve_ratio(2e-2, 400_000).unwrap();
    eprintln!(
        "settled {} spheres in {} steps, ratio {:.3e}, coordination {:.2}",
        ids.len(),
        out.steps,
        out.ratio,
        w.coordination_number()
    );
    assert!(out.converged, "ratio {}", out.ratio);
    let (kt, kr) = w.kinetic_energy();
    let released = w.energy().work_gravity;
    assert!(kt + kr < 1e-3 * released, "kinetic {} vs released {}", kt + kr, released);
    for (p, &r) in w.positions().iter().zip(w.radii()) {
        for k in 0..2 {
            assert!(p[k] > r * 0.9 && p[k] < l - r * 0.9, "sphere outside the box: {p:?}");
        }
        assert!(p.z > 0.9 * r && p.z < 0.1, "sphere below the floor or flying: {p:?}");
    }
    assert!(w.max_overlap() < 0.05 * 0.003, "overlaps stay small: {}", w.max_overlap());
    assert!(w.coordination_number() > 2.0);
    // The walls together carry the weight of the pack (the side walls take a part of it
    // through friction, the Janssen effect, so the floor alone carries less).
    let weight: f64 = w.masses().iter().sum::<f64>() * 9.81;
    let _ = n;
    let carried: f64 = w.walls().iter().map(|wall| -wall.force.z).sum();
    assert!(rel(carried, weight) < 0.05, "wall load {carried} vs weight {weight}");
    // Newton's third law: what the walls do not carry is the net unbalanced force.
    let net: f64 = w.forces().iter().map(|f| f.z).sum();
    assert!((weight - carried + net).abs() < 1e-9 * weight, "force bookkeeping: {weight} {carried} {net}");
    assert!(-w.walls()[0].force.z < weight * 1.001);
}
