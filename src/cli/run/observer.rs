//! The observer of the run: at every PART it writes the Part files (`Part_XXXX.bi4`,
//! `PartInfo.ibi4`, `PartOut_XXX.obi4`), the optional `-sv:csv,vtk` files and a RunPARTs.csv
//! row, and logs the PART line; it also keeps the totals of the final summary.

use super::console::Log;
use crate::error::Result;
use crate::io::part_output::{self, Excluded, PartCounts, PartData, PartWriter};
use crate::io::run_logs::{self, PartRow, RunPartsCsv, thousands};
use crate::io::solver_case;
use crate::sph::Stepper;
use crate::sph::particles::{FIXED, Particles};
use crate::sph::run::{Observer, PartStats};
use crate::sph::sim::{ExcludedBuf, OUT_MOV, OUT_POS, OUT_RHO};
use std::path::PathBuf;
use std::time::{Duration, Instant, SystemTime};

/// Resident memory of this process [bytes] (Linux; None elsewhere).
pub(super) fn rss_bytes() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let l = s.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kb: u64 = l.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Cell domain of the run, as the PART values DomainMin/DomainMax and nct/npbin/npbout
/// describe it (cells of 2h counted from the map minimum): the cells of the fluid (and moving)
/// particles widened by one cell on each side (the interaction range), but not beyond the cells
/// of the boundary particles nor the map — what DualSPHysics 5.4 writes in Full cell mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellDomain {
    pub min: [f64; 3],
    pub max: [f64; 3],
    pub cells: [u64; 3],
    pub npbin: u64,
}

pub fn cell_domain(
    p: &Particles,
    map_min: [f64; 3],
    ncells: [u64; 3],
    scell: f64,
    two_d: bool,
) -> CellDomain {
    let cell = |q: [f64; 3]| -> [i64; 3] {
        [0, 1, 2].map(|a| {
            if two_d && a == 1 {
                0
            } else {
                ((q[a] - map_min[a]) / scell).floor() as i64
            }
        })
    };
    let range = |skip: &dyn Fn(usize) -> bool| -> Option<([i64; 3], [i64; 3])> {
        let mut lo = [i64::MAX; 3];
        let mut hi = [i64::MIN; 3];
        let mut any = false;
        for i in 0..p.len() {
            let q = p.pos[i];
            if skip(i) || q.iter().any(|x| !x.is_finite()) {
                continue;
            }
            let c = cell(q);
            for a in 0..3 {
                lo[a] = lo[a].min(c[a]);
                hi[a] = hi[a].max(c[a]);
            }
            any = true;
        }
        any.then_some((lo, hi))
    };
    let nmax = ncells.map(|n| n as i64 - 1);
    let moving = range(&|i| p.kind[i] == FIXED);
    let bound = range(&|i| i >= p.npb).unwrap_or(([0; 3], nmax));
    let (mut lo, mut hi) = match moving {
        Some((l, h)) => (l.map(|x| x - 1), h.map(|x| x + 1)),
        None => bound,
    };
    for a in 0..3 {
        lo[a] = lo[a].max(bound.0[a]).max(0);
        hi[a] = hi[a].min(bound.1[a]).min(nmax[a]);
        if hi[a] < lo[a] {
            hi[a] = lo[a];
        }
    }
    let mut npbin = 0;
    for i in 0..p.npb {
        let c = cell(p.pos[i]);
        if (0..3).all(|a| c[a] >= lo[a] && c[a] <= hi[a]) {
            npbin += 1;
        }
    }
    CellDomain {
        min: [0, 1, 2].map(|a| map_min[a] + lo[a] as f64 * scell),
        max: [0, 1, 2].map(|a| map_min[a] + (hi[a] + 1) as f64 * scell),
        cells: [0, 1, 2].map(|a| (hi[a] - lo[a] + 1) as u64),
        npbin,
    }
}

pub(super) struct Outputs {
    pub(super) log: Log,
    pub(super) writer: Option<PartWriter>,
    pub(super) parts_csv: Option<RunPartsCsv>,
    pub(super) csv_dir: Option<PathBuf>,
    pub(super) vtk_dir: Option<PathBuf>,
    pub(super) csv_sep: char,
    pub(super) counts: [u64; 4],
    pub(super) map_min: [f64; 3],
    pub(super) scell: f64,
    pub(super) two_d: bool,
    pub(super) nctsize: u64,
    pub(super) ncells: [u64; 3],
    pub(super) time_max: f64,
    pub(super) first_part: Option<u32>,
    pub(super) part_files: u64,
    pub(super) last_part: Option<u32>,
    pub(super) wall_start: Instant,
    pub(super) wall_last: Instant,
    pub(super) time_last: f64,
    pub(super) steps_total: u64,
    pub(super) dt_clamped_total: u64,
    pub(super) nout_total: u64,
    pub(super) max_particles: u64,
    pub(super) max_cells: u64,
    pub(super) save_secs: f64,
    /// Process memory growth of the simulation state [bytes] (RSS; varies from run to run).
    pub(super) mem_cpu: u64,
    /// Deterministic size of the particle and cell arrays [bytes], for the Part files (which
    /// must not depend on the run) and RunPARTs.csv.
    pub(super) mem_arrays: u64,
    pub(super) rss0: Option<u64>,
    pub(super) mem_measured: bool,
    /// `<special><gauges>`, computed after the steps where they are due.
    pub(super) gauges: Option<crate::post::gauges::GaugeSet>,
    /// `SaveExtraParts` (with Part files): the PARTs written with positions in double and,
    /// for mDBC, a `PartExtra_%04u.bi4` (src/io/part_extra.rs).
    pub(super) extra_parts: Option<crate::io::part_extra::ExtraParts>,
    pub(super) app: String,
}

impl Observer for Outputs {
    fn step(&mut self, sim: &dyn Stepper) -> Result<()> {
        if let Some(g) = self.gauges.as_mut()
            && g.due(sim.time())
        {
            let p = sim.particles();
            let f = p.npb..p.len();
            g.compute(sim.time(), &p.pos[f.clone()], &p.vel[f.clone()], &p.rhop[f]);
        }
        Ok(())
    }

    fn part(
        &mut self,
        cpart: u32,
        sim: &dyn Stepper,
        excluded: &ExcludedBuf,
        stats: &PartStats,
    ) -> Result<()> {
        let t_save = Instant::now();
        let now = Instant::now();
        let p = sim.particles();
        let np = p.len() as u64;
        let dom = cell_domain(p, self.map_min, self.ncells, self.scell, self.two_d);
        let nct = dom.cells.iter().product::<u64>();
        let runtime = now.duration_since(self.wall_last).as_secs_f64();
        let timesim = now.duration_since(self.wall_start).as_secs_f64();
        let (noutpos, noutrho, noutmov) = (
            excluded.count(OUT_POS) as u64,
            excluded.count(OUT_RHO) as u64,
            excluded.count(OUT_MOV) as u64,
        );
        let nout = excluded.len() as u64;
        if !self.mem_measured && sim.step() > 0 {
            // Memory of the simulation state once every buffer exists (after a first step).
            self.mem_measured = true;
            if let (Some(r), Some(r0)) = (rss_bytes(), self.rss0) {
                self.mem_cpu = self.mem_cpu.max(r.saturating_sub(r0));
            }
        }
        let (dt_min, dt_max) = if stats.steps > 0 {
            (stats.dt_min, stats.dt_max)
        } else {
            (0.0, 0.0)
        };
        let info = PartCounts {
            np_total: self.counts.iter().sum(),
            nct: nct as u32,
            nctsize: self.nctsize as u32,
            npsim: np as u32,
            npsize: np as u32,
            npnormal: np as u32,
            npsave: np as u32,
            npnew: 0,
            noutpos: noutpos as u32,
            noutrho: noutrho as u32,
            noutmov: noutmov as u32,
            npbin: dom.npbin as u32,
            npbout: (p.npb as u64 - dom.npbin) as u32,
            npf: p.nfluid() as u32,
            npbper: 0,
            npfper: 0,
            cpualloc: self.mem_arrays as i64,
        };
        let time = sim.time();
        if let Some(w) = self.writer.as_mut() {
            let data = PartData {
                cpart,
                time_step: time,
                step: sim.step() as u32,
                idp: &p.idp,
                pos: &p.pos,
                vel: &p.vel,
                rhop: &p.rhop,
                nout: nout as u32,
                symplectic_dt_pre: sim.symplectic_dt_pre(),
                dem_dt_force: None,
                dt_mean: stats.dt_mean(),
                dt_min,
                dt_max,
                dt_error: None,
                domain_min: dom.min,
                domain_max: dom.max,
                runtime,
                timesim,
                info,
            };
            let ex = Excluded {
                idp: &excluded.idp,
                pos: &excluded.pos,
                vel: &excluded.vel,
                rhop: &excluded.rhop,
                motive: &excluded.motive,
            };
            let extra = sim.extra_arrays();
            let restart_point = self.extra_parts.as_ref().is_some_and(|e| e.wants(cpart));
            w.write_part_with(
                &data,
                (!excluded.is_empty()).then_some(&ex),
                &extra,
                restart_point,
            )?;
            if let (true, Some(nor)) = (restart_point, sim.mdbc_ghosts()) {
                let nbound = (self.counts[0] + self.counts[1] + self.counts[2]) as u32;
                crate::io::part_extra::write(
                    w.data_dir(),
                    &self.app,
                    nbound,
                    self.counts[2] as u32,
                    cpart,
                    sim.step() as u32,
                    time,
                    nor,
                )?;
            }
        }
        if let Some(d) = &self.csv_dir {
            part_output::write_sv_csv(
                &d.join(part_output::sv_csv_name(cpart)),
                self.counts,
                &p.idp,
                &p.pos,
                &p.vel,
                &p.rhop,
                self.csv_sep,
            )?;
        }
        if let Some(d) = &self.vtk_dir {
            part_output::write_sv_vtk(
                &d.join(part_output::sv_vtk_name(cpart)),
                self.counts,
                &p.idp,
                &p.pos,
                &p.vel,
                &p.rhop,
            )?;
        }
        self.save_secs += t_save.elapsed().as_secs_f64();
        if let Some(c) = self.parts_csv.as_mut() {
            c.append(&PartRow {
                part: cpart,
                time_step: time,
                steps: stats.steps,
                dts_min: stats.dt_clamped,
                part_runtime: runtime,
                np_save: np,
                np_sim: np,
                np_new: 0,
                np_out: nout,
                nct_sim: nct,
                np_alloc_ratio: 1.0,
                nct_alloc_ratio: self.nctsize as f64 / nct.max(1) as f64,
                sim_runtime: timesim,
                npb_sim: p.npb as u64,
                npf_sim: p.nfluid() as u64,
                np_normal: np,
                np_out_pos: noutpos,
                np_out_rho: noutrho,
                np_out_mov: noutmov,
                dt_min,
                dt_max,
                mem_cpu_mib: self.mem_arrays as f64 / (1024.0 * 1024.0),
                mem_gpu_mib: 0.0,
                mem_gpu_cells_mib: 0.0,
                np_alloc: np,
                nct_alloc: self.nctsize,
            })?;
        }
        self.steps_total += stats.steps;
        self.dt_clamped_total += stats.dt_clamped;
        self.nout_total += nout;
        self.max_particles = self.max_particles.max(np);
        self.max_cells = self.max_cells.max(nct);
        self.part_files += 1;
        // Console and Run.out.
        if self.first_part.is_none() {
            self.first_part = Some(cpart);
            self.log.line(format!(
                "{}  {:>12} particles successfully stored",
                solver_case::part_file_name(cpart).trim_end_matches(".bi4"),
                thousands(np)
            ))?;
            self.log.line("")?;
            self.log.line(
                "PART   PartTime   TotalSteps   Steps    Particles    Cells        Time/Sec   Finish time        ",
            )?;
            self.log.line(
                "=====  =========  ===========  =======  ===========  ===========  =========  ===================",
            )?;
        } else {
            let dtime = time - self.time_last;
            let tps = if dtime > 0.0 { runtime / dtime } else { 0.0 };
            let finish = SystemTime::now()
                + Duration::from_secs_f64((tps * (self.time_max - time)).clamp(0.0, 1e9));
            self.log.line(format!(
                "{:05}  {:>9.6}  {:>11}  {:>7}  {:>11}  {:>11}  {:>9.2}  {}",
                cpart,
                time,
                thousands(sim.step()),
                thousands(stats.steps),
                thousands(np),
                thousands(nct),
                tps,
                run_logs::date_string(finish)
            ))?;
            if nout > 0 {
                self.log.line(format!(
                    "  Particles out: {}  (total: {})",
                    thousands(nout),
                    thousands(self.nout_total)
                ))?;
            }
        }
        if let Some(g) = &self.gauges {
            g.save()?;
        }
        self.last_part = Some(cpart);
        self.time_last = time;
        self.wall_last = Instant::now();
        Ok(())
    }
}

/// Totals over the PARTs written, for the final summary and Run.csv.
#[derive(Debug, Clone, Copy)]
pub(super) struct Totals {
    pub part_files: u64,
    pub dt_clamped_total: u64,
    pub nout_total: u64,
    pub max_particles: u64,
    pub max_cells: u64,
    pub save_secs: f64,
    pub mem_cpu: u64,
}

impl Outputs {
    pub(super) fn totals(&self) -> Totals {
        Totals {
            part_files: self.part_files,
            dt_clamped_total: self.dt_clamped_total,
            nout_total: self.nout_total,
            max_particles: self.max_particles,
            max_cells: self.max_cells,
            save_secs: self.save_secs,
            mem_cpu: self.mem_cpu,
        }
    }
}
