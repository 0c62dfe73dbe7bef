//! What `surge run` needs, beyond the uniform loader, to run a `VariableResolution=1` case
//! (docs/vr.md §5-6): the resolution map, rebuilt from the `<vres>` of the `<casedef>` that
//! Case.xml keeps, and the per-particle `Mass` of the loaded particle file (Case.bi4, or the
//! restart Part file of `-partbegin`), aligned with the loaded particles by Idp. The `Hvar`
//! array of the file is checked against the map, so a case generated with another `<vres>`
//! (or at another dp) is an error rather than a silently different run.
use super::map::ResolutionMap;
use super::scheme::VrScheme;
use crate::case::{CaseDef, LoadOptions};
use crate::error::{Error, Result};
use crate::io::bi4::{self, ArrayData, Item};
use crate::io::solver_case::LoadedCase;
use std::path::Path;

/// The Part-file array of the c_i (`m_i = c_i m(x_i)` at rest on the map) that runs with
/// `VrRelaxTime` > 0 write, for their restarts (docs/vr.md §5, §10).
pub const COEF_ARRAY: &str = "VrCoef";
/// The first stages of the relaxation's mass and h (docs/vr.md §10), written with `VrCoef`.
pub const STAGE_MASS_ARRAY: &str = "VrStageMass";
pub const STAGE_H_ARRAY: &str = "VrStageH";

/// The VR data of a loaded case.
#[derive(Debug, Clone)]
pub struct VrData {
    pub map: ResolutionMap,
    /// Mass of every loaded particle, in the order of `LoadedCase::idp`.
    pub mass: Vec<f32>,
    /// h of the moving boundary particles from the file's `Hvar` (same order; other
    /// particles: the map's h at their position): a moving body keeps the h it was
    /// generated with wherever it moves (docs/vr.md §3.6); under the Lagrangian scheme every
    /// particle keeps its own (§9). None when the file has no Hvar.
    pub hvar: Option<Vec<f32>>,
    /// On the restart of a run whose mass and h relax to the map (`VrRelaxTime`, docs/vr.md
    /// §10), every particle's c_i from the file's `VrCoef` array (same order); else None.
    pub coef: Option<Vec<f32>>,
    /// With `coef`, the first stages of every particle's mass and h (`VrStageMass`,
    /// `VrStageH`).
    pub stage: Option<(Vec<f32>, Vec<f32>)>,
    /// Run.out description of the map.
    pub text: String,
}

/// The resolution map of a loaded case: `<casedef><vres>` of its Case.xml evaluated at the
/// case's dp, with the h, ρ0 and dimension of `<execution><constants>`.
pub fn resolution_map(case: &LoadedCase, xml_path: &Path) -> Result<ResolutionMap> {
    let c = &case.constants;
    let def = CaseDef::from_document(
        case.xml.clone(),
        xml_path.to_path_buf(),
        case.case_name.clone(),
        &LoadOptions { dp: Some(c.dp) },
    )
    .map_err(|e| {
        Error::Usage(format!(
            "VariableResolution=1|2: the <casedef> kept in {} cannot be read to rebuild the resolution map: {e}",
            xml_path.display()
        ))
    })?;
    let v = def.vres.as_ref().ok_or_else(|| {
        Error::Usage(format!(
            "VariableResolution=1|2: {} has no active <casedef><vres> (the resolution map of the variable-resolution schemes)",
            xml_path.display()
        ))
    })?;
    Ok(ResolutionMap::from_vres(
        v, c.dp, c.h64, c.rhop064, c.data2d,
    ))
}

/// The first `PART_` item of a particle file (Case.bi4: `PART_0000`; a Part file: its PART).
fn part_item<'a>(root: &'a Item, path: &Path) -> Result<&'a Item> {
    root.items
        .iter()
        .find(|i| i.name.starts_with("PART_"))
        .ok_or_else(|| Error::format(path, "no PART_ item"))
}

fn float_array<'a>(it: &'a Item, name: &str, path: &Path) -> Result<Option<&'a [f32]>> {
    match it.array(name).map(|a| &a.data) {
        None => Ok(None),
        Some(ArrayData::Float(v)) => Ok(Some(v)),
        Some(d) => Err(Error::format(
            path,
            format!(
                "array {name} must be float (variable resolution), found {}",
                d.type_name()
            ),
        )),
    }
}

/// Reads the map and the masses for `case`, loaded from `particle_file` (Case.bi4 or the
/// restart PART) with XML `xml_path`, for a run of `scheme`; `restart`: the file is a Part
/// file of an earlier run, whose particles have moved; `relax_time`: the Eulerian scheme's
/// `VrRelaxTime` (> 0: every particle's mass and h are its own, relaxing to the map).
pub fn load(
    case: &LoadedCase,
    xml_path: &Path,
    particle_file: &Path,
    scheme: VrScheme,
    restart: bool,
    relax_time: f64,
) -> Result<VrData> {
    let relaxed = relax_time > 0.0 && scheme.follows_map();
    let map = resolution_map(case, xml_path)?;
    let root = bi4::read_file(particle_file, None)?;
    let it = part_item(&root, particle_file)?;
    let idp = match it.array("Idp").map(|a| &a.data) {
        Some(ArrayData::UInt(v)) => v,
        _ => return Err(Error::format(particle_file, "array Idp (uint) not found")),
    };
    let mass = float_array(it, super::generate::MASS_ARRAY, particle_file)?.ok_or_else(|| {
        Error::format(
            particle_file,
            "VariableResolution=1|2 needs the per-particle Mass array (docs/vr.md §5): generate the case with `surge gencase` and <parameter key=\"VariableResolution\" value=\"1\">",
        )
    })?;
    let hvar = float_array(it, super::generate::H_ARRAY, particle_file)?;
    if mass.len() != idp.len() || hvar.is_some_and(|h| h.len() != idp.len()) {
        return Err(Error::format(
            particle_file,
            format!(
                "arrays Mass ({}) / Hvar ({}) do not have one element per particle (Idp: {})",
                mass.len(),
                hvar.map(|h| h.len()).unwrap_or(0),
                idp.len()
            ),
        ));
    }
    if restart && scheme.follows_map() && !relaxed && it.array(COEF_ARRAY).is_some() {
        return Err(Error::format(
            particle_file,
            format!(
                "this PART comes from a run with VrRelaxTime > 0 (it has the {COEF_ARRAY} array, docs/vr.md §10), whose masses and h lag the map: restart it with VrRelaxTime > 0 (-vrrelax:<s>) or with -vr:lagrangian, not with the exact Eulerian scheme"
            ),
        ));
    }
    let mut by_idp: Vec<(u32, usize)> = idp.iter().copied().zip(0..).collect();
    by_idp.sort_unstable();
    let mut out = Vec::with_capacity(case.idp.len());
    // The file's index of every loaded particle.
    let mut file_index = Vec::with_capacity(case.idp.len());
    let mut h_out = Vec::with_capacity(if hvar.is_some() { case.idp.len() } else { 0 });
    for (k, &id) in case.idp.iter().enumerate() {
        let j = by_idp
            .binary_search_by_key(&id, |e| e.0)
            .map(|x| by_idp[x].1)
            .map_err(|_| Error::format(particle_file, format!("particle Idp {id} not found")))?;
        // A moving body's h is its own; so is every particle's of a Lagrangian run that has
        // moved (a restart).
        let own_h = case.kind_of(id) == crate::generator::BlockKind::Moving
            || (restart && (!scheme.follows_map() || relaxed));
        if let Some(h) = hvar {
            h_out.push(h[j]);
        }
        if let Some(h) = hvar.filter(|_| !own_h) {
            // The map must be the one the case was generated (or run) with; Hvar is f32 and
            // the positions may be f32 (Pos): a relative 1e-4 covers both roundings.
            let want = map.at(case.pos[k]).h;
            if ((h[j] as f64) - want).abs() > 1e-4 * want {
                return Err(Error::format(
                    particle_file,
                    format!(
                        "Hvar of particle Idp {id} is {} but the resolution map of {} gives {want} at its position: the case was generated with another <vres> or dp",
                        h[j],
                        xml_path.display()
                    ),
                ));
            }
        }
        out.push(mass[j]);
        file_index.push(j);
    }
    // The relaxation's targets c_i m(x): c_i from the earlier run, as its mass no longer
    // tells it (a particle's mass lags the map where it has moved). A Part file without them
    // (Case.bi4, or a PART of a run that followed the map exactly) has m_i = c_i m(x_i).
    let mut extra = Vec::new();
    for name in [COEF_ARRAY, STAGE_MASS_ARRAY, STAGE_H_ARRAY] {
        let v = float_array(it, name, particle_file)?;
        if let Some(v) = v.filter(|v| v.len() != idp.len()) {
            return Err(Error::format(
                particle_file,
                format!(
                    "array {name} ({}) does not have one element per particle (Idp: {})",
                    v.len(),
                    idp.len()
                ),
            ));
        }
        extra.push(v.map(|v| file_index.iter().map(|&j| v[j]).collect::<Vec<f32>>()));
    }
    let (coef, stage) = match (relaxed, &extra[..]) {
        (true, [Some(c), Some(sm), Some(sh)]) => (Some(c.clone()), Some((sm.clone(), sh.clone()))),
        (true, [None, None, None]) | (false, _) => (None, None),
        _ => {
            return Err(Error::format(
                particle_file,
                format!(
                    "a PART of a run with VrRelaxTime > 0 needs all three of {COEF_ARRAY}, {STAGE_MASS_ARRAY} and {STAGE_H_ARRAY} (docs/vr.md §10); this file has only some"
                ),
            ));
        }
    };
    let dp_min = map.h_min() / map.h_over_dp;
    let text = format!(
        "VariableResolution={} (surge, docs/vr.md): {} refinement box(es), dp {} .. {}, h {} .. {}; {}; per-particle Mass and Hvar in every Part file",
        scheme.name(),
        map.boxes.len(),
        dp_min,
        map.dp0,
        map.h_min(),
        map.h_max(),
        if relaxed {
            format!("fluid mass and h relax to the map over VrRelaxTime = {relax_time} s")
        } else if scheme.follows_map() {
            "fluid mass and h follow the map".to_string()
        } else {
            "every particle keeps its mass and h".to_string()
        }
    );
    Ok(VrData {
        map,
        mass: out,
        hvar: hvar.map(|_| h_out),
        coef,
        stage,
        text,
    })
}
