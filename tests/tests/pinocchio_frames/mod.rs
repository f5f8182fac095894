//! The Pinocchio fixtures that reuse the dynamics fixtures' states (tests/fixtures/pinocchio/
//! frames and wrenches), shared by `frames.rs`, `derivatives.rs` and `wrenches.rs`: each
//! file's JSON, its robot, and the joint matching.

use dyngen::Robot;
use dyngen_tests::load;
use std::path::PathBuf;

pub struct Fixture {
    pub json: serde_json::Value,
    pub robot: Robot,
    /// Pinocchio's index of each of the robot's joints (Pinocchio orders siblings by name).
    pub theirs: Vec<usize>,
}

impl Fixture {
    /// A per-joint vector of Pinocchio's, in the robot's joint order.
    pub fn vector(&self, v: &serde_json::Value) -> Vec<f64> {
        self.theirs
            .iter()
            .map(|&i| v[i].as_f64().unwrap())
            .collect()
    }
}

/// Every fixture of `tests/fixtures/pinocchio/<folder>`, sorted by file name.
pub fn fixtures(folder: &str) -> Vec<Fixture> {
    let workspace = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut files: Vec<PathBuf> =
        std::fs::read_dir(workspace.join("tests/fixtures/pinocchio").join(folder))
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
    files.sort();
    files
        .iter()
        .map(|file| {
            let json: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(file).unwrap()).unwrap();
            let robot = load(&workspace.join(json["urdf"].as_str().unwrap()));
            let names: Vec<&str> = json["joint_names"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_str().unwrap())
                .collect();
            let theirs = robot
                .joints
                .iter()
                .map(|j| names.iter().position(|n| *n == j.name).unwrap())
                .collect();
            Fixture {
                json,
                robot,
                theirs,
            }
        })
        .collect()
}
