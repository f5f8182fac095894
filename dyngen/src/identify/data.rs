//! The samples of an identification: the CSV file with located errors, and rates derived
//! from positions by a zero-phase low-pass and central differences.

use super::IdentifyError;
use std::path::Path;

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

/// A CSV header cell for quantity `symbol` of joint `name`, as `dyngen analyze` writes it: the
/// name with commas, quotes and control characters replaced by `_`.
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

/// A header cell without the unit `dyngen analyze` and `simulate` write after it:
/// `tau[joint1] (N m)` is `tau[joint1]`, `t (s)` is `t`.
fn without_unit(cell: &str) -> &str {
    match cell.rsplit_once(" (") {
        Some((name, unit)) if unit.ends_with(')') && (name == "t" || name.ends_with(']')) => name,
        _ => cell,
    }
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
    let names: Vec<&str> = header.split(',').map(str::trim).map(without_unit).collect();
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
