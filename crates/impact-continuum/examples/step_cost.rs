//! Cost of one continuum step on a paper-sized layered cylinder (924 zones): a quick
//! measurement, not a benchmark suite. Run: cargo run --release -p impact-continuum --example step_cost
use impact_continuum::*;
fn main() {
    for (large, mc, red) in [
        (false, true, false),
        (true, true, false),
        (false, false, false),
        (false, true, true),
        (true, true, true),
        (false, false, true),
    ] {
        let spec = CylinderSpec {
            radius: 0.15,
            base_z: 0.0,
            core_divisions: 6,
            ring_divisions: 4,
            core_fraction: 0.45,
            layers: vec![
                LayerSpec { name: "subgrade".into(), thickness: 0.05, material: 0, elements: 2 },
                LayerSpec { name: "capping".into(), thickness: 0.1, material: 1, elements: 3 },
                LayerSpec { name: "real".into(), thickness: 0.01, material: 2, elements: 2 },
            ],
        };
        let mesh = HexMesh::cylinder(&spec).unwrap();
        let mats = vec![
            ZoneMaterial::new(
                "subgrade",
                1850.0,
                if mc {
                    Box::new(MohrCoulomb::new(55e6, 0.3, 30e3, 25.0, 9.0, None).unwrap()) as Box<dyn Constitutive>
                } else {
                    Box::new(LinearElastic::new(55e6, 0.3).unwrap())
                },
                ZoneDamping::default(),
            )
            .unwrap(),
            ZoneMaterial::new(
                "capping",
                1955.0,
                if mc {
                    Box::new(MohrCoulomb::new(120e6, 0.3, 2e3, 39.0, 9.0, None).unwrap()) as Box<dyn Constitutive>
                } else {
                    Box::new(LinearElastic::new(120e6, 0.3).unwrap())
                },
                ZoneDamping::default(),
            )
            .unwrap(),
            ZoneMaterial::new(
                "real",
                950.0,
                Box::new(LinearElastic::new(15.68e6, 0.44).unwrap()),
                ZoneDamping { local: 0.0, rayleigh: Some(Rayleigh::stiffness_proportional(0.114, 100.0)) },
            )
            .unwrap(),
        ];
        let mut m = ContinuumModel::new(
            mesh,
            mats,
            ModelSettings {
                gravity: Vec3::new(0.0, 0.0, -9.81),
                large_strain: large,
                integration: if red { Integration::Reduced { hourglass: 0.1 } } else { Integration::BBar },
                ..Default::default()
            },
        )
        .unwrap();
        m.support("bottom", Support::Fixed).unwrap();
        let dt = 0.9 * m.stable_time_step();
        let t = std::time::Instant::now();
        let n = 2000;
        for _ in 0..n {
            m.apply_pressure("top", 1e5).unwrap();
            m.step(dt).unwrap();
        }
        let el = t.elapsed().as_secs_f64();
        println!(
            "large {large} mc {mc} reduced {red}: {} zones {} nodes, dt {dt:.3e} s, {:.1} us/step, {:.0} ns/zone-step, threads {}",
            m.zone_count(),
            m.node_count(),
            el / n as f64 * 1e6,
            el / n as f64 / m.zone_count() as f64 * 1e9,
            rayon::current_num_threads()
        );
    }
}
