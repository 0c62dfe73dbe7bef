//! Neumann-by-Dirichlet walls of the kernel-gradient correction (docs/kgc.md §7, §9;
//! `KgcWalls=1`, `-kgcwalls:1`): instead of DBC's density evolution, the pressure of each wall
//! particle b with fluid neighbours is set at every force evaluation so that the corrected
//! normal derivative of the pressure at b equals the hydrostatic one,
//!
//!   n·⟨∇p⟩_b = Σ_{j≠b} V_j (n·W̃'_bj) p_j + V_b (n·W̃'_bb) p_b = ρ0 g·n
//!   ⇒  p_b = (ρ0 g·n − Σ_{j≠b} V_j (n·W̃'_bj) p_j) / (V_b n·W̃'_bb)      (src/kgc/neumann.rs)
//!
//! with W̃' the corrected gradient of b's own support (fluid and wall neighbours, src/kgc) and n
//! the unit wall normal into the fluid, n ∝ Σ_{j fluid} V_j W_bj (x_j − x_b) (exact for a flat
//! wall row, the bisector at a corner; it follows moving walls). The wall values are coupled
//! through the wall neighbours' weights (the mollifier term a·W_bj); the coupled system is
//! solved by [`SWEEPS`] Jacobi sweeps from the previous evaluation's values (the coupling is
//! weaker than the focal weight, Σ_wall V_j W_bj < V_b W(0) on a wall row, so the sweeps
//! contract). The wall density follows from the inverse Tait equation,
//! ρ_b = ρ0 (1 + p_b/B)^(1/γ), so the fluid sees V_b = m_b/ρ_b and p_b as usual. The velocity
//! stays Dirichlet (zero, or the motion's for moving walls).
//!
//! **Slip walls** (`KgcSlipMkBound`, e.g. a symmetry plane): the boundary blocks listed there
//! also get their tangential velocity by the same operator, ∂u_t/∂n = 0, with the normal
//! velocity kept zero.
//!
//! **Ill-conditioned wall particles.** Where b's own focal weight cannot carry the condition —
//! `neumann::dirichlet_value` = None, an amplification of the neighbours' values above
//! [`AMPLIFICATION_MAX`], or a coupling to the other wall values Σ_{k wall} |V_k n·W̃'_bk|
//! above [`COUPLING_MAX`] times the focal weight — b takes the Shepard value of the fluid
//! pressure with the hydrostatic term instead (the zeroth-order form of the same condition,
//! Adami et al. 2012): p_b = Σ_j V_j W_bj (p_j + ρ0 g·(x_b − x_j)) / Σ_j V_j W_bj over its fluid
//! neighbours j. The coupling limit is what keeps the Jacobi sweeps convergent: without it the
//! lid particles just beyond the corners of xml_cases/LidCavity2D_Neumann_Def.xml (coupling
//! 4.0-4.6, their only fluid neighbour the corner's, at the edge of the support) made the
//! sweeps diverge, |p_b| = 2.4e9 Pa at the second step against 23 Pa in the fluid, and the
//! fluid next to the lid reached 157 m/s (docs/kgc.md §11.1). A wall particle without fluid
//! neighbours keeps its DBC value. The fluid side is unchanged: the
//! corrected pressure gradient and divergence of the KGC solver (src/sph/interaction.rs) with
//! the wall particles in the supports. One row of wall particles is enough (the correction
//! restores the moments of the truncated support); the cases with this option use one row
//! (xml_cases/*Neumann*).
use super::Sim;
use crate::error::{Error, Result};
use crate::generator::BlockKind;
use crate::io::solver_case::MkBlockInfo;
use crate::kgc::Order;
use crate::kgc::correction::Correction;
use crate::kgc::gradient::Coeffs;
use crate::kgc::moments::Moments;
use crate::kgc::neumann;
use crate::sph::cells::{CellRanges, for_neighbour_rows};
use crate::sph::interaction::Input;
use crate::sph::kernel::Kernel;
use crate::sph::physics::{Ddt, Viscosity};
use rayon::prelude::*;

/// Jacobi sweeps of the coupled wall values per force evaluation.
pub const SWEEPS: usize = 30;

/// Largest accepted amplification Σ_{j≠b} V_j |n·W̃'_bj| / |V_b n·W̃'_bb| of a wall particle's
/// Dirichlet value (a guard against a nearly vanishing focal weight along n, whose value would
/// amplify the fluid's pressure noise; measured for Wendland, h = √2 dp, order 1: 2.8 on a
/// flat lattice row, 1.4-4.4 on the staircase inner ring of xml_cases/Couette2D_Neumann_Def.xml,
/// so it is not what made that case fail, docs/kgc.md §11.2). Above it the particle takes the
/// Shepard value (module doc).
pub const AMPLIFICATION_MAX: f64 = 6.0;

/// Largest accepted coupling Σ_{k wall} |V_k n·W̃'_bk| / |V_b n·W̃'_bb| of a wall particle to the
/// other wall values. Below 1 on every Neumann row, the Jacobi sweeps are a contraction in the
/// max norm (the Shepard and DBC values they read are fixed during the sweeps), so they cannot
/// diverge. Above it the particle takes the Shepard value (module doc).
pub const COUPLING_MAX: f64 = 0.95;

/// What the walls keep between evaluations.
#[derive(Debug, Clone, Default)]
pub struct WallState {
    /// By Idp: the particle belongs to a slip wall (`KgcSlipMkBound`); empty when none.
    pub slip: Vec<bool>,
    /// By Idp: the last tangential velocity of each slip-wall particle (the sweeps' start).
    slip_vel: Vec<[f32; 3]>,
}

/// Slip flags by Idp for the boundary blocks whose mkbound is in `mkbound` (`KgcSlipMkBound`).
pub fn slip_flags(blocks: &[MkBlockInfo], mkbound: &[u16], np: usize) -> Result<Vec<bool>> {
    let mut flags = vec![false; np];
    for &mk in mkbound {
        let b = blocks
            .iter()
            .find(|b| b.kind == BlockKind::Fixed && b.mkrel == mk)
            .ok_or_else(|| {
                Error::Usage(format!(
                    "KgcSlipMkBound: mkbound {mk} is not a fixed boundary block of the case"
                ))
            })?;
        for id in b.begin..b.end() {
            flags[id as usize] = true;
        }
    }
    Ok(flags)
}

/// The linear condition of one wall particle b: focal · f_b + Σ_k c_k f_{wall_k} + fluid = target.
struct Row {
    b: usize,
    normal: [f64; 3],
    focal: f64,
    /// Σ over fluid neighbours of V_j (n·W̃'_bj) p_j and … u_j.
    fluid_p: f64,
    fluid_u: [f64; 3],
    /// Wall neighbours: (index, V_j n·W̃'_bj).
    walls: Vec<(usize, f64)>,
}

/// A neighbour j of a wall particle b: (j, V_j, W_bj, ∇_b W_bj, r = x_j − x_b, fluid).
type Neighbour = (usize, f64, f64, [f64; 3], [f64; 3], bool);

/// What a wall particle with fluid neighbours gets.
enum Wall {
    /// The Neumann condition, solved with the other rows.
    Neumann(Row),
    /// The condition is ill-conditioned at b: the Shepard value (b, p_b) of the fluid pressure.
    Shepard(usize, f64),
}

/// Shepard value of the fluid pressure at b with the hydrostatic term,
/// Σ_j V_j W_bj (p_j − ρ0 g·r_j) / Σ_j V_j W_bj over the fluid neighbours (r = x_j − x_b).
fn shepard(inp: &Input, nbs: &[Neighbour], rho0_g: [f64; 3]) -> f64 {
    let (mut s, mut sw) = (0.0, 0.0);
    for &(j, v, w, _, r, fluid) in nbs {
        if fluid {
            s += v * w * (inp.press[j] as f64 - neumann::project(rho0_g, r));
            sw += v * w;
        }
    }
    if sw > 0.0 { s / sw } else { 0.0 }
}

/// The condition of wall particle `b`, or None (no fluid neighbour).
fn wall_row<K: Kernel>(
    k: &K,
    inp: &Input,
    order: Order,
    rho0_g: [f64; 3],
    b: usize,
) -> Option<Wall> {
    let h = inp.c.h as f64;
    let fourh2 = 4.0 * h * h;
    let pb = inp.pos[b];
    let cell = inp.grid.coords(pb);
    let mut nbs: Vec<Neighbour> = Vec::new();
    let collect = |ranges: &CellRanges, mass: f32, fluid: bool, nbs: &mut Vec<Neighbour>| {
        for_neighbour_rows(inp.grid, ranges, cell, |rg, sh| {
            for j in rg {
                if j == b {
                    continue;
                }
                let q = inp.pos[j];
                let d = [0, 1, 2].map(|a| pb[a] - (q[a] + sh[a]));
                let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                if r2 > fourh2 || r2 < 1e-18 {
                    continue;
                }
                let r = r2.sqrt() as f32;
                let fac = k.fac(r) as f64;
                nbs.push((
                    j,
                    (mass * inp.inv_rho[j]) as f64,
                    k.w(r) as f64,
                    d.map(|x| fac * x),
                    d.map(|x| -x),
                    fluid,
                ));
            }
        });
    };
    collect(inp.fluid_cells, inp.massfluid, true, &mut nbs);
    if nbs.is_empty() {
        return None;
    }
    let nfluid = nbs.len();
    collect(inp.bound_cells, inp.massbound, false, &mut nbs);
    let fallback = |nbs: &[Neighbour]| Some(Wall::Shepard(b, shepard(inp, &nbs[..nfluid], rho0_g)));
    let vb = (inp.massbound * inp.inv_rho[b]) as f64;
    let mut m = Moments::focal(vb, k.w(0.0) as f64);
    let mut nrm = [0.0f64; 3];
    for &(_, v, w, g, r, fluid) in &nbs {
        if order == Order::Second {
            m.add::<true>(v, w, g, r);
        } else {
            m.add::<false>(v, w, g, r);
        }
        if fluid {
            for a in 0..3 {
                nrm[a] += v * w * r[a];
            }
        }
    }
    if inp.two_d {
        nrm[1] = 0.0;
    }
    let len = (nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]).sqrt();
    if !(len > 0.0) {
        return fallback(&nbs);
    }
    let normal = nrm.map(|x| x / len);
    let c = Coeffs::new(&m, order, [true, !inp.two_d, true], h);
    let focal = neumann::project(c.focal, normal);
    // The condition must be carried by the focal weight (same test as dirichlet_value).
    if neumann::dirichlet_value(0.0, 0.0, focal, h).is_none() {
        return fallback(&nbs);
    }
    let mut row = Row {
        b,
        normal,
        focal,
        fluid_p: 0.0,
        fluid_u: [0.0; 3],
        walls: Vec::new(),
    };
    let (mut amp, mut coupling) = (0.0, 0.0);
    for &(j, v, w, g, _, fluid) in &nbs {
        let cw = v * neumann::project(c.weight(g, w), normal);
        amp += cw.abs();
        if !fluid {
            coupling += cw.abs();
        }
        if fluid {
            row.fluid_p += cw * inp.press[j] as f64;
            for (acc, &u) in row.fluid_u.iter_mut().zip(&inp.vel[j]) {
                *acc += cw * u as f64;
            }
        } else {
            row.walls.push((j, cw));
        }
    }
    if amp <= AMPLIFICATION_MAX * focal.abs() && coupling <= COUPLING_MAX * focal.abs() {
        Some(Wall::Neumann(row))
    } else {
        fallback(&nbs)
    }
}

impl<K: Kernel, V: Viscosity, D: Ddt, const SHIFT: bool, C: Correction> Sim<K, V, D, SHIFT, C> {
    /// Marks the slip walls (`KgcSlipMkBound`): flags by Idp from [`slip_flags`].
    pub fn set_kgc_slip(&mut self, slip: Vec<bool>) {
        self.kgc_walls.slip_vel = vec![[0.0; 3]; slip.len()];
        self.kgc_walls.slip = slip;
    }

    /// Sets the pressure (and density) of the wall particles by the Neumann condition, and the
    /// tangential velocity of slip walls, after the pressures of the evaluation are computed
    /// and before the interaction reads them.
    pub(super) fn neumann_walls(&mut self) {
        let Some(order) = C::ORDER else {
            return;
        };
        let npb = self.p.npb;
        let rho0 = self.phys.rhop0 as f64;
        let g = self.phys.gravity.map(|g| rho0 * g as f64);
        let k = self.kernel;
        let walls: Vec<Wall> = {
            let inp = self.input();
            (0..npb)
                .into_par_iter()
                .with_min_len(64)
                .filter_map(|b| wall_row(&k, &inp, order, g, b))
                .collect()
        };
        if walls.is_empty() {
            return;
        }
        // The Shepard values first: the sweeps read them as fixed values.
        let mut p: Vec<f64> = self.press[..npb].iter().map(|&x| x as f64).collect();
        let mut set = Vec::with_capacity(walls.len());
        let mut rows = Vec::with_capacity(walls.len());
        for w in walls {
            match w {
                Wall::Neumann(r) => {
                    set.push(r.b);
                    rows.push(r);
                }
                Wall::Shepard(b, v) => {
                    p[b] = v;
                    set.push(b);
                }
            }
        }
        // Jacobi sweeps on the pressures of the Neumann rows (the others fixed).
        for _ in 0..SWEEPS {
            let next: Vec<f64> = rows
                .iter()
                .map(|r| {
                    let walls: f64 = r.walls.iter().map(|&(j, c)| c * p[j]).sum();
                    (neumann::project(g, r.normal) - r.fluid_p - walls) / r.focal
                })
                .collect();
            for (r, v) in rows.iter().zip(next) {
                p[r.b] = v;
            }
        }
        let (bb, rho0, gamma) = (self.phys.b, self.phys.rhop0, self.phys.gamma);
        for &i in &set {
            // Inverse Tait (the argument kept positive: below −B the flow has cavitated).
            let rho = rho0 * (1.0 + p[i] as f32 / bb).max(1e-3).powf(1.0 / gamma);
            let pr = self.eos.pressure(rho);
            self.p.rhop[i] = rho;
            self.press[i] = pr;
            self.inv_rho[i] = 1.0 / rho;
            self.p_rho[i] = pr / rho;
        }
        if self.kgc_walls.slip.is_empty() {
            return;
        }
        // Slip walls: ∂u/∂n = 0 by the same weights, then the normal component removed.
        let slip = &self.kgc_walls.slip;
        let idp = &self.p.idp;
        let is_slip = |i: usize| slip.get(idp[i] as usize).copied().unwrap_or(false);
        let mut u: Vec<[f64; 3]> = self.p.vel[..npb]
            .iter()
            .map(|v| v.map(|x| x as f64))
            .collect();
        for (i, ui) in u.iter_mut().enumerate() {
            if is_slip(i) {
                *ui = self.kgc_walls.slip_vel[idp[i] as usize].map(|x| x as f64);
            }
        }
        let srows: Vec<&Row> = rows.iter().filter(|r| is_slip(r.b)).collect();
        for _ in 0..SWEEPS {
            let next: Vec<[f64; 3]> = srows
                .iter()
                .map(|r| {
                    let mut v = [0.0; 3];
                    for a in 0..3 {
                        let walls: f64 = r.walls.iter().map(|&(j, c)| c * u[j][a]).sum();
                        v[a] = -(r.fluid_u[a] + walls) / r.focal;
                    }
                    let vn = neumann::project(v, r.normal);
                    [0, 1, 2].map(|a| v[a] - vn * r.normal[a])
                })
                .collect();
            for (r, v) in srows.iter().zip(next) {
                u[r.b] = v;
            }
        }
        for r in srows {
            let v = u[r.b].map(|x| x as f32);
            self.p.vel[r.b] = v;
            self.kgc_walls.slip_vel[self.p.idp[r.b] as usize] = v;
        }
    }
}
