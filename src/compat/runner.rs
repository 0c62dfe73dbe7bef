//! Running surge as a separate process (the way a user or a run script does) and classifying
//! what came back: finished, "not available" (a feature or option surge rejects as not
//! supported, or a tool it does not provide) or failed. Then the accuracy study: every case at
//! every resolution of the tier with every execution option, wall time measured around the
//! solver process.

use super::measures::{self, HydroParams, PressureAverage};
use super::parts::{Snapshot, read_parts};
use super::registry::{AccuracyCase, Measure, Source};
use super::{Env, Row, Status};
use crate::cli::shims::NOT_PROVIDED_MARK;
use crate::error::{Error, Result};
use crate::io::solver_case::load_case;
use crate::vr::scheme::VrScheme;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

/// What one process run gave.
#[derive(Clone, Debug)]
pub struct Outcome {
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
    pub wall_s: f64,
}

impl Outcome {
    /// The last line that names an error (or the last non-empty line of stderr).
    pub fn error_line(&self) -> String {
        let all = format!("{}\n{}", self.stderr, self.stdout);
        let line = all
            .lines()
            .rev()
            .find(|l| l.contains("*** Error") || l.contains("*** Exception"))
            .or_else(|| self.stderr.lines().rev().find(|l| !l.trim().is_empty()))
            .unwrap_or("")
            .trim();
        // "unknown option '-x' (valid options: ...)": the list says nothing here.
        let line = line.split(" (valid options").next().unwrap_or(line);
        line.chars().take(400).collect()
    }
}

/// `surge gencase DEF OUT -dp:DP` run in `cwd`.
pub fn gencase(env: &Env, def: &Path, out: &Path, dp: f64, cwd: &Path) -> Result<Outcome> {
    exec(
        &env.surge,
        &[
            "gencase".into(),
            def.display().to_string(),
            out.display().to_string(),
            format!("-dp:{dp}"),
        ],
        cwd,
    )
}

/// Runs `exe args` in `cwd` with no standard input; the wall time is measured here.
pub fn exec(exe: &Path, args: &[String], cwd: &Path) -> Result<Outcome> {
    let t0 = Instant::now();
    let out = Command::new(exe)
        .args(args)
        .current_dir(cwd)
        .stdin(Stdio::null())
        .output()
        .map_err(|e| Error::io(exe, e))?;
    Ok(Outcome {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        wall_s: t0.elapsed().as_secs_f64(),
    })
}

/// Finished, not available (surge says it does not support something, or does not know one of
/// the `own_options` it was given), or failed.
pub fn classify(o: &Outcome, own_options: &[&str]) -> Status {
    if o.code == Some(0) {
        return Status::Ok;
    }
    let text = format!("{}\n{}", o.stderr, o.stdout);
    let unknown_own = own_options.iter().any(|a| {
        let name = a.trim_start_matches('-').split(':').next().unwrap_or("");
        text.contains(&format!("unknown option '-{name}'"))
    });
    // An execution option whose preconditions the case does not meet (e.g. `-vr:eulerian` on a
    // case without a resolution map) is rejected by name before the run starts; a run that
    // starts and then stops is a failure (its diagnosis says "stopped at step").
    let rejected_own = own_options.iter().any(|a| a.starts_with("-vr"))
        && text.contains("VariableResolution=")
        && !text.contains("stopped at step");
    if text.contains("not supported")
        || text.contains(NOT_PROVIDED_MARK)
        || unknown_own
        || rejected_own
    {
        Status::NotAvailable(o.error_line())
    } else {
        Status::Failed(o.error_line())
    }
}

/// Writes the case definition `source` of `case` for `dp` into `dir`; returns the path without
/// `.xml`.
fn write_definition(
    env: &Env,
    case: &AccuracyCase,
    source: Source,
    dp: f64,
    vr: Option<VrScheme>,
    dir: &Path,
) -> Result<PathBuf> {
    let (name, text) = match source {
        Source::Bundled(name, text) => (name.to_string(), text.to_string()),
        Source::Template(f) => (format!("Case_{}", case.name), f(dp)),
        Source::Shared(rel) => {
            let p = env.shared.join(rel);
            let t = std::fs::read_to_string(&p).map_err(|e| Error::io(&p, e))?;
            let stem = p
                .file_name()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            (stem.trim_end_matches("_Def.xml").to_string(), t)
        }
    };
    let text = match vr {
        Some(v) => {
            super::xmledit::set_parameter(&text, "VariableResolution", &v.parameter().to_string())?
        }
        None => text,
    };
    let stem = dir.join(format!("{name}_Def"));
    crate::io::atomic::write_atomic(&stem.with_extension("xml"), text.as_bytes())?;
    Ok(stem)
}

/// Runs shorter than this many seconds are repeated ([`REPEATS`] times in all).
const REPEAT_BELOW_S: f64 = 5.0;
const REPEATS: usize = 3;

fn dp_tag(dp: f64) -> String {
    format!("dp{dp:e}")
}

/// Runs one accuracy case over the tier's resolutions and all options; rows in run order.
pub fn run_accuracy_case(env: &Env, case: &AccuracyCase) -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    for &dp in case.dps(env.tier) {
        let dir = env.work.join(case.name).join(dp_tag(dp));
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        let row = |opt: &str, status: Status| Row {
            case: case.name.to_string(),
            option: opt.to_string(),
            dp,
            particles: 0,
            steps: 0,
            wall_s: f64::NAN,
            error_name: case.error_name.to_string(),
            error: f64::NAN,
            status,
            detail: String::new(),
        };
        // The generated case of each definition, made once per dp: Ok(path) or the status
        // that every option run on it gets.
        // `vr`: the scheme whose VariableResolution value the definition is generated with
        // (None: as it is), so that the band is relaxed for the scheme that runs it
        // (docs/vr.md §9.2).
        let generate = |source: Source,
                        sub: &str,
                        vr: Option<VrScheme>|
         -> Result<std::result::Result<PathBuf, Status>> {
            let gdir = dir.join(sub);
            std::fs::create_dir_all(&gdir).map_err(|e| Error::io(&gdir, e))?;
            let def = match write_definition(env, case, source, dp, vr, &gdir) {
                Ok(d) => d,
                Err(e) => return Ok(Err(Status::Failed(format!("case definition: {e}")))),
            };
            let gen_out = gdir.join("Case");
            let g = gencase(env, &def, &gen_out, dp, &gdir)?;
            let gs = classify(&g, &[]);
            if gs != Status::Ok {
                (env.log)(&format!(
                    "  {} dp={dp}: gencase ({sub}) {}",
                    case.name,
                    gs.word()
                ));
                return Ok(Err(gs));
            }
            Ok(Ok(gen_out))
        };
        let main_gen = generate(case.source, "gen", None)?;
        // The VR definition generated for each scheme an option runs, once per scheme.
        let mut vr_gen: Vec<(VrScheme, std::result::Result<PathBuf, Status>)> = Vec::new();
        for opt in case.options(env.tier) {
            if env
                .options
                .as_ref()
                .is_some_and(|o| !o.iter().any(|n| n == opt.name))
            {
                continue;
            }
            let scheme = opt
                .args
                .iter()
                .find_map(|a| a.strip_prefix("-vr:"))
                .and_then(VrScheme::from_option);
            let gen_out = match (scheme, case.vr_source) {
                (Some(scheme), Some(src)) => {
                    let k = match vr_gen.iter().position(|(s, _)| *s == scheme) {
                        Some(k) => k,
                        None => {
                            let sub = format!("gen_vr_{}", scheme.name().to_ascii_lowercase());
                            vr_gen.push((scheme, generate(src, &sub, Some(scheme))?));
                            vr_gen.len() - 1
                        }
                    };
                    vr_gen[k].1.clone()
                }
                _ => main_gen.clone(),
            };
            let gen_out = match gen_out {
                Ok(g) => g,
                Err(st) => {
                    rows.push(row(opt.name, st));
                    continue;
                }
            };
            let out = dir.join(opt.name);
            let mut args = vec![
                "run".to_string(),
                gen_out.display().to_string(),
                out.display().to_string(),
                format!("-tmax:{}", case.tmax),
                format!("-tout:{}", case.tout),
                "-svres:0".to_string(),
            ];
            args.extend(opt.args.iter().map(|s| s.to_string()));
            let cpu0 = super::children_cpu_s();
            let o = exec(&env.surge, &args, &dir)?;
            let cpu = super::children_cpu_s() - cpu0;
            let mut r = row(opt.name, classify(&o, opt.args));
            if r.status == Status::Ok {
                // Short runs are at the mercy of other load on the machine: repeat a run under
                // REPEAT_BELOW_S (same inputs, same outputs) and keep the least wall time.
                r.wall_s = o.wall_s;
                for _ in 1..REPEATS {
                    if r.wall_s >= REPEAT_BELOW_S {
                        break;
                    }
                    let again = exec(&env.surge, &args, &dir)?;
                    if again.code == Some(0) {
                        r.wall_s = r.wall_s.min(again.wall_s);
                    }
                }
                match measure(case, &gen_out, &out.join("data"), &env.shared) {
                    Ok((err, np, steps, detail)) => {
                        r.error = err;
                        r.detail = detail;
                        r.particles = np;
                        r.steps = steps;
                        if !err.is_finite() {
                            r.status = Status::Failed(format!("error measure is {err}"));
                        }
                    }
                    Err(e) => r.status = Status::Failed(format!("measuring: {e}")),
                }
            }
            (env.log)(&format!(
                "  {:<14} {:<9} dp={:<8} {} cpu={cpu:.1}s{}",
                case.name,
                opt.name,
                dp,
                r.summary(),
                if r.detail.is_empty() {
                    String::new()
                } else {
                    format!(" ({})", r.detail)
                }
            ));
            if !env.keep {
                let _ = std::fs::remove_dir_all(&out);
            }
            rows.push(r);
        }
    }
    Ok(rows)
}

/// (error, particles, steps, detail) of a finished run.
fn measure(
    case: &AccuracyCase,
    casepath: &Path,
    data: &Path,
    shared: &Path,
) -> Result<(f64, u64, u64, String)> {
    let lc = load_case(casepath)?;
    let c = &lc.constants;
    // The cavity averages over the end of the run only: read just those Part files (a fine
    // run writes gigabytes in all).
    let window = match case.measure {
        Measure::Cavity { t_avg, .. } => Some((case.tmax - t_avg, case.tmax)),
        _ => None,
    };
    let all = read_parts(data, window)?;
    let last = all
        .last()
        .ok_or_else(|| Error::Generation(format!("no Part file in {}", data.display())))?;
    let (np, steps) = (last.case_np, last.step);
    let fluid = |s: &Snapshot| -> (Vec<[f64; 3]>, Vec<[f32; 3]>, Vec<f32>) {
        let idx: Vec<usize> = s.fluid().collect();
        (
            idx.iter().map(|&i| s.pos[i]).collect(),
            idx.iter().map(|&i| s.vel[i]).collect(),
            idx.iter().map(|&i| s.rhop[i]).collect(),
        )
    };
    let mut detail = String::new();
    let err = match case.measure {
        Measure::Hydrostatic {
            depth,
            sections,
            heights,
            t_settle,
        } => {
            let hp = HydroParams {
                h: c.h,
                two_d: c.data2d,
                massfluid: c.massfluid64,
                b: c.b64,
                gamma: c.gamma64,
                rho0: c.rhop064,
                g: -c.gravity64[2],
                depth,
            };
            let mut avg = PressureAverage::new(sections, heights);
            for s in all.iter().filter(|s| s.time >= t_settle - 1e-9) {
                let (p, _, r) = fluid(s);
                avg.add(&p, &r, &hp);
            }
            if avg.samples == 0 {
                return Err(Error::Generation("no Part after the settling time".into()));
            }
            avg.worst(&hp)
        }
        Measure::DamBreakFront { table, t_max } => {
            let track: Vec<(f64, f64)> = all
                .iter()
                .map(|s| (s.time, measures::front_x(&fluid(s).0)))
                .collect();
            let exp = measures::read_table2(&shared.join(table), t_max)?;
            measures::rms_against(&track, &exp)
        }
        Measure::Poiseuille { l, f, nu, times } => {
            let mut worst = 0.0f64;
            for &t in times {
                let s = all
                    .iter()
                    .find(|s| s.time >= t - 1e-9)
                    .ok_or_else(|| Error::Generation(format!("no Part at t={t}")))?;
                let (p, v, _) = fluid(s);
                worst = worst.max(measures::poiseuille_profile_error(
                    &p,
                    &v,
                    s.time,
                    c.dp,
                    (l, f, nu),
                ));
            }
            worst
        }
        Measure::Waves {
            gauges,
            window,
            target,
        } => {
            let (th, tt) = target();
            let in_window: Vec<&Snapshot> = all
                .iter()
                .filter(|s| s.time >= window.0 - 1e-9 && s.time <= window.1 + 1e-9)
                .collect();
            let mut records: Vec<Vec<(f64, f64)>> = vec![Vec::new(); gauges.len()];
            for s in in_window {
                for (rec, z) in records.iter_mut().zip(measures::swl_surfaces(s, gauges, c)) {
                    rec.push((s.time, z));
                }
            }
            let mut worst = 0.0f64;
            let mut notes = Vec::new();
            for (rec, g) in records.iter().zip(gauges) {
                let (h, t, eh, et) =
                    measures::wave_errors(rec, window.0, th, tt).ok_or_else(|| {
                        Error::Generation(format!(
                            "fewer than two wave up-crossings at the gauge x = {} in {:?} s",
                            g.x, window
                        ))
                    })?;
                worst = worst.max(eh).max(et);
                notes.push(format!("x={}: H={h:.4} m, T={t:.3} s", g.x));
            }
            detail = format!("{}; target H={th:.4} m, T={tt} s", notes.join(", "));
            worst
        }
        Measure::Cavity { re, t_avg } => {
            let g = measures::GhiaCavity::read(&shared.join("validation"), re)?;
            let mut sum = vec![0.0; g.points().len()];
            for s in &all {
                let is_bound = |i: usize| (s.idp[i] as u64) < s.nbound;
                let prof = g.profile(&measures::CavityParticles {
                    pos: &s.pos,
                    vel: &s.vel,
                    rhop: &s.rhop,
                    is_bound: &is_bound,
                    massbound: c.massbound,
                    massfluid: c.massfluid,
                    h: c.h,
                });
                for (a, v) in sum.iter_mut().zip(prof) {
                    *a += v / all.len() as f64;
                }
            }
            let e = g.errors(&sum);
            let centre = g.u.iter().position(|u| (u.0 - 0.5).abs() < 1e-9);
            // Fluid outside the unit cavity at the end: leaked through a wall or the lid.
            let outside = last
                .fluid()
                .filter(|&i| {
                    let q = last.pos[i];
                    q[0] < 0.0 || q[0] > 1.0 || q[2] < 0.0 || q[2] > 1.0
                })
                .count();
            detail = format!(
                "{} Part files over the last {t_avg} s: u rms {:.4}, v rms {:.4}, max {:.4}; u(0.5, 0.5) = {} (Ghia {}); {} fluid outside the cavity",
                all.len(),
                e.rms_u,
                e.rms_v,
                e.max,
                centre.map_or("-".into(), |j| format!("{:+.4}", sum[j])),
                centre.map_or("-".into(), |j| format!("{:+.4}", g.u[j].1)),
                outside
            );
            e.rms
        }
    };
    Ok((err, np, steps, detail))
}
