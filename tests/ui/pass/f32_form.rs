// scalar = f32: single-precision functions, within 1e-5 relative of the f64 reference here.
dyngen_macros::robot!("robots/two_link.toml", scalar = f32, module = two_link_f32);

fn main() {
    let robot = dyngen::load_str(std::path::Path::new("two_link.toml"), include_str!("../robots/two_link.toml"))
        .expect("valid")
        .system.robot().cloned().expect("a robot");
    let mut rng = dyngen::random::Rng::new(4);
    for _ in 0..50 {
        let q = [rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)];
        let qd = [rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)];
        let qdd = [rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0)];
        let narrow = |v: [f64; 2]| v.map(|x| x as f32);
        let tau: [f32; 2] = two_link_f32::inverse_dynamics(&narrow(q), &narrow(qd), &narrow(qdd));
        let want = dyngen::reference::inverse_dynamics(&robot, &q, &qd, &qdd);
        let scale = want.amax().max(1.0);
        for i in 0..2 {
            assert!((f64::from(tau[i]) - want[i]).abs() <= 1e-5 * scale, "{} vs {}", tau[i], want[i]);
        }
    }
}
