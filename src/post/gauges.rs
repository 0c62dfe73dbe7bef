//! The solver's gauges of `<special><gauges>` (formulation spec §11), computed during a run
//! after a step whenever their ComputeDt is due, and written as DualSPHysics writes them
//! (`GaugesSWL_<name>.csv`, `GaugesVel_<name>.csv`, `GaugesMaxZ_<name>.csv` in the output
//! directory, separator `;`, time `%f`, values `%g`).
//!
//! Every gauge uses the Wendland kernel over the fluid particles within 2h, without kernel
//! normalisation (§11):
//! * `velocity`: `v(P) = Σ_j (m_j/ρ_j) W(P − r_j) v_j`;
//! * `swl`: points from point0 to point2, N = floor(dist/pointdp) intervals (+1 when the
//!   remainder ≥ 0.1·pointdp), "mass" `M(P) = m_fluid Σ_j (m_j/ρ_j) W`; the surface is where M
//!   first drops below masslimit (default 0.4·m_fluid in 2D, 0.5·m_fluid in 3D) after being
//!   above it, linearly interpolated ([`super::interp::surface_position`]);
//! * `maxz`: the largest z of the fluid particles whose horizontal distance to the vertical
//!   line through point0 is below distlimit, with point0.z ≤ z ≤ point0.z + height.
//!
//! `force` and `mesh` gauges are rejected with an error naming them; `savevtkpart` is
//! accepted with a warning (gauge VTK files are not written; the CSV results do not change).
use super::interp::{NeighbourIndex, PointKernel, kc_at, surface_position};
use crate::case::expr::{parse_bool, parse_number};
use crate::case::xml::Element;
use crate::error::{Error, Result};
use crate::io::atomic::write_atomic_with;
use crate::io::run_logs::{fmt_f, fmt_g};
use crate::sph::kernel::Wendland;
use std::path::{Path, PathBuf};

/// Constants of the run the gauges need.
#[derive(Debug, Clone, Copy)]
pub struct GaugeCtes {
    pub dp: f64,
    pub h: f64,
    pub mass_fluid: f64,
    pub data2d: bool,
    pub time_out: f64,
    pub time_max: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub enum GaugeKind {
    Swl {
        point0: [f64; 3],
        point2: [f64; 3],
        /// Points along the line (N + 1).
        npoints: usize,
        /// Mass limit as a fraction of the fluid mass (Σ V W threshold).
        limit: f64,
    },
    Velocity {
        point: [f64; 3],
    },
    MaxZ {
        point0: [f64; 3],
        height: f64,
        distlimit: f64,
    },
}

/// Time window and interval of compute/output.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Timing {
    dt: f64,
    start: f64,
    end: f64,
}

impl Timing {
    fn next_after(&self, t: f64) -> f64 {
        if self.dt <= 0.0 {
            t
        } else {
            ((t / self.dt + 1e-9).floor() + 1.0) * self.dt
        }
    }
}

#[derive(Debug, Clone)]
pub struct Gauge {
    pub name: String,
    pub kind: GaugeKind,
    compute: Timing,
    output: Option<Timing>,
    next_compute: f64,
    next_output: f64,
    /// CSV lines (without the header).
    pub rows: Vec<String>,
    /// Last computed values (e.g. swl position, velocity, zmax).
    pub last: Option<[f64; 3]>,
}

/// The gauges of a run.
#[derive(Debug, Clone)]
pub struct GaugeSet {
    pub gauges: Vec<Gauge>,
    /// Output directory of the CSV files.
    pub dir: PathBuf,
    ctes: GaugeCtes,
    kernel: PointKernel,
}

fn xyz(e: &Element) -> Result<[f64; 3]> {
    let mut v = [0.0; 3];
    for (i, a) in ["x", "y", "z"].iter().enumerate() {
        let raw = e.require_attr(a)?;
        v[i] = parse_number(raw).ok_or_else(|| {
            Error::case(
                &e.loc,
                format!("<{}> attribute {a}='{raw}' is not a number", e.name),
            )
        })?;
    }
    Ok(v)
}

fn num_attr(e: &Element, a: &str) -> Result<Option<f64>> {
    match e.attr(a) {
        None => Ok(None),
        Some(raw) => parse_number(raw).map(Some).ok_or_else(|| {
            Error::case(
                &e.loc,
                format!("<{}> attribute {a}='{raw}' is not a number", e.name),
            )
        }),
    }
}

/// `<x value=".."/>` or `<x coefdp=".."/>` (relative to dp) / `<x coef=".."/>`.
fn value_or_coef(e: &Element, coef_base: f64) -> Result<f64> {
    if let Some(v) = num_attr(e, "value")? {
        return Ok(v);
    }
    if let Some(c) = num_attr(e, "coefdp")? {
        return Ok(c * coef_base);
    }
    if let Some(c) = num_attr(e, "coef")? {
        return Ok(c * coef_base);
    }
    Err(Error::case(
        &e.loc,
        format!("<{}> needs value=, coefdp= or coef=", e.name),
    ))
}

/// Settings shared through `<default>` and overridden per gauge.
#[derive(Debug, Clone, Copy)]
struct Settings {
    compute: Timing,
    output_on: bool,
    output: Timing,
    savevtk: bool,
}

fn read_settings(e: &Element, s: &mut Settings, c: &GaugeCtes) -> Result<()> {
    if let Some(x) = e.child("computedt") {
        let v = value_or_coef(x, c.time_out)?;
        s.compute.dt = v;
    }
    if let Some(x) = e.child("computetime") {
        s.compute.start = num_attr(x, "start")?.unwrap_or(0.0);
        s.compute.end = num_attr(x, "end")?.unwrap_or(c.time_max);
    }
    if let Some(x) = e.child("output") {
        let raw = x.require_attr("value")?;
        s.output_on = parse_bool(raw).ok_or_else(|| {
            Error::case(
                &x.loc,
                format!("<output value='{raw}'>: expected true or false"),
            )
        })?;
    }
    if let Some(x) = e.child("outputdt") {
        s.output.dt = value_or_coef(x, c.time_out)?;
    }
    if let Some(x) = e.child("outputtime") {
        s.output.start = num_attr(x, "start")?.unwrap_or(0.0);
        s.output.end = num_attr(x, "end")?.unwrap_or(c.time_max);
    }
    if let Some(x) = e.child("savevtkpart") {
        let raw = x.require_attr("value")?;
        s.savevtk = parse_bool(raw).ok_or_else(|| {
            Error::case(
                &x.loc,
                format!("<savevtkpart value='{raw}'>: expected true or false"),
            )
        })?;
    }
    Ok(())
}

/// Number of intervals of a swl line (§11).
pub fn swl_intervals(dist: f64, pointdp: f64) -> usize {
    let n = (dist / pointdp).floor();
    let rem = dist - n * pointdp;
    let n = n as usize + usize::from(rem >= 0.1 * pointdp);
    n.max(1)
}

impl GaugeSet {
    /// Parses `<special><gauges>`; returns the set and warnings.
    pub fn parse(el: &Element, ctes: GaugeCtes, dir: &Path) -> Result<(GaugeSet, Vec<String>)> {
        let mut warnings = Vec::new();
        let whole = Timing {
            dt: ctes.time_out,
            start: 0.0,
            end: ctes.time_max,
        };
        let mut def = Settings {
            compute: whole,
            output_on: false,
            output: whole,
            savevtk: false,
        };
        if let Some(d) = el.child("default") {
            read_settings(d, &mut def, &ctes)?;
        }
        let mut gauges = Vec::new();
        for g in el.elements() {
            if g.name == "default" {
                continue;
            }
            let name = g.require_attr("name")?.to_string();
            let mut s = def;
            read_settings(g, &mut s, &ctes)?;
            let kind = match g.name.as_str() {
                "swl" => {
                    let p0 = xyz(g.require_child("point0")?)?;
                    let p2 = xyz(g.require_child("point2")?)?;
                    let pointdp = match g.child("pointdp") {
                        Some(x) => value_or_coef(x, ctes.dp)?,
                        None => ctes.dp,
                    };
                    if !(pointdp > 0.0) {
                        return Err(Error::case(
                            &g.loc,
                            format!("<swl name='{name}'>: pointdp must be > 0"),
                        ));
                    }
                    let dist = ((0..3).map(|a| (p2[a] - p0[a]).powi(2)).sum::<f64>()).sqrt();
                    let limit = match g.child("masslimit") {
                        Some(x) => value_or_coef(x, ctes.mass_fluid)? / ctes.mass_fluid,
                        None => {
                            if ctes.data2d {
                                0.4
                            } else {
                                0.5
                            }
                        }
                    };
                    GaugeKind::Swl {
                        point0: p0,
                        point2: p2,
                        npoints: swl_intervals(dist, pointdp) + 1,
                        limit,
                    }
                }
                "velocity" => GaugeKind::Velocity {
                    point: xyz(g.require_child("point")?)?,
                },
                "maxz" => {
                    let p0 = xyz(g.require_child("point0")?)?;
                    let height = match g.child("height") {
                        Some(x) => value_or_coef(x, 1.0)?,
                        None => {
                            return Err(Error::case(
                                &g.loc,
                                format!("<maxz name='{name}'> needs <height value=...>"),
                            ));
                        }
                    };
                    let distlimit = match g.child("distlimit") {
                        Some(x) => value_or_coef(x, ctes.dp)?,
                        None => ctes.h * 2.0,
                    };
                    GaugeKind::MaxZ {
                        point0: p0,
                        height,
                        distlimit,
                    }
                }
                other => {
                    return Err(Error::case(
                        &g.loc,
                        format!(
                            "<gauges><{other}> is not supported yet (supported: swl, velocity, maxz)"
                        ),
                    ));
                }
            };
            if s.savevtk {
                warnings.push(format!(
                    "gauge '{name}': savevtkpart is ignored (gauge VTK files are not written; the CSV is)"
                ));
            }
            gauges.push(Gauge {
                name,
                kind,
                compute: s.compute,
                output: s.output_on.then_some(s.output),
                next_compute: s.compute.start,
                next_output: s.output.start,
                rows: Vec::new(),
                last: None,
            });
        }
        let kernel = PointKernel::One(Wendland::new(ctes.h as f32, ctes.data2d));
        Ok((
            GaugeSet {
                gauges,
                dir: dir.to_path_buf(),
                ctes,
                kernel,
            },
            warnings,
        ))
    }

    /// Whether any gauge is due at time `t` (checked once per step).
    #[inline]
    pub fn due(&self, t: f64) -> bool {
        self.gauges
            .iter()
            .any(|g| t >= g.next_compute - 1e-12 && t <= g.compute.end + 1e-12)
    }

    /// Computes the due gauges at time `t` from the fluid particles (positions, velocities,
    /// densities).
    pub fn compute(&mut self, t: f64, pos: &[[f64; 3]], vel: &[[f32; 3]], rhop: &[f32]) {
        let c = self.ctes;
        let idx = NeighbourIndex::new(pos, 2.0 * c.h, c.data2d);
        let vol: Vec<f32> = rhop
            .iter()
            .map(|&r| (c.mass_fluid / r as f64) as f32)
            .collect();
        let k = &self.kernel;
        for g in &mut self.gauges {
            if !(t >= g.next_compute - 1e-12 && t <= g.compute.end + 1e-12) {
                continue;
            }
            g.next_compute = g.compute.next_after(t);
            let (vals, rest): ([f64; 3], Vec<f64>) = match &g.kind {
                GaugeKind::Swl {
                    point0,
                    point2,
                    npoints,
                    limit,
                } => {
                    let n = *npoints;
                    let step = [0, 1, 2].map(|a| (point2[a] - point0[a]) / (n - 1) as f64);
                    let m: Vec<f64> = (0..n)
                        .map(|i| {
                            kc_at(
                                &idx,
                                k,
                                &vol,
                                [0, 1, 2].map(|a| point0[a] + step[a] * i as f64),
                            )
                        })
                        .collect();
                    let s = surface_position(&m, *limit);
                    let p = [0, 1, 2].map(|a| point0[a] + step[a] * s);
                    (p, point0.iter().chain(point2.iter()).copied().collect())
                }
                GaugeKind::Velocity { point } => {
                    let mut v = [0.0f64; 3];
                    idx.for_each_within(*point, |j, r, _| {
                        let w = k.w(j, r) * vol[j] as f64;
                        for a in 0..3 {
                            v[a] += w * vel[j][a] as f64;
                        }
                    });
                    (v, point.to_vec())
                }
                GaugeKind::MaxZ {
                    point0,
                    height,
                    distlimit,
                } => {
                    let mut zmax = point0[2];
                    let d2 = distlimit * distlimit;
                    for p in pos {
                        let dx = p[0] - point0[0];
                        let dy = if c.data2d { 0.0 } else { p[1] - point0[1] };
                        if dx * dx + dy * dy < d2
                            && p[2] >= point0[2]
                            && p[2] <= point0[2] + height
                            && p[2] > zmax
                        {
                            zmax = p[2];
                        }
                    }
                    ([zmax, 0.0, 0.0], point0.to_vec())
                }
            };
            g.last = Some(vals);
            if let Some(o) = g.output
                && t >= g.next_output - 1e-12
                && t >= o.start - 1e-12
                && t <= o.end + 1e-12
            {
                g.next_output = o.next_after(t);
                let nv = if matches!(g.kind, GaugeKind::MaxZ { .. }) {
                    1
                } else {
                    3
                };
                let mut row = fmt_f(t);
                for v in vals.iter().take(nv).chain(rest.iter()) {
                    row.push(';');
                    row.push_str(&fmt_g(*v, 6));
                }
                g.rows.push(row);
            }
        }
    }

    /// File name and header of a gauge's CSV.
    pub fn csv_name(g: &Gauge) -> (String, &'static str) {
        match g.kind {
            GaugeKind::Swl { .. } => (
                format!("GaugesSWL_{}.csv", g.name),
                "time [s];swlx [m];swly [m];swlz [m];pos0x [m];pos0y [m];pos0z [m];pos2x [m];pos2y [m];pos2z [m]",
            ),
            GaugeKind::Velocity { .. } => (
                format!("GaugesVel_{}.csv", g.name),
                "time [s];velx [m/s];vely [m/s];velz [m/s];posx [m];posy [m];posz [m]",
            ),
            GaugeKind::MaxZ { .. } => (
                format!("GaugesMaxZ_{}.csv", g.name),
                "time [s];zmax [m];posx [m];posy [m];posz [m]",
            ),
        }
    }

    /// Rewrites the CSV files of the gauges with output on (atomically).
    pub fn save(&self) -> Result<()> {
        for g in &self.gauges {
            if g.output.is_none() {
                continue;
            }
            let (name, header) = Self::csv_name(g);
            write_atomic_with(&self.dir.join(name), |w| {
                writeln!(w, "{header}")?;
                for r in &g.rows {
                    writeln!(w, "{r}")?;
                }
                Ok(())
            })?;
        }
        Ok(())
    }

    /// Names of the files written (for the run log).
    pub fn files(&self) -> Vec<String> {
        self.gauges
            .iter()
            .filter(|g| g.output.is_some())
            .map(|g| Self::csv_name(g).0)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn swl_point_count() {
        // Swl_x02 of CaseDambreakVal2D: 2.15 m at 0.01 m -> 215 intervals.
        assert_eq!(swl_intervals(2.15, 0.01), 215);
        // Remainder 0.05·pointdp < 0.1·pointdp: not counted; 0.5·pointdp: counted.
        assert_eq!(swl_intervals(1.005, 0.1), 10);
        assert_eq!(swl_intervals(1.05, 0.1), 11);
    }

    /// A 2D fluid lattice (spacing dp over [0, 1] × [0, lz]) with uniform velocity `v`.
    fn lattice(dp: f64, lz: f64, v: [f32; 3]) -> (Vec<[f64; 3]>, Vec<[f32; 3]>, Vec<f32>) {
        let mut pos = Vec::new();
        let (nx, nz) = (
            (1.0 / dp).round() as usize + 1,
            (lz / dp).round() as usize + 1,
        );
        for k in 0..nz {
            for i in 0..nx {
                pos.push([i as f64 * dp, 0.0, k as f64 * dp]);
            }
        }
        let n = pos.len();
        (pos, vec![v; n], vec![1000.0; n])
    }

    #[test]
    fn velocity_and_maxz_gauges_on_a_lattice() {
        let dp = 0.01;
        let xml = r#"<gauges>
            <default><output value="true"/><computedt value="0"/></default>
            <velocity name="V"><point x="0.5" y="0" z="0.2"/></velocity>
            <maxz name="Z"><point0 x="0.3" y="0" z="0"/><height value="1"/><distlimit coefdp="1.5"/></maxz>
            <swl name="S"><point0 x="0.7" y="0" z="0.05"/><point2 x="0.7" y="0" z="0.8"/><pointdp coefdp="0.5"/></swl>
        </gauges>"#;
        let doc = crate::case::xml::Document::parse(xml, "g.xml").unwrap();
        let ctes = GaugeCtes {
            dp,
            h: 2.0 * dp,
            mass_fluid: 1000.0 * dp * dp,
            data2d: true,
            time_out: 0.1,
            time_max: 1.0,
        };
        let (mut g, w) = GaugeSet::parse(&doc.root, ctes, Path::new("")).unwrap();
        assert!(w.is_empty());
        let (pos, vel, rho) = lattice(dp, 0.5, [0.3, 0.0, -0.2]);
        assert!(g.due(0.0));
        g.compute(0.0, &pos, &vel, &rho);
        // Velocity: Σ V W v = v Σ V W, and Σ V W = 1 inside a uniform lattice to < 0.5 %
        // (discrete sum of the Wendland kernel at h/dp = 2), no normalisation (spec §11).
        let v = g.gauges[0].last.unwrap();
        assert!(
            (v[0] - 0.3).abs() < 0.005 * 0.3 && (v[2] + 0.2).abs() < 0.005 * 0.2,
            "{v:?}"
        );
        // maxz: the top layer of the lattice, z = 0.5 (exact: a particle position).
        assert_eq!(g.gauges[1].last.unwrap()[0], 0.5);
        // swl: the mass-limit crossing of a flat surface lies within dp/2 of the nominal
        // surface (top layer + dp/2), as for MeasureTool's elevation.
        let s = g.gauges[2].last.unwrap();
        assert!((s[2] - 0.505).abs() < 0.5 * dp && s[0] == 0.7, "{s:?}");
        // One row each, rows of 1 + 3 + 3 (velocity), 1 + 1 + 3 (maxz), 1 + 3 + 6 (swl) values.
        let cols: Vec<usize> = g
            .gauges
            .iter()
            .map(|x| x.rows[0].split(';').count())
            .collect();
        assert_eq!(cols, vec![7, 5, 10]);
        // A kind that is not supported is an error naming it.
        let doc = crate::case::xml::Document::parse(
            r#"<gauges><force name="F"><target mkbound="1"/></force></gauges>"#,
            "g.xml",
        )
        .unwrap();
        let e = GaugeSet::parse(&doc.root, ctes, Path::new(""))
            .unwrap_err()
            .to_string();
        assert!(e.contains("<force>") || e.contains("force"), "{e}");
    }

    #[test]
    fn timing_next() {
        let t = Timing {
            dt: 0.01,
            start: 0.0,
            end: 1.0,
        };
        assert!((t.next_after(0.010037) - 0.02).abs() < 1e-12);
        assert!((t.next_after(0.0) - 0.01).abs() < 1e-12);
        let t0 = Timing {
            dt: 0.0,
            start: 0.0,
            end: 1.0,
        };
        assert_eq!(t0.next_after(0.3), 0.3);
    }
}
