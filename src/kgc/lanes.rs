//! The correction's sums and coefficients in lanes of [`L`] pairs, shared by the batched pair
//! loops of the uniform solver (src/sph/kgc_batch.rs, src/sph/pair_batch.rs) and of the VR
//! solver (src/vr/lanes.rs):
//! * [`MomentSums`], the moment sums of src/kgc/moments.rs in single precision, and their
//!   lane form [`SumLanes`] (one value per lane, reduced once per particle);
//! * [`KChunk`], the neighbours' blended coefficients ñ_j, ã_j in lanes (the p_j part of the
//!   conservative pressure term, src/kgc/pressure.rs);
//! * [`hsum`], the fixed summation tree of the lanes.
use super::correction::Correction;
use super::gradient::Coeffs32;
use super::moments::Moments;

/// Lanes per chunk: one AVX2 register of f32.
pub const L: usize = 8;

/// Σ of the lanes in a fixed tree.
#[inline(always)]
pub fn hsum(v: [f32; L]) -> f32 {
    ((v[0] + v[1]) + (v[2] + v[3])) + ((v[4] + v[5]) + (v[6] + v[7]))
}

/// The moment sums of src/kgc/moments.rs in single precision over the neighbours j ≠ i (both
/// kinds): Σ V_j W_ij, Σ V_j W_ij r_ji, … with V_j = m_j/ρ_j.
#[derive(Debug, Default, Clone, Copy)]
pub struct MomentSums {
    pub gamma: f32,
    pub g1: [f32; 3],
    pub zeta: [f32; 3],
    pub beta: [f32; 3],
    pub d1: [f32; 3],
    pub psi: [f32; 3],
}

impl MomentSums {
    /// Adds neighbour j: `vw` = V_j W_ij, `vg` = V_j ∇_i W_ij, `dx` = x_i − x_j (so
    /// r_ji = −dx); `TWO_D` skips y.
    #[inline(always)]
    pub fn add<C: Correction, const TWO_D: bool>(&mut self, vw: f32, vg: [f32; 3], dx: [f32; 3]) {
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

    /// The moments of the sums `self` with the focal point (volume
    /// `v_i`, kernel `w0`): those of the differentiated `axes` and, with order 2, ζ and ψ; the
    /// others stay 0 (they are sums of zeros, and no coefficient reads them).
    #[inline(always)]
    pub fn moments<C: Correction>(&self, axes: [bool; 3], v_i: f64, w0: f64) -> Moments {
        let conv = |v: [f32; 3]| {
            let mut out = [0.0; 3];
            for k in 0..3 {
                if axes[k] {
                    out[k] = v[k] as f64;
                }
            }
            out
        };
        let mut m = Moments::focal(v_i, w0);
        m.gamma += self.gamma as f64;
        m.g1 = conv(self.g1);
        m.beta = conv(self.beta);
        m.d1 = conv(self.d1);
        if C::SECOND {
            m.zeta = conv(self.zeta);
            m.psi = conv(self.psi);
        }
        m
    }
}

/// The moment sums of [`MomentSums`], one value per lane (over both kinds of neighbour, each pair
/// with its neighbour's mass).
#[derive(Default, Clone, Copy)]
pub struct SumLanes {
    gamma: [f32; L],
    g1: [[f32; L]; 3],
    zeta: [[f32; L]; 3],
    beta: [[f32; L]; 3],
    d1: [[f32; L]; 3],
    psi: [[f32; L]; 3],
}

impl SumLanes {
    /// [`MomentSums`]' `add` on lane t: `vw` = V_j W_ij, `vg` = V_j ∇_i W_ij, `dx` = x_i − x_j.
    #[inline(always)]
    pub fn add<C: Correction, const TWO_D: bool>(
        &mut self,
        t: usize,
        vw: f32,
        vg: [f32; 3],
        dx: [f32; 3],
    ) {
        self.gamma[t] += vw;
        for a in [0, 1, 2] {
            if TWO_D && a == 1 {
                continue;
            }
            let (d, g) = (dx[a], vg[a]);
            self.g1[a][t] -= vw * d;
            self.beta[a][t] += g;
            self.d1[a][t] -= g * d;
            if C::SECOND {
                let d2 = d * d;
                self.zeta[a][t] += vw * d2;
                self.psi[a][t] += g * d2;
            }
        }
    }

    /// The sums over the lanes (in the fixed tree of [`hsum`]), of the sums that `add` writes
    /// only: without y in 2D and without ζ, ψ at order 1 (those stay 0, as they would sum
    /// to). The lanes hold both kinds of neighbour, each pair with its neighbour's mass, so
    /// there is one horizontal sum per moment: sixteen per kind of neighbour and their mix
    /// in f64 after were a quarter of the 2D overhead of KGC 1 (docs/kgc.md §10).
    #[inline(always)]
    pub fn reduce<C: Correction, const TWO_D: bool>(&self) -> MomentSums {
        let y = |v: &[f32; L]| if TWO_D { 0.0 } else { hsum(*v) };
        let h3 = |v: &[[f32; L]; 3]| [hsum(v[0]), y(&v[1]), hsum(v[2])];
        let second = |v| if C::SECOND { h3(v) } else { [0.0; 3] };
        MomentSums {
            gamma: hsum(self.gamma),
            g1: h3(&self.g1),
            zeta: second(&self.zeta),
            beta: h3(&self.beta),
            d1: h3(&self.d1),
            psi: second(&self.psi),
        }
    }
}

/// The blended KGC coefficients ñ_j, ã_j of the L neighbours of a chunk of neighbours (docs/kgc.md §8:
/// the p_j part of the conservative pressure term reads them; src/sph/kgc_batch.rs, src/vr/lanes.rs).
#[derive(Clone, Copy)]
#[repr(C, align(32))]
pub struct KChunk {
    pub n: [[f32; L]; 3],
    pub a: [[f32; L]; 3],
}

impl KChunk {
    /// The uncorrected gradient in every lane: the padding (its pair terms are masked anyway).
    pub const IDENTITY: KChunk = KChunk {
        n: [[1.0; L]; 3],
        a: [[0.0; L]; 3],
    };

    /// Sets lane t to `k`; `TWO_D` leaves y (not read in 2D, where ∇W and ã have no y).
    #[inline(always)]
    pub fn set<const TWO_D: bool>(&mut self, t: usize, k: &Coeffs32) {
        // Written out: as a loop over d with the 2D skip, the 2D dam break's KGC 1 step took
        // 158.8 M instructions instead of 138.7 M (cachegrind, docs/kgc.md §10).
        self.n[0][t] = k.n[0];
        self.a[0][t] = k.a[0];
        if !TWO_D {
            self.n[1][t] = k.n[1];
            self.a[1][t] = k.a[1];
        }
        self.n[2][t] = k.n[2];
        self.a[2][t] = k.a[2];
    }
}
