//! The Eulerian resolution map of surge's variable-resolution scheme (docs/vr.md §1).
//!
//! The map is built from the same `<vres><bufferbox>` description DualSPHysics uses
//! (`crate::case::vres`). Every box b refines its parent by `dpratio_b`; its influence is a
//! blending function s_b(x) ∈ [0, 1]:
//!
//! ```text
//!   d_b(x) = Euclidean distance from x to the box (0 inside)
//!   L_b    = buffsizeh_b · h_parent          (width of the transition band, outside the box)
//!   s_b(x) = S(1 − d_b(x)/L_b),   S(t) = 6t⁵ − 15t⁴ + 10t³ for t ∈ [0,1] (0 below, 1 above)
//! ```
//!
//! S is the C² "smootherstep", so s_b has continuous first and second derivatives and the grad-h
//! term of the kernel gradient is continuous. The resolution is interpolated geometrically:
//!
//! ```text
//!   ln dp(x) = ln dp0 − Σ_b s_b(x) · ln dpratio_b        (nested boxes compound)
//!   h(x)     = (h0/dp0) · dp(x)                          (the case's h/dp ratio everywhere)
//!   m(x)     = ρ0 · dp(x)^dim                            (the case's mass rule, spec §2.3)
//!   ∇ln dp   = − Σ_b ln dpratio_b · S'(t_b) · (−∇d_b / L_b)
//!   ∇h = h ∇ln dp,   ∇m = dim · m ∇ln dp
//! ```
//!
//! Inside a box the spacing is exactly parent dp / dpratio; outside every band it is dp0. In 2D
//! the y axis is ignored.
use crate::case::vres::{BufferBoxDef, VresDef};

/// One refinement box of the map.
#[derive(Debug, Clone, PartialEq)]
pub struct MapBox {
    pub min: [f64; 3],
    pub max: [f64; 3],
    /// ln(dpratio).
    pub ln_ratio: f64,
    /// Width of the transition band (outside the box).
    pub band: f64,
    /// That width in units of the parent zone's h (`buffsizeh`).
    pub buffsizeh: f64,
}

/// h(x), m(x), dp(x) over the domain.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolutionMap {
    pub dp0: f64,
    /// h/dp (the case's hdp or coefh·√dim).
    pub h_over_dp: f64,
    pub rhop0: f64,
    pub dim: u32,
    pub boxes: Vec<MapBox>,
}

/// The local resolution at a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolution {
    pub dp: f64,
    pub h: f64,
    pub mass: f64,
    /// ∇ln dp (= ∇h / h = ∇m / (dim·m)).
    pub grad_ln_dp: [f64; 3],
}

impl Resolution {
    /// ∇h = h ∇ln dp (h ∝ dp), as the solver and the band relaxation carry it (f32).
    #[inline]
    pub fn grad_h(&self) -> [f32; 3] {
        self.grad_ln_dp.map(|g| (self.h * g) as f32)
    }
}

/// C² smootherstep on [0, 1] and its derivative.
#[inline]
pub fn smootherstep(t: f64) -> (f64, f64) {
    if t <= 0.0 {
        (0.0, 0.0)
    } else if t >= 1.0 {
        (1.0, 0.0)
    } else {
        let t2 = t * t;
        (
            t2 * t * (10.0 - 15.0 * t + 6.0 * t2),
            30.0 * t2 * (1.0 - 2.0 * t + t2),
        )
    }
}

impl ResolutionMap {
    /// Builds the map from `<vres>` for a case with spacing `dp0`, `h0`, `rhop0`.
    pub fn from_vres(v: &VresDef, dp0: f64, h0: f64, rhop0: f64, two_d: bool) -> ResolutionMap {
        let mut boxes = Vec::new();
        fn add(b: &BufferBoxDef, parent_h: f64, out: &mut Vec<MapBox>) {
            out.push(MapBox {
                min: b.min,
                max: b.max,
                ln_ratio: b.dpratio.ln(),
                band: b.buffsizeh * parent_h,
                buffsizeh: b.buffsizeh,
            });
            for c in &b.children {
                add(c, parent_h / b.dpratio, out);
            }
        }
        for b in &v.boxes {
            add(b, h0, &mut boxes);
        }
        ResolutionMap {
            dp0,
            h_over_dp: h0 / dp0,
            rhop0,
            dim: if two_d { 2 } else { 3 },
            boxes,
        }
    }

    /// The steepest mass gradient of the map's transition bands, d·ln(dpratio)/buffsizeh
    /// over the boxes (0 without boxes): the relative change of the particle mass per parent
    /// h across a band, up to the shape factor S'. The Eulerian scheme's stability in 3D
    /// depends on it (docs/vr.md §7).
    pub fn mass_gradient(&self) -> f64 {
        self.boxes
            .iter()
            .map(|b| self.dim as f64 * b.ln_ratio.abs() / b.buffsizeh)
            .fold(0.0, f64::max)
    }

    /// The narrowest transition band of the map in units of its parent zone's h (the least
    /// `buffsizeh`; infinite without boxes). The Eulerian scheme's stability in 2D depends on
    /// it (docs/vr.md §7).
    pub fn narrowest_band(&self) -> f64 {
        self.boxes
            .iter()
            .filter(|b| b.ln_ratio != 0.0)
            .map(|b| b.buffsizeh)
            .fold(f64::INFINITY, f64::min)
    }

    /// Largest h of the scene (= h0 when every box refines): the neighbour-search radius.
    pub fn h_max(&self) -> f64 {
        let mut lo = 0.0f64;
        for b in &self.boxes {
            lo = lo.min(b.ln_ratio);
        }
        self.h_over_dp * self.dp0 * (-lo).exp()
    }

    /// Smallest h (the finest zone): sets the time step.
    pub fn h_min(&self) -> f64 {
        // Nested boxes compound; the deepest point has all ratios of its chain. An upper bound
        // of the refinement is the sum of all positive ln ratios.
        let s: f64 = self.boxes.iter().map(|b| b.ln_ratio.max(0.0)).sum();
        self.h_over_dp * self.dp0 * (-s).exp()
    }

    /// The resolution at x.
    pub fn at(&self, x: [f64; 3]) -> Resolution {
        let axes: &[usize] = if self.dim == 2 { &[0, 2] } else { &[0, 1, 2] };
        let mut ln = self.dp0.ln();
        let mut g = [0.0; 3];
        for b in &self.boxes {
            // Distance to the box and its gradient.
            let mut delta = [0.0; 3];
            let mut d2 = 0.0;
            for &a in axes {
                let v = if x[a] < b.min[a] {
                    x[a] - b.min[a]
                } else if x[a] > b.max[a] {
                    x[a] - b.max[a]
                } else {
                    0.0
                };
                delta[a] = v;
                d2 += v * v;
            }
            let d = d2.sqrt();
            if d >= b.band {
                continue;
            }
            let (s, ds) = smootherstep(1.0 - d / b.band);
            ln -= s * b.ln_ratio;
            if d > 0.0 {
                // ∂s/∂x = S'(t) · (−1/L) · ∂d/∂x, ∂d/∂x = delta/d.
                for &a in axes {
                    g[a] += b.ln_ratio * ds * delta[a] / (d * b.band);
                }
            }
        }
        let dp = ln.exp();
        Resolution {
            dp,
            h: self.h_over_dp * dp,
            mass: self.rhop0 * dp.powi(self.dim as i32),
            grad_ln_dp: g,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn basin() -> ResolutionMap {
        ResolutionMap {
            dp0: 0.25,
            h_over_dp: 1.5,
            rhop0: 1000.0,
            dim: 2,
            boxes: vec![MapBox {
                min: [10.0, 0.0, 0.0],
                max: [20.0, 0.0, 15.0],
                ln_ratio: 2f64.ln(),
                band: 2.0 * 0.375,
                buffsizeh: 2.0,
            }],
        }
    }

    #[test]
    fn levels_and_band() {
        let m = basin();
        let far = m.at([2.0, 0.0, 5.0]);
        assert_eq!((far.dp, far.h, far.mass), (0.25, 0.375, 62.5));
        assert_eq!(far.grad_ln_dp, [0.0; 3]);
        let inside = m.at([15.0, 0.0, 5.0]);
        assert!((inside.dp - 0.125).abs() < 1e-15 && (inside.mass - 15.625).abs() < 1e-12);
        // Middle of the band: s = 1/2 → dp = dp0/√2.
        let mid = m.at([10.0 - 0.375, 0.0, 5.0]);
        assert!((mid.dp - 0.25 / 2f64.sqrt()).abs() < 1e-12, "{}", mid.dp);
        assert!(m.h_max() == 0.375 && (m.h_min() - 0.1875).abs() < 1e-15);
    }

    #[test]
    fn gradient_matches_finite_differences() {
        // ∇h = h ∇ln dp; checked against central differences across the band (a corner too).
        let m = basin();
        for x in [
            [9.7, 0.0, 5.0],
            [9.5, 0.0, 15.3],
            [20.4, 0.0, 15.2],
            [20.1, 0.0, 1.0],
        ] {
            let r = m.at(x);
            for a in [0usize, 2] {
                let e = 1e-6;
                let (mut p, mut q) = (x, x);
                p[a] += e;
                q[a] -= e;
                let fd = (m.at(p).h - m.at(q).h) / (2.0 * e);
                let an = r.h * r.grad_ln_dp[a];
                // Central differences of a C² function: error O(e²·h''') ≪ 1e-6.
                assert!(
                    (fd - an).abs() < 1e-6,
                    "x {x:?} axis {a}: fd {fd} analytic {an}"
                );
            }
        }
    }
}
