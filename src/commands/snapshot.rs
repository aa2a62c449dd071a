//! `snapshot`: the model state now into `/snapshots/<k>/` (positions, radii, velocities,
//! contact network, broken bonds, zones and their stresses) and the XDMF sidecar rewritten so
//! ParaView sees every one.

use super::model::flush;
use crate::output::snapshot::{SnapshotData, ZoneSnapshot};
use crate::output::xdmf;
use crate::session::Session;
use impact_dem::BodyId;
use impact_lang::{Args, CommandSpec, Interpreter, Registry, RuntimeError};

type Interp = Interpreter<Session>;

pub(super) fn register(r: &mut Registry<Session>) {
    r.add_command(CommandSpec {
        path: "snapshot",
        doc: "Write the state now to /snapshots/K/ (K = 1, 2, ...) and the XDMF sidecar (RESULTS.xdmf) \
              for ParaView: spheres, contacts, broken bonds and, with zones, the zones' mesh and stresses. Contact forces are the engine's: normal and shear spring force of every touching pair between particles.",
        args: vec![],
        run: snapshot,
    });
}

fn snapshot(it: &mut Interp, _: &Args) -> Result<(), RuntimeError> {
    write_snapshot(it)?;
    flush(it, "running")
}

/// Writes the next snapshot of the session's state and rewrites the sidecar; nothing without a
/// results file.
pub(crate) fn write_snapshot(it: &mut Interp) -> Result<(), RuntimeError> {
    let s = &mut it.host;
    if s.results.is_none() {
        return Ok(());
    }
    let w = &s.world;
    // Every sphere takes part; a rigid body's members are one particle (no inner contacts).
    let n = w.sphere_count();
    let mut particle: Vec<Option<u32>> = (0..n as u32).map(Some).collect();
    for b in 0..w.body_count() {
        if let Some(link) = w.body_link(BodyId(b as u32)) {
            for &m in &link.members {
                particle[m as usize] = Some(n as u32 + b as u32);
            }
        }
    }
    s.drops.survey.run(w, &particle);
    let k = s.snapshots.len() + 1;
    let broken = broken_bond_points(w);
    let zones = s.zones.as_ref().and_then(|z| z.body.as_ref()).map(zone_snapshot).transpose()?;
    let data = SnapshotData {
        time: w.time(),
        step: w.step_count(),
        positions: w.positions(),
        radii: w.radii(),
        velocities: w.velocities(),
        contacts: &s.drops.survey.contacts,
        broken_bonds: &broken,
        zones: zones.as_ref(),
    };
    let out = s.results.as_mut().expect("checked above");
    let info = out.write_snapshot(k, &data).map_err(|e| RuntimeError::new("impact::output::write", e.to_string()))?;
    s.snapshots.push(info);
    let path = out.path().to_path_buf();
    xdmf::write(&path, &s.snapshots).map_err(|e| {
        RuntimeError::new("impact::output::write", format!("cannot write {}: {e}", xdmf::sidecar_path(&path).display()))
    })?;
    Ok(())
}

/// Where each broken bond is now [m]: the point `/bonds/breaks` gives at its breakage (the middle
/// of the gap or overlap on the line of centres), taken on the two spheres as they are now, so
/// that it moves with the pieces.
fn broken_bond_points(w: &impact_dem::World) -> Vec<impact_dem::Vec3> {
    let (p, r) = (w.positions(), w.radii());
    let bonds = w.bonds();
    (0..bonds.len())
        .filter(|&b| bonds.states[b].broken)
        .map(|b| {
            let [i, j] = bonds.pairs[b].map(|x| x as usize);
            let d = p[j] - p[i];
            let dist = d.norm();
            if dist == 0.0 {
                return p[i];
            }
            let gap = dist - r[i] - r[j];
            p[i] + d * ((r[i] + 0.5 * gap) / dist)
        })
        .collect()
}

/// The zones' mesh, stresses and layers now.
fn zone_snapshot(body: &crate::zones::ZoneBody) -> Result<ZoneSnapshot, RuntimeError> {
    let m = &body.model;
    let n = m.zone_count();
    let fail = crate::zones::zone_error;
    let mut z = ZoneSnapshot {
        nodes: m.positions().to_vec(),
        hexahedra: Vec::with_capacity(n),
        stress: Vec::with_capacity(n),
        layer: vec![0; n],
        layers: body.layer_zones.keys().cloned().collect(),
    };
    for zone in 0..n {
        z.hexahedra.push(m.zone_nodes(zone).map_err(fail)?);
        let [xx, yy, zz, xy, yz, zx] = m.zone_stress(zone).map_err(fail)?.0;
        z.stress.push([xx, xy, zx, xy, yy, yz, zx, yz, zz]);
    }
    for (k, zones) in body.layer_zones.values().enumerate() {
        for &zone in zones {
            z.layer[zone] = k as u32;
        }
    }
    Ok(z)
}
