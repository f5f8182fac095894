//! Small fixed-size f64 geometry for building the model: rigid transforms, rotations from
//! roll-pitch-yaw and DH parameters, and a symmetric 3x3 eigenvalue solver for inertia checks.
//!
//! Kept free of nalgebra so that the front end, validation and generator build with no
//! linear-algebra dependency.

pub type Vec3 = [f64; 3];
pub type Mat3 = [[f64; 3]; 3];

pub const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

pub fn mat_vec(a: &Mat3, v: &Vec3) -> Vec3 {
    std::array::from_fn(|i| (0..3).map(|k| a[i][k] * v[k]).sum())
}

pub fn transpose(a: &Mat3) -> Mat3 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]))
}

pub fn add(a: &Vec3, b: &Vec3) -> Vec3 {
    std::array::from_fn(|i| a[i] + b[i])
}

pub fn sub(a: &Vec3, b: &Vec3) -> Vec3 {
    std::array::from_fn(|i| a[i] - b[i])
}

pub fn scale(a: &Vec3, s: f64) -> Vec3 {
    a.map(|x| x * s)
}

pub fn dot(a: &Vec3, b: &Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn norm(a: &Vec3) -> f64 {
    dot(a, a).sqrt()
}

/// `R I R^T`: an inertia tensor expressed in a rotated frame.
pub fn rotate_tensor(r: &Mat3, i: &Mat3) -> Mat3 {
    mat_mul(&mat_mul(r, i), &transpose(r))
}

/// Inertia of a point mass `m` at offset `c` about the origin: `m (|c|^2 E - c c^T)`.
pub fn steiner(m: f64, c: &Vec3) -> Mat3 {
    let cc = dot(c, c);
    std::array::from_fn(|i| {
        std::array::from_fn(|j| m * (if i == j { cc } else { 0.0 } - c[i] * c[j]))
    })
}

pub fn mat_add(a: &Mat3, b: &Mat3) -> Mat3 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][j] + b[i][j]))
}

pub fn mat_sub(a: &Mat3, b: &Mat3) -> Mat3 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][j] - b[i][j]))
}

pub fn rot_x(angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
}

pub fn rot_y(angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
}

pub fn rot_z(angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
}

/// Fixed-axis roll, pitch, yaw as in URDF: `Rz(yaw) Ry(pitch) Rx(roll)`.
pub fn rpy(angles: &Vec3) -> Mat3 {
    mat_mul(
        &rot_z(angles[2]),
        &mat_mul(&rot_y(angles[1]), &rot_x(angles[0])),
    )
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
            rotation: mat_mul(&self.rotation, &other.rotation),
            translation: add(
                &mat_vec(&self.rotation, &other.translation),
                &self.translation,
            ),
        }
    }

    pub fn inverse(&self) -> Transform {
        let rt = transpose(&self.rotation);
        Transform {
            rotation: rt,
            translation: scale(&mat_vec(&rt, &self.translation), -1.0),
        }
    }

    pub fn apply(&self, p: &Vec3) -> Vec3 {
        add(&mat_vec(&self.rotation, p), &self.translation)
    }
}

/// A rotation within 1e-9 of a signed permutation (axis-aligned frames written with a
/// rounded pi/2, such as URDF's `1.570796325`, whose cosine is 5e-12) becomes exactly that
/// permutation; any other rotation is returned unchanged.
pub fn snap_rotation(m: &Mat3) -> Mat3 {
    let near = |x: f64| x.abs() < 1e-9 || (x.abs() - 1.0).abs() < 1e-9;
    if !m.iter().flatten().all(|&x| near(x)) {
        return *m;
    }
    m.map(|row| row.map(|x| if x.abs() < 1e-9 { 0.0 } else { x.signum() }))
}

/// Eigenvalues of a symmetric 3x3 matrix, ascending (cyclic Jacobi rotations).
pub fn symmetric_eigenvalues(m: &Mat3) -> Vec3 {
    let mut a = *m;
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
            a = mat_mul(&transpose(&j), &mat_mul(&a, &j));
        }
    }
    let mut e = [a[0][0], a[1][1], a[2][2]];
    e.sort_by(f64::total_cmp);
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigenvalues_of_a_rotated_diagonal_tensor() {
        let r = rpy(&[0.3, -0.7, 1.9]);
        let d = [[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 5.0]];
        let e = symmetric_eigenvalues(&rotate_tensor(&r, &d));
        for (got, want) in e.iter().zip([1.0, 2.0, 5.0]) {
            assert!((got - want).abs() < 1e-12, "{e:?}");
        }
    }

    #[test]
    fn transform_inverse_composes_to_identity() {
        let t = Transform::new(rpy(&[0.1, 0.2, 0.3]), [1.0, -2.0, 0.5]);
        let i = t.then(&t.inverse());
        for (row, want) in i.rotation.iter().zip(IDENTITY) {
            for (a, b) in row.iter().zip(want) {
                assert!((a - b).abs() < 1e-15);
            }
        }
        assert!(norm(&i.translation) < 1e-15);
    }
}
