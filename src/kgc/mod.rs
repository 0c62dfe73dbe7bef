//! Explicit, mollified kernel-gradient correction (KGC) after Leonardi, Domínguez & Rung (2018),
//! "Consistent kernel-based approximations and variable resolution schemes in SPH model"
//! (talk text in ../shared/seed/; derivation and the exact discrete equations in docs/kgc.md).
//!
//! Per direction α (3 × 1D), the kernel gradient W'ᵅ_ij = ∂W_ij/∂x_iᵅ is mollified with the
//! kernel itself, W̃'ᵅ_ij = nᵅ_i (W'ᵅ_ij + aᵅ_i W_ij), from sums over the neighbours only (no
//! matrix inversion):
//! * [`moments`] the per-particle sums (moments of W and W' up to second order);
//! * [`mollifier`] the coefficient aᵅ of the 0th-order (−β/γ) or 2nd-order (−ψ/ζ) condition;
//! * [`normalise`] the final normalisation nᵅ so that Σ_j V_j W̃'ᵅ_ij (x_jᵅ − x_iᵅ) = 1;
//! * [`gradient`] the corrected gradient weights built from both, with the focal-point weight;
//! * [`kernel_fn`] the same correction applied to the kernel function (interpolation);
//! * [`neumann`] the Dirichlet value that imposes a Neumann condition through W̃'_ii ≠ 0;
//! * [`pointset`] the operators on an arbitrary point set (tests, tools);
//! * [`blend`] the solver's free-surface limiter (blend to the uncorrected operators where γ is low);
//! * [`lanes`] the moment sums and neighbour coefficients in lanes (the batched pair loops);
//! * [`correction`] the compile-time choice the solver is generic over (off, order 1, order 2).
pub mod blend;
pub mod correction;
pub mod gradient;
pub mod kernel_fn;
pub mod lanes;
pub mod mollifier;
pub mod moments;
pub mod neumann;
pub mod normalise;
pub mod pointset;
pub mod pressure;

/// Order of the gradient correction (`KernelGradientCorrection` 1 or 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Order {
    /// 0th-order condition by the mollifier (Σ V W̃' = 0) then normalisation (Σ V W̃' r = 1):
    /// constants and linear fields along the direction are differentiated exactly.
    First,
    /// 2nd-order condition by the mollifier (Σ V W̃' r² = 0), the 0th-order condition at the
    /// focal point, then normalisation: quadratics along the direction too.
    Second,
}
