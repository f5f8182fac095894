//! The derivatives of inverse and forward dynamics: against Pinocchio's
//! `computeRNEADerivatives` and `computeABADerivatives` (tests/fixtures/pinocchio/frames),
//! against the reference interpreter's own derivatives (dual numbers through its plain
//! dynamics), and, as a sanity check of both, against central differences of the reference's
//! dynamics, friction included.

use dyngen::Robot;
use dyngen::generate::Traced;
use dyngen::reference as r;
use dyngen_tests::{Rng, assert_close, load, load_text, random_q, random_robot_toml};
mod pinocchio_frames;

/// The matrices a derivative function returns, each row-major.
fn call(traced: &[Traced], name: &str, args: &[&[f64]], n: usize) -> Vec<Vec<f64>> {
    let t = traced
        .iter()
        .find(|t| t.name == name)
        .unwrap_or_else(|| panic!("no function {name}"));
    let flat = t.call(args).expect("no guards");
    flat.chunks(n * n).map(<[f64]>::to_vec).collect()
}

/// Row-major Jacobian of `f` at `x` by central differences, step `h` relative to `x`.
fn central(f: impl Fn(&[f64]) -> Vec<f64>, x: &[f64], h: f64) -> Vec<f64> {
    let n = x.len();
    let columns: Vec<Vec<f64>> = (0..n)
        .map(|j| {
            let step = h * x[j].abs().max(1.0);
            let (mut plus, mut minus) = (x.to_vec(), x.to_vec());
            plus[j] += step;
            minus[j] -= step;
            f(&plus)
                .iter()
                .zip(f(&minus))
                .map(|(p, m)| (p - m) / (2.0 * step))
                .collect()
        })
        .collect();
    let rows = columns[0].len();
    (0..rows)
        .flat_map(|i| columns.iter().map(move |c| c[i]))
        .collect()
}

/// Row-major entries of a reference matrix.
fn flat(m: &nalgebra::DMatrix<f64>) -> Vec<f64> {
    m.row_iter()
        .flat_map(|r| r.iter().copied().collect::<Vec<_>>())
        .collect()
}

fn check(robot: &Robot, seed: u64) {
    let traced = dyngen::System::Robot(robot.clone()).trace();
    let n = robot.dof();
    let mut rng = Rng::new(seed);
    let q = random_q(robot, &mut rng);
    // Away from rest, where Coulomb friction's sign law has no derivative.
    let qd: Vec<f64> = rng
        .vector(n, 0.5, 2.0)
        .iter()
        .map(|v| if rng.uniform(0.0, 1.0) < 0.5 { -v } else { *v })
        .collect();
    let qdd = rng.vector(n, -5.0, 5.0);
    let tau = rng.vector(n, -10.0, 10.0);
    let w = |f: &str| format!("{}: {f}", robot.name);
    let id = call(&traced, "inverse_dynamics_derivatives", &[&q, &qd, &qdd], n);
    let (dq, dqd) = r::inverse_dynamics_derivatives(robot, &q, &qd, &qdd);
    assert_close(&w("dtau/dq vs reference"), &id[0], &flat(&dq), 1e-9);
    assert_close(&w("dtau/dqd vs reference"), &id[1], &flat(&dqd), 1e-9);
    let tau_of =
        |q: &[f64], qd: &[f64]| r::inverse_dynamics(robot, q, qd, &qdd).as_slice().to_vec();
    assert_close(
        &w("dtau/dq"),
        &id[0],
        &central(|x| tau_of(x, &qd), &q, 1e-6),
        1e-6,
    );
    assert_close(
        &w("dtau/dqd"),
        &id[1],
        &central(|x| tau_of(&q, x), &qd, 1e-6),
        1e-6,
    );
    let fd = call(&traced, "forward_dynamics_derivatives", &[&q, &qd, &tau], n);
    let (dq, dqd, minv) =
        r::forward_dynamics_derivatives(robot, &q, &qd, &tau).expect("M positive definite");
    assert_close(&w("dqdd/dq vs reference"), &fd[0], &flat(&dq), 1e-9);
    assert_close(&w("dqdd/dqd vs reference"), &fd[1], &flat(&dqd), 1e-9);
    assert_close(&w("M^-1 vs reference"), &fd[2], &flat(&minv), 1e-9);
    let qdd_of = |q: &[f64], qd: &[f64], tau: &[f64]| {
        r::forward_dynamics(robot, q, qd, tau)
            .expect("M positive definite")
            .as_slice()
            .to_vec()
    };
    assert_close(
        &w("dqdd/dq"),
        &fd[0],
        &central(|x| qdd_of(x, &qd, &tau), &q, 1e-6),
        1e-5,
    );
    assert_close(
        &w("dqdd/dqd"),
        &fd[1],
        &central(|x| qdd_of(&q, x, &tau), &qd, 1e-6),
        1e-5,
    );
    let m = r::mass_matrix(robot, &q);
    let minv = nalgebra::DMatrix::from_row_slice(n, n, &fd[2]);
    let identity = nalgebra::DMatrix::<f64>::identity(n, n);
    assert_close(
        &w("M^-1 M"),
        (minv * m).as_slice(),
        identity.as_slice(),
        1e-9,
    );
}

#[test]
fn derivatives_of_every_bundled_robot_agree_with_the_reference() {
    let paths = dyngen_examples::bundled_robots();
    for (k, path) in paths.iter().enumerate() {
        check(&load(path), k as u64);
    }
}

#[test]
fn derivatives_of_two_hundred_random_trees_agree_with_the_reference() {
    for seed in 0..200 {
        let robot = load_text("random.toml", &random_robot_toml(seed, 8));
        check(&robot, seed);
    }
}

/// Pinocchio ignores URDF friction, so the robots are compared without it; rows and columns
/// are matched to joints by name.
#[test]
fn derivatives_agree_with_pinocchio() {
    for fixture in pinocchio_frames::fixtures("frames") {
        let (json, theirs) = (&fixture.json, &fixture.theirs);
        let mut robot = fixture.robot.clone();
        for j in &mut robot.joints {
            j.actuator.viscous = 0.0;
            j.actuator.coulomb = 0.0;
        }
        let traced = dyngen::System::Robot(robot.clone()).trace();
        let n = robot.dof();
        let vector = |v: &serde_json::Value| fixture.vector(v);
        let matrix = |v: &serde_json::Value| -> Vec<f64> {
            (0..n)
                .flat_map(|i| (0..n).map(move |j| (i, j)))
                .map(|(i, j)| v[theirs[i]][theirs[j]].as_f64().unwrap())
                .collect()
        };
        for state in json["states"].as_array().unwrap() {
            let (q, qd) = (vector(&state["q"]), vector(&state["v"]));
            let (qdd, tau) = (vector(&state["a"]), vector(&state["tau"]));
            let w = |f: &str| format!("{}: {f}", robot.name);
            let id = call(&traced, "inverse_dynamics_derivatives", &[&q, &qd, &qdd], n);
            let rnea = &state["rnea_derivatives"];
            assert_close(&w("dtau/dq"), &id[0], &matrix(&rnea["dtau_dq"]), 1e-10);
            assert_close(&w("dtau/dqd"), &id[1], &matrix(&rnea["dtau_dv"]), 1e-10);
            let fd = call(&traced, "forward_dynamics_derivatives", &[&q, &qd, &tau], n);
            let aba = &state["aba_derivatives"];
            assert_close(&w("dqdd/dq"), &fd[0], &matrix(&aba["ddq_dq"]), 1e-10);
            assert_close(&w("dqdd/dqd"), &fd[1], &matrix(&aba["ddq_dv"]), 1e-10);
            assert_close(&w("M^-1"), &fd[2], &matrix(&aba["Minv"]), 1e-10);
            let (dq, dqd) = r::inverse_dynamics_derivatives(&robot, &q, &qd, &qdd);
            let reference = |f: &str| format!("{}: reference {f}", robot.name);
            assert_close(
                &reference("dtau/dq"),
                &flat(&dq),
                &matrix(&rnea["dtau_dq"]),
                1e-10,
            );
            assert_close(
                &reference("dtau/dqd"),
                &flat(&dqd),
                &matrix(&rnea["dtau_dv"]),
                1e-10,
            );
            let (dq, dqd, minv) = r::forward_dynamics_derivatives(&robot, &q, &qd, &tau)
                .expect("M positive definite");
            assert_close(
                &reference("dqdd/dq"),
                &flat(&dq),
                &matrix(&aba["ddq_dq"]),
                1e-10,
            );
            assert_close(
                &reference("dqdd/dqd"),
                &flat(&dqd),
                &matrix(&aba["ddq_dv"]),
                1e-10,
            );
            assert_close(
                &reference("M^-1"),
                &flat(&minv),
                &matrix(&aba["Minv"]),
                1e-10,
            );
        }
    }
}
