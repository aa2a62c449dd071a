//! `wall plane`, `wall cylinder` and `wall move`: rigid walls and their prescribed motion.

use super::{engine_error, v3};
use crate::session::Session;
use impact_dem::WallShape;
use impact_lang::{ArgKind, ArgSpec, Args, CommandSpec, Dim, Interpreter, Registry, RuntimeError};

type Interp = Interpreter<Session>;

pub(super) fn register(r: &mut Registry<Session>) {
    r.add_command(CommandSpec {
        path: "wall plane",
        doc: "An infinite plane wall; spheres live on the side its normal points to.",
        args: vec![
            ArgSpec::key("origin", ArgKind::Vec3(Dim::LENGTH), "a point of the plane").required(),
            ArgSpec::key("normal", ArgKind::Vec3(Dim::NONE), "normal towards the spheres (normalised)").required(),
            ArgSpec::key("material", ArgKind::Name, "material name").required(),
            ArgSpec::key("velocity", ArgKind::Vec3(Dim::VELOCITY), "prescribed velocity")
                .default("(0 m/s, 0 m/s, 0 m/s)"),
            ArgSpec::key("name", ArgKind::Name, "name for `wall move` and `wall.force`").optional(),
        ],
        run: plane,
    });
    r.add_command(CommandSpec {
        path: "wall cylinder",
        doc: "A cylindrical wall around an axis; spheres inside it unless `outside` is given.",
        args: vec![
            ArgSpec::key("base", ArgKind::Vec3(Dim::LENGTH), "a point of the axis (start of a finite cylinder)")
                .required(),
            ArgSpec::key("axis", ArgKind::Vec3(Dim::NONE), "axis direction (normalised)").default("(0, 0, 1)"),
            ArgSpec::key("radius", ArgKind::Number(Dim::LENGTH), "radius").required(),
            ArgSpec::key("length", ArgKind::Number(Dim::LENGTH), "length along the axis (infinite if absent)")
                .optional(),
            ArgSpec::flag("outside", "spheres are outside the cylinder"),
            ArgSpec::key("material", ArgKind::Name, "material name").required(),
            ArgSpec::key("velocity", ArgKind::Vec3(Dim::VELOCITY), "prescribed velocity")
                .default("(0 m/s, 0 m/s, 0 m/s)"),
            ArgSpec::key("name", ArgKind::Name, "name for `wall move` and `wall.force`").optional(),
        ],
        run: cylinder,
    });
    r.add_command(CommandSpec {
        path: "wall move",
        doc: "Give a named wall a prescribed translational velocity.",
        args: vec![
            ArgSpec::positional("name", ArgKind::Name, "the wall's name"),
            ArgSpec::key("velocity", ArgKind::Vec3(Dim::VELOCITY), "the new velocity").required(),
        ],
        run: move_wall,
    });
}

fn unit_vector(a: &Args, key: &str) -> Result<impact_dem::Vec3, RuntimeError> {
    let v = v3(a.vec3(key));
    let n = v.norm();
    if !(n > 0.0 && n.is_finite()) {
        return Err(
            RuntimeError::new("impact::arg::range", format!("`{key}` must be a non-zero vector")).at(a.span(key))
        );
    }
    Ok(v / n)
}

fn plane(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let shape = WallShape::Plane { point: v3(a.vec3("origin")), normal: unit_vector(a, "normal")? };
    add(it, a, shape)
}

fn cylinder(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let shape = WallShape::Cylinder {
        base: v3(a.vec3("base")),
        axis: unit_vector(a, "axis")?,
        radius: a.f64("radius"),
        inside: !a.flag("outside"),
        length: a.opt_f64("length"),
    };
    add(it, a, shape)
}

fn add(it: &mut Interp, a: &Args, shape: WallShape) -> Result<(), RuntimeError> {
    let material = it.host.material(a.name("material")).map_err(|e| e.at(a.span("material")))?;
    let name = a.opt_str("name").map(str::to_string);
    if let Some(n) = &name
        && it.host.walls.contains_key(n)
    {
        return Err(RuntimeError::new("impact::engine::duplicate_wall", format!("a wall named `{n}` exists already"))
            .at(a.span("name")));
    }
    let w = &mut it.host.world;
    let id = w.add_wall(shape, material).map_err(engine_error)?;
    w.set_wall_velocity(id, v3(a.vec3("velocity"))).map_err(engine_error)?;
    if let Some(n) = name {
        it.host.walls.insert(n, id);
    }
    Ok(())
}

fn move_wall(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let name = a.name("name");
    let Some(&id) = it.host.walls.get(name) else {
        return Err(RuntimeError::new("impact::engine::unknown_wall", format!("no wall named `{name}`"))
            .at(a.span("name"))
            .with_help("name walls with `wall plane ... name NAME`"));
    };
    it.host.world.set_wall_velocity(id, v3(a.vec3("velocity"))).map_err(engine_error)
}
