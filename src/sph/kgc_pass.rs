//! The corrected solver's fluid particles in scalar form (docs/kgc.md §8; the batched form,
//! used where the options allow, is src/sph/kgc_batch.rs), over each fluid particle's pairs
//! gathered by [`gather`] (cell search, candidate filter, 2h test and kernel values, the same
//! as the uncorrected force loop of src/sph/interaction.rs):
//! * [`corrected_particle`], the force loop: the pair terms with the corrected gradient in the
//!   continuity equation and the conservative pressure term m_j (p_i Gᵠ_ij − p_j Gᵠ_ji)/(ρ_i ρ_j)
//!   (src/kgc/pressure.rs), with the coefficients of both particles carried from the previous
//!   evaluation (`Ctx::kgc`, docs/kgc.md §8.3), and the moment sums over the same pairs
//!   (src/kgc/moments.rs, with V_j = m_j/ρ_j and the focal point's V_i W(0)) turned into the
//!   coefficients ñ_i, ã_i of the blended gradient Gᵠ_ij = ñ_i∘∇_i W_ij + ã_i W_ij
//!   (src/kgc/blend.rs, [`finish`]) for the next evaluation;
//! * [`coefficients`], the same moments alone in a pass before the force loop, where no
//!   coefficients are carried (the first evaluation, after exclusions).
use super::interaction::{Acc, Ctx, FocalI, Geo, Input, NbData, Row, Worker, filter, pair_from};
use super::interaction::{pair_geo, pair_terms};
use super::kernel::Kernel;
use super::physics::{Ddt, Viscosity};
use crate::kgc::blend;
use crate::kgc::correction::Correction;
use crate::kgc::gradient::Coeffs32;
use crate::kgc::lanes::MomentSums as Sums;
use crate::kgc::pressure::pressure_pair;
use rayon::prelude::*;

/// Fills `out` (one entry per particle) with the blended coefficients of every fluid
/// particle, and [`Coeffs32::IDENTITY`] for the boundary particles.
pub(super) fn coefficients<K: Kernel, V: Viscosity, D: Ddt, C: Correction>(
    cx: &Ctx<K, V, D>,
    out: &mut Vec<Coeffs32>,
) {
    for_each_fluid(cx, out, |w, i| {
        let (pf, pb) = gather_both(cx, w, i);
        particle_coeffs::<K, V, D, C>(cx, i, pf, pb)
    });
}

/// Fills `out` (one entry per particle) with `of(worker, i)` for every fluid particle i (its
/// cell set in the worker), in parallel, and [`Coeffs32::IDENTITY`] for the boundary
/// particles: the pass of [`coefficients`] and of its batched form (src/sph/kgc_batch.rs).
pub(super) fn for_each_fluid<K, V, D>(
    cx: &Ctx<K, V, D>,
    out: &mut Vec<Coeffs32>,
    of: impl Fn(&mut Worker, usize) -> Coeffs32 + Sync + Send,
) where
    K: Sync,
    V: Sync,
    D: Sync,
{
    let inp = cx.inp;
    let npb = inp.npb;
    out.clear();
    out.resize(inp.pos.len(), Coeffs32::IDENTITY);
    out[npb..]
        .par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .for_each_init(Worker::new, |w, (ii, k)| {
            let i = ii + npb;
            w.set_cell(inp, inp.grid.coords(inp.pos[i]), true);
            *k = of(w, i);
        });
}

/// All sums of fluid particle `i` with the corrected gradient, added to `a` (its cell is set
/// in `w`; the coefficients the pairs use are in `cx.kgc`); returns the coefficients of i at
/// this state, for the next evaluation.
#[inline(always)]
pub(super) fn corrected_particle<
    K: Kernel,
    V: Viscosity,
    D: Ddt,
    const SHIFT: bool,
    const SERIES: bool,
    C: Correction,
>(
    cx: &Ctx<K, V, D>,
    w: &mut Worker,
    i: usize,
    a: &mut Acc,
) -> Coeffs32 {
    let (pf, pb) = gather_both(cx, w, i);
    pairs::<K, V, D, SHIFT, false, SERIES, C>(cx, i, pf, a);
    pairs::<K, V, D, SHIFT, true, SERIES, C>(cx, i, pb, a);
    particle_coeffs::<K, V, D, C>(cx, i, pf, pb)
}

/// The coefficients of fluid particle `i` from its pairs with the fluid (`pf`) and the
/// boundary (`pb`).
#[inline(always)]
fn particle_coeffs<K, V, D, C: Correction>(
    cx: &Ctx<K, V, D>,
    i: usize,
    pf: &[Geo],
    pb: &[Geo],
) -> Coeffs32 {
    let inp = cx.inp;
    let mut s = Sums::default();
    if inp.two_d {
        sums::<C, true>(&mut s, cx.nb, pf, inp.massfluid);
        sums::<C, true>(&mut s, cx.nb, pb, inp.massbound);
    } else {
        sums::<C, false>(&mut s, cx.nb, pf, inp.massfluid);
        sums::<C, false>(&mut s, cx.nb, pb, inp.massbound);
    }
    finish::<C>(inp, cx.nb, i, &s, cx.w0)
}

/// The pairs of fluid particle `i` (its cell set in `w`) with its fluid and its boundary
/// neighbours, gathered into the worker's buffer by [`gather`].
#[inline(always)]
fn gather_both<'w, K: Kernel, V, D>(
    cx: &Ctx<K, V, D>,
    w: &'w mut Worker,
    i: usize,
) -> (&'w [Geo], &'w [Geo]) {
    let Worker {
        fluid,
        bound,
        buf,
        geo,
        ..
    } = w;
    let nfl = gather(cx, i, fluid, buf, geo, 0);
    let n = gather(cx, i, bound, buf, geo, nfl);
    geo[..n].split_at(nfl)
}

/// Writes to `geo[start..]` the pairs of fluid particle `i` with the particles of `rows`
/// (within 2h, r > 0), with W_ij, and returns the end of what it wrote (the buffer grows to
/// hold every candidate, so the writes need no capacity check).
#[inline(always)]
fn gather<K: Kernel, V, D>(
    cx: &Ctx<K, V, D>,
    i: usize,
    rows: &[Row],
    buf: &mut Vec<u32>,
    geo: &mut Vec<Geo>,
    start: usize,
) -> usize {
    let inp = cx.inp;
    let pi = inp.pos[i];
    let pfi = [cx.pf.x[i], cx.pf.y[i], cx.pf.z[i]];
    let mut end = start;
    for row in rows {
        let q = [
            pfi[0] - row.shf[0],
            pfi[1] - row.shf[1],
            pfi[2] - row.shf[2],
        ];
        let n = filter(cx.pf, row, q, cx.thr, buf);
        if geo.len() < end + n {
            geo.resize(end + n, Geo::default());
        }
        let sh = row.sh;
        for &j in &buf[..n] {
            let pj = inp.pos[j as usize];
            if let Some(g) = pair_geo::<K, true>(&cx.k, cx.fourh2, inp.c.eta2, pi, pj, sh, j) {
                geo[end] = g;
                end += 1;
            }
        }
    }
    end
}

/// Adds to `s` the moment sums over the pairs `geo` (one kind of neighbour, of mass `mass`);
/// `TWO_D` skips y.
#[inline(always)]
fn sums<C: Correction, const TWO_D: bool>(s: &mut Sums, nb: &[NbData], geo: &[Geo], mass: f32) {
    for g in geo {
        // V_j W and V_j ∇_i W = V_j fac·dx, V_j = m_j/ρ_j.
        let v = mass * nb[g.j as usize].inv_rho;
        let vf = g.fac * v;
        let vg = [vf * g.dx[0], vf * g.dx[1], vf * g.dx[2]];
        s.add::<C, TWO_D>(g.w * v, vg, g.dx);
    }
}

/// The pair terms of fluid particle `i` over `geo` (fluid or boundary neighbours, `BOUND`)
/// with the blended corrected gradients of this evaluation (`cx.kgc`).
#[inline(always)]
fn pairs<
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
    geo: &[Geo],
    acc_out: &mut Acc,
) {
    // The sums live in a local copy (kept in registers), written back once.
    let mut acc = *acc_out;
    let fi = FocalI::new::<K, V, D, BOUND>(cx, i);
    let ki = &cx.kgc[i];
    for g in geo {
        let j = g.j as usize;
        let dj = &cx.nb[j];
        let p = pair_from(g, &fi.di, dj, fi.mass_j);
        let gk = ki.weight(p.fr, g.w);
        let kj = if BOUND {
            &Coeffs32::IDENTITY
        } else {
            &cx.kgc[j]
        };
        let prs = pressure_pair(
            fi.di.p_rho * p.inv_rho_j,
            dj.p_rho * fi.di.inv_rho,
            gk,
            kj,
            p.fr,
            g.w,
        );
        pair_terms::<K, V, D, SHIFT, BOUND, SERIES, C>(
            cx, &fi, &mut acc, j, dj, &p, g.tens, gk, prs,
        );
    }
    *acc_out = acc;
}

/// The coefficients of fluid particle `i` from its moment sums `s` (over both kinds of
/// neighbour; `w0` = W(0)): moments, corrected-gradient coefficients
/// (with order 2, mixed with the first-order ones by the order-2 limiter, docs/kgc.md §8.2),
/// free-surface blend.
#[inline]
pub(super) fn finish<C: Correction>(
    inp: &Input,
    nb: &[NbData],
    i: usize,
    s: &Sums,
    w0: f64,
) -> Coeffs32 {
    let Some(order) = C::ORDER else {
        return Coeffs32::default();
    };
    let axes = [true, !inp.two_d, true];
    let m = s.moments::<C>(axes, (inp.massfluid * nb[i].inv_rho) as f64, w0);
    blend::solver_coeffs(&m, order, axes, inp.c.h as f64)
}
