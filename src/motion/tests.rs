//! Every movement type against its closed form (spec §10.2), chains, repeats, finish, flash
//! movements, nesting, files, the per-step update of §10.3, and the errors of bad input.
use super::parse::{MotionModel, parse};
use super::{MotionDriver, xform::Xform};
use crate::case::xml::Document;
use crate::error::Location;
use crate::generator::BlockKind;
use crate::io::solver_case::MkBlockInfo;
use crate::sph::particles::{FIXED, MOVING, Particles};
use std::f64::consts::PI;
use std::path::PathBuf;

fn model(xml: &str) -> crate::error::Result<MotionModel> {
    let d = Document::parse(xml, "m.xml")?;
    parse(&d.root, &[PathBuf::from(env!("CARGO_MANIFEST_DIR"))])
}

fn driver(xml: &str, nobj: u32) -> MotionDriver {
    let m = model(xml).unwrap();
    let blocks: Vec<MkBlockInfo> = (0..nobj)
        .map(|r| MkBlockInfo {
            kind: BlockKind::Moving,
            mk: 10 + r as u16,
            mkrel: r as u16,
            begin: r,
            count: 1,
            refmotion: Some(r),
        })
        .collect();
    MotionDriver::new(
        m,
        vec![],
        &blocks,
        [0, nobj as u64, 0, 0],
        false,
        &Location::default(),
    )
    .unwrap()
}

/// Position at t of the point x0 moved by object 0.
fn at(d: &mut MotionDriver, t: f64, x0: [f64; 3]) -> [f64; 3] {
    d.pose(0, t).apply(x0)
}

fn close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
    (0..3).all(|k| (a[k] - b[k]).abs() <= tol)
}

// Exact closed forms evaluated in f64: 1e-12 m covers rounding of a few chained operations.
const TOL: f64 = 1e-12;

#[test]
fn mvrect_and_wait_repeat() {
    // 1 s forward at 0.5 m/s, 0.5 s wait, 1 s back, repeat (next=1).
    let mut d = driver(
        r#"<motion><objreal ref="0"><begin mov="1" start="0.25"/>
        <mvrect id="1" duration="1" next="2"><vel x="0.5" y="0" z="0.1"/></mvrect>
        <wait id="2" duration="0.5" next="3"/>
        <mvrect id="3" duration="1" next="1"><vel x="-0.5" y="0" z="-0.1"/></mvrect>
        </objreal></motion>"#,
        1,
    );
    let x = |t: f64| -> f64 {
        if t < 0.25 {
            return 0.0;
        }
        let s = (t - 0.25) % 2.5;
        if s < 1.0 {
            0.5 * s
        } else if s < 1.5 {
            0.5
        } else {
            0.5 - 0.5 * (s - 1.5)
        }
    };
    for &t in &[0.0, 0.25, 0.7, 1.25, 1.5, 2.0, 2.74, 3.0, 5.5, 7.9, 12.3] {
        let p = at(&mut d, t, [0.0; 3]);
        assert!(
            close(p, [x(t), 0.0, x(t) / 5.0], 1e-11),
            "t={t}: {p:?} vs {}",
            x(t)
        );
    }
}

#[test]
fn mvrectace_velini_and_carried_velocity() {
    // From velini=1 with a=2 for 1 s (v→3), then a=-1 without velini: continues from v=3.
    let mut d = driver(
        r#"<motion><objreal ref="0"><begin mov="1" start="0"/>
        <mvrectace id="1" duration="1" next="2"><ace x="2" y="0" z="0"/><velini x="1" y="0" z="0"/></mvrectace>
        <mvrectace id="2" duration="2"><ace x="-1" y="0" z="0"/></mvrectace>
        </objreal></motion>"#,
        1,
    );
    let x = |t: f64| -> f64 {
        if t < 1.0 {
            t + t * t
        } else {
            let s = t.min(3.0) - 1.0;
            2.0 + 3.0 * s - 0.5 * s * s
        }
    };
    for &t in &[0.3, 1.0, 1.7, 3.0, 4.0] {
        let p = at(&mut d, t, [0.0; 3]);
        assert!((p[0] - x(t)).abs() < TOL, "t={t}: {} vs {}", p[0], x(t));
    }
}

#[test]
fn mvrot_and_mvrotace_degrees_and_radians() {
    // 90 deg/s about +z through (1,0,0): (2,0,0) → (1 + cos θ, sin θ, 0).
    let mut d = driver(
        r#"<motion><objreal ref="0"><begin mov="1" start="0"/>
        <mvrot id="1" duration="2" next="2"><vel ang="90"/><axisp1 x="1" y="0" z="0"/><axisp2 x="1" y="0" z="1"/></mvrot>
        <mvrotace id="2" duration="1" anglesunits="radians"><ace ang="1"/><velini ang="0.5"/><axisp1 x="1" y="0" z="0"/><axisp2 x="1" y="0" z="1"/></mvrotace>
        </objreal></motion>"#,
        1,
    );
    let th = |t: f64| -> f64 {
        if t < 2.0 {
            0.5 * PI * t
        } else {
            let s = t.min(3.0) - 2.0;
            PI + 0.5 * s + 0.5 * s * s
        }
    };
    for &t in &[0.5, 1.0, 2.0, 2.5, 3.0, 4.0] {
        let p = at(&mut d, t, [2.0, 0.0, 0.0]);
        let a = th(t);
        assert!(close(p, [1.0 + a.cos(), a.sin(), 0.0], TOL), "t={t}: {p:?}");
    }
}

#[test]
fn mvrectsinu_phase_continues_through_a_repeat_as_in_06_wavemaker() {
    // The <motion> of 06_Wavemaker: x oscillates between 0 and 0.5 m, starting at rest.
    let mut d = driver(
        r#"<motion><objreal ref="0"><begin mov="1" start="0" finish="100"/>
        <mvrectsinu id="1" duration="5" next="2" anglesunits="radians"><freq x="0.5" y="0" z="0"/><ampl x="0.25" y="0" z="0"/><phase x="4.71238898" y="0" z="0"/></mvrectsinu>
        <mvrectsinu id="2" duration="10" next="3"><freq x="0.75" y="0" z="0"/><ampl x="0.25" y="0" z="0"/></mvrectsinu>
        <mvrectsinu id="3" duration="10" next="2"><freq x="0.5" y="0" z="0"/><ampl x="0.25" y="0" z="0"/></mvrectsinu>
        </objreal></motion>"#,
        1,
    );
    let ph0 = 4.71238898f64;
    // Closed form: phase accumulates 2π f τ over each movement.
    let x = |t: f64| -> f64 {
        let a = 0.25;
        let t = t.min(100.0);
        let mut ph = ph0;
        let mut x = 0.0;
        let mut t0 = 0.0;
        let segs = [(0.5, 5.0)]
            .into_iter()
            .chain([(0.75, 10.0), (0.5, 10.0)].into_iter().cycle());
        for (f, dur) in segs {
            let s = (t - t0).min(dur);
            let ph1 = ph + 2.0 * PI * f * s;
            x += a * (ph1.sin() - ph.sin());
            if t - t0 <= dur {
                return x;
            }
            ph = ph1;
            t0 += dur;
        }
        unreachable!()
    };
    for &t in &[
        0.0, 1.0, 5.0, 7.3, 15.0, 20.0, 25.0, 31.1, 47.0, 99.9, 120.0,
    ] {
        let p = at(&mut d, t, [0.0; 3]);
        assert!((p[0] - x(t)).abs() < 1e-10, "t={t}: {} vs {}", p[0], x(t));
    }
    // Ends of the movements: 0.5 at t=5, back to 0 at 15 and 25 (φ0 is 3π/2 to 8 digits).
    assert!((at(&mut d, 5.0, [0.0; 3])[0] - 0.5).abs() < 1e-8);
    assert!(at(&mut d, 15.0, [0.0; 3])[0].abs() < 1e-8);
    assert!(at(&mut d, 25.0, [0.0; 3])[0].abs() < 1e-8);
}

#[test]
fn mvrotsinu_with_phase_in_degrees() {
    let mut d = driver(
        r#"<motion><objreal ref="0"><begin mov="1" start="1"/>
        <mvrotsinu id="1" duration="3"><freq v="0.5"/><ampl v="10"/><phase v="30"/><axisp1 x="0" y="-1" z="0"/><axisp2 x="0" y="1" z="0"/></mvrotsinu>
        </objreal></motion>"#,
        1,
    );
    for &t in &[0.5f64, 1.0, 1.6, 2.9, 4.0, 6.0] {
        let s = (t - 1.0).clamp(0.0, 3.0);
        let ph = 30f64.to_radians();
        let th = 10f64.to_radians() * ((ph + PI * s).sin() - ph.sin());
        // Right-handed about +y: (0,0,1) → (sin θ, 0, cos θ).
        let p = at(&mut d, t, [0.0, 0.0, 1.0]);
        assert!(close(p, [th.sin(), 0.0, th.cos()], TOL), "t={t}: {p:?}");
    }
}

#[test]
fn finish_cuts_a_chain_and_a_second_begin_restarts_it() {
    let mut d = driver(
        r#"<motion><objreal ref="0">
        <begin mov="1" start="0" finish="1.5"/><begin mov="1" start="3"/>
        <mvrect id="1" duration="1" next="1"><vel x="1" y="0" z="0"/></mvrect>
        </objreal></motion>"#,
        1,
    );
    for (t, x) in [(1.0, 1.0), (1.5, 1.5), (2.9, 1.5), (3.5, 2.0), (10.0, 8.5)] {
        assert!((at(&mut d, t, [0.0; 3])[0] - x).abs() < TOL, "t={t}");
    }
}

#[test]
fn flash_movement_jumps_at_once() {
    let mut d = driver(
        r#"<motion><objreal ref="0"><begin mov="1" start="0"/>
        <mvrect id="1" duration="1" next="2"><vel x="1" y="0" z="0"/></mvrect>
        <mvrect id="2" duration="-2" next="3"><vel x="0" y="0" z="1"/></mvrect>
        <mvrect id="3" duration="1"><vel x="-1" y="0" z="0"/></mvrect>
        </objreal></motion>"#,
        1,
    );
    assert!(close(at(&mut d, 0.999, [0.0; 3]), [0.999, 0.0, 0.0], TOL));
    assert!(close(at(&mut d, 1.0, [0.0; 3]), [1.0, 0.0, 2.0], TOL));
    assert!(close(at(&mut d, 1.5, [0.0; 3]), [0.5, 0.0, 2.0], TOL));
}

#[test]
fn nested_object_composes_with_its_parent() {
    // Parent obj translates at 1 m/s in x; the child objreal rotates 90°/s about an axis that
    // is carried by the parent.
    let mut d = driver(
        r#"<motion><obj><begin mov="1" start="0"/><mvrect id="1" duration="10"><vel x="1" y="0" z="0"/></mvrect>
        <objreal ref="0"><begin mov="1" start="0"/>
        <mvrot id="1" duration="10"><vel ang="90"/><axisp1 x="0" y="0" z="0"/><axisp2 x="0" y="0" z="1"/></mvrot>
        </objreal></obj></motion>"#,
        1,
    );
    for &t in &[0.5, 1.0, 3.3] {
        let a = 0.5 * PI * t;
        let p = at(&mut d, t, [1.0, 0.0, 0.0]);
        assert!(close(p, [t + a.cos(), a.sin(), 0.0], TOL), "t={t}: {p:?}");
    }
}

#[test]
fn motion_file_is_interpolated_from_its_first_time() {
    let dir = std::env::temp_dir().join(format!("surge_motion_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("m.dat"), "2.0 0.0 5\n2.5 0.1 5\n3.0 0.3 5\n").unwrap();
    let xml = r#"<motion><objreal ref="0"><begin mov="1" start="1"/>
        <mvfile id="1" duration="10"><file name="m.dat" fields="3" fieldtime="0" fieldx="1"/></mvfile>
        </objreal></motion>"#;
    let doc = Document::parse(xml, "m.xml").unwrap();
    let m = parse(&doc.root, std::slice::from_ref(&dir)).unwrap();
    let b = [MkBlockInfo {
        kind: BlockKind::Moving,
        mk: 10,
        mkrel: 0,
        begin: 0,
        count: 1,
        refmotion: Some(0),
    }];
    let mut d =
        MotionDriver::new(m, vec![], &b, [0, 1, 0, 0], false, &Location::default()).unwrap();
    // τ = t − 1 measured from the file's first time 2.0; fieldz absent → 0.
    for (t, x) in [
        (0.5, 0.0),
        (1.25, 0.05),
        (1.75, 0.2),
        (2.0, 0.3),
        (9.0, 0.3),
    ] {
        let p = at(&mut d, t, [0.0; 3]);
        assert!((p[0] - x).abs() < TOL && p[2] == 0.0, "t={t}: {p:?}");
    }
    // Missing and malformed files are errors naming the file (and its line).
    let e = parse(
        &Document::parse(&xml.replace("m.dat", "nofile.dat"), "m.xml")
            .unwrap()
            .root,
        std::slice::from_ref(&dir),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("nofile.dat") && e.contains("not found") && e.contains("m.xml:2"),
        "{e}"
    );
    std::fs::write(dir.join("m.dat"), "2.0 0.0 5\n2.5 abc 5\n").unwrap();
    let e = parse(&doc.root, std::slice::from_ref(&dir))
        .unwrap_err()
        .to_string();
    assert!(e.contains("m.dat") && e.contains("line 2"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The per-step update (§10.3): positions from the exact poses at t and t+dt, velocity
/// Δx/dt, also for a step that covers the change from one movement to the next.
#[test]
fn step_update_is_exact_across_movement_boundaries() {
    let mut p = Particles {
        idp: vec![0, 1],
        kind: vec![FIXED, MOVING],
        pos: vec![[9.0; 3], [0.0; 3]],
        vel: vec![[0.0; 3]; 2],
        rhop: vec![1000.0; 2],
        npb: 2,
        ..Particles::default()
    };
    // idp 0 is fixed, idp 1 moves: counts = [1 fixed, 1 moving].
    let model = model(
        r#"<motion><objreal ref="0"><begin mov="1" start="0"/>
        <mvrect id="1" duration="1" next="2"><vel x="1" y="0" z="0"/></mvrect>
        <mvrectace id="2" duration="5"><ace x="2" y="0" z="0"/></mvrectace>
        </objreal></motion>"#,
    )
    .unwrap();
    let b = [
        MkBlockInfo {
            kind: BlockKind::Fixed,
            mk: 0,
            mkrel: 0,
            begin: 0,
            count: 1,
            refmotion: None,
        },
        MkBlockInfo {
            kind: BlockKind::Moving,
            mk: 11,
            mkrel: 1,
            begin: 1,
            count: 1,
            refmotion: Some(0),
        },
    ];
    let mut d =
        MotionDriver::new(model, vec![], &b, [1, 1, 0, 0], false, &Location::default()).unwrap();
    let x = |t: f64| {
        if t < 1.0 {
            t
        } else {
            1.0 + (t - 1.0) + (t - 1.0) * (t - 1.0)
        }
    };
    let mut t = 0.0;
    for dt in [0.3, 0.3, 0.3, 0.3, 0.05, 0.7] {
        d.apply(&mut p, t, dt);
        t += dt;
        assert!((p.pos[1][0] - x(t)).abs() < TOL, "t={t}");
        let v = (x(t) - x(t - dt)) / dt;
        assert!(
            ((p.vel[1][0] as f64) - v).abs() < 1e-6 * v.abs().max(1.0),
            "t={t}"
        );
        assert_eq!(p.pos[0], [9.0; 3], "fixed particles are not moved");
    }
    // The step [0.9, 1.2] crossed the change of movement at t = 1.
}

#[test]
fn bad_motion_input_is_an_error_with_its_line() {
    let e = |xml: &str| model(xml).unwrap_err().to_string();
    let s = e(r#"<motion><objreal ref="0">
        <begin mov="1" start="0"/><begin mov="1" start="2"/>
        <mvrect id="1" duration="3"><vel x="1" y="0" z="0"/></mvrect></objreal></motion>"#);
    assert!(
        s.contains("overlapping motion intervals") && s.contains("m.xml:2"),
        "{s}"
    );
    // A looping chain without finish is active for ever.
    let s = e(
        r#"<motion><objreal ref="0"><begin mov="1" start="0"/><begin mov="1" start="50"/>
        <mvrect id="1" duration="1" next="1"><vel x="1" y="0" z="0"/></mvrect></objreal></motion>"#,
    );
    assert!(s.contains("overlapping"), "{s}");
    let s = e(r#"<motion><objreal ref="0"><begin mov="1" start="0"/>
        <mvrect id="1" duration="1" next="7"><vel x="1" y="0" z="0"/></mvrect></objreal></motion>"#);
    assert!(s.contains("no movement with id 7"), "{s}");
    let s = e(
        r#"<motion><objreal ref="0"><begin mov="3" start="0"/><wait id="1" duration="1"/></objreal></motion>"#,
    );
    assert!(s.contains("no movement with id 3"), "{s}");
    let s = e(
        r#"<motion><objreal ref="0"><begin mov="1" start="0"/><mvrect id="1" duration="1"/></objreal></motion>"#,
    );
    assert!(s.contains("<vel>"), "{s}");
    let s = e(
        r#"<motion><objreal ref="0"><begin mov="1" start="0"/><mvrotfile id="1" duration="1"/></objreal></motion>"#,
    );
    assert!(
        s.contains("mvrotfile") && s.contains("not supported"),
        "{s}"
    );
    let s = e(r#"<motion><objreal ref="0"><begin mov="1" start="0"/>
        <wait id="1" duration="-1" next="2"/><wait id="2" duration="0" next="1"/></objreal></motion>"#);
    assert!(s.contains("loops"), "{s}");
    let s = e(
        r#"<motion><objreal ref="0"><mvrectsinu id="1" duration="1" anglesunits="grads"><freq x="1" y="0" z="0"/><ampl x="1" y="0" z="0"/></mvrectsinu></objreal></motion>"#,
    );
    assert!(s.contains("anglesunits"), "{s}");
    // A motion object for a moving block that does not exist in <motion>.
    let m = model(r#"<motion><objreal ref="0"><mvnull id="1"/></objreal></motion>"#).unwrap();
    let b = [MkBlockInfo {
        kind: BlockKind::Moving,
        mk: 11,
        mkrel: 1,
        begin: 0,
        count: 1,
        refmotion: Some(1),
    }];
    let s = MotionDriver::new(m, vec![], &b, [0, 1, 0, 0], false, &Location::default())
        .unwrap_err()
        .to_string();
    assert!(s.contains("objreal ref=\"1\""), "{s}");
}

#[test]
fn xform_identity_when_nothing_moves() {
    let mut d = driver(
        r#"<motion><objreal ref="0"><begin mov="1" start="0"/><mvnull id="1"/></objreal></motion>"#,
        1,
    );
    assert_eq!(d.pose(0, 3.0), Xform::IDENTITY);
}

/// mDBC ghost vectors turn with a rotating body and stay with a translating one
/// (`MotionDriver::rotate_normals`), step by step.
#[test]
fn normals_turn_with_the_rotation_of_each_step() {
    // Object 0 rotates at 90 deg/s about +z through (1, 0, 0); object 1 translates.
    let model = model(
        r#"<motion><objreal ref="0"><begin mov="1" start="0"/>
        <mvrot id="1" duration="10"><vel ang="90"/><axisp1 x="1" y="0" z="0"/><axisp2 x="1" y="0" z="1"/></mvrot>
        </objreal><objreal ref="1"><begin mov="1" start="0"/>
        <mvrect id="1" duration="10"><vel x="1" y="0" z="0"/></mvrect></objreal></motion>"#,
    )
    .unwrap();
    let b: Vec<MkBlockInfo> = (0..2)
        .map(|r| MkBlockInfo {
            kind: BlockKind::Moving,
            mk: 10 + r as u16,
            mkrel: r as u16,
            begin: r,
            count: 1,
            refmotion: Some(r),
        })
        .collect();
    let mut d =
        MotionDriver::new(model, vec![], &b, [0, 2, 0, 0], false, &Location::default()).unwrap();
    let mut p = Particles {
        idp: vec![1, 0],
        kind: vec![MOVING, MOVING],
        pos: vec![[0.0; 3], [2.0, 0.0, 0.0]],
        vel: vec![[0.0; 3]; 2],
        rhop: vec![1000.0; 2],
        npb: 2,
        ..Particles::default()
    };
    // By Idp: particle 0 (rotating) points along +x, particle 1 (translating) along −z.
    let mut nor = vec![[0.01f32, 0.0, 0.0], [0.0, 0.0, -0.01]];
    let mut t = 0.0;
    for dt in [0.25, 0.5, 0.25] {
        d.apply(&mut p, t, dt);
        d.rotate_normals(&p, &mut nor);
        t += dt;
    }
    // After 1 s the rotation is 90°: +x becomes +y; f32 rounding of three steps.
    let n0 = nor[0];
    assert!(
        (n0[0]).abs() < 1e-8 && (n0[1] - 0.01).abs() < 1e-8 && n0[2] == 0.0,
        "{n0:?}"
    );
    assert_eq!(nor[1], [0.0, 0.0, -0.01], "a translation keeps the normal");
}
