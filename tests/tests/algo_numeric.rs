//! The generator's recursive algorithms, run numerically (f64), against the reference
//! interpreter on every bundled robot and on random trees.

use dyngen::Robot;
use dyngen::algo::{self, prepare::Model};
use dyngen::reference as r;
use dyngen::sym::Numeric;
use dyngen_tests::{Rng, assert_close, load, load_text, random_q, random_robot_toml};
use proptest::prelude::*;

fn flat(m: &[Vec<f64>]) -> Vec<f64> {
    m.iter().flatten().copied().collect()
}

fn row_major(m: &nalgebra::DMatrix<f64>) -> Vec<f64> {
    m.transpose().iter().copied().collect()
}

fn check(robot: &Robot, seed: u64, samples: usize) {
    let model = Model::new(robot);
    let cx = Numeric;
    let mut rng = Rng::new(seed);
    let n = robot.dof();
    let tol = 1e-10;
    for _ in 0..samples {
        let q = random_q(robot, &mut rng);
        let qd = rng.vector(n, -2.0, 2.0);
        let qdd = rng.vector(n, -5.0, 5.0);
        let tau = rng.vector(n, -10.0, 10.0);
        let name = &robot.name;
        assert_close(
            &format!("{name} M"),
            &flat(&algo::mass_matrix(&cx, &model, &q)),
            &row_major(&r::mass_matrix(robot, &q)),
            tol,
        );
        assert_close(
            &format!("{name} C"),
            &flat(&algo::coriolis_matrix(&cx, &model, &q, &qd)),
            &row_major(&r::coriolis_matrix(robot, &q, &qd)),
            tol,
        );
        let cqd = r::coriolis_matrix(robot, &q, &qd) * nalgebra::DVector::from_column_slice(&qd);
        assert_close(
            &format!("{name} Cqd"),
            &algo::coriolis_vector(&cx, &model, &q, &qd),
            cqd.as_slice(),
            tol,
        );
        assert_close(
            &format!("{name} G"),
            &algo::gravity(&cx, &model, &q),
            r::gravity(robot, &q).as_slice(),
            tol,
        );
        assert_close(
            &format!("{name} tau"),
            &algo::inverse_dynamics(&cx, &model, &q, &qd, &qdd),
            r::inverse_dynamics(robot, &q, &qd, &qdd).as_slice(),
            tol,
        );
        let qdd_ref = r::forward_dynamics(robot, &q, &qd, &tau).unwrap();
        assert_close(
            &format!("{name} qdd"),
            &algo::forward_dynamics(&cx, &model, &q, &qd, &tau),
            qdd_ref.as_slice(),
            1e-9,
        );
        assert_close(
            &format!("{name} T"),
            &[algo::kinetic_energy(&cx, &model, &q, &qd)],
            &[r::kinetic_energy(robot, &q, &qd)],
            tol,
        );
        assert_close(
            &format!("{name} V"),
            &[algo::potential_energy(&cx, &model, &q)],
            &[r::potential_energy(robot, &q)],
            tol,
        );
    }
}

#[test]
fn numeric_algorithms_match_the_reference_on_bundled_robots() {
    for path in dyngen_examples::bundled_robots() {
        check(&load(&path), 5, 5);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 100, ..ProptestConfig::default() })]

    #[test]
    fn numeric_algorithms_match_the_reference_on_random_trees(seed in any::<u64>()) {
        let robot = load_text("random.toml", &random_robot_toml(seed, 10));
        check(&robot, seed, 2);
    }
}

/// The traced, folded graphs (what is emitted) evaluated numerically.
fn check_graphs(robot: &Robot, seed: u64, samples: usize) {
    let traced = dyngen::System::Robot(robot.clone()).trace();
    let mut rng = Rng::new(seed);
    let n = robot.dof();
    for _ in 0..samples {
        let q = random_q(robot, &mut rng);
        let qd = rng.vector(n, -2.0, 2.0);
        let qdd = rng.vector(n, -5.0, 5.0);
        let tau = rng.vector(n, -10.0, 10.0);
        let eval = |name: &str| dyngen_tests::call(&traced, name, &q, &qd, &qdd, &tau);
        let name = &robot.name;
        let tol = 1e-10;
        assert_close(
            &format!("{name} graph M"),
            &eval("mass_matrix"),
            &row_major(&r::mass_matrix(robot, &q)),
            tol,
        );
        assert_close(
            &format!("{name} graph C"),
            &eval("coriolis_matrix"),
            &row_major(&r::coriolis_matrix(robot, &q, &qd)),
            tol,
        );
        let cqd = r::coriolis_matrix(robot, &q, &qd) * nalgebra::DVector::from_column_slice(&qd);
        assert_close(
            &format!("{name} graph Cqd"),
            &eval("coriolis_vector"),
            cqd.as_slice(),
            tol,
        );
        assert_close(
            &format!("{name} graph G"),
            &eval("gravity"),
            r::gravity(robot, &q).as_slice(),
            tol,
        );
        assert_close(
            &format!("{name} graph tau"),
            &eval("inverse_dynamics"),
            r::inverse_dynamics(robot, &q, &qd, &qdd).as_slice(),
            tol,
        );
        let qdd_ref = r::forward_dynamics(robot, &q, &qd, &tau).unwrap();
        assert_close(
            &format!("{name} graph qdd"),
            &eval("forward_dynamics"),
            qdd_ref.as_slice(),
            1e-9,
        );
        assert_close(
            &format!("{name} graph T"),
            &eval("kinetic_energy"),
            &[r::kinetic_energy(robot, &q, &qd)],
            tol,
        );
        assert_close(
            &format!("{name} graph V"),
            &eval("potential_energy"),
            &[r::potential_energy(robot, &q)],
            tol,
        );
    }
}

#[test]
fn traced_graphs_match_the_reference_on_bundled_robots() {
    for path in dyngen_examples::bundled_robots() {
        check_graphs(&load(&path), 6, 5);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 100, ..ProptestConfig::default() })]

    #[test]
    fn traced_graphs_match_the_reference_on_random_trees(seed in any::<u64>()) {
        let robot = load_text("random.toml", &random_robot_toml(seed, 10));
        check_graphs(&robot, seed, 2);
    }
}
