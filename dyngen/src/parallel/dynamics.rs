//! Platform-coordinate dynamics, traced: every body's velocity Jacobian is the graph's own
//! derivative of its pose by each coordinate, and time derivatives are forward-mode along
//! `x -> xd` (and `xd -> xdd`). From those, in the Newton-Euler form of Lagrange's equations:
//!
//! - `M = sum Jv^T m Jv + Jw^T I Jw` (plus `n^2 I_r` rotors along the actuation Jacobian),
//! - `C = sum Jv^T m dJv/dt + Jw^T (I dJw/dt + [w]x I Jw)`, so that `dM/dt = C + C^T`,
//! - the load `F_ext = Jp^T F + Jw_p^T N`,
//! - `G` and the generalised forces `M xdd + C xd + G - F_ext + J^T f_friction` by virtual
//!   work: every body's d'Alembert force and moment (its accelerations from two forward
//!   passes along the motion) and every actuator's friction seed one reverse sweep of the
//!   graph, so neither J nor M is formed for them.

// Index loops mirror the matrix formulas (M_ij, C_ij, tau_k) they compute.
#![allow(clippy::needless_range_loop)]

use super::kinematics::{self, Attitude, Check, Configuration};
use super::model::Mechanism;
use crate::geom::{
    Mat3, Vec3, add, cross, dot, lit3, mat_mul, mat_vec, rotate_tensor, scale, sub, transpose,
};
use crate::sym::{Context, Input, Scalar, Sym, Tracer};

/// How a body's inertia acts on its angular velocity.
#[derive(Clone, Copy)]
enum Rotational<'t> {
    /// World-frame tensor about the COM.
    Tensor(Mat3<Sym<'t>>),
    /// An axisymmetric rod without spin: `I_t` times the identity on `w`, which is
    /// perpendicular to the rod.
    Transverse(f64),
}

/// A body's orientation as graph nodes.
#[derive(Clone, Copy)]
enum Orientation<'t> {
    Frame(Mat3<Sym<'t>>),
    /// The direction of a spinless rod.
    Axis(Vec3<Sym<'t>>),
}

struct Body<'t> {
    mass: f64,
    orientation: Orientation<'t>,
    /// Velocity Jacobian of the COM: one column per coordinate.
    jv: Vec<Vec3<Sym<'t>>>,
    /// Angular velocity Jacobian.
    jw: Vec<Vec3<Sym<'t>>>,
    com: Vec3<Sym<'t>>,
    inertia: Rotational<'t>,
}

/// The smallest pivot of `M` or `J^T J`, relative to its diagonal entry, that a solve accepts.
pub const PIVOT_MARGIN: f64 = 1e-10;

/// The smallest first pivot (a diagonal entry itself): positive in f32 as well.
pub const FIRST_PIVOT_MIN: f64 = 1e-30;

/// Everything the dynamics functions are built from, at one symbolic pose.
pub struct Terms<'t> {
    bodies: Vec<Body<'t>>,
    /// `(n^2 I_r, row of the actuation Jacobian, actuator position)` per actuator with a
    /// rotor.
    rotors: Vec<(f64, Vec<Sym<'t>>, Sym<'t>)>,
    /// `(viscous, coulomb, actuator position)` per actuator with friction.
    friction: Vec<(f64, f64, Sym<'t>)>,
    /// The actuation Jacobian, one row per actuator.
    pub jacobian: Vec<Vec<Sym<'t>>>,
    pub actuators: Vec<Sym<'t>>,
    pub leg_joints: Vec<Sym<'t>>,
    /// The platform's origin and its three Euler angles (the dependent ones included), and
    /// its rotation.
    pub platform_pose: Vec<Sym<'t>>,
    platform_rotation: Mat3<Sym<'t>>,
    /// Generalised load `F_ext` and the load's potential.
    load: Vec<Sym<'t>>,
    load_potential: Sym<'t>,
    /// Virtual-work seeds of the load: `-F` on its point, `-1/2 [N]x R` on the platform's
    /// rotation (see [`Terms::generalized_forces`]).
    load_seeds: Vec<(Sym<'t>, Sym<'t>)>,
    gravity: Vec3,
    pub checks: Vec<Check<Sym<'t>>>,
}

fn vee<'t>(w: Mat3<Sym<'t>>) -> Vec3<Sym<'t>> {
    [w[2][1], w[0][2], w[1][0]]
}

/// Column `k` of the partial derivatives of `values` by coordinate `k`.
fn partials<'t>(t: &'t Tracer, values: &[Sym<'t>], n: usize) -> Vec<Vec<Sym<'t>>> {
    let one = (&t).lit(1.0);
    (0..n)
        .map(|k| {
            let k = u16::try_from(k).expect("coordinates are few");
            t.derivative_along(values, |i| (i == Input::Q(k)).then_some(one))
        })
        .collect()
}

fn partials3<'t>(t: &'t Tracer, v: Vec3<Sym<'t>>, n: usize) -> Vec<Vec3<Sym<'t>>> {
    partials(t, &v, n)
        .into_iter()
        .map(|c| [c[0], c[1], c[2]])
        .collect()
}

/// Angular velocity Jacobian of a rotation: column k is `vee(dR/dx_k R^T)`.
fn rotation_jacobian<'t>(t: &'t Tracer, r: Mat3<Sym<'t>>, n: usize) -> Vec<Vec3<Sym<'t>>> {
    let flat: Vec<Sym<'t>> = r.iter().flatten().copied().collect();
    let rt = transpose(r);
    partials(t, &flat, n)
        .into_iter()
        .map(|d| {
            let dr: Mat3<Sym<'t>> = std::array::from_fn(|i| std::array::from_fn(|j| d[3 * i + j]));
            vee(mat_mul(dr, rt))
        })
        .collect()
}

/// The time derivative along `x -> xd`, and `xd -> xdd` when `xdd` is given.
fn rate<'t>(
    t: &'t Tracer,
    values: &[Sym<'t>],
    xd: &[Sym<'t>],
    xdd: Option<&[Sym<'t>]>,
) -> Vec<Sym<'t>> {
    t.derivative_along(values, |i| match i {
        Input::Q(k) => Some(xd[k as usize]),
        Input::Qd(k) => xdd.map(|a| a[k as usize]),
        _ => None,
    })
}

fn rate3<'t>(
    t: &'t Tracer,
    v: Vec3<Sym<'t>>,
    xd: &[Sym<'t>],
    xdd: Option<&[Sym<'t>]>,
) -> Vec3<Sym<'t>> {
    let r = rate(t, &v, xd, xdd);
    [r[0], r[1], r[2]]
}

fn combine<'t>(t: &'t Tracer, columns: &[Vec3<Sym<'t>>], weights: &[Sym<'t>]) -> Vec3<Sym<'t>> {
    let zero = (&t).lit(0.0);
    columns
        .iter()
        .zip(weights)
        .fold([zero; 3], |acc, (c, &w)| add(acc, scale(*c, w)))
}

impl<'t> Terms<'t> {
    pub fn new(t: &'t Tracer, mech: &Mechanism, x: &[Sym<'t>]) -> Terms<'t> {
        let cx = &t;
        let n = mech.dof();
        let Configuration {
            position,
            angles,
            rotation,
            legs,
            checks,
        } = kinematics::configuration(cx, mech, x);
        let mut bodies = Vec::new();
        let mut rigid = |mass: f64,
                         origin: Vec3<Sym<'t>>,
                         r: Mat3<Sym<'t>>,
                         inertia: &crate::model::Inertia| {
            let com = add(origin, mat_vec(r, lit3(cx, inertia.com)));
            let local = inertia.inertia.map(|row| lit3(cx, row));
            bodies.push(Body {
                mass,
                orientation: Orientation::Frame(r),
                jv: partials3(t, com, n),
                jw: rotation_jacobian(t, r, n),
                com,
                inertia: Rotational::Tensor(rotate_tensor(r, local)),
            });
        };
        rigid(mech.platform.mass, position, rotation, &mech.platform);
        let mut rods = Vec::new();
        for (leg, pose) in mech.legs.iter().zip(&legs) {
            for (segment, inertia) in &leg.bodies {
                let s = pose.segments[*segment];
                match s.attitude {
                    Attitude::Frame(r) => rigid(inertia.mass, s.origin, r, inertia),
                    Attitude::Axis(u) => rods.push((s.origin, u, *inertia)),
                }
            }
        }
        for (origin, u, inertia) in rods {
            let com = add(origin, scale(u, cx.lit(inertia.com[2])));
            let du = partials3(t, u, n);
            bodies.push(Body {
                mass: inertia.mass,
                orientation: Orientation::Axis(u),
                jv: partials3(t, com, n),
                jw: du.iter().map(|d| cross(u, *d)).collect(),
                com,
                inertia: Rotational::Transverse(inertia.inertia[0][0]),
            });
        }
        let mut actuators = Vec::new();
        let mut inertias = Vec::new();
        let mut friction = Vec::new();
        for (leg, pose) in mech.legs.iter().zip(&legs) {
            for a in &leg.actuated {
                let q = pose.joints[a.joint];
                actuators.push(q);
                inertias.push(a.reflected_inertia);
                if a.viscous != 0.0 || a.coulomb != 0.0 {
                    friction.push((a.viscous, a.coulomb, q));
                }
            }
        }
        let by_coordinate = partials(t, &actuators, n);
        let jacobian: Vec<Vec<Sym<'t>>> = (0..actuators.len())
            .map(|a| by_coordinate.iter().map(|col| col[a]).collect())
            .collect();
        let rotors = inertias
            .iter()
            .zip(&jacobian)
            .zip(&actuators)
            .filter(|((b, _), _)| **b > 0.0)
            .map(|((b, row), q)| (*b, row.clone(), *q))
            .collect();
        let zero = cx.lit(0.0);
        let (load, load_potential, load_seeds) = match &mech.load {
            None => (vec![zero; n], zero, Vec::new()),
            Some(w) => {
                let point = add(position, mat_vec(rotation, lit3(cx, w.point)));
                let jp = partials3(t, point, n);
                let jw = rotation_jacobian(t, rotation, n);
                let (f, m) = (lit3(cx, w.force), lit3(cx, w.moment));
                let q = (0..n).map(|k| dot(f, jp[k]) + dot(m, jw[k])).collect();
                let mut seeds: Vec<(Sym<'t>, Sym<'t>)> =
                    (0..3).map(|i| (point[i], -f[i])).collect();
                seeds.extend(moment_seeds(t, m, rotation, -0.5));
                (q, -dot(f, point), seeds)
            }
        };
        Terms {
            bodies,
            rotors,
            friction,
            jacobian,
            actuators,
            leg_joints: legs.iter().flat_map(|l| l.joints.clone()).collect(),
            platform_pose: position.into_iter().chain(angles).collect(),
            platform_rotation: rotation,
            load,
            load_potential,
            load_seeds,
            gravity: mech.gravity,
            checks,
        }
    }

    fn dof(&self) -> usize {
        self.load.len()
    }

    /// The platform origin's velocity and the platform's angular velocity, base axes, along
    /// `x -> xd`.
    pub fn platform_velocity(&self, t: &'t Tracer, xd: &[Sym<'t>]) -> Vec<Sym<'t>> {
        let origin = [
            self.platform_pose[0],
            self.platform_pose[1],
            self.platform_pose[2],
        ];
        let v = rate3(t, origin, xd, None);
        let w = angular_velocity(t, self.platform_rotation, xd);
        v.into_iter().chain(w).collect()
    }

    pub fn mass_matrix(&self, t: &'t Tracer) -> Vec<Vec<Sym<'t>>> {
        let cx = &t;
        let n = self.dof();
        let mut m = vec![vec![cx.lit(0.0); n]; n];
        for b in &self.bodies {
            for i in 0..n {
                for j in i..n {
                    let lin = cx.lit(b.mass) * dot(b.jv[i], b.jv[j]);
                    let rot = match b.inertia {
                        Rotational::Tensor(iw) => dot(b.jw[i], mat_vec(iw, b.jw[j])),
                        Rotational::Transverse(it) => cx.lit(it) * dot(b.jw[i], b.jw[j]),
                    };
                    m[i][j] = m[i][j] + lin + rot;
                }
            }
        }
        for (b, row, _) in &self.rotors {
            for i in 0..n {
                for j in i..n {
                    m[i][j] = m[i][j] + cx.lit(*b) * row[i] * row[j];
                }
            }
        }
        for i in 0..n {
            for j in 0..i {
                m[i][j] = m[j][i];
            }
        }
        m
    }

    pub fn coriolis_matrix(&self, t: &'t Tracer, xd: &[Sym<'t>]) -> Vec<Vec<Sym<'t>>> {
        let cx = &t;
        let n = self.dof();
        let mut c = vec![vec![cx.lit(0.0); n]; n];
        for b in &self.bodies {
            let jv_dot: Vec<Vec3<Sym<'t>>> =
                b.jv.iter().map(|col| rate3(t, *col, xd, None)).collect();
            let jw_dot: Vec<Vec3<Sym<'t>>> =
                b.jw.iter().map(|col| rate3(t, *col, xd, None)).collect();
            let w = combine(t, &b.jw, xd);
            for j in 0..n {
                let rot = match b.inertia {
                    Rotational::Tensor(iw) => {
                        add(mat_vec(iw, jw_dot[j]), cross(w, mat_vec(iw, b.jw[j])))
                    }
                    Rotational::Transverse(it) => scale(jw_dot[j], cx.lit(it)),
                };
                for i in 0..n {
                    c[i][j] =
                        c[i][j] + cx.lit(b.mass) * dot(b.jv[i], jv_dot[j]) + dot(b.jw[i], rot);
                }
            }
        }
        for (b, row, _) in &self.rotors {
            let row_dot = rate(t, row, xd, None);
            for i in 0..n {
                for j in 0..n {
                    c[i][j] = c[i][j] + cx.lit(*b) * row[i] * row_dot[j];
                }
            }
        }
        c
    }

    /// `G = dV/dx` of gravity, by one reverse sweep.
    pub fn gravity(&self, t: &'t Tracer) -> Vec<Sym<'t>> {
        let cx = &t;
        let mut seeds = Vec::new();
        for b in &self.bodies {
            for i in 0..3 {
                seeds.push((b.com[i], cx.lit(-b.mass * self.gravity[i])));
            }
        }
        t.gradient(&seeds, self.dof())
    }

    pub fn external_force(&self) -> Vec<Sym<'t>> {
        self.load.clone()
    }

    /// `M xdd + C xd + G - F_ext + J^T f_friction`; `xdd = None` for zero accelerations. By
    /// virtual work: each body's d'Alembert force `m (a - g)` and moment `I alpha + w x I w`
    /// (accelerations from two forward passes along the motion) seed one reverse sweep, so
    /// `J^T F` is never formed. A moment `N` on a rotation `R` is the seed `1/2 [N]x R` on its
    /// entries, since `N . w_k = 1/2 sum_ij ([N]x R)_ij dR_ij/dx_k`; on a spinless rod `u` it
    /// is `N x u`. An actuator's friction seeds its joint value, whose gradient is its row of J.
    pub fn generalized_forces(
        &self,
        t: &'t Tracer,
        xd: &[Sym<'t>],
        xdd: Option<&[Sym<'t>]>,
    ) -> Vec<Sym<'t>> {
        let cx = &t;
        let g = lit3(cx, self.gravity);
        let mut seeds = self.load_seeds.clone();
        for b in &self.bodies {
            let v = rate3(t, b.com, xd, None);
            let a = rate3(t, v, xd, xdd);
            let force = scale(sub(a, g), cx.lit(b.mass));
            seeds.extend((0..3).map(|i| (b.com[i], force[i])));
            match (b.orientation, b.inertia) {
                (Orientation::Frame(r), Rotational::Tensor(iw)) => {
                    let w = angular_velocity(t, r, xd);
                    let alpha = rate3(t, w, xd, xdd);
                    let moment = add(mat_vec(iw, alpha), cross(w, mat_vec(iw, w)));
                    seeds.extend(moment_seeds(t, moment, r, 0.5));
                }
                (Orientation::Axis(u), Rotational::Transverse(it)) => {
                    let du = rate3(t, u, xd, None);
                    let ddu = rate3(t, du, xd, xdd);
                    let moment = scale(cross(u, ddu), cx.lit(it));
                    let seed = cross(moment, u);
                    seeds.extend((0..3).map(|i| (u[i], seed[i])));
                }
                _ => unreachable!("frames carry tensors, rods transverse inertias"),
            }
        }
        for (b, _, q) in &self.rotors {
            let qd = rate(t, &[*q], xd, None)[0];
            let qdd = rate(t, &[qd], xd, xdd)[0];
            seeds.push((*q, cx.lit(*b) * qdd));
        }
        for (viscous, coulomb, q) in &self.friction {
            let qd = rate(t, &[*q], xd, None)[0];
            seeds.push((*q, cx.lit(*viscous) * qd + cx.lit(*coulomb) * qd.sign()));
        }
        t.gradient(&seeds, self.dof())
    }

    /// `1/2 xd^T M xd`, from each body's velocities (one forward pass along `xd`).
    pub fn kinetic_energy(&self, t: &'t Tracer, xd: &[Sym<'t>]) -> Sym<'t> {
        let cx = &t;
        let mut e = cx.lit(0.0);
        for b in &self.bodies {
            let v = rate3(t, b.com, xd, None);
            let rot = match (b.orientation, b.inertia) {
                (Orientation::Frame(r), Rotational::Tensor(iw)) => {
                    let w = angular_velocity(t, r, xd);
                    dot(w, mat_vec(iw, w))
                }
                (Orientation::Axis(u), Rotational::Transverse(it)) => {
                    let du = rate3(t, u, xd, None);
                    cx.lit(it) * dot(du, du)
                }
                _ => unreachable!("frames carry tensors, rods transverse inertias"),
            };
            e = e + cx.lit(0.5) * (cx.lit(b.mass) * dot(v, v) + rot);
        }
        for (b, _, q) in &self.rotors {
            let speed = rate(t, &[*q], xd, None)[0];
            e = e + cx.lit(0.5 * b) * speed * speed;
        }
        e
    }

    /// Gravity's potential plus the load force's (`-F . p`).
    pub fn potential_energy(&self, t: &'t Tracer) -> Sym<'t> {
        let cx = &t;
        let g = lit3(cx, self.gravity);
        self.bodies.iter().fold(self.load_potential, |acc, b| {
            acc - cx.lit(b.mass) * dot(g, b.com)
        })
    }
}

/// `w = vee(R' R^T)` along `x -> xd`.
fn angular_velocity<'t>(t: &'t Tracer, r: Mat3<Sym<'t>>, xd: &[Sym<'t>]) -> Vec3<Sym<'t>> {
    let flat: Vec<Sym<'t>> = r.iter().flatten().copied().collect();
    let d = rate(t, &flat, xd, None);
    let dr: Mat3<Sym<'t>> = std::array::from_fn(|i| std::array::from_fn(|j| d[3 * i + j]));
    vee(mat_mul(dr, transpose(r)))
}

/// The virtual-work seeds of a moment `m` acting through rotation `r`: `k [m]x R` on the
/// entries of `R` (`k = 1/2`, or `-1/2` for a load that is subtracted).
fn moment_seeds<'t>(
    t: &'t Tracer,
    m: Vec3<Sym<'t>>,
    r: Mat3<Sym<'t>>,
    k: f64,
) -> Vec<(Sym<'t>, Sym<'t>)> {
    let cx = &t;
    let zero = cx.lit(0.0);
    let skew = [
        [zero, -m[2], m[1]],
        [m[2], zero, -m[0]],
        [-m[1], m[0], zero],
    ];
    let w = mat_mul(skew, r);
    let k = cx.lit(k);
    (0..9)
        .map(|e| (r[e / 3][e % 3], k * w[e / 3][e % 3]))
        .collect()
}

/// Solves `A z = b` for symmetric positive definite `A` by a dense `L D L^T` factorisation;
/// each pivot is returned for a guard with its smallest accepted value: the first as it is
/// (positive), the others relative to their diagonal entry.
pub fn ldl_solve<'t>(
    t: &'t Tracer,
    a: &[Vec<Sym<'t>>],
    b: &[Sym<'t>],
) -> (Vec<Sym<'t>>, Vec<(Sym<'t>, f64)>) {
    let cx = &t;
    let n = b.len();
    let mut l = vec![vec![cx.lit(0.0); n]; n];
    let mut d = vec![cx.lit(0.0); n];
    let mut pivots = Vec::new();
    for j in 0..n {
        let mut djj = a[j][j];
        for k in 0..j {
            djj = djj - l[j][k] * l[j][k] * d[k];
        }
        d[j] = djj;
        pivots.push(if j == 0 {
            (djj, FIRST_PIVOT_MIN)
        } else {
            (djj / a[j][j], PIVOT_MARGIN)
        });
        for i in j + 1..n {
            let mut s = a[i][j];
            for k in 0..j {
                s = s - l[i][k] * l[j][k] * d[k];
            }
            l[i][j] = s / djj;
        }
    }
    let mut y = b.to_vec();
    for i in 0..n {
        for k in 0..i {
            y[i] = y[i] - l[i][k] * y[k];
        }
    }
    for i in 0..n {
        y[i] = y[i] / d[i];
    }
    for i in (0..n).rev() {
        for k in i + 1..n {
            y[i] = y[i] - l[k][i] * y[k];
        }
    }
    (y, pivots)
}

/// `J^T f` for the actuation Jacobian `J`.
pub fn transpose_times<'t>(
    t: &'t Tracer,
    j: &[Vec<Sym<'t>>],
    f: &[Sym<'t>],
    n: usize,
) -> Vec<Sym<'t>> {
    let cx = &t;
    (0..n)
        .map(|k| {
            j.iter()
                .zip(f)
                .fold(cx.lit(0.0), |acc, (row, &fa)| acc + row[k] * fa)
        })
        .collect()
}

/// The minimum-norm actuator forces with `J^T f = tau`: `f = J (J^T J)^-1 tau` (exact when
/// there are as many actuators as coordinates), and the pivots of `J^T J` for a guard.
pub fn actuator_forces<'t>(
    t: &'t Tracer,
    j: &[Vec<Sym<'t>>],
    tau: &[Sym<'t>],
) -> (Vec<Sym<'t>>, Vec<(Sym<'t>, f64)>) {
    let cx = &t;
    let n = tau.len();
    let normal: Vec<Vec<Sym<'t>>> = (0..n)
        .map(|a| {
            (0..n)
                .map(|b| j.iter().fold(cx.lit(0.0), |acc, row| acc + row[a] * row[b]))
                .collect()
        })
        .collect();
    let (z, pivots) = ldl_solve(t, &normal, tau);
    let f = j
        .iter()
        .map(|row| {
            row.iter()
                .zip(&z)
                .fold(cx.lit(0.0), |acc, (&r, &zk)| acc + r * zk)
        })
        .collect();
    (f, pivots)
}
