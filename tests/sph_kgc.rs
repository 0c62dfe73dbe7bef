//! The kernel-gradient correction in the solver (docs/kgc.md, `KernelGradientCorrection` /
//! `-kgc`): plane Poiseuille flow against the Morris et al. (1997) series with and without it,
//! the 2D dam break with it (stability, front against the experiment) at a coarse dp, and the
//! `-kgc` option end to end (Run.out states what is active), still water and an isolated
//! particle with it.
mod common;
use std::path::Path;
use surge::case::{CaseDef, LoadOptions};
use surge::compat::measures::{self, HydroParams, PressureAverage};
use surge::generator::generate;
use surge::sph::config::RunConfig;
use surge::sph::sim::{OUT_POS, OUT_RHO, Physical};
use surge::sph::{Stepper, build, setup};

fn sim(def: &Path, dp: Option<f64>, kgc: i32) -> Box<dyn Stepper> {
    sim_phys(def, dp, kgc).0
}

fn sim_phys(def: &Path, dp: Option<f64>, kgc: i32) -> (Box<dyn Stepper>, Physical) {
    let mut case = CaseDef::load(def, &LoadOptions { dp }).unwrap();
    case.parameters.kgc = kgc;
    let g = generate(&case).unwrap();
    let phys = setup::physical(&g);
    let cfg = RunConfig::from_parameters(&case.parameters, g.constants.cflnumber).unwrap();
    assert_eq!(cfg.kgc, kgc as u8);
    let map = setup::default_map(&g, phys.h, &case.parameters.simulation_domain, cfg.periodic);
    (
        build(cfg, phys, setup::particles(&g), map, 0.0).unwrap(),
        phys,
    )
}

/// Worst |u − u_series|/u_max over the rows at the three tabulated times.
fn poiseuille_errors(kgc: i32) -> [f64; 3] {
    let table = std::fs::read_to_string(
        common::shared().join("validation/morris1997_poiseuille_series.csv"),
    )
    .unwrap();
    let rows: Vec<Vec<f64>> = table
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("y_m"))
        .map(|l| l.split(',').map(|v| v.trim().parse().unwrap()).collect())
        .collect();
    let def = Path::new(env!("CARGO_MANIFEST_DIR")).join("xml_cases/Poiseuille2D_Def.xml");
    let mut s = sim(&def, None, kgc);
    let u_max = 2.5e-5;
    let mut out = [0.0; 3];
    for (k, (col, t)) in [(1usize, 0.0225f64), (2, 0.045), (3, 0.1125)]
        .into_iter()
        .enumerate()
    {
        while s.time() < t {
            s.advance().unwrap();
        }
        let p = s.particles();
        assert_eq!(p.nfluid(), 380);
        for row in &rows {
            let (z, exact) = (row[0], row[col]);
            let us: Vec<f64> = (p.npb..p.len())
                .filter(|&i| (p.pos[i][2] - z).abs() < 1e-5)
                .map(|i| p.vel[i][0] as f64)
                .collect();
            if !us.is_empty() {
                let u = us.iter().sum::<f64>() / us.len() as f64;
                out[k] = f64::max(out[k], (u - exact).abs() / u_max);
            }
        }
    }
    out
}

#[test]
fn poiseuille_with_kgc_follows_the_series_solution() {
    let e0 = poiseuille_errors(0);
    let e1 = poiseuille_errors(1);
    let e2 = poiseuille_errors(2);
    eprintln!("Poiseuille worst |u - u_series|/u_max at t = 0.0225, 0.045, 0.1125 s:");
    eprintln!("  uncorrected {e0:.4?}\n  kgc 1       {e1:.4?}\n  kgc 2       {e2:.4?}");
    for (k, e) in [(1, e1), (2, e2)] {
        for (t, v) in e.iter().enumerate() {
            // The same 3% of u_max as the uncorrected test (tests/sph_poiseuille.rs): the
            // correction acts on pressure and continuity only, the viscous operator is the
            // same, and the lattice here is regular, so the profile must stay as accurate.
            assert!(*v < 0.03, "kgc {k}, time {t}: {v}");
            // Not a no-op in disguise: the pressure field is corrected, not the profile's
            // accuracy destroyed (within 1% of u_max of the uncorrected error).
            assert!(
                (*v - e0[t]).abs() < 0.01,
                "kgc {k} vs off, time {t}: {v} vs {}",
                e0[t]
            );
        }
    }
}

/// Largest |v| and the density range of the fluid.
fn fluid_extremes(p: &surge::sph::particles::Particles) -> (f32, f32, f32) {
    let fl = p.npb..p.len();
    let v_max = fl
        .clone()
        .map(|i| p.vel[i].iter().map(|v| v * v).sum::<f32>().sqrt())
        .fold(0.0f32, f32::max);
    let rho_min = fl.clone().map(|i| p.rhop[i]).fold(f32::MAX, f32::min);
    let rho_max = fl.map(|i| p.rhop[i]).fold(0.0f32, f32::max);
    (v_max, rho_min, rho_max)
}

fn dam_break(orders: &[i32]) {
    let def = common::shared().join("dsph_cases/01_DamBreak/CaseDambreakVal2D_Def.xml");
    // Experimental tip positions (x/L, L = 1 m) up to 0.7 s: the 14 points over which
    // DualSPHysics itself is 0.229 L rms off (tests/sph_dambreak.rs).
    let exp = measures::read_table2(
        &common::shared().join("validation/dualsphysics_dambreak2d_tip_position.csv"),
        0.71,
    )
    .unwrap();
    assert_eq!(exp.len(), 14);
    let t_end = 1.5;
    let mut rms = [0.0; 3];
    let mut results = Vec::new();
    for &kgc in orders {
        // dp 0.04: 4x coarser than the official case (1250 fluid particles), to keep the test
        // short. Up to 1.5 s the front hits the far wall (0.75 s), climbs it and the wave
        // overturns back onto the flow: the violent part of the case.
        let mut s = sim(&def, Some(0.04), kgc);
        let nf0 = s.particles().nfluid();
        let mut track = Vec::new();
        let mut lost_07 = 0;
        let (mut v_max, mut rho_lo, mut rho_hi) = (0.0f32, f32::MAX, 0.0f32);
        while s.time() < t_end {
            s.advance()
                .unwrap_or_else(|e| panic!("kgc {kgc} at t={}: {e}", s.time()));
            let p = s.particles();
            if s.time() <= 0.75 {
                track.push((s.time(), measures::front_x(&p.pos[p.npb..])));
                lost_07 = nf0 - p.nfluid();
            }
            if s.step().is_multiple_of(20) {
                let (v, lo, hi) = fluid_extremes(p);
                v_max = v_max.max(v);
                rho_lo = rho_lo.min(lo);
                rho_hi = rho_hi.max(hi);
            }
        }
        let p = s.particles();
        rms[kgc as usize] = measures::rms_against(&track, &exp);
        let out = s.nout_total();
        eprintln!(
            "kgc {kgc}: t={t_end} s in {} steps, {} of {nf0} fluid left (out by position {}, by density {}; {} by 0.7 s), rho in [{rho_lo:.1}, {rho_hi:.1}], max |v| {v_max:.2} m/s, rms front error to 0.7 s {:.4} L",
            s.step(),
            p.nfluid(),
            out[OUT_POS as usize],
            out[OUT_RHO as usize],
            lost_07,
            rms[kgc as usize]
        );
        results.push((kgc, v_max, rho_lo, rho_hi, lost_07, nf0 - p.nfluid(), nf0));
    }
    for (kgc, v_max, rho_lo, rho_hi, lost_07, lost, nf0) in results {
        // A blow-up (the unlimited correction: 16 m/s within 0.03 s, 4 of 1250 fluid particles
        // left at 1 s, the run stopped by the dt check soon after; KGC 2: 70 m/s) shows as
        // speeds of tens of m/s and most of the fluid excluded. The uncorrected run at this dp
        // peaks at 11.2 m/s (the run-up jet at the far wall, 0.75 s). With KGC 1 the peak is
        // one splash particle after the impact and depends on rounding: below 15 m/s with the
        // p_i terms summed per pair, 16.8 m/s with the same coefficients and those terms
        // summed once per particle (docs/kgc.md §8). 25 m/s separates a splash from a
        // blow-up with that margin.
        assert!(v_max < 25.0, "kgc {kgc}: max speed {v_max}");
        // Until the impact on the far wall (0.7 s) the flow is a gravity current on a floor:
        // at most 1% of the fluid may be excluded (the uncorrected run loses none).
        assert!(
            lost_07 * 100 <= nf0,
            "kgc {kgc}: {lost_07} of {nf0} excluded by 0.7 s"
        );
        // After the impact the corrected solver excludes particles by density (RhopOut
        // 700/1300) where fluid is driven into the DBC wall during the run-up and the
        // overturning (docs/kgc.md §10; the uncorrected run loses 9, by position): 5% bounds
        // the measured 2.4% (kgc 1) and 4.0% (kgc 2) with the coefficients carried from the
        // previous evaluation (docs/kgc.md §8.3; 1.4% and 3.9% with those of the same
        // evaluation, 3.1% and 8.9% with the symmetric form used before, 4.3% with the
        // difference form before that) and catches a failing
        // limiter (90% lost).
        assert!(
            lost * 20 <= nf0,
            "kgc {kgc}: {lost} of {nf0} excluded by {t_end} s"
        );
        eprintln!("kgc {kgc}: density range [{rho_lo}, {rho_hi}] (excluded beyond 700/1300)");
        // DualSPHysics at its official resolution is 0.229 L rms off this experiment over
        // these points (no wall friction, instantaneous release): the same bound applies.
        assert!(
            rms[kgc as usize] < 0.229,
            "kgc {kgc}: rms front error {}",
            rms[kgc as usize]
        );
    }
}

#[test]
fn dam_break_with_kgc1_stays_stable_and_tracks_the_experiment() {
    dam_break(&[1]);
}

/// With the conservative pressure term (docs/kgc.md §8) KGC 2 passes the same bounds;
/// measured with the carried coefficients (docs/kgc.md §8.3): max |v| 13.5 m/s, none excluded
/// by 0.7 s and 50 (4.0%) by 1.5 s, rms front error 0.170 L (with the coefficients of the same
/// evaluation 21.6 m/s, 0 and 49, 0.171 L; with the previous symmetric form: 17.1 m/s, 14 and
/// 111, 0.182 L).
#[test]
fn dam_break_with_kgc2_stays_stable_and_tracks_the_experiment() {
    dam_break(&[2]);
}

/// Still water (the basin of tests/sph_hydrostatic.rs, dp 0.5 m) with and without the
/// correction: the time-averaged pressure at the same 15 probes against ρ0 g (H − z).
fn hydrostatic_error(kgc: i32) -> (f64, f64) {
    let def = Path::new(env!("CARGO_MANIFEST_DIR")).join("xml_cases/StillWater2D_Def.xml");
    let (mut s, phys) = sim_phys(&def, Some(0.5), kgc);
    let nf0 = s.particles().nfluid();
    let (rho0, gz, depth) = (1000.0f64, 9.81f64, 15.0f64);
    let hp = HydroParams {
        h: phys.h,
        two_d: true,
        massfluid: phys.massfluid as f64,
        b: phys.b as f64,
        gamma: 7.0,
        rho0,
        g: gz,
        depth,
    };
    let mut avg = PressureAverage::new(&[7.5, 15.0, 22.5], &[2.0, 5.0, 8.0, 11.0, 14.0]);
    let mut vrms_max = 0.0f64;
    let mut t = 2.0;
    while t <= 6.0 + 1e-9 {
        while s.time() < t {
            s.advance().unwrap();
        }
        let p = s.particles();
        assert_eq!(p.nfluid(), nf0, "kgc {kgc}: no fluid particle may be lost");
        avg.add(&p.pos[p.npb..], &p.rhop[p.npb..], &hp);
        let v2: f64 = (p.npb..p.len())
            .map(|i| (p.vel[i][0] as f64).powi(2) + (p.vel[i][2] as f64).powi(2))
            .sum();
        vrms_max = vrms_max.max((v2 / nf0 as f64).sqrt());
        t += 0.05;
    }
    (avg.worst(&hp), vrms_max)
}

fn check_hydrostatic(kgc: i32) {
    let (e0, v0) = hydrostatic_error(0);
    eprintln!("uncorrected: worst pressure error {e0:.4} of rho0 g H, rms speed {v0:.4} m/s");
    let (e, v) = hydrostatic_error(kgc);
    eprintln!("kgc {kgc}: worst pressure error {e:.4} of rho0 g H, rms speed {v:.4} m/s");
    // At least as good as the uncorrected solver (its own bound is 4%,
    // tests/sph_hydrostatic.rs), with 0.2% of rho0 g H for the different summation. Measured:
    // uncorrected 0.0283, kgc 1 0.0177, kgc 2 0.0062 (carried coefficients, docs/kgc.md §8.3;
    // 0.0176 and 0.0077 with those of the same evaluation).
    assert!(
        e < e0 + 0.002,
        "kgc {kgc}: pressure error {e} vs uncorrected {e0}"
    );
    // Spurious currents: 5% of sqrt(g H), as for the uncorrected solver (measured 0.146 m/s
    // uncorrected, 0.123 m/s kgc 1, 0.323 m/s kgc 2).
    assert!(
        v < 0.05 * (9.81f64 * 15.0).sqrt(),
        "kgc {kgc}: rms speed {v}"
    );
}

#[test]
fn still_water_with_kgc1_is_hydrostatic() {
    check_hydrostatic(1);
}

/// KGC 2 was unstable here with the previous symmetric pressure term (a disturbance from the
/// floor corners, NaN before 6 s); with the conservative term (docs/kgc.md §8) measured:
/// worst pressure error 0.0062 of rho0 g H, rms speed at most 0.323 m/s (0.0077 and 0.306 with
/// the coefficients of the same evaluation instead of the carried ones, §8.3).
#[test]
fn still_water_with_kgc2_is_hydrostatic() {
    check_hydrostatic(2);
}

/// A lone fluid particle in the empty basin of the still-water case (its walls kept, its water
/// removed): no neighbour at all, so its moments are the focal point's alone (β = d1 = 0,
/// γ = V_i W(0)) and the normalisation 1/D would be 1/0. The blend (src/kgc/blend.rs) makes
/// its operators the uncorrected ones, which vanish: it must fall freely, z = z0 − g t²/2,
/// with finite values.
#[test]
fn isolated_particle_with_kgc_falls_freely() {
    let def = Path::new(env!("CARGO_MANIFEST_DIR")).join("xml_cases/StillWater2D_Def.xml");
    for kgc in [1, 2] {
        let mut case = CaseDef::load(&def, &LoadOptions { dp: Some(0.5) }).unwrap();
        case.parameters.kgc = kgc;
        let g = generate(&case).unwrap();
        let phys = setup::physical(&g);
        let cfg = RunConfig::from_parameters(&case.parameters, g.constants.cflnumber).unwrap();
        let map = setup::default_map(&g, phys.h, &case.parameters.simulation_domain, cfg.periodic);
        let mut p = setup::particles(&g);
        // Boundaries come first: keep them, drop the water.
        let npb = p.npb;
        p.idp.truncate(npb);
        p.kind.truncate(npb);
        p.pos.truncate(npb);
        p.vel.truncate(npb);
        p.rhop.truncate(npb);
        // Highest point of the domain less 0.2 m, mid-basin: 2h = 1.41 m clear of everything
        // for the 0.4 s of fall (0.78 m).
        let z0 = map.1[2] - 0.2;
        assert!(
            z0 - 0.8 > 16.0 + 2.0 * phys.h as f64,
            "domain top {}",
            map.1[2]
        );
        let lone = p.len();
        p.idp.push(lone as u32);
        p.kind.push(surge::sph::particles::FLUID);
        p.pos.push([15.0, 0.0, z0]);
        p.vel.push([0.0; 3]);
        p.rhop.push(phys.rhop0);
        let mut s = build(cfg, phys, p, map, 0.0).unwrap();
        while s.time() < 0.4 {
            s.advance()
                .unwrap_or_else(|e| panic!("kgc {kgc} at t={}: {e}", s.time()));
        }
        let p = s.particles();
        let i = (0..p.len()).find(|&i| p.idp[i] == lone as u32).unwrap();
        let t = s.time();
        let (z, vz) = (p.pos[i][2], p.vel[i][2] as f64);
        let (z_exact, vz_exact) = (z0 - 0.5 * 9.81 * t * t, -9.81 * t);
        let nearest = (0..p.len())
            .filter(|&j| j != i)
            .map(|j| {
                let d = [0, 2].map(|k| p.pos[j][k] - p.pos[i][k]);
                (d[0] * d[0] + d[1] * d[1]).sqrt()
            })
            .fold(f64::MAX, f64::min);
        assert_eq!(p.nfluid(), 1);
        eprintln!(
            "kgc {kgc}: nearest particle {nearest:.3} m (2h = {})",
            2.0 * phys.h
        );
        eprintln!(
            "kgc {kgc}: lone particle at t={t:.4}: z {z:.6} (free fall {z_exact:.6}), vz {vz:.5} ({vz_exact:.5}), rho {}, x {}",
            p.rhop[i], p.pos[i][0]
        );
        // Symplectic integration of a constant acceleration is exact up to the f32 velocity
        // (1e-7 relative) and the last step's position: 1 mm bounds both.
        assert!((z - z_exact).abs() < 1e-3, "kgc {kgc}: z {z} vs {z_exact}");
        assert!(
            (vz - vz_exact).abs() < 1e-3 * 9.81,
            "kgc {kgc}: vz {vz} vs {vz_exact}"
        );
        assert!(
            p.pos[i][0] == 15.0 && p.rhop[i] == phys.rhop0,
            "kgc {kgc}: disturbed"
        );
    }
}

#[test]
fn kgc_option_reaches_run_out() {
    let tmp = tempfile::tempdir().unwrap();
    let exe = env!("CARGO_BIN_EXE_surge");
    let def = Path::new(env!("CARGO_MANIFEST_DIR")).join("xml_cases/StillWater2D_Def");
    let case = tmp.path().join("case/StillWater2D");
    let run = |args: &[&str]| std::process::Command::new(exe).args(args).output().unwrap();
    let o = run(&[
        "gencase",
        def.to_str().unwrap(),
        case.to_str().unwrap(),
        "-dp:0.5",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for (opt, want) in [
        ("-kgc:0", "KernelGradientCorrection=off"),
        ("-kgc:1", "KernelGradientCorrection=1 (first order"),
        ("-kgc:2", "KernelGradientCorrection=2 (second order"),
    ] {
        let out = tmp
            .path()
            .join(opt.trim_start_matches('-').replace(':', "_"));
        let o = run(&[
            "run",
            case.to_str().unwrap(),
            out.to_str().unwrap(),
            opt,
            "-tmax:0.05",
        ]);
        assert!(
            o.status.success(),
            "{opt}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let log = std::fs::read_to_string(out.join("Run.out")).unwrap();
        assert!(log.contains(want), "{opt}: Run.out lacks {want:?}:\n{log}");
    }
    let out = tmp.path().join("bad");
    let o = run(&[
        "run",
        case.to_str().unwrap(),
        out.to_str().unwrap(),
        "-kgc:5",
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("-kgc"));
}
