//! surge's Eulerian variable-resolution generation (src/vr, docs/vr.md §4) on the refined still
//! water basin xml_cases/StillWaterVR2D_Def.xml at dp 0.5 m (fine 0.25 m right of x = 20 m,
//! transition band 18.59 < x < 20): the coarse and the fine regions are GenCase's lattices of
//! their spacing, every particle carries m(x) and h(x) of the map, and the distribution matches
//! the masses (summation density ≈ rho0) across the change of resolution.
use surge::case::{CaseDef, LoadOptions};
use surge::generator::BlockKind;
use surge::sph::kernel::{Kernel, Wendland};
use surge::vr::generate::generate_eulerian;

fn case() -> CaseDef {
    let def =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("xml_cases/StillWaterVR2D_Def.xml");
    CaseDef::load(&def, &LoadOptions { dp: Some(0.5) }).unwrap()
}

fn on_lattice(x: f64, dp: f64) -> bool {
    ((x / dp) - (x / dp).round()).abs() < 1e-9
}

#[test]
fn regions_follow_the_map() {
    let v = generate_eulerian(&case()).unwrap();
    let g = &v.generated;
    let fl = g
        .blocks
        .iter()
        .find(|b| b.kind == BlockKind::Fluid)
        .unwrap();
    let fluid = &g.pos[fl.begin as usize..];
    // Farther than the kernel support 2h_max = 1.41 m from the band (18.59 < x < 20), where
    // the relaxation of src/vr/relax.rs moves nothing, the regions are GenCase's lattices.
    let coarse: Vec<_> = fluid.iter().filter(|p| p[0] < 17.1).collect();
    let fine: Vec<_> = fluid.iter().filter(|p| p[0] > 21.5).collect();
    // Coarse region: GenCase's dp 0.5 lattice x 0.5..17, z 0.5..15 (30 rows).
    assert!(
        coarse
            .iter()
            .all(|p| on_lattice(p[0], 0.5) && on_lattice(p[2], 0.5))
    );
    assert_eq!(coarse.len(), 34 * 30);
    // Fine region: the dp 0.25 lattice, x 21.75..29.75 (33 columns) and z 0.25..15 (60 rows).
    assert!(
        fine.iter()
            .all(|p| on_lattice(p[0], 0.25) && on_lattice(p[2], 0.25))
    );
    assert_eq!(fine.len(), 33 * 60);
    // h is the map's everywhere; the mass is the map's wherever the kernel support (2h_max =
    // 1.41 m) sees a uniform map, and calibrated (docs/vr.md §4.1) inside the band.
    let (mut cmin, mut cmax) = (f64::INFINITY, 0.0f64);
    for (i, p) in g.pos.iter().enumerate() {
        let r = v.map.at(*p);
        assert_eq!(v.hvar[i], r.h as f32);
        if p[0] < 18.59 - 1.42 || p[0] > 20.0 + 1.42 {
            assert_eq!(v.mass[i], r.mass as f32, "{p:?}");
        } else {
            let c = v.mass[i] as f64 / r.mass;
            cmin = cmin.min(c);
            cmax = cmax.max(c);
        }
    }
    eprintln!("mass calibration in the band: m/m(x) in [{cmin:.3}, {cmax:.3}]");
    assert!(cmin > 0.25 && cmax < 2.0, "calibration out of range");
    assert_eq!(v.mass[fl.begin as usize], 250.0, "rho0 dp^2 at dp 0.5");
    // Every particle the relaxation left is a node of the finest lattice (0.25), none twice;
    // the moved ones are within a fraction of their dp of one.
    // The relaxation (docs/vr.md §4.1 item 1b) acts on the band's interior: at this dp 342
    // particles (measured), so more than 100; it is a local adjustment, 0.10 dp at most
    // (measured; its cap allows 3 dp over 30 steps), so below half a dp every moved particle
    // stays nearest its lattice node and none can coincide with another.
    let r = v.relaxed;
    eprintln!("relaxation: {r:?}");
    assert!(r.moved > 100, "{r:?}");
    assert!(r.max_shift_dp < 0.5, "{r:?}");
    let off = fluid
        .iter()
        .filter(|p| !(on_lattice(p[0], 0.25) && on_lattice(p[2], 0.25)))
        .count();
    assert!(off <= r.moved, "{off} off the lattice, {r:?}");
    let mut keys: Vec<_> = fluid
        .iter()
        .map(|p| ((p[0] * 4.0).round() as i64, (p[2] * 4.0).round() as i64))
        .collect();
    keys.sort_unstable();
    let n = keys.len();
    keys.dedup();
    assert_eq!(keys.len(), n);
}

#[test]
fn distribution_matches_the_masses_across_the_transition() {
    // Summation density rho_i = sum_j m_j W(r_ij, (h_i + h_j)/2) for fluid particles away from
    // walls and the free surface (z in [4, 11]). On a uniform lattice it differs from rho0 only
    // by the lattice sum of the Wendland kernel (measured below in the coarse region); across the
    // transition band the dithered distribution matches the masses only on average over a 2x2
    // block of fine nodes, i.e. over less than the kernel support (2h = 2.8 fine spacings):
    // allowed 3 percentage points more than the uniform region's own error.
    let v = generate_eulerian(&case()).unwrap();
    let g = &v.generated;
    let fl = g
        .blocks
        .iter()
        .find(|b| b.kind == BlockKind::Fluid)
        .unwrap();
    let b = fl.begin as usize;
    let rho = |i: usize| -> f64 {
        let p = g.pos[i];
        let mut s = 0.0;
        for j in b..g.np() {
            let q = g.pos[j];
            let r = ((p[0] - q[0]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
            let h = 0.5 * (v.hvar[i] + v.hvar[j]);
            if r < 2.0 * h as f64 {
                s += v.mass[j] as f64 * Wendland::new(h, true).w(r as f32) as f64;
            }
        }
        s
    };
    let inner = |i: usize| (4.0..=11.0).contains(&g.pos[i][2]);
    let err = |lo: f64, hi: f64| -> f64 {
        (b..g.np())
            .filter(|&i| inner(i) && (lo..hi).contains(&g.pos[i][0]))
            .map(|i| (rho(i) / 1000.0 - 1.0).abs())
            .fold(0.0, f64::max)
    };
    let uniform = err(4.0, 12.0).max(err(23.0, 27.0));
    let band = err(17.0, 21.5);
    eprintln!("max |rho/rho0 - 1|: uniform {uniform:.4}, transition {band:.4}");
    assert!(uniform < 0.02, "lattice sum error {uniform}");
    assert!(
        band < uniform + 0.03,
        "transition {band} vs uniform {uniform}"
    );
}

#[test]
fn bi4_carries_mass_and_h_and_loads_as_a_plain_case() {
    let v = generate_eulerian(&case()).unwrap();
    let item = v.case_bi4_item("StillWaterVR2D", "surge");
    let bytes = surge::io::bi4::to_bytes(surge::io::case_bi4::FILE_CODE, &item);
    let back = surge::io::bi4::from_bytes(
        &bytes,
        Some(surge::io::case_bi4::FILE_CODE),
        std::path::Path::new("mem"),
    )
    .unwrap();
    // A standard loader (ours, written to the DualSPHysics rules) reads the case and ignores the
    // extra arrays (format spec §1.7).
    let c = surge::io::case_bi4::CaseBi4::from_item(&back, std::path::Path::new("mem")).unwrap();
    assert_eq!(c.np() as usize, v.generated.np());
    let part = back.item(surge::io::case_bi4::PART_ITEM).unwrap();
    for name in ["Mass", "Hvar"] {
        let a = part.array(name).unwrap();
        assert_eq!(a.data.len(), v.generated.np(), "{name}");
    }
}
