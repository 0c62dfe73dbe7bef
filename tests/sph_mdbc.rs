//! mDBC walls (`Boundary=2`, SlipMode 1; src/sph/mdbc.rs) on still water: the basin of
//! xml_cases/StillWater2D_mDBC_Def.xml (30 m x 15 m of water, dp 0.5 m here: 60 x 30 fluid
//! particles). Measured as tests/sph_hydrostatic.rs measures the DBC basin (pressure averaged
//! over t = 2-6 s at fifteen probes), plus what mDBC changes: the wall particles take the
//! fluid's hydrostatic pressure extrapolated to their own depth, and the fluid stays against
//! the wall surface (DBC keeps it about one dp further off).
mod common;

use common::{path_str as s, surge_fails, surge_ok};
use std::path::Path;
use surge::case::{CaseDef, LoadOptions};
use surge::compat::measures::{HydroParams, PressureAverage};
use surge::generator::generate;
use surge::io::bi4;
use surge::io::solver_case::{load_case, read_part_extra_normals};
use surge::post::part::read_snapshot;
use surge::sph::config::{RunConfig, StepAlgorithm};
use surge::sph::sim::Physical;
use surge::sph::sim::mdbc::ghost_vectors;
use surge::sph::{build, setup};

/// The probe constants of compat's hydrostatic measure for a basin of `depth` (γ = 7,
/// ρ0 = 1000, g = 9.81, as the cases here).
fn hydro_params(phys: &Physical, two_d: bool, depth: f64) -> HydroParams {
    HydroParams {
        h: phys.h,
        two_d,
        massfluid: phys.massfluid as f64,
        b: phys.b as f64,
        gamma: 7.0,
        rho0: 1000.0,
        g: 9.81,
        depth,
    }
}

/// What one still-water run measured.
struct StillWater {
    /// Worst probe pressure error, relative to ρ0 g H.
    worst: f64,
    /// Mean pressure error of the floor's first wall layer (z = −dp/2, 5 ≤ x ≤ 25 m),
    /// relative to ρ0 g H, over the samples.
    wall: f64,
    /// Lowest fluid z over the samples (5 ≤ x ≤ 25 m).
    zmin: f64,
    /// Largest rms fluid speed over the samples.
    vrms_max: f64,
}

fn still_water(step: Option<StepAlgorithm>) -> StillWater {
    let def = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("xml_cases/StillWater2D_mDBC_Def.xml");
    let dp = 0.5;
    let case = CaseDef::load(&def, &LoadOptions { dp: Some(dp) }).unwrap();
    let g = generate(&case).unwrap();
    let phys = setup::physical(&g);
    let cfg = RunConfig::from_parameters(&case.parameters, g.constants.cflnumber).unwrap();
    let mut cfg = cfg;
    assert!(cfg.mdbc, "Boundary=2 selects mDBC");
    if let Some(st) = step {
        cfg.step = st;
    }
    let map = setup::default_map(&g, phys.h, &case.parameters.simulation_domain, cfg.periodic);
    let p0 = setup::particles(&g);
    let nfluid0 = p0.nfluid();
    assert_eq!(nfluid0, 60 * 30, "fluid x, z = dp/2 ... off the walls");
    let nor = g.bound_nor.as_ref().expect("<normals> gives BoundNor");
    // The first wall layer (dp/2 outside the surface) has normals of length dp/2.
    let floor = (0..p0.npb)
        .filter(|&b| (p0.pos[b][2] + 0.5 * dp).abs() < 1e-9 && (5.0..=25.0).contains(&p0.pos[b][0]))
        .collect::<Vec<_>>();
    assert!(!floor.is_empty());
    for &b in &floor {
        assert!(
            (nor[b][2] - 0.25).abs() < 1e-6 && nor[b][0] == 0.0,
            "{:?}",
            nor[b]
        );
    }
    let mut sim = build(cfg, phys, p0, map, 0.0).unwrap();
    sim.set_mdbc(ghost_vectors(nor)).unwrap();
    let (rho0, gz, depth) = (1000.0f64, 9.81f64, 15.0f64);
    let hp = hydro_params(&phys, true, depth);
    let pressure = |r: f32| phys.b as f64 * ((r as f64 / rho0).powi(7) - 1.0);
    let mut avg = PressureAverage::new(&[7.5, 15.0, 22.5], &[2.0, 5.0, 8.0, 11.0, 14.0]);
    let (mut wall_sum, mut wall_n) = (0.0f64, 0usize);
    let mut vrms_max = 0.0f64;
    let mut zmin = f64::INFINITY;
    let mut t = 2.0;
    while t <= 6.0 + 1e-9 {
        while sim.time() < t {
            sim.advance().unwrap();
        }
        let p = sim.particles();
        assert_eq!(p.nfluid(), nfluid0, "no fluid particle may be lost");
        avg.add(&p.pos[p.npb..], &p.rhop[p.npb..], &hp);
        // The floor's first layer (fixed particles: the same positions, re-sorted).
        for b in 0..p.npb {
            let q = p.pos[b];
            if (q[2] + 0.5 * dp).abs() < 1e-9 && (5.0..=25.0).contains(&q[0]) {
                wall_sum += pressure(p.rhop[b]) - rho0 * gz * (depth - q[2]);
                wall_n += 1;
            }
        }
        let v2: f64 = (p.npb..p.len())
            .map(|i| (p.vel[i][0] as f64).powi(2) + (p.vel[i][2] as f64).powi(2))
            .sum();
        vrms_max = vrms_max.max((v2 / nfluid0 as f64).sqrt());
        for i in p.npb..p.len() {
            if (5.0..=25.0).contains(&p.pos[i][0]) {
                zmin = zmin.min(p.pos[i][2]);
            }
        }
        t += 0.05;
    }
    for (q, mean, exact, err) in avg.table(&hp) {
        eprintln!(
            "x={} z={}: p {mean:.0} Pa, rho0 g (H-z) {exact:.0} Pa, error {err:.4}",
            q[0], q[2]
        );
    }
    let worst = avg.worst(&hp);
    let wall = wall_sum / wall_n as f64 / (rho0 * gz * depth);
    eprintln!(
        "worst {worst:.4} of rho0 g H; floor layer mean p error {wall:.4} of rho0 g H; \
         lowest fluid z {zmin:.3} m (dp/2 = {}); largest rms speed {vrms_max:.4} m/s",
        0.5 * dp
    );
    StillWater {
        worst,
        wall,
        zmin,
        vrms_max,
    }
}

#[test]
fn still_water_with_mdbc_walls_is_hydrostatic() {
    let (gz, depth, dp) = (9.81f64, 15.0f64, 0.5);
    for (name, step) in [
        ("symplectic", None),
        ("verlet", Some(StepAlgorithm::Verlet { steps: 40 })),
    ] {
        eprintln!("{name}:");
        let r = still_water(step);
        // Measured (Symplectic, the case's): worst 0.0218 of rho0 g H, all probes high by
        // 0.1-2.2% growing with depth; DBC on the same basin measures 0.0283
        // (tests/sph_hydrostatic.rs, whose bound is 0.04). The bound 0.03 keeps mDBC at least
        // as accurate as DBC while leaving room for rounding-level changes of the transient.
        assert!(
            r.worst < 0.03,
            "{name}: pressure error {:.4} of rho0 g H",
            r.worst
        );
        // Measured +0.0287 with both integrators: the wall layer's pressure is the fluid's,
        // extrapolated linearly from its ghost node (z = +dp/2) to its own depth, so it
        // carries the fluid's excess (2.2% at z = 2 m). The bound is the probes' bound of the
        // DBC basin; a wall whose density did not follow the fluid (ρ0, what a node without
        // fluid gets) would be −100% off.
        assert!(
            r.wall.abs() < 0.04,
            "{name}: floor pressure error {:.4}",
            r.wall
        );
        // mDBC holds the fluid at its initial dp/2 from the wall surface (measured 0.250 m);
        // DBC keeps the first fluid row about one dp further off. 0.4 dp allows the lowest
        // particle a 0.1 dp excursion.
        assert!(
            r.zmin > 0.4 * dp,
            "{name}: fluid at z = {} near the floor",
            r.zmin
        );
        // Spurious currents below 5% of sqrt(g H), as the DBC test (measured 0.031 m/s).
        assert!(
            r.vrms_max < 0.05 * (gz * depth).sqrt(),
            "{name}: spurious rms speed {}",
            r.vrms_max
        );
    }
}

/// The front of the dam break in a PART: the largest x of the fluid in the bottom layer
/// (z < 0.15 m), and the fluid count.
fn front(part: &Path, nbound: u64) -> (f64, usize) {
    let snap = read_snapshot(part).unwrap();
    let (idp, pos) = (&snap.arrays.idp, &snap.arrays.pos);
    let fluid: Vec<&[f64; 3]> = idp
        .iter()
        .zip(pos)
        .filter(|(id, _)| **id as u64 >= nbound)
        .map(|(_, p)| p)
        .collect();
    let x = fluid
        .iter()
        .filter(|p| p[2] < 0.15)
        .map(|p| p[0])
        .fold(f64::NEG_INFINITY, f64::max);
    (x, fluid.len())
}

/// The official mDBC example of the package, the dam break of
/// ../shared/dsph_cases/vresolution/01_DamBreak2D (Boundary=2, SlipMode=1, GenCase normals
/// from its shape file) without its `<vres>` (with it: tests/vr_dambreak.rs), runs
/// unchanged: `surge run` takes Boundary=2 from the XML (dp 0.025 m, to t = 0.6 s). Its front
/// against the experiment of the same column, and against the same run with `-dbc`.
#[test]
fn official_mdbc_dambreak_runs_unchanged() {
    let tmp = tempfile::tempdir().unwrap();
    let name = "CaseDambreak2DVRes";
    let def = common::shared().join(format!(
        "dsph_cases/vresolution/01_DamBreak2D/{name}_Def.xml"
    ));
    let xml = std::fs::read_to_string(&def)
        .unwrap()
        .replace("<vres active=\"true\">", "<vres active=\"false\">");
    let udef = tmp.path().join(format!("{name}_Def.xml"));
    std::fs::write(&udef, xml).unwrap();
    let case = tmp.path().join("case").join(name);
    surge_ok(&["gencase", s(&udef), s(&case), "-dp:0.025"]);
    let mut fronts = Vec::new();
    for (label, extra) in [("mdbc", None), ("dbc", Some("-dbc"))] {
        let out = tmp.path().join(label);
        let mut a = vec!["run", s(&case), s(&out), "-tmax:0.6", "-tout:0.1"];
        a.extend(extra);
        surge_ok(&a);
        let runout = std::fs::read_to_string(out.join("Run.out")).unwrap();
        let want = if extra.is_none() {
            "Boundary=\"mDBC\""
        } else {
            "Boundary=\"DBC\""
        };
        assert!(runout.contains(want), "{label}: {runout}");
        let head = bi4::read_file(&out.join("data/Part_Head.ibi4"), None).unwrap();
        let nbound = head.get_u64("CaseNp").unwrap() - head.get_u64("CaseNfluid").unwrap();
        let nfluid = head.get_u64("CaseNfluid").unwrap() as usize;
        let f: Vec<(f64, usize)> = (0..=6)
            .map(|k| front(&out.join(format!("data/Part_{k:04}.bi4")), nbound))
            .collect();
        assert!(
            f.iter().all(|&(_, n)| n == nfluid),
            "{label}: fluid lost {f:?}"
        );
        fronts.push(f);
    }
    // The experiment (Martin & Moyce 1952 scaled to this 1 m x 2 m column, the tip table of
    // 01_DamBreak), interpolated at the PART times 0.1 ... 0.6 s.
    let exp = std::fs::read_to_string(
        common::shared().join("validation/dualsphysics_dambreak2d_tip_position.csv"),
    )
    .unwrap();
    let table: Vec<(f64, f64)> = exp
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('t'))
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (v[0], v[1])
        })
        .collect();
    let at = |t: f64| {
        let k = table.windows(2).position(|w| w[1].0 >= t).unwrap();
        let ((t0, x0), (t1, x1)) = (table[k], table[k + 1]);
        x0 + (x1 - x0) * (t - t0) / (t1 - t0)
    };
    let mut sq = [0.0f64; 2];
    for (k, (fm, fd)) in fronts[0].iter().zip(&fronts[1]).enumerate().skip(1) {
        let t = k as f64 * 0.1;
        let (m, d, e) = (fm.0, fd.0, at(t));
        eprintln!("t={t:.1}: front mDBC {m:.3} m, DBC {d:.3} m, experiment {e:.3} m");
        sq[0] += (m - e).powi(2);
        sq[1] += (d - e).powi(2);
    }
    let rms = sq.map(|v| (v / 6.0).sqrt());
    eprintln!("rms front error: mDBC {:.3} m, DBC {:.3} m", rms[0], rms[1]);
    // Both fronts run ahead of the experiment (as DualSPHysics's at dp 0.01, 0.229 L rms to
    // 0.7 s, ../shared/reference/dsph_runs/README.md); mDBC less, as the fluid next to the floor
    // feels the wall's no-slip at dp/2 rather than sliding on DBC's gap. The ordering is the
    // check; the bound 0.25 m is DualSPHysics's own error at dp 0.01 with a margin.
    assert!(
        rms[0] < rms[1],
        "mDBC rms {:.3} vs DBC {:.3}",
        rms[0],
        rms[1]
    );
    assert!(rms[0] < 0.25, "mDBC rms front error {:.3} m", rms[0]);
}

/// What surge's mDBC does not have stops with an error naming it.
#[test]
fn unsupported_mdbc_settings_fail_naming_them() {
    let tmp = tempfile::tempdir().unwrap();
    let def = Path::new(env!("CARGO_MANIFEST_DIR")).join("xml_cases/StillWater2D_mDBC_Def.xml");
    let case = tmp.path().join("case/SW");
    surge_ok(&["gencase", s(&def), s(&case), "-dp:1"]);
    let out = tmp.path().join("out");
    surge_fails(
        &["run", s(&case), s(&out), "-mdbc_noslip"],
        &["-mdbc_noslip", "SlipMode"],
    );
    surge_fails(
        &["run", s(&case), s(&out), "-mdbc", "-dbc"],
        &["-dbc", "-mdbc"],
    );
    surge_fails(
        &["run", s(&case), s(&out), "-ddt:1", "-tmax:0.01"],
        &["DensityDT=1", "mDBC"],
    );
    // SlipMode 2 in the case XML.
    let xml = case.with_extension("xml");
    let text = std::fs::read_to_string(&xml).unwrap();
    let slip2 = text.replace(
        "key=\"SlipMode\" value=\"1\"",
        "key=\"SlipMode\" value=\"2\"",
    );
    assert_ne!(slip2, text);
    std::fs::write(&xml, &slip2).unwrap();
    surge_fails(
        &["run", s(&case), s(&out), "-tmax:0.01"],
        &["SlipMode=2", "no-slip"],
    );
    std::fs::write(&xml, &text).unwrap();
    // -mdbc on a case generated without <normals>.
    let plain = Path::new(env!("CARGO_MANIFEST_DIR")).join("xml_cases/StillWater2D_Def.xml");
    let pcase = tmp.path().join("plain/SW");
    surge_ok(&["gencase", s(&plain), s(&pcase), "-dp:1"]);
    surge_fails(
        &["run", s(&pcase), s(&out), "-mdbc", "-tmax:0.01"],
        &["SW.bi4", "normal vectors", "mDBC"],
    );
}

/// The positions of a Part file by Idp.
fn part_positions(part: &Path) -> Vec<[f64; 3]> {
    let a = read_snapshot(part).unwrap().arrays;
    let mut out = vec![[0.0; 3]; a.idp.len()];
    for (id, q) in a.idp.iter().zip(a.pos) {
        out[*id as usize] = q;
    }
    out
}

/// `-svextraparts` (SaveExtraParts) writes `PartExtra_XXXX.bi4` with the ghost vectors at the
/// PARTs it selects, those Part files keep positions in double, and `-partbegin` restarts an
/// mDBC run from them (src/io/part_extra.rs, docs/mdbc.md §2).
#[test]
fn mdbc_run_restarts_from_its_extra_parts() {
    let tmp = tempfile::tempdir().unwrap();
    let def = Path::new(env!("CARGO_MANIFEST_DIR")).join("xml_cases/StillWater2D_mDBC_Def.xml");
    let case = tmp.path().join("case/SW");
    surge_ok(&["gencase", s(&def), s(&case), "-dp:1"]);
    let out = tmp.path().join("out");
    let log = surge_ok(&[
        "run",
        s(&case),
        s(&out),
        "-tmax:0.4",
        "-tout:0.1",
        "-svextraparts:2",
    ]);
    let data = out.join("data");
    for k in 0..=4u32 {
        let f = data.join(format!("PartExtra_{k:04}.bi4"));
        assert_eq!(f.is_file(), k == 2 || k == 4, "PartExtra_{k:04}: {log}");
    }
    let runout = std::fs::read_to_string(out.join("Run.out")).unwrap();
    assert!(runout.contains("SvExtraParts=\"2\""), "{runout}");
    // The selected PARTs keep positions in double (a restart point), the others single.
    let single = |k: u32| {
        read_snapshot(&data.join(format!("Part_{k:04}.bi4")))
            .unwrap()
            .arrays
            .single
    };
    assert!(!single(2) && single(1));
    // The ghost vectors are GenCase's normals doubled (fixed walls: unchanged through the run).
    let lc = load_case(&case).unwrap();
    let ghosts = read_part_extra_normals(&data, 2, lc.counts).unwrap();
    let nor = lc.bound_nor.clone().unwrap();
    assert_eq!(ghosts.len(), nor.len());
    assert!(
        ghosts
            .iter()
            .zip(&nor)
            .all(|(g, n)| *g == n.map(|x| 2.0 * x))
    );
    // Restart from PART 2: it runs with mDBC and follows the uninterrupted run.
    let out2 = tmp.path().join("restart");
    surge_ok(&[
        "run",
        s(&case),
        s(&out2),
        "-partbegin:2",
        s(&data),
        "-tmax:0.4",
        "-tout:0.1",
        "-svextraparts:2",
    ]);
    let runout2 = std::fs::read_to_string(out2.join("Run.out")).unwrap();
    assert!(runout2.contains("Boundary=\"mDBC\""), "{runout2}");
    let (a, b) = (
        part_positions(&data.join("Part_0004.bi4")),
        part_positions(&out2.join("data/Part_0004.bi4")),
    );
    let worst = a
        .iter()
        .zip(&b)
        .flat_map(|(p, q)| (0..3).map(move |k| (p[k] - q[k]).abs()))
        .fold(0.0f64, f64::max);
    eprintln!("restart vs uninterrupted at PART 4: largest position difference {worst:e} m");
    // Measured 6.1e-9 m: the state at PART 2 is complete (positions in double, the ghost
    // vectors from PartExtra), and only the order of the sums differs (the loaded particles
    // are re-sorted by cell from Idp order), i.e. f32 rounding. The same restart with `-dbc`
    // walls is 0.026 m off by PART 4, so 1e-6 m tells a faithful restart from a wrong one.
    assert!(worst < 1e-6, "restart differs by {worst} m");
    // Without the PartExtra file the restart stops, naming it.
    std::fs::remove_file(data.join("PartExtra_0002.bi4")).unwrap();
    surge_fails(
        &[
            "run",
            s(&case),
            s(&tmp.path().join("r2")),
            "-partbegin:2",
            s(&data),
            "-tmax:0.4",
        ],
        &["PartExtra_0002.bi4", "SaveExtraParts"],
    );
}

/// A 3D basin with mDBC walls (the 4x4 extrapolation, normals on five wall planes): 2 m x 1 m
/// of water 1 m deep, dp 0.1 m (2,000 fluid particles, three wall layers).
const STILL_WATER_3D: &str = r##"<?xml version="1.0" encoding="UTF-8" ?>
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="-9.81" />
            <rhop0 value="1000" />
            <rhopgradient value="2" />
            <hswl value="0" auto="true" />
            <gamma value="7" />
            <speedsystem value="0" auto="true" />
            <coefsound value="10" />
            <speedsound value="0" auto="true" />
            <coefh value="1.0" />
            <cflnumber value="0.2" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="9" />
        <geometry>
            <definition dp="0.1">
                <pointref x="#Dp/2" y="#Dp/2" z="#Dp/2" />
                <pointmin x="-1" y="-1.5" z="-1" />
                <pointmax x="3" y="1.5" z="2" />
            </definition>
            <commands>
                <list name="GeometryForNormals">
                    <setactive drawpoints="0" drawshapes="1" />
                    <setshapemode>actual | bound</setshapemode>
                    <setnormalinvert invert="true" />
                    <setmkbound mk="0" />
                    <drawbox>
                        <boxfill>bottom | left | right | front | back</boxfill>
                        <point x="0" y="-0.5" z="0" />
                        <size x="2" y="1" z="1.2" />
                    </drawbox>
                    <shapeout file="hdp" />
                    <resetdraw />
                </list>
                <mainlist>
                    <runlist name="GeometryForNormals" />
                    <setdrawmode mode="full" />
                    <setmkfluid mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0" y="-0.5" z="0" />
                        <size x="2" y="1" z="#1-Dp/2" />
                    </drawbox>
                    <setmkbound mk="0" />
                    <drawbox>
                        <boxfill>bottom | left | right | front | back</boxfill>
                        <point x="0" y="-0.5" z="0" />
                        <size x="2" y="1" z="1.2" />
                        <layers vdp="0.5,1.5,2.5" />
                    </drawbox>
                </mainlist>
            </commands>
        </geometry>
        <normals active="true">
            <norgeometry>
                <geometryfile file="[CaseName]_hdp_Actual.vtk" />
                <distanceh v="4.0" />
            </norgeometry>
        </normals>
    </casedef>
    <execution>
        <parameters>
            <parameter key="Boundary" value="2" />
            <parameter key="SlipMode" value="1" />
            <parameter key="StepAlgorithm" value="2" />
            <parameter key="Kernel" value="2" />
            <parameter key="ViscoTreatment" value="1" />
            <parameter key="Visco" value="0.05" />
            <parameter key="ViscoBoundFactor" value="1" />
            <parameter key="DensityDT" value="2" />
            <parameter key="DensityDTvalue" value="0.1" />
            <parameter key="TimeMax" value="2" />
            <parameter key="TimeOut" value="0.25" />
            <simulationdomain>
                <posmin x="default" y="default" z="default" />
                <posmax x="default" y="default" z="default + 20%" />
            </simulationdomain>
        </parameters>
    </execution>
</case>
"##;

/// The 3D path of mDBC end to end: GenCase's normals of a 3D tank (floor, four walls), the
/// ghost vectors and the 4x4 system, on still water; pressure averaged over t = 0.5-1.5 s at
/// probes on the mid-plane y = 0 (the acoustic period 4H/c0 is 0.13 s).
#[test]
fn still_water_3d_with_mdbc_walls_is_hydrostatic() {
    let tmp = tempfile::tempdir().unwrap();
    let def = tmp.path().join("SW3_Def.xml");
    std::fs::write(&def, STILL_WATER_3D).unwrap();
    let case = CaseDef::load(&def, &LoadOptions { dp: None }).unwrap();
    let g = generate(&case).unwrap();
    let phys = setup::physical(&g);
    let cfg = RunConfig::from_parameters(&case.parameters, g.constants.cflnumber).unwrap();
    assert!(cfg.mdbc);
    let map = setup::default_map(&g, phys.h, &case.parameters.simulation_domain, cfg.periodic);
    let p0 = setup::particles(&g);
    let nfluid0 = p0.nfluid();
    assert_eq!(nfluid0, 20 * 10 * 10);
    let nor = g.bound_nor.as_ref().unwrap();
    // The first layer of the floor and of the side wall y = −0.5 point to their planes.
    let (mut nfloor, mut nside) = (0, 0);
    for (q, n) in p0.pos[..p0.npb].iter().zip(nor) {
        let inner = (0.3..1.7).contains(&q[0]);
        if inner && (q[2] + 0.05).abs() < 1e-9 && q[1].abs() < 0.3 {
            assert!((n[2] - 0.05).abs() < 1e-6 && n[0] == 0.0 && n[1] == 0.0);
            nfloor += 1;
        }
        if inner && (q[1] + 0.55).abs() < 1e-9 && (0.3..0.7).contains(&q[2]) {
            assert!((n[1] - 0.05).abs() < 1e-6 && n[0] == 0.0 && n[2] == 0.0);
            nside += 1;
        }
    }
    assert!(nfloor > 0 && nside > 0);
    let mut sim = build(cfg, phys, p0, map, 0.0).unwrap();
    sim.set_mdbc(ghost_vectors(nor)).unwrap();
    let depth = 1.0f64;
    let hp = hydro_params(&phys, false, depth);
    let mut avg = PressureAverage::new(&[0.5, 1.0, 1.5], &[0.2, 0.5, 0.8]);
    let mut zmin = f64::INFINITY;
    let mut t = 0.5;
    while t <= 1.5 + 1e-9 {
        while sim.time() < t {
            sim.advance().unwrap();
        }
        let p = sim.particles();
        assert_eq!(p.nfluid(), nfluid0, "no fluid particle may be lost");
        avg.add(&p.pos[p.npb..], &p.rhop[p.npb..], &hp);
        zmin = (p.npb..p.len()).map(|i| p.pos[i][2]).fold(zmin, f64::min);
        t += 0.02;
    }
    for (q, mean, exact, err) in avg.table(&hp) {
        eprintln!("{q:?}: p {mean:.0} Pa, rho0 g (H-z) {exact:.0} Pa, error {err:.4}");
    }
    let worst = avg.worst(&hp);
    eprintln!("worst {worst:.4} of rho0 g H; lowest fluid z {zmin:.4} m");
    // Measured 0.0217 (the 2D basin: 0.0218), all probes high as in 2D. 0.04 is the DBC
    // basin's bound: a wrong 3D system (e.g. the y column or row missing, the wall
    // particles' density not following the fluid) moves the floor pressure by far more.
    assert!(worst < 0.04, "3D pressure error {worst:.4} of rho0 g H");
    // The fluid starts dp/2 = 0.05 m above the floor's surface and stays there (measured
    // 0.0488 m): 0.04 m (0.4 dp) leaves 0.1 dp for the start-up settling, and a wall whose
    // extrapolated density does not hold the fluid lets it reach the surface (z = 0).
    assert!(zmin > 0.04, "fluid at z = {zmin} near the floor");
}
