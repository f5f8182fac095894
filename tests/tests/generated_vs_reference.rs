//! The generated, compiled code (built by tests/build.rs) against the reference interpreter:
//! every bundled robot, 200 random trees and a long chain, every function of the contract, 1e-9 relative in
//! f64; the f32 code against f64 within its documented bound.

use dyngen::Robot;
use dyngen::reference as r;
use dyngen_tests::{Rng, assert_close, load, load_text, random_q, random_robot_toml};

pub enum Source {
    File(&'static str),
    Random(u64),
    /// A corpus file whose names were sanitised (tests/bad/sanitised).
    Sanitised(&'static str),
    /// `dyngen::random::chain_toml(n)`: long enough that functions are emitted in pieces.
    Chain(usize),
}

type F1 = fn(&[f64]) -> Vec<f64>;
type F2 = fn(&[f64], &[f64]) -> Vec<f64>;
type F3 = fn(&[f64], &[f64], &[f64]) -> Vec<f64>;
/// `(forward, q, qd, third)` to the matrices of a derivative function.
type Derivatives = fn(bool, &[f64], &[f64], &[f64]) -> Vec<Vec<f64>>;

pub struct Compiled {
    source: Source,
    dof: usize,
    mass_matrix: F1,
    coriolis_matrix: F2,
    coriolis_vector: F2,
    gravity: F1,
    inverse_dynamics: F3,
    forward_dynamics: F3,
    kinetic_energy: F2,
    potential_energy: F1,
    joint_wrenches: F3,
    /// Frame function 0 (pose), 1 (Jacobian), 2 (velocity) or 3 (bias acceleration) of
    /// frame `k`.
    frame: fn(usize, usize, &[f64], &[f64]) -> Vec<f64>,
    /// `(dtau/dq, dtau/dqd)` at `(q, qd, qdd)`, or with `true` `(dqdd/dq, dqdd/dqd, M^-1)`
    /// at `(q, qd, tau)`; random robots leave them out.
    derivatives: Option<Derivatives>,
    /// `Y * PARAMS` then `Y_b * BASE_PARAMS` at `(q, qd, qdd)` (random robots leave the
    /// regressors out; `regressor.rs` checks theirs on the traced graphs).
    regressed: Option<F3>,
}

/// Slices to the generated functions' fixed-size arrays, in either precision.
pub trait Narrow: Copy {
    fn narrow(x: f64) -> Self;
}

impl Narrow for f64 {
    fn narrow(x: f64) -> f64 {
        x
    }
}

impl Narrow for f32 {
    fn narrow(x: f64) -> f32 {
        x as f32
    }
}

pub fn narrow<T: Narrow, const N: usize>(v: &[f64]) -> [T; N] {
    std::array::from_fn(|i| T::narrow(v[i]))
}

/// The generated functions' results, flattened row-major into f64.
pub trait Widen {
    fn widen(self) -> Vec<f64>;
}

impl Widen for f64 {
    fn widen(self) -> Vec<f64> {
        vec![self]
    }
}

impl Widen for f32 {
    fn widen(self) -> Vec<f64> {
        vec![f64::from(self)]
    }
}

impl<T: Widen + Copy, const N: usize> Widen for [T; N] {
    fn widen(self) -> Vec<f64> {
        self.iter().flat_map(|x| x.widen()).collect()
    }
}

include!(concat!(env!("OUT_DIR"), "/compiled.rs"));

fn robot_of(c: &Compiled) -> Robot {
    match c.source {
        Source::File(name) => load(&dyngen_examples::robots_dir().join(name)),
        Source::Random(seed) => load_text("random.toml", &random_robot_toml(seed, 10)),
        Source::Sanitised(name) => load(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("bad/sanitised")
                .join(name),
        ),
        Source::Chain(n) => load_text("chain.toml", &dyngen::random::chain_toml(n)),
    }
}

fn row_major(m: &nalgebra::DMatrix<f64>) -> Vec<f64> {
    m.transpose().iter().copied().collect()
}

/// Checks every function at `samples` random states with relative tolerance `tol`.
fn check(c: &Compiled, robot: &Robot, seed: u64, samples: usize, tol: f64) {
    assert_eq!(c.dof, robot.dof());
    let mut rng = Rng::new(seed);
    let n = robot.dof();
    for _ in 0..samples {
        let q = random_q(robot, &mut rng);
        let qd = rng.vector(n, -2.0, 2.0);
        let qdd = rng.vector(n, -5.0, 5.0);
        let tau = rng.vector(n, -10.0, 10.0);
        let w = |f: &str| format!("{}: {f}", robot.name);
        assert_close(
            &w("mass_matrix"),
            &(c.mass_matrix)(&q),
            &row_major(&r::mass_matrix(robot, &q)),
            tol,
        );
        assert_close(
            &w("coriolis_matrix"),
            &(c.coriolis_matrix)(&q, &qd),
            &row_major(&r::coriolis_matrix(robot, &q, &qd)),
            tol,
        );
        let cqd = r::coriolis_matrix(robot, &q, &qd) * nalgebra::DVector::from_column_slice(&qd);
        assert_close(
            &w("coriolis_vector"),
            &(c.coriolis_vector)(&q, &qd),
            cqd.as_slice(),
            tol,
        );
        assert_close(
            &w("gravity"),
            &(c.gravity)(&q),
            r::gravity(robot, &q).as_slice(),
            tol,
        );
        assert_close(
            &w("inverse_dynamics"),
            &(c.inverse_dynamics)(&q, &qd, &qdd),
            r::inverse_dynamics(robot, &q, &qd, &qdd).as_slice(),
            tol,
        );
        let qdd_ref = r::forward_dynamics(robot, &q, &qd, &tau).expect("M positive definite");
        assert_close(
            &w("forward_dynamics"),
            &(c.forward_dynamics)(&q, &qd, &tau),
            qdd_ref.as_slice(),
            tol,
        );
        assert_close(
            &w("kinetic_energy"),
            &(c.kinetic_energy)(&q, &qd),
            &[r::kinetic_energy(robot, &q, &qd)],
            tol,
        );
        assert_close(
            &w("potential_energy"),
            &(c.potential_energy)(&q),
            &[r::potential_energy(robot, &q)],
            tol,
        );
        assert_close(
            &w("joint_wrenches"),
            &(c.joint_wrenches)(&q, &qd, &qdd),
            &r::joint_wrenches(robot, &q, &qd, &qdd).concat(),
            tol,
        );
        check_frames(c, robot, &q, &qd, tol);
        check_regressors(c, robot, [&q, &qd, &qdd], tol);
        if let Some(derivatives) = c.derivatives {
            check_derivatives(derivatives, robot, [&q, &qd, &qdd, &tau], tol);
        }
    }
}

/// `Y * PARAMS` and `Y_b * BASE_PARAMS` against the reference's inverse dynamics.
fn check_regressors(c: &Compiled, robot: &Robot, [q, qd, qdd]: [&[f64]; 3], tol: f64) {
    let Some(regressed) = c.regressed else {
        return;
    };
    let tau = r::inverse_dynamics(robot, q, qd, qdd);
    let both = regressed(q, qd, qdd);
    let n = robot.dof();
    let w = |f: &str| format!("{}: {f}", robot.name);
    assert_close(&w("regressor * PARAMS"), &both[..n], tau.as_slice(), tol);
    assert_close(
        &w("base_regressor * BASE_PARAMS"),
        &both[n..],
        tau.as_slice(),
        tol,
    );
}

/// The compiled derivatives against the traced graphs they were emitted from (which
/// `derivatives.rs` holds against Pinocchio and differences of the reference).
fn check_derivatives(
    compiled: Derivatives,
    robot: &Robot,
    [q, qd, qdd, tau]: [&[f64]; 4],
    tol: f64,
) {
    let traced = dyngen::System::Robot(robot.clone()).trace();
    let n = robot.dof();
    for (forward, name, third) in [
        (false, "inverse_dynamics_derivatives", qdd),
        (true, "forward_dynamics_derivatives", tau),
    ] {
        let t = traced.iter().find(|t| t.name == name).unwrap();
        let want = t.call(&[q, qd, third]).unwrap();
        let got: Vec<f64> = compiled(forward, q, qd, third).concat();
        for (k, (g, w)) in got.chunks(n * n).zip(want.chunks(n * n)).enumerate() {
            assert_close(&format!("{}: {name} {k}", robot.name), g, w, tol);
        }
    }
}

/// Every frame function of every frame at one state.
fn check_frames(c: &Compiled, robot: &Robot, q: &[f64], qd: &[f64], tol: f64) {
    for (k, frame) in robot.frames.iter().enumerate() {
        let w = |f: &str| format!("{}: {f} of {:?}", robot.name, frame.link);
        let (rotation, origin) = r::frame_pose(robot, q, k);
        let mut pose: Vec<f64> = rotation.transpose().iter().copied().collect();
        pose.extend(origin.iter());
        assert_close(&w("frame_pose"), &(c.frame)(0, k, q, qd), &pose, tol);
        let jacobian = row_major(&r::frame_jacobian(robot, q, k));
        assert_close(
            &w("frame_jacobian"),
            &(c.frame)(1, k, q, qd),
            &jacobian,
            tol,
        );
        let velocity = r::frame_velocity(robot, q, qd, k);
        assert_close(
            &w("frame_velocity"),
            &(c.frame)(2, k, q, qd),
            velocity.as_slice(),
            tol,
        );
        let bias = r::frame_bias_acceleration(robot, q, qd, k);
        assert_close(
            &w("frame_bias_acceleration"),
            &(c.frame)(3, k, q, qd),
            bias.as_slice(),
            tol,
        );
    }
}

#[test]
fn every_bundled_robot_agrees_with_the_reference() {
    let bundled: Vec<&Compiled> = COMPILED
        .iter()
        .filter(|c| matches!(c.source, Source::File(_)))
        .collect();
    assert_eq!(bundled.len(), dyngen_examples::bundled_robots().len());
    for c in bundled {
        check(c, &robot_of(c), 21, 20, 1e-9);
    }
}

/// Angles far beyond the vectorised polynomial's bound (`sincos_all`, in every bundled
/// robot with four angles or more) go through the math library's `sincos` instead: at
/// 10^15 rad the polynomial's reduction would be off by far more than the tolerance.
#[test]
fn huge_angles_fall_back_to_the_math_library() {
    let mut many_angles = 0;
    for c in COMPILED
        .iter()
        .filter(|c| matches!(c.source, Source::File(_)))
    {
        let robot = robot_of(c);
        let mut rng = Rng::new(23);
        let mut q = random_q(&robot, &mut rng);
        let revolute = |j: &&dyngen::model::Joint| j.kind == dyngen::model::JointKind::Revolute;
        many_angles += usize::from(robot.joints.iter().filter(revolute).count() >= 4);
        for (q, joint) in q.iter_mut().zip(&robot.joints) {
            if joint.kind == dyngen::model::JointKind::Revolute {
                *q += 1.0e15;
            }
        }
        let qd = rng.vector(robot.dof(), -2.0, 2.0);
        let qdd = rng.vector(robot.dof(), -5.0, 5.0);
        let w = |f: &str| format!("{} at 1e15 rad: {f}", robot.name);
        assert_close(
            &w("mass_matrix"),
            &(c.mass_matrix)(&q),
            &row_major(&r::mass_matrix(&robot, &q)),
            1e-9,
        );
        assert_close(
            &w("inverse_dynamics"),
            &(c.inverse_dynamics)(&q, &qd, &qdd),
            r::inverse_dynamics(&robot, &q, &qd, &qdd).as_slice(),
            1e-9,
        );
    }
    assert!(
        many_angles >= 3,
        "{many_angles} bundled robots with four angles"
    );
}

/// Descriptions with hostile names compile (they are in this binary) and only compute.
#[test]
fn sanitised_corpus_robots_compile_and_agree_with_the_reference() {
    let sanitised: Vec<&Compiled> = COMPILED
        .iter()
        .filter(|c| matches!(c.source, Source::Sanitised(_)))
        .collect();
    assert!(sanitised.len() >= 10);
    for c in sanitised {
        check(c, &robot_of(c), 26, 3, 1e-9);
    }
}

#[test]
fn two_hundred_random_trees_agree_with_the_reference() {
    let random: Vec<&Compiled> = COMPILED
        .iter()
        .filter(|c| matches!(c.source, Source::Random(_)))
        .collect();
    assert_eq!(random.len(), 200);
    for c in random {
        check(c, &robot_of(c), 22, 3, 1e-9);
    }
}

/// The code emitted as `#[inline(never)]` pieces (functions past `SPLIT_OPS`, frame
/// functions with a function per case) computes what the reference does.
#[test]
fn a_long_chains_functions_emitted_in_pieces_agree_with_the_reference() {
    let chain = COMPILED
        .iter()
        .find(|c| matches!(c.source, Source::Chain(_)))
        .expect("tests/build.rs compiles a long chain");
    let Source::Chain(n) = chain.source else {
        unreachable!()
    };
    let text = dyngen::random::chain_toml(n);
    let system = dyngen::load_str(std::path::Path::new("chain.toml"), &text)
        .expect("the chain loads")
        .system;
    let options = dyngen::generate::Options::default();
    let split: Vec<String> = dyngen::generate::generate(&system, &options)
        .expect("the chain generates")
        .code
        .lines()
        .filter_map(|l| {
            l.trim()
                .strip_prefix("fn ")?
                .split_once("_part1(")
                .map(|(f, _)| f.to_owned())
        })
        .collect();
    for f in ["coriolis_matrix", "forward_dynamics"] {
        assert!(
            split.iter().any(|s| s == f),
            "{f} is emitted in pieces: {split:?}"
        );
    }
    check(chain, &robot_of(chain), 27, 5, 1e-9);
}

/// f32 code against the f64 reference. The bound is relative to the largest magnitude of the
/// expected quantity: 2e-4 for everything but forward dynamics, 5e-3 there (the solve
/// amplifies rounding by the condition number of M, up to ~1e3 for the bundled arms).
#[test]
fn f32_code_is_within_its_documented_bound() {
    for c in COMPILED_F32 {
        let robot = robot_of(c);
        let mut rng = Rng::new(23);
        let n = robot.dof();
        for _ in 0..20 {
            let q = random_q(&robot, &mut rng);
            let qd = rng.vector(n, -2.0, 2.0);
            let qdd = rng.vector(n, -5.0, 5.0);
            let tau = rng.vector(n, -10.0, 10.0);
            let w = |f: &str| format!("{} f32: {f}", robot.name);
            let tol = 2e-4;
            assert_close(
                &w("mass_matrix"),
                &(c.mass_matrix)(&q),
                &row_major(&r::mass_matrix(&robot, &q)),
                tol,
            );
            assert_close(
                &w("coriolis_matrix"),
                &(c.coriolis_matrix)(&q, &qd),
                &row_major(&r::coriolis_matrix(&robot, &q, &qd)),
                tol,
            );
            assert_close(
                &w("gravity"),
                &(c.gravity)(&q),
                r::gravity(&robot, &q).as_slice(),
                tol,
            );
            assert_close(
                &w("inverse_dynamics"),
                &(c.inverse_dynamics)(&q, &qd, &qdd),
                r::inverse_dynamics(&robot, &q, &qd, &qdd).as_slice(),
                tol,
            );
            let qdd_ref = r::forward_dynamics(&robot, &q, &qd, &tau).unwrap();
            assert_close(
                &w("forward_dynamics"),
                &(c.forward_dynamics)(&q, &qd, &tau),
                qdd_ref.as_slice(),
                5e-3,
            );
            assert_close(
                &w("kinetic_energy"),
                &(c.kinetic_energy)(&q, &qd),
                &[r::kinetic_energy(&robot, &q, &qd)],
                tol,
            );
            assert_close(
                &w("potential_energy"),
                &(c.potential_energy)(&q),
                &[r::potential_energy(&robot, &q)],
                tol,
            );
            assert_close(
                &w("joint_wrenches"),
                &(c.joint_wrenches)(&q, &qd, &qdd),
                &r::joint_wrenches(&robot, &q, &qd, &qdd).concat(),
                tol,
            );
            check_frames(c, &robot, &q, &qd, tol);
            check_regressors(c, &robot, [&q, &qd, &qdd], tol);
        }
    }
}

/// Physics invariants of the compiled functions themselves, on every bundled robot:
/// M symmetric positive definite, dM/dt = C + C^T, G = dV/dq, qd . (tau - friction) = dE/dt.
#[test]
fn compiled_functions_satisfy_the_physics_invariants() {
    for c in COMPILED
        .iter()
        .filter(|c| matches!(c.source, Source::File(_)))
    {
        let robot = robot_of(c);
        let n = robot.dof();
        let mut rng = Rng::new(24);
        let h = 1e-6;
        let axpy = |q: &[f64], s: f64, d: &[f64]| -> Vec<f64> {
            q.iter().zip(d).map(|(a, b)| a + s * b).collect()
        };
        for _ in 0..10 {
            let q = random_q(&robot, &mut rng);
            let qd = rng.vector(n, -2.0, 2.0);
            let qdd = rng.vector(n, -5.0, 5.0);
            let m = nalgebra::DMatrix::from_row_slice(n, n, &(c.mass_matrix)(&q));
            assert_eq!(m, m.transpose(), "{}: M symmetric", robot.name);
            assert!(
                m.clone().cholesky().is_some(),
                "{}: M positive definite",
                robot.name
            );
            let cm = nalgebra::DMatrix::from_row_slice(n, n, &(c.coriolis_matrix)(&q, &qd));
            let mdot: Vec<f64> = (c.mass_matrix)(&axpy(&q, h, &qd))
                .iter()
                .zip((c.mass_matrix)(&axpy(&q, -h, &qd)))
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect();
            assert_close(
                &format!("{}: dM/dt = C + C^T", robot.name),
                &row_major(&(&cm + cm.transpose())),
                &mdot,
                1e-6,
            );
            let grad: Vec<f64> = (0..n)
                .map(|k| {
                    let mut e = vec![0.0; n];
                    e[k] = 1.0;
                    ((c.potential_energy)(&axpy(&q, h, &e))[0]
                        - (c.potential_energy)(&axpy(&q, -h, &e))[0])
                        / (2.0 * h)
                })
                .collect();
            assert_close(
                &format!("{}: G = dV/dq", robot.name),
                &(c.gravity)(&q),
                &grad,
                1e-6,
            );
            let energy = |t: f64| {
                let qt: Vec<f64> = (0..n)
                    .map(|i| q[i] + t * qd[i] + 0.5 * t * t * qdd[i])
                    .collect();
                let vt: Vec<f64> = (0..n).map(|i| qd[i] + t * qdd[i]).collect();
                (c.kinetic_energy)(&qt, &vt)[0] + (c.potential_energy)(&qt)[0]
            };
            let tau = (c.inverse_dynamics)(&q, &qd, &qdd);
            let friction = r::friction(&robot, &qd);
            let power: f64 = (0..n).map(|i| qd[i] * (tau[i] - friction[i])).sum();
            assert_close(
                &format!("{}: power", robot.name),
                &[power],
                &[(energy(h) - energy(-h)) / (2.0 * h)],
                1e-6,
            );
        }
    }
}

/// An unforced simulation with the compiled forward dynamics (friction cancelled by an equal
/// joint torque) keeps its energy: fixed-step RK4 for 2 s at 1 kHz drifts less than 1e-6
/// relative.
#[test]
fn compiled_forward_dynamics_conserves_energy() {
    for c in COMPILED
        .iter()
        .filter(|c| matches!(c.source, Source::File(_)))
    {
        let robot = robot_of(c);
        let n = robot.dof();
        let mut rng = Rng::new(25);
        let mut q = random_q(&robot, &mut rng);
        let mut v = rng.vector(n, -1.0, 1.0);
        let accel =
            |q: &[f64], v: &[f64]| (c.forward_dynamics)(q, v, r::friction(&robot, v).as_slice());
        let energy =
            |q: &[f64], v: &[f64]| (c.kinetic_energy)(q, v)[0] + (c.potential_energy)(q)[0];
        let e0 = energy(&q, &v);
        let dt = 1e-3;
        let step = |x: &[f64], dx: &[f64], s: f64| -> Vec<f64> {
            x.iter().zip(dx).map(|(a, b)| a + s * b).collect()
        };
        for _ in 0..2000 {
            let a1 = accel(&q, &v);
            let (q2, v2) = (step(&q, &v, dt / 2.0), step(&v, &a1, dt / 2.0));
            let a2 = accel(&q2, &v2);
            let (q3, v3) = (step(&q, &v2, dt / 2.0), step(&v, &a2, dt / 2.0));
            let a3 = accel(&q3, &v3);
            let (q4, v4) = (step(&q, &v3, dt), step(&v, &a3, dt));
            let a4 = accel(&q4, &v4);
            for i in 0..n {
                q[i] += dt / 6.0 * (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
                v[i] += dt / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
            }
        }
        let scale = e0.abs().max((c.kinetic_energy)(&q, &v)[0]).max(1.0);
        let drift = (energy(&q, &v) - e0).abs() / scale;
        assert!(drift < 1e-6, "{}: energy drift {drift:e}", robot.name);
    }
}
