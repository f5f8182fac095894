//! The `dyngen` binary as users run it: exit codes, output, and generation that gives the
//! same bytes in separate processes.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn dyngen(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dyngen"))
        .args(args)
        .current_dir(workspace())
        .output()
        .expect("run dyngen")
}

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A scratch folder (or file) path of this test process.
fn scratch(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("dyngen-{name}-{}", std::process::id()))
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[test]
fn check_accepts_every_bundled_robot() {
    let mut count = 0;
    for entry in std::fs::read_dir(workspace().join("examples/robots")).unwrap() {
        let path = entry.unwrap().path();
        if !matches!(
            path.extension().and_then(|e| e.to_str()),
            Some("toml" | "urdf")
        ) {
            continue;
        }
        let out = dyngen(&["check", path.to_str().unwrap()]);
        assert!(
            out.status.success(),
            "{}: {}",
            path.display(),
            text(&out.stderr)
        );
        let stdout = text(&out.stdout);
        assert!(
            stdout.contains(": ok: robot `") && stdout.contains(" DOF, joints "),
            "{stdout}"
        );
        count += 1;
    }
    assert!(count >= 8);
}

#[test]
fn check_refuses_a_bad_file_with_exit_status_1_and_located_errors() {
    let dir = scratch("cli");
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "[robot]\nname = \"b\"\n[[link]]\nname = \"base\"\nmass = -1\n",
    )
    .unwrap();
    let out = dyngen(&["check", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("bad.toml:5:8: error: negative mass -1 kg"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A moving body no rigid body can be is refused, naming the repair; `--repair-inertia`
/// (on any command that reads a description) loads it with a warning that says what it did.
#[test]
fn repair_inertia_loads_an_unphysical_body_with_a_warning() {
    let dir = scratch("repair");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bent.urdf");
    std::fs::write(
        &path,
        "<robot name=\"bent\">\n<link name=\"base\"/>\n<link name=\"arm\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"3\"/></inertial></link>\n<joint name=\"j\" type=\"revolute\"><parent link=\"base\"/><child link=\"arm\"/><axis xyz=\"0 0 1\"/></joint>\n</robot>\n",
    )
    .unwrap();
    let file = path.to_str().unwrap();
    let refused = dyngen(&["check", file]);
    assert_eq!(refused.status.code(), Some(1));
    assert!(
        text(&refused.stderr).contains("--repair-inertia"),
        "{}",
        text(&refused.stderr)
    );
    for args in [
        ["check", "--repair-inertia", file],
        ["stats", file, "--repair-inertia"],
    ] {
        let out = dyngen(&args);
        assert!(out.status.success(), "{args:?}: {}", text(&out.stderr));
        let warned = text(&out.stderr);
        assert!(
            warned.contains("repaired (--repair-inertia): replaced by the nearest physical tensor"),
            "{args:?}: {warned}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn usage_errors_exit_with_status_2() {
    let out = dyngen(&["frobnicate"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("unknown command \"frobnicate\""));
    let out = dyngen(&["eval", "examples/robots/ur5.urdf"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("eval needs --states"));
}

#[test]
fn version_and_help_on_every_command() {
    let out = dyngen(&["--version"]);
    assert!(out.status.success());
    assert_eq!(
        text(&out.stdout).trim(),
        format!("dyngen {}", env!("CARGO_PKG_VERSION"))
    );
    for command in [
        "check", "eval", "generate", "stats", "identify", "excite", "analyze", "simulate",
    ] {
        for flag in ["-h", "--help"] {
            // The flag wins over missing or present arguments: no file named `-h` is read.
            let out = dyngen(&[command, "examples/robots/ur5.urdf", flag]);
            assert!(
                out.status.success(),
                "{command} {flag}: {}",
                text(&out.stderr)
            );
            let usage = text(&out.stdout);
            assert!(
                usage.starts_with(&format!("usage:\n  dyngen {command} ")),
                "{usage}"
            );
            // Only this command's lines.
            assert_eq!(usage.matches("  dyngen ").count(), 1, "{usage}");
        }
        let out = dyngen(&["help", command]);
        assert!(out.status.success());
        assert!(text(&out.stdout).contains(&format!("  dyngen {command} ")));
    }
}

#[test]
fn usage_errors_show_their_command_only() {
    let out = dyngen(&["check"]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = text(&out.stderr);
    assert!(stderr.starts_with("error: missing PATH"), "{stderr}");
    assert!(stderr.contains("  dyngen check PATH"), "{stderr}");
    assert!(!stderr.contains("dyngen simulate"), "{stderr}");
    let out = dyngen(&["frobnicate"]);
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("commands: check, eval, generate"),
        "{stderr}"
    );
    assert!(stderr.lines().count() < 5, "{stderr}");
}

#[test]
fn a_reader_that_stops_early_is_no_error() {
    use std::io::Read;
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_dyngen"))
        .args([
            "generate",
            "examples/robots/panda_arm.urdf",
            "--scalar",
            "both",
        ])
        .current_dir(workspace())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run dyngen");
    let mut first = [0u8; 16];
    child
        .stdout
        .take()
        .expect("piped")
        .read_exact(&mut first)
        .expect("some output");
    // The pipe is closed here, before the module is written out.
    let out = child.wait_with_output().expect("wait");
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(out.stderr.is_empty(), "{}", text(&out.stderr));
}

/// Generated code in a crate without the `libm` dependency: one error, at the one path to it
/// (whose doc comment names the fix), not one per call.
#[test]
fn a_missing_libm_is_one_error() {
    let dir = scratch("nolibm");
    std::fs::create_dir_all(&dir).unwrap();
    let module = dir.join("ur5.rs");
    let out = dyngen(&[
        "generate",
        "examples/robots/ur5.urdf",
        "--scalar",
        "both",
        "--lanes",
        "4",
        "-o",
        module.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let generated = std::fs::read_to_string(&module).unwrap();
    assert!(
        !generated.contains("::libm::sincos("),
        "calls go through `math`"
    );
    std::fs::write(dir.join("lib.rs"), "#![no_std]\ninclude!(\"ur5.rs\");\n").unwrap();
    let rustc = Command::new(std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into()))
        .args([
            "--edition",
            "2024",
            "--crate-type",
            "lib",
            "--emit",
            "metadata",
        ])
        .arg("-o")
        .arg(dir.join("out.rmeta"))
        .arg(dir.join("lib.rs"))
        .output()
        .expect("run rustc");
    let stderr = text(&rustc.stderr);
    assert!(!rustc.status.success());
    assert_eq!(stderr.matches("error[").count(), 1, "{stderr}");
    assert!(stderr.contains("unresolved import `libm`"), "{stderr}");
    let line = generated
        .lines()
        .position(|l| l.contains("use ::libm::"))
        .expect("the one path");
    let doc: Vec<&str> = generated.lines().skip(line - 4).take(4).collect();
    assert!(doc.join(" ").contains("`libm = \"0.2\"` in the"), "{doc:?}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn generate_check_finds_a_stale_module() {
    let dir = scratch("check");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("planar_2r.rs");
    let robot = "examples/robots/planar_2r.toml";
    let out = dyngen(&[
        "generate",
        robot,
        "--scalar",
        "both",
        "-o",
        file.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let check = |extra: &[&str]| {
        let mut args = vec!["generate", robot, "--check", file.to_str().unwrap()];
        args.extend(extra);
        dyngen(&args)
    };
    let out = check(&["--scalar", "both"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("up to date"));
    // Other options give another module: stale.
    let out = check(&[]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("error: stale"),
        "{}",
        text(&out.stderr)
    );
    // One edited line is found where it is.
    let committed = std::fs::read_to_string(&file).unwrap();
    let line = committed
        .lines()
        .position(|l| l.contains("pub fn gravity"))
        .unwrap();
    let edited: Vec<String> = (committed.lines().enumerate())
        .map(|(i, l)| {
            if i == line {
                format!("{l} // edited")
            } else {
                l.to_owned()
            }
        })
        .collect();
    std::fs::write(&file, edited.join("\n") + "\n").unwrap();
    let out = check(&["--scalar", "both"]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains(&format!("planar_2r.rs:{}: error: stale", line + 1)),
        "{stderr}"
    );
    assert!(stderr.contains("1 differ"), "{stderr}");
    let out = check(&["-o", "x.rs"]);
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn missing_file_names_the_path() {
    let out = dyngen(&["check", "no/such/robot.toml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("no/such/robot.toml: error: cannot read the file"));
}

#[test]
fn generation_is_byte_identical_across_processes() {
    for robot in [
        "examples/robots/puma560.toml",
        "examples/robots/tree.toml",
        "examples/robots/panda_arm.urdf",
    ] {
        let a = dyngen(&["generate", robot, "--scalar", "both"]);
        let b = dyngen(&["generate", robot, "--scalar", "both"]);
        assert!(a.status.success(), "{}", text(&a.stderr));
        assert!(a.stdout == b.stdout, "{robot}: two runs differ");
        let file = Path::new(robot).file_name().unwrap().to_str().unwrap();
        assert!(text(&a.stdout).starts_with(&format!(
            "// @generated by dyngen {} from {file}.",
            env!("CARGO_PKG_VERSION")
        )));
    }
}

#[test]
fn generation_is_byte_identical_from_any_working_directory() {
    let absolute = workspace().join("examples/robots/puma560.toml");
    let runs = [
        (workspace(), "examples/robots/puma560.toml".to_owned()),
        (
            workspace().join("examples/robots"),
            "puma560.toml".to_owned(),
        ),
        (std::env::temp_dir(), absolute.display().to_string()),
    ];
    let outputs: Vec<Vec<u8>> = runs
        .iter()
        .map(|(dir, path)| {
            let o = Command::new(env!("CARGO_BIN_EXE_dyngen"))
                .args(["generate", path.as_str()])
                .current_dir(dir)
                .output()
                .expect("run dyngen");
            assert!(o.status.success(), "{}", text(&o.stderr));
            o.stdout
        })
        .collect();
    assert!(outputs[0] == outputs[1] && outputs[1] == outputs[2]);
    assert!(!text(&outputs[0]).contains(workspace().to_str().unwrap()));
}

#[test]
fn stats_prints_a_row_per_function() {
    let out = dyngen(&["stats", "examples/robots/ur5.urdf"]);
    assert!(out.status.success());
    let stdout = text(&out.stdout);
    for f in [
        "mass_matrix",
        "coriolis_matrix",
        "coriolis_vector",
        "gravity",
        "inverse_dynamics",
        "forward_dynamics",
        "kinetic_energy",
        "potential_energy",
    ] {
        assert!(
            stdout.lines().any(|l| l.starts_with(f)),
            "{f} missing:\n{stdout}"
        );
    }
}

#[test]
fn eval_graph_backend_agrees_with_the_reference_backend() {
    // Frames, derivatives and wrenches included: the graphs' forward recursions,
    // forward-mode derivatives and backward pass of forces against the reference's geometric
    // Jacobians, dual numbers and world-frame Newton-Euler sums.
    let states = "examples/states/puma560.json";
    let r = dyngen(&[
        "eval",
        "examples/robots/puma560.toml",
        "--states",
        states,
        "--frames",
        "--derivatives",
        "--wrenches",
    ]);
    let g = dyngen(&[
        "eval",
        "examples/robots/puma560.toml",
        "--states",
        states,
        "--backend",
        "graph",
        "--frames",
        "--derivatives",
        "--wrenches",
    ]);
    assert!(
        r.status.success() && g.status.success(),
        "{}{}",
        text(&r.stderr),
        text(&g.stderr)
    );
    let r: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    let g: serde_json::Value = serde_json::from_slice(&g.stdout).unwrap();
    let flat = |v: &serde_json::Value| -> Vec<f64> {
        let mut out = Vec::new();
        let mut stack = vec![v.clone()];
        while let Some(x) = stack.pop() {
            match x {
                serde_json::Value::Number(n) => out.push(n.as_f64().unwrap()),
                serde_json::Value::Array(a) => stack.extend(a),
                serde_json::Value::Object(o) => stack.extend(o.into_iter().map(|(_, v)| v)),
                _ => {}
            }
        }
        out
    };
    let frames = r["states"][1]["frames"].as_object().unwrap();
    let names: Vec<&str> = frames.keys().map(String::as_str).collect();
    assert_eq!(names.len(), 7, "{names:?}");
    for key in [
        "rotation",
        "translation",
        "jacobian",
        "velocity",
        "bias_acceleration",
    ] {
        assert!(frames["link6"].get(key).is_some(), "{key}");
    }
    assert_eq!(frames["link6"]["jacobian"].as_array().unwrap().len(), 6);
    let wrenches = r["states"][1]["wrenches"].as_array().unwrap();
    assert_eq!(wrenches.len(), 6);
    assert!(wrenches.iter().all(|w| w.as_array().unwrap().len() == 6));
    let derivatives = &r["states"][1]["derivatives"];
    for key in ["dtau_dq", "dtau_dqd", "dqdd_dq", "dqdd_dqd", "Minv"] {
        assert_eq!(derivatives[key].as_array().map(Vec::len), Some(6), "{key}");
    }
    let (a, b) = (flat(&r["states"]), flat(&g["states"]));
    assert!(a.len() > 7 * 2 * 60, "{}", a.len());
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() <= 1e-9 * x.abs().max(1.0), "{x} vs {y}");
    }
}

/// Paper 004's state model of the DAIV-1 by both backends: A(x) and B(x) at a state with a
/// load pressure, and at rest with none, where the vertical axis falls freely (every mass
/// that M33 carries has its weight in G3); refused, saying why, for a robot without drives.
#[test]
fn eval_prints_the_state_model_of_a_robot_with_drives() {
    let dir = scratch("state_model");
    std::fs::create_dir_all(&dir).unwrap();
    let states = dir.join("states.json");
    std::fs::write(
        &states,
        r#"[{"q": [0.3, -0.5, -0.1], "qd": [0.1, 0.2, 0.05], "p": [2e5]}, {"q": [0, 0, 0]}]"#,
    )
    .unwrap();
    let states = states.to_str().unwrap();
    let run = |backend: &str| {
        let o = dyngen(&[
            "eval",
            "examples/robots/daiv1.toml",
            "--states",
            states,
            "--state-model",
            "--backend",
            backend,
        ]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let (r, g) = (run("reference"), run("graph"));
    for k in 0..2 {
        let (a, b) = (
            &r["states"][k]["state_model"],
            &g["states"][k]["state_model"],
        );
        assert_eq!(numbers(&a["x"]).len(), 7);
        assert_eq!(a["B"].as_array().unwrap().len(), 7);
        for key in ["A", "B"] {
            let (x, y) = (numbers(&a[key]), numbers(&b[key]));
            assert_eq!(x.len(), if key == "A" { 7 } else { 21 }, "{key}");
            for (x, y) in x.iter().zip(&y) {
                assert!(
                    (x - y).abs() <= 1e-9 * x.abs().max(1.0),
                    "{key}: {x} vs {y}"
                );
            }
        }
    }
    let rest = numbers(&r["states"][1]["state_model"]["A"]);
    assert!((rest[5] + 9.81).abs() < 1e-12, "q3'' at rest {}", rest[5]);
    assert!((numbers(&r["states"][1]["G"])[2] - 1.65 * 9.81).abs() < 1e-12);
    let bad_p = dir.join("bad.json");
    std::fs::write(&bad_p, r#"[{"q": [0, 0, 0], "p": [1, 2]}]"#).unwrap();
    let o = dyngen(&[
        "eval",
        "examples/robots/daiv1.toml",
        "--states",
        bad_p.to_str().unwrap(),
        "--state-model",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o.stderr).contains("`p` has 2 entries; the system has 1 hydraulic joint"),
        "{}",
        text(&o.stderr)
    );
    let o = dyngen(&[
        "eval",
        "examples/robots/scara_rrp.toml",
        "--states",
        states,
        "--state-model",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o.stderr).contains("--state-model is for robots whose joints name drives"),
        "{}",
        text(&o.stderr)
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn analyze_writes_the_table_csv_and_plots() {
    let out = scratch("analyze");
    let robot = workspace().join("examples/robots/daiv1.toml");
    let traj = workspace().join("examples/trajectories/scara_rrp_cycloidal.toml");
    let o = dyngen(&[
        "analyze",
        robot.to_str().unwrap(),
        traj.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let stdout = text(&o.stdout);
    for want in [
        "peak effort",
        "N m, rad/s",
        "joint3",
        "DC motor",
        "copper (J)",
        "peak bending moment (N m)",
        "most positive",
        "pose at each extreme (joint1 (rad), joint2 (rad), joint3 (m))",
        "mechanical energy E",
        "analysis.csv",
    ] {
        assert!(stdout.contains(want), "{want:?} missing from\n{stdout}");
    }
    let csv = std::fs::read_to_string(out.join("analysis.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        1 + 2001,
        "header and one row per sample"
    );
    assert!(csv.starts_with(
        "t (s),q[joint1] (rad),qd[joint1] (rad/s),qdd[joint1] (rad/s^2),tau[joint1] (N m),power[joint1] (W),"
    ));
    // The prismatic joint's columns are in metres and newtons; each joint's loads follow.
    assert!(csv.lines().next().unwrap().ends_with(
        ",q[joint3] (m),qd[joint3] (m/s),qdd[joint3] (m/s^2),tau[joint3] (N),power[joint3] (W),\
         bending[joint3] (N m),axial[joint3] (N)"
    ));
    // Compact cells: an exponent for tiny values, never a negative zero, every cell a number.
    for cell in csv.lines().skip(1).flat_map(|l| l.split(',')) {
        assert!(cell != "-0" && cell.len() <= 24, "cell {cell:?}");
        assert!(cell.parse::<f64>().is_ok(), "cell {cell:?}");
    }
    for plot in [
        "torque.svg",
        "force.svg",
        "velocity.svg",
        "power.svg",
        "bending.svg",
        "axial.svg",
    ] {
        let svg = std::fs::read_to_string(out.join(plot)).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("<polyline"),
            "{plot}"
        );
    }
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn simulate_runs_computed_torque_control() {
    let out = scratch("simulate");
    let robot = workspace().join("examples/robots/scara_rrp.toml");
    let traj = workspace().join("examples/trajectories/scara_rrp_cycloidal.toml");
    let (robot, traj, dir) = (
        robot.to_str().unwrap(),
        traj.to_str().unwrap(),
        out.to_str().unwrap(),
    );
    let o = dyngen(&[
        "simulate",
        robot,
        traj,
        "--controller",
        "ctc",
        "--kp",
        "50",
        "--kd",
        "100,100,100",
        "--offset",
        "0.01",
        "--out",
        dir,
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("2000 RK4 steps"));
    assert!(out.join("tracking_error.svg").exists() && out.join("simulation.csv").exists());
    let bad = dyngen(&["simulate", robot, traj, "--controller", "pid"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(text(&bad.stderr).contains("--controller takes ctc"));
    let bad = dyngen(&[
        "simulate",
        robot,
        traj,
        "--controller",
        "ctc",
        "--kp",
        "1,2",
    ]);
    assert!(text(&bad.stderr).contains("--kp has 2 values; give one, or one per joint (3)"));
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn analyze_reports_a_bad_trajectory_located() {
    let dir = scratch("badtraj");
    std::fs::create_dir_all(&dir).unwrap();
    let traj = dir.join("bad.toml");
    std::fs::write(
        &traj,
        "[[joint]]\nname = \"joint9\"\nlaw = \"cubic\"\npoints = [[0, 0, 0], [1, 1, 0]]\n",
    )
    .unwrap();
    let robot = workspace().join("examples/robots/scara_rrp.toml");
    let o = dyngen(&[
        "analyze",
        robot.to_str().unwrap(),
        traj.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = text(&o.stderr);
    assert!(
        err.contains("bad.toml:2:8: error: robot `scara_rrp` has no joint \"joint9\""),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn check_accepts_every_bundled_mechanism() {
    for name in ["gough_stewart", "rrs3", "sps3u", "ups3_bionic"] {
        let path = format!("examples/mechanisms/{name}.toml");
        let o = dyngen(&["check", &path]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        assert!(text(&o.stdout).contains(&format!("ok: mechanism `{name}`")));
    }
    let o = dyngen(&["generate", "examples/mechanisms/sps3u.toml"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let code = text(&o.stdout);
    assert!(code.contains("pub enum PoseError") && code.contains("pub fn actuator_forces("));
}

/// Every number of a JSON value, in order.
fn numbers(v: &serde_json::Value) -> Vec<f64> {
    fn walk(v: &serde_json::Value, out: &mut Vec<f64>) {
        match v {
            serde_json::Value::Number(n) => out.push(n.as_f64().unwrap()),
            serde_json::Value::Array(a) => a.iter().for_each(|x| walk(x, out)),
            serde_json::Value::Object(o) => o.values().for_each(|x| walk(x, out)),
            _ => {}
        }
    }
    let mut out = Vec::new();
    walk(v, &mut out);
    out
}

#[test]
fn eval_works_on_every_bundled_mechanism_with_both_backends() {
    let dir = scratch("eval");
    std::fs::create_dir_all(&dir).unwrap();
    for name in ["gough_stewart", "rrs3", "sps3u", "ups3_bionic"] {
        let path = format!("examples/mechanisms/{name}.toml");
        let system = dyngen::load_path(&workspace().join(&path)).unwrap().system;
        let mech = system.mechanism().unwrap();
        let n = mech.dof();
        let x: Vec<f64> = (0..n)
            .map(|i| mech.home[i] + 1e-3 * (i as f64 + 1.0).sin())
            .collect();
        let xd: Vec<f64> = (0..n).map(|i| 0.05 * (i as f64 + 2.0).cos()).collect();
        let xdd: Vec<f64> = (0..n).map(|i| 0.3 * (i as f64 + 3.0).sin()).collect();
        let tau: Vec<f64> = (0..n).map(|i| 2.0 * (i as f64 + 4.0).cos()).collect();
        let states = dir.join(format!("{name}.json"));
        let json = serde_json::json!([{ "q": x, "qd": xd, "qdd": xdd, "tau": tau }]);
        std::fs::write(&states, json.to_string()).unwrap();
        let run = |backend: &str| {
            let states = states.to_str().unwrap();
            let o = dyngen(&["eval", &path, "--states", states, "--backend", backend]);
            assert!(o.status.success(), "{name} {backend}: {}", text(&o.stderr));
            o.stdout
        };
        let parse = |out: Vec<u8>| -> serde_json::Value { serde_json::from_slice(&out).unwrap() };
        let (r, g) = (parse(run("reference")), parse(run("graph")));
        assert_eq!(g["joints"].as_array().unwrap().len(), n);
        let (r, g) = (&r["states"][0], &g["states"][0]);
        let close = |what: &str, a: &[f64], b: &[f64], tol: f64| {
            assert_eq!(a.len(), b.len(), "{name} {what}");
            assert!(!a.is_empty(), "{name}: no {what}");
            let scale = a.iter().fold(1.0f64, |m, x| m.max(x.abs()));
            for (x, y) in a.iter().zip(b) {
                assert!((x - y).abs() <= tol * scale, "{name} {what}: {x} vs {y}");
            }
        };
        for key in [
            "M",
            "G",
            "tau",
            "qdd",
            "kinetic_energy",
            "potential_energy",
            "actuator_forces",
        ] {
            close(key, &numbers(&r[key]), &numbers(&g[key]), 1e-9);
        }
        // C is not unique: the reference's are Christoffel symbols of central differences of
        // its M, the generated one a body-Jacobian factorisation. C xd and C + C^T = dM/dt
        // are the same.
        let (cr, cg) = (numbers(&r["C"]), numbers(&g["C"]));
        let times = |c: &[f64]| -> Vec<f64> {
            (0..n)
                .map(|i| (0..n).map(|k| c[i * n + k] * xd[k]).sum())
                .collect()
        };
        let sym = |c: &[f64]| -> Vec<f64> {
            (0..n * n)
                .map(|ij| c[ij] + c[(ij % n) * n + ij / n])
                .collect()
        };
        close("C xd", &times(&cr), &times(&cg), 1e-6);
        close("C + C^T", &sym(&cr), &sym(&cg), 1e-6);
        // A robot's options that a mechanism has no answer for are refused, saying why.
        for flag in ["--frames", "--derivatives", "--wrenches", "--state-model"] {
            let states = states.to_str().unwrap();
            let o = dyngen(&["eval", &path, "--states", states, flag]);
            assert_eq!(o.status.code(), Some(1), "{name} {flag}");
            assert!(
                text(&o.stderr).contains(&format!("{flag} is for robots")),
                "{name} {flag}: {}",
                text(&o.stderr)
            );
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn simulate_takes_a_mismatched_controller_for_mechanisms_too() {
    let out = scratch("mismatch");
    let run = |mechanism: &str, extra: &[&str]| {
        let mut args = vec![
            "simulate",
            mechanism,
            "examples/trajectories/sps3u_ctc.toml",
            "--controller",
            "ctc",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(extra);
        let o = dyngen(&args);
        assert!(o.status.success(), "{}", text(&o.stderr));
        text(&o.stdout)
    };
    let sps3u = "examples/mechanisms/sps3u.toml";
    let (nominal, mismatched) = (run(sps3u, &[]), run(sps3u, &["--mismatch", "0.2"]));
    assert!(mismatched.contains("mismatch 0.2"));
    assert_ne!(nominal, mismatched);
    // The friction the plant has and the controller leaves out moves the tracking error.
    let friction = "tests/robots/sps3u_friction.toml";
    let modelled = run(friction, &[]);
    let unmodelled = run(friction, &["--unmodelled-friction"]);
    assert!(modelled.contains("friction modelled") && unmodelled.contains("friction unmodelled"));
    let errors = |s: &str| -> Vec<String> {
        s.lines()
            .filter(|l| l.starts_with("alpha") || l.starts_with("beta"))
            .map(str::to_owned)
            .collect()
    };
    assert_eq!(errors(&modelled).len(), 2, "{modelled}");
    assert_ne!(errors(&modelled), errors(&unmodelled));
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn analyze_and_simulate_run_the_papers_parallel_analyses() {
    let out = scratch("parallel");
    let o = dyngen(&[
        "analyze",
        "examples/mechanisms/ups3_bionic.toml",
        "examples/trajectories/ups3_bionic_paper.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let stdout = text(&o.stdout);
    for want in [
        "leg1.length",
        "leg3.u1",
        "peak model (paper 000)",
        "within the bound",
        "mechanical energy E (paper 001)",
    ] {
        assert!(stdout.contains(want), "{want:?} missing from\n{stdout}");
    }
    let csv = std::fs::read_to_string(out.join("analysis.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2401);
    assert!(csv.starts_with(
        "t (s),pose[x] (m),pose_rate[x] (m/s),pose_acceleration[x] (m/s^2),pose[y] (m),"
    ));
    assert!(csv.lines().next().unwrap().contains(
        ",pose_acceleration[gamma] (rad/s^2),force[leg1.length] (N),rate[leg1.length] (m/s),\
         power[leg1.length] (W),torque[leg1.u1] (N m),rate[leg1.u1] (rad/s),"
    ));
    // The platform's pose and velocity (paper 001's Figs. 3 and 4), in base axes.
    assert!(csv.lines().next().unwrap().ends_with(
        ",platform[x] (m),platform[y] (m),platform[z] (m),platform[rz1] (rad),platform[ry2] (rad),\
         platform[rx3] (rad),platform_velocity[vx] (m/s),platform_velocity[vy] (m/s),\
         platform_velocity[vz] (m/s),platform_velocity[wx] (rad/s),platform_velocity[wy] (rad/s),\
         platform_velocity[wz] (rad/s)"
    ));
    for plot in [
        "actuator_forces.svg",
        "actuator_torques.svg",
        "velocity.svg",
        "power.svg",
        "platform.svg",
        "platform_velocity.svg",
    ] {
        let svg = std::fs::read_to_string(out.join(plot)).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("<polyline"),
            "{plot}"
        );
    }
    let o = dyngen(&[
        "simulate",
        "examples/mechanisms/sps3u.toml",
        "examples/trajectories/sps3u_ctc.toml",
        "--controller",
        "ctc",
        "--kd",
        "100",
        "--kp",
        "50",
        "--offset",
        "0.01",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let stdout = text(&o.stdout);
    assert!(
        stdout.contains("alpha") && stdout.contains("leg2.length"),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(out.join("simulation.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 3001);
    let o = dyngen(&[
        "analyze",
        "examples/mechanisms/rrs3.toml",
        "examples/trajectories/rrs3_cycloidal.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let stdout = text(&o.stdout);
    assert!(
        stdout.contains("leg3.crank") && stdout.contains("integral of sum |f_a q_a'| dt = "),
        "{stdout}"
    );
    let o = dyngen(&[
        "analyze",
        "examples/mechanisms/rrs3.toml",
        "examples/trajectories/ups3_bionic_paper.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o.stderr).contains("mechanism `rrs3` has no coordinate \"x\""),
        "{}",
        text(&o.stderr)
    );
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn runs_beyond_the_sample_limit_are_refused_before_they_start() {
    let start = std::time::Instant::now();
    let o = dyngen(&[
        "simulate",
        "examples/robots/scara_rrp.toml",
        "examples/trajectories/scara_rrp_cycloidal.toml",
        "--controller",
        "ctc",
        "--dt",
        "1e-300",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("takes 2.000e300 steps of --dt; the limit is 1e7"));
    let o = dyngen(&[
        "analyze",
        "examples/robots/puma560.toml",
        "examples/trajectories/puma560_pick.toml",
        "--max-samples",
        "100",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("samples of the trajectory; the limit is 1e2"));
    // The CSV's size is capped too: 31 numbers a row for the PUMA's analysis.
    let o = dyngen(&[
        "analyze",
        "examples/robots/puma560.toml",
        "examples/trajectories/puma560_pick.toml",
        "--max-csv",
        "1000",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let stderr = text(&o.stderr);
    assert!(
        stderr.contains("numbers to its CSV")
            && stderr.contains("the limit is 1e3 (give --max-csv N"),
        "{stderr}"
    );
    assert!(start.elapsed() < std::time::Duration::from_secs(20));
    let out = scratch("max");
    let o = dyngen(&[
        "analyze",
        "examples/mechanisms/sps3u.toml",
        "examples/trajectories/sps3u_ctc.toml",
        "--max-samples",
        "1e9",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn a_simulation_whose_path_leaves_the_workspace_says_where() {
    let dir = scratch("far");
    std::fs::create_dir_all(&dir).unwrap();
    let motion = std::fs::read_to_string(workspace().join("examples/trajectories/sps3u_ctc.toml"))
        .unwrap()
        .replacen("[2, 10, 0, 0]", "[2, 150, 0, 0]", 1);
    assert!(motion.contains("[2, 150, 0, 0]"));
    let far = dir.join("far.toml");
    std::fs::write(&far, motion).unwrap();
    let o = dyngen(&[
        "simulate",
        "examples/mechanisms/sps3u.toml",
        far.to_str().unwrap(),
        "--controller",
        "ctc",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let stderr = text(&o.stderr);
    assert!(
        stderr.contains(
            "has no solution (Unreachable { leg: 1 }); the trajectory leaves the workspace"
        ),
        "{stderr}"
    );
    assert!(!stderr.contains("diverged"), "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn lanes_add_a_batch_module_and_bad_counts_are_usage_errors() {
    let o = dyngen(&["generate", "examples/robots/ur5.urdf", "--lanes", "8"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let code = text(&o.stdout);
    assert!(code.contains("pub mod batch {") && code.contains("pub const LANES: usize = 8;"));
    // forward_dynamics is the batch function with a `tau` argument.
    assert!(code.contains("tau: &[[f64; LANES]; DOF]"));
    for bad in ["0", "65", "eight"] {
        let o = dyngen(&["generate", "examples/robots/ur5.urdf", "--lanes", bad]);
        assert_eq!(o.status.code(), Some(2), "--lanes {bad}");
        assert!(
            text(&o.stderr).contains("--lanes takes a count of states per batch call from 1 to 64")
        );
    }
    let o = dyngen(&["generate", "examples/mechanisms/sps3u.toml", "--lanes", "4"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(!text(&o.stdout).contains("pub mod batch"));
    assert!(
        text(&o.stderr).contains("no batch module"),
        "{}",
        text(&o.stderr)
    );
}

#[test]
fn a_floating_base_is_asked_for_with_base_floating_and_refused_where_it_is_not_supported() {
    let solo = "tests/fixtures/example-robot-data/solo_description/robots/solo12.urdf";
    let o = dyngen(&["check", solo, "--base", "floating"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("12 DOF on a floating base"));
    let o = dyngen(&["generate", solo, "--base", "floating"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let code = text(&o.stdout);
    for item in [
        "pub const NQ: usize = DOF + 7;",
        "pub const NV: usize = DOF + 6;",
        "pub fn mass_matrix(q: &[f64; NQ]) -> [[f64; NV]; NV]",
        "a: &[f64; NV],",
        "pub fn integrate(q: &[f64; NQ], v: &[f64; NV], dt: f64) -> [f64; NQ]",
        "pub fn difference(q0: &[f64; NQ], q1: &[f64; NQ]) -> [f64; NV]",
    ] {
        assert!(code.contains(item), "{item} missing");
    }
    // A fixed base keeps its signatures, with NQ and NV equal to DOF.
    let fixed = text(&dyngen(&["generate", solo]).stdout);
    assert!(fixed.contains("pub const NQ: usize = DOF;"));
    assert!(fixed.contains("pub fn mass_matrix(q: &[f64; DOF]) -> [[f64; DOF]; DOF]"));
    let refused = |args: &[&str], code: i32, says: &str| {
        let o = dyngen(args);
        assert_eq!(o.status.code(), Some(code), "{args:?}: {}", text(&o.stderr));
        assert!(
            text(&o.stderr).contains(says),
            "{args:?}: {}",
            text(&o.stderr)
        );
    };
    refused(
        &["check", solo, "--base", "sideways"],
        2,
        "choose fixed or floating",
    );
    for (option, value, says) in [
        ("--lanes", "4", "no batches yet"),
        ("--parameters", "runtime", "no run-time parameters yet"),
    ] {
        refused(
            &["generate", solo, "--base", "floating", option, value],
            1,
            says,
        );
    }
    let states = scratch("floating-states.json");
    let q: Vec<String> = (0..19)
        .map(|i| if i == 6 { "1" } else { "0" }.into())
        .collect();
    std::fs::write(&states, format!("[{{\"q\": [{}]}}]", q.join(","))).unwrap();
    let s = states.to_str().unwrap();
    refused(
        &[
            "eval",
            solo,
            "--base",
            "floating",
            "--states",
            s,
            "--wrenches",
        ],
        1,
        "--wrenches is not available for a floating base yet",
    );
    let o = dyngen(&["eval", solo, "--base", "floating", "--states", s]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("\"nq\": 19"));
    std::fs::write(&states, "[{\"q\": [0, 0, 0, 0, 0, 0, 1]}]").unwrap();
    refused(
        &["eval", solo, "--base", "floating", "--states", s],
        1,
        "`q` has 7 entries; the system has 19 configuration entries",
    );
    std::fs::remove_file(&states).ok();
    refused(
        &[
            "analyze",
            solo,
            "examples/trajectories/planar_2r_swing.toml",
            "--base",
            "floating",
        ],
        1,
        "works on fixed-base robots without mimic joints and on mechanisms",
    );
}

#[test]
fn mimic_joints_are_coupled_by_every_command_that_takes_them() {
    let gripper = "tests/fixtures/mimic/coupled_gripper.urdf";
    let o = dyngen(&["check", gripper]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stdout).contains("3 DOF, joints j1(R) j2(R) j3(R, mimic j2 x -0.5 + 0.3)"),
        "{}",
        text(&o.stdout)
    );
    let code = text(&dyngen(&["generate", gripper]).stdout);
    assert!(code.contains("pub const DOF: usize = 3;"));
    assert!(code.contains("Mimic joints: j3 = -0.5 * j2 + 0.3, finger_joint = 0.02 * j1 + 0.01, tip_joint = 1 * j5 + 0."));
    assert!(!code.contains("fn joint_wrenches"), "left out with mimics");
    let dir = std::env::temp_dir().join(format!("dyngen-mimic-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let states = dir.join("states.json");
    std::fs::write(
        &states,
        "[{\"q\": [0.3, -0.7, 1.1], \"qd\": [0.5, -0.2, 0.9], \"qdd\": [0.1, 0.4, -0.3], \"tau\": [1, 2, 0.5]}]",
    )
    .unwrap();
    let s = states.to_str().unwrap();
    let json = |backend: &str| -> serde_json::Value {
        let args = [
            "eval",
            gripper,
            "--states",
            s,
            "--frames",
            "--derivatives",
            "--backend",
            backend,
        ];
        let o = dyngen(&args);
        assert!(o.status.success(), "{}", text(&o.stderr));
        serde_json::from_slice(&o.stdout).expect("JSON")
    };
    let (reference, graph) = (json("reference"), json("graph"));
    assert_eq!(reference["dof"], 3);
    assert_eq!(reference["joints"], serde_json::json!(["j1", "j2", "j5"]));
    for key in ["M", "C", "G", "tau", "qdd", "derivatives", "frames"] {
        let (a, b) = (
            numbers(&reference["states"][0][key]),
            numbers(&graph["states"][0][key]),
        );
        assert_eq!(a.len(), b.len(), "{key}");
        assert!(!a.is_empty(), "{key}");
        for (x, y) in a.iter().zip(&b) {
            assert!(
                (x - y).abs() <= 1e-9 * x.abs().max(1.0),
                "{key}: {x} vs {y}"
            );
        }
    }
    let refused = |args: &[&str], says: &str| {
        let o = dyngen(args);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        assert!(
            text(&o.stderr).contains(says),
            "{args:?}: {}",
            text(&o.stderr)
        );
    };
    refused(
        &["eval", gripper, "--states", s, "--wrenches"],
        "--wrenches is not available with mimic joints yet",
    );
    refused(
        &[
            "analyze",
            gripper,
            "examples/trajectories/planar_2r_swing.toml",
        ],
        "has mimic joints (here \"j3\")",
    );
    std::fs::remove_dir_all(&dir).ok();
}
