//! Closest points and sphere-mesh contacts: Voronoi regions, flat and tilted planes,
//! no double counting at shared edges/vertices, concave corners, moving meshes, BVH
//! completeness against brute force.

use impact_dem::trimesh::{
    ContactFeature, MeshContact, MeshQueryScratch, TriMesh, TriangleFeature, closest_point_on_triangle,
};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

mod common;
mod shapes;
use shapes::{unit_box, uv_sphere_mapped};

/// A UV ball of `n` bands and the given radius [m].
fn uv_sphere(n: usize, radius: f64) -> TriMesh {
    uv_sphere_mapped(n, |p| p * radius)
}

fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z)
}

fn contacts(mesh: &TriMesh, c: Vector3<f64>, r: f64) -> Vec<MeshContact> {
    let mut s = MeshQueryScratch::default();
    let mut out = Vec::new();
    let n = mesh.sphere_contacts(&c, r, &mut s, &mut out);
    assert_eq!(n, out.len());
    out
}

/// Square [-1,1]^2 in the z = 0 plane of its own frame, two triangles sharing the diagonal
/// (-1,-1)-(1,1).
fn square() -> TriMesh {
    let verts = vec![v(-1.0, -1.0, 0.0), v(1.0, -1.0, 0.0), v(1.0, 1.0, 0.0), v(-1.0, 1.0, 0.0)];
    TriMesh::from_triangles("square", verts, vec![[0, 1, 2], [0, 2, 3]]).unwrap()
}

/// Each of the seven Voronoi regions of a triangle (Ericson 2005, sect. 5.1.5) gives the
/// expected feature and point: the foot in the face region, the vertex, or the orthogonal
/// projection on the edge.
#[test]
fn closest_point_each_voronoi_region() {
    let (a, b, c) = (v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0));
    let cases = [
        (v(0.2, 0.3, 1.0), TriangleFeature::Face, v(0.2, 0.3, 0.0)),
        (v(-1.0, -0.5, 0.5), TriangleFeature::Vertex(0), a),
        (v(2.0, -0.5, -0.3), TriangleFeature::Vertex(1), b),
        (v(-0.5, 2.0, 0.3), TriangleFeature::Vertex(2), c),
        (v(0.5, -1.0, 0.2), TriangleFeature::Edge(0), v(0.5, 0.0, 0.0)),
        (v(1.0, 1.0, 0.5), TriangleFeature::Edge(1), v(0.5, 0.5, 0.0)),
        (v(-1.0, 0.25, -2.0), TriangleFeature::Edge(2), v(0.0, 0.25, 0.0)),
    ];
    for (p, f, q) in cases {
        let (got, feat) = closest_point_on_triangle(&p, &a, &b, &c);
        assert_eq!(feat, f, "point {p}");
        assert!((got - q).norm() < 1e-15, "point {p}: {got} vs {q}");
    }
}

/// Against brute force: for random points and random triangles the returned point is no
/// farther than the closest of a dense barycentric sample (within the sample spacing), and
/// lies on the triangle (barycentric coordinates in [0, 1]).
#[test]
fn closest_point_beats_dense_sampling() {
    let mut s = 12345u64;
    let mut rnd = move || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 4.0 - 2.0
    };
    for _ in 0..200 {
        let (a, b, c) = (v(rnd(), rnd(), rnd()), v(rnd(), rnd(), rnd()), v(rnd(), rnd(), rnd()));
        let p = v(rnd(), rnd(), rnd());
        let (q, _) = closest_point_on_triangle(&p, &a, &b, &c);
        let n = 60;
        let mut best = f64::INFINITY;
        for i in 0..=n {
            for j in 0..=n - i {
                let (u, w) = (i as f64 / n as f64, j as f64 / n as f64);
                best = best.min((a + (b - a) * u + (c - a) * w - p).norm());
            }
        }
        assert!((q - p).norm() <= best + 1e-12);
        let scale = (b - a).norm().max((c - a).norm());
        assert!(best - (q - p).norm() < 0.1 * scale, "sample should get close");
        // Barycentric coordinates of q.
        let (e0, e1, d) = (b - a, c - a, q - a);
        let (d00, d01, d11, d20, d21) = (e0.dot(&e0), e0.dot(&e1), e1.dot(&e1), d.dot(&e0), d.dot(&e1));
        let den = d00 * d11 - d01 * d01;
        let bv = (d11 * d20 - d01 * d21) / den;
        let bw = (d00 * d21 - d01 * d20) / den;
        assert!(bv >= -1e-9 && bw >= -1e-9 && bv + bw <= 1.0 + 1e-9);
    }
}

/// A sphere resting on a tilted two-triangle square gets exactly one contact with the
/// analytic plane result: normal = plane normal, overlap = r - distance to the plane, point =
/// foot of the perpendicular; also when the foot is on the shared diagonal or at the centre
/// (shared by both triangles). Tilt via the mesh pose and via rotated vertices agree.
#[test]
fn sphere_on_tilted_square_matches_plane() {
    let rot = UnitQuaternion::from_euler_angles(0.5, -0.3, 0.2);
    let shift = v(0.3, -0.2, 1.5);
    let mut posed = square();
    posed.pose = Isometry3::from_parts(Translation3::from(shift), rot);
    let baked = {
        let s = square();
        let verts = s.vertices().iter().map(|p| rot * p + shift).collect();
        TriMesh::from_triangles("baked", verts, s.triangles().to_vec()).unwrap()
    };
    let n = rot * Vector3::z();
    let (r, depth) = (0.1, 0.013);
    for foot_local in [v(0.4, -0.3, 0.0), v(-0.5, 0.2, 0.0), v(0.3, 0.3, 0.0), v(0.0, 0.0, 0.0), v(-0.7, -0.7, 0.0)] {
        let foot = rot * foot_local + shift;
        let centre = foot + n * (r - depth);
        for mesh in [&posed, &baked] {
            let cs = contacts(mesh, centre, r);
            assert_eq!(cs.len(), 1, "foot {foot_local}: {cs:?}");
            assert!((cs[0].normal - n).norm() < 1e-12);
            assert!((cs[0].overlap - depth).abs() < 1e-12);
            assert!((cs[0].point - foot).norm() < 1e-12);
        }
        // The diagonal's points are reported as the shared edge, once.
        if foot_local.x == foot_local.y {
            assert!(matches!(
                contacts(&posed, centre, r)[0].feature,
                ContactFeature::Edge(_) | ContactFeature::Vertex(_)
            ));
        }
    }
    // Out of reach: no contact.
    assert!(contacts(&posed, shift + n * 0.1001, 0.1).is_empty());
}

/// No double count at a convex shared edge or vertex of a box: a sphere off the edge x = 1,
/// z = 1 at 45 degrees touches the edge once, with normal (1, 0, 1)/sqrt 2 and overlap
/// r - distance to the edge line; off the corner (1,1,1) along the diagonal, once with the
/// diagonal normal. Near a face centre one face contact.
#[test]
fn no_double_count_at_convex_edge_and_vertex() {
    let mesh = unit_box();
    let (r, d) = (0.2, 0.17);
    let dir = v(1.0, 0.0, 1.0).normalize();
    let cs = contacts(&mesh, v(1.0, 0.37, 1.0) + dir * d, r);
    assert_eq!(cs.len(), 1, "{cs:?}");
    assert!(matches!(cs[0].feature, ContactFeature::Edge(_)));
    assert!((cs[0].normal - dir).norm() < 1e-12 && (cs[0].overlap - (r - d)).abs() < 1e-12);
    assert!((cs[0].point - v(1.0, 0.37, 1.0)).norm() < 1e-12);

    let diag = v(1.0, 1.0, 1.0).normalize();
    let cs = contacts(&mesh, v(1.0, 1.0, 1.0) + diag * d, r);
    assert_eq!(cs.len(), 1, "{cs:?}");
    assert!(matches!(cs[0].feature, ContactFeature::Vertex(7)));
    assert!((cs[0].normal - diag).norm() < 1e-12);

    // Over a face diagonal (shared by the face's two triangles), near but inside the face.
    let cs = contacts(&mesh, v(0.5, 0.5, 1.15), r);
    assert_eq!(cs.len(), 1, "{cs:?}");
    assert!((cs[0].normal - Vector3::z()).norm() < 1e-12 && (cs[0].overlap - 0.05).abs() < 1e-12);
}

/// Concave corner: a sphere in the inside corner of a floor and a wall (an open L-shaped
/// mesh) touches both, each with its own plane's normal and overlap; a sphere over a thin
/// plate (two parallel squares 0.05 apart, r = 0.1) counts only the near face.
#[test]
fn concave_corner_keeps_both_faces_thin_plate_only_near_face() {
    let verts = vec![
        v(0.0, -1.0, 0.0),
        v(2.0, -1.0, 0.0),
        v(2.0, 1.0, 0.0),
        v(0.0, 1.0, 0.0), // floor
        v(0.0, -1.0, 2.0),
        v(0.0, 1.0, 2.0), // wall x = 0 (with floor edge 0-3)
    ];
    let tris = vec![[0, 1, 2], [0, 2, 3], [0, 3, 5], [0, 5, 4]];
    let l = TriMesh::from_triangles("L", verts, tris).unwrap();
    let r = 0.1;
    let cs = contacts(&l, v(0.08, 0.2, 0.09), r);
    assert_eq!(cs.len(), 2, "{cs:?}");
    let floor = cs.iter().find(|c| c.normal.z > 0.9).expect("floor contact");
    let wall = cs.iter().find(|c| c.normal.x > 0.9).expect("wall contact");
    assert!((floor.overlap - 0.01).abs() < 1e-12 && (wall.overlap - 0.02).abs() < 1e-12);
    assert_eq!(cs[0].overlap, wall.overlap, "deepest first");

    let sq = square();
    let mut verts = sq.vertices().to_vec();
    verts.extend(sq.vertices().iter().map(|p| p - v(0.0, 0.0, 0.05)));
    let plate = TriMesh::from_triangles("plate", verts, vec![[0, 1, 2], [0, 2, 3], [4, 6, 5], [4, 7, 6]]).unwrap();
    let cs = contacts(&plate, v(0.2, -0.1, 0.09), r);
    assert_eq!(cs.len(), 1, "{cs:?}");
    assert!((cs[0].overlap - 0.01).abs() < 1e-12 && cs[0].normal.z > 0.999);
}

/// Convex curved region: a sphere (r = 0.2) pressed into a finely meshed ball (R = 1, 48
/// bands, so the overlap patch covers many facets) gets ONE contact, and it is the brute-force
/// closest point over all triangles (the BVH misses nothing); the normal is radial to within
/// the facet angle. Random positions.
#[test]
fn convex_curved_mesh_one_contact_equal_to_brute_force() {
    let ball = uv_sphere(48, 1.0);
    let mut s = 7u64;
    let mut rnd = move || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut scratch = MeshQueryScratch::default();
    let mut out = Vec::new();
    for _ in 0..300 {
        let dir = v(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5).normalize();
        let r = 0.2;
        // At least 0.01 deep: the inscribed facets lie up to 1 - cos(pi/96) = 5e-4 inside R.
        let centre = dir * (1.0 + r - 0.01 - 0.04 * rnd());
        out.clear();
        let n = ball.sphere_contacts(&centre, r, &mut scratch, &mut out);
        assert_eq!(n, 1, "at {centre}: {out:?}");
        let best = ball
            .triangles()
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| ball.vertices()[i as usize]);
                (closest_point_on_triangle(&centre, &a, &b, &c).0 - centre).norm()
            })
            .fold(f64::INFINITY, f64::min);
        assert!((out[0].overlap - (r - best)).abs() < 1e-14);
        assert!(out[0].normal.dot(&dir) > (0.07f64).cos());
    }
}

/// A rigidly moving mesh: after `advance(dt)` with velocity u and angular velocity w the
/// contact moves with the mesh, and the reported contact velocity is u + w x (p - origin)
/// (rigid-body kinematics).
#[test]
fn moving_mesh_translates_contacts_and_reports_velocity() {
    let mut m = square();
    m.velocity = v(0.0, 0.0, -2.0);
    m.angular_velocity = v(0.0, 0.0, 0.5);
    let dt = 0.01;
    for _ in 0..10 {
        m.advance(dt);
    }
    assert!((m.pose.translation.vector - v(0.0, 0.0, -0.2)).norm() < 1e-12);
    assert!((m.pose.rotation.angle() - 0.05).abs() < 1e-12);
    let centre = v(0.3, 0.4, -0.2 + 0.09);
    let cs = contacts(&m, centre, 0.1);
    assert_eq!(cs.len(), 1);
    assert!((cs[0].overlap - 0.01).abs() < 1e-12);
    let p = cs[0].point;
    let expect = v(0.0, 0.0, -2.0) + v(0.0, 0.0, 0.5).cross(&(p - v(0.0, 0.0, -0.2)));
    assert!((cs[0].velocity - expect).norm() < 1e-12);
}

/// Concave smooth region: inside a cylinder of radius 0.15 m meshed with 256 facets (an open
/// tube), a sphere (r = 10 mm) pressed 1 mm into the wall overlaps several facets whose face
/// regions may all contain its centre; rule (b) keeps ONE contact, the brute-force deepest, with a
/// normal within a facet angle of the inward radial. With `smooth_angle = 0` the two facets at
/// a joint are counted separately (rule (b) is what makes the difference). Overlap matches the
/// analytic cylinder to the facet sagitta R (1 - cos(pi/256)) = 11 um.
#[test]
fn faceted_cylinder_inside_one_contact() {
    use std::f64::consts::PI;
    let (big_r, n, h) = (0.15, 256usize, 0.2);
    let mut verts = Vec::new();
    for j in 0..n {
        let a = 2.0 * PI * j as f64 / n as f64;
        verts.push(v(big_r * a.cos(), big_r * a.sin(), 0.0));
        verts.push(v(big_r * a.cos(), big_r * a.sin(), h));
    }
    let mut tris = Vec::new();
    for j in 0..n {
        let (a0, a1, b0, b1) =
            (2 * j as u32, 2 * j as u32 + 1, (2 * ((j + 1) % n)) as u32, (2 * ((j + 1) % n)) as u32 + 1);
        tris.push([a0, b1, b0]); // inward normals
        tris.push([a0, a1, b1]);
    }
    let mut tube = TriMesh::from_triangles("tube", verts, tris).unwrap();
    let (r, depth) = (0.01, 0.001);
    let mut unmerged = 0;
    for phi in [0.1234, 1.0, 2.5, 4.0, 2.0 * PI * 40.0 / n as f64] {
        let radial = v(f64::cos(phi), f64::sin(phi), 0.0);
        let centre = radial * (big_r - r + depth) + v(0.0, 0.0, 0.1);
        tube.smooth_angle = impact_dem::trimesh::DEFAULT_SMOOTH_ANGLE;
        let cs = contacts(&tube, centre, r);
        assert_eq!(cs.len(), 1, "phi {phi}: {cs:?}");
        let best = tube
            .triangles()
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| tube.vertices()[i as usize]);
                (closest_point_on_triangle(&centre, &a, &b, &c).0 - centre).norm()
            })
            .fold(f64::INFINITY, f64::min);
        assert!((cs[0].overlap - (r - best)).abs() < 1e-15);
        assert!((cs[0].overlap - depth).abs() < big_r * (1.0 - (PI / n as f64).cos()) + 1e-12);
        assert!(cs[0].normal.dot(&-radial) > (2.0 * PI / n as f64).cos());
        tube.smooth_angle = 0.0;
        unmerged = unmerged.max(contacts(&tube, centre, r).len());
    }
    assert!(unmerged > 1, "over a facet joint both facets' face regions hold the centre");
}

/// World bounds follow the pose: a unit box shifted by (1, 2, 3) spans [1,2]x[2,3]x[3,4].
#[test]
fn world_bounds_follow_pose() {
    let mut m = unit_box();
    m.pose = Isometry3::translation(1.0, 2.0, 3.0);
    let (lo, hi) = m.world_bounds();
    assert!((lo - v(1.0, 2.0, 3.0)).norm() < 1e-15 && (hi - v(2.0, 3.0, 4.0)).norm() < 1e-15);
}

/// Concave corner made by a convex edge: a sphere (r = 0.1) resting on a floor (z = 0) and
/// pressing against the top edge of a step (height 0.03, face x = 0, top z = 0.03, x < 0)
/// keeps BOTH contacts: the floor with normal +z and overlap r - z_c, the step edge with
/// normal (c - e)/|c - e| and overlap r - |c - e| (distance to a line). The edge contact is
/// deeper and its tangent plane has the floor point behind it, which is why a plain
/// "behind the tangent plane" rule would be wrong here.
#[test]
fn floor_and_step_edge_both_kept() {
    // Floor x in [0, 1], step top x in [-1, 0] at z = 0.03, riser x = 0, z in [0, 0.03].
    let verts = vec![
        v(0.0, -1.0, 0.0),
        v(1.0, -1.0, 0.0),
        v(1.0, 1.0, 0.0),
        v(0.0, 1.0, 0.0),
        v(0.0, -1.0, 0.03),
        v(0.0, 1.0, 0.03),
        v(-1.0, -1.0, 0.03),
        v(-1.0, 1.0, 0.03),
    ];
    let tris = vec![[0, 1, 2], [0, 2, 3], [0, 3, 5], [0, 5, 4], [4, 5, 7], [4, 7, 6]];
    let step = TriMesh::from_triangles("step", verts, tris).unwrap();
    let r = 0.1;
    let c = v(0.03, 0.1, 0.095);
    let cs = contacts(&step, c, r);
    assert_eq!(cs.len(), 2, "{cs:?}");
    let e = v(0.0, 0.1, 0.03);
    let n_edge = (c - e).normalize();
    assert!((cs[0].normal - n_edge).norm() < 1e-12, "deepest is the edge");
    assert!((cs[0].overlap - (r - (c - e).norm())).abs() < 1e-12);
    assert!(n_edge.dot(&(v(0.03, 0.1, 0.0) - e)) < 0.0, "floor point is behind the edge plane");
    assert!((cs[1].normal - Vector3::z()).norm() < 1e-12);
    assert!((cs[1].overlap - (r - 0.095)).abs() < 1e-12);
}

/// Batch queries: the same contacts as one-by-one queries, in sphere order, and bitwise
/// identical with 1, 2 and 4 rayon threads (determinism rule).
#[test]
fn batch_query_matches_single_and_is_thread_independent() {
    use impact_dem::trimesh::MeshContactBatch;
    let ball = uv_sphere(32, 0.5);
    let mut s = 99u64;
    let mut rnd = move || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let n = 3000;
    let centres: Vec<_> = (0..n).map(|_| v(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5) * 1.6).collect();
    let radii: Vec<_> = (0..n).map(|_| 0.02 + 0.05 * rnd()).collect();
    let mut single = Vec::new();
    for (i, (c, &r)) in centres.iter().zip(&radii).enumerate() {
        single.extend(contacts(&ball, *c, r).into_iter().map(|m| (i as u32, m)));
    }
    assert!(single.len() > 100, "too few contacts to be a test: {}", single.len());
    let mut runs = Vec::new();
    for threads in [1, 2, 4] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let mut batch = MeshContactBatch::default();
        pool.install(|| {
            batch.query(&ball, &centres, &radii);
            batch.query(&ball, &centres, &radii); // reuse of warm buffers
        });
        runs.push(batch.contacts.clone());
    }
    assert_eq!(runs[0], single);
    assert_eq!(runs[0], runs[1]);
    assert_eq!(runs[0], runs[2]);
}

/// Numbers in [-0.5, 0.5) from the seeded generator of the common helpers.
fn uniform_centred(seed: u64) -> impl FnMut() -> f64 {
    let mut u = common::lcg(seed);
    move || u() - 0.5
}

/// Candidate lists with a skin give exactly the contacts of fresh BVH queries, step after
/// step, while spheres random-walk and the mesh translates and turns (the skin only prunes
/// triangles farther than radius + skin, which the rule never sees).
#[test]
fn skin_lists_match_fresh_queries_on_moving_scene() {
    use impact_dem::trimesh::MeshContactBatch;
    let mut ball = uv_sphere(24, 0.5);
    ball.velocity = v(0.01, -0.02, 0.0);
    ball.angular_velocity = v(0.0, 0.3, 0.5);
    let mut rnd = uniform_centred(4242u64);
    let n = 700;
    let mut centres: Vec<_> = (0..n)
        .map(|_| {
            let d = v(rnd(), rnd(), rnd()).normalize();
            d * (0.5 + 0.04 * rnd())
        })
        .collect();
    let radii: Vec<_> = (0..n).map(|_| 0.03 + 0.01 * rnd()).collect();
    let (mut fresh, mut listed) = (MeshContactBatch::default(), MeshContactBatch::default());
    listed.skin = 0.01;
    let mut total = 0;
    for _ in 0..200 {
        fresh.query(&ball, &centres, &radii);
        listed.query(&ball, &centres, &radii);
        assert_eq!(fresh.contacts, listed.contacts);
        total += fresh.contacts.len();
        for c in &mut centres {
            *c += v(rnd(), rnd(), rnd()) * 0.002;
        }
        ball.advance(0.01);
    }
    assert!(total > 10_000, "too few contacts to be a test: {total}");
}

/// Candidate lists on a deformable mesh (`set_deformed`, as the coupled membrane and zone
/// faces): the mesh breathes radially by 3 skins while spheres sit still just outside its
/// rest surface, and the listed query still gives exactly the contacts of fresh BVH queries
/// (the lists must be rebuilt for the surface's motion, not only for the spheres').
#[test]
fn skin_lists_match_fresh_queries_on_deforming_mesh() {
    use impact_dem::trimesh::MeshContactBatch;
    let mut ball = uv_sphere(24, 0.5);
    let rest: Vec<_> = ball.vertices().to_vec();
    let mut rnd = uniform_centred(777u64);
    let n = 500;
    let centres: Vec<_> = (0..n).map(|_| v(rnd(), rnd(), rnd()).normalize() * (0.53 + 0.02 * rnd())).collect();
    let radii = vec![0.02; n];
    let skin = 0.005;
    let (mut fresh, mut listed) = (MeshContactBatch::default(), MeshContactBatch::default());
    listed.skin = skin;
    let (mut total, mut seen_without) = (0, false);
    for step in 0..400 {
        let grow = 1.0 + 3.0 * skin / 0.5 * (1.0 - (step as f64 * 0.02).cos());
        let pos: Vec<_> = rest.iter().map(|p| p * grow).collect();
        let vel = vec![Vector3::zeros(); pos.len()];
        assert!(ball.set_deformed(&pos, &vel));
        fresh.query(&ball, &centres, &radii);
        listed.query(&ball, &centres, &radii);
        assert_eq!(fresh.contacts, listed.contacts, "step {step}");
        total += fresh.contacts.len();
        seen_without |= fresh.contacts.is_empty();
    }
    assert!(seen_without, "the rest surface must be clear of the spheres");
    assert!(total > 10_000, "too few contacts to be a test: {total}");
}

/// A mesh riding on a spinning, moving rigid body: its pose is the body pose times the
/// offset, and the velocity reported at a contact equals the body's rigid velocity field
/// v + w x (p - x) there (rigid-body kinematics).
#[test]
fn mesh_attached_to_body_moves_with_it() {
    use impact_dem::rigid::RigidBody;
    let mut body = RigidBody::new(590.0, Vector3::new(10.0, 12.0, 15.0), v(0.1, 0.2, 0.5)).unwrap();
    body.orientation = UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3);
    body.velocity = v(0.0, 0.0, -1.7);
    body.set_angular_velocity(v(0.3, -0.2, 0.1));
    let offset = Isometry3::from_parts(Translation3::new(0.0, 0.0, -0.05), UnitQuaternion::identity());
    let mut plate = square();
    plate.attach_to(&body, &offset);
    let n = plate.normal(0);
    let foot = plate.world_vertex(0) * 0.25 + plate.world_vertex(2) * 0.75;
    let cs = contacts(&plate, foot + n * 0.009, 0.01);
    assert_eq!(cs.len(), 1);
    assert!((cs[0].point - foot).norm() < 1e-12);
    assert!((cs[0].velocity - body.point_velocity(&cs[0].point)).norm() < 1e-12);
    let origin = body.position + body.orientation * v(0.0, 0.0, -0.05);
    assert!((plate.pose.translation.vector - origin).norm() < 1e-15);
}
