//! The reference interpreter against textbook closed forms, derived here by hand from the
//! parameters written in each test's description.

use dyngen::reference as r;
use dyngen_tests::{Rng, assert_close, load, load_text};

const G: f64 = 9.81;

/// Planar 2R in the x-y plane, joints about z, gravity along -y, gears and rotors on both.
#[test]
fn planar_2r_with_rotors_and_gears() {
    let (l1, lc1, lc2, m1, m2, i1, i2) = (0.9, 0.4, 0.35, 3.0, 2.0, 0.05, 0.03);
    let (n1, n2, ir1, ir2) = (50.0, -80.0, 2e-5, 1.5e-5);
    let text = format!(
        r#"
[robot]
name = "planar"
gravity = [0, -{G}, 0]
[[link]]
name = "base"
[[link]]
name = "a"
mass = {m1}
com = [{lc1}, 0, 0]
inertia = {{ ixx = 0.01, iyy = 0.045, izz = {i1} }}
[[link]]
name = "b"
mass = {m2}
com = [{lc2}, 0, 0]
inertia = {{ ixx = 0.01, iyy = 0.025, izz = {i2} }}
[[joint]]
name = "j1"
type = "revolute"
parent = "base"
child = "a"
actuator = {{ gear_ratio = {n1}, rotor_inertia = {ir1} }}
[[joint]]
name = "j2"
type = "continuous"
parent = "a"
child = "b"
origin = {{ xyz = [{l1}, 0, 0] }}
actuator = {{ gear_ratio = {n2}, rotor_inertia = {ir2} }}
"#
    );
    let robot = load_text("planar.toml", &text);
    let mut rng = Rng::new(1);
    for _ in 0..20 {
        let q = rng.vector(2, -3.0, 3.0);
        let qd = rng.vector(2, -2.0, 2.0);
        let (c2, s2) = (q[1].cos(), q[1].sin());
        let m11 = i1
            + i2
            + m1 * lc1 * lc1
            + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2)
            + n1 * n1 * ir1;
        let m12 = i2 + m2 * (lc2 * lc2 + l1 * lc2 * c2);
        let m22 = i2 + m2 * lc2 * lc2 + n2 * n2 * ir2;
        let m = r::mass_matrix(&robot, &q);
        assert_close("M", m.as_slice(), &[m11, m12, m12, m22], 1e-13);
        let h = -m2 * l1 * lc2 * s2;
        let c = r::coriolis_matrix(&robot, &q, &qd);
        // Column-major, as nalgebra stores it.
        assert_close(
            "C",
            c.as_slice(),
            &[h * qd[1], -h * qd[0], h * (qd[0] + qd[1]), 0.0],
            1e-13,
        );
        let c1 = q[0].cos();
        let c12 = (q[0] + q[1]).cos();
        let g = r::gravity(&robot, &q);
        assert_close(
            "G",
            g.as_slice(),
            &[
                (m1 * lc1 + m2 * l1) * G * c1 + m2 * lc2 * G * c12,
                m2 * lc2 * G * c12,
            ],
            1e-13,
        );
    }
}

/// Paper 004's RRP SCARA written with symbolic parameters: two vertical revolute joints and a
/// vertical quill. H11 = a + 2b cos q2, H12 = c + b cos q2, H22 = const, H33 = quill mass,
/// h as printed in the paper, G3 = -quill weight (it slides downwards).
#[test]
fn scara_rrp_structure_of_paper_004() {
    let (l1, l2, d1, d2, m1, m2, m3) = (0.4, 0.35, 0.2, 0.225, 5.0, 10.0, 1.15);
    let (i1, i2, i3, mr2) = (0.3, 0.3, 0.002, 1.0);
    let (n1, n2, ir) = (100.0, 110.0, 4.5e-4);
    let text = format!(
        r#"
[robot]
name = "rrp"
[[link]]
name = "base"
[[link]]
name = "arm1"
mass = {m1}
com = [{d1}, 0, 0]
inertia = {{ ixx = 0.01, iyy = 0.3, izz = {i1} }}
[[link]]
name = "arm2"
mass = {m2}
com = [{d2}, 0, 0]
inertia = {{ ixx = 0.01, iyy = 0.3, izz = {i2} }}
[[link]]
name = "quill"
mass = {m3}
com = [0, 0, -0.1]
inertia = {{ ixx = 0.004, iyy = 0.004, izz = {i3} }}
[[load]]
link = "arm1"
mass = {mr2}
com = [{l1}, 0, 0]
[[joint]]
name = "q1"
type = "revolute"
parent = "base"
child = "arm1"
origin = {{ xyz = [0, 0, 0.8] }}
actuator = {{ gear_ratio = {n1}, rotor_inertia = {ir} }}
[[joint]]
name = "q2"
type = "revolute"
parent = "arm1"
child = "arm2"
origin = {{ xyz = [{l1}, 0, 0] }}
actuator = {{ gear_ratio = {n2}, rotor_inertia = {ir} }}
[[joint]]
name = "q3"
type = "prismatic"
parent = "arm2"
child = "quill"
origin = {{ xyz = [{l2}, 0, 0] }}
axis = [0, 0, -1]
"#
    );
    let robot = load_text("rrp.toml", &text);
    // Lagrange by hand: the quill is a point on the axis at distance l2 from joint 2.
    let a = i1
        + m1 * d1 * d1
        + mr2 * l1 * l1
        + n1 * n1 * ir
        + i2
        + m2 * (l1 * l1 + d2 * d2)
        + i3
        + m3 * (l1 * l1 + l2 * l2);
    let b = m2 * l1 * d2 + m3 * l1 * l2;
    let c = i2 + m2 * d2 * d2 + i3 + m3 * l2 * l2;
    let h22 = c + n2 * n2 * ir;
    let mut rng = Rng::new(2);
    for _ in 0..20 {
        let q = [
            rng.uniform(-3.0, 3.0),
            rng.uniform(-3.0, 3.0),
            rng.uniform(0.0, 0.2),
        ];
        let qd = rng.vector(3, -2.0, 2.0);
        let (c2, s2) = (q[1].cos(), q[1].sin());
        let m = r::mass_matrix(&robot, &q);
        let expect = [
            a + 2.0 * b * c2,
            c + b * c2,
            0.0,
            c + b * c2,
            h22,
            0.0,
            0.0,
            0.0,
            m3,
        ];
        assert_close("H", m.as_slice(), &expect, 1e-13);
        let h = r::coriolis_matrix(&robot, &q, &qd) * nalgebra::DVector::from_column_slice(&qd);
        let paper = [
            -2.0 * b * s2 * qd[0] * qd[1] - b * s2 * qd[1] * qd[1],
            b * s2 * qd[0] * qd[0],
            0.0,
        ];
        assert_close("h", h.as_slice(), &paper, 1e-13);
        // The quill slides down (axis -z), so gravity helps it: G3 = dV/dq3 = -m3 g.
        assert_close(
            "G",
            r::gravity(&robot, &q).as_slice(),
            &[0.0, 0.0, -m3 * G],
            1e-13,
        );
    }
}

/// The bundled RRP SCARA has the paper's structure too (constants fitted at two angles).
#[test]
fn bundled_scara_rrp_has_the_structure_of_paper_004() {
    let robot = load(&dyngen_examples::robots_dir().join("scara_rrp.toml"));
    let at = |q2: f64| r::mass_matrix(&robot, &[0.3, q2, 0.05]);
    let (m0, m90) = (at(0.0), at(std::f64::consts::FRAC_PI_2));
    let b = m0[(0, 1)] - m90[(0, 1)];
    let (a, c) = (m90[(0, 0)], m90[(0, 1)]);
    assert!(b > 0.0);
    let mut rng = Rng::new(3);
    for _ in 0..10 {
        let q = [
            rng.uniform(-2.0, 2.0),
            rng.uniform(-2.0, 2.0),
            rng.uniform(0.0, 0.1),
        ];
        let m = r::mass_matrix(&robot, &q);
        let c2 = q[1].cos();
        assert_close("H11", &[m[(0, 0)]], &[a + 2.0 * b * c2], 1e-12);
        assert_close("H12", &[m[(0, 1)]], &[c + b * c2], 1e-12);
        assert_close("H22", &[m[(1, 1)]], &[m0[(1, 1)]], 1e-12);
        assert_close("H13 H23", &[m[(0, 2)], m[(1, 2)]], &[0.0, 0.0], 1e-12);
        assert_close("H33", &[m[(2, 2)]], &[m0[(2, 2)]], 1e-12);
    }
}

/// A polar R-P arm: a vertical revolute joint carrying a horizontal prismatic boom.
/// M = diag(I1 + I2 + m2 r^2, m2 + n^2 Ir), C = m2 r [[qd2, qd1], [-qd1, 0]], G = 0.
#[test]
fn revolute_prismatic_polar_arm() {
    let (i1, i2, m2, r0, n, ir) = (0.2, 0.05, 3.0, 0.3, 40.0, 1e-4);
    let text = format!(
        r#"
[robot]
name = "polar"
[[link]]
name = "base"
[[link]]
name = "turret"
mass = 4.0
inertia = {{ ixx = 0.15, iyy = 0.15, izz = {i1} }}
[[link]]
name = "boom"
mass = {m2}
com = [{r0}, 0, 0]
inertia = {{ ixx = 0.03, iyy = 0.03, izz = {i2} }}
[[joint]]
name = "turn"
type = "revolute"
parent = "base"
child = "turret"
[[joint]]
name = "reach"
type = "prismatic"
parent = "turret"
child = "boom"
axis = [2, 0, 0]
actuator = {{ gear_ratio = {n}, rotor_inertia = {ir} }}
"#
    );
    let robot = load_text("polar.toml", &text);
    let mut rng = Rng::new(4);
    for _ in 0..20 {
        let q = [rng.uniform(-3.0, 3.0), rng.uniform(-0.2, 0.5)];
        let qd = rng.vector(2, -2.0, 2.0);
        let rr = r0 + q[1];
        let m = r::mass_matrix(&robot, &q);
        assert_close(
            "M",
            m.as_slice(),
            &[i1 + i2 + m2 * rr * rr, 0.0, 0.0, m2 + n * n * ir],
            1e-13,
        );
        let c = r::coriolis_matrix(&robot, &q, &qd);
        assert_close(
            "C",
            c.as_slice(),
            &[m2 * rr * qd[1], -m2 * rr * qd[0], m2 * rr * qd[0], 0.0],
            1e-13,
        );
        assert_close("G", r::gravity(&robot, &q).as_slice(), &[0.0, 0.0], 1e-13);
    }
}

/// One prismatic joint along an oblique, unnormalised axis under gravity, with friction:
/// tau = (m + n^2 Ir) qdd - m g . u + b qd + Fc sign(qd).
#[test]
fn single_oblique_prismatic_joint_with_friction() {
    let text = r#"
[robot]
name = "slider"
[[link]]
name = "base"
[[link]]
name = "carriage"
mass = 2.5
inertia = { ixx = 0.01, iyy = 0.01, izz = 0.01 }
[[joint]]
name = "slide"
type = "prismatic"
parent = "base"
child = "carriage"
axis = [1, 0, 1]
actuator = { gear_ratio = 10, rotor_inertia = 0.002, viscous = 3.0, coulomb = 0.5 }
"#;
    let robot = load_text("slider.toml", text);
    let u = 1.0 / 2f64.sqrt();
    let mass = 2.5 + 100.0 * 0.002;
    for (qd, qdd, sign) in [(0.7, 1.3, 1.0), (-0.4, -2.0, -1.0), (0.0, 0.5, 0.0)] {
        let tau = r::inverse_dynamics(&robot, &[0.2], &[qd], &[qdd]);
        let expect = mass * qdd + 2.5 * G * u + 3.0 * qd + 0.5 * sign;
        assert_close("tau", tau.as_slice(), &[expect], 1e-13);
    }
    assert_close(
        "V",
        &[r::potential_energy(&robot, &[0.2])],
        &[2.5 * G * 0.2 * u],
        1e-13,
    );
}

/// Standard and modified DH describe the same planar arm; both give the 2R closed form.
#[test]
fn dh_conventions_agree_with_the_closed_form() {
    let standard = r#"
[robot]
name = "dh_std"
gravity = [0, -9.81, 0]
[[link]]
name = "base"
[[link]]
name = "a"
mass = 2.0
com = [-0.25, 0, 0]
inertia = { ixx = 0.001, iyy = 0.04, izz = 0.04 }
[[link]]
name = "b"
mass = 1.0
com = [-0.2, 0, 0]
inertia = { ixx = 0.001, iyy = 0.02, izz = 0.02 }
[[joint]]
name = "j1"
type = "revolute"
parent = "base"
child = "a"
dh = { convention = "standard", a = 0.5, alpha = 0 }
[[joint]]
name = "j2"
type = "revolute"
parent = "a"
child = "b"
dh = { convention = "standard", a = "400 mm", alpha = "0 deg" }
"#;
    let modified = r#"
[robot]
name = "dh_mod"
gravity = [0, -9.81, 0]
[[link]]
name = "base"
[[link]]
name = "a"
mass = 2.0
com = [0.25, 0, 0]
inertia = { ixx = 0.001, iyy = 0.04, izz = 0.04 }
[[link]]
name = "b"
mass = 1.0
com = [0.2, 0, 0]
inertia = { ixx = 0.001, iyy = 0.02, izz = 0.02 }
[[joint]]
name = "j1"
type = "revolute"
parent = "base"
child = "a"
dh = { convention = "modified", a = 0, alpha = 0 }
[[joint]]
name = "j2"
type = "revolute"
parent = "a"
child = "b"
dh = { convention = "modified", a = 0.5, alpha = 0 }
"#;
    let (l1, lc1, lc2, m1, m2, i1, i2) = (0.5, 0.25, 0.2, 2.0, 1.0, 0.04, 0.02);
    for text in [standard, modified] {
        let robot = load_text("dh.toml", text);
        for q in [[0.3f64, -1.1], [2.0, 0.4], [-0.7, 2.9]] {
            let c2 = q[1].cos();
            let m11 = i1 + i2 + m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2);
            let m12 = i2 + m2 * (lc2 * lc2 + l1 * lc2 * c2);
            let m22 = i2 + m2 * lc2 * lc2;
            assert_close(
                &robot.name,
                r::mass_matrix(&robot, &q).as_slice(),
                &[m11, m12, m12, m22],
                1e-13,
            );
            let (c1, c12) = (q[0].cos(), (q[0] + q[1]).cos());
            let g = [
                (m1 * lc1 + m2 * l1) * G * c1 + m2 * lc2 * G * c12,
                m2 * lc2 * G * c12,
            ];
            assert_close(&robot.name, r::gravity(&robot, &q).as_slice(), &g, 1e-13);
        }
    }
}
