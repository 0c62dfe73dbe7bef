//! IsoSurface: the free surface of the fluid in every PART, as the iso-contour of a
//! kernel-interpolated volume fraction, and its slices by planes.
//!
//! Field: on a regular grid of spacing `dp` (of the Part file) covering the selected particles
//! (default `-onlytype:-all,+fluid`) plus 2h, the kernel sum of particle volumes
//! `c(P) = Σ_j V_j W(P − r_j)`, `V_j = m_j/ρ_j` (Wendland kernel of the file's h; the `kcorr` of
//! MeasureTool, [`super::interp`]). With variable resolution (Part files with `Mass` and
//! `Hvar`, docs/vr.md §5) each particle's own mass and h, and the grid spacing is the finest
//! dp, `dp·h_min/H`. Inside the fluid c ≈ 1; at a flat free surface it falls
//! through ½ where the particle volumes end, i.e. dp/2 above the top particle layer, which is
//! where GenCase puts the surface of a filled box (the top of the fluid box). The surface is the
//! contour c = ½ ([`ISO`]), by marching tetrahedra in 3D and marching triangles on the x–z plane
//! in 2D ([`super::marching`]).
//!
//! Outputs (legacy VTK POLYDATA, [`super::vtkpoly`]):
//! * `-saveiso <base>`: per PART `<base>_%04u.vtk`; triangles in 3D, segments in 2D. The point
//!   arrays of `-vars:` are interpolated at the vertices: `vel`, `rhop`, `press` (Shepard
//!   normalised), `idp`, `type` (of the nearest selected particle). `-vars:` is a `+`/`-` list
//!   over `all`, `vel`, `rhop`, `press`, `idp`, `type`, starting empty.
//! * `-saveslice <base>`: per PART `<base>_%04u.vtk`, the segments where the 3D surface crosses
//!   each plane of `-slicevec:px:py:pz:nx:ny:nz` (point and normal) and
//!   `-slice3pt:x1:y1:z1:x2:y2:z2:x3:y3:z3` (three points), with a cell array `Slice` (0-based
//!   plane index in command-line order). In 2D the data plane is the only slice: the file holds
//!   the contour line itself (planes may not be given).
use super::caseinfo::type_code;
use super::filters::Filters;
use super::interp::{self, Field, NeighbourIndex};
use super::marching::{self, Grid, Mesh};
use super::part::{self, Snapshot};
use super::partvtk::{Input, numbered};
use super::toolio::{ensure_parent, need_positive, part_files, pressures, volumes_and_kernel};
use super::vtkpoly::{self, CellKind, PData};
use crate::error::{Error, Result};
use rayon::prelude::*;
use std::path::PathBuf;

/// The contour value of the volume fraction.
pub const ISO: f64 = 0.5;

/// A variable written on the surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum IsoVar {
    Idp,
    Vel,
    Rhop,
    Press,
    Type,
}

/// Parses an IsoSurface `-vars:` list (`+`/`-` items, no sign adds, starting empty).
pub fn parse_vars(list: &str) -> Result<Vec<IsoVar>> {
    let mut set: Vec<IsoVar> = Vec::new();
    for tok in list.split(',').map(str::trim).filter(|t| !t.is_empty()) {
        let (on, name) = match tok.as_bytes()[0] {
            b'+' => (true, &tok[1..]),
            b'-' => (false, &tok[1..]),
            _ => (true, tok),
        };
        let vs: &[IsoVar] = match name.to_ascii_lowercase().as_str() {
            "all" => &[
                IsoVar::Idp,
                IsoVar::Vel,
                IsoVar::Rhop,
                IsoVar::Press,
                IsoVar::Type,
            ],
            "idp" => &[IsoVar::Idp],
            "vel" => &[IsoVar::Vel],
            "rhop" | "rho" => &[IsoVar::Rhop],
            "press" => &[IsoVar::Press],
            "type" => &[IsoVar::Type],
            _ => {
                return Err(Error::Usage(format!(
                    "isosurface: -vars: unknown variable '{name}' (valid: all, idp, vel, rhop, press, type)"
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

/// A cutting plane `n·x = d` (n of unit length).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    pub n: [f64; 3],
    pub d: f64,
}

impl Plane {
    /// `-slicevec:px:py:pz:nx:ny:nz`.
    pub fn from_vec(v: &str) -> Result<Plane> {
        let x = nums(v, 6, "-slicevec", "px:py:pz:nx:ny:nz")?;
        Plane::new([x[0], x[1], x[2]], [x[3], x[4], x[5]], "-slicevec", v)
    }
    /// `-slice3pt:x1:y1:z1:x2:y2:z2:x3:y3:z3`.
    pub fn from_3pt(v: &str) -> Result<Plane> {
        let x = nums(v, 9, "-slice3pt", "x1:y1:z1:x2:y2:z2:x3:y3:z3")?;
        let a = [x[3] - x[0], x[4] - x[1], x[5] - x[2]];
        let b = [x[6] - x[0], x[7] - x[1], x[8] - x[2]];
        let n = [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ];
        Plane::new([x[0], x[1], x[2]], n, "-slice3pt", v)
    }
    fn new(p: [f64; 3], n: [f64; 3], opt: &str, v: &str) -> Result<Plane> {
        let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if !(l > 1e-12) {
            return Err(Error::Usage(format!(
                "isosurface: {opt}:{v}: the plane is degenerate (zero normal or collinear points)"
            )));
        }
        let n = n.map(|c| c / l);
        Ok(Plane {
            n,
            d: n[0] * p[0] + n[1] * p[1] + n[2] * p[2],
        })
    }
}

fn nums(v: &str, k: usize, opt: &str, what: &str) -> Result<Vec<f64>> {
    let x: Option<Vec<f64>> = v.split(':').map(|s| s.trim().parse::<f64>().ok()).collect();
    match x {
        Some(x) if x.len() == k => Ok(x),
        _ => Err(Error::Usage(format!(
            "isosurface: {opt}: expected {k} numbers {what}, found '{v}'"
        ))),
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    pub input: Input,
    pub first: Option<u32>,
    pub last: Option<u32>,
    pub filters: Filters,
    pub vars: Vec<IsoVar>,
    pub saveiso: Option<PathBuf>,
    pub saveslice: Option<PathBuf>,
    pub planes: Vec<Plane>,
    pub filexml: Option<PathBuf>,
}

/// The surface of one snapshot and the data to interpolate on it.
pub struct Surface {
    pub mesh: Mesh,
    pub two_d: bool,
}

/// The sampled volume-fraction field of the selected particles.
pub fn field(s: &Snapshot, sel: &[u32]) -> Result<Grid> {
    let c = &s.consts;
    need_positive(s, "Dp", c.dp)?;
    need_positive(s, "H", c.h)?;
    let a = &s.arrays;
    let pos: Vec<[f64; 3]> = sel.iter().map(|&i| a.pos[i as usize]).collect();
    let (vol, k) = volumes_and_kernel(s, sel)?;
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in &pos {
        for q in 0..3 {
            lo[q] = lo[q].min(p[q]);
            hi[q] = hi[q].max(p[q]);
        }
    }
    // The grid spacing is the finest particle spacing: dp, or with variable resolution
    // dp·h_min/H (the spacing scales with h, docs/vr.md §1); the pad the largest support.
    let step = if k.h_min().is_finite() {
        c.dp * (k.h_min() / c.h).min(1.0)
    } else {
        c.dp
    };
    let pad = k.radius() + step;
    let mut n = [1usize; 3];
    let mut origin = [0.0; 3];
    for q in 0..3 {
        if c.data2d && q == 1 {
            origin[1] = if pos.is_empty() { c.data2d_posy } else { lo[1] };
            continue;
        }
        origin[q] = lo[q] - pad;
        n[q] = (((hi[q] + pad) - origin[q]) / step).ceil() as usize + 1;
    }
    if pos.is_empty() {
        return Ok(Grid {
            origin,
            step,
            n: [0; 3],
            values: Vec::new(),
        });
    }
    let total = n[0] as u128 * n[1] as u128 * n[2] as u128;
    if total > 400_000_000 {
        return Err(Error::format(
            &s.path,
            format!(
                "the surface grid would have {total} nodes (spacing dp = {step}); the particles spread too far"
            ),
        ));
    }
    let idx = NeighbourIndex::new(&pos, k.radius(), c.data2d);
    let mut g = Grid {
        origin,
        step,
        n,
        values: Vec::new(),
    };
    let per_layer = n[0] * n[1];
    let values: Vec<f64> = (0..n[2])
        .into_par_iter()
        .flat_map_iter(|kz| {
            let g = &g;
            let (idx, k, vol) = (&idx, &k, &vol);
            (0..per_layer).map(move |r| {
                let p = g.point(kz * per_layer + r);
                interp::kc_at(idx, k, vol, p)
            })
        })
        .collect();
    g.values = values;
    Ok(g)
}

/// The surface of one snapshot.
pub fn surface_of(s: &Snapshot, sel: &[u32]) -> Result<Surface> {
    let g = field(s, sel)?;
    let two_d = s.consts.data2d;
    let mesh = if two_d {
        marching::contour_2d(&g, ISO)
    } else {
        marching::surface(&g, ISO)
    };
    Ok(Surface { mesh, two_d })
}

fn point_arrays(
    s: &Snapshot,
    sel: &[u32],
    verts: &[[f64; 3]],
    vars: &[IsoVar],
) -> Result<Vec<(&'static str, PData)>> {
    if vars.is_empty() {
        return Ok(Vec::new());
    }
    let c = &s.consts;
    let a = &s.arrays;
    let pos: Vec<[f64; 3]> = sel.iter().map(|&i| a.pos[i as usize]).collect();
    let press_all = pressures(s);
    let vel: Vec<[f32; 3]> = sel.iter().map(|&i| a.vel[i as usize]).collect();
    let rhop: Vec<f32> = sel.iter().map(|&i| a.rhop[i as usize]).collect();
    let press: Vec<f32> = sel.iter().map(|&i| press_all[i as usize]).collect();
    let (vol, k) = volumes_and_kernel(s, sel)?;
    let idx = NeighbourIndex::new(&pos, k.radius(), c.data2d);
    let f = Field {
        vol: &vol,
        vel: &vel,
        rhop: &rhop,
        press: &press,
    };
    let sums: Vec<(interp::PointSums, Option<usize>)> = verts
        .par_iter()
        .map(|&p| {
            let sm = interp::sums_at(&idx, &k, &f, p);
            let mut best: Option<(f64, usize)> = None;
            idx.for_each_within(p, |j, r, _| {
                if best.is_none_or(|(b, _)| r < b) {
                    best = Some((r, j));
                }
            });
            (sm, best.map(|b| b.1))
        })
        .collect();
    let mut out = Vec::new();
    for &v in vars {
        match v {
            IsoVar::Idp => out.push((
                "Idp",
                PData::U32(
                    sums.iter()
                        .map(|(_, n)| n.map(|j| a.idp[sel[j] as usize]).unwrap_or(u32::MAX))
                        .collect(),
                ),
            )),
            IsoVar::Type => out.push((
                "Type",
                PData::U8(
                    sums.iter()
                        .map(|(_, n)| {
                            n.map(|j| type_code(a.idp[sel[j] as usize], c.counts))
                                .unwrap_or(3)
                        })
                        .collect(),
                ),
            )),
            IsoVar::Vel => out.push((
                "Vel",
                PData::F32x3(
                    sums.iter()
                        .map(|(sm, _)| {
                            sm.shepard()
                                .map(|x| x.0.map(|c| c as f32))
                                .unwrap_or([0.0; 3])
                        })
                        .collect(),
                ),
            )),
            IsoVar::Rhop => out.push((
                "Rhop",
                PData::F32(
                    sums.iter()
                        .map(|(sm, _)| sm.shepard().map(|x| x.1 as f32).unwrap_or(0.0))
                        .collect(),
                ),
            )),
            IsoVar::Press => out.push((
                "Press",
                PData::F32(
                    sums.iter()
                        .map(|(sm, _)| sm.shepard().map(|x| x.2 as f32).unwrap_or(0.0))
                        .collect(),
                ),
            )),
        }
    }
    Ok(out)
}

/// Slices of a 3D surface: points, 2-point cells and the plane index of every cell.
pub fn slices(mesh: &Mesh, planes: &[Plane]) -> (Vec<[f64; 3]>, Vec<Vec<u32>>, Vec<u16>) {
    let mut pts = Vec::new();
    let mut cells = Vec::new();
    let mut which = Vec::new();
    for (k, pl) in planes.iter().enumerate() {
        for seg in marching::slice(mesh, pl.n, pl.d) {
            let i = pts.len() as u32;
            pts.push(seg[0]);
            pts.push(seg[1]);
            cells.push(vec![i, i + 1]);
            which.push(k as u16);
        }
    }
    (pts, cells, which)
}

/// Runs IsoSurface; returns (part, triangles or segments) per PART.
pub fn run(o: &Options) -> Result<Vec<(u32, usize)>> {
    if o.saveiso.is_none() && o.saveslice.is_none() {
        return Err(Error::Usage(
            "isosurface: no output requested (use -saveiso <base> and/or -saveslice <base>)".into(),
        ));
    }
    let mut warnings = Vec::new();
    let (info, files) = part_files(
        &o.input,
        o.first,
        o.last,
        o.filexml.as_deref(),
        &mut warnings,
    )?;
    for p in [&o.saveiso, &o.saveslice].into_iter().flatten() {
        ensure_parent(p)?;
    }
    files
        .par_iter()
        .map(|f| {
            let s = part::read_snapshot(f)?;
            let a = &s.arrays;
            let sel = o.filters.select(&a.idp, &a.pos, s.consts.counts, info.as_ref())?;
            let surf = surface_of(&s, &sel)?;
            let kind = if surf.two_d {
                CellKind::Lines
            } else {
                CellKind::Polygons
            };
            if let Some(b) = &o.saveiso {
                let pd = point_arrays(&s, &sel, &surf.mesh.vertices, &o.vars)?;
                vtkpoly::write(
                    &numbered(b, s.part, "vtk"),
                    &surf.mesh.vertices,
                    kind,
                    &surf.mesh.cells,
                    &pd,
                    &[],
                )?;
            }
            if let Some(b) = &o.saveslice {
                let path = numbered(b, s.part, "vtk");
                if surf.two_d {
                    vtkpoly::write(&path, &surf.mesh.vertices, CellKind::Lines, &surf.mesh.cells, &[], &[])?;
                } else {
                    if o.planes.is_empty() {
                        return Err(Error::Usage(
                            "isosurface: -saveslice of a 3D case needs planes: -slicevec:px:py:pz:nx:ny:nz or -slice3pt:x1:y1:z1:x2:y2:z2:x3:y3:z3".into(),
                        ));
                    }
                    let (pts, cells, which) = slices(&surf.mesh, &o.planes);
                    vtkpoly::write(&path, &pts, CellKind::Lines, &cells, &[], &[("Slice", PData::U16(which))])?;
                }
            }
            Ok((s.part, surf.mesh.cells.len()))
        })
        .collect()
}
