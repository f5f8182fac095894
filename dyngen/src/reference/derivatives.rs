//! First derivatives of the reference's dynamics, column by column in forward mode: each input
//! in turn carries derivative one ([`Dual::variable`]) through the plain `f64` code of the
//! parent module, and the outputs' `eps` parts are that column. Exact to rounding, independent
//! of the generator (which differentiates its own recursive graphs), and slow: one whole
//! evaluation per column.

use super::{Dual, SingularMassMatrix, forward_dynamics, inverse_dynamics, state_derivative};
use crate::model::Robot;
use nalgebra::{DMatrix, DVector};

fn duals(x: &[f64], seed: Option<usize>) -> Vec<Dual> {
    x.iter()
        .enumerate()
        .map(|(k, &re)| {
            if Some(k) == seed {
                Dual::variable(re)
            } else {
                Dual { re, eps: 0.0 }
            }
        })
        .collect()
}

/// The Jacobian of `f` by the inputs of group `group` (one of `inputs`), rows the outputs:
/// one dual evaluation per column.
fn jacobian<E>(
    inputs: &[&[f64]],
    group: usize,
    rows: usize,
    f: impl Fn(&[Vec<Dual>]) -> Result<DVector<Dual>, E>,
) -> Result<DMatrix<f64>, E> {
    let mut out = DMatrix::zeros(rows, inputs[group].len());
    for column in 0..inputs[group].len() {
        let seeded: Vec<Vec<Dual>> = inputs
            .iter()
            .enumerate()
            .map(|(g, x)| duals(x, (g == group).then_some(column)))
            .collect();
        for (row, y) in f(&seeded)?.iter().enumerate() {
            out[(row, column)] = y.eps;
        }
    }
    Ok(out)
}

/// `(d tau/d q, d tau/d qd)` of [`inverse_dynamics`]; `d tau/d qdd` is M.
pub fn inverse_dynamics_derivatives(
    robot: &Robot,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = robot.dof();
    let f =
        |x: &[Vec<Dual>]| Ok::<_, SingularMassMatrix>(inverse_dynamics(robot, &x[0], &x[1], &x[2]));
    let inputs = [q, qd, qdd];
    let by = |group| jacobian(&inputs, group, n, f).expect("inverse dynamics cannot fail");
    (by(0), by(1))
}

/// Three Jacobians of one function, in the order of its inputs.
pub type Jacobians3 = (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>);

/// `(d qdd/d q, d qdd/d qd, d qdd/d tau = M^-1)` of [`forward_dynamics`].
pub fn forward_dynamics_derivatives(
    robot: &Robot,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> Result<Jacobians3, SingularMassMatrix> {
    let n = robot.dof();
    let f = |x: &[Vec<Dual>]| forward_dynamics(robot, &x[0], &x[1], &x[2]);
    let inputs = [q, qd, tau];
    Ok((
        jacobian(&inputs, 0, n, f)?,
        jacobian(&inputs, 1, n, f)?,
        jacobian(&inputs, 2, n, f)?,
    ))
}

/// `(A, B) = (d f/d x, d f/d u)` of the state model [`state_derivative`] `x' = f(x, u)`.
pub fn state_jacobian(
    robot: &Robot,
    x: &[f64],
    u: &[f64],
) -> Result<(DMatrix<f64>, DMatrix<f64>), SingularMassMatrix> {
    let f = |v: &[Vec<Dual>]| state_derivative(robot, &v[0], &v[1]);
    let inputs = [x, u];
    Ok((
        jacobian(&inputs, 0, x.len(), f)?,
        jacobian(&inputs, 1, x.len(), f)?,
    ))
}
