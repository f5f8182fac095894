//! Helpers shared by the integration tests: tolerant comparison and loading of robots.

pub use dyngen::random::{Rng, random_robot_toml};

use dyngen::Robot;
use std::path::Path;

/// Loads a description, panicking with the rendered diagnostics if it is invalid.
pub fn load(path: &Path) -> Robot {
    match dyngen::load_path(path) {
        Ok(loaded) => loaded.robot,
        Err(e) => panic!("{e}"),
    }
}

/// Loads description text under a made-up path.
pub fn load_text(name: &str, text: &str) -> Robot {
    match dyngen::load_str(Path::new(name), text) {
        Ok(loaded) => loaded.robot,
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
