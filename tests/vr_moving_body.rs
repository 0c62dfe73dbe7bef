//! Issue 7's stiff case "a moving body inside a refined region" for surge's Eulerian variable
//! resolution (docs/vr.md §3.6): xml_cases/MovingBoxVR2D_Def.xml, a square box oscillating
//! horizontally (`mvrectsinu`, peak speed 0.377 m/s) in still water, inside a box refined by
//! dpratio 2 (coarse dp 0.05 m, fine 0.025 m), through `surge gencase` → `surge run`, against the
//! uniform run of the same tank at the fine dp. The VR run must stay stable: it completes with
//! finite states, excludes no particle, the body follows its closed-form motion, no fluid
//! particle enters the body, and the kinetic energy the body puts into the water follows the
//! uniform fine run's.
use std::path::{Path, PathBuf};
mod common;
use common::{output_text as text, path_str as s, surge_output as surge};
use std::time::Instant;
use surge::compat::parts::{Snapshot, read_parts};

fn def() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("xml_cases/MovingBoxVR2D_Def.xml")
}

/// The body's motion (the case's mvrectsinu): x(t) = A (sin(φ + 2π f t) − sin φ).
fn body_dx(t: f64) -> f64 {
    let (a, f, ph) = (0.03, 2.0, 4.71238898f64);
    a * ((ph + std::f64::consts::TAU * f * t).sin() - ph.sin())
}

/// Body box at rest (x0, x1, z0, z1) and the fine dp.
const BODY: (f64, f64, f64, f64) = (0.4, 0.55, 0.2, 0.35);
const DP_FINE: f64 = 0.025;

struct Run {
    np: u64,
    nfluid: u64,
    wall_s: f64,
    parts: Vec<Snapshot>,
    massfluid: f32,
    /// Idp of the body's particles.
    moving: std::ops::Range<u32>,
}

fn run(dir: &Path, def: &Path, dp: Option<&str>) -> Run {
    let case = dir.join("case").join("Body");
    let mut args = vec!["gencase".to_string(), s(def).into(), s(&case).into()];
    if let Some(dp) = dp {
        args.push(format!("-dp:{dp}"));
    }
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = surge(&a);
    assert!(o.status.success(), "gencase failed: {}", text(&o));
    let lc = surge::io::solver_case::load_case(&case).unwrap();
    let massfluid = lc.constants.massfluid;
    let moving = lc.counts[0] as u32..(lc.counts[0] + lc.counts[1]) as u32;
    let out = dir.join("out");
    let t0 = Instant::now();
    let o = surge(&["run", s(&case), s(&out), "-svres:0"]);
    let wall_s = t0.elapsed().as_secs_f64();
    assert!(o.status.success(), "run failed: {}", text(&o));
    let parts = read_parts(&out.join("data"), None).unwrap();
    let last = parts.last().expect("Part files");
    let (np, nfluid) = (last.case_np, last.case_np - last.nbound);
    Run {
        np,
        nfluid,
        wall_s,
        massfluid,
        parts,
        moving,
    }
}

/// Kinetic energy of the fluid (J per m in 2D) of one Part.
fn kinetic(p: &Snapshot, massfluid: f32) -> f64 {
    p.fluid()
        .map(|i| {
            let m = p.mass.as_ref().map_or(massfluid, |m| m[i]) as f64;
            let v = p.vel[i];
            0.5 * m * (v[0] as f64 * v[0] as f64 + v[2] as f64 * v[2] as f64)
        })
        .sum()
}

/// Largest fluid speed of one Part.
fn vmax(p: &Snapshot) -> f64 {
    p.fluid()
        .map(|i| {
            let v = p.vel[i];
            ((v[0] * v[0] + v[2] * v[2]) as f64).sqrt()
        })
        .fold(0.0, f64::max)
}

#[test]
fn moving_body_in_a_refined_box_stays_stable() {
    let tmp = tempfile::tempdir().unwrap();
    let def_text = std::fs::read_to_string(def()).unwrap();
    let uni_text = def_text
        .replace(r#"<vres active="true">"#, r#"<vres active="false">"#)
        .replace(
            r#"<parameter key="VariableResolution" value="1""#,
            r#"<parameter key="VariableResolution" value="0""#,
        );
    assert_ne!(uni_text, def_text);
    let uni_def = tmp.path().join("Uniform_Def.xml");
    std::fs::write(&uni_def, uni_text).unwrap();
    let vr = run(&tmp.path().join("vr"), &def(), None);
    let uni = run(&tmp.path().join("uni"), &uni_def, Some("0.025"));

    let mut report = format!(
        "VR: {} particles ({} fluid), {:.1} s wall; uniform dp 0.025: {} particles ({} fluid), {:.1} s wall",
        vr.np, vr.nfluid, vr.wall_s, uni.np, uni.nfluid, uni.wall_s
    );
    // Finite states and no exclusion in either run.
    for (name, r) in [("VR", &vr), ("uniform", &uni)] {
        for p in &r.parts {
            assert!(
                p.first_non_finite().is_none(),
                "{name} t={}: non-finite {:?}",
                p.time,
                p.first_non_finite()
            );
        }
        let last = r.parts.last().unwrap();
        assert_eq!(
            last.fluid().count() as u64,
            r.nfluid,
            "{name}: fluid particles were excluded; {report}"
        );
    }
    // The body follows its closed form (moved by the motion driver each step; Part positions
    // are f32: 1e-5 m covers their rounding at x < 1 m), and no fluid particle is inside it:
    // DBC keeps the fluid about one dp from the wall particles, so a fluid centre more than
    // dp/2 inside the body's outer particle rows has gone through the wall.
    let mut worst_body = 0.0f64;
    let mut inside = 0usize;
    let first = &vr.parts[0];
    let rest: std::collections::HashMap<u32, [f64; 3]> = (0..first.idp.len())
        .filter(|&i| vr.moving.contains(&first.idp[i]))
        .map(|i| (first.idp[i], first.pos[i]))
        .collect();
    assert!(rest.len() >= 49, "the body has {} particles", rest.len());
    for p in &vr.parts {
        let dx = body_dx(p.time);
        let (x0, x1, z0, z1) = BODY;
        for i in 0..p.idp.len() {
            let q = p.pos[i];
            if let Some(r) = rest.get(&p.idp[i]) {
                let off = ((q[0] - r[0] - dx).powi(2) + (q[2] - r[2]).powi(2)).sqrt();
                worst_body = worst_body.max(off);
            } else if (p.idp[i] as u64) >= p.nbound {
                let (x, z, m) = (q[0] - dx, q[2], 0.5 * DP_FINE);
                if x > x0 + m && x < x1 - m && z > z0 + m && z < z1 - m {
                    inside += 1;
                }
            }
        }
    }
    assert!(worst_body < 1e-5, "body off its motion by {worst_body}");
    assert_eq!(
        inside, 0,
        "fluid particles inside the moving body; {report}"
    );
    // Kinetic energy of the water over the run.
    let ke = |r: &Run| -> Vec<(f64, f64)> {
        r.parts
            .iter()
            .map(|p| (p.time, kinetic(p, r.massfluid)))
            .collect()
    };
    let (ke_vr, ke_u) = (ke(&vr), ke(&uni));
    let mean = |v: &[(f64, f64)]| v.iter().map(|x| x.1).sum::<f64>() / v.len() as f64;
    let peak = |v: &[(f64, f64)]| v.iter().map(|x| x.1).fold(0.0, f64::max);
    let vmax_vr = vr.parts.iter().map(vmax).fold(0.0, f64::max);
    let vmax_u = uni.parts.iter().map(vmax).fold(0.0, f64::max);
    report += &format!(
        "; fluid kinetic energy mean/peak VR {:.4e}/{:.4e} J/m, uniform {:.4e}/{:.4e} J/m; largest fluid speed VR {vmax_vr:.3} m/s, uniform {vmax_u:.3} m/s (body 0.377 m/s)",
        mean(&ke_vr),
        peak(&ke_vr),
        mean(&ke_u),
        peak(&ke_u)
    );
    eprintln!("{report}");
    // Bounded: no fluid particle faster than free fall over the whole depth plus the body's
    // peak speed, sqrt(2 g H) + 0.377 = 4.21 m/s (the potential energy of the still water and
    // the body are the only sources; a blow-up exceeds it at once). Measured: VR 0.84 m/s,
    // uniform 1.96 m/s (the start-up of the hydrostatic state at the walls and the body's
    // corners; VR 2.34 m/s before the band's walls were calibrated, docs/vr.md §4.1).
    assert!(vmax_vr < FREE_FALL_BOUND, "{report}");
    // The energy the body and the start-up put into the water stays of the uniform fine run's
    // order: peak kinetic energy within 3x of it. Measured (CI-sized case): VR 1.48x the
    // uniform peak and 1.85x its mean (2.0x and 2.4x before the band's walls were
    // calibrated); the VR water is more agitated (its start-up across the transition band
    // settles with more motion, docs/vr.md §7), but it does not grow: a growing instability
    // is orders of magnitude off.
    let r = peak(&ke_vr) / peak(&ke_u);
    assert!(r < 3.0, "peak kinetic energy ratio {r}: {report}");
}

/// sqrt(2 g H) + the body's peak speed (H = 0.75 m of water).
const FREE_FALL_BOUND: f64 = 3.836 + 0.377;

/// The same body when the refined box ends inside it (box x 0.25 .. 0.45 m: the body's right
/// two thirds are generated in the transition band, with the dithered spacing and the map's
/// masses there, and swings 0.06 m further into it). The body keeps the mass and h of its
/// generation as it moves (docs/vr.md §3.6), so it stays a consistent wall: the run must
/// complete with finite states, exclude no particle and let no fluid into the body.
#[test]
fn moving_body_across_a_transition_band_stays_stable() {
    let tmp = tempfile::tempdir().unwrap();
    let def_text = std::fs::read_to_string(def()).unwrap();
    let band_text = def_text.replace(
        r#"<endpoint x="0.75" y="0" z="0.45" />"#,
        r#"<endpoint x="0.45" y="0" z="0.45" />"#,
    );
    assert_ne!(band_text, def_text);
    let band_def = tmp.path().join("Band_Def.xml");
    std::fs::write(&band_def, band_text).unwrap();
    let vr = run(&tmp.path().join("band"), &band_def, None);
    let first = &vr.parts[0];
    // The body's particles have more than one mass (it straddles the band).
    let masses: Vec<f32> = (0..first.idp.len())
        .filter(|&i| vr.moving.contains(&first.idp[i]))
        .map(|i| first.mass.as_ref().unwrap()[i])
        .collect();
    let (mlo, mhi) = masses
        .iter()
        .fold((f32::INFINITY, 0.0f32), |(a, b), &m| (a.min(m), b.max(m)));
    assert!(
        mhi > 1.5 * mlo,
        "the body should straddle the band: masses {mlo} .. {mhi}"
    );
    let mut inside = 0usize;
    for p in &vr.parts {
        assert!(
            p.first_non_finite().is_none(),
            "t={}: non-finite {:?}",
            p.time,
            p.first_non_finite()
        );
        // The body's masses and h never change (Mass/Hvar of its particles).
        for i in 0..p.idp.len() {
            if vr.moving.contains(&p.idp[i]) {
                let j = first.idp.iter().position(|&d| d == p.idp[i]).unwrap();
                assert_eq!(p.mass.as_ref().unwrap()[i], first.mass.as_ref().unwrap()[j]);
                assert_eq!(p.hvar.as_ref().unwrap()[i], first.hvar.as_ref().unwrap()[j]);
            }
        }
        let dx = body_dx(p.time);
        let (x0, x1, z0, z1) = BODY;
        // The coarse half of the body: its outer rows are up to one coarse dp apart, so the
        // margin is half the coarse dp.
        let m = 0.5 * 0.05;
        for i in p.fluid() {
            let (x, z) = (p.pos[i][0] - dx, p.pos[i][2]);
            if x > x0 + m && x < x1 - m && z > z0 + m && z < z1 - m {
                inside += 1;
            }
        }
    }
    let last = vr.parts.last().unwrap();
    let vmax_vr = vr.parts.iter().map(vmax).fold(0.0, f64::max);
    let ke_peak = vr
        .parts
        .iter()
        .map(|p| kinetic(p, vr.massfluid))
        .fold(0.0, f64::max);
    let report = format!(
        "band case: {} particles ({} fluid), {:.1} s wall, body masses {mlo} .. {mhi}, largest fluid speed {vmax_vr:.3} m/s, peak fluid kinetic energy {ke_peak:.4e} J/m, {} fluid inside the body",
        vr.np, vr.nfluid, vr.wall_s, inside
    );
    eprintln!("{report}");
    // No particle excluded. On 2026-12-22 one was (Idp 635 sank through the coarse floor
    // at x = 0.63 m): the calibration then fitted only the fluid's masses, and next to the
    // body's dithered rows it gave them 0.3-0.5 m(x). With the boundary particles of the band
    // calibrated too (docs/vr.md §4.1) the fluid's ratios m/m(x) are 0.60-1.15 and none is
    // lost.
    let excluded = vr.nfluid - last.fluid().count() as u64;
    assert_eq!(excluded, 0, "{excluded} excluded: {report}");
    assert_eq!(inside, 0, "{report}");
    // Bounded as in the test above (measured 1.24 m/s; 2.48 m/s before the walls' calibration).
    assert!(vmax_vr < FREE_FALL_BOUND, "{report}");
}
