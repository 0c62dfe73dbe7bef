//! Acceptance test of the Eulerian variable-resolution solver (docs/vr.md, issue 7): the still
//! water basin of the talk (30 m x 15 m) with the part x ≥ 20 m refined by dpratio 2
//! (xml_cases/StillWaterVR2D_Def.xml at dp 0.5 m: fine 0.25 m, transition 18.59 < x < 20).
//! Same protocol and tolerance as the uniform run (tests/sph_hydrostatic.rs): pressure averaged
//! over 2-6 s at three vertical sections — coarse (x = 7.5), transition (x = 19.3), fine
//! (x = 25) — against rho0 g (H − z); plus no drift across the change of resolution and the
//! fluid mass.
mod common;

use surge::case::{CaseDef, LoadOptions};
use surge::vr::generate::generate_eulerian;
use surge::vr::solver::VrRun;

/// Measured with the band's relaxation (src/vr/relax.rs; release, 2-core VM, 2026-12-25,
/// 132 s for the two tests in parallel): worst pressure error 2.44% / 3.61% / 2.94% of
/// rho0 g H at the coarse / transition / fine sections, rms speed ≤ 0.120 m/s, mean x drift of
/// the band particles 3.30 cm (0.13 fine spacings), fluid mass change −1.68e-3 (an earlier
/// build 2.45% / 3.56% / 2.95%, 3.23 cm; before the relaxation: 2.50% / 1.90% / 2.96%,
/// 2.85 cm, −2.2e-3).
#[test]
#[ignore = "acceptance run, about 2-8 minutes in release on the 2-core VM: cargo test --release --test vr_hydrostatic -- --ignored"]
fn refined_basin_is_hydrostatic() {
    refined_basin(0);
}

/// The same with the kernel-gradient correction of order 1 (docs/vr.md §8; issue 7: "with and
/// without KGC"), the same tolerances. Measured with the band's relaxation (src/vr/relax.rs;
/// the run above, in parallel): worst pressure error 1.24% / 3.05% / 1.64% of rho0 g H, rms
/// speed ≤ 0.179 m/s, band drift 2.15 cm, fluid mass change −1.93e-3 (an earlier build 1.30% /
/// 3.04% / 1.68%, 1.52 cm: builds that only reorder sums move the drift by about a
/// centimetre). Without the relaxation the band drifted 5.43 cm, beyond the 5 cm bound
/// (docs/vr.md §8.3).
#[test]
#[ignore = "acceptance run, about 3 minutes in release on the 2-core VM: cargo test --release --test vr_hydrostatic -- --ignored"]
fn refined_basin_with_kgc1_is_hydrostatic() {
    refined_basin(1);
}

#[allow(clippy::needless_range_loop)]
fn refined_basin(kgc: i32) {
    let def =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("xml_cases/StillWaterVR2D_Def.xml");
    let mut case = CaseDef::load(&def, &LoadOptions { dp: Some(0.5) }).unwrap();
    case.parameters.kgc = kgc;
    let v = generate_eulerian(&case).unwrap();
    let mut sim = VrRun::new(&case, &v).unwrap();
    let (rho0, gz, depth) = (1000.0f64, 9.81f64, 15.0f64);
    let (pos0, gen_mass, mass0, npb) = common::vr_start_by_idp(&sim, &v.mass);
    let nf = pos0.len() - npb;
    eprintln!("{} particles ({nf} fluid)", pos0.len());
    let sections = [7.5, 19.3, 25.0];
    let heights = [2.0, 5.0, 8.0, 11.0, 14.0];
    let mut sum = [[0.0f64; 5]; 3];
    let mut samples = 0;
    let mut vrms_max = 0.0f64;
    let mut t = 2.0;
    while t <= 6.0 + 1e-9 {
        while sim.state().time < t {
            sim.advance().unwrap();
        }
        for (ix, &x) in sections.iter().enumerate() {
            for (iz, &z) in heights.iter().enumerate() {
                sum[ix][iz] += common::vr_pressure_at(&sim, x, z);
            }
        }
        vrms_max = vrms_max.max(common::vr_rms_speed(&sim));
        samples += 1;
        t += 0.05;
    }
    let mut worst = [0.0f64; 3];
    for (ix, &x) in sections.iter().enumerate() {
        for (iz, &z) in heights.iter().enumerate() {
            let mean = sum[ix][iz] / samples as f64;
            let exact = rho0 * gz * (depth - z);
            let err = (mean - exact).abs() / (rho0 * gz * depth);
            eprintln!("x={x} z={z}: p {mean:.0} Pa, rho0 g (H-z) {exact:.0} Pa, error {err:.4}");
            worst[ix] = worst[ix].max(err);
        }
    }
    let s = sim.state();
    // Drift: mean horizontal displacement of the particles that started in or next to the band
    // (17.5 < x < 21), and the largest displacement of any fluid particle.
    let (mut dsum, mut nband, mut dmax) = (0.0f64, 0usize, 0.0f64);
    for i in s.npb..s.pos.len() {
        let id = s.idp[i] as usize;
        let d = [0, 2].map(|a| s.pos[i][a] - pos0[id][a]);
        dmax = dmax.max((d[0] * d[0] + d[1] * d[1]).sqrt());
        if (17.5..21.0).contains(&pos0[id][0]) {
            dsum += d[0];
            nband += 1;
        }
    }
    let drift = dsum / nband as f64;
    let mass1: f64 = s.mass[s.npb..].iter().map(|&m| m as f64).sum();
    let dm = (mass1 - mass0) / mass0;
    eprintln!(
        "kgc {kgc}: worst error coarse/transition/fine {:.4}/{:.4}/{:.4} of rho0 g H; rms speed max {vrms_max:.4} m/s; band drift {drift:.4} m ({nband} particles), max displacement {dmax:.4} m; fluid mass change {dm:.2e}",
        worst[0], worst[1], worst[2]
    );
    // The uniform run's tolerance (tests/sph_hydrostatic.rs: 4% of the bottom pressure, DBC
    // over-pressure plus the finite averaging window of the acoustic oscillation), at each of
    // the three sections.
    for (k, w) in worst.iter().enumerate() {
        assert!(
            *w < 0.04,
            "section {}: pressure error {w:.4} of rho0 g H",
            sections[k]
        );
    }
    assert!(
        vrms_max < 0.05 * (gz * depth).sqrt(),
        "spurious rms speed {vrms_max}"
    );
    // No drift across the change of resolution: the band particles' mean x displacement stays
    // below a fifth of the fine spacing (0.05 m; measured 0.0285 m, which includes the initial
    // settling of the calibrated band). A systematic force across the band (e.g. the grad-h
    // term with the wrong sign, or left out) acts for 6 s and moves them by far more.
    assert!(drift.abs() < 0.05, "band drift {drift} m");
    // Mass: in the Eulerian scheme the fluid mass changes only through particles moving
    // through the map, dM = Σ_i c_i ∇m·Δx_i. Bound it by the first-order estimate from the
    // actual displacements, Σ_i c_i |∇m(x̄_i)| |Δx_i| (x̄ = midpoint), times 2 for the variation
    // of ∇m along the path.
    let mut bound = 0.0f64;
    for i in s.npb..s.pos.len() {
        let id = s.idp[i] as usize;
        let mid = [0, 1, 2].map(|a| 0.5 * (s.pos[i][a] + pos0[id][a]));
        let r = v.map.at(mid);
        let c = gen_mass[id] as f64 / v.map.at(pos0[id]).mass;
        let gm: f64 = r.grad_ln_dp.iter().map(|g| g * g).sum::<f64>().sqrt() * 2.0 * r.mass;
        let d = ((s.pos[i][0] - pos0[id][0]).powi(2) + (s.pos[i][2] - pos0[id][2]).powi(2)).sqrt();
        bound += c * gm * d;
    }
    let bound = 2.0 * bound / mass0;
    eprintln!("fluid mass change {dm:.2e}, displacement bound {bound:.2e}");
    assert!(
        dm.abs() <= bound + 1e-6,
        "fluid mass changed by {dm:.2e} > bound {bound:.2e}"
    );
}
