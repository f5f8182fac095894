//! Frame kinematics, written once over a [`Context`] like the dynamics: a frame's pose in the
//! root frame, its Jacobian, its velocity and its bias acceleration `J' q'`, all in root axes
//! at the frame's origin (Pinocchio's LOCAL_WORLD_ALIGNED). Each function walks only the
//! chain from the root to the frame's body.
//!
//! The velocity and the bias acceleration come from a forward recursion of the bodies'
//! angular velocity and acceleration and of their origins' classical velocity and
//! acceleration, not from the Jacobian, so that `J q' = v` is a check between two routes.

use super::prepare::{Kind, Model};
use crate::geom::{Mat3, Vec3, add, cross, lit3, mat_vec, scale, sub};
use crate::sym::{Context, Scalar};

/// A body of the chain in the root frame.
struct Placed<S> {
    joint: usize,
    /// The body's axes (columns) and origin.
    rot: Mat3<S>,
    origin: Vec3<S>,
    /// Its joint's axis and the joint frame's origin (the body origin at `q = 0`).
    axis: Vec3<S>,
    joint_origin: Vec3<S>,
}

/// The joints from the root to the body that carries `frame`, root first.
fn chain(m: &Model, frame: usize) -> Vec<usize> {
    let mut joints: Vec<usize> = m.frames[frame]
        .joint
        .into_iter()
        .flat_map(|b| std::iter::once(b).chain(m.ancestors(b)))
        .collect();
    joints.reverse();
    joints
}

fn lit_mat<C: Context>(cx: &C, m: &Mat3) -> Mat3<C::S> {
    m.map(|row| lit3(cx, row))
}

/// `a b` for a matrix of scalars and one of constants, entry by entry in a fixed order.
fn mat_mul_lit<C: Context>(cx: &C, a: &Mat3<C::S>, b: &Mat3) -> Mat3<C::S> {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            a[i][0] * cx.lit(b[0][j]) + a[i][1] * cx.lit(b[1][j]) + a[i][2] * cx.lit(b[2][j])
        })
    })
}

fn column<S: Copy>(m: &Mat3<S>, k: usize) -> Vec3<S> {
    [m[0][k], m[1][k], m[2][k]]
}

/// The chain's bodies placed at configuration `q`.
fn place<C: Context>(cx: &C, m: &Model, q: &[C::S], chain: &[usize]) -> Vec<Placed<C::S>> {
    let mut placed: Vec<Placed<C::S>> = Vec::with_capacity(chain.len());
    for &j in chain {
        let body = place_body(cx, m, q, j, placed.last());
        placed.push(body);
    }
    placed
}

/// Every body's axes in the root frame (its columns), the whole tree from the root.
pub(crate) fn body_axes<C: Context>(cx: &C, m: &Model, q: &[C::S]) -> Vec<Mat3<C::S>> {
    let mut placed: Vec<Placed<C::S>> = Vec::with_capacity(m.dof());
    for j in 0..m.dof() {
        let parent = m.joints[j].parent.map(|p| &placed[p]);
        let body = place_body(cx, m, q, j, parent);
        placed.push(body);
    }
    placed.into_iter().map(|b| b.rot).collect()
}

/// Body `j` placed at configuration `q`, on its parent's body (`None`: the root).
fn place_body<C: Context>(
    cx: &C,
    m: &Model,
    q: &[C::S],
    j: usize,
    parent: Option<&Placed<C::S>>,
) -> Placed<C::S> {
    let (zero, one) = (cx.lit(0.0), cx.lit(1.0));
    let joint = &m.joints[j];
    let (parent_rot, parent_origin) = match parent {
        Some(p) => (p.rot, p.origin),
        None => (
            [[one, zero, zero], [zero, one, zero], [zero, zero, one]],
            [zero; 3],
        ),
    };
    let turned = mat_mul_lit(cx, &parent_rot, &joint.rot);
    let joint_origin = add(parent_origin, mat_vec(parent_rot, lit3(cx, joint.trans)));
    let axis = column(&turned, 2);
    let (rot, origin) = match joint.kind {
        Kind::Revolute => {
            let (c, s) = (q[j].cos(), q[j].sin());
            let (x, y) = (column(&turned, 0), column(&turned, 1));
            // turned * Rz(q): the x and y columns turn, z stays.
            let cx_ = add(scale(x, c), scale(y, s));
            let cy = sub(scale(y, c), scale(x, s));
            let rot = std::array::from_fn(|i| [cx_[i], cy[i], axis[i]]);
            (rot, joint_origin)
        }
        Kind::Prismatic => (turned, add(joint_origin, scale(axis, q[j]))),
    };
    Placed {
        joint: j,
        rot,
        origin,
        axis,
        joint_origin,
    }
}

/// The frame's axes and origin in the root frame, given its body's.
fn frame_of<C: Context>(
    cx: &C,
    m: &Model,
    frame: usize,
    body: Option<&Placed<C::S>>,
) -> (Mat3<C::S>, Vec3<C::S>) {
    let f = &m.frames[frame];
    match body {
        None => (lit_mat(cx, &f.rot), lit3(cx, f.trans)),
        Some(b) => (
            mat_mul_lit(cx, &b.rot, &f.rot),
            add(b.origin, mat_vec(b.rot, lit3(cx, f.trans))),
        ),
    }
}

/// Rotation rows, then translation: 12 values.
pub fn frame_pose<C: Context>(cx: &C, m: &Model, q: &[C::S], frame: usize) -> Vec<C::S> {
    let placed = place(cx, m, q, &chain(m, frame));
    let (rot, origin) = frame_of(cx, m, frame, placed.last());
    rot.into_iter().flatten().chain(origin).collect()
}

/// Six rows of DOF columns: the origin's linear velocity, then the angular velocity, per
/// unit joint rate.
pub fn frame_jacobian<C: Context>(cx: &C, m: &Model, q: &[C::S], frame: usize) -> Vec<C::S> {
    let placed = place(cx, m, q, &chain(m, frame));
    let (_, origin) = frame_of(cx, m, frame, placed.last());
    let zero = cx.lit(0.0);
    let mut rows = vec![vec![zero; m.dof()]; 6];
    for b in &placed {
        let (linear, angular) = match m.joints[b.joint].kind {
            Kind::Revolute => (cross(b.axis, sub(origin, b.joint_origin)), b.axis),
            Kind::Prismatic => (b.axis, [zero; 3]),
        };
        for k in 0..3 {
            rows[k][b.joint] = linear[k];
            rows[3 + k][b.joint] = angular[k];
        }
    }
    rows.into_iter().flatten().collect()
}

/// The frame origin's velocity, the frame's angular velocity, the origin's acceleration and
/// the frame's angular acceleration (at `qdd = 0`), by the forward recursion.
pub(crate) fn motion<C: Context>(
    cx: &C,
    m: &Model,
    q: &[C::S],
    qd: &[C::S],
    frame: usize,
) -> [Vec3<C::S>; 4] {
    let placed = place(cx, m, q, &chain(m, frame));
    let zero = [cx.lit(0.0); 3];
    let (mut w, mut alpha, mut v, mut a, mut p) = (zero, zero, zero, zero, zero);
    // Moves the tracked point, fixed on the current body, to `to`.
    let transfer = |to: Vec3<C::S>,
                    w: Vec3<C::S>,
                    alpha: Vec3<C::S>,
                    v: Vec3<C::S>,
                    a: Vec3<C::S>,
                    p: Vec3<C::S>| {
        let r = sub(to, p);
        let wr = cross(w, r);
        (add(v, wr), add(add(a, cross(alpha, r)), cross(w, wr)))
    };
    for b in &placed {
        (v, a) = transfer(b.origin, w, alpha, v, a, p);
        let rate = scale(b.axis, qd[b.joint]);
        match m.joints[b.joint].kind {
            Kind::Revolute => {
                alpha = add(alpha, cross(w, rate));
                w = add(w, rate);
            }
            Kind::Prismatic => {
                v = add(v, rate);
                let coriolis = cross(w, rate);
                a = add(a, add(coriolis, coriolis));
            }
        }
        p = b.origin;
    }
    let (_, origin) = frame_of(cx, m, frame, placed.last());
    (v, a) = transfer(origin, w, alpha, v, a, p);
    [v, w, a, alpha]
}

/// The origin's linear velocity and the angular velocity: `J(q) q'`.
pub fn frame_velocity<C: Context>(
    cx: &C,
    m: &Model,
    q: &[C::S],
    qd: &[C::S],
    frame: usize,
) -> Vec<C::S> {
    let [v, w, ..] = motion(cx, m, q, qd, frame);
    v.into_iter().chain(w).collect()
}

/// `J'(q, q') q'`: the origin's classical acceleration and the angular acceleration at
/// `qdd = 0`.
pub fn frame_bias_acceleration<C: Context>(
    cx: &C,
    m: &Model,
    q: &[C::S],
    qd: &[C::S],
    frame: usize,
) -> Vec<C::S> {
    let [_, _, a, alpha] = motion(cx, m, q, qd, frame);
    a.into_iter().chain(alpha).collect()
}
