//! What the solver loads: `<casepath>.xml` (`<execution>`: particle blocks, constants,
//! parameters) and `<casepath>.bi4` (initial particles), or a restart PART (`-partbegin`), with
//! the consistency checks of DualSPHysics 5.4 (format spec §3.4–3.8, §4), and the domain limits
//! of formulation spec §8.1.
//!
//! Every error names the file (and, for the XML, the element with its line) and says what was
//! expected. The particles of a [`LoadedCase`] are always in Idp order (boundary particles, whose
//! ids are below CaseNbound, therefore come first).
use crate::case::expr::{parse_bool, parse_number};
use crate::case::parameters::{DomainLimit, Parameters, SimulationDomain};
use crate::case::xml::{Document, Element};
use crate::error::{Error, Location, Result};
use crate::generator::BlockKind;
use crate::io::bi4::{self, ArrayData, Item, LookupError};
use crate::io::case_bi4::CaseBi4;
use std::path::{Path, PathBuf};

/// Border added around the particle box on non-periodic axes, in units of h (`BORDER_MAP`).
pub const BORDER_MAP: f64 = 0.05;
/// `PeriMode` value of files that do not know the periodic mode (GenCase's Case.bi4).
pub const PERI_UNKNOWN: i32 = 96;
/// `FmtVersion` of `Part_Head.ibi4`.
pub const HEAD_FMT_VERSION: u32 = 180324;

/// One block of particles (`<fixed>`, `<moving>`, `<floating>`, `<fluid>` of `<particles>`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MkBlockInfo {
    pub kind: BlockKind,
    /// Absolute mk (mkrel + mkboundfirst for boundaries, mkrel + mkfluidfirst for fluid; 16-bit).
    pub mk: u16,
    /// mkbound (boundaries) or mkfluid (fluid), as in the XML.
    pub mkrel: u16,
    /// First Idp of the block.
    pub begin: u32,
    pub count: u32,
    /// Moving blocks: the `refmotion` attribute (index of the `<motion>` object driving it).
    pub refmotion: Option<u32>,
}

impl MkBlockInfo {
    /// One past the last Idp of the block.
    pub fn end(&self) -> u32 {
        self.begin + self.count
    }
    /// Name used in `Part_Head.ibi4` (`Fixed`, `Moving`, `Floating`, `Fluid`).
    pub fn type_name(&self) -> &'static str {
        kind_name(self.kind)
    }
}

/// Name of a block kind as stored in `Part_Head.ibi4`.
pub fn kind_name(k: BlockKind) -> &'static str {
    match k {
        BlockKind::Fixed => "Fixed",
        BlockKind::Moving => "Moving",
        BlockKind::Floating => "Floating",
        BlockKind::Fluid => "Fluid",
    }
}

/// Data of a `<floating>` block (§3.4): the same type the generator writes.
pub use crate::case::floatings::FloatingBody as FloatingInfo;

/// `<execution><constants>` as the solver keeps them (§3.5): h, b, gamma, rhop0, the masses,
/// gravity and cflnumber as f32, dp as f64. The `*64` fields hold the exact doubles read from
/// the XML.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverConstants {
    pub data2d: bool,
    /// y of the 2D plane (0 in 3D), exact double from the XML.
    pub data2d_posy: f64,
    pub gravity: [f32; 3],
    pub cflnumber: f32,
    pub gamma: f32,
    pub rhop0: f32,
    pub dp: f64,
    pub h: f32,
    pub b: f32,
    pub massbound: f32,
    pub massfluid: f32,
    /// `<eps>` (optional; unused by the solver).
    pub eps: Option<f64>,
    pub gravity64: [f64; 3],
    pub cflnumber64: f64,
    pub gamma64: f64,
    pub rhop064: f64,
    pub h64: f64,
    pub b64: f64,
    pub massbound64: f64,
    pub massfluid64: f64,
    /// Speed of sound `sqrt(gamma·b/rhop0)` computed in double from the f32 constants (this is
    /// the value DualSPHysics prints as `Cs0=`, e.g. 88.14487860902641 for dp 0.02 Val2D).
    pub cs0_64: f64,
    /// `cs0_64` rounded to f32.
    pub cs0: f32,
}

impl SolverConstants {
    /// Builds the f32 view and cs0 from exact doubles.
    #[allow(clippy::too_many_arguments)]
    pub fn from_f64(
        data2d: bool,
        data2d_posy: f64,
        gravity: [f64; 3],
        cflnumber: f64,
        gamma: f64,
        rhop0: f64,
        eps: Option<f64>,
        dp: f64,
        h: f64,
        b: f64,
        massbound: f64,
        massfluid: f64,
    ) -> Self {
        let (gamma32, b32, rhop032) = (gamma as f32, b as f32, rhop0 as f32);
        let cs0_64 = (gamma32 as f64 * b32 as f64 / rhop032 as f64).sqrt();
        SolverConstants {
            data2d,
            data2d_posy: if data2d { data2d_posy } else { 0.0 },
            gravity: gravity.map(|g| g as f32),
            cflnumber: cflnumber as f32,
            gamma: gamma32,
            rhop0: rhop032,
            dp,
            h: h as f32,
            b: b32,
            massbound: massbound as f32,
            massfluid: massfluid as f32,
            eps,
            gravity64: gravity,
            cflnumber64: cflnumber,
            gamma64: gamma,
            rhop064: rhop0,
            h64: h,
            b64: b,
            massbound64: massbound,
            massfluid64: massfluid,
            cs0_64,
            cs0: cs0_64 as f32,
        }
    }
}

/// What a restart (`-partbegin`) read from the earlier run.
#[derive(Debug, Clone, PartialEq)]
pub struct RestartInfo {
    /// PART number N that was loaded.
    pub part: u32,
    /// `TimeStep` of that PART [s].
    pub time_step: f64,
    /// `Step` of that PART.
    pub step: u32,
    /// `PeriMode` of the file.
    pub peri_mode: i32,
    /// `PeriXinc`, `PeriYinc`, `PeriZinc` of the file.
    pub peri_inc: [[f64; 3]; 3],
    /// The file held `Pos` (f32) rather than `Posd`: "Restarting from single precision data
    /// generates some minor differences".
    pub single_precision: bool,
    /// `DemDtForce` when present.
    pub dem_dt_force: Option<f64>,
    /// `NpTotal` when present.
    pub np_total: Option<u64>,
    /// `FirstPart` of the earlier run's `Part_Head.ibi4`.
    pub head_first_part: u32,
}

/// A case ready for the solver.
#[derive(Debug, Clone)]
pub struct LoadedCase {
    pub case_name: String,
    /// Folder of the case files (files named by the XML are relative to it).
    pub dir: PathBuf,
    pub xml: Document,
    pub blocks: Vec<MkBlockInfo>,
    pub mkboundfirst: u16,
    pub mkfluidfirst: u16,
    pub constants: SolverConstants,
    pub parameters: Parameters,
    /// Fixed, moving, floating, fluid particles of the case.
    pub counts: [u64; 4],
    pub case_pos_min: [f64; 3],
    pub case_pos_max: [f64; 3],
    /// Particles in Idp order.
    pub idp: Vec<u32>,
    pub pos: Vec<[f64; 3]>,
    pub vel: Vec<[f32; 3]>,
    pub rhop: Vec<f32>,
    /// Start time: 0, or the restart PART's TimeStep (when F ≠ 0).
    pub time: f64,
    /// Number of the first PART this run writes (0, or F of `-partbegin:N:F`).
    pub first_part: u32,
    /// Domain stored in the loaded file (a restart PART, or a Case.bi4 whose MapPosMin differs
    /// from MapPosMax); `None` when it must be computed with [`domain_limits`].
    pub map_pos: Option<([f64; 3], [f64; 3])>,
    /// `SymplecticDtPre` of the restart PART.
    pub symplectic_dt_pre: Option<f64>,
    /// mDBC normals, one per boundary particle, by Idp: the Case.bi4 `BoundNor` (particle to
    /// wall; the solver doubles them at start), or on a restart the `Normals` of
    /// `PartExtra_%04u.bi4` (already particle to ghost node, used as they are).
    pub bound_nor: Option<Vec<[f32; 3]>>,
    /// Floating bodies, in block order.
    pub floatings: Vec<FloatingInfo>,
    /// Restart details (`None` for a run from Case.bi4).
    pub restart: Option<RestartInfo>,
    /// Warnings for the log (deprecated or unknown parameters, single-precision restart, …).
    pub warnings: Vec<String>,
}

impl LoadedCase {
    /// The solver's physical constants of the case.
    pub fn physical(&self) -> crate::sph::sim::Physical {
        let c = &self.constants;
        crate::sph::sim::Physical {
            two_d: c.data2d,
            h: c.h,
            b: c.b,
            gamma: c.gamma,
            rhop0: c.rhop0,
            cs0: c.cs0_64 as f32,
            massbound: c.massbound,
            massfluid: c.massfluid,
            gravity: c.gravity,
            dp: c.dp,
        }
    }

    /// The mDBC ghost vectors by Idp (src/sph/mdbc.rs): the Case.bi4 `BoundNor` doubled
    /// (particle → boundary surface → ghost node, as DualSPHysics does at start), or on a
    /// restart the `PartExtra` normals as they are. An error when the case has no valid
    /// normals (e.g. `-mdbc` on a case generated without `<normals>`).
    pub fn mdbc_ghosts(&self) -> Result<Vec<[f32; 3]>> {
        let nor = self
            .bound_nor
            .as_ref()
            .filter(|n| n.iter().any(|v| *v != [0.0; 3]))
            .ok_or_else(|| {
                Error::format(
                    self.dir.join(format!("{}.bi4", self.case_name)),
                    "no valid normal vectors for using mDBC (Boundary=2 / -mdbc): generate the case with <normals> (its BoundNor array is missing or all zero)",
                )
            })?;
        Ok(if self.restart.is_some() {
            nor.clone()
        } else {
            crate::sph::sim::mdbc::ghost_vectors(nor)
        })
    }

    /// Moves the loaded particles into the solver's store (boundaries first, as in the file).
    pub fn take_particles(&mut self) -> Result<crate::sph::particles::Particles> {
        use crate::sph::particles::{FLUID, Particles};
        let kind: Vec<u8> = self.idp.iter().map(|&i| self.kind_of(i) as u8).collect();
        let npb = kind.iter().filter(|&&k| k != FLUID).count();
        if kind[..npb].contains(&FLUID) {
            return Err(Error::Generation(
                "internal error: the loaded particles do not have the boundaries first".into(),
            ));
        }
        Ok(Particles {
            idp: std::mem::take(&mut self.idp),
            kind,
            pos: std::mem::take(&mut self.pos),
            vel: std::mem::take(&mut self.vel),
            rhop: std::mem::take(&mut self.rhop),
            npb,
            ..Particles::default()
        })
    }

    /// Total particles of the case (CaseNp).
    pub fn np(&self) -> u64 {
        self.counts.iter().sum()
    }
    /// Fixed + moving + floating (CaseNbound).
    pub fn nbound(&self) -> u64 {
        self.counts[0] + self.counts[1] + self.counts[2]
    }
    /// Fixed + moving (CaseNpb).
    pub fn npb(&self) -> u64 {
        self.counts[0] + self.counts[1]
    }
    /// Particle type from the Idp thresholds (§2.5).
    pub fn kind_of(&self, idp: u32) -> BlockKind {
        kind_of_idp(idp, self.counts)
    }
    /// Absolute mk of a particle (None for ids beyond the blocks, created by inlets).
    pub fn mk_of(&self, idp: u32) -> Option<u16> {
        let i = self.blocks.partition_point(|b| b.end() <= idp);
        self.blocks.get(i).map(|b| b.mk)
    }
    /// Periodic axes enabled by the parameters (x, y, z).
    pub fn periodic_axes(&self) -> [bool; 3] {
        self.parameters.periodic.map(|p| p.is_some())
    }
    /// `PeriMode` of the XML: 1 x, 2 y, 4 z, summed.
    pub fn peri_mode(&self) -> i32 {
        peri_mode(self.periodic_axes())
    }
    /// The real domain: the loaded file's limits when it had them, otherwise §8.1.
    pub fn map_limits(&self) -> Result<([f64; 3], [f64; 3])> {
        if let Some(m) = self.map_pos {
            return Ok(m);
        }
        domain_limits(
            self.case_pos_min,
            self.case_pos_max,
            self.constants.h,
            self.constants.dp,
            self.constants.data2d,
            self.periodic_axes(),
            &self.parameters.simulation_domain,
        )
        .map_err(|m| Error::case(&self.simulationdomain_loc(), m))
    }
    /// Initial dt: `DtIni` or `h/Cs0` (double, from the f32 h).
    pub fn dt_ini(&self) -> f64 {
        if self.parameters.dt_ini > 0.0 {
            self.parameters.dt_ini
        } else {
            self.constants.h as f64 / self.constants.cs0_64
        }
    }
    /// Minimum dt: `DtMin` or `CoefDtMin·h/Cs0` (CoefDtMin is a float).
    pub fn dt_min(&self) -> f64 {
        if self.parameters.dt_min > 0.0 {
            self.parameters.dt_min
        } else {
            (self.parameters.coef_dt_min as f32) as f64 * self.constants.h as f64
                / self.constants.cs0_64
        }
    }
    /// Where `<simulationdomain>` (or `<parameters>`) is, for error messages.
    fn simulationdomain_loc(&self) -> Location {
        let exe = self.xml.root.child("execution");
        let par = exe.and_then(|e| e.child("parameters"));
        let dom = par.and_then(|p| p.child("simulationdomain"));
        dom.or(par)
            .or(exe)
            .map(|e| e.loc.clone())
            .unwrap_or_else(|| self.xml.root.loc.clone())
    }
}

/// Particle type from the Idp thresholds of the counts (fixed, moving, floating, fluid).
pub fn kind_of_idp(idp: u32, counts: [u64; 4]) -> BlockKind {
    let i = idp as u64;
    if i < counts[0] {
        BlockKind::Fixed
    } else if i < counts[0] + counts[1] {
        BlockKind::Moving
    } else if i < counts[0] + counts[1] + counts[2] {
        BlockKind::Floating
    } else {
        BlockKind::Fluid
    }
}

/// `PeriMode` of a set of periodic axes (0 none, 1 x, 2 y, 4 z, summed).
pub fn peri_mode(periodic: [bool; 3]) -> i32 {
    (periodic[0] as i32) | (periodic[1] as i32) << 1 | (periodic[2] as i32) << 2
}

/// Domain limits of formulation spec §8.1: the particle box bordered by 0.05·h (h as f32,
/// widened) on every axis — the y axis too in 2D — or by dp/2 on a periodic axis, then
/// `<simulationdomain>` on the non-periodic axes (y ignored in 2D). The result must contain the
/// particle box. The error is a plain message (the caller adds the location).
pub fn domain_limits(
    case_pos_min: [f64; 3],
    case_pos_max: [f64; 3],
    h: f32,
    dp: f64,
    data2d: bool,
    periodic: [bool; 3],
    dom: &SimulationDomain,
) -> std::result::Result<([f64; 3], [f64; 3]), String> {
    let border = h as f64 * BORDER_MAP;
    let mut min = [0.0; 3];
    let mut max = [0.0; 3];
    for a in 0..3 {
        let b = if periodic[a] { dp / 2.0 } else { border };
        min[a] = case_pos_min[a] - b;
        max[a] = case_pos_max[a] + b;
    }
    let dif = [max[0] - min[0], max[1] - min[1], max[2] - min[2]];
    const AXES: [&str; 3] = ["x", "y", "z"];
    for a in 0..3 {
        if periodic[a] || (data2d && a == 1) {
            continue;
        }
        min[a] = match dom.posmin[a] {
            DomainLimit::Default => min[a],
            DomainLimit::Offset(v) => min[a] + v,
            DomainLimit::Percent(p) => min[a] + dif[a] * p / 100.0,
            DomainLimit::Fixed(v) => v,
        };
        max[a] = match dom.posmax[a] {
            DomainLimit::Default => max[a],
            DomainLimit::Offset(v) => max[a] + v,
            DomainLimit::Percent(p) => max[a] + dif[a] * p / 100.0,
            DomainLimit::Fixed(v) => v,
        };
        if min[a] > case_pos_min[a] || max[a] < case_pos_max[a] {
            return Err(format!(
                "the simulation domain {} = [{}, {}] does not contain the particles ({} = [{}, {}])",
                AXES[a], min[a], max[a], AXES[a], case_pos_min[a], case_pos_max[a]
            ));
        }
    }
    Ok((min, max))
}

// ------------------------------------------------------------------------------------------
// Paths
// ------------------------------------------------------------------------------------------

/// `(dir, case name, xml path, bi4 path)` of a case path given as DualSPHysics takes it
/// (`dir/CaseName`, a trailing `.xml` is accepted).
pub fn case_paths(casepath: &Path) -> (PathBuf, String, PathBuf, PathBuf) {
    let s = casepath.to_string_lossy();
    let stem = s.strip_suffix(".xml").unwrap_or(&s).to_string();
    let stem = PathBuf::from(stem);
    let dir = match stem.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = stem
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut xml = stem.clone().into_os_string();
    xml.push(".xml");
    let mut bi4 = stem.into_os_string();
    bi4.push(".bi4");
    (dir, name, PathBuf::from(xml), PathBuf::from(bi4))
}

/// File name of a PART (`Part_%04u.bi4`).
pub fn part_file_name(part: u32) -> String {
    format!("Part_{part:04}.bi4")
}

// ------------------------------------------------------------------------------------------
// XML: <execution>
// ------------------------------------------------------------------------------------------

/// The parts of `<execution>` the solver reads.
#[derive(Debug, Clone)]
pub struct ExecutionXml {
    pub blocks: Vec<MkBlockInfo>,
    pub mkboundfirst: u16,
    pub mkfluidfirst: u16,
    pub floatings: Vec<FloatingInfo>,
    pub constants: SolverConstants,
    pub parameters: Parameters,
    pub warnings: Vec<String>,
}

impl ExecutionXml {
    pub fn counts(&self) -> [u64; 4] {
        let mut c = [0u64; 4];
        for b in &self.blocks {
            c[b.kind as usize] += b.count as u64;
        }
        c
    }
}

fn attr_req<'a>(el: &'a Element, name: &str) -> Result<&'a str> {
    el.attr(name).ok_or_else(|| {
        Error::case(
            &el.loc,
            format!("<{}> needs the attribute '{name}'", el.name),
        )
    })
}

/// An unsigned integer as JXml reads it: optional sign, digits, an optional fractional part of
/// zeros; negatives rejected.
fn parse_uint(raw: &str) -> Option<u64> {
    let t = raw.trim();
    let t = t.strip_prefix('+').unwrap_or(t);
    let (int, frac) = match t.split_once('.') {
        Some((i, f)) => (i, f),
        None => (t, ""),
    };
    if int.is_empty()
        || !int.bytes().all(|b| b.is_ascii_digit())
        || !frac.bytes().all(|b| b == b'0')
    {
        return None;
    }
    int.parse().ok()
}

fn attr_uint(el: &Element, name: &str, max: u64) -> Result<u64> {
    let raw = attr_req(el, name)?;
    match parse_uint(raw) {
        Some(v) if v <= max => Ok(v),
        Some(v) => Err(Error::case(
            &el.loc,
            format!(
                "attribute '{name}' of <{}>: {v} is out of range (at most {max})",
                el.name
            ),
        )),
        None => Err(Error::case(
            &el.loc,
            format!(
                "attribute '{name}' of <{}>: expected an unsigned integer, found '{raw}'",
                el.name
            ),
        )),
    }
}

fn attr_real(el: &Element, name: &str) -> Result<f64> {
    let raw = attr_req(el, name)?;
    parse_number(raw).ok_or_else(|| {
        Error::case(
            &el.loc,
            format!(
                "attribute '{name}' of <{}>: expected a real number, found '{raw}'",
                el.name
            ),
        )
    })
}

fn attr_real_or(el: &Element, name: &str, def: f64) -> Result<f64> {
    if el.has_attr(name) {
        attr_real(el, name)
    } else {
        Ok(def)
    }
}

fn attr_bool(el: &Element, name: &str) -> Result<bool> {
    let raw = attr_req(el, name)?;
    parse_bool(raw).ok_or_else(|| {
        Error::case(
            &el.loc,
            format!(
                "attribute '{name}' of <{}>: expected true/false or 1/0, found '{raw}'",
                el.name
            ),
        )
    })
}

fn xyz(el: &Element) -> Result<[f64; 3]> {
    Ok([
        attr_real(el, "x")?,
        attr_real(el, "y")?,
        attr_real(el, "z")?,
    ])
}

fn child_req<'a>(el: &'a Element, name: &str, what: &str) -> Result<&'a Element> {
    el.child(name).ok_or_else(|| {
        Error::case(
            &el.loc,
            format!("missing required element <{name}> ({what})"),
        )
    })
}

fn value_of(parent: &Element, name: &str, what: &str) -> Result<f64> {
    attr_real(child_req(parent, name, what)?, "value")
}

/// `<particles>`: blocks in order, mk offsets and floating-body data.
#[derive(Debug, Clone, PartialEq)]
pub struct ParticlesXml {
    pub blocks: Vec<MkBlockInfo>,
    pub mkboundfirst: u16,
    pub mkfluidfirst: u16,
    pub floatings: Vec<FloatingInfo>,
}

/// Parses `<particles>` (§3.4) with the solver's checks.
pub fn parse_particles(el: &Element) -> Result<ParticlesXml> {
    let np = attr_uint(el, "np", u64::MAX)?;
    let nb = attr_uint(el, "nb", u64::MAX)?;
    let nbf = attr_uint(el, "nbf", u64::MAX)?;
    let mkboundfirst = attr_uint(el, "mkboundfirst", 65535)? as u16;
    let mkfluidfirst = attr_uint(el, "mkfluidfirst", 65535)? as u16;
    let mut blocks: Vec<MkBlockInfo> = Vec::new();
    let mut floatings = Vec::new();
    let mut next_begin: u64 = 0;
    for c in el.elements() {
        c.mark_used();
        let kind = match c.name.as_str() {
            "fixed" => BlockKind::Fixed,
            "moving" => BlockKind::Moving,
            "floating" => BlockKind::Floating,
            "fluid" => BlockKind::Fluid,
            "properties" => {
                c.mark_all_used();
                continue;
            }
            other => {
                return Err(Error::case(
                    &c.loc,
                    format!(
                        "unexpected element <{other}> in <particles> (expected fixed, moving, floating, fluid or properties)"
                    ),
                ));
            }
        };
        let relname = if kind == BlockKind::Fluid {
            "mkfluid"
        } else {
            "mkbound"
        };
        let mkrel = attr_uint(c, relname, 65535)? as u16;
        let begin = attr_uint(c, "begin", u32::MAX as u64)?;
        let count = attr_uint(c, "count", u32::MAX as u64)?;
        c.attr("mk");
        c.attr("property");
        let first = if kind == BlockKind::Fluid {
            mkfluidfirst
        } else {
            mkboundfirst
        };
        let mk = mkrel.wrapping_add(first);
        if let Some(prev) = blocks.last()
            && kind < prev.kind
        {
            return Err(Error::case(
                &c.loc,
                format!(
                    "block <{}> after a <{}> block: blocks must be in the order fixed, moving, floating, fluid",
                    c.name,
                    prev.kind.xml_name()
                ),
            ));
        }
        if count == 0 {
            return Err(Error::case(
                &c.loc,
                format!("block <{}> mk={mk} has count=0 (must be > 0)", c.name),
            ));
        }
        if begin != next_begin {
            return Err(Error::case(
                &c.loc,
                format!(
                    "begin of new particles block is invalid: begin={begin}, expected {next_begin} (the previous block's begin + count)"
                ),
            ));
        }
        next_begin = begin + count;
        if next_begin > u32::MAX as u64 {
            return Err(Error::case(
                &c.loc,
                format!("block ends at id {next_begin}: more particles than 32-bit ids allow"),
            ));
        }
        let is_fluid = kind == BlockKind::Fluid;
        if let Some(d) = blocks
            .iter()
            .find(|b| (b.kind == BlockKind::Fluid) == is_fluid && b.mkrel == mkrel)
        {
            return Err(Error::case(
                &c.loc,
                format!(
                    "{relname}={mkrel} is repeated (already used by the <{}> block starting at id {})",
                    d.kind.xml_name(),
                    d.begin
                ),
            ));
        }
        if let Some(d) = blocks.iter().find(|b| b.mk == mk) {
            return Err(Error::case(
                &c.loc,
                format!(
                    "mk={mk} is repeated (already used by the <{}> block starting at id {})",
                    d.kind.xml_name(),
                    d.begin
                ),
            ));
        }
        let refmotion = if kind == BlockKind::Moving {
            Some(attr_uint(c, "refmotion", u32::MAX as u64)? as u32)
        } else {
            None
        };
        if kind == BlockKind::Floating {
            floatings.push(parse_floating(c, mk, mkrel, begin as u32, count as u32)?);
        }
        blocks.push(MkBlockInfo {
            kind,
            mk,
            mkrel,
            begin: begin as u32,
            count: count as u32,
            refmotion,
        });
    }
    let sum = |k: &[BlockKind]| -> u64 {
        blocks
            .iter()
            .filter(|b| k.contains(&b.kind))
            .map(|b| b.count as u64)
            .sum()
    };
    let total = sum(&[
        BlockKind::Fixed,
        BlockKind::Moving,
        BlockKind::Floating,
        BlockKind::Fluid,
    ]);
    let bound = sum(&[BlockKind::Fixed, BlockKind::Moving, BlockKind::Floating]);
    let fixed = sum(&[BlockKind::Fixed]);
    if np != total || nb != bound || nbf != fixed {
        return Err(Error::case(
            &el.loc,
            format!(
                "the amount of particles does not match the header: np={np} nb={nb} nbf={nbf}, but the blocks hold {total} particles, {bound} boundary and {fixed} fixed"
            ),
        ));
    }
    if total == 0 {
        return Err(Error::case(&el.loc, "the case has no particles"));
    }
    Ok(ParticlesXml {
        blocks,
        mkboundfirst,
        mkfluidfirst,
        floatings,
    })
}

fn parse_floating(
    c: &Element,
    mk: u16,
    mkbound: u16,
    begin: u32,
    count: u32,
) -> Result<FloatingInfo> {
    let what = "data of a floating body";
    let massbody = value_of(c, "massbody", what)?;
    let masspart = value_of(c, "masspart", what)?;
    let center = xyz(child_req(c, "center", what)?)?;
    let iel = child_req(c, "inertia", what)?;
    let mut inertia = [[0.0; 3]; 3];
    if iel.has_attr("x") || iel.has_attr("y") || iel.has_attr("z") {
        let d = xyz(iel)?;
        for a in 0..3 {
            inertia[a][a] = d[a];
        }
    } else {
        // v11..v33 on <values> children or on the element itself.
        let mut seen = [[false; 3]; 3];
        let sources: Vec<&Element> = std::iter::once(iel)
            .chain(iel.children_named("values"))
            .collect();
        for s in sources {
            for (r, row) in inertia.iter_mut().enumerate() {
                for (k, v) in row.iter_mut().enumerate() {
                    let name = format!("v{}{}", r + 1, k + 1);
                    if s.has_attr(&name) {
                        *v = attr_real(s, &name)?;
                        seen[r][k] = true;
                    }
                }
            }
        }
        if seen.iter().flatten().any(|s| !s) {
            return Err(Error::case(
                &iel.loc,
                "<inertia> needs x,y,z or the nine values v11..v33",
            ));
        }
    }
    let dof = |names: [&str; 2]| -> Result<[bool; 3]> {
        let el = names.iter().find_map(|n| c.child(n));
        match el {
            None => Ok([true; 3]),
            Some(e) => {
                let mut r = [true; 3];
                for (a, axis) in ["x", "y", "z"].iter().enumerate() {
                    if e.has_attr(axis) {
                        r[a] = attr_real(e, axis)? != 0.0;
                    }
                }
                Ok(r)
            }
        }
    };
    let vec3 = |names: [&str; 2]| -> Result<[f64; 3]> {
        match names.iter().find_map(|n| c.child(n)) {
            None => Ok([0.0; 3]),
            Some(e) => Ok([
                attr_real_or(e, "x", 0.0)?,
                attr_real_or(e, "y", 0.0)?,
                attr_real_or(e, "z", 0.0)?,
            ]),
        }
    };
    Ok(FloatingInfo {
        mk,
        mkbound,
        begin,
        count,
        massbody,
        masspart,
        center,
        inertia,
        translation_dof: dof(["translationDOF", "translation"])?,
        rotation_dof: dof(["rotationDOF", "rotation"])?,
        linear_vel_ini: vec3(["linearvelini", "velini"])?,
        angular_vel_ini: vec3(["angularvelini", "omegaini"])?,
    })
}

/// Parses `<constants>` (§3.5, the "run" form GenCase writes).
pub fn parse_constants(el: &Element) -> Result<SolverConstants> {
    let what = "required by the solver";
    let data2d = attr_bool(child_req(el, "data2d", what)?, "value")?;
    let data2d_posy = if data2d {
        value_of(el, "data2dposy", "required when data2d is true")?
    } else {
        0.0
    };
    let gravity = xyz(child_req(el, "gravity", what)?)?;
    let cflnumber = value_of(el, "cflnumber", what)?;
    let gamma = value_of(el, "gamma", what)?;
    let rhop0 = value_of(el, "rhop0", what)?;
    let eps = match el.child("eps") {
        Some(e) => Some(attr_real(e, "value")?),
        None => None,
    };
    let dp = value_of(el, "dp", what)?;
    let h = value_of(el, "h", what)?;
    let b = value_of(el, "b", what)?;
    let massbound = value_of(el, "massbound", what)?;
    let massfluid = value_of(el, "massfluid", what)?;
    for (name, v) in [
        ("dp", dp),
        ("h", h),
        ("b", b),
        ("rhop0", rhop0),
        ("gamma", gamma),
    ] {
        if v.is_nan() || v <= 0.0 {
            return Err(Error::case(
                &el.loc,
                format!("constant <{name}> must be positive, found {v}"),
            ));
        }
    }
    Ok(SolverConstants::from_f64(
        data2d,
        data2d_posy,
        gravity,
        cflnumber,
        gamma,
        rhop0,
        eps,
        dp,
        h,
        b,
        massbound,
        massfluid,
    ))
}

/// `<motion>` must exist iff there are moving blocks and define one `<objreal>` per moving
/// block, with refs 0..n−1 (§3.7); every block's refmotion must be one of them.
fn check_motion(exe: &Element, blocks: &[MkBlockInfo], particles: &Element) -> Result<()> {
    let moving: Vec<&MkBlockInfo> = blocks
        .iter()
        .filter(|b| b.kind == BlockKind::Moving)
        .collect();
    if moving.is_empty() {
        if let Some(m) = exe.child("motion") {
            m.mark_all_used();
        }
        return Ok(());
    }
    let motion = exe.child("motion").ok_or_else(|| {
        Error::case(
            &particles.loc,
            format!(
                "the case has {} moving block(s) but <execution> has no <motion>",
                moving.len()
            ),
        )
    })?;
    motion.mark_all_used();
    fn collect(el: &Element, out: &mut Vec<(Option<u64>, Location)>) {
        for c in el.elements() {
            if c.name == "objreal" {
                out.push((c.attr("ref").and_then(parse_uint), c.loc.clone()));
            }
            collect(c, out);
        }
    }
    let mut refs = Vec::new();
    collect(motion, &mut refs);
    let n = moving.len() as u64;
    let mut seen = vec![false; moving.len()];
    for (r, loc) in &refs {
        match r {
            Some(r) if *r < n && !seen[*r as usize] => seen[*r as usize] = true,
            Some(r) if *r < n => {
                return Err(Error::case(
                    loc,
                    format!("motion object ref={r} is repeated"),
                ));
            }
            _ => {
                return Err(Error::case(
                    loc,
                    format!(
                        "<objreal> needs a ref between 0 and {} (one object per moving block)",
                        n - 1
                    ),
                ));
            }
        }
    }
    if refs.len() as u64 != n {
        return Err(Error::case(
            &motion.loc,
            format!(
                "<motion> defines {} object(s) but there are {n} moving block(s)",
                refs.len()
            ),
        ));
    }
    for b in moving {
        if let Some(r) = b.refmotion
            && r as u64 >= n
        {
            return Err(Error::case(
                &particles.loc,
                format!(
                    "moving block mk={} has refmotion={r}, but only refs 0..{} exist",
                    b.mk,
                    n - 1
                ),
            ));
        }
    }
    Ok(())
}

/// Reads `<casepath>.xml` and its `<execution>` section.
pub fn load_execution(xml_path: &Path) -> Result<(Document, ExecutionXml)> {
    let doc = match Document::load(xml_path) {
        Err(Error::Io { path, source }) if source.kind() == std::io::ErrorKind::NotFound => {
            return Err(Error::format(
                path,
                "case file not found: the solver needs <dir>/<CaseName>.xml (and <CaseName>.bi4) as written by GenCase",
            ));
        }
        r => r?,
    };
    let ex = parse_execution(&doc)?;
    Ok((doc, ex))
}

/// Parses the `<execution>` section of a loaded Case.xml.
pub fn parse_execution(doc: &Document) -> Result<ExecutionXml> {
    let root = &doc.root;
    if root.name != "case" {
        return Err(Error::case(
            &root.loc,
            format!("the root element must be <case>, found <{}>", root.name),
        ));
    }
    let exe = child_req(
        root,
        "execution",
        "the section GenCase writes for the solver",
    )?;
    let pel = child_req(exe, "particles", "the particle blocks")?;
    let ParticlesXml {
        blocks,
        mkboundfirst,
        mkfluidfirst,
        floatings,
    } = parse_particles(pel)?;
    let mut warnings = Vec::new();
    let cel = child_req(exe, "constants", "the case constants")?;
    let constants = parse_constants(cel)?;
    let parel = child_req(exe, "parameters", "the execution parameters")?;
    let parameters = Parameters::parse(parel, &mut warnings)?;
    if parameters.visco.is_none() {
        return Err(Error::case(
            &parel.loc,
            "parameter Visco is required (<parameter key=\"Visco\" value=\"...\"/>)",
        ));
    }
    for d in &parameters.deprecated {
        warnings.push(format!("The XML option '{d}' is deprecated."));
    }
    if let Some(eps) = constants.eps
        && eps != 0.0
    {
        warnings.push(format!("Constant eps={eps} is not used by the solver."));
    }
    if parameters.rhop_out_min < parameters.rhop_out_max {
        let r = constants.rhop0 as f64;
        if r < parameters.rhop_out_min || r > parameters.rhop_out_max {
            return Err(Error::case(
                &parel.loc,
                format!(
                    "rhop0={r} is outside the density limits RhopOutMin={} RhopOutMax={}",
                    parameters.rhop_out_min, parameters.rhop_out_max
                ),
            ));
        }
    }
    if constants.data2d && parameters.periodic[1].is_some() {
        return Err(Error::case(
            &parel.loc,
            "periodic conditions in Y are not allowed in a 2D case",
        ));
    }
    check_motion(exe, &blocks, pel)?;
    Ok(ExecutionXml {
        blocks,
        mkboundfirst,
        mkfluidfirst,
        floatings,
        constants,
        parameters,
        warnings,
    })
}

// ------------------------------------------------------------------------------------------
// Particle checks shared by the Case.bi4 and restart loaders
// ------------------------------------------------------------------------------------------

struct Particles {
    idp: Vec<u32>,
    pos: Vec<[f64; 3]>,
    vel: Vec<[f32; 3]>,
    rhop: Vec<f32>,
}

/// Checks against the XML (§3.8, §4): counts, Data2d/Data2dPosY (exact), then boundary-first
/// order, unique ids, finite values, fluid densities in the limits; reorders into Idp order.
#[allow(clippy::too_many_arguments)]
fn check_particles(
    path: &Path,
    ex: &ExecutionXml,
    counts: [u64; 4],
    data2d: bool,
    data2d_posy: f64,
    np_dynamic: bool,
    mut p: Particles,
    bound_nor: Option<&mut Vec<[f32; 3]>>,
) -> Result<Particles> {
    let fail = |m: String| Error::format(path, m);
    let xc = ex.counts();
    if counts != xc {
        return Err(fail(format!(
            "particle counts (fixed, moving, floating, fluid) = {counts:?} do not match the Case.xml blocks {xc:?}"
        )));
    }
    let c = &ex.constants;
    let (posy_file, posy_xml) = if data2d {
        (data2d_posy, c.data2d_posy)
    } else {
        (0.0, 0.0)
    };
    if data2d != c.data2d || posy_file != posy_xml {
        return Err(fail(format!(
            "data file does not match the dimension of the case (2D/3D): file Data2d={data2d} Data2dPosY={posy_file:?}, Case.xml data2d={} data2dposy={posy_xml:?} (they must be exactly equal)",
            c.data2d
        )));
    }
    let n = p.idp.len();
    if n == 0 {
        return Err(fail("the file holds no particles".into()));
    }
    let nbound = counts[0] + counts[1] + counts[2];
    let np = counts.iter().sum::<u64>();
    if (n as u64) < nbound {
        return Err(fail(format!(
            "{n} particles stored, fewer than the {nbound} boundary particles (boundary particles are never excluded)"
        )));
    }
    if let Some(i) = p.idp[..nbound as usize]
        .iter()
        .position(|&id| id as u64 >= nbound)
    {
        return Err(fail(format!(
            "order of boundary (fixed, moving and floating) particles is invalid: the first {nbound} entries must be the particles with Idp < {nbound}, but entry {i} has Idp={}",
            p.idp[i]
        )));
    }
    let mut seen = vec![false; if np_dynamic { 0 } else { np as usize }];
    let mut sorted = true;
    for (i, &id) in p.idp.iter().enumerate() {
        if !np_dynamic {
            if id as u64 >= np {
                return Err(fail(format!(
                    "entry {i} has Idp={id}, but the case has only {np} particles"
                )));
            }
            if seen[id as usize] {
                return Err(fail(format!("Idp={id} appears twice")));
            }
            seen[id as usize] = true;
        }
        if i > 0 && p.idp[i - 1] >= id {
            sorted = false;
        }
    }
    let (rmin, rmax) = (ex.parameters.rhop_out_min, ex.parameters.rhop_out_max);
    let rho_check = rmin < rmax;
    for i in 0..n {
        let id = p.idp[i];
        let q = p.pos[i];
        if q.iter().any(|x| !x.is_finite()) {
            return Err(fail(format!(
                "particle Idp={id}: position is not a finite number: ({}, {}, {})",
                q[0], q[1], q[2]
            )));
        }
        let v = p.vel[i];
        if v.iter().any(|x| !x.is_finite()) {
            return Err(fail(format!(
                "particle Idp={id}: velocity is not a finite number: ({}, {}, {})",
                v[0], v[1], v[2]
            )));
        }
        let r = p.rhop[i];
        if !r.is_finite() {
            return Err(fail(format!(
                "particle Idp={id}: density (Rhop) is not a finite number: {r}"
            )));
        }
        if rho_check && id as u64 >= nbound && ((r as f64) < rmin || (r as f64) > rmax) {
            return Err(fail(format!(
                "particle Idp={id}: fluid density Rhop={r} is outside the limits RhopOutMin={rmin} RhopOutMax={rmax}"
            )));
        }
    }
    if !sorted {
        if let Some(nor) = bound_nor {
            // BoundNor[i] belongs to array position i < CaseNbound, which holds a boundary
            // particle (checked above); in Idp order that particle sits at position Idp.
            let mut out = vec![[0.0f32; 3]; nor.len()];
            for (i, v) in nor.iter().enumerate() {
                if let Some(slot) = out.get_mut(p.idp[i] as usize) {
                    *slot = *v;
                }
            }
            *nor = out;
        }
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&i| p.idp[i]);
        p = Particles {
            idp: order.iter().map(|&i| p.idp[i]).collect(),
            pos: order.iter().map(|&i| p.pos[i]).collect(),
            vel: order.iter().map(|&i| p.vel[i]).collect(),
            rhop: order.iter().map(|&i| p.rhop[i]).collect(),
        };
    }
    Ok(p)
}

// ------------------------------------------------------------------------------------------
// Loaders
// ------------------------------------------------------------------------------------------

/// Loads a case as `DualSPHysics <casepath> <dirout>` does: `<casepath>.xml` and
/// `<casepath>.bi4`, with the checks of §3.4–3.8.
pub fn load_case(casepath: &Path) -> Result<LoadedCase> {
    let (dir, name, xml_path, bi4_path) = case_paths(casepath);
    let (doc, ex) = load_execution(&xml_path)?;
    let root = match bi4::read_file(&bi4_path, Some(crate::io::case_bi4::FILE_CODE)) {
        Err(Error::Io { source, .. }) if source.kind() == std::io::ErrorKind::NotFound => {
            return Err(Error::format(
                &bi4_path,
                format!(
                    "particle file not found: {} needs its {name}.bi4 next to it (as written by GenCase)",
                    xml_path.display()
                ),
            ));
        }
        r => r?,
    };
    let cb = CaseBi4::from_item(&root, &bi4_path)?;
    let lk = |e: LookupError| e.at(&bi4_path);
    let map_min = root.get_f64x3("MapPosMin").map_err(lk)?;
    let map_max = root.get_f64x3("MapPosMax").map_err(lk)?;
    for name in ["PeriXinc", "PeriYinc", "PeriZinc"] {
        root.get_f64x3(name).map_err(lk)?;
    }
    let np_dynamic = match root.value("NpDynamic") {
        Some(_) => root.get_bool("NpDynamic").map_err(lk)?,
        None => false,
    };
    let map_pos = (map_min != map_max).then_some((map_min, map_max));
    if map_pos.is_none() && cb.pos_min == cb.pos_max {
        return Err(Error::format(
            &bi4_path,
            "CasePosMin equals CasePosMax and the file has no domain (MapPosMin = MapPosMax): the domain cannot be computed",
        ));
    }
    let mut bound_nor = cb.bound_nor;
    let p = check_particles(
        &bi4_path,
        &ex,
        cb.counts,
        cb.data2d,
        cb.data2d_posy,
        np_dynamic,
        Particles {
            idp: cb.idp,
            pos: cb.pos,
            vel: cb.vel,
            rhop: cb.rhop,
        },
        bound_nor.as_mut(),
    )?;
    if ex.parameters.boundary == 2 {
        let ok = bound_nor
            .as_ref()
            .is_some_and(|n| n.iter().any(|v| *v != [0.0; 3]));
        if !ok {
            return Err(Error::format(
                &bi4_path,
                "no valid normal vectors for using mDBC (Boundary=2): the file needs a BoundNor array that is not all zero",
            ));
        }
    }
    Ok(LoadedCase {
        case_name: name,
        dir,
        xml: doc,
        blocks: ex.blocks,
        mkboundfirst: ex.mkboundfirst,
        mkfluidfirst: ex.mkfluidfirst,
        constants: ex.constants,
        parameters: ex.parameters,
        counts: cb.counts,
        case_pos_min: cb.pos_min,
        case_pos_max: cb.pos_max,
        idp: p.idp,
        pos: p.pos,
        vel: p.vel,
        rhop: p.rhop,
        time: 0.0,
        first_part: 0,
        map_pos,
        symplectic_dt_pre: None,
        bound_nor,
        floatings: ex.floatings,
        restart: None,
        warnings: ex.warnings,
    })
}

/// Mk blocks of a `Part_Head.ibi4` root: (type name, Mk, MkType, Count) in block order.
pub fn head_blocks(head: &Item, path: &Path) -> Result<Vec<(String, u32, u32, u32)>> {
    let lk = |e: LookupError| e.at(path);
    let mb = head
        .item("MkBlocks")
        .ok_or_else(|| Error::format(path, "item MkBlocks not found"))?;
    let n = mb.get_u32("Count").map_err(lk)?;
    let mut out = Vec::with_capacity(n as usize);
    for i in 0..n {
        let name = format!("MkBlock_{i:03}");
        let b = mb
            .item(&name)
            .ok_or_else(|| Error::format(path, format!("item MkBlocks.{name} not found")))?;
        out.push((
            b.get_text("Type").map_err(lk)?.to_string(),
            b.get_u32("Mk").map_err(lk)?,
            b.get_u32("MkType").map_err(lk)?,
            b.get_u32("Count").map_err(lk)?,
        ));
    }
    Ok(out)
}

/// Loads a restart state as `DualSPHysics <casepath> <dirout> -partbegin:N[:F] <part_dir>`
/// does (§4): the XML as for a normal run (Case.bi4 is not read), `<part_dir>/Part_%04u.bi4`
/// for `part` = N and `<part_dir>/Part_Head.ibi4`. `first` = F: when F ≠ 0 the run starts at the
/// PART's TimeStep and numbers its outputs from F; when F = 0 it starts at t = 0 (the motion is
/// then shifted by the loaded TimeStep, see [`RestartInfo::time_step`]).
pub fn load_restart(casepath: &Path, part_dir: &Path, part: u32, first: u32) -> Result<LoadedCase> {
    let (dir, name, xml_path, _) = case_paths(casepath);
    let (doc, ex) = load_execution(&xml_path)?;
    let path = part_dir.join(part_file_name(part));
    let root = match bi4::read_file(&path, Some(crate::io::case_bi4::FILE_CODE)) {
        Err(Error::Io { source, .. }) if source.kind() == std::io::ErrorKind::NotFound => {
            return Err(Error::format(
                &path,
                format!(
                    "restart file not found (-partbegin:{part} expects it in the data directory of the earlier run)"
                ),
            ));
        }
        r => r?,
    };
    let lk = |e: LookupError| e.at(&path);
    let fail = |m: String| Error::format(&path, m);
    let piece = root.get_u32("Piece").map_err(lk)?;
    let npiece = root.get_u32("Npiece").map_err(lk)?;
    if piece != 0 || npiece != 1 {
        return Err(fail(format!(
            "Piece={piece} Npiece={npiece}: only single-piece files (Piece 0 of 1) are supported"
        )));
    }
    let data2d = root.get_bool("Data2d").map_err(lk)?;
    let map_min = root.get_f64x3("MapPosMin").map_err(lk)?;
    let map_max = root.get_f64x3("MapPosMax").map_err(lk)?;
    let peri_inc = [
        root.get_f64x3("PeriXinc").map_err(lk)?,
        root.get_f64x3("PeriYinc").map_err(lk)?,
        root.get_f64x3("PeriZinc").map_err(lk)?,
    ];
    let peri_mode = match (root.value("PeriMode"), root.value("PeriActive")) {
        (Some(_), _) => root.get_i32("PeriMode").map_err(lk)?,
        (None, Some(_)) => root.get_i32("PeriActive").map_err(lk)?,
        (None, None) => return Err(fail("value PeriMode not found".into())),
    };
    let xml_peri = peri_mode_of(&ex.parameters);
    if peri_mode != PERI_UNKNOWN && peri_mode != xml_peri {
        return Err(fail(format!(
            "PeriMode={peri_mode} of the file differs from the periodic mode of Case.xml ({xml_peri})"
        )));
    }
    let np = root.get_u64("CaseNp").map_err(lk)?;
    let counts = [
        root.get_u64("CaseNfixed").map_err(lk)?,
        root.get_u64("CaseNmoving").map_err(lk)?,
        root.get_u64("CaseNfloat").map_err(lk)?,
        root.get_u64("CaseNfluid").map_err(lk)?,
    ];
    if counts.iter().try_fold(0u64, |a, &c| a.checked_add(c)) != Some(np) {
        return Err(fail(format!(
            "CaseNp={np} differs from CaseNfixed+CaseNmoving+CaseNfloat+CaseNfluid"
        )));
    }
    let case_pos_min = root.get_f64x3("CasePosMin").map_err(lk)?;
    let case_pos_max = root.get_f64x3("CasePosMax").map_err(lk)?;
    root.get_f64("H").map_err(lk)?;
    let np_dynamic = match root.value("NpDynamic") {
        Some(_) => root.get_bool("NpDynamic").map_err(lk)?,
        None => false,
    };
    let item_name = format!("PART_{part:04}");
    let pi = root
        .item(&item_name)
        .ok_or_else(|| fail(format!("item {item_name} not found")))?;
    let cpart = pi.get_u32("Cpart").map_err(lk)?;
    if cpart != part {
        return Err(fail(format!(
            "Cpart={cpart} of {item_name} differs from the requested PART {part}"
        )));
    }
    let time_step = pi.get_f64("TimeStep").map_err(lk)?;
    let npok = pi.get_u32("Npok").map_err(lk)? as usize;
    let step = match pi.value("Step") {
        Some(_) => pi.get_u32("Step").map_err(lk)?,
        None => 0,
    };
    let opt_f64 = |name: &str| -> Result<Option<f64>> {
        match pi.value(name) {
            Some(_) => Ok(Some(pi.get_f64(name).map_err(lk)?)),
            None => Ok(None),
        }
    };
    let symplectic_dt_pre = opt_f64("SymplecticDtPre")?;
    let dem_dt_force = opt_f64("DemDtForce")?;
    let np_total = match pi.value("NpTotal") {
        Some(_) => Some(pi.get_u64("NpTotal").map_err(lk)?),
        None if np_dynamic => return Err(fail("value NpTotal not found (NpDynamic)".into())),
        None => None,
    };
    let PartArrays {
        idp,
        pos,
        vel,
        rhop,
        single,
    } = read_part_arrays(pi, npok, &path)?;
    let data2d_posy = match root.value("Data2dPosY") {
        Some(_) => root.get_f64("Data2dPosY").map_err(lk)?,
        None if data2d => pos.first().map(|p| p[1]).unwrap_or(0.0),
        None => 0.0,
    };

    // Part_Head.ibi4 of the earlier run: its mk blocks must match the XML.
    let head_path = part_dir.join("Part_Head.ibi4");
    let head = match bi4::read_file(&head_path, Some("JPartDataHead")) {
        Err(Error::Io { source, .. }) if source.kind() == std::io::ErrorKind::NotFound => {
            return Err(Error::format(
                &head_path,
                "Part_Head.ibi4 not found: a restart needs the header of the earlier run in the same directory as its Part files",
            ));
        }
        r => r?,
    };
    let hb = head_blocks(&head, &head_path)?;
    let head_first_part = match head.value("FirstPart") {
        Some(_) => head.get_u32("FirstPart").map_err(|e| e.at(&head_path))?,
        None => 0,
    };
    if hb.len() != ex.blocks.len() {
        return Err(Error::format(
            &head_path,
            format!(
                "{} mk blocks, but Case.xml has {}",
                hb.len(),
                ex.blocks.len()
            ),
        ));
    }
    for (i, (h, x)) in hb.iter().zip(&ex.blocks).enumerate() {
        let want = (
            x.type_name().to_string(),
            x.mk as u32,
            x.mkrel as u32,
            x.count,
        );
        if *h != want {
            return Err(Error::format(
                &head_path,
                format!(
                    "MkBlock_{i:03} (Type={}, Mk={}, MkType={}, Count={}) does not match Case.xml block {i} (Type={}, Mk={}, MkType={}, Count={})",
                    h.0, h.1, h.2, h.3, want.0, want.1, want.2, want.3
                ),
            ));
        }
    }

    let p = check_particles(
        &path,
        &ex,
        counts,
        data2d,
        data2d_posy,
        np_dynamic,
        Particles {
            idp,
            pos,
            vel,
            rhop,
        },
        None,
    )?;
    // mDBC restarts need the normals of PartExtra_%04u.bi4 (already full normals, by Idp).
    let bound_nor = if ex.parameters.boundary == 2 {
        Some(read_part_extra_normals(part_dir, part, counts)?)
    } else {
        None
    };
    let mut warnings = ex.warnings;
    if single {
        warnings
            .push("Restarting from single precision data generates some minor differences.".into());
    }
    Ok(LoadedCase {
        case_name: name,
        dir,
        xml: doc,
        blocks: ex.blocks,
        mkboundfirst: ex.mkboundfirst,
        mkfluidfirst: ex.mkfluidfirst,
        constants: ex.constants,
        parameters: ex.parameters,
        counts,
        case_pos_min,
        case_pos_max,
        idp: p.idp,
        pos: p.pos,
        vel: p.vel,
        rhop: p.rhop,
        time: if first != 0 { time_step } else { 0.0 },
        first_part: first,
        map_pos: Some((map_min, map_max)),
        symplectic_dt_pre,
        bound_nor,
        floatings: ex.floatings,
        restart: Some(RestartInfo {
            part,
            time_step,
            step,
            peri_mode,
            peri_inc,
            single_precision: single,
            dem_dt_force,
            np_total,
            head_first_part,
        }),
        warnings,
    })
}

/// The particle arrays of a `PART_%04u` item (§2.4): `Idp`, `Pos` (f32, preferred) or `Posd`,
/// `Vel`, `Rhop`, each with `npok` elements, in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct PartArrays {
    pub idp: Vec<u32>,
    pub pos: Vec<[f64; 3]>,
    pub vel: Vec<[f32; 3]>,
    pub rhop: Vec<f32>,
    /// The positions came from `Pos` (single precision).
    pub single: bool,
}

/// Reads the arrays of a PART item with the loader's checks (types and names exact, §2.4);
/// used by the restart loader and by the post-processing tools.
pub fn read_part_arrays(pi: &Item, npok: usize, path: &Path) -> Result<PartArrays> {
    let fail = |m: String| Error::format(path, m);
    let item_name = &pi.name;
    let arr = |name: &str| pi.array(name).map(|a| &a.data);
    let bad = |name: &str, want: &str, d: &ArrayData| {
        fail(format!(
            "type of array {name} is invalid: expected {want}, found {}",
            d.type_name()
        ))
    };
    let len_ok = |name: &str, len: usize| {
        if len != npok {
            Err(fail(format!(
                "array {name} has {len} elements, Npok is {npok}"
            )))
        } else {
            Ok(())
        }
    };
    let idp = match arr("Idp") {
        Some(ArrayData::UInt(v)) => v.clone(),
        Some(d) => return Err(bad("Idp", "uint", d)),
        None if pi.array("Idpd").is_some() => {
            return Err(fail(
                "only Idp (32 bits) is valid, the file has Idpd".into(),
            ));
        }
        None => return Err(fail(format!("array Idp not found in {item_name}"))),
    };
    len_ok("Idp", idp.len())?;
    let (pos, single) = match (arr("Pos"), arr("Posd")) {
        (Some(ArrayData::Float3(v)), _) => {
            len_ok("Pos", v.len())?;
            (
                v.iter()
                    .map(|p| [p[0] as f64, p[1] as f64, p[2] as f64])
                    .collect::<Vec<_>>(),
                true,
            )
        }
        (Some(d), _) => return Err(bad("Pos", "float3", d)),
        (None, Some(ArrayData::Double3(v))) => {
            len_ok("Posd", v.len())?;
            (v.clone(), false)
        }
        (None, Some(d)) => return Err(bad("Posd", "double3", d)),
        (None, None) => return Err(fail(format!("array Pos or Posd not found in {item_name}"))),
    };
    let vel = match arr("Vel") {
        Some(ArrayData::Float3(v)) => v.clone(),
        Some(d) => return Err(bad("Vel", "float3", d)),
        None => return Err(fail(format!("array Vel not found in {item_name}"))),
    };
    len_ok("Vel", vel.len())?;
    let rhop = match arr("Rhop") {
        Some(ArrayData::Float(v)) => v.clone(),
        Some(d) => return Err(bad("Rhop", "float", d)),
        None => return Err(fail(format!("array Rhop not found in {item_name}"))),
    };
    len_ok("Rhop", rhop.len())?;
    Ok(PartArrays {
        idp,
        pos,
        vel,
        rhop,
        single,
    })
}

/// `Normals` of `<part_dir>/PartExtra_%04u.bi4` (§2.11): one float3 per boundary particle by
/// Idp (CaseNbound, or CaseNbound − CaseNfloat when the floatings have none: padded with zeros).
pub fn read_part_extra_normals(
    part_dir: &Path,
    part: u32,
    counts: [u64; 4],
) -> Result<Vec<[f32; 3]>> {
    let path = part_dir.join(format!("PartExtra_{part:04}.bi4"));
    let root = match bi4::read_file(&path, Some("JPartExtraBi4")) {
        Err(Error::Io { source, .. }) if source.kind() == std::io::ErrorKind::NotFound => {
            return Err(Error::format(
                &path,
                "not found: restarting an mDBC case (Boundary=2) needs the normals saved by the earlier run (SaveExtraParts / -svextraparts)",
            ));
        }
        r => r?,
    };
    let nbound = (counts[0] + counts[1] + counts[2]) as usize;
    let nfloat = counts[2] as usize;
    match root.array("Normals").map(|a| &a.data) {
        Some(ArrayData::Float3(v)) if v.len() == nbound || v.len() == nbound - nfloat => {
            let mut n = v.clone();
            n.resize(nbound, [0.0; 3]);
            Ok(n)
        }
        Some(ArrayData::Float3(v)) => Err(Error::format(
            &path,
            format!(
                "array Normals has {} elements, expected CaseNbound={nbound} (or {} without floatings)",
                v.len(),
                nbound - nfloat
            ),
        )),
        Some(d) => Err(Error::format(
            &path,
            format!(
                "type of array Normals is invalid: expected float3, found {}",
                d.type_name()
            ),
        )),
        None => Err(Error::format(&path, "array Normals not found")),
    }
}

fn peri_mode_of(p: &Parameters) -> i32 {
    peri_mode(p.periodic.map(|x| x.is_some()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::parameters::parse_domain_limit;

    fn doc(s: &str) -> Document {
        Document::parse(s, "Case.xml").unwrap()
    }

    const CONSTANTS: &str = r#"<constants>
            <data2d value="true" />
            <data2dposy value="0" />
            <gravity x="0" y="0" z="-9.81" />
            <cflnumber value="0.2" />
            <gamma value="7" />
            <rhop0 value="1000" />
            <dp value="0.01" />
            <h value="0.014142135624" />
            <b value="1115537.1429" />
            <massbound value="0.1" />
            <massfluid value="0.1" />
        </constants>"#;

    fn case_xml(particles: &str, extra: &str) -> String {
        format!(
            r#"<case><execution>
            <parameters><parameter key="Visco" value="0.01"/><parameter key="TimeMax" value="1"/><parameter key="TimeOut" value="0.1"/></parameters>
            {particles}{CONSTANTS}{extra}</execution></case>"#
        )
    }

    fn parse(particles: &str, extra: &str) -> Result<ExecutionXml> {
        parse_execution(&doc(&case_xml(particles, extra)))
    }

    #[test]
    fn particles_and_constants() {
        let ex = parse(
            r#"<particles np="30" nb="10" nbf="6" mkboundfirst="10" mkfluidfirst="1">
                <_summary><fixed count="6"/></_summary>
                <fixed mkbound="0" mk="10" begin="0" count="6" />
                <moving mkbound="5" mk="15" begin="6" count="4" refmotion="0" />
                <fluid mkfluid="0" mk="1" begin="10" count="15" />
                <fluid mkfluid="2" mk="3" begin="25" count="5.000" />
            </particles>"#,
            r#"<motion><objreal ref="0"><begin mov="1" start="0"/><mvnull id="1"/></objreal></motion>"#,
        )
        .unwrap();
        assert_eq!(ex.counts(), [6, 4, 0, 20]);
        assert_eq!(ex.blocks[1].mk, 15);
        assert_eq!(ex.blocks[1].refmotion, Some(0));
        assert_eq!(ex.blocks[3].mk, 3);
        assert_eq!(ex.blocks[3].end(), 30);
        let c = &ex.constants;
        assert!(c.data2d);
        assert_eq!(c.h, 0.014142135624f64 as f32);
        assert_eq!(c.h64, 0.014142135624);
        assert_eq!(c.b, 1115537.1429f64 as f32);
        assert_eq!(c.gravity, [0.0, 0.0, -9.81f32]);
        // Formulation spec §13.9: Cs0 = 88.36719 for Val2D dp 0.01.
        assert!((c.cs0_64 - 88.36719).abs() < 5e-6, "{}", c.cs0_64);
        assert_eq!(c.cs0, c.cs0_64 as f32);
    }

    #[test]
    fn cs0_and_dt_match_the_real_solver_log() {
        // Run.out of the dp 0.02 reference run: Cs0=88.14487860902641, DtIni=0.000320883876212701,
        // DtMin=1.604419404971217e-05 (h 0.028284271247, b 1109931.4286 in Case.xml).
        let c = SolverConstants::from_f64(
            true,
            0.0,
            [0.0, 0.0, -9.81],
            0.2,
            7.0,
            1000.0,
            None,
            0.02,
            0.028284271247,
            1109931.4286,
            0.4,
            0.4,
        );
        assert_eq!(
            crate::io::run_logs::fmt_g(c.cs0_64, 16),
            "88.14487860902641"
        );
        let dt_ini = c.h as f64 / c.cs0_64;
        assert_eq!(
            crate::io::run_logs::fmt_g(dt_ini, 16),
            "0.000320883876212701"
        );
        let dt_min = 0.05f32 as f64 * c.h as f64 / c.cs0_64;
        assert_eq!(
            crate::io::run_logs::fmt_g(dt_min, 16),
            "1.604419404971217e-05"
        );
    }

    fn err(particles: &str, extra: &str) -> String {
        parse(particles, extra).unwrap_err().to_string()
    }

    #[test]
    fn particle_checks() {
        let e = err(
            r#"<particles np="31" nb="10" nbf="10" mkboundfirst="10" mkfluidfirst="1">
            <fixed mkbound="0" begin="0" count="10"/><fluid mkfluid="0" begin="10" count="20"/></particles>"#,
            "",
        );
        assert!(e.contains("does not match the header"), "{e}");
        assert!(e.starts_with("Case.xml:"), "{e}");
        let e = err(
            r#"<particles np="30" nb="10" nbf="10" mkboundfirst="10" mkfluidfirst="1">
            <fluid mkfluid="0" begin="0" count="20"/><fixed mkbound="0" begin="20" count="10"/></particles>"#,
            "",
        );
        assert!(e.contains("order fixed, moving, floating, fluid"), "{e}");
        let e = err(
            r#"<particles np="30" nb="10" nbf="10" mkboundfirst="10" mkfluidfirst="1">
            <fixed mkbound="0" begin="0" count="10"/><fluid mkfluid="0" begin="11" count="20"/></particles>"#,
            "",
        );
        assert!(e.contains("begin=11, expected 10"), "{e}");
        let e = err(
            r#"<particles np="30" nb="10" nbf="10" mkboundfirst="10" mkfluidfirst="1">
            <fixed mkbound="0" begin="0" count="5"/><fixed mkbound="0" begin="5" count="5"/><fluid mkfluid="0" begin="10" count="20"/></particles>"#,
            "",
        );
        assert!(e.contains("mkbound=0 is repeated"), "{e}");
        // Absolute mk collision: mkbound 0 + 10 = mkfluid 9 + 1.
        let e = err(
            r#"<particles np="30" nb="10" nbf="10" mkboundfirst="10" mkfluidfirst="1">
            <fixed mkbound="0" begin="0" count="10"/><fluid mkfluid="9" begin="10" count="20"/></particles>"#,
            "",
        );
        assert!(e.contains("mk=10 is repeated"), "{e}");
        let e = err(
            r#"<particles np="30" nb="10" nbf="10" mkboundfirst="10" mkfluidfirst="1">
            <fixed mkbound="0" begin="0" count="10"/><fluid mkfluid="0" begin="10" count="20"/><bogus/></particles>"#,
            "",
        );
        assert!(e.contains("unexpected element <bogus>"), "{e}");
        let e = err(
            r#"<particles np="30" nb="10" nbf="10" mkboundfirst="10">
            <fixed mkbound="0" begin="0" count="10"/><fluid mkfluid="0" begin="10" count="20"/></particles>"#,
            "",
        );
        assert!(e.contains("'mkfluidfirst'"), "{e}");
        let e = err(
            r#"<particles np="-30" nb="10" nbf="10" mkboundfirst="10" mkfluidfirst="1"></particles>"#,
            "",
        );
        assert!(e.contains("unsigned integer"), "{e}");
        let e = err(
            r#"<particles np="10" nb="10" nbf="0" mkboundfirst="10" mkfluidfirst="1">
            <moving mkbound="0" begin="0" count="10" refmotion="0"/></particles>"#,
            "",
        );
        assert!(e.contains("no <motion>"), "{e}");
        let e = err(
            r#"<particles np="10" nb="10" nbf="0" mkboundfirst="10" mkfluidfirst="1">
            <moving mkbound="0" begin="0" count="10" refmotion="0"/></particles>"#,
            r#"<motion><objreal ref="1"><mvnull id="1"/></objreal></motion>"#,
        );
        assert!(e.contains("ref between 0 and 0"), "{e}");
    }

    #[test]
    fn floating_block_data() {
        let ex = parse(
            r#"<particles np="30" nb="10" nbf="4" mkboundfirst="10" mkfluidfirst="1">
            <fixed mkbound="0" begin="0" count="4"/>
            <floating mkbound="1" begin="4" count="6">
                <massbody value="1.5"/><masspart value="0.25"/><center x="1" y="2" z="3"/>
                <inertia><values v11="1" v12="0" v13="0"/><values v21="0" v22="2" v23="0"/><values v31="0" v32="0" v33="3"/></inertia>
                <translationDOF x="1" y="0" z="1"/>
                <velini x="0.5"/>
            </floating>
            <fluid mkfluid="0" begin="10" count="20"/></particles>"#,
            "",
        )
        .unwrap();
        let f = &ex.floatings[0];
        assert_eq!(f.mk, 11);
        assert_eq!(f.massbody, 1.5);
        assert_eq!(f.center, [1.0, 2.0, 3.0]);
        assert_eq!(f.inertia[2][2], 3.0);
        assert_eq!(f.translation_dof, [true, false, true]);
        assert_eq!(f.rotation_dof, [true; 3]);
        assert_eq!(f.linear_vel_ini, [0.5, 0.0, 0.0]);
        let e = err(
            r#"<particles np="30" nb="10" nbf="4" mkboundfirst="10" mkfluidfirst="1">
            <fixed mkbound="0" begin="0" count="4"/>
            <floating mkbound="1" begin="4" count="6"><massbody value="1.5"/></floating>
            <fluid mkfluid="0" begin="10" count="20"/></particles>"#,
            "",
        );
        assert!(e.contains("<masspart>"), "{e}");
    }

    #[test]
    fn constants_required() {
        let p = r#"<particles np="30" nb="10" nbf="10" mkboundfirst="10" mkfluidfirst="1">
            <fixed mkbound="0" begin="0" count="10"/><fluid mkfluid="0" begin="10" count="20"/></particles>"#;
        for name in ["gravity", "cflnumber", "h", "b", "massfluid", "data2dposy"] {
            let xml = case_xml(p, "").replace(&format!("<{name} "), &format!("<_{name} "));
            let e = parse_execution(&doc(&xml)).unwrap_err().to_string();
            assert!(e.contains(&format!("<{name}>")), "{name}: {e}");
            assert!(e.contains("case.execution.constants"), "{e}");
        }
        let xml = case_xml(p, "").replace("value=\"0.01\" />", "value=\"abc\" />");
        let e = parse_execution(&doc(&xml)).unwrap_err().to_string();
        assert!(e.contains("expected a real number, found 'abc'"), "{e}");
        let xml = case_xml(p, "").replace("key=\"Visco\"", "key=\"ViscoX\"");
        let e = parse_execution(&doc(&xml)).unwrap_err().to_string();
        assert!(e.contains("Visco is required"), "{e}");
    }

    fn dom(min: [&str; 3], max: [&str; 3]) -> SimulationDomain {
        let mut d = SimulationDomain::default();
        for a in 0..3 {
            d.posmin[a] = parse_domain_limit(min[a], false).unwrap();
            d.posmax[a] = parse_domain_limit(max[a], true).unwrap();
        }
        d
    }

    #[test]
    fn domain_limits_worked_numbers() {
        // Formulation spec §13.9, 3D dam break (dp 0.0085).
        let h = 0.014722431864335458f64 as f32;
        let def = SimulationDomain::default();
        let (lo, hi) = domain_limits(
            [0.001; 3],
            [1.599, 0.6725, 0.4515],
            h,
            0.0085,
            false,
            [false; 3],
            &def,
        )
        .unwrap();
        let close = |a: f64, b: f64| (a - b).abs() < 1e-6;
        for a in 0..3 {
            assert!(close(lo[a], 0.000263878), "{lo:?}");
        }
        assert!(close(hi[0], 1.599736) && close(hi[1], 0.673236) && close(hi[2], 0.452236));
        let d = dom(["default"; 3], ["default", "default", "default + 50%"]);
        let (_, hi) = domain_limits(
            [0.001; 3],
            [1.599, 0.6725, 0.4515],
            h,
            0.0085,
            false,
            [false; 3],
            &d,
        )
        .unwrap();
        assert!(close(hi[2], 0.678222), "{hi:?}");
        // Val2D dp 0.01: x in [-0.000707, 4.000707], z in [-0.000707, 4.501414].
        let h = 0.014142135624f64 as f32;
        let (lo, hi) =
            domain_limits([0.0; 3], [4.0, 0.0, 3.0], h, 0.01, true, [false; 3], &d).unwrap();
        assert!(
            close(lo[0], -0.000707) && close(hi[0], 4.000707),
            "{lo:?} {hi:?}"
        );
        assert!(
            close(lo[2], -0.000707) && close(hi[2], 4.501414),
            "{lo:?} {hi:?}"
        );
        // y keeps the border in 2D, simulationdomain y ignored.
        let d2 = dom(
            ["default", "5", "default"],
            ["default", "default + 3", "default"],
        );
        let (lo, hi) =
            domain_limits([0.0; 3], [4.0, 0.0, 3.0], h, 0.01, true, [false; 3], &d2).unwrap();
        assert!(close(lo[1], -0.000707) && close(hi[1], 0.000707));
        // Exact doubles of the real solver's Part files (dp 0.02, h 0.028284271247).
        let h = 0.028284271247f64 as f32;
        let (lo, hi) =
            domain_limits([0.0; 3], [4.0, 0.0, 3.0], h, 0.02, true, [false; 3], &d).unwrap();
        assert_eq!(lo, [-0.0014142135158181192; 3]);
        assert_eq!(
            hi,
            [4.001414213515818, 0.0014142135158181192, 4.502828427031636]
        );
    }

    #[test]
    fn domain_limits_periodic_fixed_offset_and_errors() {
        let h = 0.01f32;
        let d = dom(
            ["default - 10%", "-1", "default - 0.5"],
            ["default + 10%", "2", "default"],
        );
        let (lo, hi) =
            domain_limits([0.0; 3], [1.0; 3], h, 0.02, false, [true, false, false], &d).unwrap();
        // Periodic x: dp/2 border, simulationdomain ignored.
        assert_eq!((lo[0], hi[0]), (-0.01, 1.01));
        assert_eq!((lo[1], hi[1]), (-1.0, 2.0));
        assert_eq!(lo[2], -(h as f64) * 0.05 - 0.5);
        let bad = dom(["0.5", "default", "default"], ["default"; 3]);
        let e = domain_limits([0.0; 3], [1.0; 3], h, 0.02, false, [false; 3], &bad).unwrap_err();
        assert!(e.contains("does not contain the particles"), "{e}");
        assert_eq!(peri_mode([true, false, true]), 5);
    }

    #[test]
    fn case_path_forms() {
        let (dir, name, xml, bi4) = case_paths(Path::new("out/Case.v2"));
        assert_eq!(dir, PathBuf::from("out"));
        assert_eq!(name, "Case.v2");
        assert_eq!(xml, PathBuf::from("out/Case.v2.xml"));
        assert_eq!(bi4, PathBuf::from("out/Case.v2.bi4"));
        let (dir, name, xml, _) = case_paths(Path::new("Case.xml"));
        assert_eq!(dir, PathBuf::from("."));
        assert_eq!(name, "Case");
        assert_eq!(xml, PathBuf::from("Case.xml"));
        assert_eq!(part_file_name(7), "Part_0007.bi4");
        assert_eq!(part_file_name(12345), "Part_12345.bi4");
    }

    #[test]
    fn kind_and_mk_of_idp() {
        let counts = [2, 1, 1, 3];
        assert_eq!(kind_of_idp(1, counts), BlockKind::Fixed);
        assert_eq!(kind_of_idp(2, counts), BlockKind::Moving);
        assert_eq!(kind_of_idp(3, counts), BlockKind::Floating);
        assert_eq!(kind_of_idp(4, counts), BlockKind::Fluid);
        assert!(parse_uint("12.000") == Some(12) && parse_uint("1e3").is_none());
        assert!(parse_uint("-1").is_none() && parse_uint(" +7 ") == Some(7));
    }
}
