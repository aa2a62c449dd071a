//! Reading STL (ASCII and binary) and Wavefront OBJ into welded triangle soups, with errors
//! that name the file, the line (or binary facet) and the problem.

use nalgebra::Vector3;
use std::collections::BTreeMap;
use std::path::Path;
use thiserror::Error;

use super::topology::TopologyError;

/// A failure reading or checking a mesh.
#[derive(Debug, Error)]
pub enum MeshError {
    /// The file could not be read.
    #[error("{file}: cannot read mesh: {source}")]
    Io {
        /// File name.
        file: String,
        /// Underlying error.
        source: std::io::Error,
    },
    /// The extension is neither .stl nor .obj.
    #[error("{file}: unknown mesh format (expected a .stl or .obj file)")]
    UnknownFormat {
        /// File name.
        file: String,
    },
    /// A malformed line (bad keyword, bad or missing number).
    #[error("{file}:{line}: {message}")]
    Syntax {
        /// File name.
        file: String,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A face refers to a vertex that does not exist.
    #[error("{file}:{line}: vertex index {index} out of range ({count} vertices defined so far)")]
    IndexOutOfRange {
        /// File name.
        file: String,
        /// 1-based line number.
        line: usize,
        /// The index as written.
        index: i64,
        /// Vertices defined when the face was read.
        count: usize,
    },
    /// A face with repeated or collinear vertices (zero area).
    #[error("{file}:{location}: degenerate face (zero area)")]
    DegenerateFace {
        /// File name.
        file: String,
        /// The line number, `facet N` (binary STL) or `triangle N` (in-memory meshes).
        location: String,
    },
    /// A binary STL whose size does not match its facet count (and that is not ASCII).
    #[error("{file}: not a valid STL: {message}")]
    BadStl {
        /// File name.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// No triangles at all.
    #[error("{file}: mesh has no triangles")]
    Empty {
        /// File name.
        file: String,
    },
    /// The mesh is not a closed, consistently oriented 2-manifold (needed for volumes).
    #[error("{file}: {source}")]
    Topology {
        /// File name.
        file: String,
        /// Which edge is bad.
        source: TopologyError,
    },
    /// The enclosed volume is not positive (faces oriented inward, or a flat mesh).
    #[error(
        "{file}: enclosed volume is {volume:e} (faces must be oriented outward, counter-clockwise seen from outside)"
    )]
    NonPositiveVolume {
        /// File name.
        file: String,
        /// Signed volume [m^3 in mesh units].
        volume: f64,
    },
}

/// A triangle soup with, for each triangle, where it came from (for error messages).
#[derive(serde::Serialize, serde::Deserialize)]
pub(crate) struct Soup {
    pub vertices: Vec<Vector3<f64>>,
    pub triangles: Vec<[u32; 3]>,
    pub origins: Vec<String>,
}

/// Read a mesh file, choosing the format by extension (.stl / .obj, any case).
pub(crate) fn read_soup(path: &Path) -> Result<Soup, MeshError> {
    let file = path.display().to_string();
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let bytes = std::fs::read(path).map_err(|source| MeshError::Io { file: file.clone(), source })?;
    match ext.as_deref() {
        Some("stl") => parse_stl(&bytes, &file),
        Some("obj") => parse_obj(&bytes, &file),
        _ => Err(MeshError::UnknownFormat { file }),
    }
}

/// Text without a leading UTF-8 byte-order mark (some Windows exporters write one).
fn strip_bom(bytes: &[u8]) -> &[u8] {
    bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes)
}

fn syntax(file: &str, line: usize, message: impl Into<String>) -> MeshError {
    MeshError::Syntax { file: file.to_string(), line, message: message.into() }
}

fn number(file: &str, line: usize, tok: Option<&str>, what: &str) -> Result<f64, MeshError> {
    let tok = tok.ok_or_else(|| syntax(file, line, format!("missing {what}")))?;
    match tok.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(_) => Err(syntax(file, line, format!("{what} `{tok}` is not finite"))),
        Err(_) => Err(syntax(file, line, format!("bad number `{tok}` for {what}"))),
    }
}

/// Parse STL bytes: binary when the size matches the facet count in the header, otherwise
/// ASCII when the text starts with `solid`.
pub(crate) fn parse_stl(bytes: &[u8], file: &str) -> Result<Soup, MeshError> {
    let binary_size = (bytes.len() >= 84)
        .then(|| 84 + 50 * u64::from(u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]])));
    let starts_solid = {
        let text = strip_bom(bytes);
        let t = text.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(text.len());
        text[t..].starts_with(b"solid")
    };
    match binary_size {
        Some(n) if n == bytes.len() as u64 => parse_binary_stl(bytes, file),
        _ if starts_solid => parse_ascii_stl(bytes, file),
        Some(n) if n < bytes.len() as u64 => parse_binary_stl(bytes, file),
        Some(n) => Err(MeshError::BadStl {
            file: file.into(),
            message: format!("binary header promises {} bytes but the file has {}", n, bytes.len()),
        }),
        None => Err(MeshError::BadStl {
            file: file.into(),
            message: format!("{} bytes: too short for binary STL and no `solid` keyword", bytes.len()),
        }),
    }
}

fn parse_binary_stl(bytes: &[u8], file: &str) -> Result<Soup, MeshError> {
    let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
    let mut raw = Vec::with_capacity(n * 3);
    let mut origins = Vec::with_capacity(n);
    let f32_at = |o: usize| f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
    for i in 0..n {
        let base = 84 + 50 * i + 12; // skip the stored normal: it is recomputed
        for v in 0..3 {
            let o = base + 12 * v;
            let p = Vector3::new(f32_at(o) as f64, f32_at(o + 4) as f64, f32_at(o + 8) as f64);
            if !p.iter().all(|x| x.is_finite()) {
                return Err(MeshError::BadStl {
                    file: file.into(),
                    message: format!("facet {}: vertex {} is not finite", i + 1, v + 1),
                });
            }
            raw.push(p);
        }
        origins.push(format!("facet {}", i + 1));
    }
    soup_from_raw(raw, origins, file)
}

fn parse_ascii_stl(bytes: &[u8], file: &str) -> Result<Soup, MeshError> {
    let text = String::from_utf8_lossy(strip_bom(bytes));
    let mut raw = Vec::new();
    let mut origins = Vec::new();
    let mut in_facet: Option<usize> = None; // line of the open `facet`
    let mut loop_vertices = 0usize;
    let mut ended = false;
    for (k, line) in text.lines().enumerate() {
        let ln = k + 1;
        let mut tok = line.split_whitespace();
        let Some(key) = tok.next() else { continue };
        if ended {
            if key == "solid" {
                ended = false; // several solids in one file
                continue;
            }
            return Err(syntax(file, ln, format!("`{key}` after `endsolid`")));
        }
        match key {
            "solid" if ln == 1 || raw.is_empty() && in_facet.is_none() => {}
            "facet" => {
                if in_facet.is_some() {
                    return Err(syntax(file, ln, "`facet` inside a facet (missing `endfacet`)"));
                }
                if tok.next() != Some("normal") {
                    return Err(syntax(file, ln, "expected `facet normal nx ny nz`"));
                }
                // The stored normal is recomputed from the vertices; exporters write `nan`
                // for slivers, so only its presence is checked.
                if tok.by_ref().take(3).count() != 3 {
                    return Err(syntax(file, ln, "expected `facet normal nx ny nz`"));
                }
                in_facet = Some(ln);
                loop_vertices = 0;
            }
            "outer" | "endloop" if in_facet.is_some() => {}
            "vertex" => {
                if in_facet.is_none() {
                    return Err(syntax(file, ln, "`vertex` outside a facet"));
                }
                if loop_vertices == 3 {
                    return Err(syntax(file, ln, "more than 3 vertices in a facet"));
                }
                let x = number(file, ln, tok.next(), "vertex x")?;
                let y = number(file, ln, tok.next(), "vertex y")?;
                let z = number(file, ln, tok.next(), "vertex z")?;
                raw.push(Vector3::new(x, y, z));
                loop_vertices += 1;
            }
            "endfacet" => {
                let Some(start) = in_facet else {
                    return Err(syntax(file, ln, "`endfacet` without `facet`"));
                };
                if loop_vertices != 3 {
                    return Err(syntax(file, ln, format!("facet has {loop_vertices} vertices, expected 3")));
                }
                origins.push(format!("{start}"));
                in_facet = None;
            }
            "endsolid" => {
                if in_facet.is_some() {
                    return Err(syntax(file, ln, "`endsolid` inside a facet"));
                }
                ended = true;
            }
            other => return Err(syntax(file, ln, format!("unexpected `{other}`"))),
        }
    }
    if let Some(start) = in_facet {
        return Err(syntax(file, start, "facet not closed by `endfacet`"));
    }
    soup_from_raw(raw, origins, file)
}

/// Weld a soup of 3 vertices per triangle.
fn soup_from_raw(raw: Vec<Vector3<f64>>, origins: Vec<String>, file: &str) -> Result<Soup, MeshError> {
    let (vertices, map) = weld(&raw);
    let triangles = map.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    finish(Soup { vertices, triangles, origins }, file)
}

/// Parse Wavefront OBJ bytes: `v` and `f` lines (polygons fan-triangulated, negative indices,
/// `i`, `i/t`, `i//n`, `i/t/n` forms); other statements are ignored.
pub(crate) fn parse_obj(bytes: &[u8], file: &str) -> Result<Soup, MeshError> {
    let text = String::from_utf8_lossy(strip_bom(bytes));
    let mut raw: Vec<Vector3<f64>> = Vec::new();
    let mut triangles = Vec::new();
    let mut origins = Vec::new();
    let mut face: Vec<u32> = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let ln = k + 1;
        let line = line.split('#').next().unwrap_or("");
        let mut tok = line.split_whitespace();
        match tok.next() {
            Some("v") => {
                let x = number(file, ln, tok.next(), "vertex x")?;
                let y = number(file, ln, tok.next(), "vertex y")?;
                let z = number(file, ln, tok.next(), "vertex z")?;
                raw.push(Vector3::new(x, y, z));
            }
            Some("f") => {
                face.clear();
                for t in tok {
                    let idx = t.split('/').next().unwrap_or("");
                    let i: i64 = idx.parse().map_err(|_| syntax(file, ln, format!("bad vertex index `{t}`")))?;
                    let n = raw.len() as i64;
                    let resolved = if i > 0 { i - 1 } else { n + i };
                    if i == 0 || resolved < 0 || resolved >= n {
                        return Err(MeshError::IndexOutOfRange {
                            file: file.into(),
                            line: ln,
                            index: i,
                            count: raw.len(),
                        });
                    }
                    face.push(resolved as u32);
                }
                if face.len() < 3 {
                    return Err(syntax(file, ln, format!("face has {} vertices, needs 3", face.len())));
                }
                for j in 1..face.len() - 1 {
                    triangles.push([face[0], face[j], face[j + 1]]);
                    origins.push(format!("{ln}"));
                }
            }
            _ => {}
        }
    }
    let (vertices, map) = weld(&raw);
    for t in &mut triangles {
        for v in t.iter_mut() {
            *v = map[*v as usize];
        }
    }
    finish(Soup { vertices, triangles, origins }, file)
}

/// Reject empty meshes and zero-area faces. `origins` holds the line (or `facet N`).
fn finish(soup: Soup, file: &str) -> Result<Soup, MeshError> {
    if soup.triangles.is_empty() {
        return Err(MeshError::Empty { file: file.into() });
    }
    for (t, o) in soup.triangles.iter().zip(&soup.origins) {
        if is_degenerate(&soup.vertices, t) {
            return Err(MeshError::DegenerateFace { file: file.into(), location: o.clone() });
        }
    }
    Ok(soup)
}

/// Zero area: repeated indices or |ab x ac| below 1e-12 of the longest edge squared.
pub(crate) fn is_degenerate(v: &[Vector3<f64>], t: &[u32; 3]) -> bool {
    let [a, b, c] = t.map(|i| v[i as usize]);
    if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
        return true;
    }
    let l2 = (b - a).norm_squared().max((c - b).norm_squared()).max((a - c).norm_squared());
    let area2 = (b - a).cross(&(c - a)).norm();
    area2.is_nan() || area2 <= 1e-12 * l2
}

/// Merge vertices closer than 1e-9 of the bounding-box diagonal; returns the unique vertices
/// (in order of first appearance) and the map from input to output index. Deterministic:
/// a BTreeMap over quantised cells, neighbours searched in fixed order.
pub(crate) fn weld(raw: &[Vector3<f64>]) -> (Vec<Vector3<f64>>, Vec<u32>) {
    let (mut lo, mut hi) = (Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY));
    for p in raw {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let diag = if raw.is_empty() { 0.0 } else { (hi - lo).norm() };
    let tol = (1e-9 * diag).max(f64::MIN_POSITIVE);
    let cell = |p: &Vector3<f64>| -> [i64; 3] {
        // Saturating float->int casts: huge coordinates land in the edge cells, still correct.
        [0, 1, 2].map(|k| ((p[k] - lo[k]) / (2.0 * tol)).floor() as i64)
    };
    let mut grid: BTreeMap<[i64; 3], Vec<u32>> = BTreeMap::new();
    let mut unique: Vec<Vector3<f64>> = Vec::new();
    let mut map = Vec::with_capacity(raw.len());
    for p in raw {
        let c = cell(p);
        let mut found = None;
        'search: for dx in -1i64..=1 {
            for dy in -1i64..=1 {
                for dz in -1i64..=1 {
                    let key = [c[0].saturating_add(dx), c[1].saturating_add(dy), c[2].saturating_add(dz)];
                    if let Some(list) = grid.get(&key) {
                        for &u in list {
                            if (unique[u as usize] - p).norm() <= tol {
                                found = Some(u);
                                break 'search;
                            }
                        }
                    }
                }
            }
        }
        let id = found.unwrap_or_else(|| {
            unique.push(*p);
            let id = (unique.len() - 1) as u32;
            grid.entry(c).or_default().push(id);
            id
        });
        map.push(id);
    }
    (unique, map)
}
