//! The compat cases: what each one runs (case definition, resolutions per tier, physical time),
//! what it needs from surge, how its error is measured and the threshold it must meet; and the
//! execution options every case is tried with.

use super::Tier;
use super::measures::SwlGauge;

/// One execution option of `surge run` tried on every accuracy case. An option that surge
/// rejects as not supported (or does not know yet) is reported "not available".
#[derive(Clone, Copy, Debug)]
pub struct ExecOption {
    pub name: &'static str,
    pub args: &'static [&'static str],
}

/// baseline, KGC (both kernel-gradient-correction variants), Eulerian variable resolution and
/// VR with KGC (issue 8; the options of the kgc and vres work).
pub const OPTIONS: &[ExecOption] = &[
    ExecOption {
        name: "baseline",
        args: &[],
    },
    ExecOption {
        name: "kgc1",
        args: &["-kgc:1"],
    },
    ExecOption {
        name: "kgc2",
        args: &["-kgc:2"],
    },
    ExecOption {
        name: "vr",
        args: &["-vr:eulerian"],
    },
    ExecOption {
        name: "vr+kgc",
        args: &["-vr:eulerian", "-kgc:1"],
    },
    ExecOption {
        name: "vr-lagrangian",
        args: &["-vr:lagrangian"],
    },
    // The Eulerian scheme with mass and h relaxing to the map over 5 s (docs/vr.md §10):
    // several periods of the wave cases, so that a band does not reflect them.
    ExecOption {
        name: "vr-relaxed",
        args: &["-vr:eulerian", "-vrrelax:5"],
    },
];

/// The options a tier runs: the quick tier (CI) checks the baseline only; the correction and
/// resolution options are experimental and compared in the full tier.
pub fn options(tier: super::Tier) -> &'static [ExecOption] {
    match tier {
        super::Tier::Quick => &OPTIONS[..1],
        super::Tier::Full => OPTIONS,
    }
}

/// The dpratio of every VR definition of the registry (`vr_source`): its finest dp is the
/// coarse dp / this (the report pairs a VR run with the uniform run there).
pub const VR_DPRATIO: f64 = 2.0;

/// Where a case definition comes from.
#[derive(Clone, Copy, Debug)]
pub enum Source {
    /// A `_Def.xml` bundled with surge (text compiled in), generated with `-dp`.
    Bundled(&'static str, &'static str),
    /// A file under the shared folder (`../shared` of the crate), generated with `-dp`.
    Shared(&'static str),
    /// XML text made for each dp (geometry that must scale with dp, e.g. wall rows).
    Template(fn(f64) -> String),
}

/// How the error of a finished run is measured (src/compat/measures.rs).
#[derive(Clone, Copy, Debug)]
pub enum Measure {
    /// Time-averaged pressure at (sections x heights) after a settling time, against
    /// rho0 g (H − z); worst relative error of rho0 g H.
    Hydrostatic {
        depth: f64,
        sections: &'static [f64],
        heights: &'static [f64],
        t_settle: f64,
    },
    /// RMS of the surge front against the experimental tip table up to `t_max` (metres).
    DamBreakFront { table: &'static str, t_max: f64 },
    /// Worst row error against the Morris series at the given times (of u_max).
    Poiseuille {
        l: f64,
        f: f64,
        nu: f64,
        times: &'static [f64],
    },
    /// Regular waves at SWL gauges (measures::swl_surface, the rule of DualSPHysics's gauges
    /// and MeasureTool -elevation) in a time window: mean wave height H and period T by zero
    /// up-crossings against `target` (H, T); the error is the worst of |H − H_t|/H_t and
    /// |T − T_t|/T_t over the gauges.
    Waves {
        gauges: &'static [SwlGauge],
        window: (f64, f64),
        target: fn() -> (f64, f64),
    },
    /// Lid-driven cavity: the centreline velocities (measures::GhiaCavity, Shepard
    /// interpolation over all particles) averaged over the Part files of the last `t_avg`
    /// seconds, against Ghia, Ghia & Shin (1982) at `re`; rms of |u − u_Ghia|/U.
    Cavity { re: u32, t_avg: f64 },
}

/// An accuracy case of the error-against-run-time study.
#[derive(Clone, Copy, Debug)]
pub struct AccuracyCase {
    pub name: &'static str,
    pub what: &'static str,
    pub source: Source,
    pub dps_quick: &'static [f64],
    pub dps_full: &'static [f64],
    pub tmax: f64,
    pub tout: f64,
    pub measure: Measure,
    pub error_name: &'static str,
    /// Error allowed at the finest resolution of the tier, for every available option.
    pub threshold: f64,
    pub threshold_reason: &'static str,
    /// What the case needs from surge (reported when it is not available).
    pub needs: &'static str,
    /// The definition the variable-resolution options run (the same scene with a refined
    /// zone: the Eulerian scheme needs a `<vres>` resolution map); `None`: the VR options run
    /// `source` and are "not available" when surge rejects it.
    pub vr_source: Option<Source>,
    /// The options this case runs (names of [`OPTIONS`]); empty: all of the tier. A case
    /// whose runs take minutes runs fewer options so that the full tier fits its time budget.
    pub only_options: &'static [&'static str],
    /// Runs only when named (`surge compat --full --only <name>`), never as part of a whole
    /// tier: a study of hours (the talk's cavity resolutions) that no tier's budget holds.
    pub on_request: bool,
}

impl AccuracyCase {
    /// The options this case runs in `tier`.
    pub fn options(&self, tier: Tier) -> Vec<ExecOption> {
        options(tier)
            .iter()
            .filter(|o| self.only_options.is_empty() || self.only_options.contains(&o.name))
            .copied()
            .collect()
    }
    pub fn dps(&self, tier: Tier) -> &'static [f64] {
        match tier {
            Tier::Quick => self.dps_quick,
            Tier::Full => self.dps_full,
        }
    }
}

/// Plane Poiseuille channel L = 1 mm with three wall rows at any dp dividing L: walls at
/// z = −2dp..0 and L..L+2dp, fluid rows dp..L−dp, L/dp columns (periodic in x with period L).
pub fn poiseuille_xml(dp: f64) -> String {
    let l = 1e-3;
    let n = (l / dp).round();
    let w = n * dp; // period along x
    format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<!-- compat: transient plane Poiseuille flow (Morris, Fox and Zhu 1997) at dp = {dp:e} m, made by
     src/compat/registry.rs: 1 mm channel, periodic in x, F = 2e-4 m/s^2, nu = 1e-6 m^2/s. -->
<case>
    <casedef>
        <constantsdef>
            <gravity x="2e-4" y="0" z="0" />
            <rhop0 value="1000" />
            <rhopgradient value="1" />
            <hswl value="0" auto="true" />
            <gamma value="7" />
            <speedsystem value="0" auto="true" />
            <coefsound value="10" />
            <speedsound value="0.05" auto="false" />
            <coefh value="1.0" />
            <cflnumber value="0.2" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="9" />
        <geometry>
            <definition dp="{dp:e}">
                <pointref x="0" y="0" z="0" />
                <pointmin x="0" y="0" z="{zmin:e}" />
                <pointmax x="{xmax:e}" y="0" z="{zmax:e}" />
            </definition>
            <commands>
                <mainlist>
                    <setdrawmode mode="full" />
                    <setmkfluid mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0" y="-1" z="{f0:e}" />
                        <size x="{sx:e}" y="2" z="{fz:e}" />
                    </drawbox>
                    <setmkbound mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0" y="-1" z="{b0:e}" />
                        <size x="{sx:e}" y="2" z="{bz:e}" />
                    </drawbox>
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0" y="-1" z="{t0:e}" />
                        <size x="{sx:e}" y="2" z="{bz:e}" />
                    </drawbox>
                </mainlist>
            </commands>
        </geometry>
    </casedef>
    <execution>
        <parameters>
            <parameter key="StepAlgorithm" value="2" />
            <parameter key="Kernel" value="2" />
            <parameter key="ViscoTreatment" value="3" />
            <parameter key="Visco" value="1e-6" />
            <parameter key="ViscoBoundFactor" value="1" />
            <parameter key="DensityDT" value="0" />
            <parameter key="XPeriodicIncZ" value="0" />
            <parameter key="TimeMax" value="0.1125" />
            <parameter key="TimeOut" value="0.0225" />
            <simulationdomain>
                <posmin x="default" y="default" z="default" />
                <posmax x="default" y="default" z="default" />
            </simulationdomain>
        </parameters>
        <special />
    </execution>
</case>
"#,
        zmin = -3.0 * dp,
        zmax = l + 3.0 * dp,
        xmax = w + 0.5 * dp,
        f0 = 0.5 * dp,
        fz = l - dp,
        sx = w - 0.5 * dp,
        b0 = -2.0 * dp - 0.25 * dp,
        bz = 2.5 * dp,
        t0 = l - 0.25 * dp,
    )
}

/// Biesel target of the bundled piston tank: H = S · H/S(kd), S = 0.1 m, T = 1.62543 s, d = 0.5.
fn piston_tank_target() -> (f64, f64) {
    let k = super::measures::wave_number(1.62543, 0.5, 9.81);
    (0.1 * super::measures::biesel_piston(k * 0.5), 1.62543)
}

/// 06_Wavemaker: first motion segment, freq 0.5 Hz, ampl 0.25 m (S = 0.5 m), depth 0.75 m.
fn wavemaker06_target() -> (f64, f64) {
    let k = super::measures::wave_number(2.0, 0.75, 9.81);
    (0.5 * super::measures::biesel_piston(k * 0.75), 2.0)
}

/// 09_WavesPiston: the wave height and period the piston generator is told to make.
fn piston09_target() -> (f64, f64) {
    (0.15, 2.0)
}

/// The lid-driven cavity (Re 100 as bundled: Visco 0.01).
pub const LID_CAVITY: &str = include_str!("../../xml_cases/LidCavity2D_Def.xml");

/// A bundled cavity definition at Re 400: ν = U L / Re = 0.0025 m²/s (the lid strip is made
/// for TimeMax 30 s, the longest run of the cavity cases).
fn at_re400(def: &str) -> String {
    super::xmledit::set_parameter(def, "Visco", "0.0025")
        .expect("the bundled cavity definitions have a Visco parameter (unit-tested)")
}

/// xml_cases/LidCavity2D_Def.xml at Re 400 ([`at_re400`]).
pub fn lid_cavity_re400_xml(_dp: f64) -> String {
    at_re400(LID_CAVITY)
}

/// xml_cases/LidCavity2D_mDBC_Def.xml at Re 400 ([`at_re400`]).
pub fn lid_cavity_mdbc_re400_xml(_dp: f64) -> String {
    at_re400(LID_CAVITY_MDBC)
}

pub const STILL_WATER: &str = include_str!("../../xml_cases/StillWater2D_Def.xml");
/// The still basin with mDBC walls (docs/mdbc.md §3).
pub const STILL_WATER_MDBC: &str = include_str!("../../xml_cases/StillWater2D_mDBC_Def.xml");
/// The lid-driven cavity with mDBC walls and lid (docs/mdbc.md §4).
pub const LID_CAVITY_MDBC: &str = include_str!("../../xml_cases/LidCavity2D_mDBC_Def.xml");
pub const PISTON_TANK: &str = include_str!("../../compat/cases/PistonTank2D_Def.xml");
/// The still basin with its right part refined (dpratio 2): the VR options' hydrostatic case.
pub const STILL_WATER_VR: &str = include_str!("../../xml_cases/StillWaterVR2D_Def.xml");
/// The refined basin with mDBC walls (`xml_cases/StillWaterVR2D_mDBC_Def.xml`).
pub const STILL_WATER_VR_MDBC: &str = include_str!("../../xml_cases/StillWaterVR2D_mDBC_Def.xml");
/// The piston tank with its free surface band and gauges refined (dpratio 2): the VR options'
/// wave case.
pub const PISTON_TANK_VR: &str = include_str!("../../compat/cases/PistonTankVR2D_Def.xml");

// The still basin, with DBC or mDBC walls. Settling: the column's slowest acoustic mode has
// period 4H/c0 = 0.5 s (c0 = 10 sqrt(g H) = 121 m/s); 2 s = 4 periods of start-up, then the
// mean over 2-6 s (8 periods) averages the remaining oscillation (±15% at dp 0.5).
const STILL_WATER_DPS_QUICK: &[f64] = &[1.0, 0.75, 0.5];
const STILL_WATER_DPS_FULL: &[f64] = &[1.0, 0.75, 0.6, 0.5];
const STILL_WATER_TMAX: f64 = 6.0;
const STILL_WATER_MEASURE: Measure = Measure::Hydrostatic {
    depth: 15.0,
    sections: &[7.5, 15.0, 22.5],
    heights: &[2.0, 5.0, 8.0, 11.0, 14.0],
    t_settle: 2.0,
};

// Resolutions and thresholds of the wave cases (sized by the run times measured in
// compat/README.md "Run time of the tiers").
const PISTON2D_DPS_QUICK: &[f64] = &[0.1, 0.085, 0.07];
const PISTON2D_DPS_FULL: &[f64] = &[0.1, 0.07, 0.05];
const PISTON2D_THRESHOLD: f64 = 0.3;
const PISTON2D_THRESHOLD_REASON: &str = "measured 20% low at dp 0.07 (H/dp = 1.4, 7 particles in the depth) and 27-36% at dp 0.1, falling with dp; about half of it is the decay that the artificial viscosity alone causes, exp(-2 nu k^2 x / c_g) with nu = alpha h c0 / 8 (7-14% over 2-3 m at dp 0.07-0.1), the rest density diffusion and particle disorder at so few particles per wave height; a paddle that makes no waves, or moves at the wrong stroke or frequency, is off by 50% or more";
const WAVEMAKER06_DPS_FULL: &[f64] = &[0.15, 0.135, 0.12];
const PISTON09_DPS_FULL: &[f64] = &[0.1, 0.08, 0.065];
const PISTON09_THRESHOLD: f64 = 0.25;
const PISTON09_THRESHOLD_REASON: &str = "measured 24-25% low at dp 0.1 (H/dp = 1.5) and 15-16% at dp 0.08, falling with dp; the artificial viscosity's decay exp(-2 nu k^2 x / c_g), nu = alpha h c0 / 8, is 4-8% over 3-4.5 m at dp 0.065-0.1 and density diffusion and disorder at 2 particles per wave height add as much again; no reference gauge output of this case exists in ../shared/reference; a paddle that makes no waves or the wrong ones is off by 50% or more";

// The Re-400 cavity (sized and bounded by the runs measured in docs/kgc.md §11.1).
const CAVITY400_DPS_FULL: &[f64] = &[0.05, 0.04, 0.033];
const CAVITY400_TMAX: f64 = 10.0;
const CAVITY400_THRESHOLD: f64 = 0.27;
/// The cavity cases' measure at Re 400 over the last second (the talk's study: 2 s).
const CAVITY400_MEASURE: Measure = Measure::Cavity {
    re: 400,
    t_avg: 1.0,
};
const CAVITY_ERROR_NAME: &str = "rms |u - u_Ghia| / U over both centrelines";
/// No resolution map (the VR options would be rejected at once); the correction variants are
/// what the cavity studies compare (issue 6).
const CAVITY_OPTIONS: &[&str] = &["baseline", "kgc1", "kgc2"];
const CAVITY400_THRESHOLD_REASON: &str = "measured over t = 9-10 s (compat --full --only cavity400): baseline 0.217 / 0.232 / 0.219 U rms at dp 0.05 / 0.04 / 0.033, kgc1 0.194 / 0.198 / 0.195, kgc2 0.203 / 0.205 / 0.205, flat in dp; KGC 1 is not settled at t = 10 s (at dp 0.04 it rises to 0.212 by t = 23 s and stays there, the baseline holds 0.225-0.235 from t = 4 to 30 s; docs/kgc.md 11.1); the vortex stays far too weak at these dps because the sliding DBC lid's density ratchets up and pushes the fluid off the lid, so the bound says only that the lid drives the cavity the right way: a fluid at rest scores 0.323 U against the same table points";
const CAVITY400_MDBC_THRESHOLD_REASON: &str = "the DBC cavity's bound (a fluid at rest scores 0.323 U); with mDBC the lid's density follows the fluid and the vortex develops: at dp 0.04 the baseline is 0.141 U over t = 9-10 s and settles at 0.122-0.127 U by t = 20-30 s (DBC 0.232); KGC 1 and 2 let fluid through these walls (docs/mdbc.md 4)";
const CAVITY400_TALK_THRESHOLD_REASON: &str = "the bound of the coarse cavity400 case (a fluid at rest scores 0.323 U); not measured at the talk's dps (hours per run), where the error should fall, unless the sliding-lid ratchet of DBC (docs/kgc.md 11.1) dominates there too";

/// The accuracy cases.
pub fn accuracy_cases() -> Vec<AccuracyCase> {
    vec![
        AccuracyCase {
            name: "hydrostatic",
            what: "still basin 30 m x 15 m (xml_cases/StillWater2D_Def.xml): pressure at x = 7.5, 15, 22.5 m",
            source: Source::Bundled("StillWater2D", STILL_WATER),
            dps_quick: STILL_WATER_DPS_QUICK,
            dps_full: STILL_WATER_DPS_FULL,
            tmax: STILL_WATER_TMAX,
            tout: 0.05,
            measure: STILL_WATER_MEASURE,
            error_name: "max |p - rho0 g (H-z)| / (rho0 g H)",
            threshold: 0.04,
            threshold_reason: "observed 2.7% at dp 0.5 (DBC wall over-pressure, finite averaging window); a wrong EOS, gravity or pressure gradient is off by far more",
            needs: "",
            vr_source: Some(Source::Bundled("StillWaterVR2D", STILL_WATER_VR)),
            only_options: &[],
            on_request: false,
        },
        AccuracyCase {
            name: "hydrostatic_mdbc",
            what: "the still basin with mDBC walls (xml_cases/StillWater2D_mDBC_Def.xml, Boundary=2): pressure at x = 7.5, 15, 22.5 m",
            source: Source::Bundled("StillWater2D_mDBC", STILL_WATER_MDBC),
            dps_quick: STILL_WATER_DPS_QUICK,
            dps_full: STILL_WATER_DPS_FULL,
            // As the DBC basin (the same column, the same acoustic period).
            tmax: STILL_WATER_TMAX,
            tout: 0.05,
            measure: STILL_WATER_MEASURE,
            error_name: "max |p - rho0 g (H-z)| / (rho0 g H)",
            threshold: 0.04,
            threshold_reason: "the DBC basin's bound; measured 2.2% at dp 0.5 (tests/sph_mdbc.rs; DBC 2.8%), the probes high by 0.1% under the surface to 2.2% at z = 2 m (docs/mdbc.md 3)",
            needs: "mDBC (Boundary=2)",
            // The refined basin with mDBC walls (docs/vr.md 3.7): each level's own wall
            // surface, the layout of the uniform mDBC basin's fluid box.
            vr_source: Some(Source::Bundled("StillWaterVR2D_mDBC", STILL_WATER_VR_MDBC)),
            only_options: &[],
            on_request: false,
        },
        AccuracyCase {
            name: "dambreak2d",
            what: "2D dam break (01_DamBreak/CaseDambreakVal2D_Def.xml): surge front vs experiment (Koshizuka & Oka / Martin & Moyce) up to 0.5 s",
            source: Source::Shared("dsph_cases/01_DamBreak/CaseDambreakVal2D_Def.xml"),
            dps_quick: &[0.05, 0.04, 0.03],
            dps_full: &[0.05, 0.04, 0.035, 0.03],
            tmax: 0.5,
            tout: 0.01,
            measure: Measure::DamBreakFront {
                table: "validation/dualsphysics_dambreak2d_tip_position.csv",
                t_max: 0.5,
            },
            error_name: "rms front error (m, L = 1 m)",
            threshold: 0.229,
            threshold_reason: "DualSPHysics itself is 0.229 L rms off this experiment over 0.1-0.7 s (no wall friction, different gate release)",
            needs: "",
            vr_source: None,
            only_options: &[],
            on_request: false,
        },
        AccuracyCase {
            name: "poiseuille",
            what: "plane Poiseuille start-up (1 mm channel, periodic x, three wall rows at every dp) vs the Morris 1997 series at t = 0.0225, 0.045, 0.1125 s",
            source: Source::Template(poiseuille_xml),
            dps_quick: &[1e-4, 6.25e-5, 5e-5],
            dps_full: &[1e-4, 5e-5, 2.5e-5, 1.25e-5],
            tmax: 0.1125,
            tout: 0.0225,
            measure: Measure::Poiseuille {
                l: 1e-3,
                f: 2e-4,
                nu: 1e-6,
                times: &[0.0225, 0.045, 0.1125],
            },
            error_name: "max row |u - u_series| / u_max",
            threshold: 0.03,
            threshold_reason: "observed 0.4-1.1% at dp 5e-5 (DBC rows are no-slip planes only to about dp/10); a wrong viscous operator or body force is off by far more",
            needs: "",
            vr_source: None,
            only_options: &[],
            on_request: false,
        },
        AccuracyCase {
            name: "piston2d",
            what: "2D flat-bottom piston tank (compat/cases/PistonTank2D_Def.xml, kd = 1, S = 0.1 m, T = 1.625 s): wave height and period at SWL gauges x = 2, 3 m vs Biesel",
            source: Source::Bundled("PistonTank2D", PISTON_TANK),
            dps_quick: PISTON2D_DPS_QUICK,
            dps_full: PISTON2D_DPS_FULL,
            // Window 3.5-9 s: the wave front (group velocity 1.5 m/s) passes x = 3 m at 2 s and
            // the start-up transient of the piston (no ramp) after about one period; the
            // reflection from the far wall comes back to x = 3 m at (10 + 7) m / 1.5 m/s = 11 s.
            tmax: 9.0,
            tout: 0.02,
            measure: Measure::Waves {
                gauges: &[
                    SwlGauge {
                        x: 2.0,
                        y: 0.0,
                        z0: 0.2,
                        z1: 0.8,
                    },
                    SwlGauge {
                        x: 3.0,
                        y: 0.0,
                        z0: 0.2,
                        z1: 0.8,
                    },
                ],
                window: (3.5, 9.0),
                target: piston_tank_target,
            },
            error_name: "max(|H - H_Biesel| / H_Biesel, |T - T_paddle| / T_paddle)",
            threshold: PISTON2D_THRESHOLD,
            threshold_reason: PISTON2D_THRESHOLD_REASON,
            needs: "moving boundaries (<motion> mvrectsinu)",
            vr_source: Some(Source::Bundled("PistonTankVR2D", PISTON_TANK_VR)),
            // Minutes per run at the finer dps: baseline and first-order KGC (KGC at a moving
            // free surface); kgc2 is compared on the cheaper 2D cases. VR runs the refined
            // tank (its dp is the coarse one, fine = dp/2), alone and with KGC 1 (docs/vr.md
            // §8), under the Lagrangian scheme (§9) and relaxed (§10).
            only_options: &[
                "baseline",
                "kgc1",
                "vr",
                "vr+kgc",
                "vr-lagrangian",
                "vr-relaxed",
            ],
            on_request: false,
        },
        AccuracyCase {
            name: "wavemaker06",
            what: "official 06_Wavemaker (3D piston tank with a beach, first motion segment T = 2 s, S = 0.5 m): wave height and period at an SWL gauge at the toe of the beach (x = 1 m, y = 1 m, depth 0.75 m) vs Biesel",
            source: Source::Shared("dsph_cases/06_Wavemaker/CaseWavemaker_Def.xml"),
            dps_quick: &[],
            dps_full: WAVEMAKER06_DPS_FULL,
            // The first motion segment (0.5 Hz) lasts 5 s; its end reaches x = 1 m at about
            // 5.5 s. The first crest reaches the gauge at 0.8 s (the paddle starts from rest,
            // x(t) = S/2 (1 - cos(pi t))); the window holds two waves.
            tmax: 5.5,
            tout: 0.02,
            measure: Measure::Waves {
                gauges: &[SwlGauge {
                    x: 1.0,
                    y: 1.0,
                    z0: 0.3,
                    z1: 1.4,
                }],
                window: (1.0, 5.5),
                target: wavemaker06_target,
            },
            error_name: "max(|H - H_Biesel| / H_Biesel, |T - T_paddle| / T_paddle)",
            threshold: 0.3,
            threshold_reason: "measured at the gauge: H 38% low at dp 0.15 (5 particles in the depth) and 7% high at dp 0.12, T 8% and 3% short (from the one wave the window holds); no reference gauge output of this case exists in ../shared/reference, so the target is linear theory, which this case strains: H/d = 0.65 and a steepness H/L = 0.1 near the breaking limit, and the beach starts at the gauge and reflects into the short window (Iribarren number about 1: reflection coefficients of 0.1-0.2 change the local height by as much); a paddle that makes no waves is off by 100%",
            needs: "moving boundaries (<motion> mvrectsinu)",
            vr_source: None,
            // 3D: each run costs as much as a whole 2D case; the baseline only (and VR, which
            // rejects moving boundaries at once), so that the full tier fits its budget.
            only_options: &["baseline", "vr"],
            on_request: false,
        },
        AccuracyCase {
            name: "pistonbeach09",
            what: "official 09_WavesPiston (2D piston, 2nd order generation, H = 0.15 m, T = 2 s, d = 0.66 m, 1:10 beach from x = 9 m): wave height and period at SWL gauges x = 3, 4.5 m vs the target",
            source: Source::Shared("dsph_cases/09_WavesPiston/CasePistonBeach_REG_Def.xml"),
            dps_quick: &[],
            dps_full: PISTON09_DPS_FULL,
            // Ramp 1 period (2 s), then the front (group velocity 1.9 m/s) passes x = 4.5 m at
            // 4.3 s; what the beach (x >= 9 m, 1:10, the waves break on it) reflects returns
            // to x = 4.5 m after about 2 s + 13.5 m / 1.9 m/s = 9 s, weakly (a few %).
            tmax: 11.0,
            tout: 0.02,
            measure: Measure::Waves {
                gauges: &[
                    SwlGauge {
                        x: 3.0,
                        y: 0.0,
                        z0: 0.3,
                        z1: 1.0,
                    },
                    SwlGauge {
                        x: 4.5,
                        y: 0.0,
                        z0: 0.3,
                        z1: 1.0,
                    },
                ],
                window: (4.5, 11.0),
                target: piston09_target,
            },
            error_name: "max(|H - H_target| / H_target, |T - T_target| / T_target)",
            threshold: PISTON09_THRESHOLD,
            threshold_reason: PISTON09_THRESHOLD_REASON,
            needs: "wave makers (<special><wavepaddles><piston>)",
            vr_source: None,
            // Minutes per run at the finer dps: the baseline only (and VR, which rejects wave
            // paddles at once), so that the full tier fits its budget.
            only_options: &["baseline", "vr"],
            on_request: false,
        },
        AccuracyCase {
            name: "cavity400",
            what: "lid-driven cavity at Re 400 (xml_cases/LidCavity2D_Def.xml with Visco 0.0025, sliding DBC lid): centreline velocities vs Ghia et al. (1982), averaged over t = 9-10 s",
            source: Source::Template(lid_cavity_re400_xml),
            dps_quick: &[],
            dps_full: CAVITY400_DPS_FULL,
            tmax: CAVITY400_TMAX,
            tout: 0.1,
            measure: CAVITY400_MEASURE,
            error_name: CAVITY_ERROR_NAME,
            threshold: CAVITY400_THRESHOLD,
            threshold_reason: CAVITY400_THRESHOLD_REASON,
            needs: "moving boundaries (<motion> mvrect)",
            vr_source: None,
            only_options: CAVITY_OPTIONS,
            on_request: false,
        },
        AccuracyCase {
            name: "cavity400_mdbc",
            what: "lid-driven cavity at Re 400 with mDBC walls and lid (xml_cases/LidCavity2D_mDBC_Def.xml with Visco 0.0025): centreline velocities vs Ghia et al. (1982), averaged over t = 9-10 s",
            source: Source::Template(lid_cavity_mdbc_re400_xml),
            dps_quick: &[],
            dps_full: CAVITY400_DPS_FULL,
            tmax: CAVITY400_TMAX,
            tout: 0.1,
            measure: CAVITY400_MEASURE,
            error_name: CAVITY_ERROR_NAME,
            threshold: CAVITY400_THRESHOLD,
            threshold_reason: CAVITY400_MDBC_THRESHOLD_REASON,
            needs: "moving boundaries (<motion> mvrect), mDBC (Boundary=2)",
            vr_source: None,
            only_options: CAVITY_OPTIONS,
            on_request: false,
        },
        AccuracyCase {
            name: "cavity400_talk",
            what: "the talk's convergence study: lid-driven cavity at Re 400 at dp 0.01, 0.007, 0.005 to t = 30 s (the lid strip's length), centreline velocities vs Ghia et al. (1982) averaged over t = 28-30 s; hours per run, so only on request (--only cavity400_talk)",
            source: Source::Template(lid_cavity_re400_xml),
            dps_quick: &[],
            dps_full: &[0.01, 0.007, 0.005],
            tmax: 30.0,
            tout: 0.25,
            measure: Measure::Cavity {
                re: 400,
                t_avg: 2.0,
            },
            error_name: CAVITY_ERROR_NAME,
            threshold: CAVITY400_THRESHOLD,
            threshold_reason: CAVITY400_TALK_THRESHOLD_REASON,
            needs: "moving boundaries (<motion> mvrect)",
            vr_source: None,
            only_options: CAVITY_OPTIONS,
            on_request: true,
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every VR definition refines by VR_DPRATIO, and by nothing else (the report's pairing
    /// of a VR run with the uniform run at its finest dp relies on it).
    #[test]
    fn vr_definitions_refine_by_the_registry_ratio() {
        let want = format!(r#"<dpratio v="{VR_DPRATIO}" />"#);
        let mut n = 0;
        for c in accuracy_cases() {
            if let Some(Source::Bundled(name, text)) = c.vr_source {
                assert!(text.contains(&want), "{name}: no {want}");
                assert_eq!(
                    text.matches("<dpratio").count(),
                    text.matches(&want).count(),
                    "{name}: another dpratio"
                );
                n += 1;
            }
        }
        assert!(n >= 3, "{n} VR definitions");
    }

    #[test]
    fn poiseuille_template_scales_the_walls() {
        let x = poiseuille_xml(1e-4);
        assert!(x.contains("<definition dp=\"1e-4\">"), "{x}");
        assert!((piston_tank_target().0 - 0.0981789).abs() < 2e-5);
    }

    #[test]
    fn cavity_template_sets_the_re400_viscosity() {
        for x in [lid_cavity_re400_xml(0.04), lid_cavity_mdbc_re400_xml(0.04)] {
            assert!(x.contains("key=\"Visco\" value=\"0.0025\""), "{x}");
            assert_eq!(x.matches("value=\"0.01\"").count(), 0);
        }
        // Only the talk's study is on request; every other case runs in its tier.
        let cases = accuracy_cases();
        let req: Vec<_> = cases
            .iter()
            .filter(|c| c.on_request)
            .map(|c| c.name)
            .collect();
        assert_eq!(req, ["cavity400_talk"]);
    }
}
