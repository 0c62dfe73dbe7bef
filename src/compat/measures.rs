//! Error measures of the compat cases, shared with the acceptance tests in tests/ (which call
//! them on the in-memory particle store) and computed here from Part files.
//!
//! * hydrostatic pressure: Shepard-normalised kernel interpolation of the Tait pressure
//!   (formulation spec §3 Wendland kernel, §4 equation of state) against rho0 g (H − z);
//! * dam-break surge front: largest fluid x against the experimental tip positions;
//! * plane Poiseuille flow: row-mean velocity against the series solution of Morris, Fox & Zhu
//!   (1997) eq. 21;
//! * waves: free-surface elevation at a gauge, wave height and period by zero up-crossings,
//!   against the linear (Biesel) piston transfer function H/S = 2(cosh 2kd − 1)/(sinh 2kd + 2kd);
//! * lid-driven cavity: Shepard-interpolated centreline velocities against Ghia, Ghia & Shin
//!   (1982).

use super::parts::Snapshot;
use crate::error::{Error, Result};
use crate::io::solver_case::SolverConstants;
use crate::sph::kernel::{Kernel, Wendland};
use std::path::Path;

// ---------------------------------------------------------------- hydrostatic pressure

/// Constants of the hydrostatic probe.
#[derive(Clone, Copy, Debug)]
pub struct HydroParams {
    pub h: f32,
    pub two_d: bool,
    pub massfluid: f64,
    /// Tait constant B (Pa) and exponent gamma.
    pub b: f64,
    pub gamma: f64,
    pub rho0: f64,
    pub g: f64,
    /// Still-water depth H (free surface at z = H above the bottom z = 0).
    pub depth: f64,
}

/// Shepard-normalised interpolation at (x, z) of the Tait pressure p = B ((ρ/ρ0)^γ − 1) of the
/// fluid particles `pos`/`rhop` (2D: the y coordinate is ignored).
pub fn shepard_pressure(pos: &[[f64; 3]], rhop: &[f32], at: [f64; 3], c: &HydroParams) -> f64 {
    let k = Wendland::new(c.h, c.two_d);
    let (mut num, mut den) = (0.0f64, 0.0f64);
    for (q, &r) in pos.iter().zip(rhop) {
        let dy = if c.two_d { 0.0 } else { q[1] - at[1] };
        let d = ((q[0] - at[0]).powi(2) + dy * dy + (q[2] - at[2]).powi(2)).sqrt() as f32;
        if d < 2.0 * c.h {
            let w = k.w(d) as f64 * c.massfluid / r as f64;
            num += w * c.b * ((r as f64 / c.rho0).powf(c.gamma) - 1.0);
            den += w;
        }
    }
    if den > 0.0 { num / den } else { f64::NAN }
}

/// Time average of the interpolated pressure at probe points (x, z) and its error against
/// rho0 g (H − z), relative to the bottom pressure rho0 g H.
#[derive(Clone, Debug)]
pub struct PressureAverage {
    pub points: Vec<[f64; 3]>,
    sum: Vec<f64>,
    pub samples: usize,
}

impl PressureAverage {
    /// Probes at every (section x, height z) pair.
    pub fn new(sections: &[f64], heights: &[f64]) -> Self {
        let points: Vec<[f64; 3]> = sections
            .iter()
            .flat_map(|&x| heights.iter().map(move |&z| [x, 0.0, z]))
            .collect();
        PressureAverage {
            sum: vec![0.0; points.len()],
            points,
            samples: 0,
        }
    }
    /// Adds one sample (the fluid particles of one instant).
    pub fn add(&mut self, pos: &[[f64; 3]], rhop: &[f32], c: &HydroParams) {
        for (s, &p) in self.sum.iter_mut().zip(&self.points) {
            *s += shepard_pressure(pos, rhop, p, c);
        }
        self.samples += 1;
    }
    /// (probe, mean pressure, exact pressure, relative error) of every probe.
    pub fn table(&self, c: &HydroParams) -> Vec<([f64; 3], f64, f64, f64)> {
        self.points
            .iter()
            .zip(&self.sum)
            .map(|(&p, &s)| {
                let mean = s / self.samples.max(1) as f64;
                let exact = c.rho0 * c.g * (c.depth - p[2]);
                (
                    p,
                    mean,
                    exact,
                    (mean - exact).abs() / (c.rho0 * c.g * c.depth),
                )
            })
            .collect()
    }
    /// Largest relative error over the probes (NaN when a probe saw no fluid).
    pub fn worst(&self, c: &HydroParams) -> f64 {
        self.table(c).iter().map(|t| t.3).fold(0.0, |a, e| {
            if e.is_nan() || a.is_nan() {
                f64::NAN
            } else {
                a.max(e)
            }
        })
    }
}

// ---------------------------------------------------------------- dam-break front

/// Largest x of the fluid particles (the surge front).
pub fn front_x(pos: &[[f64; 3]]) -> f64 {
    pos.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max)
}

/// Reads a two-column CSV table `t,value,...` (lines starting with '#' and a header skipped),
/// keeping rows with t <= t_max.
pub fn read_table2(path: &Path, t_max: f64) -> Result<Vec<(f64, f64)>> {
    let txt = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let rows: Vec<(f64, f64)> = txt
        .lines()
        .filter(|l| !l.starts_with('#'))
        .filter_map(|l| {
            let mut it = l.split(',');
            Some((
                it.next()?.trim().parse().ok()?,
                it.next()?.trim().parse().ok()?,
            ))
        })
        .filter(|(t, _)| *t <= t_max)
        .collect();
    if rows.is_empty() {
        return Err(Error::format(path, "no data rows".to_string()));
    }
    Ok(rows)
}

/// Linear interpolation of a time series at t (clamped at its ends).
pub fn interpolate(track: &[(f64, f64)], t: f64) -> f64 {
    match track.iter().position(|p| p.0 >= t) {
        None => track.last().map(|p| p.1).unwrap_or(f64::NAN),
        Some(0) => track[0].1,
        Some(i) => {
            let (a, b) = (track[i - 1], track[i]);
            a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0)
        }
    }
}

/// Root-mean-square difference between a simulated track (t, x) and the measured (t, x).
pub fn rms_against(track: &[(f64, f64)], measured: &[(f64, f64)]) -> f64 {
    let s: f64 = measured
        .iter()
        .map(|&(t, x)| (interpolate(track, t) - x).powi(2))
        .sum();
    (s / measured.len().max(1) as f64).sqrt()
}

// ---------------------------------------------------------------- Poiseuille

/// Plane Poiseuille start-up flow between no-slip walls z = 0 and z = L driven by a body force
/// F: Morris, Fox & Zhu (1997) eq. 21, `terms` terms of the series.
pub fn poiseuille_series(z: f64, t: f64, l: f64, f: f64, nu: f64, terms: usize) -> f64 {
    use std::f64::consts::PI;
    let steady = f / (2.0 * nu) * z * (l - z);
    let mut s = 0.0;
    for n in 0..terms {
        let m = (2 * n + 1) as f64;
        s += 4.0 * f * l * l / (nu * PI.powi(3) * m.powi(3))
            * (PI * z * m / l).sin()
            * (-m * m * PI * PI * nu * t / (l * l)).exp();
    }
    steady - s
}

/// Largest |mean u of a particle row − series| over the rows, relative to the steady centre
/// speed F L² / (8 ν). Rows are grouped by z within dp/4.
pub fn poiseuille_profile_error(
    pos: &[[f64; 3]],
    vel: &[[f32; 3]],
    t: f64,
    dp: f64,
    (l, f, nu): (f64, f64, f64),
) -> f64 {
    let mut rows: Vec<(f64, f64, usize)> = Vec::new(); // (z, sum u, count)
    for (p, v) in pos.iter().zip(vel) {
        match rows.iter_mut().find(|r| (r.0 - p[2]).abs() < 0.25 * dp) {
            Some(r) => {
                r.1 += v[0] as f64;
                r.2 += 1;
            }
            None => rows.push((p[2], v[0] as f64, 1)),
        }
    }
    let u_max = f * l * l / (8.0 * nu);
    rows.iter()
        .map(|&(z, su, n)| (su / n as f64 - poiseuille_series(z, t, l, f, nu, 200)).abs() / u_max)
        .fold(0.0, f64::max)
}

// ---------------------------------------------------------------- waves

/// A vertical wave gauge as the `swl` gauges of DualSPHysics and `MeasureTool -elevation`
/// measure the free surface (formulation spec §11): walking up the line (x, y, z0..z1) in steps
/// of dp/4, the surface is where the kernel sum Σ_j (m_j/ρ_j) W(P − r_j) of the fluid first
/// drops below `limit` (the spec's masslimit / m_fluid: 0.4 in 2D, 0.5 in 3D) after being above
/// it, linearly interpolated ([`crate::post::interp::surface_position`]).
#[derive(Clone, Copy, Debug)]
pub struct SwlGauge {
    pub x: f64,
    /// Ignored in 2D.
    pub y: f64,
    pub z0: f64,
    pub z1: f64,
}

/// Free-surface z at an [`SwlGauge`] of the fluid particles `pos`/`rhop` (mass `massfluid`).
pub fn swl_surface(
    pos: &[[f64; 3]],
    rhop: &[f32],
    g: &SwlGauge,
    (h, two_d, massfluid, dp): (f32, bool, f64, f64),
) -> f64 {
    let k = Wendland::new(h, two_d);
    let r2 = 2.0 * h as f64;
    let hor = |q: &[f64; 3]| {
        let dy = if two_d { 0.0 } else { q[1] - g.y };
        (q[0] - g.x).powi(2) + dy * dy
    };
    let near: Vec<(f64, f64, f64)> = pos
        .iter()
        .zip(rhop)
        .filter(|(q, _)| hor(q) < r2 * r2)
        .map(|(q, &r)| (hor(q), q[2], massfluid / r as f64))
        .collect();
    let dz = 0.25 * dp;
    let n = ((g.z1 - g.z0) / dz).ceil().max(1.0) as usize;
    let m: Vec<f64> = (0..=n)
        .map(|i| {
            let z = g.z0 + i as f64 * dz;
            near.iter()
                .map(|&(d2, qz, vol)| {
                    let d = (d2 + (qz - z).powi(2)).sqrt();
                    if d < r2 {
                        vol * k.w(d as f32) as f64
                    } else {
                        0.0
                    }
                })
                .sum()
        })
        .collect();
    let limit = if two_d { 0.4 } else { 0.5 };
    g.z0 + dz * crate::post::interp::surface_position(&m, limit)
}

/// [`swl_surface`] for particles of different masses and smoothing lengths (surge's Eulerian
/// variable resolution, docs/vr.md): the kernel sum of the fluid Σ_j (m_j/ρ_j) W(|P − r_j|, h_j)
/// with each particle's own h (the scatter form: about 1 inside the fluid wherever the
/// resolution is uniform over the support, as the gauge's 0.4/0.5 limit assumes), walked up in
/// steps of `dz` (the finest dp/4 at the gauge). With one mass, one h and dz = dp/4 it is
/// [`swl_surface`].
pub fn swl_surface_var(
    pos: &[[f64; 3]],
    rhop: &[f32],
    mass: &[f32],
    h: &[f32],
    g: &SwlGauge,
    two_d: bool,
    dz: f64,
) -> f64 {
    let hor = |q: &[f64; 3]| {
        let dy = if two_d { 0.0 } else { q[1] - g.y };
        (q[0] - g.x).powi(2) + dy * dy
    };
    let near: Vec<(f64, f64, f64, Wendland)> = (0..pos.len())
        .filter(|&i| hor(&pos[i]) < 4.0 * (h[i] as f64).powi(2))
        .map(|i| {
            (
                hor(&pos[i]),
                pos[i][2],
                mass[i] as f64 / rhop[i] as f64,
                Wendland::new(h[i], two_d),
            )
        })
        .collect();
    let n = ((g.z1 - g.z0) / dz).ceil().max(1.0) as usize;
    let m: Vec<f64> = (0..=n)
        .map(|i| {
            let z = g.z0 + i as f64 * dz;
            near.iter()
                .map(|(d2, qz, vol, k)| {
                    let d = (d2 + (qz - z).powi(2)).sqrt();
                    if d < 2.0 * k.h as f64 {
                        vol * k.w(d as f32) as f64
                    } else {
                        0.0
                    }
                })
                .sum()
        })
        .collect();
    let limit = if two_d { 0.4 } else { 0.5 };
    g.z0 + dz * crate::post::interp::surface_position(&m, limit)
}

/// The free-surface z at each of `gauges` in one Part file `s` of a case with constants `c`:
/// [`swl_surface`] for one mass and h, [`swl_surface_var`] where the Part carries each
/// particle's `Mass` and `Hvar` (variable resolution, docs/vr.md §5), walked in steps of the
/// finest dp/4. The measure of compat's wave cases and of `examples/wave_profile.rs`.
pub fn swl_surfaces(s: &Snapshot, gauges: &[SwlGauge], c: &SolverConstants) -> Vec<f64> {
    let idx: Vec<usize> = s.fluid().collect();
    let p: Vec<[f64; 3]> = idx.iter().map(|&i| s.pos[i]).collect();
    let r: Vec<f32> = idx.iter().map(|&i| s.rhop[i]).collect();
    match (&s.mass, &s.hvar) {
        (Some(m), Some(hv)) => {
            let m: Vec<f32> = idx.iter().map(|&i| m[i]).collect();
            let hv: Vec<f32> = idx.iter().map(|&i| hv[i]).collect();
            let h_min = hv.iter().copied().fold(c.h, f32::min) as f64;
            let dz = 0.25 * c.dp * h_min / c.h as f64;
            gauges
                .iter()
                .map(|g| swl_surface_var(&p, &r, &m, &hv, g, c.data2d, dz))
                .collect()
        }
        _ => {
            let k = (c.h, c.data2d, c.massfluid64, c.dp);
            gauges.iter().map(|g| swl_surface(&p, &r, g, k)).collect()
        }
    }
}

/// Mean wave height and period of an elevation record after time `t0`, by zero up-crossings
/// (height of each complete wave = max − min between consecutive up-crossings).
pub fn wave_height_period(record: &[(f64, f64)], t0: f64) -> Option<(f64, f64)> {
    let r: Vec<(f64, f64)> = record.iter().copied().filter(|p| p.0 >= t0).collect();
    if r.len() < 4 {
        return None;
    }
    let mean = r.iter().map(|p| p.1).sum::<f64>() / r.len() as f64;
    let mut ups = Vec::new();
    for w in r.windows(2) {
        let (a, b) = (w[0].1 - mean, w[1].1 - mean);
        if a < 0.0 && b >= 0.0 {
            ups.push(w[0].0 + (w[1].0 - w[0].0) * (-a) / (b - a));
        }
    }
    if ups.len() < 2 {
        return None;
    }
    let mut hs = Vec::new();
    for w in ups.windows(2) {
        let seg = r.iter().filter(|p| p.0 >= w[0] && p.0 <= w[1]).map(|p| p.1);
        let (lo, hi) = seg.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
        hs.push(hi - lo);
    }
    let h = hs.iter().sum::<f64>() / hs.len() as f64;
    let t = (ups[ups.len() - 1] - ups[0]) / (ups.len() - 1) as f64;
    Some((h, t))
}

/// The waves of a gauge record against a target: (H, T, relative errors of H and T).
pub fn wave_errors(
    record: &[(f64, f64)],
    t0: f64,
    target_h: f64,
    target_t: f64,
) -> Option<(f64, f64, f64, f64)> {
    let (h, t) = wave_height_period(record, t0)?;
    Some((
        h,
        t,
        (h - target_h).abs() / target_h,
        (t - target_t).abs() / target_t,
    ))
}

/// Wave number k of period T in depth d (linear dispersion ω² = g k tanh(kd), Newton).
pub fn wave_number(period: f64, depth: f64, g: f64) -> f64 {
    let w = 2.0 * std::f64::consts::PI / period;
    let mut k = w * w / g; // deep-water start
    for _ in 0..50 {
        let th = (k * depth).tanh();
        let f = g * k * th - w * w;
        let df = g * th + g * k * depth * (1.0 - th * th);
        k -= f / df;
    }
    k
}

/// Biesel piston transfer function H/S = 2(cosh 2kd − 1)/(sinh 2kd + 2kd) (S: stroke, peak to
/// peak).
pub fn biesel_piston(kd: f64) -> f64 {
    2.0 * ((2.0 * kd).cosh() - 1.0) / ((2.0 * kd).sinh() + 2.0 * kd)
}

// ---------------------------------------------------------------- lid-driven cavity

/// The Ghia, Ghia & Shin (1982) centreline table points of the unit lid-driven cavity at one
/// Reynolds number (`../shared/validation/ghia1982_table{1,2}_*.csv`, velocities in units of
/// the lid speed U): the interior points only (the wall and lid points, where the value is
/// imposed, are left out), and at Re 400 without the v value at x = 0.9063, a known misprint
/// (the table's header says so).
#[derive(Clone, Debug)]
pub struct GhiaCavity {
    pub re: u32,
    /// (z, u/U) on the vertical centreline x = 0.5.
    pub u: Vec<(f64, f64)>,
    /// (x, v/U) on the horizontal centreline z = 0.5.
    pub v: Vec<(f64, f64)>,
}

/// Errors of a cavity velocity profile against [`GhiaCavity`], |u − u_Ghia|/U at the table
/// points: rms over both centrelines, the largest, and the rms of each centreline.
#[derive(Clone, Copy, Debug)]
pub struct CavityErrors {
    pub rms: f64,
    pub max: f64,
    pub rms_u: f64,
    pub rms_v: f64,
}

impl GhiaCavity {
    /// Reads the two tables of `validation` (the shared validation folder) for `re` (100, 400
    /// or 1000, the columns the tables hold).
    pub fn read(validation: &Path, re: u32) -> Result<GhiaCavity> {
        let col = match re {
            100 => 1,
            400 => 2,
            1000 => 3,
            _ => {
                return Err(Error::Usage(format!(
                    "no Ghia et al. (1982) cavity table for Re {re} (100, 400, 1000)"
                )));
            }
        };
        let table = |file: &str| -> Result<Vec<(f64, f64)>> {
            let path = validation.join(file);
            let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
            let mut rows = Vec::new();
            for (n, line) in text.lines().enumerate() {
                if line.starts_with('#') || line.starts_with(['x', 'y']) || line.trim().is_empty() {
                    continue;
                }
                let v: Vec<f64> = line
                    .split(',')
                    .map(|x| x.trim().parse::<f64>())
                    .collect::<std::result::Result<_, _>>()
                    .map_err(|e| Error::format(&path, format!("line {}: {e}", n + 1)))?;
                if v.len() != 4 {
                    return Err(Error::format(
                        &path,
                        format!("line {}: {} columns, expected 4", n + 1, v.len()),
                    ));
                }
                if v[0] > 0.0 && v[0] < 1.0 {
                    rows.push((v[0], v[col]));
                }
            }
            Ok(rows)
        };
        let u = table("ghia1982_table1_u_vertical_centreline.csv")?;
        let v = table("ghia1982_table2_v_horizontal_centreline.csv")?
            .into_iter()
            .filter(|r| !(re == 400 && (r.0 - 0.9063).abs() < 1e-6))
            .collect();
        Ok(GhiaCavity { re, u, v })
    }

    /// The sample points (x, z): the u points on x = 0.5, then the v points on z = 0.5.
    pub fn points(&self) -> Vec<[f64; 2]> {
        let u = self.u.iter().map(|&(z, _)| [0.5, z]);
        let v = self.v.iter().map(|&(x, _)| [x, 0.5]);
        u.chain(v).collect()
    }

    /// The measured profile of one state (the order of [`GhiaCavity::points`]: u at the u
    /// points, v at the v points), by [`shepard_velocity_xz`] over all particles.
    pub fn profile(&self, p: &CavityParticles) -> Vec<f64> {
        let k = Wendland::new(p.h, true);
        let nu = self.u.len();
        self.points()
            .iter()
            .enumerate()
            .map(|(j, &q)| shepard_velocity_xz(p, &k, q)[if j < nu { 0 } else { 1 }])
            .collect()
    }

    /// Errors of a (time-averaged) profile in the order of [`GhiaCavity::points`], U = 1.
    pub fn errors(&self, profile: &[f64]) -> CavityErrors {
        let reference = self.u.iter().chain(&self.v).map(|r| r.1);
        let e: Vec<f64> = profile
            .iter()
            .zip(reference)
            .map(|(m, r)| (m - r).abs())
            .collect();
        let rms = |e: &[f64]| (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt();
        let (eu, ev) = e.split_at(self.u.len());
        CavityErrors {
            rms: rms(&e),
            max: e.iter().copied().fold(0.0, f64::max),
            rms_u: rms(eu),
            rms_v: rms(ev),
        }
    }
}

/// The particles a cavity profile is measured on: every particle, fluid and wall (the wall
/// rows carry the Dirichlet velocity, 0 or the lid's), 2D in the x-z plane; boundary particles
/// are those with `is_bound(i)`.
pub struct CavityParticles<'a> {
    pub pos: &'a [[f64; 3]],
    pub vel: &'a [[f32; 3]],
    pub rhop: &'a [f32],
    pub is_bound: &'a dyn Fn(usize) -> bool,
    pub massbound: f32,
    pub massfluid: f32,
    pub h: f32,
}

/// Shepard interpolation Σ V_j v_j W / Σ V_j W (V_j = m_j/ρ_j) of the (x, z) velocity at `q`,
/// over every particle.
pub fn shepard_velocity_xz(p: &CavityParticles, k: &Wendland, q: [f64; 2]) -> [f64; 2] {
    let h2 = 2.0 * p.h as f64;
    let (mut s, mut u, mut w) = (0.0, 0.0, 0.0);
    for i in 0..p.pos.len() {
        let d = [p.pos[i][0] - q[0], p.pos[i][2] - q[1]];
        if d[0].abs() >= h2 || d[1].abs() >= h2 {
            continue;
        }
        let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
        if r >= h2 {
            continue;
        }
        let m = if (p.is_bound)(i) {
            p.massbound
        } else {
            p.massfluid
        };
        let vw = m as f64 / p.rhop[i] as f64 * k.w(r as f32) as f64;
        s += vw;
        u += vw * p.vel[i][0] as f64;
        w += vw * p.vel[i][2] as f64;
    }
    [u / s, w / s]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shared() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/validation")
    }

    #[test]
    fn series_matches_the_tabulated_solution() {
        let txt =
            std::fs::read_to_string(shared().join("morris1997_poiseuille_series.csv")).unwrap();
        let (l, f, nu) = (1e-3, 2e-4, 1e-6);
        let u_max = f * l * l / (8.0 * nu);
        let mut n = 0;
        for line in txt
            .lines()
            .filter(|l| !l.starts_with('#') && !l.starts_with("y_m"))
        {
            let v: Vec<f64> = line.split(',').map(|x| x.trim().parse().unwrap()).collect();
            for (col, t) in [(1, 0.0225), (2, 0.045), (3, 0.1125)] {
                let u = poiseuille_series(v[0], t, l, f, nu, 200);
                // The table is printed to 6 significant digits or so: 1e-4 u_max.
                assert!(
                    (u - v[col]).abs() < 1e-4 * u_max,
                    "y={} t={t}: {u} vs {}",
                    v[0],
                    v[col]
                );
                n += 1;
            }
        }
        assert!(n >= 60);
    }

    #[test]
    fn biesel_matches_the_table_and_the_limits() {
        let txt = std::fs::read_to_string(shared().join("biesel_transfer_functions.csv")).unwrap();
        for line in txt
            .lines()
            .filter(|l| !l.starts_with('#') && !l.starts_with("kh"))
        {
            let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
            assert!((biesel_piston(v[0]) - v[1]).abs() < 2e-6, "kh={}", v[0]);
            // Dispersion: the period column for h = 0.5 m.
            let k = wave_number(v[3], 0.5, 9.81);
            assert!(
                (k * 0.5 - v[0]).abs() < 1e-4 * v[0].max(1.0),
                "kh={} from T",
                v[0]
            );
        }
    }

    #[test]
    fn wave_height_and_period_of_a_sine() {
        let rec: Vec<(f64, f64)> = (0..4000)
            .map(|i| {
                let t = i as f64 * 0.005;
                (
                    t,
                    0.05 * (2.0 * std::f64::consts::PI * t / 1.6).sin() + 0.01,
                )
            })
            .collect();
        let (h, t) = wave_height_period(&rec, 2.0).unwrap();
        assert!((h - 0.1).abs() < 1e-4, "H {h}");
        assert!((t - 1.6).abs() < 1e-3, "T {t}");
    }

    #[test]
    fn swl_gauge_finds_a_flat_surface_and_follows_a_sloped_one() {
        // A 2D lattice of water (spacing dp, centres from dp/2 up to below z_top(x) = 0.5 + s x,
        // as GenCase fills) with a flat (s = 0) or tilted (s = 0.05) surface. The lattice's own
        // surface in the gauge's column is its top centre + dp/2; the mass rule (Σ V W < 0.4)
        // crosses 0.22 dp above it for a flat lattice (computed independently of this code)
        // and within 0.3 dp of it on the slope, where the neighbouring columns within 2h differ
        // by ±0.17 dp. 0.3 dp: a gauge reading the top particle's centre, or a wrong mass limit
        // (0.5 moves it by 0.15 dp), or the wrong kernel dimension is caught.
        let (dp, h, rho0) = (0.02f64, 0.02f32 * 1.2 * std::f32::consts::SQRT_2, 1000.0f32);
        let mass = rho0 as f64 * dp * dp;
        for slope in [0.0, 0.05] {
            let (mut pos, mut rhop) = (Vec::new(), Vec::new());
            for i in -50..=50 {
                let x = i as f64 * dp;
                let top = 0.5 + slope * x;
                let mut z = 0.5 * dp;
                while z < top {
                    pos.push([x, 0.0, z]);
                    rhop.push(rho0);
                    z += dp;
                }
            }
            for x in [-0.3, 0.0, 0.12, 0.24] {
                let g = SwlGauge {
                    x,
                    y: 0.0,
                    z0: 0.2,
                    z1: 0.9,
                };
                let z = swl_surface(&pos, &rhop, &g, (h, true, mass, dp));
                let column = pos
                    .iter()
                    .filter(|p| (p[0] - x).abs() < 1e-9)
                    .map(|p| p[2])
                    .fold(f64::NEG_INFINITY, f64::max)
                    + 0.5 * dp;
                let above = (z - column) / dp;
                assert!(
                    (0.1..0.3).contains(&above),
                    "slope {slope} x {x}: {z} is {above} dp above the lattice surface {column}"
                );
                if slope == 0.0 {
                    assert!((above - 0.2187).abs() < 0.01, "flat: {above} dp");
                }
            }
        }
        // Outside the water the gauge reports its bottom point.
        let g = SwlGauge {
            x: 5.0,
            y: 0.0,
            z0: 0.2,
            z1: 0.9,
        };
        assert_eq!(
            swl_surface(&[[0.0; 3]], &[rho0], &g, (h, true, mass, dp)),
            0.2
        );
    }

    #[test]
    fn variable_mass_gauge_is_the_uniform_one_on_each_level() {
        // A flat lattice of water (centres dp/2 .. below 0.5 m) at dp 0.02 for x < 0 and at
        // dp 0.01 (mass / 4, h / 2) for x >= 0. On either side, farther than 2h from the
        // change, the variable gauge must give what the uniform gauge gives for a uniform
        // lattice of that level (the same sums up to the f32 rounding of the masses: 1e-9 m),
        // i.e. 0.2187 dp above the lattice
        // surface; a gauge that took one mass or one h for all would be off by the factor 4
        // in the sums (a surface rows away).
        let rho0 = 1000.0f32;
        let lattice = |dp: f64, xs: std::ops::Range<i64>| {
            let mut pos = Vec::new();
            for i in xs {
                let mut z = 0.5 * dp;
                while z < 0.5 {
                    pos.push([i as f64 * dp, 0.0, z]);
                    z += dp;
                }
            }
            pos
        };
        let (dpc, dpf) = (0.02f64, 0.01f64);
        let hc = dpc as f32 * 1.2 * std::f32::consts::SQRT_2;
        let coarse = lattice(dpc, -50..0);
        let fine = lattice(dpf, 0..100);
        let (mut pos, mut mass, mut h) = (Vec::new(), Vec::new(), Vec::new());
        for p in &coarse {
            pos.push(*p);
            mass.push((rho0 as f64 * dpc * dpc) as f32);
            h.push(hc);
        }
        for p in &fine {
            pos.push(*p);
            mass.push((rho0 as f64 * dpf * dpf) as f32);
            h.push(0.5 * hc);
        }
        let rhop = vec![rho0; pos.len()];
        for (x, dp, lat) in [(-0.5, dpc, &coarse), (0.5, dpf, &fine)] {
            let g = SwlGauge {
                x,
                y: 0.0,
                z0: 0.2,
                z1: 0.9,
            };
            let hl = if dp == dpc { hc } else { 0.5 * hc };
            let uni = swl_surface(
                lat,
                &vec![rho0; lat.len()],
                &g,
                (hl, true, rho0 as f64 * dp * dp, dp),
            );
            let var = swl_surface_var(&pos, &rhop, &mass, &h, &g, true, 0.25 * dp);
            assert!((var - uni).abs() < 1e-9, "x {x}: {var} vs {uni}");
            let top = lat
                .iter()
                .filter(|p| (p[0] - x).abs() < 1e-9)
                .map(|p| p[2])
                .fold(f64::NEG_INFINITY, f64::max)
                + 0.5 * dp;
            assert!(((var - top) / dp - 0.2187).abs() < 0.01, "x {x}: {var}");
        }
    }

    #[test]
    fn wave_errors_of_a_sine() {
        let rec: Vec<(f64, f64)> = (0..2000)
            .map(|i| {
                let t = i as f64 * 0.01;
                (t, 0.045 * (2.0 * std::f64::consts::PI * t / 2.0).sin())
            })
            .collect();
        let (h, t, eh, et) = wave_errors(&rec, 1.0, 0.1, 2.0).unwrap();
        assert!((h - 0.09).abs() < 1e-4 && (t - 2.0).abs() < 1e-3);
        assert!((eh - 0.1).abs() < 1e-3 && et < 1e-3);
    }

    #[test]
    fn rms_interpolates_the_track() {
        let track = [(0.0, 0.0), (1.0, 1.0), (2.0, 4.0)];
        assert!((interpolate(&track, 1.5) - 2.5).abs() < 1e-12);
        let rms = rms_against(&track, &[(0.5, 0.5), (1.5, 3.5)]);
        assert!((rms - (0.5f64).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn ghia_tables_of_every_reynolds_number() {
        for (re, nu, nv) in [(100, 15, 15), (400, 15, 14), (1000, 15, 15)] {
            let g = GhiaCavity::read(&shared(), re).unwrap();
            assert_eq!((g.u.len(), g.v.len()), (nu, nv), "Re {re}");
            // The profile of a fluid at rest scores the table's own rms.
            let e = g.errors(&vec![0.0; nu + nv]);
            let all: Vec<f64> = g.u.iter().chain(&g.v).map(|r| r.1.abs()).collect();
            let rms = (all.iter().map(|x| x * x).sum::<f64>() / all.len() as f64).sqrt();
            assert!((e.rms - rms).abs() < 1e-12);
        }
        // Re 100 at rest: rms 0.308, max 0.841 (the figure the cavity test's bounds quote).
        let e = GhiaCavity::read(&shared(), 100).unwrap().errors(&[0.0; 30]);
        assert!((e.rms - 0.308).abs() < 5e-4 && (e.max - 0.841).abs() < 5e-4);
        assert!(GhiaCavity::read(&shared(), 200).is_err());
    }
}
