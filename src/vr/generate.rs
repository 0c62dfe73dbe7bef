//! Generation of one Eulerian variable-resolution case (docs/vr.md §4).
//!
//! GenCase semantics draw the geometry on the lattice of the finest spacing dp_min (aligned to
//! `<pointref>`; `#Dp` expressions keep the case's dp). The number density the map asks for,
//! relative to that lattice, is f(x) = (dp_min/dp(x))^dim ∈ [(dp_min/dp0)^dim, 1]. A node is
//! kept when the threshold of an ordered-dither (Bayer) matrix of size dp0/dp_min at its index is
//! below f(x). The matrix is built so that its entries below 1/2^(dim·l) are exactly the nodes of
//! the level-l lattice: wherever dp(x) is uniform the particles are GenCase's lattice of that
//! level (walls included), and across a transition band the kept fraction follows f(x) on every
//! block of the matrix, so the particle volumes match m(x)/ρ0 on the scale of the kernel
//! (tests/vr_generation.rs). The overall refinement dp0/dp_min must be a power of two.
//! Every kept particle gets m(x) and h(x) of the map (stored as the `Mass` and `Hvar` arrays,
//! format spec §2.4: the names DualSPHysics uses for per-particle mass and h in its splitting
//! mode; any other loader ignores unknown arrays, §1.7) and the case's hydrostatic density.
//! The masses of the band are calibrated to the summation density, then the band's interior
//! particles are relaxed into equilibrium of the solver's gradient ([`super::relax`]).
//! The case values (Dp, H, MassFluid, …) are those of the coarsest level, so that a standard
//! loader reads a valid case.
use super::map::ResolutionMap;
use crate::case::CaseDef;
use crate::error::{Error, Result};
use crate::generator::constants::{Constants, smoothing_length};
use crate::generator::{Block, BlockKind, Generated, ZoneSpec, generate_zone};

/// Threshold of the 2D ordered-dither (Bayer) matrix of size m (a power of two) at lattice
/// index (i, k), in [0, 1): M_2n = [[4M, 4M+2], [4M+3, 4M+1]] / (2n)², so t(0,0) = 0 and the
/// entries below 1/4^l are exactly the nodes of the lattice 2^l times finer than the coarsest.
pub fn bayer2(i: i64, k: i64, m: i64) -> f64 {
    let (mut x, mut z) = (i.rem_euclid(m), k.rem_euclid(m));
    let mut v = 0i64;
    let mut size = m;
    // The finest bit level weighs most (m²/4), the coarsest least (1): the recursion
    // M_2n = 4·M_n(low bits) + B(top bits).
    let mut weight = m * m / 4;
    while size > 1 {
        let (bx, bz) = (x & 1, z & 1);
        let q = match (bx, bz) {
            (0, 0) => 0,
            (1, 1) => 1,
            (1, 0) => 2,
            _ => 3,
        };
        v += q * weight;
        weight /= 4;
        x >>= 1;
        z >>= 1;
        size >>= 1;
    }
    v as f64 / (m * m) as f64
}

/// The 3D analogue of [`bayer2`] (2×2×2 blocks: corner, body centre, then face and edge
/// centres), in [0, 1) with t(0,0,0) = 0.
pub fn bayer3(k: [i64; 3], m: i64) -> f64 {
    const ORDER: [i64; 8] = [0, 7, 5, 2, 6, 3, 4, 1]; // rank of block position bx + 2by + 4bz
    let mut c = k.map(|v| v.rem_euclid(m));
    let (mut v, mut weight, mut size) = (0i64, m * m * m / 8, m);
    while size > 1 {
        let pos = (c[0] & 1) + 2 * (c[1] & 1) + 4 * (c[2] & 1);
        v += ORDER[pos as usize] * weight;
        weight /= 8;
        c = c.map(|x| x >> 1);
        size >>= 1;
    }
    v as f64 / (m * m * m) as f64
}

/// A generated Eulerian VR case.
#[derive(Debug)]
pub struct VrCase {
    pub generated: Generated,
    pub map: ResolutionMap,
    /// Per-particle mass and smoothing length (array order = id order).
    pub mass: Vec<f32>,
    pub hvar: Vec<f32>,
    /// What the relaxation of the band did (src/vr/relax.rs).
    pub relaxed: super::relax::Relaxed,
    /// The scheme whose gradient the band was relaxed for (the case's VariableResolution).
    pub scheme: super::scheme::VrScheme,
}

/// Generates the case (see the module comment). `case` must have an active `<vres>`.
pub fn generate_eulerian(case: &CaseDef) -> Result<VrCase> {
    let vres = case.vres.as_ref().ok_or_else(|| {
        Error::Generation(format!(
            "{}: the Eulerian variable-resolution generation needs <vres> bufferboxes (the resolution map)",
            case.path.display()
        ))
    })?;
    if !case.floating_mkbounds.is_empty() {
        return Err(Error::Generation(
            "floating bodies with the Eulerian variable-resolution generation are not supported by surge".into(),
        ));
    }
    let d = &case.definition;
    let two_d = d.pointmin[1] == d.pointmax[1];
    let h0 = smoothing_length(&case.constants, d.dp, two_d);
    let map = ResolutionMap::from_vres(vres, d.dp, h0, case.constants.rhop0, two_d);
    let dp_min = map.h_min() / map.h_over_dp;
    let cand_dp = dp_min;
    let mut cand_case = CaseDef::load_with_lattice_dp(&case.path, d.dp, cand_dp)?;
    // The walls as this run has them (`-vres -dbc` sets Boundary=1 on `case` only): mDBC's
    // layers start on the surface in the refined levels (src/generator/shapes/boxes.rs).
    cand_case.parameters.boundary = case.parameters.boundary;
    let cand = generate_zone(&cand_case, &ZoneSpec::default())?;

    // Ordered dithering of the finest lattice (module comment).
    let pref = d.pointref.unwrap_or(d.pointmin);
    let mm = (d.dp / cand_dp).round() as i64;
    if mm < 1 || (mm & (mm - 1)) != 0 || ((mm as f64) * cand_dp - d.dp).abs() > 1e-9 * d.dp {
        return Err(Error::case(
            &vres.loc,
            format!(
                "the Eulerian variable-resolution generation needs a power-of-two overall refinement (dp0/dp_min = {}); use dpratio 2 or 4 (nested boxes multiply)",
                d.dp / cand_dp
            ),
        ));
    }
    let index = |p: [f64; 3]| -> [i64; 3] {
        [0, 1, 2].map(|a| ((p[a] - pref[a]) / cand_dp).round() as i64)
    };
    let dim = if two_d { 2 } else { 3 };
    let mut per_block: Vec<Vec<[f64; 3]>> = vec![Vec::new(); cand.blocks.len()];
    for (bi, b) in cand.blocks.iter().enumerate() {
        for &p in &cand.pos[b.begin as usize..(b.begin + b.count) as usize] {
            let f = (cand_dp / map.at(p).dp).powi(dim);
            let k = index(p);
            let t = if two_d {
                bayer2(k[0], k[2], mm)
            } else {
                bayer3(k, mm)
            };
            if t < f - 1e-9 {
                per_block[bi].push(p);
            }
        }
    }
    // GenCase's order inside a block: x slowest, then y, z fastest.
    let mut kept: Vec<[f64; 3]> = Vec::new();
    let mut blocks: Vec<Block> = Vec::new();
    for (bi, b) in cand.blocks.iter().enumerate() {
        let mut v = std::mem::take(&mut per_block[bi]);
        v.sort_by_key(|&p| index(p));
        if v.is_empty() {
            continue;
        }
        blocks.push(Block {
            begin: kept.len() as u32,
            count: v.len() as u32,
            ..b.clone()
        });
        kept.extend(v);
    }
    let np = kept.len();
    let fluid_begin = blocks
        .iter()
        .find(|b| b.kind == BlockKind::Fluid)
        .map(|b| b.begin as usize)
        .unwrap_or(np);
    let (mut mass, mut hvar): (Vec<f64>, Vec<f32>) = kept
        .iter()
        .map(|&p| {
            let r = map.at(p);
            (r.mass, r.h as f32)
        })
        .unzip();
    let gamma = lattice_sum(map.h_over_dp, two_d);
    calibrate_masses(
        &kept,
        &hvar,
        &mut mass,
        two_d,
        map.h_max(),
        map.rhop0 * gamma,
    );
    // The band's particles moved into equilibrium (src/vr/relax.rs, docs/vr.md §4.1).
    // For the solver of the case's VariableResolution (Eulerian when it names none).
    let scheme = super::scheme::VrScheme::from_parameter(case.parameters.variable_resolution)
        .unwrap_or(super::scheme::VrScheme::Eulerian);
    let relaxed = super::relax::relax_band(
        &mut kept,
        &mut hvar,
        &mut mass,
        fluid_begin,
        &map,
        gamma,
        scheme,
    );
    let mut warnings = cand.warnings.clone();
    let c = &case.constants;
    let constants = Constants::compute(
        c,
        d.dp,
        two_d,
        cand.lattice.origin[1],
        kept[fluid_begin..].iter().copied(),
        &mut warnings,
    )?;
    let gnorm = (c.gravity[0].powi(2) + c.gravity[1].powi(2) + c.gravity[2].powi(2)).sqrt();
    let mut rhop = vec![c.rhop0 as f32; np];
    match c.rhopgradient {
        1 => {}
        3 => {
            let zt = kept[fluid_begin..]
                .iter()
                .map(|p| p[2])
                .fold(f64::NEG_INFINITY, f64::max);
            for i in fluid_begin..np {
                rhop[i] = crate::generator::density::hydrostatic(
                    c.rhop0,
                    gnorm,
                    constants.b,
                    c.gamma,
                    zt,
                    kept[i][2],
                );
            }
        }
        m => {
            return Err(Error::Generation(format!(
                "<rhopgradient value=\"{m}\"> with the Eulerian variable-resolution generation is not supported by surge (use 1 or 3)"
            )));
        }
    }
    let mut pos_min = [f64::INFINITY; 3];
    let mut pos_max = [f64::NEG_INFINITY; 3];
    for p in &kept {
        for a in 0..3 {
            pos_min[a] = pos_min[a].min(p[a]);
            pos_max[a] = pos_max[a].max(p[a]);
        }
    }
    let mass: Vec<f32> = mass.into_iter().map(|m| m as f32).collect();
    // mDBC normals (`<normals>` with Boundary=2, src/vr/mdbc.rs): GenCase's rule at each
    // wall particle's own h (the maximum orthogonal distance distanceh·h_i), as each zone of
    // a DualSPHysics VRes case gets them at its own dp. With DBC walls they are not needed.
    let bound_nor = match case
        .normals
        .as_ref()
        .filter(|_| case.parameters.boundary == 2)
    {
        Some(nd) => {
            let f = crate::generator::normals::find_geometry(nd, &cand.shapes)?;
            let mut nor = crate::generator::normals::compute_each(f, &kept[..fluid_begin], |i| {
                nd.distanceh * hvar[i] as f64
            });
            shift_normals_to_level(&mut nor, &kept[..fluid_begin], f, &map, dp_min, two_d);
            Some(nor)
        }
        None => None,
    };
    let generated = Generated {
        lattice: cand.lattice.clone(),
        blocks,
        pos: kept,
        rhop,
        constants,
        pos_min,
        pos_max,
        mkboundfirst: cand.mkboundfirst,
        mkfluidfirst: cand.mkfluidfirst,
        floatings: Vec::new(),
        warnings,
        shapes: cand.shapes.clone(),
        bound_nor,
    };
    Ok(VrCase {
        generated,
        map,
        mass,
        hvar,
        relaxed,
        scheme,
    })
}

/// mDBC's wall surface of each resolution level (docs/vr.md §3.7). The lattice has the coarse
/// nodes dp0/2 off the wall surfaces (the mDBC layout), so the refined level's nodes lie at
/// multiples of its dp from them, one on the surface: its wall particles there (the layers'
/// slab starts at the surface, src/generator/shapes/boxes.rs) and its first fluid row one dp
/// inside. Its mDBC surface is then half its dp inside the drawn one, midway between the two,
/// where the volumes of the two rows meet. So each wall particle's normal is lengthened by
/// δ = (dp0 − dp(x))/2 (0 in the coarse region, dp_f/2 in the refined one, smooth across the
/// band), and a particle on the drawn surface, whose normal is zero, gets δ along the mean
/// direction of the normals of the wall particles next to it (within 1.5 finest spacings).
fn shift_normals_to_level(
    nor: &mut [[f32; 3]],
    bound: &[[f64; 3]],
    shapes: &crate::generator::shapes_out::ShapeFile,
    map: &ResolutionMap,
    dp_min: f64,
    two_d: bool,
) {
    let unit = |v: [f64; 3]| {
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        (l > 0.0).then(|| v.map(|c| c / l))
    };
    let orig: Vec<[f64; 3]> = nor.iter().map(|v| v.map(|c| c as f64)).collect();
    let cells = crate::sph::cells::CellList::new(bound, 1.5 * dp_min, two_d);
    for (i, n) in nor.iter_mut().enumerate() {
        let delta = 0.5 * (map.dp0 - map.at(bound[i]).dp);
        if delta <= 1e-9 * map.dp0 {
            continue;
        }
        let dir = match unit(orig[i]) {
            Some(u) => u,
            None => {
                if crate::generator::normals::surface_distance(shapes, bound[i]) > 1e-6 * dp_min {
                    // Beyond the normals' reach (distanceh·h): it stays without one.
                    continue;
                }
                let mut sum = [0.0f64; 3];
                cells.around(bound[i], |j| {
                    let d = [0, 1, 2].map(|a| bound[j][a] - bound[i][a]);
                    let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                    if j != i
                        && r2 <= (1.5 * dp_min).powi(2)
                        && let Some(u) = unit(orig[j])
                    {
                        (0..3).for_each(|a| sum[a] += u[a]);
                    }
                });
                match unit(sum) {
                    Some(u) => u,
                    None => continue,
                }
            }
        };
        let len = (0..3).map(|a| orig[i][a] * dir[a]).sum::<f64>() + delta;
        *n = dir.map(|c| (c * len) as f32);
    }
}

/// Lattice sum Γ = Σ_k W(|k|, h/dp) of a uniform lattice (dp = 1): the same for every level.
pub fn lattice_sum(h_over_dp: f64, two_d: bool) -> f64 {
    use crate::sph::kernel::{Kernel, Wendland};
    let k = Wendland::new(h_over_dp as f32, two_d);
    let n = (2.0 * h_over_dp).ceil() as i64 + 1;
    let mut g = 0.0;
    for a in -n..=n {
        for b in if two_d { 0..=0 } else { -n..=n } {
            for c in -n..=n {
                let r = ((a * a + b * b + c * c) as f64).sqrt();
                if r < 2.0 * h_over_dp {
                    g += k.w(r as f32) as f64;
                }
            }
        }
    }
    g
}

/// Summation density of particle i, `Σ_j m_j W(r_ij, h̄_ij)` (i itself included), over the
/// cell list `cells` of `pos` (cells of at least 2h_max).
pub(super) fn summation(
    cells: &crate::sph::cells::CellList,
    pos: &[[f64; 3]],
    h: &[f32],
    m: &[f64],
    i: usize,
    two_d: bool,
) -> f64 {
    use crate::sph::kernel::{Kernel, Wendland};
    let p = pos[i];
    let mut s = 0.0;
    cells.around(p, |j| {
        let q = pos[j];
        let r = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
        let hb = 0.5 * (h[i] + h[j]);
        if r < 2.0 * hb as f64 {
            s += m[j] * Wendland::new(hb, two_d).w(r as f32) as f64;
        }
    });
    s
}

/// Jacobi sweeps of the mass calibration.
const SWEEPS: usize = 10;

/// Summation-density calibration of the masses (docs/vr.md §4.1): the dithered band holds the
/// map's number density only on average, so where a particle's summation density
/// `ρ_i = Σ_j m_j W(r_ij, h̄_ij)` (fluid and boundary neighbours) differs from the uniform
/// lattice's value `ρ0·Γ` it is scaled, `m_i ← m_i·ρ0Γ/ρ_i` (Jacobi sweeps). Γ = the lattice sum
/// `Σ_k W(|k|dp, h)·dp^d` of the case's h/dp (the same for every level). Every particle whose
/// support sees a change of the map takes part, boundary particles included: a wall or body in
/// the band is dithered like the fluid, and with only the fluid calibrated the fluid next to it
/// made up for the wall's local excess of particles (down to 0.3 m(x) next to a dithered floor;
/// one such particle, carried off by a moving body, sank through a coarse floor). A sum below
/// 0.9·ρ0Γ (a kernel truncated by the free surface or a wall's outer rows) is left alone, so
/// uniform regions keep m(x) exactly. The solver keeps the ratio `c_i = m_i/m(x_i)` of every
/// fluid particle (`Mass` / map) as it moves; boundary particles keep their `Mass`.
fn calibrate_masses(
    pos: &[[f64; 3]],
    h: &[f32],
    mass: &mut [f64],
    two_d: bool,
    h_max: f64,
    target: f64,
) {
    use crate::sph::cells::CellList;
    if pos.is_empty() {
        return;
    }
    let cells = CellList::new(pos, 2.0 * h_max, two_d);
    let sum_w = |i: usize, m: &[f64]| summation(&cells, pos, h, m, i, two_d);
    // Only particles whose kernel support sees a change of the map take part: uniform
    // regions keep m(x) exactly, whatever their walls or free surface do to the sums.
    let dp_map: Vec<f64> = mass.to_vec();
    let varies: Vec<bool> = (0..pos.len())
        .map(|i| {
            let p = pos[i];
            let mut v = false;
            cells.around(p, |j| {
                let q = pos[j];
                let r2 = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2);
                if r2 < 4.0 * h_max * h_max && dp_map[j] != dp_map[i] {
                    v = true;
                }
            });
            v
        })
        .collect();
    for _ in 0..SWEEPS {
        let scale: Vec<f64> = (0..pos.len())
            .map(|i| {
                if !varies[i] {
                    return 1.0;
                }
                let rho = sum_w(i, mass);
                let over = rho > target * (1.0 + 1e-3);
                // A sum below 0.9·ρ0Γ is a truncated kernel (wall, free surface), not a hole.
                let under = rho < target * (1.0 - 1e-3) && rho > 0.9 * target;
                if over || under { target / rho } else { 1.0 }
            })
            .collect();
        for (m, f) in mass.iter_mut().zip(scale) {
            *m *= f;
        }
    }
}

/// Names of the per-particle arrays (format spec §2.4: DualSPHysics's own names for them).
pub const MASS_ARRAY: &str = "Mass";
pub const H_ARRAY: &str = "Hvar";

impl VrCase {
    /// The Case.bi4 item tree: GenCase's layout plus `Mass` and `Hvar` (float, Npok) in
    /// `PART_0000` after the standard arrays.
    pub fn case_bi4_item(&self, case_name: &str, app: &str) -> crate::io::bi4::Item {
        use crate::io::bi4::ArrayData;
        let mut root = self.generated.to_case_bi4(case_name, app).to_item();
        let part = root
            .item_mut(crate::io::case_bi4::PART_ITEM)
            .expect("GenCase layout has PART_0000");
        part.set_array(MASS_ARRAY, ArrayData::Float(self.mass.clone()))
            .set_array(H_ARRAY, ArrayData::Float(self.hvar.clone()));
        root
    }

    /// Writes `<stem>.bi4`, `<stem>.xml` (and the shape files) atomically.
    pub fn write(
        &self,
        case: &CaseDef,
        stem: &std::path::Path,
        date: &str,
    ) -> Result<Vec<std::path::PathBuf>> {
        use crate::io::gencase_save::with_suffix;
        let app = crate::generator::output::app_name();
        let mut written = crate::generator::shapes_out::write_files(stem, &self.generated.shapes)?;
        let p = with_suffix(stem, ".bi4");
        let name = stem
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        crate::io::bi4::write_file(
            &p,
            crate::io::case_bi4::FILE_CODE,
            &self.case_bi4_item(&name, &app),
        )?;
        written.push(p);
        let p = with_suffix(stem, ".xml");
        crate::io::case_xml::write(&p, case, &self.generated, &app, date)?;
        written.push(p);
        Ok(written)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dither_levels_are_lattices() {
        // m = 4: thresholds below 1/4 are the nodes of the lattice twice as fine as the
        // coarsest (indices even), and t(0,0) = 0 is the coarsest lattice alone.
        for i in 0..4 {
            for k in 0..4 {
                let t = bayer2(i, k, 4);
                assert_eq!(t < 1.0 / 16.0, i % 4 == 0 && k % 4 == 0);
                assert_eq!(t < 0.25, i % 2 == 0 && k % 2 == 0, "({i},{k}) {t}");
            }
        }
        // m = 2: the body centre comes second (a quincunx at half density).
        assert_eq!(bayer2(1, 1, 2), 0.25);
        let mut all: Vec<f64> = (0..64)
            .map(|n| bayer3([n % 4, (n / 4) % 4, n / 16], 4))
            .collect();
        assert_eq!(all.iter().filter(|&&t| t < 1.0 / 8.0).count(), 8);
        all.sort_by(f64::total_cmp);
        all.dedup();
        assert_eq!(all.len(), 64, "every threshold once");
    }
}
