//! Host functions: engine state readable in expressions, PFC-style dotted names
//! (`mech.time`, `ball.pos(1)`, `energy.kinetic`). Sphere ids are 1-based, as in FISH.

use crate::session::Session;
use impact_dem::Vec3;
use impact_lang::{ArgKind, Dim, FunctionSpec, ParamSpec, Registry, RuntimeError, Span, Value};

pub(super) fn register(r: &mut Registry<Session>) {
    let num = |d: Dim| ArgKind::Number(d);
    let scalar = |name, doc, returns, run| FunctionSpec { name, doc, params: vec![], returns, run };
    let per_ball = |name, doc, returns, run| FunctionSpec {
        name,
        doc,
        params: vec![ParamSpec { name: "id", kind: ArgKind::Integer }],
        returns,
        run,
    };
    r.add_function(scalar("mech.time", "simulated time [s]", num(Dim::TIME), |s, _, _| {
        Ok(Value::num(s.world.time(), Dim::TIME))
    }));
    r.add_function(scalar("mech.step", "steps taken", num(Dim::NONE), |s, _, _| {
        Ok(Value::scalar(s.world.step_count() as f64))
    }));
    r.add_function(scalar("mech.dt", "the time step [s]", num(Dim::TIME), |s, _, _| {
        Ok(Value::num(s.world.dt(), Dim::TIME))
    }));
    r.add_function(scalar("mech.ratio", "mean unbalanced-force ratio (PFC)", num(Dim::NONE), |s, _, _| {
        Ok(Value::scalar(s.world.unbalanced_ratio()))
    }));
    r.add_function(scalar(
        "mech.critical_dt",
        "critical time step estimate (spheres sqrt(m/k), rigid bodies 1/omega of their stiffest mode) [s]",
        num(Dim::TIME),
        |s, _, _| Ok(Value::num(s.world.critical_timestep().0, Dim::TIME)),
    ));
    r.add_function(scalar("ball.count", "number of spheres", num(Dim::NONE), |s, _, _| {
        Ok(Value::scalar(s.world.sphere_count() as f64))
    }));
    r.add_function(per_ball("ball.pos", "centre of sphere `id` [m]", ArgKind::Vec3(Dim::LENGTH), |s, a, sp| {
        let i = ball(s, a, sp)?;
        Ok(vec(s.world.positions()[i], Dim::LENGTH))
    }));
    r.add_function(per_ball("ball.vel", "velocity of sphere `id` [m/s]", ArgKind::Vec3(Dim::VELOCITY), |s, a, sp| {
        let i = ball(s, a, sp)?;
        Ok(vec(s.world.velocities()[i], Dim::VELOCITY))
    }));
    r.add_function(per_ball(
        "ball.spin",
        "angular velocity of sphere `id` [rad/s]",
        ArgKind::Vec3(Dim::FREQUENCY),
        |s, a, sp| {
            let i = ball(s, a, sp)?;
            Ok(vec(s.world.angular_velocities()[i], Dim::FREQUENCY))
        },
    ));
    r.add_function(per_ball("ball.radius", "radius of sphere `id` [m]", num(Dim::LENGTH), |s, a, sp| {
        let i = ball(s, a, sp)?;
        Ok(Value::num(s.world.radii()[i], Dim::LENGTH))
    }));
    r.add_function(per_ball("ball.mass", "mass of sphere `id` [kg]", num(Dim::MASS), |s, a, sp| {
        let i = ball(s, a, sp)?;
        Ok(Value::num(s.world.masses()[i], Dim::MASS))
    }));
    r.add_function(scalar("ball.total_mass", "mass of all spheres [kg]", num(Dim::MASS), |s, _, _| {
        Ok(Value::num(s.world.masses().iter().sum(), Dim::MASS))
    }));
    r.add_function(per_ball(
        "ball.force",
        "contact + body force on sphere `id` at the last step [N]",
        ArgKind::Vec3(Dim::FORCE),
        |s, a, sp| {
            let i = ball(s, a, sp)?;
            Ok(vec(s.world.forces()[i], Dim::FORCE))
        },
    ));
    r.add_function(scalar("contact.count", "sphere-sphere contacts", num(Dim::NONE), |s, _, _| {
        Ok(Value::scalar(s.world.pair_contact_count() as f64))
    }));
    r.add_function(scalar("contact.wall_count", "sphere-wall contacts", num(Dim::NONE), |s, _, _| {
        Ok(Value::scalar(s.world.wall_contact_count() as f64))
    }));
    r.add_function(scalar("contact.coordination", "mean contacts per sphere", num(Dim::NONE), |s, _, _| {
        Ok(Value::scalar(s.world.coordination_number()))
    }));
    r.add_function(scalar("contact.max_overlap", "largest overlap [m]", num(Dim::LENGTH), |s, _, _| {
        Ok(Value::num(s.world.max_overlap(), Dim::LENGTH))
    }));
    r.add_function(FunctionSpec {
        name: "wall.force",
        doc: "force the spheres exert on the named wall at the last step [N]",
        params: vec![ParamSpec { name: "name", kind: ArgKind::Name }],
        returns: ArgKind::Vec3(Dim::FORCE),
        run: |s, a, sp| {
            let name = a.first().and_then(Value::as_str).unwrap_or("");
            let id = s.walls.get(name).copied().ok_or_else(|| {
                RuntimeError::new("impact::engine::unknown_wall", format!("no wall named `{name}`")).at(sp)
            })?;
            let w = s.world.wall(id).expect("named walls exist");
            Ok(vec(w.force, Dim::FORCE))
        },
    });
    // Host functions are plain fn pointers (no captures), so each ledger field gets its own.
    let joules = |name, doc, run| FunctionSpec { name, doc, params: vec![], returns: num(Dim::ENERGY), run };
    r.add_function(joules("energy.kinetic", "kinetic energy, translational + rotational [J]", |s, _, _| {
        Ok(Value::num(s.world.energy().kinetic(), Dim::ENERGY))
    }));
    r.add_function(joules("energy.strain", "contact strain energy stored now [J]", |s, _, _| {
        Ok(Value::num(s.world.energy().strain, Dim::ENERGY))
    }));
    r.add_function(joules("energy.slip", "frictional slip dissipation, accumulated [J]", |s, _, _| {
        Ok(Value::num(s.world.energy().slip, Dim::ENERGY))
    }));
    r.add_function(joules("energy.dashpot", "viscous dashpot dissipation, accumulated [J]", |s, _, _| {
        Ok(Value::num(s.world.energy().dashpot, Dim::ENERGY))
    }));
    r.add_function(joules("energy.local_damping", "local damping dissipation, accumulated [J]", |s, _, _| {
        Ok(Value::num(s.world.energy().local_damping, Dim::ENERGY))
    }));
    r.add_function(joules("energy.work", "work of gravity and walls, accumulated [J]", |s, _, _| {
        Ok(Value::num(s.world.energy().external_work(), Dim::ENERGY))
    }));
    r.add_function(scalar(
        "energy.error",
        "energy balance error relative to the energy supplied [-]",
        num(Dim::NONE),
        |s, _, _| Ok(Value::scalar(s.world.energy().balance_error())),
    ));
}

fn ball(s: &Session, args: &[Value], span: Span) -> Result<usize, RuntimeError> {
    let id = args.first().and_then(Value::as_f64).unwrap_or(0.0);
    let n = s.world.sphere_count();
    if id >= 1.0 && id <= n as f64 && id.fract() == 0.0 {
        Ok(id as usize - 1)
    } else {
        Err(RuntimeError::new(
            "impact::engine::unknown_id",
            format!("no sphere with id {id} (there are {n}; ids start at 1)"),
        )
        .at(span))
    }
}

fn vec(v: Vec3, dim: Dim) -> Value {
    Value::Vec3([v.x, v.y, v.z], dim)
}
