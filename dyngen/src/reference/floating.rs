//! The floating-base reference: the free-flyer's dynamics the textbook way, independent of
//! `algo::floating`'s recursions.
//!
//! Every body, the base among them, is a rigid body with world-frame geometric Jacobians of
//! its centre of mass in the coordinates `v = [base linear, base angular (base frame),
//! joint rates]`: a point `x` moves with the base by `R v_lin + (R w) x (x - p)`. Then
//!
//! ```text
//! M = sum m Jv^T Jv + Jw^T I Jw,   G = -sum m Jv^T g,
//! C v = sum Jv^T m (Jv' v) + Jw^T (I (Jw' v) + w x I w)      (Kane),
//! C = sum J^T (I J' + B J),  B = 1/2 (v x* I - I v x + (I v) xbar)  (Echeandia-Wensing, 6D,
//!                                                               world axes at the origin)
//! ```
//!
//! with every `J'` an exact time derivative by dual numbers along `q' (q, v)`. `integrate`
//! and `difference` go through nalgebra's 4x4 matrix exponential and its quaternions.

use super::{Dual, Kinematics, Real, SingularMassMatrix, c, cholesky_solve, kinematics_from};
use super::{friction, m3, skew, v3};
use crate::model::Robot;
use nalgebra::{DMatrix, DVector, Matrix3, Matrix4, Matrix6, UnitQuaternion, Vector3, Vector6};

/// The base's coordinates in `q` and rates in `v`.
const NQ_BASE: usize = 7;
const NV_BASE: usize = 6;

/// The rotation of the unit quaternion `[x, y, z, w]`: `(w^2 - r.r) I + 2 r r^T + 2 w [r]x`.
fn rotation<R: Real>(quat: &[R]) -> Matrix3<R> {
    let r = Vector3::new(quat[0], quat[1], quat[2]);
    let w = quat[3];
    let two = c::<R>(2.0);
    Matrix3::identity() * (w * w - r.dot(&r)) + r * r.transpose() * two + skew(&r) * (two * w)
}

/// The world poses of the base and of every joint's body.
struct Bodies<R: Real> {
    rotation: Matrix3<R>,
    origin: Vector3<R>,
    joints: Kinematics<R>,
}

fn bodies<R: Real>(robot: &Robot, q: &[R]) -> Bodies<R> {
    let rotation = rotation(&q[3..NQ_BASE]);
    let origin = Vector3::new(q[0], q[1], q[2]);
    Bodies {
        rotation,
        origin,
        joints: kinematics_from(robot, &q[NQ_BASE..], (rotation, origin)),
    }
}

/// One rigid body: which (`None` the base), its mass, centre of mass (world) and inertia
/// about it (world axes).
struct Body<R> {
    on: Option<usize>,
    mass: R,
    com: Vector3<R>,
    inertia: Matrix3<R>,
}

fn each_body<R: Real>(robot: &Robot, b: &Bodies<R>) -> Vec<Body<R>> {
    let base = robot
        .floating()
        .expect("the floating reference is asked only of floating-base robots");
    let world = |r: &Matrix3<R>, i: &[[f64; 3]; 3]| r * m3::<R>(i) * r.transpose();
    let mut out = vec![Body {
        on: None,
        mass: c(base.mass),
        com: b.origin + b.rotation * v3::<R>(&base.com),
        inertia: world(&b.rotation, &base.inertia),
    }];
    for (i, joint) in robot.joints.iter().enumerate() {
        out.push(Body {
            on: Some(i),
            mass: c(joint.body.mass),
            com: b.joints.com[i],
            inertia: world(&b.joints.rotation[i], &joint.body.inertia),
        });
    }
    out
}

/// World Jacobians (linear of the point `x`, angular) of a point fixed on `on`, `3 x NV`.
fn jacobian<R: Real>(
    robot: &Robot,
    b: &Bodies<R>,
    on: Option<usize>,
    x: &Vector3<R>,
) -> (DMatrix<R>, DMatrix<R>) {
    let n = robot.dof();
    let mut jv = DMatrix::zeros(3, NV_BASE + n);
    let mut jw = DMatrix::zeros(3, NV_BASE + n);
    let arm = skew(&(x - b.origin));
    for r in 0..3 {
        for k in 0..3 {
            jv[(r, k)] = b.rotation[(r, k)];
            jw[(r, 3 + k)] = b.rotation[(r, k)];
        }
    }
    let turned = -(arm * b.rotation);
    for r in 0..3 {
        for k in 0..3 {
            jv[(r, 3 + k)] = turned[(r, k)];
        }
    }
    if let Some(body) = on {
        let (v, w) = b.joints.jacobian(robot, body, x);
        jv.columns_mut(NV_BASE, n).copy_from(&v);
        jw.columns_mut(NV_BASE, n).copy_from(&w);
    }
    (jv, jw)
}

/// `q'` for the rates `v`: `p' = R v_lin`, `quat' = 1/2 quat (w, 0)`, the joints' rates.
fn configuration_rate(q: &[f64], v: &[f64]) -> Vec<f64> {
    let r = rotation(&q[3..NQ_BASE]);
    let p = r * Vector3::new(v[0], v[1], v[2]);
    let (qv, qw) = (Vector3::new(q[3], q[4], q[5]), q[6]);
    let w = Vector3::new(v[3], v[4], v[5]);
    let dv = (w * qw + qv.cross(&w)) * 0.5;
    let dw = -qv.dot(&w) * 0.5;
    let mut out = vec![p.x, p.y, p.z, dv.x, dv.y, dv.z, dw];
    out.extend_from_slice(&v[NV_BASE..]);
    out
}

/// `q` moving at `q'`, as duals.
fn moving(q: &[f64], v: &[f64]) -> Vec<Dual> {
    (q.iter().zip(configuration_rate(q, v)))
        .map(|(&re, eps)| Dual { re, eps })
        .collect()
}

fn parts(m: &DMatrix<Dual>) -> (DMatrix<f64>, DMatrix<f64>) {
    (m.map(|d| d.re), m.map(|d| d.eps))
}

/// M(q), `NV x NV`, rotors included.
pub fn mass_matrix(robot: &Robot, q: &[f64]) -> DMatrix<f64> {
    let b = bodies(robot, q);
    let nv = NV_BASE + robot.dof();
    let mut m = DMatrix::zeros(nv, nv);
    for body in each_body(robot, &b) {
        let (jv, jw) = jacobian(robot, &b, body.on, &body.com);
        let inertia = DMatrix::from_fn(3, 3, |r, k| body.inertia[(r, k)]);
        m += jv.transpose() * &jv * body.mass + jw.transpose() * inertia * &jw;
    }
    for (i, joint) in robot.joints.iter().enumerate() {
        m[(NV_BASE + i, NV_BASE + i)] += joint.actuator.reflected_inertia();
    }
    m
}

/// G(q) = -sum m Jv^T g, the base's weight included.
pub fn gravity(robot: &Robot, q: &[f64]) -> DVector<f64> {
    let b = bodies(robot, q);
    let g = v3::<f64>(&robot.gravity);
    let mut out = DVector::zeros(NV_BASE + robot.dof());
    for body in each_body(robot, &b) {
        let (jv, _) = jacobian(robot, &b, body.on, &body.com);
        out -= jv.transpose() * (g * body.mass);
    }
    out
}

/// C(q, v) v by Kane's equations: each body's rate of momentum at zero acceleration,
/// projected by its Jacobians.
pub fn coriolis_vector(robot: &Robot, q: &[f64], v: &[f64]) -> DVector<f64> {
    let (b, bd) = (bodies(robot, q), bodies(robot, &moving(q, v)));
    let vv = DVector::from_column_slice(v);
    let mut out = DVector::zeros(v.len());
    for (body, moving) in each_body(robot, &b).into_iter().zip(each_body(robot, &bd)) {
        let (jv, jw) = jacobian(robot, &b, body.on, &body.com);
        let (jvd, jwd) = jacobian(robot, &bd, moving.on, &moving.com);
        let ((_, jvd), (_, jwd)) = (parts(&jvd), parts(&jwd));
        let w = &jw * &vv;
        let w = Vector3::new(w[0], w[1], w[2]);
        let linear = &jvd * &vv * body.mass;
        let alpha = &jwd * &vv;
        let alpha = Vector3::new(alpha[0], alpha[1], alpha[2]);
        let angular = body.inertia * alpha + w.cross(&(body.inertia * w));
        out += jv.transpose() * linear
            + jw.transpose() * DVector::from_column_slice(angular.as_slice());
    }
    out
}

/// A body's spatial Jacobian (6 x NV, angular rows first) at the world origin, world axes.
fn spatial<R: Real>(jv: &DMatrix<R>, jw: &DMatrix<R>, x: &Vector3<R>) -> DMatrix<R> {
    let shift = DMatrix::from_fn(3, 3, |r, k| skew(x)[(r, k)]);
    let mut out = DMatrix::zeros(6, jv.ncols());
    out.rows_mut(0, 3).copy_from(jw);
    out.rows_mut(3, 3).copy_from(&(jv + shift * jw));
    out
}

/// The spatial inertia (angular first) at the world origin of mass `m` at `c` with inertia
/// `i` about it.
fn spatial_inertia(m: f64, c: &Vector3<f64>, i: &Matrix3<f64>) -> Matrix6<f64> {
    let cx = skew(c);
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(i + cx * cx.transpose() * m));
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(cx * m));
    out.fixed_view_mut::<3, 3>(3, 0)
        .copy_from(&(cx.transpose() * m));
    out.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(Matrix3::identity() * m));
    out
}

/// `v x*` of a spatial motion `(w, v)`: `[[w x, v x], [0, w x]]`.
fn cross_force(v: &Vector6<f64>) -> Matrix6<f64> {
    let (w, l) = (
        skew(&v.fixed_rows::<3>(0).into()),
        skew(&v.fixed_rows::<3>(3).into()),
    );
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&l);
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
    out
}

/// `(f) xbar` of a spatial force `(n, f)`, so that `(f xbar) v = v x* f`:
/// `[[-n x, -f x], [-f x, 0]]`.
fn cross_bar(f: &Vector6<f64>) -> Matrix6<f64> {
    let (n, l) = (
        skew(&f.fixed_rows::<3>(0).into()),
        skew(&f.fixed_rows::<3>(3).into()),
    );
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-n));
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-l));
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-l));
    out
}

/// The Christoffel-consistent Coriolis matrix `sum J^T (I J' + B J)`.
pub fn coriolis_matrix(robot: &Robot, q: &[f64], v: &[f64]) -> DMatrix<f64> {
    let (b, bd) = (bodies(robot, q), bodies(robot, &moving(q, v)));
    let vv = DVector::from_column_slice(v);
    let mut out = DMatrix::zeros(v.len(), v.len());
    for (body, moving) in each_body(robot, &b).into_iter().zip(each_body(robot, &bd)) {
        let (jv, jw) = jacobian(robot, &b, body.on, &body.com);
        let j = spatial(&jv, &jw, &body.com);
        let (jvd, jwd) = jacobian(robot, &bd, moving.on, &moving.com);
        let (_, jd) = parts(&spatial(&jvd, &jwd, &moving.com));
        let inertia = spatial_inertia(body.mass, &body.com, &body.inertia);
        let twist = &j * &vv;
        let twist = Vector6::from_column_slice(twist.as_slice());
        let motion_cross = -cross_force(&twist).transpose();
        let bk = (cross_force(&twist) * inertia - inertia * motion_cross
            + cross_bar(&(inertia * twist)))
            * 0.5;
        let (inertia, bk) = (
            DMatrix::from_column_slice(6, 6, inertia.as_slice()),
            DMatrix::from_column_slice(6, 6, bk.as_slice()),
        );
        out += j.transpose() * (inertia * jd + bk * &j);
    }
    out
}

/// `tau = M a + C v + G + friction`: the base wrench, then the joint torques.
pub fn inverse_dynamics(robot: &Robot, q: &[f64], v: &[f64], a: &[f64]) -> DVector<f64> {
    let mut tau = mass_matrix(robot, q) * DVector::from_column_slice(a)
        + coriolis_vector(robot, q, v)
        + gravity(robot, q);
    for (i, f) in friction(robot, &v[NV_BASE..]).iter().enumerate() {
        tau[NV_BASE + i] += f;
    }
    tau
}

/// `a = M^-1 (tau - C v - G - friction)` by Cholesky.
pub fn forward_dynamics(
    robot: &Robot,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
) -> Result<DVector<f64>, SingularMassMatrix> {
    let zero = vec![0.0; v.len()];
    let rhs = DVector::from_column_slice(tau) - inverse_dynamics(robot, q, v, &zero);
    cholesky_solve(&mass_matrix(robot, q), &rhs)
}

/// `1/2 v^T M v`.
pub fn kinetic_energy(robot: &Robot, q: &[f64], v: &[f64]) -> f64 {
    let v = DVector::from_column_slice(v);
    0.5 * v.dot(&(mass_matrix(robot, q) * &v))
}

/// `-sum m g . c` over the base and every body.
pub fn potential_energy(robot: &Robot, q: &[f64]) -> f64 {
    let b = bodies(robot, q);
    let g = v3::<f64>(&robot.gravity);
    each_body(robot, &b)
        .iter()
        .map(|body| -body.mass * g.dot(&body.com))
        .sum()
}

/// The base pose of `q` as a 4x4 homogeneous matrix.
fn pose(q: &[f64]) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    m.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&rotation(&q[3..NQ_BASE]));
    m.fixed_view_mut::<3, 1>(0, 3)
        .copy_from(&Vector3::new(q[0], q[1], q[2]));
    m
}

/// `q` moved along `v` for `dt`: the base pose times the matrix exponential of its twist,
/// the joints by `v dt`. The quaternion is the one of the result with `w >= 0`.
pub fn integrate(q: &[f64], v: &[f64], dt: f64) -> Vec<f64> {
    let (l, w) = (
        Vector3::new(v[0], v[1], v[2]) * dt,
        Vector3::new(v[3], v[4], v[5]) * dt,
    );
    let mut twist = Matrix4::zeros();
    twist.fixed_view_mut::<3, 3>(0, 0).copy_from(&skew(&w));
    twist.fixed_view_mut::<3, 1>(0, 3).copy_from(&l);
    let next = pose(q) * twist.exp();
    let r: Matrix3<f64> = next.fixed_view::<3, 3>(0, 0).into();
    let quat = UnitQuaternion::from_matrix(&r);
    let quat = if quat.w < 0.0 {
        -quat.into_inner()
    } else {
        quat.into_inner()
    };
    let mut out = vec![next[(0, 3)], next[(1, 3)], next[(2, 3)]];
    out.extend([quat.i, quat.j, quat.k, quat.w]);
    out.extend(
        q[NQ_BASE..]
            .iter()
            .zip(&v[NV_BASE..])
            .map(|(q, v)| q + v * dt),
    );
    out
}

/// The rates from `q0` to `q1` in unit time: the base's from nalgebra's logarithm of the
/// relative rotation and `V^-1` of its series, the joints' `q1 - q0`.
pub fn difference(q0: &[f64], q1: &[f64]) -> Vec<f64> {
    let (r0, r1) = (rotation(&q0[3..NQ_BASE]), rotation(&q1[3..NQ_BASE]));
    let relative = UnitQuaternion::from_matrix(&(r0.transpose() * r1));
    let w = relative.scaled_axis();
    let p = r0.transpose() * Vector3::new(q1[0] - q0[0], q1[1] - q0[1], q1[2] - q0[2]);
    // V = sum_k [w]x^k / (k + 1)!
    let k = skew(&w);
    let (mut v, mut term) = (Matrix3::identity(), Matrix3::identity());
    for n in 1..40 {
        term = term * k / (n as f64 + 1.0);
        v += term;
    }
    let l = v
        .lu()
        .solve(&p)
        .expect("V is invertible for rotations below pi");
    let mut out = vec![l.x, l.y, l.z, w.x, w.y, w.z];
    out.extend(q1[NQ_BASE..].iter().zip(&q0[NQ_BASE..]).map(|(a, b)| a - b));
    out
}

/// Frame `k`'s axes (columns) and origin in the world.
fn frame_on<R: Real>(robot: &Robot, b: &Bodies<R>, k: usize) -> (Matrix3<R>, Vector3<R>) {
    let f = &robot.frames[k];
    let (rot, origin) = match f.joint {
        Some(j) => (b.joints.rotation[j], b.joints.origin[j]),
        None => (b.rotation, b.origin),
    };
    (
        rot * m3::<R>(&f.offset.rotation),
        origin + rot * v3::<R>(&f.offset.translation),
    )
}

/// Frame `k`'s pose in the world.
pub fn frame_pose(robot: &Robot, q: &[f64], k: usize) -> (Matrix3<f64>, Vector3<f64>) {
    frame_on(robot, &bodies(robot, q), k)
}

fn frame_jacobian_of<R: Real>(robot: &Robot, b: &Bodies<R>, k: usize) -> DMatrix<R> {
    let (_, x) = frame_on(robot, b, k);
    let (jv, jw) = jacobian(robot, b, robot.frames[k].joint, &x);
    let mut out = DMatrix::zeros(6, jv.ncols());
    out.rows_mut(0, 3).copy_from(&jv);
    out.rows_mut(3, 3).copy_from(&jw);
    out
}

/// Frame `k`'s Jacobian, `6 x NV`: its origin's linear velocity, then its angular velocity,
/// world axes.
pub fn frame_jacobian(robot: &Robot, q: &[f64], k: usize) -> DMatrix<f64> {
    frame_jacobian_of(robot, &bodies(robot, q), k)
}

/// `J v`.
pub fn frame_velocity(robot: &Robot, q: &[f64], v: &[f64], k: usize) -> DVector<f64> {
    frame_jacobian(robot, q, k) * DVector::from_column_slice(v)
}

/// `J' v`, `J'` exact by duals along `q'(q, v)`.
pub fn frame_bias_acceleration(robot: &Robot, q: &[f64], v: &[f64], k: usize) -> DVector<f64> {
    let (_, rate) = parts(&frame_jacobian_of(robot, &bodies(robot, &moving(q, v)), k));
    rate * DVector::from_column_slice(v)
}

/// The whole robot's centre of mass in the world.
pub fn center_of_mass(robot: &Robot, q: &[f64]) -> Vector3<f64> {
    let all = each_body(robot, &bodies(robot, q));
    let mass: f64 = all.iter().map(|b| b.mass).sum();
    all.iter().map(|b| b.com * b.mass).sum::<Vector3<f64>>() / mass
}

/// `A_G`, `6 x NV`: per body, its linear momentum `m Jv` and its angular momentum about the
/// whole robot's centre of mass `I Jw + m (c_i - c) x Jv`, summed.
pub fn centroidal_momentum_matrix(robot: &Robot, q: &[f64]) -> DMatrix<f64> {
    let b = bodies(robot, q);
    let c = center_of_mass(robot, q);
    let mut out = DMatrix::zeros(6, NV_BASE + robot.dof());
    for body in each_body(robot, &b) {
        let (jv, jw) = jacobian(robot, &b, body.on, &body.com);
        let arm = DMatrix::from_fn(3, 3, |r, k| skew(&(body.com - c))[(r, k)]);
        let inertia = DMatrix::from_fn(3, 3, |r, k| body.inertia[(r, k)]);
        let mut rows = out.rows_mut(0, 3);
        rows += &jv * body.mass;
        let mut rows = out.rows_mut(3, 3);
        rows += inertia * &jw + arm * &jv * body.mass;
    }
    out
}
