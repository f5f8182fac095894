//! The analyses the source papers run on a dynamics model, over a [`Trajectory`]: actuator
//! peak torque and force, RMS, power and energy (papers 000, 001, 002), a torque-speed check
//! for motor selection, and computed-torque control simulation ([`ctc`], paper 003).
//!
//! Everything runs on a [`Dynamics`]: [`RuntimeDynamics`] evaluates dyngen's algorithms
//! directly on `f64` (what the CLI uses), and generated code implements it in a few lines
//! (see `generated/benches/analysis.rs`).

pub mod ctc;

use crate::algo::{self, prepare::Model};
use crate::model::{Drive, Robot};
use crate::sym::Numeric;
use crate::trajectory::Trajectory;

/// The dynamics an analysis needs.
pub trait Dynamics {
    fn dof(&self) -> usize;
    /// `tau = M qdd + C qd + G + friction`.
    fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]);
    /// `qdd = M^-1 (tau - C qd - G - friction)`.
    fn forward_dynamics(&self, q: &[f64], qd: &[f64], tau: &[f64], qdd: &mut [f64]);
}

/// dyngen's recursive algorithms evaluated on `f64`, straight from a model (no code
/// generation step): the same arithmetic as the generated functions.
#[derive(Debug, Clone)]
pub struct RuntimeDynamics {
    model: Model,
}

impl RuntimeDynamics {
    pub fn new(robot: &Robot) -> Self {
        RuntimeDynamics {
            model: Model::new(robot),
        }
    }
}

impl Dynamics for RuntimeDynamics {
    fn dof(&self) -> usize {
        self.model.dof()
    }
    fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]) {
        tau.copy_from_slice(&algo::inverse_dynamics(&Numeric, &self.model, q, qd, qdd));
    }
    fn forward_dynamics(&self, q: &[f64], qd: &[f64], tau: &[f64], qdd: &mut [f64]) {
        qdd.copy_from_slice(&algo::forward_dynamics(&Numeric, &self.model, q, qd, tau));
    }
}

/// One instant of an analysed trajectory, handed to the caller's observer.
#[derive(Debug, Clone, Copy)]
pub struct Instant<'a> {
    pub t: f64,
    pub q: &'a [f64],
    pub qd: &'a [f64],
    pub qdd: &'a [f64],
    /// Joint torques and forces.
    pub tau: &'a [f64],
}

/// A largest magnitude and where it happened.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Peak {
    /// Signed value at the peak.
    pub value: f64,
    pub time: f64,
    /// Joint positions at that time.
    pub q: Vec<f64>,
}

impl Peak {
    fn update(&mut self, value: f64, t: f64, q: &[f64]) {
        if value.abs() > self.value.abs() || self.q.is_empty() {
            self.value = value;
            self.time = t;
            self.q = q.to_vec();
        }
    }
}

/// Pass or fail of a peak against the description's limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Check {
    /// The description gives no limit.
    NoLimit,
    Pass {
        limit: f64,
    },
    Fail {
        limit: f64,
    },
}

impl Check {
    fn of(peak: f64, limit: Option<f64>) -> Check {
        match limit {
            None => Check::NoLimit,
            Some(limit) if peak.abs() <= limit => Check::Pass { limit },
            Some(limit) => Check::Fail { limit },
        }
    }

    pub fn passed(self) -> bool {
        !matches!(self, Check::Fail { .. })
    }
}

/// A DC-motor joint's electrical figures (paper 004's motor model).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Electrical {
    /// Peak winding current, A, and peak terminal voltage, V.
    pub peak_current: Peak,
    pub peak_voltage: Peak,
    /// Energy drawn from the supply, J: the integral of `max(u i, 0)` (a drive that does
    /// not recover braking energy).
    pub energy: f64,
    /// Copper losses, J: the integral of `R i^2`.
    pub copper_loss: f64,
}

/// What one joint's actuator has to deliver.
#[derive(Debug, Clone, PartialEq)]
pub struct JointReport {
    pub name: String,
    pub peak_torque: Peak,
    pub rms_torque: f64,
    pub peak_speed: Peak,
    /// Largest `|tau qd|`, W.
    pub peak_power: Peak,
    /// Integral of `|tau qd|`, J (paper 001's energy, per joint).
    pub energy: f64,
    pub effort: Check,
    pub velocity: Check,
    pub electrical: Option<Electrical>,
}

/// The analysis of a whole trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    pub joints: Vec<JointReport>,
    pub samples: usize,
    pub duration: f64,
    /// `E = integral of sum |tau_i qd_i| dt`, J.
    pub energy: f64,
    /// Largest `sum |tau_i qd_i|`, W.
    pub peak_power: f64,
}

impl Report {
    /// True when every joint passes its torque and speed limits.
    pub fn passed(&self) -> bool {
        self.joints
            .iter()
            .all(|j| j.effort.passed() && j.velocity.passed())
    }
}

/// Runs inverse dynamics at every sample of `trajectory` and reduces the results; the
/// observer sees each instant (for CSV and plots). Integrals use the trapezoidal rule.
pub fn analyze(
    robot: &Robot,
    dynamics: &dyn Dynamics,
    trajectory: &Trajectory,
    mut observe: impl FnMut(&Instant<'_>),
) -> Report {
    let n = robot.dof();
    let (mut q, mut qd, mut qdd, mut tau) =
        (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut joints: Vec<JointReport> = robot
        .joints
        .iter()
        .map(|j| JointReport {
            name: j.name.clone(),
            peak_torque: Peak::default(),
            rms_torque: 0.0,
            peak_speed: Peak::default(),
            peak_power: Peak::default(),
            energy: 0.0,
            effort: Check::NoLimit,
            velocity: Check::NoLimit,
            electrical: matches!(j.actuator.drive, Drive::DcMotor { .. }).then(Electrical::default),
        })
        .collect();
    let samples = trajectory.samples();
    let dt = 1.0 / trajectory.sample_rate;
    let (mut energy, mut peak_power) = (0.0, 0.0f64);
    let mut square_sums = vec![0.0; n];
    for k in 0..samples {
        let t = trajectory.time(k);
        trajectory.sample(t, &mut q, &mut qd, &mut qdd);
        dynamics.inverse_dynamics(&q, &qd, &qdd, &mut tau);
        observe(&Instant {
            t,
            q: &q,
            qd: &qd,
            qdd: &qdd,
            tau: &tau,
        });
        // Trapezoidal weights: half at both ends.
        let w = if k == 0 || k + 1 == samples {
            0.5 * dt
        } else {
            dt
        };
        let mut power = 0.0;
        for (i, j) in joints.iter_mut().enumerate() {
            let p = (tau[i] * qd[i]).abs();
            power += p;
            j.energy += w * p;
            j.peak_torque.update(tau[i], t, &q);
            j.peak_speed.update(qd[i], t, &q);
            j.peak_power.update(p, t, &q);
            square_sums[i] += w * tau[i] * tau[i];
            let actuator = &robot.joints[i].actuator;
            if let (
                Some(e),
                Drive::DcMotor {
                    resistance,
                    torque_constant,
                    viscous,
                },
            ) = (&mut j.electrical, actuator.drive)
            {
                let gear = actuator.gear_ratio;
                let current = (tau[i] / gear + viscous * gear * qd[i]) / torque_constant;
                let voltage = resistance * current + torque_constant * gear * qd[i];
                e.peak_current.update(current, t, &q);
                e.peak_voltage.update(voltage, t, &q);
                e.energy += w * (voltage * current).max(0.0);
                e.copper_loss += w * resistance * current * current;
            }
        }
        energy += w * power;
        peak_power = peak_power.max(power);
    }
    let span = (dt * (samples.max(2) - 1) as f64).max(f64::MIN_POSITIVE);
    for (i, j) in joints.iter_mut().enumerate() {
        j.rms_torque = (square_sums[i] / span).sqrt();
        let limits = &robot.joints[i].limits;
        j.effort = Check::of(j.peak_torque.value, limits.effort);
        j.velocity = Check::of(j.peak_speed.value, limits.velocity);
    }
    Report {
        joints,
        samples,
        duration: trajectory.duration,
        energy,
        peak_power,
    }
}
