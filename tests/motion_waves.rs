//! Regular waves from a piston (formulation spec §10.4) in the 2D flat-bottom tank of
//! xml_cases/PistonWaves2D_Def.xml, run through the solver's own loading path (Case.xml +
//! Case.bi4, `check_supported` → motion driver, wave paddle and damping zone):
//!
//! * the piston particles follow the closed-form paddle signal X(t) of the spec;
//! * the wave height at a gauge 2 wavelengths from the paddle, averaged over 4 periods after
//!   the ramp, matches the Biesel target H = S·(H/S)(kd) with H/S from
//!   ../shared/validation/biesel_transfer_functions.csv and S the stroke measured on the piston;
//! * the wave period at the gauge is the paddle period within 2%.
//!
//! The free surface at the gauge is found as GenCase/DualSPHysics SWL gauges do (spec §11):
//! walking up a vertical line, the first point where the kernel sum Σ V_j W drops below 0.4 (the
//! 2D mass limit 0.4·massfluid divided by massfluid).
mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use surge::cli::run::check_supported;
use surge::io::solver_case::{LoadedCase, load_case};
use surge::sph::config::RunConfig;
use surge::sph::kernel::{Kernel, Wendland};
use surge::sph::particles::{MOVING, Particles};
use surge::sph::sim::Physical;
use surge::sph::{Stepper, build};

fn gencase(def: &Path, out: &Path) {
    let o = Command::new(env!("CARGO_BIN_EXE_surge"))
        .args(["gencase", def.to_str().unwrap(), out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "gencase: {}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The simulation exactly as `surge run` builds it (cli/run/mod.rs), with the case's specials.
fn simulation(mut case: LoadedCase) -> (Box<dyn Stepper>, Physical) {
    let (_warnings, specials) = check_supported(&case).unwrap();
    let c = case.constants.clone();
    let mut cfg = RunConfig::from_parameters(&case.parameters, c.cflnumber as f64).unwrap();
    cfg.dt_ini = case.dt_ini();
    cfg.dt_min = case.dt_min();
    let map = case.map_limits().unwrap();
    let p = case.take_particles().unwrap();
    let phys = case.physical();
    let mut sim = build(cfg, phys, p, map, 0.0).unwrap();
    sim.set_specials(specials.motion, specials.damping);
    (sim, phys)
}

/// Free-surface elevation at x (spec §11 `swl` gauge: Σ V W < 0.4 walking up from z0).
fn surface(p: &Particles, k: &Wendland, phys: &Physical, x: f64, z0: f64, z1: f64) -> f64 {
    let h2 = 2.0 * phys.h as f64;
    let near: Vec<([f64; 3], f64)> = (p.npb..p.len())
        .filter(|&i| (p.pos[i][0] - x).abs() < h2)
        .map(|i| (p.pos[i], phys.massfluid as f64 / p.rhop[i] as f64))
        .collect();
    let m = |z: f64| -> f64 {
        near.iter()
            .map(|(q, v)| {
                let r = ((q[0] - x).powi(2) + (q[2] - z).powi(2)).sqrt();
                if r < h2 {
                    v * k.w(r as f32) as f64
                } else {
                    0.0
                }
            })
            .sum()
    };
    let dz = phys.dp / 20.0;
    let (mut z, mut mz) = (z0, m(z0));
    assert!(
        mz > 0.4,
        "the gauge start point z0={z0} must be in the water"
    );
    while z < z1 {
        let (zn, mn) = (z + dz, m(z + dz));
        if mn < 0.4 {
            return z + dz * (mz - 0.4) / (mz - mn);
        }
        (z, mz) = (zn, mn);
    }
    z1
}

/// Zero up-crossing analysis: (mean height, mean period, number of waves).
fn waves(t: &[f64], eta: &[f64]) -> (f64, f64, usize) {
    let mean = eta.iter().sum::<f64>() / eta.len() as f64;
    let mut ups = Vec::new();
    for i in 1..t.len() {
        let (a, b) = (eta[i - 1] - mean, eta[i] - mean);
        if a < 0.0 && b >= 0.0 {
            ups.push((i, t[i - 1] + (t[i] - t[i - 1]) * (-a) / (b - a)));
        }
    }
    let mut hs = Vec::new();
    for w in ups.windows(2) {
        let seg = &eta[w[0].0..w[1].0];
        let hi = seg.iter().cloned().fold(f64::MIN, f64::max);
        let lo = seg.iter().cloned().fold(f64::MAX, f64::min);
        hs.push(hi - lo);
    }
    let n = hs.len();
    let period = (ups[n].1 - ups[0].1) / n as f64;
    (hs.iter().sum::<f64>() / n as f64, period, n)
}

/// H/S of a piston at kd from the validation table (kd must be one of its rows).
fn biesel_table(kd: f64) -> f64 {
    let path = common::shared().join("validation/biesel_transfer_functions.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    for l in text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("kh"))
    {
        let v: Vec<f64> = l.split(',').map(|x| x.trim().parse().unwrap()).collect();
        if (v[0] - kd).abs() < 1e-9 {
            return v[1];
        }
    }
    panic!("kd={kd} is not a row of {}", path.display());
}

#[test]
fn piston_waves_match_biesel() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join(format!("surge_piston_{}", std::process::id()));
    let casepath = dir.join("PistonWaves2D");
    gencase(&root.join("xml_cases/PistonWaves2D_Def"), &casepath);
    let case = load_case(&casepath).unwrap();
    let npiston0: Vec<(u32, f64)> = case
        .idp
        .iter()
        .zip(&case.pos)
        .filter(|(i, _)| case.kind_of(**i) as u8 == MOVING)
        .map(|(i, q)| (*i, q[0]))
        .collect();
    let (mut sim, phys) = simulation(case);
    let k = Wendland::new(phys.h, true);
    // Wave of the case: d = 0.4, kd = 1.5, T from the dispersion relation; H = 0.06, ramp 1T.
    let (depth, kd, period, height) = (0.4, 1.5, 1.088852, 0.06);
    let wavelength = 2.0 * std::f64::consts::PI * depth / kd;
    let omega = 2.0 * std::f64::consts::PI / period;
    // The paddle solves the dispersion relation for the XML period (7 digits, so kd = 1.5 to
    // 1e-6); its stroke uses that kd (dispersion and transfer function are checked against the
    // validation table in motion::biesel).
    let kd_paddle = surge::motion::biesel::wave_number(omega, depth, 9.81) * depth;
    assert!((kd_paddle - kd).abs() < 1e-5);
    let stroke_design = height / surge::motion::biesel::piston_transfer(kd_paddle);
    let xg = 3.35; // 2 L from the paddle
    assert!((xg - 2.0 * wavelength).abs() < 0.01);
    // Full-height waves reach the gauge after the ramp (1T) plus 2L at the group velocity
    // c_g = n c, n = ½(1 + 2kd/sinh 2kd) = 0.650 → 1.00 m/s: about 4.45 s. Measure 4.5
    // periods from 4.8 s (4 waves between zero up-crossings).
    let cg = 0.5 * (1.0 + 2.0 * kd / (2.0 * kd).sinh()) * wavelength / period;
    let (t_a, t_b) = (4.8, 4.8 + 4.5 * period);
    let dt_s = 0.01;
    let (mut ts, mut eta) = (Vec::new(), Vec::new());
    let (mut xmin, mut xmax) = (f64::MAX, f64::MIN);
    let mut worst_piston = 0.0f64;
    let mut t_next = 0.1;
    while sim.time() < t_b {
        sim.advance().unwrap();
        let t = sim.time();
        if t < t_next {
            continue;
        }
        t_next += dt_s;
        let p = sim.particles();
        // Piston particles: displacement against the closed form X(t) = f_ramp A sin(ωt).
        let tau = t / period;
        let f = if tau < 1.0 {
            1.0 - (1.0 - tau).powi(3) * (1.0 + 3.0 * tau)
        } else {
            1.0
        };
        let x_exact = f * 0.5 * stroke_design * (omega * t).sin();
        let mut n = 0;
        for i in 0..p.npb {
            if p.kind[i] == MOVING {
                let x0 = npiston0.iter().find(|(id, _)| *id == p.idp[i]).unwrap().1;
                worst_piston = worst_piston.max((p.pos[i][0] - x0 - x_exact).abs());
                if n == 0 && t > period + 0.5 {
                    xmin = xmin.min(p.pos[i][0] - x0);
                    xmax = xmax.max(p.pos[i][0] - x0);
                }
                n += 1;
            }
        }
        assert_eq!(n, 112, "all piston particles stay");
        if t >= t_a {
            ts.push(t);
            eta.push(surface(p, &k, &phys, xg, 0.2, 0.7) - depth);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    let stroke = xmax - xmin;
    // The sampled extremes (every 0.01 s, T/109) see the stroke to 1 - cos(π/109) = 0.04%.
    assert!(
        (stroke - stroke_design).abs() < 1e-3 * stroke_design,
        "stroke {stroke} vs {stroke_design}"
    );
    let target = stroke * biesel_table(kd);
    // SPH loses wave height on the way: the artificial viscosity acts as a kinematic viscosity
    // ν = α h c0 / 8 in 2D (Monaghan 2005; α = Visco = 0.01), and linear waves decay by exp(−2νk²t) (Lamb 1932,
    // §348), i.e. by exp(−2νk² x / c_g) over the distance x to the gauge: 4.7% here.
    let nu = 0.01 * phys.h as f64 * phys.cs0 as f64 / 8.0;
    let k = kd / depth;
    // The paddle face is at x = 0.0125 m at rest: the distance is xg to 0.4%.
    let decay = (-2.0 * nu * k * k * xg / cg).exp();
    let expected = target * decay;
    let (hm, tm, n) = waves(&ts, &eta);
    eprintln!(
        "piston off its closed form by {worst_piston:e} m; stroke {stroke:.5} m, Biesel target H = {target:.5} m, with viscous decay {expected:.5} m; measured H = {hm:.5} m ({:+.1}% of Biesel, {:+.1}% of the decayed target), T = {tm:.4} s ({:+.2}%), {n} waves",
        100.0 * (hm / target - 1.0),
        100.0 * (hm / expected - 1.0),
        100.0 * (tm / period - 1.0)
    );
    // The piston moves by the closed form (f64 positions; 1e-9 m covers the accumulated
    // rounding of some 10^4 increments).
    assert!(
        worst_piston < 1e-9,
        "piston off its closed form by {worst_piston} m"
    );
    assert!(n >= 4, "{n} waves");
    assert!((tm / period - 1.0).abs() < 0.02, "period {tm} vs {period}");
    // ±10% of the decayed target: the decay model leaves out the dissipation of the density
    // diffusion term and of particle disorder at this coarse resolution (H/dp = 2.4, 16 rows
    // in the depth), and the damping zone reflects some of the wave (a reflection coefficient R
    // changes the local height by up to ±R; a few % for absorbers of about one wavelength).
    assert!(
        (hm / expected - 1.0).abs() < 0.10,
        "H {hm} vs {expected} (Biesel {target})"
    );
}
