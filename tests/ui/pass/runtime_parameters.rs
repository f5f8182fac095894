// parameters = runtime: every function the inertias enter takes `params` first; with PARAMS
// it is the described robot, and with the second body twice as heavy it is that robot.
dyngen_macros::robot!("robots/two_link.toml", parameters = runtime, module = two_link_rt);

fn main() {
    let robot = dyngen::load_str(std::path::Path::new("two_link.toml"), include_str!("../robots/two_link.toml"))
        .expect("valid")
        .system.robot().cloned().expect("a robot");
    let mut heavy = robot.clone();
    heavy.joints[1].body.mass *= 2.0;
    heavy.joints[1].body.inertia = heavy.joints[1].body.inertia.map(|r| r.map(|x| 2.0 * x));
    let mut doubled = two_link_rt::PARAMS;
    for p in &mut doubled[10..20] {
        *p *= 2.0;
    }
    let mut rng = dyngen::random::Rng::new(5);
    for _ in 0..50 {
        let q = [rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)];
        let qd = [rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)];
        let qdd = [rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0)];
        for (params, described) in [(two_link_rt::PARAMS, &robot), (doubled, &heavy)] {
            let tau = two_link_rt::inverse_dynamics(&params, &q, &qd, &qdd);
            let want = dyngen::reference::inverse_dynamics(described, &q, &qd, &qdd);
            let scale = want.amax().max(1.0);
            for i in 0..2 {
                assert!((tau[i] - want[i]).abs() <= 1e-12 * scale, "{} vs {}", tau[i], want[i]);
            }
        }
        // The regressors keep their signatures.
        let y = two_link_rt::regressor(&q, &qd, &qdd);
        assert_eq!(y.len(), two_link_rt::DOF);
    }
}
