//! Two bundled robots expanded in this crate by the `robot!` macro, simulated with their
//! generated functions: the RRP SCARA tracking a joint step under PD control with gravity and
//! friction compensation, and the UR5 falling freely from a pose (its energy stays constant).
//!
//! Run with `cargo run -p dyngen-examples --example simulate`.

dyngen_macros::robot!("robots/scara_rrp.toml");
dyngen_macros::robot!("robots/ur5.urdf");

/// One fixed RK4 step of `x'' = accel(x, x')`.
fn rk4<const N: usize>(
    q: &mut [f64; N],
    v: &mut [f64; N],
    dt: f64,
    accel: impl Fn(&[f64; N], &[f64; N]) -> [f64; N],
) {
    let add = |x: &[f64; N], dx: &[f64; N], s: f64| -> [f64; N] {
        std::array::from_fn(|i| x[i] + s * dx[i])
    };
    let a1 = accel(q, v);
    let (q2, v2) = (add(q, v, dt / 2.0), add(v, &a1, dt / 2.0));
    let a2 = accel(&q2, &v2);
    let (q3, v3) = (add(q, &v2, dt / 2.0), add(v, &a2, dt / 2.0));
    let a3 = accel(&q3, &v3);
    let (q4, v4) = (add(q, &v3, dt), add(v, &a3, dt));
    let a4 = accel(&q4, &v4);
    for i in 0..N {
        q[i] += dt / 6.0 * (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
        v[i] += dt / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
    }
}

fn main() {
    println!(
        "SCARA RRP ({} DOF: {:?}): PD step to [0.5 rad, -0.8 rad, 0.1 m] with G compensation",
        scara_rrp::DOF,
        scara_rrp::JOINT_NAMES
    );
    let target = [0.5, -0.8, 0.1];
    let (kp, kd) = ([400.0, 300.0, 2000.0], [60.0, 40.0, 150.0]);
    let (mut q, mut v) = ([0.0; 3], [0.0; 3]);
    let dt = 1e-3;
    println!(
        "{:>6} {:>10} {:>10} {:>10} {:>12}",
        "t [s]", "q1", "q2", "q3", "|tau| max"
    );
    for step in 0..=1500 {
        let control = |q: &[f64; 3], v: &[f64; 3]| -> [f64; 3] {
            // Gravity and the friction the model knows, plus PD on the joint error.
            let hold = scara_rrp::inverse_dynamics(q, v, &[0.0; 3]);
            let coriolis = scara_rrp::coriolis_vector(q, v);
            std::array::from_fn(|i| {
                hold[i] - coriolis[i] + kp[i] * (target[i] - q[i]) - kd[i] * v[i]
            })
        };
        if step % 250 == 0 {
            let tau = control(&q, &v);
            let peak = tau.iter().fold(0.0f64, |m, t| m.max(t.abs()));
            println!(
                "{:>6.3} {:>10.5} {:>10.5} {:>10.5} {:>12.3}",
                step as f64 * dt,
                q[0],
                q[1],
                q[2],
                peak
            );
        }
        rk4(&mut q, &mut v, dt, |q, v| {
            scara_rrp::forward_dynamics(q, v, &control(q, v))
        });
    }

    println!(
        "\nUR5 ({} DOF): free fall from a bent pose, no joint torques",
        ur5::DOF
    );
    let (mut q, mut v) = ([0.0, -1.2, 1.5, -0.8, 1.2, 0.0], [0.0; 6]);
    let energy = |q: &[f64; 6], v: &[f64; 6]| ur5::kinetic_energy(q, v) + ur5::potential_energy(q);
    let e0 = energy(&q, &v);
    println!(
        "{:>6} {:>12} {:>12} {:>14}",
        "t [s]", "kinetic [J]", "total [J]", "drift"
    );
    for step in 0..=1000 {
        if step % 200 == 0 {
            let e = energy(&q, &v);
            println!(
                "{:>6.3} {:>12.5} {:>12.6} {:>14.3e}",
                step as f64 * dt,
                ur5::kinetic_energy(&q, &v),
                e,
                (e - e0) / e0.abs().max(1.0)
            );
        }
        rk4(&mut q, &mut v, dt, |q, v| {
            ur5::forward_dynamics(q, v, &[0.0; 6])
        });
    }
}
