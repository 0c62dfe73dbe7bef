//! ComputeForces: the force that the fluid exerts on a selection of particles (usually the
//! boundary particles of one mk, `-onlymk:` / `-onlyid:`) in every PART.
//!
//! For each selected particle a, the acceleration from the fluid particles j (formulation spec
//! §6.2, the momentum equation as the solver codes it, pressure term in the
//! `(p_a + p_j)/(ρ_a ρ_j)` form, Wendland kernel of the Part file's h):
//!
//! ```text
//! ace_a = − Σ_j m_j [ (p_a + p_j)/(ρ_a ρ_j) + Π_aj ] ∇_a W_aj
//! Π_aj  = − viscoart · c0 · μ_aj / ρ̄_aj,  μ_aj = h (v_aj·r_aj)/(r² + η²)   (only when v_aj·r_aj < 0)
//! F     = Σ_a m_a ace_a
//! ```
//!
//! with `c0 = sqrt(B γ / ρ0)` (§2.2, B = c0² ρ0 / γ) and η² = 0.01 h². `viscoart` is the
//! `-viscoart:` value (0 leaves only the pressure term). Pressures use the Tait equation with the
//! f32 constants of the file (§4, §5.5). Particles of the selection never act on each other, and
//! only fluid particles act on the selection.
//!
//! Outputs: `-savecsv <file>` one line per PART,
//! `Part;Time [s];Force.x [N];Force.y [N];Force.z [N]` (separator `;`, reals `%E`-style), and
//! `-savevtk <base>` one legacy VTK per PART (`<base>_%04u.vtk`) with the selected particles and
//! their `Idp` and `Force` (= m_a ace_a).
use super::caseinfo::{CaseInfo, type_code};
use super::filters::Filters;
use super::interp::NeighbourIndex;
use super::part::{self, Snapshot};
use super::partvtk::{Input, numbered};
use super::toolio::{
    ensure_parent, mass_of, need_positive, part_files, pressures, variable_resolution, with_ext,
};
use crate::error::{Error, Result};
use crate::io::atomic::write_atomic_with;
use crate::io::run_logs::fmt_e;
use crate::io::vtk_legacy::{self, Field, FieldData};
use crate::sph::kernel::{Kernel, Wendland};
use rayon::prelude::*;
use std::path::PathBuf;

#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    pub input: Input,
    pub first: Option<u32>,
    pub last: Option<u32>,
    /// The body: the particles that pass these filters.
    pub filters: Filters,
    /// Artificial-viscosity coefficient α of `-viscoart:`.
    pub viscoart: f64,
    pub savecsv: Option<PathBuf>,
    pub savevtk: Option<PathBuf>,
    pub filexml: Option<PathBuf>,
}

/// The force on the body in one PART.
#[derive(Debug, Clone, PartialEq)]
pub struct PartForce {
    pub part: u32,
    pub time: f64,
    pub force: [f64; 3],
    /// Particles in the body.
    pub count: usize,
}

/// Per-particle forces of the body: (indices in the file, m_a ace_a).
pub fn particle_forces(
    s: &Snapshot,
    filters: &Filters,
    info: Option<&CaseInfo>,
    viscoart: f64,
) -> Result<(Vec<u32>, Vec<[f64; 3]>)> {
    let c = &s.consts;
    need_positive(s, "H", c.h)?;
    need_positive(s, "Rhop0", c.rhop0)?;
    if variable_resolution(s) {
        // The pair term of a variable-resolution run needs h̄_aj and the grad-h part of the
        // symmetric gradient, ∇h of the resolution map (docs/vr.md §2), which the Part file
        // does not carry: refused rather than computed with one mass and one h.
        return Err(Error::format(
            &s.path,
            "computeforces: the Part file has per-particle Mass/Hvar arrays (a variable-resolution run, docs/vr.md §5); forces from variable-resolution Part files are not supported",
        ));
    }
    let a = &s.arrays;
    let sel = filters.select(&a.idp, &a.pos, c.counts, info)?;
    if sel.is_empty() {
        return Err(Error::Usage(format!(
            "computeforces: no particle of {} passes the selection (-onlymk/-onlyid/-onlytype)",
            s.path.display()
        )));
    }
    let mut in_body = vec![false; a.idp.len()];
    for &i in &sel {
        in_body[i as usize] = true;
    }
    let fluid: Vec<usize> = (0..a.idp.len())
        .filter(|&j| !in_body[j] && type_code(a.idp[j], c.counts) == 3)
        .collect();
    let fpos: Vec<[f64; 3]> = fluid.iter().map(|&j| a.pos[j]).collect();
    let idx = NeighbourIndex::new(&fpos, 2.0 * c.h, c.data2d);
    let k = Wendland::new(c.h as f32, c.data2d);
    let press = pressures(s);
    let c0 = (c.b * c.gamma / c.rhop0).sqrt();
    let eta2 = 0.01 * c.h * c.h;
    let forces: Vec<[f64; 3]> = sel
        .par_iter()
        .map(|&ia| {
            let ia = ia as usize;
            let (pa, ra, va) = (press[ia] as f64, a.rhop[ia] as f64, a.vel[ia]);
            let ma = mass_of(s, a.idp[ia]);
            let mut ace = [0.0f64; 3];
            idx.for_each_within(a.pos[ia], |jj, r, d| {
                if r <= 1e-12 {
                    return;
                }
                let j = fluid[jj];
                let (pj, rj) = (press[j] as f64, a.rhop[j] as f64);
                let mj = mass_of(s, a.idp[j]);
                let fac = k.fac(r as f32) as f64;
                let mut term = (pa + pj) / (ra * rj);
                if viscoart > 0.0 {
                    let vj = a.vel[j];
                    let dv = [0, 1, 2].map(|q| (va[q] - vj[q]) as f64);
                    let dot = dv[0] * d[0] + dv[1] * d[1] + dv[2] * d[2];
                    if dot < 0.0 {
                        let mu = c.h * dot / (r * r + eta2);
                        term += -viscoart * c0 * mu / (0.5 * (ra + rj));
                    }
                }
                // ∇_a W_aj = fac · (r_a − r_j); d = r_a − r_j.
                for q in 0..3 {
                    ace[q] -= mj * term * fac * d[q];
                }
            });
            ace.map(|x| x * ma)
        })
        .collect();
    Ok((sel, forces))
}

/// Total force of one snapshot.
pub fn force_of(
    s: &Snapshot,
    filters: &Filters,
    info: Option<&CaseInfo>,
    viscoart: f64,
) -> Result<PartForce> {
    let (sel, f) = particle_forces(s, filters, info, viscoart)?;
    let mut tot = [0.0; 3];
    for v in &f {
        for q in 0..3 {
            tot[q] += v[q];
        }
    }
    if s.consts.data2d {
        tot[1] = 0.0;
    }
    Ok(PartForce {
        part: s.part,
        time: s.time,
        force: tot,
        count: sel.len(),
    })
}

/// Runs ComputeForces over the PARTs of the options.
pub fn run(o: &Options) -> Result<Vec<PartForce>> {
    if o.savecsv.is_none() && o.savevtk.is_none() {
        return Err(Error::Usage(
            "computeforces: no output requested (use -savecsv <file> or -savevtk <base>)".into(),
        ));
    }
    if !(o.viscoart >= 0.0) {
        return Err(Error::Usage(format!(
            "computeforces: -viscoart must be >= 0, found {}",
            o.viscoart
        )));
    }
    let mut warnings = Vec::new();
    let (info, files) = part_files(
        &o.input,
        o.first,
        o.last,
        o.filexml.as_deref(),
        &mut warnings,
    )?;
    for w in &warnings {
        eprintln!("computeforces: warning: {w}");
    }
    if let Some(b) = &o.savevtk {
        ensure_parent(b)?;
    }
    let out: Result<Vec<PartForce>> = files
        .iter()
        .map(|f| {
            let s = part::read_snapshot(f)?;
            if let Some(b) = &o.savevtk {
                let (sel, fs) = particle_forces(&s, &o.filters, info.as_ref(), o.viscoart)?;
                let pos: Vec<[f64; 3]> = sel.iter().map(|&i| s.arrays.pos[i as usize]).collect();
                let idp: Vec<u32> = sel.iter().map(|&i| s.arrays.idp[i as usize]).collect();
                let f32s: Vec<[f32; 3]> = fs.iter().map(|v| v.map(|x| x as f32)).collect();
                vtk_legacy::write(
                    &numbered(b, s.part, "vtk"),
                    &pos,
                    &[
                        Field {
                            name: "Idp",
                            data: FieldData::U32(&idp),
                        },
                        Field {
                            name: "Force",
                            data: FieldData::F32x3(&f32s),
                        },
                    ],
                )?;
            }
            force_of(&s, &o.filters, info.as_ref(), o.viscoart)
        })
        .collect();
    let out = out?;
    if let Some(b) = &o.savecsv {
        let p = with_ext(b, "csv");
        ensure_parent(&p)?;
        write_atomic_with(&p, |w| {
            writeln!(w, "Part;Time [s];Force.x [N];Force.y [N];Force.z [N]")?;
            for r in &out {
                writeln!(
                    w,
                    "{};{};{};{};{}",
                    r.part,
                    fmt_e(r.time, 6),
                    fmt_e(r.force[0], 6),
                    fmt_e(r.force[1], 6),
                    fmt_e(r.force[2], 6)
                )?;
            }
            Ok(())
        })?;
    }
    Ok(out)
}
