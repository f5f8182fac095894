//! The compiled run-time-parameter modules (`Options::runtime_parameters`, tests/build.rs) of
//! every bundled robot, f64 and f32: `PARAMS` is the description's standard parameters as
//! the tests read them off the IR; with `PARAMS`, and with other parameters (each body's
//! mass, first moment and inertia scaled together, friction and rotors changed), every
//! function agrees with the reference interpreter on the robot those parameters describe;
//! `base_inverse_dynamics(BASE_PARAMS, ..)` is `inverse_dynamics(PARAMS, ..)`; and with
//! `PARAMS`, every function gives the same bits as the module with constant parameters, in
//! f64 and in f32 (but the sign of an exact zero: `0 * x` is `-0` for a negative `x`, which
//! the constant form folds to `0`; it happens, e.g. in arm5_dh's gravity), or, built with
//! fused multiply-add, the same to round-off.

#[allow(dead_code)]
mod compiled {
    include!(concat!(env!("OUT_DIR"), "/runtime.rs"));
}

use dyngen::reference as r;
use dyngen_tests::{
    FUSED_MULTIPLY_ADD, Rng, assert_close, load, random_q, standard, with_parameters,
};

fn array<T: Copy, const N: usize>(v: &[T]) -> [T; N] {
    std::array::from_fn(|i| v[i])
}

fn narrow<const N: usize>(v: &[f64]) -> [f32; N] {
    std::array::from_fn(|i| v[i] as f32)
}

fn flat<T: Copy + Into<f64>, const N: usize, const M: usize>(m: &[[T; M]; N]) -> Vec<f64> {
    m.iter().flatten().map(|&x| x.into()).collect()
}

fn wide<T: Copy + Into<f64>, const N: usize>(v: &[T; N]) -> Vec<f64> {
    v.iter().map(|&x| x.into()).collect()
}

/// Other parameters than the description's: each body's ten scaled by one factor (a body of
/// another density), each drive parameter and force scale by its own.
fn altered(robot: &dyngen::Robot, p: &[f64], rng: &mut Rng) -> Vec<f64> {
    let mut out = p.to_vec();
    for i in 0..robot.dof() {
        let s = rng.uniform(0.5, 1.5);
        out[10 * i..10 * i + 10].iter_mut().for_each(|x| *x *= s);
    }
    for x in &mut out[10 * robot.dof()..] {
        *x *= rng.uniform(0.5, 1.5);
    }
    out
}

/// The same bits, but the sign of a zero. Built with fused multiply-add, to round-off (`eps`,
/// that of the precision the values were computed in) relative to the largest entry: where
/// the constant form folded a product away, the two forms fuse different pairs.
fn assert_same_bits(what: &str, got: &[f64], want: &[f64], eps: f64) {
    let scale = want.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        let same = g.to_bits() == w.to_bits() || (*g == 0.0 && *w == 0.0);
        assert!(
            same || (FUSED_MULTIPLY_ADD && (g - w).abs() <= eps * scale),
            "{what}[{k}]: {g:e} against the constant module's {w:e}, not the same bits"
        );
    }
}

macro_rules! check {
    ($module:ident, $constant:ident, $file:expr) => {{
        use compiled::$constant as c;
        use compiled::$module as g;
        let robot = load(&dyngen_examples::robots_dir().join($file));
        let ir: Vec<f64> = standard(&robot).iter().map(|(_, v)| *v).collect();
        assert_close(concat!($file, ": PARAMS"), &g::PARAMS, &ir, 1e-12);
        let mut rng = Rng::new(51);
        for sample in 0..8 {
            let params = if sample % 2 == 0 {
                ir.clone()
            } else {
                altered(&robot, &ir, &mut rng)
            };
            let described = with_parameters(&robot, &params);
            let n = robot.dof();
            let q = random_q(&robot, &mut rng);
            let qd = rng.vector(n, -2.0, 2.0);
            let qdd = rng.vector(n, -5.0, 5.0);
            let tau = rng.vector(n, -10.0, 10.0);
            let (p, qa, qda, qdda, taua) = (
                array(&params),
                array(&q),
                array(&qd),
                array(&qdd),
                array(&tau),
            );
            let w = |f: &str| format!("{} runtime, sample {sample}: {f}", $file);
            let tol = 1e-9;
            let m = r::mass_matrix(&described, &q);
            assert_close(
                &w("mass_matrix"),
                &flat(&g::mass_matrix(&p, &qa)),
                m.transpose().as_slice(),
                tol,
            );
            let grav = r::gravity(&described, &q);
            assert_close(
                &w("gravity"),
                &wide(&g::gravity(&p, &qa)),
                grav.as_slice(),
                tol,
            );
            let id = r::inverse_dynamics(&described, &q, &qd, &qdd);
            let ours = g::inverse_dynamics(&p, &qa, &qda, &qdda);
            assert_close(&w("inverse_dynamics"), &wide(&ours), id.as_slice(), tol);
            let fd = r::forward_dynamics(&described, &q, &qd, &tau).expect("M positive definite");
            assert_close(
                &w("forward_dynamics"),
                &wide(&g::forward_dynamics(&p, &qa, &qda, &taua)),
                fd.as_slice(),
                tol,
            );
            let ke = r::kinetic_energy(&described, &q, &qd);
            assert_close(
                &w("kinetic_energy"),
                &[g::kinetic_energy(&p, &qa, &qda)],
                &[ke],
                tol,
            );
            let pe = r::potential_energy(&described, &q);
            assert_close(
                &w("potential_energy"),
                &[g::potential_energy(&p, &qa)],
                &[pe],
                tol,
            );
            if sample % 2 == 0 {
                let bits = |f: &str, got: Vec<f64>, want: Vec<f64>| {
                    assert_same_bits(&w(&format!("{f} with PARAMS")), &got, &want, 1e-12)
                };
                let bits32 = |f: &str, got: Vec<f64>, want: Vec<f64>| {
                    assert_same_bits(&w(&format!("f32 {f} with PARAMS")), &got, &want, 1e-5)
                };
                bits(
                    "mass_matrix",
                    flat(&g::mass_matrix(&p, &qa)),
                    flat(&c::mass_matrix(&qa)),
                );
                bits(
                    "gravity",
                    wide(&g::gravity(&p, &qa)),
                    wide(&c::gravity(&qa)),
                );
                bits(
                    "inverse_dynamics",
                    wide(&ours),
                    wide(&c::inverse_dynamics(&qa, &qda, &qdda)),
                );
                bits(
                    "forward_dynamics",
                    wide(&g::forward_dynamics(&p, &qa, &qda, &taua)),
                    wide(&c::forward_dynamics(&qa, &qda, &taua)),
                );
                bits(
                    "kinetic_energy",
                    vec![g::kinetic_energy(&p, &qa, &qda)],
                    vec![c::kinetic_energy(&qa, &qda)],
                );
                bits(
                    "potential_energy",
                    vec![g::potential_energy(&p, &qa)],
                    vec![c::potential_energy(&qa)],
                );
                let ps = g::f32::PARAMS;
                let (qs, qds, qdds, taus) = (narrow(&q), narrow(&qd), narrow(&qdd), narrow(&tau));
                bits32(
                    "mass_matrix",
                    flat(&g::f32::mass_matrix(&ps, &qs)),
                    flat(&c::f32::mass_matrix(&qs)),
                );
                bits32(
                    "gravity",
                    wide(&g::f32::gravity(&ps, &qs)),
                    wide(&c::f32::gravity(&qs)),
                );
                bits32(
                    "inverse_dynamics",
                    wide(&g::f32::inverse_dynamics(&ps, &qs, &qds, &qdds)),
                    wide(&c::f32::inverse_dynamics(&qs, &qds, &qdds)),
                );
                bits32(
                    "forward_dynamics",
                    wide(&g::f32::forward_dynamics(&ps, &qs, &qds, &taus)),
                    wide(&c::f32::forward_dynamics(&qs, &qds, &taus)),
                );
                bits32(
                    "kinetic_energy",
                    vec![f64::from(g::f32::kinetic_energy(&ps, &qs, &qds))],
                    vec![f64::from(c::f32::kinetic_energy(&qs, &qds))],
                );
                bits32(
                    "potential_energy",
                    vec![f64::from(g::f32::potential_energy(&ps, &qs))],
                    vec![f64::from(c::f32::potential_energy(&qs))],
                );
                let base = g::base_inverse_dynamics(&g::BASE_PARAMS, &qa, &qda, &qdda);
                assert_close(
                    &w("base_inverse_dynamics"),
                    &wide(&base),
                    &wide(&ours),
                    1e-10,
                );
            }
            let ps: [f32; g::NPARAMS] = narrow(&params);
            let single = g::f32::inverse_dynamics(&ps, &narrow(&q), &narrow(&qd), &narrow(&qdd));
            assert_close(
                &w("f32 inverse_dynamics"),
                &wide(&single),
                id.as_slice(),
                2e-4,
            );
            assert_close(&w("f32 PARAMS"), &wide(&g::f32::PARAMS), &ir, 1e-6);
        }
    }};
}

#[test]
fn every_bundled_robot_with_runtime_parameters_agrees_with_the_reference() {
    include!(concat!(env!("OUT_DIR"), "/runtime_checks.rs"));
}
