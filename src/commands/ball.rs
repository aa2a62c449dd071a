//! `ball create` and `ball generate`: single spheres and seeded random packings.

use super::{engine_error, v3};
use crate::session::Session;
use impact_dem::generate::{Amount, GenerateSpec, Region, generate_spheres};
use impact_lang::{ArgKind, ArgSpec, Args, CommandSpec, Dim, Interpreter, Registry, RuntimeError};

type Interp = Interpreter<Session>;

pub(super) fn register(r: &mut Registry<Session>) {
    r.add_command(CommandSpec {
        path: "ball create",
        doc: "Create one sphere.",
        args: vec![
            ArgSpec::key("position", ArgKind::Vec3(Dim::LENGTH), "centre").required(),
            ArgSpec::key("radius", ArgKind::Number(Dim::LENGTH), "radius").required(),
            ArgSpec::key("material", ArgKind::Name, "material name").required(),
            ArgSpec::key("velocity", ArgKind::Vec3(Dim::VELOCITY), "initial velocity").default("(0 m/s, 0 m/s, 0 m/s)"),
            ArgSpec::key("spin", ArgKind::Vec3(Dim::FREQUENCY), "initial angular velocity [rad/s]")
                .default("(0 rad/s, 0 rad/s, 0 rad/s)"),
        ],
        run: create,
    });
    let amount_and_size = || {
        vec![
            ArgSpec::key("count", ArgKind::Integer, "number of spheres").optional(),
            ArgSpec::key("porosity", ArgKind::Number(Dim::NONE), "target porosity of the region (instead of count)")
                .optional(),
            ArgSpec::key("radius", ArgKind::Number(Dim::LENGTH), "radius of every sphere (or give rmin and rmax)")
                .optional(),
            ArgSpec::key("rmin", ArgKind::Number(Dim::LENGTH), "smallest radius (uniform distribution)").optional(),
            ArgSpec::key("rmax", ArgKind::Number(Dim::LENGTH), "largest radius").optional(),
            ArgSpec::key("material", ArgKind::Name, "material name").required(),
            ArgSpec::key("attempts", ArgKind::Integer, "placement attempts per sphere").default("1000"),
        ]
    };
    let mut boxed = vec![
        ArgSpec::key("from", ArgKind::Vec3(Dim::LENGTH), "lower corner of the box").required(),
        ArgSpec::key("to", ArgKind::Vec3(Dim::LENGTH), "upper corner of the box").required(),
    ];
    boxed.extend(amount_and_size());
    r.add_command(CommandSpec {
        path: "ball generate box",
        doc: "Place non-overlapping spheres at random (seeded) inside an axis-aligned box.",
        args: boxed,
        run: generate_box,
    });
    let mut cyl = vec![
        ArgSpec::key("base", ArgKind::Vec3(Dim::LENGTH), "centre of the bottom disc").required(),
        ArgSpec::key("diameter", ArgKind::Number(Dim::LENGTH), "cylinder diameter").required(),
        ArgSpec::key("height", ArgKind::Number(Dim::LENGTH), "cylinder height").required(),
    ];
    cyl.extend(amount_and_size());
    r.add_command(CommandSpec {
        path: "ball generate cylinder",
        doc: "Place non-overlapping spheres at random (seeded) inside a vertical cylinder.",
        args: cyl,
        run: generate_cylinder,
    });
}

fn create(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let mat = it.host.material(a.name("material")).map_err(|e| e.at(a.span("material")))?;
    let w = &mut it.host.world;
    let i = w.add_sphere(v3(a.vec3("position")), a.f64("radius"), mat).map_err(engine_error)?;
    w.set_velocity(i, v3(a.vec3("velocity"))).map_err(engine_error)?;
    w.set_angular_velocity(i, v3(a.vec3("spin"))).map_err(engine_error)
}

fn generate_box(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let region = Region::Box { min: v3(a.vec3("from")), max: v3(a.vec3("to")) };
    generate(it, a, region)
}

fn generate_cylinder(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let region =
        Region::Cylinder { base: v3(a.vec3("base")), radius: 0.5 * a.f64("diameter"), height: a.f64("height") };
    generate(it, a, region)
}

fn generate(it: &mut Interp, a: &Args, region: Region) -> Result<(), RuntimeError> {
    let amount = match (a.opt_int("count"), a.opt_f64("porosity")) {
        (Some(n), None) if n >= 0 => Amount::Count(n as usize),
        (None, Some(p)) => Amount::Porosity(p),
        (Some(_), Some(_)) => return Err(arg_error(a, "porosity", "give either `count` or `porosity`, not both")),
        (None, None) => return Err(arg_error(a, "count", "give `count N` or `porosity P`")),
        (Some(n), None) => return Err(arg_error(a, "count", &format!("count {n} is negative"))),
    };
    let (r_min, r_max) = match (a.opt_f64("radius"), a.opt_f64("rmin"), a.opt_f64("rmax")) {
        (Some(r), None, None) => (r, r),
        (None, Some(lo), Some(hi)) => (lo, hi),
        _ => return Err(arg_error(a, "radius", "give `radius R`, or both `rmin` and `rmax`")),
    };
    let material = it.host.material(a.name("material")).map_err(|e| e.at(a.span("material")))?;
    let spec = GenerateSpec {
        region,
        amount,
        r_min,
        r_max,
        material,
        seed: it.host.next_seed(),
        attempts_per_sphere: a.int("attempts").max(1) as usize,
    };
    generate_spheres(&mut it.host.world, &spec).map(|_| ()).map_err(engine_error)
}

fn arg_error(a: &Args, at: &str, message: &str) -> RuntimeError {
    RuntimeError::new("impact::arg::combination", message.to_string()).at(a.span(at))
}
