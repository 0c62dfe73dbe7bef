//! `<execution><parameters>`: the solver's execution parameters (format spec §3.6, formulation
//! spec §12), with DualSPHysics's defaults, and `<simulationdomain>` (§8.1).
use super::expr::{parse_bool, parse_number};
use super::xml::Element;
use crate::error::{Error, Location, Result};

/// One component of `<simulationdomain>` posmin/posmax.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DomainLimit {
    Default,
    /// `default ± v` (already signed: negative for posmin).
    Offset(f64),
    /// `default ± v%` of the default domain size (signed like Offset).
    Percent(f64),
    Fixed(f64),
}

#[derive(Debug, Clone, PartialEq)]
pub struct SimulationDomain {
    pub posmin: [DomainLimit; 3],
    pub posmax: [DomainLimit; 3],
}

impl Default for SimulationDomain {
    fn default() -> Self {
        SimulationDomain {
            posmin: [DomainLimit::Default; 3],
            posmax: [DomainLimit::Default; 3],
        }
    }
}

/// Parses `default`, `default - 1`, `default + 50%`, `0.5` (spaces and case ignored).
pub fn parse_domain_limit(raw: &str, is_max: bool) -> std::result::Result<DomainLimit, String> {
    let t: String = raw
        .chars()
        .filter(|c| !c.is_whitespace())
        .collect::<String>()
        .to_ascii_lowercase();
    if t == "default" {
        return Ok(DomainLimit::Default);
    }
    if let Some(rest) = t.strip_prefix("default") {
        let (sign, body) = match rest.as_bytes().first() {
            Some(b'+') => (1.0, &rest[1..]),
            Some(b'-') => (-1.0, &rest[1..]),
            _ => {
                return Err(format!(
                    "expected 'default', 'default + v', 'default - v', 'default ± v%' or a number, found '{raw}'"
                ));
            }
        };
        let expected = if is_max { 1.0 } else { -1.0 };
        if sign != expected {
            return Err(format!(
                "'{raw}': posmin must use 'default - v' and posmax 'default + v'"
            ));
        }
        let (pct, num) = match body.strip_suffix('%') {
            Some(n) => (true, n),
            None => (false, body),
        };
        let v = parse_number(num).ok_or_else(|| format!("bad number in '{raw}'"))?;
        if v < 0.0 {
            return Err(format!("'{raw}': the offset must not be negative"));
        }
        return Ok(if pct {
            DomainLimit::Percent(sign * v)
        } else {
            DomainLimit::Offset(sign * v)
        });
    }
    parse_number(&t)
        .map(DomainLimit::Fixed)
        .ok_or_else(|| format!("expected 'default', 'default ± v[%]' or a number, found '{raw}'"))
}

impl SimulationDomain {
    pub fn parse(el: &Element) -> Result<SimulationDomain> {
        let mut d = SimulationDomain::default();
        for (name, is_max) in [("posmin", false), ("posmax", true)] {
            if let Some(p) = el.child(name) {
                for (a, axis) in ["x", "y", "z"].iter().enumerate() {
                    if let Some(raw) = p.attr(axis) {
                        let v = parse_domain_limit(raw, is_max)
                            .map_err(|m| Error::case(&p.loc, format!("attribute '{axis}': {m}")))?;
                        if is_max {
                            d.posmax[a] = v;
                        } else {
                            d.posmin[a] = v;
                        }
                    }
                }
            }
        }
        Ok(d)
    }

    pub fn is_default(&self) -> bool {
        *self == SimulationDomain::default()
    }
}

/// Execution parameters with DualSPHysics 5.4 defaults. `None` marks a required parameter that
/// the XML did not give (the solver refuses to run without it; GenCase does not check).
#[derive(Debug, Clone, PartialEq)]
pub struct Parameters {
    pub save_pos_double: i32,
    pub boundary: i32,
    pub slip_mode: i32,
    pub no_penetration: bool,
    pub step_algorithm: i32,
    pub verlet_steps: i32,
    pub kernel: i32,
    pub visco_treatment: i32,
    pub visco: Option<f64>,
    pub visco_bound_factor: f64,
    pub visco_time: Option<String>,
    pub density_dt: i32,
    pub density_dt_value: f64,
    pub shifting: i32,
    pub shift_coef: f64,
    pub shift_tfs: f64,
    pub shift_adv_coef: f64,
    pub shift_adv_ale: bool,
    pub shift_adv_ncpress: bool,
    pub rigid_algorithm: i32,
    pub ft_pause: f64,
    pub ft_ignore_radius: i32,
    pub ft_save_ace: i32,
    pub coef_dt_min: f64,
    pub dt_ini: f64,
    pub dt_min: f64,
    pub dt_fixed: f64,
    pub dt_fixed_file: Option<String>,
    pub dt_all_particles: i32,
    pub time_max: Option<f64>,
    pub time_out: Option<f64>,
    pub time_out_extra: f64,
    pub save_extra_parts: String,
    pub rhop_out_min: f64,
    pub rhop_out_max: f64,
    pub wrn_parts_out: i32,
    pub min_fluid_stop: f64,
    /// Periodic shifts: (axis, shift of the other two coordinates); presence enables the axis.
    pub periodic: [Option<[f64; 2]>; 3],
    /// `KernelGradientCorrection` (surge): 0 off, 1 first order, 2 second order.
    pub kgc: i32,
    /// `KgcWalls` (surge): 0 DBC walls, 1 Neumann-by-Dirichlet walls (with KGC only).
    pub kgc_walls: i32,
    /// `KgcSlipMkBound` (surge): mkbound of the fixed blocks that are slip walls (∂u_t/∂n = 0,
    /// with `KgcWalls=1`), comma-separated.
    pub kgc_slip_mkbound: Vec<u16>,
    /// `VariableResolution` (surge): 0 off, 1 Eulerian, 2 Lagrangian (docs/vr.md §9).
    pub variable_resolution: i32,
    /// `VrRelaxTime` (surge, seconds): with the Eulerian scheme, the time over which mass and
    /// h relax to the map (docs/vr.md §10); 0 (the default): they follow it exactly.
    pub vr_relax_time: f64,
    pub simulation_domain: SimulationDomain,
    /// Deprecated keys that were present (reported as warnings).
    pub deprecated: Vec<String>,
}

impl Default for Parameters {
    fn default() -> Self {
        Parameters {
            save_pos_double: 0,
            boundary: 1,
            slip_mode: 1,
            no_penetration: false,
            step_algorithm: 1,
            verlet_steps: 40,
            kernel: 2,
            visco_treatment: 1,
            visco: None,
            visco_bound_factor: 1.0,
            visco_time: None,
            density_dt: 0,
            density_dt_value: 0.1,
            shifting: 0,
            shift_coef: -2.0,
            shift_tfs: 0.0,
            shift_adv_coef: -0.01,
            shift_adv_ale: false,
            shift_adv_ncpress: false,
            rigid_algorithm: 1,
            ft_pause: 0.0,
            ft_ignore_radius: 0,
            ft_save_ace: 0,
            coef_dt_min: 0.05,
            dt_ini: 0.0,
            dt_min: 0.0,
            dt_fixed: 0.0,
            dt_fixed_file: None,
            dt_all_particles: 0,
            time_max: None,
            time_out: None,
            time_out_extra: -1.0,
            save_extra_parts: String::new(),
            rhop_out_min: 700.0,
            rhop_out_max: 1300.0,
            wrn_parts_out: 1,
            min_fluid_stop: 0.0,
            periodic: [None; 3],
            kgc: 0,
            kgc_walls: 0,
            kgc_slip_mkbound: Vec::new(),
            variable_resolution: 0,
            vr_relax_time: 0.0,
            simulation_domain: SimulationDomain::default(),
            deprecated: Vec::new(),
        }
    }
}

fn num(loc: &Location, key: &str, v: &str) -> Result<f64> {
    parse_number(v).ok_or_else(|| {
        Error::case(
            loc,
            format!("parameter {key}: expected a number, found '{v}'"),
        )
    })
}

fn int(loc: &Location, key: &str, v: &str, allowed: &[i32]) -> Result<i32> {
    let x = num(loc, key, v)?;
    if x.fract() != 0.0 {
        return Err(Error::case(
            loc,
            format!("parameter {key}: expected an integer, found '{v}'"),
        ));
    }
    let x = x as i32;
    if !allowed.is_empty() && !allowed.contains(&x) {
        return Err(Error::case(
            loc,
            format!("parameter {key}: value {x} is not one of {allowed:?}"),
        ));
    }
    Ok(x)
}

fn boolean(loc: &Location, key: &str, v: &str) -> Result<bool> {
    parse_bool(v).ok_or_else(|| {
        Error::case(
            loc,
            format!("parameter {key}: expected true/false or 1/0, found '{v}'"),
        )
    })
}

impl Parameters {
    /// Parses `<parameters>`. Unknown keys are returned as warnings (DualSPHysics ignores them).
    pub fn parse(el: &Element, warnings: &mut Vec<String>) -> Result<Parameters> {
        let mut p = Parameters::default();
        let mut dom_seen = false;
        for c in el.elements() {
            c.mark_used();
            match c.name.as_str() {
                "parameter" => {}
                "simulationdomain" => {
                    if dom_seen {
                        return Err(Error::case(&c.loc, "more than one <simulationdomain>"));
                    }
                    dom_seen = true;
                    p.simulation_domain = SimulationDomain::parse(c)?;
                    continue;
                }
                other => {
                    return Err(Error::case(
                        &c.loc,
                        format!(
                            "unexpected element <{other}> in <parameters> (expected <parameter> or <simulationdomain>)"
                        ),
                    ));
                }
            }
            let key = c.require_attr("key")?.to_string();
            let value = c.attr("value").unwrap_or("").trim().to_string();
            if c.attr("active").and_then(parse_bool) == Some(false) {
                continue;
            }
            let l = &c.loc;
            let v = value.as_str();
            match key.as_str() {
                "SavePosDouble" => p.save_pos_double = int(l, &key, v, &[])?,
                "Boundary" => p.boundary = int(l, &key, v, &[1, 2])?,
                "SlipMode" => p.slip_mode = int(l, &key, v, &[1, 2, 3])?,
                "NoPenetration" => p.no_penetration = boolean(l, &key, v)?,
                "StepAlgorithm" => p.step_algorithm = int(l, &key, v, &[1, 2])?,
                "VerletSteps" => p.verlet_steps = int(l, &key, v, &[])?,
                "Kernel" => p.kernel = int(l, &key, v, &[1, 2])?,
                "ViscoTreatment" => p.visco_treatment = int(l, &key, v, &[1, 2, 3])?,
                "Visco" => p.visco = Some(num(l, &key, v)?),
                "ViscoBoundFactor" => p.visco_bound_factor = num(l, &key, v)?,
                "ViscoTime" => p.visco_time = Some(value.clone()),
                "DensityDT" => p.density_dt = int(l, &key, v, &[0, 1, 2, 3])?,
                "DensityDTvalue" => p.density_dt_value = num(l, &key, v)?,
                "DeltaSPH" => {
                    let d = num(l, &key, v)?;
                    p.deprecated.push(key.clone());
                    if d > 0.0 {
                        p.density_dt = 1;
                        p.density_dt_value = d;
                    }
                }
                "Shifting" => p.shifting = int(l, &key, v, &[0, 1, 2, 3, 4])?,
                "ShiftCoef" => p.shift_coef = num(l, &key, v)?,
                "ShiftTFS" => p.shift_tfs = num(l, &key, v)?,
                "ShiftAdvCoef" => p.shift_adv_coef = num(l, &key, v)?,
                "ShiftAdvALE" => p.shift_adv_ale = boolean(l, &key, v)?,
                "ShiftAdvNCPress" => p.shift_adv_ncpress = boolean(l, &key, v)?,
                "RigidAlgorithm" => p.rigid_algorithm = int(l, &key, v, &[0, 1, 2, 3])?,
                "FtPause" => p.ft_pause = num(l, &key, v)?,
                "FtIgnoreRadius" => p.ft_ignore_radius = int(l, &key, v, &[])?,
                "FtSaveAce" => p.ft_save_ace = int(l, &key, v, &[])?,
                "CoefDtMin" => p.coef_dt_min = num(l, &key, v)?,
                "DtIni" => p.dt_ini = num(l, &key, v)?,
                "DtMin" => p.dt_min = num(l, &key, v)?,
                "DtFixed" => p.dt_fixed = num(l, &key, v)?,
                "DtFixedFile" => {
                    p.dt_fixed_file = (!value.eq_ignore_ascii_case("none")).then(|| value.clone())
                }
                "DtAllParticles" => p.dt_all_particles = int(l, &key, v, &[0, 1])?,
                "TimeMax" => p.time_max = Some(num(l, &key, v)?),
                "TimeOut" => p.time_out = Some(num(l, &key, v)?),
                "TimeOutExtra" => p.time_out_extra = num(l, &key, v)?,
                "SaveExtraParts" => p.save_extra_parts = value.clone(),
                "RhopOutMin" => p.rhop_out_min = num(l, &key, v)?,
                "RhopOutMax" => p.rhop_out_max = num(l, &key, v)?,
                "WrnPartsOut" => p.wrn_parts_out = int(l, &key, v, &[])?,
                "MinFluidStop" => p.min_fluid_stop = num(l, &key, v)?,
                "XPeriodicIncY" | "XPeriodicIncZ" | "YPeriodicIncX" | "YPeriodicIncZ"
                | "ZPeriodicIncX" | "ZPeriodicIncY" => {
                    let b = key.as_bytes();
                    let axis = (b[0] - b'X') as usize;
                    let other = (b[key.len() - 1] - b'X') as usize;
                    let inc = p.periodic[axis].get_or_insert([0.0; 2]);
                    let slot = if other < axis { other } else { other - 1 };
                    inc[slot] = if v.is_empty() { 0.0 } else { num(l, &key, v)? };
                }
                "XYPeriodic" | "XZPeriodic" | "YZPeriodic" => {
                    let b = key.as_bytes();
                    for ch in [b[0], b[1]] {
                        p.periodic[(ch - b'X') as usize].get_or_insert([0.0; 2]);
                    }
                }
                "KernelGradientCorrection" => p.kgc = int(l, &key, v, &[0, 1, 2])?,
                "KgcWalls" => p.kgc_walls = int(l, &key, v, &[0, 1])?,
                "KgcSlipMkBound" => {
                    p.kgc_slip_mkbound = v
                        .split(',')
                        .filter(|t| !t.trim().is_empty())
                        .map(|t| {
                            let x = int(l, &key, t.trim(), &[])?;
                            u16::try_from(x).map_err(|_| {
                                Error::case(
                                    l,
                                    format!("parameter {key}: mkbound {x} is out of range"),
                                )
                            })
                        })
                        .collect::<Result<_>>()?
                }
                "VariableResolution" => p.variable_resolution = int(l, &key, v, &[0, 1, 2])?,
                "VrRelaxTime" => {
                    let t = num(l, &key, v)?;
                    if !(t.is_finite() && t >= 0.0) {
                        return Err(Error::case(
                            l,
                            format!(
                                "parameter {key}: expected a time >= 0 in seconds (0: mass and h follow the resolution map exactly), found '{v}'"
                            ),
                        ));
                    }
                    p.vr_relax_time = t;
                }
                "PartsOutMax" | "IncZ" | "DomainFixed" | "PosDouble" | "DomainFixedXmin"
                | "DomainFixedXmax" | "DomainFixedYmin" | "DomainFixedYmax" | "DomainFixedZmin"
                | "DomainFixedZmax" => p.deprecated.push(key.clone()),
                "DivCleanKp" => {
                    return Err(Error::case(
                        l,
                        "parameter DivCleanKp needs a special DualSPHysics build and is not supported",
                    ));
                }
                _ => warnings.push(format!("{}: unknown parameter key '{key}' is ignored", l)),
            }
        }
        if p.rhop_out_min < p.rhop_out_max && p.simulation_domain.is_default() {
            // nothing: the default domain is fine
        }
        Ok(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::xml::Document;

    #[test]
    fn domain_limits() {
        assert_eq!(
            parse_domain_limit("default", true),
            Ok(DomainLimit::Default)
        );
        assert_eq!(
            parse_domain_limit("default + 50%", true),
            Ok(DomainLimit::Percent(50.0))
        );
        assert_eq!(
            parse_domain_limit("Default-1", false),
            Ok(DomainLimit::Offset(-1.0))
        );
        assert_eq!(
            parse_domain_limit(" 0.5 ", false),
            Ok(DomainLimit::Fixed(0.5))
        );
        assert!(parse_domain_limit("default + 1", false).is_err());
        assert!(parse_domain_limit("default - 10%", true).is_err());
        assert!(parse_domain_limit("dflt", true).is_err());
    }

    #[test]
    fn parameters_with_defaults_and_errors() {
        let d = Document::parse(
            r#"<parameters><parameter key="Visco" value="0.1"/><parameter key="Kernel" value="1"/>
            <parameter key="StepAlgorithm" value="2" active="false"/>
            <parameter key="XPeriodicIncZ" value="0.5"/><parameter key="Bogus" value="1"/>
            <simulationdomain><posmax z="default + 50%"/></simulationdomain></parameters>"#,
            "p.xml",
        )
        .unwrap();
        let mut w = Vec::new();
        let p = Parameters::parse(&d.root, &mut w).unwrap();
        assert_eq!(p.visco, Some(0.1));
        assert_eq!(p.kernel, 1);
        assert_eq!(p.step_algorithm, 1, "inactive parameter ignored");
        assert_eq!(p.verlet_steps, 40);
        assert_eq!(p.periodic[0], Some([0.0, 0.5]));
        assert_eq!(p.simulation_domain.posmax[2], DomainLimit::Percent(50.0));
        assert_eq!(w.len(), 1);
        assert!(w[0].contains("Bogus"));
        let d = Document::parse(
            r#"<parameters><parameter key="Kernel" value="5"/></parameters>"#,
            "p.xml",
        )
        .unwrap();
        assert!(Parameters::parse(&d.root, &mut w).is_err());
        let d = Document::parse(r#"<parameters><foo/></parameters>"#, "p.xml").unwrap();
        assert!(Parameters::parse(&d.root, &mut w).is_err());
    }
}
