//! The official VRes example (../shared/dsph_cases/vresolution/01_DamBreak2D) through the
//! official script's steps with surge (docs/vr.md §6): GenCase writes its zones, `surge run …
//! -vres` regenerates the `<vres>` of the kept casedef as one Eulerian case and runs it.
//! The surge front position follows the uniform run at the fine spacing. Coarse spacings for CI:
//! dp 0.05 m (GenCase's zones need the box to be wider than its buffers, so 0.08 m is refused)
//! with the refinement box (x 2.5-4.1 m, z < 0.6 m, dpratio 2) at 0.025 m, against a uniform run
//! at 0.025 m. The case uses mDBC (Boundary=2, SlipMode 1, normals from its shape file): it
//! runs so, unchanged (src/vr/mdbc.rs), and with DBC walls (`-dbc`), each against the uniform
//! run with the same walls.
mod common;

use common::{output_text as text, path_str as s, surge_output as surge};
use std::path::{Path, PathBuf};
use surge::io::bi4::{self, ArrayData};

fn def_dir() -> PathBuf {
    common::shared().join("dsph_cases/vresolution/01_DamBreak2D")
}

/// Front position of each PART: the largest x of the fluid particles in the bottom layer
/// (z < 0.15 m, so that a detached droplet above the flow does not count).
fn fronts(data: &Path, nfluid_from: u64, parts: std::ops::RangeInclusive<u32>) -> Vec<(f64, f64)> {
    parts
        .map(|k| {
            let root = bi4::read_file(&data.join(format!("Part_{k:04}.bi4")), None).unwrap();
            let it = root
                .items
                .iter()
                .find(|i| i.name.starts_with("PART_"))
                .unwrap();
            let t = it.get_f64("TimeStep").unwrap();
            let idp = match &it.array("Idp").unwrap().data {
                ArrayData::UInt(v) => v.clone(),
                _ => panic!(),
            };
            let pos: Vec<[f64; 3]> = match (it.array("Posd"), it.array("Pos")) {
                (Some(a), _) => match &a.data {
                    ArrayData::Double3(v) => v.clone(),
                    _ => panic!(),
                },
                (None, Some(a)) => match &a.data {
                    ArrayData::Float3(v) => v.iter().map(|p| p.map(|x| x as f64)).collect(),
                    _ => panic!(),
                },
                _ => panic!(),
            };
            let x = idp
                .iter()
                .zip(&pos)
                .filter(|(id, p)| **id as u64 >= nfluid_from && p[2] < 0.15)
                .map(|(_, p)| p[0])
                .fold(f64::NEG_INFINITY, f64::max);
            (t, x)
        })
        .collect()
}

fn nbound(data: &Path) -> u64 {
    let h = bi4::read_file(&data.join("Part_Head.ibi4"), None).unwrap();
    h.get_u64("CaseNp").unwrap() - h.get_u64("CaseNfluid").unwrap()
}

/// The official case as it is: mDBC walls in both runs.
#[test]
fn official_vres_dambreak_front_follows_the_uniform_fine_run() {
    vres_dambreak(None);
}

/// The same with DBC walls (`-dbc`) in both runs.
#[test]
fn official_vres_dambreak_with_dbc_walls_follows_the_uniform_fine_run() {
    vres_dambreak(Some("-dbc"));
}

/// The VRes dam break and the uniform fine run, both with the walls `walls` (None: the case's
/// mDBC); their fronts compared.
fn vres_dambreak(walls: Option<&str>) {
    let tmp = tempfile::tempdir().unwrap();
    let name = "CaseDambreak2DVRes";
    // 1. The official steps: GenCase (zones _vres00/_vres01), then the solver with -vres.
    let def = def_dir().join(format!("{name}_Def.xml"));
    let out = tmp.path().join("vr");
    let case = out.join(name);
    let o = surge(&["gencase", s(&def), s(&case), "-dp:0.05"]);
    assert!(o.status.success(), "gencase: {}", text(&o));
    assert!(out.join(format!("{name}_vres01.bi4")).is_file());
    let run = |case: &Path, out: &Path, extra: &[&str]| {
        let mut a = vec![
            "run",
            s(case),
            s(out),
            "-tmax:0.6",
            "-tout:0.1",
            "-saveposdouble:1",
        ];
        a.extend(walls);
        a.extend_from_slice(extra);
        let o = surge(&a);
        assert!(o.status.success(), "run {}: {}", case.display(), text(&o));
        let runout = std::fs::read_to_string(out.join("Run.out")).unwrap();
        let want = if walls.is_some() {
            "Boundary=\"DBC\""
        } else {
            "Boundary=\"mDBC\""
        };
        assert!(runout.contains(want), "{}: {runout}", case.display());
    };
    run(&case, &out, &["-vres"]);
    let runout = std::fs::read_to_string(out.join("Run.out")).unwrap();
    assert!(
        runout.contains("VariableResolution=Eulerian") && runout.contains("-vres:"),
        "{runout}"
    );
    // 2. The uniform fine run: the same Def without <vres>, at the refined spacing.
    let uni = tmp.path().join("uni");
    std::fs::create_dir_all(&uni).unwrap();
    let xml = std::fs::read_to_string(&def)
        .unwrap()
        .replace("<vres active=\"true\">", "<vres active=\"false\">");
    let udef = uni.join(format!("{name}_Def.xml"));
    std::fs::write(&udef, xml).unwrap();
    let ucase = uni.join("case").join(name);
    let o = surge(&["gencase", s(&udef), s(&ucase), "-dp:0.025"]);
    assert!(o.status.success(), "gencase uniform: {}", text(&o));
    run(&ucase, &uni.join("out"), &[]);
    let fv = fronts(&out.join("data"), nbound(&out.join("data")), 0..=6);
    let fu = fronts(&uni.join("out/data"), nbound(&uni.join("out/data")), 0..=6);
    // The front's advance from the column's edge (the coarse lattice's edge lies dp/2 inside the
    // fine one's, 0.975 vs 1.0125 m).
    let mut worst = 0.0f64;
    for ((t, xv), (_, xu)) in fv.iter().zip(&fu) {
        let (av, au) = (xv - fv[0].1, xu - fu[0].1);
        eprintln!(
            "t={t:.2}: front VR {xv:.3} m (advance {av:.3}), uniform 0.025 m {xu:.3} m ({au:.3})"
        );
        worst = worst.max((av - au).abs());
    }
    eprintln!("largest front difference {worst:.3} m");
    // The front is the position of one particle: it moves in steps of about a spacing of the
    // resolution it is in, and the coarse start (dp 0.05 m) lags a fine column by up to a
    // coarse spacing before the flow enters the refined box at x = 2.5 m (0.04 m at 0.4 s).
    // The largest difference is at t = 0.5 s, as the thin front crosses the band into the
    // box (the stiff case of docs/vr.md §7: it lags there, then leads by 0.085 m at 0.6 s):
    // measured 0.098 m with DBC walls, 0.112 m with mDBC (0.074 m with DBC before the coarse
    // walls got GenCase's five layers). Three coarse spacings (0.15 m, 5% of the 3 m the front
    // travels) bound that; a wrong mass or h across the band (e.g. the fine particles
    // carrying coarse masses) changes the front speed by far more.
    assert!(worst < 0.15, "front differs by {worst:.3} m");
    assert!(
        fv.last().unwrap().1 > 2.5,
        "the front reached the refined box"
    );
}

/// mDBC in the variable-resolution integrator is the uniform solver's mDBC (src/vr/mdbc.rs):
/// the official case with its refinement ratio set to 1 (so that every particle has the case's
/// dp, mass and h) run with `-vres` follows the uniform run of the same case at dp 0.05 m, both
/// with the case's mDBC walls. Measured: the fronts agree to 1 mm at every PART to 0.6 s. The
/// tolerance 0.01 m is a fifth of a spacing: the two solvers sum their pairs in different
/// orders, so their trajectories part by rounding; with DBC walls instead of mDBC the front
/// differs by 0.04-0.075 m (0.5-0.6 s), with the VR walls' densities not extrapolated it would
/// follow that.
#[test]
fn vres_mdbc_without_refinement_is_the_uniform_mdbc_run() {
    let tmp = tempfile::tempdir().unwrap();
    let name = "CaseDambreak2DVRes";
    let xml = std::fs::read_to_string(def_dir().join(format!("{name}_Def.xml"))).unwrap();
    assert!(xml.contains("<dpratio v=\"2\""));
    let run = |dir: &str, xml: String, extra: &[&str]| -> Vec<(f64, f64)> {
        let d = tmp.path().join(dir);
        std::fs::create_dir_all(&d).unwrap();
        let def = d.join(format!("{name}_Def.xml"));
        std::fs::write(&def, xml).unwrap();
        let case = d.join("case").join(name);
        let o = surge(&["gencase", s(&def), s(&case), "-dp:0.05"]);
        assert!(o.status.success(), "gencase {dir}: {}", text(&o));
        let out = d.join("out");
        let mut a = vec![
            "run",
            s(&case),
            s(&out),
            "-tmax:0.6",
            "-tout:0.1",
            "-saveposdouble:1",
        ];
        a.extend_from_slice(extra);
        let o = surge(&a);
        assert!(o.status.success(), "run {dir}: {}", text(&o));
        let runout = std::fs::read_to_string(out.join("Run.out")).unwrap();
        assert!(runout.contains("Boundary=\"mDBC\""), "{dir}: {runout}");
        fronts(&out.join("data"), nbound(&out.join("data")), 0..=6)
    };
    let fv = run(
        "vr",
        xml.replace("<dpratio v=\"2\"", "<dpratio v=\"1\""),
        &["-vres"],
    );
    let fu = run(
        "uni",
        xml.replace("<vres active=\"true\">", "<vres active=\"false\">"),
        &[],
    );
    for ((t, xv), (_, xu)) in fv.iter().zip(&fu) {
        eprintln!("t={t:.2}: front VR (dpratio 1) {xv:.4} m, uniform {xu:.4} m");
        assert!((xv - xu).abs() < 0.01, "t={t}: {xv} vs {xu}");
    }
}

/// `-vres -mdbc` on a definition whose XML says Boundary=1 (the official case with its
/// Boundary edited, its `<normals>` kept) generates the mDBC case: the same particles and the
/// same normals, bit for bit, as `-vres` on the official Boundary=2, and Run.out says mDBC.
/// Without `<normals>` it stops, naming the element and `-dbc`.
#[test]
fn vres_mdbc_on_a_dbc_definition_generates_the_normals() {
    let tmp = tempfile::tempdir().unwrap();
    let name = "CaseDambreak2DVRes";
    let official = std::fs::read_to_string(def_dir().join(format!("{name}_Def.xml"))).unwrap();
    let (b2, b1) = (
        r#"<parameter key="Boundary" value="2""#,
        r#"<parameter key="Boundary" value="1""#,
    );
    assert!(official.contains(b2));
    let mut cases = Vec::new();
    for (k, (xml, extra)) in [
        (official.clone(), None),
        (official.replace(b2, b1), Some("-mdbc")),
    ]
    .into_iter()
    .enumerate()
    {
        let dir = tmp.path().join(format!("c{k}"));
        std::fs::create_dir_all(&dir).unwrap();
        let def = dir.join(format!("{name}_Def.xml"));
        std::fs::write(&def, xml).unwrap();
        let case = dir.join(name);
        let o = surge(&["gencase", s(&def), s(&case), "-dp:0.05"]);
        assert!(o.status.success(), "gencase: {}", text(&o));
        let out = dir.join("out");
        let mut a = vec!["run", s(&case), s(&out), "-vres", "-nsteps:2", "-sv:none"];
        a.extend(extra);
        let o = surge(&a);
        assert!(o.status.success(), "run {extra:?}: {}", text(&o));
        let runout = std::fs::read_to_string(out.join("Run.out")).unwrap();
        assert!(runout.contains("Boundary=\"mDBC\""), "{extra:?}: {runout}");
        cases.push(surge::io::case_bi4::CaseBi4::read(&case.with_extension("bi4")).unwrap());
    }
    let (a, b) = (&cases[0], &cases[1]);
    assert_eq!(a.pos, b.pos, "positions");
    let nor = b
        .bound_nor
        .as_ref()
        .expect("-vres -mdbc: BoundNor in Case.bi4");
    assert_eq!(a.bound_nor.as_ref(), Some(nor), "normals");
    // Equal BoundNor arrays would also be equal if both were all zero (no normals computed):
    // with distanceh 4 every wall particle within 4h of the shapes has one, which is most of
    // the tank's five layers (the rest lie beyond that reach, as in GenCase).
    assert!(
        nor.iter().filter(|n| n.iter().any(|&c| c != 0.0)).count() > nor.len() / 2,
        "most wall particles have a normal"
    );
    // No <normals>: a clear stop.
    let dir = tmp.path().join("nonormals");
    std::fs::create_dir_all(&dir).unwrap();
    let def = dir.join(format!("{name}_Def.xml"));
    let xml = official
        .replace(b2, b1)
        .replace(r#"<normals active="true">"#, r#"<normals active="false">"#);
    std::fs::write(&def, xml).unwrap();
    let case = dir.join(name);
    let o = surge(&["gencase", s(&def), s(&case), "-dp:0.05"]);
    assert!(o.status.success(), "gencase: {}", text(&o));
    let o = surge(&[
        "run",
        s(&case),
        s(&dir.join("out")),
        "-vres",
        "-mdbc",
        "-nsteps:1",
    ]);
    let t = text(&o);
    assert!(!o.status.success(), "{t}");
    assert!(t.contains("<normals>") && t.contains("-dbc"), "{t}");
}
