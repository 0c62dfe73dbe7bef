//! `surge compat --quick` (issue 8) end to end: the accuracy cases of the tier (hydrostatic
//! with DBC and with mDBC walls, dam break, Poiseuille, 2D piston waves) at three coarse resolutions with the baseline option,
//! the stability tier and the cheap official run scripts through `surge shims`. The suite itself fails (exit status 1) when an error exceeds its threshold, a
//! stiff case produces NaN without a diagnosis or a drop-in script fails; this test asserts that
//! it passes and that its three outputs are there and consistent.
use std::process::Command;

#[test]
fn quick_tier_passes_and_writes_its_report() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    let o = Command::new(env!("CARGO_BIN_EXE_surge"))
        .args(["compat", "--quick", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    eprintln!("{stdout}\n{}", String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success(), "surge compat --quick failed");
    assert!(stdout.contains("compat: PASS"));
    let csv = std::fs::read_to_string(out.join("error_vs_runtime.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert_eq!(
        header,
        "case,option,dp,particles,steps,wall_s,error_measure,error_value,status,reason"
    );
    // The cases of the quick tier, at three resolutions each, finished with a finite error
    // (piston2d: the moving piston makes waves at the gauges; compat/README.md).
    for case in [
        "hydrostatic",
        "hydrostatic_mdbc",
        "dambreak2d",
        "poiseuille",
        "piston2d",
    ] {
        let ok: Vec<&str> = csv
            .lines()
            .filter(|l| l.starts_with(&format!("{case},baseline,")) && l.contains(",ok,"))
            .collect();
        assert_eq!(ok.len(), 3, "{case}: three baseline resolutions");
        for l in ok {
            let f: Vec<&str> = l.split(',').collect();
            let wall: f64 = f[5].parse().unwrap();
            assert!(wall > 0.0, "measured wall time: {l}");
        }
    }
    let png = std::fs::read(out.join("error_vs_runtime.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("**Result: PASS**"));
    assert!(md.contains("## Stability tier") && md.contains("droplet_free_flight"));
    assert!(md.contains("## Drop-in run scripts"));
}
