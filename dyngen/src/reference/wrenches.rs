//! Joint reaction wrenches by the reference's own route: each body's Newton-Euler equations
//! in world axes (its centre of mass's acceleration and its angular acceleration from the
//! geometric Jacobians and their exact rates), summed over the bodies a joint carries,
//! moments taken about the joint's child-frame origin. The generator instead carries spatial
//! forces back along the tree in body coordinates (the RNEA's backward pass).

use super::{Kinematics, kinematics, m3, v3};
use crate::model::Robot;
use nalgebra::{DVector, Vector3};

/// A force and a moment on a body, the moment about the force's point.
type Load = (usize, Vector3<f64>, Vector3<f64>, Vector3<f64>);

/// Body `i`'s centre-of-mass acceleration and angular velocity and acceleration, world axes:
/// `J qdd + (sum_l dJ/dq_l qd_l) qd` and `Jw qd`.
fn body_motion(
    robot: &Robot,
    k: &Kinematics,
    i: usize,
    qd: &DVector<f64>,
    qdd: &DVector<f64>,
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let com = k.com[i];
    let (jv, jw) = k.jacobian(robot, i, &com);
    let (mut av, mut aw) = (&jv * qdd, &jw * qdd);
    for (l, rate) in qd.iter().enumerate() {
        let (djv, djw) = k.jacobian_derivative(robot, i, &com, l);
        av += djv * qd * *rate;
        aw += djw * qd * *rate;
    }
    let w = &jw * qd;
    let v3 = |v: DVector<f64>| Vector3::new(v[0], v[1], v[2]);
    (v3(av), v3(w), v3(aw))
}

/// The wrench each joint transmits from its parent to its child: `[force xyz, moment xyz]`,
/// root axes, the moment about the child frame's origin (the joint origin, moved by a
/// prismatic joint's travel). Gravity and the description's constant forces are included;
/// rotor inertia and friction act at the drive, not through the structure, and are not.
pub fn joint_wrenches(robot: &Robot, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<[f64; 6]> {
    let k = kinematics(robot, q);
    let (qd, qdd) = (
        DVector::from_column_slice(qd),
        DVector::from_column_slice(qdd),
    );
    let g = v3::<f64>(&robot.gravity);
    // What each body needs from outside: (body, point, force, moment about the point).
    let mut loads: Vec<Load> = Vec::new();
    for (i, joint) in robot.joints.iter().enumerate() {
        let (a, w, alpha) = body_motion(robot, &k, i, &qd, &qdd);
        let inertia = k.rotation[i] * m3(&joint.body.inertia) * k.rotation[i].transpose();
        let force = (a - g) * joint.body.mass;
        let moment = inertia * alpha + w.cross(&(inertia * w));
        loads.push((i, k.com[i], force, moment));
    }
    for f in &robot.forces {
        let point = k.origin[f.joint] + k.rotation[f.joint] * v3(&f.point);
        loads.push((f.joint, point, -v3::<f64>(&f.force), Vector3::zeros()));
    }
    // A hydraulic piston's weight pulls it along its joint, from the cylinder on the parent:
    // m_p g on the piston's body at its origin, -m_p g on the parent at the joint origin.
    for (i, joint) in robot.joints.iter().enumerate() {
        let weight = g * joint.actuator.piston_mass();
        if weight != Vector3::zeros() {
            loads.push((i, k.origin[i], -weight, Vector3::zeros()));
            if let Some(p) = joint.parent {
                loads.push((p, k.point[i], weight, Vector3::zeros()));
            }
        }
    }
    (0..robot.dof())
        .map(|j| {
            let origin = k.origin[j];
            let (mut force, mut moment) = (Vector3::zeros(), Vector3::zeros());
            for (body, point, f, n) in &loads {
                if robot.supports(j, *body) {
                    force += f;
                    moment += n + (point - origin).cross(f);
                }
            }
            [force.x, force.y, force.z, moment.x, moment.y, moment.z]
        })
        .collect()
}
