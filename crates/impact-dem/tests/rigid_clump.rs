//! Clump templates: union-of-spheres mass properties, principal axes, member kinematics and
//! member-load summation, against analytic values.

use impact_dem::rigid::{
    Clump, ClumpTemplate, MassProperties, UnionGrid, principal_inertia, sum_member_loads, union_of_spheres_properties,
};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use std::f64::consts::PI;

const RHO: f64 = 2500.0;

/// Two equal touching spheres (radius r, centres at +-r on x) share one point, so the union's
/// mass is 2 m and, by the parallel-axis theorem, I_xx = 2 (2/5 m r^2),
/// I_yy = I_zz = 2 (2/5 m r^2 + m r^2) with m = rho 4/3 pi r^3. The union integral must agree
/// within 0.5 % (it does to about 1e-4).
#[test]
fn two_touching_spheres_match_parallel_axis_theorem() {
    let r = 0.02;
    let c = [Vector3::new(-r, 0.0, 0.0), Vector3::new(r, 0.0, 0.0)];
    let p = union_of_spheres_properties(&c, &[r, r], RHO, UnionGrid::default()).unwrap();
    let m = RHO * 4.0 / 3.0 * PI * r.powi(3);
    let ixx = 2.0 * 0.4 * m * r * r;
    let iyy = 2.0 * (0.4 * m * r * r + m * r * r);
    let rel = |a: f64, b: f64| (a - b).abs() / b;
    println!(
        "mass {:e}, Ixx {:e}, Iyy {:e}, Izz {:e}",
        rel(p.mass, 2.0 * m),
        rel(p.inertia[(0, 0)], ixx),
        rel(p.inertia[(1, 1)], iyy),
        rel(p.inertia[(2, 2)], iyy)
    );
    assert!(rel(p.mass, 2.0 * m) < 5e-3);
    assert!(rel(p.inertia[(0, 0)], ixx) < 5e-3);
    assert!(rel(p.inertia[(1, 1)], iyy) < 5e-3);
    assert!(rel(p.inertia[(2, 2)], iyy) < 5e-3);
    assert!(p.centroid.norm() < 1e-6 * r);
    let offdiag = p.inertia[(0, 1)].abs() + p.inertia[(0, 2)].abs() + p.inertia[(1, 2)].abs();
    assert!(offdiag < 1e-6 * ixx);
}

/// Overlapping equal spheres at distance d < 2r: union volume = 2 (4/3 pi r^3) minus the lens
/// pi (4r + d)(2r - d)^2 / 12 (spherical-cap formula); the overlap must be counted once.
/// Tolerance 0.2 %.
#[test]
fn overlapping_spheres_count_the_lens_once() {
    let (r, d) = (0.01, 0.012);
    let c = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.3 * d, 0.4 * d, (1.0f64 - 0.25).sqrt() * d)];
    let p = union_of_spheres_properties(&c, &[r, r], RHO, UnionGrid::default()).unwrap();
    let lens = PI * (4.0 * r + d) * (2.0 * r - d).powi(2) / 12.0;
    let v = 2.0 * 4.0 / 3.0 * PI * r.powi(3) - lens;
    let rel = (p.volume - v).abs() / v;
    println!("union volume rel error {rel:e}");
    assert!(rel < 2e-3);
    // By symmetry the centroid is the midpoint.
    assert!((p.centroid - (c[0] + c[1]) / 2.0).norm() < 1e-5 * r);
}

/// Principal axes of a rotated tensor are recovered: for I = R diag(1, 2, 2.5) R^T the
/// moments come back ascending and the axes equal R's columns up to sign (spectral theorem).
#[test]
fn principal_axes_of_rotated_tensor_recovered() {
    let r = UnitQuaternion::from_euler_angles(0.7, -0.3, 2.1);
    let m = r.to_rotation_matrix();
    let i = m.matrix() * Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, 2.5)) * m.matrix().transpose();
    let p = principal_inertia(&i).unwrap();
    assert!((p.moments - Vector3::new(1.0, 2.0, 2.5)).norm() < 1e-12);
    let got = p.axes.to_rotation_matrix();
    for k in 0..3 {
        let dot = got.matrix().column(k).dot(&m.matrix().column(k)).abs();
        assert!(dot > 1.0 - 1e-12, "axis {k}: |dot| = {dot}");
    }
    assert!((got.matrix().determinant() - 1.0).abs() < 1e-12);
}

/// A three-sphere clump built along the axes and the same clump turned by R: same principal
/// moments (to the grid accuracy, 1e-3) and principal axes turned by R (within 1e-3 rad).
#[test]
fn principal_axes_of_rotated_clump_recovered() {
    let c0 = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.03, 0.0, 0.0), Vector3::new(0.0, 0.015, 0.0)];
    let radii = [0.012, 0.01, 0.008];
    let rot = UnitQuaternion::from_euler_angles(0.5, 0.9, -1.3);
    let shift = Vector3::new(0.1, -0.2, 0.05);
    let c1: Vec<_> = c0.iter().map(|c| rot * c + shift).collect();
    let t0 = ClumpTemplate::from_sphere_union(&c0, &radii, RHO, UnionGrid::default()).unwrap();
    let t1 = ClumpTemplate::from_sphere_union(&c1, &radii, RHO, UnionGrid::default()).unwrap();
    let rel = (t0.principal.moments - t1.principal.moments).norm() / t0.principal.moments.norm();
    assert!(rel < 1e-3, "moments differ by {rel}");
    let a0 = (rot * t0.principal.axes).to_rotation_matrix();
    let a1 = t1.principal.axes.to_rotation_matrix();
    for k in 0..3 {
        let dot = a0.matrix().column(k).dot(&a1.matrix().column(k)).abs();
        assert!(dot > (1e-3f64).cos(), "axis {k}: |dot| = {dot}");
    }
    // Body-frame offsets do not depend on how the template was placed (up to the sign
    // convention of each principal axis).
    for (o0, o1) in t0.offsets.iter().zip(&t1.offsets) {
        let d = (o0.abs() - o1.abs()).norm();
        assert!(d < 1e-3 * 0.03, "offset differs by {d} m: {o0} vs {o1}");
    }
}

/// Member kinematics: world positions are x + R r_body and velocities v + omega x r; over a
/// small step the positions move by the velocity times dt (first-order Taylor, error
/// O(omega^2 r dt^2)).
#[test]
fn member_velocities_are_rigid_body_field() {
    let c = [Vector3::new(-0.01, 0.0, 0.0), Vector3::new(0.01, 0.005, 0.0), Vector3::new(0.0, 0.0, 0.012)];
    let t = ClumpTemplate::from_sphere_union(&c, &[0.008, 0.008, 0.006], RHO, UnionGrid { cells: 100 }).unwrap();
    let mut clump = Clump::new(&t, Vector3::new(1.0, 2.0, 3.0), UnitQuaternion::identity()).unwrap();
    // Placed members equal the input centres shifted by (position - centroid).
    for (p, ci) in clump.positions().iter().zip(&c) {
        let expect = ci - t.properties.centroid + Vector3::new(1.0, 2.0, 3.0);
        assert!((p - expect).norm() < 1e-12);
    }
    clump.body.velocity = Vector3::new(0.1, -0.2, 0.3);
    clump.body.set_angular_velocity(Vector3::new(3.0, -1.0, 2.0));
    clump.update_members();
    let p0 = clump.positions().to_vec();
    let v0 = clump.velocities().to_vec();
    let dt = 1e-6;
    clump.body.advance(dt);
    clump.update_members();
    for i in 0..clump.len() {
        let fd = (clump.positions()[i] - p0[i]) / dt;
        assert!((fd - v0[i]).norm() < 1e-4 * v0[i].norm(), "member {i}: {fd} vs {}", v0[i]);
    }
}

/// Summing member loads: a couple of equal and opposite forces gives zero net force and the
/// torque d x F; a member moment adds directly (statics).
#[test]
fn member_loads_sum_to_force_and_torque() {
    let centre = Vector3::new(1.0, 1.0, 1.0);
    let pos = [centre + Vector3::new(0.1, 0.0, 0.0), centre - Vector3::new(0.1, 0.0, 0.0)];
    let f = [Vector3::new(0.0, 5.0, 0.0), Vector3::new(0.0, -5.0, 0.0)];
    let m = [Vector3::new(0.0, 0.0, 0.25), Vector3::zeros()];
    let (force, torque) = sum_member_loads(&centre, &pos, &f, &m);
    assert!(force.norm() < 1e-15);
    assert!((torque - Vector3::new(0.0, 0.0, 0.2 * 5.0 + 0.25)).norm() < 1e-12);
}

/// Given mass properties (e.g. from a mesh) are used as is; bad member lists are errors.
#[test]
fn template_with_given_properties_and_errors() {
    let props = MassProperties {
        mass: 3.0,
        volume: 1.2e-3,
        centroid: Vector3::new(0.0, 0.0, 0.01),
        inertia: Matrix3::from_diagonal(&Vector3::new(2e-3, 1e-3, 2.5e-3)),
    };
    let c = [Vector3::zeros(), Vector3::new(0.0, 0.0, 0.02)];
    let t = ClumpTemplate::with_properties(&c, &[0.01, 0.01], props).unwrap();
    assert!((t.principal.moments - Vector3::new(1e-3, 2e-3, 2.5e-3)).norm() < 1e-15);
    let b = t.body(Vector3::zeros(), UnitQuaternion::identity()).unwrap();
    assert_eq!(b.mass(), 3.0);
    assert!(ClumpTemplate::with_properties(&c, &[0.01], props).is_err());
    assert!(ClumpTemplate::with_properties(&[], &[], props).is_err());
    assert!(ClumpTemplate::from_sphere_union(&c, &[0.01, -1.0], RHO, UnionGrid::default()).is_err());
    let bad = MassProperties { inertia: Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 5.0)), ..props };
    assert!(ClumpTemplate::with_properties(&c, &[0.01, 0.01], bad).is_err());
}

/// The union integral is bitwise identical for 1, 2 and 4 rayon threads (determinism rule:
/// rows are computed in parallel and summed in row order).
#[test]
fn union_integral_is_thread_count_independent() {
    let c = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.011, 0.003, -0.002), Vector3::new(-0.004, 0.012, 0.006)];
    let radii = [0.01, 0.008, 0.009];
    let runs: Vec<MassProperties> = [1, 2, 4]
        .iter()
        .map(|&t| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build().unwrap();
            pool.install(|| union_of_spheres_properties(&c, &radii, RHO, UnionGrid::default()).unwrap())
        })
        .collect();
    assert_eq!(runs[0], runs[1]);
    assert_eq!(runs[0], runs[2]);
    assert!(union_of_spheres_properties(&c, &radii, RHO, UnionGrid { cells: 1 }).is_err());
    assert!(union_of_spheres_properties(&c, &radii, RHO, UnionGrid { cells: 1_000_000 }).is_err());
}
