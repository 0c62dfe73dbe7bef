//! Plumbing shared by IsoSurface, BoundaryVTK, ComputeForces, FlowTool and TracerParts: the Part
//! files of an invocation (`-dirdata` / `-filedata`, `-first`, `-last`), output folders and
//! file names, and the per-particle mass and pressure of a snapshot (format spec §2.5, §5.5).
use super::caseinfo::{CaseInfo, type_code};
use super::interp::PointKernel;
use super::part::Snapshot;
use super::partvtk::{Input, case_info, select_parts};
use super::vars::{per_particle, press_of};
use crate::error::{Error, Result};
use crate::sph::kernel::Wendland;
use std::path::{Path, PathBuf};

/// The case information and the Part files to process, in PART order.
pub fn part_files(
    input: &Input,
    first: Option<u32>,
    last: Option<u32>,
    filexml: Option<&Path>,
    warnings: &mut Vec<String>,
) -> Result<(Option<CaseInfo>, Vec<PathBuf>)> {
    let info = case_info(input, filexml, warnings)?;
    let files = match input {
        Input::File(f) => {
            if !f.is_file() {
                return Err(Error::format(f, "Part file not found (-filedata)"));
            }
            vec![f.clone()]
        }
        Input::Dir(d) => select_parts(d, first, last, info.as_ref())?
            .into_iter()
            .map(|n| d.join(crate::io::part_output::part_file_name(n)))
            .collect(),
    };
    Ok((info, files))
}

/// Creates the folder of an output file.
pub fn ensure_parent(p: &Path) -> Result<()> {
    if let Some(d) = p.parent()
        && !d.as_os_str().is_empty()
    {
        std::fs::create_dir_all(d).map_err(|e| Error::io(d, e))?;
    }
    Ok(())
}

/// `<base>.<ext>` unless the base already ends with `.<ext>` (the official scripts pass both
/// `-savecsv dir/_ResultFlow.csv` and `-savecsv dir/_ForceBuilding`).
pub fn with_ext(base: &Path, ext: &str) -> PathBuf {
    match base.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case(ext) => base.to_path_buf(),
        _ => {
            let mut s = base.as_os_str().to_os_string();
            s.push(".");
            s.push(ext);
            PathBuf::from(s)
        }
    }
}

/// Particle mass by type: MassFluid for fluid, MassBound otherwise (§2.2).
#[inline]
pub fn mass_of(s: &Snapshot, idp: u32) -> f64 {
    if type_code(idp, s.consts.counts) == 3 {
        s.consts.mass_fluid
    } else {
        s.consts.mass_bound
    }
}

/// Whether the snapshot carries per-particle masses or smoothing lengths (`Mass`, `Hvar`: a
/// variable-resolution run, docs/vr.md §5).
pub fn variable_resolution(s: &Snapshot) -> bool {
    s.extra("Mass").is_some() || s.extra("Hvar").is_some()
}

/// The volumes `V_j = m_j/ρ_j` and the kernels of the particles `sel` (indices into the
/// snapshot), for kernel sums at points: each particle's `Mass` and `Hvar` where the file
/// carries them (variable resolution, docs/vr.md §5), else the mass of its type and the file's
/// `H`.
pub fn volumes_and_kernel(s: &Snapshot, sel: &[u32]) -> Result<(Vec<f32>, PointKernel)> {
    let a = &s.arrays;
    let mass = per_particle(s, "Mass")?;
    let vol = sel
        .iter()
        .map(|&i| {
            let i = i as usize;
            let m = mass.map_or_else(|| mass_of(s, a.idp[i]), |m| m[i] as f64);
            (m / a.rhop[i] as f64) as f32
        })
        .collect();
    let two_d = s.consts.data2d;
    let k = match per_particle(s, "Hvar")? {
        Some(h) => {
            let hs: Vec<f32> = sel.iter().map(|&i| h[i as usize]).collect();
            if let Some(bad) = hs.iter().find(|h| !(**h > 0.0 && h.is_finite())) {
                return Err(Error::format(
                    &s.path,
                    format!("array Hvar holds {bad}: smoothing lengths must be positive"),
                ));
            }
            PointKernel::each(&hs, two_d)
        }
        None => {
            need_positive(s, "H", s.consts.h)?;
            PointKernel::One(Wendland::new(s.consts.h as f32, two_d))
        }
    };
    Ok((vol, k))
}

/// Tait pressure of every particle with the f32 constants of the file (§5.5).
pub fn pressures(s: &Snapshot) -> Vec<f32> {
    let c = &s.consts;
    s.arrays
        .rhop
        .iter()
        .map(|&r| press_of(r, c.b as f32, c.rhop0 as f32, c.gamma as f32))
        .collect()
}

/// Fails when a Part file lacks a constant the tool needs (a `Case.bi4` of GenCase has them all).
pub fn need_positive(s: &Snapshot, name: &str, v: f64) -> Result<()> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(Error::format(
            &s.path,
            format!("{name} is {v} in the Part file; a value > 0 is needed"),
        ))
    }
}
