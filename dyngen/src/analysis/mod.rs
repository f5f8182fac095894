//! The analyses the source papers run on a dynamics model, over a [`Trajectory`]: actuator
//! peak torque and force, RMS, power and energy (papers 000, 001, 002), a torque-speed check
//! for motor selection, the joints' structural loads ([`Structure`]: bending moment and
//! axial force, paper 002), and computed-torque control simulation ([`ctc`], paper 003).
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
    /// Coordinates and their rates: a robot's joints, a mechanism's platform pose.
    pub q: &'a [f64],
    pub qd: &'a [f64],
    pub qdd: &'a [f64],
    /// Actuator efforts: a robot's joint torques and forces, a mechanism's actuator forces
    /// and torques.
    pub effort: &'a [f64],
    /// Actuator rates: a robot's joint velocities, a mechanism's `J x'`.
    pub rate: &'a [f64],
}

/// A largest magnitude and where it happened.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Peak {
    /// Signed value at the peak.
    pub value: f64,
    pub time: f64,
    /// Coordinates at that time.
    pub q: Vec<f64>,
}

impl Peak {
    /// Keeps the sample of the largest magnitude.
    fn update(&mut self, value: f64, t: f64, q: &[f64]) {
        self.keep(value, t, q, |v, kept| v.abs() > kept.abs());
    }

    /// Keeps `value` where it `beats` the kept one (and the first sample).
    fn keep(&mut self, value: f64, t: f64, q: &[f64], beats: impl Fn(f64, f64) -> bool) {
        if beats(value, self.value) || self.q.is_empty() {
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

/// What one actuator has to deliver.
#[derive(Debug, Clone, PartialEq)]
pub struct JointReport {
    pub name: String,
    /// Largest effort (torque or force).
    pub peak_torque: Peak,
    /// RMS effort over the run (trapezoidal rule).
    pub rms_torque: f64,
    /// The most positive and the most negative effort, each with when and where (paper
    /// 002 sizes by both).
    pub max_effort: Peak,
    pub min_effort: Peak,
    /// The mean effort over the run (trapezoidal rule).
    pub mean_effort: f64,
    pub peak_speed: Peak,
    /// Largest `|effort rate|`, W.
    pub peak_power: Peak,
    /// Integral of `|effort rate|`, J (paper 001's energy, per actuator).
    pub energy: f64,
    pub effort: Check,
    pub velocity: Check,
    pub electrical: Option<Electrical>,
    /// A mechanism actuator's own bound from paper 000's peak model, taken entry by entry
    /// (`dyngen::parallel::analysis`; the paper's single-norm form is [`PeakModel`]).
    pub bound: Option<f64>,
}

/// Paper 000's factors of a mechanism's peak actuator force, each its maximum over the
/// trajectory: `|f|max <= |D|max |H|max |x''|max + |D|max |K|max`.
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

/// The analysis of a whole trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// One per actuator: a robot's joints, a mechanism's actuated leg joints.
    pub joints: Vec<JointReport>,
    pub samples: usize,
    pub duration: f64,
    /// `E = integral of sum |effort_a rate_a| dt`, J.
    pub energy: f64,
    /// Largest `sum |effort_a rate_a|`, W.
    pub peak_power: f64,
    /// A mechanism's peak model (paper 000).
    pub peak_model: Option<PeakModel>,
}

impl Report {
    /// True when every actuator passes its effort and speed limits.
    pub fn passed(&self) -> bool {
        self.joints
            .iter()
            .all(|j| j.effort.passed() && j.velocity.passed())
    }
}

/// What an analysis knows of one actuator before the run.
#[derive(Debug, Clone, PartialEq)]
pub struct Actuator {
    pub name: String,
    pub effort_limit: Option<f64>,
    pub velocity_limit: Option<f64>,
    /// How the actuator is driven (a DC motor gets electrical figures) and its gear ratio.
    pub drive: Drive,
    pub gear_ratio: f64,
}

impl Actuator {
    /// A robot's joints, each its own actuator.
    pub fn joints(robot: &Robot) -> Vec<Actuator> {
        robot
            .joints
            .iter()
            .map(|j| Actuator {
                name: j.name.clone(),
                effort_limit: j.limits.effort,
                velocity_limit: j.limits.velocity,
                drive: j.actuator.drive,
                gear_ratio: j.actuator.gear_ratio,
            })
            .collect()
    }

    /// Actuators known by name only (a mechanism's: no limits, no motor model).
    pub fn named(names: Vec<String>) -> Vec<Actuator> {
        names
            .into_iter()
            .map(|name| Actuator {
                name,
                effort_limit: None,
                velocity_limit: None,
                drive: Drive::Torque,
                gear_ratio: 1.0,
            })
            .collect()
    }
}

/// The reductions of a run, sample by sample: peaks, and integrals by the trapezoidal rule.
pub(crate) struct Reduction {
    actuators: Vec<Actuator>,
    joints: Vec<JointReport>,
    sums: Vec<f64>,
    square_sums: Vec<f64>,
    samples: usize,
    dt: f64,
    energy: f64,
    peak_power: f64,
}

impl Reduction {
    pub(crate) fn new(actuators: Vec<Actuator>, trajectory: &Trajectory) -> Reduction {
        let joints = actuators
            .iter()
            .map(|a| JointReport {
                name: a.name.clone(),
                peak_torque: Peak::default(),
                rms_torque: 0.0,
                max_effort: Peak::default(),
                min_effort: Peak::default(),
                mean_effort: 0.0,
                peak_speed: Peak::default(),
                peak_power: Peak::default(),
                energy: 0.0,
                effort: Check::NoLimit,
                velocity: Check::NoLimit,
                electrical: matches!(a.drive, Drive::DcMotor { .. }).then(Electrical::default),
                bound: None,
            })
            .collect();
        Reduction {
            sums: vec![0.0; actuators.len()],
            square_sums: vec![0.0; actuators.len()],
            actuators,
            joints,
            samples: trajectory.samples(),
            dt: 1.0 / trajectory.sample_rate,
            energy: 0.0,
            peak_power: 0.0,
        }
    }

    /// Adds sample `k` of the run.
    pub(crate) fn add(&mut self, k: usize, s: &Instant<'_>) {
        // Trapezoidal weights: half at both ends.
        let w = if k == 0 || k + 1 == self.samples {
            0.5 * self.dt
        } else {
            self.dt
        };
        let (t, q) = (s.t, s.q);
        let mut power = 0.0;
        for (i, j) in self.joints.iter_mut().enumerate() {
            let (tau, rate) = (s.effort[i], s.rate[i]);
            let p = (tau * rate).abs();
            power += p;
            j.energy += w * p;
            j.peak_torque.update(tau, t, q);
            j.max_effort.keep(tau, t, q, |v, kept| v > kept);
            j.min_effort.keep(tau, t, q, |v, kept| v < kept);
            self.sums[i] += w * tau;
            j.peak_speed.update(rate, t, q);
            j.peak_power.update(p, t, q);
            self.square_sums[i] += w * tau * tau;
            let gear = self.actuators[i].gear_ratio;
            if let (
                Some(e),
                Drive::DcMotor {
                    resistance,
                    torque_constant,
                    viscous,
                },
            ) = (&mut j.electrical, self.actuators[i].drive)
            {
                let current = (tau / gear + viscous * gear * rate) / torque_constant;
                let voltage = resistance * current + torque_constant * gear * rate;
                e.peak_current.update(current, t, q);
                e.peak_voltage.update(voltage, t, q);
                e.energy += w * (voltage * current).max(0.0);
                e.copper_loss += w * resistance * current * current;
            }
        }
        self.energy += w * power;
        self.peak_power = self.peak_power.max(power);
    }

    pub(crate) fn finish(mut self, trajectory: &Trajectory) -> Report {
        let span = (self.dt * (self.samples.max(2) - 1) as f64).max(f64::MIN_POSITIVE);
        let sums = self.sums.iter().zip(&self.square_sums);
        for ((j, a), (sum, square_sum)) in self.joints.iter_mut().zip(&self.actuators).zip(sums) {
            j.mean_effort = sum / span;
            j.rms_torque = (square_sum / span).sqrt();
            j.effort = Check::of(j.peak_torque.value, a.effort_limit);
            j.velocity = Check::of(j.peak_speed.value, a.velocity_limit);
        }
        Report {
            joints: self.joints,
            samples: self.samples,
            duration: trajectory.duration,
            energy: self.energy,
            peak_power: self.peak_power,
            peak_model: None,
        }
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
    let mut reduction = Reduction::new(Actuator::joints(robot), trajectory);
    for k in 0..trajectory.samples() {
        let t = trajectory.time(k);
        trajectory.sample(t, &mut q, &mut qd, &mut qdd);
        dynamics.inverse_dynamics(&q, &qd, &qdd, &mut tau);
        let instant = Instant {
            t,
            q: &q,
            qd: &qd,
            qdd: &qdd,
            effort: &tau,
            rate: &qd,
        };
        observe(&instant);
        reduction.add(k, &instant);
    }
    reduction.finish(trajectory)
}

/// What one joint's structure carries over a run: the largest bending moment (the reaction
/// moment's component perpendicular to the joint axis, about the joint origin) and the
/// largest axial force (the reaction force along the axis, signed), each with when and where.
#[derive(Debug, Clone, PartialEq)]
pub struct JointLoads {
    pub name: String,
    /// N m, never negative.
    pub bending: Peak,
    /// N.
    pub axial: Peak,
}

/// The joint reaction loads of a robot, sample by sample: Newton-Euler's joint forces in
/// each child body's frame, whose z axis is the joint axis.
#[derive(Debug, Clone)]
pub struct Structure {
    model: Model,
    loads: Vec<JointLoads>,
    bending: Vec<f64>,
    axial: Vec<f64>,
}

impl Structure {
    pub fn new(robot: &Robot) -> Structure {
        let n = robot.dof();
        Structure {
            model: Model::new(robot),
            loads: (robot.joints.iter())
                .map(|j| JointLoads {
                    name: j.name.clone(),
                    bending: Peak::default(),
                    axial: Peak::default(),
                })
                .collect(),
            bending: vec![0.0; n],
            axial: vec![0.0; n],
        }
    }

    /// The loads at one instant, kept in the peaks: `(bending, axial)` per joint.
    pub fn add(&mut self, s: &Instant<'_>) -> (&[f64], &[f64]) {
        let (_, forces) = algo::joint_forces(&Numeric, &self.model, s.q, s.qd, s.qdd, true);
        for (i, f) in forces.iter().enumerate() {
            self.bending[i] = f.n[0].hypot(f.n[1]);
            self.axial[i] = f.f[2];
            self.loads[i].bending.update(self.bending[i], s.t, s.q);
            self.loads[i].axial.update(self.axial[i], s.t, s.q);
        }
        (&self.bending, &self.axial)
    }

    pub fn finish(self) -> Vec<JointLoads> {
        self.loads
    }
}
