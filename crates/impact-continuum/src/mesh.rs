//! Hexahedral mesh generation: a box (tests) and a cylinder of stacked layers (O-grid: a square
//! core plus a ring, so no zone is degenerate on the axis), with named boundary face sets.

use crate::Vec3;
use crate::error::{ContinuumError, ContinuumResult};
use std::collections::BTreeMap;

/// Local node lists of the 6 hex faces, ordered so the right-hand normal points outward
/// (node order: 0-3 bottom counter-clockwise seen from +z, 4-7 the top above them).
pub const HEX_FACES: [[usize; 4]; 6] = [
    [0, 3, 2, 1], // -z (bottom)
    [4, 5, 6, 7], // +z (top)
    [0, 1, 5, 4], // -y side of a box zone
    [1, 2, 6, 5], // +x side of a box zone (outer ring face of a cylinder zone)
    [2, 3, 7, 6], // +y
    [3, 0, 4, 7], // -x
];

/// A hexahedral mesh: nodes, zones (8 node ids, material index) and named face sets.
#[derive(serde::Serialize, serde::Deserialize, Clone, Debug, Default)]
pub struct HexMesh {
    /// Node positions [m].
    pub nodes: Vec<Vec3>,
    /// Zones: 8 node indices in the [`HEX_FACES`] convention.
    pub zones: Vec<[u32; 8]>,
    /// Material index of each zone (into the model's material list).
    pub zone_material: Vec<usize>,
    /// Named face sets: (zone, local face index into [`HEX_FACES`]).
    pub face_sets: BTreeMap<String, Vec<(u32, u8)>>,
}

/// One layer of a cylinder, stacked bottom-up.
#[derive(serde::Serialize, serde::Deserialize, Clone, Debug, PartialEq)]
pub struct LayerSpec {
    /// Layer name (face sets `side_<name>` and `interface_<below>_<name>` use it).
    pub name: String,
    /// Thickness [m].
    pub thickness: f64,
    /// Material index.
    pub material: usize,
    /// Number of elements through the thickness (>= 1).
    pub elements: usize,
}

/// A layered cylinder with its axis along +z, base at z = `base_z`.
#[derive(serde::Serialize, serde::Deserialize, Clone, Debug, PartialEq)]
pub struct CylinderSpec {
    /// Radius [m].
    pub radius: f64,
    /// Elevation of the bottom face [m].
    pub base_z: f64,
    /// Cells along each side of the square core (circumferential cells = 4 x this).
    pub core_divisions: usize,
    /// Cells across the ring, core edge to the outer surface.
    pub ring_divisions: usize,
    /// Half-side of the square core over the radius [-] (0.2-0.6; 0.45 is a good default).
    pub core_fraction: f64,
    /// Layers bottom-up.
    pub layers: Vec<LayerSpec>,
}

impl HexMesh {
    /// A box `[origin, origin + size]` with `n = [nx, ny, nz]` zones, all of material
    /// `material`. Face sets: `xmin xmax ymin ymax zmin zmax`, and `bottom` = zmin, `top` = zmax.
    pub fn boxed(origin: Vec3, size: Vec3, n: [usize; 3], material: usize) -> ContinuumResult<HexMesh> {
        if n.contains(&0) || size.iter().any(|&s| !(s > 0.0 && s.is_finite())) {
            return Err(ContinuumError::InvalidMesh(format!(
                "box needs positive sizes and divisions, got size {size:?} and n {n:?}"
            )));
        }
        let [nx, ny, nz] = n;
        let id = |i: usize, j: usize, k: usize| (i + (nx + 1) * (j + (ny + 1) * k)) as u32;
        let mut mesh = HexMesh::default();
        for k in 0..=nz {
            for j in 0..=ny {
                for i in 0..=nx {
                    let f = Vec3::new(i as f64 / nx as f64, j as f64 / ny as f64, k as f64 / nz as f64);
                    mesh.nodes.push(origin + size.component_mul(&f));
                }
            }
        }
        let mut sets: BTreeMap<String, Vec<(u32, u8)>> = BTreeMap::new();
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let z = mesh.zones.len() as u32;
                    mesh.zones.push([
                        id(i, j, k),
                        id(i + 1, j, k),
                        id(i + 1, j + 1, k),
                        id(i, j + 1, k),
                        id(i, j, k + 1),
                        id(i + 1, j, k + 1),
                        id(i + 1, j + 1, k + 1),
                        id(i, j + 1, k + 1),
                    ]);
                    mesh.zone_material.push(material);
                    let mut add = |name: &str, f: u8| sets.entry(name.into()).or_default().push((z, f));
                    if k == 0 {
                        add("zmin", 0);
                        add("bottom", 0);
                    }
                    if k == nz - 1 {
                        add("zmax", 1);
                        add("top", 1);
                    }
                    if j == 0 {
                        add("ymin", 2);
                    }
                    if i == nx - 1 {
                        add("xmax", 3);
                    }
                    if j == ny - 1 {
                        add("ymax", 4);
                    }
                    if i == 0 {
                        add("xmin", 5);
                    }
                }
            }
        }
        mesh.face_sets = sets;
        Ok(mesh)
    }

    /// A cylinder of stacked layers on an O-grid cross-section. Face sets: `bottom`, `top`,
    /// `side`, `side_<layer>`, `top_<layer>` (upper face of each layer, normal +z) and
    /// `interface_<below>_<above>` (same faces as `top_<below>` for inner layers).
    pub fn cylinder(spec: &CylinderSpec) -> ContinuumResult<HexMesh> {
        let n = spec.core_divisions;
        let nr = spec.ring_divisions;
        if n == 0 || nr == 0 || !(spec.radius > 0.0) || !(0.1..=0.7).contains(&spec.core_fraction) {
            return Err(ContinuumError::InvalidMesh(format!(
                "cylinder needs radius > 0, core and ring divisions >= 1 and core_fraction in [0.1, 0.7]; got {spec:?}"
            )));
        }
        if spec.layers.is_empty() {
            return Err(ContinuumError::InvalidMesh("cylinder needs at least one layer".into()));
        }
        for l in &spec.layers {
            if l.elements == 0 || !(l.thickness > 0.0 && l.thickness.is_finite()) {
                return Err(ContinuumError::InvalidMesh(format!(
                    "layer `{}` needs thickness > 0 and elements >= 1, got {} m and {}",
                    l.name, l.thickness, l.elements
                )));
            }
        }
        let (pts, quads, outer) = o_grid(spec.radius, spec.core_fraction * spec.radius, n, nr);
        let n2 = pts.len();
        // Elevations of the node levels, and the layer of each element level.
        let mut levels = vec![spec.base_z];
        let mut level_layer = Vec::new();
        for (li, l) in spec.layers.iter().enumerate() {
            let z0 = *levels.last().unwrap_or(&spec.base_z);
            for e in 1..=l.elements {
                levels.push(z0 + l.thickness * e as f64 / l.elements as f64);
                level_layer.push(li);
            }
        }
        let mut mesh = HexMesh::default();
        for &z in &levels {
            for p in &pts {
                mesh.nodes.push(Vec3::new(p[0], p[1], z));
            }
        }
        let mut sets: BTreeMap<String, Vec<(u32, u8)>> = BTreeMap::new();
        let nlev = level_layer.len();
        for (e, &li) in level_layer.iter().enumerate() {
            let layer = &spec.layers[li];
            let last_of_layer = e + 1 == nlev || level_layer[e + 1] != li;
            for (qi, q) in quads.iter().enumerate() {
                let z = mesh.zones.len() as u32;
                let b = (e * n2) as u32;
                let t = ((e + 1) * n2) as u32;
                mesh.zones.push([q[0] + b, q[1] + b, q[2] + b, q[3] + b, q[0] + t, q[1] + t, q[2] + t, q[3] + t]);
                mesh.zone_material.push(layer.material);
                let mut add = |name: String, f: u8| sets.entry(name).or_default().push((z, f));
                if e == 0 {
                    add("bottom".into(), 0);
                }
                if e + 1 == nlev {
                    add("top".into(), 1);
                }
                if last_of_layer {
                    add(format!("top_{}", layer.name), 1);
                    if e + 1 < nlev {
                        let above = &spec.layers[level_layer[e + 1]].name;
                        add(format!("interface_{}_{}", layer.name, above), 1);
                    }
                }
                if outer[qi] {
                    add("side".into(), 3);
                    add(format!("side_{}", layer.name), 3);
                }
            }
        }
        mesh.face_sets = sets;
        Ok(mesh)
    }
}

/// O-grid cross-section: points, counter-clockwise quads, and whether each quad's edge
/// (local 1 -> 2) lies on the outer circle.
fn o_grid(radius: f64, half: f64, n: usize, nr: usize) -> (Vec<[f64; 2]>, Vec<[u32; 4]>, Vec<bool>) {
    let mut pts = Vec::new();
    let core = |i: usize, j: usize| (i + (n + 1) * j) as u32;
    for j in 0..=n {
        for i in 0..=n {
            pts.push([-half + 2.0 * half * i as f64 / n as f64, -half + 2.0 * half * j as f64 / n as f64]);
        }
    }
    let mut quads = Vec::new();
    let mut outer = Vec::new();
    for j in 0..n {
        for i in 0..n {
            quads.push([core(i, j), core(i + 1, j), core(i + 1, j + 1), core(i, j + 1)]);
            outer.push(false);
        }
    }
    // Core perimeter counter-clockwise from the corner (+half, -half).
    let mut perim = Vec::with_capacity(4 * n);
    for j in 0..n {
        perim.push(core(n, j));
    }
    for i in (1..=n).rev() {
        perim.push(core(i, n));
    }
    for j in (1..=n).rev() {
        perim.push(core(0, j));
    }
    for i in 0..n {
        perim.push(core(i, 0));
    }
    let np = perim.len();
    // ring[m][k]: node ids of ring level m (m = 0 is the core perimeter).
    let mut ring = vec![perim.clone()];
    for m in 1..=nr {
        let f = m as f64 / nr as f64;
        let mut lvl = Vec::with_capacity(np);
        for (k, &pid) in perim.iter().enumerate() {
            let th = -std::f64::consts::FRAC_PI_4 + 2.0 * std::f64::consts::PI * k as f64 / np as f64;
            let p = pts[pid as usize];
            let c = [radius * th.cos(), radius * th.sin()];
            lvl.push(pts.len() as u32);
            pts.push([p[0] + f * (c[0] - p[0]), p[1] + f * (c[1] - p[1])]);
        }
        ring.push(lvl);
    }
    for m in 0..nr {
        for k in 0..np {
            let k1 = (k + 1) % np;
            quads.push([ring[m][k], ring[m + 1][k], ring[m + 1][k1], ring[m][k1]]);
            outer.push(m + 1 == nr);
        }
    }
    (pts, quads, outer)
}
