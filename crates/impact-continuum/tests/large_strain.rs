//! Large-strain (updated Lagrangian) mode: a rigid rotation produces no stress (objectivity),
//! an existing stress turns with the body (Jaumann rate: after a 90 degree turn about z,
//! sigma_xx and sigma_yy swap), while small-strain mode shows the spurious stress a finite
//! rotation causes; and under a small load both modes agree (oedometric settlement).

mod common;
use common::*;
use impact_continuum::{ContinuumModel, HexMesh, Integration, ModelSettings, Vec3, ZoneDamping};

fn block(large: bool) -> ContinuumModel {
    block_with(large, Integration::BBar)
}

fn block_with(large: bool, integration: Integration) -> ContinuumModel {
    let mesh = HexMesh::boxed(Vec3::new(-0.05, -0.05, -0.05), Vec3::new(0.1, 0.1, 0.1), [2, 2, 2], 0).unwrap();
    let settings = ModelSettings { large_strain: large, integration, ..ModelSettings::default() };
    ContinuumModel::new(mesh, vec![capping_elastic(ZoneDamping::default())], settings).unwrap()
}

/// Prescribes every node's velocity from a field of the current position.
fn drive(m: &mut ContinuumModel, steps: usize, dt: f64, field: impl Fn(&Vec3) -> Vec3) {
    for _ in 0..steps {
        for i in 0..m.node_count() {
            let v = field(&m.positions()[i]);
            m.set_velocity(i, v, [true; 3]).unwrap();
        }
        m.step(dt).unwrap();
    }
}

fn max_stress(m: &ContinuumModel) -> f64 {
    (0..m.zone_count())
        .flat_map(|z| m.gauss_stresses(z).unwrap().iter().flat_map(|s| s.0))
        .fold(0.0f64, |a, v| a.max(v.abs()))
}

/// Rigid 90 degree rotation: large strain keeps the stress at round-off (< 1e-6 E), small
/// strain does not (> 1e-2 E); a uniaxial-strain state rotates with the body within 1%
/// (explicit first-order Jaumann update: error ~ total angle x step angle / 2).
#[test]
fn rotation_is_stress_free_and_stress_turns_with_the_body() {
    let e = 120e6;
    let steps = 2000;
    let spin = |m: &ContinuumModel| {
        let dt = 0.5 * m.stable_time_step();
        let w = std::f64::consts::FRAC_PI_2 / (steps as f64 * dt);
        (dt, w)
    };
    let mut small = block(false);
    let (dt, w) = spin(&small);
    // Velocities that carry each node exactly along a rigid rotation of w dt per step.
    let (c, s) = ((w * dt).cos(), (w * dt).sin());
    let turn = move |x: &Vec3| Vec3::new(c * x.x - s * x.y - x.x, s * x.x + c * x.y - x.y, 0.0) / dt;
    drive(&mut small, steps, dt, turn);
    let mut large = block(true);
    drive(&mut large, steps, dt, turn);
    let mut reduced = block_with(true, Integration::Reduced { hourglass: 0.1 });
    drive(&mut reduced, steps, dt, turn);
    let (s_small, s_large, s_red) = (max_stress(&small), max_stress(&large), max_stress(&reduced));
    println!(
        "rigid rotation: max stress small strain {s_small:.3e} Pa, large strain {s_large:.3e} Pa (reduced {s_red:.3e} Pa)"
    );
    assert!(s_large < 1e-6 * e, "large strain rotation stress {s_large}");
    assert!(s_red < 1e-6 * e, "reduced large strain rotation stress {s_red}");
    assert!(s_small > 1e-2 * e, "small strain should show spurious stress, got {s_small}");
    // Uniaxial strain along x of 1e-3, then a 90 degree turn.
    let mut m = block(true);
    let rate = 1e-3 / (200.0 * dt);
    drive(&mut m, 200, dt, |x| Vec3::new(-rate * x.x, 0.0, 0.0));
    // One held step: stresses lag the motion by one increment.
    drive(&mut m, 1, dt, |_| Vec3::zeros());
    let before = m.zone_stress(0).unwrap();
    drive(&mut m, steps, dt, turn);
    let after = m.zone_stress(0).unwrap();
    println!("before turn {:?}\nafter turn  {:?}", before.0, after.0);
    assert!(
        (after.0[1] - before.0[0]).abs() < 0.01 * before.0[0].abs(),
        "sigma_yy {} vs sigma_xx before {}",
        after.0[1],
        before.0[0]
    );
    assert!((after.0[0] - before.0[1]).abs() < 0.01 * before.0[0].abs());
    assert!((after.0[2] - before.0[2]).abs() < 0.01 * before.0[0].abs());
    // A 45 degree turn tests the sense of rotation: sigma'_xy = (sxx - syy) sin cos.
    let mut m = block(true);
    drive(&mut m, 200, dt, |x| Vec3::new(-rate * x.x, 0.0, 0.0));
    drive(&mut m, 1, dt, |_| Vec3::zeros());
    let b = m.zone_stress(0).unwrap();
    drive(&mut m, steps / 2, dt, turn);
    let a = m.zone_stress(0).unwrap();
    let expect = 0.5 * (b.0[0] - b.0[1]);
    println!("45 degrees: sigma_xy {:.1} Pa vs {expect:.1} Pa", a.0[3]);
    assert!((a.0[3] - expect).abs() < 0.01 * expect.abs());
}

/// Oedometric settlement under 100 kPa: large strain equals small strain within 0.5% (the
/// strain is 0.06%) and both match sigma h / E_oed within 1%.
#[test]
fn large_and_small_strain_agree_under_small_load() {
    let mut out = Vec::new();
    for large in [false, true] {
        let settings = ModelSettings { large_strain: large, ..ModelSettings::default() };
        let mut m = column(0.1, 0.1, 2, 6, capping_elastic(ZoneDamping { local: 0.8, rayleigh: None }), settings, true);
        let dt = 0.95 * m.stable_time_step();
        for _ in 0..4000 {
            m.apply_pressure("top", 100e3).unwrap();
            m.step(dt).unwrap();
        }
        let top = m.face_set_nodes("top").unwrap();
        out.push(-top.iter().map(|&n| m.displacement(n as usize).unwrap().z).sum::<f64>() / top.len() as f64);
    }
    let expect = 100e3 * 0.1 / e_oed(120e6, 0.3);
    println!("settlement small {:.6e} m, large {:.6e} m, analytic {expect:.6e} m", out[0], out[1]);
    assert!((out[1] - out[0]).abs() < 0.005 * out[0]);
    assert!((out[1] - expect).abs() < 0.01 * expect);
}
