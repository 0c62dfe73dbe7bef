//! The batched pair evaluation of the uncorrected interaction (formulation spec §6): the
//! candidates of one particle that pass the filter are gathered into chunks of [`L`] lanes
//! (structure of arrays: r_ij and the neighbour's [`NbData`] fields), then the pair terms of a
//! whole chunk are evaluated by plain loops over fixed-size arrays that LLVM vectorises
//! (SSE2 on the baseline target, 8-wide AVX2 in the `target_feature` entries of
//! src/sph/interaction.rs). Branches become selects: a lane beyond 2h or at r = 0 (and the
//! padding of the last chunk) gives a zero contribution, the cubic kernel evaluates both arms
//! ([`Kernel::fac_tensile_sel`]), artificial viscosity masks on v_ij·r_ij < 0
//! ([`super::physics::Artificial`], [`keep_if`]: a select arm with a division would be sunk
//! into a branch by the optimiser, and the loop would then stay scalar), and the DDT term is the binomial series (a polynomial).
//!
//! Each pair term is the same sequence of f32 operations as the scalar path
//! (`pair_geo` + `pair_from` + `pair_terms`), so every term is bitwise the scalar one; only
//! the summation order differs: lane t sums the pairs t, t + L, t + 2L, ... of the particle's
//! candidate list, and the lanes are added once per particle in a fixed tree. The order
//! depends only on the particle's neighbour list, not on the thread count. Without FMA
//! contraction (Rust never contracts a·b + c), the SSE2 and AVX2 builds give identical bits.
//!
//! Not batched (the scalar path stays): laminar+SPS, shifting and Fourtakas DDT with `powf`
//! (when the series bound of [`super::physics::series_ok`] fails); see [`supported`]. The
//! corrected solver's particles (KGC) use the same chunks, lane geometry and dispatch
//! ([`LaneBody`], [`run_on`]) in src/sph/kgc_batch.rs.
use super::interaction::{Acc, Ctx, FocalI, NbData, Row, Soa, filter};
use super::kernel::Kernel;
use super::physics::{Ddt, Pair, PairConsts, Viscosity, keep_if};
use crate::kgc::gradient::Coeffs32;

pub(super) use crate::kgc::lanes::{KChunk, L, hsum};

/// Whether the combination of options has a batched form (a compile-time constant), for the
/// uncorrected loop here and the corrected one of src/sph/kgc_batch.rs alike.
pub(super) const fn supported<V: Viscosity, D: Ddt, const SHIFT: bool, const SERIES: bool>() -> bool
{
    !V::SPS && !SHIFT && (SERIES || !D::POWF)
}

/// L pairs of one particle: r_ij (f32, from the f64 positions and the row's image shift, as
/// `pair_geo` computes it) and what the pair terms read of the neighbours.
#[derive(Clone, Copy)]
#[repr(C, align(32))]
pub(super) struct Chunk {
    pub(super) dx: [[f32; L]; 3],
    pub(super) vel: [[f32; L]; 3],
    pub(super) rhop: [f32; L],
    pub(super) inv_rho: [f32; L],
    pub(super) p_rho: [f32; L],
    pub(super) tensile: [f32; L],
}

/// A padding lane: r far beyond 2h (masked out), every other value finite so that the
/// masked arithmetic stays finite.
const PAD_DX: f32 = 1.0e10;

impl Chunk {
    const PAD: Chunk = Chunk {
        dx: [[PAD_DX; L], [0.0; L], [0.0; L]],
        vel: [[0.0; L]; 3],
        rhop: [1.0; L],
        inv_rho: [1.0; L],
        p_rho: [0.0; L],
        tensile: [0.0; L],
    };

    #[inline(always)]
    fn set(&mut self, t: usize, dx: [f32; 3], d: &NbData) {
        for (k, (&x, &v)) in dx.iter().zip(&d.vel).enumerate() {
            self.dx[k][t] = x;
            self.vel[k][t] = v;
        }
        self.rhop[t] = d.rhop;
        self.inv_rho[t] = d.inv_rho;
        self.p_rho[t] = d.p_rho;
        self.tensile[t] = d.tensile;
    }
}

/// The lane buffer of one worker (kept between particles to reuse the memory).
#[derive(Default)]
pub(super) struct Lanes {
    chunks: Vec<Chunk>,
    kchunks: Vec<KChunk>,
    n: usize,
}

impl Lanes {
    /// Gathers the candidates of `rows` for the particle at `pi` (f32 copy `pfi` for the
    /// filter) and returns them as whole chunks, the tail padded.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn gather(
        &mut self,
        pf: &Soa,
        pos: &[[f64; 3]],
        nb: &[NbData],
        pi: [f64; 3],
        pfi: [f32; 3],
        rows: &[Row],
        thr: f32,
        buf: &mut Vec<u32>,
    ) -> &[Chunk] {
        self.fill::<false, false>(pf, pos, nb, &[], pi, pfi, rows, thr, buf);
        &self.chunks[..self.n.div_ceil(L)]
    }

    /// [`Lanes::gather`] with the neighbours' KGC coefficients `kgc` (one per particle) in
    /// lanes of the same order (`TWO_D`: without their y components, see [`KChunk::set`]).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn gather_with_coeffs<const TWO_D: bool>(
        &mut self,
        pf: &Soa,
        pos: &[[f64; 3]],
        nb: &[NbData],
        kgc: &[Coeffs32],
        pi: [f64; 3],
        pfi: [f32; 3],
        rows: &[Row],
        thr: f32,
        buf: &mut Vec<u32>,
    ) -> (&[Chunk], &[KChunk]) {
        self.fill::<true, TWO_D>(pf, pos, nb, kgc, pi, pfi, rows, thr, buf);
        let nc = self.n.div_ceil(L);
        (&self.chunks[..nc], &self.kchunks[..nc])
    }

    /// The gather of [`Lanes::gather`]; `WITH_K` also fills the coefficient lanes from `kgc`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn fill<const WITH_K: bool, const TWO_D: bool>(
        &mut self,
        pf: &Soa,
        pos: &[[f64; 3]],
        nb: &[NbData],
        kgc: &[Coeffs32],
        pi: [f64; 3],
        pfi: [f32; 3],
        rows: &[Row],
        thr: f32,
        buf: &mut Vec<u32>,
    ) {
        // The neighbours' coefficients as long as their data, so that the check of nb[j]
        // covers kgc[j].
        let kgc = if WITH_K { &kgc[..nb.len()] } else { kgc };
        let mut n = 0;
        for row in rows {
            let q = [
                pfi[0] - row.shf[0],
                pfi[1] - row.shf[1],
                pfi[2] - row.shf[2],
            ];
            let m = filter(pf, row, q, thr, buf);
            let need = (n + m).div_ceil(L);
            if self.chunks.len() < need {
                self.chunks.resize(need, Chunk::PAD);
            }
            if WITH_K && self.kchunks.len() < need {
                self.kchunks.resize(need, KChunk::IDENTITY);
            }
            // Local slices and count: through `self` they were reloaded at every write.
            // Both slices are `need` long, so the check of chunks[c] covers kchunks[c].
            let chunks = &mut self.chunks[..need];
            let kchunks = if WITH_K {
                &mut self.kchunks[..need]
            } else {
                &mut self.kchunks[..0]
            };
            let sh = row.sh;
            for &j in &buf[..m] {
                let j = j as usize;
                let pj = pos[j];
                // r_ij with j moved to its periodic image, exactly as `pair_geo`.
                let dx = [
                    (pi[0] - (pj[0] + sh[0])) as f32,
                    (pi[1] - (pj[1] + sh[1])) as f32,
                    (pi[2] - (pj[2] + sh[2])) as f32,
                ];
                let (c, t) = (n / L, n % L);
                chunks[c].set(t, dx, &nb[j]);
                if WITH_K {
                    kchunks[c].set::<TWO_D>(t, &kgc[j]);
                }
                n += 1;
            }
        }
        self.n = n;
        let nc = self.n.div_ceil(L);
        if !self.n.is_multiple_of(L) {
            let last = &mut self.chunks[nc - 1];
            let pad = Chunk::PAD;
            for t in self.n % L..L {
                for k in 0..3 {
                    last.dx[k][t] = pad.dx[k][t];
                    last.vel[k][t] = 0.0;
                }
                last.rhop[t] = 1.0;
                last.inv_rho[t] = 1.0;
                last.p_rho[t] = 0.0;
                last.tensile[t] = 0.0;
            }
            if WITH_K {
                let last = &mut self.kchunks[nc - 1];
                for t in self.n % L..L {
                    last.set::<TWO_D>(t, &Coeffs32::IDENTITY);
                }
            }
        }
    }
}

/// Kernel values of one lane at r = `r`, r² = `r2` (already inside the support), as
/// `pair_geo` computes them: (fac_ij, tensile factor, 1/(r² + η²)) (spec §3, §6.1).
#[inline(always)]
fn lane_kernel<K: Kernel>(k: &K, r: f32, r2: f32, eta2: f32) -> (f32, f32, f32) {
    let r2eta = r2 + eta2;
    let (inv_r, inv_r2eta) = if K::USES_INV_R {
        let inv = 1.0 / (r * r2eta);
        (inv * r2eta, inv * r)
    } else {
        (0.0, 1.0 / r2eta)
    };
    let (fac, tens) = if K::TENSILE {
        k.fac_tensile_sel(r, inv_r)
    } else {
        (k.fac_sel(r, inv_r), 0.0)
    };
    (fac, tens, inv_r2eta)
}

/// The geometry of lane t of a chunk: the in-support mask, r_ij, and the kernel values with
/// fac = 0 on masked lanes (every term but the dt term is proportional to fac). A masked
/// lane's kernel is evaluated at r = h so that its values stay finite. `WITH_W` also
/// evaluates W_ij (0 on masked lanes), as `pair_geo` does.
#[inline(always)]
pub(super) fn lane_geo<K: Kernel, const WITH_W: bool>(
    k: &K,
    ch: &Chunk,
    t: usize,
    fourh2: f32,
    eta2: f32,
) -> LaneGeo {
    let dx = [ch.dx[0][t], ch.dx[1][t], ch.dx[2][t]];
    let r2 = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
    // The scalar path's `r2 > fourh2 || r2 < 1e-18` rejection.
    let ok = !(r2 > fourh2 || r2 < 1e-18);
    let r2k = if ok { r2 } else { 0.25 * fourh2 };
    let r = r2k.sqrt();
    let (fac, tens, inv_r2eta) = lane_kernel(k, r, r2k, eta2);
    LaneGeo {
        ok,
        dx,
        r2: r2k,
        fac: keep_if(ok, fac),
        w: if WITH_W { keep_if(ok, k.w_sel(r)) } else { 0.0 },
        tens,
        inv_r2eta,
    }
}

pub(super) struct LaneGeo {
    pub(super) ok: bool,
    pub(super) dx: [f32; 3],
    r2: f32,
    pub(super) fac: f32,
    pub(super) w: f32,
    pub(super) tens: f32,
    inv_r2eta: f32,
}

/// The [`Pair`] of lane t (as `pair_from`).
#[inline(always)]
pub(super) fn lane_pair(g: &LaneGeo, di: &NbData, ch: &Chunk, t: usize, mass_j: f32) -> Pair {
    let (dx, fac) = (g.dx, g.fac);
    let vi = di.vel;
    let dv = [
        vi[0] - ch.vel[0][t],
        vi[1] - ch.vel[1][t],
        vi[2] - ch.vel[2][t],
    ];
    Pair {
        dx,
        r2: g.r2,
        fr: [fac * dx[0], fac * dx[1], fac * dx[2]],
        dv,
        dot: dv[0] * dx[0] + dv[1] * dx[1] + dv[2] * dx[2],
        rho_i: di.rhop,
        rho_j: ch.rhop[t],
        inv_rho_j: ch.inv_rho[t],
        inv_r2eta: g.inv_r2eta,
        mass_j,
    }
}

#[inline(always)]
pub(super) fn hmax(v: [f32; L]) -> f32 {
    v.iter().fold(0.0f32, |m, &x| m.max(x))
}

/// The sums of fluid particle i over the pairs of `chunks` (fluid neighbours, or boundary
/// neighbours with `BOUND`), added to `a`: the terms of `pair_terms` without KGC, SPS or
/// shifting — momentum (§6.1, with the cubic kernel's tensile correction §3.2 and the
/// viscosity of §6.2), continuity (§6.1), the dt term max (v_ij·r_ij)/(r² + η²) (§9.2) and
/// density diffusion (§6.4, fluid neighbours only).
#[inline(always)]
fn fluid_lanes<K: Kernel, V: Viscosity, D: Ddt, const BOUND: bool, const SERIES: bool>(
    cx: &Ctx<K, V, D>,
    fi: &FocalI,
    chunks: &[Chunk],
    a: &mut Acc,
) {
    let c: &PairConsts = &cx.inp.c;
    let (fourh2, eta2) = (cx.fourh2, c.eta2);
    let (di, mass_j, visco) = (&fi.di, fi.mass_j, fi.visco);
    let mut acc = [[0.0f32; L]; 3];
    let mut ar = [0.0f32; L];
    let mut ddt = [0.0f32; L];
    let mut vd = [0.0f32; L];
    let mut any = [false; L];
    for ch in chunks {
        for t in 0..L {
            let g = lane_geo::<K, false>(&cx.k, ch, t, fourh2, eta2);
            let p = lane_pair(&g, di, ch, t, mass_j);
            let va = cx.visc.ace(c, visco, &p);
            // (p_i + p_j)/(ρ_i ρ_j) without a division, plus the tensile term.
            let mut prs = di.p_rho * p.inv_rho_j + ch.p_rho[t] * di.inv_rho;
            if K::TENSILE {
                prs += g.tens * (di.tensile + ch.tensile[t]);
            }
            let pm = -mass_j * prs;
            for k in 0..3 {
                acc[k][t] += pm * p.fr[k] + va[k];
            }
            let vdt = keep_if(g.ok, p.visc_dt());
            vd[t] = vd[t].max(vdt);
            ar[t] += p.continuity(p.fr);
            if BOUND {
                any[t] |= g.ok;
            } else if D::ENABLED {
                ddt[t] += if SERIES {
                    cx.ddt.term_series(c, &p, p.dx[2])
                } else {
                    cx.ddt.term(c, &p, p.dx[2])
                };
            }
        }
    }
    for (s, lanes) in a.acc.iter_mut().zip(acc) {
        *s += hsum(lanes);
    }
    a.ar += hsum(ar);
    a.vd = a.vd.max(hmax(vd));
    if BOUND {
        a.has_bound |= any.iter().any(|&b| b);
    } else if D::ENABLED {
        a.ddt_sum += hsum(ddt);
    }
}

/// Continuity and dt term of boundary particle i (`di`) over its fluid neighbours (§6.1):
/// (dρ/dt, max (v_ij·r_ij)/(r² + η²)).
#[inline(always)]
fn bound_lanes<K: Kernel>(
    k: &K,
    c: &PairConsts,
    fourh2: f32,
    di: &NbData,
    massfluid: f32,
    chunks: &[Chunk],
) -> (f32, f32) {
    let mut ar = [0.0f32; L];
    let mut vd = [0.0f32; L];
    for ch in chunks {
        for t in 0..L {
            let g = lane_geo::<K, false>(k, ch, t, fourh2, c.eta2);
            let p = lane_pair(&g, di, ch, t, massfluid);
            let vdt = keep_if(g.ok, p.visc_dt());
            vd[t] = vd[t].max(vdt);
            ar[t] += p.continuity(p.fr);
        }
    }
    (hsum(ar), hmax(vd))
}

/// A lane loop over the chunks of one fluid particle (`fi`) and one kind of neighbour, adding
/// to the particle's sums `a` and to its further sums `out` (carried over both kinds of
/// neighbour): the uncorrected [`Fluid`] here, the corrected one in src/sph/kgc_batch.rs.
/// [`run_on`] compiles it in the form the pass chose; `run` is `#[inline(always)]` so that it
/// is compiled inside each form.
pub(super) trait LaneBody<K, V, D> {
    type Out;
    fn run(
        cx: &Ctx<K, V, D>,
        fi: &FocalI,
        chunks: &[Chunk],
        kc: &[KChunk],
        a: &mut Acc,
        out: &mut Self::Out,
    );
}

/// Runs `B` in the form `AVX2` (the `avx2,fma` build, set only where the CPU has them) or the
/// baseline build. Both are separate, not inlined functions: in the small function the lane
/// loop vectorises, inlined into the whole particle loop it did not (the optimiser's cost
/// model then kept it scalar on SSE2). The references stay function arguments: passed inside
/// a struct (measured), the lane loops were not vectorised at all.
#[inline(always)]
pub(super) fn run_on<B: LaneBody<K, V, D>, K, V, D, const AVX2: bool>(
    cx: &Ctx<K, V, D>,
    fi: &FocalI,
    chunks: &[Chunk],
    kc: &[KChunk],
    a: &mut Acc,
    out: &mut B::Out,
) {
    #[cfg(target_arch = "x86_64")]
    if AVX2 {
        // SAFETY: AVX2 is set only where `compute_on` detected avx2 and fma on this CPU.
        return unsafe { run_avx2::<B, K, V, D>(cx, fi, chunks, kc, a, out) };
    }
    run_base::<B, K, V, D>(cx, fi, chunks, kc, a, out)
}

#[inline(never)]
fn run_base<B: LaneBody<K, V, D>, K, V, D>(
    cx: &Ctx<K, V, D>,
    fi: &FocalI,
    chunks: &[Chunk],
    kc: &[KChunk],
    a: &mut Acc,
    out: &mut B::Out,
) {
    B::run(cx, fi, chunks, kc, a, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline(never)]
fn run_avx2<B: LaneBody<K, V, D>, K, V, D>(
    cx: &Ctx<K, V, D>,
    fi: &FocalI,
    chunks: &[Chunk],
    kc: &[KChunk],
    a: &mut Acc,
    out: &mut B::Out,
) {
    B::run(cx, fi, chunks, kc, a, out)
}

/// [`fluid_lanes`] as a [`LaneBody`].
pub(super) struct Fluid<const BOUND: bool, const SERIES: bool>;

impl<K: Kernel, V: Viscosity, D: Ddt, const BOUND: bool, const SERIES: bool> LaneBody<K, V, D>
    for Fluid<BOUND, SERIES>
{
    type Out = ();
    #[inline(always)]
    fn run(
        cx: &Ctx<K, V, D>,
        fi: &FocalI,
        chunks: &[Chunk],
        _: &[KChunk],
        a: &mut Acc,
        _: &mut (),
    ) {
        fluid_lanes::<K, V, D, BOUND, SERIES>(cx, fi, chunks, a)
    }
}

/// [`fluid_lanes`] in the form `AVX2` (see [`run_on`]).
#[inline(always)]
pub(super) fn fluid_lanes_on<
    K: Kernel,
    V: Viscosity,
    D: Ddt,
    const BOUND: bool,
    const SERIES: bool,
    const AVX2: bool,
>(
    cx: &Ctx<K, V, D>,
    fi: &FocalI,
    chunks: &[Chunk],
    a: &mut Acc,
) {
    run_on::<Fluid<BOUND, SERIES>, K, V, D, AVX2>(cx, fi, chunks, &[], a, &mut ())
}

/// [`bound_lanes`] in the form `AVX2` (see [`fluid_lanes_on`]).
#[inline(always)]
pub(super) fn bound_lanes_on<K: Kernel, const AVX2: bool>(
    k: &K,
    c: &PairConsts,
    fourh2: f32,
    di: &NbData,
    massfluid: f32,
    chunks: &[Chunk],
) -> (f32, f32) {
    #[cfg(target_arch = "x86_64")]
    if AVX2 {
        // SAFETY: AVX2 is set only where `compute_on` detected avx2 and fma on this CPU.
        return unsafe { bound_lanes_avx2(k, c, fourh2, di, massfluid, chunks) };
    }
    bound_lanes_base(k, c, fourh2, di, massfluid, chunks)
}

#[inline(never)]
fn bound_lanes_base<K: Kernel>(
    k: &K,
    c: &PairConsts,
    fourh2: f32,
    di: &NbData,
    massfluid: f32,
    chunks: &[Chunk],
) -> (f32, f32) {
    bound_lanes(k, c, fourh2, di, massfluid, chunks)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline(never)]
fn bound_lanes_avx2<K: Kernel>(
    k: &K,
    c: &PairConsts,
    fourh2: f32,
    di: &NbData,
    massfluid: f32,
    chunks: &[Chunk],
) -> (f32, f32) {
    bound_lanes(k, c, fourh2, di, massfluid, chunks)
}
