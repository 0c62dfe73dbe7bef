//! Cell-linked neighbour search (formulation spec §8.2): cells of size 2h over the domain,
//! particles kept sorted by cell (boundary and fluid in separate ranges), so the neighbours of a
//! particle are a few contiguous index ranges. The list is a value built from positions; it
//! holds no global state, so a later domain decomposition can build one per sub-domain.

use super::periodic::Periodicity;

#[derive(Debug, Clone)]
pub struct CellGrid {
    pub origin: [f64; 3],
    /// Cell length per axis: the nominal size, or on a periodic axis the period divided into a
    /// whole number of cells (never shorter than the nominal size).
    pub size: [f64; 3],
    pub n: [usize; 3],
    pub two_d: bool,
    /// Neighbour cells searched on each side: 1 for cells of 2h, 2 for cells of h.
    pub reach: usize,
    /// Periodic axes and their period (domain length); neighbours across the ends are seen at
    /// their image positions (formulation spec §8.4).
    pub periodic: [bool; 3],
    pub period: [f64; 3],
    /// Cross increments of the periodic axes (`Periodicity::cross`); when any is non-zero the
    /// search takes the general path that shifts the rows seen through an end.
    pub cross: [[f64; 3]; 3],
    pub skewed: bool,
}

impl CellGrid {
    pub fn new(min: [f64; 3], max: [f64; 3], size: f64, two_d: bool, reach: usize) -> CellGrid {
        Self::with_periodic(min, max, size, two_d, reach, [false; 3])
            .expect("non-periodic grids always build")
    }

    /// A grid whose periodic axes wrap; fails when a periodic axis is too short to hold the
    /// 2·reach+1 distinct cells the search needs.
    pub fn with_periodic(
        min: [f64; 3],
        max: [f64; 3],
        size: f64,
        two_d: bool,
        reach: usize,
        periodic: [bool; 3],
    ) -> Result<CellGrid, String> {
        Self::with_periodicity(
            min,
            max,
            size,
            two_d,
            reach,
            Periodicity::new(periodic, [[0.0; 3]; 3]),
        )
    }

    /// A grid for a run's periodicity, cross increments included (§8.4).
    pub fn with_periodicity(
        min: [f64; 3],
        max: [f64; 3],
        size: f64,
        two_d: bool,
        reach: usize,
        per: Periodicity,
    ) -> Result<CellGrid, String> {
        let periodic = per.axes;
        let mut n = [1usize; 3];
        let mut cell = [size; 3];
        let mut period = [0.0; 3];
        for a in 0..3 {
            if two_d && a == 1 {
                continue;
            }
            let len = max[a] - min[a];
            if periodic[a] {
                let k = (len / size).floor() as usize;
                if k < 2 * reach + 1 {
                    return Err(format!(
                        "the periodic {} axis ({len} m) is shorter than {} cells of {size} m: the kernel would see a particle and its own image",
                        b"xyz"[a] as char,
                        2 * reach + 1
                    ));
                }
                n[a] = k;
                cell[a] = len / k as f64;
                period[a] = len;
            } else {
                n[a] = ((len / size).floor() as usize + 1).max(1);
            }
        }
        // A periodic axis that also receives a cross shift sees windows of 2·reach+2 cells (the
        // shift is not a whole number of cells); it must hold that many distinct cells.
        for a in 0..3 {
            for b in 0..3 {
                if per.cross[a][b] != 0.0 && periodic[b] && n[b] < 2 * reach + 2 {
                    return Err(format!(
                        "the periodic {} axis is too short for the cross increment of the {} axis",
                        b"xyz"[b] as char, b"xyz"[a] as char
                    ));
                }
            }
        }
        Ok(CellGrid {
            origin: min,
            size: cell,
            n,
            two_d,
            reach,
            periodic,
            period,
            cross: per.cross,
            skewed: per.skewed(),
        })
    }

    pub fn count(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// Cell coordinates of a position (clamped into the grid; callers exclude particles outside
    /// the domain before this is used).
    #[inline]
    pub fn coords(&self, p: [f64; 3]) -> [usize; 3] {
        let mut c = [0usize; 3];
        for a in 0..3 {
            let v = ((p[a] - self.origin[a]) / self.size[a]).floor();
            c[a] = (v.max(0.0) as usize).min(self.n[a] - 1);
        }
        c
    }

    /// Cell key: x fastest (as DualSPHysics sorts Part files).
    #[inline]
    pub fn key(&self, c: [usize; 3]) -> usize {
        c[0] + self.n[0] * (c[1] + self.n[1] * c[2])
    }

    /// Neighbour cell index along `a` at offset `d` from `c`, with the shift to add to the
    /// positions found there (±period when the search wraps around a periodic axis).
    #[inline(always)]
    fn step(&self, a: usize, c: usize, d: isize) -> Option<(usize, f64)> {
        let t = c as isize + d;
        let n = self.n[a] as isize;
        if t >= 0 && t < n {
            Some((t as usize, 0.0))
        } else if self.periodic[a] {
            if t < 0 {
                Some(((t + n) as usize, -self.period[a]))
            } else {
                Some(((t - n) as usize, self.period[a]))
            }
        } else {
            None
        }
    }
}

/// Start offsets of each cell in a particle range sorted by cell key: the particles of cell `k`
/// are `start[k]..start[k + 1]` (absolute indices).
#[derive(Debug, Clone, Default)]
pub struct CellRanges {
    pub start: Vec<u32>,
}

impl CellRanges {
    /// Counting sort of `keys` (for particles `first..first + keys.len()`); returns the
    /// permutation (positions in the input, in sorted order).
    pub fn build(keys: &[u32], ncells: usize, first: usize, perm: &mut Vec<u32>) -> CellRanges {
        let mut start = vec![0u32; ncells + 1];
        for &k in keys {
            start[k as usize + 1] += 1;
        }
        for i in 0..ncells {
            start[i + 1] += start[i];
        }
        let mut next = start.clone();
        perm.clear();
        perm.resize(keys.len(), 0);
        for (i, &k) in keys.iter().enumerate() {
            let slot = &mut next[k as usize];
            perm[*slot as usize] = i as u32;
            *slot += 1;
        }
        for s in start.iter_mut() {
            *s += first as u32;
        }
        CellRanges { start }
    }

    /// Index range of cells `k0..=k1` (consecutive keys).
    #[inline(always)]
    pub fn range(&self, k0: usize, k1: usize) -> std::ops::Range<usize> {
        self.start[k0] as usize..self.start[k1 + 1] as usize
    }
}

/// A cell list over a set of positions for searches of one radius (cells of that size,
/// searched one cell each way): the grid over their bounding box (the origin for an empty
/// set), the ranges of each cell and the permutation (`order[k]`: the input index of the k-th
/// particle in cell order). For the generation and post-processing passes; the solver keeps
/// its particles sorted instead.
#[derive(Debug, Clone)]
pub struct CellList {
    pub grid: CellGrid,
    pub ranges: CellRanges,
    pub order: Vec<u32>,
}

impl CellList {
    pub fn new(pos: &[[f64; 3]], radius: f64, two_d: bool) -> CellList {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in pos {
            for a in 0..3 {
                lo[a] = lo[a].min(p[a]);
                hi[a] = hi[a].max(p[a]);
            }
        }
        if pos.is_empty() {
            lo = [0.0; 3];
            hi = [0.0; 3];
        }
        let grid = CellGrid::new(lo, hi, radius, two_d, 1);
        let keys: Vec<u32> = pos
            .iter()
            .map(|&p| grid.key(grid.coords(p)) as u32)
            .collect();
        let mut order = Vec::new();
        let ranges = CellRanges::build(&keys, grid.count(), 0, &mut order);
        CellList {
            grid,
            ranges,
            order,
        }
    }

    /// Calls `f(j)` (input index) for every particle in the cells around `p`: a superset of
    /// those within the radius.
    #[inline]
    pub fn around(&self, p: [f64; 3], mut f: impl FnMut(usize)) {
        for_neighbour_rows(&self.grid, &self.ranges, self.grid.coords(p), |rg, _| {
            for &j in &self.order[rg] {
                f(j as usize);
            }
        });
    }
}

/// Calls `f(range, shift)` for the rows of neighbour cells around cell `c` (2·reach+1 x-cells
/// per row, (2·reach+1)² rows in 3D, 2·reach+1 in 2D), clipped to the grid or wrapped on
/// periodic axes. `shift` is added to the positions of the particles of the range to get their
/// images next to cell `c` (zero except across a periodic end).
#[inline(always)]
pub fn for_neighbour_rows(
    g: &CellGrid,
    r: &CellRanges,
    c: [usize; 3],
    mut f: impl FnMut(std::ops::Range<usize>, [f64; 3]),
) {
    if g.skewed {
        return skewed_rows(g, r, c, f);
    }
    let s = g.reach as isize;
    let (ry, rz) = (
        if g.n[1] > 1 { s } else { 0 },
        if g.n[2] > 1 { s } else { 0 },
    );
    for dz in -rz..=rz {
        let Some((z, sz)) = g.step(2, c[2], dz) else {
            continue;
        };
        for dy in -ry..=ry {
            let Some((y, sy)) = g.step(1, c[1], dy) else {
                continue;
            };
            if !g.periodic[0] {
                let x0 = c[0].saturating_sub(g.reach);
                let x1 = (c[0] + g.reach).min(g.n[0] - 1);
                let rg = r.range(g.key([x0, y, z]), g.key([x1, y, z]));
                if !rg.is_empty() {
                    f(rg, [0.0, sy, sz]);
                }
            } else {
                for dx in -s..=s {
                    let (x, sx) = g.step(0, c[0], dx).expect("periodic axis always steps");
                    let k = g.key([x, y, z]);
                    let rg = r.range(k, k);
                    if !rg.is_empty() {
                        f(rg, [sx, sy, sz]);
                    }
                }
            }
        }
    }
}

/// The search of [`for_neighbour_rows`] when periodic ends shift the other coordinates (§8.4).
/// For each combination of crossings w (−1, 0, +1 per periodic axis) the images are
/// `q_j + shift(w)` with `shift = Σ_a w_a (L_a e_a − cross_a)`; the source cells are those whose
/// images can fall in the 2·reach+1 cells around `c`: per axis the window moved back by the
/// shift, a whole number of cells along the crossed axis and a fraction of one across it.
fn skewed_rows(
    g: &CellGrid,
    r: &CellRanges,
    c: [usize; 3],
    mut f: impl FnMut(std::ops::Range<usize>, [f64; 3]),
) {
    let s = g.reach as isize;
    let crossings = |a: usize| {
        if g.periodic[a] && g.n[a] > 1 {
            -1..=1
        } else {
            0..=0
        }
    };
    for wz in crossings(2) {
        for wy in crossings(1) {
            for wx in crossings(0) {
                let w = [wx as f64, wy as f64, wz as f64];
                let mut shift = [0.0f64; 3];
                for a in 0..3 {
                    if w[a] != 0.0 {
                        shift[a] += w[a] * g.period[a];
                        for (b, sb) in shift.iter_mut().enumerate() {
                            if b != a {
                                *sb -= w[a] * g.cross[a][b];
                            }
                        }
                    }
                }
                let mut lo = [0usize; 3];
                let mut hi = [0usize; 3];
                let mut empty = false;
                for a in 0..3 {
                    let n = g.n[a] as isize;
                    if n == 1 {
                        continue;
                    }
                    // The shift in cells; a whole period must stay exactly whole.
                    let mut u = shift[a] / g.size[a];
                    if (u - u.round()).abs() < 1e-9 {
                        u = u.round();
                    }
                    let t0 = ((c[a] as isize - s) as f64 - u).floor() as isize;
                    let t1 = ((c[a] as isize + s + 1) as f64 - u).ceil() as isize - 1;
                    let (l, h) = (t0.max(0), t1.min(n - 1));
                    if l > h {
                        empty = true;
                        break;
                    }
                    lo[a] = l as usize;
                    hi[a] = h as usize;
                }
                if empty {
                    continue;
                }
                for z in lo[2]..=hi[2] {
                    for y in lo[1]..=hi[1] {
                        let rg = r.range(g.key([lo[0], y, z]), g.key([hi[0], y, z]));
                        if !rg.is_empty() {
                            f(rg, shift);
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counting_sort_and_ranges() {
        let g = CellGrid::new([0.0; 3], [1.0, 0.0, 1.0], 0.5, true, 1);
        assert_eq!(g.n, [3, 1, 3]);
        let keys = [4u32, 0, 4, 8, 1];
        let mut perm = Vec::new();
        let r = CellRanges::build(&keys, g.count(), 10, &mut perm);
        assert_eq!(perm, vec![1, 4, 0, 2, 3]);
        assert_eq!(r.range(4, 4), 12..14);
        assert_eq!(r.range(0, 1), 10..12);
        let mut seen = 0;
        for_neighbour_rows(&g, &r, [1, 0, 1], |rg, _| seen += rg.len());
        assert_eq!(seen, 5, "all particles are neighbours of the centre cell");
    }

    #[test]
    fn periodic_axis_wraps_with_the_period_as_shift() {
        // x periodic over [0, 1) with 4 cells of 0.25; the cell at x index 0 sees cell 3 through
        // the left end, whose particles appear shifted by −1.
        let g = CellGrid::with_periodic(
            [0.0; 3],
            [1.0, 0.0, 1.0],
            0.25,
            true,
            1,
            [true, false, false],
        )
        .unwrap();
        assert_eq!(g.n[0], 4);
        let keys = [g.key([3, 0, 0]) as u32, g.key([1, 0, 0]) as u32];
        let mut perm = Vec::new();
        let r = CellRanges::build(&keys, g.count(), 0, &mut perm);
        let mut shifts = Vec::new();
        for_neighbour_rows(&g, &r, [0, 0, 0], |rg, s| shifts.push((rg.len(), s[0])));
        shifts.sort_by(|a, b| a.1.total_cmp(&b.1));
        assert_eq!(shifts, vec![(1, -1.0), (1, 0.0)]);
        assert!(
            CellGrid::with_periodic(
                [0.0; 3],
                [0.5, 0.0, 1.0],
                0.25,
                true,
                1,
                [true, false, false]
            )
            .is_err()
        );
    }

    #[test]
    fn skewed_search_finds_exactly_the_images_within_reach() {
        // x periodic over [0, 1.2) with XPeriodicIncZ = 0.37 (not a whole number of cells) on
        // a 3D grid: every pair within 2h, images included, must be seen exactly once with the
        // right shift, compared with a brute-force search over the images q_j ∓ PeriXinc.
        let (lo, hi) = ([0.0, 0.0, 0.0], [1.2, 0.6, 1.0]);
        let per = Periodicity::new([true, false, false], [[0.0, 0.0, 0.37], [0.0; 3], [0.0; 3]]);
        let size = 0.1;
        let g = CellGrid::with_periodicity(lo, hi, size, false, 2, per).unwrap();
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let pts: Vec<[f64; 3]> = (0..400)
            .map(|_| [rnd() * 1.2, rnd() * 0.6, rnd() * 1.0])
            .collect();
        let keys: Vec<u32> = pts.iter().map(|&q| g.key(g.coords(q)) as u32).collect();
        let mut perm = Vec::new();
        let r = CellRanges::build(&keys, g.count(), 0, &mut perm);
        let sorted: Vec<[f64; 3]> = perm.iter().map(|&k| pts[k as usize]).collect();
        let r2 = (2.0 * size) * (2.0 * size);
        let d2 = |a: [f64; 3], b: [f64; 3]| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>();
        for (i, &qi) in sorted.iter().enumerate() {
            let mut found = Vec::new();
            for_neighbour_rows(&g, &r, g.coords(qi), |rg, sh| {
                for j in rg {
                    let qj = [
                        sorted[j][0] + sh[0],
                        sorted[j][1] + sh[1],
                        sorted[j][2] + sh[2],
                    ];
                    if d2(qi, qj) <= r2 {
                        found.push((j, (sh[0] / 1.2).round() as i32));
                    }
                }
            });
            let mut expect = Vec::new();
            for (j, &qj) in sorted.iter().enumerate() {
                for w in [-1i32, 0, 1] {
                    // Seen through the max end (w = +1): q_j − PeriXinc = (x + L, y, z − inc).
                    let img = [qj[0] + w as f64 * 1.2, qj[1], qj[2] - w as f64 * 0.37];
                    if d2(qi, img) <= r2 {
                        expect.push((j, w));
                    }
                }
            }
            found.sort();
            expect.sort();
            assert_eq!(found, expect, "neighbours of particle {i} at {qi:?}");
        }
    }
}
