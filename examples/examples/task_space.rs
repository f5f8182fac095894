//! Task-space control with the generated frame functions: the UR5's tool flange (`tool0`)
//! follows a 10 cm circle by resolved-acceleration control,
//!
//! ```text
//! a_ref = x''_d + K_D (x'_d - J q') + K_P (x_d - x)      (the flange origin, root axes)
//! q''   = J^+ (a_ref - J' q') - K_N (I - J^+ J) q'        (J^+ = J^T (J J^T)^-1, position rows)
//! tau   = inverse_dynamics(q, q', q'')
//! ```
//!
//! with `frame_pose`, `frame_jacobian`, `frame_bias_acceleration` and `inverse_dynamics`, on a
//! plant integrated by RK4 from `forward_dynamics`. Run with
//! `cargo run -p dyngen-examples --example task_space`.

dyngen_macros::robot!("robots/ur5.urdf");

use ur5::{DOF, Frame};

const TOOL: Frame = Frame::Tool0;

/// The circle: centre, radius, angular rate.
const CENTRE: [f64; 3] = [0.45, 0.1, 0.45];
const RADIUS: f64 = 0.1;
const RATE: f64 = 2.0;

/// The desired position, velocity and acceleration of the flange at time `t`.
fn desired(t: f64) -> [[f64; 3]; 3] {
    let (s, c) = (RATE * t).sin_cos();
    let r = RADIUS;
    [
        [CENTRE[0] + r * c, CENTRE[1] + r * s, CENTRE[2]],
        [-r * RATE * s, r * RATE * c, 0.0],
        [-r * RATE * RATE * c, -r * RATE * RATE * s, 0.0],
    ]
}

/// The 3x3 inverse by cofactors (the matrix is symmetric positive definite here).
fn inverse3(m: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let cof = |i: usize, j: usize| {
        let (r0, r1) = ((i + 1) % 3, (i + 2) % 3);
        let (c0, c1) = ((j + 1) % 3, (j + 2) % 3);
        m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]
    };
    let det = m[0][0] * cof(0, 0) + m[0][1] * cof(0, 1) + m[0][2] * cof(0, 2);
    std::array::from_fn(|i| std::array::from_fn(|j| cof(j, i) / det))
}

/// The joint accelerations that give the flange the acceleration `a_ref` (least norm), with
/// the joint velocity damped in the null space.
fn resolve(q: &[f64; DOF], qd: &[f64; DOF], a_ref: [f64; 3]) -> [f64; DOF] {
    let j = ur5::frame_jacobian(q, TOOL);
    let bias = ur5::frame_bias_acceleration(q, qd, TOOL);
    let jjt: [[f64; 3]; 3] =
        std::array::from_fn(|a| std::array::from_fn(|b| (0..DOF).map(|k| j[a][k] * j[b][k]).sum()));
    let inv = inverse3(jjt);
    // J^+ = J^T (J J^T)^-1, DOF x 3.
    let pinv: [[f64; 3]; DOF] =
        std::array::from_fn(|k| std::array::from_fn(|b| (0..3).map(|a| j[a][k] * inv[a][b]).sum()));
    let task: [f64; 3] = std::array::from_fn(|a| a_ref[a] - bias[a]);
    let jqd: [f64; 3] = std::array::from_fn(|a| (0..DOF).map(|k| j[a][k] * qd[k]).sum());
    let null_damping = 5.0;
    std::array::from_fn(|k| {
        let along_task: f64 = (0..3).map(|b| pinv[k][b] * task[b]).sum();
        let projected: f64 = (0..3).map(|b| pinv[k][b] * jqd[b]).sum();
        along_task - null_damping * (qd[k] - projected)
    })
}

/// The computed-torque law in task space.
fn control(t: f64, q: &[f64; DOF], qd: &[f64; DOF]) -> [f64; DOF] {
    let (kp, kd) = (400.0, 40.0);
    let [x_d, v_d, a_d] = desired(t);
    let (_, x) = ur5::frame_pose(q, TOOL);
    let v = ur5::frame_velocity(q, qd, TOOL);
    let a_ref: [f64; 3] =
        std::array::from_fn(|i| a_d[i] + kd * (v_d[i] - v[i]) + kp * (x_d[i] - x[i]));
    ur5::inverse_dynamics(q, qd, &resolve(q, qd, a_ref))
}

fn main() {
    println!(
        "UR5: frame {:?} (frame {} of {}) on a {} m circle at {} rad/s",
        TOOL.name(),
        Frame::ALL.iter().position(|&f| f == TOOL).unwrap_or(0),
        ur5::NFRAMES,
        RADIUS,
        RATE
    );
    // Start 2 cm off the circle, at rest.
    let mut q = [0.3, -1.3, 1.6, -1.9, -1.57, 0.0];
    let mut qd = [0.0; DOF];
    let dt = 5e-4;
    println!("{:>6} {:>14} {:>12}", "t [s]", "|x_d - x| [m]", "|tau| max");
    for step in 0..=8000 {
        let t = step as f64 * dt;
        if step % 1000 == 0 {
            let (_, x) = ur5::frame_pose(&q, TOOL);
            let x_d = desired(t)[0];
            let error = (0..3).map(|i| (x_d[i] - x[i]).powi(2)).sum::<f64>().sqrt();
            let tau = control(t, &q, &qd);
            let peak = tau.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            println!("{t:>6.2} {error:>14.3e} {peak:>12.3}");
        }
        rk4(&mut q, &mut qd, t, dt);
    }
}

/// One RK4 step of the closed loop.
fn rk4(q: &mut [f64; DOF], v: &mut [f64; DOF], t: f64, dt: f64) {
    let accel =
        |t: f64, q: &[f64; DOF], v: &[f64; DOF]| ur5::forward_dynamics(q, v, &control(t, q, v));
    let add = |x: &[f64; DOF], dx: &[f64; DOF], s: f64| -> [f64; DOF] {
        std::array::from_fn(|i| x[i] + s * dx[i])
    };
    let a1 = accel(t, q, v);
    let (q2, v2) = (add(q, v, dt / 2.0), add(v, &a1, dt / 2.0));
    let a2 = accel(t + dt / 2.0, &q2, &v2);
    let (q3, v3) = (add(q, &v2, dt / 2.0), add(v, &a2, dt / 2.0));
    let a3 = accel(t + dt / 2.0, &q3, &v3);
    let (q4, v4) = (add(q, &v3, dt), add(v, &a3, dt));
    let a4 = accel(t + dt, &q4, &v4);
    for i in 0..DOF {
        q[i] += dt / 6.0 * (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
        v[i] += dt / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
    }
}
