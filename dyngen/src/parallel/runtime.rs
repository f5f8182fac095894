//! A mechanism's traced functions evaluated on `f64`, guards included: the CLI's analyses
//! and the tests use it without a compile step. It computes what the emitted code computes,
//! and refuses the poses the emitted code refuses, with the same [`PoseError`].

use super::{Mechanism, PoseError};
use crate::analysis::Dynamics;
use crate::generate::trace::{Traced, find};
use nalgebra::{DMatrix, DVector};

/// A mechanism's dynamics at run time.
pub struct Runtime {
    pub mechanism: Mechanism,
    traced: Vec<Traced>,
}

impl Runtime {
    pub fn new(mechanism: &Mechanism) -> Runtime {
        Runtime {
            mechanism: mechanism.clone(),
            traced: super::generate::trace_all(mechanism, &super::generate::row_names()),
        }
    }

    /// Every function of the generated module, traced.
    pub fn traced(&self) -> &[Traced] {
        &self.traced
    }

    /// Function `name` of the generated module at pose `x`, rates `xd` and third argument
    /// `third` (`xdd` or `f`), each passed only when the function takes it.
    pub fn call(
        &self,
        name: &str,
        x: &[f64],
        xd: &[f64],
        third: &[f64],
    ) -> Result<Vec<f64>, PoseError> {
        let t = find(&self.traced, name);
        t.call(&[x, xd, third][..t.args.len()])
    }

    /// `D = J (J^T J)^-1` at `x`, or the pose's error: the generated `actuator_forces`
    /// decides (its guards, pivot margin included), so the analyses refuse exactly the poses
    /// the generated code refuses.
    pub fn force_map(&self, x: &[f64]) -> Result<DMatrix<f64>, PoseError> {
        let n = x.len();
        let zero = vec![0.0; n];
        self.call("actuator_forces", x, &zero, &zero)?;
        let j = self.call("actuation_jacobian", x, &zero, &zero)?;
        let j = DMatrix::from_row_slice(j.len() / n, n, &j);
        let normal = j.transpose() * &j;
        let inv = normal
            .cholesky()
            .ok_or(PoseError::ActuationSingular)?
            .inverse();
        Ok(j * inv)
    }

    /// The least-norm actuator forces for generalised forces `tau` at `x`.
    pub fn actuator_forces(&self, x: &[f64], tau: &[f64]) -> Result<Vec<f64>, PoseError> {
        let d = self.force_map(x)?;
        Ok((d * DVector::from_column_slice(tau)).as_slice().to_vec())
    }
}

/// Platform-coordinate dynamics for the analyses: `tau` is the generalised force
/// `J^T f`. Outside the workspace the results are NaN, which the analyses report.
impl Dynamics for Runtime {
    fn dof(&self) -> usize {
        self.mechanism.dof()
    }

    fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]) {
        match self.call("inverse_dynamics", q, qd, qdd) {
            Ok(v) => tau.copy_from_slice(&v),
            Err(_) => tau.fill(f64::NAN),
        }
    }

    /// Through the generated `forward_dynamics` (its guards included) with the least-norm
    /// actuator forces `f = D tau`, for which `J^T f = tau`.
    fn forward_dynamics(&self, q: &[f64], qd: &[f64], tau: &[f64], qdd: &mut [f64]) {
        let f = self
            .actuator_forces(q, tau)
            .and_then(|f| self.call("forward_dynamics", q, qd, &f));
        match f {
            Ok(a) => qdd.copy_from_slice(&a),
            Err(_) => qdd.fill(f64::NAN),
        }
    }
}
