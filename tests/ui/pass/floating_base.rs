// `base = floating`: a free body with a swinging arm, checked against the reference.
const FLYER: &str = r#"
[robot]
name = "flyer"
[[link]]
name = "body"
mass = 3.0
com = [0.05, 0, 0]
inertia = { ixx = 0.05, iyy = 0.04, izz = 0.03 }
[[link]]
name = "arm"
mass = 0.5
com = [0, 0, -0.2]
inertia = { ixx = 0.004, iyy = 0.004, izz = 0.001 }
[[joint]]
name = "swing"
type = "revolute"
parent = "body"
child = "arm"
origin = { xyz = [0.1, 0, 0] }
axis = [0, 1, 0]
"#;

dyngen_macros::robot!(toml = r#"
[robot]
name = "flyer"
[[link]]
name = "body"
mass = 3.0
com = [0.05, 0, 0]
inertia = { ixx = 0.05, iyy = 0.04, izz = 0.03 }
[[link]]
name = "arm"
mass = 0.5
com = [0, 0, -0.2]
inertia = { ixx = 0.004, iyy = 0.004, izz = 0.001 }
[[joint]]
name = "swing"
type = "revolute"
parent = "body"
child = "arm"
origin = { xyz = [0.1, 0, 0] }
axis = [0, 1, 0]
"#, base = floating);

fn main() {
    let options = dyngen::LoadOptions { floating_base: true, ..Default::default() };
    let robot = dyngen::load_str_with(std::path::Path::new("flyer.toml"), FLYER, &options)
        .expect("valid")
        .system
        .robot()
        .cloned()
        .expect("a robot");
    assert_eq!((flyer::NQ, flyer::NV), (8, 7));
    let half = 0.5f64.sqrt();
    let q = [0.1, -0.2, 0.3, 0.0, half, 0.0, half, 0.4];
    let v = [0.3, -0.1, 0.2, 0.5, -0.4, 0.1, 1.2];
    let a = [1.0, 0.5, -0.3, 0.2, 0.1, -0.6, 2.0];
    let tau = flyer::inverse_dynamics(&q, &v, &a);
    let want = dyngen::reference::floating::inverse_dynamics(&robot, &q, &v, &a);
    for (t, w) in tau.iter().zip(want.iter()) {
        assert!((t - w).abs() <= 1e-9 * w.abs().max(1.0), "{t} {w}");
    }
    let back = flyer::forward_dynamics(&q, &v, &tau);
    for (b, a) in back.iter().zip(&a) {
        assert!((b - a).abs() <= 1e-9);
    }
    let next = flyer::integrate(&q, &v, 0.01);
    let step = flyer::difference(&q, &next);
    for (s, v) in step.iter().zip(&v) {
        assert!((s - v * 0.01).abs() <= 1e-12);
    }
}
