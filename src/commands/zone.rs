//! Continuum commands (`zone material`, `layer`, `zone cylinder`, `zone box`, `zone support`,
//! `zone quiet`, `zone pressure`, `zone couple face`, `zone couple every`, `membrane`, `membrane pressure`,
//! `membrane couple`) and the `zone.*`, `membrane.*` and `energy.*` (continuum and session
//! balance) host functions that read the continuum in expressions.

use crate::session::Session;
use crate::zones::{
    LayerDecl, MembraneBody, ZoneBody, ZoneMaterialSpec, ZoneModelSpec, Zones, damping_from, no_zones, zone_error,
};
use impact_continuum::{
    ContinuumModel, CylinderSpec, HexMesh, Integration, LayerSpec, Membrane, MembraneMaterial, MembraneSettings,
    ModelSettings, Support, Vec3,
};
use impact_lang::{
    ArgKind, ArgSpec, Args, CommandSpec, Dim, FunctionSpec, Interpreter, ParamSpec, Registry, RuntimeError, Span, Value,
};
use std::collections::BTreeMap;

type Interp = Interpreter<Session>;

const SUPPORTS: &[&str] = &["fixed", "roller_x", "roller_y", "roller_z", "normal", "free"];

pub(super) fn register(r: &mut Registry<Session>) {
    register_commands(r);
    register_functions(r);
}

fn register_commands(r: &mut Registry<Session>) {
    r.add_command(CommandSpec {
        path: "zone material",
        doc: "Define a zone (continuum) material. Angles take `deg`; `damping_ratio` alone is realised as local \
              damping of the same free-vibration decay, with `damping_frequency` as stiffness-proportional Rayleigh.",
        args: vec![
            ArgSpec::positional("name", ArgKind::Name, "the material's name"),
            ArgSpec::positional("model", ArgKind::Choice(&["elastic", "mohr_coulomb"]), "constitutive model"),
            ArgSpec::key("density", ArgKind::Number(Dim::DENSITY), "mass density").required(),
            ArgSpec::key("young", ArgKind::Number(Dim::PRESSURE), "Young's modulus").required(),
            ArgSpec::key("poisson", ArgKind::Number(Dim::NONE), "Poisson's ratio").required(),
            ArgSpec::key("cohesion", ArgKind::Number(Dim::PRESSURE), "cohesion (mohr_coulomb)").optional(),
            ArgSpec::key("friction", ArgKind::Number(Dim::NONE), "friction angle, e.g. `39 deg` (mohr_coulomb)")
                .optional(),
            ArgSpec::key("dilation", ArgKind::Number(Dim::NONE), "dilation angle, e.g. `9 deg` (mohr_coulomb)")
                .optional(),
            ArgSpec::key(
                "tension",
                ArgKind::Number(Dim::PRESSURE),
                "tensile strength (mohr_coulomb; default c / tan phi)",
            )
            .optional(),
            ArgSpec::key("damping_ratio", ArgKind::Number(Dim::NONE), "damping ratio, fraction of critical").optional(),
            ArgSpec::key("local_damping", ArgKind::Number(Dim::NONE), "FLAC local damping coefficient alpha in [0, 1)")
                .optional(),
            ArgSpec::key(
                "damping_frequency",
                ArgKind::Number(Dim::FREQUENCY),
                "centre frequency of Rayleigh damping (with `damping_ratio`)",
            )
            .optional(),
        ],
        run: zone_material,
    });
    r.add_command(CommandSpec {
        path: "layer",
        doc: "Declare a continuum layer on top of the previous ones (bottom-up), meshed by `zone cylinder`.",
        args: vec![
            ArgSpec::positional("name", ArgKind::Name, "the layer's name (face sets `top_NAME`, `side_NAME`)"),
            ArgSpec::key("thickness", ArgKind::Number(Dim::LENGTH), "thickness").required(),
            ArgSpec::key("material", ArgKind::Name, "zone material name").required(),
            ArgSpec::key("elements", ArgKind::Integer, "zones through the thickness").default("2"),
        ],
        run: layer,
    });
    r.add_command(CommandSpec {
        path: "zone cylinder",
        doc: "Mesh the declared layers as a cylinder around the z axis (O-grid). Face sets: bottom, top, side, \
              side_LAYER, top_LAYER, interface_BELOW_ABOVE. Uses the `gravity` given so far.",
        args: vec![
            ArgSpec::key("radius", ArgKind::Number(Dim::LENGTH), "radius").required(),
            ArgSpec::key("base", ArgKind::Number(Dim::LENGTH), "elevation of the bottom face").default("0 m"),
            ArgSpec::key("core", ArgKind::Integer, "cells along a side of the square core (4 x this around)")
                .default("4"),
            ArgSpec::key("ring", ArgKind::Integer, "cells across the ring, core to surface").default("3"),
            ArgSpec::key("core_fraction", ArgKind::Number(Dim::NONE), "core half-side over the radius, in [0.1, 0.7]")
                .default("0.45"),
            ArgSpec::flag("large_strain", "updated Lagrangian geometry (large displacements)"),
            ArgSpec::flag(
                "reduced",
                "one-point zones with hourglass control (about 3x cheaper than the default B-bar)",
            ),
        ],
        run: zone_cylinder,
    });
    r.add_command(CommandSpec {
        path: "zone box",
        doc: "Mesh a box of one material (tests). Face sets: xmin xmax ymin ymax zmin zmax, bottom = zmin, top = zmax.",
        args: vec![
            ArgSpec::key("from", ArgKind::Vec3(Dim::LENGTH), "lower corner").required(),
            ArgSpec::key("to", ArgKind::Vec3(Dim::LENGTH), "upper corner").required(),
            ArgSpec::key("size", ArgKind::Vec3(Dim::NONE), "zones along x, y, z, e.g. (1, 1, 20)").required(),
            ArgSpec::key("material", ArgKind::Name, "zone material name").required(),
            ArgSpec::key("name", ArgKind::Name, "layer name of the box for `zone.stress`").default("\"box\""),
            ArgSpec::flag("large_strain", "updated Lagrangian geometry (large displacements)"),
            ArgSpec::flag(
                "reduced",
                "one-point zones with hourglass control (about 3x cheaper than the default B-bar)",
            ),
        ],
        run: zone_box,
    });
    r.add_command(CommandSpec {
        path: "zone support",
        doc: "Support condition on every node of a face set (`normal`: no motion along the face normal, e.g. a rigid ring).",
        args: vec![
            ArgSpec::positional("set", ArgKind::Name, "face set name"),
            ArgSpec::positional("kind", ArgKind::Choice(SUPPORTS), "the support"),
        ],
        run: zone_support,
    });
    r.add_command(CommandSpec {
        path: "zone quiet",
        doc: "Make a face set a quiet (viscous, Lysmer-Kuhlemeyer) absorbing boundary.",
        args: vec![ArgSpec::positional("set", ArgKind::Name, "face set name")],
        run: zone_quiet,
    });
    r.add_command(CommandSpec {
        path: "zone pressure",
        doc: "A standing uniform pressure on a face set (positive pushes into the body); 0 removes it.",
        args: vec![
            ArgSpec::positional("set", ArgKind::Name, "face set name"),
            ArgSpec::positional("pressure", ArgKind::Number(Dim::PRESSURE), "the pressure"),
        ],
        run: zone_pressure,
    });
    r.add_command(CommandSpec {
        path: "zone couple face",
        doc: "Couple a face set to the grains: its faces become a deformable wall of DEM material `material` whose \
              contact forces load the gridpoints (shape functions) and which moves with them, every DEM step.",
        args: vec![
            ArgSpec::positional("set", ArgKind::Name, "face set name, e.g. top"),
            ArgSpec::key("material", ArgKind::Name, "DEM material of the wall (its contact law with the spheres)")
                .required(),
            ArgSpec::key("name", ArgKind::Name, "wall name for `wall.force` (default zone_SET)").optional(),
        ],
        run: zone_couple_face,
    });
    r.add_command(CommandSpec {
        path: "zone couple every",
        doc: "Exchange with the continuum once every N DEM steps: it advances across the N steps under the mean \
              contact force of the previous N (impulse kept), the coupled walls following its trajectory. The DEM's \
              critical step then keeps N dt below sqrt(m / kn) of the gridpoints. Default 1 (every step).",
        args: vec![ArgSpec::positional("steps", ArgKind::Integer, "DEM steps per exchange, >= 1")],
        run: zone_couple_every,
    });
    r.add_command(CommandSpec {
        path: "membrane couple",
        doc: "Couple the membrane to the grains: its triangles become a deformable wall of DEM material `material` \
              (grains touch its inner face), loaded and moved every DEM step.",
        args: vec![
            ArgSpec::key("material", ArgKind::Name, "DEM material of the wall (its contact law with the spheres)")
                .required(),
            ArgSpec::key("name", ArgKind::Name, "wall name for `wall.force`").default("\"membrane\""),
        ],
        run: membrane_couple,
    });
    r.add_command(CommandSpec {
        path: "membrane",
        doc: "A cylindrical triangulated rubber membrane around the z axis (the paper: 7 mm, 34.65 MPa, 0.42, 1060 kg/m^3).",
        args: vec![
            ArgSpec::key("radius", ArgKind::Number(Dim::LENGTH), "radius").required(),
            ArgSpec::key("height", ArgKind::Number(Dim::LENGTH), "height").required(),
            ArgSpec::key("base", ArgKind::Number(Dim::LENGTH), "elevation of the bottom edge").default("0 m"),
            ArgSpec::key("thickness", ArgKind::Number(Dim::LENGTH), "wall thickness").required(),
            ArgSpec::key("young", ArgKind::Number(Dim::PRESSURE), "Young's modulus").required(),
            ArgSpec::key("poisson", ArgKind::Number(Dim::NONE), "Poisson's ratio").required(),
            ArgSpec::key("density", ArgKind::Number(Dim::DENSITY), "mass density").required(),
            ArgSpec::key("resolution", ArgKind::Integer, "nodes around the circumference").default("48"),
            ArgSpec::key("damping", ArgKind::Number(Dim::NONE), "local damping coefficient in [0, 1)").default("0"),
            ArgSpec::key("ends", ArgKind::Choice(&["sliding", "fixed"]), "`sliding`: bottom edge held in z only; `fixed`: both edges held").default("\"sliding\""),
        ],
        run: membrane,
    });
    r.add_command(CommandSpec {
        path: "membrane pressure",
        doc: "A standing internal pressure on the membrane (positive pushes outward, follows the deformed surface).",
        args: vec![ArgSpec::positional("pressure", ArgKind::Number(Dim::PRESSURE), "the pressure")],
        run: membrane_pressure,
    });
}

fn zones(it: &mut Interp) -> &mut Zones {
    it.host.zones.get_or_insert_with(Zones::default)
}

fn range(a: &Args, key: &str, what: String) -> RuntimeError {
    RuntimeError::new("impact::arg::range", what).at(a.span(key))
}

/// An angle argument in radians (the script writes `deg`), returned in degrees.
fn angle_deg(a: &Args, key: &str) -> Result<f64, RuntimeError> {
    let v = a.opt_f64(key).unwrap_or(0.0);
    if !(0.0..std::f64::consts::FRAC_PI_2).contains(&v) {
        return Err(range(a, key, format!("`{key}` must be an angle in [0, 90) deg, got {:.4} deg", v.to_degrees()))
            .with_help(format!("write the unit: `{key} 30 deg` (a bare number is taken in radians)")));
    }
    Ok(v.to_degrees())
}

fn zone_material(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let name = a.name("name").to_string();
    if zones(it).materials.contains_key(&name) {
        return Err(RuntimeError::new(
            "impact::zone::duplicate_material",
            format!("zone material `{name}` is already defined"),
        )
        .at(a.span("name"))
        .with_help("give the new material another name"));
    }
    let model = if a.str("model") == "elastic" {
        if let Some(k) = ["cohesion", "friction", "dilation", "tension"].into_iter().find(|k| a.has(k)) {
            return Err(RuntimeError::new(
                "impact::zone::not_plastic",
                format!("`{k}` only applies to `mohr_coulomb`"),
            )
            .at(a.span(k))
            .with_help("drop it, or declare the material `mohr_coulomb`"));
        }
        ZoneModelSpec::Elastic
    } else {
        ZoneModelSpec::MohrCoulomb {
            cohesion: a.opt_f64("cohesion").unwrap_or(0.0),
            friction_deg: angle_deg(a, "friction")?,
            dilation_deg: angle_deg(a, "dilation")?,
            tension: a.opt_f64("tension"),
        }
    };
    let (local, ratio, freq) = (a.opt_f64("local_damping"), a.opt_f64("damping_ratio"), a.opt_f64("damping_frequency"));
    if local.is_some() && ratio.is_some() {
        return Err(RuntimeError::new("impact::zone::damping", "give `damping_ratio` or `local_damping`, not both")
            .at(a.span("local_damping")));
    }
    if freq.is_some() && ratio.is_none() {
        return Err(RuntimeError::new("impact::zone::damping", "`damping_frequency` needs a `damping_ratio`")
            .at(a.span("damping_frequency")));
    }
    if let Some(z) = ratio
        && !(0.0..1.0).contains(&z)
    {
        return Err(range(a, "damping_ratio", format!("the damping ratio must be in [0, 1), got {z}")));
    }
    if let Some(f) = freq
        && !(f > 0.0 && f.is_finite())
    {
        return Err(range(a, "damping_frequency", format!("the damping frequency must be positive, got {f} Hz")));
    }
    let spec = ZoneMaterialSpec {
        name: name.clone(),
        density: a.f64("density"),
        young: a.f64("young"),
        poisson: a.f64("poisson"),
        model,
        damping: damping_from(local, ratio, freq),
    };
    // Build once now so range errors show at the declaration, not at meshing.
    spec.build().map_err(|e| zone_error(e).at(a.command_span()))?;
    zones(it).materials.insert(name, spec);
    Ok(())
}

fn unknown_material(z: &Zones, name: &str, span: Span) -> RuntimeError {
    let known: Vec<&str> = z.materials.keys().map(String::as_str).collect();
    let help = if known.is_empty() {
        "define one first: `zone material NAME elastic density ... young ... poisson ...`".to_string()
    } else {
        format!("known zone materials: {}", known.join(", "))
    };
    RuntimeError::new("impact::zone::unknown_material", format!("no zone material named `{name}`"))
        .at(span)
        .with_help(help)
}

fn already_meshed(z: &Zones, span: Span) -> Result<(), RuntimeError> {
    if z.body.is_some() {
        return Err(RuntimeError::new("impact::zone::exists", "the zones are already built")
            .at(span)
            .with_help("declare layers and materials before `zone cylinder` / `zone box`; one zone mesh per run"));
    }
    Ok(())
}

fn layer(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let z = zones(it);
    already_meshed(z, a.command_span())?;
    let name = a.name("name").to_string();
    if z.layers.iter().any(|l| l.name == name) {
        return Err(RuntimeError::new(
            "impact::zone::duplicate_layer",
            format!("a layer named `{name}` exists already"),
        )
        .at(a.span("name")));
    }
    let material = a.name("material").to_string();
    if !z.materials.contains_key(&material) {
        return Err(unknown_material(z, &material, a.span("material")));
    }
    let thickness = a.f64("thickness");
    if !(thickness > 0.0 && thickness.is_finite()) {
        return Err(range(a, "thickness", format!("the thickness must be positive, got {thickness} m")));
    }
    let elements = a.int("elements");
    if !(1..=10_000).contains(&elements) {
        return Err(range(a, "elements", format!("`elements` must be in 1..=10000, got {elements}")));
    }
    z.layers.push(LayerDecl { name, thickness, material, elements: elements as usize });
    Ok(())
}

/// Solver materials for a set of material names (in name order) and the index of each name.
fn solver_materials(
    z: &Zones,
    names: &[&str],
) -> Result<(Vec<impact_continuum::ZoneMaterial>, BTreeMap<String, usize>), RuntimeError> {
    let mut index = BTreeMap::new();
    let mut mats = Vec::new();
    for &n in names {
        if index.contains_key(n) {
            continue;
        }
        let spec = z.materials.get(n).ok_or_else(|| unknown_material(z, n, Span::default()))?;
        index.insert(n.to_string(), mats.len());
        mats.push(spec.build().map_err(zone_error)?);
    }
    Ok((mats, index))
}

fn settings(it: &Interp, a: &Args) -> (ModelSettings, [f64; 3]) {
    let g = it.host.world.gravity();
    let gravity = [g.x, g.y, g.z];
    // Reduced: one Gauss point with Flanagan-Belytschko hourglass control, kappa 0.1 (the
    // continuum's tests/reduced.rs); about 3x cheaper a step, which matters once coupled.
    let integration = if a.flag("reduced") { Integration::Reduced { hourglass: 0.1 } } else { Integration::BBar };
    (
        ModelSettings {
            gravity: Vec3::from(gravity),
            large_strain: a.flag("large_strain"),
            integration,
            ..ModelSettings::default()
        },
        gravity,
    )
}

fn positive_int(a: &Args, key: &str) -> Result<usize, RuntimeError> {
    let v = a.int(key);
    if !(1..=1000).contains(&v) {
        return Err(range(a, key, format!("`{key}` must be in 1..=1000, got {v}")));
    }
    Ok(v as usize)
}

fn zone_cylinder(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let (settings, gravity) = settings(it, a);
    let (core, ring) = (positive_int(a, "core")?, positive_int(a, "ring")?);
    let z = zones(it);
    already_meshed(z, a.command_span())?;
    if z.layers.is_empty() {
        return Err(RuntimeError::new(
            "impact::zone::no_layers",
            "`zone cylinder` needs layers to mesh, and none is declared",
        )
        .at(a.command_span())
        .with_help("declare them bottom-up first: `layer NAME thickness T material M`"));
    }
    let names: Vec<&str> = z.layers.iter().map(|l| l.material.as_str()).collect();
    let (mats, index) = solver_materials(z, &names)?;
    let spec = CylinderSpec {
        radius: a.f64("radius"),
        base_z: a.f64("base"),
        core_divisions: core,
        ring_divisions: ring,
        core_fraction: a.f64("core_fraction"),
        layers: z
            .layers
            .iter()
            .map(|l| LayerSpec {
                name: l.name.clone(),
                thickness: l.thickness,
                material: index[&l.material],
                elements: l.elements,
            })
            .collect(),
    };
    let mesh = HexMesh::cylinder(&spec).map_err(|e| zone_error(e).at(a.command_span()))?;
    // Zone order: element levels bottom-up, each level the same number of zones.
    let per_level = mesh.zones.len() / z.layers.iter().map(|l| l.elements).sum::<usize>().max(1);
    let mut layer_zones = BTreeMap::new();
    let mut first = 0;
    for l in &z.layers {
        let n = l.elements * per_level;
        layer_zones.insert(l.name.clone(), (first..first + n).collect());
        first += n;
    }
    let model = ContinuumModel::new(mesh, mats, settings).map_err(|e| zone_error(e).at(a.command_span()))?;
    z.body = Some(ZoneBody::new(model, layer_zones, gravity));
    Ok(())
}

fn zone_box(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let (settings, gravity) = settings(it, a);
    let (lo, hi, n) = (a.vec3("from"), a.vec3("to"), a.vec3("size"));
    if n.iter().any(|&k| !((1.0..=10_000.0).contains(&k) && k.fract() == 0.0)) {
        return Err(range(a, "size", format!("`size` must be three whole numbers >= 1, got {n:?}")));
    }
    if (0..3).any(|k| !(hi[k] > lo[k] && hi[k].is_finite())) {
        return Err(range(a, "to", "`to` must be above `from` on every axis".into()));
    }
    let z = zones(it);
    already_meshed(z, a.command_span())?;
    let material = a.name("material");
    if !z.materials.contains_key(material) {
        return Err(unknown_material(z, material, a.span("material")));
    }
    let (mats, _) = solver_materials(z, &[material])?;
    let size = Vec3::from(hi) - Vec3::from(lo);
    let mesh = HexMesh::boxed(Vec3::from(lo), size, n.map(|k| k as usize), 0)
        .map_err(|e| zone_error(e).at(a.command_span()))?;
    let count = mesh.zones.len();
    let model = ContinuumModel::new(mesh, mats, settings).map_err(|e| zone_error(e).at(a.command_span()))?;
    let layer_zones = BTreeMap::from([(a.name("name").to_string(), (0..count).collect())]);
    z.body = Some(ZoneBody::new(model, layer_zones, gravity));
    Ok(())
}

/// The zone body and a checked face set name, or errors naming the known sets.
fn body_and_set<'a>(it: &'a mut Interp, a: &Args) -> Result<(&'a mut ZoneBody, String), RuntimeError> {
    let set = a.name("set").to_string();
    let body = it.host.zones.as_mut().and_then(|z| z.body.as_mut()).ok_or_else(|| no_zones().at(a.command_span()))?;
    if body.model.face_set(&set).is_err() {
        let known: Vec<&str> = body.model.face_set_names().collect();
        return Err(RuntimeError::new("impact::zone::unknown_set", format!("no face set named `{set}`"))
            .at(a.span("set"))
            .with_help(format!("face sets: {}", known.join(", "))));
    }
    Ok((body, set))
}

fn zone_support(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let kind = match a.str("kind") {
        "fixed" => Support::Fixed,
        "roller_x" => Support::Roller(0),
        "roller_y" => Support::Roller(1),
        "roller_z" => Support::Roller(2),
        "normal" => Support::Normal,
        _ => Support::Free,
    };
    let (body, set) = body_and_set(it, a)?;
    body.support(&set, kind).map_err(|e| zone_error(e).at(a.command_span()))
}

fn zone_quiet(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let (body, set) = body_and_set(it, a)?;
    body.model.set_quiet(&set).map_err(|e| zone_error(e).at(a.command_span()))
}

fn zone_pressure(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let p = a.f64("pressure");
    if !p.is_finite() {
        return Err(range(a, "pressure", "the pressure must be finite".into()));
    }
    let (body, set) = body_and_set(it, a)?;
    if p == 0.0 {
        body.pressures.remove(&set);
    } else {
        body.pressures.insert(set, p);
    }
    Ok(())
}

fn membrane(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    if it.host.zones.as_ref().is_some_and(|z| z.membrane.is_some()) {
        return Err(
            RuntimeError::new("impact::zone::membrane_exists", "the membrane is already built").at(a.command_span())
        );
    }
    let (radius, height) = (a.f64("radius"), a.f64("height"));
    let nc = a.int("resolution");
    if !(8..=4096).contains(&nc) {
        return Err(range(a, "resolution", format!("`resolution` must be in 8..=4096, got {nc}")));
    }
    let damping = a.f64("damping");
    if !(0.0..1.0).contains(&damping) {
        return Err(range(a, "damping", format!("`damping` must be in [0, 1), got {damping}")));
    }
    if !(radius > 0.0 && height > 0.0 && radius.is_finite() && height.is_finite()) {
        return Err(range(a, "radius", "radius and height must be positive".into()));
    }
    // Axial cells of about the circumferential size, so triangles are well shaped.
    let cell = 2.0 * std::f64::consts::PI * radius / nc as f64;
    let axial = ((height / cell).round() as usize).clamp(1, 4096);
    let material = MembraneMaterial {
        thickness: a.f64("thickness"),
        young: a.f64("young"),
        poisson: a.f64("poisson"),
        density: a.f64("density"),
    };
    let g = it.host.world.gravity();
    let settings = MembraneSettings { gravity: g, local_damping: damping, ..MembraneSettings::default() };
    let nc = nc as usize;
    let mut m = Membrane::cylinder(radius, height, a.f64("base"), nc, axial, material, settings)
        .map_err(|e| zone_error(e).at(a.command_span()))?;
    let fixed = a.str("ends") == "fixed";
    for k in 0..nc {
        let (bottom, top) = (k, axial * nc + k);
        let dofs = if fixed { [true; 3] } else { [false, false, true] };
        m.fix_node(bottom, dofs).map_err(zone_error)?;
        if fixed {
            m.fix_node(top, dofs).map_err(zone_error)?;
        }
    }
    zones(it).membrane = Some(MembraneBody { membrane: m, pressure: 0.0 });
    Ok(())
}

fn membrane_pressure(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let p = a.f64("pressure");
    if !p.is_finite() {
        return Err(range(a, "pressure", "the pressure must be finite".into()));
    }
    let m = it.host.zones.as_mut().and_then(|z| z.membrane.as_mut()).ok_or_else(|| {
        RuntimeError::new("impact::zone::no_membrane", "there is no membrane yet").at(a.command_span()).with_help(
            "build one first with `membrane radius ... height ... thickness ... young ... poisson ... density ...`",
        )
    })?;
    m.pressure = p;
    Ok(())
}

/// Registers a coupled wall under `name` in the session, refusing a name in use.
fn name_coupled_wall(it: &mut Interp, a: &Args, name: String) -> Result<(), RuntimeError> {
    if it.host.walls.contains_key(&name) {
        let key = if a.has("name") { "name" } else { "material" };
        return Err(RuntimeError::new(
            "impact::engine::duplicate_wall",
            format!("a wall named `{name}` exists already"),
        )
        .at(a.span(key))
        .with_help("give the coupled wall another name with `name NAME`"));
    }
    Ok(())
}

fn zone_couple_face(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let material = it.host.material(a.name("material")).map_err(|e| e.at(a.span("material")))?;
    let set = body_and_set(it, a)?.1;
    let name = a.opt_str("name").map_or_else(|| format!("zone_{set}"), str::to_string);
    name_coupled_wall(it, a, name.clone())?;
    let host = &mut it.host;
    let zones = host.zones.as_mut().ok_or_else(|| no_zones().at(a.command_span()))?;
    let id = zones.couple_face_set(&mut host.world, &set, material).map_err(|e| e.at(a.command_span()))?;
    host.walls.insert(name, id);
    Ok(())
}

fn zone_couple_every(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let k = a.int("steps");
    if !(1..=10_000).contains(&k) {
        return Err(range(a, "steps", format!("the exchange interval must be in 1..=10000 DEM steps, got {k}")));
    }
    let host = &mut it.host;
    let zones = host.zones.get_or_insert_with(Zones::default);
    zones.set_exchange_every(&mut host.world, k as usize).map_err(|e| e.at(a.command_span()))
}

fn membrane_couple(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let material = it.host.material(a.name("material")).map_err(|e| e.at(a.span("material")))?;
    let name = a.name("name").to_string();
    name_coupled_wall(it, a, name.clone())?;
    let host = &mut it.host;
    let zones = host.zones.as_mut().ok_or_else(|| {
        RuntimeError::new("impact::zone::no_membrane", "there is no membrane yet").at(a.command_span())
    })?;
    let id = zones.couple_membrane(&mut host.world, material).map_err(|e| e.at(a.command_span()))?;
    host.walls.insert(name, id);
    Ok(())
}

// ----- host functions -----

fn zones_of(s: &Session, span: Span) -> Result<&Zones, RuntimeError> {
    s.zones.as_ref().ok_or_else(|| no_zones().at(span))
}

fn body_of(s: &Session, span: Span) -> Result<&ZoneBody, RuntimeError> {
    zones_of(s, span)?.body().map_err(|e| e.at(span))
}

fn membrane_of(s: &Session, span: Span) -> Result<&MembraneBody, RuntimeError> {
    zones_of(s, span)?.membrane().map_err(|e| e.at(span))
}

fn name_arg(args: &[Value]) -> &str {
    args.first().and_then(Value::as_str).unwrap_or("")
}

fn set_nodes(b: &ZoneBody, set: &str, span: Span) -> Result<Vec<u32>, RuntimeError> {
    b.model.face_set_nodes(set).map_err(|_| {
        let known: Vec<&str> = b.model.face_set_names().collect();
        RuntimeError::new("impact::zone::unknown_set", format!("no face set named `{set}`"))
            .at(span)
            .with_help(format!("face sets: {}", known.join(", ")))
    })
}

/// Mean over a face set's nodes of a per-node quantity.
fn set_mean(
    s: &Session,
    args: &[Value],
    span: Span,
    f: fn(&ContinuumModel, usize) -> f64,
) -> Result<f64, RuntimeError> {
    let b = body_of(s, span)?;
    let nodes = set_nodes(b, name_arg(args), span)?;
    let sum: f64 = nodes.iter().map(|&n| f(&b.model, n as usize)).sum();
    Ok(sum / nodes.len().max(1) as f64)
}

fn register_functions(r: &mut Registry<Session>) {
    let num = ArgKind::Number;
    let scalar = |name, doc, returns, run| FunctionSpec { name, doc, params: vec![], returns, run };
    let named = |name, doc, param, returns, run| FunctionSpec {
        name,
        doc,
        params: vec![ParamSpec { name: param, kind: ArgKind::Name }],
        returns,
        run,
    };
    r.add_function(scalar("zone.count", "number of zones (0 before meshing)", num(Dim::NONE), |s, _, _| {
        let n = s.zones.as_ref().and_then(|z| z.body.as_ref()).map_or(0, |b| b.model.zone_count());
        Ok(Value::scalar(n as f64))
    }));
    r.add_function(scalar(
        "zone.dt",
        "the continuum's stable time step (zones and membrane) [s]",
        num(Dim::TIME),
        |s, _, sp| {
            let dt = zones_of(s, sp)?.stable_time_step().ok_or_else(|| no_zones().at(sp))?;
            Ok(Value::num(dt, Dim::TIME))
        },
    ));
    r.add_function(scalar("zone.time", "simulated time the zones have reached [s]", num(Dim::TIME), |s, _, sp| {
        Ok(Value::num(body_of(s, sp)?.model.time(), Dim::TIME))
    }));
    r.add_function(scalar(
        "zone.ratio",
        "continuum unbalanced-force ratio: max unbalanced force over mean load per node [-]",
        num(Dim::NONE),
        |s, _, sp| Ok(Value::scalar(zones_of(s, sp)?.ratio())),
    ));
    r.add_function(named(
        "zone.displacement",
        "mean z displacement of a face set's nodes [m]",
        "set",
        num(Dim::LENGTH),
        |s, a, sp| {
            let v = set_mean(s, a, sp, |m, n| m.displacement(n).map_or(0.0, |d| d.z))?;
            Ok(Value::num(v, Dim::LENGTH))
        },
    ));
    r.add_function(named(
        "zone.velocity",
        "mean z velocity of a face set's nodes [m/s]",
        "set",
        num(Dim::VELOCITY),
        |s, a, sp| {
            let v = set_mean(s, a, sp, |m, n| m.velocities()[n].z)?;
            Ok(Value::num(v, Dim::VELOCITY))
        },
    ));
    r.add_function(named(
        "zone.stress",
        "volume-mean vertical stress szz of a layer, tension positive [Pa]",
        "layer",
        num(Dim::PRESSURE),
        |s, a, sp| {
            let b = body_of(s, sp)?;
            let name = name_arg(a);
            let zones = b.layer_zones.get(name).ok_or_else(|| {
                let known: Vec<&str> = b.layer_zones.keys().map(String::as_str).collect();
                RuntimeError::new("impact::zone::unknown_layer", format!("no layer named `{name}`"))
                    .at(sp)
                    .with_help(format!("layers: {}", known.join(", ")))
            })?;
            Ok(Value::num(b.mean_szz(zones).map_err(zone_error)?, Dim::PRESSURE))
        },
    ));
    let joules = |name, doc, run| FunctionSpec { name, doc, params: vec![], returns: num(Dim::ENERGY), run };
    r.add_function(joules("zone.energy.kinetic", "kinetic energy of the zones [J]", |s, _, sp| {
        Ok(Value::num(body_of(s, sp)?.model.energy().kinetic, Dim::ENERGY))
    }));
    r.add_function(joules("zone.energy.elastic", "elastic strain energy stored in the zones [J]", |s, _, sp| {
        Ok(Value::num(body_of(s, sp)?.model.energy().elastic, Dim::ENERGY))
    }));
    r.add_function(joules(
        "zone.energy.damping",
        "damping dissipation (viscous + local), accumulated (E_d) [J]",
        |s, _, sp| Ok(Value::num(body_of(s, sp)?.model.energy().damping(), Dim::ENERGY)),
    ));
    r.add_function(joules("zone.energy.plastic", "plastic dissipation, accumulated [J]", |s, _, sp| {
        Ok(Value::num(body_of(s, sp)?.model.energy().plastic, Dim::ENERGY))
    }));
    r.add_function(joules(
        "zone.energy.work",
        "work of pressures, gravity and boundaries, accumulated [J]",
        |s, _, sp| Ok(Value::num(body_of(s, sp)?.model.energy().work(), Dim::ENERGY)),
    ));
    r.add_function(scalar(
        "zone.energy.error",
        "zone energy balance error over the largest energy term [-]",
        num(Dim::NONE),
        |s, _, sp| Ok(Value::scalar(body_of(s, sp)?.model.energy().relative_balance_error())),
    ));
    r.add_function(joules(
        "zone.energy.coupling",
        "work of the grains' contact forces on the coupled zones and membrane, accumulated [J]",
        |s, _, sp| Ok(Value::num(zones_of(s, sp)?.coupling_work(), Dim::ENERGY)),
    ));
    r.add_function(named(
        "zone.energy.damping_layer",
        "damping dissipation booked to a layer's material, accumulated (the mat's E_d) [J]",
        "layer",
        num(Dim::ENERGY),
        |s, a, sp| {
            let b = body_of(s, sp)?;
            let name = name_arg(a);
            let zone = b.layer_zones.get(name).and_then(|z| z.first()).copied().ok_or_else(|| {
                let known: Vec<&str> = b.layer_zones.keys().map(String::as_str).collect();
                RuntimeError::new("impact::zone::unknown_layer", format!("no layer named `{name}`"))
                    .at(sp)
                    .with_help(format!("layers: {}", known.join(", ")))
            })?;
            let material = b.model.zone_material(zone).map_err(zone_error)?;
            let d = b.model.damping_by_material().get(material).copied().unwrap_or(0.0);
            Ok(Value::num(d, Dim::ENERGY))
        },
    ));
    r.add_function(joules(
        "energy.damping_zone",
        "energy absorbed by zone and membrane damping, accumulated (E_d, the paper's eq. 15) [J]",
        |s, _, _| Ok(Value::num(s.zones.as_ref().map_or(0.0, Zones::damping_energy), Dim::ENERGY)),
    ));
    r.add_function(joules(
        "energy.coupled_walls",
        "work of the coupled (deformable) walls on the spheres, accumulated [J]",
        |s, _, _| Ok(Value::num(s.world.energy().work_deformable_walls, Dim::ENERGY)),
    ));
    r.add_function(scalar(
        "energy.session_error",
        "energy balance error of grains and continuum together, (supplied - accounted) / the larger [-]",
        num(Dim::NONE),
        |s, _, _| {
            let (supplied, held) = crate::zones::session_energy(&s.world, s.zones.as_ref());
            let scale = supplied.abs().max(held.abs()).max(f64::MIN_POSITIVE);
            Ok(Value::scalar((supplied - held) / scale))
        },
    ));
    r.add_function(scalar(
        "membrane.radial_displacement",
        "mean radial displacement of the membrane's nodes [m]",
        num(Dim::LENGTH),
        |s, _, sp| {
            let m = &membrane_of(s, sp)?.membrane;
            let radial = |p: &Vec3| (p.x * p.x + p.y * p.y).sqrt();
            let sum: f64 =
                m.positions().iter().zip(m.reference_positions()).map(|(x, x0)| radial(x) - radial(x0)).sum();
            Ok(Value::num(sum / m.node_count().max(1) as f64, Dim::LENGTH))
        },
    ));
    r.add_function(scalar(
        "membrane.hoop_stress",
        "area-mean hoop (circumferential) Cauchy stress of the membrane [Pa]",
        num(Dim::PRESSURE),
        |s, _, sp| {
            let m = &membrane_of(s, sp)?.membrane;
            let x = m.positions();
            let (mut sa, mut a) = (0.0, 0.0);
            for (t, tri) in m.triangles().iter().enumerate() {
                let p = tri.map(|n| x[n as usize]);
                let c = (p[0] + p[1] + p[2]) / 3.0;
                let hoop = Vec3::new(-c.y, c.x, 0.0).normalize();
                let area = 0.5 * (p[1] - p[0]).cross(&(p[2] - p[0])).norm();
                let st = m.triangle_stress(t).map_err(zone_error)?;
                sa += (hoop.transpose() * st * hoop)[(0, 0)] * area;
                a += area;
            }
            Ok(Value::num(if a > 0.0 { sa / a } else { 0.0 }, Dim::PRESSURE))
        },
    ));
}
