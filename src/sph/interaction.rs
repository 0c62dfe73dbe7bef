//! The particle interaction (formulation spec §6): momentum, continuity, density diffusion,
//! shifting sums and the viscous dt term, generic over kernel, viscosity and DDT so that each
//! scene compiles to its own loop. Each particle sums over its own neighbours in parallel
//! (rayon), writing only its own results: no atomics, no pair symmetry.
use super::cells::{CellGrid, CellRanges, for_neighbour_rows};
use super::kernel::Kernel;
use super::pair_batch::{self, Lanes};
use super::physics::{Ddt, Pair, PairConsts, Viscosity};
use crate::kgc::correction::Correction;
use crate::kgc::gradient::Coeffs32;
use rayon::prelude::*;

/// Results of one force evaluation, per particle (same order as the particle arrays).
#[derive(Debug, Default, Clone)]
pub struct Forces {
    /// Acceleration without gravity (fluid only; zero for boundaries).
    pub ace: Vec<[f32; 3]>,
    /// dρ/dt.
    pub ar: Vec<f32>,
    /// max_j (v_ij·r_ij)/(r²+η²), ≥ 0 (for dt).
    pub visc_dt: Vec<f32>,
    /// Shifting: Σ V_j ∇W (vector) and −Σ V_j r·∇W; `shift_ok` false when cancelled.
    pub shift_g: Vec<[f32; 3]>,
    pub shift_div: Vec<f32>,
    pub shift_ok: Vec<bool>,
    /// Laminar+SPS: τ̂ computed from this evaluation's strain (used by the next one).
    pub tau_new: Vec<[f32; 6]>,
    /// KGC: the blended coefficients of this evaluation's state (from the force loop's moment
    /// sums; the identity for boundary particles), for the next evaluation (docs/kgc.md §8.3;
    /// empty without KGC). `Sim` moves them out after each evaluation (its `kgc_lag`), so
    /// read through `Sim::forces_ref` this holds the buffer of an earlier evaluation.
    pub kgc_next: Vec<Coeffs32>,
    scratch: Scratch,
}

/// Everything the interaction reads.
pub struct Input<'a> {
    pub grid: &'a CellGrid,
    pub bound_cells: &'a CellRanges,
    pub fluid_cells: &'a CellRanges,
    pub pos: &'a [[f64; 3]],
    pub vel: &'a [[f32; 3]],
    pub rhop: &'a [f32],
    pub press: &'a [f32],
    /// Per particle: 1/ρ and p/ρ (so that the pair loop needs no division).
    pub inv_rho: &'a [f32],
    pub p_rho: &'a [f32],
    /// Per particle τ̂ (xx, xy, xz, yy, yz, zz) for laminar+SPS (empty otherwise).
    pub tau: &'a [[f32; 6]],
    /// Per particle tensile-correction term R (cubic kernel only; empty otherwise).
    pub tensile: &'a [f32],
    pub kind: &'a [u8],
    pub npb: usize,
    pub massbound: f32,
    pub massfluid: f32,
    pub c: PairConsts,
    pub two_d: bool,
    /// Shifting mode (1 no bound, 2 no fixed, 3 full) when shifting is on.
    pub shift_mode: u8,
    /// KGC: the coefficients the pairs use, carried from the previous evaluation (its
    /// [`Forces::kgc_next`]; docs/kgc.md §8.3). When their length is not the particle count
    /// (the first evaluation, or after particles were excluded) a pre-pass computes them
    /// from this state.
    pub kgc: &'a [Coeffs32],
}

/// What the pair loop reads of a neighbour, packed into one 32-byte record (one load instead of
/// one per array).
#[derive(Debug, Clone, Copy, Default)]
#[repr(C, align(32))]
pub struct NbData {
    pub(super) vel: [f32; 3],
    pub(super) rhop: f32,
    pub(super) inv_rho: f32,
    pub(super) p_rho: f32,
    pub(super) tensile: f32,
    _pad: f32,
}

/// Buffers rebuilt from the particle arrays at each evaluation (kept to reuse the memory).
#[derive(Debug, Default, Clone)]
pub struct Scratch {
    /// f32 positions relative to the grid origin, for the candidate filter only.
    pf: Soa,
    nb: Vec<NbData>,
    /// The blended KGC coefficients of every particle (src/sph/kgc_pass.rs, `coefficients`;
    /// the identity for boundary particles; empty without KGC).
    kgc: Vec<Coeffs32>,
}

/// Positions as three f32 arrays.
#[derive(Debug, Default, Clone)]
pub(super) struct Soa {
    pub(super) x: Vec<f32>,
    pub(super) y: Vec<f32>,
    pub(super) z: Vec<f32>,
}

/// One row of neighbour cells: particle range, exact f64 image shift and its f32 copy.
#[derive(Clone, Copy)]
pub(super) struct Row {
    lo: usize,
    hi: usize,
    pub(super) sh: [f64; 3],
    pub(super) shf: [f32; 3],
}

/// Per-worker state: the neighbour rows of the last cell seen (consecutive particles mostly
/// share a cell, so the rows are computed once per cell) and the candidate buffer.
pub(super) struct Worker {
    cell: [usize; 3],
    pub(super) fluid: Vec<Row>,
    pub(super) bound: Vec<Row>,
    pub(super) buf: Vec<u32>,
    /// The pairs of one particle, kept between the loops of the corrected solver
    /// (src/sph/kgc_pass.rs; empty without KGC).
    pub(super) geo: Vec<Geo>,
    /// The gathered pairs of the batched path (src/sph/pair_batch.rs).
    pub(super) lanes: Lanes,
}

impl Worker {
    pub(super) fn new() -> Worker {
        Worker {
            cell: [usize::MAX; 3],
            fluid: Vec::new(),
            bound: Vec::new(),
            buf: Vec::new(),
            geo: Vec::new(),
            lanes: Lanes::default(),
        }
    }

    #[inline(always)]
    pub(super) fn set_cell(&mut self, inp: &Input, cell: [usize; 3], with_bound: bool) {
        if cell == self.cell {
            return;
        }
        self.cell = cell;
        let fill = |rows: &mut Vec<Row>, r: &CellRanges| {
            rows.clear();
            for_neighbour_rows(inp.grid, r, cell, |rg, sh| {
                rows.push(Row {
                    lo: rg.start,
                    hi: rg.end,
                    sh,
                    shf: [sh[0] as f32, sh[1] as f32, sh[2] as f32],
                })
            });
        };
        fill(&mut self.fluid, inp.fluid_cells);
        if with_bound {
            fill(&mut self.bound, inp.bound_cells);
        } else {
            self.bound.clear();
        }
    }
}

/// Candidate filter: writes to `buf[..n]` the indices of `row` whose approximate (f32)
/// distance to `q` (the f32 position of i minus the row's shift) passes `thr`, a threshold
/// with a margin that covers the f32 rounding of the positions, so that every pair within 2h
/// passes; the exact test is then done on the f64 positions. Branch-free.
#[inline(always)]
pub(super) fn filter(pf: &Soa, row: &Row, q: [f32; 3], thr: f32, buf: &mut Vec<u32>) -> usize {
    const C: usize = 8;
    let (lo, hi) = (row.lo, row.hi);
    let len = hi - lo;
    if buf.len() < len {
        buf.resize(len, 0);
    }
    let out = &mut buf[..len];
    let (xs, ys, zs) = (&pf.x[lo..hi], &pf.y[lo..hi], &pf.z[lo..hi]);
    let mut n = 0;
    // Chunks of C candidates: the distances vectorise, the compaction is branch-free.
    // In all the writes below n <= (candidate offset) < len: always in bounds.
    let mut base = 0;
    for ((x, y), z) in xs
        .chunks_exact(C)
        .zip(ys.chunks_exact(C))
        .zip(zs.chunks_exact(C))
    {
        let mut r2 = [0.0f32; C];
        for t in 0..C {
            let d = [q[0] - x[t], q[1] - y[t], q[2] - z[t]];
            r2[t] = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        }
        // The passing candidates as a bit mask (the compares vectorise), then one write per
        // set bit: about a quarter of the candidates pass in 3D, so this writes less than
        // storing every index and advancing by the compare.
        let mut m = 0u32;
        for (t, &r) in r2.iter().enumerate() {
            m |= ((r <= thr) as u32) << t;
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
        let d = [q[0] - xs[t], q[1] - ys[t], q[2] - zs[t]];
        let r = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        out[n] = (lo + t) as u32;
        n += (r <= thr) as usize;
    }
    n
}

/// One pair within 2h: its geometry and kernel values, everything of [`Pair`] that does not
/// read the neighbour's state (the corrected solver keeps these between its loops).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Geo {
    pub(super) j: u32,
    /// r_ij = r_i − r_j (f32, from the f64 positions) and r².
    pub(super) dx: [f32; 3],
    r2: f32,
    /// W_ij (filled by the corrected solver only) and fac_ij (∇_i W_ij = fac·r_ij).
    pub(super) w: f32,
    pub(super) fac: f32,
    /// Tensile factor (cubic kernel), 1/(r² + η²).
    pub(super) tens: f32,
    inv_r2eta: f32,
}

/// The pair of i (at `pi`) with neighbour j (at `pj` moved by the periodic image `shift`), or
/// None beyond 2h or at r = 0. `WITH_W` also evaluates W_ij.
#[inline(always)]
pub(super) fn pair_geo<K: Kernel, const WITH_W: bool>(
    k: &K,
    fourh2: f32,
    eta2: f32,
    pi: [f64; 3],
    pj: [f64; 3],
    shift: [f64; 3],
    j: u32,
) -> Option<Geo> {
    // `shift` moves j to its periodic image next to i (zero without periodicity).
    let dx = [
        (pi[0] - (pj[0] + shift[0])) as f32,
        (pi[1] - (pj[1] + shift[1])) as f32,
        (pi[2] - (pj[2] + shift[2])) as f32,
    ];
    let r2 = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
    if r2 > fourh2 || r2 < 1e-18 {
        return None;
    }
    let r = r2.sqrt();
    let r2eta = r2 + eta2;
    // With a kernel that divides by r, 1/r and 1/(r²+η²) come from one division.
    let (inv_r, inv_r2eta) = if K::USES_INV_R {
        let inv = 1.0 / (r * r2eta);
        (inv * r2eta, inv * r)
    } else {
        (0.0, 1.0 / r2eta)
    };
    let (fac, tens) = if K::TENSILE {
        k.fac_tensile_inv(r, inv_r)
    } else {
        (k.fac_inv(r, inv_r), 0.0)
    };
    Some(Geo {
        j,
        dx,
        r2,
        w: if WITH_W { k.w(r) } else { 0.0 },
        fac,
        tens,
        inv_r2eta,
    })
}

/// The [`Pair`] of geometry `g` between i (`di`) and j (`dj`, mass `mass_j`).
#[inline(always)]
pub(super) fn pair_from(g: &Geo, di: &NbData, dj: &NbData, mass_j: f32) -> Pair {
    let (dx, fac) = (g.dx, g.fac);
    let vi = di.vel;
    let vj = dj.vel;
    let dv = [vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]];
    Pair {
        dx,
        r2: g.r2,
        fr: [fac * dx[0], fac * dx[1], fac * dx[2]],
        dv,
        dot: dv[0] * dx[0] + dv[1] * dx[1] + dv[2] * dx[2],
        rho_i: di.rhop,
        rho_j: dj.rhop,
        inv_rho_j: dj.inv_rho,
        inv_r2eta: g.inv_r2eta,
        mass_j,
    }
}

/// The pair and its tensile factor, or None beyond 2h or at r = 0.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn make_pair<K: Kernel>(
    k: &K,
    fourh2: f32,
    eta2: f32,
    pi: [f64; 3],
    di: &NbData,
    pj: [f64; 3],
    dj: &NbData,
    shift: [f64; 3],
    mass_j: f32,
) -> Option<(Pair, f32)> {
    let g = pair_geo::<K, false>(k, fourh2, eta2, pi, pj, shift, 0)?;
    Some((pair_from(&g, di, dj, mass_j), g.tens))
}

/// Tensile-correction term R_k = p_k/ρ_k² · (0.01 if p > 0 else −0.2) (cubic kernel).
#[inline(always)]
pub fn tensile_r(p: f32, rho: f32) -> f32 {
    p / (rho * rho) * if p > 0.0 { 0.01 } else { -0.2 }
}

/// Sums of one fluid particle.
#[derive(Clone, Copy)]
pub(super) struct Acc {
    pub(super) acc: [f32; 3],
    pub(super) ar: f32,
    pub(super) vd: f32,
    pub(super) ddt_sum: f32,
    pub(super) has_bound: bool,
    sg: [f32; 3],
    sdiv: f32,
    shift_ok: bool,
    strain: [f32; 6],
}

impl Acc {
    /// The empty sums.
    pub(super) fn zero() -> Acc {
        Acc {
            acc: [0.0; 3],
            ar: 0.0,
            vd: 0.0,
            ddt_sum: 0.0,
            has_bound: false,
            sg: [0.0; 3],
            sdiv: 0.0,
            shift_ok: true,
            strain: [0.0; 6],
        }
    }
}

/// Per fluid particle results (the last: KGC's coefficients for the next evaluation).
type FluidOut = ([f32; 3], f32, f32, [f32; 3], f32, bool, [f32; 6], Coeffs32);

/// Shared per-evaluation values of the fluid pass.
pub(super) struct Ctx<'a, K, V, D> {
    pub(super) k: K,
    pub(super) visc: V,
    pub(super) ddt: D,
    pub(super) inp: &'a Input<'a>,
    pub(super) pf: &'a Soa,
    pub(super) nb: &'a [NbData],
    /// W(0), for the KGC moments' focal point.
    pub(super) w0: f64,
    pub(super) fourh2: f32,
    pub(super) thr: f32,
    /// With KGC, the blended coefficients ñ_j, ã_j of every particle j of this evaluation
    /// (docs/kgc.md §8; empty without KGC).
    pub(super) kgc: &'a [Coeffs32],
}

/// What every pair term of fluid particle i reads about i and the kind of neighbour.
#[derive(Clone, Copy)]
pub(super) struct FocalI {
    pub(super) di: NbData,
    tau_i: [f32; 6],
    pub(super) mass_j: f32,
    pub(super) visco: f32,
    /// KGC: i's coefficients (set by the batched corrected loop, src/sph/kgc_batch.rs).
    pub(super) kgc: Coeffs32,
}

impl FocalI {
    #[inline(always)]
    pub(super) fn new<K, V: Viscosity, D, const BOUND: bool>(
        cx: &Ctx<K, V, D>,
        i: usize,
    ) -> FocalI {
        let inp = cx.inp;
        let (mass_j, visco) = if BOUND {
            (inp.massbound, inp.c.visco_bound)
        } else {
            (inp.massfluid, inp.c.visco_fluid)
        };
        FocalI {
            di: cx.nb[i],
            tau_i: if V::SPS { inp.tau[i] } else { [0.0; 6] },
            mass_j,
            visco,
            kgc: Coeffs32::IDENTITY,
        }
    }
}

/// Sums of fluid particle `i` over the rows (fluid or boundary neighbours), with the
/// uncorrected gradient.
#[inline(always)]
fn fluid_rows<
    K: Kernel,
    V: Viscosity,
    D: Ddt,
    const SHIFT: bool,
    const BOUND: bool,
    const SERIES: bool,
    C: Correction,
>(
    cx: &Ctx<K, V, D>,
    i: usize,
    rows: &[Row],
    buf: &mut Vec<u32>,
    acc_out: &mut Acc,
) {
    // The sums live in a local copy (kept in registers), written back once.
    let mut acc = *acc_out;
    let a = &mut acc;
    let inp = cx.inp;
    let (nb, pos) = (cx.nb, inp.pos);
    let fi = FocalI::new::<K, V, D, BOUND>(cx, i);
    let pi = inp.pos[i];
    let pfi = [cx.pf.x[i], cx.pf.y[i], cx.pf.z[i]];
    for row in rows {
        let q = [
            pfi[0] - row.shf[0],
            pfi[1] - row.shf[1],
            pfi[2] - row.shf[2],
        ];
        let n = filter(cx.pf, row, q, cx.thr, buf);
        let cand: &[u32] = &buf[..n];
        let sh = row.sh;
        for &j in cand {
            let j = j as usize;
            let dj = &nb[j];
            let Some((p, tens)) = make_pair(
                &cx.k, cx.fourh2, inp.c.eta2, pi, &fi.di, pos[j], dj, sh, fi.mass_j,
            ) else {
                continue;
            };
            pair_terms::<K, V, D, SHIFT, BOUND, SERIES, C>(cx, &fi, a, j, dj, &p, tens, p.fr, p.fr);
        }
    }
    *acc_out = acc;
}

/// The terms of pair (i, j) added to i's sums `a`: momentum, continuity, viscous dt term,
/// density diffusion, SPS stress and shifting sums. `g` is the gradient of the pressure and
/// continuity terms: ∇_i W_ij (`p.fr`), or with KGC the blended corrected
/// Gᵠ_ij = φ_i W̃'_ij + (1 − φ_i) ∇_i W_ij (docs/kgc.md §8).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn pair_terms<
    K: Kernel,
    V: Viscosity,
    D: Ddt,
    const SHIFT: bool,
    const BOUND: bool,
    const SERIES: bool,
    C: Correction,
>(
    cx: &Ctx<K, V, D>,
    fi: &FocalI,
    a: &mut Acc,
    j: usize,
    dj: &NbData,
    p: &Pair,
    tens: f32,
    g: [f32; 3],
    prs: [f32; 3],
) {
    let inp = cx.inp;
    let c = &inp.c;
    let (di, mass_j) = (&fi.di, fi.mass_j);
    let va = cx.visc.ace(c, fi.visco, p);
    if C::ENABLED {
        // The conservative pressure term with the blended corrected gradients of both
        // particles, m_j (p_i Gᵠ_ij − p_j Gᵠ_ji)/(ρ_i ρ_j), given as `prs` without m_j
        // (src/kgc/pressure.rs; docs/kgc.md §8).
        a.acc[0] += -mass_j * prs[0] + va[0];
        a.acc[1] += -mass_j * prs[1] + va[1];
        a.acc[2] += -mass_j * prs[2] + va[2];
        if K::TENSILE {
            // The cubic kernel's tensile correction keeps the uncorrected gradient.
            let tm = -mass_j * tens * (di.tensile + dj.tensile);
            a.acc[0] += tm * p.fr[0];
            a.acc[1] += tm * p.fr[1];
            a.acc[2] += tm * p.fr[2];
        }
    } else {
        // (p_i + p_j)/(ρ_i ρ_j) without a division.
        let mut prs = di.p_rho * p.inv_rho_j + dj.p_rho * di.inv_rho;
        if K::TENSILE {
            prs += tens * (di.tensile + dj.tensile);
        }
        let pm = -mass_j * prs;
        a.acc[0] += pm * g[0] + va[0];
        a.acc[1] += pm * g[1] + va[1];
        a.acc[2] += pm * g[2] + va[2];
    }
    if V::SPS {
        // Strain sums with V_j = m_j/ρ_j (§6.2), and the stress term
        // m_j (τ̂_i + τ̂_j)·∇W (τ̂_j only for fluid neighbours).
        let vol = -mass_j * p.inv_rho_j;
        let (d, f) = (p.dv, p.fr);
        let s = &mut a.strain;
        s[0] += vol * d[0] * f[0];
        s[1] += vol * (d[0] * f[1] + d[1] * f[0]);
        s[2] += vol * (d[0] * f[2] + d[2] * f[0]);
        s[3] += vol * d[1] * f[1];
        s[4] += vol * (d[1] * f[2] + d[2] * f[1]);
        s[5] += vol * d[2] * f[2];
        let tj = if BOUND { [0.0; 6] } else { inp.tau[j] };
        let t = [0, 1, 2, 3, 4, 5].map(|k| fi.tau_i[k] + tj[k]);
        a.acc[0] += mass_j * (t[0] * f[0] + t[1] * f[1] + t[2] * f[2]);
        a.acc[1] += mass_j * (t[1] * f[0] + t[3] * f[1] + t[4] * f[2]);
        a.acc[2] += mass_j * (t[2] * f[0] + t[4] * f[1] + t[5] * f[2]);
    }
    a.vd = a.vd.max(p.visc_dt());
    a.ar += p.continuity(g);
    if BOUND {
        a.has_bound = true;
    } else if D::ENABLED {
        a.ddt_sum += if SERIES {
            cx.ddt.term_series(c, p, p.dx[2])
        } else {
            cx.ddt.term(c, p, p.dx[2])
        };
    }
    if SHIFT {
        let vj = mass_j * p.inv_rho_j;
        a.sg[0] += vj * p.fr[0];
        a.sg[1] += vj * p.fr[1];
        a.sg[2] += vj * p.fr[2];
        a.sdiv -= vj * (p.dx[0] * p.fr[0] + p.dx[1] * p.fr[1] + p.dx[2] * p.fr[2]);
        if BOUND
            && (inp.shift_mode == 1
                || (inp.shift_mode == 2 && inp.kind[j] == super::particles::FIXED))
        {
            a.shift_ok = false;
        }
    }
}

/// All sums of fluid particle `i`.
#[inline(always)]
fn fluid_particle<
    K: Kernel,
    V: Viscosity,
    D: Ddt,
    const SHIFT: bool,
    const SERIES: bool,
    C: Correction,
    const BATCH: bool,
    const AVX2: bool,
>(
    cx: &Ctx<K, V, D>,
    w: &mut Worker,
    i: usize,
) -> FluidOut {
    let inp = cx.inp;
    w.set_cell(inp, inp.grid.coords(inp.pos[i]), true);
    let mut a = Acc::zero();
    let mut next = Coeffs32::IDENTITY;
    if C::ENABLED {
        next = if BATCH && pair_batch::supported::<V, D, SHIFT, SERIES>() {
            // The same sums in lanes (src/sph/kgc_batch.rs).
            super::kgc_batch::corrected_particle::<K, V, D, SERIES, C, AVX2>(cx, w, i, &mut a)
        } else {
            super::kgc_pass::corrected_particle::<K, V, D, SHIFT, SERIES, C>(cx, w, i, &mut a)
        };
    } else if BATCH && pair_batch::supported::<V, D, SHIFT, SERIES>() {
        // The same sums, gathered into lanes (src/sph/pair_batch.rs).
        let Worker {
            fluid,
            bound,
            buf,
            lanes,
            ..
        } = w;
        let (pi, pfi) = (inp.pos[i], [cx.pf.x[i], cx.pf.y[i], cx.pf.z[i]]);
        let fi = FocalI::new::<K, V, D, false>(cx, i);
        let ch = lanes.gather(cx.pf, inp.pos, cx.nb, pi, pfi, fluid, cx.thr, buf);
        pair_batch::fluid_lanes_on::<K, V, D, false, SERIES, AVX2>(cx, &fi, ch, &mut a);
        let fi = FocalI::new::<K, V, D, true>(cx, i);
        let ch = lanes.gather(cx.pf, inp.pos, cx.nb, pi, pfi, bound, cx.thr, buf);
        pair_batch::fluid_lanes_on::<K, V, D, true, SERIES, AVX2>(cx, &fi, ch, &mut a);
    } else {
        let Worker {
            fluid, bound, buf, ..
        } = w;
        fluid_rows::<K, V, D, SHIFT, false, SERIES, C>(cx, i, fluid, buf, &mut a);
        fluid_rows::<K, V, D, SHIFT, true, SERIES, C>(cx, i, bound, buf, &mut a);
    }
    if D::ENABLED && !(D::BOUND_CANCELS && a.has_bound) {
        a.ar += a.ddt_sum;
    }
    if inp.two_d {
        a.acc[1] = 0.0;
    }
    let tau_new = if V::SPS {
        super::physics::sps_tau(&inp.c, a.strain, inp.rhop[i])
    } else {
        [0.0; 6]
    };
    (a.acc, a.ar, a.vd, a.sg, a.sdiv, a.shift_ok, tau_new, next)
}

/// Computes the forces on every particle; with `C` enabled the pressure gradient and velocity
/// divergence of the fluid use the corrected kernel gradient (docs/kgc.md).
pub fn compute<K: Kernel, V: Viscosity, D: Ddt, const SHIFT: bool, C: Correction>(
    k: K,
    visc: V,
    ddt: D,
    inp: &Input,
    out: &mut Forces,
) {
    compute_on::<K, V, D, SHIFT, C>(k, visc, ddt, inp, out, PairPath::Auto)
}

/// [`compute`] with the form of the pair loop given (tests and benchmarks compare them).
pub fn compute_on<K: Kernel, V: Viscosity, D: Ddt, const SHIFT: bool, C: Correction>(
    k: K,
    visc: V,
    ddt: D,
    inp: &Input,
    out: &mut Forces,
    path: PairPath,
) {
    let np = inp.pos.len();
    out.ace.resize(np, [0.0; 3]);
    out.ar.resize(np, 0.0);
    out.visc_dt.resize(np, 0.0);
    if V::SPS {
        out.tau_new.resize(np, [0.0; 6]);
    }
    if C::ENABLED {
        out.kgc_next.clear();
        out.kgc_next.resize(np, Coeffs32::IDENTITY);
    }
    if SHIFT {
        out.shift_g.resize(np, [0.0; 3]);
        out.shift_div.resize(np, 0.0);
        out.shift_ok.resize(np, true);
    }
    let fourh2 = 4.0 * inp.c.h * inp.c.h;
    let npb = inp.npb;

    // Packed neighbour data and f32 positions for the candidate filter.
    let mut scratch = std::mem::take(&mut out.scratch);
    let origin = inp.grid.origin;
    scratch.pf.x.resize(np, 0.0);
    scratch.pf.y.resize(np, 0.0);
    scratch.pf.z.resize(np, 0.0);
    scratch.nb.resize(np, NbData::default());
    let Soa { x, y, z } = &mut scratch.pf;
    let ext = x
        .par_iter_mut()
        .zip(y.par_iter_mut())
        .zip(z.par_iter_mut())
        .zip(scratch.nb.par_iter_mut())
        .enumerate()
        .with_min_len(4096)
        .map(|(i, (((x, y), z), nb))| {
            let p = inp.pos[i];
            *x = (p[0] - origin[0]) as f32;
            *y = (p[1] - origin[1]) as f32;
            *z = (p[2] - origin[2]) as f32;
            *nb = NbData {
                vel: inp.vel[i],
                rhop: inp.rhop[i],
                inv_rho: inp.inv_rho[i],
                p_rho: inp.p_rho[i],
                tensile: if K::TENSILE { inp.tensile[i] } else { 0.0 },
                _pad: 0.0,
            };
            x.abs().max(y.abs()).max(z.abs())
        })
        .reduce(|| 0.0f32, f32::max);
    // Filter threshold: 2h plus a margin above the f32 rounding of the positions and shifts
    // (a few ulps of the largest coordinate and period) and of r² itself.
    let period = inp.grid.period.iter().fold(0.0f64, |m, &p| m.max(p.abs()));
    let margin = 8.0 * f32::EPSILON as f64 * (ext as f64 + period);
    let reach = 2.0 * inp.c.h as f64 * (1.0 + 1e-4) + margin;
    let thr = (reach * reach) as f32;
    let w0 = k.w(0.0) as f64;
    let cx = Ctx {
        k,
        visc,
        ddt,
        inp,
        pf: &scratch.pf,
        nb: &scratch.nb,
        w0,
        fourh2,
        thr,
        kgc: &[],
    };
    // With KGC, every particle's coefficients first: the conservative pressure term of a pair
    // needs those of both particles (docs/kgc.md §8).
    // The form of the pair loops, chosen once per evaluation.
    let avx2 = path == PairPath::Auto && has_avx2_fma();
    // With KGC, the pairs use the coefficients carried from the previous evaluation (the
    // conservative pressure term of a pair needs those of both particles, docs/kgc.md §8.3),
    // or, where none are carried, those of this state from a pre-pass.
    let mut kgc = std::mem::take(&mut scratch.kgc);
    let carried = inp.kgc.len() == np;
    if C::ENABLED && !carried {
        // (The moments need only the lane geometry: batched whatever the options.)
        match (path == PairPath::Scalar, avx2) {
            (true, _) => super::kgc_pass::coefficients::<K, V, D, C>(&cx, &mut kgc),
            (false, false) => super::kgc_batch::coefficients::<K, V, D, C, false>(&cx, &mut kgc),
            (false, true) => super::kgc_batch::coefficients::<K, V, D, C, true>(&cx, &mut kgc),
        }
    }
    let cx = Ctx {
        kgc: if carried { inp.kgc } else { &kgc },
        ..cx
    };

    let (ace_b, ace_f) = out.ace.split_at_mut(npb);
    let (ar_b, ar_f) = out.ar.split_at_mut(npb);
    let (vd_b, vd_f) = out.visc_dt.split_at_mut(npb);
    ace_b.par_iter_mut().for_each(|a| *a = [0.0; 3]);
    let outs = FluidOuts {
        ace: ace_f,
        ar: ar_f,
        vd: vd_f,
        shift_g: &mut out.shift_g,
        shift_div: &mut out.shift_div,
        shift_ok: &mut out.shift_ok,
        tau_new: &mut out.tau_new,
        kgc_next: &mut out.kgc_next,
    };
    match (path == PairPath::Scalar, avx2) {
        (true, _) => passes::<K, V, D, SHIFT, C, false, false>(&cx, ar_b, vd_b, outs),
        (false, false) => passes::<K, V, D, SHIFT, C, true, false>(&cx, ar_b, vd_b, outs),
        (false, true) => passes::<K, V, D, SHIFT, C, true, true>(&cx, ar_b, vd_b, outs),
    }
    scratch.kgc = kgc;
    out.scratch = scratch;
}

/// Which form of the pair loop [`compute_on`] runs: [`PairPath::Auto`] (what [`compute`]
/// does) everywhere but in the tests and benchmarks that compare the forms.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PairPath {
    /// The batched lanes (src/sph/pair_batch.rs) where the options have a batched form, with
    /// the AVX2 + FMA build where the CPU has them; the scalar loop otherwise.
    #[default]
    Auto,
    /// The scalar pair loop, baseline instruction set (for tests and benchmarks only).
    Scalar,
    /// The batched lanes on the baseline instruction set (for tests and benchmarks only).
    BatchBaseline,
}

/// True when the CPU runs the `avx2,fma` builds of the passes.
pub(crate) fn has_avx2_fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Both passes in one form: `BATCH` the lanes where supported, `AVX2` the `avx2,fma` build
/// (set only after [`has_avx2_fma`]).
fn passes<
    K: Kernel,
    V: Viscosity,
    D: Ddt,
    const SHIFT: bool,
    C: Correction,
    const BATCH: bool,
    const AVX2: bool,
>(
    cx: &Ctx<K, V, D>,
    ar_b: &mut [f32],
    vd_b: &mut [f32],
    outs: FluidOuts,
) {
    // Boundary particles: continuity and dt term from fluid neighbours only (§6.1).
    ar_b.par_iter_mut()
        .zip(vd_b.par_iter_mut())
        .enumerate()
        .with_min_len(256)
        .for_each_init(Worker::new, |w, (i, (ar, vd))| {
            (*ar, *vd) = bound_particle_on::<K, V, D, BATCH, AVX2>(cx, w, i);
        });

    // Fluid particles: both passes. Each particle's sums run in a fixed order whatever the
    // thread count.
    if D::ENABLED && super::physics::series_ok(&cx.inp.c) {
        fluid_pass::<K, V, D, SHIFT, true, C, BATCH, AVX2>(cx, outs);
    } else {
        fluid_pass::<K, V, D, SHIFT, false, C, BATCH, AVX2>(cx, outs);
    }
}

/// (dρ/dt, dt term) of boundary particle `i` in the form `BATCH`, `AVX2` (see [`passes`]).
#[inline(always)]
fn bound_particle_on<K: Kernel, V: Viscosity, D: Ddt, const BATCH: bool, const AVX2: bool>(
    cx: &Ctx<K, V, D>,
    w: &mut Worker,
    i: usize,
) -> (f32, f32) {
    #[cfg(target_arch = "x86_64")]
    if AVX2 {
        // SAFETY: AVX2 is set only where `compute_on` detected avx2 and fma on this CPU.
        return unsafe { bound_particle_avx2::<K, V, D, BATCH>(cx, w, i) };
    }
    bound_particle::<K, V, D, BATCH, false>(cx, w, i)
}

/// [`bound_particle`] compiled for AVX2 + FMA (the lanes become 8-wide).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn bound_particle_avx2<K: Kernel, V: Viscosity, D: Ddt, const BATCH: bool>(
    cx: &Ctx<K, V, D>,
    w: &mut Worker,
    i: usize,
) -> (f32, f32) {
    bound_particle::<K, V, D, BATCH, true>(cx, w, i)
}

/// Continuity and dt term of boundary particle `i` from its fluid neighbours (§6.1).
#[inline(always)]
fn bound_particle<K: Kernel, V: Viscosity, D: Ddt, const BATCH: bool, const AVX2: bool>(
    cx: &Ctx<K, V, D>,
    w: &mut Worker,
    i: usize,
) -> (f32, f32) {
    let inp = cx.inp;
    w.set_cell(inp, inp.grid.coords(inp.pos[i]), false);
    let pi = inp.pos[i];
    let di = cx.nb[i];
    let pfi = [cx.pf.x[i], cx.pf.y[i], cx.pf.z[i]];
    let (nb, pos) = (cx.nb, inp.pos);
    let (eta2, massfluid) = (inp.c.eta2, inp.massfluid);
    let Worker {
        fluid, buf, lanes, ..
    } = w;
    if BATCH {
        let ch = lanes.gather(cx.pf, pos, nb, pi, pfi, fluid, cx.thr, buf);
        return pair_batch::bound_lanes_on::<K, AVX2>(&cx.k, &inp.c, cx.fourh2, &di, massfluid, ch);
    }
    let mut s_ar = 0.0f32;
    let mut s_vd = 0.0f32;
    for row in fluid.iter() {
        let q = [
            pfi[0] - row.shf[0],
            pfi[1] - row.shf[1],
            pfi[2] - row.shf[2],
        ];
        let n = filter(cx.pf, row, q, cx.thr, buf);
        let cand: &[u32] = &buf[..n];
        let sh = row.sh;
        for &j in cand {
            let j = j as usize;
            if let Some((p, ..)) = make_pair(
                &cx.k, cx.fourh2, eta2, pi, &di, pos[j], &nb[j], sh, massfluid,
            ) {
                s_vd = s_vd.max(p.visc_dt());
                s_ar += p.continuity(p.fr);
            }
        }
    }
    (s_ar, s_vd)
}

/// All sums of fluid particle `i` in the form `BATCH`, `AVX2` (see [`passes`]).
#[inline(always)]
fn fluid_particle_on<
    K: Kernel,
    V: Viscosity,
    D: Ddt,
    const SHIFT: bool,
    const SERIES: bool,
    C: Correction,
    const BATCH: bool,
    const AVX2: bool,
>(
    cx: &Ctx<K, V, D>,
    w: &mut Worker,
    i: usize,
) -> FluidOut {
    #[cfg(target_arch = "x86_64")]
    if AVX2 {
        // SAFETY: AVX2 is set only where `compute_on` detected avx2 and fma on this CPU.
        return unsafe { fluid_particle_avx2::<K, V, D, SHIFT, SERIES, C, BATCH>(cx, w, i) };
    }
    fluid_particle::<K, V, D, SHIFT, SERIES, C, BATCH, false>(cx, w, i)
}

/// [`fluid_particle`] compiled for AVX2 + FMA (the lanes become 8-wide).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn fluid_particle_avx2<
    K: Kernel,
    V: Viscosity,
    D: Ddt,
    const SHIFT: bool,
    const SERIES: bool,
    C: Correction,
    const BATCH: bool,
>(
    cx: &Ctx<K, V, D>,
    w: &mut Worker,
    i: usize,
) -> FluidOut {
    fluid_particle::<K, V, D, SHIFT, SERIES, C, BATCH, true>(cx, w, i)
}

/// Output slices of the fluid pass (`ace`, `ar`, `vd` from npb on; the others whole).
struct FluidOuts<'o> {
    ace: &'o mut [[f32; 3]],
    ar: &'o mut [f32],
    vd: &'o mut [f32],
    shift_g: &'o mut [[f32; 3]],
    shift_div: &'o mut [f32],
    shift_ok: &'o mut [bool],
    tau_new: &'o mut [[f32; 6]],
    kgc_next: &'o mut [Coeffs32],
}

/// The fluid pass; `SERIES` when [`super::physics::series_ok`] holds (no `powf` in the loop).
fn fluid_pass<
    K: Kernel,
    V: Viscosity,
    D: Ddt,
    const SHIFT: bool,
    const SERIES: bool,
    C: Correction,
    const BATCH: bool,
    const AVX2: bool,
>(
    cx: &Ctx<K, V, D>,
    o: FluidOuts,
) {
    let inp = cx.inp;
    let np = inp.pos.len();
    let npb = inp.npb;
    let FluidOuts {
        ace: ace_f,
        ar: ar_f,
        vd: vd_f,
        ..
    } = o;
    if !SHIFT && !V::SPS && C::ENABLED {
        // Results written in place, with the coefficients for the next evaluation.
        ace_f
            .par_iter_mut()
            .zip(ar_f.par_iter_mut())
            .zip(vd_f.par_iter_mut())
            .zip(o.kgc_next[npb..].par_iter_mut())
            .enumerate()
            .with_min_len(256)
            .for_each_init(Worker::new, |w, (ii, (((acc, ar), vd), k))| {
                let (a, r, v, .., next) =
                    fluid_particle_on::<K, V, D, SHIFT, SERIES, C, BATCH, AVX2>(cx, w, ii + npb);
                *acc = a;
                *ar = r;
                *vd = v;
                *k = next;
            });
    } else if !SHIFT && !V::SPS {
        // Results written in place.
        ace_f
            .par_iter_mut()
            .zip(ar_f.par_iter_mut())
            .zip(vd_f.par_iter_mut())
            .enumerate()
            .with_min_len(256)
            .for_each_init(Worker::new, |w, (ii, ((acc, ar), vd))| {
                let (a, r, v, ..) =
                    fluid_particle_on::<K, V, D, SHIFT, SERIES, C, BATCH, AVX2>(cx, w, ii + npb);
                *acc = a;
                *ar = r;
                *vd = v;
            });
    } else {
        let nf = np - npb;
        let results: Vec<FluidOut> = (0..nf)
            .into_par_iter()
            .with_min_len(256)
            .map_init(Worker::new, |w, ii| {
                fluid_particle_on::<K, V, D, SHIFT, SERIES, C, BATCH, AVX2>(cx, w, ii + npb)
            })
            .collect();
        for (ii, (acc, r, v, g, div, ok, tau, next)) in results.into_iter().enumerate() {
            ace_f[ii] = acc;
            ar_f[ii] = r;
            vd_f[ii] = v;
            if SHIFT {
                o.shift_g[npb + ii] = g;
                o.shift_div[npb + ii] = div;
                o.shift_ok[npb + ii] = ok;
            }
            if V::SPS {
                o.tau_new[npb + ii] = tau;
            }
            if C::ENABLED {
                o.kgc_next[npb + ii] = next;
            }
        }
    }
}

/// Number of interacting pairs (i, j) within 2h that the force loop evaluates (each ordered pair
/// counted once per particle that sums it), for benchmark reports.
pub fn count_pairs(inp: &Input) -> u64 {
    let fourh2 = 4.0 * inp.c.h * inp.c.h;
    let npb = inp.npb;
    (0..inp.pos.len())
        .into_par_iter()
        .map(|i| {
            let cell = inp.grid.coords(inp.pos[i]);
            let mut n = 0u64;
            let mut count = |rg: std::ops::Range<usize>, sh: [f64; 3]| {
                for j in rg {
                    let (a, b) = (inp.pos[i], inp.pos[j]);
                    let d = [
                        (a[0] - b[0] - sh[0]) as f32,
                        (a[1] - b[1] - sh[1]) as f32,
                        (a[2] - b[2] - sh[2]) as f32,
                    ];
                    let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                    if r2 <= fourh2 && r2 >= 1e-18 {
                        n += 1;
                    }
                }
            };
            for_neighbour_rows(inp.grid, inp.fluid_cells, cell, &mut count);
            if i >= npb {
                for_neighbour_rows(inp.grid, inp.bound_cells, cell, &mut count);
            }
            n
        })
        .sum()
}
