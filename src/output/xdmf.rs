//! The XDMF sidecar of a results file (`RESULTS.xdmf` beside `RESULTS.h5`): light XML that
//! points at the snapshot datasets so ParaView (XDMF3 reader) opens them as a time series of
//! particles (radius, velocity), contact lines (force) and, in a model with zones, the zones'
//! hexahedra (stress, vertical stress, layer).

use super::snapshot::{SnapshotInfo, group, names};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// The sidecar's path for a results file: the same name with `.xdmf`.
pub fn sidecar_path(results: &Path) -> PathBuf {
    results.with_extension("xdmf")
}

/// The XDMF text for `snapshots` stored in the HDF5 file named `h5_name` (relative to the
/// sidecar, so the pair can be moved together).
pub fn render(h5_name: &str, snapshots: &[SnapshotInfo]) -> String {
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n  <Domain>\n");
    x.push_str("    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
    for s in snapshots {
        particles(&mut x, h5_name, s);
    }
    x.push_str("    </Grid>\n");
    x.push_str("    <Grid Name=\"contacts\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
    for s in snapshots {
        contacts(&mut x, h5_name, s);
    }
    x.push_str("    </Grid>\n");
    if snapshots.iter().any(|s| s.zones.1 > 0) {
        x.push_str("    <Grid Name=\"zones\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
        for s in snapshots.iter().filter(|s| s.zones.1 > 0) {
            zones(&mut x, h5_name, s);
        }
        x.push_str("    </Grid>\n");
    }
    x.push_str("  </Domain>\n</Xdmf>\n");
    x
}

fn item(x: &mut String, dims: &str, number: &str, precision: u8, path: &str) {
    let _ = writeln!(
        x,
        "          <DataItem Dimensions=\"{dims}\" NumberType=\"{number}\" Precision=\"{precision}\" Format=\"HDF\">{path}</DataItem>"
    );
}

fn particles(x: &mut String, h5: &str, s: &SnapshotInfo) {
    let (g, n) = (group(s.index), s.spheres);
    let _ = writeln!(x, "      <Grid Name=\"particles_{}\" GridType=\"Uniform\">", s.index);
    let _ = writeln!(x, "        <Time Value=\"{:e}\"/>", s.time);
    let _ =
        writeln!(x, "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{n}\" NodesPerElement=\"1\"/>");
    x.push_str("        <Geometry GeometryType=\"XYZ\">\n");
    item(x, &format!("{n} 3"), "Float", 8, &format!("{h5}:/{g}/{}", names::POSITIONS));
    x.push_str("        </Geometry>\n");
    x.push_str("        <Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n");
    item(x, &n.to_string(), "Float", 8, &format!("{h5}:/{g}/{}", names::RADII));
    x.push_str("        </Attribute>\n");
    x.push_str("        <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n");
    item(x, &format!("{n} 3"), "Float", 8, &format!("{h5}:/{g}/{}", names::VELOCITIES));
    x.push_str("        </Attribute>\n      </Grid>\n");
}

fn contacts(x: &mut String, h5: &str, s: &SnapshotInfo) {
    let (g, n, m) = (group(s.index), s.spheres, s.contacts);
    let _ = writeln!(x, "      <Grid Name=\"contacts_{}\" GridType=\"Uniform\">", s.index);
    let _ = writeln!(x, "        <Time Value=\"{:e}\"/>", s.time);
    let _ = writeln!(x, "        <Topology TopologyType=\"Polyline\" NumberOfElements=\"{m}\" NodesPerElement=\"2\">");
    item(x, &format!("{m} 2"), "UInt", 4, &format!("{h5}:/{g}/{}", names::CONTACT_PAIRS));
    x.push_str("        </Topology>\n        <Geometry GeometryType=\"XYZ\">\n");
    item(x, &format!("{n} 3"), "Float", 8, &format!("{h5}:/{g}/{}", names::POSITIONS));
    x.push_str("        </Geometry>\n");
    x.push_str("        <Attribute Name=\"force\" AttributeType=\"Vector\" Center=\"Cell\">\n");
    item(x, &format!("{m} 3"), "Float", 8, &format!("{h5}:/{g}/{}", names::CONTACT_FORCES));
    x.push_str("        </Attribute>\n      </Grid>\n");
}

fn zones(x: &mut String, h5: &str, s: &SnapshotInfo) {
    let (g, (nodes, zones)) = (group(s.index), s.zones);
    let _ = writeln!(x, "      <Grid Name=\"zones_{}\" GridType=\"Uniform\">", s.index);
    let _ = writeln!(x, "        <Time Value=\"{:e}\"/>", s.time);
    let _ = writeln!(x, "        <Topology TopologyType=\"Hexahedron\" NumberOfElements=\"{zones}\">");
    item(x, &format!("{zones} 8"), "UInt", 4, &format!("{h5}:/{g}/{}", names::ZONE_HEXAHEDRA));
    x.push_str("        </Topology>\n        <Geometry GeometryType=\"XYZ\">\n");
    item(x, &format!("{nodes} 3"), "Float", 8, &format!("{h5}:/{g}/{}", names::ZONE_NODES));
    x.push_str("        </Geometry>\n");
    x.push_str("        <Attribute Name=\"stress\" AttributeType=\"Tensor\" Center=\"Cell\">\n");
    item(x, &format!("{zones} 9"), "Float", 8, &format!("{h5}:/{g}/{}", names::ZONE_STRESS));
    x.push_str("        </Attribute>\n");
    x.push_str("        <Attribute Name=\"szz\" AttributeType=\"Scalar\" Center=\"Cell\">\n");
    item(x, &zones.to_string(), "Float", 8, &format!("{h5}:/{g}/{}", names::ZONE_SZZ));
    x.push_str("        </Attribute>\n");
    x.push_str("        <Attribute Name=\"layer\" AttributeType=\"Scalar\" Center=\"Cell\">\n");
    item(x, &zones.to_string(), "UInt", 4, &format!("{h5}:/{g}/{}", names::ZONE_LAYER));
    x.push_str("        </Attribute>\n      </Grid>\n");
}

/// Writes the sidecar of `results` for `snapshots` (replacing it).
pub fn write(results: &Path, snapshots: &[SnapshotInfo]) -> std::io::Result<PathBuf> {
    let h5 = results.file_name().map(|n| escape(&n.to_string_lossy())).unwrap_or_default();
    let path = sidecar_path(results);
    std::fs::write(&path, render(&h5, snapshots))?;
    Ok(path)
}

/// `text` with the XML special characters escaped.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}
