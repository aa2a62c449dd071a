//! Which per-drop result answers which reference row: the paper's quantities (by the `quantity`
//! text of paper-values.csv) mapped to `/drops/` datasets, the drop they are read at, and the
//! factor from SI to the reference's unit; and rows that name a dataset themselves
//! (`/drops/settlement at drop 2`, for measured data of any run).

use std::borrow::Cow;

/// How a run's value is taken from one `/drops/` dataset.
#[derive(Debug, Clone, PartialEq)]
pub enum Measure {
    /// The value at drop `drop` (1-based).
    At { dataset: Cow<'static, str>, drop: usize },
    /// The largest value over drops 1 to `drop`.
    MaxThrough { dataset: Cow<'static, str>, drop: usize },
    /// The values of drops 1 to `drop` summed (a per-drop amount accumulated).
    SumThrough { dataset: Cow<'static, str>, drop: usize },
    /// The mat's reduction at drop `drop`, in percent: `100 (without - with) / without`, from
    /// both runs; the reference gives it in its with-mat column.
    Reduction { dataset: Cow<'static, str>, drop: usize },
}

impl Measure {
    /// The dataset under `/drops/`.
    pub fn dataset(&self) -> &str {
        match self {
            Measure::At { dataset, .. }
            | Measure::MaxThrough { dataset, .. }
            | Measure::SumThrough { dataset, .. }
            | Measure::Reduction { dataset, .. } => dataset,
        }
    }

    /// The last drop the measure reads (1-based).
    pub fn drop(&self) -> usize {
        match *self {
            Measure::At { drop, .. }
            | Measure::MaxThrough { drop, .. }
            | Measure::SumThrough { drop, .. }
            | Measure::Reduction { drop, .. } => drop,
        }
    }
}

/// One reference quantity and how a run answers it.
#[derive(Debug, Clone)]
pub struct Rule {
    /// The reference row's `quantity`, exactly.
    pub quantity: &'static str,
    /// How the run's value is read.
    pub measure: Measure,
    /// Factor from the dataset's SI unit to the reference's unit (1e3 for m to mm).
    pub scale: f64,
    /// The reference unit the factor gives (checked against the row's `unit`).
    pub unit: &'static str,
    /// What our value is, where it is not plainly the paper's quantity.
    pub note: &'static str,
}

/// Why a reference row is not compared although its quantity is known: it is a laboratory or
/// material value, or no per-drop result answers it.
#[derive(Debug, Clone, Copy)]
pub struct Unanswered {
    pub quantity: &'static str,
    pub reason: &'static str,
}

const fn at(dataset: &'static str, drop: usize) -> Measure {
    Measure::At { dataset: Cow::Borrowed(dataset), drop }
}

const fn reduction(dataset: &'static str, drop: usize) -> Measure {
    Measure::Reduction { dataset: Cow::Borrowed(dataset), drop }
}

const fn max_through(dataset: &'static str, drop: usize) -> Measure {
    Measure::MaxThrough { dataset: Cow::Borrowed(dataset), drop }
}

const fn sum_through(dataset: &'static str, drop: usize) -> Measure {
    Measure::SumThrough { dataset: Cow::Borrowed(dataset), drop }
}

const MM: f64 = 1e3;
const L_D: &str = "circumference change 2 pi L_d, as the lab's tape reads it";
const FIG18: &str = "summed over drops 1-15; Fig. 18's basis is not stated";

/// The paper's simulated quantities (paper-values.csv) and the `/drops/` values that answer them.
pub const RULES: &[Rule] = &[
    Rule { quantity: "settlement S_v at drop 15", measure: at("settlement", 15), scale: MM, unit: "mm", note: "" },
    Rule {
        quantity: "lateral displacement L_d max",
        measure: at("circumference_change", 15),
        scale: MM,
        unit: "mm",
        note: L_D,
    },
    Rule {
        quantity: "lateral displacement L_d at drop 5",
        measure: at("circumference_change", 5),
        scale: MM,
        unit: "mm",
        note: L_D,
    },
    Rule {
        quantity: "lateral displacement reduction at drop 10",
        measure: reduction("circumference_change", 10),
        scale: 1.0,
        unit: "%",
        note: "of the circumference change",
    },
    Rule {
        quantity: "lateral displacement reduction at drop 15",
        measure: reduction("circumference_change", 15),
        scale: 1.0,
        unit: "%",
        note: "of the circumference change",
    },
    Rule {
        quantity: "peak impact force P1",
        measure: at("peak_impact_force", 8),
        scale: 1e-3,
        unit: "kN",
        note: "largest hammer-plate force of the drop, filtered when the drop filters",
    },
    Rule {
        quantity: "P1 duration",
        measure: at("pulse_width", 8),
        scale: 2e3,
        unit: "ms",
        note: "twice the width at half height, a triangle's base",
    },
    Rule {
        quantity: "max contact force F_max at drop 1",
        measure: at("max_contact_force", 1),
        scale: 1.0,
        unit: "N",
        note: "",
    },
    Rule {
        quantity: "max contact force F_max at drop 15",
        measure: at("max_contact_force", 15),
        scale: 1.0,
        unit: "N",
        note: "",
    },
    Rule { quantity: "number of contacts at drop 1", measure: at("n_contacts", 1), scale: 1.0, unit: "-", note: "" },
    Rule { quantity: "broken bonds at drop 1", measure: at("broken_bonds", 1), scale: 1.0, unit: "-", note: "" },
    Rule { quantity: "broken bonds at drop 15", measure: at("broken_bonds", 15), scale: 1.0, unit: "-", note: "" },
    Rule {
        quantity: "coordination number C_n",
        measure: at("coordination_number", 1),
        scale: 1.0,
        unit: "-",
        note: "at drop 1",
    },
    Rule { quantity: "max kinetic energy E_k drop 1", measure: at("energy/E_k", 1), scale: 1.0, unit: "J", note: "" },
    Rule {
        quantity: "max strain energy E_strain drop 1",
        measure: at("energy/E_strain", 1),
        scale: 1.0,
        unit: "J",
        note: "",
    },
    Rule {
        quantity: "friction energy E_f end of drop 1",
        measure: at("energy/E_f", 1),
        scale: 1.0,
        unit: "J",
        note: "",
    },
    Rule { quantity: "bond energy E_pb drop 1", measure: at("energy/E_pb", 1), scale: 1.0, unit: "J", note: "" },
    Rule {
        quantity: "mat damping energy E_d end of drop 1",
        measure: at("energy/E_d", 1),
        scale: 1.0,
        unit: "J",
        note: "all damping: local, dashpots, zones, membrane; the mat's among them",
    },
    Rule {
        quantity: "max strain energy E_strain over drops",
        measure: max_through("energy/E_strain", 15),
        scale: 1.0,
        unit: "J",
        note: "the largest of drops 1-15",
    },
    Rule { quantity: "damping energy E_d", measure: sum_through("energy/E_d", 15), scale: 1.0, unit: "J", note: FIG18 },
    Rule { quantity: "bond energy E_pb", measure: sum_through("energy/E_pb", 15), scale: 1.0, unit: "J", note: FIG18 },
    Rule {
        quantity: "friction energy E_f",
        measure: sum_through("energy/E_f", 15),
        scale: 1.0,
        unit: "J",
        note: FIG18,
    },
];

/// The paper's other rows, and why no run answers them.
pub const UNANSWERED: &[Unanswered] = &[
    Unanswered {
        quantity: "impact force at end of impact",
        reason: "no per-drop result (read it from /histories/impact_force)",
    },
    Unanswered {
        quantity: "max contact force F_max range over drops",
        reason: "a range over the drops, not one value",
    },
    Unanswered { quantity: "number of contacts range over drops", reason: "a range over the drops, not one value" },
    Unanswered { quantity: "impact load range in the lab", reason: "a laboratory range over all tests" },
    Unanswered {
        quantity: "ballast deformation reduction on concrete base",
        reason: "a laboratory test on a concrete base",
    },
    Unanswered {
        quantity: "ballast breakage reduction on concrete base",
        reason: "a laboratory test on a concrete base",
    },
    Unanswered {
        quantity: "mat static bedding modulus C_stat",
        reason: "a material property of the mat (an input, Table 1)",
    },
    Unanswered {
        quantity: "mat dynamic bedding modulus C_dyn at 5-30 Hz",
        reason: "a material property of the mat (an input, Table 1)",
    },
];

/// How a reference quantity is answered: by the paper's rules, or when it names a dataset
/// itself (`/drops/NAME at drop K`, `/drops/NAME max to drop K`, `/drops/NAME sum to drop K`), by
/// that dataset in the row's own unit. `None`: no rule; `Some(Err)`: a dataset row in an unknown
/// unit.
pub fn answer(quantity: &str, unit: &str) -> Option<Result<Answer, String>> {
    if let Some(r) = RULES.iter().find(|r| r.quantity == quantity) {
        if r.unit != unit {
            return Some(Err(format!("the reference is in `{unit}`, the rule gives `{}`", r.unit)));
        }
        return Some(Ok(Answer { measure: r.measure.clone(), scale: r.scale, unit: None, note: r.note }));
    }
    let rest = quantity.strip_prefix("/drops/")?;
    let (dataset, how) = rest.split_once(' ')?;
    let drop = |prefix: &str| how.strip_prefix(prefix).and_then(|k| k.trim().parse::<usize>().ok()).filter(|k| *k >= 1);
    let dataset = Cow::Owned(dataset.to_string());
    let measure = if let Some(drop) = drop("at drop ") {
        Measure::At { dataset, drop }
    } else if let Some(drop) = drop("max to drop ") {
        Measure::MaxThrough { dataset, drop }
    } else if let Some(drop) = drop("sum to drop ") {
        Measure::SumThrough { dataset, drop }
    } else {
        return None;
    };
    let dim = match unit_of(unit) {
        Some(u) => u,
        None => return Some(Err(format!("`{unit}` is not a unit (mm, kN, J, -)"))),
    };
    Some(Ok(Answer { measure, scale: 1.0 / dim.1, unit: Some(dim.0), note: "" }))
}

/// The dimension and SI factor of a reference unit; `-`, `1` and empty are dimensionless.
pub fn unit_of(text: &str) -> Option<(impact_lang::Dim, f64)> {
    match text.trim() {
        "" | "-" | "1" => Some((impact_lang::Dim::NONE, 1.0)),
        t => impact_lang::parse_unit(t).map(|u| (u.dim, u.apply(1.0))),
    }
}

/// How one reference row is read from a run.
#[derive(Debug, Clone)]
pub struct Answer {
    pub measure: Measure,
    /// Factor from SI to the row's unit.
    pub scale: f64,
    /// For a dataset row: the row unit's dimension, checked against the dataset's `units`.
    pub unit: Option<impact_lang::Dim>,
    /// What our value is, where it is not plainly the reference's quantity.
    pub note: &'static str,
}

/// Why a known quantity has no rule, if it is one of them.
pub fn unanswered(quantity: &str) -> Option<&'static str> {
    UNANSWERED.iter().find(|u| u.quantity == quantity).map(|u| u.reason)
}
