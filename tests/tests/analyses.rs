//! The analyses against figures computed independently here: a pendulum in closed form and
//! the planar 2R through the reference interpreter; computed-torque control on the SCARA
//! against the analytic solution of its error equation; paper 002's study against the
//! paper's printed peaks.

use dyngen::analysis::ctc::{self, Gains};
use dyngen::analysis::{Check, RuntimeDynamics, analyze};
use dyngen::reference;
use dyngen::trajectory::{self, Law, Trajectory};
use dyngen_tests::{load, load_text};
use std::path::Path;

const PENDULUM: &str = r#"
[robot]
name = "pendulum"
gravity = [0, -9.81, 0]

[[link]]
name = "base"

[[link]]
name = "bob"
mass = 2.0
com = [0.5, 0, 0]
inertia = { ixx = 0.001, iyy = 0.05, izz = 0.05 }

[[joint]]
name = "swing"
type = "revolute"
parent = "base"
child = "bob"
axis = [0, 0, 1]
limits = { effort = 15, velocity = 3 }
"#;

/// Simpson's rule on `n` (even) intervals.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let inner: f64 = (1..n)
        .map(|k| f(a + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 })
        .sum();
    h / 3.0 * (f(a) + f(b) + inner)
}

#[test]
fn pendulum_peaks_rms_and_energy_match_the_closed_form() {
    let robot = load_text("pendulum.toml", PENDULUM);
    let (m, l, izz, g) = (2.0, 0.5, 0.05, 9.81);
    let (a, f) = (1.2, 0.5);
    let w = 2.0 * std::f64::consts::PI * f;
    let traj = Trajectory {
        laws: vec![Law::Sinusoid {
            offset: 0.0,
            amplitude: a,
            frequency: f,
            phase: 0.0,
        }],
        duration: 3.0,
        sample_rate: 1000.0,
    };
    // tau = (I_c + m l^2) q'' + m g l cos q, the COM at height l sin q.
    let q = |t: f64| a * (w * t).sin();
    let qd = |t: f64| a * w * (w * t).cos();
    let tau = |t: f64| (izz + m * l * l) * (-a * w * w * (w * t).sin()) + m * g * l * q(t).cos();
    let report = analyze(&robot, &RuntimeDynamics::new(&robot), &traj, |_| {});
    let j = &report.joints[0];
    let times: Vec<f64> = (0..=3000).map(|k| k as f64 / 1000.0).collect();
    let peak = times
        .iter()
        .copied()
        .max_by(|x, y| tau(*x).abs().total_cmp(&tau(*y).abs()))
        .unwrap();
    assert!(
        (j.peak_torque.value - tau(peak)).abs() < 1e-9,
        "{} vs {}",
        j.peak_torque.value,
        tau(peak)
    );
    assert_eq!(j.peak_torque.time, peak);
    assert!((j.peak_torque.q[0] - q(peak)).abs() < 1e-12);
    let rms = (simpson(|t| tau(t).powi(2), 0.0, 3.0, 200_000) / 3.0).sqrt();
    assert!(
        (j.rms_torque - rms).abs() < 1e-5 * rms,
        "rms {} vs {rms}",
        j.rms_torque
    );
    // The extremes of each sign, with their times and poses, and the mean.
    let extreme = |better: fn(f64, f64) -> bool| {
        (times.iter().copied())
            .reduce(|x, y| if better(tau(y), tau(x)) { y } else { x })
            .unwrap()
    };
    let (highest, lowest) = (extreme(|a, b| a > b), extreme(|a, b| a < b));
    assert_eq!(j.max_effort.time, highest);
    assert_eq!(j.min_effort.time, lowest);
    assert!((j.max_effort.value - tau(highest)).abs() < 1e-9);
    assert!((j.min_effort.value - tau(lowest)).abs() < 1e-9);
    assert!((j.min_effort.q[0] - q(lowest)).abs() < 1e-12);
    assert!(j.max_effort.value > 0.0 && j.min_effort.value < 0.0);
    let mean = simpson(tau, 0.0, 3.0, 200_000) / 3.0;
    assert!(
        (j.mean_effort - mean).abs() < 1e-5 * mean.abs().max(1.0),
        "mean {} vs {mean}",
        j.mean_effort
    );
    let energy = simpson(|t| (tau(t) * qd(t)).abs(), 0.0, 3.0, 600_000);
    assert!(
        (report.energy - energy).abs() < 1e-5 * energy,
        "E {} vs {energy}",
        report.energy
    );
    assert!((j.energy - energy).abs() < 1e-5 * energy);
    let peak_power = times
        .iter()
        .map(|&t| (tau(t) * qd(t)).abs())
        .fold(0.0, f64::max);
    assert!((j.peak_power.value - peak_power).abs() < 1e-9);
    assert!((j.peak_speed.value.abs() - a * w).abs() < 1e-12);
    // Limits: effort 15 N m passes (peak is about 11), velocity 3 rad/s fails (a w = 3.77).
    assert_eq!(j.effort, Check::Pass { limit: 15.0 });
    assert_eq!(j.velocity, Check::Fail { limit: 3.0 });
    assert!(!report.passed());
}

#[test]
fn planar_2r_energy_matches_the_reference_interpreter() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let robot = load(&root.join("examples/robots/planar_2r.toml"));
    let traj = trajectory::load(
        &root.join("examples/trajectories/planar_2r_swing.toml"),
        &robot,
    )
    .unwrap();
    let report = analyze(&robot, &RuntimeDynamics::new(&robot), &traj, |_| {});
    let state = |t: f64| {
        let s: Vec<_> = traj.laws.iter().map(|l| l.sample(t)).collect();
        let q: Vec<f64> = s.iter().map(|s| s.q).collect();
        let qd: Vec<f64> = s.iter().map(|s| s.qd).collect();
        let qdd: Vec<f64> = s.iter().map(|s| s.qdd).collect();
        let tau = reference::inverse_dynamics(&robot, &q, &qd, &qdd);
        (qd, tau)
    };
    let power = |t: f64| {
        let (qd, tau) = state(t);
        (tau[0] * qd[0]).abs() + (tau[1] * qd[1]).abs()
    };
    let energy = simpson(power, 0.0, 4.0, 40_000);
    assert!(
        (report.energy - energy).abs() < 1e-4 * energy,
        "E {} vs {energy}",
        report.energy
    );
    for (i, j) in report.joints.iter().enumerate() {
        let (_, tau) = state(j.peak_torque.time);
        assert!((tau[i] - j.peak_torque.value).abs() < 1e-9 * tau[i].abs().max(1.0));
        let best = (0..=4000)
            .map(|k| state(k as f64 / 1000.0).1[i].abs())
            .fold(0.0, f64::max);
        assert!((best - j.peak_torque.value.abs()).abs() < 1e-9 * best);
    }
}

/// Paper 002's study redone: its ADAMS motion, verbatim and sampled as ADAMS did (0.1 s),
/// on the bundled arm. The paper prints when each joint's torque peaks (section 3); the
/// arm's home pose, joint order and payload place (examples/robots/arm5_dh.toml) are what
/// make those times come out, and the magnitudes are the paper's within a factor of 1.5.
#[test]
fn paper_002_peaks_fall_when_the_paper_says() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let robot = load(&root.join("examples/robots/arm5_dh.toml"));
    let traj =
        trajectory::load(&root.join("examples/trajectories/arm5_paper.toml"), &robot).unwrap();
    assert_eq!((traj.duration, traj.samples()), (30.0, 301));
    let report = analyze(&robot, &RuntimeDynamics::new(&robot), &traj, |_| {});
    assert!(
        report.passed(),
        "the arm's limits hold under the paper's motion"
    );
    // (joint, the paper's peak in N mm, its time): joints 1, 2, 3 and 5 by their largest
    // torque, joint 4 by each sign (335 N mm at 20.0 s and -333 N mm at 19.0 s).
    let close = |got: f64, want: f64| (got - want).abs() < 0.05;
    for (j, paper, time) in [
        (0, 677.0, 13.6),
        (1, 39_960.0, 2.9),
        (2, 21_163.0, 2.9),
        (4, 1_395.0, 2.9),
    ] {
        let peak = &report.joints[j].peak_torque;
        assert!(close(peak.time, time), "joint {}: {peak:?}", j + 1);
        let ratio = peak.value.abs() * 1000.0 / paper;
        assert!(
            (1.0 / 1.5..1.5).contains(&ratio),
            "joint {}: {ratio}",
            j + 1
        );
    }
    // The roll's extremes are its turn's acceleration and deceleration (18 to 21 s).
    let roll = &report.joints[3];
    let times = [roll.max_effort.time, roll.min_effort.time];
    assert!(times.iter().all(|t| (18.8..=20.2).contains(t)), "{times:?}");
    assert!((times[0] - times[1]).abs() > 1.0, "{times:?}");
    for extreme in [roll.max_effort.value, roll.min_effort.value] {
        assert!((0.2..0.7).contains(&(extreme.abs())), "{extreme}");
    }
    // Joint 5's most negative torque at 10.2 s, as the paper's (1,342 N mm there).
    assert!(close(report.joints[4].min_effort.time, 10.2));
}

fn scara() -> (dyngen::Robot, Trajectory) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let robot = load(&root.join("examples/robots/scara_rrp.toml"));
    let traj = trajectory::load(
        &root.join("examples/trajectories/scara_rrp_cycloidal.toml"),
        &robot,
    )
    .unwrap();
    (robot, traj)
}

#[test]
fn ctc_with_an_exact_model_follows_the_error_equation() {
    let (robot, traj) = scara();
    let (kp, kd) = (50.0, 100.0);
    let gains = Gains {
        kp: vec![kp; 3],
        kd: vec![kd; 3],
    };
    let plant = RuntimeDynamics::new(&robot);
    // e = q_d - q starts at -e0 with e' = 0 (the trajectory starts at rest).
    let e0 = -0.01;
    let disc = (kd * kd - 4.0 * kp).sqrt();
    let (r1, r2) = ((-kd + disc) / 2.0, (-kd - disc) / 2.0);
    let c1 = e0 * r2 / (r2 - r1);
    let c2 = e0 - c1;
    let analytic = |t: f64| c1 * (r1 * t).exp() + c2 * (r2 * t).exp();
    let mut worst = 0.0f64;
    let tracking = ctc::simulate(&plant, &plant, &traj, &gains, 1e-3, &[0.01; 3], |s| {
        for &e in s.error {
            worst = worst.max((e - analytic(s.t)).abs());
        }
    });
    assert!(tracking.finite);
    assert_eq!(tracking.steps, 2000);
    assert!(
        worst < 1e-8,
        "largest deviation from the analytic error {worst:e}"
    );
    for e in &tracking.final_error {
        assert!((e - analytic(2.0)).abs() < 1e-8);
    }
}

#[test]
fn ctc_with_mismatch_and_unmodelled_friction_stays_bounded() {
    let (robot, traj) = scara();
    let gains = Gains {
        kp: vec![50.0; 3],
        kd: vec![100.0; 3],
    };
    let plant = RuntimeDynamics::new(&robot);
    let model = RuntimeDynamics::new(&ctc::controller_model(&robot, 0.2, true));
    let tracking = ctc::simulate(&plant, &model, &traj, &gains, 1e-3, &[0.0; 3], |_| {});
    assert!(tracking.finite);
    // The loop sees e'' + K_D e' + K_P e = d with d the unmodelled friction and the 20 %
    // inertia error, over the mass: for the quill |d| <= (10 N + 60 N s/m * 0.105 m/s)
    // / 1.15 kg + 0.2 * 0.28 m/s^2 = 14.2 m/s^2, so |e| <= |d| / K_P = 0.28 m; the arms'
    // bounds are smaller (their friction is divided by M of several kg m^2).
    let bounds = [0.05, 0.05, 0.28];
    for (i, e) in tracking.max_error.iter().enumerate() {
        assert!(*e > 1e-5, "joint {i}: the mismatch must show ({e})");
        assert!(*e < bounds[i], "joint {i}: error {e} beyond {}", bounds[i]);
    }
    let exact = ctc::simulate(&plant, &plant, &traj, &gains, 1e-3, &[0.0; 3], |_| {});
    assert!(
        exact.max_error.iter().all(|e| *e < 1e-9),
        "{:?}",
        exact.max_error
    );
}

#[test]
fn dc_motor_current_voltage_and_energies_match_the_motor_law() {
    let robot = load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/motor_joint.toml"));
    let (n, r, k, kd, b) = (50.0, 0.8, 0.05, 2e-5, 0.3);
    let inertia = 0.02 + n * n * 2e-5;
    let (a, f) = (2.0, 0.5);
    let w = 2.0 * std::f64::consts::PI * f;
    let traj = Trajectory {
        laws: vec![Law::Sinusoid {
            offset: 0.0,
            amplitude: a,
            frequency: f,
            phase: 0.0,
        }],
        duration: 2.0,
        sample_rate: 1000.0,
    };
    let qd = |t: f64| a * w * (w * t).cos();
    let qdd = |t: f64| -a * w * w * (w * t).sin();
    let current = |t: f64| ((inertia * qdd(t) + b * qd(t)) / n + kd * n * qd(t)) / k;
    let voltage = |t: f64| r * current(t) + k * n * qd(t);
    let report = analyze(&robot, &RuntimeDynamics::new(&robot), &traj, |_| {});
    let e = report.joints[0].electrical.as_ref().expect("a DC motor");
    let copper = simpson(|t| r * current(t).powi(2), 0.0, 2.0, 200_000);
    let drawn = simpson(|t| (voltage(t) * current(t)).max(0.0), 0.0, 2.0, 400_000);
    assert!(
        (e.copper_loss - copper).abs() < 1e-5 * copper,
        "{} vs {copper}",
        e.copper_loss
    );
    assert!(
        (e.energy - drawn).abs() < 1e-4 * drawn,
        "{} vs {drawn}",
        e.energy
    );
    assert!((current(e.peak_current.time) - e.peak_current.value).abs() < 1e-9);
    assert!((voltage(e.peak_voltage.time) - e.peak_voltage.value).abs() < 1e-9);
    // The supply provides the mechanical work plus the losses, so it exceeds both.
    assert!(e.energy > e.copper_loss && e.energy > report.energy * 0.5);
}
