//! The conservative pressure term of the solvers with KGC (docs/kgc.md §8; VR: docs/vr.md §8):
//! per pair, the corrected gradients of both particles,
//!
//! ```text
//! (p_i Gᵠ_ij − p_j Gᵠ_ji)/(ρ_i ρ_j),   Gᵠ_ij = ñ_i∘∇_i W_ij + ã_i W_ij,
//!                                       Gᵠ_ji = −ñ_j∘∇_i W_ij + ã_j W_ij
//! ```
//!
//! (∇_j W_ji = −∇_i W_ij). It is the partner of the corrected continuity equation
//! dρ_i/dt = ρ_i Σ_j V_j (v_i − v_j)·Gᵠ_ij that conserves the total energy and, being
//! antisymmetric in i and j, the linear momentum exactly (the derivation is docs/kgc.md §8).
//! With ñ = 1, ã = 0 (the uncorrected gradient) it is the standard (p_i + p_j)/(ρ_i ρ_j) ∇_i W_ij.
use super::gradient::Coeffs32;

/// P_i Gᵠ_ij + P_j (ñ_j∘`fr` − ã_j `w`) = (P_i ñ_i + P_j ñ_j)∘`fr` + (P_i ã_i − P_j ã_j) `w`,
/// with `pi` = P_i = p_i/(ρ_i ρ_j), `pj` = P_j = p_j/(ρ_i ρ_j), `gi` = Gᵠ_ij (i's blended
/// gradient, which the continuity term uses too: [`Coeffs32::weight`]), `fr` = ∇_i W_ij,
/// `w` = W_ij: the pair's pressure term without the mass m_j (the acceleration of i is −m_j
/// times it). The j part is −P_j Gᵠ_ji written without a negation, so that the term of the
/// pair (j, i) is the negative of this one bit for bit (fr_ji = −fr_ij exactly).
#[inline(always)]
pub fn pressure_pair(
    pi: f32,
    pj: f32,
    gi: [f32; 3],
    kj: &Coeffs32,
    fr: [f32; 3],
    w: f32,
) -> [f32; 3] {
    [0, 1, 2].map(|d| pi * gi[d] + pj * (kj.n[d] * fr[d] - kj.a[d] * w))
}
