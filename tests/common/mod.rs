//! Helpers shared by the integration tests: paths to ../shared, GenCase's lattice fingerprint,
//! and running the surge binary.
#![allow(dead_code)]
use sha2::{Digest, Sha256};
use std::path::PathBuf;
use std::process::{Command, Output};

/// The surge binary built for the tests.
pub fn surge_exe() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_surge"))
}

/// Exit status, stdout and stderr of a finished command, for assertion messages.
pub fn output_text(o: &Output) -> String {
    format!(
        "exit {:?}\n--- stdout\n{}\n--- stderr\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Runs `surge <args>`.
pub fn surge_output(args: &[&str]) -> Output {
    Command::new(surge_exe())
        .args(args)
        .output()
        .expect("run surge")
}

/// Runs `surge <args>`, asserts success; returns stdout followed by stderr.
pub fn surge_ok(args: &[&str]) -> String {
    let o = surge_output(args);
    assert!(o.status.success(), "surge {args:?}: {}", output_text(&o));
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Runs `surge <args>`, asserts that it fails and that its stderr names every string of `want`
/// (a clear error: the file, line, option...); returns the stderr.
pub fn surge_fails(args: &[&str], want: &[&str]) -> String {
    let o = surge_output(args);
    assert!(
        !o.status.success(),
        "surge {args:?} should fail: {}",
        output_text(&o)
    );
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    for w in want {
        assert!(e.contains(w), "surge {args:?}: stderr lacks '{w}': {e}");
    }
    e
}

/// `../shared` next to the crate (CI lays it out the same way).
pub fn shared() -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared");
    assert!(
        p.join("reference/gencase").is_dir(),
        "the shared folder with the DualSPHysics reference data is missing: {}",
        p.display()
    );
    p
}

/// Lattice fingerprint of reference/gencase/README.md: indices rint((pos − origin)/dp), sorted,
/// one "i j k\n" line each, sha256 in lowercase hex.
pub fn lattice_sha256(pos: &[[f64; 3]], origin: [f64; 3], dp: f64, two_d: bool) -> String {
    let mut q: Vec<[i64; 3]> = pos
        .iter()
        .map(|p| {
            let mut r = [0i64; 3];
            for a in 0..3 {
                r[a] = ((p[a] - origin[a]) / dp).round_ties_even() as i64;
            }
            if two_d {
                r[1] = 0;
            }
            r
        })
        .collect();
    q.sort();
    let mut txt = String::with_capacity(q.len() * 12);
    for r in q {
        txt.push_str(&format!("{} {} {}\n", r[0], r[1], r[2]));
    }
    let d = Sha256::digest(txt.as_bytes());
    d.iter().map(|b| format!("{b:02x}")).collect()
}

pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

pub fn f3(v: &serde_json::Value) -> [f64; 3] {
    let a = v.as_array().expect("array of 3");
    [
        a[0].as_f64().unwrap(),
        a[1].as_f64().unwrap(),
        a[2].as_f64().unwrap(),
    ]
}

/// A path as the `&str` argument of a command line (the test paths are UTF-8).
pub fn path_str(p: &std::path::Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// Pressure of an Eulerian VR run at (x, z) in its 2D plane: Shepard interpolation over the
/// fluid with each particle's own h and volume m/ρ (tests/vr_hydrostatic.rs, tests/vr_kgc.rs).
pub fn vr_pressure_at(sim: &surge::vr::solver::VrRun, x: f64, z: f64) -> f64 {
    use surge::sph::kernel::{Kernel, Wendland};
    let s = sim.state();
    let (mut num, mut den) = (0.0f64, 0.0f64);
    for i in s.npb..s.pos.len() {
        let q = s.pos[i];
        let r = ((q[0] - x).powi(2) + (q[2] - z).powi(2)).sqrt() as f32;
        if r < 2.0 * s.h[i] {
            let w = Wendland::new(s.h[i], true).w(r) as f64 * s.mass[i] as f64 / s.rhop[i] as f64;
            num += w * sim.pressure(s.rhop[i]) as f64;
            den += w;
        }
    }
    num / den
}

/// Root-mean-square speed (x-z plane) of the fluid of an Eulerian VR run.
pub fn vr_rms_speed(sim: &surge::vr::solver::VrRun) -> f64 {
    let s = sim.state();
    let v2: f64 = (s.npb..s.pos.len())
        .map(|i| (s.vel[i][0] as f64).powi(2) + (s.vel[i][2] as f64).powi(2))
        .sum();
    (v2 / (s.pos.len() - s.npb) as f64).sqrt()
}

/// The start of a VR run, kept by Idp rather than by place in the arrays (which a solver may
/// reorder, and compacts when it excludes particles): every particle's start position and
/// generated mass (`gen_mass` in the state's order), by Idp; the fluid mass; npb.
pub fn vr_start_by_idp(
    sim: &surge::vr::solver::VrRun,
    gen_mass: &[f32],
) -> (Vec<[f64; 3]>, Vec<f32>, f64, usize) {
    let s = sim.state();
    let mut pos0 = vec![[0.0f64; 3]; s.pos.len()];
    let mut mass_by_idp = vec![0.0f32; s.pos.len()];
    for (i, &id) in s.idp.iter().enumerate() {
        pos0[id as usize] = s.pos[i];
        mass_by_idp[id as usize] = gen_mass[i];
    }
    let fluid_mass = s.mass[s.npb..].iter().map(|&m| m as f64).sum::<f64>();
    (pos0, mass_by_idp, fluid_mass, s.npb)
}
