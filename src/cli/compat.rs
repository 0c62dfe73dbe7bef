//! `surge compat [--quick|--full] [--out DIR]`: runs the compat suite (src/compat) and writes
//! DIR/error_vs_runtime.csv, DIR/error_vs_runtime.png and DIR/report.md. Exit status 1 when a
//! case's error exceeds its threshold, a stability case fails without a diagnosis, or a
//! drop-in script fails; "not available" features do not fail the suite.

use crate::compat::{Env, Tier, default_shared, report, run_suite};
use crate::error::{Error, Result};
use std::io::Write;
use std::path::PathBuf;

pub const USAGE: &str = "\
Usage: surge compat [--quick|--full] [--out DIR] [--shared DIR] [--work DIR] [--keep] [--only PART]
                    [--option NAME[,NAME...]]

  --quick        the CI tier (default): coarse resolutions, a few minutes
  --full         the full tier: finer resolutions, longer stability runs, all run scripts
  --out DIR      where error_vs_runtime.csv/.png and report.md go (default compat/report-<tier>)
  --shared DIR   folder with dsph_cases/ and validation/ (default: ../shared of the crate)
  --work DIR     scratch folder for the runs (default DIR/work, removed at the end unless --keep)
  --keep         keep every generated case and run output
  --only PART    run only 'accuracy', 'stability', 'dropin' or one case by name
  --option LIST  accuracy cases: run only these execution options of the tier (comma-separated
                 names of the report: baseline, kgc1, kgc2, vr, vr+kgc, vr-lagrangian, vr-relaxed)

Cases on request run only when named with --only, never in a whole tier (hours of CPU):
  cavity400_talk  lid-driven cavity, Re 400, at the talk's dp 0.01 / 0.007 / 0.005 to 30 s
                  (surge compat --full --only cavity400_talk)";

pub fn run(argv: &[String]) -> Result<()> {
    let mut tier = Tier::Quick;
    let (mut out, mut shared, mut work, mut only) = (None, None, None, None);
    let mut options: Option<Vec<String>> = None;
    let mut keep = false;
    let mut it = argv.iter();
    while let Some(a) = it.next() {
        let mut val = |name: &str| {
            it.next()
                .cloned()
                .ok_or_else(|| Error::Usage(format!("compat: {name} needs a value\n\n{USAGE}")))
        };
        match a.as_str() {
            "--quick" => tier = Tier::Quick,
            "--full" => tier = Tier::Full,
            "--out" => out = Some(PathBuf::from(val("--out")?)),
            "--shared" => shared = Some(PathBuf::from(val("--shared")?)),
            "--work" => work = Some(PathBuf::from(val("--work")?)),
            "--only" => only = Some(val("--only")?),
            "--option" => {
                let list = val("--option")?;
                options = Some(list.split(',').map(|n| n.trim().to_string()).collect());
            }
            "--keep" => keep = true,
            "-h" | "--help" => {
                println!("{USAGE}");
                return Ok(());
            }
            other => {
                return Err(Error::Usage(format!(
                    "compat: unknown argument '{other}'\n\n{USAGE}"
                )));
            }
        }
    }
    if let Some(names) = &options {
        check_options(names, tier)?;
    }
    let out = out.unwrap_or_else(|| {
        PathBuf::from(match tier {
            Tier::Quick => "compat/report-quick",
            Tier::Full => "compat/report",
        })
    });
    let own_work = work.is_none();
    let work = work.unwrap_or_else(|| out.join("work"));
    std::fs::create_dir_all(&work).map_err(|e| Error::io(&work, e))?;
    let abs = |p: PathBuf| p.canonicalize().map_err(|e| Error::io(&p, e));
    let surge = std::env::current_exe()
        .and_then(|p| p.canonicalize())
        .map_err(|e| Error::Usage(format!("compat: cannot locate the surge executable: {e}")))?;
    let log = |m: &str| {
        println!("{m}");
        let _ = std::io::stdout().flush();
    };
    let env = Env {
        surge,
        shared: abs(shared.unwrap_or_else(default_shared))?,
        work: abs(work.clone())?,
        tier,
        keep,
        options,
        log: &log,
    };
    let res = run_suite(&env, only.as_deref())?;
    let cmd = format!("surge compat {}", argv.join(" "));
    report::write_all(&out, &res, tier, cmd.trim())?;
    if own_work && !keep {
        let _ = std::fs::remove_dir_all(&work);
    }
    println!("report: {}", out.join("report.md").display());
    if res.failures.is_empty() {
        println!("compat: PASS");
        Ok(())
    } else {
        for f in &res.failures {
            println!("FAILED: {f}");
        }
        Err(Error::Generation(format!(
            "compat: {} problem(s), see {}",
            res.failures.len(),
            out.join("report.md").display()
        )))
    }
}

/// Every name of `--option` is an execution option the tier runs (else nothing of it would run).
fn check_options(names: &[String], tier: Tier) -> Result<()> {
    let name_list = |t: Tier| -> Vec<&str> {
        crate::compat::registry::options(t)
            .iter()
            .map(|o| o.name)
            .collect()
    };
    let (in_tier, known) = (name_list(tier), name_list(Tier::Full));
    for n in names {
        if !in_tier.contains(&n.as_str()) {
            let why = if known.contains(&n.as_str()) {
                "is not run in the quick tier (use --full)"
            } else {
                "is not an execution option"
            };
            return Err(Error::Usage(format!(
                "compat: --option: '{n}' {why} (the tier's: {})\n\n{USAGE}",
                in_tier.join(", ")
            )));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn usage_names_every_case_on_request() {
        for c in crate::compat::registry::accuracy_cases() {
            if c.on_request {
                assert!(
                    super::USAGE.contains(c.name),
                    "{} is not in the usage",
                    c.name
                );
            }
        }
    }

    #[test]
    fn option_filter_names_only_options_of_the_tier() {
        use super::{Tier, check_options};
        let v = |n: &[&str]| n.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        assert!(check_options(&v(&["vr-lagrangian", "baseline"]), Tier::Full).is_ok());
        assert!(check_options(&v(&["baseline"]), Tier::Quick).is_ok());
        let e = check_options(&v(&["kgc1"]), Tier::Quick)
            .unwrap_err()
            .to_string();
        assert!(e.contains("'kgc1' is not run in the quick tier"), "{e}");
        let e = check_options(&v(&["vr-ulrich"]), Tier::Full)
            .unwrap_err()
            .to_string();
        assert!(e.contains("'vr-ulrich' is not an execution option"), "{e}");
    }
}
