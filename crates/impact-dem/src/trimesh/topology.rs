//! Edge structure of a triangle mesh: undirected edge ids per triangle and the closed /
//! manifold / consistently-oriented check that volume integrals need.

use nalgebra::Vector3;
use thiserror::Error;

/// What is wrong with an edge, naming its vertices (0-based indices and positions).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TopologyError {
    /// An edge used by one triangle only: the mesh has a hole.
    #[error("open edge {a}-{b} ({pa:?} to {pb:?}) belongs only to triangle {triangle}")]
    OpenEdge {
        /// First vertex index.
        a: u32,
        /// Second vertex index.
        b: u32,
        /// Position of `a`.
        pa: [f64; 3],
        /// Position of `b`.
        pb: [f64; 3],
        /// The one triangle.
        triangle: u32,
    },
    /// An edge shared by more than two triangles.
    #[error("non-manifold edge {a}-{b} ({pa:?} to {pb:?}) shared by {count} triangles")]
    NonManifoldEdge {
        /// First vertex index.
        a: u32,
        /// Second vertex index.
        b: u32,
        /// Position of `a`.
        pa: [f64; 3],
        /// Position of `b`.
        pb: [f64; 3],
        /// How many triangles use it.
        count: usize,
    },
    /// Two triangles traverse their shared edge in the same direction (one is flipped).
    #[error("inconsistent orientation at edge {a}-{b} ({pa:?} to {pb:?}): triangles {t1} and {t2} both run {a}->{b}")]
    InconsistentOrientation {
        /// First vertex index.
        a: u32,
        /// Second vertex index.
        b: u32,
        /// Position of `a`.
        pa: [f64; 3],
        /// Position of `b`.
        pb: [f64; 3],
        /// First triangle.
        t1: u32,
        /// Second triangle.
        t2: u32,
    },
}

/// One directed edge use: (min vertex, max vertex, forward = runs min->max, triangle, slot).
type EdgeUse = (u32, u32, bool, u32, u8);

/// Sorted directed edge uses of all triangles.
fn edge_uses(triangles: &[[u32; 3]]) -> Vec<EdgeUse> {
    let mut uses = Vec::with_capacity(triangles.len() * 3);
    for (t, tri) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            uses.push((a.min(b), a.max(b), a < b, t as u32, k as u8));
        }
    }
    uses.sort_unstable();
    uses
}

/// Undirected edge id of each triangle's edge k (vertices k, k+1), ids in sorted vertex-pair
/// order, and the number of edges.
pub(crate) fn triangle_edges(triangles: &[[u32; 3]]) -> (Vec<[u32; 3]>, usize) {
    let uses = edge_uses(triangles);
    let mut ids = vec![[0u32; 3]; triangles.len()];
    let mut next = 0u32;
    let mut i = 0;
    while i < uses.len() {
        let mut j = i;
        while j < uses.len() && (uses[j].0, uses[j].1) == (uses[i].0, uses[i].1) {
            ids[uses[j].3 as usize][uses[j].4 as usize] = next;
            j += 1;
        }
        next += 1;
        i = j;
    }
    (ids, next as usize)
}

/// Check that every edge is used by exactly two triangles running it in opposite directions
/// (closed, edge-manifold, consistently oriented). Reports the first bad edge in sorted
/// vertex-pair order. Vertex-manifoldness (two cones touching at a vertex) is not checked.
pub(crate) fn check_closed(vertices: &[Vector3<f64>], triangles: &[[u32; 3]]) -> Result<(), TopologyError> {
    let uses = edge_uses(triangles);
    let pos = |v: u32| {
        let p = vertices[v as usize];
        [p.x, p.y, p.z]
    };
    let mut i = 0;
    while i < uses.len() {
        let (a, b) = (uses[i].0, uses[i].1);
        let mut j = i;
        while j < uses.len() && (uses[j].0, uses[j].1) == (a, b) {
            j += 1;
        }
        let group = &uses[i..j];
        match group.len() {
            1 => {
                return Err(TopologyError::OpenEdge { a, b, pa: pos(a), pb: pos(b), triangle: group[0].3 });
            }
            2 if group[0].2 == group[1].2 => {
                let (a, b) = if group[0].2 { (a, b) } else { (b, a) };
                return Err(TopologyError::InconsistentOrientation {
                    a,
                    b,
                    pa: pos(a),
                    pb: pos(b),
                    t1: group[0].3,
                    t2: group[1].3,
                });
            }
            2 => {}
            n => {
                return Err(TopologyError::NonManifoldEdge { a, b, pa: pos(a), pb: pos(b), count: n });
            }
        }
        i = j;
    }
    Ok(())
}
