//! The Eulerian variable-resolution integrator (docs/vr.md §2-3): per-particle mass and h from
//! the resolution map, the grad-h kernel term, the mass sources S_CE and S_ME, DBC or mDBC walls,
//! Symplectic time stepping (formulation spec §9.4) with the dt rule of §9.2 at the smallest h.
//!
//! It reuses the solver core: the Wendland kernel (`sph::kernel`'s constants, evaluated per pair
//! at h̄_ij by `wendland_pair`), the artificial viscosity and density-diffusion pair terms
//! (`sph::physics`), the cell-linked search (`sph::cells`, cells of h_min searched as far as
//! each particle's support reaches, docs/vr.md §3.5) and the dt rule (`sph::timestep`). It is a separate
//! loop because the generic force loop of `sph::interaction` assumes one h and one mass per
//! particle class; selecting it is a run-time choice made once (`VariableResolution=1`), so
//! uniform runs pay nothing.
//!
//! Supported: 2D and 3D, Wendland, artificial viscosity, DensityDT 0-3, DBC or mDBC walls
//! (SlipMode 1, [`super::mdbc`]), fixed and moving boundaries (`<motion>` and wave paddles through [`crate::motion::MotionDriver`], as the
//! uniform solver moves them), damping zones, and the kernel-gradient correction of order 1
//! and 2 (`-kgc:1|2`) on the fluid's pressure gradient and velocity divergence
//! (docs/vr.md §8; a type parameter `C: Correction` as in the uniform solver, so a run
//! without it compiles to the uncorrected loop). Anything else is refused by
//! [`check_options`] with the option named.
use super::lanes;
use super::map::ResolutionMap;
use super::scheme::VrScheme;
use crate::case::parameters::Parameters;
use crate::error::{Error, Result};
use crate::kgc::blend;
use crate::kgc::correction::{Correction, Kgc1, Kgc2, NoKgc};
use crate::kgc::gradient::Coeffs32;
use crate::kgc::lanes::MomentSums;
use crate::kgc::pressure::pressure_pair;
use crate::sph::cells::{CellGrid, CellRanges, for_neighbour_rows};
use crate::sph::config::{KernelKind, RunConfig, StepAlgorithm, ViscoKind};
use crate::sph::interaction::PairPath;
use crate::sph::particles::Particles;
use crate::sph::physics::{Artificial, Ddt, Pair, PairConsts, Viscosity};
use crate::sph::sim::{ExcludedBuf, OUT_POS, OUT_RHO};
use crate::sph::timestep::{DtChoice, DtRule};
use rayon::prelude::*;

/// Constants of the run.
#[derive(Debug, Clone, Copy)]
pub struct VrPhysics {
    pub two_d: bool,
    pub b: f32,
    pub gamma: f32,
    pub rhop0: f32,
    pub cs0: f32,
    pub gravity: [f32; 3],
    pub visco: f32,
    pub visco_bound_factor: f32,
    pub ddt_value: f32,
    pub cfl: f64,
    /// DtAllParticles: the boundaries' velocities (moving walls) enter VelMax of the dt rule.
    pub dt_all_particles: bool,
}

/// Rates of one force evaluation.
#[derive(Debug, Clone, Default)]
struct Rates {
    ace: Vec<[f32; 3]>,
    ar: Vec<f32>,
    visc_dt: f32,
    /// With KGC, every particle's blended coefficients at the state of this evaluation
    /// (identity for the boundary), summed by the force loop over its pairs for the next
    /// evaluation (docs/vr.md §8); empty without KGC.
    kgc_next: Vec<Coeffs32>,
}

/// One VR simulation (boundaries first, then fluid; the particle store of the
/// uniform solver, `sph::particles`, plus the per-particle mass, h and their gradients).
pub struct VrSim<D: Ddt, C: Correction = NoKgc> {
    /// Positions, velocities, densities (and the Symplectic state at n in `*_m1`).
    pub p: Particles,
    pub mass: Vec<f32>,
    pub h: Vec<f32>,
    /// ∇h at each particle (from the map).
    grad_h: Vec<[f32; 3]>,
    /// ∇m at each particle.
    grad_m: Vec<[f32; 3]>,
    /// c_i = m_i/m(x_i) at the start (the generator's calibration, docs/vr.md §4.1): the mass
    /// follows the map as c_i·m(x_i).
    coef: Vec<f32>,
    pub map: ResolutionMap,
    pub phys: VrPhysics,
    pub time: f64,
    pub step: u64,
    dt_next: f64,
    rule: DtRule,
    ddt: D,
    /// Domain of the run (particles leaving it are excluded, formulation spec §8.3).
    pub domain: ([f64; 3], [f64; 3]),
    /// Density limits (RhopOutMin/Max).
    rhop_out: Option<(f32, f32)>,
    motive: Vec<u8>,
    pub excluded: ExcludedBuf,
    pub nout_total: [u64; 4],
    initial_fluid: usize,
    /// Moving boundaries (spec §10.3): None for a scene without motion, which then pays
    /// nothing (one test per step).
    motion: Option<Box<crate::motion::MotionDriver>>,
    /// Damping zones on the fluid velocities (spec §11), applied after each step.
    damping: Option<crate::sph::damping::Damping>,
    /// The kernel-gradient correction, chosen once per run (docs/vr.md §8): with [`NoKgc`]
    /// the force loop is the uncorrected one.
    kgc: std::marker::PhantomData<C>,
    /// With KGC, the coefficients of the previous evaluation, which this one uses (carried
    /// as in the uniform solver, docs/kgc.md §8.3): one neighbour walk per evaluation
    /// instead of two. Empty at the start (and without KGC): the evaluation then computes
    /// them first.
    kgc_lag: Vec<Coeffs32>,
    /// Whether mass and h follow the map (Eulerian) or stay each particle's own (Lagrangian,
    /// docs/vr.md §9): chosen once, tested once per position update and per evaluation.
    scheme: VrScheme,
    /// The pair loop's form (src/vr/lanes.rs): lanes, in the `avx2,fma` build where the CPU
    /// has it, unless `SURGE_PAIR_PATH` asks for the scalar loop or the baseline lanes
    /// (tests and benchmarks only, as for the uniform solver).
    pair_path: PairPath,
    /// mDBC walls (`Boundary=2`, src/vr/mdbc.rs): None with DBC, which then pays one test per
    /// step.
    pub(super) mdbc: Option<Box<crate::sph::sim::mdbc::Mdbc>>,
    /// The Eulerian scheme with a relaxation time (`VrRelaxTime` > 0, docs/vr.md §10): None
    /// when mass and h follow the map exactly, or stay (Lagrangian).
    relax: Option<Relax>,
}

/// Mass and h relaxing to the map (docs/vr.md §10) through two first-order stages of τ/2
/// each: ds_i/dt = (c_i m(x_i) − s_i)/(τ/2), dm_i/dt = (s_i − m_i)/(τ/2), h the same, solved
/// exactly over each position update.
pub(super) struct Relax {
    /// τ (s): the mean lag of m behind the map.
    tau: f64,
    /// (dh_i/dt, dm_i/dt) of every particle at the last update (zero for boundaries): the
    /// rates S_CE, S_ME and the continuity's ∂W/∂h term read, as the Eulerian scheme reads
    /// v·∇h and v·∇m.
    rate: Vec<(f32, f32)>,
    /// The first stage (s_i for the mass, then for h) of every particle.
    pub(super) stage_mass: Vec<f32>,
    pub(super) stage_h: Vec<f32>,
}

/// One pair of the force loop (kept between the loops of a corrected particle).
#[derive(Debug, Clone, Copy)]
struct VrPair {
    j: u32,
    /// x_i − x_j.
    dx: [f32; 3],
    r2: f32,
    /// h̄_ij.
    hb: f32,
    w: f32,
    /// (∂W/∂r)/r.
    fac: f32,
    /// ∂W/∂h at h̄_ij.
    dwdh: f32,
    /// The symmetric VR gradient ∇̄W_ij (grad-h term included).
    fr: [f32; 3],
}

/// What a VR simulation starts from.
pub struct VrStart {
    /// Particles (boundaries first; `npb` set).
    pub particles: Particles,
    /// Mass of every particle (the `Mass` array).
    pub mass: Vec<f32>,
    /// h of every particle (the `Hvar` array) when known: the moving boundary particles take
    /// theirs from it (a restart of a moved body, docs/vr.md §3.6); every other particle's h
    /// is the map's at its position.
    pub hvar: Option<Vec<f32>>,
    pub map: ResolutionMap,
    pub phys: VrPhysics,
    pub domain: ([f64; 3], [f64; 3]),
    pub rhop_out: Option<(f32, f32)>,
    /// Start time (restart) and first dt (restart: SymplecticDtPre; else h_min/c0).
    pub time: f64,
    pub dt_ini: Option<f64>,
    /// DtMin (0: CoefDtMin·h_min/c0).
    pub dt_min: f64,
    pub coef_dt_min: f64,
    /// What mass and h follow (docs/vr.md §3, §9).
    pub scheme: VrScheme,
    /// With the Eulerian scheme, the relaxation time of mass and h (`VrRelaxTime`, docs/vr.md
    /// §10); 0: they follow the map.
    pub relax_time: f64,
    /// With a relaxation time, every particle's c_i (the `VrCoef` array of a restart's Part
    /// file); None: c_i = Mass/m(x_i) at the start, as the Eulerian scheme takes it.
    pub coef: Option<Vec<f32>>,
    /// With a relaxation time, the first stage of every particle's mass and h (the
    /// `VrStageMass` and `VrStageH` arrays of a restart's Part file); None: its own values.
    pub stage: Option<(Vec<f32>, Vec<f32>)>,
}

impl VrStart {
    /// A start at t = 0 without a domain or density limits (nothing excluded), the first dt
    /// h_min/c0 and DtMin from `coef_dt_min`: the start of a run built in memory (tests,
    /// [`VrRun::start`]) rather than from a case's files.
    pub fn unbounded(
        particles: Particles,
        mass: Vec<f32>,
        hvar: Option<Vec<f32>>,
        map: ResolutionMap,
        phys: VrPhysics,
        coef_dt_min: f64,
        scheme: VrScheme,
    ) -> Self {
        Self {
            particles,
            mass,
            hvar,
            map,
            phys,
            domain: ([f64::NEG_INFINITY; 3], [f64::INFINITY; 3]),
            rhop_out: None,
            time: 0.0,
            dt_ini: None,
            dt_min: 0.0,
            coef_dt_min,
            scheme,
            relax_time: 0.0,
            coef: None,
            stage: None,
        }
    }
}

#[allow(clippy::needless_range_loop)]
impl<D: Ddt, C: Correction> VrSim<D, C> {
    pub fn new(st: VrStart, ddt: D) -> Result<Self> {
        let VrStart {
            particles: mut p,
            mass: mass0,
            hvar,
            map,
            phys,
            domain,
            rhop_out,
            time,
            dt_ini,
            dt_min,
            coef_dt_min,
            scheme,
            relax_time,
            coef: coef0,
            stage,
        } = st;
        let np = p.len();
        if p.pos.len() != np || p.vel.len() != np || p.rhop.len() != np || mass0.len() != np {
            return Err(Error::Generation(
                "VR simulation: inconsistent particle arrays".into(),
            ));
        }
        if let Some(i) = mass0.iter().position(|m| !(*m > 0.0) || !m.is_finite()) {
            return Err(Error::Generation(format!(
                "VR simulation: particle idp {} has mass {} (the Mass array must be > 0)",
                p.idp[i], mass0[i]
            )));
        }
        p.pos_m1 = p.pos.clone();
        p.vel_m1 = p.vel.clone();
        p.rhop_m1 = p.rhop.clone();
        let h_min = map.h_min();
        let cs0 = phys.cs0 as f64;
        let initial_fluid = p.nfluid();
        let mut s = VrSim {
            mass: vec![0.0; np],
            h: vec![0.0; np],
            grad_h: vec![[0.0; 3]; np],
            grad_m: vec![[0.0; 3]; np],
            coef: vec![1.0; np],
            p,
            phys,
            time,
            step: 0,
            dt_next: dt_ini.filter(|d| *d > 0.0).unwrap_or(h_min / cs0),
            rule: DtRule {
                h: h_min,
                cs0,
                cfl: phys.cfl,
                dt_min: if dt_min > 0.0 {
                    dt_min
                } else {
                    coef_dt_min * h_min / cs0
                },
                dt_fixed: 0.0,
            },
            map,
            ddt,
            domain,
            rhop_out,
            motive: vec![0; np],
            excluded: ExcludedBuf::default(),
            nout_total: [0; 4],
            initial_fluid,
            motion: None,
            damping: None,
            kgc: std::marker::PhantomData,
            kgc_lag: Vec::new(),
            scheme,
            pair_path: crate::sph::sim::pair_path_from_env(),
            mdbc: None,
            relax: None,
        };
        s.update_resolution(0..np);
        match coef0.filter(|c| c.len() == np && relax_time > 0.0) {
            Some(c) => s.coef = c,
            None => {
                for i in 0..np {
                    s.coef[i] = mass0[i] / s.mass[i];
                }
            }
        }
        s.update_resolution(0..np);
        if !scheme.follows_map() {
            // Lagrangian (docs/vr.md §9): every particle keeps its Mass and its h, the Hvar of
            // the file (on a restart, where it has moved, not the map's at its position), and
            // nothing varies along a trajectory: no ∇h, no mass source.
            s.mass = mass0;
            if let Some(hv) = hvar.as_ref().filter(|v| v.len() == np) {
                s.h.copy_from_slice(hv);
            }
            s.grad_h.iter_mut().for_each(|g| *g = [0.0; 3]);
            s.grad_m.iter_mut().for_each(|g| *g = [0.0; 3]);
        } else if relax_time > 0.0 {
            // Relaxed (docs/vr.md §10): mass and h are each particle's own values, which
            // relax to the map; the file's (at the start equal to c_i m(x_i) and h(x_i), on a
            // restart where the particle had got to). h is not a function of position, so the
            // pair gradient has no grad-h part.
            s.mass = mass0;
            if let Some(hv) = hvar.as_ref().filter(|v| v.len() == np) {
                s.h[s.p.npb..].copy_from_slice(&hv[s.p.npb..]);
            }
            s.grad_h.iter_mut().for_each(|g| *g = [0.0; 3]);
            s.grad_m.iter_mut().for_each(|g| *g = [0.0; 3]);
            s.relax = Some(Relax {
                tau: relax_time,
                rate: vec![(0.0, 0.0); np],
                // The first stage where the earlier run left it, else at the particle's own
                // values (the state at rest of a start or of a run that followed the map).
                stage_mass: stage
                    .as_ref()
                    .map_or_else(|| s.mass.clone(), |st| st.0.clone()),
                stage_h: stage.map_or_else(|| s.h.clone(), |st| st.1),
            });
        }
        // Boundary particles are never re-evaluated (only the fluid follows the map after a
        // position update): fixed walls do not move, and moving bodies keep the mass (= Mass)
        // and h of their generation, restored here from Hvar on a restart.
        if let Some(hv) = hvar.filter(|v| v.len() == np) {
            for i in 0..s.p.npb {
                if s.p.kind[i] == crate::sph::particles::MOVING {
                    s.h[i] = hv[i];
                }
            }
        }
        Ok(s)
    }

    /// Installs the moving-boundary driver and the damping zones of the case (as the uniform
    /// solver's `set_specials`). Moving boundary particles keep the mass and h they were
    /// generated with (docs/vr.md §3.6): they are the material particles of a rigid body,
    /// whose spacing does not change as it moves.
    pub fn set_specials(
        &mut self,
        motion: Option<crate::motion::MotionDriver>,
        damping: Option<crate::sph::damping::Damping>,
    ) {
        self.motion = motion.map(Box::new);
        self.damping = damping.filter(|d| !d.zones.is_empty());
    }

    /// DtMin of the run (at h_min).
    pub fn dt_min(&self) -> f64 {
        self.rule.dt_min
    }

    /// The dt the next step will use (SymplecticDtPre).
    pub fn dt_next(&self) -> f64 {
        self.dt_next
    }

    /// m_i ← m(x_i), h_i ← h(x_i) and their gradients (docs/vr.md §3.1: evaluated, never
    /// integrated).
    fn update_resolution(&mut self, range: std::ops::Range<usize>) {
        let map = &self.map;
        let dim = map.dim as f64;
        let first = range.start;
        let n = range.len();
        let out: Vec<(f32, f32, [f32; 3], [f32; 3])> = self.p.pos[range]
            .par_iter()
            .map(|&p| {
                let r = map.at(p);
                (
                    r.mass as f32,
                    r.h as f32,
                    r.grad_h(),
                    r.grad_ln_dp.map(|c| (dim * r.mass * c) as f32),
                )
            })
            .collect();
        for k in 0..n {
            let (m, h, gh, gm) = out[k];
            let c = self.coef[first + k];
            let (m, gm) = (c * m, gm.map(|g| c * g));
            self.mass[first + k] = m;
            self.h[first + k] = h;
            self.grad_h[first + k] = gh;
            self.grad_m[first + k] = gm;
        }
    }

    /// After a position update: the fluid's mass and h follow the map under the Eulerian
    /// scheme; under the Lagrangian one they stay (docs/vr.md §9).
    /// With a relaxation time, mass and h relax instead over the `dt` the update covered.
    fn follow_map(&mut self, range: std::ops::Range<usize>, dt: f64) {
        if let Some(rx) = self.relax.as_mut() {
            relax_to_map(
                rx,
                &self.map,
                &self.p.pos,
                &self.coef,
                &mut self.mass,
                &mut self.h,
                range,
                dt,
            );
            return;
        }
        if self.scheme.follows_map() {
            self.update_resolution(range);
        }
    }

    /// The per-particle arrays of the Part files (docs/vr.md §5): `Mass` and `Hvar`, and with
    /// a relaxation time what its restart needs: the c_i and the first stages (`VrCoef`,
    /// `VrStageMass`, `VrStageH`, §10).
    pub fn extra_arrays(&self) -> Vec<(&'static str, &[f32])> {
        use super::generate::{H_ARRAY, MASS_ARRAY};
        let mut v = vec![(MASS_ARRAY, &self.mass[..]), (H_ARRAY, &self.h[..])];
        if let Some(rx) = &self.relax {
            use super::load::{COEF_ARRAY, STAGE_H_ARRAY, STAGE_MASS_ARRAY};
            v.push((COEF_ARRAY, &self.coef[..]));
            v.push((STAGE_MASS_ARRAY, &rx.stage_mass[..]));
            v.push((STAGE_H_ARRAY, &rx.stage_h[..]));
        }
        v
    }

    /// Total mass of the fluid.
    pub fn fluid_mass(&self) -> f64 {
        self.mass[self.p.npb..].iter().map(|&m| m as f64).sum()
    }

    pub fn pressure(&self, rho: f32) -> f32 {
        self.phys.b * ((rho / self.phys.rhop0).powf(self.phys.gamma) - 1.0)
    }

    /// The rates of the current state. The density-diffusion pair term takes the series of
    /// `sph::physics` (no `powf` per pair) when `series_ok` holds for the largest h of the map
    /// (then for every pair), as the uniform solver does; the choice is made once per
    /// evaluation, the loop is generic over it.
    fn rates(&self) -> Rates {
        let ph = self.phys;
        let c = PairConsts {
            h: self.map.h_max() as f32,
            ..pair_base(&ph)
        };
        // MAP: the mass and h of the fluid follow the map (Eulerian): the grad-h part of the
        // pair gradient and of the continuity term, S_CE and S_ME. Without it (Lagrangian,
        // docs/vr.md §9) those terms are zero and the loop does not compute them.
        match (
            D::ENABLED && crate::sph::physics::series_ok(&c),
            self.scheme.follows_map(),
        ) {
            (true, true) => self.rates_with::<true, true>(),
            (true, false) => self.rates_with::<true, false>(),
            (false, true) => self.rates_with::<false, true>(),
            (false, false) => self.rates_with::<false, false>(),
        }
    }

    fn rates_with<const SERIES: bool, const MAP: bool>(&self) -> Rates {
        let np = self.p.pos.len();
        let h_max = self.map.h_max();
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &self.p.pos {
            for a in 0..3 {
                lo[a] = lo[a].min(p[a]);
                hi[a] = hi[a].max(p[a]);
            }
        }
        let two_d = self.phys.two_d;
        // Cells of h_min (at least 2·h_max/8), searched per particle over the reach its own
        // support needs: a pair interacts when r < 2h̄_ij = h_i + h_j ≤ h_i + h_max, so
        // particle i looks ceil((h_i + h_max)/cell) cells each way. A fine particle then tests
        // about a third of the candidates that cells of 2·h_max (reach 1) give it, a coarse one
        // about half (docs/vr.md §3.5).
        let cell = self.map.h_min().max(0.25 * h_max);
        let grid = CellGrid::new(lo, hi, cell, two_d, 1);
        let reach_of = |h: f32| (((h as f64 + h_max) / cell) - 1e-6).ceil().max(1.0) as usize;
        let grids: Vec<CellGrid> = (0..=reach_of(h_max as f32))
            .map(|r| CellGrid {
                reach: r,
                ..grid.clone()
            })
            .collect();
        let keys: Vec<u32> = self
            .p
            .pos
            .iter()
            .map(|&p| grid.key(grid.coords(p)) as u32)
            .collect();
        let mut order = Vec::new();
        let ranges = CellRanges::build(&keys, grid.count(), 0, &mut order);
        let ph = self.phys;
        let npb = self.p.npb;
        let press: Vec<f32> = self.p.rhop.par_iter().map(|&r| self.pressure(r)).collect();
        let inv_rho: Vec<f32> = self.p.rhop.par_iter().map(|&r| 1.0 / r).collect();
        // dh_j/dt = v_j·∇h_j and dm_j/dt = v_j·∇m_j along the trajectories (docs/vr.md §3.1):
        // fluid particles follow the map; boundary particles keep their generated mass and h
        // (fixed walls do not move, moving bodies carry their own lattice: §3.6), so theirs
        // are zero even when they move. Without MAP (Lagrangian) there are none. With a
        // relaxation time (§10) they are the relaxation's, kept from the last update.
        let rate_map: Vec<(f32, f32)>;
        let rate: &[(f32, f32)] = match &self.relax {
            Some(rx) => &rx.rate,
            None => {
                rate_map = (0..if MAP { np } else { 0 })
                    .into_par_iter()
                    .map(|j| {
                        if j < npb {
                            return (0.0, 0.0);
                        }
                        let (v, gh, gm) = (self.p.vel[j], self.grad_h[j], self.grad_m[j]);
                        (
                            v[0] * gh[0] + v[1] * gh[1] + v[2] * gh[2],
                            v[0] * gm[0] + v[1] * gm[1] + v[2] * gm[2],
                        )
                    })
                    .collect();
                &rate_map
            }
        };
        // The pair constants that do not depend on h̄.
        let base = pair_base(&ph);
        // The lanes (src/vr/lanes.rs) unless the scalar loop is asked for.
        let lanes_ok = self.pair_path != PairPath::Scalar;
        let avx2 = self.pair_path == PairPath::Auto && crate::sph::interaction::has_avx2_fma();
        let nb0 = lanes::Nb {
            pos: &self.p.pos,
            vel: &self.p.vel,
            rhop: &self.p.rhop,
            h: &self.h,
            mass: &self.mass,
            grad_h: &self.grad_h,
            press: &press,
            inv_rho: &inv_rho,
            rate,
            kgc: &[],
            npb,
        };
        let sorted = if lanes_ok {
            lanes::Sorted::new(&self.p.pos, &self.h, &order)
        } else {
            lanes::Sorted::new(&[], &[], &[])
        };
        // What the lanes read of the focal particle i.
        let focal = |i: usize, kgc: Coeffs32| lanes::Focal {
            vel: self.p.vel[i],
            rho: self.p.rhop[i],
            h: self.h[i],
            gh: self.grad_h[i],
            rate_h: if MAP { rate[i].0 } else { 0.0 },
            press: press[i],
            inv_rho: inv_rho[i],
            inv_mass: 1.0 / self.mass[i],
            kgc,
        };
        // With KGC, every particle's blended coefficients: the conservative pressure term of
        // a pair needs those of both particles (docs/vr.md §8, src/kgc/pressure.rs). Those of
        // the previous evaluation where it left them (docs/kgc.md §8.3), else a pass first.
        let first;
        let kgc: &[Coeffs32] = if !C::ENABLED || self.kgc_lag.len() == np {
            &self.kgc_lag
        } else {
            first = (0..np)
                .into_par_iter()
                .map_init(
                    || (Vec::<VrPair>::new(), lanes::Lanes::default()),
                    |(pairs, ln), i| {
                        if i < npb {
                            return Coeffs32::IDENTITY;
                        }
                        let c = grid.coords(self.p.pos[i]);
                        let g = &grids[reach_of(self.h[i]).min(grids.len() - 1)];
                        if lanes_ok {
                            let (chunks, _) = ln.gather::<MAP, false, false>(
                                &nb0, &sorted, i, g, &ranges, &order, c,
                            );
                            let fi = focal(i, Coeffs32::IDENTITY);
                            let s = lanes::moments_on::<C, MAP>(avx2, two_d, &fi, chunks);
                            self.coeffs_of(i, &s, &inv_rho)
                        } else {
                            self.gather_pairs::<MAP>(i, g, &ranges, &order, c, pairs);
                            self.kgc_coeffs(i, pairs, &inv_rho)
                        }
                    },
                )
                .collect::<Vec<Coeffs32>>();
            &first
        };
        let nb = lanes::Nb { kgc, ..nb0 };
        let res: Vec<([f32; 3], f32, f32, Coeffs32)> = (0..np)
            .into_par_iter()
            .map_init(
                || (Vec::<VrPair>::new(), lanes::Lanes::default()),
                |(pairs, ln), i| {
                    let pi = self.p.pos[i];
                    let fluid_i = i >= npb;
                    let (vi, rhoi, hi_, ghi) =
                        (self.p.vel[i], self.p.rhop[i], self.h[i], self.grad_h[i]);
                    let (inv_rho_i, inv_mass_i) = (inv_rho[i], 1.0 / self.mass[i]);
                    let mut ace = [0.0f32; 3];
                    let mut ar = 0.0f32;
                    let mut ar_ddt = 0.0f32;
                    let mut near_bound = false;
                    let mut next = Coeffs32::IDENTITY;
                    let mut visc_dt = 0.0f32;
                    let c = grid.coords(pi);
                    let g = &grids[reach_of(hi_).min(grids.len() - 1)];
                    let geo = |j: usize| self.vr_pair::<MAP>(i, j);
                    // The pair terms; `gk` is the gradient of the pressure term and the velocity
                    // divergence: ∇̄W_ij, or with KGC (`corrected`) the blended corrected Gᵠ_ij of
                    // docs/vr.md §8.
                    let mut body = |q: &VrPair, gk: [f32; 3], corrected: bool| {
                        let VrPair {
                            dx,
                            r2,
                            hb,
                            w,
                            fac,
                            dwdh,
                            fr,
                            ..
                        } = *q;
                        let j = q.j as usize;
                        let vj = self.p.vel[j];
                        let dv = [vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]];
                        let mj = self.mass[j];
                        let rhoj = self.p.rhop[j];
                        // Continuity (§3.2): standard + grad-h + S_CE (the last two with MAP only).
                        let vdot = dv[0] * dx[0] + dv[1] * dx[1] + dv[2] * dx[2];
                        let (vgh, vgm) = if MAP {
                            (rate[i].0 + rate[j].0, rate[j].1)
                        } else {
                            (0.0, 0.0)
                        };
                        if corrected && !MAP {
                            ar += mj * (dv[0] * gk[0] + dv[1] * gk[1] + dv[2] * gk[2]);
                        } else if corrected && MAP {
                            // §8: the divergence part v_ij·∇̄W_ij with Gᵠ_ij, the rest of the
                            // grad-h term (½∂W/∂h (v_i·∇h_i + v_j·∇h_j) − v_ij·¼∂W/∂h (∇h_i − ∇h_j))
                            // and S_CE as without KGC.
                            let ghj = self.grad_h[j];
                            let vg = dv[0] * gk[0] + dv[1] * gk[1] + dv[2] * gk[2];
                            let vdh = dv[0] * (ghi[0] - ghj[0])
                                + dv[1] * (ghi[1] - ghj[1])
                                + dv[2] * (ghi[2] - ghj[2]);
                            ar += mj * (vg + dwdh * (0.5 * vgh - 0.25 * vdh)) + vgm * w;
                        } else {
                            ar += continuity_term::<MAP>(mj, fac, vdot, dwdh, vgh, vgm, w);
                        }
                        if !fluid_i {
                            return;
                        }
                        // Momentum (§3.3): pressure, viscosity, S_ME.
                        let inv_rho_j = inv_rho[j];
                        let rr = inv_rho_i * inv_rho_j;
                        if corrected {
                            // The conservative corrected pressure term (src/kgc/pressure.rs):
                            // m_j (p_i Gᵠ_ij − p_j Gᵠ_ji)/(ρ_i ρ_j).
                            let pp =
                                pressure_pair(press[i] * rr, press[j] * rr, gk, &kgc[j], fr, w);
                            for a in 0..3 {
                                ace[a] -= mj * pp[a];
                            }
                        } else {
                            let pfac = -mj * (press[i] + press[j]) * rr;
                            for a in 0..3 {
                                ace[a] += pfac * gk[a];
                            }
                        }
                        let bound_j = j < npb;
                        let (pc, pair) = pair_of(
                            &base,
                            ph.ddt_value,
                            hb,
                            dx,
                            r2,
                            fr,
                            dv,
                            vdot,
                            rhoi,
                            rhoj,
                            inv_rho_j,
                            mj,
                        );
                        let visco = if bound_j {
                            pc.visco_bound
                        } else {
                            pc.visco_fluid
                        };
                        let av = Artificial.ace(&pc, visco, &pair);
                        for a in 0..3 {
                            ace[a] += av[a];
                        }
                        visc_dt = visc_dt.max(hb * vdot.abs() * pair.inv_r2eta);
                        if D::ENABLED {
                            if bound_j {
                                near_bound = true;
                            } else {
                                ar_ddt += if SERIES {
                                    self.ddt.term_series(&pc, &pair, dx[2])
                                } else {
                                    self.ddt.term(&pc, &pair, dx[2])
                                };
                            }
                        }
                        if MAP && !bound_j {
                            // S_ME = −Σ (v_j/m_i)(m_j/ρ_j)(v_j·∇m_j) W_ij.
                            let s = -(mj * inv_rho_j) * vgm * w * inv_mass_i;
                            for a in 0..3 {
                                ace[a] += s * vj[a];
                            }
                        }
                    };
                    if C::ENABLED && fluid_i && lanes_ok {
                        // KGC in lanes (docs/vr.md §8): the pair terms with the coefficients of
                        // this evaluation, and i's moment sums at this state for the next.
                        let fi = focal(i, kgc[i]);
                        let (chunks, kc) = if two_d {
                            ln.gather::<MAP, true, true>(&nb, &sorted, i, g, &ranges, &order, c)
                        } else {
                            ln.gather::<MAP, true, false>(&nb, &sorted, i, g, &ranges, &order, c)
                        };
                        let (s, m) = lanes::corrected_on::<D, C, MAP, SERIES>(
                            avx2,
                            two_d,
                            &base,
                            ph.ddt_value,
                            &self.ddt,
                            &fi,
                            chunks,
                            kc,
                        );
                        (ace, ar, ar_ddt) = (s.ace, s.ar, s.ar_ddt);
                        (near_bound, visc_dt) = (s.near_bound, s.visc_dt);
                        next = self.coeffs_of(i, &m, &inv_rho);
                    } else if C::ENABLED && fluid_i {
                        // KGC in the scalar loop: the pairs gathered, then the pair terms with
                        // the coefficients of this evaluation.
                        self.gather_pairs::<MAP>(i, g, &ranges, &order, c, pairs);
                        let k = kgc[i];
                        for q in pairs.iter() {
                            body(q, k.weight(q.fr, q.w), true);
                        }
                        // i's coefficients at this state, from the same pairs, for the next
                        // evaluation.
                        next = self.kgc_coeffs(i, pairs, &inv_rho);
                    } else if lanes_ok {
                        let fi = focal(i, Coeffs32::IDENTITY);
                        let (chunks, _) =
                            ln.gather::<MAP, false, false>(&nb, &sorted, i, g, &ranges, &order, c);
                        if fluid_i {
                            let s = lanes::fluid_on::<D, MAP, SERIES>(
                                avx2,
                                two_d,
                                &base,
                                ph.ddt_value,
                                &self.ddt,
                                &fi,
                                chunks,
                            );
                            (ace, ar, ar_ddt) = (s.ace, s.ar, s.ar_ddt);
                            (near_bound, visc_dt) = (s.near_bound, s.visc_dt);
                        } else {
                            ar = lanes::bound_on::<MAP>(avx2, two_d, &fi, chunks);
                        }
                    } else {
                        for_neighbour_rows(g, &ranges, c, |rg, _shift| {
                            for &jj in &order[rg] {
                                if let Some(q) = geo(jj as usize) {
                                    body(&q, q.fr, false);
                                }
                            }
                        });
                    }
                    if D::ENABLED && !(D::BOUND_CANCELS && near_bound) {
                        ar += ar_ddt;
                    }
                    (ace, ar, visc_dt, next)
                },
            )
            .collect();
        let mut r = Rates {
            ace: Vec::with_capacity(np),
            ar: Vec::with_capacity(np),
            visc_dt: 0.0,
            kgc_next: Vec::with_capacity(if C::ENABLED { np } else { 0 }),
        };
        for (a, d, v, k) in res {
            r.ace.push(a);
            r.ar.push(d);
            r.visc_dt = r.visc_dt.max(v);
            if C::ENABLED {
                r.kgc_next.push(k);
            }
        }
        r
    }

    /// The pair of particle i with j inside the support 2h̄_ij (j ≠ i; boundary particles
    /// pair only with fluid ones), or None.
    #[inline(always)]
    /// With MAP (Eulerian) ∇̄W_ij carries the grad-h part; without, it is ∇W(r, h̄_ij).
    fn vr_pair<const MAP: bool>(&self, i: usize, j: usize) -> Option<VrPair> {
        let npb = self.p.npb;
        if j == i || (i < npb && j < npb) {
            return None;
        }
        let (pi, pj) = (self.p.pos[i], self.p.pos[j]);
        let dx = [
            (pi[0] - pj[0]) as f32,
            (pi[1] - pj[1]) as f32,
            (pi[2] - pj[2]) as f32,
        ];
        let r2 = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
        let hb = 0.5 * (self.h[i] + self.h[j]);
        if r2 >= 4.0 * hb * hb || r2 < 1e-18 {
            return None;
        }
        let (gi, gj) = if MAP {
            (self.grad_h[i], self.grad_h[j])
        } else {
            ([0.0; 3], [0.0; 3])
        };
        let (w, fac, dwdh, fr) = pair_kernel::<MAP>(dx, r2, hb, self.phys.two_d, gi, gj);
        Some(VrPair {
            j: j as u32,
            dx,
            r2,
            hb,
            w,
            fac,
            dwdh,
            fr,
        })
    }

    /// Replaces `pairs` by the pairs of particle i ([`Self::vr_pair`]) over the cells of `g`
    /// around its cell `c` (`ranges`, `order`: the cell list of this evaluation).
    fn gather_pairs<const MAP: bool>(
        &self,
        i: usize,
        g: &CellGrid,
        ranges: &CellRanges,
        order: &[u32],
        c: [usize; 3],
        pairs: &mut Vec<VrPair>,
    ) {
        pairs.clear();
        for_neighbour_rows(g, ranges, c, |rg, _shift| {
            pairs.extend(
                order[rg]
                    .iter()
                    .filter_map(|&jj| self.vr_pair::<MAP>(i, jj as usize)),
            );
        });
    }

    /// The blended KGC coefficients of fluid particle i (docs/vr.md §8) from its pairs: the
    /// moments of src/kgc/moments.rs with V_j = m_j/ρ_j, W_ij = W(r, h̄_ij), the symmetric VR
    /// gradient ∇̄W_ij of the pair terms (grad-h term included) and the focal point's
    /// V_i W(0, h_i); the coefficients of src/kgc/gradient.rs; the free-surface blend of
    /// src/kgc/blend.rs.
    fn kgc_coeffs(&self, i: usize, pairs: &[VrPair], inv_rho: &[f32]) -> Coeffs32 {
        // V_j W and V_j ∇̄W_ij, in single precision as the lanes sum them.
        fn sums<C: Correction, const TWO_D: bool>(
            pairs: &[VrPair],
            mass: &[f32],
            inv_rho: &[f32],
        ) -> MomentSums {
            let mut s = MomentSums::default();
            for q in pairs {
                let v = mass[q.j as usize] * inv_rho[q.j as usize];
                let vg = [v * q.fr[0], v * q.fr[1], v * q.fr[2]];
                s.add::<C, TWO_D>(q.w * v, vg, q.dx);
            }
            s
        }
        let s = if self.phys.two_d {
            sums::<C, true>(pairs, &self.mass, inv_rho)
        } else {
            sums::<C, false>(pairs, &self.mass, inv_rho)
        };
        self.coeffs_of(i, &s, inv_rho)
    }

    /// The blended coefficients of fluid particle i from its moment sums `s` (over its
    /// pairs; the focal point V_i W(0, h_i) added here).
    fn coeffs_of(&self, i: usize, s: &MomentSums, inv_rho: &[f32]) -> Coeffs32 {
        let Some(order) = C::ORDER else {
            return Coeffs32::default();
        };
        let two_d = self.phys.two_d;
        let axes = [true, !two_d, true];
        let h = self.h[i];
        let w0 = wendland_pair(0.0, 0.0, h, two_d).0 as f64;
        let m = s.moments::<C>(axes, (self.mass[i] * inv_rho[i]) as f64, w0);
        blend::solver_coeffs(&m, order, axes, h as f64)
    }

    fn dt_of(&self, r: &Rates) -> DtChoice {
        let mut amax = 0.0f64;
        let mut vmax = 0.0f64;
        for i in self.p.npb..self.p.pos.len() {
            let a = r.ace[i];
            amax = amax.max(((a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) as f64).sqrt());
        }
        // VelMax over the fluid, or every particle with DtAllParticles (spec §9.2, as the
        // uniform solver: moving walls count).
        let vfrom = if self.phys.dt_all_particles {
            0
        } else {
            self.p.npb
        };
        for v in &self.p.vel[vfrom..] {
            vmax = vmax.max(((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) as f64).sqrt());
        }
        self.rule.dt(amax, vmax, r.visc_dt as f64)
    }

    /// One Symplectic step (spec §9.4) with the resolution re-evaluated after every position
    /// update, then the exclusion of particles that left the domain or the density limits
    /// (spec §8.3). Returns dt and whether the dt rule was clamped at DtMin.
    pub fn advance(&mut self) -> Result<DtChoice> {
        let dt = self.dt_next;
        let half = 0.5 * dt;
        let g = self.phys.gravity;
        let rho0 = self.phys.rhop0;
        let npb = self.p.npb;
        let np = self.p.len();
        // mDBC's boundary densities at n (SlipMode 1: not again before the corrector).
        self.mdbc_correction();
        self.p.pos_m1.copy_from_slice(&self.p.pos);
        self.p.vel_m1.copy_from_slice(&self.p.vel);
        self.p.rhop_m1.copy_from_slice(&self.p.rhop);
        let mut r1 = self.rates();
        self.kgc_lag = std::mem::take(&mut r1.kgc_next);
        let c1 = self.dt_of(&r1);
        let hf = half as f32;
        {
            let p = &mut self.p;
            for i in 0..npb {
                p.rhop[i] = (p.rhop_m1[i] + hf * r1.ar[i]).max(rho0);
            }
            for i in npb..np {
                let a = r1.ace[i];
                p.rhop[i] = p.rhop_m1[i] + hf * r1.ar[i];
                for k in 0..3 {
                    p.vel[i][k] = p.vel_m1[i][k] + hf * (a[k] + g[k]);
                    p.pos[i][k] = p.pos_m1[i][k] + half * p.vel_m1[i][k] as f64;
                }
                if self.phys.two_d {
                    p.vel[i][1] = 0.0;
                }
            }
        }
        self.follow_map(npb..np, half);
        let mut r2 = self.rates();
        self.kgc_lag = std::mem::take(&mut r2.kgc_next);
        let c2 = self.dt_of(&r2);
        let dtf = dt as f32;
        {
            let p = &mut self.p;
            for i in 0..npb {
                let eps = -(r2.ar[i] / p.rhop[i]) * dtf;
                p.rhop[i] = (p.rhop_m1[i] * (2.0 - eps) / (2.0 + eps)).max(rho0);
            }
            for i in npb..np {
                let a = r2.ace[i];
                let eps = -(r2.ar[i] / p.rhop[i]) * dtf;
                p.rhop[i] = p.rhop_m1[i] * (2.0 - eps) / (2.0 + eps);
                let v0 = p.vel_m1[i];
                let mut vn = [0, 1, 2].map(|k| v0[k] + dtf * (a[k] + g[k]));
                if self.phys.two_d {
                    vn[1] = 0.0;
                }
                for k in 0..3 {
                    p.pos[i][k] = p.pos_m1[i][k] + half * (v0[k] as f64 + vn[k] as f64);
                }
                p.vel[i] = vn;
            }
        }
        if let Some(i) = (npb..np)
            .find(|&i| !self.p.rhop[i].is_finite() || self.p.pos[i].iter().any(|x| !x.is_finite()))
        {
            return Err(self.diagnose(&format!(
                "particle idp {} has a non-finite state (density {}, position {:?})",
                self.p.idp[i], self.p.rhop[i], self.p.pos[i]
            )));
        }
        self.follow_map(npb..np, half);
        self.dt_next = c1.dt.min(c2.dt);
        // After the update: damping of the fluid velocities, then the moving boundaries go to
        // t+dt with velocity Δx/dt (spec §9.1 RunMotion, §10.3, §11), as in the uniform
        // solver. Boundary particles keep their mass and h (docs/vr.md §3.6).
        if let Some(d) = &self.damping {
            d.apply(&mut self.p, dt);
        }
        if let Some(m) = self.motion.as_deref_mut() {
            m.apply(&mut self.p, self.time, dt);
            // A rotating body turns its mDBC ghost vectors with it (as the uniform solver).
            if let Some(b) = self.mdbc.as_deref_mut() {
                m.rotate_normals(&self.p, &mut b.ghost);
            }
        }
        self.time += dt;
        self.step += 1;
        self.exclude();
        if self.p.nfluid() == 0 && self.initial_fluid > 0 {
            return Err(self.diagnose("all fluid particles were excluded"));
        }
        Ok(DtChoice {
            dt,
            clamped: c1.clamped || c2.clamped,
        })
    }

    /// Removes the fluid particles outside the domain (motive 1) or the density limits
    /// (motive 2), recording them for PartOut (formulation spec §8.3).
    fn exclude(&mut self) {
        let (lo, hi) = self.domain;
        let npb = self.p.npb;
        let np = self.p.len();
        let mut any = false;
        for i in npb..np {
            let q = self.p.pos[i];
            let r = self.p.rhop[i];
            let m = if (0..3).any(|a| !(q[a] >= lo[a] && q[a] < hi[a])) {
                OUT_POS
            } else if self.rhop_out.is_some_and(|(a, b)| !(r >= a && r <= b)) {
                OUT_RHO
            } else {
                0
            };
            self.motive[i] = m;
            any |= m != 0;
        }
        if !any {
            return;
        }
        let keep = self
            .excluded
            .take_marked(&self.p, &self.motive, &mut self.nout_total);
        self.p.retain(&keep);
        fn f<T: Copy>(v: &mut Vec<T>, keep: &[bool]) {
            let mut k = keep.iter();
            v.retain(|_| *k.next().unwrap());
        }
        f(&mut self.mass, &keep);
        f(&mut self.h, &keep);
        f(&mut self.grad_h, &keep);
        f(&mut self.grad_m, &keep);
        f(&mut self.coef, &keep);
        if let Some(rx) = self.relax.as_mut() {
            f(&mut rx.rate, &keep);
            f(&mut rx.stage_mass, &keep);
            f(&mut rx.stage_h, &keep);
        }
        if self.kgc_lag.len() == keep.len() {
            f(&mut self.kgc_lag, &keep);
        }
        self.motive.clear();
        self.motive.resize(self.p.len(), 0);
    }

    /// A clear diagnosis of a blown-up state: the step, time and the fastest-accelerating or
    /// non-finite particle.
    pub fn diagnose(&self, what: &str) -> Error {
        let npb = self.p.npb;
        let mut worst: Option<(usize, f64)> = None;
        for i in npb..self.p.len() {
            let v = self.p.vel[i];
            let s = ((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) as f64).sqrt();
            let s = if s.is_finite() && self.p.rhop[i].is_finite() {
                s
            } else {
                f64::INFINITY
            };
            if worst.is_none_or(|(_, w)| s > w) {
                worst = Some((i, s));
            }
        }
        let detail = match worst {
            Some((i, s)) => format!(
                "; fastest particle idp {} at ({:.6}, {:.6}, {:.6}): |vel|={s:e}, rhop={}, mass={}, h={}",
                self.p.idp[i],
                self.p.pos[i][0],
                self.p.pos[i][1],
                self.p.pos[i][2],
                self.p.rhop[i],
                self.mass[i],
                self.h[i]
            ),
            None => String::new(),
        };
        Error::Generation(format!(
            "variable-resolution simulation stopped at step {} (t={}): {what}{detail}",
            self.step, self.time
        ))
    }
}

/// One relaxation of mass and h over `dt` (docs/vr.md §10) for the particles `range`: the
/// two stages of [`Relax`] with the targets m* = c_i m(x_i), h* = h(x_i) at the updated
/// positions held over dt, solved exactly; the rates (s − m)/(τ/2) after it are those the next
/// evaluation reads. Each new value is a convex combination of the old ones and the map's
/// (weights e^(−x), x e^(−x) and the rest, x = 2dt/τ), so h stays within the map's range (the
/// time step and the cells of §3.4-3.5 hold).
#[allow(clippy::too_many_arguments)]
fn relax_to_map(
    rx: &mut Relax,
    map: &ResolutionMap,
    pos: &[[f64; 3]],
    coef: &[f32],
    mass: &mut [f32],
    h: &mut [f32],
    range: std::ops::Range<usize>,
    dt: f64,
) {
    // Each stage: τ₂ = τ/2, k = e^(−dt/τ₂). For a target m* held over dt the cascade's exact
    // solution is s' = m* + (s − m*) k, m' = m* + (m − m*) k + (s − m*) (dt/τ₂) k.
    let tau2 = 0.5 * rx.tau;
    let x = dt / tau2;
    let k = (-x).exp() as f32;
    let xk = (x * (-x).exp()) as f32;
    let inv_tau2 = (1.0 / tau2) as f32;
    let first = range.start;
    let target: Vec<(f32, f32)> = pos[range.clone()]
        .par_iter()
        .map(|&p| {
            let r = map.at(p);
            (r.mass as f32, r.h as f32)
        })
        .collect();
    let step = |v: f32, s: f32, t: f32| (t + (s - t) * k, t + (v - t) * k + (s - t) * xk);
    for (n, (m, hm)) in target.into_iter().enumerate() {
        let i = first + n;
        let mt = coef[i] * m;
        (rx.stage_mass[i], mass[i]) = step(mass[i], rx.stage_mass[i], mt);
        (rx.stage_h[i], h[i]) = step(h[i], rx.stage_h[i], hm);
        rx.rate[i] = (
            (rx.stage_h[i] - h[i]) * inv_tau2,
            (rx.stage_mass[i] - mass[i]) * inv_tau2,
        );
    }
}

/// The pair constants of the run that do not depend on h̄ (h, η² and the DDT coefficient are
/// set per pair).
fn pair_base(ph: &VrPhysics) -> PairConsts {
    PairConsts {
        h: 0.0,
        eta2: 0.0,
        cs0: ph.cs0,
        visco_fluid: ph.visco,
        visco_bound: ph.visco * ph.visco_bound_factor,
        ddt_d: 0.0,
        ddt_gz: ph.rhop0 * ph.gravity[2].abs() / ph.b,
        rhop0: ph.rhop0,
        inv_gamma: 1.0 / ph.gamma,
        ddt_series: crate::sph::physics::series_coeffs(1.0 / ph.gamma),
        sps_smag: 0.0,
        sps_blin: 0.0,
    }
}

/// The symmetric VR kernel gradient (docs/vr.md §2) from the pair's `fac` = (∂W/∂r)/r and
/// ∂W/∂h at h̄_ij, x_ij = `dx` and the two ∇h:
/// ∇̄W_ij = fac x_ij + ¼ ∂W/∂h (∇h_i − ∇h_j).
#[inline(always)]
pub(crate) fn symmetric_gradient(
    fac: f32,
    dwdh: f32,
    dx: [f32; 3],
    ghi: [f32; 3],
    ghj: [f32; 3],
) -> [f32; 3] {
    [0, 1, 2].map(|a| fac * dx[a] + 0.25 * dwdh * (ghi[a] - ghj[a]))
}

/// The Wendland C2 kernel at a pair's mean length h̄ (spec §3.1 with the literals of
/// `sph::kernel::Wendland`), with one division: W, fac = (∂W/∂r)/r and
/// ∂W/∂h = −(d W + r ∂W/∂r)/h (docs/vr.md §2).
#[inline(always)]
pub(crate) fn wendland_pair(r: f32, r2: f32, hb: f32, two_d: bool) -> (f32, f32, f32) {
    let inv_h = 1.0 / hb;
    let ih2 = inv_h * inv_h;
    let (aw, bw, dim) = if two_d {
        (0.557 * ih2, -2.7852 * ih2 * ih2, 2.0)
    } else {
        (0.41778 * ih2 * inv_h, -2.08891 * ih2 * ih2 * inv_h, 3.0)
    };
    let q = r * inv_h;
    let wq = 1.0 - 0.5 * q;
    let wq2 = wq * wq;
    let w = aw * (2.0 * q + 1.0) * wq2 * wq2;
    let fac = bw * wq2 * wq;
    (w, fac, -(dim * w + r2 * fac) * inv_h)
}

/// The kernel of a pair inside its support (docs/vr.md §2), as the scalar loop and the lanes
/// of src/vr/lanes.rs evaluate it: (W, fac = (∂W/∂r)/r, ∂W/∂h at h̄_ij, ∇̄W_ij), the gradient
/// with its grad-h part from ∇h_i, ∇h_j with `MAP`, else ∇W(r, h̄_ij) (the ∇h are not read).
#[inline(always)]
pub(crate) fn pair_kernel<const MAP: bool>(
    dx: [f32; 3],
    r2: f32,
    hb: f32,
    two_d: bool,
    ghi: [f32; 3],
    ghj: [f32; 3],
) -> (f32, f32, f32, [f32; 3]) {
    let (w, fac, dwdh) = wendland_pair(r2.sqrt(), r2, hb, two_d);
    let fr = if MAP {
        symmetric_gradient(fac, dwdh, dx, ghi, ghj)
    } else {
        dx.map(|d| fac * d)
    };
    (w, fac, dwdh, fr)
}

/// The continuity term of a pair (docs/vr.md §3.2): m_j fac v_ij·x_ij, and with `MAP` the
/// grad-h term ½ m_j ∂W/∂h (v_i·∇h_i + v_j·∇h_j) (`vgh` is the sum of the rates) and S_CE
/// (v_j·∇m_j) W_ij (`vgm`).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn continuity_term<const MAP: bool>(
    mj: f32,
    fac: f32,
    vdot: f32,
    dwdh: f32,
    vgh: f32,
    vgm: f32,
    w: f32,
) -> f32 {
    if MAP {
        mj * (fac * vdot + 0.5 * dwdh * vgh) + vgm * w
    } else {
        mj * (fac * vdot)
    }
}

/// The pair constants at h̄_ij (`base`: those that do not depend on it) and the [`Pair`] that
/// the artificial viscosity and density diffusion read (docs/vr.md §3.3: η² = 0.01 h̄²,
/// D = 2h̄δc0).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn pair_of(
    base: &PairConsts,
    ddt_value: f32,
    hb: f32,
    dx: [f32; 3],
    r2: f32,
    fr: [f32; 3],
    dv: [f32; 3],
    vdot: f32,
    rho_i: f32,
    rho_j: f32,
    inv_rho_j: f32,
    mass_j: f32,
) -> (PairConsts, Pair) {
    let eta2 = 0.01 * hb * hb;
    let pc = PairConsts {
        h: hb,
        eta2,
        ddt_d: 2.0 * hb * ddt_value * base.cs0,
        ..*base
    };
    let pair = Pair {
        dx,
        r2,
        fr,
        dv,
        dot: vdot,
        rho_i,
        rho_j,
        inv_rho_j,
        inv_r2eta: 1.0 / (r2 + eta2),
        mass_j,
    };
    (pc, pair)
}

/// A VR run with its density-diffusion variant and kernel-gradient correction chosen once.
pub enum VrRun {
    NoDdt(VrSim<crate::sph::physics::NoDdt>),
    Molteni(VrSim<crate::sph::physics::Molteni>),
    Fourtakas(VrSim<crate::sph::physics::Fourtakas>),
    FourtakasFull(VrSim<crate::sph::physics::FourtakasFull>),
    NoDdtKgc1(VrSim<crate::sph::physics::NoDdt, Kgc1>),
    MolteniKgc1(VrSim<crate::sph::physics::Molteni, Kgc1>),
    FourtakasKgc1(VrSim<crate::sph::physics::Fourtakas, Kgc1>),
    FourtakasFullKgc1(VrSim<crate::sph::physics::FourtakasFull, Kgc1>),
    NoDdtKgc2(VrSim<crate::sph::physics::NoDdt, Kgc2>),
    MolteniKgc2(VrSim<crate::sph::physics::Molteni, Kgc2>),
    FourtakasKgc2(VrSim<crate::sph::physics::Fourtakas, Kgc2>),
    FourtakasFullKgc2(VrSim<crate::sph::physics::FourtakasFull, Kgc2>),
}

macro_rules! each {
    ($s:expr, $v:ident => $e:expr) => {
        match $s {
            VrRun::NoDdt($v) => $e,
            VrRun::Molteni($v) => $e,
            VrRun::Fourtakas($v) => $e,
            VrRun::FourtakasFull($v) => $e,
            VrRun::NoDdtKgc1($v) => $e,
            VrRun::MolteniKgc1($v) => $e,
            VrRun::FourtakasKgc1($v) => $e,
            VrRun::FourtakasFullKgc1($v) => $e,
            VrRun::NoDdtKgc2($v) => $e,
            VrRun::MolteniKgc2($v) => $e,
            VrRun::FourtakasKgc2($v) => $e,
            VrRun::FourtakasFullKgc2($v) => $e,
        }
    };
}
pub(crate) use each;

/// Read-only view of the state, whatever the variant.
pub struct VrState<'a> {
    pub pos: &'a [[f64; 3]],
    pub vel: &'a [[f32; 3]],
    pub rhop: &'a [f32],
    pub idp: &'a [u32],
    pub mass: &'a [f32],
    pub h: &'a [f32],
    pub npb: usize,
    pub time: f64,
}

/// Rejects the options the VR integrator does not implement (each named).
pub fn check_options(cfg: &RunConfig, p: &Parameters) -> Result<()> {
    let scheme = cfg.variable_resolution.unwrap_or(VrScheme::Eulerian);
    let bad = |what: String| {
        Err(Error::Usage(format!(
            "VariableResolution={} ({}): {what}",
            scheme.parameter(),
            scheme.name()
        )))
    };
    if cfg.kernel != KernelKind::Wendland {
        return bad("supports Kernel=2 (Wendland) only, found the cubic spline".into());
    }
    if cfg.visco_kind != ViscoKind::Artificial {
        return bad(format!(
            "supports ViscoTreatment=1 (artificial) only, found {}",
            p.visco_treatment
        ));
    }
    if !matches!(cfg.step, StepAlgorithm::Symplectic) {
        return bad("supports StepAlgorithm=2 (Symplectic) only (use -symplectic)".into());
    }
    if cfg.shifting != 0 {
        return bad(format!(
            "Shifting={} is not supported yet (use 0)",
            cfg.shifting
        ));
    }
    if cfg.kgc_walls {
        return bad(
            "KgcWalls=1 (Neumann-by-Dirichlet walls, -kgcwalls:1) is not supported with variable resolution: -kgc:1|2 runs with DBC walls (-kgcwalls:0)"
                .into(),
        );
    }
    if cfg.dt_fixed > 0.0 {
        return bad("DtFixed is not supported".into());
    }
    if cfg.periodic.iter().any(|&x| x) {
        return bad("periodic boundaries are not supported".into());
    }
    Ok(())
}

impl VrRun {
    /// A run of a generated case (tests, tools): every particle from the generation, the
    /// domain unbounded, no density limits.
    pub fn new(case: &crate::case::CaseDef, v: &super::generate::VrCase) -> Result<VrRun> {
        let (st, cfg) = Self::start(case, v)?;
        let mut run = Self::build(st, &cfg)?;
        if cfg.mdbc {
            let nor = v.generated.bound_nor.as_deref().ok_or_else(|| {
                Error::Usage(format!(
                    "{}: Boundary=2 (mDBC) needs <normals> in the case",
                    case.path.display()
                ))
            })?;
            let ghost = crate::sph::sim::mdbc::ghost_vectors(nor);
            each!(&mut run, s => s.set_mdbc(ghost));
        }
        Ok(run)
    }

    /// The start of [`VrRun::new`] and its run options.
    fn start(
        case: &crate::case::CaseDef,
        v: &super::generate::VrCase,
    ) -> Result<(VrStart, RunConfig)> {
        let g = &v.generated;
        let c = &g.constants;
        let cfg = RunConfig::from_parameters(&case.parameters, c.cflnumber)?;
        check_options(&cfg, &case.parameters)?;
        if g.count(crate::generator::BlockKind::Moving) > 0 {
            // The motion driver is built from Case.xml's <motion> by `surge run`
            // (cli/run/support.rs), which runs such cases; this in-memory helper has none.
            return Err(Error::Usage(
                "VrRun::new runs generated cases without moving boundaries: run a VariableResolution=1 case with <motion> through `surge run`, which installs its motion driver".into(),
            ));
        }
        let np = g.np();
        let npb = (np as u64 - g.count(crate::generator::BlockKind::Fluid)) as usize;
        let mut kind = vec![crate::sph::particles::FLUID; np];
        for k in kind.iter_mut().take(npb) {
            *k = crate::sph::particles::FIXED;
        }
        let particles = Particles {
            idp: (0..np as u32).collect(),
            kind,
            pos: g.pos.clone(),
            vel: vec![[0.0; 3]; np],
            rhop: g.rhop.clone(),
            npb,
            ..Default::default()
        };
        let phys = VrPhysics::new(
            &cfg,
            c.data2d,
            c.b,
            c.gamma,
            c.rhop0,
            c.gravity,
            c.cflnumber,
        );
        let mut st = VrStart::unbounded(
            particles,
            v.mass.clone(),
            None,
            v.map.clone(),
            phys,
            case.parameters.coef_dt_min,
            cfg.variable_resolution.unwrap_or(VrScheme::Eulerian),
        );
        st.relax_time = cfg.vr_relax_time;
        Ok((st, cfg))
    }

    /// The run with the DDT variant and the kernel-gradient correction of `cfg` (options
    /// checked by [`check_options`]).
    pub fn build(st: VrStart, cfg: &RunConfig) -> Result<VrRun> {
        use crate::sph::physics::*;
        Ok(match (cfg.kgc, cfg.ddt) {
            (0, 0) => VrRun::NoDdt(VrSim::new(st, NoDdt)?),
            (0, 1) => VrRun::Molteni(VrSim::new(st, Molteni)?),
            (0, 2) => VrRun::Fourtakas(VrSim::new(st, Fourtakas)?),
            (0, _) => VrRun::FourtakasFull(VrSim::new(st, FourtakasFull)?),
            (1, 0) => VrRun::NoDdtKgc1(VrSim::new(st, NoDdt)?),
            (1, 1) => VrRun::MolteniKgc1(VrSim::new(st, Molteni)?),
            (1, 2) => VrRun::FourtakasKgc1(VrSim::new(st, Fourtakas)?),
            (1, _) => VrRun::FourtakasFullKgc1(VrSim::new(st, FourtakasFull)?),
            (_, 0) => VrRun::NoDdtKgc2(VrSim::new(st, NoDdt)?),
            (_, 1) => VrRun::MolteniKgc2(VrSim::new(st, Molteni)?),
            (_, 2) => VrRun::FourtakasKgc2(VrSim::new(st, Fourtakas)?),
            (_, _) => VrRun::FourtakasFullKgc2(VrSim::new(st, FourtakasFull)?),
        })
    }

    pub fn advance(&mut self) -> Result<f64> {
        each!(self, s => s.advance().map(|c| c.dt))
    }

    pub fn state(&self) -> VrState<'_> {
        each!(self, s => VrState {
            pos: &s.p.pos,
            vel: &s.p.vel,
            rhop: &s.p.rhop,
            idp: &s.p.idp,
            mass: &s.mass,
            h: &s.h,
            npb: s.p.npb,
            time: s.time,
        })
    }

    pub fn pressure(&self, rho: f32) -> f32 {
        each!(self, s => s.pressure(rho))
    }

    pub fn map(&self) -> &ResolutionMap {
        each!(self, s => &s.map)
    }
}

impl VrPhysics {
    /// From the run configuration and the case constants.
    pub fn new(
        cfg: &RunConfig,
        two_d: bool,
        b: f64,
        gamma: f64,
        rhop0: f64,
        gravity: [f64; 3],
        cfl: f64,
    ) -> VrPhysics {
        let (b, gamma, rhop0) = (b as f32, gamma as f32, rhop0 as f32);
        VrPhysics {
            two_d,
            b,
            gamma,
            rhop0,
            cs0: (gamma * b / rhop0).sqrt(),
            gravity: gravity.map(|x| x as f32),
            visco: cfg.visco,
            visco_bound_factor: cfg.visco_bound_factor,
            ddt_value: cfg.ddt_value,
            cfl,
            dt_all_particles: cfg.dt_all_particles,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Relax, ResolutionMap, relax_to_map, wendland_pair};
    use crate::sph::kernel::{Kernel, Wendland};

    /// The coefficients the force loop leaves for the next evaluation are those a pass before
    /// the pair terms gives at the same state, bit for bit: an evaluation with carried
    /// coefficients is the same-evaluation one with the field of the previous state, nothing
    /// else (docs/vr.md §8.1 item 4). The refined basin at dp 2 with KGC 1 and 2, after 20
    /// steps (velocities and densities no longer the initial ones).
    #[test]
    fn carried_coefficients_are_those_of_the_pass() {
        use super::{VrRun, VrSim};
        use crate::kgc::correction::{Correction, Kgc1, Kgc2};
        use crate::sph::physics::Fourtakas;
        fn check<C: Correction>(k: i32) {
            let def = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("xml_cases/StillWaterVR2D_Def.xml");
            let opts = crate::case::LoadOptions { dp: Some(2.0) };
            let mut case = crate::case::CaseDef::load(&def, &opts).unwrap();
            case.parameters.kgc = k;
            let v = crate::vr::generate::generate_eulerian(&case).unwrap();
            let (st, _) = VrRun::start(&case, &v).unwrap();
            let mut sim = VrSim::<Fourtakas, C>::new(st, Fourtakas).unwrap();
            for _ in 0..20 {
                sim.advance().unwrap();
            }
            assert!(sim.p.vel.iter().any(|v| v[2] != 0.0), "kgc {k}: at rest");
            // The pass at this state, then the same state with its result carried.
            sim.kgc_lag.clear();
            let pass = sim.rates();
            assert_eq!(pass.kgc_next.len(), sim.p.len());
            sim.kgc_lag = pass.kgc_next.clone();
            let carried = sim.rates();
            assert_eq!(carried.kgc_next, pass.kgc_next, "kgc {k}: coefficients");
            assert_eq!(carried.ace, pass.ace, "kgc {k}: accelerations");
            assert_eq!(carried.ar, pass.ar, "kgc {k}: density rates");
            // And the field is not the identity (the test would not see a lag otherwise).
            let npb = sim.p.npb;
            assert!(
                pass.kgc_next[npb..].iter().any(|c| c.a != [0.0; 3]),
                "kgc {k}"
            );
        }
        check::<Kgc1>(1);
        check::<Kgc2>(2);
    }

    /// The hydrostatic residual of the generated distribution (docs/vr.md §7.1): at t = 0 the
    /// water of compat's refined flat tank (compat/cases/PistonTankVR2D_Def.xml, coarse dp
    /// 0.05 m, the paddle at rest at t = 0, so a fixed wall here) is hydrostatic, so the pressure acceleration plus
    /// gravity should vanish. Over interior particles (1 < x < 3 m and z 0.14-0.42 m: under
    /// the refined surface, across the band; and the same depths at 6 < x < 9 m, the uniform
    /// coarse water past the band) it does not, and most of what is left is the band's: this
    /// test measures it with the solver's own evaluation and bounds it. Before the band's
    /// relaxation (src/vr/relax.rs, docs/vr.md §4.1 item 1b) it was rms 1.88, max 5.37 m/s².
    #[test]
    fn hydrostatic_residual_of_the_generated_band() {
        use super::{VrRun, VrSim};
        use crate::kgc::correction::NoKgc;
        use crate::sph::physics::Fourtakas;
        // The piston at rest at t = 0 is a fixed wall: the case without its <motion>.
        let text = std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("compat/cases/PistonTankVR2D_Def.xml"),
        )
        .unwrap();
        let (a, b) = (
            text.find("<motion>").unwrap(),
            text.find("</motion>").unwrap(),
        );
        let tmp = tempfile::tempdir().unwrap();
        let def = tmp.path().join("Still_Def.xml");
        std::fs::write(&def, format!("{}{}", &text[..a], &text[b + 9..])).unwrap();
        let opts = crate::case::LoadOptions { dp: Some(0.05) };
        let case = crate::case::CaseDef::load(&def, &opts).unwrap();
        let v = crate::vr::generate::generate_eulerian(&case).unwrap();
        let (st, _) = VrRun::start(&case, &v).unwrap();
        let sim = VrSim::<Fourtakas, NoKgc>::new(st, Fourtakas).unwrap();
        let r = sim.rates();
        let g = sim.phys.gravity;
        let stats = |x0: f64, x1: f64| -> (f64, f64, usize) {
            let (mut s2, mut max, mut n) = (0.0f64, 0.0f64, 0usize);
            for i in sim.p.npb..sim.p.len() {
                let p = sim.p.pos[i];
                if p[0] > x0 && p[0] < x1 && p[2] > 0.14 && p[2] < 0.42 {
                    let a: f64 = (0..3)
                        .map(|k| ((r.ace[i][k] + g[k]) as f64).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    s2 += a * a;
                    max = max.max(a);
                    n += 1;
                }
            }
            ((s2 / n as f64).sqrt(), max, n)
        };
        let band = stats(1.0, 3.0);
        let uniform = stats(6.0, 9.0);
        eprintln!(
            "residual |dv/dt| band (rms, max, n) {band:?}, uniform coarse {uniform:?}; relaxation {:?}",
            v.relaxed
        );
        // The uniform coarse water is GenCase's lattice with the hydrostatic densities: its
        // residual is the lattice's discretisation error of the pressure gradient (measured
        // rms 0.17, max 0.35 m/s²; bounded at about 3x, since it is the reference, not the
        // subject).
        assert!(uniform.2 > 100 && band.2 > 400, "{band:?} {uniform:?}");
        assert!(
            uniform.0 < 0.5 && uniform.1 < 1.0,
            "uniform water: {uniform:?}"
        );
        // The band: measured rms 0.456, max 1.12 m/s² with the relaxation (2.7x the uniform
        // water's rms; 1.88 / 5.37 without it, docs/vr.md §7.1); bounds about 10% above, so
        // that a change making it worse fails. The target is the uniform water's.
        assert!(band.0 < 0.5 && band.1 < 1.25, "band: {band:?}");
        // The relaxation moved the band and reduced its gradient moment.
        let r = v.relaxed;
        assert!(r.moved > 500 && r.after < 0.25 * r.before, "{r:?}");
    }

    /// The lanes of src/vr/lanes.rs against the scalar pair loop: every pair term is the same
    /// f32 sequence, so only the order of the sums differs. Both schemes, 2D and 3D, with
    /// and without density diffusion, on a state with a velocity field (so that viscosity,
    /// S_CE, S_ME and the grad-h rates are not zero).
    #[test]
    fn lanes_are_the_scalar_pair_loop() {
        use super::{Ddt, PairConsts, PairPath, Rates, VrRun, VrSim, pair_base};
        use crate::kgc::correction::NoKgc;
        use crate::sph::physics::{Fourtakas, NoDdt};
        use crate::vr::scheme::VrScheme;
        fn rates_of<D: Ddt>(sim: &mut VrSim<D>, path: PairPath) -> Rates {
            sim.pair_path = path;
            sim.rates()
        }
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        // The bundled piston tank without its <motion> and <special> (the piston at rest is a
        // wall): coefsound 10 in shallow water, so that the DDT series does not hold for
        // every pair (the lanes leave those pairs to the scalar term).
        let tmp = tempfile::tempdir().unwrap();
        let mut text = std::fs::read_to_string(root.join("xml_cases/PistonTankVR2D_Def.xml"));
        let text = text.as_mut().unwrap();
        for tag in ["motion", "special"] {
            let a = text.find(&format!("<{tag}>")).unwrap();
            let b = text.find(&format!("</{tag}>")).unwrap() + tag.len() + 3;
            text.replace_range(a..b, "");
        }
        let still = tmp.path().join("StillTank_Def.xml");
        std::fs::write(&still, &text).unwrap();
        let check = |def: &std::path::Path, dp: f64, scheme: VrScheme, ddt: bool, series: bool| {
            if ddt {
                check_on(def, dp, scheme, Fourtakas, series)
            } else {
                check_on(def, dp, scheme, NoDdt, series)
            }
        };
        fn check_on<D: Ddt>(
            def: &std::path::Path,
            dp: f64,
            scheme: VrScheme,
            ddt: D,
            series: bool,
        ) {
            let stem = def.file_stem().unwrap().to_string_lossy();
            let opts = crate::case::LoadOptions { dp: Some(dp) };
            let case = crate::case::CaseDef::load(def, &opts).unwrap();
            let v = crate::vr::generate::generate_eulerian(&case).unwrap();
            let (mut st, _) = VrRun::start(&case, &v).unwrap();
            st.scheme = scheme;
            let mut sim = VrSim::<D, NoKgc>::new(st, ddt).unwrap();
            let c = PairConsts {
                h: sim.map.h_max() as f32,
                ..pair_base(&sim.phys)
            };
            // The evaluation's SERIES (every pair takes the DDT series).
            let all_series = D::ENABLED && crate::sph::physics::series_ok(&c);
            assert_eq!(all_series, series, "{stem}: DDT series");
            // A density perturbation of 2%, at rest (the fluid's density rate is then the
            // density diffusion alone, so that a DDT pair the lanes missed would show), then
            // with a smooth velocity field of about 1 m/s (viscosity, S_CE, S_ME and the
            // grad-h rates).
            perturb_density(&mut sim.p);
            for moving in [false, true] {
                if moving {
                    set_velocity_field(&mut sim.p, sim.phys.two_d);
                }
                let what = format!("{stem} {scheme:?} DDT {} moving {moving}", D::ENABLED);
                compare(&mut sim, &what);
            }
        }
        fn compare<D: Ddt>(sim: &mut VrSim<D>, what: &str) {
            let scalar = rates_of(sim, PairPath::Scalar);
            let npb = sim.p.npb;
            for path in [PairPath::Auto, PairPath::BatchBaseline] {
                let l = rates_of(sim, path);
                // A max over the same pair terms: exactly the scalar one.
                assert_eq!(l.visc_dt, scalar.visc_dt, "{what} {path:?}: dt term");
                let mut differs = false;
                // Boundary and fluid apart: the boundary's density rates (DBC walls under the
                // moving fluid) are far larger than the fluid's.
                for (kind, range) in [("boundary", 0..npb), ("fluid", npb..sim.p.len())] {
                    let (mut da, mut sa, mut dr, mut sr) = (0.0f32, 0.0f32, 0.0f32, 0.0f32);
                    for i in range {
                        for k in 0..3 {
                            da = da.max((l.ace[i][k] - scalar.ace[i][k]).abs());
                            sa = sa.max(scalar.ace[i][k].abs());
                        }
                        dr = dr.max((l.ar[i] - scalar.ar[i]).abs());
                        sr = sr.max(scalar.ar[i].abs());
                    }
                    eprintln!(
                        "{what} {path:?} {kind}: max |Δace| {da:e} of {sa}, max |Δar| {dr:e} of {sr}"
                    );
                    // The same terms summed in another order: a difference of the order of
                    // the f32 rounding of sums of some 30-100 terms, each up to about ten
                    // times the result (pressure terms of opposite signs); bounded at 1e-5
                    // of the largest value of its kind (measured: below 1e-6). A wrong or
                    // missing term (S_CE, S_ME, grad-h, DDT, viscosity) is of the order of
                    // the field itself; the smallest checked, the DDT pairs beyond the
                    // series in the piston tank at rest, add up to 0.9% of its fluid's
                    // largest density rate (measured with them left out of the lanes).
                    assert!(da <= 1e-5 * sa, "{what} {path:?} {kind}: ace {da} of {sa}");
                    assert!(dr <= 1e-5 * sr, "{what} {path:?} {kind}: ar {dr} of {sr}");
                    differs |= da > 0.0 || dr > 0.0;
                }
                // And the lanes did run: a sum in another order differs somewhere.
                assert!(differs, "{what} {path:?}: bitwise equal");
            }
        }
        let basin_2d = root.join("xml_cases/StillWaterVR2D_Def.xml");
        let basin_3d = root.join("xml_cases/StillWaterVR3D_Def.xml");
        for scheme in [VrScheme::Eulerian, VrScheme::Lagrangian] {
            check(&basin_2d, 1.0, scheme, true, true);
            check(&basin_2d, 1.0, scheme, false, false);
            check(&basin_3d, 2.0, scheme, true, true);
            check(&still, 0.05, scheme, true, false);
        }
    }

    /// The fluid's density perturbed by 2% (a smooth field), for the lane tests.
    fn perturb_density(p: &mut crate::sph::particles::Particles) {
        for i in p.npb..p.len() {
            let x = p.pos[i];
            p.rhop[i] *= 1.0 + 0.02 * (0.7 * x[0] + 0.3 * x[2]).sin() as f32;
        }
    }

    /// A smooth fluid velocity field of about 1 m/s (viscosity, S_CE, S_ME and the grad-h
    /// rates nonzero), for the lane tests.
    fn set_velocity_field(p: &mut crate::sph::particles::Particles, two_d: bool) {
        for i in p.npb..p.len() {
            let x = p.pos[i];
            p.vel[i] = [
                (0.3 * x[2]).sin() as f32,
                if two_d {
                    0.0
                } else {
                    0.2 * (0.5 * x[0]).cos() as f32
                },
                (0.4 * x[0]).cos() as f32,
            ];
        }
    }

    /// The corrected lanes (KGC 1 and 2) are the scalar corrected loop (docs/vr.md §8.1): the
    /// coefficients the force loop leaves for the next evaluation equal the scalar ones up to
    /// the order of the moment sums, so do the rates of an evaluation whose coefficients come
    /// from the moment pass before it (up to those coefficients' rounding), and with the same carried
    /// coefficients the accelerations and density rates equal the scalar ones up to the order
    /// of the pair sums. Both schemes, the refined basins in 2D and 3D, on a state with a
    /// density perturbation and a velocity field.
    #[test]
    fn corrected_lanes_are_the_scalar_corrected_loop() {
        use super::{PairPath, VrRun, VrSim};
        use crate::kgc::correction::{Correction, Kgc1, Kgc2};
        use crate::sph::physics::Fourtakas;
        use crate::vr::scheme::VrScheme;
        fn check<C: Correction>(def: &str, dp: f64, scheme: VrScheme) {
            let def = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(def);
            let opts = crate::case::LoadOptions { dp: Some(dp) };
            let case = crate::case::CaseDef::load(&def, &opts).unwrap();
            let v = crate::vr::generate::generate_eulerian(&case).unwrap();
            let (mut st, _) = VrRun::start(&case, &v).unwrap();
            st.scheme = scheme;
            let mut sim = VrSim::<Fourtakas, C>::new(st, Fourtakas).unwrap();
            perturb_density(&mut sim.p);
            set_velocity_field(&mut sim.p, sim.phys.two_d);
            let what = format!("{} {scheme:?} order {:?}", def.display(), C::ORDER);
            let npb = sim.p.npb;
            fn run<C: Correction>(
                sim: &mut VrSim<Fourtakas, C>,
                path: PairPath,
                carried: &[crate::kgc::gradient::Coeffs32],
            ) -> super::Rates {
                sim.pair_path = path;
                sim.kgc_lag = carried.to_vec();
                sim.rates()
            }
            // The pass (no carried coefficients), then the same state with the scalar
            // coefficients carried.
            let scalar_pass = run(&mut sim, PairPath::Scalar, &[]);
            let carried = scalar_pass.kgc_next.clone();
            let scalar = run(&mut sim, PairPath::Scalar, &carried);
            for path in [PairPath::Auto, PairPath::BatchBaseline] {
                let pass = run(&mut sim, path, &[]);
                let lanes = run(&mut sim, path, &carried);
                // The coefficients: ñ ≈ 1 and |ã| h ≲ 1, sums of some 30-100 moment terms in
                // another order, f32 (measured below 1e-5 absolute); a missing or wrong
                // moment term (the focal point, a neighbour kind, ∇̄W's grad-h part) moves
                // them by 1e-2 or more.
                let mut dk = 0.0f32;
                for i in npb..sim.p.len() {
                    let h = sim.h[i];
                    for k in 0..3 {
                        for (a, b) in [(&pass, &scalar_pass), (&lanes, &scalar)] {
                            let (ka, kb) = (a.kgc_next[i], b.kgc_next[i]);
                            dk = dk.max((ka.n[k] - kb.n[k]).abs());
                            dk = dk.max((ka.a[k] - kb.a[k]).abs() * h);
                        }
                    }
                }
                eprintln!("{what} {path:?}: max coefficient difference {dk:e}");
                assert!(dk <= 1e-4, "{what} {path:?}: coefficients differ by {dk}");
                // The pass's rates use the coefficients of the moment pass before the pair
                // terms (`lanes::moments_on` against the scalar `kgc_coeffs`).
                let (mut dp_, mut sp_) = (0.0f32, 0.0f32);
                for i in npb..sim.p.len() {
                    for k in 0..3 {
                        dp_ = dp_.max((pass.ace[i][k] - scalar_pass.ace[i][k]).abs());
                        sp_ = sp_.max(scalar_pass.ace[i][k].abs());
                    }
                }
                eprintln!("{what} {path:?}: pass max |Δace| {dp_:e} of {sp_}");
                // The coefficients differ by their rounding (above, 2e-6) and multiply
                // pressure terms up to about ten times the result: 1e-4 of the largest value
                // (a moment pass that missed a term moves ñ, ã by 1e-2, the rates by more).
                assert!(
                    dp_ <= 1e-4 * sp_,
                    "{what} {path:?}: pass ace {dp_} of {sp_}"
                );
                let (mut da, mut sa, mut dr, mut sr) = (0.0f32, 0.0f32, 0.0f32, 0.0f32);
                for i in npb..sim.p.len() {
                    for k in 0..3 {
                        da = da.max((lanes.ace[i][k] - scalar.ace[i][k]).abs());
                        sa = sa.max(scalar.ace[i][k].abs());
                    }
                    dr = dr.max((lanes.ar[i] - scalar.ar[i]).abs());
                    sr = sr.max(scalar.ar[i].abs());
                }
                eprintln!("{what} {path:?}: max |Δace| {da:e} of {sa}, max |Δar| {dr:e} of {sr}");
                // As in `lanes_are_the_scalar_pair_loop`: the same terms in another order, of
                // the f32 rounding of sums of terms up to about ten times the result; a
                // wrong or missing term is of the order of the field itself.
                assert!(da <= 1e-5 * sa, "{what} {path:?}: ace {da} of {sa}");
                assert!(dr <= 1e-5 * sr, "{what} {path:?}: ar {dr} of {sr}");
                assert!(da > 0.0 || dr > 0.0, "{what} {path:?}: bitwise equal");
                assert_eq!(lanes.visc_dt, scalar.visc_dt, "{what} {path:?}: dt term");
            }
        }
        for scheme in [VrScheme::Eulerian, VrScheme::Lagrangian] {
            check::<Kgc1>("xml_cases/StillWaterVR2D_Def.xml", 1.0, scheme);
            check::<Kgc2>("xml_cases/StillWaterVR2D_Def.xml", 1.0, scheme);
            check::<Kgc1>("xml_cases/StillWaterVR3D_Def.xml", 2.0, scheme);
            check::<Kgc2>("xml_cases/StillWaterVR3D_Def.xml", 2.0, scheme);
        }
    }

    /// The relaxation of docs/vr.md §10 integrates the two stages of τ/2 exactly for a
    /// particle that stays put: from s = m = m0, after t = n dt the mass is
    /// m* + (m0 − m*)(1 + t/τ₂) e^(−t/τ₂) (τ₂ = τ/2), its rate (s − m)/τ₂ =
    /// −(m0 − m*)(t/τ₂²) e^(−t/τ₂), h the same, and both stay between their start and the
    /// map's value.
    #[test]
    fn relaxation_is_the_two_stage_cascade_to_the_map() {
        use crate::vr::map::MapBox;
        let map = ResolutionMap {
            dp0: 0.1,
            h_over_dp: 1.2 * 2f64.sqrt(),
            rhop0: 1000.0,
            dim: 2,
            boxes: vec![MapBox {
                min: [0.0, 0.0, 0.0],
                max: [1.0, 0.0, 1.0],
                ln_ratio: 2f64.ln(),
                band: 0.34,
                buffsizeh: 2.0,
            }],
        };
        // Inside the box (fine), in its band, outside (coarse); each starts from another
        // zone's resolution, as a particle carried there.
        let pos = [[0.5, 0.0, 0.5], [1.1, 0.0, 0.5], [2.0, 0.0, 0.5]];
        let coef = [1.02f32, 0.97, 1.0];
        let start = [map.at(pos[2]), map.at(pos[0]), map.at(pos[1])];
        let m0: Vec<f32> = start.iter().map(|r| r.mass as f32).collect();
        let h0: Vec<f32> = start.iter().map(|r| r.h as f32).collect();
        let (mut mass, mut h) = (m0.clone(), h0.clone());
        let tau = 0.5;
        let mut rx = Relax {
            tau,
            rate: vec![(0.0, 0.0); 3],
            stage_mass: m0.clone(),
            stage_h: h0.clone(),
        };
        let (dt, n) = (1e-3, 700);
        for _ in 0..n {
            relax_to_map(&mut rx, &map, &pos, &coef, &mut mass, &mut h, 0..3, dt);
        }
        let tau2 = 0.5 * tau;
        let t = n as f64 * dt;
        let e = (-t / tau2).exp();
        let (lag, slope) = ((1.0 + t / tau2) * e, t / (tau2 * tau2) * e);
        for i in 0..3 {
            let r = map.at(pos[i]);
            let mt = coef[i] as f64 * r.mass;
            let want_m = mt + (m0[i] as f64 - mt) * lag;
            let want_h = r.h + (h0[i] as f64 - r.h) * lag;
            // f32 state updated 700 times: 700 roundings of 6e-8 relative, with room (1e-5).
            assert!(
                (mass[i] as f64 - want_m).abs() < 1e-5 * mt,
                "{i}: m {} vs {want_m}",
                mass[i]
            );
            assert!(
                (h[i] as f64 - want_h).abs() < 1e-5 * r.h,
                "{i}: h {} vs {want_h}",
                h[i]
            );
            // The rate is the difference s − m of two f32 values of about mt over τ₂, so it
            // carries their accumulated rounding (the 1e-5 of mt above) over τ₂; 1e-4 leaves
            // room for both values' errors and the f32 divide.
            let (rh, rm) = rx.rate[i];
            let (want_rm, want_rh) = (-(m0[i] as f64 - mt) * slope, -(h0[i] as f64 - r.h) * slope);
            assert!(
                (rm as f64 - want_rm).abs() < 1e-4 * mt / tau2,
                "{i}: rate m {rm} vs {want_rm}"
            );
            assert!(
                (rh as f64 - want_rh).abs() < 1e-4 * r.h / tau2,
                "{i}: rate h {rh} vs {want_rh}"
            );
            let (lo, hi) = (h0[i].min(r.h as f32), h0[i].max(r.h as f32));
            assert!(
                h[i] >= lo && h[i] <= hi,
                "{i}: h {} outside [{lo}, {hi}]",
                h[i]
            );
            // Moved: 77% of the way after 1.4 τ (the test is not vacuous).
            assert!((mass[i] - m0[i]).abs() as f64 > 0.7 * (mt - m0[i] as f64).abs());
        }
    }

    #[test]
    fn pair_kernel_is_the_solver_kernel() {
        // The per-pair kernel equals `sph::kernel::Wendland` (f32 rounding: 1e-5 relative of
        // the value at r = 0 / the largest |fac|), and ∂W/∂h equals its central difference in
        // h (step 1e-3 h in f64 arithmetic on the same formula: 1e-4 relative).
        for two_d in [true, false] {
            for hb in [0.02f32, 0.0339, 1.41] {
                let k = Wendland::new(hb, two_d);
                let (w0, f0, _) = wendland_pair(0.0, 0.0, hb, two_d);
                for n in 0..40 {
                    let r = 2.0 * hb * n as f32 / 40.0;
                    let (w, fac, dwdh) = wendland_pair(r, r * r, hb, two_d);
                    assert!((w - k.w(r)).abs() <= 1e-5 * w0, "{two_d} {hb} {r}: w");
                    assert!(
                        (fac - k.fac(r)).abs() <= 1e-5 * f0.abs(),
                        "{two_d} {hb} {r}"
                    );
                    let wh = |h: f64| {
                        let (d, a) = if two_d { (2, 0.557) } else { (3, 0.41778) };
                        let q = r as f64 / h;
                        a / h.powi(d) * (1.0 + 2.0 * q) * (1.0 - 0.5 * q).powi(4)
                    };
                    let dh = 1e-3 * hb as f64;
                    let fd = (wh(hb as f64 + dh) - wh(hb as f64 - dh)) / (2.0 * dh);
                    let scale = w0 as f64 / hb as f64;
                    assert!(
                        (dwdh as f64 - fd).abs() <= 1e-4 * scale,
                        "{two_d} {hb} {r}: dW/dh {dwdh} vs {fd}"
                    );
                }
            }
        }
    }
}
