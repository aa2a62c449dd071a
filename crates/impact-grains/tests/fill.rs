//! Sphere filling: cube, sphere and ellipsoid meshes against their analytic volume and
//! inertia; the external rock fixture; determinism across thread counts; templates.

mod common;

use impact_dem::rigid::UnionGrid;
use impact_dem::trimesh::{MeshQueryScratch, TriMesh};
use impact_grains::{
    BondedClusterTemplate, FillParams, SphereFill, fill_mesh, fill_quality, grown_to_volume, rigid_clump_template,
};
use nalgebra::Vector3;

const GRID: UnionGrid = UnionGrid { cells: 300 };

/// Every sphere lies inside the mesh: centre inside and at least r - (one voxel) from the
/// surface (radii are exact surface distances at voxel centres).
fn assert_inside(mesh: &TriMesh, fill: &SphereFill) {
    let mut s = MeshQueryScratch::default();
    for (c, &r) in fill.centres.iter().zip(&fill.radii) {
        assert!(mesh.contains(c));
        let d = mesh.nearest_point(c, &mut s).unwrap().distance;
        assert!(d >= r - 1e-12 * r, "sphere r {r} sticks out: distance {d}");
    }
}

/// Cube, edge 40 mm: the first sphere is the inscribed one (radius L/2 to 1e-3, the pattern
/// search removes the voxel snapping); the fill converges to the cube's volume L^3 and
/// principal inertia L^5/6 per unit density (analytic, via the mesh): at 40 spheres (overlap
/// 0.5) the union holds over 77 % of the volume and 62 % of each moment, at 300 spheres over
/// 89 % and 82 % (measured 0.795/0.67 and 0.908/0.85: the corners fill slowly); the centroid
/// stays within 1 % of the size.
#[test]
fn cube_fill_volume_and_inertia() {
    let l = 0.040;
    let mesh = common::cube(l);
    for (n, vol, inertia) in [(40, 0.77, 0.62), (300, 0.89, 0.82)] {
        let fill = fill_mesh(&mesh, &FillParams::new(n, 0.2e-3)).unwrap();
        assert_eq!(fill.radii.len(), n);
        assert_inside(&mesh, &fill);
        assert!((fill.radii[0] - l / 2.0).abs() <= 1e-3 * l, "{}", fill.radii[0]);
        let q = fill_quality(&mesh, &fill, GRID).unwrap();
        println!("cube {n} spheres: {q:?}");
        assert!(q.volume_ratio > vol && q.volume_ratio <= 1.0, "{q:?}");
        for r in q.inertia_ratios.iter() {
            assert!(*r > inertia && *r <= 1.0, "{q:?}");
        }
        assert!(q.relative_centroid_offset < 0.01, "{q:?}");
    }
}

/// Sphere of radius 20 mm (icosphere, 1280 triangles): one sphere suffices; its radius is the
/// polyhedron's inscribed radius (>= 99 % of R for this tessellation) so the volume and
/// inertia ratios are those of a ball of 0.99 R or more: over 0.96 and 0.94.
#[test]
fn sphere_fill_is_one_ball() {
    let r = 0.020;
    let mesh = common::ellipsoid(Vector3::repeat(r), 3);
    let fill = fill_mesh(&mesh, &FillParams::new(1, 1e-3)).unwrap();
    assert_inside(&mesh, &fill);
    assert!(fill.radii[0] > 0.98 * r, "{}", fill.radii[0]);
    let q = fill_quality(&mesh, &fill, GRID).unwrap();
    println!("sphere 1 ball: r {} {q:?}", fill.radii[0]);
    assert!(q.volume_ratio > 0.94 && q.volume_ratio <= 1.0, "{q:?}");
    for x in q.inertia_ratios.iter() {
        assert!(*x > 0.92 && *x <= 1.0, "{q:?}");
    }
    assert!(q.relative_centroid_offset < 0.02);
}

/// Ellipsoid 30 x 20 x 12 mm semi-axes (mesh volume within 2 % of the analytic 4/3 pi abc):
/// 30 spheres hold over 77 % of the volume and 65 % of each principal moment, 300 spheres
/// over 90 % and 85 % (measured 0.80/0.68 and 0.91/0.86).
#[test]
fn ellipsoid_fill_volume_and_inertia() {
    let mesh = common::ellipsoid(Vector3::new(0.030, 0.020, 0.012), 3);
    let exact = 4.0 / 3.0 * std::f64::consts::PI * 0.030 * 0.020 * 0.012;
    assert!((mesh.signed_volume() - exact).abs() < 0.02 * exact);
    for (n, vol, inertia) in [(30, 0.77, 0.65), (300, 0.90, 0.85)] {
        let fill = fill_mesh(&mesh, &FillParams::new(n, 0.2e-3)).unwrap();
        assert_inside(&mesh, &fill);
        let q = fill_quality(&mesh, &fill, GRID).unwrap();
        println!("ellipsoid {n} spheres: {q:?}");
        assert!(q.volume_ratio > vol && q.volume_ratio <= 1.0, "{q:?}");
        for x in q.inertia_ratios.iter() {
            assert!(*x > inertia && *x <= 1.0, "{q:?}");
        }
        assert!(q.relative_centroid_offset < 0.01);
    }
}

/// The rock fixture (../shared/fixtures/meshes/rock1.obj, Project Chrono), scaled to about
/// 50 mm, with 20 spheres: numbers printed; the fill must keep the spheres inside, reach 20
/// spheres and cover over 60 % of the volume.
#[test]
fn rock_fixture_fill_report() {
    let Some(path) = common::rock_path() else {
        eprintln!("SKIP: ../shared/fixtures/meshes/rock1.obj not found (set IMPACT_SHARED_DIR)");
        return;
    };
    let mut mesh = TriMesh::read(&path).unwrap();
    mesh.scale(0.04);
    let fill = fill_mesh(&mesh, &FillParams::new(20, 0.5e-3)).unwrap();
    assert_eq!(fill.radii.len(), 20);
    assert_inside(&mesh, &fill);
    let q = fill_quality(&mesh, &fill, GRID).unwrap();
    println!(
        "rock1 (x0.04) 20 spheres: radii {:.2}-{:.2} mm, volume ratio {:.3}, inertia ratios {:.3?}, \
         centroid offset {:.2} mm ({:.3} of d_eq)",
        fill.radii[19] * 1e3,
        fill.radii[0] * 1e3,
        q.volume_ratio,
        q.inertia_ratios.as_slice(),
        q.centroid_offset * 1e3,
        q.relative_centroid_offset
    );
    assert!(q.volume_ratio > 0.6 && q.volume_ratio <= 1.0, "{q:?}");
}

/// Same input, identical spheres, for 1 and 3 rayon threads (distance field computed in
/// parallel rows, reduced in a fixed order).
#[test]
fn fill_is_deterministic_across_thread_counts() {
    let mesh = TriMesh::read(common::shipped_dir().join("ballast_03.obj")).unwrap();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| fill_mesh(&mesh, &FillParams::new(25, 0.5e-3)).unwrap())
    };
    let (a, b, c) = (run(1), run(3), run(1));
    assert_eq!(a, b);
    assert_eq!(a, c);
}

/// More spheres never fill less; more overlap fills more at the same count.
#[test]
fn fill_improves_with_count_and_overlap() {
    let mesh = TriMesh::read(common::shipped_dir().join("ballast_01.obj")).unwrap();
    let ratio = |n: usize, overlap: f64| {
        let mut p = FillParams::new(n, 0.3e-3);
        p.overlap = overlap;
        let f = fill_mesh(&mesh, &p).unwrap();
        fill_quality(&mesh, &f, GRID).unwrap().volume_ratio
    };
    let (r10, r40) = (ratio(10, 0.5), ratio(40, 0.5));
    let (o0, o7) = (ratio(20, 0.0), ratio(20, 0.7));
    println!("ballast_01: 10 spheres {r10:.3}, 40 spheres {r40:.3}; 20 spheres overlap 0 {o0:.3}, 0.7 {o7:.3}");
    assert!(r40 > r10 + 0.05);
    assert!(o7 > o0);
}

/// Templates: the rigid clump carries the mesh's mass (density 2500 kg/m^3, Table 2) and
/// principal moments; the bonded cluster of a shipped grain is one piece, its bonds join
/// exactly the touching/overlapping pairs, and its member density restores the mesh mass.
#[test]
fn clump_and_bonded_cluster_templates() {
    let mesh = TriMesh::read(common::shipped_dir().join("ballast_05.obj")).unwrap();
    let fill = fill_mesh(&mesh, &FillParams::new(20, 0.5e-3)).unwrap();
    let props = mesh.mass_properties(2500.0).unwrap();
    let clump = rigid_clump_template(&mesh, &fill, 2500.0).unwrap();
    assert_eq!(clump.properties.mass, props.mass);
    assert_eq!(clump.radii.len(), 20);
    let cluster = BondedClusterTemplate::new(&mesh, &fill, 2500.0, 0.0).unwrap();
    assert_eq!(cluster.pieces, 1, "{} pieces", cluster.pieces);
    let n = cluster.radii.len();
    let mut expected = 0;
    for i in 0..n {
        for j in i + 1..n {
            let d = (cluster.centres[i] - cluster.centres[j]).norm();
            if d <= cluster.radii[i] + cluster.radii[j] {
                expected += 1;
                assert!(cluster.bonds.binary_search(&[i as u32, j as u32]).is_ok());
            }
        }
    }
    assert_eq!(cluster.bonds.len(), expected);
    for (b, &[i, j]) in cluster.bonds.iter().enumerate() {
        let (i, j) = (i as usize, j as usize);
        let d = (cluster.centres[i] - cluster.centres[j]).norm();
        assert!((cluster.initial_overlaps[b] - (cluster.radii[i] + cluster.radii[j] - d)).abs() < 1e-15);
    }
    // A scaled fill is the fill of the scaled mesh (mass x s^3 for the clump).
    let mut big = mesh.clone();
    big.scale(1.5);
    let big_clump = rigid_clump_template(&big, &fill.scaled(1.5), 2500.0).unwrap();
    assert!((big_clump.properties.mass - 3.375 * props.mass).abs() < 1e-9 * props.mass);
    assert!((big_clump.radii[0] - 1.5 * fill.radii[0]).abs() < 1e-15);
    let vol: f64 = cluster.radii.iter().map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3)).sum();
    assert!((cluster.member_density * vol - props.mass).abs() < 1e-12 * props.mass);
    println!(
        "ballast_05: 20 spheres, {} bonds, member density {:.0} kg/m^3",
        cluster.bonds.len(),
        cluster.member_density
    );
    // Centres are relative to the mesh centroid.
    let mean: Vector3<f64> = cluster.centres.iter().sum::<Vector3<f64>>() / n as f64;
    assert!(mean.norm() < 0.01);
}

/// Bad controls and open meshes are refused with a message.
#[test]
fn bad_fill_input_is_refused() {
    let mesh = common::cube(0.04);
    let mut p = FillParams::new(10, 1e-3);
    p.overlap = 1.0;
    assert!(fill_mesh(&mesh, &p).unwrap_err().to_string().contains("overlap"));
    let p = FillParams::new(10, 0.05); // larger than the cube
    assert!(fill_mesh(&mesh, &p).unwrap_err().to_string().contains("no sphere"));
    let open = TriMesh::from_triangles("open", mesh.vertices().to_vec(), mesh.triangles()[..10].to_vec()).unwrap();
    assert!(fill_mesh(&open, &FillParams::new(5, 1e-3)).is_err());
}

/// A fill grown to its mesh's volume. One sphere in a cube of edge L is the inscribed one
/// (radius L/2); grown to the cube's volume its radius is (3/(4 pi))^(1/3) L = 0.62035 L
/// (analytic: a sphere of volume L^3), to the union quadrature's error (1e-3). Ten
/// overlapping spheres in a shipped ballast grain grow by one factor to a union of the grain's
/// volume (checked on a finer grid than the one grown on) and of 0.9 of it, the centres kept.
#[test]
fn a_fill_grown_to_the_mesh_volume() {
    let l = 0.040;
    let cube = common::cube(l);
    let one = fill_mesh(&cube, &FillParams::new(1, 0.2e-3)).unwrap();
    let grown = grown_to_volume(&cube, &one, 1.0, UnionGrid { cells: 200 }).unwrap();
    let exact = (3.0 / (4.0 * std::f64::consts::PI)).cbrt() * l;
    assert!((grown.radii[0] - exact).abs() <= 1e-3 * exact, "{} against {exact}", grown.radii[0]);
    assert_eq!(grown.centres, one.centres);

    let rock = TriMesh::read(&common::shipped_dir().join("ballast_01.obj")).unwrap();
    let (lo, hi) = rock.world_bounds();
    let fill = fill_mesh(&rock, &FillParams::new(10, 0.01 * (hi - lo).min())).unwrap();
    let before = fill_quality(&rock, &fill, GRID).unwrap().volume_ratio;
    assert!(before < 0.9, "the inscribed fill already holds {before} of the volume");
    for target in [1.0, 0.9] {
        let g = grown_to_volume(&rock, &fill, target, UnionGrid { cells: 200 }).unwrap();
        let f = g.radii[0] / fill.radii[0];
        assert!(f > 1.0);
        for (a, b) in g.radii.iter().zip(&fill.radii) {
            assert!((a / b - f).abs() <= 1e-12 * f, "one factor for every sphere");
        }
        let after = fill_quality(&rock, &g, GRID).unwrap().volume_ratio;
        assert!((after - target).abs() <= 5e-3, "grown to {after} of the volume, asked {target}");
    }
    for bad in [0.0, -1.0, 3.0, f64::NAN] {
        assert!(grown_to_volume(&rock, &fill, bad, GRID).is_err(), "{bad} accepted");
    }
}
