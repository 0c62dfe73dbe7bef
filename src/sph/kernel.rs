//! SPH kernels (formulation spec §3). Support radius 2h for both. Each kernel gives `W(r)` and
//! `fac = (1/r) dW/dr`, so that `∇_i W_ij = fac · r_ij`. Constants are the rounded literals the
//! DualSPHysics code uses, for bitwise-close results; everything is single precision.
//! A kernel is chosen once per run: the interaction loop is generic over [`Kernel`].

pub trait Kernel: Copy + Send + Sync + 'static {
    /// Cubic spline: the Monaghan (2000) tensile correction applies.
    const TENSILE: bool;
    fn w(&self, r: f32) -> f32;
    fn fac(&self, r: f32) -> f32;
    /// Tensile-correction factor `(W(r)/W(Δp))⁴` (cubic only; 0 otherwise).
    #[inline(always)]
    fn tensile_f(&self, _r: f32) -> f32 {
        0.0
    }
    /// `fac` and the tensile factor together (one evaluation of the branch).
    #[inline(always)]
    fn fac_tensile(&self, r: f32) -> (f32, f32) {
        (self.fac(r), self.tensile_f(r))
    }
    /// The kernel divides by r: the caller then passes `inv_r` = 1/r to the `_inv` variants
    /// (computed together with 1/(r²+η²) from one division).
    const USES_INV_R: bool = false;
    /// `fac_tensile` given 1/r as well (no division).
    #[inline(always)]
    fn fac_tensile_inv(&self, r: f32, _inv_r: f32) -> (f32, f32) {
        self.fac_tensile(r)
    }
    /// `fac` given 1/r as well (no division).
    #[inline(always)]
    fn fac_inv(&self, r: f32, _inv_r: f32) -> f32 {
        self.fac(r)
    }
    /// [`Kernel::fac_tensile_inv`] without a branch (both arms evaluated, then a select), for
    /// the batched lanes (src/sph/pair_batch.rs); the same values.
    #[inline(always)]
    fn fac_tensile_sel(&self, r: f32, inv_r: f32) -> (f32, f32) {
        self.fac_tensile_inv(r, inv_r)
    }
    /// [`Kernel::fac_inv`] without a branch.
    #[inline(always)]
    fn fac_sel(&self, r: f32, inv_r: f32) -> f32 {
        self.fac_inv(r, inv_r)
    }
    /// [`Kernel::w`] without a branch (the corrected batched lanes, src/sph/kgc_batch.rs); the
    /// same values.
    #[inline(always)]
    fn w_sel(&self, r: f32) -> f32 {
        self.w(r)
    }
}

/// Wendland C2: W = αD (1+2q)(1−q/2)⁴, fac = βD (1−q/2)³ (spec §3.1).
#[derive(Debug, Clone, Copy)]
pub struct Wendland {
    pub h: f32,
    pub inv_h: f32,
    pub awen: f32,
    pub bwen: f32,
}

impl Wendland {
    pub fn new(h: f32, two_d: bool) -> Self {
        let (awen, bwen) = if two_d {
            (0.557 / (h * h), -2.7852 / (h * h * h * h))
        } else {
            (0.41778 / (h * h * h), -2.08891 / (h * h * h * h * h))
        };
        Wendland {
            h,
            inv_h: 1.0 / h,
            awen,
            bwen,
        }
    }
}

impl Kernel for Wendland {
    const TENSILE: bool = false;
    #[inline(always)]
    fn w(&self, r: f32) -> f32 {
        let q = r * self.inv_h;
        let wq = 1.0 - 0.5 * q;
        let wq2 = wq * wq;
        self.awen * (2.0 * q + 1.0) * wq2 * wq2
    }
    #[inline(always)]
    fn fac(&self, r: f32) -> f32 {
        let q = r * self.inv_h;
        let wq = 1.0 - 0.5 * q;
        self.bwen * wq * wq * wq
    }
}

/// Cubic spline (spec §3.2), with the tensile correction constants.
#[derive(Debug, Clone, Copy)]
pub struct Cubic {
    pub h: f32,
    pub inv_h: f32,
    pub a2: f32,
    pub a24: f32,
    pub c1: f32,
    pub d1: f32,
    pub c2: f32,
    /// 1 / W(Δp) with Δp = h/1.5.
    pub inv_wdp: f32,
}

impl Cubic {
    pub fn new(h: f32, two_d: bool) -> Self {
        let hd = h as f64;
        let (a1, a2, aa) = if two_d {
            let a1 = 10.0 / (7.0 * std::f64::consts::PI);
            (a1, a1 / (hd * hd), a1 / (hd * hd * hd))
        } else {
            let a1 = 1.0 / std::f64::consts::PI;
            (a1, a1 / (hd * hd * hd), a1 / (hd * hd * hd * hd))
        };
        let _ = a1;
        let q = 1.0 / 1.5;
        let wdp = a2 * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
        Cubic {
            h,
            inv_h: 1.0 / h,
            a2: a2 as f32,
            a24: (a2 / 4.0) as f32,
            c1: (-3.0 * aa) as f32,
            d1: (9.0 * aa / 4.0) as f32,
            c2: (-3.0 * aa / 4.0) as f32,
            inv_wdp: (1.0 / wdp) as f32,
        }
    }
}

impl Kernel for Cubic {
    const TENSILE: bool = true;
    #[inline(always)]
    fn w(&self, r: f32) -> f32 {
        let q = r * self.inv_h;
        if r > self.h {
            let wq = 2.0 - q;
            self.a24 * wq * wq * wq
        } else {
            self.a2 * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
        }
    }
    #[inline(always)]
    fn fac(&self, r: f32) -> f32 {
        let q = r * self.inv_h;
        if r > self.h {
            let wq = 2.0 - q;
            self.c2 * wq * wq / r
        } else {
            // (c1 q + d1 q²)/r = (c1 + d1 q)/h: no division.
            (self.c1 + self.d1 * q) * self.inv_h
        }
    }
    #[inline(always)]
    fn tensile_f(&self, r: f32) -> f32 {
        let f = self.w(r) * self.inv_wdp;
        let f2 = f * f;
        f2 * f2
    }
    #[inline(always)]
    fn fac_tensile(&self, r: f32) -> (f32, f32) {
        let q = r * self.inv_h;
        let (fac, w) = if r > self.h {
            let wq = 2.0 - q;
            (self.c2 * wq * wq / r, self.a24 * wq * wq * wq)
        } else {
            (
                (self.c1 + self.d1 * q) * self.inv_h,
                self.a2 * (1.0 - 1.5 * q * q + 0.75 * q * q * q),
            )
        };
        let f = w * self.inv_wdp;
        let f2 = f * f;
        (fac, f2 * f2)
    }
    const USES_INV_R: bool = true;
    #[inline(always)]
    fn fac_inv(&self, r: f32, inv_r: f32) -> f32 {
        let q = r * self.inv_h;
        if r > self.h {
            let wq = 2.0 - q;
            self.c2 * wq * wq * inv_r
        } else {
            (self.c1 + self.d1 * q) * self.inv_h
        }
    }
    #[inline(always)]
    fn fac_tensile_inv(&self, r: f32, inv_r: f32) -> (f32, f32) {
        let q = r * self.inv_h;
        let (fac, w) = if r > self.h {
            let wq = 2.0 - q;
            (self.c2 * wq * wq * inv_r, self.a24 * wq * wq * wq)
        } else {
            (
                (self.c1 + self.d1 * q) * self.inv_h,
                self.a2 * (1.0 - 1.5 * q * q + 0.75 * q * q * q),
            )
        };
        let f = w * self.inv_wdp;
        let f2 = f * f;
        (fac, f2 * f2)
    }
    #[inline(always)]
    fn fac_tensile_sel(&self, r: f32, inv_r: f32) -> (f32, f32) {
        // The two arms of `fac_tensile_inv`, the same operations, selected on r > h.
        let q = r * self.inv_h;
        let wq = 2.0 - q;
        let (fac_o, w_o) = (self.c2 * wq * wq * inv_r, self.a24 * wq * wq * wq);
        let (fac_i, w_i) = (
            (self.c1 + self.d1 * q) * self.inv_h,
            self.a2 * (1.0 - 1.5 * q * q + 0.75 * q * q * q),
        );
        let outer = r > self.h;
        let fac = if outer { fac_o } else { fac_i };
        let w = if outer { w_o } else { w_i };
        let f = w * self.inv_wdp;
        let f2 = f * f;
        (fac, f2 * f2)
    }
    #[inline(always)]
    fn fac_sel(&self, r: f32, inv_r: f32) -> f32 {
        let q = r * self.inv_h;
        let wq = 2.0 - q;
        let fac_o = self.c2 * wq * wq * inv_r;
        let fac_i = (self.c1 + self.d1 * q) * self.inv_h;
        if r > self.h { fac_o } else { fac_i }
    }
    #[inline(always)]
    fn w_sel(&self, r: f32) -> f32 {
        // The two arms of `w`, the same operations, selected on r > h.
        let q = r * self.inv_h;
        let wq = 2.0 - q;
        let w_o = self.a24 * wq * wq * wq;
        let w_i = self.a2 * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
        if r > self.h { w_o } else { w_i }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫W dV over the support, by a fine midpoint rule in polar/spherical shells.
    fn integral<K: Kernel>(k: &K, h: f32, two_d: bool) -> f64 {
        let n = 20000;
        let dr = 2.0 * h as f64 / n as f64;
        let mut s = 0.0;
        for i in 0..n {
            let r = (i as f64 + 0.5) * dr;
            let shell = if two_d {
                2.0 * std::f64::consts::PI * r
            } else {
                4.0 * std::f64::consts::PI * r * r
            };
            s += k.w(r as f32) as f64 * shell * dr;
        }
        s
    }

    #[test]
    fn kernels_are_normalised() {
        // The rounded literals of the code (0.557 for 7/(4π)) limit the normalisation to ~1e-4.
        for two_d in [true, false] {
            let h = 0.02f32;
            assert!((integral(&Wendland::new(h, two_d), h, two_d) - 1.0).abs() < 2e-4);
            assert!((integral(&Cubic::new(h, two_d), h, two_d) - 1.0).abs() < 2e-4);
        }
    }

    #[test]
    fn fac_is_the_derivative_over_r() {
        // Central finite difference of W against fac·r at several radii; 1e-3 relative covers
        // the f32 rounding of W at the step used.
        let h = 0.1f32;
        for two_d in [true, false] {
            let w = Wendland::new(h, two_d);
            let c = Cubic::new(h, two_d);
            for q in [0.3f32, 0.7, 1.2, 1.7] {
                let r = q * h;
                let e = 1e-3 * h;
                let dw = (w.w(r + e) as f64 - w.w(r - e) as f64) / (2.0 * e as f64);
                assert!(
                    (dw - (w.fac(r) * r) as f64).abs() < 1e-3 * dw.abs(),
                    "wendland q={q}"
                );
                let dc = (c.w(r + e) as f64 - c.w(r - e) as f64) / (2.0 * e as f64);
                assert!(
                    (dc - (c.fac(r) * r) as f64).abs() < 1e-3 * dc.abs(),
                    "cubic q={q}"
                );
            }
            assert!(w.w(2.0 * h).abs() < 1e-6 * w.w(0.0));
            assert!(c.w(2.0 * h).abs() < 1e-6 * c.w(0.0));
        }
    }

    #[test]
    fn tensile_factor_is_one_at_the_particle_spacing() {
        let c = Cubic::new(0.1, true);
        assert!((c.tensile_f(0.1 / 1.5) - 1.0).abs() < 1e-5);
    }

    #[test]
    fn branch_free_forms_give_the_same_bits() {
        // The batched lanes rely on it (src/sph/pair_batch.rs, src/sph/kgc_batch.rs): every
        // pair term there is bitwise the scalar one.
        for two_d in [true, false] {
            let (c, w) = (Cubic::new(0.1, two_d), Wendland::new(0.1, two_d));
            for i in 1..400 {
                let r = i as f32 * 0.0005;
                let inv_r = 1.0 / r;
                assert_eq!(c.w_sel(r).to_bits(), c.w(r).to_bits(), "cubic w at {r}");
                assert_eq!(w.w_sel(r).to_bits(), w.w(r).to_bits(), "wendland w at {r}");
                let (f, t) = c.fac_tensile_inv(r, inv_r);
                let (fs, ts) = c.fac_tensile_sel(r, inv_r);
                assert_eq!(
                    (fs.to_bits(), ts.to_bits()),
                    (f.to_bits(), t.to_bits()),
                    "{r}"
                );
                assert_eq!(c.fac_sel(r, inv_r).to_bits(), c.fac_inv(r, inv_r).to_bits());
            }
        }
    }
}
