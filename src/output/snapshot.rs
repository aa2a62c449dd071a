//! Snapshots of the model state in the results file: `/snapshots/<k>/` with sphere positions,
//! radii, velocities, the contact network (pairs, points, forces), broken bonds and, in a model
//! with zones, the zones' mesh and stresses.

use super::{OutputError, ResultsFile, schema};
use crate::probes::contacts::SurveyContact;
use impact_dem::Vec3;

/// What one snapshot holds.
pub struct SnapshotData<'a> {
    /// Simulated time [s].
    pub time: f64,
    /// Step count.
    pub step: u64,
    /// Sphere centres [m].
    pub positions: &'a [Vec3],
    /// Sphere radii [m].
    pub radii: &'a [f64],
    /// Sphere velocities [m/s].
    pub velocities: &'a [Vec3],
    /// Touching pairs with their force.
    pub contacts: &'a [SurveyContact],
    /// Positions of the bonds broken so far [m].
    pub broken_bonds: &'a [Vec3],
    /// The continuum zones, in a model with them.
    pub zones: Option<&'a ZoneSnapshot>,
}

/// The continuum zones at one instant.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ZoneSnapshot {
    /// Gridpoint positions now [m].
    pub nodes: Vec<Vec3>,
    /// Each zone's 8 gridpoints, 0-based: 0-3 the bottom counter-clockwise seen from +z, 4-7
    /// the top above them (XDMF's and VTK's hexahedron order).
    pub hexahedra: Vec<[u32; 8]>,
    /// Each zone's mean stress over its Gauss points, the full 3x3 tensor row by row, tension
    /// positive [Pa].
    pub stress: Vec<[f64; 9]>,
    /// Each zone's layer, an index into `layers` [-].
    pub layer: Vec<u32>,
    /// The layers' names (of `layer` or `zone box ... name`), in the order `layer` counts.
    pub layers: Vec<String>,
}

/// What the XDMF sidecar needs to know of a written snapshot.
#[derive(Debug, Clone, PartialEq)]
pub struct SnapshotInfo {
    /// Snapshot number (1-based), its group `/snapshots/<index>`.
    pub index: usize,
    /// Simulated time [s].
    pub time: f64,
    /// Number of spheres.
    pub spheres: usize,
    /// Number of contacts.
    pub contacts: usize,
    /// Number of broken bonds.
    pub broken_bonds: usize,
    /// Number of zone gridpoints and of zones (0 and 0 without zones).
    pub zones: (usize, usize),
}

/// Dataset names inside a snapshot group.
pub mod names {
    pub const POSITIONS: &str = "positions";
    pub const RADII: &str = "radii";
    pub const VELOCITIES: &str = "velocities";
    pub const CONTACT_PAIRS: &str = "contacts/pairs";
    pub const CONTACT_POINTS: &str = "contacts/points";
    pub const CONTACT_FORCES: &str = "contacts/forces";
    pub const BROKEN_BONDS: &str = "broken_bonds";
    pub const ZONE_NODES: &str = "zones/nodes";
    pub const ZONE_HEXAHEDRA: &str = "zones/hexahedra";
    pub const ZONE_STRESS: &str = "zones/stress";
    pub const ZONE_SZZ: &str = "zones/szz";
    pub const ZONE_LAYER: &str = "zones/layer";
    /// Attribute of the `zones` group: the layers' names, newline-separated.
    pub const ATTR_LAYERS: &str = "layers";
    /// One-element dataset: simulated time [s].
    pub const TIME: &str = "time";
    pub const ATTR_STEP: &str = "step";
}

/// The group path of snapshot `k`.
pub fn group(k: usize) -> String {
    format!("{}/{k}", schema::GROUP_SNAPSHOTS)
}

fn flat(v: &[Vec3]) -> Vec<f64> {
    v.iter().flat_map(|p| [p.x, p.y, p.z]).collect()
}

impl ResultsFile {
    /// Writes snapshot `k` (a new group; an error if it exists).
    pub fn write_snapshot(&mut self, k: usize, d: &SnapshotData) -> Result<SnapshotInfo, OutputError> {
        use names::*;
        let g = group(k);
        let grp = self.file.create_group(&g).map_err(|e| self.write_err(&g, e))?;
        grp.new_attr::<u64>()
            .create(ATTR_STEP)
            .and_then(|a| a.write_scalar(&d.step))
            .map_err(|e| self.write_err(&format!("{g}/@{ATTR_STEP}"), e))?;
        self.write_vector(&format!("{g}/{TIME}"), &[d.time], "s")?;
        self.write_matrix(&format!("{g}/{POSITIONS}"), &flat(d.positions), 3, "m")?;
        self.write_vector(&format!("{g}/{RADII}"), d.radii, "m")?;
        self.write_matrix(&format!("{g}/{VELOCITIES}"), &flat(d.velocities), 3, "m/s")?;
        let pairs: Vec<u32> = d.contacts.iter().flat_map(|c| [c.i, c.j]).collect();
        let points: Vec<Vec3> = d.contacts.iter().map(|c| c.point).collect();
        let forces: Vec<Vec3> = d.contacts.iter().map(|c| c.force).collect();
        let cg = format!("{g}/contacts");
        self.file.create_group(&cg).map_err(|e| self.write_err(&cg, e))?;
        self.write_pairs(&format!("{g}/{CONTACT_PAIRS}"), &pairs)?;
        self.write_matrix(&format!("{g}/{CONTACT_POINTS}"), &flat(&points), 3, "m")?;
        self.write_matrix(&format!("{g}/{CONTACT_FORCES}"), &flat(&forces), 3, "N")?;
        self.write_matrix(&format!("{g}/{BROKEN_BONDS}"), &flat(d.broken_bonds), 3, "m")?;
        if let Some(z) = d.zones {
            self.write_zones(&g, z)?;
        }
        Ok(SnapshotInfo {
            index: k,
            time: d.time,
            spheres: d.positions.len(),
            contacts: d.contacts.len(),
            broken_bonds: d.broken_bonds.len(),
            zones: d.zones.map_or((0, 0), |z| (z.nodes.len(), z.hexahedra.len())),
        })
    }

    /// The `zones/` group of snapshot group `g`.
    fn write_zones(&mut self, g: &str, z: &ZoneSnapshot) -> Result<(), OutputError> {
        use names::*;
        let zg = format!("{g}/zones");
        let grp = self.file.create_group(&zg).map_err(|e| self.write_err(&zg, e))?;
        super::write_str_attr(&grp, ATTR_LAYERS, &z.layers.join("\n"))
            .map_err(|e| self.write_err(&format!("{zg}/@{ATTR_LAYERS}"), e))?;
        self.write_matrix(&format!("{g}/{ZONE_NODES}"), &flat(&z.nodes), 3, "m")?;
        let hexahedra: Vec<u32> = z.hexahedra.iter().flatten().copied().collect();
        self.write_u32(&format!("{g}/{ZONE_HEXAHEDRA}"), &hexahedra, 8)?;
        let stress: Vec<f64> = z.stress.iter().flatten().copied().collect();
        self.write_matrix(&format!("{g}/{ZONE_STRESS}"), &stress, 9, "Pa")?;
        let szz: Vec<f64> = z.stress.iter().map(|t| t[8]).collect();
        self.write_vector(&format!("{g}/{ZONE_SZZ}"), &szz, "Pa")?;
        self.write_u32(&format!("{g}/{ZONE_LAYER}"), &z.layer, 1)
    }

    /// A fixed 1-D f64 dataset.
    fn write_vector(&mut self, name: &str, data: &[f64], units: &str) -> Result<(), OutputError> {
        let write = || -> hdf5::Result<()> {
            let ds = self.file.new_dataset::<f64>().shape(data.len()).create(name)?;
            ds.write_raw(data)?;
            super::units_attr(&ds, units)
        };
        write().map_err(|source| self.write_err(name, source))
    }

    /// An `n x 2` dataset of 0-based sphere indices (unit `1`).
    fn write_pairs(&mut self, name: &str, pairs: &[u32]) -> Result<(), OutputError> {
        self.write_u32(name, pairs, 2)
    }

    /// An `n x cols` (`n` for one column) dataset of indices (unit `1`).
    fn write_u32(&mut self, name: &str, data: &[u32], cols: usize) -> Result<(), OutputError> {
        let write = || -> hdf5::Result<()> {
            let b = self.file.new_dataset::<u32>();
            let ds = if cols == 1 {
                b.shape(data.len()).create(name)?
            } else {
                b.shape((data.len() / cols, cols)).create(name)?
            };
            ds.write_raw(data)?;
            super::units_attr(&ds, "1")
        };
        write().map_err(|source| self.write_err(name, source))
    }
}
