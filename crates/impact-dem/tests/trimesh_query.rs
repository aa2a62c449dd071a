//! Point queries: nearest surface point (against brute force) and inside/outside by the
//! winding number (against analytic solids and the rock fixture).

use impact_dem::trimesh::{MeshQueryScratch, TriMesh, closest_point_on_triangle};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};

mod common;
mod shapes;
use common::lcg;
use shapes::unit_box;

fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z)
}

fn brute_distance(m: &TriMesh, p: &Vector3<f64>) -> f64 {
    let c = m.pose.inverse_transform_point(&(*p).into()).coords;
    m.triangles()
        .iter()
        .map(|t| {
            let [a, b, cc] = t.map(|i| m.vertices()[i as usize]);
            (closest_point_on_triangle(&c, &a, &b, &cc).0 - c).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Winding number of a closed outward mesh is 1 inside and 0 outside (Gauss: the solid
/// angle a closed surface subtends is 4 pi from inside, 0 from outside), to round-off
/// (1e-12), also for a posed (moved, turned) mesh.
#[test]
fn winding_number_inside_outside_box() {
    let mut m = unit_box();
    m.pose = Isometry3::from_parts(v(1.0, -2.0, 0.5).into(), UnitQuaternion::from_euler_angles(0.3, 0.2, 0.1));
    let mut rnd = lcg(3);
    for _ in 0..500 {
        let local = v(rnd(), rnd(), rnd()) * 3.0 - v(1.0, 1.0, 1.0);
        let p = m.pose.transform_point(&local.into()).coords;
        let inside = local.iter().all(|&x| x > 0.0 && x < 1.0);
        let w = m.winding_number(&p);
        let expect = if inside { 1.0 } else { 0.0 };
        assert!((w - expect).abs() < 1e-12, "{local}: {w}");
        assert_eq!(m.contains(&p), inside);
    }
}

/// Nearest point: on the box, (0.5, 0.5, 2) projects to the top face at distance 1 and
/// (2, 2, 2) to the corner at sqrt 3; on a rotated, shifted box, random points match a
/// brute-force minimum over all triangles exactly (the BVH prunes nothing it should not).
#[test]
fn nearest_point_matches_brute_force() {
    let mut m = unit_box();
    let mut s = MeshQueryScratch::default();
    let n = m.nearest_point(&v(0.5, 0.5, 2.0), &mut s).unwrap();
    assert!((n.point - v(0.5, 0.5, 1.0)).norm() < 1e-15 && (n.distance - 1.0).abs() < 1e-15);
    let n = m.nearest_point(&v(2.0, 2.0, 2.0), &mut s).unwrap();
    assert!((n.point - v(1.0, 1.0, 1.0)).norm() < 1e-15 && (n.distance - 3f64.sqrt()).abs() < 1e-15);
    assert!(m.nearest_point(&v(f64::NAN, 0.0, 0.0), &mut s).is_none());
    m.pose = Isometry3::from_parts(v(0.2, 0.1, -0.3).into(), UnitQuaternion::from_euler_angles(-0.4, 0.9, 0.2));
    let mut rnd = lcg(11);
    for _ in 0..300 {
        let p = v(rnd(), rnd(), rnd()) * 4.0 - v(2.0, 2.0, 2.0);
        let n = m.nearest_point(&p, &mut s).unwrap();
        assert!((n.distance - brute_distance(&m, &p)).abs() < 1e-14);
        assert!(((n.point - p).norm() - n.distance).abs() < 1e-14);
    }
}

/// The rock fixture (../shared/fixtures/meshes/rock1.obj): its centroid is inside (winding
/// 1), far points are outside (0), and nearest points match brute force. Skipped with a
/// message where ../shared is absent.
#[test]
fn rock_fixture_point_queries() {
    let base = std::env::var("IMPACT_SHARED_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|_| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared"));
    let path = base.join("fixtures/meshes/rock1.obj");
    if !path.exists() {
        eprintln!("SKIP: {} not found (set IMPACT_SHARED_DIR)", path.display());
        return;
    }
    let rock = TriMesh::read(&path).unwrap();
    let c = rock.mass_properties(1.0).unwrap().centroid;
    assert!((rock.winding_number(&c) - 1.0).abs() < 1e-12);
    assert!(rock.winding_number(&v(5.0, 5.0, 5.0)).abs() < 1e-12);
    let mut s = MeshQueryScratch::default();
    let mut rnd = lcg(5);
    let mut inside = 0;
    for _ in 0..400 {
        let p = v(rnd() - 0.5, rnd() - 0.2, rnd() - 0.5) * 1.4;
        let n = rock.nearest_point(&p, &mut s).unwrap();
        assert!((n.distance - brute_distance(&rock, &p)).abs() < 1e-14);
        let w = rock.winding_number(&p);
        assert!(w.abs() < 1e-9 || (w - 1.0).abs() < 1e-9, "winding {w} at {p}");
        inside += rock.contains(&p) as usize;
    }
    assert!(inside > 20 && inside < 380, "sample should straddle the surface: {inside}");
}
