//! Grains cut into bonded rigid fragments (`fragment_grain`): a rod of four touching spheres
//! splits into two two-sphere clumps with the analytic mass and inertia of two touching
//! spheres and one bond between them; a shipped ballast grain's grown ten-sphere fill cut into
//! 2 and 3 slabs keeps the grain's mass, slabs ordered along the long axis, bonds only across
//! slabs, one piece; cut into as many fragments as members it bonds the pairs the bonded
//! cluster bonds; out-of-range counts are refused.

mod common;

use impact_dem::rigid::{MassProperties, UnionGrid, union_of_spheres_properties};
use impact_dem::trimesh::TriMesh;
use impact_grains::{BondedClusterTemplate, FillParams, SphereFill, fill_mesh, fragment_grain, grown_to_volume};
use nalgebra::Vector3;
use std::f64::consts::PI;

const GRID: UnionGrid = UnionGrid { cells: 400 };

#[test]
fn a_rod_of_four_spheres_splits_into_two_touching_pairs() {
    let r = 0.01;
    let centres: Vec<Vector3<f64>> = (0..4).map(|k| Vector3::new((2 * k) as f64 * r - 3.0 * r, 0.0, 0.0)).collect();
    let fill = SphereFill { centres, radii: vec![r; 4], voxel_size: 0.0 };
    let density = 2650.0;
    let props = union_of_spheres_properties(&fill.centres, &fill.radii, density, GRID).unwrap();
    let g = fragment_grain(&props, &fill, 2, 0.0, GRID).unwrap();
    assert_eq!(g.members, vec![vec![0, 1], vec![2, 3]]);
    assert_eq!(g.bonds, vec![[1, 2]], "only the touching pair across the cut");
    assert_eq!(g.pieces, 1);
    // Two touching spheres of mass m: I about the rod axis 2 (2/5 m r^2), across it
    // 2 (2/5 m r^2 + m r^2) (parallel axes at r from the pair's centre).
    let m = density * 4.0 / 3.0 * PI * r.powi(3);
    for (f, x) in g.fragments.iter().zip([-2.0 * r, 2.0 * r]) {
        let p = &f.properties;
        assert!((p.mass - 2.0 * m).abs() < 1e-3 * m, "mass {} vs {}", p.mass, 2.0 * m);
        assert!((p.centroid - Vector3::new(x, 0.0, 0.0)).norm() < 1e-4 * r, "{:?}", p.centroid);
        let (axial, across) = (0.8 * m * r * r, 2.0 * (0.4 + 1.0) * m * r * r);
        assert!((f.principal.moments.x - axial).abs() < 2e-3 * axial, "{} vs {axial}", f.principal.moments.x);
        assert!((f.principal.moments.z - across).abs() < 2e-3 * across, "{} vs {across}", f.principal.moments.z);
    }
    let total: f64 = g.fragments.iter().map(|f| f.properties.mass).sum();
    assert!((total - props.mass).abs() < 1e-12 * props.mass);
}

/// The shipped grain ballast_01 filled with 10 spheres grown to its volume (as the paper
/// sample's grains), and its mesh's mass properties.
fn shipped_grain() -> (MassProperties, SphereFill) {
    let rock = TriMesh::read(&common::shipped_dir().join("ballast_01.obj")).unwrap();
    let (lo, hi) = rock.world_bounds();
    let fill = fill_mesh(&rock, &FillParams::new(10, 0.01 * (hi - lo).min())).unwrap();
    let grown = grown_to_volume(&rock, &fill, 1.0, UnionGrid { cells: 200 }).unwrap();
    (rock.mass_properties(2700.0).unwrap(), grown)
}

#[test]
fn a_shipped_grain_cut_into_slabs_along_its_long_axis() {
    let (props, fill) = shipped_grain();
    let axis = props.principal().unwrap().axes * Vector3::x();
    for count in [2, 3] {
        let g = fragment_grain(&props, &fill, count, 0.0, GRID).unwrap();
        assert_eq!(g.fragments.len(), count);
        let total: f64 = g.fragments.iter().map(|f| f.properties.mass).sum();
        assert!((total - props.mass).abs() < 1e-12 * props.mass, "{total} vs {}", props.mass);
        let mut all: Vec<usize> = g.members.iter().flatten().copied().collect();
        all.sort_unstable();
        assert_eq!(all, (0..10).collect::<Vec<_>>(), "every member in one fragment");
        // Slabs in order along the long axis.
        let along = |k: usize| axis.dot(&(fill.centres[k] - props.centroid));
        for w in g.members.windows(2) {
            let hi = w[0].iter().map(|&k| along(k)).fold(f64::MIN, f64::max);
            let lo = w[1].iter().map(|&k| along(k)).fold(f64::MAX, f64::min);
            assert!(hi <= lo, "slab ends at {hi}, the next starts at {lo}");
        }
        // Bonds join members of different fragments, and hold the grain together.
        let order: Vec<usize> = g.members.iter().flatten().copied().collect();
        let fragment_of = |pos: u32| g.members.iter().position(|m| m.contains(&order[pos as usize])).unwrap();
        assert!(!g.bonds.is_empty());
        for &[a, b] in &g.bonds {
            assert!(a < b);
            assert_ne!(fragment_of(a), fragment_of(b));
        }
        assert_eq!(g.pieces, 1, "{count} fragments: the grown members overlap across every cut");
    }
}

#[test]
fn as_many_fragments_as_members_bond_the_bonded_cluster_pairs() {
    let (props, fill) = shipped_grain();
    let g = fragment_grain(&props, &fill, 10, 0.0, GRID).unwrap();
    let order: Vec<usize> = g.members.iter().flatten().copied().collect();
    let mut ours: Vec<[usize; 2]> = g
        .bonds
        .iter()
        .map(|&[a, b]| {
            let (i, j) = (order[a as usize], order[b as usize]);
            [i.min(j), i.max(j)]
        })
        .collect();
    ours.sort_unstable();
    let cluster = BondedClusterTemplate::from_fill(&props, &fill, 0.0).unwrap();
    let theirs: Vec<[usize; 2]> = cluster.bonds.iter().map(|&[i, j]| [i as usize, j as usize]).collect();
    assert_eq!(ours, theirs);
}

#[test]
fn fragment_counts_out_of_range_are_refused() {
    let (props, fill) = shipped_grain();
    for bad in [0, 11] {
        let e = fragment_grain(&props, &fill, bad, 0.0, GRID).unwrap_err().to_string();
        assert!(e.contains("fragments"), "{e}");
    }
    assert!(fragment_grain(&props, &fill, 2, -1.0, GRID).is_err());
}
