//! The suite's outputs: `error_vs_runtime.csv` (one row per run), `error_vs_runtime.png`
//! (log-log error against wall time, a panel per case with a line per option, src/plot) and `report.md`
//! (observed convergence orders, the best option at each run-time budget, the stability tier and
//! the drop-in scripts). All files are written atomically.

use super::registry::{AccuracyCase, accuracy_cases};
use super::{Row, Status, SuiteResult, Tier};
use crate::error::Result;
use crate::io::atomic::write_atomic;
use crate::plot::{Axis, Chart, Series, palette};
use std::fmt::Write as _;
use std::path::Path;

fn csv_field(s: &str) -> String {
    if s.contains(',') || s.contains('"') {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn num(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.6e}")
    } else {
        String::new()
    }
}

/// The CSV text: case, option, dp, particles, steps, wall seconds, error measure, error value,
/// status (ok / not available / FAILED) and its reason.
pub fn csv_text(rows: &[Row]) -> String {
    let mut s = String::from(
        "case,option,dp,particles,steps,wall_s,error_measure,error_value,status,reason\n",
    );
    for r in rows {
        let ok = r.status == Status::Ok;
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{}",
            r.case,
            r.option,
            r.dp,
            if ok {
                r.particles.to_string()
            } else {
                String::new()
            },
            if ok {
                r.steps.to_string()
            } else {
                String::new()
            },
            if ok {
                format!("{:.3}", r.wall_s)
            } else {
                String::new()
            },
            csv_field(&r.error_name),
            if ok { num(r.error) } else { String::new() },
            r.status.word(),
            csv_field(r.status.reason())
        );
    }
    s
}

/// Least-squares slope of ln y against ln x over the positive finite pairs (None below 2).
pub fn loglog_slope(pts: &[(f64, f64)]) -> Option<f64> {
    let p: Vec<(f64, f64)> = pts
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0 && x.is_finite() && y.is_finite())
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if p.len() < 2 {
        return None;
    }
    let n = p.len() as f64;
    let mx = p.iter().map(|q| q.0).sum::<f64>() / n;
    let my = p.iter().map(|q| q.1).sum::<f64>() / n;
    let sxx: f64 = p.iter().map(|q| (q.0 - mx).powi(2)).sum();
    let sxy: f64 = p.iter().map(|q| (q.0 - mx) * (q.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

fn ok_rows<'a>(rows: &'a [Row], case: &str, option: &str) -> Vec<&'a Row> {
    let mut v: Vec<&Row> = rows
        .iter()
        .filter(|r| r.case == case && r.option == option && r.status == Status::Ok)
        .collect();
    v.sort_by(|a, b| b.dp.total_cmp(&a.dp));
    v
}

/// The best (lowest error) run among those that took at most `budget` seconds.
pub fn best_within<'a>(rows: &'a [Row], case: &str, budget: f64) -> Option<&'a Row> {
    rows.iter()
        .filter(|r| r.case == case && r.status == Status::Ok && r.wall_s <= budget)
        .filter(|r| r.error.is_finite())
        .min_by(|a, b| a.error.total_cmp(&b.error))
}

/// The charts of error against wall time: one panel per case (in the order the cases ran),
/// one line per option, each option in the same colour in every panel (its place in
/// [`registry::OPTIONS`](super::registry::OPTIONS)).
pub fn charts(rows: &[Row]) -> Vec<Chart> {
    let mut cases: Vec<&str> = Vec::new();
    for r in rows.iter().filter(|r| r.status == Status::Ok) {
        if !cases.contains(&r.case.as_str()) {
            cases.push(&r.case);
        }
    }
    cases
        .iter()
        .map(|&case| {
            let mut c = Chart::new(
                case,
                Axis::log("wall time of surge run [s]"),
                Axis::log("error (the case's measure)"),
            );
            for (k, opt) in super::registry::OPTIONS.iter().enumerate() {
                let mut pts: Vec<(f64, f64)> = ok_rows(rows, case, opt.name)
                    .iter()
                    .map(|q| (q.wall_s, q.error))
                    .collect();
                if pts.is_empty() {
                    continue;
                }
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                c.push(
                    Series::line(opt.name, pts)
                        .with_markers()
                        .with_color(palette(k)),
                );
            }
            c
        })
        .collect()
}

/// Columns of panels in `error_vs_runtime.png`, and the size of one panel in pixels.
const PANEL_COLS: usize = 3;
const PANEL_SIZE: (u32, u32) = (640, 480);

/// Writes the figure of [`charts`] (`error_vs_runtime.png`) at `path`.
pub fn write_figure(rows: &[Row], path: &Path) -> Result<()> {
    crate::plot::write_png_panels(&charts(rows), PANEL_COLS, PANEL_SIZE, path)
}

/// The rows of a CSV text written by [`csv_text`] (the figure can be redrawn from a suite's
/// CSV: `cargo run --release --example compat_figure`). The error measure and the reason
/// come back unquoted; a status other than ok comes back as not available or failed with its
/// reason.
pub fn rows_from_csv(text: &str) -> Result<Vec<Row>> {
    let bad = |n: usize, what: &str| {
        crate::error::Error::Generation(format!("compat CSV line {n}: {what}"))
    };
    let mut rows = Vec::new();
    for (k, line) in text.lines().enumerate().skip(1) {
        let n = k + 1;
        if line.is_empty() {
            continue;
        }
        // Fields separated by commas; a field in double quotes may hold commas and "".
        let (mut f, mut cur, mut quoted, mut chars) =
            (Vec::new(), String::new(), false, line.chars().peekable());
        while let Some(c) = chars.next() {
            match (c, quoted) {
                ('"', true) if chars.peek() == Some(&'"') => {
                    cur.push('"');
                    chars.next();
                }
                ('"', _) => quoted = !quoted,
                (',', false) => f.push(std::mem::take(&mut cur)),
                _ => cur.push(c),
            }
        }
        f.push(cur);
        if f.len() != 10 {
            return Err(bad(n, &format!("{} fields, expected 10", f.len())));
        }
        let num = |i: usize| -> Result<f64> {
            if f[i].is_empty() {
                return Ok(f64::NAN);
            }
            f[i].parse()
                .map_err(|_| bad(n, &format!("field {} is not a number: {}", i + 1, f[i])))
        };
        let status = match f[8].as_str() {
            "ok" => Status::Ok,
            "not available" => Status::NotAvailable(f[9].clone()),
            _ => Status::Failed(f[9].clone()),
        };
        rows.push(Row {
            case: f[0].clone(),
            option: f[1].clone(),
            dp: num(2)?,
            particles: num(3)?.max(0.0) as u64,
            steps: num(4)?.max(0.0) as u64,
            wall_s: num(5)?,
            error_name: f[6].clone(),
            error: num(7)?,
            status,
            detail: String::new(),
        });
    }
    Ok(rows)
}

fn fmt_s(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.2}")
    } else {
        "–".into()
    }
}

/// The Markdown report.
pub fn markdown(res: &SuiteResult, tier: Tier, cmd: &str) -> String {
    let mut s = String::new();
    let tier_name = match tier {
        Tier::Quick => "quick",
        Tier::Full => "full",
    };
    let _ = writeln!(s, "# surge compat report ({tier_name} tier)\n");
    let _ = writeln!(
        s,
        "Generated by `{cmd}` ({}). Wall times are measured around each `surge run` process on the machine that ran the suite; \"not available\" means surge rejected the case or option as not supported (or does not know the option) — a feature still to come, not a failure.\n",
        crate::io::run_logs::date_now()
    );
    let _ = writeln!(
        s,
        "**Result: {}**\n",
        if res.failures.is_empty() {
            "PASS".to_string()
        } else {
            format!("FAIL ({} problems)", res.failures.len())
        }
    );
    for f in &res.failures {
        let _ = writeln!(s, "- {f}");
    }
    if !res.timing.is_empty() {
        let (w, c): (f64, f64) = res
            .timing
            .iter()
            .fold((0.0, 0.0), |a, t| (a.0 + t.1, a.1 + t.2));
        let parts: Vec<String> = res
            .timing
            .iter()
            .map(|(p, w, c)| format!("{p} {w:.0} s wall / {c:.0} s CPU"))
            .collect();
        let _ = writeln!(
            s,
            "Duration of this run of the suite: {w:.0} s wall ({}), {c:.0} s CPU time of the surge processes (user + system; the surge runs use {} threads, so on an idle machine of that many cores the suite takes about {:.0} s).\n",
            parts.join(", "),
            rayon::current_num_threads(),
            c / rayon::current_num_threads().max(1) as f64
        );
    }
    let _ = writeln!(
        s,
        "\n## Accuracy against run time\n\n![error against run time](error_vs_runtime.png)\n"
    );
    for case in accuracy_cases() {
        let rows: Vec<&Row> = res.rows.iter().filter(|r| r.case == case.name).collect();
        if rows.is_empty() {
            continue;
        }
        case_section(&mut s, &case, &res.rows, tier);
    }
    let _ = writeln!(s, "## Stability tier\n");
    let _ = writeln!(
        s,
        "| case | scene | particles | steps | wall s | outcome | detail |\n|---|---|---|---|---|---|---|"
    );
    for r in &res.stability {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            r.name,
            r.what,
            r.particles,
            r.steps,
            fmt_s(r.wall_s),
            r.outcome,
            r.detail.replace('|', "/")
        );
    }
    let _ = writeln!(s, "\n## Drop-in run scripts\n");
    let _ = writeln!(
        s,
        "Each official script runs unmodified, from a copy of its example folder in the official layout (`examples/main/<folder>` beside `bin/linux` holding `surge shims`). Only the copy of the case XML differs: dp coarsened and TimeMax shortened as listed. A script that reaches a tool surge does not provide yet stops there (\"not available\").\n"
    );
    let _ = writeln!(
        s,
        "| script | tools it calls | not provided yet | wall s | changes to the case copy | result |\n|---|---|---|---|---|---|"
    );
    for r in &res.dropin {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {}{} |",
            r.script,
            r.tools.join(", "),
            if r.missing.is_empty() {
                "–".to_string()
            } else {
                r.missing.join(", ")
            },
            fmt_s(r.wall_s),
            r.changes,
            r.status.word(),
            if r.status.reason().is_empty() {
                String::new()
            } else {
                format!(": {}", r.status.reason().replace('|', "/"))
            }
        );
    }
    s
}

/// The VR runs of `case` paired with the uniform run (`baseline`) at their finest dp, coarse
/// dp / `ratio`, where both ran: issue 7's acceptance compares a VR run with the uniform run
/// at its fine resolution (an error close to it, with fewer particles and less run time).
pub fn vr_fine_pairs<'a>(rows: &'a [Row], case: &str, ratio: f64) -> Vec<(&'a Row, &'a Row)> {
    let base = ok_rows(rows, case, "baseline");
    rows.iter()
        .filter(|r| r.case == case && r.status == Status::Ok && r.option.starts_with("vr"))
        .filter_map(|r| {
            base.iter()
                .find(|b| (b.dp * ratio / r.dp - 1.0).abs() < 1e-6)
                .map(|b| (r, *b))
        })
        .collect()
}

fn vr_fine_section(s: &mut String, case: &AccuracyCase, rows: &[Row]) {
    let pairs = vr_fine_pairs(rows, case.name, super::registry::VR_DPRATIO);
    if pairs.is_empty() {
        return;
    }
    let _ = writeln!(
        s,
        "\nVR against the uniform run at its finest dp (the coarse dp / {}; issue 7 asks for an error close to it with at least 40% fewer particles and less run time):\n\n| option | coarse dp | particles | wall s | error | uniform dp | particles | wall s | error | fewer particles | wall ratio |\n|---|---|---|---|---|---|---|---|---|---|---|",
        super::registry::VR_DPRATIO
    );
    for (v, b) in pairs {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.4e} | {} | {} | {} | {:.4e} | {:.0}% | {:.2} |",
            v.option,
            v.dp,
            v.particles,
            fmt_s(v.wall_s),
            v.error,
            b.dp,
            b.particles,
            fmt_s(b.wall_s),
            b.error,
            100.0 * (1.0 - v.particles as f64 / b.particles.max(1) as f64),
            v.wall_s / b.wall_s.max(1e-9)
        );
    }
}

fn case_section(s: &mut String, case: &AccuracyCase, rows: &[Row], tier: Tier) {
    let _ = writeln!(
        s,
        "### {}\n\n{}. Error: {}; threshold {} at the finest dp of the tier ({}).",
        case.name, case.what, case.error_name, case.threshold, case.threshold_reason
    );
    if !case.needs.is_empty() {
        let _ = writeln!(s, "Needs: {}.", case.needs);
    }
    let _ = writeln!(
        s,
        "\n| option | dp | particles | steps | wall s | error | status | detail |\n|---|---|---|---|---|---|---|---|"
    );
    // Runs that finished or failed get a row each; options that are not available are listed
    // once below the table with their reason.
    let mut unavailable: Vec<(String, String)> = Vec::new();
    for r in rows.iter().filter(|r| r.case == case.name) {
        if let Status::NotAvailable(why) = &r.status {
            if !unavailable.iter().any(|(o, _)| o == &r.option) {
                unavailable.push((r.option.clone(), why.clone()));
            }
            continue;
        }
        let ok = r.status == Status::Ok;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            r.option,
            r.dp,
            if ok {
                r.particles.to_string()
            } else {
                "–".into()
            },
            if ok {
                r.steps.to_string()
            } else {
                "–".into()
            },
            if ok { fmt_s(r.wall_s) } else { "–".into() },
            if ok {
                format!("{:.4e}", r.error)
            } else {
                "–".into()
            },
            if ok {
                "ok".to_string()
            } else {
                format!(
                    "{}: {}",
                    r.status.word(),
                    r.status.reason().replace('|', "/")
                )
            },
            r.detail.replace('|', "/")
        );
    }
    if !unavailable.is_empty() {
        let _ = writeln!(s, "\nNot available in this build (at every dp):\n");
        for (o, why) in &unavailable {
            let _ = writeln!(s, "- {o}: {}", why.replace('|', "/"));
        }
    }
    vr_fine_section(s, case, rows);
    let mut opts: Vec<&str> = Vec::new();
    for r in rows
        .iter()
        .filter(|r| r.case == case.name && r.status == Status::Ok)
    {
        if !opts.contains(&r.option.as_str()) {
            opts.push(&r.option);
        }
    }
    if opts.is_empty() {
        let _ = writeln!(s, "\nNo option ran: not available in this build.\n");
        return;
    }
    let _ = writeln!(
        s,
        "\nObserved convergence (least-squares slopes over the dps that ran; error ∝ dp^p and error ∝ wall^-q):\n"
    );
    for o in &opts {
        let ok = ok_rows(rows, case.name, o);
        let p = loglog_slope(&ok.iter().map(|r| (r.dp, r.error)).collect::<Vec<_>>());
        let q = loglog_slope(&ok.iter().map(|r| (r.wall_s, r.error)).collect::<Vec<_>>());
        let _ = writeln!(
            s,
            "- {o}: p = {}, q = {} ({} resolutions){}",
            p.map(|v| format!("{v:.2}")).unwrap_or("–".into()),
            q.map(|v| format!("{:.2}", -v)).unwrap_or("–".into()),
            ok.len(),
            if ok.len() < case.dps(tier).len() {
                " — some resolutions did not run"
            } else {
                ""
            }
        );
    }
    // Budgets: the wall times that occurred, rounded up to 1-2-5 steps.
    let mut budgets: Vec<f64> = Vec::new();
    for r in rows
        .iter()
        .filter(|r| r.case == case.name && r.status == Status::Ok)
    {
        let e = r.wall_s.max(1e-3).log10().floor();
        let b = [1.0, 2.0, 5.0, 10.0]
            .iter()
            .map(|m| m * 10f64.powf(e))
            .find(|b| *b >= r.wall_s)
            .unwrap_or(10f64.powf(e + 1.0));
        if !budgets.iter().any(|x| (x - b).abs() < 1e-9 * b) {
            budgets.push(b);
        }
    }
    budgets.sort_by(|a, b| a.total_cmp(b));
    let _ = writeln!(
        s,
        "\nBest option per run-time budget:\n\n| budget (wall s) | best option | dp | error |\n|---|---|---|---|"
    );
    for b in budgets {
        if let Some(r) = best_within(rows, case.name, b) {
            let _ = writeln!(s, "| ≤ {b} | {} | {} | {:.4e} |", r.option, r.dp, r.error);
        }
    }
    let _ = writeln!(s);
}

/// Writes `error_vs_runtime.csv`, `error_vs_runtime.png` and `report.md` into `dir`.
pub fn write_all(dir: &Path, res: &SuiteResult, tier: Tier, cmd: &str) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| crate::error::Error::io(dir, e))?;
    write_atomic(
        &dir.join("error_vs_runtime.csv"),
        csv_text(&res.rows).as_bytes(),
    )?;
    write_figure(&res.rows, &dir.join("error_vs_runtime.png"))?;
    write_atomic(&dir.join("report.md"), markdown(res, tier, cmd).as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(option: &str, dp: f64, wall: f64, err: f64) -> Row {
        Row {
            case: "c".into(),
            option: option.into(),
            dp,
            particles: 10,
            steps: 5,
            wall_s: wall,
            error_name: "e, rel".into(),
            error: err,
            status: Status::Ok,
            detail: String::new(),
        }
    }

    #[test]
    fn one_panel_per_case_and_one_colour_per_option() {
        let mut rows = vec![
            row("baseline", 0.1, 1.0, 0.3),
            row("kgc1", 0.1, 2.0, 0.2),
            row("baseline", 0.05, 8.0, 0.1),
        ];
        let mut other = row("kgc1", 0.1, 3.0, 0.4);
        other.case = "d".into();
        rows.push(other);
        let mut failed = row("kgc2", 0.1, 3.0, 0.4);
        failed.status = Status::Failed("blow-up".into());
        rows.push(failed);
        let p = charts(&rows);
        assert_eq!(
            p.iter().map(|c| c.title.as_str()).collect::<Vec<_>>(),
            ["c", "d"]
        );
        let labels: Vec<&str> = p[0].series.iter().map(|s| s.label.as_str()).collect();
        // A failed run draws nothing; the points of a line are sorted by wall time.
        assert_eq!(labels, ["baseline", "kgc1"]);
        assert_eq!(p[0].series[0].points, [(1.0, 0.3), (8.0, 0.1)]);
        // kgc1 has the same colour in both panels.
        assert_eq!(p[0].series[1].color, p[1].series[0].color);
        assert_ne!(p[0].series[0].color, p[0].series[1].color);
    }

    /// A VR row is paired with the baseline at its coarse dp / 2 where that ran, and only
    /// then; the report's table gives the particles saved and the wall-time ratio.
    #[test]
    fn vr_rows_pair_with_the_uniform_fine_run() {
        let mut rows = vec![
            row("baseline", 0.1, 10.0, 0.34),
            row("baseline", 0.05, 40.0, 0.2),
            row("vr-relaxed", 0.1, 30.0, 0.16),
            row("vr", 0.07, 60.0, 0.6),
            row("kgc1", 0.1, 11.0, 0.3),
        ];
        rows[1].particles = 2237;
        rows[2].particles = 1069;
        let p = vr_fine_pairs(&rows, "c", 2.0);
        assert_eq!(p.len(), 1);
        assert_eq!(
            (p[0].0.option.as_str(), p[0].0.dp, p[0].1.dp),
            ("vr-relaxed", 0.1, 0.05)
        );
        let cases = super::super::registry::accuracy_cases();
        let case = cases.iter().find(|c| c.name == "piston2d").unwrap();
        let mut named = rows.clone();
        named.iter_mut().for_each(|r| r.case = "piston2d".into());
        let mut s = String::new();
        vr_fine_section(&mut s, case, &named);
        assert!(
            s.contains("| vr-relaxed | 0.1 | 1069 |")
                && s.contains("| 0.05 | 2237 |")
                && s.contains("| 52% | 0.75 |"),
            "{s}"
        );
    }

    #[test]
    fn csv_rows_read_back() {
        let mut rows = vec![row("kgc1", 0.05, 2.5, 0.125)];
        rows[0].error_name = "max(|a|, \"b\")".into();
        let mut na = row("vr", 0.05, 0.0, f64::NAN);
        na.status = Status::NotAvailable("needs x, y".into());
        rows.push(na);
        let back = rows_from_csv(&csv_text(&rows)).unwrap();
        assert_eq!(back.len(), 2);
        assert_eq!((back[0].option.as_str(), back[0].dp), ("kgc1", 0.05));
        assert_eq!((back[0].wall_s, back[0].error), (2.5, 0.125));
        assert_eq!(back[0].error_name, rows[0].error_name);
        assert_eq!(back[1].status, rows[1].status);
        assert!(rows_from_csv("header\na,b\n").is_err());
    }

    #[test]
    fn slope_and_budget() {
        // error = dp^2 exactly: order 2.
        let pts: Vec<(f64, f64)> = [0.1, 0.05, 0.025].iter().map(|&d| (d, d * d)).collect();
        assert!((loglog_slope(&pts).unwrap() - 2.0).abs() < 1e-12);
        let rows = vec![
            row("a", 0.1, 1.0, 0.3),
            row("b", 0.1, 2.0, 0.1),
            row("a", 0.05, 8.0, 0.05),
        ];
        assert_eq!(best_within(&rows, "c", 1.5).unwrap().option, "a");
        assert_eq!(best_within(&rows, "c", 3.0).unwrap().option, "b");
        assert!((best_within(&rows, "c", 10.0).unwrap().error - 0.05).abs() < 1e-12);
        let csv = csv_text(&rows);
        assert!(
            csv.lines().nth(1).unwrap().contains(",\"e, rel\","),
            "{csv}"
        );
    }
}
