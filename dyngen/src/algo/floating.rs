//! Floating-base dynamics (Pinocchio's free-flyer), over the same recursions as a fixed
//! base: the root body moves with the base's velocity and acceleration instead of resting,
//! and it is itself a body whose six coordinates head M, C, G and tau.
//!
//! Coordinates: `q = [x, y, z, qx, qy, qz, qw, joints..]`, the base origin in the world and
//! the unit quaternion of its orientation (taken as given, not normalised, as Pinocchio
//! does); `v = [vx, vy, vz, wx, wy, wz, joint rates..]`, the base origin's velocity and the
//! base's angular velocity, both in the base frame; accelerations `a` are the rates of `v`;
//! the base's generalised forces are the wrench `[force, moment]` on it, base frame, about
//! its origin.

use super::kinematics;
use super::prepare::Model;
use super::spatial::{Accelerations, Force, Inertia, JointTransform, Motion};
use super::{Matrix, friction, reflected};
use crate::geom::{Mat3, Vec3, add, cross, dot, lit3, mat_mul, mat_t_vec, mat_vec, scale, sub};
use crate::sym::Context;

/// The base's coordinates in `q` and rates in `v`.
pub const BASE_NQ: usize = 7;
pub const BASE_NV: usize = 6;

/// The rotation (base axes to world axes) of the unit quaternion `[x, y, z, w]`.
pub fn rotation<C: Context>(cx: &C, quat: &[C::S]) -> Mat3<C::S> {
    let [x, y, z, w] = [quat[0], quat[1], quat[2], quat[3]];
    let (one, two) = (cx.lit(1.0), cx.lit(2.0));
    let (xx, yy, zz) = (x * x, y * y, z * z);
    let (xy, xz, yz) = (x * y, x * z, y * z);
    let (wx, wy, wz) = (w * x, w * y, w * z);
    [
        [one - two * (yy + zz), two * (xy - wz), two * (xz + wy)],
        [two * (xy + wz), one - two * (xx + zz), two * (yz - wx)],
        [two * (xz - wy), two * (yz + wx), one - two * (xx + yy)],
    ]
}

/// Six base rates `[linear, angular]` as a motion vector.
fn motion<S: Copy>(v: &[S]) -> Motion<S> {
    Motion {
        w: [v[3], v[4], v[5]],
        v: [v[0], v[1], v[2]],
    }
}

/// A force as the base's six generalised forces `[force, moment]`.
fn wrench<S: Copy>(f: Force<S>) -> [S; 6] {
    [f.f[0], f.f[1], f.f[2], f.n[0], f.n[1], f.n[2]]
}

/// The base's coordinate `k` as a unit motion (`k < 3` linear, else angular).
fn unit<C: Context>(cx: &C, k: usize) -> Motion<C::S> {
    let e = |i: usize| cx.lit(if i == k { 1.0 } else { 0.0 });
    Motion {
        v: [e(0), e(1), e(2)],
        w: [e(3), e(4), e(5)],
    }
}

/// The base body's inertia in its frame.
fn base_inertia<C: Context>(cx: &C, m: &Model) -> Inertia<C::S> {
    let b = m
        .floating
        .as_ref()
        .expect("floating-base functions are asked only of floating-base models");
    Inertia {
        m: cx.lit(b.mass),
        h: lit3(cx, b.h),
        i: b.inertia.map(|x| cx.lit(x)),
    }
}

/// World gravity in base axes.
fn gravity_in_base<C: Context>(cx: &C, m: &Model, q: &[C::S]) -> Vec3<C::S> {
    mat_t_vec(rotation(cx, &q[3..7]), lit3(cx, m.gravity))
}

/// `tau = M(q) a + C(q, v) v + G(q) + friction`: the base wrench, then the joint torques.
pub fn inverse_dynamics<C: Context>(
    cx: &C,
    m: &Model,
    q: &[C::S],
    v: &[C::S],
    a: &[C::S],
) -> Vec<C::S> {
    let (qj, vj, aj) = (&q[BASE_NQ..], &v[BASE_NV..], &a[BASE_NV..]);
    // Gravity as the base accelerating at -g, as for a fixed base.
    let g = gravity_in_base(cx, m, q);
    let vb = motion(&v[..BASE_NV]);
    let ab = motion(&a[..BASE_NV]);
    let ab = Motion {
        w: ab.w,
        v: std::array::from_fn(|k| ab.v[k] - g[k]),
    };
    let base = Accelerations::from_spatial(vb, ab);
    let ((x, f), to_base) = super::joint_forces_from(cx, m, qj, vj, aj, &base, true);
    let fb = base_inertia(cx, m).force_for(&base).plus(to_base);
    let fr = friction(cx, m, vj);
    let joints = (x.iter().zip(&f).enumerate())
        .map(|(i, (x, f))| x.subspace(cx).dot(*f) + reflected(cx, &m.joints[i]) * aj[i] + fr[i]);
    wrench(fb).into_iter().chain(joints).collect()
}

/// G(q): inverse dynamics at rest, the base's weight among it. Without constant forces,
/// from the subtrees' weights (`super::subtree_weights`): the base holds the whole robot's.
pub fn gravity<C: Context>(cx: &C, m: &Model, q: &[C::S]) -> Vec<C::S> {
    if !m.forces.is_empty() {
        let zero = vec![cx.lit(0.0); m.dof() + BASE_NV];
        return inverse_dynamics(cx, m, q, &zero, &zero);
    }
    let lift = gravity_in_base(cx, m, q).map(|g| -g);
    let x = super::transforms(cx, m, &q[BASE_NQ..]);
    let (joints, (mass, h)) = super::subtree_weights(cx, m, &x, lift);
    let base = base_inertia(cx, m);
    let (mass, h) = (base.m + mass, add(base.h, h));
    let weight = Force {
        n: cross(h, lift),
        f: scale(lift, mass),
    };
    wrench(weight).into_iter().chain(joints).collect()
}

/// C(q, v) v: inverse dynamics with no acceleration, gravity or friction.
pub fn coriolis_vector<C: Context>(cx: &C, m: &Model, q: &[C::S], v: &[C::S]) -> Vec<C::S> {
    let base = Accelerations::from_spatial(motion(&v[..BASE_NV]), Motion::zero(cx));
    let zero = vec![cx.lit(0.0); m.dof()];
    let ((x, f), to_base) =
        super::joint_forces_from(cx, m, &q[BASE_NQ..], &v[BASE_NV..], &zero, &base, false);
    let fb = base_inertia(cx, m).force_for(&base).plus(to_base);
    let joints = x.iter().zip(&f).map(|(x, f)| x.subspace(cx).dot(*f));
    wrench(fb).into_iter().chain(joints).collect()
}

/// The mass matrix, `NV x NV`: the whole robot's composite inertia in the base frame, the
/// joints' columns seen from the base, and the joints' block of a fixed base.
pub fn mass_matrix<C: Context>(cx: &C, m: &Model, q: &[C::S]) -> Matrix<C::S> {
    let n = m.dof();
    let x = super::transforms(cx, m, &q[BASE_NQ..]);
    let ic = super::composites(cx, m, &x);
    let (joints, columns) = super::crba(cx, m, &x, &ic);
    let whole = whole_body(cx, m, &x, &ic);
    let mut h = vec![vec![cx.lit(0.0); n + BASE_NV]; n + BASE_NV];
    let base: Vec<[C::S; 6]> = (0..BASE_NV)
        .map(|c| wrench(whole.apply(unit(cx, c))))
        .collect();
    set_base_block(&mut h, &base);
    for (i, column) in columns.into_iter().enumerate() {
        for (r, value) in wrench(column).into_iter().enumerate() {
            h[r][BASE_NV + i] = value;
            h[BASE_NV + i][r] = value;
        }
    }
    for (i, row) in joints.into_iter().enumerate() {
        h[BASE_NV + i][BASE_NV..].clone_from_slice(&row);
    }
    h
}

/// The whole robot as one inertia in the base frame, from the subtrees' composites `ic`.
fn whole_body<C: Context>(
    cx: &C,
    m: &Model,
    x: &[JointTransform<'_, C::S>],
    ic: &[Inertia<C::S>],
) -> Inertia<C::S> {
    let roots = (0..m.dof()).filter(|&i| m.joints[i].parent.is_none());
    roots.fold(base_inertia(cx, m), |whole, i| {
        whole.plus(&x[i].inertia_to_parent(cx, &ic[i]))
    })
}

/// The centre of mass in the base frame, relative to the base origin.
fn base_frame_com<C: Context>(cx: &C, m: &Model, q: &[C::S]) -> Vec3<C::S> {
    let x = super::transforms(cx, m, &q[BASE_NQ..]);
    let whole = whole_body(cx, m, &x, &super::composites(cx, m, &x));
    let inverse = cx.lit(1.0) / whole.m;
    scale(whole.h, inverse)
}

/// The whole robot's centre of mass in the world.
pub fn center_of_mass<C: Context>(cx: &C, m: &Model, q: &[C::S]) -> Vec<C::S> {
    let c = mat_vec(rotation(cx, &q[3..7]), base_frame_com(cx, m, q));
    add([q[0], q[1], q[2]], c).to_vec()
}

/// The centroidal momentum matrix `A_G`, `6 x NV` row-major: the momentum `A_G v` about the
/// centre of mass in world axes, linear then angular. M's base rows are the momentum about
/// the base origin in base axes; moved to the centre of mass and turned to the world.
pub fn centroidal_momentum_matrix<C: Context>(cx: &C, m: &Model, q: &[C::S]) -> Vec<C::S> {
    let h = mass_matrix(cx, m, q);
    let (r, c) = (rotation(cx, &q[3..7]), base_frame_com(cx, m, q));
    let nv = h.len();
    let columns: Vec<[Vec3<C::S>; 2]> = (0..nv)
        .map(|j| {
            let linear = [h[0][j], h[1][j], h[2][j]];
            let angular = sub([h[3][j], h[4][j], h[5][j]], cross(c, linear));
            [mat_vec(r, linear), mat_vec(r, angular)]
        })
        .collect();
    (0..6)
        .flat_map(|row| columns.iter().map(move |col| col[row / 3][row % 3]))
        .collect()
}

/// Frame `frame`'s axes and origin in the root frame at the joints `qj`.
fn frame_in_base<C: Context>(
    cx: &C,
    m: &Model,
    qj: &[C::S],
    frame: usize,
) -> (Mat3<C::S>, Vec3<C::S>) {
    let pose = kinematics::frame_pose(cx, m, qj, frame);
    let rot = std::array::from_fn(|i| std::array::from_fn(|k| pose[3 * i + k]));
    (rot, [pose[9], pose[10], pose[11]])
}

/// Frame `frame`'s pose in the world: its rotation's rows, then its origin (12 values).
pub fn frame_pose<C: Context>(cx: &C, m: &Model, q: &[C::S], frame: usize) -> Vec<C::S> {
    let (rot, origin) = frame_in_base(cx, m, &q[BASE_NQ..], frame);
    let r = rotation(cx, &q[3..7]);
    let origin = add([q[0], q[1], q[2]], mat_vec(r, origin));
    mat_mul(r, rot)
        .into_iter()
        .flatten()
        .chain(origin)
        .collect()
}

/// Frame `frame`'s Jacobian, `6 x NV` row-major: its origin's linear velocity, then its
/// angular velocity, world axes (LOCAL_WORLD_ALIGNED), per unit rate of `v`.
pub fn frame_jacobian<C: Context>(cx: &C, m: &Model, q: &[C::S], frame: usize) -> Vec<C::S> {
    let n = m.dof();
    let qj = &q[BASE_NQ..];
    let (_, origin) = frame_in_base(cx, m, qj, frame);
    let r = rotation(cx, &q[3..7]);
    let joints = kinematics::frame_jacobian(cx, m, qj, frame);
    let zero = cx.lit(0.0);
    let mut rows = vec![vec![zero; BASE_NV + n]; 6];
    for k in 0..3 {
        let e: Vec3<C::S> = std::array::from_fn(|i| cx.lit(if i == k { 1.0 } else { 0.0 }));
        // v_lin moves the origin by R e; w turns it about the base origin: R (e x r).
        let (moved, turned) = (mat_vec(r, e), mat_vec(r, cross(e, origin)));
        for i in 0..3 {
            rows[i][k] = moved[i];
            rows[i][3 + k] = turned[i];
            rows[3 + i][3 + k] = moved[i];
        }
    }
    for j in 0..n {
        let linear = mat_vec(r, std::array::from_fn(|i| joints[i * n + j]));
        let angular = mat_vec(r, std::array::from_fn(|i| joints[(3 + i) * n + j]));
        for i in 0..3 {
            rows[i][BASE_NV + j] = linear[i];
            rows[3 + i][BASE_NV + j] = angular[i];
        }
    }
    rows.into_iter().flatten().collect()
}

/// Frame `frame`'s origin velocity and angular velocity, world axes: `J(q) v`.
pub fn frame_velocity<C: Context>(
    cx: &C,
    m: &Model,
    q: &[C::S],
    v: &[C::S],
    frame: usize,
) -> Vec<C::S> {
    let relative = kinematics::motion(cx, m, &q[BASE_NQ..], &v[BASE_NV..], frame);
    let y = origin_velocity_in_base(cx, m, q, v, frame, relative[0]);
    let w = add([v[3], v[4], v[5]], relative[1]);
    let r = rotation(cx, &q[3..7]);
    mat_vec(r, y).into_iter().chain(mat_vec(r, w)).collect()
}

/// The frame origin's velocity in base axes, given its velocity relative to the base
/// (`relative`, from the joints' rates).
fn origin_velocity_in_base<C: Context>(
    cx: &C,
    m: &Model,
    q: &[C::S],
    v: &[C::S],
    frame: usize,
    relative: Vec3<C::S>,
) -> Vec3<C::S> {
    let (_, origin) = frame_in_base(cx, m, &q[BASE_NQ..], frame);
    let (lin, w) = ([v[0], v[1], v[2]], [v[3], v[4], v[5]]);
    add(add(lin, cross(w, origin)), relative)
}

/// `J'(q, v) v` for frame `frame`: its origin's classical acceleration and its angular
/// acceleration at `a = 0`, world axes.
pub fn frame_bias_acceleration<C: Context>(
    cx: &C,
    m: &Model,
    q: &[C::S],
    v: &[C::S],
    frame: usize,
) -> Vec<C::S> {
    let [rel_v, rel_w, rel_a, rel_alpha] =
        kinematics::motion(cx, m, &q[BASE_NQ..], &v[BASE_NV..], frame);
    let y = origin_velocity_in_base(cx, m, q, v, frame, rel_v);
    let w = [v[3], v[4], v[5]];
    // d/dt of R y with the base rates constant: R (w x y + w x rel_v + rel_a).
    let accel = add(add(cross(w, y), cross(w, rel_v)), rel_a);
    let alpha = add(cross(w, rel_w), rel_alpha);
    let r = rotation(cx, &q[3..7]);
    mat_vec(r, accel)
        .into_iter()
        .chain(mat_vec(r, alpha))
        .collect()
}

/// The Christoffel-consistent Coriolis matrix, `dM/dt = C + C^T`: the base's six columns
/// are those of a joint whose motion subspace is the identity on the base body.
pub fn coriolis_matrix<C: Context>(cx: &C, m: &Model, q: &[C::S], v: &[C::S]) -> Matrix<C::S> {
    let n = m.dof();
    let x = super::transforms(cx, m, &q[BASE_NQ..]);
    let vb = motion(&v[..BASE_NV]);
    let core = super::coriolis_core(cx, m, &x, &v[BASE_NV..], vb);
    let ib = base_inertia(cx, m);
    let inertia = match core.inertia {
        Some(i) => ib.plus(&i),
        None => ib,
    };
    let momentum = match core.momentum {
        Some(h) => ib.apply(vb).plus(h),
        None => ib.apply(vb),
    };
    let half = cx.lit(0.5);
    let mut c = vec![vec![cx.lit(0.0); n + BASE_NV]; n + BASE_NV];
    let base: Vec<[C::S; 6]> = (0..BASE_NV)
        .map(|col| {
            let s = unit(cx, col);
            let f2 = inertia.apply(s);
            let a = inertia.apply(vb.cross_motion(s));
            let b = vb.cross_force(f2);
            let r = match &core.rate {
                Some(r) => r.apply(s),
                None => Force::zero(cx),
            };
            let d = s.cross_force(momentum);
            wrench(a.plus(b).plus(r).plus(d).scale(half))
        })
        .collect();
    set_base_block(&mut c, &base);
    for (j, [f1, f2, f3]) in core.to_root.into_iter().enumerate() {
        for (row, value) in wrench(f1).into_iter().enumerate() {
            c[row][BASE_NV + j] = value;
        }
        for (k, entry) in c[BASE_NV + j][..BASE_NV].iter_mut().enumerate() {
            let s = unit(cx, k);
            *entry = vb.cross_motion(s).dot(f2) + s.dot(f3);
        }
    }
    for (j, row) in core.c.into_iter().enumerate() {
        c[BASE_NV + j][BASE_NV..].clone_from_slice(&row);
    }
    c
}

/// The base's `6 x 6` block of `h` from its columns.
fn set_base_block<S: Copy>(h: &mut Matrix<S>, columns: &[[S; 6]]) {
    for (r, row) in h.iter_mut().take(BASE_NV).enumerate() {
        for (entry, column) in row.iter_mut().zip(columns) {
            *entry = column[r];
        }
    }
}

/// `a = M^-1 (tau - C v - G - friction)`: the tree-sparse `L^T D L` solve with the base's six
/// coordinates above every joint.
pub fn forward_dynamics<C: Context>(
    cx: &C,
    m: &Model,
    q: &[C::S],
    v: &[C::S],
    tau: &[C::S],
) -> Vec<C::S> {
    let nv = m.dof() + BASE_NV;
    let h = mass_matrix(cx, m, q);
    let zero = vec![cx.lit(0.0); nv];
    let bias = inverse_dynamics(cx, m, q, v, &zero);
    let b: Vec<C::S> = (0..nv).map(|i| tau[i] - bias[i]).collect();
    let base: Vec<usize> = (0..BASE_NV).rev().collect();
    let ancestors: Vec<Vec<usize>> = (0..BASE_NV)
        .map(|k| (0..k).rev().collect())
        .chain((0..m.dof()).map(|i| {
            let joints = m.ancestors(i).map(|j| BASE_NV + j);
            joints.chain(base.iter().copied()).collect()
        }))
        .collect();
    super::solve_tree(cx, h, b, &ancestors)
}

/// `1/2 v^T M v`: the base's and every body's, rotors included.
pub fn kinetic_energy<C: Context>(cx: &C, m: &Model, q: &[C::S], v: &[C::S]) -> C::S {
    let x = super::transforms(cx, m, &q[BASE_NQ..]);
    let vb = motion(&v[..BASE_NV]);
    let joints = super::twice_kinetic_energy(cx, m, &x, &v[BASE_NV..], vb);
    (vb.dot(base_inertia(cx, m).apply(vb)) + joints) * cx.lit(0.5)
}

/// `-sum m g . c` over the base and every body, zero with every centre of mass at the
/// world origin's height.
pub fn potential_energy<C: Context>(cx: &C, m: &Model, q: &[C::S]) -> C::S {
    let x = super::transforms(cx, m, &q[BASE_NQ..]);
    let g = lit3(cx, m.gravity);
    let height = dot(g, [q[0], q[1], q[2]]);
    let in_base = mat_t_vec(rotation(cx, &q[3..7]), g);
    let ib = base_inertia(cx, m);
    let base = -(ib.m * height) - dot(in_base, ib.h);
    base + super::bodies_potential(cx, m, &x, &q[BASE_NQ..], (in_base, height))
}
