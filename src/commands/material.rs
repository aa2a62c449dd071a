//! `material` (named DEM materials) and `contact model` (the contact law per material pair).

use super::engine_error;
use crate::session::Session;
use impact_dem::{Material, ModelKind};
use impact_lang::{ArgKind, ArgSpec, Args, CommandSpec, Dim, Interpreter, Registry, RuntimeError};

type Interp = Interpreter<Session>;

pub(super) fn register(r: &mut Registry<Session>) {
    r.add_command(CommandSpec {
        path: "material",
        doc: "Define a DEM material. Linear contacts use kn/ks; Hertz-Mindlin uses young/poisson/restitution.",
        args: vec![
            ArgSpec::positional("name", ArgKind::Name, "the material's name"),
            ArgSpec::key("density", ArgKind::Number(Dim::DENSITY), "particle density").default("2500 kg/m^3"),
            ArgSpec::key("kn", ArgKind::Number(Dim::STIFFNESS), "linear normal stiffness").default("1e6 N/m"),
            ArgSpec::key("ks", ArgKind::Number(Dim::STIFFNESS), "linear shear stiffness").default("1e6 N/m"),
            ArgSpec::key("friction", ArgKind::Number(Dim::NONE), "Coulomb friction coefficient").default("0.5"),
            ArgSpec::key("damping", ArgKind::Number(Dim::NONE), "local (non-viscous) damping coefficient, PFC's alpha").default("0"),
            ArgSpec::key("young", ArgKind::Number(Dim::PRESSURE), "Young's modulus (Hertz-Mindlin)").default("1e7 Pa"),
            ArgSpec::key("poisson", ArgKind::Number(Dim::NONE), "Poisson's ratio (Hertz-Mindlin)").default("0.3"),
            ArgSpec::key("restitution", ArgKind::Number(Dim::NONE), "coefficient of restitution (Hertz-Mindlin)").default("1"),
            ArgSpec::key("dashpot_normal", ArgKind::Number(Dim::NONE), "linear normal dashpot, fraction of critical").default("0"),
            ArgSpec::key("dashpot_shear", ArgKind::Number(Dim::NONE), "linear shear dashpot, fraction of critical").default("0"),
            ArgSpec::key(
                "rolling_friction",
                ArgKind::Number(Dim::NONE),
                "rolling resistance coefficient mu_r (PFC's rr_fric; linear law): a bending moment of stiffness ks R^2 up to mu_r R Fn",
            )
            .default("0"),
            ArgSpec::key(
                "rolling_damping",
                ArgKind::Number(Dim::NONE),
                "rolling dashpot below the cap, fraction of critical damping of the relative rotation (Ai et al. 2011)",
            )
            .default("0"),
        ],
        run: material,
    });
    r.add_command(CommandSpec {
        path: "contact model",
        doc: "Contact law for a material pair (`material A with B`), for one material with itself \
              (`material A`), or for every pair (no material given).",
        args: vec![
            ArgSpec::positional("model", ArgKind::Choice(&["linear", "hertz"]), "the contact law"),
            ArgSpec::key("material", ArgKind::Name, "first material").optional(),
            ArgSpec::key("with", ArgKind::Name, "second material (default: the first)").optional(),
        ],
        run: contact_model,
    });
}

fn material(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let name = a.name("name").to_string();
    if it.host.materials.contains_key(&name) {
        return Err(RuntimeError::new(
            "impact::engine::duplicate_material",
            format!("material `{name}` is already defined"),
        )
        .at(a.span("name"))
        .with_help("give the new material another name"));
    }
    let m = Material {
        density: a.f64("density"),
        kn: a.f64("kn"),
        ks: a.f64("ks"),
        friction: a.f64("friction"),
        local_damping: a.f64("damping"),
        young: a.f64("young"),
        poisson: a.f64("poisson"),
        restitution: a.f64("restitution"),
        normal_damping_ratio: a.f64("dashpot_normal"),
        shear_damping_ratio: a.f64("dashpot_shear"),
        rolling_friction: a.f64("rolling_friction"),
        rolling_damping: a.f64("rolling_damping"),
    };
    let id = it.host.world.add_material(m).map_err(engine_error)?;
    it.host.materials.insert(name, id);
    Ok(())
}

fn contact_model(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let kind = match a.str("model") {
        "hertz" => ModelKind::HertzMindlin,
        _ => ModelKind::Linear,
    };
    let Some(first) = a.opt_str("material") else {
        it.host.world.set_contact_model_all(kind);
        return Ok(());
    };
    let ma = it.host.material(first).map_err(|e| e.at(a.span("material")))?;
    let mb = match a.opt_str("with") {
        Some(b) => it.host.material(b).map_err(|e| e.at(a.span("with")))?,
        None => ma,
    };
    it.host.world.set_contact_model(ma, mb, kind).map_err(engine_error)
}
