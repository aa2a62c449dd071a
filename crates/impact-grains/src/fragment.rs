//! Breakable grains as bonded rigid fragments: a grain's member spheres cut into slabs across
//! its long axis, each slab a rigid clump, and the member pairs across slabs that a parallel
//! bond joins.
//!
//! Why fragments and not free bonded spheres: a bonded cluster of free members steps at the
//! lightest member's `sqrt(m / k)` on its bonds and linear parts, and each member is a body to
//! integrate. On the paper sample 2-5 fragments a grain step at 2-3 times the free members'
//! step and cost 0.11-0.31 of them per simulated second (docs/grains.md, Fragments), and a
//! grain can still break (its fragments' bonds) and deform (the bonds' compliance). With as
//! many fragments as members it is the bonded cluster again.

use impact_dem::rigid::{ClumpTemplate, MassProperties, UnionGrid, union_of_spheres_properties};
use nalgebra::Vector3;

use crate::error::GrainError;
use crate::fill::SphereFill;
use crate::template::count_pieces;

/// A grain as rigid fragments to bond.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct FragmentedGrain {
    /// Each fragment's clump: its members in the grain's frame (the fill's), mass properties of
    /// the union of its spheres at the density that gives the fragments together the grain's
    /// mass (regions two fragments' spheres share count in both).
    pub fragments: Vec<ClumpTemplate>,
    /// Each fragment's members, indices into the fill, ascending.
    pub members: Vec<Vec<usize>>,
    /// Bonded member pairs across fragments, as positions in the fragment-major member order
    /// (fragment 0's members, then fragment 1's, ...: the order in which they are placed),
    /// the lower position first, in lexicographic order.
    pub bonds: Vec<[u32; 2]>,
    /// Number of connected pieces of the fragments' bond graph (1 for a sound grain) [-].
    pub pieces: usize,
}

/// Cuts the fill of a grain (mass properties `props` of its solid, same frame as `fill`) into
/// `count` fragments: members sorted along the grain's long axis (the principal axis of least
/// inertia), cut where the running sum of their sphere volumes passes each `k / count` of the
/// whole, so slabs hold similar volumes; members whose surfaces are at most `gap` [m] apart and
/// lie in different fragments are bonded.
pub fn fragment_grain(
    props: &MassProperties,
    fill: &SphereFill,
    count: usize,
    gap: f64,
    grid: UnionGrid,
) -> Result<FragmentedGrain, GrainError> {
    let n = fill.centres.len();
    if count == 0 || count > n {
        return Err(GrainError::Invalid {
            what: "fragments",
            message: format!("must be 1 to the grain's {n} member spheres, got {count}"),
        });
    }
    if !(gap.is_finite() && gap >= 0.0) {
        return Err(GrainError::Invalid { what: "bond gap", message: format!("must be finite and >= 0, got {gap}") });
    }
    let group = slabs(props, fill, count)?;
    let members: Vec<Vec<usize>> = (0..count).map(|f| (0..n).filter(|&k| group[k] == f).collect()).collect();
    let mut unit = Vec::with_capacity(count);
    for m in &members {
        let centres: Vec<Vector3<f64>> = m.iter().map(|&k| fill.centres[k]).collect();
        let radii: Vec<f64> = m.iter().map(|&k| fill.radii[k]).collect();
        let p = union_of_spheres_properties(&centres, &radii, 1.0, grid)?;
        unit.push((centres, radii, p));
    }
    let density = props.mass / unit.iter().map(|(_, _, p)| p.volume).sum::<f64>();
    let mut fragments = Vec::with_capacity(count);
    for (centres, radii, p) in unit {
        let scaled = MassProperties { mass: p.mass * density, inertia: p.inertia * density, ..p };
        fragments.push(ClumpTemplate::with_properties(&centres, &radii, scaled)?);
    }
    // Fill index -> position in the fragment-major order.
    let mut position = vec![0u32; n];
    for (k, &f) in members.iter().flatten().enumerate() {
        position[f] = k as u32;
    }
    let mut bonds = Vec::new();
    let mut links = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            let reach = fill.radii[i] + fill.radii[j] + gap;
            if group[i] != group[j] && (fill.centres[i] - fill.centres[j]).norm() <= reach {
                let (a, b) = (position[i].min(position[j]), position[i].max(position[j]));
                bonds.push([a, b]);
                links.push([group[i] as u32, group[j] as u32]);
            }
        }
    }
    bonds.sort_unstable();
    Ok(FragmentedGrain { fragments, members, bonds, pieces: count_pieces(count, &links) })
}

/// The fragment of each member: sorted by (position along the long axis, index), cut by the
/// running sphere volume at `k / count`; a cut that would leave a fragment empty falls back to
/// equal member counts.
fn slabs(props: &MassProperties, fill: &SphereFill, count: usize) -> Result<Vec<usize>, GrainError> {
    let n = fill.centres.len();
    let axis = props.principal()?.axes * Vector3::x();
    let along: Vec<f64> = fill.centres.iter().map(|c| axis.dot(&(c - props.centroid))).collect();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| along[a].total_cmp(&along[b]).then(a.cmp(&b)));
    let volume = |k: usize| fill.radii[k].powi(3);
    let total: f64 = order.iter().map(|&k| volume(k)).sum();
    let mut group = vec![0usize; n];
    let mut running = 0.0;
    for &k in &order {
        let mid = running + 0.5 * volume(k);
        group[k] = ((mid / total * count as f64) as usize).min(count - 1);
        running += volume(k);
    }
    let mut sizes = vec![0usize; count];
    for &g in &group {
        sizes[g] += 1;
    }
    if sizes.contains(&0) {
        for (rank, &k) in order.iter().enumerate() {
            group[k] = rank * count / n;
        }
    }
    Ok(group)
}
