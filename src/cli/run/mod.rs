//! `surge run <casepath> [<dirout>] [options]` — the DualSPHysics 5.4 solver's command line
//! (also reached as `DualSPHysics*`, multi-call). It loads `<casepath>.xml` + `<casepath>.bi4`
//! (or a restart PART with `-partbegin`), applies the command-line overrides of formulation spec
//! §12 to `<execution><parameters>`, runs the SPH core and writes the outputs of format spec §2
//! and §5: `data/Part_XXXX.bi4`, `Part_Head.ibi4`, `PartInfo.ibi4`, `PartOut_XXX.obi4`,
//! `Run.out`, `Run.csv`, `RunPARTs.csv`, and the optional `-sv:csv,vtk` files.
//!
//! Defaults follow DualSPHysics: without `<dirout>` the outputs go to the current directory
//! (DualSPHysics keeps an empty DirOut, i.e. paths relative to the working directory); the
//! binary data go to `<dirout>/data` unless `-dirdataout <dir>` (relative to `<dirout>`) says
//! otherwise; per-PART VTK files go to `<dirout>/vtks`. Values given on the command line that
//! DualSPHysics keeps as `float` (`-tmax`, `-tout`, `-cfl`, `-viscoart`, …) are rounded to f32
//! as it does.

mod console;
mod folders;
mod observer;
mod options;
mod report;
mod support;

pub use observer::{CellDomain, cell_domain};
pub use options::{RunOptions, SvFormats, USAGE, apply_overrides, parse_args};
pub use support::check_supported;

use crate::case::parameters::SimulationDomain;
use crate::error::{Error, Result};
use crate::io::part_output::{PartWriter, RunHeader, WriterOptions};
use crate::io::run_logs::{self, RunOut, RunPartsCsv, thousands};
use crate::io::solver_case::{self, load_case, load_restart};
use crate::sph::config::RunConfig;
use crate::sph::run::StopReason;
use crate::sph::{self, Stepper};
use console::{Log, Progress, Tracked};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use observer::{Outputs, rss_bytes};
use report::v3;
use std::io::IsTerminal;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// d·ln(dpratio)/buffsizeh above which `surge run` warns for the Eulerian scheme in 3D
/// ([`crate::vr::map::ResolutionMap::mass_gradient`]): between the stable 0.69 (dpratio 2,
/// buffsizeh 3) and the unstable 1.04 (buffsizeh 2) of the refined 3D basin (docs/vr.md §7),
/// near the stable one, since nothing between them was measured.
const EULERIAN_3D_MASS_GRADIENT: f64 = 0.75;

/// buffsizeh below which `surge run` warns for the Eulerian scheme in 2D
/// ([`crate::vr::map::ResolutionMap::narrowest_band`]): the refined 2D basin is calm with
/// bands of 1.25, 1.5 and 2 parent h (dpratio 2; and 2 with dpratio 4, whose mass gradient is
/// that of dpratio 2 over 1 h) and bursts to 4.8 m/s at the band's floor with 1 (docs/vr.md §7).
const EULERIAN_2D_BUFFSIZEH: f64 = 1.25;

/// The warning for an Eulerian run whose transition bands are too steep (docs/vr.md §7): in
/// 3D the mass gradient counts (the refined 3D basin is unstable at d·ln(dpratio)/buffsizeh =
/// 1.04, dpratio 2 over 2 h, and stable at 0.69 and 0.52, 3 and 4 h); in 2D the band's width
/// (bursts with 1 h, calm from 1.25 h, also for dpratio 4 over 2 h).
fn eulerian_band_warning(map: &crate::vr::map::ResolutionMap, two_d: bool) -> Option<String> {
    if !two_d && map.mass_gradient() > EULERIAN_3D_MASS_GRADIENT {
        Some(format!(
            "VariableResolution=1 (Eulerian) in 3D with a steep transition band (3 ln(dpratio)/buffsizeh = {:.2} > {EULERIAN_3D_MASS_GRADIENT}): unstable in surge's tests (the refined 3D still basin with buffsizeh 2 reaches 19 m/s at the floor of its band after 2 s, docs/vr.md §7); a wider band (buffsizeh >= 3 per factor 2 of dpratio), a VrRelaxTime > 0 (-vrrelax:<s>, §10) or -vr:lagrangian holds it",
            map.mass_gradient()
        ))
    } else if two_d && map.narrowest_band() < EULERIAN_2D_BUFFSIZEH {
        Some(format!(
            "VariableResolution=1 (Eulerian) in 2D with a narrow transition band (buffsizeh {} < {EULERIAN_2D_BUFFSIZEH} parent h): the refined 2D still basin with buffsizeh 1 has bursts of fluid speed to 4.8 m/s at the floor of its band (docs/vr.md §7; calm from 1.25 on); a wider band, a VrRelaxTime > 0 (-vrrelax:<s>, §10) or -vr:lagrangian holds it",
            map.narrowest_band()
        ))
    } else {
        None
    }
}

/// `AppName` of the files this command writes.
pub fn app_name() -> String {
    format!(
        "surge v{} (DualSPHysics 5.4 compatible solver)",
        env!("CARGO_PKG_VERSION")
    )
}

/// Entry point of `surge run` / `DualSPHysics*`.
pub fn run(argv: &[String]) -> Result<()> {
    let Some(opts) = parse_args(argv)? else {
        return Ok(());
    };
    if let Some(n) = opts.threads.filter(|&n| n > 0) {
        // Ignore the error if a pool already exists (only possible when called twice in-process).
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global();
    }
    let stop = Arc::new(AtomicBool::new(false));
    {
        let s = stop.clone();
        // A second Ctrl-C ends the process at once.
        let _ = ctrlc::set_handler(move || {
            if s.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
        });
    }
    execute(&opts, Some(stop))
}

/// Runs the whole job for parsed options (`stop`: the Ctrl-C flag).
pub fn execute(opts: &RunOptions, stop: Option<Arc<AtomicBool>>) -> Result<()> {
    let wall0 = Instant::now();
    if opts.sv.hdf5 && !opts.sv.binx {
        return Err(Error::Usage(
            "run: -sv:hdf5 converts the Part files after the run: it needs binx output on".into(),
        ));
    }
    let date = run_logs::date_now();
    let run_code = run_logs::new_run_code();
    let app = app_name();
    // `-vres` / `-vr:eulerian` on GenCase's multi-zone VRes output: one Eulerian case first.
    // Without either, a missing <case>.xml next to a <case>_vres00.xml selects it too, as
    // DualSPHysics enables VRes when the zone files exist (spec §14).
    let vres_note = match (opts.vr, &opts.partbegin) {
        (Some(1 | 2) | None, None) => {
            let walls = match (opts.dbc, opts.mdbc) {
                (true, _) => Some(1),
                (_, true) => Some(2),
                _ => None,
            };
            crate::vr::zones::from_gencase_zones(&opts.casepath, walls, &date)?
        }
        _ => None,
    };
    // Load the case (before touching any output, so that a bad case leaves nothing behind).
    let mut case = match &opts.partbegin {
        Some((n, f, dir)) => load_restart(&opts.casepath, dir, *n, *f)?,
        None => load_case(&opts.casepath)?,
    };
    if opts.vr == Some(0) && case.parameters.variable_resolution != 0 {
        return Err(Error::Usage(
            "run: -vr:off: the case has VariableResolution=1 or 2: its particles carry per-particle Mass and Hvar (docs/vr.md §5) and a uniform run would give them all one mass".into(),
        ));
    }
    // The command line overrides the XML parameters before the checks (`-dbc`, `-vr:`).
    apply_overrides(opts, &mut case);
    let (mut feature_warnings, specials) = check_supported(&case)?;
    let c = case.constants.clone();
    let cfl = opts.cfl.unwrap_or(c.cflnumber as f64);
    let mut cfg = RunConfig::from_parameters(&case.parameters, cfl)?;
    cfg.dt_ini = case.symplectic_dt_pre.unwrap_or_else(|| case.dt_ini());
    cfg.dt_min = case.dt_min();
    cfg.nsteps = opts.nsteps;
    if let Some(h) = opts.half_cells {
        cfg.half_cells = h;
    }
    // Variable resolution (docs/vr.md §6): the map and the per-particle masses, read before
    // any output exists.
    let vr_data = if let Some(scheme) = cfg.variable_resolution {
        crate::vr::solver::check_options(&cfg, &case.parameters)?;
        if cfg.kgc == 2 {
            feature_warnings.push(
                "KernelGradientCorrection=2 with VariableResolution=1 is experimental: stable in the refined still-water basin but 7.5% of rho0 g H off at its transition band (docs/vr.md §8.3); -kgc:1 is the tested coupling".into(),
            );
        }
        if cfg.vr_relax_time > 0.0 && !scheme.follows_map() {
            feature_warnings.push(format!(
                "VrRelaxTime={} is ignored with VariableResolution=2 (Lagrangian): every particle keeps its mass and h",
                cfg.vr_relax_time
            ));
        }
        if cfg.kgc != 0 && scheme == crate::vr::scheme::VrScheme::Lagrangian {
            feature_warnings.push(
                "KernelGradientCorrection with VariableResolution=2 (Lagrangian) is untested: on the bundled VR piston tank -kgc:1 loses 11 fluid particles and overshoots the wave heights by up to 29% (docs/vr.md §9.3)".into(),
            );
        }
        let (_, _, xml_path, bi4_path) = solver_case::case_paths(&opts.casepath);
        let file = match &opts.partbegin {
            Some((n, _, dir)) => dir.join(solver_case::part_file_name(*n)),
            None => bi4_path,
        };
        Some(crate::vr::load::load(
            &case,
            &xml_path,
            &file,
            scheme,
            opts.partbegin.is_some(),
            cfg.vr_relax_time,
        )?)
    } else {
        None
    };
    if let Some(v) = &vr_data
        && cfg.variable_resolution == Some(crate::vr::scheme::VrScheme::Eulerian)
        && cfg.vr_relax_time == 0.0
        && let Some(w) = eulerian_band_warning(&v.map, c.data2d)
    {
        feature_warnings.push(w);
    }
    if vr_data.is_some()
        && cfg.variable_resolution == Some(crate::vr::scheme::VrScheme::Eulerian)
        && cfg.vr_relax_time == 0.0
        && case.counts[1] > 0
    {
        feature_warnings.push(
            "VariableResolution=1 (Eulerian) with moving boundaries and VrRelaxTime=0: waves that cross a transition band are partly reflected there (R about (mu-1)/(mu+1) for a mass ratio mu, docs/vr.md §9.1); a VrRelaxTime of several wave periods (-vrrelax:<s>, §10) or -vr:lagrangian (§9) lets them pass".into(),
        );
    }
    if vr_data.is_none() && cfg.vr_relax_time > 0.0 {
        feature_warnings.push(format!(
            "VrRelaxTime={} is ignored without variable resolution (VariableResolution=0)",
            cfg.vr_relax_time
        ));
    }
    // Gauges (formulation spec §11): parsed before any output exists, so a bad one fails early.
    let gauges_el = case
        .xml
        .root
        .child("execution")
        .and_then(|e| e.child("special"))
        .and_then(|s| s.child("gauges"));
    if vr_data.is_some() && gauges_el.is_some_and(|g| !g.is_disabled()) {
        return Err(Error::Usage(
            "VariableResolution=1|2: <special><gauges> are not supported with variable resolution yet (they assume one particle mass)".into(),
        ));
    }
    let mut gauges = match case
        .xml
        .root
        .child("execution")
        .and_then(|e| e.child("special"))
        .and_then(|s| s.child("gauges"))
    {
        Some(g) => {
            let ctes = crate::post::gauges::GaugeCtes {
                dp: c.dp,
                h: c.h as f64,
                mass_fluid: c.massfluid as f64,
                data2d: c.data2d,
                time_out: cfg.time_out,
                time_max: cfg.time_max,
            };
            Some(crate::post::gauges::GaugeSet::parse(
                g,
                ctes,
                std::path::Path::new(""),
            )?)
        }
        None => None,
    };
    let map = case.map_limits().map_err(|e| match opts.domain_fixed {
        Some(_) if case.map_pos.is_none() => Error::Usage(format!("run: -domain_fixed: {e}")),
        _ => e,
    })?;
    let border = match case.map_pos {
        Some(m) => m,
        None => solver_case::domain_limits(
            case.case_pos_min,
            case.case_pos_max,
            c.h,
            c.dp,
            c.data2d,
            case.periodic_axes(),
            &SimulationDomain::default(),
        )
        .unwrap_or(map),
    };
    // Folders.
    let folders::OutputDirs {
        dirout,
        data_dir,
        vtk_dir,
        removed,
    } = folders::prepare(opts, case.first_part)?;
    let run_name = opts
        .runname
        .clone()
        .unwrap_or_else(|| case.case_name.clone());
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr());
        b.set_style(
            ProgressStyle::with_template("{bar:30.cyan/blue} {percent:>3}% {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b
    });
    let mut log = Log {
        out: RunOut::create_at(&dirout.join("Run.out"), false)?,
        bar: None,
    };
    // Header of Run.out.
    let threads = rayon::current_num_threads();
    log.line(format!("\n{app}\n{}", "=".repeat(app.len())))?;
    log.line(format!("Threads by host for parallel execution: {threads}"))?;
    log.line(format!("[Initialising surge run  {date}]"))?;
    if let Ok(exe) = std::env::current_exe() {
        log.line(format!("ProgramFile=\"{}\"", exe.display()))?;
    }
    if let Ok(cwd) = std::env::current_dir() {
        log.line(format!("ExecutionDir=\"{}\"", cwd.display()))?;
    }
    let (_, _, xml_path, bi4_path) = solver_case::case_paths(&opts.casepath);
    log.line(format!("XmlFile=\"{}\"", xml_path.display()))?;
    log.line(format!("OutputDir=\"{}\"", dirout.display()))?;
    log.line(format!("OutputDataDir=\"{}\"", data_dir.display()))?;
    if removed > 0 {
        log.line(format!(
            "Removed {removed} output file(s) of an earlier run in the output folders"
        ))?;
    }
    for n in opts.notes.iter().chain(vres_note.iter()) {
        log.line(format!("Note: {n}"))?;
    }
    for w in case.warnings.clone().iter().chain(feature_warnings.iter()) {
        log.warn(w)?;
    }
    log.line("**Basic case configuration is loaded")?;
    log.line("Loading initial state of particles...")?;
    match &opts.partbegin {
        Some((n, f, dir)) => log.line(format!(
            "Restart from {} (t={}), first PART of this run: {f}",
            dir.join(solver_case::part_file_name(*n)).display(),
            case.restart.as_ref().map(|r| r.time_step).unwrap_or(0.0)
        ))?,
        None => log.line(format!("Loaded file: {}", bi4_path.display()))?,
    }
    log.line(format!(
        "Loaded particles: {}",
        thousands(case.idp.len() as u64)
    ))?;
    log.line(format!(
        "MapRealPos(border)={}-{}",
        v3(border.0),
        v3(border.1)
    ))?;
    log.line(format!("MapRealPos(final)={}-{}", v3(map.0), v3(map.1)))?;
    log.line("**Initial state of particles is loaded")?;
    // Particles (Idp order: boundaries first).
    let rss0 = rss_bytes();
    let particles = case.take_particles()?;
    let np0 = particles.len() as u64;
    let phys = case.physical();
    // Configuration lines.
    let scell = 2.0 * c.h as f64;
    let ncells = [0, 1, 2].map(|a| {
        if c.data2d && a == 1 {
            1u64
        } else {
            (((map.1[a] - map.0[a]) / scell).floor() as u64 + 1).max(1)
        }
    });
    let nctsize = ncells.iter().product::<u64>();
    log.line(
        report::parameters_text(
            &case,
            &run_name,
            &cfg,
            ncells,
            specials.motion_text.as_deref(),
            specials.damping_text.as_deref(),
        )
        .trim_end(),
    )?;
    if let Some(v) = &vr_data {
        log.line(&v.text)?;
    }
    // Simulation.
    let time0 = case.time;
    let mut sim: Box<dyn Stepper> = match vr_data {
        None => sph::build(cfg.clone(), phys, particles, map, time0)?,
        Some(v) => {
            let c = &case.constants;
            let st = crate::vr::solver::VrStart {
                particles,
                mass: v.mass,
                hvar: v.hvar,
                map: v.map,
                phys: crate::vr::solver::VrPhysics::new(
                    &cfg,
                    c.data2d,
                    c.b as f64,
                    c.gamma as f64,
                    c.rhop0 as f64,
                    c.gravity.map(|g| g as f64),
                    cfg.cfl as f64,
                ),
                domain: map,
                rhop_out: cfg.rhop_out,
                time: time0,
                dt_ini: case.symplectic_dt_pre,
                dt_min: case.parameters.dt_min,
                coef_dt_min: case.parameters.coef_dt_min,
                scheme: cfg
                    .variable_resolution
                    .unwrap_or(crate::vr::scheme::VrScheme::Eulerian),
                relax_time: cfg.vr_relax_time,
                coef: v.coef,
                stage: v.stage,
            };
            Box::new(crate::vr::solver::VrRun::build(st, &cfg)?)
        }
    };
    sim.set_specials(specials.motion, specials.damping);
    if cfg.mdbc {
        sim.set_mdbc(case.mdbc_ghosts()?)?;
    }
    if cfg.kgc_walls && !case.parameters.kgc_slip_mkbound.is_empty() {
        sim.set_kgc_slip(sph::sim::kgc_walls::slip_flags(
            &case.blocks,
            &case.parameters.kgc_slip_mkbound,
            case.np() as usize,
        )?);
    }
    let pstate = sim.particles();
    let arrays_bytes = pstate.idp.capacity() * 4
        + pstate.kind.capacity()
        + pstate.pos.capacity() * 24
        + pstate.vel.capacity() * 12
        + pstate.rhop.capacity() * 4
        + pstate.vel_m1.capacity() * 12
        + pstate.rhop_m1.capacity() * 4
        + pstate.pos_m1.capacity() * 24;
    let header = RunHeader::from_case(&case, &app, &run_code, &date, map.0, map.1);
    let writer = if opts.sv.binx {
        Some(PartWriter::create_with(
            &data_dir,
            header,
            WriterOptions {
                no_rtimes: opts.no_rtimes,
                info: opts.sv.info,
            },
        )?)
    } else {
        None
    };
    let parts_csv = if opts.sv.info {
        Some(RunPartsCsv::create(&dirout.join("RunPARTs.csv"))?)
    } else {
        None
    };
    let mut outputs = Outputs {
        log,
        writer,
        parts_csv,
        csv_dir: opts.sv.csv.then(|| data_dir.clone()),
        vtk_dir: opts.sv.vtk.then(|| vtk_dir.clone()),
        csv_sep: opts.csv_sep,
        counts: case.counts,
        map_min: map.0,
        scell,
        two_d: c.data2d,
        nctsize,
        ncells,
        time_max: cfg.time_max,
        first_part: None,
        part_files: 0,
        last_part: None,
        wall_start: Instant::now(),
        wall_last: Instant::now(),
        time_last: time0,
        steps_total: 0,
        dt_clamped_total: 0,
        nout_total: 0,
        max_particles: 0,
        max_cells: 0,
        save_secs: 0.0,
        mem_arrays: arrays_bytes as u64 + 2 * 4 * (nctsize + 1),
        mem_cpu: rss_bytes()
            .zip(rss0)
            .map(|(a, b)| a.saturating_sub(b))
            .unwrap_or(0)
            .max(arrays_bytes as u64),
        rss0,
        mem_measured: false,
        gauges: None,
        extra_parts: if opts.sv.binx {
            crate::io::part_extra::ExtraParts::parse(
                &case.parameters.save_extra_parts,
                "SaveExtraParts",
            )?
        } else {
            None
        },
        app: app.clone(),
    };
    if let Some((mut set, warns)) = gauges.take() {
        set.dir = dirout.clone();
        for w in warns {
            outputs.log.warn(w)?;
        }
        outputs.gauges = Some(set);
    }
    outputs.log.line(format!(
        "\nInitial allocated memory in CPU: {} ({:.2} MiB)",
        thousands(outputs.mem_cpu),
        outputs.mem_cpu as f64 / (1024.0 * 1024.0)
    ))?;
    let t_init = wall0.elapsed().as_secs_f64();
    outputs.log.line(format!(
        "\n[Initialising simulation ({run_code})  {}]",
        run_logs::date_now()
    ))?;
    if let Some(b) = &bar {
        b.set_position(0);
    }
    outputs.log.bar = bar.clone();
    let mut tracked = Tracked {
        inner: sim,
        prog: Progress {
            bar: bar.clone(),
            t_start: time0,
            time_max: cfg.time_max,
            wall0: Instant::now(),
            last_draw: Instant::now() - Duration::from_secs(1),
            step0: 0,
            last_dt: 0.0,
            advance_secs: 0.0,
        },
    };
    let wall_sim = Instant::now();
    let result = sph::run::run(
        &mut tracked,
        &mut outputs,
        cfg.time_max,
        cfg.time_out,
        case.first_part,
        cfg.nsteps,
        stop,
    );
    if let Some(b) = &bar {
        tracked.prog.draw(tracked.inner.as_ref(), true);
        b.finish_and_clear();
    }
    outputs.log.bar = None;
    let t_sim = wall_sim.elapsed().as_secs_f64();
    let sim_ref: &dyn Stepper = tracked.inner.as_ref();
    let t_end = sim_ref.time();
    let nout_by = sim_ref.nout_total();
    // Final summary.
    let totals = outputs.totals();
    let log = &mut outputs.log;
    let (status, code) = match &result {
        Ok(StopReason::TimeMax) => ("Simulation finished".to_string(), 0),
        Ok(StopReason::NSteps) => (
            format!(
                "Simulation stopped after {} steps (-nsteps)",
                thousands(sim_ref.step())
            ),
            0,
        ),
        Ok(StopReason::Interrupted) => ("Simulation interrupted (Ctrl-C)".to_string(), 1),
        Err(_) => ("Simulation stopped by an error".to_string(), 1),
    };
    log.line(format!("\n[{status}  {}]", run_logs::date_now()))?;
    if let Err(e) = &result {
        log.line(format!("*** Exception: {e}"))?;
    }
    let phys_time = t_end - time0;
    let steps = sim_ref.step();
    let nfluid0 = case.counts[3].max(1);
    if case.parameters.wrn_parts_out != 0 && outputs.nout_total * 100 > nfluid0 {
        log.warn(format!(
            "{:.1}% of the fluid particles were excluded ({} of {}: {} out of the domain, {} by density, {} by movement): the simulation may be unstable (check dt, CFL, viscosity)",
            100.0 * outputs.nout_total as f64 / nfluid0 as f64,
            thousands(outputs.nout_total),
            thousands(nfluid0),
            nout_by[1],
            nout_by[2],
            nout_by[3]
        ))?;
    }
    let t_total = wall0.elapsed().as_secs_f64();
    let t_seg = if phys_time > 0.0 {
        t_sim / phys_time
    } else {
        0.0
    };
    let end = report::RunEnd {
        opts,
        case: &case,
        cfg: &cfg,
        dirout: &dirout,
        data_dir: &data_dir,
        vtk_dir: &vtk_dir,
        run_name: &run_name,
        run_code: &run_code,
        app: &app,
        date: &date,
        threads,
        totals,
        np0,
        steps,
        t_end,
        nout_by,
        arrays_bytes,
        t_init,
        t_sim,
        t_seg,
        t_total,
        advance_secs: tracked.prog.advance_secs,
    };
    log.line(report::summary_text(&end).trim_end())?;
    log.write_warnings()?;
    if result.is_err()
        && let Some(p) = outputs.last_part
    {
        log.line(format!(
            "\nThe last valid PART is {} (t={}).",
            solver_case::part_file_name(p),
            outputs.time_last
        ))?;
    }
    log.line(format!("\nFinished execution (code={code}).\n"))?;
    if opts.svres {
        report::write_run_csv(&dirout.join("Run.csv"), &end)?;
    }
    if let Some(c) = outputs.parts_csv.as_mut() {
        c.finish()?;
    }
    if opts.sv.hdf5
        && let Some(first) = outputs.first_part
    {
        // `-sv:+hdf5`: the PARTs of this run as one VTKHDF time series (default variables).
        use crate::post::partvtk;
        let file = dirout.join(format!("{}.vtkhdf", case.case_name));
        let o = partvtk::Options {
            input: partvtk::Input::Dir(data_dir.clone()),
            first: Some(first),
            last: outputs.last_part,
            filters: Default::default(),
            vars: crate::post::vars::DEFAULT_VARS.to_vec(),
            out: partvtk::Outputs {
                hdf5: Some(file),
                ..Default::default()
            },
            filexml: None,
            sep: opts.csv_sep,
        };
        partvtk::run(&o)?;
    }
    match result {
        Ok(StopReason::Interrupted) => Err(Error::Generation(format!(
            "run interrupted by Ctrl-C at t={t_end}; the last PART ({}) is valid and can be restarted with -partbegin",
            outputs
                .last_part
                .map(solver_case::part_file_name)
                .unwrap_or_default()
        ))),
        Ok(_) => Ok(()),
        Err(e) => Err(e),
    }
}
