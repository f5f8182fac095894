//! The papers' analyses on a parallel mechanism, in platform coordinates:
//!
//! - [`analyze`]: actuator forces and torques along a trajectory, their peaks (value, time,
//!   pose), the energy `E = integral of sum |f_a q_a'| dt` (paper 001) and paper 000's peak
//!   model `|f|max <= |D|max |H|max |x''|max + |D|max |K|max` beside the actual peaks;
//!   the least-norm `f = D tau` coming from [`Runtime::force_map`].
//!
//! Norms are infinity norms: `|f| = max_a |f_a|`, `|D|` the largest row sum of `|D_ak|`,
//! with `D = J (J^T J)^-1` (so `f = D tau`; `J^-T` for as many actuators as coordinates),
//! `H = M(x)`, `K = G(x) - F_ext(x)`. The bound drops the velocity terms `C x'`, as the
//! paper does, so it holds where they are small.
//!
//! One norm over entries in N and N m multiplies D's rotational columns by a force, so the
//! paper's bound depends on the units and is loose (examples/robots/README.md has the
//! arithmetic for paper 000). Each actuator's own bound is therefore taken entry by entry,
//! `|f_a| <= sum_j max|D_aj| (sum_k max|H_jk| max|x''_k| + max|K_j|)` (the triangle
//! inequality, each maximum over the trajectory): consistent in units, and as tight as
//! maxima taken apart allow.

use super::PoseError;
use super::runtime::Runtime;
use crate::analysis::{Actuator, Instant, PeakModel, Reduction, Report};
use crate::trajectory::Trajectory;
use nalgebra::{DMatrix, DVector};

/// Why an analysis stopped: the time and the pose's error.
#[derive(Debug, Clone, PartialEq)]
pub struct Stopped {
    pub t: f64,
    pub x: Vec<f64>,
    pub error: PoseError,
}

/// Raises each entry of `max` to the magnitude of the matching `values` entry where larger.
fn keep_larger<'a>(max: &mut [f64], values: impl Iterator<Item = &'a f64>) {
    for (m, v) in max.iter_mut().zip(values) {
        *m = m.max(v.abs());
    }
}

fn inf_norm_rows(m: &DMatrix<f64>) -> f64 {
    m.row_iter()
        .map(|r| r.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Runs the trajectory through the mechanism's dynamics; the report's actuators are the
/// mechanism's, each with its peak-model bound.
pub fn analyze(
    rt: &Runtime,
    trajectory: &Trajectory,
    mut observe: impl FnMut(&Instant<'_>),
) -> Result<Report, Stopped> {
    let n = rt.mechanism.dof();
    let names = rt.mechanism.actuator_names();
    let mut d_abs = vec![vec![0.0f64; n]; names.len()];
    let (mut h_abs, mut xdd_abs, mut k_abs) =
        (vec![vec![0.0f64; n]; n], vec![0.0f64; n], vec![0.0f64; n]);
    let mut reduction = Reduction::new(Actuator::named(names), trajectory);
    let (mut x, mut xd, mut xdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let zero = vec![0.0; n];
    let mut model = PeakModel::default();
    for k in 0..trajectory.samples() {
        let t = trajectory.time(k);
        trajectory.sample(t, &mut x, &mut xd, &mut xdd);
        let stop = |error: PoseError| Stopped {
            t,
            x: x.clone(),
            error,
        };
        let call = |name: &str, xd: &[f64], xdd: &[f64]| rt.call(name, &x, xd, xdd).map_err(stop);
        let tau = call("inverse_dynamics", &xd, &xdd)?;
        let d = rt.force_map(&x).map_err(stop)?;
        let f = (&d * DVector::from_column_slice(&tau)).as_slice().to_vec();
        let m = DMatrix::from_row_slice(n, n, &call("mass_matrix", &zero, &zero)?);
        let g = call("gravity", &zero, &zero)?;
        let ext = call("external_force", &zero, &zero)?;
        let j = call("actuation_jacobian", &zero, &zero)?;
        let rates: Vec<f64> = j
            .chunks(n)
            .map(|row| row.iter().zip(&xd).map(|(a, b)| a * b).sum())
            .collect();
        model.d_max = model.d_max.max(inf_norm_rows(&d));
        model.h_max = model.h_max.max(inf_norm_rows(&m));
        model.xdd_max = model
            .xdd_max
            .max(xdd.iter().fold(0.0f64, |a, v| a.max(v.abs())));
        model.k_max = model.k_max.max(
            g.iter()
                .zip(&ext)
                .fold(0.0f64, |a, (g, e)| a.max((g - e).abs())),
        );
        for (a, row) in d_abs.iter_mut().enumerate() {
            keep_larger(row, d.row(a).iter());
        }
        for (j, row) in h_abs.iter_mut().enumerate() {
            keep_larger(row, m.row(j).iter());
        }
        keep_larger(&mut xdd_abs, xdd.iter());
        let load: Vec<f64> = g.iter().zip(&ext).map(|(g, e)| g - e).collect();
        keep_larger(&mut k_abs, load.iter());
        let instant = Instant {
            t,
            q: &x,
            qd: &xd,
            qdd: &xdd,
            effort: &f,
            rate: &rates,
        };
        observe(&instant);
        reduction.add(k, &instant);
    }
    let mut report = reduction.finish(trajectory);
    let per_coordinate: Vec<f64> = (h_abs.iter().zip(&k_abs))
        .map(|(h, k)| h.iter().zip(&xdd_abs).map(|(h, x)| h * x).sum::<f64>() + k)
        .collect();
    for (j, row) in report.joints.iter_mut().zip(&d_abs) {
        j.bound = Some(row.iter().zip(&per_coordinate).map(|(d, p)| d * p).sum());
    }
    report.peak_model = Some(model);
    Ok(report)
}
