//! Run time of surge's variable resolution against the uniform run at its finest dp (issue 7:
//! "fewer particles and less run time"), through the command line as a user runs them:
//! `surge gencase` then `surge run -tmax:T` of each case of xml_cases/ with a `<vres>`
//! refinement under the Eulerian scheme (the file as it is, VariableResolution=1), under the
//! Lagrangian scheme (the same file with VariableResolution=2, docs/vr.md §9) and of its
//! uniform twin (the same file with `<vres active="false">`, VariableResolution=0, at the fine
//! dp), interleaved A/B/C/A/B/C so that load on the machine hits all alike; the least wall
//! time of the repeats is kept.
//! `cargo bench --bench vr`; SURGE_BENCH_TMAX (physical seconds, default 1), SURGE_BENCH_REPEATS
//! (default 2), SURGE_BENCH_CASE (a substring of the case name).
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

fn surge(args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_surge"))
        .args(args)
        .output()
        .expect("run surge");
    assert!(
        o.status.success(),
        "surge {args:?} failed:\n{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// Particles of a generated case (CaseNp of its Case.xml).
fn particles(case: &Path) -> u64 {
    let lc = surge::io::solver_case::load_case(case).expect("load case");
    lc.counts.iter().sum()
}

fn main() {
    let tmax: f64 = std::env::var("SURGE_BENCH_TMAX")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1.0);
    let repeats: usize = std::env::var("SURGE_BENCH_REPEATS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2);
    let only = std::env::var("SURGE_BENCH_CASE").ok();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let tmp = tempfile::tempdir().expect("tempdir");
    // (definition, fine dp of its uniform twin)
    for (name, fine_dp) in [("PistonTankVR2D", "0.025"), ("MovingBoxVR2D", "0.025")] {
        if only.as_deref().is_some_and(|o| !name.contains(o)) {
            continue;
        }
        let def = root.join("xml_cases").join(format!("{name}_Def.xml"));
        let text = std::fs::read_to_string(&def).expect("definition");
        let vr_key = r#"<parameter key="VariableResolution" value="1""#;
        assert!(
            text.contains(vr_key),
            "{name}: VariableResolution=1 expected"
        );
        let lag_def = tmp.path().join(format!("{name}Lagrangian_Def.xml"));
        std::fs::write(
            &lag_def,
            text.replace(vr_key, r#"<parameter key="VariableResolution" value="2""#),
        )
        .expect("write");
        let uni_def = tmp.path().join(format!("{name}Uniform_Def.xml"));
        std::fs::write(
            &uni_def,
            text.replace(r#"<vres active="true">"#, r#"<vres active="false">"#)
                .replace(vr_key, r#"<parameter key="VariableResolution" value="0""#),
        )
        .expect("write");
        let vr_case = tmp.path().join(name).join("vr");
        let lag_case = tmp.path().join(name).join("lag");
        let uni_case = tmp.path().join(name).join("uni");
        surge(&["gencase", s(&def), s(&vr_case)]);
        surge(&["gencase", s(&lag_def), s(&lag_case)]);
        surge(&[
            "gencase",
            s(&uni_def),
            s(&uni_case),
            &format!("-dp:{fine_dp}"),
        ]);
        let tm = format!("-tmax:{tmax}");
        let mut best = [f64::INFINITY; 3];
        for _ in 0..repeats {
            for (k, case) in [&vr_case, &lag_case, &uni_case].into_iter().enumerate() {
                let out = tmp.path().join(name).join(format!("out{k}"));
                let t = Instant::now();
                surge(&["run", s(case), s(&out), &tm, "-svres:0", "-sv:none"]);
                best[k] = best[k].min(t.elapsed().as_secs_f64());
            }
        }
        let (nv, nu) = (particles(&vr_case), particles(&uni_case));
        println!(
            "{name} ({tmax} s simulated): VR {nv} particles, Eulerian {:.2} s wall, Lagrangian {:.2} s wall; uniform dp {fine_dp} {nu} particles {:.2} s wall; VR/uniform: particles {:.3}, wall Eulerian {:.3}, Lagrangian {:.3}",
            best[0],
            best[1],
            best[2],
            nv as f64 / nu as f64,
            best[0] / best[2],
            best[1] / best[2]
        );
    }
}
