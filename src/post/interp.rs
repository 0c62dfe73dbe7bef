//! Kernel interpolation at arbitrary points (MeasureTool, gauges, vorticity): a cell index of
//! 2h cells over a particle set ([`NeighbourIndex`], built on [`crate::sph::cells`]), the
//! Shepard-normalised interpolation `f(P) = Σ_j V_j W(P−r_j) f_j / Σ_j V_j W(P−r_j)` with
//! `V_j = m_j/ρ_j` (the kernel correction of MeasureTool; `Σ V W` is its `kcorr`), and the
//! free-surface search along a line of points (formulation spec §11, the `swl` gauge rule).
use crate::sph::cells::{CellGrid, CellList, CellRanges, for_neighbour_rows};
use crate::sph::kernel::{Kernel, Wendland};

/// Particles sorted by 2h cell, for neighbour queries around arbitrary points.
#[derive(Debug, Clone)]
pub struct NeighbourIndex {
    grid: CellGrid,
    ranges: CellRanges,
    /// Sorted position → index in the input.
    order: Vec<u32>,
    /// Positions in sorted order.
    pos: Vec<[f64; 3]>,
    two_d: bool,
    radius: f64,
}

impl NeighbourIndex {
    /// Index of `pos` for queries of radius `radius` (2h). In 2D the y coordinate is ignored
    /// (every particle and point lies in the plane, format spec §2.7).
    pub fn new(pos: &[[f64; 3]], radius: f64, two_d: bool) -> NeighbourIndex {
        let CellList {
            grid,
            ranges,
            order,
        } = CellList::new(pos, radius, two_d);
        let sorted = order.iter().map(|&i| pos[i as usize]).collect();
        NeighbourIndex {
            grid,
            ranges,
            order,
            pos: sorted,
            two_d,
            radius,
        }
    }

    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Calls `f(index in the input, r, P − r_j)` for every particle with |P − r_j| < radius.
    #[inline]
    pub fn for_each_within(&self, p: [f64; 3], mut f: impl FnMut(usize, f64, [f64; 3])) {
        if self.pos.is_empty() {
            return;
        }
        // Points far outside the particle box have no neighbours (the clamped cell would
        // otherwise be searched for nothing).
        let lo = self.grid.origin;
        for a in 0..3 {
            if self.two_d && a == 1 {
                continue;
            }
            let top = lo[a] + self.grid.size[a] * self.grid.n[a] as f64;
            if p[a] < lo[a] - self.radius || p[a] > top + self.radius {
                return;
            }
        }
        let r2max = self.radius * self.radius;
        let c = self.grid.coords(p);
        for_neighbour_rows(&self.grid, &self.ranges, c, |rg, _| {
            for k in rg {
                let q = self.pos[k];
                let d = [
                    p[0] - q[0],
                    if self.two_d { 0.0 } else { p[1] - q[1] },
                    p[2] - q[2],
                ];
                let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                if r2 < r2max {
                    f(self.order[k] as usize, r2.sqrt(), d);
                }
            }
        });
    }
}

/// Kernel sums at one point.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PointSums {
    /// Σ V_j W (the kernel correction `kcorr`; ≈ 1 inside the fluid).
    pub kc: f64,
    /// Σ V_j W v_j.
    pub vel: [f64; 3],
    /// Σ V_j W ρ_j.
    pub rhop: f64,
    /// Σ V_j W p_j.
    pub press: f64,
    /// Neighbours found (with W > 0).
    pub n: u32,
}

impl PointSums {
    /// Shepard-normalised values (vel, rhop, press), or `None` when there are no neighbours.
    pub fn shepard(&self) -> Option<([f64; 3], f64, f64)> {
        (self.kc > 0.0).then(|| {
            let k = 1.0 / self.kc;
            (self.vel.map(|v| v * k), self.rhop * k, self.press * k)
        })
    }
}

/// The particle data interpolated from (all by the index's input order).
#[derive(Debug, Clone, Copy)]
pub struct Field<'a> {
    pub vol: &'a [f32],
    pub vel: &'a [[f32; 3]],
    pub rhop: &'a [f32],
    pub press: &'a [f32],
}

/// The kernel each particle spreads around itself: one Wendland kernel of the file's h, or,
/// with variable resolution (Part files with an `Hvar` array, docs/vr.md §5), each particle's
/// own, `W(|P − r_j|, h_j)`: the scatter form, so that `Σ_j V_j W ≈ 1` inside the fluid
/// wherever the resolution is uniform over the supports (the 0.4/0.5 free-surface limits and
/// `kclimit` assume it). Indexed like the particle set of the [`NeighbourIndex`].
#[derive(Debug, Clone)]
pub enum PointKernel {
    One(Wendland),
    Each(Vec<Wendland>),
}

impl PointKernel {
    /// One kernel per particle, of smoothing length `h[j]`.
    pub fn each(h: &[f32], two_d: bool) -> PointKernel {
        PointKernel::Each(h.iter().map(|&h| Wendland::new(h, two_d)).collect())
    }

    /// The largest support radius, 2h (2 h_max): the radius the index must be built with.
    pub fn radius(&self) -> f64 {
        2.0 * self.h_max()
    }

    /// The largest smoothing length (0 for an empty set).
    pub fn h_max(&self) -> f64 {
        match self {
            PointKernel::One(k) => k.h as f64,
            PointKernel::Each(v) => v.iter().map(|k| k.h as f64).fold(0.0, f64::max),
        }
    }

    /// The smallest smoothing length (that of `One`; +∞ for an empty set).
    pub fn h_min(&self) -> f64 {
        match self {
            PointKernel::One(k) => k.h as f64,
            PointKernel::Each(v) => v.iter().map(|k| k.h as f64).fold(f64::INFINITY, f64::min),
        }
    }

    /// W(r) of particle j (0 outside its own support 2h_j).
    #[inline]
    pub fn w(&self, j: usize, r: f64) -> f64 {
        match self {
            PointKernel::One(k) => k.w(r as f32) as f64,
            PointKernel::Each(v) => {
                let k = &v[j];
                if r < 2.0 * k.h as f64 {
                    k.w(r as f32) as f64
                } else {
                    0.0
                }
            }
        }
    }
}

/// Kernel sums at `p` with the particles' kernels `k`.
pub fn sums_at(idx: &NeighbourIndex, k: &PointKernel, f: &Field, p: [f64; 3]) -> PointSums {
    let mut s = PointSums::default();
    idx.for_each_within(p, |j, r, _| {
        let w = k.w(j, r);
        if w == 0.0 {
            // Outside particle j's own support (variable resolution).
            return;
        }
        let w = w * f.vol[j] as f64;
        s.kc += w;
        for a in 0..3 {
            s.vel[a] += w * f.vel[j][a] as f64;
        }
        s.rhop += w * f.rhop[j] as f64;
        s.press += w * f.press[j] as f64;
        s.n += 1;
    });
    s
}

/// Σ_j V_j W(P − r_j) only (the "mass" of the free-surface search divided by the fluid mass).
pub fn kc_at(idx: &NeighbourIndex, k: &PointKernel, vol: &[f32], p: [f64; 3]) -> f64 {
    let mut s = 0.0;
    idx.for_each_within(p, |j, r, _| s += k.w(j, r) * vol[j] as f64);
    s
}

/// The free-surface rule of the `swl` gauge (formulation spec §11), on values `m[i]` at
/// consecutive points of a line: walking from the first point, the surface is where `m` first
/// drops below `limit` after having been at or above it, linearly interpolated between the two
/// points. Returns the position along the line in units of the point spacing (0 = first
/// point): 0 when `m` is never above the limit, the last index when it never drops below.
pub fn surface_position(m: &[f64], limit: f64) -> f64 {
    let mut above = false;
    for i in 0..m.len() {
        if m[i] >= limit {
            above = true;
        } else if above {
            let (a, b) = (m[i - 1], m[i]);
            let t = if a > b { (a - limit) / (a - b) } else { 0.0 };
            return (i - 1) as f64 + t.clamp(0.0, 1.0);
        }
    }
    if above {
        m.len().saturating_sub(1) as f64
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn surface_rule() {
        assert_eq!(surface_position(&[0.0, 0.1], 0.5), 0.0);
        assert_eq!(surface_position(&[1.0, 1.0, 1.0], 0.5), 2.0);
        // 1.0 -> 0.0 between index 1 and 2: crossing 0.4 at t = 0.6.
        let s = surface_position(&[1.0, 1.0, 0.0, 0.0], 0.4);
        assert!((s - 1.6).abs() < 1e-12, "{s}");
        // Below, then above, then below: the first drop after being above counts.
        let s = surface_position(&[0.0, 1.0, 0.0, 1.0, 0.0], 0.5);
        assert!((s - 1.5).abs() < 1e-12, "{s}");
    }

    #[test]
    fn neighbours_match_brute_force() {
        let pos: Vec<[f64; 3]> = (0..200)
            .map(|i| {
                let x = (i * 37 % 101) as f64 / 100.0;
                let y = (i * 53 % 97) as f64 / 97.0;
                let z = (i * 71 % 89) as f64 / 89.0;
                [x, y, z]
            })
            .collect();
        let idx = NeighbourIndex::new(&pos, 0.15, false);
        for p in [
            [0.5, 0.5, 0.5],
            [0.0, 0.0, 0.0],
            [1.1, 0.5, 0.2],
            [3.0, 0.0, 0.0],
        ] {
            let mut got = Vec::new();
            idx.for_each_within(p, |j, _, _| got.push(j));
            got.sort();
            let want: Vec<usize> = (0..pos.len())
                .filter(|&j| {
                    let d: f64 = (0..3).map(|a| (p[a] - pos[j][a]).powi(2)).sum();
                    d < 0.15 * 0.15
                })
                .collect();
            assert_eq!(got, want, "at {p:?}");
        }
    }
}
