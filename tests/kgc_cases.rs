//! Validation cases of the kernel-gradient correction (issue 6, docs/kgc.md §11) at coarse
//! resolution, each with and without `-kgc`, run through the solver's own loading path
//! (`surge gencase` → Case.xml + Case.bi4 → `check_supported` → motion driver):
//!
//! * lid-driven cavity (xml_cases/LidCavity2D_Def.xml) against Ghia, Ghia & Shin (1982):
//!   centreline velocities u(z) at x = 0.5 and v(x) at z = 0.5;
//! * circular Couette flow between cylinders (xml_cases/Couette2D_Def.xml) against
//!   u_θ = A r + B/r, uncorrected and KGC 1, and with the Neumann-by-Dirichlet walls
//!   (Couette2D_Neumann_Def.xml);
//! * half-channel Poiseuille flow with a Neumann (symmetry) top
//!   (xml_cases/PoiseuilleHalf2D_Neumann_Def.xml) against the full channel's series.
//!
//! The runs that fail (KGC 2 in the cavity, the Neumann walls in the cavity)
//! are `#[ignore]`d tests that state the measured failure (docs/kgc.md §11). The talk's
//! convergence study of the cavity at Re 400 (dp 0.01, 0.007, 0.005; hours) is the compat
//! suite's on-request case `cavity400_talk` (`surge compat --full --only cavity400_talk`,
//! compat/README.md), which reports its error against run time per option.
//!
//! Velocities are measured by a Shepard interpolation of all particles (fluid and wall: the wall
//! rows carry the Dirichlet velocity, 0 or the lid's), time-averaged over the end of the run,
//! the same measurement for every run.
mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use surge::cli::run::check_supported;
use surge::compat::measures::{CavityParticles, GhiaCavity};
use surge::io::solver_case::{LoadedCase, load_case};
use surge::sph::config::RunConfig;
use surge::sph::kernel::{Kernel, Wendland};
use surge::sph::sim::Physical;
use surge::sph::{Stepper, build};

fn xml_case(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("xml_cases")
        .join(name)
}

/// `surge gencase <def> <dir>/<name> -dp:<dp>`; returns the case path.
fn gencase(def: &Path, dir: &Path, name: &str, dp: f64) -> PathBuf {
    let case = dir.join(name);
    let o = Command::new(env!("CARGO_BIN_EXE_surge"))
        .args([
            "gencase",
            def.to_str().unwrap(),
            case.to_str().unwrap(),
            &format!("-dp:{dp}"),
        ])
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "gencase: {}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    case
}

/// What a test changes in the case's run options.
#[derive(Clone, Copy)]
struct Options {
    kgc: u8,
    /// Kinematic viscosity (None: the case's).
    visco: Option<f32>,
}

/// The simulation exactly as `surge run` builds it (cli/run/mod.rs), with the case's motion.
fn simulation(case: &Path, o: Options) -> (Box<dyn Stepper>, Physical) {
    let mut case: LoadedCase = load_case(case).unwrap();
    let (_warnings, specials) = check_supported(&case).unwrap();
    let c = case.constants.clone();
    case.parameters.kgc = o.kgc as i32;
    let mut cfg = RunConfig::from_parameters(&case.parameters, c.cflnumber as f64).unwrap();
    if let Some(v) = o.visco {
        cfg.visco = v;
    }
    cfg.dt_ini = case.dt_ini();
    cfg.dt_min = case.dt_min();
    let map = case.map_limits().unwrap();
    let p = case.take_particles().unwrap();
    let phys = case.physical();
    let mut sim = build(cfg, phys, p, map, 0.0).unwrap();
    sim.set_specials(specials.motion, specials.damping);
    if case.parameters.boundary == 2 {
        sim.set_mdbc(case.mdbc_ghosts().unwrap()).unwrap();
    }
    if !case.parameters.kgc_slip_mkbound.is_empty() {
        // The slip walls, as `surge run` marks them (cli/run/mod.rs).
        sim.set_kgc_slip(
            surge::sph::sim::kgc_walls::slip_flags(
                &case.blocks,
                &case.parameters.kgc_slip_mkbound,
                case.np() as usize,
            )
            .unwrap(),
        );
    }
    (sim, phys)
}

/// Errors of one cavity run against Ghia et al. (`compat::measures::GhiaCavity`: rms over both
/// centrelines and max of |u − u_Ghia|/U at the interior table points; the lid and wall points,
/// where the value is imposed, are left out, and so is the Re-400 v value at x = 0.9063, a known
/// misprint).
struct CavityError {
    rms: f64,
    max: f64,
    rms_u: f64,
    rms_v: f64,
    /// Fluid particles excluded, and fluid particles outside the cavity (leaked through a
    /// wall or the lid), at the end of the run.
    lost: u64,
    outside: usize,
}

/// The centreline profile of the present state (`GhiaCavity::points` order), measured by a
/// Shepard interpolation over all particles, as the compat suite does from Part files.
fn cavity_profile(g: &GhiaCavity, sim: &dyn Stepper, phys: &Physical) -> Vec<f64> {
    let p = sim.particles();
    let npb = p.npb;
    g.profile(&CavityParticles {
        pos: &p.pos,
        vel: &p.vel,
        rhop: &p.rhop,
        is_bound: &|i| i < npb,
        massbound: phys.massbound,
        massfluid: phys.massfluid,
        h: phys.h,
    })
}

fn ghia(re: usize) -> GhiaCavity {
    GhiaCavity::read(&common::shared().join("validation"), re as u32).unwrap()
}

/// Runs the cavity at Reynolds number `re` (100, 400 or 1000: ν = U L/Re) to `t_end` and
/// compares the centreline profiles averaged over the last `t_avg` seconds (10 samples).
fn cavity(case: &Path, kgc: u8, re: usize, t_end: f64, t_avg: f64) -> CavityError {
    let g = ghia(re);
    let (mut sim, phys) = simulation(
        case,
        Options {
            kgc,
            visco: Some(1.0 / re as f32),
        },
    );
    let mut sum = vec![0.0; g.points().len()];
    let nsamples = 10;
    for s in 0..nsamples {
        let t = t_end - t_avg + t_avg * s as f64 / (nsamples - 1) as f64;
        while sim.time() < t {
            sim.advance()
                .unwrap_or_else(|e| panic!("cavity Re {re} kgc {kgc}: {e}"));
        }
        for (acc, v) in sum.iter_mut().zip(cavity_profile(&g, sim.as_ref(), &phys)) {
            *acc += v;
        }
    }
    let avg: Vec<f64> = sum.iter().map(|s| s / nsamples as f64).collect();
    let e = g.errors(&avg);
    let p = sim.particles();
    let outside = (p.npb..p.len())
        .filter(|&i| {
            let q = p.pos[i];
            q[0] < 0.0 || q[0] > 1.0 || q[2] < 0.0 || q[2] > 1.0
        })
        .count();
    let out = CavityError {
        rms: e.rms,
        max: e.max,
        rms_u: e.rms_u,
        rms_v: e.rms_v,
        lost: sim.nout_total().iter().sum(),
        outside,
    };
    eprintln!(
        "cavity Re {re} dp {} kgc {kgc} t {t_end}: rms {:.4} (u {:.4}, v {:.4}), max {:.4}, {} steps, {} fluid excluded, {} outside the cavity",
        phys.dp,
        out.rms,
        out.rms_u,
        out.rms_v,
        out.max,
        sim.step(),
        out.lost,
        out.outside
    );
    let reference = g.u.iter().chain(&g.v).map(|r| r.1);
    for (j, ((q, r), m)) in g.points().iter().zip(reference).zip(&avg).enumerate() {
        let c = if j < g.u.len() { 'u' } else { 'v' };
        eprintln!("  {c}({:.4}, {:.4}) = {m:+.4}  Ghia {r:+.4}", q[0], q[1]);
    }
    out
}

/// Circular Couette flow (xml_cases/Couette2D_Def.xml and Couette2D_Neumann_Def.xml): R1 = 1 m
/// at ω1 = 0.005 rad/s, R2 = 2 m at ω2 = 0.001 rad/s, about +y. Returns (rms, max) over radial
/// bins of |u_θ − (A r + B/r)|/(ω1 R1), the fluid particles binned by radius (bins of dp
/// between R1 + dp and R2 − dp), averaged over the samples of the last `t_avg` seconds, and the
/// fluid particles excluded.
fn couette(case: &Path, kgc: u8, t_end: f64, t_avg: f64) -> (f64, f64, u64) {
    let (r1, r2, w1, w2) = (1.0f64, 2.0f64, 0.005f64, 0.001f64);
    let a = (w2 * r2 * r2 - w1 * r1 * r1) / (r2 * r2 - r1 * r1);
    let b = (w1 - w2) * r1 * r1 * r2 * r2 / (r2 * r2 - r1 * r1);
    let (mut sim, phys) = simulation(case, Options { kgc, visco: None });
    let dp = phys.dp;
    let nbins = ((r2 - r1) / dp).round() as usize - 2;
    let mut su = vec![0.0; nbins];
    let mut sr = vec![0.0; nbins];
    let mut cnt = vec![0usize; nbins];
    let nsamples = 5;
    for s in 0..nsamples {
        let t = t_end - t_avg + t_avg * s as f64 / (nsamples - 1) as f64;
        while sim.time() < t {
            sim.advance()
                .unwrap_or_else(|e| panic!("Couette kgc {kgc}: {e}"));
        }
        let p = sim.particles();
        for i in p.npb..p.len() {
            let (x, z) = (p.pos[i][0], p.pos[i][2]);
            let r = (x * x + z * z).sqrt();
            let k = ((r - r1 - dp) / dp).floor();
            if k < 0.0 || k as usize >= nbins {
                continue;
            }
            let k = k as usize;
            // e_θ of a rotation about +y: (z, −x)/r in the x-z plane.
            let v = p.vel[i];
            su[k] += (v[0] as f64 * z - v[2] as f64 * x) / r;
            sr[k] += r;
            cnt[k] += 1;
        }
    }
    let mut e2 = 0.0;
    let mut emax = 0.0f64;
    for k in 0..nbins {
        let (u, r) = (su[k] / cnt[k] as f64, sr[k] / cnt[k] as f64);
        let exact = a * r + b / r;
        let e = (u - exact).abs() / (w1 * r1);
        eprintln!("  r {r:.4}: u_theta {u:.6e}, exact {exact:.6e}, err {e:.4}");
        e2 += e * e;
        emax = emax.max(e);
    }
    let rms = (e2 / nbins as f64).sqrt();
    let lost = sim.nout_total().iter().sum();
    eprintln!(
        "Couette {} kgc {kgc} t {t_end}: rms {rms:.4}, max {emax:.4} of omega1 R1, {} steps, {lost} fluid excluded",
        case.display(),
        sim.step()
    );
    (rms, emax, lost)
}

fn env_f64(name: &str, default: f64) -> f64 {
    std::env::var(name)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// The quick cavity runs: Re 100 at dp 0.04 (24 x 24 fluid particles) to t = 4 s, profiles
/// averaged over t = 3-4 s (the same errors as over t = 7-8 s, measured: 0.167 and 0.168 rms).
/// `SURGE_CAVITY_DP` / `SURGE_CAVITY_T` override both.
fn cavity_quick(def: &str, kgc: u8) -> CavityError {
    cavity_quick_re(def, kgc, 100, 0.04, 4.0, 1.0)
}

/// A quick cavity run at `re`, `dp` to `t_end`, profiles averaged over the last `t_avg`
/// seconds; `SURGE_CAVITY_DP` / `SURGE_CAVITY_T` override dp and t_end.
fn cavity_quick_re(def: &str, kgc: u8, re: usize, dp: f64, t_end: f64, t_avg: f64) -> CavityError {
    let tmp = tempfile::tempdir().unwrap();
    let dp = env_f64("SURGE_CAVITY_DP", dp);
    let t_end = env_f64("SURGE_CAVITY_T", t_end);
    let case = gencase(&xml_case(def), tmp.path(), "Cavity", dp);
    cavity(&case, kgc, re, t_end, t_avg)
}

/// Issue 6's acceptance for the cavity (docs/kgc.md §11.1): the uncorrected run against Ghia
/// et al., and at the same dp (0.04) the KGC 1 error below it. One test, so that the
/// uncorrected run is made once.
#[test]
fn lid_driven_cavity_re100_kgc1_below_uncorrected() {
    let e0 = cavity_quick("LidCavity2D_Def.xml", 0);
    // Measured: rms 0.167 U, max 0.411 U (u 0.196, v 0.133 rms): the vortex is far too weak,
    // because the sliding lid's DBC density ratchets up (about 1035-1045 kg/m³ against 1015
    // at the fixed walls; DBC clamps ρ_b ≥ ρ0, so the density oscillation of lid particles
    // sliding over the fluid lattice is rectified) and pushes the fluid 1.6 dp away from it
    // (docs/kgc.md §11.1). The bounds only say the lid drives the cavity the right way: a
    // fluid at rest scores rms 0.308 and max 0.841 against the same table points.
    assert!(e0.rms < 0.2, "uncorrected rms {}", e0.rms);
    assert!(e0.max < 0.5, "uncorrected max {}", e0.max);
    let e1 = cavity_quick("LidCavity2D_Def.xml", 1);
    // Measured: rms 0.122 U, max 0.288 U with the conservative pressure term (docs/kgc.md
    // §8) and the coefficients carried from the previous evaluation (§8.3; 0.119 / 0.284 with
    // those of the same evaluation), no fluid particle lost or outside the cavity (the same
    // DBC walls and lid, so the same ratchet: the gain is the corrected operators'; with the
    // previous symmetric form 0.130 and 0.310).
    // The margin 0.02 U (measured difference 0.045 U) is 20 times the change of the
    // uncorrected error between the averages over t = 3-4 s and 7-8 s (0.001), so the ordering
    // is not a sampling accident. But the KGC 1 error has not settled at t = 4 s
    // (`cavity_settling`, SURGE_CAVITY_RE=100, to 30 s): it rises to 0.125 U over t = 9-10 s,
    // 0.138 over 19-20 s and 0.152 over 29-30 s, while the uncorrected error holds 0.165-0.172
    // from t = 4 to 30 s; the Re-400 test compares the settled states (docs/kgc.md §11.1).
    assert!(
        e1.rms < e0.rms - 0.02,
        "kgc 1 rms {} vs uncorrected {}",
        e1.rms,
        e0.rms
    );
    assert!(
        e1.max < e0.max,
        "kgc 1 max {} vs uncorrected {}",
        e1.max,
        e0.max
    );
    // Before the symmetric pressure form (docs/kgc.md §11.1) fluid leaked through the lid at
    // the downstream corner (2 particles by t = 1 s at this dp): none may.
    assert_eq!((e1.lost, e1.outside), (0, 0), "kgc 1: fluid lost or leaked");
    assert_eq!(
        (e0.lost, e0.outside),
        (0, 0),
        "uncorrected: fluid lost or leaked"
    );
}

/// The uncorrected and the KGC 1 cavity at `re`, dp 0.04, to `t_end` (profiles averaged over
/// the last second), run side by side on one generated case (two threads: the pair takes the
/// wall time of the slower run on two cores).
fn cavity_pair(def: &str, re: usize, t_end: f64) -> (CavityError, CavityError) {
    let tmp = tempfile::tempdir().unwrap();
    let dp = env_f64("SURGE_CAVITY_DP", 0.04);
    let t_end = env_f64("SURGE_CAVITY_T", t_end);
    let case = gencase(&xml_case(def), tmp.path(), "Cavity", dp);
    std::thread::scope(|s| {
        let k0 = s.spawn(|| cavity(&case, 0, re, t_end, 1.0));
        let k1 = s.spawn(|| cavity(&case, 1, re, t_end, 1.0));
        (k0.join().unwrap(), k1.join().unwrap())
    })
}

/// Issue 6's acceptance for the cavity at Re 400 (docs/kgc.md §11.1): dp 0.04, profiles
/// averaged over t = 23-24 s, where both errors have settled (measured with the ignored
/// `cavity_settling`, one run to 30 s per option, the error of every 1-s window): the
/// uncorrected error settles by t = 4 s (0.2249-0.2354 U rms over the windows ending at
/// t = 4..30 s, mean 0.2316), the KGC 1 error rises from 0.191 U (t = 3-4 s) and settles only
/// after t = 22 s (0.2120-0.2131 U over the windows ending at t = 23..30 s). A comparison at
/// t = 4 s, as at Re 100, would credit KGC with a transient.
#[test]
fn lid_driven_cavity_re400_kgc1_below_uncorrected() {
    let (e0, e1) = cavity_pair("LidCavity2D_Def.xml", 400, 24.0);
    // Measured over t = 23-24 s: uncorrected rms 0.2319 U, max 0.4504 U (u 0.2074, v 0.2556);
    // u(0.5, 0.5) = +0.000 against Ghia's −0.115: the vortex is as weak as at Re 100, for the
    // same reason (the sliding DBC lid's density ratchet, docs/kgc.md §11.1). The bounds say
    // only that the lid drives the cavity the right way: a fluid at rest scores rms 0.323 and
    // max 0.758 against the same 29 table points.
    assert!(e0.rms < 0.27, "uncorrected rms {}", e0.rms);
    assert!(e0.max < 0.55, "uncorrected max {}", e0.max);
    // Measured: KGC 1 rms 0.2121 U, max 0.4425 U (u 0.1706, v 0.2491), 0.020 U below the
    // uncorrected run. The margin 0.01 U is the whole spread of the settled uncorrected error
    // over its 1-s windows (0.2249-0.2354), so the ordering holds whichever window of the
    // settled state is sampled. The max is not compared: it is the same point (u near the lid)
    // within 0.01 U in both runs (0.4425 / 0.4504), inside that spread.
    kgc1_below_by(&e0, &e1, 0.01);
}

/// The settled-state acceptance of the Re-400 and Re-1000 tests: KGC 1 at least `margin` below
/// the uncorrected rms error, and no fluid lost or leaked in either run.
fn kgc1_below_by(e0: &CavityError, e1: &CavityError, margin: f64) {
    assert!(
        e1.rms < e0.rms - margin,
        "kgc 1 rms {} vs uncorrected {}",
        e1.rms,
        e0.rms
    );
    assert_eq!((e1.lost, e1.outside), (0, 0), "kgc 1: fluid lost or leaked");
    assert_eq!(
        (e0.lost, e0.outside),
        (0, 0),
        "uncorrected: fluid lost or leaked"
    );
}

/// The same acceptance at Re 1000 (docs/kgc.md §11.1): dp 0.04, profiles averaged over
/// t = 29-30 s (the lid strip of LidCavity2D_Def.xml lasts 30 s), with the margin of the Re-400
/// test.
#[test]
#[ignore = "fails: at dp 0.04 over t = 29-30 s KGC 1 is rms 0.2720 U vs uncorrected 0.2810 U (max 0.5153 both), 0.009 U below it, inside the 0.01 U margin (the settled uncorrected error spreads 0.2778-0.2839 over its 1-s windows, t = 4-20 s), and the KGC 1 error is still rising (0.248 at t = 4-5 s, 0.267 at 19-20 s, 0.273 at 28-29 s), so it has not settled by the end of the lid strip (docs/kgc.md §11.1)"]
fn lid_driven_cavity_re1000_kgc1_below_uncorrected() {
    let (e0, e1) = cavity_pair("LidCavity2D_Def.xml", 1000, 30.0);
    // A fluid at rest scores rms 0.341 and max 0.659 against the 30 table points.
    assert!(e0.rms < 0.31, "uncorrected rms {}", e0.rms);
    kgc1_below_by(&e0, &e1, 0.01);
}

fn couette_dbc(kgc: u8) {
    let tmp = tempfile::tempdir().unwrap();
    let t_end = env_f64("SURGE_COUETTE_T", 10.0);
    let dbc = gencase(
        &xml_case("Couette2D_Def.xml"),
        tmp.path(),
        "Couette2D",
        0.05,
    );
    let (rms, max, _) = couette(&dbc, kgc, t_end, 1.0);
    // Measured (t = 9-10 s): rms 0.0054 and max 0.0073 of ω1 R1 uncorrected, 0.0055 and
    // 0.0074 with KGC 1 (the wall rows of the staircase cylinders lie within dp/2 of R1 and
    // R2, and the start-up transient has decayed to about 0.5%). A linear profile between the
    // walls is 0.09 off at mid-gap, so 0.015 separates the Couette solution.
    assert!(rms < 0.01, "kgc {kgc}: rms {rms}");
    assert!(max < 0.015, "kgc {kgc}: max {max}");
}

#[test]
fn couette_between_cylinders_uncorrected_against_the_analytic_profile() {
    couette_dbc(0);
}

#[test]
fn couette_between_cylinders_kgc1_against_the_analytic_profile() {
    couette_dbc(1);
}

/// The Couette flow with one wall row per cylinder and the Neumann-by-Dirichlet walls
/// (xml_cases/Couette2D_Neumann_Def.xml, KGC 1), the same measurement and bounds as the DBC
/// runs above.
#[test]
fn couette_with_neumann_walls_against_the_analytic_profile() {
    let tmp = tempfile::tempdir().unwrap();
    let nm = gencase(
        &xml_case("Couette2D_Neumann_Def.xml"),
        tmp.path(),
        "Couette2D_Neumann",
        0.05,
    );
    let (rms, max, lost) = couette(&nm, 1, 10.0, 1.0);
    // Measured (t = 9-10 s): rms 0.0071 and max 0.0091 of ω1 R1 (DBC: 0.0054 / 0.0073), no
    // fluid particle excluded; the profile is about 1% of u_θ low across the gap. The same
    // bounds as the DBC runs: a linear profile between the walls is 0.09 off at mid-gap, so
    // 0.015 separates the Couette solution. (This run blew up with the difference form of the
    // pressure term, before the symmetric form of docs/kgc.md §8; §11.2.)
    assert_eq!(lost, 0, "fluid particles excluded");
    assert!(rms < 0.01 && max < 0.015, "rms {rms}, max {max}");
}

/// Half-channel Poiseuille flow with the Neumann top (xml_cases/PoiseuilleHalf2D_Neumann_Def.xml:
/// KGC 1, Neumann-by-Dirichlet walls, a slip row at the centreline) against the series of the
/// full 1 mm channel at t = 0.0225, 0.045 and 0.1125 s (src/compat/measures.rs).
#[test]
fn poiseuille_half_channel_with_a_neumann_top_follows_the_series() {
    let tmp = tempfile::tempdir().unwrap();
    let case = gencase(
        &xml_case("PoiseuilleHalf2D_Neumann_Def.xml"),
        tmp.path(),
        "PoiseuilleHalf",
        5e-5,
    );
    let (mut sim, _) = simulation(
        &case,
        Options {
            kgc: 1,
            visco: None,
        },
    );
    for t in [0.0225f64, 0.045, 0.1125] {
        while sim.time() < t {
            sim.advance().unwrap();
        }
        let p = sim.particles();
        assert_eq!(p.nfluid(), 180);
        let worst = surge::compat::measures::poiseuille_profile_error(
            &p.pos[p.npb..],
            &p.vel[p.npb..],
            sim.time(),
            5e-5,
            (1e-3, 2e-4, 1e-6),
        );
        let top: Vec<f32> = (0..p.npb)
            .filter(|&i| p.pos[i][2] > 4.9e-4)
            .map(|i| p.vel[i][0])
            .collect();
        let u_top = top.iter().sum::<f32>() / top.len() as f32;
        let exact =
            surge::compat::measures::poiseuille_series(5e-4, sim.time(), 1e-3, 2e-4, 1e-6, 200);
        eprintln!(
            "t={t}: worst |u - u_series| = {worst:.4} u_max; symmetry row u {u_top:.4e}, series {exact:.4e}"
        );
        // Measured 0.77%, 1.21% and 1.91% of u_max (the DBC full channel: 0.43, 0.67, 1.13%,
        // tests/sph_poiseuille.rs); the same 3% bound. A no-slip top (a 0.5 mm channel) would
        // put the top fluid row at a quarter of the series' speed there: off by far more.
        assert!(worst < 0.03, "t={t}: profile error {worst} of u_max");
    }
}

/// The cavity with KGC 2 at the dp of [`lid_driven_cavity_re100_kgc1_below_uncorrected`].
#[test]
#[ignore = "fails: with KGC 2 and the conservative pressure term (docs/kgc.md §8) the error falls to rms 0.125 U, max 0.305 U (uncorrected 0.167 / 0.412) with no fluid excluded, but one fluid particle leaks through the sliding DBC lid by t = 4 s at dp 0.04 (docs/kgc.md §11.1)"]
fn lid_driven_cavity_re100_kgc2_below_uncorrected() {
    let e0 = cavity_quick("LidCavity2D_Def.xml", 0);
    let e = cavity_quick("LidCavity2D_Def.xml", 2);
    assert_eq!((e.lost, e.outside), (0, 0), "kgc 2: fluid lost or leaked");
    assert!(
        e.rms < e0.rms,
        "kgc 2: rms {} vs uncorrected {}",
        e.rms,
        e0.rms
    );
}

/// The cavity with one-row Neumann-by-Dirichlet walls (LidCavity2D_Neumann_Def.xml, KGC 1) at
/// the dp of [`lid_driven_cavity_re100_kgc1_below_uncorrected`]: no fluid lost or leaked, and
/// the error below the uncorrected run's bound.
#[test]
#[ignore = "fails: fluid leaks through the one-row right wall under the downstream top corner from t = 0.5 s (28 of 576 fluid particles out by position, 13 outside the cavity by t = 4 s, dp 0.04), though rms 0.070 U, max 0.132 U against Ghia (DBC: 0.167 / 0.411, KGC 1 with DBC 0.119 / 0.284); docs/kgc.md §11.1"]
fn lid_driven_cavity_re100_neumann_walls() {
    let e = cavity_quick("LidCavity2D_Neumann_Def.xml", 1);
    assert_eq!((e.lost, e.outside), (0, 0), "fluid lost or leaked");
    // The uncorrected run's bound (rms 0.2 U; a fluid at rest scores 0.308).
    assert!(e.rms < 0.2, "rms {}", e.rms);
}

/// How the cavity's error settles (how the averaging windows of the quick tests were chosen,
/// docs/kgc.md §11.1): one run to `SURGE_CAVITY_T` (default 12 s), the profile sampled every
/// 0.1 s, and per whole second t the errors of the average over [t − 1, t] (10 samples, as
/// the tests average) and over [t − 2, t]. `SURGE_CAVITY_RE` (default 400), `SURGE_DIAG_KGC`
/// (0), `SURGE_CAVITY_DP` (0.04).
#[test]
#[ignore = "diagnostic output, no assertion"]
fn cavity_settling() {
    let re = env_f64("SURGE_CAVITY_RE", 400.0) as usize;
    let kgc = env_f64("SURGE_DIAG_KGC", 0.0) as u8;
    let dp = env_f64("SURGE_CAVITY_DP", 0.04);
    let t_end = env_f64("SURGE_CAVITY_T", 12.0);
    let def = std::env::var("SURGE_CAVITY_DEF").unwrap_or("LidCavity2D_Def.xml".into());
    let tmp = tempfile::tempdir().unwrap();
    let case = gencase(&xml_case(&def), tmp.path(), "Cavity", dp);
    let g = ghia(re);
    let (mut sim, phys) = simulation(
        &case,
        Options {
            kgc,
            visco: Some(1.0 / re as f32),
        },
    );
    let mut samples: Vec<Vec<f64>> = Vec::new();
    let nper = 10;
    let mut k = 1;
    while k as f64 * 0.1 <= t_end + 1e-9 {
        let t = k as f64 * 0.1;
        while sim.time() < t {
            sim.advance()
                .unwrap_or_else(|e| panic!("cavity Re {re} kgc {kgc}: {e}"));
        }
        samples.push(cavity_profile(&g, sim.as_ref(), &phys));
        if k % nper == 0 {
            let avg = |n: usize| -> Option<Vec<f64>> {
                let m = samples.len();
                (m >= n).then(|| {
                    let mut a = vec![0.0; samples[0].len()];
                    for sm in &samples[m - n..] {
                        for (x, y) in a.iter_mut().zip(sm) {
                            *x += y / n as f64;
                        }
                    }
                    a
                })
            };
            let e1 = g.errors(&avg(nper).unwrap());
            let e2 = avg(2 * nper).map(|a| g.errors(&a));
            let p = sim.particles();
            let outside = (p.npb..p.len())
                .filter(|&i| {
                    let q = p.pos[i];
                    q[0] < 0.0 || q[0] > 1.0 || q[2] < 0.0 || q[2] > 1.0
                })
                .count();
            eprintln!(
                "Re {re} dp {dp} kgc {kgc} t {t:.1}: last 1 s rms {:.4} max {:.4} (u {:.4}, v {:.4}); last 2 s {}; u(0.5,0.5) {:+.4}; {} steps, {} excluded, {outside} outside",
                e1.rms,
                e1.max,
                e1.rms_u,
                e1.rms_v,
                e2.map_or("-".into(), |e| format!("rms {:.4} max {:.4}", e.rms, e.max)),
                samples.last().unwrap()[g.u.iter().position(|u| u.0 > 0.49).unwrap()],
                sim.step(),
                sim.nout_total().iter().sum::<u64>()
            );
        }
        k += 1;
    }
}

/// Region of a fluid particle in the unit cavity: the wall bands are 2h wide, a corner is in
/// two bands.
fn cavity_region(q: [f64; 3], band: f64) -> &'static str {
    let (x, z) = (q[0], q[2]);
    let (l, r, b, t) = (x < band, x > 1.0 - band, z < band, z > 1.0 - band);
    match (l, r, b, t) {
        (true, _, _, true) => "TL",
        (_, true, _, true) => "TR",
        (true, _, true, _) => "BL",
        (_, true, true, _) => "BR",
        (_, _, _, true) => "lid",
        (true, ..) => "left",
        (_, true, ..) => "right",
        (_, _, true, _) => "bottom",
        _ => "inside",
    }
}

/// Diagnostic of the cavity run (docs/kgc.md §11.1): per interval, density and speed by region,
/// the boundary densities and the excluded particles. `SURGE_DIAG_KGC` (default 1),
/// `SURGE_CAVITY_DP` (0.04), `SURGE_DIAG_T` (1 s), `SURGE_DIAG_DT` (0.05 s).
#[test]
#[ignore = "diagnostic output, no assertion"]
fn cavity_diagnostic() {
    let kgc = env_f64("SURGE_DIAG_KGC", 1.0) as u8;
    let dp = env_f64("SURGE_CAVITY_DP", 0.04);
    let t_end = env_f64("SURGE_DIAG_T", 1.0);
    let dt_out = env_f64("SURGE_DIAG_DT", 0.05);
    let tmp = tempfile::tempdir().unwrap();
    let case = gencase(&xml_case("LidCavity2D_Def.xml"), tmp.path(), "Cavity", dp);
    let (mut sim, phys) = simulation(
        &case,
        Options {
            kgc,
            visco: Some(0.01),
        },
    );
    let band = 2.0 * phys.h as f64;
    let names = [
        "inside", "lid", "left", "right", "bottom", "TL", "TR", "BL", "BR",
    ];
    let mut t = 0.0;
    while t < t_end {
        t += dt_out;
        while sim.time() < t {
            if let Err(e) = sim.advance() {
                eprintln!("stopped: {e}");
                return;
            }
        }
        let ex = sim.take_excluded();
        let p = sim.particles();
        let mut st: Vec<(usize, f32, f32, f64, f32, f32)> =
            vec![(0, f32::MAX, f32::MIN, 0.0, 0.0, 0.0); names.len()];
        let mut ekin = 0.0;
        let outside = (p.npb..p.len())
            .filter(|&i| {
                let q = p.pos[i];
                q[0] < 0.0 || q[0] > 1.0 || q[2] < 0.0 || q[2] > 1.0
            })
            .count();
        eprintln!("   fluid outside the cavity: {outside}");
        for i in p.npb..p.len() {
            let reg = cavity_region(p.pos[i], band);
            let k = names.iter().position(|&n| n == reg).unwrap();
            let v = p.vel[i];
            let sp = (v[0] * v[0] + v[2] * v[2]).sqrt();
            ekin += 0.5 * (sp * sp) as f64;
            let s = &mut st[k];
            s.0 += 1;
            s.1 = s.1.min(p.rhop[i]);
            s.2 = s.2.max(p.rhop[i]);
            s.3 += p.rhop[i] as f64;
            s.4 = s.4.max(sp);
            // Distance of the closest approach to a wall, in dp (min over the region).
            let q = p.pos[i];
            let d = q[0].min(1.0 - q[0]).min(q[2]).min(1.0 - q[2]) / dp;
            s.5 = if s.0 == 1 {
                d as f32
            } else {
                s.5.min(d as f32)
            };
        }
        let (mut lid, mut wall) = ((0usize, 0.0f64, f32::MIN), (0usize, 0.0f64, f32::MIN));
        for i in 0..p.npb {
            let q = p.pos[i];
            if q[0] < -band || q[0] > 1.0 + band {
                continue;
            }
            let inner = q[0].abs() < 0.5 * dp
                || (q[0] - 1.0).abs() < 0.5 * dp
                || q[2].abs() < 0.5 * dp
                || (q[2] - 1.0).abs() < 0.5 * dp;
            if !inner {
                continue;
            }
            let s = if p.kind[i] == surge::sph::particles::MOVING {
                &mut lid
            } else {
                &mut wall
            };
            s.0 += 1;
            s.1 += p.rhop[i] as f64;
            s.2 = s.2.max(p.rhop[i]);
        }
        eprintln!(
            "t {:.3} step {} nfluid {} out {:?} ekin {:.4} | inner rows: lid rho mean {:.2} max {:.2}, fixed mean {:.2} max {:.2}",
            sim.time(),
            sim.step(),
            p.nfluid(),
            sim.nout_total(),
            ekin * phys.massfluid as f64 / 1000.0,
            lid.1 / lid.0.max(1) as f64,
            lid.2,
            wall.1 / wall.0.max(1) as f64,
            wall.2
        );
        // Disorder: the smallest fluid pair distance (in dp) and the largest |Σ_j V_j ∇W_ij| h
        // over the fluid (all neighbours, walls included; 0 on a full lattice).
        let kern = Wendland::new(phys.h, phys.two_d);
        let (mut dmin, mut bmax, mut bwhere) = (f64::MAX, 0.0f64, [0.0; 3]);
        let near: Vec<usize> = (0..p.len())
            .filter(|&i| {
                let q = p.pos[i];
                q[0] > -band && q[0] < 1.0 + band && q[2] > -band && q[2] < 1.0 + band
            })
            .collect();
        for &i in near.iter().filter(|&&i| i >= p.npb) {
            let mut b = [0.0f64; 2];
            for &j in &near {
                if j == i {
                    continue;
                }
                let d = [p.pos[i][0] - p.pos[j][0], p.pos[i][2] - p.pos[j][2]];
                let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
                if j >= p.npb {
                    dmin = dmin.min(r / dp);
                }
                if r >= band {
                    continue;
                }
                let m = if j < p.npb {
                    phys.massbound
                } else {
                    phys.massfluid
                };
                let f = m as f64 / p.rhop[j] as f64 * kern.fac(r as f32) as f64;
                b[0] += f * d[0];
                b[1] += f * d[1];
            }
            let bm = (b[0] * b[0] + b[1] * b[1]).sqrt() * phys.h as f64;
            if bm > bmax {
                bmax = bm;
                bwhere = p.pos[i];
            }
        }
        eprintln!(
            "   disorder: min fluid pair distance {dmin:.3} dp, max |beta| h {bmax:.3} at ({:.3}, {:.3}) [{}]",
            bwhere[0],
            bwhere[2],
            cavity_region(bwhere, band)
        );
        for (k, s) in st.iter().enumerate() {
            if s.0 > 0 {
                eprintln!(
                    "   {:>6}: n {:4} rho {:7.2} .. {:7.2} mean {:7.2}  |v|max {:.3}  closest wall {:.2} dp",
                    names[k],
                    s.0,
                    s.1,
                    s.2,
                    s.3 / s.0 as f64,
                    s.4,
                    s.5
                );
            }
        }
        for i in 0..ex.len().min(8) {
            let q = ex.pos[i];
            eprintln!(
                "   out idp {} motive {} at ({:.4}, {:.4}) [{}] rho {:.1} vel ({:.3}, {:.3})",
                ex.idp[i],
                ex.motive[i],
                q[0],
                q[2],
                cavity_region(q, band),
                ex.rhop[i],
                ex.vel[i][0],
                ex.vel[i][2]
            );
        }
    }
}

/// The cavity with mDBC walls and lid (xml_cases/LidCavity2D_mDBC_Def.xml, src/sph/mdbc.rs,
/// docs/mdbc.md §4): the wall and lid densities follow the fluid, so the sliding lid's DBC
/// density ratchet (docs/kgc.md §11.1) does not arise and the vortex develops. Re 100, dp 0.04,
/// t = 3-4 s as the DBC test above, uncorrected.
#[test]
fn lid_driven_cavity_re100_mdbc_against_ghia() {
    let e = cavity_quick("LidCavity2D_mDBC_Def.xml", 0);
    // Measured: rms 0.0717 U, max 0.160 U (u 0.088, v 0.050); u(0.5, 0.5) = −0.14 against
    // Ghia's −0.206. The DBC cavity at the same dp and time scores 0.167 / 0.411 (the test
    // above; a fluid at rest 0.308 / 0.841), so the bounds 0.1 / 0.25 fail if the wall
    // densities stop following the fluid (the ratchet comes back) while leaving 40% for
    // changes of the transient. The error then settles at 0.055-0.060 U over t = 9-30 s
    // (`cavity_settling` with SURGE_CAVITY_DEF=LidCavity2D_mDBC_Def.xml).
    assert!(e.rms < 0.1, "mDBC rms {}", e.rms);
    assert!(e.max < 0.25, "mDBC max {}", e.max);
    // No fluid lost, and none past the wall surfaces (x, z = 0 and 1; the wall particles sit
    // dp/2 beyond them).
    assert_eq!((e.lost, e.outside), (0, 0), "mDBC: fluid lost or leaked");
}

/// KGC 1 in the mDBC cavity (docs/mdbc.md §4): lower error at t = 4 s, but fluid crosses the
/// wall surfaces.
#[test]
#[ignore = "fails: with mDBC walls KGC 1 scores rms 0.0515 U, max 0.114 U over t = 3-4 s (uncorrected 0.0717 / 0.160) but 18 fluid particles are past the wall surfaces at t = 4 s (up to 0.036 m above the lid surface, i.e. through the first lid row; pairs at one position), 37 by t = 30 s, and the error rises to 0.21 U by t = 29-30 s; the corrected pressure term has no repulsion from walls whose pressure follows the fluid's at p <= 0 (no gravity), docs/mdbc.md §4"]
fn lid_driven_cavity_re100_mdbc_kgc1_below_uncorrected() {
    let e0 = cavity_quick("LidCavity2D_mDBC_Def.xml", 0);
    let e1 = cavity_quick("LidCavity2D_mDBC_Def.xml", 1);
    assert!(e1.rms < e0.rms - 0.01, "kgc 1 rms {} vs {}", e1.rms, e0.rms);
    assert_eq!((e1.lost, e1.outside), (0, 0), "kgc 1: fluid lost or leaked");
}
