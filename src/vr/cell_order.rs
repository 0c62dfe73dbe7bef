//! The fluid kept in cell order (docs/vr.md §3.5), as the uniform solver keeps its particles
//! (`sph::sim`'s `divide`): once per step, before the first force evaluation, the fluid range
//! `npb..np` is sorted by the key of its cell (x fastest) with a stable counting sort, and
//! every per-particle array of the run is permuted alike. The pair loop then walks the
//! particles in space order, so that a particle's neighbours are close in memory and
//! consecutive particles share most of them in cache: the lanes' gather
//! (`vr::lanes::Lanes::gather`), which reads the neighbours' state at random places
//! otherwise, was about half of a VR run.
//!
//! Only the fluid moves between places. The boundary particles keep theirs: the motion
//! driver, the mDBC ghost vectors and the KGC slip flags are indexed by them, and fixed walls
//! do not move (a moving body's particles stay together, in generation order).
//!
//! Nothing physical depends on the order, but the sums of a particle over its pairs are taken
//! in the neighbours' order, so a sorted run differs from an unsorted one at rounding level.
//! The sort is deterministic (stable, from the previous order), so a run and its restart from
//! a Part file (written in the solver's order) stay the same sequence of operations.
use super::solver::VrSim;
use crate::kgc::correction::Correction;
use crate::sph::cells::{CellGrid, CellRanges};
use crate::sph::particles::{Scratch, apply};
use crate::sph::physics::Ddt;

/// The reusable buffers of the sort.
#[derive(Debug, Default)]
pub(super) struct SortBuffers {
    keys: Vec<u32>,
    perm: Vec<u32>,
    scratch: Scratch,
    f32s: Vec<f32>,
    f32x3: Vec<[f32; 3]>,
    pairs: Vec<(f32, f32)>,
    coeffs: Vec<crate::kgc::gradient::Coeffs32>,
}

impl<D: Ddt, C: Correction> VrSim<D, C> {
    /// Sorts the fluid by cell (cells of the pair loop's size, h_min, at least h_max/4, over
    /// the fluid's bounding box) and permutes every per-particle array with it.
    pub(super) fn sort_fluid(&mut self) {
        let npb = self.p.npb;
        let np = self.p.len();
        if np - npb < 2 {
            return;
        }
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for q in &self.p.pos[npb..] {
            for a in 0..3 {
                lo[a] = lo[a].min(q[a]);
                hi[a] = hi[a].max(q[a]);
            }
        }
        let cell = self.map.h_min().max(0.25 * self.map.h_max());
        let grid = CellGrid::new(lo, hi, cell, self.phys.two_d, 1);
        let b = &mut self.sort;
        b.keys.clear();
        b.keys.extend(
            self.p.pos[npb..]
                .iter()
                .map(|&q| grid.key(grid.coords(q)) as u32),
        );
        CellRanges::build(&b.keys, grid.count(), npb, &mut b.perm);
        let perm = &b.perm;
        // Already in order (a still basin after its first step): nothing to move.
        if perm.iter().enumerate().all(|(k, &p)| p as usize == k) {
            return;
        }
        self.p.permute(npb, perm, &mut b.scratch);
        apply(&mut self.mass, npb, perm, &mut b.f32s);
        apply(&mut self.h, npb, perm, &mut b.f32s);
        apply(&mut self.coef, npb, perm, &mut b.f32s);
        apply(&mut self.grad_h, npb, perm, &mut b.f32x3);
        apply(&mut self.grad_m, npb, perm, &mut b.f32x3);
        if let Some(rx) = self.relax.as_mut() {
            apply(&mut rx.rate, npb, perm, &mut b.pairs);
            apply(&mut rx.stage_mass, npb, perm, &mut b.f32s);
            apply(&mut rx.stage_h, npb, perm, &mut b.f32s);
        }
        if self.kgc_lag.len() == np {
            apply(&mut self.kgc_lag, npb, perm, &mut b.coeffs);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::VrSim;
    use crate::case::{CaseDef, LoadOptions};
    use crate::kgc::correction::Correction;
    use crate::sph::physics::Ddt;
    use crate::vr::generate::generate_eulerian;
    use crate::vr::solver::{VrRun, each};
    use std::collections::HashMap;

    /// Everything the sort must carry of particle i (the KGC coefficients and the relaxation's
    /// stages included).
    type Row = (
        [f64; 3],
        [f64; 3],
        [f32; 3],
        [f32; 3],
        [f32; 4],
        [[f32; 3]; 2],
        [f32; 3],
        (f32, f32),
        [[f32; 3]; 2],
    );

    fn row<D: Ddt, C: Correction>(s: &VrSim<D, C>, i: usize) -> Row {
        let rx = s.relax.as_ref().expect("relaxed scheme");
        let k = s.kgc_lag[i];
        (
            s.p.pos[i],
            s.p.pos_m1[i],
            s.p.vel[i],
            s.p.vel_m1[i],
            [s.p.rhop[i], s.p.rhop_m1[i], s.mass[i], s.h[i]],
            [s.grad_h[i], s.grad_m[i]],
            [s.coef[i], rx.stage_mass[i], rx.stage_h[i]],
            rx.rate[i],
            [k.a, k.n],
        )
    }

    fn check<D: Ddt, C: Correction>(s: &mut VrSim<D, C>) {
        for _ in 0..3 {
            s.advance().unwrap();
        }
        let npb = s.p.npb;
        // The fluid mirrored in x (x -> 30 - x) is in reverse order along every row of cells.
        for i in npb..s.p.len() {
            s.p.pos[i][0] = 30.0 - s.p.pos[i][0];
        }
        assert_eq!(s.kgc_lag.len(), s.p.len(), "KGC 1 carries its coefficients");
        let before: HashMap<u32, Row> = (0..s.p.len()).map(|i| (s.p.idp[i], row(s, i))).collect();
        let ids = s.p.idp.clone();
        s.sort_fluid();
        assert_eq!(&s.p.idp[..npb], &ids[..npb], "boundaries keep their places");
        for i in 0..s.p.len() {
            let id = s.p.idp[i];
            assert_eq!(before[&id], row(s, i), "idp {id}");
        }
        let moved = (npb..s.p.len()).filter(|&i| s.p.idp[i] != ids[i]).count();
        assert!(moved > 0, "the mirror must have moved particles between places");
        // Cell order of a 2D grid (x fastest): (z cell, x cell) non-decreasing.
        let cell = s.map.h_min().max(0.25 * s.map.h_max());
        let fluid = &s.p.pos[npb..];
        let lo = [0, 2].map(|a| fluid.iter().map(|p| p[a]).fold(f64::INFINITY, f64::min));
        let key = |q: &[f64; 3]| {
            (
                ((q[2] - lo[1]) / cell).floor() as i64,
                ((q[0] - lo[0]) / cell).floor() as i64,
            )
        };
        assert!(
            fluid.windows(2).all(|w| key(&w[0]) <= key(&w[1])),
            "fluid in cell order"
        );
    }

    /// After the sort every particle (by Idp) has the state it had before, all its arrays
    /// together, the boundaries have not moved, and the fluid is in cell order. The refined
    /// basin after three steps with KGC 1 (carried coefficients) and the relaxed scheme (its
    /// stage arrays), mirrored so that the sort has work to do.
    #[test]
    fn sort_moves_every_array_with_its_particle() {
        let def = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("xml_cases/StillWaterVR2D_Def.xml");
        let mut case = CaseDef::load(&def, &LoadOptions { dp: Some(2.0) }).unwrap();
        case.parameters.kgc = 1;
        case.parameters.vr_relax_time = 1.0;
        let v = generate_eulerian(&case).unwrap();
        let mut run = VrRun::new(&case, &v).unwrap();
        each!(&mut run, s => check(s));
    }
}
