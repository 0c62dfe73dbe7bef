//! Kernel-gradient correction (src/kgc, docs/kgc.md) on arbitrary point sets: the moment
//! conditions on random irregular distributions and on truncated supports (wall, free surface,
//! corner, isolated particle) in 2D and 3D, convergence of the gradient of a manufactured
//! smooth field at truncated supports, the corrected kernel, and the Neumann-by-Dirichlet value.
use surge::kgc::Order;
use surge::kgc::normalise;
use surge::kgc::pointset::Points;
use surge::sph::kernel::Wendland;

/// xorshift64*: a reproducible pseudo-random sequence in [0, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A point set around `focal` (always point 0): lattice nodes of spacing `dp` within 2h + dp
/// of the focal point and accepted by `keep`, jittered by ±`jitter`·dp (uniform) and with
/// volumes dp^d·(1 ± `vjit`).
#[allow(clippy::too_many_arguments)]
fn set(
    two_d: bool,
    dp: f64,
    h: f64,
    focal: [f64; 3],
    jitter: f64,
    vjit: f64,
    seed: u64,
    keep: impl Fn([f64; 3]) -> bool,
) -> (Vec<[f64; 3]>, Vec<f64>) {
    let mut rng = Rng(seed);
    let n = ((2.0 * h) / dp).ceil() as i64 + 1;
    let dim = if two_d { 2 } else { 3 };
    let mut pos = vec![focal];
    let mut vol = vec![dp.powi(dim)];
    let ny = if two_d { 0 } else { n };
    for i in -n..=n {
        for j in -ny..=ny {
            for k in -n..=n {
                if i == 0 && j == 0 && k == 0 {
                    continue;
                }
                let mut q = [
                    focal[0] + i as f64 * dp,
                    focal[1] + j as f64 * dp,
                    focal[2] + k as f64 * dp,
                ];
                if !keep(q) {
                    continue;
                }
                for (a, c) in q.iter_mut().enumerate() {
                    if !(two_d && a == 1) {
                        *c += jitter * dp * (2.0 * rng.next() - 1.0);
                    }
                }
                pos.push(q);
                vol.push(dp.powi(dim) * (1.0 + vjit * (2.0 * rng.next() - 1.0)));
            }
        }
    }
    (pos, vol)
}

fn axes(two_d: bool) -> [bool; 3] {
    [true, !two_d, true]
}

/// Kernel and h of the tests: h = 1.5 dp in 2D, 1.2·√3 dp in 3D (DualSPHysics coefh 1.06 and
/// 1.2 give similar neighbour counts).
fn hk(two_d: bool, dp: f64) -> (f64, Wendland) {
    let h = if two_d {
        1.5 * dp
    } else {
        1.2 * 3f64.sqrt() * dp
    };
    (h, Wendland::new(h as f32, two_d))
}

/// Moment errors of the gradient weights at point 0: max over axes of |Σ V W̃'|·h,
/// |Σ V W̃' r − 1|, |Σ V W̃' r²|/h; and the largest transverse moment |Σ V W̃'ᵅ rᵝ|, α ≠ β.
/// `second` the axes whose r² moment counts.
fn moment_errors(p: &Points<Wendland>, order: Option<Order>, second: [bool; 3]) -> ([f64; 3], f64) {
    let w = p.gradient_weights(0, order);
    let mut e = [0.0f64; 3];
    let mut cross = 0.0f64;
    for a in (0..3).filter(|&a| p.axes[a]) {
        let (mut m0, mut m1, mut m2) = (0.0, 0.0, 0.0);
        for (j, wj) in &w {
            let r = p.pos[*j][a] - p.pos[0][a];
            m0 += wj[a];
            m1 += wj[a] * r;
            m2 += wj[a] * r * r;
        }
        e[0] = e[0].max(m0.abs() * p.h);
        e[1] = e[1].max((m1 - 1.0).abs());
        if second[a] {
            e[2] = e[2].max(m2.abs() / p.h);
        }
        for b in (0..3).filter(|&b| b != a && p.axes[b]) {
            let c: f64 = w
                .iter()
                .map(|(j, wj)| wj[a] * (p.pos[*j][b] - p.pos[0][b]))
                .sum();
            cross = cross.max(c.abs());
        }
    }
    (e, cross)
}

/// The truncated supports of the acceptance list, in the frame of the focal point at origin.
type Keep = Box<dyn Fn([f64; 3]) -> bool>;

fn supports(dp: f64) -> Vec<(&'static str, Keep)> {
    vec![
        ("full", Box::new(|_| true)),
        ("wall", Box::new(|q: [f64; 3]| q[2] >= -1e-12)),
        // Free surface half a dp above the focal particle.
        (
            "free surface",
            Box::new(move |q: [f64; 3]| q[2] <= 0.5 * dp),
        ),
        (
            "corner",
            Box::new(|q: [f64; 3]| q[0] >= -1e-12 && q[2] >= -1e-12),
        ),
    ]
}

#[test]
fn corrected_gradient_satisfies_its_moment_conditions() {
    let dp = 0.1;
    let mut report = Vec::new();
    for two_d in [true, false] {
        let (h, k) = hk(two_d, dp);
        for (name, keep) in supports(dp) {
            // Lattice, then the irregular distributions: jitter ±0.3 dp, volumes ±20%.
            for (jit, vj, seed) in [(0.0, 0.0, 1u64), (0.3, 0.2, 7), (0.3, 0.2, 99)] {
                let (pos, vol) = set(two_d, dp, h, [0.0; 3], jit, vj, seed, &keep);
                let p = Points {
                    pos: &pos,
                    vol: &vol,
                    axes: axes(two_d),
                    kernel: k,
                    h,
                };
                let m = p.moments(0);
                let (raw, raw_cross) = moment_errors(&p, None, [true; 3]);
                for order in [Order::First, Order::Second] {
                    let c = p.coeffs(0, order);
                    // (Order 2 may legitimately have D < 0; its fallback is reported below.)
                    assert!(
                        order == Order::Second || !normalise::limited(&m, c.a, p.axes),
                        "{name} 2D={two_d} jitter={jit}: the D limiter must stay inactive here"
                    );
                    let (e, cross) = moment_errors(&p, Some(order), c.second);
                    let fallback = p
                        .axes
                        .iter()
                        .zip(c.second)
                        .filter(|(a, s)| **a && !*s)
                        .count();
                    // Rounding: sums of ~10-300 terms of O(1/h) in f64 → 1e-12 covers them
                    // with a margin of 100x.
                    assert!(
                        e[0] < 1e-12,
                        "{name} 2D={two_d} {order:?}: Σ V W̃' = {}",
                        e[0]
                    );
                    assert!(
                        e[1] < 1e-12,
                        "{name} 2D={two_d} {order:?}: Σ V W̃' r = 1 + {}",
                        e[1]
                    );
                    if order == Order::Second {
                        assert!(e[2] < 1e-12, "{name} 2D={two_d}: Σ V W̃' r² = {}", e[2]);
                        // Inside the fluid and on irregular full supports the second-order
                        // correction is well conditioned on every axis.
                        if name == "full" {
                            assert_eq!(fallback, 0, "2D={two_d} jitter={jit}");
                        }
                    }
                    // On the lattice the transverse moments vanish by symmetry (wall, free
                    // surface, full) so linear fields in every direction are exact; at the
                    // corner and on irregular sets the 3 × 1D correction leaves them.
                    if jit == 0.0 && name != "corner" {
                        assert!(cross < 1e-12, "{name} 2D={two_d} {order:?}: cross {cross}");
                    }
                    report.push(format!(
                        "{name:12} 2D={two_d:5} jitter={jit} {order:?}: |m0|h={:.1e} |m1-1|={:.1e} |m2|/h={:.1e} cross={:.2e} order-1 fallback axes {fallback} (uncorrected: m0 {:.2e}, m1-1 {:.2e}, cross {:.2e})",
                        e[0], e[1], e[2], cross, raw[0], raw[1], raw_cross
                    ));
                }
                // Uncorrected truncated supports miss the first moment by far more.
                if name != "full" && jit == 0.0 {
                    assert!(raw[1] > 0.2, "{name}: uncorrected m1 error {}", raw[1]);
                }
            }
        }
    }
    for l in report {
        eprintln!("{l}");
    }
}

#[test]
fn linear_and_quadratic_fields_along_each_axis_are_differentiated_exactly() {
    // f = c + b·(x^a) and, for order 2, + q·(x^a − x_i^a)² on a random corner support
    // (the most truncated case): ∂f/∂x^a = b to rounding.
    let dp = 0.05;
    for two_d in [true, false] {
        let (h, k) = hk(two_d, dp);
        let (pos, vol) = set(two_d, dp, h, [0.3, 0.2, 0.1], 0.3, 0.2, 5, |q| {
            q[0] >= 0.3 - 1e-12 && q[2] >= 0.1 - 1e-12
        });
        let p = Points {
            pos: &pos,
            vol: &vol,
            axes: axes(two_d),
            kernel: k,
            h,
        };
        for a in (0..3).filter(|&a| p.axes[a]) {
            let lin: Vec<f64> = pos.iter().map(|q| 2.5 - 1.75 * q[a]).collect();
            let quad: Vec<f64> = pos
                .iter()
                .map(|q| 2.5 - 1.75 * q[a] + 40.0 * (q[a] - pos[0][a]).powi(2))
                .collect();
            for order in [Order::First, Order::Second] {
                let g = p.gradient(0, &lin, Some(order));
                // f values O(2.5) times weights O(1/h): rounding ~1e-13 relative to 1/h.
                assert!(
                    (g[a] + 1.75).abs() < 1e-10,
                    "2D={two_d} axis {a} {order:?}: {}",
                    g[a]
                );
            }
            let g = p.gradient(0, &quad, Some(Order::Second));
            // Exact where the second-order correction holds on this axis (it falls back to
            // first order where its normalisation is ill-conditioned, src/kgc/normalise.rs).
            if p.coeffs(0, Order::Second).second[a] {
                assert!(
                    (g[a] + 1.75).abs() < 1e-10,
                    "quadratic 2D={two_d} axis {a}: {}",
                    g[a]
                );
            }
            let g1 = p.gradient(0, &quad, Some(Order::First));
            let g0 = p.gradient(0, &quad, None);
            eprintln!(
                "quadratic 2D={two_d} axis {a}: error order2 {:.1e}, order1 {:.3e}, uncorrected {:.3e}",
                (g[a] + 1.75).abs(),
                (g1[a] + 1.75).abs(),
                (g0[a] + 1.75).abs()
            );
        }
    }
}

#[test]
fn isolated_and_sparse_particles_do_not_divide_by_zero() {
    for two_d in [true, false] {
        let (h, k) = hk(two_d, 0.1);
        let ax = axes(two_d);
        // Alone, then with one neighbour along x only, then with one at 1.9h diagonally.
        let sets: Vec<Vec<[f64; 3]>> = vec![
            vec![[0.0; 3]],
            vec![[0.0; 3], [0.1, 0.0, 0.0]],
            vec![
                [0.0; 3],
                [1.9 * h / 2f64.sqrt(), 0.0, 1.9 * h / 2f64.sqrt()],
            ],
        ];
        for pos in sets {
            let vol = vec![1e-3; pos.len()];
            let p = Points {
                pos: &pos,
                vol: &vol,
                axes: ax,
                kernel: k,
                h,
            };
            let f: Vec<f64> = pos.iter().map(|q| 1.0 + q[0] + q[2]).collect();
            for order in [None, Some(Order::First), Some(Order::Second)] {
                let g = p.gradient(0, &f, order);
                assert!(g.iter().all(|v| v.is_finite()), "{pos:?} {order:?}: {g:?}");
                // The limiter bounds the amplification to 1/D_MIN over the uncorrected size.
                let bound = 1.0 / normalise::D_MIN * 10.0;
                assert!(
                    g.iter().all(|v| v.abs() < bound),
                    "{pos:?} {order:?}: {g:?}"
                );
                if pos.len() == 1 {
                    assert_eq!(g, [0.0; 3], "no neighbour, no gradient");
                }
            }
            let c = p.coeffs(0, Order::Second);
            assert!(
                c.a.iter()
                    .chain(&c.n)
                    .chain(&c.focal)
                    .all(|v| v.is_finite())
            );
            let fi = p.interpolate(0, &f, true);
            assert!(fi.is_finite());
            if pos.len() == 1 {
                assert!(
                    (fi - f[0]).abs() < 1e-12,
                    "alone, the corrected kernel returns f_i"
                );
            }
        }
    }
}

/// Max gradient error at a focal point on a truncated support for f = sin(2x+0.3)·cos(1.5z)
/// (+ sin(y) in 3D), over dp.
fn truncated_error(two_d: bool, dp: f64, corner: bool, order: Option<Order>) -> f64 {
    let (h, k) = hk(two_d, dp);
    let focal = [0.4, 0.3, 0.2];
    let (pos, vol) = set(two_d, dp, h, focal, 0.0, 0.0, 1, |q| {
        q[2] >= focal[2] - 1e-12 && (!corner || q[0] >= focal[0] - 1e-12)
    });
    let f = |q: &[f64; 3]| {
        (2.0 * q[0] + 0.3).sin() * (1.5 * q[2]).cos() + if two_d { 0.0 } else { q[1].sin() }
    };
    let exact = |q: &[f64; 3]| {
        [
            2.0 * (2.0 * q[0] + 0.3).cos() * (1.5 * q[2]).cos(),
            if two_d { 0.0 } else { q[1].cos() },
            -1.5 * (2.0 * q[0] + 0.3).sin() * (1.5 * q[2]).sin(),
        ]
    };
    let fv: Vec<f64> = pos.iter().map(f).collect();
    let p = Points {
        pos: &pos,
        vol: &vol,
        axes: axes(two_d),
        kernel: k,
        h,
    };
    let g = p.gradient(0, &fv, order);
    let e = exact(&pos[0]);
    (0..3).map(|a| (g[a] - e[a]).abs()).fold(0.0, f64::max)
}

#[test]
fn gradient_error_at_truncated_supports_converges_with_kgc_only() {
    let dps = [0.04, 0.02, 0.01, 0.005];
    for two_d in [true, false] {
        for corner in [false, true] {
            let mut line = format!("2D={two_d} {}:", if corner { "corner" } else { "wall" });
            for order in [None, Some(Order::First), Some(Order::Second)] {
                let e: Vec<f64> = dps
                    .iter()
                    .map(|&dp| truncated_error(two_d, dp, corner, order))
                    .collect();
                let rate = (e[0] / e[3]).log2() / 3.0;
                let es: Vec<String> = e.iter().map(|v| format!("{v:.2e}")).collect();
                line += &format!(" {order:?} errors {es:?} rate {rate:.2};");
                match order {
                    // The uncorrected difference form misses the normal derivative by the
                    // truncated first moment (≈ half of it): no convergence at all.
                    None => assert!(rate.abs() < 0.2 && e[3] > 0.1, "{line}"),
                    // At a wall (lattice: transverse moments vanish) 3 × 1D first-order
                    // consistency gives O(h) (observed rate 0.99). At a corner the transverse
                    // moment Σ V W̃'ˣ r^z is O(1), so the error tends to a floor proportional to
                    // it (observed 1.1e-1 → 1.9e-2, local rates 0.93, 0.85, 0.74): required to
                    // fall monotonically and end 10x below the uncorrected error.
                    // Order 2 falls back to order 1 on the axes where its divisor is small
                    // (one-sided supports): the same rate with a larger constant (3D wall:
                    // observed 5.5e-1 → 6.9e-2, rate 1.00), hence the looser end value.
                    Some(Order::Second) if !corner => {
                        assert!(rate > 0.85 && e[3] < 0.1, "{line}")
                    }
                    Some(_) if !corner => assert!(rate > 0.85 && e[3] < 0.05, "{line}"),
                    Some(_) => {
                        let e_raw = truncated_error(two_d, dps[3], corner, None);
                        assert!(e.windows(2).all(|w| w[1] < w[0]), "{line}");
                        assert!(e[3] < 0.1 * e_raw, "{line}");
                    }
                }
            }
            eprintln!("{line}");
        }
    }
}

#[test]
fn corrected_kernel_interpolates_constants_everywhere_and_linear_fields_at_a_wall() {
    let dp = 0.1;
    for two_d in [true, false] {
        let (h, k) = hk(two_d, dp);
        for (name, keep) in supports(dp) {
            for jit in [0.0, 0.3] {
                let (pos, vol) = set(two_d, dp, h, [0.0; 3], jit, 0.2 * jit, 3, &keep);
                let p = Points {
                    pos: &pos,
                    vol: &vol,
                    axes: axes(two_d),
                    kernel: k,
                    h,
                };
                let one = vec![1.0; pos.len()];
                assert!((p.interpolate(0, &one, true) - 1.0).abs() < 1e-12, "{name}");
                let lin: Vec<f64> = pos.iter().map(|q| 1.0 + 2.0 * q[2] - q[0]).collect();
                let e = (p.interpolate(0, &lin, true) - lin[0]).abs();
                let e0 = (p.interpolate(0, &lin, false) - lin[0]).abs();
                eprintln!(
                    "interp {name} 2D={two_d} jitter={jit}: corrected {e:.1e} plain {e0:.1e}"
                );
                // On the lattice the transverse moments vanish except at the corner: exact.
                if jit == 0.0 && name != "corner" {
                    assert!(
                        e < 1e-12,
                        "{name} 2D={two_d}: linear interpolation error {e}"
                    );
                }
                if name == "wall" {
                    assert!(e0 > 1e-2, "plain kernel at a wall is biased");
                }
            }
        }
    }
}

#[test]
fn neumann_condition_by_an_equivalent_dirichlet_value() {
    // A wall particle at z = 0 with fluid above (no extra wall rows); f = 3 + 2z + 0.5x:
    // imposing ∂f/∂z = 2 at the wall particle gives back its exact value f_i = 3 + 0.5 x_i.
    let dp = 0.05;
    for two_d in [true, false] {
        let (h, k) = hk(two_d, dp);
        for jit in [0.0, 0.3] {
            let (pos, vol) = set(two_d, dp, h, [0.2, 0.0, 0.0], jit, 0.0, 11, |q| {
                q[2] >= -1e-12
            });
            let mut pos = pos;
            pos[0] = [0.2, 0.0, 0.0];
            let p = Points {
                pos: &pos,
                vol: &vol,
                axes: axes(two_d),
                kernel: k,
                h,
            };
            // The field depends on z only for the jittered set (3 × 1D exact), on x and z
            // on the lattice (transverse moments vanish there).
            let fx = if jit == 0.0 { 0.5 } else { 0.0 };
            let f: Vec<f64> = pos.iter().map(|q| 3.0 + 2.0 * q[2] + fx * q[0]).collect();
            for order in [Order::First, Order::Second] {
                let fi = p.neumann_value(0, &f, [0.0, 0.0, 1.0], 2.0, order).unwrap();
                assert!(
                    (fi - f[0]).abs() < 1e-10,
                    "2D={two_d} {order:?} jitter {jit}: {fi} vs {}",
                    f[0]
                );
            }
        }
        // A full symmetric support has no focal weight to carry the condition.
        let (pos, vol) = set(two_d, dp, h, [0.0; 3], 0.0, 0.0, 1, |_| true);
        let p = Points {
            pos: &pos,
            vol: &vol,
            axes: axes(two_d),
            kernel: k,
            h,
        };
        let f = vec![1.0; pos.len()];
        assert!(
            p.neumann_value(0, &f, [0.0, 0.0, 1.0], 0.0, Order::First)
                .is_none()
        );
    }
}

#[test]
fn order2_limiter_mixes_exact_operators_and_keeps_order2_on_full_supports_only() {
    use surge::kgc::blend::second_order_factor;
    use surge::kgc::gradient::Coeffs;
    let dp = 0.1;
    let two_d = true;
    let ax = axes(two_d);
    // The solver's 2D smoothing length h = √2 dp (coefh 1, docs/kgc.md §8.2's table).
    let h = 2f64.sqrt() * dp;
    let k = Wendland::new(h as f32, two_d);
    let factor = |keep: Box<dyn Fn([f64; 3]) -> bool>, jitter: f64| {
        let (pos, vol) = set(two_d, dp, h, [0.0; 3], jitter, 0.0, 7, keep);
        let p = Points {
            pos: &pos,
            vol: &vol,
            axes: ax,
            kernel: k,
            h,
        };
        let c2 = p.coeffs(0, Order::Second);
        let full = (0..3).all(|a| !ax[a] || c2.second[a]);
        let t = if full {
            second_order_factor(c2.a, c2.divisors(), ax, h)
        } else {
            0.0
        };
        (t, p.coeffs(0, Order::First), c2, pos, vol)
    };
    // Full lattice support (interior, or next to a DBC wall whose particles fill it): order 2.
    assert_eq!(factor(Box::new(|_| true), 0.0).0, 1.0);
    // The free-surface row and the row below it (surface at 0 and at dp): order 1. The row
    // below has |a²| h = 0.68 > A2_OFF = 0.6 while its first-order indicators are those of a
    // full support.
    assert_eq!(factor(Box::new(|q: [f64; 3]| q[2] <= 1e-12), 0.0).0, 0.0);
    assert_eq!(
        factor(Box::new(move |q: [f64; 3]| q[2] <= dp + 1e-12), 0.0).0,
        0.0
    );
    // Any mix of the two operators keeps the 0th- and 1st-order conditions to rounding, on
    // jittered truncated supports too (both operators satisfy them; the mix is linear).
    for (name, keep) in supports(dp) {
        let (_, c1, c2, pos, vol) = factor(keep, 0.2);
        let p = Points {
            pos: &pos,
            vol: &vol,
            axes: ax,
            kernel: k,
            h,
        };
        for t in [0.0, 0.3, 0.7, 1.0] {
            let c = Coeffs::mix(&c1, &c2, t);
            let (mut m0, mut m1) = (c.focal, [0.0f64; 3]);
            for (j, w, grad, r) in p.neighbours(0) {
                let wt = c.weight(grad, w);
                for a in 0..3 {
                    m0[a] += vol[j] * wt[a];
                    m1[a] += vol[j] * wt[a] * r[a];
                }
            }
            for a in (0..3).filter(|&a| ax[a]) {
                // Rounding of sums of O(1/h) weights over ~30 neighbours: 1e-10 relative.
                assert!(m0[a].abs() * h < 1e-10, "{name} t={t}: Σ V W̃' = {}", m0[a]);
                assert!(
                    (m1[a] - 1.0).abs() < 1e-10,
                    "{name} t={t}: Σ V W̃' r = {}",
                    m1[a]
                );
            }
        }
    }
}

#[test]
fn solver_coefficients_are_the_composed_operator() {
    // blend::solver_coeffs writes out, with fewer divisions, the operator of docs/kgc.md
    // §8.1-8.2: first-order coefficients, order 2 mixed in by the order-2 limiter where the
    // support is full, the free-surface blend φ, packed in f32. Composed here from the
    // documented pieces, it must give the same coefficients on every kind of support.
    use surge::kgc::blend::{factor, second_order_factor, solver_coeffs};
    use surge::kgc::gradient::Coeffs;
    let dp = 0.1;
    let (mut cases, mut partial_t, mut partial_phi) = (0, 0, 0);
    for two_d in [true, false] {
        let (h, k) = hk(two_d, dp);
        let ax = axes(two_d);
        let mut keeps = supports(dp);
        // Supports between full and one-sided, where φ and t lie strictly inside (0, 1).
        for depth in [1.0, 1.5, 2.0, 2.5] {
            keeps.push((
                "surface above",
                Box::new(move |q: [f64; 3]| q[2] <= depth * dp),
            ));
        }
        for (_, keep) in keeps {
            for (jit, vj, seed) in [(0.0, 0.0, 1u64), (0.15, 0.1, 3), (0.3, 0.2, 7)] {
                let (pos, vol) = set(two_d, dp, h, [0.0; 3], jit, vj, seed, &keep);
                let p = Points {
                    pos: &pos,
                    vol: &vol,
                    axes: ax,
                    kernel: k,
                    h,
                };
                let m = p.moments(0);
                for order in [Order::First, Order::Second] {
                    let c1 = Coeffs::first_order(&m, ax, h);
                    let phi = factor(m.gamma, c1.divisors(), ax);
                    let co = if order == Order::Second {
                        let c2 = c1.raised(&m, ax, h);
                        let t = if (0..3).all(|a| !ax[a] || c2.second[a]) {
                            second_order_factor(c2.a, c2.divisors(), ax, h)
                        } else {
                            0.0
                        };
                        if t > 0.0 && t < 1.0 {
                            partial_t += 1;
                        }
                        Coeffs::mix(&c1, &c2, t)
                    } else {
                        c1
                    };
                    if phi > 0.0 && phi < 1.0 {
                        partial_phi += 1;
                    }
                    let want = co.to_f32(phi);
                    let got = solver_coeffs(&m, order, ax, h);
                    for a in 0..3 {
                        // The two forms round differently in f64 (a multiply by 1/γ for a
                        // division by γ, n·a kept instead of (n·a)/n·n, 1/(1/D) for D);
                        // packed to f32 they agree to a few f32 ulps: 1e-6 relative, on
                        // the scale of the coefficient (|ñ| ~ 1, |ã| ~ 1/h).
                        let (sn, sa) = (1.0f32, 1.0 / h as f32);
                        assert!(
                            (got.n[a] - want.n[a]).abs() <= 1e-6 * sn.max(want.n[a].abs()),
                            "n[{a}] {} vs {} ({order:?}, 2D {two_d})",
                            got.n[a],
                            want.n[a]
                        );
                        assert!(
                            (got.a[a] - want.a[a]).abs() <= 1e-6 * sa.max(want.a[a].abs()),
                            "a[{a}] {} vs {} ({order:?}, 2D {two_d})",
                            got.a[a],
                            want.a[a]
                        );
                    }
                    cases += 1;
                }
            }
        }
    }
    // The sets reach the limiters' ramps, not only their ends (else the test would only
    // check the two plateaus).
    assert!(
        partial_t > 0 && partial_phi > 0,
        "t {partial_t}, phi {partial_phi} of {cases}"
    );
}
