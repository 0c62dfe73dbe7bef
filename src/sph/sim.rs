//! One simulation: particles, neighbour lists and integrator state, advanced step by step
//! (formulation spec §9). Generic over kernel, viscosity, density diffusion and shifting, so the
//! choice is made once per run; the integrator (Verlet or Symplectic) is chosen per run too.
use super::cells::{CellGrid, CellRanges};
use super::config::{RunConfig, StepAlgorithm};
use super::eos::Tait;
use super::interaction::{self, Forces, Input, PairPath};
use super::kernel::Kernel;
use super::particles::{FLUID, Particles, Scratch};
use super::periodic::Periodicity;
use super::physics::{Ddt, PairConsts, Viscosity};
use super::timestep::{DtChoice, DtRule};
use crate::error::{Error, Result};
use crate::kgc::correction::{Correction, NoKgc};
use rayon::prelude::*;

/// Neumann-by-Dirichlet walls of the corrected solver (a child module: it sets the wall
/// pressures in the simulation's own buffers).
#[path = "kgc_walls.rs"]
pub mod kgc_walls;
/// mDBC boundary densities (`Boundary=2`), a child module for the same reason.
#[path = "mdbc.rs"]
pub mod mdbc;

/// Physical constants of the run, as the solver keeps them (f32, spec §3.5).
#[derive(Debug, Clone, Copy)]
pub struct Physical {
    pub two_d: bool,
    pub h: f32,
    pub b: f32,
    pub gamma: f32,
    pub rhop0: f32,
    pub cs0: f32,
    pub massbound: f32,
    pub massfluid: f32,
    pub gravity: [f32; 3],
    pub dp: f64,
}

/// Why a particle was excluded (PartOut `Motive`).
pub const OUT_POS: u8 = 1;
pub const OUT_RHO: u8 = 2;
pub const OUT_MOV: u8 = 3;

/// Particles excluded since the last PART.
#[derive(Debug, Default, Clone)]
pub struct ExcludedBuf {
    pub idp: Vec<u32>,
    pub pos: Vec<[f64; 3]>,
    pub vel: Vec<[f32; 3]>,
    pub rhop: Vec<f32>,
    pub motive: Vec<u8>,
}

impl ExcludedBuf {
    /// Records every particle of `p` whose `motive` is non-zero (counting it in
    /// `nout_total[motive]`) and returns the mask of the particles to keep.
    pub fn take_marked(
        &mut self,
        p: &Particles,
        motive: &[u8],
        nout_total: &mut [u64; 4],
    ) -> Vec<bool> {
        let mut keep = vec![true; p.len()];
        for (i, k) in keep.iter_mut().enumerate() {
            let m = motive[i];
            if m != 0 {
                *k = false;
                self.idp.push(p.idp[i]);
                self.pos.push(p.pos[i]);
                self.vel.push(p.vel[i]);
                self.rhop.push(p.rhop[i]);
                self.motive.push(m);
                nout_total[m as usize] += 1;
            }
        }
        keep
    }
    pub fn len(&self) -> usize {
        self.idp.len()
    }
    pub fn is_empty(&self) -> bool {
        self.idp.is_empty()
    }
    pub fn clear(&mut self) {
        self.idp.clear();
        self.pos.clear();
        self.vel.clear();
        self.rhop.clear();
        self.motive.clear();
    }
    pub fn count(&self, m: u8) -> usize {
        self.motive.iter().filter(|&&x| x == m).count()
    }
}

/// Statistics of one step.
#[derive(Debug, Clone, Copy, Default)]
pub struct StepInfo {
    pub dt: f64,
    pub dt_clamped: bool,
}

/// `C` is the kernel-gradient correction (src/kgc; the uncorrected solver by default).
pub struct Sim<K: Kernel, V: Viscosity, D: Ddt, const SHIFT: bool, C: Correction = NoKgc> {
    pub cfg: RunConfig,
    pub phys: Physical,
    pub p: Particles,
    pub map_min: [f64; 3],
    pub map_max: [f64; 3],
    pub time: f64,
    pub step: u64,
    pub excluded: ExcludedBuf,
    /// Cumulative exclusions by motive.
    pub nout_total: [u64; 4],
    pub initial_fluid: usize,
    kernel: K,
    visc: V,
    ddt: D,
    _kgc: C,
    eos: Tait,
    dt_rule: DtRule,
    consts: PairConsts,
    grid: CellGrid,
    bound_cells: CellRanges,
    fluid_cells: CellRanges,
    press: Vec<f32>,
    inv_rho: Vec<f32>,
    p_rho: Vec<f32>,
    tensile: Vec<f32>,
    forces: Forces,
    /// KGC: the blended coefficients of every particle from the last force evaluation, used
    /// by the next one (docs/kgc.md §8.3; empty without KGC, and when the next evaluation
    /// must compute them by its pre-pass).
    kgc_lag: Vec<crate::kgc::gradient::Coeffs32>,
    kgc_tmp: Vec<crate::kgc::gradient::Coeffs32>,
    /// The form of the pair loop: [`PairPath::Auto`], or what the environment variable
    /// `SURGE_PAIR_PATH` (`scalar` or `batch-baseline`, for tests and benchmarks only) or
    /// [`Sim::set_pair_path`] asks for.
    pair_path: PairPath,
    motive: Vec<u8>,
    keys: Vec<u32>,
    perm: Vec<u32>,
    scratch: Scratch,
    verlet_step: u32,
    pub symplectic_dt_pre: f64,
    pub mov_limit: f64,
    /// Moving boundaries and wave paddles (§10); None when the case has none.
    motion: Option<Box<crate::motion::MotionDriver>>,
    /// Damping zones (§11); None when the case has none.
    damping: Option<super::damping::Damping>,
    /// Neumann-by-Dirichlet walls of the corrected solver (`KgcWalls=1`; src/sph/kgc_walls.rs).
    kgc_walls: kgc_walls::WallState,
    /// mDBC (`Boundary=2`, src/sph/mdbc.rs); None with DBC.
    mdbc: Option<Box<mdbc::Mdbc>>,
}

impl<K: Kernel, V: Viscosity, D: Ddt, const SHIFT: bool, C: Correction> Sim<K, V, D, SHIFT, C> {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        cfg: RunConfig,
        phys: Physical,
        mut p: Particles,
        map_min: [f64; 3],
        map_max: [f64; 3],
        time: f64,
        kernel: K,
        visc: V,
        ddt: D,
    ) -> Result<Self> {
        let h = phys.h;
        let cs0 = phys.cs0;
        let dt_min = if cfg.dt_min > 0.0 {
            cfg.dt_min
        } else {
            cfg.coef_dt_min * h as f64 / cs0 as f64
        };
        let dt_ini = if cfg.dt_ini > 0.0 {
            cfg.dt_ini
        } else {
            h as f64 / cs0 as f64
        };
        let dp = phys.dp as f32;
        let dp_sps = if phys.two_d {
            (2.0 * dp * dp).sqrt() / 2.0
        } else {
            (3.0 * dp * dp).sqrt() / 3.0
        };
        let consts = PairConsts {
            h,
            eta2: (0.1 * h) * (0.1 * h),
            cs0,
            visco_fluid: cfg.visco,
            visco_bound: cfg.visco * cfg.visco_bound_factor,
            ddt_d: 2.0 * h * cfg.ddt_value * cs0,
            ddt_gz: phys.rhop0 * phys.gravity[2].abs() / phys.b,
            rhop0: phys.rhop0,
            inv_gamma: 1.0 / phys.gamma,
            ddt_series: super::physics::series_coeffs(1.0 / phys.gamma),
            sps_smag: (2.0 / 3.0) * (0.12 * dp_sps) * (0.12 * dp_sps),
            sps_blin: (2.0 / 3.0) * 0.0066 * dp_sps * dp_sps,
        };
        let scell = 2.0 * h as f64;
        // Cells of h searched ±2 test fewer candidates than cells of 2h searched ±1 (about 12%
        // faster on the 3D dam break, `cargo bench --bench solver`); results are identical.
        if phys.two_d && cfg.periodic[1] {
            return Err(Error::Usage(
                "periodicity in y is not allowed in a 2D case".into(),
            ));
        }
        let (csize, reach) = if cfg.half_cells {
            (0.5 * scell, 2)
        } else {
            (scell, 1)
        };
        let per = Periodicity::new(cfg.periodic, cfg.periodic_cross);
        let grid = CellGrid::with_periodicity(map_min, map_max, csize, phys.two_d, reach, per)
            .map_err(Error::Usage)?;
        let n = p.len();
        p.vel_m1 = p.vel.clone();
        p.rhop_m1 = p.rhop.clone();
        p.pos_m1 = p.pos.clone();
        if V::SPS {
            p.tau = vec![[0.0; 6]; n];
        }
        let initial_fluid = p.nfluid();
        let mut s = Sim {
            dt_rule: DtRule {
                h: h as f64,
                cs0: cs0 as f64,
                cfl: cfg.cfl as f64,
                dt_min,
                dt_fixed: cfg.dt_fixed,
            },
            symplectic_dt_pre: dt_ini,
            cfg,
            phys,
            p,
            map_min,
            map_max,
            time,
            step: 0,
            excluded: ExcludedBuf::default(),
            nout_total: [0; 4],
            initial_fluid,
            kernel,
            visc,
            ddt,
            _kgc: C::default(),
            eos: Tait::new(phys.b, phys.rhop0, phys.gamma),
            consts,
            grid,
            bound_cells: CellRanges::default(),
            fluid_cells: CellRanges::default(),
            press: Vec::new(),
            inv_rho: Vec::new(),
            p_rho: Vec::new(),
            tensile: Vec::new(),
            forces: Forces::default(),
            kgc_lag: Vec::new(),
            kgc_tmp: Vec::new(),
            pair_path: pair_path_from_env(),
            motive: vec![0; n],
            keys: Vec::new(),
            perm: Vec::new(),
            scratch: Scratch::default(),
            verlet_step: 0,
            mov_limit: 0.9 * scell,
            motion: None,
            damping: None,
            kgc_walls: kgc_walls::WallState::default(),
            mdbc: None,
        };
        // Particles outside the domain at the start are excluded like any other.
        s.check_out_all();
        s.divide()?;
        Ok(s)
    }

    pub fn dt_min(&self) -> f64 {
        self.dt_rule.dt_min
    }

    /// Installs the moving-boundary driver and the damping zones of the case.
    pub fn set_specials(
        &mut self,
        motion: Option<crate::motion::MotionDriver>,
        damping: Option<super::damping::Damping>,
    ) {
        self.motion = motion.map(Box::new);
        self.damping = damping.filter(|d| !d.zones.is_empty());
    }

    /// Marks fluid particles outside the domain or density limits (after an update).
    fn check_out_all(&mut self) {
        let (lo, hi) = (self.map_min, self.map_max);
        let per = Periodicity::new(self.cfg.periodic, self.cfg.periodic_cross);
        let lim = self.cfg.rhop_out;
        let npb = self.p.npb;
        let pos = &self.p.pos;
        let rhop = &self.p.rhop;
        self.motive[npb..]
            .par_iter_mut()
            .enumerate()
            .for_each(|(ii, m)| {
                let i = ii + npb;
                if *m != 0 {
                    return;
                }
                let q = pos[i];
                // Periodic axes have no outside (positions are wrapped), except NaN.
                let inside =
                    |a: usize| (q[a] >= lo[a] && q[a] < hi[a]) || (per[a] && q[a].is_finite());
                if (0..3).any(|a| !inside(a)) {
                    *m = OUT_POS;
                } else if let Some((a, b)) = lim {
                    let r = rhop[i];
                    if !(r >= a && r <= b) {
                        *m = OUT_RHO;
                    }
                }
            });
    }

    /// Removes excluded particles (recording them) and re-sorts both ranges by cell.
    fn divide(&mut self) -> Result<()> {
        if self.motive.iter().any(|&m| m != 0) {
            let keep = self
                .excluded
                .take_marked(&self.p, &self.motive, &mut self.nout_total);
            if self.kgc_lag.len() == self.p.len() {
                super::particles::retain(&mut self.kgc_lag, &keep);
            } else {
                self.kgc_lag.clear();
            }
            self.p.retain(&keep);
            self.motive.clear();
            self.motive.resize(self.p.len(), 0);
        }
        let npb = self.p.npb;
        let np = self.p.len();
        let ncells = self.grid.count();
        for (first, last, fluid) in [(0, npb, false), (npb, np, true)] {
            self.keys.clear();
            let g = &self.grid;
            self.keys.extend(
                self.p.pos[first..last]
                    .iter()
                    .map(|&q| g.key(g.coords(q)) as u32),
            );
            let r = CellRanges::build(&self.keys, ncells, first, &mut self.perm);
            let perm = std::mem::take(&mut self.perm);
            self.p.permute(first, &perm, &mut self.scratch);
            if C::ENABLED && fluid && self.kgc_lag.len() == np {
                super::particles::apply(&mut self.kgc_lag, first, &perm, &mut self.kgc_tmp);
            }
            self.perm = perm;
            if fluid {
                self.fluid_cells = r;
            } else {
                self.bound_cells = r;
            }
        }
        Ok(())
    }

    fn compute_forces(&mut self) {
        let eos = self.eos;
        let n = self.p.len();
        self.press.resize(n, 0.0);
        self.inv_rho.resize(n, 0.0);
        self.p_rho.resize(n, 0.0);
        self.press
            .par_iter_mut()
            .zip(self.inv_rho.par_iter_mut())
            .zip(self.p_rho.par_iter_mut())
            .zip(self.p.rhop.par_iter())
            .with_min_len(4096)
            .for_each(|(((pr, ir), prr), &r)| {
                let p = eos.pressure(r);
                *pr = p;
                *ir = 1.0 / r;
                *prr = p / r;
            });
        if C::ENABLED && self.cfg.kgc_walls {
            self.neumann_walls();
        }
        if K::TENSILE {
            self.tensile.resize(n, 0.0);
            self.tensile
                .par_iter_mut()
                .zip(self.press.par_iter())
                .zip(self.p.rhop.par_iter())
                .with_min_len(4096)
                .for_each(|((t, &p), &r)| *t = interaction::tensile_r(p, r));
        }
        let mut forces = std::mem::take(&mut self.forces);
        interaction::compute_on::<K, V, D, SHIFT, C>(
            self.kernel,
            self.visc,
            self.ddt,
            &self.input(),
            &mut forces,
            self.pair_path,
        );
        self.forces = forces;
        if C::ENABLED {
            // The coefficients of this evaluation's state, for the next one (docs/kgc.md §8.3).
            std::mem::swap(&mut self.kgc_lag, &mut self.forces.kgc_next);
        }
        if V::SPS {
            // τ̂ of this evaluation is used by the next one (§6.2).
            let npb = self.p.npb;
            self.p.tau[npb..].copy_from_slice(&self.forces.tau_new[npb..]);
        }
    }

    /// Sets the form of the pair loop (tests and benchmarks that compare the forms).
    pub fn set_pair_path(&mut self, path: PairPath) {
        self.pair_path = path;
    }

    /// The form of the pair loop in use.
    pub fn pair_path(&self) -> PairPath {
        self.pair_path
    }

    /// The forces of the last evaluation.
    pub fn forces_ref(&self) -> &Forces {
        &self.forces
    }

    /// Evaluates the forces at the current state without advancing (operator tests, tools).
    pub fn forces_now(&mut self) -> &Forces {
        // With KGC, the coefficients of this state (the pre-pass), not the carried ones.
        self.kgc_lag.clear();
        self.compute_forces();
        &self.forces
    }

    /// The forces at the current state as [`Sim::advance`] evaluates them: with KGC, with the
    /// coefficients carried from the last evaluation (docs/kgc.md §8.3).
    pub fn forces_carried(&mut self) -> &Forces {
        self.compute_forces();
        &self.forces
    }

    /// What the interaction reads, borrowed from the simulation.
    fn input(&self) -> Input<'_> {
        Input {
            grid: &self.grid,
            bound_cells: &self.bound_cells,
            fluid_cells: &self.fluid_cells,
            pos: &self.p.pos,
            vel: &self.p.vel,
            rhop: &self.p.rhop,
            press: &self.press,
            inv_rho: &self.inv_rho,
            p_rho: &self.p_rho,
            tau: &self.p.tau,
            tensile: &self.tensile,
            kind: &self.p.kind,
            npb: self.p.npb,
            massbound: self.phys.massbound,
            massfluid: self.phys.massfluid,
            c: self.consts,
            two_d: self.phys.two_d,
            shift_mode: self.cfg.shifting,
            kgc: &self.kgc_lag,
        }
    }

    /// Pairs evaluated by one force computation at the current state (benchmarks).
    pub fn pair_count(&mut self) -> u64 {
        self.compute_forces();
        interaction::count_pairs(&self.input())
    }

    /// dt from the forces just computed (§9.2).
    fn dt_variable(&self) -> Result<DtChoice> {
        let npb = self.p.npb;
        let ace_max = self.forces.ace[npb..]
            .par_iter()
            .map(|a| ((a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) as f64).sqrt())
            .reduce(|| 0.0, f64::max);
        let vfrom = if self.cfg.dt_all_particles { 0 } else { npb };
        let vel_max = self.p.vel[vfrom..]
            .par_iter()
            .map(|v| ((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) as f64).sqrt())
            .reduce(|| 0.0, f64::max);
        let visc_max = self
            .forces
            .visc_dt
            .par_iter()
            .map(|&v| v as f64)
            .reduce(|| 0.0, f64::max);
        let c = self.dt_rule.dt(ace_max, vel_max, visc_max);
        if !c.dt.is_finite() || !(c.dt > 0.0) {
            return Err(self.diagnose(&format!(
                "the time step is not finite (dt={}, AceMax={ace_max}, VelMax={vel_max})",
                c.dt
            )));
        }
        Ok(c)
    }

    /// A clear diagnosis of a blown-up state: which particle, which quantity, which step.
    pub fn diagnose(&self, what: &str) -> Error {
        let npb = self.p.npb;
        let mut worst = None;
        let mut worst_a = -1.0f64;
        for i in npb..self.p.len() {
            let a = self.forces.ace.get(i).copied().unwrap_or([0.0; 3]);
            let m = ((a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) as f64).sqrt();
            let bad = !m.is_finite() || !self.p.rhop[i].is_finite();
            if bad || m > worst_a {
                worst_a = if bad { f64::INFINITY } else { m };
                worst = Some(i);
                if bad {
                    break;
                }
            }
        }
        let detail = match worst {
            Some(i) => format!(
                "; worst particle idp {} at ({:.6}, {:.6}, {:.6}): |ace|={:e}, rhop={}, vel=({}, {}, {})",
                self.p.idp[i],
                self.p.pos[i][0],
                self.p.pos[i][1],
                self.p.pos[i][2],
                worst_a,
                self.p.rhop[i],
                self.p.vel[i][0],
                self.p.vel[i][1],
                self.p.vel[i][2]
            ),
            None => String::new(),
        };
        Error::Generation(format!(
            "simulation stopped at step {} (t={}): {what}{detail}",
            self.step, self.time
        ))
    }

    /// Shifting displacement of fluid particle i (§6.5).
    #[inline]
    fn shift_dr(&self, i: usize, dt: f64) -> [f64; 3] {
        if !SHIFT || !self.forces.shift_ok[i] || self.p.kind[i] != FLUID {
            return [0.0; 3];
        }
        let v = self.p.vel[i];
        let vmod = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let mut u = dt as f32 * self.cfg.shift_coef * self.phys.h * vmod;
        let tfs = self.cfg.shift_tfs;
        if tfs > 0.0 {
            let div = self.forces.shift_div[i];
            let dim = if self.phys.two_d { 2.0 } else { 3.0 };
            if div < tfs {
                u = 0.0;
            } else {
                u *= (div - tfs) / (dim - tfs);
            }
        }
        let g = self.forces.shift_g[i];
        let lim = (0.1 * self.phys.dp) as f32;
        [0, 1, 2].map(|a| (u * g[a]).clamp(-lim, lim) as f64)
    }

    /// Advances one time step.
    pub fn advance(&mut self) -> Result<StepInfo> {
        let info = match self.cfg.step {
            StepAlgorithm::Verlet { steps } => self.step_verlet(steps)?,
            StepAlgorithm::Symplectic => self.step_symplectic()?,
        };
        // After the update: damping of fluid velocities, then the moving boundaries go to
        // t+dt with velocity Δx/dt (§9.1 RunMotion, §10.3, §11).
        if let Some(d) = &self.damping {
            d.apply(&mut self.p, info.dt);
        }
        if let Some(m) = self.motion.as_deref_mut() {
            m.apply(&mut self.p, self.time, info.dt);
            if let Some(b) = self.mdbc.as_deref_mut() {
                m.rotate_normals(&self.p, &mut b.ghost);
            }
        }
        self.time += info.dt;
        self.step += 1;
        self.divide()?;
        if self.p.nfluid() == 0 && self.initial_fluid > 0 {
            return Err(self.diagnose("all fluid particles were excluded"));
        }
        if self.cfg.min_fluid_stop > 0.0
            && (self.p.nfluid() as f64) < self.cfg.min_fluid_stop * self.initial_fluid as f64
        {
            return Err(self.diagnose(&format!(
                "fluid particles dropped below MinFluidStop={} of the initial fluid",
                self.cfg.min_fluid_stop
            )));
        }
        Ok(info)
    }

    fn step_verlet(&mut self, nsteps: u32) -> Result<StepInfo> {
        self.mdbc_correction();
        self.compute_forces();
        let c = self.dt_variable()?;
        let dt = c.dt;
        self.verlet_step += 1;
        let euler = self.verlet_step >= nsteps;
        if euler {
            self.verlet_step = 0;
        }
        let g = self.phys.gravity;
        let rho0 = self.phys.rhop0;
        let npb = self.p.npb;
        let dtf = dt as f32;
        let twodt = 2.0 * dtf;
        let shifts: Vec<[f64; 3]> = if SHIFT {
            (npb..self.p.len()).map(|i| self.shift_dr(i, dt)).collect()
        } else {
            Vec::new()
        };
        let mov_limit = self.mov_limit;
        let lim = self.cfg.rhop_out;
        let (lo, hi) = (self.map_min, self.map_max);
        let per = Periodicity::new(self.cfg.periodic, self.cfg.periodic_cross);
        let two_d = self.phys.two_d;
        let p = &mut self.p;
        let f = &self.forces;
        // Boundaries: density only, velocity zero (fixed walls).
        for i in 0..npb {
            let r = if euler {
                p.rhop[i] + dtf * f.ar[i]
            } else {
                p.rhop_m1[i] + twodt * f.ar[i]
            };
            p.rhop_m1[i] = p.rhop[i];
            p.rhop[i] = r.max(rho0);
            p.vel[i] = [0.0; 3];
        }
        let (pos_f, vel_f, velm1_f, rho_f, rhom1_f, mot_f) = (
            &mut p.pos[npb..],
            &mut p.vel[npb..],
            &mut p.vel_m1[npb..],
            &mut p.rhop[npb..],
            &mut p.rhop_m1[npb..],
            &mut self.motive[npb..],
        );
        pos_f
            .par_iter_mut()
            .zip(vel_f.par_iter_mut())
            .zip(velm1_f.par_iter_mut())
            .zip(rho_f.par_iter_mut())
            .zip(rhom1_f.par_iter_mut())
            .zip(mot_f.par_iter_mut())
            .enumerate()
            .for_each(|(ii, (((((pos, vel), vm1), rho), rm1), mot))| {
                let i = ii + npb;
                let a = f.ace[i];
                let at = [a[0] + g[0], a[1] + g[1], a[2] + g[2]];
                let v = *vel;
                let mut d = [0.0f64; 3];
                for k in 0..3 {
                    d[k] = v[k] as f64 * dt + 0.5 * at[k] as f64 * dt * dt;
                }
                if SHIFT {
                    let s = shifts[ii];
                    for k in 0..3 {
                        d[k] += s[k];
                    }
                }
                if two_d {
                    d[1] = 0.0;
                }
                let (vn, rn) = if euler {
                    (
                        [v[0] + dtf * at[0], v[1] + dtf * at[1], v[2] + dtf * at[2]],
                        *rho + dtf * f.ar[i],
                    )
                } else {
                    (
                        [
                            vm1[0] + twodt * at[0],
                            vm1[1] + twodt * at[1],
                            vm1[2] + twodt * at[2],
                        ],
                        *rm1 + twodt * f.ar[i],
                    )
                };
                *vm1 = v;
                *rm1 = *rho;
                *vel = if two_d { [vn[0], 0.0, vn[2]] } else { vn };
                *rho = rn;
                let q = wrap([pos[0] + d[0], pos[1] + d[1], pos[2] + d[2]], lo, hi, per);
                *pos = q;
                *mot = out_motive(q, rn, d, lo, hi, lim, mov_limit);
            });
        Ok(StepInfo {
            dt,
            dt_clamped: c.clamped,
        })
    }

    fn step_symplectic(&mut self) -> Result<StepInfo> {
        let dt = self.symplectic_dt_pre;
        let half = 0.5 * dt;
        let g = self.phys.gravity;
        let rho0 = self.phys.rhop0;
        let two_d = self.phys.two_d;
        // mDBC's boundary densities at n (not again before the corrector, src/sph/mdbc.rs).
        self.mdbc_correction();
        // State n.
        self.p.pos_m1.copy_from_slice(&self.p.pos);
        self.p.vel_m1.copy_from_slice(&self.p.vel);
        self.p.rhop_m1.copy_from_slice(&self.p.rhop);
        // Predictor.
        self.compute_forces();
        let c1 = self.dt_variable()?;
        {
            let npb = self.p.npb;
            let p = &mut self.p;
            let f = &self.forces;
            let hf = half as f32;
            for i in 0..npb {
                p.rhop[i] = (p.rhop_m1[i] + hf * f.ar[i]).max(rho0);
            }
            let lim = self.cfg.rhop_out;
            let (lo, hi) = (self.map_min, self.map_max);
            let per = Periodicity::new(self.cfg.periodic, self.cfg.periodic_cross);
            let mov_limit = self.mov_limit;
            p.pos[npb..]
                .par_iter_mut()
                .zip(p.vel[npb..].par_iter_mut())
                .zip(p.rhop[npb..].par_iter_mut())
                .zip(self.motive[npb..].par_iter_mut())
                .enumerate()
                .for_each(|(ii, (((pos, vel), rho), mot))| {
                    let i = ii + npb;
                    let a = f.ace[i];
                    let v0 = p.vel_m1[i];
                    *rho = p.rhop_m1[i] + hf * f.ar[i];
                    let mut vn = [
                        v0[0] + hf * (a[0] + g[0]),
                        v0[1] + hf * (a[1] + g[1]),
                        v0[2] + hf * (a[2] + g[2]),
                    ];
                    if two_d {
                        vn[1] = 0.0;
                    }
                    *vel = vn;
                    let d = [0, 1, 2].map(|k| half * v0[k] as f64);
                    let q0 = p.pos_m1[i];
                    let q = wrap([q0[0] + d[0], q0[1] + d[1], q0[2] + d[2]], lo, hi, per);
                    *pos = q;
                    *mot = out_motive(q, *rho, d, lo, hi, lim, mov_limit);
                });
        }
        self.divide()?;
        // Corrector.
        self.compute_forces();
        let c2 = self.dt_variable()?;
        let npb = self.p.npb;
        let shifts: Vec<[f64; 3]> = if SHIFT {
            (npb..self.p.len()).map(|i| self.shift_dr(i, dt)).collect()
        } else {
            Vec::new()
        };
        {
            let p = &mut self.p;
            let f = &self.forces;
            let dtf = dt as f32;
            for i in 0..npb {
                let eps = -(f.ar[i] / p.rhop[i]) * dtf;
                p.rhop[i] = (p.rhop_m1[i] * (2.0 - eps) / (2.0 + eps)).max(rho0);
                p.vel[i] = [0.0; 3];
            }
            let lim = self.cfg.rhop_out;
            let (lo, hi) = (self.map_min, self.map_max);
            let per = Periodicity::new(self.cfg.periodic, self.cfg.periodic_cross);
            let mov_limit = self.mov_limit;
            p.pos[npb..]
                .par_iter_mut()
                .zip(p.vel[npb..].par_iter_mut())
                .zip(p.rhop[npb..].par_iter_mut())
                .zip(self.motive[npb..].par_iter_mut())
                .enumerate()
                .for_each(|(ii, (((pos, vel), rho), mot))| {
                    let i = ii + npb;
                    let a = f.ace[i];
                    let eps = -(f.ar[i] / *rho) * dtf;
                    let rn = p.rhop_m1[i] * (2.0 - eps) / (2.0 + eps);
                    let v0 = p.vel_m1[i];
                    let mut vn = [
                        v0[0] + dtf * (a[0] + g[0]),
                        v0[1] + dtf * (a[1] + g[1]),
                        v0[2] + dtf * (a[2] + g[2]),
                    ];
                    if two_d {
                        vn[1] = 0.0;
                    }
                    let mut d = [0, 1, 2].map(|k| half * (v0[k] as f64 + vn[k] as f64));
                    if SHIFT {
                        let s = shifts[ii];
                        for k in 0..3 {
                            d[k] += s[k];
                        }
                    }
                    if two_d {
                        d[1] = 0.0;
                    }
                    let q0 = p.pos_m1[i];
                    let q = wrap([q0[0] + d[0], q0[1] + d[1], q0[2] + d[2]], lo, hi, per);
                    *pos = q;
                    *vel = vn;
                    *rho = rn;
                    *mot = out_motive(q, rn, d, lo, hi, lim, mov_limit);
                });
        }
        self.symplectic_dt_pre = c1.dt.min(c2.dt);
        Ok(StepInfo {
            dt,
            dt_clamped: c1.clamped || c2.clamped,
        })
    }
}

/// Brings a position that left through a periodic end back in by one period (§8.4).
#[inline(always)]
fn wrap(q: [f64; 3], lo: [f64; 3], hi: [f64; 3], periodic: Periodicity) -> [f64; 3] {
    periodic.wrap(q, lo, hi)
}

/// Exclusion rule after an update (§8.3), priority pos > rho > mov; NaN positions are out.
#[inline(always)]
fn out_motive(
    q: [f64; 3],
    rho: f32,
    d: [f64; 3],
    lo: [f64; 3],
    hi: [f64; 3],
    lim: Option<(f32, f32)>,
    mov_limit: f64,
) -> u8 {
    if (0..3).any(|a| !(q[a] >= lo[a] && q[a] < hi[a])) {
        return OUT_POS;
    }
    if lim.is_some_and(|(a, b)| !(rho >= a && rho <= b)) {
        return OUT_RHO;
    }
    if d.iter().any(|x| x.abs() > mov_limit) {
        return OUT_MOV;
    }
    0
}

/// `SURGE_PAIR_PATH` (for tests and benchmarks only): `scalar` forces the scalar pair loop,
/// `batch-baseline` the batched lanes without AVX2; unset (or `auto`) is [`PairPath::Auto`].
pub(crate) fn pair_path_from_env() -> PairPath {
    match std::env::var("SURGE_PAIR_PATH").as_deref() {
        Ok("scalar") => PairPath::Scalar,
        Ok("batch-baseline") => PairPath::BatchBaseline,
        _ => PairPath::Auto,
    }
}
