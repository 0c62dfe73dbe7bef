//! The stability tier: stiff, violent and degenerate scenes. Each must either complete with
//! finite values and bounded mechanical energy (plus its own check: a ballistic droplet, a long
//! run that really takes thousands of steps), or stop with a clear diagnosis — which particle,
//! which quantity, which step — and leave a valid last PART. A scene surge rejects as not
//! supported is "not available".

use super::parts::{Snapshot, read_parts};
use super::runner::{classify, exec, gencase};
use super::xmledit::{set_attr, set_parameter};
use super::{Env, Status, Tier};
use crate::error::{Error, Result};
use std::path::Path;

/// An extra check of a completed run.
#[derive(Clone, Copy, Debug)]
pub enum Extra {
    None,
    /// The fluid's centre of mass follows z0 − g t²/2 (x constant) to within `tol` metres.
    Ballistic {
        tol: f64,
    },
    /// The run took at least this many steps.
    MinSteps(u64),
    /// A negative control: a scene run past its stability limit. It passes when the suite
    /// notices (energy growth flagged, or a diagnosed stop) and fails when it looks healthy,
    /// which would mean the checks cannot see a blow-up.
    ExpectBlowUp,
}

/// How a stability case's definition is made: a bundled or shared `_Def.xml` plus text edits
/// of a copy (attribute edits `(element, attribute, value)` and `<parameter>` values).
#[derive(Clone, Copy, Debug)]
pub struct StabilityCase {
    pub name: &'static str,
    pub what: &'static str,
    pub bundled: Option<(&'static str, &'static str)>,
    pub shared: Option<&'static str>,
    pub attrs: &'static [(&'static str, &'static str, &'static str)],
    pub params: &'static [(&'static str, &'static str)],
    pub dp: f64,
    pub dp_full: f64,
    pub tmax: f64,
    pub tmax_full: f64,
    pub run_args: &'static [&'static str],
    pub extra: Extra,
}

const DAMBREAK2D: &str = "dsph_cases/01_DamBreak/CaseDambreakVal2D_Def.xml";

pub fn stability_cases() -> Vec<StabilityCase> {
    let base = StabilityCase {
        name: "",
        what: "",
        bundled: None,
        shared: Some(DAMBREAK2D),
        attrs: &[],
        params: &[],
        dp: 0.04,
        // The full tier runs the same dp for longer: a finer dp would double its cost (the
        // full tier's budget is 25 minutes on 2 cores, compat/README.md).
        dp_full: 0.04,
        tmax: 0.2,
        tmax_full: 0.5,
        run_args: &[],
        extra: Extra::None,
    };
    vec![
        StabilityCase {
            name: "stiff_coefsound40",
            what: "2D dam break with coefsound 40 (c0 = 40 sqrt(g H), dt 4x smaller than usual)",
            attrs: &[("coefsound", "value", "40")],
            ..base
        },
        StabilityCase {
            name: "stiff_speedsound",
            what: "2D dam break with speedsound set to 400 m/s (about 65 sqrt(g H))",
            attrs: &[
                ("speedsound", "value", "400"),
                ("speedsound", "auto", "false"),
            ],
            tmax: 0.1,
            tmax_full: 0.3,
            ..base
        },
        StabilityCase {
            name: "violent_impact",
            what: "2D dam break run through the impact on the far wall (x = 4 m reached at 0.75 s) and the run-up",
            dp: 0.05,
            dp_full: 0.04,
            tmax: 0.9,
            tmax_full: 1.5,
            ..base
        },
        StabilityCase {
            name: "low_viscosity",
            what: "2D dam break with artificial viscosity alpha = 1e-4 (200x below the case) and no density diffusion",
            run_args: &["-viscoart:0.0001", "-ddt:0"],
            tmax: 0.4,
            tmax_full: 1.0,
            ..base
        },
        StabilityCase {
            name: "cfl_too_large",
            what: "negative control: 2D dam break with CFL 2 (10x the case); the suite must see it go wrong (energy growth or a diagnosed stop)",
            run_args: &["-cfl:2"],
            extra: Extra::ExpectBlowUp,
            ..base
        },
        StabilityCase {
            name: "long_still_water",
            what: "still basin 30 m x 15 m at dp 1 m for 13 s (60 s in the full tier): thousands of steps",
            bundled: Some(("StillWater2D", super::registry::STILL_WATER)),
            shared: None,
            dp: 1.0,
            dp_full: 1.0,
            tmax: 13.0,
            tmax_full: 60.0,
            params: &[("TimeOut", "1")],
            extra: Extra::MinSteps(5000),
            ..base
        },
        StabilityCase {
            name: "droplet_free_flight",
            what: "isolated 2D droplet falling freely (compat/cases/Droplet2D_Def.xml): centre of mass vs the ballistic trajectory",
            bundled: Some(("Droplet2D", DROPLET)),
            shared: None,
            dp: 0.02,
            dp_full: 0.01,
            tmax: 0.4,
            tmax_full: 0.4,
            // Momentum is conserved pairwise, so only f32 round-off separates the centre of
            // mass from z0 - g t^2/2: 1 mm is 5% of dp.
            extra: Extra::Ballistic { tol: 1e-3 },
            ..base
        },
        StabilityCase {
            name: "near_empty",
            what: "tank with two fluid particles, one falling onto the floor (compat/cases/NearEmpty2D_Def.xml)",
            bundled: Some(("NearEmpty2D", NEAR_EMPTY)),
            shared: None,
            dp: 0.05,
            dp_full: 0.05,
            tmax: 1.0,
            tmax_full: 1.0,
            ..base
        },
        StabilityCase {
            name: "all_boundary",
            what: "tank of boundary particles and no fluid (compat/cases/AllBoundary2D_Def.xml)",
            bundled: Some(("AllBoundary2D", ALL_BOUNDARY)),
            shared: None,
            dp: 0.05,
            dp_full: 0.05,
            tmax: 0.5,
            tmax_full: 0.5,
            ..base
        },
        StabilityCase {
            name: "vr_dpratio4",
            what: "official variable-resolution 2D dam break with the refinement ratio raised to 4",
            shared: Some("dsph_cases/vresolution/01_DamBreak2D/CaseDambreak2DVRes_Def.xml"),
            attrs: &[("dpratio", "v", "4")],
            // surge's Eulerian scheme: one generated case (VariableResolution=1) with the
            // official case's mDBC walls (Boundary=2, each level's own wall surface, docs/vr.md
            // 3.7; to 0.4 s: 0 particles excluded, 153 s wall on 2 cores).
            params: &[("VariableResolution", "1"), ("TimeOut", "0.01")],
            // The fine zone has dp/4 and h/4, so dt/4: dp 0.01 would cost half an hour; the
            // full tier runs the quick tier's dp a little longer.
            dp: 0.02,
            dp_full: 0.02,
            tmax: 0.3,
            tmax_full: 0.4,
            run_args: &["-vr:eulerian"],
            ..base
        },
        StabilityCase {
            name: "kgc_free_surface",
            what: "2D dam break with kernel gradient correction on a fragmenting free surface",
            run_args: &["-kgc:1"],
            ..base
        },
    ]
}

pub const DROPLET: &str = include_str!("../../compat/cases/Droplet2D_Def.xml");
pub const NEAR_EMPTY: &str = include_str!("../../compat/cases/NearEmpty2D_Def.xml");
pub const ALL_BOUNDARY: &str = include_str!("../../compat/cases/AllBoundary2D_Def.xml");

/// The result of one stability case.
#[derive(Clone, Debug)]
pub struct StabilityRow {
    pub name: String,
    pub what: String,
    pub particles: u64,
    pub steps: u64,
    pub wall_s: f64,
    /// "completed", "stopped with diagnosis", or the not-available / failure reason.
    pub outcome: String,
    pub detail: String,
    pub status: Status,
}

/// Mechanical energy of the fluid: Σ m (|v|²/2 − g·x) (g the gravity vector).
fn energy(s: &Snapshot, mass: f64, g: [f64; 3]) -> (f64, f64) {
    let (mut ke, mut pe) = (0.0, 0.0);
    for i in s.fluid() {
        let v = s.vel[i];
        ke += 0.5
            * mass
            * (v[0] as f64 * v[0] as f64 + v[1] as f64 * v[1] as f64 + v[2] as f64 * v[2] as f64);
        let p = s.pos[i];
        pe -= mass * (g[0] * p[0] + g[1] * p[1] + g[2] * p[2]);
    }
    (ke, pe)
}

/// Checks of a completed run; `Err` names what is wrong.
fn check_completed(
    case: &StabilityCase,
    parts: &[Snapshot],
    mass: f64,
    g: [f64; 3],
    dp: f64,
) -> std::result::Result<String, String> {
    for s in parts {
        if let Some((idp, what)) = s.first_non_finite() {
            return Err(format!(
                "Part_{:04} (t={}) has a non-finite {what} at particle idp {idp}",
                s.part, s.time
            ));
        }
    }
    let first = parts.first().ok_or("no Part file written")?;
    let nf = first.fluid().count() as f64;
    let (ke0, pe0) = energy(first, mass, g);
    let e0 = ke0 + pe0;
    let (mut grow, mut released) = (f64::NEG_INFINITY, 0.0f64);
    for s in parts {
        let (ke, pe) = energy(s, mass, g);
        grow = grow.max(ke + pe - e0);
        released = released.max(pe0 - pe);
    }
    let gmag = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
    // Scale: the potential energy released, at least one dp of lift of the whole fluid.
    let scale = released.max(mass * nf * gmag * dp).max(1e-30);
    // The scheme is dissipative; elastic energy (not counted) can turn back into mechanical
    // energy, by a few percent of what was released. 10% flags a blow-up early.
    if nf > 0.0 && grow > 0.1 * scale {
        return Err(format!(
            "mechanical energy grew by {grow:.4e} J, more than 10% of the energy scale {scale:.4e} J"
        ));
    }
    let mut detail = if nf > 0.0 {
        format!(
            "energy growth {:.2}% of scale",
            100.0 * grow.max(0.0) / scale
        )
    } else {
        "no fluid".to_string()
    };
    match case.extra {
        Extra::None | Extra::ExpectBlowUp => {}
        Extra::MinSteps(n) => {
            let last = parts.last().map(|s| s.step).unwrap_or(0);
            if last < n {
                return Err(format!("only {last} steps, fewer than the {n} required"));
            }
        }
        Extra::Ballistic { tol } => {
            let centre = |s: &Snapshot| {
                let (mut c, mut n) = ([0.0f64; 3], 0.0);
                for i in s.fluid() {
                    for (ca, pa) in c.iter_mut().zip(s.pos[i]) {
                        *ca += pa;
                    }
                    n += 1.0;
                }
                c.map(|v| v / n)
            };
            let c0 = centre(first);
            let mut worst = 0.0f64;
            for s in parts {
                let c = centre(s);
                let t = s.time - first.time;
                for a in 0..3 {
                    let exact = c0[a] + 0.5 * g[a] * t * t;
                    worst = worst.max((c[a] - exact).abs());
                }
            }
            if worst > tol {
                return Err(format!(
                    "centre of mass {worst:.3e} m off the ballistic trajectory (tolerance {tol:e} m)"
                ));
            }
            detail.push_str(&format!("; ballistic deviation {worst:.2e} m"));
        }
    }
    Ok(detail)
}

/// A stopped run is acceptable when the message names the step, a particle and a quantity, and
/// Run.out names a last valid PART that reads back with finite values.
fn check_diagnosed(msg: &str, run_dir: &Path) -> std::result::Result<String, String> {
    let has_step = msg.contains("at step ");
    let has_particle = msg.contains("idp ") || msg.contains("particle");
    let has_quantity = ["rhop", "ace", "vel", "dt", "density", "position"]
        .iter()
        .any(|q| msg.contains(q));
    if !(has_step && has_particle && has_quantity) {
        return Err(format!(
            "stopped without a clear diagnosis (step: {has_step}, particle: {has_particle}, quantity: {has_quantity}): {msg}"
        ));
    }
    let run_out = std::fs::read_to_string(run_dir.join("Run.out")).unwrap_or_default();
    let Some(line) = run_out
        .lines()
        .find(|l| l.contains("The last valid PART is"))
    else {
        return Err("Run.out does not name the last valid PART".into());
    };
    let name = line
        .split_whitespace()
        .find(|w| w.starts_with("Part_"))
        .unwrap_or("")
        .to_string();
    let snap = Snapshot::read(&run_dir.join("data").join(&name))
        .map_err(|e| format!("the last valid PART {name} does not read: {e}"))?;
    if let Some((idp, what)) = snap.first_non_finite() {
        return Err(format!(
            "the last valid PART {name} has a non-finite {what} (idp {idp})"
        ));
    }
    Ok(format!(
        "diagnosis: {msg}; last valid PART {name} (t={}) reads back finite",
        snap.time
    ))
}

fn definition(env: &Env, case: &StabilityCase, dir: &Path) -> Result<std::path::PathBuf> {
    let (name, mut text) = match (case.bundled, case.shared) {
        (Some((n, t)), _) => (n.to_string(), t.to_string()),
        (None, Some(rel)) => {
            let p = env.shared.join(rel);
            let t = std::fs::read_to_string(&p).map_err(|e| Error::io(&p, e))?;
            (format!("Case_{}", case.name), t)
        }
        (None, None) => {
            return Err(Error::Usage(
                "compat: stability case without a source".into(),
            ));
        }
    };
    for (el, at, v) in case.attrs {
        text = set_attr(&text, el, at, v)?;
    }
    for (k, v) in case.params {
        text = set_parameter(&text, k, v)?;
    }
    let stem = dir.join(format!("{name}_Def"));
    crate::io::atomic::write_atomic(&stem.with_extension("xml"), text.as_bytes())?;
    Ok(stem)
}

/// Runs one stability case.
pub fn run_stability_case(env: &Env, case: &StabilityCase) -> Result<StabilityRow> {
    let dir = env.work.join("stability").join(case.name);
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let mut row = StabilityRow {
        name: case.name.to_string(),
        what: case.what.to_string(),
        particles: 0,
        steps: 0,
        wall_s: f64::NAN,
        outcome: String::new(),
        detail: String::new(),
        status: Status::Ok,
    };
    let finish = |mut row: StabilityRow, status: Status, outcome: &str, detail: String| {
        row.status = status;
        row.outcome = outcome.to_string();
        row.detail = detail;
        (env.log)(&format!(
            "  {:<20} {} {}",
            row.name, row.outcome, row.detail
        ));
        Ok(row)
    };
    let def = match definition(env, case, &dir) {
        Ok(d) => d,
        Err(e) => return finish(row, Status::Failed(e.to_string()), "failed", String::new()),
    };
    let dp = match env.tier {
        Tier::Quick => case.dp,
        Tier::Full => case.dp_full,
    };
    let gen_out = dir.join("gen").join("Case");
    let g = gencase(env, &def, &gen_out, dp, &dir)?;
    match classify(&g, &[]) {
        Status::Ok => {}
        s @ Status::NotAvailable(_) => {
            let m = s.reason().to_string();
            return finish(row, s, "not available", format!("gencase: {m}"));
        }
        s => {
            let m = s.reason().to_string();
            return finish(row, s, "failed", format!("gencase: {m}"));
        }
    }
    let tmax = match env.tier {
        Tier::Quick => case.tmax,
        Tier::Full => case.tmax_full,
    };
    let run_dir = dir.join("run");
    let mut args = vec![
        "run".to_string(),
        gen_out.display().to_string(),
        run_dir.display().to_string(),
        format!("-tmax:{tmax}"),
        "-svres:0".to_string(),
    ];
    args.extend(case.run_args.iter().map(|s| s.to_string()));
    let o = exec(&env.surge, &args, &dir)?;
    row.wall_s = o.wall_s;
    let status = classify(&o, case.run_args);
    let parts = read_parts(&run_dir.join("data"), None);
    if let Ok(p) = &parts
        && let Some(l) = p.last()
    {
        row.particles = l.case_np;
        row.steps = l.step;
    }
    let lc = crate::io::solver_case::load_case(&gen_out)?;
    let c = &lc.constants;
    let out = match status {
        Status::NotAvailable(m) => finish(row, Status::NotAvailable(m.clone()), "not available", m),
        Status::Ok => {
            let checked = parts
                .map_err(|e| e.to_string())
                .and_then(|p| check_completed(case, &p, c.massfluid64, c.gravity64, c.dp));
            match (checked, matches!(case.extra, Extra::ExpectBlowUp)) {
                (Ok(d), false) => finish(row, Status::Ok, "completed", d),
                (Err(e), false) => finish(row, Status::Failed(e.clone()), "failed", e),
                (Err(e), true) => finish(row, Status::Ok, "blow-up detected (control)", e),
                (Ok(d), true) => {
                    let m =
                        format!("the control looked healthy ({d}): the checks missed a blow-up");
                    finish(row, Status::Failed(m.clone()), "failed", m)
                }
            }
        }
        Status::Failed(m) => match check_diagnosed(&m, &run_dir) {
            Ok(d) => finish(row, Status::Ok, "stopped with diagnosis", d),
            Err(e) => finish(row, Status::Failed(e.clone()), "failed", e),
        },
    };
    if !env.keep {
        let _ = std::fs::remove_dir_all(&run_dir);
    }
    out
}
