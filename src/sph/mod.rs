//! The SPH core: the DualSPHysics 5.4 weakly-compressible formulation
//! (../shared/specs/dsph_formulation_spec.md §2-9).
//!
//! * [`kernel`] Wendland C2 and cubic spline; [`eos`] Tait; [`physics`] viscosity and density
//!   diffusion pair terms; [`cells`] neighbour search; [`interaction`] the force loop;
//!   [`timestep`] the dt rule; [`sim`] Verlet and Symplectic integration, exclusion;
//!   [`config`] the run options; [`run`] the output loop.
pub mod cells;
pub mod config;
pub mod damping;
pub mod eos;
pub mod interaction;
pub mod kernel;
mod kgc_batch;
mod kgc_pass;
mod pair_batch;
pub mod particles;
pub mod periodic;
pub mod physics;
pub mod run;
pub mod setup;
pub mod sim;
pub mod timestep;

use crate::error::{Error, Result};
use crate::kgc::correction::{Correction, Kgc1, Kgc2, NoKgc};
use config::{KernelKind, RunConfig, ViscoKind};
use kernel::{Cubic, Kernel, Wendland};
use particles::Particles;
use physics::{
    Artificial, Ddt, Fourtakas, FourtakasFull, Laminar, LaminarSps, Molteni, NoDdt, Viscosity,
};
use sim::{ExcludedBuf, Physical, Sim, StepInfo};

/// A running simulation, whatever its compile-time specialisation.
pub trait Stepper: Send {
    fn advance(&mut self) -> Result<StepInfo>;
    fn time(&self) -> f64;
    fn step(&self) -> u64;
    fn particles(&self) -> &Particles;
    fn take_excluded(&mut self) -> ExcludedBuf;
    fn symplectic_dt_pre(&self) -> Option<f64>;
    fn dt_min(&self) -> f64;
    fn nout_total(&self) -> [u64; 4];
    fn diagnose(&self, what: &str) -> Error;
    fn map(&self) -> ([f64; 3], [f64; 3]);
    /// Pairs one force evaluation computes at the current state (for benchmarks).
    fn pair_count(&mut self) -> u64;
    /// Per-particle float arrays written into every Part file after `Rhop` (variable
    /// resolution: `Mass` and `Hvar`, docs/vr.md §5), in the order of `particles()`. None for
    /// the uniform solver.
    fn extra_arrays(&self) -> Vec<(&'static str, &[f32])> {
        Vec::new()
    }
    /// Installs the moving-boundary driver and damping zones (§10, §11).
    fn set_specials(
        &mut self,
        motion: Option<crate::motion::MotionDriver>,
        damping: Option<damping::Damping>,
    );
    /// Marks slip walls by Idp (`KgcSlipMkBound`, with `KgcWalls=1`; src/sph/kgc_walls.rs).
    fn set_kgc_slip(&mut self, slip: Vec<bool>);
    /// Switches mDBC on (`Boundary=2`, src/sph/mdbc.rs) with the ghost vectors by Idp;
    /// an error for solvers without it.
    fn set_mdbc(&mut self, _ghost: Vec<[f32; 3]>) -> Result<()> {
        Err(Error::Usage(
            "Boundary=2 (mDBC) is not available with this solver: run with -dbc".into(),
        ))
    }
    /// The mDBC ghost vectors by Idp (the PartExtra files' `Normals`); None without mDBC.
    fn mdbc_ghosts(&self) -> Option<&[[f32; 3]]> {
        None
    }
    /// The forces at the current state computed with the pair loop in form `path`, without
    /// advancing (tests that compare the forms; None for solvers without the choice).
    fn forces_on(&mut self, _path: interaction::PairPath) -> Option<&interaction::Forces> {
        None
    }
    /// [`Stepper::forces_on`] as [`Stepper::advance`] evaluates them: with KGC, the pairs
    /// use the coefficients carried from the last evaluation (docs/kgc.md §8.3) instead of
    /// those of this state.
    fn forces_carried_on(&mut self, _path: interaction::PairPath) -> Option<&interaction::Forces> {
        None
    }
}

impl<K: Kernel, V: Viscosity, D: Ddt, const SH: bool, C: Correction> Stepper
    for Sim<K, V, D, SH, C>
{
    fn advance(&mut self) -> Result<StepInfo> {
        Sim::advance(self)
    }
    fn time(&self) -> f64 {
        self.time
    }
    fn step(&self) -> u64 {
        self.step
    }
    fn particles(&self) -> &Particles {
        &self.p
    }
    fn take_excluded(&mut self) -> ExcludedBuf {
        std::mem::take(&mut self.excluded)
    }
    fn symplectic_dt_pre(&self) -> Option<f64> {
        matches!(self.cfg.step, config::StepAlgorithm::Symplectic).then_some(self.symplectic_dt_pre)
    }
    fn dt_min(&self) -> f64 {
        Sim::dt_min(self)
    }
    fn nout_total(&self) -> [u64; 4] {
        self.nout_total
    }
    fn diagnose(&self, what: &str) -> Error {
        Sim::diagnose(self, what)
    }
    fn map(&self) -> ([f64; 3], [f64; 3]) {
        (self.map_min, self.map_max)
    }
    fn pair_count(&mut self) -> u64 {
        Sim::pair_count(self)
    }
    fn set_specials(
        &mut self,
        motion: Option<crate::motion::MotionDriver>,
        damping: Option<damping::Damping>,
    ) {
        Sim::set_specials(self, motion, damping)
    }
    fn set_kgc_slip(&mut self, slip: Vec<bool>) {
        Sim::set_kgc_slip(self, slip)
    }
    fn set_mdbc(&mut self, ghost: Vec<[f32; 3]>) -> Result<()> {
        Sim::set_mdbc(self, ghost);
        Ok(())
    }
    fn mdbc_ghosts(&self) -> Option<&[[f32; 3]]> {
        self.mdbc().map(|m| m.ghost.as_slice())
    }
    fn forces_on(&mut self, path: interaction::PairPath) -> Option<&interaction::Forces> {
        let keep = self.pair_path();
        self.set_pair_path(path);
        self.forces_now();
        self.set_pair_path(keep);
        Some(self.forces_ref())
    }
    fn forces_carried_on(&mut self, path: interaction::PairPath) -> Option<&interaction::Forces> {
        let keep = self.pair_path();
        self.set_pair_path(path);
        self.forces_carried();
        self.set_pair_path(keep);
        Some(self.forces_ref())
    }
}

#[allow(clippy::too_many_arguments)]
fn with_kgc<K: Kernel, V: Viscosity, D: Ddt, const SH: bool>(
    cfg: RunConfig,
    phys: Physical,
    p: Particles,
    map: ([f64; 3], [f64; 3]),
    time: f64,
    k: K,
    v: V,
    d: D,
) -> Result<Box<dyn Stepper>> {
    Ok(Box::new(Sim::<K, V, D, SH, NoKgc>::new(
        cfg, phys, p, map.0, map.1, time, k, v, d,
    )?))
}

/// The corrected solver (`-kgc:1|2`) is specialised for a subset of the options only: each
/// combination is a separate monomorphised force loop, and all of them would triple the build.
/// Kernel: both; viscosity: artificial or laminar; DDT: none or Fourtakas (2); no shifting.
fn build_kgc(
    cfg: RunConfig,
    phys: Physical,
    p: Particles,
    map: ([f64; 3], [f64; 3]),
    time: f64,
) -> Result<Box<dyn Stepper>> {
    fn order<K: Kernel, V: Viscosity, D: Ddt>(
        cfg: RunConfig,
        phys: Physical,
        p: Particles,
        map: ([f64; 3], [f64; 3]),
        time: f64,
        (k, v, d): (K, V, D),
    ) -> Result<Box<dyn Stepper>> {
        Ok(if cfg.kgc == 1 {
            Box::new(Sim::<K, V, D, false, Kgc1>::new(
                cfg, phys, p, map.0, map.1, time, k, v, d,
            )?)
        } else {
            Box::new(Sim::<K, V, D, false, Kgc2>::new(
                cfg, phys, p, map.0, map.1, time, k, v, d,
            )?)
        })
    }
    fn ddt<K: Kernel, V: Viscosity>(
        cfg: RunConfig,
        phys: Physical,
        p: Particles,
        map: ([f64; 3], [f64; 3]),
        time: f64,
        k: K,
        v: V,
    ) -> Result<Box<dyn Stepper>> {
        match cfg.ddt {
            0 => order(cfg, phys, p, map, time, (k, v, NoDdt)),
            2 => order(cfg, phys, p, map, time, (k, v, Fourtakas)),
            m => Err(Error::Usage(format!(
                "-kgc:{} is available with density diffusion 0 or 2 (DensityDT={m} is not supported with the correction yet)",
                cfg.kgc
            ))),
        }
    }
    fn visco<K: Kernel>(
        cfg: RunConfig,
        phys: Physical,
        p: Particles,
        map: ([f64; 3], [f64; 3]),
        time: f64,
        k: K,
    ) -> Result<Box<dyn Stepper>> {
        match cfg.visco_kind {
            ViscoKind::Artificial => ddt(cfg, phys, p, map, time, k, Artificial),
            ViscoKind::Laminar => ddt(cfg, phys, p, map, time, k, Laminar),
            ViscoKind::LaminarSps => Err(Error::Usage(format!(
                "-kgc:{} is not supported with laminar+SPS viscosity (ViscoTreatment=3) yet",
                cfg.kgc
            ))),
        }
    }
    if cfg.shifting > 0 {
        return Err(Error::Usage(format!(
            "-kgc:{} is not supported with shifting (Shifting={}) yet",
            cfg.kgc, cfg.shifting
        )));
    }
    match cfg.kernel {
        KernelKind::Wendland => {
            let k = Wendland::new(phys.h, phys.two_d);
            visco(cfg, phys, p, map, time, k)
        }
        KernelKind::Cubic => {
            let k = Cubic::new(phys.h, phys.two_d);
            visco(cfg, phys, p, map, time, k)
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn with_shift<K: Kernel, V: Viscosity, D: Ddt>(
    cfg: RunConfig,
    phys: Physical,
    p: Particles,
    map: ([f64; 3], [f64; 3]),
    time: f64,
    k: K,
    v: V,
    d: D,
) -> Result<Box<dyn Stepper>> {
    if cfg.shifting > 0 {
        with_kgc::<K, V, D, true>(cfg, phys, p, map, time, k, v, d)
    } else {
        with_kgc::<K, V, D, false>(cfg, phys, p, map, time, k, v, d)
    }
}

fn with_ddt<K: Kernel, V: Viscosity>(
    cfg: RunConfig,
    phys: Physical,
    p: Particles,
    map: ([f64; 3], [f64; 3]),
    time: f64,
    k: K,
    v: V,
) -> Result<Box<dyn Stepper>> {
    match cfg.ddt {
        0 => with_shift(cfg, phys, p, map, time, k, v, NoDdt),
        1 => with_shift(cfg, phys, p, map, time, k, v, Molteni),
        2 => with_shift(cfg, phys, p, map, time, k, v, Fourtakas),
        _ => with_shift(cfg, phys, p, map, time, k, v, FourtakasFull),
    }
}

fn with_visco<K: Kernel>(
    cfg: RunConfig,
    phys: Physical,
    p: Particles,
    map: ([f64; 3], [f64; 3]),
    time: f64,
    k: K,
) -> Result<Box<dyn Stepper>> {
    match cfg.visco_kind {
        ViscoKind::Artificial => with_ddt(cfg, phys, p, map, time, k, Artificial),
        ViscoKind::Laminar => with_ddt(cfg, phys, p, map, time, k, Laminar),
        ViscoKind::LaminarSps => with_ddt(cfg, phys, p, map, time, k, LaminarSps),
    }
}

/// Builds the simulation specialised for the options of the run (chosen once here).
pub fn build(
    cfg: RunConfig,
    phys: Physical,
    p: Particles,
    map: ([f64; 3], [f64; 3]),
    time: f64,
) -> Result<Box<dyn Stepper>> {
    if cfg.variable_resolution.is_some() {
        return Err(Error::Usage(
            "VariableResolution=1|2: the variable-resolution schemes are built by surge::vr::stepper::build (per-particle mass and h), not by sph::build".into(),
        ));
    }
    if cfg.kgc != 0 {
        return build_kgc(cfg, phys, p, map, time);
    }
    match cfg.kernel {
        KernelKind::Wendland => {
            let k = Wendland::new(phys.h, phys.two_d);
            with_visco(cfg, phys, p, map, time, k)
        }
        KernelKind::Cubic => {
            let k = Cubic::new(phys.h, phys.two_d);
            with_visco(cfg, phys, p, map, time, k)
        }
    }
}
