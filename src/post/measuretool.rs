//! MeasureTool: values interpolated at points from the particles of every PART (kernel
//! interpolation with Shepard normalisation, [`super::interp`]) and the free-surface elevation
//! of vertical columns of points (`-elevation` / `-height`).
//!
//! Interpolation at P (Wendland kernel, h of the Part file, over the particles that pass the
//! filters, usually `-onlytype:-all,+fluid`; with variable resolution, Part files with `Mass`
//! and `Hvar`, each particle's own mass and h, `W(|P − r_j|, h_j)`: docs/vr.md §5):
//! `kcorr = Σ V_j W`, and
//! `f(P) = Σ V_j W f_j / kcorr` when `kcorr ≥ kclimit` (default 0.5); below it the dummy value
//! `kcdummy` (default 0) with `-kcusedummy:1` (the default), or the uncorrected `Σ V_j W f_j`
//! with `-kcusedummy:0`.
//!
//! Elevation: consecutive points with the same (x, y) form a column; walking up the column the
//! surface is where `kcorr` first drops below the mass-limit coefficient (default 0.4 in 2D,
//! 0.5 in 3D, `-elevation:<coef>`) after having been above it, linearly interpolated — the rule
//! of the solver's `swl` gauge with `M/massfluid = kcorr` (formulation spec §11).
//!
//! CSV output (one file per variable, `<base>_<Var>.csv`, separator `;`): three lines with the
//! point positions (` ;;Pos.x [m]:;x0;x1;…`), a header `Part;Time [s];<Var>_<i>[.c] [units];…`
//! and one line per PART. VTK output: one legacy VTK per PART with the points and their values.
use super::filters::Filters;
use super::interp::{self, Field, NeighbourIndex};
use super::part::{self, Snapshot};
use super::partvtk::{Input, case_info, numbered};
use super::points::PointsPos;
use super::toolio::volumes_and_kernel;
use super::vars::press_of;
use crate::error::{Error, Result};
use crate::io::atomic::write_atomic_with;
use crate::io::run_logs::fmt_e;
use crate::io::vtk_legacy::{self, Field as VField, FieldData};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// A measured variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum MVar {
    Vel,
    VelX,
    VelY,
    VelZ,
    VelM,
    Rhop,
    Press,
    Kcorr,
}

impl MVar {
    pub fn name(self) -> &'static str {
        match self {
            MVar::Vel => "Vel",
            MVar::VelX => "Vel.x",
            MVar::VelY => "Vel.y",
            MVar::VelZ => "Vel.z",
            MVar::VelM => "Vel.m",
            MVar::Rhop => "Rhop",
            MVar::Press => "Press",
            MVar::Kcorr => "Kcorr",
        }
    }
    fn file_suffix(self) -> &'static str {
        match self {
            MVar::Vel => "Vel",
            MVar::VelX => "VelX",
            MVar::VelY => "VelY",
            MVar::VelZ => "VelZ",
            MVar::VelM => "VelM",
            MVar::Rhop => "Rhop",
            MVar::Press => "Press",
            MVar::Kcorr => "Kcorr",
        }
    }
    fn units(self) -> &'static str {
        match self {
            MVar::Vel | MVar::VelX | MVar::VelY | MVar::VelZ | MVar::VelM => " [m/s]",
            MVar::Rhop => " [kg/m^3]",
            MVar::Press => " [Pa]",
            MVar::Kcorr => "",
        }
    }
    fn components(self) -> usize {
        if self == MVar::Vel { 3 } else { 1 }
    }
}

/// MeasureTool's default variables.
pub const DEFAULT_MVARS: &[MVar] = &[MVar::Vel, MVar::Rhop];

/// Parses a MeasureTool `-vars:` list (`+`/`-` items, no sign adds; `all`, `vel`, `vel.x`,
/// `vel.y`, `vel.z`, `vel.m`, `rhop`, `press`, `kcorr`).
pub fn parse_mvars(list: &str, start: &[MVar]) -> Result<Vec<MVar>> {
    let mut set = start.to_vec();
    for tok in list.split(',').map(str::trim).filter(|t| !t.is_empty()) {
        let (on, name) = match tok.as_bytes()[0] {
            b'+' => (true, &tok[1..]),
            b'-' => (false, &tok[1..]),
            _ => (true, tok),
        };
        let vs: &[MVar] = match name.to_ascii_lowercase().as_str() {
            "all" => &[MVar::Vel, MVar::Rhop, MVar::Press, MVar::Kcorr],
            "vel" => &[MVar::Vel],
            "vel.x" => &[MVar::VelX],
            "vel.y" => &[MVar::VelY],
            "vel.z" => &[MVar::VelZ],
            "vel.m" => &[MVar::VelM],
            "rhop" | "rho" => &[MVar::Rhop],
            "press" => &[MVar::Press],
            "kcorr" => &[MVar::Kcorr],
            _ => {
                return Err(Error::Usage(format!(
                    "-vars: unknown variable '{name}' (valid: all, vel, vel.x, vel.y, vel.z, vel.m, rhop, press, kcorr)"
                )));
            }
        };
        for &v in vs {
            set.retain(|&x| x != v);
            if on {
                set.push(v);
            }
        }
    }
    set.sort();
    Ok(set)
}

/// Where the points come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Points {
    Fixed(Vec<[f64; 3]>),
    Moving(PointsPos),
}

impl Points {
    fn at(&self, t: f64) -> Vec<[f64; 3]> {
        match self {
            Points::Fixed(p) => p.clone(),
            Points::Moving(m) => m.at(t),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    pub input: Input,
    pub first: Option<u32>,
    pub last: Option<u32>,
    pub filters: Filters,
    pub points: Points,
    pub vars: Vec<MVar>,
    /// `-elevation[:coef]` / `-height[:coef]`: `Some(None)` = default coefficient.
    pub elevation: Option<Option<f64>>,
    pub kclimit: f64,
    pub kcusedummy: bool,
    pub kcdummy: f64,
    pub savecsv: Option<PathBuf>,
    pub savevtk: Option<PathBuf>,
    pub filexml: Option<PathBuf>,
    pub sep: char,
}

/// Values at the points of one PART.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    pub part: u32,
    pub time: f64,
    pub points: Vec<[f64; 3]>,
    /// Per variable, per point, the components.
    pub values: Vec<(MVar, Vec<[f64; 3]>)>,
    /// Columns: (x, y, z of the first point, elevation).
    pub elevation: Vec<([f64; 3], f64)>,
}

/// Consecutive points with equal x and y: index ranges.
pub fn columns(pts: &[[f64; 3]]) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut s = 0;
    for i in 1..=pts.len() {
        let split = i == pts.len()
            || (pts[i][0] - pts[s][0]).abs() > 1e-9
            || (pts[i][1] - pts[s][1]).abs() > 1e-9;
        if split {
            if s < i {
                out.push(s..i);
            }
            s = i;
        }
    }
    out
}

/// Measures one snapshot.
pub fn measure(
    s: &Snapshot,
    o: &Options,
    info: Option<&super::caseinfo::CaseInfo>,
) -> Result<Measured> {
    let a = &s.arrays;
    let sel = o.filters.select(&a.idp, &a.pos, s.consts.counts, info)?;
    let c = &s.consts;
    let pos: Vec<[f64; 3]> = sel.iter().map(|&i| a.pos[i as usize]).collect();
    let vel: Vec<[f32; 3]> = sel.iter().map(|&i| a.vel[i as usize]).collect();
    let rhop: Vec<f32> = sel.iter().map(|&i| a.rhop[i as usize]).collect();
    let press: Vec<f32> = rhop
        .iter()
        .map(|&r| press_of(r, c.b as f32, c.rhop0 as f32, c.gamma as f32))
        .collect();
    let (vol, k) = volumes_and_kernel(s, &sel)?;
    let idx = NeighbourIndex::new(&pos, k.radius(), c.data2d);
    let f = Field {
        vol: &vol,
        vel: &vel,
        rhop: &rhop,
        press: &press,
    };
    let pts = o.points.at(s.time);
    let sums: Vec<interp::PointSums> = pts
        .iter()
        .map(|&p| interp::sums_at(&idx, &k, &f, p))
        .collect();
    let mut values = Vec::new();
    for &v in &o.vars {
        let vals = sums
            .iter()
            .map(|sm| {
                let corrected = sm.kc >= o.kclimit && sm.kc > 0.0;
                let scale = if corrected { 1.0 / sm.kc } else { 1.0 };
                let dummy = !corrected && o.kcusedummy;
                let vv = sm.vel.map(|x| if dummy { o.kcdummy } else { x * scale });
                let one = |x: f64| if dummy { o.kcdummy } else { x * scale };
                match v {
                    MVar::Vel => vv,
                    MVar::VelX => [vv[0], 0.0, 0.0],
                    MVar::VelY => [vv[1], 0.0, 0.0],
                    MVar::VelZ => [vv[2], 0.0, 0.0],
                    MVar::VelM => [
                        (vv[0] * vv[0] + vv[1] * vv[1] + vv[2] * vv[2]).sqrt(),
                        0.0,
                        0.0,
                    ],
                    MVar::Rhop => [one(sm.rhop), 0.0, 0.0],
                    MVar::Press => [one(sm.press), 0.0, 0.0],
                    MVar::Kcorr => [sm.kc, 0.0, 0.0],
                }
            })
            .collect();
        values.push((v, vals));
    }
    let mut elevation = Vec::new();
    if let Some(coef) = o.elevation {
        let limit = coef.unwrap_or(if c.data2d { 0.4 } else { 0.5 });
        for col in columns(&pts) {
            let m: Vec<f64> = sums[col.clone()].iter().map(|s| s.kc).collect();
            let t = interp::surface_position(&m, limit);
            let i0 = t.floor() as usize;
            let z = if i0 + 1 < col.len() {
                let (za, zb) = (pts[col.start + i0][2], pts[col.start + i0 + 1][2]);
                za + (t - i0 as f64) * (zb - za)
            } else {
                pts[col.start + i0.min(col.len() - 1)][2]
            };
            elevation.push((pts[col.start], z));
        }
    }
    Ok(Measured {
        part: s.part,
        time: s.time,
        points: pts,
        values,
        elevation,
    })
}

fn suffixed(base: &Path, suffix: &str, ext: &str) -> PathBuf {
    let b = match base.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case(ext) => base.with_extension(""),
        _ => base.to_path_buf(),
    };
    let n = b
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    b.with_file_name(format!("{n}_{suffix}.{ext}"))
}

fn write_csv_file(
    path: &Path,
    sep: char,
    pos: &[[f64; 3]],
    header: &str,
    rows: &[String],
) -> Result<()> {
    write_atomic_with(path, |w| {
        for (a, name) in ["Pos.x [m]:", "Pos.y [m]:", "Pos.z [m]:"]
            .iter()
            .enumerate()
        {
            let mut l = format!(" {sep}{sep}{name}{sep}");
            for p in pos {
                l.push_str(&fmt_e(p[a], 7));
                l.push(sep);
            }
            writeln!(w, "{l}")?;
        }
        writeln!(w, "{header}")?;
        for r in rows {
            writeln!(w, "{r}")?;
        }
        Ok(())
    })
}

/// Writes the CSV files of a measured series.
pub fn write_csv(base: &Path, sep: char, series: &[Measured]) -> Result<()> {
    let Some(first) = series.first() else {
        return Ok(());
    };
    for (vi, (v, _)) in first.values.iter().enumerate() {
        let mut header = format!("Part{sep}Time [s]{sep}");
        for i in 0..first.points.len() {
            if v.components() == 3 {
                for x in [".x", ".y", ".z"] {
                    header.push_str(&format!("{}_{i}{x}{}{sep}", v.name(), v.units()));
                }
            } else {
                header.push_str(&format!("{}_{i}{}{sep}", v.name(), v.units()));
            }
        }
        let rows: Vec<String> = series
            .iter()
            .map(|m| {
                let mut r = format!("{}{sep}{}{sep}", m.part, fmt_e(m.time, 9));
                for val in &m.values[vi].1 {
                    for c in val.iter().take(v.components()) {
                        r.push_str(&fmt_e(*c, 7));
                        r.push(sep);
                    }
                }
                r
            })
            .collect();
        write_csv_file(
            &suffixed(base, v.file_suffix(), "csv"),
            sep,
            &first.points,
            &header,
            &rows,
        )?;
    }
    if !first.elevation.is_empty() {
        let pos: Vec<[f64; 3]> = first.elevation.iter().map(|e| e.0).collect();
        let mut header = format!("Part{sep}Time [s]{sep}");
        for i in 0..pos.len() {
            header.push_str(&format!("Elevation_{i} [m]{sep}"));
        }
        let rows: Vec<String> = series
            .iter()
            .map(|m| {
                let mut r = format!("{}{sep}{}{sep}", m.part, fmt_e(m.time, 9));
                for e in &m.elevation {
                    r.push_str(&fmt_e(e.1, 7));
                    r.push(sep);
                }
                r
            })
            .collect();
        write_csv_file(
            &suffixed(base, "Elevation", "csv"),
            sep,
            &pos,
            &header,
            &rows,
        )?;
    }
    Ok(())
}

/// Writes the VTK files of one PART.
pub fn write_vtk(base: &Path, m: &Measured) -> Result<()> {
    if !m.values.is_empty() {
        let cols: Vec<(String, Vec<f32>, Vec<[f32; 3]>)> = m
            .values
            .iter()
            .map(|(v, vals)| {
                if v.components() == 3 {
                    (
                        v.name().replace('.', ""),
                        Vec::new(),
                        vals.iter().map(|x| x.map(|c| c as f32)).collect(),
                    )
                } else {
                    (
                        v.name().replace('.', ""),
                        vals.iter().map(|x| x[0] as f32).collect(),
                        Vec::new(),
                    )
                }
            })
            .collect();
        let fields: Vec<VField> = cols
            .iter()
            .map(|(n, s, v)| VField {
                name: n,
                data: if v.is_empty() {
                    FieldData::F32(s)
                } else {
                    FieldData::F32x3(v)
                },
            })
            .collect();
        vtk_legacy::write(&numbered(base, m.part, "vtk"), &m.points, &fields)?;
    }
    if !m.elevation.is_empty() {
        let pts: Vec<[f64; 3]> = m.elevation.iter().map(|e| [e.0[0], e.0[1], e.1]).collect();
        let z: Vec<f32> = m.elevation.iter().map(|e| e.1 as f32).collect();
        let b = if m.values.is_empty() {
            base.to_path_buf()
        } else {
            suffixed(base, "Elevation", "x").with_extension("")
        };
        vtk_legacy::write(
            &numbered(&b, m.part, "vtk"),
            &pts,
            &[VField {
                name: "Elevation",
                data: FieldData::F32(&z),
            }],
        )?;
    }
    Ok(())
}

/// Runs MeasureTool over the selected PARTs.
pub fn run(o: &Options) -> Result<Vec<Measured>> {
    if o.savecsv.is_none() && o.savevtk.is_none() {
        return Err(Error::Usage(
            "measuretool: no output requested (use -savecsv <base> or -savevtk <base>)".into(),
        ));
    }
    if o.vars.is_empty() && o.elevation.is_none() {
        return Err(Error::Usage(
            "measuretool: nothing to measure (-vars: is empty and no -elevation)".into(),
        ));
    }
    let mut warnings = Vec::new();
    let info = case_info(&o.input, o.filexml.as_deref(), &mut warnings)?;
    let files = super::partvtk::input_files(&o.input, o.first, o.last, info.as_ref())?;
    for p in [&o.savecsv, &o.savevtk].into_iter().flatten() {
        if let Some(d) = p.parent()
            && !d.as_os_str().is_empty()
        {
            std::fs::create_dir_all(d).map_err(|e| Error::io(d, e))?;
        }
    }
    let series: Result<Vec<Measured>> = files
        .par_iter()
        .map(|(f, num)| {
            let s = part::read_snapshot(f)?;
            let mut m = measure(&s, o, info.as_ref())?;
            if let Some(n) = num {
                m.part = *n;
            }
            if let Some(b) = &o.savevtk {
                write_vtk(b, &m)?;
            }
            Ok(m)
        })
        .collect();
    let series = series?;
    if let Some(b) = &o.savecsv {
        write_csv(b, o.sep, &series)?;
    }
    Ok(series)
}
