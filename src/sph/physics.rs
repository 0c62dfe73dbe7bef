//! Per-pair physics terms chosen once per run (formulation spec §6): viscosity and density
//! diffusion are types, so the interaction loop is compiled once per combination and tests no
//! option per pair (DualSPHysics does the same with C++ templates).

/// What a pair term sees.
#[derive(Clone, Copy)]
pub struct Pair {
    /// r_ij = r_i − r_j (f32, from the f64 positions), r², ∇_i W_ij = fac·r_ij.
    pub dx: [f32; 3],
    pub r2: f32,
    pub fr: [f32; 3],
    /// v_ij and v_ij·r_ij.
    pub dv: [f32; 3],
    pub dot: f32,
    pub rho_i: f32,
    pub rho_j: f32,
    /// 1/ρ_j and 1/(r² + η²), computed once per pair and shared by the terms.
    pub inv_rho_j: f32,
    pub inv_r2eta: f32,
    pub mass_j: f32,
}

impl Pair {
    /// The continuity term m_j (v_ij·g) ρ_i/ρ_j of spec §6.1 with the gradient `g` (∇_i W_ij,
    /// or with KGC the blended corrected one).
    #[inline(always)]
    pub fn continuity(&self, g: [f32; 3]) -> f32 {
        self.mass_j
            * (self.dv[0] * g[0] + self.dv[1] * g[1] + self.dv[2] * g[2])
            * (self.rho_i * self.inv_rho_j)
    }

    /// The viscous dt term (v_ij·r_ij)/(r² + η²) of spec §9.2 (its max over j).
    #[inline(always)]
    pub fn visc_dt(&self) -> f32 {
        self.dot * self.inv_r2eta
    }
}

/// Constants the pair terms use.
#[derive(Debug, Clone, Copy)]
pub struct PairConsts {
    pub h: f32,
    pub eta2: f32,
    pub cs0: f32,
    /// Visco for fluid–fluid pairs and Visco·ViscoBoundFactor for fluid–boundary pairs.
    pub visco_fluid: f32,
    pub visco_bound: f32,
    /// DDT: D = 2hδ·c0, DDTgz = ρ0|g_z|/B, ρ0, 1/γ.
    pub ddt_d: f32,
    pub ddt_gz: f32,
    pub rhop0: f32,
    pub inv_gamma: f32,
    /// The coefficients of order 2 to [`SERIES_DEGREE`] of the binomial series of
    /// (1 + x)^(1/γ) − 1, [`series_coeffs`]`(inv_gamma)`, computed once per run instead of
    /// once per pair.
    pub ddt_series: SeriesCoeffs,
    /// Laminar+SPS: SpsSmag = (2/3)(0.12 dp_sps)², SpsBlin = (2/3)·0.0066·dp_sps² (§2.4).
    pub sps_smag: f32,
    pub sps_blin: f32,
}

pub trait Viscosity: Copy + Send + Sync + 'static {
    /// Laminar+SPS: the interaction also accumulates the velocity gradient and applies the
    /// sub-particle stress τ̂ (§6.2).
    const SPS: bool = false;
    /// Viscous acceleration of i due to j (`visco` already selected for the pass).
    fn ace(&self, c: &PairConsts, visco: f32, p: &Pair) -> [f32; 3];
}

/// `x` where `cond`, else 0, as a bit mask: no branch that the optimiser could recreate (it
/// sinks the division of a select's arm into a branch, which stops the batched lanes of
/// src/sph/pair_batch.rs from vectorising). The same value as `if cond { x } else { 0.0 }`.
#[inline(always)]
pub fn keep_if(cond: bool, x: f32) -> f32 {
    f32::from_bits(x.to_bits() & (cond as u32).wrapping_neg())
}

/// Artificial viscosity (Monaghan 1992), only for approaching pairs, with the constant c0.
#[derive(Debug, Clone, Copy)]
pub struct Artificial;

impl Viscosity for Artificial {
    #[inline(always)]
    fn ace(&self, c: &PairConsts, visco: f32, p: &Pair) -> [f32; 3] {
        // Branch-free (a select on v_ij·r_ij < 0) so that the batched lanes vectorise.
        let amubar = c.h * p.dot * p.inv_r2eta;
        let robar = (p.rho_i + p.rho_j) * 0.5;
        let pi_visc = -visco * c.cs0 * amubar / robar;
        let s = keep_if(p.dot < 0.0, -p.mass_j * pi_visc);
        [s * p.fr[0], s * p.fr[1], s * p.fr[2]]
    }
}

/// Laminar viscosity (Lo & Shao): m_j 4ν (r_ij·∇W)/((ρi+ρj)(r²+η²)) v_ij.
#[derive(Debug, Clone, Copy)]
pub struct Laminar;

impl Viscosity for Laminar {
    #[inline(always)]
    fn ace(&self, _c: &PairConsts, visco: f32, p: &Pair) -> [f32; 3] {
        let rdotw = p.dx[0] * p.fr[0] + p.dx[1] * p.fr[1] + p.dx[2] * p.fr[2];
        let t = p.mass_j * 4.0 * visco * rdotw * p.inv_r2eta / (p.rho_i + p.rho_j);
        [t * p.dv[0], t * p.dv[1], t * p.dv[2]]
    }
}

/// Laminar viscosity plus the Smagorinsky sub-particle-scale stress (ViscoTreatment 2). The
/// laminar part is this term; the stress part needs per-particle τ̂ and is applied by the
/// interaction loop when `SPS` is set.
#[derive(Debug, Clone, Copy)]
pub struct LaminarSps;

impl Viscosity for LaminarSps {
    const SPS: bool = true;
    #[inline(always)]
    fn ace(&self, c: &PairConsts, visco: f32, p: &Pair) -> [f32; 3] {
        Laminar.ace(c, visco, p)
    }
}

/// τ̂ of a fluid particle from its strain sums (xx, xy, xz, yy, yz, zz), §6.2: the stored
/// quantity is divided by ρ once, as the DualSPHysics code does.
#[inline(always)]
pub fn sps_tau(c: &PairConsts, s: [f32; 6], rho: f32) -> [f32; 6] {
    let [xx, xy, xz, yy, yz, zz] = s;
    let prr = 2.0 * (xx * xx + yy * yy + zz * zz) + xy * xy + xz * xz + yz * yz;
    let nu_t = c.sps_smag * prr.sqrt();
    let kterm = nu_t * (xx + yy + zz) + c.sps_blin * prr;
    let inv = 1.0 / rho;
    [
        (2.0 * nu_t * xx - kterm) * inv,
        nu_t * xy * inv,
        nu_t * xz * inv,
        (2.0 * nu_t * yy - kterm) * inv,
        nu_t * yz * inv,
        (2.0 * nu_t * zz - kterm) * inv,
    ]
}

/// Density diffusion (spec §6.4). With DBC only fluid neighbours contribute; `BOUND_CANCELS`
/// tells whether any boundary neighbour switches the term off for the particle.
pub trait Ddt: Copy + Send + Sync + 'static {
    const ENABLED: bool;
    const BOUND_CANCELS: bool;
    /// `term` calls `powf` where [`series_ok`] fails (no batched form then).
    const POWF: bool = false;
    /// Contribution of fluid neighbour j (z_i − z_j needed by Fourtakas).
    fn term(&self, c: &PairConsts, p: &Pair, dz: f32) -> f32;
    /// `term` for an evaluation where [`series_ok`] holds: the same value without the `powf`
    /// branch (no library call in the pair loop).
    #[inline(always)]
    fn term_series(&self, c: &PairConsts, p: &Pair, dz: f32) -> f32 {
        self.term(c, p, dz)
    }
}

/// True when every pair within 2h has |DDTgz·Δz| below the bound of the series of
/// [`pow1p_minus1`] (|Δz| ≤ 2h, with a margin for the f32 rounding) and 0 < 1/γ ≤ 1, so that
/// the pair terms may use the series unconditionally and give the same results.
#[inline]
pub fn series_ok(c: &PairConsts) -> bool {
    (c.ddt_gz.abs() as f64) * 2.0 * (c.h as f64) * 1.01 < SERIES_BOUND as f64
        && c.inv_gamma > 0.0
        && c.inv_gamma <= 1.0
}

#[derive(Debug, Clone, Copy)]
pub struct NoDdt;
impl Ddt for NoDdt {
    const ENABLED: bool = false;
    const BOUND_CANCELS: bool = false;
    #[inline(always)]
    fn term(&self, _: &PairConsts, _: &Pair, _: f32) -> f32 {
        0.0
    }
}

/// DensityDT 1 — Molteni & Colagrossi (2009).
#[derive(Debug, Clone, Copy)]
pub struct Molteni;
impl Ddt for Molteni {
    const ENABLED: bool = true;
    const BOUND_CANCELS: bool = true;
    #[inline(always)]
    fn term(&self, c: &PairConsts, p: &Pair, _dz: f32) -> f32 {
        let rdotw = p.dx[0] * p.fr[0] + p.dx[1] * p.fr[1] + p.dx[2] * p.fr[2];
        c.ddt_d * (p.rho_i * p.inv_rho_j - 1.0) * rdotw * p.inv_r2eta * p.mass_j
    }
}

/// Degree of the binomial series of [`pow1p_minus1`].
pub const SERIES_DEGREE: usize = 7;
/// Its coefficients of order 2 ..= [`SERIES_DEGREE`] (a literal length: a length computed
/// from the constant in a struct field trips rustc 1.95 (an internal compiler error)).
pub type SeriesCoeffs = [f32; 6];
const _: () = assert!(SERIES_DEGREE - 1 == std::mem::size_of::<SeriesCoeffs>() / 4);
/// |x| below which [`pow1p_minus1`] uses its series (for 0 < a ≤ 1).
pub const SERIES_BOUND: f32 = 0.1;

/// `(1 + x)^a − 1`, the hydrostatic density of Fourtakas's DDT with x = DDTgz·Δz.
///
/// For |x| < [`SERIES_BOUND`] and 0 < a ≤ 1 the binomial series Σ_{n=1..7} C(a, n) xⁿ. Its
/// coefficients satisfy |C(a, n)| ≤ a/n for such a, and their signs alternate
/// (C(a, n) = a(a − 1)…(a − n + 1)/n!), so the truncation error is at most
/// (a/8)|x|⁸/(1 − |x|), below 1.6e-8 of the value a·x(1 − |x|) at |x| = 0.1: under f32
/// rounding. That is more accurate than the `powf` form, which rounds 1 + x and loses the
/// leading digits in the subtraction of 1 (an absolute error of about 1 ulp(1) = 1.2e-7, i.e.
/// 1e-5 of the value at x = 0.01). It matters for speed: the shallow tanks of wave cases
/// (coefsound 10, h/d ≈ 0.1-0.2) have |x| up to a few 1e-2, where a narrower series sent
/// every pair to `powf` (19% of a uniform piston run) and the pair loop off its batched form.
/// Otherwise `powf`.
#[inline(always)]
pub fn pow1p_minus1(x: f32, a: f32) -> f32 {
    if x.abs() < SERIES_BOUND && a > 0.0 && a <= 1.0 {
        pow1p_minus1_series(x, a)
    } else {
        (1.0 + x).powf(a) - 1.0
    }
}

/// The series branch of [`pow1p_minus1`] alone (valid for |x| < [`SERIES_BOUND`], 0 < a ≤ 1).
#[inline(always)]
fn pow1p_minus1_series(x: f32, a: f32) -> f32 {
    pow1p_minus1_series_with(x, a, series_coeffs(a))
}

/// The binomial coefficients C(a, n) of (1 + x)^a − 1 for n = 2 ..= [`SERIES_DEGREE`]:
/// C(a, n) = C(a, n − 1)·(a − n + 1)/n, from C(a, 1) = a.
#[inline(always)]
pub fn series_coeffs(a: f32) -> SeriesCoeffs {
    let mut c: SeriesCoeffs = [0.0; SERIES_DEGREE - 1];
    let mut prev = a;
    for (k, ck) in c.iter_mut().enumerate() {
        let n = (k + 2) as f32;
        prev *= (a - n + 1.0) / n;
        *ck = prev;
    }
    c
}

/// The series with its coefficients given (Horner's scheme; the same operations as
/// [`pow1p_minus1_series`]).
#[inline(always)]
fn pow1p_minus1_series_with(x: f32, a: f32, c: SeriesCoeffs) -> f32 {
    let mut s = c[SERIES_DEGREE - 2];
    for &ck in c[..SERIES_DEGREE - 2].iter().rev() {
        s = ck + x * s;
    }
    x * (a + x * s)
}

#[inline(always)]
fn fourtakas<const SERIES: bool>(c: &PairConsts, p: &Pair, dz: f32) -> f32 {
    let rdotw = p.dx[0] * p.fr[0] + p.dx[1] * p.fr[1] + p.dx[2] * p.fr[2];
    let x = c.ddt_gz * dz;
    let rho_h = c.rhop0
        * if SERIES {
            pow1p_minus1_series_with(x, c.inv_gamma, c.ddt_series)
        } else {
            pow1p_minus1(x, c.inv_gamma)
        };
    -c.ddt_d * ((p.rho_j - p.rho_i) - rho_h) * rdotw * p.inv_r2eta * p.mass_j * p.inv_rho_j
}

/// DensityDT 2 — Fourtakas et al. (2019), inner fluid only.
#[derive(Debug, Clone, Copy)]
pub struct Fourtakas;
impl Ddt for Fourtakas {
    const ENABLED: bool = true;
    const BOUND_CANCELS: bool = true;
    const POWF: bool = true;
    #[inline(always)]
    fn term(&self, c: &PairConsts, p: &Pair, dz: f32) -> f32 {
        fourtakas::<false>(c, p, dz)
    }
    #[inline(always)]
    fn term_series(&self, c: &PairConsts, p: &Pair, dz: f32) -> f32 {
        fourtakas::<true>(c, p, dz)
    }
}

/// DensityDT 3 — Fourtakas, applied to all fluid (boundary neighbours skipped).
#[derive(Debug, Clone, Copy)]
pub struct FourtakasFull;
impl Ddt for FourtakasFull {
    const ENABLED: bool = true;
    const BOUND_CANCELS: bool = false;
    const POWF: bool = true;
    #[inline(always)]
    fn term(&self, c: &PairConsts, p: &Pair, dz: f32) -> f32 {
        fourtakas::<false>(c, p, dz)
    }
    #[inline(always)]
    fn term_series(&self, c: &PairConsts, p: &Pair, dz: f32) -> f32 {
        fourtakas::<true>(c, p, dz)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn consts() -> PairConsts {
        PairConsts {
            h: 0.01,
            eta2: 1e-6,
            cs0: 30.0,
            visco_fluid: 0.1,
            visco_bound: 0.1,
            ddt_d: 2.0 * 0.01 * 0.1 * 30.0,
            ddt_gz: 1000.0 * 9.81 / 1e5,
            rhop0: 1000.0,
            inv_gamma: 1.0 / 7.0,
            ddt_series: series_coeffs(1.0 / 7.0),
            sps_smag: 0.0,
            sps_blin: 0.0,
        }
    }

    fn pair(dv: [f32; 3], rho_i: f32, rho_j: f32) -> Pair {
        let dx = [0.01f32, 0.0, 0.0];
        let fac = -1000.0f32; // any negative fac: ∇W points from j to i times a negative factor
        let fr = [fac * dx[0], 0.0, 0.0];
        Pair {
            dx,
            r2: 1e-4,
            fr,
            dv,
            dot: dv[0] * dx[0],
            rho_i,
            rho_j,
            inv_rho_j: 1.0 / rho_j,
            inv_r2eta: 1.0 / (1e-4 + 1e-6),
            mass_j: 0.1,
        }
    }

    #[test]
    fn artificial_viscosity_acts_only_on_approaching_pairs_and_opposes_them() {
        let c = consts();
        // i to the right of j, moving left relative to j: approaching.
        let a = Artificial.ace(&c, 0.1, &pair([-1.0, 0.0, 0.0], 1000.0, 1000.0));
        assert!(a[0] > 0.0, "pushes i back to the right: {a:?}");
        // Value: −m Π fr with Π = −α c0 h (v·r)/(r²+η²)/ρ̄.
        let pi = -0.1 * 30.0 * (0.01 * -0.01 / (1e-4 + 1e-6)) / 1000.0;
        assert!(((a[0] - (-0.1 * pi * -10.0)) / a[0]).abs() < 1e-5);
        let b = Artificial.ace(&c, 0.1, &pair([1.0, 0.0, 0.0], 1000.0, 1000.0));
        assert_eq!(b, [0.0; 3]);
    }

    #[test]
    fn laminar_viscosity_damps_relative_velocity() {
        let c = consts();
        let a = Laminar.ace(&c, 1e-6, &pair([0.0, 0.0, 1.0], 1000.0, 1000.0));
        assert!(a[2] < 0.0 && a[0] == 0.0);
        let expect = 0.1 * 4.0 * 1e-6 * (0.01 * -10.0) / (2000.0 * (1e-4 + 1e-6));
        assert!(((a[2] - expect) / expect).abs() < 1e-5);
    }

    #[test]
    fn ddt_diffuses_towards_the_neighbour_density() {
        let c = consts();
        // i denser than j: the term must lower i's density rate (r·∇W < 0).
        let p = pair([0.0; 3], 1010.0, 1000.0);
        assert!(Molteni.term(&c, &p, 0.0) < 0.0);
        assert!(Fourtakas.term(&c, &p, 0.0) < 0.0);
        // Equal densities: Molteni gives 0; Fourtakas keeps only the hydrostatic part, which
        // vanishes at dz = 0.
        let q = pair([0.0; 3], 1000.0, 1000.0);
        assert_eq!(Molteni.term(&c, &q, 0.0), 0.0);
        assert!(FourtakasFull.term(&c, &q, 0.0).abs() < 1e-12);
        // With g = 0 (DDTgz = 0) Fourtakas equals Molteni (spec §6.4).
        let mut c0 = c;
        c0.ddt_gz = 0.0;
        let m = Molteni.term(&c0, &p, 0.01);
        let f = Fourtakas.term(&c0, &p, 0.01);
        assert!(((m - f) / m).abs() < 1e-5, "{m} {f}");
        // Hydrostatic pair (j below i with the hydrostatic density excess): no diffusion.
        let dz = 0.01f32;
        let rho_h = 1000.0 * ((1.0f32 + c.ddt_gz * dz).powf(1.0 / 7.0) - 1.0);
        let h = pair([0.0; 3], 1000.0, 1000.0 + rho_h);
        assert!(Fourtakas.term(&c, &h, dz).abs() < 1e-6);
    }

    #[test]
    fn sps_stress_of_a_simple_shear() {
        // du/dz = s: xz sum = s (the symmetrised xy/xz/yz entries hold both cross terms).
        let mut c = consts();
        let dp_sps = (3.0f32 * 0.01 * 0.01).sqrt() / 3.0;
        c.sps_smag = (2.0 / 3.0) * (0.12 * dp_sps).powi(2);
        c.sps_blin = (2.0 / 3.0) * 0.0066 * dp_sps * dp_sps;
        let s = 10.0f32;
        let t = sps_tau(&c, [0.0, 0.0, s, 0.0, 0.0, 0.0], 1000.0);
        let nu_t = c.sps_smag * s; // sqrt(prr) = |s|
        assert!((t[2] - nu_t * s / 1000.0).abs() < 1e-12);
        // Isotropic part: −SpsBlin·prr/ρ on the diagonal.
        assert!((t[0] + c.sps_blin * s * s / 1000.0).abs() < 1e-12);
        assert_eq!(t[0], t[3]);
        assert_eq!(t[1], 0.0);
    }

    #[test]
    fn binomial_series_matches_powf() {
        for a in [1.0f32 / 7.0, 1.0 / 3.0, 0.5, 1.0] {
            for x in [
                1e-6f32, 1e-4, 5e-3, -5e-3, 2e-2, -3e-2, 0.0999, -0.0999, 0.15,
            ] {
                let exact = (1.0f64 + x as f64).powf(a as f64) - 1.0;
                let got = pow1p_minus1(x, a) as f64;
                // Series range (|x| < 0.1): a few roundings of the f32 Horner sum, 3e-7 of the
                // value (the truncation error is < 1.6e-8 of it). powf range: the
                // subtraction of 1 from an f32 near 1 leaves an absolute error of about
                // 1 ulp(1) = 1.2e-7, and 1 + x itself is rounded (a·ulp(1)).
                let tol = if x.abs() < SERIES_BOUND {
                    3e-7 * exact.abs()
                } else {
                    2.4e-7
                };
                assert!((got - exact).abs() <= tol, "a={a} x={x}: {got} vs {exact}");
            }
        }
    }
}
