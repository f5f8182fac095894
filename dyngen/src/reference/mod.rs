//! The reference interpreter: the dynamics computed the obvious way, for checking everything
//! else against.
//!
//! Deliberately independent of the generator's recursive algorithms: it uses world-frame
//! forward kinematics and geometric Jacobians, the Lagrangian form of the mass matrix
//!
//! ```text
//! M = sum_i ( m_i Jv_i^T Jv_i + Jw_i^T R_i I_i R_i^T Jw_i ) + diag(n^2 I_r),
//! ```
//!
//! exact (analytic) partial derivatives of M for the Christoffel-consistent Coriolis matrix,
//! and G as the gradient of the potential energy. Clear rather than fast: O(n^3) and more.
//!
//! What each quantity includes:
//! - [`mass_matrix`]: links, payloads and reflected rotor inertia `n^2 I_r`.
//! - [`coriolis_matrix`]: `C_ij = sum_k Gamma_ijk qd_k`, so that `dM/dt = C + C^T`.
//! - [`gravity`]: gravity on every body plus the description's constant forces (`dV/dq`).
//! - [`friction`]: viscous and Coulomb friction at the joints.
//! - [`inverse_dynamics`]: `M qdd + C qd + G + friction`.
//! - [`forward_dynamics`]: its inverse by a Cholesky solve.
//! - [`joint_wrenches`]: what each joint transmits, from every body's Newton-Euler equations
//!   in world axes summed over the bodies it carries.
//! - [`state_derivative`]: the robot with paper 004's DC-motor and hydraulic drives.
//!
//! Every function is generic over its scalar ([`Real`]): on `f64` it computes the quantity, on
//! [`Dual`] numbers it also carries one exact directional derivative, which is how
//! [`inverse_dynamics_derivatives`] and its siblings differentiate the dynamics without finite
//! differences and without the generator's graph.

mod derivatives;
mod dual;
pub mod floating;
mod frames;
pub mod mimic;
mod wrenches;

pub use derivatives::{forward_dynamics_derivatives, inverse_dynamics_derivatives, state_jacobian};
pub use dual::{Dual, Real};
pub use frames::{frame_bias_acceleration, frame_jacobian, frame_pose, frame_velocity};
pub use wrenches::joint_wrenches;

use crate::model::{Drive, JointKind, Robot};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

fn c<R: Real>(x: f64) -> R {
    R::from_f64(x)
}

fn v3<R: Real>(a: &[f64; 3]) -> Vector3<R> {
    Vector3::new(c(a[0]), c(a[1]), c(a[2]))
}

fn m3<R: Real>(a: &[[f64; 3]; 3]) -> Matrix3<R> {
    Matrix3::from_fn(|i, j| c(a[i][j]))
}

/// The rotation by `angle` about the unit `axis` (Rodrigues: `I + sin K + (1 - cos) K^2`).
fn axis_angle<R: Real>(axis: &Vector3<R>, angle: R) -> Matrix3<R> {
    let k = skew(axis);
    Matrix3::identity() + k * angle.sin() + k * k * (R::one() - angle.cos())
}

/// World-frame poses of every body and joint axis at one configuration.
#[derive(Debug, Clone)]
pub struct Kinematics<R: Real = f64> {
    /// Orientation of body `i + 1` (the body joint `i` moves).
    pub rotation: Vec<Matrix3<R>>,
    /// Origin of body `i + 1`.
    pub origin: Vec<Vector3<R>>,
    /// Centre of mass of body `i + 1`.
    pub com: Vec<Vector3<R>>,
    /// Unit axis of joint `i`.
    pub axis: Vec<Vector3<R>>,
    /// A point on the axis of joint `i` (its frame origin).
    pub point: Vec<Vector3<R>>,
}

/// Forward kinematics, body by body from the base.
pub fn kinematics<R: Real>(robot: &Robot, q: &[R]) -> Kinematics<R> {
    kinematics_from(robot, q, (Matrix3::identity(), Vector3::zeros()))
}

/// Forward kinematics of the joints `q` from the root link at `(rotation, origin)`.
pub fn kinematics_from<R: Real>(
    robot: &Robot,
    q: &[R],
    root: (Matrix3<R>, Vector3<R>),
) -> Kinematics<R> {
    let n = robot.dof();
    let mut k = Kinematics {
        rotation: Vec::with_capacity(n),
        origin: Vec::with_capacity(n),
        com: Vec::with_capacity(n),
        axis: Vec::with_capacity(n),
        point: Vec::with_capacity(n),
    };
    for (i, joint) in robot.joints.iter().enumerate() {
        let (parent_rotation, parent_origin) = match joint.parent {
            Some(p) => (k.rotation[p], k.origin[p]),
            None => root,
        };
        let frame_rotation = parent_rotation * m3(&joint.placement.rotation);
        let frame_origin = parent_origin + parent_rotation * v3(&joint.placement.translation);
        let local_axis = v3(&joint.axis);
        let axis = frame_rotation * local_axis;
        let (rotation, origin) = match joint.kind {
            JointKind::Revolute => (frame_rotation * axis_angle(&local_axis, q[i]), frame_origin),
            JointKind::Prismatic => (frame_rotation, frame_origin + axis * q[i]),
        };
        k.com.push(origin + rotation * v3(&joint.body.com));
        k.rotation.push(rotation);
        k.origin.push(origin);
        k.axis.push(axis);
        k.point.push(frame_origin);
    }
    k
}

impl<R: Real> Kinematics<R> {
    /// Angular velocity of the motion of joint `l` per unit rate (zero for prismatic joints).
    fn omega(&self, robot: &Robot, l: usize) -> Vector3<R> {
        match robot.joints[l].kind {
            JointKind::Revolute => self.axis[l],
            JointKind::Prismatic => Vector3::zeros(),
        }
    }

    /// Velocity of the world point `x` per unit rate of joint `l`, if `x` moves with it.
    fn point_velocity(&self, robot: &Robot, l: usize, x: &Vector3<R>) -> Vector3<R> {
        match robot.joints[l].kind {
            JointKind::Revolute => self.axis[l].cross(&(x - self.point[l])),
            JointKind::Prismatic => self.axis[l],
        }
    }

    /// Geometric Jacobian of a point `x` fixed on body `body`: (linear 3 x n, angular 3 x n).
    pub fn jacobian(&self, robot: &Robot, body: usize, x: &Vector3<R>) -> (DMatrix<R>, DMatrix<R>) {
        let n = robot.dof();
        let mut jv = DMatrix::zeros(3, n);
        let mut jw = DMatrix::zeros(3, n);
        for j in 0..n {
            if robot.supports(j, body) {
                jv.set_column(j, &self.point_velocity(robot, j, x));
                jw.set_column(j, &self.omega(robot, j));
            }
        }
        (jv, jw)
    }

    /// Partial derivatives, with respect to `q_l`, of the linear and angular Jacobians of a
    /// point `x` fixed on body `body`. Each column `j` is differentiated exactly: the axis
    /// `s_j` and axis point `p_j` move with every joint strictly above `j`, the point `x` with
    /// every joint at or above `body`.
    fn jacobian_derivative(
        &self,
        robot: &Robot,
        body: usize,
        x: &Vector3<R>,
        l: usize,
    ) -> (DMatrix<R>, DMatrix<R>) {
        let n = robot.dof();
        let mut djv = DMatrix::zeros(3, n);
        let mut djw = DMatrix::zeros(3, n);
        if !robot.supports(l, body) {
            return (djv, djw);
        }
        let omega_l = self.omega(robot, l);
        let dx = self.point_velocity(robot, l, x);
        for j in 0..n {
            if !robot.supports(j, body) {
                continue;
            }
            let above = l != j && robot.supports(l, j);
            let ds = if above {
                omega_l.cross(&self.axis[j])
            } else {
                Vector3::zeros()
            };
            let dp = if above {
                self.point_velocity(robot, l, &self.point[j])
            } else {
                Vector3::zeros()
            };
            match robot.joints[j].kind {
                JointKind::Revolute => {
                    let dv = ds.cross(&(x - self.point[j])) + self.axis[j].cross(&(dx - dp));
                    djv.set_column(j, &dv);
                    djw.set_column(j, &ds);
                }
                JointKind::Prismatic => djv.set_column(j, &ds),
            }
        }
        (djv, djw)
    }

    /// `R_i I_i R_i^T`: the inertia of body `i` about its COM in world axes.
    fn world_inertia(&self, robot: &Robot, i: usize) -> Matrix3<R> {
        self.rotation[i] * m3(&robot.joints[i].body.inertia) * self.rotation[i].transpose()
    }
}

fn skew<R: Real>(w: &Vector3<R>) -> Matrix3<R> {
    let o = R::zero();
    Matrix3::new(o, -w.z, w.y, w.z, o, -w.x, -w.y, w.x, o)
}

fn dynamic<R: Real>(m: &Matrix3<R>) -> DMatrix<R> {
    DMatrix::from_fn(3, 3, |a, b| m[(a, b)])
}

/// The joint-space inertia matrix M(q), full and symmetric.
pub fn mass_matrix<R: Real>(robot: &Robot, q: &[R]) -> DMatrix<R> {
    let k = kinematics(robot, q);
    let n = robot.dof();
    let mut m = DMatrix::zeros(n, n);
    for (i, joint) in robot.joints.iter().enumerate() {
        let (jv, jw) = k.jacobian(robot, i, &k.com[i]);
        let inertia = dynamic(&k.world_inertia(robot, i));
        m += jv.transpose() * &jv * c::<R>(joint.body.mass) + jw.transpose() * inertia * &jw;
    }
    for (i, joint) in robot.joints.iter().enumerate() {
        m[(i, i)] += c(joint.actuator.reflected_inertia());
    }
    m
}

/// `dM/dq_l` for every `l`, exactly.
pub fn mass_matrix_derivatives<R: Real>(robot: &Robot, q: &[R]) -> Vec<DMatrix<R>> {
    let k = kinematics(robot, q);
    let n = robot.dof();
    (0..n)
        .map(|l| {
            let mut dm = DMatrix::zeros(n, n);
            for (i, joint) in robot.joints.iter().enumerate() {
                if !robot.supports(l, i) {
                    continue;
                }
                let (jv, jw) = k.jacobian(robot, i, &k.com[i]);
                let (djv, djw) = k.jacobian_derivative(robot, i, &k.com[i], l);
                let world = k.world_inertia(robot, i);
                let w = skew(&k.omega(robot, l));
                let dworld = dynamic(&(w * world - world * w));
                let world = dynamic(&world);
                let linear = djv.transpose() * &jv;
                let angular = djw.transpose() * &world * &jw;
                dm += (&linear + linear.transpose()) * c::<R>(joint.body.mass)
                    + &angular
                    + angular.transpose()
                    + jw.transpose() * dworld * &jw;
            }
            dm
        })
        .collect()
}

/// The Christoffel-consistent Coriolis matrix:
/// `C_ij = sum_k 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) qd_k`.
pub fn coriolis_matrix<R: Real>(robot: &Robot, q: &[R], qd: &[R]) -> DMatrix<R> {
    let dm = mass_matrix_derivatives(robot, q);
    let n = robot.dof();
    let half = c::<R>(0.5);
    DMatrix::from_fn(n, n, |i, j| {
        (0..n)
            .map(|k| half * (dm[k][(i, j)] + dm[j][(i, k)] - dm[i][(j, k)]) * qd[k])
            .sum()
    })
}

/// G(q) = dV/dq: gravity on every body, the description's constant forces, and each
/// hydraulic piston's weight.
pub fn gravity<R: Real>(robot: &Robot, q: &[R]) -> DVector<R> {
    let k = kinematics(robot, q);
    let g = v3::<R>(&robot.gravity);
    let mut out = DVector::zeros(robot.dof());
    for (i, joint) in robot.joints.iter().enumerate() {
        let (jv, _) = k.jacobian(robot, i, &k.com[i]);
        out -= jv.transpose() * (g * c::<R>(joint.body.mass));
    }
    for f in &robot.forces {
        let x = k.origin[f.joint] + k.rotation[f.joint] * v3(&f.point);
        let (jv, _) = k.jacobian(robot, f.joint, &x);
        out -= jv.transpose() * v3::<R>(&f.force);
    }
    // V = -m_p q_i g . a_i(q): d/dq_i = -m_p g . a_i, and a revolute ancestor j turns the
    // axis, d a_i / d q_j = s_j x a_i.
    for (i, mass) in pistons(robot) {
        out[i] -= g.dot(&k.axis[i]) * mass;
        for j in (0..i).filter(|&j| robot.supports(j, i)) {
            if robot.joints[j].kind == JointKind::Revolute {
                out[j] -= g.dot(&k.axis[j].cross(&k.axis[i])) * q[i] * mass;
            }
        }
    }
    out
}

/// The joints with a hydraulic piston, and its mass.
fn pistons<R: Real>(robot: &Robot) -> impl Iterator<Item = (usize, R)> + '_ {
    robot.joints.iter().enumerate().filter_map(|(i, joint)| {
        let mass = joint.actuator.piston_mass();
        (mass != 0.0).then(|| (i, c::<R>(mass)))
    })
}

/// Joint friction `viscous * qd + coulomb * s(qd)`: `s` is sign (sign(0) = 0, derivative
/// zero) or its smooth form `v / sqrt(v^2 + eps^2)`, see [`crate::model::Actuator`].
pub fn friction<R: Real>(robot: &Robot, qd: &[R]) -> DVector<R> {
    DVector::from_iterator(
        robot.dof(),
        robot.joints.iter().zip(qd).map(|(joint, &v)| {
            let a = &joint.actuator;
            let direction = if a.coulomb_smoothing > 0.0 {
                let e = c::<R>(a.coulomb_smoothing);
                v / (v * v + e * e).sqrt()
            } else {
                c(a.coulomb_direction(v.value()))
            };
            c::<R>(a.viscous) * v + c::<R>(a.coulomb) * direction
        }),
    )
}

/// `tau = M qdd + C qd + G + friction`.
pub fn inverse_dynamics<R: Real>(robot: &Robot, q: &[R], qd: &[R], qdd: &[R]) -> DVector<R> {
    let qd_v = DVector::from_column_slice(qd);
    let qdd_v = DVector::from_column_slice(qdd);
    mass_matrix(robot, q) * qdd_v
        + coriolis_matrix(robot, q, qd) * qd_v
        + gravity(robot, q)
        + friction(robot, qd)
}

/// The configuration where M is not positive definite (a massless chain, for example).
#[derive(Debug, Clone, PartialEq)]
pub struct SingularMassMatrix;

impl std::fmt::Display for SingularMassMatrix {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("the mass matrix is not positive definite at this configuration")
    }
}

/// Solves `m x = b` for a symmetric positive definite `m` by the textbook Cholesky
/// factorisation `m = L L^T` and two triangular solves.
fn cholesky_solve<R: Real>(
    m: &DMatrix<R>,
    b: &DVector<R>,
) -> Result<DVector<R>, SingularMassMatrix> {
    let n = m.nrows();
    let mut l = DMatrix::<R>::zeros(n, n);
    for j in 0..n {
        let mut d = m[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        if d.value().partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return Err(SingularMassMatrix);
        }
        l[(j, j)] = d.sqrt();
        for i in j + 1..n {
            let mut s = m[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s / l[(j, j)];
        }
    }
    let mut y = b.clone();
    for i in 0..n {
        for k in 0..i {
            let t = l[(i, k)] * y[k];
            y[i] -= t;
        }
        y[i] /= l[(i, i)];
    }
    for i in (0..n).rev() {
        for k in i + 1..n {
            let t = l[(k, i)] * y[k];
            y[i] -= t;
        }
        y[i] /= l[(i, i)];
    }
    Ok(y)
}

/// `qdd = M^-1 (tau - C qd - G - friction)`, by Cholesky factorisation of M.
pub fn forward_dynamics<R: Real>(
    robot: &Robot,
    q: &[R],
    qd: &[R],
    tau: &[R],
) -> Result<DVector<R>, SingularMassMatrix> {
    let qd_v = DVector::from_column_slice(qd);
    let rhs = DVector::from_column_slice(tau)
        - coriolis_matrix(robot, q, qd) * qd_v
        - gravity(robot, q)
        - friction(robot, qd);
    cholesky_solve(&mass_matrix(robot, q), &rhs)
}

/// Paper 004's robot-and-drive state model `x' = f(x, u)`, `x = (q, qd, p)`, written out
/// from the drive laws in [`Drive`] over this module's forward dynamics.
pub fn state_derivative<R: Real>(
    robot: &Robot,
    x: &[R],
    u: &[R],
) -> Result<DVector<R>, SingularMassMatrix> {
    let n = robot.dof();
    let (q, qd) = (&x[..n], &x[n..2 * n]);
    let mut pressure = x[2 * n..].iter();
    let mut pressure_rates = Vec::new();
    let mut tau = vec![R::zero(); n];
    for (i, joint) in robot.joints.iter().enumerate() {
        let gear = c::<R>(joint.actuator.gear_ratio);
        tau[i] = match joint.actuator.drive {
            Drive::Torque => u[i],
            Drive::DcMotor {
                resistance: r,
                torque_constant: k,
                viscous: kd,
            } => {
                let (r, k, kd) = (c::<R>(r), c::<R>(k), c::<R>(kd));
                let current = (u[i] - k * gear * qd[i]) / r;
                gear * (k * current - kd * gear * qd[i])
            }
            Drive::Hydraulic {
                piston_area: s,
                leakage: l,
                bulk_modulus: b,
                volume: v,
                flow_gain: kq,
                pressure_gain: kc,
                ..
            } => {
                let p = *pressure
                    .next()
                    .expect("x holds one pressure per hydraulic joint");
                let flow = c::<R>(kq) * u[i] - c::<R>(kc) * p;
                let stiffness = c::<R>(4.0 * b / v);
                pressure_rates.push(stiffness * (flow - c::<R>(l) * p - c::<R>(s) * qd[i]));
                c::<R>(s) * p
            }
        };
    }
    let qdd = forward_dynamics(robot, q, qd, &tau)?;
    Ok(DVector::from_iterator(
        x.len(),
        qd.iter()
            .copied()
            .chain(qdd.iter().copied())
            .chain(pressure_rates),
    ))
}

/// `1/2 qd^T M qd`, rotor energy included.
pub fn kinetic_energy<R: Real>(robot: &Robot, q: &[R], qd: &[R]) -> R {
    let qd = DVector::from_column_slice(qd);
    c::<R>(0.5) * qd.dot(&(mass_matrix(robot, q) * &qd))
}

/// `V = -sum m_i g . c_i - sum f . p - sum m_p q g . a`, zero at the base origin (the last
/// sum over the hydraulic pistons, each moved by its joint's travel `q` along its axis `a`).
pub fn potential_energy<R: Real>(robot: &Robot, q: &[R]) -> R {
    let k = kinematics(robot, q);
    let g = v3::<R>(&robot.gravity);
    let bodies: R = robot
        .joints
        .iter()
        .enumerate()
        .map(|(i, joint)| -(c::<R>(joint.body.mass) * g.dot(&k.com[i])))
        .sum();
    let forces: R = robot
        .forces
        .iter()
        .map(|f| {
            let x = k.origin[f.joint] + k.rotation[f.joint] * v3(&f.point);
            -v3::<R>(&f.force).dot(&x)
        })
        .sum();
    let pistons: R = pistons::<R>(robot)
        .map(|(i, mass)| -(mass * q[i] * g.dot(&k.axis[i])))
        .sum();
    bodies + forces + pistons
}
