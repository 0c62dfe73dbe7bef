//! The DualSPHysics command line of `surge run`: the help text, the parsing into
//! [`RunOptions`] (formulation spec §12) and the overrides they apply to
//! `<execution><parameters>`.

use super::app_name;
use crate::case::parameters::{DomainLimit, SimulationDomain};
use crate::cli::args::DsphArgs;
use crate::error::{Error, Result};
use crate::io::solver_case::LoadedCase;
use crate::sph::config::KernelKind;
use std::path::PathBuf;

pub const USAGE: &str = "\
Usage: surge run <casepath> [<dirout>] [options]   (also: DualSPHysics* <casepath> [<dirout>] ...)

  <casepath>   dir/CaseName of the case, without extension: reads CaseName.xml and CaseName.bi4
               (as written by GenCase)
  <dirout>     output folder (default: the current directory, as DualSPHysics)

 Execution:
  -cpu                  run on the CPU (default; the only back end)
  -gpu[:id]             not available: surge has no GPU back end yet
  -ompthreads:<n>       number of threads (0 = all cores)
  -stable               accepted (surge results do not depend on the thread count)
  -cellmode:<full|half> neighbour search on cells of 2h (full) or h (half, surge's default:
                        faster, same physics); Part file cell values are those of full mode
 Formulation (override <execution><parameters>):
  -dbc                  dynamic boundary conditions (Boundary=1, the default)
  -mdbc                 modified DBC (Boundary=2, SlipMode=1: vel=0; needs the Case.bi4
                        normals of <normals>); -mdbc_noslip / -mdbc_freeslip are not
                        supported
  -vr:<eulerian|lagrangian|off>
                        variable resolution (surge, docs/vr.md) of a case whose particles
                        carry Mass and Hvar: eulerian (VariableResolution=1) lets mass and h
                        follow the <vres> map, lagrangian (2) keeps each particle's own
  -vrrelax:<s>          with -vr:eulerian, mass and h relax to the map over <s> seconds
                        (VrRelaxTime; 0, the default: they follow it exactly); for waves
                        crossing a band, several wave periods (docs/vr.md §10)
  -vres                 DualSPHysics's VRes flag: selects surge's Eulerian scheme; a GenCase
                        multi-zone case (<casepath>_vres00.xml ...) is regenerated as one
                        Eulerian case <casepath>.xml/.bi4 from the <vres> of its casedef
  -symplectic           Symplectic time stepping
  -verlet[:steps]       Verlet time stepping, an Euler step every <steps> steps
  -wendland             Wendland kernel
  -cubic                cubic spline kernel
  -viscoart:<v>         artificial viscosity (alpha)
  -viscolam:<v>         laminar viscosity (m^2/s)
  -viscolamsps:<v>      laminar viscosity (m^2/s) with the Smagorinsky SPS turbulence model
  -viscoboundfactor:<v> factor of the viscosity for fluid-boundary pairs
  -ddt:<mode>           density diffusion: none|0, 1 (Molteni), 2 (Fourtakas), 3 (Fourtakas full)
  -ddtvalue:<v>         density diffusion coefficient (0-1)
  -shifting:<mode>      none, nobound, nofixed, full
  -kgc:<0|1|2>          kernel-gradient correction (surge, docs/kgc.md): 0 off, 1 first order,
                        2 second order (KernelGradientCorrection)
  -kgcwalls:<0|1>       with -kgc: 0 DBC walls, 1 Neumann-by-Dirichlet walls (KgcWalls)
 Simulation:
  -tmax:<t>             end time of the simulation [s]
  -tout:<t>             time between PART outputs [s]
  -cfl:<v>              CFL number
  -rhopout:<min>:<max>  density limits of fluid exclusion
  -domain_fixed:xmin:ymin:zmin:xmax:ymax:zmax   fixed simulation domain
  -ftpause:<t>          accepted (no floating bodies are supported)
  -partbegin:<n>[:<first>] <dir>   restart from <dir>/Part_<n>.bi4 (the data folder of the
                        earlier run); outputs are numbered from <first> (default <n>)
  -nsteps:<n>           stop after <n> steps (0 = no limit)
  -name <casepath>  -dirout <dir>  -runname <name>
  -dirdataout <dir>     data folder, relative to <dirout> (default data)
 Output:
  -sv:<formats>         list of: none, binx (bi4), info, csv, vtk, hdf5; '+x' adds, '-x' removes
                        (default binx,info), e.g. -sv:+csv,vtk
  -svres:<0/1>          write Run.csv (default 1)
  -svtimers:<0/1>       accepted
  -saveposdouble:<0/1>  store positions as double in Part files
  -svextraparts:<n|list> PARTs that get PartExtra_XXXX.bi4 (mDBC restart data): every n-th
                        PART, or a list such as 2,10-20,30-60:10 (SaveExtraParts; default none)
  -nortimes:<0/1>       mask run code, date and run times in Part files (default 1)
  -csvsep:<0/1>         separator of the CSV files: 0 ';' (default), 1 ','
  -createdirs:<0/1>     create the output folders (default 1)
  -h                    this help
Options may also be written --tmax 0.1, --sv=+csv, ...";

const TOOL: &str = "run";

/// Options that DualSPHysics writes `-name <value>` (value in the next argument).
const SPACE_VALUE: &[&str] = &["dirdataout", "name", "dirout", "runname"];

const KNOWN: &[&str] = &[
    "vr",
    "vrrelax",
    "vres",
    "cpu",
    "gpu",
    "ompthreads",
    "stable",
    "cellmode",
    "dbc",
    "mdbc",
    "mdbc_noslip",
    "mdbc_freeslip",
    "symplectic",
    "verlet",
    "wendland",
    "cubic",
    "viscoart",
    "viscolam",
    "viscolamsps",
    "viscoboundfactor",
    "ddt",
    "ddtvalue",
    "shifting",
    "kgc",
    "kgcwalls",
    "tmax",
    "tout",
    "cfl",
    "rhopout",
    "domain_fixed",
    "ftpause",
    "partbegin",
    "nsteps",
    "name",
    "dirout",
    "runname",
    "dirdataout",
    "sv",
    "svres",
    "svtimers",
    "saveposdouble",
    "nortimes",
    "csvsep",
    "createdirs",
    "svextraparts",
    "h",
    "help",
    "ver",
];

/// Output formats of `-sv`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SvFormats {
    pub binx: bool,
    pub info: bool,
    pub csv: bool,
    pub vtk: bool,
    /// `-sv:+hdf5`: one VTKHDF file `<dirout>/<case>.vtkhdf` with every PART (feature hdf5).
    pub hdf5: bool,
}

impl Default for SvFormats {
    fn default() -> Self {
        SvFormats {
            binx: true,
            info: true,
            csv: false,
            vtk: false,
            hdf5: false,
        }
    }
}

impl SvFormats {
    /// `-sv:` list: plain or `+` names add a format, `-` names remove it, `none` clears all.
    pub fn parse(list: &str) -> Result<SvFormats> {
        let mut s = SvFormats::default();
        for raw in list.split(',') {
            let t = raw.trim().to_ascii_lowercase();
            if t.is_empty() {
                continue;
            }
            let (on, name) = match t.strip_prefix('-') {
                Some(n) => (false, n),
                None => (true, t.strip_prefix('+').unwrap_or(&t)),
            };
            match name {
                "none" => {
                    s = SvFormats {
                        binx: false,
                        info: false,
                        csv: false,
                        vtk: false,
                        hdf5: false,
                    }
                }
                "binx" | "bin" | "bi4" => s.binx = on,
                "info" | "inf" => s.info = on,
                "csv" => s.csv = on,
                "vtk" => s.vtk = on,
                "hdf5" | "vtkhdf" => {
                    if on && !cfg!(feature = "hdf5") {
                        return Err(Error::Usage(
                            "-sv:hdf5 needs surge built with the cargo feature hdf5 (cargo build --release --features hdf5)".into(),
                        ));
                    }
                    s.hdf5 = on
                }
                _ => {
                    return Err(Error::Usage(format!(
                        "run: -sv: unknown format '{raw}' (valid: none, binx, bi4, info, csv, vtk, with + or - in front)"
                    )));
                }
            }
        }
        Ok(s)
    }
}

/// The parsed command line.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    pub casepath: PathBuf,
    /// Output folder ("." when not given).
    pub dirout: PathBuf,
    /// Data folder (relative to dirout unless absolute).
    pub dirdataout: PathBuf,
    pub runname: Option<String>,
    /// (N, F, dir) of `-partbegin:N[:F] dir`.
    pub partbegin: Option<(u32, u32, PathBuf)>,
    pub threads: Option<usize>,
    /// `-cellmode`: Some(true) half (cells of h), Some(false) full (2h).
    pub half_cells: Option<bool>,
    pub symplectic: bool,
    pub verlet: Option<Option<u32>>,
    pub kernel: Option<KernelKind>,
    /// (ViscoTreatment, value).
    pub visco: Option<(i32, f64)>,
    pub visco_bound_factor: Option<f64>,
    pub ddt: Option<i32>,
    pub ddt_value: Option<f64>,
    pub shifting: Option<i32>,
    /// `-kgc:<0|1|2>` (KernelGradientCorrection).
    pub kgc: Option<i32>,
    /// `-kgcwalls:<0|1>` (KgcWalls).
    pub kgc_walls: Option<i32>,
    pub tmax: Option<f64>,
    pub tout: Option<f64>,
    pub cfl: Option<f64>,
    pub rhopout: Option<(f64, f64)>,
    pub domain_fixed: Option<([f64; 3], [f64; 3])>,
    pub nsteps: Option<u64>,
    pub sv: SvFormats,
    pub svres: bool,
    pub save_pos_double: Option<bool>,
    pub no_rtimes: bool,
    pub csv_sep: char,
    pub createdirs: bool,
    /// Notes for Run.out about accepted no-op options.
    pub notes: Vec<String>,
    /// `-vr:eulerian` / `-vres` (Some(1)), `-vr:lagrangian` (Some(2)) or `-vr:off` (Some(0)):
    /// the VariableResolution the command line sets.
    pub vr: Option<i32>,
    /// `-vrrelax:<s>` (VrRelaxTime).
    pub vr_relax: Option<f64>,
    /// DualSPHysics's `-vres` was given (a GenCase multi-zone case is turned into one Eulerian
    /// case, docs/vr.md §6).
    pub vres_flag: bool,
    /// `-dbc`: Boundary=1.
    pub dbc: bool,
    /// `-mdbc`: Boundary=2 with SlipMode=1.
    pub mdbc: bool,
    /// `-svextraparts:<v>`: SaveExtraParts.
    pub sv_extra_parts: Option<String>,
}

fn f32r(v: f64) -> f64 {
    v as f32 as f64
}

fn flag01(a: &DsphArgs, name: &str, default: bool) -> Result<bool> {
    match a.get(name) {
        None => Ok(default),
        Some(None) => Ok(true),
        Some(Some(v)) => match v.trim() {
            "0" => Ok(false),
            "1" => Ok(true),
            _ => Err(Error::Usage(format!(
                "run: option -{name} must be 0 or 1, found '{v}'"
            ))),
        },
    }
}

fn num(a: &DsphArgs, name: &str) -> Result<Option<f64>> {
    let v = a.value::<f64>(TOOL, name, "a number")?;
    if let Some(x) = v
        && !x.is_finite()
    {
        return Err(Error::Usage(format!(
            "run: option -{name}: expected a finite number, found {x}"
        )));
    }
    Ok(v)
}

fn bad(name: &str, v: impl std::fmt::Display, why: &str) -> Error {
    Error::Usage(format!("run: option -{name}:{v}: {why}"))
}

/// Moves the `-name value` forms of DualSPHysics into `--name=value` and takes the directory
/// that follows `-partbegin:N[:F]`.
fn prepass(argv: &[String]) -> Result<(Vec<String>, Option<PathBuf>)> {
    let mut out = Vec::with_capacity(argv.len());
    let mut pdir = None;
    let mut i = 0;
    while i < argv.len() {
        let a = &argv[i];
        let low = a.to_ascii_lowercase();
        let single = low.starts_with('-') && !low.starts_with("--");
        let bare = low.trim_start_matches('-');
        let (word, inline) = match bare.split_once([':', '=']) {
            Some((w, _)) => (w.to_string(), true),
            None => (bare.to_string(), false),
        };
        if low.starts_with('-') && word == "partbegin" {
            let spec = if inline {
                a.trim_start_matches('-')[word.len() + 1..].to_string()
            } else if !single && i + 1 < argv.len() {
                i += 1;
                argv[i].clone()
            } else {
                return Err(Error::Usage(
                    "run: -partbegin needs a PART number: -partbegin:<n>[:<first>] <dir>".into(),
                ));
            };
            if i + 1 >= argv.len() {
                return Err(Error::Usage(
                    "run: -partbegin:<n>[:<first>] must be followed by the data folder of the earlier run (e.g. out/data)".into(),
                ));
            }
            i += 1;
            pdir = Some(PathBuf::from(&argv[i]));
            out.push(format!("--partbegin={spec}"));
        } else if single && !inline && SPACE_VALUE.contains(&word.as_str()) {
            if i + 1 >= argv.len() {
                return Err(Error::Usage(format!(
                    "run: option -{word} needs a value: -{word} <value>"
                )));
            }
            i += 1;
            out.push(format!("--{word}={}", argv[i]));
        } else {
            out.push(a.clone());
        }
        i += 1;
    }
    Ok((out, pdir))
}

/// Parses the command line (no file is touched). `Ok(None)` after `-h` / `-ver`.
pub fn parse_args(argv: &[String]) -> Result<Option<RunOptions>> {
    let (argv, pdir) = prepass(argv)?;
    let a = DsphArgs::parse(
        &argv,
        &[
            "ompthreads",
            "tmax",
            "tout",
            "cfl",
            "viscoart",
            "viscolam",
            "viscolamsps",
            "viscoboundfactor",
            "ddt",
            "ddtvalue",
            "shifting",
            "kgc",
            "kgcwalls",
            "vrrelax",
            "rhopout",
            "domain_fixed",
            "nsteps",
            "sv",
            "svres",
            "nortimes",
            "saveposdouble",
            "csvsep",
            "createdirs",
            "svextraparts",
        ],
    );
    a.check_known(TOOL, KNOWN)?;
    if a.has("h") || a.has("help") {
        println!("{USAGE}");
        return Ok(None);
    }
    if a.has("ver") {
        println!("{}", app_name());
        return Ok(None);
    }
    let mut notes = Vec::new();
    // Execution.
    if a.has("gpu") {
        return Err(Error::Usage(
            "run: -gpu: surge has no GPU back end yet; run on the CPU (-cpu, the default)".into(),
        ));
    }
    for m in ["mdbc_noslip", "mdbc_freeslip"] {
        if a.has(m) {
            return Err(Error::Usage(format!(
                "run: -{m}: mDBC SlipMode 2/3 is not supported; use -mdbc (SlipMode 1, vel=0) or -dbc"
            )));
        }
    }
    if a.has("mdbc") && a.has("dbc") {
        return Err(Error::Usage(
            "run: -dbc and -mdbc both given: choose one boundary condition".into(),
        ));
    }
    // Variable resolution (issue 7, docs/vr.md §6): `-vr:eulerian` or DualSPHysics's `-vres`
    // select surge's Eulerian scheme; `-vr:off` is the default.
    let vr = match a.get("vr") {
        None => a.has("vres").then_some(1),
        Some(v) => {
            let v = v.unwrap_or("");
            match crate::vr::scheme::VrScheme::from_option(v) {
                Some(scheme) => Some(scheme.parameter()),
                None if matches!(v.trim().to_ascii_lowercase().as_str(), "off" | "0") => Some(0),
                None => {
                    return Err(Error::Usage(format!(
                        "run: -vr: expected eulerian, lagrangian or off, found '{v}'"
                    )));
                }
            }
        }
    };
    if a.has("vres") {
        notes.push(
            "-vres: surge runs its variable-resolution scheme (one case whose particles carry their mass and h, Eulerian unless -vr:lagrangian, docs/vr.md), not DualSPHysics's multi-domain VRes with buffer zones".into(),
        );
    }
    let vres_flag = a.has("vres");
    let vr_relax = num(&a, "vrrelax")?;
    if let Some(t) = vr_relax
        && !(t.is_finite() && t >= 0.0)
    {
        return Err(bad(
            "vrrelax",
            t,
            "expected a time >= 0 in seconds (0: mass and h follow the resolution map exactly)",
        ));
    }
    let threads = a.value::<usize>(TOOL, "ompthreads", "a thread count")?;
    if a.has("stable") {
        notes.push("-stable: accepted (surge results do not depend on the thread count)".into());
    }
    let half_cells = match a.get("cellmode") {
        None => None,
        Some(v) => match v.map(|s| s.trim().to_ascii_lowercase()).as_deref() {
            Some("full") | Some("2h") => Some(false),
            Some("half") | Some("h") => Some(true),
            _ => {
                return Err(Error::Usage(format!(
                    "run: -cellmode: expected full or half, found '{}'",
                    v.unwrap_or("")
                )));
            }
        },
    };
    // Formulation.
    let symplectic = a.has("symplectic");
    let verlet = match a.get("verlet") {
        None => None,
        Some(None) => Some(None),
        Some(Some(_)) => {
            let n = a
                .value::<u32>(TOOL, "verlet", "a number of steps")?
                .unwrap();
            if n == 0 {
                return Err(bad("verlet", n, "the number of steps must be at least 1"));
            }
            Some(Some(n))
        }
    };
    if symplectic && verlet.is_some() {
        return Err(Error::Usage(
            "run: -symplectic and -verlet cannot be given together".into(),
        ));
    }
    let kernel = match (a.has("wendland"), a.has("cubic")) {
        (true, true) => {
            return Err(Error::Usage(
                "run: -wendland and -cubic cannot be given together".into(),
            ));
        }
        (true, false) => Some(KernelKind::Wendland),
        (false, true) => Some(KernelKind::Cubic),
        _ => None,
    };
    let lam_sps = num(&a, "viscolamsps")?;
    if let Some(v) = lam_sps.filter(|v| !(0.0..=0.001).contains(v)) {
        return Err(bad(
            "viscolamsps",
            v,
            "expected a kinematic viscosity in [0, 0.001] m^2/s",
        ));
    }
    let given = [a.has("viscoart"), a.has("viscolam"), a.has("viscolamsps")];
    if given.iter().filter(|g| **g).count() > 1 {
        return Err(Error::Usage(
            "run: give only one of -viscoart, -viscolam and -viscolamsps".into(),
        ));
    }
    let visco = match (num(&a, "viscoart")?, num(&a, "viscolam")?) {
        _ if lam_sps.is_some() => lam_sps.map(|v| (2, f32r(v))),
        (Some(_), Some(_)) => unreachable!("checked above"),
        (Some(v), None) => {
            if !(0.0..=10.0).contains(&v) {
                return Err(bad("viscoart", v, "expected a value in [0, 10]"));
            }
            Some((1, f32r(v)))
        }
        (None, Some(v)) => {
            if !(0.0..=0.001).contains(&v) {
                return Err(bad(
                    "viscolam",
                    v,
                    "expected a kinematic viscosity in [0, 0.001] m^2/s",
                ));
            }
            Some((3, f32r(v)))
        }
        (None, None) => None,
    };
    let visco_bound_factor = num(&a, "viscoboundfactor")?;
    if let Some(v) = visco_bound_factor
        && v < 0.0
    {
        return Err(bad("viscoboundfactor", v, "must be >= 0"));
    }
    let ddt = match a.get("ddt") {
        None => None,
        Some(None) => {
            return Err(Error::Usage(
                "run: option -ddt needs a value: -ddt:<none|0|1|2|3>".into(),
            ));
        }
        Some(Some(v)) => Some(match v.trim().to_ascii_lowercase().as_str() {
            "none" | "0" => 0,
            "1" | "molteni" => 1,
            "2" | "fourtakas" => 2,
            "3" | "fourtakasfull" | "fourtakas_full" => 3,
            _ => {
                return Err(bad(
                    "ddt",
                    v,
                    "expected none, 0, 1 (Molteni), 2 (Fourtakas) or 3 (Fourtakas full)",
                ));
            }
        }),
    };
    let ddt_value = num(&a, "ddtvalue")?;
    if let Some(v) = ddt_value
        && !(0.0..=1.0).contains(&v)
    {
        return Err(bad("ddtvalue", v, "expected a value in [0, 1]"));
    }
    let shifting = match a.get("shifting") {
        None => None,
        Some(v) => Some(match v.map(|s| s.trim().to_ascii_lowercase()).as_deref() {
            Some("none") => 0,
            Some("nobound") => 1,
            Some("nofixed") => 2,
            Some("full") => 3,
            Some("fulladv") => {
                return Err(Error::Usage(
                        "run: -shifting:fulladv (advanced shifting) is not supported yet; use none, nobound, nofixed or full".into(),
                    ));
            }
            _ => {
                return Err(Error::Usage(format!(
                    "run: -shifting: expected none, nobound, nofixed or full, found '{}'",
                    v.unwrap_or("")
                )));
            }
        }),
    };
    let kgc = match a.get("kgc") {
        None => None,
        Some(v) => Some(match v.map(str::trim) {
            Some("0") => 0,
            Some("1") => 1,
            Some("2") => 2,
            _ => {
                return Err(bad(
                    "kgc",
                    v.unwrap_or(""),
                    "expected 0 (off), 1 (first order) or 2 (second order)",
                ));
            }
        }),
    };
    let kgc_walls = match a.get("kgcwalls") {
        None => None,
        Some(v) => Some(match v.map(str::trim) {
            Some("0") => 0,
            Some("1") => 1,
            _ => {
                return Err(bad(
                    "kgcwalls",
                    v.unwrap_or(""),
                    "expected 0 (DBC walls) or 1 (Neumann-by-Dirichlet walls)",
                ));
            }
        }),
    };
    // Simulation.
    let tmax = num(&a, "tmax")?;
    if let Some(t) = tmax
        && t < 0.0
    {
        return Err(bad("tmax", t, "must be >= 0"));
    }
    let tout = num(&a, "tout")?;
    if let Some(t) = tout
        && t <= 0.0
    {
        return Err(bad("tout", t, "must be > 0"));
    }
    let cfl = num(&a, "cfl")?;
    if let Some(c) = cfl
        && c <= 0.0
    {
        return Err(bad("cfl", c, "must be > 0"));
    }
    let rhopout = match a.get("rhopout") {
        None => None,
        Some(v) => {
            let parts: Vec<&str> = v.unwrap_or("").split(':').collect();
            let p = |s: &str| s.trim().parse::<f64>().ok().filter(|x| x.is_finite());
            match parts.as_slice() {
                [lo, hi] => match (p(lo), p(hi)) {
                    (Some(lo), Some(hi)) => Some((f32r(lo), f32r(hi))),
                    _ => {
                        return Err(Error::Usage(format!(
                            "run: -rhopout: expected -rhopout:<min>:<max>, found '{}'",
                            v.unwrap_or("")
                        )));
                    }
                },
                _ => {
                    return Err(Error::Usage(format!(
                        "run: -rhopout: expected -rhopout:<min>:<max>, found '{}'",
                        v.unwrap_or("")
                    )));
                }
            }
        }
    };
    let domain_fixed = match a.get("domain_fixed") {
        None => None,
        Some(v) => {
            let vals: Vec<Option<f64>> = v
                .unwrap_or("")
                .split(':')
                .map(|s| s.trim().parse::<f64>().ok().filter(|x| x.is_finite()))
                .collect();
            if vals.len() != 6 || vals.iter().any(|x| x.is_none()) {
                return Err(Error::Usage(format!(
                    "run: -domain_fixed: expected six numbers -domain_fixed:xmin:ymin:zmin:xmax:ymax:zmax, found '{}'",
                    v.unwrap_or("")
                )));
            }
            let x: Vec<f64> = vals.into_iter().map(|x| x.unwrap()).collect();
            let (lo, hi) = ([x[0], x[1], x[2]], [x[3], x[4], x[5]]);
            if (0..3).any(|k| lo[k] >= hi[k]) {
                return Err(Error::Usage(format!(
                    "run: -domain_fixed: every minimum must be below its maximum: ({}, {}, {}) - ({}, {}, {})",
                    lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]
                )));
            }
            Some((lo, hi))
        }
    };
    if let Some(t) = num(&a, "ftpause")? {
        if t < 0.0 {
            return Err(bad("ftpause", t, "must be >= 0"));
        }
        notes.push("-ftpause: accepted (the case has no floating bodies)".into());
    }
    let partbegin = match a.get("partbegin") {
        None => None,
        Some(v) => {
            let v = v.unwrap_or("");
            let nums: Vec<Option<u32>> = v.split(':').map(|s| s.trim().parse().ok()).collect();
            let (n, f) = match nums.as_slice() {
                [Some(n)] => (*n, *n),
                [Some(n), Some(f)] => (*n, *f),
                _ => {
                    return Err(Error::Usage(format!(
                        "run: -partbegin: expected -partbegin:<n>[:<first>] <dir> with non-negative integers, found '{v}'"
                    )));
                }
            };
            Some((n, f, pdir.clone().unwrap_or_default()))
        }
    };
    let nsteps = a
        .value::<u64>(TOOL, "nsteps", "a number of steps")?
        .filter(|&n| n > 0);
    // Paths.
    let name_opt = a.get("name").flatten().map(str::to_string);
    let dirout_opt = a.get("dirout").flatten().map(str::to_string);
    let mut pos = a.positional.iter();
    let casepath = match name_opt {
        Some(n) => n,
        None => match pos.next() {
            Some(p) => p.clone(),
            None => {
                return Err(Error::Usage(format!(
                    "run: missing <casepath> (dir/CaseName of a case generated by GenCase)\n{USAGE}"
                )));
            }
        },
    };
    let dirout = match dirout_opt {
        Some(d) => d,
        None => pos.next().cloned().unwrap_or_else(|| ".".into()),
    };
    let rest: Vec<&String> = pos.collect();
    if !rest.is_empty() {
        return Err(Error::Usage(format!(
            "run: unexpected argument(s) {rest:?}: expected <casepath> [<dirout>] [options]"
        )));
    }
    let casepath = PathBuf::from(casepath.strip_suffix(".xml").unwrap_or(&casepath));
    let dirdataout = PathBuf::from(a.get("dirdataout").flatten().unwrap_or("data"));
    let runname = a.get("runname").flatten().map(str::to_string);
    // Output.
    let sv = match a.get("sv") {
        None => SvFormats::default(),
        Some(None) => {
            return Err(Error::Usage(
                "run: -sv needs a list: -sv:<formats> (none, binx, info, csv, vtk)".into(),
            ));
        }
        Some(Some(v)) => SvFormats::parse(v)?,
    };
    let svres = flag01(&a, "svres", true)?;
    flag01(&a, "svtimers", true)?;
    let save_pos_double = match a.get("saveposdouble") {
        None => None,
        Some(_) => Some(flag01(&a, "saveposdouble", false)?),
    };
    let no_rtimes = flag01(&a, "nortimes", true)?;
    let csv_sep = if flag01(&a, "csvsep", false)? {
        ','
    } else {
        ';'
    };
    let createdirs = flag01(&a, "createdirs", true)?;
    let sv_extra_parts = match a.get("svextraparts") {
        None => None,
        Some(None) => {
            return Err(Error::Usage(
                "run: -svextraparts needs a value: -svextraparts:<n> or -svextraparts:<list>"
                    .into(),
            ));
        }
        Some(Some(v)) => Some(v.to_string()),
    };
    if let Some(v) = &sv_extra_parts {
        crate::io::part_extra::ExtraParts::parse(v, "run: -svextraparts")?;
    }
    Ok(Some(RunOptions {
        casepath,
        dirout: PathBuf::from(dirout),
        dirdataout,
        runname,
        partbegin,
        threads,
        half_cells,
        symplectic,
        verlet,
        kernel,
        visco,
        visco_bound_factor,
        ddt,
        ddt_value,
        shifting,
        kgc,
        kgc_walls,
        vr_relax,
        tmax: tmax.map(f32r),
        tout: tout.map(f32r),
        cfl: cfl.map(f32r),
        rhopout,
        domain_fixed,
        nsteps,
        sv,
        svres,
        save_pos_double,
        no_rtimes,
        csv_sep,
        createdirs,
        notes,
        vr,
        vres_flag,
        dbc: a.has("dbc"),
        mdbc: a.has("mdbc"),
        sv_extra_parts,
    }))
}

/// Applies the command-line overrides to the XML parameters (DualSPHysics: the command line
/// wins over `<execution><parameters>`).
pub fn apply_overrides(opts: &RunOptions, case: &mut LoadedCase) {
    let p = &mut case.parameters;
    if opts.dbc {
        p.boundary = 1;
    }
    if opts.mdbc {
        p.boundary = 2;
        p.slip_mode = 1;
    }
    if let Some(v) = &opts.sv_extra_parts {
        p.save_extra_parts = v.clone();
    }
    if let Some(v) = opts.vr {
        p.variable_resolution = v;
    }
    if let Some(t) = opts.vr_relax {
        p.vr_relax_time = t;
    }
    if opts.symplectic {
        p.step_algorithm = 2;
    }
    if let Some(v) = opts.verlet {
        p.step_algorithm = 1;
        if let Some(n) = v {
            p.verlet_steps = n as i32;
        }
    }
    if let Some(k) = opts.kernel {
        p.kernel = match k {
            KernelKind::Cubic => 1,
            KernelKind::Wendland => 2,
        };
    }
    if let Some((t, v)) = opts.visco {
        p.visco_treatment = t;
        p.visco = Some(v);
    }
    if let Some(v) = opts.visco_bound_factor {
        p.visco_bound_factor = f32r(v);
    }
    if let Some(v) = opts.ddt {
        p.density_dt = v;
    }
    if let Some(v) = opts.ddt_value {
        p.density_dt_value = f32r(v);
    }
    if let Some(v) = opts.shifting {
        p.shifting = v;
    }
    if let Some(v) = opts.kgc {
        p.kgc = v;
    }
    if let Some(v) = opts.kgc_walls {
        p.kgc_walls = v;
    }
    if let Some(t) = opts.tmax {
        p.time_max = Some(t);
    }
    if let Some(t) = opts.tout {
        p.time_out = Some(t);
    }
    if let Some((lo, hi)) = opts.rhopout {
        p.rhop_out_min = lo;
        p.rhop_out_max = hi;
    }
    if let Some((lo, hi)) = opts.domain_fixed {
        p.simulation_domain = SimulationDomain {
            posmin: lo.map(DomainLimit::Fixed),
            posmax: hi.map(DomainLimit::Fixed),
        };
    }
    if let Some(d) = opts.save_pos_double {
        p.save_pos_double = d as i32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(v: &[&str]) -> Vec<String> {
        v.iter().map(|x| x.to_string()).collect()
    }

    #[test]
    fn sv_lists() {
        let d = SvFormats::default();
        assert_eq!(
            SvFormats::parse("+csv,vtk").unwrap(),
            SvFormats {
                csv: true,
                vtk: true,
                ..d
            }
        );
        assert_eq!(
            SvFormats::parse("csv").unwrap(),
            SvFormats { csv: true, ..d }
        );
        assert_eq!(
            SvFormats::parse("none,vtk").unwrap(),
            SvFormats {
                binx: false,
                info: false,
                csv: false,
                vtk: true,
                hdf5: false
            }
        );
        assert_eq!(SvFormats::parse("-binx,bi4").unwrap(), d);
        assert!(SvFormats::parse("pdf").is_err());
    }

    #[test]
    fn dualsphysics_command_line() {
        let o = parse_args(&args(&[
            "case/Dam",
            "out",
            "-partbegin:3:0",
            "old/data",
            "-dirdataout",
            "bin",
            "-tmax:0.1",
            "-verlet:20",
            "-viscoart:0.05",
            "-ddt:none",
            "-shifting:nofixed",
            "-rhopout:800:1200",
            "-sv:+csv",
            "-nsteps:0",
            "-domain_fixed:0:0:0:1:1:1",
        ]))
        .unwrap()
        .unwrap();
        assert_eq!(o.casepath, PathBuf::from("case/Dam"));
        assert_eq!(o.dirout, PathBuf::from("out"));
        assert_eq!(o.dirdataout, PathBuf::from("bin"));
        assert_eq!(o.partbegin, Some((3, 0, PathBuf::from("old/data"))));
        assert_eq!(o.tmax, Some(0.1f32 as f64));
        assert_eq!(o.verlet, Some(Some(20)));
        assert_eq!(o.visco, Some((1, 0.05f32 as f64)));
        assert_eq!(o.ddt, Some(0));
        assert_eq!(o.shifting, Some(2));
        assert_eq!(o.kgc, None);
        let k = parse_args(&args(&["Dam", "-kgc:2"])).unwrap().unwrap();
        assert_eq!(k.kgc, Some(2));
        assert!(parse_args(&args(&["Dam", "-kgc:3"])).is_err());
        assert!(parse_args(&args(&["Dam", "-kgc"])).is_err());
        assert_eq!(o.rhopout, Some((800.0, 1200.0)));
        assert!(o.sv.csv && o.sv.binx && !o.sv.vtk);
        assert_eq!(o.nsteps, None);
        assert_eq!(o.domain_fixed, Some(([0.0; 3], [1.0; 3])));
        // Default output folder: the current directory; restart dir with N only.
        let o = parse_args(&args(&["Dam", "--partbegin", "2", "d"]))
            .unwrap()
            .unwrap();
        assert_eq!(o.dirout, PathBuf::from("."));
        assert_eq!(o.partbegin, Some((2, 2, PathBuf::from("d"))));
        assert!(parse_args(&args(&["Dam", "-partbegin:2"])).is_err());
        assert!(parse_args(&args(&["Dam", "-symplectic", "-verlet"])).is_err());
        assert!(parse_args(&args(&["Dam", "out", "extra"])).is_err());
        assert!(parse_args(&args(&["Dam", "-tout:0"])).is_err());
    }
}
