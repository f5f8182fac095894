//! Helpers shared by the integration tests: tolerant comparison and loading of robots.

pub use dyngen::random::{Rng, random_robot_toml};

use dyngen::generate::Traced;
use dyngen::parallel::Mechanism;
use dyngen::{Robot, System};
use std::path::Path;

/// Loads a description, panicking with the rendered diagnostics if it is invalid.
pub fn load(path: &Path) -> Robot {
    match dyngen::load_path(path) {
        Ok(loaded) => robot(loaded.system),
        Err(e) => panic!("{e}"),
    }
}

/// The robot of a loaded description, panicking on a mechanism.
pub fn robot(system: System) -> Robot {
    match system {
        System::Robot(robot) => robot,
        System::Mechanism(m) => panic!("`{}` is a mechanism, not a robot", m.name),
    }
}

/// Loads a parallel mechanism, panicking with the rendered diagnostics if it is invalid.
pub fn load_mechanism(path: &Path) -> Mechanism {
    match dyngen::load_path(path).map(|l| l.system) {
        Ok(System::Mechanism(m)) => m,
        Ok(System::Robot(r)) => panic!("`{}` is a robot, not a mechanism", r.name),
        Err(e) => panic!("{e}"),
    }
}

/// Loads description text under a made-up path.
pub fn load_text(name: &str, text: &str) -> Robot {
    match dyngen::load_str(Path::new(name), text) {
        Ok(loaded) => robot(loaded.system),
        Err(e) => panic!("{e}\n--- description ---\n{text}"),
    }
}

/// A random configuration inside the joint limits (or in [-pi, pi] without limits).
pub fn random_q(robot: &Robot, rng: &mut Rng) -> Vec<f64> {
    robot
        .joints
        .iter()
        .map(|j| match (j.limits.lower, j.limits.upper) {
            (Some(lo), Some(hi)) => rng.uniform(lo, hi),
            _ => rng.uniform(-std::f64::consts::PI, std::f64::consts::PI),
        })
        .collect()
}

/// `max |a - b| <= tol * max(1, max |b|)`: relative to the size of the expected values.
pub fn assert_close(what: &str, got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len(), "{what}: lengths differ");
    let scale = want.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    let err = got
        .iter()
        .zip(want)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(
        err <= tol * scale,
        "{what}: max error {err:e} exceeds {tol:e} x {scale:e}\n got: {got:?}\nwant: {want:?}"
    );
}

/// Function `name` of a traced robot module evaluated on f64, each argument taken from the
/// state by its name (`q`, `qd`, `qdd`, `tau`).
pub fn call(
    traced: &[Traced],
    name: &str,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    tau: &[f64],
) -> Vec<f64> {
    let t = traced
        .iter()
        .find(|t| t.name == name)
        .unwrap_or_else(|| panic!("no function {name}"));
    let args: Vec<&[f64]> = t
        .args
        .iter()
        .map(|a| match a.name {
            "q" => q,
            "qd" => qd,
            "qdd" => qdd,
            "tau" => tau,
            other => panic!("{name} takes {other}"),
        })
        .collect();
    t.call(&args).expect("a robot's functions have no guards")
}
