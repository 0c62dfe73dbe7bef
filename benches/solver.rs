//! Solver speed: particle-steps per second and pair interactions per second on the official
//! dam breaks (`cargo bench --bench solver`; set SURGE_BENCH_STEPS to change the step count and
//! SURGE_BENCH_CASE to a label substring, e.g. `native`, to run one case).
//! Reference: the real DualSPHysics 5.4 CPU build on the idle 2-core VM of 2026-12-17 did 1.23
//! steps/s on the native CaseDambreak (171,496 particles, cubic, Verlet, artificial viscosity
//! 0.1, DDT 2; first 116 steps, `-ompthreads:2`), where `surge run` did 3.53 with the batched
//! pair loop (2.9x; 1.94 before it). Compare on one machine only.
use std::path::PathBuf;
use std::time::Instant;
use surge::case::{CaseDef, LoadOptions};
use surge::generator::generate;
use surge::sph::config::RunConfig;
use surge::sph::{build, setup};

fn bench(label: &str, def: &str, dp: Option<f64>, steps: u64) {
    // SURGE_BENCH_CASE=<substring> runs only the cases whose label contains it.
    if let Ok(only) = std::env::var("SURGE_BENCH_CASE")
        && !label.contains(&only)
    {
        return;
    }
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/dsph_cases")
        .join(def);
    let case = CaseDef::load(&path, &LoadOptions { dp }).expect("case");
    let g = generate(&case).expect("generate");
    let phys = setup::physical(&g);
    let cfg = RunConfig::from_parameters(&case.parameters, g.constants.cflnumber).expect("cfg");
    let map = setup::default_map(&g, phys.h, &case.parameters.simulation_domain, cfg.periodic);
    let mut sim = build(cfg, phys, setup::particles(&g), map, 0.0).expect("build");
    let pairs = sim.pair_count();
    // Warm-up, then the timed steps.
    for _ in 0..3 {
        sim.advance().expect("step");
    }
    let t = Instant::now();
    for _ in 0..steps {
        sim.advance().expect("step");
    }
    let s = t.elapsed().as_secs_f64();
    let np = sim.particles().len() as f64;
    let mem =
        np * (8.0 * 3.0 * 2.0 + 4.0 * 3.0 * 2.0 + 4.0 * 2.0 + 4.0 + 1.0 + 4.0 * 3.0 + 4.0 * 6.0);
    println!(
        "{label}: {np} particles, {steps} steps in {s:.2} s: {:.2} steps/s, {:.3e} particle-steps/s, {:.3e} pairs/s ({} pairs/eval), ~{:.0} B/particle",
        steps as f64 / s,
        np * steps as f64 / s,
        pairs as f64 * steps as f64 / s,
        pairs,
        mem / np
    );
}

fn main() {
    let steps: u64 = std::env::var("SURGE_BENCH_STEPS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20);
    bench(
        "CaseDambreakVal2D dp 0.01",
        "01_DamBreak/CaseDambreakVal2D_Def.xml",
        None,
        steps * 5,
    );
    bench(
        "CaseDambreak 3D dp 0.02",
        "01_DamBreak/CaseDambreak_Def.xml",
        Some(0.02),
        steps * 5,
    );
    bench(
        "CaseDambreak 3D native dp 0.0085",
        "01_DamBreak/CaseDambreak_Def.xml",
        None,
        steps,
    );
}
