//! Post-processing of variable-resolution files (issue 7, docs/vr.md §5): MeasureTool and
//! IsoSurface take each particle's own mass and h from the `Mass`/`Hvar` arrays, and
//! ComputeForces refuses such files rather than use one mass and one h.
//!
//! The case is compat's refined flat tank (compat/cases/PistonTankVR2D_Def.xml) generated at
//! coarse dp 0.1 m: the free surface z = 0.5 m is fine (dp 0.05 m) over x < 3.5 m and coarse
//! beyond the band. Away from the band the Eulerian generation lays GenCase's own lattice of
//! that level with c_i = 1 (docs/vr.md §4.1), so a column there must measure what the uniform
//! tank (compat/cases/PistonTank2D_Def.xml, the same geometry) generated at that dp measures.
use std::path::{Path, PathBuf};
mod common;
use common::{path_str as s, surge_fails, surge_ok};

fn compat_case(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("compat/cases")
        .join(name)
}

fn gencase(dir: &Path, def: &str, dp: &str) -> PathBuf {
    let case = dir.join("T");
    surge_ok(&[
        "gencase",
        s(&compat_case(def)),
        s(&case),
        &format!("-dp:{dp}"),
    ]);
    case.with_extension("bi4")
}

/// `surge measuretool -elevation` on columns at x = 1 m (fine in the VR file) and x = 6 m
/// (coarse): the two elevations and the Kcorr at two points deep in the water there.
fn measure(bi4: &Path, out: &Path) -> ([f64; 2], [f64; 2]) {
    let base = out.join("m");
    surge_ok(&[
        "measuretool",
        "-filedata",
        s(bi4),
        "-pointsdef:ptels[x=1:5:6,y=0:1:0,z=0.2:0.002:0.8]",
        "-onlytype:-all,+fluid",
        "-elevation",
        "-savecsv",
        s(&base),
    ]);
    surge_ok(&[
        "measuretool",
        "-filedata",
        s(bi4),
        "-pointsdef:pt=1:0:0.42,pt=6:0:0.3",
        "-onlytype:-all,+fluid",
        "-vars:kcorr",
        "-savecsv",
        s(&base),
    ]);
    let last = |f: &str| -> [f64; 2] {
        let t = std::fs::read_to_string(out.join(f)).unwrap();
        let l = t.lines().last().unwrap();
        let v: Vec<f64> = l
            .split(';')
            .skip(2)
            .filter(|x| !x.trim().is_empty())
            .map(|x| x.trim().parse().unwrap())
            .collect();
        [v[0], v[1]]
    };
    (last("m_Elevation.csv"), last("m_Kcorr.csv"))
}

#[test]
fn measuretool_and_isosurface_use_each_particles_mass_and_h() {
    let tmp = tempfile::tempdir().unwrap();
    let vr = gencase(&tmp.path().join("vr"), "PistonTankVR2D_Def.xml", "0.1");
    let fine = gencase(&tmp.path().join("fine"), "PistonTank2D_Def.xml", "0.05");
    let coarse = gencase(&tmp.path().join("coarse"), "PistonTank2D_Def.xml", "0.1");
    let (e_vr, k_vr) = measure(&vr, tmp.path().join("vr").as_path());
    let (e_f, _) = measure(&fine, tmp.path().join("fine").as_path());
    let (e_c, _) = measure(&coarse, tmp.path().join("coarse").as_path());
    eprintln!(
        "elevation VR {e_vr:?}, uniform 0.05 {e_f:?}, uniform 0.1 {e_c:?}; Kcorr VR {k_vr:?}"
    );
    // The surface of a GenCase box sits about 0.7 dp above its top particle row by the 0.4
    // rule, so the fine and coarse columns differ by about 0.035 m; each VR column must
    // give its level's value. 3 mm (6% of the fine dp): at this coarse dp the fine layer is
    // only three fine rows above the band, and the calibrated masses of those rows (up to
    // 12% off m(x), docs/vr.md §4.1) move the fine column by 1.0 mm (measured); the wrong h
    // or mass moves it by centimetres (one h and mass, the case's coarse ones, put the fine
    // column 0.035 m off).
    assert!(
        (e_vr[0] - e_f[0]).abs() < 3e-3,
        "fine column: VR {} vs uniform fine {}",
        e_vr[0],
        e_f[0]
    );
    assert!(
        (e_vr[1] - e_c[1]).abs() < 3e-3,
        "coarse column: VR {} vs uniform coarse {}",
        e_vr[1],
        e_c[1]
    );
    assert!((e_f[0] - e_c[1]).abs() > 0.02, "the two levels must differ");
    // Inside the water (x = 1: z = 0.42, between the band below z = 0.35 and the surface; x =
    // 6: z = 0.3) Σ V_j W(h_j) is about 1 (0.63% off on a uniform lattice at h/dp = 1.2√2,
    // docs/vr.md §4.1; the calibrated masses near the band add about 1%): 3% bounds it; the
    // coarse mass on the fine particles would give about 4.
    for (k, at) in k_vr.iter().zip(["x = 1 (fine)", "x = 6 (coarse)"]) {
        assert!((k - 1.0).abs() < 0.03, "Kcorr at {at}: {k}");
    }

    // IsoSurface: the 2D contour c = 1/2 over the same two columns. The grid is of the finest
    // dp (0.05 m) in the VR file. The contour's z near x = 1 and x = 6 must be the uniform
    // files' within 5 mm: measured 3.7 mm at x = 1 (the calibrated masses of the thin fine
    // layer, as for the elevation) and 1.7 mm at x = 6 (the VR grid is 0.05 m there, the
    // uniform coarse file's 0.1 m); one coarse mass and h would put the fine column's contour
    // centimetres higher.
    let iso_z = |bi4: &Path, x: f64| -> f64 {
        let snap = surge::post::part::read_snapshot(bi4).unwrap();
        let nb = snap.consts.nbound();
        let sel: Vec<u32> = (0..snap.len() as u32)
            .filter(|&i| snap.arrays.idp[i as usize] as u64 >= nb)
            .collect();
        let surf = surge::post::isosurface::surface_of(&snap, &sel).unwrap();
        // The top crossing near the column x: the highest contour vertex within one coarse dp
        // (the uniform coarse grid has vertices only every 0.1 m).
        surf.mesh
            .vertices
            .iter()
            .filter(|v| (v[0] - x).abs() < 0.1)
            .map(|v| v[2])
            .fold(f64::NEG_INFINITY, f64::max)
    };
    for (x, uni) in [(1.0, &fine), (6.0, &coarse)] {
        let (a, b) = (iso_z(&vr, x), iso_z(uni, x));
        eprintln!("isosurface at x = {x}: VR {a}, uniform {b}");
        assert!(
            (a - b).abs() < 5e-3,
            "isosurface at x = {x}: VR {a}, uniform {b}"
        );
    }

    // ComputeForces needs the map's ∇h for the pair term: a clear refusal.
    surge_fails(
        &[
            "computeforces",
            "-filedata",
            s(&vr),
            "-onlymk:10",
            "-savecsv",
            s(&tmp.path().join("f.csv")),
        ],
        &["Mass/Hvar", "variable-resolution"],
    );
}
