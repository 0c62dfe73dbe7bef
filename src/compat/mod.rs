//! The compat suite (issue 8): the proof that surge is a drop-in and that its options pay off.
//!
//! * [`registry`] the accuracy cases (hydrostatic basin, 2D dam break, Poiseuille, wave makers)
//!   and the execution options tried on each;
//! * [`measures`] their error measures (shared with the acceptance tests in tests/);
//! * [`parts`] reading Part files; [`xmledit`] edits of case copies;
//! * [`runner`] running surge as a process, classifying finished / not available / failed;
//! * [`stability`] the stiff and degenerate scenes; [`dropin`] the official run scripts;
//! * [`report`] error_vs_runtime.csv / .png and report.md.
//!
//! `surge compat [--quick|--full] [--out DIR]` (src/cli/compat.rs) drives [`run_suite`].
pub mod dropin;
pub mod measures;
pub mod parts;
pub mod registry;
pub mod report;
pub mod runner;
pub mod stability;
pub mod xmledit;

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// Quick (CI, a few minutes) or full (the committed report).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tier {
    Quick,
    Full,
}

/// Finished, not available in this build of surge, or failed (with the reason).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Status {
    Ok,
    NotAvailable(String),
    Failed(String),
}

impl Status {
    pub fn word(&self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::NotAvailable(_) => "not available",
            Status::Failed(_) => "FAILED",
        }
    }
    pub fn reason(&self) -> &str {
        match self {
            Status::Ok => "",
            Status::NotAvailable(r) | Status::Failed(r) => r,
        }
    }
}

/// One run of the accuracy study.
#[derive(Clone, Debug)]
pub struct Row {
    pub case: String,
    pub option: String,
    pub dp: f64,
    pub particles: u64,
    pub steps: u64,
    pub wall_s: f64,
    pub error_name: String,
    pub error: f64,
    pub status: Status,
    /// What the measure saw besides the error (e.g. wave height and period at each gauge).
    pub detail: String,
}

impl Row {
    pub fn summary(&self) -> String {
        match &self.status {
            Status::Ok => format!(
                "np={} steps={} wall={:.2}s error={:.4e}",
                self.particles, self.steps, self.wall_s, self.error
            ),
            s => format!("{}: {}", s.word(), s.reason()),
        }
    }
}

/// Where the suite runs and what it runs with.
pub struct Env<'a> {
    /// The surge executable to run (the shims point at it too).
    pub surge: PathBuf,
    /// The shared folder (official cases, validation tables).
    pub shared: PathBuf,
    /// Scratch folder for generated cases and runs.
    pub work: PathBuf,
    pub tier: Tier,
    /// Keep run outputs (Part files) instead of deleting each after it is measured.
    pub keep: bool,
    /// Accuracy cases run only these execution options of the tier (`--option`; None: all).
    pub options: Option<Vec<String>>,
    pub log: &'a (dyn Fn(&str) + Sync),
}

/// Everything the suite found.
#[derive(Clone, Debug, Default)]
pub struct SuiteResult {
    pub rows: Vec<Row>,
    pub stability: Vec<stability::StabilityRow>,
    pub dropin: Vec<dropin::DropinRow>,
    /// Why the suite fails (empty: it passes).
    pub failures: Vec<String>,
    /// Wall and CPU seconds (CPU of the surge processes it ran: user + system) of each part:
    /// accuracy, stability, drop-in.
    pub timing: Vec<(&'static str, f64, f64)>,
}

/// CPU seconds (user + system) of the finished child processes of this process so far
/// (`/proc/self/stat` cutime + cstime, in USER_HZ = 100 ticks per second on Linux); 0 where
/// it cannot be read. The difference over a part of the suite is what its runs cost, whatever
/// else loads the machine: on an idle machine with T cores their wall time is about CPU / T.
pub fn children_cpu_s() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // Fields after the command name "(...)": state is field 3; cutime, cstime are 16, 17.
    let Some(rest) = stat.rsplit_once(')').map(|r| r.1) else {
        return 0.0;
    };
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(13) + tick(14)) / 100.0
}

/// The default shared folder: `../shared` next to the crate.
pub fn default_shared() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared")
}

/// Runs the suite of `env.tier`: accuracy cases, stability tier, drop-in scripts. Only
/// `filter`-matching parts run when a filter is given ("accuracy", "stability", "dropin" or a
/// case name).
pub fn run_suite(env: &Env, filter: Option<&str>) -> Result<SuiteResult> {
    if !env.shared.join("dsph_cases").is_dir() {
        return Err(Error::Usage(format!(
            "compat: {} has no dsph_cases folder (use --shared DIR)",
            env.shared.display()
        )));
    }
    let want = |part: &str, name: &str| filter.is_none_or(|f| f == part || f == name);
    let mut res = SuiteResult::default();
    let mut clock = (std::time::Instant::now(), children_cpu_s());
    let mut lap = |res: &mut SuiteResult, part: &'static str| {
        let (w, c) = (clock.0.elapsed().as_secs_f64(), children_cpu_s() - clock.1);
        (env.log)(&format!(
            "  ({part}: {w:.1} s wall, {c:.1} s CPU of the surge runs)"
        ));
        res.timing.push((part, w, c));
        clock = (std::time::Instant::now(), children_cpu_s());
    };
    (env.log)("accuracy (error against run time):");
    for case in registry::accuracy_cases() {
        // A study of hours runs only when named by the filter (registry::AccuracyCase::on_request).
        let named = filter == Some(case.name);
        if !want("accuracy", case.name) || (case.on_request && !named) {
            continue;
        }
        let rows = runner::run_accuracy_case(env, &case)?;
        res.failures
            .extend(accuracy_failures(&case, &rows, env.tier));
        res.rows.extend(rows);
    }
    lap(&mut res, "accuracy");
    (env.log)("stability tier:");
    for case in stability::stability_cases() {
        if !want("stability", case.name) {
            continue;
        }
        // The experimental options' stiff cases run in the full tier only (see registry::options).
        if env.tier == Tier::Quick
            && case
                .run_args
                .iter()
                .any(|a| a.starts_with("-kgc") || a.starts_with("-vr"))
        {
            continue;
        }
        let r = stability::run_stability_case(env, &case)?;
        if let Status::Failed(m) = &r.status {
            res.failures.push(format!("stability {}: {m}", r.name));
        }
        res.stability.push(r);
    }
    lap(&mut res, "stability");
    if want("dropin", "dropin") {
        (env.log)("drop-in run scripts:");
        for r in dropin::run_scripts(env)? {
            if let Status::Failed(m) = &r.status {
                res.failures.push(format!("drop-in {}: {m}", r.script));
            }
            res.dropin.push(r);
        }
    }
    lap(&mut res, "drop-in");
    Ok(res)
}

/// Failures of one accuracy case: any failed run, and any available option whose error at the
/// finest resolution of the tier exceeds the case's threshold.
fn accuracy_failures(case: &registry::AccuracyCase, rows: &[Row], tier: Tier) -> Vec<String> {
    let mut f = Vec::new();
    for r in rows {
        if let Status::Failed(m) = &r.status {
            f.push(format!("{} {} dp={}: {m}", r.case, r.option, r.dp));
        }
    }
    let finest = case.dps(tier).iter().copied().fold(f64::INFINITY, f64::min);
    for r in rows
        .iter()
        .filter(|r| r.dp == finest && r.status == Status::Ok)
    {
        if !(r.error <= case.threshold) {
            f.push(format!(
                "{} {} dp={}: {} = {:.4e} exceeds the threshold {} ({})",
                r.case,
                r.option,
                r.dp,
                case.error_name,
                r.error,
                case.threshold,
                case.threshold_reason
            ));
        }
    }
    f
}
