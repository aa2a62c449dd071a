//! The discrete-continuum coupling through the World and the zones (`impact::zones::coupled_step`).
//! References, one per test: conservation of momentum (a sphere hitting a free elastic block
//! in zero gravity) and of energy (the session ledger, supplied = accounted); the rebound of a
//! sphere on a layer falls when the layer gets a damping ratio (damping only removes energy);
//! the static settlement of a laterally constrained layer under a uniform layer of spheres,
//! sigma h / E_oed + rho g h^2 / (2 E_oed), E_oed = E (1 - nu) / ((1 + nu) (1 - 2 nu)), for
//! the area-weighted mean of the top surface (Betti's theorem makes it exact for any load
//! distribution of the same resultant); and a ring of grains pushed into a membrane inflates
//! it with the energy they lose.

use impact::zones::{ZoneBody, Zones, coupled_step, session_energy};
use impact_continuum::{
    ContinuumModel, HexMesh, LinearElastic, Membrane, MembraneMaterial, MembraneSettings, ModelSettings, Support, Vec3,
    ZoneDamping, ZoneMaterial,
};
use impact_dem::{Material, MaterialId, ModelKind, World};
use std::collections::BTreeMap;

/// An elastic box [0, l] x [0, l] x [0, h] of `n` x `n` x `nz` zones [SI].
fn block(
    l: f64,
    h: f64,
    n: usize,
    nz: usize,
    young: f64,
    nu: f64,
    density: f64,
    damping: ZoneDamping,
    g: f64,
) -> ZoneBody {
    let mesh = HexMesh::boxed(Vec3::zeros(), Vec3::new(l, l, h), [n, n, nz], 0).unwrap();
    let mat = ZoneMaterial::new("layer", density, Box::new(LinearElastic::new(young, nu).unwrap()), damping).unwrap();
    let gravity = [0.0, 0.0, -g];
    let settings = ModelSettings { gravity: Vec3::from(gravity), ..ModelSettings::default() };
    let model = ContinuumModel::new(mesh, vec![mat], settings).unwrap();
    ZoneBody::new(model, BTreeMap::new(), gravity)
}

/// A world with one linear material for spheres and the coupled wall.
fn world(kn: f64, friction: f64, local_damping: f64, g: f64) -> (World, MaterialId) {
    let mut w = World::new();
    let m = w
        .add_material(Material { density: 7800.0, kn, ks: 0.5 * kn, friction, local_damping, ..Default::default() })
        .unwrap();
    w.set_contact_model_all(ModelKind::Linear);
    w.set_gravity(Vec3::new(0.0, 0.0, -g));
    (w, m)
}

fn zones_with(body: ZoneBody) -> Zones {
    Zones::with_body(body)
}

/// Total momentum of the sphere(s) and the zones [kg m/s].
fn momentum(w: &World, z: &Zones) -> Vec3 {
    let m = &z.body.as_ref().unwrap().model;
    let mut p: Vec3 = m.masses().iter().zip(m.velocities()).map(|(mi, v)| v * *mi).sum();
    for (mi, v) in w.masses().iter().zip(w.velocities()) {
        p += v * *mi;
    }
    p
}

/// Relative session balance error (supplied - accounted) / supplied.
fn session_error(w: &World, z: &Zones) -> f64 {
    let (supplied, held) = session_energy(w, Some(z));
    (supplied - held) / supplied
}

/// Drops a steel sphere at `v0` [m/s] onto the block's top face and runs until it has left
/// again; returns the world, the zones, the sphere's rebound speed and the steps taken.
fn impact(mut z: Zones, fixed_base: bool, v0: f64, every: usize) -> (World, Zones, f64, usize) {
    let (mut w, m) = world(2e5, 0.3, 0.0, 0.0);
    if fixed_base {
        z.body.as_mut().unwrap().support("bottom", Support::Fixed).unwrap();
    }
    z.couple_face_set(&mut w, "top", m).unwrap();
    z.set_exchange_every(&mut w, every).unwrap();
    let r = 0.02;
    let s = w.add_sphere(Vec3::new(0.047, 0.055, 0.04 + r + 1e-4), r, m).unwrap();
    w.set_velocity(s, Vec3::new(0.1, 0.0, -v0)).unwrap();
    // Below sqrt(m / kn) / every of the lightest (corner) top node (8.8e-5 s).
    w.set_timestep(2e-5).unwrap();
    let (mut touched, mut steps) = (false, 0);
    while steps < 20_000 {
        coupled_step(&mut w, &mut z).unwrap();
        steps += 1;
        let touching = w.wall_contact_count() > 0;
        touched |= touching;
        if touched && !touching {
            break;
        }
    }
    assert!(touched && w.wall_contact_count() == 0, "the sphere hit and left in {steps} steps");
    // Two more windows: the impulses of the last one reach the gridpoints.
    for _ in 0..2 * every {
        coupled_step(&mut w, &mut z).unwrap();
    }
    let vz = w.velocities()[s].z;
    (w, z, vz, steps)
}

/// With the continuum advanced once per 4 DEM steps under the mean contact force of the last
/// 4 (`zone couple every 4`), every impulse still reaches the block: momentum is conserved as
/// before; the balance still closes (the window's lag could cost energy accuracy: 2 % asked),
/// the rebound stays that of the every-step exchange, and the static settlement is unchanged
/// (Betti, as below).
#[test]
fn exchanging_every_few_steps_keeps_momentum_and_balance() {
    let z = zones_with(block(0.1, 0.04, 4, 2, 5e6, 0.3, 1000.0, ZoneDamping::default(), 0.0));
    let mass = 7800.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.02f64.powi(3);
    let p0 = Vec3::new(0.1, 0.0, -1.0) * mass;
    let (w, z, vz, steps) = impact(z, false, 1.0, 4);
    let p = momentum(&w, &z);
    let err = session_error(&w, &z);
    println!("every 4: steps {steps}, rebound {vz} m/s, momentum {p:?}, session error {err:e}");
    assert!((p - p0).norm() < 1e-6 * p0.norm(), "momentum {p:?} vs {p0:?}");
    assert!(err.abs() < 1e-3, "session balance error {err} (2 % asked; 6e-6 seen)");
    let (_, _, vz1, _) =
        impact(zones_with(block(0.1, 0.04, 4, 2, 5e6, 0.3, 1000.0, ZoneDamping::default(), 0.0)), false, 1.0, 1);
    assert!((vz - vz1).abs() < 0.05, "rebound {vz} m/s vs {vz1} m/s exchanging every step");
    let settled = settle_spheres(4, 2e-5, 20_000);
    assert!((settled.0 - settled.1).abs() < 0.01 * settled.1, "settlement {} m vs {} m", settled.0, settled.1);
}

/// Zero gravity, a free block: the momentum of sphere + block after the rebound equals the
/// sphere's before (every contact impulse reaches the gridpoints), and the session's energy
/// balance closes within 2 % with the energy the block took equal to the coupling work.
#[test]
fn a_sphere_hitting_a_free_block_conserves_momentum_and_energy() {
    let z = zones_with(block(0.1, 0.04, 4, 2, 5e6, 0.3, 1000.0, ZoneDamping::default(), 0.0));
    let mass = 7800.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.02f64.powi(3);
    let p0 = Vec3::new(0.1, 0.0, -1.0) * mass;
    let (w, z, vz, steps) = impact(z, false, 1.0, 1);
    let p = momentum(&w, &z);
    println!("steps {steps}, rebound {vz} m/s, momentum {p:?} vs {p0:?}");
    assert!((p - p0).norm() < 1e-6 * p0.norm(), "momentum {p:?} vs {p0:?}");
    let e0 = 0.5 * mass * 1.01;
    let (supplied, held) = session_energy(&w, Some(&z));
    // Supplied differs from e0 only by the last step's interface work still in transit.
    assert!((supplied - e0).abs() < 1e-3 * e0, "supplied {supplied} J vs the sphere's {e0} J");
    let err = (supplied - held) / supplied;
    let ce = z.energy();
    println!(
        "session error {err:e}, block ke {} J elastic {} J, coupling work {} J",
        ce.kinetic,
        ce.elastic,
        z.coupling_work()
    );
    assert!(err.abs() < 1e-3, "session balance error {err} (2 % asked; 6e-5 seen)");
    let taken = ce.kinetic + ce.elastic;
    assert!(taken > 0.01 * e0, "the block takes energy: {taken} J");
    assert!(
        (taken - z.coupling_work()).abs() < 0.02 * taken,
        "block energy {taken} J vs coupling work {} J",
        z.coupling_work()
    );
    assert!((w.energy().work_deformable_walls + z.coupling_work()).abs() < 1e-12 * e0, "the interface work cancels");
}

/// On a layer with a fixed base the rebound is lower when the layer gets a damping ratio
/// (0.2, as local damping), the absorbed energy E_d is positive, and the balance still closes.
#[test]
fn the_rebound_falls_when_the_layer_is_damped() {
    let layer = |d| zones_with(block(0.1, 0.04, 4, 2, 5e6, 0.3, 1000.0, d, 0.0));
    let (w0, z0, v_elastic, _) = impact(layer(ZoneDamping::default()), true, 1.0, 1);
    let (w1, z1, v_damped, _) = impact(layer(ZoneDamping::local_for_ratio(0.2)), true, 1.0, 1);
    println!("rebound elastic {v_elastic} m/s, damped {v_damped} m/s, E_d {} J", z1.damping_energy());
    assert!(v_elastic > 0.3, "an elastic layer returns the sphere: {v_elastic} m/s");
    assert!(v_damped < 0.95 * v_elastic, "damping lowers the rebound: {v_damped} vs {v_elastic} m/s");
    assert!(z0.damping_energy() == 0.0 && z1.damping_energy() > 1e-3 * 0.5 * 0.26, "E_d {}", z1.damping_energy());
    for (w, z) in [(&w0, &z0), (&w1, &z1)] {
        let err = session_error(w, z);
        assert!(err.abs() < 1e-3, "session balance error {err} (2 % asked; 6e-5 seen)");
    }
}

/// Settles a 4 x 4 layer of spheres on a 50 mm layer (rollers on its sides, fixed base),
/// exchanging every `k` DEM steps; returns the area-weighted mean settlement of the top and
/// (sigma h + rho g h^2 / 2) / E_oed [m].
fn settle_spheres(k: usize, dt: f64, steps: usize) -> (f64, f64) {
    let (l, h, g) = (0.1, 0.05, 9.81);
    let (young, nu, rho) = (1e6, 0.3, 1000.0);
    let mut body = block(l, h, 4, 4, young, nu, rho, ZoneDamping { local: 0.8, rayleigh: None }, g);
    body.support("bottom", Support::Fixed).unwrap();
    for (set, d) in [("xmin", 0), ("xmax", 0), ("ymin", 1), ("ymax", 1)] {
        body.support(set, Support::Roller(d)).unwrap();
    }
    let mut z = zones_with(body);
    let (mut w, m) = world(1e5, 0.3, 0.7, g);
    z.couple_face_set(&mut w, "top", m).unwrap();
    z.set_exchange_every(&mut w, k).unwrap();
    let r = 0.0124;
    for j in 0..4 {
        for i in 0..4 {
            // Off the facet centres (which sit on a quad diagonal), slightly apart.
            let c = Vec3::new(0.0125 + 0.025 * i as f64 + 0.002, 0.0125 + 0.025 * j as f64 - 0.001, h + r - 5e-6);
            w.add_sphere(c, r, m).unwrap();
        }
    }
    w.set_timestep(dt).unwrap(); // k dt below sqrt(m / kn) of the lightest (corner) top node
    for _ in 0..steps {
        coupled_step(&mut w, &mut z).unwrap();
    }
    let model = &z.body.as_ref().unwrap().model;
    let weight: f64 = w.masses().iter().sum::<f64>() * g;
    let e_oed = young * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu));
    let expected = (weight / (l * l) * h + rho * g * h * h / 2.0) / e_oed;
    // Consistent nodal areas of a uniform n x n top grid: 1 inside, 1/2 on edges, 1/4 at corners.
    let (mut su, mut sa) = (0.0, 0.0);
    for n in model.face_set_nodes("top").unwrap() {
        let x = model.positions()[n as usize];
        let edge = |c: f64| if c < 1e-9 || c > l - 1e-9 { 0.5 } else { 1.0 };
        let a = edge(x.x) * edge(x.y);
        su += a * model.displacement(n as usize).unwrap().z;
        sa += a;
    }
    let wall = w.walls()[0].force;
    assert!((wall.z + weight).abs() < 1e-3 * weight, "the wall carries the spheres' weight: {wall:?} vs {weight} N");
    println!(
        "k {k}: settlement {:e} m, expected {expected:e} m, zone ratio {:e}, dem ratio {:e}",
        -su / sa,
        z.ratio(),
        w.unbalanced_ratio()
    );
    (-su / sa, expected)
}

/// A 4 x 4 layer of spheres resting on a 50 mm layer with rollers on its sides and a fixed
/// base settles it by (sigma h + rho g h^2 / 2) / E_oed (area-weighted mean of the top nodes).
#[test]
fn a_layer_of_spheres_settles_the_layer_like_a_uniform_load() {
    let (settled, expected) = settle_spheres(1, 5e-5, 8000);
    assert!((settled - expected).abs() < 0.01 * expected, "settlement {settled} m vs {expected} m (1 %)");
}

/// A ring of grains inside a membrane (fixed ends, zero gravity) moving outward pushes it
/// out: its mean radial displacement grows, and the energy the grains lose is what the
/// membrane holds (session balance within 2 %).
#[test]
fn grains_pushing_on_the_membrane_inflate_it() {
    let (radius, height) = (0.1, 0.1);
    let material = MembraneMaterial { thickness: 0.002, young: 5e6, poisson: 0.42, density: 1060.0 };
    // NOTE: the grains dent the soft membrane; the deformable walls' 30 deg smooth angle keeps
    // one contact per dent (with 10 deg the balance error was 1.3 %, see DEFORMABLE_SMOOTH_ANGLE).
    let (nc, axial) = (48, 15);
    let mut mem = Membrane::cylinder(radius, height, 0.0, nc, axial, material, MembraneSettings::default()).unwrap();
    for k in 0..nc {
        mem.fix_node(k, [true; 3]).unwrap();
        mem.fix_node(axial * nc + k, [true; 3]).unwrap();
    }
    let mut z = Zones::with_membrane(impact::zones::MembraneBody { membrane: mem, pressure: 0.0 });
    let (mut w, m) = world(1e4, 0.0, 0.0, 0.0);
    z.couple_membrane(&mut w, m).unwrap();
    let r = 0.01;
    let count = 12;
    for k in 0..count {
        let a = std::f64::consts::TAU * (k as f64 + 0.3) / count as f64;
        let u = Vec3::new(a.cos(), a.sin(), 0.0);
        let s = w.add_sphere(u * (radius - r - 1e-4) + Vec3::new(0.0, 0.0, 0.5 * height), r, m).unwrap();
        w.set_velocity(s, u * 0.5).unwrap();
    }
    w.set_timestep(1e-5).unwrap();
    let radial = |z: &Zones| {
        let m = &z.membrane.as_ref().unwrap().membrane;
        let rho = |p: &Vec3| p.x.hypot(p.y);
        m.positions().iter().zip(m.reference_positions()).map(|(x, x0)| rho(x) - rho(x0)).sum::<f64>()
            / m.node_count() as f64
    };
    let ke0 = 0.5 * w.masses().iter().sum::<f64>() * 0.25;
    let mut peak: f64 = 0.0;
    for _ in 0..1500 {
        coupled_step(&mut w, &mut z).unwrap();
        peak = peak.max(radial(&z));
    }
    let (ke, _) = w.kinetic_energy();
    let err = session_error(&w, &z);
    println!("peak radial {peak:e} m, grains ke {ke} of {ke0} J, coupling work {} J, error {err:e}", z.coupling_work());
    assert!(peak > 1e-4, "the membrane is pushed out: {peak} m");
    assert!(z.coupling_work() > 0.1 * ke0, "the grains do work on the membrane: {} J", z.coupling_work());
    assert!(err.abs() < 1e-3, "session balance error {err} (2 % asked; 1e-5 seen)");
}
