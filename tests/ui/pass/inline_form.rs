// The inline form, with a module name: a pendulum, checked against the reference.
const PENDULUM: &str = r#"
[robot]
name = "pendulum"
[[link]]
name = "base"
[[link]]
name = "bob"
mass = 1.5
com = [0, 0, -0.5]
inertia = { ixx = 0.01, iyy = 0.01, izz = 0.001 }
[[joint]]
name = "swing"
type = "continuous"
parent = "base"
child = "bob"
axis = [0, 1, 0]
"#;

dyngen_macros::robot!(toml = r#"
[robot]
name = "pendulum"
[[link]]
name = "base"
[[link]]
name = "bob"
mass = 1.5
com = [0, 0, -0.5]
inertia = { ixx = 0.01, iyy = 0.01, izz = 0.001 }
[[joint]]
name = "swing"
type = "continuous"
parent = "base"
child = "bob"
axis = [0, 1, 0]
"#, module = swinging);

fn main() {
    let robot = dyngen::load_str(std::path::Path::new("pendulum.toml"), PENDULUM).expect("valid").system.robot().cloned().expect("a robot");
    for k in 0..40 {
        let q = [-3.0 + 0.15 * k as f64];
        let g = swinging::gravity(&q);
        let want = dyngen::reference::gravity(&robot, &q);
        assert!((g[0] - want[0]).abs() <= 1e-9 * want[0].abs().max(1.0));
        let e = swinging::kinetic_energy(&q, &[0.7]) + swinging::potential_energy(&q);
        let want_e = dyngen::reference::kinetic_energy(&robot, &q, &[0.7]) + dyngen::reference::potential_energy(&robot, &q);
        assert!((e - want_e).abs() <= 1e-9 * want_e.abs().max(1.0));
    }
}
