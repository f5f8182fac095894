//! `dyngen eval` against Pinocchio's numbers (fixtures in tests/fixtures/pinocchio, made by
//! the peer oracle; see the README there). Joints are matched by name, because Pinocchio
//! orders the children of a branch alphabetically and dyngen in file order.

use dyngen_tests::assert_close;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures")
}

fn urdf_for(name: &str) -> PathBuf {
    let bundled = dyngen_examples::robots_dir().join(format!("{name}.urdf"));
    if bundled.exists() {
        bundled
    } else {
        fixtures().join("urdf").join(format!("{name}.urdf"))
    }
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().expect("rows").iter().map(floats).collect()
}

/// Runs `dyngen eval --no-friction` with both backends (the reference interpreter and the
/// generated graphs) on the fixture's states and compares every quantity.
fn check_fixture(name: &str) {
    for backend in ["reference", "graph"] {
        check_backend(name, backend);
    }
}

fn check_backend(name: &str, backend: &str) {
    let fixture: Value = serde_json::from_str(
        &std::fs::read_to_string(fixtures().join("pinocchio").join(format!("{name}.json")))
            .expect("fixture"),
    )
    .expect("fixture JSON");
    let peer_names: Vec<String> = fixture["joint_names"]
        .as_array()
        .expect("joint_names")
        .iter()
        .map(|n| n.as_str().expect("name").to_owned())
        .collect();
    let urdf = urdf_for(name);
    let robot = dyngen_tests::load(&urdf);
    let ours: Vec<&str> = robot.joint_names();
    // perm[i]: our coordinate index of the peer's coordinate i.
    let perm: Vec<usize> = peer_names
        .iter()
        .map(|n| {
            ours.iter()
                .position(|o| o == n)
                .unwrap_or_else(|| panic!("{name}: joint {n} missing"))
        })
        .collect();
    assert_eq!(ours.len(), perm.len(), "{name}: DOF");
    let to_ours = |v: &[f64]| {
        let mut out = vec![0.0; v.len()];
        for (i, &p) in perm.iter().enumerate() {
            out[p] = v[i];
        }
        out
    };
    let states: Vec<Value> = fixture["states"]
        .as_array()
        .expect("states")
        .iter()
        .map(|s| {
            serde_json::json!({
                "q": to_ours(&floats(&s["q"])),
                "qd": to_ours(&floats(&s["v"])),
                "qdd": to_ours(&floats(&s["a"])),
                "tau": to_ours(&floats(&s["tau"])),
            })
        })
        .collect();
    let states_file = std::env::temp_dir().join(format!(
        "dyngen-peer-{name}-{backend}-{}.json",
        std::process::id()
    ));
    std::fs::write(&states_file, serde_json::to_string(&states).unwrap()).unwrap();
    let args: Vec<String> = [
        "eval",
        urdf.to_str().unwrap(),
        "--states",
        states_file.to_str().unwrap(),
        "--no-friction",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let mut out = Vec::new();
    dyngen::cli::run(&args, &mut out).unwrap_or_else(|f| panic!("{}", f.message));
    std::fs::remove_file(&states_file).ok();
    let result: Value = serde_json::from_slice(&out).expect("eval JSON");
    assert_eq!(result["dof"].as_u64(), Some(perm.len() as u64));
    for (k, (peer, ours)) in fixture["states"]
        .as_array()
        .unwrap()
        .iter()
        .zip(result["states"].as_array().unwrap())
        .enumerate()
    {
        let what = |q: &str| format!("{name} ({backend}) state {k}: {q}");
        let tol = 1e-10;
        let pm = matrix(&peer["M"]);
        let pc = matrix(&peer["C"]);
        let om = matrix(&ours["M"]);
        let oc = matrix(&ours["C"]);
        for i in 0..perm.len() {
            let row_m: Vec<f64> = (0..perm.len()).map(|j| om[perm[i]][perm[j]]).collect();
            let row_c: Vec<f64> = (0..perm.len()).map(|j| oc[perm[i]][perm[j]]).collect();
            assert_close(&what(&format!("M row {i}")), &row_m, &pm[i], tol);
            assert_close(&what(&format!("C row {i}")), &row_c, &pc[i], tol);
        }
        let from_ours = |v: &Value| perm.iter().map(|&p| floats(v)[p]).collect::<Vec<f64>>();
        assert_close(&what("G"), &from_ours(&ours["G"]), &floats(&peer["g"]), tol);
        assert_close(
            &what("tau"),
            &from_ours(&ours["tau"]),
            &floats(&peer["tau_rnea"]),
            tol,
        );
        assert_close(
            &what("qdd"),
            &from_ours(&ours["qdd"]),
            &floats(&peer["qdd_aba"]),
            tol,
        );
        for key in ["kinetic_energy", "potential_energy"] {
            assert_close(
                &what(key),
                &[ours[key].as_f64().unwrap()],
                &[peer[key].as_f64().unwrap()],
                tol,
            );
        }
    }
}

#[test]
fn ur5_matches_pinocchio() {
    check_fixture("ur5");
}

#[test]
fn panda_arm_matches_pinocchio() {
    check_fixture("panda_arm");
}

#[test]
fn odd_axes_match_pinocchio() {
    check_fixture("odd_axes");
}

#[test]
fn rpy_origins_match_pinocchio() {
    check_fixture("rpy_origins");
}

#[test]
fn fixed_joints_match_pinocchio() {
    check_fixture("fixed_joints");
}

#[test]
fn branched_tree_matches_pinocchio() {
    check_fixture("branched");
}

#[test]
fn prismatic_joints_match_pinocchio() {
    check_fixture("prismatic");
}

#[test]
fn urdf_defaults_match_pinocchio() {
    check_fixture("defaults");
}

/// panda_arm's URDF has `<dynamics damping="0.003">`: it is viscous friction in dyngen, so
/// with friction on, tau exceeds Pinocchio's (which ignores damping) by exactly 0.003 qd.
#[test]
fn urdf_damping_becomes_viscous_friction() {
    let fixture: Value = serde_json::from_str(
        &std::fs::read_to_string(fixtures().join("pinocchio/panda_arm.json")).expect("fixture"),
    )
    .expect("fixture JSON");
    let robot = dyngen_tests::load(&urdf_for("panda_arm"));
    for state in fixture["states"].as_array().unwrap() {
        let (q, v, a) = (
            floats(&state["q"]),
            floats(&state["v"]),
            floats(&state["a"]),
        );
        let ours = dyngen::reference::inverse_dynamics(&robot, &q, &v, &a);
        let peer = floats(&state["tau_rnea"]);
        let excess: Vec<f64> = ours.iter().zip(&peer).map(|(o, p)| o - p).collect();
        let expect: Vec<f64> = v.iter().map(|v| 0.003 * v).collect();
        assert_close("damping", &excess, &expect, 1e-10);
    }
}
