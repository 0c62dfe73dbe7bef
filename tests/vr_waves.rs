//! Issue 7's wavemaker acceptance case for surge's Eulerian variable resolution (docs/vr.md
//! §3.6, §7): regular waves from a piston wave paddle (moving boundaries through the motion
//! driver, as in the uniform solver) in xml_cases/PistonTankVR2D_Def.xml, with the free
//! surface band and the gauge refined (coarse dp 0.05 m, fine 0.025 m), against the uniform run
//! of the same tank at the fine dp 0.025 m. Both through `surge gencase` → `surge run` → Part
//! files; the free surface at the gauge x = 0.8 m is found as the compat suite's SWL gauges do
//! (`compat::measures::swl_surface_var`: Σ (m_j/ρ_j) W(h_j) < 0.4 with each particle's own mass
//! and h), and the mean wave height and period by zero up-crossings.
use std::path::{Path, PathBuf};
mod common;
use common::{output_text as text, path_str as s, surge_output as surge};
use std::time::Instant;
use surge::compat::measures::{self, SwlGauge};
use surge::compat::parts::read_parts;

fn def() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("xml_cases/PistonTankVR2D_Def.xml")
}

/// What one run gives: particles of the case, wall time of `surge run`, the gauge record.
struct Waves {
    np: u64,
    nfluid: u64,
    wall_s: f64,
    record: Vec<(f64, f64)>,
    excluded: u64,
    /// Every Part's time and fluid (positions, densities, masses, h), for other gauges.
    frames: Vec<Frame>,
}

struct Frame {
    time: f64,
    pos: Vec<[f64; 3]>,
    rhop: Vec<f32>,
    mass: Vec<f32>,
    h: Vec<f32>,
}

impl Waves {
    /// The surface elevation at the SWL gauge `g` over time (each particle's mass and h).
    fn record_at(&self, g: &SwlGauge) -> Vec<(f64, f64)> {
        self.frames
            .iter()
            .map(|f| {
                let z = measures::swl_surface_var(
                    &f.pos,
                    &f.rhop,
                    &f.mass,
                    &f.h,
                    g,
                    true,
                    0.25 * 0.025,
                );
                (f.time, z)
            })
            .collect()
    }
}

const GAUGE: SwlGauge = SwlGauge {
    x: 0.8,
    y: 0.0,
    z0: 0.2,
    z1: 0.6,
};

/// gencase + run of the definition `def` (with `-dp:dp` when given) in `dir`, then the gauge.
fn run(dir: &Path, def: &Path, dp: Option<&str>, opts: &[&str]) -> Waves {
    let case = dir.join("case").join("Tank");
    let mut args = vec!["gencase".to_string(), s(def).into(), s(&case).into()];
    if let Some(dp) = dp {
        args.push(format!("-dp:{dp}"));
    }
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = surge(&a);
    assert!(o.status.success(), "gencase failed: {}", text(&o));
    let c = surge::io::solver_case::load_case(&case).unwrap().constants;
    let out = dir.join("out");
    let t0 = Instant::now();
    let mut args = vec!["run", s(&case), s(&out), "-svres:0"];
    args.extend_from_slice(opts);
    let o = surge(&args);
    let wall_s = t0.elapsed().as_secs_f64();
    assert!(o.status.success(), "run failed: {}", text(&o));
    let parts = read_parts(&out.join("data"), None).unwrap();
    let last = parts.last().expect("Part files");
    let nfluid = last.case_np - last.nbound;
    let excluded = nfluid - last.fluid().count() as u64;
    let frames: Vec<Frame> = parts
        .iter()
        .map(|p| {
            let f: Vec<usize> = p.fluid().collect();
            let pos: Vec<[f64; 3]> = f.iter().map(|&i| p.pos[i]).collect();
            let rhop: Vec<f32> = f.iter().map(|&i| p.rhop[i]).collect();
            // The uniform run has no Mass/Hvar: the case's one mass and h.
            let (mass, h): (Vec<f32>, Vec<f32>) = match (&p.mass, &p.hvar) {
                (Some(m), Some(h)) => (
                    f.iter().map(|&i| m[i]).collect(),
                    f.iter().map(|&i| h[i]).collect(),
                ),
                _ => (vec![c.massfluid; f.len()], vec![c.h; f.len()]),
            };
            Frame {
                time: p.time,
                pos,
                rhop,
                mass,
                h,
            }
        })
        .collect();
    let mut w = Waves {
        np: last.case_np,
        nfluid,
        wall_s,
        record: Vec::new(),
        excluded,
        frames,
    };
    w.record = w.record_at(&GAUGE);
    w
}

/// Ignored in CI: 2-3 minutes on the loaded 2-core box (two runs of 4.4 s simulated; the wall
/// times it prints are not a timing, see `cargo bench --bench vr` and docs/vr.md §7).
/// `cargo test --release --test vr_waves -- --ignored --nocapture`.
#[test]
#[ignore]
fn refined_piston_waves_follow_the_uniform_fine_run() {
    compare_with_uniform_fine(&[]);
}

/// The same with the kernel-gradient correction of order 1 in the VR run (docs/vr.md §8; the
/// talk's VR + KGC wavemaker), against the same uniform fine run without it and with the same
/// tolerances. `cargo test --release --test vr_waves -- --ignored --nocapture`.
#[test]
#[ignore = "fails: with -kgc:1 the VR wave height at the gauge is 0.0530 m against the uniform fine run's 0.0559 m (5.10% low, tolerance 5%), T 1.90% off (tolerance 3%), 0 excluded, since the band's boundary particles are calibrated with the fluid (7661085; before: 7.55% low, T 2.09%, 1 excluded; before the band's relaxation of src/vr/relax.rs: 6.8% low, T 3.8%; with same-evaluation coefficients 13.4% low and 4.95%); about 2.5 minutes"]
fn refined_piston_waves_with_kgc1_follow_the_uniform_fine_run() {
    compare_with_uniform_fine(&["-kgc:1"]);
}

/// The Eulerian scheme with a relaxation time (docs/vr.md §10) and the kernel-gradient
/// correction of order 1, against the same uniform fine run and with the same tolerances.
/// A record of a known defect (docs/vr.md §10.3, "With KGC").
/// `cargo test --release --test vr_waves -- --ignored relaxed_piston --nocapture`.
#[test]
#[ignore = "fails: with -vrrelax:3 -kgc:1 the wave height at the gauge is 0.0525 m against the uniform fine run's 0.0559 m (6.13% low, tolerance 5%), T 4.78% off (tolerance 3%), and 5 fluid particles leave through the floor near the piston (x = -0.23 ... 0.37 m, density 840-900 kg/m3: under tension) between 2.4 and 4.0 s; about a minute"]
fn relaxed_piston_waves_with_kgc1_follow_the_uniform_fine_run() {
    compare_with_uniform_fine(&["-vrrelax:3", "-kgc:1"]);
}

/// The same with the correction of order 2.
#[test]
#[ignore = "fails: with -vrrelax:3 -kgc:2 the wave height at the gauge is 0.0468 m (16.2% low, tolerance 5%), T 7.30% off (tolerance 3%), 5 fluid particles lost through the floor; about a minute"]
fn relaxed_piston_waves_with_kgc2_follow_the_uniform_fine_run() {
    compare_with_uniform_fine(&["-vrrelax:3", "-kgc:2"]);
}

/// The VR run (with the options `vr_opts`) against the uniform run at the fine dp.
fn compare_with_uniform_fine(vr_opts: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    // The uniform fine run: the same definition without the map, at the fine dp.
    let uni_text = uniform_text();
    assert_ne!(uni_text, std::fs::read_to_string(def()).unwrap());
    let uni_def = tmp.path().join("Uniform_Def.xml");
    std::fs::write(&uni_def, uni_text).unwrap();
    let vr = run(&tmp.path().join("vr"), &def(), None, vr_opts);
    let uni = run(&tmp.path().join("uni"), &uni_def, Some("0.025"), &[]);
    // Window: the ramp ends at 1.09 s and the front of the full waves (group velocity
    // 1.0 m/s) passes the gauge 0.8 m away by about 1.9 s. 2.2-4.4 s holds two periods.
    let t0 = 2.2;
    let (h_vr, t_vr) = measures::wave_height_period(&vr.record, t0).expect("VR waves");
    let (h_u, t_u) = measures::wave_height_period(&uni.record, t0).expect("uniform waves");
    let rel_h = (h_vr - h_u).abs() / h_u;
    let rel_t = (t_vr - t_u).abs() / t_u;
    let saved = 1.0 - vr.np as f64 / uni.np as f64;
    let summary = format!(
        "VR {vr_opts:?}: {} particles ({} fluid), H = {h_vr:.5} m, T = {t_vr:.4} s, {:.1} s wall, {} excluded; uniform dp 0.025: {} particles ({} fluid), H = {h_u:.5} m, T = {t_u:.4} s, {:.1} s wall, {} excluded; |dH|/H = {:.2}%, |dT|/T = {:.2}%, {:.1}% fewer particles (target H 0.06 m)",
        vr.np,
        vr.nfluid,
        vr.wall_s,
        vr.excluded,
        uni.np,
        uni.nfluid,
        uni.wall_s,
        uni.excluded,
        100.0 * rel_h,
        100.0 * rel_t,
        100.0 * saved
    );
    eprintln!("{summary}");
    // Both make the waves the paddle is told to make (Biesel's H = 0.06 m): within 25%, the
    // compat suite's threshold for this few particles per wave height (H/dp = 2.4 at the fine
    // dp); a paddle that does not move or moves wrongly is off by more.
    for (name, h) in [("VR", h_vr), ("uniform", h_u)] {
        assert!((h - 0.06).abs() < 0.25 * 0.06, "{name} H = {h}: {summary}");
    }
    // Tolerance of the wave height, 5% (3 mm): the VR run's deep water is coarse, where the
    // artificial viscosity nu = alpha h c0 / 8 is twice the fine one, so its decay
    // exp(-2 nu k^2 x / c_g) over the 0.8 m to the gauge may reach 2.4% instead of 1.2%; the
    // surface found at the gauge is noisy by about 1 mm per wave (1.7% of H on two waves).
    // Measured: 3.0% (VR 0.0549 m, uniform 0.0566 m). A paddle that does not move, or a
    // transition band that reflects or damps the waves, is off by more.
    assert!(rel_h < 0.05, "wave height: {summary}");
    // Period: two up-crossing intervals located on Parts 0.02 s apart (about 1% each on a
    // 2.2 s window), 3%; measured 1.8% (VR 1.102 s, uniform 1.083 s, paddle 1.089 s).
    assert!(rel_t < 0.03, "wave period: {summary}");
    // Issue 7: at least 40% fewer particles than the uniform fine run.
    assert!(saved >= 0.4, "particle saving: {summary}");
    assert_eq!(vr.excluded + uni.excluded, 0, "{summary}");
}

/// Wave heights along the refined box (x = 0.2 … 1.4 m, every 0.1 m: the piston side of the
/// box end at x = 1.5 m, where the band crosses the free surface) of a VR run with `vr_opts`
/// against the uniform fine run: (rms of the relative differences, largest, the two profiles).
fn profile_error(vr_opts: &[&str]) -> (f64, f64, Vec<f64>, Vec<f64>) {
    let tmp = tempfile::tempdir().unwrap();
    let uni_def = tmp.path().join("Uniform_Def.xml");
    std::fs::write(&uni_def, uniform_text()).unwrap();
    let vr = run(&tmp.path().join("vr"), &def(), None, vr_opts);
    let uni = run(&tmp.path().join("uni"), &uni_def, Some("0.025"), &[]);
    eprintln!("excluded: VR {}, uniform {}", vr.excluded, uni.excluded);
    // At most one particle lost, at the paddle: under the Lagrangian scheme one coarse fluid
    // particle leaves through the corner of the piston and the floor at 1.48 s (as one does
    // with the Eulerian scheme and -kgc:1), far from any band; the uniform run loses none.
    assert!(
        vr.excluded <= 1 && uni.excluded == 0,
        "excluded: VR {}, uniform {}",
        vr.excluded,
        uni.excluded
    );
    let t0 = 2.2;
    let (mut hv, mut hu) = (Vec::new(), Vec::new());
    for k in 2..=14 {
        let g = SwlGauge {
            x: 0.1 * k as f64,
            ..GAUGE
        };
        hv.push(
            measures::wave_height_period(&vr.record_at(&g), t0)
                .expect("VR waves")
                .0,
        );
        hu.push(
            measures::wave_height_period(&uni.record_at(&g), t0)
                .expect("uniform waves")
                .0,
        );
    }
    let rel: Vec<f64> = hv.iter().zip(&hu).map(|(v, u)| (v - u) / u).collect();
    let rms = (rel.iter().map(|r| r * r).sum::<f64>() / rel.len() as f64).sqrt();
    let max = rel.iter().fold(0.0f64, |m, r| m.max(r.abs()));
    eprintln!(
        "VR {vr_opts:?}: wave heights along x = 0.2 .. 1.4 m: rms difference {:.1}%, largest {:.1}% from the uniform fine run\n  VR      {:.4?}\n  uniform {:.4?}",
        100.0 * rms,
        100.0 * max,
        hv,
        hu
    );
    (rms, max, hv, hu)
}

/// The definition of the uniform fine twin of the VR piston tank.
fn uniform_text() -> String {
    std::fs::read_to_string(def())
        .unwrap()
        .replace(r#"<vres active="true">"#, r#"<vres active="false">"#)
        .replace(
            r#"<parameter key="VariableResolution" value="1""#,
            r#"<parameter key="VariableResolution" value="0""#,
        )
}

/// Under the Lagrangian scheme (docs/vr.md §9) the waves pass the refined box as in the uniform
/// fine run: no standing pattern from its end. About a minute.
#[test]
fn lagrangian_waves_along_the_box_follow_the_uniform_fine_run() {
    let (rms, max, _, _) = profile_error(&["-vr:lagrangian"]);
    // Tolerance 12% rms, 25% at one gauge: the uniform run at the coarse dp 0.05 m differs from
    // the fine one by about 5% rms (its deeper water's viscous decay, 2.4 rows per wave height),
    // and the VR run's coarse water under the band is that dp; the surface found at a gauge is
    // noisy by about 1 mm (1.7% of H). Measured: 8.8% rms, 17.6% at x = 1.3 m (8.9%, 15.2%
    // at x = 0.2 m before the band's walls were calibrated, docs/vr.md §4.1). The Eulerian scheme's partial
    // standing wave (R about 0.5 at the box end, docs/vr.md §9.1) is 30% rms, 63% at a node
    // (MeasureTool on the same runs).
    assert!(rms < 0.12 && max < 0.25, "rms {rms:.3}, largest {max:.3}");
}

/// The Eulerian scheme with a relaxation time (`VrRelaxTime`, docs/vr.md §10): mass and h
/// reach the map over τ = 3 s (four wave periods), so at the wave frequency a particle
/// crossing the box end keeps them (no flux jump, no standing pattern) while the box holds
/// its resolution in the mean. About a minute.
#[test]
fn relaxed_eulerian_waves_along_the_box_follow_the_uniform_fine_run() {
    let (rms, max, hv, _) = profile_error(&["-vrrelax:3"]);
    let (lo, hi) = hv
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), &v| (l.min(v), h.max(v)));
    let r = (hi - lo) / (hi + lo);
    eprintln!("relaxed: smallest {lo:.4} m, largest {hi:.4} m, (max - min)/(max + min) {r:.2}");
    // Between the two schemes it joins: the Lagrangian one (the test above, 8.8% rms) and the
    // exact Eulerian one (30% rms, 64% at a node, R 0.47). τ = 3 s is shorter than the run
    // (4.4 s), so part of the mean drift of mass does happen here; and one run's heights
    // scatter by a few % (τ = 3, 5, 8, 12 s measured 11.6, 11.3, 8.1, 8.9% rms, 21.3, 20.1,
    // 12.1, 17.8% at one gauge). Tolerance: 15% rms, 30% at one gauge, and no standing
    // pattern: (max − min)/(max + min) of the heights along the box below 0.3 (measured
    // 0.16; the exact Eulerian scheme's 0.47, the uniform fine run's 0.09).
    assert!(
        rms < 0.15 && max < 0.30 && r < 0.3,
        "rms {rms:.3}, largest {max:.3}, R {r:.2}"
    );
}

/// The diagnosis of docs/vr.md §9.1 on the Eulerian scheme: its box end reflects, and the wave
/// heights along the box form a partial standing wave. A record of the known defect, not an
/// acceptance test: if it fails, the Eulerian band got better and §9.1 needs rewriting.
/// `cargo test --release --test vr_waves -- --ignored eulerian_band --nocapture`.
#[test]
#[ignore = "diagnosis of a known defect (docs/vr.md §9.1), about a minute"]
fn eulerian_band_reflects_the_waves() {
    let (rms, _, hv, _) = profile_error(&[]);
    let (lo, hi) = hv
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), &v| (l.min(v), h.max(v)));
    let r = (hi - lo) / (hi + lo);
    eprintln!("Eulerian: antinode {hi:.4} m, node {lo:.4} m, reflection coefficient about {r:.2}");
    // Measured: 30.4% rms (MeasureTool on the same runs: 30.3%), nodes and antinodes 0.023 / 0.063 m
    // (R ≈ 0.47); the uniform fine run gives 0.09 and the Lagrangian scheme 0.21.
    assert!(rms > 0.15 && r > 0.3, "rms {rms:.3}, R {r:.2}");
}

/// The diagnosis of docs/vr.md §9.3 on the Lagrangian scheme: a wave that leaves compat's
/// surface band (compat/cases/PistonTankVR2D_Def.xml, box to x = 4.5 m here) arrives in the
/// coarse water downstream (x = 5-6 m) with about 60% of the uniform run's height; the same box
/// refined over the whole depth passes it. A record of the known defect, not an acceptance
/// test: if it fails, the band's lower edge got better and §9.3 needs rewriting.
/// `cargo test --release --test vr_waves -- --ignored lagrangian_surface_band --nocapture`.
#[test]
#[ignore = "diagnosis of a known defect (docs/vr.md §9.3), about two minutes"]
fn lagrangian_surface_band_absorbs_the_waves() {
    let tmp = tempfile::tempdir().unwrap();
    let cases = Path::new(env!("CARGO_MANIFEST_DIR")).join("compat/cases");
    let text = std::fs::read_to_string(cases.join("PistonTankVR2D_Def.xml")).unwrap();
    let band = text
        .replace(
            r#"<endpoint x="3.5" y="0" z="0.8" />"#,
            r#"<endpoint x="4.5" y="0" z="0.8" />"#,
        )
        .replace(
            r#"key="VariableResolution" value="1""#,
            r#"key="VariableResolution" value="2""#,
        );
    let full = band.replace(
        r#"<point x="-0.5" y="0" z="0.35" />"#,
        r#"<point x="-0.5" y="0" z="-0.5" />"#,
    );
    assert!(band.contains(r#"x="4.5""#) && band.contains(r#"value="2""#) && full != band);
    let opts = ["-tmax:9", "-tout:0.02"];
    let lag = ["-vr:lagrangian", "-tmax:9", "-tout:0.02"];
    let mut heights = Vec::new();
    for (name, def_text, o) in [
        ("band", Some(&band), &lag[..]),
        ("full", Some(&full), &lag[..]),
        ("uniform", None, &opts[..]),
    ] {
        let def = match def_text {
            Some(t) => {
                let p = tmp.path().join(format!("{name}_Def.xml"));
                std::fs::write(&p, t).unwrap();
                p
            }
            None => cases.join("PistonTank2D_Def.xml"),
        };
        let w = run(&tmp.path().join(name), &def, Some("0.1"), o);
        // compat's window (3.5-9 s: the wave train, before the far wall's reflection returns).
        let h: Vec<f64> = [5.0, 5.5, 6.0]
            .iter()
            .map(|&x| {
                let g = SwlGauge {
                    x,
                    y: 0.0,
                    z0: 0.2,
                    z1: 0.8,
                };
                measures::wave_height_period(&w.record_at(&g), 3.5)
                    .expect("waves")
                    .0
            })
            .collect();
        eprintln!(
            "{name}: H at x = 5, 5.5, 6 m: {h:.4?} ({} excluded)",
            w.excluded
        );
        heights.push(h);
    }
    let ratio = |k: usize| (0..3).map(|i| heights[k][i] / heights[2][i]).sum::<f64>() / 3.0;
    let (band_r, full_r) = (ratio(0), ratio(1));
    eprintln!("H / uniform downstream: surface band {band_r:.2}, whole depth {full_r:.2}");
    // Measured: surface band 0.60 (0.042/0.041/0.036 against 0.062/0.066/0.071 m; 1 fluid
    // particle excluded), whole depth 0.93 (0.069/0.061/0.054 m, 0 excluded). Bounds: the
    // defect is there while the band keeps under 3/4 of the uniform height (its 0.60 plus the
    // run-to-run scatter of a few % of a gauge's H, with room); the whole-depth box, the
    // evidence that the band's lower edge causes it, must pass at least 4/5 (its 0.93 less
    // the uniform run's own 0.062-0.071 spread along x = 5-6 m, 13%).
    assert!(
        band_r < 0.75 && full_r > 0.8,
        "band {band_r:.2}, full {full_r:.2}"
    );
}
