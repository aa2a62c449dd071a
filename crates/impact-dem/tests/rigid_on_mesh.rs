//! Integration of the two modules as the core will use them: a clump (dumbbell of two
//! spheres) dropped tilted onto a mesh floor settles flat under gravity, with loads summed
//! from member-mesh contacts.

use impact_dem::rigid::{Clump, ClumpTemplate, UnionGrid};
use impact_dem::trimesh::{MeshContact, MeshQueryScratch, TriMesh};
use nalgebra::{UnitQuaternion, Vector3};

/// Static equilibrium (statics, no reference needed beyond Newton's laws): a dumbbell of
/// mass m on a flat floor with a linear normal spring kn per contact rests level with each
/// member carrying m g / 2, so each overlap is m g / (2 kn) (within 1 %) and the body is at
/// rest. It starts 5 mm up and tilted 0.3 rad, so levelling needs the member torques summed
/// correctly; each member keeps one contact although the floor is two triangles and a member
/// sits over their shared diagonal.
#[test]
fn tilted_dumbbell_settles_level_on_mesh_floor() {
    let (r, rho, kn, g) = (0.01, 2500.0, 2.0e5, Vector3::new(0.0, 0.0, -9.81));
    let centres = [Vector3::new(-0.02, 0.0, 0.0), Vector3::new(0.02, 0.0, 0.0)];
    let template = ClumpTemplate::from_sphere_union(&centres, &[r, r], rho, UnionGrid::default()).unwrap();
    let tilt = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 0.3);
    let mut clump = Clump::new(&template, Vector3::new(0.0, 0.0, 0.02 * 0.3f64.sin() + r + 0.005), tilt).unwrap();
    clump.body.local_damping = 0.7;
    let floor = TriMesh::from_triangles(
        "floor",
        vec![
            Vector3::new(-1.0, -1.0, 0.0),
            Vector3::new(1.0, -1.0, 0.0),
            Vector3::new(1.0, 1.0, 0.0),
            Vector3::new(-1.0, 1.0, 0.0),
        ],
        vec![[0, 1, 2], [0, 2, 3]],
    )
    .unwrap();
    // Shift the floor so that its diagonal (y = x in the mesh frame) passes under the
    // level rest position of member 0, (x, y) = (-0.02, 0).
    let mut floor = floor;
    floor.pose = nalgebra::Isometry3::translation(-0.02, 0.0, 0.0);

    let m = clump.body.mass();
    let dt = 2e-5;
    let mut scratch = MeshQueryScratch::default();
    let mut found: Vec<MeshContact> = Vec::new();
    let mut forces = vec![Vector3::zeros(); clump.len()];
    let mut moments = vec![Vector3::zeros(); clump.len()];
    let mut counts = vec![0usize; clump.len()];
    for _ in 0..40_000 {
        // 1. member kinematics from the body; 2. mesh contacts per member; 3. sum loads;
        // 4. advance the body.
        clump.update_members();
        for i in 0..clump.len() {
            found.clear();
            counts[i] = floor.sphere_contacts(&clump.positions()[i], clump.radii()[i], &mut scratch, &mut found);
            forces[i] = Vector3::zeros();
            moments[i] = Vector3::zeros();
            for c in &found {
                let f = c.normal * (kn * c.overlap);
                forces[i] += f;
                moments[i] += (c.point - clump.positions()[i]).cross(&f);
            }
        }
        clump.body.clear_loads();
        clump.body.force = m * g;
        clump.add_member_loads(&forces, &moments);
        clump.body.advance(dt);
    }
    clump.update_members();
    let expect = m * 9.81 / (2.0 * kn);
    for (i, (p, count)) in clump.positions().iter().zip(&counts).enumerate() {
        let overlap = r - p.z;
        assert_eq!(*count, 1, "member {i}");
        assert!((overlap - expect).abs() / expect < 0.01, "member {i}: overlap {overlap:e} vs {expect:e}");
    }
    let axis = clump.positions()[1] - clump.positions()[0];
    assert!(axis.z.abs() / axis.norm() < 1e-3, "not level: {axis}");
    assert!(clump.body.velocity.norm() < 1e-4 && clump.body.angular_velocity().norm() < 1e-2);
}
