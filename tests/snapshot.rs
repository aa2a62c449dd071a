//! `snapshot`: `/snapshots/<k>/` datasets and the XDMF sidecar. References: the XML 1.0 rules a
//! reader needs (every element closed in order, attributes quoted) and the XDMF 3 model (each
//! `DataItem` of `Format="HDF"` names `file.h5:/path` whose shape equals its `Dimensions`).

use impact::app::{self, Capture, RunOptions, Sink};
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
    let dir = std::env::temp_dir().join(format!("impact-snapshot-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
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
    let opts = RunOptions {
        script: dir.join("main.impact"),
        output: Some(h5.clone()),
        threads: Some(1),
        seed: None,
        command_line: String::new(),
        params: Vec::new(),
    };
    if let Err(e) = app::run(&opts, Sink::Capture(Capture::default())) {
        panic!("{e}");
    }
    let text = std::fs::read_to_string(dir.join("bed.xdmf")).expect("the sidecar is written beside the results");
    let elements = parse_xml(&text).unwrap_or_else(|e| panic!("not well-formed: {e}\n{text}"));
    assert_eq!(elements[0].name, "Xdmf");
    let times: Vec<f64> =
        elements.iter().filter(|e| e.name == "Time").map(|e| attr(e, "Value").parse().unwrap()).collect();
    assert_eq!(times.len(), 4, "two snapshots in two collections");
    assert!(times[1] > times[0] && times[0] > 0.0, "{times:?}");
    let f = hdf5::File::open(&h5).unwrap();
    let mut items = 0;
    for e in elements.iter().filter(|e| e.name == "DataItem") {
        assert_eq!(attr(e, "Format"), "HDF");
        let (file, path) = e.text.split_once(':').expect("file:/path");
        assert_eq!(file, "bed.h5", "relative to the sidecar");
        let ds = f.dataset(path).unwrap_or_else(|err| panic!("{path}: {err}"));
        let dims: Vec<usize> = attr(e, "Dimensions").split_whitespace().map(|d| d.parse().unwrap()).collect();
        assert_eq!(ds.shape(), dims, "{path}");
        items += 1;
    }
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
