//! The dynamics algorithms, written once over a [`Context`]: run with [`crate::sym::Numeric`]
//! they compute numbers, run with a [`crate::sym::Tracer`] they record the expression graph
//! that the emitter turns into code.
//!
//! | function | algorithm | includes |
//! |---|---|---|
//! | [`mass_matrix`] | composite-rigid-body (CRBA) | links, payloads, `n^2 I_r` |
//! | [`coriolis_matrix`] | Echeandia-Wensing O(n^2) recursion, Christoffel-consistent | links |
//! | [`coriolis_vector`] | Newton-Euler (RNEA), qdd = 0, no gravity | links |
//! | [`gravity`] | subtree weights (RNEA, q' = q'' = 0, with constant forces) | gravity, constant forces |
//! | [`inverse_dynamics`] | RNEA + rotor + friction | everything |
//! | [`joint_wrenches`] | RNEA's joint forces, turned to root axes | links, gravity, constant forces |
//! | [`forward_dynamics`] | CRBA, RNEA bias, tree-sparse `L^T D L` | everything |
//! | [`kinetic_energy`], [`potential_energy`] | body velocities, heights | rotors; gravity and forces |
//! | [`drive::state_derivative`] | drive laws + forward dynamics | paper 004's actuator models |

pub mod drive;
pub mod floating;
pub mod kinematics;
pub mod mimic;
pub mod parameters;
pub mod prepare;
pub mod spatial;

use crate::geom::{self, Vec3, cross, dot, lit_mat_t_vec, lit3};
use crate::sym::Context;
use prepare::{Kind, Model};
use spatial::{Accelerations, Force, Inertia, JointTransform, Motion};

type Matrix<S> = Vec<Vec<S>>;

pub(crate) fn transforms<'m, C: Context>(
    cx: &C,
    m: &'m Model,
    q: &[C::S],
) -> Vec<JointTransform<'m, C::S>> {
    m.joints
        .iter()
        .zip(q)
        .map(|(j, &q)| JointTransform::new(cx, j, q))
        .collect()
}

/// The inertia of body `i` in its turned frame: the model's constants, or, where the context
/// reads the standard parameters, those (body frame, about the origin) turned.
fn body_inertia<C: Context>(cx: &C, m: &Model, i: usize) -> Inertia<C::S> {
    let j = &m.joints[i];
    let Some(mass) = cx.parameter(10 * i) else {
        return Inertia {
            m: cx.lit(j.mass),
            h: lit3(cx, j.h),
            i: j.inertia.map(|x| cx.lit(x)),
        };
    };
    let p = |k: usize| {
        cx.parameter(10 * i + k)
            .expect("every parameter is read alike")
    };
    let h = lit_mat_t_vec(cx, &j.align, [p(1), p(2), p(3)]);
    let tensor = [[p(4), p(5), p(7)], [p(5), p(6), p(8)], [p(7), p(8), p(9)]];
    let turn = geom::transpose(j.align).map(|row| row.map(|x| cx.lit(x)));
    let io = geom::rotate_tensor(turn, tensor);
    Inertia {
        m: mass,
        h,
        i: [io[0][0], io[1][1], io[2][2], io[0][1], io[0][2], io[1][2]],
    }
}

/// A drive parameter of the model: the context's standard parameter `index` where it reads
/// them and the value is one, else the constant.
fn drive_parameter<C: Context>(cx: &C, index: Option<usize>, value: f64) -> C::S {
    index
        .and_then(|k| cx.parameter(k))
        .unwrap_or_else(|| cx.lit(value))
}

/// The drive-train inertia on a joint's diagonal of M: the reflected rotor inertia
/// `n^2 I_r`, plus a hydraulic piston's mass.
fn reflected<C: Context>(cx: &C, j: &prepare::JointModel) -> C::S {
    let rotor = drive_parameter(cx, j.reflected_parameter, j.reflected);
    if j.piston == 0.0 {
        return rotor;
    }
    let piston = drive_parameter(cx, j.piston_parameter, j.piston);
    if j.reflected == 0.0 {
        piston
    } else {
        rotor + piston
    }
}

/// A body's velocity and acceleration in its frame, from its parent's `(vp, ap)` (the base's
/// are zero and its acceleration) and its joint's rate and acceleration: the forward pass of
/// Newton-Euler.
pub(crate) fn body_motion<C: Context>(
    cx: &C,
    x: &JointTransform<'_, C::S>,
    (vp, ap): (Motion<C::S>, Motion<C::S>),
    qd: C::S,
    qdd: C::S,
) -> (Motion<C::S>, Motion<C::S>) {
    let vj = x.joint_motion(cx, qd);
    let vi = x.motion_to_child(cx, vp).plus(vj);
    let ai = x
        .motion_to_child(cx, ap)
        .plus(x.joint_motion(cx, qdd))
        .plus(vi.cross_motion(vj));
    (vi, ai)
}

/// Newton-Euler: joint forces for the motion `(q, qd, qdd)`, with or without gravity and the
/// constant forces. Rotor inertia and friction are not included.
pub fn rnea<C: Context>(
    cx: &C,
    m: &Model,
    q: &[C::S],
    qd: &[C::S],
    qdd: &[C::S],
    loads: bool,
) -> Vec<C::S> {
    let (x, f) = joint_forces(cx, m, q, qd, qdd, loads);
    x.iter()
        .zip(f)
        .map(|(x, f)| x.subspace(cx).dot(f))
        .collect()
}

/// Each joint's transform and the spatial force it transmits (see [`joint_forces`]).
pub(crate) type JointForces<'m, S> = (Vec<JointTransform<'m, S>>, Vec<Force<S>>);

/// The spatial force each joint transmits from its parent to its child body, in the child's
/// body frame (the joint axis is its z axis) about its origin, with the joints' transforms:
/// Newton-Euler's forward pass of velocities and accelerations, then its backward pass of
/// forces, with or without gravity and the constant forces. The forward pass is the
/// classical (Luh-Walker-Paul, Khalil) one: angular velocity and acceleration and the
/// origin's classical acceleration, never the origin's velocity, which spares about a fifth
/// of the spatial form's operations (`spatial::Accelerations`).
pub(crate) fn joint_forces<'m, C: Context>(
    cx: &C,
    m: &'m Model,
    q: &[C::S],
    qd: &[C::S],
    qdd: &[C::S],
    loads: bool,
) -> JointForces<'m, C::S> {
    let z = cx.lit(0.0);
    // The base accelerates upwards at -g, which puts gravity on every body.
    let lift = if loads {
        lit3(cx, m.gravity).map(|g| -g)
    } else {
        [z; 3]
    };
    let base = Accelerations::from_spatial(Motion::zero(cx), Motion { w: [z; 3], v: lift });
    joint_forces_from(cx, m, q, qd, qdd, &base, loads).0
}

/// [`joint_forces`] with the body the root joints hang from moving as `base` (in its frame:
/// a fixed base at rest and accelerating at `-g`, the floating base's own), and the force
/// the root joints transmit to it (in its frame); `forces` adds the constant forces.
pub(crate) fn joint_forces_from<'m, C: Context>(
    cx: &C,
    m: &'m Model,
    q: &[C::S],
    qd: &[C::S],
    qdd: &[C::S],
    base: &Accelerations<C::S>,
    forces: bool,
) -> (JointForces<'m, C::S>, Force<C::S>) {
    let x = transforms(cx, m, q);
    let n = m.dof();
    let mut motion: Vec<Accelerations<C::S>> = Vec::with_capacity(n);
    let mut f: Vec<Force<C::S>> = Vec::with_capacity(n);
    for i in 0..n {
        let parent = match m.joints[i].parent {
            Some(p) => &motion[p],
            None => base,
        };
        let body = x[i].accelerations_to_child(cx, parent, qd[i], qdd[i]);
        f.push(body_inertia(cx, m, i).force_for(&body));
        motion.push(body);
    }
    if forces {
        for (body, force) in external_forces(cx, m, &x) {
            f[body] = f[body].minus(force);
        }
    }
    let mut to_root = Force::zero(cx);
    for i in (0..n).rev() {
        let up = x[i].force_to_parent(cx, f[i]);
        match m.joints[i].parent {
            Some(p) => f[p] = f[p].plus(up),
            None => to_root = to_root.plus(up),
        }
    }
    ((x, f), to_root)
}

/// The wrench each joint transmits from its parent to its child, `[force xyz, moment xyz]`
/// in root axes with the moment about the child body's origin (the joint origin, moved by a
/// prismatic joint's travel): Newton-Euler's joint forces turned to root axes. Gravity and
/// the constant forces are included; rotor inertia and friction, which act at the drive,
/// are not.
pub fn joint_wrenches<C: Context>(
    cx: &C,
    m: &Model,
    q: &[C::S],
    qd: &[C::S],
    qdd: &[C::S],
) -> Vec<[C::S; 6]> {
    let (_, f) = joint_forces(cx, m, q, qd, qdd, true);
    let axes = kinematics::body_axes(cx, m, q);
    f.iter()
        .zip(&axes)
        .map(|(f, r)| {
            let (force, moment) = (geom::mat_vec(*r, f.f), geom::mat_vec(*r, f.n));
            [
                force[0], force[1], force[2], moment[0], moment[1], moment[2],
            ]
        })
        .collect()
}

/// The constant world-frame forces (the description's, and the pistons' weights) as
/// body-frame spatial forces: their values, the context's parameters where it reads them.
pub(crate) fn external_forces<C: Context>(
    cx: &C,
    m: &Model,
    x: &[JointTransform<'_, C::S>],
) -> Vec<(usize, Force<C::S>)> {
    constant_forces(cx, m, x, true)
}

/// The constant forces as body-frame spatial forces, at their values (`scaled`) or per unit
/// of the standard parameter that scales each (the regressor's columns).
pub(crate) fn constant_forces<C: Context>(
    cx: &C,
    m: &Model,
    x: &[JointTransform<'_, C::S>],
    scaled: bool,
) -> Vec<(usize, Force<C::S>)> {
    m.forces
        .iter()
        .zip(&m.force_parameters)
        .map(|(&(body, point, force), &k)| {
            let value = m.parameters[k].value;
            let force = match cx.parameter(k).filter(|_| scaled) {
                Some(scale) => lit3(cx, force).map(|c| c * scale),
                None if scaled => lit3(cx, force.map(|c| c * value)),
                None => lit3(cx, force),
            };
            let f = world_vector_in_body(cx, m, x, body, force);
            let p = lit3(cx, point);
            (body, Force { n: cross(p, f), f })
        })
        .collect()
}

/// A world-frame direction expressed in the frame of `body`.
fn world_vector_in_body<C: Context>(
    cx: &C,
    m: &Model,
    x: &[JointTransform<'_, C::S>],
    body: usize,
    u: Vec3<C::S>,
) -> Vec3<C::S> {
    let mut chain: Vec<usize> = m.ancestors(body).collect();
    chain.reverse();
    chain.push(body);
    chain.iter().fold(u, |u, &j| x[j].vector_to_child(cx, u))
}

/// C(q, qd) qd.
pub fn coriolis_vector<C: Context>(cx: &C, m: &Model, q: &[C::S], qd: &[C::S]) -> Vec<C::S> {
    let zero = vec![cx.lit(0.0); m.dof()];
    rnea(cx, m, q, qd, &zero, false)
}

/// G(q): gravity and the constant forces. Without constant forces, from each subtree's
/// weight (`subtree_weights`); with them, Newton-Euler at rest.
pub fn gravity<C: Context>(cx: &C, m: &Model, q: &[C::S]) -> Vec<C::S> {
    if !m.forces.is_empty() {
        let zero = vec![cx.lit(0.0); m.dof()];
        return rnea(cx, m, q, &zero, &zero, true);
    }
    let lift = lit3(cx, m.gravity).map(|g| -g);
    subtree_weights(cx, m, &transforms(cx, m, q), lift).0
}

/// Gravity's joint torques, and the mass and first moment (root frame) that the root joints'
/// subtrees hang on the root body, as [`subtree_weights`] gives them.
pub(crate) type Weights<S> = (Vec<S>, (S, Vec3<S>));

/// Gravity's joint torques from the subtrees' weights, and the root joints' subtrees'
/// summed mass and first moment in the root frame. Joint `i` holds its subtree, of mass
/// `M_i` and first moment `H_i` about its origin, against gravity: with the lift `a_i = -g`
/// in its axes, the force `M_i a_i` and the moment `H_i x a_i`, of which the axis takes
/// the moment's z (revolute) or the force's (prismatic). `H` goes leaves to root, as CRBA's
/// composites without their rotational inertia, and `a` root to leaves (from `lift`, the
/// root frame's): the two passes are independent, so the longest chain of dependent
/// operations is one pass long, where Newton-Euler's backward pass waits for its forward
/// one; and a step up the tree moves three numbers, not a force's six.
pub(crate) fn subtree_weights<C: Context>(
    cx: &C,
    m: &Model,
    x: &[JointTransform<'_, C::S>],
    lift: Vec3<C::S>,
) -> Weights<C::S> {
    let n = m.dof();
    let bodies: Vec<Inertia<C::S>> = (0..n).map(|i| body_inertia(cx, m, i)).collect();
    let mut mass: Vec<C::S> = bodies.iter().map(|b| b.m).collect();
    let mut moment: Vec<Vec3<C::S>> = bodies.iter().map(|b| b.h).collect();
    let mut root = (cx.lit(0.0), [cx.lit(0.0); 3]);
    for i in (0..n).rev() {
        let (mi, up) = (mass[i], x[i].first_moment_to_parent(cx, mass[i], moment[i]));
        let (to_mass, to_moment) = match m.joints[i].parent {
            Some(p) => (&mut mass[p], &mut moment[p]),
            None => (&mut root.0, &mut root.1),
        };
        *to_mass = *to_mass + mi;
        *to_moment = geom::add(*to_moment, up);
    }
    let mut lifts: Vec<Vec3<C::S>> = Vec::with_capacity(n);
    let torques = (0..n)
        .map(|i| {
            let parent = m.joints[i].parent.map_or(lift, |p| lifts[p]);
            let a = x[i].vector_to_child(cx, parent);
            lifts.push(a);
            match m.joints[i].kind {
                Kind::Revolute => cross(moment[i], a)[2],
                Kind::Prismatic => mass[i] * a[2],
            }
        })
        .collect();
    (torques, root)
}

/// Joint friction `viscous qd + coulomb s(qd)`: `s = sign`, or `v / sqrt(v^2 + v_s^2)` where
/// the joint has a Coulomb smoothing velocity `v_s`.
pub fn friction<C: Context>(cx: &C, m: &Model, qd: &[C::S]) -> Vec<C::S> {
    use crate::sym::Scalar;
    m.joints
        .iter()
        .zip(qd)
        .map(|(j, &v)| {
            let direction = if j.smoothing > 0.0 {
                v / (v * v + cx.lit(j.smoothing * j.smoothing)).sqrt()
            } else {
                v.sign()
            };
            drive_parameter(cx, j.viscous_parameter, j.viscous) * v
                + drive_parameter(cx, j.coulomb_parameter, j.coulomb) * direction
        })
        .collect()
}

/// `M qdd + C qd + G + friction`, rotor inertia included.
pub fn inverse_dynamics<C: Context>(
    cx: &C,
    m: &Model,
    q: &[C::S],
    qd: &[C::S],
    qdd: &[C::S],
) -> Vec<C::S> {
    let tau = rnea(cx, m, q, qd, qdd, true);
    let fr = friction(cx, m, qd);
    m.joints
        .iter()
        .enumerate()
        .map(|(i, j)| tau[i] + reflected(cx, j) * qdd[i] + fr[i])
        .collect()
}

/// Composite inertias of every subtree, each in its own body frame (backward pass).
pub(crate) fn composites<C: Context>(
    cx: &C,
    m: &Model,
    x: &[JointTransform<'_, C::S>],
) -> Vec<Inertia<C::S>> {
    let mut ic: Vec<Inertia<C::S>> = (0..m.dof()).map(|i| body_inertia(cx, m, i)).collect();
    for i in (0..m.dof()).rev() {
        if let Some(p) = m.joints[i].parent {
            let up = x[i].inertia_to_parent(cx, &ic[i]);
            ic[p] = ic[p].plus(&up);
        }
    }
    ic
}

/// The joint-space inertia matrix, full and symmetric (CRBA).
pub fn mass_matrix<C: Context>(cx: &C, m: &Model, q: &[C::S]) -> Matrix<C::S> {
    let x = transforms(cx, m, q);
    let ic = composites(cx, m, &x);
    crba(cx, m, &x, &ic).0
}

/// CRBA over the joints from their subtrees' composite inertias `ic`: the joint block of M,
/// and each joint's column carried into the root body's frame (the force `I^C_i S_i` seen
/// there), which a floating base's rows of M are.
pub(crate) fn crba<C: Context>(
    cx: &C,
    m: &Model,
    x: &[JointTransform<'_, C::S>],
    ic: &[Inertia<C::S>],
) -> (Matrix<C::S>, Vec<Force<C::S>>) {
    let n = m.dof();
    let mut h = vec![vec![cx.lit(0.0); n]; n];
    let mut to_root = Vec::with_capacity(n);
    for i in 0..n {
        let mut f = ic[i].apply(x[i].subspace(cx));
        h[i][i] = x[i].subspace(cx).dot(f) + reflected(cx, &m.joints[i]);
        let mut j = i;
        while let Some(p) = m.joints[j].parent {
            f = x[j].force_to_parent(cx, f);
            j = p;
            h[i][j] = x[j].subspace(cx).dot(f);
            h[j][i] = h[i][j];
        }
        to_root.push(x[j].force_to_parent(cx, f));
    }
    (h, to_root)
}

/// The Christoffel-consistent Coriolis matrix by the recursion of Echeandia and Wensing
/// (2021): `C = sum_k J_k^T (I_k Jdot_k + B_k J_k)` with
/// `B_k = 1/2 (v_k x* I_k - I_k v_k x + (I_k v_k) xbar)`. The subtree sums of `B_k` are not
/// formed as 6x6 matrices: in body coordinates they are
/// `1/2 (v x* I^C - I^C v x + d/dt I^C + (h^C) xbar)`, so it is enough to carry the composite
/// inertia `I^C`, its body-frame rate (an inertia with zero mass) and the subtree momentum
/// `h^C`, all of which transform like inertias and forces.
pub fn coriolis_matrix<C: Context>(cx: &C, m: &Model, q: &[C::S], qd: &[C::S]) -> Matrix<C::S> {
    let x = transforms(cx, m, q);
    coriolis_core(cx, m, &x, qd, Motion::zero(cx)).c
}

/// What the Coriolis recursion over the joints leaves for the root body: the joint block of
/// C, each joint's forces `(f1, f2, f3)` carried into the root frame (for the root's rows
/// and columns of C), and the root subtrees' composite inertia, its rate and momentum.
pub(crate) struct CoriolisCore<S> {
    pub c: Matrix<S>,
    pub to_root: Vec<[Force<S>; 3]>,
    pub inertia: Option<Inertia<S>>,
    pub rate: Option<Inertia<S>>,
    pub momentum: Option<Force<S>>,
}

/// `Some(a + b)`, or the one that is there.
fn sum<T>(a: Option<T>, b: T, plus: impl Fn(T, T) -> T) -> Option<T> {
    Some(match a {
        Some(a) => plus(a, b),
        None => b,
    })
}

/// The Echeandia-Wensing recursion over the joints, the root body moving with velocity
/// `root` (its frame): see [`coriolis_matrix`].
pub(crate) fn coriolis_core<C: Context>(
    cx: &C,
    m: &Model,
    x: &[JointTransform<'_, C::S>],
    qd: &[C::S],
    root: Motion<C::S>,
) -> CoriolisCore<C::S> {
    let n = m.dof();
    let mut v: Vec<Motion<C::S>> = Vec::with_capacity(n);
    for i in 0..n {
        let vp = match m.joints[i].parent {
            Some(p) => v[p],
            None => root,
        };
        v.push(
            x[i].motion_to_child(cx, vp)
                .plus(x[i].joint_motion(cx, qd[i])),
        );
    }
    let mut ic: Vec<Inertia<C::S>> = (0..n).map(|i| body_inertia(cx, m, i)).collect();
    let mut rate: Vec<Option<Inertia<C::S>>> = vec![None; n];
    let mut hc: Vec<Force<C::S>> = (0..n).map(|i| ic[i].apply(v[i])).collect();
    let half = cx.lit(0.5);
    let mut out = CoriolisCore {
        c: vec![vec![cx.lit(0.0); n]; n],
        to_root: Vec::with_capacity(n),
        inertia: None,
        rate: None,
        momentum: None,
    };
    for j in (0..n).rev() {
        let s = x[j].subspace(cx);
        let sdot = v[j].cross_motion(s);
        let f2 = ic[j].apply(s);
        let a = ic[j].apply(sdot);
        let b = v[j].cross_force(f2);
        let r = match &rate[j] {
            Some(r) => r.apply(s),
            None => Force::zero(cx),
        };
        let d = s.cross_force(hc[j]);
        let mut f1 = a.plus(b).plus(r).plus(d).scale(half);
        let mut f3 = b.plus(r).minus(a).minus(d).scale(half);
        let mut f2 = f2;
        out.c[j][j] = s.dot(f1);
        let mut i = j;
        while let Some(p) = m.joints[i].parent {
            f1 = x[i].force_to_parent(cx, f1);
            f2 = x[i].force_to_parent(cx, f2);
            f3 = x[i].force_to_parent(cx, f3);
            i = p;
            let si = x[i].subspace(cx);
            out.c[i][j] = si.dot(f1);
            out.c[j][i] = v[i].cross_motion(si).dot(f2) + si.dot(f3);
        }
        out.to_root
            .push([f1, f2, f3].map(|f| x[i].force_to_parent(cx, f)));
        // The subtree's rate in the parent frame also sees the joint's own motion.
        let relative = ic[j].rate(cx, x[j].joint_motion(cx, qd[j]));
        let own = match &rate[j] {
            Some(r) => r.plus(&relative),
            None => relative,
        };
        let rate_up = x[j].inertia_to_parent(cx, &own);
        let inertia_up = x[j].inertia_to_parent(cx, &ic[j]);
        let momentum_up = x[j].force_to_parent(cx, hc[j]);
        match m.joints[j].parent {
            Some(p) => {
                rate[p] = sum(rate[p], rate_up, |a, b| a.plus(&b));
                ic[p] = ic[p].plus(&inertia_up);
                hc[p] = hc[p].plus(momentum_up);
            }
            None => {
                out.rate = sum(out.rate, rate_up, |a, b| a.plus(&b));
                out.inertia = sum(out.inertia, inertia_up, |a, b| a.plus(&b));
                out.momentum = sum(out.momentum, momentum_up, Force::plus);
            }
        }
    }
    out.to_root.reverse();
    out
}

/// `qdd = M^-1 (tau - C qd - G - friction)`, with M factored as `L^T D L` along the tree
/// (no fill-in outside ancestor pairs). A singular M gives non-finite results.
pub fn forward_dynamics<C: Context>(
    cx: &C,
    m: &Model,
    q: &[C::S],
    qd: &[C::S],
    tau: &[C::S],
) -> Vec<C::S> {
    let n = m.dof();
    let h = mass_matrix(cx, m, q);
    let zero = vec![cx.lit(0.0); n];
    let bias = rnea(cx, m, q, qd, &zero, true);
    let fr = friction(cx, m, qd);
    let b: Vec<C::S> = (0..n).map(|i| tau[i] - bias[i] - fr[i]).collect();
    let ancestors: Vec<Vec<usize>> = (0..n).map(|k| m.ancestors(k).collect()).collect();
    solve_tree(cx, h, b, &ancestors)
}

/// Solves `h x = b` for a symmetric positive definite `h` that couples only coordinates on
/// one branch of a tree (`ancestors[k]`: those above `k`, nearest first), by the `L^T D L`
/// factorisation along the tree, which fills in nothing outside ancestor pairs.
pub(crate) fn solve_tree<C: Context>(
    cx: &C,
    mut h: Matrix<C::S>,
    mut b: Vec<C::S>,
    ancestors: &[Vec<usize>],
) -> Vec<C::S> {
    let n = b.len();
    let one = cx.lit(1.0);
    let mut inv_d = vec![one; n];
    for k in (0..n).rev() {
        inv_d[k] = one / h[k][k];
        let ancestors = &ancestors[k];
        for (pos, &i) in ancestors.iter().enumerate() {
            let a = h[k][i] * inv_d[k];
            for &j in &ancestors[pos..] {
                h[i][j] = h[i][j] - h[k][j] * a;
            }
            h[k][i] = a;
        }
    }
    for i in (0..n).rev() {
        for &j in &ancestors[i] {
            b[j] = b[j] - h[i][j] * b[i];
        }
    }
    for i in 0..n {
        b[i] = b[i] * inv_d[i];
    }
    // The root's term first and the parent's last: the parent's value is the one just
    // computed, and the last term of a sum is its last operation (the outermost `fma`), so
    // each level of the tree adds one operation to the longest chain, not one per ancestor.
    for i in 0..n {
        for &j in ancestors[i].iter().rev() {
            b[i] = b[i] - h[i][j] * b[j];
        }
    }
    b
}

/// `1/2 qd^T M qd` from body velocities, rotors included.
pub fn kinetic_energy<C: Context>(cx: &C, m: &Model, q: &[C::S], qd: &[C::S]) -> C::S {
    let x = transforms(cx, m, q);
    twice_kinetic_energy(cx, m, &x, qd, Motion::zero(cx)) * cx.lit(0.5)
}

/// `2 T` of the joints' bodies and rotors, the root body moving with velocity `root`.
pub(crate) fn twice_kinetic_energy<C: Context>(
    cx: &C,
    m: &Model,
    x: &[JointTransform<'_, C::S>],
    qd: &[C::S],
    root: Motion<C::S>,
) -> C::S {
    let mut v: Vec<Motion<C::S>> = Vec::with_capacity(m.dof());
    let mut twice = cx.lit(0.0);
    for i in 0..m.dof() {
        let vp = match m.joints[i].parent {
            Some(p) => v[p],
            None => root,
        };
        let vp = x[i].motion_to_child(cx, vp);
        let vi = vp.plus(x[i].joint_motion(cx, qd[i]));
        twice = twice
            + vi.dot(body_inertia(cx, m, i).apply(vi))
            + reflected(cx, &m.joints[i]) * qd[i] * qd[i];
        v.push(vi);
    }
    twice
}

/// `-sum m g . c - sum f . p`.
pub fn potential_energy<C: Context>(cx: &C, m: &Model, q: &[C::S]) -> C::S {
    let x = transforms(cx, m, q);
    let gravity = (lit3(cx, m.gravity), cx.lit(0.0));
    let mut total = bodies_potential(cx, m, &x, q, gravity);
    for ((body, point, force), &k) in m.forces.iter().zip(&m.force_parameters) {
        let scale = cx.parameter(k);
        let value = m.parameters[k].value;
        let world = match scale {
            Some(_) => *force,
            None => force.map(|c| c * value),
        };
        let (axes, height) = along_tree(cx, m, &x, q, (lit3(cx, world), cx.lit(0.0)));
        total = match scale {
            Some(scale) => total - scale * (height[*body] + dot(axes[*body], lit3(cx, *point))),
            None => total - height[*body] - dot(axes[*body], lit3(cx, *point)),
        };
    }
    total
}

/// The joints' bodies' `-sum m g . c`, with `gravity` as [`along_tree`] takes it.
pub(crate) fn bodies_potential<C: Context>(
    cx: &C,
    m: &Model,
    x: &[JointTransform<'_, C::S>],
    q: &[C::S],
    gravity: (Vec3<C::S>, C::S),
) -> C::S {
    // m g . (o + R c) = m (g . o) + (R^T g) . (m c)
    let (axes, height) = along_tree(cx, m, x, q, gravity);
    let mut total = cx.lit(0.0);
    for i in 0..m.dof() {
        let body = body_inertia(cx, m, i);
        total = total - body.m * height[i] - dot(axes[i], body.h);
    }
    total
}

/// For a world vector `u`, per body: `u` in body axes and `u . o` for the body origin `o`,
/// accumulated from the root body, given there as `root`: `u` in its axes and `u . o`.
fn along_tree<C: Context>(
    cx: &C,
    m: &Model,
    x: &[JointTransform<'_, C::S>],
    q: &[C::S],
    root: (Vec3<C::S>, C::S),
) -> (Vec<Vec3<C::S>>, Vec<C::S>) {
    let n = m.dof();
    let mut axes: Vec<Vec3<C::S>> = Vec::with_capacity(n);
    let mut height: Vec<C::S> = Vec::with_capacity(n);
    for (i, joint) in m.joints.iter().enumerate() {
        let (up, hp) = match joint.parent {
            Some(p) => (axes[p], height[p]),
            None => root,
        };
        let mut hi = hp + dot(up, lit3(cx, joint.trans));
        if joint.kind == Kind::Prismatic {
            hi = hi + lit_mat_t_vec(cx, &joint.rot, up)[2] * q[i];
        }
        axes.push(x[i].vector_to_child(cx, up));
        height.push(hi);
    }
    (axes, height)
}
