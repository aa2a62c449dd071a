//! Reading the plottable series of results files: histories, records and per-drop datasets,
//! with their `units` attributes, merged across files into one [`Figure`] per dataset.

use super::PlotError;
use crate::output::schema;
use hdf5::types::VarLenUnicode;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Group of per-drop datasets (issue 6: `/drops/<name>`, `/drops/energy/<component>`).
pub const GROUP_DROPS: &str = "drops";

/// What the horizontal axis of a figure is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// `/histories/<name>/time` [s].
    Time,
    /// Position in a `/records/<name>` series (1-based).
    RecordIndex,
    /// Drop number (1-based).
    Drop,
}

/// One line of a figure: one file's (or one component's) series.
#[derive(Debug, Clone)]
pub struct Curve {
    /// Legend text.
    pub label: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
}

/// One figure: a dataset path and every file's series of it.
#[derive(Debug, Clone)]
pub struct Figure {
    /// Path without the leading `/`, e.g. `drops/settlement`; also names the output files.
    pub key: String,
    /// Title: the dataset path, e.g. `/drops/settlement`.
    pub title: String,
    pub axis: Axis,
    /// SI unit of the values (the `units` attribute; `1` when dimensionless).
    pub units: String,
    pub curves: Vec<Curve>,
}

impl Figure {
    /// Label of the horizontal axis.
    pub fn x_label(&self) -> &'static str {
        match self.axis {
            Axis::Time => "time [s]",
            Axis::RecordIndex => "record number [-]",
            Axis::Drop => "drop number [-]",
        }
    }

    /// Label of the vertical axis: the quantity's name and its SI unit, e.g. `settlement [m]`.
    pub fn y_label(&self) -> String {
        let name = self.key.rsplit('/').next().unwrap_or(&self.key);
        let name = if name == schema::DS_VALUE { "value" } else { name };
        let unit = if self.units == "1" || self.units.is_empty() { "-" } else { &self.units };
        format!("{name} [{unit}]")
    }
}

/// One series as read from one file, before merging.
struct Series {
    key: String,
    axis: Axis,
    units: String,
    x: Vec<f64>,
    y: Vec<f64>,
}

/// Reads every input and merges series of the same dataset into one figure, in path order.
/// Per-drop subgroups with several datasets of one unit (e.g. `/drops/energy/*`) also get a
/// combined figure with one curve per component and file (`W_ext (with_mat)`), like the paper's
/// energy figures.
pub fn figures(inputs: &[PathBuf]) -> Result<Vec<Figure>, PlotError> {
    let labels = legend_labels(inputs);
    let mut by_key: BTreeMap<String, (Figure, PathBuf)> = BTreeMap::new();
    let mut groups: BTreeMap<String, Figure> = BTreeMap::new();
    let mut one_drop = Figure {
        key: KEY_DROP_FORCE.to_string(),
        title: format!("impact force of drop {FIG11_DROP} (or the last), time from its release"),
        axis: Axis::Time,
        units: "N".to_string(),
        curves: Vec::new(),
    };
    for (path, label) in inputs.iter().zip(&labels) {
        let series = read_file(path)?;
        if let Some(c) = drop_force_curve(&series, label) {
            one_drop.curves.push(c);
        }
        for s in series {
            if s.axis == Axis::Drop
                && let Some((group, component)) = s.key.rsplit_once('/')
                && group != GROUP_DROPS
            {
                let fig = groups.entry(group.to_string()).or_insert_with(|| Figure {
                    key: group.to_string(),
                    title: format!("/{group}/*"),
                    axis: Axis::Drop,
                    units: s.units.clone(),
                    curves: Vec::new(),
                });
                let units_ok = fig.units == s.units;
                if !units_ok {
                    fig.units = String::new(); // mixed units: no combined figure
                }
                fig.curves.push(Curve { label: format!("{component} ({label})"), x: s.x.clone(), y: s.y.clone() });
            }
            match by_key.get_mut(&s.key) {
                Some((fig, first)) => {
                    if fig.units != s.units {
                        return Err(PlotError::UnitsDiffer {
                            dataset: fig.title.clone(),
                            first: first.clone(),
                            first_units: fig.units.clone(),
                            other: path.clone(),
                            other_units: s.units,
                        });
                    }
                    fig.curves.push(Curve { label: label.clone(), x: s.x, y: s.y });
                }
                None => {
                    let fig = Figure {
                        title: format!("/{}", s.key),
                        key: s.key.clone(),
                        axis: s.axis,
                        units: s.units,
                        curves: vec![Curve { label: label.clone(), x: s.x, y: s.y }],
                    };
                    by_key.insert(s.key, (fig, path.clone()));
                }
            }
        }
    }
    let mut out: Vec<Figure> = by_key.into_values().map(|(f, _)| f).collect();
    if !one_drop.curves.is_empty() {
        out.push(one_drop);
    }
    for (key, fig) in groups {
        let components: std::collections::BTreeSet<&str> =
            fig.curves.iter().filter_map(|c| c.label.split_once(" (").map(|(n, _)| n)).collect();
        if components.len() >= 2 && !fig.units.is_empty() && !out.iter().any(|f| f.key == key) {
            out.push(fig);
        }
    }
    out.sort_by(|a, b| a.key.cmp(&b.key));
    Ok(out)
}

/// Key of the figure of one drop's impact force against the time from its release (paper Fig. 11).
pub const KEY_DROP_FORCE: &str = "drops/impact_force_of_drop";
/// The drop the paper's Fig. 11 shows (h_d = 150 mm, drop 8).
pub const FIG11_DROP: usize = 8;

/// One file's impact force during drop [`FIG11_DROP`] (or its last drop), filtered if it was,
/// against the time since the drop's release; None without drops or a force history.
fn drop_force_curve(series: &[Series], label: &str) -> Option<Curve> {
    use schema::drops as d;
    let find = |key: String| series.iter().find(|s| s.key == key);
    let force = find(format!("{}/{}", schema::GROUP_HISTORIES, d::H_IMPACT_FORCE_FILTERED))
        .or_else(|| find(format!("{}/{}", schema::GROUP_HISTORIES, d::H_IMPACT_FORCE)))?;
    let starts = find(d::START_TIME.to_string())?;
    let durations = find(d::DURATION.to_string())?;
    let n = starts.y.len().min(durations.y.len());
    if n == 0 {
        return None;
    }
    let k = FIG11_DROP.min(n) - 1;
    let (t0, t1) = (starts.y[k], starts.y[k] + durations.y[k]);
    let (x, y): (Vec<f64>, Vec<f64>) =
        force.x.iter().zip(&force.y).filter(|(t, _)| **t > t0 && **t <= t1 + 1e-12).map(|(t, f)| (t - t0, *f)).unzip();
    Some(Curve { label: format!("{label} (drop {})", k + 1), x, y })
}

/// Legend text per input: the file stem, or the whole path where stems collide.
fn legend_labels(inputs: &[PathBuf]) -> Vec<String> {
    let stem = |p: &PathBuf| p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    inputs
        .iter()
        .map(|p| {
            let s = stem(p);
            if inputs.iter().filter(|q| stem(q) == s).count() > 1 { p.display().to_string() } else { s }
        })
        .collect()
}

fn read_file(path: &Path) -> Result<Vec<Series>, PlotError> {
    if !path.exists() {
        return Err(PlotError::NotFound { path: path.to_path_buf() });
    }
    let file =
        crate::output::open_for_reading(path).map_err(|source| PlotError::Open { path: path.to_path_buf(), source })?;
    let mut out = Vec::new();
    let reader = Reader { path };
    if let Ok(g) = file.group(schema::GROUP_HISTORIES) {
        reader.histories(&g, schema::GROUP_HISTORIES, &mut out)?;
    }
    if let Ok(g) = file.group(schema::GROUP_RECORDS) {
        reader.series(&g, schema::GROUP_RECORDS, Axis::RecordIndex, &mut out)?;
    }
    if let Ok(g) = file.group(GROUP_DROPS) {
        reader.series(&g, GROUP_DROPS, Axis::Drop, &mut out)?;
    }
    Ok(out)
}

/// One results file's per-drop datasets (`/drops/...`), keyed by their path under `/drops/`
/// (`settlement`, `energy/E_k`), each with its `units` attribute; empty without a `/drops/` group.
/// `impact compare` reads runs through it.
pub fn read_drops(path: &Path) -> Result<BTreeMap<String, (Vec<f64>, String)>, PlotError> {
    if !path.exists() {
        return Err(PlotError::NotFound { path: path.to_path_buf() });
    }
    let file =
        crate::output::open_for_reading(path).map_err(|source| PlotError::Open { path: path.to_path_buf(), source })?;
    let mut series = Vec::new();
    if let Ok(g) = file.group(GROUP_DROPS) {
        Reader { path }.series(&g, GROUP_DROPS, Axis::Drop, &mut series)?;
    }
    let prefix = format!("{GROUP_DROPS}/");
    Ok(series
        .into_iter()
        .map(|s| (s.key.strip_prefix(&prefix).unwrap_or(&s.key).to_string(), (s.y, s.units)))
        .collect())
}

struct Reader<'a> {
    path: &'a Path,
}

impl Reader<'_> {
    fn err(&self, dataset: &str) -> impl Fn(hdf5::Error) -> PlotError + '_ {
        let dataset = format!("/{dataset}");
        move |source| PlotError::Dataset { path: self.path.to_path_buf(), dataset: dataset.clone(), source }
    }

    /// Members of `group`, sorted, split into datasets and subgroups.
    fn members(&self, group: &hdf5::Group, at: &str) -> Result<(Vec<String>, Vec<String>), PlotError> {
        let mut names = group.member_names().map_err(self.err(at))?;
        names.sort();
        let (mut datasets, mut groups) = (Vec::new(), Vec::new());
        for n in names {
            if group.dataset(&n).is_ok() {
                datasets.push(n);
            } else if group.group(&n).is_ok() {
                groups.push(n);
            }
        }
        Ok((datasets, groups))
    }

    /// A history is a group holding `time` and `value`; names may nest (`a/b`).
    fn histories(&self, group: &hdf5::Group, at: &str, out: &mut Vec<Series>) -> Result<(), PlotError> {
        let (datasets, groups) = self.members(group, at)?;
        if datasets.iter().any(|d| d == schema::DS_TIME) && datasets.iter().any(|d| d == schema::DS_VALUE) {
            let (time, _) = self.vector(group, at, schema::DS_TIME)?;
            let (value, units) = self.vector(group, at, schema::DS_VALUE)?;
            if time.len() != value.len() {
                return Err(PlotError::LengthMismatch {
                    path: self.path.to_path_buf(),
                    history: format!("/{at}"),
                    time: time.len(),
                    value: value.len(),
                });
            }
            out.push(Series { key: at.to_string(), axis: Axis::Time, units, x: time, y: value });
        }
        for g in groups {
            let sub = group.group(&g).map_err(self.err(&format!("{at}/{g}")))?;
            self.histories(&sub, &format!("{at}/{g}"), out)?;
        }
        Ok(())
    }

    /// Every 1-D dataset under `group`, against its 1-based index.
    fn series(&self, group: &hdf5::Group, at: &str, axis: Axis, out: &mut Vec<Series>) -> Result<(), PlotError> {
        let (datasets, groups) = self.members(group, at)?;
        for d in datasets {
            let (y, units) = self.vector(group, at, &d)?;
            let x = (1..=y.len()).map(|i| i as f64).collect();
            out.push(Series { key: format!("{at}/{d}"), axis, units, x, y });
        }
        for g in groups {
            let sub = group.group(&g).map_err(self.err(&format!("{at}/{g}")))?;
            self.series(&sub, &format!("{at}/{g}"), axis, out)?;
        }
        Ok(())
    }

    /// A 1-D numeric dataset and its `units` attribute (`1` when absent).
    fn vector(&self, group: &hdf5::Group, at: &str, name: &str) -> Result<(Vec<f64>, String), PlotError> {
        let full = format!("{at}/{name}");
        let ds = group.dataset(name).map_err(self.err(&full))?;
        let shape = ds.shape();
        if shape.len() != 1 {
            return Err(PlotError::NotSeries { path: self.path.to_path_buf(), dataset: format!("/{full}"), shape });
        }
        let values = ds.read_raw::<f64>().map_err(self.err(&full))?;
        let units = ds
            .attr(schema::ATTR_UNITS)
            .and_then(|a| a.read_scalar::<VarLenUnicode>())
            .map(|s| s.as_str().to_string())
            .unwrap_or_else(|_| "1".to_string());
        Ok((values, units))
    }
}
