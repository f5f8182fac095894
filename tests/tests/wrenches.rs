//! Joint reaction wrenches: the generator's traced `joint_wrenches` against the reference's
//! own route (each body's Newton-Euler equations in world axes, summed over the bodies a
//! joint carries) on every bundled robot and on random trees, against Pinocchio's RNEA joint
//! forces (`tests/fixtures/pinocchio/wrenches`), and against the joint torques they must
//! give: each joint's axis against its wrench, plus rotor inertia and friction, is inverse
//! dynamics.

use dyngen::Robot;
use dyngen::generate::Traced;
use dyngen::model::JointKind;
use dyngen::reference as r;
use dyngen_tests::{Rng, assert_close, load, load_text, random_q, random_robot_toml};
mod pinocchio_frames;

fn call(traced: &[Traced], name: &str, args: &[&[f64]]) -> Vec<f64> {
    let t = traced
        .iter()
        .find(|t| t.name == name)
        .unwrap_or_else(|| panic!("no function {name}"));
    t.call(args).expect("a robot's functions have no guards")
}

/// The traced wrenches against the reference's, and what they transmit about each axis
/// against inverse dynamics, at `samples` random states.
fn check(robot: &Robot, seed: u64, samples: usize) {
    let traced = dyngen::System::Robot(robot.clone()).trace();
    let mut rng = Rng::new(seed);
    let n = robot.dof();
    for _ in 0..samples {
        let q = random_q(robot, &mut rng);
        let qd = rng.vector(n, -2.0, 2.0);
        let qdd = rng.vector(n, -5.0, 5.0);
        let ours = call(&traced, "joint_wrenches", &[&q, &qd, &qdd]);
        let reference: Vec<f64> = r::joint_wrenches(robot, &q, &qd, &qdd)
            .into_iter()
            .flatten()
            .collect();
        let w = |f: &str| format!("{}: {f}", robot.name);
        assert_close(&w("joint_wrenches"), &ours, &reference, 1e-9);
        // tau_i = axis_i . (moment or force) + n^2 I_r qdd_i + friction_i.
        let kinematics = r::kinematics(robot, &q);
        let friction = r::friction(robot, &qd);
        let transmitted: Vec<f64> = (robot.joints.iter().enumerate())
            .map(|(i, joint)| {
                let axis = kinematics.axis[i];
                let part = match joint.kind {
                    JointKind::Revolute => 3,
                    JointKind::Prismatic => 0,
                };
                let along: f64 = (0..3).map(|k| axis[k] * ours[6 * i + part + k]).sum();
                along + joint.actuator.reflected_inertia() * qdd[i] + friction[i]
            })
            .collect();
        let tau = r::inverse_dynamics(robot, &q, &qd, &qdd);
        assert_close(&w("axis . wrench"), &transmitted, tau.as_slice(), 1e-9);
    }
}

#[test]
fn every_bundled_robot_transmits_what_the_reference_computes() {
    for path in dyngen_examples::bundled_robots() {
        check(&load(&path), 31, 6);
    }
}

#[test]
fn random_trees_transmit_what_the_reference_computes() {
    for k in 0..40 {
        let seed = 0xBEEF + k;
        check(
            &load_text("random.toml", &random_robot_toml(seed, 8)),
            seed,
            2,
        );
    }
}

/// Pinocchio's `data.f` after `rnea`, turned to world axes, every joint matched by name.
#[test]
fn joint_wrenches_agree_with_pinocchio() {
    let fixtures = pinocchio_frames::fixtures("wrenches");
    assert_eq!(fixtures.len(), 8);
    for fixture in &fixtures {
        let robot = &fixture.robot;
        let traced = dyngen::System::Robot(robot.clone()).trace();
        let mut compared = 0;
        for state in fixture.json["states"].as_array().unwrap() {
            let (q, qd, qdd) = (
                fixture.vector(&state["q"]),
                fixture.vector(&state["v"]),
                fixture.vector(&state["a"]),
            );
            let rows = state["wrenches"].as_array().unwrap();
            let want: Vec<f64> = (fixture.theirs.iter())
                .flat_map(|&i| rows[i].as_array().unwrap().iter())
                .map(|x| x.as_f64().unwrap())
                .collect();
            let w = |f: &str| format!("{}: {f}", robot.name);
            let ours = call(&traced, "joint_wrenches", &[&q, &qd, &qdd]);
            assert_close(&w("joint_wrenches"), &ours, &want, 1e-10);
            let reference: Vec<f64> = r::joint_wrenches(robot, &q, &qd, &qdd)
                .into_iter()
                .flatten()
                .collect();
            assert_close(&w("reference joint_wrenches"), &reference, &want, 1e-10);
            compared += 1;
        }
        assert_eq!(compared, 12, "{}", robot.name);
    }
}

/// `analyze` reports each joint's bending moment and axial force: its CSV columns at every
/// sample are the reference's wrenches resolved about the joint's axis (the moment's part
/// perpendicular to it, the force's part along it), and the table and plots carry them.
#[test]
fn analyze_reports_each_joints_bending_moment_and_axial_force() {
    let robots = dyngen_examples::robots_dir();
    let robot_path = robots.join("puma560.toml");
    let motion = robots.join("../trajectories/puma560_pick.toml");
    let out = std::env::temp_dir().join(format!("dyngen-wrenches-{}", std::process::id()));
    let args: Vec<String> = [
        "analyze",
        robot_path.to_str().unwrap(),
        motion.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]
    .map(str::to_owned)
    .to_vec();
    let mut stdout = Vec::new();
    dyngen::cli::run(&args, &mut stdout).unwrap_or_else(|f| panic!("{}", f.message));
    let table = String::from_utf8(stdout).unwrap();
    assert!(
        table.contains("peak bending moment (N m)") && table.contains("peak axial force (N)"),
        "{table}"
    );
    for plot in ["bending.svg", "axial.svg"] {
        let svg = std::fs::read_to_string(out.join(plot)).unwrap();
        assert!(
            svg.contains("<polyline") && svg.contains("joint1"),
            "{plot}"
        );
    }
    let robot = load(&robot_path);
    let text = std::fs::read_to_string(out.join("analysis.csv")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let column = |symbol: &str, joint: &str, unit: &str| {
        let name = format!("{symbol}[{joint}] ({unit})");
        (header.iter().position(|h| *h == name)).unwrap_or_else(|| panic!("no {name}"))
    };
    let rows: Vec<Vec<f64>> = (text.lines().skip(1))
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    let (mut largest_bending, mut largest_axial) = (0.0f64, 0.0f64);
    for row in rows.iter().step_by(97) {
        let pick = |symbol: &str, unit: &str| -> Vec<f64> {
            (robot.joints.iter())
                .map(|j| row[column(symbol, &j.name, unit)])
                .collect()
        };
        let (q, qd, qdd) = (
            pick("q", "rad"),
            pick("qd", "rad/s"),
            pick("qdd", "rad/s^2"),
        );
        let wrenches = r::joint_wrenches(&robot, &q, &qd, &qdd);
        let kinematics = r::kinematics(&robot, &q);
        let (mut bending, mut axial) = (Vec::new(), Vec::new());
        for (i, w) in wrenches.iter().enumerate() {
            let axis = kinematics.axis[i];
            let force = nalgebra::Vector3::new(w[0], w[1], w[2]);
            let moment = nalgebra::Vector3::new(w[3], w[4], w[5]);
            bending.push((moment - axis * axis.dot(&moment)).norm());
            axial.push(axis.dot(&force));
        }
        largest_bending = bending.iter().fold(largest_bending, |m, x| m.max(*x));
        largest_axial = axial.iter().fold(largest_axial, |m, x| m.max(x.abs()));
        assert_close("bending", &pick("bending", "N m"), &bending, 1e-9);
        assert_close("axial", &pick("axial", "N"), &axial, 1e-9);
    }
    assert!(largest_bending > 1.0 && largest_axial > 1.0);
    std::fs::remove_dir_all(&out).ok();
}
