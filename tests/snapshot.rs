//! `snapshot`: `/snapshots/<k>/` datasets and the XDMF sidecar. References: the XML 1.0 rules a
//! reader needs (every element closed in order, attributes quoted) and the XDMF 3 model (each
//! `DataItem` of `Format="HDF"` names `file.h5:/path` whose shape equals its `Dimensions`).

mod common;

use std::path::Path;

/// A parsed element: name, attributes and text.
#[derive(Debug)]
struct Element {
    name: String,
    attrs: Vec<(String, String)>,
    text: String,
}

/// A strict little XML reader: checks that tags nest and close in order and attributes are
/// quoted; returns every element in document order (with its direct text).
fn parse_xml(x: &str) -> Result<Vec<Element>, String> {
    let mut out: Vec<Element> = Vec::new();
    let mut stack: Vec<(String, usize)> = Vec::new();
    let mut rest = x;
    while let Some(lt) = rest.find('<') {
        let text = &rest[..lt];
        if let Some((_, idx)) = stack.last() {
            out[*idx].text.push_str(text.trim());
        } else if !text.trim().is_empty() {
            return Err(format!("text outside the root: {text:?}"));
        }
        let gt = rest[lt..].find('>').ok_or("unclosed tag")? + lt;
        let tag = &rest[lt + 1..gt];
        rest = &rest[gt + 1..];
        if tag.starts_with('?') || tag.starts_with('!') {
            continue;
        }
        if let Some(name) = tag.strip_prefix('/') {
            let (open, _) = stack.pop().ok_or(format!("`</{name}>` closes nothing"))?;
            if open != name.trim() {
                return Err(format!("`</{name}>` closes `<{open}>`"));
            }
            continue;
        }
        let self_closing = tag.ends_with('/');
        let body = tag.trim_end_matches('/');
        let mut parts = body.splitn(2, char::is_whitespace);
        let name = parts.next().unwrap_or("").to_string();
        let mut attrs = Vec::new();
        let mut a = parts.next().unwrap_or("").trim();
        while !a.is_empty() {
            let eq = a.find('=').ok_or(format!("attribute without value in <{name}>"))?;
            let key = a[..eq].trim().to_string();
            let v = a[eq + 1..].trim_start();
            let v = v.strip_prefix('"').ok_or(format!("unquoted attribute {key} in <{name}>"))?;
            let end = v.find('"').ok_or("unterminated attribute")?;
            attrs.push((key, v[..end].to_string()));
            a = v[end + 1..].trim();
        }
        out.push(Element { name: name.clone(), attrs, text: String::new() });
        if !self_closing {
            stack.push((name, out.len() - 1));
        }
    }
    if let Some((open, _)) = stack.pop() {
        return Err(format!("`<{open}>` never closed"));
    }
    Ok(out)
}

fn attr<'a>(e: &'a Element, key: &str) -> &'a str {
    e.attrs.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str()).unwrap_or_else(|| panic!("no {key} on {e:?}"))
}

/// Two snapshots of a settling bed: the sidecar is well-formed XML with two time steps in each
/// collection, at increasing times, and every data item points at a dataset of that shape.
#[test]
fn xdmf_sidecar_references_snapshot_datasets() {
    let dir = common::scratch_dir("snapshot", "bed");
    let script = "set seed 2
material glass density 2500 kg/m^3 kn 1e5 N/m ks 1e5 N/m friction 0.5 damping 0.5
wall plane origin (0, 0, 0) normal (0, 0, 1) material glass
wall cylinder base (0, 0, 0) radius 30 mm material glass
ball generate cylinder base (0, 0, 0) diameter 58 mm height 60 mm count 40 radius 4 mm material glass
gravity (0, 0, -9.81) m/s^2
timestep auto safety 0.2
cycle 2000
snapshot
cycle 6000
snapshot
";
    std::fs::write(dir.join("main.impact"), script).unwrap();
    let h5 = dir.join("bed.h5");
    common::run_script(&dir.join("main.impact"), &h5, 1, None).unwrap_or_else(|e| panic!("{e}"));
    let text = std::fs::read_to_string(dir.join("bed.xdmf")).expect("the sidecar is written beside the results");
    let elements = parse_xml(&text).unwrap_or_else(|e| panic!("not well-formed: {e}\n{text}"));
    assert_eq!(elements[0].name, "Xdmf");
    let times: Vec<f64> =
        elements.iter().filter(|e| e.name == "Time").map(|e| attr(e, "Value").parse().unwrap()).collect();
    assert_eq!(times.len(), 4, "two snapshots in two collections");
    assert!(times[1] > times[0] && times[0] > 0.0, "{times:?}");
    let f = hdf5::File::open(&h5).unwrap();
    let items = check_items(&elements, &f, "bed.h5");
    assert_eq!(items, 2 * (3 + 3), "positions, radii, velocities; pairs, positions, forces");
    // The snapshot's own content: 40 spheres, a contact network whose pairs index them.
    let pos = f.dataset("snapshots/2/positions").unwrap();
    assert_eq!(pos.shape(), vec![40, 3]);
    let pairs: Vec<u32> = f.dataset("snapshots/2/contacts/pairs").unwrap().read_raw().unwrap();
    assert!(!pairs.is_empty(), "a settled bed has contacts");
    assert!(pairs.iter().all(|&i| i < 40));
    let t: Vec<f64> = f.dataset("snapshots/2/time").unwrap().read_raw().unwrap();
    assert!((t[0] - times[1]).abs() <= 1e-12 * t[0]);
    check_units(&f, Path::new("snapshots/1"));
}

/// Every `DataItem` of the sidecar names a dataset of `h5` (relative to the sidecar) of its
/// `Dimensions`; returns how many there are.
fn check_items(elements: &[Element], f: &hdf5::File, h5: &str) -> usize {
    let mut items = 0;
    for e in elements.iter().filter(|e| e.name == "DataItem") {
        assert_eq!(attr(e, "Format"), "HDF");
        let (file, path) = e.text.split_once(':').expect("file:/path");
        assert_eq!(file, h5, "relative to the sidecar");
        let ds = f.dataset(path).unwrap_or_else(|err| panic!("{path}: {err}"));
        let dims: Vec<usize> = attr(e, "Dimensions").split_whitespace().map(|d| d.parse().unwrap()).collect();
        assert_eq!(ds.shape(), dims, "{path}");
        items += 1;
    }
    items
}

/// A model with zones and a broken bond: the oedometer of examples/continuum/oedometer.impact
/// (a laterally held column of 10 zones under 100 kPa on top) and, away from it, two bonded
/// spheres thrown apart. Reference: linear elasticity under uniaxial strain, szz = -p and
/// sxx = syy = nu / (1 - nu) szz in every zone, no shear; the bond breaks at once and, the two
/// spheres moving apart symmetrically, its point stays midway between them, at x = 105 mm.
#[test]
fn snapshots_hold_zone_stresses_and_broken_bonds() {
    let dir = common::scratch_dir("snapshot", "zones");
    let script = "zone material mat elastic density 950 kg/m^3 young 15.68 MPa poisson 0.44 local_damping 0.8
zone box from (0 m, 0 m, 0 m) to (10 mm, 10 mm, 10 mm) size (1, 1, 10) material mat name mat
zone support bottom fixed
zone support xmin roller_x
zone support xmax roller_x
zone support ymin roller_y
zone support ymax roller_y
zone pressure top 100 kPa
material glass density 2500 kg/m^3 kn 1e6 N/m ks 1e6 N/m friction 0.5
ball create position (100 mm, 0 m, 0 m) radius 5 mm material glass velocity (-1, 0, 0) m/s
ball create position (110 mm, 0 m, 0 m) radius 5 mm material glass velocity (1, 0, 0) m/s
bond property weak kn 1e9 kPa/m ks 1e9 kPa/m tensile 1 kPa cohesion 1 kPa multiplier 0.5
bond group from 1 to 2 bond weak
timestep auto safety 0.5
cycle 2000
snapshot
";
    std::fs::write(dir.join("main.impact"), script).unwrap();
    let h5 = dir.join("zones.h5");
    common::run_script(&dir.join("main.impact"), &h5, 1, None).unwrap_or_else(|e| panic!("{e}"));
    let f = hdf5::File::open(&h5).unwrap();
    let read = |name: &str| -> Vec<f64> { f.dataset(&format!("snapshots/1/{name}")).unwrap().read_raw().unwrap() };

    // Zones: 10 hexahedra on 2 x 2 x 11 gridpoints, one layer.
    let hex: Vec<u32> = f.dataset("snapshots/1/zones/hexahedra").unwrap().read_raw().unwrap();
    assert_eq!(hex.len(), 10 * 8);
    assert!(hex.iter().all(|&n| n < 44));
    assert_eq!(read("zones/nodes").len(), 44 * 3);
    let layers: hdf5::types::VarLenUnicode =
        f.group("snapshots/1/zones").unwrap().attr("layers").unwrap().read_scalar().unwrap();
    assert_eq!(layers.as_str(), "mat");
    let layer: Vec<u32> = f.dataset("snapshots/1/zones/layer").unwrap().read_raw().unwrap();
    assert_eq!(layer, vec![0; 10]);
    let (p, nu) = (100e3, 0.44);
    let lateral = -p * nu / (1.0 - nu);
    let stress = read("zones/stress");
    let szz = read("zones/szz");
    for (z, t) in stress.chunks(9).enumerate() {
        assert!((t[8] + p).abs() < 0.01 * p, "zone {z}: szz {}", t[8]);
        assert_eq!(t[8], szz[z]);
        assert!((t[0] - lateral).abs() < 0.01 * p && (t[4] - lateral).abs() < 0.01 * p, "zone {z}: {t:?}");
        for (a, b) in [(1, 3), (2, 6), (5, 7)] {
            assert_eq!(t[a], t[b], "zone {z}: symmetric");
            assert!(t[a].abs() < 1e-3 * p, "zone {z}: shear {}", t[a]);
        }
    }

    // The broken bond, where it is now.
    let broken = read("broken_bonds");
    assert_eq!(broken.len(), 3, "one broken bond");
    assert!((broken[0] - 0.105).abs() < 1e-9 && broken[1].abs() < 1e-12 && broken[2].abs() < 1e-12, "{broken:?}");
    let moved = read("positions");
    assert!(moved[3] - moved[0] > 0.05, "the spheres flew apart: {moved:?}");

    // The sidecar's third collection shows the zones.
    let text = std::fs::read_to_string(dir.join("zones.xdmf")).unwrap();
    let elements = parse_xml(&text).unwrap_or_else(|e| panic!("not well-formed: {e}\n{text}"));
    let grids: Vec<&str> = elements.iter().filter(|e| e.name == "Grid").map(|e| attr(e, "Name")).collect();
    assert_eq!(grids, ["particles", "particles_1", "contacts", "contacts_1", "zones", "zones_1"]);
    let topology =
        elements.iter().filter(|e| e.name == "Topology").map(|e| attr(e, "TopologyType")).collect::<Vec<_>>();
    assert_eq!(topology, ["Polyvertex", "Polyline", "Hexahedron"]);
    assert_eq!(
        check_items(&elements, &f, "zones.h5"),
        3 + 3 + 5,
        "particles; contacts; hexahedra, nodes, stress, szz, layer"
    );
    check_units(&f, Path::new("snapshots/1"));
    for name in ["zones/nodes", "zones/stress", "zones/szz", "zones/hexahedra", "zones/layer"] {
        let ds = f.dataset(&format!("snapshots/1/{name}")).unwrap();
        let u: hdf5::types::VarLenUnicode = ds.attr("units").unwrap().read_scalar().unwrap();
        assert_eq!(
            u.as_str(),
            if name.ends_with("stress") || name.ends_with("szz") {
                "Pa"
            } else if name.ends_with("nodes") {
                "m"
            } else {
                "1"
            }
        );
    }
}

fn check_units(f: &hdf5::File, group: &Path) {
    for name in [
        "positions",
        "radii",
        "velocities",
        "contacts/forces",
        "contacts/points",
        "contacts/pairs",
        "broken_bonds",
        "time",
    ] {
        let p = group.join(name);
        let ds = f.dataset(p.to_str().unwrap()).unwrap();
        let u: hdf5::types::VarLenUnicode = ds.attr("units").unwrap().read_scalar().unwrap();
        assert!(!u.as_str().is_empty(), "{name}");
    }
}
