//! `impact compare`: runs beside a reference table (the paper's values, paper-values.csv): each
//! reference row answered from the runs' `/drops/`, its gap, and the mat's effect when a run with
//! and one without the mat are given. The discrepancy workflow reads its gaps.

mod reference;
mod render;
pub mod rules;

pub use reference::{Cell, Row};
pub use render::{csv_table, markdown};
pub use rules::{Answer, Measure, Rule};

use crate::plot::PlotError;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What `impact compare` was asked for.
#[derive(Debug, Clone)]
pub struct CompareOptions {
    /// Results file of the run with the rubber mat.
    pub with_mat: Option<PathBuf>,
    /// Results file of the run without it.
    pub without_mat: Option<PathBuf>,
    /// The reference table (CSV with the columns of [`reference::COLUMNS`]).
    pub reference: PathBuf,
    /// Largest relative gap counted as agreement (0.25: the paper's cases must be within 25%).
    pub tolerance: f64,
}

/// A failure of `impact compare`, naming the file involved.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    #[error("nothing to compare: give a results file with --with-mat, --without-mat or both")]
    NoRuns,
    #[error("the tolerance must be a percentage of at least 0, not {value}")]
    Tolerance { value: f64 },
    #[error("cannot read the reference table {path}: {source}")]
    Reference { path: PathBuf, source: csv::Error },
    #[error("{path}: a reference table needs the columns {needed}; missing: {missing}", needed = reference::COLUMNS.join(", "))]
    ReferenceColumns { path: PathBuf, missing: String },
    #[error(transparent)]
    Read(#[from] PlotError),
    #[error("{path} has no per-drop results (/drops/): compare the results of a script that runs `drop`")]
    NoDrops { path: PathBuf },
}

/// Which bed a run or a reference value is of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    WithMat,
    WithoutMat,
}

impl Side {
    pub const BOTH: [Side; 2] = [Side::WithMat, Side::WithoutMat];

    fn index(self) -> usize {
        self as usize
    }

    fn flag(self) -> &'static str {
        match self {
            Side::WithMat => "--with-mat",
            Side::WithoutMat => "--without-mat",
        }
    }
}

/// One run's per-drop results.
#[derive(Debug, Clone)]
pub struct Run {
    pub path: PathBuf,
    /// `/drops/` datasets by their path under it, with their units.
    drops: BTreeMap<String, (Vec<f64>, String)>,
}

impl Run {
    /// Reads a results file's `/drops/`.
    pub fn load(path: &Path) -> Result<Run, CompareError> {
        let drops = crate::plot::read::read_drops(path)?;
        if drops.is_empty() {
            return Err(CompareError::NoDrops { path: path.to_path_buf() });
        }
        Ok(Run { path: path.to_path_buf(), drops })
    }

    /// Completed drops (the length of `/drops/height`, else of the longest dataset).
    pub fn drops(&self) -> usize {
        match self.drops.get("height") {
            Some((h, _)) => h.len(),
            None => self.drops.values().map(|(v, _)| v.len()).max().unwrap_or(0),
        }
    }

    /// The drop heights [m] of the completed drops, if recorded.
    pub fn heights(&self) -> Option<&[f64]> {
        self.drops.get("height").map(|(h, _)| h.as_slice())
    }

    /// Drops 1 to `last` of `dataset` in SI, or why they cannot be read.
    fn through(&self, dataset: &str, last: usize) -> Result<&[f64], String> {
        let (values, _) =
            self.drops.get(dataset).ok_or_else(|| format!("{} has no /drops/{dataset}", self.path.display()))?;
        if values.len() < last {
            return Err(format!("{} has {} of the {last} drops", self.path.display(), values.len()));
        }
        Ok(&values[..last])
    }

    /// Checks that drops 1 to `last` fell from one of `heights` [m] (within 0.5 mm).
    fn check_heights(&self, heights: &[f64], last: usize) -> Result<(), String> {
        let ran = self.through("height", last)?;
        let wanted = |h: f64| heights.iter().any(|w| (h - w).abs() <= 5e-4);
        match ran.iter().find(|h| !wanted(**h)) {
            None => Ok(()),
            Some(h) => Err(format!(
                "{} dropped from {} mm; the reference is at h_d = {} mm",
                self.path.display(),
                render::number(h * 1e3),
                heights.iter().map(|w| render::number(w * 1e3)).collect::<Vec<_>>().join(" or ")
            )),
        }
    }

    /// The `units` attribute of a dataset under `/drops/`.
    fn units(&self, dataset: &str) -> Option<&str> {
        self.drops.get(dataset).map(|(_, u)| u.as_str())
    }

    /// One measure's value [SI] from this run alone (not [`Measure::Reduction`]).
    fn value(&self, measure: &Measure) -> Result<f64, String> {
        let values = self.through(measure.dataset(), measure.drop())?;
        Ok(match measure {
            Measure::At { .. } | Measure::Reduction { .. } => values[values.len() - 1],
            Measure::MaxThrough { .. } => values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            Measure::SumThrough { .. } => values.iter().sum(),
        })
    }
}

/// A reference row answered by at least one run.
#[derive(Debug, Clone)]
pub struct Compared {
    pub row: Row,
    /// How the row is read from the runs.
    pub answer: Answer,
    /// The reference's values, with and without the mat (in the row's unit).
    pub paper: [Option<f64>; 2],
    /// Ours, in the row's unit; `None` where the side is not compared (reason in `why_not`).
    pub ours: [Option<f64>; 2],
    /// Why a side with a reference value has none of ours.
    pub why_not: [Option<String>; 2],
}

impl Compared {
    /// Relative gap of ours to the reference, `(ours - paper) / |paper|`, per side.
    pub fn gap(&self, side: Side) -> Option<f64> {
        let i = side.index();
        let (p, o) = (self.paper[i]?, self.ours[i]?);
        (p != 0.0).then(|| (o - p) / p.abs())
    }

    /// The mat's effect `(with - without) / |without|`: the reference's and ours, when both
    /// sides of both are there (a reduction row is itself an effect and has none).
    pub fn mat_effect(&self) -> Option<(f64, f64)> {
        if matches!(self.answer.measure, Measure::Reduction { .. }) {
            return None;
        }
        let effect = |w: Option<f64>, wo: Option<f64>| {
            let (w, wo) = (w?, wo?);
            (wo != 0.0).then(|| (w - wo) / wo.abs())
        };
        Some((effect(self.paper[0], self.paper[1])?, effect(self.ours[0], self.ours[1])?))
    }
}

/// One reference row: compared, or why not.
#[derive(Debug, Clone)]
pub enum Entry {
    Compared(Compared),
    Skipped { row: Row, reason: String },
}

/// What a comparison found.
#[derive(Debug, Clone)]
pub struct Report {
    pub reference: PathBuf,
    /// The runs with and without the mat.
    pub runs: [Option<Run>; 2],
    pub tolerance: f64,
    /// One entry per reference row, in the table's order.
    pub entries: Vec<Entry>,
}

/// The counts a report ends with; the discrepancy workflow watches their [`Summary::score`] shrink.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// Values (one side of one row) with a reference and ours.
    pub values: usize,
    /// Of them, within the tolerance.
    pub values_within: usize,
    /// Mat effects with a reference and ours.
    pub effects: usize,
    /// Of them, of the reference's sign.
    pub effects_signed: usize,
    /// Of them, within the tolerance of the reference's.
    pub effects_within: usize,
    /// Mean of |gap| over the values.
    pub mean_gap: f64,
    /// Mat effects whose reference is not 0, which have a relative gap.
    pub effect_gaps: usize,
    /// Mean over them of |ours - reference| / |reference| (a wrong sign is a gap of over 100%).
    pub mean_effect_gap: f64,
}

/// What a discrepancy search judges a model by (`impact discrepancy --judge`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Judge {
    /// The values' gaps alone.
    Values,
    /// The mat's effects' gaps alone.
    Effects,
    /// Both, each value and each effect one term of one mean.
    #[default]
    All,
}

impl Summary {
    /// The mean gap `judge` names (lower is closer to the reference): with [`Judge::All`], a
    /// model that moves the values toward the reference but keeps the mat's effect wrong does
    /// not beat one that gets the effect right.
    pub fn score(&self, judge: Judge) -> f64 {
        let (v, e) = (self.values as f64, self.effect_gaps as f64);
        match judge {
            Judge::Values => self.mean_gap,
            Judge::Effects => self.mean_effect_gap,
            Judge::All if v + e > 0.0 => (self.mean_gap * v + self.mean_effect_gap * e) / (v + e),
            Judge::All => 0.0,
        }
    }
}

impl Report {
    pub fn compared(&self) -> impl Iterator<Item = &Compared> {
        self.entries.iter().filter_map(|e| match e {
            Entry::Compared(c) => Some(c),
            Entry::Skipped { .. } => None,
        })
    }

    pub fn summary(&self) -> Summary {
        let tol = self.tolerance;
        let gaps: Vec<f64> = self.compared().flat_map(|c| Side::BOTH.map(|s| c.gap(s))).flatten().collect();
        let effects: Vec<(f64, f64)> = self.compared().filter_map(Compared::mat_effect).collect();
        let effect_gaps: Vec<f64> =
            effects.iter().filter(|(p, _)| *p != 0.0).map(|(p, o)| (o - p).abs() / p.abs()).collect();
        let mean = |g: &[f64]| if g.is_empty() { 0.0 } else { g.iter().map(|x| x.abs()).sum::<f64>() / g.len() as f64 };
        Summary {
            values: gaps.len(),
            values_within: gaps.iter().filter(|g| g.abs() <= tol).count(),
            effects: effects.len(),
            effects_signed: effects.iter().filter(|(p, o)| p.signum() == o.signum() && *o != 0.0).count(),
            effects_within: effects.iter().filter(|(p, o)| (o - p).abs() <= tol * p.abs()).count(),
            mean_gap: mean(&gaps),
            effect_gaps: effect_gaps.len(),
            mean_effect_gap: mean(&effect_gaps),
        }
    }
}

/// Compares the runs of `opts` with its reference table.
pub fn compare(opts: &CompareOptions) -> Result<Report, CompareError> {
    if !(opts.tolerance >= 0.0) {
        return Err(CompareError::Tolerance { value: opts.tolerance * 100.0 });
    }
    if opts.with_mat.is_none() && opts.without_mat.is_none() {
        return Err(CompareError::NoRuns);
    }
    let rows = reference::read(&opts.reference)?;
    let load = |p: &Option<PathBuf>| p.as_deref().map(Run::load).transpose();
    let runs = [load(&opts.with_mat)?, load(&opts.without_mat)?];
    let entries = rows.into_iter().map(|row| entry(row, &runs)).collect();
    Ok(Report { reference: opts.reference.clone(), runs, tolerance: opts.tolerance, entries })
}

/// One reference row against the runs.
fn entry(row: Row, runs: &[Option<Run>; 2]) -> Entry {
    let answer = match rules::answer(&row.quantity, &row.unit) {
        Some(Ok(a)) => a,
        Some(Err(reason)) => return Entry::Skipped { row, reason },
        None => {
            let reason = rules::unanswered(&row.quantity).map(str::to_string).unwrap_or_else(|| {
                "no rule maps this quantity to a result (src/compare/rules.rs; or name a dataset: \
                 `/drops/settlement at drop 2`)"
                    .into()
            });
            return Entry::Skipped { row, reason };
        }
    };
    let cells = [&row.with_mat, &row.without_mat];
    let paper = cells.map(Cell::number);
    let mut ours = [None, None];
    let mut why_not = [None, None];
    for side in Side::BOTH {
        let i = side.index();
        why_not[i] = match cells[i] {
            Cell::Empty => None,
            Cell::Text(t) => Some(format!("the reference gives `{t}`, not one value")),
            Cell::Number(_) => match side_value(&row, &answer, side, runs) {
                Ok(v) => {
                    ours[i] = Some(v);
                    None
                }
                Err(why) => Some(why),
            },
        };
    }
    if ours.iter().all(Option::is_none) {
        let reason = why_not.iter().flatten().cloned().collect::<Vec<_>>().join("; ");
        let reason = if reason.is_empty() { "the reference gives no value".into() } else { reason };
        return Entry::Skipped { row, reason };
    }
    Entry::Compared(Compared { row, answer, paper, ours, why_not })
}

/// Our value for one side of a row, in the row's unit, or why there is none.
fn side_value(row: &Row, answer: &Answer, side: Side, runs: &[Option<Run>; 2]) -> Result<f64, String> {
    let needed: &[Side] = match answer.measure {
        Measure::Reduction { .. } => &Side::BOTH,
        _ => std::slice::from_ref(&Side::BOTH[side.index()]),
    };
    for s in needed {
        let run = runs[s.index()].as_ref().ok_or_else(|| format!("no {} run given", s.flag()))?;
        if let Some(heights) = row.heights() {
            run.check_heights(&heights, answer.measure.drop())?;
        }
        if let (Some(want), Some(units)) = (answer.unit, run.units(answer.measure.dataset())) {
            let have = rules::unit_of(units).map(|u| u.0);
            if have != Some(want) {
                return Err(format!(
                    "/drops/{} of {} is in [{units}], not {}",
                    answer.measure.dataset(),
                    run.path.display(),
                    want.describe()
                ));
            }
        }
    }
    let value = |s: Side| runs[s.index()].as_ref().map_or(Err(String::new()), |r| r.value(&answer.measure));
    let si = match answer.measure {
        Measure::Reduction { .. } => {
            let (w, wo) = (value(Side::WithMat)?, value(Side::WithoutMat)?);
            if wo == 0.0 {
                return Err("the run without the mat has 0 there".into());
            }
            100.0 * (wo - w) / wo.abs()
        }
        _ => value(side)?,
    };
    Ok(si * answer.scale)
}
