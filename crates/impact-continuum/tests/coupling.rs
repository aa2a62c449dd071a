//! Nodal force sharing on facets (paper eq. 7-8, Appendix A, generalised to 3D): the nodal
//! forces from the shape-function weights sum to the contact force and reproduce its moment
//! about any point (statics of a rigid facet), for random contact points on quad facets of the
//! layered cylinder (O-grid top, side), their triangle split, and membrane triangles; the facet
//! velocity at a point reproduces a rigid-body velocity field exactly (linear completeness).

mod common;
use common::*;
use impact_continuum::{
    ContinuumModel, CouplingSurface, CylinderSpec, FacetWeights, HexMesh, LayerSpec, Membrane, MembraneMaterial,
    MembraneSettings, ModelSettings, Vec3, ZoneDamping,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn layered() -> ContinuumModel {
    let spec = CylinderSpec {
        radius: 0.15,
        base_z: 0.0,
        core_divisions: 3,
        ring_divisions: 2,
        core_fraction: 0.45,
        layers: vec![
            LayerSpec { name: "subgrade".into(), thickness: 0.05, material: 0, elements: 2 },
            LayerSpec { name: "capping".into(), thickness: 0.1, material: 1, elements: 2 },
            LayerSpec { name: "real".into(), thickness: 0.01, material: 2, elements: 2 },
        ],
    };
    let mesh = HexMesh::cylinder(&spec).unwrap();
    let mats =
        vec![subgrade_mc(ZoneDamping::default()), capping_elastic(ZoneDamping::default()), mat(ZoneDamping::default())];
    ContinuumModel::new(mesh, mats, ModelSettings::default()).unwrap()
}

/// Resultant and moment (about `o`) of the nodal forces of `w` for force `f`.
fn resultant(w: &FacetWeights, x: &[Vec3], f: &Vec3, o: &Vec3) -> (Vec3, Vec3) {
    let mut sum = Vec3::zeros();
    let mut mom = Vec3::zeros();
    for a in 0..w.count {
        let fa = f * w.weights[a];
        sum += fa;
        mom += (x[w.nodes[a] as usize] - o).cross(&fa);
    }
    (sum, mom)
}

fn check(w: &FacetWeights, x: &[Vec3], f: &Vec3, point: &Vec3, rng: &mut ChaCha8Rng) {
    let o = Vec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
    let (sum, mom) = resultant(w, x, f, &o);
    let expect = (point - o).cross(f);
    let scale = f.norm() * (point - o).norm().max(1.0);
    assert!((sum - f).norm() < 1e-12 * f.norm(), "sum {sum:?} vs {f:?}");
    assert!((mom - expect).norm() < 1e-10 * scale, "moment {mom:?} vs {expect:?}");
    assert!((w.weights[..w.count].iter().sum::<f64>() - 1.0).abs() < 1e-13);
}

/// Random points on quad facets (top and side), on their triangles, and on membrane triangles.
#[test]
fn shared_forces_keep_sum_and_moment() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut m = layered();
    let x = m.positions().to_vec();
    let mut tested = 0;
    for set in ["top", "side", "bottom", "interface_capping_real"] {
        for f in m.face_set(set).unwrap().to_vec() {
            let ids = m.facet_nodes(f).unwrap().to_vec();
            // A random interior point via random natural coordinates.
            let (s, t): (f64, f64) = (rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            let n = [(1.0 - s) * (1.0 - t), (1.0 + s) * (1.0 - t), (1.0 + s) * (1.0 + t), (1.0 - s) * (1.0 + t)]
                .map(|v| 0.25 * v);
            let p = (0..4).fold(Vec3::zeros(), |a, k| a + x[ids[k] as usize] * n[k]);
            let force =
                Vec3::new(rng.random_range(-1e3..1e3), rng.random_range(-1e3..1e3), rng.random_range(-1e3..1e3));
            let w = m.apply_point_force(f, &p, &force).unwrap();
            check(&w, &x, &force, &p, &mut rng);
            // Triangle split: the point lies in one of the two triangles.
            for tri in m.facet_triangles(f).unwrap() {
                if let Ok(wt) = m.triangle_weights(tri, &p) {
                    if wt.weights[..3].iter().all(|&v| v >= -1e-12) {
                        check(&wt, &x, &force, &p, &mut rng);
                    }
                }
            }
            tested += 1;
        }
    }
    assert!(tested > 50);
    // A point off the facet plane is projected onto it; far outside it is refused.
    let f0 = m.face_set("top").unwrap()[0];
    let nrm = m.facet_normal(f0).unwrap();
    assert!((nrm - Vec3::z()).norm() < 1e-12, "top normal {nrm:?}");
    let ids = m.facet_nodes(f0).unwrap().to_vec();
    let c = ids.iter().fold(Vec3::zeros(), |a, &i| a + x[i as usize]) / 4.0;
    let w = m.facet_weights(f0, &(c + nrm * 1e-3)).unwrap();
    assert!((w.point - c).norm() < 1e-12);
    assert!(m.facet_weights(f0, &(c + Vec3::new(1.0, 0.0, 0.0))).is_err());
    // Membrane triangles.
    let mut mem =
        Membrane::cylinder(0.15, 0.3, 0.0, 24, 6, MembraneMaterial::paper(), MembraneSettings::default()).unwrap();
    let xm = mem.positions().to_vec();
    for f in 0..mem.facet_count() {
        let ids = mem.facet_nodes(f).unwrap().to_vec();
        let (mut a, mut b): (f64, f64) = (rng.random_range(0.0..1.0), rng.random_range(0.0..1.0));
        if a + b > 1.0 {
            (a, b) = (1.0 - a, 1.0 - b);
        }
        let p = x_at(&xm, &ids, 1.0 - a - b, a, b);
        let force = Vec3::new(rng.random_range(-1e2..1e2), rng.random_range(-1e2..1e2), rng.random_range(-1e2..1e2));
        let w = mem.apply_point_force(f, &p, &force).unwrap();
        check(&w, &xm, &force, &p, &mut rng);
    }
}

fn x_at(x: &[Vec3], ids: &[u32], a: f64, b: f64, c: f64) -> Vec3 {
    x[ids[0] as usize] * a + x[ids[1] as usize] * b + x[ids[2] as usize] * c
}

/// A rigid-body velocity field v = v0 + w x r set on the nodes is interpolated exactly.
#[test]
fn facet_velocity_reproduces_rigid_motion() {
    let mut m = layered();
    let v0 = Vec3::new(0.1, -0.2, 0.3);
    let w = Vec3::new(1.0, 2.0, -0.5);
    for i in 0..m.node_count() {
        let r = m.positions()[i];
        m.set_velocity(i, v0 + w.cross(&r), [false; 3]).unwrap();
    }
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for &f in m.face_set("top").unwrap().iter().chain(m.face_set("side").unwrap()) {
        let ids = m.facet_nodes(f).unwrap().to_vec();
        let (s, t): (f64, f64) = (rng.random_range(0.0..1.0), rng.random_range(0.0..1.0));
        let x = m.positions();
        let p = x[ids[0] as usize] * ((1.0 - s) * (1.0 - t))
            + x[ids[1] as usize] * (s * (1.0 - t))
            + x[ids[2] as usize] * (s * t)
            + x[ids[3] as usize] * ((1.0 - s) * t);
        let v = m.facet_velocity_at(f, &p).unwrap();
        assert!((v - (v0 + w.cross(&p))).norm() < 1e-12, "facet {f}");
    }
}

/// A face set exported as a triangle surface: two outward triangles per quad facet, vertices
/// mapping back to the model's nodes; a force on a surface triangle keeps sum and moment.
#[test]
fn face_set_surface_for_a_mesh_wall() {
    let mut m = layered();
    let surf = m.face_set_surface("side").unwrap();
    assert_eq!(surf.triangles.len(), 2 * m.face_set("side").unwrap().len());
    assert!(surf.nodes.windows(2).all(|w| w[0] < w[1]));
    let x = m.positions().to_vec();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for (t, f) in surf.triangles.iter().zip(&surf.facets) {
        let ids = t.map(|k| surf.nodes[k as usize]);
        let p = (x[ids[0] as usize] + x[ids[1] as usize] + x[ids[2] as usize]) / 3.0;
        let n = (x[ids[1] as usize] - x[ids[0] as usize]).cross(&(x[ids[2] as usize] - x[ids[0] as usize])).normalize();
        assert!(n.dot(&m.facet_normal(*f).unwrap()) > 0.999, "triangle orientation");
        let force = Vec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        let w = m.apply_triangle_point_force(ids, &p, &force).unwrap();
        check(&w, &x, &force, &p, &mut rng);
    }
}
