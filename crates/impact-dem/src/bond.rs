//! The linear parallel bond (Potyondy & Cundall 2004; PFC's `linearpbond`): bond disc
//! geometry, incremental force/moment update, peak stresses, breakage and strain energy.
//!
//! Pure and allocation-free: the engine keeps one [`BondState`] per bonded contact and calls
//! [`update`] once per step with the pair's kinematics ([`update_shaped`] when it holds the
//! bond's [`BondShape`] and the centres' distance already). The bond acts in parallel with the
//! ordinary contact law (computed elsewhere); once broken it carries nothing and only the
//! contact law remains.
//!
//! Sign conventions (those of the 2004 paper and the impact paper's eq. 18):
//! - `normal` points from sphere 1 to sphere 2;
//! - the normal force `Fn` is positive in compression, so tension is `Fn < 0`;
//! - the shear force, twisting and bending moments are those acting on sphere 2; sphere 1
//!   receives the opposite (plus the lever-arm moments of the forces about each centre).
//!
//! [`BondSet`] keeps all bonds in flat arrays and updates them in parallel, deterministically.
//!
//! The contact plane turns without trigonometric calls (Rodrigues' formula for the tilt, the
//! rigid bodies' small-angle series for the twist): `update` is most of a bonded step.

use nalgebra::Vector3;
use std::f64::consts::PI;
use thiserror::Error;

/// A parallel-bond parameter that is out of range.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum BondError {
    /// A parameter that must be finite and positive (or non-negative) is not.
    #[error("parallel bond: {what} must be {rule}, got {value}")]
    OutOfRange {
        /// Which parameter.
        what: &'static str,
        /// The rule it breaks, in words.
        rule: &'static str,
        /// The offending value.
        value: f64,
    },
}

/// Parameters of a linear parallel bond.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct BondParams {
    /// Normal stiffness per unit area `kn_b` [Pa/m].
    pub normal_stiffness: f64,
    /// Shear stiffness per unit area `ks_b` [Pa/m].
    pub shear_stiffness: f64,
    /// Tensile strength `sigma_c` [Pa].
    pub tensile_strength: f64,
    /// Cohesion `c` of the shear strength `tau_c = c - sigma tan(phi)` [Pa].
    pub cohesion: f64,
    /// Friction angle `phi` of the shear strength [rad] (0 gives the 2004 fixed strength).
    pub friction_angle: f64,
    /// Radius multiplier `lambda`: bond radius `R_b = lambda min(R1, R2)` [-].
    pub radius_multiplier: f64,
    /// Moment-contribution factor `beta_m` in the peak stresses [-] (1 in the 2004 paper).
    pub moment_factor: f64,
}

impl BondParams {
    /// Validated parameters; `friction_angle` in [0, pi/2), `moment_factor` in [0, 1],
    /// stiffnesses, strengths and the radius multiplier finite and positive.
    pub fn new(
        normal_stiffness: f64,
        shear_stiffness: f64,
        tensile_strength: f64,
        cohesion: f64,
    ) -> Result<BondParams, BondError> {
        let p = BondParams {
            normal_stiffness,
            shear_stiffness,
            tensile_strength,
            cohesion,
            friction_angle: 0.0,
            radius_multiplier: 1.0,
            moment_factor: 1.0,
        };
        p.validate()?;
        Ok(p)
    }

    /// The impact paper's Table 2 ballast bond: `kn_b = ks_b = 4.84e8 kPa/m`, strengths
    /// `842e3 kPa` (normal and shear), `lambda = 0.5`, no friction angle, `beta_m = 1`.
    pub fn paper_table2() -> BondParams {
        BondParams {
            normal_stiffness: 4.84e11,
            shear_stiffness: 4.84e11,
            tensile_strength: 8.42e8,
            cohesion: 8.42e8,
            friction_angle: 0.0,
            radius_multiplier: 0.5,
            moment_factor: 1.0,
        }
    }

    /// Check every field (call after editing the public fields).
    pub fn validate(&self) -> Result<(), BondError> {
        let positive = [
            ("normal stiffness", self.normal_stiffness),
            ("shear stiffness", self.shear_stiffness),
            ("tensile strength", self.tensile_strength),
            ("cohesion", self.cohesion),
            ("radius multiplier", self.radius_multiplier),
        ];
        for (what, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(BondError::OutOfRange { what, rule: "finite and positive", value });
            }
        }
        let phi = self.friction_angle;
        if !(phi.is_finite() && (0.0..PI / 2.0).contains(&phi)) {
            return Err(BondError::OutOfRange { what: "friction angle", rule: "in [0, pi/2) rad", value: phi });
        }
        let b = self.moment_factor;
        if !(b.is_finite() && (0.0..=1.0).contains(&b)) {
            return Err(BondError::OutOfRange { what: "moment contribution factor", rule: "in [0, 1]", value: b });
        }
        Ok(())
    }

    /// Geometry of the bond disc between spheres of radii `r1`, `r2` [m].
    pub fn geometry(&self, r1: f64, r2: f64) -> BondGeometry {
        BondGeometry::new(self.radius_multiplier * r1.min(r2))
    }

    /// The four bond stiffnesses between spheres of radii `r1`, `r2` [m], for time-step
    /// estimates: they add to the contact stiffness of both spheres.
    pub fn stiffness(&self, r1: f64, r2: f64) -> BondStiffness {
        let g = self.geometry(r1, r2);
        BondStiffness {
            axial: self.normal_stiffness * g.area,
            shear: self.shear_stiffness * g.area,
            twist: self.shear_stiffness * g.polar_moment,
            bending: self.normal_stiffness * g.bending_moment,
        }
    }

    /// The bond's disc and stiffnesses between spheres of radii `r1`, `r2` [m] in one value,
    /// for an engine that holds them per bond (they change only with the radii).
    pub fn shape(&self, r1: f64, r2: f64) -> BondShape {
        BondShape { geometry: self.geometry(r1, r2), stiffness: self.stiffness(r1, r2) }
    }

    /// Shear strength `tau_c = c - sigma tan(phi)` at normal stress `sigma` [Pa] (tension
    /// positive) [Pa].
    pub fn shear_strength(&self, sigma: f64) -> f64 {
        // Without a friction angle (Table 2) the strength is the cohesion: no `tan` a step.
        if self.friction_angle == 0.0 {
            return self.cohesion;
        }
        self.cohesion - sigma * self.friction_angle.tan()
    }
}

/// Geometry of the circular bond cross-section.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct BondGeometry {
    /// Bond radius `R_b` [m].
    pub radius: f64,
    /// Area `A = pi R_b^2` [m^2].
    pub area: f64,
    /// Second moment about a diameter `I = pi R_b^4 / 4` [m^4].
    pub bending_moment: f64,
    /// Polar moment `J = pi R_b^4 / 2` [m^4].
    pub polar_moment: f64,
}

impl BondGeometry {
    /// The disc of radius `radius` [m].
    pub fn new(radius: f64) -> BondGeometry {
        let r2 = radius * radius;
        BondGeometry { radius, area: PI * r2, bending_moment: PI * r2 * r2 / 4.0, polar_moment: PI * r2 * r2 / 2.0 }
    }
}

/// The four stiffnesses of a bond.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct BondStiffness {
    /// Axial `kn_b A` [N/m].
    pub axial: f64,
    /// Shear `ks_b A` [N/m].
    pub shear: f64,
    /// Twisting `ks_b J` [N m/rad].
    pub twist: f64,
    /// Bending `kn_b I` [N m/rad].
    pub bending: f64,
}

/// A bond's disc and stiffnesses between its two spheres ([`BondParams::shape`]): what
/// [`update`] derives from the parameters and radii at every call, and [`update_shaped`] takes.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct BondShape {
    /// The disc (radius [m], area [m^2], second and polar moments [m^4]).
    pub geometry: BondGeometry,
    /// Axial and shear [N/m], twisting and bending [N m/rad] stiffnesses.
    pub stiffness: BondStiffness,
}

/// The stored loads of one parallel bond (the per-contact history the engine keeps).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct BondState {
    /// Normal force, positive in compression [N].
    pub normal_force: f64,
    /// Shear force on sphere 2, in the contact plane [N].
    pub shear_force: Vector3<f64>,
    /// Twisting moment on sphere 2 about `normal` [N m].
    pub twisting_moment: f64,
    /// Bending moment on sphere 2, in the contact plane [N m].
    pub bending_moment: Vector3<f64>,
    /// Contact normal at the last update (unit, sphere 1 -> 2) [-].
    pub normal: Vector3<f64>,
    /// True once the bond has broken; it then carries nothing.
    pub broken: bool,
}

impl BondState {
    /// An unloaded bond created when the contact normal is `normal` (normalised here; a zero
    /// vector is replaced by the first normal passed to [`update`]).
    pub fn new(normal: Vector3<f64>) -> BondState {
        let n = normal.try_normalize(0.0).unwrap_or_else(Vector3::zeros);
        BondState {
            normal_force: 0.0,
            shear_force: Vector3::zeros(),
            twisting_moment: 0.0,
            bending_moment: Vector3::zeros(),
            normal: n,
            broken: false,
        }
    }

    /// Bond strain energy (impact paper eq. 13; Potyondy & Cundall 2004) [J]:
    /// `Fn^2/(2 kn_b A) + |Fs|^2/(2 ks_b A) + Mt^2/(2 ks_b J) + |Mb|^2/(2 kn_b I)`.
    pub fn strain_energy(&self, params: &BondParams, geometry: &BondGeometry) -> f64 {
        if self.broken {
            return 0.0;
        }
        let (kn, ks, g) = (params.normal_stiffness, params.shear_stiffness, geometry);
        0.5 * (self.normal_force * self.normal_force / (kn * g.area)
            + self.shear_force.norm_squared() / (ks * g.area)
            + self.twisting_moment * self.twisting_moment / (ks * g.polar_moment)
            + self.bending_moment.norm_squared() / (kn * g.bending_moment))
    }

    /// Peak stresses at the bond periphery (impact paper eq. 18 with `beta_m`):
    /// `sigma = -Fn/A + beta_m |Mb| R_b / I` (tension positive),
    /// `tau = |Fs|/A + beta_m |Mt| R_b / J`.
    pub fn stresses(&self, params: &BondParams, geometry: &BondGeometry) -> BondStresses {
        let g = geometry;
        let b = params.moment_factor;
        BondStresses {
            tensile: -self.normal_force / g.area + b * self.bending_moment.norm() * g.radius / g.bending_moment,
            shear: self.shear_force.norm() / g.area + b * self.twisting_moment.abs() * g.radius / g.polar_moment,
        }
    }

    fn clear(&mut self) {
        self.normal_force = 0.0;
        self.shear_force = Vector3::zeros();
        self.twisting_moment = 0.0;
        self.bending_moment = Vector3::zeros();
    }
}

/// Peak stresses of a bond.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct BondStresses {
    /// Maximum normal stress, tension positive [Pa].
    pub tensile: f64,
    /// Maximum shear stress [Pa].
    pub shear: f64,
}

/// The current kinematics of a bonded pair over one step.
///
/// Centres are at time `t`; velocities are the mid-step (`t - dt/2` or `t + dt/2`) values of
/// the central-difference scheme, whichever the engine integrates with: the increments are
/// `velocity * dt`.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct PairKinematics {
    /// Centre of sphere 1 [m].
    pub centre1: Vector3<f64>,
    /// Centre of sphere 2 [m].
    pub centre2: Vector3<f64>,
    /// Radius of sphere 1 [m].
    pub radius1: f64,
    /// Radius of sphere 2 [m].
    pub radius2: f64,
    /// Velocity of sphere 1 [m/s].
    pub velocity1: Vector3<f64>,
    /// Velocity of sphere 2 [m/s].
    pub velocity2: Vector3<f64>,
    /// Angular velocity of sphere 1 [rad/s].
    pub angular_velocity1: Vector3<f64>,
    /// Angular velocity of sphere 2 [rad/s].
    pub angular_velocity2: Vector3<f64>,
    /// Time step [s].
    pub dt: f64,
}

impl PairKinematics {
    /// The contact point: on the line of centres (unit `normal` from sphere 1 to sphere 2,
    /// centres `distance` [m] apart), in the middle of the gap (or overlap) between the two
    /// surfaces [m].
    pub fn contact_point(&self, normal: &Vector3<f64>, distance: f64) -> Vector3<f64> {
        let gap = distance - self.radius1 - self.radius2;
        self.centre1 + normal * (self.radius1 + 0.5 * gap)
    }
}

/// Why a bond broke.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum BreakMode {
    /// `sigma >= sigma_c`.
    Tension,
    /// `tau >= tau_c = c - sigma tan(phi)` (tension not reached).
    Shear,
}

/// A bond breakage during an [`update`].
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct BondBreak {
    /// Tension or shear.
    pub mode: BreakMode,
    /// The stress that reached its strength (sigma for tension, tau for shear) [Pa].
    pub stress: f64,
    /// The strength it reached (sigma_c, or tau_c at the current sigma) [Pa].
    pub strength: f64,
    /// Bond strain energy released, lost from the bond store (breakage dissipation) [J].
    pub energy: f64,
    /// Contact point at breakage, world frame [m].
    pub position: Vector3<f64>,
}

/// Loads a bond applies to its two spheres this step.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct BondLoads {
    /// Force on sphere 1 [N].
    pub force1: Vector3<f64>,
    /// Moment on sphere 1 about its centre [N m].
    pub moment1: Vector3<f64>,
    /// Force on sphere 2 [N] (`-force1`).
    pub force2: Vector3<f64>,
    /// Moment on sphere 2 about its centre [N m].
    pub moment2: Vector3<f64>,
}

impl BondLoads {
    /// No load (broken bond).
    pub const ZERO: BondLoads = BondLoads {
        force1: Vector3::new(0.0, 0.0, 0.0),
        moment1: Vector3::new(0.0, 0.0, 0.0),
        force2: Vector3::new(0.0, 0.0, 0.0),
        moment2: Vector3::new(0.0, 0.0, 0.0),
    };
}

/// What one [`update`] produced.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct BondUpdate {
    /// Loads on the two spheres (zero if the bond is or just became broken).
    pub loads: BondLoads,
    /// The breakage, if the bond broke during this update.
    pub broken: Option<BondBreak>,
}

/// Advance one bond by one step.
///
/// (a) Rotates the stored shear force and bending moment into the new contact plane (the
/// minimal rotation taking the old normal to the new one, then the mean spin of the two
/// spheres about the new normal over `dt`), keeping their magnitudes; (b) adds
/// `dFn = kn_b A dUn`, `dFs = -ks_b A dUs`, `dMt = -ks_b J dTheta_t`, `dMb = -kn_b I dTheta_b`
/// from the relative motion at the contact point over `dt`; (c) evaluates the peak stresses;
/// (d) breaks in tension if `sigma >= sigma_c`, else in shear if `tau >= c - sigma tan(phi)`;
/// (e) returns the force and moment on each sphere, the forces at the contact point adding
/// their moments about each centre.
///
/// A broken bond, or a pair with coincident centres, returns zero loads and no event.
pub fn update(state: &mut BondState, params: &BondParams, kin: &PairKinematics) -> BondUpdate {
    let distance = (kin.centre2 - kin.centre1).norm();
    update_shaped(state, params, &params.shape(kin.radius1, kin.radius2), kin, distance)
}

/// [`update`] with the bond's `shape` (`params.shape(radius1, radius2)`) and the distance
/// between the centres `|centre2 - centre1|` [m] given: an engine holds the first per bond and
/// has the second from the bonded pair's linear part. The same operations as [`update`], so the
/// same bits.
pub fn update_shaped(
    state: &mut BondState,
    params: &BondParams,
    shape: &BondShape,
    kin: &PairKinematics,
    distance: f64,
) -> BondUpdate {
    const NONE: BondUpdate = BondUpdate { loads: BondLoads::ZERO, broken: None };
    if state.broken {
        return NONE;
    }
    // Coincident centres define no normal.
    if distance <= 0.0 {
        return NONE;
    }
    let n = (kin.centre2 - kin.centre1) / distance;
    let dt = kin.dt;
    rotate_into_plane(state, &n, &(kin.angular_velocity1 + kin.angular_velocity2), dt);

    let geometry = &shape.geometry;
    let xc = kin.contact_point(&n, distance);
    // Velocity of sphere 2's material point at the contact relative to sphere 1's.
    let v_rel = (kin.velocity2 + kin.angular_velocity2.cross(&(xc - kin.centre2)))
        - (kin.velocity1 + kin.angular_velocity1.cross(&(xc - kin.centre1)));
    let vn = v_rel.dot(&n);
    let d_un = -vn * dt; // approach: positive in compression
    let d_us = (v_rel - n * vn) * dt;
    let w_rel = kin.angular_velocity2 - kin.angular_velocity1;
    let wt = w_rel.dot(&n);
    let d_theta_t = wt * dt;
    let d_theta_b = (w_rel - n * wt) * dt;

    let k = shape.stiffness;
    state.normal_force += k.axial * d_un;
    state.shear_force -= d_us * k.shear;
    state.twisting_moment -= k.twist * d_theta_t;
    state.bending_moment -= d_theta_b * k.bending;

    let s = state.stresses(params, geometry);
    let event = if s.tensile >= params.tensile_strength {
        Some((BreakMode::Tension, s.tensile, params.tensile_strength))
    } else {
        let tau_c = params.shear_strength(s.tensile);
        (s.shear >= tau_c).then_some((BreakMode::Shear, s.shear, tau_c))
    };
    if let Some((mode, stress, strength)) = event {
        let energy = state.strain_energy(params, geometry);
        state.clear();
        state.broken = true;
        return BondUpdate {
            loads: BondLoads::ZERO,
            broken: Some(BondBreak { mode, stress, strength, energy, position: xc }),
        };
    }

    let force2 = n * state.normal_force + state.shear_force;
    let couple2 = n * state.twisting_moment + state.bending_moment;
    BondUpdate {
        loads: BondLoads {
            force1: -force2,
            moment1: -couple2 + (xc - kin.centre1).cross(&(-force2)),
            force2,
            moment2: couple2 + (xc - kin.centre2).cross(&force2),
        },
        broken: None,
    }
}

/// Step (a) of [`update`]: carry the in-plane vectors with the turning contact plane.
///
/// `spin_sum` is `omega1 + omega2` [rad/s]; its component along the new normal times
/// `dt / 2` is the mean twist of the pair about the normal.
fn rotate_into_plane(state: &mut BondState, n: &Vector3<f64>, spin_sum: &Vector3<f64>, dt: f64) {
    let old = state.normal;
    state.normal = *n;
    if old == Vector3::zeros() {
        return;
    }
    // Minimal rotation old -> new (both unit) without trigonometry: with c = cos and
    // w = old x new = sin times the axis, Rodrigues' formula is c v + w x v + w (w.v) / (1 + c).
    // For an exactly reversed normal no plane is defined and the vectors are projected instead.
    let c = old.dot(n);
    let w = old.cross(n);
    let tilt = |v: Vector3<f64>| if c > -1.0 { v * c + w.cross(&v) + w * (w.dot(&v) / (1.0 + c)) } else { v };
    // Then the mean twist about the new normal, an angle of about omega dt (1e-6 rad).
    let (sin, cos) = crate::rigid::sin_cos_small(0.5 * spin_sum.dot(n) * dt);
    let twist = |v: Vector3<f64>| v * cos + n.cross(&v) * sin + n * (n.dot(&v) * (1.0 - cos));
    for v in [&mut state.shear_force, &mut state.bending_moment] {
        let mag = v.norm();
        if mag == 0.0 {
            continue;
        }
        let r = twist(tilt(*v));
        // Remove the round-off normal component and restore the magnitude exactly.
        let inplane = r - n * r.dot(n);
        *v = match inplane.try_normalize(0.0) {
            Some(u) => u * mag,
            None => Vector3::zeros(),
        };
    }
}

/// A recorded bond breakage: the event plus when, which bond, which spheres and grain.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct BreakRecord {
    /// Simulation time of the step [s].
    pub time: f64,
    /// Index of the bond in its [`BondSet`] [-].
    pub bond: u32,
    /// The two spheres (engine indices) [-].
    pub spheres: [u32; 2],
    /// The grain (bonded cluster) the bond belonged to [-].
    pub grain: u32,
    /// Mode, stress, strength, released energy and position.
    pub event: BondBreak,
}

/// All parallel bonds of a model in flat arrays (one entry per bond, in creation order), with
/// the per-step scratch: the engine calls [`compute`](Self::compute) then
/// [`scatter`](Self::scatter) each step.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Default)]
pub struct BondSet {
    /// Bonded sphere indices `[i, j]` (sphere 1 = i, sphere 2 = j).
    pub pairs: Vec<[u32; 2]>,
    /// Grain of each bond [-].
    pub grains: Vec<u32>,
    /// Parameters of each bond (index into `params`) [-].
    pub kinds: Vec<u32>,
    /// Distinct bond parameter sets.
    pub params: Vec<BondParams>,
    /// Stored loads of each bond.
    pub states: Vec<BondState>,
    /// Loads of the last [`compute`](Self::compute), per bond (scratch).
    loads: Vec<BondLoads>,
    /// Breakage events of the last `compute`, per bond (scratch).
    events: Vec<Option<BondBreak>>,
    /// Every breakage so far, in (step, bond index) order.
    pub breaks: Vec<BreakRecord>,
    /// Bond strain energy lost in breakages so far [J].
    pub breakage_energy: f64,
}

impl BondSet {
    /// Add a bond between spheres `i` and `j` of `grain` with parameters `params[kind]`,
    /// unloaded, created at contact normal `normal` (from i to j). Returns its index.
    pub fn add(&mut self, i: u32, j: u32, grain: u32, kind: u32, normal: Vector3<f64>) -> u32 {
        self.pairs.push([i, j]);
        self.grains.push(grain);
        self.kinds.push(kind);
        self.states.push(BondState::new(normal));
        (self.pairs.len() - 1) as u32
    }

    /// Number of bonds, broken ones included.
    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    /// True when there are no bonds.
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }

    /// Number of intact bonds.
    pub fn intact(&self) -> usize {
        self.states.iter().filter(|s| !s.broken).count()
    }

    /// Update every bond (in parallel; each bond's result depends only on its own data, so
    /// any thread count gives the same bits) from the kinematics `kinematics(i, j)` of its
    /// pair, then record the breakages at `time` [s] in bond order.
    ///
    /// NOTE: call once per step after positions (t) and mid-step velocities are known and
    /// before forces are summed; `kinematics` must not depend on bond results.
    pub fn compute<K>(&mut self, time: f64, kinematics: K)
    where
        K: Fn(u32, u32) -> PairKinematics + Sync,
    {
        use rayon::prelude::*;
        let n = self.pairs.len();
        self.loads.resize(n, BondLoads::ZERO);
        self.events.resize(n, None);
        let params = &self.params;
        let kinds = &self.kinds;
        let pairs = &self.pairs;
        self.states.par_iter_mut().zip(self.loads.par_iter_mut()).zip(self.events.par_iter_mut()).enumerate().for_each(
            |(b, ((state, load), event))| {
                let [i, j] = pairs[b];
                let Some(p) = params.get(kinds[b] as usize) else {
                    *load = BondLoads::ZERO;
                    *event = None;
                    return;
                };
                let u = update(state, p, &kinematics(i, j));
                *load = u.loads;
                *event = u.broken;
            },
        );
        for (b, e) in self.events.iter().enumerate() {
            if let Some(event) = e {
                self.breakage_energy += event.energy;
                self.breaks.push(BreakRecord {
                    time,
                    bond: b as u32,
                    spheres: self.pairs[b],
                    grain: self.grains[b],
                    event: *event,
                });
            }
        }
    }

    /// Add the last [`compute`](Self::compute)'s loads to per-sphere `forces` [N] and
    /// `moments` [N m], serially in bond order (a fixed summation order). Bonds whose
    /// spheres are out of range are skipped.
    pub fn scatter(&self, forces: &mut [Vector3<f64>], moments: &mut [Vector3<f64>]) {
        for (b, l) in self.loads.iter().enumerate() {
            let [i, j] = self.pairs[b].map(|k| k as usize);
            if i < forces.len() && j < forces.len() && i < moments.len() && j < moments.len() {
                forces[i] += l.force1;
                moments[i] += l.moment1;
                forces[j] += l.force2;
                moments[j] += l.moment2;
            }
        }
    }

    /// Current bond strain energy, impact paper eq. 13, summed in bond order [J]; needs the
    /// radii of the spheres `radius(i)` [m].
    pub fn strain_energy(&self, radius: impl Fn(u32) -> f64) -> f64 {
        let mut e = 0.0;
        for (b, s) in self.states.iter().enumerate() {
            if s.broken {
                continue;
            }
            if let Some(p) = self.params.get(self.kinds[b] as usize) {
                let [i, j] = self.pairs[b];
                e += s.strain_energy(p, &p.geometry(radius(i), radius(j)));
            }
        }
        e
    }

    /// The stiffness a bond adds to each of its spheres, for the time step: calls
    /// `add(sphere, translational [N/m], rotational [N m/rad])` for both spheres of every
    /// intact bond.
    pub fn stiffness_per_sphere(&self, radius: impl Fn(u32) -> f64, mut add: impl FnMut(u32, f64, f64)) {
        for (b, s) in self.states.iter().enumerate() {
            if s.broken {
                continue;
            }
            if let Some(p) = self.params.get(self.kinds[b] as usize) {
                let [i, j] = self.pairs[b];
                let k = p.stiffness(radius(i), radius(j));
                let (kt, kr) = (k.axial.max(k.shear), k.bending.max(k.twist));
                add(i, kt, kr);
                add(j, kt, kr);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;

    /// The trig-free plane rotation of `rotate_into_plane` against the rotation it replaced:
    /// nalgebra's minimal rotation between the normals, then the twist about the new normal
    /// as a scaled axis. Tilts from 1e-7 to 0.3 rad, twists from 0 to 1e-3 rad.
    #[test]
    fn the_plane_rotation_matches_the_quaternion_one() {
        let old = Vector3::new(0.3, -0.2, 0.9).normalize();
        let shear = Vector3::new(0.7, 0.4, 0.0);
        let shear = (shear - old * shear.dot(&old)) * 3.0;
        let bend = old.cross(&Vector3::new(1.0, 2.0, 3.0));
        for tilt in [1e-7, 1e-4, 0.01, 0.3] {
            for twist in [0.0, 1e-6, 1e-3] {
                let n = (UnitQuaternion::from_scaled_axis(Vector3::new(0.2, 0.9, -0.4).normalize() * tilt) * old)
                    .normalize();
                let dt = 1e-6;
                let spin_sum = n * (2.0 * twist / dt) + Vector3::new(5.0, -3.0, 1.0).cross(&n);
                let mut s = BondState::new(old);
                (s.shear_force, s.bending_moment) = (shear, bend);
                rotate_into_plane(&mut s, &n, &spin_sum, dt);
                let rot =
                    UnitQuaternion::from_scaled_axis(n * twist) * UnitQuaternion::rotation_between(&old, &n).unwrap();
                for (got, v) in [(s.shear_force, shear), (s.bending_moment, bend)] {
                    let r = rot * v;
                    let want = (r - n * r.dot(&n)).normalize() * v.norm();
                    assert!((got - want).norm() <= 1e-14 * v.norm(), "tilt {tilt} twist {twist}: {got} vs {want}");
                }
            }
        }
    }
}
