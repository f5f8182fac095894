//! Identification of the base parameters from measured joint torques (`dyngen identify`):
//! weighted least squares on the base regressor, as Gautier's method.
//!
//! The data are one sample per row: `t`, and for each joint `q[J]`, `tau[J]`, and optionally
//! `qd[J]`, `qdd[J]` (the columns `dyngen analyze` writes). Without rates they are derived:
//! positions and torques through the same zero-phase low-pass filter (a second-order
//! Butterworth run forwards and backwards), then central differences. The estimate:
//!
//! 1. one pass over the samples accumulates, per joint `j`, `G_j = sum y_j y_j^T`,
//!    `c_j = sum y_j tau_j` and `sum tau_j^2` (`y_j` row `j` of the base regressor, its base
//!    columns only, from the direct recursion
//!    [`crate::algo::parameters::regressor_columns`]), in blocks of samples, on eight
//!    ranges of them summed on separate threads;
//! 2. ordinary least squares on `sum G_j` gives each joint's residual variance
//!    `sigma_j^2 = RSS_j / (N - NBASE / DOF)`;
//! 3. weighted least squares with weights `1 / sigma_j^2`: `A = sum G_j / sigma_j^2`,
//!    `beta = A^-1 sum c_j / sigma_j^2`, standard deviations `sqrt(diag A^-1)`, condition
//!    number `sqrt(lambda_max / lambda_min)` of `A` (that of the weighted stacked regressor);
//!    each joint's residual RMS from the sums, or from a second pass on a near-exact fit.

mod data;
mod excite;

pub use data::{DEFAULT_CUTOFF, Data, column_name, low_pass, read_csv};
pub use excite::{Excitation, excite, trajectory_toml};

use crate::algo::parameters::{Base, regressor_columns};
use crate::algo::prepare::Model;
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use std::fmt;
use std::ops::Range;

/// The condition number beyond which the excitation is called rank-deficient. The condition
/// number is `sqrt(lambda_max / lambda_min)` of the Gram matrix `A`, whose eigenvalues are
/// resolved only to about `eps lambda_max` (`eps = 2.2e-16`) as the sums are formed: above
/// `1/sqrt(eps)`, about 6.7e7, `lambda_min` is round-off, and a motion that leaves a base
/// parameter unexcited (two arms moved by one law, whose accelerations are proportional)
/// comes out near 1e9 rather than infinite. At this bound the smallest eigenvalue is
/// 1e-14 of the largest, about 45 times the round-off.
pub const MAX_CONDITION: f64 = 1e7;

/// A residual sum of squares below this fraction of the torques' sum of squares is taken
/// again by a second pass over the samples: the sums' formula for it
/// (`sum tau^2 - 2 beta^T c + beta^T G beta`) loses digits as the fit nears exact (its error
/// is a few 1e-16 of `sum tau^2`, so the RMS from the sums is within about 1e-7 of itself
/// above this bound; only noise-free synthetic data fall below it).
pub const EXACT_FIT: f64 = 1e-9;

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

/// The base regressor at one sample, row-major (`dof` rows of `NBASE`).
fn base_rows(model: &Model, base: &Base, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
    regressor_columns(model, &base.columns, q, qd, qdd)
}

/// What the samples give per joint: `G_j`, `c_j`, `sum tau_j^2`.
struct Sums {
    gram: Vec<DMatrix<f64>>,
    cross: Vec<DVector<f64>>,
    squares: Vec<f64>,
}

/// Samples whose regressor rows are summed together, column by column.
const BLOCK: usize = 256;

fn sums(model: &Model, base: &Base, data: &Data) -> Sums {
    let parts = in_parts(data.len(), |range| part_sums(model, base, data, range));
    let mut total = parts.into_iter();
    let mut s = total.next().expect("PARTS > 0");
    for part in total {
        for j in 0..model.dof() {
            s.gram[j] += &part.gram[j];
            s.cross[j] += &part.cross[j];
            s.squares[j] += part.squares[j];
        }
    }
    s
}

/// The sums over the samples in `range`.
fn part_sums(model: &Model, base: &Base, data: &Data, range: Range<usize>) -> Sums {
    let (dof, nb) = (model.dof(), base.columns.len());
    let mut s = Sums {
        gram: vec![DMatrix::zeros(nb, nb); dof],
        cross: vec![DVector::zeros(nb); dof],
        squares: vec![0.0; dof],
    };
    // Per joint, a block of samples' rows stored column by column (each base column's
    // samples contiguous), so that the sums are dot products of contiguous runs.
    let mut block = vec![vec![0.0; BLOCK * nb]; dof];
    let mut torques = vec![[0.0; BLOCK]; dof];
    let mut filled = 0;
    let last = range.end;
    for i in range {
        let y = base_rows(model, base, &data.q[i], &data.qd[i], &data.qdd[i]);
        for j in 0..dof {
            for c in 0..nb {
                block[j][c * BLOCK + filled] = y[j * nb + c];
            }
            torques[j][filled] = data.tau[i][j];
        }
        filled += 1;
        if filled == BLOCK || i + 1 == last {
            for j in 0..dof {
                let column = |c: usize| &block[j][c * BLOCK..c * BLOCK + filled];
                let tau = &torques[j][..filled];
                let active: Vec<usize> = (0..nb)
                    .filter(|&c| column(c).iter().any(|&v| v != 0.0))
                    .collect();
                for (k, &a) in active.iter().enumerate() {
                    for &b in &active[k..] {
                        s.gram[j][(a, b)] += dot(column(a), column(b));
                    }
                    s.cross[j][a] += dot(column(a), tau);
                }
                s.squares[j] += dot(tau, tau);
            }
            filled = 0;
        }
    }
    for g in &mut s.gram {
        g.fill_lower_triangle_with_upper_triangle();
    }
    s
}

/// The parts the samples are cut into: each is summed on its own (on as many threads as
/// the machine has, up to this), and the parts are added in order, so that the result does
/// not depend on the number of cores.
const PARTS: usize = 8;

/// `work` on each of the `PARTS` consecutive ranges of `0..n`, in their order.
fn in_parts<R: Send>(n: usize, work: impl Fn(Range<usize>) -> R + Sync) -> Vec<R> {
    let ranges: Vec<Range<usize>> = (0..PARTS)
        .map(|p| p * n / PARTS..(p + 1) * n / PARTS)
        .collect();
    let threads = std::thread::available_parallelism()
        .map_or(1, |t| t.get())
        .min(PARTS);
    if threads == 1 {
        return ranges.into_iter().map(work).collect();
    }
    let mut results: Vec<Option<R>> = (0..PARTS).map(|_| None).collect();
    std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|w| {
                let (ranges, work) = (&ranges, &work);
                scope.spawn(move || {
                    (w..PARTS)
                        .step_by(threads)
                        .map(|p| (p, work(ranges[p].clone())))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        for worker in workers {
            let done = worker
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
            for (p, r) in done {
                results[p] = Some(r);
            }
        }
    });
    results.into_iter().flatten().collect()
}

/// A dot product in four running sums (which the compiler keeps in vector registers).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut sums = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            sums[k] += x[k] * y[k];
        }
    }
    sums[0] + sums[1] + sums[2] + sums[3] + tail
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
        train_rms: (0..dof)
            .map(|j| {
                let r = rss(&beta, j);
                (r > EXACT_FIT * s.squares[j]).then(|| (r / n as f64).sqrt())
            })
            .collect::<Option<Vec<f64>>>()
            .unwrap_or_else(|| rms(model, beta.as_slice(), data)),
        sigma,
        samples: n,
    })
}

/// Each joint's torque RMS error of the model with base parameters `values` on `data`.
pub fn rms(model: &Model, values: &[f64], data: &Data) -> Vec<f64> {
    let base = model.base();
    let nb = base.columns.len();
    let parts = in_parts(data.len(), |range| {
        let mut squares = vec![0.0; model.dof()];
        for i in range {
            let y = base_rows(model, base, &data.q[i], &data.qd[i], &data.qdd[i]);
            for (j, row) in y.chunks(nb.max(1)).enumerate() {
                let predicted: f64 = row.iter().zip(values).map(|(a, b)| a * b).sum();
                squares[j] += (predicted - data.tau[i][j]).powi(2);
            }
        }
        squares
    });
    (0..model.dof())
        .map(|j| {
            let sum: f64 = parts.iter().map(|p| p[j]).sum();
            (sum / data.len().max(1) as f64).sqrt()
        })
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
        let drive = [".fv", ".fc", ".Ia", ".mp"]
            .iter()
            .any(|s| parameter.name.ends_with(s));
        if drive && p[k] < 0.0 {
            problems.push(format!("{}: {} is negative", parameter.name, p[k]));
        }
    }
    problems
}
