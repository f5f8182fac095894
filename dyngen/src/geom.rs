//! The one geometry module: small 3-vectors and row-major 3x3 matrices, written once over any
//! [`Scalar`] (plain f64 for building and checking the model, graph nodes when tracing, jets
//! in the parallel reference), and the f64-only geometry of the front end: rigid transforms,
//! rotations from roll-pitch-yaw and DH parameters, and a symmetric 3x3 eigenvalue solver for
//! inertia checks.
//!
//! Arrays are passed by value. Each formula has one fixed operation order (sums left to
//! right, `a1 b2 - a2 b1` first in a cross product): traced, that order is the expression
//! graph, and the golden files pin it. Kept free of nalgebra so that the front end,
//! validation and generator build with no linear-algebra dependency.

use crate::sym::{Context, Numeric, Scalar};

pub type Vec3<S = f64> = [S; 3];
/// Row-major.
pub type Mat3<S = f64> = [[S; 3]; 3];

pub const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

pub fn add<S: Scalar>(a: Vec3<S>, b: Vec3<S>) -> Vec3<S> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub fn sub<S: Scalar>(a: Vec3<S>, b: Vec3<S>) -> Vec3<S> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub fn scale<S: Scalar>(a: Vec3<S>, s: S) -> Vec3<S> {
    [a[0] * s, a[1] * s, a[2] * s]
}

pub fn dot<S: Scalar>(a: Vec3<S>, b: Vec3<S>) -> S {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn cross<S: Scalar>(a: Vec3<S>, b: Vec3<S>) -> Vec3<S> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub fn norm(a: Vec3) -> f64 {
    dot(a, a).sqrt()
}

/// Constants as scalars of `cx`.
pub fn lit3<C: Context>(cx: &C, v: Vec3) -> Vec3<C::S> {
    [cx.lit(v[0]), cx.lit(v[1]), cx.lit(v[2])]
}

/// `M v` for the matrix with entries `m(i, k)`, each fetched just before the product it is
/// part of (so constants lifted by `m` are created in that order when tracing).
fn mat_vec_by<S: Scalar>(m: impl Fn(usize, usize) -> S, v: Vec3<S>) -> Vec3<S> {
    std::array::from_fn(|i| m(i, 0) * v[0] + m(i, 1) * v[1] + m(i, 2) * v[2])
}

pub fn mat_vec<S: Scalar>(m: Mat3<S>, v: Vec3<S>) -> Vec3<S> {
    mat_vec_by(|i, k| m[i][k], v)
}

/// `M^T v`.
pub fn mat_t_vec<S: Scalar>(m: Mat3<S>, v: Vec3<S>) -> Vec3<S> {
    mat_vec_by(|i, k| m[k][i], v)
}

/// A constant matrix times a vector; zero and unit entries fold away when tracing.
pub fn lit_mat_vec<C: Context>(cx: &C, m: &Mat3, v: Vec3<C::S>) -> Vec3<C::S> {
    mat_vec_by(|i, k| cx.lit(m[i][k]), v)
}

/// The transpose of a constant matrix times a vector.
pub fn lit_mat_t_vec<C: Context>(cx: &C, m: &Mat3, v: Vec3<C::S>) -> Vec3<C::S> {
    mat_vec_by(|i, k| cx.lit(m[k][i]), v)
}

pub fn mat_mul<S: Scalar>(a: Mat3<S>, b: Mat3<S>) -> Mat3<S> {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j])
    })
}

pub fn transpose<S: Copy>(m: Mat3<S>) -> Mat3<S> {
    std::array::from_fn(|i| std::array::from_fn(|j| m[j][i]))
}

/// The matrix with these columns.
pub fn columns<S: Copy>(x: Vec3<S>, y: Vec3<S>, z: Vec3<S>) -> Mat3<S> {
    [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]]
}

pub fn mat_add<S: Scalar>(a: Mat3<S>, b: Mat3<S>) -> Mat3<S> {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][j] + b[i][j]))
}

/// `R I R^T`: an inertia tensor expressed in a rotated frame.
pub fn rotate_tensor<S: Scalar>(r: Mat3<S>, i: Mat3<S>) -> Mat3<S> {
    mat_mul(mat_mul(r, i), transpose(r))
}

/// Inertia of a point mass `m` at offset `c` about the origin: `m (|c|^2 E - c c^T)`.
pub fn steiner(m: f64, c: Vec3) -> Mat3 {
    let cc = dot(c, c);
    std::array::from_fn(|i| {
        std::array::from_fn(|j| m * (if i == j { cc } else { 0.0 } - c[i] * c[j]))
    })
}

/// The rotation about base axis `axis` (0 = x, 1 = y, 2 = z) by `angle`.
pub fn elementary<C: Context>(cx: &C, axis: usize, angle: C::S) -> Mat3<C::S> {
    let (s, c) = (angle.sin(), angle.cos());
    let (o, z) = (cx.lit(1.0), cx.lit(0.0));
    match axis {
        0 => [[o, z, z], [z, c, -s], [z, s, c]],
        1 => [[c, z, s], [z, o, z], [-s, z, c]],
        _ => [[c, -s, z], [s, c, z], [z, z, o]],
    }
}

/// Fixed-axis roll, pitch, yaw as in URDF: `Rz(yaw) Ry(pitch) Rx(roll)`.
pub fn rpy(angles: Vec3) -> Mat3 {
    let r = |axis| elementary(&Numeric, axis, angles[axis]);
    mat_mul(r(2), mat_mul(r(1), r(0)))
}

/// A rigid transform `x -> rotation * x + translation` (a frame expressed in its parent).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    pub rotation: Mat3,
    pub translation: Vec3,
}

impl Transform {
    pub const IDENTITY: Transform = Transform {
        rotation: IDENTITY,
        translation: [0.0; 3],
    };

    pub fn new(rotation: Mat3, translation: Vec3) -> Self {
        Transform {
            rotation,
            translation,
        }
    }

    pub fn rotation(rotation: Mat3) -> Self {
        Transform::new(rotation, [0.0; 3])
    }

    pub fn translation(translation: Vec3) -> Self {
        Transform::new(IDENTITY, translation)
    }

    /// `self * other`: first `other`, then `self` (child frame of a child frame).
    pub fn then(&self, other: &Transform) -> Transform {
        Transform {
            rotation: mat_mul(self.rotation, other.rotation),
            translation: self.apply(other.translation),
        }
    }

    pub fn inverse(&self) -> Transform {
        let rt = transpose(self.rotation);
        Transform {
            rotation: rt,
            translation: scale(mat_vec(rt, self.translation), -1.0),
        }
    }

    pub fn apply(&self, p: Vec3) -> Vec3 {
        add(mat_vec(self.rotation, p), self.translation)
    }
}

/// A rotation within 1e-9 of a signed permutation (axis-aligned frames written with a
/// rounded pi/2, such as URDF's `1.570796325`, whose cosine is 5e-12) becomes exactly that
/// permutation; any other rotation is returned unchanged.
pub fn snap_rotation(m: Mat3) -> Mat3 {
    let near = |x: f64| x.abs() < 1e-9 || (x.abs() - 1.0).abs() < 1e-9;
    if !m.iter().flatten().all(|&x| near(x)) {
        return m;
    }
    m.map(|row| row.map(|x| if x.abs() < 1e-9 { 0.0 } else { x.signum() }))
}

/// Eigenvalues of a symmetric 3x3 matrix, ascending (cyclic Jacobi rotations).
pub fn symmetric_eigenvalues(m: Mat3) -> Vec3 {
    symmetric_eigen(m).0
}

/// Eigenvalues of a symmetric 3x3 matrix, ascending, and the eigenvectors as the columns of
/// a rotation in the same order (cyclic Jacobi rotations): `m = V diag(e) V^T`.
pub fn symmetric_eigen(m: Mat3) -> (Vec3, Mat3) {
    let mut a = m;
    let mut v = IDENTITY;
    for _ in 0..50 {
        let off = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
        let diag = a[0][0].powi(2) + a[1][1].powi(2) + a[2][2].powi(2);
        if off <= 1e-30 * diag || off == 0.0 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            let mut j = IDENTITY;
            j[p][p] = c;
            j[q][q] = c;
            j[p][q] = s;
            j[q][p] = -s;
            a = mat_mul(transpose(j), mat_mul(a, j));
            v = mat_mul(v, j);
        }
    }
    let mut order = [0, 1, 2];
    order.sort_by(|&i, &k| a[i][i].total_cmp(&a[k][k]));
    let e = order.map(|i| a[i][i]);
    let vectors = [0, 1, 2].map(|row| order.map(|i| v[row][i]));
    (e, vectors)
}

/// The physical tensor nearest to a symmetric `m` (Frobenius norm): its eigenvalues projected
/// onto the principal moments a rigid body can have (non-negative, each at most the sum of the
/// other two), its eigenvectors kept. Those moments are the non-negative combinations of
/// `(0, 1, 1)`, `(1, 0, 1)` and `(1, 1, 0)` (a thin plate about each axis), so the projection
/// is a least-squares fit with non-negative weights on those three, found by trying each set
/// of them. For a set of `n` rays the normal matrix is `I + J` (each ray's square is 2, any
/// two meet in 1), whose inverse is `I - J / (n + 1)`.
pub fn nearest_physical(m: Mat3) -> Mat3 {
    let (e, v) = symmetric_eigen(m);
    let rays = [[0.0, 1.0, 1.0], [1.0, 0.0, 1.0], [1.0, 1.0, 0.0]];
    let mut best = ([0.0; 3], dot(e, e));
    for set in 1..8usize {
        let used: Vec<Vec3> = (0..3)
            .filter(|k| set & (1 << k) != 0)
            .map(|k| rays[k])
            .collect();
        let h: Vec<f64> = used.iter().map(|&ray| dot(ray, e)).collect();
        let mean = h.iter().sum::<f64>() / (used.len() + 1) as f64;
        let w: Vec<f64> = h.iter().map(|x| x - mean).collect();
        if w.iter().any(|&x| x < 0.0) {
            continue;
        }
        let fit = (used.iter().zip(&w)).fold([0.0; 3], |f, (&ray, &x)| add(f, scale(ray, x)));
        let miss = sub(fit, e);
        if dot(miss, miss) < best.1 {
            best = (fit, dot(miss, miss));
        }
    }
    let [a, b, c] = best.0;
    rotate_tensor(v, [[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigenvalues_of_a_rotated_diagonal_tensor() {
        let r = rpy([0.3, -0.7, 1.9]);
        let d = [[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 5.0]];
        let e = symmetric_eigenvalues(rotate_tensor(r, d));
        for (got, want) in e.iter().zip([1.0, 2.0, 5.0]) {
            assert!((got - want).abs() < 1e-12, "{e:?}");
        }
    }

    #[test]
    fn eigenvectors_rebuild_the_tensor() {
        let m = rotate_tensor(
            rpy([0.3, -0.7, 1.9]),
            [[1.0, 0.2, 0.0], [0.2, 2.0, 0.1], [0.0, 0.1, 5.0]],
        );
        let (e, v) = symmetric_eigen(m);
        let back = rotate_tensor(v, [[e[0], 0.0, 0.0], [0.0, e[1], 0.0], [0.0, 0.0, e[2]]]);
        for (a, b) in back.iter().flatten().zip(m.iter().flatten()) {
            assert!((a - b).abs() < 1e-12, "{back:?} against {m:?}");
        }
    }

    /// A physical tensor is its own nearest; an unphysical one lands on the boundary, nearer
    /// than any other physical tensor tried.
    #[test]
    fn nearest_physical_tensor() {
        let r = rpy([0.4, 0.1, -1.2]);
        let physical = rotate_tensor(r, [[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.5]]);
        let same = nearest_physical(physical);
        for (a, b) in same.iter().flatten().zip(physical.iter().flatten()) {
            assert!((a - b).abs() < 1e-12);
        }
        for d in [
            [1.0, 1.0, 3.0],
            [-0.1, 1.0, 1.0],
            [-1.0, -1.0, 0.5],
            [0.0, 0.0, 1.0],
        ] {
            let bad = rotate_tensor(r, [[d[0], 0.0, 0.0], [0.0, d[1], 0.0], [0.0, 0.0, d[2]]]);
            let fixed = nearest_physical(bad);
            let e = symmetric_eigenvalues(fixed);
            assert!(
                e[0] >= -1e-12 && e[2] <= e[0] + e[1] + 1e-12,
                "{d:?}: {e:?}"
            );
            let far = |m: Mat3| {
                let diff = [0, 1, 2].map(|i| sub(m[i], bad[i]));
                diff.iter().map(|row| dot(*row, *row)).sum::<f64>()
            };
            // Other physical tensors with the same axes: none is nearer.
            for t in [
                [0.0, 1.0, 1.0],
                [1.0, 1.0, 2.0],
                [0.5, 0.5, 1.0],
                [0.0, 0.0, 0.0],
            ] {
                let other =
                    rotate_tensor(r, [[t[0], 0.0, 0.0], [0.0, t[1], 0.0], [0.0, 0.0, t[2]]]);
                assert!(far(fixed) <= far(other) + 1e-12, "{d:?}: {t:?} is nearer");
            }
        }
    }

    #[test]
    fn transform_inverse_composes_to_identity() {
        let t = Transform::new(rpy([0.1, 0.2, 0.3]), [1.0, -2.0, 0.5]);
        let i = t.then(&t.inverse());
        for (row, want) in i.rotation.iter().zip(IDENTITY) {
            for (a, b) in row.iter().zip(want) {
                assert!((a - b).abs() < 1e-15);
            }
        }
        assert!(norm(i.translation) < 1e-15);
    }
}
