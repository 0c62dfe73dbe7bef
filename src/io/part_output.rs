//! The particle outputs of a run in its data directory (`<dirout>/data/` by default), format
//! spec §2: `Part_Head.ibi4` (once), `Part_%04u.bi4` (one per PART), `PartInfo.ibi4` (one
//! record per PART) and `PartOut_%03u.obi4` (excluded particles), plus the optional per-PART
//! `-sv:csv` / `-sv:vtk` files (§5.4).
//!
//! Values are written with the names, types and order of DualSPHysics 5.4 (checked against the
//! real solver's files in `tests/solver_io.rs`). Single-tree files are written atomically
//! (temporary + rename). The list-append files are created atomically and then only extended by
//! complete records, each with a single write; a failed write is cut back, and a partial tail
//! left by an interrupted earlier append is removed before the next one, so the file always ends
//! with a complete record.
use crate::error::{Error, Result};
use crate::io::atomic::{write_atomic, write_atomic_with};
use crate::io::bi4::{self, ArrayData, Item, Value};
use crate::io::run_logs::fmt_e15_7;
use crate::io::solver_case::{HEAD_FMT_VERSION, LoadedCase, MkBlockInfo, kind_name, kind_of_idp};
use crate::io::vtk_legacy::{self, Field, FieldData};
use std::fs::OpenOptions;
use std::io::{Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// File code of Part files (and the root item name of Part files and PartInfo).
pub const PART_CODE: &str = "JPartDataBi4";
/// File code of `PartInfo.ibi4`.
pub const INFO_CODE: &str = "JPartDataBi4_Info";
/// File code of `Part_Head.ibi4`.
pub const HEAD_CODE: &str = "JPartDataHead";
/// File code of `PartOut_%03u.obi4`.
pub const OUT_CODE: &str = "JPartOutBi4";
/// `FmtVersion` of `PartOut_%03u.obi4`.
pub const OUT_FMT_VERSION: u32 = 180320;
/// A new PartOut block is started when the current one holds at least this many particles …
pub const OUT_BLOCK_MIN: u64 = 500_000;
/// … and the next PART would take it beyond this many.
pub const OUT_BLOCK_MAX: u64 = 2_500_000;
/// `RunCode` written when NoRtimes masking is on.
pub const MASKED_RUN_CODE: &str = "00000000";
/// `Date` written when NoRtimes masking is on.
pub const MASKED_DATE: &str = "???";

/// `Part_%04u.bi4`.
pub fn part_file_name(part: u32) -> String {
    crate::io::solver_case::part_file_name(part)
}
/// `PartOut_%03u.obi4`.
pub fn partout_file_name(block: u32) -> String {
    format!("PartOut_{block:03}.obi4")
}
/// `PartCsv_%04u.csv` (`-sv:csv`, in the data directory).
pub fn sv_csv_name(part: u32) -> String {
    format!("PartCsv_{part:04}.csv")
}
/// `PartVtk_%04u.vtk` (`-sv:vtk`, in `<dirout>/vtks/`).
pub fn sv_vtk_name(part: u32) -> String {
    format!("PartVtk_{part:04}.vtk")
}

/// What every file of the run repeats: case, constants (as the solver keeps them: f32), domain.
#[derive(Debug, Clone, PartialEq)]
pub struct RunHeader {
    pub case_name: String,
    pub app_name: String,
    /// 8-character run code (real value; masked in Part files when NoRtimes).
    pub run_code: String,
    /// `dd-mm-yyyy hh:mm:ss` of the start.
    pub date: String,
    pub data2d: bool,
    pub data2d_posy: f64,
    /// Fixed, moving, floating, fluid.
    pub counts: [u64; 4],
    pub case_pos_min: [f64; 3],
    pub case_pos_max: [f64; 3],
    pub map_pos_min: [f64; 3],
    pub map_pos_max: [f64; 3],
    /// 0 none, 1 x, 2 y, 4 z, summed.
    pub peri_mode: i32,
    /// PeriXinc, PeriYinc, PeriZinc.
    pub peri_inc: [[f64; 3]; 3],
    pub blocks: Vec<MkBlockInfo>,
    /// 1 artificial, 2 laminar+SPS, 3 laminar.
    pub visco_type: u32,
    pub visco_value: f32,
    pub visco_bound_factor: f32,
    pub dp: f64,
    pub h: f32,
    pub b: f32,
    pub gamma: f32,
    pub rhop0: f32,
    pub massbound: f32,
    pub massfluid: f32,
    pub gravity: [f32; 3],
    /// Number of the first PART of this run (`FirstPart`).
    pub first_part: u32,
    /// Density exclusion limits (None when the check is off: written as 0, 0).
    pub rhop_limits: Option<(f32, f32)>,
    /// Part files store `Posd` (double3) instead of `Pos` (float3).
    pub save_pos_double: bool,
    /// Symplectic time stepping: PART items carry `SymplecticDtPre`.
    pub symplectic: bool,
}

impl RunHeader {
    /// The header of a run of `case` in the domain `map_pos_min..map_pos_max`. The periodic
    /// shifts are those of a restart file, or `PeriXinc = (−MapRealSize.x, incY, incZ)` etc.
    /// (formulation spec §8.4) from the XML.
    pub fn from_case(
        case: &LoadedCase,
        app_name: &str,
        run_code: &str,
        date: &str,
        map_pos_min: [f64; 3],
        map_pos_max: [f64; 3],
    ) -> RunHeader {
        let c = &case.constants;
        let p = &case.parameters;
        let peri_inc = match &case.restart {
            Some(r) if r.peri_mode == case.peri_mode() => r.peri_inc,
            _ => {
                let mut inc = [[0.0; 3]; 3];
                for (a, per) in p.periodic.iter().enumerate() {
                    if let Some(shift) = per {
                        let mut k = 0;
                        for (o, slot) in inc[a].iter_mut().enumerate() {
                            if o == a {
                                *slot = -(map_pos_max[a] - map_pos_min[a]);
                            } else {
                                *slot = shift[k];
                                k += 1;
                            }
                        }
                    }
                }
                inc
            }
        };
        RunHeader {
            case_name: case.case_name.clone(),
            app_name: app_name.to_string(),
            run_code: run_code.to_string(),
            date: date.to_string(),
            data2d: c.data2d,
            data2d_posy: c.data2d_posy,
            counts: case.counts,
            case_pos_min: case.case_pos_min,
            case_pos_max: case.case_pos_max,
            map_pos_min,
            map_pos_max,
            peri_mode: case.peri_mode(),
            peri_inc,
            blocks: case.blocks.clone(),
            visco_type: p.visco_treatment as u32,
            visco_value: p.visco.unwrap_or(0.0) as f32,
            visco_bound_factor: p.visco_bound_factor as f32,
            dp: c.dp,
            h: c.h,
            b: c.b,
            gamma: c.gamma,
            rhop0: c.rhop0,
            massbound: c.massbound,
            massfluid: c.massfluid,
            gravity: c.gravity,
            first_part: case.first_part,
            rhop_limits: (p.rhop_out_min < p.rhop_out_max)
                .then_some((p.rhop_out_min as f32, p.rhop_out_max as f32)),
            save_pos_double: p.save_pos_double != 0,
            symplectic: p.step_algorithm == 2,
        }
    }

    pub fn np(&self) -> u64 {
        self.counts.iter().sum()
    }
    pub fn nbound(&self) -> u64 {
        self.counts[0] + self.counts[1] + self.counts[2]
    }

    fn put_counts(&self, it: &mut Item) {
        it.set("CaseNp", Value::ULLong(self.np()))
            .set("CaseNfixed", Value::ULLong(self.counts[0]))
            .set("CaseNmoving", Value::ULLong(self.counts[1]))
            .set("CaseNfloat", Value::ULLong(self.counts[2]))
            .set("CaseNfluid", Value::ULLong(self.counts[3]));
    }

    /// The `JPartDataBi4` root values (§2.2) in the solver's order, RunCode/Date masked or not.
    pub fn part_root(&self, masked: bool) -> Item {
        let mut r = Item::new(PART_CODE);
        let (code, date) = if masked {
            (MASKED_RUN_CODE.to_string(), MASKED_DATE.to_string())
        } else {
            (self.run_code.clone(), self.date.clone())
        };
        r.set("Piece", Value::UInt(0))
            .set("Npiece", Value::UInt(1))
            .set("RunCode", Value::Text(code))
            .set("Date", Value::Text(date))
            .set("AppName", Value::Text(self.app_name.clone()))
            .set("CaseName", Value::Text(self.case_name.clone()))
            .set("Data2d", Value::Bool(self.data2d))
            .set("Data2dPosY", Value::Double(self.data2d_posy))
            .set("MapPosMin", Value::Double3(self.map_pos_min))
            .set("MapPosMax", Value::Double3(self.map_pos_max))
            .set("PeriMode", Value::Int(self.peri_mode))
            .set("PeriXinc", Value::Double3(self.peri_inc[0]))
            .set("PeriYinc", Value::Double3(self.peri_inc[1]))
            .set("PeriZinc", Value::Double3(self.peri_inc[2]))
            .set("AxisDiv", Value::Int(0));
        self.put_counts(&mut r);
        r.set("CasePosMin", Value::Double3(self.case_pos_min))
            .set("CasePosMax", Value::Double3(self.case_pos_max))
            .set("NpDynamic", Value::Bool(false))
            .set("ReuseIds", Value::Bool(false))
            .set("Dp", Value::Double(self.dp))
            .set("H", Value::Double(self.h as f64))
            .set("B", Value::Double(self.b as f64))
            .set("Rhop0", Value::Double(self.rhop0 as f64))
            .set("Gamma", Value::Double(self.gamma as f64))
            .set("MassBound", Value::Double(self.massbound as f64))
            .set("MassFluid", Value::Double(self.massfluid as f64))
            .set("Symmetry", Value::Bool(false))
            .set("Splitting", Value::Bool(false));
        r
    }

    /// The `JPartDataHead` root of `Part_Head.ibi4` (§2.8), with its `MkBlocks` child.
    pub fn head_item(&self) -> Item {
        let mut h = Item::new(HEAD_CODE);
        h.set("FmtVersion", Value::UInt(HEAD_FMT_VERSION))
            .set("AppName", Value::Text(self.app_name.clone()))
            .set("Date", Value::Text(self.date.clone()))
            .set("RunCode", Value::Text(self.run_code.clone()))
            .set("CaseName", Value::Text(self.case_name.clone()))
            .set("Data2d", Value::Bool(self.data2d))
            .set("Data2dPosY", Value::Double(self.data2d_posy))
            .set("Npiece", Value::UInt(1))
            .set("FirstPart", Value::UInt(self.first_part))
            .set("CasePosMin", Value::Double3(self.case_pos_min))
            .set("CasePosMax", Value::Double3(self.case_pos_max))
            .set("NpDynamic", Value::Bool(false))
            .set("ReuseIds", Value::Bool(false))
            .set("MapPosMin", Value::Double3(self.map_pos_min))
            .set("MapPosMax", Value::Double3(self.map_pos_max))
            .set("PeriMode", Value::Int(self.peri_mode))
            .set("PeriXinc", Value::Double3(self.peri_inc[0]))
            .set("PeriYinc", Value::Double3(self.peri_inc[1]))
            .set("PeriZinc", Value::Double3(self.peri_inc[2]))
            .set("ViscoType", Value::UInt(self.visco_type))
            .set("ViscoValue", Value::Float(self.visco_value))
            .set("ViscoBoundFactor", Value::Float(self.visco_bound_factor))
            .set("Symmetry", Value::Bool(false))
            .set("Splitting", Value::Bool(false))
            .set("Dp", Value::Double(self.dp))
            .set("H", Value::Double(self.h as f64))
            .set("B", Value::Double(self.b as f64))
            .set("Gamma", Value::Double(self.gamma as f64))
            .set("RhopZero", Value::Double(self.rhop0 as f64))
            .set("MassBound", Value::Double(self.massbound as f64))
            .set("MassFluid", Value::Double(self.massfluid as f64))
            .set("Gravity", Value::Float3(self.gravity));
        self.put_counts(&mut h);
        let mut mb = Item::new("MkBlocks");
        mb.set("Count", Value::UInt(self.blocks.len() as u32));
        for (i, b) in self.blocks.iter().enumerate() {
            let mut it = Item::new(format!("MkBlock_{i:03}"));
            it.set("Type", Value::Text(kind_name(b.kind).into()))
                .set("Mk", Value::UInt(b.mk as u32))
                .set("MkType", Value::UInt(b.mkrel as u32))
                .set("Count", Value::UInt(b.count));
            mb.add_item(it);
        }
        h.add_item(mb);
        h
    }

    /// The `JPartOutBi4` head record of block `block` (§2.10).
    pub fn out_head(&self, block: u32, masked: bool) -> Item {
        let mut o = Item::new(OUT_CODE);
        let (code, date) = if masked {
            (MASKED_RUN_CODE.to_string(), MASKED_DATE.to_string())
        } else {
            (self.run_code.clone(), self.date.clone())
        };
        let (rmin, rmax) = self.rhop_limits.unwrap_or((0.0, 0.0));
        o.set("Piece", Value::UInt(0))
            .set("Npiece", Value::UInt(1))
            .set("RunCode", Value::Text(code))
            .set("Date", Value::Text(date))
            .set("AppName", Value::Text(self.app_name.clone()))
            .set("Data2d", Value::Bool(self.data2d))
            .set("FmtVersion", Value::UInt(OUT_FMT_VERSION))
            .set("Block", Value::UInt(block))
            .set("MapPosMin", Value::Double3(self.map_pos_min))
            .set("MapPosMax", Value::Double3(self.map_pos_max))
            .set("RhopMin", Value::Float(rmin))
            .set("RhopMax", Value::Float(rmax));
        self.put_counts(&mut o);
        o
    }
}

/// Counters of a PART written as the "Info" values of the PART item (§2.3). For a run without
/// periodic copies, npsim = npnormal = npsave = the saved particles.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PartCounts {
    /// Particles created so far, initial ones included (`NpTotal`; 0 = CaseNp).
    pub np_total: u64,
    /// Cells used / allocated.
    pub nct: u32,
    pub nctsize: u32,
    /// Particles in the simulation (periodic copies included), allocated, without periodic
    /// copies, saved, newly created.
    pub npsim: u32,
    pub npsize: u32,
    pub npnormal: u32,
    pub npsave: u32,
    pub npnew: u32,
    /// Exclusions by position / density / movement since the previous PART.
    pub noutpos: u32,
    pub noutrho: u32,
    pub noutmov: u32,
    /// Boundary particles inside / outside the fluid's cell domain, fluid+floating, periodic
    /// boundary copies, periodic fluid copies.
    pub npbin: u32,
    pub npbout: u32,
    pub npf: u32,
    pub npbper: u32,
    pub npfper: u32,
    /// CPU memory [bytes].
    pub cpualloc: i64,
}

/// One PART of the simulation. Boundary particles (Idp < CaseNbound) must come first in the
/// arrays.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PartData<'a> {
    pub cpart: u32,
    /// Physical time [s].
    pub time_step: f64,
    /// Steps computed in this run up to now.
    pub step: u32,
    pub idp: &'a [u32],
    pub pos: &'a [[f64; 3]],
    pub vel: &'a [[f32; 3]],
    pub rhop: &'a [f32],
    /// Particles excluded since the previous PART.
    pub nout: u32,
    /// Symplectic runs: the dt of the previous step.
    pub symplectic_dt_pre: Option<f64>,
    /// DEM runs.
    pub dem_dt_force: Option<f64>,
    /// dt statistics since the previous PART (0 when there were no steps).
    pub dt_mean: f64,
    pub dt_min: f64,
    pub dt_max: f64,
    /// DtFixed runs.
    pub dt_error: Option<f64>,
    /// Current cell domain.
    pub domain_min: [f64; 3],
    pub domain_max: [f64; 3],
    /// Wall time of this PART [s] (`RunTime`; 0 in Part files with NoRtimes).
    pub runtime: f64,
    /// Simulation wall time [s] (`timesim`; 0 in Part files with NoRtimes).
    pub timesim: f64,
    pub info: PartCounts,
}

/// Particles excluded since the previous PART, at the moment of their exclusion.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Excluded<'a> {
    pub idp: &'a [u32],
    pub pos: &'a [[f64; 3]],
    pub vel: &'a [[f32; 3]],
    pub rhop: &'a [f32],
    /// 1 position out of the domain, 2 density out of the limits, 3 excessive movement.
    pub motive: &'a [u8],
}

/// Options of [`PartWriter`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WriterOptions {
    /// NoRtimes (default on; `-nortimes:0` turns it off): Part files and PartOut heads get
    /// RunCode `00000000`, Date `???`, RunTime = timesim = 0.
    pub no_rtimes: bool,
    /// Write the Info values of the PART items (dtmean … cpualloc; default on).
    pub info: bool,
}

impl Default for WriterOptions {
    fn default() -> Self {
        WriterOptions {
            no_rtimes: true,
            info: true,
        }
    }
}

/// A list-append file being extended (its expected length).
#[derive(Debug)]
struct ListFile {
    path: PathBuf,
    code: &'static str,
    len: u64,
}

impl ListFile {
    /// Creates the file atomically with its head record.
    fn create(path: PathBuf, code: &'static str, head: &Item) -> Result<Self> {
        head.validate().map_err(|m| Error::format(&path, m))?;
        let bytes = bi4::to_bytes(code, head);
        write_atomic(&path, &bytes)?;
        Ok(ListFile {
            path,
            code,
            len: bytes.len() as u64,
        })
    }

    /// Appends one complete record with a single write.
    fn append(&mut self, item: &Item) -> Result<()> {
        let path = &self.path;
        item.validate().map_err(|m| Error::format(path, m))?;
        let bytes = bi4::to_bytes(self.code, item);
        if bytes[61] != 0 {
            return Err(Error::format(
                path,
                format!(
                    "record {} needs 64-bit sizes, but the file uses 32-bit sizes",
                    item.name
                ),
            ));
        }
        let rec = &bytes[bi4::HEADER_SIZE..];
        if self.len + rec.len() as u64 > u32::MAX as u64 {
            return Err(Error::format(
                path,
                "the file uses 32-bit sizes and would grow beyond 4 GiB",
            ));
        }
        let mut f = OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(|e| Error::io(path, e))?;
        let len = f.metadata().map_err(|e| Error::io(path, e))?.len();
        if len < self.len {
            return Err(Error::format(
                path,
                format!(
                    "cannot append: the file has {len} bytes, {} were written (changed by someone else?)",
                    self.len
                ),
            ));
        }
        if len > self.len {
            // Tail of an interrupted append: drop it.
            f.set_len(self.len).map_err(|e| Error::io(path, e))?;
        }
        let r = f
            .seek(SeekFrom::Start(self.len))
            .and_then(|_| f.write_all(rec))
            .and_then(|_| f.sync_data());
        if let Err(e) = r {
            let _ = f.set_len(self.len);
            return Err(Error::io(path, e));
        }
        self.len += rec.len() as u64;
        Ok(())
    }
}

/// Writer of a run's particle outputs.
#[derive(Debug)]
pub struct PartWriter {
    data_dir: PathBuf,
    header: RunHeader,
    opts: WriterOptions,
    info: ListFile,
    out: ListFile,
    out_block: u32,
    out_count: u64,
}

impl PartWriter {
    /// Creates `data_dir` and writes `Part_Head.ibi4`, the head of `PartInfo.ibi4` and
    /// `PartOut_000.obi4` (NoRtimes on).
    pub fn create(data_dir: &Path, header: RunHeader) -> Result<Self> {
        Self::create_with(data_dir, header, WriterOptions::default())
    }

    /// [`create`](Self::create) with options.
    pub fn create_with(data_dir: &Path, header: RunHeader, opts: WriterOptions) -> Result<Self> {
        std::fs::create_dir_all(data_dir).map_err(|e| Error::io(data_dir, e))?;
        let np = header.np();
        let nblock: u64 = header.blocks.iter().map(|b| b.count as u64).sum();
        if nblock != np {
            return Err(Error::format(
                data_dir.join("Part_Head.ibi4"),
                format!("the mk blocks hold {nblock} particles, the counts say {np}"),
            ));
        }
        bi4::write_file(
            &data_dir.join("Part_Head.ibi4"),
            HEAD_CODE,
            &header.head_item(),
        )?;
        let info = ListFile::create(
            data_dir.join("PartInfo.ibi4"),
            INFO_CODE,
            &header.part_root(false),
        )?;
        let out = ListFile::create(
            data_dir.join(partout_file_name(0)),
            OUT_CODE,
            &header.out_head(0, opts.no_rtimes),
        )?;
        Ok(PartWriter {
            data_dir: data_dir.to_path_buf(),
            header,
            opts,
            info,
            out,
            out_block: 0,
            out_count: 0,
        })
    }

    pub fn header(&self) -> &RunHeader {
        &self.header
    }
    pub fn data_dir(&self) -> &Path {
        &self.data_dir
    }
    /// Number of the PartOut block file being filled.
    pub fn out_block(&self) -> u32 {
        self.out_block
    }

    /// The PART item values (§2.3) in the solver's order; times masked or not.
    fn part_item(&self, p: &PartData, masked: bool) -> Item {
        let mut it = Item::new(format!("PART_{:04}", p.cpart));
        let t = |x: f64| Value::Double(if masked { 0.0 } else { x });
        let c = &p.info;
        let np_total = if c.np_total != 0 {
            c.np_total
        } else {
            self.header.np()
        };
        it.set("Cpart", Value::UInt(p.cpart))
            .set("TimeStep", Value::Double(p.time_step))
            .set("Npok", Value::UInt(p.idp.len() as u32))
            .set("Nout", Value::UInt(p.nout))
            .set("Step", Value::UInt(p.step))
            .set("RunTime", t(p.runtime))
            .set("DomainMin", Value::Double3(p.domain_min))
            .set("DomainMax", Value::Double3(p.domain_max))
            .set("NpTotal", Value::ULLong(np_total));
        if self.header.symplectic || p.symplectic_dt_pre.is_some() {
            it.set(
                "SymplecticDtPre",
                Value::Double(p.symplectic_dt_pre.unwrap_or(0.0)),
            );
        }
        if let Some(v) = p.dem_dt_force {
            it.set("DemDtForce", Value::Double(v));
        }
        if self.opts.info {
            it.set("dtmean", Value::Double(p.dt_mean))
                .set("dtmin", Value::Double(p.dt_min))
                .set("dtmax", Value::Double(p.dt_max));
            if let Some(v) = p.dt_error {
                it.set("dterror", Value::Double(v));
            }
            it.set("timesim", t(p.timesim))
                .set("nct", Value::UInt(c.nct))
                .set("nctsize", Value::UInt(c.nctsize))
                .set("npsim", Value::UInt(c.npsim))
                .set("npsize", Value::UInt(c.npsize))
                .set("npnormal", Value::UInt(c.npnormal))
                .set("npsave", Value::UInt(c.npsave))
                .set("npnew", Value::UInt(c.npnew))
                .set("noutpos", Value::UInt(c.noutpos))
                .set("noutrho", Value::UInt(c.noutrho))
                .set("noutmov", Value::UInt(c.noutmov))
                .set("npbin", Value::UInt(c.npbin))
                .set("npbout", Value::UInt(c.npbout))
                .set("npf", Value::UInt(c.npf))
                .set("npbper", Value::UInt(c.npbper))
                .set("npfper", Value::UInt(c.npfper))
                .set("cpualloc", Value::LLong(c.cpualloc));
        }
        it
    }

    fn pos_array(&self, pos: &[[f64; 3]], double: bool) -> (&'static str, ArrayData) {
        if self.header.save_pos_double || double {
            ("Posd", ArrayData::Double3(pos.to_vec()))
        } else {
            (
                "Pos",
                ArrayData::Float3(
                    pos.iter()
                        .map(|p| [p[0] as f32, p[1] as f32, p[2] as f32])
                        .collect(),
                ),
            )
        }
    }

    /// Writes `Part_%04u.bi4`, appends the PART record to `PartInfo.ibi4` and, when there are
    /// excluded particles, a record to the current `PartOut_%03u.obi4`.
    pub fn write_part(&mut self, part: &PartData, excluded: Option<&Excluded>) -> Result<()> {
        self.write_part_with(part, excluded, &[], false)
    }

    /// [`Self::write_part`] with extra per-particle float arrays after `Rhop` (variable
    /// resolution: `Mass`, `Hvar`; docs/vr.md §5), each with one element per particle, and
    /// the positions in double (`Posd`) when `pos_double` even without SavePosDouble (the
    /// PARTs that get a PartExtra file, as DualSPHysics writes them: a restart point).
    pub fn write_part_with(
        &mut self,
        part: &PartData,
        excluded: Option<&Excluded>,
        extra: &[(&str, &[f32])],
        pos_double: bool,
    ) -> Result<()> {
        let path = self.data_dir.join(part_file_name(part.cpart));
        let n = part.idp.len();
        let fail = |m: String| Error::format(&path, m);
        if part.pos.len() != n || part.vel.len() != n || part.rhop.len() != n {
            return Err(fail(format!(
                "arrays of different lengths: Idp {n}, Pos {}, Vel {}, Rhop {}",
                part.pos.len(),
                part.vel.len(),
                part.rhop.len()
            )));
        }
        if n > u32::MAX as usize {
            return Err(fail(format!("{n} particles: more than Npok (uint) holds")));
        }
        let nbound = self.header.nbound();
        if (n as u64) < nbound {
            return Err(fail(format!(
                "{n} particles, fewer than the {nbound} boundary particles"
            )));
        }
        if let Some(i) = part.idp[..nbound as usize]
            .iter()
            .position(|&id| id as u64 >= nbound)
        {
            return Err(fail(format!(
                "boundary particles must come first: entry {i} has Idp={} but the first {nbound} entries must have Idp < {nbound}",
                part.idp[i]
            )));
        }
        let mut root = self.header.part_root(self.opts.no_rtimes);
        let mut it = self.part_item(part, self.opts.no_rtimes);
        let (pname, pdata) = self.pos_array(part.pos, pos_double);
        it.set_array("Idp", ArrayData::UInt(part.idp.to_vec()))
            .set_array(pname, pdata)
            .set_array("Vel", ArrayData::Float3(part.vel.to_vec()))
            .set_array("Rhop", ArrayData::Float(part.rhop.to_vec()));
        for (name, v) in extra {
            if v.len() != n {
                return Err(fail(format!(
                    "array {name} has {} elements, Npok is {n}",
                    v.len()
                )));
            }
            it.set_array(*name, ArrayData::Float(v.to_vec()));
        }
        root.add_item(it);
        bi4::write_file(&path, PART_CODE, &root)?;
        drop(root);

        let mut rec = self.part_item(part, false);
        rec.hide = true;
        self.info.append(&rec)?;

        if let Some(ex) = excluded
            && !ex.idp.is_empty()
        {
            self.write_excluded(part, ex)?;
        }
        Ok(())
    }

    fn write_excluded(&mut self, part: &PartData, ex: &Excluded) -> Result<()> {
        let k = ex.idp.len();
        if ex.pos.len() != k || ex.vel.len() != k || ex.rhop.len() != k || ex.motive.len() != k {
            return Err(Error::format(
                &self.out.path,
                format!(
                    "excluded particles: arrays of different lengths (Idp {k}, Pos {}, Vel {}, Rhop {}, Motive {})",
                    ex.pos.len(),
                    ex.vel.len(),
                    ex.rhop.len(),
                    ex.motive.len()
                ),
            ));
        }
        if self.out_count >= OUT_BLOCK_MIN && self.out_count + k as u64 > OUT_BLOCK_MAX {
            let block = self.out_block + 1;
            self.out = ListFile::create(
                self.data_dir.join(partout_file_name(block)),
                OUT_CODE,
                &self.header.out_head(block, self.opts.no_rtimes),
            )?;
            self.out_block = block;
            self.out_count = 0;
        }
        let mut it = Item::new(format!("PART_{:04}", part.cpart));
        it.hide = true;
        it.set("Cpart", Value::UInt(part.cpart))
            .set("TimeStep", Value::Double(part.time_step))
            .set("Nout", Value::UInt(k as u32));
        let (pname, pdata) = self.pos_array(ex.pos, false);
        it.set_array("Idp", ArrayData::UInt(ex.idp.to_vec()))
            .set_array(pname, pdata)
            .set_array("Vel", ArrayData::Float3(ex.vel.to_vec()))
            .set_array("Rhop", ArrayData::Float(ex.rhop.to_vec()))
            .set_array("Motive", ArrayData::UChar(ex.motive.to_vec()));
        self.out.append(&it)?;
        self.out_count += k as u64;
        Ok(())
    }
}

// ------------------------------------------------------------------------------------------
// -sv:csv, -sv:vtk
// ------------------------------------------------------------------------------------------

fn check_lengths(
    path: &Path,
    idp: &[u32],
    pos: &[[f64; 3]],
    vel: &[[f32; 3]],
    rhop: &[f32],
) -> Result<()> {
    let n = idp.len();
    if pos.len() != n || vel.len() != n || rhop.len() != n {
        return Err(Error::format(
            path,
            format!(
                "arrays of different lengths: Idp {n}, Pos {}, Vel {}, Rhop {}",
                pos.len(),
                vel.len(),
                rhop.len()
            ),
        ));
    }
    Ok(())
}

/// `PartCsv_%04u.csv` of `-sv:csv` (§5.4): header, one line per particle, reals `%15.7E`
/// (positions as the f32 the solver saves), integers `%u`, Type by Idp (§2.5), every field
/// followed by `sep` (DsphConfig.xml `csvseparator`, normally `;`).
pub fn write_sv_csv(
    path: &Path,
    counts: [u64; 4],
    idp: &[u32],
    pos: &[[f64; 3]],
    vel: &[[f32; 3]],
    rhop: &[f32],
    sep: char,
) -> Result<()> {
    check_lengths(path, idp, pos, vel, rhop)?;
    write_atomic_with(path, |w| {
        let head = [
            "Pos.x [m]",
            "Pos.y [m]",
            "Pos.z [m]",
            "Idp",
            "Vel.x [m/s]",
            "Vel.y [m/s]",
            "Vel.z [m/s]",
            "Rho [kg/m^3]",
            "Type",
        ];
        let mut line = String::with_capacity(160);
        for h in head {
            line.push_str(h);
            line.push(sep);
        }
        line.push('\n');
        w.write_all(line.as_bytes())?;
        for i in 0..idp.len() {
            line.clear();
            for c in pos[i] {
                line.push_str(&fmt_e15_7(c as f32 as f64));
                line.push(sep);
            }
            line.push_str(&idp[i].to_string());
            line.push(sep);
            for c in vel[i] {
                line.push_str(&fmt_e15_7(c as f64));
                line.push(sep);
            }
            line.push_str(&fmt_e15_7(rhop[i] as f64));
            line.push(sep);
            line.push_str(&(kind_of_idp(idp[i], counts) as u8).to_string());
            line.push(sep);
            line.push('\n');
            w.write_all(line.as_bytes())?;
        }
        Ok(())
    })
}

/// `PartVtk_%04u.vtk` of `-sv:vtk` (§5.4, §5.6): `SCALARS Idp int`, then `Vel` (float ×3),
/// `Rho` (float) and `Type` (short) in `FIELD FieldData 3`.
pub fn write_sv_vtk(
    path: &Path,
    counts: [u64; 4],
    idp: &[u32],
    pos: &[[f64; 3]],
    vel: &[[f32; 3]],
    rhop: &[f32],
) -> Result<()> {
    check_lengths(path, idp, pos, vel, rhop)?;
    let id: Vec<i32> = idp.iter().map(|&i| i as i32).collect();
    let ty: Vec<i16> = idp.iter().map(|&i| kind_of_idp(i, counts) as i16).collect();
    vtk_legacy::write(
        path,
        pos,
        &[
            Field {
                name: "Idp",
                data: FieldData::I32(&id),
            },
            Field {
                name: "Vel",
                data: FieldData::F32x3(vel),
            },
            Field {
                name: "Rho",
                data: FieldData::F32(rhop),
            },
            Field {
                name: "Type",
                data: FieldData::I16(&ty),
            },
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generator::BlockKind;

    fn header() -> RunHeader {
        RunHeader {
            case_name: "Tank".into(),
            app_name: "surge test".into(),
            run_code: "abcd1234".into(),
            date: "01-02-2026 03:04:05".into(),
            data2d: true,
            data2d_posy: 0.0,
            counts: [2, 0, 0, 3],
            case_pos_min: [0.0; 3],
            case_pos_max: [1.0, 0.0, 1.0],
            map_pos_min: [-0.01, -0.01, -0.01],
            map_pos_max: [1.01, 0.01, 1.5],
            peri_mode: 0,
            peri_inc: [[0.0; 3]; 3],
            blocks: vec![
                MkBlockInfo {
                    kind: BlockKind::Fixed,
                    mk: 10,
                    mkrel: 0,
                    begin: 0,
                    count: 2,
                    refmotion: None,
                },
                MkBlockInfo {
                    kind: BlockKind::Fluid,
                    mk: 1,
                    mkrel: 0,
                    begin: 2,
                    count: 3,
                    refmotion: None,
                },
            ],
            visco_type: 1,
            visco_value: 0.01,
            visco_bound_factor: 1.0,
            dp: 0.01,
            h: 0.014142135,
            b: 1115537.1,
            gamma: 7.0,
            rhop0: 1000.0,
            massbound: 0.1,
            massfluid: 0.1,
            gravity: [0.0, 0.0, -9.81],
            first_part: 0,
            rhop_limits: Some((700.0, 1300.0)),
            save_pos_double: false,
            symplectic: false,
        }
    }

    fn names(it: &Item) -> Vec<&str> {
        it.values.iter().map(|(n, _)| n.as_str()).collect()
    }

    #[test]
    fn masked_and_real_roots() {
        let h = header();
        let m = h.part_root(true);
        assert_eq!(m.get_text("RunCode").unwrap(), "00000000");
        assert_eq!(m.get_text("Date").unwrap(), "???");
        let r = h.part_root(false);
        assert_eq!(r.get_text("RunCode").unwrap(), "abcd1234");
        assert_eq!(names(&m), names(&r));
        assert_eq!(m.values.len(), 33);
        assert_eq!(r.get_f64("H").unwrap(), 0.014142135f32 as f64);
    }

    #[test]
    fn writer_files_and_partout_blocks() {
        let d = tempfile::tempdir().unwrap();
        let data = d.path().join("data");
        let mut w = PartWriter::create(&data, header()).unwrap();
        for f in ["Part_Head.ibi4", "PartInfo.ibi4", "PartOut_000.obi4"] {
            assert!(data.join(f).is_file(), "{f}");
        }
        let idp = [1u32, 0, 4, 2, 3];
        let pos = [
            [0.0; 3],
            [0.5, 0.0, 0.0],
            [0.1, 0.0, 0.1],
            [0.2, 0.0, 0.2],
            [0.3, 0.0, 0.3],
        ];
        let vel = [[0.0f32; 3]; 5];
        let rhop = [1000.0f32; 5];
        let p = PartData {
            cpart: 0,
            idp: &idp,
            pos: &pos,
            vel: &vel,
            rhop: &rhop,
            ..PartData::default()
        };
        w.write_part(&p, None).unwrap();
        let ex = Excluded {
            idp: &[4],
            pos: &[[2.0, 0.0, 0.0]],
            vel: &[[1.0, 0.0, 0.0]],
            rhop: &[1000.0],
            motive: &[1],
        };
        let p1 = PartData {
            cpart: 1,
            idp: &idp[..4],
            pos: &pos[..4],
            vel: &vel[..4],
            rhop: &rhop[..4],
            nout: 1,
            ..p
        };
        w.write_part(&p1, Some(&ex)).unwrap();
        let info = bi4::read_list(&data.join("PartInfo.ibi4"), INFO_CODE).unwrap();
        assert_eq!(info.len(), 3);
        assert!(info[2].hide && info[2].arrays.is_empty());
        let out = bi4::read_list(&data.join("PartOut_000.obi4"), OUT_CODE).unwrap();
        assert_eq!(out.len(), 2);
        assert_eq!(out[1].name, "PART_0001");
        assert_eq!(out[1].get_u32("Nout").unwrap(), 1);
        // Boundary particles must come first.
        let bad = [2u32, 0, 1, 3, 4];
        let e = w
            .write_part(
                &PartData {
                    cpart: 2,
                    idp: &bad,
                    ..p
                },
                None,
            )
            .unwrap_err();
        assert!(
            e.to_string().contains("boundary particles must come first"),
            "{e}"
        );
        // Block rule: ≥ 500,000 held and the next PART beyond 2,500,000 → new block file.
        w.out_count = 500_000;
        w.write_part(&PartData { cpart: 3, ..p1 }, Some(&ex))
            .unwrap();
        assert_eq!(w.out_block(), 0);
        w.out_count = 2_500_000;
        w.write_part(&PartData { cpart: 4, ..p1 }, Some(&ex))
            .unwrap();
        assert_eq!(w.out_block(), 1);
        let b1 = bi4::read_list(&data.join("PartOut_001.obi4"), OUT_CODE).unwrap();
        assert_eq!(b1[0].get_u32("Block").unwrap(), 1);
        assert_eq!(b1[1].name, "PART_0004");
        // No temporaries left behind.
        for e in std::fs::read_dir(&data).unwrap() {
            let n = e.unwrap().file_name().to_string_lossy().into_owned();
            assert!(!n.starts_with('.'), "{n}");
        }
    }

    #[test]
    fn interrupted_append_tail_is_removed() {
        let d = tempfile::tempdir().unwrap();
        let data = d.path().join("data");
        let mut w = PartWriter::create(&data, header()).unwrap();
        let path = data.join("PartInfo.ibi4");
        // Simulate the tail of a write cut short.
        let mut f = OpenOptions::new().append(true).open(&path).unwrap();
        f.write_all(&[1, 2, 3]).unwrap();
        drop(f);
        let idp = [0u32, 1];
        let pos = [[0.0; 3]; 2];
        let vel = [[0.0f32; 3]; 2];
        let rhop = [1000.0f32; 2];
        w.write_part(
            &PartData {
                idp: &idp,
                pos: &pos,
                vel: &vel,
                rhop: &rhop,
                ..PartData::default()
            },
            None,
        )
        .unwrap();
        assert_eq!(bi4::read_list(&path, INFO_CODE).unwrap().len(), 2);
    }

    #[test]
    fn sv_csv_format() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("PartCsv_0000.csv");
        write_sv_csv(
            &p,
            [1, 0, 0, 1],
            &[0, 1],
            &[[0.0, 0.0, 0.0], [0.1, 0.0, 2.5]],
            &[[0.0; 3], [1.0, 0.0, -0.5]],
            &[1000.0, 1001.5],
            ';',
        )
        .unwrap();
        let t = std::fs::read_to_string(&p).unwrap();
        let l: Vec<&str> = t.lines().collect();
        assert_eq!(
            l[0],
            "Pos.x [m];Pos.y [m];Pos.z [m];Idp;Vel.x [m/s];Vel.y [m/s];Vel.z [m/s];Rho [kg/m^3];Type;"
        );
        assert_eq!(
            l[2],
            "  1.0000000E-01;  0.0000000E+00;  2.5000000E+00;1;  1.0000000E+00;  0.0000000E+00; -5.0000000E-01;  1.0015000E+03;3;"
        );
        assert!(l[1].ends_with(";0;"));
        assert!(write_sv_csv(&p, [1, 0, 0, 1], &[0], &[], &[], &[], ';').is_err());
    }

    #[test]
    fn sv_vtk_layout() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("PartVtk_0000.vtk");
        write_sv_vtk(
            &p,
            [1, 0, 0, 1],
            &[0, 1],
            &[[0.0; 3], [1.0; 3]],
            &[[0.0; 3], [1.0, 2.0, 3.0]],
            &[1000.0, 1001.0],
        )
        .unwrap();
        let r = vtk_legacy::read(&p).unwrap();
        let idp = r.field("Idp").unwrap();
        assert_eq!(idp.vtk_type, "int");
        assert_eq!(r.field("Type").unwrap().vtk_type, "short");
        assert_eq!(r.field("Type").unwrap().values, vec![0.0, 3.0]);
        assert_eq!(r.field("Rho").unwrap().values, vec![1000.0, 1001.0]);
        assert_eq!(r.field("Vel").unwrap().components, 3);
        let b = std::fs::read(&p).unwrap();
        let s = String::from_utf8_lossy(&b);
        assert!(s.contains("SCALARS Idp int\nLOOKUP_TABLE default\n"));
        assert!(s.contains("FIELD FieldData 3\nVel 3 2 float\n"));
    }
}
