//! `clump create`, `body create`, `body velocity`, `wall mesh` and the `body.*`/`clump.count`
//! functions: rigid bodies (clumps of spheres, general bodies such as a hammer) and
//! triangle-mesh walls read from STL/OBJ files (paths relative to the script).

use super::{engine_error, v3};
use crate::session::Session;
use impact_dem::rigid::{ClumpTemplate, DofMask, RigidBody, UnionGrid};
use impact_dem::trimesh::TriMesh;
use impact_dem::{BodyId, Vec3, WallShape};
use impact_lang::{
    ArgKind, ArgSpec, Args, CommandSpec, Dim, FunctionSpec, Interpreter, ParamSpec, Registry, RuntimeError, Span, Value,
};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

type Interp = Interpreter<Session>;

/// Moment of inertia [kg m^2].
const INERTIA: Dim = Dim([2, 1, 0, 0]);

pub(super) fn register(r: &mut Registry<Session>) {
    r.add_command(CommandSpec {
        path: "clump create",
        doc: "A rigid clump of member spheres (centres relative to any origin, radii) of one material; \
              its mass and inertia are those of the union of the spheres (overlaps counted once). \
              The members' centroid goes to `position`.",
        args: vec![
            ArgSpec::key("centres", ArgKind::List(&ArgKind::Vec3(Dim::LENGTH)), "member centres").required(),
            ArgSpec::key("radii", ArgKind::List(&ArgKind::Number(Dim::LENGTH)), "member radii, one per centre")
                .required(),
            ArgSpec::key("position", ArgKind::Vec3(Dim::LENGTH), "where the centroid goes").required(),
            ArgSpec::key("rotation", ArgKind::Vec3(Dim::NONE), "roll, pitch, yaw of the template [rad]")
                .default("(0, 0, 0)"),
            ArgSpec::key("material", ArgKind::Name, "material name (density, contact law, local damping)").required(),
            ArgSpec::key("velocity", ArgKind::Vec3(Dim::VELOCITY), "initial velocity").default("(0 m/s, 0 m/s, 0 m/s)"),
            ArgSpec::key("name", ArgKind::Name, "name for `body velocity` and `body.pos`").optional(),
            ArgSpec::flag(
                "fix_spin",
                "the clump translates but never turns (PFC's `clump fix spin`): a loading plate guided level",
            ),
        ],
        run: clump_create,
    });
    r.add_command(CommandSpec {
        path: "body create",
        doc: "A general rigid body (a hammer, a plate) with given mass and principal inertia, optionally \
              surfaced by a triangle mesh (STL/OBJ, its frame origin at the body centre) that contacts \
              the spheres.",
        args: vec![
            ArgSpec::positional("name", ArgKind::Name, "the body's name"),
            ArgSpec::key("mass", ArgKind::Number(Dim::MASS), "mass").required(),
            ArgSpec::key("inertia", ArgKind::Vec3(INERTIA), "principal moments about the centre (Ixx, Iyy, Izz)")
                .required(),
            ArgSpec::key("position", ArgKind::Vec3(Dim::LENGTH), "centre of mass").required(),
            ArgSpec::key("mesh", ArgKind::Str, "surface mesh file (.stl or .obj), relative to the script").optional(),
            ArgSpec::key(
                "scale",
                ArgKind::Number(Dim::NONE),
                "factor applied to the mesh coordinates (e.g. 0.001 for mm)",
            )
            .default("1"),
            ArgSpec::key("material", ArgKind::Name, "material of the mesh surface (needed with `mesh`)").optional(),
            ArgSpec::flag("vertical_only", "the body only translates along z (a guided drop hammer)"),
            ArgSpec::key("velocity", ArgKind::Vec3(Dim::VELOCITY), "initial velocity").default("(0 m/s, 0 m/s, 0 m/s)"),
            ArgSpec::key("damping", ArgKind::Number(Dim::NONE), "local damping coefficient of the body").default("0"),
        ],
        run: body_create,
    });
    r.add_command(CommandSpec {
        path: "body velocity",
        doc: "Set a named body's velocity (a clump's or a body's).",
        args: vec![
            ArgSpec::positional("name", ArgKind::Name, "the body's name"),
            ArgSpec::positional("velocity", ArgKind::Vec3(Dim::VELOCITY), "the new velocity"),
        ],
        run: body_velocity,
    });
    r.add_command(CommandSpec {
        path: "wall mesh",
        doc: "A triangle-mesh wall read from an STL or OBJ file (relative to the script), static or \
              moving with a prescribed velocity; contacts use the wall material's law.",
        args: vec![
            ArgSpec::key("file", ArgKind::Str, "mesh file (.stl or .obj)").required(),
            ArgSpec::key("material", ArgKind::Name, "material name").required(),
            ArgSpec::key("scale", ArgKind::Number(Dim::NONE), "factor applied to the coordinates").default("1"),
            ArgSpec::key("position", ArgKind::Vec3(Dim::LENGTH), "where the mesh frame origin goes")
                .default("(0 m, 0 m, 0 m)"),
            ArgSpec::key("velocity", ArgKind::Vec3(Dim::VELOCITY), "prescribed velocity")
                .default("(0 m/s, 0 m/s, 0 m/s)"),
            ArgSpec::key("name", ArgKind::Name, "name for `wall move` and `wall.force`").optional(),
        ],
        run: wall_mesh,
    });
    let per_body = |name, doc, returns, run| FunctionSpec {
        name,
        doc,
        params: vec![ParamSpec { name: "name", kind: ArgKind::Name }],
        returns,
        run,
    };
    r.add_function(per_body(
        "body.pos",
        "centre of mass of the named body [m]",
        ArgKind::Vec3(Dim::LENGTH),
        |s, a, sp| Ok(vec(body(s, a, sp)?.position, Dim::LENGTH)),
    ));
    r.add_function(per_body(
        "body.vel",
        "velocity of the named body [m/s]",
        ArgKind::Vec3(Dim::VELOCITY),
        |s, a, sp| Ok(vec(body(s, a, sp)?.velocity, Dim::VELOCITY)),
    ));
    r.add_function(per_body(
        "body.spin",
        "angular velocity of the named body [rad/s]",
        ArgKind::Vec3(Dim::FREQUENCY),
        |s, a, sp| Ok(vec(body(s, a, sp)?.angular_velocity(), Dim::FREQUENCY)),
    ));
    r.add_function(per_body(
        "body.force",
        "load on the named body at the last step, gravity included [N]",
        ArgKind::Vec3(Dim::FORCE),
        |s, a, sp| Ok(vec(body(s, a, sp)?.force, Dim::FORCE)),
    ));
    r.add_function(FunctionSpec {
        name: "clump.count",
        doc: "number of clumps (rigid bodies with member spheres)",
        params: vec![],
        returns: ArgKind::Number(Dim::NONE),
        run: |s, _, _| Ok(Value::scalar(s.world.clump_count() as f64)),
    });
}

fn body<'a>(s: &'a Session, args: &[Value], span: Span) -> Result<&'a RigidBody, RuntimeError> {
    let name = args.first().and_then(Value::as_str).unwrap_or("");
    s.bodies.get(name).and_then(|&id| s.world.rigid_body(id)).ok_or_else(|| unknown_body(name, span))
}

fn unknown_body(name: &str, span: Span) -> RuntimeError {
    RuntimeError::new("impact::engine::unknown_body", format!("no body named `{name}`"))
        .at(span)
        .with_help("name bodies with `body create NAME ...` or `clump create ... name NAME`")
}

fn vec(v: Vec3, dim: Dim) -> Value {
    Value::Vec3([v.x, v.y, v.z], dim)
}

fn rigid_error(e: impl std::fmt::Display, span: Span) -> RuntimeError {
    RuntimeError::new("impact::engine::parameter", e.to_string()).at(span)
}

fn check_new_name(it: &Interp, a: &Args, key: &str) -> Result<Option<String>, RuntimeError> {
    let name = a.opt_str(key).map(str::to_string);
    if let Some(n) = &name
        && it.host.bodies.contains_key(n)
    {
        return Err(RuntimeError::new("impact::engine::duplicate_body", format!("a body named `{n}` exists already"))
            .at(a.span(key)));
    }
    Ok(name)
}

fn clump_create(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let material = it.host.material(a.name("material")).map_err(|e| e.at(a.span("material")))?;
    let name = check_new_name(it, a, "name")?;
    let centres: Vec<Vec3> = a
        .list("centres")
        .iter()
        .filter_map(|v| match v {
            Value::Vec3(x, _) => Some(v3(*x)),
            _ => None,
        })
        .collect();
    let radii: Vec<f64> = a.list("radii").iter().filter_map(Value::as_f64).collect();
    let density = it.host.world.material(material).map(|m| m.density).unwrap_or(0.0);
    let template = ClumpTemplate::from_sphere_union(&centres, &radii, density, UnionGrid::default())
        .map_err(|e| rigid_error(e, a.span("centres")))?;
    let [rx, ry, rz] = a.vec3("rotation");
    let rot = UnitQuaternion::from_euler_angles(rx, ry, rz);
    let w = &mut it.host.world;
    let id = w.add_clump(&template, v3(a.vec3("position")), rot, material).map_err(engine_error)?;
    w.set_body_velocity(id, v3(a.vec3("velocity"))).map_err(engine_error)?;
    if a.flag("fix_spin")
        && let Some(b) = w.rigid_body_mut(id)
    {
        b.dof.rotation = [false; 3];
    }
    if let Some(n) = name {
        it.host.bodies.insert(n, id);
    }
    Ok(())
}

/// Reads a mesh file named relative to the script's directory, scaled.
fn read_mesh(it: &Interp, a: &Args, key: &str) -> Result<TriMesh, RuntimeError> {
    let file = a.str(key);
    let path = it.host.script_dir.join(file);
    let mut mesh = TriMesh::read(&path).map_err(|e| {
        RuntimeError::new("impact::engine::mesh", e.to_string())
            .at(a.span(key))
            .with_help("paths are relative to the script's directory")
    })?;
    let scale = a.f64("scale");
    if !(scale > 0.0 && scale.is_finite()) {
        return Err(RuntimeError::new("impact::arg::range", "`scale` must be positive").at(a.span("scale")));
    }
    mesh.scale(scale);
    Ok(mesh)
}

fn body_create(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let name = a.name("name").to_string();
    if it.host.bodies.contains_key(&name) {
        return Err(RuntimeError::new(
            "impact::engine::duplicate_body",
            format!("a body named `{name}` exists already"),
        )
        .at(a.span("name")));
    }
    let position = v3(a.vec3("position"));
    let mut body =
        RigidBody::new(a.f64("mass"), v3(a.vec3("inertia")), position).map_err(|e| rigid_error(e, a.command_span()))?;
    body.velocity = v3(a.vec3("velocity"));
    body.local_damping = a.f64("damping");
    if a.flag("vertical_only") {
        body.dof = DofMask::VERTICAL_ONLY;
        body.velocity.x = 0.0;
        body.velocity.y = 0.0;
    }
    let mesh = if a.has("mesh") {
        let Some(mat) = a.opt_str("material") else {
            return Err(
                RuntimeError::new("impact::arg::missing", "a body with a `mesh` needs a `material`").at(a.span("mesh"))
            );
        };
        let material = it.host.material(mat).map_err(|e| e.at(a.span("material")))?;
        let mut mesh = read_mesh(it, a, "mesh")?;
        mesh.pose = Isometry3::from_parts(Translation3::from(position), UnitQuaternion::identity());
        Some((mesh, material))
    } else {
        None
    };
    let w = &mut it.host.world;
    let id = w.add_rigid_body(body, &[], None).map_err(engine_error)?;
    if let Some((mesh, material)) = mesh {
        let wall = w.add_wall(WallShape::Mesh(Box::new(mesh)), material).map_err(engine_error)?;
        w.attach_wall_to_body(wall, id).map_err(engine_error)?;
        it.host.walls.entry(name.clone()).or_insert(wall);
    }
    it.host.bodies.insert(name, id);
    Ok(())
}

fn body_id(it: &Interp, a: &Args) -> Result<BodyId, RuntimeError> {
    let name = a.name("name");
    it.host.bodies.get(name).copied().ok_or_else(|| unknown_body(name, a.span("name")))
}

fn body_velocity(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let id = body_id(it, a)?;
    it.host.world.set_body_velocity(id, v3(a.vec3("velocity"))).map_err(engine_error)
}

fn wall_mesh(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let material = it.host.material(a.name("material")).map_err(|e| e.at(a.span("material")))?;
    let name = a.opt_str("name").map(str::to_string);
    if let Some(n) = &name
        && it.host.walls.contains_key(n)
    {
        return Err(RuntimeError::new("impact::engine::duplicate_wall", format!("a wall named `{n}` exists already"))
            .at(a.span("name")));
    }
    let mut mesh = read_mesh(it, a, "file")?;
    mesh.pose = Isometry3::from_parts(Translation3::from(v3(a.vec3("position"))), UnitQuaternion::identity());
    let w = &mut it.host.world;
    let id = w.add_wall(WallShape::Mesh(Box::new(mesh)), material).map_err(engine_error)?;
    w.set_wall_velocity(id, v3(a.vec3("velocity"))).map_err(engine_error)?;
    if let Some(n) = name {
        it.host.walls.insert(n, id);
    }
    Ok(())
}
