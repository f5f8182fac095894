//! Mimic joints in the reference: the robot with every mimic a coordinate of its own
//! ([`Robot::uncoupled`]), whose quantities the constant coupling matrix `G` maps to the
//! independent coordinates, written as matrices: `q_full = G q + c` (a floating base's seven
//! configuration entries passed through), `v_full = G v`, `tau = G^T tau_full`,
//! `M = G^T M_full G`, `C = G^T C_full G` (`G` being constant), `J = J_full G`, and forward
//! dynamics by a Cholesky solve of that `M`.

use super::{SingularMassMatrix, cholesky_solve};
use crate::model::Robot;
use nalgebra::{DMatrix, DVector};

/// A robot with mimic joints, as its uncoupled robot and the coupling.
#[derive(Debug, Clone)]
pub struct Coupled {
    /// Every mimic joint a coordinate of its own.
    pub robot: Robot,
    /// `d v_full / d v`, rows the uncoupled robot's rates.
    g: DMatrix<f64>,
    /// The uncoupled robot's joint positions at `q = 0` (the offsets).
    offset: Vec<f64>,
    floating: bool,
}

impl Coupled {
    pub fn new(robot: &Robot) -> Coupled {
        let floating = robot.floating().is_some();
        let base = if floating { 6 } else { 0 };
        let coupling = robot.coupling();
        let mut g = DMatrix::zeros(base + robot.dof(), base + robot.coordinates());
        for k in 0..base {
            g[(k, k)] = 1.0;
        }
        for (i, &(c, k, _)) in coupling.iter().enumerate() {
            g[(base + i, base + c)] = k;
        }
        Coupled {
            robot: robot.uncoupled(),
            g,
            offset: coupling.iter().map(|&(_, _, c)| c).collect(),
            floating,
        }
    }

    /// The uncoupled robot's configuration from the coordinates' `q`.
    pub fn positions(&self, q: &[f64]) -> Vec<f64> {
        let lead = if self.floating { 7 } else { 0 };
        let base = if self.floating { 6 } else { 0 };
        let joints = &self
            .g
            .view((base, base), (self.robot.dof(), self.g.ncols() - base));
        let moved = joints * DVector::from_column_slice(&q[lead..]);
        (q[..lead].iter().copied())
            .chain(moved.iter().zip(&self.offset).map(|(x, c)| x + c))
            .collect()
    }

    /// The uncoupled robot's rates (or accelerations) from the coordinates'.
    pub fn rates(&self, v: &[f64]) -> Vec<f64> {
        (&self.g * DVector::from_column_slice(v))
            .as_slice()
            .to_vec()
    }

    /// `G^T f`.
    pub fn forces(&self, f: &DVector<f64>) -> DVector<f64> {
        self.g.transpose() * f
    }

    /// `G^T H G`.
    pub fn square(&self, h: &DMatrix<f64>) -> DMatrix<f64> {
        self.g.transpose() * h * &self.g
    }

    /// `X G`, for a matrix whose columns are the uncoupled robot's rates.
    pub fn columns(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        x * &self.g
    }

    pub fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64> {
        let q = self.positions(q);
        self.square(&match self.floating {
            true => super::floating::mass_matrix(&self.robot, &q),
            false => super::mass_matrix(&self.robot, &q),
        })
    }

    pub fn coriolis_matrix(&self, q: &[f64], v: &[f64]) -> DMatrix<f64> {
        let (q, v) = (self.positions(q), self.rates(v));
        self.square(&match self.floating {
            true => super::floating::coriolis_matrix(&self.robot, &q, &v),
            false => super::coriolis_matrix(&self.robot, &q, &v),
        })
    }

    pub fn gravity(&self, q: &[f64]) -> DVector<f64> {
        let q = self.positions(q);
        self.forces(&match self.floating {
            true => super::floating::gravity(&self.robot, &q),
            false => super::gravity(&self.robot, &q),
        })
    }

    pub fn inverse_dynamics(&self, q: &[f64], v: &[f64], a: &[f64]) -> DVector<f64> {
        let (q, v, a) = (self.positions(q), self.rates(v), self.rates(a));
        self.forces(&match self.floating {
            true => super::floating::inverse_dynamics(&self.robot, &q, &v, &a),
            false => super::inverse_dynamics(&self.robot, &q, &v, &a),
        })
    }

    /// `a = (G^T M G)^-1 (tau - G^T b)`, `b` the uncoupled robot's inverse dynamics at zero
    /// acceleration.
    pub fn forward_dynamics(
        &self,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
    ) -> Result<DVector<f64>, SingularMassMatrix> {
        let bias = self.inverse_dynamics(q, v, &vec![0.0; v.len()]);
        let rhs = DVector::from_column_slice(tau) - bias;
        cholesky_solve(&self.mass_matrix(q), &rhs)
    }

    pub fn kinetic_energy(&self, q: &[f64], v: &[f64]) -> f64 {
        let (q, v) = (self.positions(q), self.rates(v));
        match self.floating {
            true => super::floating::kinetic_energy(&self.robot, &q, &v),
            false => super::kinetic_energy(&self.robot, &q, &v),
        }
    }

    pub fn potential_energy(&self, q: &[f64]) -> f64 {
        let q = self.positions(q);
        match self.floating {
            true => super::floating::potential_energy(&self.robot, &q),
            false => super::potential_energy(&self.robot, &q),
        }
    }

    /// The derivatives of inverse dynamics, `(G^T D_q G, G^T D_qd G)` of the uncoupled
    /// robot's at the mapped state (a fixed base).
    pub fn inverse_dynamics_derivatives(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
    ) -> (DMatrix<f64>, DMatrix<f64>) {
        let (q, qd, qdd) = (self.positions(q), self.rates(qd), self.rates(qdd));
        let (dq, dqd) = super::inverse_dynamics_derivatives(&self.robot, &q, &qd, &qdd);
        (self.square(&dq), self.square(&dqd))
    }

    /// The derivatives of forward dynamics (a fixed base): from `tau = ID(q, qd, FD)`,
    /// `d qdd / d x = -M^-1 d ID / d x` at `qdd = FD(q, qd, tau)`, and `M^-1`.
    pub fn forward_dynamics_derivatives(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
    ) -> Result<super::derivatives::Jacobians3, SingularMassMatrix> {
        let qdd = self.forward_dynamics(q, qd, tau)?;
        let (dq, dqd) = self.inverse_dynamics_derivatives(q, qd, qdd.as_slice());
        let inverse = self
            .mass_matrix(q)
            .try_inverse()
            .ok_or(SingularMassMatrix)?;
        Ok((-(&inverse * dq), -(&inverse * dqd), inverse))
    }
}
