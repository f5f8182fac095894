//! Paper 004's drive models: the generated state model against the reference interpreter,
//! its split into A(x) + B(x) u, analytic steady states of a DC motor and of a hydraulic
//! piston, the weight of the piston that M carries (one Lagrangian for M and G), and the
//! validation of drive tables.

use dyngen::reference;
use dyngen_tests::{Rng, assert_close, load, random_q};
use std::path::Path;

dyngen_macros::robot!("../examples/robots/daiv1.toml");

dyngen_macros::robot!("robots/motor_joint.toml");

dyngen_macros::robot!("robots/piston.toml");

dyngen_macros::robot!("robots/piston_arm.toml");

/// The piston robot's text, for the validation cases that edit it.
fn piston_text() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/piston.toml"))
        .unwrap()
}

/// Fixed-step RK4 on `x' = f(x)`.
fn rk4<const N: usize>(x: &mut [f64; N], dt: f64, f: impl Fn(&[f64; N]) -> [f64; N]) {
    let step = |x: &[f64; N], k: &[f64; N], s: f64| std::array::from_fn(|i| x[i] + s * k[i]);
    let k1 = f(x);
    let k2 = f(&step(x, &k1, dt / 2.0));
    let k3 = f(&step(x, &k2, dt / 2.0));
    let k4 = f(&step(x, &k3, dt));
    for i in 0..N {
        x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

#[test]
fn daiv1_state_model_matches_the_reference() {
    let robot = load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/robots/daiv1.toml"));
    assert_eq!(daiv1::STATE, 7);
    let mut rng = Rng::new(4);
    for _ in 0..50 {
        let q = random_q(&robot, &mut rng);
        let mut x = [0.0; daiv1::STATE];
        x[..3].copy_from_slice(&q);
        for v in &mut x[3..6] {
            *v = rng.uniform(-2.0, 2.0);
        }
        x[6] = rng.uniform(-5e6, 5e6);
        let u = [
            rng.uniform(-48.0, 48.0),
            rng.uniform(-48.0, 48.0),
            rng.uniform(-0.01, 0.01),
        ];
        let want = reference::state_derivative(&robot, &x, &u).expect("M is regular");
        let got = daiv1::state_derivative(&x, &u);
        assert_close("state_derivative", &got, want.as_slice(), 1e-9);

        let drift = daiv1::state_drift(&x);
        let gain = daiv1::state_input_matrix(&x);
        let split: Vec<f64> = (0..daiv1::STATE)
            .map(|r| drift[r] + (0..daiv1::DOF).map(|c| gain[r][c] * u[c]).sum::<f64>())
            .collect();
        assert_close("A(x) + B(x) u", &split, &got, 1e-9);

        let (a, b) = daiv1::state_jacobian(&x, &u);
        let (want_a, want_b) = reference::state_jacobian(&robot, &x, &u).expect("M is regular");
        let flat = |m: &[[f64; daiv1::STATE]]| m.iter().flatten().copied().collect::<Vec<_>>();
        let by_rows = |m: &nalgebra::DMatrix<f64>| m.transpose().as_slice().to_vec();
        assert_close("A = dx'/dx", &flat(&a), &by_rows(&want_a), 1e-9);
        assert_close("B by inputs", &flat(&b), want_b.as_slice(), 1e-9);
        let gain_by_inputs: Vec<f64> = (0..daiv1::INPUTS)
            .flat_map(|k| gain.iter().map(move |row| row[k]))
            .collect();
        assert_close("B = state_input_matrix", &flat(&b), &gain_by_inputs, 1e-12);

        let forces = daiv1::actuator_forces(&x, &u);
        let qdd = daiv1::forward_dynamics(
            &q.clone().try_into().unwrap(),
            &x[3..6].try_into().unwrap(),
            &forces,
        );
        assert_close("qdd from actuator_forces", &qdd, &got[3..6], 1e-12);
    }
}

#[test]
fn dc_motor_settles_at_the_analytic_speed() {
    // Constant voltage u, no load but joint friction b: at steady state the motor torque
    // n K (u - K n w) / R - n^2 Kd w balances b w, so
    // w = n K u / R / (b + n^2 (K^2 / R + Kd)), and the current is (u - K n w) / R.
    let (n, k, r, kd, b, u) = (50.0, 0.05, 0.8, 2e-5, 0.3, 12.0);
    let w = n * k * u / r / (b + n * n * (k * k / r + kd));
    let mut x = [0.0; motor_joint::STATE];
    for _ in 0..20_000 {
        rk4(&mut x, 1e-4, |x| motor_joint::state_derivative(x, &[u]));
    }
    assert!(
        (x[1] - w).abs() < 1e-9 * w,
        "speed {} vs analytic {w}",
        x[1]
    );
    let current = (u - k * n * x[1]) / r;
    let torque = motor_joint::actuator_forces(&x, &[u])[0];
    assert!((torque - n * (k * current - kd * n * x[1])).abs() < 1e-9);
    assert!(
        (torque - b * w).abs() < 1e-8,
        "torque {torque} vs friction {}",
        b * w
    );
}

#[test]
fn hydraulic_piston_settles_at_the_analytic_speed_and_pressure() {
    // Constant current i, no gravity: S p = B v and Kq i = (Kc + C) p + S v, so
    // v = Kq i / (S + (Kc + C) B / S) and p = B v / S.
    let (s, c, kq, kc, b, i) = (1e-3, 1e-13, 0.01, 3e-12, 400.0, 0.005);
    let v = kq * i / (s + (kc + c) * b / s);
    let p = b * v / s;
    let mut x = [0.0; piston::STATE];
    for _ in 0..40_000 {
        rk4(&mut x, 2.5e-5, |x| piston::state_derivative(x, &[i]));
    }
    assert!(
        (x[1] - v).abs() < 1e-9 * v,
        "speed {} vs analytic {v}",
        x[1]
    );
    assert!(
        (x[2] - p).abs() < 1e-6 * p,
        "pressure {} vs analytic {p}",
        x[2]
    );
    let robot = load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/piston.toml"));
    assert_eq!(
        reference::mass_matrix(&robot, &[0.0])[(0, 0)],
        3.4,
        "piston mass in M"
    );
}

/// DAIV-1's joint 3 moves the quill and the piston (M33 = 1.15 + 0.5 kg, no rotor on a
/// hydraulic joint) straight up and down: every mass that M33 carries has its weight in G3,
/// so G3 = M33 g at every pose, and at zero pressure the axis falls freely.
#[test]
fn daiv1_carries_the_weight_of_every_mass_on_its_vertical_axis() {
    let robot = load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/robots/daiv1.toml"));
    let mut rng = Rng::new(9);
    for _ in 0..20 {
        let q = random_q(&robot, &mut rng);
        let q = [q[0], q[1], q[2]];
        let m33 = daiv1::mass_matrix(&q)[2][2];
        assert!((m33 - 1.65).abs() < 1e-12, "M33 {m33}");
        let g3 = daiv1::gravity(&q)[2];
        assert!(
            (g3 - m33 * 9.81).abs() < 1e-12,
            "G3 {g3} vs M33 g {}",
            m33 * 9.81
        );
        let mut x = [0.0; daiv1::STATE];
        x[..3].copy_from_slice(&q);
        let fall = daiv1::state_derivative(&x, &[0.0; 3])[5];
        assert!((fall + 9.81).abs() < 1e-12, "q3'' {fall}");
    }
}

/// A piston on a boom that a revolute shoulder swings: its weight acts along its axis,
/// which the shoulder turns. The generated code against the reference (which writes the
/// weight's part of G and V out from `V = -m_p q g . a(q)`, where the generator carries a
/// pair of forces through Newton-Euler), and both against the closed form; G = dV/dq, the
/// regressor's `stroke.mp` column, and energy kept in free motion.
#[test]
fn a_pistons_weight_turns_with_its_axis_and_keeps_one_lagrangian() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/piston_arm.toml");
    let robot = load(&path);
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("piston_mass = 0.4"));
    let bare = dyngen_tests::load_text(
        "bare.toml",
        &text.replace("piston_mass = 0.4", "piston_mass = 0"),
    );
    let (mp, g) = (0.4, 9.81);
    let mut rng = Rng::new(17);
    for _ in 0..30 {
        let q = [rng.uniform(-1.5, 1.5), rng.uniform(-0.2, 0.3)];
        let qd = [rng.uniform(-2.0, 2.0), rng.uniform(-1.0, 1.0)];
        let qdd = [rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0)];
        let gravity = piston_arm::gravity(&q);
        assert_close(
            "G",
            &gravity,
            reference::gravity(&robot, &q).as_slice(),
            1e-12,
        );
        let v = piston_arm::potential_energy(&q);
        assert_close("V", &[v], &[reference::potential_energy(&robot, &q)], 1e-12);
        let tau = piston_arm::inverse_dynamics(&q, &qd, &qdd);
        let want = reference::inverse_dynamics(&robot, &q, &qd, &qdd);
        assert_close("tau", &tau, want.as_slice(), 1e-12);
        let wrenches: Vec<f64> = piston_arm::joint_wrenches(&q, &qd, &qdd).concat();
        let want: Vec<f64> = reference::joint_wrenches(&robot, &q, &qd, &qdd).concat();
        assert_close("joint wrenches", &wrenches, &want, 1e-12);
        // The axis a = (cos q0, 0, -sin q0): V_p = -m_p q1 g . a = -m_p g q1 sin q0.
        let without = reference::gravity(&bare, &q);
        let piston = [gravity[0] - without[0], gravity[1] - without[1]];
        let closed = [-mp * g * q[1] * q[0].cos(), -mp * g * q[0].sin()];
        assert_close("the piston's weight in G", &piston, &closed, 1e-12);
        let (m, m_bare) = (
            piston_arm::mass_matrix(&q),
            reference::mass_matrix(&bare, &q),
        );
        assert!(
            (m[1][1] - m_bare[(1, 1)] - mp).abs() < 1e-12
                && (m[0][0] - m_bare[(0, 0)]).abs() < 1e-12
        );
        let h = 1e-6;
        let grad: Vec<f64> = (0..2)
            .map(|k| {
                let (mut up, mut down) = (q, q);
                up[k] += h;
                down[k] -= h;
                (piston_arm::potential_energy(&up) - piston_arm::potential_energy(&down))
                    / (2.0 * h)
            })
            .collect();
        assert_close("G = dV/dq", &gravity, &grad, 1e-7);
        let y = piston_arm::regressor(&q, &qd, &qdd);
        let product: Vec<f64> = y
            .iter()
            .map(|row| {
                row.iter()
                    .zip(&piston_arm::PARAMS)
                    .map(|(a, b)| a * b)
                    .sum()
            })
            .collect();
        assert_close("Y PARAMS", &product, &tau, 1e-12);
    }
    assert!(piston_arm::PARAM_NAMES.contains(&"stroke.mp"));
    // Free motion: no input, no friction; RK4 for 2 s at 1 kHz keeps the energy.
    let energy = |q: &[f64; 2], v: &[f64; 2]| {
        piston_arm::kinetic_energy(q, v) + piston_arm::potential_energy(q)
    };
    let mut x = [0.4, 0.1, 0.0, 0.0];
    let e0 = energy(&[x[0], x[1]], &[x[2], x[3]]);
    for _ in 0..2000 {
        rk4(&mut x, 1e-3, |x| {
            let a = piston_arm::forward_dynamics(&[x[0], x[1]], &[x[2], x[3]], &[0.0; 2]);
            [x[2], x[3], a[0], a[1]]
        });
    }
    let e1 = energy(&[x[0], x[1]], &[x[2], x[3]]);
    assert!(
        (e1 - e0).abs() < 1e-8 * e0.abs().max(1.0),
        "energy {e0} -> {e1}"
    );
}

fn errors(text: &str) -> String {
    match dyngen::load_str(Path::new("drive.toml"), text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_drive_tables_get_located_errors() {
    let piston = piston_text();
    let hydraulic_line = piston
        .lines()
        .find(|l| l.starts_with("actuator.hydraulic"))
        .unwrap();
    let dc_on_prismatic = piston.replace(
        hydraulic_line,
        "actuator.dc_motor = { resistance = 1, torque_constant = 0.1 }",
    );
    let e = errors(&dc_on_prismatic);
    assert!(e.contains("drive.toml:21:21"), "{e}");
    assert!(
        e.contains("prismatic joint \"stroke\" has a DC motor"),
        "{e}"
    );

    let typo = piston.replace("actuator.hydraulic", "actuator.hydraulik");
    let e = errors(&typo);
    assert!(e.contains("unknown key `hydraulik`"), "{e}");
    assert!(e.contains("did you mean `hydraulic`?"), "{e}");

    let missing = piston.replace("bulk_modulus = 1.4e9, ", "");
    let e = errors(&missing);
    assert!(
        e.contains("drive.toml:21:22: error: missing `bulk_modulus`"),
        "{e}"
    );
    assert!(e.contains("bulk_modulus"), "{e}");

    let zero = piston.replace("piston_area = 1e-3", "piston_area = 0");
    let e = errors(&zero);
    assert!(e.contains("`piston_area` is 0"), "{e}");

    let both = piston.replace(
        "actuator.viscous = 400",
        "actuator.viscous = 400\nactuator.dc_motor = { resistance = 1, torque_constant = 0.1 }",
    );
    let e = errors(&both);
    assert!(
        e.contains("has both a DC motor and a hydraulic actuator"),
        "{e}"
    );

    let geared = piston.replace(
        "actuator.viscous = 400",
        "actuator.viscous = 400\nactuator.gear_ratio = 3",
    );
    let e = errors(&geared);
    assert!(e.contains("a hydraulic piston has no gear ratio"), "{e}");

    let negative = piston.replace("leakage = 1e-13", "leakage = -1e-13");
    let e = errors(&negative);
    assert!(e.contains("`leakage` is negative"), "{e}");
}
