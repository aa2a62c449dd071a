//! `grain template` (a mesh filled with spheres, kept by name), `grain create` (one grain of a
//! template at a size and orientation, as a rigid clump or a bonded cluster), the `grain.*`
//! functions, and [`place_grain`], the Rust entry other commands (sample generation) use.

use super::{engine_error, v3};
use crate::session::Session;
use impact_dem::trimesh::TriMesh;
use impact_dem::{BodyId, BondParamsId, MaterialId, Vec3};
use impact_grains::{FillParams, GrainTemplate, random_orientation};
use impact_lang::{
    ArgKind, ArgSpec, Args, CommandSpec, Dim, FunctionSpec, Interpreter, ParamSpec, Registry, RuntimeError, Span, Value,
};
use nalgebra::UnitQuaternion;
use std::collections::BTreeMap;
use std::ops::Range;

type Interp = Interpreter<Session>;

/// Index of a placed grain in `Session::grains` (0-based; scripts see it 1-based).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct GrainId(pub u32);

/// How a grain is built from its template.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub enum GrainKind {
    /// An unbreakable clump: the template's spheres on one rigid body with the mesh's mass
    /// and inertia.
    Rigid,
    /// Free spheres joined by parallel bonds `bond` between members whose surfaces are at most
    /// `gap` [m] apart (at the placed size); member density chosen so the grain has the
    /// mesh's mass.
    Bonded {
        /// Bond parameters (`bond property`).
        bond: BondParamsId,
        /// Bonding gap tolerance [m].
        gap: f64,
    },
    /// Rigid fragments (slabs of the members across the grain's long axis, each a clump)
    /// joined by parallel bonds `bond` between members of different fragments at most `gap`
    /// [m] apart; the fragments together have the mesh's mass (`impact_grains::fragment`).
    Fragments {
        /// Bond parameters (`bond property`).
        bond: BondParamsId,
        /// Bonding gap tolerance [m].
        gap: f64,
        /// Fragments per grain [-] (at most its member count).
        count: u32,
    },
}

/// One grain to place.
#[derive(Debug, Clone, Copy)]
pub struct NewGrain<'a> {
    /// Template name (`grain template NAME`).
    pub template: &'a str,
    /// World position of the grain's mesh centroid [m].
    pub at: Vec3,
    /// Sieve size of the placed grain (the template's intermediate dimension scaled) [m].
    pub size: f64,
    /// Rotation of the template's mesh axes into the world.
    pub rotation: UnitQuaternion<f64>,
    /// Rigid or bonded.
    pub kind: GrainKind,
    /// Material of the member spheres (density, contact law, local damping).
    pub material: MaterialId,
}

/// A placed grain.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct Grain {
    /// Its template's name.
    pub template: String,
    /// Rigid or bonded (with its bond parameters).
    pub kind: GrainKind,
    /// The clump's body (rigid grains).
    pub body: Option<BodyId>,
    /// Its member spheres (engine indices).
    pub spheres: Range<usize>,
    /// Bonds created for it [-].
    pub bonds: usize,
    /// Sieve size [m].
    pub size: f64,
    /// Mass [kg] (mesh volume at the scaled size times the material density).
    pub mass: f64,
}

/// Places one grain in the session's world and returns its id. Errors carry no span (the
/// caller adds its own with `.at(span)`).
pub fn place_grain(session: &mut Session, grain: &NewGrain) -> Result<GrainId, RuntimeError> {
    let template = template(&session.templates, grain.template)?;
    let density = session
        .world
        .material(grain.material)
        .map(|m| m.density)
        .ok_or_else(|| RuntimeError::new("impact::engine::unknown_material", "no such material"))?;
    let scale = template.scale_for(grain.size).map_err(grain_error)?;
    let id = GrainId(session.grains.len() as u32);
    let w = &mut session.world;
    let first = w.sphere_count();
    let (body, bonds, mass) = match grain.kind {
        GrainKind::Rigid => {
            let clump = template.clump(scale, density).map_err(grain_error)?;
            let body = w.add_clump(&clump, grain.at, grain.rotation, grain.material).map_err(engine_error)?;
            (Some(body), 0, clump.properties.mass)
        }
        GrainKind::Bonded { bond, gap } => {
            let cluster = template.bonded(scale, density, gap).map_err(grain_error)?;
            add_cluster(w, &cluster, (grain.at, grain.rotation), (grain.material, bond), id.0)?;
            (None, cluster.bonds.len(), template.mass_properties(scale, density).mass)
        }
        GrainKind::Fragments { bond, gap, count } => {
            let props = template.mass_properties(scale, density);
            let fill = template.fill.scaled(scale);
            let cut = Fragmented { props: &props, fill: &fill, count, gap };
            let bonds = add_fragments(w, &cut, (grain.at, grain.rotation), (grain.material, bond), id.0)?;
            (None, bonds, props.mass)
        }
    };
    let spheres = first..session.world.sphere_count();
    session.grains.push(Grain {
        template: grain.template.to_string(),
        kind: grain.kind,
        body,
        spheres,
        bonds,
        size: grain.size,
        mass,
    });
    Ok(id)
}

/// Adds `cluster` to the world at `at` [m] turned by `rotation`: its members as free spheres
/// of `material` at the cluster's member density, its bonded pairs joined by `bond` and
/// numbered as grain `grain` (in `/bonds/breaks`).
pub(super) fn add_cluster(
    w: &mut impact_dem::World,
    cluster: &impact_grains::BondedClusterTemplate,
    (at, rotation): (Vec3, UnitQuaternion<f64>),
    (material, bond): (MaterialId, impact_dem::BondParamsId),
    grain: u32,
) -> Result<(), RuntimeError> {
    let first = w.sphere_count();
    for (c, &r) in cluster.centres.iter().zip(&cluster.radii) {
        let i = w.add_sphere(at + rotation * c, r, material).map_err(engine_error)?;
        w.set_sphere_density(i, cluster.member_density).map_err(engine_error)?;
    }
    for &[a, b] in &cluster.bonds {
        w.add_bond(first + a as usize, first + b as usize, bond, grain).map_err(engine_error)?;
    }
    Ok(())
}

/// A grain to place as bonded rigid fragments: its solid's mass properties and its fill, in
/// the mesh frame at the grain's scale, cut into `count` fragments bonded where at most `gap`
/// [m] apart.
pub(super) struct Fragmented<'a> {
    /// Mass properties of the grain's solid (mass [kg], centroid [m], inertia [kg m^2]).
    pub props: &'a impact_dem::rigid::MassProperties,
    /// Its member spheres (centres and radii [m]).
    pub fill: &'a impact_grains::SphereFill,
    /// Fragments [-].
    pub count: u32,
    /// Bonding gap tolerance [m].
    pub gap: f64,
}

/// Cuts `grain` into its fragments (`impact_grains::fragment_grain`, on the sample
/// generator's union grid) and adds them with the mesh centroid at `at` [m] turned by
/// `rotation`: each fragment a rigid clump of `material` (members in fragment-major order),
/// the bonds across fragments joined by `bond` and numbered as grain `id`. Returns the number
/// of bonds.
pub(super) fn add_fragments(
    w: &mut impact_dem::World,
    grain: &Fragmented,
    (at, rotation): (Vec3, UnitQuaternion<f64>),
    (material, bond): (MaterialId, BondParamsId),
    id: u32,
) -> Result<usize, RuntimeError> {
    let grid = impact_grains::PackingTemplate::UNION_GRID;
    let cut = impact_grains::fragment_grain(grain.props, grain.fill, grain.count as usize, grain.gap, grid)
        .map_err(grain_error)?;
    let first = w.sphere_count();
    for f in &cut.fragments {
        let position = at + rotation * (f.properties.centroid - grain.props.centroid);
        w.add_clump(f, position, rotation, material).map_err(engine_error)?;
    }
    for &[a, b] in &cut.bonds {
        w.add_bond(first + a as usize, first + b as usize, bond, id).map_err(engine_error)?;
    }
    Ok(cut.bonds.len())
}

fn template<'a>(templates: &'a BTreeMap<String, GrainTemplate>, name: &str) -> Result<&'a GrainTemplate, RuntimeError> {
    templates.get(name).ok_or_else(|| {
        let known: Vec<&str> = templates.keys().map(String::as_str).collect();
        let help = if known.is_empty() {
            "define one first: `grain template NAME mesh \"file.obj\" spheres 30 min_radius 2 mm`".to_string()
        } else {
            format!("known templates: {}", known.join(", "))
        };
        RuntimeError::new("impact::grain::unknown_template", format!("no grain template named `{name}`"))
            .with_help(help)
    })
}

fn grain_error(e: impact_grains::GrainError) -> RuntimeError {
    RuntimeError::new("impact::grain::template", e.to_string())
}

pub(super) fn register(r: &mut Registry<Session>) {
    r.add_command(CommandSpec {
        path: "grain template",
        doc: "Fill a closed mesh (STL/OBJ, relative to the script) with spheres (distance-field method) and \
              keep it as a named grain template; prints the fill quality (volume and principal inertia \
              ratios of the union of spheres to the mesh).",
        args: vec![
            ArgSpec::positional("name", ArgKind::Name, "the template's name"),
            ArgSpec::key("mesh", ArgKind::Str, "mesh file (.stl or .obj), relative to the script").required(),
            ArgSpec::key("scale", ArgKind::Number(Dim::NONE), "factor applied to the mesh coordinates (0.001 for mm)")
                .default("1"),
            ArgSpec::key("spheres", ArgKind::Integer, "largest number of spheres").required(),
            ArgSpec::key(
                "min_radius",
                ArgKind::Number(Dim::LENGTH),
                "smallest sphere radius placed (at the mesh's size)",
            )
            .required(),
            ArgSpec::key(
                "overlap",
                ArgKind::Number(Dim::NONE),
                "how deep a sphere may reach into an earlier one, fraction of its radius, in [0, 1)",
            )
            .default("0.5"),
            ArgSpec::key("resolution", ArgKind::Integer, "voxels along the longest side of the mesh's box (8 to 400)")
                .default("64"),
            ArgSpec::key(
                "fill_volume",
                ArgKind::Number(Dim::NONE),
                "grow the spheres (radii times one factor) until their union has this many times the mesh's volume \
                 (1: the mesh's, as `sample generate ... fill_volume 1`); default: the inscribed fill",
            )
            .optional(),
        ],
        run: grain_template,
    });
    r.add_command(CommandSpec {
        path: "grain create",
        doc: "Place one grain of a template: its mesh centroid at `at`, scaled to sieve size `size`, turned by \
              `angles` (roll, pitch, yaw) or at a random orientation (seeded), as a rigid clump (mass and \
              inertia of the mesh) or a bonded cluster (free spheres joined by parallel bonds).",
        args: vec![
            ArgSpec::key("template", ArgKind::Name, "template name (`grain template`)").required(),
            ArgSpec::key("at", ArgKind::Vec3(Dim::LENGTH), "where the mesh centroid goes").required(),
            ArgSpec::key("size", ArgKind::Number(Dim::LENGTH), "sieve size (intermediate dimension) of the grain")
                .required(),
            ArgSpec::key(
                "orientation",
                ArgKind::Choice(&["random", "fixed"]),
                "`random` (seeded) or `fixed` (by `angles`, the default)",
            )
            .default("\"fixed\""),
            ArgSpec::key("angles", ArgKind::Vec3(Dim::NONE), "roll, pitch, yaw of the template [rad; write deg]")
                .default("(0, 0, 0)"),
            ArgSpec::key("kind", ArgKind::Choice(&["rigid", "bonded"]), "rigid clump or bonded cluster").required(),
            ArgSpec::key("material", ArgKind::Name, "material of the member spheres").required(),
            ArgSpec::key("bond", ArgKind::Name, "bond property name (`bond property`), needed by `kind bonded`")
                .optional(),
            ArgSpec::key(
                "gap",
                ArgKind::Number(Dim::LENGTH),
                "members whose surfaces are at most this far apart are bonded",
            )
            .default("0 m"),
            ArgSpec::key("fragments", ArgKind::Integer, super::sample::FRAGMENTS_DOC).optional(),
            ArgSpec::key("name", ArgKind::Name, "body name of a rigid grain (for `body.pos`)").optional(),
        ],
        run: grain_create,
    });
    let per_template = |name, doc, returns, run| FunctionSpec {
        name,
        doc,
        params: vec![ParamSpec { name: "template", kind: ArgKind::Name }],
        returns,
        run,
    };
    r.add_function(per_template(
        "grain.volume_ratio",
        "volume of the union of the template's spheres / mesh volume [-]",
        ArgKind::Number(Dim::NONE),
        |s, a, sp| Ok(Value::scalar(named(s, a, sp)?.quality.volume_ratio)),
    ));
    r.add_function(per_template(
        "grain.inertia_ratios",
        "principal moments of the union of spheres / the mesh's, ascending [-]",
        ArgKind::Vec3(Dim::NONE),
        |s, a, sp| {
            let q = named(s, a, sp)?.quality.inertia_ratios;
            Ok(Value::Vec3([q.x, q.y, q.z], Dim::NONE))
        },
    ));
    r.add_function(per_template(
        "grain.spheres",
        "number of spheres of the template's fill",
        ArgKind::Number(Dim::NONE),
        |s, a, sp| Ok(Value::scalar(named(s, a, sp)?.fill.radii.len() as f64)),
    ));
    r.add_function(per_template(
        "grain.sieve_size",
        "sieve size (intermediate dimension) of the template's mesh [m]",
        ArgKind::Number(Dim::LENGTH),
        |s, a, sp| Ok(Value::num(named(s, a, sp)?.sieve_size, Dim::LENGTH)),
    ));
    let per_grain = |name, doc, returns, run| FunctionSpec {
        name,
        doc,
        params: vec![ParamSpec { name: "grain", kind: ArgKind::Integer }],
        returns,
        run,
    };
    r.add_function(per_grain(
        "grain.bonds",
        "parallel bonds created for grain `n` (1-based, order of `grain create`)",
        ArgKind::Number(Dim::NONE),
        |s, a, sp| Ok(Value::scalar(placed(s, a, sp)?.bonds as f64)),
    ));
    r.add_function(per_grain(
        "grain.broken",
        "broken parallel bonds of grain `n` (1-based)",
        ArgKind::Number(Dim::NONE),
        |s, a, sp| {
            let id = placed_index(s, a, sp)? as u32;
            let set = s.world.bonds();
            let broken = set.grains.iter().zip(&set.states).filter(|(g, st)| **g == id && st.broken).count();
            Ok(Value::scalar(broken as f64))
        },
    ));
    r.add_function(per_grain(
        "grain.mass",
        "mass of grain `n` (1-based): its mesh volume at the placed size times the density [kg]",
        ArgKind::Number(Dim::MASS),
        |s, a, sp| Ok(Value::num(placed(s, a, sp)?.mass, Dim::MASS)),
    ));
    r.add_function(FunctionSpec {
        name: "grain.count",
        doc: "number of grains placed",
        params: vec![],
        returns: ArgKind::Number(Dim::NONE),
        run: |s, _, _| Ok(Value::scalar(s.grains.len() as f64)),
    });
}

fn named<'a>(s: &'a Session, args: &[Value], span: Span) -> Result<&'a GrainTemplate, RuntimeError> {
    let name = args.first().and_then(Value::as_str).unwrap_or("");
    template(&s.templates, name).map_err(|e| e.at(span))
}

/// Index of the grain numbered (1-based) by the first argument.
fn placed_index(s: &Session, args: &[Value], span: Span) -> Result<usize, RuntimeError> {
    let n = args.first().and_then(Value::as_f64).unwrap_or(0.0);
    let count = s.grains.len();
    if n >= 1.0 && n <= count as f64 && n.fract() == 0.0 {
        Ok(n as usize - 1)
    } else {
        Err(RuntimeError::new(
            "impact::engine::unknown_id",
            format!("no grain number {n} (there are {count}; numbers start at 1)"),
        )
        .at(span))
    }
}

fn placed<'a>(s: &'a Session, args: &[Value], span: Span) -> Result<&'a Grain, RuntimeError> {
    Ok(&s.grains[placed_index(s, args, span)?])
}

fn grain_template(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let name = a.name("name").to_string();
    if it.host.templates.contains_key(&name) {
        return Err(RuntimeError::new(
            "impact::grain::duplicate_template",
            format!("a grain template named `{name}` exists already"),
        )
        .at(a.span("name")));
    }
    let path = it.host.script_dir.join(a.str("mesh"));
    let mut mesh = TriMesh::read(&path).map_err(|e| {
        RuntimeError::new("impact::engine::mesh", e.to_string())
            .at(a.span("mesh"))
            .with_help("paths are relative to the script's directory")
    })?;
    let scale = a.f64("scale");
    if !(scale > 0.0 && scale.is_finite()) {
        return Err(RuntimeError::new("impact::arg::range", "`scale` must be positive").at(a.span("scale")));
    }
    mesh.scale(scale);
    let count = a.int("spheres");
    let resolution = a.int("resolution");
    if count < 1 {
        return Err(RuntimeError::new("impact::arg::range", "`spheres` must be at least 1").at(a.span("spheres")));
    }
    if !(8..=400).contains(&resolution) {
        return Err(RuntimeError::new("impact::arg::range", "`resolution` must be 8 to 400").at(a.span("resolution")));
    }
    let params = FillParams {
        max_spheres: count as usize,
        min_radius: a.f64("min_radius"),
        overlap: a.f64("overlap"),
        resolution: resolution as usize,
    };
    let mut t = GrainTemplate::new(mesh, &params).map_err(|e| grain_error(e).at(a.command_span()))?;
    if let Some(v) = a.opt_f64("fill_volume") {
        t.grow_to_volume(v).map_err(|e| {
            RuntimeError::new("impact::arg::range", e.to_string())
                .at(a.span("fill_volume"))
                .with_help("a fraction of the mesh's volume above 0 and at most 2 (1: the mesh's)")
        })?;
    }
    let q = &t.quality;
    let line = format!(
        "grain template {name}: {} spheres, volume ratio {:.3}, inertia ratios ({:.3}, {:.3}, {:.3}), sieve size {:.4} m",
        t.fill.radii.len(),
        q.volume_ratio,
        q.inertia_ratios.x,
        q.inertia_ratios.y,
        q.inertia_ratios.z,
        t.sieve_size
    );
    it.host.templates.insert(name, t);
    it.print_line(&line)
}

fn grain_create(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let material = it.host.material(a.name("material")).map_err(|e| e.at(a.span("material")))?;
    let name = a.opt_str("name").map(str::to_string);
    if let Some(n) = &name
        && it.host.bodies.contains_key(n)
    {
        return Err(RuntimeError::new("impact::engine::duplicate_body", format!("a body named `{n}` exists already"))
            .at(a.span("name")));
    }
    let kind = super::sample::grain_kind(it, a)?;
    let rotation = if a.str("orientation") == "random" {
        let seed = it.host.next_seed();
        random_orientation(seed)
    } else {
        let [rx, ry, rz] = a.vec3("angles");
        UnitQuaternion::from_euler_angles(rx, ry, rz)
    };
    let grain =
        NewGrain { template: a.name("template"), at: v3(a.vec3("at")), size: a.f64("size"), rotation, kind, material };
    let id = place_grain(&mut it.host, &grain).map_err(|e| e.at(a.command_span()))?;
    if let (Some(n), Some(body)) = (name, it.host.grains[id.0 as usize].body) {
        it.host.bodies.insert(n, body);
    }
    Ok(())
}
