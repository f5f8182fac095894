//! The papers' analyses on the bundled mechanisms: paper 000's peak model holds on its
//! trajectory, paper 001's energy integral agrees with one computed from the reference path,
//! and paper 003's computed-torque loop follows its error equation and its actuators 1 and 3
//! share the load under a motion that keeps the mechanism's symmetry.

use dyngen::analysis::ctc::{self, Gains};
use dyngen::parallel::Mechanism;
use dyngen::parallel::analysis as pa;
use dyngen::parallel::reference::Reference;
use dyngen::parallel::runtime::Runtime;
use dyngen::trajectory::Trajectory;
use dyngen::trajectory::parse::{Target, load_for};
use std::path::PathBuf;

fn examples() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples")
}

fn inputs(mechanism: &str, trajectory: &str) -> (Mechanism, Trajectory) {
    let mech = dyngen_tests::load_mechanism(&examples().join("mechanisms").join(mechanism));
    let traj = load_for(
        &examples().join("trajectories").join(trajectory),
        &Target::of(&dyngen::System::Mechanism(mech.clone())),
    )
    .unwrap();
    (mech, traj)
}

#[test]
fn paper_000_peak_model_bounds_the_actual_peaks() {
    let (mech, traj) = inputs("ups3_bionic.toml", "ups3_bionic_paper.toml");
    let rt = Runtime::new(&mech);
    let report = pa::analyze(&rt, &traj, |_| {}).unwrap();
    assert_eq!(report.samples, 2401);
    let model = report.peak_model.unwrap();
    let overall = report
        .joints
        .iter()
        .fold(0.0f64, |m, p| m.max(p.peak_torque.value.abs()));
    assert!(
        overall > 0.0 && overall <= model.bound(),
        "{overall} vs {model:?}"
    );
    for p in &report.joints {
        let (peak, bound) = (p.peak_torque.value, p.bound.unwrap());
        assert!(
            peak.abs() <= bound,
            "{}: {peak} above its bound {bound}",
            p.name
        );
        // Taken entry by entry, each actuator's bound is close to its peak (the paper's one
        // norm over N and N m is not: 422 N for a 7.5 N peak, 148 N m for 0.39 N m).
        assert!(
            bound <= 1.25 * peak.abs(),
            "{}: bound {bound}, peak {peak}",
            p.name
        );
        assert!(p.rms_torque > 0.0 && p.rms_torque <= peak.abs());
    }
    // The lengths carry the platform's weight: each is pushed (positive force) at its peak.
    for p in report.joints.iter().filter(|p| p.name.ends_with("length")) {
        assert!(p.peak_torque.value > 0.0, "{}: {:?}", p.name, p.peak_torque);
    }
}

#[test]
fn paper_001_energy_agrees_with_the_reference_path() {
    let (mech, mut traj) = inputs("rrs3.toml", "rrs3_cycloidal.toml");
    traj.sample_rate = 20.0;
    let rt = Runtime::new(&mech);
    let report = pa::analyze(&rt, &traj, |_| {}).unwrap();
    let reference = Reference::new(&mech).unwrap();
    let n = mech.dof();
    let (mut x, mut xd, mut xdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut powers = Vec::new();
    for k in 0..traj.samples() {
        traj.sample(traj.time(k), &mut x, &mut xd, &mut xdd);
        let s = reference.state(&x, &xd, &xdd).unwrap();
        let f = s
            .jacobian
            .transpose()
            .svd(true, true)
            .solve(&s.generalized, 1e-14)
            .unwrap();
        let rates = &s.jacobian * nalgebra::DVector::from_column_slice(&xd);
        powers.push(
            f.iter()
                .zip(rates.iter())
                .map(|(f, r)| (f * r).abs())
                .sum::<f64>(),
        );
    }
    let dt = 1.0 / traj.sample_rate;
    let energy: f64 = powers.windows(2).map(|w| 0.5 * (w[0] + w[1]) * dt).sum();
    assert!(energy > 0.0);
    assert!(
        (report.energy - energy).abs() <= 1e-8 * energy,
        "{} vs {energy}",
        report.energy
    );
}

#[test]
fn paper_003_computed_torque_follows_its_error_equation() {
    let (mech, traj) = inputs("sps3u.toml", "sps3u_ctc.toml");
    let rt = Runtime::new(&mech);
    let gains = Gains {
        kp: vec![50.0; 2],
        kd: vec![100.0; 2],
    };
    let offset = [0.01, -0.005];
    let mut peak = 0.0f64;
    let tracking = ctc::simulate(&rt, &rt, &traj, &gains, 1e-3, &offset, |s| {
        let f = rt.actuator_forces(s.q, s.tau).unwrap();
        peak = peak.max(f.iter().fold(0.0f64, |m, v| m.max(v.abs())));
    });
    assert!(tracking.finite && tracking.steps == 3000);
    // e'' + 100 e' + 50 e = 0 from e(0) = -offset, e'(0) = 0.
    let disc = (100.0f64 * 100.0 - 4.0 * 50.0).sqrt();
    let (r1, r2) = ((-100.0 + disc) / 2.0, (-100.0 - disc) / 2.0);
    for (i, &o) in offset.iter().enumerate() {
        let e0 = -o;
        let (a, b) = (e0 * r2 / (r2 - r1), -e0 * r1 / (r2 - r1));
        let want = a * (r1 * 3.0).exp() + b * (r2 * 3.0).exp();
        let got = tracking.final_error[i];
        assert!(
            (got - want).abs() <= 1e-6 * want.abs(),
            "coordinate {i}: {got} vs {want}"
        );
    }
    // The 600 N load is carried by the legs.
    assert!(peak > 100.0, "{peak}");
}

/// The largest `|f_1 - f_3|` along `trajectory`, relative to the largest `|f_1|`.
fn gap_between_actuators_1_and_3(mech: &Mechanism, trajectory: &str) -> f64 {
    let traj = load_for(
        &examples().join("trajectories").join(trajectory),
        &Target::of(&dyngen::System::Mechanism(mech.clone())),
    )
    .unwrap();
    let (mut gap, mut peak) = (0.0f64, 0.0f64);
    pa::analyze(&Runtime::new(mech), &traj, |s| {
        gap = gap.max((s.effort[0] - s.effort[2]).abs());
        peak = peak.max(s.effort[0].abs());
    })
    .unwrap();
    assert!(peak > 10.0, "{peak}");
    gap / peak
}

/// Paper 003's Fig. 5: "by the symmetry of the structure the actuators 1 and 3 exert the same
/// force". The bundled layout mirrors legs 1 and 3 in the base's y-z plane, which holds leg 2
/// and the load; a tilt in alpha alone keeps that symmetry, and only the platform's products
/// of inertia ixy and ixz (which the mirror turns over) break it.
#[test]
fn paper_003_actuators_1_and_3_share_the_load_under_a_symmetric_motion() {
    let path = examples().join("mechanisms/sps3u.toml");
    let mech = dyngen_tests::load_mechanism(&path);
    let bundled = gap_between_actuators_1_and_3(&mech, "sps3u_symmetric.toml");
    assert!(bundled > 0.0 && bundled < 2e-4, "{bundled}");
    let text = std::fs::read_to_string(&path).unwrap();
    let products = "ixy = -4.208e-3, ixz = -3.14e-8";
    assert!(text.contains(products));
    let mirrored = match dyngen::load_str(&path, &text.replace(products, "ixy = 0, ixz = 0")) {
        Ok(l) => match l.system {
            dyngen::System::Mechanism(m) => m,
            dyngen::System::Robot(_) => unreachable!("sps3u is a mechanism"),
        },
        Err(e) => panic!("{e}"),
    };
    let exact = gap_between_actuators_1_and_3(&mirrored, "sps3u_symmetric.toml");
    assert!(exact < 1e-12, "{exact}");
    // A motion in beta turns the mirror's plane over: the two actuators part.
    assert!(gap_between_actuators_1_and_3(&mech, "sps3u_ctc.toml") > 1e-2);
}
