//! The robot's standard parameters, in which inverse dynamics is linear, and the base
//! parameters: the combinations of them that joint torques can identify.
//!
//! **Standard parameters**, in this order: for each body (joint `i` moves body `i + 1`) the
//! ten of Pinocchio's `toDynamicParameters`, `[m, m c_x, m c_y, m c_z, Ixx, Ixy, Iyy, Ixz,
//! Iyz, Izz]`, with the first moment and the rotational inertia about the body origin, in the
//! body frame (the URDF link frame, or the joint frame of a DH description), fixed children
//! and payloads merged; then, joint by joint, its viscous friction `fv`, Coulomb friction
//! `fc`, reflected rotor inertia `Ia = n^2 I_r` and a hydraulic piston's mass `mp` (on the
//! joint's diagonal of M, and its weight), each where the description gives it a value other
//! than zero; then the scale of each constant force (`link.force0`, value 1). Inverse dynamics is `tau = Y(q, qd, qdd) * PARAMS`.
//!
//! **Base parameters** (Gautier's numerical method): the regressor is stacked over random
//! states; going through its columns in a fixed order (body by body from the base, within a
//! body `Ixx Ixy Ixz Iyz Izz mx my mz Iyy m`, then the drive parameters), a column is kept
//! when it is independent of those kept before it, by more than [`RANK_TOLERANCE`] after
//! both are scaled to unit length. The kept columns are the base regressor; every other
//! column is a combination of them (least squares on the stack), which regroups its
//! parameter onto the kept ones. For a chain of revolute joints with z along each axis the
//! order reproduces Khalil and Kleinfinger's regrouping (`YY`, `MZ` and `M` of each link
//! regrouped onto its `XX`, `ZZ` and its parent's parameters).

use super::prepare::Model;
pub use super::prepare::{BODY_PARAMETERS, Base, Parameter};
use crate::sym::Context;

/// A column whose unit-length part independent of the kept columns is shorter than this is
/// a combination of them.
pub const RANK_TOLERANCE: f64 = 1e-8;

/// A regrouping coefficient smaller than this (in magnitude) is round-off of a zero.
const COEFFICIENT_ZERO: f64 = 1e-11;

impl Model {
    /// The base parameters (computed on first use: a few hundred evaluations of inverse
    /// dynamics and a rank-revealing pass over their stack).
    pub fn base(&self) -> &Base {
        self.base.get_or_init(|| base(self))
    }
}

/// The context that reads the parameters from `values` (as numbers): inverse dynamics
/// with other inertias than the description's.
struct Valued<'a>(&'a [f64]);

impl Context for Valued<'_> {
    type S = f64;
    fn lit(&self, value: f64) -> f64 {
        value
    }
    fn parameter(&self, k: usize) -> Option<f64> {
        Some(self.0[k])
    }
}

/// Inverse dynamics with the standard parameters `values` in place of the description's.
pub fn inverse_dynamics_with(
    m: &Model,
    values: &[f64],
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Vec<f64> {
    super::inverse_dynamics(&Valued(values), m, q, qd, qdd)
}

/// The regressor at one state, numerically: column `k` is inverse dynamics with parameter
/// `k` one and the others zero (exact, inverse dynamics being linear in the parameters).
///
/// In the coordinates: with mimic joints `G^T` of every joint's (`algo::mimic`).
pub fn regressor_numeric(m: &Model, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<Vec<f64>> {
    use super::mimic;
    let cx = &crate::sym::Numeric;
    let (q, qd, qdd) = (
        mimic::positions(cx, m, q, 0),
        mimic::rates(cx, m, qd, 0),
        mimic::rates(cx, m, qdd, 0),
    );
    let n = m.parameters.len();
    let mut unit = vec![0.0; n];
    let mut columns = Vec::with_capacity(n);
    for k in 0..n {
        unit[k] = 1.0;
        let tau = inverse_dynamics_with(m, &unit, &q, &qd, &qdd);
        columns.push(mimic::forces(cx, m, tau, 0));
        unit[k] = 0.0;
    }
    (0..m.coordinates())
        .map(|i| columns.iter().map(|c| c[i]).collect())
        .collect()
}

/// The regressor at one state by the direct recursion, every column (rows the joints).
pub fn regressor(m: &Model, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<Vec<f64>> {
    let all: Vec<usize> = (0..m.parameters.len()).collect();
    regressor_columns(m, &all, q, qd, qdd)
        .chunks(all.len().max(1))
        .map(<[f64]>::to_vec)
        .collect()
}

/// Columns `columns` of the regressor at one state, row-major: entry
/// `i * columns.len() + c` is joint `i`'s force per unit of standard parameter `columns[c]`
/// (identification asks for the base columns only). The direct recursion, about 100 times
/// faster than [`regressor_numeric`], which the tests hold it to: body velocities and
/// accelerations forward; each body's wrench per unit parameter in its own frame
/// (`f = m g + (alpha x + w x w x) h`, `n = -g x h + I alpha + w x I w`, `g` the classical
/// acceleration of the origin); then each joint's axis carried out into the frames of the
/// bodies it moves, where one dot product per column gives the joint's share
/// (`S_j^T X*_(j<-b) f = (X_(b<-j) S_j)^T f`).
pub fn regressor_columns(
    m: &Model,
    columns: &[usize],
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Vec<f64> {
    use super::spatial::{Force, Motion};
    use crate::geom::{add, cross, dot, mat_vec, scale};
    let cx = &crate::sym::Numeric;
    let (n, width) = (m.dof(), columns.len());
    let mut position = vec![usize::MAX; m.parameters.len()];
    for (c, &k) in columns.iter().enumerate() {
        position[k] = c;
    }
    let x = super::transforms(cx, m, q);
    let gravity = Motion {
        w: [0.0; 3],
        v: m.gravity.map(|g| -g),
    };
    let mut wrenches: Vec<[Force<f64>; 10]> = Vec::with_capacity(n);
    let (mut v, mut a): (Vec<Motion<f64>>, Vec<Motion<f64>>) = (Vec::new(), Vec::new());
    for i in 0..n {
        let (vp, ap) = match m.joints[i].parent {
            Some(p) => (v[p], a[p]),
            None => (Motion::zero(cx), gravity),
        };
        let (vi, ai) = super::body_motion(cx, &x[i], (vp, ap), qd[i], qdd[i]);
        v.push(vi);
        a.push(ai);
        // In the body (link) frame, where the parameters are.
        let turn = m.joints[i].align;
        let (w, lin) = (mat_vec(turn, vi.w), mat_vec(turn, vi.v));
        let (alpha, acc) = (mat_vec(turn, ai.w), mat_vec(turn, ai.v));
        let g = add(acc, cross(w, lin));
        let e = |k: usize| {
            let mut u = [0.0; 3];
            u[k] = 1.0;
            u
        };
        let moment = |k: usize| Force {
            n: scale(cross(g, e(k)), -1.0),
            f: add(cross(alpha, e(k)), cross(w, cross(w, e(k)))),
        };
        let inertia = |iu: fn([f64; 3]) -> [f64; 3]| Force {
            n: add(iu(alpha), cross(w, iu(w))),
            f: [0.0; 3],
        };
        wrenches.push([
            Force { n: [0.0; 3], f: g },
            moment(0),
            moment(1),
            moment(2),
            inertia(|u| [u[0], 0.0, 0.0]),
            inertia(|u| [u[1], u[0], 0.0]),
            inertia(|u| [0.0, u[1], 0.0]),
            inertia(|u| [u[2], 0.0, u[0]]),
            inertia(|u| [0.0, u[2], u[1]]),
            inertia(|u| [0.0, 0.0, u[2]]),
        ]);
    }
    let forces: Vec<(usize, usize, Force<f64>)> = super::constant_forces(cx, m, &x, false)
        .into_iter()
        .zip(&m.force_parameters)
        .filter(|&(_, &k)| position[k] != usize::MAX)
        .map(|((body, force), &k)| (body, position[k], Force::zero(cx).minus(force)))
        .collect();
    let mut y = vec![0.0; n * width];
    // Joint j's axis in the frames of the bodies it moves (its own body's joint frame first).
    let mut axis: Vec<Option<Motion<f64>>> = vec![None; n];
    for j in 0..n {
        let row = &mut y[j * width..(j + 1) * width];
        axis.fill(None);
        axis[j] = Some(x[j].subspace(cx));
        for b in j..n {
            if b > j {
                axis[b] = m.joints[b]
                    .parent
                    .and_then(|p| axis[p])
                    .map(|s| x[b].motion_to_child(cx, s));
            }
            let Some(s) = axis[b] else { continue };
            let turn = m.joints[b].align;
            let s_body = Motion {
                w: mat_vec(turn, s.w),
                v: mat_vec(turn, s.v),
            };
            for (k, wrench) in wrenches[b].iter().enumerate() {
                let c = position[10 * b + k];
                if c != usize::MAX {
                    // The mass's wrench is a pure force, the inertias' pure moments.
                    row[c] = match k {
                        0 => dot(s_body.v, wrench.f),
                        1..=3 => s_body.dot(*wrench),
                        _ => dot(s_body.w, wrench.n),
                    };
                }
            }
            for &(_, c, force) in forces.iter().filter(|f| f.0 == b) {
                row[c] += s.dot(force);
            }
        }
        let joint = &m.joints[j];
        let mut put = |k: Option<usize>, value: f64| {
            if let Some(c) = k.map(|k| position[k]).filter(|&c| c != usize::MAX) {
                row[c] += value;
            }
        };
        put(joint.viscous_parameter, qd[j]);
        put(
            joint.coulomb_parameter,
            if joint.smoothing > 0.0 {
                qd[j] / (qd[j] * qd[j] + joint.smoothing * joint.smoothing).sqrt()
            } else {
                crate::sym::Scalar::sign(qd[j])
            },
        );
        put(joint.reflected_parameter, qdd[j]);
        put(joint.piston_parameter, qdd[j]);
    }
    y
}

/// splitmix64: a small deterministic generator for the sampled states and excitations.
pub struct SplitMix(u64);

impl SplitMix {
    pub fn new(seed: u64) -> SplitMix {
        SplitMix(seed)
    }

    /// Uniform in `[-1, 1)`.
    pub fn symmetric(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// The order in which columns are offered to the base: body by body, each
/// `Ixx Ixy Ixz Iyz Izz mx my mz Iyy m`, then the drive parameters.
fn preferred_order(m: &Model) -> Vec<usize> {
    const WITHIN_BODY: [usize; 10] = [4, 5, 7, 8, 9, 1, 2, 3, 6, 0];
    let bodies = 10 * m.dof();
    (0..m.dof())
        .flat_map(|b| WITHIN_BODY.iter().map(move |k| 10 * b + k))
        .chain(bodies..m.parameters.len())
        .collect()
}

/// Deterministic states for the stacked regressor: angles over a full turn, prismatic
/// positions within half a metre, rates and accelerations within one unit.
fn sample_states(m: &Model, count: usize) -> Vec<[Vec<f64>; 3]> {
    let mut rng = SplitMix::new(0x9E37_79B9_7F4A_7C15);
    let mut next = move || rng.symmetric();
    (0..count)
        .map(|_| {
            let q = (m.independent.iter())
                .map(|&i| match m.joints[i].kind {
                    super::prepare::Kind::Revolute => std::f64::consts::PI * next(),
                    super::prepare::Kind::Prismatic => 0.5 * next(),
                })
                .collect();
            let qd = (0..m.coordinates()).map(|_| next()).collect();
            let qdd = (0..m.coordinates()).map(|_| next()).collect();
            [q, qd, qdd]
        })
        .collect()
}

/// The base parameters of `m` (see the module's documentation).
pub fn base(m: &Model) -> Base {
    let n = m.parameters.len();
    let dof = m.coordinates().max(1);
    let states = (3 * n).div_ceil(dof) + 4;
    // The stack, column by column.
    let mut stack: Vec<Vec<f64>> = vec![Vec::with_capacity(states * dof); n];
    for [q, qd, qdd] in sample_states(m, states) {
        for row in regressor_numeric(m, &q, &qd, &qdd) {
            for (k, y) in row.into_iter().enumerate() {
                stack[k].push(y);
            }
        }
    }
    let largest = stack.iter().map(|c| norm(c)).fold(0.0, f64::max);
    let mut basis: Vec<Vec<f64>> = Vec::new();
    let mut columns = Vec::new();
    for k in preferred_order(m) {
        let length = norm(&stack[k]);
        if length <= RANK_TOLERANCE * largest {
            continue;
        }
        let mut r: Vec<f64> = stack[k].iter().map(|y| y / length).collect();
        // Twice is enough (Kahan's "twice is enough" for Gram-Schmidt).
        for _ in 0..2 {
            for b in &basis {
                let d = dot(b, &r);
                r.iter_mut().zip(b).for_each(|(x, y)| *x -= d * y);
            }
        }
        let rest = norm(&r);
        if rest > RANK_TOLERANCE {
            r.iter_mut().for_each(|x| *x /= rest);
            basis.push(r);
            columns.push(k);
        }
    }
    let kept: Vec<&[f64]> = columns.iter().map(|&k| stack[k].as_slice()).collect();
    let solver = LeastSquares::new(&kept);
    let mut combinations: Vec<Vec<(usize, f64)>> =
        columns.iter().map(|&k| vec![(k, 1.0)]).collect();
    for k in (0..n).filter(|k| !columns.contains(k)) {
        let beta = solver.solve(&stack[k]);
        for (b, c) in beta.into_iter().enumerate() {
            if c.abs() > COEFFICIENT_ZERO {
                combinations[b].push((k, c));
            }
        }
    }
    let values = combinations
        .iter()
        .map(|terms| terms.iter().map(|&(k, c)| c * m.parameters[k].value).sum())
        .collect();
    let names = combinations
        .iter()
        .map(|terms| combination_name(m, terms))
        .collect();
    Base {
        columns,
        combinations,
        values,
        names,
    }
}

/// `a.Ixx - a.Iyy + 0.09 b.m`.
fn combination_name(m: &Model, terms: &[(usize, f64)]) -> String {
    let mut name = m.parameters[terms[0].0].name.clone();
    for &(k, c) in &terms[1..] {
        let sign = if c < 0.0 { '-' } else { '+' };
        let c = c.abs();
        let scale = if (c - 1.0).abs() < 1e-9 {
            String::new()
        } else if (1e-3..1e4).contains(&c) {
            let fixed = format!("{c:.6}");
            format!("{} ", fixed.trim_end_matches('0').trim_end_matches('.'))
        } else {
            format!("{c:.4e} ")
        };
        name.push_str(&format!(" {sign} {scale}{}", m.parameters[k].name));
    }
    name
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// Least squares `min |A x - b|` by Householder QR of the (full column rank) `A`, given by
/// columns.
struct LeastSquares {
    /// The Householder vectors, one per column, each over rows `k..`.
    reflectors: Vec<Vec<f64>>,
    /// R, upper triangular, by columns.
    r: Vec<Vec<f64>>,
}

impl LeastSquares {
    fn new(columns: &[&[f64]]) -> LeastSquares {
        let mut a: Vec<Vec<f64>> = columns.iter().map(|c| c.to_vec()).collect();
        let mut reflectors = Vec::with_capacity(a.len());
        for k in 0..a.len() {
            let x = &a[k][k..];
            let alpha = -norm(x).copysign(x[0]);
            let mut v = x.to_vec();
            v[0] -= alpha;
            let vn = norm(&v);
            if vn > 0.0 {
                v.iter_mut().for_each(|e| *e /= vn);
            }
            for col in a.iter_mut().skip(k) {
                reflect(&v, &mut col[k..]);
            }
            reflectors.push(v);
        }
        LeastSquares { reflectors, r: a }
    }

    fn solve(&self, b: &[f64]) -> Vec<f64> {
        let mut y = b.to_vec();
        for (k, v) in self.reflectors.iter().enumerate() {
            reflect(v, &mut y[k..]);
        }
        let n = self.r.len();
        let mut x = vec![0.0; n];
        for i in (0..n).rev() {
            let s: f64 = (i + 1..n).map(|j| self.r[j][i] * x[j]).sum();
            x[i] = (y[i] - s) / self.r[i][i];
        }
        x
    }
}

/// `x -= 2 v (v . x)` for a unit `v`.
fn reflect(v: &[f64], x: &mut [f64]) {
    let d = 2.0 * dot(v, x);
    x.iter_mut().zip(v).for_each(|(e, vi)| *e -= d * vi);
}

/// The standard parameters of the description, as `prepare` lists them.
pub fn standard(m: &Model) -> Vec<f64> {
    m.parameters.iter().map(|p| p.value).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sym::Numeric;

    fn model(text: &str) -> Model {
        let robot = crate::load::load_str(std::path::Path::new("test.toml"), text)
            .expect("valid")
            .system
            .robot()
            .expect("a robot")
            .clone();
        Model::new(&robot)
    }

    const ARM: &str = r#"
        [robot]
        name = "arm"
        [[link]]
        name = "base"
        [[joint]]
        name = "a"
        type = "revolute"
        parent = "base"
        child = "l1"
        axis = [0, 0, 1]
        [joint.actuator]
        gear_ratio = 50
        rotor_inertia = 1e-5
        viscous = 0.2
        coulomb = 0.3
        [[joint]]
        name = "b"
        type = "revolute"
        parent = "l1"
        child = "l2"
        origin = { xyz = [0.1, 0.0, 0.3] }
        axis = [0, 1, 0]
        [[link]]
        name = "l1"
        mass = 2.0
        com = [0.01, 0.02, 0.1]
        inertia = { ixx = 0.02, iyy = 0.025, izz = 0.015, ixy = 0.001 }
        [[link]]
        name = "l2"
        mass = 1.5
        com = [0.2, 0.0, 0.01]
        inertia = { ixx = 0.01, iyy = 0.02, izz = 0.02 }
    "#;

    #[test]
    fn the_standard_parameters_reproduce_inverse_dynamics() {
        let m = model(ARM);
        let (q, qd, qdd) = ([0.3, -0.7], [0.5, -1.1], [0.2, 0.9]);
        let plain = super::super::inverse_dynamics(&Numeric, &m, &q, &qd, &qdd);
        let by_parameters = inverse_dynamics_with(&m, &standard(&m), &q, &qd, &qdd);
        let y = regressor_numeric(&m, &q, &qd, &qdd);
        for i in 0..2 {
            let linear: f64 = dot(&y[i], &standard(&m));
            assert!((plain[i] - by_parameters[i]).abs() < 1e-12 * plain[i].abs().max(1.0));
            assert!((plain[i] - linear).abs() < 1e-12 * plain[i].abs().max(1.0));
        }
        let direct = regressor(&m, &q, &qd, &qdd);
        for (a, b) in direct.iter().flatten().zip(y.iter().flatten()) {
            assert!((a - b).abs() < 1e-12 * b.abs().max(1.0), "{a} {b}");
        }
        let names: Vec<&str> = m.parameters.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names.len(), 23);
        assert_eq!(&names[20..], ["a.fv", "a.fc", "a.Ia"]);
    }

    #[test]
    fn base_parameters_reproduce_the_torques() {
        let m = model(ARM);
        let base = base(&m);
        // Joint 1 vertical: body 1 gives Izz only (with the rotor's Ia regrouped onto it);
        // body 2 seven; fv and fc of joint a.
        assert_eq!(base.columns.len(), 1 + 7 + 2, "{:?}", base.names);
        for [q, qd, qdd] in sample_states(&m, 5) {
            let y = regressor_numeric(&m, &q, &qd, &qdd);
            let tau = super::super::inverse_dynamics(&Numeric, &m, &q, &qd, &qdd);
            for i in 0..2 {
                let by_base: f64 = base
                    .columns
                    .iter()
                    .zip(&base.values)
                    .map(|(&k, v)| y[i][k] * v)
                    .sum();
                assert!((tau[i] - by_base).abs() < 1e-10 * tau[i].abs().max(1.0));
            }
        }
    }
}
