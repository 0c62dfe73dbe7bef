//! `surge gencase <config_in> <config_out> [-dp:<v>] [-save:<list>] [-threads:<n>]
//! [-createdirs:<0/1>]` — GenCase's command line. `<config_in>` names `<config_in>.xml` (the
//! extension may be given); `<config_out>` names `<config_out>.xml` and `<config_out>.bi4`.
use super::args::DsphArgs;
use crate::case::{CaseDef, LoadOptions};
use crate::error::{Error, Result};
use crate::generator::{BlockKind, generate, output};
use crate::io::gencase_save::{self, SaveOptions};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

pub const USAGE: &str = "\
Usage: surge gencase <config_in> <config_out> [options]   (also: GenCase <in> <out> ...)

  <config_in>       case definition, e.g. CaseDambreak_Def (.xml may be given)
  <config_out>      output stem: writes <config_out>.xml, <config_out>.bi4 and <config_out>.out
  -dp:<float>       particle spacing (overrides <definition dp>)
  -save:<values>    outputs, as a +/- list of: all, bi, vtkcells, vtkfreept, vtkall, vtkbound,
                    vtkfluid (default bi,vtkcells,vtkfreept)
  -threads:<n>      number of threads (0 = all cores)
  -createdirs:<0/1> create the output folder if missing (default 1)
  Options may also be written --dp 0.01, --save=all, ...";

fn input_path(arg: &str) -> PathBuf {
    let p = PathBuf::from(arg);
    if arg.to_ascii_lowercase().ends_with(".xml") {
        p
    } else {
        PathBuf::from(format!("{arg}.xml"))
    }
}

fn output_stem(arg: &str) -> PathBuf {
    let s = arg.strip_suffix(".xml").unwrap_or(arg);
    PathBuf::from(s)
}

pub fn run(argv: &[String]) -> Result<()> {
    let a = DsphArgs::parse(argv, &["dp", "save", "threads", "createdirs"]);
    if a.has("h") || a.has("help") || a.positional.is_empty() {
        println!("{USAGE}");
        return if a.positional.is_empty() && !(a.has("h") || a.has("help")) {
            Err(Error::Usage(
                "gencase: missing <config_in> and <config_out>".into(),
            ))
        } else {
            Ok(())
        };
    }
    a.check_known(
        "gencase",
        &["dp", "save", "threads", "createdirs", "h", "help"],
    )?;
    if a.positional.len() != 2 {
        return Err(Error::Usage(format!(
            "gencase: expected <config_in> <config_out>, found {} argument(s): {:?}\n{USAGE}",
            a.positional.len(),
            a.positional
        )));
    }
    let dp = a.value::<f64>("gencase", "dp", "a number")?;
    if let Some(d) = dp.filter(|d| !(*d > 0.0) || !d.is_finite()) {
        return Err(Error::Usage(format!("gencase: -dp must be > 0, found {d}")));
    }
    let save = match a.get("save") {
        None => SaveOptions::default(),
        Some(None) => {
            return Err(Error::Usage(
                "gencase: -save needs a list: -save:<values>".into(),
            ));
        }
        Some(Some(v)) => gencase_save::parse(v)?,
    };
    let threads = a
        .value::<usize>("gencase", "threads", "a thread count")?
        .unwrap_or(0);
    let createdirs = match a.value::<u8>("gencase", "createdirs", "0 or 1")? {
        None | Some(1) => true,
        Some(0) => false,
        Some(v) => {
            return Err(Error::Usage(format!(
                "gencase: -createdirs must be 0 or 1, found {v}"
            )));
        }
    };
    if threads > 0 {
        // Ignore the error if a pool already exists (only possible when called twice in-process).
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build_global();
    }
    let input = input_path(&a.positional[0]);
    let out = output_stem(&a.positional[1]);
    gencase(&input, &out, dp, &save, createdirs).map(|_| ())
}

/// Runs the whole GenCase job; returns the log text.
pub fn gencase(
    input: &Path,
    out: &Path,
    dp: Option<f64>,
    save: &SaveOptions,
    createdirs: bool,
) -> Result<String> {
    let t0 = Instant::now();
    let mut case = CaseDef::load(input, &LoadOptions { dp })?;
    if let Some(n) = out.file_name() {
        case.name = n.to_string_lossy().into_owned();
    }
    if let Some(dir) = out
        .parent()
        .filter(|d| !d.as_os_str().is_empty() && !d.is_dir())
    {
        if createdirs {
            std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        } else {
            return Err(Error::Usage(format!(
                "gencase: output folder {} does not exist (use -createdirs:1)",
                dir.display()
            )));
        }
    }
    let date = crate::io::run_logs::date_now();
    if case.vres.is_some() {
        return gencase_vres(&case, out, save, &date, t0);
    }
    let g = generate(&case)?;
    let t_gen = t0.elapsed();
    let files = output::write_outputs(&case, &g, out, save, &date)?;
    let log = log_text(
        &case,
        &g,
        &files,
        t_gen.as_secs_f64(),
        t0.elapsed().as_secs_f64(),
    );
    print!("{log}");
    let logp = gencase_save::with_suffix(out, ".out");
    crate::io::atomic::write_atomic(&logp, log.as_bytes())?;
    Ok(log)
}

/// A case with `<vres>`: GenCase's zones (`<out>_vresNN.*`, spec §14.1), or with
/// `<parameter key="VariableResolution" value="1">` surge's single Eulerian case
/// (`<out>.xml/.bi4` with per-particle `Mass` and `Hvar`, docs/vr.md).
fn gencase_vres(
    case: &CaseDef,
    out: &Path,
    save: &SaveOptions,
    date: &str,
    t0: Instant,
) -> Result<String> {
    let mut log = String::new();
    if case.parameters.variable_resolution != 0 {
        let v = crate::vr::generate::generate_eulerian(case)?;
        let files = v.write(case, out, date)?;
        let _ = writeln!(
            log,
            "Variable resolution ({}, surge, docs/vr.md): one case, dp {} .. {}, h {} .. {}",
            v.scheme.name(),
            v.map.h_min() / v.map.h_over_dp,
            v.map.dp0,
            v.map.h_min(),
            v.map.h_max()
        );
        let r = v.relaxed;
        let _ = writeln!(
            log,
            "Transition band relaxed (docs/vr.md §4.1): {} particles moved, h|Σ V ∇W| at most {:.4} -> {:.4}, largest shift {:.3} dp",
            r.moved, r.before, r.after, r.max_shift_dp
        );
        log += &log_text(
            case,
            &v.generated,
            &files,
            t0.elapsed().as_secs_f64(),
            t0.elapsed().as_secs_f64(),
        );
    } else {
        let v = crate::generator::vres::generate_zones(case)?;
        let t_gen = t0.elapsed().as_secs_f64();
        for z in &v.zones {
            let stem = gencase_save::with_suffix(out, &format!("_vres{:02}", z.id));
            let mut files = Vec::new();
            files.extend(super::super::generator::shapes_out::write_files(
                &stem,
                &z.generated.shapes,
            )?);
            if save.bi {
                let p = gencase_save::with_suffix(&stem, ".bi4");
                let name = stem
                    .file_name()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default();
                z.generated
                    .to_case_bi4(&name, &output::app_name())
                    .write(&p)?;
                files.push(p);
            }
            let p = gencase_save::with_suffix(&stem, ".xml");
            crate::io::atomic::write_atomic(
                &p,
                v.case_xml(z.id, &output::app_name(), date).as_bytes(),
            )?;
            files.push(p);
            let _ = writeln!(
                log,
                "VResolution zone {} (dp {}):",
                z.id, z.generated.constants.dp
            );
            log += &log_text(
                &z.case,
                &z.generated,
                &files,
                t_gen,
                t0.elapsed().as_secs_f64(),
            );
            log.push('\n');
        }
    }
    print!("{log}");
    let logp = gencase_save::with_suffix(out, ".out");
    crate::io::atomic::write_atomic(&logp, log.as_bytes())?;
    Ok(log)
}

fn log_text(
    case: &CaseDef,
    g: &crate::generator::Generated,
    files: &[PathBuf],
    tgen: f64,
    ttot: f64,
) -> String {
    let mut s = String::new();
    let c = &g.constants;
    let l = &g.lattice;
    let _ = writeln!(s, "{} (GenCase-compatible)", output::app_name());
    let _ = writeln!(s, "Case: {}  ({})", case.name, case.path.display());
    let _ = writeln!(s, "Distance between points (Dp): {}", c.dp);
    let _ = writeln!(
        s,
        "Domain points: {} x {} x {} = {}",
        l.n[0],
        l.n[1],
        l.n[2],
        l.len()
    );
    let _ = writeln!(s, "\nList of Points:");
    for (i, b) in g.blocks.iter().enumerate() {
        let _ = writeln!(
            s,
            "  block[{i:3}] {:8} (mk: {:3}): {:8}",
            b.kind.xml_name(),
            b.mk,
            b.count
        );
    }
    let _ = writeln!(s, "\nParticle summary:");
    for k in [
        BlockKind::Fixed,
        BlockKind::Moving,
        BlockKind::Floating,
        BlockKind::Fluid,
    ] {
        let _ = writeln!(s, "  {:9}: {}", k.xml_name(), g.count(k));
    }
    let _ = writeln!(s, "Total particles: {}", g.np());
    let auto = |a: bool| if a { "automatic" } else { "fixed" };
    let _ = writeln!(s, "\nMaximum depth: {} ({})", c.hswl, auto(c.hswl_auto));
    let _ = writeln!(
        s,
        "Speed of system: {} ({})",
        c.speedsystem,
        auto(c.speedsystem_auto)
    );
    let _ = writeln!(s, "Speed of sound: {} ({})", c.cs0, auto(c.cs0_auto));
    let _ = writeln!(s, "Coefh:{:.6} (hdp:{:.6})", c.coefh, c.hdp);
    let _ = writeln!(
        s,
        "h={}  b={}  massbound={}  massfluid={}",
        c.h, c.b, c.massbound, c.massfluid
    );
    let _ = writeln!(
        s,
        "Particle limits: ({}, {}, {}) - ({}, {}, {})",
        g.pos_min[0], g.pos_min[1], g.pos_min[2], g.pos_max[0], g.pos_max[1], g.pos_max[2]
    );
    let _ = writeln!(s, "\nFiles:");
    for f in files {
        let _ = writeln!(s, "  {}", f.display());
    }
    let _ = writeln!(s, "\nGeneration time: {tgen:.3} s, total: {ttot:.3} s");
    if !g.warnings.is_empty() {
        let _ = writeln!(s, "\n[WARNINGS]");
        for (i, w) in g.warnings.iter().enumerate() {
            let _ = writeln!(s, "{}. {w}", i + 1);
        }
    }
    s
}
