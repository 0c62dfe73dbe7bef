//! `PartExtra_%04u.bi4` (format spec §2.11, `JPartExtraBi4`): what a restart of an mDBC run
//! needs beyond the Part file, the ghost vectors of the boundary particles by Idp (particle →
//! ghost node, already doubled; src/sph/mdbc.rs). Written, as DualSPHysics does, at the PARTs
//! that `SaveExtraParts` / `-svextraparts` selects; `-partbegin` reads them back
//! (`solver_case::read_part_extra_normals`).
use crate::error::{Error, Result};
use crate::io::bi4::{self, ArrayData, Item, Value};
use std::path::Path;

/// `FormatVer` of the files DualSPHysics 5.4 writes.
pub const FORMAT_VER: u32 = 211030;

/// Which PARTs get a PartExtra file: `SaveExtraParts` as DualSPHysics reads it, either an
/// interval (digits only: every PART k > 0 with k % n == 0; "0" none) or a list of values,
/// ranges and stepped ranges (`3,10-20,30-60:10`: every PART k > 0 in the list).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ExtraParts {
    Every(u32),
    /// (first, last, step) per item.
    List(Vec<(u32, u32, u32)>),
}

impl ExtraParts {
    /// The selection of `text` (`opt` names the setting in errors); None for "" and "0".
    pub fn parse(text: &str, opt: &str) -> Result<Option<ExtraParts>> {
        let t = text.trim();
        if t.is_empty() {
            return Ok(None);
        }
        if t.chars().all(|c| c.is_ascii_digit()) {
            let n: u32 = t
                .parse()
                .map_err(|_| Error::Usage(format!("{opt}: '{t}' is too large")))?;
            return Ok((n > 0).then_some(ExtraParts::Every(n)));
        }
        let num = |s: &str| -> Result<u32> {
            s.trim().parse::<u32>().map_err(|_| {
                Error::Usage(format!(
                    "{opt}: '{s}' is not an unsigned integer (expected a PART interval such as 5, or a list such as 2,10-20,30-60:10)"
                ))
            })
        };
        let mut items = Vec::new();
        for tok in t.split(',').map(str::trim).filter(|x| !x.is_empty()) {
            let item = match tok.split_once('-') {
                None => {
                    let v = num(tok)?;
                    (v, v, 1)
                }
                Some((a, rest)) => {
                    let (b, step) = match rest.split_once(':') {
                        Some((b, s)) => (num(b)?, num(s)?),
                        None => (num(rest)?, 1),
                    };
                    let a = num(a)?;
                    if b < a || step == 0 {
                        return Err(Error::Usage(format!("{opt}: empty range '{tok}'")));
                    }
                    (a, b, step)
                }
            };
            items.push(item);
        }
        if items.is_empty() {
            return Err(Error::Usage(format!("{opt}: empty list '{t}'")));
        }
        Ok(Some(ExtraParts::List(items)))
    }

    /// Whether PART `cpart` gets a PartExtra file (never PART 0, as DualSPHysics).
    pub fn wants(&self, cpart: u32) -> bool {
        cpart > 0
            && match self {
                ExtraParts::Every(n) => cpart.is_multiple_of(*n),
                ExtraParts::List(v) => v
                    .iter()
                    .any(|&(a, b, s)| cpart >= a && cpart <= b && (cpart - a).is_multiple_of(s)),
            }
    }
}

/// Writes `<dir>/PartExtra_%04u.bi4` (atomically) with the ghost vectors `normals` by Idp
/// (CaseNbound elements: surge has no floating bodies, so `UseNormalsFt` is false).
#[allow(clippy::too_many_arguments)]
pub fn write(
    dir: &Path,
    app: &str,
    nbound: u32,
    nfloat: u32,
    cpart: u32,
    step: u32,
    time: f64,
    normals: &[[f32; 3]],
) -> Result<()> {
    let path = dir.join(format!("PartExtra_{cpart:04}.bi4"));
    let n = (nbound - nfloat) as usize;
    let mut v = normals.to_vec();
    v.resize(n, [0.0; 3]);
    let mut it = Item::new("JPartExtraBi4");
    it.set("AppName", Value::Text(app.to_string()))
        .set("FormatVer", Value::UInt(FORMAT_VER))
        .set("CaseNbound", Value::UInt(nbound))
        .set("CaseNfloat", Value::UInt(nfloat))
        .set("Cpart", Value::Int(cpart as i32))
        .set("Step", Value::UInt(step))
        .set("TimeStep", Value::Double(time))
        .set("UseNormalsFt", Value::Bool(false))
        .set_array("Normals", ArrayData::Float3(v));
    bi4::write_file(&path, "JPartExtraBi4", &it)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn selections_as_dualsphysics_reads_them() {
        assert_eq!(ExtraParts::parse("", "SaveExtraParts").unwrap(), None);
        assert_eq!(ExtraParts::parse("0", "SaveExtraParts").unwrap(), None);
        let e = ExtraParts::parse("5", "x").unwrap().unwrap();
        let got: Vec<u32> = (0..16).filter(|&k| e.wants(k)).collect();
        assert_eq!(got, [5, 10, 15]);
        let l = ExtraParts::parse("0,3, 10-12,20-40:10", "x")
            .unwrap()
            .unwrap();
        let got: Vec<u32> = (0..50).filter(|&k| l.wants(k)).collect();
        assert_eq!(got, [3, 10, 11, 12, 20, 30, 40]);
        for bad in ["a", "3-1", "2-8:0", "1-x"] {
            let e = ExtraParts::parse(bad, "-svextraparts")
                .unwrap_err()
                .to_string();
            assert!(e.contains("-svextraparts"), "{bad}: {e}");
        }
    }

    #[test]
    fn written_normals_read_back_by_the_restart_loader() {
        let dir = tempfile::tempdir().unwrap();
        let nor = vec![[0.0, 0.0, -0.02], [0.02, 0.0, 0.0], [0.0; 3]];
        write(dir.path(), "surge", 3, 0, 7, 120, 0.35, &nor).unwrap();
        let back =
            crate::io::solver_case::read_part_extra_normals(dir.path(), 7, [2, 1, 0, 10]).unwrap();
        assert_eq!(back, nor);
        let root = bi4::read_file(&dir.path().join("PartExtra_0007.bi4"), None).unwrap();
        assert_eq!(root.get_u32("CaseNbound").unwrap(), 3);
        assert_eq!(root.get_f64("TimeStep").unwrap(), 0.35);
    }
}
