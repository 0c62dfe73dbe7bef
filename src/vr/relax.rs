//! Relaxation of the transition band after the generation (docs/vr.md §4.1 item 1b, §7.1).
//!
//! The dithered band with calibrated masses has the right summation density but not the zeroth
//! moment of the solver's gradient: `E_i = Σ_j V_j ∇̄W_ij` (V_j = m_j/ρ0, ∇̄W_ij the symmetric
//! VR gradient of docs/vr.md §2 with its grad-h part, h̄_ij = (h_i + h_j)/2) is not zero, and in
//! still water the pressure term `−(1/ρ_i) Σ_j V_j (p_i + p_j) ∇̄W_ij` then carries
//! `−p_i E_i/ρ_i`, a force of up to half of g in the band (compat's refined tank at dp 0.05).
//! This packing moves the particles of the band down the gradient of that moment,
//!
//! ```text
//! x_i ← x_i − β h_i² E_i        (β = RELAX_BETA, RELAX_ITERS times)
//! ```
//!
//! each step with the calibration ratio `c_i = m_i/m(x_i)` kept and h_i, ∇h_i and
//! m_i = c_i m(x_i) taken from the map at the new position (as the solver does, §3.1). A step
//! is capped at a tenth of the local dp. Moved are only fluid particles whose support sees a
//! change of the map, holds no boundary particle, is complete (kernel sum at least 0.98 of the
//! lattice sum Γ) and holds no particle of a truncated support (a sum below 0.9 Γ: the rows
//! under a free surface): everything else, walls and uniform regions included, stays on
//! GenCase's lattice and acts as the fixed frame of the packing (a particle with a truncated
//! support would be pushed out of the water by its one-sided moment).
//! Under the Lagrangian scheme (`VariableResolution=2`, docs/vr.md §9) the solver's gradient
//! has no grad-h part (each particle keeps its h), so the packing uses ∇̄W_ij with ∇h = 0.
//! The summation density is not calibrated again afterwards: the solver integrates the density
//! (§3.2), and re-calibrating brings the force error back (docs/vr.md §7.1).
use super::generate::summation;
use super::map::ResolutionMap;
use super::scheme::VrScheme;
use super::solver::{symmetric_gradient, wendland_pair};
use crate::sph::cells::CellList as Cells;
use rayon::prelude::*;

/// Packing iterations.
pub const RELAX_ITERS: usize = 30;
/// Step factor β of `x_i ← x_i − β h_i² E_i`.
pub const RELAX_BETA: f64 = 0.1;
/// A particle with a kernel sum below this fraction of the lattice sum has a truncated support.
const COMPLETE: f64 = 0.98;

/// What the packing did (printed by `surge gencase`, checked by the tests).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Relaxed {
    /// Particles moved.
    pub moved: usize,
    /// Largest h_i |E_i| over the moved particles before and after.
    pub before: f64,
    pub after: f64,
    /// Largest displacement, in units of the particle's local dp.
    pub max_shift_dp: f64,
}

/// Relaxes the band (module comment). `pos`, `h`, `mass`: all particles, boundaries first
/// (`fluid_begin`); `h` and `mass` are those of the map (mass calibrated) at `pos` and are
/// updated with the positions. `gamma`: the lattice sum Σ_k W(|k|, h/dp) (dp = 1). `scheme`:
/// the solver whose gradient the band is put in equilibrium for.
pub fn relax_band(
    pos: &mut [[f64; 3]],
    h: &mut [f32],
    mass: &mut [f64],
    fluid_begin: usize,
    map: &ResolutionMap,
    gamma: f64,
    scheme: VrScheme,
) -> Relaxed {
    let np = pos.len();
    let two_d = map.dim == 2;
    let h_max = map.h_max();
    let rho0 = map.rhop0;
    let res: Vec<_> = pos.iter().map(|&p| map.at(p)).collect();
    let coef: Vec<f64> = (0..np).map(|i| mass[i] / res[i].mass).collect();
    // ∇h of the solver's gradient: the map's (Eulerian), none (Lagrangian).
    let grad_h_at = |r: &super::map::Resolution| {
        if scheme.follows_map() {
            r.grad_h()
        } else {
            [0.0; 3]
        }
    };
    let mut grad_h: Vec<[f32; 3]> = res.iter().map(grad_h_at).collect();
    // The particles that move: decided once, on the generated state. Kernel sums first
    // (Σ_j V_j W_ij ≈ Γ on a complete calibrated support), then the rule of the module comment,
    // with "complete" for the particle's own sum and, so that the rows under a free surface
    // stay too, a sum of at least 0.9 Γ (the calibration's truncation limit) for every fluid
    // neighbour.
    let cells = Cells::new(pos, 2.0 * h_max, two_d);
    let sum: Vec<f64> = (0..np)
        .into_par_iter()
        .map(|i| summation(&cells, pos, h, mass, i, two_d) / rho0)
        .collect();
    let within = |i: usize, j: usize| {
        let r2: f64 = (0..3).map(|a| (pos[i][a] - pos[j][a]).powi(2)).sum();
        r2 < (h[i] as f64 + h[j] as f64).powi(2)
    };
    let movable: Vec<usize> = (fluid_begin..np)
        .into_par_iter()
        .filter(|&i| {
            let (mut sees_change, mut edge) = (false, sum[i] < COMPLETE * gamma);
            cells.around(pos[i], |j| {
                if within(i, j) {
                    sees_change |= res[j].dp != res[i].dp;
                    edge |= j < fluid_begin || sum[j] < 0.9 * gamma;
                }
            });
            sees_change && !edge
        })
        .collect();
    let moment = |cells: &Cells,
                  pos: &[[f64; 3]],
                  h: &[f32],
                  mass: &[f64],
                  grad_h: &[[f32; 3]],
                  i: usize| {
        let mut e = [0.0f64; 3];
        cells.around(pos[i], |j| {
            if j == i {
                return;
            }
            let dx = [0, 1, 2].map(|a| (pos[i][a] - pos[j][a]) as f32);
            let r2 = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
            let hb = 0.5 * (h[i] + h[j]);
            if r2 >= 4.0 * hb * hb || r2 < 1e-18 {
                return;
            }
            let (_, fac, dwdh) = wendland_pair(r2.sqrt(), r2, hb, two_d);
            let g = symmetric_gradient(fac, dwdh, dx, grad_h[i], grad_h[j]);
            let v = mass[j] / rho0;
            for a in 0..3 {
                e[a] += v * g[a] as f64;
            }
        });
        e
    };
    let norm = |e: [f64; 3], h: f32| h as f64 * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
    let start: Vec<[f64; 3]> = movable.iter().map(|&i| pos[i]).collect();
    let mut before = 0.0f64;
    for it in 0..RELAX_ITERS {
        let cells = Cells::new(pos, 2.0 * h_max, two_d);
        let e: Vec<[f64; 3]> = movable
            .par_iter()
            .map(|&i| moment(&cells, pos, h, mass, &grad_h, i))
            .collect();
        if it == 0 {
            before = movable
                .iter()
                .zip(&e)
                .map(|(&i, e)| norm(*e, h[i]))
                .fold(0.0, f64::max);
        }
        for (&i, e) in movable.iter().zip(&e) {
            let hi = h[i] as f64;
            let mut d = e.map(|x| -RELAX_BETA * hi * hi * x);
            let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let cap = 0.1 * res[i].dp;
            if len > cap {
                d = d.map(|x| x * cap / len);
            }
            for a in 0..3 {
                pos[i][a] += d[a];
            }
            let r = map.at(pos[i]);
            h[i] = r.h as f32;
            mass[i] = coef[i] * r.mass;
            grad_h[i] = grad_h_at(&r);
        }
    }
    let cells = Cells::new(pos, 2.0 * h_max, two_d);
    let after = movable
        .iter()
        .map(|&i| norm(moment(&cells, pos, h, mass, &grad_h, i), h[i]))
        .fold(0.0, f64::max);
    let max_shift_dp = movable
        .iter()
        .zip(&start)
        .map(|(&i, s)| {
            let d: f64 = (0..3).map(|a| (pos[i][a] - s[a]).powi(2)).sum();
            d.sqrt() / map.at(pos[i]).dp
        })
        .fold(0.0, f64::max);
    Relaxed {
        moved: movable.len(),
        before,
        after,
        max_shift_dp,
    }
}
