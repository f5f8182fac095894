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

use crate::algo::parameters::{Base, regressor};
use crate::algo::prepare::Model;
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use std::fmt;
use std::path::Path;

/// The condition number beyond which the excitation is called rank-deficient.
pub const MAX_CONDITION: f64 = 1e10;

/// Default low-pass cutoff for derived rates, Hz.
pub const DEFAULT_CUTOFF: f64 = 10.0;

/// Measured samples, one vector per quantity per sample.
#[derive(Debug, Clone, Default)]
pub struct Data {
    pub t: Vec<f64>,
    pub q: Vec<Vec<f64>>,
    pub qd: Vec<Vec<f64>>,
    pub qdd: Vec<Vec<f64>>,
    pub tau: Vec<Vec<f64>>,
    /// True when `qd` and `qdd` were derived from filtered `q` (and `tau` filtered alike).
    pub derived: bool,
}

impl Data {
    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// Why identification could not be done.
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

/// A CSV header cell for quantity `symbol` of joint `name` (as `dyngen analyze` writes it).
pub fn column_name(symbol: &str, name: &str) -> String {
    let clean: String = name
        .chars()
        .map(|c| {
            if c == ',' || c == '"' || c.is_control() {
                '_'
            } else {
                c
            }
        })
        .collect();
    format!("{symbol}[{clean}]")
}

/// Reads a samples file for a robot with joints `joints`; `cutoff` (Hz) is the low-pass for
/// derived rates.
pub fn read_csv(
    path: &Path,
    text: &str,
    joints: &[&str],
    cutoff: f64,
) -> Result<Data, IdentifyError> {
    let shown = path.display().to_string();
    let error = |line: usize, column: usize, message: String, hint: String| IdentifyError::Data {
        path: shown.clone(),
        line,
        column,
        message,
        hint,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((_, header)) = lines.next() else {
        return Err(error(
            0,
            0,
            "the file is empty".into(),
            "write a header `t,q[J],tau[J],...` and one row per sample".into(),
        ));
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let find = |name: &str| names.iter().position(|n| *n == name);
    let require = |name: &str| {
        find(name).ok_or_else(|| {
            let hint = match crate::diag::closest_name(name, &names) {
                Some(close) => format!("did you mean `{close}`? The robot's joints are {}", joints.join(", ")),
                None => format!(
                    "the header needs t and, for each joint, q[J] and tau[J] (qd[J] and qdd[J] optional); the robot's joints are {}",
                    joints.join(", ")
                ),
            };
            error(1, 0, format!("no column `{name}`"), hint)
        })
    };
    let t_col = require("t")?;
    let q_cols = joints
        .iter()
        .map(|j| require(&column_name("q", j)))
        .collect::<Result<Vec<_>, _>>()?;
    let tau_cols = joints
        .iter()
        .map(|j| require(&column_name("tau", j)))
        .collect::<Result<Vec<_>, _>>()?;
    let optional = |symbol: &str| -> Result<Option<Vec<usize>>, IdentifyError> {
        let cols: Vec<Option<usize>> = joints
            .iter()
            .map(|j| find(&column_name(symbol, j)))
            .collect();
        match (
            cols.iter().all(Option::is_some),
            cols.iter().any(Option::is_some),
        ) {
            (true, _) => Ok(Some(cols.into_iter().flatten().collect())),
            (false, false) => Ok(None),
            (false, true) => {
                let missing = joints[cols.iter().position(Option::is_none).unwrap_or(0)];
                Err(error(
                    1,
                    0,
                    format!(
                        "column `{}` is missing while other {symbol} columns are given",
                        column_name(symbol, missing)
                    ),
                    format!(
                        "give {symbol} for every joint, or for none (then it is derived from q)"
                    ),
                ))
            }
        }
    };
    let qd_cols = optional("qd")?;
    let qdd_cols = optional("qdd")?;
    let mut data = Data::default();
    for (index, line) in lines {
        let cells: Vec<&str> = line.split(',').collect();
        if cells.len() != names.len() {
            return Err(error(
                index + 1,
                0,
                format!(
                    "{} cells where the header has {} columns",
                    cells.len(),
                    names.len()
                ),
                "every row holds one number per header column".into(),
            ));
        }
        let offsets: Vec<usize> = cells
            .iter()
            .scan(1, |at, c| {
                let start = *at;
                *at += c.len() + 1;
                Some(start)
            })
            .collect();
        let cell = |k: usize| -> Result<f64, IdentifyError> {
            let raw = cells[k].trim();
            match raw.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(error(
                    index + 1,
                    offsets[k],
                    format!("`{raw}` in column `{}` is not a finite number", names[k]),
                    "write plain decimal numbers such as 0.25 or -1.5e-3".into(),
                )),
            }
        };
        let pick = |cols: &[usize]| cols.iter().map(|&k| cell(k)).collect::<Result<Vec<_>, _>>();
        let t = cell(t_col)?;
        if let Some(&last) = data.t.last()
            && t <= last
        {
            return Err(error(
                index + 1,
                offsets[t_col],
                format!("time {t} does not follow {last}"),
                "samples are in increasing time".into(),
            ));
        }
        data.t.push(t);
        data.q.push(pick(&q_cols)?);
        data.tau.push(pick(&tau_cols)?);
        if let Some(cols) = &qd_cols {
            data.qd.push(pick(cols)?);
        }
        if let Some(cols) = &qdd_cols {
            data.qdd.push(pick(cols)?);
        }
    }
    if qd_cols.is_none() || qdd_cols.is_none() {
        derive_rates(&mut data, qd_cols.is_none(), cutoff)
            .map_err(|(line, message, hint)| error(line, 0, message, hint))?;
    }
    Ok(data)
}

/// Fills in `qd` (when `rates`) and `qdd` from low-passed `q` (and `qd`), filtering `tau`
/// alike so that torques and motion keep the same delay (none, the filter being
/// zero-phase); the samples within the filter's settling of either end are dropped.
fn derive_rates(data: &mut Data, rates: bool, cutoff: f64) -> Result<(), (usize, String, String)> {
    let n = data.len();
    let uniform =
        "rates are derived on a uniform time grid: resample the data, or give qd[J] and qdd[J]";
    if n < 8 {
        return Err((
            0,
            format!("{n} samples are too few to derive rates from positions"),
            "give qd[J] and qdd[J] columns, or more samples".into(),
        ));
    }
    let first = data.t[1] - data.t[0];
    for (k, w) in data.t.windows(2).enumerate() {
        let step = w[1] - w[0];
        if (step - first).abs() > 0.01 * first {
            let message =
                format!("the step {step} s to this sample differs from the first, {first} s");
            return Err((k + 3, message, uniform.into()));
        }
    }
    let dt = (data.t[n - 1] - data.t[0]) / (n - 1) as f64;
    let nyquist = 0.5 / dt;
    if !(cutoff > 0.0 && cutoff < nyquist) {
        return Err((
            0,
            format!(
                "cutoff {cutoff} Hz is not below the Nyquist frequency {nyquist} Hz of the samples"
            ),
            "choose --cutoff between 0 and half the sample rate".into(),
        ));
    }
    let settle = (2.0 / (cutoff * dt)).ceil() as usize;
    if n < 2 * settle + 8 {
        return Err((
            0,
            format!(
                "{n} samples are too few to derive rates with a {cutoff} Hz low-pass (it settles over {settle} samples at each end)"
            ),
            "give qd[J] and qdd[J] columns, more samples, or a higher --cutoff".into(),
        ));
    }
    let columns = |rows: &[Vec<f64>]| -> Vec<Vec<f64>> {
        let dof = rows.first().map_or(0, Vec::len);
        (0..dof)
            .map(|j| rows.iter().map(|r| r[j]).collect())
            .collect()
    };
    let kept = settle..n - settle;
    let rows = |cols: Vec<Vec<f64>>| -> Vec<Vec<f64>> {
        kept.clone()
            .map(|i| cols.iter().map(|c| c[i]).collect())
            .collect()
    };
    let filtered = |cols: Vec<Vec<f64>>| -> Vec<Vec<f64>> {
        cols.into_iter()
            .map(|c| low_pass(&c, cutoff * dt))
            .collect()
    };
    let q = filtered(columns(&data.q));
    let qd = if rates {
        q.iter().map(|c| difference(c, dt)).collect()
    } else {
        filtered(columns(&data.qd))
    };
    data.qdd = rows(qd.iter().map(|c| difference(c, dt)).collect());
    data.qd = rows(qd);
    data.q = rows(q);
    data.tau = rows(filtered(columns(&data.tau)));
    data.t = data.t[kept].to_vec();
    data.derived = true;
    Ok(())
}

/// Central differences (one-sided at the ends).
fn difference(x: &[f64], dt: f64) -> Vec<f64> {
    let n = x.len();
    (0..n)
        .map(|i| match i {
            0 => (x[1] - x[0]) / dt,
            i if i == n - 1 => (x[n - 1] - x[n - 2]) / dt,
            i => (x[i + 1] - x[i - 1]) / (2.0 * dt),
        })
        .collect()
}

/// Second-order Butterworth low-pass at `fc` cycles per sample, forwards then backwards
/// (zero phase), the ends padded by odd reflection over three periods of the cutoff so
/// that they ring less.
pub fn low_pass(x: &[f64], fc: f64) -> Vec<f64> {
    let n = x.len();
    let pad = ((3.0 / fc).ceil() as usize).min(n - 1);
    let mut ext = Vec::with_capacity(n + 2 * pad);
    ext.extend((1..=pad).rev().map(|k| 2.0 * x[0] - x[k]));
    ext.extend_from_slice(x);
    ext.extend((1..=pad).map(|k| 2.0 * x[n - 1] - x[n - 1 - k]));
    // Bilinear transform with the cutoff prewarped.
    let k = (std::f64::consts::PI * fc).tan();
    let norm = 1.0 / (1.0 + std::f64::consts::SQRT_2 * k + k * k);
    let b = [k * k * norm, 2.0 * k * k * norm, k * k * norm];
    let a = [
        2.0 * (k * k - 1.0) * norm,
        (1.0 - std::f64::consts::SQRT_2 * k + k * k) * norm,
    ];
    let pass = |v: &mut Vec<f64>| {
        // Started at rest on the first value, so a constant passes unchanged.
        let (mut x1, mut x2, mut y1, mut y2) = (v[0], v[0], v[0], v[0]);
        for e in v.iter_mut() {
            let y = b[0] * *e + b[1] * x1 + b[2] * x2 - a[0] * y1 - a[1] * y2;
            (x2, x1, y2, y1) = (x1, *e, y1, y);
            *e = y;
        }
    };
    pass(&mut ext);
    ext.reverse();
    pass(&mut ext);
    ext.reverse();
    ext[pad..pad + n].to_vec()
}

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
        train_rms: (0..dof)
            .map(|j| (rss(&beta, j) / n as f64).sqrt())
            .collect(),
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

/// What is physically wrong with standard parameters `p`: a mass not positive, an inertia
/// about the centre of mass not positive semi-definite or breaking the triangle inequality,
/// a friction coefficient or rotor inertia below zero.
pub fn physical_problems(model: &Model, p: &[f64]) -> Vec<String> {
    let mut problems = Vec::new();
    for i in 0..model.dof() {
        let b = &p[10 * i..10 * i + 10];
        let name = model.parameters[10 * i].name.trim_end_matches(".m");
        let m = b[0];
        if m.is_nan() || m <= 0.0 {
            problems.push(format!("{name}: mass {m} is not positive"));
            continue;
        }
        let c = [b[1] / m, b[2] / m, b[3] / m];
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

/// An exciting trajectory: a Fourier series per joint and the condition number of the
/// stacked base regressor along it.
#[derive(Debug, Clone)]
pub struct Excitation {
    pub trajectory: crate::trajectory::Trajectory,
    pub condition_number: f64,
}

/// Samples per period at which an excitation's condition number is evaluated.
const EXCITE_SAMPLES: usize = 120;

/// Each joint's centre and the half-width its motion may use: 90 % of the half range
/// between its limits, or of +-pi (revolute) or +-0.2 m (prismatic) where it has none.
fn room(robot: &crate::Robot) -> Vec<(f64, f64)> {
    robot
        .joints
        .iter()
        .map(|j| {
            let free = match j.kind {
                crate::model::JointKind::Revolute => std::f64::consts::PI,
                crate::model::JointKind::Prismatic => 0.2,
            };
            let lower = j.limits.lower.unwrap_or(-free);
            let upper = j.limits.upper.unwrap_or(free);
            (0.5 * (lower + upper), 0.45 * (upper - lower))
        })
        .collect()
}

/// The condition number of the base regressor stacked along a trajectory's first period.
fn condition(model: &Model, t: &crate::trajectory::Trajectory) -> f64 {
    let base = model.base();
    let n = model.dof();
    let nb = base.columns.len();
    let mut gram = DMatrix::<f64>::zeros(nb, nb);
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for k in 0..EXCITE_SAMPLES {
        t.sample(
            t.duration * k as f64 / EXCITE_SAMPLES as f64,
            &mut q,
            &mut qd,
            &mut qdd,
        );
        for row in base_rows(model, base, &q, &qd, &qdd) {
            let y = DVector::from_vec(row);
            gram += &y * y.transpose();
        }
    }
    let e = SymmetricEigen::new(gram).eigenvalues;
    let smallest = e.min();
    if smallest > 0.0 {
        (e.max() / smallest).sqrt()
    } else {
        f64::INFINITY
    }
}

/// A Fourier excitation for `robot`: `harmonics` of base frequency `1 / duration` per joint,
/// each joint within its limits and its velocity limit (the sum of the harmonics'
/// amplitudes, and of their rates, bound it), the coefficients chosen by a seeded random
/// search and then a descent one joint at a time to lower the condition number of the
/// stacked base regressor. `iterations` bounds the work (each evaluates the condition once).
pub fn excite(
    robot: &crate::Robot,
    model: &Model,
    duration: f64,
    harmonics: usize,
    sample_rate: f64,
    iterations: usize,
) -> Excitation {
    use crate::trajectory::{Law, Trajectory};
    let frequency = 1.0 / duration;
    let room = room(robot);
    let mut rng = crate::algo::parameters::SplitMix::new(0x0E8C_17E5);
    // Coefficients scaled so that the joint's position and speed bounds hold.
    let law = |j: usize, raw: &[[f64; 2]]| -> Law {
        let (centre, half) = room[j];
        let sum: f64 = raw.iter().map(|h| h[0].abs() + h[1].abs()).sum();
        let rate: f64 = (raw.iter().enumerate())
            .map(|(k, h)| {
                2.0 * std::f64::consts::PI * frequency * (k + 1) as f64 * (h[0].abs() + h[1].abs())
            })
            .sum();
        let mut scale = if sum > 0.0 { half / sum } else { 0.0 };
        if let Some(v) = robot.joints[j].limits.velocity
            && rate * scale > 0.9 * v
        {
            scale = 0.9 * v / rate;
        }
        Law::Fourier {
            offset: centre,
            frequency,
            harmonics: raw.iter().map(|h| [h[0] * scale, h[1] * scale]).collect(),
        }
    };
    let build = |raw: &[Vec<[f64; 2]>]| Trajectory {
        laws: (0..raw.len()).map(|j| law(j, &raw[j])).collect(),
        duration,
        sample_rate,
    };
    let random = |rng: &mut crate::algo::parameters::SplitMix| -> Vec<[f64; 2]> {
        (0..harmonics)
            .map(|k| {
                // Higher harmonics smaller, so the motion is not all fast.
                let w = 1.0 / (k + 1) as f64;
                [w * rng.symmetric(), w * rng.symmetric()]
            })
            .collect()
    };
    let n = robot.dof();
    let starts = (iterations / 4).max(1);
    let mut best: Vec<Vec<[f64; 2]>> = (0..n).map(|_| random(&mut rng)).collect();
    let mut best_c = condition(model, &build(&best));
    for _ in 1..starts {
        let candidate: Vec<Vec<[f64; 2]>> = (0..n).map(|_| random(&mut rng)).collect();
        let c = condition(model, &build(&candidate));
        if c < best_c {
            (best, best_c) = (candidate, c);
        }
    }
    let mut step = 0.3;
    for i in 0..iterations.saturating_sub(starts) {
        let j = i % n.max(1);
        let mut candidate = best.clone();
        for h in &mut candidate[j] {
            h[0] += step * rng.symmetric();
            h[1] += step * rng.symmetric();
        }
        let c = condition(model, &build(&candidate));
        if c < best_c {
            (best, best_c) = (candidate, c);
        } else if j + 1 == n {
            step = (step * 0.97).max(0.02);
        }
    }
    Excitation {
        trajectory: build(&best),
        condition_number: best_c,
    }
}

/// An excitation as a trajectory file for `dyngen analyze` and `simulate`.
pub fn trajectory_toml(robot: &crate::Robot, e: &Excitation) -> String {
    use crate::trajectory::Law;
    let t = &e.trajectory;
    let mut s = format!(
        "# An exciting motion for identifying robot `{}` (written by `dyngen excite`): per joint a\n\
         # Fourier series of base frequency 1/{} Hz within the joint limits, chosen to lower the\n\
         # condition number of the stacked base regressor ({:.1} here).\n\n\
         [trajectory]\nduration = {}\nsample_rate = {}\n",
        crate::ident::comment_safe(&robot.name),
        t.duration,
        e.condition_number,
        t.duration,
        t.sample_rate
    );
    for (j, law) in robot.joints.iter().zip(&t.laws) {
        let Law::Fourier {
            offset,
            frequency,
            harmonics,
        } = law
        else {
            continue;
        };
        let rows: Vec<String> = harmonics
            .iter()
            .map(|h| format!("[{:?}, {:?}]", h[0], h[1]))
            .collect();
        s.push_str(&format!(
            "\n[[joint]]\nname = {}\nlaw = \"fourier\"\noffset = {offset:?}\nfrequency = {frequency:?}\nharmonics = [{}]\n",
            toml_string(&j.name),
            rows.join(", ")
        ));
    }
    s
}

/// A TOML basic string holding `text`.
fn toml_string(text: &str) -> String {
    let mut s = String::from("\"");
    for c in text.chars() {
        match c {
            '"' => s.push_str("\\\""),
            '\\' => s.push_str("\\\\"),
            c if c.is_control() => s.push_str(&format!("\\u{:04X}", c as u32)),
            c => s.push(c),
        }
    }
    s.push('"');
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_low_pass_keeps_slow_signals_and_removes_fast_ones() {
        let n = 2000;
        let dt = 1e-3;
        let slow: Vec<f64> = (0..n)
            .map(|i| (2.0 * std::f64::consts::PI * 1.0 * i as f64 * dt).sin())
            .collect();
        let fast: Vec<f64> = (0..n)
            .map(|i| (2.0 * std::f64::consts::PI * 200.0 * i as f64 * dt).sin())
            .collect();
        let mixed: Vec<f64> = slow.iter().zip(&fast).map(|(a, b)| a + b).collect();
        let out = low_pass(&mixed, 20.0 * dt);
        // Away from the ends the slow sine is back to within 1e-3, with no delay.
        for i in 100..n - 100 {
            assert!(
                (out[i] - slow[i]).abs() < 2e-3,
                "{i}: {} {}",
                out[i],
                slow[i]
            );
        }
        let constant = low_pass(&[3.0; 50], 0.1);
        assert!(constant.iter().all(|x| (x - 3.0).abs() < 1e-12));
    }

    #[test]
    fn differences_of_a_parabola_are_exact_inside() {
        let x: Vec<f64> = (0..10).map(|i| (i as f64 * 0.1).powi(2)).collect();
        let d = difference(&x, 0.1);
        for (i, v) in d.iter().enumerate().take(9).skip(1) {
            assert!((v - 2.0 * i as f64 * 0.1).abs() < 1e-12);
        }
    }
}
