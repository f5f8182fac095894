//! Paper 004's coupled state model: robot and drives as one system `x' = A(x) + B(x) u`
//! with `x = (q, qd, p)`, `p` the load pressures of the hydraulic joints in coordinate order,
//! and one input per joint: a DC motor's voltage, a servo-valve's current, or the joint
//! torque or force itself where the joint names no drive.
//!
//! The drives' laws (low-inductance DC motor, third-order linearised servo-valve and
//! piston) are in [`crate::model::Drive`]. The drive-train inertias (rotor, piston) are in
//! M, joint friction in the forward dynamics.

use super::forward_dynamics;
use super::prepare::Model;
use crate::model::Drive;
use crate::sym::Context;

/// What the drives apply to the joints, given the velocities `qd`, the load pressures `p`
/// and the inputs `u`.
pub fn actuator_forces<C: Context>(
    cx: &C,
    m: &Model,
    qd: &[C::S],
    p: &[C::S],
    u: &[C::S],
) -> Vec<C::S> {
    let mut pressures = p.iter();
    m.joints
        .iter()
        .enumerate()
        .map(|(i, j)| match j.drive {
            Drive::Torque => u[i],
            Drive::DcMotor {
                resistance,
                torque_constant,
                viscous,
            } => {
                let n = j.gear_ratio;
                let gain = n * torque_constant / resistance;
                let damping = n * n * (torque_constant * torque_constant / resistance + viscous);
                cx.lit(gain) * u[i] - cx.lit(damping) * qd[i]
            }
            Drive::Hydraulic { piston_area, .. } => {
                let p = *pressures.next().expect("one pressure per hydraulic joint");
                cx.lit(piston_area) * p
            }
        })
        .collect()
}

/// `x'` for state `x = (q, qd, p)` and inputs `u`.
pub fn state_derivative<C: Context>(cx: &C, m: &Model, x: &[C::S], u: &[C::S]) -> Vec<C::S> {
    let n = m.dof();
    let (q, rest) = x.split_at(n);
    let (qd, p) = rest.split_at(n);
    let tau = actuator_forces(cx, m, qd, p, u);
    let qdd = forward_dynamics(cx, m, q, qd, &tau);
    let mut out: Vec<C::S> = qd.to_vec();
    out.extend(qdd);
    for (k, i) in m.pressure_joints().into_iter().enumerate() {
        if let Drive::Hydraulic {
            piston_area,
            leakage,
            bulk_modulus,
            volume,
            flow_gain,
            pressure_gain,
            ..
        } = m.joints[i].drive
        {
            let c = 4.0 * bulk_modulus / volume;
            out.push(
                cx.lit(c * flow_gain) * u[i]
                    - cx.lit(c * (pressure_gain + leakage)) * p[k]
                    - cx.lit(c * piston_area) * qd[i],
            );
        }
    }
    out
}
