//! The console side of a run: the log that goes to Run.out and the console (through the
//! progress bar when there is one), and the progress bar itself, driven by a [`Stepper`]
//! wrapper that reports every step.

use super::report::short;
use crate::error::{Error, Result};
use crate::io::run_logs::{RunOut, thousands};
use crate::sph::Stepper;
use crate::sph::particles::Particles;
use crate::sph::sim::{ExcludedBuf, StepInfo};
use indicatif::ProgressBar;
use std::time::{Duration, Instant};

// ------------------------------------------------------------------------------------------
// Log: Run.out + console (through the progress bar when there is one)
// ------------------------------------------------------------------------------------------

pub(super) struct Log {
    pub(super) out: RunOut,
    pub(super) bar: Option<ProgressBar>,
}

impl Log {
    pub(super) fn line(&mut self, t: impl AsRef<str>) -> Result<()> {
        let t = t.as_ref();
        match &self.bar {
            Some(b) => b.suspend(|| println!("{t}")),
            None => println!("{t}"),
        }
        self.out.line(t)
    }
    pub(super) fn warn(&mut self, t: impl AsRef<str>) -> Result<()> {
        let t = t.as_ref();
        match &self.bar {
            Some(b) => b.suspend(|| println!("\n*** WARNING: {t}\n")),
            None => println!("\n*** WARNING: {t}\n"),
        }
        // RunOut keeps the warning for the final list; its own echo is off.
        self.out.warn(t)
    }
    /// The final `[WARNINGS]` list, on the console and in Run.out.
    pub(super) fn write_warnings(&mut self) -> Result<()> {
        let w = self.out.warnings();
        if !w.is_empty() {
            println!("\n[WARNINGS]");
            for (i, t) in w.iter().enumerate() {
                println!("{}. {t}", i + 1);
            }
        }
        self.out.write_warnings()
    }
}

// ------------------------------------------------------------------------------------------
// Progress: a Stepper wrapper that reports every step
// ------------------------------------------------------------------------------------------

pub(super) struct Progress {
    pub(super) bar: Option<ProgressBar>,
    pub(super) t_start: f64,
    pub(super) time_max: f64,
    pub(super) wall0: Instant,
    pub(super) last_draw: Instant,
    pub(super) step0: u64,
    pub(super) last_dt: f64,
    /// Total wall time spent in `advance` [s].
    pub(super) advance_secs: f64,
}

impl Progress {
    pub(super) fn draw(&mut self, sim: &dyn Stepper, force: bool) {
        let Some(bar) = &self.bar else { return };
        let now = Instant::now();
        if !force && now.duration_since(self.last_draw) < Duration::from_millis(100) {
            return;
        }
        self.last_draw = now;
        let t = sim.time();
        let wall = now.duration_since(self.wall0).as_secs_f64();
        let steps = sim.step().saturating_sub(self.step0);
        let sps = if wall > 0.0 { steps as f64 / wall } else { 0.0 };
        let done = t - self.t_start;
        let left = self.time_max - t;
        let eta = if done > 0.0 && wall > 0.0 {
            format_hms(wall * left.max(0.0) / done)
        } else {
            "--:--:--".into()
        };
        let span = (self.time_max - self.t_start).max(1e-300);
        bar.set_position((1000.0 * (done / span).clamp(0.0, 1.0)) as u64);
        bar.set_message(format!(
            "t={:.6}/{} s  {:.1} steps/s  {} particles  dt={:.3e}  ETA {eta}",
            t,
            short(self.time_max),
            sps,
            thousands(sim.particles().len() as u64),
            self.last_dt
        ));
    }
}

fn format_hms(secs: f64) -> String {
    let s = secs.max(0.0).round() as u64;
    format!("{:02}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}

pub(super) struct Tracked {
    pub(super) inner: Box<dyn Stepper>,
    pub(super) prog: Progress,
}

impl Stepper for Tracked {
    fn advance(&mut self) -> Result<StepInfo> {
        let t0 = Instant::now();
        let r = self.inner.advance();
        self.prog.advance_secs += t0.elapsed().as_secs_f64();
        if let Ok(i) = &r {
            self.prog.last_dt = i.dt;
            self.prog.draw(self.inner.as_ref(), false);
        }
        r
    }
    fn time(&self) -> f64 {
        self.inner.time()
    }
    fn step(&self) -> u64 {
        self.inner.step()
    }
    fn particles(&self) -> &Particles {
        self.inner.particles()
    }
    fn take_excluded(&mut self) -> ExcludedBuf {
        self.inner.take_excluded()
    }
    fn symplectic_dt_pre(&self) -> Option<f64> {
        self.inner.symplectic_dt_pre()
    }
    fn dt_min(&self) -> f64 {
        self.inner.dt_min()
    }
    fn nout_total(&self) -> [u64; 4] {
        self.inner.nout_total()
    }
    fn diagnose(&self, what: &str) -> Error {
        self.inner.diagnose(what)
    }
    fn map(&self) -> ([f64; 3], [f64; 3]) {
        self.inner.map()
    }
    fn extra_arrays(&self) -> Vec<(&'static str, &[f32])> {
        self.inner.extra_arrays()
    }
    fn pair_count(&mut self) -> u64 {
        self.inner.pair_count()
    }
    fn set_specials(
        &mut self,
        motion: Option<crate::motion::MotionDriver>,
        damping: Option<crate::sph::damping::Damping>,
    ) {
        self.inner.set_specials(motion, damping)
    }
    fn set_kgc_slip(&mut self, slip: Vec<bool>) {
        self.inner.set_kgc_slip(slip)
    }
    fn set_mdbc(&mut self, ghost: Vec<[f32; 3]>) -> Result<()> {
        self.inner.set_mdbc(ghost)
    }
    fn mdbc_ghosts(&self) -> Option<&[[f32; 3]]> {
        self.inner.mdbc_ghosts()
    }
}
