// The path form: the expanded functions agree with the reference interpreter.
dyngen_macros::robot!("robots/two_link.toml");

fn main() {
    let robot = dyngen::load_str(std::path::Path::new("two_link.toml"), include_str!("../robots/two_link.toml"))
        .expect("valid")
        .system.robot().cloned().expect("a robot");
    let mut rng = dyngen::random::Rng::new(3);
    for _ in 0..50 {
        let q = [rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)];
        let qd = [rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)];
        let qdd = [rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0)];
        let tau = two_link::inverse_dynamics(&q, &qd, &qdd);
        let want = dyngen::reference::inverse_dynamics(&robot, &q, &qd, &qdd);
        let m = two_link::mass_matrix(&q);
        let want_m = dyngen::reference::mass_matrix(&robot, &q);
        for i in 0..2 {
            assert!((tau[i] - want[i]).abs() <= 1e-9 * want[i].abs().max(1.0));
            for j in 0..2 {
                assert!((m[i][j] - want_m[(i, j)]).abs() <= 1e-9 * want_m[(i, j)].abs().max(1.0));
            }
        }
        let qdd_back = two_link::forward_dynamics(&q, &qd, &tau);
        for i in 0..2 {
            assert!((qdd_back[i] - qdd[i]).abs() <= 1e-9 * qdd[i].abs().max(1.0));
        }
    }
    assert_eq!(two_link::JOINT_NAMES, ["shoulder", "elbow"]);
    assert_eq!(two_link::joint::ELBOW, 1);
}
