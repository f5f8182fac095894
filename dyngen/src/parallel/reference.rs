//! The parallel reference path, independent of the closed forms and of the symbolic engine:
//! each leg is a serial chain of its real joints (revolute, prismatic) whose loop closure
//! `tip(theta) = platform point` is solved by Newton's method, starting from the home pose
//! (found by a grid search on the leg's assembly branch) and continued to the asked pose.
//! Time derivatives come from second-order jets (value, rate, acceleration) pushed through
//! the chain and the pose expressions; joint rates and accelerations from the closure's
//! Jacobian (least squares, exact for a closed loop). The dynamics are d'Alembert's principle,
//! body by body: `tau_k = sum (m (a - g)) . dc/dxd_k + (I alpha + w x I w) . dw/dxd_k`, which
//! equals Lagrange's equations for these bodies, plus each actuator's rotor and friction
//! force times its rate's `dq_a/dxd_k`.

use super::model::{Leg, LegKind, Mechanism};
use crate::geom::{Mat3, Vec3, add, lit3, mat_mul, mat_vec, scale};
use crate::sym::{Context, Numeric, Scalar};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Value, first and second time derivative along `x(t) = x + xd t + xdd t^2 / 2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jet {
    pub v: f64,
    pub d: f64,
    pub dd: f64,
}

impl Jet {
    pub fn new(v: f64, d: f64, dd: f64) -> Jet {
        Jet { v, d, dd }
    }
    fn constant(v: f64) -> Jet {
        Jet::new(v, 0.0, 0.0)
    }
}

impl Add for Jet {
    type Output = Jet;
    fn add(self, o: Jet) -> Jet {
        Jet::new(self.v + o.v, self.d + o.d, self.dd + o.dd)
    }
}
impl Sub for Jet {
    type Output = Jet;
    fn sub(self, o: Jet) -> Jet {
        Jet::new(self.v - o.v, self.d - o.d, self.dd - o.dd)
    }
}
impl Mul for Jet {
    type Output = Jet;
    fn mul(self, o: Jet) -> Jet {
        Jet::new(
            self.v * o.v,
            self.d * o.v + self.v * o.d,
            self.dd * o.v + 2.0 * self.d * o.d + self.v * o.dd,
        )
    }
}
impl Div for Jet {
    type Output = Jet;
    fn div(self, o: Jet) -> Jet {
        let q = self.v / o.v;
        let qd = (self.d - q * o.d) / o.v;
        let qdd = (self.dd - 2.0 * qd * o.d - q * o.dd) / o.v;
        Jet::new(q, qd, qdd)
    }
}
impl Neg for Jet {
    type Output = Jet;
    fn neg(self) -> Jet {
        Jet::new(-self.v, -self.d, -self.dd)
    }
}

impl Scalar for Jet {
    fn sin(self) -> Jet {
        let (s, c) = self.v.sin_cos();
        Jet::new(s, c * self.d, c * self.dd - s * self.d * self.d)
    }
    fn cos(self) -> Jet {
        let (s, c) = self.v.sin_cos();
        Jet::new(c, -s * self.d, -s * self.dd - c * self.d * self.d)
    }
    fn sqrt(self) -> Jet {
        let r = self.v.sqrt();
        let rd = self.d / (2.0 * r);
        Jet::new(r, rd, (self.dd - 2.0 * rd * rd) / (2.0 * r))
    }
    fn sign(self) -> Jet {
        Jet::constant(self.v.sign())
    }
    fn atan2(self, x: Jet) -> Jet {
        let y = self;
        let den = x.v * x.v + y.v * y.v;
        let num = x.v * y.d - y.v * x.d;
        let rate = num / den;
        let num_d = x.v * y.dd - y.v * x.dd;
        let den_d = 2.0 * (x.v * x.d + y.v * y.d);
        Jet::new(y.v.atan2(x.v), rate, (num_d - rate * den_d) / den)
    }
}

struct Jets;
impl Context for Jets {
    type S = Jet;
    fn lit(&self, value: f64) -> Jet {
        Jet::constant(value)
    }
}

fn mconst(m: &Matrix3<f64>) -> Mat3<Jet> {
    std::array::from_fn(|i| std::array::from_fn(|j| Jet::constant(m[(i, j)])))
}
/// Rotation by `angle` about the unit `axis` (Rodrigues).
fn rodrigues(axis: &Vector3<f64>, angle: Jet) -> Mat3<Jet> {
    let (s, c) = (angle.sin(), angle.cos());
    let k = axis;
    let one = Jet::constant(1.0);
    std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let kk = Jet::constant(k[i] * k[j]);
            let eye = Jet::constant(if i == j { 1.0 } else { 0.0 });
            let skew = match (i, j) {
                (0, 1) => -k[2],
                (0, 2) => k[1],
                (1, 0) => k[2],
                (1, 2) => -k[0],
                (2, 0) => -k[1],
                (2, 1) => k[0],
                _ => 0.0,
            };
            c * eye + s * Jet::constant(skew) + (one - c) * kk
        })
    })
}

fn value(v: Vec3<Jet>) -> Vector3<f64> {
    Vector3::new(v[0].v, v[1].v, v[2].v)
}
fn rate(v: Vec3<Jet>) -> Vector3<f64> {
    Vector3::new(v[0].d, v[1].d, v[2].d)
}
fn accel(v: Vec3<Jet>) -> Vector3<f64> {
    Vector3::new(v[0].dd, v[1].dd, v[2].dd)
}
fn mat(m: &Mat3<Jet>, f: impl Fn(Jet) -> f64) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| f(m[i][j]))
}

/// A segment's pose as jets: origin and rotation (columns are its axes).
struct SegmentJet {
    origin: Vec3<Jet>,
    rotation: Mat3<Jet>,
}

/// How one leg's chain is laid out in the base frame.
struct Chain {
    kind: LegKind,
    base: Vector3<f64>,
    /// Frame of the first joint(s): for the universal joint, columns first axis, second
    /// axis, neutral direction.
    frame: Matrix3<f64>,
    axis: Vector3<f64>,
    crank: f64,
    link: f64,
}

impl Chain {
    fn new(leg: &Leg, home_direction: Vector3<f64>) -> Chain {
        let axis = Vector3::from(leg.axis);
        let neutral = Vector3::from(leg.neutral);
        let columns =
            |x: Vector3<f64>, z: Vector3<f64>| Matrix3::from_columns(&[x, z.cross(&x), z]);
        let frame = match leg.kind {
            LegKind::Ups => columns(axis, neutral),
            LegKind::Sps => {
                let z = home_direction;
                let helper = if z.x.abs() < 0.9 {
                    Vector3::x()
                } else {
                    Vector3::y()
                };
                columns(helper.cross(&z).normalize(), z)
            }
            LegKind::Rrs | LegKind::Rus => columns(axis, neutral),
            LegKind::Pus => columns(neutral.cross(&axis), neutral),
        };
        Chain {
            kind: leg.kind,
            base: Vector3::from(leg.base),
            frame,
            axis,
            crank: leg.crank,
            link: leg.link,
        }
    }

    fn unknowns(&self) -> usize {
        match self.kind {
            LegKind::Rrs => 2,
            _ => 3,
        }
    }

    /// Forward kinematics of the chain: the two segments and the tip.
    fn forward(&self, q: &[Jet]) -> ([SegmentJet; 2], Vec3<Jet>) {
        let base = lit3(&Jets, self.base.into());
        let f = mconst(&self.frame);
        let ex = Vector3::x();
        let ey = Vector3::y();
        let ez = lit3(&Jets, [0.0, 0.0, 1.0]);
        match self.kind {
            LegKind::Ups | LegKind::Sps => {
                let r = mat_mul(mat_mul(f, rodrigues(&ex, q[0])), rodrigues(&ey, q[1]));
                let tip = add(base, scale(mat_vec(r, ez), q[2]));
                let seg = |o| SegmentJet {
                    origin: o,
                    rotation: r,
                };
                ([seg(base), seg(tip)], tip)
            }
            LegKind::Rrs | LegKind::Rus => {
                // In the crank frame (x = axis, z = neutral) the crank turns about x by +q,
                // which takes the neutral towards axis x neutral.
                let crank = mat_mul(f, rodrigues(&ex, q[0]));
                let elbow = add(base, scale(mat_vec(crank, ez), Jet::constant(self.crank)));
                let link = if self.kind == LegKind::Rrs {
                    mat_mul(crank, rodrigues(&ex, q[1]))
                } else {
                    mat_mul(mat_mul(crank, rodrigues(&ex, q[1])), rodrigues(&ey, q[2]))
                };
                let tip = add(elbow, scale(mat_vec(link, ez), Jet::constant(self.link)));
                (
                    [
                        SegmentJet {
                            origin: base,
                            rotation: crank,
                        },
                        SegmentJet {
                            origin: elbow,
                            rotation: link,
                        },
                    ],
                    tip,
                )
            }
            LegKind::Pus => {
                let slider = add(base, scale(lit3(&Jets, self.axis.into()), q[0]));
                let link = mat_mul(mat_mul(f, rodrigues(&ex, q[1])), rodrigues(&ey, q[2]));
                let tip = add(slider, scale(mat_vec(link, ez), Jet::constant(self.link)));
                (
                    [
                        SegmentJet {
                            origin: slider,
                            rotation: f,
                        },
                        SegmentJet {
                            origin: slider,
                            rotation: link,
                        },
                    ],
                    tip,
                )
            }
        }
    }

    fn tip(&self, q: &[f64]) -> Vector3<f64> {
        let jets: Vec<Jet> = q.iter().map(|&x| Jet::constant(x)).collect();
        value(self.forward(&jets).1)
    }

    /// d tip / d q, column by column (a unit rate on one joint).
    fn jacobian(&self, q: &[f64]) -> DMatrix<f64> {
        let n = self.unknowns();
        let mut j = DMatrix::zeros(3, n);
        for k in 0..n {
            let jets: Vec<Jet> = (0..n)
                .map(|i| Jet::new(q[i], f64::from(u8::from(i == k)), 0.0))
                .collect();
            j.set_column(k, &rate(self.forward(&jets).1));
        }
        j
    }

    /// Newton's method on `tip(q) = target` (Gauss-Newton for the RRS leg's 2 unknowns).
    fn close(&self, q: &mut [f64], target: &Vector3<f64>) -> bool {
        for _ in 0..60 {
            let residual = target - self.tip(q);
            if residual.norm() < 1e-14 * (1.0 + target.norm()) {
                return true;
            }
            let j = self.jacobian(q);
            let Some(step) = j
                .clone()
                .svd(true, true)
                .solve(&DVector::from_column_slice(residual.as_slice()), 1e-12)
                .ok()
            else {
                return false;
            };
            for (x, s) in q.iter_mut().zip(step.iter()) {
                *x += s;
            }
        }
        (target - self.tip(q)).norm() < 1e-11 * (1.0 + target.norm())
    }

    /// Joint rates and accelerations that keep the tip on its jet.
    fn follow(&self, q: &[f64], tip: &[Vector3<f64>; 2]) -> Vec<Jet> {
        let n = self.unknowns();
        let svd = self.jacobian(q).svd(true, true);
        let solve = |b: &Vector3<f64>| {
            svd.solve(&DVector::from_column_slice(b.as_slice()), 1e-12)
                .expect("svd was computed with u and v")
        };
        let qd = solve(&tip[0]);
        let partial: Vec<Jet> = (0..n).map(|i| Jet::new(q[i], qd[i], 0.0)).collect();
        let bias = accel(self.forward(&partial).1);
        let qdd = solve(&(tip[1] - bias));
        (0..n).map(|i| Jet::new(q[i], qd[i], qdd[i])).collect()
    }

    /// True when `q` is on the described branch (RRS, RUS, PUS) or, for the others, always.
    fn on_branch(&self, q: &[f64], branch: f64) -> bool {
        let jets: Vec<Jet> = q.iter().map(|&x| Jet::constant(x)).collect();
        let (segments, tip) = self.forward(&jets);
        let tip = value(tip);
        match self.kind {
            LegKind::Rrs | LegKind::Rus => {
                let elbow = value(segments[1].origin);
                let side = (elbow - self.base)
                    .cross(&(tip - self.base))
                    .dot(&self.axis);
                side * branch < 0.0
            }
            LegKind::Pus => (tip - value(segments[0].origin)).dot(&self.axis) * branch > 0.0,
            _ => true,
        }
    }

    /// The leg's joint values as the generated code reports them.
    fn reported(&self, q: &[f64]) -> Vec<f64> {
        let wrap = |a: f64| {
            let w = (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
                - std::f64::consts::PI;
            if w <= -std::f64::consts::PI {
                w + 2.0 * std::f64::consts::PI
            } else {
                w
            }
        };
        match self.kind {
            LegKind::Ups => vec![wrap(q[0]), wrap(q[1]), q[2]],
            LegKind::Sps => vec![q[2]],
            LegKind::Rrs => vec![wrap(q[0]), wrap(q[0] + q[1])],
            LegKind::Rus => vec![wrap(q[0]), wrap(q[1]), wrap(q[2])],
            LegKind::Pus => vec![q[0], wrap(q[1]), wrap(q[2])],
        }
    }
}

/// Why the reference has no answer at a pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReferenceError {
    /// The loop of this leg did not close, or its range is exceeded.
    Unreachable(usize),
}

/// The numerical reference for one mechanism.
pub struct Reference {
    mech: Mechanism,
    chains: Vec<Chain>,
    home: Vec<Vec<f64>>,
}

/// Every quantity the tests compare, at one state.
#[derive(Debug, Clone)]
pub struct State {
    pub leg_joints: Vec<f64>,
    pub actuators: Vec<f64>,
    /// One row per actuator.
    pub jacobian: DMatrix<f64>,
    /// `M xdd + C xd + G - F_ext + J^T f_friction`.
    pub generalized: DVector<f64>,
    pub kinetic: f64,
    pub potential: f64,
    /// The platform's origin and Euler angles, then its origin's velocity and its angular
    /// velocity (base axes, from the rotation's rate: `[w] = R' R^T`).
    pub platform_pose: Vec<f64>,
    pub platform_velocity: Vec<f64>,
}

/// The platform pose jets (position, rotation) at `x` moving with `xd`, `xdd`.
fn platform_jets(mech: &Mechanism, x: &[f64], xd: &[f64], xdd: &[f64]) -> (Vec3<Jet>, Mat3<Jet>) {
    let vars: Vec<Jet> = (0..x.len())
        .map(|i| Jet::new(x[i], xd[i], xdd[i]))
        .collect();
    let position = std::array::from_fn(|i| mech.position[i].eval(&Jets, &vars));
    let axes = [Vector3::x(), Vector3::y(), Vector3::z()];
    let mut r = mconst(&Matrix3::identity());
    for k in 0..3 {
        r = mat_mul(
            r,
            rodrigues(&axes[mech.euler[k]], mech.angles[k].eval(&Jets, &vars)),
        );
    }
    (position, r)
}

/// Angular velocity and acceleration of a rotation jet: `[w] = R' R^T`, `[a] = R'' R^T + R' R'^T`.
fn angular(r: &Mat3<Jet>) -> (Vector3<f64>, Vector3<f64>) {
    let (r0, r1, r2) = (mat(r, |j| j.v), mat(r, |j| j.d), mat(r, |j| j.dd));
    let w = r1 * r0.transpose();
    let a = r2 * r0.transpose() + r1 * r1.transpose();
    let vee = |m: Matrix3<f64>| Vector3::new(m[(2, 1)], m[(0, 2)], m[(1, 0)]);
    (vee(w), vee(a))
}

impl Reference {
    /// Closes every leg at the home pose, on its branch.
    pub fn new(mech: &Mechanism) -> Result<Reference, ReferenceError> {
        let zeros = vec![0.0; mech.dof()];
        let (p, r) = platform_jets(mech, &mech.home, &zeros, &zeros);
        let (p, r) = (value(p), mat(&r, |j| j.v));
        let mut chains = Vec::new();
        let mut home = Vec::new();
        for (i, leg) in mech.legs.iter().enumerate() {
            let tip = p + r * Vector3::from(leg.platform);
            let chain = Chain::new(leg, (tip - Vector3::from(leg.base)).normalize());
            let q = seed(&chain, leg, &tip).ok_or(ReferenceError::Unreachable(i))?;
            chains.push(chain);
            home.push(q);
        }
        Ok(Reference {
            mech: mech.clone(),
            chains,
            home,
        })
    }

    /// The closed legs at `x`, continued from home in small steps.
    fn close(&self, x: &[f64]) -> Result<Vec<Vec<f64>>, ReferenceError> {
        let zeros = vec![0.0; x.len()];
        let mut q = self.home.clone();
        const STEPS: usize = 16;
        for s in 1..=STEPS {
            let t = s as f64 / STEPS as f64;
            let xs: Vec<f64> = self
                .mech
                .home
                .iter()
                .zip(x)
                .map(|(h, x)| h + t * (x - h))
                .collect();
            let (p, r) = platform_jets(&self.mech, &xs, &zeros, &zeros);
            let (p, r) = (value(p), mat(&r, |j| j.v));
            for (i, (leg, chain)) in self.mech.legs.iter().zip(&self.chains).enumerate() {
                let tip = p + r * Vector3::from(leg.platform);
                if !chain.close(&mut q[i], &tip) {
                    return Err(ReferenceError::Unreachable(i));
                }
            }
        }
        for (i, (leg, chain)) in self.mech.legs.iter().zip(&self.chains).enumerate() {
            let reported = chain.reported(&q[i]);
            let ranged = match leg.kind {
                LegKind::Ups | LegKind::Sps => Some(*reported.last().expect("a length")),
                LegKind::Pus => Some(reported[0]),
                _ => None,
            };
            if let (Some(v), Some((lo, hi))) = (ranged, leg.range)
                && !(lo..=hi).contains(&v)
            {
                return Err(ReferenceError::Unreachable(i));
            }
            if !chain.on_branch(&q[i], leg.branch) {
                return Err(ReferenceError::Unreachable(i));
            }
        }
        Ok(q)
    }

    /// Everything at `(x, xd, xdd)`.
    pub fn state(&self, x: &[f64], xd: &[f64], xdd: &[f64]) -> Result<State, ReferenceError> {
        let q = self.close(x)?;
        let n = x.len();
        let zeros = vec![0.0; n];
        let motion = self.motion(&q, x, xd, xdd);
        let columns: Vec<Motion> = (0..n)
            .map(|k| {
                let e: Vec<f64> = (0..n).map(|i| f64::from(u8::from(i == k))).collect();
                self.motion(&q, x, &e, &zeros)
            })
            .collect();
        let g = Vector3::from(self.mech.gravity);
        let mut tau = DVector::zeros(n);
        let mut kinetic = 0.0;
        let mut potential = 0.0;
        for (b, body) in motion.bodies.iter().enumerate() {
            let force = body.mass * (body.acceleration - g);
            let iw = &body.inertia;
            let moment = iw * body.alpha + body.omega.cross(&(iw * body.omega));
            for (k, col) in columns.iter().enumerate() {
                tau[k] += force.dot(&col.bodies[b].velocity) + moment.dot(&col.bodies[b].omega);
            }
            kinetic += 0.5
                * (body.mass * body.velocity.norm_squared() + body.omega.dot(&(iw * body.omega)));
            potential -= body.mass * g.dot(&body.com);
        }
        let mut jacobian = DMatrix::zeros(motion.actuators.len(), n);
        let specs = self.mech.legs.iter().flat_map(|l| &l.actuated);
        for ((a, act), spec) in motion.actuators.iter().enumerate().zip(specs) {
            let friction = spec.viscous * act.d + spec.coulomb * act.d.sign();
            for (k, col) in columns.iter().enumerate() {
                jacobian[(a, k)] = col.actuators[a].d;
                tau[k] += (spec.reflected_inertia * act.dd + friction) * col.actuators[a].d;
            }
            kinetic += 0.5 * spec.reflected_inertia * act.d * act.d;
        }
        if let Some(w) = &self.mech.load {
            let f = Vector3::from(w.force);
            let m = Vector3::from(w.moment);
            for (k, col) in columns.iter().enumerate() {
                tau[k] -= f.dot(&col.load_velocity) + m.dot(&col.platform_omega);
            }
            potential -= f.dot(&motion.load_point);
        }
        let (p, r) = platform_jets(&self.mech, x, xd, xdd);
        let angles = self.mech.angles.iter().map(|a| a.eval(&Numeric, x));
        Ok(State {
            leg_joints: q
                .iter()
                .zip(&self.chains)
                .flat_map(|(q, c)| c.reported(q))
                .collect(),
            actuators: motion.actuators.iter().map(|a| a.v).collect(),
            jacobian,
            generalized: tau,
            kinetic,
            potential,
            platform_pose: value(p).iter().copied().chain(angles).collect(),
            platform_velocity: rate(p).iter().chain(&angular(&r).0).copied().collect(),
        })
    }

    fn motion(&self, q: &[Vec<f64>], x: &[f64], xd: &[f64], xdd: &[f64]) -> Motion {
        let mech = &self.mech;
        let (p, r) = platform_jets(mech, x, xd, xdd);
        let mut bodies = vec![rigid_body(
            &mech.platform,
            &SegmentJet {
                origin: p,
                rotation: r,
            },
        )];
        let mut actuators = Vec::new();
        for (i, (leg, chain)) in mech.legs.iter().zip(&self.chains).enumerate() {
            let tip = add(p, mat_vec(r, lit3(&Jets, leg.platform)));
            let joints = chain.follow(&q[i], &[rate(tip), accel(tip)]);
            let (segments, _) = chain.forward(&joints);
            for (s, inertia) in &leg.bodies {
                let seg = &segments[*s];
                bodies.push(if leg.kind.spinless() {
                    rod_body(inertia, seg)
                } else {
                    rigid_body(inertia, seg)
                });
            }
            for a in &leg.actuated {
                actuators.push(match (leg.kind, a.joint) {
                    (LegKind::Sps, _) => joints[2],
                    (LegKind::Rrs, 1) => joints[0] + joints[1],
                    (_, j) => joints[j],
                });
            }
        }
        let (load_point, load_velocity) = match &mech.load {
            Some(w) => {
                let point = add(p, mat_vec(r, lit3(&Jets, w.point)));
                (value(point), rate(point))
            }
            None => (Vector3::zeros(), Vector3::zeros()),
        };
        Motion {
            bodies,
            actuators,
            load_point,
            load_velocity,
            platform_omega: angular(&r).0,
        }
    }
}

/// Home-pose joint values on the leg's branch: the best points of a grid, polished by Newton.
fn seed(chain: &Chain, leg: &Leg, tip: &Vector3<f64>) -> Option<Vec<f64>> {
    let n = chain.unknowns();
    let reach = (tip - chain.base).norm();
    let axis_values = |k: usize| -> Vec<f64> {
        let prismatic = matches!(
            (chain.kind, k),
            (LegKind::Ups | LegKind::Sps, 2) | (LegKind::Pus, 0)
        );
        if prismatic {
            let (lo, hi) = leg
                .range
                .unwrap_or((-2.0 * reach - leg.link, 2.0 * reach + leg.link));
            (0..=24).map(|i| lo + (hi - lo) * i as f64 / 24.0).collect()
        } else {
            (0..24)
                .map(|i| -std::f64::consts::PI + 2.0 * std::f64::consts::PI * i as f64 / 24.0)
                .collect()
        }
    };
    let grids: Vec<Vec<f64>> = (0..n).map(axis_values).collect();
    let mut candidates: Vec<(f64, Vec<f64>)> = Vec::new();
    let mut index = vec![0usize; n];
    loop {
        let q: Vec<f64> = (0..n).map(|k| grids[k][index[k]]).collect();
        candidates.push(((tip - chain.tip(&q)).norm(), q));
        let mut k = 0;
        while k < n {
            index[k] += 1;
            if index[k] < grids[k].len() {
                break;
            }
            index[k] = 0;
            k += 1;
        }
        if k == n {
            break;
        }
    }
    candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (_, mut q) in candidates.into_iter().take(64) {
        if chain.close(&mut q, tip) && chain.on_branch(&q, leg.branch) {
            let cos2 = match chain.kind {
                LegKind::Rrs => 1.0,
                LegKind::Ups | LegKind::Sps => q[1].cos(),
                _ => q[2].cos(),
            };
            if cos2 > 0.0 {
                return Some(q);
            }
        }
    }
    None
}

struct BodyMotion {
    mass: f64,
    com: Vector3<f64>,
    velocity: Vector3<f64>,
    acceleration: Vector3<f64>,
    omega: Vector3<f64>,
    alpha: Vector3<f64>,
    /// World-frame inertia about the COM acting on `omega`.
    inertia: Matrix3<f64>,
}

struct Motion {
    bodies: Vec<BodyMotion>,
    actuators: Vec<Jet>,
    load_point: Vector3<f64>,
    load_velocity: Vector3<f64>,
    platform_omega: Vector3<f64>,
}

fn rigid_body(inertia: &crate::model::Inertia, seg: &SegmentJet) -> BodyMotion {
    let com = add(seg.origin, mat_vec(seg.rotation, lit3(&Jets, inertia.com)));
    let (omega, alpha) = angular(&seg.rotation);
    let r = mat(&seg.rotation, |j| j.v);
    let local = Matrix3::from_fn(|i, j| inertia.inertia[i][j]);
    BodyMotion {
        mass: inertia.mass,
        com: value(com),
        velocity: rate(com),
        acceleration: accel(com),
        omega,
        alpha,
        inertia: r * local * r.transpose(),
    }
}

/// An axisymmetric rod without spin: only the direction `u` of the segment's z axis counts,
/// `w = u x u'`, `alpha = u x u''`, and the inertia is transverse.
fn rod_body(inertia: &crate::model::Inertia, seg: &SegmentJet) -> BodyMotion {
    let u: Vec3<Jet> = std::array::from_fn(|i| seg.rotation[i][2]);
    let com = add(seg.origin, scale(u, Jet::constant(inertia.com[2])));
    let (u0, u1, u2) = (value(u), rate(u), accel(u));
    BodyMotion {
        mass: inertia.mass,
        com: value(com),
        velocity: rate(com),
        acceleration: accel(com),
        omega: u0.cross(&u1),
        alpha: u0.cross(&u2),
        inertia: Matrix3::identity() * inertia.inertia[0][0],
    }
}
