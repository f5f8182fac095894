//! `dyngen identify` and `dyngen excite` end to end: a "real" UR5 whose bodies are heavier or
//! lighter than its URDF says, measured along an exciting motion with noisy torques (the
//! reference interpreter computes them); identification recovers its base parameters within
//! a few standard deviations, the identified model predicts held-out torques to the noise,
//! and the URDF's model does not. Then the errors a user meets, each located.

use dyngen::algo::prepare::Model;
use dyngen::reference as r;
use dyngen::trajectory::Trajectory;
use dyngen_tests::{Rng, load, standard, with_parameters};
use serde_json::Value;
use std::fmt::Write;
use std::path::{Path, PathBuf};

const NOISE: f64 = 0.05;

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dyngen-identify-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

fn run(args: &[&str]) -> Result<String, String> {
    let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    let mut out = Vec::new();
    dyngen::cli::run(&args, &mut out)
        .map(|()| String::from_utf8(out).expect("UTF-8"))
        .map_err(|f| f.message)
}

fn gaussian(rng: &mut Rng) -> f64 {
    let (u, v) = (rng.uniform(1e-12, 1.0), rng.uniform(0.0, 1.0));
    (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
}

/// Samples of `truth` along `t` (every `step` s from `start`), torques with noise; with
/// `rates` false the file has no qd and qdd columns.
fn measure(
    truth: &dyngen::Robot,
    t: &Trajectory,
    start: f64,
    samples: usize,
    rng: &mut Rng,
    rates: bool,
) -> String {
    let n = truth.dof();
    let mut csv = String::from("t");
    for j in &truth.joints {
        let symbols: &[&str] = if rates {
            &["q", "qd", "qdd", "tau"]
        } else {
            &["q", "tau"]
        };
        for s in symbols {
            write!(csv, ",{s}[{}]", j.name).unwrap();
        }
    }
    csv.push('\n');
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for k in 0..samples {
        let time = start + k as f64 / t.sample_rate;
        t.sample(time, &mut q, &mut qd, &mut qdd);
        let tau = r::inverse_dynamics(truth, &q, &qd, &qdd);
        write!(csv, "{time}").unwrap();
        for j in 0..n {
            let measured = tau[j] + NOISE * gaussian(rng);
            if rates {
                write!(csv, ",{},{},{},{measured}", q[j], qd[j], qdd[j]).unwrap();
            } else {
                write!(csv, ",{},{measured}", q[j]).unwrap();
            }
        }
        csv.push('\n');
    }
    csv
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

#[test]
fn identification_recovers_a_heavier_ur5_from_noisy_torques() {
    let urdf = dyngen_examples::robots_dir().join("ur5.urdf");
    let robot = load(&urdf);
    let model = Model::new(&robot);
    let excitation = dyngen::identify::excite(&robot, &model, 10.0, 5, 100.0, 80);
    assert!(
        excitation.condition_number < 1e4,
        "{}",
        excitation.condition_number
    );
    // The real robot: each body scaled by its own factor.
    let mut rng = Rng::new(61);
    let mut truth_p: Vec<f64> = standard(&robot).iter().map(|(_, v)| *v).collect();
    for i in 0..robot.dof() {
        let s = rng.uniform(0.7, 1.3);
        truth_p[10 * i..10 * i + 10]
            .iter_mut()
            .for_each(|x| *x *= s);
    }
    let truth = with_parameters(&robot, &truth_p);
    let true_base: Vec<f64> = (model.base().combinations.iter())
        .map(|terms| terms.iter().map(|&(k, c)| c * truth_p[k]).sum())
        .collect();
    let t = &excitation.trajectory;
    let (train, held) = (temp("train.csv"), temp("held.csv"));
    std::fs::write(&train, measure(&truth, t, 0.0, 1000, &mut rng, true)).unwrap();
    std::fs::write(&held, measure(&truth, t, 0.37, 600, &mut rng, true)).unwrap();
    let output = temp("identified.json");
    let text = run(&[
        "identify",
        urdf.to_str().unwrap(),
        train.to_str().unwrap(),
        "--validate",
        held.to_str().unwrap(),
        "--json",
        "-o",
        output.to_str().unwrap(),
    ])
    .unwrap_or_else(|e| panic!("{e}"));
    let report: Value = serde_json::from_str(&text).expect("JSON");
    let estimates = report["base_parameters"].as_array().expect("list");
    assert_eq!(estimates.len(), true_base.len());
    for (e, truth) in estimates.iter().zip(&true_base) {
        let (value, std) = (e["value"].as_f64().unwrap(), e["std"].as_f64().unwrap());
        assert!(
            (value - truth).abs() <= 5.0 * std + 1e-12,
            "{}: {value} vs {truth} (std {std})",
            e["name"]
        );
    }
    let validation = floats(&report["validation_rms"]);
    let nominal = floats(&report["nominal_validation_rms"]);
    for &v in &validation {
        assert!(
            v > 0.8 * NOISE && v < 1.2 * NOISE,
            "held-out RMS {v} vs noise {NOISE}"
        );
    }
    assert!(
        nominal.iter().fold(0.0f64, |m, &x| m.max(x)) > 5.0 * NOISE,
        "the URDF's model should miss the heavier robot: {nominal:?}"
    );
    // The training residual (from the sums) is the noise too, and what a second pass over
    // the samples with the estimate gives.
    let values: Vec<f64> = estimates
        .iter()
        .map(|e| e["value"].as_f64().unwrap())
        .collect();
    let joints: Vec<&str> = robot.joints.iter().map(|j| j.name.as_str()).collect();
    let text = std::fs::read_to_string(&train).unwrap();
    let samples =
        dyngen::identify::read_csv(&train, &text, &joints, dyngen::identify::DEFAULT_CUTOFF)
            .unwrap_or_else(|e| panic!("{e}"));
    let second_pass = dyngen::identify::rms(&model, &values, &samples);
    for (j, (&from_sums, &passed)) in floats(&report["train_rms"])
        .iter()
        .zip(&second_pass)
        .enumerate()
    {
        // The residual is large enough for the estimate to take it from the sums.
        let squares: f64 = samples.tau.iter().map(|t| t[j] * t[j]).sum();
        let residual = passed * passed * samples.len() as f64;
        assert!(residual > dyngen::identify::EXACT_FIT * squares);
        assert!(
            from_sums > 0.8 * NOISE && from_sums < 1.2 * NOISE,
            "train RMS {from_sums} vs noise {NOISE}"
        );
        assert!(
            (from_sums - passed).abs() < 1e-7 * passed,
            "train RMS from the sums {from_sums} vs a second pass {passed}"
        );
    }
    assert!(report["condition_number"].as_f64().unwrap() < 1e4);
    // The written standard parameters give the identified base parameters.
    let written: Value =
        serde_json::from_str(&std::fs::read_to_string(&output).unwrap()).expect("JSON");
    let params: Vec<f64> = (written["parameters"].as_array().unwrap().iter())
        .map(|p| p["value"].as_f64().unwrap())
        .collect();
    assert_eq!(params.len(), model.parameters.len());
    for (terms, e) in model.base().combinations.iter().zip(estimates) {
        let b: f64 = terms.iter().map(|&(k, c)| c * params[k]).sum();
        let value = e["value"].as_f64().unwrap();
        assert!(
            (b - value).abs() <= 1e-8 * value.abs().max(1.0),
            "{b} vs {value}"
        );
    }
}

/// Without rate columns the rates come from low-passed positions; the estimate is then
/// still close (the filter's and the differences' errors are small at 200 Hz).
#[test]
fn identification_derives_rates_from_positions() {
    let urdf = dyngen_examples::robots_dir().join("planar_2r.toml");
    let robot = load(&urdf);
    let model = Model::new(&robot);
    let excitation = dyngen::identify::excite(&robot, &model, 5.0, 3, 200.0, 40);
    let mut rng = Rng::new(62);
    let data = temp("positions.csv");
    let csv = measure(&robot, &excitation.trajectory, 0.0, 1000, &mut rng, false);
    std::fs::write(&data, csv).unwrap();
    let text = run(&[
        "identify",
        urdf.to_str().unwrap(),
        data.to_str().unwrap(),
        "--json",
        "--cutoff",
        "8",
    ])
    .unwrap_or_else(|e| panic!("{e}"));
    let report: Value = serde_json::from_str(&text).expect("JSON");
    for (e, nominal) in
        (report["base_parameters"].as_array().unwrap().iter()).zip(&model.base().values)
    {
        let value = e["value"].as_f64().unwrap();
        assert!(
            (value - nominal).abs() <= 0.02 * nominal.abs().max(0.1),
            "{}: {value} vs {nominal}",
            e["name"]
        );
    }
    let human = run(&["identify", urdf.to_str().unwrap(), data.to_str().unwrap()]).unwrap();
    assert!(
        human.contains("rates derived from low-passed positions"),
        "{human}"
    );
}

#[test]
fn excite_writes_a_trajectory_within_the_limits() {
    let toml = dyngen_examples::robots_dir().join("puma560.toml");
    let file = temp("excite.toml");
    run(&[
        "excite",
        toml.to_str().unwrap(),
        "--iterations",
        "30",
        "--harmonics",
        "3",
        "-o",
        file.to_str().unwrap(),
    ])
    .unwrap_or_else(|e| panic!("{e}"));
    let robot = load(&toml);
    let t = dyngen::trajectory::load(&file, &robot).unwrap_or_else(|e| panic!("{e}"));
    let n = robot.dof();
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for k in 0..1000 {
        t.sample(t.duration * k as f64 / 1000.0, &mut q, &mut qd, &mut qdd);
        for (j, joint) in robot.joints.iter().enumerate() {
            if let (Some(lo), Some(hi)) = (joint.limits.lower, joint.limits.upper) {
                assert!(
                    q[j] >= lo && q[j] <= hi,
                    "{}: {} not in [{lo}, {hi}]",
                    joint.name,
                    q[j]
                );
            }
            if let Some(v) = joint.limits.velocity {
                assert!(qd[j].abs() <= v, "{}: speed {}", joint.name, qd[j]);
            }
        }
    }
    // The file is a trajectory `dyngen analyze` runs.
    let out = temp("excite-analysis");
    run(&[
        "analyze",
        toml.to_str().unwrap(),
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(out.join("analysis.csv").exists());
}

fn failure(args: &[&str]) -> String {
    run(args).expect_err("should fail")
}

fn write(name: &str, text: &str) -> PathBuf {
    let path = temp(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn identify_errors_are_located_and_say_what_to_do() {
    let urdf = dyngen_examples::robots_dir().join("planar_2r.toml");
    let robot = urdf.to_str().unwrap();
    let missing = write(
        "missing.csv",
        "t,q[shoulder],tau[shoulder],q[elbow],tau[elbo]\n0,0,0,0,0\n",
    );
    let m = failure(&["identify", robot, missing.to_str().unwrap()]);
    assert!(
        m.contains("missing.csv:1: error: no column `tau[elbow]`"),
        "{m}"
    );
    assert!(m.contains("did you mean `tau[elbo]`"), "{m}");
    let bad = write(
        "bad.csv",
        "t,q[shoulder],tau[shoulder],q[elbow],tau[elbow]\n0,0,0,0,0\n0.01,0,zero,0,0\n",
    );
    let m = failure(&["identify", robot, bad.to_str().unwrap()]);
    assert!(
        m.contains("bad.csv:3:8: error: `zero` in column `tau[shoulder]` is not a finite number"),
        "{m}"
    );
    let short = write(
        "short.csv",
        "t,q[shoulder],qd[shoulder],qdd[shoulder],tau[shoulder],q[elbow],qd[elbow],qdd[elbow],tau[elbow]\n0,0,0,0,0,0,0,0,0\n0.1,0,0,0,0,0,0,0,0\n",
    );
    let m = failure(&["identify", robot, short.to_str().unwrap()]);
    assert!(
        m.contains("2 samples are too few to identify 7 base parameters"),
        "{m}"
    );
    // Standing still: only gravity's parameters are seen.
    let mut still = String::from(
        "t,q[shoulder],qd[shoulder],qdd[shoulder],tau[shoulder],q[elbow],qd[elbow],qdd[elbow],tau[elbow]\n",
    );
    for k in 0..50 {
        writeln!(still, "{},0.3,0,0,1,0.2,0,0,0.5", k as f64 * 0.01).unwrap();
    }
    let still = write("still.csv", &still);
    let m = failure(&["identify", robot, still.to_str().unwrap()]);
    assert!(m.contains("does not excite every base parameter"), "{m}");
    assert!(m.contains("dyngen excite"), "{m}");
    let jump = write(
        "jump.csv",
        &format!(
            "t,q[shoulder],tau[shoulder],q[elbow],tau[elbow]\n{}",
            (0..20)
                .map(|k| format!(
                    "{},0,0,0,0\n",
                    if k < 10 {
                        k as f64 * 0.01
                    } else {
                        k as f64 * 0.02
                    }
                ))
                .collect::<String>()
        ),
    );
    let m = failure(&["identify", robot, jump.to_str().unwrap()]);
    assert!(m.contains("jump.csv:12: error: the step 0.11"), "{m}");
    let mechanism = dyngen_examples::robots_dir().join("../mechanisms/rrs3.toml");
    let m = failure(&[
        "identify",
        mechanism.to_str().unwrap(),
        bad.to_str().unwrap(),
    ]);
    assert!(m.contains("is a parallel mechanism"), "{m}");
    let m = failure(&["identify", robot, bad.to_str().unwrap(), "--cutoff", "-1"]);
    assert!(m.contains("--cutoff is a low-pass frequency"), "{m}");
}

/// The header of a CSV file.
fn header(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).expect("the CSV");
    let first = text.lines().next().expect("a header");
    first.split(',').map(str::to_owned).collect()
}

#[test]
fn analysis_csvs_name_each_columns_unit_plots_split_by_unit_and_identify_reads_them() {
    let robots = dyngen_examples::robots_dir();
    let trajectories = robots.join("../trajectories");
    // The SCARA: joints 1 and 2 revolute, joint 3 prismatic, on a motion that excites every
    // base parameter (its bundled cycloidal move turns both arms by one law: see below).
    let out = temp("units-scara");
    let robot = robots.join("scara_rrp.toml");
    let motion = temp("units-scara-exciting.toml");
    let analyze = |motion: &Path, out: &Path| {
        run(&[
            "analyze",
            robot.to_str().unwrap(),
            motion.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .unwrap_or_else(|e| panic!("{e}"))
    };
    run(&[
        "excite",
        robot.to_str().unwrap(),
        "--duration",
        "4",
        "-o",
        motion.to_str().unwrap(),
    ])
    .unwrap_or_else(|e| panic!("{e}"));
    analyze(&motion, &out);
    let csv = out.join("analysis.csv");
    let columns = header(&csv);
    for want in [
        "t (s)",
        "q[joint1] (rad)",
        "qd[joint1] (rad/s)",
        "qdd[joint1] (rad/s^2)",
        "tau[joint1] (N m)",
        "power[joint1] (W)",
        "q[joint3] (m)",
        "qdd[joint3] (m/s^2)",
        "tau[joint3] (N)",
    ] {
        assert!(
            columns.iter().any(|c| c == want),
            "no `{want}` in {columns:?}"
        );
    }
    let svg = |name: &str| std::fs::read_to_string(out.join(name)).unwrap_or_default();
    let (torque, force) = (svg("torque.svg"), svg("force.svg"));
    assert!(torque.contains("joint1") && torque.contains("N m") && !torque.contains("joint3"));
    assert!(force.contains("joint3") && !force.contains("joint1"));
    assert!(svg("velocity.svg").contains("m/s") && svg("velocity.svg").contains("rad/s"));
    // identify reads what analyze wrote, units and all.
    let text = std::fs::read_to_string(&csv).unwrap();
    let joints = ["joint1", "joint2", "joint3"];
    let data = dyngen::identify::read_csv(&csv, &text, &joints, dyngen::identify::DEFAULT_CUTOFF)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(data.len(), text.lines().count() - 1);
    assert!(!data.derived, "qd and qdd come from their columns");
    let row: Vec<f64> = text
        .lines()
        .nth(500)
        .unwrap()
        .split(',')
        .map(|c| c.parse().unwrap())
        .collect();
    let tau3 = columns.iter().position(|c| c == "tau[joint3] (N)").unwrap();
    assert_eq!(data.tau[499][2], row[tau3]);
    // Its table gives each base parameter's unit and each joint's error in its effort unit.
    let table = run(&["identify", robot.to_str().unwrap(), csv.to_str().unwrap()])
        .unwrap_or_else(|e| panic!("{e}"));
    // The cells after a row's name: columns are separated by two spaces or more.
    let cells_of = |name: &str| -> Vec<String> {
        let line = (table.lines())
            .find(|l| l.trim_start().starts_with(name))
            .unwrap_or_else(|| panic!("no row `{name}` in\n{table}"));
        line[line.find(name).unwrap() + name.len()..]
            .split("  ")
            .map(str::trim)
            .filter(|c| !c.is_empty())
            .map(str::to_owned)
            .collect()
    };
    let unit_of = |name: &str| cells_of(name).into_iter().next().unwrap_or_default();
    assert!(table.contains("unit"), "{table}");
    assert_eq!(unit_of("quill.m "), "kg");
    assert_eq!(unit_of("joint1.fv "), "N m s/rad");
    assert_eq!(unit_of("joint3.fv "), "N s/m");
    assert_eq!(unit_of("joint3.fc "), "N");
    assert!(unit_of("joint1 ").starts_with("N m"), "{table}");
    // Noise-free torques of the description: identify gives its values back.
    let value_of = |name: &str| -> f64 { cells_of(name)[1].parse().unwrap() };
    assert!((value_of("quill.m ") - 1.15).abs() < 1e-6, "{table}");
    assert!((value_of("joint3.fc ") - 10.0).abs() < 1e-6, "{table}");
    // The cycloidal move turns both arms by one law, so their accelerations are
    // proportional and the arms' inertias cannot be told apart: refused, not estimated
    // from round-off.
    let cycloidal = temp("units-scara-cycloidal");
    analyze(&trajectories.join("scara_rrp_cycloidal.toml"), &cycloidal);
    let csv = cycloidal.join("analysis.csv");
    let m = failure(&["identify", robot.to_str().unwrap(), csv.to_str().unwrap()]);
    assert!(m.contains("does not excite every base parameter"), "{m}");

    // A mechanism: platform pose columns, forces of its prismatic legs, torques of its
    // actuated universal joints, each in its own plot.
    let out = temp("units-ups3");
    let mechanism = robots.join("../mechanisms/ups3_bionic.toml");
    let motion = trajectories.join("ups3_bionic_paper.toml");
    run(&[
        "analyze",
        mechanism.to_str().unwrap(),
        motion.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
    .unwrap_or_else(|e| panic!("{e}"));
    let columns = header(&out.join("analysis.csv"));
    for want in [
        "pose[x] (m)",
        "pose_rate[x] (m/s)",
        "pose[alpha] (rad)",
        "pose_acceleration[alpha] (rad/s^2)",
        "force[leg1.length] (N)",
        "rate[leg1.length] (m/s)",
        "torque[leg1.u1] (N m)",
        "rate[leg1.u1] (rad/s)",
        "power[leg1.u1] (W)",
    ] {
        assert!(
            columns.iter().any(|c| c == want),
            "no `{want}` in {columns:?}"
        );
    }
    let svg = |name: &str| std::fs::read_to_string(out.join(name)).unwrap_or_default();
    let (forces, torques) = (svg("actuator_forces.svg"), svg("actuator_torques.svg"));
    assert!(forces.contains("leg1.length") && !forces.contains("leg1.u1"));
    assert!(torques.contains("leg1.u1") && !torques.contains("leg1.length"));
}
