//! The batched form of the corrected solver's fluid particles (docs/kgc.md §8, §8.3, §10): the
//! same equations as the scalar src/sph/kgc_pass.rs, evaluated on the lanes of
//! src/sph/pair_batch.rs ([`Chunk`] gather, [`lane_geo`]/[`lane_pair`], [`run_on`] for the
//! baseline and AVX2 builds):
//!
//! * [`corrected_particle`], the force loop, one gather per kind of neighbour: in a first loop
//!   over the lanes the moment sums (the coefficients of the next evaluation, §8.3) and the
//!   corrected terms of the scalar `pairs` — the conservative pressure pair with the focal
//!   particle's carried coefficients and the neighbour's, gathered into coefficient lanes next
//!   to the chunk ([`KChunk`]; boundary neighbours have ñ = 1, ã = 0), and the continuity term
//!   with Gᵠ_ij; in a second loop the uncorrected terms (viscosity, the cubic kernel's tensile
//!   term, density diffusion, the dt term) as in the uncorrected lanes;
//! * [`coefficients`], the moments alone, for the evaluations that have no carried
//!   coefficients.
//!
//! Each pair's contributions are bitwise those of the scalar path (same kernel values,
//! [`super::kernel::Kernel::w_sel`], same operations); the sums differ from it by the order
//! of the additions (lanes), i.e. by rounding: the test is tests/sph_pair_batch.rs.
//! `SURGE_PAIR_PATH=scalar` selects the scalar corrected path.
use super::interaction::{Acc, Ctx, FocalI, Worker};
use super::kernel::Kernel;
use super::kgc_pass;
use super::pair_batch::{Chunk, KChunk, L, LaneBody, hmax, hsum, lane_geo, lane_pair, run_on};
use super::physics::{Ddt, Viscosity};
use crate::kgc::correction::Correction;
use crate::kgc::gradient::Coeffs32;
use crate::kgc::lanes::{MomentSums as Sums, SumLanes};
use crate::kgc::pressure::pressure_pair;
use std::marker::PhantomData;

/// The batched [`kgc_pass::coefficients`]: `out` gets the blended coefficients of every fluid
/// particle and [`Coeffs32::IDENTITY`] for the boundary particles.
pub(super) fn coefficients<K: Kernel, V: Viscosity, D: Ddt, C: Correction, const AVX2: bool>(
    cx: &Ctx<K, V, D>,
    out: &mut Vec<Coeffs32>,
) {
    kgc_pass::for_each_fluid(cx, out, |w, i| {
        let s = if cx.inp.two_d {
            moment_sums::<K, V, D, C, AVX2, true>(cx, w, i)
        } else {
            moment_sums::<K, V, D, C, AVX2, false>(cx, w, i)
        };
        kgc_pass::finish::<C>(cx.inp, cx.nb, i, &s, cx.w0)
    });
}

/// The moment sums of fluid particle `i` (its cell set in `w`) over its fluid and its
/// boundary neighbours, with their masses.
#[inline(always)]
fn moment_sums<
    K: Kernel,
    V: Viscosity,
    D: Ddt,
    C: Correction,
    const AVX2: bool,
    const TWO_D: bool,
>(
    cx: &Ctx<K, V, D>,
    w: &mut Worker,
    i: usize,
) -> Sums {
    let inp = cx.inp;
    let Worker {
        fluid,
        bound,
        buf,
        lanes,
        ..
    } = w;
    let (pi, pfi) = (inp.pos[i], [cx.pf.x[i], cx.pf.y[i], cx.pf.z[i]]);
    // The moments read the lane geometry, ρ_j and the neighbours' mass (`mass_j`) only.
    let mut a = Acc::zero();
    let mut s = SumLanes::default();
    let fi = FocalI::new::<K, V, D, false>(cx, i);
    let ch = lanes.gather(cx.pf, inp.pos, cx.nb, pi, pfi, fluid, cx.thr, buf);
    run_on::<Moments<C, TWO_D>, K, V, D, AVX2>(cx, &fi, ch, &[], &mut a, &mut s);
    let fi = FocalI::new::<K, V, D, true>(cx, i);
    let ch = lanes.gather(cx.pf, inp.pos, cx.nb, pi, pfi, bound, cx.thr, buf);
    run_on::<Moments<C, TWO_D>, K, V, D, AVX2>(cx, &fi, ch, &[], &mut a, &mut s);
    s.reduce::<C, TWO_D>()
}

/// All sums of fluid particle `i` (its cell set in `w`) with the corrected gradient, added to
/// `a` (the batched [`kgc_pass::corrected_particle`]; the coefficients are in `cx.kgc`).
#[inline(always)]
pub(super) fn corrected_particle<
    K: Kernel,
    V: Viscosity,
    D: Ddt,
    const SERIES: bool,
    C: Correction,
    const AVX2: bool,
>(
    cx: &Ctx<K, V, D>,
    w: &mut Worker,
    i: usize,
    a: &mut Acc,
) -> Coeffs32 {
    let s = if cx.inp.two_d {
        kinds::<K, V, D, SERIES, C, AVX2, true>(cx, w, i, a)
    } else {
        kinds::<K, V, D, SERIES, C, AVX2, false>(cx, w, i, a)
    };
    kgc_pass::finish::<C>(cx.inp, cx.nb, i, &s, cx.w0)
}

/// The lane sums of particle `i` over its fluid and its boundary neighbours (each gathered
/// into the worker's lanes and summed before the next gather); returns the moment sums of
/// both, with their masses.
#[inline(always)]
fn kinds<
    K: Kernel,
    V: Viscosity,
    D: Ddt,
    const SERIES: bool,
    C: Correction,
    const AVX2: bool,
    const TWO_D: bool,
>(
    cx: &Ctx<K, V, D>,
    w: &mut Worker,
    i: usize,
    a: &mut Acc,
) -> Sums {
    let inp = cx.inp;
    let Worker {
        fluid,
        bound,
        buf,
        lanes,
        ..
    } = w;
    let (pi, pfi) = (inp.pos[i], [cx.pf.x[i], cx.pf.y[i], cx.pf.z[i]]);
    let mut s = SumLanes::default();
    let mut fi = FocalI::new::<K, V, D, false>(cx, i);
    fi.kgc = cx.kgc[i];
    let (ch, kc) = lanes
        .gather_with_coeffs::<TWO_D>(cx.pf, inp.pos, cx.nb, cx.kgc, pi, pfi, fluid, cx.thr, buf);
    run_on::<Corrected<C, false, SERIES, TWO_D>, K, V, D, AVX2>(cx, &fi, ch, kc, a, &mut s);
    let mut fi = FocalI::new::<K, V, D, true>(cx, i);
    fi.kgc = cx.kgc[i];
    let ch = lanes.gather(cx.pf, inp.pos, cx.nb, pi, pfi, bound, cx.thr, buf);
    run_on::<Corrected<C, true, SERIES, TWO_D>, K, V, D, AVX2>(cx, &fi, ch, &[], a, &mut s);
    s.reduce::<C, TWO_D>()
}

/// The moment sums over `chunks` (one kind of neighbour, of mass `mass_j`), added to `out`,
/// as `kgc_pass`'s `sums`.
struct Moments<C, const TWO_D: bool>(PhantomData<C>);

impl<K: Kernel, V: Viscosity, D: Ddt, C: Correction, const TWO_D: bool> LaneBody<K, V, D>
    for Moments<C, TWO_D>
{
    type Out = SumLanes;

    #[inline(always)]
    fn run(
        cx: &Ctx<K, V, D>,
        fi: &FocalI,
        chunks: &[Chunk],
        _: &[KChunk],
        _: &mut Acc,
        out: &mut SumLanes,
    ) {
        let (fourh2, eta2) = (cx.fourh2, cx.inp.c.eta2);
        let mass_j = fi.mass_j;
        // The sums in a local copy (kept in registers), written back once.
        let mut s = *out;
        for ch in chunks {
            for t in 0..L {
                let g = lane_geo::<K, true>(&cx.k, ch, t, fourh2, eta2);
                // V_j W and V_j ∇_i W = V_j fac·dx, V_j = m_j/ρ_j.
                let v = mass_j * ch.inv_rho[t];
                let vf = g.fac * v;
                let vg = [vf * g.dx[0], vf * g.dx[1], vf * g.dx[2]];
                s.add::<C, TWO_D>(t, g.w * v, vg, g.dx);
            }
        }
        *out = s;
    }
}

/// The loop of fluid particle `fi` over `chunks` (fluid neighbours with their coefficients
/// `kc`, or boundary neighbours with `BOUND`): adds its moment sums to `out` and the
/// uncorrected terms to `a`.
struct Corrected<C, const BOUND: bool, const SERIES: bool, const TWO_D: bool>(PhantomData<C>);

impl<
    K: Kernel,
    V: Viscosity,
    D: Ddt,
    C: Correction,
    const BOUND: bool,
    const SERIES: bool,
    const TWO_D: bool,
> LaneBody<K, V, D> for Corrected<C, BOUND, SERIES, TWO_D>
{
    type Out = SumLanes;

    #[inline(always)]
    fn run(
        cx: &Ctx<K, V, D>,
        fi: &FocalI,
        chunks: &[Chunk],
        kc: &[KChunk],
        a: &mut Acc,
        out: &mut SumLanes,
    ) {
        let c = &cx.inp.c;
        let (fourh2, eta2) = (cx.fourh2, c.eta2);
        let (di, mass_j, visco) = (&fi.di, fi.mass_j, fi.visco);
        // The moment sums in a local copy (kept in registers), written back once.
        let mut s = *out;
        let mut acc = [[0.0f32; L]; 3];
        let mut ar = [0.0f32; L];
        let mut vd = [0.0f32; L];
        let mut ddt = [0.0f32; L];
        let mut any = [false; L];
        let ki = &fi.kgc;
        for (n, ch) in chunks.iter().enumerate() {
            // The neighbours' coefficients (boundary neighbours: none, ñ = 1 and ã = 0).
            let kc = if BOUND { &KChunk::IDENTITY } else { &kc[n] };
            for t in 0..L {
                let g = lane_geo::<K, true>(&cx.k, ch, t, fourh2, eta2);
                let p = lane_pair(&g, di, ch, t, mass_j);
                // The moments (as `kgc_pass::sums`): V_j W and V_j ∇_i W = V_j fac·dx.
                let v = mass_j * ch.inv_rho[t];
                let vf = g.fac * v;
                let vg = [vf * g.dx[0], vf * g.dx[1], vf * g.dx[2]];
                s.add::<C, TWO_D>(t, g.w * v, vg, g.dx);
                // The corrected terms, as the scalar path's `pairs`. In 2D the neighbour's
                // y coefficients are not gathered and read as 0: they multiply ∇ʸW = 0 and
                // W (with ãʸ = 0), so the term is unchanged.
                let y = |v: &[[f32; L]; 3]| if TWO_D { 0.0 } else { v[1][t] };
                let kj = Coeffs32 {
                    n: [kc.n[0][t], y(&kc.n), kc.n[2][t]],
                    a: [kc.a[0][t], y(&kc.a), kc.a[2][t]],
                };
                let gi = ki.weight(p.fr, g.w);
                let prs = pressure_pair(
                    di.p_rho * p.inv_rho_j,
                    ch.p_rho[t] * di.inv_rho,
                    gi,
                    &kj,
                    p.fr,
                    g.w,
                );
                for k in [0, 1, 2] {
                    // 2D: y is 0 (∇ʸW = 0, ãʸ = 0), so its lanes are not summed.
                    if !(TWO_D && k == 1) {
                        acc[k][t] += -mass_j * prs[k];
                    }
                }
                ar[t] += p.continuity(gi);
            }
            // The uncorrected terms in a second loop over the same lanes (the geometry
            // evaluated again): in one loop with all the sums above, the optimiser did not
            // vectorise the lanes once density diffusion was among them (measured).
            for t in 0..L {
                let g = lane_geo::<K, false>(&cx.k, ch, t, fourh2, eta2);
                let p = lane_pair(&g, di, ch, t, mass_j);
                // Viscosity, and the cubic kernel's tensile term −m_j f⁴ (R_i + R_j) ∇_i W_ij.
                let va = cx.visc.ace(c, visco, &p);
                let tm = -mass_j * g.tens * (di.tensile + ch.tensile[t]);
                for k in [0, 1, 2] {
                    if !(TWO_D && k == 1) {
                        acc[k][t] += if K::TENSILE {
                            va[k] + tm * p.fr[k]
                        } else {
                            va[k]
                        };
                    }
                }
                vd[t] = vd[t].max(super::physics::keep_if(g.ok, p.visc_dt()));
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
        for (k, (sum, lanes)) in a.acc.iter_mut().zip(acc).enumerate() {
            if !(TWO_D && k == 1) {
                *sum += hsum(lanes);
            }
        }
        a.ar += hsum(ar);
        a.vd = a.vd.max(hmax(vd));
        if BOUND {
            a.has_bound |= any.iter().any(|&b| b);
        } else if D::ENABLED {
            a.ddt_sum += hsum(ddt);
        }
        *out = s;
    }
}
