//! The Eulerian VR integrator as a [`Stepper`]: `surge run` drives it with the same output loop
//! (`sph::run`) and observer as the uniform solver, so a `VariableResolution=1` run writes the
//! usual Part_XXXX.bi4 / PartInfo / PartOut / Run.out / Run.csv / RunPARTs.csv, with the
//! per-particle `Mass` and `Hvar` arrays added to every Part file (docs/vr.md §5).
use super::solver::{VrRun, each};
use crate::error::{Error, Result};
use crate::sph::Stepper;
use crate::sph::particles::Particles;
use crate::sph::sim::{ExcludedBuf, StepInfo};

impl Stepper for VrRun {
    fn advance(&mut self) -> Result<StepInfo> {
        each!(self, s => s.advance().map(|c| StepInfo {
            dt: c.dt,
            dt_clamped: c.clamped,
        }))
    }
    fn time(&self) -> f64 {
        each!(self, s => s.time)
    }
    fn step(&self) -> u64 {
        each!(self, s => s.step)
    }
    fn particles(&self) -> &Particles {
        each!(self, s => &s.p)
    }
    fn take_excluded(&mut self) -> ExcludedBuf {
        each!(self, s => std::mem::take(&mut s.excluded))
    }
    fn symplectic_dt_pre(&self) -> Option<f64> {
        Some(each!(self, s => s.dt_next()))
    }
    fn dt_min(&self) -> f64 {
        each!(self, s => s.dt_min())
    }
    fn nout_total(&self) -> [u64; 4] {
        each!(self, s => s.nout_total)
    }
    fn diagnose(&self, what: &str) -> Error {
        each!(self, s => s.diagnose(what))
    }
    fn map(&self) -> ([f64; 3], [f64; 3]) {
        each!(self, s => s.domain)
    }
    fn pair_count(&mut self) -> u64 {
        0
    }
    fn extra_arrays(&self) -> Vec<(&'static str, &[f32])> {
        each!(self, s => s.extra_arrays())
    }
    fn set_specials(
        &mut self,
        motion: Option<crate::motion::MotionDriver>,
        damping: Option<crate::sph::damping::Damping>,
    ) {
        each!(self, s => s.set_specials(motion, damping))
    }
    fn set_mdbc(&mut self, ghost: Vec<[f32; 3]>) -> Result<()> {
        each!(self, s => s.set_mdbc(ghost));
        Ok(())
    }
    fn mdbc_ghosts(&self) -> Option<&[[f32; 3]]> {
        each!(self, s => s.mdbc_ghosts())
    }
    fn set_kgc_slip(&mut self, slip: Vec<bool>) {
        // KgcWalls=1 (and so KgcSlipMkBound) is refused for VR cases (vr::solver::check_options).
        debug_assert!(slip.iter().all(|s| !s));
    }
}
