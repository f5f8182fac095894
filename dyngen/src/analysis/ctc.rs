//! Computed-torque control (paper 003): `tau = M(q) (qdd_d + K_D e' + K_P e) + C(q, qd) qd
//! + G(q)`, `e = q_d - q`, which is one inverse-dynamics call with the commanded
//! acceleration. The plant is integrated with fixed-step RK4 from its forward dynamics and
//! the control law is evaluated at every RK4 stage (the continuous-time controller of the
//! paper). With an exact model every joint's error obeys `e'' + K_D e' + K_P e = 0`.

use super::Dynamics;
use crate::model::{Inertia, Robot};
use crate::parallel::Mechanism;
use crate::trajectory::Trajectory;

/// A controller's imperfect model of `robot`: every mass, inertia and rotor inertia scaled
/// by `1 + mismatch`, and with `unmodelled_friction` no joint friction.
pub fn controller_model(robot: &Robot, mismatch: f64, unmodelled_friction: bool) -> Robot {
    let mut model = robot.clone();
    let k = 1.0 + mismatch;
    for j in &mut model.joints {
        j.body.mass *= k;
        for row in &mut j.body.inertia {
            for x in row {
                *x *= k;
            }
        }
        j.actuator.rotor_inertia *= k;
        if unmodelled_friction {
            j.actuator.viscous = 0.0;
            j.actuator.coulomb = 0.0;
        }
    }
    model
}

/// A controller's imperfect model of a mechanism: the platform, every leg body and every
/// reflected rotor inertia scaled by `1 + mismatch`, and with `unmodelled_friction` no
/// actuator friction.
pub fn controller_mechanism(
    mech: &Mechanism,
    mismatch: f64,
    unmodelled_friction: bool,
) -> Mechanism {
    let k = 1.0 + mismatch;
    let scale = |i: &mut Inertia| {
        i.mass *= k;
        for x in i.inertia.iter_mut().flatten() {
            *x *= k;
        }
    };
    let mut model = mech.clone();
    scale(&mut model.platform);
    for leg in &mut model.legs {
        for (_, body) in &mut leg.bodies {
            scale(body);
        }
        for a in &mut leg.actuated {
            a.reflected_inertia *= k;
            if unmodelled_friction {
                (a.viscous, a.coulomb) = (0.0, 0.0);
            }
        }
    }
    model
}

#[derive(Debug, Clone, PartialEq)]
pub struct Gains {
    /// Position gain K_P per joint, 1/s^2.
    pub kp: Vec<f64>,
    /// Velocity gain K_D per joint, 1/s.
    pub kd: Vec<f64>,
}

/// One step of the closed loop, handed to the caller's observer.
#[derive(Debug, Clone, Copy)]
pub struct Step<'a> {
    pub t: f64,
    pub q: &'a [f64],
    pub qd: &'a [f64],
    pub q_desired: &'a [f64],
    /// `q_d - q`.
    pub error: &'a [f64],
    pub tau: &'a [f64],
}

/// How well the loop tracked.
#[derive(Debug, Clone, PartialEq)]
pub struct Tracking {
    pub steps: usize,
    /// Largest `|e_i|` over the run, per joint.
    pub max_error: Vec<f64>,
    /// RMS of `e_i`, per joint.
    pub rms_error: Vec<f64>,
    /// `e_i` at the end.
    pub final_error: Vec<f64>,
    /// Largest `|tau_i|`, per joint.
    pub peak_torque: Vec<f64>,
    /// False when the state stopped being finite (the run is cut there).
    pub finite: bool,
}

/// Simulates `plant` under computed-torque control built on `model` (the same dynamics for
/// an exact model; another for mismatch or unmodelled friction), tracking `trajectory` from
/// the state `(q_d(0) + offset, qd_d(0))` with step `dt` until the trajectory's end.
pub fn simulate(
    plant: &dyn Dynamics,
    model: &dyn Dynamics,
    trajectory: &Trajectory,
    gains: &Gains,
    dt: f64,
    offset: &[f64],
    mut observe: impl FnMut(&Step<'_>),
) -> Tracking {
    let n = plant.dof();
    let mut buf = Buffers::new(n);
    let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
    trajectory.sample(0.0, &mut q, &mut qd, &mut buf.qdd_d);
    for (q, o) in q.iter_mut().zip(offset) {
        *q += o;
    }
    let steps = (trajectory.duration / dt).round() as usize;
    let mut out = Tracking {
        steps,
        max_error: vec![0.0; n],
        rms_error: vec![0.0; n],
        final_error: vec![0.0; n],
        peak_torque: vec![0.0; n],
        finite: true,
    };
    let mut record = |k: usize, q: &[f64], qd: &[f64], buf: &mut Buffers, out: &mut Tracking| {
        let t = k as f64 * dt;
        let tau = control(model, trajectory, gains, t, q, qd, buf);
        for i in 0..n {
            let e = buf.q_d[i] - q[i];
            buf.error[i] = e;
            out.max_error[i] = out.max_error[i].max(e.abs());
            out.rms_error[i] += e * e;
            out.final_error[i] = e;
            out.peak_torque[i] = out.peak_torque[i].max(tau[i].abs());
        }
        observe(&Step {
            t,
            q,
            qd,
            q_desired: &buf.q_d,
            error: &buf.error,
            tau: &tau,
        });
    };
    record(0, &q, &qd, &mut buf, &mut out);
    let mut taken = 0;
    for k in 0..steps {
        rk4(
            plant,
            model,
            trajectory,
            gains,
            k as f64 * dt,
            dt,
            &mut q,
            &mut qd,
            &mut buf,
        );
        if q.iter().chain(&qd).any(|x| !x.is_finite()) {
            out.finite = false;
            break;
        }
        taken = k + 1;
        record(k + 1, &q, &qd, &mut buf, &mut out);
    }
    for r in &mut out.rms_error {
        *r = (*r / (taken + 1) as f64).sqrt();
    }
    out
}

struct Buffers {
    q_d: Vec<f64>,
    qd_d: Vec<f64>,
    qdd_d: Vec<f64>,
    command: Vec<f64>,
    error: Vec<f64>,
}

impl Buffers {
    fn new(n: usize) -> Self {
        Buffers {
            q_d: vec![0.0; n],
            qd_d: vec![0.0; n],
            qdd_d: vec![0.0; n],
            command: vec![0.0; n],
            error: vec![0.0; n],
        }
    }
}

/// The computed-torque law at time `t` and state `(q, qd)`.
fn control(
    model: &dyn Dynamics,
    trajectory: &Trajectory,
    gains: &Gains,
    t: f64,
    q: &[f64],
    qd: &[f64],
    b: &mut Buffers,
) -> Vec<f64> {
    trajectory.sample(t, &mut b.q_d, &mut b.qd_d, &mut b.qdd_d);
    for i in 0..q.len() {
        b.command[i] =
            b.qdd_d[i] + gains.kd[i] * (b.qd_d[i] - qd[i]) + gains.kp[i] * (b.q_d[i] - q[i]);
    }
    let mut tau = vec![0.0; q.len()];
    model.inverse_dynamics(q, qd, &b.command, &mut tau);
    tau
}

#[allow(clippy::too_many_arguments)]
fn rk4(
    plant: &dyn Dynamics,
    model: &dyn Dynamics,
    trajectory: &Trajectory,
    gains: &Gains,
    t: f64,
    dt: f64,
    q: &mut [f64],
    qd: &mut [f64],
    b: &mut Buffers,
) {
    let n = q.len();
    let accel = |t: f64, q: &[f64], qd: &[f64], b: &mut Buffers| {
        let tau = control(model, trajectory, gains, t, q, qd, b);
        let mut qdd = vec![0.0; n];
        plant.forward_dynamics(q, qd, &tau, &mut qdd);
        qdd
    };
    let shift = |x: &[f64], dx: &[f64], s: f64| -> Vec<f64> {
        x.iter().zip(dx).map(|(x, d)| x + s * d).collect()
    };
    let a1 = accel(t, q, qd, b);
    let (q2, v2) = (shift(q, qd, dt / 2.0), shift(qd, &a1, dt / 2.0));
    let a2 = accel(t + dt / 2.0, &q2, &v2, b);
    let (q3, v3) = (shift(q, &v2, dt / 2.0), shift(qd, &a2, dt / 2.0));
    let a3 = accel(t + dt / 2.0, &q3, &v3, b);
    let (q4, v4) = (shift(q, &v3, dt), shift(qd, &a3, dt));
    let a4 = accel(t + dt, &q4, &v4, b);
    for i in 0..n {
        q[i] += dt / 6.0 * (qd[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
        qd[i] += dt / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
    }
}
