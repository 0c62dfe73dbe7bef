//! The corrected kernel gradient of one particle (docs/kgc.md §5):
//! W̃'ᵅ_ij = nᵅ_i (W'ᵅ_ij + aᵅ_i W_ij) for j ≠ i, with a from [`super::mollifier`] and n from
//! [`super::normalise`]; and the focal-point weight V_i W̃'ᵅ_ii = −Σ_{j≠i} V_j W̃'ᵅ_ij (the
//! 0th-order condition; for order 1 it equals the mollified nᵅ aᵅ V_i W(0), for order 2 it is the
//! talk's unmollified focal correction, which leaves the r and r² moments untouched).
//!
//! With the 0th-order condition, Σ_j V_j f_j W̃'_ij (focal point included) equals the difference
//! form Σ_{j≠i} V_j (f_j − f_i) W̃'_ij, which the solver uses (no focal term needed).
use super::moments::Moments;
use super::{Order, mollifier, normalise};

/// Per-particle correction coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coeffs {
    /// Mollifier aᵅ.
    pub a: [f64; 3],
    /// Normalisation nᵅ = 1/Dᵅ (0 on axes that are not differentiated, e.g. y in 2D).
    pub n: [f64; 3],
    /// V_i W̃'ᵅ_ii.
    pub focal: [f64; 3],
    /// Axes on which the second-order condition holds (order 2 without fallback).
    pub second: [bool; 3],
}

impl Coeffs {
    /// The coefficients of a particle with moments `m`; `axes` the differentiated axes
    /// ([true, false, true] in 2D), `h` the smoothing length.
    pub fn new(m: &Moments, order: Order, axes: [bool; 3], h: f64) -> Coeffs {
        let c = Coeffs::first_order(m, axes, h);
        let c = if order == Order::Second {
            c.raised(m, axes, h)
        } else {
            c
        };
        c.with_focal(m)
    }

    /// The first-order coefficients, without the focal weight (`focal` is 0: the solvers use
    /// the difference form and do not need it; [`Coeffs::new`] adds it).
    #[inline]
    pub fn first_order(m: &Moments, axes: [bool; 3], h: f64) -> Coeffs {
        let a = mollifier::alpha(m, Order::First, axes, h);
        let n = normalise::normaliser(m, a, axes);
        Coeffs {
            a,
            n,
            focal: [0.0; 3],
            second: [false; 3],
        }
    }

    /// `self` (first order, from [`Coeffs::first_order`]) raised to second order where its
    /// normalisation is well conditioned, first order elsewhere (src/kgc/normalise.rs,
    /// D2_MIN); without the focal weight.
    #[inline]
    pub fn raised(&self, m: &Moments, axes: [bool; 3], h: f64) -> Coeffs {
        let mut c = *self;
        let a2 = mollifier::alpha(m, Order::Second, axes, h);
        for k in 0..3 {
            let d = normalise::divisor(m, a2, k);
            if axes[k] && d.abs() >= normalise::D2_MIN {
                c.a[k] = a2[k];
                c.n[k] = 1.0 / d;
                c.second[k] = true;
            }
        }
        c
    }

    /// `self` with the focal weight V_i W̃'ᵅ_ii of its a and n.
    fn with_focal(mut self, m: &Moments) -> Coeffs {
        for k in 0..3 {
            // Σ_{j≠i} V_j Ŵ'_ij = β + a (γ − V_i W(0)).
            self.focal[k] = -self.n[k] * (m.beta[k] + self.a[k] * (m.gamma - m.gamma_self));
        }
        self
    }

    /// The normalisation divisors Dᵅ = 1/nᵅ actually used (0 on axes not differentiated).
    /// The operator (1 − t)·`c1` + t·`c2` (per axis nᵅ and nᵅaᵅ are mixed, which mixes the
    /// weights nᵅ(W' + aᵅW) linearly): both satisfy the 0th- and 1st-order conditions, so the
    /// mix does too; the 2nd-order one holds where t = 1 (`second` is `c2`'s there, else none).
    /// Used by the solver's order-2 limiter (src/kgc/blend.rs, `second_order_factor`).
    pub fn mix(c1: &Coeffs, c2: &Coeffs, t: f64) -> Coeffs {
        let mut out = *c1;
        for k in 0..3 {
            let n = (1.0 - t) * c1.n[k] + t * c2.n[k];
            let na = (1.0 - t) * c1.n[k] * c1.a[k] + t * c2.n[k] * c2.a[k];
            out.n[k] = n;
            out.a[k] = if n != 0.0 { na / n } else { 0.0 };
            out.focal[k] = (1.0 - t) * c1.focal[k] + t * c2.focal[k];
            out.second[k] = t == 1.0 && c2.second[k];
        }
        out
    }

    pub fn divisors(&self) -> [f64; 3] {
        self.n.map(|n| if n != 0.0 { 1.0 / n } else { 0.0 })
    }

    /// W̃'_ij from the uncorrected gradient ∇_i W_ij and the kernel value W_ij (j ≠ i).
    #[inline(always)]
    pub fn weight(&self, grad: [f64; 3], w: f64) -> [f64; 3] {
        [0, 1, 2].map(|k| self.n[k] * (grad[k] + self.a[k] * w))
    }

    /// The coefficients packed in single precision for the solver's pair loop, blended with
    /// the uncorrected gradient by `phi` ∈ [0, 1] (src/kgc/blend.rs): the loop's weight is
    /// then φ W̃'_ij + (1 − φ) ∇_i W_ij. `phi` = 1 gives the corrected gradient exactly.
    pub fn to_f32(&self, phi: f64) -> Coeffs32 {
        Coeffs32 {
            a: [0, 1, 2].map(|k| (phi * self.n[k] * self.a[k]) as f32),
            n: [0, 1, 2].map(|k| (1.0 + phi * (self.n[k] - 1.0)) as f32),
        }
    }
}

/// [`Coeffs`] as the force loop reads them, blended (see [`Coeffs::to_f32`]): the weight is
/// nᵅ ∇ᵅW + aᵅ W (the focal weight is not needed: the loop sums over j ≠ i).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Coeffs32 {
    pub a: [f32; 3],
    pub n: [f32; 3],
}

impl Coeffs32 {
    /// The uncorrected gradient (ñ = 1, ã = 0): the coefficients of particles whose
    /// operators are not corrected (the DBC boundary particles, docs/kgc.md §8 item 3).
    pub const IDENTITY: Coeffs32 = Coeffs32 {
        a: [0.0; 3],
        n: [1.0; 3],
    };

    /// The blended weight φ W̃'_ij + (1 − φ) ∇_i W_ij in single precision.
    #[inline(always)]
    pub fn weight(&self, grad: [f32; 3], w: f32) -> [f32; 3] {
        [
            self.n[0] * grad[0] + self.a[0] * w,
            self.n[1] * grad[1] + self.a[1] * w,
            self.n[2] * grad[2] + self.a[2] * w,
        ]
    }
}
