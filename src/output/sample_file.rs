//! Sample files: the grains `sample generate` brought to rest (their templates and poses),
//! written by `sample save` and read by `sample load`, so a model restarts from the same
//! sample bit for bit without generating it again (docs/hdf5.md, "Sample files").

use super::{schema, str_attr, write_str_attr};
use impact_grains::{GrainPlacement, PackingTemplate};
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use std::path::{Path, PathBuf};

/// Value of the root `format` attribute of a sample file.
pub const FORMAT: &str = "impact-sample";
/// Version of the sample-file layout; a reader refuses other versions.
pub const FORMAT_VERSION: &str = "1";

/// Everything a session needs to place a generated sample again.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct SampleRecord {
    /// The grain templates (mesh volume, inertia and sphere fill, per unit scale).
    pub templates: Vec<PackingTemplate>,
    /// Names of the `grain template`s the templates came from (`templates` of generate), if any.
    pub template_names: Option<Vec<String>>,
    /// Each grain's template, pose, scale and sieve size, in generation order.
    pub grains: Vec<GrainPlacement>,
    /// Inner radius of the mould [m].
    pub mould_radius: f64,
    /// Void ratio at the end of the generation [-].
    pub void_ratio: f64,
    /// Unbalanced-force ratio at the end of the generation [-].
    pub ratio: f64,
    /// Seed the generation drew [-].
    pub seed: u64,
    /// Text of the script that generated the sample (provenance only).
    pub script_source: String,
}

/// A sample file that cannot be written or read, naming the file and what is wrong.
#[derive(Debug, thiserror::Error)]
pub enum SampleFileError {
    #[error("cannot write sample file {path}: {source}")]
    Write { path: PathBuf, source: hdf5::Error },
    #[error("cannot read sample file {path}: {source}")]
    Read { path: PathBuf, source: hdf5::Error },
    #[error("{path} is not a usable sample file: {detail}")]
    Format { path: PathBuf, detail: String },
}

/// Writes `rec` to `path` (created or truncated).
pub fn write(path: &Path, rec: &SampleRecord) -> Result<(), SampleFileError> {
    write_inner(path, rec).map_err(|source| SampleFileError::Write { path: path.to_path_buf(), source })
}

fn write_inner(path: &Path, rec: &SampleRecord) -> hdf5::Result<()> {
    let file = hdf5::File::create(path)?;
    write_str_attr(&file, "format", FORMAT)?;
    write_str_attr(&file, "format_version", FORMAT_VERSION)?;
    write_str_attr(&file, schema::ATTR_IMPACT_VERSION, env!("CARGO_PKG_VERSION"))?;
    write_str_attr(&file, schema::ATTR_SCRIPT_SOURCE, &rec.script_source)?;
    if let Some(names) = &rec.template_names {
        write_str_attr(&file, "template_names", &names.join("\n"))?;
    }
    file.new_attr::<u64>().create(schema::ATTR_SEED)?.write_scalar(&rec.seed)?;
    scalar_attr(&file, "mould_radius", rec.mould_radius, "m")?;
    scalar_attr(&file, "void_ratio", rec.void_ratio, "1")?;
    scalar_attr(&file, "ratio", rec.ratio, "1")?;

    let t = &rec.templates;
    file.create_group("templates")?;
    let mut first = vec![0u64];
    let (mut centres, mut radii) = (Vec::new(), Vec::new());
    for tp in t {
        centres.extend(tp.centres.iter().flat_map(|c| [c.x, c.y, c.z]));
        radii.extend_from_slice(&tp.radii);
        first.push(radii.len() as u64);
    }
    let inertia: Vec<f64> = t.iter().flat_map(|tp| tp.unit_inertia.transpose().as_slice().to_vec()).collect();
    f64_set(&file, "templates/volume", &t.iter().map(|tp| tp.volume).collect::<Vec<_>>(), 1, "m^3")?;
    f64_set(&file, "templates/sphere_volume", &t.iter().map(|tp| tp.sphere_volume).collect::<Vec<_>>(), 1, "m^3")?;
    f64_set(&file, "templates/unit_inertia", &inertia, 9, "m^5")?;
    f64_set(&file, "templates/sieve_size", &t.iter().map(|tp| tp.sieve_size).collect::<Vec<_>>(), 1, "m")?;
    f64_set(&file, "templates/centres", &centres, 3, "m")?;
    f64_set(&file, "templates/radii", &radii, 1, "m")?;
    u64_set(&file, "templates/first_member", &first)?;

    let g = &rec.grains;
    file.create_group("grains")?;
    u64_set(&file, "grains/template", &g.iter().map(|p| p.template as u64).collect::<Vec<_>>())?;
    let pos: Vec<f64> = g.iter().flat_map(|p| [p.position.x, p.position.y, p.position.z]).collect();
    let q: Vec<f64> = g
        .iter()
        .flat_map(|p| {
            let q = p.orientation.quaternion();
            [q.w, q.i, q.j, q.k]
        })
        .collect();
    f64_set(&file, "grains/position", &pos, 3, "m")?;
    f64_set(&file, "grains/orientation", &q, 4, "1")?;
    f64_set(&file, "grains/scale", &g.iter().map(|p| p.scale).collect::<Vec<_>>(), 1, "1")?;
    f64_set(&file, "grains/size", &g.iter().map(|p| p.size).collect::<Vec<_>>(), 1, "m")?;
    file.flush()
}

/// Reads a sample file written by [`write`].
pub fn read(path: &Path) -> Result<SampleRecord, SampleFileError> {
    let bad = |detail: String| SampleFileError::Format { path: path.to_path_buf(), detail };
    let file = hdf5::File::open(path).map_err(|source| SampleFileError::Read { path: path.to_path_buf(), source })?;
    let format = str_attr(&file, "format").unwrap_or_default();
    if format != FORMAT {
        return Err(bad(format!("its `format` attribute is `{format}`, not `{FORMAT}` (a results file?)")));
    }
    let version = str_attr(&file, "format_version").unwrap_or_default();
    if version != FORMAT_VERSION {
        return Err(bad(format!("layout version `{version}`; this impact reads version {FORMAT_VERSION}")));
    }
    read_inner(&file).map_err(|e| match e {
        Inner::H5(source) => SampleFileError::Read { path: path.to_path_buf(), source },
        Inner::Shape(detail) => bad(detail),
    })
}

enum Inner {
    H5(hdf5::Error),
    Shape(String),
}

impl From<hdf5::Error> for Inner {
    fn from(e: hdf5::Error) -> Self {
        Inner::H5(e)
    }
}

fn read_inner(file: &hdf5::File) -> Result<SampleRecord, Inner> {
    let f64s = |name: &str, cols: usize| -> Result<Vec<f64>, Inner> {
        let v = file.dataset(name)?.read_raw::<f64>()?;
        if v.len() % cols != 0 {
            return Err(Inner::Shape(format!("`{name}` has {} values, not rows of {cols}", v.len())));
        }
        Ok(v)
    };
    let volume = f64s("templates/volume", 1)?;
    let n = volume.len();
    let sphere_volume = f64s("templates/sphere_volume", 1)?;
    let inertia = f64s("templates/unit_inertia", 9)?;
    let sieve = f64s("templates/sieve_size", 1)?;
    let centres = f64s("templates/centres", 3)?;
    let radii = f64s("templates/radii", 1)?;
    let first = file.dataset("templates/first_member")?.read_raw::<u64>()?;
    let consistent = sphere_volume.len() == n
        && inertia.len() == 9 * n
        && sieve.len() == n
        && centres.len() == 3 * radii.len()
        && first.len() == n + 1
        && first.windows(2).all(|w| w[0] <= w[1])
        && first.last().is_some_and(|&l| l as usize == radii.len());
    if !consistent {
        return Err(Inner::Shape("the template datasets disagree in length".into()));
    }
    let templates = (0..n)
        .map(|k| {
            let members = first[k] as usize..first[k + 1] as usize;
            PackingTemplate {
                volume: volume[k],
                sphere_volume: sphere_volume[k],
                unit_inertia: Matrix3::from_row_slice(&inertia[9 * k..9 * k + 9]),
                sieve_size: sieve[k],
                centres: members
                    .clone()
                    .map(|m| Vector3::new(centres[3 * m], centres[3 * m + 1], centres[3 * m + 2]))
                    .collect(),
                radii: radii[members].to_vec(),
            }
        })
        .collect();

    let template = file.dataset("grains/template")?.read_raw::<u64>()?;
    let m = template.len();
    let pos = f64s("grains/position", 3)?;
    let q = f64s("grains/orientation", 4)?;
    let scale = f64s("grains/scale", 1)?;
    let size = f64s("grains/size", 1)?;
    if pos.len() != 3 * m || q.len() != 4 * m || scale.len() != m || size.len() != m {
        return Err(Inner::Shape("the grain datasets disagree in length".into()));
    }
    if let Some(t) = template.iter().find(|&&t| t as usize >= n) {
        return Err(Inner::Shape(format!("a grain names template {t}, but the file has {n}")));
    }
    let grains = (0..m)
        .map(|k| GrainPlacement {
            template: template[k] as usize,
            position: Vector3::new(pos[3 * k], pos[3 * k + 1], pos[3 * k + 2]),
            // NOTE: unchecked, so the stored (already unit) components come back with the same bits.
            orientation: UnitQuaternion::new_unchecked(Quaternion::new(
                q[4 * k],
                q[4 * k + 1],
                q[4 * k + 2],
                q[4 * k + 3],
            )),
            scale: scale[k],
            size: size[k],
        })
        .collect();
    let template_names = str_attr(file, "template_names").map(|s| s.split('\n').map(str::to_string).collect());
    Ok(SampleRecord {
        templates,
        template_names,
        grains,
        mould_radius: f64_attr(file, "mould_radius")?,
        void_ratio: f64_attr(file, "void_ratio")?,
        ratio: f64_attr(file, "ratio")?,
        seed: file.attr(schema::ATTR_SEED)?.read_scalar::<u64>()?,
        script_source: str_attr(file, schema::ATTR_SCRIPT_SOURCE).unwrap_or_default(),
    })
}

fn f64_set(file: &hdf5::File, name: &str, data: &[f64], cols: usize, units: &str) -> hdf5::Result<()> {
    let rows = data.len() / cols;
    let ds = if cols == 1 {
        file.new_dataset::<f64>().shape(rows).create(name)?
    } else {
        file.new_dataset::<f64>().shape((rows, cols)).create(name)?
    };
    ds.write_raw(data)?;
    write_str_attr(&ds, schema::ATTR_UNITS, units)
}

fn u64_set(file: &hdf5::File, name: &str, data: &[u64]) -> hdf5::Result<()> {
    let ds = file.new_dataset::<u64>().shape(data.len()).create(name)?;
    ds.write_raw(data)?;
    write_str_attr(&ds, schema::ATTR_UNITS, "1")
}

fn scalar_attr(file: &hdf5::File, name: &str, value: f64, units: &str) -> hdf5::Result<()> {
    file.new_attr::<f64>().create(name)?.write_scalar(&value)?;
    write_str_attr(file, &format!("{name}_units"), units)
}

fn f64_attr(file: &hdf5::File, name: &str) -> hdf5::Result<f64> {
    file.attr(name)?.read_scalar::<f64>()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("impact-sample-file-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    fn record() -> SampleRecord {
        let t = PackingTemplate {
            volume: 1.25e-4,
            sphere_volume: 0.9e-4,
            unit_inertia: Matrix3::new(1.0, 0.1, 0.2, 0.1, 2.0, 0.3, 0.2, 0.3, 3.0) * 1e-9,
            sieve_size: 0.041,
            centres: vec![Vector3::new(0.01, -0.002, 0.003), Vector3::new(-0.01, 0.002, -0.003)],
            radii: vec![0.012, 0.0113],
        };
        let mut t2 = t.clone();
        t2.centres.push(Vector3::new(0.0, 0.0, 0.1 / 3.0));
        t2.radii.push(0.1 / 7.0);
        let rot = UnitQuaternion::from_euler_angles(0.3, -1.1, 2.9);
        SampleRecord {
            templates: vec![t, t2],
            template_names: Some(vec!["g1".into(), "g2".into()]),
            grains: vec![
                GrainPlacement {
                    template: 1,
                    position: Vector3::new(0.1 / 3.0, -0.02, 0.07),
                    orientation: rot,
                    scale: 1.0 / 3.0,
                    size: 0.05,
                },
                GrainPlacement {
                    template: 0,
                    position: Vector3::new(-0.05, 0.02, 0.2),
                    orientation: rot * rot,
                    scale: 0.7,
                    size: 0.031,
                },
            ],
            mould_radius: 0.147,
            void_ratio: 0.7412345678901234,
            ratio: 9.87e-6,
            seed: 0xDEAD_BEEF_1234,
            script_source: "sample generate ...".into(),
        }
    }

    #[test]
    fn a_record_comes_back_with_the_same_bits() {
        let path = scratch("s.h5");
        let rec = record();
        write(&path, &rec).unwrap();
        let back = read(&path).unwrap();
        // PartialEq on f64 would also pass for +0.0 / -0.0; compare the bits of the poses.
        assert_eq!(back, rec);
        for (a, b) in back.grains.iter().zip(&rec.grains) {
            let (qa, qb) = (a.orientation.quaternion(), b.orientation.quaternion());
            assert_eq!(qa.coords.map(f64::to_bits), qb.coords.map(f64::to_bits));
            assert_eq!(a.position.map(f64::to_bits), b.position.map(f64::to_bits));
        }
    }

    #[test]
    fn a_results_file_is_refused_by_name() {
        let path = scratch("r.h5");
        hdf5::File::create(&path).unwrap();
        let e = read(&path).unwrap_err().to_string();
        assert!(e.contains("r.h5") && e.contains("not a usable sample file") && e.contains("impact-sample"), "{e}");
    }

    #[test]
    fn a_missing_file_names_the_path() {
        let e = read(Path::new("/nonexistent/dir/sample.h5")).unwrap_err().to_string();
        assert!(e.contains("/nonexistent/dir/sample.h5"), "{e}");
    }
}
