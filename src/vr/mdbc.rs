//! mDBC walls for the variable-resolution integrator (`Boundary=2`, SlipMode 1; docs/vr.md
//! §3.7): the boundary densities of src/sph/mdbc.rs with each particle's own mass and h.
//!
//! Before every step (before the Symplectic predictor, as the uniform solver does for
//! SlipMode 1), each boundary particle b with a ghost vector n_b (Case.bi4's `BoundNor`,
//! computed by the VR generation at each wall particle's own h, doubled at start) takes the
//! density of the first-order (Liu and Liu) corrected interpolation of the fluid around its
//! ghost node r_g = r_b + n_b, extrapolated back to r_b:
//!
//!   A = Σ_j V_j [ W_gj,  W_gj dx_j ;  ∇W_gj,  ∇W_gj ⊗ dx_j ],   s = Σ_j m_j [ W_gj ;  ∇W_gj ]
//!   A u = s,   u = (ρ_g, −∇ρ_g),   ρ_b = ρ_g + ∇ρ_g · (r_b − r_g)
//!
//! over the fluid particles j within 2h_b of r_g, with W_gj = W(|r_g − r_j|, h_b) (the
//! Wendland kernel at the wall particle's h: the ghost node is a point of that particle's
//! resolution), V_j = m_j/ρ_j and m_j each fluid particle's mass. The system is exact for a
//! density linear in space whatever the weights, so unequal masses and volumes across a
//! transition band do not bias it (test below). Where |det A| < 10⁻³ (one-sided support) the
//! Shepard value Σ m_j W_gj / Σ V_j W_gj is used, with no fluid at all ρ0 — the rules and the
//! sums of `sph::mdbc` ([`GhostSums`]), shared, not copied.
//!
//! A run without mDBC does not have the pass (`VrSim::mdbc` is None): one test per step.
use super::solver::{VrSim, wendland_pair};
use crate::kgc::correction::Correction;
use crate::sph::cells::CellList;
use crate::sph::physics::Ddt;
use crate::sph::sim::mdbc::{GhostSums, Mdbc, set_wall_densities};

impl<D: Ddt, C: Correction> VrSim<D, C> {
    /// Switches mDBC on with the ghost vectors `ghost` by Idp (the Case.bi4 normals doubled,
    /// or a restart's `PartExtra` normals as they are).
    pub fn set_mdbc(&mut self, ghost: Vec<[f32; 3]>) {
        self.mdbc = Some(Box::new(Mdbc { ghost }));
    }

    /// The ghost vectors by Idp (None without mDBC).
    pub fn mdbc_ghosts(&self) -> Option<&[[f32; 3]]> {
        self.mdbc.as_deref().map(|m| m.ghost.as_slice())
    }

    /// Sets the density of every boundary particle with a ghost vector from its ghost node
    /// (module doc).
    pub(super) fn mdbc_correction(&mut self) {
        let Some(m) = self.mdbc.as_deref() else {
            return;
        };
        let npb = self.p.npb;
        if npb == 0 {
            return;
        }
        let two_d = self.phys.two_d;
        let rho0 = self.phys.rhop0 as f64;
        let fluid = &self.p.pos[npb..];
        // Cells per level of the wall particles' supports (`support_levels`): each ghost node
        // walks the cells of the smallest level that holds its 2h_b, not those of the
        // largest support (about ten candidates per fluid particle within 2h_b in the fine
        // part of a dpratio-2 case, docs/vr.md §3.7).
        let radii = support_levels(&self.h[..npb]);
        let lists: Vec<CellList> = radii
            .iter()
            .map(|&r| CellList::new(fluid, r, two_d))
            .collect();
        let (h, mass) = (&self.h, &self.mass);
        set_wall_densities(
            &mut self.p.rhop,
            npb,
            &self.p.idp,
            &self.p.pos,
            &m.ghost,
            two_d,
            rho0,
            |g| g,
            |rhop, pos, b, g| {
                let level = radii.iter().position(|&r| r >= 2.0 * h[b] as f64);
                let walk = FluidAround {
                    cells: &lists[level.unwrap_or(radii.len() - 1)],
                    pos,
                    rhop,
                    mass,
                    npb,
                };
                if two_d {
                    walk.sums::<true>(g, h[b])
                } else {
                    walk.sums::<false>(g, h[b])
                }
            },
        );
    }
}

/// The cell sizes of the mDBC pass for wall particles of smoothing lengths `h_wall`: 2h_max,
/// then halved while it stays at least 2h_min (2h_max / 2^k, k = 0, 1, ...), smallest first;
/// each level holds the supports 2h_b up to its size. One level where all walls share one h
/// (or there are none).
fn support_levels(h_wall: &[f32]) -> Vec<f64> {
    let (lo, hi) = h_wall.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &h| {
        (lo.min(h as f64), hi.max(h as f64))
    });
    let mut radii = vec![2.0 * hi];
    while radii.len() < 8 && radii[radii.len() - 1] * 0.5 >= 2.0 * lo {
        radii.push(radii[radii.len() - 1] * 0.5);
    }
    radii.reverse();
    radii
}

/// What the walk over the fluid around a ghost node reads (`cells`: the fluid positions from
/// index npb).
struct FluidAround<'a> {
    cells: &'a CellList,
    pos: &'a [[f64; 3]],
    rhop: &'a [f32],
    mass: &'a [f32],
    npb: usize,
}

impl FluidAround<'_> {
    /// The sums of the fluid particles within 2`h` of the ghost node `g`, W at `h`.
    fn sums<const TWO_D: bool>(&self, g: [f64; 3], h: f32) -> GhostSums {
        let four_h2 = 4.0 * (h as f64) * (h as f64);
        let mut sums = GhostSums::default();
        self.cells.around(g, |k| {
            let j = self.npb + k;
            let q = self.pos[j];
            let dx = [0, 1, 2].map(|a| g[a] - q[a]);
            let r2 = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
            if r2 >= four_h2 {
                return;
            }
            let (w, fac, _) = wendland_pair(r2.sqrt() as f32, r2 as f32, h, TWO_D);
            let mass = self.mass[j] as f64;
            sums.add::<TWO_D>(w as f64, fac as f64, dx, mass, mass / self.rhop[j] as f64);
        });
        sums
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::particles::{FIXED, FLUID, Particles};
    use crate::vr::map::ResolutionMap;
    use crate::vr::scheme::VrScheme;
    use crate::vr::solver::{VrPhysics, VrStart};

    /// The walk of each wall particle over the cells of its level gives the sums of every
    /// fluid particle within its 2h_b, as a walk over all the fluid does (here a non-linear
    /// density, where a missed or extra neighbour changes the extrapolated value): wall
    /// particles of two smoothing lengths over a fluid of two spacings, 2D and 3D.
    #[test]
    fn walks_per_level_see_the_whole_support() {
        for two_d in [true, false] {
            let rho = |q: [f64; 3]| {
                1000.0 + 4.0 * q[0] - 30.0 * q[2] + 20.0 * (9.0 * q[0]).sin() * (7.0 * q[2]).cos()
            };
            let (h_wall, ghosts): (Vec<f32>, Vec<[f64; 3]>) = [
                (0.045f32, [-0.3, 0.1, 0.05]),
                (0.045, [-0.02, 0.0, 0.04]),
                (0.09, [0.03, -0.1, 0.1]),
                (0.09, [0.3, 0.05, 0.08]),
            ]
            .into_iter()
            .map(|(h, g): (f32, [f64; 3])| (h, [g[0], if two_d { 0.0 } else { g[1] }, g[2]]))
            .unzip();
            let npb = h_wall.len();
            let mut pos = vec![[0.0; 3]; npb];
            let mut mass = vec![0.0f32; npb];
            let dim = if two_d { 2 } else { 3 };
            for (x0, x1, dp) in [(-0.6, 0.0, 0.025), (0.0, 0.6, 0.05)] {
                let nx = ((x1 - x0) / dp) as i64;
                let ny = if two_d { 1 } else { (0.6 / dp) as i64 };
                for ix in 0..nx {
                    for iy in 0..ny {
                        for iz in 0..(0.3 / dp) as i64 {
                            let y = if two_d {
                                0.0
                            } else {
                                -0.3 + (iy as f64 + 0.5) * dp
                            };
                            pos.push([x0 + (ix as f64 + 0.5) * dp, y, (iz as f64 + 0.5) * dp]);
                            mass.push((1000.0 * f64::powi(dp, dim)) as f32);
                        }
                    }
                }
            }
            let rhop: Vec<f32> = pos.iter().map(|&q| rho(q) as f32).collect();
            let fluid = &pos[npb..];
            let radii = support_levels(&h_wall);
            assert_eq!(radii, vec![2.0 * 0.045f32 as f64, 2.0 * 0.09f32 as f64]);
            let lists: Vec<CellList> = radii
                .iter()
                .map(|&r| CellList::new(fluid, r, two_d))
                .collect();
            let all = CellList::new(fluid, 10.0, two_d);
            let walk = |cells| FluidAround {
                cells,
                pos: &pos,
                rhop: &rhop,
                mass: &mass,
                npb,
            };
            for (b, (&h, &g)) in h_wall.iter().zip(&ghosts).enumerate() {
                let level = radii.iter().position(|&r| r >= 2.0 * h as f64).unwrap();
                assert_eq!(level, usize::from(h > 0.05), "wall {b}: level");
                let d = [0.0, 0.0, -0.05];
                let (sums, brute) = if two_d {
                    (
                        walk(&lists[level]).sums::<true>(g, h),
                        walk(&all).sums::<true>(g, h),
                    )
                } else {
                    (
                        walk(&lists[level]).sums::<false>(g, h),
                        walk(&all).sums::<false>(g, h),
                    )
                };
                let (got, want) = (
                    sums.density(two_d, d, 1000.0).0,
                    brute.density(two_d, d, 1000.0).0,
                );
                // The same terms in another order (f64 sums of some 20-60 terms).
                assert!(
                    (got - want).abs() < 1e-9 * want,
                    "two_d {two_d} wall {b}: {got} vs {want}"
                );
                // And the field is not linear there: the extrapolation misses the exact
                // wall density, so it depends on which neighbours it sums (for a linear
                // field every subset gives the exact value and the comparison above could
                // not fail).
                let wall = [0, 1, 2].map(|a| g[a] + d[a]);
                assert!(
                    (want - rho(wall)).abs() > 1e-6,
                    "two_d {two_d} wall {b}: linear"
                );
            }
        }
    }

    /// The levels: 2h_max halved while at least 2h_min, smallest first; every wall h has a
    /// level that holds its support (and the smallest such level is at most twice it).
    #[test]
    fn support_levels_hold_every_wall_support() {
        assert_eq!(support_levels(&[1.0]), vec![2.0]);
        assert_eq!(support_levels(&[0.5, 1.0, 0.7]), vec![1.0, 2.0]);
        assert_eq!(support_levels(&[0.25, 1.0]), vec![0.5, 1.0, 2.0]);
        let hs = [0.3f32, 0.31, 0.45, 0.6, 0.61, 1.0];
        let radii = support_levels(&hs);
        assert_eq!(radii, vec![1.0, 2.0]);
        for h in hs {
            let r = radii.iter().find(|&&r| r >= 2.0 * h as f64).unwrap();
            assert!(*r < 4.0 * h as f64, "{h}: level {r}");
        }
    }

    /// The ghost-node extrapolation is exact for a density linear in space on a fluid whose
    /// spacing, mass and h change across a band (2D and 3D): the first-order consistency of the
    /// corrected interpolation holds for any weights, so unequal volumes m_j/ρ_j do not bias
    /// it. A wall particle under a fluid half space that is fine (dp 0.05) left of x = 0 and
    /// coarse (0.1) right of it, with masses ρ0 dp^dim; the wall particle at x = 0 takes h
    /// 0.09. Tolerance 1e-5 relative: the positions and densities are the solver's f32/f64,
    /// the kernel f32; the solve itself is exact to rounding (src/sph/mdbc.rs's 1e-9 test is on
    /// f64 densities).
    #[test]
    fn ghost_density_is_exact_for_a_linear_field_across_a_band() {
        for two_d in [true, false] {
            let rho = |q: [f64; 3]| 1000.0 + 4.0 * q[0] - 2.0 * q[1] - 30.0 * q[2];
            let mut pos = vec![[0.0, 0.0, -0.025]];
            let mut mass = vec![0.1f32];
            let dim = if two_d { 2 } else { 3 };
            for (x0, x1, dp) in [(-0.6, 0.0, 0.05), (0.0, 0.6, 0.1)] {
                let nx = ((x1 - x0) / dp) as i64;
                let ny = if two_d { 1 } else { (0.8 / dp) as i64 };
                for ix in 0..nx {
                    for iy in 0..ny {
                        for iz in 0..(0.5 / dp) as i64 {
                            let y = if two_d {
                                0.0
                            } else {
                                -0.4 + (iy as f64 + 0.5) * dp
                            };
                            pos.push([x0 + (ix as f64 + 0.5) * dp, y, (iz as f64 + 0.5) * dp]);
                            mass.push((1000.0 * f64::powi(dp, dim)) as f32);
                        }
                    }
                }
            }
            let np = pos.len();
            // h: the wall particle's 0.09, the fluid's by its spacing (the Lagrangian scheme
            // keeps the Hvar given).
            let hvar: Vec<f32> = (0..np)
                .map(|j| match j {
                    0 => 0.09,
                    _ if pos[j][0] < 0.0 => 0.05,
                    _ => 0.1,
                })
                .collect();
            let rhop: Vec<f32> = pos.iter().map(|&q| rho(q) as f32).collect();
            let mut kind = vec![FLUID; np];
            kind[0] = FIXED;
            let p = Particles {
                idp: (0..np as u32).collect(),
                kind,
                pos: pos.clone(),
                vel: vec![[0.0; 3]; np],
                rhop,
                npb: 1,
                ..Default::default()
            };
            let map = ResolutionMap {
                dp0: 0.1,
                h_over_dp: 1.0,
                rhop0: 1000.0,
                dim: dim as u32,
                boxes: Vec::new(),
            };
            let params = crate::case::parameters::Parameters {
                time_max: Some(1.0),
                time_out: Some(1.0),
                visco: Some(0.0),
                ..Default::default()
            };
            let cfg = crate::sph::config::RunConfig::from_parameters(&params, 0.2).unwrap();
            let phys = VrPhysics::new(&cfg, two_d, 1e5, 7.0, 1000.0, [0.0, 0.0, -9.81], 0.2);
            let st = VrStart::unbounded(
                p,
                mass.clone(),
                Some(hvar),
                map,
                phys,
                0.05,
                VrScheme::Lagrangian,
            );
            let mut sim: VrSim<crate::sph::physics::NoDdt> =
                VrSim::new(st, crate::sph::physics::NoDdt).unwrap();
            // Ghost node 0.05 above the wall particle: the normal of a wall 0.025 below the
            // surface, doubled.
            sim.set_mdbc(
                std::iter::once([0.0, 0.0, 0.05])
                    .chain(std::iter::repeat_n([0.0; 3], np - 1))
                    .collect(),
            );
            sim.mdbc_correction();
            let exact = rho(pos[0]);
            let got = sim.p.rhop[0] as f64;
            assert!(
                (got - exact).abs() < 1e-5 * exact,
                "two_d {two_d}: {got} vs {exact}"
            );
            // A wall particle without a ghost vector keeps its density.
            sim.p.rhop[0] = 1234.0;
            sim.set_mdbc(vec![[0.0; 3]; np]);
            sim.mdbc_correction();
            assert_eq!(sim.p.rhop[0], 1234.0);
        }
    }
}
