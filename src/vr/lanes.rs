//! The batched pair loop of the VR solver (docs/vr.md §2-3), as the uniform solver's
//! src/sph/pair_batch.rs does it for uniform h: the pairs of one particle that pass the
//! support test r < 2h̄_ij are gathered into chunks of [`L`] lanes (structure of arrays: x_ij
//! and what the pair terms read of the neighbour), then the terms of a whole chunk are
//! evaluated by plain loops over fixed-size arrays that LLVM vectorises (SSE2 on the baseline
//! target, 8-wide in the `avx2,fma` build chosen at run time).
//!
//! Each lane evaluates the same sequence of f32 operations as the scalar pair of
//! `VrSim::rates_with` (`vr_pair` then its `body` closure): the kernel at h̄_ij
//! ([`wendland_pair`]), the symmetric gradient with its grad-h part
//! ([`symmetric_gradient`], with `MAP`), continuity with the grad-h term and S_CE (§3.2),
//! pressure, artificial viscosity, density diffusion (fluid neighbours only) and S_ME (§3.3).
//! So every pair term is bitwise the scalar one; only the order of the sums differs (lane t
//! sums the pairs t, t + L, ... of the particle's list, the lanes are added once in a fixed
//! tree). Branches become selects: the viscosity coefficient and the DDT mask on the
//! neighbour's kind. The padding of the last chunk has zero mass, zero x_ij, zero rates and
//! h = 1, which makes every term it gives an exact zero (each carries m_j, or x_ij, or S_CE's
//! rate) while all its intermediate values stay finite.
//!
//! Density diffusion (DensityDT 2, 3) takes the binomial series of `sph::physics::
//! pow1p_minus1` in the lanes; where a pair's x = DDTgz·Δz is beyond the series' bound (a
//! case where `sph::physics::series_ok` fails: shallow tanks with a low c0), that pair's term
//! is left out of the lanes and computed by the scalar `Ddt::term` (with `powf`) afterwards.
//!
//! With KGC (docs/vr.md §8) the fluid particles take [`corrected_on`]: the same lanes with
//! the neighbours' carried coefficients in coefficient lanes ([`KChunk`], gathered next to
//! the chunks), the corrected continuity and conservative pressure terms of the scalar loop,
//! and the moment sums of the next evaluation's coefficients ([`SumLanes`], single precision
//! as the scalar `kgc_coeffs` sums them); [`moments_on`] gives the moments alone, for an
//! evaluation without carried coefficients.
use super::solver::{continuity_term, pair_kernel, pair_of};
use crate::kgc::correction::Correction;
use crate::kgc::gradient::Coeffs32;
use crate::kgc::lanes::{KChunk, L, MomentSums, SumLanes, hsum};
use crate::kgc::pressure::pressure_pair;
use crate::sph::cells::{CellGrid, CellRanges, for_neighbour_rows};
use crate::sph::physics::{Artificial, Ddt, PairConsts, SERIES_BOUND, Viscosity, keep_if};

/// L pairs of one particle: x_ij (f32 from the f64 positions, as the scalar pair) and the
/// neighbour's state.
#[derive(Clone, Copy)]
#[repr(C, align(32))]
pub(super) struct Chunk {
    dx: [[f32; L]; 3],
    vel: [[f32; L]; 3],
    /// ∇h_j (read with `MAP` only).
    gh: [[f32; L]; 3],
    h: [f32; L],
    mass: [f32; L],
    rhop: [f32; L],
    inv_rho: [f32; L],
    press: [f32; L],
    /// v_j·∇h_j and v_j·∇m_j (`MAP` only; zero for boundary particles).
    rate_h: [f32; L],
    rate_m: [f32; L],
    bound: [bool; L],
}

impl Chunk {
    /// The padding lane (see the module text: all its terms are exact zeros).
    const PAD: Chunk = Chunk {
        dx: [[0.0; L]; 3],
        vel: [[0.0; L]; 3],
        gh: [[0.0; L]; 3],
        h: [1.0; L],
        mass: [0.0; L],
        rhop: [1.0; L],
        inv_rho: [1.0; L],
        press: [0.0; L],
        rate_h: [0.0; L],
        rate_m: [0.0; L],
        bound: [false; L],
    };
}

/// What the lanes read of the particles (the solver's arrays of this evaluation).
pub(super) struct Nb<'a> {
    pub pos: &'a [[f64; 3]],
    pub vel: &'a [[f32; 3]],
    pub rhop: &'a [f32],
    pub h: &'a [f32],
    pub mass: &'a [f32],
    pub grad_h: &'a [[f32; 3]],
    pub press: &'a [f32],
    pub inv_rho: &'a [f32],
    /// (v·∇h, v·∇m) per particle with `MAP`, else empty.
    pub rate: &'a [(f32, f32)],
    /// The KGC coefficients of this evaluation, one per particle (the identity for boundary
    /// particles); empty without KGC.
    pub kgc: &'a [Coeffs32],
    pub npb: usize,
}

/// The focal particle i of a lane loop.
#[derive(Clone, Copy)]
pub(super) struct Focal {
    pub vel: [f32; 3],
    pub rho: f32,
    pub h: f32,
    pub gh: [f32; 3],
    pub rate_h: f32,
    pub press: f32,
    pub inv_rho: f32,
    pub inv_mass: f32,
    /// i's KGC coefficients of this evaluation (read by [`corrected_on`] only).
    pub kgc: Coeffs32,
}

/// The sums of one fluid particle (as the scalar loop's accumulators).
#[derive(Clone, Copy, Default)]
pub(super) struct Sums {
    pub ace: [f32; 3],
    pub ar: f32,
    pub ar_ddt: f32,
    pub near_bound: bool,
    pub visc_dt: f32,
}

/// The positions (f32) and h of the particles in cell order, for the candidate filter of
/// [`Lanes::gather`]: the cells' candidates are contiguous there, so that their distances
/// vectorise (the uniform solver keeps its particles sorted by cell for the same reason).
pub(super) struct Sorted {
    x: Vec<f32>,
    y: Vec<f32>,
    z: Vec<f32>,
    h: Vec<f32>,
    /// The filter's absolute margin: a few ulps of the largest coordinate, above the f32
    /// rounding of the positions and of x_ij.
    margin: f32,
}

impl Sorted {
    /// `order[k]`: the particle at place k of the cell order.
    pub(super) fn new(pos: &[[f64; 3]], h: &[f32], order: &[u32]) -> Sorted {
        let n = order.len();
        let (mut x, mut y, mut z, mut hs) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        let mut ext = 0.0f64;
        for &j in order {
            let p = pos[j as usize];
            x.push(p[0] as f32);
            y.push(p[1] as f32);
            z.push(p[2] as f32);
            hs.push(h[j as usize]);
            ext = ext.max(p[0].abs()).max(p[1].abs()).max(p[2].abs());
        }
        Sorted {
            x,
            y,
            z,
            h: hs,
            margin: (8.0 * f32::EPSILON as f64 * ext) as f32,
        }
    }
}

/// The lane buffer of one worker (kept between particles to reuse the memory).
#[derive(Default)]
pub(super) struct Lanes {
    chunks: Vec<Chunk>,
    /// The neighbours' KGC coefficients, lane for lane with `chunks` (gathered `WITH_K`).
    kchunks: Vec<KChunk>,
    /// Places (in cell order) of the candidates that pass the filter.
    buf: Vec<u32>,
}

/// Candidate filter: writes to `buf[..n]` the places `lo..hi` (cell order) whose f32 distance
/// to `q` passes (h_i + h_j)(1 + 1e-4) + margin, a superset of the pairs within
/// 2h̄_ij = h_i + h_j (the exact test on the f64 positions follows). The distances and
/// compares of 8 candidates at a time vectorise; one write per passing candidate.
#[inline(always)]
fn filter(s: &Sorted, lo: usize, hi: usize, q: [f32; 3], h_i: f32, buf: &mut Vec<u32>) -> usize {
    const C: usize = 8;
    let len = hi - lo;
    if buf.len() < len {
        buf.resize(len, 0);
    }
    let out = &mut buf[..len];
    let (xs, ys, zs, hs) = (&s.x[lo..hi], &s.y[lo..hi], &s.z[lo..hi], &s.h[lo..hi]);
    let pass = |t: usize| {
        let d = [q[0] - xs[t], q[1] - ys[t], q[2] - zs[t]];
        let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        let reach = (h_i + hs[t]) * (1.0 + 1e-4) + s.margin;
        r2 <= reach * reach
    };
    let mut n = 0;
    let mut base = 0;
    // In every write n <= (candidate offset) < len: in bounds.
    while base + C <= len {
        let mut m = 0u32;
        for t in 0..C {
            m |= (pass(base + t) as u32) << t;
        }
        while m != 0 {
            let t = m.trailing_zeros() as usize;
            out[n] = (lo + base + t) as u32;
            n += 1;
            m &= m - 1;
        }
        base += C;
    }
    for t in base..len {
        out[n] = (lo + t) as u32;
        n += pass(t) as usize;
    }
    n
}

impl Lanes {
    /// Gathers the pairs of particle i over the cells of `g` around its cell `c` (the same
    /// candidates and the same rejection as the scalar `vr_pair`: j ≠ i, no boundary pair,
    /// r² < 4h̄² and r² ≥ 1e-18) and returns them as whole chunks, the tail padded, and with
    /// `WITH_K` the neighbours' coefficients `nb.kgc` in as many coefficient chunks (`TWO_D`:
    /// without y, [`KChunk::set`]; else the second slice is empty).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn gather<const MAP: bool, const WITH_K: bool, const TWO_D: bool>(
        &mut self,
        nb: &Nb,
        sorted: &Sorted,
        i: usize,
        g: &CellGrid,
        ranges: &CellRanges,
        order: &[u32],
        c: [usize; 3],
    ) -> (&[Chunk], &[KChunk]) {
        let (pi, hi, npb) = (nb.pos[i], nb.h[i], nb.npb);
        let q = [pi[0] as f32, pi[1] as f32, pi[2] as f32];
        let bound_i = i < npb;
        let mut n = 0usize;
        let (chunks, kchunks, buf) = (&mut self.chunks, &mut self.kchunks, &mut self.buf);
        for_neighbour_rows(g, ranges, c, |rg, _shift| {
            let m = filter(sorted, rg.start, rg.end, q, hi, buf);
            for &k in &buf[..m] {
                let j = order[k as usize] as usize;
                if j == i || (bound_i && j < npb) {
                    continue;
                }
                let pj = nb.pos[j];
                let dx = [
                    (pi[0] - pj[0]) as f32,
                    (pi[1] - pj[1]) as f32,
                    (pi[2] - pj[2]) as f32,
                ];
                let r2 = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
                let hj = nb.h[j];
                let hb = 0.5 * (hi + hj);
                if r2 >= 4.0 * hb * hb || r2 < 1e-18 {
                    continue;
                }
                let (k, t) = (n / L, n % L);
                if k == chunks.len() {
                    chunks.push(Chunk::PAD);
                }
                if WITH_K {
                    if k == kchunks.len() {
                        kchunks.push(KChunk::IDENTITY);
                    }
                    kchunks[k].set::<TWO_D>(t, &nb.kgc[j]);
                }
                let ch = &mut chunks[k];
                let (v, gh) = (nb.vel[j], nb.grad_h[j]);
                for a in 0..3 {
                    ch.dx[a][t] = dx[a];
                    ch.vel[a][t] = v[a];
                    if MAP {
                        ch.gh[a][t] = gh[a];
                    }
                }
                ch.h[t] = hj;
                ch.mass[t] = nb.mass[j];
                ch.rhop[t] = nb.rhop[j];
                ch.inv_rho[t] = nb.inv_rho[j];
                ch.press[t] = nb.press[j];
                if MAP {
                    (ch.rate_h[t], ch.rate_m[t]) = nb.rate[j];
                }
                ch.bound[t] = j < npb;
                n += 1;
            }
        });
        let nc = n.div_ceil(L);
        if !n.is_multiple_of(L) {
            let (last, pad) = (&mut chunks[nc - 1], Chunk::PAD);
            for t in n % L..L {
                for a in 0..3 {
                    last.dx[a][t] = pad.dx[a][t];
                    last.vel[a][t] = pad.vel[a][t];
                    last.gh[a][t] = pad.gh[a][t];
                }
                last.h[t] = pad.h[t];
                last.mass[t] = pad.mass[t];
                last.rhop[t] = pad.rhop[t];
                last.inv_rho[t] = pad.inv_rho[t];
                last.press[t] = pad.press[t];
                last.rate_h[t] = pad.rate_h[t];
                last.rate_m[t] = pad.rate_m[t];
                last.bound[t] = pad.bound[t];
                if WITH_K {
                    // The padding's terms carry m_j = 0; finite coefficients keep them 0.
                    kchunks[nc - 1].set::<TWO_D>(t, &Coeffs32::IDENTITY);
                }
            }
        }
        let nk = if WITH_K { nc } else { 0 };
        (&self.chunks[..nc], &self.kchunks[..nk])
    }
}

/// The kernel, x_ij, r² and the pair gradient ∇̄W_ij of lane t (the scalar `vr_pair`):
/// (dx, r2, h̄, W, fac, ∂W/∂h, ∇̄W).
#[inline(always)]
#[allow(clippy::type_complexity)]
fn lane_geo<const MAP: bool, const TWO_D: bool>(
    fi: &Focal,
    ch: &Chunk,
    t: usize,
) -> ([f32; 3], f32, f32, f32, f32, f32, [f32; 3]) {
    let dx = [ch.dx[0][t], ch.dx[1][t], ch.dx[2][t]];
    let r2 = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
    let hb = 0.5 * (fi.h + ch.h[t]);
    let ghj = [ch.gh[0][t], ch.gh[1][t], ch.gh[2][t]];
    let (w, fac, dwdh, fr) = pair_kernel::<MAP>(dx, r2, hb, TWO_D, fi.gh, ghj);
    (dx, r2, hb, w, fac, dwdh, fr)
}

/// The sums of fluid particle i over its pairs (`chunks`): momentum (pressure, artificial
/// viscosity, S_ME with `MAP`), continuity (with the grad-h term and S_CE with `MAP`), the
/// density diffusion of fluid neighbours (the series form) and the dt term (docs/vr.md
/// §3.2-3.4).
#[inline(always)]
fn fluid_lanes<D: Ddt, const MAP: bool, const TWO_D: bool, const SERIES: bool>(
    base: &PairConsts,
    ddt_value: f32,
    ddt: &D,
    fi: &Focal,
    chunks: &[Chunk],
) -> Sums {
    let mut ace = [[0.0f32; L]; 3];
    let mut ar = [0.0f32; L];
    let mut ar_ddt = [0.0f32; L];
    let mut vd = [0.0f32; L];
    let mut any = [false; L];
    let mut late = [false; L];
    let vi = fi.vel;
    for ch in chunks {
        for t in 0..L {
            let (dx, r2, hb, w, fac, dwdh, fr) = lane_geo::<MAP, TWO_D>(fi, ch, t);
            let vj = [ch.vel[0][t], ch.vel[1][t], ch.vel[2][t]];
            let dv = [vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]];
            let (mj, rhoj) = (ch.mass[t], ch.rhop[t]);
            let vdot = dv[0] * dx[0] + dv[1] * dx[1] + dv[2] * dx[2];
            let vgm = ch.rate_m[t];
            let vgh = fi.rate_h + ch.rate_h[t];
            ar[t] += continuity_term::<MAP>(mj, fac, vdot, dwdh, vgh, vgm, w);
            let inv_rho_j = ch.inv_rho[t];
            let rr = fi.inv_rho * inv_rho_j;
            let pfac = -mj * (fi.press + ch.press[t]) * rr;
            for a in 0..3 {
                ace[a][t] += pfac * fr[a];
            }
            let bound_j = ch.bound[t];
            let (pc, pair) = pair_of(
                base, ddt_value, hb, dx, r2, fr, dv, vdot, fi.rho, rhoj, inv_rho_j, mj,
            );
            let visco = if bound_j {
                pc.visco_bound
            } else {
                pc.visco_fluid
            };
            let av = Artificial.ace(&pc, visco, &pair);
            for a in 0..3 {
                ace[a][t] += av[a];
            }
            vd[t] = vd[t].max(hb * vdot.abs() * pair.inv_r2eta);
            if D::ENABLED {
                any[t] |= bound_j;
                let term = if SERIES || !D::POWF {
                    keep_if(!bound_j, ddt.term_series(&pc, &pair, dx[2]))
                } else {
                    // The series where `pow1p_minus1` takes it; the other pairs are left to
                    // `ddt_beyond_series` (their `powf` has no lane form).
                    let ok = series_holds(base, dx[2]);
                    late[t] |= !bound_j && !ok;
                    keep_if(!bound_j && ok, ddt.term_series(&pc, &pair, dx[2]))
                };
                ar_ddt[t] += term;
            }
            if MAP {
                // S_ME; a boundary neighbour's rate v_j·∇m_j is zero, so its term is an exact
                // zero, as the scalar loop's skip.
                let s = -(mj * inv_rho_j) * vgm * w * fi.inv_mass;
                for a in 0..3 {
                    ace[a][t] += s * vj[a];
                }
            }
        }
    }
    let mut ar_ddt = hsum(ar_ddt);
    if !SERIES && D::POWF && late.iter().any(|&b| b) {
        ar_ddt += ddt_beyond_series::<D, MAP, TWO_D>(base, ddt_value, ddt, fi, chunks);
    }
    Sums {
        ace: ace.map(hsum),
        ar: hsum(ar),
        ar_ddt,
        near_bound: any.iter().any(|&b| b),
        visc_dt: vd.iter().fold(0.0f32, |m, &x| m.max(x)),
    }
}

/// The sums of KGC-corrected fluid particle i over its pairs (`chunks`, the neighbours'
/// coefficients in `kc`), as the scalar loop's `body` with `corrected` (docs/vr.md §8.1):
/// the continuity term with the blended gradient Gᵠ_ij = ñ_i∘∇̄W_ij + ã_i W_ij (with `MAP` the
/// rest of the grad-h term and S_CE as without KGC), the conservative pressure term
/// m_j (p_i Gᵠ_ij − p_j Gᵠ_ji)/(ρ_i ρ_j) of src/kgc/pressure.rs, the uncorrected viscosity,
/// density diffusion and S_ME of [`fluid_lanes`]; and the moment sums of i at this state
/// (V_j = m_j/ρ_j, W(r, h̄_ij), ∇̄W_ij) for its next coefficients.
#[inline(always)]
fn corrected_lanes<
    D: Ddt,
    C: Correction,
    const MAP: bool,
    const TWO_D: bool,
    const SERIES: bool,
>(
    base: &PairConsts,
    ddt_value: f32,
    ddt: &D,
    fi: &Focal,
    chunks: &[Chunk],
    kc: &[KChunk],
) -> (Sums, MomentSums) {
    let mut ace = [[0.0f32; L]; 3];
    let mut ar = [0.0f32; L];
    let mut ar_ddt = [0.0f32; L];
    let mut vd = [0.0f32; L];
    let mut any = [false; L];
    let mut late = [false; L];
    let mut m = SumLanes::default();
    let (vi, ki, ghi) = (fi.vel, &fi.kgc, fi.gh);
    for (ch, kc) in chunks.iter().zip(kc) {
        for t in 0..L {
            let (dx, r2, hb, w, _, dwdh, fr) = lane_geo::<MAP, TWO_D>(fi, ch, t);
            let vj = [ch.vel[0][t], ch.vel[1][t], ch.vel[2][t]];
            let dv = [vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]];
            let (mj, rhoj) = (ch.mass[t], ch.rhop[t]);
            let inv_rho_j = ch.inv_rho[t];
            // The moments: V_j W and V_j ∇̄W_ij.
            let v = mj * inv_rho_j;
            m.add::<C, TWO_D>(t, w * v, [v * fr[0], v * fr[1], v * fr[2]], dx);
            // In 2D the y coefficients are not gathered and read as 0: they multiply
            // ∇ʸW = 0 and W (with ãʸ = 0), so the terms are unchanged.
            let y = |v: &[[f32; L]; 3]| if TWO_D { 0.0 } else { v[1][t] };
            let kj = Coeffs32 {
                n: [kc.n[0][t], y(&kc.n), kc.n[2][t]],
                a: [kc.a[0][t], y(&kc.a), kc.a[2][t]],
            };
            let gk = ki.weight(fr, w);
            let vg = dv[0] * gk[0] + dv[1] * gk[1] + dv[2] * gk[2];
            if MAP {
                let ghj = [ch.gh[0][t], ch.gh[1][t], ch.gh[2][t]];
                let vgh = fi.rate_h + ch.rate_h[t];
                let vdh = dv[0] * (ghi[0] - ghj[0])
                    + dv[1] * (ghi[1] - ghj[1])
                    + dv[2] * (ghi[2] - ghj[2]);
                ar[t] += mj * (vg + dwdh * (0.5 * vgh - 0.25 * vdh)) + ch.rate_m[t] * w;
            } else {
                ar[t] += mj * vg;
            }
            let rr = fi.inv_rho * inv_rho_j;
            let pp = pressure_pair(fi.press * rr, ch.press[t] * rr, gk, &kj, fr, w);
            for a in 0..3 {
                ace[a][t] -= mj * pp[a];
            }
            let vdot = dv[0] * dx[0] + dv[1] * dx[1] + dv[2] * dx[2];
            let bound_j = ch.bound[t];
            let (pc, pair) = pair_of(
                base, ddt_value, hb, dx, r2, fr, dv, vdot, fi.rho, rhoj, inv_rho_j, mj,
            );
            let visco = if bound_j {
                pc.visco_bound
            } else {
                pc.visco_fluid
            };
            let av = Artificial.ace(&pc, visco, &pair);
            for a in 0..3 {
                ace[a][t] += av[a];
            }
            vd[t] = vd[t].max(hb * vdot.abs() * pair.inv_r2eta);
            if D::ENABLED {
                any[t] |= bound_j;
                let term = if SERIES || !D::POWF {
                    keep_if(!bound_j, ddt.term_series(&pc, &pair, dx[2]))
                } else {
                    let ok = series_holds(base, dx[2]);
                    late[t] |= !bound_j && !ok;
                    keep_if(!bound_j && ok, ddt.term_series(&pc, &pair, dx[2]))
                };
                ar_ddt[t] += term;
            }
            if MAP {
                let s = -(mj * inv_rho_j) * ch.rate_m[t] * w * fi.inv_mass;
                for a in 0..3 {
                    ace[a][t] += s * vj[a];
                }
            }
        }
    }
    let mut ar_ddt = hsum(ar_ddt);
    if !SERIES && D::POWF && late.iter().any(|&b| b) {
        ar_ddt += ddt_beyond_series::<D, MAP, TWO_D>(base, ddt_value, ddt, fi, chunks);
    }
    let sums = Sums {
        ace: ace.map(hsum),
        ar: hsum(ar),
        ar_ddt,
        near_bound: any.iter().any(|&b| b),
        visc_dt: vd.iter().fold(0.0f32, |m, &x| m.max(x)),
    };
    (sums, m.reduce::<C, TWO_D>())
}

/// The moment sums of fluid particle i over its pairs (`chunks`) alone, as
/// [`corrected_lanes`] sums them: the coefficients of an evaluation that has none carried.
#[inline(always)]
fn moment_lanes<C: Correction, const MAP: bool, const TWO_D: bool>(
    fi: &Focal,
    chunks: &[Chunk],
) -> MomentSums {
    let mut m = SumLanes::default();
    for ch in chunks {
        for t in 0..L {
            let (dx, _, _, w, _, _, fr) = lane_geo::<MAP, TWO_D>(fi, ch, t);
            let v = ch.mass[t] * ch.inv_rho[t];
            m.add::<C, TWO_D>(t, w * v, [v * fr[0], v * fr[1], v * fr[2]], dx);
        }
    }
    m.reduce::<C, TWO_D>()
}

/// Whether `pow1p_minus1` takes its series for the pair's x = DDTgz·Δz (the scalar test).
#[inline(always)]
fn series_holds(c: &PairConsts, dz: f32) -> bool {
    let x = c.ddt_gz * dz;
    x.abs() < SERIES_BOUND && c.inv_gamma > 0.0 && c.inv_gamma <= 1.0
}

/// The density-diffusion terms the lanes left out (fluid pairs where [`series_holds`] fails),
/// each as the scalar loop computes it (`Ddt::term`, with `powf`), summed in the pairs'
/// order. Only where some pair of the particle needs it; rare in the tanks surge runs (the
/// near-vertical pairs at the edge of the coarse support of a shallow, low-c0 tank).
#[inline(never)]
fn ddt_beyond_series<D: Ddt, const MAP: bool, const TWO_D: bool>(
    base: &PairConsts,
    ddt_value: f32,
    ddt: &D,
    fi: &Focal,
    chunks: &[Chunk],
) -> f32 {
    let mut sum = 0.0f32;
    let vi = fi.vel;
    for ch in chunks {
        for t in 0..L {
            if ch.bound[t] || series_holds(base, ch.dx[2][t]) {
                continue;
            }
            let (dx, r2, hb, _, _, _, fr) = lane_geo::<MAP, TWO_D>(fi, ch, t);
            let dv = [
                vi[0] - ch.vel[0][t],
                vi[1] - ch.vel[1][t],
                vi[2] - ch.vel[2][t],
            ];
            let vdot = dv[0] * dx[0] + dv[1] * dx[1] + dv[2] * dx[2];
            let (rhoj, inv_rho_j, mj) = (ch.rhop[t], ch.inv_rho[t], ch.mass[t]);
            let (pc, pair) = pair_of(
                base, ddt_value, hb, dx, r2, fr, dv, vdot, fi.rho, rhoj, inv_rho_j, mj,
            );
            sum += ddt.term(&pc, &pair, dx[2]);
        }
    }
    sum
}

/// dρ/dt of boundary particle i over its fluid pairs (`chunks`; §3.2, DBC).
// The lane index t reads every field of the chunk: a plain index loop is what vectorises.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn bound_lanes<const MAP: bool, const TWO_D: bool>(fi: &Focal, chunks: &[Chunk]) -> f32 {
    let mut ar = [0.0f32; L];
    let vi = fi.vel;
    for ch in chunks {
        for t in 0..L {
            let (dx, _, _, w, fac, dwdh, _) = lane_geo::<MAP, TWO_D>(fi, ch, t);
            let dv = [
                vi[0] - ch.vel[0][t],
                vi[1] - ch.vel[1][t],
                vi[2] - ch.vel[2][t],
            ];
            let vdot = dv[0] * dx[0] + dv[1] * dx[1] + dv[2] * dx[2];
            let (vgh, vgm) = (fi.rate_h + ch.rate_h[t], ch.rate_m[t]);
            ar[t] += continuity_term::<MAP>(ch.mass[t], fac, vdot, dwdh, vgh, vgm, w);
        }
    }
    hsum(ar)
}

/// [`fluid_lanes`] in the form `avx2` (the `avx2,fma` build; true only where the CPU has
/// them) or the baseline one, for a 2D or 3D case. The lane loops are separate, not inlined
/// functions, as in src/sph/pair_batch.rs (inlined into the whole particle loop the optimiser
/// kept them scalar).
#[inline(always)]
pub(super) fn fluid_on<D: Ddt, const MAP: bool, const SERIES: bool>(
    avx2: bool,
    two_d: bool,
    base: &PairConsts,
    ddt_value: f32,
    ddt: &D,
    fi: &Focal,
    chunks: &[Chunk],
) -> Sums {
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: `avx2` is set only where the CPU was detected to have avx2 and fma.
        return unsafe {
            if two_d {
                fluid_avx2::<D, MAP, true, SERIES>(base, ddt_value, ddt, fi, chunks)
            } else {
                fluid_avx2::<D, MAP, false, SERIES>(base, ddt_value, ddt, fi, chunks)
            }
        };
    }
    if two_d {
        fluid_base::<D, MAP, true, SERIES>(base, ddt_value, ddt, fi, chunks)
    } else {
        fluid_base::<D, MAP, false, SERIES>(base, ddt_value, ddt, fi, chunks)
    }
}

#[inline(never)]
fn fluid_base<D: Ddt, const MAP: bool, const TWO_D: bool, const SERIES: bool>(
    base: &PairConsts,
    ddt_value: f32,
    ddt: &D,
    fi: &Focal,
    chunks: &[Chunk],
) -> Sums {
    fluid_lanes::<D, MAP, TWO_D, SERIES>(base, ddt_value, ddt, fi, chunks)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline(never)]
fn fluid_avx2<D: Ddt, const MAP: bool, const TWO_D: bool, const SERIES: bool>(
    base: &PairConsts,
    ddt_value: f32,
    ddt: &D,
    fi: &Focal,
    chunks: &[Chunk],
) -> Sums {
    fluid_lanes::<D, MAP, TWO_D, SERIES>(base, ddt_value, ddt, fi, chunks)
}

/// [`bound_lanes`] in the form `avx2` (see [`fluid_on`]).
#[inline(always)]
pub(super) fn bound_on<const MAP: bool>(
    avx2: bool,
    two_d: bool,
    fi: &Focal,
    chunks: &[Chunk],
) -> f32 {
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: `avx2` is set only where the CPU was detected to have avx2 and fma.
        return unsafe {
            if two_d {
                bound_avx2::<MAP, true>(fi, chunks)
            } else {
                bound_avx2::<MAP, false>(fi, chunks)
            }
        };
    }
    if two_d {
        bound_base::<MAP, true>(fi, chunks)
    } else {
        bound_base::<MAP, false>(fi, chunks)
    }
}

#[inline(never)]
fn bound_base<const MAP: bool, const TWO_D: bool>(fi: &Focal, chunks: &[Chunk]) -> f32 {
    bound_lanes::<MAP, TWO_D>(fi, chunks)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline(never)]
fn bound_avx2<const MAP: bool, const TWO_D: bool>(fi: &Focal, chunks: &[Chunk]) -> f32 {
    bound_lanes::<MAP, TWO_D>(fi, chunks)
}

/// [`corrected_lanes`] in the form `avx2` (see [`fluid_on`]); `kc` from
/// [`Lanes::gather`] with `WITH_K` and the same `two_d`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn corrected_on<D: Ddt, C: Correction, const MAP: bool, const SERIES: bool>(
    avx2: bool,
    two_d: bool,
    base: &PairConsts,
    ddt_value: f32,
    ddt: &D,
    fi: &Focal,
    chunks: &[Chunk],
    kc: &[KChunk],
) -> (Sums, MomentSums) {
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: `avx2` is set only where the CPU was detected to have avx2 and fma.
        return unsafe {
            if two_d {
                corrected_avx2::<D, C, MAP, true, SERIES>(base, ddt_value, ddt, fi, chunks, kc)
            } else {
                corrected_avx2::<D, C, MAP, false, SERIES>(base, ddt_value, ddt, fi, chunks, kc)
            }
        };
    }
    if two_d {
        corrected_base::<D, C, MAP, true, SERIES>(base, ddt_value, ddt, fi, chunks, kc)
    } else {
        corrected_base::<D, C, MAP, false, SERIES>(base, ddt_value, ddt, fi, chunks, kc)
    }
}

#[inline(never)]
fn corrected_base<D: Ddt, C: Correction, const MAP: bool, const TWO_D: bool, const SERIES: bool>(
    base: &PairConsts,
    ddt_value: f32,
    ddt: &D,
    fi: &Focal,
    chunks: &[Chunk],
    kc: &[KChunk],
) -> (Sums, MomentSums) {
    corrected_lanes::<D, C, MAP, TWO_D, SERIES>(base, ddt_value, ddt, fi, chunks, kc)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline(never)]
fn corrected_avx2<D: Ddt, C: Correction, const MAP: bool, const TWO_D: bool, const SERIES: bool>(
    base: &PairConsts,
    ddt_value: f32,
    ddt: &D,
    fi: &Focal,
    chunks: &[Chunk],
    kc: &[KChunk],
) -> (Sums, MomentSums) {
    corrected_lanes::<D, C, MAP, TWO_D, SERIES>(base, ddt_value, ddt, fi, chunks, kc)
}

/// [`moment_lanes`] in the form `avx2` (see [`fluid_on`]).
#[inline(always)]
pub(super) fn moments_on<C: Correction, const MAP: bool>(
    avx2: bool,
    two_d: bool,
    fi: &Focal,
    chunks: &[Chunk],
) -> MomentSums {
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: `avx2` is set only where the CPU was detected to have avx2 and fma.
        return unsafe {
            if two_d {
                moments_avx2::<C, MAP, true>(fi, chunks)
            } else {
                moments_avx2::<C, MAP, false>(fi, chunks)
            }
        };
    }
    if two_d {
        moments_base::<C, MAP, true>(fi, chunks)
    } else {
        moments_base::<C, MAP, false>(fi, chunks)
    }
}

#[inline(never)]
fn moments_base<C: Correction, const MAP: bool, const TWO_D: bool>(
    fi: &Focal,
    chunks: &[Chunk],
) -> MomentSums {
    moment_lanes::<C, MAP, TWO_D>(fi, chunks)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline(never)]
fn moments_avx2<C: Correction, const MAP: bool, const TWO_D: bool>(
    fi: &Focal,
    chunks: &[Chunk],
) -> MomentSums {
    moment_lanes::<C, MAP, TWO_D>(fi, chunks)
}
