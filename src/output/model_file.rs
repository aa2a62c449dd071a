//! Model files: the whole model's state (derived state too), written by `model save` and read by
//! `model restore` (docs/hdf5.md, "Model files"). The state is one postcard blob in an HDF5
//! file, with attributes a person (or `h5dump`) can read: what the file is, which impact wrote
//! it, the model time and step, and the drops done.
//!
//! Why a blob and not one dataset per field: a restore must bring back every field of every
//! state type bit for bit (ARCHITECTURE.md, "Canonical and derived state"), and the types
//! derive their own serde code, so a new field is saved the day it is added. The price is that
//! the layout is the build's: a file is read by a build with the same layout version only.

use super::{schema, str_attr, write_str_attr};
use std::path::{Path, PathBuf};

/// Value of the root `format` attribute of a model file.
pub const FORMAT: &str = "impact-model";
/// Version of the blob's layout. Bump it whenever a saved type changes its fields: a file of
/// another layout is refused, not misread.
pub const FORMAT_VERSION: &str = "1";
/// Dataset holding the state.
const STATE: &str = "state";

/// What a model file says about itself, for people and for messages.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelInfo {
    /// Model time at the save [s].
    pub time: f64,
    /// DEM steps taken before the save.
    pub steps: u64,
    /// Drops completed before the save.
    pub drops: u64,
}

/// A model file that cannot be written or read, naming the file and what is wrong.
#[derive(Debug, thiserror::Error)]
pub enum ModelFileError {
    #[error("cannot write model file {path}: {source}")]
    Write { path: PathBuf, source: hdf5::Error },
    #[error("cannot read model file {path}: {source}")]
    Read { path: PathBuf, source: hdf5::Error },
    #[error("there is no model file {path}")]
    Missing { path: PathBuf },
    #[error("{path} is not a usable model file: {detail}")]
    Format { path: PathBuf, detail: String },
}

/// Writes the state `bytes` and its `info` to `path` (created or replaced). The file is
/// written beside `path` and renamed over it when complete, so a run stopped during a save
/// keeps the model file of its previous save (the paper cases save after every drop).
pub fn write(path: &Path, bytes: &[u8], info: &ModelInfo, script_source: &str) -> Result<(), ModelFileError> {
    let mut partial = path.as_os_str().to_owned();
    partial.push(".partial");
    let partial = PathBuf::from(partial);
    let written = write_at(&partial, bytes, info, script_source).and_then(|()| {
        std::fs::rename(&partial, path).map_err(|e| hdf5::Error::from(format!("renaming {}: {e}", partial.display())))
    });
    if written.is_err() {
        let _ = std::fs::remove_file(&partial);
    }
    written.map_err(|source| ModelFileError::Write { path: path.to_path_buf(), source })
}

fn write_at(path: &Path, bytes: &[u8], info: &ModelInfo, script_source: &str) -> hdf5::Result<()> {
    {
        let file = hdf5::File::create(path)?;
        write_str_attr(&file, "format", FORMAT)?;
        write_str_attr(&file, "format_version", FORMAT_VERSION)?;
        write_str_attr(&file, schema::ATTR_IMPACT_VERSION, env!("CARGO_PKG_VERSION"))?;
        write_str_attr(&file, schema::ATTR_SCRIPT_SOURCE, script_source)?;
        file.new_attr::<f64>().create("time")?.write_scalar(&info.time)?;
        file.new_attr::<u64>().create("steps")?.write_scalar(&info.steps)?;
        file.new_attr::<u64>().create("drops")?.write_scalar(&info.drops)?;
        // Chunked so it can be deflated: a bonded full-size model shrinks about threefold.
        let chunk = bytes.len().clamp(1, 1 << 20);
        file.new_dataset_builder().chunk(chunk).deflate(4).with_data(bytes).create(STATE)?;
        file.flush()?;
    } // closed here, before the rename
    Ok(())
}

/// Reads a model file written by [`write`]: the state's bytes and the file's info.
pub fn read(path: &Path) -> Result<(Vec<u8>, ModelInfo), ModelFileError> {
    let bad = |detail: String| ModelFileError::Format { path: path.to_path_buf(), detail };
    let read_err = |source| ModelFileError::Read { path: path.to_path_buf(), source };
    if !path.exists() {
        return Err(ModelFileError::Missing { path: path.to_path_buf() });
    }
    let file = hdf5::File::open(path).map_err(read_err)?;
    let format = str_attr(&file, "format").unwrap_or_default();
    if format != FORMAT {
        return Err(bad(format!("its `format` attribute is `{format}`, not `{FORMAT}`")));
    }
    let version = str_attr(&file, "format_version").unwrap_or_default();
    if version != FORMAT_VERSION {
        let by = str_attr(&file, schema::ATTR_IMPACT_VERSION).unwrap_or_default();
        return Err(bad(format!(
            "layout version `{version}` (written by impact {by}); this impact reads version {FORMAT_VERSION}"
        )));
    }
    let scalar = |name: &str| file.attr(name).and_then(|a| a.read_scalar::<f64>());
    let count = |name: &str| file.attr(name).and_then(|a| a.read_scalar::<u64>());
    let info = ModelInfo {
        time: scalar("time").map_err(read_err)?,
        steps: count("steps").map_err(read_err)?,
        drops: count("drops").map_err(read_err)?,
    };
    let bytes = file.dataset(STATE).and_then(|d| d.read_raw::<u8>()).map_err(read_err)?;
    Ok((bytes, info))
}
