//! `surge partvtk` / `PartVTK*` and `surge partvtkout` / `PartVTKOut*`: the PartVTK and
//! PartVTKOut command lines (format spec §5.5) in the tools' syntax: `-dirdata <dir>`,
//! `-filedata <file>`, `-first:<n>`, `-last:<n>`, `-savevtk <base>`, `-savevtu <base>`,
//! `-savecsv <base>`, `-saveascii <base>`, `-saveenergy <file>`, `-savehdf5 <file>`,
//! `-onlytype:<list>`, `-onlymk:<list>`, `-onlyid:<list>`, `-onlypos:<box>`, `-vars:<list>`,
//! `-filexml <Case.xml>`, and for PartVTKOut `-SaveResume <file>`.
use super::args::DsphArgs;
use crate::error::{Error, Result};
use crate::post::filters::{Filters, RangeSet, TypeSet, parse_box};
use crate::post::partvtk::{self, Input, Options, Outputs};
use crate::post::vars::{DEFAULT_VARS, parse_vars};
use std::path::PathBuf;

pub const USAGE: &str = "\
surge partvtk -dirdata <dir> | -filedata <file> [options]
  -first:<n> -last:<n>          PART range
  -savevtk <base>               legacy binary VTK <base>_%04u.vtk
  -savevtu <base>               XML VTK <base>_%04u.vtu
  -savecsv <base>               CSV <base>_%04u.csv and <base>_stats.csv
  -saveascii <base>             ASCII data <base>_%04u.asc
  -saveenergy <file>            CSV with total kinetic/potential energy per PART
  -savehdf5 <file>              one VTKHDF file with every PART (feature hdf5)
  -onlytype:<list>              e.g. -all,+fluid (all, bound, fixed, moving, floating, fluid)
  -onlymk:<list> -onlyid:<list> e.g. 11,13-15
  -onlypos:xmin:ymin:zmin:xmax:ymax:zmax
  -vars:<list>                  default idp,vel,rhop,press,type; also mass, vol, mk, ace, vor, energy,
                                h (per-particle Hvar of a variable-resolution run, else H)
  -filexml <Case.xml>           mk blocks when there is no Part_Head.ibi4
  -threads:<n>
surge partvtkout -dirdata <dir> [-savevtk <base>] [-SaveResume <file>] [filters, -vars]";

const NEXT: &[&str] = &[
    "dirdata",
    "filedata",
    "savevtk",
    "savevtu",
    "savecsv",
    "saveascii",
    "saveenergy",
    "savehdf5",
    "filexml",
    "saveresume",
    "points",
    "pointspos",
];

/// The directory `-dirdata <dir>` names, or `<dir>/data` when `<dir>` holds no Part files and
/// `<dir>/data` does: DualSPHysics writes a variable-resolution run's zones to
/// `<dir>/data_vresNN/` and its scripts pass `-dirdata <dir>`; surge runs such a case as one
/// Eulerian case (docs/vr.md §6) whose Part files are in `<dir>/data/`. A note says so.
fn data_dir(d: &std::path::Path, tool: &str) -> PathBuf {
    let has_parts = |p: &std::path::Path| {
        p.join("Part_Head.ibi4").is_file() || p.join("Part_0000.bi4").is_file()
    };
    let sub = d.join("data");
    if !has_parts(d) && has_parts(&sub) {
        eprintln!(
            "{tool}: note: {} holds no Part files; reading {} (surge writes a VRes case's \
             Part files there: one Eulerian case instead of DualSPHysics's data_vresNN zones)",
            d.display(),
            sub.display()
        );
        return sub;
    }
    d.to_path_buf()
}

/// Input, `-first`, `-last`, filters and `-filexml` shared by the post-processing tools.
pub(super) type Common = (Input, Option<u32>, Option<u32>, Filters, Option<PathBuf>);

pub(super) fn common(a: &DsphArgs, tool: &str) -> Result<Common> {
    let input = match (a.get("dirdata"), a.get("filedata")) {
        (Some(Some(d)), None) => Input::Dir(data_dir(std::path::Path::new(d), tool)),
        (None, Some(Some(f))) => Input::File(f.into()),
        (Some(_), Some(_)) => {
            return Err(Error::Usage(format!(
                "{tool}: give -dirdata or -filedata, not both"
            )));
        }
        _ => {
            return Err(Error::Usage(format!(
                "{tool}: missing input: -dirdata <dir> or -filedata <file>"
            )));
        }
    };
    let first = a.value::<u32>(tool, "first", "a PART number")?;
    let last = a.value::<u32>(tool, "last", "a PART number")?;
    let mut f = Filters::default();
    if let Some(v) = a.get("onlytype") {
        f.types = TypeSet::parse(v.unwrap_or(""), TypeSet::ALL, "-onlytype")?;
    }
    if let Some(v) = a.get("onlymk") {
        f.mk = Some(RangeSet::parse(v.unwrap_or(""), "-onlymk")?);
    }
    if let Some(v) = a.get("onlyid") {
        f.id = Some(RangeSet::parse(v.unwrap_or(""), "-onlyid")?);
    }
    if let Some(v) = a.get("onlypos") {
        f.pos = Some(parse_box(v.unwrap_or(""), "-onlypos")?);
    }
    if let Some(n) = a
        .value::<usize>(tool, "threads", "a thread count")?
        .filter(|&n| n > 0)
    {
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global();
    }
    let filexml = a.get("filexml").flatten().map(PathBuf::from);
    Ok((input, first, last, f, filexml))
}

fn path_opt(a: &DsphArgs, n: &str) -> Option<PathBuf> {
    a.get(n).flatten().map(PathBuf::from)
}

fn run_tool(argv: &[String], out_mode: bool) -> Result<()> {
    let tool = if out_mode { "partvtkout" } else { "partvtk" };
    if argv.is_empty()
        || argv
            .iter()
            .any(|a| a == "-h" || a == "--help" || a == "-help")
    {
        println!("{USAGE}");
        return Ok(());
    }
    let a = DsphArgs::parse_with_next(argv, NEXT)?;
    a.check_known(
        tool,
        &[
            "dirdata",
            "filedata",
            "first",
            "last",
            "savevtk",
            "savevtu",
            "savecsv",
            "saveascii",
            "saveenergy",
            "savehdf5",
            "onlytype",
            "onlymk",
            "onlyid",
            "onlypos",
            "vars",
            "filexml",
            "threads",
            "saveresume",
        ],
    )?;
    if let Some(p) = a.positional.first() {
        return Err(Error::Usage(format!(
            "{tool}: unexpected argument '{p}' (options take the form -name:value or -name <value>)"
        )));
    }
    let (input, first, last, filters, filexml) = common(&a, tool)?;
    let start: &[crate::post::vars::Var] = if out_mode {
        &[
            crate::post::vars::Var::Idp,
            crate::post::vars::Var::Vel,
            crate::post::vars::Var::Rhop,
        ]
    } else {
        DEFAULT_VARS
    };
    let vars = match a.get("vars") {
        Some(v) => parse_vars(v.unwrap_or(""), start)?,
        None => start.to_vec(),
    };
    let o = Options {
        input,
        first,
        last,
        filters,
        vars,
        out: Outputs {
            vtk: path_opt(&a, "savevtk"),
            vtu: path_opt(&a, "savevtu"),
            csv: path_opt(&a, "savecsv"),
            ascii: path_opt(&a, "saveascii"),
            hdf5: path_opt(&a, "savehdf5"),
            energy: path_opt(&a, "saveenergy"),
        },
        filexml,
        sep: ';',
    };
    let s = if out_mode {
        partvtk::run_out(&o, path_opt(&a, "saveresume").as_deref())?
    } else {
        partvtk::run(&o)?
    };
    for w in &s.warnings {
        eprintln!("*** Warning: {w}");
    }
    println!(
        "{tool}: {} file(s), {} particle(s) written",
        s.files, s.particles
    );
    Ok(())
}

/// Entry point of `surge partvtk` / `PartVTK*`.
pub fn run(argv: &[String]) -> Result<()> {
    run_tool(argv, false)
}

/// Entry point of `surge partvtkout` / `PartVTKOut*`.
pub fn run_out(argv: &[String]) -> Result<()> {
    run_tool(argv, true)
}
