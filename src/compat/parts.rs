//! Reading the Part files of a finished run (format spec §2.3): one [`Snapshot`] per
//! `data/Part_XXXX.bi4`, with the time, step and the fluid particles separated by Idp
//! (Idp < CaseNfixed + CaseNmoving + CaseNfloat are boundaries, spec §2.2).

use crate::error::{Error, Result};
use crate::io::bi4::{self, ArrayData};
use std::path::{Path, PathBuf};

/// The state written in one Part file.
#[derive(Clone, Debug)]
pub struct Snapshot {
    pub part: u32,
    pub time: f64,
    pub step: u64,
    /// Boundary particles of the case (Idp below this are boundaries).
    pub nbound: u64,
    /// All particles of the case, excluded ones included.
    pub case_np: u64,
    pub idp: Vec<u32>,
    pub pos: Vec<[f64; 3]>,
    pub vel: Vec<[f32; 3]>,
    pub rhop: Vec<f32>,
    /// Per-particle mass and h (`Mass`, `Hvar`) of a variable-resolution run (docs/vr.md §5);
    /// None for a uniform run.
    pub mass: Option<Vec<f32>>,
    pub hvar: Option<Vec<f32>>,
}

impl Snapshot {
    /// Reads `Part_XXXX.bi4`.
    pub fn read(path: &Path) -> Result<Snapshot> {
        let root = bi4::read_file(path, Some("JPartDataBi4"))?;
        let bad = |m: String| Error::format(path, m);
        let get = |k: &str| root.get_u64(k).map_err(|e| e.at(path));
        let nbound = get("CaseNfixed")? + get("CaseNmoving")? + get("CaseNfloat")?;
        let case_np = get("CaseNp")?;
        let item = root
            .items
            .iter()
            .find(|i| i.name.starts_with("PART_"))
            .ok_or_else(|| bad("no PART_XXXX item".into()))?;
        let part: u32 = item.name[5..]
            .parse()
            .map_err(|_| bad(format!("item name {}", item.name)))?;
        let time = item.get_f64("TimeStep").map_err(|e| e.at(path))?;
        let step = item.get_u32("Step").map_err(|e| e.at(path))? as u64;
        let arr = |n: &str| item.array(n).map(|a| &a.data);
        let Some(ArrayData::UInt(idp)) = arr("Idp") else {
            return Err(bad("no uint array Idp".into()));
        };
        let pos: Vec<[f64; 3]> = match (arr("Pos"), arr("Posd")) {
            (Some(ArrayData::Float3(p)), _) => p
                .iter()
                .map(|q| [q[0] as f64, q[1] as f64, q[2] as f64])
                .collect(),
            (_, Some(ArrayData::Double3(p))) => p.clone(),
            _ => return Err(bad("no float3 Pos or double3 Posd array".into())),
        };
        let Some(ArrayData::Float3(vel)) = arr("Vel") else {
            return Err(bad("no float3 array Vel".into()));
        };
        let Some(ArrayData::Float(rhop)) = arr("Rhop") else {
            return Err(bad("no float array Rhop".into()));
        };
        let n = idp.len();
        if pos.len() != n || vel.len() != n || rhop.len() != n {
            return Err(bad("arrays of different lengths".into()));
        }
        let floats = |name: &str| -> Result<Option<Vec<f32>>> {
            match arr(name) {
                None => Ok(None),
                Some(ArrayData::Float(v)) if v.len() == n => Ok(Some(v.clone())),
                Some(_) => Err(bad(format!(
                    "array {name} is not a float array of one value per particle"
                ))),
            }
        };
        let mass = floats(crate::vr::generate::MASS_ARRAY)?;
        let hvar = floats(crate::vr::generate::H_ARRAY)?;
        Ok(Snapshot {
            part,
            time,
            step,
            nbound,
            case_np,
            idp: idp.clone(),
            pos,
            vel: vel.clone(),
            rhop: rhop.clone(),
            mass,
            hvar,
        })
    }

    /// Indices of the fluid particles.
    pub fn fluid(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.idp.len()).filter(move |&i| self.idp[i] as u64 >= self.nbound)
    }

    /// The first particle with a non-finite position, velocity or density, and which quantity.
    pub fn first_non_finite(&self) -> Option<(u32, &'static str)> {
        for i in 0..self.idp.len() {
            if self.pos[i].iter().any(|v| !v.is_finite()) {
                return Some((self.idp[i], "position"));
            }
            if self.vel[i].iter().any(|v| !v.is_finite()) {
                return Some((self.idp[i], "velocity"));
            }
            if !self.rhop[i].is_finite() {
                return Some((self.idp[i], "density"));
            }
        }
        None
    }
}

/// The Part files of a data folder, in PART order.
pub fn part_files(data_dir: &Path) -> Result<Vec<(u32, PathBuf)>> {
    let rd = std::fs::read_dir(data_dir).map_err(|e| Error::io(data_dir, e))?;
    let mut v: Vec<(u32, PathBuf)> = rd
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let n = name
                .strip_prefix("Part_")?
                .strip_suffix(".bi4")?
                .parse()
                .ok()?;
            Some((n, e.path()))
        })
        .collect();
    v.sort();
    Ok(v)
}

/// Reads every Part file of `data_dir` whose time lies in `[t0, t1]` (all with `None`).
pub fn read_parts(data_dir: &Path, window: Option<(f64, f64)>) -> Result<Vec<Snapshot>> {
    let mut out = Vec::new();
    for (_, p) in part_files(data_dir)? {
        let s = Snapshot::read(&p)?;
        if window.is_none_or(|(a, b)| s.time >= a - 1e-9 && s.time <= b + 1e-9) {
            out.push(s);
        }
    }
    Ok(out)
}
