//! The solver's free-surface limiter of the correction (docs/kgc.md §8.1; the order-2 limiter §8.2): the corrected
//! operators are blended back to the standard SPH ones where the kernel support is truncated
//! by a free surface, measured by the Shepard sum γ_i = Σ_j V_j W_ij (focal point included;
//! ≈ 1 on a full support, DBC walls included, 0.77 on a flat free surface and 0.59 at a free
//! corner for Wendland at h = √2 dp, V_i W(0) ≈ 0.28 for an isolated particle).
//!
//! Why: the corrected gradient at a free surface is a one-sided extrapolation from the fluid
//! side, which knows nothing of the dynamic condition p = 0 outside. The standard symmetric
//! form −Σ m_j (p_i + p_j)/(ρ_i ρ_j) ∇W carries that condition implicitly (the missing
//! neighbours act as p = 0: the term 2 p_i Σ_j V_j ∇W_ij), and with it the restoring force
//! on a surface particle whose density falls (p_i < 0 pulls it back). Without it the surface
//! particle that starts to separate sees only the larger pressure inside, is pushed further
//! out, its density falls further and the amplified (nᵅ ≈ 3.7 at the corner) one-sided
//! gradient runs away: the dam break's top free corner leaves at 16 m/s within 0.03 s.
//!
//! The blend factor φ_i = smoothstep((γ_i − [`GAMMA_OFF`]) / ([`GAMMA_ON`] − [`GAMMA_OFF`]))
//! is 1 on full supports (the correction acts there and at DBC walls, whose particles fill the
//! support) and 0 on the free-surface row, at splashes and for isolated particles, where the
//! solver is then exactly the uncorrected one (no division by a vanishing moment either).
//! The blended gradient is Gᵠ_ij = φ_i G_ij + (1 − φ_i) ∇_i W_ij = ñ ∘ ∇_i W_ij + ã W_ij with
//! ñᵅ = 1 + φ(nᵅ − 1), ãᵅ = φ nᵅ aᵅ, the same two-coefficient form as the corrected one.
//! The solvers' momentum equation uses it in the conservative form
//! (p_i Gᵠ_ij − p_j Gᵠ_ji)/(ρ_i ρ_j) (src/kgc/pressure.rs, docs/kgc.md §8): with φ = 0 for both
//! particles of a pair its pressure term is the uncorrected one, so the blend gives the free
//! surface back the full uncorrected restoring term.

use super::Order;
use super::gradient::Coeffs32;
use super::moments::Moments;
use super::{mollifier, normalise};

/// Dᵅ at and below which the operators are the uncorrected ones.
pub const D_OFF: f64 = 0.5;
/// Dᵅ at and above which the correction is complete.
pub const D_ON: f64 = 0.8;
/// γ at and below which the operators are the uncorrected ones.
pub const GAMMA_OFF: f64 = 0.8;
/// γ at and above which the correction is complete.
pub const GAMMA_ON: f64 = 0.95;

/// |aᵅ| h of the second-order mollifier at and below which the solver uses order 2 fully.
pub const A2_ON: f64 = 0.3;
/// |aᵅ| h of the second-order mollifier at and above which the solver uses order 1.
pub const A2_OFF: f64 = 0.6;

/// C¹ ramp from 0 at `lo` to 1 at `hi` (smoothstep). Called with constant ends, so the
/// reciprocal of the span folds and the ramp is a multiply.
#[inline(always)]
fn ramp(x: f64, lo: f64, hi: f64) -> f64 {
    let t = ((x - lo) * (1.0 / (hi - lo))).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// φ ∈ [0, 1] of a particle with Shepard sum `gamma` and normalisation divisors `d` (those of
/// the differentiated axes, `axes`), the product of a ramp in γ and one in the smallest Dᵅ.
pub fn factor(gamma: f64, d: [f64; 3], axes: [bool; 3]) -> f64 {
    let dmin = (0..3)
        .filter(|&k| axes[k])
        .map(|k| d[k])
        .fold(f64::INFINITY, f64::min);
    ramp(gamma, GAMMA_OFF, GAMMA_ON) * ramp(dmin, D_OFF, D_ON)
}

/// The order-2 limiter of the solver (docs/kgc.md §8.2): the weight t ∈ [0, 1] of the
/// second-order coefficients against the first-order ones, 1 where the support is full and
/// 0 where it is one-sided. The indicator is the size of the second-order mollifier, |aᵅ| h:
/// its moment ψ = Σ V W' r² weighs the outer ring of the support, the part a free surface or a
/// splash removes first, so a² grows one row earlier than the first-order indicators γ and D
/// (Wendland, h = √2 dp, lattice: interior |a²| h = 0, the row below a free surface 0.68 with
/// γ = 0.994 and D = 0.87, which keep φ = 1; jittered by ±0.2 dp the interior stays below
/// 0.45). `d2` are the second-order divisors (a negative or small one gives t = 0, as the
/// first-order φ does for D).
pub fn second_order_factor(a2: [f64; 3], d2: [f64; 3], axes: [bool; 3], h: f64) -> f64 {
    let (mut amax, mut dmin) = (0.0f64, f64::INFINITY);
    for k in (0..3).filter(|&k| axes[k]) {
        amax = amax.max(a2[k].abs() * h);
        dmin = dmin.min(d2[k]);
    }
    (1.0 - ramp(amax, A2_ON, A2_OFF)) * ramp(dmin, D_OFF, D_ON)
}

/// The coefficients the solvers use (uniform: src/sph/kgc_pass.rs; VR: src/vr/solver.rs) for
/// a particle with moments `m`: the first-order correction, with order 2 mixed in by
/// [`second_order_factor`] where the support is full, then blended with the uncorrected
/// gradient by the free-surface factor φ of the first-order indicators ([`factor`]).
///
/// The same operator as `Coeffs::first_order`, `Coeffs::raised`, `Coeffs::mix` and
/// `Coeffs::to_f32` composed (src/kgc/gradient.rs; equal up to rounding, checked by
/// tests/kgc_operators.rs `solver_coefficients_are_the_composed_operator`), written out
/// so that each particle pays few divisions: 1/γ once for all the first-order mollifiers
/// aᵅ = −βᵅ/γ, one 1/Dᵅ per axis, the ramps as multiplies, the mixed nᵅaᵅ kept as a product
/// (no division by the mixed nᵅ), and the second-order 1/Dᵅ only where order 2 is mixed in
/// (3 divisions per particle instead of 8 in 2D with order 1, 7 instead of 18 with order 2;
/// the focal weights are not computed, the solvers use the difference form).
pub fn solver_coeffs(m: &Moments, order: Order, axes: [bool; 3], h: f64) -> Coeffs32 {
    // Constant axes and order in each arm, so that the loops over the axes unroll.
    match (order, axes) {
        (Order::First, [true, false, true]) => coeffs::<false>(m, [true, false, true], h),
        (Order::First, [true, true, true]) => coeffs::<false>(m, [true, true, true], h),
        (Order::Second, [true, false, true]) => coeffs::<true>(m, [true, false, true], h),
        (Order::Second, [true, true, true]) => coeffs::<true>(m, [true, true, true], h),
        (Order::First, _) => coeffs::<false>(m, axes, h),
        (Order::Second, _) => coeffs::<true>(m, axes, h),
    }
}

#[inline(always)]
fn coeffs<const SECOND: bool>(m: &Moments, axes: [bool; 3], h: f64) -> Coeffs32 {
    let inv_gamma = 1.0 / m.gamma;
    let (mut a1, mut n1) = ([0.0f64; 3], [0.0f64; 3]);
    let mut dmin = f64::INFINITY;
    for k in 0..3 {
        if axes[k] {
            a1[k] = -m.beta[k] * inv_gamma;
            let d = normalise::divisor(m, a1, k).max(normalise::D_MIN);
            n1[k] = 1.0 / d;
            dmin = dmin.min(d);
        }
    }
    let phi = ramp(m.gamma, GAMMA_OFF, GAMMA_ON) * ramp(dmin, D_OFF, D_ON);
    // nᵅ and nᵅaᵅ of the operator, order 2 mixed in with weight t.
    let mut n = n1;
    let mut na = [n1[0] * a1[0], n1[1] * a1[1], n1[2] * a1[2]];
    if SECOND {
        let a2 = mollifier::alpha(m, Order::Second, axes, h);
        let (mut full, mut amax, mut dmin2) = (true, 0.0f64, f64::INFINITY);
        let mut d2 = [0.0f64; 3];
        for k in 0..3 {
            if axes[k] {
                d2[k] = normalise::divisor(m, a2, k);
                full &= d2[k].abs() >= normalise::D2_MIN;
                amax = amax.max(a2[k].abs() * h);
                dmin2 = dmin2.min(d2[k]);
            }
        }
        let t = if full {
            (1.0 - ramp(amax, A2_ON, A2_OFF)) * ramp(dmin2, D_OFF, D_ON)
        } else {
            0.0
        };
        if t > 0.0 {
            for k in 0..3 {
                if axes[k] {
                    let n2 = 1.0 / d2[k];
                    n[k] = (1.0 - t) * n1[k] + t * n2;
                    na[k] = (1.0 - t) * na[k] + t * n2 * a2[k];
                }
            }
        }
    }
    Coeffs32 {
        a: [0, 1, 2].map(|k| (phi * na[k]) as f32),
        n: [0, 1, 2].map(|k| (1.0 + phi * (n[k] - 1.0)) as f32),
    }
}
