//! The texts of Run.out (the configuration of the run, the final summary) and Run.csv.

use super::RunOptions;
use super::observer::Totals;
use crate::error::Result;
use crate::generator::BlockKind;
use crate::io::run_logs::{self, CPU_TIMER_NAMES, RunSummary, fmt_g, thousands};
use crate::io::solver_case::LoadedCase;
use crate::sph::config::{KernelKind, RunConfig, StepAlgorithm, ViscoKind};
use std::fmt::Write as _;
use std::path::Path;

fn kernel_name(k: KernelKind) -> &'static str {
    match k {
        KernelKind::Wendland => "Wendland",
        KernelKind::Cubic => "Cubic",
    }
}

fn ddt_name(d: u8) -> &'static str {
    match d {
        0 => "None",
        1 => "Molteni and Colagrossi 2009",
        2 => "Fourtakas et al 2019 (inner)",
        _ => "Fourtakas et al 2019 (full)",
    }
}

fn visco_name(v: ViscoKind) -> &'static str {
    match v {
        ViscoKind::Artificial => "Artificial",
        ViscoKind::Laminar => "Laminar",
        ViscoKind::LaminarSps => "Laminar+SPS",
    }
}

fn shifting_name(s: u8) -> &'static str {
    match s {
        0 => "None",
        1 => "NoBound",
        2 => "NoFixed",
        _ => "Full",
    }
}

/// A value that is an exact f32 (a command-line time) printed as that f32, otherwise as f64.
pub(super) fn short(x: f64) -> String {
    if (x as f32) as f64 == x {
        (x as f32).to_string()
    } else {
        x.to_string()
    }
}

pub(super) fn v3(v: [f64; 3]) -> String {
    format!("({},{},{})", fmt_g(v[0], 6), fmt_g(v[1], 6), fmt_g(v[2], 6))
}

/// The one-line configuration of Run.csv, DualSPHysics style.
fn configuration_text(name: &str, two_d: bool, cfg: &RunConfig) -> String {
    let mut s = format!("{name} - {} - DBC", if two_d { "2D" } else { "3D" });
    match cfg.step {
        StepAlgorithm::Verlet { steps } => {
            let _ = write!(s, " - Verlet - ({steps})");
        }
        StepAlgorithm::Symplectic => s.push_str(" - Symplectic"),
    }
    let _ = write!(s, " - {}", kernel_name(cfg.kernel));
    let vis = match cfg.visco_kind {
        ViscoKind::Artificial => "Artificial",
        ViscoKind::Laminar => "Laminar",
        ViscoKind::LaminarSps => "LaminarSPS",
    };
    let _ = write!(
        s,
        " - Visco_{vis}({}b{})",
        cfg.visco, cfg.visco_bound_factor
    );
    if cfg.ddt > 0 {
        let _ = write!(s, " - DDT{}({})", cfg.ddt, cfg.ddt_value);
    }
    if cfg.shifting > 0 {
        let _ = write!(s, " - Shift_{}", shifting_name(cfg.shifting));
    }
    match cfg.rhop_out {
        Some((a, b)) => {
            let _ = write!(s, " - RhopOut({a}-{b})");
        }
        None => s.push_str(" - RhopOut(None)"),
    }
    s
}

/// The `**Simulation parameters` block of Run.out: the configuration of the run, the particle
/// summary and the stages each time step runs (`ncells`: the map in cells of 2h).
pub(super) fn parameters_text(
    case: &LoadedCase,
    run_name: &str,
    cfg: &RunConfig,
    ncells: [u64; 3],
    motion: Option<&str>,
    damping: Option<&str>,
) -> String {
    let c = &case.constants;
    let scell = 2.0 * c.h as f64;
    let nctsize = ncells.iter().product::<u64>();
    let mut s = String::new();
    let b = |x: bool| if x { "True" } else { "False" };
    let _ = writeln!(
        s,
        "**{}-Simulation parameters:",
        if c.data2d { "2D" } else { "3D" }
    );
    let _ = writeln!(s, "CaseName=\"{}\"", case.case_name);
    let _ = writeln!(s, "RunName=\"{run_name}\"");
    if c.data2d {
        let _ = writeln!(s, "Simulate2DPosY={}", c.data2d_posy);
    }
    let _ = writeln!(
        s,
        "SavePosDouble={}",
        b(case.parameters.save_pos_double != 0)
    );
    let _ = writeln!(s, "SvExtraParts=\"{}\"", case.parameters.save_extra_parts);
    if cfg.mdbc {
        // DualSPHysics's lines for SlipMode 1 (no corrector pass, no penetration control).
        let _ = writeln!(
            s,
            "Boundary=\"mDBC\"\n  SlipMode=\"DBC vel=0\"\n  mDBC-Corrector=False\n  No Penetration=False"
        );
    } else {
        let _ = writeln!(s, "Boundary=\"DBC\"");
    }
    match cfg.step {
        StepAlgorithm::Verlet { steps } => {
            let _ = writeln!(s, "StepAlgorithm=\"Verlet\"\n  VerletSteps={steps}");
        }
        StepAlgorithm::Symplectic => {
            let _ = writeln!(s, "StepAlgorithm=\"Symplectic\"");
        }
    }
    let _ = writeln!(s, "Kernel=\"{}\"", kernel_name(cfg.kernel));
    let _ = writeln!(s, "Viscosity=\"{}\"", visco_name(cfg.visco_kind));
    let _ = writeln!(s, "  Visco={}", cfg.visco);
    let _ = writeln!(s, "  ViscoBoundFactor={}", cfg.visco_bound_factor);
    let _ = writeln!(s, "DensityDiffusion=\"{}\"", ddt_name(cfg.ddt));
    if cfg.ddt > 0 {
        let _ = writeln!(s, "  DensityDiffusionValue={}", cfg.ddt_value);
    }
    let _ = writeln!(s, "Shifting=\"{}\"", shifting_name(cfg.shifting));
    if cfg.shifting > 0 {
        let _ = writeln!(
            s,
            "  ShiftCoef={}\n  ShiftTFS={}",
            cfg.shift_coef, cfg.shift_tfs
        );
    }
    let _ = writeln!(s, "RigidAlgorithm=\"None\"\nFloatingCount=0");
    let cn = case.counts;
    let _ = writeln!(s, "CaseNp={}", thousands(case.np()));
    let _ = writeln!(s, "CaseNbound={}", thousands(case.nbound()));
    let _ = writeln!(s, "CaseNfixed={}", thousands(cn[0]));
    let _ = writeln!(s, "CaseNmoving={}", thousands(cn[1]));
    let _ = writeln!(s, "CaseNfloat={}", thousands(cn[2]));
    let _ = writeln!(s, "CaseNfluid={}", thousands(cn[3]));
    let per: String = ["X", "Y", "Z"]
        .iter()
        .zip(case.periodic_axes())
        .filter(|(_, p)| *p)
        .map(|(a, _)| *a)
        .collect();
    let _ = writeln!(
        s,
        "PeriodicActive=\"{}\"",
        if per.is_empty() { "None" } else { per.as_str() }
    );
    let _ = writeln!(s, "Dp={}", c.dp);
    let _ = writeln!(
        s,
        "KernelH={}  (H/Dp={})",
        fmt_g(c.h as f64, 6),
        fmt_g(c.h as f64 / c.dp, 6)
    );
    let _ = writeln!(s, "KernelSize={}", scell);
    let _ = writeln!(s, "CteB={}", c.b);
    let _ = writeln!(s, "Gamma={}", c.gamma);
    let _ = writeln!(s, "RhopZero={}", c.rhop0);
    let _ = writeln!(s, "Cs0={}", run_logs::sig16(c.cs0_64));
    let _ = writeln!(s, "CFLnumber={}", cfg.cfl);
    let _ = writeln!(s, "DtIni={}", run_logs::sig16(cfg.dt_ini));
    let _ = writeln!(s, "DtMin={}", run_logs::sig16(cfg.dt_min));
    if cfg.dt_fixed > 0.0 {
        let _ = writeln!(s, "DtFixed={}", cfg.dt_fixed);
    }
    let _ = writeln!(s, "DtAllParticles={}", b(cfg.dt_all_particles));
    let _ = writeln!(s, "MassFluid={}", c.massfluid);
    let _ = writeln!(s, "MassBound={}", c.massbound);
    let _ = writeln!(s, "TimeMax={}", short(cfg.time_max));
    let _ = writeln!(s, "TimePart={}", short(cfg.time_out));
    let _ = writeln!(
        s,
        "Gravity=({},{},{})",
        c.gravity[0], c.gravity[1], c.gravity[2]
    );
    match cfg.rhop_out {
        Some((lo, hi)) => {
            let _ = writeln!(s, "RhopOut=True\nRhopOutMin={lo}\nRhopOutMax={hi}");
        }
        None => {
            let _ = writeln!(s, "RhopOut=False");
        }
    }
    let _ = writeln!(s, "MinFluidStop={}", cfg.min_fluid_stop);
    if let Some(n) = cfg.nsteps {
        let _ = writeln!(s, "NstepsBreak={n}");
    }
    let _ = writeln!(
        s,
        "CellMode=\"{}\"",
        if cfg.half_cells { "Half" } else { "Full" }
    );
    let _ = writeln!(
        s,
        "MapCells=({},{},{})  ({} cells)",
        ncells[0],
        ncells[1],
        ncells[2],
        thousands(nctsize)
    );
    let _ = writeln!(s, "\nActive options:");
    for l in cfg.describe() {
        let _ = writeln!(s, "  {l}");
    }
    let _ = writeln!(s, "  Motion={}", motion.map_or("none", |_| "active"));
    let _ = writeln!(s, "  Damping={}", damping.map_or("none", |_| "active"));
    let _ = writeln!(s, "\nParticle summary:");
    let mut first_id = 0u64;
    for (k, label) in [
        (BlockKind::Fixed, "Fixed...."),
        (BlockKind::Moving, "Moving..."),
        (BlockKind::Floating, "Floating."),
        (BlockKind::Fluid, "Fluid...."),
    ] {
        let n = cn[k as usize];
        let mks: Vec<String> = case
            .blocks
            .iter()
            .filter(|bl| bl.kind == k)
            .map(|bl| bl.mk.to_string())
            .collect();
        if n > 0 {
            let _ = writeln!(
                s,
                "  {label}: {}  id:({}-{})   MKs:{} ({})",
                thousands(n),
                first_id,
                first_id + n - 1,
                mks.len(),
                mks.join(",")
            );
        } else {
            let _ = writeln!(s, "  {label}: 0");
        }
        first_id += n;
    }
    let _ = writeln!(
        s,
        "\nTotal particles: {} (bound={} (fx={} mv={} ft={}) fluid={})",
        thousands(case.np()),
        case.nbound(),
        cn[0],
        cn[1],
        cn[2],
        cn[3]
    );
    // The stages this scene activates, in the order of each step (formulation spec §9.1).
    let _ = writeln!(s, "\n[Active stages of each time step]");
    if cfg.mdbc {
        let _ = writeln!(
            s,
            "  0. mDBC: the density of every boundary particle with a normal extrapolated from the fluid at its ghost node (before the Verlet step / the Symplectic predictor; src/sph/mdbc.rs)"
        );
    }
    let _ = writeln!(
        s,
        "  1. Forces: {} kernel ({}), {} viscosity (Visco={}, ViscoBoundFactor={}), DDT {}, {} boundaries",
        kernel_name(cfg.kernel),
        if c.data2d { "2D" } else { "3D" },
        visco_name(cfg.visco_kind),
        cfg.visco,
        cfg.visco_bound_factor,
        ddt_name(cfg.ddt),
        if cfg.mdbc { "mDBC" } else { "DBC" }
    );
    let _ = writeln!(
        s,
        "  2. Time step: {}",
        if cfg.dt_fixed > 0.0 {
            format!("fixed dt={}", cfg.dt_fixed)
        } else {
            format!(
                "variable (CFL={}, DtMin={}){}",
                cfg.cfl,
                cfg.dt_min,
                if matches!(cfg.step, StepAlgorithm::Symplectic) {
                    format!(", DtIni={}", cfg.dt_ini)
                } else {
                    String::new()
                }
            )
        }
    );
    let _ = writeln!(
        s,
        "  3. Update: {}",
        match cfg.step {
            StepAlgorithm::Verlet { steps } => format!("Verlet, an Euler step every {steps} steps"),
            StepAlgorithm::Symplectic =>
                "Symplectic predictor-corrector (two force evaluations per step)".into(),
        }
    );
    let _ = writeln!(
        s,
        "  4. Shifting: {}",
        if cfg.shifting > 0 {
            format!(
                "{} (ShiftCoef={}, ShiftTFS={})",
                shifting_name(cfg.shifting),
                cfg.shift_coef,
                cfg.shift_tfs
            )
        } else {
            "off".into()
        }
    );
    let _ = writeln!(
        s,
        "  5. Exclusion of fluid: out of the domain, {}, movement over 0.9*2h per step",
        match cfg.rhop_out {
            Some((lo, hi)) => format!("density out of [{lo}, {hi}]"),
            None => "no density limits".into(),
        }
    );
    if let Some(d) = damping {
        let _ = writeln!(s, "  5a. Damping (after the update): {d}");
    }
    if let Some(m) = motion {
        let _ = writeln!(s, "  5b. Motion (after the update): {m}");
    }
    let _ = writeln!(
        s,
        "  6. Cell division: cells of {} over a map of {}x{}x{} cells of 2h={}, boundary and fluid sorted by cell",
        if cfg.half_cells {
            "h (half mode)"
        } else {
            "2h (full mode)"
        },
        ncells[0],
        ncells[1],
        ncells[2],
        scell
    );
    // The optional stages that change the cost of a step: those the scene activated are
    // listed with what they do, the others once on the "Not active" line.
    let mut off = Vec::new();
    if motion.is_none() {
        off.push("moving boundaries");
    }
    off.push("floating bodies");
    if damping.is_none() {
        off.push("damping");
    }
    let periodic: Vec<&str> = ["x", "y", "z"]
        .into_iter()
        .zip(case.periodic_axes())
        .filter_map(|(a, on)| on.then_some(a))
        .collect();
    if periodic.is_empty() {
        off.push("periodicity");
    } else {
        let _ = writeln!(
            s,
            "  7. Periodicity in {}: images of the particles within 2h of a periodic side join the neighbour search",
            periodic.join(", ")
        );
    }
    match cfg.kgc {
        0 => off.push("kernel-gradient correction"),
        k => {
            let _ = writeln!(
                s,
                "  8. Kernel-gradient correction (KGC order {k}): a pre-pass per force evaluation builds each fluid particle's corrected kernel gradients (docs/kgc.md)"
            );
        }
    }
    let gauges = case
        .xml
        .root
        .child("execution")
        .and_then(|e| e.child("special"))
        .and_then(|sp| sp.child("gauges"))
        .is_some_and(|g| !g.is_disabled());
    if gauges {
        let _ = writeln!(
            s,
            "  9. Gauges (<special><gauges>): computed after a step whenever their ComputeDt is due"
        );
    } else {
        off.push("gauges");
    }
    off.push("inlets");
    let _ = writeln!(s, "  Not active: {}", off.join(", "));
    s
}

/// What the end of a run reports: the final summary of Run.out and Run.csv.
pub(super) struct RunEnd<'a> {
    pub opts: &'a RunOptions,
    pub case: &'a LoadedCase,
    pub cfg: &'a RunConfig,
    pub dirout: &'a Path,
    pub data_dir: &'a Path,
    pub vtk_dir: &'a Path,
    pub run_name: &'a str,
    pub run_code: &'a str,
    pub app: &'a str,
    pub date: &'a str,
    /// Threads of the parallel execution.
    pub threads: usize,
    /// Totals over the PARTs written.
    pub totals: Totals,
    /// Particles at the start of the simulation.
    pub np0: u64,
    pub steps: u64,
    /// Simulation time at the end [s].
    pub t_end: f64,
    /// Excluded particles (total, by position, by density, by movement).
    pub nout_by: [u64; 4],
    /// Size of the particle arrays [bytes].
    pub arrays_bytes: usize,
    /// Wall times [s]: initialisation, simulation, per physical second, total, in the steps.
    pub t_init: f64,
    pub t_sim: f64,
    pub t_seg: f64,
    pub t_total: f64,
    pub advance_secs: f64,
}

/// The final summary of Run.out (after the `[Simulation finished]` line): counts, run
/// times, memory and the list of output files.
pub(super) fn summary_text(e: &RunEnd) -> String {
    let RunEnd {
        opts,
        dirout,
        data_dir,
        vtk_dir,
        totals: outputs,
        np0,
        steps,
        nout_by,
        arrays_bytes,
        t_sim,
        t_seg,
        t_total,
        advance_secs,
        ..
    } = *e;
    let mut s = String::new();
    let _ = writeln!(s, "Particles of simulation (initial): {}", thousands(np0));
    let _ = writeln!(
        s,
        "DTs adjusted to DtMin............: {}",
        thousands(outputs.dt_clamped_total)
    );
    let _ = writeln!(
        s,
        "Excluded particles...............: {}",
        thousands(outputs.nout_total)
    );
    if outputs.nout_total > 0 {
        let _ = writeln!(
            s,
            "  by position / density / movement: {} / {} / {}",
            nout_by[1], nout_by[2], nout_by[3]
        );
    }
    let _ = writeln!(s, "Total Runtime....................: {t_total:.6} sec.");
    let _ = writeln!(s, "Simulation Runtime...............: {t_sim:.6} sec.");
    let _ = writeln!(s, "Runtime per physical second......: {t_seg:.6} sec.");
    let _ = writeln!(
        s,
        "Steps per second.................: {:.6}",
        if t_sim > 0.0 {
            steps as f64 / t_sim
        } else {
            0.0
        }
    );
    let _ = writeln!(s, "Steps of simulation..............: {}", thousands(steps));
    let _ = writeln!(
        s,
        "PART files.......................: {}",
        thousands(outputs.part_files)
    );
    let _ = writeln!(
        s,
        "Maximum number of particles......: {}",
        thousands(outputs.max_particles)
    );
    let _ = writeln!(
        s,
        "Maximum number of cells..........: {}",
        thousands(outputs.max_cells)
    );
    let _ = writeln!(
        s,
        "CPU Memory.......................: {} ({:.2} MiB)",
        thousands(outputs.mem_cpu),
        outputs.mem_cpu as f64 / (1024.0 * 1024.0)
    );
    let _ = writeln!(
        s,
        "Memory per particle..............: {} bytes (process memory growth of the simulation state / {} particles{}); particle arrays alone {} bytes",
        outputs.mem_cpu / np0.max(1),
        thousands(np0),
        if np0 < 100_000 {
            ", fixed overheads dominate below ~100,000 particles"
        } else {
            ""
        },
        arrays_bytes as u64 / np0.max(1)
    );
    let _ = writeln!(
        s,
        "Time in the SPH steps............: {:.6} sec.",
        advance_secs
    );
    let _ = writeln!(
        s,
        "Time saving PART files...........: {:.6} sec.",
        outputs.save_secs
    );
    let _ = writeln!(s, "\n[Output files]");
    let rel = |p: &Path| {
        p.strip_prefix(dirout)
            .map(|r| r.display().to_string())
            .unwrap_or_else(|_| p.display().to_string())
    };
    if opts.svres {
        let _ = writeln!(
            s,
            "- Run.csv: one line CSV file with execution parameters and other simulation data."
        );
    }
    let _ = writeln!(s, "- Run.out: log file of the simulation.");
    if opts.sv.info {
        let _ = writeln!(s, "- RunPARTs.csv: extra information of simulated PARTs.");
    }
    if opts.sv.binx {
        let d = rel(data_dir);
        let _ = writeln!(
            s,
            "- {d}/Part_Head.ibi4: basic information of the simulation data."
        );
        let _ = writeln!(
            s,
            "- {d}/PartInfo.ibi4: execution information for each PART."
        );
        let _ = writeln!(
            s,
            "- {d}/PartOut_???.obi4: particles excluded during the simulation."
        );
        let _ = writeln!(s, "- {d}/Part_????.bi4: particle data at each PART.");
    }
    if opts.sv.csv {
        let _ = writeln!(
            s,
            "- {}/PartCsv_????.csv: particle data at each PART (CSV).",
            rel(data_dir)
        );
    }
    if opts.sv.vtk {
        let _ = writeln!(
            s,
            "- {}/PartVtk_????.vtk: particle data at each PART (VTK).",
            rel(vtk_dir)
        );
    }
    s
}

/// Writes Run.csv (`-svres`).
pub(super) fn write_run_csv(path: &Path, e: &RunEnd) -> Result<()> {
    let RunEnd {
        case,
        cfg,
        run_name,
        run_code,
        app,
        date,
        threads,
        totals: outputs,
        np0,
        steps,
        t_end,
        nout_by,
        t_init,
        t_sim,
        t_seg,
        t_total,
        ..
    } = *e;
    let c = &case.constants;
    let mut timers: Vec<(String, f64)> = CPU_TIMER_NAMES
        .iter()
        .map(|n| (n.to_string(), 0.0))
        .collect();
    for (n, v) in timers.iter_mut() {
        match n.as_str() {
            "VA-Init" => *v = t_init,
            "SU-SavePart" => *v = outputs.save_secs,
            _ => {}
        }
    }
    run_logs::write_run_csv(
        path,
        &RunSummary {
            run_name: run_name.to_string(),
            run_code: run_code.to_string(),
            app_name: app.to_string(),
            date_time: date.to_string(),
            np: np0,
            t_simul: t_sim,
            t_seg,
            t_total,
            mem_cpu: outputs.mem_cpu,
            mem_gpu: 0,
            mem_gpu_cells: 0,
            steps,
            gpips: None,
            physical_time: t_end,
            part_files: outputs.part_files,
            parts_out: outputs.nout_total,
            max_particles: outputs.max_particles,
            max_cells: outputs.max_cells,
            hardware: "CPU".into(),
            run_mode: format!("CellsFull - Pos-Double - Rayon(Threads:{threads})"),
            configuration: configuration_text(run_name, c.data2d, cfg),
            nbound: case.nbound(),
            nfixed: case.counts[0],
            dp: c.dp,
            h: c.h as f64,
            parts_out_rho: nout_by[2],
            parts_out_vel: nout_by[3],
            timers,
        },
    )?;
    Ok(())
}
