//! `impact plot`: PNG and SVG figures of results files, one per history, record series and
//! per-drop dataset, overlaying every given file so runs compare in one figure.

mod draw;
mod font;
pub mod read;

pub use read::{Axis, Curve, Figure};

use std::path::{Path, PathBuf};

/// What `impact plot` was asked for.
#[derive(Debug, Clone)]
pub struct PlotOptions {
    /// Directory the figures go to (created if missing).
    pub out_dir: PathBuf,
    /// Only the figures whose dataset path is, ends with, or starts with this name
    /// (`settlement`, `drops/energy`, `/histories/ke`).
    pub only: Option<String>,
}

/// A failure of `impact plot`, naming the file and dataset involved.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("no results file given")]
    NoInput,
    #[error("{path}: no such file")]
    NotFound { path: PathBuf },
    #[error("cannot open {path} as an HDF5 results file: {source}")]
    Open { path: PathBuf, source: hdf5::Error },
    #[error("cannot read `{dataset}` in {path}: {source}")]
    Dataset { path: PathBuf, dataset: String, source: hdf5::Error },
    #[error("`{dataset}` in {path} has shape {shape:?}; only 1-D series can be plotted")]
    NotSeries { path: PathBuf, dataset: String, shape: Vec<usize> },
    #[error("history `{history}` in {path} has {time} times but {value} values")]
    LengthMismatch { path: PathBuf, history: String, time: usize, value: usize },
    #[error("`{dataset}` is in [{first_units}] in {first} but in [{other_units}] in {other}; cannot overlay them")]
    UnitsDiffer { dataset: String, first: PathBuf, first_units: String, other: PathBuf, other_units: String },
    #[error("nothing to plot in {files}: no datasets under /histories, /records or /drops")]
    NoDatasets { files: String },
    #[error("no dataset matches `--only {only}`; available: {available}")]
    NoMatch { only: String, available: String },
    #[error(
        "figures need the DejaVu Sans font (Debian package fonts-dejavu-core, installed by \
         scripts/setup.sh; or set IMPACT_FONT to a .ttf file); not found at: {tried}"
    )]
    FontMissing { tried: String },
    #[error("font file {path} cannot be used: {why}")]
    FontInvalid { path: PathBuf, why: String },
    #[error("cannot create the output directory {dir}: {source}")]
    OutputDir { dir: PathBuf, source: std::io::Error },
    #[error("cannot draw {file}: {message}")]
    Draw { file: PathBuf, message: String },
}

/// Writes `<key>.png` and `<key>.svg` into `opts.out_dir` for every figure of `inputs` (key: the
/// dataset path with `/` as `-`, e.g. `drops-settlement.png`) and returns the written paths in
/// order.
pub fn plot_files(inputs: &[PathBuf], opts: &PlotOptions) -> Result<Vec<PathBuf>, PlotError> {
    if inputs.is_empty() {
        return Err(PlotError::NoInput);
    }
    let mut figs = read::figures(inputs)?;
    if figs.is_empty() {
        let files = inputs.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ");
        return Err(PlotError::NoDatasets { files });
    }
    if let Some(only) = &opts.only {
        let available = figs.iter().map(|f| f.title.clone()).collect::<Vec<_>>().join(", ");
        figs.retain(|f| matches(&f.key, only));
        if figs.is_empty() {
            return Err(PlotError::NoMatch { only: only.clone(), available });
        }
    }
    font::ensure_registered()?;
    std::fs::create_dir_all(&opts.out_dir)
        .map_err(|source| PlotError::OutputDir { dir: opts.out_dir.clone(), source })?;
    let mut written = Vec::new();
    let mut used = std::collections::BTreeSet::new();
    for fig in &figs {
        let stem = file_stem(&fig.key, &mut used);
        for ext in ["png", "svg"] {
            let file = opts.out_dir.join(format!("{stem}.{ext}"));
            draw::figure(fig, &file)?;
            written.push(file);
        }
    }
    Ok(written)
}

/// `--only NAME` selects a figure whose key is NAME, ends with `/NAME` or lies under `NAME/`.
fn matches(key: &str, only: &str) -> bool {
    let only = only.trim_matches('/');
    key == only || key.ends_with(&format!("/{only}")) || key.starts_with(&format!("{only}/"))
}

/// A file name for `key`, unique among those already `used` (`a/b` and `a-b` both map to `a-b`).
fn file_stem(key: &str, used: &mut std::collections::BTreeSet<String>) -> String {
    let base = key.replace('/', "-");
    let mut stem = base.clone();
    let mut n = 2;
    while used.contains(&stem) {
        stem = format!("{base}_{n}");
        n += 1;
    }
    used.insert(stem.clone());
    stem
}

/// The figure files `plot_files` would write for `key` in `dir` (without collision suffixes).
pub fn figure_paths(dir: &Path, key: &str) -> [PathBuf; 2] {
    let stem = key.trim_start_matches('/').replace('/', "-");
    [dir.join(format!("{stem}.png")), dir.join(format!("{stem}.svg"))]
}
