//! The fast code paths of the pair stage give bit-for-bit the results of the reference paths
//! (reference: the one-pass, one-pair kernel `contact::contact_force`, and baseline x86-64
//! code): the touching search + the Hertz and linear lane kernels, with the one-pair fallback
//! for blocks mixing the laws, with and without energy tracking, and the AVX2 build of the
//! loops.
//! One test function, because the switches are process-wide.

mod common;
use common::*;
use impact_dem::isa::{Isa, set_isa, set_reference_pair_kernel};
use impact_dem::{Material, ModelKind, Vec3, World};

/// Two materials in a box: Hertz between spheres of material A, linear for the A-B and B-B
/// pairs, so lane blocks are all-Hertz, all-linear or mixed; local damping and dashpots on.
fn scene(track_energy: bool) -> World {
    let a = Material { local_damping: 0.05, ..hertz_material(1e7, 0.3, 2500.0, 0.5, 0.5) };
    let b = Material { kn: 5e3, ks: 5e3, normal_damping_ratio: 0.1, shear_damping_ratio: 0.1, ..a };
    let mut w = World::new();
    let ma = w.add_material(a).unwrap();
    let mb = w.add_material(b).unwrap();
    w.set_contact_model(ma, ma, ModelKind::HertzMindlin).unwrap();
    w.set_contact_model(ma, mb, ModelKind::Linear).unwrap();
    w.set_contact_model(mb, mb, ModelKind::Linear).unwrap();
    add_floor(&mut w, ma);
    add_side_walls(&mut w, ma, 0.046);
    // A squeezed lattice (spacing below most diameters): contacts from the first step, many
    // of them slipping as the pack relaxes; the top two layers are material B (mixed lane
    // blocks there, all-Hertz ones below).
    let h = 0.0036;
    for k in 0..12 {
        for j in 0..12 {
            for i in 0..12 {
                let id = (k * 12 + j) * 12 + i;
                let r = 0.0017 + 0.0002 * ((id * 7) % 5) as f64 / 4.0;
                let p = Vec3::new(0.003 + h * i as f64, 0.003 + h * j as f64, 0.002 + h * k as f64);
                w.add_sphere(p, r, if k >= 10 { mb } else { ma }).unwrap();
            }
        }
    }
    w.set_gravity(Vec3::new(0.0, 0.0, -9.81));
    w.settings.track_energy = track_energy;
    w.set_timestep(1e-5).unwrap();
    w
}

fn state_bits(w: &World) -> Vec<u64> {
    let mut out: Vec<u64> = w
        .positions()
        .iter()
        .chain(w.velocities())
        .chain(w.angular_velocities())
        .chain(w.forces())
        .chain(w.torques())
        .flat_map(|v| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
        .collect();
    let e = w.energy();
    out.extend([e.strain, e.slip, e.dashpot, e.local_damping].map(f64::to_bits));
    out.push(w.pair_contact_count() as u64);
    out
}

fn run(track_energy: bool) -> (Vec<u64>, usize) {
    let mut w = scene(track_energy);
    w.cycle(2000).unwrap();
    (state_bits(&w), w.pair_contact_count())
}

fn assert_same(what: &str, a: &[u64], b: &[u64]) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let first = a.iter().zip(b).position(|(x, y)| x != y);
    assert!(first.is_none(), "{what}: first difference at value {first:?}");
}

#[test]
fn fast_paths_match_reference_paths_bitwise() {
    for track_energy in [true, false] {
        set_reference_pair_kernel(true);
        let (reference, contacts) = run(track_energy);
        set_reference_pair_kernel(false);
        assert!(contacts > 1000, "a dense contact network: {contacts} contacts");
        let (lanes, _) = run(track_energy);
        assert_same(&format!("lane kernel, energy {track_energy}"), &reference, &lanes);
        if set_isa(Isa::Avx2) {
            let (avx2, _) = run(track_energy);
            assert!(set_isa(Isa::Baseline));
            let (baseline, _) = run(track_energy);
            assert_same(&format!("AVX2 vs baseline, energy {track_energy}"), &avx2, &baseline);
            assert_same("baseline vs reference", &reference, &baseline);
        }
    }
}
