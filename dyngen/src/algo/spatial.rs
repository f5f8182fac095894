//! Spatial algebra over any [`Scalar`], in body coordinates (Featherstone's conventions).
//!
//! Motion vectors are `(w, v)`: angular velocity and the velocity of the frame origin. Force
//! vectors are `(n, f)`: moment about the origin and force. Rigid-body inertias are kept as
//! their ten parameters (mass, first moment `h = m c`, rotational inertia about the origin),
//! which is all a composite of rigid bodies needs and far cheaper to transform than a 6x6.

use super::prepare::{JointModel, Kind};
use crate::geom::{
    Mat3, Vec3, add, cross, dot, lit_mat_t_vec, lit_mat_vec, lit3, mat_mul, mat_vec, scale, sub,
};
use crate::sym::{Context, Scalar};

/// A spatial motion vector `(angular, linear)`.
#[derive(Clone, Copy)]
pub struct Motion<S> {
    pub w: Vec3<S>,
    pub v: Vec3<S>,
}

/// A spatial force vector `(moment, force)`.
#[derive(Clone, Copy)]
pub struct Force<S> {
    pub n: Vec3<S>,
    pub f: Vec3<S>,
}

impl<S: Scalar> Motion<S> {
    pub fn zero<C: Context<S = S>>(cx: &C) -> Self {
        let z = cx.lit(0.0);
        Motion {
            w: [z; 3],
            v: [z; 3],
        }
    }

    pub fn plus(self, o: Self) -> Self {
        Motion {
            w: add(self.w, o.w),
            v: add(self.v, o.v),
        }
    }

    /// `self x m` (motion cross product).
    pub fn cross_motion(self, m: Motion<S>) -> Motion<S> {
        Motion {
            w: cross(self.w, m.w),
            v: add(cross(self.w, m.v), cross(self.v, m.w)),
        }
    }

    /// `self x* f` (force cross product).
    pub fn cross_force(self, f: Force<S>) -> Force<S> {
        Force {
            n: add(cross(self.w, f.n), cross(self.v, f.f)),
            f: cross(self.w, f.f),
        }
    }

    /// The power `self . f`.
    pub fn dot(self, f: Force<S>) -> S {
        dot(self.w, f.n) + dot(self.v, f.f)
    }
}

impl<S: Scalar> Force<S> {
    pub fn zero<C: Context<S = S>>(cx: &C) -> Self {
        let z = cx.lit(0.0);
        Force {
            n: [z; 3],
            f: [z; 3],
        }
    }

    pub fn plus(self, o: Self) -> Self {
        Force {
            n: add(self.n, o.n),
            f: add(self.f, o.f),
        }
    }

    pub fn minus(self, o: Self) -> Self {
        Force {
            n: sub(self.n, o.n),
            f: sub(self.f, o.f),
        }
    }

    pub fn scale(self, s: S) -> Self {
        Force {
            n: scale(self.n, s),
            f: scale(self.f, s),
        }
    }
}

/// A symmetric 3x3 matrix as `[xx, yy, zz, xy, xz, yz]`.
pub type Sym3<S> = [S; 6];

fn sym_get<S: Copy>(m: &Sym3<S>, i: usize, j: usize) -> S {
    const IDX: [[usize; 3]; 3] = [[0, 3, 4], [3, 1, 5], [4, 5, 2]];
    m[IDX[i][j]]
}

fn sym_full<S: Copy>(m: &Sym3<S>) -> Mat3<S> {
    std::array::from_fn(|i| std::array::from_fn(|j| sym_get(m, i, j)))
}

fn sym_from<S: Scalar>(f: impl Fn(usize, usize) -> S) -> Sym3<S> {
    [f(0, 0), f(1, 1), f(2, 2), f(0, 1), f(0, 2), f(1, 2)]
}

fn sym_add<S: Scalar>(a: &Sym3<S>, b: &Sym3<S>) -> Sym3<S> {
    std::array::from_fn(|k| a[k] + b[k])
}

/// `-( [a]x [b]x + [b]x [a]x )`, symmetric: the cross terms of the parallel-axis theorem.
/// Entry (i, j) is `2 a.b delta_ij - a_i b_j - a_j b_i`.
fn sym_cross_pair<S: Scalar>(a: Vec3<S>, b: Vec3<S>) -> Sym3<S> {
    let ab = dot(a, b);
    sym_from(|i, j| {
        let off = a[i] * b[j] + a[j] * b[i];
        if i == j { ab + ab - off } else { -off }
    })
}

/// Rigid-body (or composite) inertia: mass, first moment `h = m c`, inertia about the origin.
/// With `m = 0` it also holds an inertia *rate*, which transforms the same way.
#[derive(Clone, Copy)]
pub struct Inertia<S> {
    pub m: S,
    pub h: Vec3<S>,
    pub i: Sym3<S>,
}

/// `[wd]x + [w]x [w]x` for angular velocity `w` and acceleration `wd`: `U p` is the
/// acceleration of a point `p` fixed in the body relative to its origin's,
/// `wd x p + w x (w x p)` (Khalil's `U` matrix). One per body serves its force (`U h`) and
/// its children's origins (`U p`), and it costs six products.
pub fn spin_matrix<S: Scalar>(w: Vec3<S>, wd: Vec3<S>) -> Mat3<S> {
    let [x, y, z] = w;
    let (xx, yy, zz) = (x * x, y * y, z * z);
    let (xy, xz, yz) = (x * y, x * z, y * z);
    [
        [-(yy + zz), xy - wd[2], xz + wd[1]],
        [xy + wd[2], -(xx + zz), yz - wd[0]],
        [xz - wd[1], yz + wd[0], -(xx + yy)],
    ]
}

/// A body's motion as Newton-Euler's classical form needs it, in body axes: angular
/// velocity `w` and acceleration `wd`, their [`spin_matrix`] `u`, and the classical (not
/// spatial) acceleration `a` of the body's origin. The origin's velocity is not needed.
#[derive(Clone, Copy)]
pub struct Accelerations<S> {
    pub w: Vec3<S>,
    pub wd: Vec3<S>,
    pub u: Mat3<S>,
    pub a: Vec3<S>,
}

impl<S: Scalar> Accelerations<S> {
    /// From a spatial velocity `v` and spatial acceleration `a` (`a.v` is the origin's
    /// `dv/dt` less `w x v`).
    pub fn from_spatial(v: Motion<S>, a: Motion<S>) -> Self {
        Accelerations {
            w: v.w,
            wd: a.w,
            u: spin_matrix(v.w, a.w),
            a: add(a.v, cross(v.w, v.v)),
        }
    }
}

impl<S: Scalar> Inertia<S> {
    /// The force about the origin that moves this body with `m`: `f = m a + U h`,
    /// `n = I wd + w x (I w) + h x a`. It equals the spatial form's `I a + v x* (I v)`
    /// without the origin's velocity, and with fewer products.
    pub fn force_for(&self, m: &Accelerations<S>) -> Force<S> {
        let inertia = sym_full(&self.i);
        let iw = mat_vec(inertia, m.w);
        Force {
            n: add(
                add(mat_vec(inertia, m.wd), cross(m.w, iw)),
                cross(self.h, m.a),
            ),
            f: add(scale(m.a, self.m), mat_vec(m.u, self.h)),
        }
    }

    pub fn apply(&self, v: Motion<S>) -> Force<S> {
        Force {
            n: add(mat_vec(sym_full(&self.i), v.w), cross(self.h, v.v)),
            f: sub(scale(v.v, self.m), cross(self.h, v.w)),
        }
    }

    pub fn plus(&self, o: &Self) -> Self {
        Inertia {
            m: self.m + o.m,
            h: add(self.h, o.h),
            i: sym_add(&self.i, &o.i),
        }
    }

    /// `w x* I - I w x`: how this inertia changes while it moves with velocity `w`
    /// relative to the frame it is expressed in. The result has zero mass.
    pub fn rate<C: Context<S = S>>(&self, cx: &C, w: Motion<S>) -> Self {
        let rot = sym_from(|i, j| {
            // ([w]x I - I [w]x)_ij
            let mut acc = cx.lit(0.0);
            for k in 0..3 {
                acc = acc + skew_entry(cx, w.w, i, k) * sym_get(&self.i, k, j)
                    - sym_get(&self.i, i, k) * skew_entry(cx, w.w, k, j);
            }
            acc
        });
        Inertia {
            m: cx.lit(0.0),
            h: add(cross(w.w, self.h), scale(w.v, self.m)),
            i: sym_add(&rot, &sym_cross_pair(w.v, self.h)),
        }
    }

    /// This inertia rotated by `r` (`R I R^T`, `R h`).
    fn rotated(&self, r: Mat3<S>) -> Self {
        let ri = mat_mul(r, sym_full(&self.i));
        Inertia {
            m: self.m,
            h: mat_vec(r, self.h),
            i: sym_from(|i, j| dot(ri[i], r[j])),
        }
    }

    /// This inertia turned by `Rz(q)` about the origin, given `cos q`, `sin q`. With
    /// `d = Ixx - Iyy`: `Ixx' = Iyy + c^2 d - sin 2q Ixy`, `Iyy' = Ixx + Iyy - Ixx'`,
    /// `Ixy' = cs d + cos 2q Ixy` (8 multiplications instead of ~30 for `R I R^T`).
    fn rotated_z<C: Context<S = S>>(&self, cx: &C, c: S, s: S) -> Self {
        let [xx, yy, zz, xy, xz, yz] = self.i;
        let cc = c * c;
        let cs = c * s;
        let cos2 = cc + cc - cx.lit(1.0);
        let sin2 = cs + cs;
        let d = xx - yy;
        let w = cc * d - sin2 * xy;
        Inertia {
            m: self.m,
            h: [
                c * self.h[0] - s * self.h[1],
                s * self.h[0] + c * self.h[1],
                self.h[2],
            ],
            i: [
                yy + w,
                xx - w,
                zz,
                cs * d + cos2 * xy,
                c * xz - s * yz,
                s * xz + c * yz,
            ],
        }
    }

    /// This inertia expressed in a frame in which the current origin sits at `r` (axes
    /// unchanged): `h' = h + m r`, `I' = I - [r]x[h]x - [h]x[r]x - m [r]x[r]x`.
    fn shifted(&self, r: Vec3<S>) -> Self {
        let mr = scale(r, self.m);
        let cross_terms = sym_cross_pair(r, self.h);
        let rr = dot(r, mr);
        let point = sym_from(|i, j| {
            let outer = r[i] * mr[j];
            if i == j { rr - outer } else { -outer }
        });
        Inertia {
            m: self.m,
            h: add(self.h, mr),
            i: std::array::from_fn(|k| self.i[k] + cross_terms[k] + point[k]),
        }
    }
}

fn skew_entry<C: Context>(cx: &C, w: Vec3<C::S>, i: usize, j: usize) -> C::S {
    match (i, j) {
        (0, 1) => -w[2],
        (0, 2) => w[1],
        (1, 0) => w[2],
        (1, 2) => -w[0],
        (2, 0) => -w[1],
        (2, 1) => w[0],
        _ => cx.lit(0.0),
    }
}

/// The transform across one joint at configuration `q`, between the parent body frame and
/// the child body frame. The joint frame is the parent frame moved by the constant
/// placement `(rot, trans)`; the child frame is the joint frame turned about, or slid
/// along, its z axis by `q`.
pub struct JointTransform<'m, S> {
    pub joint: &'m JointModel,
    pub q: S,
    pub c: S,
    pub s: S,
}

impl<'m, S: Scalar> JointTransform<'m, S> {
    pub fn new<C: Context<S = S>>(cx: &C, joint: &'m JointModel, q: S) -> Self {
        let (c, s) = match joint.kind {
            Kind::Revolute => (q.cos(), q.sin()),
            Kind::Prismatic => (cx.lit(1.0), cx.lit(0.0)),
        };
        JointTransform { joint, q, c, s }
    }

    /// The joint axis in the child frame as a motion subspace vector.
    pub fn subspace<C: Context<S = S>>(&self, cx: &C) -> Motion<S> {
        let (z, o) = (cx.lit(0.0), cx.lit(1.0));
        match self.joint.kind {
            Kind::Revolute => Motion {
                w: [z, z, o],
                v: [z; 3],
            },
            Kind::Prismatic => Motion {
                w: [z; 3],
                v: [z, z, o],
            },
        }
    }

    /// `S * rate`: the motion the joint itself contributes.
    pub fn joint_motion<C: Context<S = S>>(&self, cx: &C, rate: S) -> Motion<S> {
        let (z, r) = (cx.lit(0.0), rate);
        match self.joint.kind {
            Kind::Revolute => Motion {
                w: [z, z, r],
                v: [z; 3],
            },
            Kind::Prismatic => Motion {
                w: [z; 3],
                v: [z, z, r],
            },
        }
    }

    /// Rotation by `Rz(q)^T` (joint axes to child axes).
    fn to_child_axes(&self, u: Vec3<S>) -> Vec3<S> {
        [
            self.c * u[0] + self.s * u[1],
            self.c * u[1] - self.s * u[0],
            u[2],
        ]
    }

    /// Rotation by `Rz(q)` (child axes to joint axes).
    fn to_joint_axes(&self, u: Vec3<S>) -> Vec3<S> {
        [
            self.c * u[0] - self.s * u[1],
            self.s * u[0] + self.c * u[1],
            u[2],
        ]
    }

    /// The child origin in the joint frame: zero, or `q e_z` for a prismatic joint.
    fn slide<C: Context<S = S>>(&self, cx: &C) -> Option<Vec3<S>> {
        match self.joint.kind {
            Kind::Revolute => None,
            Kind::Prismatic => {
                let z = cx.lit(0.0);
                Some([z, z, self.q])
            }
        }
    }

    /// A free vector (direction) from parent to child axes.
    pub fn vector_to_child<C: Context<S = S>>(&self, cx: &C, u: Vec3<S>) -> Vec3<S> {
        self.to_child_axes(lit_mat_t_vec(cx, &self.joint.rot, u))
    }

    /// The child body's [`Accelerations`] from its parent's `p` and the joint's rate and
    /// acceleration: `w = R^T w_p + S qd`, `wd = R^T wd_p + S qdd + w x S qd`, and the
    /// origin's `a = R^T (a_p + U_p p)` (`p` the joint's offset in the parent), plus for a
    /// slide `d` the relative terms `U d + 2 w x d' + d''`.
    pub fn accelerations_to_child<C: Context<S = S>>(
        &self,
        cx: &C,
        p: &Accelerations<S>,
        qd: S,
        qdd: S,
    ) -> Accelerations<S> {
        let (rate, acceleration) = (self.joint_motion(cx, qd), self.joint_motion(cx, qdd));
        let w = add(self.vector_to_child(cx, p.w), rate.w);
        let wd = add(
            add(self.vector_to_child(cx, p.wd), acceleration.w),
            cross(w, rate.w),
        );
        let u = spin_matrix(w, wd);
        let offset = lit3(cx, self.joint.trans);
        let mut a = self.vector_to_child(cx, add(p.a, mat_vec(p.u, offset)));
        if let Some(d) = self.slide(cx) {
            let coriolis = cross(w, rate.v);
            a = add(
                add(a, mat_vec(u, d)),
                add(add(coriolis, coriolis), acceleration.v),
            );
        }
        Accelerations { w, wd, u, a }
    }

    /// A motion vector from parent to child coordinates.
    pub fn motion_to_child<C: Context<S = S>>(&self, cx: &C, m: Motion<S>) -> Motion<S> {
        let p = lit3(cx, self.joint.trans);
        // In joint coordinates, at the joint origin.
        let w = lit_mat_t_vec(cx, &self.joint.rot, m.w);
        let mut v = lit_mat_t_vec(cx, &self.joint.rot, sub(m.v, cross(p, m.w)));
        if let Some(d) = self.slide(cx) {
            v = sub(v, cross(d, w));
        }
        Motion {
            w: self.to_child_axes(w),
            v: self.to_child_axes(v),
        }
    }

    /// A force vector from child to parent coordinates.
    pub fn force_to_parent<C: Context<S = S>>(&self, cx: &C, f: Force<S>) -> Force<S> {
        let fj = self.to_joint_axes(f.f);
        let mut nj = self.to_joint_axes(f.n);
        if let Some(d) = self.slide(cx) {
            nj = add(nj, cross(d, fj));
        }
        let p = lit3(cx, self.joint.trans);
        let fp = lit_mat_vec(cx, &self.joint.rot, fj);
        Force {
            n: add(lit_mat_vec(cx, &self.joint.rot, nj), cross(p, fp)),
            f: fp,
        }
    }

    /// A first moment `h` of mass `mass` from child to parent coordinates: what
    /// [`Self::inertia_to_parent`] does to an inertia's `h`, without its rotational part.
    pub fn first_moment_to_parent<C: Context<S = S>>(
        &self,
        cx: &C,
        mass: S,
        h: Vec3<S>,
    ) -> Vec3<S> {
        let h = match self.slide(cx) {
            None => self.to_joint_axes(h),
            Some(d) => add(h, scale(d, mass)),
        };
        let trans = scale(lit3(cx, self.joint.trans), mass);
        add(lit_mat_vec(cx, &self.joint.rot, h), trans)
    }

    /// An inertia (or inertia rate) from child to parent coordinates.
    pub fn inertia_to_parent<C: Context<S = S>>(&self, cx: &C, i: &Inertia<S>) -> Inertia<S> {
        let j = match self.slide(cx) {
            None => i.rotated_z(cx, self.c, self.s),
            Some(d) => i.shifted(d),
        };
        j.rotated(self.joint.rot.map(|row| lit3(cx, row)))
            .shifted(lit3(cx, self.joint.trans))
    }
}
