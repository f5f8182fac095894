//! The batch functions (`Options::lanes`) of every bundled robot, f64 and f32, against the
//! single-state functions lane by lane. Each lane runs the same operations in the same order;
//! only sine and cosine differ (the batch's polynomial against libm, each within 1 ulp), so
//! the lanes agree to round-off: 1e-12 relative to the quantity's scale in f64 (1e-9 for
//! forward dynamics, whose solve amplifies rounding by M's condition number), and bit for
//! bit on the fallback that a lane beyond the polynomial's range sends the batch through.
//! Built with fused multiply-add (`-C target-feature=+fma`) the lane loops fuse the products
//! the single-state code fuses, so all of this holds there too (CI runs both builds).

#[allow(dead_code)]
mod compiled {
    include!(concat!(env!("OUT_DIR"), "/batch.rs"));
}

use dyngen_tests::Rng;

/// Lane `l` of a lane array.
fn lane<T: Copy, const N: usize, const L: usize>(x: &[[T; L]; N], l: usize) -> [T; N] {
    std::array::from_fn(|i| x[i][l])
}

/// Asserts lane `l` of `batch` is `single` within `tol` relative to the largest magnitude
/// of `single` (at least 1); `tol == 0` asks for the same bits.
fn same<const N: usize, const L: usize>(
    what: &str,
    batch: &[[f64; L]; N],
    single: &[f64; N],
    l: usize,
    tol: f64,
) {
    let scale = single.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    for i in 0..N {
        let (b, s) = (batch[i][l], single[i]);
        let ok = if tol == 0.0 {
            b.to_bits() == s.to_bits()
        } else {
            (b - s).abs() <= tol * scale
        };
        assert!(ok, "{what}[{i}] lane {l}: batch {b:e} single {s:e}");
    }
}

/// One robot's batch functions in one precision against its single-state ones, on random
/// states and on a batch whose lane 2 has an angle past the polynomial's range.
macro_rules! check_precision {
    ($g:path, $t:ty, $seed:expr, $tol:expr) => {{
        use $g as g;
        const N: usize = g::DOF;
        const L: usize = g::batch::LANES;
        let mut rng = Rng::new($seed);
        let mut draw = |lo: f64, hi: f64| -> [[$t; L]; N] {
            std::array::from_fn(|_| std::array::from_fn(|_| rng.uniform(lo, hi) as $t))
        };
        for trial in 0..50 {
            let mut q = draw(-3.0, 3.0);
            let (qd, qdd, tau) = (draw(-2.0, 2.0), draw(-5.0, 5.0), draw(-10.0, 10.0));
            // Trial 0's lane 2 is past the polynomial's range in every coordinate (every
            // bundled robot has a revolute joint): the whole batch is the single-state
            // functions', bit for bit.
            if trial == 0 {
                for joint in &mut q {
                    joint[2] = 2.5e6;
                }
            }
            let tol = if trial == 0 { 0.0 } else { $tol };
            let m = g::batch::mass_matrix(&q);
            let c = g::batch::coriolis_matrix(&q, &qd);
            let cv = g::batch::coriolis_vector(&q, &qd);
            let grav = g::batch::gravity(&q);
            let id = g::batch::inverse_dynamics(&q, &qd, &qdd);
            let fd = g::batch::forward_dynamics(&q, &qd, &tau);
            let ke = g::batch::kinetic_energy(&q, &qd);
            let pe = g::batch::potential_energy(&q);
            for l in 0..L {
                let (ql, qdl) = (lane(&q, l), lane(&qd, l));
                let what = |f: &str| format!("{} {f}", stringify!($g));
                let wide = |v: &[$t; L]| v.map(f64::from);
                let rows = |v: &[[$t; L]; N]| v.map(|r| r.map(f64::from));
                let one = |v: &[$t; N]| v.map(f64::from);
                let m1 = g::mass_matrix(&ql);
                let c1 = g::coriolis_matrix(&ql, &qdl);
                for i in 0..N {
                    same(&what("mass_matrix"), &rows(&m[i]), &one(&m1[i]), l, tol);
                    same(&what("coriolis_matrix"), &rows(&c[i]), &one(&c1[i]), l, tol);
                }
                let cv1 = g::coriolis_vector(&ql, &qdl);
                same(&what("coriolis_vector"), &rows(&cv), &one(&cv1), l, tol);
                same(
                    &what("gravity"),
                    &rows(&grav),
                    &one(&g::gravity(&ql)),
                    l,
                    tol,
                );
                let id1 = g::inverse_dynamics(&ql, &qdl, &lane(&qdd, l));
                same(&what("inverse_dynamics"), &rows(&id), &one(&id1), l, tol);
                let fd1 = g::forward_dynamics(&ql, &qdl, &lane(&tau, l));
                same(
                    &what("forward_dynamics"),
                    &rows(&fd),
                    &one(&fd1),
                    l,
                    tol * 1e3,
                );
                let ke1 = f64::from(g::kinetic_energy(&ql, &qdl));
                same(&what("kinetic_energy"), &[wide(&ke)], &[ke1], l, tol);
                let pe1 = f64::from(g::potential_energy(&ql));
                same(&what("potential_energy"), &[wide(&pe)], &[pe1], l, tol);
            }
        }
    }};
}

macro_rules! check {
    ($m:ident) => {{
        check_precision!(compiled::$m, f64, 0xBA7C, 1e-12);
        check_precision!(compiled::$m::f32, f32, 0xBA7D, 1e-5);
    }};
}

#[test]
fn batch_functions_equal_the_single_state_ones_lane_by_lane() {
    include!(concat!(env!("OUT_DIR"), "/batch_checks.rs"));
}
