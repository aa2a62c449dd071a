//! The membrane under internal pressure: an open cylinder with free ends (no axial stress)
//! has hoop stress p r / t and radial expansion p r^2 / (E t) (thin-shell theory; Timoshenko,
//! Theory of Plates and Shells). The paper's membrane (Table 3): 7 mm, 34.65 MPa, 0.42.

use impact_continuum::{ContinuumEnergy, Membrane, MembraneMaterial, MembraneSettings, Vec3};

fn pressurised(p: f64) -> (Membrane, f64, f64, usize) {
    let (r, h, nc, na) = (0.15, 0.3, 64, 16);
    let settings = MembraneSettings { local_damping: 0.7, ..MembraneSettings::default() };
    let mut m = Membrane::cylinder(r, h, 0.0, nc, na, MembraneMaterial::paper(), settings).unwrap();
    // Symmetry planes x = 0 and y = 0 remove the rigid modes; the base ring is a z roller.
    for j in 0..=na {
        for k in 0..nc {
            let id = j * nc + k;
            let mut fix = [false, j == 0, j == 0];
            fix[1] = k == 0 || k == nc / 2;
            fix[0] = k == nc / 4 || k == 3 * nc / 4;
            fix[2] = j == 0;
            m.fix_node(id, fix).unwrap();
        }
    }
    m.set_pressure(p);
    let dt = m.stable_time_step();
    for _ in 0..4000 {
        m.step(dt).unwrap();
    }
    // Sub-cycled advance (2 sub-steps each) must hold the pressure, not accumulate it.
    for _ in 0..2000 {
        assert_eq!(m.advance(2.0 * dt).unwrap(), 2);
    }
    (m, r, h, nc)
}

/// Hoop stress and radial expansion within 3% (free ends), and the energy balance closes.
#[test]
fn pressurised_cylinder_matches_thin_shell_theory() {
    let p = 10e3;
    let (m, r, h, nc) = pressurised(p);
    let mat = *m.material();
    let expansion = p * r * r / (mat.young * mat.thickness);
    let hoop = p * r / mat.thickness;
    // Mid-height ring.
    let j = 8;
    let mut u = 0.0;
    for k in 0..nc {
        let id = j * nc + k;
        let x = m.positions()[id];
        u += (x.x.hypot(x.y) - r) / nc as f64;
    }
    // Triangles of the mid-height band: hoop direction at their centroid.
    let mut s_hoop = 0.0;
    let mut s_axial = 0.0;
    let mut count = 0.0;
    for (t, tri) in m.triangles().iter().enumerate() {
        let c = tri.iter().fold(Vec3::zeros(), |a, &n| a + m.positions()[n as usize]) / 3.0;
        if (c.z - 0.5 * h).abs() > 0.02 {
            continue;
        }
        let e = Vec3::new(-c.y, c.x, 0.0).normalize();
        let s = m.triangle_stress(t).unwrap();
        s_hoop += (e.transpose() * s * e)[0];
        s_axial += s[(2, 2)];
        count += 1.0;
    }
    s_hoop /= count;
    s_axial /= count;
    let u_err = (u - expansion).abs() / expansion;
    let s_err = (s_hoop - hoop).abs() / hoop;
    let en: &ContinuumEnergy = m.energy();
    println!(
        "expansion {u:.5e} m vs {expansion:.5e} m ({:.3}%), hoop {s_hoop:.1} Pa vs {hoop:.1} Pa ({:.3}%), axial {s_axial:.1} Pa, balance {:.2e}",
        u_err * 100.0,
        s_err * 100.0,
        en.relative_balance_error()
    );
    assert!(u_err < 0.03, "expansion error {u_err}");
    assert!(s_err < 0.03, "hoop stress error {s_err}");
    assert!(s_axial.abs() < 0.01 * hoop, "free ends carry no axial stress: {s_axial}");
    assert!(m.max_unbalanced_force() < 1e-3 * p * 0.015 * 0.019, "not in equilibrium");
    assert!(en.relative_balance_error() < 0.01, "balance {}", en.relative_balance_error());
}

/// Large rotation: a membrane turned rigidly by 90 degrees about x stays stress-free (the
/// Green-Lagrange strain is invariant under rotation; a small-strain membrane would not be).
#[test]
fn membrane_rotation_is_stress_free() {
    let mut m =
        Membrane::cylinder(0.15, 0.3, 0.0, 24, 6, MembraneMaterial::paper(), MembraneSettings::default()).unwrap();
    let steps = 1000;
    let dt = 0.5 * m.stable_time_step();
    let th = std::f64::consts::FRAC_PI_2 / steps as f64;
    let (c, s) = (th.cos(), th.sin());
    for _ in 0..steps {
        for i in 0..m.node_count() {
            let x = m.positions()[i];
            let next = Vec3::new(x.x, c * x.y - s * x.z, s * x.y + c * x.z);
            m.set_velocity(i, (next - x) / dt, [true; 3]).unwrap();
        }
        m.step(dt).unwrap();
    }
    let max = (0..m.triangles().len()).map(|t| m.triangle_stress(t).unwrap().abs().max()).fold(0.0, f64::max);
    let ymin = m.positions().iter().map(|p| p.y).fold(f64::MAX, f64::min);
    println!("rotated membrane: max stress {max:.3e} Pa, axis now along -y (y min {ymin:.4} m)");
    assert!((ymin + 0.3).abs() < 1e-9, "the axis turned onto -y");
    assert!(max < 1e-6 * MembraneMaterial::paper().young, "stress after a rigid rotation: {max}");
}
