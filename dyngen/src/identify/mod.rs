//! Identification of the base parameters from measured joint torques (`dyngen identify`):
//! weighted least squares on the base regressor, as Gautier's method.
//!
//! The data are one sample per row: `t`, and for each joint `q[J]`, `tau[J]`, and optionally
//! `qd[J]`, `qdd[J]` (the columns `dyngen analyze` writes). Without rates they are derived:
//! positions and torques through the same zero-phase low-pass filter (a second-order
//! Butterworth run forwards and backwards), then central differences. The estimate:
//!
//! 1. one pass over the samples accumulates, per joint `j`, `G_j = sum y_j y_j^T`,
//!    `c_j = sum y_j tau_j` and `sum tau_j^2` (`y_j` row `j` of the base regressor, from the
//!    direct recursion [`crate::algo::parameters::regressor`]);
//! 2. ordinary least squares on `sum G_j` gives each joint's residual variance
//!    `sigma_j^2 = RSS_j / (N - NBASE / DOF)`;
//! 3. weighted least squares with weights `1 / sigma_j^2`: `A = sum G_j / sigma_j^2`,
//!    `beta = A^-1 sum c_j / sigma_j^2`, standard deviations `sqrt(diag A^-1)`, condition
//!    number `sqrt(lambda_max / lambda_min)` of `A` (that of the weighted stacked regressor).

mod data;
mod excite;

pub use data::{DEFAULT_CUTOFF, Data, column_name, low_pass, read_csv};
pub use excite::{Excitation, excite, trajectory_toml};

use crate::algo::parameters::{Base, regressor};
use crate::algo::prepare::Model;
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use std::fmt;

/// The condition number beyond which the excitation is called rank-deficient.
pub const MAX_CONDITION: f64 = 1e10;

#[derive(Debug, Clone, PartialEq)]
pub enum IdentifyError {
    /// A problem in a data file, at a line (1-based; 0 for the whole file) and column.
    Data {
        path: String,
        line: usize,
        column: usize,
        message: String,
        hint: String,
    },
    /// Fewer equations than the estimate needs.
    TooFewSamples {
        samples: usize,
        needed: usize,
        base: usize,
    },
    /// The motion leaves directions of the base parameters unseen.
    Unexcited {
        condition: f64,
        /// The least-seen directions: base parameter names with their weights.
        directions: Vec<Vec<(String, f64)>>,
    },
}

impl fmt::Display for IdentifyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IdentifyError::Data {
                path,
                line,
                column,
                message,
                hint,
            } => {
                match (line, column) {
                    (0, _) => write!(f, "{path}: error: {message}")?,
                    (l, 0) => write!(f, "{path}:{l}: error: {message}")?,
                    (l, c) => write!(f, "{path}:{l}:{c}: error: {message}")?,
                }
                write!(f, "\n  = help: {hint}")
            }
            IdentifyError::TooFewSamples {
                samples,
                needed,
                base,
            } => write!(
                f,
                "error: {samples} samples are too few to identify {base} base parameters with their standard deviations: at least {needed} are needed (more, and a richer motion, give smaller deviations)"
            ),
            IdentifyError::Unexcited {
                condition,
                directions,
            } => {
                write!(
                    f,
                    "error: the motion does not excite every base parameter (condition number {condition:.3e}, above {MAX_CONDITION:e}); unidentifiable directions:"
                )?;
                for d in directions {
                    let terms: Vec<String> = d
                        .iter()
                        .map(|(name, w)| format!("{w:+.3} [{name}]"))
                        .collect();
                    write!(f, "\n  {}", terms.join(" "))?;
                }
                write!(
                    f,
                    "\n  = help: move every joint, with changing speeds (`dyngen excite` writes such a trajectory)"
                )
            }
        }
    }
}

impl std::error::Error for IdentifyError {}

/// The base regressor at one sample (rows the joints).
fn base_rows(model: &Model, base: &Base, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<Vec<f64>> {
    regressor(model, q, qd, qdd)
        .into_iter()
        .map(|row| base.columns.iter().map(|&k| row[k]).collect())
        .collect()
}

/// What the samples give per joint: `G_j`, `c_j`, `sum tau_j^2`.
struct Sums {
    gram: Vec<DMatrix<f64>>,
    cross: Vec<DVector<f64>>,
    squares: Vec<f64>,
}

fn sums(model: &Model, base: &Base, data: &Data) -> Sums {
    let (dof, nb) = (model.dof(), base.columns.len());
    let mut s = Sums {
        gram: vec![DMatrix::zeros(nb, nb); dof],
        cross: vec![DVector::zeros(nb); dof],
        squares: vec![0.0; dof],
    };
    for i in 0..data.len() {
        let y = base_rows(model, base, &data.q[i], &data.qd[i], &data.qdd[i]);
        for (j, row) in y.iter().enumerate() {
            let tau = data.tau[i][j];
            let g = &mut s.gram[j];
            for a in 0..nb {
                let ya = row[a];
                if ya == 0.0 {
                    continue;
                }
                for b in a..nb {
                    g[(a, b)] += ya * row[b];
                }
                s.cross[j][a] += ya * tau;
            }
            s.squares[j] += tau * tau;
        }
    }
    for g in &mut s.gram {
        g.fill_lower_triangle_with_upper_triangle();
    }
    s
}

/// The identified base parameters.
#[derive(Debug, Clone)]
pub struct Estimate {
    pub names: Vec<String>,
    pub values: Vec<f64>,
    pub std: Vec<f64>,
    pub condition_number: f64,
    /// Each joint's residual RMS on the data, in the robot's joint order.
    pub train_rms: Vec<f64>,
    /// Each joint's residual standard deviation used as its weight (`1 / sigma^2`).
    pub sigma: Vec<f64>,
    pub samples: usize,
}

/// Weighted least squares on the base regressor (see the module's documentation).
pub fn identify(model: &Model, data: &Data) -> Result<Estimate, IdentifyError> {
    let base = model.base();
    let (dof, nb, n) = (model.dof(), base.columns.len(), data.len());
    let needed = (2 * nb)
        .div_ceil(dof.max(1))
        .max(nb.div_ceil(dof.max(1)) + 2);
    if n < needed {
        return Err(IdentifyError::TooFewSamples {
            samples: n,
            needed,
            base: nb,
        });
    }
    let s = sums(model, base, data);
    let total: DMatrix<f64> = s.gram.iter().sum();
    let directions = |a: &DMatrix<f64>| -> (f64, Vec<Vec<(String, f64)>>) {
        let eig = SymmetricEigen::new(a.clone());
        let largest = eig.eigenvalues.max();
        let condition = (largest / eig.eigenvalues.min().max(0.0)).sqrt();
        let weak: Vec<Vec<(String, f64)>> = (0..nb)
            .filter(|&k| eig.eigenvalues[k] * MAX_CONDITION * MAX_CONDITION < largest)
            .map(|k| {
                let v = eig.eigenvectors.column(k);
                let mut terms: Vec<(String, f64)> = (0..nb)
                    .filter(|&b| v[b].abs() > 0.05)
                    .map(|b| (base.names[b].clone(), v[b]))
                    .collect();
                terms.sort_by(|x, y| y.1.abs().total_cmp(&x.1.abs()));
                terms
            })
            .collect();
        (condition, weak)
    };
    let solve = |a: &DMatrix<f64>,
                 b: &DVector<f64>|
     -> Result<(DVector<f64>, DMatrix<f64>), IdentifyError> {
        let (condition, weak) = directions(a);
        if condition.is_nan() || condition > MAX_CONDITION {
            return Err(IdentifyError::Unexcited {
                condition,
                directions: weak,
            });
        }
        let inverse =
            a.clone()
                .cholesky()
                .map(|c| c.inverse())
                .ok_or(IdentifyError::Unexcited {
                    condition,
                    directions: weak,
                })?;
        Ok((&inverse * b, inverse))
    };
    let c_total: DVector<f64> = s.cross.iter().sum();
    let (ols, _) = solve(&total, &c_total)?;
    let rss = |beta: &DVector<f64>, j: usize| {
        (s.squares[j] - 2.0 * beta.dot(&s.cross[j]) + (beta.transpose() * &s.gram[j] * beta)[0])
            .max(0.0)
    };
    let freedom = (n as f64 - nb as f64 / dof as f64).max(1.0);
    let sigma: Vec<f64> = (0..dof)
        .map(|j| {
            let floor = 1e-12 * (s.squares[j] / n as f64) + 1e-300;
            (rss(&ols, j) / freedom).max(floor).sqrt()
        })
        .collect();
    let a: DMatrix<f64> = (0..dof).map(|j| &s.gram[j] / (sigma[j] * sigma[j])).sum();
    let b: DVector<f64> = (0..dof).map(|j| &s.cross[j] / (sigma[j] * sigma[j])).sum();
    let (beta, covariance) = solve(&a, &b)?;
    let (condition_number, _) = directions(&a);
    Ok(Estimate {
        names: base.names.clone(),
        values: beta.iter().copied().collect(),
        std: (0..nb)
            .map(|k| covariance[(k, k)].max(0.0).sqrt())
            .collect(),
        condition_number,
        // A second pass: the sums' residual formula cancels to round-off on exact data.
        train_rms: rms(model, beta.as_slice(), data),
        sigma,
        samples: n,
    })
}

/// Each joint's torque RMS error of the model with base parameters `values` on `data`.
pub fn rms(model: &Model, values: &[f64], data: &Data) -> Vec<f64> {
    let base = model.base();
    let mut squares = vec![0.0; model.dof()];
    for i in 0..data.len() {
        let y = base_rows(model, base, &data.q[i], &data.qd[i], &data.qdd[i]);
        for (j, row) in y.iter().enumerate() {
            let predicted: f64 = row.iter().zip(values).map(|(a, b)| a * b).sum();
            squares[j] += (predicted - data.tau[i][j]).powi(2);
        }
    }
    squares
        .iter()
        .map(|s| (s / data.len().max(1) as f64).sqrt())
        .collect()
}

/// Standard parameters that give the identified base parameters: the least change from the
/// description's (`P = P0 + K^T (K K^T)^-1 (beta - K P0)`, `K` the base combinations), and
/// what makes them physically inconsistent, if anything (a consistent set may exist even
/// when this one is not: the check is of this set only).
#[derive(Debug, Clone)]
pub struct Standard {
    pub values: Vec<f64>,
    pub problems: Vec<String>,
}

pub fn standard_parameters(model: &Model, base_values: &[f64]) -> Standard {
    let base = model.base();
    let (nb, np) = (base.columns.len(), model.parameters.len());
    let mut k = DMatrix::zeros(nb, np);
    for (b, terms) in base.combinations.iter().enumerate() {
        for &(p, c) in terms {
            k[(b, p)] = c;
        }
    }
    let p0 = DVector::from_iterator(np, model.parameters.iter().map(|p| p.value));
    let beta = DVector::from_column_slice(base_values);
    let kkt = &k * k.transpose();
    let correction = kkt
        .cholesky()
        .map(|c| k.transpose() * c.solve(&(&beta - &k * &p0)))
        .unwrap_or_else(|| DVector::zeros(np));
    let values: Vec<f64> = (p0 + correction).iter().copied().collect();
    let problems = physical_problems(model, &values);
    Standard { values, problems }
}

/// What is physically wrong with standard parameters `p`: a negative mass, an inertia
/// about the centre of mass not positive semi-definite or breaking the triangle inequality,
/// a friction coefficient or rotor inertia below zero.
pub fn physical_problems(model: &Model, p: &[f64]) -> Vec<String> {
    let mut problems = Vec::new();
    for i in 0..model.dof() {
        let b = &p[10 * i..10 * i + 10];
        let name = model.parameters[10 * i].name.trim_end_matches(".m");
        let m = b[0];
        // As validation allows: a massless body (a joint's own inertia) with no first moment.
        let scale_h = b[1].abs() + b[2].abs() + b[3].abs();
        if m.is_nan() || m < 0.0 || (m == 0.0 && scale_h > 1e-12) {
            problems.push(format!(
                "{name}: mass {m} is negative, or zero with a first moment"
            ));
            continue;
        }
        let c = if m == 0.0 {
            [0.0; 3]
        } else {
            [b[1] / m, b[2] / m, b[3] / m]
        };
        let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
        let io = [[b[4], b[5], b[7]], [b[5], b[6], b[8]], [b[7], b[8], b[9]]];
        let ic: [[f64; 3]; 3] = std::array::from_fn(|x| {
            std::array::from_fn(|y| io[x][y] - m * (if x == y { cc } else { 0.0 } - c[x] * c[y]))
        });
        let mut e = crate::geom::symmetric_eigenvalues(ic);
        e.sort_by(f64::total_cmp);
        let scale = e[2].abs().max(1e-12);
        if e[0] < -1e-9 * scale {
            problems.push(format!(
                "{name}: inertia about the centre of mass has a negative principal moment ({:.4e})",
                e[0]
            ));
        } else if e[0] + e[1] < e[2] - 1e-9 * scale {
            problems.push(format!(
                "{name}: principal moments {:.4e}, {:.4e}, {:.4e} break the triangle inequality",
                e[0], e[1], e[2]
            ));
        }
    }
    for (k, parameter) in model.parameters.iter().enumerate().skip(10 * model.dof()) {
        let drive = [".fv", ".fc", ".Ia"]
            .iter()
            .any(|s| parameter.name.ends_with(s));
        if drive && p[k] < 0.0 {
            problems.push(format!("{}: {} is negative", parameter.name, p[k]));
        }
    }
    problems
}
