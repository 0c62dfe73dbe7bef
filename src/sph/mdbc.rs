//! Modified dynamic boundary conditions, mDBC (`Boundary=2`, `-mdbc`; formulation spec §7.2,
//! English et al. 2022), with `SlipMode=1` ("vel=0": the boundary velocity is DBC's, zero or
//! the imposed motion's). SlipMode 2 and 3 (no-slip / free-slip "mDBC2") are not implemented:
//! the configuration stops with an error naming them.
//!
//! Each boundary particle b with a normal n_b (the Case.bi4 `BoundNor`, particle → boundary
//! surface, doubled at start so that it reaches the **ghost node** r_g = r_b + n_b mirrored
//! into the fluid) takes, before the force evaluation, the density extrapolated from the
//! fluid around r_g by a first-order (Liu and Liu) corrected SPH interpolation:
//!
//!   A = Σ_j V_j [ W_gj,  W_gj dx_j ;  ∇W_gj,  ∇W_gj ⊗ dx_j ]   (3×3 in 2D, 4×4 in 3D)
//!   s = Σ_j m_j [ W_gj ;  ∇W_gj ]
//!   A u = s,   u = (ρ_g, −∇ρ_g)
//!   ρ_b = ρ_g + ∇ρ_g · (r_b − r_g)
//!
//! over the fluid particles j with |r_g − r_j| ≤ 2h (dx_j = r_g − r_j, ∇W_gj = W'(r)/r · dx_j,
//! V_j = m_j/ρ_j; the Taylor expansion ρ_j = ρ_g − ∇ρ_g·dx_j makes the system exact for a
//! density linear in space, tested below). When |det A| < [`DETERM_LIMIT`] (a truncated or
//! one-sided support) the Shepard value ρ_b = Σ m_j W_gj / Σ V_j W_gj is used; with no fluid
//! neighbour at all ρ_b = ρ0. Boundary particles with n = 0 keep DBC's density evolution.
//! The value is not clamped (DBC's ρ_b ≥ ρ0 clamp applies only to the continuity update, which
//! still runs and is overwritten here): a wall under a free surface can take the fluid's
//! pressure there, negative included.
//!
//! When (spec §7.2, checked against JSphCpuSingle of DualSPHysics 5.4: the correction runs
//! in the corrector only for SlipMode ≥ 2): before the force evaluation of every Verlet step
//! and before the Symplectic predictor; the Symplectic corrector uses the predictor's
//! boundary densities. The pass costs one neighbour walk per boundary particle with a normal,
//! over the fluid cells only; a run without mDBC does not have it (`Sim::mdbc` is None).
//!
//! Moving boundaries: the ghost vectors of a rotating body turn with it
//! (`MotionDriver::rotate_normals`); a translation leaves them unchanged.
use super::Sim;
use crate::kgc::correction::Correction;
use crate::sph::cells::{CellGrid, CellRanges, for_neighbour_rows};
use crate::sph::kernel::Kernel;
use crate::sph::periodic::Periodicity;
use crate::sph::physics::{Ddt, Viscosity};
use rayon::prelude::*;

/// |det A| at and above which the first-order extrapolation is used (DualSPHysics's value).
pub const DETERM_LIMIT: f64 = 1e-3;

/// What mDBC keeps through the run.
#[derive(Debug, Clone, Default)]
pub struct Mdbc {
    /// By Idp (boundary particles only): the vector from the particle to its ghost node, zero
    /// where the particle has no normal.
    pub ghost: Vec<[f32; 3]>,
}

/// How a ghost node's density was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Extrapolation {
    Linear,
    Shepard,
    Empty,
}

/// The sums of the ghost node's corrected interpolation: `a` row-major N×N and `s` (N = 3 in
/// 2D with the unknowns ρ, ∂x, ∂z; N = 4 in 3D with ρ, ∂x, ∂y, ∂z).
#[derive(Debug, Clone, Copy, Default)]
pub struct GhostSums {
    pub a: [[f64; 4]; 4],
    pub s: [f64; 4],
}

impl GhostSums {
    /// Adds fluid neighbour j: `w` = W_gj, `fac` = W'(r)/r, `dx` = r_g − r_j, its mass and
    /// volume. `TWO_D` (fixed for the run) drops the y row and column.
    #[inline(always)]
    pub fn add<const TWO_D: bool>(&mut self, w: f64, fac: f64, dx: [f64; 3], mass: f64, vol: f64) {
        let (n, axes): (usize, &[usize]) = if TWO_D { (3, &[0, 2]) } else { (4, &[0, 1, 2]) };
        // Row values [W, ∂W…] and column values [1, dx…].
        let mut row = [0.0; 4];
        let mut col = [0.0; 4];
        row[0] = w;
        col[0] = 1.0;
        for (k, &ax) in axes.iter().enumerate() {
            row[k + 1] = fac * dx[ax];
            col[k + 1] = dx[ax];
        }
        for (r, &rv) in row.iter().enumerate().take(n) {
            self.s[r] += mass * rv;
            for (a, &cv) in self.a[r].iter_mut().zip(&col).take(n) {
                *a += vol * rv * cv;
            }
        }
    }

    /// The density at r_g + `d` (d = r_b − r_g), and how it was obtained; `rho0` when the
    /// node had no fluid neighbour.
    pub fn density(&self, two_d: bool, d: [f64; 3], rho0: f64) -> (f64, Extrapolation) {
        let n = if two_d { 3 } else { 4 };
        if let Some((det, u)) = solve(&self.a, &self.s, n)
            && det.abs() >= DETERM_LIMIT
        {
            // u = (ρ_g, −∇ρ_g) on the differentiated axes.
            let axes: &[usize] = if two_d { &[0, 2] } else { &[0, 1, 2] };
            let mut rho = u[0];
            for (k, &ax) in axes.iter().enumerate() {
                rho -= u[k + 1] * d[ax];
            }
            return (rho, Extrapolation::Linear);
        }
        if self.a[0][0] > 0.0 {
            (self.s[0] / self.a[0][0], Extrapolation::Shepard)
        } else {
            (rho0, Extrapolation::Empty)
        }
    }
}

/// Solves the `n`×`n` system `a` u = `s` by Gaussian elimination with partial pivoting;
/// returns det(a) and u, or None when a pivot is exactly zero (det = 0).
fn solve(a: &[[f64; 4]; 4], s: &[f64; 4], n: usize) -> Option<(f64, [f64; 4])> {
    let mut m = *a;
    let mut b = *s;
    let mut det = 1.0;
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))?;
        if m[p][c] == 0.0 {
            return None;
        }
        if p != c {
            m.swap(p, c);
            b.swap(p, c);
            det = -det;
        }
        det *= m[c][c];
        let pivot = m[c];
        for r in c + 1..n {
            let f = m[r][c] / pivot[c];
            for (x, &y) in m[r][c..n].iter_mut().zip(&pivot[c..n]) {
                *x -= f * y;
            }
            b[r] -= f * b[c];
        }
    }
    let mut u = [0.0; 4];
    for r in (0..n).rev() {
        let mut v = b[r];
        for k in r + 1..n {
            v -= m[r][k] * u[k];
        }
        u[r] = v / m[r][r];
    }
    Some((det, u))
}

/// The ghost vectors of a run from Case.bi4: GenCase's `BoundNor` (particle → boundary
/// surface) doubled, so that they reach the ghost node (DualSPHysics does the same at start;
/// a restart's `PartExtra` normals are ghost vectors already).
pub fn ghost_vectors(bound_nor: &[[f32; 3]]) -> Vec<[f32; 3]> {
    bound_nor.iter().map(|v| v.map(|x| 2.0 * x)).collect()
}

impl<K: Kernel, V: Viscosity, D: Ddt, const SHIFT: bool, C: Correction> Sim<K, V, D, SHIFT, C> {
    /// Switches mDBC on with the ghost vectors `ghost` by Idp (particle → ghost node: the
    /// Case.bi4 normals doubled, or a restart's `Normals` as they are).
    pub fn set_mdbc(&mut self, ghost: Vec<[f32; 3]>) {
        self.mdbc = Some(Box::new(Mdbc { ghost }));
    }

    /// The mDBC state (None without mDBC).
    pub fn mdbc(&self) -> Option<&Mdbc> {
        self.mdbc.as_deref()
    }

    /// Sets the density of every boundary particle with a normal from its ghost node (module
    /// doc). Called before the force evaluations listed there.
    pub(super) fn mdbc_correction(&mut self) {
        let Some(m) = self.mdbc.as_deref_mut() else {
            return;
        };
        let npb = self.p.npb;
        let h = self.phys.h as f64;
        let four_h2 = 4.0 * h * h;
        let (two_d, rho0) = (self.phys.two_d, self.phys.rhop0 as f64);
        let mass = self.phys.massfluid as f64;
        let per = Periodicity::new(self.cfg.periodic, self.cfg.periodic_cross);
        let (lo, hi) = (self.map_min, self.map_max);
        let (k, grid, cells) = (&self.kernel, &self.grid, &self.fluid_cells);
        let p = &mut self.p;
        set_wall_densities(
            &mut p.rhop,
            npb,
            &p.idp,
            &p.pos,
            &m.ghost,
            two_d,
            rho0,
            |g| per.wrap(g, lo, hi),
            |rhop, pos, _b, g| {
                let walk = FluidAround {
                    k,
                    grid,
                    cells,
                    pos,
                    rhop,
                    four_h2,
                    mass,
                };
                if two_d {
                    walk.sums::<true>(g)
                } else {
                    walk.sums::<false>(g)
                }
            },
        );
    }
}

/// Sets the density of every wall particle b < `npb` with a non-zero ghost vector (`ghost`,
/// by Idp) from its ghost node (module doc): `node` maps r_b + n_b to the node (across a
/// periodic end, say), `sums(rhop, pos, b, g)` gathers the fluid around it, and the node's
/// density extrapolated back to r_b replaces ρ_b; the others keep theirs. The walk of the
/// uniform solver (here) and of the VR one (src/vr/mdbc.rs, each particle's mass and h).
#[allow(clippy::too_many_arguments)]
pub(crate) fn set_wall_densities(
    rhop: &mut [f32],
    npb: usize,
    idp: &[u32],
    pos: &[[f64; 3]],
    ghost: &[[f32; 3]],
    two_d: bool,
    rho0: f64,
    node: impl Fn([f64; 3]) -> [f64; 3] + Sync,
    sums: impl Fn(&[f32], &[[f64; 3]], usize, [f64; 3]) -> GhostSums + Sync,
) {
    let read: &[f32] = rhop;
    let new: Vec<Option<f32>> = (0..npb)
        .into_par_iter()
        .with_min_len(64)
        .map(|b| {
            let n = *ghost.get(idp[b] as usize)?;
            if n == [0.0; 3] {
                return None;
            }
            let pb = pos[b];
            let g = node([0, 1, 2].map(|a| pb[a] + n[a] as f64));
            let d = n.map(|x| -(x as f64));
            Some(sums(read, pos, b, g).density(two_d, d, rho0).0 as f32)
        })
        .collect();
    for (b, v) in new.into_iter().enumerate() {
        if let Some(r) = v {
            rhop[b] = r;
        }
    }
}

/// What the walk over the fluid around a ghost node reads.
struct FluidAround<'a, K> {
    k: &'a K,
    grid: &'a CellGrid,
    cells: &'a CellRanges,
    pos: &'a [[f64; 3]],
    rhop: &'a [f32],
    four_h2: f64,
    /// The fluid particles' mass.
    mass: f64,
}

impl<K: Kernel> FluidAround<'_, K> {
    /// The sums of the fluid particles within 2h of `g`.
    fn sums<const TWO_D: bool>(&self, g: [f64; 3]) -> GhostSums {
        let mut sums = GhostSums::default();
        for_neighbour_rows(self.grid, self.cells, self.grid.coords(g), |rg, sh| {
            for j in rg {
                let q = self.pos[j];
                let dx = [0, 1, 2].map(|a| g[a] - (q[a] + sh[a]));
                let r2 = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
                if r2 > self.four_h2 {
                    continue;
                }
                let r = r2.sqrt() as f32;
                let vol = self.mass / self.rhop[j] as f64;
                let (w, fac) = (self.k.w(r) as f64, self.k.fac(r) as f64);
                sums.add::<TWO_D>(w, fac, dx, self.mass, vol);
            }
        });
        sums
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::kernel::{Kernel, Wendland};

    /// The sums of a ghost node at `g` over a lattice of fluid particles (spacing `dp`, the
    /// half space z ≥ `z0`) with density `rho(x)`, volume m/ρ.
    fn lattice_sums(
        two_d: bool,
        dp: f64,
        z0: f64,
        g: [f64; 3],
        rho: impl Fn([f64; 3]) -> f64,
    ) -> GhostSums {
        let h = if two_d { 1.0 } else { 1.2 } * (if two_d { 2.0f64 } else { 3.0 }).sqrt() * dp;
        let k = Wendland::new(h as f32, two_d);
        let mass = 1000.0 * dp.powi(if two_d { 2 } else { 3 });
        let mut s = GhostSums::default();
        let n = (3.0 * h / dp).ceil() as i64;
        for iz in 0..2 * n {
            for iy in if two_d { 0..1 } else { -n..n + 1 } {
                for ix in -n..n + 1 {
                    let q = [
                        g[0] + ix as f64 * dp + 0.3 * dp,
                        if two_d {
                            0.0
                        } else {
                            g[1] + iy as f64 * dp - 0.2 * dp
                        },
                        z0 + (iz as f64 + 0.5) * dp,
                    ];
                    let dx = [g[0] - q[0], g[1] - q[1], g[2] - q[2]];
                    let r = (dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2]).sqrt();
                    if r > 2.0 * h {
                        continue;
                    }
                    let r = r as f32;
                    let vol = mass / rho(q);
                    let (w, fac) = (k.w(r) as f64, k.fac(r) as f64);
                    if two_d {
                        s.add::<true>(w, fac, dx, mass, vol);
                    } else {
                        s.add::<false>(w, fac, dx, mass, vol);
                    }
                }
            }
        }
        s
    }

    /// A density linear in space is extrapolated to the wall particle exactly (the first-order
    /// consistency of the corrected interpolation), in 2D and 3D, with the ghost node one
    /// particle spacing inside a flat free-standing fluid half space (a truncated support).
    /// Tolerance 1e-9 relative: the sums are f64 and the kernel values f32, but the
    /// consistency holds for any weights, so only the solve's rounding remains.
    #[test]
    fn linear_density_is_extrapolated_exactly() {
        for two_d in [true, false] {
            let dp = 0.02;
            // Wall surface z = 0, fluid from z = 0; wall particle at z = −dp/2, ghost at dp/2.
            let y = if two_d { 0.0 } else { 0.05 };
            let rb = [0.11, y, -0.5 * dp];
            let g = [rb[0], rb[1], 0.5 * dp];
            let ky = if two_d { 0.0 } else { -7.0 };
            let rho = |q: [f64; 3]| 1000.0 + 3.0 * q[0] + ky * q[1] - 50.0 * q[2];
            let s = lattice_sums(two_d, dp, 0.0, g, rho);
            let d = [rb[0] - g[0], rb[1] - g[1], rb[2] - g[2]];
            let (r, how) = s.density(two_d, d, 1000.0);
            assert_eq!(how, Extrapolation::Linear, "two_d {two_d}");
            let exact = rho(rb);
            assert!(
                (r - exact).abs() < 1e-9 * exact,
                "two_d {two_d}: {r} vs {exact}"
            );
        }
    }

    /// The Shepard value is used where the matrix is singular (all neighbours on one line in
    /// 2D: the z derivative is undetermined), and ρ0 without neighbours.
    #[test]
    fn singular_and_empty_supports_fall_back() {
        let k = Wendland::new(0.03, true);
        let mut s = GhostSums::default();
        for i in -2..=2 {
            let dx = [0.01 * i as f64, 0.0, 0.0];
            let r = (dx[0].abs()) as f32;
            s.add::<true>(k.w(r) as f64, k.fac(r) as f64, dx, 0.4, 0.4 / 1010.0);
        }
        let (r, how) = s.density(true, [0.0, 0.0, -0.02], 1000.0);
        assert_eq!(how, Extrapolation::Shepard);
        assert!((r - 1010.0).abs() < 1e-9, "{r}");
        let (r, how) = GhostSums::default().density(false, [0.0; 3], 1000.0);
        assert_eq!((r, how), (1000.0, Extrapolation::Empty));
    }

    #[test]
    fn solve_gives_the_determinant_and_the_solution() {
        let a = [
            [2.0, 1.0, 0.0, 0.0],
            [1.0, 3.0, 1.0, 0.0],
            [0.0, 1.0, 4.0, 0.0],
            [0.0, 0.0, 0.0, 0.0],
        ];
        let s = [3.0, 5.0, 5.0, 0.0];
        let (det, u) = solve(&a, &s, 3).unwrap();
        assert!((det - 18.0).abs() < 1e-12);
        for (x, e) in u.iter().zip([1.0, 1.0, 1.0]) {
            assert!((x - e).abs() < 1e-12);
        }
    }
}
