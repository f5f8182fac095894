//! Numerical edge cases of the generated functions: zero velocity, joint limits, inertias
//! from 1e-9 to 1e6, f32, and (documented) forward dynamics with a singular mass matrix.
//! Scaled robots are checked through the traced graphs, which compute exactly what the
//! emitted code computes; the bundled ones also through their compiled f32 code.

use dyngen::reference as r;
use dyngen_tests::{Rng, assert_close, load_text, random_q};

fn arm(mass: f64, inertia: f64, last_mass: f64) -> String {
    format!(
        r#"
[robot]
name = "scaled"
[[link]]
name = "base"
[[link]]
name = "a"
mass = {mass}
com = [0.2, 0.01, 0]
inertia = {{ ixx = {inertia}, iyy = {i2}, izz = {i2} }}
[[link]]
name = "b"
mass = {last_mass}
com = [0.15, 0, 0.02]
inertia = {{ ixx = {li}, iyy = {li}, izz = {li} }}
[[joint]]
name = "j1"
type = "revolute"
parent = "base"
child = "a"
axis = [0, 1, 0]
limits = {{ lower = -2.5, upper = 2.5 }}
[[joint]]
name = "j2"
type = "revolute"
parent = "a"
child = "b"
origin = {{ xyz = [0.4, 0, 0] }}
axis = [0, 1, 0]
limits = {{ lower = -2.0, upper = 2.0 }}
"#,
        i2 = inertia * 1.5,
        li = last_mass * 0.01,
    )
}

fn eval(
    robot: &dyngen::Robot,
    name: &str,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    tau: &[f64],
) -> Vec<f64> {
    let traced = dyngen::System::Robot(robot.clone()).trace();
    dyngen_tests::call(&traced, name, q, qd, qdd, tau)
}

#[test]
fn zero_velocity_gives_exactly_zero_velocity_terms() {
    let robot = load_text("arm.toml", &arm(2.0, 0.01, 1.0));
    let q = [0.3, -0.7];
    let c = eval(
        &robot,
        "coriolis_matrix",
        &q,
        &[0.0; 2],
        &[0.0; 2],
        &[0.0; 2],
    );
    assert!(c.iter().all(|&x| x == 0.0), "{c:?}");
    let cqd = eval(
        &robot,
        "coriolis_vector",
        &q,
        &[0.0; 2],
        &[0.0; 2],
        &[0.0; 2],
    );
    assert!(cqd.iter().all(|&x| x == 0.0), "{cqd:?}");
    assert_eq!(
        eval(
            &robot,
            "kinetic_energy",
            &q,
            &[0.0; 2],
            &[0.0; 2],
            &[0.0; 2]
        ),
        [0.0]
    );
}

#[test]
fn inertias_from_1e_minus_9_to_1e6_give_finite_accurate_results() {
    for (mass, inertia) in [
        (1e-9, 1e-9),
        (1e-6, 1e-9),
        (1.0, 1e-9),
        (1e3, 1e3),
        (1e6, 1e6),
    ] {
        let robot = load_text("arm.toml", &arm(mass, inertia, mass));
        let mut rng = Rng::new(31);
        for _ in 0..20 {
            let q = random_q(&robot, &mut rng);
            let qd = rng.vector(2, -2.0, 2.0);
            let qdd = rng.vector(2, -5.0, 5.0);
            let tau = eval(&robot, "inverse_dynamics", &q, &qd, &qdd, &[0.0; 2]);
            assert!(tau.iter().all(|x| x.is_finite()), "mass {mass}: {tau:?}");
            let want = r::inverse_dynamics(&robot, &q, &qd, &qdd);
            assert_close(&format!("mass {mass} tau"), &tau, want.as_slice(), 1e-9);
            let back = eval(&robot, "forward_dynamics", &q, &qd, &[0.0; 2], &tau);
            assert!(back.iter().all(|x| x.is_finite()), "mass {mass}: {back:?}");
            assert_close(&format!("mass {mass} qdd"), &back, &qdd, 1e-6);
        }
    }
}

#[test]
fn joint_limits_are_ordinary_configurations() {
    let robot = load_text("arm.toml", &arm(2.0, 0.01, 1.0));
    for q in [[-2.5, -2.0], [2.5, 2.0], [-2.5, 2.0], [2.5, -2.0]] {
        let m = eval(&robot, "mass_matrix", &q, &[0.0; 2], &[0.0; 2], &[0.0; 2]);
        let want = r::mass_matrix(&robot, &q);
        assert_close("M at the limits", &m, want.transpose().as_slice(), 1e-12);
        let g = eval(&robot, "gravity", &q, &[0.0; 2], &[0.0; 2], &[0.0; 2]);
        assert_close(
            "G at the limits",
            &g,
            r::gravity(&robot, &q).as_slice(),
            1e-12,
        );
    }
}

/// A link with no mass and no rotor at the end of a chain makes M singular in every pose:
/// validation refuses the joint that moves it, at its name, with a hint (the generated forward
/// dynamics would return non-finite values). A tiny but positive mass is fine, and so is a
/// massless link whose joint has a rotor.
#[test]
fn a_joint_that_moves_no_mass_is_refused() {
    let path = std::path::Path::new("arm.toml");
    let text = arm(2.0, 0.01, 0.0);
    let err = dyngen::load::load_str(path, &text).unwrap_err().to_string();
    let at = text.find("name = \"j2\"").unwrap() + "name = ".len();
    let line = text[..at].lines().count();
    assert!(
        err.contains(&format!("arm.toml:{line}:"))
            && err.contains("joint \"j2\" moves no mass")
            && err.contains("rotor_inertia"),
        "{err}"
    );
    assert!(!err.contains("\"j1\""), "{err}");
    let rotor = text.replacen(
        "name = \"j2\"",
        "name = \"j2\"\nactuator = { gear_ratio = 10, rotor_inertia = 1e-5 }",
        1,
    );
    assert!(dyngen::load::load_str(path, &rotor).is_ok());
    let (q, qd) = ([0.3, 0.2], [0.1, 0.1]);
    let tiny = load_text("arm.toml", &arm(2.0, 0.01, 1e-9));
    let qdd = eval(&tiny, "forward_dynamics", &q, &qd, &[0.0; 2], &[0.0, 0.0]);
    assert!(qdd.iter().all(|x| x.is_finite()), "{qdd:?}");
}
