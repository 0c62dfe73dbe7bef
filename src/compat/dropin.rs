//! Drop-in workflows: the official run scripts (`../shared/dsph_cases/<folder>/x*_linux64_CPU.sh`)
//! run unmodified against `surge shims`. Each example folder is copied into a temporary copy of
//! the official package layout (`examples/main/<folder>` next to `bin/linux`, where the scripts'
//! own `dirbin=../../../bin/linux` finds the shims); only the copy of the case XML is edited
//! (dp coarsened, TimeMax shortened) so that a run stays small. The script is fed a newline on
//! standard input for its final "Press any key".
//!
//! Outcomes: "passed" (exit 0 and "All done"), "not available" (it stopped at a tool surge does
//! not provide yet: its shim printed the not-provided message), or "failed".

use super::runner::Outcome;
use super::xmledit::{set_attr, set_parameter};
use super::{Env, Status, Tier};
use crate::cli::shims::{NOT_PROVIDED_MARK, TOOL_NAMES, write_shims};
use crate::error::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

/// One official run script and how its case is shrunk.
#[derive(Clone, Copy, Debug)]
pub struct Script {
    pub folder: &'static str,
    pub script: &'static str,
    pub def: &'static str,
    pub dp: f64,
    pub tmax: f64,
    pub quick: bool,
}

pub fn scripts() -> Vec<Script> {
    let s = |folder, script, def, dp, tmax, quick| Script {
        folder,
        script,
        def,
        dp,
        tmax,
        quick,
    };
    vec![
        s(
            "01_DamBreak",
            "xCaseDambreakVal2D_linux64_CPU.sh",
            "CaseDambreakVal2D_Def.xml",
            0.04,
            0.05,
            true,
        ),
        s(
            "01_DamBreak",
            "xCaseDambreak_linux64_CPU.sh",
            "CaseDambreak_Def.xml",
            0.03,
            0.05,
            true,
        ),
        s(
            "02_Periodicity",
            "xCasePeriodicity_linux64_CPU.sh",
            "CasePeriodicity_Def.xml",
            0.01,
            0.05,
            true,
        ),
        s(
            "03_MovingSquare",
            "xCaseMovingSquare_linux64_CPU.sh",
            "CaseMovingSquare_Def.xml",
            0.05,
            0.1,
            false,
        ),
        s(
            "06_Wavemaker",
            "xCaseWavemaker_linux64_CPU.sh",
            "CaseWavemaker_Def.xml",
            0.1,
            0.1,
            true,
        ),
        s(
            "07_WavemakerFile",
            "xCaseWavemaker2D_linux64_CPU.sh",
            "CaseWavemaker2D_Def.xml",
            0.02,
            0.2,
            false,
        ),
        s(
            "09_WavesPiston",
            "xCasePistonBeach_REG_linux64_CPU.sh",
            "CasePistonBeach_REG_Def.xml",
            0.06,
            0.2,
            true,
        ),
        s(
            "15_Poiseuille",
            "xCasePoiseuille_linux64_CPU.sh",
            "CasePoiseuille_Def.xml",
            1e-4,
            0.01,
            true,
        ),
        s(
            "vresolution/01_DamBreak2D",
            "xCaseDambreak2DVRes_linux64_CPU.sh",
            "CaseDambreak2DVRes_Def.xml",
            0.04,
            0.05,
            false,
        ),
    ]
}

/// The result of one script.
#[derive(Clone, Debug)]
pub struct DropinRow {
    pub script: String,
    pub tools: Vec<String>,
    pub missing: Vec<String>,
    pub wall_s: f64,
    pub changes: String,
    pub status: Status,
}

/// Tool binaries a script calls: `export var="${dirbin}/Name"` lines mapped to `${var}` commands.
pub fn tools_called(script_text: &str) -> Vec<String> {
    let mut vars: Vec<(String, String)> = Vec::new();
    for l in script_text.lines() {
        let l = l.trim();
        if let Some(rest) = l.strip_prefix("export ")
            && let Some((var, val)) = rest.split_once('=')
            && let Some(name) = val.trim_matches('"').strip_prefix("${dirbin}/")
        {
            vars.push((var.to_string(), name.to_string()));
        }
    }
    let mut out: Vec<String> = Vec::new();
    for l in script_text.lines() {
        let l = l.trim_start();
        for (var, name) in &vars {
            if l.starts_with(&format!("${{{var}}}")) && !out.contains(name) {
                out.push(name.clone());
            }
        }
    }
    out
}

/// Options of the post-processing tools whose value is an output (a file or a base name).
const OUTPUT_OPTIONS: &[&str] = &[
    "-savevtk",
    "-savevtu",
    "-savecsv",
    "-saveascii",
    "-saveiso",
    "-saveslice",
    "-savevtkdata",
    "-saveresume",
];

/// Expands `${var}` / `$var` with the values known so far.
fn expand(s: &str, vars: &[(String, String)]) -> String {
    let mut out = s.to_string();
    // Longest names first so that `$dirout2` is not read as `$dirout` + "2".
    let mut v: Vec<&(String, String)> = vars.iter().collect();
    v.sort_by_key(|(n, _)| std::cmp::Reverse(n.len()));
    for (n, val) in v {
        out = out.replace(&format!("${{{n}}}"), val);
        out = out.replace(&format!("${n}"), val);
    }
    out
}

/// The outputs a run script names, in order: the value of every output option
/// ([`OUTPUT_OPTIONS`]) of a tool command, and `<out>.xml` of GenCase, with the script's
/// variables (`export a=b`, reassigned as the script goes) expanded. Paths are relative to the
/// script's folder. PartVTKOut's `-savevtk`/`-savecsv` are left out: it writes a file only
/// for PARTs with excluded particles, which a short run may not have (its `-SaveResume` is
/// always written and stays in).
pub fn named_outputs(script_text: &str) -> Vec<String> {
    let mut vars: Vec<(String, String)> = Vec::new();
    let mut tools: Vec<String> = Vec::new();
    let mut out = Vec::new();
    for l in script_text.lines() {
        let l = l.trim();
        if let Some(rest) = l.strip_prefix("export ")
            && let Some((var, val)) = rest.split_once('=')
        {
            let val = expand(val.trim_matches('"'), &vars);
            if val.contains("/GenCase")
                || val.contains("/DualSPHysics")
                || val.contains("/PartVTK")
                || val.contains("/MeasureTool")
                || val.contains("/IsoSurface")
                || val.contains("/BoundaryVTK")
                || val.contains("/ComputeForces")
                || val.contains("/FlowTool")
                || val.contains("/TracerParts")
                || val.contains("/FloatingInfo")
                || val.contains("/MeasureBoxes")
            {
                tools.push(var.to_string());
            }
            vars.retain(|(n, _)| n != var);
            vars.push((var.to_string(), val));
            continue;
        }
        let Some(tool) = tools.iter().find(|t| l.starts_with(&format!("${{{t}}}"))) else {
            continue;
        };
        let words: Vec<String> = expand(l, &vars)
            .split_whitespace()
            .map(str::to_string)
            .collect();
        let out_only = vars
            .iter()
            .any(|(n, v)| n == tool && v.contains("/PartVTKOut"));
        if tool == "gencase" {
            if let Some(o) = words.get(2) {
                out.push(format!("{o}.xml"));
            }
            continue;
        }
        for (i, w) in words.iter().enumerate() {
            if OUTPUT_OPTIONS.iter().any(|o| o.eq_ignore_ascii_case(w))
                && !(out_only
                    && ["-savevtk", "-savecsv"].contains(&w.to_ascii_lowercase().as_str()))
                && let Some(v) = words.get(i + 1)
            {
                out.push(v.clone());
            }
        }
    }
    out
}

/// Whether an output named by a script was written: the file itself, or a file of its folder
/// whose name starts with the base name (extension `.vtk`/`.csv`/… removed) followed by `_` or
/// `.` (the tools number per PART, `Base_0000.vtk`, or add a suffix, `_Base_Vel.csv`).
pub fn output_written(dir: &Path, named: &str) -> bool {
    let p = dir.join(named);
    if p.is_file() {
        return true;
    }
    let Some(parent) = p.parent() else {
        return false;
    };
    let Some(name) = p.file_name().map(|n| n.to_string_lossy().into_owned()) else {
        return false;
    };
    let base = match name.rsplit_once('.') {
        Some((b, e))
            if ["vtk", "vtu", "csv", "txt", "out"].contains(&e.to_ascii_lowercase().as_str()) =>
        {
            b.to_string()
        }
        _ => name,
    };
    let Ok(rd) = std::fs::read_dir(parent) else {
        return false;
    };
    rd.filter_map(|e| e.ok())
        .filter(|e| e.path().is_file())
        .any(|e| {
            let n = e.file_name().to_string_lossy().into_owned();
            n.strip_prefix(&base)
                .is_some_and(|r| r.starts_with('_') || r.starts_with('.'))
        })
}

/// Whether the shim `bin/name` is a real tool (its `-h` does not answer "not provided").
pub fn is_real(bin: &Path, name: &str) -> bool {
    let Ok(o) = Command::new(bin.join(name))
        .arg("-h")
        .stdin(Stdio::null())
        .output()
    else {
        return false;
    };
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    !text.contains(NOT_PROVIDED_MARK)
}

fn copy_dir(from: &Path, to: &Path) -> Result<()> {
    std::fs::create_dir_all(to).map_err(|e| Error::io(to, e))?;
    for e in std::fs::read_dir(from).map_err(|e| Error::io(from, e))? {
        let e = e.map_err(|e| Error::io(from, e))?;
        let p = e.path();
        if p.is_file() {
            std::fs::copy(&p, to.join(e.file_name())).map_err(|er| Error::io(&p, er))?;
        }
    }
    Ok(())
}

/// Whether a `Run.out` in an output folder of `dir` says the solver finished.
fn solver_finished(dir: &Path) -> bool {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return false;
    };
    rd.filter_map(|e| e.ok())
        .filter(|e| e.path().is_dir())
        .any(|e| {
            std::fs::read_to_string(e.path().join("Run.out"))
                .map(|t| t.contains("[Simulation finished"))
                .unwrap_or(false)
        })
}

/// Runs `bash script` in `cwd` with "\n\n" on standard input.
fn run_script(script: &str, cwd: &Path) -> Result<Outcome> {
    let t0 = Instant::now();
    let mut child = Command::new("bash")
        .arg(script)
        .current_dir(cwd)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| Error::io("bash", e))?;
    if let Some(mut i) = child.stdin.take() {
        let _ = i.write_all(b"\n\n");
    }
    let out = child.wait_with_output().map_err(|e| Error::io("bash", e))?;
    Ok(Outcome {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        wall_s: t0.elapsed().as_secs_f64(),
    })
}

/// Writes the shims into `<work>/dropin/bin/linux`; returns that folder and the real tools.
pub fn prepare_bin(env: &Env) -> Result<(PathBuf, Vec<String>)> {
    let bin = env.work.join("dropin").join("bin").join("linux");
    write_shims(&bin, &env.surge, true)?;
    let real = TOOL_NAMES
        .iter()
        .filter(|n| is_real(&bin, n))
        .map(|s| s.to_string())
        .collect();
    Ok((bin, real))
}

/// Runs the scripts of the tier.
pub fn run_scripts(env: &Env) -> Result<Vec<DropinRow>> {
    let (_bin, real) = prepare_bin(env)?;
    (env.log)(&format!(
        "  real tools behind the shims: {}",
        real.join(", ")
    ));
    let mut rows = Vec::new();
    for s in scripts() {
        if env.tier == Tier::Quick && !s.quick {
            continue;
        }
        rows.push(run_one(env, &s, &real)?);
    }
    Ok(rows)
}

fn run_one(env: &Env, s: &Script, real: &[String]) -> Result<DropinRow> {
    let src = env.shared.join("dsph_cases").join(s.folder);
    let dst = env
        .work
        .join("dropin")
        .join("examples")
        .join("main")
        .join(s.folder.replace('/', "_"));
    let _ = std::fs::remove_dir_all(&dst);
    let mut row = DropinRow {
        script: format!("{}/{}", s.folder, s.script),
        tools: Vec::new(),
        missing: Vec::new(),
        wall_s: f64::NAN,
        changes: format!(
            "dp {} and TimeMax {} s in the copy of {}",
            s.dp, s.tmax, s.def
        ),
        status: Status::Ok,
    };
    let text = match std::fs::read_to_string(src.join(s.script)) {
        Ok(t) => t,
        Err(e) => {
            row.status = Status::Failed(format!("{}: {e}", src.join(s.script).display()));
            return Ok(row);
        }
    };
    copy_dir(&src, &dst)?;
    // The official layout: examples/main/<folder> is three levels below the package root.
    let bin_rel = dst.join("../../../bin/linux");
    if !bin_rel.join("GenCase_linux64").exists() {
        return Err(Error::Generation(format!(
            "compat: the scripts' dirbin {} does not reach the shims",
            bin_rel.display()
        )));
    }
    let def = dst.join(s.def);
    let xml = std::fs::read_to_string(&def).map_err(|e| Error::io(&def, e))?;
    let xml = set_attr(&xml, "definition", "dp", &s.dp.to_string())?;
    let xml = set_parameter(&xml, "TimeMax", &s.tmax.to_string())?;
    crate::io::atomic::write_atomic(&def, xml.as_bytes())?;
    row.tools = tools_called(&text);
    row.missing = row
        .tools
        .iter()
        .filter(|t| !real.contains(t))
        .cloned()
        .collect();
    let o = run_script(s.script, &dst)?;
    row.wall_s = o.wall_s;
    let all = format!("{}\n{}", o.stdout, o.stderr);
    let done = o.code == Some(0) && all.contains("All done") && !all.contains("Execution aborted");
    row.status = if done {
        Status::Ok
    } else if let Some(l) = all.lines().find(|l| l.contains(NOT_PROVIDED_MARK)) {
        let tool = l.split(": ").nth(1).unwrap_or("").trim().to_string();
        Status::NotAvailable(format!("stopped at {tool}, not provided by surge yet"))
    } else if all.contains("not supported") {
        let l = all
            .lines()
            .find(|l| l.contains("not supported"))
            .unwrap_or("")
            .trim()
            .to_string();
        Status::NotAvailable(l)
    } else {
        let l = all
            .lines()
            .rev()
            .find(|l| l.contains("*** Error") || l.contains("*** Exception"))
            .unwrap_or("script did not print All done")
            .trim()
            .to_string();
        Status::Failed(l)
    };
    if row.status == Status::Ok {
        let missing: Vec<String> = named_outputs(&text)
            .into_iter()
            .filter(|f| !output_written(&dst, f))
            .collect();
        if !missing.is_empty() {
            row.status = Status::Failed(format!(
                "All done, but no file was written for: {}",
                missing.join(", ")
            ));
        }
    }
    if let Status::NotAvailable(m) = &row.status
        && solver_finished(&dst)
    {
        row.status = Status::NotAvailable(format!("GenCase and the solver ran to the end; {m}"));
    }
    (env.log)(&format!("  {:<55} {}", row.script, row.status.word()));
    if !env.keep {
        let _ = std::fs::remove_dir_all(&dst);
    }
    Ok(row)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_tools_a_script_calls() {
        let t = "export dirbin=../../../bin/linux\nexport gencase=\"${dirbin}/GenCase_linux64\"\nexport partvtk=\"${dirbin}/PartVTK_linux64\"\nexport isosurface=\"${dirbin}/IsoSurface_linux64\"\n${gencase} a b\nif x; then fail; fi\n${partvtk} -dirdata d\n";
        assert_eq!(tools_called(t), vec!["GenCase_linux64", "PartVTK_linux64"]);
    }
}
