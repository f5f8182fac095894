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
//! paper does, so it holds where they are small. Each actuator also gets its own bound with
//! its row of `D`, which separates forces (N) from torques (N m) like the paper's two figures.

use super::PoseError;
use super::runtime::Runtime;
use crate::trajectory::Trajectory;
use nalgebra::{DMatrix, DVector};

/// One sample of an analysis, for CSV rows and plots.
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a> {
    pub t: f64,
    pub x: &'a [f64],
    pub xd: &'a [f64],
    pub xdd: &'a [f64],
    /// Actuator forces and torques.
    pub f: &'a [f64],
    /// Actuator rates `J x'`.
    pub rates: &'a [f64],
}

#[derive(Debug, Clone, PartialEq)]
pub struct ActuatorPeak {
    pub name: String,
    /// Signed value at the largest `|f_a|`.
    pub value: f64,
    pub time: f64,
    pub x: Vec<f64>,
    pub rms: f64,
    /// `max |D_a|_1 (|H|max |x''|max + |K|max)`.
    pub bound: f64,
}

/// Paper 000's factors, each its maximum over the trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PeakModel {
    pub d_max: f64,
    pub h_max: f64,
    pub xdd_max: f64,
    pub k_max: f64,
}

impl PeakModel {
    /// `|D|max |H|max |x''|max + |D|max |K|max`.
    pub fn bound(&self) -> f64 {
        self.d_max * self.h_max * self.xdd_max + self.d_max * self.k_max
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    pub actuators: Vec<ActuatorPeak>,
    pub model: PeakModel,
    pub samples: usize,
    pub duration: f64,
    /// `integral of sum |f_a q_a'| dt`, J.
    pub energy: f64,
    /// Largest `sum |f_a q_a'|`, W.
    pub peak_power: f64,
}

/// Why an analysis stopped: the time and the pose's error.
#[derive(Debug, Clone, PartialEq)]
pub struct Stopped {
    pub t: f64,
    pub x: Vec<f64>,
    pub error: PoseError,
}

fn inf_norm_rows(m: &DMatrix<f64>) -> f64 {
    m.row_iter()
        .map(|r| r.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Runs the trajectory through the mechanism's dynamics.
pub fn analyze(
    rt: &Runtime,
    trajectory: &Trajectory,
    mut observe: impl FnMut(&Sample<'_>),
) -> Result<Report, Stopped> {
    let mech = &rt.mechanism;
    let n = mech.dof();
    let names = mech.actuator_names();
    let count = names.len();
    let (mut x, mut xd, mut xdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let zero = vec![0.0; n];
    let mut peaks: Vec<ActuatorPeak> = names
        .iter()
        .map(|name| ActuatorPeak {
            name: name.clone(),
            value: 0.0,
            time: 0.0,
            x: Vec::new(),
            rms: 0.0,
            bound: 0.0,
        })
        .collect();
    let mut row_max = vec![0.0f64; count];
    let mut model = PeakModel::default();
    let (mut energy, mut peak_power) = (0.0, 0.0f64);
    let samples = trajectory.samples();
    let dt = 1.0 / trajectory.sample_rate;
    let mut previous_power = None;
    for k in 0..samples {
        let t = trajectory.time(k);
        trajectory.sample(t, &mut x, &mut xd, &mut xdd);
        let stop = |error: PoseError| Stopped {
            t,
            x: x.clone(),
            error,
        };
        let tau = rt.call("inverse_dynamics", &x, &xd, &xdd).map_err(stop)?;
        let d = rt.force_map(&x).map_err(stop)?;
        let f = (&d * DVector::from_column_slice(&tau)).as_slice().to_vec();
        let m = rt.call("mass_matrix", &x, &zero, &zero).map_err(stop)?;
        let g = rt.call("gravity", &x, &zero, &zero).map_err(stop)?;
        let ext = rt.call("external_force", &x, &zero, &zero).map_err(stop)?;
        let j = rt
            .call("actuation_jacobian", &x, &zero, &zero)
            .map_err(stop)?;
        let rates: Vec<f64> = j
            .chunks(n)
            .map(|row| row.iter().zip(&xd).map(|(a, b)| a * b).sum())
            .collect();
        let m = DMatrix::from_row_slice(n, n, &m);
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
        for (a, p) in peaks.iter_mut().enumerate() {
            row_max[a] = row_max[a].max(d.row(a).iter().map(|v| v.abs()).sum());
            if f[a].abs() > p.value.abs() || p.x.is_empty() {
                p.value = f[a];
                p.time = t;
                p.x.clone_from(&x);
            }
            p.rms += f[a] * f[a];
        }
        let power: f64 = f.iter().zip(&rates).map(|(f, r)| (f * r).abs()).sum();
        if let Some(p0) = previous_power {
            energy += 0.5 * (p0 + power) * dt;
        }
        previous_power = Some(power);
        peak_power = peak_power.max(power);
        observe(&Sample {
            t,
            x: &x,
            xd: &xd,
            xdd: &xdd,
            f: &f,
            rates: &rates,
        });
    }
    let per_unit = model.h_max * model.xdd_max + model.k_max;
    for (p, row) in peaks.iter_mut().zip(&row_max) {
        p.rms = (p.rms / samples.max(1) as f64).sqrt();
        p.bound = row * per_unit;
    }
    Ok(Report {
        actuators: peaks,
        model,
        samples,
        duration: trajectory.duration,
        energy,
        peak_power,
    })
}
