//! Output variables of PartVTK (format spec §5.5): the `-vars:` list (a `+`/`-` list starting
//! from the defaults `idp,vel,rhop,press,type`; an item without a sign adds) and the values
//! derived from a Part file:
//! * `Press = B·((Rhop/RhopZero)^Gamma − 1)` with the f32 constants of the file (§5.5),
//! * `Mass` = MassBound / MassFluid by type, `Vol = Mass/Rhop`; a variable-resolution Part file
//!   (docs/vr.md §5) carries per-particle `Mass`, used instead,
//! * `Hvar` (`-vars:+h`): the per-particle smoothing length of a variable-resolution file
//!   (its `Hvar` array), else the constant H of the case,
//! * `Zone` (`-vars:+zone`, as in the VRes examples' scripts): the resolution level,
//!   round(log2(H/Hvar)) in a variable-resolution file, 0 otherwise,
//! * `Type` (§2.5 Idp thresholds), `Mk` (mk blocks),
//! * `Vor` = ∇×v by the SPH estimate `ω_i = Σ_j V_j ∇_iW_ij × (v_j − v_i)` over the fluid
//!   particles (Wendland kernel, h of the file),
//! * `EnergyKin = ½ m |v|²`, `EnergyPot = −m g·r` (gravity of Part_Head or Case.xml),
//! * `Ace`: only when the Part file holds an `Ace` array (DualSPHysics does not store
//!   accelerations in standard Part files, and they cannot be derived from one snapshot).
use super::caseinfo::CaseInfo;
pub use super::caseinfo::type_code;
use super::interp::NeighbourIndex;
use super::part::Snapshot;
use crate::error::{Error, Result};
use crate::io::bi4::ArrayData;
use crate::sph::kernel::{Kernel, Wendland};

/// One output variable, in the order they are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Var {
    Idp,
    Vel,
    Rhop,
    Mass,
    Vol,
    Press,
    Type,
    Mk,
    Ace,
    Vor,
    EnergyKin,
    EnergyPot,
    H,
    Zone,
}

/// The PartVTK default list (§5.5).
pub const DEFAULT_VARS: &[Var] = &[Var::Idp, Var::Vel, Var::Rhop, Var::Press, Var::Type];
/// What `all` stands for: every variable that costs no neighbour search and needs no extra data.
pub const ALL_VARS: &[Var] = &[
    Var::Idp,
    Var::Vel,
    Var::Rhop,
    Var::Mass,
    Var::Vol,
    Var::Press,
    Var::Type,
    Var::Mk,
];
const NAMES: &str = "all, idp, vel, rhop, mass, vol, press, type, mk, ace, vor, energy, energykin, energypot, h, zone";

impl Var {
    /// Array name in VTK files.
    pub fn name(self) -> &'static str {
        match self {
            Var::Idp => "Idp",
            Var::Vel => "Vel",
            Var::Rhop => "Rhop",
            Var::Mass => "Mass",
            Var::Vol => "Vol",
            Var::Press => "Press",
            Var::Type => "Type",
            Var::Mk => "Mk",
            Var::Ace => "Ace",
            Var::Vor => "Vor",
            Var::EnergyKin => "EnergyKin",
            Var::EnergyPot => "EnergyPot",
            Var::H => "Hvar",
            Var::Zone => "Zone",
        }
    }

    /// Units in CSV headers.
    pub fn units(self) -> &'static str {
        match self {
            Var::Idp | Var::Type | Var::Mk | Var::Zone => "",
            Var::Vel => " [m/s]",
            Var::Rhop => " [kg/m^3]",
            Var::Mass => " [kg]",
            Var::Vol => " [m^3]",
            Var::Press => " [Pa]",
            Var::Ace => " [m/s^2]",
            Var::Vor => " [1/s]",
            Var::EnergyKin | Var::EnergyPot => " [J]",
            Var::H => " [m]",
        }
    }
}

/// Parses a `-vars:` list starting from `start`; unknown names are an error listing the valid
/// ones. The result is in writing order without repeats.
pub fn parse_vars(list: &str, start: &[Var]) -> Result<Vec<Var>> {
    let mut set: Vec<Var> = start.to_vec();
    for tok in list.split(',').map(str::trim).filter(|t| !t.is_empty()) {
        let (on, name) = match tok.as_bytes()[0] {
            b'+' => (true, &tok[1..]),
            b'-' => (false, &tok[1..]),
            _ => (true, tok),
        };
        let vars: &[Var] = match name.to_ascii_lowercase().as_str() {
            "all" => ALL_VARS,
            "idp" => &[Var::Idp],
            "vel" => &[Var::Vel],
            "rhop" | "rho" => &[Var::Rhop],
            "mass" => &[Var::Mass],
            "vol" => &[Var::Vol],
            "press" => &[Var::Press],
            "type" => &[Var::Type],
            "mk" => &[Var::Mk],
            "ace" => &[Var::Ace],
            "vor" => &[Var::Vor],
            "energy" => &[Var::EnergyKin, Var::EnergyPot],
            "energykin" => &[Var::EnergyKin],
            "energypot" => &[Var::EnergyPot],
            "h" | "hvar" => &[Var::H],
            "zone" => &[Var::Zone],
            _ => {
                return Err(Error::Usage(format!(
                    "-vars: unknown variable '{name}' (valid: {NAMES})"
                )));
            }
        };
        for &v in vars {
            set.retain(|&x| x != v);
            if on {
                set.push(v);
            }
        }
    }
    set.sort();
    Ok(set)
}

/// The values of one variable for the selected particles.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    U32(Vec<u32>),
    U16(Vec<u16>),
    U8(Vec<u8>),
    F32(Vec<f32>),
    F32x3(Vec<[f32; 3]>),
}

impl Column {
    pub fn components(&self) -> usize {
        match self {
            Column::F32x3(_) => 3,
            _ => 1,
        }
    }
    pub fn len(&self) -> usize {
        match self {
            Column::U32(v) => v.len(),
            Column::U16(v) => v.len(),
            Column::U8(v) => v.len(),
            Column::F32(v) => v.len(),
            Column::F32x3(v) => v.len(),
        }
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Component `c` of tuple `i` as a double.
    #[inline]
    pub fn get(&self, i: usize, c: usize) -> f64 {
        match self {
            Column::U32(v) => v[i] as f64,
            Column::U16(v) => v[i] as f64,
            Column::U8(v) => v[i] as f64,
            Column::F32(v) => v[i] as f64,
            Column::F32x3(v) => v[i][c] as f64,
        }
    }
    /// Integer columns are written as integers in text files.
    pub fn is_integer(&self) -> bool {
        matches!(self, Column::U32(_) | Column::U16(_) | Column::U8(_))
    }
    /// The legacy-VTK view.
    pub fn vtk(&self) -> crate::io::vtk_legacy::FieldData<'_> {
        use crate::io::vtk_legacy::FieldData as F;
        match self {
            Column::U32(v) => F::U32(v),
            Column::U16(v) => F::U16(v),
            Column::U8(v) => F::U8(v),
            Column::F32(v) => F::F32(v),
            Column::F32x3(v) => F::F32x3(v),
        }
    }
}

/// Pressure of the equation of state with f32 constants (§5.5).
#[inline]
pub fn press_of(rhop: f32, b: f32, rhop0: f32, gamma: f32) -> f32 {
    b * ((rhop / rhop0).powf(gamma) - 1.0)
}

fn mass_of(s: &Snapshot, idp: u32) -> f32 {
    if type_code(idp, s.consts.counts) == 3 {
        s.consts.mass_fluid as f32
    } else {
        s.consts.mass_bound as f32
    }
}

/// A per-particle float array of the file (variable resolution: `Mass`, `Hvar`).
pub(crate) fn per_particle<'a>(s: &'a Snapshot, name: &str) -> Result<Option<&'a [f32]>> {
    match s.extra(name) {
        None => Ok(None),
        Some(ArrayData::Float(v)) if v.len() == s.len() => Ok(Some(v)),
        Some(d) => Err(Error::format(
            &s.path,
            format!(
                "array {name} must be float with one value per particle, found {} of {}",
                d.type_name(),
                d.len()
            ),
        )),
    }
}

/// Computes `var` for the particles `sel` (indices into the snapshot).
pub fn compute(var: Var, s: &Snapshot, sel: &[u32], info: Option<&CaseInfo>) -> Result<Column> {
    let a = &s.arrays;
    let it = || sel.iter().map(|&i| i as usize);
    let need_info = |what: &str| -> Result<&CaseInfo> {
        info.ok_or_else(|| {
            Error::Usage(format!(
                "variable {what} needs the case data: Part_Head.ibi4 in the data directory or -filexml <Case.xml>"
            ))
        })
    };
    let mm = per_particle(s, "Mass")?;
    let mass = |i: usize| mm.map(|m| m[i]).unwrap_or_else(|| mass_of(s, a.idp[i]));
    Ok(match var {
        Var::Idp => Column::U32(it().map(|i| a.idp[i]).collect()),
        Var::Vel => Column::F32x3(it().map(|i| a.vel[i]).collect()),
        Var::Rhop => Column::F32(it().map(|i| a.rhop[i]).collect()),
        Var::Mass => Column::F32(it().map(mass).collect()),
        Var::Vol => Column::F32(it().map(|i| mass(i) / a.rhop[i]).collect()),
        Var::H => match per_particle(s, "Hvar")? {
            Some(h) => Column::F32(it().map(|i| h[i]).collect()),
            None => {
                let h = s.consts.h as f32;
                if !(h > 0.0) {
                    return Err(Error::format(
                        &s.path,
                        "variable h: the file has neither an Hvar array nor the constant H",
                    ));
                }
                Column::F32(it().map(|_| h).collect())
            }
        },
        Var::Zone => {
            // The resolution level: 0 in a uniform file; in a variable-resolution one the
            // halvings of h from the case's (coarse) H, round(log2(H/Hvar)) — the zone index of
            // DualSPHysics's VRes for nested zones of dpratio 2.
            let h0 = s.consts.h;
            match per_particle(s, "Hvar")? {
                Some(h) if h0 > 0.0 => Column::U32(
                    it().map(|i| (h0 / h[i] as f64).log2().round().max(0.0) as u32)
                        .collect(),
                ),
                _ => Column::U32(it().map(|_| 0).collect()),
            }
        }
        Var::Press => {
            let c = &s.consts;
            let (b, r0, g) = (c.b as f32, c.rhop0 as f32, c.gamma as f32);
            Column::F32(it().map(|i| press_of(a.rhop[i], b, r0, g)).collect())
        }
        Var::Type => Column::U8(it().map(|i| type_code(a.idp[i], s.consts.counts)).collect()),
        Var::Mk => {
            let info = need_info("mk")?;
            Column::U16(it().map(|i| info.mk_of(a.idp[i]).unwrap_or(0)).collect())
        }
        Var::Ace => match s.extra("Ace") {
            Some(ArrayData::Float3(v)) => Column::F32x3(it().map(|i| v[i]).collect()),
            Some(d) => {
                return Err(Error::format(
                    &s.path,
                    format!("array Ace must be float3, found {}", d.type_name()),
                ));
            }
            None => {
                return Err(Error::format(
                    &s.path,
                    "variable ace: the Part file has no Ace array (accelerations are not stored in standard Part files and cannot be derived from one snapshot)",
                ));
            }
        },
        Var::Vor => Column::F32x3(vorticity(s, sel)),
        Var::EnergyKin => Column::F32(
            it().map(|i| {
                let v = a.vel[i];
                0.5 * mass(i) * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
            })
            .collect(),
        ),
        Var::EnergyPot => {
            let g = need_info("energy")?.gravity.ok_or_else(|| {
                Error::Usage("variable energy needs the gravity (Part_Head.ibi4 Gravity)".into())
            })?;
            Column::F32(
                it().map(|i| {
                    let p = a.pos[i];
                    let gr = g[0] as f64 * p[0] + g[1] as f64 * p[1] + g[2] as f64 * p[2];
                    (-(mass(i) as f64) * gr) as f32
                })
                .collect(),
            )
        }
    })
}

/// SPH vorticity `ω_i = Σ_j V_j ∇_iW_ij × (v_j − v_i)` over the fluid particles of the file.
pub fn vorticity(s: &Snapshot, sel: &[u32]) -> Vec<[f32; 3]> {
    use rayon::prelude::*;
    let a = &s.arrays;
    let fluid: Vec<usize> = (0..s.len())
        .filter(|&i| type_code(a.idp[i], s.consts.counts) == 3)
        .collect();
    let fpos: Vec<[f64; 3]> = fluid.iter().map(|&i| a.pos[i]).collect();
    let h = s.consts.h;
    let idx = NeighbourIndex::new(&fpos, 2.0 * h, s.consts.data2d);
    let k = Wendland::new(h as f32, s.consts.data2d);
    let mf = s.consts.mass_fluid;
    sel.par_iter()
        .map(|&i| {
            let i = i as usize;
            let vi = a.vel[i];
            let mut w = [0.0f64; 3];
            idx.for_each_within(a.pos[i], |jf, r, d| {
                let j = fluid[jf];
                if j == i || r <= 0.0 {
                    return;
                }
                let vol = mf / a.rhop[j] as f64;
                let fac = k.fac(r as f32) as f64 * vol;
                let g = [fac * d[0], fac * d[1], fac * d[2]];
                let dv = [0, 1, 2].map(|c| (a.vel[j][c] - vi[c]) as f64);
                w[0] += g[1] * dv[2] - g[2] * dv[1];
                w[1] += g[2] * dv[0] - g[0] * dv[2];
                w[2] += g[0] * dv[1] - g[1] * dv[0];
            });
            w.map(|x| x as f32)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists() {
        assert_eq!(parse_vars("", DEFAULT_VARS).unwrap(), DEFAULT_VARS);
        assert_eq!(
            parse_vars("+mk,-press", DEFAULT_VARS).unwrap(),
            vec![Var::Idp, Var::Vel, Var::Rhop, Var::Type, Var::Mk]
        );
        assert!(parse_vars("-all", DEFAULT_VARS).unwrap().is_empty());
        assert_eq!(
            parse_vars("-all,vel,press", DEFAULT_VARS).unwrap(),
            vec![Var::Vel, Var::Press]
        );
        assert_eq!(
            parse_vars("+energy", &[]).unwrap(),
            vec![Var::EnergyKin, Var::EnergyPot]
        );
        let e = parse_vars("+speed", DEFAULT_VARS).unwrap_err().to_string();
        assert!(e.contains("'speed'") && e.contains("valid"), "{e}");
    }

    #[test]
    fn press_eos() {
        // B((ρ/ρ0)^γ − 1) at ρ = 1.01 ρ0: B·(1.01^7 − 1).
        let p = press_of(1010.0, 1.0e5, 1000.0, 7.0);
        assert!((p as f64 - 1.0e5 * (1.01f64.powi(7) - 1.0)).abs() < 0.05);
        assert_eq!(press_of(1000.0, 1.0e5, 1000.0, 7.0), 0.0);
    }
}
