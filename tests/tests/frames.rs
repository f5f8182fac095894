//! Frame kinematics: the generator's traced frame functions against the reference's own route
//! on every bundled robot and on random trees, their internal consistency (`J qd` is the
//! velocity the recursion computes, and `d/dt (J qd) = J qdd + J' qd` along a motion), and
//! Pinocchio's numbers (`tests/fixtures/pinocchio/frames`).

use dyngen::Robot;
use dyngen::generate::Traced;
use dyngen::reference as r;
use dyngen_tests::{Rng, assert_close, load, load_text, random_q, random_robot_toml};
mod pinocchio_frames;

/// Frame function `name` of the traced module for frame `k`.
fn call(traced: &[Traced], name: &str, k: usize, q: &[f64], qd: &[f64]) -> Vec<f64> {
    let t = traced
        .iter()
        .find(|t| t.name == name)
        .unwrap_or_else(|| panic!("no function {name}"));
    let args: Vec<&[f64]> = [q, qd][..t.args.len()].to_vec();
    t.call_case(k, &args)
        .expect("frame functions have no guards")
}

fn row_major(m: &nalgebra::DMatrix<f64>) -> Vec<f64> {
    m.transpose().iter().copied().collect()
}

/// Every frame at `samples` random states, generated (traced) against the reference.
fn check_against_reference(robot: &Robot, seed: u64, samples: usize) {
    let traced = dyngen::System::Robot(robot.clone()).trace();
    let mut rng = Rng::new(seed);
    let n = robot.dof();
    for _ in 0..samples {
        let q = random_q(robot, &mut rng);
        let qd = rng.vector(n, -2.0, 2.0);
        for (k, frame) in robot.frames.iter().enumerate() {
            let w = |f: &str| format!("{}: {f} of {:?}", robot.name, frame.link);
            let (rotation, origin) = r::frame_pose(robot, &q, k);
            let mut pose = row_major(&nalgebra::DMatrix::from_fn(3, 3, |i, j| rotation[(i, j)]));
            pose.extend(origin.iter());
            assert_close(
                &w("frame_pose"),
                &call(&traced, "frame_pose", k, &q, &qd),
                &pose,
                1e-9,
            );
            let jacobian = r::frame_jacobian(robot, &q, k);
            assert_close(
                &w("frame_jacobian"),
                &call(&traced, "frame_jacobian", k, &q, &qd),
                &row_major(&jacobian),
                1e-9,
            );
            let velocity = r::frame_velocity(robot, &q, &qd, k);
            assert_close(
                &w("frame_velocity"),
                &call(&traced, "frame_velocity", k, &q, &qd),
                velocity.as_slice(),
                1e-9,
            );
            let bias = r::frame_bias_acceleration(robot, &q, &qd, k);
            assert_close(
                &w("frame_bias_acceleration"),
                &call(&traced, "frame_bias_acceleration", k, &q, &qd),
                bias.as_slice(),
                1e-9,
            );
        }
    }
}

fn bundled() -> Vec<Robot> {
    dyngen_examples::bundled_robots()
        .iter()
        .map(|p| load(p))
        .collect()
}

#[test]
fn every_frame_of_every_bundled_robot_agrees_with_the_reference() {
    for robot in bundled() {
        assert!(robot.frames.len() > robot.dof(), "{}", robot.name);
        check_against_reference(&robot, 11, 5);
    }
}

#[test]
fn every_frame_of_two_hundred_random_trees_agrees_with_the_reference() {
    for seed in 0..200 {
        let robot = load_text("random.toml", &random_robot_toml(seed, 8));
        check_against_reference(&robot, seed, 2);
    }
}

/// `J qd` equals the recursion's velocity, and the time derivative of `J(q) qd` along
/// `q(t) = q + qd t + qdd t^2 / 2` is `J qdd + J' qd` (central differences).
#[test]
fn the_frame_functions_agree_with_each_other() {
    for robot in bundled() {
        let traced = dyngen::System::Robot(robot.clone()).trace();
        let n = robot.dof();
        let mut rng = Rng::new(5);
        let q = random_q(&robot, &mut rng);
        let qd = rng.vector(n, -2.0, 2.0);
        let qdd = rng.vector(n, -5.0, 5.0);
        let times = |j: &[f64], v: &[f64]| -> Vec<f64> {
            j.chunks(n)
                .map(|row| row.iter().zip(v).map(|(a, b)| a * b).sum())
                .collect()
        };
        for k in 0..robot.frames.len() {
            let w = |what: &str| format!("{}: {what} of {:?}", robot.name, robot.frames[k].link);
            let j = call(&traced, "frame_jacobian", k, &q, &qd);
            let v = call(&traced, "frame_velocity", k, &q, &qd);
            assert_close(&w("J qd"), &times(&j, &qd), &v, 1e-12);
            let h = 1e-6;
            let velocity_at = |t: f64| {
                let qt: Vec<f64> = (0..n)
                    .map(|i| q[i] + qd[i] * t + 0.5 * qdd[i] * t * t)
                    .collect();
                let qdt: Vec<f64> = (0..n).map(|i| qd[i] + qdd[i] * t).collect();
                times(&call(&traced, "frame_jacobian", k, &qt, &qdt), &qdt)
            };
            let (plus, minus) = (velocity_at(h), velocity_at(-h));
            let derivative: Vec<f64> = plus
                .iter()
                .zip(&minus)
                .map(|(p, m)| (p - m) / (2.0 * h))
                .collect();
            let bias = call(&traced, "frame_bias_acceleration", k, &q, &qd);
            let want: Vec<f64> = times(&j, &qdd)
                .iter()
                .zip(&bias)
                .map(|(a, b)| a + b)
                .collect();
            assert_close(&w("d/dt (J qd)"), &derivative, &want, 1e-6);
        }
    }
}

/// Pinocchio's frame placements, LOCAL_WORLD_ALIGNED Jacobians, velocities and classical
/// accelerations, every BODY frame by name, columns matched to joints by name.
#[test]
fn frames_agree_with_pinocchio() {
    let fixtures = pinocchio_frames::fixtures("frames");
    assert_eq!(fixtures.len(), 8);
    for fixture in &fixtures {
        let (json, robot, theirs) = (&fixture.json, &fixture.robot, &fixture.theirs);
        let traced = dyngen::System::Robot(robot.clone()).trace();
        let nv = theirs.len();
        let ours = |v: &serde_json::Value| fixture.vector(v);
        let flat = |v: &serde_json::Value| -> Vec<f64> {
            match v.as_array().unwrap()[0].as_array() {
                Some(_) => v
                    .as_array()
                    .unwrap()
                    .iter()
                    .flat_map(|row| row.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
                    .collect(),
                None => v
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect(),
            }
        };
        let mut compared = 0;
        for state in json["states"].as_array().unwrap() {
            let (q, qd) = (ours(&state["q"]), ours(&state["v"]));
            for (name, want) in state["frames"].as_object().unwrap() {
                let k = robot
                    .frames
                    .iter()
                    .position(|f| f.link == *name)
                    .unwrap_or_else(|| panic!("{}: no frame {name}", robot.name));
                let w = |f: &str| format!("{}: {f} of {name}", robot.name);
                let mut pose = flat(&want["rotation"]);
                pose.extend(flat(&want["translation"]));
                assert_close(
                    &w("pose"),
                    &call(&traced, "frame_pose", k, &q, &qd),
                    &pose,
                    1e-10,
                );
                // Their columns are Pinocchio's joints; ours ours.
                let theirs_j = flat(&want["jacobian"]);
                let jacobian: Vec<f64> = (0..6)
                    .flat_map(|row| theirs.iter().map(move |&c| (row, c)))
                    .map(|(row, c)| theirs_j[row * nv + c])
                    .collect();
                assert_close(
                    &w("jacobian"),
                    &call(&traced, "frame_jacobian", k, &q, &qd),
                    &jacobian,
                    1e-10,
                );
                assert_close(
                    &w("velocity"),
                    &call(&traced, "frame_velocity", k, &q, &qd),
                    &flat(&want["velocity"]),
                    1e-10,
                );
                assert_close(
                    &w("bias acceleration"),
                    &call(&traced, "frame_bias_acceleration", k, &q, &qd),
                    &flat(&want["bias_acceleration"]),
                    1e-10,
                );
                compared += 1;
            }
        }
        assert!(
            compared >= 12 * robot.dof(),
            "{}: {compared} frames",
            robot.name
        );
    }
}
