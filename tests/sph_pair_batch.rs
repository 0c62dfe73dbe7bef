//! The batched pair loop (src/sph/pair_batch.rs) against the scalar one on the same particle
//! state: the official dam breaks (3D cubic + tensile, artificial viscosity, Fourtakas DDT as
//! the case sets them; 2D with Wendland and the other viscosity and DDT variants) after a few
//! steps, so that velocities and density differences are non-zero. The same for the corrected
//! solver (`-kgc:1|2`, src/sph/kgc_batch.rs against src/sph/kgc_pass.rs).
mod common;
use surge::case::{CaseDef, LoadOptions};
use surge::generator::generate;
use surge::sph::config::{KernelKind, RunConfig, ViscoKind};
use surge::sph::interaction::{Forces, PairPath};
use surge::sph::{Stepper, build, setup};

/// The official case `file` at `dp` with `tweak` applied to its run options, advanced `steps`
/// steps.
fn advanced(file: &str, dp: f64, steps: usize, tweak: impl Fn(&mut RunConfig)) -> Box<dyn Stepper> {
    advanced_with(file, dp, steps, tweak).0
}

/// [`advanced`], with a function that builds another solver (run options changed by its
/// argument) on the state the first one reached.
#[allow(clippy::type_complexity)]
fn advanced_with(
    file: &str,
    dp: f64,
    steps: usize,
    tweak: impl Fn(&mut RunConfig),
) -> (
    Box<dyn Stepper>,
    Box<dyn Fn(&dyn Stepper, u8) -> Box<dyn Stepper>>,
) {
    let def = common::shared().join("dsph_cases/01_DamBreak").join(file);
    let case = CaseDef::load(&def, &LoadOptions { dp: Some(dp) }).unwrap();
    let g = generate(&case).unwrap();
    let phys = setup::physical(&g);
    let mut cfg = RunConfig::from_parameters(&case.parameters, g.constants.cflnumber).unwrap();
    tweak(&mut cfg);
    let map = setup::default_map(&g, phys.h, &case.parameters.simulation_domain, cfg.periodic);
    let mut sim = build(cfg.clone(), phys, setup::particles(&g), map, 0.0).unwrap();
    for _ in 0..steps {
        sim.advance().unwrap();
    }
    let rebuild = move |s: &dyn Stepper, kgc: u8| {
        let mut c = cfg.clone();
        c.kgc = kgc;
        build(c, phys, s.particles().clone(), map, s.time()).unwrap()
    };
    (sim, Box::new(rebuild))
}

fn forces(sim: &mut dyn Stepper, path: PairPath) -> Forces {
    sim.forces_on(path).unwrap().clone()
}

/// Largest |x| of a field.
fn max_abs(v: impl Iterator<Item = f32>) -> f32 {
    v.fold(0.0f32, |m, x| m.max(x.abs()))
}

/// Compares the batched forms with the scalar loop on the state of `sim`; returns the largest
/// errors of ace and ar relative to the largest value of each field.
fn compare(name: &str, sim: &mut dyn Stepper) -> (f32, f32) {
    let s = forces(sim, PairPath::Scalar);
    let b = forces(sim, PairPath::BatchBaseline);
    let a = forces(sim, PairPath::Auto);
    let n = s.ace.len();
    assert!(n > 1000 && b.ace.len() == n && a.ace.len() == n);
    // The baseline (SSE2) and the AVX2 builds run the same f32 operations in the same order
    // (Rust never contracts a·b + c into an FMA): identical bits.
    for i in 0..n {
        assert_eq!(
            b.ace[i].map(f32::to_bits),
            a.ace[i].map(f32::to_bits),
            "{name} ace {i}"
        );
        assert_eq!(b.ar[i].to_bits(), a.ar[i].to_bits(), "{name} ar {i}");
        assert_eq!(
            b.visc_dt[i].to_bits(),
            a.visc_dt[i].to_bits(),
            "{name} vd {i}"
        );
    }
    // Each pair term of the lanes is bitwise the scalar one, so the dt term (a max, which
    // does not depend on the order) is identical.
    for i in 0..n {
        assert_eq!(s.visc_dt[i], b.visc_dt[i], "{name} visc_dt of particle {i}");
    }
    assert!(
        max_abs(s.visc_dt.iter().copied()) > 0.0,
        "{name}: no motion yet"
    );
    // ace and ar differ only by the summation order of the ~30-120 terms of a particle: the
    // f32 rounding of a sum of n terms is bounded by n·ε·Σ|term| (ε = 6e-8), and the terms of
    // a particle are at most of the order of the largest value of the field (a wall-adjacent
    // particle's pressure terms), so 2e-5 of the field's largest value covers n ≤ 300 with a
    // margin; a wrong or missing term (tensile, viscosity, DDT, a boundary row) is of the
    // order of the term itself, at least 1e-3 of it.
    let ace_scale = max_abs(s.ace.iter().flat_map(|a| a.iter().copied()));
    let ar_scale = max_abs(s.ar.iter().copied());
    let (mut e_ace, mut e_ar) = (0.0f32, 0.0f32);
    for i in 0..n {
        for k in 0..3 {
            e_ace = e_ace.max((s.ace[i][k] - b.ace[i][k]).abs() / ace_scale);
        }
        e_ar = e_ar.max((s.ar[i] - b.ar[i]).abs() / ar_scale);
    }
    eprintln!(
        "{name}: {n} particles, max |Δace|/max|ace| = {e_ace:.2e}, max |Δar|/max|ar| = {e_ar:.2e}"
    );
    assert!(
        e_ace < 2e-5,
        "{name}: ace differs by {e_ace:e} of its largest value"
    );
    assert!(
        e_ar < 2e-5,
        "{name}: ar differs by {e_ar:e} of its largest value"
    );
    (e_ace, e_ar)
}

#[test]
fn batched_lanes_match_the_scalar_loop_on_the_3d_dam_break() {
    // Cubic kernel + tensile correction, artificial viscosity 0.1, DDT 2 (the benchmark case).
    let mut sim = advanced("CaseDambreak_Def.xml", 0.04, 10, |_| {});
    compare("3D cubic artificial DDT2", &mut *sim);
}

#[test]
fn batched_lanes_match_the_scalar_loop_in_2d_variants() {
    // Wendland + artificial viscosity + DDT 2 (the case's own options).
    let mut sim = advanced("CaseDambreakVal2D_Def.xml", 0.02, 20, |_| {});
    compare("2D Wendland artificial DDT2", &mut *sim);
    // Cubic + laminar viscosity + Molteni.
    let mut sim = advanced("CaseDambreakVal2D_Def.xml", 0.02, 20, |c| {
        c.kernel = KernelKind::Cubic;
        c.visco_kind = ViscoKind::Laminar;
        c.visco = 1e-4;
        c.ddt = 1;
    });
    compare("2D cubic laminar DDT1", &mut *sim);
    // Wendland + artificial viscosity + DDT 3, and no DDT.
    for ddt in [3, 0] {
        let mut sim = advanced("CaseDambreakVal2D_Def.xml", 0.02, 20, |c| c.ddt = ddt);
        compare(&format!("2D Wendland artificial DDT{ddt}"), &mut *sim);
    }
}

/// The batched corrected particle (src/sph/kgc_batch.rs) against the scalar corrected path
/// (src/sph/kgc_pass.rs) with `compare`'s tolerance, and that tolerance against the size of
/// the correction itself: the uncorrected forces at the same state (matched by Idp) differ from
/// the corrected ones by more than 100 times the tolerance, so a missing or wrong corrected
/// term could not pass. Why `compare`'s 2e-5 also holds here: the corrected terms are the
/// same pair values summed in another order (lanes, and factored as ñ∘Σ c ∇W + ã Σ c W,
/// src/sph/kgc_batch.rs), whose rounding `compare` bounds; the coefficients come from moment
/// sums that differ by the same rounding (relative ~n ε = 1e-5 of Σ|term| at worst), and the
/// coefficients are continuous functions of the moments with bounded slopes where they act
/// (ñ ≤ 2 and the limiter ramps' slopes below 10, docs/kgc.md §8.1-8.2), so they pass it on
/// without amplification beyond a factor of order 10 at the ramps, where it is still below
/// 1e-5 of the field's scale (measured: at most a few 1e-7, printed).
fn compare_corrected(
    name: &str,
    file: &str,
    dp: f64,
    steps: usize,
    tweak: impl Fn(&mut RunConfig),
) {
    for kgc in [1u8, 2] {
        let (mut sim, rebuild) = advanced_with(file, dp, steps, |c| {
            tweak(c);
            c.kgc = kgc;
        });
        let name = format!("{name} KGC {kgc}");
        compare(&name, &mut *sim);
        carried_match_exact(&name, &mut *sim);
        let corrected = forces(&mut *sim, PairPath::Scalar);
        let mut plain = rebuild(&*sim, 0);
        let uncorrected = forces(&mut *plain, PairPath::Scalar);
        let at: std::collections::HashMap<u32, usize> = plain
            .particles()
            .idp
            .iter()
            .enumerate()
            .map(|(k, &id)| (id, k))
            .collect();
        let scale = max_abs(corrected.ace.iter().flat_map(|a| a.iter().copied()));
        let mut d = 0.0f32;
        for (k, id) in sim.particles().idp.iter().enumerate() {
            for (c, u) in corrected.ace[k].iter().zip(uncorrected.ace[at[id]]) {
                d = d.max((c - u).abs() / scale);
            }
        }
        eprintln!("{name}: max |ace(KGC) - ace(uncorrected)|/max|ace| = {d:.2e}");
        assert!(d > 2e-3, "{name}: the correction changes ace by only {d:e}");
    }
}

#[test]
fn batched_corrected_lanes_match_the_scalar_corrected_path_in_3d() {
    // The case's cubic kernel (+ tensile term), artificial viscosity, DDT 2; and Wendland.
    compare_corrected(
        "3D cubic artificial DDT2",
        "CaseDambreak_Def.xml",
        0.04,
        10,
        |_| {},
    );
    compare_corrected(
        "3D Wendland artificial DDT2",
        "CaseDambreak_Def.xml",
        0.04,
        10,
        |c| c.kernel = KernelKind::Wendland,
    );
}

#[test]
fn batched_corrected_lanes_match_the_scalar_corrected_path_in_2d() {
    // The case's Wendland kernel, artificial viscosity, DDT 2; and cubic, laminar, no DDT.
    compare_corrected(
        "2D Wendland artificial DDT2",
        "CaseDambreakVal2D_Def.xml",
        0.02,
        20,
        |_| {},
    );
    compare_corrected(
        "2D cubic laminar DDT0",
        "CaseDambreakVal2D_Def.xml",
        0.02,
        20,
        |c| {
            c.kernel = KernelKind::Cubic;
            c.visco_kind = ViscoKind::Laminar;
            c.visco = 1e-4;
            c.ddt = 0;
        },
    );
}

/// The coefficients the force loop hands on (docs/kgc.md §8.3) are those of the state it saw:
/// after an evaluation with the pre-pass (`forces_on`), a second one at the same state that
/// uses the carried coefficients (`forces_carried_on`, as `advance` does) gives the same
/// forces, bit for bit, in each form of the loop. The force loop's moment sums are the
/// pre-pass's (same pairs, same operations in the same order), so nothing but a wrong
/// hand-over (a particle's coefficients given to another, a stale or missing entry) could
/// change a bit; the correction moves ace by more than 2e-3 of its scale (`compare_corrected`).
fn carried_match_exact(name: &str, sim: &mut dyn Stepper) {
    for path in [PairPath::Scalar, PairPath::BatchBaseline, PairPath::Auto] {
        let exact = forces(sim, path);
        let carried = sim.forces_carried_on(path).unwrap().clone();
        assert_eq!(exact.ace.len(), carried.ace.len());
        for i in 0..exact.ace.len() {
            assert_eq!(
                exact.ace[i].map(f32::to_bits),
                carried.ace[i].map(f32::to_bits),
                "{name} {path:?}: ace of particle {i}"
            );
            assert_eq!(
                exact.ar[i].to_bits(),
                carried.ar[i].to_bits(),
                "{name} {path:?}: ar of particle {i}"
            );
        }
    }
}
