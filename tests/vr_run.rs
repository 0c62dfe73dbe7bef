//! `surge run` on surge's Eulerian variable-resolution cases (docs/vr.md §5-7): the CI-sized
//! refined still-water basin (2D, and 3D under the Lagrangian scheme) end to end through the
//! command line (gencase → run → Part files with Mass/Hvar → hydrostatic pressure, drift and
//! mass), a `-partbegin` restart, PartVTK's mass/vol/h, and the option errors.
mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use surge::case::{CaseDef, LoadOptions};
use surge::io::bi4::{self, ArrayData, Item};
use surge::sph::kernel::{Kernel, Wendland};

fn exe() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_surge"))
}

fn text(o: &Output) -> String {
    format!(
        "exit {:?}\n--- stdout\n{}\n--- stderr\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn surge(args: &[&str]) -> Output {
    Command::new(exe()).args(args).output().expect("run surge")
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

fn def() -> PathBuf {
    def_of("StillWaterVR2D")
}

/// xml_cases/<stem>_Def.xml.
fn def_of(stem: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("xml_cases/{stem}_Def.xml"))
}

/// `surge gencase` of the refined basin at `dp` into `<dir>/case/StillWaterVR2D`.
fn gencase(dir: &Path, dp: &str) -> PathBuf {
    gencase_of(dir, "StillWaterVR2D", dp)
}

/// `surge gencase` of xml_cases/<stem>_Def.xml at `dp` into `<dir>/case/<stem>`.
fn gencase_of(dir: &Path, stem: &str, dp: &str) -> PathBuf {
    let case = dir.join("case").join(stem);
    let o = surge(&["gencase", s(&def_of(stem)), s(&case), &format!("-dp:{dp}")]);
    assert!(o.status.success(), "gencase failed: {}", text(&o));
    case
}

/// One Part file: time, and per particle Idp, position, density, Mass, Hvar.
struct Part {
    time: f64,
    idp: Vec<u32>,
    pos: Vec<[f64; 3]>,
    rhop: Vec<f32>,
    mass: Vec<f32>,
    hvar: Vec<f32>,
    vel: Vec<[f32; 3]>,
}

fn floats(it: &Item, name: &str) -> Vec<f32> {
    match &it
        .array(name)
        .unwrap_or_else(|| panic!("array {name}"))
        .data
    {
        ArrayData::Float(v) => v.clone(),
        d => panic!("{name}: type {}", d.type_name()),
    }
}

fn read_part(path: &Path) -> Part {
    let root = bi4::read_file(path, None).unwrap_or_else(|e| panic!("{e}"));
    let it = root
        .items
        .iter()
        .find(|i| i.name.starts_with("PART_"))
        .expect("PART item");
    let time = it.get_f64("TimeStep").unwrap();
    let idp = match &it.array("Idp").unwrap().data {
        ArrayData::UInt(v) => v.clone(),
        _ => panic!("Idp"),
    };
    let pos = match (it.array("Posd"), it.array("Pos")) {
        (Some(a), _) => match &a.data {
            ArrayData::Double3(v) => v.clone(),
            _ => panic!("Posd"),
        },
        (None, Some(a)) => match &a.data {
            ArrayData::Float3(v) => v.iter().map(|p| p.map(|x| x as f64)).collect(),
            _ => panic!("Pos"),
        },
        _ => panic!("no positions"),
    };
    let n = idp.len();
    let p = Part {
        time,
        idp,
        pos,
        rhop: floats(it, "Rhop"),
        mass: floats(it, "Mass"),
        hvar: floats(it, "Hvar"),
        vel: match &it.array("Vel").expect("Vel").data {
            ArrayData::Float3(v) => v.clone(),
            d => panic!("Vel: type {}", d.type_name()),
        },
    };
    assert_eq!(
        (p.mass.len(), p.hvar.len()),
        (n, n),
        "one Mass/Hvar per particle"
    );
    p
}

/// The CI-sized acceptance run of issue 7 through `surge run`: the refined basin at dp 1 m
/// (fine 0.5 m right of x = 20 m, transition band 17.17 < x < 20; 15 coarse rows of water).
#[test]
fn refined_basin_runs_through_surge_run() {
    basin_run(&BASIN_2D, &[], "Eulerian");
}

/// The same basin under the Lagrangian scheme (`-vr:lagrangian`, docs/vr.md §9: every particle
/// keeps its generated mass and h), with the same bounds; its fluid mass is exact.
#[test]
fn refined_basin_runs_with_the_lagrangian_scheme() {
    basin_run(&BASIN_2D, &["-vr:lagrangian"], "Lagrangian");
}

/// The same basin under the Eulerian scheme with a relaxation time (`-vrrelax:1`, docs/vr.md
/// §10: mass and h reach the map over 1 s, a quarter of the run), with the same bounds: in
/// still water it holds the hydrostatic pressure as the exact scheme does.
#[test]
fn refined_basin_runs_with_a_relaxation_time() {
    basin_run(&BASIN_2D, &["-vrrelax:1"], "Eulerian");
}

/// The same basin in 3D (xml_cases/StillWaterVR3D_Def.xml: 8 m wide, walls front and back, the
/// box x ≥ 20 m over the whole width, band 3 coarse h; 16,154 particles at dp 1) under the Lagrangian scheme,
/// with the 2D test's bounds: the 3D acceptance of docs/vr.md §7 (about 4 minutes on 2 cores).
#[test]
fn refined_basin_3d_runs_with_the_lagrangian_scheme() {
    basin_run(&BASIN_3D, &["-vr:lagrangian"], "Lagrangian");
}

/// `surge run` of the Eulerian scheme in 3D with a steep transition band (the 3D basin with
/// buffsizeh 2, unstable, docs/vr.md §7), or in 2D with a narrow one (the 2D basin with
/// buffsizeh 1, bursts), says so in Run.out and points to a wider band or the Lagrangian
/// scheme; the bundled 3D basin (buffsizeh 3), the steep one under the Lagrangian scheme and the
/// bundled 2D basin (buffsizeh 2) do not.
#[test]
fn eulerian_run_with_a_steep_band_warns() {
    let tmp = tempfile::tempdir().unwrap();
    let case3 = gencase_of(tmp.path(), "StillWaterVR3D", "1");
    let steep = with_buffsizeh(tmp.path(), "StillWaterVR3D", "3", "2", "Steep");
    let case2 = gencase(tmp.path(), "1");
    let narrow = with_buffsizeh(tmp.path(), "StillWaterVR2D", "2", "1", "Narrow");
    let warning3 = "VariableResolution=1 (Eulerian) in 3D with a steep transition band";
    let warning2 = "VariableResolution=1 (Eulerian) in 2D with a narrow transition band";
    for (k, (case, extra, warns)) in [
        (&steep, None, Some(warning3)),
        (&steep, Some("-vr:lagrangian"), None),
        (&case3, None, None),
        (&case2, None, None),
        (&narrow, None, Some(warning2)),
        (&narrow, Some("-vr:lagrangian"), None),
        // The relaxation holds both (docs/vr.md §10.3).
        (&steep, Some("-vrrelax:1"), None),
        (&narrow, Some("-vrrelax:1"), None),
    ]
    .into_iter()
    .enumerate()
    {
        let out = tmp.path().join(format!("out{k}"));
        let mut args = vec!["run", s(case), s(&out), "-nsteps:1", "-sv:none"];
        args.extend(extra);
        let o = surge(&args);
        assert!(o.status.success(), "run failed: {}", text(&o));
        let runout = std::fs::read_to_string(out.join("Run.out")).unwrap();
        let found = [warning3, warning2]
            .into_iter()
            .find(|w| runout.contains(w));
        assert_eq!(
            found,
            warns,
            "{} {extra:?}: warning expected {warns:?}",
            case.display()
        );
    }
}

/// The 3D basin with the steep band (buffsizeh 2, on which the exact Eulerian scheme reached
/// 19-28 m/s at the floor of its band, docs/vr.md §7) under the Eulerian scheme with a
/// relaxation time of 1 s (§10): h is then each particle's own, the pair gradient has no ∇h
/// part, and it holds, with the 2D test's bounds (about 4 minutes on 2 cores).
#[test]
fn steep_3d_basin_holds_with_a_relaxation_time() {
    let steep = Basin {
        buffsizeh: Some(("3", "2")),
        ..BASIN_3D
    };
    basin_run(&steep, &["-vrrelax:1"], "Eulerian");
}

/// The 3D basin under the Eulerian scheme (docs/vr.md §7): stable since its band is 3 coarse
/// h wide (with 2 the largest fluid speed over 2-4 s was 27.7 m/s).
#[test]
fn refined_basin_3d_runs_through_surge_run() {
    basin_run(&BASIN_3D, &[], "Eulerian");
}

/// xml_cases/<stem>_Def.xml with its `<buffsizeh v="from">` set to `to`, generated at dp 1 as
/// `<dir>/case/<name>`.
fn with_buffsizeh(dir: &Path, stem: &str, from: &str, to: &str, name: &str) -> PathBuf {
    let def = std::fs::read_to_string(def_of(stem)).unwrap();
    let old = format!(r#"<buffsizeh v="{from}" />"#);
    assert!(def.contains(&old), "{stem}: no {old}");
    let path = dir.join(format!("{name}_Def.xml"));
    std::fs::write(
        &path,
        def.replace(&old, &format!(r#"<buffsizeh v="{to}" />"#)),
    )
    .unwrap();
    let case = dir.join("case").join(name);
    let o = surge(&["gencase", s(&path), s(&case), "-dp:1"]);
    assert!(o.status.success(), "gencase failed: {}", text(&o));
    case
}

/// A refined basin of xml_cases (both run to 4 s with a PART every 0.05 s).
struct Basin {
    stem: &'static str,
    /// The transition band's `buffsizeh` replaced (from, to), or the definition as it is.
    buffsizeh: Option<(&'static str, &'static str)>,
    two_d: bool,
    /// y of the pressure sections (the middle of the tank in 3D).
    y: f64,
}

const BASIN_2D: Basin = Basin {
    stem: "StillWaterVR2D",
    buffsizeh: None,
    two_d: true,
    y: 0.0,
};

const BASIN_3D: Basin = Basin {
    stem: "StillWaterVR3D",
    buffsizeh: None,
    two_d: false,
    y: 4.0,
};

const BASIN_2D_MDBC: Basin = Basin {
    stem: "StillWaterVR2D_mDBC",
    buffsizeh: None,
    two_d: true,
    y: 0.0,
};

/// The refined basin with mDBC walls (xml_cases/StillWaterVR2D_mDBC_Def.xml: Boundary=2 from
/// the XML, normals at each wall particle's h and level, docs/vr.md §3.7; src/vr/mdbc.rs)
/// under the Eulerian scheme, with the DBC basin's bounds, plus what mDBC changes (as
/// tests/sph_mdbc.rs measures the uniform mDBC basin): the floor's first wall row takes the
/// fluid's hydrostatic pressure extrapolated to its depth, under the coarse and under the
/// refined water, and the fluid stays against the floor.
#[test]
fn refined_basin_with_mdbc_walls_is_hydrostatic() {
    mdbc_basin(&[]);
}

/// The same with the kernel-gradient correction of order 1 (`-kgc:1`, docs/vr.md §8) on the
/// fluid's pressure gradient and velocity divergence: VR, mDBC and KGC together, with the same
/// bounds (the corrected operators see the ghost-extrapolated wall densities as any other
/// neighbour's). Measured: pressure 1.97 / 1.83 / 0.92% of rho0 g H (without KGC 1.52 / 2.06 /
/// 1.14%), band drift 0.172 m, largest fluid speed over 2-4 s 0.81 m/s, fluid mass −1.0%
/// (bound 7.9%).
#[test]
fn refined_basin_with_mdbc_walls_and_kgc1_is_hydrostatic() {
    mdbc_basin(&["-kgc:1"]);
}

/// With KGC 2 (as on DBC walls, tests/vr_kgc.rs, the second-order variant at this coarse dp is
/// stable but outside the bounds).
#[test]
#[ignore = "fails: with KGC 2 and mDBC walls the refined basin at dp 1 is stable and its pressure within the bounds (coarse/transition/fine 2.93/1.75/2.22% of rho0 g H, bound 6%; floor wall rows within 6%), but the band drifts 0.259 m (bound 0.2) and the largest fluid speed over 2-4 s is 3.29 m/s (bound 4.43); on DBC walls KGC 2 misses the transition section's bound instead (tests/vr_kgc.rs)"]
fn refined_basin_with_mdbc_walls_and_kgc2_is_hydrostatic() {
    mdbc_basin(&["-kgc:2"]);
}

/// The refined mDBC basin run with `extra` and checked as above.
fn mdbc_basin(extra: &[&str]) {
    let tmp = basin_run(&BASIN_2D_MDBC, extra, "Eulerian");
    let out = tmp.path().join("out");
    let runout = std::fs::read_to_string(out.join("Run.out")).unwrap();
    assert!(runout.contains("Boundary=\"mDBC\""), "{runout}");
    if let Some(k) = extra.iter().find_map(|a| a.strip_prefix("-kgc:")) {
        assert!(
            runout.contains(&format!("KernelGradientCorrection={k} ("))
                && runout.contains("mDBC walls)"),
            "Run.out does not state KGC {k} on mDBC walls:\n{runout}"
        );
    }
    let npb = {
        let h = bi4::read_file(&out.join("data/Part_Head.ibi4"), None).unwrap();
        (h.get_u64("CaseNp").unwrap() - h.get_u64("CaseNfluid").unwrap()) as usize
    };
    let (rho0, g, depth) = (1000.0f64, 9.81f64, 15.0f64);
    let b = {
        let xml = std::fs::read_to_string(tmp.path().join("case/StillWaterVR2D_mDBC.xml")).unwrap();
        let k = xml.find("<b value=\"").expect("<b value>") + 10;
        xml[k..k + xml[k..].find('"').unwrap()]
            .parse::<f64>()
            .unwrap()
    };
    let press = |r: f32| b * ((r as f64 / rho0).powi(7) - 1.0);
    // Coarse (dp 1) floor under 5 <= x <= 15, refined (dp 0.5) under 22 <= x <= 28: the first
    // wall row is dp/2 below the surface in the coarse part (z = -0.5) and on it in the
    // refined one (z = 0, the fine level's mDBC surface half a fine spacing above); the first
    // fluid row is at z = 0.5 in both.
    let parts = [(5.0, 15.0, -0.5, "coarse"), (22.0, 28.0, 0.0, "refined")];
    let mut wall = [(0.0f64, 0usize); 2];
    let mut lowest = [f64::INFINITY; 2];
    // The wall row's pressure is a density the run sets at the start of each step and then
    // updates by continuity (clamped at rho0) through the step; the PART shows the clamped
    // update, as in the uniform mDBC test.
    for k in 40..=80 {
        let p = read_part(&out.join(format!("data/Part_{k:04}.bi4")));
        for (n, &(x0, x1, zw, _)) in parts.iter().enumerate() {
            for i in 0..p.idp.len() {
                let q = p.pos[i];
                if !(x0..=x1).contains(&q[0]) {
                    continue;
                }
                if i < npb && (q[2] - zw).abs() < 1e-6 {
                    let exact = rho0 * g * (depth - q[2]);
                    wall[n].0 += (press(p.rhop[i]) - exact) / (rho0 * g * depth);
                    wall[n].1 += 1;
                } else if i >= npb {
                    lowest[n] = lowest[n].min(q[2]);
                }
            }
        }
    }
    for (n, &(_, _, zw, name)) in parts.iter().enumerate() {
        let mean = wall[n].0 / wall[n].1 as f64;
        eprintln!(
            "{name} floor: first wall row pressure error {mean:+.4} of rho0 g H ({} samples), lowest fluid z {:.3} m",
            wall[n].1, lowest[n]
        );
        assert!(wall[n].1 > 0, "{name}: no wall row at z = {zw}");
        // Measured +1.93% (coarse) and +1.89% (refined), with KGC 1 +0.50% and +1.27%; the
        // uniform mDBC basin +2.87%
        // (tests/sph_mdbc.rs, bound 4%, at dp 0.5); this basin is twice as coarse, so the 6%
        // of the sections above. A wall that took rho0 (a ghost node without fluid) would be
        // -100% off. Before the refined level had its own mDBC surface (its fluid generated a
        // fine spacing off the drawn surface, a void the water settled into and was compressed
        // in) the refined floor's first row measured +164%.
        assert!(
            mean.abs() < 0.06,
            "{name}: wall row pressure error {mean:+.4}"
        );
        // mDBC holds the fluid at its initial row, z = 0.5 m (measured 0.489 / 0.498 m, with
        // KGC 1 0.443 / 0.495 m); DBC
        // keeps it about one spacing further off. 0.2 m either way is the uniform test's
        // 0.1 dp excursion at this coarser dp, doubled.
        assert!(
            lowest[n] < 0.7 && lowest[n] > 0.3,
            "{name}: lowest fluid z {:.3} m",
            lowest[n]
        );
    }
}

/// The basin `bs` run with the options `extra`, whose Run.out names the scheme `scheme`;
/// returns the folder of its outputs (`case/`, `out/`).
fn basin_run(bs: &Basin, extra: &[&str], scheme: &str) -> tempfile::TempDir {
    let lagrangian = scheme == "Lagrangian";
    let tmp = tempfile::tempdir().unwrap();
    let (case, def_path) = match bs.buffsizeh {
        None => (gencase_of(tmp.path(), bs.stem, "1"), def_of(bs.stem)),
        Some((from, to)) => (
            with_buffsizeh(tmp.path(), bs.stem, from, to, "Edited"),
            tmp.path().join("Edited_Def.xml"),
        ),
    };
    let out = tmp.path().join("out");
    let mut args = vec![
        "run",
        s(&case),
        s(&out),
        "-tmax:4",
        "-tout:0.05",
        "-saveposdouble:1",
    ];
    args.extend_from_slice(extra);
    let o = surge(&args);
    assert!(o.status.success(), "run failed: {}", text(&o));
    // The usual outputs, and Run.out says the scheme is active.
    let runout = std::fs::read_to_string(out.join("Run.out")).unwrap();
    assert!(
        runout.contains(&format!("VariableResolution={scheme}")),
        "Run.out does not state VR {scheme}:\n{runout}"
    );
    for f in [
        "Run.csv",
        "RunPARTs.csv",
        "data/Part_Head.ibi4",
        "data/PartInfo.ibi4",
        "data/Part_0000.bi4",
        "data/Part_0080.bi4",
    ] {
        assert!(out.join(f).is_file(), "missing {f}");
    }
    let (rho0, gz, depth) = (1000.0f64, 9.81f64, 15.0f64);
    let b = {
        // B = c0² ρ0/γ with c0 = coefsound·sqrt(g·hswl) (GenCase, spec §2.3): read back from
        // the case rather than recomputed.
        let xml = std::fs::read_to_string(case.with_extension("xml")).unwrap();
        let k = xml.find("<b value=\"").expect("<b value>") + 10;
        xml[k..k + xml[k..].find('"').unwrap()]
            .parse::<f64>()
            .unwrap()
    };
    let press = |r: f32| b * ((r as f64 / rho0).powi(7) - 1.0);
    let first = read_part(&out.join("data/Part_0000.bi4"));
    let npb = {
        let h = bi4::read_file(&out.join("data/Part_Head.ibi4"), None).unwrap();
        (h.get_u64("CaseNp").unwrap() - h.get_u64("CaseNfluid").unwrap()) as usize
    };
    let nf = first.idp.len() - npb;
    // Sections: coarse (x = 7.5), transition (x = 18.6, the middle of the band) and fine
    // (x = 25), averaged over the PARTs of 2-4 s (the acoustic period of the column is
    // 4H/c0 ≈ 0.5 s, so four periods).
    let sections = [7.5, 18.6, 25.0];
    let heights = [2.0, 5.0, 8.0, 11.0];
    let mut sum = [[0.0f64; 4]; 3];
    let mut samples = 0;
    let mut vmax = 0.0f32;
    for k in 40..=80 {
        let p = read_part(&out.join(format!("data/Part_{k:04}.bi4")));
        assert_eq!(p.idp.len(), npb + nf, "no particle may be lost");
        for v in &p.vel[npb..] {
            vmax = vmax.max((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt());
        }
        for (ix, &x) in sections.iter().enumerate() {
            for (iz, &z) in heights.iter().enumerate() {
                // Shepard interpolation with each particle's own h and volume m/ρ.
                let (mut num, mut den) = (0.0f64, 0.0f64);
                for i in npb..p.idp.len() {
                    let q = p.pos[i];
                    let r = ((q[0] - x).powi(2) + (q[1] - bs.y).powi(2) + (q[2] - z).powi(2)).sqrt()
                        as f32;
                    if r < 2.0 * p.hvar[i] {
                        let w = Wendland::new(p.hvar[i], bs.two_d).w(r) as f64 * p.mass[i] as f64
                            / p.rhop[i] as f64;
                        num += w * press(p.rhop[i]);
                        den += w;
                    }
                }
                sum[ix][iz] += num / den;
            }
        }
        samples += 1;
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
    let last = read_part(&out.join("data/Part_0080.bi4"));
    // A PART is written at the first step at or after its time (dt ≈ 1.2e-3 s here, 1.4e-3 s
    // in 3D).
    assert!((last.time - 4.0).abs() < 2e-3, "last PART at {}", last.time);
    // Particles by Idp (the solver keeps its own order).
    let index = |p: &Part| -> std::collections::HashMap<u32, usize> {
        p.idp.iter().enumerate().map(|(i, &id)| (id, i)).collect()
    };
    let (i0, i1) = (index(&first), index(&last));
    let fluid_ids: Vec<u32> = first.idp[npb..].to_vec();
    let (mut dsum, mut nband, mut dmax) = (0.0f64, 0usize, 0.0f64);
    let (mut m0, mut m1) = (0.0f64, 0.0f64);
    let cased = CaseDef::load(&def_path, &LoadOptions { dp: Some(1.0) }).unwrap();
    let map = surge::vr::generate::generate_eulerian(&cased).unwrap().map;
    let mut bound = 0.0f64;
    for id in &fluid_ids {
        let (a, b) = (i0[id], i1[id]);
        let (p0, p1) = (first.pos[a], last.pos[b]);
        let d = [p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]];
        let dist = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        dmax = dmax.max(dist);
        if (16.0..21.0).contains(&p0[0]) {
            dsum += d[0];
            nband += 1;
        }
        m0 += first.mass[a] as f64;
        m1 += last.mass[b] as f64;
        if lagrangian {
            // Each particle keeps its mass and h (the file's f32 values, bit for bit).
            assert_eq!(first.mass[a], last.mass[b], "mass of idp {id}");
            assert_eq!(first.hvar[a], last.hvar[b], "h of idp {id}");
        }
        // |ΔM| ≤ Σ c_i |∇m(x̄_i)| |Δx_i| (first order along the path, x̄ the midpoint; ×2 below
        // for the variation of ∇m along it).
        let mid = [0, 1, 2].map(|k| 0.5 * (p0[k] + p1[k]));
        let r = map.at(mid);
        let c = first.mass[a] as f64 / map.at(p0).mass;
        let gm = r.grad_ln_dp.iter().map(|g| g * g).sum::<f64>().sqrt() * 2.0 * r.mass;
        bound += c * gm * dist;
    }
    let drift = dsum / nband as f64;
    let dm = (m1 - m0) / m0;
    let bound = 2.0 * bound / m0;
    eprintln!(
        "{} particles ({nf} fluid); worst pressure error coarse/transition/fine {:.4}/{:.4}/{:.4} of rho0 g H; band drift {drift:.4} m ({nband} particles); max displacement {dmax:.4} m; largest fluid speed over 2-4 s {vmax:.3} m/s; fluid mass change {dm:.2e} (bound {bound:.2e})",
        npb + nf,
        worst[0],
        worst[1],
        worst[2]
    );
    // Still water: no fluid particle faster, once the start-up has settled (2-4 s), than one
    // falling from rest through a coarse spacing, √(2 g dp) = 4.43 m/s at dp 1 (the DBC
    // settling moves particles by about that). The averaged pressure does not see a local
    // instability (the 3D Eulerian run below: 19 m/s at the band's floor, pressure within
    // 3.6%), this bound does.
    let vbound = (2.0 * gz * 1.0f64).sqrt() as f32;
    assert!(
        vmax < vbound,
        "largest fluid speed over 2-4 s {vmax} m/s >= {vbound} m/s"
    );
    // Tolerance: the uniform runs' 4% of ρ0 g H (tests/sph_hydrostatic.rs: DBC over-pressure
    // plus the finite averaging window of the acoustic oscillation) widened to 6% for this
    // coarse resolution (15 rows of water, half of the uniform test's; the DBC error scales with
    // dp/H). A missing or wrong-signed grad-h term or mass source shifts the transition section
    // by far more (docs/vr.md §2: a force of order |∇h|/h·p across the band).
    for (k, w) in worst.iter().enumerate() {
        assert!(
            *w < 0.06,
            "section x = {}: pressure error {w:.4} of rho0 g H",
            sections[k]
        );
    }
    // No drift across the change of resolution: the mean x displacement of the particles that
    // started in or next to the band stays below 0.2 m (a fifth of the coarse spacing). Measured
    // 0.128 m: at this resolution the whole basin settles by up to 1.17 m (largest displacement)
    // from its generated lattice, and the band's share of that settling is of this size (the dp
    // 0.5 acceptance run: 0.0285 m). A systematic force across the band acting for 4 s moves them
    // by metres.
    assert!(drift.abs() < 0.2, "band drift {drift} m");
    // Fluid mass: in the Eulerian scheme it changes only by particles moving through the map;
    // in the Lagrangian one it is a sum of the same values in the same order.
    if lagrangian {
        assert_eq!(m0, m1, "Lagrangian fluid mass");
    }
    assert!(
        dm.abs() <= bound + 1e-6,
        "fluid mass changed by {dm:.2e} > displacement bound {bound:.2e}"
    );
    tmp
}

/// A restart (`-partbegin`) continues the run: the PART after the restart point matches the
/// uninterrupted run's. The restart rebuilds c_i = Mass/m(x) from the f32 Mass of the file (a
/// rounding of 6e-8 relative) and reads the f32 velocities and densities the run keeps anyway,
/// so over 0.1 s (about 100 steps at dp 1) the positions agree to far better than 1e-4 m.
#[test]
fn restart_continues_a_vr_run() {
    restart_run(&[]);
}

/// The same under the Lagrangian scheme: the restart takes every particle's h from the Part
/// file's Hvar (the particles have moved off the map's h, and the load check skips them).
#[test]
fn restart_continues_a_lagrangian_vr_run() {
    restart_run(&["-vr:lagrangian"]);
}

/// The same with a relaxation time (`-vrrelax`, docs/vr.md §10, τ = 0.05 s, a quarter of the
/// run): the Part files carry every particle's c_i and first stages (`VrCoef`, `VrStageMass`,
/// `VrStageH`), and the restart continues from them.
#[test]
fn restart_continues_a_relaxed_vr_run() {
    restart_run(&["-vrrelax:0.05"]);
}

/// A relaxed run's Part file restarted with the exact Eulerian scheme is refused (its masses
/// lag the map), naming VrRelaxTime; so is a negative relaxation time, on the command line and
/// in the XML (naming the file's line and the parameter).
#[test]
fn relaxed_vr_run_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let case = gencase(tmp.path(), "1");
    let full = tmp.path().join("full");
    let o = surge(&[
        "run",
        s(&case),
        s(&full),
        "-tmax:0.1",
        "-tout:0.1",
        "-vrrelax:0.05",
    ]);
    assert!(o.status.success(), "run failed: {}", text(&o));
    let log = std::fs::read_to_string(full.join("Run.out")).unwrap();
    assert!(
        log.contains("relax to the map over VrRelaxTime = 0.05 s"),
        "{log}"
    );
    let data = full.join("data");
    let o = surge(&[
        "run",
        s(&case),
        s(&tmp.path().join("r")),
        "-tmax:0.2",
        "-partbegin:1",
        s(&data),
    ]);
    assert!(!o.status.success(), "{}", text(&o));
    let e = text(&o);
    assert!(e.contains("VrRelaxTime") && e.contains("VrCoef"), "{e}");
    // The Lagrangian scheme takes it (every particle keeps the mass and h it got to).
    let o = surge(&[
        "run",
        s(&case),
        s(&tmp.path().join("l")),
        "-tmax:0.12",
        "-partbegin:1",
        s(&data),
        "-vr:lagrangian",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let o = surge(&["run", s(&case), s(&tmp.path().join("n")), "-vrrelax:-1"]);
    assert!(!o.status.success(), "{}", text(&o));
    let e = text(&o);
    assert!(e.contains("-vrrelax"), "{e}");
    let xml = std::fs::read_to_string(def()).unwrap();
    let bad = xml.replace(
        r#"<parameter key="VariableResolution" value="1""#,
        r#"<parameter key="VrRelaxTime" value="-2" /><parameter key="VariableResolution" value="1""#,
    );
    assert_ne!(bad, xml);
    let bad_def = tmp.path().join("Bad_Def.xml");
    std::fs::write(&bad_def, bad).unwrap();
    let o = surge(&[
        "gencase",
        s(&bad_def),
        s(&tmp.path().join("bad/B")),
        "-dp:1",
    ]);
    assert!(!o.status.success(), "{}", text(&o));
    let e = text(&o);
    assert!(
        e.contains("VrRelaxTime") && e.contains("Bad_Def.xml"),
        "{e}"
    );
}

/// An exact Eulerian run with a wave paddle warns that a band reflects waves (docs/vr.md
/// §9.1) and points to VrRelaxTime; the relaxed run and the Lagrangian one do not, and a
/// relaxation time with the Lagrangian scheme is reported as ignored.
#[test]
fn eulerian_run_with_a_paddle_points_to_the_relaxation() {
    let tmp = tempfile::tempdir().unwrap();
    let case = gencase_of(tmp.path(), "PistonTankVR2D", "0.05");
    let reflect = "waves that cross a transition band are partly reflected";
    let ignored = "VrRelaxTime=3 is ignored with VariableResolution=2";
    for (k, (extra, warns, ign)) in [
        (&[][..], true, false),
        (&["-vrrelax:3"][..], false, false),
        (&["-vr:lagrangian"][..], false, false),
        (&["-vr:lagrangian", "-vrrelax:3"][..], false, true),
    ]
    .into_iter()
    .enumerate()
    {
        let out = tmp.path().join(format!("o{k}"));
        let mut args = vec!["run", s(&case), s(&out), "-tmax:0.01", "-tout:0.01"];
        args.extend_from_slice(extra);
        let o = surge(&args);
        assert!(o.status.success(), "{extra:?}: {}", text(&o));
        let log = std::fs::read_to_string(out.join("Run.out")).unwrap();
        assert_eq!(log.contains(reflect), warns, "{extra:?}:\n{log}");
        assert_eq!(log.contains(ignored), ign, "{extra:?}:\n{log}");
    }
}

fn restart_run(extra: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    let case = gencase(tmp.path(), "1");
    let full = tmp.path().join("full");
    let mut args = vec![
        "run",
        s(&case),
        s(&full),
        "-tmax:0.2",
        "-tout:0.1",
        "-saveposdouble:1",
    ];
    args.extend_from_slice(extra);
    let o = surge(&args);
    assert!(o.status.success(), "run failed: {}", text(&o));
    let rest = tmp.path().join("restart");
    let data = full.join("data");
    let mut args = vec![
        "run",
        s(&case),
        s(&rest),
        "-tmax:0.2",
        "-tout:0.1",
        "-saveposdouble:1",
        "-partbegin:1",
        s(&data),
    ];
    args.extend_from_slice(extra);
    let o = surge(&args);
    assert!(o.status.success(), "restart failed: {}", text(&o));
    let a = read_part(&full.join("data/Part_0002.bi4"));
    let b = read_part(&rest.join("data/Part_0002.bi4"));
    // The same step (dt about 1e-3 s at dp 1): the dt sequence after the restart differs only
    // by the rounding of c_i (6e-8 relative per step; measured 1.1e-9 s after 0.1 s), so 1e-7 s.
    assert!((a.time - b.time).abs() < 1e-7, "{} vs {}", a.time, b.time);
    let ib: std::collections::HashMap<u32, usize> =
        b.idp.iter().enumerate().map(|(i, &id)| (id, i)).collect();
    let mut worst = 0.0f64;
    for (i, id) in a.idp.iter().enumerate() {
        let j = ib[id];
        for k in 0..3 {
            worst = worst.max((a.pos[i][k] - b.pos[j][k]).abs());
        }
        // Hvar = h(x) at positions that agree to 1e-4 m: equal to f32 rounding.
        assert!(
            ((a.hvar[i] - b.hvar[j]) / a.hvar[i]).abs() < 1e-5,
            "Hvar of idp {id}"
        );
        assert!(
            ((a.mass[i] - b.mass[j]) / a.mass[i]).abs() < 1e-5,
            "mass {id}"
        );
    }
    eprintln!("restart: largest position difference {worst:.2e} m");
    assert!(worst < 1e-4, "restart differs by {worst} m");
    // PartVTK: mass, vol and h of the run's arrays.
    let csv = tmp.path().join("csv/p");
    let o = surge(&[
        "partvtk",
        "-dirdata",
        s(&full.join("data")),
        "-savecsv",
        s(&csv),
        "-first:2",
        "-last:2",
        "-vars:-all,idp,mass,vol,h",
    ]);
    assert!(o.status.success(), "partvtk failed: {}", text(&o));
    let t = std::fs::read_to_string(tmp.path().join("csv/p_0002.csv")).unwrap();
    let mut lines = t.lines().skip_while(|l| !l.contains("Idp"));
    let head: Vec<&str> = lines.next().expect("header").split(';').collect();
    let col = |n: &str| head.iter().position(|h| h.starts_with(n)).unwrap();
    let (ci, cm, cv, ch) = (col("Idp"), col("Mass"), col("Vol"), col("Hvar"));
    let ia: std::collections::HashMap<u32, usize> =
        a.idp.iter().enumerate().map(|(i, &id)| (id, i)).collect();
    let mut n = 0;
    for l in lines.filter(|l| !l.trim().is_empty()) {
        let f: Vec<&str> = l.split(';').collect();
        let id: u32 = f[ci].trim().parse().unwrap();
        let i = ia[&id];
        let (m, v, h): (f64, f64, f64) = (
            f[cm].trim().parse().unwrap(),
            f[cv].trim().parse().unwrap(),
            f[ch].trim().parse().unwrap(),
        );
        // CSV values are printed with 6+ significant digits: 1e-5 relative.
        assert!((m / a.mass[i] as f64 - 1.0).abs() < 1e-5, "mass of {id}");
        assert!(
            (v / (a.mass[i] / a.rhop[i]) as f64 - 1.0).abs() < 1e-5,
            "vol of {id}"
        );
        assert!((h / a.hvar[i] as f64 - 1.0).abs() < 1e-5, "h of {id}");
        n += 1;
    }
    assert_eq!(n, a.idp.len());
    // Two resolutions are present (coarse h = 1.41 m and fine 0.71 m).
    let (hmin, hmax) = a
        .hvar
        .iter()
        .fold((f32::INFINITY, 0.0f32), |(l, u), &h| (l.min(h), u.max(h)));
    assert!((hmax / hmin - 2.0).abs() < 1e-3, "h range {hmin}..{hmax}");
}

#[test]
fn vr_option_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let case = gencase(tmp.path(), "1");
    // -vr:off on a case whose particles carry the map's masses would run wrong physics.
    let o = surge(&["run", s(&case), s(&tmp.path().join("o1")), "-vr:off"]);
    assert!(!o.status.success(), "{}", text(&o));
    let e = text(&o);
    assert!(e.contains("-vr:off") && e.contains("Mass"), "{e}");
    // -vr:eulerian on a uniform case: no Mass array.
    let uni = tmp.path().join("uni/StillWater2D");
    let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("xml_cases/StillWater2D_Def.xml");
    let o = surge(&["gencase", s(&d), s(&uni), "-dp:2"]);
    assert!(o.status.success(), "{}", text(&o));
    let o = surge(&["run", s(&uni), s(&tmp.path().join("o2")), "-vr:eulerian"]);
    assert!(!o.status.success(), "{}", text(&o));
    let e = text(&o);
    assert!(e.contains("Mass") || e.contains("<vres>"), "{e}");
    let o = surge(&["run", s(&uni), s(&tmp.path().join("o4")), "-vr:lagrangian"]);
    assert!(!o.status.success(), "{}", text(&o));
    let e = text(&o);
    assert!(e.contains("Mass") || e.contains("<vres>"), "{e}");
    // An unknown scheme names the valid ones.
    let o = surge(&["run", s(&case), s(&tmp.path().join("o5")), "-vr:ulrich"]);
    assert!(!o.status.success(), "{}", text(&o));
    let e = text(&o);
    assert!(e.contains("-vr") && e.contains("lagrangian"), "{e}");
    // Unsupported options are named.
    let o = surge(&["run", s(&case), s(&tmp.path().join("o3")), "-verlet"]);
    assert!(!o.status.success());
    assert!(text(&o).contains("Symplectic"), "{}", text(&o));
}

/// A case whose XML asks for the Lagrangian scheme (`VariableResolution=2`) is generated with
/// its band relaxed for that scheme's gradient (∇h = 0, docs/vr.md §9.2) and runs it without
/// an option; Run.out names it.
#[test]
fn lagrangian_case_from_the_xml() {
    let tmp = tempfile::tempdir().unwrap();
    let xml = std::fs::read_to_string(def()).unwrap();
    let lag = xml.replace(
        r#"<parameter key="VariableResolution" value="1""#,
        r#"<parameter key="VariableResolution" value="2""#,
    );
    assert_ne!(lag, xml);
    let lag_def = tmp.path().join("Lag_Def.xml");
    std::fs::write(&lag_def, lag).unwrap();
    let generate = |d: &Path, name: &str| {
        let case = tmp.path().join(name).join("StillWaterVR2D");
        let o = surge(&["gencase", s(d), s(&case), "-dp:1"]);
        assert!(o.status.success(), "gencase failed: {}", text(&o));
        (case, text(&o))
    };
    let (lag_case, log) = generate(&lag_def, "lag");
    assert!(log.contains("Variable resolution (Lagrangian"), "{log}");
    let (eul_case, _) = generate(&def(), "eul");
    // The same particles (Idp order), moved differently in the band only: the relaxation
    // follows the other gradient there, and nothing else differs.
    let read = |c: &Path| surge::io::solver_case::load_case(c).unwrap();
    let (a, b) = (read(&lag_case), read(&eul_case));
    assert_eq!(a.idp, b.idp);
    let moved = (0..a.idp.len())
        .filter(|&i| (0..3).any(|k| a.pos[i][k] != b.pos[i][k]))
        .count();
    let off_band = (0..a.idp.len())
        .filter(|&i| (0..3).any(|k| a.pos[i][k] != b.pos[i][k]))
        // The band is 17.17 < x < 20; the relaxation moves particles whose support (2h = 2.83
        // coarse, 1.41 fine) sees it.
        .filter(|&i| !(14.0..22.0).contains(&a.pos[i][0]))
        .count();
    eprintln!("{moved} particles placed differently, {off_band} of them outside the band");
    assert!(moved > 0 && off_band == 0, "{moved} / {off_band}");
    let out = tmp.path().join("out");
    let o = surge(&["run", s(&lag_case), s(&out), "-tmax:0.2", "-tout:0.1"]);
    assert!(o.status.success(), "run failed: {}", text(&o));
    let runout = std::fs::read_to_string(out.join("Run.out")).unwrap();
    assert!(
        runout.contains("VariableResolution=Lagrangian"),
        "Run.out does not state the scheme:\n{runout}"
    );
}
