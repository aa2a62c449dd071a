//! A sphere dropped on an elastic layer of the mat's material, coupled through the facet API
//! exactly as a DEM coupler would (contact on the top facets, point force shared to the nodes,
//! facet motion from node positions): momentum and energy balances close within 2% (impulse
//! = momentum change; initial kinetic energy = rebound kinetic + layer kinetic + elastic +
//! damping), and the rebound is slower when the layer gets a damping ratio (issue 5).

mod common;
use common::*;
use impact_continuum::{ContinuumModel, CouplingSurface, HexMesh, ModelSettings, Rayleigh, Support, Vec3, ZoneDamping};

struct Outcome {
    rebound: f64,
    energy_error: f64,
    momentum_error: f64,
    work_error: f64,
    damping: f64,
}

fn drop_sphere(damping: ZoneDamping) -> Outcome {
    let mesh = HexMesh::boxed(Vec3::new(-0.1, -0.1, 0.0), Vec3::new(0.2, 0.2, 0.05), [6, 6, 4], 0).unwrap();
    let mut m = ContinuumModel::new(mesh, vec![mat(damping)], ModelSettings::default()).unwrap();
    m.support("bottom", Support::Fixed).unwrap();
    let top: Vec<usize> = m.face_set("top").unwrap().to_vec();
    let (radius, mass, kn) = (0.02, 0.5, 2e5);
    let v0 = -1.0;
    let mut c = Vec3::new(0.013, 0.027, 0.05 + radius + 1e-4);
    let mut v = Vec3::new(0.0, 0.0, v0);
    let dt = m.stable_time_step();
    let (mut impulse_layer, mut impulse_support) = (Vec3::zeros(), 0.0);
    let mut separated_for = 0.0;
    let mut touched = false;
    let mut spring = 0.0;
    while m.time() < 0.1 {
        // Contact detection against the top facets at positions x(n).
        let mut force_on_sphere = Vec3::zeros();
        spring = 0.0;
        for &f in &top {
            let Ok(w) = m.facet_weights(f, &c) else { continue };
            if w.weights[..4].iter().any(|&x| x < -1e-12) {
                continue;
            }
            let n = m.facet_normal(f).unwrap();
            let gap = (c - w.point).dot(&n) - radius;
            if gap < 0.0 {
                force_on_sphere = n * (-kn * gap);
                spring = 0.5 * kn * gap * gap;
                let on_layer = -force_on_sphere;
                m.apply_weighted_force(&w, &on_layer).unwrap();
                impulse_layer += on_layer * dt;
                touched = true;
            }
            break;
        }
        m.step(dt).unwrap();
        // Support reactions are minus the unbalanced force on the fixed base nodes.
        for n in m.face_set_nodes("bottom").unwrap() {
            impulse_support -= m.unbalanced_forces()[n as usize].z * dt;
        }
        v += force_on_sphere * (dt / mass);
        c += v * dt;
        if touched && force_on_sphere.norm() == 0.0 {
            separated_for += dt;
            if separated_for > 5e-3 {
                break;
            }
        }
    }
    assert!(touched && spring == 0.0, "the sphere must have bounced off");
    let e = m.energy();
    let ke0 = 0.5 * mass * v0 * v0;
    let ke1 = 0.5 * mass * v.norm_squared();
    let layer = e.kinetic + e.elastic + e.damping();
    let p_layer: f64 = (0..m.node_count()).map(|i| m.masses()[i] * m.velocities()[i].z).sum();
    let dp_sphere = mass * (v.z - v0);
    Outcome {
        rebound: v.z,
        energy_error: (ke0 - ke1 - layer).abs() / ke0,
        // Layer momentum = contact impulse + support impulse; contact impulse = -sphere change.
        momentum_error: ((p_layer - impulse_layer.z - impulse_support).abs() + (impulse_layer.z + dp_sphere).abs())
            / dp_sphere.abs(),
        work_error: (e.work_applied - (ke0 - ke1)).abs() / ke0,
        damping: e.damping(),
    }
}

/// Balances within 2% with and without mat damping; damping lowers the rebound speed.
#[test]
fn sphere_drop_balances_and_damping_lowers_the_rebound() {
    let elastic = drop_sphere(ZoneDamping::default());
    let damped =
        drop_sphere(ZoneDamping { local: 0.0, rayleigh: Some(Rayleigh::stiffness_proportional(0.114, 200.0)) });
    for (name, o) in [("elastic", &elastic), ("damped", &damped)] {
        println!(
            "{name}: rebound {:.4} m/s, energy error {:.3e}, momentum error {:.3e}, work error {:.3e}, E_d {:.4e} J",
            o.rebound, o.energy_error, o.momentum_error, o.work_error, o.damping
        );
        assert!(o.energy_error < 0.02, "{name}: energy balance {}", o.energy_error);
        assert!(o.momentum_error < 0.02, "{name}: momentum balance {}", o.momentum_error);
        assert!(o.work_error < 0.02, "{name}: interface work {}", o.work_error);
    }
    assert!(elastic.rebound > 0.0 && damped.rebound > 0.0);
    assert!(damped.rebound < 0.98 * elastic.rebound, "damping must lower the rebound");
    assert!(damped.damping > 0.0 && elastic.damping == 0.0);
}
