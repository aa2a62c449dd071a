//! 3-D convex hull by incremental insertion (points in input order), returning a closed,
//! outward-oriented triangle mesh. O(n^2): meant for the few hundred points of a grain.

use nalgebra::Vector3;

use crate::error::GrainError;

#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy)]
struct Face {
    v: [usize; 3],
    normal: Vector3<f64>,
    offset: f64,
    alive: bool,
}

impl Face {
    fn new(p: &[Vector3<f64>], v: [usize; 3]) -> Face {
        let n = (p[v[1]] - p[v[0]]).cross(&(p[v[2]] - p[v[0]]));
        let normal = n.try_normalize(0.0).unwrap_or_else(Vector3::zeros);
        Face { v, normal, offset: normal.dot(&p[v[0]]), alive: true }
    }
    fn height(&self, q: &Vector3<f64>) -> f64 {
        self.normal.dot(q) - self.offset
    }
}

/// Hull vertices [m] and outward triangles (indices into the vertices).
pub type HullMesh = (Vec<Vector3<f64>>, Vec<[u32; 3]>);

/// Convex hull of `points` [m]: `(vertices, triangles)` with only the hull vertices kept (in
/// input order) and counter-clockwise (outward) triangles. Points within `1e-10` of the
/// bounding-box size of a face are treated as on it (not added). Fails for fewer than four
/// points, non-finite points, or a flat set.
pub fn convex_hull(points: &[Vector3<f64>]) -> Result<HullMesh, GrainError> {
    if points.len() < 4 {
        return Err(GrainError::Hull(format!("{} points, need 4", points.len())));
    }
    if points.iter().any(|p| !p.iter().all(|x| x.is_finite())) {
        return Err(GrainError::Hull("a point is not finite".into()));
    }
    let (lo, hi) =
        points.iter().fold((Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY)), |(lo, hi), p| {
            (lo.inf(p), hi.sup(p))
        });
    let scale = (hi - lo).max();
    let eps = 1e-10 * scale;
    let seed = initial_tetrahedron(points, eps)?;
    let centre = seed.iter().map(|&i| points[i]).sum::<Vector3<f64>>() / 4.0;
    let mut faces: Vec<Face> = Vec::with_capacity(4 * points.len());
    for [a, b, c] in [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]] {
        let mut f = Face::new(points, [seed[a], seed[b], seed[c]]);
        if f.height(&centre) > 0.0 {
            f = Face::new(points, [seed[a], seed[c], seed[b]]);
        }
        faces.push(f);
    }
    let mut visible: Vec<usize> = Vec::new();
    let mut edges: Vec<(usize, usize)> = Vec::new();
    for (i, p) in points.iter().enumerate() {
        if seed.contains(&i) {
            continue;
        }
        visible.clear();
        visible.extend((0..faces.len()).filter(|&f| faces[f].alive && faces[f].height(p) > eps));
        if visible.is_empty() {
            continue;
        }
        // Horizon: directed edges of visible faces whose reverse is not on a visible face.
        edges.clear();
        for &f in &visible {
            let v = faces[f].v;
            edges.extend([(v[0], v[1]), (v[1], v[2]), (v[2], v[0])]);
        }
        edges.sort_unstable();
        for &f in &visible {
            faces[f].alive = false;
        }
        for k in 0..edges.len() {
            let (a, b) = edges[k];
            if edges.binary_search(&(b, a)).is_err() {
                faces.push(Face::new(points, [a, b, i]));
            }
        }
    }
    // Keep live faces; renumber their vertices in input order.
    let live: Vec<[usize; 3]> = faces.iter().filter(|f| f.alive).map(|f| f.v).collect();
    let mut used = vec![u32::MAX; points.len()];
    for t in &live {
        for &v in t {
            used[v] = 0;
        }
    }
    let mut vertices = Vec::new();
    for (i, u) in used.iter_mut().enumerate() {
        if *u == 0 {
            *u = vertices.len() as u32;
            vertices.push(points[i]);
        }
    }
    let triangles = live.iter().map(|t| t.map(|v| used[v])).collect();
    Ok((vertices, triangles))
}

/// Four affinely independent points (indices): extreme in x, farthest from it, farthest from
/// their line, farthest from their plane.
fn initial_tetrahedron(p: &[Vector3<f64>], eps: f64) -> Result<[usize; 4], GrainError> {
    let argmax = |f: &dyn Fn(&Vector3<f64>) -> f64| {
        let mut best = (0, f64::NEG_INFINITY);
        for (i, q) in p.iter().enumerate() {
            let v = f(q);
            if v > best.1 {
                best = (i, v);
            }
        }
        best
    };
    let (a, _) = argmax(&|q| -q.x);
    let (b, dab) = argmax(&|q| (q - p[a]).norm());
    let ab = p[b] - p[a];
    let (c, dc) = argmax(&|q| ab.cross(&(q - p[a])).norm() / ab.norm());
    let n = ab.cross(&(p[c] - p[a])).normalize();
    let (d, dd) = argmax(&|q| n.dot(&(q - p[a])).abs());
    if dab <= eps || dc <= eps || dd <= eps {
        return Err(GrainError::Hull("the points are (nearly) coplanar".into()));
    }
    Ok([a, b, c, d])
}
