//! Acceptance tests of the post-processing tools (issue 4): PartVTK / PartVTKOut / MeasureTool
//! drop-ins and the solver gauges. VTK files are read back with the real VTK library (the `vtk`
//! Python wheel, installed by .ci/run); the test fails when it is missing.
mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use surge::generator::BlockKind;
use surge::io::bi4::{self, Item, Value};
use surge::io::case_bi4::CaseBi4;
use surge::post::part::read_snapshot;

fn ok(args: &[&str]) -> String {
    common::surge_ok(args)
}

fn ref_run() -> PathBuf {
    common::shared().join("reference/dsph_runs/CaseDambreakVal2D_dp0.02_t0.8")
}

/// Runs a python script with the VTK wheel; returns its stdout parsed as JSON.
fn python(script: &str) -> serde_json::Value {
    let o = Command::new("python3")
        .arg("-c")
        .arg(script)
        .output()
        .expect("python3 runs");
    assert!(
        o.status.success(),
        "python failed (is the vtk wheel installed? pip install vtk h5py):\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("json from python")
}

/// Point count, point coordinates and named arrays of a VTK file read by the VTK library.
fn vtk_read(path: &Path, arrays: &[&str]) -> serde_json::Value {
    let reader = if path.extension().unwrap() == "vtu" {
        "vtk.vtkXMLUnstructuredGridReader()"
    } else {
        "vtk.vtkPolyDataReader()"
    };
    python(&format!(
        r#"
import json, vtk
from vtk.util.numpy_support import vtk_to_numpy
r = {reader}
r.SetFileName({path:?})
r.Update()
d = r.GetOutput()
out = {{"n": d.GetNumberOfPoints(), "pts": vtk_to_numpy(d.GetPoints().GetData()).tolist() if d.GetNumberOfPoints() else []}}
for name in {arrays:?}:
    a = d.GetPointData().GetArray(name)
    out[name] = None if a is None else vtk_to_numpy(a).tolist()
out["names"] = [d.GetPointData().GetArrayName(i) for i in range(d.GetPointData().GetNumberOfArrays())]
print(json.dumps(out))
"#,
        path = path.to_str().unwrap()
    ))
}

#[test]
fn partvtk_of_dualsphysics_parts_read_by_vtk() {
    let data = ref_run().join("data");
    let tmp = tempfile::tempdir().unwrap();
    let base = tmp.path().join("vtk/PartFluid");
    let xml = tmp.path().join("vtu/PartFluid");
    let csv = tmp.path().join("csv/PartFluid");
    ok(&[
        "partvtk",
        "-dirdata",
        data.to_str().unwrap(),
        "-savevtk",
        base.to_str().unwrap(),
        "-savevtu",
        xml.to_str().unwrap(),
        "-savecsv",
        csv.to_str().unwrap(),
        "-onlytype:-all,+fluid",
        "-vars:+mk,+mass",
        "-first:10",
        "-last:20",
    ]);
    // Exactly PARTs 10 and 20 (the reference keeps every tenth PART).
    let mut names: Vec<String> = std::fs::read_dir(tmp.path().join("vtk"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["PartFluid_0010.vtk", "PartFluid_0020.vtk"]);
    let s = read_snapshot(&data.join("Part_0020.bi4")).unwrap();
    let nbound = s.consts.nbound() as u32;
    let fluid: Vec<usize> = (0..s.len())
        .filter(|&i| s.arrays.idp[i] >= nbound)
        .collect();
    let c = &s.consts;
    for file in [
        tmp.path().join("vtk/PartFluid_0020.vtk"),
        tmp.path().join("vtu/PartFluid_0020.vtu"),
    ] {
        let v = vtk_read(
            &file,
            &["Idp", "Vel", "Rhop", "Press", "Type", "Mk", "Mass"],
        );
        assert_eq!(
            v["n"].as_u64().unwrap() as usize,
            fluid.len(),
            "{}",
            file.display()
        );
        assert_eq!(
            v["names"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_str().unwrap())
                .collect::<Vec<_>>(),
            ["Idp", "Vel", "Rhop", "Mass", "Press", "Type", "Mk"],
            "PartVTK's variable order"
        );
        for (k, &i) in fluid.iter().enumerate() {
            let a = &s.arrays;
            assert_eq!(v["Idp"][k].as_u64().unwrap(), a.idp[i] as u64);
            for ax in 0..3 {
                // Positions and velocities are f32 in the file and in the VTK: exact.
                assert_eq!(
                    v["pts"][k][ax].as_f64().unwrap() as f32,
                    a.pos[i][ax] as f32
                );
                assert_eq!(v["Vel"][k][ax].as_f64().unwrap() as f32, a.vel[i][ax]);
            }
            assert_eq!(v["Rhop"][k].as_f64().unwrap() as f32, a.rhop[i]);
            // Press = B((ρ/ρ0)^γ − 1), f32 constants of the file (format spec §5.5).
            let p = (c.b as f32) * ((a.rhop[i] / c.rhop0 as f32).powf(c.gamma as f32) - 1.0);
            assert_eq!(v["Press"][k].as_f64().unwrap() as f32, p);
            assert_eq!(v["Type"][k].as_u64().unwrap(), 3);
            // CaseDambreakVal2D has one fluid block, mkfluid 0 → mk 1 + mkfluidfirst... from
            // Part_Head: the mk of the last block.
            assert_eq!(v["Mass"][k].as_f64().unwrap() as f32, c.mass_fluid as f32);
        }
        let mks: std::collections::BTreeSet<u64> = v["Mk"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_u64().unwrap())
            .collect();
        let head =
            surge::post::caseinfo::CaseInfo::from_head(&data.join("Part_Head.ibi4")).unwrap();
        let want: std::collections::BTreeSet<u64> = head
            .blocks
            .iter()
            .filter(|b| b.kind == BlockKind::Fluid)
            .map(|b| b.mk as u64)
            .collect();
        assert_eq!(mks, want);
    }
    // CSV: counts line, empty line, header, one line per particle; stats file.
    let text = std::fs::read_to_string(tmp.path().join("csv/PartFluid_0020.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "TimeStep [s];Np;Nbound;Nfixed;Nmoving;Nfloat;Nfluid"
    );
    assert!(
        lines[1].ends_with(&format!(";{};0;0;0;0;{}", fluid.len(), fluid.len())),
        "{}",
        lines[1]
    );
    assert_eq!(lines[2], "");
    assert_eq!(
        lines[3],
        "Pos.x [m];Pos.y [m];Pos.z [m];Idp;Vel.x [m/s];Vel.y [m/s];Vel.z [m/s];Rhop [kg/m^3];Mass [kg];Press [Pa];Type;Mk;"
    );
    assert_eq!(lines.len(), 4 + fluid.len());
    let stats = std::fs::read_to_string(tmp.path().join("csv/PartFluid_stats.csv")).unwrap();
    assert_eq!(stats.lines().count(), 3, "header + PARTs 10 and 20");
    assert!(stats.starts_with("Part;Time [s];Count;Pos.x_min;Pos.x_max;Pos.x_mean;"));
}

/// A Part file with every particle type: 2 fixed (mk 11), 2 moving (mk 12), 1 floating
/// (mk 13), 3 fluid in two blocks (mk 1 and 2), with its Part_Head.ibi4.
fn all_types_case(dir: &Path) -> PathBuf {
    let n = 8;
    let pos: Vec<[f64; 3]> = (0..n)
        .map(|i| [0.1 * i as f64, 0.0, 0.05 * i as f64])
        .collect();
    let c = CaseBi4 {
        case_name: "AllTypes".into(),
        app_name: "test".into(),
        data2d: true,
        data2d_posy: 0.0,
        counts: [2, 2, 1, 3],
        pos_min: [0.0; 3],
        pos_max: [0.7, 0.0, 0.35],
        dp: 0.1,
        h: 0.15,
        b: 1.0e5,
        rhop0: 1000.0,
        gamma: 7.0,
        massbound: 10.0,
        massfluid: 9.0,
        idp: (0..n as u32).rev().collect(),
        pos: pos.clone(),
        vel: (0..n).map(|i| [i as f32, 0.0, -(i as f32)]).collect(),
        rhop: (0..n).map(|i| 1000.0 + i as f32).collect(),
        bound_nor: None,
    };
    let path = dir.join("AllTypes.bi4");
    bi4::write_file(&path, "JPartDataBi4", &c.to_item()).unwrap();
    let mut h = Item::new("JPartDataHead");
    h.set("Data2d", Value::Bool(true))
        .set("Data2dPosY", Value::Double(0.0))
        .set("FirstPart", Value::UInt(0))
        .set("Dp", Value::Double(0.1))
        .set("H", Value::Double(0.15))
        .set("B", Value::Double(1.0e5))
        .set("Gamma", Value::Double(7.0))
        .set("RhopZero", Value::Double(1000.0))
        .set("MassBound", Value::Double(10.0))
        .set("MassFluid", Value::Double(9.0))
        .set("Gravity", Value::Float3([0.0, 0.0, -9.81]));
    let mut mb = Item::new("MkBlocks");
    let blocks = [
        ("Fixed", 11, 2),
        ("Moving", 12, 2),
        ("Floating", 13, 1),
        ("Fluid", 1, 1),
        ("Fluid", 2, 2),
    ];
    mb.set("Count", Value::UInt(blocks.len() as u32));
    for (i, (t, mk, count)) in blocks.iter().enumerate() {
        let mut b = Item::new(format!("MkBlock_{i:03}"));
        b.set("Type", Value::Text(t.to_string()))
            .set("Mk", Value::UInt(*mk))
            .set("MkType", Value::UInt(*mk))
            .set("Count", Value::UInt(*count));
        mb.add_item(b);
    }
    h.add_item(mb);
    bi4::write_file(&dir.join("Part_Head.ibi4"), "JPartDataHead", &h).unwrap();
    path
}

fn idps(vtk: &Path) -> Vec<u32> {
    let v = surge::io::vtk_legacy::read(vtk).unwrap();
    let mut ids: Vec<u32> = v
        .field("Idp")
        .unwrap()
        .values
        .iter()
        .map(|&x| x as u32)
        .collect();
    ids.sort();
    ids
}

#[test]
fn filters_and_variables_as_partvtk() {
    let tmp = tempfile::tempdir().unwrap();
    let f = all_types_case(tmp.path());
    let f = f.to_str().unwrap();
    let out = |name: &str| tmp.path().join(format!("o/{name}"));
    let run = |name: &str, extra: &[&str]| -> PathBuf {
        let b = out(name);
        let mut a = vec!["partvtk", "-filedata", f, "-savevtk", b.to_str().unwrap()];
        a.extend_from_slice(extra);
        ok(&a);
        b.with_file_name(format!("{name}_0000.vtk"))
    };
    // Types by Idp thresholds (fixed 0-1, moving 2-3, floating 4, fluid 5-7).
    assert_eq!(idps(&run("all", &[])), (0..8).collect::<Vec<_>>());
    assert_eq!(
        idps(&run("fluid", &["-onlytype:-all,+fluid"])),
        vec![5, 6, 7]
    );
    assert_eq!(
        idps(&run("bound", &["-onlytype:-all,bound"])),
        vec![0, 1, 2, 3, 4]
    );
    assert_eq!(idps(&run("moving", &["-onlytype:-all,moving"])), vec![2, 3]);
    assert_eq!(
        idps(&run("nofloat", &["-onlytype:-floating"])),
        vec![0, 1, 2, 3, 5, 6, 7]
    );
    assert_eq!(idps(&run("mk", &["-onlymk:12,2"])), vec![2, 3, 6, 7]);
    assert_eq!(idps(&run("id", &["-onlyid:1,4-5"])), vec![1, 4, 5]);
    // idp i sits at index 7 − i: x = 0.1(7 − i), z = 0.05(7 − i). Box x ∈ [0.15, 0.45] → i = 3..5.
    assert_eq!(
        idps(&run("pos", &["-onlypos:0.15:-1:-1:0.45:1:1"])),
        vec![3, 4, 5]
    );
    assert_eq!(
        idps(&run("combo", &["-onlytype:-all,+fluid", "-onlyid:0-5"])),
        vec![5]
    );
    // Variables: defaults, +mk/-press, -all (points only), values of type/mk/mass.
    let v = surge::io::vtk_legacy::read(&run("vars", &["-vars:+mk,+vol,-press"])).unwrap();
    let names: Vec<&str> = v.fields.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["Idp", "Vel", "Rhop", "Vol", "Type", "Mk"]);
    let field = |n: &str| v.field(n).unwrap().values.clone();
    let (id, ty, mk, vol, rho) = (
        field("Idp"),
        field("Type"),
        field("Mk"),
        field("Vol"),
        field("Rhop"),
    );
    for k in 0..8 {
        let i = id[k] as u32;
        let (t, m, mass) = match i {
            0 | 1 => (0.0, 11.0, 10.0),
            2 | 3 => (1.0, 12.0, 10.0),
            4 => (2.0, 13.0, 10.0),
            5 => (3.0, 1.0, 9.0),
            _ => (3.0, 2.0, 9.0),
        };
        assert_eq!((ty[k], mk[k]), (t, m), "idp {i}");
        assert!((vol[k] - mass / rho[k]).abs() < 1e-9, "vol of idp {i}");
    }
    let v = surge::io::vtk_legacy::read(&run("none", &["-vars:-all"])).unwrap();
    assert!(v.fields.is_empty());
    assert_eq!(v.points.len(), 8);
    // Energy: ½ m|v|² and −m g·r (g = −9.81 z): idp i has v = (7−i)(1, 0, −1).
    let v = surge::io::vtk_legacy::read(&run("en", &["-vars:-all,+idp,+energy"])).unwrap();
    let (id, ek, ep) = (
        v.field("Idp").unwrap(),
        v.field("EnergyKin").unwrap(),
        v.field("EnergyPot").unwrap(),
    );
    for k in 0..8 {
        let i = id.values[k] as u32;
        let j = 7 - i as usize;
        let m = if i >= 5 { 9.0 } else { 10.0 };
        let want_k = 0.5 * m * 2.0 * (j * j) as f64;
        let want_p = m * 9.81 * 0.05 * j as f64;
        assert!(
            (ek.values[k] - want_k).abs() < 1e-4 * want_k.max(1.0),
            "ekin idp {i}"
        );
        assert!(
            (ep.values[k] - want_p).abs() < 1e-4 * want_p.max(1.0),
            "epot idp {i}"
        );
    }
    // ace is not derivable from a Part file: a clear error, not zeros.
    common::surge_fails(
        &[
            "partvtk",
            "-filedata",
            f,
            "-savevtk",
            out("ace").to_str().unwrap(),
            "-vars:+ace",
        ],
        &["Ace"],
    );
}

#[test]
fn bad_input_is_a_clear_error() {
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("nope");
    common::surge_fails(
        &[
            "partvtk",
            "-dirdata",
            missing.to_str().unwrap(),
            "-savevtk",
            "x",
        ],
        &["nope", "data directory not found"],
    );
    common::surge_fails(
        &[
            "measuretool",
            "-dirdata",
            missing.to_str().unwrap(),
            "-points",
            "p.txt",
            "-savecsv",
            "x",
        ],
        &["p.txt"],
    );
    let pts = tmp.path().join("pts.txt");
    std::fs::write(&pts, "POINTS\n0.1 0 0.1\n0.2 0 abc\n").unwrap();
    let data = ref_run().join("data");
    common::surge_fails(
        &[
            "measuretool",
            "-dirdata",
            data.to_str().unwrap(),
            "-points",
            pts.to_str().unwrap(),
            "-savecsv",
            tmp.path().join("m").to_str().unwrap(),
        ],
        &["pts.txt", "line 3"],
    );
    common::surge_fails(
        &[
            "partvtk",
            "-dirdata",
            data.to_str().unwrap(),
            "-savevtk",
            tmp.path().join("v").to_str().unwrap(),
            "-vars:+speed",
        ],
        &["unknown variable 'speed'"],
    );
    common::surge_fails(
        &[
            "partvtk",
            "-dirdata",
            data.to_str().unwrap(),
            "-savevtk",
            "v",
            "-onlytype:-all,+water",
        ],
        &["'water'"],
    );
    common::surge_fails(
        &[
            "measuretool",
            "-dirdata",
            data.to_str().unwrap(),
            "-pointsdef:pt=1:0:0.1",
            "-vars:+temp",
            "-savecsv",
            "m",
        ],
        &["unknown variable 'temp'"],
    );
}

/// Writes a 2D fluid lattice (spacing dp over [0, lx] × [0, lz]) with velocity and density
/// given by functions of position.
fn lattice_part(
    path: &Path,
    dp: f64,
    lx: f64,
    lz: f64,
    vel: impl Fn([f64; 3]) -> [f32; 3],
    rho: impl Fn([f64; 3]) -> f32,
) {
    let (nx, nz) = (
        (lx / dp).round() as usize + 1,
        (lz / dp).round() as usize + 1,
    );
    let mut pos = Vec::new();
    for k in 0..nz {
        for i in 0..nx {
            pos.push([i as f64 * dp, 0.0, k as f64 * dp]);
        }
    }
    let n = pos.len();
    let c = CaseBi4 {
        case_name: "Lattice".into(),
        app_name: "test".into(),
        data2d: true,
        data2d_posy: 0.0,
        counts: [0, 0, 0, n as u64],
        pos_min: [0.0; 3],
        pos_max: [lx, 0.0, lz],
        dp,
        h: 2.0 * dp,
        b: 1.0e5,
        rhop0: 1000.0,
        gamma: 7.0,
        massbound: 1000.0 * dp * dp,
        massfluid: 1000.0 * dp * dp,
        idp: (0..n as u32).collect(),
        vel: pos.iter().map(|&p| vel(p)).collect(),
        rhop: pos.iter().map(|&p| rho(p)).collect(),
        pos,
        bound_nor: None,
    };
    bi4::write_file(path, "JPartDataBi4", &c.to_item()).unwrap();
}

fn read_csv_row(path: &Path) -> Vec<f64> {
    let t = std::fs::read_to_string(path).unwrap();
    let row = t.lines().nth(4).unwrap();
    row.split(';')
        .skip(2)
        .filter(|s| !s.is_empty())
        .map(|s| s.trim().parse().unwrap())
        .collect()
}

#[test]
fn measuretool_interpolates_linear_and_quadratic_fields() {
    let tmp = tempfile::tempdir().unwrap();
    let dp = 0.01;
    let f = tmp.path().join("lin.bi4");
    // vel.x = 1 + 2x − 3z (linear), vel.z = x² (quadratic); ρ = 1000 (uniform volumes).
    lattice_part(
        &f,
        dp,
        1.0,
        1.0,
        |p| {
            [
                (1.0 + 2.0 * p[0] - 3.0 * p[2]) as f32,
                0.0,
                (p[0] * p[0]) as f32,
            ]
        },
        |_| 1000.0,
    );
    // Interior points off the lattice nodes (≥ 2h = 0.04 from the edges).
    let pts = [
        [0.3137, 0.0, 0.4521],
        [0.5, 0.0, 0.5],
        [0.7777, 0.0, 0.1234],
        [0.0612, 0.0, 0.9],
    ];
    let def = pts
        .iter()
        .map(|p| format!("pt={}:{}:{}", p[0], p[1], p[2]))
        .collect::<Vec<_>>()
        .join(",");
    let base = tmp.path().join("m/Lin");
    ok(&[
        "measuretool",
        "-filedata",
        f.to_str().unwrap(),
        &format!("-pointsdef:{def}"),
        "-vars:-all,+vel,+kcorr",
        "-savecsv",
        base.to_str().unwrap(),
        "-savevtk",
        base.to_str().unwrap(),
    ]);
    let vel = read_csv_row(&tmp.path().join("m/Lin_Vel.csv"));
    let kc = read_csv_row(&tmp.path().join("m/Lin_Kcorr.csv"));
    assert_eq!(vel.len(), 3 * pts.len());
    // Second moment of the 2D Wendland kernel, ∫ W x² dA = ½ ∫ W r² dA (h = 2 dp): the Shepard
    // estimate of x² is x² + M2 on a uniform lattice (symmetric neighbourhood, first moment
    // zero), so the quadratic test checks the interpolation against this analytic bias.
    let h = 2.0 * dp;
    let k = surge::sph::kernel::Wendland::new(h as f32, true);
    let m2: f64 = {
        use surge::sph::kernel::Kernel;
        let nq = 20000;
        let dr = 2.0 * h / nq as f64;
        (0..nq)
            .map(|i| {
                let r = (i as f64 + 0.5) * dr;
                0.5 * k.w(r as f32) as f64 * r * r * 2.0 * std::f64::consts::PI * r * dr
            })
            .sum()
    };
    for (i, p) in pts.iter().enumerate() {
        // Σ V W = 1 inside the fluid to the accuracy of the lattice sum; the discrete sum
        // of a C2 kernel with h/dp = 2 deviates from 1 by < 0.5 %.
        assert!((kc[i] - 1.0).abs() < 5e-3, "kcorr {} at {p:?}", kc[i]);
        // Linear field: the Shepard estimate reproduces it up to the lattice's first moment,
        // which is below 1e-3 dp here, times |∇f| ≈ 3.6, plus f32 rounding of the data (1e-6).
        let want = 1.0 + 2.0 * p[0] - 3.0 * p[2];
        assert!(
            (vel[3 * i] - want).abs() < 4e-5,
            "vel.x {} vs {want} at {p:?}",
            vel[3 * i]
        );
        // Quadratic field: x² + M2 within 2 % of M2 (discrete vs continuous second moment)
        // plus the first-moment term 2x·(1e-3 dp).
        let want = p[0] * p[0] + m2;
        assert!(
            (vel[3 * i + 2] - want).abs() < 0.02 * m2 + 2e-5,
            "vel.z {} vs {want} (x² = {}, M2 = {m2}) at {p:?}",
            vel[3 * i + 2],
            p[0] * p[0]
        );
    }
    // The VTK holds the same points.
    let v = vtk_read(&tmp.path().join("m/Lin_0000.vtk"), &["Vel", "Kcorr"]);
    assert_eq!(v["n"].as_u64().unwrap(), pts.len() as u64);
    assert!((v["Vel"][1][0].as_f64().unwrap() - vel[3]).abs() < 1e-5);
}

#[test]
fn measuretool_elevation_of_analytic_column_and_still_water() {
    let tmp = tempfile::tempdir().unwrap();
    let dp = 0.01;
    let f = tmp.path().join("col.bi4");
    // Fluid lattice up to z = 0.5 (top layer at 0.5): the water surface represented by the
    // particles is 0.5 + dp/2.
    lattice_part(&f, dp, 1.0, 0.5, |_| [0.0; 3], |_| 1000.0);
    let pts = tmp.path().join("col.txt");
    std::fs::write(&pts, "POINTSLIST\n0.3 0 0.2\n0.2 0 0.001\n3 1 500\n").unwrap();
    let base = tmp.path().join("m/Col");
    ok(&[
        "measuretool",
        "-filedata",
        f.to_str().unwrap(),
        "-points",
        pts.to_str().unwrap(),
        "-elevation",
        "-savecsv",
        base.to_str().unwrap(),
        "-savevtk",
        base.to_str().unwrap(),
    ]);
    let e = read_csv_row(&tmp.path().join("m/Col_Elevation.csv"));
    assert_eq!(e.len(), 3, "three columns x = 0.3, 0.5, 0.7");
    for z in &e {
        // The 0.4 mass-limit crossing of a flat lattice surface lies within dp/2 of the
        // nominal surface (top layer + dp/2): Σ V W falls from 1 to 0 over ±h about it.
        assert!((z - 0.505).abs() < 0.5 * dp, "elevation {z}");
    }
    // Still water: xml_cases/StillWater2D_Def.xml (30 m × 15 m of water) generated at dp 1.
    let case = tmp.path().join("sw/StillWater2D");
    let xml = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("xml_cases/StillWater2D_Def");
    ok(&[
        "gencase",
        xml.to_str().unwrap(),
        case.to_str().unwrap(),
        "-dp:1",
    ]);
    let pts = tmp.path().join("sw.txt");
    std::fs::write(&pts, "POINTSLIST\n5 0 5\n5 0 0.05\n5 1 300\n").unwrap();
    let base = tmp.path().join("m/SW");
    ok(&[
        "measuretool",
        "-filedata",
        case.with_extension("bi4").to_str().unwrap(),
        "-points",
        pts.to_str().unwrap(),
        "-onlytype:-all,+fluid",
        "-elevation",
        "-savecsv",
        base.to_str().unwrap(),
    ]);
    let e = read_csv_row(&tmp.path().join("m/SW_Elevation.csv"));
    assert_eq!(e.len(), 5);
    for z in &e {
        // Depth 15 m; the fluid lattice's top layer is at 15 (GenCase fills the box
        // inclusively), so the represented surface is 15 + dp/2 with the same dp/2 tolerance.
        assert!((z - 15.5).abs() < 0.5, "still-water elevation {z}");
    }
}

#[test]
fn gauges_match_dualsphysics_swl() {
    // CaseDambreakVal2D at dp 0.02 for 0.05 s (the reference ran 0.8 s): every swl row the
    // reference has before 0.05 s must be there, at the same step times, with the same values.
    let tmp = tempfile::tempdir().unwrap();
    let def = ref_run().join("CaseDambreakVal2D_Def");
    let case = tmp.path().join("case/CaseDambreakVal2D");
    ok(&[
        "gencase",
        def.to_str().unwrap(),
        case.to_str().unwrap(),
        "-dp:0.02",
    ]);
    let out = tmp.path().join("run");
    ok(&[
        "run",
        case.to_str().unwrap(),
        out.to_str().unwrap(),
        "-tmax:0.05",
    ]);
    for (name, want_rows) in [("GaugesSWL_Swl_x02.csv", 5), ("GaugesSWL_Swl_z003.csv", 10)] {
        let ours = std::fs::read_to_string(out.join(name)).unwrap();
        let theirs = std::fs::read_to_string(ref_run().join(name)).unwrap();
        assert_eq!(ours.lines().next(), theirs.lines().next(), "{name} header");
        let rows = |t: &str| -> Vec<Vec<f64>> {
            t.lines()
                .skip(1)
                .map(|l| l.split(';').map(|x| x.parse().unwrap()).collect())
                .collect()
        };
        let (a, b) = (rows(&ours), rows(&theirs));
        // ComputeDt 0.01 s (x02) and 0.005 s (z003) from t = 0; like DualSPHysics, no row at
        // the step that reaches TimeMax (its 0.8 s run ends with 0.79 / 0.795).
        assert_eq!(a.len(), want_rows, "{name}:\n{ours}");
        for (r, q) in a.iter().zip(&b) {
            // Same step times: the run reproduces DualSPHysics's time steps (%f, 1e-6 s).
            assert!(
                (r[0] - q[0]).abs() < 1.5e-6,
                "{name}: t {} vs {}",
                r[0],
                q[0]
            );
            for c in 1..r.len() {
                // The solver reproduces DualSPHysics to ~4 decimals on this case (README); the
                // CSV keeps 6 significant digits: 0.2 mm (0.01 dp) covers both.
                assert!(
                    (r[c] - q[c]).abs() < 2e-4,
                    "{name} t={} col {c}: {} vs {}",
                    r[0],
                    r[c],
                    q[c]
                );
            }
        }
    }
    // The Part files surge wrote convert as DualSPHysics's do (PARTs 0..=5 at TimeOut 0.01).
    let vtk = tmp.path().join("vtk/Part");
    ok(&[
        "partvtk",
        "-dirdata",
        out.join("data").to_str().unwrap(),
        "-savevtk",
        vtk.to_str().unwrap(),
    ]);
    for p in 0..=5u32 {
        let s = read_snapshot(&out.join(format!("data/Part_{p:04}.bi4"))).unwrap();
        let v =
            surge::io::vtk_legacy::read(&vtk.with_file_name(format!("Part_{p:04}.vtk"))).unwrap();
        assert_eq!(v.points.len(), s.len(), "PART {p}");
        let ids: Vec<u32> = v
            .field("Idp")
            .unwrap()
            .values
            .iter()
            .map(|&x| x as u32)
            .collect();
        assert_eq!(ids, s.arrays.idp, "PART {p}: file order kept");
    }
}

#[test]
fn partvtkout_writes_the_excluded_particles() {
    // The reference run excluded particles (PartOut_000.obi4); every record becomes a VTK.
    let data = ref_run().join("data");
    let (_, recs) = surge::post::part::read_partout_dir(&data).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let base = tmp.path().join("out/PartOut");
    let resume = tmp.path().join("out/Resume.csv");
    ok(&[
        "partvtkout",
        "-dirdata",
        data.to_str().unwrap(),
        "-savevtk",
        base.to_str().unwrap(),
        "-SaveResume",
        resume.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&resume).unwrap();
    assert_eq!(text.lines().count(), 1 + recs.len());
    for r in &recs {
        let v =
            surge::io::vtk_legacy::read(&base.with_file_name(format!("PartOut_{:04}.vtk", r.part)))
                .unwrap();
        assert_eq!(v.points.len(), r.idp.len());
        let m = v.field("Motive").unwrap();
        assert_eq!(
            m.values.iter().map(|&x| x as u8).collect::<Vec<_>>(),
            r.motive
        );
    }
}

#[test]
fn vorticity_of_a_rigid_rotation() {
    // v = Ω × r with Ω = ω ŷ in the x-z plane: v = ω (z − zc, 0, −(x − xc)), ∇×v = 2ω ŷ.
    let tmp = tempfile::tempdir().unwrap();
    let (dp, w) = (0.02, 1.5);
    let f = tmp.path().join("rot.bi4");
    lattice_part(
        &f,
        dp,
        1.0,
        1.0,
        |p| [(w * (p[2] - 0.5)) as f32, 0.0, (-w * (p[0] - 0.5)) as f32],
        |_| 1000.0,
    );
    let base = tmp.path().join("v/Rot");
    ok(&[
        "partvtk",
        "-filedata",
        f.to_str().unwrap(),
        "-savevtk",
        base.to_str().unwrap(),
        "-vars:-all,+vor",
        "-onlypos:0.2:-1:0.2:0.8:1:0.8",
    ]);
    let v = surge::io::vtk_legacy::read(&tmp.path().join("v/Rot_0000.vtk")).unwrap();
    let vor = v.field("Vor").unwrap();
    assert_eq!(vor.components, 3);
    assert!(!v.points.is_empty());
    for k in 0..v.points.len() {
        // Interior particles (≥ 0.2 m = 5h from the edges): the SPH curl of a linear field is
        // exact up to the lattice's kernel-gradient normalisation, Σ V (r_j − r_i)⊗∇W = −I to
        // ~1e-3 for Wendland at h/dp = 2; 1 % covers it.
        let got = [
            vor.values[3 * k],
            vor.values[3 * k + 1],
            vor.values[3 * k + 2],
        ];
        assert!(got[0].abs() < 1e-3 && got[2].abs() < 1e-3, "{got:?}");
        assert!(
            (got[1] - 2.0 * w).abs() < 0.01 * 2.0 * w,
            "ω_y {} vs {}",
            got[1],
            2.0 * w
        );
    }
}

#[test]
fn dirdata_of_a_run_folder_reads_its_data_subfolder() {
    // DualSPHysics's VRes scripts pass `-dirdata <dirout>` (their zones are in
    // <dirout>/data_vresNN); surge writes such a run as one case in <dirout>/data. Given a
    // folder without Part files whose data/ has them, the tools read data/ and say so; the
    // output is the same file as with `-dirdata <dirout>/data`.
    let run = ref_run();
    let tmp = tempfile::tempdir().unwrap();
    let a = tmp.path().join("a/Fluid");
    let b = tmp.path().join("b/Fluid");
    let o = common::surge_output(&[
        "partvtk",
        "-dirdata",
        common::path_str(&run),
        "-savevtk",
        common::path_str(&a),
        "-last:10",
    ]);
    let text = common::output_text(&o);
    assert!(o.status.success(), "{text}");
    assert!(text.contains("holds no Part files; reading"), "{text}");
    let data = run.join("data");
    ok(&[
        "partvtk",
        "-dirdata",
        common::path_str(&data),
        "-savevtk",
        common::path_str(&b),
        "-last:10",
    ]);
    for part in ["Fluid_0000.vtk", "Fluid_0010.vtk"] {
        let fa = std::fs::read(a.with_file_name(part)).unwrap();
        let fb = std::fs::read(b.with_file_name(part)).unwrap();
        assert!(!fa.is_empty() && fa == fb, "{part} differs");
    }
    // A folder with neither Part files nor a data/ subfolder stays an error.
    let empty = tmp.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let o = common::surge_output(&[
        "partvtk",
        "-dirdata",
        common::path_str(&empty),
        "-savevtk",
        common::path_str(&a),
    ]);
    assert!(!o.status.success());
}
