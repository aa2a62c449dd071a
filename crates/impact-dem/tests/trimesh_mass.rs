//! Mass properties of closed meshes (divergence theorem) against analytic solids, topology
//! checks naming the bad edge, and the external rock fixture.

use impact_dem::rigid::{ClumpTemplate, principal_inertia};
use impact_dem::trimesh::{MeshError, TopologyError, TriMesh};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use std::f64::consts::PI;

mod shapes;
use shapes::{boxed, uv_sphere_mapped as uv_sphere};

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Rectangular box a x b x c: V = abc, centroid at the centre, I_xx = m (b^2 + c^2)/12 etc.,
/// no products of inertia (any mechanics text). Exact up to round-off (1e-12).
#[test]
fn box_mass_properties_exact() {
    let (a, b, c, rho) = (0.3, 0.5, 0.7, 2650.0);
    let o = Vector3::new(10.0, -4.0, 2.5);
    let p = boxed(a, b, c, o).mass_properties(rho).unwrap();
    let m = rho * a * b * c;
    assert!(rel(p.volume, a * b * c) < 1e-12);
    assert!((p.centroid - (o + Vector3::new(a, b, c) / 2.0)).norm() < 1e-12);
    let expect = Matrix3::from_diagonal(&Vector3::new(b * b + c * c, a * a + c * c, a * a + b * b)) * (m / 12.0);
    assert!((p.inertia - expect).norm() / expect.norm() < 1e-12, "{}", p.inertia);
}

/// Right tetrahedron (0, a e1, b e2, c e3): V = abc/6, centroid (a, b, c)/4, and by direct
/// integration over the slices x = const, integral x^2 dV = a^3 b c/60 and
/// integral x y dV = a^2 b^2 c/120, so about the centroid I_xx = 3/80 m (b^2 + c^2) and
/// I_xy = +1/80 m a b (tensor entry -integral x y + m cx cy). Tolerance 1e-12.
#[test]
fn tetrahedron_mass_properties_exact() {
    let (a, b, c, rho) = (1.0, 2.0, 3.0, 1000.0);
    let v = vec![Vector3::zeros(), Vector3::new(a, 0.0, 0.0), Vector3::new(0.0, b, 0.0), Vector3::new(0.0, 0.0, c)];
    let t = vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
    let mesh = TriMesh::from_triangles("tet", v, t).unwrap();
    let p = mesh.mass_properties(rho).unwrap();
    let vol = a * b * c / 6.0;
    let m = rho * vol;
    assert!(rel(p.volume, vol) < 1e-12);
    assert!((p.centroid - Vector3::new(a, b, c) / 4.0).norm() < 1e-12);
    let expect = Matrix3::new(
        3.0 / 80.0 * m * (b * b + c * c),
        m * a * b / 80.0,
        m * a * c / 80.0,
        m * a * b / 80.0,
        3.0 / 80.0 * m * (a * a + c * c),
        m * b * c / 80.0,
        m * a * c / 80.0,
        m * b * c / 80.0,
        3.0 / 80.0 * m * (a * a + b * b),
    );
    assert!((p.inertia - expect).norm() / expect.norm() < 1e-12, "{}\n{}", p.inertia, expect);
}

/// Fine UV sphere and a turned, shifted ellipsoid (semi-axes 0.03, 0.02, 0.015 m): volume
/// 4/3 pi abc and principal moments m (b^2 + c^2)/5 etc. (solid ellipsoid). The inscribed
/// polyhedron converges as O(n^-2): with n = 200 bands the error is about 1e-4, it falls
/// fourfold when n doubles, and the Richardson extrapolation (4 V_200 - V_100)/3 matches the
/// analytic sphere to 1e-6 (volume and inertia), so what is left is discretisation.
#[test]
fn sphere_and_ellipsoid_mass_properties_converge() {
    let rho = 2500.0;
    let v_sphere = 4.0 / 3.0 * PI;
    let i_sphere = 0.4 * rho * v_sphere;
    let p100 = uv_sphere(100, |x| x).mass_properties(rho).unwrap();
    let p200 = uv_sphere(200, |x| x).mass_properties(rho).unwrap();
    let (e100, e200) = (rel(p100.volume, v_sphere), rel(p200.volume, v_sphere));
    let i200 = rel(p200.inertia[(2, 2)], i_sphere);
    let v_ext = (4.0 * p200.volume - p100.volume) / 3.0;
    let i_ext = (4.0 * p200.inertia[(0, 0)] - p100.inertia[(0, 0)]) / 3.0;
    println!(
        "sphere volume rel err n=100 {e100:e}, n=200 {e200:e}, extrapolated {:e}; inertia n=200 {i200:e}, extrapolated {:e}",
        rel(v_ext, v_sphere),
        rel(i_ext, i_sphere)
    );
    assert!(e200 < 1.5e-4 && i200 < 3e-4 && p200.centroid.norm() < 1e-12);
    assert!((e100 / e200 - 4.0).abs() < 0.2, "volume error ratio {}", e100 / e200);
    assert!(rel(v_ext, v_sphere) < 1e-6 && rel(i_ext, i_sphere) < 1e-6);

    let (a, b, c) = (0.03, 0.02, 0.015);
    let rot = UnitQuaternion::from_euler_angles(0.4, -1.1, 0.7);
    let shift = Vector3::new(0.5, 0.2, -0.1);
    let mesh = uv_sphere(200, |x| rot * Vector3::new(a * x.x, b * x.y, c * x.z) + shift);
    let p = mesh.mass_properties(rho).unwrap();
    let v = 4.0 / 3.0 * PI * a * b * c;
    let m = rho * v;
    assert!(rel(p.volume, v) < 1.5e-4);
    assert!((p.centroid - shift).norm() < 1e-12);
    let pr = principal_inertia(&p.inertia).unwrap();
    let expect = [m * (b * b + c * c) / 5.0, m * (a * a + c * c) / 5.0, m * (a * a + b * b) / 5.0];
    // Ascending: the axis with semi-axis a has the largest moment.
    let expect = Vector3::new(expect[0], expect[1], expect[2]);
    let mut sorted = [expect[0], expect[1], expect[2]];
    sorted.sort_by(f64::total_cmp);
    for (k, (got, want)) in pr.moments.iter().zip(sorted).enumerate() {
        assert!(rel(*got, want) < 3e-4, "moment {k}: {got} vs {want}");
    }
    // The smallest-moment principal axis is the long semi-axis a, turned by rot.
    let axis0 = pr.axes * Vector3::x();
    assert!(axis0.dot(&(rot * Vector3::x())).abs() > 1.0 - 1e-8);
}

/// Topology: a box missing a face reports an open edge; a flipped face reports the edge with
/// inconsistent orientation; mass properties refuse both, and an inside-out mesh.
#[test]
fn topology_errors_name_the_edge() {
    let good = boxed(1.0, 1.0, 1.0, Vector3::zeros());
    good.check_closed().unwrap();
    let v = good.vertices().to_vec();
    let mut t = good.triangles().to_vec();
    t.remove(3);
    let open = TriMesh::from_triangles("open", v.clone(), t).unwrap();
    let e = open.check_closed().unwrap_err();
    assert!(matches!(e, TopologyError::OpenEdge { .. }), "{e:?}");
    assert!(matches!(open.mass_properties(1.0), Err(MeshError::Topology { .. })));

    let mut t = good.triangles().to_vec();
    t[5].swap(0, 1);
    let flipped = TriMesh::from_triangles("flipped", v.clone(), t).unwrap();
    match flipped.check_closed().unwrap_err() {
        TopologyError::InconsistentOrientation { a, b, t1, t2, .. } => {
            let tri = flipped.triangles()[5];
            assert!(tri.contains(&a) && tri.contains(&b), "edge {a}-{b} not on triangle 5");
            assert!(t1 == 5 || t2 == 5);
        }
        e => panic!("expected orientation error, got {e:?}"),
    }

    let inside_out: Vec<[u32; 3]> = good.triangles().iter().map(|t| [t[0], t[2], t[1]]).collect();
    let io = TriMesh::from_triangles("inside-out", v.clone(), inside_out).unwrap();
    assert!(matches!(io.mass_properties(1.0), Err(MeshError::NonPositiveVolume { .. })));

    let mut t = good.triangles().to_vec();
    t.push([0, 2, 3]);
    let nm = TriMesh::from_triangles("nm", v, t).unwrap();
    assert!(matches!(nm.check_closed(), Err(TopologyError::NonManifoldEdge { count: 3, .. })));
}

fn rock_path() -> Option<std::path::PathBuf> {
    let base = std::env::var("IMPACT_SHARED_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|_| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared"));
    let p = base.join("fixtures/meshes/rock1.obj");
    p.exists().then_some(p)
}

/// The external rock fixture (../shared/fixtures/meshes/rock1.obj, Project Chrono, 42
/// vertices, 80 triangles, volume about 0.456 per its SOURCE.md) loads, is a closed
/// consistently oriented 2-manifold, and its volume is positive and equals the signed
/// tetrahedra sum taken from the origin (sum of a . (b x c) / 6, computed here
/// independently) to 1e-12. Skipped with a message where ../shared is absent.
#[test]
fn rock_fixture_is_closed_with_positive_volume() {
    let Some(path) = rock_path() else {
        eprintln!("SKIP: ../shared/fixtures/meshes/rock1.obj not found (set IMPACT_SHARED_DIR)");
        return;
    };
    let mut mesh = TriMesh::read(&path).unwrap();
    assert_eq!(mesh.triangles().len(), 80);
    assert_eq!(mesh.vertices().len(), 42);
    mesh.check_closed().unwrap();
    let p = mesh.mass_properties(2650.0).unwrap();
    let tet_sum: f64 = mesh
        .triangles()
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.vertices()[i as usize]);
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum();
    println!("rock1 volume {} (tet sum {tet_sum}), centroid {:?}", p.volume, p.centroid);
    assert!(p.volume > 0.0);
    assert!(rel(p.volume, tet_sum) < 1e-12);
    assert!(rel(p.volume, 0.456) < 0.01);
    principal_inertia(&p.inertia).unwrap();
    // Scaled to ballast size (x 0.05: about 60 mm long) the volume scales by 0.05^3 and the
    // inertia by 0.05^5 (dimensional analysis).
    mesh.scale(0.05);
    assert!(rel(mesh.signed_volume(), tet_sum * 0.05f64.powi(3)) < 1e-12);
    let ps = mesh.mass_properties(2650.0).unwrap();
    assert!((ps.inertia - p.inertia * 0.05f64.powi(5)).norm() < 1e-12 * p.inertia.norm() * 0.05f64.powi(5));
    // A grain template: member spheres inside, mass properties from the mesh (the path the
    // ballast grains take). Its body carries exactly the mesh's mass and principal moments.
    let centres = [ps.centroid, ps.centroid + Vector3::new(0.01, 0.0, 0.0)];
    let template = ClumpTemplate::with_properties(&centres, &[0.008, 0.006], ps).unwrap();
    let body = template.body(Vector3::new(0.0, 0.0, 0.1), UnitQuaternion::identity()).unwrap();
    assert!(rel(body.mass(), 2650.0 * tet_sum * 0.05f64.powi(3)) < 1e-12);
    let pr = principal_inertia(&ps.inertia).unwrap();
    assert_eq!(body.principal_inertia(), pr.moments);
    // World inertia of the placed body equals the mesh tensor (identity placement).
    assert!((body.world_inertia() - ps.inertia).norm() < 1e-9 * ps.inertia.norm());
    assert!((template.offsets[0].norm()) < 1e-15);
}
