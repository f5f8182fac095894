//! Frame kinematics by the reference's own route: world poses from [`kinematics`], geometric
//! Jacobians of the frame origin, the velocity as `J qd`, and the bias acceleration as
//! `(sum_l dJ/dq_l qd_l) qd` from the exact partial derivatives of the Jacobian. The
//! generator instead walks a forward recursion of velocities and accelerations.

use super::{Kinematics, kinematics, m3, v3};
use crate::model::Robot;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// The pose of frame `f` (an index into `robot.frames`) in the root frame.
pub fn frame_pose(robot: &Robot, q: &[f64], f: usize) -> (Matrix3<f64>, Vector3<f64>) {
    pose(robot, &kinematics(robot, q), f)
}

fn pose(robot: &Robot, k: &Kinematics, f: usize) -> (Matrix3<f64>, Vector3<f64>) {
    let frame = &robot.frames[f];
    let (rotation, origin) = match frame.joint {
        Some(b) => (k.rotation[b], k.origin[b]),
        None => (Matrix3::identity(), Vector3::zeros()),
    };
    (
        rotation * m3(&frame.offset.rotation),
        origin + rotation * v3(&frame.offset.translation),
    )
}

/// The 6 x DOF Jacobian of frame `f`'s origin: linear rows, then angular, root axes.
pub fn frame_jacobian(robot: &Robot, q: &[f64], f: usize) -> DMatrix<f64> {
    let k = kinematics(robot, q);
    let n = robot.dof();
    let mut j = DMatrix::zeros(6, n);
    if let Some(b) = robot.frames[f].joint {
        let (jv, jw) = k.jacobian(robot, b, &pose(robot, &k, f).1);
        j.view_mut((0, 0), (3, n)).copy_from(&jv);
        j.view_mut((3, 0), (3, n)).copy_from(&jw);
    }
    j
}

/// `J qd`: the origin's linear velocity and the angular velocity.
pub fn frame_velocity(robot: &Robot, q: &[f64], qd: &[f64], f: usize) -> DVector<f64> {
    frame_jacobian(robot, q, f) * DVector::from_column_slice(qd)
}

/// `J' qd = (sum_l dJ/dq_l qd_l) qd`: the origin's classical acceleration and the angular
/// acceleration at `qdd = 0`.
pub fn frame_bias_acceleration(robot: &Robot, q: &[f64], qd: &[f64], f: usize) -> DVector<f64> {
    let n = robot.dof();
    let mut jdot = DMatrix::zeros(6, n);
    if let Some(b) = robot.frames[f].joint {
        let k = kinematics(robot, q);
        let x = pose(robot, &k, f).1;
        for (l, rate) in qd.iter().enumerate() {
            let (djv, djw) = k.jacobian_derivative(robot, b, &x, l);
            let mut linear = jdot.view_mut((0, 0), (3, n));
            linear += djv * *rate;
            let mut angular = jdot.view_mut((3, 0), (3, n));
            angular += djw * *rate;
        }
    }
    jdot * DVector::from_column_slice(qd)
}
