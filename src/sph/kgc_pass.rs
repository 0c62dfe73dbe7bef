//! The kernel-gradient-correction pre-pass of a force evaluation (docs/kgc.md §8): for each
//! fluid particle, the moment sums over its fluid and boundary neighbours (src/kgc/moments.rs,
//! with V_j = m_j/ρ_j and the focal point's V_i W(0)), turned into the coefficients a_i, n_i
//! the force loop applies to every pair, blended toward the uncorrected gradient where the
//! support is truncated by a free surface (src/kgc/blend.rs). Same cell search and candidate filter as the force
//! loop (src/sph/interaction.rs).
//!
//! The pre-pass runs only when no coefficients are carried over (the first evaluation of a
//! run): afterwards the force loop accumulates the same sums ([`Sums::add`]) on the pairs it
//! visits anyway and [`finish`] turns them into the coefficients of the next evaluation, which
//! then applies coefficients one evaluation (half a symplectic step) old (docs/kgc.md §8.3).
use super::interaction::{Input, NbData, Row, Soa, Worker, filter};
use super::kernel::Kernel;
use crate::kgc::blend;
use crate::kgc::correction::Correction;
use crate::kgc::gradient::{Coeffs, Coeffs32};
use crate::kgc::moments::Moments;
use rayon::prelude::*;

/// Fills `out[i − npb]` with the coefficients of fluid particle i.
pub(super) fn coefficients<K: Kernel, C: Correction>(
    k: &K,
    inp: &Input,
    pf: &Soa,
    nb: &[NbData],
    thr: f32,
    out: &mut Vec<Coeffs32>,
) {
    if inp.two_d {
        coefficients_dim::<K, C, true>(k, inp, pf, nb, thr, out)
    } else {
        coefficients_dim::<K, C, false>(k, inp, pf, nb, thr, out)
    }
}

/// [`coefficients`] for 2D (x, z only) or 3D.
fn coefficients_dim<K: Kernel, C: Correction, const TWO_D: bool>(
    k: &K,
    inp: &Input,
    pf: &Soa,
    nb: &[NbData],
    thr: f32,
    out: &mut Vec<Coeffs32>,
) {
    if !C::ENABLED {
        return;
    }
    let npb = inp.npb;
    let nf = inp.pos.len() - npb;
    out.resize(nf, Coeffs32::default());
    let fourh2 = 4.0 * inp.c.h * inp.c.h;
    let w0 = k.w(0.0) as f64;
    out.par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .for_each_init(Worker::new, |w, (ii, c)| {
            let i = ii + npb;
            w.set_cell(inp, inp.grid.coords(inp.pos[i]), true);
            let Worker {
                fluid, bound, buf, ..
            } = w;
            let pfi = [pf.x[i], pf.y[i], pf.z[i]];
            let a = Acc {
                k,
                inp,
                pf,
                nb,
                thr,
                fourh2,
                i,
                pfi,
            };
            // The neighbour sums in f32 (like the force loop), per kind of neighbour mass.
            let mut sf = Sums::default();
            let mut sb = Sums::default();
            a.rows::<C, TWO_D>(fluid, buf, &mut sf);
            a.rows::<C, TWO_D>(bound, buf, &mut sb);
            *c = finish::<C>(inp, nb, i, &sf, &sb, w0);
        });
}

/// The coefficients of fluid particle `i` from its fluid sums `sf` and boundary sums `sb`
/// (`w0` = W(0)): moments, corrected-gradient coefficients, free-surface blend.
#[inline]
pub(super) fn finish<C: Correction>(
    inp: &Input,
    nb: &[NbData],
    i: usize,
    sf: &Sums,
    sb: &Sums,
    w0: f64,
) -> Coeffs32 {
    let Some(order) = C::ORDER else {
        return Coeffs32::default();
    };
    let axes = [true, !inp.two_d, true];
    let m = sf.moments(
        inp.massfluid,
        sb,
        inp.massbound,
        (inp.massfluid * nb[i].inv_rho) as f64,
        w0,
    );
    let co = Coeffs::new(&m, order, axes, inp.c.h as f64);
    co.to_f32(blend::factor(m.gamma, co.divisors(), axes))
}

/// The moment sums of src/kgc/moments.rs in single precision, without the neighbour mass
/// (applied once per kind of neighbour): Σ W/ρ_j, Σ W r/ρ_j, … over one kind.
#[derive(Debug, Default, Clone, Copy)]
pub(super) struct Sums {
    pub(super) gamma: f32,
    g1: [f32; 3],
    zeta: [f32; 3],
    pub(super) beta: [f32; 3],
    d1: [f32; 3],
    psi: [f32; 3],
}

impl Sums {
    /// Adds neighbour j: `vw` = W_ij/ρ_j, `vg` = ∇_i W_ij/ρ_j, `dx` = x_i − x_j (so
    /// r_ji = −dx); `TWO_D` skips y.
    #[inline(always)]
    pub(super) fn add<C: Correction, const TWO_D: bool>(
        &mut self,
        vw: f32,
        vg: [f32; 3],
        dx: [f32; 3],
    ) {
        self.gamma += vw;
        for a in [0, 1, 2] {
            if TWO_D && a == 1 {
                continue;
            }
            let (d, g) = (dx[a], vg[a]);
            self.g1[a] -= vw * d;
            self.beta[a] += g;
            self.d1[a] -= g * d;
            if C::SECOND {
                let d2 = d * d;
                self.zeta[a] += vw * d2;
                self.psi[a] += g * d2;
            }
        }
    }

    /// The moments of the fluid sums `self` (mass `mf`) and boundary sums `b` (mass `mb`),
    /// with the focal point (volume `v_i`, kernel `w0`).
    fn moments(&self, mf: f32, b: &Sums, mb: f32, v_i: f64, w0: f64) -> Moments {
        let (mf, mb) = (mf as f64, mb as f64);
        let mix = |f: f32, b: f32| mf * f as f64 + mb * b as f64;
        let mix3 = |f: [f32; 3], b: [f32; 3]| [0, 1, 2].map(|k| mix(f[k], b[k]));
        let mut m = Moments::focal(v_i, w0);
        m.gamma += mix(self.gamma, b.gamma);
        m.g1 = mix3(self.g1, b.g1);
        m.zeta = mix3(self.zeta, b.zeta);
        m.beta = mix3(self.beta, b.beta);
        m.d1 = mix3(self.d1, b.d1);
        m.psi = mix3(self.psi, b.psi);
        m
    }
}

/// What the sums of one particle read.
struct Acc<'a, K> {
    k: &'a K,
    inp: &'a Input<'a>,
    pf: &'a Soa,
    nb: &'a [NbData],
    thr: f32,
    fourh2: f32,
    i: usize,
    pfi: [f32; 3],
}

impl<K: Kernel> Acc<'_, K> {
    /// Adds the neighbours of `rows` to `s` (y skipped in 2D).
    #[inline(always)]
    fn rows<C: Correction, const TWO_D: bool>(
        &self,
        rows: &[Row],
        buf: &mut Vec<u32>,
        s: &mut Sums,
    ) {
        let pi = self.inp.pos[self.i];
        let mut t = *s;
        for row in rows {
            let q = [
                self.pfi[0] - row.shf[0],
                self.pfi[1] - row.shf[1],
                self.pfi[2] - row.shf[2],
            ];
            let n = filter(self.pf, row, q, self.thr, buf);
            let sh = row.sh;
            for &j in &buf[..n] {
                let j = j as usize;
                let pj = self.inp.pos[j];
                // Same pair test and f32 offsets as the force loop's make_pair.
                let dx = [
                    (pi[0] - (pj[0] + sh[0])) as f32,
                    (pi[1] - (pj[1] + sh[1])) as f32,
                    (pi[2] - (pj[2] + sh[2])) as f32,
                ];
                let r2 = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
                if r2 > self.fourh2 || r2 < 1e-18 {
                    continue;
                }
                let r = r2.sqrt();
                // W/ρ_j and ∇_i W/ρ_j = fac·dx/ρ_j.
                let inv_rho = self.nb[j].inv_rho;
                let vf = self.k.fac(r) * inv_rho;
                let vg = [vf * dx[0], vf * dx[1], vf * dx[2]];
                t.add::<C, TWO_D>(self.k.w(r) * inv_rho, vg, dx);
            }
        }
        *s = t;
    }
}
