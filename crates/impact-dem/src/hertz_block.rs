//! The pair kernels (Hertz-Mindlin and PFC linear) over a block of touching pairs of one law in
//! structure-of-arrays form: the caller gathers each pair's inputs into lanes, one branch-free
//! loop over the lanes (which the compiler turns into SIMD code) computes forces, moments and
//! energies, and the caller scatters the lanes in pair order. Every lane does the same IEEE
//! operations in the same order as `contact::contact_force` (both sides of each branch are
//! computed and one is selected), so the results are bitwise equal to the one-pair kernel.

/// Lanes of a block.
pub(crate) const LANES: usize = 64;

/// Lanes the kernels compute for `used` lanes: `used` rounded up to the vector width, so a
/// partly used block costs its used lanes only (the extra lanes compute garbage).
#[inline(always)]
fn lanes_for(used: usize) -> usize {
    used.next_multiple_of(4).min(LANES)
}

macro_rules! block_struct {
    ($($(#[$m:meta])* $f:ident),* $(,)?) => {
        /// Inputs and outputs of one block, one array per quantity.
        #[derive(Debug, Clone)]
        pub(crate) struct HertzBlock {
            $($(#[$m])* pub $f: [f64; LANES],)*
        }

        impl Default for HertzBlock {
            fn default() -> Self {
                Self { $($f: [0.0; LANES],)* }
            }
        }
    };
}

block_struct! {
    /// Unit normal from j to i [-].
    nx, ny, nz,
    /// Overlap [m].
    dn,
    /// Relative centre velocity v_i - v_j [m/s].
    vrx, vry, vrz,
    /// Lever-arm-weighted spins cri w_i + crj w_j [m/s].
    wrx, wry, wrz,
    /// Shear displacement history [m]; updated in place.
    sx, sy, sz,
    /// sqrt(overlap) [m^0.5].
    sq,
    /// overlap^(1/4) [m^0.25].
    qd,
    /// 4/3 E* sqrt(R*) [N/m^1.5].
    ckn,
    /// 8 G* sqrt(R*) [N/m^1.5].
    ckt,
    /// Normal damping constant [N s/m^1.25].
    cgn,
    /// Tangential damping constant [N s/m^1.25].
    cgt,
    /// Friction coefficient [-].
    mu,
    /// Linear only: 1 to cut the total normal force at zero, else 0.
    nt,
    /// Force on i [N].
    fx, fy, fz,
    /// n x Ft [N].
    tx, ty, tz,
    /// Slip energy of this step [J].
    slip,
    /// Dashpot energy of this step [J].
    dash,
    /// Strain energy after this step [J].
    strain,
}

#[inline(always)]
fn dot(a: (f64, f64, f64), b: (f64, f64, f64)) -> f64 {
    // NOTE: nalgebra's order for 3-vectors: (x + y) + z.
    a.0 * b.0 + a.1 * b.1 + a.2 * b.2
}

#[inline(always)]
fn cross(a: (f64, f64, f64), b: (f64, f64, f64)) -> (f64, f64, f64) {
    (a.1 * b.2 - a.2 * b.1, a.2 * b.0 - a.0 * b.2, a.0 * b.1 - a.1 * b.0)
}

#[inline(always)]
fn pick(c: bool, a: (f64, f64, f64), b: (f64, f64, f64)) -> (f64, f64, f64) {
    (if c { a.0 } else { b.0 }, if c { a.1 } else { b.1 }, if c { a.2 } else { b.2 })
}

crate::isa::dispatch! {
    /// All lanes with the energy terms. NOTE: a function of its own, not inlined into the
    /// pair loop, so the compiler sees `&mut HertzBlock` as unaliased and vectorises.
    #[inline(never)]
    pub(crate) fn compute_with_energy(b: &mut HertzBlock, used: usize, dt: f64) => compute_body_energy
}

crate::isa::dispatch! {
    /// All lanes, forces and moments only.
    #[inline(never)]
    pub(crate) fn compute_forces_only(b: &mut HertzBlock, used: usize, dt: f64) => compute_body_plain
}

crate::isa::dispatch! {
    /// All lanes with the PFC linear law, energy terms included.
    #[inline(never)]
    pub(crate) fn linear_with_energy(b: &mut HertzBlock, used: usize, dt: f64) => linear_body_energy
}

crate::isa::dispatch! {
    /// All lanes with the PFC linear law, forces and moments only.
    #[inline(never)]
    pub(crate) fn linear_forces_only(b: &mut HertzBlock, used: usize, dt: f64) => linear_body_plain
}

#[inline(always)]
fn linear_body_energy(b: &mut HertzBlock, used: usize, dt: f64) {
    b.linear::<true>(used, dt)
}

#[inline(always)]
fn linear_body_plain(b: &mut HertzBlock, used: usize, dt: f64) {
    b.linear::<false>(used, dt)
}

#[inline(always)]
fn compute_body_energy(b: &mut HertzBlock, used: usize, dt: f64) {
    b.compute::<true>(used, dt)
}

#[inline(always)]
fn compute_body_plain(b: &mut HertzBlock, used: usize, dt: f64) {
    b.compute::<false>(used, dt)
}

impl HertzBlock {
    /// Computes the first `used` lanes (rounded up to the vector width; lanes past the used
    /// ones compute garbage that the caller ignores).
    #[inline(always)]
    fn compute<const ENERGY: bool>(&mut self, used: usize, dt: f64) {
        for l in 0..lanes_for(used) {
            let n = (self.nx[l], self.ny[l], self.nz[l]);
            let dn = self.dn[l];
            let vr = (self.vrx[l], self.vry[l], self.vrz[l]);
            let wr = (self.wrx[l], self.wry[l], self.wrz[l]);
            let s = (self.sx[l], self.sy[l], self.sz[l]);
            // contact_force_with: normal and tangential relative velocity.
            let vn = dot(vr, n);
            let vt = (vr.0 - n.0 * vn, vr.1 - n.1 * vn, vr.2 - n.2 * vn);
            let nw = cross(n, wr);
            let vtr = (vt.0 + nw.0, vt.1 + nw.1, vt.2 + nw.2);
            // hertz
            let (sq, qd) = (self.sq[l], self.qd[l]);
            let kn = self.ckn[l] * sq;
            let kt = self.ckt[l] * sq;
            let gn = self.cgn[l] * qd;
            let gt = self.cgt[l] * qd;
            let fnorm = kn * dn - gn * vn;
            let sn = dot(s, n);
            let s_old = (s.0 - n.0 * sn, s.1 - n.1 * sn, s.2 - n.2 * sn);
            let sh = (s_old.0 + vtr.0 * dt, s_old.1 + vtr.1 * dt, s_old.2 + vtr.2 * dt);
            let s2 = dot(sh, sh);
            let ft_shear2 = kt * kt * s2;
            let ft_fric = self.mu[l] * fnorm.abs();
            let dash0 = gn * vn * vn * dt;
            let slipping = ft_shear2 > ft_fric * ft_fric;
            // Slip branch (smag > 0): scale back to the Coulomb limit.
            let smag = s2.sqrt();
            let moving = smag > 0.0;
            let ratio = ft_fric / (kt * smag);
            let fr = -ratio * kt;
            let ft_slip = (sh.0 * fr, sh.1 * fr, sh.2 * fr);
            let s_new = (sh.0 * ratio, sh.1 * ratio, sh.2 * ratio);
            let slip_e = if ENERGY {
                let a = (s_old.0 + s_new.0, s_old.1 + s_new.1, s_old.2 + s_new.2);
                let b = (sh.0 - s_new.0, sh.1 - s_new.1, sh.2 - s_new.2);
                0.5 * kt * dot(a, b)
            } else {
                0.0
            };
            let zero = (0.0, 0.0, 0.0);
            let ft_slip = pick(moving, ft_slip, zero);
            let sh_slip = pick(moving, s_new, sh);
            let slip_e = if moving { slip_e } else { 0.0 };
            // Stick branch: spring plus dashpot.
            let ft_stick = (-(sh.0 * kt + vtr.0 * gt), -(sh.1 * kt + vtr.1 * gt), -(sh.2 * kt + vtr.2 * gt));
            let ft = pick(slipping, ft_slip, ft_stick);
            let shf = pick(slipping, sh_slip, sh);
            self.sx[l] = shf.0;
            self.sy[l] = shf.1;
            self.sz[l] = shf.2;
            let tor = cross(n, ft);
            self.fx[l] = n.0 * fnorm + ft.0;
            self.fy[l] = n.1 * fnorm + ft.1;
            self.fz[l] = n.2 * fnorm + ft.2;
            self.tx[l] = tor.0;
            self.ty[l] = tor.1;
            self.tz[l] = tor.2;
            if ENERGY {
                let dash_stick = dash0 + gt * dot(vtr, vtr) * dt;
                self.dash[l] = if slipping { dash0 } else { dash_stick };
                self.slip[l] = if slipping { slip_e } else { 0.0 };
                self.strain[l] = 0.4 * kn * dn * dn + 0.5 * kt * dot(shf, shf);
            }
        }
    }

    /// The PFC linear law in every lane (`contact::linear`; `sx..sz` hold the shear force [N]).
    #[inline(always)]
    fn linear<const ENERGY: bool>(&mut self, used: usize, dt: f64) {
        for l in 0..lanes_for(used) {
            let n = (self.nx[l], self.ny[l], self.nz[l]);
            let dn = self.dn[l];
            let vr = (self.vrx[l], self.vry[l], self.vrz[l]);
            let wr = (self.wrx[l], self.wry[l], self.wrz[l]);
            let fs = (self.sx[l], self.sy[l], self.sz[l]);
            let vn = dot(vr, n);
            let vt = (vr.0 - n.0 * vn, vr.1 - n.1 * vn, vr.2 - n.2 * vn);
            let nw = cross(n, wr);
            let vtr = (vt.0 + nw.0, vt.1 + nw.1, vt.2 + nw.2);
            let (ckn, ckt, cgn, cgt) = (self.ckn[l], self.ckt[l], self.cgn[l], self.cgt[l]);
            let fn_spring = ckn * dn;
            let fnorm0 = fn_spring - cgn * vn;
            let dash0 = cgn * vn * vn * dt;
            let cut = self.nt[l] != 0.0 && fnorm0 < 0.0;
            let fnorm = if cut { 0.0 } else { fnorm0 };
            let dash1 = if cut { fn_spring * vn * dt } else { dash0 };
            // Rotate the stored shear force into the new plane, keeping its magnitude.
            let old2 = dot(fs, fs);
            let fsn = dot(fs, n);
            let f = (fs.0 - n.0 * fsn, fs.1 - n.1 * fsn, fs.2 - n.2 * fsn);
            let p2 = dot(f, f);
            let sc = (old2 / p2).sqrt();
            let f = pick(p2 > 0.0 && p2 != old2, (f.0 * sc, f.1 * sc, f.2 * sc), f);
            let f_old = f;
            let kd = ckt * dt;
            let f = (f.0 - vtr.0 * kd, f.1 - vtr.1 * kd, f.2 - vtr.2 * kd);
            let f2 = dot(f, f);
            let lim = self.mu[l] * fn_spring;
            let slipping = f2 > lim * lim;
            let ratio = lim / f2.sqrt();
            let fnew = (f.0 * ratio, f.1 * ratio, f.2 * ratio);
            let damped = cgt > 0.0;
            let ft_dash = (f.0 - vtr.0 * cgt, f.1 - vtr.1 * cgt, f.2 - vtr.2 * cgt);
            let ft = pick(slipping, fnew, pick(damped, ft_dash, f));
            let ff = pick(slipping, fnew, f);
            self.sx[l] = ff.0;
            self.sy[l] = ff.1;
            self.sz[l] = ff.2;
            let tor = cross(n, ft);
            self.fx[l] = n.0 * fnorm + ft.0;
            self.fy[l] = n.1 * fnorm + ft.1;
            self.fz[l] = n.2 * fnorm + ft.2;
            self.tx[l] = tor.0;
            self.ty[l] = tor.1;
            self.tz[l] = tor.2;
            if ENERGY {
                let stiff = ckt > 0.0;
                let a = (f_old.0 + fnew.0, f_old.1 + fnew.1, f_old.2 + fnew.2);
                let b = (fnew.0 - f.0, fnew.1 - f.1, fnew.2 - f.2);
                let slip_e = -0.5 * dot(a, b) / ckt;
                self.slip[l] = if slipping && stiff { slip_e } else { 0.0 };
                let dash_d = dash1 + cgt * dot(vtr, vtr) * dt;
                self.dash[l] = if !slipping && damped { dash_d } else { dash1 };
                let s0 = 0.5 * fn_spring * dn;
                let s1 = s0 + 0.5 * dot(ff, ff) / ckt;
                self.strain[l] = if stiff { s1 } else { s0 };
            }
        }
    }
}
