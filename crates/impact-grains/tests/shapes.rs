//! Grain shapes: the shipped meshes are a deterministic generation; generated grains are
//! closed, convex, outward, at their sieve size; the parameters act as documented.

mod common;

use impact_dem::trimesh::TriMesh;
use impact_grains::obj::{SHIPPED_COUNT, shipped_meshes};
use impact_grains::{GrainShapeParams, ballast_grain, convex_hull, grain_dimensions};
use nalgebra::Vector3;

/// The ten files in examples/meshes/ are byte-for-byte a fresh generation with the
/// documented seed (regenerate: `cargo run --release -p impact-grains --example
/// ballast_meshes`).
#[test]
fn shipped_meshes_equal_a_fresh_generation() {
    let fresh = shipped_meshes().unwrap();
    assert_eq!(fresh.len(), SHIPPED_COUNT);
    for (name, text) in &fresh {
        let path = common::shipped_dir().join(name);
        let shipped = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(shipped == *text, "{name} differs from a fresh generation");
    }
}

/// Each shipped mesh reads back, is closed and outward (positive volume), convex (every
/// vertex on or behind every face plane), has 40 mm intermediate dimension (to the 1e-9 m
/// rounding of the file) and elongation/flatness of its dimensions in the documented ranges
/// (hull of points on an ellipsoid with ratios 0.6-0.9, pulled in by up to 35 %: measured
/// ratios stay within 0.45-1).
#[test]
fn shipped_meshes_are_closed_convex_ballast_size() {
    for k in 1..=SHIPPED_COUNT {
        let path = common::shipped_dir().join(format!("ballast_{k:02}.obj"));
        let mesh = TriMesh::read(&path).unwrap();
        mesh.check_closed().unwrap();
        let vol = mesh.signed_volume();
        assert!(vol > 1e-5 && vol < 6e-5, "volume {vol}");
        let n_tri = mesh.triangles().len();
        assert!((60..=400).contains(&n_tri), "{n_tri} triangles");
        let v = mesh.vertices();
        for (t, tri) in mesh.triangles().iter().enumerate() {
            let n = mesh.normal(t);
            let a = v[tri[0] as usize];
            for p in v {
                assert!(n.dot(&(p - a)) < 1e-8, "{k}: not convex at triangle {t}");
            }
        }
        let d = grain_dimensions(&mesh).unwrap();
        assert!((d.intermediate - 0.040).abs() < 1e-7, "{:?}", d);
        let (e, f) = (d.intermediate / d.long, d.short / d.intermediate);
        assert!((0.45..=1.0).contains(&e) && (0.45..=1.0).contains(&f), "{e} {f}");
    }
}

/// Same seed, same mesh; another seed, another mesh.
#[test]
fn generation_is_deterministic_per_seed() {
    let p = GrainShapeParams::default();
    let a = ballast_grain(&p, 11, "a").unwrap();
    let b = ballast_grain(&p, 11, "a").unwrap();
    let c = ballast_grain(&p, 12, "a").unwrap();
    assert_eq!(a.vertices(), b.vertices());
    assert_eq!(a.triangles(), b.triangles());
    assert_ne!(a.vertices(), c.vertices());
}

/// Angularity control: more angularity leaves fewer points on the hull (larger facets), so
/// the mean vertex count over 10 seeds drops; elongation 0.5 gives longer grains than 1.0.
#[test]
fn angularity_and_elongation_act_as_documented() {
    let mean_vertices = |angularity: f64| {
        let p = GrainShapeParams { angularity, ..Default::default() };
        (0..10).map(|s| ballast_grain(&p, s, "g").unwrap().vertices().len()).sum::<usize>() as f64 / 10.0
    };
    let (smooth, sharp) = (mean_vertices(0.0), mean_vertices(0.6));
    assert!(sharp < 0.6 * smooth, "vertices {sharp} vs {smooth}");
    let ratio = |e: f64| {
        let p = GrainShapeParams { elongation: (e, e), flatness: (1.0, 1.0), angularity: 0.0, ..Default::default() };
        let d = grain_dimensions(&ballast_grain(&p, 3, "g").unwrap()).unwrap();
        d.intermediate / d.long
    };
    let (r05, r10) = (ratio(0.5), ratio(1.0));
    assert!((r05 - 0.5).abs() < 0.05 && r10 > 0.85, "{r05} {r10}");
}

/// Bad parameters are refused with their name.
#[test]
fn bad_parameters_are_refused() {
    let bad = [
        GrainShapeParams { size: -1.0, ..Default::default() },
        GrainShapeParams { elongation: (0.9, 0.5), ..Default::default() },
        GrainShapeParams { points: 3, ..Default::default() },
        GrainShapeParams { angularity: 1.0, ..Default::default() },
    ];
    for (p, word) in bad.iter().zip(["size", "elongation", "points", "angularity"]) {
        let e = ballast_grain(p, 1, "g").unwrap_err().to_string();
        assert!(e.contains(word), "{e}");
    }
}

/// Convex hull of the 8 corners of a unit cube plus interior and face-centre points: only the
/// corners are kept, 12 outward triangles, volume 1 (analytic).
#[test]
fn hull_of_cube_points_is_the_cube() {
    let mut pts: Vec<Vector3<f64>> =
        (0..8).map(|i| Vector3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64)).collect();
    pts.push(Vector3::new(0.5, 0.5, 0.5));
    pts.push(Vector3::new(0.2, 0.7, 0.4));
    pts.push(Vector3::new(0.5, 0.5, 1.0)); // on a face: not a hull vertex
    let (v, t) = convex_hull(&pts).unwrap();
    assert_eq!(v.len(), 8);
    assert_eq!(t.len(), 12);
    let mesh = TriMesh::from_triangles("hull", v, t).unwrap();
    mesh.check_closed().unwrap();
    assert!((mesh.signed_volume() - 1.0).abs() < 1e-12);
    assert!(convex_hull(&pts[..3]).is_err());
    let flat: Vec<_> = (0..10).map(|i| Vector3::new(i as f64, (i * i) as f64, 0.0)).collect();
    assert!(convex_hull(&flat).is_err());
}
