//! A deterministic text rendering of a results file: every group, attribute and dataset in
//! sorted order, numbers rounded, for golden tests and for `impact dump`.

use super::{OutputError, schema};
use hdf5::types::VarLenUnicode;
use std::fmt::Write;
use std::path::Path;

/// Significant digits kept when numbers are rendered; enough to catch physics changes,
/// few enough to ignore the last-bit noise of a different CPU.
const DIGITS: usize = 6;

/// Renders the file at `path` as text. Volatile root attributes (paths, the command line)
/// are left out so the digest of a run depends only on its script and seed.
pub fn digest(path: &Path) -> Result<String, OutputError> {
    let read_err = |source| OutputError::Read { path: path.to_path_buf(), source };
    let file = super::open_for_reading(path).map_err(read_err)?;
    let mut out = String::new();
    render_group(&file, "/", &mut out).map_err(read_err)?;
    Ok(out)
}

/// Every dataset of the file as raw f64 values, by path, for bitwise comparisons.
pub fn read_datasets(path: &Path) -> Result<Vec<(String, Vec<f64>)>, OutputError> {
    let read_err = |source| OutputError::Read { path: path.to_path_buf(), source };
    let file = hdf5::File::open(path).map_err(read_err)?;
    let mut out = Vec::new();
    collect(&file, "", &mut out).map_err(read_err)?;
    Ok(out)
}

fn collect(group: &hdf5::Group, at: &str, out: &mut Vec<(String, Vec<f64>)>) -> hdf5::Result<()> {
    let mut names = group.member_names()?;
    names.sort();
    for name in names {
        let child = format!("{at}/{name}");
        if let Ok(ds) = group.dataset(&name) {
            out.push((child, ds.read_raw::<f64>()?));
        } else if let Ok(sub) = group.group(&name) {
            collect(&sub, &child, out)?;
        }
    }
    Ok(())
}

fn render_group(group: &hdf5::Group, at: &str, out: &mut String) -> hdf5::Result<()> {
    render_attrs(group, at, out)?;
    let mut names = group.member_names()?;
    names.sort();
    for name in names {
        let child = if at == "/" { format!("/{name}") } else { format!("{at}/{name}") };
        if let Ok(ds) = group.dataset(&name) {
            render_attrs(&ds, &child, out)?;
            let shape = ds.shape();
            let values = ds.read_raw::<f64>()?;
            let _ = writeln!(out, "{child} shape {shape:?}");
            for chunk in values.chunks(shape.get(1).copied().unwrap_or(1).max(1)) {
                let row: Vec<String> = chunk.iter().map(|v| round(*v)).collect();
                let _ = writeln!(out, "  {}", row.join(" "));
            }
        } else if let Ok(sub) = group.group(&name) {
            render_group(&sub, &child, out)?;
        }
    }
    Ok(())
}

fn render_attrs(loc: &hdf5::Location, at: &str, out: &mut String) -> hdf5::Result<()> {
    let mut names = loc.attr_names()?;
    names.sort();
    for name in names {
        if at == "/" && schema::VOLATILE_ATTRS.contains(&name.as_str()) {
            continue;
        }
        let attr = loc.attr(&name)?;
        // By the stored type: HDF5 would convert a float attribute to u64 (0.15 s read as 0).
        let float = matches!(attr.dtype()?.to_descriptor(), Ok(hdf5::types::TypeDescriptor::Float(_)));
        let text = if let Ok(s) = attr.read_scalar::<VarLenUnicode>() {
            format!("{:?}", s.as_str())
        } else if float && let Ok(v) = attr.read_scalar::<f64>() {
            round(v)
        } else if let Ok(v) = attr.read_scalar::<u64>() {
            v.to_string()
        } else if let Ok(v) = attr.read_scalar::<f64>() {
            round(v)
        } else {
            "<unreadable>".to_string()
        };
        let _ = writeln!(out, "{at} @{name} = {text}");
    }
    Ok(())
}

/// `v` with [`DIGITS`] significant digits, `-0` shown as `0`.
fn round(v: f64) -> String {
    if v == 0.0 {
        return "0".to_string();
    }
    let s = format!("{:.*e}", DIGITS - 1, v);
    s.replace("e0", "")
}
