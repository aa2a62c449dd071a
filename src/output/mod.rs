//! HDF5 results: the file a run writes incrementally, and a text digest of any results file.

mod digest;
pub mod model_file;
pub mod sample_file;
pub mod schema;
pub mod snapshot;
pub mod xdmf;

pub use digest::{digest, read_datasets};

use hdf5::types::VarLenUnicode;
use std::path::{Path, PathBuf};

/// A failure while writing or reading a results file, with the file and the object involved.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("cannot write results file {path}: {source}")]
    Create { path: PathBuf, source: hdf5::Error },
    #[error("cannot write `{object}` in {path}: {source}")]
    Write { path: PathBuf, object: String, source: hdf5::Error },
    #[error("cannot read results file {path}: {source}")]
    Read { path: PathBuf, source: hdf5::Error },
    #[error("`{name}` is not a valid dataset name (use letters, digits, `_`, `-`, `.` and `/`)")]
    BadName { name: String },
}

/// Opens a results file to read it, without HDF5's file lock: `impact dump`, `plot` and
/// `compare` read the file of a run that is still writing it (the writer holds the lock), and
/// see what it flushed so far (every completed drop). What `HDF5_USE_FILE_LOCKING=FALSE` does,
/// for readers only.
pub fn open_for_reading(path: &Path) -> hdf5::Result<hdf5::File> {
    hdf5::File::with_options().with_fapl(|p| p.file_locking(false)).open(path)
}

/// What is known about a run when its results file is opened.
#[derive(Debug, Clone)]
pub struct RunMeta {
    /// Path of the main script, as given.
    pub script_path: String,
    /// Full text of the main script.
    pub script_source: String,
    /// Random seed of the run.
    pub seed: u64,
    /// The command line that started the run.
    pub command_line: String,
}

/// An open results file. Series (1-D f64 datasets) grow by appending; every [`flush`]
/// leaves a complete, readable file on disk, so a run stopped at any moment keeps what
/// was flushed before.
///
/// [`flush`]: ResultsFile::flush
pub struct ResultsFile {
    path: PathBuf,
    file: hdf5::File,
}

impl ResultsFile {
    /// Creates (truncates) `path` and writes the root attributes of `meta`.
    pub fn create(path: &Path, meta: &RunMeta) -> Result<Self, OutputError> {
        let file =
            hdf5::File::create(path).map_err(|source| OutputError::Create { path: path.to_path_buf(), source })?;
        let out = Self { path: path.to_path_buf(), file };
        out.root_str(schema::ATTR_IMPACT_VERSION, env!("CARGO_PKG_VERSION"))?;
        out.root_str(schema::ATTR_SCHEMA_VERSION, schema::SCHEMA_VERSION)?;
        out.root_str(schema::ATTR_SCRIPT_PATH, &meta.script_path)?;
        out.root_str(schema::ATTR_SCRIPT_SOURCE, &meta.script_source)?;
        out.root_str(schema::ATTR_COMMAND_LINE, &meta.command_line)?;
        out.root_str(schema::ATTR_STATUS, "running")?;
        out.file
            .new_attr::<u64>()
            .create(schema::ATTR_SEED)
            .and_then(|a| a.write_scalar(&meta.seed))
            .map_err(|source| out.write_err(schema::ATTR_SEED, source))?;
        // Valid from the start: a run killed before its first flush leaves a readable file.
        out.file.flush().map_err(|source| out.write_err("/", source))?;
        Ok(out)
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends `values` to the growing 1-D dataset at `name` (created on first use with
    /// the given SI `units` attribute).
    pub fn append(&mut self, name: &str, values: &[f64], units: &str) -> Result<(), OutputError> {
        check_name(name)?;
        let ds = match self.file.dataset(name) {
            Ok(ds) => ds,
            Err(_) => self.create_series(name, units)?,
        };
        let old = ds.shape().first().copied().unwrap_or(0);
        let new = old + values.len();
        ds.resize(new).and_then(|()| ds.write_slice(values, old..new)).map_err(|source| self.write_err(name, source))
    }

    /// Appends `value` to the growing 1-D dataset at `name` as its entry `index` (0-based),
    /// first filling the entries before it that the dataset lacks with NaN: a per-drop dataset
    /// that starts at a later drop (a probe a resumed run adds) stays aligned with the drops.
    pub fn append_at(&mut self, name: &str, index: usize, value: f64, units: &str) -> Result<(), OutputError> {
        let have = self.file.dataset(name).ok().and_then(|ds| ds.shape().first().copied()).unwrap_or(0);
        let mut values = vec![f64::NAN; index.saturating_sub(have)];
        values.push(value);
        self.append(name, &values, units)
    }

    /// Writes a fixed 2-D dataset (`rows` x `cols`, row-major), e.g. a snapshot of positions.
    pub fn write_matrix(&mut self, name: &str, data: &[f64], cols: usize, units: &str) -> Result<(), OutputError> {
        check_name(name)?;
        let rows = if cols == 0 { 0 } else { data.len() / cols };
        let write = || -> hdf5::Result<()> {
            let ds = self.file.new_dataset::<f64>().shape((rows, cols)).create(name)?;
            ds.write_raw(data)?;
            units_attr(&ds, units)
        };
        write().map_err(|source| self.write_err(name, source))
    }

    /// Rewrites the root `seed` attribute (the script's `set seed` may change it).
    pub fn set_seed(&mut self, seed: u64) -> Result<(), OutputError> {
        self.file
            .attr(schema::ATTR_SEED)
            .and_then(|a| a.write_scalar(&seed))
            .map_err(|source| self.write_err(schema::ATTR_SEED, source))
    }

    /// Sets the root `status` attribute and flushes everything to disk.
    pub fn flush(&mut self, status: &str) -> Result<(), OutputError> {
        self.root_str(schema::ATTR_STATUS, status)?;
        self.file.flush().map_err(|source| self.write_err("/", source))
    }

    fn create_series(&self, name: &str, units: &str) -> Result<hdf5::Dataset, OutputError> {
        let build = || -> hdf5::Result<hdf5::Dataset> {
            if let Some((parent, _)) = name.rsplit_once('/') {
                ensure_groups(&self.file, parent)?;
            }
            let ds = self.file.new_dataset::<f64>().chunk(1024).shape(0..).create(name)?;
            units_attr(&ds, units)?;
            Ok(ds)
        };
        build().map_err(|source| self.write_err(name, source))
    }

    fn root_str(&self, name: &str, value: &str) -> Result<(), OutputError> {
        write_str_attr(&self.file, name, value).map_err(|source| self.write_err(name, source))
    }

    fn write_err(&self, object: &str, source: hdf5::Error) -> OutputError {
        OutputError::Write { path: self.path.clone(), object: object.to_string(), source }
    }
}

fn check_name(name: &str) -> Result<(), OutputError> {
    let ok = !name.is_empty()
        && !name.starts_with('/')
        && !name.ends_with('/')
        && !name.contains("//")
        && name.chars().all(|c| c.is_ascii_alphanumeric() || "_-./".contains(c));
    if ok { Ok(()) } else { Err(OutputError::BadName { name: name.to_string() }) }
}

fn ensure_groups(file: &hdf5::File, path: &str) -> hdf5::Result<()> {
    let mut at = String::new();
    for part in path.split('/') {
        if !at.is_empty() {
            at.push('/');
        }
        at.push_str(part);
        if !file.link_exists(&at) {
            file.create_group(&at)?;
        }
    }
    Ok(())
}

fn units_attr(ds: &hdf5::Dataset, units: &str) -> hdf5::Result<()> {
    let loc: &hdf5::Location = ds;
    write_str_attr(loc, schema::ATTR_UNITS, units)
}

/// The string attribute `name` of `file`, if it has one.
fn str_attr(file: &hdf5::File, name: &str) -> Option<String> {
    let a = file.attr(name).ok()?;
    a.read_scalar::<VarLenUnicode>().ok().map(|s| s.as_str().to_string())
}

pub(crate) fn write_str_attr(loc: &hdf5::Location, name: &str, value: &str) -> hdf5::Result<()> {
    let value: VarLenUnicode = value.parse().map_err(|e| hdf5::Error::from(format!("attribute {name}: {e}")))?;
    let attr = match loc.attr(name) {
        Ok(a) => a,
        Err(_) => loc.new_attr::<VarLenUnicode>().create(name)?,
    };
    attr.write_scalar(&value)
}
