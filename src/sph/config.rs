//! The resolved configuration of a run: `<execution><parameters>` of Case.xml, overridden by
//! the command line (DualSPHysics options), validated once before the run starts.
use crate::case::parameters::Parameters;
use crate::error::{Error, Result};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepAlgorithm {
    Verlet { steps: u32 },
    Symplectic,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KernelKind {
    Cubic,
    Wendland,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ViscoKind {
    Artificial,
    LaminarSps,
    Laminar,
}

#[derive(Debug, Clone, PartialEq)]
pub struct RunConfig {
    pub step: StepAlgorithm,
    pub kernel: KernelKind,
    pub visco_kind: ViscoKind,
    pub visco: f32,
    pub visco_bound_factor: f32,
    /// 0 none, 1 Molteni, 2 Fourtakas, 3 Fourtakas full.
    pub ddt: u8,
    pub ddt_value: f32,
    /// 0 none, 1 no bound, 2 no fixed, 3 full.
    pub shifting: u8,
    pub shift_coef: f32,
    pub shift_tfs: f32,
    pub cfl: f32,
    pub dt_ini: f64,
    pub dt_min: f64,
    pub coef_dt_min: f64,
    pub dt_fixed: f64,
    pub dt_all_particles: bool,
    pub time_max: f64,
    pub time_out: f64,
    /// Density exclusion limits (None when min ≥ max).
    pub rhop_out: Option<(f32, f32)>,
    /// Stop after this many steps (`-nsteps`).
    pub nsteps: Option<u64>,
    pub save_pos_double: bool,
    pub min_fluid_stop: f64,
    /// Neighbour cells of size h (`-cellmode:half`, default) or 2h (`-cellmode:full`).
    pub half_cells: bool,
    /// Periodic axes, §8.4.
    pub periodic: [bool; 3],
    /// Kernel-gradient correction (docs/kgc.md): 0 off, 1 first order, 2 second order.
    pub kgc: u8,
    /// With KGC, Neumann-by-Dirichlet walls (`KgcWalls=1`, src/sph/kgc_walls.rs) instead of DBC.
    pub kgc_walls: bool,
    /// `Boundary=2`: mDBC with SlipMode 1 (src/sph/mdbc.rs); false for DBC.
    pub mdbc: bool,
    /// Shift of the other coordinates when leaving through the max end of a periodic axis
    /// (`XPeriodicIncY/Z` etc.; `periodic_cross[a][a]` is 0).
    pub periodic_cross: [[f64; 3]; 3],
    /// `VariableResolution=1|2`: surge's Eulerian or Lagrangian scheme (src/vr, docs/vr.md),
    /// run by `surge::vr::stepper` instead of [`crate::sph::build`]; None without.
    pub variable_resolution: Option<crate::vr::scheme::VrScheme>,
    /// `VrRelaxTime` (s): with the Eulerian scheme, mass and h relax to the map over this
    /// time instead of following it (docs/vr.md §10); 0: they follow it.
    pub vr_relax_time: f64,
}

impl RunConfig {
    /// From the XML parameters (command-line overrides are applied to `Parameters` first).
    pub fn from_parameters(p: &Parameters, cfl: f64) -> Result<RunConfig> {
        let req = |v: Option<f64>, k: &str| {
            v.ok_or_else(|| {
                Error::Usage(format!(
                    "required parameter {k} is missing from <execution><parameters> (or give it on the command line)"
                ))
            })
        };
        let time_max = req(p.time_max, "TimeMax")?;
        let time_out = req(p.time_out, "TimeOut")?;
        let visco = req(p.visco, "Visco")? as f32;
        if !(time_out > 0.0) {
            return Err(Error::Usage(format!(
                "TimeOut must be > 0, found {time_out}"
            )));
        }
        if !(time_max >= 0.0) {
            return Err(Error::Usage(format!(
                "TimeMax must be >= 0, found {time_max}"
            )));
        }
        if p.boundary == 2 && p.slip_mode != 1 {
            let name = if p.slip_mode == 2 {
                "no-slip"
            } else {
                "free-slip"
            };
            return Err(Error::Usage(format!(
                "Boundary=2 with SlipMode={} (mDBC {name}) is not supported: surge's mDBC has SlipMode=1 (vel=0) only (src/sph/mdbc.rs); set SlipMode to 1, or run with -dbc",
                p.slip_mode
            )));
        }
        if p.boundary == 2 && p.density_dt == 1 {
            // Spec §6.4: with mDBC the boundary neighbours take part in Molteni's term
            // instead of switching it off, a pair term surge's loops do not have.
            return Err(Error::Usage(
                "DensityDT=1 (Molteni) with Boundary=2 (mDBC) is not supported: with mDBC the boundary neighbours contribute to Molteni's term, which surge does not implement; use DensityDT=2 or 3 (Fourtakas), or -dbc".into(),
            ));
        }
        if p.boundary == 2 && p.kgc_walls != 0 {
            return Err(Error::Usage(
                "KgcWalls=1 (Neumann walls of the correction) and Boundary=2 (mDBC) both set the wall densities: choose one (Boundary=1 with KgcWalls=1, or KgcWalls=0)".into(),
            ));
        }
        if p.shifting == 4 {
            return Err(Error::Usage(
                "Shifting=4 (advanced shifting) is not supported yet: use 0-3".into(),
            ));
        }
        if p.dt_fixed_file.is_some() {
            return Err(Error::Usage("DtFixedFile is not supported yet".into()));
        }
        if p.visco_time.is_some() {
            return Err(Error::Usage("ViscoTime is not supported yet".into()));
        }
        let mut periodic_cross = [[0.0; 3]; 3];
        for (a, inc) in p.periodic.iter().enumerate() {
            if let Some(v) = inc {
                let others: Vec<usize> = (0..3).filter(|&b| b != a).collect();
                periodic_cross[a][others[0]] = v[0];
                periodic_cross[a][others[1]] = v[1];
            }
        }
        if !(0..=2).contains(&p.kgc) {
            return Err(Error::Usage(format!(
                "KernelGradientCorrection must be 0, 1 or 2, found {}",
                p.kgc
            )));
        }
        if !p.kgc_slip_mkbound.is_empty() && p.kgc_walls == 0 {
            return Err(Error::Usage(
                "KgcSlipMkBound (slip walls) needs the Neumann-by-Dirichlet walls (KgcWalls=1, -kgcwalls:1)".into(),
            ));
        }
        if p.kgc_walls != 0 && p.kgc == 0 {
            return Err(Error::Usage(
                "KgcWalls=1 (Neumann-by-Dirichlet walls) needs the kernel-gradient correction (KernelGradientCorrection=1 or 2, -kgc:1|2)".into(),
            ));
        }
        Ok(RunConfig {
            step: if p.step_algorithm == 2 {
                StepAlgorithm::Symplectic
            } else {
                StepAlgorithm::Verlet {
                    steps: p.verlet_steps.max(1) as u32,
                }
            },
            kernel: if p.kernel == 1 {
                KernelKind::Cubic
            } else {
                KernelKind::Wendland
            },
            visco_kind: match p.visco_treatment {
                2 => ViscoKind::LaminarSps,
                3 => ViscoKind::Laminar,
                _ => ViscoKind::Artificial,
            },
            visco,
            visco_bound_factor: p.visco_bound_factor as f32,
            ddt: p.density_dt as u8,
            ddt_value: p.density_dt_value as f32,
            shifting: p.shifting as u8,
            shift_coef: p.shift_coef as f32,
            shift_tfs: p.shift_tfs as f32,
            cfl: cfl as f32,
            dt_ini: p.dt_ini,
            dt_min: p.dt_min,
            coef_dt_min: p.coef_dt_min,
            dt_fixed: p.dt_fixed,
            dt_all_particles: p.dt_all_particles == 1,
            time_max,
            time_out,
            rhop_out: (p.rhop_out_min < p.rhop_out_max)
                .then_some((p.rhop_out_min as f32, p.rhop_out_max as f32)),
            nsteps: None,
            save_pos_double: p.save_pos_double != 0,
            min_fluid_stop: p.min_fluid_stop,
            half_cells: true,
            periodic: p.periodic.map(|x| x.is_some()),
            kgc: p.kgc as u8,
            kgc_walls: p.kgc_walls != 0,
            mdbc: p.boundary == 2,
            periodic_cross,
            variable_resolution: crate::vr::scheme::VrScheme::from_parameter(p.variable_resolution),
            vr_relax_time: p.vr_relax_time,
        })
    }

    /// What `KernelGradientCorrection` does in this run, for Run.out.
    pub fn kgc_name(&self) -> String {
        let walls = if self.kgc_walls {
            "Neumann-by-Dirichlet walls (KgcWalls=1)"
        } else if self.mdbc {
            "mDBC walls"
        } else {
            "DBC walls"
        };
        match self.kgc {
            0 => "off".into(),
            1 => format!(
                "1 (first order: mollified 0th-order + normalisation, on the fluid pressure gradient and velocity divergence; {walls})"
            ),
            _ => format!(
                "2 (second order: mollified 2nd-order + focal 0th-order + normalisation, on the fluid pressure gradient and velocity divergence; {walls})"
            ),
        }
    }

    /// One line per active option, for Run.out.
    pub fn describe(&self) -> Vec<String> {
        let mut v = vec![
            format!(
                "StepAlgorithm={}",
                match self.step {
                    StepAlgorithm::Verlet { steps } => format!("Verlet (VerletSteps={steps})"),
                    StepAlgorithm::Symplectic => "Symplectic".into(),
                }
            ),
            format!("Kernel={:?}", self.kernel),
            format!(
                "Viscosity={:?} (Visco={}, ViscoBoundFactor={})",
                self.visco_kind, self.visco, self.visco_bound_factor
            ),
            format!(
                "DensityDiffusion={}",
                match self.ddt {
                    0 => "None".to_string(),
                    1 => format!("Molteni (value={})", self.ddt_value),
                    2 => format!("Fourtakas (value={})", self.ddt_value),
                    _ => format!("Fourtakas full (value={})", self.ddt_value),
                }
            ),
            format!(
                "Shifting={}",
                match self.shifting {
                    0 => "None".to_string(),
                    m => format!(
                        "mode {m} (ShiftCoef={}, ShiftTFS={})",
                        self.shift_coef, self.shift_tfs
                    ),
                }
            ),
            format!("CFLnumber={}", self.cfl),
            format!("TimeMax={}  TimeOut={}", self.time_max, self.time_out),
            match self.rhop_out {
                Some((a, b)) => format!("RhopOut={a}:{b}"),
                None => "RhopOut=off".into(),
            },
        ];
        if self.dt_fixed > 0.0 {
            v.push(format!("DtFixed={}", self.dt_fixed));
        }
        let per: Vec<&str> = ["x", "y", "z"]
            .iter()
            .zip(self.periodic)
            .filter(|(_, p)| *p)
            .map(|(a, _)| *a)
            .collect();
        v.push(format!(
            "KernelGradientCorrection={}  VariableResolution={}  Periodicity={}",
            self.kgc_name(),
            match self.variable_resolution {
                Some(s) => format!("{} (surge)", s.name()),
                None => "off".into(),
            },
            if per.is_empty() {
                "none".to_string()
            } else {
                per.join("")
            }
        ));
        v
    }
}
